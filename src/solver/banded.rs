//! Symmetric banded matrices and their Cholesky factorization `A = L L^T`.
//!
//! The track's matrices (Hermite beam + supports) have a half-bandwidth of 3 to 5
//! DOFs, so storing only the lower band makes assembly, products and solves O(n).
//! Storage is row-major: row `i` holds `A[i][i-b..=i]` in `band[i*(b+1)..]`, with
//! the diagonal last; entries left of column 0 are zero padding.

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
        let b = self.half_bandwidth;
        let w = b + 1;
        for i in 0..self.n {
            let row = &self.band[i * w..(i + 1) * w];
            let j0 = i.saturating_sub(b);
            let off = b - (i - j0);
            let mut acc = row[b] * x[i];
            let xi = x[i];
            for (k, j) in (j0..i).enumerate() {
                let a = row[off + k];
                acc += a * x[j];
                y[j] += a * xi;
            }
            y[i] += acc;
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

/// Banded Cholesky factor `L` with `A = L L^T`, same storage as [`SymBanded`].
#[derive(Clone, Debug)]
pub struct BandedCholesky {
    l: SymBanded,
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
                // L[i][j] = (A[i][j] - sum_k L[i][k] L[j][k]) / L[j][j], k in max(i,j)-b..j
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
        Ok(Self { l })
    }

    /// Number of rows.
    pub fn size(&self) -> usize {
        self.l.n
    }

    /// In place `x <- L^{-1} x` (forward substitution), full length.
    pub fn forward(&self, x: &mut [f64]) {
        self.forward_from(x, 0, x.len());
    }

    /// Forward substitution on `x`, assuming `x[..start] == 0`, over rows
    /// `start..end`; rows past `end` are left untouched.
    pub fn forward_from(&self, x: &mut [f64], start: usize, end: usize) {
        let b = self.l.half_bandwidth;
        let w = b + 1;
        let band = &self.l.band;
        for i in start..end {
            let j0 = i.saturating_sub(b).max(start);
            let row = &band[i * w..(i + 1) * w];
            let mut s = x[i];
            for j in j0..i {
                s -= row[b - (i - j)] * x[j];
            }
            x[i] = s / row[b];
        }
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
        s / row[b]
    }

    /// In place `x <- L^{-T} x` (backward substitution).
    pub fn backward(&self, x: &mut [f64]) {
        let b = self.l.half_bandwidth;
        let w = b + 1;
        let band = &self.l.band;
        for i in (0..self.l.n).rev() {
            let xi = x[i] / band[i * w + b];
            x[i] = xi;
            // column i of L^T above the diagonal = row i of L left of the diagonal
            let j0 = i.saturating_sub(b);
            let row = &band[i * w..(i + 1) * w];
            for j in j0..i {
                x[j] -= row[b - (i - j)] * xi;
            }
        }
    }

    /// In place `x <- A^{-1} x`.
    pub fn solve(&self, x: &mut [f64]) {
        self.forward(x);
        self.backward(x);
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
                a.add(i, i - d, 1.0 / (1.0 + d as f64) * if i % 2 == 0 { 1.0 } else { -0.7 });
            }
        }
        a
    }

    #[test]
    fn solve_matches_dense() {
        let a = sample(40, 4);
        let chol = BandedCholesky::factor(&a).unwrap();
        let rhs: Vec<f64> = (0..40).map(|i| (i as f64).sin()).collect();
        let mut x = rhs.clone();
        chol.solve(&mut x);
        let mut ax = vec![0.0; 40];
        a.mul_vec(&x, &mut ax);
        for (u, v) in ax.iter().zip(&rhs) {
            assert!((u - v).abs() < 1e-12, "{u} vs {v}");
        }
        let dense = a.to_dense();
        let xd = dense.lu().solve(&nalgebra::DVector::from_vec(rhs)).unwrap();
        for (u, v) in x.iter().zip(xd.iter()) {
            assert!((u - v).abs() < 1e-12);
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
