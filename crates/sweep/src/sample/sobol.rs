//! The Sobol low-discrepancy sequence in up to [`MAX_DIMENSIONS`]
//! dimensions, from Joe and Kuo's direction numbers `new-joe-kuo-6.21201`
//! (2008; their first 256 dimensions are `new-joe-kuo-6.21201.first-256.txt`
//! beside this file, byte for byte, with their licence), 32 bits per
//! coordinate, in the Gray-code order of their generator (point 0 is the
//! origin), optionally Owen-scrambled by a seed.
//!
//! The scramble is Burley's hash-based Owen scrambling ("Practical
//! Hash-based Owen Scrambling", JCGT 9(4), 2020) with Vegdahl's improved
//! hash ("Building a Better LK Hash", 2021): on the bit-reversed coordinate,
//! each bit is flipped by a hash of the bits above it, so every elementary
//! interval of the sequence keeps its number of points.

use std::sync::OnceLock;

/// Dimensions the direction numbers cover.
pub const MAX_DIMENSIONS: usize = 256;

/// Bits per coordinate.
const BITS: usize = 32;

/// Joe and Kuo's table: `d s a m_1 .. m_s` per dimension from 2 on.
const TABLE: &str = include_str!("new-joe-kuo-6.21201.first-256.txt");

/// The direction numbers `V_k` (k = 1..32, as 32-bit fractions) of every dimension.
fn directions() -> &'static [[u32; BITS]] {
    static DIRECTIONS: OnceLock<Vec<[u32; BITS]>> = OnceLock::new();
    DIRECTIONS.get_or_init(|| {
        let mut all = Vec::with_capacity(MAX_DIMENSIONS);
        // Dimension 1: every m_k = 1 (the van der Corput sequence).
        all.push(std::array::from_fn(|k| 1u32 << (BITS - 1 - k)));
        for line in TABLE.lines().skip(1) {
            let numbers: Vec<u32> = line
                .split_whitespace()
                .map(|w| w.parse().expect("the direction numbers are whole numbers"))
                .collect();
            let (s, a, m) = (numbers[1] as usize, numbers[2], &numbers[3..]);
            assert_eq!(m.len(), s, "row `{line}`: s initial numbers");
            let mut v = [0u32; BITS];
            for k in 0..BITS {
                v[k] = if k < s {
                    m[k] << (BITS - 1 - k)
                } else {
                    // V_k = V_(k-s) ^ (V_(k-s) >> s) ^ sum_j a_j V_(k-j)
                    let mut x = v[k - s] ^ (v[k - s] >> s);
                    for j in 1..s {
                        if (a >> (s - 1 - j)) & 1 == 1 {
                            x ^= v[k - j];
                        }
                    }
                    x
                };
            }
            all.push(v);
        }
        assert_eq!(all.len(), MAX_DIMENSIONS);
        all
    })
}

/// Coordinate `dimension` (0-based) of point `index` as a 32-bit fraction
/// (`x / 2^32`), unscrambled: Joe and Kuo's generator's output.
fn sobol_u32(index: u32, dimension: usize) -> u32 {
    let v = &directions()[dimension];
    let mut gray = index ^ (index >> 1);
    let (mut x, mut k) = (0u32, 0);
    while gray != 0 {
        if gray & 1 == 1 {
            x ^= v[k];
        }
        gray >>= 1;
        k += 1;
    }
    x
}

/// An Owen scramble of the 32-bit fraction `x` by `seed`: the same `seed`
/// is one random nested permutation of the binary digits.
fn owen_scramble(x: u32, seed: u32) -> u32 {
    let mut n = x.reverse_bits();
    n ^= n.wrapping_mul(0x3d20_adea);
    n = n.wrapping_add(seed);
    n = n.wrapping_mul((seed >> 16) | 1);
    n ^= n.wrapping_mul(0x0552_6c56);
    n ^= n.wrapping_mul(0x53a2_2864);
    n.reverse_bits()
}

/// Coordinate `dimension` of point `index` in (0, 1): with a scramble
/// seed, the scrambled fraction at the middle of its 2^-32 cell; without,
/// the published value itself (never 0 for `index >= 1`).
pub(super) fn sobol_point(index: u32, dimension: usize, scramble: Option<u32>) -> f64 {
    let x = sobol_u32(index, dimension);
    let cell = 1.0 / (1u64 << BITS) as f64;
    match scramble {
        Some(seed) => (f64::from(owen_scramble(x, seed)) + 0.5) * cell,
        None => f64::from(x) * cell,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_points_are_joe_and_kuos() {
        // Joe and Kuo, "Notes on generating Sobol sequences" (2008), and
        // the output of their sobol.cc: points 0..8 of dimensions 1..3.
        let published = [
            [0.0, 0.0, 0.0],
            [0.5, 0.5, 0.5],
            [0.75, 0.25, 0.25],
            [0.25, 0.75, 0.75],
            [0.375, 0.375, 0.625],
            [0.875, 0.875, 0.125],
            [0.625, 0.125, 0.875],
            [0.125, 0.625, 0.375],
        ];
        for (i, point) in published.iter().enumerate() {
            for (d, &want) in point.iter().enumerate() {
                let got = f64::from(sobol_u32(i as u32, d)) / 2f64.powi(32);
                assert_eq!(got, want, "point {i}, dimension {}", d + 1);
            }
        }
    }

    #[test]
    fn the_direction_numbers_are_the_published_ones() {
        // The last rows read: dimension 256 is d = 256, s = 11, a = 560,
        // m = 1 1 1 5 19 3 53 133 97 863 983.
        let last = TABLE.lines().last().unwrap();
        let words: Vec<&str> = last.split_whitespace().collect();
        assert_eq!(words[..3], ["256", "11", "560"]);
        let v = directions()[255];
        assert_eq!(v[10] >> (BITS - 11), 983);
        assert_eq!(v[3] >> (BITS - 4), 5);
        // Every V_k = m_k / 2^k with m_k odd: its lowest bit is 2^-k.
        for (d, v) in directions().iter().enumerate() {
            for (k, &x) in v.iter().enumerate() {
                assert_eq!(
                    x.trailing_zeros() as usize,
                    BITS - 1 - k,
                    "dimension {}",
                    d + 1
                );
            }
        }
    }

    /// Whether points `0..2^m` of dimensions `a`, `b` form a (0, m, 2)-net
    /// in base 2: every box of `2^-i x 2^-(m-i)` holds exactly one point.
    fn is_net(points: &[(f64, f64)], m: u32) -> bool {
        (0..=m).all(|i| {
            let (nx, ny) = (1usize << i, 1usize << (m - i));
            let mut count = vec![0; nx * ny];
            for &(x, y) in points {
                count[(x * nx as f64) as usize * ny + (y * ny as f64) as usize] += 1;
            }
            count.iter().all(|&c| c == 1)
        })
    }

    #[test]
    fn scrambled_or_not_the_first_two_dimensions_are_a_net_and_each_dimension_stratified() {
        let m = 8;
        let n = 1u32 << m;
        for scramble in [None, Some(0x1234_5678), Some(7)] {
            let pts: Vec<(f64, f64)> = (0..n)
                .map(|i| (sobol_point(i, 0, scramble), sobol_point(i, 1, scramble)))
                .collect();
            assert!(is_net(&pts, m), "{scramble:?}");
            for d in [2, 17, 255] {
                let mut seen = vec![false; n as usize];
                for i in 0..n {
                    let u = sobol_point(i, d, scramble.map(|s| s ^ d as u32));
                    seen[(u * f64::from(n)) as usize] = true;
                }
                assert!(seen.iter().all(|&s| s), "dimension {d}, {scramble:?}");
            }
        }
        // A scramble moves the points; another seed moves them elsewhere.
        assert_ne!(sobol_point(1, 0, Some(1)), sobol_point(1, 0, None));
        assert_ne!(sobol_point(1, 0, Some(1)), sobol_point(1, 0, Some(2)));
    }
}
