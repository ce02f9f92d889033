//! A receptance as records: one row per frequency and one summary of the
//! resonances, with the names every output uses (`--json`, the CSV, JSON and
//! Parquet tables, the MCAP log): defined here once.

use serde::Serialize;

use super::{C64, Receptance, ReceptanceError, TrackReceptance, phase_deg};

/// One complex receptance value, four ways.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ReceptanceValue {
    /// Magnitude (m/N).
    pub magnitude_m_per_n: f64,
    /// Phase (degrees, `e^{i w t}`).
    pub phase_deg: f64,
    /// Real part (m/N).
    pub real_m_per_n: f64,
    /// Imaginary part (m/N).
    pub imag_m_per_n: f64,
}

impl From<C64> for ReceptanceValue {
    fn from(v: C64) -> Self {
        Self {
            magnitude_m_per_n: v.norm(),
            phase_deg: phase_deg(v),
            real_m_per_n: v.re,
            imag_m_per_n: v.im,
        }
    }
}

/// The receptances at one frequency.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ReceptanceRow {
    /// Frequency (Hz).
    pub frequency_hz: f64,
    /// Point receptance at the force.
    pub point: ReceptanceValue,
    /// Transfer receptance to the response point, if asked for.
    pub transfer: Option<ReceptanceValue>,
}

/// A measured receptance compared with the computed one.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MeasuredComparison {
    /// The file.
    pub file: String,
    /// Its points compared (those inside the computed range).
    pub points: usize,
    /// RMS of `log10(computed / measured)` over them (decades).
    pub rms_log10_difference: f64,
    /// The same in dB (20 times).
    pub rms_difference_db: f64,
}

/// What `railvti receptance --json` prints, and what the log and the JSON
/// table hold as the resonances.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ResonanceSummary {
    /// `track.rail.beam`.
    pub beam: String,
    /// `continuous` or `discrete` (sleepers anywhere on the line).
    pub support: String,
    /// Chainage of the force (m).
    pub at_m: f64,
    /// Chainage of the transfer receptance's response (m).
    pub response_at_m: Option<f64>,
    /// Point receptance at 0 Hz: the static flexibility (m/N).
    pub static_flexibility_m_per_n: f64,
    /// Track resonance (Hz).
    pub track_resonance_hz: Option<f64>,
    /// Receptance at the track resonance (m/N).
    pub track_resonance_m_per_n: Option<f64>,
    /// Where the track resonance was looked for (m).
    pub track_resonance_at_m: f64,
    /// First frequency of one span of the rail pinned at two sleepers, near
    /// which the pinned-pinned peak is looked for (Hz).
    pub pinned_pinned_span_estimate_hz: Option<f64>,
    /// Pinned-pinned frequency: the peak at mid-span (Hz).
    pub pinned_pinned_hz: Option<f64>,
    /// Receptance at mid-span there (m/N).
    pub pinned_pinned_m_per_n: Option<f64>,
    /// The mid-span chainage (m).
    pub pinned_pinned_mid_span_m: Option<f64>,
    /// The pinned-pinned antiresonance over the sleeper (Hz).
    pub pinned_pinned_over_sleeper_hz: Option<f64>,
    /// Receptance over the sleeper there (m/N).
    pub pinned_pinned_over_sleeper_m_per_n: Option<f64>,
    /// The sleeper's chainage (m).
    pub pinned_pinned_over_sleeper_m: Option<f64>,
    /// Every peak of the point receptance at the force (Hz).
    pub peaks_hz: Vec<f64>,
    /// The comparison with a measured receptance, if one was given.
    pub measured: Option<MeasuredComparison>,
    /// What railvti chose for the user in building the track (as a run's
    /// summary's `notes`): a chainage taken to the nearest sleeper, data
    /// beyond the line's end left unused.
    pub notes: Vec<String>,
}

impl Receptance {
    /// One row per frequency.
    pub fn rows(&self) -> Vec<ReceptanceRow> {
        (0..self.frequency_hz.len())
            .map(|i| ReceptanceRow {
                frequency_hz: self.frequency_hz[i],
                point: self.point_m_per_n[i].into(),
                transfer: self.transfer_m_per_n.as_ref().map(|t| t[i].into()),
            })
            .collect()
    }

    /// The resonances and the static flexibility (solved at 0 Hz) as one record.
    pub fn summary(&self, track: &TrackReceptance) -> Result<ResonanceSummary, ReceptanceError> {
        let at = self.request.at_m;
        let r = &self.resonances;
        let t = track.track();
        Ok(ResonanceSummary {
            beam: t.layout.element.name().to_string(),
            support: if t.layout.sleepers.is_empty() {
                "continuous"
            } else {
                "discrete"
            }
            .to_string(),
            at_m: at,
            response_at_m: self.request.response_at_m,
            static_flexibility_m_per_n: track.solve(0.0, &[(at, at)])?[0].re,
            track_resonance_hz: r.track_resonance.map(|p| p.frequency_hz),
            track_resonance_m_per_n: r.track_resonance.map(|p| p.magnitude_m_per_n),
            track_resonance_at_m: r.track_resonance_at_m,
            pinned_pinned_span_estimate_hz: r.pinned_pinned_span_estimate_hz,
            pinned_pinned_hz: r.pinned_pinned_mid_span.map(|p| p.frequency_hz),
            pinned_pinned_m_per_n: r.pinned_pinned_mid_span.map(|p| p.magnitude_m_per_n),
            pinned_pinned_mid_span_m: r.pinned_pinned_positions_m.map(|p| p.0),
            pinned_pinned_over_sleeper_hz: r.pinned_pinned_over_sleeper.map(|p| p.frequency_hz),
            pinned_pinned_over_sleeper_m_per_n: r
                .pinned_pinned_over_sleeper
                .map(|p| p.magnitude_m_per_n),
            pinned_pinned_over_sleeper_m: r.pinned_pinned_positions_m.map(|p| p.1),
            peaks_hz: r.peaks.iter().map(|p| p.frequency_hz).collect(),
            measured: None,
            notes: t.support.notes.clone(),
        })
    }
}
