//! The continuous foundation along the line (eq. 1, 3): the track's modulus
//! and damping, replaced over stretches by sections (constant), ramps (linear
//! between two chainages: a transition wedge), the rows of a CSV file (linear
//! between rows), or by sleepers (a discrete stretch, no foundation).

/// A continuous foundation's modulus and damping per metre of rail (eq. 1, 3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Foundation {
    /// Support modulus k = b K_f (N/m per m of rail = Pa, eq. 3).
    pub modulus_n_per_m2: f64,
    /// Viscous damping per m of rail (N s/m per m).
    pub damping_ns_per_m2: f64,
}

impl Foundation {
    /// The foundation a fraction `s` (0..1) of the way from `self` to `other`.
    pub fn lerp(self, other: Self, s: f64) -> Self {
        Self {
            modulus_n_per_m2: self.modulus_n_per_m2
                + s * (other.modulus_n_per_m2 - self.modulus_n_per_m2),
            damping_ns_per_m2: self.damping_ns_per_m2
                + s * (other.damping_ns_per_m2 - self.damping_ns_per_m2),
        }
    }
}

/// What carries the rail over one [`FoundationPiece`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PieceSupport {
    /// A foundation varying linearly from `start` at `from_m` to `end` at
    /// `to_m` (equal ends: a section of constant support).
    Foundation {
        /// At `from_m`.
        start: Foundation,
        /// At `to_m`.
        end: Foundation,
    },
    /// Sleepers (a discrete stretch): no foundation.
    Sleepers,
}

/// A stretch `from_m..to_m` of the line with its own support.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FoundationPiece {
    /// Start chainage.
    pub from_m: f64,
    /// End chainage.
    pub to_m: f64,
    /// What carries the rail there.
    pub support: PieceSupport,
}

/// The continuous foundation by chainage.
#[derive(Clone, Debug, PartialEq)]
pub struct FoundationLine {
    /// Where no piece holds: the track's foundation, or None where the track
    /// is on sleepers (`track.support.kind = "discrete"`).
    pub base: Option<Foundation>,
    /// Pieces in chainage order, not overlapping.
    pub pieces: Vec<FoundationPiece>,
    /// Random fields' factors of the modulus, one per element of the line
    /// (element `e` spans `e h..(e + 1) h`); empty: none.
    pub modulus_factors: Vec<f64>,
    /// The elements' length `h` the factors are given on (m).
    pub element_length_m: f64,
}

impl FoundationLine {
    /// The foundation under the rail at chainage `x_m`, None where sleepers
    /// carry the rail. A piece holds `from_m <= x < to_m`; found by binary
    /// search.
    pub fn at(&self, x_m: f64) -> Option<Foundation> {
        let mut f = self.deterministic_at(x_m)?;
        if let Some(last) = self.modulus_factors.len().checked_sub(1) {
            let e = ((x_m / self.element_length_m).floor().max(0.0) as usize).min(last);
            f.modulus_n_per_m2 *= self.modulus_factors[e];
        }
        Some(f)
    }

    /// The foundation at `x_m` before the random fields' factors.
    fn deterministic_at(&self, x_m: f64) -> Option<Foundation> {
        let after = self.pieces.partition_point(|p| p.from_m <= x_m);
        match after.checked_sub(1).map(|i| &self.pieces[i]) {
            Some(p) if x_m < p.to_m => match p.support {
                PieceSupport::Foundation { start, end } => {
                    let s = ((x_m - p.from_m) / (p.to_m - p.from_m)).clamp(0.0, 1.0);
                    Some(start.lerp(end, s))
                }
                PieceSupport::Sleepers => None,
            },
            _ => self.base,
        }
    }

    /// Whether sleepers carry the rail anywhere on the line.
    pub fn has_sleepers(&self) -> bool {
        self.base.is_none()
            || self
                .pieces
                .iter()
                .any(|p| p.support == PieceSupport::Sleepers)
    }

    /// The softest foundation modulus anywhere (None: no foundation at all),
    /// times the smallest random-field factor (a bound from below).
    pub fn softest_modulus_n_per_m2(&self) -> Option<f64> {
        let least_factor = self.modulus_factors.iter().copied().fold(1.0, f64::min);
        self.softest_deterministic_modulus()
            .map(|k| k * least_factor)
    }

    fn softest_deterministic_modulus(&self) -> Option<f64> {
        let ends = self.pieces.iter().flat_map(|p| match p.support {
            PieceSupport::Foundation { start, end } => {
                vec![start.modulus_n_per_m2, end.modulus_n_per_m2]
            }
            PieceSupport::Sleepers => Vec::new(),
        });
        self.base
            .iter()
            .map(|f| f.modulus_n_per_m2)
            .chain(ends)
            .reduce(f64::min)
    }

    /// Breakpoints of the modulus along `0..length_m` (chainage, modulus,
    /// damping; 0 where sleepers carry), in chainage order: the piecewise
    /// linear function [`Self::at`] is, with both values at a jump.
    pub fn breakpoints(&self, length_m: f64) -> Vec<[f64; 3]> {
        let value = |f: Option<Foundation>| {
            f.map_or([0.0, 0.0], |f| [f.modulus_n_per_m2, f.damping_ns_per_m2])
        };
        let mut out = Vec::new();
        let mut push = |x: f64, v: [f64; 2]| out.push([x, v[0], v[1]]);
        let base = value(self.base);
        let mut x = 0.0;
        for p in &self.pieces {
            if p.from_m > x {
                push(x, base);
                push(p.from_m, base);
            }
            let (a, b) = match p.support {
                PieceSupport::Foundation { start, end } => (value(Some(start)), value(Some(end))),
                PieceSupport::Sleepers => ([0.0; 2], [0.0; 2]),
            };
            push(p.from_m, a);
            push(p.to_m.min(length_m), b);
            x = p.to_m;
        }
        if x < length_m {
            push(x, base);
            push(length_m, base);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f(k: f64) -> Foundation {
        Foundation {
            modulus_n_per_m2: k,
            damping_ns_per_m2: k / 1e3,
        }
    }

    #[test]
    fn ramps_interpolate_and_sections_hold_by_chainage() {
        let line = FoundationLine {
            base: Some(f(40e6)),
            pieces: vec![
                FoundationPiece {
                    from_m: 10.0,
                    to_m: 30.0,
                    support: PieceSupport::Foundation {
                        start: f(40e6),
                        end: f(240e6),
                    },
                },
                FoundationPiece {
                    from_m: 30.0,
                    to_m: 50.0,
                    support: PieceSupport::Foundation {
                        start: f(250e6),
                        end: f(250e6),
                    },
                },
                FoundationPiece {
                    from_m: 60.0,
                    to_m: 70.0,
                    support: PieceSupport::Sleepers,
                },
            ],
            modulus_factors: Vec::new(),
            element_length_m: 0.1,
        };
        let k = |x: f64| line.at(x).map(|f| f.modulus_n_per_m2);
        assert_eq!(k(0.0), Some(40e6));
        assert_eq!(k(10.0), Some(40e6));
        assert_eq!(k(20.0), Some(140e6));
        assert_eq!(k(25.0), Some(190e6));
        assert_eq!(k(30.0), Some(250e6));
        assert_eq!(k(55.0), Some(40e6));
        assert_eq!(k(65.0), None);
        assert_eq!(line.at(20.0).unwrap().damping_ns_per_m2, 140e3);
        assert!(line.has_sleepers());
        assert_eq!(line.softest_modulus_n_per_m2(), Some(40e6));
        let b = line.breakpoints(100.0);
        assert_eq!(b.first(), Some(&[0.0, 40e6, 40e3]));
        assert_eq!(b.last(), Some(&[100.0, 40e6, 40e3]));
        assert!(b.windows(2).all(|w| w[0][0] <= w[1][0]));
        assert!(b.contains(&[60.0, 0.0, 0.0]));
    }
}
