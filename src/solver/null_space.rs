//! A null-space basis and the least-norm solution of A x = b from a Householder QR of
//! Aᵀ (n×m, m ≤ n): Aᵀ = Q [R; 0], the last n − m columns of Q span A's null space and
//! x = Q [R⁻ᵀb; 0]. Written out for the small sizes of a control step (n = 7, m = 3),
//! where a general QR of [Aᵀ | I] cost a tenth of the whole run.

use nalgebra::{DMatrix, DVector};

/// The null space of A and the least-norm solution of A x = b.
pub(crate) struct NullSpace {
    /// An orthonormal basis of {x : A x = 0}, n × (n − m).
    pub basis: DMatrix<f64>,
    /// The least-norm x with A x = b.
    pub least_norm: DVector<f64>,
}

/// Reflects `x` by H = I − 2vvᵀ (`v` a unit vector supported on rows `k..`).
fn reflect(v: &[f64], k: usize, x: &mut [f64]) {
    let d: f64 = 2.0 * v[k..].iter().zip(&x[k..]).map(|(a, b)| a * b).sum::<f64>();
    for (xi, vi) in x[k..].iter_mut().zip(&v[k..]) {
        *xi -= d * vi;
    }
}

/// The [`NullSpace`] from `at` = Aᵀ (n×m) and `b` (m); `None` when a column of Aᵀ
/// vanishes on the way (below 1e-14 of its norm: A rank deficient) or a number is not
/// finite.
pub(crate) fn null_space(at: &DMatrix<f64>, b: &DVector<f64>) -> Option<NullSpace> {
    let (n, m) = at.shape();
    // Column-major: column j of Aᵀ is w[j·n .. (j + 1)·n]; reflector k likewise in v.
    let mut w: Vec<f64> = at.as_slice().to_vec();
    let mut v = vec![0.0; n * m];
    for k in 0..m {
        let whole = at.column(k).norm();
        let col = &w[k * n..(k + 1) * n];
        let norm = col[k..].iter().map(|x| x * x).sum::<f64>().sqrt();
        // What is left of the column off the earlier ones: rounding only, when A's rows
        // are dependent (a validated Qp has σmin/σmax > 1e-10, far above this).
        if !(norm > 1e-14 * whole) || !norm.is_finite() {
            return None;
        }
        let alpha = if col[k] > 0.0 { -norm } else { norm };
        let vk = &mut v[k * n..(k + 1) * n];
        vk[k..].copy_from_slice(&col[k..]);
        vk[k] -= alpha;
        let vn = vk[k..].iter().map(|x| x * x).sum::<f64>().sqrt();
        if !(vn > 0.0) {
            return None;
        }
        vk[k..].iter_mut().for_each(|x| *x /= vn);
        let vk = &v[k * n..(k + 1) * n];
        for j in k..m {
            reflect(vk, k, &mut w[j * n..(j + 1) * n]);
        }
    }
    // Q x = H₀ H₁ … H_{m−1} x: the last reflector first.
    let apply_q = |x: &mut [f64]| {
        for k in (0..m).rev() {
            reflect(&v[k * n..(k + 1) * n], k, x);
        }
    };
    let mut basis = DMatrix::zeros(n, n - m);
    for j in m..n {
        let mut col = basis.column_mut(j - m);
        let e = col.as_mut_slice();
        e[j] = 1.0;
        apply_q(e);
    }
    // Rᵀ y = b (R is w's top m×m, upper triangular: R[k, i] = w[i·n + k]), x = Q [y; 0].
    let mut y = vec![0.0; n];
    for i in 0..m {
        let mut s = b[i];
        for k in 0..i {
            s -= w[i * n + k] * y[k];
        }
        y[i] = s / w[i * n + i];
    }
    apply_q(&mut y);
    let least_norm = DVector::from_vec(y);
    (basis
        .as_slice()
        .iter()
        .chain(least_norm.as_slice())
        .all(|v| v.is_finite()))
    .then_some(NullSpace { basis, least_norm })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_basis_of_the_null_space_and_the_least_norm_solution_by_hand() {
        // A = [1 1 0; 0 0 2]: null space spanned by (1, −1, 0)/√2; A x = (2, 4) has the
        // least-norm solution x = (1, 1, 2).
        let a = DMatrix::from_row_slice(2, 3, &[1.0, 1.0, 0.0, 0.0, 0.0, 2.0]);
        let ns = null_space(&a.transpose(), &DVector::from_vec(vec![2.0, 4.0])).unwrap();
        assert_eq!(ns.basis.shape(), (3, 1));
        let z = ns.basis.column(0);
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!(
            (z[0].abs() - h).abs() < 1e-15 && (z[0] + z[1]).abs() < 1e-15 && z[2].abs() < 1e-15
        );
        let x = &ns.least_norm;
        assert!(
            (x - DVector::from_vec(vec![1.0, 1.0, 2.0])).amax() < 1e-15,
            "{x}"
        );
        // a dependent A is refused
        let dep = DMatrix::from_row_slice(2, 3, &[1.0, 1.0, 0.0, 2.0, 2.0, 0.0]);
        assert!(null_space(&dep.transpose(), &DVector::zeros(2)).is_none());
    }

    #[test]
    fn random_matrices_give_orthonormal_bases_orthogonal_to_the_rows() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        for (n, m) in [(7, 3), (7, 6), (5, 1), (3, 3)] {
            for _ in 0..50 {
                let a = DMatrix::from_fn(m, n, |_, _| rng.random_range(-1.0..1.0));
                let b = DVector::from_fn(m, |_, _| rng.random_range(-1.0..1.0));
                let ns = null_space(&a.transpose(), &b).unwrap();
                let z = &ns.basis;
                assert!((&a * z).amax() < 1e-13, "A z");
                let gram = z.transpose() * z;
                assert!(
                    (gram - DMatrix::identity(n - m, n - m)).amax() < 1e-13,
                    "orthonormal"
                );
                let x = &ns.least_norm;
                assert!((&a * x - &b).amax() < 1e-12, "A x = b");
                // least norm: orthogonal to the null space
                assert!((z.transpose() * x).amax() < 1e-12);
            }
        }
    }
}
