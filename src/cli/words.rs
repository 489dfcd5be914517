//! How the console writes numbers and counts: one unit per quantity (mm for clearances,
//! depths and tracking errors, mrad for orientation errors), rounded to what a reader
//! can use, yes/no for flags, and a singular for one.

/// A length given in metres, written in millimetres with three significant figures
/// (at most four decimals): 8.10 mm, 39.2 mm, 293 mm, 0.0200 mm; 0 as "0 mm".
pub(crate) fn mm(metres: f64) -> String {
    with_unit(1e3 * metres, "mm")
}

/// An angle given in radians, written in milliradians as [`mm`] writes lengths.
pub(crate) fn mrad(radians: f64) -> String {
    with_unit(1e3 * radians, "mrad")
}

/// `v` with three significant figures (at most four decimals, none above 100) and `unit`.
pub(crate) fn with_unit(v: f64, unit: &str) -> String {
    format!("{} {unit}", sig3(v))
}

/// `v` with three significant figures, at most four decimals; "0" for zero.
pub(crate) fn sig3(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".into();
    }
    let decimals = (2 - v.abs().log10().floor() as i32).clamp(0, 4) as usize;
    format!("{v:.decimals$}")
}

/// "1 obstacle", "2 obstacles" (`plural` is the word for several).
pub(crate) fn count(n: usize, singular: &str, plural: &str) -> String {
    format!("{n} {}", if n == 1 { singular } else { plural })
}

/// "1 step", "2 steps": a word that takes an s.
pub(crate) fn count_s(n: usize, word: &str) -> String {
    count(n, word, &format!("{word}s"))
}

/// A flag in words.
pub(crate) fn yes_no(flag: bool) -> &'static str {
    if flag { "yes" } else { "no" }
}

/// An `[expect]` entry's value in words and units: a flag as yes/no, a length in mm, an
/// angle in mrad.
pub(crate) fn expected_value(name: &str, relation: &str, v: f64) -> String {
    match (name, relation) {
        (_, "=") => yes_no(v != 0.0).into(),
        ("max_orientation_error", _) => mrad(v),
        ("max_tracking_error" | "min_clearance" | "min_environment_clearance", _) => mm(v),
        _ => sig3(v),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lengths_are_millimetres_with_three_figures() {
        assert_eq!(mm(0.000_020_007_478_018_117_893), "0.0200 mm");
        assert_eq!(mm(0.008_095_234), "8.10 mm");
        assert_eq!(mm(0.0392), "39.2 mm");
        assert_eq!(mm(0.293_4), "293 mm");
        assert_eq!(mm(-0.000_347_6), "-0.348 mm");
        assert_eq!(mm(0.0), "0 mm");
        assert_eq!(mm(1e-12), "0.0000 mm");
        assert_eq!(count_s(1, "obstacle"), "1 obstacle");
        assert_eq!(count_s(2, "obstacle"), "2 obstacles");
        assert_eq!(expected_value("collision_free", "=", 1.0), "yes");
        assert_eq!(expected_value("task_kept", "=", 0.0), "no");
        assert_eq!(
            expected_value("min_environment_clearance", "≥", 0.02),
            "20.0 mm"
        );
        assert_eq!(
            expected_value("max_tracking_error", "≤", 0.0006),
            "0.600 mm"
        );
    }
}
