//! A run logged in this process (no binary): the model built from a scenario,
//! its MCAP log written with the default options.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use railvti::log::{LogOptions, McapObserver, ScenarioSource};
use railvti::{Model, Scenario, simulate};

/// Logs `scenario` into `dir/run.mcap` and returns that path.
pub fn log_run(scenario: &Scenario, dir: &Path) -> PathBuf {
    let path = dir.join("run.mcap");
    let model = Model::build(scenario).unwrap();
    let sink = BufWriter::new(File::create(&path).unwrap());
    let mut log = McapObserver::new(
        sink,
        &path,
        &model,
        &ScenarioSource::default(),
        &LogOptions::default(),
    )
    .unwrap();
    simulate(&model, &mut [&mut log], None).unwrap();
    drop(log.into_inner().unwrap().into_inner().unwrap());
    path
}
