//! `railvti simulate`: run one scenario, print its peaks, optionally log every
//! channel to an MCAP file (`-o run.mcap`).

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use railvti::Observer;
use railvti::live::{LiveServer, LiveTap, Pacer};
use railvti::log::{
    self, DiscardSink, LogOptions, LogTarget, McapObserver, MessageTap, ScenarioSource,
};
use railvti::{Model, RunOutcome, RunStatus, Summary, SummaryObserver, simulate};

use super::progress::ProgressObserver;
use super::{EXIT_INTERRUPTED, Failure, ScenarioInput, signals};

/// Chunk compression of the log.
#[derive(clap::ValueEnum, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CompressionArg {
    /// Uncompressed chunks.
    None,
    /// LZ4: fastest.
    Lz4,
    /// Zstandard: smallest (default).
    #[default]
    Zstd,
}

/// Arguments of `simulate`.
#[derive(clap::Args, Debug)]
pub struct SimulateArgs {
    #[command(flatten)]
    input: ScenarioInput,
    /// Print the summary as one JSON object instead of text.
    #[arg(long)]
    json: bool,
    /// Log every channel of the run to this MCAP file (written as FILE.partial, renamed when done).
    #[arg(short, long, value_name = "FILE.mcap")]
    output: Option<PathBuf>,
    /// Replace an existing output file (and discard a stale FILE.partial).
    #[arg(long, requires = "output")]
    force: bool,
    /// Chunk compression of the log.
    #[arg(long, value_enum, default_value_t = CompressionArg::Zstd, requires = "output")]
    compression: CompressionArg,
    /// Write a log reproducible to the byte: the same scenario and binary give
    /// the same file. The start time recorded is `SOURCE_DATE_EPOCH` (seconds
    /// since 1970-01-01 UTC) if set, else 1970-01-01; chunks close by size
    /// only; `railvti.summary` leaves out the wall time and speed.
    #[arg(long, requires = "output")]
    reproducible: bool,
    /// No progress bar (drawn on stderr only when stderr is a terminal and the
    /// run lasts more than about 2 s; nothing else changes).
    #[arg(short, long)]
    quiet: bool,
    /// Serve the run live over the Foxglove WebSocket protocol while it runs
    /// (`--live` for 127.0.0.1:8765, or `--live=HOST:PORT`; port 0 picks a
    /// free one); the address is printed on stderr.
    #[arg(long, value_name = "HOST:PORT", num_args = 0..=1, require_equals = true,
          default_missing_value = railvti::live::DEFAULT_ADDR)]
    live: Option<String>,
    /// With --live: run the simulated clock at R times real time so a person
    /// can watch (1.0 = real time, 0.1 = ten times slower); default: as fast
    /// as the solver.
    #[arg(
        allow_negative_numbers = true,
        long,
        value_name = "R",
        requires = "live"
    )]
    live_rate: Option<f64>,
    /// With --live: after the last step, keep serving for SECONDS, then exit
    /// (default: until Ctrl-C).
    #[arg(
        allow_negative_numbers = true,
        long,
        value_name = "SECONDS",
        requires = "live"
    )]
    live_linger: Option<f64>,
    /// With --live: before the first step, wait until N clients have
    /// subscribed, so that a viewer opened first sees the run from its start.
    #[arg(
        allow_negative_numbers = true,
        long,
        value_name = "N",
        requires = "live"
    )]
    live_wait: Option<usize>,
}

/// `--live` and its options, checked.
struct LiveArgs {
    addr: SocketAddr,
    rate: Option<f64>,
    linger_s: Option<f64>,
    wait_clients: usize,
}

impl SimulateArgs {
    fn live_args(&self) -> Result<Option<LiveArgs>, Failure> {
        let Some(addr) = &self.live else {
            return Ok(None);
        };
        let addr = addr.parse::<SocketAddr>().map_err(|_| {
            Failure::bad_input(format!(
                "--live={addr}: not an address; expected HOST:PORT with an IP address, e.g. {}",
                railvti::live::DEFAULT_ADDR
            ))
        })?;
        if let Some(r) = self.live_rate
            && !(r.is_finite() && r > 0.0)
        {
            return Err(Failure::bad_input(format!(
                "--live-rate {r}: expected a finite number > 0 (1.0 = real time)"
            )));
        }
        if let Some(l) = self.live_linger
            && !(l.is_finite() && l >= 0.0)
        {
            return Err(Failure::bad_input(format!(
                "--live-linger {l}: expected a finite number of seconds >= 0"
            )));
        }
        Ok(Some(LiveArgs {
            addr,
            rate: self.live_rate,
            linger_s: self.live_linger,
            wait_clients: self.live_wait.unwrap_or(0),
        }))
    }
}

/// Where the log went.
struct Logged {
    path: PathBuf,
    messages: u64,
    bytes: u64,
}

/// Runs the scenario and prints the summary; returns the exit code.
pub fn run(args: &SimulateArgs) -> Result<u8, Failure> {
    let live = args.live_args()?;
    let (scenario, text, source) = args.input.load()?;
    let model = Model::build(&scenario)
        .map_err(|e| Failure::bad_input(format!("invalid scenario: {e}")))?;
    let stop = signals::stop_flag()?;
    let source = ScenarioSource {
        text,
        source,
        overrides: args.input.set.clone(),
    };
    // The server is up before the first step.
    let server = match &live {
        None => None,
        Some(l) => {
            let server = LiveServer::start(l.addr, &model, &source)
                .map_err(|e| Failure::run_failed(e.to_string()))?;
            eprintln!(
                "live: serving on ws://{0} (Foxglove: Open connection > Foxglove WebSocket > ws://{0})",
                server.addr()
            );
            if l.wait_clients > 0 {
                eprintln!(
                    "live: waiting for {} client(s) to subscribe before the first step",
                    l.wait_clients
                );
                server.wait_for_subscribers(l.wait_clients, &stop);
            }
            Some(server)
        }
    };
    let tap = server
        .as_ref()
        .map(|s| Box::new(LiveTap::new(s)) as Box<dyn MessageTap>);
    let mut pacer = live
        .as_ref()
        .and_then(|l| l.rate)
        .map(|r| Pacer::new(r, std::sync::Arc::clone(&stop)));
    // Last among the observers, so its clock reading is the step's end; it
    // clears its bar in `finish` (any status) or when dropped (an error).
    let mut progress = ProgressObserver::detect(&model, args.quiet);
    let (outcome, summary, logged) = match (&args.output, tap) {
        (None, None) => {
            let mut peaks = SummaryObserver::new();
            let mut observers: Vec<&mut dyn Observer> = vec![&mut peaks];
            observers.extend(progress.as_mut().map(|p| p as &mut dyn Observer));
            let outcome = simulate(&model, &mut observers, Some(&stop))
                .map_err(|e| Failure::run_failed(e.to_string()))?;
            (outcome, peaks.summary, None)
        }
        (None, Some(tap)) => {
            let extra = extra_observers(pacer.as_mut(), progress.as_mut());
            let (outcome, summary) = run_live_only(&model, &source, &stop, extra, tap)?;
            (outcome, summary, None)
        }
        (Some(path), tap) => {
            let extra = extra_observers(pacer.as_mut(), progress.as_mut());
            let (outcome, summary, logged) =
                run_logged(&model, path, args, &source, &stop, extra, tap)?;
            (outcome, summary, Some(logged))
        }
    };
    if args.json {
        println!(
            "{}",
            serde_json::to_string(&summary).map_err(|e| Failure::run_failed(e.to_string()))?
        );
        if let Some(l) = &logged {
            eprintln!(
                "log: {} ({} messages, {})",
                l.path.display(),
                l.messages,
                megabytes(l.bytes)
            );
        }
    } else {
        print_human(&summary);
        if let Some(l) = &logged {
            println!(
                "  log                  {} ({} messages, {})",
                l.path.display(),
                l.messages,
                megabytes(l.bytes)
            );
        }
        if let Some(kb) = peak_resident_kb() {
            println!("  peak memory          {:.1} MB resident", kb as f64 / 1e3);
        }
    }
    if let (Some(server), Some(l)) = (server, &live) {
        // A run stopped by Ctrl-C ends now; any other stays watchable.
        if !matches!(outcome.status, RunStatus::Interrupted) {
            linger(&server, l.linger_s, &stop);
        }
        server.stop();
    }
    match outcome.status {
        RunStatus::Complete => Ok(0),
        RunStatus::Interrupted => Ok(EXIT_INTERRUPTED),
        RunStatus::Diverged { t_s, reason } => {
            let kept = logged.map_or(String::new(), |l| {
                format!(
                    "; the log up to the failure is kept in {}",
                    l.path.display()
                )
            });
            Err(Failure::run_failed(format!(
                "the run diverged at t = {t_s:.6} s: {reason}{kept}"
            )))
        }
    }
}

/// The observers after the logger: the live view's pacer, then the progress
/// bar (last, so that its clock reading is the step's end).
fn extra_observers<'a>(
    pacer: Option<&'a mut Pacer>,
    progress: Option<&'a mut ProgressObserver>,
) -> Vec<&'a mut (dyn Observer + 'static)> {
    let mut v: Vec<&mut (dyn Observer + 'static)> = Vec::new();
    v.extend(pacer.map(|p| p as &mut dyn Observer));
    v.extend(progress.map(|p| p as &mut dyn Observer));
    v
}

/// After the last step: keeps the live view up for `linger_s` (None: until
/// Ctrl-C or SIGTERM, which then end the process with the run's exit code).
fn linger(server: &LiveServer, linger_s: Option<f64>, stop: &AtomicBool) {
    let until = match linger_s {
        Some(s) => format!("for {s} s"),
        None => "until Ctrl-C".into(),
    };
    eprintln!(
        "live: the run has ended; still serving its last state on ws://{} {until}",
        server.addr()
    );
    let deadline = linger_s.map(|s| Instant::now() + Duration::from_secs_f64(s));
    while !stop.load(Ordering::Relaxed) && deadline.is_none_or(|d| Instant::now() < d) {
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Runs with the log writer feeding only the live view: its sink keeps
/// nothing, and only messages a client takes are encoded.
fn run_live_only(
    model: &Model,
    source: &ScenarioSource,
    stop: &AtomicBool,
    extra: Vec<&mut (dyn Observer + 'static)>,
    tap: Box<dyn MessageTap>,
) -> Result<(RunOutcome, Summary), Failure> {
    let mut logger = McapObserver::with_tap(
        DiscardSink::default(),
        "<live view>",
        model,
        source,
        &LogOptions::with_compression(log::Compression::None),
        tap,
        false,
    )?;
    let mut observers: Vec<&mut dyn Observer> = vec![&mut logger];
    for o in extra {
        observers.push(o);
    }
    let outcome = simulate(model, &mut observers, Some(stop))
        .map_err(|e| Failure::run_failed(e.to_string()))?;
    drop(observers);
    Ok((outcome, logger.summary().clone()))
}

/// Runs into the log `path` (with the live view's `tap`, if any): the log
/// crate's one logged run, which renames the finished `.partial` or leaves it
/// by its policy (`railvti::log::run_logged`).
fn run_logged(
    model: &Model,
    path: &Path,
    args: &SimulateArgs,
    source: &ScenarioSource,
    stop: &AtomicBool,
    mut extra: Vec<&mut (dyn Observer + 'static)>,
    tap: Option<Box<dyn MessageTap>>,
) -> Result<(RunOutcome, Summary, Logged), Failure> {
    let compression = match args.compression {
        CompressionArg::None => log::Compression::None,
        CompressionArg::Lz4 => log::Compression::Lz4,
        CompressionArg::Zstd => log::Compression::Zstd,
    };
    let reproducible_start_s = if args.reproducible {
        Some(source_date_epoch()?)
    } else {
        None
    };
    let target = LogTarget {
        path,
        force: args.force,
        options: LogOptions {
            reproducible_start_s,
            ..LogOptions::with_compression(compression)
        },
        tap,
    };
    let run = log::run_logged(model, source, target, &mut extra, Some(stop))?;
    Ok((
        run.outcome,
        run.summary,
        Logged {
            path: run.path,
            messages: run.messages,
            bytes: run.bytes,
        },
    ))
}

/// Peak resident memory of this process (Linux `VmHWM`), in kB.
fn peak_resident_kb() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn megabytes(bytes: u64) -> String {
    format!("{:.2} MB", bytes as f64 / 1e6)
}

fn print_human(s: &Summary) {
    println!(
        "railvti {}  scenario `{}`: {}",
        env!("CARGO_PKG_VERSION"),
        s.name,
        s.status
    );
    println!(
        "  max rail deflection  {:8.4} mm  at x = {:.2} m, t = {:.4} s   (RD = {:.4} mm/t at {:.2} t axle load)",
        s.max_rail_deflection_mm,
        s.max_rail_deflection_x_m,
        s.max_rail_deflection_t_s,
        s.rd_mm_per_t,
        s.axle_load_t
    );
    println!(
        "  contact force        max {:8.2} kN ({} at t = {:.4} s), min {:.2} kN; static {:.2} kN",
        s.max_contact_force_kn,
        s.max_contact_force_wheel,
        s.max_contact_force_t_s,
        s.min_contact_force_kn,
        s.static_wheel_load_kn
    );
    println!(
        "  dynamic factor       {:8.4}      separations {}",
        s.dynamic_factor, s.separations
    );
    if s.flat_strikes > 0 {
        println!(
            "  wheel flats          {} strikes, max impact force {:.2} kN ({:.4} static)",
            s.flat_strikes,
            s.max_impact_force_kn,
            s.max_impact_force_kn / s.static_wheel_load_kn.max(1e-12)
        );
    }
    if s.void_closings + s.void_openings > 0 {
        println!(
            "  voids                closed {} times, opened {} times",
            s.void_closings, s.void_openings
        );
    }
    println!(
        "  {} DOFs x {} steps in {:.3} s ({:.1} M DOF-steps/s)",
        s.dofs,
        s.steps,
        s.wall_s,
        s.dof_steps_per_s / 1e6
    );
    for n in &s.notes {
        println!("  note: {n}");
    }
}

/// The start time of a reproducible log: `SOURCE_DATE_EPOCH` (the
/// reproducible-builds convention: whole seconds since 1970-01-01 UTC), 0 when
/// it is not set.
fn source_date_epoch() -> Result<u64, Failure> {
    match std::env::var("SOURCE_DATE_EPOCH") {
        Err(std::env::VarError::NotPresent) => Ok(0),
        Ok(text) => text.trim().parse::<u64>().map_err(|_| {
            Failure::bad_input(format!(
                "SOURCE_DATE_EPOCH = `{text}`: expected whole seconds since 1970-01-01 UTC (an integer >= 0)"
            ))
        }),
        Err(e) => Err(Failure::bad_input(format!("SOURCE_DATE_EPOCH: {e}"))),
    }
}
