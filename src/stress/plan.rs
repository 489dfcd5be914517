//! Which seeds a sweep covers, and the limits on a sweep's size.

use super::{MAX_SHARDS, Shard};

/// Which seeds a sweep covers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SeedPlan {
    /// First seed.
    pub first: u64,
    /// Number of seeds before sharding.
    pub runs: u64,
    /// Only seeds ≡ `shard.0` mod `shard.1`.
    pub shard: (u64, u64),
}

/// Most runs one sweep may plan (before sharding): a bound on its time and on the size
/// of runs.jsonl.
pub const MAX_RUNS: u64 = 10_000_000;

/// Most parallel runs (`--jobs`): each is a thread holding its own world.
// Hidden from the docs (not library API): outside its module only the binary
// (src/cli/stress_cmd.rs) uses it.
#[doc(hidden)]
pub const MAX_JOBS: usize = 1024;

/// A plan that cannot be made.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PlanError {
    /// `--runs` outside 1 to [`MAX_RUNS`].
    #[error("--runs {0}: expected 1 to {MAX_RUNS}")]
    Runs(u64),
    /// More shards than [`MAX_SHARDS`].
    #[error("shard {0}/{1}: expected a shard count of at most {MAX_SHARDS}")]
    Shards(u64, u64),
    /// Seeds past `u64::MAX`.
    #[error("stress.seed {0} + --runs {1} passes the largest seed")]
    PastLargest(u64, u64),
}

impl SeedPlan {
    /// A plan of `runs` seeds from `first`, sharded as `shard` (index, count); refused
    /// beyond [`MAX_RUNS`] or past the largest seed.
    pub fn new(first: u64, runs: u64, shard: impl Into<Shard>) -> Result<Self, PlanError> {
        let shard: Shard = shard.into();
        if runs == 0 || runs > MAX_RUNS {
            return Err(PlanError::Runs(runs));
        }
        if shard.count > MAX_SHARDS {
            return Err(PlanError::Shards(shard.index, shard.count));
        }
        if first.checked_add(runs).is_none() {
            return Err(PlanError::PastLargest(first, runs));
        }
        Ok(SeedPlan {
            first,
            runs,
            shard: shard.into(),
        })
    }

    /// The seeds of this shard, in order.
    pub fn seeds(&self) -> Vec<u64> {
        (self.first..self.first + self.runs)
            .filter(|s| self.holds(*s))
            .collect()
    }

    /// Whether `seed` is one of this shard's seeds.
    pub fn holds(&self, seed: u64) -> bool {
        (self.first..self.first + self.runs).contains(&seed)
            && seed % self.shard.1.max(1) == self.shard.0
    }
}

impl std::fmt::Display for SeedPlan {
    /// `seeds 1000 to 1099, those ≡ 1 mod 4`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "seeds {} to {}",
            self.first,
            self.first + self.runs.saturating_sub(1)
        )?;
        if self.shard.1 > 1 {
            write!(f, ", those ≡ {} mod {}", self.shard.0, self.shard.1)?;
        }
        Ok(())
    }
}
