//! `--vary KEY=V1,V2,...`: the variants of a sweep, the cross product of every varied
//! key's values, each a list of `--set` overrides and a folder name built from them.

/// The most variants one sweep may have.
pub const MAX_VARIANTS: usize = 1000;

/// One variant of a sweep.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Variant {
    /// Folder name under the sweep's directory, e.g. `scheme-sign_activation-step`.
    pub name: String,
    /// The `--set KEY=VALUE` overrides that make it.
    pub sets: Vec<String>,
}

/// Splits `V1,V2,...` at commas outside brackets and quotes (so `[0, 1, 2]` is one value).
fn split_values(s: &str) -> Vec<String> {
    let (mut out, mut cur, mut depth, mut quoted) = (Vec::new(), String::new(), 0i32, false);
    for c in s.chars() {
        match c {
            '"' => quoted = !quoted,
            '[' | '{' if !quoted => depth += 1,
            ']' | '}' if !quoted => depth -= 1,
            ',' if depth == 0 && !quoted => {
                out.push(std::mem::take(&mut cur).trim().to_string());
                continue;
            }
            _ => {}
        }
        cur.push(c);
    }
    out.push(cur.trim().to_string());
    out
}

/// A value as a folder-name part: letters, digits, '.', '-' kept, anything else '_'.
fn plain(v: &str) -> String {
    v.trim_matches('"')
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '-') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The variants of `vary` (each `KEY=V1,V2,...`), in order: the first key varies slowest.
/// No `--vary`: one variant named `base` with no overrides.
pub fn variants(vary: &[String]) -> Result<Vec<Variant>, String> {
    let mut out = vec![Variant {
        name: String::new(),
        sets: Vec::new(),
    }];
    let mut keys = Vec::new();
    // The size of the cross product, checked before it is built.
    vary.iter()
        .map(|v| {
            v.split_once('=')
                .map_or(1, |(_, vals)| split_values(vals).len())
        })
        .try_fold(1usize, |acc, n| {
            acc.checked_mul(n).filter(|&p| p <= MAX_VARIANTS)
        })
        .ok_or_else(|| {
            format!("--vary: more than {MAX_VARIANTS} variants; expected at most {MAX_VARIANTS}")
        })?;
    for v in vary {
        let (key, values) = v
            .split_once('=')
            .filter(|(k, vals)| !k.trim().is_empty() && !vals.trim().is_empty())
            .ok_or_else(|| {
                format!(
                    "--vary '{v}': expected KEY=V1,V2,... e.g. controller.scheme=inequality,sign"
                )
            })?;
        let key = key.trim();
        if keys.contains(&key) {
            return Err(format!("--vary '{v}': {key} is varied twice"));
        }
        keys.push(key);
        let values = split_values(values);
        if let Some(empty) = values.iter().position(|x| x.is_empty()) {
            return Err(format!("--vary '{v}': value {} is empty", empty + 1));
        }
        let short = key.rsplit('.').next().unwrap_or(key);
        out = out
            .into_iter()
            .flat_map(|base| {
                values.iter().map(move |val| {
                    let mut sets = base.sets.clone();
                    sets.push(format!("{key}={val}"));
                    let part = format!("{short}-{}", plain(val));
                    let name = if base.name.is_empty() {
                        part
                    } else {
                        format!("{}_{part}", base.name)
                    };
                    Variant { name, sets }
                })
            })
            .collect();
    }
    if vary.is_empty() {
        out[0].name = "base".into();
    }
    let mut names: Vec<&str> = out.iter().map(|v| v.name.as_str()).collect();
    names.sort_unstable();
    if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
        return Err(format!(
            "--vary: two variants would share the folder '{}'; use values that differ in letters or digits",
            w[0]
        ));
    }
    Ok(out)
}
