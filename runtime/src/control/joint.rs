//! Joint-space sliding-mode controllers: classical Slotine–Li and the inertial-quasi-velocity
//! family of Herman (GVC, NQV, NGVC), in torque form and in quasi-velocity form.
//!
//! # In plain terms
//!
//! All four laws track a joint trajectory `q_d(t)` the same way: feed forward the torque the
//! model says the reference motion needs, and push the *sliding variable* `s = ė + Λe` (a
//! velocity error that also contains the position error) to zero with a damping gain. On
//! `s = 0` every joint's error decays as `e^{−Λt}`. They differ in the coordinates the damping
//! acts in:
//!
//! * **classical** ([`Law::Classical`]): a diagonal gain per joint. Simple; the coupling between
//!   joints is left to the feedforward, so a strongly coupled arm is damped unevenly.
//! * **GVC** ([`Law::Gvc`], "generalized velocity components"): in the quasi-velocities
//!   `ν = Lᵀq̇` of the factorization `M = L N Lᵀ`, in which the kinetic energy is a sum of
//!   independent terms `½ N_k ν_k²`. [`GvcWeighting::R1`] gives each quasi-velocity the gain
//!   `k_D` as is (choose `k_D = κ N` for rate κ, which [`super::gains`] does);
//!   [`GvcWeighting::R2`] multiplies it by the pivot `N_k`, so one scalar `k_D` is already a
//!   rate.
//! * **NQV / NGVC** ([`Law::Nqv`], [`Law::Ngvc`], "normalized"): in quasi-velocities of unit
//!   inertia (`M = ΦᵀΦ`), so `k_D` *is* the closed-loop rate on every joint, whatever the
//!   inertia. NQV eliminates from the tip, NGVC from the base.
//!
//! The gains that matter: `slope` (Λ, 1/s: how fast the error decays once sliding), `kd` (how
//! hard `s` is damped), `kp` (an extra position spring in the IQV laws) and optionally a
//! [`Switching`] term against the disturbance the model does not explain. Get all of them from
//! [`JointController::from_design`] (a bandwidth, a damping ratio and a disturbance bound, see
//! [`super::gains`]) rather than by hand: a single gain on every joint fails on arms whose
//! wrist is 10⁴ times lighter than their shoulder.
//!
//! ```
//! use iqv_models::planar2::Planar2;
//! use iqv_runtime::control::gains::Design;
//! use iqv_runtime::control::joint::{JointController, Law};
//! use iqv_runtime::control::Controller;
//! use iqv_runtime::nalgebra::SVector;
//! use iqv_runtime::trajectory::Quintic;
//!
//! let arm = Planar2::default();
//! let start = SVector::from([0.1, 0.5]);
//! let traj = Quintic::new(start, SVector::from([0.8, -0.2]), 1.0)?;
//! let design = Design::for_sample_time(1e-3); // 50 rad/s, critically damped
//! let mut ctl = JointController::from_design(&arm, traj, Law::Ngvc, &start, &design, None)?;
//! let tau = ctl.torque(0.0, &start, &SVector::zeros())?;
//! assert!(tau.iter().all(|t| t.is_finite()));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # The equations
//!
//! Conventions (Herman 2011, as reconstructed in the project's reference notes): `e = q_d − q`,
//! `q̇_r = q̇_d + Λe`, `q̈_r = q̈_d + Λė`, `s = q̇_r − q̇ = ė + Λe`. Every law is
//! ```text
//! τ = M q̈_r + C(q, q̇) q̇_r + G + F(q̇_r) + K_v(q) s + k_P e + τ_switch
//! ```
//! with the velocity gain `K_v` of the law:
//!
//! | law | `K_v` | Lyapunov function |
//! |---|---|---|
//! | classical (28) | `k_D` (no `k_P`) | `½ sᵀ M s` |
//! | GVC (30), R1 (default) | `L k_D Lᵀ` | `½ ξᵀ N ξ + ½ eᵀ k_P e`, `ξ = Lᵀ s` |
//! | GVC, R2 (inertia-weighted) | `L N k_D Lᵀ` | same |
//! | NQV (42) | `Φ_Qᵀ k_D Φ_Q`, `Φ_Q = D^½ W` | `½ ζᵀ ζ + ½ eᵀ k_P e`, `ζ = Φ_Q s` |
//! | NGVC | `Φᵀ k_D Φ`, `Φ` upper Cholesky | `½ ζᵀ ζ + ½ eᵀ k_P e`, `ζ = Φ s` |
//!
//! The quasi-velocity form computes the same torque from the equations of motion in
//! quasi-velocities (`π = Υᵀτ` for GVC, `ε = Φ⁻ᵀτ` for NQV/NGVC) using the factor rates; the two
//! forms agree to rounding, which the tests check.
//!
//! Gains for any model from a bandwidth, a damping ratio and a disturbance bound:
//! [`super::gains`] (and [`JointController::from_design`]).

use super::step::{self, JointStep, StepRecord};
use super::{ControlError, Controller};
use crate::factor::{Factorizations, Ldlt};
use crate::model::{CoriolisMatrix, Dynamics, MassMatrixDot};
use crate::real::Real;
use crate::trajectory::Trajectory;
use nalgebra::{SMatrix, SVector};

/// Velocity-gain weighting of the GVC law: how `k_D` acts on the quasi-velocities `ν = Lᵀq̇`
/// (Herman's text leaves it open; both readings are implemented).
///
/// # Example
/// ```
/// use iqv_runtime::control::joint::{GvcWeighting, Law};
/// let law = Law::Gvc(GvcWeighting::R2); // k_D is a rate on every quasi-velocity
/// assert_eq!(Law::Gvc(GvcWeighting::default()), Law::Gvc(GvcWeighting::R1));
/// # let _ = law;
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GvcWeighting {
    /// `K_v = L k_D Lᵀ` (π = … + k_D ξ): `k_D` is a torque gain per quasi-velocity. Default:
    /// with the same `k_D` its torques are close to the classical law's.
    #[default]
    R1,
    /// `K_v = L N k_D Lᵀ` (π = … + N k_D ξ): `k_D` is a rate [1/s]; equals the NGVC gain for
    /// scalar `k_D`.
    R2,
}

/// Which control law.
///
/// # Example
/// ```
/// use iqv_runtime::control::joint::{Law, Ordering};
/// assert_eq!(Law::Nqv.default_ordering(), Ordering::FromTip);
/// assert_eq!(Law::Ngvc.default_ordering(), Ordering::FromBase);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Law {
    /// Slotine–Li, Herman's (28): a diagonal damping gain per joint, `K_v = k_D`, no
    /// position term.
    Classical,
    /// Generalized velocity components, Herman's (30): damping in the quasi-velocities of
    /// `M = L N Lᵀ` (from the base).
    Gvc(GvcWeighting),
    /// Normalized quasi-velocities, Herman's (42): damping in unit-inertia quasi-velocities
    /// of `M = Wᵀ D W` (from the tip).
    Nqv,
    /// Normalized GVC: damping in unit-inertia quasi-velocities of `M = ΦᵀΦ` (upper
    /// Cholesky, from the base).
    Ngvc,
}

/// Which end the triangular elimination of `M` starts from.
///
/// The factorization is unique once this is fixed; running it from the other end is the same
/// algorithm with the joints numbered the other way round (which end Herman numbers from is
/// not certain from the text, so both are offered). With `FromTip` the GVC law uses `M = Wᵀ D W`
/// (`L = Wᵀ`), and the normalized laws use `Φ_Q = D^½ W`, which makes NQV and NGVC the same
/// law from opposite ends.
///
/// # Example
/// ```
/// use iqv_models::planar2::Planar2;
/// use iqv_runtime::control::gains::Design;
/// use iqv_runtime::control::joint::{JointController, Law, Ordering};
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::trajectory::SetPoint;
/// let arm = Planar2::default();
/// let q = SVector::from([0.2, 0.4]);
/// let design = Design::new(30.0, 1.0);
/// let mut ctl = JointController::from_design(&arm, SetPoint::new(q), Law::Ngvc, &q, &design, None)?;
/// ctl.ordering = Some(Ordering::FromTip); // NGVC eliminated from the tip: the NQV factor
/// # Ok::<(), iqv_runtime::control::ControlError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ordering {
    /// Eliminate from joint 1 (`M = L N Lᵀ`, upper Cholesky). Default of GVC and NGVC.
    FromBase,
    /// Eliminate from joint n (`M = Wᵀ D W`). Default of NQV (Jain–Rodriguez).
    FromTip,
}

impl Law {
    /// The elimination order the law is defined with.
    pub fn default_ordering(self) -> Ordering {
        match self {
            Law::Nqv => Ordering::FromTip,
            _ => Ordering::FromBase,
        }
    }
}

/// How the torque is computed (the result is the same up to rounding).
///
/// # Example
/// ```
/// use iqv_models::planar2::Planar2;
/// use iqv_runtime::control::gains::Design;
/// use iqv_runtime::control::joint::{Form, JointController, Law};
/// use iqv_runtime::control::Controller;
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::trajectory::SetPoint;
/// let arm = Planar2::default();
/// let (q, qd) = (SVector::from([0.2, 0.4]), SVector::from([0.1, -0.3]));
/// let goal = SetPoint::new(SVector::from([0.5, 0.0]));
/// let design = Design::new(30.0, 1.0);
/// let mut torque_form = JointController::from_design(&arm, goal, Law::Nqv, &q, &design, None)?;
/// let mut quasi = torque_form.clone();
/// quasi.form = Form::QuasiVelocity;
/// let (a, b) = (torque_form.torque(0.0, &q, &qd)?, quasi.torque(0.0, &q, &qd)?);
/// assert!((a - b).amax() < 1e-9 * a.amax().max(1.0)); // the same torque
/// # Ok::<(), iqv_runtime::control::ControlError>(())
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Form {
    /// `τ = M q̈_r + C q̇_r + G + F + K_v s + k_P e`: cheapest.
    #[default]
    Torque,
    /// Through the quasi-velocity equations of motion and the factor rates.
    QuasiVelocity,
}

/// Optional discontinuous term `τ_switch = −K·sgn(−s)`, i.e. `+K sgn(s)` (it pushes `s` to 0).
///
/// # Example
/// ```
/// use iqv_models::planar2::Planar2;
/// use iqv_runtime::control::gains::{boundary_layer, disturbance_bound, Design};
/// use iqv_runtime::control::joint::{Law, Switching};
/// use iqv_runtime::nalgebra::SVector;
/// let arm = Planar2::default();
/// let q = SVector::from([0.2, 0.4]);
/// // By hand: 2 N·m on each joint inside a boundary layer of 0.05 rad/s.
/// let by_hand = Switching::<2>::Saturation { gain: SVector::repeat(2.0), width: SVector::repeat(0.05) };
/// // From the model: against 20 % of the torque for accelerations up to 5 rad/s², margin 0.5.
/// let d = disturbance_bound(&arm, &q, 0.2, &SVector::repeat(5.0))?;
/// let from_model = boundary_layer(&arm, Law::Ngvc, &q, &Design::new(30.0, 1.0), &d, 0.5)?;
/// assert!(matches!(from_model, Switching::Saturation { .. }));
/// # let _ = by_hand;
/// # Ok::<(), iqv_runtime::control::ControlError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Switching<const N: usize, S: Real = f64> {
    None,
    /// `K_i sgn(s_i)`.
    Sign {
        gain: SVector<S, N>,
    },
    /// `K_i sat(s_i / φ_i)`: a boundary layer of width `φ_i` around the sliding surface.
    Saturation {
        gain: SVector<S, N>,
        width: SVector<S, N>,
    },
}

impl<const N: usize, S: Real> Switching<N, S> {
    /// The same term in scalar `T` (each value rounded once, exact when widening).
    #[must_use]
    pub fn cast<T: Real>(&self) -> Switching<N, T> {
        match self {
            Switching::None => Switching::None,
            Switching::Sign { gain } => Switching::Sign { gain: cast(gain) },
            Switching::Saturation { gain, width } => Switching::Saturation {
                gain: cast(gain),
                width: cast(width),
            },
        }
    }
}

/// `v` in scalar `T`: rounded once from its exact `f64` value.
pub(crate) fn cast<const N: usize, S: Real, T: Real>(v: &SVector<S, N>) -> SVector<T, N> {
    v.map(|x| T::of(x.wide()))
}

/// `x` clamped to `[−1, 1]`, with the comparisons of `f64::clamp` (NaN stays NaN).
pub(crate) fn saturate<S: Real>(x: S) -> S {
    let one = S::one();
    let mut x = x;
    if x < -one {
        x = -one;
    }
    if x > one {
        x = one;
    }
    x
}

/// Diagonal gains (the chapter's gains are all diagonal). [`super::gains::joint_gains`]
/// derives them from a bandwidth and a damping ratio.
///
/// # Example
/// ```
/// use iqv_models::planar2::Planar2;
/// use iqv_runtime::control::gains::{joint_gains, Design};
/// use iqv_runtime::control::joint::{Gains, Law};
/// use iqv_runtime::nalgebra::SVector;
/// let arm = Planar2::default();
/// let q_ref = SVector::from([0.2, 0.4]);
/// // From a bandwidth and a damping ratio, scaled by the inertia at q_ref:
/// let gains = joint_gains(&arm, Law::Classical, Law::Classical.default_ordering(), &q_ref, &Design::new(30.0, 1.0))?;
/// assert_eq!(gains.slope, SVector::<f64, 2>::repeat(30.0));
/// // Or by hand (the classical law ignores kp):
/// let by_hand = Gains { kd: SVector::from([20.0, 5.0]), slope: SVector::repeat(10.0), kp: SVector::zeros() };
/// # let _ = by_hand;
/// # Ok::<(), iqv_runtime::control::ControlError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains<const N: usize, S: Real = f64> {
    /// Velocity gain `k_D` on the sliding variable (torque per rad/s for the classical law, per
    /// quasi-velocity for the others: see the module table).
    pub kd: SVector<S, N>,
    /// Slope `Λ` [1/s] of the sliding surface `s = ė + Λe` (was `lambda`).
    pub slope: SVector<S, N>,
    /// Position gain; ignored by the classical law.
    pub kp: SVector<S, N>,
}

impl<const N: usize, S: Real> Gains<N, S> {
    /// The same gains in scalar `T` (each value rounded once, exact when widening).
    #[must_use]
    pub fn cast<T: Real>(&self) -> Gains<N, T> {
        Gains {
            kd: cast(&self.kd),
            slope: cast(&self.slope),
            kp: cast(&self.kp),
        }
    }
}

/// What the last step computed, for logs and plots.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diagnostics<const N: usize, S: Real = f64> {
    pub e: SVector<S, N>,
    pub s: SVector<S, N>,
    pub tau: SVector<S, N>,
    /// `N_k` (GVC, NGVC) or `D_k` (NQV); the GVC `N_k` for the classical law.
    pub pivots: SVector<S, N>,
    /// `Φ` (NGVC), `Φ_Q` (NQV), `Lᵀ` (GVC and classical).
    pub factor: SMatrix<S, N, N>,
    /// `ν = Lᵀ q̇` (GVC, classical) or `ϑ = Φ q̇` (NQV, NGVC).
    pub quasi_velocity: SVector<S, N>,
    /// Kinetic energy per quasi-velocity: `½ N_k ν_k²` or `½ ϑ_k²`.
    pub energy_split: SVector<S, N>,
    pub kinetic_energy: S,
    /// The law's Lyapunov function (see the module table).
    pub lyapunov: S,
}

impl<const N: usize, S: Real> Default for Diagnostics<N, S> {
    fn default() -> Self {
        Diagnostics {
            e: SVector::zeros(),
            s: SVector::zeros(),
            tau: SVector::zeros(),
            pivots: SVector::zeros(),
            factor: SMatrix::zeros(),
            quasi_velocity: SVector::zeros(),
            energy_split: SVector::zeros(),
            kinetic_energy: S::zero(),
            lyapunov: S::zero(),
        }
    }
}

/// A joint-space sliding-mode controller tracking `trajectory` with the generated `model`.
///
/// # Example
/// ```
/// use iqv_models::puma560::Puma560;
/// use iqv_runtime::control::gains::{disturbance_bound, Design};
/// use iqv_runtime::control::joint::{GvcWeighting, JointController, Law};
/// use iqv_runtime::control::Controller;
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::trajectory::Quintic;
///
/// let puma = Puma560::default();
/// let start = SVector::from([0.0, -0.6, 0.5, 0.0, 0.4, 0.0]);
/// let goal = SVector::from([0.8, 0.2, -0.3, 0.8, -0.4, 0.8]);
/// let traj = Quintic::new(start, goal, 1.5)?;
/// // Gains for a 1 ms loop, and a boundary layer against a 20 % model error.
/// let design = Design::for_sample_time(1e-3);
/// let d = disturbance_bound(&puma, &start, 0.2, &SVector::repeat(3.0))?;
/// let law = Law::Gvc(GvcWeighting::R1);
/// let mut ctl = JointController::from_design(&puma, traj, law, &start, &design, Some((&d, 0.5)))?;
/// let tau = ctl.torque(0.0, &start, &SVector::zeros())?;
/// assert!(tau.iter().all(|t| t.is_finite()));
/// assert!(ctl.last().kinetic_energy == 0.0); // at rest
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug)]
pub struct JointController<'a, const N: usize, M, T, S: Real = f64> {
    pub model: &'a M,
    pub trajectory: T,
    pub law: Law,
    pub gains: Gains<N, S>,
    pub form: Form,
    pub switching: Switching<N, S>,
    /// Add the model's friction at the reference velocity, `F(q̇_r)` (default on).
    pub friction_compensation: bool,
    /// Elimination order; `None` = the law's own ([`Law::default_ordering`]).
    pub ordering: Option<Ordering>,
    last: Diagnostics<N, S>,
}

impl<'a, const N: usize, M, T, S: Real> JointController<'a, N, M, T, S>
where
    M: Dynamics<N, S> + CoriolisMatrix<N, S> + MassMatrixDot<N, S> + Factorizations<N, S>,
    T: Trajectory<N>,
{
    /// A controller with the gains of [`super::gains::joint_gains`] for `design` at `q_ref`
    /// (in the law's own elimination order) and, if `disturbance` is given, the boundary layer
    /// of [`super::gains::boundary_layer`] against it with margin `margin`.
    ///
    /// # Errors
    /// As [`super::gains::joint_gains`] and [`super::gains::boundary_layer`].
    pub fn from_design(
        model: &'a M,
        trajectory: T,
        law: Law,
        q_ref: &SVector<S, N>,
        design: &super::gains::Design,
        disturbance: Option<(&SVector<S, N>, f64)>,
    ) -> Result<Self, ControlError> {
        let gains = super::gains::joint_gains(model, law, law.default_ordering(), q_ref, design)?;
        let mut c = Self::new(model, trajectory, law, gains);
        if let Some((d, margin)) = disturbance {
            c.switching = super::gains::boundary_layer(model, law, q_ref, design, d, margin)?;
        }
        Ok(c)
    }

    /// A controller in torque form without switching term.
    pub fn new(model: &'a M, trajectory: T, law: Law, gains: Gains<N, S>) -> Self {
        JointController {
            model,
            trajectory,
            law,
            gains,
            form: Form::Torque,
            switching: Switching::None,
            friction_compensation: true,
            ordering: None,
            last: Diagnostics::default(),
        }
    }

    /// The elimination order in use.
    pub fn ordering(&self) -> Ordering {
        self.ordering.unwrap_or(self.law.default_ordering())
    }

    /// The fixed-rate step's state for this controller's settings ([`super::step`]).
    pub fn step_state(&self) -> JointStep<N, S> {
        JointStep {
            law: self.law,
            gains: self.gains,
            switching: self.switching,
            friction_compensation: self.friction_compensation,
            ordering: self.ordering(),
            last: StepRecord::default(),
        }
    }

    /// The quantities of the last step.
    pub fn last(&self) -> &Diagnostics<N, S> {
        &self.last
    }

    /// One control step in the model's scalar `S` (the trajectory is sampled in `f64` and
    /// rounded, so `t` keeps its resolution); also fills [`JointController::last`]. In torque
    /// form the torque is the fixed-rate step's ([`super::step`], the same code).
    pub fn step(
        &mut self,
        t: f64,
        q: &SVector<S, N>,
        qd: &SVector<S, N>,
    ) -> Result<SVector<S, N>, ControlError> {
        super::check::scalar("t", t)?;
        let r = self.trajectory.sample(t).cast::<S>();
        let mut st = self.step_state();
        let tm = step::terms(self.model, &st, q, qd, &r)?;
        let (e, s, mm) = (tm.e, tm.s, tm.mm);
        let g = &self.gains;
        let kd = SMatrix::from_diagonal(&g.kd);

        // `x * ½`, not `½ * x` (no scalar-times-matrix for generic `S`): the same product.
        let half = S::of(0.5);
        let mut d = Diagnostics {
            e,
            s,
            ..Diagnostics::default()
        };
        let tau = match self.law {
            Law::Classical | Law::Gvc(_) => {
                // The classical law factors too, for the diagnostics only.
                let f = step::gvc_factor(self.model, st.ordering, &mm)?;
                let lt = f.l.transpose();
                let n = SMatrix::from_diagonal(&f.d);
                let nu = lt * qd;
                d.pivots = f.d;
                d.factor = lt;
                d.quasi_velocity = nu;
                d.energy_split = f.d.component_mul(&nu.component_mul(&nu)) * half;
                let xi = lt * s;
                match self.law {
                    Law::Gvc(w) => {
                        let weight = step::gvc_weight(w, &g.kd, &f);
                        d.lyapunov =
                            xi.dot(&(n * xi)) * half + e.dot(&g.kp.component_mul(&e)) * half;
                        match self.form {
                            Form::Torque => step::gvc_torque(&tm, &f, &weight),
                            Form::QuasiVelocity => self.gvc_quasi_velocity(
                                q,
                                qd,
                                &mm,
                                &tm.c,
                                &f,
                                &tm.qd_r,
                                &tm.qdd_r,
                                &(tm.grav + tm.fric),
                                &(weight * xi),
                                &tm.kp_e,
                            )?,
                        }
                    }
                    _ => {
                        d.lyapunov = s.dot(&(mm * s)) * half;
                        step::classical_torque(&st, &tm)
                    }
                }
            }
            Law::Nqv | Law::Ngvc => {
                let (phi, pivots) = step::normalized_factor(self.model, st.ordering, &mm)?;
                let theta = phi * qd;
                let zeta = phi * s;
                d.pivots = pivots;
                d.factor = phi;
                d.quasi_velocity = theta;
                d.energy_split = theta.component_mul(&theta) * half;
                d.lyapunov = zeta.dot(&zeta) * half + e.dot(&g.kp.component_mul(&e)) * half;
                match self.form {
                    Form::Torque => step::normalized_torque(&st, &tm, &phi),
                    Form::QuasiVelocity => {
                        let phid = self.normalized_factor_rate(q, qd, &mm, &phi)?;
                        let phi_inv = super::check::inverse("factor Φ", phi)?;
                        let phi_inv_t = phi_inv.transpose();
                        // ε = ϑ̇_r + C_ϑ ϑ_r + Φ⁻ᵀ(G + F) + k_D ζ + Φ⁻ᵀ k_P e, τ = Φᵀ ε
                        let (qd_r, qdd_r) = (tm.qd_r, tm.qdd_r);
                        let theta_r = phi * qd_r;
                        let theta_r_dot = phid * qd_r + phi * qdd_r;
                        let c_theta = phi_inv_t * tm.c * phi_inv - phid * phi_inv;
                        let eps = theta_r_dot
                            + c_theta * theta_r
                            + phi_inv_t * (tm.grav + tm.fric)
                            + kd * zeta
                            + phi_inv_t * tm.kp_e;
                        phi.transpose() * eps
                    }
                }
            }
        };
        let tau = step::finish(&mut st, &tm, tau, d.pivots, d.factor)?;
        d.tau = tau;
        d.kinetic_energy = qd.dot(&(mm * qd)) * half;
        self.last = d;
        Ok(tau)
    }

    /// `Φ̇` of the normalized factor `Φ` (`step::normalized_factor`).
    fn normalized_factor_rate(
        &self,
        q: &SVector<S, N>,
        qd: &SVector<S, N>,
        mm: &SMatrix<S, N, N>,
        phi: &SMatrix<S, N, N>,
    ) -> Result<SMatrix<S, N, N>, ControlError> {
        let md = self.model.mass_matrix_dot(q, qd);
        let mut out = SMatrix::zeros();
        if self.ordering() == Ordering::FromTip {
            // Φ_Q = D^½ W  ⇒  Φ̇_Q = ½ D^-½ Ḋ W + D^½ Ẇ
            let mut f = Ldlt::default();
            self.model.ldlt_from_tip_into(mm, &mut f)?;
            let mut fd = Ldlt::default();
            self.model.ldlt_from_tip_dot_into(&f, &md, &mut fd);
            let sqrt_d = f.d.map(S::root);
            let half = fd.d.component_div(&sqrt_d) * S::of(0.5);
            out = SMatrix::from_diagonal(&half) * f.l + SMatrix::from_diagonal(&sqrt_d) * fd.l;
        } else {
            self.model.cholesky_upper_dot_into(phi, &md, &mut out);
        }
        Ok(out)
    }

    /// GVC torque through `π = N ν̇_r + C_ν ν_r + Υᵀ(G + F) + W ξ + Υᵀ k_P e`, `τ = L π`.
    #[allow(clippy::too_many_arguments)]
    fn gvc_quasi_velocity(
        &self,
        q: &SVector<S, N>,
        qd: &SVector<S, N>,
        mm: &SMatrix<S, N, N>,
        c: &SMatrix<S, N, N>,
        f: &Ldlt<N, S>,
        qd_r: &SVector<S, N>,
        qdd_r: &SVector<S, N>,
        g_f: &SVector<S, N>,
        w_xi: &SVector<S, N>,
        kp_e: &SVector<S, N>,
    ) -> Result<SVector<S, N>, ControlError> {
        let md = self.model.mass_matrix_dot(q, qd);
        let mut fd = Ldlt::default();
        match self.ordering() {
            Ordering::FromBase => self.model.ldlt_from_base_dot_into(f, &md, &mut fd),
            Ordering::FromTip => {
                // The tip kernels work on (W, D) = (Lᵀ, N).
                let w = Ldlt {
                    l: f.l.transpose(),
                    d: f.d,
                };
                self.model.ldlt_from_tip_dot_into(&w, &md, &mut fd);
                fd.l = fd.l.transpose();
            }
        }
        let lt = f.l.transpose();
        // Υ = L⁻ᵀ, Υ̇ = −Υ L̇ᵀ Υ, C_ν = Υᵀ (C Υ + M Υ̇)
        let upsilon = super::check::inverse("factor Lᵀ", lt)?;
        let upsilon_dot = -(upsilon * fd.l.transpose() * upsilon);
        let c_nu = upsilon.transpose() * (c * upsilon + mm * upsilon_dot);
        let nu_r = lt * qd_r;
        let nu_r_dot = fd.l.transpose() * qd_r + lt * qdd_r;
        let n = SMatrix::from_diagonal(&f.d);
        let pi = n * nu_r_dot + c_nu * nu_r + upsilon.transpose() * (g_f + kp_e) + w_xi;
        Ok(f.l * pi)
    }
}

/// The `f64` boundary: `q`, `q̇` rounded to `S`, the torque widened (both the identity for
/// `f64`).
impl<const N: usize, M, T, S: Real> Controller<N> for JointController<'_, N, M, T, S>
where
    M: Dynamics<N, S> + CoriolisMatrix<N, S> + MassMatrixDot<N, S> + Factorizations<N, S>,
    T: Trajectory<N>,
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
        let pivot = match self.ordering() {
            Ordering::FromTip => "D",
            Ordering::FromBase => "N",
        };
        let qv = match self.law {
            Law::Nqv | Law::Ngvc => "theta",
            _ => "nu",
        };
        for i in 0..N.min(DIGITS.len()) {
            for (prefix, v) in [
                ("e", d.e[i]),
                ("s", d.s[i]),
                (pivot, d.pivots[i]),
                (qv, d.quasi_velocity[i]),
                ("K", d.energy_split[i]),
            ] {
                sink(name.set(prefix, DIGITS[i]), v.wide());
            }
        }
        // The factor's triangle (upper for Lᵀ and Φ, lower for Φ_Q), so the columns are the
        // same at every step.
        super::log_factor(sink, &d.factor, self.ordering() == Ordering::FromTip);
        // (The simulation log has the kinetic energy as `T`.)
        sink("lyapunov", d.lyapunov.wide());
    }
}
