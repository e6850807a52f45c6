//! Triangular factorizations of the inertia matrix, implemented by generated code.
//!
//! They underlie the inertial quasi-velocities: GVC (`M = L N Lᵀ` from the base), NQV
//! (`M = Wᵀ D W` from the tip, `D` the articulated inertias) and NGVC (`M = ΦᵀΦ`). The generated
//! functions take an already computed `M` (and `Ṁ` for the rates), so a controller step
//! evaluates the dynamics once and factors the result.

use crate::real::Real;
use core::fmt;
use nalgebra::{SMatrix, SVector};

/// `M = L · diag(d) · Lᵀ` (or `Wᵀ · diag(d) · W` from the tip), `l` unit lower triangular.
/// For the rates, `l` holds `L̇` (strictly lower) and `d` holds `ḋ`. `S` is the model's
/// scalar (`Ldlt<N>` is `f64`).
///
/// # Example
/// ```
/// use iqv_models::planar2::Planar2;
/// use iqv_runtime::nalgebra::{SMatrix, SVector};
/// use iqv_runtime::{Dynamics, Factorizations, Ldlt};
/// let arm = Planar2::default();
/// let m = arm.mass_matrix(&SVector::from([0.3, 0.6]));
/// let mut f = Ldlt::default(); // filled in place: no allocation
/// arm.ldlt_from_base_into(&m, &mut f)?;
/// let rebuilt = f.l * SMatrix::from_diagonal(&f.d) * f.l.transpose();
/// assert!((rebuilt - m).amax() < 1e-12);
/// # Ok::<(), iqv_runtime::NotPositiveDefinite>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ldlt<const N: usize, S: Real = f64> {
    pub l: SMatrix<S, N, N>,
    pub d: SVector<S, N>,
}

impl<const N: usize, S: Real> Default for Ldlt<N, S> {
    fn default() -> Self {
        Ldlt {
            l: SMatrix::identity(),
            d: SVector::zeros(),
        }
    }
}

/// A pivot of a factorization was not positive (or not finite; in `f32` also subnormal, a pivot
/// that has lost its digits and whose reciprocal overflows): `M` is not positive definite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NotPositiveDefinite {
    /// The coordinate whose pivot failed: its index in `q̇`, which is the `q` index on a fixed
    /// base; on a floating base it is the `v` index (`6 + j` for joint `j`, whose `q` index is
    /// `7 + j`).
    pub joint: usize,
    /// The pivot, exactly (an `f32` pivot widened by [`Real::wide`]): one error type for both
    /// scalars.
    pub value: f64,
}

impl fmt::Display for NotPositiveDefinite {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "the inertia matrix is not positive definite: the pivot of joint {} is {:e}",
            self.joint, self.value
        )
    }
}

impl core::error::Error for NotPositiveDefinite {}

/// Factorizations of `M(q)` and their time derivatives, unrolled for one mechanism.
///
/// The `_dot` functions require a factor produced by the matching factorization (positive
/// pivots); they cannot fail.
pub trait Factorizations<const N: usize, S: Real = f64> {
    /// `M = L N Lᵀ`, eliminating from joint 1 (GVC).
    fn ldlt_from_base_into(
        &self,
        m: &SMatrix<S, N, N>,
        out: &mut Ldlt<N, S>,
    ) -> Result<(), NotPositiveDefinite>;
    /// `M = Wᵀ D W`, eliminating from joint n (NQV).
    fn ldlt_from_tip_into(
        &self,
        m: &SMatrix<S, N, N>,
        out: &mut Ldlt<N, S>,
    ) -> Result<(), NotPositiveDefinite>;
    /// `M = ΦᵀΦ`, `Φ` upper triangular (NGVC).
    fn cholesky_upper_into(
        &self,
        m: &SMatrix<S, N, N>,
        out: &mut SMatrix<S, N, N>,
    ) -> Result<(), NotPositiveDefinite>;
    /// `(L̇, Ṅ)` from `f = (L, N)` and `Ṁ`.
    fn ldlt_from_base_dot_into(
        &self,
        f: &Ldlt<N, S>,
        mdot: &SMatrix<S, N, N>,
        out: &mut Ldlt<N, S>,
    );
    /// `(Ẇ, Ḋ)` from `f = (W, D)` and `Ṁ`.
    fn ldlt_from_tip_dot_into(&self, f: &Ldlt<N, S>, mdot: &SMatrix<S, N, N>, out: &mut Ldlt<N, S>);
    /// `Φ̇` from `Φ` and `Ṁ`.
    fn cholesky_upper_dot_into(
        &self,
        phi: &SMatrix<S, N, N>,
        mdot: &SMatrix<S, N, N>,
        out: &mut SMatrix<S, N, N>,
    );
}
