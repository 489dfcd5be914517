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
