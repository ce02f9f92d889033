//! `[degradation]`: the law's parameters, the traffic and the loop's step.

use super::{ScenarioError, positive};
use crate::scenario::{Degradation, Scenario, traffic_scenario};

/// Most axle passes a loop may be given (a bound on what a number can mean).
pub const MAX_AXLE_PASSES: f64 = 1e12;

/// Refuses a `[degradation]` that cannot mean what it says.
pub(super) fn check(s: &Scenario, d: &Degradation) -> Result<(), ScenarioError> {
    d.settlement.check().map_err(|b| {
        ScenarioError::invalid(
            format!("degradation.settlement.{}", b.parameter),
            b.value,
            b.expected,
        )
    })?;
    for (i, z) in d.zones.iter().enumerate() {
        let field = |name: &str| format!("degradation.zones.{i}.{name}");
        if !(z.from_m.is_finite() && z.from_m >= 0.0) {
            return Err(ScenarioError::invalid(
                field("from_m"),
                z.from_m,
                "a chainage >= 0 (m)",
            ));
        }
        if !(z.to_m.is_finite() && z.to_m >= z.from_m) {
            return Err(ScenarioError::invalid(
                field("to_m"),
                z.to_m,
                format!("a chainage >= from_m = {} (m)", z.from_m),
            ));
        }
        z.settlement.check().map_err(|b| {
            ScenarioError::invalid(
                field(&format!("settlement.{}", b.parameter)),
                b.value,
                b.expected,
            )
        })?;
    }
    match (d.axle_passes, d.mgt) {
        (Some(n), None) => {
            if !(n.is_finite() && n > 0.0 && n <= MAX_AXLE_PASSES) {
                return Err(ScenarioError::invalid(
                    "degradation.axle_passes",
                    n,
                    format!("a number of axle passes in (0, {MAX_AXLE_PASSES:e}]"),
                ));
            }
        }
        (None, Some(t)) => positive("degradation.mgt", t)?,
        (a, m) => {
            return Err(ScenarioError::invalid(
                "degradation",
                format!("axle_passes = {a:?}, mgt = {m:?}"),
                "exactly one of axle_passes and mgt",
            ));
        }
    }
    let m = d.max_increment_mm;
    if !(m.is_finite() && m > 0.0 && m <= 10.0) {
        return Err(ScenarioError::invalid(
            "degradation.max_increment_mm",
            m,
            "a settlement increment in (0, 10] mm",
        ));
    }
    if !(1..=100_000).contains(&d.max_steps) {
        return Err(ScenarioError::invalid(
            "degradation.max_steps",
            d.max_steps,
            "1 to 100000 loop steps",
        ));
    }
    let mut total = 0.0;
    for (i, t) in d.traffic.iter().enumerate() {
        if !(t.share.is_finite() && t.share > 0.0 && t.share <= 1.0) {
            return Err(ScenarioError::invalid(
                format!("degradation.traffic.{i}.share"),
                t.share,
                "a share of the axle passes in (0, 1]",
            ));
        }
        total += t.share;
        let v = traffic_scenario(s, i, t)?;
        super::validate(&v).map_err(|e| match e {
            ScenarioError::Invalid {
                field,
                value,
                expected,
            } => ScenarioError::invalid(
                format!("{field} (degradation.traffic.{i})"),
                value,
                expected,
            ),
            other => other,
        })?;
    }
    if !d.traffic.is_empty() && (total - 1.0).abs() > 1e-9 {
        return Err(ScenarioError::invalid(
            "degradation.traffic",
            format!("shares adding up to {total}"),
            "shares adding up to 1",
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::scenario::{DEFAULT_MAX_INCREMENT_MM, Scenario};
    use crate::settlement::SettlementLaw;

    fn parse(text: &str) -> Result<Scenario, String> {
        Scenario::from_toml(text, "d.toml").map_err(|e| e.to_string())
    }

    #[test]
    fn a_degradation_table_takes_its_defaults_and_round_trips() {
        let s = parse("[degradation]\naxle_passes = 1e6\n").unwrap();
        let d = s.degradation.as_ref().unwrap();
        assert_eq!(d.settlement, SettlementLaw::default());
        assert_eq!(d.max_increment_mm, DEFAULT_MAX_INCREMENT_MM);
        assert_eq!(d.traffic_or_own().len(), 1);
        let text = toml::to_string(&s).unwrap();
        assert_eq!(parse(&text).unwrap(), s);
        // without the table nothing is written
        assert!(
            !toml::to_string(&Scenario::default())
                .unwrap()
                .contains("degradation")
        );
    }

    #[test]
    fn a_traffic_mix_gets_its_overrides_and_names() {
        let s = parse(
            "[degradation]\nmgt = 10.0\n[[degradation.traffic]]\nshare = 0.25\nset = [\"vehicle.speed_kmh=80\"]\n\
             [[degradation.traffic]]\nname = \"fast\"\nshare = 0.75\n",
        )
        .unwrap();
        let d = s.degradation.as_ref().unwrap();
        let t = d.traffic_or_own();
        assert_eq!(
            (t[0].name.as_str(), t[1].name.as_str()),
            ("traffic.0", "fast")
        );
        let slow = crate::scenario::traffic_scenario(&s, 0, &t[0]).unwrap();
        assert_eq!(slow.vehicle.speed_kmh, 80.0);
        assert_eq!(slow.degradation, None);
    }

    #[test]
    fn impossible_degradations_are_refused_naming_the_field() {
        for (body, want) in [
            (
                "axle_passes = 0",
                "degradation.axle_passes = 0: expected a number of axle passes",
            ),
            ("mgt = -1", "degradation.mgt = -1"),
            ("max_increment_mm = 0", "degradation"),
            (
                "axle_passes = 1e6\nmgt = 3",
                "exactly one of axle_passes and mgt",
            ),
            (
                "max_increment_mm = 0.1",
                "exactly one of axle_passes and mgt",
            ),
            (
                "axle_passes = 1e6\nmax_increment_mm = 0",
                "degradation.max_increment_mm = 0: expected a settlement increment in (0, 10] mm",
            ),
            (
                "axle_passes = 1e6\nmax_steps = 0",
                "degradation.max_steps = 0",
            ),
            (
                "axle_passes = 1e6\n[degradation.settlement]\nlaw = \"varandas\"\nbeta = -1",
                "degradation.settlement.beta = -1",
            ),
            (
                "axle_passes = 1e6\n[degradation.settlement]\nlaw = \"sato\"\ngamma_mm = 1",
                "missing field",
            ),
            (
                "axle_passes = 1e6\n[[degradation.traffic]]\nshare = 0.5\n",
                "degradation.traffic = shares adding up to 0.5: expected shares adding up to 1",
            ),
            (
                "axle_passes = 1e6\n[[degradation.traffic]]\nshare = 1.5\n",
                "degradation.traffic.0.share = 1.5",
            ),
            (
                "axle_passes = 1e6\n[[degradation.traffic]]\nshare = 1\nset = [\"vehicle.speed_kmh=-5\"]\n",
                "vehicle.speed_kmh (degradation.traffic.0) = -5",
            ),
            (
                "axle_passes = 1e6\n[[degradation.traffic]]\nshare = 1\nset = [\"vehicle.speedo=5\"]\n",
                "degradation.traffic.0.set.0 = \"vehicle.speedo=5\"",
            ),
            ("axle_passes = 1e6\nrate = 2", "unknown field `rate`"),
        ] {
            let e = parse(&format!("[degradation]\n{body}\n")).unwrap_err();
            assert!(e.contains(want), "{body}: `{e}` should contain `{want}`");
        }
    }
}
