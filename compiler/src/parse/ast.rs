//! The model file as written: serde types mirroring the YAML, before any validation.
//!
//! Unknown fields are rejected (`deny_unknown_fields`) so a misspelt key is an error, not a
//! silently ignored line.

use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::Deserialize;
use std::fmt;

/// An expression as written: a YAML number or a string in math syntax.
#[derive(Clone, Debug, PartialEq)]
pub struct RawExpr(pub String);

impl RawExpr {
    /// The literal `0`.
    pub fn zero() -> RawExpr {
        RawExpr("0".into())
    }
}

impl<'de> Deserialize<'de> for RawExpr {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<RawExpr, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = RawExpr;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number or an expression string")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<RawExpr, E> {
                if !v.is_finite() {
                    return Err(E::custom(format!("expected a finite number, found {v}")));
                }
                Ok(RawExpr(format!("{v:?}")))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<RawExpr, E> {
                Ok(RawExpr(v.to_string()))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<RawExpr, E> {
                Ok(RawExpr(v.to_string()))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<RawExpr, E> {
                Ok(RawExpr(v.to_string()))
            }
        }
        d.deserialize_any(V)
    }
}

/// Parameters in declaration order (a YAML mapping `name: default`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Parameters(pub Vec<(String, f64)>);

impl<'de> Deserialize<'de> for Parameters {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Parameters, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Parameters;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a mapping from parameter names to numbers")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Parameters, A::Error> {
                let mut out = Vec::new();
                // The finiteness check runs on the value itself, so serde_yaml locates the
                // error at the value (`parameters.m2`), not at the start of the mapping.
                while let Some((k, Finite(v))) = map.next_entry::<String, Finite>()? {
                    out.push((k, v));
                }
                Ok(Parameters(out))
            }
        }
        d.deserialize_map(V)
    }
}

/// A parameter value: a finite number (`.inf`, `.nan` and `1e999` are refused).
struct Finite(f64);

impl<'de> Deserialize<'de> for Finite {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Finite, D::Error> {
        // The check runs inside the visitor, so serde_yaml attaches the value's path and
        // position to the error.
        struct V;
        impl Visitor<'_> for V {
            type Value = Finite;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a finite number")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Finite, E> {
                if v.is_finite() {
                    Ok(Finite(v))
                } else {
                    Err(E::custom(format!(
                        "a parameter must be a finite number, found {v}"
                    )))
                }
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Finite, E> {
                Ok(Finite(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Finite, E> {
                Ok(Finite(v as f64))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Finite, E> {
                // YAML reads `1e999` as a string (no float fits it); say why it is refused.
                match v.trim().parse::<f64>() {
                    Ok(x) if !x.is_finite() => Err(E::custom(format!(
                        "a parameter must be a finite number, `{v}` overflows to {x}"
                    ))),
                    _ => Err(E::invalid_type(de::Unexpected::Str(v), &self)),
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// The whole model file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    pub name: String,
    #[serde(default)]
    pub doc: String,
    /// Gravitational acceleration in base coordinates; default `[0, 0, -9.81]`.
    pub gravity: Option<Vec<RawExpr>>,
    #[serde(default)]
    pub parameters: Parameters,
    #[serde(default)]
    pub checks: Checks,
    /// Serial chain or tree of joints (absent for a closed-chain mechanism).
    #[serde(default)]
    pub joints: Vec<JointSrc>,
    #[serde(default)]
    pub links: Vec<LinkSrc>,
    pub friction: Option<FrictionSrc>,
    /// Named frames fixed to a link (tool frames, frames merged away by an importer).
    #[serde(default)]
    pub frames: Vec<FrameSrc>,
    /// Operational-space task maps, by name (declaration order kept).
    #[serde(default)]
    pub tasks: Named<TaskSrc>,
    /// Closed-chain mechanisms: all generalized coordinates `Q` (instead of `joints`).
    pub coordinates: Option<Vec<String>>,
    /// The independent coordinates `q ⊂ Q`.
    #[serde(default)]
    pub independent: Vec<String>,
    /// Holonomic constraints `Φ(Q) = 0`, as expressions of the coordinates.
    #[serde(default)]
    pub constraints: Vec<RawExpr>,
    /// Rigid bodies placed by pose expressions in `Q` (planar or spatial).
    #[serde(default)]
    pub bodies: Vec<BodySrc>,
    /// Loop closures: point A on one body coincides with point B on another along some axes;
    /// each axis adds one constraint.
    #[serde(default)]
    pub loops: Vec<LoopSrc>,
    /// Applied forces and torques on body points (expressions of `Q`, `Q̇` as `<coordinate>_dot`).
    #[serde(default)]
    pub forces: Vec<ForceSrc>,
    /// Coordinates that carry actuator inputs (default: all).
    pub actuated: Option<Vec<String>>,
    /// Named output quantities of a mechanism (e.g. a slider position), expressions of `Q`.
    #[serde(default)]
    pub outputs: Named<RawExpr>,
    /// Which quantities to generate (default: everything): trait groups such as `dynamics`,
    /// `frame:<link>`, `task:<name>`; see `model::select`.
    pub generate: Option<Vec<String>>,
    /// `fixed` (default: the joints hang on the ground) or `floating` (a free-floating root
    /// body, the link with `joint: base`; see `model::floating`).
    #[serde(default)]
    pub base: BaseKind,
}

/// How the model is attached to the world.
#[derive(Copy, Clone, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum BaseKind {
    /// Fixed to the ground (`base`).
    #[default]
    Fixed,
    /// A free-floating root body (six degrees of freedom, Pinocchio's free flyer).
    Floating,
}

/// A rigid body whose pose is given by expressions of the coordinates: planar (`x`, `y`,
/// `angle` in the base x–y plane) or spatial (`position` and a rotation).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySrc {
    pub name: String,
    pub pose: PoseSrc,
    pub mass: RawExpr,
    /// Centre of mass in the body frame: (x, y) for a planar body, (x, y, z) for a spatial one.
    pub com: Option<Vec<RawExpr>>,
    /// About the centre of mass: the moment about the plane normal for a planar body, the
    /// tensor `{xx, yy, zz, xy, xz, yz}` in body axes for a spatial one.
    pub inertia: Option<MomentOrTensor>,
}

/// The pose of a body frame: either planar (`x`, `y`, `angle`) or spatial (`position` with at
/// most one of `rotation` and `matrix`; neither means the base orientation). Which keys are
/// given is checked when the model is lowered, so a mix gets a located message.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseSrc {
    pub x: Option<RawExpr>,
    pub y: Option<RawExpr>,
    pub angle: Option<RawExpr>,
    /// Base-frame position of the body-frame origin.
    pub position: Option<Vec<RawExpr>>,
    /// Elementary rotations about the body's current axes, composed left to right:
    /// `[{z: a}, {y: b}]` is `R = Rz(a)·Ry(b)`.
    pub rotation: Option<Vec<Named<RawExpr>>>,
    /// The rotation matrix itself, by rows (column j is body axis j in base coordinates).
    pub matrix: Option<Vec<Vec<RawExpr>>>,
}

/// A single expression, or a structured value `T` written as a mapping or a list: a planar
/// body's moment of inertia or a spatial body's tensor, a planar torque or a spatial one.
#[derive(Clone, Debug)]
pub enum ScalarOr<T> {
    Scalar(RawExpr),
    Other(T),
}

/// A moment of inertia (planar body) or a tensor (spatial body).
pub type MomentOrTensor = ScalarOr<InertiaSrc>;
/// A torque about the plane normal (planar body) or its base-frame components (spatial body).
pub type ScalarOrVector = ScalarOr<Vec<RawExpr>>;

impl<'de, T: Deserialize<'de>> Deserialize<'de> for ScalarOr<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<ScalarOr<T>, D::Error> {
        struct V<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = ScalarOr<T>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number or an expression string, or a mapping or list")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<ScalarOr<T>, E> {
                RawExpr::deserialize(de::value::F64Deserializer::new(v)).map(ScalarOr::Scalar)
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<ScalarOr<T>, E> {
                RawExpr::deserialize(de::value::I64Deserializer::new(v)).map(ScalarOr::Scalar)
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<ScalarOr<T>, E> {
                RawExpr::deserialize(de::value::U64Deserializer::new(v)).map(ScalarOr::Scalar)
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<ScalarOr<T>, E> {
                RawExpr::deserialize(de::value::StrDeserializer::new(v)).map(ScalarOr::Scalar)
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<ScalarOr<T>, A::Error> {
                T::deserialize(de::value::MapAccessDeserializer::new(map)).map(ScalarOr::Other)
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, seq: A) -> Result<ScalarOr<T>, A::Error> {
                T::deserialize(de::value::SeqAccessDeserializer::new(seq)).map(ScalarOr::Other)
            }
        }
        d.deserialize_any(V(std::marker::PhantomData))
    }
}

/// A YAML mapping `name: value` with the declaration order kept.
#[derive(Clone, Debug, PartialEq)]
pub struct Named<T>(pub Vec<(String, T)>);

impl<T> Default for Named<T> {
    fn default() -> Self {
        Named(Vec::new())
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Named<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Named<T>, D::Error> {
        struct V<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = Named<T>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a mapping from names to entries")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Named<T>, A::Error> {
                let mut out = Vec::new();
                while let Some((k, v)) = map.next_entry::<String, T>()? {
                    out.push((k, v));
                }
                Ok(Named(out))
            }
        }
        d.deserialize_map(V(std::marker::PhantomData))
    }
}

/// An operational-space task: coordinates of a point on a link.
///
/// Coordinates are expressions of the point's base-frame position `x, y, z`, the link frame's
/// rotation entries `r11 … r33` (base coordinates of the link axes: column j is axis j), its
/// roll–pitch–yaw angles (`R = Rz(yaw)·Ry(pitch)·Rx(roll)`, which wrap at ±π and are
/// singular at pitch = ±π/2), the joint variables (by joint name) and the parameters; or the
/// word `orientation`, three coordinates: the rotation vector of the frame's rotation, with the
/// angular-velocity Jacobian rows, compared on SO(3) by the controllers (the way to declare a
/// pose task: `[x, y, z, orientation]`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSrc {
    /// The link (or named frame) carrying the point.
    pub link: String,
    /// The point in that frame (default: its origin).
    pub point: Option<Vec<RawExpr>>,
    pub coordinates: Vec<RawExpr>,
    /// Expected number of coordinates (a check).
    pub dimension: Option<usize>,
}

/// Severity of optional physical-consistency checks.
#[derive(Copy, Clone, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum CheckLevel {
    #[default]
    Error,
    Warn,
}

/// Switches for checks that published parameter sets sometimes fail.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checks {
    /// Inertia tensors must satisfy `Ixx + Iyy ≥ Izz` (and permutations).
    #[serde(default)]
    pub triangle_inequality: CheckLevel,
}

/// Joint type.
#[derive(Copy, Clone, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum JointType {
    Revolute,
    Prismatic,
}

/// One joint.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSrc {
    pub name: String,
    #[serde(rename = "type")]
    pub kind: JointType,
    /// Link this joint hangs on (`base` for the ground); default: the previous joint's link.
    pub parent: Option<String>,
    /// Standard (distal) Denavit–Hartenberg parameters.
    pub dh: Option<DhSrc>,
    /// Modified (proximal, Craig) Denavit–Hartenberg parameters.
    pub mdh: Option<DhSrc>,
    /// URDF-style placement of the joint frame in the parent link frame.
    pub origin: Option<OriginSrc>,
    /// Joint axis in the joint frame (with `origin`), unit length.
    pub axis: Option<Vec<RawExpr>>,
    /// Constant added to the joint variable (with `origin`; DH uses `theta`/`d`).
    pub offset: Option<RawExpr>,
    /// `q = multiplier · q_joint + offset`: this joint follows another and is no coordinate.
    pub mimic: Option<MimicSrc>,
}

/// DH parameters; for a revolute joint `theta` is the offset of the joint variable, for a
/// prismatic joint `d` is.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DhSrc {
    #[serde(default = "RawExpr::zero")]
    pub a: RawExpr,
    #[serde(default = "RawExpr::zero")]
    pub alpha: RawExpr,
    #[serde(default = "RawExpr::zero")]
    pub d: RawExpr,
    #[serde(default = "RawExpr::zero")]
    pub theta: RawExpr,
}

/// `origin: { xyz: [..], rpy: [..] }` as in URDF (`rpy` = fixed-axis roll, pitch, yaw).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OriginSrc {
    pub xyz: Option<Vec<RawExpr>>,
    pub rpy: Option<Vec<RawExpr>>,
}

/// One rigid link, moved by `joint`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSrc {
    pub name: String,
    pub joint: String,
    pub mass: RawExpr,
    /// Centre of mass in the link frame.
    pub com: Option<Vec<RawExpr>>,
    /// Inertia tensor about the centre of mass, in link-frame axes.
    pub inertia: Option<InertiaSrc>,
}

/// A named frame fixed to `link` (`base` for the ground): `origin` places it in the link
/// frame as a joint origin places a joint frame (default: the link frame itself).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameSrc {
    pub name: String,
    pub link: String,
    pub origin: Option<OriginSrc>,
}

/// The six independent components of a symmetric inertia tensor; omitted ones are 0.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InertiaSrc {
    pub xx: Option<RawExpr>,
    pub yy: Option<RawExpr>,
    pub zz: Option<RawExpr>,
    pub xy: Option<RawExpr>,
    pub xz: Option<RawExpr>,
    pub yz: Option<RawExpr>,
}

/// Joint friction, one entry per joint in joint order.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionSrc {
    pub viscous: Option<Vec<RawExpr>>,
    pub coulomb: Option<Vec<RawExpr>>,
}

/// `a` and `b` coincide along `axes` (`x`, `y`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoopSrc {
    pub a: BodyPointSrc,
    pub b: BodyPointSrc,
    /// Base axes along which the two points coincide (default both).
    pub axes: Option<Vec<String>>,
}

/// A point on a body, in the body frame (the base `ground` for a fixed point).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyPointSrc {
    pub body: String,
    pub point: Option<Vec<RawExpr>>,
}

/// A force (base-frame components) at a body point, or a torque on a body.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceSrc {
    pub name: String,
    pub body: String,
    pub point: Option<Vec<RawExpr>>,
    pub force: Option<Vec<RawExpr>>,
    /// About the plane normal (planar body) or base-frame components (spatial body).
    pub torque: Option<ScalarOrVector>,
}

/// `mimic: { joint: j, multiplier: a, offset: b }` on a joint: its variable is `a·q_j + b`
/// (defaults `a = 1`, `b = 0`), as URDF's `<mimic>`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MimicSrc {
    pub joint: String,
    pub multiplier: Option<RawExpr>,
    pub offset: Option<RawExpr>,
}
