//! Which shard of a sweep this process runs: `--shard K/M` parsed ([`Shard`]'s
//! `FromStr`), or `--shard auto` from a cluster scheduler's environment — Slurm job
//! arrays, or Kubernetes Indexed Jobs with the count given separately.

use serde::{Deserialize, Serialize};
use std::str::FromStr;

/// The variable that gives the shard count to a Kubernetes Indexed Job (its
/// `.spec.completions`), when `--shard-count` is not passed.
pub const SHARD_COUNT_VAR: &str = "CLEARANCE_SHARD_COUNT";

/// Most shards a sweep may be split into (`--shard K/M`, a scheduler's count): a
/// Kubernetes Indexed Job's own limit on completions; `stress-report` keeps one counter
/// per shard.
pub const MAX_SHARDS: u64 = 100_000;

/// Shard `index` of `count`: the seeds ≡ index mod count. Written `K/M`; in sweep.json
/// as `[K, M]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(from = "(u64, u64)", into = "(u64, u64)")]
pub struct Shard {
    /// K, 0 ≤ K < M.
    pub index: u64,
    /// M, 1 ≤ M ≤ [`MAX_SHARDS`].
    pub count: u64,
}

impl From<(u64, u64)> for Shard {
    fn from((index, count): (u64, u64)) -> Self {
        Shard { index, count }
    }
}

impl From<Shard> for (u64, u64) {
    fn from(s: Shard) -> Self {
        (s.index, s.count)
    }
}

impl Shard {
    /// The whole sweep: shard 0 of 1.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Shard `index` of `count`, refused unless 0 ≤ index < count ≤ [`MAX_SHARDS`].
    pub fn new(index: u64, count: u64) -> Result<Self, ShardError> {
        if count == 0 || index >= count {
            return Err(ShardError::Syntax {
                given: format!("{index}/{count}"),
            });
        }
        if count > MAX_SHARDS {
            return Err(ShardError::TooMany { index, count });
        }
        Ok(Shard { index, count })
    }

    /// Whether `seed` is one of this shard's.
    pub fn holds(&self, seed: u64) -> bool {
        seed % self.count == self.index
    }

    /// From the environment `get`: Slurm's `SLURM_ARRAY_TASK_ID` and
    /// `SLURM_ARRAY_TASK_COUNT` (the index counted from `SLURM_ARRAY_TASK_MIN`, so
    /// `--array=1-8` works), or Kubernetes' `JOB_COMPLETION_INDEX` with the count from
    /// `count` or [`SHARD_COUNT_VAR`]. Both schedulers' variables set, giving different
    /// shards, is refused naming both.
    pub fn from_env(
        get: impl Fn(&str) -> Option<String>,
        count: Option<u64>,
    ) -> Result<Shard, ShardError> {
        let num = |name: &str| -> Result<Option<u64>, ShardError> {
            get(name)
                .map(|v| {
                    v.trim().parse::<u64>().map_err(|_| ShardError::NotANumber {
                        var: name.to_string(),
                        value: v.clone(),
                    })
                })
                .transpose()
        };
        let check = |k: u64, m: u64, from: &'static str| {
            if m == 0 || k >= m {
                Err(ShardError::OutOfRange {
                    from,
                    index: k,
                    count: m,
                })
            } else if m > MAX_SHARDS {
                Err(ShardError::TooMany { index: k, count: m })
            } else {
                Ok(Shard { index: k, count: m })
            }
        };
        let slurm = match num("SLURM_ARRAY_TASK_ID")? {
            None => None,
            Some(id) => {
                let m = num("SLURM_ARRAY_TASK_COUNT")?.ok_or(ShardError::SlurmWithoutCount)?;
                let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
                let k = id
                    .checked_sub(min)
                    .ok_or(ShardError::BelowMin { id, min })?;
                Some(check(k, m, "Slurm")?)
            }
        };
        let kube = match num("JOB_COMPLETION_INDEX")? {
            None => None,
            Some(k) => {
                let m = match count {
                    Some(m) => Some(m),
                    None => num(SHARD_COUNT_VAR)?,
                };
                Some((k, m))
            }
        };
        match (slurm, kube) {
            (Some(s), Some((k, m))) if k != s.index || m.is_some_and(|m| m != s.count) => {
                Err(ShardError::Contradictory {
                    slurm: s,
                    kube_index: k,
                    kube_count: m,
                })
            }
            (Some(s), _) => Ok(s),
            (None, Some((k, Some(m)))) => check(k, m, "Kubernetes"),
            (None, Some((_, None))) => Err(ShardError::KubernetesWithoutCount),
            (None, None) => Err(ShardError::NoScheduler),
        }
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = ShardError;

    /// `K/M` (spaces allowed around the numbers).
    fn from_str(s: &str) -> Result<Self, ShardError> {
        let syntax = || ShardError::Syntax {
            given: s.to_string(),
        };
        let (k, m) = s.split_once('/').ok_or_else(syntax)?;
        let (k, m) = (
            k.trim().parse::<u64>().map_err(|_| syntax())?,
            m.trim().parse::<u64>().map_err(|_| syntax())?,
        );
        Shard::new(k, m).map_err(|e| match e {
            ShardError::Syntax { .. } => syntax(),
            e => e,
        })
    }
}

/// A shard that cannot be taken.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ShardError {
    /// Not `K/M` with 0 ≤ K < M.
    #[error("--shard '{given}': expected K/M with 0 ≤ K < M, e.g. 0/4, or auto")]
    Syntax {
        /// What was given.
        given: String,
    },
    /// More shards than [`MAX_SHARDS`].
    #[error("shard {index}/{count}: expected a shard count of at most {MAX_SHARDS}")]
    TooMany {
        /// K.
        index: u64,
        /// M.
        count: u64,
    },
    /// A scheduler variable that is not a whole number.
    #[error("{var}='{value}' is not a whole number ≥ 0")]
    NotANumber {
        /// The variable.
        var: String,
        /// Its value.
        value: String,
    },
    /// A scheduler's index outside its count.
    #[error("--shard auto: {from} gives index {index} of {count}; expected 0 ≤ index < count")]
    OutOfRange {
        /// `Slurm` or `Kubernetes`.
        from: &'static str,
        /// The index.
        index: u64,
        /// The count.
        count: u64,
    },
    /// Slurm's task id without its count.
    #[error(
        "--shard auto: SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not (run inside an sbatch --array job)"
    )]
    SlurmWithoutCount,
    /// Slurm's task id below the array's first.
    #[error("--shard auto: SLURM_ARRAY_TASK_ID {id} is below SLURM_ARRAY_TASK_MIN {min}")]
    BelowMin {
        /// SLURM_ARRAY_TASK_ID.
        id: u64,
        /// SLURM_ARRAY_TASK_MIN.
        min: u64,
    },
    /// Kubernetes' index without a count.
    #[error(
        "--shard auto: JOB_COMPLETION_INDEX is set but the count is not; pass --shard-count N or set {SHARD_COUNT_VAR} to the Job's completions"
    )]
    KubernetesWithoutCount,
    /// Neither scheduler's variables.
    #[error(
        "--shard auto: no scheduler found: expected SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT (a Slurm job array) or JOB_COMPLETION_INDEX with --shard-count or {SHARD_COUNT_VAR} (a Kubernetes Indexed Job)"
    )]
    NoScheduler,
    /// Slurm and Kubernetes variables that name different shards.
    #[error(
        "--shard auto: Slurm and Kubernetes disagree: SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT give shard {slurm}, JOB_COMPLETION_INDEX gives index {kube_index}{}; expected one scheduler's variables (unset the other's)",
        kube_count.map_or(String::new(), |m| format!(" of {m}"))
    )]
    Contradictory {
        /// Slurm's shard.
        slurm: Shard,
        /// Kubernetes' index.
        kube_index: u64,
        /// Kubernetes' count, if given.
        kube_count: Option<u64>,
    },
}
