//! Fixed-step RK4 and adaptive Dormand–Prince 5(4) integration of the closed loop.

use super::limits::{
    check_budget, check_horizon, check_log_interval, check_rows, check_step, fixed_step_plan,
    relative_step_floor, DEFAULT_MAX_FIXED_STEPS, DEFAULT_MAX_LOG_ROWS,
};
use super::{Log, Plant, SimError, SimFailure};
use crate::control::Controller;
use crate::forward::ForwardDynamics;
use core::fmt;
use nalgebra::SVector;

/// How the controller torque is updated during a fixed RK4 step.
///
/// # Example
/// ```
/// use iqv_runtime::sim::{Rk4Options, TorqueUpdate};
/// // The continuous-time loop instead of a sampled one (controller called at every RK stage).
/// let opts = Rk4Options::<2> { torque: TorqueUpdate::PerStage, ..Rk4Options::new(1e-3) };
/// # let _ = opts;
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TorqueUpdate {
    /// The controller is evaluated once at the start of each step and its torque held over the
    /// whole step (all four stages), as by a digital controller with sample period `dt` and a
    /// zero-order hold. Realistic, but the closed loop then converges to the continuous-time
    /// one only at first order in `dt` (the RK4 order applies to the sampled-data system).
    #[default]
    ZeroOrderHold,
    /// The controller is evaluated at every RK stage: RK4 integrates the continuous-time
    /// closed-loop ODE and is fourth-order accurate for it (when the controller is smooth).
    PerStage,
}

/// What a user channel callback sees at each logged sample.
#[derive(Clone, Copy, Debug)]
pub struct Sample<'s, const N: usize> {
    /// Time.
    pub t: f64,
    /// Positions.
    pub q: &'s SVector<f64, N>,
    /// Velocities.
    pub qd: &'s SVector<f64, N>,
    /// The torque applied at this sample.
    pub tau: &'s SVector<f64, N>,
}

/// User channels: called at every logged sample with the sample and a sink for
/// `(name, value)` pairs that become extra log columns (names fixed by the first sample).
///
/// # Example
/// ```
/// use iqv_models::planar2::Planar2;
/// use iqv_runtime::control::gains::Design;
/// use iqv_runtime::control::joint::{JointController, Law};
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::sim::{simulate_rk4_with, Channels, Plant, Rk4Options, Sample};
/// use iqv_runtime::trajectory::SetPoint;
/// let arm = Planar2::default();
/// let goal = SVector::from([0.4, 0.2]);
/// let mut ctl = JointController::from_design(&arm, SetPoint::new(goal), Law::Nqv, &goal, &Design::new(20.0, 1.0), None)?;
/// // Two extra log columns: the error norm and the mechanical power (a `move` closure: the
/// // channels must own what they read).
/// let extra = move |s: &Sample<'_, 2>, sink: &mut dyn FnMut(&str, f64)| {
///     sink("error", (goal - s.q).norm());
///     sink("power", s.tau.dot(s.qd));
/// };
/// let opts = Rk4Options { log_every: 0.01, channels: Some(&extra as &Channels<2>), ..Rk4Options::new(1e-3) };
/// let log = simulate_rk4_with(&Plant::new(&arm), &mut ctl, SVector::zeros(), SVector::zeros(), 0.5, &opts)?;
/// assert!(log.column("error").unwrap().last().unwrap() < &log.column("error").unwrap()[0]);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub type Channels<const N: usize> = dyn Fn(&Sample<'_, N>, &mut dyn FnMut(&str, f64));

/// Options of [`simulate_rk4_with`].
///
/// # Example
/// ```
/// use iqv_models::planar2::Planar2;
/// use iqv_runtime::control::gains::Design;
/// use iqv_runtime::control::joint::{JointController, Law};
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::sim::{simulate_rk4_with, Plant, Rk4Options, TorqueUpdate};
/// use iqv_runtime::trajectory::SetPoint;
///
/// let arm = Planar2::default();
/// let goal = SVector::from([0.5, 0.5]);
/// let design = Design::for_sample_time(1e-3);
/// let mut ctl = JointController::from_design(&arm, SetPoint::new(goal), Law::Gvc(Default::default()), &goal, &design, None)?;
/// // A 1 ms digital controller (zero-order hold), logged every 10 ms.
/// let opts = Rk4Options { log_every: 0.01, torque: TorqueUpdate::ZeroOrderHold, ..Rk4Options::new(1e-3) };
/// let log = simulate_rk4_with(&Plant::new(&arm), &mut ctl, SVector::zeros(), SVector::zeros(), 0.5, &opts)?;
/// assert_eq!(log.len(), 51);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Copy)]
pub struct Rk4Options<'a, const N: usize> {
    /// Step size (the controller's sample period under [`TorqueUpdate::ZeroOrderHold`]):
    /// finite, positive and at most [`MAX_FIXED_STEP`](super::MAX_FIXED_STEP)
    /// ([`SimError::InvalidStep`]).
    pub dt: f64,
    /// Log a row at the first step at or after every multiple of `log_every` (exactly at the
    /// multiples when `log_every` is a multiple of `dt`); `0` logs every step. The initial
    /// and final states are always logged. Finite and `≥ 0` ([`SimError::InvalidLogInterval`]).
    pub log_every: f64,
    /// Step budget: a run of more than `max_steps` steps (`t_end / dt`) is refused up front
    /// with [`SimError::StepBudgetExceeded`]. Default
    /// [`DEFAULT_MAX_FIXED_STEPS`](super::DEFAULT_MAX_FIXED_STEPS).
    pub max_steps: usize,
    /// Row limit of the log: a log of more rows (known up front from `t_end`, `dt` and
    /// `log_every`) is refused with [`SimError::LogTooLarge`]. Default
    /// [`DEFAULT_MAX_LOG_ROWS`](super::DEFAULT_MAX_LOG_ROWS).
    pub max_log_rows: usize,
    /// Held or per-stage torque.
    pub torque: TorqueUpdate,
    /// Extra log columns.
    pub channels: Option<&'a Channels<N>>,
}

impl<const N: usize> Rk4Options<'_, N> {
    /// Step `dt`, zero-order hold, logging every step, no user channels, the default step
    /// budget and log limit.
    #[must_use]
    pub fn new(dt: f64) -> Self {
        Self {
            dt,
            log_every: 0.0,
            max_steps: DEFAULT_MAX_FIXED_STEPS,
            max_log_rows: DEFAULT_MAX_LOG_ROWS,
            torque: TorqueUpdate::ZeroOrderHold,
            channels: None,
        }
    }
}

impl<const N: usize> fmt::Debug for Rk4Options<'_, N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Rk4Options")
            .field("dt", &self.dt)
            .field("log_every", &self.log_every)
            .field("max_steps", &self.max_steps)
            .field("max_log_rows", &self.max_log_rows)
            .field("torque", &self.torque)
            .field("channels", &self.channels.is_some())
            .finish()
    }
}

/// Options of [`simulate_rk45`]. `Default`: `rtol = 1e-6`, `atol = 1e-9`, automatic initial
/// step, `h_min = 1e-12`, no maximum step, `max_steps = 1_000_000`, log every accepted step,
/// at most [`DEFAULT_MAX_LOG_ROWS`](super::DEFAULT_MAX_LOG_ROWS) rows.
///
/// # Example
/// ```
/// use iqv_models::planar2::Planar2;
/// use iqv_runtime::control::gains::Design;
/// use iqv_runtime::control::joint::{JointController, Law};
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::sim::{simulate_rk45, Plant, Rk45Options};
/// use iqv_runtime::trajectory::SetPoint;
///
/// let arm = Planar2::default();
/// let goal = SVector::from([0.5, 0.5]);
/// let mut ctl = JointController::from_design(&arm, SetPoint::new(goal), Law::Ngvc, &goal, &Design::new(20.0, 1.0), None)?;
/// // The continuous-time closed loop to a tolerance, logged exactly every 50 ms.
/// let opts = Rk45Options { rtol: 1e-8, atol: 1e-10, log_every: 0.05, ..Rk45Options::default() };
/// let log = simulate_rk45(&Plant::new(&arm), &mut ctl, SVector::zeros(), SVector::zeros(), 1.0, &opts)?;
/// let end = log.q::<2>(log.len() - 1).unwrap();
/// assert!((end - goal).amax() < 1e-3);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Copy)]
pub struct Rk45Options<'a, const N: usize> {
    /// Relative tolerance (with `atol`: finite, `≥ 0`, not both zero, else
    /// [`SimError::InvalidTolerance`]).
    pub rtol: f64,
    /// Absolute tolerance (on positions in rad or m and velocities in rad/s or m/s alike).
    pub atol: f64,
    /// First step size; `0` chooses it automatically (Hairer–Nørsett–Wanner's estimate).
    /// Finite and `≥ 0` ([`SimError::InvalidStepBounds`]).
    pub h_init: f64,
    /// A rejected step that would shrink below `max(h_min, 10 ε |t|)` is a
    /// [`SimError::StepSizeUnderflow`] (steps shortened only to land on a log time or `t_end`
    /// are exempt). Finite, `≥ 0` and `≤ h_max`; `0` leaves only the relative floor, which
    /// still guarantees that every step advances `t`.
    pub h_min: f64,
    /// Largest step size (`> 0`, `+∞` allowed).
    pub h_max: f64,
    /// Budget of accepted plus rejected steps ([`SimError::StepBudgetExceeded`]); a run that
    /// needs more than `max_steps` steps even at `h_max` (or one per log time) is refused up
    /// front.
    pub max_steps: usize,
    /// Log exactly at every multiple of `log_every` (the integrator shortens steps to land on
    /// them, without letting that shrink the following steps); `0` logs every accepted step.
    /// The initial and final states are always logged. Finite and `≥ 0`
    /// ([`SimError::InvalidLogInterval`]).
    pub log_every: f64,
    /// Row limit of the log ([`SimError::LogTooLarge`]): refused up front when `log_every > 0`
    /// fixes the row count, otherwise returned when the limit is reached.
    pub max_log_rows: usize,
    /// Extra log columns.
    pub channels: Option<&'a Channels<N>>,
}

impl<const N: usize> Default for Rk45Options<'_, N> {
    fn default() -> Self {
        Self {
            rtol: 1e-6,
            atol: 1e-9,
            h_init: 0.0,
            h_min: 1e-12,
            h_max: f64::INFINITY,
            max_steps: 1_000_000,
            log_every: 0.0,
            max_log_rows: DEFAULT_MAX_LOG_ROWS,
            channels: None,
        }
    }
}

impl<const N: usize> fmt::Debug for Rk45Options<'_, N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Rk45Options")
            .field("rtol", &self.rtol)
            .field("atol", &self.atol)
            .field("h_init", &self.h_init)
            .field("h_min", &self.h_min)
            .field("h_max", &self.h_max)
            .field("max_steps", &self.max_steps)
            .field("log_every", &self.log_every)
            .field("max_log_rows", &self.max_log_rows)
            .field("channels", &self.channels.is_some())
            .finish()
    }
}

/// The plant, the controller and the log of one run.
struct Loop<'p, 'm, 'c, const N: usize, M: ForwardDynamics<N> + ?Sized, C: Controller<N> + ?Sized> {
    plant: &'p Plant<'m, N, M>,
    controller: &'c mut C,
    channels: Option<&'p Channels<N>>,
    log: Log,
    /// Row limit of the log.
    max_rows: usize,
}

impl<const N: usize, M: ForwardDynamics<N> + ?Sized, C: Controller<N> + ?Sized>
    Loop<'_, '_, '_, N, M, C>
{
    fn torque(
        &mut self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, SimError> {
        self.log.stats_mut().controller_calls += 1;
        let tau = self
            .controller
            .torque(t, q, qd)
            .map_err(|error| SimError::Control { t, error })?;
        SimError::check_finite(t, "controller torque", tau.as_slice())?;
        Ok(tau)
    }

    fn accel(
        &mut self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, SimError> {
        self.log.stats_mut().rhs_evaluations += 1;
        // The state of an RK stage first: a diverging joint overflows there, before the
        // plant's forces turn every joint NaN.
        SimError::check_finite(t, "q", q.as_slice())?;
        SimError::check_finite(t, "qd", qd.as_slice())?;
        self.plant.forward_dynamics(t, q, qd, tau)
    }

    /// The log, or the error with the log up to it.
    fn finish(self, result: Result<(), SimError>) -> Result<Log, SimFailure> {
        match result {
            Ok(()) => Ok(self.log),
            Err(error) => Err(SimFailure {
                error,
                log: std::boxed::Box::new(self.log),
            }),
        }
    }

    /// Appends a row; the controller's last call must have been at this state.
    ///
    /// # Errors
    /// [`SimError::LogTooLarge`] when the log already holds its row limit.
    fn record(
        &mut self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau: &SVector<f64, N>,
    ) -> Result<(), SimError> {
        let Loop {
            plant,
            controller,
            channels,
            log,
            max_rows,
        } = self;
        if log.len() >= *max_rows {
            return Err(SimError::LogTooLarge {
                t,
                max_rows: *max_rows,
            });
        }
        let energies = (
            plant.model.kinetic_energy(q, qd),
            plant.model.potential_energy(q),
        );
        let controller: &C = controller;
        let sample = Sample { t, q, qd, tau };
        log.push(t, q, qd, tau, energies, |sink| {
            controller.diagnostics(sink);
            if let Some(ch) = channels {
                ch(&sample, sink);
            }
        });
        Ok(())
    }
}

fn check_start<const N: usize>(
    q0: &SVector<f64, N>,
    qd0: &SVector<f64, N>,
    t_end: f64,
    log_every: f64,
) -> Result<(), SimError> {
    check_horizon(t_end)?;
    check_log_interval(log_every)?;
    SimError::check_finite(0.0, "initial q", q0.as_slice())?;
    SimError::check_finite(0.0, "initial qd", qd0.as_slice())
}

/// Simulates the closed loop from `(q0, q̇0)` at `t = 0` to `t_end` with fixed-step RK4 of step
/// `dt`, holding the controller torque over each step ([`TorqueUpdate::ZeroOrderHold`]), and
/// logs every `log_every` seconds (see [`Rk4Options::log_every`]), with the default step budget
/// and log limit of [`Rk4Options::new`].
///
/// # Errors
/// The argument checks of [`simulate_rk4_with`], made before anything runs; then see
/// [`SimError`]: the simulation stops at the first error.
pub fn simulate_rk4<const N: usize, M, C>(
    plant: &Plant<'_, N, M>,
    controller: &mut C,
    q0: SVector<f64, N>,
    qd0: SVector<f64, N>,
    t_end: f64,
    dt: f64,
    log_every: f64,
) -> Result<Log, SimFailure>
where
    M: ForwardDynamics<N> + ?Sized,
    C: Controller<N> + ?Sized,
{
    let opts = Rk4Options {
        log_every,
        ..Rk4Options::new(dt)
    };
    simulate_rk4_with(plant, controller, q0, qd0, t_end, &opts)
}

/// [`simulate_rk4`] with all options.
///
/// Steps are `dt` long, at `t_k = k·dt`, except the last, which is shortened to end exactly at
/// `t_end` (a remainder below `1e-9·dt` is absorbed instead).
///
/// # Errors
/// Before anything is integrated or allocated: [`SimError::InvalidStep`] unless
/// `0 < dt ≤ MAX_FIXED_STEP`, [`SimError::InvalidHorizon`] unless `t_end` is finite and
/// `≥ 0`, [`SimError::InvalidLogInterval`] unless `log_every` is, [`SimError::NonFinite`] at
/// `t = 0` for a non-finite initial state, [`SimError::StepBudgetExceeded`] if the run needs
/// more than `max_steps` steps and [`SimError::LogTooLarge`] if its log would have more than
/// `max_log_rows` rows. The log reserves at most [`RESERVE_ROWS`](super::RESERVE_ROWS) rows up
/// front. Then the simulation stops at the first run-time error (see [`SimError`]).
pub fn simulate_rk4_with<const N: usize, M, C>(
    plant: &Plant<'_, N, M>,
    controller: &mut C,
    q0: SVector<f64, N>,
    qd0: SVector<f64, N>,
    t_end: f64,
    opts: &Rk4Options<'_, N>,
) -> Result<Log, SimFailure>
where
    M: ForwardDynamics<N> + ?Sized,
    C: Controller<N> + ?Sized,
{
    let dt = opts.dt;
    check_step(dt)?;
    check_start(&q0, &qd0, t_end, opts.log_every)?;
    let log_every = opts.log_every;
    let (n, reserve) = fixed_step_plan(t_end, dt, log_every, opts.max_steps, opts.max_log_rows)?;
    let mut lp = Loop {
        plant,
        controller,
        channels: opts.channels,
        log: Log::new::<N>(reserve),
        max_rows: opts.max_log_rows,
    };
    let per_stage = opts.torque == TorqueUpdate::PerStage;
    let tol = 1e-9 * dt;
    let mut next_log = 0.0_f64;
    let (mut q, mut qd) = (q0, qd0);
    let result = (|| -> Result<(), SimError> {
        for k in 0..n {
            #[allow(clippy::cast_precision_loss)]
            let t = k as f64 * dt;
            let h = if k + 1 == n { t_end - t } else { dt };
            let half = 0.5 * h;
            let tau1 = lp.torque(t, &q, &qd)?;
            if t >= next_log - tol {
                lp.record(t, &q, &qd, &tau1)?;
                if log_every > 0.0 {
                    next_log = (((t + tol) / log_every).floor() + 1.0) * log_every;
                }
            }
            let a1 = lp.accel(t, &q, &qd, &tau1)?;

            let (q2, v2) = (q + qd * half, qd + a1 * half);
            let tau2 = if per_stage {
                lp.torque(t + half, &q2, &v2)?
            } else {
                tau1
            };
            let a2 = lp.accel(t + half, &q2, &v2, &tau2)?;

            let (q3, v3) = (q + v2 * half, qd + a2 * half);
            let tau3 = if per_stage {
                lp.torque(t + half, &q3, &v3)?
            } else {
                tau1
            };
            let a3 = lp.accel(t + half, &q3, &v3, &tau3)?;

            let (q4, v4) = (q + v3 * h, qd + a3 * h);
            let tau4 = if per_stage {
                lp.torque(t + h, &q4, &v4)?
            } else {
                tau1
            };
            let a4 = lp.accel(t + h, &q4, &v4, &tau4)?;

            q += (qd + (v2 + v3) * 2.0 + v4) * (h / 6.0);
            qd += (a1 + (a2 + a3) * 2.0 + a4) * (h / 6.0);
            SimError::check_finite(t + h, "q", q.as_slice())?;
            SimError::check_finite(t + h, "qd", qd.as_slice())?;
            lp.log.stats_mut().steps += 1;
        }
        let tau = lp.torque(t_end, &q, &qd)?;
        lp.record(t_end, &q, &qd, &tau)
    })();
    lp.finish(result)
}

// Dormand–Prince 5(4) tableau (Hairer, Nørsett & Wanner, Solving ODEs I, Table 5.2).
const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    // The last stage is evaluated at the fifth-order solution (FSAL).
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// Fifth-order minus embedded fourth-order weights.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339_200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];
const SAFETY: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;

/// One Dormand–Prince step's outcome.
struct Trial<const N: usize> {
    q: SVector<f64, N>,
    qd: SVector<f64, N>,
    qdd: SVector<f64, N>,
    tau: SVector<f64, N>,
    /// Scaled RMS error estimate (accept when `≤ 1`).
    err: f64,
}

/// RMS of `e / (atol + rtol · max(|y|, |y_new|))` over positions and velocities.
#[allow(clippy::too_many_arguments)]
fn error_norm<const N: usize>(
    eq: &SVector<f64, N>,
    ev: &SVector<f64, N>,
    q: &SVector<f64, N>,
    qn: &SVector<f64, N>,
    v: &SVector<f64, N>,
    vn: &SVector<f64, N>,
    atol: f64,
    rtol: f64,
) -> f64 {
    let mut sum = 0.0;
    for i in 0..N {
        let sq = atol + rtol * q[i].abs().max(qn[i].abs());
        let sv = atol + rtol * v[i].abs().max(vn[i].abs());
        sum += (eq[i] / sq).powi(2) + (ev[i] / sv).powi(2);
    }
    #[allow(clippy::cast_precision_loss)]
    let count = (2 * N).max(1) as f64;
    (sum / count).sqrt()
}

impl<const N: usize, M: ForwardDynamics<N> + ?Sized, C: Controller<N> + ?Sized>
    Loop<'_, '_, '_, N, M, C>
{
    /// A Dormand–Prince step of size `h` from `(t, q, q̇)` with `q̈ = qdd` there (FSAL).
    #[allow(clippy::too_many_arguments)]
    fn dopri_step(
        &mut self,
        t: f64,
        h: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
        atol: f64,
        rtol: f64,
    ) -> Result<Trial<N>, SimError> {
        let mut kq = [SVector::<f64, N>::zeros(); 7];
        let mut kv = [SVector::<f64, N>::zeros(); 7];
        kq[0] = *qd;
        kv[0] = *qdd;
        let (mut yq, mut yv, mut tau) = (*q, *qd, SVector::zeros());
        for s in 1..7 {
            yq = *q;
            yv = *qd;
            for j in 0..s {
                let a = A[s][j];
                if a != 0.0 {
                    yq += kq[j] * (h * a);
                    yv += kv[j] * (h * a);
                }
            }
            let ts = if s == 6 { t + h } else { t + C[s] * h };
            tau = self.torque(ts, &yq, &yv)?;
            kv[s] = self.accel(ts, &yq, &yv, &tau)?;
            kq[s] = yv;
        }
        let (mut eq, mut ev) = (SVector::<f64, N>::zeros(), SVector::<f64, N>::zeros());
        for j in 0..7 {
            if E[j] != 0.0 {
                eq += kq[j] * (h * E[j]);
                ev += kv[j] * (h * E[j]);
            }
        }
        SimError::check_finite(t + h, "q", yq.as_slice())?;
        SimError::check_finite(t + h, "qd", yv.as_slice())?;
        let err = error_norm(&eq, &ev, q, &yq, qd, &yv, atol, rtol);
        Ok(Trial {
            q: yq,
            qd: yv,
            qdd: kv[6],
            tau,
            err,
        })
    }

    /// Hairer–Nørsett–Wanner's starting step for a method of order 5.
    #[allow(clippy::too_many_arguments)]
    fn initial_step(
        &mut self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
        atol: f64,
        rtol: f64,
        h_max: f64,
    ) -> f64 {
        let rms = |a: &SVector<f64, N>, b: &SVector<f64, N>| {
            let mut sum = 0.0;
            for i in 0..N {
                sum += (a[i] / (atol + rtol * q[i].abs())).powi(2)
                    + (b[i] / (atol + rtol * qd[i].abs())).powi(2);
            }
            #[allow(clippy::cast_precision_loss)]
            let count = (2 * N).max(1) as f64;
            (sum / count).sqrt()
        };
        let d0 = rms(q, qd);
        let d1 = rms(qd, qdd);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        }
        .min(h_max);
        let (q1, v1) = (q + qd * h0, qd + qdd * h0);
        let Ok(a1) = self
            .torque(h0, &q1, &v1)
            .and_then(|tau| self.accel(h0, &q1, &v1, &tau))
        else {
            return h0;
        };
        let d2 = rms(&(v1 - qd), &(a1 - qdd)) / h0;
        let d = d1.max(d2);
        let h1 = if d <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d).powf(0.2)
        };
        (100.0 * h0).min(h1).min(h_max)
    }
}

/// Simulates the closed loop from `(q0, q̇0)` at `t = 0` to `t_end` with adaptive
/// Dormand–Prince 5(4) (FSAL, local extrapolation, elementary step-size control
/// `h ← h · clamp(0.9 · err^(−1/5), 0.2, 10)`, no growth right after a rejection).
///
/// The controller is evaluated at every stage (the continuous-time closed loop; for a
/// sampled-data controller use [`simulate_rk4_with`] with [`TorqueUpdate::ZeroOrderHold`]).
/// A failure of the plant or the controller at a trial stage is treated like a rejected
/// step (the step shrinks by 5×); it is returned only once the step would fall below `h_min`.
///
/// Every step advances `t` by more than `10 ε |t|` (with `h_min = 0` too), and the run ends
/// after at most `max_steps` attempts, with at most `max_log_rows` rows in the log.
///
/// # Errors
/// Before anything is integrated or allocated: [`SimError::InvalidTolerance`],
/// [`SimError::InvalidStepBounds`], [`SimError::InvalidHorizon`],
/// [`SimError::InvalidLogInterval`] (see [`Rk45Options`]), [`SimError::NonFinite`] at `t = 0`
/// for a non-finite initial state, [`SimError::StepBudgetExceeded`] if even steps of `h_max`
/// (or one step per log time) need more than `max_steps` steps, and [`SimError::LogTooLarge`]
/// if `log_every > 0` asks for more than `max_log_rows` rows. The log reserves at most
/// [`RESERVE_ROWS`](super::RESERVE_ROWS) rows up front. During the run:
/// [`SimError::StepBudgetExceeded`], [`SimError::LogTooLarge`] (logging every step),
/// [`SimError::StepSizeUnderflow`] and the plant's and controller's errors (see [`SimError`]).
pub fn simulate_rk45<const N: usize, M, C>(
    plant: &Plant<'_, N, M>,
    controller: &mut C,
    q0: SVector<f64, N>,
    qd0: SVector<f64, N>,
    t_end: f64,
    opts: &Rk45Options<'_, N>,
) -> Result<Log, SimFailure>
where
    M: ForwardDynamics<N> + ?Sized,
    C: Controller<N> + ?Sized,
{
    let Rk45Options {
        rtol,
        atol,
        h_init,
        h_min,
        h_max,
        max_steps,
        log_every,
        max_log_rows,
        channels,
    } = *opts;
    if !(rtol.is_finite() && atol.is_finite() && rtol >= 0.0 && atol >= 0.0 && rtol + atol > 0.0) {
        return Err(SimError::InvalidTolerance { rtol, atol }.into());
    }
    if !(h_min.is_finite()
        && h_min >= 0.0
        && h_max > 0.0
        && h_min <= h_max
        && h_init.is_finite()
        && h_init >= 0.0)
    {
        return Err(SimError::InvalidStepBounds {
            h_min,
            h_init,
            h_max,
        }
        .into());
    }
    check_start(&q0, &qd0, t_end, log_every)?;
    // Lower bounds on the work: steps of at most h_max, and one step end per log time.
    let per_log = if log_every > 0.0 {
        (t_end / log_every).floor()
    } else {
        0.0
    };
    let longest = if log_every > 0.0 {
        h_max.min(log_every)
    } else {
        h_max
    };
    check_budget((t_end / h_max).max(per_log), max_steps, longest, t_end)?;
    let reserve = if log_every > 0.0 {
        check_rows(per_log + 2.0, max_log_rows, log_every, t_end)?
    } else {
        max_steps.saturating_add(2).min(max_log_rows)
    };
    let mut lp = Loop {
        plant,
        controller,
        channels,
        log: Log::new::<N>(reserve),
        max_rows: max_log_rows,
    };
    let mut t = 0.0_f64;
    let (mut q, mut qd) = (q0, qd0);
    let result = (|| -> Result<(), SimError> {
        let mut tau = lp.torque(t, &q, &qd)?;
        let mut qdd = lp.accel(t, &q, &qd, &tau)?;
        lp.record(t, &q, &qd, &tau)?;
        if t_end == 0.0 {
            return Ok(());
        }
        let mut h = if h_init > 0.0 {
            h_init
        } else {
            lp.initial_step(&q, &qd, &qdd, atol, rtol, h_max)
        }
        .min(h_max);

        // Log times m · log_every; one that falls within a hair of t_end is left to the final row.
        let mut m = 1.0_f64;
        let next_sample = |m: f64| {
            let ts = m * log_every;
            if log_every > 0.0 && ts < t_end - 1e-9 * log_every {
                ts
            } else {
                f64::INFINITY
            }
        };
        let mut next_log = next_sample(m);
        let mut attempts = 0_usize;
        let mut last_rejected = false;
        loop {
            let target = next_log.min(t_end);
            let (step, clipped) = if t + 1.01 * h >= target {
                (target - t, true)
            } else {
                (h, false)
            };
            if attempts >= max_steps {
                return Err(SimError::StepBudgetExceeded { t, steps: attempts });
            }
            if !clipped && step <= relative_step_floor(t) {
                // Accepted steps may have shrunk below what still moves t (h_min = 0).
                return Err(SimError::StepSizeUnderflow { t, h: step });
            }
            attempts += 1;
            match lp.dopri_step(t, step, &q, &qd, &qdd, atol, rtol) {
                Ok(trial) if trial.err <= 1.0 => {
                    t = if clipped { target } else { t + step };
                    q = trial.q;
                    qd = trial.qd;
                    qdd = trial.qdd;
                    tau = trial.tau;
                    lp.log.stats_mut().steps += 1;
                    let mut fac = if trial.err == 0.0 {
                        FAC_MAX
                    } else {
                        (SAFETY * trial.err.powf(-0.2)).clamp(FAC_MIN, FAC_MAX)
                    };
                    if last_rejected {
                        fac = fac.min(1.0);
                    }
                    let mut h_new = step * fac;
                    if clipped && fac >= 1.0 {
                        // A step shortened to hit a log time says nothing against the proposal.
                        h_new = h_new.max(h);
                    }
                    h = h_new.min(h_max);
                    last_rejected = false;
                    if t >= t_end {
                        lp.record(t, &q, &qd, &tau)?;
                        break;
                    }
                    if log_every == 0.0 || t >= next_log {
                        lp.record(t, &q, &qd, &tau)?;
                    }
                    if t >= next_log {
                        m += 1.0;
                        next_log = next_sample(m);
                    }
                }
                outcome => {
                    lp.log.stats_mut().rejected += 1;
                    let fac = match &outcome {
                        Ok(trial) if trial.err.is_finite() => {
                            (SAFETY * trial.err.powf(-0.2)).clamp(FAC_MIN, 1.0)
                        }
                        Ok(_) => FAC_MIN,
                        Err(_) => FAC_MIN,
                    };
                    h = step * fac;
                    last_rejected = true;
                    if h < h_min || h <= relative_step_floor(t) || t + h <= t || h.is_nan() {
                        return Err(match outcome {
                            Ok(_) => SimError::StepSizeUnderflow { t, h },
                            Err(e) => e,
                        });
                    }
                }
            }
        }
        Ok(())
    })();
    lp.finish(result)
}
