//! The rows each scheme adds for one critical point, checked entry by entry against
//! values worked out by hand (never read back from the code): eq. (5) `inequality`,
//! eq. (6) `sign`, eq. (2) `equality`; the safety-margin gate, `obstacle_velocity`,
//! `Tracking::Off`; the |OC| offset ρ n; and the joint-rate bounds from position limits.

// Indexing by row k reads like the equations.
#![allow(clippy::needless_range_loop)]

use clearance::qp::Qp;
use clearance::robot::JointLimits;
use clearance::scheme::{
    Activation, CriticalPoint, JointRateBounds, Partner, Scheme, SchemeParams, StepInput, Tracking,
    build_qp,
};
use nalgebra::{DMatrix, DVector, Matrix3xX, Point3, Unit, Vector3};

const N: usize = 7;
const TOL: f64 = 1e-12;

/// Je: a 3×7 end-effector Jacobian.
fn je() -> DMatrix<f64> {
    DMatrix::from_row_slice(
        3,
        N,
        &[
            1.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.1, //
            0.0, 1.0, 0.0, 0.0, 0.5, 0.0, 0.2, //
            0.0, 0.0, 1.0, 0.0, 0.0, 0.5, 0.3,
        ],
    )
}

/// Jc rows, written out so the expected rows below can be read off them.
const JC: [[f64; N]; 3] = [
    [0.2, 0.1, 0.0, 1.0, 0.0, 0.0, -0.4],
    [0.0, 0.3, 0.1, 0.0, 1.0, 0.0, 0.6],
    [0.1, 0.0, 0.2, 0.0, 0.0, 1.0, -0.2],
];

fn jc() -> Matrix3xX<f64> {
    Matrix3xX::from_row_slice(&JC.concat())
}

/// ṙe.
const RE_DOT: [f64; 3] = [0.01, 0.02, -0.03];
/// vO.
const V_O: [f64; 3] = [0.1, -0.2, 0.3];
/// n = (2, −3, 6)/7, a unit vector with no zero component.
const NORMAL: [f64; 3] = [2.0 / 7.0, -3.0 / 7.0, 6.0 / 7.0];

/// A point at clearance `distance` on a link of radius 0.05 along `normal`.
fn point(normal: [f64; 3], distance: f64) -> CriticalPoint {
    CriticalPoint {
        link: 4,
        shape: 0,
        partner: Partner::Obstacle(1),
        partner_shape: 0,
        link_point: Point3::new(0.3, -0.1, 0.8),
        obstacle_point: Point3::new(0.3, -0.1, 0.8) - Vector3::from(normal) * distance.max(0.0),
        normal: Unit::new_normalize(Vector3::from(normal)),
        distance,
        radius: 0.05,
        jacobian: jc(),
        obstacle_velocity: Vector3::from(V_O),
    }
}

/// The paper's form of eq. (5): c at full strength inside the margin.
fn params(obstacle_velocity: bool) -> SchemeParams {
    SchemeParams {
        c: 5e-4,
        escape_speed: 0.05,
        safety_margin: 0.05,
        obstacle_velocity,
        activation: Activation::Step,
        ..SchemeParams::default()
    }
}

fn bounds() -> JointRateBounds {
    JointRateBounds {
        lower: vec![-1.0, -1.1, -1.2, -1.3, -1.4, -1.5, -1.6],
        upper: vec![2.0, 2.1, 2.2, 2.3, 2.4, 2.5, 2.6],
    }
}

fn qp(scheme: Scheme, points: &[CriticalPoint], track: bool, p: &SchemeParams) -> Qp {
    let (je, b) = (je(), bounds());
    let input = StepInput {
        je: &je,
        re_dot: DVector::from_column_slice(&RE_DOT),
        points,
        bounds: &b,
        tracking: if track {
            Tracking::Exact
        } else {
            Tracking::Off
        },
    };
    build_qp(scheme, &input, p).unwrap_or_else(|e| panic!("{scheme}: {e}"))
}

fn close(got: f64, want: f64, what: &str) {
    assert!(
        (got - want).abs() <= TOL || got == want,
        "{what}: got {got}, want {want}"
    );
}

fn row_is(qp_row: Vec<f64>, want: &[f64], what: &str) {
    assert_eq!(qp_row.len(), want.len(), "{what}: length");
    for (j, (g, w)) in qp_row.iter().zip(want).enumerate() {
        close(*g, *w, &format!("{what}, column {j}"));
    }
}

fn f_row(q: &Qp, i: usize) -> Vec<f64> {
    q.f.row(i).iter().copied().collect()
}

fn a_row(q: &Qp, i: usize) -> Vec<f64> {
    q.a.row(i).iter().copied().collect()
}

/// The task rows Je θ̇ = ṙe come first in A.
fn assert_task_rows(q: &Qp, what: &str) {
    let je = je();
    for k in 0..3 {
        let want: Vec<f64> = je.row(k).iter().copied().collect();
        row_is(a_row(q, k), &want, &format!("{what}: task row {k}"));
        close(q.b[k], RE_DOT[k], &format!("{what}: task rhs {k}"));
    }
}

/// The last n rows of F are the identity with the joint-rate bounds, after `o` rows.
fn assert_bound_rows(q: &Qp, o: usize, what: &str) {
    assert_eq!(q.f.nrows(), o + N, "{what}: F has {o} obstacle rows + {N}");
    assert_eq!(q.f.ncols(), N);
    let b = bounds();
    for j in 0..N {
        let mut e = [0.0; N];
        e[j] = 1.0;
        row_is(f_row(q, o + j), &e, &format!("{what}: bound row {j}"));
        assert_eq!(q.lower[o + j], b.lower[j], "{what}: lower bound {j}");
        assert_eq!(q.upper[o + j], b.upper[j], "{what}: upper bound {j}");
    }
}

// ρ = 0.02 + 0.05 = 0.07, so C − O = ρ n = (0.02, −0.03, 0.06).
const OFFSET: [f64; 3] = [0.02, -0.03, 0.06];

#[test]
fn eq5_is_one_row_offset_times_jc_with_lower_c_plus_offset_dot_vo() {
    let q = qp(
        Scheme::Inequality,
        &[point(NORMAL, 0.02)],
        true,
        &params(true),
    );
    assert_eq!((q.a.nrows(), q.a.ncols()), (3, N));
    assert_task_rows(&q, "eq. 5");
    assert_bound_rows(&q, 1, "eq. 5");
    // (ρn)ᵀ Jc, column by column: 0.02·Jc0j − 0.03·Jc1j + 0.06·Jc2j
    let want = [
        0.02 * 0.2 + 0.06 * 0.1,                // 0.010
        0.02 * 0.1 - 0.03 * 0.3,                // −0.007
        -0.03 * 0.1 + 0.06 * 0.2,               // 0.009
        0.02,                                   //
        -0.03,                                  //
        0.06,                                   //
        0.02 * -0.4 - 0.03 * 0.6 + 0.06 * -0.2, // −0.038
    ];
    row_is(f_row(&q, 0), &want, "eq. 5 row");
    row_is(
        f_row(&q, 0),
        &[0.010, -0.007, 0.009, 0.02, -0.03, 0.06, -0.038],
        "eq. 5 row (decimals)",
    );
    // c + (ρn)·vO = 5e-4 + 0.002 + 0.006 + 0.018
    close(q.lower[0], 0.0265, "eq. 5 lower");
    assert_eq!(q.upper[0], f64::INFINITY, "eq. 5 upper");
}

#[test]
fn eq5_without_obstacle_velocity_has_lower_c() {
    let q = qp(
        Scheme::Inequality,
        &[point(NORMAL, 0.02)],
        true,
        &params(false),
    );
    assert_bound_rows(&q, 1, "eq. 5, vO off");
    close(q.lower[0], 5e-4, "eq. 5 lower, vO off");
    row_is(
        f_row(&q, 0),
        &[0.010, -0.007, 0.009, 0.02, -0.03, 0.06, -0.038],
        "eq. 5 row, vO off",
    );
}

#[test]
fn eq6_is_three_sign_rows_with_lower_sign_times_vo() {
    let q = qp(Scheme::Sign, &[point(NORMAL, 0.02)], true, &params(true));
    assert_eq!((q.a.nrows(), q.a.ncols()), (3, N));
    assert_task_rows(&q, "eq. 6");
    assert_bound_rows(&q, 3, "eq. 6");
    // sgn(C − O) = (+, −, +)
    let neg1: Vec<f64> = JC[1].iter().map(|v| -v).collect();
    row_is(f_row(&q, 0), &JC[0], "eq. 6 row x");
    row_is(f_row(&q, 1), &neg1, "eq. 6 row y");
    row_is(f_row(&q, 2), &JC[2], "eq. 6 row z");
    close(q.lower[0], 0.1, "eq. 6 lower x");
    close(q.lower[1], 0.2, "eq. 6 lower y (−1 · −0.2)");
    close(q.lower[2], 0.3, "eq. 6 lower z");
    for k in 0..3 {
        assert_eq!(q.upper[k], f64::INFINITY, "eq. 6 upper {k}");
    }
}

#[test]
fn eq6_gives_no_row_along_an_axis_where_c_minus_o_is_zero() {
    // n = (0.6, 0, −0.8): no y row; the z row has sign −1
    for zero in [0.0, -0.0] {
        let q = qp(
            Scheme::Sign,
            &[point([0.6, zero, -0.8], 0.02)],
            true,
            &params(true),
        );
        assert_bound_rows(&q, 2, "eq. 6 with a zero component");
        let neg2: Vec<f64> = JC[2].iter().map(|v| -v).collect();
        row_is(f_row(&q, 0), &JC[0], "eq. 6 row x");
        row_is(f_row(&q, 1), &neg2, "eq. 6 row z");
        close(q.lower[0], 0.1, "eq. 6 lower x");
        close(q.lower[1], -0.3, "eq. 6 lower z (−1 · 0.3)");
    }
}

#[test]
fn eq6_without_obstacle_velocity_has_lower_zero() {
    let q = qp(Scheme::Sign, &[point(NORMAL, 0.02)], true, &params(false));
    assert_bound_rows(&q, 3, "eq. 6, vO off");
    for k in 0..3 {
        assert_eq!(q.lower[k], 0.0, "eq. 6 lower {k}, vO off");
    }
    let neg1: Vec<f64> = JC[1].iter().map(|v| -v).collect();
    row_is(f_row(&q, 1), &neg1, "eq. 6 row y, vO off");
}

#[test]
fn eq2_is_three_equality_rows_jc_equal_vo_plus_escape_velocity() {
    let q = qp(
        Scheme::Equality,
        &[point(NORMAL, 0.02)],
        true,
        &params(true),
    );
    assert_eq!((q.a.nrows(), q.a.ncols()), (6, N));
    assert_task_rows(&q, "eq. 2");
    // no inequality rows besides the bounds
    assert_bound_rows(&q, 0, "eq. 2");
    // speed 0.05 · (1 − 0.02/0.05) = 0.03 along n = (2, −3, 6)/7
    let want = [0.1 + 0.06 / 7.0, -0.2 - 0.09 / 7.0, 0.3 + 0.18 / 7.0];
    for k in 0..3 {
        row_is(a_row(&q, 3 + k), &JC[k], &format!("eq. 2 row {k}"));
        close(q.b[3 + k], want[k], &format!("eq. 2 rhs {k}"));
    }
}

#[test]
fn eq2_without_obstacle_velocity_and_at_contact() {
    let q = qp(
        Scheme::Equality,
        &[point(NORMAL, 0.02)],
        true,
        &params(false),
    );
    let want = [0.06 / 7.0, -0.09 / 7.0, 0.18 / 7.0];
    for k in 0..3 {
        close(q.b[3 + k], want[k], &format!("eq. 2 rhs {k}, vO off"));
    }
    // at zero clearance the full escape speed 0.05; penetrating: still 0.05 (documented:
    // the speed falls from escape_speed at contact, it does not grow further inside)
    for d in [0.0, -0.01] {
        let q = qp(Scheme::Equality, &[point(NORMAL, d)], true, &params(false));
        let want = [0.1 / 7.0, -0.15 / 7.0, 0.3 / 7.0];
        for k in 0..3 {
            close(q.b[3 + k], want[k], &format!("eq. 2 rhs {k} at d = {d}"));
        }
    }
    // just inside the margin: almost no escape velocity, only vO
    let q = qp(
        Scheme::Equality,
        &[point(NORMAL, 0.05 - 1e-9)],
        true,
        &params(true),
    );
    for k in 0..3 {
        assert!(
            (q.b[3 + k] - V_O[k]).abs() < 1e-8,
            "eq. 2 rhs {k} at the margin"
        );
    }
}

#[test]
fn a_point_at_or_beyond_the_margin_gives_no_rows() {
    for d in [0.05, 0.05 + 1e-12, 0.06, 1.0] {
        for scheme in [
            Scheme::Inequality,
            Scheme::Sign,
            Scheme::Equality,
            Scheme::None,
        ] {
            let q = qp(scheme, &[point(NORMAL, d)], true, &params(true));
            let what = format!("{scheme} at d = {d}");
            assert_eq!(q.a.nrows(), 3, "{what}: only the task rows");
            assert_task_rows(&q, &what);
            assert_bound_rows(&q, 0, &what);
        }
    }
    // and `none` ignores even a point inside the margin
    let q = qp(Scheme::None, &[point(NORMAL, 0.01)], true, &params(true));
    assert_eq!(q.a.nrows(), 3);
    assert_bound_rows(&q, 0, "none inside the margin");
}

#[test]
fn only_the_active_points_give_rows_in_their_order() {
    let far = point(NORMAL, 0.07);
    let a = point(NORMAL, 0.02);
    let b = point([0.6, 0.0, -0.8], 0.01);
    let q = qp(
        Scheme::Inequality,
        &[far.clone(), a.clone(), far.clone(), b.clone()],
        true,
        &params(true),
    );
    assert_bound_rows(&q, 2, "two of four points active");
    row_is(
        f_row(&q, 0),
        &[0.010, -0.007, 0.009, 0.02, -0.03, 0.06, -0.038],
        "first active row",
    );
    // ρ = 0.01 + 0.05 = 0.06: C − O = (0.036, 0, −0.048)
    let want: Vec<f64> = (0..N)
        .map(|j| 0.036 * JC[0][j] - 0.048 * JC[2][j])
        .collect();
    row_is(f_row(&q, 1), &want, "second active row");
    close(
        q.lower[1],
        5e-4 + 0.036 * 0.1 - 0.048 * 0.3,
        "second active lower",
    );
    let q = qp(Scheme::Sign, &[far, a, b], true, &params(true));
    assert_bound_rows(&q, 5, "sign: 3 + 2 rows");
}

#[test]
fn track_false_drops_the_task_rows() {
    let p = [point(NORMAL, 0.02)];
    let q = qp(Scheme::Inequality, &p, false, &params(true));
    assert_eq!((q.a.nrows(), q.a.ncols()), (0, N));
    assert_eq!(q.b.len(), 0);
    assert_bound_rows(&q, 1, "eq. 5 untracked");
    close(q.lower[0], 0.0265, "eq. 5 lower untracked");
    let q = qp(Scheme::Sign, &p, false, &params(true));
    assert_eq!(q.a.nrows(), 0);
    assert_bound_rows(&q, 3, "eq. 6 untracked");
    let q = qp(Scheme::Equality, &p, false, &params(true));
    assert_eq!(
        (q.a.nrows(), q.a.ncols()),
        (3, N),
        "eq. 2 untracked: Jc rows only"
    );
    let want = [0.1 + 0.06 / 7.0, -0.2 - 0.09 / 7.0, 0.3 + 0.18 / 7.0];
    for k in 0..3 {
        row_is(a_row(&q, k), &JC[k], &format!("eq. 2 untracked row {k}"));
        close(q.b[k], want[k], &format!("eq. 2 untracked rhs {k}"));
    }
    let q = qp(Scheme::None, &p, false, &params(true));
    assert_eq!(q.a.nrows(), 0);
    assert_bound_rows(&q, 0, "none untracked");
}

// ---- the |OC| offset ρ n ----

fn offset_of(normal: [f64; 3], distance: f64, radius: f64) -> Vector3<f64> {
    let mut p = point(normal, distance);
    p.radius = radius;
    p.offset()
}

fn vec_close(got: Vector3<f64>, want: [f64; 3], what: &str) {
    for k in 0..3 {
        close(got[k], want[k], &format!("{what}[{k}]"));
    }
}

#[test]
fn offset_is_normal_times_clearance_plus_radius() {
    vec_close(offset_of(NORMAL, 0.02, 0.05), OFFSET, "d 0.02, r 0.05");
    // ρ = 0.3 + 0.06 = 0.36 along (0.6, 0, −0.8)
    vec_close(
        offset_of([0.6, 0.0, -0.8], 0.3, 0.06),
        [0.216, 0.0, -0.288],
        "d 0.3, r 0.06",
    );
    // a point-like link (radius 0) at 0.7 m: ρ = 0.7
    vec_close(offset_of(NORMAL, 0.7, 0.0), [0.2, -0.3, 0.6], "d 0.7, r 0");
    // zero clearance: ρ = radius
    vec_close(
        offset_of([0.0, 1.0, 0.0], 0.0, 0.05),
        [0.0, 0.05, 0.0],
        "touching",
    );
}

#[test]
fn offset_when_penetrating_is_kept_at_least_half_the_radius_and_1mm() {
    // shallow: d + r = 0.04 > r/2 = 0.025
    vec_close(
        offset_of([1.0, 0.0, 0.0], -0.01, 0.05),
        [0.04, 0.0, 0.0],
        "d −0.01, r 0.05",
    );
    // deep: d + r = 0.01 < r/2 = 0.025 → 0.025
    vec_close(
        offset_of([1.0, 0.0, 0.0], -0.04, 0.05),
        [0.025, 0.0, 0.0],
        "d −0.04, r 0.05",
    );
    // beyond the axis: d + r < 0 → r/2
    vec_close(
        offset_of([0.0, 0.0, -1.0], -0.09, 0.05),
        [0.0, 0.0, -0.025],
        "d −0.09, r 0.05",
    );
    // thin link: d + r = 1e-4, r/2 = 5e-4 → 1e-3
    vec_close(
        offset_of([0.0, -1.0, 0.0], -9e-4, 1e-3),
        [0.0, -1e-3, 0.0],
        "d −9e-4, r 1e-3",
    );
    // radius 0, touching: 1e-3 along n
    vec_close(
        offset_of(NORMAL, 0.0, 0.0),
        [2e-3 / 7.0, -3e-3 / 7.0, 6e-3 / 7.0],
        "d 0, r 0",
    );
}

#[test]
fn the_offset_of_a_penetrating_point_enters_the_eq5_row() {
    // d = −0.04, r = 0.05: ρ = 0.025 along x, so the row is 0.025 · Jc row x
    let mut p = point([1.0, 0.0, 0.0], -0.04);
    p.radius = 0.05;
    let q = qp(Scheme::Inequality, &[p], true, &params(true));
    let want: Vec<f64> = JC[0].iter().map(|v| 0.025 * v).collect();
    row_is(f_row(&q, 0), &want, "eq. 5 row, penetrating");
    close(q.lower[0], 5e-4 + 0.025 * 0.1, "eq. 5 lower, penetrating");
}

// ---- joint-rate bounds from position limits ----

fn limits(lower: f64, upper: f64, velocity: f64) -> JointLimits {
    JointLimits {
        lower,
        upper,
        velocity,
        effort: 100.0,
    }
}

/// with_positions for one joint: (lower, upper).
fn one(l: JointLimits, q: f64, dt: f64) -> (f64, f64) {
    let b = JointRateBounds::with_positions(&[l], &[q], dt);
    assert_eq!((b.lower.len(), b.upper.len()), (1, 1));
    (b.lower[0], b.upper[0])
}

fn pair_close(got: (f64, f64), want: (f64, f64), what: &str) {
    assert!(
        (got.0 - want.0).abs() < 1e-9 && (got.1 - want.1).abs() < 1e-9,
        "{what}: got {got:?}, want {want:?}"
    );
}

#[test]
fn velocity_bounds_are_plus_minus_v() {
    let b = JointRateBounds::velocity(&[limits(-1.0, 1.0, 2.0), limits(-3.0, 0.5, 0.7)]);
    assert_eq!(b.lower, vec![-2.0, -0.7]);
    assert_eq!(b.upper, vec![2.0, 0.7]);
}

#[test]
fn far_from_the_limits_the_bounds_are_the_velocity_limits() {
    let l = limits(-1.0, 1.0, 2.0);
    // 0.02 rad from a limit in 0.01 s is 2 rad/s: just the velocity limit
    for q in [0.0, 0.5, -0.5, 0.98, -0.98] {
        pair_close(one(l, q, 0.01), (-2.0, 2.0), &format!("q = {q}"));
    }
    // continuous joint
    let c = limits(f64::NEG_INFINITY, f64::INFINITY, 1.5);
    pair_close(one(c, 123.0, 0.01), (-1.5, 1.5), "continuous joint");
}

#[test]
fn near_a_limit_the_bound_is_the_distance_over_dt() {
    let l = limits(-1.0, 1.0, 2.0);
    // (1 − 0.995)/0.01 = 0.5
    pair_close(one(l, 0.995, 0.01), (-2.0, 0.5), "near the upper limit");
    // (−1 + 0.99)/0.01 = −1
    pair_close(one(l, -0.99, 0.01), (-1.0, 2.0), "near the lower limit");
    // at the limit: may not move further
    pair_close(one(l, 1.0, 0.01), (-2.0, 0.0), "at the upper limit");
    pair_close(one(l, -1.0, 0.01), (0.0, 2.0), "at the lower limit");
    // a long step: both limits bind, (−1 − 0.2)/1 and (1 − 0.2)/1
    pair_close(one(l, 0.2, 1.0), (-1.2, 0.8), "dt = 1 s");
    // a narrow range: (0.1 − 0.12)/0.05 = −0.4, (0.15 − 0.12)/0.05 = 0.6
    pair_close(
        one(limits(0.1, 0.15, 3.0), 0.12, 0.05),
        (-0.4, 0.6),
        "narrow range",
    );
}

#[test]
fn outside_the_range_the_joint_may_not_move_further_out() {
    let l = limits(-1.0, 1.0, 2.0);
    // well outside (more than v·dt = 0.02 out): the outward bound is 0, the other ±v
    pair_close(one(l, 1.5, 0.01), (-2.0, 0.0), "above the upper limit");
    pair_close(one(l, -1.3, 0.01), (0.0, 2.0), "below the lower limit");
    // slightly outside: whatever the design, it may not move further out, may move
    // back at full speed, and the bounds are consistent
    for q in [1.005, 1.01, 1.019, 1.021, 1.1] {
        let (lo, hi) = one(l, q, 0.01);
        assert!(hi <= 0.0 && lo == -2.0 && lo <= hi, "q = {q}: ({lo}, {hi})");
    }
    for q in [-1.005, -1.01, -1.019, -1.021, -1.1] {
        let (lo, hi) = one(l, q, 0.01);
        assert!(lo >= 0.0 && hi == 2.0 && lo <= hi, "q = {q}: ({lo}, {hi})");
    }
}

#[test]
fn with_positions_treats_each_joint_on_its_own() {
    let ls = [
        limits(-1.0, 1.0, 2.0),
        limits(-1.0, 1.0, 2.0),
        limits(0.0, 2.0, 0.5),
        limits(-1.0, 1.0, 2.0),
    ];
    let b = JointRateBounds::with_positions(&ls, &[0.0, 0.995, 1.998, 1.5], 0.01);
    let want_lo = [-2.0, -2.0, -0.5, -2.0];
    let want_hi = [2.0, 0.5, 0.2, 0.0];
    for j in 0..4 {
        pair_close(
            (b.lower[j], b.upper[j]),
            (want_lo[j], want_hi[j]),
            &format!("joint {j}"),
        );
    }
}

// ---- best-effort tracking: the task as the cost, not as rows ----

#[test]
fn best_effort_puts_je_transpose_je_plus_damping_in_the_cost_and_drops_the_task_rows() {
    let (je, b) = (je(), bounds());
    let input = StepInput {
        je: &je,
        re_dot: DVector::from_column_slice(&RE_DOT),
        points: &[point(NORMAL, 0.02)],
        bounds: &b,
        tracking: Tracking::BestEffort { damping: 0.5 },
    };
    let q = build_qp(Scheme::Inequality, &input, &params(true)).unwrap();
    assert_eq!(q.m(), 0, "no task rows");
    assert_bound_rows(&q, 1, "best effort");
    // Q = JeᵀJe + λI: the columns of Je are e_x, e_y, e_z, ½e_x, ½e_y, ½e_z and
    // (0.1, 0.2, 0.3), so e.g. Q₀₀ = 1 + 0.5, Q₀₃ = 0.5, Q₃₃ = 0.25 + 0.5,
    // Q₆₆ = 0.01 + 0.04 + 0.09 + 0.5, Q₂₆ = 0.3, Q₅₆ = 0.15, Q₀₁ = 0.
    let cost = q.cost.as_ref().expect("a cost matrix");
    assert_eq!(cost.shape(), (N, N));
    for (i, j, want) in [
        (0, 0, 1.5),
        (0, 3, 0.5),
        (3, 0, 0.5),
        (3, 3, 0.75),
        (6, 6, 0.64),
        (2, 6, 0.3),
        (5, 6, 0.15),
        (4, 6, 0.1),
        (0, 1, 0.0),
        (3, 4, 0.0),
    ] {
        close(cost[(i, j)], want, &format!("Q[{i}][{j}]"));
    }
    // q = −Jeᵀṙe with ṙe = (0.01, 0.02, −0.03).
    let linear = q.linear.as_ref().expect("a linear cost");
    let want = [-0.01, -0.02, 0.03, -0.005, -0.01, 0.015, 0.004];
    for j in 0..N {
        close(linear[j], want[j], &format!("q[{j}]"));
    }
    // The cost is the tracking error: ½‖Je x − ṙe‖² + ½λ‖x‖² − ½‖ṙe‖², so at x = e₆
    // (tool velocity (0.1, 0.2, 0.3)): ½(0.09² + 0.18² + 0.33²) + ¼ − ½·0.0014.
    let mut x = nalgebra::DVector::zeros(N);
    x[6] = 1.0;
    let err = 0.5 * (0.09_f64.powi(2) + 0.18_f64.powi(2) + 0.33_f64.powi(2));
    close(
        q.objective(&x),
        err + 0.25 - 0.5 * 0.0014,
        "objective at e₆",
    );
}

#[test]
fn exact_and_off_tracking_keep_the_identity_cost() {
    for track in [true, false] {
        let q = qp(
            Scheme::Inequality,
            &[point(NORMAL, 0.02)],
            track,
            &params(true),
        );
        assert!(q.cost.is_none() && q.linear.is_none(), "track {track}");
    }
}

// ---- the distances of the rows' constants ----

#[test]
fn activation_stop_and_measuring_distances() {
    let p = SchemeParams {
        safety_margin: 0.05,
        influence_distance: Some(0.3),
        stop_distance: None,
        ..SchemeParams::default()
    };
    // The damper acts within its influence distance, every other scheme within the margin.
    close(p.activation_distance(Scheme::Damper), 0.3, "damper d_i");
    for s in [
        Scheme::Inequality,
        Scheme::Sign,
        Scheme::Equality,
        Scheme::None,
    ] {
        close(p.activation_distance(s), 0.05, &format!("{s} margin"));
        // d_s defaults to a fifth of the activation distance
        close(p.stop_distance_for(s), 0.01, &format!("{s} d_s"));
    }
    close(p.stop_distance_for(Scheme::Damper), 0.06, "damper d_s");
    // Distances are measured out to the farthest activation distance.
    close(
        p.measuring_range(),
        0.3,
        "measuring range, d_i beyond the margin",
    );
    let inside = SchemeParams {
        influence_distance: Some(0.02),
        ..p
    };
    close(
        inside.measuring_range(),
        0.05,
        "measuring range, d_i inside",
    );
    let none = SchemeParams {
        influence_distance: None,
        ..p
    };
    close(none.activation_distance(Scheme::Damper), 0.05, "d_i unset");
    close(none.measuring_range(), 0.05, "measuring range, d_i unset");
    let fixed = SchemeParams {
        stop_distance: Some(0.02),
        ..p
    };
    close(fixed.stop_distance_for(Scheme::Damper), 0.02, "d_s set");
    close(fixed.stop_distance_for(Scheme::Sign), 0.02, "d_s set");
    // The gate: strictly below the activation distance.
    assert!(p.is_active(Scheme::Sign, 0.049) && p.is_active(Scheme::Sign, -0.01));
    assert!(!p.is_active(Scheme::Sign, 0.05) && !p.is_active(Scheme::Sign, 0.2));
    assert!(p.is_active(Scheme::Damper, 0.2) && !p.is_active(Scheme::Damper, 0.3));
}

#[test]
fn the_damper_rate_falls_linearly_from_the_stop_distance() {
    let p = SchemeParams {
        safety_margin: 0.05,
        damper_gain: 0.5,
        stop_distance: None,
        influence_distance: Some(0.25),
        ..SchemeParams::default()
    };
    // −ξ (d − d_s)/(d_m − d_s) with d_s = 0.01, d_m = 0.05.
    close(
        p.damper_rate(Scheme::Inequality, 0.05),
        -0.5,
        "at the margin",
    );
    close(p.damper_rate(Scheme::Inequality, 0.03), -0.25, "half way");
    close(p.damper_rate(Scheme::Inequality, 0.01), 0.0, "at d_s");
    close(p.damper_rate(Scheme::Inequality, 0.0), 0.125, "at contact");
    // The damper's own: d_s = 0.05, d_i = 0.25.
    close(
        p.damper_rate(Scheme::Damper, 0.15),
        -0.25,
        "damper half way",
    );
}

// ---- names ----

#[test]
fn schemes_and_activations_by_name() {
    let names = ["inequality", "damper", "sign", "equality", "none"];
    for (s, name) in Scheme::ALL.into_iter().zip(names) {
        assert_eq!(s.name(), name);
        assert_eq!(s.to_string(), name);
        assert_eq!(name.parse::<Scheme>(), Ok(s));
    }
    let e = "eq5".parse::<Scheme>().unwrap_err();
    assert_eq!(
        e,
        "unknown scheme 'eq5'; expected one of: inequality, damper, sign, equality, none"
    );
    for (a, name) in Activation::ALL.into_iter().zip(["step", "smooth"]) {
        assert_eq!(a.name(), name);
        assert_eq!(a.to_string(), name);
        assert_eq!(name.parse::<Activation>(), Ok(a));
    }
    assert!(
        "linear"
            .parse::<Activation>()
            .unwrap_err()
            .contains("'linear'")
    );
}

// ---- deliverable bounds: braking distance and the acceleration window ----

/// deliverable for one joint of limits ±1 rad, 2 rad/s, accelerating at `a`.
fn deliverable_one(q: f64, prev: f64, a: f64, dt: f64) -> (f64, f64) {
    let b = JointRateBounds::deliverable(&[limits(-1.0, 1.0, 2.0)], &[q], dt, &[prev], &[a]);
    (b.lower[0], b.upper[0])
}

#[test]
fn deliverable_bounds_brake_within_the_room_left() {
    // 0.01 rad below the upper limit at a = 10, dt = 0.001: braking by 0.01 rad/s per
    // step from u covers u·dt/2 + u²/20, so it can still stop from
    // u = −0.005 + √(0.005² + 0.2) ≈ 0.44224 (continuous time: √0.2 ≈ 0.44721); one
    // step would allow min(0.01/0.001, 2) = 2; the window 0.45 ± 0.01.
    let u = -0.005 + (0.005f64.powi(2) + 0.2).sqrt();
    pair_close(
        deliverable_one(0.99, 0.45, 10.0, 0.001),
        (0.44, u),
        "braking toward the upper limit",
    );
    // The mirror image near the lower limit.
    pair_close(
        deliverable_one(-0.99, -0.45, 10.0, 0.001),
        (-u, -0.44),
        "braking toward the lower limit",
    );
}

#[test]
fn a_command_the_window_cannot_reach_gets_the_hardest_braking() {
    // Moving down at −1.9 rad/s, 0.001 rad above the lower limit: the position bound
    // asks for at least −0.1 but the window is [−2.0, −1.8]; it brakes to −1.8.
    pair_close(
        deliverable_one(-0.999, -1.9, 10.0, 0.01),
        (-1.8, -1.8),
        "above the window",
    );
}

#[test]
fn outside_its_range_a_joint_that_cannot_come_back_in_one_step_and_still_brake_may_not_move_out() {
    // Limits [0, 0.1], 2 rad/s, dt = 0.5, a = 0.5, at q = −0.5: coming back in one step
    // takes ≥ (0 + 0.5)/0.5 = 1 rad/s, but braking before the upper limit, 0.6 rad away,
    // allows at most B = −0.125 + √(0.125² + 0.6) ≈ 0.6596. The joint then only may not
    // move further out (≥ 0), and the window 0.9 ± 0.25 gives [0.65, B]. The mirror
    // image above the range gives [−B, −0.65].
    let brake = -0.125 + (0.125f64.powi(2) + 0.6).sqrt();
    let below =
        JointRateBounds::deliverable(&[limits(0.0, 0.1, 2.0)], &[-0.5], 0.5, &[0.9], &[0.5]);
    pair_close(
        (below.lower[0], below.upper[0]),
        (0.65, brake),
        "below the range",
    );
    let above =
        JointRateBounds::deliverable(&[limits(-0.1, 0.0, 2.0)], &[0.5], 0.5, &[-0.9], &[0.5]);
    pair_close(
        (above.lower[0], above.upper[0]),
        (-brake, -0.65),
        "above the range",
    );
    // Nowhere on a grid of positions in and around [0, 0.1], last commands, motors and
    // steps do the bounds cross.
    for qi in -30..=30 {
        for pi in -8..=8 {
            for (a, dt) in [(0.1, 0.5), (0.5, 0.5), (10.0, 0.01), (100.0, 0.001)] {
                let (q, prev) = (0.05 + 0.02 * qi as f64, 0.25 * pi as f64);
                let b =
                    JointRateBounds::deliverable(&[limits(0.0, 0.1, 2.0)], &[q], dt, &[prev], &[a]);
                assert!(
                    b.lower[0] <= b.upper[0],
                    "q {q}, prev {prev}, a {a}, dt {dt}: {b:?}"
                );
            }
        }
    }
}

#[test]
fn exactly_v_dt_beyond_a_limit_the_only_rate_back_is_full_speed() {
    // q = 2 above the upper limit 1 with v·dt = 1: reaching the limit in one step takes
    // exactly −v, which is also the most the velocity limit allows.
    pair_close(one(limits(-1.0, 1.0, 2.0), 2.0, 0.5), (-2.0, -2.0), "above");
    pair_close(one(limits(-1.0, 1.0, 2.0), -2.0, 0.5), (2.0, 2.0), "below");
}

#[test]
fn a_joint_driven_into_its_limit_under_deliverable_bounds_never_passes_it() {
    // One joint (limits ±1 rad, 2 rad/s) starts at rest at −0.9 and is commanded, step
    // after step, the fastest rate toward +1 the bounds allow; its position integrates
    // exactly (θ ← θ + u·dt, the kinematic twin). The braking bound must keep the window
    // reachable all the way (no step forced past the bounds by the window) and the
    // joint within a·dt²/8 of its limit — with the continuous-time √(2a·room) the window
    // is left behind on the way in (checked for the record below).
    let l = limits(-1.0, 1.0, 2.0);
    for (a, dt) in [
        (0.5, 0.05),
        (3.0, 0.01),
        (10.0, 0.005),
        (40.0, 0.001),
        (200.0, 0.02),
    ] {
        let (mut q, mut prev) = (-0.9, 0.0);
        let mut worst: f64 = f64::NEG_INFINITY;
        for step in 0..20_000 {
            let b = JointRateBounds::deliverable(&[l], &[q], dt, &[prev], &[a]);
            let u = b.upper[0];
            assert!(
                u >= prev - a * dt * (1.0 + 1e-12) && u <= prev + a * dt * (1.0 + 1e-12),
                "a {a}, dt {dt}, step {step}: {u} outside the window around {prev}"
            );
            q += u * dt;
            prev = u;
            worst = worst.max(q - l.upper);
        }
        assert!(
            worst <= a * dt * dt / 8.0 + 1e-9,
            "a {a}, dt {dt}: past by {worst}"
        );
        assert!(
            worst > -1e-3,
            "a {a}, dt {dt}: it reaches the limit ({worst})"
        );
    }
    // The continuous-time bound, for the record: at a = 10, dt = 0.005 it asks the motor
    // to slow faster than a·dt somewhere on the way in.
    let (a, dt) = (10.0, 0.005);
    let (mut q, mut prev, mut left_window) = (-0.9, 0.0_f64, false);
    for _ in 0..20_000 {
        let room = l.upper - q;
        let continuous = (2.0 * a * room.max(0.0)).sqrt().min(room / dt).min(2.0);
        let u = continuous.min(prev + a * dt);
        left_window |= u < prev - a * dt * (1.0 + 1e-12);
        q += u * dt;
        prev = u;
    }
    assert!(left_window);
}
