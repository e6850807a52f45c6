//! Joint-space sliding-mode controllers: classical Slotine–Li and the inertial-quasi-velocity
//! family of Herman (GVC, NQV, NGVC), in torque form and in quasi-velocity form.
//!
//! Conventions (Herman 2011 as reconstructed in the IQV note): `e = q_d − q`,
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

use super::{ControlError, Controller};
use crate::factor::{Factorizations, Ldlt};
use crate::math::sqrt;
use crate::model::{CoriolisMatrix, Dynamics, MassMatrixDot};
use crate::trajectory::Trajectory;
use nalgebra::{SMatrix, SVector};

/// Velocity-gain weighting of the GVC law (open in the source, see the IQV note §4.6).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GvcWeighting {
    /// `K_v = L k_D Lᵀ` (π = … + k_D ξ). Default: matches "GVC torques ≈ CL torques" (C5).
    #[default]
    R1,
    /// `K_v = L N k_D Lᵀ` (π = … + N k_D ξ); equals the NGVC gain for scalar `k_D`.
    R2,
}

/// Which control law.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Law {
    /// Slotine–Li (28): `K_v = k_D`, no position term.
    Classical,
    /// Generalized velocity components (30), `M = L N Lᵀ` from the base.
    Gvc(GvcWeighting),
    /// Normalized quasi-velocities (42), `M = Wᵀ D W` from the tip.
    Nqv,
    /// Normalized GVC, `M = ΦᵀΦ` (upper Cholesky).
    Ngvc,
}

/// Which end the triangular elimination of `M` starts from.
///
/// The factorization is unique once this is fixed; running it from the other end is the same
/// algorithm with the joints numbered the other way round (the IQV note's mirror property and
/// its open question E7 on Herman's numbering). With `FromTip` the GVC law uses `M = Wᵀ D W`
/// (`L = Wᵀ`), and the normalized laws use `Φ_Q = D^½ W`, which makes NQV and NGVC the same
/// law from opposite ends.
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
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Form {
    /// `τ = M q̈_r + C q̇_r + G + F + K_v s + k_P e`: cheapest.
    #[default]
    Torque,
    /// Through the quasi-velocity equations of motion and the factor rates.
    QuasiVelocity,
}

/// Optional discontinuous term `τ_switch = −K·sgn(−s)`, i.e. `+K sgn(s)` (it pushes `s` to 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Switching<const N: usize> {
    None,
    /// `K_i sgn(s_i)`.
    Sign {
        gain: SVector<f64, N>,
    },
    /// `K_i sat(s_i / φ_i)`: a boundary layer of width `φ_i` around the sliding surface.
    Saturation {
        gain: SVector<f64, N>,
        width: SVector<f64, N>,
    },
}

/// Diagonal gains (the chapter's gains are all diagonal). [`super::gains::joint_gains`]
/// derives them from a bandwidth and a damping ratio.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains<const N: usize> {
    /// Velocity gain `k_D` on the sliding variable (torque per rad/s for the classical law, per
    /// quasi-velocity for the others: see the module table).
    pub kd: SVector<f64, N>,
    /// Slope `Λ` [1/s] of the sliding surface `s = ė + Λe` (was `lambda`).
    pub slope: SVector<f64, N>,
    /// Position gain; ignored by the classical law.
    pub kp: SVector<f64, N>,
}

/// What the last step computed, for logs and plots.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diagnostics<const N: usize> {
    pub e: SVector<f64, N>,
    pub s: SVector<f64, N>,
    pub tau: SVector<f64, N>,
    /// `N_k` (GVC, NGVC) or `D_k` (NQV); the GVC `N_k` for the classical law.
    pub pivots: SVector<f64, N>,
    /// `Φ` (NGVC), `Φ_Q` (NQV), `Lᵀ` (GVC and classical).
    pub factor: SMatrix<f64, N, N>,
    /// `ν = Lᵀ q̇` (GVC, classical) or `ϑ = Φ q̇` (NQV, NGVC).
    pub quasi_velocity: SVector<f64, N>,
    /// Kinetic energy per quasi-velocity: `½ N_k ν_k²` or `½ ϑ_k²`.
    pub energy_split: SVector<f64, N>,
    pub kinetic_energy: f64,
    /// The law's Lyapunov function (see the module table).
    pub lyapunov: f64,
}

impl<const N: usize> Default for Diagnostics<N> {
    fn default() -> Self {
        Diagnostics {
            e: SVector::zeros(),
            s: SVector::zeros(),
            tau: SVector::zeros(),
            pivots: SVector::zeros(),
            factor: SMatrix::zeros(),
            quasi_velocity: SVector::zeros(),
            energy_split: SVector::zeros(),
            kinetic_energy: 0.0,
            lyapunov: 0.0,
        }
    }
}

/// A joint-space sliding-mode controller tracking `trajectory` with the generated `model`.
#[derive(Clone, Debug)]
pub struct JointController<'a, const N: usize, M, T> {
    pub model: &'a M,
    pub trajectory: T,
    pub law: Law,
    pub gains: Gains<N>,
    pub form: Form,
    pub switching: Switching<N>,
    /// Add the model's friction at the reference velocity, `F(q̇_r)` (default on).
    pub friction_compensation: bool,
    /// Elimination order; `None` = the law's own ([`Law::default_ordering`]).
    pub ordering: Option<Ordering>,
    last: Diagnostics<N>,
}

impl<'a, const N: usize, M, T> JointController<'a, N, M, T>
where
    M: Dynamics<N> + CoriolisMatrix<N> + MassMatrixDot<N> + Factorizations<N>,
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
        q_ref: &SVector<f64, N>,
        design: &super::gains::Design,
        disturbance: Option<(&SVector<f64, N>, f64)>,
    ) -> Result<Self, ControlError> {
        let gains = super::gains::joint_gains(model, law, law.default_ordering(), q_ref, design)?;
        let mut c = Self::new(model, trajectory, law, gains);
        if let Some((d, margin)) = disturbance {
            c.switching = super::gains::boundary_layer(model, law, q_ref, design, d, margin)?;
        }
        Ok(c)
    }

    /// A controller in torque form without switching term.
    pub fn new(model: &'a M, trajectory: T, law: Law, gains: Gains<N>) -> Self {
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

    /// `(L, N)` with `M = L N Lᵀ` in the chosen order (`L = Wᵀ` from the tip).
    fn gvc_factor(&self, mm: &SMatrix<f64, N, N>) -> Result<Ldlt<N>, ControlError> {
        let mut f = Ldlt::default();
        match self.ordering() {
            Ordering::FromBase => self.model.ldlt_from_base_into(mm, &mut f)?,
            Ordering::FromTip => {
                self.model.ldlt_from_tip_into(mm, &mut f)?;
                f.l = f.l.transpose();
            }
        }
        Ok(f)
    }

    /// The quantities of the last step.
    pub fn last(&self) -> &Diagnostics<N> {
        &self.last
    }

    /// One control step; also fills [`JointController::last`].
    pub fn step(
        &mut self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, ControlError> {
        super::check::state(t, q, qd)?;
        let r = self.trajectory.sample(t);
        super::check::joints("reference q_d", &r.q)?;
        super::check::joints("reference qd_d", &r.qd)?;
        super::check::joints("reference qdd_d", &r.qdd)?;
        let g = &self.gains;
        let e = r.q - q;
        let ed = r.qd - qd;
        let qd_r = r.qd + g.slope.component_mul(&e);
        let qdd_r = r.qdd + g.slope.component_mul(&ed);
        let s = qd_r - qd;

        let m = self.model;
        let (mut mm, mut c, mut grav) = (SMatrix::zeros(), SMatrix::zeros(), SVector::zeros());
        m.joint_space_terms_into(q, qd, &mut mm, &mut c, &mut grav);
        let fric = if self.friction_compensation {
            m.friction(&qd_r)
        } else {
            SVector::zeros()
        };
        let kd = SMatrix::from_diagonal(&g.kd);
        let kp_e = match self.law {
            Law::Classical => SVector::zeros(),
            _ => g.kp.component_mul(&e),
        };
        let feedforward = mm * qdd_r + c * qd_r + grav + fric;

        let mut d = Diagnostics {
            e,
            s,
            ..Diagnostics::default()
        };
        let tau = match self.law {
            Law::Classical | Law::Gvc(_) => {
                let f = self.gvc_factor(&mm)?;
                let lt = f.l.transpose();
                let n = SMatrix::from_diagonal(&f.d);
                let nu = lt * qd;
                d.pivots = f.d;
                d.factor = lt;
                d.quasi_velocity = nu;
                d.energy_split = 0.5 * f.d.component_mul(&nu.component_mul(&nu));
                let xi = lt * s;
                let weight = match self.law {
                    Law::Gvc(GvcWeighting::R2) => n * kd,
                    _ => kd,
                };
                match self.law {
                    Law::Classical => {
                        d.lyapunov = 0.5 * s.dot(&(mm * s));
                        feedforward + kd * s
                    }
                    _ => {
                        d.lyapunov = 0.5 * xi.dot(&(n * xi)) + 0.5 * e.dot(&g.kp.component_mul(&e));
                        match self.form {
                            Form::Torque => feedforward + f.l * weight * xi + kp_e,
                            Form::QuasiVelocity => self.gvc_quasi_velocity(
                                q,
                                qd,
                                &mm,
                                &c,
                                &f,
                                &qd_r,
                                &qdd_r,
                                &(grav + fric),
                                &(weight * xi),
                                &kp_e,
                            )?,
                        }
                    }
                }
            }
            Law::Nqv | Law::Ngvc => {
                let (phi, pivots) = self.normalized_factor(&mm)?;
                let theta = phi * qd;
                let zeta = phi * s;
                d.pivots = pivots;
                d.factor = phi;
                d.quasi_velocity = theta;
                d.energy_split = 0.5 * theta.component_mul(&theta);
                d.lyapunov = 0.5 * zeta.dot(&zeta) + 0.5 * e.dot(&g.kp.component_mul(&e));
                match self.form {
                    Form::Torque => feedforward + phi.transpose() * (kd * zeta) + kp_e,
                    Form::QuasiVelocity => {
                        let phid = self.normalized_factor_rate(q, qd, &mm, &phi)?;
                        let phi_inv = super::check::inverse("factor Φ", phi)?;
                        let phi_inv_t = phi_inv.transpose();
                        // ε = ϑ̇_r + C_ϑ ϑ_r + Φ⁻ᵀ(G + F) + k_D ζ + Φ⁻ᵀ k_P e, τ = Φᵀ ε
                        let theta_r = phi * qd_r;
                        let theta_r_dot = phid * qd_r + phi * qdd_r;
                        let c_theta = phi_inv_t * c * phi_inv - phid * phi_inv;
                        let eps = theta_r_dot
                            + c_theta * theta_r
                            + phi_inv_t * (grav + fric)
                            + kd * zeta
                            + phi_inv_t * kp_e;
                        phi.transpose() * eps
                    }
                }
            }
        };
        let switching = self.switching_term(&s);
        let feedback = tau - feedforward;
        let tau = tau + switching;
        super::check::terms(
            &[
                ("torque: feedforward M q̈_r + C q̇_r + G + F", &feedforward),
                ("torque: feedback K_v s + k_P e", &feedback),
                ("torque: switching term", &switching),
            ],
            &tau,
        )?;
        d.tau = tau;
        d.kinetic_energy = 0.5 * qd.dot(&(mm * qd));
        self.last = d;
        Ok(tau)
    }

    /// `(Φ, pivots)` of the normalized law: NQV `Φ_Q = D^½ W`, NGVC the upper Cholesky factor.
    fn normalized_factor(
        &self,
        mm: &SMatrix<f64, N, N>,
    ) -> Result<(SMatrix<f64, N, N>, SVector<f64, N>), ControlError> {
        if self.ordering() == Ordering::FromTip {
            let mut f = Ldlt::default();
            self.model.ldlt_from_tip_into(mm, &mut f)?;
            let sqrt_d = f.d.map(sqrt);
            Ok((SMatrix::from_diagonal(&sqrt_d) * f.l, f.d))
        } else {
            let mut phi = SMatrix::zeros();
            self.model.cholesky_upper_into(mm, &mut phi)?;
            Ok((phi, phi.diagonal().map(|x| x * x)))
        }
    }

    /// `Φ̇` of [`Self::normalized_factor`].
    fn normalized_factor_rate(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        mm: &SMatrix<f64, N, N>,
        phi: &SMatrix<f64, N, N>,
    ) -> Result<SMatrix<f64, N, N>, ControlError> {
        let md = self.model.mass_matrix_dot(q, qd);
        let mut out = SMatrix::zeros();
        if self.ordering() == Ordering::FromTip {
            // Φ_Q = D^½ W  ⇒  Φ̇_Q = ½ D^-½ Ḋ W + D^½ Ẇ
            let mut f = Ldlt::default();
            self.model.ldlt_from_tip_into(mm, &mut f)?;
            let mut fd = Ldlt::default();
            self.model.ldlt_from_tip_dot_into(&f, &md, &mut fd);
            let sqrt_d = f.d.map(sqrt);
            let half = fd.d.component_div(&sqrt_d) * 0.5;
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
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        mm: &SMatrix<f64, N, N>,
        c: &SMatrix<f64, N, N>,
        f: &Ldlt<N>,
        qd_r: &SVector<f64, N>,
        qdd_r: &SVector<f64, N>,
        g_f: &SVector<f64, N>,
        w_xi: &SVector<f64, N>,
        kp_e: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, ControlError> {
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

    fn switching_term(&self, s: &SVector<f64, N>) -> SVector<f64, N> {
        match &self.switching {
            Switching::None => SVector::zeros(),
            Switching::Sign { gain } => gain.component_mul(&s.map(crate::math::sign)),
            Switching::Saturation { gain, width } => {
                let sat = s.zip_map(width, |si, w| (si / w).clamp(-1.0, 1.0));
                gain.component_mul(&sat)
            }
        }
    }
}

impl<const N: usize, M, T> Controller<N> for JointController<'_, N, M, T>
where
    M: Dynamics<N> + CoriolisMatrix<N> + MassMatrixDot<N> + Factorizations<N>,
    T: Trajectory<N>,
{
    fn torque(
        &mut self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, ControlError> {
        self.step(t, q, qd)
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
                sink(name.set(prefix, DIGITS[i]), v);
            }
        }
        // The factor's triangle (upper for Lᵀ and Φ, lower for Φ_Q), so the columns are the
        // same at every step.
        super::log_factor(sink, &d.factor, self.ordering() == Ordering::FromTip);
        // (The simulation log has the kinetic energy as `T`.)
        sink("lyapunov", d.lyapunov);
    }
}
