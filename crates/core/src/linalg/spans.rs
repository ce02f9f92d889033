//! A small dense matrix that knows where its zeros are: a train's vehicle
//! matrices (`M_v`, `C_v`, `K_v`, `K^_v^-1`) are block-diagonal without
//! couplers, one 10 x 10 block a car, and nalgebra's `gemv` multiplies all
//! of their `n^2` entries. [`SpanMatrix`] skips the zeros outside each
//! column's span of rows, with every result the bits of nalgebra 0.35's
//! `gemv` and `axpy`.
//!
//! nalgebra forms `y = alpha A x + beta y` column by column: `y_i =
//! (alpha A_i0) x_0 + beta y_i` (for `beta` zero, `(alpha A_i0) x_0`), then
//! `y_i = (alpha A_ij) x_j + y_i` for `j = 1, 2, ...` in order. Outside a
//! column's span `A_ij` is `+-0`, so with `alpha` and `x_j` finite the term
//! is a zero, and adding a zero leaves every sum as it was except `-0.0`,
//! which `+0.0` turns into `+0.0`; and a sum is `-0.0` only if both its
//! terms are. So once no sum is `-0.0`, none becomes one and the zeros
//! can be skipped; a sum that is `-0.0` takes its zeros until it is not;
//! an `x` or `alpha` not finite takes every term.

// `s = t + s`, not `s += t`: nalgebra's order, which decides whose payload
// a sum of two NaNs keeps
#![allow(clippy::assign_op_pattern)]

use std::ops::Range;

use nalgebra::{DMatrix, DVector};

/// The bits of `-0.0`.
const NEG_ZERO: u64 = 0x8000_0000_0000_0000;

/// A dense matrix with, where they pay ([`Self::new`]), its spans: for
/// every column the range of rows outside of which its entries are zeros
/// (of either sign), and every row's first column that is not.
#[derive(Clone, Debug)]
pub struct SpanMatrix {
    matrix: DMatrix<f64>,
    /// `None`: nalgebra's own products.
    spans: Option<Spans>,
}

/// A [`SpanMatrix`]'s spans.
#[derive(Clone, Debug)]
struct Spans {
    /// Per column, the range of rows outside of which it is zeros.
    columns: Vec<Range<usize>>,
    /// Per row, its first entry that is not a zero (`ncols` if none).
    row_starts: Vec<usize>,
}

impl Spans {
    /// Those of `a`.
    fn of(a: &DMatrix<f64>) -> Self {
        Self {
            columns: a.column_iter().map(|c| span(c.iter().copied())).collect(),
            row_starts: a
                .row_iter()
                .map(|r| span(r.iter().copied()).start)
                .collect(),
        }
    }
}

/// The entries (rows x columns) below which nalgebra's product is kept: the
/// spans pay a cost per column (its range, its slices). Whole runs of
/// `step_cost CARS METRES` (callgrind, instructions, spans against
/// nalgebra for every vehicle matrix): 2 cars over 20 m 423.5 M against
/// 419.4 M, 3 cars 610.6 M against 627.1 M, 4 cars 798.6 M against
/// 835.7 M, 8 cars over 10 m 806.1 M against 934.1 M.
const SMALL: usize = 900;

/// The range of the entries of `values` that are not `+-0.0` (empty, at
/// the end, if all are).
fn span(values: impl Iterator<Item = f64> + Clone) -> Range<usize> {
    let not_zero = |x: f64| x != 0.0 || x.is_nan();
    let n = values.clone().count();
    let lo = values.clone().position(not_zero).unwrap_or(n);
    let hi = values
        .enumerate()
        .filter(|&(_, x)| not_zero(x))
        .last()
        .map_or(lo, |(j, _)| j + 1);
    lo..hi
}

/// Column `j` of `a` (column-major storage).
fn column(a: &DMatrix<f64>, j: usize) -> &[f64] {
    &a.as_slice()[j * a.nrows()..][..a.nrows()]
}

/// Whether `x` is `-0.0`.
fn negative_zero(x: f64) -> bool {
    x.to_bits() == NEG_ZERO
}

impl SpanMatrix {
    /// The matrix `a` with its spans; one with fewer entries than `SMALL`
    /// (an empty one too), or whose spans hold more than half of it, keeps
    /// nalgebra's products.
    pub fn new(a: &DMatrix<f64>) -> Self {
        let spans = Spans::of(a);
        let covered: usize = spans.columns.iter().map(|rows| rows.len()).sum();
        let entries = a.len();
        let pays = entries >= SMALL && 2 * covered <= entries;
        Self {
            matrix: a.clone(),
            spans: pays.then_some(spans),
        }
    }

    /// `y = alpha A x + beta y`, every entry the bits of nalgebra's
    /// `y.gemv(alpha, A, x, beta)` (see the module's doc). The first column
    /// is taken whole, as nalgebra takes it; a row whose sum is then `-0.0`
    /// takes the zeros before its first entry until it is not, and if it
    /// still is, the whole row is summed apart. No other sum is then
    /// `-0.0`, nor can become one (a sum is `-0.0` only if both terms are),
    /// so the other columns take only their spans. An `alpha` or `x` not
    /// finite takes every term.
    pub fn gemv(&self, y: &mut DVector<f64>, alpha: f64, x: &DVector<f64>, beta: f64) {
        let Some(spans) = &self.spans else {
            y.gemv(alpha, &self.matrix, x, beta);
            return;
        };
        let a = &self.matrix;
        let (y, x) = (y.as_mut_slice(), x.as_slice());
        let (m, n) = a.shape();
        assert!(y.len() == m && x.len() == n, "gemv: dimensions mismatch");
        let every_term = !(alpha.is_finite() && x.iter().all(|v| v.is_finite()));
        let x0 = x[0];
        for (yi, ai0) in y.iter_mut().zip(column(a, 0)) {
            let t = alpha * ai0 * x0;
            *yi = if beta == 0.0 { t } else { t + beta * *yi };
        }
        let term = |i: usize, j: usize| alpha * a[(i, j)] * x[j];
        // rows summed apart: (row, its sum)
        let mut apart: Vec<(usize, f64)> = Vec::new();
        if !every_term {
            for (i, yi) in y.iter_mut().enumerate() {
                if !negative_zero(*yi) {
                    continue;
                }
                let start = spans.row_starts[i];
                for j in 1..start {
                    *yi = term(i, j) + *yi;
                    if !negative_zero(*yi) {
                        break;
                    }
                }
                if negative_zero(*yi) {
                    let sum = (start.max(1)..n).fold(*yi, |sum, j| term(i, j) + sum);
                    apart.push((i, sum));
                }
            }
        }
        for (j, &xj) in x.iter().enumerate().skip(1) {
            let rows = if every_term {
                0..m
            } else {
                spans.columns[j].clone()
            };
            let column = &column(a, j)[rows.clone()];
            for (yi, aij) in y[rows].iter_mut().zip(column) {
                *yi = alpha * aij * xj + *yi;
            }
        }
        for (i, sum) in apart {
            y[i] = sum;
        }
    }

    /// `y = c_k A_jk + y` for every `(c_k, j_k)` of `columns` in order,
    /// every entry the bits of nalgebra's `y.axpy(c_k, &A.column(j_k), 1.0)`
    /// one after another: `y_i = c A_ij + y_i`. A sum is `-0.0` only if
    /// both terms are, so a `y` without a `-0.0` never gets one, and the
    /// zeros outside a column's span change nothing (unless `c` is not
    /// finite: then the whole column); a `y` holding a `-0.0` takes every
    /// entry of every column.
    pub fn add_columns(&self, y: &mut DVector<f64>, columns: impl Iterator<Item = (f64, usize)>) {
        let a = &self.matrix;
        let Some(spans) = &self.spans else {
            for (c, j) in columns {
                y.axpy(c, &a.column(j), 1.0);
            }
            return;
        };
        let y = y.as_mut_slice();
        let m = a.nrows();
        assert_eq!(y.len(), m, "add_columns: dimensions mismatch");
        let no_negative_zero = !y.iter().any(|&v| negative_zero(v));
        for (c, j) in columns {
            let rows = if no_negative_zero && c.is_finite() {
                spans.columns[j].clone()
            } else {
                0..m
            };
            let column = &column(a, j)[rows.clone()];
            for (yi, aij) in y[rows].iter_mut().zip(column) {
                *yi = c * aij + *yi;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A value from `h`: zeros of both signs often, else of either sign and
    /// many magnitudes.
    fn value(h: u64) -> f64 {
        match h % 7 {
            0 => 0.0,
            1 => -0.0,
            _ => ((h >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 10f64.powi((h % 9) as i32 - 4),
        }
    }

    fn hash(i: u64, seed: u64) -> u64 {
        let mut h = (i + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ seed;
        h ^= h >> 29;
        h.wrapping_mul(0xbf58_476d_1ce4_e5b9)
    }

    /// A block-diagonal `n x n` matrix of `block`-wide blocks (a zero of
    /// either sign outside them, zeros inside too), or dense.
    fn matrix(n: usize, block: usize, seed: u64) -> DMatrix<f64> {
        DMatrix::from_fn(n, n, |i, j| {
            let h = hash((i * n + j) as u64, seed);
            if i / block == j / block {
                value(h)
            } else if h.is_multiple_of(2) {
                0.0
            } else {
                -0.0
            }
        })
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// `gemv` and `add_columns` are nalgebra's to the bit: block-diagonal
    /// (by the spans) and dense or small matrices (by nalgebra), `x` and `y` with zeros of both signs (sums that are
    /// `-0.0` where a skipped `+0.0` would change them), `alpha` of either
    /// sign, `beta` zero (both signs), one and other, an `x` not finite.
    #[test]
    fn products_are_nalgebras_to_the_bit() {
        let (mut cases, mut by_spans) = (0, 0);
        for (n, block) in [(1, 1), (10, 10), (20, 10), (40, 10), (30, 3), (32, 1)] {
            for seed in 0..40u64 {
                let a = matrix(n, block, seed);
                let s = SpanMatrix::new(&a);
                by_spans += usize::from(s.spans.is_some());
                let vector = |k: u64| {
                    DVector::from_fn(n, |i, _| {
                        let h = hash(i as u64 + 1000 * k, seed);
                        // mostly zeros in some, so sums of zeros occur
                        if seed.is_multiple_of(3) && !h.is_multiple_of(5) {
                            if h.is_multiple_of(2) { 0.0 } else { -0.0 }
                        } else {
                            value(h)
                        }
                    })
                };
                let mut x = vector(1);
                if seed == 7 {
                    x[n / 2] = f64::INFINITY;
                }
                if seed == 8 {
                    x[0] = f64::NAN;
                }
                for alpha in [1.0, -0.37, 2.5] {
                    for beta in [0.0, -0.0, 1.0, 0.5] {
                        let y0 = vector(2);
                        let mut expected = y0.clone();
                        expected.gemv(alpha, &a, &x, beta);
                        let mut got = y0.clone();
                        s.gemv(&mut got, alpha, &x, beta);
                        assert_eq!(
                            bits(got.as_slice()),
                            bits(expected.as_slice()),
                            "n {n} seed {seed}"
                        );
                        cases += 1;
                    }
                }
                // with and without a -0.0 in `y`, a coefficient not finite
                let mut y0 = vector(3);
                if seed % 2 == 1 {
                    y0.apply(|v| *v = if v.to_bits() == NEG_ZERO { 0.0 } else { *v });
                }
                let columns = [(1.5, 0), (-0.25, n - 1), (0.75, n / 2)];
                let columns = &columns[..if seed == 9 { 2 } else { 3 }];
                let mut columns = columns.to_vec();
                if seed == 11 {
                    columns.push((f64::INFINITY, n / 3));
                }
                let mut expected = y0.clone();
                for &(c, j) in &columns {
                    expected.axpy(c, &a.column(j), 1.0);
                }
                let mut got = y0.clone();
                s.add_columns(&mut got, columns.iter().copied());
                assert_eq!(
                    bits(got.as_slice()),
                    bits(expected.as_slice()),
                    "n {n} seed {seed} columns"
                );
            }
        }
        assert_eq!(cases, 6 * 40 * 12);
        // the block-diagonal ones of 30 and more rows by their spans, the
        // rest by nalgebra's
        assert_eq!(by_spans, 3 * 40);
    }

    /// The spans of a block-diagonal matrix are its blocks: a column's the
    /// rows of its block, a row's first entry its block's first column; an
    /// all-zero matrix has none.
    #[test]
    fn spans_of_a_block_diagonal_matrix_are_its_blocks() {
        let a = DMatrix::from_fn(30, 30, |i, j| if i / 10 == j / 10 { 1.0 } else { 0.0 });
        let s = Spans::of(&a);
        assert_eq!(s.columns[15], 10..20);
        assert_eq!(s.row_starts[15], 10);
        let zero = Spans::of(&DMatrix::zeros(3, 3));
        assert_eq!(zero.columns, vec![3..3; 3]);
        assert_eq!(zero.row_starts, vec![3; 3]);
    }
}
