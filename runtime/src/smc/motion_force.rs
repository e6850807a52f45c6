//! The combined motion/force manifold: one controller for free motion and contact.
//!
//! In plain terms: the tool tracks its path while in free space, and when it touches
//! something the same sliding variable turns the remaining position error into a contact
//! force, kept within force limits. No switching between a motion and a force controller is
//! needed, and no environment model. The gains: `C` (free-motion error decay), `h` (force per
//! unit of position error in contact), the force limits, the observer's `l` and the law's `ρ`.
//!
//! The paper's (17), (32):
//! ```text
//! σ_xλ = sat(ė_x + C e_x; −Hλ_max, −Hλ_min) + Hλ,   σ̇_xλ = M_n⁻¹ (f_x − f_xλ^eq)
//! f_x = f̂_xλ^eq − ρ M_n Ψ(σ_xλ),   τ = Jᵀ f_x + Γ_xᵀ τ₀
//! ```
//! with `λ` the measured force the robot exerts on the environment (task coordinates) and
//! `H = diag(h) ≥ 0`. Out of contact `λ = 0` and the task tracks `x_ref`; in contact, sliding
//! gives `ė_x + C e_x = −Hλ`, so the environment's reaction is set by how far the reference
//! lies inside it. The saturation of the motion part imposes force limits (32): with the
//! motion part clipped to `[−hλ_max, −hλ_min]`, sliding keeps `λ ∈ [λ_min, λ_max]` whatever
//! the reference; a reference deep inside the environment therefore regulates the contact
//! force at the limit (`λ = λ_max`), which is how a force reference enters this task. No
//! environment model is needed in the law; the observer estimates `f_xλ^eq`, which contains
//! `−M_n H λ̇`.

use super::configuration::TaskStep;
use super::law::SlidingLaw;
use super::observer::Observer;
use super::projected::ProjectedTask;
use super::projector::Projection;
use super::InvalidGain;
use crate::control::{check, ControlError};
use crate::real::Real;
use nalgebra::{SMatrix, SVector};

/// The task (32) on an `M`-dimensional task coordinate of an `N`-DOF model.
///
/// # Example
/// ```
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::smc::{Convergence, Discretization, MotionForceTask, Observer, SlidingLaw};
/// // A planar tip task: force feedback on y only, contact force kept within [0, 20] N there.
/// let task = MotionForceTask::<2, 2>::new(
///     SVector::repeat(10.0),
///     SVector::from([0.0, 0.01]),
///     SlidingLaw::new(Convergence::Linear { rho: 25.0 })?,
///     Observer::new(SVector::repeat(200.0), Discretization::ZeroOrderHold)?,
/// )?
/// .with_force_limits(SVector::from([f64::NEG_INFINITY, 0.0]), SVector::from([f64::INFINITY, 20.0]))?;
/// # let _ = task;
/// # Ok::<(), iqv_runtime::smc::InvalidGain>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionForceTask<const N: usize, const M: usize, S: Real = f64> {
    c: SVector<S, M>,
    h: SVector<S, M>,
    lambda_min: SVector<S, M>,
    lambda_max: SVector<S, M>,
    /// The law, observer and projection (σ formed here).
    pub inner: ProjectedTask<N, M, S>,
    motion: SVector<S, M>,
}

impl<const N: usize, const M: usize, S: Real> MotionForceTask<N, M, S> {
    /// Slopes `C = diag(c) > 0`, force weights `H = diag(h) ≥ 0` (0: a pure motion row), no
    /// force limits.
    ///
    /// # Errors
    /// [`InvalidGain`] for non-positive slopes or negative / non-finite weights.
    pub fn new(
        c: SVector<S, M>,
        h: SVector<S, M>,
        law: SlidingLaw<M, S>,
        observer: Observer<M, S>,
    ) -> Result<Self, InvalidGain> {
        if !c.iter().all(|x| x.is_finite() && *x > S::zero()) {
            return Err(InvalidGain("manifold slopes C must be finite and positive"));
        }
        if !h.iter().all(|x| x.is_finite() && *x >= S::zero()) {
            return Err(InvalidGain(
                "force weights H must be finite and non-negative",
            ));
        }
        Ok(Self {
            c,
            h,
            lambda_min: SVector::repeat(S::of(f64::NEG_INFINITY)),
            lambda_max: SVector::repeat(S::of(f64::INFINITY)),
            inner: ProjectedTask::for_manifold(law, observer),
            motion: SVector::zeros(),
        })
    }

    /// Force limits `λ_min ≤ λ ≤ λ_max` per row (±∞ for none); they act on rows with `h > 0`.
    ///
    /// # Errors
    /// [`InvalidGain`] if some `λ_min > λ_max`, a bound is NaN, or a finite bound is set on a
    /// row with `h = 0` (which has no force term to limit).
    pub fn with_force_limits(
        mut self,
        lambda_min: SVector<S, M>,
        lambda_max: SVector<S, M>,
    ) -> Result<Self, InvalidGain> {
        for i in 0..M {
            let (lo, hi) = (lambda_min[i], lambda_max[i]);
            if lo.wide().is_nan() || hi.wide().is_nan() || lo > hi {
                return Err(InvalidGain("force limits need λ_min ≤ λ_max"));
            }
            if self.h[i] == S::zero() && (lo.is_finite() || hi.is_finite()) {
                return Err(InvalidGain("a force limit needs h > 0 on its row"));
            }
        }
        self.lambda_min = lambda_min;
        self.lambda_max = lambda_max;
        Ok(self)
    }

    /// The motion part `sat(ė + Ce)` of the last step.
    #[must_use]
    pub fn motion_part(&self) -> &SVector<S, M> {
        &self.motion
    }

    /// The quantities of the last step.
    #[must_use]
    pub fn last(&self) -> &TaskStep<N, M, S> {
        self.inner.last()
    }

    /// One sample `dt` after the previous one for nominal inertia `a_n`, task Jacobian
    /// `jacobian`, error `e = x − x_ref` and rate `ė`, measured force `lambda` (robot on the
    /// environment) and secondary torque `tau0`.
    ///
    /// # Errors
    /// As [`ProjectedTask::step`].
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        dt: f64,
        a_n: &SMatrix<S, N, N>,
        jacobian: &SMatrix<S, M, N>,
        e: &SVector<S, M>,
        e_dot: &SVector<S, M>,
        lambda: &SVector<S, M>,
        tau0: &SVector<S, N>,
    ) -> Result<(SVector<S, N>, Projection<N, M, S>), ControlError> {
        check::rows("task error e", e)?;
        check::rows("task error rate ė", e_dot)?;
        check::rows("contact force λ", lambda)?;
        let mut motion = e_dot + self.c.component_mul(e);
        for i in 0..M {
            if self.h[i] > S::zero() {
                let (lo, hi) = (
                    -self.h[i] * self.lambda_max[i],
                    -self.h[i] * self.lambda_min[i],
                );
                // `f64::clamp`'s comparisons (lo ≤ hi here: the limits are validated).
                let mut m = motion[i];
                if m < lo {
                    m = lo;
                }
                if m > hi {
                    m = hi;
                }
                motion[i] = m;
            }
        }
        self.motion = motion;
        let sigma = motion + self.h.component_mul(lambda);
        self.inner.step_sigma(dt, a_n, jacobian, &sigma, tau0)
    }

    /// Logs the inner task's channels and `motion1…` (the saturated motion part).
    pub fn diagnostics(&self, sink: &mut dyn FnMut(&str, f64)) {
        self.inner.diagnostics(sink);
        super::log_vector(sink, "motion", &self.motion);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::smc::law::Convergence;
    use crate::smc::observer::Discretization;
    use nalgebra::{Matrix2, Vector2};

    fn task() -> MotionForceTask<2, 2> {
        let law = SlidingLaw::new(Convergence::Linear { rho: 50.0 }).unwrap();
        let obs = Observer::new(Vector2::repeat(300.0), Discretization::ZeroOrderHold).unwrap();
        MotionForceTask::new(Vector2::repeat(20.0), Vector2::new(0.01, 0.0), law, obs).unwrap()
    }

    #[test]
    fn force_limits_saturate_the_motion_part() {
        let mut t = task()
            .with_force_limits(
                Vector2::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
                Vector2::new(10.0, f64::INFINITY),
            )
            .unwrap();
        let (a, j) = (Matrix2::new(2.0, 0.3, 0.3, 1.0), Matrix2::identity());
        // A reference 0.1 m inside the environment along x: the motion part −C·0.1 = −2 is
        // clipped at −h·λ_max = −0.1, so σ = 0 at λ = λ_max = 10 N.
        let e = Vector2::new(-0.1, 0.0);
        let z = Vector2::zeros();
        t.step(0.0, &a, &j, &e, &z, &Vector2::new(10.0, 0.0), &z)
            .unwrap();
        assert!((t.motion_part()[0] + 0.1).abs() < 1e-15);
        assert!(t.last().sigma.amax() < 1e-15, "{}", t.last().sigma);
        // Without contact the same error is a plain motion error (clipped as well).
        t.step(1e-3, &a, &j, &e, &z, &z, &z).unwrap();
        assert!((t.last().sigma[0] + 0.1).abs() < 1e-15);
        // The y row (h = 0) is never clipped.
        t.step(1e-3, &a, &j, &Vector2::new(0.0, -0.5), &z, &z, &z)
            .unwrap();
        assert!((t.last().sigma[1] + 10.0).abs() < 1e-12);
    }

    #[test]
    fn bad_gains_and_inputs_are_errors() {
        let law = SlidingLaw::new(Convergence::Linear { rho: 50.0 }).unwrap();
        let obs = Observer::new(Vector2::repeat(300.0), Discretization::ZeroOrderHold).unwrap();
        assert!(MotionForceTask::<2, 2>::new(
            Vector2::repeat(1.0),
            Vector2::new(-1.0, 0.0),
            law,
            obs
        )
        .is_err());
        assert!(task()
            .with_force_limits(Vector2::new(1.0, 0.0), Vector2::new(0.0, 0.0))
            .is_err());
        // A limit on the y row, which has h = 0.
        assert!(task()
            .with_force_limits(Vector2::new(0.0, -1.0), Vector2::new(1.0, 1.0))
            .is_err());
        let (a, j) = (Matrix2::identity(), Matrix2::identity());
        let z = Vector2::zeros();
        let nan = Vector2::new(f64::NAN, 0.0);
        assert!(matches!(
            task().step(0.0, &a, &j, &z, &z, &nan, &z).unwrap_err(),
            ControlError::NonFiniteValue {
                quantity: "contact force λ",
                index: crate::control::Index::Row(0),
                value
            } if value.is_nan()
        ));
        // A rank-deficient Jacobian is an error value.
        let singular = Matrix2::new(1.0, 2.0, 2.0, 4.0);
        assert_eq!(
            task().step(0.0, &a, &singular, &z, &z, &z, &z).unwrap_err(),
            ControlError::Singular {
                quantity: "Φ A_n⁻¹ Φᵀ",
                index: crate::control::Index::Pivot(1),
                value: 0.0
            }
        );
    }
}
