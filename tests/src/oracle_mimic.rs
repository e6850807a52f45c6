//! The independent oracle for models with mimic joints: the full [`Oracle`] over every joint
//! (mimic joints included, as independent joints), reduced by its own incidence.
//!
//! A mimic joint `j` of joint `k` has `q_j = a·q_k + b`, so the joint positions are
//! `q = A q_r + b` with `A` the constant `N × R` incidence (`A_jc = a`, one nonzero per row) and
//! the velocities `A q̇_r`. The reduced quantities follow from the principle of virtual work:
//! `M_r = AᵀMA`, `C_r q̇_r = Aᵀ(C q̇)`, `G_r = AᵀG`, `τ_r = Aᵀτ`, `F_r = AᵀF(A q̇_r)`; the
//! energies and poses are the full ones at the joint positions. It reads only the
//! [`NumericModel`] (its `mimic` entries), nothing of the compiler's reduction.
//!
//! [`FloatingReduced`] is the same on a floating base, over the free-flyer
//! [`FloatingOracle`]: `v = L v_r` with `L = diag(I₆, A)`, `q = [q_r base 7 | A q_r joints + b]`,
//! and the reduced quantities `LᵀML`, `Lᵀ(C v)`, `LᵀG`, `Lᵀτ`, frame Jacobians `J L`.

use crate::oracle::Oracle;
use crate::oracle_floating::FloatingOracle;
use iqv_compiler::model::NumericModel;
use nalgebra::{Cholesky, Matrix3, SMatrix, SVector, Vector3};

/// For each joint, its coordinate (index among the independent joints), multiplier and offset.
type Rows = Vec<(usize, f64, f64)>;

/// The [`Rows`] of `model` and the number of coordinates.
fn incidence(model: &NumericModel) -> Result<(Rows, usize), String> {
    let independent: Vec<usize> = (0..model.joints.len())
        .filter(|&j| model.joints[j].mimic.is_none())
        .collect();
    let rows = (model.joints.iter().enumerate())
        .map(|(j, joint)| {
            let (k, mult, off) = joint.mimic.unwrap_or((j, 1.0, 0.0));
            let c = independent.iter().position(|&i| i == k).ok_or_else(|| {
                format!(
                    "joint `{}` mimics a joint that is no coordinate",
                    joint.name
                )
            })?;
            Ok((c, mult, off))
        })
        .collect::<Result<Vec<_>, String>>()?;
    Ok((rows, independent.len()))
}

/// The full oracle of `N` joints and the reduction to `R` coordinates.
#[derive(Clone, Debug)]
pub struct Reduced<const N: usize, const R: usize> {
    pub full: Oracle<N>,
    /// `q = a·q_r + b`.
    pub a: SMatrix<f64, N, R>,
    pub b: SVector<f64, N>,
}

impl<const N: usize, const R: usize> Reduced<N, R> {
    /// Fails when the model does not have `N` joints of which `R` are independent, or when a
    /// mimic joint follows a joint that is itself a mimic joint.
    pub fn new(model: &NumericModel) -> Result<Self, String> {
        let full = Oracle::<N>::new(model)?;
        let (rows, r) = incidence(model)?;
        if r != R {
            return Err(format!(
                "model `{}` has {r} independent joints, the oracle was instantiated for {R}",
                model.name
            ));
        }
        let mut a = SMatrix::<f64, N, R>::zeros();
        let mut b = SVector::<f64, N>::zeros();
        for (j, &(c, mult, off)) in rows.iter().enumerate() {
            a[(j, c)] = mult;
            b[j] = off;
        }
        Ok(Reduced { full, a, b })
    }

    /// The joint positions `A q_r + b`.
    pub fn joint_q(&self, q: &SVector<f64, R>) -> SVector<f64, N> {
        self.a * q + self.b
    }

    /// The joint velocities (or accelerations) `A q̇_r`.
    pub fn joint_rate(&self, qd: &SVector<f64, R>) -> SVector<f64, N> {
        self.a * qd
    }

    pub fn mass_matrix(&self, q: &SVector<f64, R>) -> SMatrix<f64, R, R> {
        self.a.transpose() * self.full.mass_matrix(&self.joint_q(q)) * self.a
    }

    pub fn gravity(&self, q: &SVector<f64, R>) -> SVector<f64, R> {
        self.a.transpose() * self.full.gravity(&self.joint_q(q))
    }

    /// `C_r(q, q̇) q̇`.
    pub fn coriolis(&self, q: &SVector<f64, R>, qd: &SVector<f64, R>) -> SVector<f64, R> {
        self.a.transpose() * self.full.coriolis(&self.joint_q(q), &self.joint_rate(qd))
    }

    pub fn friction(&self, qd: &SVector<f64, R>) -> SVector<f64, R> {
        self.a.transpose() * self.full.friction(&self.joint_rate(qd))
    }

    /// Rigid-body inverse dynamics, without friction.
    pub fn inverse_dynamics(
        &self,
        q: &SVector<f64, R>,
        qd: &SVector<f64, R>,
        qdd: &SVector<f64, R>,
    ) -> SVector<f64, R> {
        let (qj, qdj, qddj) = (self.joint_q(q), self.joint_rate(qd), self.joint_rate(qdd));
        self.a.transpose() * self.full.inverse_dynamics(&qj, &qdj, &qddj)
    }

    pub fn kinetic_energy(&self, q: &SVector<f64, R>, qd: &SVector<f64, R>) -> f64 {
        (self.full).kinetic_energy(&self.joint_q(q), &self.joint_rate(qd))
    }

    pub fn potential_energy(&self, q: &SVector<f64, R>) -> f64 {
        self.full.potential_energy(&self.joint_q(q))
    }

    /// World pose of every link frame (mimic joints' links included).
    pub fn link_poses(&self, q: &SVector<f64, R>) -> [(Matrix3<f64>, Vector3<f64>); N] {
        self.full.link_poses(&self.joint_q(q))
    }

    /// `q̈_r` from `M_r q̈_r = τ_r − C_r q̇_r − G_r − F_r`, or `None` if `M_r` is not positive
    /// definite.
    pub fn forward_dynamics(
        &self,
        q: &SVector<f64, R>,
        qd: &SVector<f64, R>,
        tau: &SVector<f64, R>,
    ) -> Option<SVector<f64, R>> {
        let zero = SVector::<f64, R>::zeros();
        let bias = self.inverse_dynamics(q, qd, &zero) + self.friction(qd);
        Cholesky::new(self.mass_matrix(q)).map(|ch| ch.solve(&(tau - bias)))
    }
}

/// The full free-flyer oracle (`NVF = 6 + joints`, `NQF = NVF + 1`) and the reduction to
/// `NV = 6 + coordinates`, `NQ = NV + 1`.
#[derive(Clone, Debug)]
pub struct FloatingReduced<const NVF: usize, const NQF: usize, const NV: usize, const NQ: usize> {
    pub full: FloatingOracle<NVF, NQF>,
    /// `v = L v_r`.
    pub l: SMatrix<f64, NVF, NV>,
    /// `q = P q_r + b` (the base's seven entries kept, the joints' `A q_r + b`).
    pub p: SMatrix<f64, NQF, NQ>,
    pub b: SVector<f64, NQF>,
}

impl<const NVF: usize, const NQF: usize, const NV: usize, const NQ: usize>
    FloatingReduced<NVF, NQF, NV, NQ>
{
    /// Fails as [`FloatingOracle::new`] does, and when the model does not have `NV − 6`
    /// independent joints (`NQ = NV + 1`).
    pub fn new(model: &NumericModel) -> Result<Self, String> {
        let full = FloatingOracle::<NVF, NQF>::new(model)?;
        let (rows, r) = incidence(model)?;
        if NV != 6 + r || NQ != NV + 1 {
            return Err(format!(
                "model `{}` has {r} independent joints: n_v = {}, the oracle was instantiated for {NV}, {NQ}",
                model.name,
                6 + r
            ));
        }
        let mut l = SMatrix::<f64, NVF, NV>::zeros();
        let mut p = SMatrix::<f64, NQF, NQ>::zeros();
        let mut b = SVector::<f64, NQF>::zeros();
        for k in 0..6 {
            l[(k, k)] = 1.0;
        }
        for k in 0..7 {
            p[(k, k)] = 1.0;
        }
        for (j, &(c, mult, off)) in rows.iter().enumerate() {
            l[(6 + j, 6 + c)] = mult;
            p[(7 + j, 7 + c)] = mult;
            b[7 + j] = off;
        }
        Ok(FloatingReduced { full, l, p, b })
    }

    /// The full configuration `[p_b, quat, A q_r + b]`.
    pub fn full_q(&self, q: &SVector<f64, NQ>) -> SVector<f64, NQF> {
        self.p * q + self.b
    }

    /// The full velocity (or acceleration) `L v_r`.
    pub fn full_v(&self, v: &SVector<f64, NV>) -> SVector<f64, NVF> {
        self.l * v
    }

    pub fn mass_matrix(&self, q: &SVector<f64, NQ>) -> SMatrix<f64, NV, NV> {
        self.l.transpose() * self.full.mass_matrix(&self.full_q(q)) * self.l
    }

    pub fn gravity(&self, q: &SVector<f64, NQ>) -> SVector<f64, NV> {
        self.l.transpose() * self.full.gravity(&self.full_q(q))
    }

    /// `C_r(q, v) v`.
    pub fn coriolis(&self, q: &SVector<f64, NQ>, v: &SVector<f64, NV>) -> SVector<f64, NV> {
        self.l.transpose() * self.full.coriolis(&self.full_q(q), &self.full_v(v))
    }

    pub fn friction(&self, v: &SVector<f64, NV>) -> SVector<f64, NV> {
        self.l.transpose() * self.full.friction(&self.full_v(v))
    }

    /// Rigid-body inverse dynamics, without friction.
    pub fn inverse_dynamics(
        &self,
        q: &SVector<f64, NQ>,
        v: &SVector<f64, NV>,
        vd: &SVector<f64, NV>,
    ) -> SVector<f64, NV> {
        let (qf, vf, vdf) = (self.full_q(q), self.full_v(v), self.full_v(vd));
        self.l.transpose() * self.full.inverse_dynamics(&qf, &vf, &vdf)
    }

    pub fn kinetic_energy(&self, q: &SVector<f64, NQ>, v: &SVector<f64, NV>) -> f64 {
        (self.full).kinetic_energy(&self.full_q(q), &self.full_v(v))
    }

    pub fn potential_energy(&self, q: &SVector<f64, NQ>) -> f64 {
        self.full.potential_energy(&self.full_q(q))
    }

    /// World poses of the root body (first) and of every joint's link frame.
    pub fn body_poses(&self, q: &SVector<f64, NQ>) -> Vec<(Matrix3<f64>, Vector3<f64>)> {
        self.full.body_poses(&self.full_q(q))
    }

    /// Their world-aligned Jacobians over `v_r`: `J L`.
    pub fn body_jacobians(&self, q: &SVector<f64, NQ>) -> Vec<SMatrix<f64, 6, NV>> {
        (self.full.body_jacobians(&self.full_q(q)).into_iter())
            .map(|j| j * self.l)
            .collect()
    }

    /// World poses of the named frames.
    pub fn named_frame_poses(&self, q: &SVector<f64, NQ>) -> Vec<(Matrix3<f64>, Vector3<f64>)> {
        self.full.named_frame_poses(&self.full_q(q))
    }

    /// Their Jacobians over `v_r`: `J L`.
    pub fn named_frame_jacobians(&self, q: &SVector<f64, NQ>) -> Vec<SMatrix<f64, 6, NV>> {
        (self.full.named_frame_jacobians(&self.full_q(q)).into_iter())
            .map(|j| j * self.l)
            .collect()
    }

    /// Their `J̇_r v_r`: `L` is constant, so the full `J̇ v` at `v = L v_r`.
    pub fn named_frame_jdot_v(
        &self,
        q: &SVector<f64, NQ>,
        v: &SVector<f64, NV>,
    ) -> Vec<SVector<f64, 6>> {
        (self.full).named_frame_jdot_v(&self.full_q(q), &self.full_v(v))
    }

    /// `v̇_r` from `M_r v̇_r = τ_r − C_r v − G_r − F_r` (`None` if `M_r` is not positive
    /// definite).
    pub fn forward_dynamics(
        &self,
        q: &SVector<f64, NQ>,
        v: &SVector<f64, NV>,
        tau: &SVector<f64, NV>,
    ) -> Option<SVector<f64, NV>> {
        let bias = self.inverse_dynamics(q, v, &SVector::zeros()) + self.friction(v);
        Cholesky::new(self.mass_matrix(q)).map(|ch| ch.solve(&(tau - bias)))
    }
}
