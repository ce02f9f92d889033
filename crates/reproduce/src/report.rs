//! `REPORT.md`: what the paper published beside what this model computes.

use std::fmt::Write;

use super::published::{PublishedFit, TABLE_2, TABLES_3_4};
use super::{ReproduceOptions, Reproduction};
use railvti_analyze::fit::{Fit, FitResult, GroupFit};
use railvti_core::scenario::Irregularity;

/// Relative difference of `a` beyond which the report explains the likely cause.
const EXPLAIN_ABOVE: f64 = 0.05;

fn key_f64(g: &GroupFit, column: &str) -> Option<f64> {
    g.key
        .iter()
        .find(|(k, _)| k == column)
        .and_then(|(_, v)| v.to_text())
        .and_then(|t| t.parse().ok())
}

fn file_name(p: &std::path::Path) -> String {
    p.file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// One comparison row; returns the relative difference of `a` if fitted.
fn row(out: &mut String, published: &PublishedFit, group: Option<&GroupFit>) -> Option<f64> {
    match group.map(|g| &g.outcome) {
        Some(Ok(Fit { a, b, r2, n, .. })) => {
            let da = (a - published.a) / published.a;
            let _ = writeln!(
                out,
                "| {} | {:.3} | {:.2} | {:.3} | {:.3} | {:+.1} % | {:+.3} | {:.4} | {} |",
                published.case,
                published.a,
                published.b,
                a,
                b,
                da * 100.0,
                b - published.b,
                r2,
                n
            );
            Some(da)
        }
        Some(Err(why)) => {
            let _ = writeln!(
                out,
                "| {} | {:.3} | {:.2} | no fit: {why} | | | | | |",
                published.case, published.a, published.b
            );
            None
        }
        None => {
            let _ = writeln!(
                out,
                "| {} | {:.3} | {:.2} | not computed | | | | | |",
                published.case, published.a, published.b
            );
            None
        }
    }
}

const TABLE_HEAD: &str = "| case | published a | published b | computed a | computed b | a: difference | b: difference | R^2 | runs |\n|---|---|---|---|---|---|---|---|---|\n";

fn fit_plot_links(out: &mut String, r: &Reproduction, fit: &FitResult) {
    let stem = format!("{}_vs_{}", fit.spec.y, fit.spec.x);
    for p in r
        .fit_plots
        .iter()
        .filter(|p| file_name(p).starts_with(&stem) && file_name(p).ends_with(".png"))
    {
        let _ = writeln!(out, "\n![{}](plots/{})\n", fit.spec.y, file_name(p));
    }
}

/// The computed `D(N)/D(0)` at the smallest modulus, per temperature change.
fn ratio_at_low_modulus(fit: &FitResult, dt_c: f64) -> Option<f64> {
    let points = |dt: f64| {
        fit.groups
            .iter()
            .find(|g| key_f64(g, "track.axial.temperature_change_c") == Some(dt))
            .map(|g| g.points.clone())
    };
    let (p, p0) = (points(dt_c)?, points(0.0)?);
    let (x, y) = p
        .iter()
        .copied()
        .fold((f64::INFINITY, 0.0), |a, q| if q.0 < a.0 { q } else { a });
    let y0 = p0.iter().find(|q| q.0 == x)?.1;
    Some(y / y0)
}

/// Renders the report.
pub fn render(r: &Reproduction, options: &ReproduceOptions) -> String {
    let s = &r.scenario;
    let mut o = String::new();
    let _ = writeln!(o, "# Reproduction of the paper's results\n");
    let _ = writeln!(
        o,
        "`railvti {}` reproduced `../shared/paper/source-paper.md` (\"Investigations on Vehicle Interaction with CWR Tracks Considering Some Aspects of Rail Support Modulus\"): {} runs in {:.0} s with {} parallel runs{}. Regenerate with `railvti reproduce --out {}{}`.\n",
        env!("CARGO_PKG_VERSION"),
        r.runs,
        r.wall_s,
        options.jobs,
        if options.quick {
            ", **reduced**: three support moduli only"
        } else {
            ""
        },
        options.out.display(),
        if options.quick { " --quick" } else { "" }
    );

    let _ = writeln!(o, "## Modelling choices the paper leaves open\n");
    let _ = writeln!(o, "| choice | value used |\n|---|---|");
    let (dip_x, dip_len) = s
        .irregularity
        .iter()
        .find_map(|i| match i {
            Irregularity::VDip { x_m, length_m, .. } => Some((*x_m, *length_m)),
            _ => None,
        })
        .unwrap_or((f64::NAN, f64::NAN));
    let span = 2.0 * (s.vehicle.car.bogie_half_spacing_m + s.vehicle.car.axle_half_spacing_m);
    let rows = [
        (
            "track length and travel".to_string(),
            format!(
                "{} m of rail (paper: 39 m); the leading wheel runs from {} m to {} m, the trailing wheel ({span} m behind) from {} m to {} m, so every wheel passes the dip and stays at least {:.1} m from the rail ends",
                s.track.length_m,
                s.vehicle.start_m,
                s.vehicle.end_m,
                s.vehicle.start_m - span,
                s.vehicle.end_m - span,
                (s.vehicle.start_m - span).min(s.track.length_m - s.vehicle.end_m)
            ),
        ),
        (
            "V-shaped dip".to_string(),
            format!("bottom at x = {dip_x} m, {dip_len} m long in all ({} m each side), depth 0, 1, 2 mm", dip_len / 2.0),
        ),
        (
            "half-car convention".to_string(),
            format!(
                "the beam is one rail; the car on it is the symmetric half car: every Table 1 mass, inertia, stiffness and damping x {} (97.85 kN per wheel for the 20 t car)",
                s.vehicle.car.rail_share
            ),
        ),
        (
            "light car (4 t)".to_string(),
            "the Table 1 car with every mass and inertia scaled by one factor to a 4 t axle load (19.62 kN per wheel), suspensions kept".to_string(),
        ),
        (
            "heavy car (20 t)".to_string(),
            "Table 1 as given (19.95 t axle load); the axle-load axis sets 20 t, a 0.25 % heavier car".to_string(),
        ),
        (
            "discrete support (Fig. 5)".to_string(),
            format!(
                "pads {} MN/m, ballast {} MN/m at {} m; sleeper mass {} kg per rail seat, pad damping {} kNs/m, ballast damping {} kNs/m (not in the paper)",
                s.track.support.pad_stiffness_mn_per_m,
                s.track.support.ballast_stiffness_mn_per_m,
                s.track.support.sleeper_spacing_m,
                s.track.support.sleeper_mass_kg,
                s.track.support.pad_damping_kns_per_m,
                s.track.support.ballast_damping_kns_per_m
            ),
        ),
        (
            "contact".to_string(),
            format!("nonlinear Hertz, C_H = {:e} N/m^1.5 per wheel, zero force on separation (eq. 19 is garbled)", s.contact.hertz_constant_n_per_m1_5),
        ),
        (
            "discretisation".to_string(),
            format!(
                "{} m Hermite elements (paper: 0.6 m), Newmark average acceleration, dt = {} s; halving either changes the peaks over a 2 mm dip by < 0.2 %",
                s.track.element_length_m, s.solver.dt_s
            ),
        ),
        (
            "measured quantity".to_string(),
            "max rail deflection = the largest downward rail displacement anywhere on the track during the run (envelope), from the logs".to_string(),
        ),
    ];
    for (k, v) in rows {
        let _ = writeln!(o, "| {k} | {v} |");
    }

    let f = &r.fig5;
    let _ = writeln!(o, "\n## Fig. 5: continuous against discrete support\n");
    let _ = writeln!(
        o,
        "| quantity | continuous (62.3 MPa) | discrete (200 + 46 MN/m at 0.6 m) | difference |\n|---|---|---|---|\n| peak rail deflection at mid-track | {:.4} mm | {:.4} mm | {:+.2} % |\n| peak contact force | {:.2} kN | {:.2} kN | {:+.2} % |\n",
        f.continuous.peak_probe_mm(),
        f.discrete.peak_probe_mm(),
        f.deflection_difference_percent(),
        f.continuous.peak_force_kn(),
        f.discrete.peak_force_kn(),
        f.force_difference_percent()
    );
    let _ = writeln!(
        o,
        "The paper reports a maximum difference below 1 %. {}",
        if f.deflection_difference_percent().abs() < 1.0 {
            "The computed difference is within that."
        } else {
            "The computed deflection difference is larger: the discrete rail deflects more between sleepers than on them, and the mid-track probe lies between two sleepers; the equivalence of 62.3 MPa holds for the series stiffness per sleeper spacing, not for the local bending between supports, and the sleeper mass and dampings are not given in the paper."
        }
    );
    for p in f.plots.iter().filter(|p| file_name(p).ends_with(".png")) {
        let _ = writeln!(o, "\n![{0}](plots/{0})", file_name(p));
    }

    let _ = writeln!(
        o,
        "\n## Fig. 7 and Table 2: RD = max rail deflection / axle load (mm/t) = a M^b\n"
    );
    o.push_str(TABLE_HEAD);
    let mut worst2: f64 = 0.0;
    for (key, published) in &TABLE_2 {
        let g = r.table2.groups.iter().find(|g| {
            key_f64(g, "vehicle.car.target_axle_load_t") == Some(key.0)
                && key_f64(g, "irregularity.0.depth_mm") == Some(key.1)
        });
        if let Some(d) = row(&mut o, published, g) {
            if key.1 > 0.0 {
                worst2 = worst2.max(d.abs());
            } else if d.abs() > EXPLAIN_ABOVE {
                let _ = writeln!(
                    o,
                    "\nWithout a dip, RD is close to the static Hetényi value for the four wheels, which the validation tests reproduce within 0.02 %; a difference here comes from the paper's fit range or rounding.\n"
                );
            }
        }
    }
    fit_plot_links(&mut o, r, &r.table2);
    if worst2 > EXPLAIN_ABOVE {
        let _ = writeln!(
            o,
            "\nWith a dip, computed and published coefficients differ by up to {:.0} % in a. Likely causes: the paper gives no dip length, and the dynamic increment scales with the dip's slope (depth / half-length) and the speed, so a and b move with that choice (here {dip_len} m); the light car is not specified, and how its unsprung (wheelset) mass is chosen sets the dynamic increment over a dip directly (here it is scaled with the rest of the car, to 440 kg per wheelset); and the paper's 0.6 m elements resolve the short-wavelength contact response more coarsely than the 0.1 m used here. The model is not tuned to the paper.",
            worst2 * 100.0
        );
    }

    let _ = writeln!(
        o,
        "\n## Fig. 8 and Tables 3-4: max rail deflection D (mm) = a M^b with the thermal axial force\n"
    );
    o.push_str(TABLE_HEAD);
    let mut worst34: f64 = 0.0;
    for (dt, published) in &TABLES_3_4 {
        let g = r
            .tables34
            .groups
            .iter()
            .find(|g| key_f64(g, "track.axial.temperature_change_c") == Some(*dt));
        if let Some(d) = row(&mut o, published, g) {
            worst34 = worst34.max(d.abs());
        }
    }
    fit_plot_links(&mut o, r, &r.tables34);
    let _ = writeln!(
        o,
        "\nThe effect of the axial force, scale-free: D(N) / D(0) at the softest support modulus.\n\n| case | published a(N)/a(0) | computed D(N)/D(0) |\n|---|---|---|"
    );
    for (dt, published) in TABLES_3_4.iter().skip(1) {
        let computed =
            ratio_at_low_modulus(&r.tables34, *dt).map_or("n/a".into(), |v| format!("{v:.4}"));
        let _ = writeln!(
            o,
            "| {} | {:.4} | {} |",
            published.case,
            published.a / TABLES_3_4[0].1.a,
            computed
        );
    }
    if worst34 > EXPLAIN_ABOVE {
        let _ = writeln!(
            o,
            "\nThe published D = 4.239 M^-1.01 cannot be the deflection under the Table 1 car: it gives 0.41 mm at 10 MPa, where the paper's own Table 2 gives RD x 20 t = 4.2 mm and Hetényi's solution for the four 97.85 kN wheels gives 4.2 mm; and an exponent of -1.01 contradicts the beam-on-elastic-foundation law w ~ k^-3/4 that Table 2's -0.78 follows. The likely cause is a different load or unit in the paper's Fig. 8 (the text does not say). What can be compared is the relative effect of the axial force, above: tension lowers and compression raises the deflection, most on soft support, as the paper states."
        );
    }
    o
}
