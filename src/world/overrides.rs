//! `--set key.path=value`: overrides applied to the world's TOML before it is parsed.

use super::WorldError;
use std::path::Path;

/// Parses `value` as a TOML value, or as a string when it is not one (`scheme=none`).
fn override_value(value: &str) -> toml::Value {
    toml::from_str::<toml::Table>(&format!("v = {value}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(value.to_string()))
}

/// Applies `key.path=value` overrides to the TOML text (a number indexes an array of
/// tables: `obstacle.0.radius`); the result is re-serialized.
pub(super) fn apply_overrides(
    file: &Path,
    text: &str,
    sets: &[String],
) -> Result<String, WorldError> {
    let table: toml::Table = toml::from_str(text)
        .map_err(|e| WorldError::at(file, text, e.span(), e.message().to_string()))?;
    let mut root = toml::Value::Table(table);
    for set in sets {
        let Some((key, value)) = set.split_once('=') else {
            return Err(WorldError::at(
                file,
                text,
                None,
                format!("--set '{set}': expected key=value, e.g. controller.scheme=none"),
            ));
        };
        let parts: Vec<&str> = key.trim().split('.').collect();
        let fail = |msg: String| WorldError::at(file, text, None, format!("--set '{set}': {msg}"));
        let mut at = &mut root;
        for (k, part) in parts.iter().enumerate() {
            let last = k + 1 == parts.len();
            at = match at {
                toml::Value::Table(t) => {
                    if last {
                        t.insert(part.to_string(), override_value(value.trim()));
                        break;
                    }
                    let next = parts[k + 1];
                    if !t.contains_key(*part) && next.parse::<usize>().is_ok() {
                        return Err(fail(format!(
                            "'{next}' is not an index of '{part}': the world has no '{part}' entries (--set changes the entries a file has; add a [[{part}]] table to the file for a new one)"
                        )));
                    }
                    t.entry(part.to_string())
                        .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                }
                toml::Value::Array(items) => {
                    let len = items.len();
                    let i = part
                        .parse::<usize>()
                        .ok()
                        .filter(|&i| i < len)
                        .ok_or_else(|| {
                            fail(format!(
                                "'{part}' is not an index of '{}' (it has {len} entries: 0 to {})",
                                parts[k - 1],
                                len.saturating_sub(1)
                            ))
                        })?;
                    if last {
                        items[i] = override_value(value.trim());
                        break;
                    }
                    &mut items[i]
                }
                _ => return Err(fail(format!("'{}' is not a table", parts[k - 1]))),
            };
        }
    }
    let toml::Value::Table(table) = root else {
        unreachable!("the root stays a table")
    };
    Ok(toml::to_string(&table).expect("a parsed table serializes"))
}

/// The byte range of the value at `path` (table keys, array indexes) in TOML `text`.
fn value_span(text: &str, path: &[&str]) -> Option<std::ops::Range<usize>> {
    use toml::de::{DeTable, DeValue};
    let root = DeTable::parse(text).ok()?;
    let mut table: &DeTable = root.get_ref();
    let mut value: Option<&toml::Spanned<DeValue>> = None;
    for part in path {
        let next = match value.map(|v| v.get_ref()) {
            None => table
                .iter()
                .find(|(k, _)| k.get_ref() == part)
                .map(|(_, v)| v),
            Some(DeValue::Table(t)) => t.iter().find(|(k, _)| k.get_ref() == part).map(|(_, v)| v),
            Some(DeValue::Array(a)) => part.parse::<usize>().ok().and_then(|i| a.get(i)),
            Some(_) => None,
        }?;
        if let DeValue::Table(t) = next.get_ref() {
            table = t;
        }
        value = Some(next);
    }
    value.map(|v| v.span())
}

/// An error found after `sets` were applied, told against the `--set` argument whose
/// value it points into (its key and the argument, not a place in rewritten text); any
/// other error as it is.
pub(super) fn blame(text: &str, sets: &[String], e: WorldError) -> WorldError {
    let Some(span) = e.span else {
        return e;
    };
    let (start, end) = (span.offset(), span.offset() + span.len());
    for set in sets {
        let Some((key, value)) = set.split_once('=') else {
            continue;
        };
        let path: Vec<&str> = key.trim().split('.').collect();
        if let Some(r) = value_span(text, &path)
            && r.start <= start
            && end <= r.end
        {
            let at = key.len() + 1 + (value.len() - value.trim_start().len());
            let shown = value.trim();
            return WorldError {
                location: format!("--set '{set}'"),
                message: format!("{}: {}", key.trim(), e.message),
                source_code: miette::NamedSource::new("--set", set.clone()),
                span: Some(miette::SourceSpan::from(at..at + shown.len())),
            };
        }
    }
    e
}
