//! `--shard auto`: the shard index and count from a cluster scheduler's environment —
//! Slurm job arrays, or Kubernetes Indexed Jobs with the count given separately.

/// The variable that gives the shard count to a Kubernetes Indexed Job (its
/// `.spec.completions`), when `--shard-count` is not passed.
pub const SHARD_COUNT_VAR: &str = "CLEARANCE_SHARD_COUNT";

/// (index, count) from the environment `get`: Slurm's `SLURM_ARRAY_TASK_ID` and
/// `SLURM_ARRAY_TASK_COUNT` (the index counted from `SLURM_ARRAY_TASK_MIN`, so `--array=1-8`
/// works), else Kubernetes' `JOB_COMPLETION_INDEX` with the count from `count` or
/// [`SHARD_COUNT_VAR`].
pub fn shard_from_env(
    get: impl Fn(&str) -> Option<String>,
    count: Option<u64>,
) -> Result<(u64, u64), String> {
    let num = |name: &str| -> Result<Option<u64>, String> {
        get(name)
            .map(|v| {
                v.trim()
                    .parse::<u64>()
                    .map_err(|_| format!("{name}='{v}' is not a whole number ≥ 0"))
            })
            .transpose()
    };
    let check = |k: u64, m: u64, from: &str| {
        if m == 0 || k >= m {
            Err(format!(
                "--shard auto: {from} gives index {k} of {m}; expected 0 ≤ index < count"
            ))
        } else {
            Ok((k, m))
        }
    };
    if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
        let m = num("SLURM_ARRAY_TASK_COUNT")?.ok_or(
            "--shard auto: SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not (run inside an sbatch --array job)",
        )?;
        let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
        let k = id.checked_sub(min).ok_or_else(|| {
            format!("--shard auto: SLURM_ARRAY_TASK_ID {id} is below SLURM_ARRAY_TASK_MIN {min}")
        })?;
        return check(k, m, "Slurm");
    }
    if let Some(k) = num("JOB_COMPLETION_INDEX")? {
        let m = match count {
            Some(m) => m,
            None => num(SHARD_COUNT_VAR)?.ok_or(format!(
                "--shard auto: JOB_COMPLETION_INDEX is set but the count is not; pass --shard-count N or set {SHARD_COUNT_VAR} to the Job's completions"
            ))?,
        };
        return check(k, m, "Kubernetes");
    }
    Err(format!(
        "--shard auto: no scheduler found: expected SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT (a Slurm job array) or JOB_COMPLETION_INDEX with --shard-count or {SHARD_COUNT_VAR} (a Kubernetes Indexed Job)"
    ))
}
