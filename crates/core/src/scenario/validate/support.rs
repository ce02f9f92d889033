//! Checks of the track's support along the line and of its rail joints
//! (`track.support`, `track.joints`); every error names the field, the value
//! and what was expected. The CSV files are checked when the model reads them.

use super::{ScenarioError, divides, non_negative, positive};
use crate::scenario::{SupportKind, Track};

/// Largest void under a sleeper (mm): beyond any displacement of a track.
pub const MAX_VOID_MM: f64 = 1000.0;

/// Whether the line has sleepers anywhere: discrete support, or a discrete
/// section.
pub(super) fn has_sleepers(t: &Track) -> bool {
    t.support.kind == SupportKind::Discrete
        || t.support
            .sections
            .iter()
            .any(|s| s.kind == Some(SupportKind::Discrete))
}

/// Checks `t.support` and `t.joints`; returns the softest support modulus
/// the scenario gives (Pa; sleepers by their pad and ballast in series), for
/// the buckling check.
pub(super) fn check(t: &Track) -> Result<f64, ScenarioError> {
    let sp = &t.support;
    let has_sleepers = has_sleepers(t);
    let mut softest = f64::INFINITY;
    if sp.kind == SupportKind::Continuous {
        positive("track.support.modulus_mpa", sp.modulus_mpa)?;
        softest = sp.modulus_mpa * 1e6;
    }
    non_negative("track.support.damping_kns_per_m2", sp.damping_kns_per_m2)?;

    // stretches: sections and ramps, each in order, within the track
    let stretch = |field: String, from: f64, to: f64, previous_end: f64| {
        if !(from.is_finite() && from >= previous_end && from >= 0.0) {
            return Err(ScenarioError::invalid(
                format!("{field}.from_m"),
                from,
                format!(
                    "a chainage >= 0 and >= the end of the one before ({previous_end} m): in order, not overlapping"
                ),
            ));
        }
        if !(to.is_finite() && to > from && to <= t.length_m) {
            return Err(ScenarioError::invalid(
                format!("{field}.to_m"),
                to,
                format!("a chainage in ({from}, track.length_m = {}] m", t.length_m),
            ));
        }
        Ok(())
    };
    let mut previous_end = f64::NEG_INFINITY;
    for (i, sec) in sp.sections.iter().enumerate() {
        let field = format!("track.support.sections.{i}");
        stretch(field.clone(), sec.from_m, sec.to_m, previous_end)?;
        if sec.kind.unwrap_or(SupportKind::Continuous) == SupportKind::Continuous {
            positive(&format!("{field}.modulus_mpa"), sec.modulus_mpa)?;
            softest = softest.min(sec.modulus_mpa * 1e6);
        }
        if let Some(c) = sec.damping_kns_per_m2 {
            non_negative(&format!("{field}.damping_kns_per_m2"), c)?;
        }
        previous_end = sec.to_m;
    }
    let mut previous_end = f64::NEG_INFINITY;
    for (i, r) in sp.ramps.iter().enumerate() {
        let field = format!("track.support.ramps.{i}");
        stretch(field.clone(), r.from_m, r.to_m, previous_end)?;
        positive(&format!("{field}.from_modulus_mpa"), r.from_modulus_mpa)?;
        positive(&format!("{field}.to_modulus_mpa"), r.to_modulus_mpa)?;
        if let Some(c) = r.damping_kns_per_m2 {
            non_negative(&format!("{field}.damping_kns_per_m2"), c)?;
        }
        softest = softest.min(r.from_modulus_mpa.min(r.to_modulus_mpa) * 1e6);
        previous_end = r.to_m;
    }

    if has_sleepers {
        positive("track.support.sleeper_spacing_m", sp.sleeper_spacing_m)?;
        if !divides(t.element_length_m, sp.sleeper_spacing_m) {
            return Err(ScenarioError::invalid(
                "track.element_length_m",
                t.element_length_m,
                format!(
                    "a length that divides track.support.sleeper_spacing_m = {} (sleepers sit on nodes)",
                    sp.sleeper_spacing_m
                ),
            ));
        }
        non_negative("track.support.first_sleeper_m", sp.first_sleeper_m)?;
        let on_node = (sp.first_sleeper_m / t.element_length_m).round() * t.element_length_m;
        if sp.first_sleeper_m > t.length_m
            || (on_node - sp.first_sleeper_m).abs() > 1e-6 * t.element_length_m.max(1.0)
        {
            return Err(ScenarioError::invalid(
                "track.support.first_sleeper_m",
                sp.first_sleeper_m,
                format!(
                    "a node position (a multiple of track.element_length_m = {}) within the track",
                    t.element_length_m
                ),
            ));
        }
        positive(
            "track.support.pad_stiffness_mn_per_m",
            sp.pad_stiffness_mn_per_m,
        )?;
        positive(
            "track.support.ballast_stiffness_mn_per_m",
            sp.ballast_stiffness_mn_per_m,
        )?;
        positive("track.support.sleeper_mass_kg", sp.sleeper_mass_kg)?;
        non_negative(
            "track.support.pad_damping_kns_per_m",
            sp.pad_damping_kns_per_m,
        )?;
        non_negative(
            "track.support.ballast_damping_kns_per_m",
            sp.ballast_damping_kns_per_m,
        )?;
        let kp = sp.pad_stiffness_mn_per_m;
        let kb = sp.ballast_stiffness_mn_per_m;
        softest = softest.min(kp * kb / (kp + kb) / sp.sleeper_spacing_m * 1e6);
    } else if !sp.sleepers.is_empty() || sp.sleepers_csv.is_some() || sp.voids_csv.is_some() {
        let field = if !sp.sleepers.is_empty() {
            "track.support.sleepers"
        } else if sp.sleepers_csv.is_some() {
            "track.support.sleepers_csv"
        } else {
            "track.support.voids_csv"
        };
        return Err(ScenarioError::invalid(
            field,
            "values for sleepers",
            "a line with sleepers (track.support.kind = \"discrete\" or a discrete section)",
        ));
    }
    for (i, r) in sp.sleepers.iter().enumerate() {
        let field = |name: &str| format!("track.support.sleepers.{i}.{name}");
        if !(r.from_m.is_finite() && r.from_m >= 0.0) {
            return Err(ScenarioError::invalid(
                field("from_m"),
                r.from_m,
                "a chainage >= 0",
            ));
        }
        if !(r.to_m.is_finite() && r.to_m >= r.from_m) {
            return Err(ScenarioError::invalid(
                field("to_m"),
                r.to_m,
                format!("a chainage >= from_m = {}", r.from_m),
            ));
        }
        if r.from_m > t.length_m {
            return Err(ScenarioError::invalid(
                field("from_m"),
                r.from_m,
                format!(
                    "a chainage on the line, 0 to track.length_m = {} m (the range from {} to {} m lies beyond it)",
                    t.length_m, r.from_m, r.to_m
                ),
            ));
        }
        if let Some(v) = r.pad_stiffness_mn_per_m {
            positive(&field("pad_stiffness_mn_per_m"), v)?;
        }
        if let Some(v) = r.sleeper_mass_kg {
            positive(&field("sleeper_mass_kg"), v)?;
        }
        for (name, v) in [
            ("pad_damping_kns_per_m", r.pad_damping_kns_per_m),
            ("ballast_stiffness_mn_per_m", r.ballast_stiffness_mn_per_m),
            ("ballast_damping_kns_per_m", r.ballast_damping_kns_per_m),
        ] {
            if let Some(v) = v {
                non_negative(&field(name), v)?;
            }
        }
        if let Some(v) = r.void_mm
            && !(v.is_finite() && (0.0..=MAX_VOID_MM).contains(&v))
        {
            return Err(ScenarioError::invalid(
                field("void_mm"),
                v,
                format!("a void depth in [0, {MAX_VOID_MM}] mm"),
            ));
        }
    }

    let mut previous_end = f64::NEG_INFINITY;
    for (i, j) in t.joints.iter().enumerate() {
        let field = |name: &str| format!("track.joints.{i}.{name}");
        if !(j.length_m.is_finite() && j.length_m >= t.element_length_m && j.length_m <= 10.0) {
            return Err(ScenarioError::invalid(
                field("length_m"),
                j.length_m,
                format!(
                    "a length in [track.element_length_m = {}, 10] m (whole elements are reduced)",
                    t.element_length_m
                ),
            ));
        }
        let from = j.x_m - 0.5 * j.length_m;
        if !(j.x_m.is_finite()
            && from >= previous_end
            && from >= 0.0
            && j.x_m + 0.5 * j.length_m <= t.length_m)
        {
            return Err(ScenarioError::invalid(
                field("x_m"),
                j.x_m,
                format!(
                    "a chainage on the track with the joint's length inside it, after the joint before (ending at {previous_end} m)"
                ),
            ));
        }
        if !(j.bending_stiffness_factor.is_finite()
            && j.bending_stiffness_factor > 0.0
            && j.bending_stiffness_factor <= 1.0)
        {
            return Err(ScenarioError::invalid(
                field("bending_stiffness_factor"),
                j.bending_stiffness_factor,
                "a fraction of the rail's bending stiffness in (0, 1]",
            ));
        }
        if !(j.dip_mm.is_finite() && j.dip_mm.abs() <= 100.0) {
            return Err(ScenarioError::invalid(
                field("dip_mm"),
                j.dip_mm,
                "a dip depth in [-100, 100] mm",
            ));
        }
        positive(&field("dip_length_m"), j.dip_length_m)?;
        previous_end = j.x_m + 0.5 * j.length_m;
    }
    super::random_fields::check(t, has_sleepers)?;
    Ok(softest)
}
