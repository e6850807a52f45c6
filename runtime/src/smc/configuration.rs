//! Joint-space tracking with the observer: every joint follows `q_ref(t)` using only the
//! nominal inertia `A_n(q)`; gravity, friction and mismatch are estimated, not modelled. The
//! gains: `C` (error decay rate once sliding), the observer's `l` and the law's `ρ`
//! ([`super`] has a worked example). The paper's configuration-space task (8), (9), (21).
//!
//! With `A(q) q̈ + b + g + τ_ext = τ`, `A = A_n + ΔA` and `τ_dis = b + g + ΔA q̈ + τ_ext`, the
//! manifold `σ_q = ė_q + C_q e_q` (`e_q = q − q_ref`) has the error dynamics
//! ```text
//! σ̇_q = A_n⁻¹ (τ − τ_eq),     τ_eq = τ_dis + A_n (q̈_ref − C_q ė_q)
//! ```
//! and the control is `τ = τ̂_eq − ρ A_n Ψ(σ_q)` with the observer (6) on `Γ = A_n⁻¹`. The only
//! model quantity is `A_n(q)`; Coriolis, gravity, friction and the reference acceleration are all
//! in `τ_eq`, which the observer estimates.

use super::law::SlidingLaw;
use super::observer::Observer;
use super::{log_vector, InvalidGain};
use crate::control::{check, ControlError};
use crate::real::Real;
use nalgebra::{SMatrix, SVector};

/// Quantities of the last step of a task, for logging.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskStep<const N: usize, const M: usize, S: Real = f64> {
    /// The sliding variable `σ`.
    pub sigma: SVector<S, M>,
    /// The estimate `f̂_eq` used in this step.
    pub estimate: SVector<S, M>,
    /// The task force `f` (after limits).
    pub force: SVector<S, M>,
    /// The joint torque.
    pub torque: SVector<S, N>,
}

impl<const N: usize, const M: usize, S: Real> Default for TaskStep<N, M, S> {
    fn default() -> Self {
        Self {
            sigma: SVector::zeros(),
            estimate: SVector::zeros(),
            force: SVector::zeros(),
            torque: SVector::zeros(),
        }
    }
}

impl<const N: usize, const M: usize, S: Real> TaskStep<N, M, S> {
    /// Logs `sigma1…`, `ueq1…` (the estimate) and `f1…`.
    pub fn diagnostics(&self, sink: &mut dyn FnMut(&str, f64)) {
        log_vector(sink, "sigma", &self.sigma);
        log_vector(sink, "ueq", &self.estimate);
        log_vector(sink, "f", &self.force);
    }
}

/// The configuration-space sliding-mode task (21): it owns the observer state.
///
/// # Example
/// ```
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::smc::{ConfigurationTask, Convergence, Discretization, Observer, SlidingLaw};
/// let task = ConfigurationTask::new(
///     SVector::<f64, 3>::repeat(10.0), // C: the joint error decays at 10 1/s once sliding
///     SlidingLaw::new(Convergence::Linear { rho: 25.0 })?,
///     Observer::new(SVector::repeat(200.0), Discretization::ZeroOrderHold)?,
/// )?;
/// # let _ = task;
/// # Ok::<(), iqv_runtime::smc::InvalidGain>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConfigurationTask<const N: usize, S: Real = f64> {
    /// `C_q = diag(c)` of the manifold (1/s, positive).
    c: SVector<S, N>,
    /// The control law (20).
    pub law: SlidingLaw<N, S>,
    /// The observer (6) on `Γ = A_n⁻¹`.
    pub observer: Observer<N, S>,
    last: TaskStep<N, N, S>,
}

impl<const N: usize, S: Real> ConfigurationTask<N, S> {
    /// A task with manifold slopes `c`, law and observer.
    ///
    /// # Errors
    /// [`InvalidGain`] if some `cᵢ` is not finite and positive.
    pub fn new(
        c: SVector<S, N>,
        law: SlidingLaw<N, S>,
        observer: Observer<N, S>,
    ) -> Result<Self, InvalidGain> {
        if !c.iter().all(|x| x.is_finite() && *x > S::zero()) {
            return Err(InvalidGain("manifold slopes C must be finite and positive"));
        }
        Ok(Self {
            c,
            law,
            observer,
            last: TaskStep::default(),
        })
    }

    /// The manifold slopes `C_q`.
    #[must_use]
    pub fn slopes(&self) -> &SVector<S, N> {
        &self.c
    }

    /// The quantities of the last step.
    #[must_use]
    pub fn last(&self) -> &TaskStep<N, N, S> {
        &self.last
    }

    /// `σ_q = ė + C_q e`.
    #[must_use]
    pub fn sliding_variable(&self, e: &SVector<S, N>, e_dot: &SVector<S, N>) -> SVector<S, N> {
        e_dot + self.c.component_mul(e)
    }

    /// One sample, `dt` after the previous one (0 for the first): the torque for the nominal
    /// inertia `a_n = A_n(q)` and the errors `e = q − q_ref`, `ė = q̇ − q̇_ref`.
    ///
    /// # Errors
    /// [`ControlError::NonFiniteValue`] for NaN/∞ inputs or torque; [`ControlError::InvalidStep`]
    /// for a `dt` the observer refuses (negative, NaN, infinite; see
    /// [`Observer::update`](super::observer::Observer::update)).
    pub fn step(
        &mut self,
        dt: f64,
        a_n: &SMatrix<S, N, N>,
        e: &SVector<S, N>,
        e_dot: &SVector<S, N>,
    ) -> Result<SVector<S, N>, ControlError> {
        check::joints("joint error e", e)?;
        check::joints("joint error rate ė", e_dot)?;
        check::matrix("nominal inertia A_n", a_n)?;
        if !(dt.is_finite() && dt >= 0.0) {
            return Err(ControlError::InvalidStep { dt });
        }
        self.advance(S::of(dt), a_n, e, e_dot)
    }

    /// [`ConfigurationTask::step`] with the sample period `h` in `S` (the fixed-rate step,
    /// [`super::step::configuration`]). All or nothing: an error leaves the task (observer and
    /// last step) as it was.
    ///
    /// # Errors
    /// As [`ConfigurationTask::step`].
    pub fn advance(
        &mut self,
        h: S,
        a_n: &SMatrix<S, N, N>,
        e: &SVector<S, N>,
        e_dot: &SVector<S, N>,
    ) -> Result<SVector<S, N>, ControlError> {
        check::joints("joint error e", e)?;
        check::joints("joint error rate ė", e_dot)?;
        check::matrix("nominal inertia A_n", a_n)?;
        let sigma = self.sliding_variable(e, e_dot);
        let mut observer = self.observer;
        let estimate = observer.advance(h, &sigma, a_n)?;
        let tau = self.law.force(&estimate, &sigma, a_n)?;
        observer.apply(&tau)?;
        self.observer = observer;
        self.last = TaskStep {
            sigma,
            estimate,
            force: tau,
            torque: tau,
        };
        Ok(tau)
    }

    /// Logs `sigma1…`, `ueq1…` and `f1…` of the last step.
    pub fn diagnostics(&self, sink: &mut dyn FnMut(&str, f64)) {
        self.last.diagnostics(sink);
    }
}
