//! Out-of-round (polygonal) wheels, `vehicle.out_of_round`: a wheel-fixed
//! [`Excitation`] like the flats. Under the contact, the rolling radius of
//! a wheel that has turned `theta = travelled / R` from its start is
//! `R + dr(theta)`, `dr(theta) = sum a_n cos(n theta + phi_n)` over the
//! harmonics of the population, each wheel with phases of its own drawn
//! uniform in `[0, 2 pi)` from the seed (a stream per wheel, so a wheel's
//! phases do not depend on which other wheels are listed). A larger radius
//! closes the gap, so the offset is `-dr(theta)`; a harmonic of order `n`
//! repeats every `2 pi R / n` of travel, at `n v / (2 pi R) = n v / (pi D)`
//! at speed `v`. `theta` is taken modulo a turn first, so a long run loses
//! no precision.

use std::f64::consts::PI;

use super::Excitation;
use crate::model::drawn_defects::{DefectKind, DefectPlace, DrawnDefect};
use crate::scenario::OutOfRound;

/// One harmonic of a wheel's radius, SI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RadiusHarmonic {
    /// Order `n`.
    pub order: f64,
    /// Amplitude `a_n` (m).
    pub amplitude_m: f64,
    /// Phase `phi_n` (rad).
    pub phase_rad: f64,
}

/// The out-of-round wheels of one `vehicle.out_of_round` population.
#[derive(Clone, Debug, PartialEq)]
pub struct OutOfRoundWheels {
    /// Rolling radius `R` (m).
    pub radius_m: f64,
    /// Each wheel's harmonics, by wheel index (empty: round).
    pub wheels: Vec<Vec<RadiusHarmonic>>,
}

impl OutOfRoundWheels {
    /// Population `population` of a vehicle of `wheel_count` wheels, and the
    /// defects it drew (one per wheel and harmonic of nonzero amplitude).
    pub fn from_scenario(
        p: &OutOfRound,
        population: usize,
        wheel_count: usize,
    ) -> (Self, Vec<DrawnDefect>) {
        let kind = DefectKind::OutOfRound;
        let mut wheels = vec![Vec::new(); wheel_count];
        let mut drawn = Vec::new();
        let listed: Vec<usize> = p
            .wheels
            .clone()
            .unwrap_or_else(|| (0..wheel_count).collect());
        for wheel in listed.into_iter().filter(|&w| w < wheel_count) {
            let mut phases = kind.uniforms(p.seed, 0x100 + wheel as u64);
            for h in &p.harmonics {
                let phase_rad = 2.0 * PI * phases.next_open01();
                if h.amplitude_mm == 0.0 {
                    continue;
                }
                wheels[wheel].push(RadiusHarmonic {
                    order: f64::from(h.order),
                    amplitude_m: h.amplitude_mm * 1e-3,
                    phase_rad,
                });
                drawn.push(DrawnDefect {
                    kind,
                    population,
                    place: DefectPlace::Wheel {
                        wheel,
                        order: h.order,
                        phase_rad,
                    },
                    value: h.amplitude_mm,
                    sleepers: 0,
                });
            }
        }
        let radius_m = p.wheel_radius_m;
        (Self { radius_m, wheels }, drawn)
    }

    /// Whether every wheel is round (then it excites nothing).
    pub fn is_round(&self) -> bool {
        self.wheels.iter().all(Vec::is_empty)
    }

    /// The deviation `dr(theta)` of wheel `wheel`'s radius under the contact
    /// once it has turned `theta_rad` (m).
    pub fn radius_deviation_m(&self, wheel: usize, theta_rad: f64) -> f64 {
        self.wheels.get(wheel).map_or(0.0, |hs| {
            hs.iter()
                .map(|h| h.amplitude_m * (h.order * theta_rad + h.phase_rad).cos())
                .sum()
        })
    }
}

impl Excitation for OutOfRoundWheels {
    /// `-dr(theta)` with `theta = (travelled mod 2 pi R) / R`.
    #[inline]
    fn offset_m(&self, wheel: usize, _x_m: f64, travelled_m: f64) -> f64 {
        match self.wheels.get(wheel) {
            Some(hs) if !hs.is_empty() => {
                let turn_m = 2.0 * PI * self.radius_m;
                let theta = travelled_m.rem_euclid(turn_m) / self.radius_m;
                -self.radius_deviation_m(wheel, theta)
            }
            _ => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Harmonic;

    fn population(wheels: Option<Vec<usize>>) -> OutOfRound {
        OutOfRound {
            seed: 12,
            wheels,
            wheel_radius_m: 0.45,
            harmonics: vec![
                Harmonic {
                    order: 3,
                    amplitude_mm: 0.1,
                },
                Harmonic {
                    order: 5,
                    amplitude_mm: 0.0,
                },
                Harmonic {
                    order: 8,
                    amplitude_mm: 0.02,
                },
            ],
        }
    }

    #[test]
    fn the_offset_is_minus_the_sum_of_the_harmonics_of_the_turned_angle() {
        let (w, drawn) = OutOfRoundWheels::from_scenario(&population(None), 0, 4);
        assert_eq!(
            drawn.len(),
            8,
            "two harmonics of nonzero amplitude on 4 wheels"
        );
        for (wheel, hs) in w.wheels.iter().enumerate() {
            assert_eq!(hs.len(), 2);
            for s in [0.0, 0.37, 1.9, 2.0 * PI * 0.45 * 7.0 + 0.2, 10_000.0] {
                let theta = s / 0.45;
                let closed: f64 = hs
                    .iter()
                    .map(|h| h.amplitude_m * (h.order * theta + h.phase_rad).cos())
                    .sum();
                let got = w.offset_m(wheel, 123.0, s);
                assert!(
                    (got + closed).abs() < 1e-13,
                    "s = {s}: {got} vs {}",
                    -closed
                );
            }
            assert!(hs.iter().all(|h| (0.0..2.0 * PI).contains(&h.phase_rad)));
        }
        // phases differ between wheels, a wheel's phases do not depend on
        // which other wheels are listed
        assert_ne!(w.wheels[0][0].phase_rad, w.wheels[1][0].phase_rad);
        let (only, _) = OutOfRoundWheels::from_scenario(&population(Some(vec![2])), 0, 4);
        assert_eq!(only.wheels[2], w.wheels[2]);
        assert!(only.wheels[0].is_empty() && only.offset_m(0, 0.0, 1.0) == 0.0);
    }
}
