//! Located errors and the checks every table shares (finite, positive, required keys,
//! keys a kind does not take).

use super::WorldError;
use super::raw::{Numbers, S};
use nalgebra::{Point3, Vector3};
use std::ops::Range;
use std::path::PathBuf;

/// The largest magnitude any number in a world file may have (the same rule as for
/// URDFs and meshes; its one home is [`crate::input::MAX_INPUT_MAGNITUDE`]).
pub(crate) use crate::input::MAX_INPUT_MAGNITUDE;

/// Names that become folder names or CSV column names: letters, digits, `_`, `-`, `.`
/// (not first), at most 64 characters.
pub(super) fn is_plain_name(s: &str) -> bool {
    !s.is_empty()
        && s.len() <= 64
        && !s.starts_with('.')
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'))
}

/// Why `x` cannot be `what`, a finite number > 0 and at most [`MAX_INPUT_MAGNITUDE`]: the
/// rule for world files and worlds built in code alike.
pub(super) fn positive_problem(x: f64, what: &str) -> Option<String> {
    (!(x.is_finite() && x > 0.0 && x <= MAX_INPUT_MAGNITUDE)).then(|| {
        format!("{what} must be a finite number > 0 and ≤ {MAX_INPUT_MAGNITUDE:e}, got {x}")
    })
}

/// Why `x` cannot be `what`, a finite number ≥ 0 and at most [`MAX_INPUT_MAGNITUDE`].
pub(super) fn non_negative_problem(x: f64, what: &str) -> Option<String> {
    (!(0.0..=MAX_INPUT_MAGNITUDE).contains(&x)).then(|| {
        format!("{what} must be a finite number ≥ 0 and ≤ {MAX_INPUT_MAGNITUDE:e}, got {x}")
    })
}

/// Why `a` cannot be `what`, three finite numbers of magnitude at most [`MAX_INPUT_MAGNITUDE`].
pub(super) fn finite3_problem(a: [f64; 3], what: &str) -> Option<String> {
    (!a.iter()
        .all(|x| x.is_finite() && x.abs() <= MAX_INPUT_MAGNITUDE))
    .then(|| {
        format!(
            "{what} must be three finite numbers of magnitude ≤ {MAX_INPUT_MAGNITUDE:e}, got {a:?}"
        )
    })
}

/// The file being read and its text, for located errors.
pub(super) struct Ctx<'a> {
    pub(super) file: &'a PathBuf,
    pub(super) text: &'a str,
}

impl Ctx<'_> {
    /// A finite number of magnitude at most [`MAX_INPUT_MAGNITUDE`] (sign free).
    pub(super) fn finite(&self, v: &S<f64>, what: &str) -> Result<f64, WorldError> {
        let x = *v.get_ref();
        if x.is_finite() && x.abs() <= MAX_INPUT_MAGNITUDE {
            Ok(x)
        } else {
            Err(self.err(
                v.span(),
                format!(
                    "{what} must be a finite number of magnitude ≤ {MAX_INPUT_MAGNITUDE:e}, got {x}"
                ),
            ))
        }
    }

    /// The whole file, for an error that belongs to no single key.
    pub(super) fn whole(&self) -> Range<usize> {
        0..0
    }

    pub(super) fn err(&self, span: Range<usize>, message: impl Into<String>) -> WorldError {
        WorldError::at(self.file, self.text, Some(span), message.into())
    }

    /// A finite number > 0, at most [`MAX_INPUT_MAGNITUDE`] ([`positive_problem`]).
    pub(super) fn positive(&self, v: &S<f64>, what: &str) -> Result<f64, WorldError> {
        let x = *v.get_ref();
        positive_problem(x, what).map_or(Ok(x), |why| Err(self.err(v.span(), why)))
    }

    /// A finite number ≥ 0, at most [`MAX_INPUT_MAGNITUDE`] ([`non_negative_problem`]).
    pub(super) fn non_negative(&self, v: &S<f64>, what: &str) -> Result<f64, WorldError> {
        let x = *v.get_ref();
        non_negative_problem(x, what).map_or(Ok(x), |why| Err(self.err(v.span(), why)))
    }

    /// Three finite numbers of magnitude at most [`MAX_INPUT_MAGNITUDE`] ([`finite3_problem`]).
    pub(super) fn finite3(
        &self,
        v: &S<Numbers<3>>,
        what: &str,
    ) -> Result<Vector3<f64>, WorldError> {
        let a = v.get_ref().0;
        finite3_problem(a, what).map_or(Ok(Vector3::from(a)), |why| Err(self.err(v.span(), why)))
    }

    /// Refuses a key of a tagged table (`type = kind`) that this kind does not take.
    pub(super) fn only_keys(
        &self,
        kind: &str,
        table: &str,
        allowed: &[&str],
        present: &[(&str, Option<Range<usize>>)],
    ) -> Result<(), WorldError> {
        for (key, sp) in present {
            if let Some(sp) = sp
                && !allowed.contains(key)
            {
                let takes = if allowed.is_empty() {
                    "nothing else".to_string()
                } else {
                    allowed.join(", ")
                };
                return Err(self.err(
                    sp.clone(),
                    format!("`{key}` does not apply to a {kind} {table} (it takes: {takes})"),
                ));
            }
        }
        Ok(())
    }

    pub(super) fn required<'b, T>(
        &self,
        v: &'b Option<S<T>>,
        table: Range<usize>,
        key: &str,
        kind: &str,
    ) -> Result<&'b S<T>, WorldError> {
        v.as_ref()
            .ok_or_else(|| self.err(table, format!("{kind} needs `{key}`")))
    }

    pub(super) fn timed_points(
        &self,
        v: &S<Vec<Numbers<4>>>,
        what: &str,
    ) -> Result<Vec<(f64, Point3<f64>)>, WorldError> {
        let mut last = 0.0;
        let mut out = Vec::new();
        for p in v.get_ref().iter().map(|p| p.0) {
            if !p
                .iter()
                .all(|x| x.is_finite() && x.abs() <= MAX_INPUT_MAGNITUDE)
                || !(p[0] > last)
            {
                return Err(self.err(
                    v.span(),
                    format!("{what}: each point is [t, x, y, z] with finite values (magnitude ≤ {MAX_INPUT_MAGNITUDE:e}) and t increasing from > 0; got {p:?}"),
                ));
            }
            last = p[0];
            out.push((p[0], Point3::new(p[1], p[2], p[3])));
        }
        if out.is_empty() {
            return Err(self.err(v.span(), format!("{what}: expected at least one point")));
        }
        Ok(out)
    }
}
