//! One quantile rule for every percentile the reports give.

/// The `q`-quantile (0 ≤ q ≤ 1) of ascending `sorted`: the element at index
/// round((n − 1)·q), so q = 0 is the smallest and q = 1 the largest (for an even n the
/// median is the upper middle one). `None` when empty.
pub fn quantile<T: Copy>(sorted: &[T], q: f64) -> Option<T> {
    let last = sorted.len().checked_sub(1)?;
    Some(sorted[(q.clamp(0.0, 1.0) * last as f64).round() as usize])
}
