//! `railvti calibrate`: the track model that explains a measurement (the
//! `railvti-calibrate` crate). `railvti calibrate SCENARIO --measured
//! FILE.csv --fit KEY[=LO..HI]` fits and prints the unknowns; `--out DIR`
//! writes the calibrated scenario, the result, the data and the plots. Its
//! subcommand `synthesize` makes a measurement from a scenario (railvti's
//! prediction with seeded noise: twin experiments, the sample).
//! `args_conflicts_with_subcommands` makes the positional scenario and the
//! subcommand exclude each other.

use std::fs;
use std::path::{Path, PathBuf};

use railvti::calibrate::{
    Calibration, CalibrationError, CalibrationRequest, DEFAULT_MAX_ITERATIONS,
    DEFAULT_SENSOR_OFFSET_M, FieldRequest, FitKey, Measurement, Progress, Quantity, Synthetic,
    calibrate_with_progress, modulus_profile, synthesize,
};
use railvti::receptance::log_spaced;

use super::{Failure, ScenarioInput};

/// Arguments of `calibrate`.
#[derive(clap::Args, Debug)]
#[command(args_conflicts_with_subcommands = true)]
pub struct CalibrateArgs {
    #[command(subcommand)]
    action: Option<CalibrateAction>,
    #[command(flatten)]
    input: ScenarioInput,
    /// The measurement: a CSV file whose header says what it holds
    /// (`chainage_m,relative_deflection_mm`, `chainage_m,rail_deflection_mm`,
    /// `frequency_hz,receptance_m_per_n[,phase_deg]` or
    /// `t_s,axle_box_acceleration_m_s2`; docs/calibration.md).
    #[arg(long, value_name = "FILE.csv")]
    measured: Option<PathBuf>,
    /// An unknown: a numeric scenario key with optional bounds, e.g.
    /// `--fit track.support.modulus_mpa=5..500` (repeatable).
    #[arg(long = "fit", value_name = "KEY[=LO..HI]")]
    fit: Vec<String>,
    /// A field of unknowns by chainage: `track.support.modulus_mpa[=LO..HI]`
    /// in sections of `--section-m`, with a smoothness regularisation
    /// weighted by generalized cross-validation.
    #[arg(
        long = "fit-field",
        value_name = "KEY[=LO..HI]",
        requires = "section_m"
    )]
    fit_field: Option<String>,
    /// The field's section length (m).
    #[arg(
        long = "section-m",
        value_name = "M",
        allow_negative_numbers = true,
        requires = "fit_field"
    )]
    section_m: Option<f64>,
    /// A relative-deflection sensor's distance ahead of the leading wheel (m).
    #[arg(long = "sensor-offset-m", value_name = "M", allow_negative_numbers = true, default_value_t = DEFAULT_SENSOR_OFFSET_M)]
    sensor_offset_m: f64,
    /// A receptance's chainage (m); default: the track's middle.
    #[arg(long = "at", value_name = "X", allow_negative_numbers = true)]
    at_m: Option<f64>,
    /// Most iterations (Jacobians) of the fit.
    #[arg(long = "max-iterations", value_name = "N", default_value_t = DEFAULT_MAX_ITERATIONS)]
    max_iterations: usize,
    /// Write `calibrated.toml`, `calibration.json`, `fit.csv`, `fit.png` (and
    /// for a field `field.csv`, `field.png`) into this directory.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// A field's true profile (`chainage_m,modulus_mpa`, e.g. from
    /// `synthesize --modulus-out`) drawn in `field.png`.
    #[arg(long, value_name = "FILE.csv", requires = "out")]
    truth: Option<PathBuf>,
    /// Replace existing outputs in `--out`.
    #[arg(long, requires = "out")]
    force: bool,
    /// No line per iteration on stderr.
    #[arg(long, short)]
    quiet: bool,
    /// Print the result as one JSON object (`parameters.KEY.value`,
    /// `.std_error`, `.ci95`, `rms_residual`, `iterations`, `runs`, ...).
    #[arg(long)]
    json: bool,
}

#[derive(clap::Subcommand, Debug)]
enum CalibrateAction {
    /// Make a measurement file from a scenario: railvti's prediction of a
    /// quantity with seeded Gaussian noise (twin experiments).
    Synthesize(SynthesizeArgs),
}

/// Arguments of `calibrate synthesize`.
#[derive(clap::Args, Debug)]
pub struct SynthesizeArgs {
    #[command(flatten)]
    input: ScenarioInput,
    /// The quantity, by its column: `relative_deflection_mm`,
    /// `rail_deflection_mm`, `receptance_m_per_n` or
    /// `axle_box_acceleration_m_s2`.
    #[arg(long, value_name = "COLUMN")]
    quantity: String,
    /// The first abscissa: chainage (m), frequency (Hz) or time (s).
    #[arg(long = "from", value_name = "A", allow_negative_numbers = true)]
    from: f64,
    /// The last abscissa.
    #[arg(long = "to", value_name = "B", allow_negative_numbers = true)]
    to: f64,
    /// The spacing of chainages or times (a receptance's frequencies are
    /// `--points` on a log axis).
    #[arg(long, value_name = "STEP", allow_negative_numbers = true)]
    step: Option<f64>,
    /// A receptance's number of frequencies.
    #[arg(long, value_name = "N")]
    points: Option<usize>,
    /// The noise's standard deviation in the value's unit (a receptance's:
    /// relative, e.g. 0.05).
    #[arg(
        long,
        value_name = "SIGMA",
        allow_negative_numbers = true,
        default_value_t = 0.0
    )]
    noise: f64,
    /// The noise's seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// A relative-deflection sensor's distance ahead of the leading wheel (m).
    #[arg(long = "sensor-offset-m", value_name = "M", allow_negative_numbers = true, default_value_t = DEFAULT_SENSOR_OFFSET_M)]
    sensor_offset_m: f64,
    /// A receptance's chainage (m); default: the track's middle.
    #[arg(long = "at", value_name = "X", allow_negative_numbers = true)]
    at_m: Option<f64>,
    /// A receptance without the phase column.
    #[arg(long = "no-phase")]
    no_phase: bool,
    /// The measurement file to write.
    #[arg(short = 'o', long = "output", value_name = "FILE.csv")]
    output: PathBuf,
    /// Also write the scenario's continuous support modulus at every
    /// element (`chainage_m,modulus_mpa`): the truth to compare a fitted
    /// field with.
    #[arg(long = "modulus-out", value_name = "FILE.csv")]
    modulus_out: Option<PathBuf>,
    /// Replace existing files.
    #[arg(long)]
    force: bool,
}

/// Most abscissae `synthesize` writes.
const MAX_ROWS: usize = 10_000_000;

fn failure(e: CalibrationError) -> Failure {
    let message = format!("calibrate: {e}");
    if e.is_bad_input() {
        Failure::bad_input(message)
    } else {
        Failure::run_failed(message)
    }
}

/// Runs `calibrate`; returns the exit code.
pub fn run(args: &CalibrateArgs) -> Result<u8, Failure> {
    match &args.action {
        Some(CalibrateAction::Synthesize(a)) => run_synthesize(a),
        None => run_calibrate(args),
    }
}

/// The files `--out` gets.
const OUTPUTS: [&str; 6] = [
    "calibrated.toml",
    "calibration.json",
    "fit.csv",
    "fit.png",
    "field.csv",
    "field.png",
];

fn run_calibrate(args: &CalibrateArgs) -> Result<u8, Failure> {
    let Some(measured) = &args.measured else {
        return Err(Failure::bad_input(
            "calibrate: --measured FILE.csv is required, e.g. `railvti calibrate samples/calibration/track.toml --measured samples/calibration/relative-deflection.csv --fit-field track.support.modulus_mpa=5..500 --section-m 50`",
        ));
    };
    if let Some(dir) = &args.out
        && !args.force
        && let Some(f) = OUTPUTS.iter().map(|f| dir.join(f)).find(|p| p.exists())
    {
        return Err(Failure::bad_input(format!(
            "calibrate: {} exists (--force replaces the outputs)",
            f.display()
        )));
    }
    // validated as every command validates it (an invalid scenario exits 2 here)
    let (_, table, source) = args.input.load_track_table()?;
    let mut request = CalibrationRequest::new(
        Measurement::read(&measured.display().to_string()).map_err(failure)?,
    );
    request.fits = args
        .fit
        .iter()
        .map(|f| FitKey::parse(f))
        .collect::<Result<_, _>>()
        .map_err(failure)?;
    if let (Some(f), Some(section_m)) = (&args.fit_field, args.section_m) {
        request.field = Some(FieldRequest::parse(f, section_m).map_err(failure)?);
    }
    request.sensor_offset_m = args.sensor_offset_m;
    request.at_m = args.at_m;
    request.max_iterations = args.max_iterations;
    let truth = args
        .truth
        .as_ref()
        .map(|p| railvti::analyze::calibration::read_profile(p))
        .transpose()
        .map_err(|e| Failure::bad_input(format!("calibrate: --truth: {e}")))?;
    let unit = request.measured.quantity.residual_unit();
    let quiet = args.quiet;
    let mut on_step = |p: &Progress| {
        if !quiet {
            eprintln!(
                "calibrate: iteration {}: rms residual {:.4e} {unit}, {} runs",
                p.iteration, p.rms_residual, p.runs
            );
        }
    };
    let result =
        calibrate_with_progress(&table, &source, &request, &mut on_step).map_err(failure)?;
    if let Some(dir) = &args.out {
        write_outputs(dir, &result, truth.as_deref())?;
    }
    if args.json {
        println!("{}", result.to_json());
    } else {
        print!("{}", report(&result));
    }
    Ok(0)
}

/// Writes `path` through a temporary file beside it (an interrupted write
/// leaves the old file whole).
fn write_file(path: &Path, text: &str) -> Result<(), Failure> {
    let tmp = path.with_extension("tmp");
    fs::write(&tmp, text)
        .and_then(|()| fs::rename(&tmp, path))
        .map_err(|e| Failure::run_failed(format!("cannot write {}: {e}", path.display())))
}

fn write_outputs(dir: &Path, c: &Calibration, truth: Option<&[(f64, f64)]>) -> Result<(), Failure> {
    fs::create_dir_all(dir)
        .map_err(|e| Failure::run_failed(format!("cannot create --out {}: {e}", dir.display())))?;
    write_file(&dir.join("calibrated.toml"), &c.calibrated_toml())?;
    let json = serde_json::to_string_pretty(&c.to_json()).unwrap_or_default();
    write_file(&dir.join("calibration.json"), &format!("{json}\n"))?;
    write_file(&dir.join("fit.csv"), &c.series_csv())?;
    let plot_err =
        |e: railvti::analyze::AnalyzeError| Failure::run_failed(format!("calibrate: {e}"));
    railvti::analyze::calibration::plot_fit(c, &dir.join("fit.png")).map_err(plot_err)?;
    if c.field().next().is_some() {
        write_file(&dir.join("field.csv"), &c.field_csv())?;
        railvti::analyze::calibration::plot_field(c, truth, &dir.join("field.png"))
            .map_err(plot_err)?;
    }
    Ok(())
}

/// The text report: one line per unknown.
fn report(c: &Calibration) -> String {
    let mut out = format!(
        "calibrate: {} from {} ({} rows), {} unknowns: {} iterations, {} runs; {} ({})\n",
        c.quantity.value_column(),
        c.measured_file,
        c.data,
        c.parameters.len(),
        c.iterations,
        c.runs,
        if c.converged {
            "converged"
        } else {
            "NOT converged"
        },
        c.stop
    );
    for p in &c.parameters {
        let se = match (p.std_error, p.ci95) {
            (Some(s), Some((lo, hi))) => format!("+/- {s:.4} (95 %: {lo:.4} to {hi:.4})"),
            _ => "no standard error: the data do not see it".into(),
        };
        let flags = [
            (!p.identified).then_some("UNIDENTIFIED"),
            p.at_bound.then_some("at a bound"),
        ]
        .into_iter()
        .flatten()
        .collect::<Vec<_>>()
        .join(", ");
        out.push_str(&format!(
            "  {} = {:.4} (from {:.4}) {se}{}\n",
            p.key,
            p.value,
            p.initial,
            if flags.is_empty() {
                String::new()
            } else {
                format!("  [{flags}]")
            }
        ));
    }
    out.push_str(&format!(
        "  rms residual {:.4e} {} (residual std {:.4e} over {:.1} degrees of freedom)\n",
        c.rms_residual, c.residual_unit, c.residual_std, c.dof
    ));
    if let Some(w) = c.smoothness_weight {
        out.push_str(&format!(
            "  smoothness weight {w:.3e} (generalized cross-validation)\n"
        ));
    }
    out
}

fn run_synthesize(a: &SynthesizeArgs) -> Result<u8, Failure> {
    let quantity = Quantity::from_value_column(&a.quantity).ok_or_else(|| {
        Failure::bad_input(format!(
            "calibrate synthesize: --quantity {}: expected one of {}",
            a.quantity,
            Quantity::value_columns().join(", ")
        ))
    })?;
    let bad = |m: String| Failure::bad_input(format!("calibrate synthesize: {m}"));
    if !(a.from.is_finite() && a.to.is_finite() && a.to > a.from) {
        return Err(bad(format!(
            "--from {} --to {}: expected finite numbers, --from < --to",
            a.from, a.to
        )));
    }
    let abscissa = if quantity == Quantity::Receptance {
        let n = a.points.ok_or_else(|| {
            bad("a receptance needs --points N (frequencies on a log axis)".into())
        })?;
        if !(2..=MAX_ROWS).contains(&n) || a.from <= 0.0 {
            return Err(bad(format!(
                "--points {n} from {} Hz: expected 2 to {MAX_ROWS} points from > 0 Hz",
                a.from
            )));
        }
        log_spaced(a.from, a.to, n)
    } else {
        let step = a
            .step
            .ok_or_else(|| bad("--step is required (the spacing of chainages or times)".into()))?;
        let n = (a.to - a.from) / step;
        if !(step.is_finite() && step > 0.0 && n < MAX_ROWS as f64) {
            return Err(bad(format!(
                "--step {step}: expected > 0, at most {MAX_ROWS} rows"
            )));
        }
        (0..=n.floor() as usize)
            .map(|i| a.from + i as f64 * step)
            .collect()
    };
    for p in std::iter::once(&a.output).chain(a.modulus_out.as_ref()) {
        if p.exists() && !a.force {
            return Err(bad(format!("{} exists (--force replaces it)", p.display())));
        }
    }
    let (scenario, _, _) = if quantity == Quantity::Receptance {
        a.input.load_track()?
    } else {
        a.input.load()?
    };
    let what = Synthetic {
        quantity,
        abscissa,
        noise: a.noise,
        seed: a.seed,
        sensor_offset_m: a.sensor_offset_m,
        at_m: a.at_m,
        phase: !a.no_phase,
    };
    let m = synthesize(&scenario, &what, &a.output.display().to_string()).map_err(failure)?;
    if let Some(path) = &a.modulus_out {
        let mut csv = String::from("chainage_m,modulus_mpa\n");
        for (x, e) in modulus_profile(&scenario).map_err(failure)? {
            csv.push_str(&format!("{x},{e}\n"));
        }
        write_file(path, &csv)?;
    }
    write_file(&a.output, &m.to_csv())?;
    eprintln!(
        "calibrate synthesize: {} rows of {} (noise {}, seed {}) -> {}",
        m.len(),
        a.quantity,
        a.noise,
        a.seed,
        a.output.display()
    );
    Ok(0)
}
