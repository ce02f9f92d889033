//! The support's defect populations (`[track.defects]`): hanging sleepers,
//! soft ballast and aged pads, drawn over the whole line `0..track.length_m`
//! when the support is built (so a moving window meets the same defects as
//! the whole track) and applied to what the sections, ranges and CSV files
//! made of it: a void is set (where one already is, the deeper holds),
//! factors multiply the values there.
//!
//! - **Hanging sleepers**: groups start at the points of a Poisson process
//!   of `rate_per_100m` along the line (exponential gaps `-ln(u) / rate`),
//!   each at the sleeper slot nearest its point and `group_size` slots
//!   long (cut at the line's end); every sleeper of a group hangs over the
//!   group's one `void_depth_mm` (a unilateral void, [`SleeperProps::void_m`]).
//! - **Soft ballast**: stretches start at the points of a Poisson process,
//!   each `length_m` long (cut at the line's end); the ballast stiffness of
//!   every sleeper whose chainage lies in `from..to` and the modulus of the
//!   continuous foundation over it are multiplied by the stretch's factor
//!   (where stretches overlap, their factors multiply).
//! - **Aged pads**: each sleeper in turn is aged with probability
//!   `fraction`, its pad stiffness times a factor drawn for it.
//!
//! Slots with no sleeper under the rail (before the first sleeper, missing,
//! under a foundation stretch) are left as they are. Each population draws
//! from its own seed, one stream per quantity (where, how many, how much:
//! [`DefectKind::uniforms`]).

use super::{FoundationLine, SleeperLine, SupportModel};
use crate::model::drawn_defects::{DefectKind, DefectPlace, DrawnDefect};
use crate::random::Uniforms;
use crate::scenario::{MAX_DRAWN_DEFECTS, ScenarioError, Track};

/// Draws the support's populations of `t.defects` and applies them to
/// `model` (its sleepers and foundation as the scenario's support made
/// them), listing each drawn defect in `model.defects`.
pub(super) fn apply(t: &Track, model: &mut SupportModel) -> Result<(), ScenarioError> {
    let d = &t.defects;
    let l = t.element_length_m;
    let mut drawn = Vec::new();
    let count = |kind: DefectKind, p: usize, n: usize| {
        if n > MAX_DRAWN_DEFECTS {
            Err(ScenarioError::invalid(
                format!("track.defects.{}.{p}", kind.key()),
                format!("{n} drawn defects"),
                format!("at most {MAX_DRAWN_DEFECTS} drawn defects of a population"),
            ))
        } else {
            Ok(())
        }
    };
    if let Some(line) = &mut model.sleepers {
        for (p, pop) in d.hanging_sleepers.iter().enumerate() {
            let kind = DefectKind::HangingSleepers;
            let (mut sizes, mut depths) = (kind.uniforms(pop.seed, 1), kind.uniforms(pop.seed, 2));
            let mut at = kind.uniforms(pop.seed, 0);
            let mut n = 0;
            for x in poisson_points(pop.rate_per_100m, t.length_m, &mut at) {
                n += 1;
                count(kind, p, n)?;
                let Some((first, _)) = line.nearest(x, l) else {
                    break;
                };
                // validated: whole numbers >= 1
                let size = pop.group_size.quantile(sizes.next_open01()) as usize;
                let depth_mm = pop.void_depth_mm.quantile(depths.next_open01());
                let last = (first + size.max(1) - 1).min(line.props.len() - 1);
                let mut sleepers = 0;
                for props in line.props[first..=last].iter_mut().filter(|p| p.present) {
                    let void_m = depth_mm * 1e-3;
                    props.void_m = Some(props.void_m.map_or(void_m, |v| v.max(void_m)));
                    sleepers += 1;
                }
                drawn.push(DrawnDefect {
                    kind,
                    population: p,
                    place: DefectPlace::Line {
                        from_m: line.x_m(first, l),
                        to_m: line.x_m(last, l),
                    },
                    value: depth_mm,
                    sleepers,
                });
            }
        }
    }
    let mut stretches = Vec::new();
    for (p, pop) in d.soft_ballast.iter().enumerate() {
        let kind = DefectKind::SoftBallast;
        let (mut lengths, mut factors) = (kind.uniforms(pop.seed, 1), kind.uniforms(pop.seed, 2));
        let mut at = kind.uniforms(pop.seed, 0);
        let mut n = 0;
        for from_m in poisson_points(pop.rate_per_100m, t.length_m, &mut at) {
            n += 1;
            count(kind, p, n)?;
            let to_m = (from_m + pop.length_m.quantile(lengths.next_open01())).min(t.length_m);
            let factor = pop.stiffness_factor.quantile(factors.next_open01());
            let mut sleepers = 0;
            if let Some(line) = &mut model.sleepers {
                for i in slots_in(line, l, from_m, to_m) {
                    let props = &mut line.props[i];
                    if props.present {
                        props.ballast_stiffness_n_per_m *= factor;
                        sleepers += 1;
                    }
                }
            }
            stretches.push((from_m, to_m, factor));
            drawn.push(DrawnDefect {
                kind,
                population: p,
                place: DefectPlace::Line { from_m, to_m },
                value: factor,
                sleepers,
            });
        }
    }
    if !stretches.is_empty() {
        model.foundation = scaled_foundation(&model.foundation, &stretches);
    }
    if let Some(line) = &mut model.sleepers {
        for (p, pop) in d.aged_pads.iter().enumerate() {
            let kind = DefectKind::AgedPads;
            let (mut pick, mut factors) = (kind.uniforms(pop.seed, 0), kind.uniforms(pop.seed, 2));
            for i in 0..line.props.len() {
                let x_m = line.x_m(i, l);
                let props = &mut line.props[i];
                if !props.present || pick.next_open01() >= pop.fraction {
                    continue;
                }
                let factor = pop.stiffness_factor.quantile(factors.next_open01());
                props.pad_stiffness_n_per_m *= factor;
                drawn.push(DrawnDefect {
                    kind,
                    population: p,
                    place: DefectPlace::Line {
                        from_m: x_m,
                        to_m: x_m,
                    },
                    value: factor,
                    sleepers: 1,
                });
            }
        }
    }
    model.defects.extend(drawn);
    Ok(())
}

/// The points of a Poisson process of `rate_per_100m` on `0..length_m`:
/// exponential gaps `-ln(u) / rate` from 0 (none at rate 0).
fn poisson_points(
    rate_per_100m: f64,
    length_m: f64,
    u: &mut Uniforms,
) -> impl Iterator<Item = f64> + '_ {
    let rate_per_m = rate_per_100m / 100.0;
    let mut x = 0.0;
    std::iter::from_fn(move || {
        x += -u.next_open01().ln() / rate_per_m;
        (x < length_m).then_some(x)
    })
}

/// The sleeper slots of `line` whose chainage lies in `from_m..to_m`.
fn slots_in(line: &SleeperLine, l: f64, from_m: f64, to_m: f64) -> std::ops::Range<usize> {
    let count = line.props.len();
    let step_m = line.step_elements as f64 * l;
    let guess = ((from_m - line.x_m(0, l)) / step_m)
        .ceil()
        .clamp(0.0, count as f64) as usize;
    let mut lo = guess;
    while lo > 0 && line.x_m(lo - 1, l) >= from_m {
        lo -= 1;
    }
    while lo < count && line.x_m(lo, l) < from_m {
        lo += 1;
    }
    let mut hi = lo;
    while hi < count && line.x_m(hi, l) < to_m {
        hi += 1;
    }
    lo..hi
}

/// `line` with its modulus times the product of the factors of the
/// `stretches` `(from_m, to_m, factor)` over each chainage.
fn scaled_foundation(line: &FoundationLine, stretches: &[(f64, f64, f64)]) -> FoundationLine {
    let mut ends: Vec<f64> = stretches.iter().flat_map(|s| [s.0, s.1]).collect();
    ends.sort_by(f64::total_cmp);
    ends.dedup();
    // on each interval between two ends, the product of the factors over it
    let products: Vec<(f64, f64, f64)> = ends
        .windows(2)
        .filter_map(|w| {
            let (a, b) = (w[0], w[1]);
            let over = stretches.iter().filter(|s| s.0 <= a && b <= s.1);
            let mut any = false;
            let factor = over.fold(1.0, |f, s| {
                any = true;
                f * s.2
            });
            any.then_some((a, b, factor))
        })
        .collect();
    line.scaled(&products)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::support::PieceSupport;
    use crate::random::Distribution;
    use crate::scenario::{AgedPads, HangingSleepers, SoftBallast, SupportKind, SupportSection};

    fn discrete(length_m: f64) -> Track {
        let mut t = Track {
            length_m,
            ..Track::default()
        };
        t.support.kind = SupportKind::Discrete;
        t
    }

    fn constant(value: f64) -> Distribution {
        Distribution::Constant { value }
    }

    #[test]
    fn a_group_hangs_its_sleepers_from_the_nearest_slot_and_the_deeper_void_holds() {
        let mut t = discrete(60.0);
        t.defects.hanging_sleepers = vec![HangingSleepers {
            seed: 5,
            rate_per_100m: 20.0,
            group_size: constant(3.0),
            void_depth_mm: constant(2.0),
        }];
        let s = SupportModel::from_scenario(&t).unwrap();
        let line = s.sleepers.as_ref().unwrap();
        assert!(!s.defects.is_empty());
        let mut hanging = vec![false; line.props.len()];
        for d in &s.defects {
            let DefectPlace::Line { from_m, to_m } = d.place else {
                panic!("{d:?}")
            };
            assert_eq!(d.kind, DefectKind::HangingSleepers);
            let (first, _) = line.nearest(from_m, 0.1).unwrap();
            let (last, _) = line.nearest(to_m, 0.1).unwrap();
            assert!(last - first == 2 || last == line.props.len() - 1, "{d:?}");
            assert_eq!(d.sleepers, last - first + 1);
            hanging[first..=last].iter_mut().for_each(|h| *h = true);
        }
        for (p, h) in line.props.iter().zip(&hanging) {
            assert_eq!(p.void_m, h.then_some(2e-3));
        }
        // a hand-written deeper void stays; a shallower one deepens
        let (x0, x1) = match s.defects[0].place {
            DefectPlace::Line { from_m, to_m } => (from_m, to_m),
            DefectPlace::Wheel { .. } => unreachable!(),
        };
        t.support.sleepers = vec![
            crate::scenario::SleeperRange {
                from_m: x0,
                to_m: x0,
                void_mm: Some(5.0),
                ..Default::default()
            },
            crate::scenario::SleeperRange {
                from_m: x1,
                to_m: x1,
                void_mm: Some(1.0),
                ..Default::default()
            },
        ];
        let s = SupportModel::from_scenario(&t).unwrap();
        let line = s.sleepers.as_ref().unwrap();
        let void = |x: f64| line.props[line.nearest(x, 0.1).unwrap().0].void_m;
        assert_eq!((void(x0), void(x1)), (Some(5e-3), Some(2e-3)));
    }

    #[test]
    fn soft_stretches_scale_the_ballast_and_the_foundation_they_cover() {
        let mut t = discrete(120.0);
        // a slab from 60 m: the stretches there scale its modulus
        t.support.sections = vec![SupportSection {
            from_m: 60.0,
            to_m: 120.0,
            modulus_mpa: 100.0,
            damping_kns_per_m2: None,
            kind: None,
        }];
        t.defects.soft_ballast = vec![SoftBallast {
            seed: 9,
            rate_per_100m: 10.0,
            length_m: constant(4.0),
            stiffness_factor: constant(0.5),
        }];
        let s = SupportModel::from_scenario(&t).unwrap();
        let line = s.sleepers.as_ref().unwrap();
        assert!(s.defects.len() >= 4, "{:?}", s.defects);
        // the stretches over chainage x (where they overlap, factors multiply)
        let over = |x: f64| {
            s.defects
                .iter()
                .filter(|d| match d.place {
                    DefectPlace::Line { from_m, to_m } => from_m <= x && x < to_m,
                    DefectPlace::Wheel { .. } => false,
                })
                .count() as i32
        };
        let mut counted = 0;
        for (i, p) in line.props.iter().enumerate() {
            let x = line.x_m(i, 0.1);
            if p.present {
                let k = 46e6 * 0.5f64.powi(over(x));
                assert_eq!(p.ballast_stiffness_n_per_m, k, "x = {x}");
                counted += over(x) as usize;
            }
        }
        for k in 0..1200 {
            let x = k as f64 * 0.1 + 0.05;
            let modulus = s.foundation_at(x).map(|f| f.modulus_n_per_m2);
            let expected = (x >= 60.0).then(|| 100e6 * 0.5f64.powi(over(x)));
            assert_eq!(modulus, expected, "x = {x}");
        }
        assert!(
            s.foundation
                .pieces
                .iter()
                .all(|p| p.from_m >= 60.0 || p.support == PieceSupport::Sleepers)
        );
        assert_eq!(s.defects.iter().map(|d| d.sleepers).sum::<usize>(), counted);
    }

    #[test]
    fn aged_pads_are_the_fraction_of_sleepers_with_their_own_factors() {
        let mut t = discrete(600.0);
        t.defects.aged_pads = vec![AgedPads {
            seed: 3,
            fraction: 0.25,
            stiffness_factor: Distribution::Uniform {
                low: 1.5,
                high: 2.5,
            },
        }];
        let s = SupportModel::from_scenario(&t).unwrap();
        let line = s.sleepers.as_ref().unwrap();
        let n = line.props.iter().filter(|p| p.present).count() as f64;
        let aged = s.defects.len() as f64;
        // binomial: mean n/4, std sqrt(n 3/16)
        let se = (n * 0.25 * 0.75).sqrt();
        assert!((aged - 0.25 * n).abs() < 4.0 * se, "{aged} of {n}");
        for d in &s.defects {
            let DefectPlace::Line { from_m, to_m } = d.place else {
                panic!()
            };
            assert_eq!(from_m, to_m);
            let p = &line.props[line.nearest(from_m, 0.1).unwrap().0];
            assert_eq!(p.pad_stiffness_n_per_m, 200e6 * d.value);
            assert!((1.5..2.5).contains(&d.value));
        }
        let changed = line
            .props
            .iter()
            .filter(|p| p.pad_stiffness_n_per_m != 200e6)
            .count();
        assert_eq!(changed, s.defects.len());
    }

    #[test]
    fn no_population_changes_nothing() {
        let t = discrete(60.0);
        let mut with = t.clone();
        with.defects.soft_ballast = vec![SoftBallast {
            seed: 1,
            rate_per_100m: 0.0,
            length_m: constant(1.0),
            stiffness_factor: constant(0.5),
        }];
        with.defects.aged_pads = vec![AgedPads {
            seed: 1,
            fraction: 0.0,
            stiffness_factor: constant(0.5),
        }];
        let (a, b) = (
            SupportModel::from_scenario(&t).unwrap(),
            SupportModel::from_scenario(&with).unwrap(),
        );
        assert_eq!(a, b);
        assert!(b.defects.is_empty());
    }
}
