//! Wheel-rail contact. Eq. 19 of the paper is garbled; this is the standard
//! nonlinear Hertz law `F = C_H d^(3/2)` for penetration `d > 0` and `F = 0`
//! on separation, or its linearisation at the static load.

/// Contact law of one wheel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContactLaw {
    /// `F = C_H d^1.5` (d > 0).
    Hertz {
        /// Hertz constant C_H.
        constant_n_per_m1_5: f64,
    },
    /// `F = k d` (d > 0).
    Linear {
        /// Contact stiffness.
        stiffness_n_per_m: f64,
    },
}

impl ContactLaw {
    /// Hertz tangent stiffness `dF/dd = 1.5 C_H^(2/3) F^(1/3)` at load `f`.
    pub fn hertz_tangent_n_per_m(constant: f64, f: f64) -> f64 {
        1.5 * constant.powf(2.0 / 3.0) * f.max(0.0).powf(1.0 / 3.0)
    }

    /// Force and its derivative at penetration `d` (positive = compressed).
    #[inline]
    pub fn force_and_slope(&self, d: f64) -> (f64, f64) {
        if d <= 0.0 {
            return (0.0, 0.0);
        }
        match *self {
            Self::Hertz {
                constant_n_per_m1_5: c,
            } => {
                let s = d.sqrt();
                (c * d * s, 1.5 * c * s)
            }
            Self::Linear {
                stiffness_n_per_m: k,
            } => (k * d, k),
        }
    }

    /// Penetration that carries force `f` (inverse law).
    pub fn penetration_m(&self, f: f64) -> f64 {
        if f <= 0.0 {
            return 0.0;
        }
        match *self {
            Self::Hertz {
                constant_n_per_m1_5: c,
            } => (f / c).powf(2.0 / 3.0),
            Self::Linear {
                stiffness_n_per_m: k,
            } => f / k,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hertz_static_penetration() {
        let law = ContactLaw::Hertz {
            constant_n_per_m1_5: 1e11,
        };
        let d = law.penetration_m(97_850.0);
        let (f, k) = law.force_and_slope(d);
        assert!((f - 97_850.0).abs() < 1e-6);
        assert!((k - ContactLaw::hertz_tangent_n_per_m(1e11, 97_850.0)).abs() / k < 1e-12);
        assert_eq!(law.force_and_slope(-1e-6), (0.0, 0.0));
    }
}
