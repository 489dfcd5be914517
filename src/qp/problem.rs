//! The per-step QP in the paper's general form (7):
//! minimize ½xᵀQx + qᵀx subject to A x = b and ξ⁻ ≤ F x ≤ ξ⁺ (±∞ allowed).

use super::gram::gram_condition_bound;
use nalgebra::{DMatrix, DVector};

/// Most variables a [`Qp`] may have: the solvers allocate n×n matrices (and Clarabel a
/// KKT system of that order), so a larger n is refused before any of them is built; with
/// [`MAX_ROWS`] it bounds one solve's time (dense QPs at both limits: README, "Solving
/// QPs").
pub const MAX_VARIABLES: usize = 500;

/// Most rows each of A and F may have: the networks allocate p×p (FMFᵀ) and spend p² a
/// step, Clarabel has 2p constraint rows.
pub const MAX_ROWS: usize = 1000;

/// Largest magnitude of any finite entry (A, b, F, finite bounds, Q, q). Products of two
/// entries stay finite (1e300), so the solvers' arithmetic cannot overflow to ±∞ or NaN
/// on the data alone; beyond it a row norm or a Gram entry already overflows.
pub const MAX_QP_ENTRY: f64 = 1e150;

/// A validated convex QP. Build it with [`Qp::new`]; `Q = I` and `q = 0` unless set.
///
/// Minimize ½‖x‖² subject to x₁ + x₂ = 1 and x₁ ≥ 0.7, with the SDNN:
///
/// ```
/// use clearance::solver::NetworkSettings;
/// use clearance::{Qp, SolverKind, Status};
/// use nalgebra::{DMatrix, DVector};
///
/// let qp = Qp::new(
///     DMatrix::from_row_slice(1, 2, &[1.0, 1.0]),   // A
///     DVector::from_vec(vec![1.0]),                // b
///     DMatrix::identity(2, 2),                     // F
///     DVector::from_vec(vec![0.7, f64::NEG_INFINITY]), // lower
///     DVector::from_vec(vec![f64::INFINITY, f64::INFINITY]), // upper
/// )?;
/// let mut sdnn = SolverKind::Sdnn.build(NetworkSettings::default());
/// let s = sdnn.solve(&qp);
/// assert_eq!(s.report.status, Status::Solved);
/// assert!((s.x[0] - 0.7).abs() < 1e-8 && (s.x[1] - 0.3).abs() < 1e-8);
/// # Ok::<(), clearance::QpError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Qp {
    /// Quadratic cost Q (n×n, symmetric positive definite); `None` means identity.
    pub cost: Option<DMatrix<f64>>,
    /// Linear cost q (n); `None` means zero.
    pub linear: Option<DVector<f64>>,
    /// Equality matrix A (m×n); m may be 0, and may exceed n (dependent rows are
    /// allowed: [`Qp::has_full_row_rank`], whose answer is kept: set A by building a
    /// new `Qp`, not in place).
    pub a: DMatrix<f64>,
    /// Equality right-hand side b (m).
    pub b: DVector<f64>,
    /// Inequality matrix F (p×n); p may be 0.
    pub f: DMatrix<f64>,
    /// Lower bounds ξ⁻ (p), −∞ for none.
    pub lower: DVector<f64>,
    /// Upper bounds ξ⁺ (p), +∞ for none.
    pub upper: DVector<f64>,
    /// [`Qp::has_full_row_rank`]'s answer, once asked: the controller's builder asks
    /// it and so does every solver's [`crate::solver::Reducing`], of the same A.
    pub(crate) full_rank: RankMemo,
}

/// A remembered rank answer of one `Qp` value, not part of the problem (always equal,
/// printed as `_`). Changing the public `a` of a built `Qp` in place is not noticed:
/// build a new one.
#[derive(Default, Clone)]
pub(crate) struct RankMemo(std::sync::OnceLock<bool>);

impl PartialEq for RankMemo {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for RankMemo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("_")
    }
}

/// Why a QP was rejected before any solver saw it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum QpError {
    /// Two parts of the problem disagree in size.
    #[error("{what}: expected {expected}, got {got}")]
    Shape {
        /// Which part.
        what: &'static str,
        /// The size it should have.
        expected: String,
        /// The size it has.
        got: String,
    },
    /// A NaN (or an infinity where none is allowed).
    #[error("{what}: entry {index} is {value}; expected a finite number")]
    NotFinite {
        /// Which part.
        what: &'static str,
        /// Where in it (row-major for matrices).
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A bound pair with lower > upper, or a NaN bound.
    #[error("bounds of row {row}: lower {lower} > upper {upper}")]
    Bounds {
        /// The row of F.
        row: usize,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
    },
    /// A not linearly independent, from [`Qp::full_row_rank`] (validation accepts such a
    /// QP: its rows are redundant or contradictory, and the solvers take it).
    #[error("equality matrix A ({rows}×{cols}) is rank deficient")]
    RankDeficient {
        /// Rows of A.
        rows: usize,
        /// Columns of A.
        cols: usize,
    },
    /// Q not symmetric positive definite.
    #[error("cost matrix Q is not symmetric positive definite")]
    NotPositiveDefinite,
    /// No variables at all (n = 0): there is nothing to solve.
    #[error("the QP has no variables (n = 0)")]
    NoVariables,
    /// A dimension beyond [`MAX_VARIABLES`] or [`MAX_ROWS`].
    #[error("{what}: {got}, more than the limit of {limit}")]
    TooLarge {
        /// Which dimension.
        what: &'static str,
        /// Its size.
        got: usize,
        /// The largest size accepted.
        limit: usize,
    },
    /// A finite entry of magnitude above [`MAX_QP_ENTRY`].
    #[error(
        "{what}: entry {index} is {value:e}; expected magnitude at most {:e}",
        MAX_QP_ENTRY
    )]
    OutOfRange {
        /// Which part.
        what: &'static str,
        /// Where in it (row-major for matrices).
        index: usize,
        /// The offending value.
        value: f64,
    },
}

/// Every entry finite and of magnitude at most [`MAX_QP_ENTRY`]; with `bounds`, ±∞
/// is allowed too (an unbounded side; which side may be infinite is checked later).
fn in_range(what: &'static str, v: impl Iterator<Item = f64>, bounds: bool) -> Result<(), QpError> {
    for (index, value) in v.enumerate() {
        if value.is_nan() || (value.is_infinite() && !bounds) {
            return Err(QpError::NotFinite { what, index, value });
        }
        if value.is_finite() && value.abs() > MAX_QP_ENTRY {
            return Err(QpError::OutOfRange { what, index, value });
        }
    }
    Ok(())
}

/// [`in_range`] on a matrix's entries, row-major (the error names the first bad entry in
/// that order). Scans the storage in place first: a matrix that passes (every step's
/// QP) costs no transposed copy; only a failing one is scanned again row-major.
fn matrix_in_range(what: &'static str, m: &DMatrix<f64>) -> Result<(), QpError> {
    // The contiguous storage, not nalgebra's strided iterator: ~5× fewer instructions.
    if m.as_slice().iter().all(|v| v.abs() <= MAX_QP_ENTRY) {
        return Ok(());
    }
    in_range(what, m.transpose().iter().copied(), false)
}

fn at_most(what: &'static str, got: usize, limit: usize) -> Result<(), QpError> {
    if got > limit {
        Err(QpError::TooLarge { what, got, limit })
    } else {
        Ok(())
    }
}

/// `got` must equal `expected` (a count of `unit`s); the message is only formatted on
/// a mismatch (this runs on every control step's QP).
fn shape(what: &'static str, unit: &str, expected: usize, got: usize) -> Result<(), QpError> {
    if expected == got {
        Ok(())
    } else {
        Err(QpError::Shape {
            what,
            expected: format!("{expected} {unit}"),
            got: format!("{got} {unit}"),
        })
    }
}

/// A A ᵀ (m×m) is certainly well conditioned: λmin ≥ 1/‖(AAᵀ)⁻¹‖_F and λmax ≤ ‖AAᵀ‖_F
/// put σmin/σmax of A at least 1e-4, far above the 1e-10 the rank check asks (and far
/// above where rounding in AAᵀ matters); `false` means "look closer" (the SVD), not
/// "rank deficient".
fn clearly_full_rank(a: &DMatrix<f64>) -> bool {
    gram_condition_bound(a).is_some_and(|bound| bound <= 1e8)
}

impl Qp {
    /// Validates and builds a QP with Q = I, q = 0.
    pub fn new(
        a: DMatrix<f64>,
        b: DVector<f64>,
        f: DMatrix<f64>,
        lower: DVector<f64>,
        upper: DVector<f64>,
    ) -> Result<Qp, QpError> {
        Qp::with_parts(None, None, a, b, f, lower, upper)
    }

    /// Sets Q and q, then validates again.
    pub fn with_cost(
        mut self,
        cost: Option<DMatrix<f64>>,
        linear: Option<DVector<f64>>,
    ) -> Result<Qp, QpError> {
        self.cost = cost;
        self.linear = linear;
        self.validated()
    }

    /// Validates and builds a QP with its cost in one pass: what [`Qp::new`] followed by
    /// [`Qp::with_cost`] accepts, without validating A, b, F and the bounds twice (the
    /// controller's fallback QPs, built every step that needs them).
    pub(crate) fn with_parts(
        cost: Option<DMatrix<f64>>,
        linear: Option<DVector<f64>>,
        a: DMatrix<f64>,
        b: DVector<f64>,
        f: DMatrix<f64>,
        lower: DVector<f64>,
        upper: DVector<f64>,
    ) -> Result<Qp, QpError> {
        Qp {
            cost,
            linear,
            a,
            b,
            f,
            lower,
            upper,
            full_rank: RankMemo::default(),
        }
        .validated()
    }

    /// Number of variables n.
    pub fn n(&self) -> usize {
        self.a.ncols()
    }

    /// Number of equality rows m.
    pub fn m(&self) -> usize {
        self.a.nrows()
    }

    /// Number of inequality rows p.
    pub fn p(&self) -> usize {
        self.f.nrows()
    }

    fn validated(self) -> Result<Qp, QpError> {
        let n = self.a.ncols();
        let m = self.a.nrows();
        if n == 0 {
            return Err(QpError::NoVariables);
        }
        at_most("variables", n, MAX_VARIABLES)?;
        at_most("rows of A", m, MAX_ROWS)?;
        at_most("rows of F", self.f.nrows(), MAX_ROWS)?;
        shape("b", "entries", m, self.b.len())?;
        shape("F", "columns", n, self.f.ncols())?;
        let p = self.f.nrows();
        shape("lower", "entries", p, self.lower.len())?;
        shape("upper", "entries", p, self.upper.len())?;
        matrix_in_range("A", &self.a)?;
        in_range("b", self.b.as_slice().iter().copied(), false)?;
        matrix_in_range("F", &self.f)?;
        for row in 0..p {
            let (lower, upper) = (self.lower[row], self.upper[row]);
            if !(lower <= upper) || lower == f64::INFINITY || upper == f64::NEG_INFINITY {
                return Err(QpError::Bounds { row, lower, upper });
            }
        }
        in_range("lower", self.lower.as_slice().iter().copied(), true)?;
        in_range("upper", self.upper.as_slice().iter().copied(), true)?;
        if let Some(q) = &self.cost {
            if q.nrows() != n || q.ncols() != n {
                return Err(QpError::Shape {
                    what: "Q",
                    expected: format!("{n}×{n}"),
                    got: format!("{}×{}", q.nrows(), q.ncols()),
                });
            }
            matrix_in_range("Q", q)?;
            // max |Qᵢⱼ − Qⱼᵢ| and max |Qᵢⱼ|, without the two temporaries.
            let (mut asym, mut big) = (0.0_f64, 0.0_f64);
            for j in 0..n {
                for i in 0..n {
                    asym = asym.max((q[(i, j)] - q[(j, i)]).abs());
                    big = big.max(q[(i, j)].abs());
                }
            }
            if asym > 1e-12 * big.max(1.0) || q.clone().cholesky().is_none() {
                return Err(QpError::NotPositiveDefinite);
            }
        }
        if let Some(q) = &self.linear {
            shape("q", "entries", n, q.len())?;
            in_range("q", q.iter().copied(), false)?;
        }
        Ok(self)
    }

    /// True when A has full row rank (σmin > 1e-10 σmax; m = 0 counts): the form every
    /// solver's core needs. A QP without it is still a QP — dependent rows are either
    /// redundant or contradictory — and [`crate::solver::SolverKind::build`]'s solvers
    /// take it ([`crate::solver::Reducing`]).
    pub fn has_full_row_rank(&self) -> bool {
        *self.full_rank.0.get_or_init(|| {
            let (m, n) = (self.m(), self.n());
            m == 0
                || (m <= n
                    && (clearly_full_rank(&self.a) || {
                        let sv = self.a.singular_values();
                        let max = sv.max();
                        max > 0.0 && sv.min() > 1e-10 * max
                    }))
        })
    }

    /// `Ok(self)` when A has full row rank ([`Qp::has_full_row_rank`]), else
    /// [`QpError::RankDeficient`]: for builders that treat dependent rows as a QP that
    /// cannot be posed (the controller's eq. 2 with two points on one link).
    pub fn full_row_rank(self) -> Result<Qp, QpError> {
        if self.has_full_row_rank() {
            Ok(self)
        } else {
            Err(QpError::RankDeficient {
                rows: self.m(),
                cols: self.n(),
            })
        }
    }

    /// Q x (identity when no Q was set).
    pub fn cost_times(&self, x: &DVector<f64>) -> DVector<f64> {
        match &self.cost {
            Some(q) => q * x,
            None => x.clone(),
        }
    }

    /// The objective ½xᵀQx + qᵀx.
    pub fn objective(&self, x: &DVector<f64>) -> f64 {
        0.5 * x.dot(&self.cost_times(x)) + self.linear.as_ref().map_or(0.0, |q| q.dot(x))
    }

    /// Largest constraint violation of `x`: max of |A x − b| and bound excess of F x.
    pub fn violation(&self, x: &DVector<f64>) -> f64 {
        let eq = (&self.a * x - &self.b)
            .iter()
            .fold(0.0_f64, |m, v| m.max(v.abs()));
        let fx = &self.f * x;
        let ineq = (0..self.p())
            .map(|i| (self.lower[i] - fx[i]).max(fx[i] - self.upper[i]).max(0.0))
            .fold(0.0, f64::max);
        eq.max(ineq)
    }

    /// The inequality rows divided by their norms, with their bounds: the same
    /// feasible set, better conditioned for the neural networks.
    /// Returns (F̂, ξ̂⁻, ξ̂⁺, norms). Zero rows are kept unscaled.
    pub fn normalized_rows(&self) -> (DMatrix<f64>, DVector<f64>, DVector<f64>, DVector<f64>) {
        let mut f = self.f.clone();
        let mut lower = self.lower.clone();
        let mut upper = self.upper.clone();
        let mut norms = DVector::from_element(self.p(), 1.0);
        for i in 0..self.p() {
            let nrm = self.f.row(i).norm();
            if nrm > 0.0 {
                f.row_mut(i).unscale_mut(nrm);
                lower[i] /= nrm;
                upper[i] /= nrm;
                norms[i] = nrm;
            }
        }
        (f, lower, upper, norms)
    }
}
