//! Operational-space sliding-mode controllers: the classical, GVC and NGVC laws of
//! [`super::joint`] with the error measured on a task coordinate `x = f(q) ∈ ℝᴹ` (a tool
//! position, a pose, a point on a link) instead of the joints.
//!
//! # In plain terms
//!
//! The task error `e_x = x_d − x` is turned into a joint-space reference velocity through a
//! damped pseudo-inverse of the task Jacobian `J`, and the joint-space law then tracks that
//! reference, with an extra position spring `k_P` acting on `e_x` through `Jᵀ`. Use it when
//! what matters is where the tool is, not how the joints get there; for redundant arms the
//! pseudo-inverse picks the minimum-velocity joint motion. The gains that matter: `slope` (Λ,
//! the rate at which the task error decays), `kd` (joint-space damping, as in the joint-space
//! laws), `kp` (the task-space spring) and `damping` (ρ of the pseudo-inverse: larger stays
//! bounded near singular configurations, at the cost of a tracking error there).
//! [`super::gains::task_gains`] derives the first three from a bandwidth and a damping ratio.
//!
//! ```
//! use iqv_models::ur5::Ur5;
//! use iqv_runtime::control::gains::{task_gains, Design};
//! use iqv_runtime::control::joint::Law;
//! use iqv_runtime::control::operational::{Direct, TaskController};
//! use iqv_runtime::control::Controller;
//! use iqv_runtime::kinematics::TaskMap;
//! use iqv_runtime::nalgebra::SVector;
//! use iqv_runtime::trajectory::SetPoint;
//!
//! let arm = Ur5::default();
//! let q = SVector::from([0.0, -1.2, 1.0, -0.5, 0.7, 0.3]);
//! let map = arm.flange(); // position and roll-pitch-yaw of the flange (models/ur5.yaml)
//! // Hold the flange 5 cm higher than where it is now.
//! let goal = map.value(&q) + SVector::from([0.0, 0.0, 0.05, 0.0, 0.0, 0.0]);
//! let gains = task_gains(&arm, &map, Law::Ngvc, &q, &Design::new(30.0, 1.0), 1e-6)?;
//! let mut ctl = TaskController::new(&arm, map, Direct(SetPoint::new(goal)), Law::Ngvc, gains);
//! let tau = ctl.torque(0.0, &q, &SVector::zeros())?;
//! assert!(tau.iter().all(|t| t.is_finite()));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # The equations
//!
//! Herman's (50) classical, (55) GVC and (59) NGVC (sections 4.5–4.6 of the reference notes):
//!
//! ```text
//! e_x = x_d ⊖ x,   q̇_r = J♯ (ẋ_d + Λ e_x),   q̈_r = J̇♯ (ẋ_d + Λ e_x) + J♯ (ẍ_d + Λ (ẋ_d − J q̇)),   s = q̇_r − q̇
//! τ = M q̈_r + C q̇_r + G + F(q̇_r) + K_v(q) s + Jᵀ k_P e_x
//! ```
//! with `K_v` of the law as in [`super::joint`]. `⊖` is [`TaskMap::difference`]: `x_d − x`,
//! except on a pose task's `orientation` rows, where `e_x` is `log(R_d Rᵀ)` (base coordinates,
//! never more than π: the arm turns the short way) and `J`'s rows are the angular-velocity
//! Jacobian. `J♯` is a damped pseudo-inverse:
//! `(JᵀJ + ρI)⁻¹Jᵀ` (left, for square and over-determined tasks such as the 5-D task of a 3-DOF
//! arm) or `Jᵀ(JJᵀ + ρI)⁻¹` (right, for redundant arms). The damping `ρ` is read as
//! damped-least-squares damping for both of Herman's constants, ρ (GVC case, ρ = 1) and δ
//! (NGVC case, δ = 0.25); the text also admits other readings (δ as a boundary layer of a robust
//! term, or another scalar), which are not implemented. With zero damping a rank-deficient task is [`ControlError::Singular`], not
//! NaN; with damping the inverse stays bounded through kinematic singularities.

use super::joint::{GvcWeighting, Law};
use super::{ControlError, Controller};
use crate::factor::{Factorizations, Ldlt};
use crate::kinematics::TaskMap;
use crate::math::sqrt;
use crate::model::{CoriolisMatrix, Dynamics};
use crate::real::Real;
use crate::trajectory::{Reference, Trajectory};
use nalgebra::{SMatrix, SVector};

/// Which damped pseudo-inverse.
///
/// # Example
/// ```
/// use iqv_runtime::control::operational::Inverse;
/// // A 3-D position task on a 7-DOF arm is redundant: ByShape picks the right inverse.
/// assert_eq!(Inverse::default(), Inverse::ByShape);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Inverse {
    /// Left for `M ≥ N`, right for `M < N`.
    #[default]
    ByShape,
    /// `(JᵀJ + ρI)⁻¹Jᵀ`.
    Left,
    /// `Jᵀ(JJᵀ + ρI)⁻¹`.
    Right,
}

/// Gains of the operational-space laws ([`super::gains::task_gains`] derives them from a
/// bandwidth and a damping ratio).
///
/// # Example
/// ```
/// use iqv_runtime::control::operational::TaskGains;
/// use iqv_runtime::nalgebra::SVector;
/// // By hand for a 6-joint arm and a 3-D task ([`crate::control::gains::task_gains`] derives
/// // them from a bandwidth and a damping ratio instead).
/// let gains = TaskGains::<6, 3> {
///     kd: SVector::repeat(30.0),
///     slope: SVector::repeat(30.0),
///     kp: SVector::zeros(),
///     damping: 1e-4,
/// };
/// # let _ = gains;
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskGains<const N: usize, const M: usize, S: Real = f64> {
    /// On the joint-space sliding variable (through `K_v`).
    pub kd: SVector<S, N>,
    /// Slope Λ [1/s] of the task-space surface, on the task error (was `lambda`; Λ is
    /// printed with 6 entries in Herman's chapter, all equal).
    pub slope: SVector<S, M>,
    /// Position gain on the task error (through `Jᵀ`).
    pub kp: SVector<S, M>,
    /// Damping ρ (δ) of the pseudo-inverse.
    pub damping: S,
}

impl<const N: usize, const M: usize, S: Real> TaskGains<N, M, S> {
    /// The same gains in scalar `T` (each value rounded once, exact when widening).
    #[must_use]
    pub fn cast<T: Real>(&self) -> TaskGains<N, M, T> {
        TaskGains {
            kd: super::joint::cast(&self.kd),
            slope: super::joint::cast(&self.slope),
            kp: super::joint::cast(&self.kp),
            damping: T::of(self.damping.wide()),
        }
    }
}

/// Desired task motion `x_d = f(q_d(t))` from a joint trajectory (the note's reconstruction of
/// the chapter's references): `ẋ_d = J q̇_d`, `ẍ_d = J q̈_d + J̇ q̇_d`.
///
/// # Example
/// ```
/// use iqv_models::ur5::Ur5;
/// use iqv_runtime::control::operational::TaskFromJoints;
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::trajectory::Quintic;
/// let arm = Ur5::default();
/// let start = SVector::from([0.0, -1.2, 1.0, -0.5, 0.7, 0.3]);
/// let joints = Quintic::new(start, start + SVector::repeat(0.2), 1.0)?;
/// // The flange pose along a joint-space move.
/// let reference = TaskFromJoints::<6, _, _> { joints, map: arm.flange() };
/// let x = reference.sample_task::<6>(0.5);
/// assert!(x.q.iter().all(|v| v.is_finite()));
/// # Ok::<(), iqv_runtime::trajectory::TrajectoryError>(())
/// ```
#[derive(Clone, Copy, Debug)]
pub struct TaskFromJoints<const N: usize, T, F> {
    pub joints: T,
    pub map: F,
}

impl<const N: usize, T: Trajectory<N>, F> TaskFromJoints<N, T, F> {
    /// The task reference at `t`.
    pub fn sample_task<const M: usize>(&self, t: f64) -> Reference<M>
    where
        F: TaskMap<N, M>,
    {
        self.sample_in(t)
    }

    /// The task reference at `t` in the map's scalar (the joint sample rounded once).
    fn sample_in<const M: usize, S: Real>(&self, t: f64) -> Reference<M, S>
    where
        F: TaskMap<N, M, S>,
    {
        let r = self.joints.sample(t).cast::<S>();
        Reference {
            q: self.map.value(&r.q),
            qd: self.map.jacobian(&r.q) * r.qd,
            qdd: self.map.jacobian(&r.q) * r.qdd + self.map.jacobian_dot_qd(&r.q, &r.qd),
        }
    }
}

/// A rest-to-rest task-space move from `start` to `goal` in `duration` that treats a task's
/// `orientation` rows ([`TaskMap::ORIENTATION`]) on SO(3): the orientation turns along the
/// shortest rotation `δ = goal ⊖ start` (`φ(t) = log(exp(s δ) exp(φ_start))`), and the reference's
/// velocity and acceleration there are the angular `ω_d = ṡ δ`, `ω̇_d = s̈ δ` the task's Jacobian
/// rows expect, with `s(t)` the quintic 0 → 1 profile. The other rows move as a
/// [`crate::trajectory::Quintic`] does. (A plain `Quintic` over rotation vectors would report
/// the rotation vector's rate as `ω_d`, and can take the long way when the two lie on opposite
/// sides of π.)
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseQuintic<const M: usize> {
    start: SVector<f64, M>,
    delta: SVector<f64, M>,
    orientation: Option<usize>,
    profile: crate::trajectory::Quintic<1>,
}

impl<const M: usize> PoseQuintic<M> {
    /// The move of task map `F` (whose [`TaskMap::ORIENTATION`] it reads) from `start` to `goal`.
    ///
    /// # Errors
    /// [`crate::trajectory::TrajectoryError`] for a non-finite point or a non-positive duration.
    pub fn new<const N: usize, F: TaskMap<N, M>>(
        _map: &F,
        start: SVector<f64, M>,
        goal: SVector<f64, M>,
        duration: f64,
    ) -> Result<Self, crate::trajectory::TrajectoryError> {
        if !(start.iter().chain(goal.iter()).all(|x| x.is_finite())) {
            return Err(crate::trajectory::TrajectoryError::NonFinite);
        }
        let profile = crate::trajectory::Quintic::new(
            SVector::<f64, 1>::zeros(),
            SVector::<f64, 1>::repeat(1.0),
            duration,
        )?;
        let orientation = F::ORIENTATION.filter(|&k| k + 3 <= M);
        let mut delta = goal - start;
        if let Some(k) = orientation {
            let d = crate::so3::difference(
                &goal.fixed_rows::<3>(k).into_owned(),
                &start.fixed_rows::<3>(k).into_owned(),
            );
            delta.fixed_rows_mut::<3>(k).copy_from(&d);
        }
        Ok(Self {
            start,
            delta,
            orientation,
            profile,
        })
    }
}

impl<const M: usize> TaskReference<M> for PoseQuintic<M> {
    fn task_reference(&self, t: f64) -> Reference<M> {
        let p = self.profile.sample(t);
        let (s, sd, sdd) = (p.q[0], p.qd[0], p.qdd[0]);
        let mut q = self.start + self.delta * s;
        if let Some(k) = self.orientation {
            let turn = crate::so3::exp(&(self.delta.fixed_rows::<3>(k) * s));
            let from = crate::so3::exp(&self.start.fixed_rows::<3>(k).into_owned());
            q.fixed_rows_mut::<3>(k)
                .copy_from(&crate::so3::log(&(turn * from)));
        }
        Reference {
            q,
            qd: self.delta * sd,
            qdd: self.delta * sdd,
        }
    }
}

/// Quantities of the last step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskDiagnostics<const N: usize, const M: usize, S: Real = f64> {
    pub e: SVector<S, M>,
    pub s: SVector<S, N>,
    pub tau: SVector<S, N>,
    /// `N_k` (GVC, NGVC, classical) or `D_k` (NQV).
    pub pivots: SVector<S, N>,
    /// `Lᵀ` (GVC, classical) or `Φ` (normalized laws).
    pub factor: SMatrix<S, N, N>,
    /// Kinetic energy per quasi-velocity.
    pub energy_split: SVector<S, N>,
}

/// An operational-space controller on task map `F` with desired task motion `R`.
///
/// # Example
/// ```
/// use iqv_models::ur5::Ur5;
/// use iqv_runtime::control::gains::{task_gains, Design};
/// use iqv_runtime::control::joint::{GvcWeighting, Law};
/// use iqv_runtime::control::operational::{TaskController, TaskFromJoints};
/// use iqv_runtime::control::Controller;
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::trajectory::Quintic;
///
/// let arm = Ur5::default();
/// let start = SVector::from([0.0, -1.2, 1.0, -0.5, 0.7, 0.3]);
/// let map = arm.flange();
/// let law = Law::Gvc(GvcWeighting::R1);
/// let gains = task_gains(&arm, &map, law, &start, &Design::for_sample_time(1e-3), 1e-6)?;
/// let joints = Quintic::new(start, start + SVector::repeat(0.3), 1.5)?;
/// let mut ctl = TaskController::new(&arm, map, TaskFromJoints::<6, _, _> { joints, map }, law, gains);
/// let tau = ctl.torque(0.0, &start, &SVector::zeros())?;
/// assert!(tau.iter().all(|t| t.is_finite()));
/// assert!(ctl.last().e.amax() < 1e-12); // starts on the reference
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug)]
pub struct TaskController<'a, const N: usize, const M: usize, Mdl, F, R, S: Real = f64> {
    pub model: &'a Mdl,
    pub map: F,
    /// Desired task motion: `reference(t) -> (x_d, ẋ_d, ẍ_d)` as a [`Reference<M>`].
    pub reference: R,
    pub law: Law,
    pub gains: TaskGains<N, M, S>,
    pub inverse: Inverse,
    /// Add `F(q̇_r)` (default on; the chapter's feedforward `F q̇_r`).
    pub friction_compensation: bool,
    last: TaskDiagnostics<N, M, S>,
}

/// Something that gives the desired task motion at a time, in scalar `S` (`t` is always
/// `f64`, so it keeps its resolution).
pub trait TaskReference<const M: usize, S: Real = f64> {
    fn task_reference(&self, t: f64) -> Reference<M, S>;
}

/// In the map's scalar: the joint sample is rounded once, then mapped.
impl<const N: usize, const M: usize, S: Real, T: Trajectory<N>, F: TaskMap<N, M, S>>
    TaskReference<M, S> for TaskFromJoints<N, T, F>
{
    fn task_reference(&self, t: f64) -> Reference<M, S> {
        self.sample_in(t)
    }
}

/// A task-space trajectory used directly (e.g. a [`crate::trajectory::Quintic`] over `M` task
/// coordinates).
///
/// # Example
/// ```
/// use iqv_runtime::control::operational::{Direct, TaskReference};
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::trajectory::Quintic;
/// // A straight 10 cm move of a 3-D position task in 1 s.
/// let x0 = SVector::from([0.4, 0.0, 0.3]);
/// let line = Direct(Quintic::new(x0, x0 + SVector::from([0.1, 0.0, 0.0]), 1.0)?);
/// assert_eq!(line.task_reference(2.0).q, x0 + SVector::from([0.1, 0.0, 0.0]));
/// # Ok::<(), iqv_runtime::trajectory::TrajectoryError>(())
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Direct<T>(pub T);

impl<const M: usize, T: Trajectory<M>> TaskReference<M> for Direct<T> {
    fn task_reference(&self, t: f64) -> Reference<M> {
        self.0.sample(t)
    }
}

/// An `f64` task reference ([`Direct`], [`PoseQuintic`], …) for a controller in another
/// scalar: sampled in `f64`, each sample rounded once to `S`. (The `f64` references implement
/// only `TaskReference<M>`, so a call on them never needs a type annotation.)
///
/// # Example
/// ```
/// use iqv_runtime::control::operational::{Direct, Rounded, TaskReference};
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::trajectory::SetPoint;
/// let x = Rounded(Direct(SetPoint::new(SVector::from([0.1, 0.2]))));
/// let r: iqv_runtime::trajectory::Reference<2, f32> = x.task_reference(1.0);
/// assert_eq!(r.q, SVector::from([0.1f32, 0.2]));
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Rounded<R>(pub R);

impl<const M: usize, S: Real, R: TaskReference<M>> TaskReference<M, S> for Rounded<R> {
    fn task_reference(&self, t: f64) -> Reference<M, S> {
        self.0.task_reference(t).cast()
    }
}

impl<'a, const N: usize, const M: usize, Mdl, F, R, S: Real> TaskController<'a, N, M, Mdl, F, R, S>
where
    Mdl: Dynamics<N, S> + CoriolisMatrix<N, S> + Factorizations<N, S>,
    F: TaskMap<N, M, S>,
    R: TaskReference<M, S>,
{
    /// A controller with the pseudo-inverse chosen by shape and friction feedforward on.
    pub fn new(model: &'a Mdl, map: F, reference: R, law: Law, gains: TaskGains<N, M, S>) -> Self {
        TaskController {
            model,
            map,
            reference,
            law,
            gains,
            inverse: Inverse::ByShape,
            friction_compensation: true,
            last: TaskDiagnostics {
                e: SVector::zeros(),
                s: SVector::zeros(),
                tau: SVector::zeros(),
                pivots: SVector::zeros(),
                factor: SMatrix::zeros(),
                energy_split: SVector::zeros(),
            },
        }
    }

    /// The quantities of the last step.
    pub fn last(&self) -> &TaskDiagnostics<N, M, S> {
        &self.last
    }

    /// `(J♯, J̇♯)`.
    fn pseudo_inverse(
        &self,
        j: &SMatrix<S, M, N>,
        jd: &SMatrix<S, M, N>,
    ) -> Result<(SMatrix<S, N, M>, SMatrix<S, N, M>), ControlError> {
        let rho = self.gains.damping;
        let left = match self.inverse {
            Inverse::Left => true,
            Inverse::Right => false,
            Inverse::ByShape => M >= N,
        };
        if left {
            let a = j.transpose() * j + SMatrix::<S, N, N>::identity() * rho;
            let ai = super::check::cholesky("JᵀJ + ρI", a)?.inverse();
            let pinv = ai * j.transpose();
            let ad = jd.transpose() * j + j.transpose() * jd;
            let pinv_dot = -(ai * ad * ai * j.transpose()) + ai * jd.transpose();
            Ok((pinv, pinv_dot))
        } else {
            let b = j * j.transpose() + SMatrix::<S, M, M>::identity() * rho;
            let bi = super::check::cholesky("JJᵀ + ρI", b)?.inverse();
            let pinv = j.transpose() * bi;
            let bd = jd * j.transpose() + j * jd.transpose();
            let pinv_dot = jd.transpose() * bi - j.transpose() * bi * bd * bi;
            Ok((pinv, pinv_dot))
        }
    }

    /// One control step: the reference at `t`, then [`TaskController::step_at`].
    pub fn step(
        &mut self,
        t: f64,
        q: &SVector<S, N>,
        qd: &SVector<S, N>,
    ) -> Result<SVector<S, N>, ControlError> {
        super::check::state(t, q, qd)?;
        let r = self.reference.task_reference(t);
        self.step_at(q, qd, &r)
    }

    /// The fixed-rate step (for an interrupt handler, `super::step`): the task reference sample
    /// `r` in, the torque out; the controller itself is the caller-owned state, and
    /// `self.reference` is not read.
    ///
    /// # Errors
    /// A non-finite input, reference or torque, a failed factorization of `M` or of the damped
    /// `JᵀJ + ρI` / `JJᵀ + ρI` ([`ControlError`]).
    pub fn step_at(
        &mut self,
        q: &SVector<S, N>,
        qd: &SVector<S, N>,
        r: &Reference<M, S>,
    ) -> Result<SVector<S, N>, ControlError> {
        super::check::joints("q", q)?;
        super::check::joints("qd", qd)?;
        let g = &self.gains;
        super::check::rows("task reference x_d", &r.q)?;
        super::check::rows("task reference xd_d", &r.qd)?;
        super::check::rows("task reference xdd_d", &r.qdd)?;
        let x = self.map.value(q);
        let j = self.map.jacobian(q);
        let jd = self.map.jacobian_dot(q, qd);
        let e = self.map.difference(&r.q, &x);
        let (pinv, pinv_dot) = self.pseudo_inverse(&j, &jd)?;
        let v = r.qd + g.slope.component_mul(&e);
        let qd_r = pinv * v;
        let qdd_r = pinv_dot * v + pinv * (r.qdd + g.slope.component_mul(&(r.qd - j * qd)));
        let s = qd_r - qd;

        let m = self.model;
        let (mut mm, mut c, mut grav) = (SMatrix::zeros(), SMatrix::zeros(), SVector::zeros());
        m.joint_space_terms_into(q, qd, &mut mm, &mut c, &mut grav);
        let fric = if self.friction_compensation {
            m.friction(&qd_r)
        } else {
            SVector::zeros()
        };
        let kd = SMatrix::<S, N, N>::from_diagonal(&g.kd);
        // K_v = Bᵀ W B with the law's factor B and weight W.
        let (b, pivots, weight) = match self.law {
            Law::Classical | Law::Gvc(_) => {
                let mut f = Ldlt::default();
                m.ldlt_from_base_into(&mm, &mut f)?;
                let w = match self.law {
                    Law::Gvc(GvcWeighting::R2) => SMatrix::from_diagonal(&f.d) * kd,
                    _ => kd,
                };
                (f.l.transpose(), f.d, w)
            }
            Law::Nqv => {
                let mut f = Ldlt::default();
                m.ldlt_from_tip_into(&mm, &mut f)?;
                (SMatrix::from_diagonal(&f.d.map(S::root)) * f.l, f.d, kd)
            }
            Law::Ngvc => {
                let mut phi = SMatrix::zeros();
                m.cholesky_upper_into(&mm, &mut phi)?;
                let d = phi.diagonal().map(|x| x * x);
                (phi, d, kd)
            }
        };
        let feedback = match self.law {
            Law::Classical => kd * s,
            _ => b.transpose() * (weight * (b * s)),
        };
        let feedforward = mm * qdd_r + c * qd_r + grav + fric;
        let position = j.transpose() * g.kp.component_mul(&e);
        let tau = feedforward + feedback + position;
        super::check::terms(
            &[
                ("torque: feedforward M q̈_r + C q̇_r + G + F", &feedforward),
                ("torque: feedback K_v s", &feedback),
                ("torque: position Jᵀ k_P e_x", &position),
            ],
            &tau,
        )?;
        let quasi = b * qd;
        // `x * ½` for `½ * x` (no scalar-times-matrix for generic `S`): the same product.
        let half = S::of(0.5);
        let energy_split = match self.law {
            Law::Classical | Law::Gvc(_) => {
                pivots.component_mul(&quasi.component_mul(&quasi)) * half
            }
            _ => quasi.component_mul(&quasi) * half,
        };
        self.last = TaskDiagnostics {
            e,
            s,
            tau,
            pivots,
            factor: b,
            energy_split,
        };
        Ok(tau)
    }
}

/// The `f64` boundary: `q`, `q̇` rounded to `S`, the torque widened (both the identity for
/// `f64`).
impl<const N: usize, const M: usize, Mdl, F, R, S: Real> Controller<N>
    for TaskController<'_, N, M, Mdl, F, R, S>
where
    Mdl: Dynamics<N, S> + CoriolisMatrix<N, S> + Factorizations<N, S>,
    F: TaskMap<N, M, S>,
    R: TaskReference<M, S>,
{
    fn torque(
        &mut self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, ControlError> {
        let tau = self.step(t, &q.map(S::of), &qd.map(S::of))?;
        Ok(tau.map(Real::wide))
    }

    fn diagnostics(&self, sink: &mut dyn FnMut(&str, f64)) {
        use super::DIGITS;
        let d = &self.last;
        let mut name = super::ArrayString::default();
        super::log_vector(sink, "ex", &d.e);
        let pivot = if self.law == Law::Nqv { "D" } else { "N" };
        for i in 0..N.min(DIGITS.len()) {
            for (prefix, v) in [
                ("s", d.s[i]),
                (pivot, d.pivots[i]),
                ("K", d.energy_split[i]),
            ] {
                sink(name.set(prefix, DIGITS[i]), v.wide());
            }
        }
        super::log_factor(sink, &d.factor, self.law == Law::Nqv);
        // Position and orientation error norms (first three coordinates, then the rest).
        let e = d.e.map(Real::wide);
        let p = (0..M.min(3)).map(|i| e[i] * e[i]).sum::<f64>();
        let o = (M.min(3)..M).map(|i| e[i] * e[i]).sum::<f64>();
        sink("ep_norm", sqrt(p));
        sink("eo_norm", sqrt(o));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;
    use nalgebra::Vector3;

    /// A stand-in task with one plain row and an orientation at rows 1–3 (only `ORIENTATION`
    /// matters to the reference).
    struct Pose;
    impl TaskMap<1, 4> for Pose {
        const NAME: &'static str = "pose";
        const COORDINATES: [&'static str; 4] = ["x", "o.x", "o.y", "o.z"];
        const ORIENTATION: Option<usize> = Some(1);
        fn value_into(&self, _: &SVector<f64, 1>, _: &mut SVector<f64, 4>) {}
        fn jacobian_into(&self, _: &SVector<f64, 1>, _: &mut SMatrix<f64, 4, 1>) {}
        fn jacobian_dot_into(
            &self,
            _: &SVector<f64, 1>,
            _: &SVector<f64, 1>,
            _: &mut SMatrix<f64, 4, 1>,
        ) {
        }
        fn jacobian_dot_qd_into(
            &self,
            _: &SVector<f64, 1>,
            _: &SVector<f64, 1>,
            _: &mut SVector<f64, 4>,
        ) {
        }
    }

    /// Across π: the reference turns the 0.3 rad between the two orientations (not through the
    /// identity), ends at the goal, and its velocity is the angular velocity of its rotation.
    #[test]
    fn pose_quintic_turns_on_so3_with_angular_rates() {
        let a = SVector::from([0.0, PI - 0.1, 0.0, 0.0]);
        let b = SVector::from([1.0, -(PI - 0.2), 0.0, 0.0]);
        let r = PoseQuintic::new(&Pose, a, b, 2.0).unwrap();
        let end = r.task_reference(2.0).q;
        assert!(Pose.difference(&end, &b).norm() < 1e-12, "{end}");
        let h = 1e-6;
        let mut largest = 0.0_f64;
        for k in 0..=20 {
            let t = 0.1 * f64::from(k);
            let x = r.task_reference(t);
            largest = largest.max(Pose.difference(&x.q, &a).fixed_rows::<3>(1).norm());
            let fd =
                Pose.difference(&r.task_reference(t + h).q, &r.task_reference(t - h).q) / (2.0 * h);
            assert!((fd - x.qd).norm() < 1e-6, "t = {t}: {fd} vs {}", x.qd);
            let fdd = (r.task_reference(t + h).qd - r.task_reference(t - h).qd) / (2.0 * h);
            assert!((fdd - x.qdd).norm() < 1e-5, "t = {t}");
        }
        assert!((largest - 0.3).abs() < 1e-9, "turned up to {largest}");
        assert_eq!(
            r.task_reference(0.0).qd.fixed_rows::<3>(1),
            Vector3::zeros()
        );
        assert!(PoseQuintic::new(&Pose, a * f64::NAN, b, 1.0).is_err());
        assert!(PoseQuintic::new(&Pose, a, b, 0.0).is_err());
    }
}
