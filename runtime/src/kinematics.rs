//! Kinematics implemented by generated code: link-frame poses, geometric Jacobians and
//! operational-space task maps `x(q)` with their analytic Jacobians.

use core::fmt;
use nalgebra::{SMatrix, SVector};

/// A frame index that names no link frame of the model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct UnknownFrame(pub usize);

impl fmt::Display for UnknownFrame {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "no link frame with index {}", self.0)
    }
}

impl core::error::Error for UnknownFrame {}

/// Poses and geometric Jacobians of link frames: `frame` indexes `FRAMES`. By default every
/// link frame is generated, in joint order (index = joint index); a model's `generate:` list can
/// name single frames (`frame:<link>`), and then `FRAMES` lists only those, in joint order.
pub trait FrameKinematics<const N: usize> {
    /// The generated link frames' names.
    const FRAMES: &'static [&'static str];

    /// Rotation (columns = frame axes in base coordinates) and origin of frame `frame`.
    fn frame_pose_into(
        &self,
        frame: usize,
        q: &SVector<f64, N>,
        rotation: &mut SMatrix<f64, 3, 3>,
        position: &mut SVector<f64, 3>,
    ) -> Result<(), UnknownFrame>;

    /// Geometric Jacobian of frame `frame`: rows 0–2 map `q̇` to the origin's linear velocity,
    /// rows 3–5 to the angular velocity, both in base coordinates.
    fn frame_jacobian_into(
        &self,
        frame: usize,
        q: &SVector<f64, N>,
        out: &mut SMatrix<f64, 6, N>,
    ) -> Result<(), UnknownFrame>;

    /// The index of a frame by name.
    fn frame_index(name: &str) -> Option<usize> {
        Self::FRAMES.iter().position(|f| *f == name)
    }
}

/// An operational-space task `x = f(q) ∈ ℝᴹ` of an `N`-DOF model.
pub trait TaskMap<const N: usize, const M: usize> {
    /// The task's name.
    const NAME: &'static str;
    /// The coordinate expressions as written in the model.
    const COORDINATES: [&'static str; M];

    /// `x(q)`.
    fn value_into(&self, q: &SVector<f64, N>, out: &mut SVector<f64, M>);
    /// The analytic Jacobian `J = ∂x/∂q`.
    fn jacobian_into(&self, q: &SVector<f64, N>, out: &mut SMatrix<f64, M, N>);
    /// `J̇(q, q̇)`.
    fn jacobian_dot_into(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        out: &mut SMatrix<f64, M, N>,
    );
    /// `J̇(q, q̇) q̇`.
    fn jacobian_dot_qd_into(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        out: &mut SVector<f64, M>,
    );

    /// By-value `x(q)`.
    fn value(&self, q: &SVector<f64, N>) -> SVector<f64, M> {
        let mut out = SVector::zeros();
        self.value_into(q, &mut out);
        out
    }
    /// By-value `J(q)`.
    fn jacobian(&self, q: &SVector<f64, N>) -> SMatrix<f64, M, N> {
        let mut out = SMatrix::zeros();
        self.jacobian_into(q, &mut out);
        out
    }
    /// By-value `J̇(q, q̇)`.
    fn jacobian_dot(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SMatrix<f64, M, N> {
        let mut out = SMatrix::zeros();
        self.jacobian_dot_into(q, qd, &mut out);
        out
    }
    /// By-value `J̇ q̇`.
    fn jacobian_dot_qd(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, M> {
        let mut out = SVector::zeros();
        self.jacobian_dot_qd_into(q, qd, &mut out);
        out
    }
}
