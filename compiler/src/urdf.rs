//! `iqv import-urdf`: a URDF robot description becomes iqv model YAML.
//!
//! The output is ordinary model text for [`crate::load_model_str`], meant to be read and edited:
//!
//! * The root link of the imported tree (the URDF root, or [`ImportOptions::base_link`]) is the
//!   fixed ground `base`; its mass properties, and those of links fixed to it, are dropped.
//!   With [`ImportOptions::floating`] it is instead a free-floating root body (`base: floating`,
//!   the link with `joint: base`) carrying its own mass properties and those of the links fixed
//!   to it; a URDF `floating` joint on the root link makes its child that body (the root link
//!   above it, the world, is left out).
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
//! * `planar` and `spherical` joints, and `floating` joints other than one on the root link with
//!   [`ImportOptions::floating`], are errors (unless left out with `base_link`/`tip_link`).
//! * The URDF is read by `urdf/parse.rs` (visuals, collisions, materials, limits, gazebo and
//!   transmission blocks are skipped unread); every error carries a line and column.
//! * An inertia tensor that is not positive semi-definite but below the link mass at 1 µm is
//!   rounding noise (iCub) and imported as zero.
//! * Mimic joints become the model's `mimic:` (`q_j = a q_master + b`, no coordinate) when
//!   their master joint is imported too, else (or with [`MimicImport::Independent`]) independent
//!   coordinates; the doc string and [`Import::notes`] (stderr) say which for each, and the notes
//!   also give the mass a tip or base link leaves out and say when a legged robot is imported
//!   fixed-base.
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

mod geometry;
mod mass;
mod mimic;
mod notes;
mod parse;
mod scan;
pub mod snap;
mod tree;
mod walk;
mod yaml;

pub use geometry::{matrix_to_rpy, rpy_to_matrix};
pub use mimic::MimicImport;
pub use scan::MAX_URDF_DEPTH;

use crate::model::MAX_PARAMETERS;
use tree::Tree;
use walk::{check_finite, walk};
use yaml::write_yaml;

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
    /// Whether `<mimic>` joints become the model's `mimic:` (default) or independent joints.
    pub mimic: MimicImport,
    /// A free-floating base (`base: floating`): the base link is the root body, with its mass
    /// properties and those of the links fixed to it. Default: the base link is the fixed
    /// ground and its mass is dropped.
    pub floating: bool,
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
    /// A `floating` joint on the base link, imported without [`ImportOptions::floating`].
    #[error(
        "joint `{joint}` is a `floating` joint: import with a floating base (`iqv import-urdf \
         --floating`) to make link `{child}` the free-floating base, or choose `{child}` as the \
         base link to fix it to the ground"
    )]
    FloatingJoint { joint: String, child: String },
    /// [`ImportOptions::floating`] with a robot that has no mass at all.
    #[error(
        "the robot below link `{base}` has no mass: a floating base needs mass (its mass matrix \
         would be zero); give the links `<inertial>` elements or import it fixed-base"
    )]
    MasslessFloating { base: String },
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
        | ImportError::FloatingJoint { joint: j, .. }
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
    // `--floating` on a URDF with a `floating` joint on the base: its child is the root body.
    let free_joint = opts
        .floating
        .then(|| {
            (tree.child_joints[base].iter().copied())
                .find(|&j| robot.joints[j].joint_type == urdf_rs::JointType::Floating)
        })
        .flatten();
    let base = free_joint.map_or(base, |j| tree.joint_links[j].1);
    let only = tip.map(|t| tree.path(base, t)).transpose()?;
    let imported = walk(&tree, base, only.as_ref(), opts.floating)?;
    if imported.bodies.is_empty() {
        return Err(ImportError::NoMovingJoints {
            base: tree.link_name(base).to_string(),
        });
    }
    if let Some(root) = &imported.root {
        let moving: f64 = imported
            .bodies
            .iter()
            .flat_map(|b| &b.parts)
            .map(|p| p.mass)
            .sum();
        if moving + root.iter().map(|p| p.mass).sum::<f64>() <= 0.0 {
            return Err(ImportError::MasslessFloating {
                base: tree.link_name(base).to_string(),
            });
        }
    }
    if opts.base_link.is_none() && tip.is_none() && imported.visited < robot.links.len() {
        // One root and every link has at most one parent: what the walk missed hangs in a
        // cycle, unless the walk began below a floating joint (the links above it are left out).
        let lost = (0..robot.links.len()).find(|&l| tree.top_of(l).is_err());
        if let Some(l) = lost.or(free_joint.is_none().then_some(0)) {
            return Err(ImportError::Cycle(tree.link_name(l).to_string()));
        }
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
    // The root body of a floating base has its ten parameters too.
    let links = imported.bodies.len() + usize::from(opts.floating);
    let named = opts.inertials.named(links);
    let mut notes = notes::notes(&tree, &imported, base, tip, opts.mimic);
    if let Some(j) = free_joint {
        notes.extend(notes::free_joint(&tree, j));
    }
    if !named && opts.inertials == Inertials::Auto {
        notes.push(format!(
            "warning: {links} moving links would need {} inertial parameters, more than the \
             {MAX_PARAMETERS} a model may declare (E0046): their masses, centres of mass and \
             inertias are written as numbers instead (fixed at generation time, like `--bake`)",
            links * PARAMETERS_PER_LINK
        ));
    }
    Ok(Import {
        yaml: write_yaml(&tree, &imported, opts, tip, free_joint, &snap_doc, named),
        notes,
    })
}
