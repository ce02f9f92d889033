//! The seeds of a sample: every integer key named `seed` in the base
//! scenario (a random profile's, a random field's, a defect population's,
//! at any depth) is set anew in each sample, from the study seed, the
//! sample's index and the key itself, so each sample draws its own random
//! track and every seed is in the manifest to rerun it.

use railvti_core::random::stream_seed;

/// The dotted keys of every integer named `seed` in `table`, at any depth
/// (tables, arrays of tables by index), in the table's order.
pub fn seed_keys(table: &toml::Table) -> Vec<String> {
    let mut out = Vec::new();
    walk_table(table, "", &mut out);
    out
}

fn walk_table(table: &toml::Table, prefix: &str, out: &mut Vec<String>) {
    for (name, value) in table {
        let key = if prefix.is_empty() {
            name.clone()
        } else {
            format!("{prefix}.{name}")
        };
        if name == "seed" && value.is_integer() {
            out.push(key);
        } else {
            walk_value(value, &key, out);
        }
    }
}

fn walk_value(value: &toml::Value, key: &str, out: &mut Vec<String>) {
    match value {
        toml::Value::Table(t) => walk_table(t, key, out),
        toml::Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                walk_value(v, &format!("{key}.{i}"), out);
            }
        }
        _ => {}
    }
}

/// The stream of sample `index` of a study seeded `study_seed`: the seed
/// its random draws and its seeds come from.
pub(super) fn sample_stream(study_seed: u64, index: usize) -> u64 {
    stream_seed(study_seed, index as u64)
}

/// The seed of `key` in sample `index`:
/// `stream_seed(stream_seed(study_seed, index), fnv1a64(key)) >> 11`, 53
/// bits, so it is exact also where a manifest column is read as float64.
/// The key's own text picks the stream, so adding, removing or reordering
/// other seed keys leaves this one's seeds as they are.
pub fn sample_seed(study_seed: u64, index: usize, key: &str) -> i64 {
    let stream = super::super::plan::fnv1a(key);
    (stream_seed(sample_stream(study_seed, index), stream) >> 11) as i64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_are_found_at_any_depth_and_only_integers_named_seed() {
        let t: toml::Table = r#"
            seed = 1
            [track.support]
            seeds = 3
            [[track.support.random_fields]]
            property = "pad_stiffness"
            seed = 7
            [[track.support.random_fields]]
            property = "ballast_stiffness"
            [[track.defects.hanging_sleepers]]
            seed = 2
            [[track.defects.hanging_sleepers]]
            seed = 9
            [[irregularity]]
            kind = "random"
            seed = 4
            [[irregularity]]
            kind = "v_dip"
            [other]
            seed = "not a number"
            nested = [[1, 2], [{ seed = 5 }]]
        "#
        .parse()
        .unwrap();
        let mut keys = seed_keys(&t);
        keys.sort();
        assert_eq!(
            keys,
            [
                "irregularity.0.seed",
                "other.nested.1.0.seed",
                "seed",
                "track.defects.hanging_sleepers.0.seed",
                "track.defects.hanging_sleepers.1.seed",
                "track.support.random_fields.0.seed",
            ]
        );
    }

    #[test]
    fn each_sample_and_each_key_has_its_own_seed() {
        let mut seen = std::collections::BTreeSet::new();
        for i in 0..1000 {
            for key in ["irregularity.0.seed", "irregularity.1.seed"] {
                let s = sample_seed(1, i, key);
                assert!((0..1i64 << 53).contains(&s));
                assert!(seen.insert(s), "sample {i}, {key}: seed {s} twice");
            }
        }
        assert_eq!(sample_seed(1, 5, "a.seed"), sample_seed(1, 5, "a.seed"));
        assert_ne!(sample_seed(1, 5, "a.seed"), sample_seed(2, 5, "a.seed"));
    }
}
