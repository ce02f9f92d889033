//! A seeded stream of uniform numbers on the open interval (0, 1).

use rand_pcg::Pcg64Mcg;
use rand_pcg::rand_core::{Rng, SeedableRng};

/// Uniform numbers in (0, 1) from one seed: PCG64 (MCG 128/XSL-RR 64,
/// O'Neill 2014), 52 random bits per number, never exactly 0 or 1 (from
/// [`Self::SMALLEST`] to [`Self::LARGEST`]), so a quantile function is
/// finite at every draw.
#[derive(Clone, Debug)]
pub struct Uniforms {
    rng: Pcg64Mcg,
}

impl Uniforms {
    /// The stream of `seed`.
    pub fn new(seed: u64) -> Self {
        Self {
            rng: Pcg64Mcg::seed_from_u64(seed),
        }
    }

    /// The smallest number [`Self::next_open01`] returns, `2^-53`.
    pub const SMALLEST: f64 = 0.5 / (1u64 << 52) as f64;

    /// The largest number [`Self::next_open01`] returns, `1 - 2^-53`.
    pub const LARGEST: f64 = 1.0 - 0.5 / (1u64 << 52) as f64;

    /// The next number, `(k + 0.5) / 2^52` for a uniform integer
    /// `k < 2^52`: each exact (with 53 bits, `k + 0.5` rounds for
    /// `k >= 2^52`, the largest to 1).
    pub fn next_open01(&mut self) -> f64 {
        ((self.rng.next_u64() >> 12) as f64 + 0.5) * (1.0 / (1u64 << 52) as f64)
    }
}

/// The seed of stream `stream` of `seed`: SplitMix64's finaliser (Steele et
/// al. 2014) of the pair, so streams of one seed, and the same stream of
/// neighbouring seeds, are unrelated.
pub fn stream_seed(seed: u64, stream: u64) -> u64 {
    let mix = |mut z: u64| {
        z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    };
    mix(mix(seed) ^ stream)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_seed_gives_one_stream_and_streams_differ() {
        let a: Vec<f64> = (0..4)
            .map({
                let mut u = Uniforms::new(7);
                move |_| u.next_open01()
            })
            .collect();
        let mut again = Uniforms::new(7);
        assert!(a.iter().all(|&x| x == again.next_open01()));
        assert!(a.iter().all(|&x| x > 0.0 && x < 1.0));
        assert_ne!(Uniforms::new(8).next_open01(), a[0]);
        assert_ne!(stream_seed(7, 0), stream_seed(7, 1));
        assert_ne!(stream_seed(7, 0), stream_seed(8, 0));
    }

    #[test]
    fn the_extremes_are_exact_and_inside_the_open_interval() {
        let draw = |k: u64| (k as f64 + 0.5) * (1.0 / (1u64 << 52) as f64);
        assert_eq!(draw(0), Uniforms::SMALLEST);
        assert_eq!(draw((1 << 52) - 1), Uniforms::LARGEST);
        const { assert!(Uniforms::SMALLEST > 0.0 && Uniforms::LARGEST < 1.0) };
        assert_eq!(1.0 - Uniforms::LARGEST, Uniforms::SMALLEST);
    }

    #[test]
    fn the_mean_and_variance_are_a_uniforms_within_sampling_error() {
        let n = 100_000;
        let mut u = Uniforms::new(1);
        let xs: Vec<f64> = (0..n).map(|_| u.next_open01()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        // standard errors: sqrt(1/12/n) = 9.1e-4 and sqrt(1/180/n) = 2.4e-4
        assert!((mean - 0.5).abs() < 4.0 * 9.1e-4, "mean {mean}");
        assert!((var - 1.0 / 12.0).abs() < 4.0 * 2.4e-4, "variance {var}");
    }
}
