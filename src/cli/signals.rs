//! SIGINT/SIGTERM: the first one asks the run to stop at the current step (the
//! log is then finished with status `interrupted`, exit 130); a second one ends
//! the process at once (exit 130), leaving a `.partial` that `recover` rescues.

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use signal_hook::consts::{SIGINT, SIGTERM};
use signal_hook::flag;

use super::{EXIT_INTERRUPTED, Failure};

/// Installs the handlers; the returned flag turns true on the first signal.
pub fn stop_flag() -> Result<Arc<AtomicBool>, Failure> {
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [SIGINT, SIGTERM] {
        // The shutdown must be registered first: it fires only once the flag is set.
        flag::register_conditional_shutdown(sig, i32::from(EXIT_INTERRUPTED), Arc::clone(&stop))
            .and_then(|_| flag::register(sig, Arc::clone(&stop)))
            .map_err(|e| Failure::run_failed(format!("cannot install the signal handler: {e}")))?;
    }
    Ok(stop)
}
