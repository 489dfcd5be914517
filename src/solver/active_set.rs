//! A dual active-set solve (Goldfarb & Idnani 1983) of the projection network's own
//! equilibrium conditions, used as the networks' polish when many rows may be active:
//! it adds the most violated row and drops any row whose multiplier would change sign,
//! so it ends in a few steps where the network needs hundreds. The network keeps its
//! answer only if it meets the network's stopping rule: the equilibria are unchanged.

use super::network::{Network, factor};
use nalgebra::{DMatrix, DVector};

/// A row counts as independent of the active rows when its Schur complement exceeds
/// this share of G's largest diagonal entry (a row G barely moves is dependent too).
const INDEPENDENT: f64 = 1e-10;

/// The sign a row's state may take: ≥ 0 on its lower bound, ≤ 0 on its upper bound,
/// either on an equality row (lo = hi).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Member {
    row: usize,
    sign: f64,
}

/// How an active-set solve ended; each carries the number of active-set changes.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Outcome {
    /// A candidate equilibrium u.
    Solved(DVector<f64>, usize),
    /// A violated row no step can restore: a direction of u along which v stays put on
    /// the active rows and the dual objective grows without bound (a Farkas ray, for
    /// the network's certificate to check).
    Unbounded(DVector<f64>, usize),
    /// The active rows' block of G turned singular, or the changes exceeded a cap of
    /// 4 per row (degenerate cycling).
    Failed,
}

/// Finds u with v = G u + d such that every row with u = 0 has lo ≤ v ≤ hi (to within
/// `tolerance`) and every row with u ≠ 0 sits on the bound its sign names (u > 0: lo,
/// u < 0: hi) — the network's equilibrium, i.e. the QP's KKT point. Starts from u = 0
/// with the equality rows active.
pub(crate) fn solve(net: &Network, tolerance: f64) -> Outcome {
    let p = net.d.len();
    let g = net.g;
    let mut u = DVector::zeros(p);
    let mut v = net.d.clone();
    let mut active: Vec<Member> = Vec::new();
    let mut in_set = vec![false; p];
    let mut changes = 0;
    let cap = 4 * p + 16;
    let scale = (0..p).map(|i| g[(i, i)]).fold(0.0, f64::max);
    let equalities: Vec<usize> = (0..p).filter(|&i| net.lo[i] == net.hi[i]).collect();
    let mut pending = equalities.into_iter();
    loop {
        // The next row to add: the equality rows first, then the most violated row.
        let q = match pending.next() {
            Some(q) => q,
            None => {
                let mut best = (tolerance * 0.5, None);
                for i in (0..p).filter(|&i| !in_set[i]) {
                    let violation = (net.lo[i] - v[i]).max(v[i] - net.hi[i]);
                    if violation > best.0 {
                        best = (violation, Some(i));
                    }
                }
                match best.1 {
                    Some(q) => q,
                    None => return Outcome::Solved(u, changes),
                }
            }
        };
        let equality = net.lo[q] == net.hi[q];
        let bound = if v[q] < net.lo[q] {
            net.lo[q]
        } else {
            net.hi[q]
        };
        // The direction u_q moves in (u_q's sign once active).
        let sigma = if equality {
            if bound >= v[q] { 1.0 } else { -1.0 }
        } else if bound == net.lo[q] {
            1.0
        } else {
            -1.0
        };
        // Move u_q from 0 toward its bound, keeping the active rows on theirs, dropping
        // the rows whose state reaches 0 on the way.
        loop {
            changes += 1;
            if changes > cap {
                return Outcome::Failed;
            }
            let na = active.len();
            let z = if na > 0 {
                let block = DMatrix::from_fn(na, na, |r, c| g[(active[r].row, active[c].row)]);
                let col = DVector::from_fn(na, |r, _| -g[(active[r].row, q)]);
                match factor(block) {
                    Some(c) => c.solve(&col),
                    None => return Outcome::Failed,
                }
            } else {
                DVector::zeros(0)
            };
            // Change of v_q per unit change of u_q with the active rows held.
            let schur = g[(q, q)]
                + active
                    .iter()
                    .zip(z.iter())
                    .map(|(m, zr)| g[(q, m.row)] * zr)
                    .sum::<f64>();
            let primal = if schur > INDEPENDENT * scale {
                ((bound - v[q]) * sigma / schur).max(0.0)
            } else {
                f64::INFINITY
            };
            let mut dual = (f64::INFINITY, None);
            for (r, m) in active.iter().enumerate() {
                let rate = sigma * z[r];
                if m.sign * rate < 0.0 {
                    let t = (u[m.row] / -rate).max(0.0);
                    if t < dual.0 {
                        dual = (t, Some(r));
                    }
                }
            }
            let t = primal.min(dual.0);
            if !t.is_finite() {
                let mut ray = DVector::zeros(p);
                ray[q] = sigma;
                for (m, zr) in active.iter().zip(z.iter()) {
                    ray[m.row] = sigma * zr;
                }
                return Outcome::Unbounded(ray, changes);
            }
            u[q] += sigma * t;
            for (r, m) in active.iter().enumerate() {
                u[m.row] += sigma * t * z[r];
            }
            match dual.1 {
                Some(r) if dual.0 < primal => {
                    let m = active.remove(r);
                    u[m.row] = 0.0;
                    in_set[m.row] = false;
                    refresh(net, &u, &mut v);
                }
                _ => {
                    active.push(Member {
                        row: q,
                        sign: if equality { 0.0 } else { sigma },
                    });
                    in_set[q] = true;
                    if exact(net, &active, &mut u).is_none() {
                        return Outcome::Failed;
                    }
                    refresh(net, &u, &mut v);
                    break;
                }
            }
        }
    }
}

/// Puts the active rows exactly on their bounds: G_AA u_A = bound_A − d_A.
fn exact(net: &Network, active: &[Member], u: &mut DVector<f64>) -> Option<()> {
    let na = active.len();
    let block = DMatrix::from_fn(na, na, |r, c| net.g[(active[r].row, active[c].row)]);
    let rhs = DVector::from_fn(na, |r, _| {
        let m = active[r];
        let bound = if m.sign < 0.0 {
            net.hi[m.row]
        } else {
            net.lo[m.row]
        };
        bound - net.d[m.row]
    });
    let ua = factor(block)?.solve(&rhs);
    for (m, x) in active.iter().zip(ua.iter()) {
        u[m.row] = *x;
    }
    Some(())
}

/// v = G u + d over the rows with u ≠ 0.
fn refresh(net: &Network, u: &DVector<f64>, v: &mut DVector<f64>) {
    v.copy_from(net.d);
    for (j, &uj) in u.iter().enumerate() {
        if uj != 0.0 {
            v.axpy(uj, &net.g.column(j), 1.0);
        }
    }
}
