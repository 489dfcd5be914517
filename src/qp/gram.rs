//! How well conditioned A Aᵀ is, cheaply: the rank test and the check's least squares
//! both ask it of every control step's task rows (m = 3 to 6), where nalgebra's general
//! Cholesky and inverse spent most of their time allocating.

use nalgebra::DMatrix;

/// Above this m the bound is taken with nalgebra's general routines.
const SMALL: usize = 8;

/// ‖(AAᵀ)⁻¹‖_F · ‖AAᵀ‖_F, an upper bound on the condition number of A Aᵀ; `None` when
/// A Aᵀ is not positive definite (its Cholesky factorization fails) or a number is not
/// finite. For m ≤ 8 on the stack: L Lᵀ = A Aᵀ, then (AAᵀ)⁻¹ = L⁻ᵀ L⁻¹.
// Triangular loops over index ranges read as the formulas they are.
#[allow(clippy::needless_range_loop)]
pub(crate) fn gram_condition_bound(a: &DMatrix<f64>) -> Option<f64> {
    let m = a.nrows();
    if m == 0 {
        // No rows: an empty A Aᵀ, nothing to be ill conditioned.
        return Some(0.0);
    }
    if m > SMALL {
        let g = a * a.transpose();
        let norm = g.norm();
        let bound = g.cholesky()?.inverse().norm() * norm;
        return bound.is_finite().then_some(bound);
    }
    let mut g = [[0.0_f64; SMALL]; SMALL];
    let mut norm2 = 0.0;
    for i in 0..m {
        for j in 0..=i {
            let v = a.row(i).dot(&a.row(j));
            g[i][j] = v;
            norm2 += if i == j { v * v } else { 2.0 * v * v };
        }
    }
    // Cholesky, lower triangle in place.
    let mut l = [[0.0_f64; SMALL]; SMALL];
    for j in 0..m {
        let mut d = g[j][j];
        for k in 0..j {
            d -= l[j][k] * l[j][k];
        }
        if !(d > 0.0) {
            return None;
        }
        let djj = d.sqrt();
        l[j][j] = djj;
        for i in j + 1..m {
            let mut s = g[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            l[i][j] = s / djj;
        }
    }
    // L⁻¹, lower triangular, column by column.
    let mut inv = [[0.0_f64; SMALL]; SMALL];
    for c in 0..m {
        for i in c..m {
            let mut s = if i == c { 1.0 } else { 0.0 };
            for k in c..i {
                s -= l[i][k] * inv[k][c];
            }
            inv[i][c] = s / l[i][i];
        }
    }
    // ‖L⁻ᵀ L⁻¹‖_F²: entry (i, j) is Σ_k inv[k][i] inv[k][j] over k ≥ max(i, j).
    let mut inv2 = 0.0;
    for i in 0..m {
        for j in 0..m {
            let v: f64 = (i.max(j)..m).map(|k| inv[k][i] * inv[k][j]).sum();
            inv2 += v * v;
        }
    }
    let bound = (inv2 * norm2).sqrt();
    bound.is_finite().then_some(bound)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn the_bound_is_nalgebras_to_rounding_small_and_large() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for (m, n) in [(1, 7), (3, 7), (6, 7), (8, 9), (10, 12)] {
            for _ in 0..40 {
                let a = DMatrix::from_fn(m, n, |_, _| rng.random_range(-1.0..1.0));
                let g = &a * a.transpose();
                let want = g.clone().cholesky().unwrap().inverse().norm() * g.norm();
                let got = gram_condition_bound(&a).unwrap();
                assert!(
                    (got - want).abs() <= 1e-9 * want,
                    "{m}×{n}: {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn dependent_rows_have_no_bound_or_a_huge_one() {
        // Row 3 = row 1 + row 2: A Aᵀ is singular (its last pivot is rounding or below).
        let a = DMatrix::from_row_slice(
            3,
            4,
            &[1.0, 2.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 3.0, 1.0, 1.0],
        );
        assert!(gram_condition_bound(&a).is_none_or(|b| b > 1e12));
        assert_eq!(gram_condition_bound(&DMatrix::zeros(2, 3)), None);
        assert_eq!(gram_condition_bound(&DMatrix::zeros(0, 3)), Some(0.0));
    }
}
