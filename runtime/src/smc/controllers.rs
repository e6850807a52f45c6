//! [`Controller`] adapters: a task of this module, a nominal generated model (`A_n`, and the
//! posture's bias terms) and a reference, for the closed loops of [`crate::sim`].
//!
//! The observer is sampled: each `torque` call at a later time is a new sample, with `T` the
//! time since the previous call; a call at the same (or an earlier) time re-evaluates the
//! current sample without advancing the observer. Simulate with
//! [`TorqueUpdate::ZeroOrderHold`](crate::sim::TorqueUpdate) (one call per step), the sampled
//! loop the observer is designed for. Each `torque` runs the fixed-rate step of [`super::step`]
//! (one source per task) with the time since the previous call as the sample period.

use super::configuration::ConfigurationTask;
use super::constraint::TaskConstraint;
use super::log_vector;
use super::posture::Posture;
use super::projected::{ConstraintTask, OperationalTask};
use super::step;
use crate::control::operational::TaskReference;
use crate::control::{check, ControlError, Controller};
use crate::math::sqrt;
use crate::model::{CoriolisMatrix, Dynamics};
use crate::real::Real;
use crate::trajectory::Trajectory;
use nalgebra::SVector;

/// Sample times of the calls: `T = t − t_prev` for a later `t`, else 0.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct SampleClock {
    last: Option<f64>,
}

impl SampleClock {
    /// `t` must be finite (the controllers check it first).
    fn tick(&mut self, t: f64) -> f64 {
        match self.last {
            Some(prev) if t <= prev => 0.0,
            Some(prev) => {
                self.last = Some(t);
                t - prev
            }
            None => {
                self.last = Some(t);
                0.0
            }
        }
    }
}

/// Joint-space tracking (21) of a trajectory with a nominal model.
///
/// # Example
/// ```
/// use iqv_models::yasukawa::Yasukawa;
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::sim::{simulate_rk4_with, Plant, Rk4Options};
/// use iqv_runtime::smc::{ConfigurationController, ConfigurationTask, Convergence, Discretization, Observer, SlidingLaw};
/// use iqv_runtime::trajectory::SetPoint;
/// let arm = Yasukawa::default();
/// let task = ConfigurationTask::new(
///     SVector::repeat(10.0),
///     SlidingLaw::new(Convergence::Linear { rho: 25.0 })?,
///     Observer::new(SVector::repeat(200.0), Discretization::ZeroOrderHold)?,
/// )?;
/// let goal = SVector::from([0.3, 0.2, 0.9]);
/// let mut ctl = ConfigurationController::new(&arm, SetPoint::new(goal), task);
/// let opts = Rk4Options { log_every: 0.01, ..Rk4Options::new(5e-4) };
/// let log = simulate_rk4_with(&Plant::new(&arm), &mut ctl, SVector::from([0.0, 0.3, 0.8]), SVector::zeros(), 1.0, &opts)?;
/// assert!(log.column("e_norm").unwrap().last().unwrap() < &1e-3);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Copy, Debug)]
pub struct ConfigurationController<'a, const N: usize, Mdl, T, S: Real = f64> {
    /// The nominal model (`A_n` only).
    pub model: &'a Mdl,
    /// `q_ref(t)`.
    pub trajectory: T,
    /// The task with its observer.
    pub task: ConfigurationTask<N, S>,
    clock: SampleClock,
    e: SVector<S, N>,
}

impl<'a, const N: usize, S: Real, Mdl: Dynamics<N, S>, T: Trajectory<N>>
    ConfigurationController<'a, N, Mdl, T, S>
{
    /// A controller for `task` on `model` tracking `trajectory`.
    pub fn new(model: &'a Mdl, trajectory: T, task: ConfigurationTask<N, S>) -> Self {
        Self {
            model,
            trajectory,
            task,
            clock: SampleClock::default(),
            e: SVector::zeros(),
        }
    }

    /// The last joint error `q − q_ref`.
    #[must_use]
    pub fn error(&self) -> &SVector<S, N> {
        &self.e
    }
}

/// The `f64` boundary: `q`, `q̇` and the reference rounded to `S`, the torque widened (all the
/// identity for `f64`); the sample time stays `f64`.
impl<const N: usize, S: Real, Mdl: Dynamics<N, S>, T: Trajectory<N>> Controller<N>
    for ConfigurationController<'_, N, Mdl, T, S>
{
    fn torque(
        &mut self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, ControlError> {
        let (q, qd) = (q.map(S::of), qd.map(S::of));
        check::state(t, &q, &qd)?;
        let dt = self.clock.tick(t);
        let r = self.trajectory.sample(t).cast::<S>();
        self.e = q - r.q;
        let tau = step::configuration(self.model, &mut self.task, S::of(dt), &q, &qd, &r)?;
        Ok(tau.map(Real::wide))
    }

    /// `sigma1…`, `ueq1…`, `f1…` and `e_norm` (‖q − q_ref‖).
    fn diagnostics(&self, sink: &mut dyn FnMut(&str, f64)) {
        self.task.diagnostics(sink);
        sink("e_norm", self.e.norm().wide());
    }
}

/// Operational-space tracking (24)–(25) with null-space posture control.
///
/// # Example
/// ```
/// use iqv_models::yasukawa::Yasukawa;
/// use iqv_runtime::control::operational::Direct;
/// use iqv_runtime::control::Controller;
/// use iqv_runtime::kinematics::TaskMap;
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::smc::{Convergence, Discretization, Observer, OperationalController, OperationalTask, Posture, SlidingLaw};
/// use iqv_runtime::trajectory::SetPoint;
/// let arm = Yasukawa::default();
/// let q = SVector::from([0.0, 0.3, 0.8]);
/// let map = arm.position(); // the tool position, 3-D
/// let goal = map.value(&q) + SVector::from([0.05, 0.0, 0.0]);
/// let task = OperationalTask::new(
///     SVector::repeat(10.0),
///     SlidingLaw::new(Convergence::Linear { rho: 25.0 })?,
///     Observer::new(SVector::repeat(200.0), Discretization::ZeroOrderHold)?,
/// )?;
/// let posture = Posture::new(SetPoint::new(q), SVector::repeat(25.0), SVector::repeat(10.0))?;
/// let mut ctl = OperationalController::new(&arm, map, Direct(SetPoint::new(goal)), posture, task);
/// let tau = ctl.torque(0.0, &q, &SVector::zeros())?;
/// assert!(tau.iter().all(|t| t.is_finite()));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Copy, Debug)]
pub struct OperationalController<'a, const N: usize, const M: usize, Mdl, F, R, T, S: Real = f64> {
    /// The nominal model (`A_n`, and `C q̇ + G` for the posture).
    pub model: &'a Mdl,
    /// The task map `x(q)`.
    pub map: F,
    /// `x_ref(t)`.
    pub reference: R,
    /// The null-space posture `τ₀`.
    pub posture: Posture<N, T, S>,
    /// The task with its observer.
    pub task: OperationalTask<N, M, S>,
    clock: SampleClock,
    e: SVector<S, M>,
}

impl<'a, const N: usize, const M: usize, Mdl, F, R, T, S: Real>
    OperationalController<'a, N, M, Mdl, F, R, T, S>
where
    Mdl: Dynamics<N, S>,
    F: crate::kinematics::TaskMap<N, M, S>,
    R: TaskReference<M, S>,
    T: Trajectory<N>,
{
    /// A controller for `task` on `model` and `map` tracking `reference`, with `posture`.
    pub fn new(
        model: &'a Mdl,
        map: F,
        reference: R,
        posture: Posture<N, T, S>,
        task: OperationalTask<N, M, S>,
    ) -> Self {
        Self {
            model,
            map,
            reference,
            posture,
            task,
            clock: SampleClock::default(),
            e: SVector::zeros(),
        }
    }

    /// The last task error `x ⊖ x_ref` ([`crate::kinematics::TaskMap::difference`]: `x − x_ref`
    /// except on `orientation` rows, which hold `log(R R_refᵀ)`).
    #[must_use]
    pub fn error(&self) -> &SVector<S, M> {
        &self.e
    }
}

/// The `f64` boundary, as for [`ConfigurationController`].
impl<const N: usize, const M: usize, Mdl, F, R, T, S: Real> Controller<N>
    for OperationalController<'_, N, M, Mdl, F, R, T, S>
where
    Mdl: Dynamics<N, S> + CoriolisMatrix<N, S>,
    F: crate::kinematics::TaskMap<N, M, S>,
    R: TaskReference<M, S>,
    T: Trajectory<N>,
{
    fn torque(
        &mut self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, ControlError> {
        let (q, qd) = (&q.map(S::of), &qd.map(S::of));
        check::state(t, q, qd)?;
        let dt = self.clock.tick(t);
        let r = self.reference.task_reference(t);
        let r0 = self.posture.trajectory.sample(t).cast::<S>();
        let (tau, e) = step::operational(
            self.model,
            &self.map,
            &mut self.task,
            &self.posture,
            S::of(dt),
            q,
            qd,
            &r,
            &r0,
        )?;
        self.e = e;
        Ok(tau.map(Real::wide))
    }

    /// `sigma1…`, `ueq1…`, `f1…`, `null_leak`, `ex1…` (x − x_ref) and `ex_norm`.
    fn diagnostics(&self, sink: &mut dyn FnMut(&str, f64)) {
        self.task.diagnostics(sink);
        log_vector(sink, "ex", &self.e);
        sink("ex_norm", sqrt(self.e.norm_squared().wide()));
    }
}

/// Constraint maintenance (22)–(23) with null-space posture control.
///
/// # Example
/// ```
/// use iqv_models::yasukawa::Yasukawa;
/// use iqv_runtime::control::Controller;
/// use iqv_runtime::kinematics::TaskMap;
/// use iqv_runtime::nalgebra::{SMatrix, SVector};
/// use iqv_runtime::smc::{AffineTaskConstraint, ConstraintController, ConstraintTask, Convergence, Discretization, Observer, Posture, SlidingLaw};
/// use iqv_runtime::trajectory::Quintic;
/// let arm = Yasukawa::default();
/// let q = SVector::from([0.0, 0.3, 0.8]);
/// let map = arm.position();
/// // Keep the tool on the horizontal plane through its start while the posture moves.
/// let plane = AffineTaskConstraint { map, selection: SMatrix::<f64, 1, 3>::new(0.0, 0.0, 1.0), origin: map.value(&q) };
/// let task = ConstraintTask::new(
///     SVector::repeat(10.0),
///     SlidingLaw::new(Convergence::Linear { rho: 25.0 })?,
///     Observer::new(SVector::repeat(200.0), Discretization::ZeroOrderHold)?,
/// )?;
/// let sweep = Quintic::new(q, q + SVector::from([0.5, 0.0, 0.0]), 2.0)?;
/// let posture = Posture::new(sweep, SVector::repeat(25.0), SVector::repeat(10.0))?;
/// let mut ctl = ConstraintController::new(&arm, plane, posture, task);
/// let tau = ctl.torque(0.0, &q, &SVector::zeros())?;
/// assert!(tau.iter().all(|t| t.is_finite()));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Copy, Debug)]
pub struct ConstraintController<'a, const N: usize, const P: usize, Mdl, Cst, T, S: Real = f64> {
    /// The nominal model (`A_n`, and `C q̇ + G` for the posture).
    pub model: &'a Mdl,
    /// `φ(q)`.
    pub constraint: Cst,
    /// The null-space posture `τ₀`.
    pub posture: Posture<N, T, S>,
    /// The task with its observer.
    pub task: ConstraintTask<N, P, S>,
    clock: SampleClock,
    phi: SVector<S, P>,
}

impl<'a, const N: usize, const P: usize, Mdl, Cst, T, S: Real>
    ConstraintController<'a, N, P, Mdl, Cst, T, S>
where
    Mdl: Dynamics<N, S>,
    Cst: TaskConstraint<N, P, S>,
    T: Trajectory<N>,
{
    /// A controller holding `constraint` with `task` on `model`, with `posture`.
    pub fn new(
        model: &'a Mdl,
        constraint: Cst,
        posture: Posture<N, T, S>,
        task: ConstraintTask<N, P, S>,
    ) -> Self {
        Self {
            model,
            constraint,
            posture,
            task,
            clock: SampleClock::default(),
            phi: SVector::zeros(),
        }
    }

    /// The last constraint value `φ(q)`.
    #[must_use]
    pub fn residual(&self) -> &SVector<S, P> {
        &self.phi
    }
}

/// The `f64` boundary, as for [`ConfigurationController`].
impl<const N: usize, const P: usize, Mdl, Cst, T, S: Real> Controller<N>
    for ConstraintController<'_, N, P, Mdl, Cst, T, S>
where
    Mdl: Dynamics<N, S> + CoriolisMatrix<N, S>,
    Cst: TaskConstraint<N, P, S>,
    T: Trajectory<N>,
{
    fn torque(
        &mut self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, ControlError> {
        let (q, qd) = (&q.map(S::of), &qd.map(S::of));
        check::state(t, q, qd)?;
        let dt = self.clock.tick(t);
        let r0 = self.posture.trajectory.sample(t).cast::<S>();
        let (tau, phi) = step::constraint(
            self.model,
            &self.constraint,
            &mut self.task,
            &self.posture,
            S::of(dt),
            q,
            qd,
            &r0,
        )?;
        self.phi = phi;
        Ok(tau.map(Real::wide))
    }

    /// `sigma1…`, `ueq1…`, `f1…`, `null_leak` and `phi1…`.
    fn diagnostics(&self, sink: &mut dyn FnMut(&str, f64)) {
        self.task.diagnostics(sink);
        log_vector(sink, "phi", &self.phi);
    }
}
