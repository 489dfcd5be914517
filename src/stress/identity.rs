//! What a sweep is, as DIR/sweep.json records it: a resumed sweep, and the shards a
//! report merges, must be the same one — the world (its path, and its text after
//! `--set`), the overrides, the seeds (`--runs`, the first seed), the code — and each
//! shard says which it is.

use super::{CODE_VERSION, SeedPlan, Shard, SweepError};
use crate::run::fnv1a64;
use crate::world::World;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The fields of sweep.json that shards of one sweep share (the shard differs).
pub const SWEEP_FIELDS: [&str; 7] = [
    "world",
    "sets",
    "vary",
    "controllers",
    "runs",
    "code",
    "world_text",
];

/// DIR/sweep.json. Its fields are in sorted order, as sweep.json has always been
/// written.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SweepIdentity {
    /// The crate version and commit that ran it ([`CODE_VERSION`]).
    pub code: String,
    /// `--runs`: seeds before sharding.
    pub runs: u64,
    /// The first seed (`stress.seed` after `--set`); absent in folders written before
    /// sweep.json named it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// The user's controllers in the loop instead of the built-in one, by name (the
    /// Python package's `stress(controllers=…)`): all of them in a sweep's top folder,
    /// the one in its variant's folder; empty (and absent from sweep.json) for the
    /// built-in controller.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub controllers: Vec<String>,
    /// The `--set` overrides (with a variant's own, in a variant's folder).
    pub sets: Vec<String>,
    /// Which seeds this folder holds.
    pub shard: Shard,
    /// The `--vary` options (in a `--vary` sweep's top folder; empty elsewhere).
    pub vary: Vec<String>,
    /// The world file, made absolute.
    pub world: PathBuf,
    /// FNV-1a of the world's text after `--set` ([`fingerprint`]).
    pub world_text: String,
}

/// FNV-1a of a text, 16 hex digits: a stable fingerprint of the world a sweep ran.
pub fn fingerprint(text: &str) -> String {
    format!("{:016x}", fnv1a64(text.as_bytes()))
}

/// One field of two identities that differs: its name and both values as JSON.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Difference {
    /// The field.
    pub field: &'static str,
    /// Its value in the first (JSON).
    pub first: String,
    /// Its value in the second (JSON).
    pub second: String,
}

impl SweepIdentity {
    /// The identity of a sweep of `world` (loaded from `file` with `sets`) under `plan`,
    /// the whole sweep `vary` (top folder) or none.
    pub fn new(
        world: &World,
        file: &Path,
        sets: &[String],
        vary: &[String],
        plan: &SeedPlan,
    ) -> Self {
        SweepIdentity {
            world: std::fs::canonicalize(file).unwrap_or_else(|_| file.to_path_buf()),
            world_text: fingerprint(&world.source),
            sets: sets.to_vec(),
            vary: vary.to_vec(),
            controllers: Vec::new(),
            runs: plan.runs,
            seed: Some(plan.first),
            shard: plan.shard.into(),
            code: CODE_VERSION.to_string(),
        }
    }

    /// The same sweep with the user's `controllers` in the loop (by name).
    pub fn with_controllers(mut self, controllers: Vec<String>) -> Self {
        self.controllers = controllers;
        self
    }

    /// The seeds this folder may hold, when sweep.json names its first seed.
    pub fn plan(&self) -> Option<SeedPlan> {
        Some(SeedPlan {
            first: self.seed?,
            runs: self.runs,
            shard: self.shard.into(),
        })
    }

    /// The first of `fields` in which `self` and `other` differ.
    pub fn differing(&self, other: &SweepIdentity, fields: &[&'static str]) -> Option<Difference> {
        let (a, b) = (self.to_json(), other.to_json());
        fields
            .iter()
            .find(|k| a.get(**k) != b.get(**k))
            .map(|&field| Difference {
                field,
                first: a.get(field).unwrap_or(&serde_json::Value::Null).to_string(),
                second: b.get(field).unwrap_or(&serde_json::Value::Null).to_string(),
            })
    }

    fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(self).expect("an identity serializes")
    }

    /// As written to sweep.json: one line of JSON.
    pub fn to_line(&self) -> String {
        self.to_json().to_string()
    }

    /// DIR/sweep.json.
    pub fn read(dir: &Path) -> Result<SweepIdentity, SweepError> {
        let path = dir.join("sweep.json");
        let text =
            crate::input::read_text(&path, crate::input::MAX_SUMMARY_BYTES).map_err(|e| {
                SweepError::NoIdentity {
                    dir: dir.to_path_buf(),
                    why: e.to_string(),
                }
            })?;
        serde_json::from_str(&text).map_err(|e| SweepError::BadIdentity {
            path,
            why: format!("{}:{}: {e}", e.line(), e.column()),
        })
    }

    /// Writes DIR/sweep.json (whole or not at all).
    pub fn write(&self, dir: &Path) -> Result<(), SweepError> {
        let path = dir.join("sweep.json");
        crate::run::write_atomic(&path, self.to_line() + "\n")
            .map_err(|source| SweepError::Io { path, source })
    }
}
