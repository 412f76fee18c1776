//! Working with the scenario's TOML text: positions of keys for messages,
//! and `--set KEY=VALUE` overrides.

use super::ScenarioError;

/// 1-based line and column of a byte offset.
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

enum Segment<'a> {
    Key(&'a str),
    Index(usize),
}

/// `a.b[2].c` → `a`, `b`, 2, `c`.
fn segments(key: &str) -> Vec<Segment<'_>> {
    let mut out = Vec::new();
    for part in key.split('.') {
        let (name, mut rest) = part.split_once('[').map_or((part, ""), |(n, r)| (n, r));
        if !name.is_empty() {
            out.push(Segment::Key(name));
        }
        while let Some((idx, after)) = rest.split_once(']') {
            if let Ok(i) = idx.parse() {
                out.push(Segment::Index(i));
            }
            rest = after.strip_prefix('[').unwrap_or(after);
        }
    }
    out
}

/// The line where `key` is written in `text`, if it is.
pub(crate) fn line_of_key(text: &str, key: &str) -> Option<usize> {
    let root = toml::de::DeTable::parse(text).ok()?;
    let segs = segments(key);
    let Some(Segment::Key(first)) = segs.first() else { return None };
    let (_, mut value) = root.get_ref().iter().find(|(k, _)| k.get_ref() == first)?;
    for seg in &segs[1..] {
        value = match seg {
            Segment::Key(k) => value.get_ref().get(*k)?,
            Segment::Index(i) => value.get_ref().get(*i)?,
        };
    }
    Some(line_col(text, value.span().start).0)
}

/// The line of `key`, or of the nearest enclosing table that is written in
/// the file (for keys that are missing).
pub(crate) fn line_of_key_or_parent(text: &str, key: &str) -> Option<usize> {
    let mut k = key;
    loop {
        if let Some(line) = line_of_key(text, k) {
            return Some(line);
        }
        let cut = k.rfind(['.', '['])?;
        k = &k[..cut];
    }
}

/// The value at `key` in a parsed table, as TOML text.
pub(crate) fn value_at(table: &toml::Table, key: &str) -> Option<String> {
    let segs = segments(key);
    let Some(Segment::Key(first)) = segs.first() else { return None };
    let mut value = table.get(*first)?;
    for seg in &segs[1..] {
        value = match seg {
            Segment::Key(k) => value.get(*k)?,
            Segment::Index(i) => value.get(*i)?,
        };
    }
    match value {
        toml::Value::Table(_) => None,
        v => Some(v.to_string()),
    }
}

/// An override's key as the loader names it: `sensor.0.latency` is
/// `sensor[0].latency`.
fn canonical_key(key: &str) -> String {
    let mut out = String::new();
    for part in key.split('.') {
        if (part.parse::<usize>().is_ok() || part == "*") && !out.is_empty() {
            out.push_str(&format!("[{part}]"));
        } else {
            if !out.is_empty() {
                out.push('.');
            }
            out.push_str(part);
        }
    }
    out
}

/// Whether an issue at `issue_key` concerns the overridden `set_key`
/// (either spelling of an array entry).
pub(crate) fn same_or_inside(issue_key: &str, set_key: &str) -> bool {
    let set_key = &canonical_key(set_key);
    let within = |a: &str, b: &str| a == b || a.starts_with(&format!("{b}.")) || a.starts_with(&format!("{b}["));
    // `sensor[*].latency` (every entry's) concerns `sensor[1].latency`.
    let starred = |key: &str| {
        let mut out = String::with_capacity(key.len());
        let mut rest = key;
        while let Some(open) = rest.find('[') {
            out.push_str(&rest[..open]);
            match rest[open..].find(']') {
                Some(close) if rest[open + 1..open + close].bytes().all(|b| b.is_ascii_digit()) => {
                    out.push_str("[*]");
                    rest = &rest[open + close + 1..];
                }
                _ => {
                    out.push('[');
                    rest = &rest[open + 1..];
                }
            }
        }
        out.push_str(rest);
        out
    };
    let issue = starred(issue_key);
    within(issue_key, set_key) || within(set_key, issue_key) || within(&issue, set_key) || within(set_key, &issue)
}

/// Rewrite serde's messages where they are cryptic.
pub(crate) fn explain_serde(message: &str) -> String {
    // toml's value deserializer appends "in `key`"; the key is reported anyway.
    let message = message.lines().filter(|l| !l.trim_start().starts_with("in `")).collect::<Vec<_>>().join(" ");
    let message = message.trim();
    if message.contains("untagged enum Gain3") {
        "expected a number or an array of 3 numbers".to_string()
    } else if message.contains("untagged enum OneOrMany") {
        "expected a number or an array of numbers".to_string()
    } else if let Some((got, expected)) =
        message.strip_prefix("invalid type: ").and_then(|m| m.split_once(", expected "))
    {
        // `invalid type: string "abc", expected f64`: the value is shown
        // beside the key already; name the kinds in TOML's words.
        let got = match got.split_whitespace().next().unwrap_or(got) {
            "string" => "a string",
            "integer" => "an integer",
            "floating" => "a decimal number",
            "boolean" => "a boolean",
            "sequence" => "an array",
            "map" => "a table",
            other => other,
        };
        format!("expected {}, got {got}", plain_type(expected))
    } else {
        message.to_string()
    }
}

/// A Rust type as serde names it, in TOML's words.
fn plain_type(expected: &str) -> String {
    match expected {
        "f64" | "f32" => "a number".into(),
        "u8" | "u16" | "u32" | "u64" | "usize" => "a whole number >= 0".into(),
        "i8" | "i16" | "i32" | "i64" | "isize" => "a whole number".into(),
        "a sequence" => "an array".into(),
        e if e.starts_with("struct ") || e == "a map" => "a table".into(),
        e => e.into(),
    }
}

/// Apply one `KEY=VALUE` override to the table; returns the key.
pub(crate) fn apply_override(table: &mut toml::Table, arg: &str) -> Result<String, ScenarioError> {
    let bad = |reason: &str| ScenarioError::Override { arg: arg.to_string(), reason: reason.to_string() };
    let (key, raw) = arg.split_once('=').ok_or_else(|| bad("expected KEY=VALUE, e.g. --set sim.dt=0.005"))?;
    let key = key.trim();
    let raw = raw.trim();
    if key.is_empty() {
        return Err(bad("the key is empty"));
    }
    if key.contains('[') || key.contains(']') {
        return Err(bad("array elements cannot be set one by one: set the whole array, e.g. KEY=[1, 2, 3]"));
    }
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(bad("the key has an empty component"));
    }
    let value = match toml::from_str::<toml::Table>(&format!("v = {raw}")) {
        Ok(mut t) => t.remove("v").unwrap_or(toml::Value::String(raw.to_string())),
        // An array, table or quoted string that does not parse is a typo,
        // not a bare word.
        Err(e) if raw.starts_with(['[', '{', '"', '\'']) => {
            return Err(bad(&format!("the value is not valid TOML: {}", e.message().trim())));
        }
        Err(_) => toml::Value::String(raw.to_string()),
    };
    let (last, parents) = parts.split_last().ok_or_else(|| bad("the key is empty"))?;
    if let Some(star) = parents.iter().position(|p| *p == "*") {
        return apply_to_every_entry(table, arg, &parts, star, raw);
    }
    if *last == "*" {
        return Err(bad("set a key inside an array's entry, e.g. sensor.0.latency=0.05"));
    }
    if let Ok(index) = last.parse::<usize>() {
        // `KEY.N`: entry N of the array of values at KEY.
        let Some((array, path)) = parents.split_last() else {
            return Err(bad("the key is a number: name the array, e.g. sensor.0.position.2=3.0"));
        };
        let (cursor, mut canonical) = walk(table, path, &bad)?;
        if !canonical.is_empty() {
            canonical.push('.');
        }
        canonical.push_str(array);
        return match cursor.get_mut(*array) {
            Some(toml::Value::Array(a)) if a.iter().all(|v| !v.is_table()) => {
                let len = a.len();
                let Some(element) = a.get_mut(index) else {
                    return Err(bad(&format!("{canonical} has {len} entries (0 to {})", len.saturating_sub(1))));
                };
                *element = value;
                Ok(format!("{canonical}[{index}]"))
            }
            Some(toml::Value::Array(_)) => Err(bad("set a key inside an array's entry, e.g. sensor.0.latency=0.05")),
            Some(_) => Err(bad(&format!("{canonical} is not an array"))),
            None => Err(bad(&format!(
                "{canonical} is not in the scenario: set the whole array, e.g. {canonical}=[1, 2, 3]"
            ))),
        };
    }
    let (cursor, mut canonical) = walk(table, parents, &bad)?;
    cursor.insert(last.to_string(), value);
    if !canonical.is_empty() {
        canonical.push('.');
    }
    canonical.push_str(last);
    Ok(canonical)
}

/// The table at `parents` (created where missing; `NAME.i` is entry i of
/// an array of tables) and its key as the loader names it:
/// `sensor.0` is `sensor[0]`.
fn walk<'t>(
    table: &'t mut toml::Table,
    parents: &[&str],
    bad: &dyn Fn(&str) -> ScenarioError,
) -> Result<(&'t mut toml::Table, String), ScenarioError> {
    let mut canonical = String::new();
    let mut cursor = table;
    let mut i = 0;
    while i < parents.len() {
        let p = parents[i];
        if !canonical.is_empty() {
            canonical.push('.');
        }
        canonical.push_str(p);
        let entry = cursor.entry(p.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        let index = parents.get(i + 1).and_then(|n| n.parse::<usize>().ok());
        cursor = match (entry, index) {
            (toml::Value::Table(t), _) => {
                i += 1;
                t
            }
            // An array of tables, entry `index`: `sensor.0.latency`.
            (toml::Value::Array(a), Some(index)) => {
                let len = a.len();
                let Some(element) = a.get_mut(index) else {
                    return Err(bad(&format!("{canonical} has {len} entries (0 to {})", len.saturating_sub(1))));
                };
                canonical.push_str(&format!("[{index}]"));
                i += 2;
                match element {
                    toml::Value::Table(t) => t,
                    _ => return Err(bad(&format!("{canonical} is not a table"))),
                }
            }
            _ => return Err(bad(&format!("{canonical} is not a table"))),
        };
    }
    Ok((cursor, canonical))
}

/// `KEY.*.REST=VALUE`: `KEY.i.REST=VALUE` for every entry i of the array
/// of tables at `KEY` (e.g. `sensor.*.latency=0.1`, every sensor's).
fn apply_to_every_entry(
    table: &mut toml::Table,
    arg: &str,
    parts: &[&str],
    star: usize,
    raw: &str,
) -> Result<String, ScenarioError> {
    let bad = |reason: String| ScenarioError::Override { arg: arg.to_string(), reason };
    let (prefix, rest) = (parts[..star].join("."), parts[star + 1..].join("."));
    if star == 0 || rest.split('.').any(|p| p == "*") {
        return Err(bad("`*` stands for every entry of one array, e.g. sensor.*.latency=0.1".into()));
    }
    let mut cursor = Some(&*table);
    let mut found = None;
    for (k, p) in parts[..star].iter().enumerate() {
        let value = cursor.and_then(|t| t.get(*p));
        if k + 1 == star {
            found = value;
        } else {
            cursor = value.and_then(toml::Value::as_table);
        }
    }
    let len = match found {
        Some(toml::Value::Array(a)) if !a.is_empty() => a.len(),
        Some(toml::Value::Array(_)) | None => return Err(bad(format!("{prefix} has no entries"))),
        Some(_) => return Err(bad(format!("{prefix} is not an array of tables"))),
    };
    for i in 0..len {
        apply_override(table, &format!("{prefix}.{i}.{rest}={raw}"))?;
    }
    Ok(canonical_key(&format!("{prefix}.*.{rest}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_of_nested_keys() {
        let text = "[sim]\ndt = 0.001\n\n[human]\nwaypoints = [\n  { at = [1, 2], speed = 0.3 },\n  { at = [3, 4], speed = -1 },\n]\n";
        assert_eq!(line_of_key(text, "sim.dt"), Some(2));
        assert_eq!(line_of_key(text, "human.waypoints[1].speed"), Some(7));
        assert_eq!(line_of_key(text, "sim.duration"), None);
    }

    #[test]
    fn overrides_parse_toml_or_strings() {
        let mut t = toml::Table::new();
        apply_override(&mut t, "sim.dt=0.005").unwrap();
        apply_override(&mut t, "controller.geometry=exact").unwrap();
        apply_override(&mut t, "controller.kp=[1, 2, 3]").unwrap();
        assert_eq!(t["sim"]["dt"].as_float(), Some(0.005));
        assert_eq!(t["controller"]["geometry"].as_str(), Some("exact"));
        assert_eq!(t["controller"]["kp"].as_array().map(Vec::len), Some(3));
        assert!(apply_override(&mut t, "sim.dt").is_err());
        assert!(apply_override(&mut t, "sim.dt.x=1").is_err());
    }

    #[test]
    fn an_index_sets_one_entry_of_an_array_of_values() {
        let mut t: toml::Table = toml::from_str("[[sensor]]\nposition = [1.0, 2.0, 3.0]\n").unwrap();
        assert_eq!(apply_override(&mut t, "sensor.0.position.2=2.5").unwrap(), "sensor[0].position[2]");
        assert_eq!(t["sensor"][0]["position"].as_array().unwrap()[2].as_float(), Some(2.5));
        assert_eq!(apply_override(&mut t, "sensor.*.position.0=0.5").unwrap(), "sensor[*].position[0]");
        assert_eq!(t["sensor"][0]["position"].as_array().unwrap()[0].as_float(), Some(0.5));
        let err = |t: &mut toml::Table, arg: &str| apply_override(t, arg).unwrap_err().to_string();
        assert!(err(&mut t, "sensor.0.position.3=1").ends_with("sensor[0].position has 3 entries (0 to 2)"));
        assert!(
            err(&mut t, "sensor.0.look_at.0=1")
                .contains("sensor[0].look_at is not in the scenario: set the whole array")
        );
        assert!(err(&mut t, "sensor.0=1").contains("set a key inside an array's entry"));
        assert!(same_or_inside("sensor[0].position", "sensor.0.position.2"));
    }

    #[test]
    fn a_star_sets_every_entry() {
        let mut t: toml::Table = toml::from_str("[[sensor]]\nrate = 30\n[[sensor]]\nrate = 15\n").unwrap();
        assert_eq!(apply_override(&mut t, "sensor.*.latency=0.1").unwrap(), "sensor[*].latency");
        let entries = t["sensor"].as_array().unwrap();
        assert!(entries.iter().all(|e| e["latency"].as_float() == Some(0.1)));
        let err = |t: &mut toml::Table, arg: &str| apply_override(t, arg).unwrap_err().to_string();
        assert!(err(&mut toml::Table::new(), "sensor.*.latency=0.1").ends_with("sensor has no entries"));
        assert!(err(&mut t, "sensor.*=1").contains("set a key inside an array's entry"));
        assert!(err(&mut t, "*.rate=1").contains("`*` stands for every entry of one array"));
        assert!(same_or_inside("sensor[1].latency", "sensor.*.latency"));
        assert!(!same_or_inside("sensor[1].rate", "sensor.*.latency"));
    }

    #[test]
    fn an_entry_s_key_is_inside_its_override_either_way() {
        assert!(same_or_inside("sensor[0].latency", "sensor.0.latency"));
        assert!(same_or_inside("sensor[0].latency", "sensor"));
        assert!(!same_or_inside("sensor[1].latency", "sensor.0.latency"));
        assert_eq!(canonical_key("a.0.b.12"), "a[0].b[12]");
    }

    #[test]
    fn overrides_reach_into_arrays_of_tables() {
        let mut t: toml::Table = toml::from_str("[[sensor]]\nrate = 30\n[[sensor]]\nrate = 15\n").unwrap();
        assert_eq!(apply_override(&mut t, "sensor.1.latency=0.05").unwrap(), "sensor[1].latency");
        assert_eq!(t["sensor"][1]["latency"].as_float(), Some(0.05));
        assert_eq!(t["sensor"][0].get("latency"), None);
        let e = apply_override(&mut t, "sensor.2.rate=1").unwrap_err().to_string();
        assert_eq!(e, "--set sensor.2.rate=1: sensor has 2 entries (0 to 1)");
        let e = apply_override(&mut t, "sensor.1=1").unwrap_err().to_string();
        assert!(e.contains("set a key inside an array's entry"), "{e}");
        assert!(apply_override(&mut t, "sensor.x.rate=1").is_err(), "an array is not a table");
    }
}
