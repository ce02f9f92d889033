//! A small dense solve without allocation, for the per-step contact Newton
//! (a few unknowns per car).

/// Solves `a x = b` in place (Gaussian elimination with partial pivoting);
/// `a` is row-major `n x n` and is destroyed, `b` becomes `x`. Returns false if
/// the matrix is singular.
///
/// The contact Newton's matrix is mostly zeros (a wheel couples with the
/// wheels of its car and those near it on the rail), so the elimination
/// skips what is provably unchanged by a zero: each row's entries from
/// `extent[row]` on are `+0.0`, and `x - f * (+0.0)` is `x` for every `x`
/// but `-0.0`; a matrix holding a `-0.0` takes the plain elimination (which
/// never makes one: `x - y` is `-0.0` only for `x = -0.0`), and so does one
/// with an entry not finite or so large that the elimination could overflow
/// (then a `NaN` multiplier would reach entries the skip leaves). The back
/// substitution skips the `+0.0` past a row's extent unless its sum is a
/// zero or a solved entry is not finite. Every result is the plain
/// elimination's, bit for bit.
pub fn solve_in_place(a: &mut [f64], b: &mut [f64], n: usize) -> bool {
    let mut spans = [(0, 0); MAX_N];
    if !(MIN_N..=MAX_N).contains(&n) {
        return solve_in_place_plain(a, b, n);
    }
    for (row, span) in a.chunks_exact(n).zip(&mut spans) {
        let lo = row.iter().position(|x| x.to_bits() != 0).unwrap_or(n);
        let hi = row
            .iter()
            .rposition(|x| x.to_bits() != 0)
            .map_or(lo, |j| j + 1);
        *span = (lo, hi);
    }
    solve_in_place_spans(a, b, n, &spans[..n], &mut Vec::new())
}

/// Most unknowns [`solve_in_place_spans`] skips zeros for (16 cars' wheels);
/// more take the plain elimination.
pub const MAX_N: usize = 64;

/// Fewest unknowns [`solve_in_place_spans`] skips zeros for: a smaller
/// system (one car's wheels) costs less than finding its zeros.
pub const MIN_N: usize = 12;

/// [`solve_in_place`] of a matrix whose row `r` is `+0.0` outside
/// `spans[r] = (lo, hi)`, `lo..hi` (the caller's promise; checked in debug
/// builds); `work` is scratch space (kept by the caller so that a solve
/// does not allocate).
pub fn solve_in_place_spans(
    a: &mut [f64],
    b: &mut [f64],
    n: usize,
    spans: &[(usize, usize)],
    work: &mut Vec<usize>,
) -> bool {
    debug_assert!(a.chunks_exact(n).zip(spans).all(|(row, &(lo, hi))| {
        row.iter()
            .enumerate()
            .all(|(j, x)| (lo..hi).contains(&j) || x.to_bits() == 0)
    }));
    if !(MIN_N..=MAX_N).contains(&n) {
        return solve_in_place_plain(a, b, n);
    }
    work.resize(2 * n, 0);
    let (extent, col_end) = work.split_at_mut(n);
    if !extents(a, n, spans, extent, col_end) {
        return solve_in_place_plain(a, b, n);
    }
    for k in 0..n {
        // rows from `col_end[k]` on hold +0.0 in column k: never a pivot
        let rows_end = col_end[k].max(k + 1);
        let mut p = k;
        for i in k + 1..rows_end {
            if a[i * n + k].abs() > a[p * n + k].abs() {
                p = i;
            }
        }
        if a[p * n + k] == 0.0 || !a[p * n + k].is_finite() {
            return false;
        }
        if p != k {
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
            }
            b.swap(k, p);
            extent.swap(k, p);
            // row k's entries are now in row p
            for c in &mut col_end[k + 1..extent[p].max(k + 1)] {
                *c = (*c).max(p + 1);
            }
        }
        let pivot = a[k * n + k];
        let end = extent[k];
        let (above, below) = a.split_at_mut((k + 1) * n);
        let row_k = &above[k * n + k..k * n + end];
        for i in k + 1..rows_end {
            // a zero over the pivot gives f = 0 (of either sign): no update
            if below[(i - k - 1) * n + k] == 0.0 {
                continue;
            }
            let f = below[(i - k - 1) * n + k] / pivot;
            if f != 0.0 {
                let row_i = &mut below[(i - k - 1) * n + k..(i - k - 1) * n + end];
                for (x, y) in row_i.iter_mut().zip(row_k) {
                    *x -= f * y;
                }
                b[i] -= f * b[k];
                extent[i] = extent[i].max(end);
                for c in &mut col_end[k + 1..end] {
                    *c = (*c).max(i + 1);
                }
            }
        }
    }
    // the plain back substitution subtracts `+0.0 * b[j]` past the extent:
    // `s` is unchanged unless it is a zero or some `b[j]` is not finite
    let mut finite = true;
    for k in (0..n).rev() {
        let mut s = b[k];
        for j in k + 1..extent[k] {
            s -= a[k * n + j] * b[j];
        }
        if s == 0.0 || !finite {
            s = b[k];
            for j in k + 1..n {
                s -= a[k * n + j] * b[j];
            }
        }
        b[k] = s / a[k * n + k];
        finite &= b[k].is_finite();
    }
    true
}

/// `extent[r]`: one past the last entry of row `r` of `a` that may not be
/// `+0.0` (the end of its span), and `col_end[c]` one past the last such
/// row of column `c`; false if a span holds a `-0.0`, or an entry not
/// finite or above [`NO_OVERFLOW`].
fn extents(
    a: &[f64],
    n: usize,
    spans: &[(usize, usize)],
    extent: &mut [usize],
    col_end: &mut [usize],
) -> bool {
    const NEGATIVE_ZERO: u64 = 1 << 63;
    col_end.fill(0);
    let mut fit = true;
    for (r, ((row, &(lo, hi)), end)) in a.chunks_exact(n).zip(spans).zip(extent).enumerate() {
        *end = hi;
        for x in &row[lo.min(hi)..hi] {
            // (a NaN fails the comparison)
            fit &= x.to_bits() != NEGATIVE_ZERO && x.abs() <= NO_OVERFLOW;
        }
        for c in &mut col_end[lo.min(hi)..hi] {
            *c = r + 1;
        }
    }
    fit
}

/// Largest entry [`solve_in_place`] skips zeros with: partial pivoting grows
/// the entries at most `2^(n-1)` times (`2^63` for 64 unknowns), so none can
/// overflow to infinity and make a `NaN`.
const NO_OVERFLOW: f64 = 1e280;

/// [`solve_in_place`] without skipping anything.
fn solve_in_place_plain(a: &mut [f64], b: &mut [f64], n: usize) -> bool {
    for k in 0..n {
        let mut p = k;
        for i in k + 1..n {
            if a[i * n + k].abs() > a[p * n + k].abs() {
                p = i;
            }
        }
        if a[p * n + k] == 0.0 || !a[p * n + k].is_finite() {
            return false;
        }
        if p != k {
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
            }
            b.swap(k, p);
        }
        let pivot = a[k * n + k];
        for i in k + 1..n {
            let f = a[i * n + k] / pivot;
            if f != 0.0 {
                for j in k..n {
                    a[i * n + j] -= f * a[k * n + j];
                }
                b[i] -= f * b[k];
            }
        }
    }
    for k in (0..n).rev() {
        let mut s = b[k];
        for j in k + 1..n {
            s -= a[k * n + j] * b[j];
        }
        b[k] = s / a[k * n + k];
    }
    true
}

#[cfg(test)]
mod tests {
    #[test]
    fn solves_with_pivoting() {
        let mut a = vec![0.0, 2.0, 1.0, 1.0];
        let mut b = vec![4.0, 3.0];
        assert!(super::solve_in_place(&mut a, &mut b, 2));
        assert!((b[0] - 1.0).abs() < 1e-15 && (b[1] - 2.0).abs() < 1e-15);
    }

    /// A matrix like the contact Newton's: blocks of four coupled unknowns
    /// and a band between neighbours, zeros elsewhere, some entries small
    /// enough that the pivots move rows; one entry `-0.0` if `negative_zero`.
    fn sparse(n: usize, seed: u64, negative_zero: bool) -> (Vec<f64>, Vec<f64>) {
        let mut state = seed;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                if i / 4 == j / 4 || i.abs_diff(j) <= 2 {
                    a[i * n + j] = if i == j { 0.05 + next() } else { next() };
                }
            }
        }
        if negative_zero {
            a[n + 2] = -0.0;
        }
        let b = (0..n).map(|_| next()).collect();
        (a, b)
    }

    #[test]
    fn skipping_zeros_changes_no_bit() {
        for seed in 0..200 {
            for (n, negative_zero) in [(16, false), (32, false), (32, true), (70, false)] {
                let (mut a, mut b) = sparse(n, seed, negative_zero);
                let (mut a0, mut b0) = (a.clone(), b.clone());
                let ok = super::solve_in_place(&mut a, &mut b, n);
                assert_eq!(ok, super::solve_in_place_plain(&mut a0, &mut b0, n));
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&b), bits(&b0), "seed {seed}, n {n}");
                assert_eq!(bits(&a), bits(&a0), "seed {seed}, n {n}");
            }
        }
    }
}
