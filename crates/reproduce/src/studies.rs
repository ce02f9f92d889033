//! The paper's three experiments as study files (shipped in `samples/paper/`,
//! embedded so `railvti reproduce` runs from anywhere).

use std::path::Path;

use railvti_sweep::{Study, SweepError};

/// Fig. 5: continuous vs discrete support.
pub const FIG5: (&str, &str) = (
    "fig5-supports",
    include_str!("../../../samples/paper/fig5-supports.toml"),
);
/// Fig. 7 and Table 2: RD against the modulus, dips and axle loads.
pub const FIG7: (&str, &str) = (
    "fig7-table2-dips",
    include_str!("../../../samples/paper/fig7-table2-dips.toml"),
);
/// Fig. 8 and Tables 3-4: deflection against the modulus, axial force.
pub const FIG8: (&str, &str) = (
    "fig8-tables3-4-thermal",
    include_str!("../../../samples/paper/fig8-tables3-4-thermal.toml"),
);

/// The support moduli of the reduced (`--quick`) reproduction.
pub const QUICK_MODULI_MPA: [f64; 3] = [10.0, 40.0, 200.0];

/// Writes study `(name, text)` into `dir/<name>.toml` and parses it; with
/// `quick`, the modulus axis is cut to [`QUICK_MODULI_MPA`].
pub fn load(study: (&str, &str), dir: &Path, quick: bool) -> Result<Study, SweepError> {
    let (name, text) = study;
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).map_err(|e| SweepError::io(&path, "write the study file", e))?;
    let mut study = Study::from_toml(text, &path, dir)?;
    if quick {
        for axis in &mut study.axes {
            if axis.key.as_deref() == Some("track.support.modulus_mpa") {
                axis.values = QUICK_MODULI_MPA
                    .iter()
                    .map(|&m| toml::Value::Float(m))
                    .collect();
            }
        }
    }
    Ok(study)
}
