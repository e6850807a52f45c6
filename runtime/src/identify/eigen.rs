//! Eigenvalues of a small symmetric matrix by cyclic Jacobi rotations (no allocation, any
//! const size; nalgebra's `SymmetricEigen` needs `DimSub` bounds that generic code cannot state
//! for every `B`). Jacobi is also accurate for the small eigenvalues of a positive definite
//! matrix, which is what a condition number needs.

use crate::math::sqrt;
use nalgebra::{SMatrix, SVector};

/// `(λ, V)` with `A = V diag(λ) Vᵀ`, `λ` unsorted. At most 60 sweeps (a sweep annihilates every
/// off-diagonal entry once; convergence is quadratic, 6–12 sweeps in practice).
pub(crate) fn symmetric_eigen<const B: usize>(
    mut a: SMatrix<f64, B, B>,
) -> (SVector<f64, B>, SMatrix<f64, B, B>) {
    let mut v = SMatrix::<f64, B, B>::identity();
    for _ in 0..60 {
        let mut off = 0.0;
        let mut diag = 0.0;
        for i in 0..B {
            diag += a[(i, i)] * a[(i, i)];
            for j in (i + 1)..B {
                off += a[(i, j)] * a[(i, j)];
            }
        }
        if off <= 1e-32 * diag || off == 0.0 {
            break;
        }
        for p in 0..B {
            for q in (p + 1)..B {
                let apq = a[(p, q)];
                if apq == 0.0 {
                    continue;
                }
                // The rotation that zeroes a[p][q] (Golub & Van Loan, Alg. 8.5.1).
                let theta = (a[(q, q)] - a[(p, p)]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + sqrt(theta * theta + 1.0));
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / sqrt(t * t + 1.0);
                let s = t * c;
                for k in 0..B {
                    let (akp, akq) = (a[(k, p)], a[(k, q)]);
                    a[(k, p)] = c * akp - s * akq;
                    a[(k, q)] = s * akp + c * akq;
                }
                for k in 0..B {
                    let (apk, aqk) = (a[(p, k)], a[(q, k)]);
                    a[(p, k)] = c * apk - s * aqk;
                    a[(q, k)] = s * apk + c * aqk;
                }
                for k in 0..B {
                    let (vkp, vkq) = (v[(k, p)], v[(k, q)]);
                    v[(k, p)] = c * vkp - s * vkq;
                    v[(k, q)] = s * vkp + c * vkq;
                }
            }
        }
    }
    (a.diagonal(), v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reconstructs_a_symmetric_matrix() {
        let m = SMatrix::<f64, 5, 5>::from_fn(|i, j| 1.0 / (1.0 + i as f64 + j as f64));
        let (l, v) = symmetric_eigen(m);
        let back = v * SMatrix::from_diagonal(&l) * v.transpose();
        assert!((back - m).amax() < 1e-14, "{back} vs {m}");
        assert!((v.transpose() * v - SMatrix::<f64, 5, 5>::identity()).amax() < 1e-14);
        // Hilbert(5): condition 4.766e5.
        let cond = l.max() / l.min();
        assert!((cond / 4.766_072_502_4e5 - 1.0).abs() < 1e-8, "{cond}");
    }
}
