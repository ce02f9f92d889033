//! How often each channel is written, from the scenario's `output` settings:
//! every n-th step for the full-rate groups, a rate in Hz of simulated time
//! (rounded to a whole number of steps) for the deflection profile and the scene.

use railvti_core::scenario::Output;

/// Steps between two messages of each channel (1 = every step). Step 0 (the
/// static start) is always written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rates {
    /// `/vehicle/state`.
    pub vehicle: usize,
    /// `/contact/wheel_rail`.
    pub contact: usize,
    /// `/track/probes`.
    pub probes: usize,
    /// `/solver/step`.
    pub solver: usize,
    /// `/rail/deflection`.
    pub deflection: usize,
    /// `/foxglove/scene`.
    pub scene: usize,
}

impl Rates {
    /// The periods for time step `dt_s`.
    pub fn new(output: &Output, dt_s: f64) -> Self {
        Self {
            vehicle: output.vehicle_every_n_steps.max(1),
            contact: output.contact_every_n_steps.max(1),
            probes: output.probes_every_n_steps.max(1),
            solver: output.solver_every_n_steps.max(1),
            deflection: steps_for_rate(output.deflection_rate_hz, dt_s),
            scene: steps_for_rate(output.scene_rate_hz, dt_s),
        }
    }

    /// `(topic, period in steps)` of every periodic channel, for the run metadata.
    pub fn by_topic(&self) -> [(&'static str, usize); 6] {
        use super::schemas::*;
        [
            (VEHICLE_STATE, self.vehicle),
            (WHEEL_RAIL, self.contact),
            (TRACK_PROBES, self.probes),
            (SOLVER_STEP, self.solver),
            (RAIL_DEFLECTION, self.deflection),
            (SCENE, self.scene),
        ]
    }
}

/// Whole steps between messages at `rate_hz` (at least 1).
pub fn steps_for_rate(rate_hz: f64, dt_s: f64) -> usize {
    let n = (1.0 / (rate_hz * dt_s)).round();
    if n.is_finite() && n >= 1.0 {
        n as usize
    } else {
        1
    }
}

/// Whether a channel with period `every` is written at `step`.
#[inline]
pub fn due(step: usize, every: usize) -> bool {
    step.is_multiple_of(every)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_round_to_whole_steps() {
        let o = Output::default();
        let r = Rates::new(&o, 5e-5);
        assert_eq!(r.deflection, 40); // 500 Hz
        assert_eq!(r.scene, 200); // 100 Hz
        assert_eq!(r.vehicle, 1);
        assert_eq!(steps_for_rate(1e9, 5e-5), 1);
        assert!(due(0, 40) && due(80, 40) && !due(81, 40));
    }
}
