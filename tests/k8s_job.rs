//! The Kubernetes Indexed Job of docs/sweep.md is a valid `batch/v1` Job.
//!
//! No Kubernetes API server is reachable here, so the YAML block of the doc
//! (read from the doc, so doc and check cannot drift apart) is parsed with
//! `serde_yaml_ng` and validated against the official JSON schema of a
//! `batch/v1` Job: `tests/data/k8s/job-batch-v1.schema.json`, the strict
//! schema of Kubernetes 1.37.0 from the PyPI package `kubernetes-validate`
//! 1.37.0 (Apache-2.0; see `tests/data/k8s/NOTICE` and
//! `tests/data/k8s/make-job-schema.py`, which made it). "Strict": every object
//! of the schema is closed, so a misspelt field is an error, as it is for
//! `kubectl apply --validate=strict`.
//!
//! The validator is the tests' own (`tests/common/schema_subset.rs`, also
//! used for the MCAP schemas): the `$ref`s are resolved first, `format` and
//! the `x-kubernetes-*` keys are dropped as annotations (the int32/int64
//! ranges of `format` are not checked), and any other keyword the validator
//! does not know fails the test. Then the checks the schema cannot express:
//! `completionMode: Indexed`, a shard count in the command equal to
//! `completions`, `parallelism <= completions`, a Job's `restartPolicy`, and
//! `-j` equal to the CPUs requested. Mutated copies of the Job show that the
//! check rejects what it should.

use crate::common::schema_subset;

use serde_json::{Map, Value, json};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The one ```yaml block of docs/sweep.md that holds a `kind: Job`.
fn doc_job() -> Value {
    let doc = std::fs::read_to_string(format!("{ROOT}/docs/sweep.md")).unwrap();
    let mut blocks = Vec::new();
    let mut rest = doc.as_str();
    while let Some(start) = rest.find("```yaml\n") {
        let body = &rest[start + "```yaml\n".len()..];
        let end = body
            .find("```")
            .expect("an unclosed ```yaml block in docs/sweep.md");
        blocks.push(&body[..end]);
        rest = &body[end + 3..];
    }
    let jobs: Vec<&str> = blocks
        .into_iter()
        .filter(|b| b.contains("kind: Job"))
        .collect();
    assert_eq!(
        jobs.len(),
        1,
        "docs/sweep.md should have one ```yaml block with `kind: Job`"
    );
    serde_yaml_ng::from_str(jobs[0])
        .unwrap_or_else(|e| panic!("the Job in docs/sweep.md is not YAML: {e}"))
}

/// The schema with every `$ref` replaced by its definition and the annotation
/// keys (`format`, `x-kubernetes-*`) removed. `at_schema`: whether `s` is a
/// schema (true) or the map of a `properties` keyword (false: its keys are
/// property names, not keywords).
fn resolve(s: &Value, defs: &Map<String, Value>, depth: usize, at_schema: bool) -> Value {
    assert!(depth < 64, "a $ref cycle in the schema");
    match s {
        Value::Object(o) if at_schema => {
            if let Some(r) = o.get("$ref") {
                let name = r
                    .as_str()
                    .and_then(|r| r.strip_prefix("#/$defs/"))
                    .expect("a local $ref");
                let target = defs
                    .get(name)
                    .unwrap_or_else(|| panic!("no definition {name}"));
                // The schemas put nothing but annotations next to a $ref.
                return resolve(target, defs, depth + 1, true);
            }
            let mut out = Map::new();
            for (k, v) in o {
                if k == "format" || k.starts_with("x-kubernetes-") || k == "$defs" {
                    continue;
                }
                let v = match k.as_str() {
                    "properties" => resolve(v, defs, depth, false),
                    "items" | "additionalProperties" => resolve(v, defs, depth + 1, true),
                    "oneOf" => Value::Array(
                        v.as_array()
                            .unwrap()
                            .iter()
                            .map(|x| resolve(x, defs, depth + 1, true))
                            .collect(),
                    ),
                    _ => v.clone(),
                };
                out.insert(k.clone(), v);
            }
            Value::Object(out)
        }
        Value::Object(props) => Value::Object(
            props
                .iter()
                .map(|(name, p)| (name.clone(), resolve(p, defs, depth + 1, true)))
                .collect(),
        ),
        other => other.clone(),
    }
}

fn job_schema() -> Value {
    let text =
        std::fs::read_to_string(format!("{ROOT}/tests/data/k8s/job-batch-v1.schema.json")).unwrap();
    let raw: Value = serde_json::from_str(&text).unwrap();
    let defs = raw["$defs"].as_object().expect("the schema's $defs");
    let schema = resolve(&raw, defs, 0, true);
    schema_subset::check_supported(&schema, "job")
        .expect("a keyword the test validator does not know");
    schema
}

/// The checks a schema cannot make; the error says which failed.
fn indexed_job_checks(job: &Value) -> Result<(), String> {
    let spec = &job["spec"];
    if spec["completionMode"] != "Indexed" {
        return Err(format!(
            "spec.completionMode is {}, not Indexed",
            spec["completionMode"]
        ));
    }
    let completions = spec["completions"]
        .as_u64()
        .filter(|&n| n >= 1)
        .ok_or("spec.completions: no count >= 1")?;
    // Kubernetes: an Indexed Job needs completions; parallelism <= completions
    // is what the doc means (more pods than indices would idle).
    if let Some(p) = spec["parallelism"].as_u64()
        && p > completions
    {
        return Err(format!("parallelism {p} > completions {completions}"));
    }
    let pod = &spec["template"]["spec"];
    match pod["restartPolicy"].as_str() {
        Some("Never" | "OnFailure") => {}
        other => {
            return Err(format!(
                "a Job's restartPolicy must be Never or OnFailure, not {other:?}"
            ));
        }
    }
    let containers = pod["containers"].as_array().ok_or("no containers")?;
    let [c] = &containers[..] else {
        return Err(format!(
            "{} containers, expected the one sweep container",
            containers.len()
        ));
    };
    let command: Vec<&str> = c["command"]
        .as_array()
        .ok_or("no command")?
        .iter()
        .filter_map(Value::as_str)
        .collect();
    let line = command.last().ok_or("an empty command")?;
    let words: Vec<&str> = line.split_whitespace().collect();
    let after = |flag: &str| {
        words
            .iter()
            .position(|w| *w == flag)
            .and_then(|i| words.get(i + 1))
            .copied()
    };
    if !line.starts_with("railvti sweep ") {
        return Err(format!("the command does not run `railvti sweep`: {line}"));
    }
    let shard = format!("$JOB_COMPLETION_INDEX/{completions}");
    if after("--shard") != Some(shard.as_str()) {
        return Err(format!(
            "the command should shard by `--shard {shard}`: {line}"
        ));
    }
    let cpu = c["resources"]["requests"]["cpu"]
        .as_str()
        .ok_or("no CPU request")?;
    if after("-j") != Some(cpu) {
        return Err(format!(
            "-j {:?} in the command, but the container requests cpu {cpu}",
            after("-j")
        ));
    }
    Ok(())
}

#[test]
fn the_docs_indexed_job_is_a_valid_batch_v1_job() {
    let job = doc_job();
    let schema = job_schema();
    schema_subset::validate(&schema, &job, "job")
        .unwrap_or_else(|e| panic!("docs/sweep.md's Job: {e}"));
    assert_eq!(
        (job["apiVersion"].as_str(), job["kind"].as_str()),
        (Some("batch/v1"), Some("Job"))
    );
    indexed_job_checks(&job).unwrap_or_else(|e| panic!("docs/sweep.md's Job: {e}"));
}

#[test]
fn the_schema_check_rejects_broken_jobs() {
    let job = doc_job();
    let schema = job_schema();
    let with = |f: &dyn Fn(&mut Value)| {
        let mut j = job.clone();
        f(&mut j);
        j
    };
    // (what, the broken job, a word of the error)
    let schema_cases: Vec<(&str, Value, &str)> = vec![
        (
            "misspelt field",
            with(&|j| {
                let m = j["spec"]["completionMode"].take();
                let spec = j["spec"].as_object_mut().unwrap();
                spec.remove("completionMode");
                spec.insert("completionsMode".into(), m);
            }),
            "completionsMode",
        ),
        (
            "completions as text",
            with(&|j| j["spec"]["completions"] = json!("8")),
            "completions",
        ),
        (
            "no template",
            with(&|j| {
                j["spec"].as_object_mut().unwrap().remove("template");
            }),
            "template",
        ),
        (
            "container without name",
            with(&|j| {
                j["spec"]["template"]["spec"]["containers"][0]
                    .as_object_mut()
                    .unwrap()
                    .remove("name");
            }),
            "name",
        ),
        (
            "another API version",
            with(&|j| j["apiVersion"] = json!("batch/v2")),
            "apiVersion",
        ),
        (
            "volume mount without path",
            with(&|j| {
                j["spec"]["template"]["spec"]["containers"][0]["volumeMounts"][0]
                    .as_object_mut()
                    .unwrap()
                    .remove("mountPath");
            }),
            "mountPath",
        ),
        (
            "claim name as a number",
            with(&|j| {
                j["spec"]["template"]["spec"]["volumes"][0]["persistentVolumeClaim"]["claimName"] =
                    json!(7);
            }),
            "claimName",
        ),
    ];
    for (what, broken, word) in &schema_cases {
        match schema_subset::validate(&schema, broken, "job") {
            Ok(()) => panic!("{what}: the schema accepted it"),
            Err(e) => assert!(
                e.contains(word),
                "{what}: the error does not name `{word}`: {e}"
            ),
        }
    }
    let indexed_cases: Vec<(&str, Value)> = vec![
        (
            "not Indexed",
            with(&|j| j["spec"]["completionMode"] = json!("NonIndexed")),
        ),
        (
            "shard count differs",
            with(&|j| {
                j["spec"]["completions"] = json!(4);
                j["spec"]["parallelism"] = json!(4);
            }),
        ),
        (
            "more pods than indices",
            with(&|j| j["spec"]["parallelism"] = json!(9)),
        ),
        (
            "restartPolicy Always",
            with(&|j| j["spec"]["template"]["spec"]["restartPolicy"] = json!("Always")),
        ),
        (
            "-j differs from the CPU request",
            with(&|j| {
                j["spec"]["template"]["spec"]["containers"][0]["resources"]["requests"]["cpu"] =
                    json!("4");
            }),
        ),
    ];
    for (what, broken) in &indexed_cases {
        assert!(
            schema_subset::validate(&schema, broken, "job").is_ok(),
            "{what}: valid for the schema"
        );
        assert!(indexed_job_checks(broken).is_err(), "{what}: accepted");
    }
}
