//! The inertia-weighted generalized inverse and null-space projector of (23) and (25).
//!
//! For the nominal inertia `A_n` (n×n, SPD) and a task or constraint Jacobian `Φ` (p×n):
//! ```text
//! Ω = Φ A_n⁻¹ Φᵀ (p×p),   M_φ = Ω⁻¹,   Φ^# = A_n⁻¹ Φᵀ M_φ (n×p),   Γ = I − Φ^# Φ (n×n)
//! ```
//! with `Φ Γ = 0`, `Γ² = Γ`, `Γ A_n⁻¹ Φᵀ = 0` and `Γ A_n⁻¹ = A_n⁻¹ Γᵀ`: a torque `Γᵀτ₀` produces
//! no acceleration of the task (`Φ A_n⁻¹ Γᵀ τ₀ = 0`). The same code serves the operational
//! task (`Φ = J`, `M_φ = M_n`) and the constraint task (`Φ = Φ_q`).
//!
//! Both factorizations are `LDLᵀ` with a relative pivot test: `A_n` must have positive pivots
//! (else [`ControlError::NotPositiveDefinite`]), and a pivot of `A_n` or `Ω` at or below
//! [`RANK_TOLERANCE`] times its diagonal entry is [`ControlError::Singular`] (a rank-deficient
//! `Φ`: a kinematic singularity or dependent constraints), never a huge or NaN inverse.

use crate::control::{check, ControlError, Index};
use crate::factor::NotPositiveDefinite;
use crate::real::Real;
use nalgebra::{SMatrix, SVector};

/// A pivot `d_j ≤ RANK_TOLERANCE · m_jj` of `LDLᵀ` counts as zero (the row is dependent on the
/// earlier ones to about the square root of this, 1e-5 in angle).
/// In another scalar the test uses the larger of this and the scalar's own
/// [`Real::RANK_TOL`] (`f32`: 1e-4).
pub const RANK_TOLERANCE: f64 = 1e-10;

/// [`RANK_TOLERANCE`] in scalar `S`, never below `S::RANK_TOL` (exactly 1e-10 for `f64`).
fn rank_tolerance<S: Real>() -> S {
    let tol = S::of(RANK_TOLERANCE);
    if tol > S::RANK_TOL {
        tol
    } else {
        S::RANK_TOL
    }
}

/// The task-space quantities of (23)/(25) at one configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection<const N: usize, const P: usize, S: Real = f64> {
    /// `A_n⁻¹`.
    pub a_inv: SMatrix<S, N, N>,
    /// `Ω = Φ A_n⁻¹ Φᵀ` (the task's inverse inertia, the Γ of the observer (6)).
    pub omega: SMatrix<S, P, P>,
    /// `M_φ = Ω⁻¹` (the task inertia `M_φ` or `M_n`).
    pub inertia: SMatrix<S, P, P>,
    /// `Φ^# = A_n⁻¹ Φᵀ M_φ`, the dynamically consistent generalized inverse.
    pub inverse: SMatrix<S, N, P>,
    /// `Γ = I − Φ^# Φ`.
    pub null_space: SMatrix<S, N, N>,
}

/// Why an `LDLᵀ` stopped: the pivot index and value, and whether it was negative (indefinite)
/// or merely below the rank tolerance.
struct BadPivot {
    index: usize,
    /// The pivot, widened (exact).
    value: f64,
    negative: bool,
}

impl BadPivot {
    /// [`ControlError::Singular`] of `quantity` at this pivot.
    fn singular(&self, quantity: &'static str) -> ControlError {
        ControlError::Singular {
            quantity,
            index: Index::Pivot(self.index),
            value: self.value,
        }
    }
}

/// `m⁻¹` of a symmetric matrix by `LDLᵀ` with the relative pivot test (only the lower triangle
/// of `m` is read).
fn ldlt_inverse<const K: usize, S: Real>(
    m: &SMatrix<S, K, K>,
) -> Result<SMatrix<S, K, K>, BadPivot> {
    let tol = rank_tolerance::<S>();
    let mut l = SMatrix::<S, K, K>::identity();
    let mut d = SVector::<S, K>::zeros();
    for j in 0..K {
        let mut dj = m[(j, j)];
        for k in 0..j {
            dj -= l[(j, k)] * l[(j, k)] * d[k];
        }
        let accepted = dj.is_finite() && dj > tol * m[(j, j)].abs();
        if !accepted {
            return Err(BadPivot {
                index: j,
                value: dj.wide(),
                negative: dj < -tol * m[(j, j)].abs(),
            });
        }
        d[j] = dj;
        for i in j + 1..K {
            let mut v = m[(i, j)];
            for k in 0..j {
                v -= l[(i, k)] * l[(j, k)] * d[k];
            }
            l[(i, j)] = v / dj;
        }
    }
    // L⁻¹ by forward substitution, then m⁻¹ = L⁻ᵀ D⁻¹ L⁻¹.
    let mut li = SMatrix::<S, K, K>::identity();
    for c in 0..K {
        for i in c + 1..K {
            let mut v = S::zero();
            for k in c..i {
                v -= l[(i, k)] * li[(k, c)];
            }
            li[(i, c)] = v;
        }
    }
    let mut inv = SMatrix::<S, K, K>::zeros();
    for i in 0..K {
        for j in 0..=i {
            let mut v = S::zero();
            for k in i..K {
                v += li[(k, i)] * li[(k, j)] / d[k];
            }
            inv[(i, j)] = v;
            inv[(j, i)] = v;
        }
    }
    Ok(inv)
}

/// `A⁻¹` of the nominal inertia: [`ControlError::NotPositiveDefinite`] for a negative pivot,
/// [`ControlError::Singular`] for a pivot below the rank tolerance, `NonFiniteValue` for NaN input.
///
/// # Errors
/// As above.
pub fn inertia_inverse<const N: usize, S: Real>(
    a: &SMatrix<S, N, N>,
) -> Result<SMatrix<S, N, N>, ControlError> {
    check::matrix("nominal inertia A_n", a)?;
    ldlt_inverse(a).map_err(|p| {
        if p.negative {
            ControlError::NotPositiveDefinite(NotPositiveDefinite {
                joint: p.index,
                value: p.value,
            })
        } else {
            p.singular("nominal inertia A_n")
        }
    })
}

/// The projection of (23)/(25) for nominal inertia `a` and Jacobian `phi`.
///
/// # Errors
/// [`ControlError::NonFiniteValue`] for NaN/∞ inputs; [`ControlError::NotPositiveDefinite`] if `a`
/// has a negative pivot; [`ControlError::Singular`] if `a` or `Φ A⁻¹ Φᵀ` is rank-deficient.
pub fn project<const N: usize, const P: usize, S: Real>(
    a: &SMatrix<S, N, N>,
    phi: &SMatrix<S, P, N>,
) -> Result<Projection<N, P, S>, ControlError> {
    check::matrix("task Jacobian Φ", phi)?;
    project_with_inverse(inertia_inverse(a)?, phi)
}

/// [`project`] for an already inverted `A_n` (shared by several tasks at one configuration).
///
/// # Errors
/// [`ControlError::NonFiniteValue`] or [`ControlError::Singular`] as for [`project`].
pub fn project_with_inverse<const N: usize, const P: usize, S: Real>(
    a_inv: SMatrix<S, N, N>,
    phi: &SMatrix<S, P, N>,
) -> Result<Projection<N, P, S>, ControlError> {
    check::matrix("task Jacobian Φ", phi)?;
    check::matrix("A_n⁻¹", &a_inv)?;
    let a_inv_phi_t = a_inv * phi.transpose();
    let omega = phi * a_inv_phi_t;
    let omega = (omega + omega.transpose()) * S::of(0.5);
    let (inertia, inverse, null_space) = complete(&omega, &a_inv_phi_t, phi)?;
    Ok(Projection {
        a_inv,
        omega,
        inertia,
        inverse,
        null_space,
    })
}

/// The rest of the projection from the symmetric `Ω = Φ A⁻¹ Φᵀ` and `A⁻¹Φᵀ`, however they were
/// formed: `M_φ = Ω⁻¹`, `Φ^# = A⁻¹Φᵀ M_φ`, `Γ = I − Φ^# Φ`.
#[allow(clippy::type_complexity)]
pub(crate) fn complete<const N: usize, const P: usize, S: Real>(
    omega: &SMatrix<S, P, P>,
    a_inv_phi_t: &SMatrix<S, N, P>,
    phi: &SMatrix<S, P, N>,
) -> Result<(SMatrix<S, P, P>, SMatrix<S, N, P>, SMatrix<S, N, N>), ControlError> {
    let inertia = ldlt_inverse(omega).map_err(|p| p.singular("Φ A_n⁻¹ Φᵀ"))?;
    let inverse = a_inv_phi_t * inertia;
    let null_space = SMatrix::<S, N, N>::identity() - inverse * phi;
    check::matrix("task inertia M_φ", &inertia)?;
    check::matrix("null-space projector Γ", &null_space)?;
    Ok((inertia, inverse, null_space))
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::smc::test_rng::Lcg;

    fn identities<const N: usize, const P: usize>(rng: &mut Lcg) {
        for _ in 0..200 {
            let a = rng.spd::<N>();
            let phi = rng.matrix::<P, N>();
            let p = project(&a, &phi).unwrap();
            let scale = 1.0 + p.inverse.amax() * phi.amax();
            let tol = 1e-9 * scale * (1.0 + p.a_inv.amax());
            let g = p.null_space;
            assert!((phi * g).amax() < tol, "Φ Γ = {}", phi * g);
            assert!((g * g - g).amax() < tol, "Γ² ≠ Γ");
            assert!((g * p.a_inv * phi.transpose()).amax() < tol, "Γ A⁻¹ Φᵀ ≠ 0");
            assert!(
                (g * p.a_inv - p.a_inv * g.transpose()).amax() < tol,
                "Γ A⁻¹ ≠ A⁻¹ Γᵀ"
            );
            assert!((p.a_inv * a - SMatrix::<f64, N, N>::identity()).amax() < tol);
            assert!((p.inertia * p.omega - SMatrix::<f64, P, P>::identity()).amax() < tol);
            assert!(
                (phi * p.inverse - SMatrix::<f64, P, P>::identity()).amax() < tol,
                "Φ Φ^# ≠ I"
            );
        }
    }

    #[test]
    fn projector_identities_hold_on_random_spd_inertias_and_jacobians() {
        let mut rng = Lcg(7);
        identities::<3, 1>(&mut rng);
        identities::<3, 2>(&mut rng);
        identities::<3, 3>(&mut rng);
        identities::<7, 6>(&mut rng);
        identities::<7, 2>(&mut rng);
    }

    #[test]
    fn rank_deficient_jacobians_are_singular() {
        let mut rng = Lcg(11);
        for _ in 0..50 {
            let a = rng.spd::<4>();
            let mut phi = rng.matrix::<3, 4>();
            // Row 2 = row 0 − 2·row 1 (up to rounding).
            let r = phi.row(0) - phi.row(1) * 2.0;
            phi.set_row(2, &r);
            // The third pivot of Φ A⁻¹ Φᵀ vanishes (to rounding).
            assert!(
                matches!(
                    project(&a, &phi),
                    Err(ControlError::Singular { quantity: "Φ A_n⁻¹ Φᵀ", index: Index::Pivot(2), value })
                        if value.abs() < 1e-9
                ),
                "{:?}",
                project(&a, &phi)
            );
            let mut zero_row = rng.matrix::<2, 4>();
            zero_row.row_mut(1).fill(0.0);
            assert_eq!(
                project(&a, &zero_row).err(),
                Some(ControlError::Singular {
                    quantity: "Φ A_n⁻¹ Φᵀ",
                    index: Index::Pivot(1),
                    value: 0.0
                })
            );
            // Well-scaled but nearly dependent rows are still singular; tiny but independent
            // rows are not (the test is relative).
            let mut near = rng.matrix::<2, 4>();
            let r = near.row(0) * 3.0 + rng.matrix::<1, 4>() * 1e-9;
            near.set_row(1, &r);
            assert!(matches!(
                project(&a, &near),
                Err(ControlError::Singular {
                    index: Index::Pivot(1),
                    ..
                })
            ));
            let small = rng.matrix::<2, 4>() * 1e-8;
            assert!(project(&a, &small).is_ok());
        }
        // More task rows than joints.
        let phi = rng.matrix::<4, 3>();
        assert!(matches!(
            project(&rng.spd::<3>(), &phi),
            Err(ControlError::Singular {
                quantity: "Φ A_n⁻¹ Φᵀ",
                index: Index::Pivot(3),
                ..
            })
        ));
    }

    #[test]
    fn bad_inertias_and_non_finite_inputs_are_errors() {
        let mut rng = Lcg(3);
        let phi = rng.matrix::<2, 3>();
        let mut a = rng.spd::<3>();
        a[(1, 1)] = -5.0;
        assert!(matches!(
            project(&a, &phi),
            Err(ControlError::NotPositiveDefinite(NotPositiveDefinite {
                joint: 1,
                ..
            }))
        ));
        let mut sing = SMatrix::<f64, 3, 3>::identity();
        sing[(2, 2)] = 0.0;
        let e = project(&sing, &phi).unwrap_err();
        assert_eq!(
            e,
            ControlError::Singular {
                quantity: "nominal inertia A_n",
                index: Index::Pivot(2),
                value: 0.0
            }
        );
        let mut a = rng.spd::<3>();
        a[(0, 2)] = f64::NAN;
        assert!(matches!(
            project(&a, &phi),
            Err(ControlError::NonFiniteValue { quantity: "nominal inertia A_n", index: Index::Entry(0, 2), value }) if value.is_nan()
        ));
        let mut bad_phi = phi;
        bad_phi[(1, 0)] = f64::INFINITY;
        assert_eq!(
            project(&rng.spd::<3>(), &bad_phi).err(),
            Some(ControlError::NonFiniteValue {
                quantity: "task Jacobian Φ",
                index: Index::Entry(1, 0),
                value: f64::INFINITY
            })
        );
    }
}
