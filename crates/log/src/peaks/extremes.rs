//! Running extremes, per-element bookkeeping and contact-loss intervals.

use std::collections::HashMap;

/// Where and when a peak occurred.
#[derive(Clone, Debug)]
pub struct At {
    /// The value.
    pub value: f64,
    /// When, s.
    pub t_s: f64,
    /// Where, m (if known).
    pub x_m: Option<f64>,
    /// Which element (wheel, probe, body), if any.
    pub element: Option<String>,
}

impl At {
    /// Makes `slot` say `value` at `t_s`, `x_m`, `element` (keeping the
    /// element's text when it is the same element, as it mostly is).
    fn set(slot: &mut Option<At>, value: f64, t_s: f64, x_m: Option<f64>, element: &str) {
        match slot {
            Some(at) if at.element.as_deref() == Some(element) => {
                at.value = value;
                at.t_s = t_s;
                at.x_m = x_m;
            }
            _ => {
                *slot = Some(At {
                    value,
                    t_s,
                    x_m,
                    element: Some(element.to_string()),
                })
            }
        }
    }
}

/// Running maximum and minimum.
#[derive(Clone, Debug, Default)]
pub struct Extremes {
    /// The largest value so far.
    pub max: Option<At>,
    /// The smallest value so far.
    pub min: Option<At>,
}

impl Extremes {
    /// Takes one value (non-finite values are ignored).
    pub fn offer(&mut self, value: f64, t_s: f64, x_m: Option<f64>, element: &str) {
        if !value.is_finite() {
            return;
        }
        if self.max.as_ref().is_none_or(|m| value > m.value) {
            At::set(&mut self.max, value, t_s, x_m, element);
        }
        if self.min.as_ref().is_none_or(|m| value < m.value) {
            At::set(&mut self.min, value, t_s, x_m, element);
        }
    }

    /// The value of largest magnitude, signed.
    pub fn peak(&self) -> Option<At> {
        match (&self.max, &self.min) {
            (Some(max), Some(min)) => Some(if min.value.abs() > max.value.abs() {
                min.clone()
            } else {
                max.clone()
            }),
            _ => None,
        }
    }

    /// The largest magnitude, made positive.
    pub fn max_abs(&self) -> Option<At> {
        self.peak().map(|mut a| {
            a.value = a.value.abs();
            a
        })
    }
}

/// Values kept per element in order of first appearance.
pub struct PerElement<T> {
    /// Element names in order of first appearance.
    pub order: Vec<String>,
    /// Element name to its position in `order`.
    pub index: HashMap<String, usize>,
    /// The values, in the order of `order`.
    pub values: Vec<T>,
    /// Where the next element is looked for first (rows cycle through the elements).
    hint: usize,
}

impl<T: Default> Default for PerElement<T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Default> PerElement<T> {
    /// No elements yet.
    pub fn new() -> Self {
        Self {
            order: Vec::new(),
            index: HashMap::new(),
            values: Vec::new(),
            hint: 0,
        }
    }

    /// The value of `element`, made (default) at its first appearance.
    pub fn get(&mut self, element: &str) -> &mut T {
        let n = self.order.len();
        if n > 0 {
            let h = self.hint % n;
            if self.order[h] == element {
                self.hint = h + 1;
                return &mut self.values[h];
            }
        }
        let i = match self.index.get(element) {
            Some(&i) => i,
            None => {
                self.order.push(element.to_string());
                self.values.push(T::default());
                self.index
                    .insert(element.to_string(), self.values.len() - 1);
                self.values.len() - 1
            }
        };
        self.hint = i + 1;
        &mut self.values[i]
    }

    /// The elements and their values, in order of first appearance.
    pub fn iter(&self) -> impl Iterator<Item = (&String, &T)> {
        self.order.iter().zip(&self.values)
    }
}

/// How a quantity's peak is taken.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    /// The largest value.
    Max,
    /// The largest magnitude (a signed kinematic quantity).
    MaxAbs,
    /// The largest value, also over all elements (a support force).
    Support,
}

/// The peaks of one quantity (a column), per element and over all of them.
pub struct ColumnPeaks {
    /// The peak's name (`max_abs_velocity_m_per_s`).
    pub name: String,
    /// How the peak is taken.
    pub kind: Kind,
    /// Per element.
    pub per: PerElement<Extremes>,
    /// Over all elements (kept for support forces only).
    pub all: Extremes,
}

impl ColumnPeaks {
    /// No values yet.
    pub fn new(name: String, kind: Kind) -> Self {
        Self {
            name,
            kind,
            per: PerElement::new(),
            all: Extremes::default(),
        }
    }

    /// Takes one value of `element`.
    pub fn offer(&mut self, element: &str, value: f64, t_s: f64, x_m: Option<f64>) {
        self.per.get(element).offer(value, t_s, x_m, element);
        if self.kind == Kind::Support {
            self.all.offer(value, t_s, x_m, element);
        }
    }

    /// The element's peak: its largest magnitude or its largest value.
    pub fn peak_of(&self, ex: &Extremes) -> Option<At> {
        if self.kind == Kind::MaxAbs {
            ex.max_abs()
        } else {
            ex.max.clone()
        }
    }
}

/// Loss-of-contact bookkeeping of one wheel.
#[derive(Default)]
pub struct Losses {
    /// Losses of contact so far.
    pub count: usize,
    /// Time off the rail so far, s.
    pub total_s: f64,
    /// The longest loss so far (value: its duration, s).
    pub longest: Option<At>,
    /// The start (time, place) of a loss still going on.
    pub started: Option<(f64, Option<f64>)>,
    /// The time of the last sample, s.
    pub last_t_s: f64,
}

impl Losses {
    /// Takes one sample: whether the wheel touches the rail at `t_s`.
    pub fn sample(&mut self, in_contact: bool, t_s: f64, x_m: Option<f64>, wheel: &str) {
        match (in_contact, self.started) {
            (false, None) => {
                self.count += 1;
                self.started = Some((t_s, x_m));
            }
            (true, Some(_)) => self.close(t_s, wheel),
            _ => {}
        }
        self.last_t_s = t_s;
    }

    /// Ends a loss still going on at `end_s`.
    pub fn close(&mut self, end_s: f64, wheel: &str) {
        if let Some((start, x)) = self.started.take() {
            let d = end_s - start;
            self.total_s += d;
            if self.longest.as_ref().is_none_or(|l| d > l.value) {
                self.longest = Some(At {
                    value: d,
                    t_s: start,
                    x_m: x,
                    element: Some(wheel.to_string()),
                });
            }
        }
    }
}
