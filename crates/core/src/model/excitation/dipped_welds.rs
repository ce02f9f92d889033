//! The dipped welds of `track.defects.dipped_welds`: a weld every
//! `spacing_m` from `first_m` over the whole line, each with a dip of a
//! depth drawn for it, written as the `[[irregularity]]` dip of its shape
//! (`cosine_dip` or `v_dip`, one definition of each: [`super::rail_profile`])
//! so the rail profile holds them with the listed irregularities. A depth
//! of 0 is no dip.

use crate::model::drawn_defects::{DefectKind, DefectPlace, DrawnDefect};
use crate::scenario::{DipShape, Irregularity, Track};

/// The dips of the welds of `t.defects.dipped_welds`, in population and
/// chainage order, and the defects they are.
pub(super) fn draw(t: &Track) -> (Vec<Irregularity>, Vec<DrawnDefect>) {
    let (mut dips, mut drawn) = (Vec::new(), Vec::new());
    let kind = DefectKind::DippedWelds;
    for (p, pop) in t.defects.dipped_welds.iter().enumerate() {
        let mut depths = kind.uniforms(pop.seed, 2);
        let first_m = pop.first_m.unwrap_or(pop.spacing_m);
        let length_m = pop.length_m;
        for k in 0.. {
            let x_m = first_m + k as f64 * pop.spacing_m;
            if x_m > t.length_m {
                break;
            }
            let depth_mm = pop.depth_mm.quantile(depths.next_open01());
            if depth_mm == 0.0 {
                continue;
            }
            dips.push(match pop.shape {
                DipShape::CosineDip => Irregularity::CosineDip {
                    x_m,
                    depth_mm,
                    length_m,
                },
                DipShape::VDip => Irregularity::VDip {
                    x_m,
                    depth_mm,
                    length_m,
                },
            });
            drawn.push(DrawnDefect {
                kind,
                population: p,
                place: DefectPlace::Line {
                    from_m: x_m - 0.5 * length_m,
                    to_m: x_m + 0.5 * length_m,
                },
                value: depth_mm,
                sleepers: 0,
            });
        }
    }
    (dips, drawn)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::Distribution;
    use crate::scenario::DippedWelds;

    #[test]
    fn a_weld_every_spacing_each_with_its_own_depth_and_none_of_depth_zero() {
        let mut t = Track {
            length_m: 100.0,
            ..Track::default()
        };
        t.defects.dipped_welds = vec![DippedWelds {
            seed: 4,
            spacing_m: 18.0,
            first_m: Some(5.0),
            depth_mm: Distribution::Choices {
                values: vec![0.0, 0.5, 1.5],
                weights: None,
            },
            length_m: 0.8,
            shape: DipShape::VDip,
        }];
        let (dips, drawn) = draw(&t);
        assert_eq!(dips.len(), drawn.len());
        assert!(!dips.is_empty() && dips.len() <= 6);
        for (dip, d) in dips.iter().zip(&drawn) {
            let Irregularity::VDip {
                x_m,
                depth_mm,
                length_m,
            } = *dip
            else {
                panic!("{dip:?}")
            };
            let k = (x_m - 5.0) / 18.0;
            assert_eq!(k, k.round());
            assert!(depth_mm == 0.5 || depth_mm == 1.5);
            assert_eq!(length_m, 0.8);
            assert_eq!(d.value, depth_mm);
            assert_eq!(
                d.place,
                DefectPlace::Line {
                    from_m: x_m - 0.4,
                    to_m: x_m + 0.4
                }
            );
        }
        // the same seed, the same welds
        assert_eq!(draw(&t).1, drawn);
    }
}
