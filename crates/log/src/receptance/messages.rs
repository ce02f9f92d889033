//! The messages of the receptance log, [`Receptance`] and
//! [`ReceptanceResonances`]: the core's records ([`ReceptanceRow`],
//! [`ResonanceSummary`]) as the log writes them, their JSON Schema derived
//! from these types (the doc comments are the descriptions) like every run
//! channel's. An absent value is left out, never `null`.

use schemars::JsonSchema;
use serde::Serialize;

use railvti_core::receptance::{
    MeasuredComparison, ReceptanceRow, ReceptanceValue, ResonanceSummary,
};

/// The track receptance at one frequency (the rail's displacement per unit
/// harmonic force, track alone, no vehicle), the fields of railvti_core's
/// ReceptanceRow: one message per frequency, in increasing frequency.
/// log_time = publish_time = the frequency's index in nanoseconds (0, 1, 2,
/// ...), so plot the fields against frequency_hz (Foxglove Plot panel, x
/// axis: message path /receptance.frequency_hz). Channel /receptance.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct Receptance {
    /// Frequency of the harmonic force (Hz).
    #[schemars(range(min = 0))]
    frequency_hz: f64,
    /// Point receptance: the rail's displacement at the force
    /// (/receptance/resonances at_m) per unit force (m/N).
    point: ComplexReceptance,
    /// Transfer receptance: the rail's displacement at the response point
    /// (/receptance/resonances response_at_m) per unit force at the force
    /// (m/N); present when a response point was asked for (--response-at).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(with = "ComplexReceptance")]
    transfer: Option<ComplexReceptance>,
}

/// One complex receptance.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(title = "receptance value")]
struct ComplexReceptance {
    /// Magnitude of the complex receptance: displacement amplitude per unit
    /// force amplitude (m/N).
    #[schemars(range(min = 0))]
    magnitude_m_per_n: f64,
    /// Phase of the displacement relative to the force, time dependence
    /// e^{i w t}: between -180 and 0 for a passive point receptance (degrees).
    #[schemars(range(min = -180, max = 180))]
    phase_deg: f64,
    /// Real part, in phase with the force (m/N).
    real_m_per_n: f64,
    /// Imaginary part, in quadrature with the force (m/N).
    imag_m_per_n: f64,
}

/// The resonances of the receptance and the static flexibility, the fields
/// of railvti_core's ResonanceSummary (what `railvti receptance --json`
/// prints): one message, at log_time 0, before the rows of /receptance. A
/// value not found in the frequency range, or not asked for, is left out.
/// Channel /receptance/resonances.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct ReceptanceResonances {
    /// Beam theory of the rail elements, track.rail.beam (no unit).
    beam: Beam,
    /// Rail support: continuous, or discrete where sleepers carry the rail
    /// anywhere on the line (no unit).
    support: Support,
    /// Chainage of the harmonic force and of the point receptance (m).
    at_m: f64,
    /// Chainage of the transfer receptance's response (m); present with
    /// --response-at.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    response_at_m: Option<f64>,
    /// Point receptance at 0 Hz: the static flexibility, rail deflection per
    /// unit static force (m/N).
    static_flexibility_m_per_n: f64,
    /// Track resonance: the highest peak of the point receptance at the force
    /// (continuous support) or over the sleeper nearest to it (discrete
    /// support) (Hz).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64", range(min = 0))]
    track_resonance_hz: Option<f64>,
    /// Magnitude of the receptance at the track resonance (m/N).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64", range(min = 0))]
    track_resonance_m_per_n: Option<f64>,
    /// Chainage where the track resonance was looked for: the force's, or the
    /// nearest sleeper's (m).
    track_resonance_at_m: f64,
    /// First natural frequency of one span of the rail pinned at two sleepers
    /// (discrete support), near which the pinned-pinned peak is looked for
    /// (Hz).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64", range(min = 0))]
    pinned_pinned_span_estimate_hz: Option<f64>,
    /// Pinned-pinned frequency (discrete support): the peak of the receptance
    /// at mid-span, the rail bending with a wavelength of two sleeper
    /// spacings (Hz).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64", range(min = 0))]
    pinned_pinned_hz: Option<f64>,
    /// Magnitude of the mid-span receptance at the pinned-pinned frequency
    /// (m/N).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64", range(min = 0))]
    pinned_pinned_m_per_n: Option<f64>,
    /// Chainage of the mid-span between the two sleepers next to the force
    /// (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pinned_pinned_mid_span_m: Option<f64>,
    /// The pinned-pinned antiresonance of the receptance over the sleeper
    /// (Hz).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64", range(min = 0))]
    pinned_pinned_over_sleeper_hz: Option<f64>,
    /// Magnitude of the over-sleeper receptance at that antiresonance (m/N).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64", range(min = 0))]
    pinned_pinned_over_sleeper_m_per_n: Option<f64>,
    /// Chainage of that sleeper (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pinned_pinned_over_sleeper_m: Option<f64>,
    /// Every peak of the point receptance at the force, in increasing
    /// frequency (Hz).
    #[schemars(inner(range(min = 0)))]
    peaks_hz: Vec<f64>,
    /// The comparison with a measured receptance (--measured); present when
    /// one was given.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(with = "Measured")]
    measured: Option<Measured>,
    /// What railvti chose for the user in building the track, one sentence
    /// each naming the field (a chainage taken to the nearest sleeper, data
    /// beyond the line's end left unused); empty when it chose nothing.
    notes: Vec<String>,
}

/// Beam theory of the rail elements, as `track.rail.beam` names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
enum Beam {
    /// Euler-Bernoulli elements.
    EulerBernoulli,
    /// Timoshenko elements.
    Timoshenko,
}

/// Kind of rail support.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
enum Support {
    /// A Winkler foundation all along the line.
    Continuous,
    /// Sleepers somewhere on the line.
    Discrete,
}

/// The comparison with a measured receptance.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(title = "measured comparison")]
struct Measured {
    /// The measured receptance's CSV file, as given (no unit).
    file: String,
    /// Measured points compared: those inside the computed frequency range
    /// (count).
    points: usize,
    /// RMS over those points of log10(computed / measured magnitude)
    /// (decades).
    #[schemars(range(min = 0))]
    rms_log10_difference: f64,
    /// The same RMS difference, 20 times it (dB).
    #[schemars(range(min = 0))]
    rms_difference_db: f64,
}

impl From<&ReceptanceValue> for ComplexReceptance {
    fn from(v: &ReceptanceValue) -> Self {
        let ReceptanceValue {
            magnitude_m_per_n,
            phase_deg,
            real_m_per_n,
            imag_m_per_n,
        } = *v;
        Self {
            magnitude_m_per_n,
            phase_deg,
            real_m_per_n,
            imag_m_per_n,
        }
    }
}

impl From<&ReceptanceRow> for Receptance {
    fn from(row: &ReceptanceRow) -> Self {
        let ReceptanceRow {
            frequency_hz,
            point,
            transfer,
        } = row;
        Self {
            frequency_hz: *frequency_hz,
            point: point.into(),
            transfer: transfer.as_ref().map(ComplexReceptance::from),
        }
    }
}

impl From<&MeasuredComparison> for Measured {
    fn from(m: &MeasuredComparison) -> Self {
        let MeasuredComparison {
            file,
            points,
            rms_log10_difference,
            rms_difference_db,
        } = m;
        Self {
            file: file.clone(),
            points: *points,
            rms_log10_difference: *rms_log10_difference,
            rms_difference_db: *rms_difference_db,
        }
    }
}

/// A name of the core's summary that the schema does not list.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct UnknownName {
    /// The summary's field (`beam`, `support`).
    field: &'static str,
    /// The name it holds.
    name: String,
    /// The names the schema lists.
    expected: &'static str,
}

impl std::fmt::Display for UnknownName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let Self {
            field,
            name,
            expected,
        } = self;
        write!(f, "`{field}` is `{name}`: expected {expected}")
    }
}

impl TryFrom<&ResonanceSummary> for ReceptanceResonances {
    type Error = UnknownName;

    fn try_from(s: &ResonanceSummary) -> Result<Self, UnknownName> {
        // every field named (no `..`): a field added to the summary must be
        // added to the message
        let ResonanceSummary {
            beam,
            support,
            at_m,
            response_at_m,
            static_flexibility_m_per_n,
            track_resonance_hz,
            track_resonance_m_per_n,
            track_resonance_at_m,
            pinned_pinned_span_estimate_hz,
            pinned_pinned_hz,
            pinned_pinned_m_per_n,
            pinned_pinned_mid_span_m,
            pinned_pinned_over_sleeper_hz,
            pinned_pinned_over_sleeper_m_per_n,
            pinned_pinned_over_sleeper_m,
            peaks_hz,
            measured,
            notes,
        } = s;
        let unknown = |field, name: &String, expected| UnknownName {
            field,
            name: name.clone(),
            expected,
        };
        let beam = match beam.as_str() {
            "euler_bernoulli" => Beam::EulerBernoulli,
            "timoshenko" => Beam::Timoshenko,
            _ => return Err(unknown("beam", beam, "euler_bernoulli or timoshenko")),
        };
        let support = match support.as_str() {
            "continuous" => Support::Continuous,
            "discrete" => Support::Discrete,
            _ => return Err(unknown("support", support, "continuous or discrete")),
        };
        Ok(Self {
            beam,
            support,
            at_m: *at_m,
            response_at_m: *response_at_m,
            static_flexibility_m_per_n: *static_flexibility_m_per_n,
            track_resonance_hz: *track_resonance_hz,
            track_resonance_m_per_n: *track_resonance_m_per_n,
            track_resonance_at_m: *track_resonance_at_m,
            pinned_pinned_span_estimate_hz: *pinned_pinned_span_estimate_hz,
            pinned_pinned_hz: *pinned_pinned_hz,
            pinned_pinned_m_per_n: *pinned_pinned_m_per_n,
            pinned_pinned_mid_span_m: *pinned_pinned_mid_span_m,
            pinned_pinned_over_sleeper_hz: *pinned_pinned_over_sleeper_hz,
            pinned_pinned_over_sleeper_m_per_n: *pinned_pinned_over_sleeper_m_per_n,
            pinned_pinned_over_sleeper_m: *pinned_pinned_over_sleeper_m,
            peaks_hz: peaks_hz.clone(),
            measured: measured.as_ref().map(Measured::from),
            notes: notes.clone(),
        })
    }
}
