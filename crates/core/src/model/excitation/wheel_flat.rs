//! A flat on one wheel (`vehicle.wheel_flats`): the wheel-fixed [`Excitation`]
//! that strikes once a revolution. It is nonzero for its own wheel only, and a
//! function of the distance that wheel has travelled, `travelled_m`, modulo the
//! rolling circumference `2 pi R` (the flat's own shortening of the
//! circumference, `2 R (theta - sin theta)` with `theta = L / (2R)`, is
//! neglected: 0.025 mm, 1e-5 of it, for 50 mm on a 0.46 m wheel). Each flat
//! of the scenario is one excitation in the model's list, so flats on one
//! wheel or on several add.
//!
//! **Position.** `start_angle_deg` is the angle the wheel turns, from the
//! start, before the flat's centre meets the rail: the flat is centred under
//! the wheel at `travelled = R * angle + k 2 pi R` (every whole `k`, so an
//! angle of 0 puts it under the wheel at the start, in the static equilibrium;
//! a negative angle means it passed just before the start).
//!
//! **New flat** (`profile = "new"`): a chord of length `L` cut off a wheel of
//! rolling radius `R`. Rolling on a straight rail, the wheel tips over the
//! flat's leading edge, then over its trailing edge: its centre stays at the
//! distance `R` from the edge it pivots on, so at the rolling distance `u`
//! from the flat's centre (`|u| < L/2`) the centre has dropped by
//!
//! `r(u) = R - sqrt(R^2 - (L/2 - |u|)^2)`,
//!
//! exactly (the support function of the circle with the chord cut off). At the
//! centre, where the trailing edge strikes the rail and the pivot changes
//! edges, the path has a V of depth `R - sqrt(R^2 - L^2/4)`, the chord's
//! sagitta (0.680 mm for 50 mm on 0.46 m), and slopes
//! `-+(L/2)/sqrt(R^2 - L^2/4)`. The small-angle parabola
//! `(L/2 - |u|)^2 / (2R)` (depth `L^2/(8R)`) is shallower, by at most
//! `L^4 / (128 R^3)` at the centre: 0.50 um, 0.074 % of the depth, for 50 mm on
//! 0.46 m. (railvti's earlier new flat, two parabolas of depth `L^2/(16 R)`, was
//! half this path; `L^2/(16R)` belongs to the rounded flat below.)
//!
//! **Worn flat** (`profile = "worn"`): a rounded flat as Wu and Thompson
//! (2002, "A hybrid model for the noise generation due to railway wheel
//! flats", J. Sound Vib. 251(1), 115-139) model it, a raised cosine over its
//! own length `L`: `r(u) = d/2 (1 + cos(2 pi u / L))` for `|u| < L/2`, of
//! depth `d = L^2/(16 R)` (their relation for a rounded flat of length `L`:
//! 0.340 mm for 50 mm on 0.46 m) or a given `depth_mm`. A new flat that wears
//! at constant depth lengthens by about `sqrt 2`. A rounded flat lies within
//! the chord it spans, so its depth is at most that chord's sagitta
//! `R - sqrt(R^2 - L^2/4)`; a deeper pair is refused by the scenario's
//! validation.
//!
//! Both paths are continuous, with zero slope at the ends of their span (the
//! new flat's pivot starts with the centre directly above the edge) and zero
//! outside it, so one revolution holds exactly one strike (the span, at most 200 mm, is well
//! under the circumference of the smallest allowed wheel, `2 pi 0.2 m`). The
//! paths are applied under the point contact like a rail-fixed dip (the
//! "wheel mass trajectories" of Steenbergen 2008, "The role of the contact
//! geometry in wheel-rail impact due to wheel flats: Part II").
//!
//! **Strikes** ([`Excitation::strikes`]): the instants the flat's centre is
//! under the contact point, `travelled = R * angle + k 2 pi R`; for the new
//! flat that is where the trailing edge hits the rail.

use std::f64::consts::PI;

use super::{Excitation, StrikeAt};
use crate::scenario::{self, FlatProfile};
use crate::wheel_geometry::{rounded_flat_depth_m, sagitta_m};

/// One flat on one wheel, in SI units.
#[derive(Clone, Debug, PartialEq)]
pub struct WheelFlat {
    /// Index of its wheel in the vehicle's wheel list (from the front).
    pub wheel: usize,
    /// `new` or `worn`.
    pub profile: FlatProfile,
    /// Length `L` of the flat: the chord when new, the rounded length when worn.
    pub length_m: f64,
    /// Rolling radius `R` of the wheel.
    pub radius_m: f64,
    /// Depth of the path at the flat's centre: the sagitta when new; when
    /// worn, the given depth or `L^2 / (16 R)`.
    pub depth_m: f64,
    /// Distance the wheel travels, from its start, until the flat's centre
    /// first meets the rail (`R` times the start angle; may be negative).
    pub centre_travel_m: f64,
}

impl WheelFlat {
    /// A flat of `length_m` on wheel `wheel` of rolling radius `radius_m`,
    /// whose centre meets the rail once the wheel has turned `start_angle_deg`;
    /// a worn flat's depth is `worn_depth_m` or, if None, `L^2 / (16 R)` (a new
    /// flat's is its sagitta, whatever is given).
    pub fn new(
        wheel: usize,
        length_m: f64,
        radius_m: f64,
        profile: FlatProfile,
        start_angle_deg: f64,
        worn_depth_m: Option<f64>,
    ) -> Self {
        let depth_m = match profile {
            FlatProfile::New => sagitta_m(length_m, radius_m),
            FlatProfile::Worn => {
                worn_depth_m.unwrap_or_else(|| rounded_flat_depth_m(length_m, radius_m))
            }
        };
        Self {
            wheel,
            profile,
            length_m,
            radius_m,
            depth_m,
            // the angle taken modulo a turn first, so that a large angle loses
            // no precision (the validation bounds it)
            centre_travel_m: radius_m * start_angle_deg.rem_euclid(360.0).to_radians(),
        }
    }

    /// The flat of a scenario's `vehicle.wheel_flats` entry.
    pub fn from_scenario(f: &scenario::WheelFlat) -> Self {
        Self::new(
            f.wheel,
            f.length_mm * 1e-3,
            f.wheel_radius_m,
            f.profile,
            f.start_angle_deg,
            f.depth_mm.map(|d| d * 1e-3),
        )
    }

    /// Depth of the path at the flat's centre.
    pub fn depth_m(&self) -> f64 {
        self.depth_m
    }

    /// Rolling distance over which the offset is nonzero: the length `L`.
    pub fn span_m(&self) -> f64 {
        self.length_m
    }

    /// Rolling circumference `2 pi R`: the distance between two strikes.
    pub fn circumference_m(&self) -> f64 {
        2.0 * PI * self.radius_m
    }

    /// The offset of one pass of the flat at rolling distance `s_m` from its
    /// centre (no repetition): see the module documentation for the shapes.
    pub fn shape_m(&self, s_m: f64) -> f64 {
        let half = 0.5 * self.span_m();
        if s_m.is_nan() || s_m.abs() >= half {
            return 0.0;
        }
        match self.profile {
            FlatProfile::New => sagitta_m(2.0 * (half - s_m.abs()), self.radius_m),
            FlatProfile::Worn => 0.5 * self.depth_m * (1.0 + (PI * s_m / half).cos()),
        }
    }

    /// Rolling distance from the nearest passing of the flat's centre after
    /// the wheel has travelled `travelled_m`, in `[-pi R, pi R)`.
    pub fn from_centre_m(&self, travelled_m: f64) -> f64 {
        let c = self.circumference_m();
        // rem_euclid is exact, so travelled and travelled + 2 pi R land on the
        // same point up to the rounding of the subtraction
        let s = (travelled_m - self.centre_travel_m).rem_euclid(c);
        if s >= 0.5 * c { s - c } else { s }
    }

    /// Travelled distance of strike number `k` (`k = 0` the one at the start angle).
    pub fn strike_travel_m(&self, k: i64) -> f64 {
        self.centre_travel_m + k as f64 * self.circumference_m()
    }

    /// The strikes in `(from_m, to_m]` of travel, in order, passed to `strike`;
    /// none if either end is not finite.
    pub fn strikes_between(&self, from_m: f64, to_m: f64, strike: &mut dyn FnMut(StrikeAt)) {
        if !(from_m.is_finite() && to_m.is_finite()) || to_m <= from_m {
            return;
        }
        let c = self.circumference_m();
        // travels beyond 1e12 m (a million times any line) have no strike
        // to find at this resolution: every loop below stays bounded
        if from_m.abs().max(to_m.abs()) > 1e12 {
            return;
        }
        // the first k with strike(k) > from, the quotient's rounding mended
        // (a step or two at most)
        let mut k = ((from_m - self.centre_travel_m) / c).floor() as i64;
        for _ in 0..4 {
            if self.strike_travel_m(k) <= from_m {
                k += 1;
            } else if self.strike_travel_m(k - 1) > from_m {
                k -= 1;
            }
        }
        // at most one strike per circumference of the interval, and one more
        let most = ((to_m - from_m) / c).ceil() as usize + 1;
        for _ in 0..most {
            if self.strike_travel_m(k) > to_m {
                break;
            }
            strike(StrikeAt {
                travelled_m: self.strike_travel_m(k),
                period_m: c,
            });
            k += 1;
        }
    }
}

impl Excitation for WheelFlat {
    #[inline]
    fn offset_m(&self, wheel: usize, _x_m: f64, travelled_m: f64) -> f64 {
        if wheel != self.wheel {
            return 0.0;
        }
        self.shape_m(self.from_centre_m(travelled_m))
    }

    fn strikes_wheels(&self) -> bool {
        true
    }

    #[inline]
    fn strikes(&self, wheel: usize, from_m: f64, to_m: f64, strike: &mut dyn FnMut(StrikeAt)) {
        if wheel == self.wheel {
            self.strikes_between(from_m, to_m, strike);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flat(profile: FlatProfile, angle_deg: f64) -> WheelFlat {
        WheelFlat::new(1, 0.05, 0.46, profile, angle_deg, None)
    }

    #[test]
    fn a_new_flat_is_as_deep_as_its_sagitta_a_worn_one_l_squared_over_16_r() {
        let new = flat(FlatProfile::New, 0.0);
        // 0.46 - sqrt(0.46^2 - 0.025^2) = 6.79850e-4 m
        let sagitta = 0.46 - (0.46f64 * 0.46 - 0.025 * 0.025).sqrt();
        assert!((new.depth_m() - sagitta).abs() < 1e-15, "{}", new.depth_m());
        assert!((new.depth_m() - 6.798_50e-4).abs() < 1e-9);
        // 0.05^2 / (16 0.46) = 3.3967e-4 m
        let worn = flat(FlatProfile::Worn, 0.0);
        assert!((worn.depth_m() - 3.396_739e-4).abs() < 1e-10);
        let given = WheelFlat::new(1, 0.05, 0.46, FlatProfile::Worn, 0.0, Some(2e-4));
        assert_eq!(given.depth_m(), 2e-4);
        // the deepest point is the centre, for both shapes
        for f in [&new, &worn, &given] {
            assert!((f.shape_m(0.0) - f.depth_m()).abs() < 1e-15);
            assert_eq!(f.offset_m(1, 3.0, 0.0), f.shape_m(0.0));
        }
    }

    #[test]
    fn shapes_are_continuous_and_zero_outside_their_span() {
        for p in [FlatProfile::New, FlatProfile::Worn] {
            let f = flat(p, 0.0);
            let half = 0.5 * f.span_m();
            let d = f.depth_m();
            assert_eq!(f.span_m(), 0.05);
            assert_eq!(f.shape_m(half), 0.0);
            assert_eq!(f.shape_m(-half), 0.0);
            assert_eq!(f.shape_m(2.0 * half), 0.0);
            assert_eq!(f.shape_m(f64::NAN), 0.0);
            // just inside the edges, the offset is second order (zero slope at
            // the edges): eps^2 / (2R) = 1.1e-14 m new, d (pi eps / L)^2 = 4e-15 m worn
            let eps = 1e-7;
            for s in [half - eps, -half + eps] {
                assert!(f.shape_m(s) < 1e-10 * d, "{p:?} {s}");
            }
            // symmetric and monotonic from the centre out
            let mut last = f64::INFINITY;
            for k in 0..=100 {
                let s = half * k as f64 / 100.0;
                let v = f.shape_m(s);
                assert_eq!(v, f.shape_m(-s));
                assert!(v <= last && v >= 0.0);
                last = v;
            }
        }
    }

    #[test]
    fn the_new_flat_is_the_circle_about_its_edges_with_a_v_at_its_centre() {
        let (r, l) = (0.46, 0.05);
        let new = flat(FlatProfile::New, 0.0);
        let h = 1e-7;
        // the path is the circle of radius R about the edge it pivots on
        for k in 0..50 {
            let u = -0.025 + 0.001 * k as f64;
            let a = 0.5 * l - u.abs();
            let exact = r - (r * r - a * a).sqrt();
            assert!((new.shape_m(u) - exact).abs() < 1e-15, "{u}");
        }
        // slopes -+(L/2)/sqrt(R^2 - L^2/4) either side of the centre (within
        // the O(h) of a one-sided difference)
        let v = 0.5 * l / (r * r - 0.25 * l * l).sqrt();
        let left = (new.shape_m(0.0) - new.shape_m(-h)) / h;
        let right = (new.shape_m(h) - new.shape_m(0.0)) / h;
        assert!((left - v).abs() < 1e-6, "{left} {v}");
        assert!((right + v).abs() < 1e-6, "{right}");
        // the small-angle parabola is shallower by L^4 / (128 R^3) at the centre
        let parabola = l * l / (8.0 * r);
        let gap = new.depth_m() - parabola;
        let expected = l.powi(4) / (128.0 * r.powi(3));
        assert!((gap / expected - 1.0).abs() < 0.01, "{gap} {expected}");
        // the worn flat: slope 0 at the centre, steepest pi d / L at a quarter span
        let worn = flat(FlatProfile::Worn, 0.0);
        let slope = |f: &WheelFlat, s: f64| (f.shape_m(s + h) - f.shape_m(s - h)) / (2.0 * h);
        assert!(slope(&worn, 0.0).abs() < 1e-9);
        let d = worn.depth_m();
        assert!((slope(&worn, -0.25 * l) - PI * d / l).abs() < 1e-7);
    }

    #[test]
    fn strikes_are_the_passings_of_its_centre_in_the_half_open_interval() {
        let f = flat(FlatProfile::New, 90.0);
        let c = f.circumference_m();
        let first = 0.46 * PI / 2.0;
        let got = |wheel: usize, a: f64, b: f64| {
            let mut v = Vec::new();
            f.strikes(wheel, a, b, &mut |s| v.push(s.travelled_m));
            v
        };
        assert_eq!(got(1, 0.0, first - 1e-9), Vec::<f64>::new());
        assert_eq!(got(1, 0.0, first), vec![first]);
        // (from, to]: a strike at `from` belongs to the step before
        assert_eq!(got(1, first, first + 0.1), Vec::<f64>::new());
        assert_eq!(got(1, first - 1e-9, first + 2.0 * c).len(), 3);
        // before the start (negative travel) and far on
        assert_eq!(got(1, first - c - 0.1, first - c + 0.1), vec![first - c]);
        let far = got(1, 1000.0 * c, 1001.0 * c);
        assert_eq!(far.len(), 1);
        assert!((far[0] - (first + 1000.0 * c)).abs() < 1e-9);
        // other wheels, empty, reversed or non-finite intervals: none
        assert!(got(0, 0.0, 10.0).is_empty());
        assert!(got(1, 1.0, 1.0).is_empty());
        assert!(got(1, 10.0, 0.0).is_empty());
        assert!(got(1, f64::NAN, 10.0).is_empty());
        assert!(got(1, 0.0, f64::INFINITY).is_empty());
        // every strike is a passing of the centre: the offset is the depth there
        for s in got(1, -5.0, 30.0) {
            assert!((f.offset_m(1, 0.0, s) - f.depth_m()).abs() < 1e-15);
        }
        // consecutive steps of any length see each strike exactly once
        for step in [1e-4, 0.37, 2.9, 7.0] {
            let (mut n, mut s0) = (0, -3.0);
            while s0 < 30.0 {
                n += got(1, s0, s0 + step).len();
                s0 += step;
            }
            let expected = got(1, -3.0, s0).len();
            assert_eq!(n, expected, "{step}");
        }
    }

    #[test]
    fn it_repeats_every_revolution_from_its_start_angle_on_its_wheel_only() {
        for p in [FlatProfile::New, FlatProfile::Worn] {
            for angle in [0.0, 90.0, -30.0, 725.0] {
                let f = flat(p, angle);
                let c = f.circumference_m();
                let centre = 0.46 * f64::to_radians(angle);
                for k in -2..=3 {
                    let t = centre + k as f64 * c;
                    assert!((f.offset_m(1, 0.0, t) - f.depth_m()).abs() < 1e-15);
                }
                for k in 0..200 {
                    let t = -3.0 + 0.037 * k as f64;
                    let a = f.offset_m(1, 0.0, t);
                    assert!((f.offset_m(1, 0.0, t + c) - a).abs() < 1e-15);
                    assert!((f.offset_m(1, 0.0, t - 2.0 * c) - a).abs() < 1e-15);
                    assert_eq!(f.offset_m(0, 0.0, t), 0.0);
                    assert_eq!(f.offset_m(2, 0.0, t), 0.0);
                    // the rail position does not matter
                    assert_eq!(f.offset_m(1, 123.4, t), a);
                    assert!((-0.5 * c..0.5 * c).contains(&f.from_centre_m(t)));
                }
            }
        }
    }
}
