//! Stage 2: validation. A [`crate::parse::ast::ModelFile`] becomes a [`Model`] with resolved names, typed
//! indices and a topological joint order — or a list of diagnostics that say where and why not.
//!
//! Joint placement of every kind (standard DH, modified DH, URDF origin) is normalised here to
//! `before · motion(axis, q + offset) · after`, so later stages see one form only.

mod closed;
mod ctx;
pub mod expr;
mod floating;
mod frames;
pub(crate) mod inertia;
mod mimic;
pub mod names;
mod numeric;
mod pose;
pub mod select;
mod tasks;
mod tree;

pub use expr::Expr;
pub use mimic::Mimic;
pub use numeric::{NumericFrame, NumericJoint, NumericLink, NumericModel, Pose};

use crate::diag::{Diagnostic, Report};
use crate::parse::syntax::BinOp;
use crate::parse::Parsed;
use closed::{lower_mechanism, lower_tree_closure};
use ctx::Ctx;
use expr::did_you_mean;
use frames::lower_frames;
use tasks::lower_tasks;
use tree::{lower_joint, lower_link, topological_order};

/// A model parameter: a run-time field of the generated struct.
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    pub name: String,
    pub default: f64,
}

/// Revolute or prismatic.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum JointKind {
    Revolute,
    Prismatic,
}

/// An elementary fixed transform.
#[derive(Clone, Debug, PartialEq)]
pub enum Elem {
    Trans([Expr; 3]),
    RotX(Expr),
    RotY(Expr),
    RotZ(Expr),
}

/// Rigid body carried by a joint. The inertia is about the centre of mass, in link-frame axes,
/// ordered `[xx, yy, zz, xy, xz, yz]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    pub name: String,
    pub mass: Expr,
    pub com: [Expr; 3],
    pub inertia: [Expr; 6],
}

/// How the joint was placed in the file (kept for documentation of the generated code).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Placement {
    Dh,
    ModifiedDh,
    Origin,
}

/// One joint with its link. The link frame, in the parent link frame, is
/// `before · motion(axis, q + offset) · after`.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    /// Index of the parent joint (whose link this joint hangs on); `None` for the base.
    pub parent: Option<usize>,
    pub placement: Placement,
    pub before: Vec<Elem>,
    pub axis: [Expr; 3],
    pub offset: Expr,
    pub after: Vec<Elem>,
    /// `None` for a joint that carries no link (a massless intermediate body).
    pub link: Option<Link>,
    pub viscous: Expr,
    pub coulomb: Expr,
    /// `Some`: the joint follows another joint and is no generalized coordinate.
    pub mimic: Option<Mimic>,
}

/// A validated mechanism.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    pub name: String,
    pub doc: String,
    pub params: Vec<Param>,
    pub gravity: [Expr; 3],
    /// Joints in generalized-coordinate order: `q[i]` belongs to `joints[i]`, except that mimic
    /// joints are no coordinates ([`Model::coordinate_joints`]).
    pub joints: Vec<Joint>,
    /// Joint indices with every parent before its children.
    pub order: Vec<usize>,
    /// Named frames fixed to links, after the link frames in `FrameKinematics::FRAMES`.
    pub frames: Vec<NamedFrame>,
    /// Operational-space task maps.
    pub tasks: Vec<Task>,
    /// A closed-chain mechanism in coordinates `Q` (then `joints` is empty).
    pub mechanism: Option<Mechanism>,
    /// The model file's `generate:` list (`None`: everything); see [`select`].
    pub generate: Option<select::Request>,
    /// The root body of a floating base (`base: floating`; `None`: fixed to the ground). Joints
    /// with `parent == None` hang on it.
    pub floating: Option<Link>,
}

/// A frame fixed to the link of `joint` (`None`: the base), at `origin` in that link frame.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedFrame {
    pub name: String,
    pub joint: Option<usize>,
    pub origin: Vec<Elem>,
}

/// A closed-chain mechanism: rigid bodies placed by pose expressions in the generalized
/// coordinates `Q` (or a joint tree), and holonomic constraints `Φ(Q) = 0`. In its expressions,
/// `Expr::Var(i)` is coordinate `i`.
#[derive(Clone, Debug, PartialEq)]
pub struct Mechanism {
    pub coordinates: Vec<String>,
    /// Indices of the independent coordinates `q`.
    pub independent: Vec<usize>,
    /// The explicit constraints; the loop closures' rows follow them in `Φ`.
    pub constraints: Vec<Expr>,
    pub bodies: Vec<PoseBody>,
    /// Named output quantities, expressions of `Q`.
    pub outputs: Vec<(String, Expr)>,
    /// Applied forces, in `Expr::Var` over `Q` then `Q̇`.
    pub forces: Vec<AppliedForce>,
    /// Loop closures between points of two bodies (pose bodies, or the links of a joint tree).
    pub loops: Vec<PointLoop>,
    /// Indices of the actuated coordinates.
    pub actuated: Vec<usize>,
}

/// Point `a` on body `a.0` (`None`: the ground) coincides with point `b` along the base axes
/// `axes` (0 = x, 1 = y, 2 = z). A body is an index into [`Mechanism::bodies`] for a
/// pose-body mechanism and the joint whose link carries the point for a joint tree.
#[derive(Clone, Debug, PartialEq)]
pub struct PointLoop {
    pub a: (Option<usize>, [Expr; 3]),
    pub b: (Option<usize>, [Expr; 3]),
    pub axes: Vec<usize>,
}

/// A force at a body point and a torque on the body (base-frame components), as generalized
/// forces `J_Pᵀ F + J_ωᵀ τ`.
#[derive(Clone, Debug, PartialEq)]
pub struct AppliedForce {
    pub name: String,
    /// Index into [`Mechanism::bodies`].
    pub body: usize,
    /// The point of application in the body frame.
    pub point: [Expr; 3],
    pub force: [Expr; 3],
    pub torque: [Expr; 3],
}

/// A rigid body placed by expressions of `Q`: frame origin and rotation in the base frame,
/// mass, centre of mass in the body frame and the inertia tensor about it in body axes
/// (`[xx, yy, zz, xy, xz, yz]`). A planar body is the special case `position = (x, y, 0)`,
/// `rotation = Rz(angle)`, `inertia = (0, 0, I, 0, 0, 0)`.
#[derive(Clone, Debug, PartialEq)]
pub struct PoseBody {
    pub name: String,
    pub position: [Expr; 3],
    pub rotation: Rotation,
    pub mass: Expr,
    pub com: [Expr; 3],
    pub inertia: [Expr; 6],
    /// Declared planar (x, y, angle): its forces are 2-D and its torque one number about the
    /// plane normal (its points, like any body's, have 2 components, z = 0, or 3).
    pub planar: bool,
}

/// The rotation of a pose body.
#[derive(Clone, Debug, PartialEq)]
pub enum Rotation {
    /// `R = R_{a₁}(θ₁)·R_{a₂}(θ₂)⋯`, rotations about the current body axes (0 = x, 1 = y, 2 = z).
    Axes(Vec<(usize, Expr)>),
    /// The matrix by rows, checked orthonormal when the model is lowered.
    Matrix(Box<[[Expr; 3]; 3]>),
}

/// Names a task coordinate can use besides parameters and joint names, in `Expr::Var` order
/// (joint `j` is variable `TASK_VARIABLES.len() + j`).
pub const TASK_VARIABLES: [&str; 15] = [
    "x", "y", "z", "r11", "r12", "r13", "r21", "r22", "r23", "r31", "r32", "r33", "roll", "pitch",
    "yaw",
];

/// The task coordinate that stands for the link frame's whole orientation: three coordinates,
/// the rotation vector `log R`, with the angular-velocity Jacobian as their Jacobian rows.
pub const ORIENTATION: &str = "orientation";

/// An operational-space task: coordinates of a point in frame `frame`.
#[derive(Clone, Debug, PartialEq)]
pub struct Task {
    pub name: String,
    /// The frame carrying the point, in `FrameKinematics::FRAMES` order: joint `j`'s link
    /// frame is `j`, named frame `k` is `joints.len() + k`.
    pub frame: usize,
    /// The point in that frame.
    pub point: [Expr; 3],
    /// Coordinate expressions over [`TASK_VARIABLES`], joint variables and parameters (the
    /// plain coordinates; the orientation's three are not among them).
    pub coordinates: Vec<Expr>,
    /// Where the three [`ORIENTATION`] coordinates sit among the task's coordinates: they
    /// are coordinates `k, k+1, k+2`, the plain ones fill the rest in order.
    pub orientation: Option<usize>,
    /// Source text of each coordinate, the orientation's three included (for documentation).
    pub coordinate_text: Vec<String>,
}

impl Task {
    /// The number of task coordinates (the orientation counts three).
    pub fn dimension(&self) -> usize {
        self.coordinates.len() + if self.orientation.is_some() { 3 } else { 0 }
    }
}

impl Model {
    /// Number of generalized coordinates.
    pub fn dof(&self) -> usize {
        match &self.mechanism {
            Some(m) => m.coordinates.len(),
            None => self.joints.iter().filter(|j| j.mimic.is_none()).count(),
        }
    }

    /// Default parameter values, in declaration order.
    pub fn defaults(&self) -> Vec<f64> {
        self.params.iter().map(|p| p.default).collect()
    }
}

/// Most parameters a model may declare: each is a field of the generated parameter struct
/// (and of its derived `Clone`, `Debug` and `PartialEq`), and the expressions over them are
/// derived symbolically; far beyond any real mechanism (the bundled ones use at most 76).
pub const MAX_PARAMETERS: usize = 1000;

/// Words that cannot be field or module names (all editions; the URDF importer avoids them).
#[cfg(feature = "cli")]
pub(crate) use names::KEYWORDS as RUST_KEYWORDS;

/// Validates a parsed model. Warnings are returned alongside a model; errors instead of it.
pub fn lower(file_name: &str, source: &str, parsed: &Parsed) -> Result<(Model, Report), Report> {
    let f = &parsed.file;
    let mut cx = Ctx {
        source,
        locator: &parsed.locator,
        diags: Vec::new(),
        names: Vec::new(),
        defaults: Vec::new(),
    };

    if let Some(why) = names::module_problem(&f.name) {
        let hint = names::suggest(&f.name, &|_| false);
        cx.report(
            Diagnostic::error(
                "E0041",
                format!("model name `{}` is not a valid module name: {why}", f.name),
            )
            .at("name")
            .label("not usable as a Rust module name")
            .help(format!(
                "use lowercase ASCII letters, digits and `_`, starting with a letter, not a keyword, e.g. `{hint}`"
            )),
        );
    }

    names::check_items(&mut cx, f);

    // Parameters.
    let mut params = Vec::new();
    for (name, default) in &f.parameters.0 {
        let path = format!("parameters.{name}");
        let why = names::snake_problem(name)
            .or_else(|| (name == "pi").then(|| "`pi` is the constant π".to_string()));
        if let Some(why) = why {
            let hint = names::suggest(name, &|c| {
                c == "pi" || f.parameters.0.iter().any(|(n, _)| n == c)
            });
            cx.report(
                Diagnostic::error("E0041", format!("parameter name `{name}` is not usable: {why}"))
                    .at(&path)
                    .located(cx.locator.key(source, &path))
                    .label("not a field name")
                    .help(format!("parameters become Rust fields: lowercase snake_case starting with a letter, not a keyword, not `pi`, e.g. `{hint}`")),
            );
        }
        if params.iter().any(|p: &Param| &p.name == name) {
            cx.report(
                Diagnostic::error("E0020", format!("parameter `{name}` is declared twice"))
                    .at(&path)
                    .label("duplicate"),
            );
            continue;
        }
        params.push(Param {
            name: name.clone(),
            default: *default,
        });
    }
    if params.len() > MAX_PARAMETERS {
        cx.report(
            Diagnostic::error(
                "E0046",
                format!("{} parameters: at most {MAX_PARAMETERS} are supported", params.len()),
            )
            .at("parameters")
            .located(cx.locator.key(source, "parameters"))
            .label("too many parameters")
            .help("write fixed values directly into the expressions instead of naming each one, or split the model"),
        );
    }
    cx.names = params.iter().map(|p| p.name.clone()).collect();
    cx.defaults = params.iter().map(|p| p.default).collect();

    let gravity = match &f.gravity {
        Some(g) => cx.vec3(g, "gravity"),
        None => Some([Expr::num(0.0), Expr::num(0.0), Expr::num(-9.81)]),
    };

    floating::check_supported(&mut cx, f);
    if f.coordinates.is_some() {
        return lower_mechanism(file_name, source, f, cx, params, gravity);
    }
    // `independent`, `constraints`, `loops`, `outputs` and `actuated` make a joint tree a
    // closed chain; pose-expression bodies and their forces need `coordinates`.
    for (key, present) in [
        ("bodies", !f.bodies.is_empty()),
        ("forces", !f.forces.is_empty()),
    ] {
        if present {
            cx.report(
                Diagnostic::error("E0070", format!("`{key}` needs `coordinates` (a closed-chain mechanism)"))
                    .at(key)
                    .located(cx.locator.key(source, key))
                    .label("only for closed-chain mechanisms")
                    .help("declare the generalized coordinates with `coordinates: [...]`, or remove this key"),
            );
        }
    }
    if f.joints.is_empty() {
        cx.report(
            Diagnostic::error("E0050", "the model has no joints")
                .at("joints")
                .label("empty")
                .help("list at least one revolute or prismatic joint"),
        );
    }

    // Links by joint, checking names first so joints can refer to links.
    let mut link_names: Vec<&str> = Vec::new();
    for (i, l) in f.links.iter().enumerate() {
        let path = format!("links[{i}].name");
        if link_names.contains(&l.name.as_str()) {
            cx.report(
                Diagnostic::error("E0020", format!("link `{}` is defined twice", l.name))
                    .at(&path)
                    .label("duplicate name"),
            );
        } else if l.name == "base" {
            cx.report(
                Diagnostic::error("E0020", "`base` is reserved for the fixed ground link")
                    .at(&path)
                    .label("reserved name"),
            );
        }
        link_names.push(&l.name);
    }
    let mut joint_names: Vec<&str> = Vec::new();
    for (i, j) in f.joints.iter().enumerate() {
        if joint_names.contains(&j.name.as_str()) {
            cx.report(
                Diagnostic::error("E0020", format!("joint `{}` is defined twice", j.name))
                    .at(format!("joints[{i}].name"))
                    .label("duplicate name"),
            );
        }
        joint_names.push(&j.name);
    }

    // Which link each joint carries.
    let mut link_of: Vec<Option<usize>> = vec![None; f.joints.len()];
    for (li, l) in f.links.iter().enumerate() {
        let path = format!("links[{li}].joint");
        if floating::is_root_link(f, l) {
            continue;
        }
        match joint_names.iter().position(|n| *n == l.joint) {
            None => {
                let mut d = Diagnostic::error(
                    "E0021",
                    format!(
                        "link `{}` is attached to joint `{}`, which does not exist",
                        l.name, l.joint
                    ),
                )
                .at(&path)
                .label("unknown joint");
                if let Some(c) = did_you_mean(&l.joint, joint_names.iter().copied()) {
                    d = d.help(format!("did you mean `{c}`?"));
                } else if l.joint == "base" {
                    d = d.help("the fixed ground carries no link; for a free-floating root body add `base: floating`");
                }
                cx.report(d);
            }
            Some(ji) => {
                if let Some(prev) = link_of[ji] {
                    cx.report(
                        Diagnostic::error(
                            "E0026",
                            format!(
                                "joint `{}` already carries link `{}`",
                                l.joint, f.links[prev].name
                            ),
                        )
                        .at(&path)
                        .label("second link on one joint")
                        .help("each joint moves exactly one rigid link; merge the two bodies"),
                    );
                } else {
                    link_of[ji] = Some(li);
                }
            }
        }
    }

    // Parents.
    let mut parents: Vec<Option<usize>> = vec![None; f.joints.len()];
    for (ji, j) in f.joints.iter().enumerate() {
        parents[ji] = match &j.parent {
            None => ji.checked_sub(1),
            Some(p) if p == "base" => None,
            Some(p) => match f.links.iter().position(|l| &l.name == p) {
                // A link on an unknown joint was already reported as E0021.
                Some(li) => joint_names.iter().position(|n| *n == f.links[li].joint),
                None => {
                    let mut d = Diagnostic::error(
                        "E0021",
                        format!(
                            "joint `{}` hangs on link `{p}`, which does not exist",
                            j.name
                        ),
                    )
                    .at(format!("joints[{ji}].parent"))
                    .label("unknown link");
                    if let Some(c) = did_you_mean(p, link_names.iter().copied().chain(["base"])) {
                        d = d.help(format!("did you mean `{c}`?"));
                    }
                    cx.report(d);
                    None
                }
            },
        };
    }
    let order = match topological_order(&parents) {
        Ok(o) => o,
        Err(cycle) => {
            let names: Vec<&str> = cycle.iter().map(|&i| joint_names[i]).collect();
            cx.report(
                Diagnostic::error(
                    "E0022",
                    format!(
                        "the joints form a cycle: {} → {}",
                        names.join(" → "),
                        names[0]
                    ),
                )
                .at(format!("joints[{}].parent", cycle[0]))
                .label("closes the cycle")
                .help("a serial chain or tree needs every joint to lead back to `base`"),
            );
            Vec::new()
        }
    };

    // Joints and links.
    let mut joints = Vec::new();
    for (ji, j) in f.joints.iter().enumerate() {
        let link = link_of[ji].and_then(|li| lower_link(&mut cx, &f.links[li], li, &f.checks));
        if link_of[ji].is_some() && link.is_none() {
            continue;
        }
        if let Some(joint) = lower_joint(&mut cx, j, ji, parents[ji], link) {
            joints.push(joint);
        }
    }

    // Friction.
    let dof = f.joints.len();
    let mut viscous = vec![Expr::num(0.0); dof];
    let mut coulomb = vec![Expr::num(0.0); dof];
    if let Some(fr) = &f.friction {
        for (list, out, key) in [
            (&fr.viscous, &mut viscous, "viscous"),
            (&fr.coulomb, &mut coulomb, "coulomb"),
        ] {
            let Some(list) = list else { continue };
            let path = format!("friction.{key}");
            if list.len() != dof {
                cx.report(
                    Diagnostic::error(
                        "E0040",
                        format!(
                            "`{key}` friction has {} entries, the model has {dof} joints",
                            list.len()
                        ),
                    )
                    .at(&path)
                    .label("wrong dimension")
                    .help("give one coefficient per joint, in joint order"),
                );
                continue;
            }
            for (i, raw) in list.iter().enumerate() {
                let p = format!("{path}[{i}]");
                if let Some(e) = cx.expr(raw, &p) {
                    if e.eval(&cx.defaults) < 0.0 {
                        cx.report(
                            Diagnostic::error(
                                "E0030",
                                "friction coefficients must be non-negative",
                            )
                            .at(&p)
                            .label("negative"),
                        );
                    }
                    out[i] = e;
                }
            }
        }
    }

    let root = floating::lower_root(&mut cx, f);
    let frames = lower_frames(&mut cx, f, &link_of);
    let tasks = lower_tasks(&mut cx, f, &link_of, &frames);
    let closed = !f.independent.is_empty()
        || !f.constraints.is_empty()
        || !f.loops.is_empty()
        || !f.outputs.0.is_empty()
        || f.actuated.is_some();
    let mimics = mimic::lower_mimics(&mut cx, f, closed);
    let tree_mechanism = if closed {
        lower_tree_closure(&mut cx, f, &link_of)
    } else {
        None
    };

    let locator = cx.locator;
    let mut diagnostics = cx.diags;
    diagnostics.sort_by_key(|d| d.location.as_ref().map(|l| (l.line, l.column)));
    let report = Report {
        file: file_name.to_string(),
        source: source.to_string(),
        diagnostics,
    };
    if report.has_errors() {
        return Err(report);
    }
    let (Some(gravity), true) = (gravity, joints.len() == dof) else {
        unreachable!("internal compiler error: a lowering failure without a diagnostic");
    };
    for (j, (v, c)) in joints.iter_mut().zip(viscous.into_iter().zip(coulomb)) {
        j.viscous = v;
        j.coulomb = c;
    }
    for (j, m) in joints.iter_mut().zip(mimics) {
        j.mimic = m;
    }
    Ok((
        Model {
            name: f.name.clone(),
            doc: f.doc.trim().to_string(),
            params,
            gravity,
            joints,
            order,
            frames,
            tasks,
            mechanism: tree_mechanism,
            generate: None,
            floating: root,
        },
        report,
    ))
    .and_then(|(m, r)| select::attach(locator, source, m, f.generate.as_deref(), r))
}

/// Applies `op` to two expressions (used by importers that build models programmatically).
pub fn bin(op: BinOp, a: Expr, b: Expr) -> Expr {
    Expr::Bin(op, Box::new(a), Box::new(b))
}
