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

    /// The line with its modulus times `factor` over each stretch
    /// `(from_m, to_m, factor)` of `stretches` (in chainage order, not
    /// overlapping): a piece under a stretch is cut at the stretch's ends
    /// and scaled, the base under one becomes a piece of its own; sleepers
    /// stay sleepers, the damping stays, and the pieces no stretch touches
    /// are kept as they are.
    pub fn scaled(&self, stretches: &[(f64, f64, f64)]) -> Self {
        let scale = |f: Foundation, factor: f64| Foundation {
            modulus_n_per_m2: f.modulus_n_per_m2 * factor,
            ..f
        };
        // the stretches overlapping `from..to`
        let over = |from: f64, to: f64| {
            let first = stretches.partition_point(|s| s.1 <= from);
            stretches[first..].iter().take_while(move |s| s.0 < to)
        };
        let mut pieces = Vec::with_capacity(self.pieces.len() + 2 * stretches.len());
        let gap = |from: f64, to: f64, pieces: &mut Vec<FoundationPiece>| {
            let Some(base) = self.base else { return };
            for &(a, b, factor) in over(from, to) {
                let f = scale(base, factor);
                pieces.push(FoundationPiece {
                    from_m: a.max(from),
                    to_m: b.min(to),
                    support: PieceSupport::Foundation { start: f, end: f },
                });
            }
        };
        let mut previous_end = f64::NEG_INFINITY;
        for p in &self.pieces {
            if p.from_m > previous_end {
                gap(previous_end, p.from_m, &mut pieces);
            }
            previous_end = p.to_m;
            let PieceSupport::Foundation { start, end } = p.support else {
                pieces.push(*p);
                continue;
            };
            if over(p.from_m, p.to_m).next().is_none() {
                pieces.push(*p);
                continue;
            }
            // the piece's own value at x, its end exactly at `to_m`
            let at = |x: f64| {
                if x >= p.to_m {
                    end
                } else {
                    start.lerp(end, (x - p.from_m) / (p.to_m - p.from_m))
                }
            };
            let mut cut = |a: f64, b: f64, factor: f64| {
                if b > a {
                    pieces.push(FoundationPiece {
                        from_m: a,
                        to_m: b,
                        support: PieceSupport::Foundation {
                            start: scale(at(a), factor),
                            end: scale(at(b), factor),
                        },
                    });
                }
            };
            let mut x = p.from_m;
            for &(a, b, factor) in over(p.from_m, p.to_m) {
                cut(x, a.max(x), 1.0);
                let to = b.min(p.to_m);
                cut(a.max(x), to, factor);
                x = to;
            }
            cut(x, p.to_m, 1.0);
        }
        gap(previous_end, f64::INFINITY, &mut pieces);
        Self {
            base: self.base,
            pieces,
            modulus_factors: self.modulus_factors.clone(),
            element_length_m: self.element_length_m,
        }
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

    #[test]
    fn a_scaled_line_multiplies_the_modulus_over_each_stretch_only() {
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
                    from_m: 50.0,
                    to_m: 55.0,
                    support: PieceSupport::Foundation {
                        start: f(80e6),
                        end: f(80e6),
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
        let s = line.scaled(&[(5.0, 15.0, 0.5), (25.0, 35.0, 0.25), (65.0, 68.0, 0.1)]);
        let k = |x: f64| s.at(x).map(|f| f.modulus_n_per_m2);
        let near = |x: f64, want: f64| {
            let got = k(x).unwrap();
            assert!((got - want).abs() < 1e-9 * want, "x = {x}: {got} vs {want}");
        };
        near(7.0, 20e6);
        near(12.0, 30e6);
        near(20.0, 140e6);
        near(27.0, 52.5e6);
        near(32.0, 10e6);
        near(36.0, 40e6);
        assert_eq!(k(66.0), None);
        // the damping stays, the untouched piece is the same piece
        let c = |l: &FoundationLine| l.at(12.0).unwrap().damping_ns_per_m2;
        assert!((c(&s) - c(&line)).abs() < 1e-9 * c(&line));
        assert!(s.pieces.contains(&line.pieces[1]));
        assert!(s.pieces.windows(2).all(|w| w[0].to_m <= w[1].from_m));
        assert_eq!(s.softest_modulus_n_per_m2(), Some(10e6));
    }
}
