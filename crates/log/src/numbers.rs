//! The numbers of a message, visited in a fixed order. The simulation thread
//! copies them out of its filled message into a batch (a few hundred `f64`s a
//! step, no allocation); the writer thread copies them into its own copy of the
//! same message, whose names, array lengths and optional fields were fixed when
//! the run started, and encodes that as JSON. So the JSON encoding, like the
//! compression, happens off the simulation thread. (A message written at the
//! end of the run, whose arrays differ from message to message, visits each
//! array's length before its elements and resizes the array to it: see
//! `len`.)
//!
//! Each channel's message implements [`Numbers`] in its own file of
//! [`crate::channels`]; the helpers here visit the parts they share.

use super::messages::Timestamp;

/// A message whose numbers can be read out and written back in a fixed order.
/// Optional fields take part when present; which ones are present never
/// changes during a run.
pub trait Numbers {
    /// Calls `f` on every number, in order.
    fn numbers(&mut self, f: &mut dyn FnMut(&mut f64));
}

/// An integer, visited as an `f64` (exact below 2^53).
pub(crate) fn int<T: Copy + TryFrom<u64> + Into<u64>>(x: &mut T, f: &mut dyn FnMut(&mut f64)) {
    let mut v = (*x).into() as f64;
    f(&mut v);
    if let Ok(back) = T::try_from(v as u64) {
        *x = back;
    }
}

/// A flag, visited as 0 or 1.
pub(crate) fn flag(x: &mut bool, f: &mut dyn FnMut(&mut f64)) {
    let mut v = if *x { 1.0 } else { 0.0 };
    f(&mut v);
    *x = v != 0.0;
}

/// A number that may be missing (JSON `null`), visited always, as NaN when
/// missing: unlike [`opt`], whether it is present may change from message to
/// message.
pub(crate) fn nullable(x: &mut Option<f64>, f: &mut dyn FnMut(&mut f64)) {
    let mut v = x.unwrap_or(f64::NAN);
    f(&mut v);
    *x = (!v.is_nan()).then_some(v);
}

/// The length of an array, visited before its elements: the array is resized
/// to the length visited back (new elements are `T::default()`).
pub(crate) fn len<T: Default + Clone>(items: &mut Vec<T>, f: &mut dyn FnMut(&mut f64)) {
    let mut n = items.len() as f64;
    f(&mut n);
    let n = if n.is_finite() && n >= 0.0 {
        n as usize
    } else {
        0
    };
    items.resize(n, T::default());
}

/// An optional number, visited when present.
pub(crate) fn opt(x: &mut Option<f64>, f: &mut dyn FnMut(&mut f64)) {
    if let Some(v) = x {
        f(v);
    }
}

impl Numbers for Timestamp {
    fn numbers(&mut self, f: &mut dyn FnMut(&mut f64)) {
        int(&mut self.sec, f);
        int(&mut self.nsec, f);
    }
}

/// timestamp, t_s, step: the head of every railvti message.
pub(crate) fn head(ts: &mut Timestamp, t_s: &mut f64, step: &mut u64, f: &mut dyn FnMut(&mut f64)) {
    ts.numbers(f);
    f(t_s);
    int(step, f);
}
