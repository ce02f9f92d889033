//! The track's dynamic stiffness `D(w) = K - w^2 M + i w C` at one circular
//! frequency `w` (complex symmetric, not Hermitian) and its banded
//! factorization `D = L diag(d) L^T` without pivoting, O(n b^2) per
//! frequency: the direct frequency-domain solve of the receptance.
//!
//! No pivoting is needed because a damped track's `D` has a symmetric
//! positive definite real part below the first resonance and an imaginary
//! part `w C` that keeps every leading block nonsingular above it; a zero or
//! non-finite pivot (an undamped track exactly at a resonance) is reported,
//! not divided by. Hand-written for the same reason as [`super::banded`]:
//! nalgebra has no banded complex factorization, and its dense LU is O(n^3)
//! (`cargo bench -p railvti-bench --bench receptance`; figures in
//! docs/receptance.md).

use nalgebra::Complex;

use super::banded::SymBanded;

/// A complex number of two `f64`.
pub type C64 = Complex<f64>;

/// A complex symmetric matrix stored by its lower band, row-major like
/// [`SymBanded`]: row `i` holds `A[i][i-b..=i]`, the diagonal last.
#[derive(Clone, Debug)]
pub struct ComplexSymBanded {
    n: usize,
    half_bandwidth: usize,
    band: Vec<C64>,
}

impl ComplexSymBanded {
    /// `K - w^2 M + i w C` for the circular frequency `omega_rad_per_s`; the
    /// three matrices must have the same size (their bands may differ).
    pub fn dynamic_stiffness(
        stiffness: &SymBanded,
        damping: &SymBanded,
        mass: &SymBanded,
        omega_rad_per_s: f64,
    ) -> Self {
        let n = stiffness.size();
        assert!(
            damping.size() == n && mass.size() == n,
            "matrix sizes differ"
        );
        let b = stiffness
            .half_bandwidth()
            .max(damping.half_bandwidth())
            .max(mass.half_bandwidth());
        let w = b + 1;
        let w2 = omega_rad_per_s * omega_rad_per_s;
        let mut band = vec![C64::new(0.0, 0.0); n * w];
        for i in 0..n {
            for j in i.saturating_sub(b)..=i {
                band[i * w + b - (i - j)] = C64::new(
                    stiffness.get(i, j) - w2 * mass.get(i, j),
                    omega_rad_per_s * damping.get(i, j),
                );
            }
        }
        Self {
            n,
            half_bandwidth: b,
            band,
        }
    }

    /// Number of rows (= columns).
    pub fn size(&self) -> usize {
        self.n
    }

    /// Entry `(i, j)` (either triangle; 0 outside the band).
    pub fn get(&self, i: usize, j: usize) -> C64 {
        let (i, j) = if j > i { (j, i) } else { (i, j) };
        if i - j > self.half_bandwidth {
            return C64::new(0.0, 0.0);
        }
        self.band[i * (self.half_bandwidth + 1) + self.half_bandwidth - (i - j)]
    }
}

/// A pivot of the factorization was zero or not finite.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("the dynamic stiffness is singular at row {row} (pivot {pivot})")]
pub struct SingularPivot {
    /// Row of the pivot.
    pub row: usize,
    /// The pivot found.
    pub pivot: C64,
}

/// `A = L diag(d) L^T` of a [`ComplexSymBanded`]: the unit lower factor in
/// the same band storage (its diagonal unused) and the reciprocals of `d`.
#[derive(Clone, Debug)]
pub struct ComplexBandedLdlt {
    l: ComplexSymBanded,
    inv_d: Vec<C64>,
}

impl ComplexBandedLdlt {
    /// Factors `a` in O(n b^2), consuming it.
    pub fn factor(a: ComplexSymBanded) -> Result<Self, SingularPivot> {
        let mut l = a;
        let (n, b) = (l.n, l.half_bandwidth);
        let w = b + 1;
        let mut d = vec![C64::new(0.0, 0.0); n];
        let mut inv_d = vec![C64::new(0.0, 0.0); n];
        // row i: for j < i, L[i][j] = (A[i][j] - sum_k L[i][k] d[k] L[j][k]) / d[j];
        // d[i] = A[i][i] - sum_k L[i][k]^2 d[k], k from i-b
        let mut ld = vec![C64::new(0.0, 0.0); w];
        for i in 0..n {
            let k0 = i.saturating_sub(b);
            for j in k0..i {
                let mut s = l.band[i * w + b - (i - j)];
                for k in k0..j {
                    s -= ld[k - k0] * l.band[j * w + b - (j - k)];
                }
                ld[j - k0] = s; // L[i][j] d[j]
                l.band[i * w + b - (i - j)] = s * inv_d[j];
            }
            let mut di = l.band[i * w + b];
            for k in k0..i {
                di -= ld[k - k0] * l.band[i * w + b - (i - k)];
            }
            if !(di.re.is_finite() && di.im.is_finite()) || di.norm_sqr() == 0.0 {
                return Err(SingularPivot { row: i, pivot: di });
            }
            d[i] = di;
            inv_d[i] = di.inv();
        }
        Ok(Self { l, inv_d })
    }

    /// Number of rows.
    pub fn size(&self) -> usize {
        self.l.n
    }

    /// In place `x <- A^{-1} x`.
    pub fn solve(&self, x: &mut [C64]) {
        let (n, b) = (self.l.n, self.l.half_bandwidth);
        assert_eq!(x.len(), n);
        let w = b + 1;
        let band = &self.l.band;
        // L y = x
        for i in 0..n {
            let k0 = i.saturating_sub(b);
            let mut s = x[i];
            for k in k0..i {
                s -= band[i * w + b - (i - k)] * x[k];
            }
            x[i] = s;
        }
        // d z = y
        for (xi, inv) in x.iter_mut().zip(&self.inv_d) {
            *xi *= inv;
        }
        // L^T u = z
        for i in (0..n).rev() {
            let xi = x[i];
            for k in i.saturating_sub(b)..i {
                x[k] -= band[i * w + b - (i - k)] * xi;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    fn matrices(n: usize) -> (SymBanded, SymBanded, SymBanded) {
        let (mut k, mut c, mut m) = (
            SymBanded::zeros(n, 2),
            SymBanded::zeros(n, 1),
            SymBanded::zeros(n, 2),
        );
        for i in 0..n {
            k.add(i, i, 4.0 + i as f64 * 0.1);
            c.add(i, i, 0.3);
            m.add(i, i, 1.0 + 0.01 * i as f64);
            if i >= 1 {
                k.add(i, i - 1, -1.3);
                c.add(i, i - 1, -0.1);
                m.add(i, i - 1, 0.2);
            }
            if i >= 2 {
                k.add(i, i - 2, 0.4);
            }
        }
        (k, c, m)
    }

    #[test]
    fn the_banded_solve_matches_a_dense_complex_lu_below_and_above_resonance() {
        let n = 12;
        let (k, c, m) = matrices(n);
        for omega in [0.0, 0.7, 1.9, 3.3] {
            let a = ComplexSymBanded::dynamic_stiffness(&k, &c, &m, omega);
            let dense = DMatrix::from_fn(n, n, |i, j| a.get(i, j));
            let rhs: Vec<C64> = (0..n)
                .map(|i| C64::new(1.0 + i as f64, -0.5 * i as f64))
                .collect();
            let mut x = rhs.clone();
            ComplexBandedLdlt::factor(a).unwrap().solve(&mut x);
            let expected = dense.lu().solve(&nalgebra::DVector::from_vec(rhs)).unwrap();
            for i in 0..n {
                assert!(
                    (x[i] - expected[i]).norm() < 1e-12 * expected.norm(),
                    "omega {omega}, row {i}: {} vs {}",
                    x[i],
                    expected[i]
                );
            }
        }
    }

    #[test]
    fn a_zero_pivot_is_reported_not_divided_by() {
        let mut k = SymBanded::zeros(2, 1);
        k.add(0, 0, 1.0);
        k.add(1, 1, 1.0);
        let zero = SymBanded::zeros(2, 1);
        let mut m = SymBanded::zeros(2, 1);
        m.add(0, 0, 1.0);
        m.add(1, 1, 1.0);
        // undamped, exactly at the resonance w = 1
        let a = ComplexSymBanded::dynamic_stiffness(&k, &zero, &m, 1.0);
        let e = ComplexBandedLdlt::factor(a).unwrap_err();
        assert_eq!(e.row, 0);
    }
}
