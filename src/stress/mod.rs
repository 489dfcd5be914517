//! Stress runs: many seeded scenarios from one base world, in parallel, each result
//! appended to `runs.jsonl` as soon as it finishes, then summarized; the sweep's folder
//! taken and resumed, its shards merged.
//!
//! `agreement` runs worlds or seeds on several engines ([`agree`]).
//!
//! One job per file: [`record`](RunRecord) (a line of runs.jsonl and the run of one
//! seed), `records` (reading runs.jsonl back), `plan` (which seeds), `shard` (`K/M`
//! and `--shard auto`), `sweep` (running seeds, appending records), `identity`
//! (sweep.json), `claim` (taking a folder: its lock, the resume check), `merge`
//! (stress-report's checks and reads), `variants` (`--vary`), `outputs` (summary and
//! comparison files), `error` ([`SweepError`]); `generate` and `emit` draw and write
//! scenarios; `summary`, `outcomes`, `comparison` compute the figures.

mod agreement;
mod claim;
mod comparison;
mod comparison_plot;
mod emit;
mod error;
mod generate;
mod identity;
mod merge;
mod outcomes;
mod outputs;
mod plan;
mod record;
mod records;
mod shard;
mod summary;
mod sweep;
mod variants;

pub use agreement::{
    AgreeError, Agreement, CLEARANCE_TOLERANCE, Case, Cases, Cause, Divergence, EngineFigures,
    POSITION_TOLERANCE, agree,
};
pub use claim::{Claim, claim, claim_top};
pub use comparison::{
    BandFigures, Comparison, Paired, SPEED_BANDS, VariantFigures, band_of, compare, mcnemar_exact,
};
pub use error::SweepError;
pub use generate::{Scenario, ScenarioParams, scenario};
pub use identity::{Difference, SWEEP_FIELDS, SweepIdentity, fingerprint};
pub use merge::{SameSweep, check_out, read_all, same_sweep};
pub use outcomes::{Outcomes, Share};
pub use outputs::{write_comparison, write_json, write_summary};
pub use plan::{MAX_JOBS, MAX_RUNS, PlanError, SeedPlan};
pub use record::{RunRecord, run_seed, run_seed_with};
pub use records::{done_seeds, read_records, read_records_noting};
pub use shard::{MAX_SHARDS, SHARD_COUNT_VAR, Shard, ShardError};
pub use summary::{Bin, Percentiles, StressSummary, summarize, wilson};
pub use sweep::{Progress, VariantRun, pending, run_variant, run_variant_with, sweep, try_sweep};
pub use variants::{
    FIXED_KEYS, MAX_VARIANTS, Variant, VariantWorldError, VaryError, load_variants, variants,
};

/// The code a sweep's records come from: the crate version and the commit it was built
/// from (`unknown` outside a git checkout).
pub const CODE_VERSION: &str = concat!(env!("CARGO_PKG_VERSION"), "+", env!("CLEARANCE_COMMIT"));
