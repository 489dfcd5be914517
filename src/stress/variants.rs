//! `--vary KEY=V1,V2,...`: the variants of a sweep, the cross product of every varied
//! key's values, each a list of `--set` overrides and a folder name built from them;
//! and every variant's world built and checked before the first run.

use crate::world::{World, WorldError};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Keys a sweep sets itself for each seed, which `--vary` cannot vary: the key, and why.
pub const FIXED_KEYS: [(&str, &str); 3] = [
    (
        "stress.seed",
        "it is the sweep's first seed, and variants must run the same seeds to be compared pair by pair; sweep another seed range with --set stress.seed=N",
    ),
    (
        "sim.noise_seed",
        "each run draws its sensing noise from its own seed",
    ),
    ("name", "each run is named after its seed"),
];

/// A `--vary` that cannot make a sweep.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum VaryError {
    /// Too large a cross product.
    #[error("--vary: more than {MAX_VARIANTS} variants; expected at most {MAX_VARIANTS}")]
    TooMany,
    /// Not `KEY=V1,V2,...`.
    #[error("--vary '{given}': expected KEY=V1,V2,... e.g. controller.scheme=inequality,sign")]
    Syntax {
        /// The option.
        given: String,
    },
    /// One key in two `--vary`s.
    #[error("--vary '{given}': {key} is varied twice")]
    KeyTwice {
        /// The option.
        given: String,
        /// The key.
        key: String,
    },
    /// An empty value.
    #[error("--vary '{given}': value {index} is empty")]
    Empty {
        /// The option.
        given: String,
        /// Its place, from 1.
        index: usize,
    },
    /// A key the sweep sets itself.
    #[error(
        "--vary '{given}': {key} cannot be varied: {why}; expected a key of the world the sweep leaves alone, e.g. controller.scheme"
    )]
    Fixed {
        /// The option.
        given: String,
        /// The key.
        key: String,
        /// Why.
        why: &'static str,
    },
    /// One value twice.
    #[error("--vary '{given}': the value {value} is given twice; expected distinct values")]
    ValueTwice {
        /// The option.
        given: String,
        /// The value.
        value: String,
    },
    /// Two variants' folder names collide.
    #[error(
        "--vary: two variants would share the folder '{name}'; use values that differ in letters or digits"
    )]
    SameFolder {
        /// The folder name.
        name: String,
    },
}

/// A variant whose world cannot be swept.
#[derive(Debug, thiserror::Error)]
// Hidden from the docs (not library API): outside its module only the binary
// (src/cli/stress_cmd.rs) uses it.
#[doc(hidden)]
pub enum VariantWorldError {
    /// The world, with the variant's overrides, does not load.
    #[error("{}", error)]
    World {
        /// The variant's folder name (`base` without --vary).
        variant: String,
        /// Its overrides.
        sets: Vec<String>,
        /// Why.
        error: Box<WorldError>,
    },
    /// No `[stress]` table.
    #[error("{}: no [stress] table{}; expected one describing the scenario family (see README)", file.display(), in_variant(variant))]
    NoStress {
        /// The world file.
        file: PathBuf,
        /// The variant (empty without --vary).
        variant: String,
    },
    /// Two variants that make one world.
    #[error(
        "--vary: variants {first} and {second} make the same world (their values resolve to one world text); expected values that differ"
    )]
    SameWorld {
        /// One variant.
        first: String,
        /// The other.
        second: String,
    },
}

fn in_variant(v: &str) -> String {
    match v {
        "" | "base" => String::new(),
        v => format!(" in variant {v}"),
    }
}

/// Builds and checks every variant's world (the base world with `sets`, then the
/// variant's overrides) before anything runs: each must load and have a `[stress]`
/// table, and no two may be the same world.
// Hidden from the docs (not library API): outside its module only the binary
// (src/cli/stress_cmd.rs) uses it.
#[doc(hidden)]
pub fn load_variants(
    file: &Path,
    sets: &[String],
    variants: &[Variant],
) -> Result<Vec<World>, VariantWorldError> {
    let mut worlds = Vec::with_capacity(variants.len());
    let mut seen: HashMap<String, &str> = HashMap::new();
    for v in variants {
        let all: Vec<String> = sets.iter().chain(&v.sets).cloned().collect();
        let w = World::load_with(file, &all).map_err(|e| VariantWorldError::World {
            variant: v.name.clone(),
            sets: v.sets.clone(),
            error: Box::new(e),
        })?;
        if w.stress.is_none() {
            return Err(VariantWorldError::NoStress {
                file: file.to_path_buf(),
                variant: v.name.clone(),
            });
        }
        if let Some(first) = seen.insert(w.source.clone(), &v.name) {
            return Err(VariantWorldError::SameWorld {
                first: first.to_string(),
                second: v.name.clone(),
            });
        }
        worlds.push(w);
    }
    Ok(worlds)
}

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
pub fn variants(vary: &[String]) -> Result<Vec<Variant>, VaryError> {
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
        .ok_or(VaryError::TooMany)?;
    for v in vary {
        let (key, values) = v
            .split_once('=')
            .filter(|(k, vals)| !k.trim().is_empty() && !vals.trim().is_empty())
            .ok_or_else(|| VaryError::Syntax { given: v.clone() })?;
        let key = key.trim();
        if keys.contains(&key) {
            return Err(VaryError::KeyTwice {
                given: v.clone(),
                key: key.to_string(),
            });
        }
        if let Some((_, why)) = FIXED_KEYS.iter().find(|(k, _)| *k == key) {
            return Err(VaryError::Fixed {
                given: v.clone(),
                key: key.to_string(),
                why,
            });
        }
        keys.push(key);
        let values = split_values(values);
        if let Some(empty) = values.iter().position(|x| x.is_empty()) {
            return Err(VaryError::Empty {
                given: v.clone(),
                index: empty + 1,
            });
        }
        if let Some(twice) = values
            .iter()
            .enumerate()
            .find(|(i, x)| values[..*i].contains(x))
        {
            return Err(VaryError::ValueTwice {
                given: v.clone(),
                value: twice.1.clone(),
            });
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
        return Err(VaryError::SameFolder {
            name: w[0].to_string(),
        });
    }
    Ok(out)
}
