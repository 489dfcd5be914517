//! The arithmetic of [`Qp`] itself, on small problems worked out by hand: the
//! objective, the constraint violation, the row normalization the networks use, and
//! the edges of validation (limits met exactly, tolerances that scale with the data).

use clearance::qp::{MAX_QP_ENTRY, MAX_ROWS, MAX_VARIABLES, Qp, QpError};
use nalgebra::{DMatrix, DVector};

const INF: f64 = f64::INFINITY;

/// min ½‖x‖² s.t. x₀ + 2x₁ = 3, −1 ≤ x₀ − x₁ ≤ 2, x₁ ≥ 0.5, 3x₀ + 4x₁ ≤ 10.
fn small() -> Qp {
    Qp::new(
        DMatrix::from_row_slice(1, 2, &[1.0, 2.0]),
        DVector::from_element(1, 3.0),
        DMatrix::from_row_slice(3, 2, &[1.0, -1.0, 0.0, 1.0, 3.0, 4.0]),
        DVector::from_row_slice(&[-1.0, 0.5, -INF]),
        DVector::from_row_slice(&[2.0, INF, 10.0]),
    )
    .unwrap()
}

fn v(x: &[f64]) -> DVector<f64> {
    DVector::from_row_slice(x)
}

fn close(got: f64, want: f64, what: &str) {
    assert!(
        (got - want).abs() <= 1e-12,
        "{what}: got {got}, want {want}"
    );
}

#[test]
fn sizes_and_the_objective_with_and_without_a_cost() {
    let qp = small();
    assert_eq!((qp.n(), qp.m(), qp.p()), (2, 1, 3));
    // ½‖(1, 2)‖² = 2.5
    close(qp.objective(&v(&[1.0, 2.0])), 2.5, "identity cost");
    assert_eq!(qp.cost_times(&v(&[1.0, 2.0])), v(&[1.0, 2.0]));
    // Q = [[2, 1], [1, 3]], q = (−1, 4): Qx at (1, 2) is (4, 7), ½xᵀQx = ½(4 + 14) = 9,
    // qᵀx = −1 + 8 = 7.
    let qp = qp
        .with_cost(
            Some(DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 3.0])),
            Some(v(&[-1.0, 4.0])),
        )
        .unwrap();
    assert_eq!(qp.cost_times(&v(&[1.0, 2.0])), v(&[4.0, 7.0]));
    close(qp.objective(&v(&[1.0, 2.0])), 16.0, "general cost");
    close(qp.objective(&v(&[0.0, 0.0])), 0.0, "at the origin");
    // A linear term alone: ½‖x‖² + qᵀx at (−2, 1) is 2.5 + 2 + 4.
    let lin = small().with_cost(None, Some(v(&[-1.0, 4.0]))).unwrap();
    close(lin.objective(&v(&[-2.0, 1.0])), 8.5, "linear term only");
}

#[test]
fn violation_is_the_largest_residual_of_any_row() {
    let qp = small();
    // (1, 1): x₀ + 2x₁ − 3 = 0, x₀ − x₁ = 0 in range, x₁ = 1 ≥ 0.5, 7 ≤ 10.
    close(qp.violation(&v(&[1.0, 1.0])), 0.0, "feasible");
    // (3, 0): equality 0, x₀ − x₁ = 3 > 2 by 1, x₁ = 0 < 0.5 by 0.5, 9 ≤ 10.
    close(qp.violation(&v(&[3.0, 0.0])), 1.0, "upper bound of row 0");
    // (−1, 2): equality 0, −3 < −1 by 2, 2 ≥ 0.5, 5 ≤ 10.
    close(qp.violation(&v(&[-1.0, 2.0])), 2.0, "lower bound of row 0");
    // (−3, 3): equality 0, −6 < −1 by 5, 3 ≥ 0.5, 3 ≤ 10.
    close(qp.violation(&v(&[-3.0, 3.0])), 5.0, "far below");
    // (5, 5): equality 12 off, 0 in range, 35 > 10 by 25.
    close(qp.violation(&v(&[5.0, 5.0])), 25.0, "the last row");
    // (0, 0): equality 3 off (|0 − 3|), x₁ = 0 < 0.5 by 0.5.
    close(qp.violation(&v(&[0.0, 0.0])), 3.0, "the equality");
    // (0, 1): equality |2 − 3| = 1, x₀ − x₁ = −1 on its bound, 4 ≤ 10.
    close(qp.violation(&v(&[0.0, 1.0])), 1.0, "the equality below");
    // (2, 1): equality |4 − 3| = 1.
    close(qp.violation(&v(&[2.0, 1.0])), 1.0, "the equality above");
}

#[test]
fn normalized_rows_divide_each_row_and_its_bounds_by_its_norm() {
    // Rows (3, 4) with [−5, 10], (0, 0) with [−1, 1], (0, −2) with [−∞, 6].
    let qp = Qp::new(
        DMatrix::zeros(0, 2),
        DVector::zeros(0),
        DMatrix::from_row_slice(3, 2, &[3.0, 4.0, 0.0, 0.0, 0.0, -2.0]),
        v(&[-5.0, -1.0, -INF]),
        v(&[10.0, 1.0, 6.0]),
    )
    .unwrap();
    let (f, lower, upper, norms) = qp.normalized_rows();
    let want_f = [[0.6, 0.8], [0.0, 0.0], [0.0, -1.0]];
    for i in 0..3 {
        for j in 0..2 {
            close(f[(i, j)], want_f[i][j], &format!("F̂[{i}][{j}]"));
        }
    }
    close(lower[0], -1.0, "ξ̂⁻₀");
    close(upper[0], 2.0, "ξ̂⁺₀");
    // the zero row is kept as it is
    close(lower[1], -1.0, "ξ̂⁻₁");
    close(upper[1], 1.0, "ξ̂⁺₁");
    assert_eq!(lower[2], -INF);
    close(upper[2], 3.0, "ξ̂⁺₂");
    assert_eq!(norms, v(&[5.0, 1.0, 2.0]));
}

fn boxed(n: usize, p: usize) -> Result<Qp, QpError> {
    Qp::new(
        DMatrix::zeros(0, n),
        DVector::zeros(0),
        DMatrix::from_element(p, n, 1.0),
        DVector::from_element(p, -1.0),
        DVector::from_element(p, 1.0),
    )
}

#[test]
fn the_size_and_magnitude_limits_themselves_are_accepted() {
    assert!(boxed(MAX_VARIABLES, 1).is_ok());
    assert!(boxed(1, MAX_ROWS).is_ok());
    let a_rows = Qp::new(
        DMatrix::zeros(MAX_ROWS + 1, 1),
        DVector::zeros(MAX_ROWS + 1),
        DMatrix::zeros(0, 1),
        DVector::zeros(0),
        DVector::zeros(0),
    );
    assert_eq!(
        a_rows,
        Err(QpError::TooLarge {
            what: "rows of A",
            got: MAX_ROWS + 1,
            limit: MAX_ROWS
        })
    );
    // Entries of magnitude exactly MAX_QP_ENTRY are allowed, in every part.
    let m = MAX_QP_ENTRY;
    let qp = Qp::new(
        DMatrix::from_element(1, 1, m),
        DVector::from_element(1, -m),
        DMatrix::from_element(1, 1, -m),
        DVector::from_element(1, -m),
        DVector::from_element(1, m),
    );
    assert!(qp.is_ok(), "{qp:?}");
}

#[test]
fn infinities_are_bounds_only_and_only_on_their_own_side() {
    let one = |a: f64, b: f64, f: f64, lo: f64, hi: f64| {
        Qp::new(
            DMatrix::from_element(1, 1, a),
            DVector::from_element(1, b),
            DMatrix::from_element(1, 1, f),
            DVector::from_element(1, lo),
            DVector::from_element(1, hi),
        )
    };
    assert!(one(1.0, 0.0, 1.0, -INF, INF).is_ok(), "a free row");
    assert!(matches!(
        one(INF, 0.0, 1.0, -1.0, 1.0),
        Err(QpError::NotFinite { what: "A", .. })
    ));
    assert!(matches!(
        one(1.0, -INF, 1.0, -1.0, 1.0),
        Err(QpError::NotFinite { what: "b", .. })
    ));
    assert!(matches!(
        one(1.0, 0.0, INF, -1.0, 1.0),
        Err(QpError::NotFinite { what: "F", .. })
    ));
    assert!(matches!(
        one(1.0, 0.0, 1.0, INF, INF),
        Err(QpError::Bounds { row: 0, .. })
    ));
    assert!(matches!(
        one(1.0, 0.0, 1.0, -INF, -INF),
        Err(QpError::Bounds { row: 0, .. })
    ));
    assert!(matches!(
        one(1.0, 0.0, 1.0, -1.0, f64::NAN),
        Err(QpError::Bounds { row: 0, .. })
    ));
    // An equality-like row lower = upper is a valid pair.
    assert!(one(1.0, 0.0, 1.0, 0.5, 0.5).is_ok());
    let nan_cost = one(1.0, 0.0, 1.0, -1.0, 1.0)
        .unwrap()
        .with_cost(Some(DMatrix::from_element(1, 1, f64::NAN)), None);
    assert!(matches!(
        nan_cost,
        Err(QpError::NotFinite { what: "Q", .. })
    ));
    let inf_linear = one(1.0, 0.0, 1.0, -1.0, 1.0)
        .unwrap()
        .with_cost(None, Some(DVector::from_element(1, -INF)));
    assert!(matches!(
        inf_linear,
        Err(QpError::NotFinite { what: "q", .. })
    ));
}

fn with_q(q: &[f64]) -> Result<Qp, QpError> {
    boxed(2, 1)
        .unwrap()
        .with_cost(Some(DMatrix::from_row_slice(2, 2, q)), None)
}

#[test]
fn the_symmetry_tolerance_scales_with_q() {
    // Up to 1e-12 of the largest entry (at least of 1), that much included.
    assert!(with_q(&[1.0, 0.0, 5e-13, 1.0]).is_ok(), "5e-13 on 1");
    assert!(with_q(&[1.0, 0.0, 1e-12, 1.0]).is_ok(), "1e-12 on 1");
    assert_eq!(
        with_q(&[1.0, 0.0, 3e-12, 1.0]),
        Err(QpError::NotPositiveDefinite),
        "3e-12 on 1"
    );
    assert!(with_q(&[1e4, 0.0, 5e-9, 1e4]).is_ok(), "5e-9 on 1e4");
    assert_eq!(
        with_q(&[1e4, 0.0, 3e-8, 1e4]),
        Err(QpError::NotPositiveDefinite),
        "3e-8 on 1e4"
    );
    // Tiny entries: the tolerance stays 1e-12, not 1e-12 of them.
    assert!(with_q(&[1e-3, 0.0, 5e-13, 1e-3]).is_ok(), "5e-13 on 1e-3");
    // Symmetric but indefinite, and with a wrong shape.
    assert_eq!(
        with_q(&[1.0, 2.0, 2.0, 1.0]),
        Err(QpError::NotPositiveDefinite)
    );
    assert!(matches!(
        boxed(2, 1)
            .unwrap()
            .with_cost(Some(DMatrix::identity(3, 3)), None),
        Err(QpError::Shape { what: "Q", .. })
    ));
    assert!(matches!(
        boxed(2, 1)
            .unwrap()
            .with_cost(None, Some(DVector::zeros(3))),
        Err(QpError::Shape { what: "q", .. })
    ));
}

/// A QP with equality matrix `a`, passed through the full-row-rank test the controller's
/// builder applies ([`Qp::full_row_rank`]).
fn with_a(rows: usize, a: &[f64]) -> Result<Qp, QpError> {
    Qp::new(
        DMatrix::from_row_slice(rows, 2, a),
        DVector::zeros(rows),
        DMatrix::zeros(0, 2),
        DVector::zeros(0),
        DVector::zeros(0),
    )
    .and_then(Qp::full_row_rank)
}

#[test]
fn the_rank_test_is_relative_to_the_largest_singular_value() {
    // Square and full rank: accepted.
    assert!(with_a(2, &[1.0, 0.0, 0.0, 1.0]).is_ok());
    // Singular values 1 and 1e-9 (ratio above 1e-10): accepted; 1e-11: dependent; the
    // ratio must exceed 1e-10, so exactly 1e-10 is dependent too.
    assert!(with_a(2, &[1.0, 0.0, 0.0, 1e-9]).is_ok());
    assert_eq!(
        with_a(2, &[1.0, 0.0, 0.0, 1e-10]),
        Err(QpError::RankDeficient { rows: 2, cols: 2 })
    );
    assert_eq!(
        with_a(2, &[1.0, 0.0, 0.0, 1e-11]),
        Err(QpError::RankDeficient { rows: 2, cols: 2 })
    );
    // The same ratios at scale 1e6: 1e6 and 1e-2 is fine, 1e6 and 1e-5 is not.
    assert!(with_a(2, &[1e6, 0.0, 0.0, 1e-2]).is_ok());
    assert_eq!(
        with_a(2, &[1e6, 0.0, 0.0, 1e-5]),
        Err(QpError::RankDeficient { rows: 2, cols: 2 })
    );
    // The same ratio at scale 1e-6: 1e-6 and 1e-14 is fine.
    assert!(with_a(2, &[1e-6, 0.0, 0.0, 1e-14]).is_ok());
    // A zero row, and more rows than variables.
    assert_eq!(
        with_a(1, &[0.0, 0.0]),
        Err(QpError::RankDeficient { rows: 1, cols: 2 })
    );
    assert_eq!(
        with_a(3, &[1.0, 0.0, 0.0, 1.0, 1.0, 1.0]),
        Err(QpError::RankDeficient { rows: 3, cols: 2 })
    );
    // Shapes: b, F, lower and upper must match.
    let bad_b = Qp::new(
        DMatrix::identity(1, 2),
        DVector::zeros(2),
        DMatrix::zeros(0, 2),
        DVector::zeros(0),
        DVector::zeros(0),
    );
    assert_eq!(
        bad_b.unwrap_err().to_string(),
        "b: expected 1 entries, got 2 entries"
    );
}
