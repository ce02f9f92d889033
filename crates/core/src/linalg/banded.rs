//! Symmetric banded matrices and their Cholesky factorization `A = L L^T`.
//!
//! The track's matrices (Hermite beam + supports) have a half-bandwidth of 3 to 5
//! DOFs, so storing only the lower band makes assembly, products and solves O(n).
//! Storage is row-major: row `i` holds `A[i][i-b..=i]` in `band[i*(b+1)..]`, with
//! the diagonal last; entries left of column 0 are zero padding.
//!
//! Hand-written rather than taken from a crate because it wins: about 36 times
//! faster than `nalgebra-sparse`'s `CscCholesky` on the 2 km track's matrix
//! (`cargo bench -p railvti-bench --bench factorization`; figures in
//! docs/architecture.md, "Dependencies").

/// Magnitude below which the solves and the time step store zero (issue 13).
///
/// Far from a load the track's response decays like `e^(-beta x)`; on a long
/// track it would pass below `f64::MIN_POSITIVE` (2.2e-308) into subnormal
/// numbers, which Intel CPUs compute through microcode assists about 100 times
/// slower. A value of 1e-200 m (or m/s, m/s^2) is physically nothing, yet it
/// leaves a margin of 10^108 above the subnormal range, so no single product or
/// difference of stored values and matrix coefficients becomes subnormal.
/// Flushing in software (rather than the CPU's flush-to-zero mode, which Rust
/// treats as undefined behaviour) keeps the result the same on every CPU.
pub const FLUSH_BELOW: f64 = 1e-200;

/// `x`, or 0 when `|x| < FLUSH_BELOW` (branch-free).
#[inline(always)]
pub fn flush_tiny(x: f64) -> f64 {
    if x.abs() < FLUSH_BELOW { 0.0 } else { x }
}

/// A symmetric matrix stored by its lower band.
#[derive(Clone, Debug)]
pub struct SymBanded {
    n: usize,
    half_bandwidth: usize,
    band: Vec<f64>,
}

impl SymBanded {
    /// An `n x n` zero matrix with half-bandwidth `half_bandwidth`.
    pub fn zeros(n: usize, half_bandwidth: usize) -> Self {
        Self {
            n,
            half_bandwidth,
            band: vec![0.0; n * (half_bandwidth + 1)],
        }
    }

    /// Number of rows (= columns).
    pub fn size(&self) -> usize {
        self.n
    }

    /// Half-bandwidth `b`: `A[i][j] = 0` for `|i - j| > b`.
    pub fn half_bandwidth(&self) -> usize {
        self.half_bandwidth
    }

    #[inline]
    fn slot(&self, i: usize, j: usize) -> usize {
        // caller guarantees j <= i and i - j <= b
        i * (self.half_bandwidth + 1) + self.half_bandwidth - (i - j)
    }

    /// Entry `A[i][j]` (zero outside the band).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        if i - j > self.half_bandwidth {
            0.0
        } else {
            self.band[self.slot(i, j)]
        }
    }

    /// Adds `value` to `A[i][j]` (and so to `A[j][i]`).
    ///
    /// # Panics
    /// If `(i, j)` lies outside the band: that is a bug in the assembly, not user input.
    pub fn add(&mut self, i: usize, j: usize, value: f64) {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        assert!(
            i - j <= self.half_bandwidth,
            "entry ({i},{j}) outside half-bandwidth {}",
            self.half_bandwidth
        );
        let s = self.slot(i, j);
        self.band[s] += value;
    }

    /// Adds the symmetric element matrix `ke` at the distinct global DOFs `dofs`.
    pub fn add_element<const N: usize>(&mut self, dofs: &[usize; N], ke: &[[f64; N]; N]) {
        for a in 0..N {
            for b in 0..=a {
                self.add(dofs[a], dofs[b], ke[a][b]);
            }
        }
    }

    /// `self = self + factor * other` (same size and bandwidth).
    pub fn add_scaled(&mut self, factor: f64, other: &SymBanded) {
        assert_eq!(self.n, other.n);
        assert_eq!(self.half_bandwidth, other.half_bandwidth);
        for (a, b) in self.band.iter_mut().zip(&other.band) {
            *a += factor * b;
        }
    }

    /// `y = A x`.
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        self.mul_add_vec(x, y);
    }

    /// `y += A x`.
    pub fn mul_add_vec(&self, x: &[f64], y: &mut [f64]) {
        assert!(x.len() == self.n && y.len() == self.n);
        match self.half_bandwidth {
            1 => sym_mul_add::<2>(&self.band, x, y),
            2 => sym_mul_add::<3>(&self.band, x, y),
            3 => sym_mul_add::<4>(&self.band, x, y),
            4 => sym_mul_add::<5>(&self.band, x, y),
            5 => sym_mul_add::<6>(&self.band, x, y),
            _ => sym_mul_add_any(&self.band, self.half_bandwidth, x, y),
        }
    }

    /// Dense copy (tests and small eigenproblems only).
    pub fn to_dense(&self) -> nalgebra::DMatrix<f64> {
        nalgebra::DMatrix::from_fn(self.n, self.n, |i, j| self.get(i, j))
    }
}

/// Error of a Cholesky factorization: the matrix is not positive definite.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("matrix is not positive definite (pivot {pivot:.3e} at row {row})")]
pub struct NotPositiveDefinite {
    /// Row at which the factorization broke down.
    pub row: usize,
    /// The non-positive pivot found there.
    pub pivot: f64,
}

/// Whether `a` and `b` hold the same values to the bit (`-0.0` is not
/// `+0.0`, a NaN is its own payload).
pub(crate) fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// Banded Cholesky factor `L` with `A = L L^T`, same storage as [`SymBanded`],
/// plus the reciprocals of its diagonal (the solves multiply, never divide).
#[derive(Clone, Debug)]
pub struct BandedCholesky {
    l: SymBanded,
    inv_diag: Vec<f64>,
}

impl BandedCholesky {
    /// Factors `a`; O(n b^2).
    pub fn factor(a: &SymBanded) -> Result<Self, NotPositiveDefinite> {
        let mut l = a.clone();
        let n = l.n;
        let b = l.half_bandwidth;
        let w = b + 1;
        for i in 0..n {
            let j0 = i.saturating_sub(b);
            for j in j0..=i {
                // L[i][j] = (A[i][j] - sum_k L[i][k] L[j][k]) / L[j][j], k in i-b..j
                let k0 = i.saturating_sub(b);
                let mut s = l.band[i * w + b - (i - j)];
                for k in k0..j {
                    s -= l.band[i * w + b - (i - k)] * l.band[j * w + b - (j - k)];
                }
                if j == i {
                    if s <= 0.0 || !s.is_finite() {
                        return Err(NotPositiveDefinite { row: i, pivot: s });
                    }
                    l.band[i * w + b] = s.sqrt();
                } else {
                    l.band[i * w + b - (i - j)] = s / l.band[j * w + b];
                }
            }
        }
        let inv_diag = (0..n).map(|i| 1.0 / l.band[i * w + b]).collect();
        Ok(Self { l, inv_diag })
    }

    /// Number of rows.
    pub fn size(&self) -> usize {
        self.l.n
    }

    /// In place `x <- L^{-1} x` (forward substitution), full length.
    pub fn forward(&self, x: &mut [f64]) {
        assert_eq!(x.len(), self.l.n);
        let (band, d) = (&self.l.band, &self.inv_diag);
        match self.l.half_bandwidth {
            1 => forward_kernel::<2>(band, d, x),
            2 => forward_kernel::<3>(band, d, x),
            3 => forward_kernel::<4>(band, d, x),
            4 => forward_kernel::<5>(band, d, x),
            5 => forward_kernel::<6>(band, d, x),
            _ => {
                for i in 0..x.len() {
                    x[i] = flush_tiny(self.forward_row(x, i, 0));
                }
            }
        }
    }

    /// Forward substitution of a right-hand side that is zero outside
    /// `start..=last`, stopped once `quiet` consecutive rows past `last` are
    /// below `cutoff` times the largest entry; returns the end of the computed
    /// range (`x[start..end]` holds the result, entries past `last` are written).
    pub fn forward_local(
        &self,
        x: &mut [f64],
        start: usize,
        last: usize,
        cutoff: f64,
        quiet: usize,
    ) -> usize {
        let (from, max_abs) = self.forward_local_head(x, start, last);
        let tail = Quiet {
            cutoff,
            quiet,
            max_abs,
            calm: 0,
        };
        self.forward_local_tail(&tail, x, from)
    }

    /// [`Self::forward_local`] of `L` right-hand sides at once (`x[l]` zero
    /// outside `start[l]..=last[l]`): the same rows with the same
    /// operations for each, their tails interleaved so that one's
    /// row-to-row dependency overlaps another's. Returns the ends.
    pub fn forward_local_lanes<const L: usize>(
        &self,
        mut x: [&mut [f64]; L],
        start: [usize; L],
        last: [usize; L],
        cutoff: f64,
        quiet: usize,
    ) -> [usize; L] {
        let n = self.l.n;
        let mut tail = [Quiet {
            cutoff,
            quiet,
            max_abs: 0.0,
            calm: 0,
        }; L];
        let mut from = [0; L];
        for l in 0..L {
            (from[l], tail[l].max_abs) = self.forward_local_head(x[l], start[l], last[l]);
        }
        let mut end = [n; L];
        let mut finished = [false; L];
        let (band, inv_diag) = (&self.l.band[..], &self.inv_diag[..]);
        let rows = match self.l.half_bandwidth {
            _ if from.iter().any(|&f| f >= n) => None,
            3 => Some(tails_lockstep::<L, 4>(
                band, inv_diag, &mut x, &from, &mut tail,
            )),
            4 => Some(tails_lockstep::<L, 5>(
                band, inv_diag, &mut x, &from, &mut tail,
            )),
            _ => None,
        };
        if let Some(rows) = rows {
            for l in 0..L {
                from[l] += rows;
                if tail[l].calm >= quiet {
                    (end[l], finished[l]) = (from[l], true);
                }
            }
        }
        for l in 0..L {
            if !finished[l] {
                end[l] = self.forward_local_tail(&tail[l], x[l], from[l]);
            }
        }
        end
    }

    /// The rows of a local forward substitution up to `last` (and the first
    /// `b` after `start`), where the right-hand side may be nonzero: returns
    /// the row after them and the largest entry.
    fn forward_local_head(&self, x: &mut [f64], start: usize, last: usize) -> (usize, f64) {
        let n = self.l.n;
        let b = self.l.half_bandwidth;
        let mut max_abs: f64 = 0.0;
        // rows up to `last` (and the first b rows after `start`) take the general path
        let general_end = (last + 1).max(start + b).min(n);
        for i in start..general_end {
            if i > last {
                x[i] = 0.0;
            }
            let y = flush_tiny(self.forward_row(x, i, start));
            x[i] = y;
            max_abs = max_abs.max(y.abs());
        }
        (general_end, max_abs)
    }

    /// The rows from `from` on of a local forward substitution, the
    /// right-hand side zero there, until `tail` stops it; returns the end.
    fn forward_local_tail(&self, tail: &Quiet, x: &mut [f64], from: usize) -> usize {
        let n = self.l.n;
        let b = self.l.half_bandwidth;
        let w = b + 1;
        let band = &self.l.band;
        match b {
            3 if from < n => {
                return tail_registers_b3(tail, band, &self.inv_diag, x, from);
            }
            4 if from < n => {
                return tail_registers_b4(tail, band, &self.inv_diag, x, from);
            }
            _ => {}
        }
        let (mut max_abs, mut calm) = (tail.max_abs, tail.calm);
        for i in from..n {
            let row = &band[i * w..(i + 1) * w];
            let mut s = 0.0;
            for (l, xv) in row[..b].iter().zip(&x[i - b..i]) {
                s -= l * xv;
            }
            let y = flush_tiny(s * self.inv_diag[i]);
            x[i] = y;
            if y.abs() <= tail.cutoff * max_abs {
                calm += 1;
                if calm >= tail.quiet {
                    return i + 1;
                }
            } else {
                calm = 0;
                max_abs = max_abs.max(y.abs());
            }
        }
        n
    }

    /// One row of forward substitution (used by the localized solves): returns
    /// `(x[i] - sum_j L[i][j] x[j]) / L[i][i]` for `j` in `max(i-b, start)..i`.
    #[inline]
    pub fn forward_row(&self, x: &[f64], i: usize, start: usize) -> f64 {
        let b = self.l.half_bandwidth;
        let w = b + 1;
        let row = &self.l.band[i * w..(i + 1) * w];
        let j0 = i.saturating_sub(b).max(start);
        let mut s = x[i];
        for j in j0..i {
            s -= row[b - (i - j)] * x[j];
        }
        s * self.inv_diag[i]
    }

    /// In place `x <- L^{-T} x` (backward substitution).
    pub fn backward(&self, x: &mut [f64]) {
        assert_eq!(x.len(), self.l.n);
        let (band, d) = (&self.l.band, &self.inv_diag);
        match self.l.half_bandwidth {
            1 => backward_kernel::<2>(band, d, x),
            2 => backward_kernel::<3>(band, d, x),
            3 => backward_kernel::<4>(band, d, x),
            4 => backward_kernel::<5>(band, d, x),
            5 => backward_kernel::<6>(band, d, x),
            _ => backward_any(band, self.l.half_bandwidth, d, x),
        }
    }

    /// In place `x <- A^{-1} x`.
    pub fn solve(&self, x: &mut [f64]) {
        self.forward(x);
        self.backward(x);
    }

    /// Whether `other` is this factor to the bit (its size, band and
    /// diagonal's reciprocals): a solve through either gives the same bits.
    pub(crate) fn same_bits(&self, other: &BandedCholesky) -> bool {
        self.l.n == other.l.n
            && self.l.half_bandwidth == other.l.half_bandwidth
            && same_bits(&self.inv_diag, &other.inv_diag)
            && same_bits(&self.l.band, &other.l.band)
    }

    /// Its band (the storage of [`SymBanded`]), the reciprocals of its
    /// diagonal and its half-bandwidth, for the lane kernels.
    pub(super) fn parts(&self) -> (&[f64], &[f64], usize) {
        (&self.l.band, &self.inv_diag, self.l.half_bandwidth)
    }
}

// Kernels with the band width `W = b + 1` known at compile time, so the inner
// loops unroll and the bounds checks go; the first `b` rows take the general path.

fn sym_mul_add<const W: usize>(band: &[f64], x: &[f64], y: &mut [f64]) {
    sym_mul_add_any(
        &band[..(W - 1).min(x.len()) * W],
        W - 1,
        &x[..(W - 1).min(x.len())],
        &mut y[..(W - 1).min(x.len())],
    );
    let b = W - 1;
    for i in b..x.len() {
        let row: &[f64; W] = band[i * W..i * W + W].try_into().expect("row of width W");
        let xi = x[i];
        let (yl, yr) = y.split_at_mut(i);
        let yw: &mut [f64] = &mut yl[i - b..];
        let xw = &x[i - b..i];
        let mut acc = row[b] * xi;
        for k in 0..b {
            acc += row[k] * xw[k];
            yw[k] += row[k] * xi;
        }
        yr[0] += acc;
    }
}

fn sym_mul_add_any(band: &[f64], b: usize, x: &[f64], y: &mut [f64]) {
    let w = b + 1;
    for i in 0..x.len() {
        let row = &band[i * w..(i + 1) * w];
        let j0 = i.saturating_sub(b);
        let off = b - (i - j0);
        let xi = x[i];
        let mut acc = row[b] * xi;
        for (k, j) in (j0..i).enumerate() {
            let a = row[off + k];
            acc += a * x[j];
            y[j] += a * xi;
        }
        y[i] += acc;
    }
}

fn forward_kernel<const W: usize>(band: &[f64], inv_diag: &[f64], x: &mut [f64]) {
    let b = W - 1;
    let n = x.len();
    for i in 0..b.min(n) {
        let mut s = x[i];
        for j in 0..i {
            s -= band[i * W + b - (i - j)] * x[j];
        }
        x[i] = flush_tiny(s * inv_diag[i]);
    }
    if n > b {
        match W {
            4 => return forward_registers_b3(band, inv_diag, x),
            5 => return forward_registers_b4(band, inv_diag, x),
            _ => {}
        }
    }
    for i in b..n {
        let row: &[f64; W] = band[i * W..i * W + W].try_into().expect("row of width W");
        let (done, rest) = x.split_at_mut(i);
        let xw = &done[i - b..];
        let mut s = rest[0];
        for k in 0..b {
            s -= row[k] * xw[k];
        }
        rest[0] = flush_tiny(s * inv_diag[i]);
    }
}

fn backward_kernel<const W: usize>(band: &[f64], inv_diag: &[f64], x: &mut [f64]) {
    let b = W - 1;
    let n = x.len();
    if n > b {
        let done = match W {
            4 => backward_registers_b3(band, inv_diag, x),
            5 => backward_registers_b4(band, inv_diag, x),
            _ => false,
        };
        if done {
            return backward_any(&band[..b * W], b, &inv_diag[..b], &mut x[..b]);
        }
    }
    for i in (b..n).rev() {
        let row: &[f64; W] = band[i * W..i * W + W].try_into().expect("row of width W");
        let xi = flush_tiny(x[i] * inv_diag[i]);
        x[i] = xi;
        let xw = &mut x[i - b..i];
        for k in 0..b {
            xw[k] -= row[k] * xi;
        }
    }
    backward_any(
        &band[..b.min(n) * W],
        b,
        &inv_diag[..b.min(n)],
        &mut x[..b.min(n)],
    );
}

// The same substitutions for the track's half-bandwidths (3 on continuous
// support, 4 on discrete), the last few results carried from row to row in
// named locals, so that a row does not wait for the one before it to go
// through memory (a store and a load). Each entry gets the same operations in
// the same order as in the kernels above.

/// [`flush_tiny`] by a branch that the CPU predicts (a flush is rare on the
/// window), so a row's result does not wait for the comparison.
#[inline(always)]
fn flush_tiny_branch(x: f64) -> f64 {
    if x.abs() < FLUSH_BELOW {
        std::hint::cold_path();
        0.0
    } else {
        x
    }
}

/// `a = b; b = c; ...; last = y`: moves a window of locals one along.
macro_rules! shift_in {
    ($y:expr; $a:ident) => {
        $a = $y;
    };
    ($y:expr; $a:ident, $b:ident $(, $rest:ident)*) => {
        $a = $b;
        shift_in!($y; $b $(, $rest)*);
    };
}

/// Rows `b..n` of `x <- L^-1 x` (`x.len() > b`), the last `b` results in
/// `$r` (oldest first, `$k` its place in the row).
macro_rules! forward_registers {
    ($name:ident, $w:literal, $($r:ident : $k:literal),+) => {
        fn $name(band: &[f64], inv_diag: &[f64], x: &mut [f64]) {
            let (b, n) = ($w - 1, x.len());
            $(let mut $r = x[$k];)+
            let rows = band[b * $w..n * $w].chunks_exact($w);
            for ((row, xi), d) in rows.zip(&mut x[b..]).zip(&inv_diag[b..n]) {
                let mut s = *xi;
                $(s -= row[$k] * $r;)+
                let y = flush_tiny_branch(s * d);
                *xi = y;
                shift_in!(y; $($r),+);
            }
        }
    };
}

forward_registers!(forward_registers_b3, 4, x0: 0, x1: 1, x2: 2);
forward_registers!(forward_registers_b4, 5, x0: 0, x1: 1, x2: 2, x3: 3);

/// What stops a local forward substitution: `quiet` consecutive rows below
/// `cutoff` times the largest entry (so far `max_abs`, and `calm` such rows
/// so far).
#[derive(Clone, Copy)]
struct Quiet {
    cutoff: f64,
    quiet: usize,
    max_abs: f64,
    calm: usize,
}

/// Rows `from..` of a local forward substitution whose right-hand side is
/// zero there ([`BandedCholesky::forward_local`]; `b <= from < x.len()`),
/// the last `b` results in `$r`; returns the end of the computed range.
macro_rules! tail_registers {
    ($name:ident, $w:literal, $($r:ident : $k:literal),+) => {
        fn $name(q: &Quiet, band: &[f64], inv_diag: &[f64], x: &mut [f64], from: usize) -> usize {
            let (b, n) = ($w - 1, x.len());
            let (mut max_abs, mut calm) = (q.max_abs, q.calm);
            $(let mut $r = x[from - b + $k];)+
            let rows = band[from * $w..n * $w].chunks_exact($w);
            for (i, ((row, xi), d)) in rows.zip(&mut x[from..]).zip(&inv_diag[from..n]).enumerate() {
                let mut s = 0.0;
                $(s -= row[$k] * $r;)+
                let y = flush_tiny_branch(s * d);
                *xi = y;
                shift_in!(y; $($r),+);
                if y.abs() <= q.cutoff * max_abs {
                    calm += 1;
                    if calm >= q.quiet {
                        return from + i + 1;
                    }
                } else {
                    calm = 0;
                    max_abs = max_abs.max(y.abs());
                }
            }
            n
        }
    };
}

tail_registers!(tail_registers_b3, 4, x0: 0, x1: 1, x2: 2);
tail_registers!(tail_registers_b4, 5, x0: 0, x1: 1, x2: 2, x3: 3);

/// The tails of `L` local forward substitutions (half-bandwidth `W - 1`, 3
/// or 4) in lockstep, lane `l` from row `from[l]` (`W - 1 <= from[l] <
/// x[l].len()`), each lane's rows exactly as [`tail_registers_b3`] and
/// [`tail_registers_b4`] do them; stops after the row at which a lane's
/// `quiet` is reached or a lane's last row. Returns the rows done per lane;
/// `quiet` holds each lane's state after them.
fn tails_lockstep<const L: usize, const W: usize>(
    band: &[f64],
    inv_diag: &[f64],
    x: &mut [&mut [f64]; L],
    from: &[usize; L],
    quiet: &mut [Quiet; L],
) -> usize {
    let b = W - 1;
    debug_assert!(b <= 4);
    let n = x.iter().map(|x| x.len()).min().unwrap_or(0);
    let steps = from.iter().map(|&f| n - f).min().unwrap_or(0);
    // each lane's last b results, oldest first
    let mut r = [[0.0; 4]; L];
    for l in 0..L {
        for k in 0..b {
            r[l][k] = x[l][from[l] - b + k];
        }
    }
    for t in 0..steps {
        let mut stop = false;
        for l in 0..L {
            let i = from[l] + t;
            let row: &[f64; W] = band[i * W..i * W + W].try_into().expect("row of width W");
            let mut s = 0.0;
            for k in 0..b {
                s -= row[k] * r[l][k];
            }
            let y = flush_tiny_branch(s * inv_diag[i]);
            x[l][i] = y;
            for k in 0..b - 1 {
                r[l][k] = r[l][k + 1];
            }
            r[l][b - 1] = y;
            let q = &mut quiet[l];
            if y.abs() <= q.cutoff * q.max_abs {
                q.calm += 1;
                stop |= q.calm >= q.quiet;
            } else {
                q.calm = 0;
                q.max_abs = q.max_abs.max(y.abs());
            }
        }
        if stop {
            return t + 1;
        }
    }
    steps
}

/// Rows `n-1` down to `b` of `x <- L^-T x` (`x.len() > b`; the first `b`
/// rows are left to the caller): `$r` holds `x[i - b + k]` as far as the
/// rows after `i` have updated it, `$top` holds `x[i]`; `$up` is the same
/// window from the top down (`$top`, then `$r` in reverse). Returns true.
macro_rules! backward_registers {
    ($name:ident, $w:literal, [$($r:ident : $k:literal),+], $top:ident, [$($up:ident),+], [$($low:ident),+]) => {
        fn $name(band: &[f64], inv_diag: &[f64], x: &mut [f64]) -> bool {
            let (b, n) = ($w - 1, x.len());
            $(let mut $r = x[n - 1 - b + $k];)+
            let mut $top = x[n - 1];
            for i in (b..n).rev() {
                let row: &[f64; $w] = band[i * $w..i * $w + $w].try_into().expect("row of width W");
                let xi = flush_tiny_branch($top * inv_diag[i]);
                x[i] = xi;
                $($r -= row[$k] * xi;)+
                // untouched so far: only rows i - b .. i - 1 update it
                let next = if i > b { x[i - 1 - b] } else { 0.0 };
                shift_in!(next; $($up),+);
            }
            // the first b entries, as the rows after them left them
            let mut k = 0;
            $(
                x[k] = $low;
                k += 1;
            )+
            debug_assert_eq!(k, b);
            true
        }
    };
}

backward_registers!(backward_registers_b3, 4, [x0: 0, x1: 1, x2: 2], x3, [x3, x2, x1, x0], [x1, x2, x3]);
backward_registers!(backward_registers_b4, 5, [x0: 0, x1: 1, x2: 2, x3: 3], x4, [x4, x3, x2, x1, x0], [x1, x2, x3, x4]);

fn backward_any(band: &[f64], b: usize, inv_diag: &[f64], x: &mut [f64]) {
    let w = b + 1;
    for i in (0..x.len()).rev() {
        let xi = flush_tiny(x[i] * inv_diag[i]);
        x[i] = xi;
        let j0 = i.saturating_sub(b);
        let row = &band[i * w..(i + 1) * w];
        for j in j0..i {
            x[j] -= row[b - (i - j)] * xi;
        }
    }
}

/// Two banded matrices stored by diagonals (`2b + 1` of each, the main one in
/// the middle), for the fused product `y = A p + B q` of the Newmark predictor
/// (`A = M`, `B = C`): each row's `sum_k (A[i][j] p[j] + B[i][j] q[j])` in
/// order of `j`, computed for many rows at once (the rows are independent, so
/// the sums vectorize across them without changing any of them).
#[derive(Clone, Debug)]
pub struct BandPair {
    n: usize,
    half_bandwidth: usize,
    /// `A`'s diagonal `k` (`A[i][i + k - b]`, 0 off the matrix) at
    /// `diagonals[k * n + i]`, then `B`'s at `diagonals[(2b + 1 + k) * n + i]`.
    diagonals: Vec<f64>,
}

impl BandPair {
    /// Diagonal copy of `a` and `b` (same size and bandwidth).
    pub fn new(a: &SymBanded, b: &SymBanded) -> Self {
        assert_eq!(a.n, b.n);
        assert_eq!(a.half_bandwidth, b.half_bandwidth);
        let (n, hb) = (a.n, a.half_bandwidth);
        let w = 2 * hb + 1;
        let mut diagonals = vec![0.0; 2 * w * n];
        for i in 0..n {
            for k in 0..w {
                let j = i as isize + k as isize - hb as isize;
                if j >= 0 && (j as usize) < n {
                    diagonals[k * n + i] = a.get(i, j as usize);
                    diagonals[(w + k) * n + i] = b.get(i, j as usize);
                }
            }
        }
        Self {
            n,
            half_bandwidth: hb,
            diagonals,
        }
    }

    /// Its diagonals (see the field), size and half-bandwidth, for the lane
    /// kernels.
    pub(super) fn parts(&self) -> (&[f64], usize, usize) {
        (&self.diagonals, self.n, self.half_bandwidth)
    }

    /// Whether `other` is this pair to the bit (a product with either
    /// gives the same bits).
    pub(crate) fn same_bits(&self, other: &BandPair) -> bool {
        self.n == other.n
            && self.half_bandwidth == other.half_bandwidth
            && same_bits(&self.diagonals, &other.diagonals)
    }

    /// `y = A p + B q`.
    pub fn mul2(&self, p: &[f64], q: &[f64], y: &mut [f64]) {
        assert!(p.len() == self.n && q.len() == self.n && y.len() == self.n);
        let (n, hb) = (self.n, self.half_bandwidth);
        if n <= 2 * hb {
            return self.mul2_edges(p, q, y, 0..n);
        }
        self.mul2_edges(p, q, y, 0..hb);
        self.mul2_inner(p, q, &mut y[hb..n - hb]);
        self.mul2_edges(p, q, y, n - hb..n);
    }

    /// Rows whose band reaches past an end of the matrix, one at a time.
    fn mul2_edges(&self, p: &[f64], q: &[f64], y: &mut [f64], range: std::ops::Range<usize>) {
        let (n, hb) = (self.n, self.half_bandwidth as isize);
        let w = 2 * self.half_bandwidth + 1;
        for i in range {
            let mut acc = 0.0;
            for k in 0..w {
                let j = i as isize + k as isize - hb;
                if j >= 0 && (j as usize) < n {
                    let (a, b) = (self.diagonals[k * n + i], self.diagonals[(w + k) * n + i]);
                    acc += a * p[j as usize] + b * q[j as usize];
                }
            }
            y[i] = acc;
        }
    }

    /// Rows `b..n-b` into `y` (their `n - 2b` entries), with AVX2 where the
    /// CPU has it (the same operations, four rows to an instruction).
    fn mul2_inner(&self, p: &[f64], q: &[f64], y: &mut [f64]) {
        mul2_inner(&self.diagonals, self.half_bandwidth, p, q, y)
    }
}

/// `y[i - b] = sum_k (A[i][i+k-b] p[i+k-b] + B[i][i+k-b] q[i+k-b])` for rows
/// `b..n-b` of the diagonals, a diagonal at a time over all the rows (each
/// row's sum in order of `k`, from 0); compiled for baseline x86-64 and for
/// AVX2, the CPU choosing at run time ([`multiversion`](mod@multiversion), as the lane
/// kernels of [`super::lanes`]).
#[multiversion::multiversion(targets("x86_64+avx2"))]
fn mul2_inner(diagonals: &[f64], hb: usize, p: &[f64], q: &[f64], y: &mut [f64]) {
    let (n, w) = (p.len(), 2 * hb + 1);
    let m = y.len();
    debug_assert_eq!(m, n - 2 * hb);
    y.fill(0.0);
    for k in 0..w {
        let a = &diagonals[k * n + hb..k * n + hb + m];
        let b = &diagonals[(w + k) * n + hb..(w + k) * n + hb + m];
        let (pk, qk) = (&p[k..k + m], &q[k..k + m]);
        for ((((yi, a), b), p), q) in y.iter_mut().zip(a).zip(b).zip(pk).zip(qk) {
            *yi += a * p + b * q;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(n: usize, b: usize) -> SymBanded {
        let mut a = SymBanded::zeros(n, b);
        for i in 0..n {
            a.add(i, i, 10.0 + i as f64 * 0.1);
            for d in 1..=b.min(i) {
                a.add(
                    i,
                    i - d,
                    1.0 / (1.0 + d as f64) * if i % 2 == 0 { 1.0 } else { -0.7 },
                );
            }
        }
        a
    }

    #[test]
    fn solve_and_product_match_dense_for_all_bandwidths() {
        for b in 1..=7 {
            for n in [3, 5, 40] {
                let a = sample(n, b);
                let dense = a.to_dense();
                let chol = BandedCholesky::factor(&a).unwrap();
                let rhs: Vec<f64> = (0..n).map(|i| (i as f64).sin() + 0.5).collect();
                let mut ax = vec![0.0; n];
                a.mul_vec(&rhs, &mut ax);
                let ad = &dense * nalgebra::DVector::from_vec(rhs.clone());
                for (u, v) in ax.iter().zip(ad.iter()) {
                    assert!((u - v).abs() < 1e-12, "b={b} n={n}: product {u} vs {v}");
                }
                let mut x = rhs.clone();
                chol.solve(&mut x);
                let xd = dense
                    .clone()
                    .lu()
                    .solve(&nalgebra::DVector::from_vec(rhs))
                    .unwrap();
                for (u, v) in x.iter().zip(xd.iter()) {
                    assert!((u - v).abs() < 1e-12, "b={b} n={n}: solve {u} vs {v}");
                }
            }
        }
    }

    #[test]
    fn band_pair_product_matches_dense() {
        for b in 1..=7 {
            for n in [2, 5, 40] {
                let (a, c) = (sample(n, b), sample(n, b).to_dense() * 0.5);
                let mut cb = SymBanded::zeros(n, b);
                for i in 0..n {
                    for j in i.saturating_sub(b)..=i {
                        cb.add(i, j, c[(i, j)]);
                    }
                }
                let pair = BandPair::new(&a, &cb);
                let p: Vec<f64> = (0..n).map(|i| (i as f64).cos()).collect();
                let q: Vec<f64> = (0..n).map(|i| (i as f64 * 0.3).sin()).collect();
                let mut y = vec![0.0; n];
                pair.mul2(&p, &q, &mut y);
                let yd = a.to_dense() * nalgebra::DVector::from_vec(p)
                    + &c * nalgebra::DVector::from_vec(q);
                for (u, v) in y.iter().zip(yd.iter()) {
                    assert!((u - v).abs() < 1e-12, "b={b} n={n}: {u} vs {v}");
                }
            }
        }
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// A right-hand side whose first entries are near [`FLUSH_BELOW`], so that
    /// the results after them are flushed, and with a unit entry halfway.
    fn tiny_rhs(n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| match i {
                0..3 => 1e-199 * (1.0 + 0.1 * i as f64),
                _ if i == n / 2 => 1.0,
                _ => 0.0,
            })
            .collect()
    }

    #[test]
    fn register_kernels_match_the_plain_substitutions_bit_for_bit() {
        for b in [3, 4] {
            for n in [b + 1, b + 2, 9, 40] {
                let chol = BandedCholesky::factor(&sample(n, b)).unwrap();
                let rhs = tiny_rhs(n);
                let mut x = rhs.clone();
                chol.forward(&mut x);
                let mut plain = rhs.clone();
                for i in 0..n {
                    plain[i] = flush_tiny(chol.forward_row(&plain, i, 0));
                }
                assert_eq!(bits(&x), bits(&plain), "forward, b={b} n={n}");
                // past the tiny entries, before the unit one, all flushed
                assert!(n < 9 || x[n / 2 - 1] == 0.0, "b={b} n={n}: a flush");
                assert!(x.iter().any(|v| *v != 0.0));
                let mut x = rhs.clone();
                chol.backward(&mut x);
                let mut plain = rhs;
                backward_any(&chol.l.band, b, &chol.inv_diag, &mut plain);
                assert_eq!(bits(&x), bits(&plain), "backward, b={b} n={n}");
            }
        }
    }

    #[test]
    fn local_solves_in_lanes_match_each_alone_bit_for_bit() {
        for b in [3, 4] {
            let n = 300;
            let chol = BandedCholesky::factor(&sample(n, b)).unwrap();
            let starts = [10, 100, 37, 250];
            let load = |x: &mut Vec<f64>, s: usize| {
                x.iter_mut().for_each(|v| *v = f64::NAN);
                for (k, v) in x[s..s + 4].iter_mut().enumerate() {
                    *v = 1.0 + k as f64 * 0.3;
                }
            };
            let mut alone = vec![vec![0.0; n]; 4];
            let mut ends_alone = [0; 4];
            for ((x, &s), end) in alone.iter_mut().zip(&starts).zip(&mut ends_alone) {
                load(x, s);
                *end = chol.forward_local(x, s, s + 3, 1e-17, b + 1);
            }
            let mut lanes = vec![vec![0.0; n]; 4];
            for (x, &s) in lanes.iter_mut().zip(&starts) {
                load(x, s);
            }
            let [l0, l1, l2, l3] = &mut lanes[..] else {
                unreachable!()
            };
            let ends = chol.forward_local_lanes(
                [&mut l0[..], &mut l1[..], &mut l2[..], &mut l3[..]],
                starts,
                starts.map(|s| s + 3),
                1e-17,
                b + 1,
            );
            assert_eq!(ends, ends_alone, "b={b}");
            for l in 0..4 {
                let r = starts[l]..ends[l];
                assert!(
                    r.len() > 8 && ends[l] < n,
                    "b={b}: the cutoff stops lane {l}"
                );
                assert_eq!(
                    bits(&lanes[l][r.clone()]),
                    bits(&alone[l][r]),
                    "b={b} lane {l}"
                );
            }
        }
    }

    #[test]
    fn indefinite_is_reported() {
        let mut a = SymBanded::zeros(3, 1);
        a.add(0, 0, 1.0);
        a.add(1, 1, -1.0);
        a.add(2, 2, 1.0);
        let e = BandedCholesky::factor(&a).unwrap_err();
        assert_eq!(e.row, 1);
    }
}
