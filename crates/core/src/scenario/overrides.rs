//! `--set KEY=VALUE` overrides by dotted path, applied to the parsed TOML table
//! before it is deserialised, so they get exactly the file's validation.

/// Splits `KEY=VALUE`; VALUE is read as a TOML value (`10`, `true`, `"x"`,
/// `[1, 2]`), falling back to a plain string (`discrete`).
pub fn parse_override(text: &str) -> Result<(String, toml::Value), String> {
    let (key, raw) = text
        .split_once('=')
        .ok_or_else(|| format!("--set expects KEY=VALUE, got `{text}`"))?;
    let key = key.trim();
    if key.is_empty() {
        return Err(format!("--set expects KEY=VALUE, got `{text}`"));
    }
    let raw = raw.trim();
    let value = format!("v = {raw}")
        .parse::<toml::Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(raw.to_string()));
    Ok((key.to_string(), value))
}

/// Applies `overrides` in order to `table` (the scenario as written), each as
/// [`apply_override`]; the error names the key.
pub fn apply_overrides(
    table: &mut toml::Table,
    overrides: &[(String, toml::Value)],
) -> Result<(), super::ScenarioError> {
    for (key, value) in overrides {
        apply_override(table, key, value.clone()).map_err(|message| {
            super::ScenarioError::Override {
                key: key.clone(),
                message,
            }
        })?;
    }
    Ok(())
}

/// The value at dotted `key` of `table` (numeric parts index arrays), if
/// there is one.
pub fn dotted_value<'a>(table: &'a toml::Table, key: &str) -> Option<&'a toml::Value> {
    let mut parts = key.split('.');
    let mut at = table.get(parts.next()?)?;
    for p in parts {
        at = match at {
            toml::Value::Table(t) => t.get(p)?,
            toml::Value::Array(a) => a.get(p.parse::<usize>().ok()?)?,
            _ => return None,
        };
    }
    Some(at)
}

/// Sets `key` (dotted; numeric parts index arrays) in `table` to `value`,
/// creating intermediate tables.
pub fn apply_override(
    table: &mut toml::Table,
    key: &str,
    value: toml::Value,
) -> Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(format!("`{key}` is not a dotted key"));
    }
    set_in_table(table, &parts, value, key)
}

fn set_in_table(
    table: &mut toml::Table,
    parts: &[&str],
    value: toml::Value,
    key: &str,
) -> Result<(), String> {
    let (head, rest) = (parts[0], &parts[1..]);
    if rest.is_empty() {
        table.insert(head.to_string(), value);
        return Ok(());
    }
    let entry = table
        .entry(head.to_string())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    set_in_value(entry, rest, value, key)
}

fn set_in_value(
    target: &mut toml::Value,
    parts: &[&str],
    value: toml::Value,
    key: &str,
) -> Result<(), String> {
    match target {
        toml::Value::Table(t) => set_in_table(t, parts, value, key),
        toml::Value::Array(a) => {
            let index: usize = parts[0]
                .parse()
                .map_err(|_| format!("`{}` in `{key}` should be an array index", parts[0]))?;
            let len = a.len();
            let slot = a.get_mut(index).ok_or_else(|| {
                format!("index {index} in `{key}` is out of range (array has {len})")
            })?;
            if parts.len() == 1 {
                *slot = value;
                Ok(())
            } else {
                set_in_value(slot, &parts[1..], value, key)
            }
        }
        _ => Err(format!("`{key}`: `{}` is a value, not a table", parts[0])),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_typed() {
        assert_eq!(
            parse_override("a.b=10").unwrap().1,
            toml::Value::Integer(10)
        );
        assert_eq!(parse_override("a=2.5").unwrap().1, toml::Value::Float(2.5));
        assert_eq!(
            parse_override("k=discrete").unwrap().1,
            toml::Value::String("discrete".into())
        );
        assert!(parse_override("novalue").is_err());
    }

    #[test]
    fn nested_tables_and_arrays() {
        let mut t: toml::Table = "[[irregularity]]\nkind='v_dip'\nx_m=1.0\ndepth_mm=2.0\n"
            .parse()
            .unwrap();
        apply_override(
            &mut t,
            "track.support.modulus_mpa",
            toml::Value::Float(10.0),
        )
        .unwrap();
        apply_override(&mut t, "irregularity.0.depth_mm", toml::Value::Float(1.0)).unwrap();
        assert_eq!(t["track"]["support"]["modulus_mpa"].as_float(), Some(10.0));
        assert_eq!(t["irregularity"][0]["depth_mm"].as_float(), Some(1.0));
        assert!(
            apply_override(&mut t, "irregularity.3.depth_mm", toml::Value::Float(1.0)).is_err()
        );
    }
}
