//! Task-space sliding-mode tasks with a null-space secondary torque.
//!
//! In plain terms: control a few coordinates of the robot — keep the tool on a plane or a
//! line (a *constraint task*), or make it follow a path (an *operational task*) — and use the
//! remaining freedom for a secondary goal, such as a posture, that cannot disturb the task:
//! the secondary torque is projected so that it produces no task acceleration. The gains are
//! those of every observer-based task (`C`, the observer's `l`, the law's `ρ`) plus the
//! posture's gains ([`super::posture`]). The paper's constraint task (10), (22), (23) and
//! operational task (11), (24), (25), which differ only in what the task coordinate is.
//!
//! For a task coordinate `z(q) ∈ ℝᵐ` with Jacobian `Φ` (`Φ_q` or `J`) and nominal `A_n`:
//! ```text
//! z̈ = Φ q̈ + Φ̇ q̇ = Ω (f − f_dis),   Ω = Φ A_n⁻¹ Φᵀ = M⁻¹
//! σ = ė + C e,   σ̇ = Ω (f − f_eq),   f_eq = f_dis + M (z̈_ref − C ė)
//! f = f̂_eq − ρ M Ψ(σ),   τ = Φᵀ f + Γᵀ τ₀,   Γ = I − Φ^# Φ
//! ```
//! * constraint task: `e = φ(q)`, `ė = φ̇ = Φ_q q̇`, `M = M_φ`; in sliding `φ̇ + C_φ φ = 0`;
//! * operational task: `e = x − x_ref`, `ė = J q̇ − ẋ_ref`, `M = M_n`.
//!
//! `Φ̇ q̇` and the reference acceleration are part of `f_eq` (the observer (6) on `Γ_obs = Ω`
//! estimates them), so the task needs only `A_n` and `Φ`. The secondary torque `τ₀` acts through
//! `Γᵀ`, which produces no task acceleration (`Φ A_n⁻¹ Γᵀ = 0`): in sliding the remaining motion
//! obeys `Γ q̈ + A_n⁻¹ Γᵀ τ_dis = A_n⁻¹ Γᵀ τ₀` (see [`super::posture`] for a τ₀).

use super::configuration::TaskStep;
use super::law::SlidingLaw;
use super::observer::Observer;
use super::projector::{inertia_inverse, project_with_inverse, Projection};
use super::InvalidGain;
use crate::control::{check, ControlError};
use crate::real::Real;
use nalgebra::{SMatrix, SVector};

/// A sliding-mode task on an `M`-dimensional task coordinate of an `N`-DOF model, owning its
/// observer.
///
/// # Example
/// ```
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::smc::{Convergence, Discretization, Observer, OperationalTask, SlidingLaw};
/// // A 3-D position task of a 7-DOF arm.
/// let task = OperationalTask::<7, 3>::new(
///     SVector::repeat(10.0),
///     SlidingLaw::new(Convergence::Linear { rho: 25.0 })?,
///     Observer::new(SVector::repeat(200.0), Discretization::ZeroOrderHold)?,
/// )?;
/// # let _ = task;
/// # Ok::<(), iqv_runtime::smc::InvalidGain>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProjectedTask<const N: usize, const M: usize, S: Real = f64> {
    c: SVector<S, M>,
    /// The control law (20).
    pub law: SlidingLaw<M, S>,
    /// The observer (6) on `Γ = Ω`.
    pub observer: Observer<M, S>,
    last: TaskStep<N, M, S>,
    null_leak: S,
}

/// The constraint task (22)–(23): `e = φ`, `ė = Φ_q q̇`.
pub type ConstraintTask<const N: usize, const P: usize, S = f64> = ProjectedTask<N, P, S>;
/// The operational task (24)–(25): `e = x − x_ref`, `ė = J q̇ − ẋ_ref`.
pub type OperationalTask<const N: usize, const M: usize, S = f64> = ProjectedTask<N, M, S>;

impl<const N: usize, const M: usize, S: Real> ProjectedTask<N, M, S> {
    /// A task with manifold slopes `c` (`C = diag(c)`), law and observer.
    ///
    /// # Errors
    /// [`InvalidGain`] if some `cᵢ` is not finite and positive.
    pub fn new(
        c: SVector<S, M>,
        law: SlidingLaw<M, S>,
        observer: Observer<M, S>,
    ) -> Result<Self, InvalidGain> {
        if !c.iter().all(|x| x.is_finite() && *x > S::zero()) {
            return Err(InvalidGain("manifold slopes C must be finite and positive"));
        }
        Ok(Self {
            c,
            law,
            observer,
            last: TaskStep::default(),
            null_leak: S::zero(),
        })
    }

    /// A task used only through [`ProjectedTask::step_sigma`], where the caller forms `σ` (the
    /// slopes `C` are then unused and set to 1).
    #[must_use]
    pub fn for_manifold(law: SlidingLaw<M, S>, observer: Observer<M, S>) -> Self {
        Self {
            c: SVector::repeat(S::one()),
            law,
            observer,
            last: TaskStep::default(),
            null_leak: S::zero(),
        }
    }

    /// The manifold slopes.
    #[must_use]
    pub fn slopes(&self) -> &SVector<S, M> {
        &self.c
    }

    /// The quantities of the last step.
    #[must_use]
    pub fn last(&self) -> &TaskStep<N, M, S> {
        &self.last
    }

    /// `max |Φ Γ|` of the last step (zero to rounding: `τ₀` does not reach the task).
    #[must_use]
    pub fn null_space_leak(&self) -> S {
        self.null_leak
    }

    /// One sample, `dt` after the previous one (0 for the first), for the nominal inertia `a_n`,
    /// the task Jacobian `jacobian`, the task error `e` and its rate `e_dot`, and the secondary
    /// torque `tau0`. Returns the torque and the projection it used.
    ///
    /// # Errors
    /// [`ControlError::NonFiniteValue`], [`ControlError::Singular`] (rank-deficient Jacobian),
    /// [`ControlError::NotPositiveDefinite`] (indefinite `a_n`) or [`ControlError::InvalidStep`]
    /// (a `dt` the observer refuses: negative, NaN, infinite; see
    /// [`Observer::update`](super::observer::Observer::update)).
    pub fn step(
        &mut self,
        dt: f64,
        a_n: &SMatrix<S, N, N>,
        jacobian: &SMatrix<S, M, N>,
        e: &SVector<S, M>,
        e_dot: &SVector<S, M>,
        tau0: &SVector<S, N>,
    ) -> Result<(SVector<S, N>, Projection<N, M, S>), ControlError> {
        check::rows("task error e", e)?;
        check::rows("task error rate ė", e_dot)?;
        let sigma = e_dot + self.c.component_mul(e);
        self.step_sigma(dt, a_n, jacobian, &sigma, tau0)
    }

    /// [`ProjectedTask::step`] for a sliding variable the caller forms (the force and combined
    /// motion/force tasks: `σ = λ − λ_ref`, `σ = ė + Ce + Hλ`, …) whose rate obeys
    /// `σ̇ = Ω (f − f_eq)` with `Ω = Φ A_n⁻¹ Φᵀ` for the Jacobian `jacobian` through which `f`
    /// acts (`τ = Φᵀ f + Γᵀ τ₀`).
    ///
    /// # Errors
    /// As [`ProjectedTask::step`].
    pub fn step_sigma(
        &mut self,
        dt: f64,
        a_n: &SMatrix<S, N, N>,
        jacobian: &SMatrix<S, M, N>,
        sigma: &SVector<S, M>,
        tau0: &SVector<S, N>,
    ) -> Result<(SVector<S, N>, Projection<N, M, S>), ControlError> {
        self.step_sigma_inv(dt, inertia_inverse(a_n)?, jacobian, sigma, tau0)
    }

    /// [`ProjectedTask::step_sigma`] for an already inverted `A_n` (shared with another
    /// projection at the same configuration, as the force task does).
    ///
    /// # Errors
    /// As [`ProjectedTask::step`].
    pub fn step_sigma_inv(
        &mut self,
        dt: f64,
        a_inv: SMatrix<S, N, N>,
        jacobian: &SMatrix<S, M, N>,
        sigma: &SVector<S, M>,
        tau0: &SVector<S, N>,
    ) -> Result<(SVector<S, N>, Projection<N, M, S>), ControlError> {
        check::rows("sliding variable σ", sigma)?;
        check::joints("null-space torque τ₀", tau0)?;
        let p = project_with_inverse(a_inv, jacobian)?;
        if !(dt.is_finite() && dt >= 0.0) {
            return Err(ControlError::InvalidStep { dt });
        }
        self.finish(S::of(dt), jacobian, p, sigma, tau0)
    }

    /// [`ProjectedTask::step`] with the sample period `h` in `S` (the fixed-rate step,
    /// [`super::step`]). All or nothing: an error leaves the task (observer, last step, leak)
    /// as it was.
    ///
    /// # Errors
    /// As [`ProjectedTask::step`].
    #[allow(clippy::type_complexity)]
    pub fn advance(
        &mut self,
        h: S,
        a_n: &SMatrix<S, N, N>,
        jacobian: &SMatrix<S, M, N>,
        e: &SVector<S, M>,
        e_dot: &SVector<S, M>,
        tau0: &SVector<S, N>,
    ) -> Result<(SVector<S, N>, Projection<N, M, S>), ControlError> {
        check::rows("task error e", e)?;
        check::rows("task error rate ė", e_dot)?;
        let sigma = e_dot + self.c.component_mul(e);
        self.advance_sigma_inv(h, inertia_inverse(a_n)?, jacobian, &sigma, tau0)
    }

    /// [`ProjectedTask::step_sigma_inv`] with the sample period `h` in `S`, all or nothing.
    ///
    /// # Errors
    /// As [`ProjectedTask::step`].
    #[allow(clippy::type_complexity)]
    pub fn advance_sigma_inv(
        &mut self,
        h: S,
        a_inv: SMatrix<S, N, N>,
        jacobian: &SMatrix<S, M, N>,
        sigma: &SVector<S, M>,
        tau0: &SVector<S, N>,
    ) -> Result<(SVector<S, N>, Projection<N, M, S>), ControlError> {
        check::rows("sliding variable σ", sigma)?;
        check::joints("null-space torque τ₀", tau0)?;
        let p = project_with_inverse(a_inv, jacobian)?;
        self.finish(h, jacobian, p, sigma, tau0)
    }

    /// The observer, law and torque of a step on the projection `p`; commits only on success.
    #[allow(clippy::type_complexity)]
    fn finish(
        &mut self,
        h: S,
        jacobian: &SMatrix<S, M, N>,
        p: Projection<N, M, S>,
        sigma: &SVector<S, M>,
        tau0: &SVector<S, N>,
    ) -> Result<(SVector<S, N>, Projection<N, M, S>), ControlError> {
        let sigma = *sigma;
        let mut observer = self.observer;
        let estimate = observer.advance(h, &sigma, &p.inertia)?;
        let force = self.law.force(&estimate, &sigma, &p.inertia)?;
        observer.apply(&force)?;
        let torque = check::checked_joints(
            "task torque Φᵀ f + Γᵀ τ₀",
            jacobian.transpose() * force + p.null_space.transpose() * tau0,
        )?;
        self.observer = observer;
        self.null_leak = (jacobian * p.null_space).amax();
        self.last = TaskStep {
            sigma,
            estimate,
            force,
            torque,
        };
        Ok((torque, p))
    }

    /// Logs `sigma1…`, `ueq1…`, `f1…` and `null_leak` (`max |Φ Γ|`) of the last step.
    pub fn diagnostics(&self, sink: &mut dyn FnMut(&str, f64)) {
        self.last.diagnostics(sink);
        sink("null_leak", self.null_leak.wide());
    }
}
