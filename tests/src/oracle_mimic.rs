//! The independent oracle for models with mimic joints: the full [`Oracle`] over every joint
//! (mimic joints included, as independent joints), reduced by its own incidence.
//!
//! A mimic joint `j` of joint `k` has `q_j = a·q_k + b`, so the joint positions are
//! `q = A q_r + b` with `A` the constant `N × R` incidence (`A_jc = a`, one nonzero per row) and
//! the velocities `A q̇_r`. The reduced quantities follow from the principle of virtual work:
//! `M_r = AᵀMA`, `C_r q̇_r = Aᵀ(C q̇)`, `G_r = AᵀG`, `τ_r = Aᵀτ`, `F_r = AᵀF(A q̇_r)`; the
//! energies and poses are the full ones at the joint positions. It reads only the
//! [`NumericModel`] (its `mimic` entries), nothing of the compiler's reduction.

use crate::oracle::Oracle;
use iqv_compiler::model::NumericModel;
use nalgebra::{Cholesky, Matrix3, SMatrix, SVector, Vector3};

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
        let independent: Vec<usize> = (0..model.joints.len())
            .filter(|&j| model.joints[j].mimic.is_none())
            .collect();
        if independent.len() != R {
            return Err(format!(
                "model `{}` has {} independent joints, the oracle was instantiated for {R}",
                model.name,
                independent.len()
            ));
        }
        let mut a = SMatrix::<f64, N, R>::zeros();
        let mut b = SVector::<f64, N>::zeros();
        for (j, joint) in model.joints.iter().enumerate() {
            let (k, mult, off) = joint.mimic.unwrap_or((j, 1.0, 0.0));
            let c = independent.iter().position(|&i| i == k).ok_or_else(|| {
                format!(
                    "joint `{}` mimics a joint that is no coordinate",
                    joint.name
                )
            })?;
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
