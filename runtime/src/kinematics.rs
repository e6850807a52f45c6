//! Kinematics implemented by generated code: link-frame poses, geometric Jacobians and
//! operational-space task maps `x(q)` with their analytic Jacobians.

use crate::real::Real;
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
///
/// A floating-base model (`NQ = N + 1`, [`crate::model::FloatingBase`]) gives poses and
/// Jacobians in world axes (Pinocchio's `LOCAL_WORLD_ALIGNED`): `N = n_v` Jacobian columns,
/// `q` of length `NQ`; for a fixed base, world = base coordinates.
pub trait FrameKinematics<const N: usize, S: Real = f64, const NQ: usize = N> {
    /// The generated link frames' names.
    const FRAMES: &'static [&'static str];

    /// Rotation (columns = frame axes in base coordinates) and origin of frame `frame`.
    fn frame_pose_into(
        &self,
        frame: usize,
        q: &SVector<S, NQ>,
        rotation: &mut SMatrix<S, 3, 3>,
        position: &mut SVector<S, 3>,
    ) -> Result<(), UnknownFrame>;

    /// Geometric Jacobian of frame `frame`: rows 0–2 map `q̇` to the origin's linear velocity,
    /// rows 3–5 to the angular velocity, both in base coordinates.
    fn frame_jacobian_into(
        &self,
        frame: usize,
        q: &SVector<S, NQ>,
        out: &mut SMatrix<S, 6, N>,
    ) -> Result<(), UnknownFrame>;

    /// The index of a frame by name.
    fn frame_index(name: &str) -> Option<usize> {
        Self::FRAMES.iter().position(|f| *f == name)
    }
}

/// An operational-space task `x = f(q) ∈ ℝᴹ` of an `N`-DOF model (`N = n_v` columns of `J`; `q`
/// has `NQ` entries, `N` unless the base floats, and `q̇` is then the velocity `v`).
///
/// Two kinds of orientation coordinates exist:
///
/// * **`orientation`** (the way to declare a pose task, `coordinates: [x, y, z, orientation]`):
///   three coordinates from [`ORIENTATION`](Self::ORIENTATION) on hold the link frame's
///   rotation `R` as the rotation vector `log R` ([`crate::so3`]); their Jacobian rows are the
///   angular-velocity rows of the geometric Jacobian (base coordinates), so `J q̇` there is `ω`,
///   not the rate of the rotation vector, and a reference's velocity and acceleration there are
///   `ω_d`, `ω̇_d` ([`crate::control::operational::TaskFromJoints`] gives exactly those). Every
///   task-space law compares task values with [`difference`](Self::difference), which on these
///   rows is `log(R_d Rᵀ)`: no wrap, no singularity.
/// * **`roll`, `pitch`, `yaw`** (`R = Rz(yaw)·Ry(pitch)·Rx(roll)`), plain coordinates with the
///   analytic Jacobian: `roll` and `yaw` jump by 2π where they pass ±π (at the common
///   tool-pointing-down pose roll is ±π, so a small rotation reads as almost a full turn and a
///   controller turns the long way), and at pitch = ±π/2 the Jacobian loses rank (gimbal lock).
///   Use them only for orientations that stay away from both.
pub trait TaskMap<const N: usize, const M: usize, S: Real = f64, const NQ: usize = N> {
    /// The task's name.
    const NAME: &'static str;
    /// The coordinate expressions as written in the model.
    const COORDINATES: [&'static str; M];
    /// The index of the first of the three `orientation` coordinates (a rotation vector), if
    /// the task has them.
    const ORIENTATION: Option<usize> = None;

    /// `x(q)`.
    fn value_into(&self, q: &SVector<S, NQ>, out: &mut SVector<S, M>);
    /// The analytic Jacobian `J = ∂x/∂q` (on [`ORIENTATION`](Self::ORIENTATION) rows the
    /// angular-velocity rows of the geometric Jacobian); on a floating base `J = ∂x/∂q · G(q)`
    /// over `v` (`q̇ = G(q) v`), so `ẋ = J v`.
    fn jacobian_into(&self, q: &SVector<S, NQ>, out: &mut SMatrix<S, M, N>);
    /// `J̇(q, q̇)`.
    fn jacobian_dot_into(&self, q: &SVector<S, NQ>, qd: &SVector<S, N>, out: &mut SMatrix<S, M, N>);
    /// `J̇(q, q̇) q̇`.
    fn jacobian_dot_qd_into(&self, q: &SVector<S, NQ>, qd: &SVector<S, N>, out: &mut SVector<S, M>);

    /// `a ⊖ b`: `a − b`, except on the [`ORIENTATION`](Self::ORIENTATION) rows, where it is
    /// the rotation vector of `exp(a) exp(b)ᵀ` ([`crate::so3::difference`], base coordinates,
    /// at most π long). The task error of a controller is `x_d ⊖ x`.
    fn difference_into(&self, a: &SVector<S, M>, b: &SVector<S, M>, out: &mut SVector<S, M>) {
        *out = a - b;
        if let Some(k) = Self::ORIENTATION {
            if k + 3 <= M {
                let d = crate::so3::difference(
                    &a.fixed_rows::<3>(k).into_owned(),
                    &b.fixed_rows::<3>(k).into_owned(),
                );
                out.fixed_rows_mut::<3>(k).copy_from(&d);
            }
        }
    }

    /// By-value `a ⊖ b`.
    fn difference(&self, a: &SVector<S, M>, b: &SVector<S, M>) -> SVector<S, M> {
        let mut out = SVector::zeros();
        self.difference_into(a, b, &mut out);
        out
    }

    /// By-value `x(q)`.
    fn value(&self, q: &SVector<S, NQ>) -> SVector<S, M> {
        let mut out = SVector::zeros();
        self.value_into(q, &mut out);
        out
    }
    /// By-value `J(q)`.
    fn jacobian(&self, q: &SVector<S, NQ>) -> SMatrix<S, M, N> {
        let mut out = SMatrix::zeros();
        self.jacobian_into(q, &mut out);
        out
    }
    /// By-value `J̇(q, q̇)`.
    fn jacobian_dot(&self, q: &SVector<S, NQ>, qd: &SVector<S, N>) -> SMatrix<S, M, N> {
        let mut out = SMatrix::zeros();
        self.jacobian_dot_into(q, qd, &mut out);
        out
    }
    /// By-value `J̇ q̇`.
    fn jacobian_dot_qd(&self, q: &SVector<S, NQ>, qd: &SVector<S, N>) -> SVector<S, M> {
        let mut out = SVector::zeros();
        self.jacobian_dot_qd_into(q, qd, &mut out);
        out
    }
}
