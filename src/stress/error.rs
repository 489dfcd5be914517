//! Why a sweep, a resume or a merge is refused: data for the caller to render, each
//! naming the file or folder, what was found and what was expected.

use crate::run::LockError;
use std::path::PathBuf;

/// A refused sweep, resume or merge.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A file or folder could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What failed.
        source: std::io::Error,
    },
    /// The folder is held by another process.
    #[error(transparent)]
    Locked(#[from] LockError),
    /// No sweep.json could be read.
    #[error("{}: cannot tell which sweep wrote it (no readable sweep.json: {why})", dir.display())]
    NoIdentity {
        /// The folder.
        dir: PathBuf,
        /// Why.
        why: String,
    },
    /// sweep.json is not a sweep description.
    #[error("{}: not a sweep description ({why})", path.display())]
    BadIdentity {
        /// sweep.json.
        path: PathBuf,
        /// Where and why.
        why: String,
    },
    /// A new sweep into a folder that already has runs.
    #[error("{} exists; pass --resume to continue that sweep, or choose another --out", runs.display())]
    AlreadyRun {
        /// Its runs.jsonl.
        runs: PathBuf,
    },
    /// A resume into another sweep's folder.
    #[error(
        "{} was written by another sweep (its {field} differs: {before} vs {now}); resume with the same world, --set, --vary, --runs and --shard and the same build, or choose another --out",
        path.display()
    )]
    OtherSweep {
        /// sweep.json.
        path: PathBuf,
        /// The first field that differs.
        field: &'static str,
        /// Its value there (JSON).
        before: String,
        /// Its value in this sweep (JSON).
        now: String,
    },
    /// A `--vary` sweep into a folder that holds another (or without --resume).
    #[error(
        "{} holds another sweep ({before}); expected {now}. Pass --resume to continue the same sweep, or choose another --out",
        path.display()
    )]
    OtherTop {
        /// sweep.json.
        path: PathBuf,
        /// What it holds.
        before: String,
        /// This sweep.
        now: String,
    },
    /// `stress-report` without folders.
    #[error("no sweep folders given; expected at least one")]
    NoFolders,
    /// Folders of two different sweeps.
    #[error(
        "{} and {} are different sweeps (their {field} differs: {a} vs {b}); expected shards of one sweep — same world, --set and --vary values and the same build",
        first.display(), other.display()
    )]
    DifferentSweeps {
        /// The first folder.
        first: PathBuf,
        /// The other.
        other: PathBuf,
        /// The first field that differs.
        field: &'static str,
        /// Its value in the first (JSON).
        a: String,
        /// In the other.
        b: String,
    },
    /// A sweep.json with too many shards.
    #[error(
        "a sweep.json among the folders gives a shard count of {count}; expected at most {}",
        super::MAX_SHARDS
    )]
    ShardCount {
        /// The count.
        count: u64,
    },
    /// Shards of two counts.
    #[error(
        "shards {index}/{count} and ?/{other} of one sweep cannot be merged; expected one --shard count"
    )]
    ShardCounts {
        /// K.
        index: u64,
        /// M.
        count: u64,
        /// The other folders' M.
        other: u64,
    },
    /// One shard's folder twice.
    #[error("shard {index}/{count} is given twice; pass each shard's folder once")]
    ShardTwice {
        /// K.
        index: u64,
        /// M.
        count: u64,
    },
    /// A folder without runs.jsonl.
    #[error("{}: no runs.jsonl; expected a stress output directory", dir.display())]
    NoRuns {
        /// The folder.
        dir: PathBuf,
    },
    /// One seed in two worlds' folders.
    #[error(
        "seed {seed} is in both {} and {}; --combine-worlds needs worlds that draw distinct seeds (give each its own stress.seed range)",
        first.display(), second.display()
    )]
    SeedInBoth {
        /// The seed.
        seed: u64,
        /// One folder.
        first: PathBuf,
        /// The other.
        second: PathBuf,
    },
    /// A record of a seed the folder's sweep does not plan.
    #[error(
        "{}: seed {seed} is not one of this sweep's ({plan}, as its sweep.json says); expected only the sweep's own records — this runs.jsonl holds another sweep's",
        runs.display()
    )]
    ForeignSeed {
        /// The seed.
        seed: u64,
        /// The runs.jsonl.
        runs: PathBuf,
        /// The sweep's seeds.
        plan: String,
    },
    /// `stress-report --out` naming one of its inputs.
    #[error(
        "--out {}: that is one of the folders being merged (its summary.json would be overwritten); expected another folder, e.g. the default `merged`",
        out.display()
    )]
    OutIsInput {
        /// The folder.
        out: PathBuf,
    },
}
