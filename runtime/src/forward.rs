//! Forward dynamics `q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − G(q) − F(q̇))`.
//!
//! [`ForwardDynamics`] is a trait of its own (not a method of [`Dynamics`]) so that generated
//! models can override it with an unrolled factorization of their own tree while every other
//! implementor (oracles, hand-written models) opts in with an empty `impl` and gets the numeric
//! default, [`numeric_forward_dynamics_into`]. Nothing here allocates or needs `std`.

use crate::factor::NotPositiveDefinite;
use crate::model::Dynamics;
use nalgebra::{Cholesky, SMatrix, SVector};

/// `q̈` from `(q, q̇, τ)`. Generated models implement it with their own `M = LᵀDL` from the tip
/// (the tree's sparsity, no fill-in); `impl ForwardDynamics<N> for MyModel {}` takes the numeric
/// default.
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
pub trait ForwardDynamics<const N: usize, const NQ: usize = N>: Dynamics<N, f64, NQ> {
    /// Joint accelerations `q̈` with `M q̈ + C q̇ + G + F = τ`, written to `out`.
    ///
    /// # Errors
    /// [`NotPositiveDefinite`] naming the joint whose pivot of `M(q)` is not positive (or not
    /// finite), e.g. a massless leaf link; `out` is then unspecified.
    fn forward_dynamics_into(
        &self,
        q: &SVector<f64, NQ>,
        qd: &SVector<f64, N>,
        tau: &SVector<f64, N>,
        out: &mut SVector<f64, N>,
    ) -> Result<(), NotPositiveDefinite> {
        numeric_forward_dynamics_into(self, q, qd, tau, out)
    }

    /// By-value form of [`ForwardDynamics::forward_dynamics_into`].
    ///
    /// # Errors
    /// As [`ForwardDynamics::forward_dynamics_into`].
    fn forward_dynamics(
        &self,
        q: &SVector<f64, NQ>,
        qd: &SVector<f64, N>,
        tau: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, NotPositiveDefinite> {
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
    const NQ: usize,
    M: Dynamics<N, f64, NQ> + ?Sized,
>(
    model: &M,
    q: &SVector<f64, NQ>,
    qd: &SVector<f64, N>,
    tau: &SVector<f64, N>,
    out: &mut SVector<f64, N>,
) -> Result<(), NotPositiveDefinite> {
    let mut m = SMatrix::<f64, N, N>::zeros();
    model.mass_matrix_into(q, &mut m);
    *out = *tau;
    let mut tmp = SVector::<f64, N>::zeros();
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
fn failing_pivot<const N: usize>(m: &SMatrix<f64, N, N>) -> NotPositiveDefinite {
    let mut l = SMatrix::<f64, N, N>::identity();
    let mut d = SVector::<f64, N>::zeros();
    let mut smallest = NotPositiveDefinite {
        joint: 0,
        value: f64::INFINITY,
    };
    for j in 0..N {
        let mut dj = m[(j, j)];
        for k in 0..j {
            dj -= l[(j, k)] * l[(j, k)] * d[k];
        }
        if !(dj > 0.0 && dj.is_finite()) {
            return NotPositiveDefinite {
                joint: j,
                value: dj,
            };
        }
        if dj < smallest.value {
            smallest = NotPositiveDefinite {
                joint: j,
                value: dj,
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
}
