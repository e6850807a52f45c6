//! Observer-based sliding-mode control after Šabanović & Uzunović (2022).
//!
//! # In plain terms
//!
//! These controllers need almost no model: only the nominal inertia `A_n(q)` (and a task
//! Jacobian for task-space work). Everything else the robot does that the controller does not
//! model — gravity, Coriolis forces, friction, a payload, contact forces, the reference's own
//! acceleration — is lumped into one unknown "equivalent control" per task coordinate, which
//! a first-order observer estimates from the torque applied and the motion it produced. The
//! control then cancels the estimate and pushes the task's sliding variable `σ` (an error
//! velocity plus `C` times the error) to zero. Good for robots whose dynamics are poorly
//! known, for contact and force tasks, and for master–slave teleoperation.
//!
//! The gains that matter, for every task:
//! * `C` (the manifold slope, 1/s): once `σ = 0`, the task error decays as `e^{−Ct}`;
//! * `l` (the [`Observer`] bandwidth, rad/s): how fast the disturbance estimate follows. Keep
//!   `l·T ≪ 1` for the sample time `T` (e.g. `l·T = 0.1`) and `l` several times `ρ`;
//! * `ρ` (the [`SlidingLaw`]'s convergence rate, 1/s): how fast `σ` is pushed to zero.
//!
//! A joint-space tracking task, ready for [`crate::sim`]:
//!
//! ```
//! use iqv_models::planar2::Planar2;
//! use iqv_runtime::control::Controller;
//! use iqv_runtime::nalgebra::SVector;
//! use iqv_runtime::smc::{
//!     ConfigurationController, ConfigurationTask, Convergence, Discretization, Observer,
//!     SlidingLaw,
//! };
//! use iqv_runtime::trajectory::SetPoint;
//!
//! let arm = Planar2::default();
//! let observer = Observer::new(SVector::repeat(200.0), Discretization::ZeroOrderHold)?;
//! let law = SlidingLaw::new(Convergence::Linear { rho: 25.0 })?;
//! let task = ConfigurationTask::new(SVector::repeat(10.0), law, observer)?;
//! let mut ctl = ConfigurationController::new(&arm, SetPoint::new(SVector::from([0.5, 0.2])), task);
//! let tau = ctl.torque(0.0, &SVector::zeros(), &SVector::zeros())?;
//! assert!(tau.iter().all(|t| t.is_finite()));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # The framework
//!
//! Equation numbers are the paper's; the cleaned equations are those of the project's
//! reference notes (§8, §9).
//!
//! Every task is written in the unified form (14), (18): a sliding variable `σ ∈ ℝᵐ` with
//! ```text
//! σ̇ = Ω (f − f_eq),        Ω ∈ {A_n⁻¹, M_φ⁻¹, M_n⁻¹}      (nominal task inverse inertia)
//! ```
//! where the equivalent control `f_eq` lumps everything the controller does not model (Coriolis,
//! gravity, friction, inertia mismatch, the reference). The observer (6) estimates `f_eq` from
//! `(f, σ)` and the nominal `Ω` alone, and the control (20) is `f = f̂_eq − ρ Ω⁻¹ Ψ(σ)`, so the
//! only model quantity a task needs is `A_n(q)` plus its Jacobian (`J` or `Φ_q`).
//!
//! * [`observer`]: the equivalent-control observer (6) — explicit-step, ZOH-exact and
//!   filtered-difference discretizations behind one API.
//! * [`law`]: the control (20) with the convergence terms of the paper and actuator limits.
//! * [`projector`]: `Ω = Φ A_n⁻¹ Φᵀ`, `M_φ = Ω⁻¹`, `Φ^# = A_n⁻¹ Φᵀ M_φ`, `Γ = I − Φ^# Φ` (23), (25).
//! * [`factored`]: the same projection from the generated `L N Lᵀ` of `A_n` (no `A_n⁻¹`;
//!   1.06–1.23× faster than [`projector::project`] in `tests/benches/task_inertia.rs`).
//! * [`configuration`]: the configuration-space task (21).
//! * [`projected`]: constraint (22)–(23) and operational (24)–(25) tasks with a secondary
//!   torque in the inertia-weighted null space; [`constraint`]: task constraints `φ(q) = 0`.
//! * [`force`]: the force task (26)–(27) on contact directions `Φ_x`; [`hybrid`]: hybrid
//!   position/force control (28)–(31) with row selections; [`motion_force`]: the combined
//!   motion/force manifold `σ_xλ` (32) with force limits.
//! * [`dob`]: the disturbance-observer alternative (the observer on the task velocity,
//!   the reference acceleration fed forward), for comparison with the equivalent-control one.
//! * [`posture`]: the null-space posture torque `τ₀`; [`controllers`]: [`Controller`] adapters
//!   holding a generated model and a reference, for the closed loops of [`crate::sim`];
//!   [`step`]: the fixed-rate steps they run (measured state and reference sample in, torque
//!   out, no time, all or nothing), for an interrupt handler (issue 15).
//!
//! Nothing here allocates or panics on bad numbers: a singular matrix is
//! [`ControlError::Singular`] with the matrix and the failed pivot, an indefinite `A_n`
//! [`ControlError::NotPositiveDefinite`] and a NaN or infinity
//! [`ControlError::NonFiniteValue`] with the quantity, its entry and the value (the checks of
//! `control::check`). Gains are validated once, at construction
//! ([`InvalidGain`]).
//!
//! [`Controller`]: crate::control::Controller
//! [`ControlError::Singular`]: crate::control::ControlError::Singular
//! [`ControlError::NotPositiveDefinite`]: crate::control::ControlError::NotPositiveDefinite
//! [`ControlError::NonFiniteValue`]: crate::control::ControlError::NonFiniteValue

pub mod bilateral;
pub mod configuration;
pub mod constraint;
pub mod controllers;
pub mod dob;
pub mod factored;
pub mod force;
pub mod hybrid;
pub mod law;
pub mod motion_force;
pub mod observer;
pub mod posture;
pub mod projected;
pub mod projector;
pub mod reproduction;
pub mod step;

/// A small deterministic generator for the unit tests (the runtime has no test dependencies).
#[cfg(test)]
pub(crate) mod test_rng {
    use nalgebra::SMatrix;

    pub(crate) struct Lcg(pub(crate) u64);

    impl Lcg {
        pub(crate) fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        }
        pub(crate) fn matrix<const R: usize, const C: usize>(&mut self) -> SMatrix<f64, R, C> {
            SMatrix::from_fn(|_, _| self.next())
        }
        pub(crate) fn spd<const N: usize>(&mut self) -> SMatrix<f64, N, N> {
            let b = self.matrix::<N, N>();
            b * b.transpose() + SMatrix::identity() * 0.1
        }
    }
}

pub use bilateral::{BilateralManifold, BilateralTask, Motion, SpringDamper};
pub use configuration::ConfigurationTask;
pub use constraint::{AffineTaskConstraint, TaskConstraint};
pub use controllers::{ConfigurationController, ConstraintController, OperationalController};
pub use dob::DobTask;
pub use force::ForceTask;
pub use hybrid::HybridTask;
pub use law::{Convergence, Limits, SlidingLaw};
pub use motion_force::MotionForceTask;
pub use observer::{Discretization, Observer};
pub use posture::Posture;
pub use projected::{ConstraintTask, OperationalTask, ProjectedTask};
pub use projector::{project, Projection};
pub use reproduction::{RecordError, Recorder, Recording, ReplayTask, Sample};

use core::fmt;

/// A gain or parameter outside its valid range, named by the message.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InvalidGain(pub &'static str);

impl fmt::Display for InvalidGain {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "invalid gain: {}", self.0)
    }
}

impl core::error::Error for InvalidGain {}

pub(crate) use crate::control::log_vector;
