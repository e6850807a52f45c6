//! The facade single-precision generated code imports with `use ::iqv_runtime::codegen_f32::*;`.
//!
//! The same names as [`crate::codegen`] (a test checks it), with the math and
//! `rotation_vector` for `f32`. The traits are the same traits: an `f32` model implements
//! `Dynamics<N, f32>`. A sibling of `codegen`, not `codegen::f32`, so that the `f64` glob
//! import never brings a module named `f32` into a generated module's scope. The functions
//! are concrete, not generic over [`crate::Real`], so a body of many thousand statements adds
//! no inference work. The `physical` items stay `f64`: an `f32` module's regressor computes
//! its parameter maps in double precision (`reproduces_f32` is the check at the tolerance of
//! fields recomputed from `f32` parameters).

pub use crate::constrained::{Constraints, ReducedDynamics, ReducedMap, SingularConfiguration};
pub use crate::factor::{Factorizations, Ldlt, NotPositiveDefinite};
pub use crate::forward::ForwardDynamics;
pub use crate::kinematics::{FrameKinematics, TaskMap, UnknownFrame};
pub use crate::math::f32::{
    abs, acos, asin, atan2, cos, exp, ln, mul_add, powf, sign, sin, sin_cos, sin_cos_n, sqrt, tan,
    tanh,
};
pub use crate::model::{CoriolisMatrix, Dynamics, FloatingBase, MassMatrixDot, Mechanism};
pub use crate::physical::{
    link_from_standard, reproduces, reproduces_f32, NonPhysicalKind, NonPhysicalParameters,
};
pub use crate::regressor::{BaseRegressor, StandardRegressor};
pub use nalgebra::{SMatrix, SVector};

/// `log R` of a row-major rotation matrix ([`crate::so3::rotation_vector`]), concrete in `f32`
/// so that generated code calls no generic function.
#[must_use]
pub fn rotation_vector(r: [[f32; 3]; 3]) -> [f32; 3] {
    crate::so3::rotation_vector(r)
}
