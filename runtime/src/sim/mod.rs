//! Closed-loop simulation of a generated model under a [`Controller`] (needs `std`).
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
//! [`Log`] grows (its columns are reserved up front when the number of samples is known).
//!
//! The controller is called at every stage (per-stage modes) with `&mut self`; controllers that
//! keep internal state (integrators, filters) should use [`TorqueUpdate::ZeroOrderHold`], where
//! it is called exactly once per step, at the step's start, plus once at the final time for the
//! last log row.

pub mod contact;
pub mod dae;
mod integrate;
mod log;
mod plant;

pub use integrate::{
    simulate_rk4, simulate_rk45, simulate_rk4_with, Channels, Rk45Options, Rk4Options, Sample,
    TorqueUpdate,
};
pub use log::{Log, SimStats};
pub use plant::Plant;

use crate::control::ControlError;
use crate::trajectory::Trajectory;
use core::fmt;
use std::vec::Vec;

/// Why a simulation stopped. Every variant carries the simulation time at which it happened.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SimError {
    /// The Cholesky factorization of the plant's `M(q)` failed: the inertia matrix is not
    /// positive definite at this state (bad parameters).
    NotPositiveDefinite {
        /// Simulation time.
        t: f64,
    },
    /// A NaN or infinity appeared in the inertia matrix, a torque, an acceleration or the state.
    NonFinite {
        /// Simulation time.
        t: f64,
    },
    /// The controller returned an error.
    Control {
        /// Simulation time.
        t: f64,
        /// The controller's error.
        error: ControlError,
    },
    /// The adaptive step size fell below the minimum step.
    StepSizeUnderflow {
        /// Simulation time.
        t: f64,
        /// The rejected step size.
        h: f64,
    },
    /// The adaptive integrator hit its step limit (accepted plus rejected steps).
    TooManySteps {
        /// Simulation time reached.
        t: f64,
        /// Steps taken.
        steps: usize,
    },
    /// An argument is out of range (non-positive step, non-finite end time, ...).
    InvalidArgument(&'static str),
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
            SimError::NonFinite { t } => write!(f, "t = {t}: a NaN or infinite value occurred"),
            SimError::Control { t, error } => write!(f, "t = {t}: controller failed: {error}"),
            SimError::StepSizeUnderflow { t, h } => {
                write!(f, "t = {t}: step size {h:e} is below the minimum step")
            }
            SimError::TooManySteps { t, steps } => {
                write!(f, "t = {t}: step limit of {steps} steps reached")
            }
            SimError::InvalidArgument(what) => write!(f, "invalid argument: {what}"),
        }
    }
}

impl std::error::Error for SimError {}

impl SimError {
    /// The simulation time at which the error occurred (`None` for an invalid argument).
    #[must_use]
    pub fn time(&self) -> Option<f64> {
        match *self {
            SimError::NotPositiveDefinite { t }
            | SimError::NonFinite { t }
            | SimError::Control { t, .. }
            | SimError::StepSizeUnderflow { t, .. }
            | SimError::TooManySteps { t, .. } => Some(t),
            SimError::InvalidArgument(_) => None,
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
