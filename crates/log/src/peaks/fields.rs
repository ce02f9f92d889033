//! Every channel, metadata record and field name that the peaks rely on, in
//! one place, so a renamed schema field is a one-line change here.
//!
//! A field is found in a channel table by its column name, or by the last
//! dotted parts of it (`force_n` finds `wheels.force_n`), trying candidates in
//! order; each candidate carries the factor to the unit the peaks use (mm, kN).

/// Metadata record with the flattened scenario (`key -> value text`).
pub const SCENARIO_RECORD: &str = "railvti.scenario";
/// Metadata record with the program and run information.
pub const RUN_RECORD: &str = "railvti.run";
/// Metadata record with the run's summary (the `Summary` fields and status).
pub const SUMMARY_RECORD: &str = "railvti.summary";
/// Summary key: `complete`, `interrupted`, `diverged`.
pub const SUMMARY_STATUS: &str = "status";
/// Summary (or run) key: static load of the heaviest wheel, kN.
pub const STATIC_WHEEL_LOAD_KN: &str = "static_wheel_load_kn";
/// Summary (or run) key: axle load of the whole car, t.
pub const AXLE_LOAD_T: &str = "axle_load_t";
/// Scenario key: the car's target axle load, t (absent: Table 1 masses).
pub const SCENARIO_TARGET_AXLE_LOAD_T: &str = "vehicle.car.target_axle_load_t";
/// Scenario key: the share of the car carried by the modelled rail.
pub const SCENARIO_RAIL_SHARE: &str = "vehicle.car.rail_share";
/// Scenario key: the vehicle kind (`car`, `forces`, `quarter_car`).
pub const SCENARIO_VEHICLE_KIND: &str = "vehicle.kind";

/// The column every channel table starts with: the message's log time.
pub const LOG_TIME_COLUMN: &str = "log_time_ns";
/// The name of the column holding an array element's position.
pub const INDEX_SUFFIX: &str = "index";

/// Simulated time of a message, s (else the log time is used).
pub const TIME: Field = Field(&[("t_s", 1.0), ("time_s", 1.0)]);
/// Position along the track, m.
pub const X_M: Field = Field(&[("x_m", 1.0), ("front_x_m", 1.0), ("position_m", 1.0)]);
/// The name of an array element (wheel, probe, car, body), tried in order.
pub const ELEMENT_NAME: &[&str] = &["name", "wheel", "car", "id", "label"];
/// Message fields that are bookkeeping, not quantities (never a peak).
pub const BOOKKEEPING: &[&str] = &["timestamp.sec", "timestamp.nsec", "step"];

/// `/contact/wheel_rail`: one row per wheel and message.
pub mod contact {
    use super::Field;
    /// Topic.
    pub const TOPIC: &str = crate::channels::contact::TOPIC;
    /// Contact force, kN.
    pub const FORCE_KN: Field = Field(&[
        ("force_n", 1e-3),
        ("contact_force_n", 1e-3),
        ("force_kn", 1.0),
        ("contact_force_kn", 1.0),
    ]);
    /// Rail deflection under the wheel, mm (positive downward).
    pub const RAIL_W_MM: Field = Field(&[
        ("rail_w_m", 1e3),
        ("rail_displacement_m", 1e3),
        ("rail_deflection_m", 1e3),
        ("rail_w_mm", 1.0),
        ("rail_displacement_mm", 1.0),
    ]);
    /// Whether the wheel touches the rail.
    pub const IN_CONTACT: &[&str] = &["in_contact", "contact"];
    /// Wheel position, m.
    pub const X_M: Field = Field(&[("x_m", 1.0), ("wheel_x_m", 1.0), ("position_m", 1.0)]);
}

/// `/rail/deflection`: the rail's deflected shape, arrays `x_m[]`, `w_m[]`.
pub mod deflection {
    use super::Field;
    /// Topic.
    pub const TOPIC: &str = crate::channels::deflection::TOPIC;
    /// Node positions, m (a list column).
    pub const X_M: Field = Field(&[("x_m", 1.0)]);
    /// Deflections, mm (a list column, positive downward).
    pub const W_MM: Field = Field(&[("w_m", 1e3), ("deflection_m", 1e3), ("w_mm", 1.0)]);
}

/// `/track/probes`: one row per probe and message.
pub mod probes {
    use super::Field;
    /// Topic.
    pub const TOPIC: &str = crate::channels::probes::TOPIC;
    /// Rail displacement at the probe, mm (positive downward).
    pub const RAIL_W_MM: Field = Field(&[
        ("rail_w_m", 1e3),
        ("w_m", 1e3),
        ("displacement_m", 1e3),
        ("rail_displacement_m", 1e3),
        ("rail_w_mm", 1.0),
    ]);
    /// A column whose name holds one of these is a signed kinematic quantity:
    /// its peak is the largest magnitude.
    pub const SIGNED: &[&str] = &["velocity", "acceleration", "_per_s", "_m_s", "acc"];
    /// A column whose name holds one of these is a support force (pad, ballast,
    /// or the foundation's pressure per metre of rail).
    pub const SUPPORT: &[&str] = &["force", "pressure"];
}

/// `/vehicle/state`: the bodies' motion.
pub mod vehicle {
    /// Topic.
    pub const TOPIC: &str = crate::channels::vehicle::TOPIC;
    /// A column whose name holds one of these is an acceleration.
    pub const ACCELERATION: &[&str] = &["acc", "_per_s2", "_m_s2", "_rad_s2"];
}

/// `/rail/axial_force`: the rail's axial force (tension positive).
pub mod axial {
    /// Topic.
    pub const TOPIC: &str = crate::channels::axial::TOPIC;
    /// A column whose name holds this is a force.
    pub const FORCE: &str = "force";
}

/// `/line/envelope`: one row per chainage bin (array `bins`) and per sleeper
/// (array `sleepers`) of the whole line, written at the end of the run.
pub mod envelope {
    /// Topic.
    pub const TOPIC: &str = crate::channels::envelope::TOPIC;
    /// The array of chainage bins.
    pub const BINS: &str = "bins";
    /// The array of sleepers.
    pub const SLEEPERS: &str = "sleepers";
    /// Chainage of a bin's centre or of a sleeper, m.
    pub const X_M: &str = "x_m";
    /// Largest rail deflection of a bin, m.
    pub const MAX_RAIL_W_M: &str = "max_rail_w_m";
    /// When it occurred, s.
    pub const MAX_RAIL_W_T_S: &str = "max_rail_w_t_s";
    /// Smallest rail deflection of a bin, m.
    pub const MIN_RAIL_W_M: &str = "min_rail_w_m";
    /// Largest contact force of a bin, N.
    pub const MAX_FORCE_N: &str = "max_force_n";
    /// When it occurred, s.
    pub const MAX_FORCE_T_S: &str = "max_force_t_s";
    /// Smallest contact force of a bin, N.
    pub const MIN_FORCE_N: &str = "min_force_n";
    /// Largest pad force of a sleeper, N.
    pub const MAX_PAD_FORCE_N: &str = "max_pad_force_n";
    /// Largest ballast force of a sleeper, N.
    pub const MAX_BALLAST_FORCE_N: &str = "max_ballast_force_n";
    /// The fields the peaks read.
    pub const PEAK_FIELDS: &[&str] = &[
        X_M,
        MAX_RAIL_W_M,
        MAX_RAIL_W_T_S,
        MAX_FORCE_N,
        MAX_FORCE_T_S,
    ];

    /// The table column of `field` of `array` (`bins.max_force_n`).
    pub fn column(array: &str, field: &str) -> String {
        format!("{array}.{field}")
    }
}

/// `/vehicle/flat_impacts`: one row per strike of a wheel flat (read by
/// `analyze impacts`, not by the peaks).
pub mod flat_impacts {
    /// Topic.
    pub const TOPIC: &str = crate::channels::flat_impacts::TOPIC;
    /// The struck wheel's index.
    pub const WHEEL: &str = "wheel";
    /// The flat's index in `vehicle.wheel_flats`.
    pub const FLAT: &str = "flat";
    /// When the flat's centre was under the wheel, s.
    pub const STRIKE_T_S: &str = "strike_t_s";
    /// Chainage of the strike, m.
    pub const CHAINAGE_M: &str = "chainage_m";
    /// The impact peak, N.
    pub const PEAK_FORCE_N: &str = "peak_force_n";
    /// When it occurred, s.
    pub const PEAK_T_S: &str = "peak_t_s";
    /// The wheel's static load, N.
    pub const STATIC_LOAD_N: &str = "static_load_n";
    /// Whether the window ended before the run did.
    pub const COMPLETE: &str = "complete";
    /// The fields `analyze impacts` reads.
    pub const FIELDS: &[&str] = &[
        WHEEL,
        FLAT,
        STRIKE_T_S,
        CHAINAGE_M,
        PEAK_FORCE_N,
        PEAK_T_S,
        STATIC_LOAD_N,
        COMPLETE,
    ];
}

/// The channels the peaks read.
pub const PEAK_TOPICS: &[&str] = &[
    contact::TOPIC,
    deflection::TOPIC,
    probes::TOPIC,
    vehicle::TOPIC,
    axial::TOPIC,
    envelope::TOPIC,
];

/// Whether the peaks read the leaf (scalar or list field) at dotted `path` of
/// `topic`; the batch skips the others unconverted. Channels not listed keep
/// every field but the bookkeeping.
pub fn peaks_need(topic: &str, path: &str) -> bool {
    let last = path.rsplit('.').next().unwrap_or(path);
    let is = |f: &Field| f.0.iter().any(|(n, _)| *n == last);
    let named = ELEMENT_NAME.contains(&last);
    match topic {
        contact::TOPIC => {
            is(&TIME)
                || named
                || is(&contact::X_M)
                || is(&contact::FORCE_KN)
                || is(&contact::RAIL_W_MM)
                || contact::IN_CONTACT.contains(&last)
        }
        deflection::TOPIC => is(&TIME) || is(&deflection::X_M) || is(&deflection::W_MM),
        envelope::TOPIC => {
            path.starts_with(envelope::BINS) && envelope::PEAK_FIELDS.contains(&last)
        }
        vehicle::TOPIC => {
            is(&TIME) || named || is(&X_M) || vehicle::ACCELERATION.iter().any(|m| last.contains(m))
        }
        _ => !BOOKKEEPING.contains(&path),
    }
}

/// Candidate column names of one quantity, each with the factor to the peak's unit.
#[derive(Clone, Copy, Debug)]
pub struct Field(pub &'static [(&'static str, f64)]);

impl Field {
    /// The first candidate present among `columns`: an exact name first, then
    /// a column ending in `.candidate`. Returns the column and the factor.
    pub fn find<'c>(&self, columns: &[&'c str]) -> Option<(&'c str, f64)> {
        for &(name, scale) in self.0 {
            if let Some(c) = columns.iter().find(|c| **c == name) {
                return Some((c, scale));
            }
        }
        for &(name, scale) in self.0 {
            if let Some(c) = columns.iter().find(|c| ends_with_part(c, name)) {
                return Some((c, scale));
            }
        }
        None
    }
}

/// Whether `column` is `name` or ends with `.name`.
pub fn ends_with_part(column: &str, name: &str) -> bool {
    column == name
        || column
            .strip_suffix(name)
            .is_some_and(|head| head.ends_with('.'))
}

/// The peak's unit for a raw field: `_n` becomes kN (`_n_per_m` kN/m), `_m`
/// becomes mm; other units are kept. Returns the renamed last part and the factor.
pub fn display_unit(column: &str) -> (String, f64) {
    let last = column.rsplit('.').next().unwrap_or(column);
    if let Some(stem) = last.strip_suffix("_n_per_m") {
        (format!("{stem}_kn_per_m"), 1e-3)
    } else if let Some(stem) = last.strip_suffix("_n") {
        (format!("{stem}_kn"), 1e-3)
    } else if let Some(stem) = last.strip_suffix("_m") {
        (format!("{stem}_mm"), 1e3)
    } else {
        (last.to_string(), 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_are_found_by_last_part() {
        let cols = [
            "log_time_ns",
            "t_s",
            "wheels.index",
            "wheels.force_n",
            "wheels.x_m",
        ];
        assert_eq!(
            contact::FORCE_KN.find(&cols),
            Some(("wheels.force_n", 1e-3))
        );
        assert_eq!(TIME.find(&cols), Some(("t_s", 1.0)));
        assert_eq!(contact::RAIL_W_MM.find(&cols), None);
        assert!(!ends_with_part("wheels.xforce_n", "force_n"));
    }

    #[test]
    fn units_are_converted_for_display() {
        assert_eq!(
            display_unit("probes.pad_force_n"),
            ("pad_force_kn".into(), 1e-3)
        );
        assert_eq!(display_unit("w_m"), ("w_mm".into(), 1e3));
        assert_eq!(
            display_unit("acceleration_m_per_s2"),
            ("acceleration_m_per_s2".into(), 1.0)
        );
        assert_eq!(
            display_unit("foundation_pressure_n_per_m"),
            ("foundation_pressure_kn_per_m".into(), 1e-3)
        );
    }
}
