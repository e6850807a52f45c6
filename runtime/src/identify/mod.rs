//! Identification of the base parameters from logged motion: `τ = Y_b(q, q̇, q̈) π_b`, linear in
//! `π_b`, so least squares over many samples estimates them.
//!
//! What each routine is for:
//! - [`NormalEquations`]: accumulates `Σ Y_bᵀ W Y_b` and `Σ Y_bᵀ W τ` one sample at a time,
//!   without allocation (`no_std`, on a controller board or streaming a long log), and solves
//!   them with the condition number of the stacked regressor and each parameter's standard
//!   deviation. Resolves conditions up to ~1e7 ([`NORMAL_RANK_TOL`]).
//! - [`identify_stacked`] (`std`): the same fit through an SVD of the stacked regressor (to
//!   ~1e12), with optional per-joint weights estimated from the residuals (two-step weighted
//!   least squares, as in Gautier & Khalil's method).
//! - [`SavitzkyGolay`]: `q̇`, `q̈` from sampled `q` by a zero-phase polynomial filter.
//! - The excitation trajectory to log along, and its optimisation for the condition number,
//!   are in [`crate::excitation`].
//!
//! The model: `Y_b(q, q̇, q̇, q̈) π_b = M q̈ + C q̇ + G + F(q̇)` ([`crate::BaseRegressor`] with
//! `q̇_r = q̇`, `q̈_r = q̈`). Noise on `τ` averages out (unbiased, deviation ∝ `1/√rows`); noise
//! in `q̈` enters the regressor and biases the fit (errors-in-variables), so filter it.
//! Quality: the condition number of the stacked (weighted) regressor says how much the noise
//! is amplified; a parameter whose relative deviation `std_dev_i / |π̂_i|` is large (Gautier's
//! rule of thumb: > 10 %) is poorly excited by the trajectory, or has little effect on `τ`.

mod eigen;
mod filter;
mod normal;
#[cfg(feature = "std")]
mod stacked;

pub(crate) use eigen::symmetric_eigen;
pub use filter::{SavitzkyGolay, MAX_DEGREE};
pub use normal::{Estimate, NormalEquations, NORMAL_RANK_TOL};
#[cfg(feature = "std")]
pub use stacked::{identify_stacked, StackedEstimate, Weighting, STACKED_RANK_TOL};

use core::fmt;

/// Why an identification could not be made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IdentifyError {
    /// Sample `sample` (0-based) has a NaN or infinite position, velocity, acceleration, torque
    /// or regressor entry.
    NonFinite { sample: usize },
    /// The sample slices differ in length (`expected` is the length of `q`).
    LengthMismatch { expected: usize, found: usize },
    /// Fewer rows (samples × N) than base parameters.
    TooFewSamples { rows: usize, parameters: usize },
    /// The stacked regressor has rank `rank < parameters`: some parameter combination is not
    /// excited by the samples (or not identifiable at all). `condition` may be infinite.
    RankDeficient {
        rank: usize,
        parameters: usize,
        condition: f64,
    },
    /// A joint weight that is not finite and positive.
    InvalidWeight { joint: usize },
    /// A filter window or degree out of range, or a sample spacing that is not positive.
    InvalidFilter,
}

impl fmt::Display for IdentifyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            IdentifyError::NonFinite { sample } => {
                write!(f, "sample {sample} has a NaN or infinite value")
            }
            IdentifyError::LengthMismatch { expected, found } => write!(
                f,
                "sample slices of different lengths: {expected} positions, {found} of another"
            ),
            IdentifyError::TooFewSamples { rows, parameters } => write!(
                f,
                "{rows} regressor rows cannot determine {parameters} parameters"
            ),
            IdentifyError::RankDeficient {
                rank,
                parameters,
                condition,
            } => write!(
                f,
                "the stacked regressor has rank {rank} < {parameters} (condition {condition:e}): \
                 the trajectory does not excite every base parameter"
            ),
            IdentifyError::InvalidWeight { joint } => {
                write!(f, "the weight of joint {joint} is not finite and positive")
            }
            IdentifyError::InvalidFilter => write!(
                f,
                "invalid filter: need 2 <= degree <= 6 < window and a positive sample spacing"
            ),
        }
    }
}

impl core::error::Error for IdentifyError {}
