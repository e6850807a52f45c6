//! Task constraints `φ(q) = 0 ∈ ℝᴾ` enforced by control (10), as opposed to the physical loop
//! closures of [`crate::constrained`] (the same `Φ_q`, `Φ̇_q q̇` and projector code serves both).

use crate::kinematics::TaskMap;
use nalgebra::{SMatrix, SVector};

/// A holonomic task constraint of an `N`-DOF model.
pub trait TaskConstraint<const N: usize, const P: usize> {
    /// `φ(q)`.
    fn value(&self, q: &SVector<f64, N>) -> SVector<f64, P>;
    /// `Φ_q = ∂φ/∂q`.
    fn jacobian(&self, q: &SVector<f64, N>) -> SMatrix<f64, P, N>;
    /// `Φ̇_q q̇` (so `φ̈ = Φ_q q̈ + Φ̇_q q̇`); the control does not need it (it is part of the
    /// estimated equivalent control), but a feedforward or a check of the estimate does.
    fn bias(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, P>;
}

/// `φ(q) = S (x(q) ⊖ x₀)` for a generated task map `x(q) ∈ ℝᴹ` (`⊖` is
/// [`TaskMap::difference`], `−` except on `orientation` rows): keeps the task coordinates on
/// the affine subspace through `x₀` orthogonal to the rows of `S` (P×M), e.g. `S = [0 0 1]` on
/// a position task holds a horizontal plane, `S = [[1 0 0], [0 1 0]]` a vertical line.
///
/// # Example
/// ```
/// use iqv_models::yasukawa::Yasukawa;
/// use iqv_runtime::kinematics::TaskMap;
/// use iqv_runtime::nalgebra::{SMatrix, SVector};
/// use iqv_runtime::smc::{AffineTaskConstraint, TaskConstraint};
/// let arm = Yasukawa::default();
/// let q = SVector::from([0.0, 0.3, 0.8]);
/// let map = arm.position();
/// // A vertical line through the tool's start: x and y fixed, z free.
/// let line = AffineTaskConstraint {
///     map,
///     selection: SMatrix::<f64, 2, 3>::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0),
///     origin: map.value(&q),
/// };
/// assert!(line.value(&q).amax() < 1e-12);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AffineTaskConstraint<F, const M: usize, const P: usize> {
    /// The task map.
    pub map: F,
    /// `S`.
    pub selection: SMatrix<f64, P, M>,
    /// `x₀`.
    pub origin: SVector<f64, M>,
}

impl<const N: usize, const M: usize, const P: usize, F: TaskMap<N, M>> TaskConstraint<N, P>
    for AffineTaskConstraint<F, M, P>
{
    fn value(&self, q: &SVector<f64, N>) -> SVector<f64, P> {
        self.selection * self.map.difference(&self.map.value(q), &self.origin)
    }

    fn jacobian(&self, q: &SVector<f64, N>) -> SMatrix<f64, P, N> {
        self.selection * self.map.jacobian(q)
    }

    fn bias(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, P> {
        self.selection * self.map.jacobian_dot_qd(q, qd)
    }
}
