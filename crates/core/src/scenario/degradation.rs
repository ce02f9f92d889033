//! `[degradation]`: what the degradation loop does with the scenario (issue
//! 32; `railvti simulate` runs the initial track and leaves it alone): the
//! settlement law, the traffic and the loop's adaptive step.
//!
//! ```toml
//! [degradation]
//! axle_passes = 1e6          # or mgt = 25.0 (million gross tonnes)
//! max_increment_mm = 0.1     # no sleeper settles more per loop step
//!
//! [degradation.settlement]
//! law = "varandas"           # its parameters beside it (crate::settlement)
//!
//! [[degradation.traffic]]    # none: the scenario's own vehicle, share 1
//! name = "fast"
//! share = 0.7
//! set = ["vehicle.speed_kmh=160"]
//! ```

use serde::{Deserialize, Serialize};

use crate::settlement::SettlementLaw;

/// The default largest settlement increment of a loop step (mm): half of
/// ROSE's 0.2 mm cap (`Nasrollahi` law), so that the convergence check
/// (halving it changes the final profile by less than 2 %) has room.
pub const DEFAULT_MAX_INCREMENT_MM: f64 = 0.1;

/// The default bound on the loop's steps.
pub const DEFAULT_MAX_STEPS: usize = 500;

/// `[degradation]`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Degradation {
    /// `[degradation.settlement]`: the law and its parameters (default:
    /// Varandas with the literature's values).
    #[serde(default)]
    pub settlement: SettlementLaw,
    /// The traffic in axle passes (exactly one of this and `mgt`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axle_passes: Option<f64>,
    /// The traffic in million gross tonnes: axle passes times the axle load
    /// (twice the static wheel load of the one-rail model, over g).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mgt: Option<f64>,
    /// Stretches whose ground settles by a law of their own (a bridge deck's
    /// ballast on concrete, another subgrade soil), by chainage, each
    /// sleeper taking the last zone that holds it; elsewhere `settlement`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub zones: Vec<SettlementZone>,
    /// The vehicles, each with its share of the axle passes; none: the
    /// scenario's own vehicle, share 1.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub traffic: Vec<Traffic>,
    /// The largest settlement of any sleeper in one loop step (mm): the
    /// adaptive step (`crate::settlement::step_axle_passes`).
    #[serde(default = "default_max_increment_mm")]
    pub max_increment_mm: f64,
    /// The most loop steps (a bound: the loop stops there and says so).
    #[serde(default = "default_max_steps")]
    pub max_steps: usize,
}

fn default_max_increment_mm() -> f64 {
    DEFAULT_MAX_INCREMENT_MM
}

fn default_max_steps() -> usize {
    DEFAULT_MAX_STEPS
}

/// `[[degradation.zones]]`: the sleepers `from_m <= x <= to_m` settle by
/// `settlement` instead of the loop's law.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SettlementZone {
    /// First chainage (m).
    pub from_m: f64,
    /// Last chainage (m, inclusive).
    pub to_m: f64,
    /// The zone's law and its parameters.
    pub settlement: SettlementLaw,
}

/// One vehicle of the traffic: the scenario with `set` applied.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Traffic {
    /// Its name in the loop's log (default `traffic.N`).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub name: String,
    /// Its share of the axle passes, in (0, 1]; the shares add up to 1.
    pub share: f64,
    /// `KEY=VALUE` overrides of the scenario, as `railvti simulate --set`
    /// takes them (its speed, its cars, `vehicle.kind`, ...).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub set: Vec<String>,
}

impl Degradation {
    /// The law of the sleeper at `x_m`: the last zone holding it, else the
    /// loop's.
    pub fn law_at(&self, x_m: f64) -> &SettlementLaw {
        self.zones
            .iter()
            .rev()
            .find(|z| (z.from_m..=z.to_m).contains(&x_m))
            .map_or(&self.settlement, |z| &z.settlement)
    }

    /// The traffic as the loop runs it: the given vehicles, or the
    /// scenario's own with share 1.
    pub fn traffic_or_own(&self) -> Vec<Traffic> {
        if self.traffic.is_empty() {
            vec![Traffic {
                name: "traffic.0".into(),
                share: 1.0,
                set: Vec::new(),
            }]
        } else {
            self.traffic
                .iter()
                .enumerate()
                .map(|(i, t)| Traffic {
                    name: if t.name.is_empty() {
                        format!("traffic.{i}")
                    } else {
                        t.name.clone()
                    },
                    ..t.clone()
                })
                .collect()
        }
    }
}

/// The scenario one vehicle of the traffic runs: `base` with the vehicle's
/// overrides applied and no `[degradation]` of its own. Err names the
/// override.
pub fn traffic_scenario(
    base: &super::Scenario,
    index: usize,
    traffic: &Traffic,
) -> Result<super::Scenario, super::ScenarioError> {
    let mut s = base.clone();
    s.degradation = None;
    if traffic.set.is_empty() {
        return Ok(s);
    }
    let field = |k: usize| format!("degradation.traffic.{index}.set.{k}");
    let bad = |k: usize, text: &str, why: String| {
        super::ScenarioError::invalid(field(k), format!("{text:?}"), why)
    };
    let mut table = toml::Table::try_from(&s).map_err(|e| {
        super::ScenarioError::invalid("degradation.traffic", index, format!("a scenario ({e})"))
    })?;
    for (k, text) in traffic.set.iter().enumerate() {
        let (key, value) = super::parse_override(text).map_err(|e| bad(k, text, e))?;
        super::apply_override(&mut table, &key, value).map_err(|e| bad(k, text, e))?;
    }
    super::Scenario::deserialize(toml::Value::Table(table)).map_err(|e| {
        bad(
            traffic.set.len() - 1,
            traffic.set.last().map_or("", String::as_str),
            format!("overrides that give a scenario: {}", e.to_string().trim()),
        )
    })
}
