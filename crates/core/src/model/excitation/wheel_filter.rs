//! The wheel's own filter on rail-fixed defects (`contact.filter =
//! "wheel_curvature"`): a wheel cannot follow a rail profile shorter or sharper
//! than its own arc. It rests where its circle first touches the rail, so
//! under a wheel of radius `R` centred above `x_c` its centre drops, from the
//! height `R` over a straight rail, by
//!
//! `r_f(x_c) = min over |x - x_c| < R of [ r(x) + R - sqrt(R^2 - (x - x_c)^2) ]`
//!
//! (`r` positive lowers the rail top, as everywhere in railvti): the lower
//! envelope of the profile's values each raised by the circle's rise at that
//! distance, i.e. the path of the wheel centre rolling over the profile (the
//! "wheel-centre trajectory" input of Pieringer, Kropp and Nielsen 2014, "The
//! influence of contact modelling on simulated wheel/rail interaction due to
//! wheel flats", Wear 314, and of ROSE's rail defects). `r_f <= r`: the wheel
//! bridges a gap, a squat or the kink of a dip; over a convex corner (a step
//! up, the edge of a dip) its centre runs on an arc of radius `R` about the
//! corner; a wave much longer than the wheel passes almost unchanged (the
//! contact point moves off the vertical, which lifts the centre by about
//! `R r'^2 / 2`).
//!
//! **Computed once along the line, exact everywhere**
//! ([`FilteredRailProfile::new`]): the minimum is taken over a piecewise-linear
//! `r`, the raw profile sampled on a grid of [`FILTER_STEP_M`] and at its own
//! kinks (V dips' edges and bottoms, measured samples), so a piecewise-linear
//! profile is represented exactly; on each linear piece the minimum of `r +
//! k` is where the circle's slope equals the piece's, `s = -g R / sqrt(1 +
//! g^2)`. Once, along the chainages the wheels pass, the contact point is
//! found for every grid point (a search outward that stops where the circle's
//! rise alone exceeds what any lower value nearby could give back) and kept.
//! During the run, the value at any `x_c` is that minimum again, taken only
//! over the pieces between the contact points of the grid points either side:
//! the contact point moves forward monotonically with `x_c` (the circle's
//! rise is convex), so it lies between them. The path is then exact at every
//! chainage, kinks included (where the wheel first touches a step's edge, or
//! rests on both flanks of a dip), at a few evaluations of the raw profile a
//! wheel and step. Stretches where the raw profile is zero within `R` on
//! either side keep no table (`r_f = 0`), so a line of isolated dips costs
//! memory at its dips only: 4 bytes a grid point elsewhere.

use std::sync::Arc;

use super::{Excitation, RailProfile};

/// Grid step of the contact-point table: 1 mm.
pub const FILTER_STEP_M: f64 = 1e-3;

/// Grid points per block of the table (a block of raw zeros keeps none).
const BLOCK_NODES: usize = 1024;

/// Samples per group whose lowest value bounds the search for a contact point.
const GROUP: usize = 16;

/// The rise of a circle of radius `r` at the horizontal distance `s` from its
/// lowest point, `R - sqrt(R^2 - s^2)`, without cancellation.
fn rise_m(radius_m: f64, s_m: f64) -> f64 {
    let root = (radius_m * radius_m - s_m * s_m).max(0.0).sqrt();
    s_m * s_m / (radius_m + root)
}

/// The horizontal distance at which a circle of radius `R` has risen by `v`:
/// the inverse of [`rise_m`], `sqrt(2 R v - v^2)` (`R` for `v >= R`).
fn distance_for_rise_m(radius_m: f64, v_m: f64) -> f64 {
    if v_m <= 0.0 {
        0.0
    } else if v_m >= radius_m {
        radius_m
    } else {
        (2.0 * radius_m * v_m - v_m * v_m).sqrt()
    }
}

/// Minimum, and where, over `x` in the piece from `(xa, ra)` to `(xb, rb)`
/// (within `R` of `xc`) of the line through them plus the circle's rise at
/// `x - xc`.
fn piece_minimum(radius_m: f64, xc: f64, (xa, ra): (f64, f64), (xb, rb): (f64, f64)) -> (f64, f64) {
    let lo = xa.max(xc - radius_m);
    let hi = xb.min(xc + radius_m);
    if lo > hi {
        return (f64::INFINITY, xc);
    }
    let g = if xb > xa { (rb - ra) / (xb - xa) } else { 0.0 };
    // r + k is convex in x: its minimum is where k'(s) = -g, clamped
    let s = -g * radius_m / (1.0 + g * g).sqrt();
    let x = (xc + s).clamp(lo, hi);
    let r = if xb > xa {
        ra + g * (x - xa)
    } else {
        ra.min(rb)
    };
    (r + rise_m(radius_m, x - xc), x)
}

/// The raw profile with the wheel's filter on top: what a wheel of radius `R`
/// meets ([`Excitation`], rail-fixed, the same for every wheel).
#[derive(Clone, Debug)]
pub struct FilteredRailProfile {
    raw: Arc<RailProfile>,
    radius_m: f64,
    x0_m: f64,
    nodes: usize,
    /// The raw profile's kinks over the table, sorted.
    kinks_m: Vec<f64>,
    /// The contact point at `x0 + i h`, as its offset from `x0 + i h`,
    /// [`BLOCK_NODES`] a block; None: straight below (the profile is zero).
    blocks: Vec<Option<Box<[f32]>>>,
}

impl FilteredRailProfile {
    /// The filter of `raw` for a wheel of `radius_m`, tabulated over the
    /// chainages `from_m..=to_m` (outside them the raw profile is used).
    pub fn new(raw: Arc<RailProfile>, radius_m: f64, from_m: f64, to_m: f64) -> Self {
        let h = FILTER_STEP_M;
        let span = (to_m - from_m).max(0.0);
        let nodes = if span.is_finite() {
            (span / h).ceil() as usize + 2
        } else {
            0
        };
        let kinks_m = raw.kinks_m(from_m - radius_m - h, to_m + radius_m + 2.0 * h);
        let blocks = (0..nodes.div_ceil(BLOCK_NODES))
            .map(|b| {
                let first = b * BLOCK_NODES;
                let count = BLOCK_NODES.min(nodes - first);
                contact_points(&raw, &kinks_m, radius_m, from_m, first, count)
            })
            .collect();
        Self {
            raw,
            radius_m,
            x0_m: from_m,
            nodes,
            kinks_m,
            blocks,
        }
    }

    /// The wheel radius the filter is for.
    pub fn radius_m(&self) -> f64 {
        self.radius_m
    }

    /// The raw profile under the filter.
    pub fn raw(&self) -> &RailProfile {
        &self.raw
    }

    /// The contact point of grid point `i`.
    fn contact_m(&self, i: usize) -> f64 {
        let x = self.x0_m + i as f64 * FILTER_STEP_M;
        x + self.blocks[i / BLOCK_NODES]
            .as_ref()
            .map_or(0.0, |b| f64::from(b[i % BLOCK_NODES]))
    }

    /// The filtered profile at `x`: exact (see the module documentation); the
    /// raw profile outside the table.
    pub fn at(&self, x: f64) -> f64 {
        let h = FILTER_STEP_M;
        let s = (x - self.x0_m) / h;
        let i = s.floor();
        if !(i >= 0.0 && (i as usize) + 1 < self.nodes) {
            return self.raw.at(x);
        }
        let i = i as usize;
        if self.blocks[i / BLOCK_NODES].is_none() && self.blocks[(i + 1) / BLOCK_NODES].is_none() {
            return 0.0;
        }
        // the contact point lies between those of the grid points either
        // side (a grid step more each way for the f32 offsets' rounding)
        let (a, b) = (self.contact_m(i), self.contact_m(i + 1));
        let lo = (a.min(b) - h).max(x - self.radius_m);
        let hi = (a.max(b) + h).min(x + self.radius_m);
        // the pieces over lo..hi: grid points and kinks
        let k0 = ((lo - self.x0_m) / h).floor() as i64;
        let k1 = ((hi - self.x0_m) / h).ceil() as i64;
        let grid = (k0..=k1).map(|k| self.x0_m + k as f64 * h);
        let from = self.kinks_m.partition_point(|&k| k < lo);
        let to = self.kinks_m.partition_point(|&k| k <= hi);
        let mut points: Vec<f64> = grid.chain(self.kinks_m[from..to].iter().cloned()).collect();
        points.sort_by(f64::total_cmp);
        points.dedup();
        let mut best = f64::INFINITY;
        let mut prev = (points[0], self.raw.at(points[0]));
        for &p in &points[1..] {
            let next = (p, self.raw.at(p));
            best = best.min(piece_minimum(self.radius_m, x, prev, next).0);
            prev = next;
        }
        best
    }
}

/// The contact points of the grid points `first..first + count`, as offsets,
/// or None if the raw profile is zero within `R` of all of them.
fn contact_points(
    raw: &RailProfile,
    kinks: &[f64],
    radius_m: f64,
    x0_m: f64,
    first: usize,
    count: usize,
) -> Option<Box<[f32]>> {
    let h = FILTER_STEP_M;
    let node_x = |i: usize| x0_m + i as f64 * h;
    let (lo, hi) = (
        node_x(first) - radius_m,
        node_x(first + count - 1) + radius_m,
    );
    if raw.is_zero_on(lo, hi) {
        return None;
    }
    // the raw profile sampled at the grid (extended by R) and at its kinks
    let steps_before = (radius_m / h).ceil() as usize + 1;
    let start = first as f64 - steps_before as f64;
    let n = count + 2 * steps_before;
    let mut xs: Vec<f64> = (0..n).map(|k| x0_m + (start + k as f64) * h).collect();
    let from = kinks.partition_point(|&k| k < xs[0]);
    let to = kinks.partition_point(|&k| k <= xs[n - 1]);
    xs.extend_from_slice(&kinks[from..to]);
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    let rs: Vec<f64> = xs.iter().map(|&x| raw.at(x)).collect();
    let window = xs.partition_point(|&x| x < lo)..xs.partition_point(|&x| x <= hi);
    if rs[window].iter().all(|&r| r == 0.0) {
        return None;
    }
    let r_min = rs.iter().cloned().fold(f64::INFINITY, f64::min);
    // the lowest sample of each group of GROUP, so that a group that cannot
    // hold the contact point (its nearest point's rise plus its lowest value
    // above the best found) is passed over whole
    let group_min: Vec<f64> = rs
        .chunks(GROUP)
        .map(|g| g.iter().cloned().fold(f64::INFINITY, f64::min))
        .collect();
    let last = xs.len() - 1;
    let offsets = (first..first + count)
        .map(|i| {
            let xc = node_x(i);
            let j0 = xs.partition_point(|&x| x < xc).min(last);
            let mut best = (raw.at(xc), xc);
            // outward from xc on both sides, piece by piece, until the circle's
            // rise alone exceeds what the lowest sample could give back
            let reach = |best: f64| distance_for_rise_m(radius_m, best - r_min);
            let mut j = j0;
            while j < last && xs[j] - xc <= reach(best.0) {
                let g = j / GROUP;
                let group_end = ((g + 1) * GROUP).min(last);
                if j % GROUP == 0
                    && group_end > j + 1
                    && rise_m(radius_m, xs[j] - xc) + group_min[g] >= best.0
                {
                    // the pieces j..group_end touch samples of this group
                    // only, up to the next group's first (its own value)
                    if rise_m(radius_m, xs[j] - xc) + rs[group_end] >= best.0 {
                        j = group_end;
                        continue;
                    }
                }
                let m = piece_minimum(radius_m, xc, (xs[j], rs[j]), (xs[j + 1], rs[j + 1]));
                if m.0 < best.0 {
                    best = m;
                }
                j += 1;
            }
            let mut j = j0;
            while j > 0 && xc - xs[j] <= reach(best.0) {
                let g = (j - 1) / GROUP;
                let group_start = g * GROUP;
                if (j - 1) % GROUP == GROUP - 1
                    && j > group_start + 1
                    && rise_m(radius_m, xc - xs[j]) + group_min[g].min(rs[j]) >= best.0
                {
                    j = group_start;
                    continue;
                }
                let m = piece_minimum(radius_m, xc, (xs[j - 1], rs[j - 1]), (xs[j], rs[j]));
                if m.0 < best.0 {
                    best = m;
                }
                j -= 1;
            }
            (best.1 - xc) as f32
        })
        .collect();
    Some(offsets)
}

impl Excitation for FilteredRailProfile {
    /// Fixed to the rail, as the raw profile: the same for every wheel.
    #[inline]
    fn offset_m(&self, _wheel: usize, x_m: f64, _travelled_m: f64) -> f64 {
        self.at(x_m)
    }
}
