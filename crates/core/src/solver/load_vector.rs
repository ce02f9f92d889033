//! A forward-solved load vector `y = L^-1 N` of the condensed solve, kept
//! only where it is not negligible: a wheel's (or a constraint's) load
//! decays within metres, so each step solves and dots it locally.

use crate::linalg::banded::{BandedCholesky, same_bits};

/// Relative size below which a forward-solved load vector is cut off (its tail
/// is then below double-precision round-off of the retained part).
const LOCAL_CUTOFF: f64 = 1e-17;

/// A wheel's load on the rail: the DOFs of its element and their weights.
pub(super) type WheelLoad = ([Option<usize>; 4], [f64; 4]);

/// Whether two loads are the same to the bit (their solves through one
/// factor are then the same).
pub(super) fn same_load(a: &WheelLoad, b: &WheelLoad) -> bool {
    a.0 == b.0 && same_bits(&a.1, &b.1)
}

/// A forward-solved load vector `L^-1 N_j`, nonzero on `start..end`.
pub(super) struct LocalVector {
    start: usize,
    end: usize,
    values: Vec<f64>,
}

impl LocalVector {
    /// A vector of `n` entries, empty.
    pub(super) fn zeros(n: usize) -> Self {
        Self {
            start: 0,
            end: 0,
            values: vec![0.0; n],
        }
    }

    /// All its entries (for diagnostics).
    pub(super) fn values(&self) -> &[f64] {
        &self.values
    }

    /// The entries it holds, from `start` on.
    pub(super) fn range(&self) -> (usize, &[f64]) {
        (self.start, &self.values[self.start..self.end])
    }

    /// `y . full`.
    pub(super) fn dot_full(&self, full: &[f64]) -> f64 {
        self.values[self.start..self.end]
            .iter()
            .zip(&full[self.start..self.end])
            .map(|(a, b)| a * b)
            .sum()
    }

    /// `y . full` with `full` lane `lane` of a batch's interleaved vector
    /// (entry `i` at `full[i][lane]`), the same products summed in the same
    /// order as [`Self::dot_full`].
    pub(super) fn dot_lane<const L: usize>(&self, full: &[[f64; L]], lane: usize) -> f64 {
        if L == 1 {
            return self.dot_full(full.as_flattened());
        }
        self.values[self.start..self.end]
            .iter()
            .zip(&full[self.start..self.end])
            .map(|(a, b)| a * b[lane])
            .sum()
    }

    /// `(y . full, y . y)` of each of the `K` vectors `vectors` (`full` as
    /// in [`Self::dot_lane`]): each sum the products of [`Self::dot_lane`]
    /// and of [`Self::dot`] of the vector with itself, in their order, the
    /// `2 K` sums taken in lockstep so that one's chain of additions
    /// overlaps the others' (alone, each waits on its last addition).
    #[inline(always)]
    pub(super) fn dots<const L: usize, const K: usize>(
        vectors: &[LocalVector],
        full: &[[f64; L]],
        lane: usize,
    ) -> [(f64, f64); K] {
        let (by_full, by_self) = Self::lockstep::<L, K, true>(vectors, full, lane);
        // `dot` of an empty vector with itself is +0.0 (as for any two
        // that do not overlap), not the sum of no terms
        std::array::from_fn(|k| {
            let empty = vectors[k].start >= vectors[k].end;
            (by_full[k], if empty { 0.0 } else { by_self[k] })
        })
    }

    /// The lockstep sums of [`Self::dots`]: each vector's `y . full`, and
    /// with `WITH_SELF` its `y . y` (else the sum of no terms).
    #[inline(always)]
    fn lockstep<const L: usize, const K: usize, const WITH_SELF: bool>(
        vectors: &[LocalVector],
        full: &[[f64; L]],
        lane: usize,
    ) -> ([f64; K], [f64; K]) {
        assert_eq!(vectors.len(), K, "{K} vectors");
        // the sum of no terms, where `Iterator::sum` starts
        let none: f64 = std::iter::empty::<f64>().sum();
        let (mut by_full, mut by_self) = ([none; K], [none; K]);
        let ranges: [(usize, &[f64]); K] = std::array::from_fn(|k| vectors[k].range());
        let full = |i: usize| full[i][lane];
        let steps = ranges.iter().map(|(_, y)| y.len()).min().unwrap_or(0);
        let mut add = |k: usize, t: usize, yt: f64| {
            by_full[k] += yt * full(ranges[k].0 + t);
            if WITH_SELF {
                by_self[k] += yt * yt;
            }
        };
        for t in 0..steps {
            for (k, (_, y)) in ranges.iter().enumerate() {
                add(k, t, y[t]);
            }
        }
        for (k, (_, y)) in ranges.iter().enumerate() {
            for (t, &yt) in y.iter().enumerate().skip(steps) {
                add(k, t, yt);
            }
        }
        (by_full, by_self)
    }

    /// Takes `other`'s entries (the same load solved through the same
    /// factor: a batch lane's copy of another's).
    pub(super) fn copy_from(&mut self, other: &LocalVector) {
        let (start, end) = (other.start, other.end);
        self.values[start..end].copy_from_slice(&other.values[start..end]);
        (self.start, self.end) = (start, end);
    }

    /// `y . full` of each of the `K` vectors `vectors` (`full` as in
    /// [`Self::dot_lane`]), the sums of [`Self::dot_lane`] taken in
    /// lockstep as in [`Self::dots`].
    #[inline(always)]
    pub(super) fn dots_lane<const L: usize, const K: usize>(
        vectors: &[LocalVector],
        full: &[[f64; L]],
        lane: usize,
    ) -> [f64; K] {
        Self::lockstep::<L, K, false>(vectors, full, lane).0
    }

    /// Whether `y` and `other` hold entries at a common place (if not,
    /// [`Self::dot`] is `+0.0`).
    pub(super) fn overlaps(&self, other: &LocalVector) -> bool {
        self.start.max(other.start) < self.end.min(other.end)
    }

    /// `y . other`.
    pub(super) fn dot(&self, other: &LocalVector) -> f64 {
        let (s, e) = (self.start.max(other.start), self.end.min(other.end));
        if s >= e {
            return 0.0;
        }
        self.values[s..e]
            .iter()
            .zip(&other.values[s..e])
            .map(|(a, b)| a * b)
            .sum()
    }

    /// Forward-solves the load with weights `vals` at `dofs` through `chol`
    /// (`half_bandwidth` that of the track's matrices), locally.
    pub(super) fn forward(
        &mut self,
        chol: &BandedCholesky,
        half_bandwidth: usize,
        dofs: &[Option<usize>],
        vals: &[f64],
    ) {
        let Some((start, last)) = self.load(dofs, vals) else {
            return;
        };
        let end = chol.forward_local(
            &mut self.values,
            start,
            last,
            LOCAL_CUTOFF,
            half_bandwidth + 1,
        );
        self.start = start;
        self.end = end;
    }

    /// [`Self::forward`] of four loads into four vectors at once (the
    /// solves interleaved, each the same as alone).
    pub(super) fn forward_four(
        vectors: &mut [LocalVector],
        chol: &BandedCholesky,
        half_bandwidth: usize,
        loads: &[WheelLoad; 4],
    ) {
        let mut range = [None; 4];
        for ((v, (dofs, vals)), r) in vectors.iter_mut().zip(loads).zip(&mut range) {
            *r = v.load(dofs, vals);
        }
        let (Some(ra), Some(rb), Some(rc), Some(rd)) = (range[0], range[1], range[2], range[3])
        else {
            // a load off the rail: each alone (the empty one stays empty)
            for (v, (dofs, vals)) in vectors.iter_mut().zip(loads) {
                v.forward(chol, half_bandwidth, dofs, vals);
            }
            return;
        };
        let range = [ra, rb, rc, rd];
        let [a, b, c, d] = vectors else {
            panic!("four vectors");
        };
        let ends = chol.forward_local_lanes(
            [&mut a.values, &mut b.values, &mut c.values, &mut d.values],
            range.map(|r| r.0),
            range.map(|r| r.1),
            LOCAL_CUTOFF,
            half_bandwidth + 1,
        );
        for ((v, r), end) in [a, b, c, d].into_iter().zip(range).zip(ends) {
            v.start = r.0;
            v.end = end;
        }
    }

    /// Writes the load into the vector: its first and last DOF, or None
    /// (the vector made empty) if it loads no DOF.
    fn load(&mut self, dofs: &[Option<usize>], vals: &[f64]) -> Option<(usize, usize)> {
        let mut start = usize::MAX;
        let mut last = 0;
        for d in dofs.iter().flatten() {
            start = start.min(*d);
            last = last.max(*d);
        }
        if start == usize::MAX {
            self.start = 0;
            self.end = 0;
            return None;
        }
        for v in &mut self.values[start..=last] {
            *v = 0.0;
        }
        for (d, w) in dofs.iter().zip(vals) {
            if let Some(i) = d {
                self.values[*i] += w;
            }
        }
        Some((start, last))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A vector of `n` entries holding `values` from `start` on.
    fn vector(n: usize, start: usize, values: &[f64]) -> LocalVector {
        let mut v = LocalVector::zeros(n);
        v.values[start..start + values.len()].copy_from_slice(values);
        (v.start, v.end) = (start, start + values.len());
        v
    }

    /// Values across many orders of magnitude, zeros of both signs.
    fn value(i: usize, seed: u64) -> f64 {
        let h = (i as u64 + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ seed;
        match h % 9 {
            0 => 0.0,
            1 => -0.0,
            2 => 1e-300 * (h % 7) as f64,
            _ => ((h >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 10f64.powi((h % 13) as i32 - 6),
        }
    }

    /// The lockstep sums are those of `dot_lane` and of `dot` with itself
    /// (and `dots_lane`'s those of `dot_lane`), to the bit, for vectors of different starts and lengths (one empty, one
    /// of a single entry, sums that are a zero of either sign).
    #[test]
    fn dots_in_lockstep_are_each_vectors_own_sums() {
        const L: usize = 4;
        let n = 64;
        let full: Vec<[f64; L]> = (0..n)
            .map(|i| std::array::from_fn(|l| value(i * L + l, 7)))
            .collect();
        let shapes = [
            (3, 20),
            (10, 17),
            (0, 0),
            (30, 1),
            (5, 40),
            (12, 3),
            (50, 14),
        ];
        let vectors: Vec<LocalVector> = shapes
            .iter()
            .enumerate()
            .map(|(k, &(start, len))| {
                let vals: Vec<f64> = (0..len).map(|i| value(i, 100 + k as u64)).collect();
                vector(n, start, &vals)
            })
            .collect();
        let zeros = [vector(n, 4, &[-0.0, -0.0]), vector(n, 8, &[0.0, -0.0])];
        let bits = |(a, b): (f64, f64)| (a.to_bits(), b.to_bits());
        for lane in 0..L {
            for group in vectors.windows(4).chain([&zeros[..]]) {
                let own: Vec<_> = group
                    .iter()
                    .map(|v| bits((v.dot_lane(&full, lane), v.dot(v))))
                    .collect();
                let got: Vec<_> = if group.len() == 4 {
                    LocalVector::dots::<L, 4>(group, &full, lane)
                        .map(bits)
                        .to_vec()
                } else {
                    group
                        .iter()
                        .map(|v| {
                            bits(LocalVector::dots::<L, 1>(std::slice::from_ref(v), &full, lane)[0])
                        })
                        .collect()
                };
                assert_eq!(got, own, "lane {lane}");
                if group.len() == 4 {
                    let by_full = LocalVector::dots_lane::<L, 4>(group, &full, lane);
                    let own: Vec<u64> = own.iter().map(|o| o.0).collect();
                    assert_eq!(by_full.map(f64::to_bits).to_vec(), own, "lane {lane}");
                }
            }
        }
    }
}
