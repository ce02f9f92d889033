//! Banded solves and products of several runs at once, their values
//! interleaved by lane: entry `i` of lane `l` at `i * L + l`, so the lanes of
//! one DOF are adjacent and one vector instruction serves them all.
//!
//! Each kernel performs, in each lane, exactly the floating-point operations
//! of its one-run counterpart in [`super::banded`], in the same order (no
//! fused multiply-add, no reassociation), so a lane's result is that run's
//! result to the bit; the lanes only share loads, indices and branches. The
//! kernels are compiled for the baseline x86-64 (SSE2: two lanes per
//! instruction) and for AVX2 (four), the product with `M` and `C` also for
//! AVX-512VL (four, with 32 registers: it measured faster there, the solves
//! did not), and the CPU's features choose one at run time
//! ([`multiversion`](mod@multiversion)).

use multiversion::multiversion;

use super::banded::{BandPair, BandedCholesky, flush_tiny};

/// The widest band the lane kernels take (`half_bandwidth + 1`).
pub const MAX_LANE_BAND: usize = 6;

/// The Cholesky factors `L` of `L` runs of the same size and bandwidth,
/// interleaved by lane (row `i`, band slot `k`, lane `l` at
/// `(i * W + k) * L + l`, with [`BandedCholesky`]'s slots).
#[derive(Clone, Debug)]
pub struct LaneCholesky<const L: usize> {
    n: usize,
    half_bandwidth: usize,
    band: Vec<f64>,
    inv_diag: Vec<f64>,
}

impl<const L: usize> LaneCholesky<L> {
    /// Room for `L` factors of `n` rows and half-bandwidth `half_bandwidth`
    /// (at most `MAX_LANE_BAND - 1`), all zero until set.
    pub fn zeros(n: usize, half_bandwidth: usize) -> Self {
        assert!(
            half_bandwidth < MAX_LANE_BAND,
            "half-bandwidth {half_bandwidth}"
        );
        let w = half_bandwidth + 1;
        Self {
            n,
            half_bandwidth,
            band: vec![0.0; n * w * L],
            inv_diag: vec![0.0; n * L],
        }
    }

    /// Sets lane `lane` to `chol` (of the same bandwidth and at most this
    /// size): a smaller factor's rows past its own are an identity
    /// decoupled from them, so zero loads there stay zero and its own rows
    /// solve to the bit as alone (a row past it adds `0 * 0` to none of
    /// them and subtracts `+0` from them in the backward solve).
    pub fn set_lane(&mut self, lane: usize, chol: &BandedCholesky) {
        let (band, inv_diag, hb) = chol.parts();
        assert!(inv_diag.len() <= self.n && hb == self.half_bandwidth && lane < L);
        let w = hb + 1;
        for (k, v) in band.iter().enumerate() {
            self.band[k * L + lane] = *v;
        }
        for (i, v) in inv_diag.iter().enumerate() {
            self.inv_diag[i * L + lane] = *v;
        }
        for i in inv_diag.len()..self.n {
            for k in 0..w {
                self.band[(i * w + k) * L + lane] = if k == hb { 1.0 } else { 0.0 };
            }
            self.inv_diag[i * L + lane] = 1.0;
        }
    }

    /// In place `x <- L^{-1} x` in every lane ([`BandedCholesky::forward`]).
    pub fn forward(&self, x: &mut [f64]) {
        assert_eq!(x.len(), self.n * L);
        let (b, d) = (&self.band, &self.inv_diag);
        match self.half_bandwidth {
            1 => forward_lanes::<L, 2>(b, d, x),
            2 => forward_lanes::<L, 3>(b, d, x),
            3 => forward_lanes::<L, 4>(b, d, x),
            4 => forward_lanes::<L, 5>(b, d, x),
            _ => forward_lanes::<L, 6>(b, d, x),
        }
    }

    /// In place `x <- L^{-T} x` in every lane ([`BandedCholesky::backward`]).
    pub fn backward(&self, x: &mut [f64]) {
        assert_eq!(x.len(), self.n * L);
        let (b, d) = (&self.band, &self.inv_diag);
        match self.half_bandwidth {
            1 => backward_lanes::<L, 2>(b, d, x),
            2 => backward_lanes::<L, 3>(b, d, x),
            3 => backward_lanes::<L, 4>(b, d, x),
            4 => backward_lanes::<L, 5>(b, d, x),
            _ => backward_lanes::<L, 6>(b, d, x),
        }
    }
}

/// The [`BandPair`]s (`M` and `C` by full rows) of `L` runs, interleaved by
/// lane (row `i`, slot `k` of its `2 (2b + 1)`, lane `l` at
/// `(i * 2w + k) * L + l`).
#[derive(Clone, Debug)]
pub struct LaneBandPair<const L: usize> {
    n: usize,
    half_bandwidth: usize,
    rows: Vec<f64>,
}

impl<const L: usize> LaneBandPair<L> {
    /// Room for `L` pairs of `n` rows and half-bandwidth `half_bandwidth`.
    pub fn zeros(n: usize, half_bandwidth: usize) -> Self {
        assert!(
            half_bandwidth < MAX_LANE_BAND,
            "half-bandwidth {half_bandwidth}"
        );
        Self {
            n,
            half_bandwidth,
            rows: vec![0.0; n * 2 * (2 * half_bandwidth + 1) * L],
        }
    }

    /// Sets lane `lane` to `pair` (of the same bandwidth and at most this
    /// size; the rows past a smaller pair's are zero, and so are its
    /// entries past its last column, so they add `+0` to its own rows).
    pub fn set_lane(&mut self, lane: usize, pair: &BandPair) {
        let (diagonals, n, hb) = pair.parts();
        assert!(n <= self.n && hb == self.half_bandwidth && lane < L);
        let w = 2 * hb + 1;
        // the pair's diagonal k of A at k n + i, of B at (w + k) n + i
        for i in 0..n {
            for k in 0..2 * w {
                self.rows[(i * 2 * w + k) * L + lane] = diagonals[k * n + i];
            }
        }
        for v in self.rows[n * 2 * w * L..].iter_mut().skip(lane).step_by(L) {
            *v = 0.0;
        }
    }

    /// `y = A p + B q` in every lane ([`BandPair::mul2`]).
    pub fn mul2(&self, p: &[f64], q: &[f64], y: &mut [f64]) {
        assert!(p.len() == self.n * L && q.len() == self.n * L && y.len() == self.n * L);
        let r = &self.rows;
        match self.half_bandwidth {
            1 => mul2_lanes::<L, L, 3>(r, p, q, y),
            2 => mul2_lanes::<L, L, 5>(r, p, q, y),
            3 => mul2_lanes::<L, L, 7>(r, p, q, y),
            4 => mul2_lanes::<L, L, 9>(r, p, q, y),
            _ => mul2_lanes::<L, L, 11>(r, p, q, y),
        }
    }
}

impl LaneBandPair<1> {
    /// `y = A p + B q` in each of `K` lanes (`p`, `q` and `y` interleaved
    /// by `K`) with this one pair in all of them: the operations of
    /// [`LaneBandPair::mul2`] of `K` lanes that all hold this pair, each
    /// entry read once for all lanes.
    pub fn mul2_in_lanes<const K: usize>(&self, p: &[f64], q: &[f64], y: &mut [f64]) {
        assert!(p.len() == self.n * K && q.len() == self.n * K && y.len() == self.n * K);
        let r = &self.rows;
        match self.half_bandwidth {
            1 => mul2_lanes::<K, 1, 3>(r, p, q, y),
            2 => mul2_lanes::<K, 1, 5>(r, p, q, y),
            3 => mul2_lanes::<K, 1, 7>(r, p, q, y),
            4 => mul2_lanes::<K, 1, 9>(r, p, q, y),
            _ => mul2_lanes::<K, 1, 11>(r, p, q, y),
        }
    }
}

/// `forward_kernel` of banded.rs in every lane: the first `b` rows by the
/// general path, then the rows of full width. The values are taken as
/// `[f64; L]` (a DOF's lanes), so each operation is one on all lanes.
#[multiversion(targets("x86_64+avx2"))]
fn forward_lanes<const L: usize, const W: usize>(band: &[f64], inv_diag: &[f64], x: &mut [f64]) {
    let b = W - 1;
    let (band, _) = band.as_chunks::<L>();
    let (inv_diag, _) = inv_diag.as_chunks::<L>();
    let (x, _) = x.as_chunks_mut::<L>();
    let n = x.len();
    for i in 0..b.min(n) {
        let mut s = x[i];
        for j in 0..i {
            let (c, xj) = (band[i * W + b - (i - j)], x[j]);
            for l in 0..L {
                s[l] -= c[l] * xj[l];
            }
        }
        for l in 0..L {
            s[l] = flush_tiny(s[l] * inv_diag[i][l]);
        }
        x[i] = s;
    }
    if n <= b {
        return;
    }
    // the last b results carried in registers (`w[k]` is `x[i - b + k]`),
    // so a row does not wait on the store and load of the row before
    let mut w = [[0.0; L]; MAX_LANE_BAND];
    w[..b].copy_from_slice(&x[..b]);
    for i in b..n {
        let row: &[[f64; L]; W] = band[i * W..i * W + W].try_into().expect("row of width W");
        let mut s = x[i];
        for k in 0..b {
            for l in 0..L {
                s[l] -= row[k][l] * w[k][l];
            }
        }
        for l in 0..L {
            s[l] = flush_tiny(s[l] * inv_diag[i][l]);
        }
        x[i] = s;
        for k in 0..b - 1 {
            w[k] = w[k + 1];
        }
        w[b - 1] = s;
    }
}

/// `backward_kernel` of banded.rs in every lane: the rows of full width from
/// the end, then the first `b` rows by the general path.
#[multiversion(targets("x86_64+avx2"))]
fn backward_lanes<const L: usize, const W: usize>(band: &[f64], inv_diag: &[f64], x: &mut [f64]) {
    let b = W - 1;
    let (band, _) = band.as_chunks::<L>();
    let (inv_diag, _) = inv_diag.as_chunks::<L>();
    let (x, _) = x.as_chunks_mut::<L>();
    let n = x.len();
    if n > b {
        // the b entries above the row carried in registers, partly reduced
        // (`w[k]` is `x[i - b + 1 + k]`), each taking its rows' terms in the
        // same order as in memory
        let mut w = [[0.0; L]; MAX_LANE_BAND];
        w[..b].copy_from_slice(&x[n - b..]);
        for i in (b..n).rev() {
            let row: &[[f64; L]; W] = band[i * W..i * W + W].try_into().expect("row of width W");
            let mut xi = w[b - 1];
            for l in 0..L {
                xi[l] = flush_tiny(xi[l] * inv_diag[i][l]);
            }
            x[i] = xi;
            let mut e = x[i - b];
            for l in 0..L {
                e[l] -= row[0][l] * xi[l];
            }
            for k in 1..b {
                for l in 0..L {
                    w[k - 1][l] -= row[k][l] * xi[l];
                }
            }
            for k in (1..b).rev() {
                w[k] = w[k - 1];
            }
            w[0] = e;
        }
        x[..b].copy_from_slice(&w[..b]);
    }
    for i in (0..b.min(n)).rev() {
        let mut xi = x[i];
        for l in 0..L {
            xi[l] = flush_tiny(xi[l] * inv_diag[i][l]);
        }
        x[i] = xi;
        for j in 0..i {
            let c = band[i * W + b - (i - j)];
            for l in 0..L {
                x[j][l] -= c[l] * xi[l];
            }
        }
    }
}

/// `BandPair::mul2` in every lane: the first and last `hb` rows skip the
/// entries outside the matrix, the others take all `W = 2 hb + 1`
/// (docs/performance.md, "The Monte Carlo study's own windows").
#[multiversion(targets("x86_64+avx512f+avx512vl+avx2", "x86_64+avx2"))]
fn mul2_lanes<const L: usize, const S: usize, const W: usize>(
    rows: &[f64],
    p: &[f64],
    q: &[f64],
    y: &mut [f64],
) {
    let hb = (W - 1) / 2;
    // the matrices' lanes: `L` of their own, or one for all (`S = 1`)
    let (rows, _) = rows.as_chunks::<S>();
    let at = |x: &[f64; S], l: usize| x[if S == 1 { 0 } else { l }];
    let (p, _) = p.as_chunks::<L>();
    let (q, _) = q.as_chunks::<L>();
    let (y, _) = y.as_chunks_mut::<L>();
    let n = y.len();
    let edge = |i: usize, y: &mut [[f64; L]]| {
        let row = &rows[i * 2 * W..(i + 1) * 2 * W];
        let mut acc = [0.0; L];
        for k in 0..W {
            let j = i as isize + k as isize - hb as isize;
            if j >= 0 && (j as usize) < n {
                let j = j as usize;
                for l in 0..L {
                    acc[l] += at(&row[k], l) * p[j][l] + at(&row[W + k], l) * q[j][l];
                }
            }
        }
        y[i] = acc;
    };
    if n <= 2 * hb {
        for i in 0..n {
            edge(i, y);
        }
        return;
    }
    for i in 0..hb {
        edge(i, y);
    }
    // the row's window of `p` and `q` carried in registers, shifted by one
    // entry a row
    let mut pw: [[f64; L]; W] = p[..W].try_into().expect("W entries");
    let mut qw: [[f64; L]; W] = q[..W].try_into().expect("W entries");
    for i in hb..n - hb {
        let a: &[[f64; S]; W] = rows[i * 2 * W..i * 2 * W + W].try_into().expect("W slots");
        let c: &[[f64; S]; W] = rows[i * 2 * W + W..(i + 1) * 2 * W]
            .try_into()
            .expect("W slots");
        let mut acc = [0.0; L];
        for k in 0..W {
            for l in 0..L {
                acc[l] += at(&a[k], l) * pw[k][l] + at(&c[k], l) * qw[k][l];
            }
        }
        y[i] = acc;
        if i + hb + 1 < n {
            for k in 0..W - 1 {
                pw[k] = pw[k + 1];
                qw[k] = qw[k + 1];
            }
            pw[W - 1] = p[i + hb + 1];
            qw[W - 1] = q[i + hb + 1];
        }
    }
    for i in n - hb..n {
        edge(i, y);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::banded::SymBanded;

    /// A positive definite banded matrix whose entries depend on `seed`.
    fn sample(n: usize, b: usize, seed: f64) -> SymBanded {
        let mut a = SymBanded::zeros(n, b);
        for i in 0..n {
            a.add(i, i, 10.0 + i as f64 * 0.1 + seed);
            for d in 1..=b.min(i) {
                let sign = if (i + d) % 3 == 0 { -0.7 } else { 1.0 };
                a.add(i, i - d, sign * (1.0 + seed * 0.37) / (1.0 + d as f64));
            }
        }
        a
    }

    /// The bits of `x`, so that `-0.0` and `+0.0` differ.
    fn bits(x: &[f64]) -> Vec<u64> {
        x.iter().map(|v| v.to_bits()).collect()
    }

    fn lane_column<const L: usize>(x: &[f64], lane: usize) -> Vec<f64> {
        x.iter().skip(lane).step_by(L).copied().collect()
    }

    /// Each lane's solves and product equal the one-run kernels' to the bit,
    /// for every supported bandwidth, short and long matrices, and values
    /// that span many orders of magnitude (so a reordered sum would show).
    fn lanes_equal_single_runs<const L: usize>() {
        for b in 1..MAX_LANE_BAND {
            for n in [1, 2, 3, 5, 11, 40] {
                let mats: Vec<SymBanded> = (0..L).map(|l| sample(n, b, l as f64 * 0.9)).collect();
                let dampings: Vec<SymBanded> =
                    (0..L).map(|l| sample(n, b, 3.0 + l as f64)).collect();
                let mut lc = LaneCholesky::<L>::zeros(n, b);
                let mut lp = LaneBandPair::<L>::zeros(n, b);
                let chols: Vec<BandedCholesky> = mats
                    .iter()
                    .map(|m| BandedCholesky::factor(m).unwrap())
                    .collect();
                let pairs: Vec<BandPair> = mats
                    .iter()
                    .zip(&dampings)
                    .map(|(m, c)| BandPair::new(m, c))
                    .collect();
                for l in 0..L {
                    lc.set_lane(l, &chols[l]);
                    lp.set_lane(l, &pairs[l]);
                }
                let value = |i: usize, l: usize| {
                    ((i * 7 + l * 3) as f64).sin() * 10f64.powi((i % 9) as i32 - 4)
                };
                let mut x: Vec<f64> = (0..n * L).map(|k| value(k / L, k % L)).collect();
                let q: Vec<f64> = (0..n * L).map(|k| value(k / L + 5, k % L)).collect();
                let mut y = vec![0.0; n * L];
                lp.mul2(&x, &q, &mut y);
                // and lane 0's pair in every lane, held once
                let mut one = LaneBandPair::<1>::zeros(n, b);
                one.set_lane(0, &pairs[0]);
                let mut y_one = vec![0.0; n * L];
                one.mul2_in_lanes::<L>(&x, &q, &mut y_one);
                for (l, pair) in pairs.iter().enumerate() {
                    let (pl, ql) = (lane_column::<L>(&x, l), lane_column::<L>(&q, l));
                    let mut yl = vec![0.0; n];
                    pair.mul2(&pl, &ql, &mut yl);
                    assert_eq!(
                        bits(&lane_column::<L>(&y, l)),
                        bits(&yl),
                        "mul2 b={b} n={n} lane {l}"
                    );
                    pairs[0].mul2(&pl, &ql, &mut yl);
                    assert_eq!(
                        bits(&lane_column::<L>(&y_one, l)),
                        bits(&yl),
                        "mul2 of one pair b={b} n={n} lane {l}"
                    );
                }
                let before = x.clone();
                lc.forward(&mut x);
                for (l, chol) in chols.iter().enumerate() {
                    let mut xl = lane_column::<L>(&before, l);
                    chol.forward(&mut xl);
                    assert_eq!(
                        bits(&lane_column::<L>(&x, l)),
                        bits(&xl),
                        "forward b={b} n={n} lane {l}"
                    );
                }
                let before = x.clone();
                lc.backward(&mut x);
                for (l, chol) in chols.iter().enumerate() {
                    let mut xl = lane_column::<L>(&before, l);
                    chol.backward(&mut xl);
                    assert_eq!(
                        bits(&lane_column::<L>(&x, l)),
                        bits(&xl),
                        "backward b={b} n={n} lane {l}"
                    );
                }
            }
        }
    }

    /// Lanes of different sizes in one batch: each lane's own rows are its
    /// run's alone to the bit, the padding rows stay zero.
    fn padded_lanes_equal_single_runs<const L: usize>() {
        for b in 1..MAX_LANE_BAND {
            let sizes: Vec<usize> = (0..L).map(|l| 30 + 3 * l).collect();
            let big = sizes[L - 1];
            let mats: Vec<SymBanded> = sizes
                .iter()
                .enumerate()
                .map(|(l, &n)| sample(n, b, l as f64 * 0.7))
                .collect();
            let chols: Vec<BandedCholesky> = mats
                .iter()
                .map(|m| BandedCholesky::factor(m).unwrap())
                .collect();
            let pairs: Vec<BandPair> = mats.iter().map(|m| BandPair::new(m, m)).collect();
            let mut lc = LaneCholesky::<L>::zeros(big, b);
            let mut lp = LaneBandPair::<L>::zeros(big, b);
            for l in 0..L {
                lc.set_lane(l, &chols[l]);
                lp.set_lane(l, &pairs[l]);
            }
            let mut p = vec![0.0; big * L];
            for (l, &n) in sizes.iter().enumerate() {
                for i in 0..n {
                    p[i * L + l] = ((i + 2 * l) as f64).cos() * 10f64.powi((i % 7) as i32 - 3);
                }
            }
            let mut y = vec![0.0; big * L];
            lp.mul2(&p, &p, &mut y);
            let mut x = y.clone();
            lc.forward(&mut x);
            let forwarded = x.clone();
            lc.backward(&mut x);
            for (l, &n) in sizes.iter().enumerate() {
                let pl: Vec<f64> = lane_column::<L>(&p, l)[..n].to_vec();
                let mut yl = vec![0.0; n];
                pairs[l].mul2(&pl, &pl, &mut yl);
                let col = lane_column::<L>(&y, l);
                assert_eq!(bits(&col[..n]), bits(&yl), "mul2 b={b} lane {l}");
                assert!(col[n..].iter().all(|v| *v == 0.0), "mul2 padding b={b}");
                chols[l].forward(&mut yl);
                let col = lane_column::<L>(&forwarded, l);
                assert_eq!(bits(&col[..n]), bits(&yl), "forward b={b} lane {l}");
                assert!(col[n..].iter().all(|v| *v == 0.0), "forward padding b={b}");
                chols[l].backward(&mut yl);
                let col = lane_column::<L>(&x, l);
                assert_eq!(bits(&col[..n]), bits(&yl), "backward b={b} lane {l}");
                assert!(col[n..].iter().all(|v| *v == 0.0), "backward padding b={b}");
            }
        }
    }

    #[test]
    fn lanes_of_different_sizes_equal_single_runs_to_the_bit() {
        padded_lanes_equal_single_runs::<4>();
        padded_lanes_equal_single_runs::<8>();
    }

    #[test]
    fn four_lanes_equal_single_runs_to_the_bit() {
        lanes_equal_single_runs::<4>();
    }

    #[test]
    fn eight_lanes_equal_single_runs_to_the_bit() {
        lanes_equal_single_runs::<8>();
    }

    #[test]
    fn two_lanes_equal_single_runs_to_the_bit() {
        lanes_equal_single_runs::<2>();
    }
}
