//! The force task: push on a surface with a desired force.
//!
//! In plain terms: the robot regulates the contact force along the surface normal (or several
//! contact directions), while another task (motion along the surface) acts only in the
//! directions that do not change the force. Only a nominal contact damping `D_e` enters the
//! law; the environment's stiffness is estimated with the rest of the equivalent control.
//! The gains are the observer's `l` and the law's `ρ` (the force error decays at rate `ρ`).
//!
//! The paper's (12), (26), (27): regulate the contact force `λ ∈ ℝʳ` that the robot exerts
//! along the contact directions `Φ_x` (r×m) of an operational task `x ∈ ℝᵐ`. `Φ_x` is the
//! gradient of the penetration (the direction in which pushing increases λ, so that
//! `λ̇ = D_e Φ_x ẋ + …`): for a surface given by a distance `φ_e(x)` that is positive outside,
//! it is `−∂φ_e/∂x`, the inward normal.
//!
//! With the contact model `λ = D_e ė_φ + K_e e_φ`, the scaled force `λ* = D_e⁻¹λ` obeys
//! `λ̇* = M_λ⁻¹ (f_λ − f_λ^dis)`, `M_λ⁻¹ = Φ_x M_n⁻¹ Φ_xᵀ`, `M_n⁻¹ = J A_n⁻¹ Jᵀ`. So
//! ```text
//! σ_λ = D_e⁻¹ (λ − λ_ref),   f_λ = f̂_λ^eq − ρ M_λ Ψ(σ_λ)
//! f_x = Φ_xᵀ f_λ + Γ_λᵀ f₀,   τ = Jᵀ f_x,   Γ_λ = I − M_n⁻¹Φ_xᵀ (Φ_x M_n⁻¹ Φ_xᵀ)⁻¹ Φ_x
//! ```
//! (`Γ_λ` with the operational inverse inertia `M_n⁻¹`: the print's `M_λ⁻¹` does not fit the
//! dimensions, mechanisms.md §8.4). In joint space this is the projected task on the Jacobian
//! `Φ_x J` (r×n), whose `Ω` is `M_λ⁻¹`; `f₀` (e.g. a motion task along the contact surface)
//! acts through `Γ_λᵀ` and produces no force-direction acceleration (`Φ_x M_n⁻¹ Γ_λᵀ = 0`).
//! The observer estimates `f_λ^eq`, which holds the environment's `K_e`, `φ̈_e` and the
//! robot's unmodelled dynamics; only `D_e` (a nominal value) enters the law.

use super::configuration::TaskStep;
use super::law::SlidingLaw;
use super::observer::Observer;
use super::projected::ProjectedTask;
use super::projector::{project, project_with_inverse};
use super::InvalidGain;
use crate::control::{check, ControlError};
use crate::real::Real;
use nalgebra::{SMatrix, SVector};

/// The force task on `R` contact directions of an `M`-dimensional task of an `N`-DOF model.
///
/// # Example
/// ```
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::smc::{Convergence, Discretization, ForceTask, Observer, SlidingLaw};
/// // One contact direction in a 2-D task of a 2-DOF arm; nominal contact damping 50 N·s/m.
/// let task = ForceTask::<2, 2, 1>::new(
///     SVector::from([50.0]),
///     SlidingLaw::new(Convergence::Linear { rho: 25.0 })?,
///     Observer::new(SVector::repeat(200.0), Discretization::ZeroOrderHold)?,
/// )?;
/// # let _ = task;
/// # Ok::<(), iqv_runtime::smc::InvalidGain>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceTask<const N: usize, const M: usize, const R: usize, S: Real = f64> {
    damping: SVector<S, R>,
    /// The law, observer and joint-space projection on `Φ_x J`.
    pub inner: ProjectedTask<N, R, S>,
    leak: S,
}

impl<const N: usize, const M: usize, const R: usize, S: Real> ForceTask<N, M, R, S> {
    /// A force task with the nominal contact damping `D_e = diag(damping) > 0`.
    ///
    /// # Errors
    /// [`InvalidGain`] for a non-positive or non-finite damping.
    pub fn new(
        damping: SVector<S, R>,
        law: SlidingLaw<R, S>,
        observer: Observer<R, S>,
    ) -> Result<Self, InvalidGain> {
        if !damping.iter().all(|d| d.is_finite() && *d > S::zero()) {
            return Err(InvalidGain(
                "contact damping D_e must be finite and positive",
            ));
        }
        Ok(Self {
            damping,
            inner: ProjectedTask::for_manifold(law, observer),
            leak: S::zero(),
        })
    }

    /// The quantities of the last step (`σ` is the scaled force error).
    #[must_use]
    pub fn last(&self) -> &TaskStep<N, R, S> {
        self.inner.last()
    }

    /// `max |Φ_x M_n⁻¹ Γ_λᵀ|` of the last step: zero to rounding, `f₀` does not push along the
    /// contact directions.
    #[must_use]
    pub fn secondary_leak(&self) -> S {
        self.leak
    }

    /// One sample `dt` after the previous one: nominal inertia `a_n`, task Jacobian `jacobian`,
    /// contact directions `phi_x`, measured force `lambda` (robot on the environment), its
    /// reference, and the secondary task force `f0` (m).
    ///
    /// # Errors
    /// [`ControlError::NonFiniteValue`]; [`ControlError::Singular`] if `J` or `Φ_x` loses rank;
    /// [`ControlError::NotPositiveDefinite`] for an indefinite `a_n`; [`ControlError::InvalidStep`]
    /// for a `dt` the observer refuses (see
    /// [`Observer::update`](super::observer::Observer::update)).
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        dt: f64,
        a_n: &SMatrix<S, N, N>,
        jacobian: &SMatrix<S, M, N>,
        phi_x: &SMatrix<S, R, M>,
        lambda: &SVector<S, R>,
        lambda_ref: &SVector<S, R>,
        f0: &SVector<S, M>,
    ) -> Result<SVector<S, N>, ControlError> {
        if !(dt.is_finite() && dt >= 0.0) {
            return Err(ControlError::InvalidStep { dt });
        }
        self.advance(S::of(dt), a_n, jacobian, phi_x, lambda, lambda_ref, f0)
    }

    /// [`ForceTask::step`] with the sample period `h` in `S` (the fixed-rate step,
    /// [`super::step::force`]). All or nothing: an error leaves the task as it was.
    ///
    /// # Errors
    /// As [`ForceTask::step`].
    #[allow(clippy::too_many_arguments)]
    pub fn advance(
        &mut self,
        h: S,
        a_n: &SMatrix<S, N, N>,
        jacobian: &SMatrix<S, M, N>,
        phi_x: &SMatrix<S, R, M>,
        lambda: &SVector<S, R>,
        lambda_ref: &SVector<S, R>,
        f0: &SVector<S, M>,
    ) -> Result<SVector<S, N>, ControlError> {
        let (a_inv, j_lambda, sigma, tau0, leak) =
            self.prepare(a_n, jacobian, phi_x, lambda, lambda_ref, f0)?;
        let (tau, _) = self
            .inner
            .advance_sigma_inv(h, a_inv, &j_lambda, &sigma, &tau0)?;
        self.leak = leak;
        Ok(tau)
    }

    /// The inputs of the inner projected step: `A_n⁻¹`, `Φ_x J`, `σ_λ`, `Jᵀ Γ_λᵀ f₀` and the
    /// leak (no state changes).
    #[allow(clippy::type_complexity)]
    fn prepare(
        &self,
        a_n: &SMatrix<S, N, N>,
        jacobian: &SMatrix<S, M, N>,
        phi_x: &SMatrix<S, R, M>,
        lambda: &SVector<S, R>,
        lambda_ref: &SVector<S, R>,
        f0: &SVector<S, M>,
    ) -> Result<
        (
            SMatrix<S, N, N>,
            SMatrix<S, R, N>,
            SVector<S, R>,
            SVector<S, N>,
            S,
        ),
        ControlError,
    > {
        check::matrix("contact directions Φ_x", phi_x)?;
        check::rows("contact force λ", lambda)?;
        check::rows("force reference λ_ref", lambda_ref)?;
        check::rows("secondary task force f₀", f0)?;
        let task = project(a_n, jacobian)?;
        // Γ_λ on the operational inverse inertia M_n⁻¹ = Ω of the task projection.
        let contact = project_with_inverse(task.omega, phi_x)?;
        let gamma_t_f0 = contact.null_space.transpose() * f0;
        let leak = (phi_x * task.omega * contact.null_space.transpose()).amax();
        let sigma = (lambda - lambda_ref).component_div(&self.damping);
        let j_lambda = phi_x * jacobian;
        let tau0 = jacobian.transpose() * gamma_t_f0;
        Ok((task.a_inv, j_lambda, sigma, tau0, leak))
    }

    /// Logs the inner task's channels and `leak` (`max |Φ_x M_n⁻¹ Γ_λᵀ|`).
    pub fn diagnostics(&self, sink: &mut dyn FnMut(&str, f64)) {
        self.inner.diagnostics(sink);
        sink("leak", self.leak.wide());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::smc::law::Convergence;
    use crate::smc::observer::Discretization;
    use nalgebra::{Matrix3, RowVector2, SMatrix, Vector1, Vector2, Vector3};

    #[test]
    fn secondary_force_stays_off_the_contact_direction() {
        let law = SlidingLaw::new(Convergence::Linear { rho: 50.0 }).unwrap();
        let obs = Observer::new(Vector1::new(300.0), Discretization::ZeroOrderHold).unwrap();
        let mut t = ForceTask::<3, 2, 1>::new(Vector1::new(20.0), law, obs).unwrap();
        let a = Matrix3::new(2.0, 0.3, 0.1, 0.3, 1.5, 0.2, 0.1, 0.2, 0.8);
        let j = SMatrix::<f64, 2, 3>::new(0.4, -0.3, 0.2, 0.5, 0.6, -0.1);
        let phi = RowVector2::new(0.6, 0.8);
        let tau = t
            .step(
                0.0,
                &a,
                &j,
                &phi,
                &Vector1::new(3.0),
                &Vector1::new(5.0),
                &Vector2::new(2.0, -1.0),
            )
            .unwrap();
        assert!(t.secondary_leak() < 1e-14, "{}", t.secondary_leak());
        assert!((t.last().sigma[0] + 0.1).abs() < 1e-15);
        assert!(tau.iter().all(|x| x.is_finite()));
        // The f₀ part of τ causes no acceleration along Φ_x J.
        let a_inv = a.try_inverse().unwrap();
        let m_n_inv = j * a_inv * j.transpose();
        let contact = project_with_inverse(m_n_inv, &phi).unwrap();
        let tau0 = j.transpose() * contact.null_space.transpose() * Vector2::new(2.0, -1.0);
        assert!(((phi * j) * a_inv * tau0)[0].abs() < 1e-14);
    }

    #[test]
    fn invalid_damping_and_parallel_contact_directions_are_errors() {
        let law = SlidingLaw::new(Convergence::Linear { rho: 50.0 }).unwrap();
        let obs = Observer::new(Vector2::repeat(300.0), Discretization::ZeroOrderHold).unwrap();
        assert!(ForceTask::<3, 3, 2>::new(Vector2::new(1.0, 0.0), law, obs).is_err());
        let mut t = ForceTask::<3, 3, 2>::new(Vector2::repeat(10.0), law, obs).unwrap();
        let a = Matrix3::identity();
        let phi = SMatrix::<f64, 2, 3>::new(1.0, 0.0, 0.0, 2.0, 0.0, 0.0);
        let z = Vector2::zeros();
        assert_eq!(
            t.step(0.0, &a, &a, &phi, &z, &z, &Vector3::zeros())
                .unwrap_err(),
            ControlError::Singular {
                quantity: "Φ A_n⁻¹ Φᵀ",
                index: crate::control::Index::Pivot(1),
                value: 0.0
            }
        );
    }
}
