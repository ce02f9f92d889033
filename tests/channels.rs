//! The channel registry against everything derived from it: the schema files,
//! the scenario's `[output]` rate keys, the Foxglove layout, the peaks' topics
//! and the generated tables of `schemas/README.md`.
//!
//! After changing a channel, regenerate its schema file and the README's tables with
//! `RAILVTI_BLESS=1 cargo test --release --test tests channels`.

use std::collections::BTreeSet;
use std::fs;

use railvti::log::channels::{CHANNELS, channel, docs};
use railvti::log::peaks::fields::PEAK_TOPICS;
use railvti::log::{degradation, receptance};
use railvti::scenario::Scenario;

const README: &str = "schemas/README.md";
const LAYOUT: &str = "samples/foxglove-layout.json";

#[test]
fn every_schema_file_belongs_to_exactly_one_channel_and_back() {
    let files: BTreeSet<String> = fs::read_dir("schemas")
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".json"))
        .collect();
    for f in &files {
        let owners: Vec<&str> = CHANNELS
            .iter()
            .map(|c| (c.topic, c.schema_file()))
            .chain(
                receptance::CHANNELS
                    .iter()
                    .chain(&degradation::CHANNELS)
                    .map(|c| (c.topic, c.schema_file())),
            )
            .filter(|(_, file)| file == f)
            .map(|(topic, _)| topic)
            .collect();
        assert_eq!(
            owners.len(),
            1,
            "schemas/{f} belongs to {owners:?}: every schema file needs exactly one channel in railvti_log::channels::CHANNELS, railvti_log::receptance::CHANNELS or railvti_log::degradation::CHANNELS"
        );
    }
    for c in &CHANNELS {
        let file = c.schema_file();
        assert!(files.contains(&file), "{}: no schemas/{file}", c.topic);
        let text = fs::read_to_string(format!("schemas/{file}")).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["title"], c.schema_name, "schemas/{file}: title");
    }
}

/// Each schema file is what its channel's message type derives (or, for
/// Foxglove's scene, the vendored text the log embeds), the receptance log's
/// too.
#[test]
fn the_schema_files_are_derived_from_the_message_types() {
    for c in &CHANNELS {
        bless_or_check(&format!("schemas/{}", c.schema_file()), &c.schema_text());
    }
    for c in receptance::CHANNELS.iter().chain(&degradation::CHANNELS) {
        bless_or_check(&format!("schemas/{}", c.schema_file()), &c.schema_text());
    }
}

/// Every schema of every channel (the run log's and the receptance log's)
/// is one Foxglove-compatible viewers parse: each field has one JSON `type`
/// (a missing value is an absent field, never `["number", "null"]`) of the
/// kinds their JSON-schema parser knows, or a `oneOf` of numeric constants
/// (an enum), and so do the items of every array.
#[test]
fn every_schema_has_one_json_type_per_field() {
    let schemas = CHANNELS.iter().map(|c| (c.topic, c.schema_text())).chain(
        receptance::CHANNELS
            .iter()
            .chain(&degradation::CHANNELS)
            .map(|c| (c.topic, c.schema_text())),
    );
    let mut problems = Vec::new();
    let mut fields = 0;
    for (topic, text) in schemas {
        let schema: serde_json::Value = serde_json::from_str(&text)
            .unwrap_or_else(|e| panic!("{topic}: the schema is not JSON: {e}"));
        fields += viewer_problems(&schema, topic, "", &mut problems);
    }
    assert!(fields > 100, "only {fields} fields walked");
    // the walk refuses what the viewers refuse, naming channel and field
    let union: serde_json::Value = serde_json::from_str(
        r#"{"type": "object", "properties": {"bins": {"type": "array", "items":
            {"type": "object", "properties": {"w_m": {"type": ["number", "null"]}}}}}}"#,
    )
    .unwrap();
    let mut refused = Vec::new();
    viewer_problems(&union, "/t", "", &mut refused);
    assert_eq!(refused.len(), 1, "{refused:?}");
    assert!(
        refused[0].starts_with("/t: bins[].w_m: type"),
        "{refused:?}"
    );
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// Walks the object schema `s` at `path` of `topic` as the viewers' JSON
/// schema parser does, adding what it would refuse to `problems`; returns
/// the fields walked.
fn viewer_problems(
    s: &serde_json::Value,
    topic: &str,
    path: &str,
    problems: &mut Vec<String>,
) -> usize {
    const SCALARS: [&str; 4] = ["boolean", "string", "number", "integer"];
    let at = |p: &str| {
        if p.is_empty() {
            "(root)".to_string()
        } else {
            p.to_string()
        }
    };
    if s["type"] != "object" {
        problems.push(format!(
            "{topic}: {}: type {} where an object is expected",
            at(path),
            s["type"]
        ));
        return 0;
    }
    let Some(props) = s.get("properties").and_then(|p| p.as_object()) else {
        return 0;
    };
    let mut fields = 0;
    for (name, f) in props {
        fields += 1;
        let path = if path.is_empty() {
            name.clone()
        } else {
            format!("{path}.{name}")
        };
        if let Some(alternatives) = f.get("oneOf").and_then(|o| o.as_array()) {
            if !alternatives.iter().all(|a| a["const"].is_number()) {
                problems.push(format!(
                    "{topic}: {path}: a oneOf of other than numeric constants"
                ));
            }
            continue;
        }
        let ty = &f["type"];
        match ty.as_str() {
            Some("object") => fields += viewer_problems(f, topic, &path, problems),
            Some("array") => {
                let items = &f["items"];
                match items["type"].as_str() {
                    Some("object") => {
                        fields += viewer_problems(items, topic, &format!("{path}[]"), problems)
                    }
                    Some(t) if SCALARS.contains(&t) => {}
                    _ => problems.push(format!(
                        "{topic}: {path}[]: item type {} (one of {SCALARS:?} or object expected)",
                        items["type"]
                    )),
                }
            }
            Some(t) if SCALARS.contains(&t) => {}
            _ if ty.is_array() => problems.push(format!(
                "{topic}: {path}: type {ty} is a list: the viewers accept one type per field (make a missing value an absent field)"
            )),
            _ => problems.push(format!(
                "{topic}: {path}: type {ty} (one of {SCALARS:?}, object or array expected)"
            )),
        }
    }
    fields
}

/// Passes when the file at `path` is `fresh`; with `RAILVTI_BLESS` set,
/// writes `fresh` there; otherwise fails naming the first differing line.
fn bless_or_check(path: &str, fresh: &str) {
    let text = fs::read_to_string(path).unwrap_or_default();
    if fresh == text {
        return;
    }
    if std::env::var_os("RAILVTI_BLESS").is_some() {
        fs::write(path, fresh).unwrap();
        return;
    }
    let first = text
        .lines()
        .zip(fresh.lines())
        .position(|(a, b)| a != b)
        .unwrap_or(0);
    panic!(
        "{path} is not what the channel registry generates (first difference at line {}):\n  file:      {:?}\n  generated: {:?}\nregenerate it with `RAILVTI_BLESS=1 cargo test --release --test tests channels`",
        first + 1,
        text.lines().nth(first).unwrap_or(""),
        fresh.lines().nth(first).unwrap_or("")
    );
}

#[test]
fn topics_and_schema_names_are_unique() {
    let topics: BTreeSet<&str> = CHANNELS.iter().map(|c| c.topic).collect();
    let names: BTreeSet<&str> = CHANNELS.iter().map(|c| c.schema_name).collect();
    assert_eq!(topics.len(), CHANNELS.len());
    assert_eq!(names.len(), CHANNELS.len());
    assert!(
        CHANNELS.len() <= usize::from(u8::MAX),
        "batch entries index channels by a u8"
    );
    for c in &CHANNELS {
        assert!(c.topic.starts_with('/'), "{}", c.topic);
        assert_eq!(channel(c.topic).map(|d| d.schema_name), Some(c.schema_name));
    }
}

#[test]
fn every_rate_key_is_an_output_setting_of_the_scenario() {
    let mut s = Scenario::default();
    railvti::log::OutputSettings::resolve(&mut s, "<default>").unwrap();
    let settings = s.output.to_table();
    for c in &CHANNELS {
        let Some(key) = c.rate.key() else { continue };
        let value = settings.get(key).unwrap_or_else(|| {
            panic!(
                "{}: rate key `{key}` is not in the scenario's [output] ({:?})",
                c.topic,
                settings.keys().collect::<Vec<_>>()
            )
        });
        assert!(
            value.is_integer() || value.is_float(),
            "{}: output.{key} = {value} is not a number",
            c.topic
        );
    }
}

#[test]
fn the_rates_table_of_the_readme_names_every_rate_key_with_its_channel() {
    let readme = fs::read_to_string(README).unwrap();
    for c in &CHANNELS {
        let Some(key) = c.rate.key() else { continue };
        let row = format!("| `{key}` |");
        let line = readme
            .lines()
            .find(|l| l.starts_with(&row))
            .unwrap_or_else(|| panic!("{README}: the rates table lacks `{key}`"));
        assert!(
            line.contains(&format!("`{}`", c.topic)),
            "{README}: the row of `{key}` does not name {}",
            c.topic
        );
    }
}

#[test]
fn the_foxglove_layout_shows_registered_topics() {
    let text = fs::read_to_string(LAYOUT).unwrap();
    let layout: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut topics = BTreeSet::new();
    for (id, panel) in layout["configById"].as_object().unwrap() {
        if let Some(paths) = panel.get("paths").and_then(|p| p.as_array()) {
            for p in paths {
                let v = p["value"].as_str().unwrap();
                topics.insert(v[..v.find('.').unwrap_or(v.len())].to_string());
            }
        }
        if let Some(x) = panel.get("xAxisPath") {
            let v = x["value"].as_str().unwrap();
            topics.insert(v[..v.find('.').unwrap_or(v.len())].to_string());
        }
        if let Some(t) = panel.get("topics").and_then(|t| t.as_object()) {
            topics.extend(t.keys().cloned());
        }
        assert!(!id.is_empty());
    }
    assert!(!topics.is_empty());
    for t in &topics {
        assert!(
            channel(t).is_some(),
            "{LAYOUT} shows {t}, which is no registered channel"
        );
    }
}

#[test]
fn the_peaks_read_registered_topics() {
    for t in PEAK_TOPICS {
        assert!(
            channel(t).is_some(),
            "the peaks read {t}, which is no registered channel"
        );
    }
}

#[test]
fn the_readme_tables_are_generated_from_the_registry() {
    let text = fs::read_to_string(README).unwrap();
    let fresh = docs::regenerate(&text)
        .map(|t| receptance::regenerate_readme(&t))
        .map(|t| degradation::regenerate_readme(&t));
    let fresh = fresh.unwrap_or_else(|| {
        panic!(
            "{README} lacks the markers <!-- generated:{0} --> / <!-- end:{0} --> or <!-- generated:{1} --> / <!-- end:{1} -->",
            docs::TABLE,
            docs::MESSAGES
        )
    });
    bless_or_check(README, &fresh);
}

#[test]
fn the_receptance_and_degradation_channels_have_their_schema_files_and_names_of_their_own() {
    let own = |c: &railvti::log::FileChannel| {
        if c.topic.starts_with("/receptance") {
            (
                c.schema_name.starts_with("railvti.Receptance"),
                receptance::channel(c.topic).map(|d| d.schema_name),
            )
        } else {
            (
                c.topic.starts_with("/degradation/")
                    && c.schema_name.starts_with("railvti.Degradation"),
                degradation::channel(c.topic).map(|d| d.schema_name),
            )
        }
    };
    for c in receptance::CHANNELS.iter().chain(&degradation::CHANNELS) {
        let file = format!("schemas/{}", c.schema_file());
        let text = fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {file}: {e}", c.topic));
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["title"], c.schema_name, "{file}: title");
        let (named, registered) = own(c);
        assert!(named, "{} {}", c.topic, c.schema_name);
        assert_eq!(registered, Some(c.schema_name));
        assert!(
            channel(c.topic).is_none(),
            "{} is also a run channel",
            c.topic
        );
        assert!(
            CHANNELS.iter().all(|r| r.schema_name != c.schema_name),
            "{} is also a run channel's schema",
            c.schema_name
        );
    }
    let names: BTreeSet<&str> = receptance::CHANNELS
        .iter()
        .chain(&degradation::CHANNELS)
        .map(|c| c.schema_name)
        .collect();
    assert_eq!(
        names.len(),
        receptance::CHANNELS.len() + degradation::CHANNELS.len()
    );
    let readme = fs::read_to_string(README).unwrap();
    for c in receptance::CHANNELS.iter().chain(&degradation::CHANNELS) {
        assert!(
            readme.contains(&format!("| `{}` | `{}` |", c.topic, c.schema_name)),
            "{README} lacks the channel table row of {}",
            c.topic
        );
    }
}

#[test]
fn the_foxglove_receptance_layout_shows_receptance_fields() {
    layout_shows_fields_of(
        "samples/foxglove-receptance-layout.json",
        receptance::channel,
    );
}

#[test]
fn the_foxglove_degradation_layout_shows_degradation_fields() {
    layout_shows_fields_of(
        "samples/foxglove-degradation-layout.json",
        degradation::channel,
    );
}

/// Every path of the layout `file` is a field of a channel `channel` finds.
fn layout_shows_fields_of(
    file: &str,
    channel: fn(&str) -> Option<&'static railvti::log::FileChannel>,
) {
    let layout: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(file).unwrap()).unwrap();
    let mut paths = Vec::new();
    for panel in layout["configById"].as_object().unwrap().values() {
        let listed = panel.get("paths").and_then(|p| p.as_array());
        paths.extend(listed.into_iter().flatten().map(|p| p["value"].clone()));
        paths.extend(["xAxisPath", "topicPath"].iter().filter_map(|k| {
            let v = panel.get(*k)?;
            Some(v.get("value").unwrap_or(v).clone())
        }));
    }
    assert!(paths.len() > 3, "{paths:?}");
    for p in &paths {
        let p = p.as_str().unwrap();
        let (topic, field) = p.split_once('.').unwrap_or((p, ""));
        let c = channel(topic)
            .unwrap_or_else(|| panic!("{file} shows {p}, whose topic is no channel of its log"));
        // every field of a path is a property of the channel's schema
        let mut schema: serde_json::Value = serde_json::from_str(&c.schema_text()).unwrap();
        // a math modifier (`.@log10`) applies to the field before it
        for name in field
            .split('.')
            .filter(|n| !n.is_empty() && !n.starts_with('@'))
        {
            // an array's slice (`[:]`) or element (`[3]`) is of the array field
            let name = name.split('[').next().unwrap_or(name);
            schema = schema["properties"][name].clone();
            assert!(schema.is_object(), "{file}: {p}: no field `{name}`");
        }
    }
}

/// Both layouts open in Foxglove and Lichtblick alike: the fields
/// Lichtblick's importer requires (`configById`, `globalVariables`,
/// `playbackConfig.speed`; `userNodes` and `layout` objects), the same panel
/// title under both viewers' keys on every panel, and no Plot whose custom x
/// axis is on the topic of its y paths (Lichtblick then draws nothing:
/// "Mismatch in the number of elements in x-axis and y-axis messages").
#[test]
fn the_layouts_open_in_foxglove_and_lichtblick() {
    for file in [
        LAYOUT,
        "samples/foxglove-receptance-layout.json",
        "samples/foxglove-degradation-layout.json",
    ] {
        let l: serde_json::Value =
            serde_json::from_str(&fs::read_to_string(file).unwrap()).unwrap();
        for key in ["configById", "globalVariables", "userNodes", "layout"] {
            assert!(l[key].is_object(), "{file}: `{key}` is not an object");
        }
        assert!(
            l["playbackConfig"]["speed"].is_number(),
            "{file}: no number `playbackConfig.speed`"
        );
        let panels = l["configById"].as_object().unwrap();
        assert!(panels.len() >= 4, "{file}: {} panels", panels.len());
        for (id, panel) in panels {
            let foxglove = panel["foxglovePanelTitle"].as_str().unwrap_or("");
            assert!(!foxglove.is_empty(), "{file}: {id}: no foxglovePanelTitle");
            assert_eq!(
                panel["lichtblickPanelTitle"].as_str(),
                Some(foxglove),
                "{file}: {id}: lichtblickPanelTitle differs from foxglovePanelTitle"
            );
            let mode = panel["xAxisVal"].as_str().unwrap_or("timestamp");
            if mode == "custom" {
                let topic = |v: &str| v[..v.find('.').unwrap_or(v.len())].to_string();
                let x = topic(panel["xAxisPath"]["value"].as_str().unwrap_or(""));
                for p in panel["paths"].as_array().into_iter().flatten() {
                    let y = topic(p["value"].as_str().unwrap_or(""));
                    assert_ne!(
                        x, y,
                        "{file}: {id}: custom x axis on {x}, the topic of a y path"
                    );
                }
            }
        }
    }
}

/// The layout's 3D panel follows the frame the log publishes on `/tf`, so a
/// long line keeps the car in view.
#[test]
fn the_3d_panel_follows_the_car_frame_of_the_log() {
    let text = fs::read_to_string("samples/foxglove-layout.json").unwrap();
    let layout: serde_json::Value = serde_json::from_str(&text).unwrap();
    let panels = layout["configById"].as_object().unwrap();
    let three_d: Vec<_> = panels
        .iter()
        .filter(|(id, _)| id.starts_with("3D!"))
        .collect();
    assert_eq!(three_d.len(), 1, "one 3D panel");
    let config = three_d[0].1;
    assert_eq!(config["followTf"], railvti::log::channels::tf::CAR_FRAME);
    assert_eq!(config["followMode"], "follow-position");
    assert!(channel(railvti::log::channels::tf::TOPIC).is_some());
}
