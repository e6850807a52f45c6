//! The projection of (23)/(25) from the factor the generated model already provides, without
//! inverting `A_n`: `A_n = L N Lᵀ` from [`crate::Factorizations::ldlt_from_base_into`], then
//!
//! ```text
//! Y = L⁻¹Φᵀ,   Ω = Yᵀ N⁻¹ Y,   A_n⁻¹Φᵀ = L⁻ᵀ N⁻¹ Y,   M_φ = Ω⁻¹,   Φ^# = A_n⁻¹Φᵀ M_φ,   Γ = I − Φ^# Φ
//! ```
//! The same quantities as [`super::projector::project`] except `A_n⁻¹` itself, which the tasks
//! do not need; 1.06–1.23× faster than it per sample on the bundled task models
//! (`tests/benches/task_inertia.rs`). The generated factor only checks that the pivots `N_j`
//! are positive, not the relative rank test `project` applies to `A_n`.

use super::projector::complete;
use crate::control::{check, ControlError};
use crate::factor::Ldlt;
use crate::real::Real;
use nalgebra::SMatrix;

/// The task-space quantities of (23)/(25) at one configuration (no `A_n⁻¹`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskProjection<const N: usize, const P: usize, S: Real = f64> {
    /// `Ω = Φ A_n⁻¹ Φᵀ`.
    pub omega: SMatrix<S, P, P>,
    /// `M_φ = Ω⁻¹`.
    pub inertia: SMatrix<S, P, P>,
    /// `Φ^# = A_n⁻¹ Φᵀ M_φ`.
    pub inverse: SMatrix<S, N, P>,
    /// `Γ = I − Φ^# Φ`.
    pub null_space: SMatrix<S, N, N>,
}

/// The projection for `A_n = L N Lᵀ` (`f.l` unit lower, `f.d = N`, positive) and Jacobian `phi`.
///
/// # Errors
/// [`ControlError::NonFiniteValue`] for NaN/∞ inputs; [`ControlError::NotPositiveDefinite`] for a
/// pivot `N_j ≤ 0`; [`ControlError::Singular`] if `Ω` is
/// rank-deficient (relative pivot test of [`super::projector::RANK_TOLERANCE`]).
pub fn project_with_factor<const N: usize, const P: usize, S: Real>(
    f: &Ldlt<N, S>,
    phi: &SMatrix<S, P, N>,
) -> Result<TaskProjection<N, P, S>, ControlError> {
    check::matrix("task Jacobian Φ", phi)?;
    check::matrix("factor L of A_n", &f.l)?;
    check::joints("pivots N of A_n", &f.d)?;
    // A factor built by hand (not by the generated code, which checks) may carry a bad pivot.
    if let Some((joint, d)) = f.d.iter().enumerate().find(|(_, &d)| d <= S::zero()) {
        return Err(ControlError::NotPositiveDefinite(
            crate::factor::NotPositiveDefinite {
                joint,
                value: d.wide(),
            },
        ));
    }
    // Y = L⁻¹Φᵀ (forward substitution), Z = N⁻¹Y.
    let mut y = phi.transpose();
    for c in 0..P {
        for i in 1..N {
            let mut v = y[(i, c)];
            for k in 0..i {
                v -= f.l[(i, k)] * y[(k, c)];
            }
            y[(i, c)] = v;
        }
    }
    let mut z = y;
    for i in 0..N {
        let inv = S::one() / f.d[i];
        for c in 0..P {
            z[(i, c)] *= inv;
        }
    }
    let mut omega = SMatrix::<S, P, P>::zeros();
    for r in 0..P {
        for c in 0..=r {
            let mut v = S::zero();
            for k in 0..N {
                v += y[(k, r)] * z[(k, c)];
            }
            omega[(r, c)] = v;
            omega[(c, r)] = v;
        }
    }
    // A⁻¹Φᵀ = L⁻ᵀZ (back substitution).
    for c in 0..P {
        for i in (0..N.saturating_sub(1)).rev() {
            let mut v = z[(i, c)];
            for k in i + 1..N {
                v -= f.l[(k, i)] * z[(k, c)];
            }
            z[(i, c)] = v;
        }
    }
    check::matrix("Φ A_n⁻¹ Φᵀ", &omega)?;
    let (inertia, inverse, null_space) = complete(&omega, &z, phi)?;
    Ok(TaskProjection {
        omega,
        inertia,
        inverse,
        null_space,
    })
}

#[cfg(test)]
mod tests {
    use super::super::projector::project;
    use super::*;
    use nalgebra::SVector;

    use crate::smc::test_rng::Lcg;

    /// A random `L N Lᵀ` with positive `N` and the matrix it factors.
    fn factor<const N: usize>(rng: &mut Lcg) -> (Ldlt<N>, SMatrix<f64, N, N>) {
        let mut l = rng.matrix::<N, N>();
        for i in 0..N {
            l[(i, i)] = 1.0;
            for j in i + 1..N {
                l[(i, j)] = 0.0;
            }
        }
        let d = SVector::<f64, N>::from_fn(|_, _| 0.2 + rng.next().abs());
        let a = l * SMatrix::from_diagonal(&d) * l.transpose();
        (Ldlt { l, d }, a)
    }

    fn agrees<const N: usize, const P: usize>(rng: &mut Lcg) {
        for _ in 0..100 {
            let (f, a) = factor::<N>(rng);
            let phi = rng.matrix::<P, N>();
            let p = project(&a, &phi).unwrap();
            let t = project_with_factor(&f, &phi).unwrap();
            let tol = 1e-9 * (1.0 + p.inertia.amax()) * (1.0 + p.a_inv.amax());
            assert!((t.omega - p.omega).amax() < tol, "Ω");
            assert!((t.inertia - p.inertia).amax() < tol, "M_φ");
            assert!((t.inverse - p.inverse).amax() < tol, "Φ^#");
            assert!((t.null_space - p.null_space).amax() < tol, "Γ");
        }
    }

    #[test]
    fn the_factored_projection_equals_the_inverted_one() {
        let mut rng = Lcg(5);
        agrees::<1, 1>(&mut rng);
        agrees::<2, 2>(&mut rng);
        agrees::<3, 2>(&mut rng);
        agrees::<7, 6>(&mut rng);
    }

    #[test]
    fn rank_deficient_and_non_finite_inputs_are_errors() {
        let mut rng = Lcg(8);
        let (f, _) = factor::<3>(&mut rng);
        let mut phi = rng.matrix::<2, 3>();
        let r = phi.row(0) * 2.0;
        phi.set_row(1, &r);
        assert!(matches!(
            project_with_factor(&f, &phi),
            Err(ControlError::Singular {
                quantity: "Φ A_n⁻¹ Φᵀ",
                index: crate::control::Index::Pivot(1),
                ..
            })
        ));
        let mut bad = f;
        bad.d[1] = f64::NAN;
        assert!(matches!(
            project_with_factor(&bad, &rng.matrix::<2, 3>()),
            Err(ControlError::NonFiniteValue {
                quantity: "pivots N of A_n",
                index: crate::control::Index::Joint(1),
                value
            }) if value.is_nan()
        ));
    }
}
