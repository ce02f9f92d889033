//! Running extremes, per-element bookkeeping and contact-loss intervals.

use std::collections::HashMap;

/// Where and when a peak occurred.
#[derive(Clone, Debug)]
pub(super) struct At {
    pub(super) value: f64,
    pub(super) t_s: f64,
    pub(super) x_m: Option<f64>,
    pub(super) element: Option<String>,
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
pub(super) struct Extremes {
    pub(super) max: Option<At>,
    pub(super) min: Option<At>,
}

impl Extremes {
    pub(super) fn offer(&mut self, value: f64, t_s: f64, x_m: Option<f64>, element: &str) {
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
    pub(super) fn peak(&self) -> Option<At> {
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
    pub(super) fn max_abs(&self) -> Option<At> {
        self.peak().map(|mut a| {
            a.value = a.value.abs();
            a
        })
    }
}

/// Values kept per element in order of first appearance.
pub(super) struct PerElement<T> {
    pub(super) order: Vec<String>,
    pub(super) index: HashMap<String, usize>,
    pub(super) values: Vec<T>,
    /// Where the next element is looked for first (rows cycle through the elements).
    hint: usize,
}

impl<T: Default> PerElement<T> {
    pub(super) fn new() -> Self {
        Self {
            order: Vec::new(),
            index: HashMap::new(),
            values: Vec::new(),
            hint: 0,
        }
    }

    pub(super) fn get(&mut self, element: &str) -> &mut T {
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

    pub(super) fn iter(&self) -> impl Iterator<Item = (&String, &T)> {
        self.order.iter().zip(&self.values)
    }
}

/// How a quantity's peak is taken.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Kind {
    /// The largest value.
    Max,
    /// The largest magnitude (a signed kinematic quantity).
    MaxAbs,
    /// The largest value, also over all elements (a support force).
    Support,
}

/// The peaks of one quantity (a column), per element and over all of them.
pub(super) struct ColumnPeaks {
    /// The peak's name (`max_abs_velocity_m_per_s`).
    pub(super) name: String,
    pub(super) kind: Kind,
    pub(super) per: PerElement<Extremes>,
    /// Over all elements (kept for support forces only).
    pub(super) all: Extremes,
}

impl ColumnPeaks {
    pub(super) fn new(name: String, kind: Kind) -> Self {
        Self {
            name,
            kind,
            per: PerElement::new(),
            all: Extremes::default(),
        }
    }

    pub(super) fn offer(&mut self, element: &str, value: f64, t_s: f64, x_m: Option<f64>) {
        self.per.get(element).offer(value, t_s, x_m, element);
        if self.kind == Kind::Support {
            self.all.offer(value, t_s, x_m, element);
        }
    }

    /// The element's peak: its largest magnitude or its largest value.
    pub(super) fn peak_of(&self, ex: &Extremes) -> Option<At> {
        if self.kind == Kind::MaxAbs {
            ex.max_abs()
        } else {
            ex.max.clone()
        }
    }
}

/// Loss-of-contact bookkeeping of one wheel.
#[derive(Default)]
pub(super) struct Losses {
    pub(super) count: usize,
    pub(super) total_s: f64,
    pub(super) longest: Option<At>,
    pub(super) started: Option<(f64, Option<f64>)>,
    pub(super) last_t_s: f64,
}

impl Losses {
    pub(super) fn sample(&mut self, in_contact: bool, t_s: f64, x_m: Option<f64>, wheel: &str) {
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

    pub(super) fn close(&mut self, end_s: f64, wheel: &str) {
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
