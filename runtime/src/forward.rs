//! Forward dynamics `q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − G(q) − F(q̇))`.
//!
//! [`ForwardDynamics`] is a trait of its own (not a method of [`Dynamics`]) so that generated
//! models can override it with an unrolled factorization of their own tree while every other
//! implementor (oracles, hand-written models) opts in with an empty `impl` and gets the numeric
//! default, [`numeric_forward_dynamics_into`]. Nothing here allocates or needs `std`.

use crate::factor::NotPositiveDefinite;
use crate::model::Dynamics;
use crate::real::Real;
use nalgebra::{Cholesky, SMatrix, SVector};

/// `q̈` from `(q, q̇, τ)`. Generated models implement it with their own `M = LᵀDL` from the tip
/// (the tree's sparsity, no fill-in); `impl ForwardDynamics<N> for MyModel {}` takes the numeric
/// default.
///
/// The parameters follow [`Dynamics`]: `ForwardDynamics<N>` is `f64` on a fixed base,
/// `ForwardDynamics<N, f32>` single precision, `ForwardDynamics<NV, f64, NQ>` a floating base.
///
/// # Example
/// ```
/// use iqv_models::planar2::Planar2;
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::{Dynamics, ForwardDynamics};
/// let arm = Planar2::default();
/// let (q, qd) = (SVector::from([0.3, 0.6]), SVector::from([0.1, -0.2]));
/// let tau = SVector::from([1.0, 0.5]);
/// let qdd = arm.forward_dynamics(&q, &qd, &tau)?;
/// // Inverse dynamics of the result gives back the torque.
/// assert!((arm.inverse_dynamics(&q, &qd, &qdd) - tau).amax() < 1e-10);
/// # Ok::<(), iqv_runtime::NotPositiveDefinite>(())
/// ```
pub trait ForwardDynamics<const N: usize, S: Real = f64, const NQ: usize = N>:
    Dynamics<N, S, NQ>
{
    /// Joint accelerations `q̈` with `M q̈ + C q̇ + G + F = τ`, written to `out`.
    ///
    /// # Errors
    /// [`NotPositiveDefinite`] naming the joint whose pivot of `M(q)` is not positive (or not
    /// finite), e.g. a massless leaf link; `out` is then unspecified.
    fn forward_dynamics_into(
        &self,
        q: &SVector<S, NQ>,
        qd: &SVector<S, N>,
        tau: &SVector<S, N>,
        out: &mut SVector<S, N>,
    ) -> Result<(), NotPositiveDefinite> {
        numeric_forward_dynamics_into(self, q, qd, tau, out)
    }

    /// By-value form of [`ForwardDynamics::forward_dynamics_into`].
    ///
    /// # Errors
    /// As [`ForwardDynamics::forward_dynamics_into`].
    fn forward_dynamics(
        &self,
        q: &SVector<S, NQ>,
        qd: &SVector<S, N>,
        tau: &SVector<S, N>,
    ) -> Result<SVector<S, N>, NotPositiveDefinite> {
        let mut out = SVector::zeros();
        self.forward_dynamics_into(q, qd, tau, &mut out)?;
        Ok(out)
    }
}

/// The numeric forward dynamics of any [`Dynamics`]: `M(q)`, `τ − C q̇ − G − F`, and nalgebra's
/// Cholesky on the stack. The default of [`ForwardDynamics::forward_dynamics_into`], public so
/// a generated model's override can be compared with it.
///
/// # Errors
/// [`NotPositiveDefinite`] at the first pivot of `M`'s `LDLᵀ` that is not positive.
pub fn numeric_forward_dynamics_into<
    const N: usize,
    S: Real,
    const NQ: usize,
    M: Dynamics<N, S, NQ> + ?Sized,
>(
    model: &M,
    q: &SVector<S, NQ>,
    qd: &SVector<S, N>,
    tau: &SVector<S, N>,
    out: &mut SVector<S, N>,
) -> Result<(), NotPositiveDefinite> {
    let mut m = SMatrix::<S, N, N>::zeros();
    model.mass_matrix_into(q, &mut m);
    *out = *tau;
    let mut tmp = SVector::<S, N>::zeros();
    model.coriolis_vector_into(q, qd, &mut tmp);
    *out -= tmp;
    model.gravity_into(q, &mut tmp);
    *out -= tmp;
    model.friction_into(qd, &mut tmp);
    *out -= tmp;
    match Cholesky::new(m) {
        Some(chol) => {
            chol.solve_mut(out);
            Ok(())
        }
        None => Err(failing_pivot(&m)),
    }
}

/// Which pivot of `m = L D Lᵀ` (eliminating from joint 0, as Cholesky does) fails: the first
/// that is not positive and finite, else the smallest (when Cholesky's rounding disagreed).
fn failing_pivot<const N: usize, S: Real>(m: &SMatrix<S, N, N>) -> NotPositiveDefinite {
    let mut l = SMatrix::<S, N, N>::identity();
    let mut d = SVector::<S, N>::zeros();
    let mut smallest = NotPositiveDefinite {
        joint: 0,
        value: f64::INFINITY,
    };
    for j in 0..N {
        let mut dj = m[(j, j)];
        for k in 0..j {
            dj -= l[(j, k)] * l[(j, k)] * d[k];
        }
        if !(dj > S::zero() && dj.is_finite()) {
            return NotPositiveDefinite {
                joint: j,
                value: dj.wide(),
            };
        }
        if dj.wide() < smallest.value {
            smallest = NotPositiveDefinite {
                joint: j,
                value: dj.wide(),
            };
        }
        d[j] = dj;
        for i in j + 1..N {
            let mut s = m[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)] * d[k];
            }
            l[(i, j)] = s / dj;
        }
    }
    smallest
}

#[cfg(test)]
mod tests {
    use super::failing_pivot;
    use nalgebra::SMatrix;

    #[test]
    fn locates_the_first_failing_pivot() {
        // Positive 2×2 block, then a row that makes the third pivot 1 − 1 = 0.
        let m = SMatrix::<f64, 3, 3>::from_row_slice(&[
            2.0, 0.0, 2.0, //
            0.0, 1.0, 0.0, //
            2.0, 0.0, 2.0,
        ]);
        let e = failing_pivot(&m);
        assert_eq!((e.joint, e.value), (2, 0.0));
        let nan = SMatrix::<f64, 2, 2>::from_row_slice(&[1.0, 0.0, 0.0, f64::NAN]);
        let e = failing_pivot(&nan);
        assert!(e.joint == 1 && e.value.is_nan());
    }

    /// In `f32` the same elimination, and the error's value is the pivot, widened exactly.
    #[test]
    fn locates_the_failing_pivot_in_f32() {
        // Third pivot 2 − 1.5²/1 − 0 = −0.25 (exact in f32).
        let m = SMatrix::<f32, 3, 3>::from_row_slice(&[
            1.0, 0.0, 1.5, //
            0.0, 3.0, 0.0, //
            1.5, 0.0, 2.0,
        ]);
        let e = failing_pivot(&m);
        assert_eq!((e.joint, e.value), (2, -0.25));
        // Positive definite, but Cholesky's and this rounding may disagree: the smallest pivot.
        let m = SMatrix::<f32, 2, 2>::from_row_slice(&[4.0, 1.0, 1.0, 0.5]);
        let e = failing_pivot(&m);
        assert_eq!((e.joint, e.value), (1, 0.25));
    }
}
