//! Stationary Gaussian random fields on a regular 1D grid by circulant
//! embedding (Dietrich & Newsam 1997, SIAM J. Sci. Comput. 18(4); Wood &
//! Chan 1994): the grid's covariance matrix is embedded in a circulant one of
//! size `m >= 2 (n - 1)`, whose eigenvalues are the FFT of its first row; a
//! sample is the FFT of `sqrt(lambda / m) xi` with `xi` complex standard
//! normal. Where every eigenvalue is >= 0 the first `n` values have exactly
//! the target covariance; the embedding is doubled until they are, and
//! eigenvalues still negative at the largest size are set to 0 with the
//! resulting variance error reported. Cost O(m log m).

use rustfft::FftPlanner;
use rustfft::num_complex::Complex64;
use serde::{Deserialize, Serialize};

use super::{Uniforms, standard_normal_quantile};

/// The correlation function of a field, of the lag `d` and the correlation
/// length `theta`.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Correlation {
    /// `exp(-|d| / theta)` (Markov; rough, the ballast literature's usual choice).
    #[default]
    Exponential,
    /// `exp(-(d / theta)^2)` (smooth).
    Gaussian,
}

impl Correlation {
    /// The correlation at lag `d_m` for the length `theta_m`.
    pub fn at(self, d_m: f64, theta_m: f64) -> f64 {
        let r = d_m.abs() / theta_m;
        match self {
            Self::Exponential => (-r).exp(),
            Self::Gaussian => (-r * r).exp(),
        }
    }
}

/// Largest embedding tried, as a multiple of the smallest power of two
/// `>= 2 (n - 1)`.
const MAX_DOUBLINGS: u32 = 4;

/// Largest embedding doubled to (values; 64 MiB of complex numbers): a
/// larger grid is embedded at its smallest size only.
const MAX_DOUBLED_SIZE: usize = 1 << 22;

/// How a field was embedded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Embedding {
    /// The circulant's size.
    pub size: usize,
    /// The sum of the negative eigenvalues set to 0, over the sum of all:
    /// the relative error of the field's variance (0 for an exact embedding).
    pub variance_error: f64,
}

/// A zero-mean, unit-variance Gaussian field of `n` values at `step_m`
/// apart, with correlation `correlation` of length `theta_m`, from `seed`:
/// the values and how they were embedded.
pub fn gaussian_field(
    n: usize,
    step_m: f64,
    correlation: Correlation,
    theta_m: f64,
    seed: u64,
) -> (Vec<f64>, Embedding) {
    if n == 0 {
        return (
            Vec::new(),
            Embedding {
                size: 0,
                variance_error: 0.0,
            },
        );
    }
    let smallest = (2 * n.saturating_sub(1)).max(1).next_power_of_two();
    let mut planner = FftPlanner::<f64>::new();
    let mut chosen = None;
    for k in 0..=MAX_DOUBLINGS {
        let m = smallest << k;
        let mut row: Vec<Complex64> = (0..m)
            .map(|j| Complex64::new(correlation.at(j.min(m - j) as f64 * step_m, theta_m), 0.0))
            .collect();
        planner.plan_fft_forward(m).process(&mut row);
        let eigen: Vec<f64> = row.iter().map(|c| c.re).collect();
        let total: f64 = eigen.iter().map(|l| l.abs()).sum();
        // round-off of the FFT: eigenvalues within 1e-12 of the largest are 0
        let tolerance = 1e-12 * eigen.iter().copied().fold(0.0, f64::max);
        let negative: f64 = eigen.iter().filter(|&&l| l < -tolerance).map(|l| -l).sum();
        let exact = negative == 0.0;
        if exact || k == MAX_DOUBLINGS || 2 * m > MAX_DOUBLED_SIZE.max(smallest) {
            chosen = Some((m, eigen, negative / total));
            break;
        }
    }
    let (m, eigen, variance_error) = chosen.unwrap_or_else(|| (smallest, vec![0.0; smallest], 1.0));
    let mut u = Uniforms::new(seed);
    let scale = 1.0 / m as f64;
    let mut xi: Vec<Complex64> = eigen
        .iter()
        .map(|&l| {
            let a = (l.max(0.0) * scale).sqrt();
            let re = standard_normal_quantile(u.next_open01());
            let im = standard_normal_quantile(u.next_open01());
            Complex64::new(a * re, a * im)
        })
        .collect();
    planner.plan_fft_forward(m).process(&mut xi);
    let values = xi[..n].iter().map(|c| c.re).collect();
    (
        values,
        Embedding {
            size: m,
            variance_error,
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Means over `seeds` fields of the statistic `stat`, and its standard
    /// error from their spread.
    fn over_seeds(
        seeds: u64,
        stat: impl Fn(&[f64]) -> f64,
        field: impl Fn(u64) -> Vec<f64>,
    ) -> (f64, f64) {
        let xs: Vec<f64> = (0..seeds).map(|s| stat(&field(s))).collect();
        let n = xs.len() as f64;
        let mean = xs.iter().sum::<f64>() / n;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
        (mean, (var / n).sqrt())
    }

    #[test]
    fn the_fields_covariance_is_the_target_within_sampling_error() {
        let (n, h) = (1000, 0.1);
        for (correlation, theta) in [
            (Correlation::Exponential, 0.5),
            (Correlation::Exponential, 5.0),
            (Correlation::Gaussian, 0.5),
            (Correlation::Gaussian, 3.0),
        ] {
            let field = |seed| gaussian_field(n, h, correlation, theta, seed).0;
            for lag in [0usize, 1, 5, 20] {
                // E[z_i z_(i+lag)] = rho(lag h): unbiased with the known mean 0
                let stat = |z: &[f64]| {
                    z.iter().zip(&z[lag..]).map(|(a, b)| a * b).sum::<f64>() / (n - lag) as f64
                };
                let (got, se) = over_seeds(300, stat, field);
                let want = correlation.at(lag as f64 * h, theta);
                assert!(
                    (got - want).abs() < 4.0 * se,
                    "{correlation:?} theta {theta} lag {lag}: {got:.4} against {want:.4} (se {se:.4})"
                );
            }
        }
    }

    #[test]
    fn embeddings_are_exact_and_seeds_reproducible() {
        for (c, theta) in [
            (Correlation::Exponential, 50.0),
            (Correlation::Gaussian, 2.0),
        ] {
            let (a, e) = gaussian_field(5000, 0.1, c, theta, 9);
            assert_eq!(e.variance_error, 0.0, "{c:?}: {e:?}");
            assert_eq!(a, gaussian_field(5000, 0.1, c, theta, 9).0);
            assert_ne!(a, gaussian_field(5000, 0.1, c, theta, 10).0);
        }
    }
}
