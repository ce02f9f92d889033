//! Fig. 5: time histories of the rail deflection at mid-track and of the
//! contact forces for continuous and discrete support, and their peak
//! difference, read back from the two runs' logs.

use std::path::{Path, PathBuf};

use super::ReproduceError;
use super::plot::{Series, line_plot};
use railvti_log::messages::{TrackProbes, WheelRailContact};
use railvti_log::read::read_messages;
use railvti_log::schemas::{TRACK_PROBES, WHEEL_RAIL};

/// Time histories of one run.
#[derive(Clone, Debug, Default)]
pub struct Histories {
    /// (t_s, rail deflection at the first probe in mm).
    pub probe_mm: Vec<(f64, f64)>,
    /// Per wheel: name and (t_s, contact force in kN).
    pub forces_kn: Vec<(String, Vec<(f64, f64)>)>,
}

impl Histories {
    /// Reads the first probe and every wheel's contact force from `log`.
    pub fn read(log: &Path) -> Result<Self, ReproduceError> {
        let mut h = Histories::default();
        for m in read_messages::<TrackProbes>(log, TRACK_PROBES)? {
            let (_, m) = m?;
            if let Some(p) = m.probes.first() {
                h.probe_mm.push((m.t_s, p.displacement_m * 1e3));
            }
        }
        for m in read_messages::<WheelRailContact>(log, WHEEL_RAIL)? {
            let (_, m) = m?;
            for (i, w) in m.wheels.iter().enumerate() {
                if h.forces_kn.len() <= i {
                    h.forces_kn.push((w.wheel.clone(), Vec::new()));
                }
                h.forces_kn[i].1.push((m.t_s, w.force_n / 1e3));
            }
        }
        if h.probe_mm.is_empty() || h.forces_kn.is_empty() {
            return Err(ReproduceError::Missing(format!(
                "{} has no probe or contact messages",
                log.display()
            )));
        }
        Ok(h)
    }

    /// Largest mid-track deflection (mm).
    pub fn peak_probe_mm(&self) -> f64 {
        self.probe_mm
            .iter()
            .map(|p| p.1)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Largest contact force of any wheel (kN).
    pub fn peak_force_kn(&self) -> f64 {
        self.forces_kn
            .iter()
            .flat_map(|(_, s)| s.iter().map(|p| p.1))
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// The Fig. 5 comparison.
#[derive(Clone, Debug)]
pub struct Fig5 {
    /// Continuous support.
    pub continuous: Histories,
    /// Discrete support.
    pub discrete: Histories,
    /// Plots written.
    pub plots: Vec<PathBuf>,
}

impl Fig5 {
    /// Reads both logs and draws the two plots into `dir`.
    pub fn build(continuous: &Path, discrete: &Path, dir: &Path) -> Result<Self, ReproduceError> {
        let c = Histories::read(continuous)?;
        let d = Histories::read(discrete)?;
        let mut plots = line_plot(
            &dir.join("fig5_rail_deflection_mid_track"),
            "Fig. 5: rail deflection at mid-track (x = 40 m)",
            "time (s)",
            "rail deflection (mm, down positive)",
            &[
                Series::new("continuous, 62.3 MPa", c.probe_mm.clone()),
                Series::new(
                    "discrete, pads 200 + ballast 46 MN/m at 0.6 m",
                    d.probe_mm.clone(),
                ),
            ],
        )?;
        let wheel = |h: &Histories, label: &str| {
            h.forces_kn
                .first()
                .map(|(name, s)| Series::new(&format!("{label}, {name}"), s.clone()))
        };
        let series: Vec<Series> = [wheel(&c, "continuous"), wheel(&d, "discrete")]
            .into_iter()
            .flatten()
            .collect();
        plots.extend(line_plot(
            &dir.join("fig5_contact_force"),
            "Fig. 5: contact force of the leading wheel",
            "time (s)",
            "contact force (kN)",
            &series,
        )?);
        Ok(Self {
            continuous: c,
            discrete: d,
            plots,
        })
    }

    /// `(discrete - continuous) / continuous` of the peak mid-track deflection, %.
    pub fn deflection_difference_percent(&self) -> f64 {
        percent(
            self.discrete.peak_probe_mm(),
            self.continuous.peak_probe_mm(),
        )
    }

    /// Same for the peak contact force, %.
    pub fn force_difference_percent(&self) -> f64 {
        percent(
            self.discrete.peak_force_kn(),
            self.continuous.peak_force_kn(),
        )
    }
}

/// `(value - reference) / reference` in percent.
pub fn percent(value: f64, reference: f64) -> f64 {
    (value - reference) / reference * 100.0
}
