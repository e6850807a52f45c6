//! The linear-in-parameters form of the dynamics, `τ = Y(q, q̇, q̈) π`, implemented by generated
//! models (issue 12): identification from logged motion and adaptive control are built on it.
//!
//! Two parameter vectors:
//! - the **standard parameters** `π` (`P` of them): per moving link, in link order,
//!   `[m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz]` — first moments and inertia
//!   about the origin of the link's joint frame, in that frame (Pinocchio's `toDynamicParameters`
//!   order and frame) — followed, when the model has friction, by the viscous and then the
//!   Coulomb coefficient of every joint;
//! - the **base parameters** `π_b` (`B` of them): the minimal identifiable set, each a fixed
//!   linear combination of standard parameters (computed at parameter time by the model).
//!
//! `N` counts velocity coordinates and rows of `Y` (`n_v`), the last parameter `NQ`
//! configuration coordinates (as in [`crate::model`]). A floating-base model implements
//! `StandardRegressor<NV, P, f64, NQ>`: the rows are the base wrench in the base frame
//! `[force; moment about the base origin]`, then the joint torques, and `π` begins with the
//! root body's ten (about the base frame origin, in the base frame).

use nalgebra::{SMatrix, SVector};

use crate::model::Mechanism;
use crate::real::Real;

/// The regressor of the standard parameters: `Y(q, q̇, q̈) π = τ` (friction included).
pub trait StandardRegressor<const N: usize, const P: usize, S: Real = f64, const NQ: usize = N>:
    Mechanism<N, NQ>
{
    /// The model's current standard parameters `π` in the documented order.
    fn standard_parameters(&self) -> SVector<S, P>;
    /// `Y(q, q̇, q̈)`, so that `Y π` is the inverse dynamics `τ`.
    fn standard_regressor_into(
        &self,
        q: &SVector<S, NQ>,
        qd: &SVector<S, N>,
        qdd: &SVector<S, N>,
        out: &mut SMatrix<S, N, P>,
    );
    /// By-value form of [`StandardRegressor::standard_regressor_into`].
    fn standard_regressor(
        &self,
        q: &SVector<S, NQ>,
        qd: &SVector<S, N>,
        qdd: &SVector<S, N>,
    ) -> SMatrix<S, N, P> {
        let mut out = SMatrix::zeros();
        self.standard_regressor_into(q, qd, qdd, &mut out);
        out
    }
}

/// The regressor of the base parameters, in the reference-velocity (Slotine–Li) form:
/// `Y_b(q, q̇, q̇_r, q̈_r) π_b = M(q) q̈_r + C(q, q̇) q̇_r + G(q) + F(q̇)` with `C` the
/// Christoffel-form Coriolis matrix (`Ṁ − 2C` skew), so with `q̇_r = q̇, q̈_r = q̈` it is the
/// base regressor of `τ`. For a floating base (`q̇` is then the velocity `v`, whose base part
/// is the twist in the base frame) `C` is the recursive one of
/// [`crate::model::CoriolisMatrix`] (Echeandia–Wensing), the one whose `Ṁ − 2C` is skew.
pub trait BaseRegressor<const N: usize, const B: usize, S: Real = f64, const NQ: usize = N>:
    Mechanism<N, NQ>
{
    /// `π_b` of the model's current parameters.
    fn base_parameters(&self) -> SVector<S, B>;
    /// `Y_b(q, q̇, q̇_r, q̈_r)`.
    fn base_regressor_into(
        &self,
        q: &SVector<S, NQ>,
        qd: &SVector<S, N>,
        qd_r: &SVector<S, N>,
        qdd_r: &SVector<S, N>,
        out: &mut SMatrix<S, N, B>,
    );
    /// By-value form of [`BaseRegressor::base_regressor_into`].
    fn base_regressor(
        &self,
        q: &SVector<S, NQ>,
        qd: &SVector<S, N>,
        qd_r: &SVector<S, N>,
        qdd_r: &SVector<S, N>,
    ) -> SMatrix<S, N, B> {
        let mut out = SMatrix::zeros();
        self.base_regressor_into(q, qd, qd_r, qdd_r, &mut out);
        out
    }
}
