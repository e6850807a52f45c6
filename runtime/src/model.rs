//! Traits implemented by generated mechanism models.
//!
//! The degree of freedom is a const generic so every quantity is a fixed-size nalgebra matrix and
//! nothing allocates. The hot calls write into out-parameters; the by-value forms are default
//! methods built on them. The scalar `S` is `f64` unless a model was generated in `f32`
//! (`Dynamics<N, f32>`); a model type implements one scalar, so `M: Dynamics<N>` means `f64`.
//!
//! `N` counts velocity coordinates (`n_v`) and the last parameter, `NQ`, configuration
//! coordinates (`n_q`, the length of every `q`), defaulting to `N`: a fixed-base model writes
//! `Dynamics<N>` as before, a floating-base one (Pinocchio's free flyer, [`crate::floating`])
//! `Dynamics<NV, f64, NQ>` with `NQ = NV + 1` and implements [`FloatingBase`]. Generic code
//! written as `M: Dynamics<N>` accepts fixed bases only; `M: Dynamics<N, f64, NQ>` both.

use crate::real::Real;
use nalgebra::{SMatrix, SVector};

/// Static facts about a generated mechanism with `N` velocity and `NQ` configuration
/// coordinates (equal for a fixed base).
pub trait Mechanism<const N: usize, const NQ: usize = N> {
    /// The model's name (the YAML `name`).
    const NAME: &'static str;
    /// The velocity coordinates in order: `q̇[i]` (`v[i]` of a floating base) is the rate of
    /// `JOINT_NAMES[i]`; a floating base lists `base_vx … base_wz` first, then its joints
    /// ([`FloatingBase::CONFIGURATION_NAMES`] names the entries of `q`).
    const JOINT_NAMES: [&'static str; N];
    /// Names of the run-time parameters, in the order of the parameter struct's fields.
    const PARAMETER_NAMES: &'static [&'static str];
}

/// Joint-space rigid-body dynamics `τ = M(q) q̈ + C(q, q̇) q̇ + G(q) + F(q̇)`: the quantities
/// whose generated size grows at most with `n²`. The `n³` ones, `Ṁ` and the matrix `C`, are
/// the separate traits [`MassMatrixDot`] and [`CoriolisMatrix`], so a model generated without
/// them (`generate:` in the model file) leaves a controller that needs them a compile error.
pub trait Dynamics<const N: usize, S: Real = f64, const NQ: usize = N>: Mechanism<N, NQ> {
    /// Joint-space inertia matrix `M(q)` (symmetric positive definite for a valid model).
    fn mass_matrix_into(&self, q: &SVector<S, NQ>, out: &mut SMatrix<S, N, N>);
    /// Coriolis/centrifugal torques `C(q, q̇) q̇` (computed by recursive Newton–Euler).
    fn coriolis_vector_into(&self, q: &SVector<S, NQ>, qd: &SVector<S, N>, out: &mut SVector<S, N>);
    /// Gravity torques `G(q)`.
    fn gravity_into(&self, q: &SVector<S, NQ>, out: &mut SVector<S, N>);
    /// Joint friction torques `F(q̇)` (viscous and Coulomb).
    fn friction_into(&self, qd: &SVector<S, N>, out: &mut SVector<S, N>);
    /// Inverse dynamics `τ = M q̈ + C q̇ + G + F`.
    fn inverse_dynamics_into(
        &self,
        q: &SVector<S, NQ>,
        qd: &SVector<S, N>,
        qdd: &SVector<S, N>,
        out: &mut SVector<S, N>,
    );
    /// Kinetic energy `½ q̇ᵀ M q̇` (computed from the link velocities).
    fn kinetic_energy(&self, q: &SVector<S, NQ>, qd: &SVector<S, N>) -> S;
    /// Potential energy of gravity, zero with every link's centre of mass at the base origin.
    fn potential_energy(&self, q: &SVector<S, NQ>) -> S;

    /// By-value form of [`Dynamics::mass_matrix_into`].
    fn mass_matrix(&self, q: &SVector<S, NQ>) -> SMatrix<S, N, N> {
        let mut out = SMatrix::zeros();
        self.mass_matrix_into(q, &mut out);
        out
    }
    /// By-value form of [`Dynamics::coriolis_vector_into`].
    fn coriolis_vector(&self, q: &SVector<S, NQ>, qd: &SVector<S, N>) -> SVector<S, N> {
        let mut out = SVector::zeros();
        self.coriolis_vector_into(q, qd, &mut out);
        out
    }
    /// By-value form of [`Dynamics::gravity_into`].
    fn gravity(&self, q: &SVector<S, NQ>) -> SVector<S, N> {
        let mut out = SVector::zeros();
        self.gravity_into(q, &mut out);
        out
    }
    /// By-value form of [`Dynamics::friction_into`].
    fn friction(&self, qd: &SVector<S, N>) -> SVector<S, N> {
        let mut out = SVector::zeros();
        self.friction_into(qd, &mut out);
        out
    }
    /// By-value form of [`Dynamics::inverse_dynamics_into`].
    fn inverse_dynamics(
        &self,
        q: &SVector<S, NQ>,
        qd: &SVector<S, N>,
        qdd: &SVector<S, N>,
    ) -> SVector<S, N> {
        let mut out = SVector::zeros();
        self.inverse_dynamics_into(q, qd, qdd, &mut out);
        out
    }
    /// Total mechanical energy `T + V`.
    fn total_energy(&self, q: &SVector<S, NQ>, qd: &SVector<S, N>) -> S {
        self.kinetic_energy(q, qd) + self.potential_energy(q)
    }
}

/// `Ṁ(q, q̇)`, generated unless the model's selection leaves it out (`mass_matrix_dot`).
pub trait MassMatrixDot<const N: usize, S: Real = f64, const NQ: usize = N>:
    Mechanism<N, NQ>
{
    /// Time derivative `Ṁ(q, q̇) = Σ_k ∂M/∂q_k q̇_k`.
    fn mass_matrix_dot_into(
        &self,
        q: &SVector<S, NQ>,
        qd: &SVector<S, N>,
        out: &mut SMatrix<S, N, N>,
    );
    /// By-value form of [`MassMatrixDot::mass_matrix_dot_into`].
    fn mass_matrix_dot(&self, q: &SVector<S, NQ>, qd: &SVector<S, N>) -> SMatrix<S, N, N> {
        let mut out = SMatrix::zeros();
        self.mass_matrix_dot_into(q, qd, &mut out);
        out
    }
}

/// A Coriolis matrix `C(q, q̇)` with `Ṁ − 2C` skew-symmetric, generated unless the model's
/// selection leaves it out (`coriolis_matrix`): the Christoffel form on a fixed base, the
/// recursive one (in the base's quasi-velocities `v`) on a floating base.
pub trait CoriolisMatrix<const N: usize, S: Real = f64, const NQ: usize = N>:
    Mechanism<N, NQ>
{
    /// Coriolis/centrifugal matrix `C(q, q̇)` (see the trait for its form).
    fn coriolis_matrix_into(
        &self,
        q: &SVector<S, NQ>,
        qd: &SVector<S, N>,
        out: &mut SMatrix<S, N, N>,
    );
    /// `M(q)`, `C(q, q̇)` and `G(q)` in one call: one fused body (shared trigonometry and
    /// subexpressions) for the three quantities a controller step needs.
    fn joint_space_terms_into(
        &self,
        q: &SVector<S, NQ>,
        qd: &SVector<S, N>,
        m: &mut SMatrix<S, N, N>,
        c: &mut SMatrix<S, N, N>,
        gravity: &mut SVector<S, N>,
    );
    /// By-value form of [`CoriolisMatrix::coriolis_matrix_into`].
    fn coriolis_matrix(&self, q: &SVector<S, NQ>, qd: &SVector<S, N>) -> SMatrix<S, N, N> {
        let mut out = SMatrix::zeros();
        self.coriolis_matrix_into(q, qd, &mut out);
        out
    }
}

/// The configuration of a floating-base model (`NQ = NV + 1`): `q = [p_b | quat (x, y, z, w) |
/// joints]`, `v = [v_b | ω_b | q̇_joints]` with both base parts in the base frame
/// ([`crate::floating`] integrates and differences them).
pub trait FloatingBase<const NV: usize, const NQ: usize>: Mechanism<NV, NQ> {
    /// The configuration coordinates in order: `q[i]` is `CONFIGURATION_NAMES[i]`
    /// (`base_px, base_py, base_pz, base_qx, base_qy, base_qz, base_qw`, then the joints).
    const CONFIGURATION_NAMES: [&'static str; NQ];
    /// The name of the floating root body (the link whose pose `q[0..7]` is).
    const ROOT_LINK: &'static str;
}
