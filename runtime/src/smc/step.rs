//! The fixed-rate step of the observer-based tasks (issue 15): measured state and reference
//! sample in, torque out, for an interrupt handler.
//!
//! One function per task: [`configuration`], [`operational`] and [`constraint`] (with a
//! null-space posture), [`force`] and [`hybrid`] (with the measured contact force). Each takes
//! the nominal model (and the task map or constraint), the caller-owned
//! task (its observer is the only state carried between samples) and posture, the sample
//! period `h` (the time since the previous sample, 0 for the first or to re-evaluate the
//! current one) and the measured `q, q̇`. There is no time and no `f64`: the caller samples its
//! references. Nothing allocates and nothing panics (an error is a [`ControlError`]), and a
//! failed step leaves the task exactly as it was (all or nothing, as `control::step::JointStep`).
//! The [`Controller`](crate::control::Controller) adapters of [`super::controllers`] sample the
//! trajectories by time and run these functions, so each task has one source.
//!
//! # Cost
//! One step is the emitted kernels it calls (`mass_matrix`, or `joint_space_terms` for a posture
//! with bias compensation; `<task>_value`, `<task>_jacobian`) plus the arithmetic of the task,
//! a closed form in `N` and `M` (`compiler/src/emit/step_cost/smc.rs`, printed by `iqv stats` as
//! the `step:smc_*` rows and pinned to this code by `tests/opcount/tests/step_cost_smc.rs`).
//!
//! ```
//! use iqv_models::planar2::Planar2;
//! use iqv_runtime::nalgebra::SVector;
//! use iqv_runtime::smc::{step, ConfigurationTask, Convergence, Discretization, Observer, SlidingLaw};
//! use iqv_runtime::trajectory::Reference;
//!
//! let arm = Planar2::default();
//! let observer = Observer::new(SVector::repeat(200.0), Discretization::ZeroOrderHold)?;
//! let law = SlidingLaw::new(Convergence::Linear { rho: 25.0 })?;
//! let mut task = ConfigurationTask::new(SVector::repeat(10.0), law, observer)?;
//! let r = Reference::hold(SVector::from([0.5, 0.2]));
//! let h = 5e-4; // the sample period
//! // In the interrupt handler: measure, step, write the command.
//! let (q, qd) = (SVector::zeros(), SVector::zeros());
//! let tau = step::configuration(&arm, &mut task, h, &q, &qd, &r)?;
//! assert!(tau.iter().all(|t| t.is_finite()));
//! // A step that fails inside the observer (an absurd rate overflows its estimate) is an
//! // error and leaves the task, observer included, as the last good step left it.
//! let before = task;
//! let wild = SVector::from([1e308, 0.0]);
//! assert!(step::configuration(&arm, &mut task, h, &q, &wild, &r).is_err());
//! assert_eq!(task, before);
//! assert_eq!(step::configuration(&arm, &mut task, h, &q, &qd, &r)?, {
//!     let mut fresh = before;
//!     step::configuration(&arm, &mut fresh, h, &q, &qd, &r)?
//! });
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use super::configuration::ConfigurationTask;
use super::constraint::TaskConstraint;
use super::force::ForceTask;
use super::hybrid::HybridTask;
use super::posture::Posture;
use super::projected::{ConstraintTask, OperationalTask};
use crate::control::{check, ControlError};
use crate::kinematics::TaskMap;
use crate::model::{CoriolisMatrix, Dynamics};
use crate::real::Real;
use crate::trajectory::Reference;
use nalgebra::{SMatrix, SVector};

/// The configuration-space task (21): `A_n(q)` from `model`, `e = q − q_ref`,
/// `ė = q̇ − q̇_ref` (the reference acceleration is part of the estimated equivalent control).
///
/// # Errors
/// [`ControlError::NonFiniteValue`] for NaN/∞ inputs or torque; [`ControlError::InvalidStep`]
/// for an `h` the observer refuses (negative, NaN, infinite, or `lᵢh ≥ 2` under the explicit
/// step).
pub fn configuration<const N: usize, Mdl, S: Real>(
    model: &Mdl,
    task: &mut ConfigurationTask<N, S>,
    h: S,
    q: &SVector<S, N>,
    qd: &SVector<S, N>,
    r: &Reference<N, S>,
) -> Result<SVector<S, N>, ControlError>
where
    Mdl: Dynamics<N, S> + ?Sized,
{
    check::joints("q", q)?;
    check::joints("qd", qd)?;
    let mut a_n = SMatrix::zeros();
    model.mass_matrix_into(q, &mut a_n);
    task.advance(h, &a_n, &(q - r.q), &(qd - r.qd))
}

/// The operational task (24)–(25) on `map` with the null-space `posture`: `e = x ⊖ x_ref`,
/// `ė = J q̇ − ẋ_ref` for the task sample `r`, the posture toward the joint sample `r0`.
/// Returns the torque and the task error `e`.
///
/// # Errors
/// As [`configuration`], and [`ControlError::Singular`] (rank-deficient `J`) or
/// [`ControlError::NotPositiveDefinite`] (indefinite `A_n`).
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub fn operational<const N: usize, const M: usize, Mdl, F, T, S: Real>(
    model: &Mdl,
    map: &F,
    task: &mut OperationalTask<N, M, S>,
    posture: &Posture<N, T, S>,
    h: S,
    q: &SVector<S, N>,
    qd: &SVector<S, N>,
    r: &Reference<M, S>,
    r0: &Reference<N, S>,
) -> Result<(SVector<S, N>, SVector<S, M>), ControlError>
where
    Mdl: Dynamics<N, S> + CoriolisMatrix<N, S> + ?Sized,
    F: TaskMap<N, M, S>,
{
    check::joints("q", q)?;
    check::joints("qd", qd)?;
    let (tau0, a_n) = posture.torque_sampled(model, r0, q, qd);
    let j = map.jacobian(q);
    let e = map.difference(&map.value(q), &r.q);
    let e_dot = j * qd - r.qd;
    let (tau, _) = task.advance(h, &a_n, &j, &e, &e_dot, &tau0)?;
    Ok((tau, e))
}

/// The constraint task (22)–(23) holding `constraint` (`e = φ(q)`, `ė = Φ_q q̇`) with the
/// null-space `posture` toward the joint sample `r0`. Returns the torque and `φ(q)`.
///
/// # Errors
/// As [`operational`].
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub fn constraint<const N: usize, const P: usize, Mdl, Cst, T, S: Real>(
    model: &Mdl,
    constraint: &Cst,
    task: &mut ConstraintTask<N, P, S>,
    posture: &Posture<N, T, S>,
    h: S,
    q: &SVector<S, N>,
    qd: &SVector<S, N>,
    r0: &Reference<N, S>,
) -> Result<(SVector<S, N>, SVector<S, P>), ControlError>
where
    Mdl: Dynamics<N, S> + CoriolisMatrix<N, S> + ?Sized,
    Cst: TaskConstraint<N, P, S>,
{
    check::joints("q", q)?;
    check::joints("qd", qd)?;
    let (tau0, a_n) = posture.torque_sampled(model, r0, q, qd);
    let jac = constraint.jacobian(q);
    let phi = constraint.value(q);
    let (tau, _) = task.advance(h, &a_n, &jac, &phi, &(jac * qd), &tau0)?;
    Ok((tau, phi))
}

/// The force task (26)–(27) on the contact directions `phi_x` of `map`: `A_n(q)` and `J(q)` from
/// the model and map, the measured contact force `lambda` (robot on the environment), its
/// reference sample `lambda_ref` and the secondary task force `f0`.
///
/// # Errors
/// As [`operational`].
#[allow(clippy::too_many_arguments)]
pub fn force<const N: usize, const M: usize, const R: usize, Mdl, F, S: Real>(
    model: &Mdl,
    map: &F,
    task: &mut ForceTask<N, M, R, S>,
    h: S,
    q: &SVector<S, N>,
    phi_x: &SMatrix<S, R, M>,
    lambda: &SVector<S, R>,
    lambda_ref: &SVector<S, R>,
    f0: &SVector<S, M>,
) -> Result<SVector<S, N>, ControlError>
where
    Mdl: Dynamics<N, S> + ?Sized,
    F: TaskMap<N, M, S>,
{
    check::joints("q", q)?;
    let mut a_n = SMatrix::zeros();
    model.mass_matrix_into(q, &mut a_n);
    let j = map.jacobian(q);
    task.advance(h, &a_n, &j, phi_x, lambda, lambda_ref, f0)
}

/// Hybrid position/force control (28)–(31) on `map`: `e = x ⊖ x_ref`, `ė = J q̇ − ẋ_ref` for the
/// task sample `r`, the measured contact force `lambda_f` along the force rows.
///
/// # Errors
/// As [`operational`].
#[allow(clippy::too_many_arguments)]
pub fn hybrid<const N: usize, const M: usize, const MX: usize, const MF: usize, Mdl, F, S>(
    model: &Mdl,
    map: &F,
    task: &mut HybridTask<N, M, MX, MF, S>,
    h: S,
    q: &SVector<S, N>,
    qd: &SVector<S, N>,
    r: &Reference<M, S>,
    lambda_f: &SVector<S, MF>,
) -> Result<SVector<S, N>, ControlError>
where
    Mdl: Dynamics<N, S> + ?Sized,
    F: TaskMap<N, M, S>,
    S: Real,
{
    check::joints("q", q)?;
    check::joints("qd", qd)?;
    let mut a_n = SMatrix::zeros();
    model.mass_matrix_into(q, &mut a_n);
    let j = map.jacobian(q);
    let e = map.difference(&map.value(q), &r.q);
    let e_dot = j * qd - r.qd;
    task.advance(h, &a_n, &j, &e, &e_dot, lambda_f)
}
