//! The facade generated code imports with `use ::iqv_runtime::codegen::*;`.
//!
//! Keeping every name the generated code uses behind this one module (as tonic-build does) lets
//! the runtime change its internals without regenerating downstream code.

pub use crate::constrained::{Constraints, ReducedDynamics, ReducedMap, SingularConfiguration};
pub use crate::factor::{Factorizations, Ldlt, NotPositiveDefinite};
pub use crate::forward::ForwardDynamics;
pub use crate::kinematics::{FrameKinematics, TaskMap, UnknownFrame};
pub use crate::math::{
    abs, acos, asin, atan2, cos, exp, ln, mul_add, powf, sign, sin, sin_cos, sin_cos_n, sqrt, tan,
    tanh,
};
pub use crate::model::{CoriolisMatrix, Dynamics, FloatingBase, MassMatrixDot, Mechanism};
pub use crate::physical::{
    link_from_standard, reproduces, reproduces_f32, NonPhysicalKind, NonPhysicalParameters,
};
pub use crate::regressor::{BaseRegressor, StandardRegressor};
pub use nalgebra::{SMatrix, SVector};

/// `log R` of a row-major rotation matrix ([`crate::so3::rotation_vector`]), concrete in `f64`
/// so that generated code calls no generic function.
#[must_use]
pub fn rotation_vector(r: [[f64; 3]; 3]) -> [f64; 3] {
    crate::so3::rotation_vector(r)
}
