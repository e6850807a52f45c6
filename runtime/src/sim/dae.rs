//! Closed-loop simulation of constrained mechanisms (index-1 DAE through the KKT system) with
//! drift control — Baumgarte stabilisation and/or projection onto the position and velocity
//! constraint manifolds — and a drift monitor.

use super::limits::{
    check_budget, check_horizon, check_log_interval, check_rows, check_step,
    DEFAULT_MAX_FIXED_STEPS, DEFAULT_MAX_LOG_ROWS,
};
use super::{SimError, SimFailure, MAX_FIXED_STEP};
use crate::constrained::{
    forward_dynamics, project_velocity, rk4_step, solve_dependent, Baumgarte, Constraints,
};
use crate::control::{ControlError, Index};
use crate::model::{CoriolisMatrix, Dynamics};
use nalgebra::SVector;
use std::string::{String, ToString};
use std::vec::Vec;

/// A sampled control law `U = u(t, Q, Q̇)` for [`simulate_constrained`].
pub type ControlLaw<'a, const N: usize> = dyn FnMut(f64, &SVector<f64, N>, &SVector<f64, N>) -> Result<SVector<f64, N>, ControlError>
    + 'a;

/// Options of [`simulate_constrained`].
///
/// # Example
/// ```
/// use iqv_models::slider_crank::SliderCrank;
/// use iqv_runtime::constrained::{solve_dependent, Baumgarte};
/// use iqv_runtime::nalgebra::{SVector, Vector2};
/// use iqv_runtime::sim::dae::{simulate_constrained, DaeOptions};
///
/// let crank = SliderCrank::default();
/// let q0 = solve_dependent::<2, 1, _>(&crank, &Vector2::new(-0.3, 4.712), 1e-14, 50)?;
/// // Unpowered: the mechanism falls under gravity, its loop held closed by the multiplier.
/// let mut free = |_t: f64, _q: &SVector<f64, 2>, _qd: &SVector<f64, 2>| Ok(SVector::zeros());
/// let opts = DaeOptions {
///     dt: 1e-3,
///     log_every: 0.01,
///     baumgarte: Baumgarte { alpha: 20.0, beta: 20.0 },
///     ..DaeOptions::default()
/// };
/// let log = simulate_constrained::<2, 1, _>(&crank, &mut free, q0, SVector::zeros(), 0.5, &opts)?;
/// assert!(log.max_position_drift < 1e-6);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DaeOptions {
    /// Step (the controller's sample period: its input is held over each step): finite,
    /// positive and at most [`MAX_FIXED_STEP`] ([`SimError::InvalidStep`]).
    pub dt: f64,
    /// Log interval in seconds, as in the other simulators (was a step count): a row at every
    /// step that is the nearest to a multiple of `log_every` (every `round(log_every / dt)`
    /// steps); `0` logs every step. The first and last states are always logged. Finite and
    /// `≥ 0` ([`SimError::InvalidLogInterval`]).
    pub log_every: f64,
    pub baumgarte: Baumgarte,
    /// Project positions (Newton on the dependent coordinates) and velocities back onto the
    /// manifold every this many steps (`0`: never).
    pub project_every: usize,
    /// Step budget: a run of more than `max_steps` steps (`t_end / dt`) is refused up front
    /// ([`SimError::StepBudgetExceeded`]). Default [`DEFAULT_MAX_FIXED_STEPS`].
    pub max_steps: usize,
    /// Row limit of the log: a run that would log more rows is refused up front
    /// ([`SimError::LogTooLarge`]). Default [`DEFAULT_MAX_LOG_ROWS`].
    pub max_log_rows: usize,
}

impl Default for DaeOptions {
    fn default() -> Self {
        DaeOptions {
            dt: 1e-4,
            log_every: 1e-3,
            baumgarte: Baumgarte::default(),
            project_every: 0,
            max_steps: DEFAULT_MAX_FIXED_STEPS,
            max_log_rows: DEFAULT_MAX_LOG_ROWS,
        }
    }
}

/// The logged run: time, coordinates, rates, the input, the multipliers and the drift.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DaeLog<const N: usize, const K: usize> {
    pub t: Vec<f64>,
    pub q: Vec<SVector<f64, N>>,
    pub qd: Vec<SVector<f64, N>>,
    pub u: Vec<SVector<f64, N>>,
    pub lambda: Vec<SVector<f64, K>>,
    /// `max |Φ|` and `max |Φ_Q Q̇|` at each logged row.
    pub drift: Vec<(f64, f64)>,
    /// The largest `|Φ|` over every step (not only logged ones).
    pub max_position_drift: f64,
    pub max_velocity_drift: f64,
}

impl<const N: usize, const K: usize> DaeLog<N, K> {
    /// Column names of [`DaeLog::to_csv_string`]: `t`, `q1..qN`, `qd1..qdN`, `u1..uN`,
    /// `lambda1..lambdaK`, `phi_drift`, `velocity_drift`.
    #[must_use]
    pub fn names(&self) -> Vec<String> {
        let mut names = std::vec!["t".to_string()];
        for (prefix, n) in [("q", N), ("qd", N), ("u", N), ("lambda", K)] {
            names.extend((1..=n).map(|i| std::format!("{prefix}{i}")));
        }
        names.push("phi_drift".to_string());
        names.push("velocity_drift".to_string());
        names
    }

    /// The log as CSV, in the format of [`super::Log::to_csv_string`] (header row, then one
    /// row per sample in shortest round-trip form).
    #[must_use]
    pub fn to_csv_string(&self) -> String {
        let rows = (0..self.t.len()).map(|i| {
            let mut row = std::vec![self.t[i]];
            row.extend(self.q[i].iter());
            row.extend(self.qd[i].iter());
            row.extend(self.u[i].iter());
            row.extend(self.lambda[i].iter());
            row.push(self.drift[i].0);
            row.push(self.drift[i].1);
            row
        });
        super::log::csv(&self.names(), rows)
    }

    /// Writes [`DaeLog::to_csv_string`] to `path` atomically, as [`super::Log::write_csv`].
    ///
    /// # Errors
    /// Any I/O error; the temporary file is removed on failure.
    pub fn write_csv(&self, path: impl AsRef<std::path::Path>) -> std::io::Result<()> {
        super::log::write_atomically(path.as_ref(), self.to_csv_string().as_bytes())
    }

    fn with_capacity(rows: usize) -> Self {
        DaeLog {
            t: Vec::with_capacity(rows),
            q: Vec::with_capacity(rows),
            qd: Vec::with_capacity(rows),
            u: Vec::with_capacity(rows),
            lambda: Vec::with_capacity(rows),
            drift: Vec::with_capacity(rows),
            max_position_drift: 0.0,
            max_velocity_drift: 0.0,
        }
    }
}

/// A failure of the constrained dynamics at time `t` as a [`SimError`]: a bad inertia matrix and
/// a non-finite coordinate keep their own variants; a dead point, a failed projection or a
/// non-finite quantity of another shape (a multiplier row, a matrix entry) is
/// [`SimError::Constraint`] (with the location), an invalid step [`SimError::InvalidStep`].
fn at(t: f64, error: ControlError) -> SimError {
    match error {
        ControlError::NotPositiveDefinite(_) => SimError::NotPositiveDefinite { t },
        ControlError::NonFiniteValue {
            quantity,
            index: Index::Joint(index),
            value,
        } => SimError::NonFinite {
            t,
            quantity,
            index,
            value,
        },
        ControlError::InvalidStep { dt } => SimError::InvalidStep { dt },
        // A non-finite multiplier row or matrix entry keeps its location in the ControlError.
        ControlError::NonFiniteValue { .. }
        | ControlError::Singular { .. }
        | ControlError::InvalidDesign { .. }
        | ControlError::InvalidActuation { .. }
        | ControlError::InvalidTolerance { .. }
        | ControlError::NoConvergence { .. } => SimError::Constraint { t, error },
    }
}

/// Simulates `model` from `(q0, q̇0)` to `t_end` under `control(t, Q, Q̇) → U` plus the model's
/// own applied forces `Q_A`, with fixed RK4 steps of `dt` ([`rk4_step`]) held input, the last
/// step shortened to end at `t_end`.
///
/// # Errors
/// Before anything is integrated or allocated: [`SimError::InvalidStep`] unless
/// `0 < dt ≤ MAX_FIXED_STEP`, [`SimError::InvalidHorizon`] unless `t_end` is finite and `≥ 0`,
/// [`SimError::NonFinite`] at `t = 0` for a non-finite initial state,
/// [`SimError::StepBudgetExceeded`] if `t_end / dt` is above `max_steps` and
/// [`SimError::LogTooLarge`] if the log would have more than `max_log_rows` rows (the log
/// reserves at most [`RESERVE_ROWS`](super::RESERVE_ROWS) rows up front). Then the run stops at
/// the first error, with its time: [`SimError::Control`] (the control law),
/// [`SimError::NotPositiveDefinite`], [`SimError::NonFinite`] (a non-finite input or state) and
/// [`SimError::Constraint`] (a dead point, or a projection that does not converge).
pub fn simulate_constrained<const N: usize, const K: usize, M>(
    model: &M,
    control: &mut ControlLaw<'_, N>,
    q0: SVector<f64, N>,
    qd0: SVector<f64, N>,
    t_end: f64,
    opts: &DaeOptions,
) -> Result<DaeLog<N, K>, SimFailure<DaeLog<N, K>>>
where
    M: Dynamics<N> + CoriolisMatrix<N> + Constraints<N, K>,
{
    check_step(opts.dt)?;
    check_horizon(t_end)?;
    check_log_interval(opts.log_every)?;
    SimError::check_finite(0.0, "initial q", q0.as_slice())?;
    SimError::check_finite(0.0, "initial qd", qd0.as_slice())?;
    // ceil(t_end / dt) steps, minus one if rounding put the start of the last step at t_end
    // (every step then has a positive length).
    let mut needed = (t_end / opts.dt).ceil();
    if needed >= 1.0 && (needed - 1.0) * opts.dt >= t_end {
        needed -= 1.0;
    }
    check_budget(needed, opts.max_steps, opts.dt, t_end)?;
    // `needed ≤ max_steps` now, so it fits a `usize`.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let steps = needed as usize;
    // Steps per logged row; `log_every / dt` is at most `t_end / dt + 1` rows apart here.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let every = ((opts.log_every / opts.dt).round().min(needed + 1.0) as usize).max(1);
    #[allow(clippy::cast_precision_loss)]
    let rows = (needed / every as f64).floor() + 2.0;
    #[allow(clippy::cast_precision_loss)]
    let reserve = check_rows(rows, opts.max_log_rows, opts.dt * every as f64, t_end)?;
    let (mut q, mut qd) = (q0, qd0);
    let mut log = DaeLog::with_capacity(reserve);
    let result = (|| -> Result<(), SimError> {
        for i in 0..=steps {
            #[allow(clippy::cast_precision_loss)]
            let t = if i == steps {
                t_end
            } else {
                i as f64 * opts.dt
            };
            let u = control(t, &q, &qd).map_err(|error| SimError::Control { t, error })?;
            let force = u + model.applied_forces(&q, &qd);
            SimError::check_finite(t, "input U + Q_A", force.as_slice())?;
            let phi = model.constraint(&q).amax();
            let vel = (model.constraint_jacobian(&q) * qd).amax();
            log.max_position_drift = log.max_position_drift.max(phi);
            log.max_velocity_drift = log.max_velocity_drift.max(vel);
            if i % every == 0 || i == steps {
                let acc = forward_dynamics::<N, K, M>(model, &q, &qd, &force, opts.baumgarte)
                    .map_err(|e| at(t, e))?;
                log.t.push(t);
                log.q.push(q);
                log.qd.push(qd);
                log.u.push(u);
                log.lambda.push(acc.lambda);
                log.drift.push((phi, vel));
            }
            if i == steps {
                break;
            }
            // The last step ends at t_end; it is positive (see `needed`) and exceeds `dt` by at
            // most rounding, which the clamp keeps within the valid range.
            let dt = if i + 1 == steps {
                (t_end - t).min(MAX_FIXED_STEP)
            } else {
                opts.dt
            };
            (q, qd) = rk4_step::<N, K, M>(model, &q, &qd, &force, dt, opts.baumgarte)
                .map_err(|e| at(t, e))?;
            if opts.project_every > 0 && (i + 1) % opts.project_every == 0 {
                let t1 = t + dt;
                q = solve_dependent::<N, K, M>(model, &q, 1e-13, 20).map_err(|e| at(t1, e))?;
                qd = project_velocity::<N, K, M>(model, &q, &qd).map_err(|e| at(t1, e))?;
            }
        }
        Ok(())
    })();
    match result {
        Ok(()) => Ok(log),
        Err(error) => Err(SimFailure {
            error,
            log: std::boxed::Box::new(log),
        }),
    }
}
