//! `iqv import-urdf`: a URDF robot description becomes iqv model YAML.
//!
//! The output is ordinary model text for [`crate::load_model_str`], meant to be read and edited:
//!
//! * The root link of the imported tree (the URDF root, or [`ImportOptions::base_link`]) is the
//!   fixed ground `base`; its mass properties, and those of links fixed to it, are dropped.
//! * `revolute` and `continuous` joints become `revolute`, `prismatic` stays `prismatic`. Their
//!   `<origin>` becomes `origin: { xyz, rpy }` (the same convention: the child frame in the parent
//!   link frame is `Trans(xyz)·Rz(yaw)·Ry(pitch)·Rx(roll)·motion(axis, q)`) and the axis is
//!   normalised.
//! * `fixed` joints are merged away: the child's mass properties are added to the link that
//!   carries it (parallel-axis theorem), and joints hanging on the child hang on that link
//!   instead, with the fixed transform composed into their origin. The composed rotation is
//!   converted back to roll–pitch–yaw with a method that stays accurate at gimbal lock.
//!   Every merged link, and every link fixed to the base, stays a named frame (`frames:`, its
//!   origin in the carrying link frame, in `base` for links fixed to the base), so tool frames
//!   such as `tool0` remain task targets.
//! * `floating`, `planar` and `spherical` joints are errors (unless left out with
//!   `base_link`/`tip_link`).
//! * The URDF is read by `urdf/parse.rs` (visuals, collisions, materials, limits, gazebo and
//!   transmission blocks are skipped unread); every error carries a line and column.
//! * An inertia tensor that is not positive semi-definite but below the link mass at 1 µm is
//!   rounding noise (iCub) and imported as zero.
//! * Mimic joints are imported as independent coordinates; the doc string and [`Import::notes`]
//!   (stderr) warn about each, and the notes also give the mass a tip or base link leaves out and
//!   say when a legged robot is imported fixed-base.
//! * `<inertial><origin rpy>` is applied: the inertia is rotated into link axes
//!   (`I_link = R·I·Rᵀ`). Links without `<inertial>` are massless.
//! * `<dynamics damping friction>` becomes viscous and Coulomb friction. Joint limits,
//!   calibration, safety controllers, visuals and collisions are ignored.
//! * Every mass, centre-of-mass coordinate and inertia component is a named parameter
//!   (`m_<link>`, `cx_<link>`, …, `ixx_<link>`, …) so it can be tuned without editing the model,
//!   unless there are more than [`MAX_PARAMETERS`] of them (over 100 moving links): then they
//!   are numbers, with a warning ([`ImportOptions::inertials`], [`Inertials`]).
//! * Opt-in ([`ImportOptions::snap_angles`], [`snap`]): origin angles close to a multiple of π/2
//!   become that multiple, each change listed in the doc string.
//!
//! The output is deterministic (URDF declaration order, depth first) and prints numbers with
//! `{:?}`, so every value round-trips exactly.

mod notes;
mod parse;
mod scan;
pub mod snap;

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;

pub use scan::MAX_URDF_DEPTH;

use crate::model::MAX_PARAMETERS;

use urdf_rs::{Inertial, JointType, Robot};

/// What to import and how to name it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ImportOptions {
    /// Model name; default: the URDF robot name. Either way it is turned into a snake_case
    /// identifier (`"UR5e Arm"` → `ur5e_arm`).
    pub name: Option<String>,
    /// Link to use as the fixed base; default: the root link of the URDF tree. Links that are not
    /// below it are left out.
    pub base_link: Option<String>,
    /// Import only the chain from the base link to this link (links off the path are left out).
    pub tip_link: Option<String>,
    /// Snap joint and inertial origin angles within this many radians of a multiple of π/2 to
    /// it ([`snap::snap_urdf`]); default: keep every angle as written.
    pub snap_angles: Option<f64>,
    /// Whether masses, centres of mass and inertias are named parameters or numbers.
    pub inertials: Inertials,
}

/// How the importer writes each link's ten inertial values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Inertials {
    /// Named parameters while they fit in [`MAX_PARAMETERS`] (ten per moving link), numbers
    /// otherwise, with a warning in [`Import::notes`].
    #[default]
    Auto,
    /// Always named parameters (`m_<link>`, `cx_<link>`, …); past [`MAX_PARAMETERS`] the model
    /// does not load (E0046).
    Named,
    /// Always numbers, written into `links:`: no parameter struct fields, and the values fold
    /// into the generated code as with `--bake`.
    Inline,
}

/// Inertial values per moving link when they are named parameters.
pub const PARAMETERS_PER_LINK: usize = 10;

impl Inertials {
    /// Whether a model of `links` moving links gets named inertial parameters.
    pub fn named(self, links: usize) -> bool {
        match self {
            Inertials::Auto => links * PARAMETERS_PER_LINK <= MAX_PARAMETERS,
            Inertials::Named => true,
            Inertials::Inline => false,
        }
    }
}

/// Why a URDF could not be imported.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ImportError {
    /// A required element or attribute is missing or malformed.
    #[error("cannot parse the URDF at line {line}, column {column}: {message}")]
    Parse {
        line: usize,
        column: usize,
        message: String,
    },
    /// An error about one link or joint, at the line and column where it is declared.
    #[error("line {line}, column {column}: {error}")]
    At {
        line: usize,
        column: usize,
        error: Box<ImportError>,
    },
    /// The text is not well-formed XML.
    #[error("the URDF is not well-formed XML at line {line}, column {column}: {message}")]
    Xml {
        line: usize,
        column: usize,
        message: String,
    },
    /// Elements nest deeper than [`MAX_URDF_DEPTH`].
    #[error(
        "the URDF nests elements more than {limit} deep (at line {line}, column {column}); real \
         URDFs nest about six deep"
    )]
    TooDeep {
        line: usize,
        column: usize,
        limit: usize,
    },
    #[error("the URDF defines no links")]
    NoLinks,
    #[error("link `{0}` is defined twice in the URDF")]
    DuplicateLink(String),
    #[error("joint `{0}` is defined twice in the URDF")]
    DuplicateJoint(String),
    #[error("joint `{joint}` refers to link `{link}`, which is not defined in the URDF")]
    UnknownLink { joint: String, link: String },
    #[error(
        "link `{link}` is the child of two joints, `{first}` and `{second}`; a URDF must be a tree"
    )]
    MultipleParents {
        link: String,
        first: String,
        second: String,
    },
    #[error(
        "the URDF has several root links ({}); choose the base with the base-link option",
        list(.0)
    )]
    MultipleRoots(Vec<String>),
    #[error("the joints form a cycle through link `{0}`; a URDF must be a tree")]
    Cycle(String),
    /// A link named in [`ImportOptions`] does not exist.
    #[error("{role} link `{link}` is not defined in the URDF")]
    NoSuchLink { role: &'static str, link: String },
    #[error("no path from base link `{base}` to tip link `{tip}`: `{tip}` is not below `{base}`")]
    NoPath { base: String, tip: String },
    #[error(
        "unsupported joint type `{kind}` on joint `{joint}`: only revolute, continuous, prismatic \
         and fixed joints can be imported (leave it out by choosing the base and tip links)"
    )]
    UnsupportedJoint { joint: String, kind: String },
    #[error("joint `{joint}` has a zero axis")]
    ZeroAxis { joint: String },
    #[error("{what} contains a number that is not finite")]
    NonFinite { what: String },
    #[error("link `{link}` has negative mass {mass}")]
    NegativeMass { link: String, mass: f64 },
    #[error(
        "the inertia tensor of link `{link}` is not positive semi-definite (principal moments \
         {:e}, {:e}, {:e})",
        .moments[0], .moments[1], .moments[2]
    )]
    NotPositiveSemiDefinite { link: String, moments: [f64; 3] },
    #[error("joint `{joint}` has negative {what} {value} in `<dynamics>`")]
    NegativeFriction {
        joint: String,
        what: &'static str,
        value: f64,
    },
    #[error("there is no revolute, continuous or prismatic joint below base link `{base}`")]
    NoMovingJoints { base: String },
    #[error(
        "the angle-snapping tolerance must be above 0 and at most {} rad, not {}",
        snap::MAX_SNAP_TOLERANCE,
        .0
    )]
    SnapTolerance(f64),
}

fn list(names: &[String]) -> String {
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

// ---------------------------------------------------------------------------------------------
// Small linear algebra.

type Vec3 = [f64; 3];
type Mat3 = [[f64; 3]; 3];

const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut m = [[0.0; 3]; 3];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

fn mat_vec(a: &Mat3, v: &Vec3) -> Vec3 {
    [0, 1, 2].map(|i| (0..3).map(|k| a[i][k] * v[k]).sum())
}

fn transpose(a: &Mat3) -> Mat3 {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| a[j][i]))
}

/// `R·I·Rᵀ`: a tensor given in the axes of a frame with orientation `R`, in the outer axes.
fn rotate_tensor(r: &Mat3, i: &Mat3) -> Mat3 {
    let mut m = mat_mul(&mat_mul(r, i), &transpose(r));
    // Symmetric by construction; make it exactly so.
    for (a, b) in [(0, 1), (0, 2), (1, 2)] {
        let s = 0.5 * (m[a][b] + m[b][a]);
        m[a][b] = s;
        m[b][a] = s;
    }
    m
}

/// URDF roll–pitch–yaw (fixed axes X, Y, Z): `R = Rz(yaw)·Ry(pitch)·Rx(roll)`.
pub fn rpy_to_matrix([roll, pitch, yaw]: Vec3) -> Mat3 {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// Inverse of [`rpy_to_matrix`] for a rotation matrix, with `pitch ∈ [−π/2, π/2]`.
///
/// Yaw comes from the first column; the yaw is then undone (`M = Rz(−yaw)·R = Ry(p)·Rx(r)`) and
/// pitch and roll are read from `M`, whose second row `(0, cos r, −sin r)` stays well
/// conditioned even at gimbal lock. At (or within 1e-12 of) gimbal lock the first column gives
/// no yaw; it is set to 0 and the whole rotation about the vertical goes into the roll.
pub fn matrix_to_rpy(r: &Mat3) -> Vec3 {
    let h = r[0][0].hypot(r[1][0]);
    let yaw = if h < 1e-12 {
        0.0
    } else {
        r[1][0].atan2(r[0][0])
    };
    let (sy, cy) = yaw.sin_cos();
    let m00 = cy * r[0][0] + sy * r[1][0];
    let m11 = cy * r[1][1] - sy * r[0][1];
    let m12 = cy * r[1][2] - sy * r[0][2];
    let pitch = (-r[2][0]).atan2(m00);
    let roll = (-m12).atan2(m11);
    [roll, pitch, yaw]
}

use crate::model::inertia::symmetric_eigenvalues;

/// Zeroes rounding noise in computed values: entries below `1e-14 ×` the largest one (and
/// below 1e-15 in absolute terms for vectors of lengths or angles).
fn tidy_tensor(mut m: Mat3) -> Mat3 {
    let scale = m.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
    for x in m.iter_mut().flatten() {
        if x.abs() <= 1e-14 * scale {
            *x = 0.0;
        }
    }
    m
}

fn tidy_vec(v: Vec3) -> Vec3 {
    v.map(|x| if x.abs() < 1e-15 { 0.0 } else { x })
}

/// A rigid transform: `rot` (columns: child axes in parent coordinates) and `pos`.
#[derive(Clone, Copy, Debug)]
struct Frame {
    rot: Mat3,
    pos: Vec3,
}

impl Frame {
    const IDENTITY: Frame = Frame {
        rot: IDENTITY,
        pos: [0.0; 3],
    };

    fn from_pose(p: &urdf_rs::Pose) -> Frame {
        Frame {
            rot: rpy_to_matrix(*p.rpy),
            pos: *p.xyz,
        }
    }

    fn then(&self, other: &Frame) -> Frame {
        let t = mat_vec(&self.rot, &other.pos);
        Frame {
            rot: mat_mul(&self.rot, &other.rot),
            pos: [0, 1, 2].map(|i| self.pos[i] + t[i]),
        }
    }

    fn apply(&self, v: &Vec3) -> Vec3 {
        let t = mat_vec(&self.rot, v);
        [0, 1, 2].map(|i| self.pos[i] + t[i])
    }
}

// ---------------------------------------------------------------------------------------------
// Mass properties.

/// Mass, centre of mass and inertia about the centre of mass, all in one frame.
#[derive(Clone, Debug, PartialEq)]
struct MassProps {
    mass: f64,
    com: Vec3,
    inertia: Mat3,
}

/// A URDF link's `<inertial>`, in the frame `frame` (`None`: the link frame itself).
fn mass_props(inertial: &Inertial, frame: Option<&Frame>) -> MassProps {
    let o = &inertial.origin;
    let i = &inertial.inertia;
    let mut inertia = [
        [i.ixx, i.ixy, i.ixz],
        [i.ixy, i.iyy, i.iyz],
        [i.ixz, i.iyz, i.izz],
    ];
    let mut com = *o.xyz;
    if *o.rpy != [0.0; 3] {
        inertia = tidy_tensor(rotate_tensor(&rpy_to_matrix(*o.rpy), &inertia));
    }
    if let Some(f) = frame {
        com = tidy_vec(f.apply(&com));
        inertia = tidy_tensor(rotate_tensor(&f.rot, &inertia));
    }
    MassProps {
        mass: inertial.mass.value,
        com,
        inertia,
    }
}

/// The rigid union of bodies given in one frame.
fn combine(parts: &[MassProps]) -> MassProps {
    if let [one] = parts {
        return one.clone();
    }
    let mass: f64 = parts.iter().map(|p| p.mass).sum();
    let com = if mass > 0.0 {
        tidy_vec([0, 1, 2].map(|k| parts.iter().map(|p| p.mass * p.com[k]).sum::<f64>() / mass))
    } else {
        [0.0; 3]
    };
    let mut inertia = [[0.0; 3]; 3];
    for p in parts {
        let d = [0, 1, 2].map(|k| p.com[k] - com[k]);
        let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        for a in 0..3 {
            for b in 0..3 {
                let delta = if a == b { d2 } else { 0.0 };
                inertia[a][b] += p.inertia[a][b] + p.mass * (delta - d[a] * d[b]);
            }
        }
    }
    MassProps {
        mass,
        com,
        inertia: tidy_tensor(inertia),
    }
}

// ---------------------------------------------------------------------------------------------
// The URDF tree.

struct Tree<'a> {
    robot: &'a Robot,
    /// Joint that has the link as its child.
    parent_joint: Vec<Option<usize>>,
    /// Joints that have the link as their parent, in declaration order.
    child_joints: Vec<Vec<usize>>,
    /// Parent and child link of every joint.
    joint_links: Vec<(usize, usize)>,
    link_index: BTreeMap<&'a str, usize>,
}

impl<'a> Tree<'a> {
    fn new(robot: &'a Robot) -> Result<Tree<'a>, ImportError> {
        if robot.links.is_empty() {
            return Err(ImportError::NoLinks);
        }
        let mut link_index = BTreeMap::new();
        for (i, l) in robot.links.iter().enumerate() {
            if link_index.insert(l.name.as_str(), i).is_some() {
                return Err(ImportError::DuplicateLink(l.name.clone()));
            }
        }
        let mut joint_names = BTreeSet::new();
        let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
        let mut child_joints = vec![Vec::new(); robot.links.len()];
        let mut joint_links = Vec::new();
        for (ji, j) in robot.joints.iter().enumerate() {
            if !joint_names.insert(j.name.as_str()) {
                return Err(ImportError::DuplicateJoint(j.name.clone()));
            }
            let find = |link: &str| {
                link_index
                    .get(link)
                    .copied()
                    .ok_or_else(|| ImportError::UnknownLink {
                        joint: j.name.clone(),
                        link: link.to_string(),
                    })
            };
            let (p, c) = (find(&j.parent.link)?, find(&j.child.link)?);
            if let Some(first) = parent_joint[c] {
                return Err(ImportError::MultipleParents {
                    link: j.child.link.clone(),
                    first: robot.joints[first].name.clone(),
                    second: j.name.clone(),
                });
            }
            parent_joint[c] = Some(ji);
            child_joints[p].push(ji);
            joint_links.push((p, c));
        }
        Ok(Tree {
            robot,
            parent_joint,
            child_joints,
            joint_links,
            link_index,
        })
    }

    fn link_name(&self, l: usize) -> &'a str {
        &self.robot.links[l].name
    }

    fn find_link(&self, role: &'static str, name: &str) -> Result<usize, ImportError> {
        self.link_index
            .get(name)
            .copied()
            .ok_or_else(|| ImportError::NoSuchLink {
                role,
                link: name.to_string(),
            })
    }

    /// The topmost ancestor of `l`.
    fn top_of(&self, mut l: usize) -> Result<usize, ImportError> {
        for _ in 0..=self.robot.links.len() {
            match self.parent_joint[l] {
                None => return Ok(l),
                Some(j) => l = self.joint_links[j].0,
            }
        }
        Err(ImportError::Cycle(self.link_name(l).to_string()))
    }

    /// The unique root link.
    fn root(&self) -> Result<usize, ImportError> {
        let roots: Vec<usize> = (0..self.robot.links.len())
            .filter(|&l| self.parent_joint[l].is_none())
            .collect();
        match roots.as_slice() {
            [] => Err(ImportError::Cycle(self.link_name(0).to_string())),
            [r] => Ok(*r),
            _ => Err(ImportError::MultipleRoots(
                roots
                    .iter()
                    .map(|&l| self.link_name(l).to_string())
                    .collect(),
            )),
        }
    }

    /// Joints on the path from `base` down to `tip`.
    fn path(&self, base: usize, tip: usize) -> Result<BTreeSet<usize>, ImportError> {
        let mut joints = BTreeSet::new();
        let mut l = tip;
        while l != base {
            match self.parent_joint[l] {
                Some(j) if joints.insert(j) => l = self.joint_links[j].0,
                Some(_) => return Err(ImportError::Cycle(self.link_name(l).to_string())),
                None => {
                    return Err(ImportError::NoPath {
                        base: self.link_name(base).to_string(),
                        tip: self.link_name(tip).to_string(),
                    })
                }
            }
        }
        Ok(joints)
    }
}

// ---------------------------------------------------------------------------------------------
// Import.

/// One moving joint of the output with the rigid body it carries.
struct Body {
    /// URDF joint and its child link.
    joint: usize,
    link: usize,
    /// Body the joint hangs on (`None`: the base).
    parent: Option<usize>,
    xyz: Vec3,
    rpy: Vec3,
    axis: Vec3,
    /// Mass properties of the link and of everything fixed to it, in the link frame.
    parts: Vec<MassProps>,
    /// Links merged into this body through fixed joints: (link, fixed joint, the link's frame
    /// in this body's link frame).
    merged: Vec<(usize, usize, Frame)>,
}

/// How the depth-first walk reached a link.
enum Via {
    Base,
    Fixed {
        joint: usize,
        body: Option<usize>,
        frame: Frame,
    },
    Moving {
        joint: usize,
        parent: Option<usize>,
        /// The parent link's frame in the parent body's frame (`None`: identical).
        frame: Option<Frame>,
    },
}

struct Imported {
    base: usize,
    bodies: Vec<Body>,
    /// Links fixed to the base (their mass properties are dropped).
    fixed_to_base: Vec<usize>,
    /// Their frames in the base frame, in the same order.
    base_frames: Vec<Frame>,
    /// Whether some link's inertia violates the triangle inequality.
    triangle_violated: Vec<usize>,
    /// Links whose inertia was rounding noise that is not positive semi-definite (set to zero).
    noise_zeroed: Vec<usize>,
    /// Number of URDF links visited.
    visited: usize,
}

/// An inertia tensor that is not positive semi-definite but smaller than the link's mass at
/// this radius (metres) is taken for rounding noise of a point mass.
const NOISE_RADIUS: f64 = 1e-6;

fn check_finite(values: &[f64], what: impl FnOnce() -> String) -> Result<(), ImportError> {
    if values.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(ImportError::NonFinite { what: what() })
    }
}

fn walk(
    tree: &Tree<'_>,
    base: usize,
    only: Option<&BTreeSet<usize>>,
) -> Result<Imported, ImportError> {
    let robot = tree.robot;
    let mut out = Imported {
        base,
        bodies: Vec::new(),
        fixed_to_base: Vec::new(),
        base_frames: Vec::new(),
        triangle_violated: Vec::new(),
        noise_zeroed: Vec::new(),
        visited: 0,
    };
    let mut seen = vec![false; robot.links.len()];
    let mut stack = vec![(base, Via::Base)];
    while let Some((l, via)) = stack.pop() {
        if std::mem::replace(&mut seen[l], true) {
            return Err(ImportError::Cycle(tree.link_name(l).to_string()));
        }
        out.visited += 1;
        // Where this link's frame is: in which body, at which transform (None: the body frame).
        let (body, frame) = match via {
            Via::Base => (None, None),
            Via::Fixed { joint, body, frame } => {
                match body {
                    Some(b) => out.bodies[b].merged.push((l, joint, frame)),
                    None => {
                        out.fixed_to_base.push(l);
                        out.base_frames.push(frame);
                    }
                }
                (body, Some(frame))
            }
            Via::Moving {
                joint,
                parent,
                frame,
            } => {
                let j = &robot.joints[joint];
                let raw_axis = *j.axis.xyz;
                let norm = raw_axis.iter().map(|x| x * x).sum::<f64>().sqrt();
                if norm < 1e-12 {
                    return Err(ImportError::ZeroAxis {
                        joint: j.name.clone(),
                    });
                }
                let axis = raw_axis.map(|x| x / norm);
                let (xyz, rpy) = match frame {
                    None => (*j.origin.xyz, *j.origin.rpy),
                    // A pure translation (the common case) keeps the URDF angles as written.
                    Some(f) if f.rot == IDENTITY => {
                        (f.then(&Frame::from_pose(&j.origin)).pos, *j.origin.rpy)
                    }
                    Some(f) => {
                        let t = f.then(&Frame::from_pose(&j.origin));
                        (tidy_vec(t.pos), tidy_vec(matrix_to_rpy(&t.rot)))
                    }
                };
                out.bodies.push(Body {
                    joint,
                    link: l,
                    parent,
                    xyz,
                    rpy,
                    axis,
                    parts: Vec::new(),
                    merged: Vec::new(),
                });
                (Some(out.bodies.len() - 1), None)
            }
        };

        // Mass properties (the base's are dropped unchecked).
        if let Some(b) = body {
            let link = &robot.links[l];
            let inertial = &link.inertial;
            let i = &inertial.inertia;
            check_finite(
                &[
                    inertial.mass.value,
                    i.ixx,
                    i.ixy,
                    i.ixz,
                    i.iyy,
                    i.iyz,
                    i.izz,
                ]
                .into_iter()
                .chain(*inertial.origin.xyz)
                .chain(*inertial.origin.rpy)
                .collect::<Vec<_>>(),
                || format!("the `<inertial>` of link `{}`", link.name),
            )?;
            if inertial.mass.value < 0.0 {
                return Err(ImportError::NegativeMass {
                    link: link.name.clone(),
                    mass: inertial.mass.value,
                });
            }
            let tensor = [
                [i.ixx, i.ixy, i.ixz],
                [i.ixy, i.iyy, i.iyz],
                [i.ixz, i.iyz, i.izz],
            ];
            let eig = symmetric_eigenvalues(tensor);
            let scale = eig.iter().fold(0.0f64, |a, b| a.max(b.abs())).max(1e-300);
            let mut inertial = inertial.clone();
            if eig[0] < -1e-12 * scale {
                // iCub writes `ixz="1.35525e-20"` and zeros for a 0.27 kg link: below the
                // inertia of its mass at 1 µm, that is rounding noise of a point mass.
                if scale > inertial.mass.value * NOISE_RADIUS * NOISE_RADIUS {
                    return Err(ImportError::NotPositiveSemiDefinite {
                        link: link.name.clone(),
                        moments: eig,
                    });
                }
                inertial.inertia = urdf_rs::Inertia::default();
                out.noise_zeroed.push(l);
            } else if eig[0] + eig[1] < eig[2] * (1.0 - 1e-9) {
                out.triangle_violated.push(l);
            }
            out.bodies[b]
                .parts
                .push(mass_props(&inertial, frame.as_ref()));
        }

        // Children, pushed in reverse so that they are visited in declaration order.
        for &ji in tree.child_joints[l].iter().rev() {
            if only.is_some_and(|set| !set.contains(&ji)) {
                continue;
            }
            let j = &robot.joints[ji];
            check_finite(
                &j.origin
                    .xyz
                    .iter()
                    .chain(j.origin.rpy.iter())
                    .copied()
                    .collect::<Vec<_>>(),
                || format!("the `<origin>` of joint `{}`", j.name),
            )?;
            let child = tree.joint_links[ji].1;
            let via = match j.joint_type {
                JointType::Fixed => Via::Fixed {
                    joint: ji,
                    body,
                    frame: frame
                        .unwrap_or(Frame::IDENTITY)
                        .then(&Frame::from_pose(&j.origin)),
                },
                JointType::Revolute | JointType::Continuous | JointType::Prismatic => {
                    check_finite(&*j.axis.xyz, || {
                        format!("the `<axis>` of joint `{}`", j.name)
                    })?;
                    Via::Moving {
                        joint: ji,
                        parent: body,
                        frame,
                    }
                }
                JointType::Floating | JointType::Planar | JointType::Spherical => {
                    return Err(ImportError::UnsupportedJoint {
                        joint: j.name.clone(),
                        kind: format!("{:?}", j.joint_type).to_lowercase(),
                    })
                }
            };
            stack.push((child, via));
        }
    }
    Ok(out)
}

/// Converts URDF text into iqv model YAML.
pub fn urdf_to_yaml(urdf_text: &str, opts: &ImportOptions) -> Result<String, ImportError> {
    import(urdf_text, opts).map(|i| i.yaml)
}

/// An imported URDF.
#[derive(Clone, Debug)]
pub struct Import {
    /// The model.
    pub yaml: String,
    /// What the import left out or changed that a user must know now, one line each
    /// (`note: …`, `warning: …`), for stderr: mass dropped with the tip or base link, a legged
    /// robot imported fixed-base, mimic couplings not enforced.
    pub notes: Vec<String>,
}

/// Converts URDF text into iqv model YAML, with [`Import::notes`].
pub fn import(urdf_text: &str, opts: &ImportOptions) -> Result<Import, ImportError> {
    let snapped = opts
        .snap_angles
        .map(|tol| snap::snap_urdf(urdf_text, tol))
        .transpose()?;
    let urdf_text = snapped.as_ref().map_or(urdf_text, |s| s.text.as_str());
    let snap_doc = match (&snapped, opts.snap_angles) {
        (Some(s), Some(tol)) => snap::doc_lines(tol, &s.snapped),
        _ => Vec::new(),
    };
    scan::check(urdf_text)?;
    let parsed = parse::parse(urdf_text)?;
    convert(&parsed, opts, snap_doc).map_err(|e| locate(e, &parsed))
}

impl ImportError {
    /// The error itself, without the position [`ImportError::At`] adds.
    pub fn kind(&self) -> &ImportError {
        match self {
            ImportError::At { error, .. } => error,
            e => e,
        }
    }
}

/// Adds where the link or joint an error names is declared.
fn locate(e: ImportError, parsed: &parse::Parsed) -> ImportError {
    let robot = &parsed.robot;
    let link = |name: &str, nth: usize| {
        robot
            .links
            .iter()
            .zip(&parsed.link_at)
            .filter(|(l, _)| l.name == name)
            .nth(nth)
            .map(|(_, at)| *at)
    };
    let joint = |name: &str, nth: usize| {
        robot
            .joints
            .iter()
            .zip(&parsed.joint_at)
            .filter(|(j, _)| j.name == name)
            .nth(nth)
            .map(|(_, at)| *at)
    };
    let at = match &e {
        ImportError::NoLinks => Some(parsed.robot_at),
        ImportError::DuplicateLink(l) => link(l, 1),
        ImportError::DuplicateJoint(j) => joint(j, 1),
        ImportError::Cycle(l) => link(l, 0),
        ImportError::MultipleParents { second: j, .. }
        | ImportError::UnknownLink { joint: j, .. }
        | ImportError::UnsupportedJoint { joint: j, .. }
        | ImportError::ZeroAxis { joint: j }
        | ImportError::NegativeFriction { joint: j, .. } => joint(j, 0),
        ImportError::NegativeMass { link: l, .. }
        | ImportError::NotPositiveSemiDefinite { link: l, .. } => link(l, 0),
        _ => None,
    };
    match at {
        Some((line, column)) => ImportError::At {
            line,
            column,
            error: Box::new(e),
        },
        None => e,
    }
}

fn convert(
    parsed: &parse::Parsed,
    opts: &ImportOptions,
    snap_doc: Vec<String>,
) -> Result<Import, ImportError> {
    let robot = &parsed.robot;
    let tree = Tree::new(robot)?;
    let tip = opts
        .tip_link
        .as_deref()
        .map(|t| tree.find_link("tip", t))
        .transpose()?;
    let base = match (&opts.base_link, tip) {
        (Some(b), _) => tree.find_link("base", b)?,
        (None, Some(t)) => tree.top_of(t)?,
        (None, None) => tree.root()?,
    };
    let only = tip.map(|t| tree.path(base, t)).transpose()?;
    let imported = walk(&tree, base, only.as_ref())?;
    if imported.bodies.is_empty() {
        return Err(ImportError::NoMovingJoints {
            base: tree.link_name(base).to_string(),
        });
    }
    if opts.base_link.is_none() && tip.is_none() && imported.visited < robot.links.len() {
        // One root and every link has at most one parent: the rest hang in a cycle.
        let lost = (0..robot.links.len())
            .find(|&l| tree.top_of(l).is_err())
            .unwrap_or(0);
        return Err(ImportError::Cycle(tree.link_name(lost).to_string()));
    }
    for b in &imported.bodies {
        let j = &robot.joints[b.joint];
        if let Some(d) = &j.dynamics {
            check_finite(&[d.damping, d.friction], || {
                format!("the `<dynamics>` of joint `{}`", j.name)
            })?;
            for (what, value) in [("damping", d.damping), ("friction", d.friction)] {
                if value < 0.0 {
                    return Err(ImportError::NegativeFriction {
                        joint: j.name.clone(),
                        what,
                        value,
                    });
                }
            }
        }
    }
    let links = imported.bodies.len();
    let named = opts.inertials.named(links);
    let mut notes = notes::notes(&tree, &imported, base, tip);
    if !named && opts.inertials == Inertials::Auto {
        notes.push(format!(
            "warning: {links} moving links would need {} inertial parameters, more than the \
             {MAX_PARAMETERS} a model may declare (E0046): their masses, centres of mass and \
             inertias are written as numbers instead (fixed at generation time, like `--bake`)",
            links * PARAMETERS_PER_LINK
        ));
    }
    Ok(Import {
        yaml: write_yaml(&tree, &imported, opts, tip, &snap_doc, named),
        notes,
    })
}

// ---------------------------------------------------------------------------------------------
// Output.

use crate::model::RUST_KEYWORDS;

/// Lowercase ASCII letters, digits and single `_` (other characters become `_`), no leading or
/// trailing `_`; possibly empty.
fn snake(s: &str) -> String {
    let mut out = String::new();
    for c in s.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.is_empty() && !out.ends_with('_') {
            out.push('_');
        }
    }
    while out.ends_with('_') {
        out.pop();
    }
    out
}

/// A model name: a snake_case identifier that is not a Rust keyword.
fn model_name(s: &str) -> String {
    let n = snake(s);
    if n.is_empty() {
        "robot".to_string()
    } else if n.starts_with(|c: char| c.is_ascii_digit()) {
        format!("robot_{n}")
    } else if RUST_KEYWORDS.contains(&n.as_str()) {
        format!("{n}_robot")
    } else {
        n
    }
}

/// A number that reads back as the same `f64` (and never `-0.0`).
fn num(x: f64) -> String {
    let x = if x == 0.0 { 0.0 } else { x };
    format!("{x:?}")
}

fn nums(v: &[f64]) -> String {
    format!(
        "[{}]",
        v.iter().map(|&x| num(x)).collect::<Vec<_>>().join(", ")
    )
}

/// A YAML string: plain when that is unambiguous, double-quoted otherwise.
fn yaml_str(s: &str) -> String {
    const RESERVED: [&str; 13] = [
        "null", "true", "false", "yes", "no", "on", "off", "y", "n", "inf", "infinity", "nan", "",
    ];
    let plain = s.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | '/'))
        && !RESERVED.contains(&s.to_ascii_lowercase().as_str());
    if plain {
        return s.to_string();
    }
    let mut out = String::from('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() || matches!(c, '\u{2028}' | '\u{2029}' | '\u{feff}') => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A name for prose (doc string, comments): control characters replaced.
fn prose(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_control() || matches!(c, '\u{2028}' | '\u{2029}' | '\u{feff}') {
                '?'
            } else {
                c
            }
        })
        .collect()
}

/// A body's inertial values with their parameter prefixes, in the order written: mass, centre
/// of mass, inertia `xx, yy, zz, xy, xz, yz`.
fn inertial_values(p: &MassProps) -> [(&'static str, f64); PARAMETERS_PER_LINK] {
    let i = &p.inertia;
    [
        ("m", p.mass),
        ("cx", p.com[0]),
        ("cy", p.com[1]),
        ("cz", p.com[2]),
        ("ixx", i[0][0]),
        ("iyy", i[1][1]),
        ("izz", i[2][2]),
        ("ixy", i[0][1]),
        ("ixz", i[0][2]),
        ("iyz", i[1][2]),
    ]
}

fn write_yaml(
    tree: &Tree<'_>,
    imp: &Imported,
    opts: &ImportOptions,
    tip: Option<usize>,
    snap_doc: &[String],
    named: bool,
) -> String {
    let robot = tree.robot;
    let lname = |l: usize| prose(tree.link_name(l));
    let jname = |j: usize| prose(&robot.joints[j].name);

    // Output link (and frame) names: URDF names, except that `base` is reserved for the ground.
    let urdf_names: BTreeSet<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
    let out_name = |l: usize| {
        let n = tree.link_name(l);
        if n != "base" {
            return n.to_string();
        }
        (1..)
            .map(|k| format!("base_{k}"))
            .find(|c| !urdf_names.contains(c.as_str()))
            .unwrap_or_default()
    };
    let link_names: Vec<String> = imp.bodies.iter().map(|b| out_name(b.link)).collect();
    // Parameter suffixes: snake_case link names, made unique.
    let mut used = BTreeSet::new();
    let suffixes: Vec<String> = link_names
        .iter()
        .map(|n| {
            let s = match snake(n) {
                s if s.is_empty() => "link".to_string(),
                s => s,
            };
            let unique = (1..)
                .map(|k| {
                    if k == 1 {
                        s.clone()
                    } else {
                        format!("{s}_{k}")
                    }
                })
                .find(|c| !used.contains(c))
                .unwrap_or_default();
            used.insert(unique.clone());
            unique
        })
        .collect();

    // Doc string.
    let mut doc = vec![format!(
        "Imported from the URDF robot `{}` by `iqv import-urdf`.",
        prose(&robot.name)
    )];
    match tip {
        Some(t) => doc.push(format!(
            "Only the chain from link `{}` to link `{}` is imported.",
            lname(imp.base),
            lname(t)
        )),
        None if opts.base_link.is_some() && imp.visited < robot.links.len() => doc.push(format!(
            "Only link `{}` and the links below it are imported.",
            lname(imp.base)
        )),
        None => {}
    }
    let mut base_line = format!(
        "Link `{}` is the fixed base; its mass properties are not part of the model",
        lname(imp.base)
    );
    if imp.fixed_to_base.is_empty() {
        base_line.push('.');
    } else {
        let names: Vec<String> = imp.fixed_to_base.iter().map(|&l| lname(l)).collect();
        let _ = write!(
            base_line,
            ", nor are those of the links fixed to it ({}).",
            list(&names)
        );
    }
    doc.push(base_line);
    let continuous = imp
        .bodies
        .iter()
        .any(|b| robot.joints[b.joint].joint_type == JointType::Continuous);
    doc.push(format!(
        "{}Joint limits, calibration and safety controllers are not imported.",
        if continuous {
            "Continuous joints are revolute joints here. "
        } else {
            ""
        }
    ));
    let merged: Vec<String> = imp
        .bodies
        .iter()
        .zip(&link_names)
        .flat_map(|(b, n)| {
            b.merged.iter().map(move |&(l, j, _)| {
                format!("`{}` into `{}` (joint `{}`)", lname(l), prose(n), jname(j))
            })
        })
        .collect();
    if !merged.is_empty() {
        doc.push(format!(
            "Links on fixed joints are merged into the link that carries them: {}.",
            merged.join(", ")
        ));
    }
    doc.push(if named {
        "Masses, centres of mass and inertias (about the centre of mass, in link axes) are the \
         parameters `m_<link>`, `cx_<link>`…, `ixx_<link>`…; links without `<inertial>` are \
         massless."
            .to_string()
    } else {
        format!(
            "Masses, centres of mass and inertias (about the centre of mass, in link axes) are \
             numbers, not parameters{}; links without `<inertial>` are massless.",
            if opts.inertials == Inertials::Auto {
                format!(
                    " ({} of them would exceed the {MAX_PARAMETERS} parameters a model may declare)",
                    imp.bodies.len() * PARAMETERS_PER_LINK
                )
            } else {
                String::new()
            }
        )
    });
    let has_friction = imp.bodies.iter().any(|b| {
        robot.joints[b.joint]
            .dynamics
            .as_ref()
            .is_some_and(|d| d.damping != 0.0 || d.friction != 0.0)
    });
    if has_friction {
        doc.push(
            "Joint friction comes from `<dynamics>`: damping is viscous, friction is Coulomb \
             friction."
                .to_string(),
        );
    }
    if !imp.triangle_violated.is_empty() {
        let names: Vec<String> = imp.triangle_violated.iter().map(|&l| lname(l)).collect();
        doc.push(format!(
            "The inertias of {} violate the triangle inequality; the check is a warning here.",
            list(&names)
        ));
    }
    if !imp.noise_zeroed.is_empty() {
        let names: Vec<String> = imp.noise_zeroed.iter().map(|&l| lname(l)).collect();
        doc.push(format!(
            "The URDF inertias of {} are rounding noise (below the link's mass at 1 µm) and not \
             positive semi-definite; they are imported as zero (point masses).",
            list(&names)
        ));
    }
    for b in &imp.bodies {
        if let Some(m) = &robot.joints[b.joint].mimic {
            doc.push(format!(
                "WARNING: joint `{}` mimics joint `{}` in the URDF (multiplier {}, offset {}); \
                 here it is an independent coordinate and the coupling is not enforced.",
                jname(b.joint),
                prose(&m.joint),
                m.multiplier.unwrap_or(1.0),
                m.offset.unwrap_or(0.0)
            ));
        }
    }

    doc.extend(snap_doc.iter().map(|l| prose(l)));

    let mut y = String::new();
    let _ = writeln!(
        y,
        "# Generated by `iqv import-urdf` from the URDF robot `{}`.",
        prose(&robot.name)
    );
    let name = model_name(opts.name.as_deref().unwrap_or(&robot.name));
    let _ = writeln!(y, "name: {name}");
    y.push_str("doc: |-\n");
    for line in &doc {
        let _ = writeln!(y, "  {line}");
    }
    y.push_str("gravity: [0, 0, -9.81]\n");
    if !imp.triangle_violated.is_empty() {
        y.push_str("checks: { triangle_inequality: warn }\n");
    }

    // Parameters.
    let props: Vec<MassProps> = imp.bodies.iter().map(|b| combine(&b.parts)).collect();
    if named {
        y.push_str("parameters:\n");
        for ((p, s), n) in props.iter().zip(&suffixes).zip(&link_names) {
            let _ = writeln!(y, "  # {}", prose(n));
            for (key, v) in inertial_values(p) {
                let _ = writeln!(y, "  {key}_{s}: {}", num(v));
            }
        }
    }

    // Joints.
    y.push_str("joints:\n");
    for b in &imp.bodies {
        let j = &robot.joints[b.joint];
        let kind = match j.joint_type {
            JointType::Prismatic => "prismatic",
            _ => "revolute",
        };
        let parent = match b.parent {
            None => "base".to_string(),
            Some(p) => yaml_str(&link_names[p]),
        };
        let _ = writeln!(y, "  - name: {}", yaml_str(&j.name));
        if j.joint_type == JointType::Continuous {
            y.push_str("    # continuous in the URDF\n");
        }
        let _ = writeln!(y, "    type: {kind}");
        let _ = writeln!(y, "    parent: {parent}");
        let _ = writeln!(
            y,
            "    origin: {{ xyz: {}, rpy: {} }}",
            nums(&b.xyz),
            nums(&b.rpy)
        );
        let _ = writeln!(y, "    axis: {}", nums(&b.axis));
    }

    // Links.
    y.push_str("links:\n");
    for (((b, s), n), p) in imp
        .bodies
        .iter()
        .zip(&suffixes)
        .zip(&link_names)
        .zip(&props)
    {
        let _ = writeln!(y, "  - name: {}", yaml_str(n));
        let _ = writeln!(y, "    joint: {}", yaml_str(&robot.joints[b.joint].name));
        for &(l, j, _) in &b.merged {
            let _ = writeln!(
                y,
                "    # includes link `{}` (fixed joint `{}`){}",
                lname(l),
                jname(j),
                if robot.links[l].inertial.mass.value == 0.0 {
                    ", massless"
                } else {
                    ""
                }
            );
        }
        if named {
            let _ = writeln!(y, "    mass: m_{s}");
            let _ = writeln!(y, "    com: [cx_{s}, cy_{s}, cz_{s}]");
            let _ = writeln!(
                y,
                "    inertia: {{ xx: ixx_{s}, yy: iyy_{s}, zz: izz_{s}, xy: ixy_{s}, xz: ixz_{s}, yz: iyz_{s} }}"
            );
        } else {
            let v = inertial_values(p).map(|(_, v)| num(v));
            let _ = writeln!(y, "    mass: {}", v[0]);
            let _ = writeln!(y, "    com: [{}, {}, {}]", v[1], v[2], v[3]);
            let _ = writeln!(
                y,
                "    inertia: {{ xx: {}, yy: {}, zz: {}, xy: {}, xz: {}, yz: {} }}",
                v[4], v[5], v[6], v[7], v[8], v[9]
            );
        }
    }

    if has_friction {
        let (viscous, coulomb): (Vec<f64>, Vec<f64>) = imp
            .bodies
            .iter()
            .map(|b| {
                robot.joints[b.joint]
                    .dynamics
                    .as_ref()
                    .map_or((0.0, 0.0), |d| (d.damping, d.friction))
            })
            .unzip();
        y.push_str("friction:\n");
        let _ = writeln!(y, "  viscous: {}", nums(&viscous));
        let _ = writeln!(y, "  coulomb: {}", nums(&coulomb));
    }

    // Named frames: links fixed to the base, then the merged links body by body.
    let on_base = imp.fixed_to_base.iter().zip(&imp.base_frames);
    let frames: Vec<(usize, String, &Frame)> = on_base
        .map(|(&l, f)| (l, "base".to_string(), f))
        .chain(
            imp.bodies
                .iter()
                .zip(&link_names)
                .flat_map(|(b, n)| b.merged.iter().map(move |(l, _, f)| (*l, yaml_str(n), f))),
        )
        .collect();
    if !frames.is_empty() {
        y.push_str("frames:\n");
        for (l, on, f) in frames {
            let _ = writeln!(y, "  - name: {}", yaml_str(&out_name(l)));
            let _ = writeln!(y, "    link: {on}");
            let _ = writeln!(
                y,
                "    origin: {{ xyz: {}, rpy: {} }}",
                nums(&tidy_vec(f.pos)),
                nums(&tidy_vec(matrix_to_rpy(&f.rot)))
            );
        }
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Mat3, b: &Mat3, tol: f64) -> bool {
        a.iter()
            .flatten()
            .zip(b.iter().flatten())
            .all(|(x, y)| (x - y).abs() <= tol)
    }

    #[test]
    fn rpy_round_trips_including_gimbal_lock() {
        use std::f64::consts::FRAC_PI_2;
        let mut cases = vec![
            [0.0, 0.0, 0.0],
            [0.1, -0.2, 0.3],
            [3.0, 1.5, -3.0],
            [0.3, FRAC_PI_2, 0.0],
            [0.3, -FRAC_PI_2, 1.2],
            [-2.0, FRAC_PI_2 - 1e-9, 0.7],
            [1.0, -FRAC_PI_2 + 1e-13, -0.4],
            [std::f64::consts::PI, 0.0, std::f64::consts::PI],
        ];
        // A deterministic spread of angles.
        let mut s = 12345u64;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..500 {
            cases.push([
                (next() - 0.5) * 6.5,
                (next() - 0.5) * 3.2,
                (next() - 0.5) * 6.5,
            ]);
        }
        for rpy in cases {
            let r = rpy_to_matrix(rpy);
            let back = matrix_to_rpy(&r);
            assert!(
                close(&rpy_to_matrix(back), &r, 1e-12),
                "{rpy:?} -> {back:?}"
            );
            assert!(back[1].abs() <= FRAC_PI_2 + 1e-15);
        }
        // Composed rotations at exact gimbal lock come out canonical.
        let r = mat_mul(
            &rpy_to_matrix([0.0, FRAC_PI_2, 0.0]),
            &rpy_to_matrix([0.3, 0.0, 0.0]),
        );
        let back = matrix_to_rpy(&r);
        assert!((back[0] - 0.3).abs() < 1e-12 && back[2] == 0.0, "{back:?}");
    }

    #[test]
    fn parallel_axis_of_two_point_masses() {
        let p = |m: f64, x: f64| MassProps {
            mass: m,
            com: [x, 0.0, 0.0],
            inertia: [[0.0; 3]; 3],
        };
        let c = combine(&[p(1.0, 0.0), p(3.0, 2.0)]);
        assert_eq!(c.mass, 4.0);
        assert_eq!(c.com, [1.5, 0.0, 0.0]);
        // 1·1.5² + 3·0.5² = 3 about y and z
        assert_eq!(
            c.inertia,
            [[0.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 3.0]]
        );
    }

    #[test]
    fn names_are_sanitised() {
        assert_eq!(model_name("UR5e Arm"), "ur5e_arm");
        assert_eq!(model_name("3-DOF  arm!"), "robot_3_dof_arm");
        assert_eq!(model_name("type"), "type_robot");
        assert_eq!(model_name("--"), "robot");
        assert_eq!(yaml_str("link_1"), "link_1");
        assert_eq!(yaml_str("a: b"), "\"a: b\"");
        assert_eq!(yaml_str("yes"), "\"yes\"");
        assert_eq!(yaml_str("1st"), "\"1st\"");
        assert_eq!(num(-0.0), "0.0");
        assert_eq!(num(1e-5), "1e-5");
    }
}
