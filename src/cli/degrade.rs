//! `railvti degrade`: track degradation. `railvti degrade SCENARIO --out
//! DIR` runs the loop of the scenario's `[degradation]` (the
//! `railvti-degrade` crate); its subcommand `law` is the settlement laws'
//! calculator (a constant amplitude, for checking a calibration).
//! `args_conflicts_with_subcommands` makes the positional scenario and the
//! subcommand exclude each other.

use std::path::PathBuf;

use railvti::degrade::{DegradeOptions, LoggedSteps, LoopStep, degrade};
use railvti::log::ScenarioSource;
use railvti::scenario::{apply_override, parse_override};
use railvti::settlement::{SettlementLaw, SleeperHistory};

use super::{Failure, ScenarioInput};

/// Arguments of `degrade`.
#[derive(clap::Args, Debug)]
#[command(args_conflicts_with_subcommands = true)]
pub struct DegradeArgs {
    #[command(subcommand)]
    action: Option<DegradeAction>,
    #[command(flatten)]
    input: ScenarioInput,
    /// The loop's folder: its record `degradation.jsonl`, the log
    /// `degradation.mcap`, and per step `steps/NNNN/` (the passages'
    /// scenarios, the settled level and voids). A folder holding an
    /// interrupted loop of the same scenario is resumed.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// The steps whose passages are logged in full as
    /// `steps/NNNN/TRAFFIC.mcap`: step numbers and `last`, comma-separated,
    /// or `none`.
    #[arg(long = "log-steps", value_name = "LIST", default_value = "0,last")]
    log_steps: String,
    /// No line per step on stderr.
    #[arg(long, short)]
    quiet: bool,
    /// Print one JSON object at the end: the loop's steps, axle passes, MGT,
    /// largest settlement, hanging sleepers and peak forces.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Subcommand, Debug)]
enum DegradeAction {
    /// The settlement after N cycles of one amplitude under a settlement law
    /// (docs/degradation.md).
    Law(LawArgs),
}

/// Arguments of `degrade law`.
#[derive(clap::Args, Debug)]
pub struct LawArgs {
    /// The law: `varandas`, `sato`, `shenton` or `li_selig`.
    #[arg(long, value_name = "NAME")]
    law: String,
    /// The cycles' amplitude, the force on the ballast under one rail seat
    /// (kN, >= 0).
    #[arg(long = "force-kn", value_name = "KN", allow_negative_numbers = true)]
    force_kn: f64,
    /// The number of cycles (a whole number >= 0, e.g. `1e6`).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    cycles: f64,
    /// A law parameter, e.g. `--set beta=0.7` (repeatable; the parameters
    /// are listed in docs/degradation.md).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Print one JSON object: `settlement_mm`, `force_kn`, `cycles` and the
    /// law with every parameter.
    #[arg(long)]
    json: bool,
}

/// Runs `degrade`; returns the exit code.
pub fn run(args: &DegradeArgs) -> Result<u8, Failure> {
    match &args.action {
        Some(DegradeAction::Law(a)) => law(a),
        None => run_loop(args),
    }
}

/// `degrade SCENARIO --out DIR`.
fn run_loop(args: &DegradeArgs) -> Result<u8, Failure> {
    let Some(out) = &args.out else {
        return Err(Failure::bad_input(
            "degrade: --out DIR is required (the loop's folder), e.g. `railvti degrade samples/degradation-weld.toml --out runs/weld`",
        ));
    };
    let logged_steps = parse_log_steps(&args.log_steps)?;
    let (scenario, text, source) = args.input.load()?;
    if scenario.degradation.is_none() {
        return Err(Failure::bad_input(format!(
            "{source}: no [degradation] table: the loop needs its settlement law and traffic (docs/degradation.md)"
        )));
    }
    let options = DegradeOptions {
        logged_steps,
        source: ScenarioSource {
            text,
            source,
            overrides: args.input.set.clone(),
        },
    };
    let quiet = args.quiet;
    let mut on_step = |r: &LoopStep| {
        if !quiet {
            eprintln!("{}", step_line(r));
        }
    };
    let result = degrade(&scenario, out, &options, &mut on_step).map_err(|e| {
        let message = format!("degrade: {e}");
        if e.is_bad_input() {
            Failure::bad_input(message)
        } else {
            Failure::run_failed(message)
        }
    })?;
    if result.resumed_steps > 0 && !quiet {
        if result.resumed_steps == result.steps.len() {
            eprintln!(
                "{} holds this loop, finished: nothing to run",
                out.display()
            );
        } else {
            eprintln!(
                "resumed {}: {} steps were already done",
                out.display(),
                result.resumed_steps
            );
        }
    }
    let last = result
        .steps
        .last()
        .ok_or_else(|| Failure::run_failed("degrade: the loop ran no step"))?;
    let first = &result.steps[0];
    let (max_mm, at_m) = last.settlement_mm.iter().zip(&last.sleeper_x_m).fold(
        (0.0, f64::NAN),
        |(m, x), (&s, &xs)| if s > m { (s, xs) } else { (m, x) },
    );
    let hanging = last.void_mm.iter().filter(|v| v.is_some()).count();
    let peak = |r: &LoopStep| r.max_contact_force_kn.iter().copied().fold(0.0, f64::max);
    if args.json {
        let out = serde_json::json!({
            "steps": result.steps.len(),
            "resumed_steps": result.resumed_steps,
            "axle_passes": last.axle_passes_before,
            "mgt": last.mgt_before,
            "max_settlement_mm": max_mm,
            "max_settlement_at_m": at_m,
            "hanging_sleepers": hanging,
            "first_max_contact_force_kn": peak(first),
            "last_max_contact_force_kn": peak(last),
            "out": out,
            "log": result.log,
            "logs": result.logs,
        });
        println!("{out}");
    } else {
        println!(
            "{} steps, {} axle passes ({:.4} MGT): largest settlement {max_mm:.3} mm at {at_m} m, {hanging} sleepers hanging; peak contact force {:.2} kN -> {:.2} kN",
            result.steps.len(),
            last.axle_passes_before,
            last.mgt_before,
            peak(first),
            peak(last)
        );
        println!(
            "the loop: {} (its record: {})",
            result.log.display(),
            out.join("degradation.jsonl").display()
        );
        for l in &result.logs {
            println!("passage log: {}", l.display());
        }
    }
    Ok(super::EXIT_OK)
}

/// One step as a line for stderr.
fn step_line(r: &LoopStep) -> String {
    let largest = r.settlement_mm.iter().copied().fold(0.0, f64::max);
    let hanging = r.void_mm.iter().filter(|v| v.is_some()).count();
    let peak = r.max_contact_force_kn.iter().copied().fold(0.0, f64::max);
    format!(
        "step {:>4}: {:>12} axle passes ({:.4} MGT), largest settlement {largest:.3} mm, {hanging} hanging, peak contact force {peak:.2} kN; next {} axle passes",
        r.step, r.axle_passes_before, r.mgt_before, r.axle_passes
    )
}

/// `--log-steps`: step numbers and `last`, or `none`.
fn parse_log_steps(list: &str) -> Result<LoggedSteps, Failure> {
    let mut out = LoggedSteps::default();
    if list.trim() == "none" {
        return Ok(out);
    }
    for item in list.split(',').map(str::trim) {
        match item {
            "last" => out.last = true,
            n => out.steps.push(n.parse::<usize>().map_err(|_| {
                Failure::bad_input(format!(
                    "--log-steps {list}: `{n}` is not a step number: expected step numbers and `last`, comma-separated, or `none`"
                ))
            })?),
        }
    }
    Ok(out)
}

/// The largest count accepted (whole numbers are exact in f64 below 2^53).
const MAX_CYCLES: f64 = 1e15;

fn law(args: &LawArgs) -> Result<u8, Failure> {
    if !(args.force_kn.is_finite() && args.force_kn >= 0.0) {
        return Err(Failure::bad_input(format!(
            "--force-kn = {}: expected a force >= 0 (kN)",
            args.force_kn
        )));
    }
    let c = args.cycles;
    if !((0.0..=MAX_CYCLES).contains(&c) && c.fract() == 0.0) {
        return Err(Failure::bad_input(format!(
            "--cycles = {c}: expected a whole number in [0, 1e15]"
        )));
    }
    let law = parse_law(&args.law, &args.set)?;
    let mut sleeper = SleeperHistory::new(&law).map_err(|b| {
        Failure::bad_input(format!(
            "law {}: {} = {}: expected {}",
            law.name(),
            b.parameter,
            b.value,
            b.expected
        ))
    })?;
    let settlement_mm = sleeper.advance(&[args.force_kn], c);
    let resolved = sleeper.law();
    if args.json {
        let out = serde_json::json!({
            "settlement_mm": settlement_mm,
            "force_kn": args.force_kn,
            "cycles": c,
            "law": resolved,
        });
        println!("{out}");
    } else {
        println!(
            "{}: {settlement_mm:.6} mm after {c} cycles of {} kN",
            resolved.name(),
            args.force_kn
        );
        let parameters = toml::to_string(resolved).unwrap_or_default();
        for line in parameters.lines().filter(|l| !l.starts_with("law ")) {
            println!("  {line}");
        }
    }
    Ok(super::EXIT_OK)
}

/// The law `name` with the `--set` parameters: an unknown law names it, a
/// `--set` the law refuses alone (an unknown key, a value of the wrong type)
/// is named as given, and a missing parameter is named by the law.
fn parse_law(name: &str, sets: &[String]) -> Result<SettlementLaw, Failure> {
    let mut overrides = Vec::with_capacity(sets.len());
    for s in sets {
        let (key, value) = parse_override(s).map_err(Failure::bad_input)?;
        if key == "law" {
            return Err(Failure::bad_input(format!(
                "--set {s}: the law is given with --law"
            )));
        }
        overrides.push((s, key, value));
    }
    let table = |only: Option<usize>| -> Result<toml::Table, Failure> {
        let mut t = toml::Table::new();
        t.insert("law".into(), toml::Value::String(name.into()));
        for (i, (s, key, value)) in overrides.iter().enumerate() {
            if only.is_none_or(|o| o == i) {
                apply_override(&mut t, key, value.clone())
                    .map_err(|e| Failure::bad_input(format!("--set {s}: {e}")))?;
            }
        }
        Ok(t)
    };
    let parse = |t: toml::Table| t.try_into::<SettlementLaw>().map_err(|e| e.to_string());
    // the law alone, without any --set
    let alone = parse(table(Some(usize::MAX))?);
    if let Err(e) = &alone
        && !e.contains("missing field")
    {
        return Err(Failure::bad_input(format!("--law {name}: {}", e.trim())));
    }
    match parse(table(None)?) {
        Ok(law) => Ok(law),
        Err(e) => {
            for (i, (s, _, _)) in overrides.iter().enumerate() {
                if let Err(solo) = parse(table(Some(i))?)
                    && !solo.contains("missing field")
                {
                    return Err(Failure::bad_input(format!(
                        "--set {s}: {} (law {name})",
                        solo.trim()
                    )));
                }
            }
            Err(Failure::bad_input(format!(
                "--law {name}: {} (parameters are given with --set KEY=VALUE)",
                e.trim()
            )))
        }
    }
}
