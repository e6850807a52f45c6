//! Controllers: state-feedback laws `τ = u(t, q, q̇)` built on generated model quantities.
//!
//! Which one to use:
//!
//! * [`joint::JointController`]: track a joint trajectory on an open-chain arm. Every law is a
//!   model-based feedforward (the torque the model needs for the reference motion) plus
//!   feedback on the sliding variable `s = ė + Λe`. The classical law (Slotine–Li) damps `s`
//!   joint by joint; the inertial quasi-velocity laws (GVC, NQV, NGVC, after Herman) damp it in
//!   coordinates in which the inertia is diagonal or unit, so one gain value means the same
//!   closed-loop rate on the heavy shoulder and the light wrist.
//! * [`operational::TaskController`]: the same laws on a task coordinate `x = f(q)` (a tool
//!   position or pose) through a damped pseudo-inverse of the task Jacobian.
//! * [`fung::FungController`]: closed-chain mechanisms (slider-crank, four-bar, …): tracks the
//!   independent coordinates and, with enough actuators, regulates the internal constraint
//!   force.
//! * [`adaptive::AdaptiveController`]: joint tracking that learns the inertial parameters
//!   (an unknown payload) on the way, from the generated regressor.
//! * For a model that is only roughly known, the observer-based tasks of [`crate::smc`]
//!   estimate everything except the nominal inertia.
//!
//! Gains for any of the joint-space and task-space laws follow from a bandwidth, a damping
//! ratio and a disturbance bound: [`gains`]. Every controller implements [`Controller`], which
//! the simulators of [`crate::sim`] close the loop with; failures are [`ControlError`] values
//! that say which quantity and joint went wrong.

pub mod adaptive;
pub(crate) mod check;
pub mod fung;
pub mod gains;
pub mod joint;
pub mod operational;
pub mod step;

use crate::real::Real;
use core::fmt;
use nalgebra::SVector;

/// Which entry of a quantity a [`ControlError`] is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Index {
    /// A scalar (a time, a gain), or the quantity as a whole.
    Scalar,
    /// A joint (or coordinate) index, counted from 0.
    Joint(usize),
    /// A row of a task-space or constraint-space vector (a task coordinate, a multiplier),
    /// counted from 0.
    Row(usize),
    /// The entry `(row, column)` of a matrix, counted from 0.
    Entry(usize, usize),
    /// The pivot of a factorization (`LDLᵀ`, Cholesky, LU), counted from 0.
    Pivot(usize),
}

impl fmt::Display for Index {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Index::Scalar => write!(f, "the value"),
            Index::Joint(i) => write!(f, "joint {i}"),
            Index::Row(i) => write!(f, "row {i}"),
            Index::Entry(r, c) => write!(f, "entry ({r}, {c})"),
            Index::Pivot(i) => write!(f, "pivot {i}"),
        }
    }
}

/// Why a controller (or a factorization it needs) could not produce a torque.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ControlError {
    /// A pivot of a triangular factorization of `M(q)` was not positive: `M` is not positive
    /// definite at this state (bad parameters, or a state outside the model's validity).
    NotPositiveDefinite(crate::factor::NotPositiveDefinite),
    /// A matrix that must be inverted is singular (a rank-deficient task Jacobian with zero
    /// damping, a dead point of a linkage): `quantity` names the matrix (`"J M⁻¹ Jᵀ"`,
    /// `"Φ_p (dead point)"`, …), `index` the failed pivot (or [`Index::Scalar`] for a
    /// determinant or a configuration without a solution) and `value` the pivot (determinant).
    Singular {
        /// What is singular.
        quantity: &'static str,
        /// Where: usually [`Index::Pivot`].
        index: Index,
        /// The pivot or determinant that failed the test (NaN where there is none).
        value: f64,
    },
    /// An input, a gain, a term of a law or a quantity inside a numeric kernel (a projection,
    /// an observer, the constrained dynamics) was NaN or infinite: `quantity` names it (`"q"`,
    /// `"observer estimate"`, `"torque: feedforward M q̈_r + C q̇_r + G + F"`, …), `index` the
    /// entry and `value` the offending value.
    NonFiniteValue {
        /// What was not finite.
        quantity: &'static str,
        /// Which entry.
        index: Index,
        /// The value (NaN or ±∞).
        value: f64,
    },
    /// A [`gains::Design`] with a bandwidth or damping ratio that is not finite and positive.
    InvalidDesign {
        /// ω [rad/s].
        bandwidth: f64,
        /// ζ.
        damping: f64,
    },
    /// The model's `actuated:` coordinates cannot drive its independent motion with this law
    /// (the force/motion law needs all coordinates or as many actuated coordinates as
    /// independent ones, with `Lᵀ B` invertible).
    InvalidActuation {
        /// Number of actuated coordinates.
        actuated: usize,
        /// Number of independent coordinates.
        independent: usize,
    },
    /// A sample time or integration step that is out of range: negative, NaN, infinite, or
    /// zero or above [`MAX_FIXED_STEP`](crate::constrained::MAX_FIXED_STEP) where the function
    /// says so. Never reported as any other variant.
    InvalidStep {
        /// The step.
        dt: f64,
    },
    /// A convergence tolerance that is NaN, infinite or negative.
    InvalidTolerance {
        /// The tolerance.
        tol: f64,
    },
    /// An iteration did not reach its tolerance within its iteration budget (the residual is
    /// what was left; a budget of 0 iterations fails unless the start already meets it).
    NoConvergence {
        /// The last residual (`max |Φ|` for [`crate::constrained::solve_dependent`]).
        residual: f64,
        /// The iteration budget.
        iterations: usize,
    },
}

impl fmt::Display for ControlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ControlError::NotPositiveDefinite(e) => e.fmt(f),
            // No pivot value (NaN): where only.
            ControlError::Singular {
                quantity,
                index: Index::Scalar,
                value,
            } if value.is_nan() => write!(f, "singular {quantity}"),
            ControlError::Singular {
                quantity,
                index,
                value,
            } if value.is_nan() => write!(f, "singular {quantity} at {index}"),
            ControlError::Singular {
                quantity,
                index: Index::Scalar,
                value,
            } => write!(f, "singular {quantity} = {value:e}"),
            ControlError::Singular {
                quantity,
                index,
                value,
            } => write!(f, "singular {quantity}: {index} is {value:e}"),
            ControlError::NonFiniteValue {
                quantity,
                index: Index::Scalar,
                value,
            } => write!(f, "non-finite {quantity} ({value})"),
            ControlError::NonFiniteValue {
                quantity,
                index,
                value,
            } => write!(f, "non-finite {quantity} at {index} ({value})"),
            ControlError::InvalidDesign { bandwidth, damping } => write!(
                f,
                "invalid gain design: bandwidth {bandwidth} rad/s and damping ratio {damping} \
                 must be finite and positive"
            ),
            ControlError::InvalidActuation {
                actuated,
                independent,
            } => write!(
                f,
                "{actuated} actuated coordinates cannot drive {independent} independent ones \
                 (declare all coordinates or as many as are independent in `actuated:`)"
            ),
            ControlError::InvalidStep { dt } => write!(
                f,
                "invalid step or sample time dt = {dt:e}: it must be finite and in range"
            ),
            ControlError::InvalidTolerance { tol } => {
                write!(f, "invalid tolerance {tol:e}: it must be finite and >= 0")
            }
            ControlError::NoConvergence {
                residual,
                iterations,
            } => write!(
                f,
                "no convergence in {iterations} iterations (residual {residual:e})"
            ),
        }
    }
}

impl core::error::Error for ControlError {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            ControlError::NotPositiveDefinite(e) => Some(e),
            _ => None,
        }
    }
}

/// A state-feedback control law.
///
/// The interface is `f64` whatever the scalar a controller computes in: a controller generic
/// over [`Real`] (`JointController<'_, N, M, T, f32>` on an `f32` model) rounds `q`, `q̇` to its
/// scalar on the way in and widens the torque on the way out, so the simulators of
/// [`crate::sim`] close the loop on an `f64` plant either way.
pub trait Controller<const N: usize> {
    /// The torque at time `t` and state `(q, q̇)`.
    fn torque(
        &mut self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, ControlError>;

    /// Quantities of the last [`Controller::torque`] call worth logging, as `(name, value)`
    /// pairs in a fixed order (e.g. `("s1", …)`, `("N2", …)`). The default logs nothing.
    fn diagnostics(&self, sink: &mut dyn FnMut(&str, f64)) {
        let _ = sink;
    }
}

impl From<crate::factor::NotPositiveDefinite> for ControlError {
    fn from(e: crate::factor::NotPositiveDefinite) -> Self {
        ControlError::NotPositiveDefinite(e)
    }
}

/// A small fixed buffer for diagnostic channel names (`"Phi12"`), so logging does not allocate.
#[derive(Default)]
pub(crate) struct ArrayString {
    buf: [u8; 16],
}

impl ArrayString {
    pub(crate) fn set(&mut self, a: &str, b: &str) -> &str {
        self.set2(a, b, "")
    }

    pub(crate) fn set2(&mut self, a: &str, b: &str, c: &str) -> &str {
        let mut n = 0;
        for part in [a, b, c] {
            for &byte in part.as_bytes() {
                if n < self.buf.len() {
                    self.buf[n] = byte;
                    n += 1;
                }
            }
        }
        core::str::from_utf8(&self.buf[..n]).unwrap_or("?")
    }
}

/// Logs `prefix1 … prefixK` for the entries of `v` (up to twelve), widened to `f64`.
pub(crate) fn log_vector<const K: usize, S: Real>(
    sink: &mut dyn FnMut(&str, f64),
    prefix: &str,
    v: &SVector<S, K>,
) {
    let mut name = ArrayString::default();
    for i in 0..K.min(DIGITS.len()) {
        sink(name.set(prefix, DIGITS[i]), v[i].wide());
    }
}

/// Logs the triangle of a factor that can be non-zero (`Phi11`, `Phi12`, …): the lower one for
/// `Φ_Q` (elimination from the tip), the upper one otherwise, so the columns never change.
pub(crate) fn log_factor<const N: usize, S: Real>(
    sink: &mut dyn FnMut(&str, f64),
    factor: &nalgebra::SMatrix<S, N, N>,
    lower: bool,
) {
    let mut name = ArrayString::default();
    for i in 0..N.min(DIGITS.len()) {
        for j in 0..N.min(DIGITS.len()) {
            if (lower && i >= j) || (!lower && i <= j) {
                sink(
                    name.set2("Phi", DIGITS[i], DIGITS[j]),
                    factor[(i, j)].wide(),
                );
            }
        }
    }
}

/// Channel-name suffixes for joint and coordinate indices.
pub(crate) const DIGITS: [&str; 12] = [
    "1", "2", "3", "4", "5", "6", "7", "8", "9", "10", "11", "12",
];
