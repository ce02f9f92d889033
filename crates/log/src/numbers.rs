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
//! Each channel's message derives [`Numbers`] (`railvti-log-derive`): its
//! fields are visited in the order they are declared, the order its schema
//! lists them in. The implementations here visit the field types.

pub(crate) use railvti_log_derive::Numbers;

/// A message whose numbers can be read out and written back in a fixed order.
/// Optional fields take part when present; which ones are present never
/// changes during a run.
pub(crate) trait Numbers {
    /// Calls `f` on every number, in order.
    fn numbers(&mut self, f: &mut dyn FnMut(&mut f64));
}

/// An integer, visited as an `f64` (exact below 2^53).
fn int<T: Copy + TryFrom<u64> + Into<u64>>(x: &mut T, f: &mut dyn FnMut(&mut f64)) {
    let mut v = (*x).into() as f64;
    f(&mut v);
    if let Ok(back) = T::try_from(v as u64) {
        *x = back;
    }
}

/// A flag, visited as 0 or 1.
fn flag(x: &mut bool, f: &mut dyn FnMut(&mut f64)) {
    let mut v = if *x { 1.0 } else { 0.0 };
    f(&mut v);
    *x = v != 0.0;
}

/// A number that may be missing (JSON `null`), visited always, as NaN when
/// missing: unlike an `Option` field's, whether it is present may change from message to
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

impl Numbers for f64 {
    fn numbers(&mut self, f: &mut dyn FnMut(&mut f64)) {
        f(self);
    }
}

impl Numbers for u64 {
    fn numbers(&mut self, f: &mut dyn FnMut(&mut f64)) {
        int(self, f);
    }
}

impl Numbers for u32 {
    fn numbers(&mut self, f: &mut dyn FnMut(&mut f64)) {
        int(self, f);
    }
}

impl Numbers for bool {
    fn numbers(&mut self, f: &mut dyn FnMut(&mut f64)) {
        flag(self, f);
    }
}

/// Names are fixed when the run starts: not visited.
impl Numbers for String {
    fn numbers(&mut self, _: &mut dyn FnMut(&mut f64)) {}
}

/// Present or not for the whole run (unlike a `#[numbers(nullable)]` field).
impl<T: Numbers> Numbers for Option<T> {
    fn numbers(&mut self, f: &mut dyn FnMut(&mut f64)) {
        if let Some(x) = self {
            x.numbers(f);
        }
    }
}

/// Element by element; the length is fixed for the run unless the field is
/// `#[numbers(len)]`.
impl<T: Numbers> Numbers for Vec<T> {
    fn numbers(&mut self, f: &mut dyn FnMut(&mut f64)) {
        self.iter_mut().for_each(|x| x.numbers(f));
    }
}
