//! Closed-loop simulation of a generated model under a [`Controller`] (needs `std`).
//!
//! In plain terms: try a controller on a simulated robot before the real one. The robot is a
//! [`Plant`]: a generated model, usually with other parameters than the controller's (a
//! payload, a heavier link), plus friction and disturbances the controller does not know.
//! [`simulate_rk4`] runs the loop as a digital controller would (one torque per sample,
//! held), logs time, `q`, `q̇`, `τ` and the controller's diagnostics into a [`Log`] (columns by
//! name, CSV), and on failure returns a [`SimFailure`] that says when and why and keeps the
//! log up to that point. Closed chains have their own simulator, [`dae::simulate_constrained`];
//! floating bases a passive one, [`floating::simulate_floating`].
//!
//! [`Controller`]: crate::control::Controller
//!
//! The closed loop is the ODE `q̈ = M(q)⁻¹ (u(t, q, q̇) + τ_dist − C q̇ − G − F − b ∘ q̇)` of a
//! [`Plant`] under a controller `u`. Two integrators are offered:
//!
//! * [`simulate_rk4`] / [`simulate_rk4_with`]: classical fixed-step RK4. The controller torque
//!   is either held over each step ([`TorqueUpdate::ZeroOrderHold`], the default: the
//!   controller is called once per step at the step's start, like a digital controller with
//!   sample time `dt`) or re-evaluated at every RK stage ([`TorqueUpdate::PerStage`]: the
//!   continuous-time closed loop, integrated to fourth order).
//! * [`simulate_rk45`]: adaptive Dormand–Prince 5(4) for the smooth (per-stage) closed loop.
//!
//! Integration does not allocate: states are fixed-size vectors on the stack and only the
//! [`Log`] grows. Its columns reserve at most [`RESERVE_ROWS`] rows up front and grow from
//! there, and the log never holds more than the options' `max_log_rows` rows
//! ([`SimError::LogTooLarge`]).
//!
//! Every simulator checks its arguments before it integrates or allocates anything: the step
//! ([`SimError::InvalidStep`], [`SimError::InvalidStepBounds`]), the end time
//! ([`SimError::InvalidHorizon`]), the log interval ([`SimError::InvalidLogInterval`]), the
//! tolerances ([`SimError::InvalidTolerance`]), and, where the count of steps or rows follows
//! from them, the step budget and the log size. A run therefore returns quickly with an error
//! value instead of aborting on an allocation or looping without end.
//!
//! The controller is called at every stage (per-stage modes) with `&mut self`; controllers that
//! keep internal state (integrators, filters) should use [`TorqueUpdate::ZeroOrderHold`], where
//! it is called exactly once per step, at the step's start, plus once at the final time for the
//! last log row.

pub mod contact;
pub mod dae;
pub mod floating;
mod integrate;
mod limits;
mod log;
mod plant;

pub use crate::constrained::MAX_FIXED_STEP;
pub use dae::DaeLog;
pub use integrate::{
    simulate_rk4, simulate_rk45, simulate_rk4_with, Channels, Rk45Options, Rk4Options, Sample,
    TorqueUpdate,
};
pub use limits::{DEFAULT_MAX_FIXED_STEPS, DEFAULT_MAX_LOG_ROWS, RESERVE_ROWS};
pub use log::{Log, SimStats};
pub use plant::Plant;

use crate::control::ControlError;
use crate::trajectory::Trajectory;
use core::fmt;
use std::vec::Vec;

/// Why a simulation stopped or refused to start.
///
/// Each variant means one thing. The run-time failures carry the simulation time at which they
/// happened; the `Invalid*` variants are argument checks made before anything is integrated or
/// allocated, and carry the offending value; [`SimError::StepBudgetExceeded`] and
/// [`SimError::LogTooLarge`] are limits the caller can raise (in the options of the call).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SimError {
    /// The Cholesky factorization of the plant's `M(q)` failed: the inertia matrix is not
    /// positive definite at this state (bad parameters). A NaN or infinite `M` is
    /// [`SimError::NonFinite`] instead.
    NotPositiveDefinite {
        /// Simulation time.
        t: f64,
    },
    /// A NaN or infinity appeared in the inertia matrix, a torque, an acceleration or the state
    /// (at `t = 0`: the initial state is not finite): `quantity` says which (`"q"`, `"qd"`,
    /// `"qdd"`, `"controller torque"`, `"M"`, …), `index` the joint (0-based; for `"M"` the
    /// column-major entry) and `value` the value.
    NonFinite {
        /// Simulation time.
        t: f64,
        /// What was not finite.
        quantity: &'static str,
        /// Joint index (0-based).
        index: usize,
        /// The value.
        value: f64,
    },
    /// The controller returned an error.
    Control {
        /// Simulation time.
        t: f64,
        /// The controller's error.
        error: ControlError,
    },
    /// The constrained dynamics or the projection onto the constraint manifold failed
    /// ([`dae::simulate_constrained`]): `error` is [`ControlError::Singular`] at a dead point of
    /// the linkage (with the matrix and its failed pivot), [`ControlError::NoConvergence`] when
    /// the position projection does not converge, or [`ControlError::NonFiniteValue`] for a
    /// non-finite multiplier row or matrix entry (a non-finite coordinate is
    /// [`SimError::NonFinite`]).
    Constraint {
        /// Simulation time.
        t: f64,
        /// What failed.
        error: ControlError,
    },
    /// The adaptive step size fell below the minimum step: `max(h_min, 10 ε |t|)` (the relative
    /// floor keeps `t` advancing even with `h_min = 0`).
    StepSizeUnderflow {
        /// Simulation time.
        t: f64,
        /// The rejected step size.
        h: f64,
    },
    /// The step budget (`max_steps` of the options: accepted plus rejected steps) ran out at
    /// time `t`, before `t_end`. A fixed-step run whose `t_end / dt` is above the budget is
    /// refused up front, with `t` the time the budget would have reached.
    StepBudgetExceeded {
        /// Simulation time reached (or, refused up front, that would be reached).
        t: f64,
        /// The budget.
        steps: usize,
    },
    /// The log would grow past `max_rows` rows (`max_log_rows` of the options) at about time
    /// `t`. Refused up front when the number of rows is known from `t_end` and the log
    /// interval; otherwise returned when the row limit is reached. Raise `max_log_rows` or
    /// log less often (a larger `log_every`).
    LogTooLarge {
        /// Simulation time at which the limit is (or would be) reached.
        t: f64,
        /// The limit.
        max_rows: usize,
    },
    /// A fixed step `dt` that is not finite, not positive or above [`MAX_FIXED_STEP`].
    InvalidStep {
        /// The step.
        dt: f64,
    },
    /// Adaptive step bounds that are not `0 ≤ h_min ≤ h_max`, `h_max > 0` (`+∞` allowed) and a
    /// finite `h_init ≥ 0`; NaN anywhere.
    InvalidStepBounds {
        /// Minimum step.
        h_min: f64,
        /// First step (0: automatic).
        h_init: f64,
        /// Maximum step.
        h_max: f64,
    },
    /// An end time that is not finite and non-negative.
    InvalidHorizon {
        /// The end time.
        t_end: f64,
    },
    /// A log interval that is not finite and non-negative.
    InvalidLogInterval {
        /// The interval.
        log_every: f64,
    },
    /// Error tolerances that are negative, NaN or infinite, or both zero.
    InvalidTolerance {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::NotPositiveDefinite { t } => {
                write!(
                    f,
                    "t = {t}: the plant's inertia matrix is not positive definite"
                )
            }
            SimError::NonFinite {
                t,
                quantity,
                index,
                value,
            } => write!(
                f,
                "t = {t}: non-finite {quantity}; joint {index} (0-based), value {value:e}"
            ),
            SimError::Control { t, error } => write!(f, "t = {t}: controller failed: {error}"),
            SimError::Constraint { t, error } => {
                write!(f, "t = {t}: constrained dynamics failed: {error}")
            }
            SimError::StepSizeUnderflow { t, h } => {
                write!(f, "t = {t}: step size {h:e} is below the minimum step")
            }
            SimError::StepBudgetExceeded { t, steps } => write!(
                f,
                "t = {t}: the step budget of {steps} steps is exhausted before t_end \
                 (raise max_steps in the options, or use a larger step)"
            ),
            SimError::LogTooLarge { t, max_rows } => write!(
                f,
                "t = {t}: the log would exceed {max_rows} rows \
                 (raise max_log_rows in the options, or log less often)"
            ),
            SimError::InvalidStep { dt } => write!(
                f,
                "invalid step dt = {dt:e}: it must be finite, positive and at most \
                 {MAX_FIXED_STEP} s"
            ),
            SimError::InvalidStepBounds {
                h_min,
                h_init,
                h_max,
            } => write!(
                f,
                "invalid step bounds h_min = {h_min:e}, h_init = {h_init:e}, h_max = {h_max:e}: \
                 need 0 <= h_min <= h_max, h_max > 0 and a finite h_init >= 0"
            ),
            SimError::InvalidHorizon { t_end } => {
                write!(
                    f,
                    "invalid end time t_end = {t_end}: it must be finite and >= 0"
                )
            }
            SimError::InvalidLogInterval { log_every } => write!(
                f,
                "invalid log interval log_every = {log_every}: it must be finite and >= 0 \
                 (0 logs every step)"
            ),
            SimError::InvalidTolerance { rtol, atol } => write!(
                f,
                "invalid tolerances rtol = {rtol:e}, atol = {atol:e}: they must be finite, \
                 >= 0 and not both zero"
            ),
        }
    }
}

impl core::error::Error for SimError {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            SimError::Control { error, .. } | SimError::Constraint { error, .. } => Some(error),
            _ => None,
        }
    }
}

/// A simulation that stopped: why ([`SimFailure::error`], with the time) and everything logged
/// up to the failure ([`SimFailure::log`]; empty when an argument check refused the run).
///
/// It dereferences to the [`SimError`] and converts into it, so `?` in a function returning
/// `SimError` (or `Box<dyn Error>`) keeps working; `failure.log` is the partial log.
///
/// # Example
/// ```
/// use iqv_models::planar2::Planar2;
/// use iqv_runtime::control::gains::Design;
/// use iqv_runtime::control::joint::{JointController, Law};
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::sim::{simulate_rk4, Plant, SimError};
/// use iqv_runtime::trajectory::SetPoint;
/// let arm = Planar2::default();
/// let goal = SVector::from([0.4, 0.2]);
/// let mut ctl = JointController::from_design(&arm, SetPoint::new(goal), Law::Nqv, &goal, &Design::new(20.0, 1.0), None)?;
/// // A disturbance that turns into NaN after 0.1 s makes the run fail there.
/// let broken = |t: f64| if t > 0.1 { SVector::repeat(f64::NAN) } else { SVector::zeros() };
/// let plant = Plant::new(&arm).with_disturbance(&broken);
/// match simulate_rk4(&plant, &mut ctl, SVector::zeros(), SVector::zeros(), 1.0, 1e-3, 0.01) {
///     Ok(_) => unreachable!(),
///     Err(failure) => {
///         assert!(matches!(failure.error, SimError::NonFinite { .. }));
///         assert!(failure.time().unwrap() > 0.1);
///         assert!(failure.log.len() >= 10); // what was logged before the failure is kept
///     }
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct SimFailure<L = Log> {
    /// Why the run stopped.
    pub error: SimError,
    /// The rows logged before the failure.
    pub log: std::boxed::Box<L>,
}

impl<L> SimFailure<L> {
    /// The error without the log.
    #[must_use]
    pub fn into_error(self) -> SimError {
        self.error
    }
}

impl<L> core::ops::Deref for SimFailure<L> {
    type Target = SimError;
    fn deref(&self) -> &SimError {
        &self.error
    }
}

impl<L: Default> From<SimError> for SimFailure<L> {
    /// A failure before anything was logged (an argument check).
    fn from(error: SimError) -> Self {
        SimFailure {
            error,
            log: std::boxed::Box::default(),
        }
    }
}

impl<L> From<SimFailure<L>> for SimError {
    fn from(f: SimFailure<L>) -> Self {
        f.error
    }
}

impl<L> fmt::Display for SimFailure<L> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.error.fmt(f)?;
        if self.error.time().is_some() {
            write!(f, " (the log up to the failure is kept in the error)")?;
        }
        Ok(())
    }
}

impl<L: fmt::Debug> core::error::Error for SimFailure<L> {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        Some(&self.error)
    }
}

impl SimError {
    /// [`SimError::NonFinite`] at the first entry of `v` that is not finite, or `None`.
    pub(crate) fn non_finite_in(t: f64, quantity: &'static str, v: &[f64]) -> Option<SimError> {
        let index = v.iter().position(|x| !x.is_finite())?;
        Some(SimError::NonFinite {
            t,
            quantity,
            index,
            value: v[index],
        })
    }

    /// `Ok` unless `v` has a non-finite entry ([`SimError::NonFinite`] at the first).
    pub(crate) fn check_finite(t: f64, quantity: &'static str, v: &[f64]) -> Result<(), SimError> {
        match Self::non_finite_in(t, quantity, v) {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// The simulation time at which the error occurred (`None` for an invalid argument).
    #[must_use]
    pub fn time(&self) -> Option<f64> {
        match *self {
            SimError::NotPositiveDefinite { t }
            | SimError::NonFinite { t, .. }
            | SimError::Control { t, .. }
            | SimError::Constraint { t, .. }
            | SimError::StepSizeUnderflow { t, .. }
            | SimError::StepBudgetExceeded { t, .. }
            | SimError::LogTooLarge { t, .. } => Some(t),
            SimError::InvalidStep { .. }
            | SimError::InvalidStepBounds { .. }
            | SimError::InvalidHorizon { .. }
            | SimError::InvalidLogInterval { .. }
            | SimError::InvalidTolerance { .. } => None,
        }
    }
}

/// The first time after which `err_norm` stays below `threshold` until the end of the record:
/// `t[i]` for the smallest `i` with `err_norm[j] < threshold` for all `j ≥ i`. `None` if the
/// last sample is not below the threshold (or the record is empty). NaN counts as not below.
/// Slices of different lengths are truncated to the shorter.
#[must_use]
pub fn convergence_time(t: &[f64], err_norm: &[f64], threshold: f64) -> Option<f64> {
    let n = t.len().min(err_norm.len());
    let (t, e) = (&t[..n], &err_norm[..n]);
    match e.iter().rposition(|&x| x >= threshold || x.is_nan()) {
        None => t.first().copied(),
        Some(i) if i + 1 < n => Some(t[i + 1]),
        Some(_) => None,
    }
}

/// `‖q_d(t) − q(t)‖` at every row of `log` (`N` must be the simulation's DOF; empty if not).
#[must_use]
pub fn tracking_error_norm<const N: usize>(log: &Log, reference: &impl Trajectory<N>) -> Vec<f64> {
    (0..log.len())
        .map_while(|i| {
            let q = log.q::<N>(i)?;
            Some((reference.sample(log.t()[i]).q - q).norm())
        })
        .collect()
}
