//! The peaks of the envelopes along the line (`/line/envelope`), from its
//! table: the same accumulator as the writer's live peaks
//! ([`EnvelopePeaks`]), offered the same bins in the same order.

use crate::columns::Channel;
use crate::error::AnalyzeError;
use crate::load::RunLog;
use railvti_log::peaks::EnvelopePeaks;
use railvti_log::peaks::fields::envelope;

/// The envelope's peaks of `log`; no bins if the log has no envelope (a run
/// that did not finish, or an older log), whose peaks then stay those of the
/// other channels, silently, as before the envelope existed.
pub(super) fn envelope_peaks(log: &RunLog) -> Result<EnvelopePeaks, AnalyzeError> {
    let mut peaks = EnvelopePeaks::new();
    let Some(df) = log.table(envelope::TOPIC) else {
        return Ok(peaks);
    };
    let ch = Channel::new(df, envelope::TOPIC);
    let column = |field: &str| -> Result<Vec<Option<f64>>, AnalyzeError> {
        let name = envelope::column(envelope::BINS, field);
        if ch.names().contains(&name.as_str()) {
            ch.f64s(&name, 1.0)
        } else {
            Ok(vec![None; df.height()])
        }
    };
    let xs = column(envelope::X_M)?;
    let w = column(envelope::MAX_RAIL_W_M)?;
    let wt = column(envelope::MAX_RAIL_W_T_S)?;
    let f = column(envelope::MAX_FORCE_N)?;
    let ft = column(envelope::MAX_FORCE_T_S)?;
    for i in 0..df.height() {
        if let Some(x) = xs[i] {
            peaks.bin(x, w[i], wt[i], f[i], ft[i]);
        }
    }
    Ok(peaks)
}
