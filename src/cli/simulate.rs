//! `railvti simulate`: run one scenario, print its peaks.

use railvti::{Model, RunStatus, Summary, SummaryObserver, simulate};

use super::{EXIT_INTERRUPTED, Failure, ScenarioInput};

/// Arguments of `simulate`.
#[derive(clap::Args, Debug)]
pub struct SimulateArgs {
    #[command(flatten)]
    input: ScenarioInput,
    /// Print the summary as one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

/// Runs the scenario and prints the summary; returns the exit code.
pub fn run(args: &SimulateArgs) -> Result<u8, Failure> {
    let (scenario, _text, _source) = args.input.load()?;
    let model = Model::build(&scenario).map_err(|e| Failure::bad_input(format!("invalid scenario: {e}")))?;
    let mut peaks = SummaryObserver::new();
    let outcome = simulate(&model, &mut [&mut peaks], None).map_err(|e| Failure::run_failed(e.to_string()))?;
    let summary = peaks.summary;
    if args.json {
        println!("{}", serde_json::to_string(&summary).map_err(|e| Failure::run_failed(e.to_string()))?);
    } else {
        print_human(&summary);
    }
    match outcome.status {
        RunStatus::Complete => Ok(0),
        RunStatus::Interrupted => Ok(EXIT_INTERRUPTED),
        RunStatus::Diverged { t_s, reason } => Err(Failure::run_failed(format!("the run diverged at t = {t_s:.6} s: {reason}"))),
    }
}

fn print_human(s: &Summary) {
    println!("railvti {}  scenario `{}`: {}", env!("CARGO_PKG_VERSION"), s.name, s.status);
    println!(
        "  max rail deflection  {:8.4} mm  at x = {:.2} m, t = {:.4} s   (RD = {:.4} mm/t at {:.2} t axle load)",
        s.max_rail_deflection_mm, s.max_rail_deflection_x_m, s.max_rail_deflection_t_s, s.rd_mm_per_t, s.axle_load_t
    );
    println!(
        "  contact force        max {:8.2} kN ({} at t = {:.4} s), min {:.2} kN; static {:.2} kN",
        s.max_contact_force_kn, s.max_contact_force_wheel, s.max_contact_force_t_s, s.min_contact_force_kn, s.static_wheel_load_kn
    );
    println!("  dynamic factor       {:8.4}      separations {}", s.dynamic_factor, s.separations);
    println!(
        "  {} DOFs x {} steps in {:.3} s ({:.1} M DOF-steps/s)",
        s.dofs,
        s.steps,
        s.wall_s,
        s.dof_steps_per_s / 1e6
    );
}
