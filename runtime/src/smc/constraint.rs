//! Task constraints `φ(q) = 0 ∈ ℝᴾ` enforced by control (10), as opposed to the physical loop
//! closures of [`crate::constrained`] (the same `Φ_q`, `Φ̇_q q̇` and projector code serves both).

use crate::kinematics::TaskMap;
use crate::real::Real;
use nalgebra::{SMatrix, SVector};

/// A holonomic task constraint of an `N`-DOF model.
pub trait TaskConstraint<const N: usize, const P: usize, S: Real = f64> {
    /// `φ(q)`.
    fn value(&self, q: &SVector<S, N>) -> SVector<S, P>;
    /// `Φ_q = ∂φ/∂q`.
    fn jacobian(&self, q: &SVector<S, N>) -> SMatrix<S, P, N>;
    /// `Φ̇_q q̇` (so `φ̈ = Φ_q q̈ + Φ̇_q q̇`); the control does not need it (it is part of the
    /// estimated equivalent control), but a feedforward or a check of the estimate does.
    fn bias(&self, q: &SVector<S, N>, qd: &SVector<S, N>) -> SVector<S, P>;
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
pub struct AffineTaskConstraint<F, const M: usize, const P: usize, S: Real = f64> {
    /// The task map.
    pub map: F,
    /// `S`.
    pub selection: SMatrix<S, P, M>,
    /// `x₀`.
    pub origin: SVector<S, M>,
}

impl<const N: usize, const M: usize, const P: usize, S: Real, F: TaskMap<N, M, S>>
    TaskConstraint<N, P, S> for AffineTaskConstraint<F, M, P, S>
{
    fn value(&self, q: &SVector<S, N>) -> SVector<S, P> {
        self.selection * self.map.difference(&self.map.value(q), &self.origin)
    }

    fn jacobian(&self, q: &SVector<S, N>) -> SMatrix<S, P, N> {
        self.selection * self.map.jacobian(q)
    }

    fn bias(&self, q: &SVector<S, N>, qd: &SVector<S, N>) -> SVector<S, P> {
        self.selection * self.map.jacobian_dot_qd(q, qd)
    }
}
