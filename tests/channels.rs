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
use railvti::log::receptance;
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
                    .map(|c| (c.topic, c.schema_file())),
            )
            .filter(|(_, file)| file == f)
            .map(|(topic, _)| topic)
            .collect();
        assert_eq!(
            owners.len(),
            1,
            "schemas/{f} belongs to {owners:?}: every schema file needs exactly one channel in railvti_log::channels::CHANNELS or railvti_log::receptance::CHANNELS"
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
    for c in &receptance::CHANNELS {
        bless_or_check(&format!("schemas/{}", c.schema_file()), &c.schema_text());
    }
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
    let fresh = docs::regenerate(&text).map(|t| receptance::regenerate_readme(&t));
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
fn the_receptance_channels_have_their_schema_files_and_names_of_their_own() {
    for c in &receptance::CHANNELS {
        let file = format!("schemas/{}", c.schema_file());
        let text = fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {file}: {e}", c.topic));
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["title"], c.schema_name, "{file}: title");
        assert!(c.topic.starts_with("/receptance"), "{}", c.topic);
        assert!(
            c.schema_name.starts_with("railvti.Receptance"),
            "{}",
            c.schema_name
        );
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
        assert_eq!(
            receptance::channel(c.topic).map(|d| d.schema_name),
            Some(c.schema_name)
        );
    }
    let names: BTreeSet<&str> = receptance::CHANNELS.iter().map(|c| c.schema_name).collect();
    assert_eq!(names.len(), receptance::CHANNELS.len());
    let readme = fs::read_to_string(README).unwrap();
    for c in &receptance::CHANNELS {
        assert!(
            readme.contains(&format!("| `{}` | `{}` |", c.topic, c.schema_name)),
            "{README} lacks the channel table row of {}",
            c.topic
        );
    }
}

#[test]
fn the_foxglove_receptance_layout_shows_receptance_fields() {
    const RECEPTANCE_LAYOUT: &str = "samples/foxglove-receptance-layout.json";
    let layout: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(RECEPTANCE_LAYOUT).unwrap()).unwrap();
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
        let c = receptance::channel(topic).unwrap_or_else(|| {
            panic!("{RECEPTANCE_LAYOUT} shows {p}, whose topic is no receptance channel")
        });
        // every field of a path is a property of the channel's schema
        let mut schema: serde_json::Value = serde_json::from_str(&c.schema_text()).unwrap();
        for name in field.split('.').filter(|n| !n.is_empty()) {
            schema = schema["properties"][name].clone();
            assert!(
                schema.is_object(),
                "{RECEPTANCE_LAYOUT}: {p}: no field `{name}`"
            );
        }
    }
}
