//! Stage 2: validation. A [`ast::ModelFile`] becomes a [`Model`] with resolved names, typed
//! indices and a topological joint order — or a list of diagnostics that say where and why not.
//!
//! Joint placement of every kind (standard DH, modified DH, URDF origin) is normalised here to
//! `before · motion(axis, q + offset) · after`, so later stages see one form only.

pub mod expr;
pub(crate) mod inertia;
pub mod names;
mod numeric;
pub mod select;

pub use expr::Expr;
pub use numeric::{NumericJoint, NumericLink, NumericModel, Pose};

use crate::diag::{Diagnostic, Report};
use crate::parse::ast::{self, CheckLevel, JointType, RawExpr};
use crate::parse::syntax::{self, BinOp};
use crate::parse::{Locator, Parsed};
use expr::did_you_mean;

/// Whether an expression refers to a context variable.
fn uses_vars(e: &Expr) -> bool {
    e.uses_vars()
}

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
}

/// A validated mechanism.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    pub name: String,
    pub doc: String,
    pub params: Vec<Param>,
    pub gravity: [Expr; 3],
    /// Joints in generalized-coordinate order: `q[i]` belongs to `joints[i]`.
    pub joints: Vec<Joint>,
    /// Joint indices with every parent before its children.
    pub order: Vec<usize>,
    /// Operational-space task maps.
    pub tasks: Vec<Task>,
    /// A closed-chain mechanism in coordinates `Q` (then `joints` is empty).
    pub mechanism: Option<Mechanism>,
    /// The model file's `generate:` list (`None`: everything); see [`select`].
    pub generate: Option<select::Request>,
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

/// An operational-space task: coordinates of a point on the link of `joint`.
#[derive(Clone, Debug, PartialEq)]
pub struct Task {
    pub name: String,
    /// The joint whose link carries the point.
    pub joint: usize,
    /// The point in that link's frame.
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
            None => self.joints.len(),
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

struct Ctx<'a> {
    source: &'a str,
    locator: &'a Locator,
    diags: Vec<Diagnostic>,
    names: Vec<String>,
    defaults: Vec<f64>,
}

impl Ctx<'_> {
    fn report(&mut self, d: Diagnostic) {
        let loc = self.locator.node(self.source, &d.path);
        let d = if d.location.is_none() {
            d.located(loc)
        } else {
            d
        };
        self.diags.push(d);
    }

    fn expr(&mut self, raw: &RawExpr, path: &str) -> Option<Expr> {
        self.expr_with(raw, path, &[])
    }

    /// An expression that may also use the context variables `vars` (checked for finiteness
    /// only when it uses none).
    fn expr_with(&mut self, raw: &RawExpr, path: &str, vars: &[String]) -> Option<Expr> {
        let ast = match syntax::parse(&raw.0) {
            Ok(a) => a,
            Err(e) => {
                let loc = self
                    .locator
                    .in_scalar(self.source, path, e.span.start, e.span.end);
                self.report(
                    Diagnostic::error("E0010", format!("cannot parse expression: {}", e.message))
                        .at(path)
                        .located(loc)
                        .label("here"),
                );
                return None;
            }
        };
        match expr::resolve_with(&ast, &self.names, &self.defaults, vars) {
            Ok(e) => {
                let v = e.eval(&self.defaults);
                if !v.is_finite() && !uses_vars(&e) {
                    let loc = self.locator.in_scalar(self.source, path, 0, raw.0.len());
                    self.report(
                        Diagnostic::error(
                            "E0013",
                            format!(
                                "expression `{}` evaluates to {v} at the default parameter values",
                                raw.0
                            ),
                        )
                        .at(path)
                        .located(loc)
                        .label("not a finite number"),
                    );
                    return None;
                }
                Some(e)
            }
            Err(e) => {
                let loc = self
                    .locator
                    .in_scalar(self.source, path, e.span.start, e.span.end);
                let mut d = Diagnostic::error(e.code, e.message)
                    .at(path)
                    .located(loc)
                    .label(e.label);
                if let Some(h) = e.help {
                    d = d.help(h);
                }
                self.report(d);
                None
            }
        }
    }

    fn vec3(&mut self, raw: &[RawExpr], path: &str) -> Option<[Expr; 3]> {
        if raw.len() != 3 {
            self.report(
                Diagnostic::error(
                    "E0040",
                    format!("expected 3 components, found {}", raw.len()),
                )
                .at(path)
                .label("wrong dimension"),
            );
            return None;
        }
        let x = self.expr(&raw[0], &format!("{path}[0]"));
        let y = self.expr(&raw[1], &format!("{path}[1]"));
        let z = self.expr(&raw[2], &format!("{path}[2]"));
        Some([x?, y?, z?])
    }

    /// A planar 2-vector (`what` names it in the message); absent = zero. `vars` as in
    /// [`Ctx::expr_with`].
    fn opt_vec2(
        &mut self,
        raw: Option<&Vec<RawExpr>>,
        path: &str,
        what: &str,
        vars: &[String],
    ) -> Option<[Expr; 2]> {
        match raw {
            None => Some([Expr::num(0.0), Expr::num(0.0)]),
            Some(v) if v.len() == 2 => {
                let a = self.expr_with(&v[0], &format!("{path}[0]"), vars);
                let b = self.expr_with(&v[1], &format!("{path}[1]"), vars);
                a.zip(b).map(|(a, b)| [a, b])
            }
            Some(v) => {
                self.report(
                    Diagnostic::error(
                        "E0040",
                        format!("a planar {what} has 2 components, found {}", v.len()),
                    )
                    .at(path)
                    .label("wrong dimension"),
                );
                None
            }
        }
    }

    fn opt_vec3(&mut self, raw: Option<&Vec<RawExpr>>, path: &str) -> Option<[Expr; 3]> {
        match raw {
            Some(r) => self.vec3(r, path),
            None => Some(zero3()),
        }
    }

    /// As [`Ctx::opt_vec3`], over the context variables `vars`.
    fn opt_vec3_with(
        &mut self,
        raw: Option<&Vec<RawExpr>>,
        path: &str,
        vars: &[String],
    ) -> Option<[Expr; 3]> {
        match raw {
            None => Some(zero3()),
            Some(v) if v.len() == 3 => {
                let c: Vec<Option<Expr>> = (0..3)
                    .map(|i| self.expr_with(&v[i], &format!("{path}[{i}]"), vars))
                    .collect();
                let [x, y, z]: [Option<Expr>; 3] = c.try_into().ok()?;
                Some([x?, y?, z?])
            }
            Some(v) => {
                self.report(
                    Diagnostic::error("E0040", format!("expected 3 components, found {}", v.len()))
                        .at(path)
                        .label("wrong dimension"),
                );
                None
            }
        }
    }

    /// A point of a loop closure or force: (x, y) in the plane (z = 0) or (x, y, z); absent =
    /// the frame origin.
    fn point(&mut self, raw: Option<&Vec<RawExpr>>, path: &str) -> Option<[Expr; 3]> {
        match raw {
            Some(v) if v.len() == 2 => {
                let [x, y] = self.opt_vec2(Some(v), path, "point", &[])?;
                Some([x, y, Expr::num(0.0)])
            }
            Some(v) if v.len() != 3 => {
                self.report(
                    Diagnostic::error(
                        "E0040",
                        format!("a point has 2 (x, y) or 3 components, found {}", v.len()),
                    )
                    .at(path)
                    .label("wrong dimension"),
                );
                None
            }
            _ => self.opt_vec3(raw, path),
        }
    }

    /// The base axes of a loop closure at `path` (default x, y and, unless `planar`, z). A
    /// z row between two points of the base plane is identically zero, so it is refused.
    fn loop_axes(&mut self, raw: Option<&Vec<String>>, path: &str, planar: bool) -> Vec<usize> {
        let all = ["x".to_string(), "y".to_string(), "z".to_string()];
        let names = raw.map_or(&all[..if planar { 2 } else { 3 }], Vec::as_slice);
        let mut axes = Vec::new();
        for (ai, axis) in names.iter().enumerate() {
            match axis.as_str() {
                "x" => axes.push(0),
                "y" => axes.push(1),
                "z" if !planar => axes.push(2),
                "z" => self.report(
                    Diagnostic::error(
                        "E0074",
                        "a loop closure between planar bodies has no z axis",
                    )
                    .at(format!("{path}.axes[{ai}]"))
                    .label("both points stay in the base x–y plane")
                    .help("planar loop closures coincide along `x` and/or `y`"),
                ),
                _ => self.report(
                    Diagnostic::error("E0074", format!("unknown axis `{axis}`"))
                        .at(format!("{path}.axes[{ai}]"))
                        .label("not an axis")
                        .help(if planar {
                            "planar loop closures coincide along `x` and/or `y`"
                        } else {
                            "loop closures coincide along `x`, `y` and/or `z`"
                        }),
                ),
            }
        }
        axes
    }
}

fn zero3() -> [Expr; 3] {
    [Expr::num(0.0), Expr::num(0.0), Expr::num(0.0)]
}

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

    let tasks = lower_tasks(&mut cx, f, &link_of);
    let closed = !f.independent.is_empty()
        || !f.constraints.is_empty()
        || !f.loops.is_empty()
        || !f.outputs.0.is_empty()
        || f.actuated.is_some();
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
    Ok((
        Model {
            name: f.name.clone(),
            doc: f.doc.trim().to_string(),
            params,
            gravity,
            joints,
            order,
            tasks,
            mechanism: tree_mechanism,
            generate: None,
        },
        report,
    ))
    .and_then(|(m, r)| select::attach(locator, source, m, f.generate.as_deref(), r))
}

/// Validation of a closed-chain mechanism (`coordinates:` instead of `joints:`).
fn lower_mechanism(
    file_name: &str,
    source: &str,
    f: &ast::ModelFile,
    mut cx: Ctx<'_>,
    params: Vec<Param>,
    gravity: Option<[Expr; 3]>,
) -> Result<(Model, Report), Report> {
    let coordinates = f.coordinates.clone().unwrap_or_default();
    for key in ["joints", "links", "friction", "tasks"] {
        let present = match key {
            "joints" => !f.joints.is_empty(),
            "links" => !f.links.is_empty(),
            "friction" => f.friction.is_some(),
            _ => !f.tasks.0.is_empty(),
        };
        if present {
            cx.report(
                Diagnostic::error("E0070", format!("`{key}` cannot be combined with `coordinates`"))
                    .at(key)
                    .located(cx.locator.key(source, key))
                    .label("not for closed-chain mechanisms (yet)")
                    .help("a closed-chain mechanism is described by `coordinates`, `independent`, `constraints` and `bodies`"),
            );
        }
    }
    if coordinates.is_empty() {
        cx.report(
            Diagnostic::error("E0050", "the mechanism has no coordinates")
                .at("coordinates")
                .label("empty"),
        );
    }
    for (i, c) in coordinates.iter().enumerate() {
        let why = names::snake_problem(c)
            .or_else(|| {
                cx.names
                    .contains(c)
                    .then(|| "a parameter has this name".to_string())
            })
            .or_else(|| {
                coordinates[..i]
                    .contains(c)
                    .then(|| "it is listed twice".to_string())
            });
        if let Some(why) = why {
            let hint = names::suggest(c, &|x| cx.names.iter().chain(&coordinates).any(|n| n == x));
            cx.report(
                Diagnostic::error("E0041", format!("coordinate name `{c}` is not usable: {why}"))
                    .at(format!("coordinates[{i}]"))
                    .label("invalid, duplicate, or the name of a parameter")
                    .help(format!("coordinates are lowercase identifiers starting with a letter, distinct from each other and from the parameters, e.g. `{hint}`")),
            );
        }
        // In forces `<c>_dot` is the rate of `c`: a coordinate of that name would shadow it.
        if let Some(base) = c
            .strip_suffix("_dot")
            .filter(|b| coordinates.iter().any(|o| o == b))
        {
            if !f.forces.is_empty() {
                cx.report(
                    Diagnostic::error(
                        "E0082",
                        format!("coordinate `{c}` has the name of the rate of coordinate `{base}`"),
                    )
                    .at(format!("coordinates[{i}]"))
                    .label("ambiguous in forces")
                    .help(format!("forces read `{base}_dot` as the rate of `{base}`: rename the coordinate, e.g. `{}`", names::suggest(&format!("{c}_"), &|x| coordinates.iter().any(|n| n == x)))),
                );
            }
        }
    }
    let independent = resolve_independent(&mut cx, &f.independent, &coordinates, "coordinate");
    let n = coordinates.len();
    for (bi, b) in f.bodies.iter().enumerate() {
        if b.name == "ground" || f.bodies[..bi].iter().any(|o| o.name == b.name) {
            cx.report(
                Diagnostic::error(
                    "E0020",
                    format!("body name `{}` is used twice or reserved", b.name),
                )
                .at(format!("bodies[{bi}].name"))
                .label("duplicate")
                .help("body names are unique, and `ground` names the fixed base in loop closures"),
            );
        }
    }
    // The constraint count is reported where the rows come from.
    let rows_at = if f.constraints.is_empty() && !f.loops.is_empty() {
        "loops"
    } else {
        "constraints"
    };
    // A loop closure coincides along x and y when both ends lie in the base plane (planar
    // bodies or the ground), along x, y and z otherwise.
    let spatial_body = |name: &str| {
        f.bodies
            .iter()
            .any(|b| b.name == name && b.pose.position.is_some())
    };
    let default_axes = |l: &ast::LoopSrc| {
        if spatial_body(&l.a.body) || spatial_body(&l.b.body) {
            3
        } else {
            2
        }
    };
    let loop_rows: usize = f
        .loops
        .iter()
        .map(|l| l.axes.as_ref().map_or(default_axes(l), Vec::len))
        .sum();
    let n_constraints = f.constraints.len() + loop_rows;
    // Counted as written, so a misspelt independent coordinate is not reported twice.
    let k = f.independent.len();
    if k + n_constraints != n {
        let need = n.saturating_sub(k);
        cx.report(
            Diagnostic::error(
                "E0072",
                format!(
                    "{n} coordinates with {k} independent need {need} constraint{}, found {n_constraints} (explicit and loop-closure rows)",
                    if need == 1 { "" } else { "s" },
                ),
            )
            .at(rows_at)
            .label("wrong number of constraints")
            .help("give one constraint per dependent coordinate (coordinates − independent)"),
        );
    }
    if n_constraints > 3 {
        cx.report(
            Diagnostic::error("E0072", format!("{n_constraints} constraints: at most 3 are supported"))
                .at(rows_at)
                .label("too many constraints")
                .help("the reduced map L(q) inverts Φ_p symbolically; split the mechanism or choose more independent coordinates"),
        );
    }
    let constraints: Vec<Option<Expr>> = f
        .constraints
        .iter()
        .enumerate()
        .map(|(i, raw)| cx.expr_with(raw, &format!("constraints[{i}]"), &coordinates))
        .collect();
    let bodies: Vec<PoseBody> = f
        .bodies
        .iter()
        .enumerate()
        .filter_map(|(bi, b)| lower_pose_body(&mut cx, b, bi, &coordinates, &f.checks))
        .collect();
    // `ground` is a loop end (a fixed point), never a body a force can act on.
    let find_body = |cx: &mut Ctx<'_>,
                     name: &str,
                     path: &str,
                     what: String,
                     ground_ok: bool|
     -> Option<usize> {
        let found = bodies.iter().position(|b| b.name == name);
        if found.is_none() && f.bodies.iter().all(|b| b.name != name) {
            let mut d = Diagnostic::error("E0073", what)
                .at(path)
                .label("unknown body");
            let ground = ground_ok.then_some("ground");
            if name == "ground" {
                d = d.help("the ground does not move: forces act on bodies");
            } else if let Some(c) =
                did_you_mean(name, f.bodies.iter().map(|b| b.name.as_str()).chain(ground))
            {
                d = d.help(format!("did you mean `{c}`?"));
            }
            cx.report(d);
        }
        found
    };
    let mut loops = Vec::new();
    for (li, lp) in f.loops.iter().enumerate() {
        let path = format!("loops[{li}]");
        let end = |cx: &mut Ctx<'_>, bp: &ast::BodyPointSrc, which: &str| {
            let p = format!("{path}.{which}");
            let pt = cx.point(bp.point.as_ref(), &format!("{p}.point"))?;
            if bp.body == "ground" {
                return Some((None, pt));
            }
            let what = format!("loop closure on body `{}`, which does not exist", bp.body);
            let b = find_body(cx, &bp.body, &format!("{p}.body"), what, true)?;
            Some((Some(b), pt))
        };
        let a = end(&mut cx, &lp.a, "a");
        let b = end(&mut cx, &lp.b, "b");
        let planar = default_axes(lp) == 2;
        let axes = cx.loop_axes(lp.axes.as_ref(), &path, planar);
        if let (Some(a), Some(b)) = (a, b) {
            loops.push(PointLoop { a, b, axes });
        }
    }
    // Forces may use the coordinates and their rates `<name>_dot`.
    let mut rate_vars = coordinates.clone();
    rate_vars.extend(coordinates.iter().map(|c| format!("{c}_dot")));
    let mut forces = Vec::new();
    for (fi, fs) in f.forces.iter().enumerate() {
        let path = format!("forces[{fi}]");
        let what = format!(
            "force `{}` on body `{}`, which does not exist",
            fs.name, fs.body
        );
        let Some(bi) = find_body(&mut cx, &fs.body, &format!("{path}.body"), what, false) else {
            continue;
        };
        let planar = bodies[bi].planar;
        let pt = cx.point(fs.point.as_ref(), &format!("{path}.point"));
        let force = if planar {
            cx.opt_vec2(
                fs.force.as_ref(),
                &format!("{path}.force"),
                "force",
                &rate_vars,
            )
            .map(|[x, y]| [x, y, Expr::num(0.0)])
        } else {
            cx.opt_vec3_with(fs.force.as_ref(), &format!("{path}.force"), &rate_vars)
        };
        let tpath = format!("{path}.torque");
        let torque = match (&fs.torque, planar) {
            (None, _) => Some(zero3()),
            (Some(ast::ScalarOr::Scalar(r)), true) => cx
                .expr_with(r, &tpath, &rate_vars)
                .map(|t| [Expr::num(0.0), Expr::num(0.0), t]),
            (Some(ast::ScalarOr::Other(v)), false) => cx.opt_vec3_with(Some(v), &tpath, &rate_vars),
            (Some(_), planar) => {
                cx.report(
                    Diagnostic::error(
                        "E0040",
                        format!(
                            "a torque on {} body `{}` is {}",
                            if planar { "planar" } else { "spatial" },
                            fs.body,
                            if planar {
                                "one number (about the plane normal)"
                            } else {
                                "a list of 3 base-frame components"
                            }
                        ),
                    )
                    .at(&tpath)
                    .label("wrong dimension"),
                );
                None
            }
        };
        if let (Some(point), Some(force), Some(torque)) = (pt, force, torque) {
            forces.push(AppliedForce {
                name: fs.name.clone(),
                body: bi,
                point,
                force,
                torque,
            });
        }
    }
    let actuated = lower_actuated(&mut cx, f, &coordinates, "coordinate");
    let outputs = lower_outputs(&mut cx, f, &coordinates);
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
    let (Some(gravity), Some(constraints)) =
        (gravity, constraints.into_iter().collect::<Option<Vec<_>>>())
    else {
        unreachable!("internal compiler error: a lowering failure without a diagnostic");
    };
    Ok((
        Model {
            name: f.name.clone(),
            doc: f.doc.trim().to_string(),
            params,
            gravity,
            joints: Vec::new(),
            order: Vec::new(),
            tasks: Vec::new(),
            mechanism: Some(Mechanism {
                coordinates,
                independent,
                constraints,
                bodies,
                outputs,
                forces,
                loops,
                actuated,
            }),
            generate: None,
        },
        report,
    ))
    .and_then(|(m, r)| select::attach(locator, source, m, f.generate.as_deref(), r))
}

/// A body placed by pose expressions: planar (`x`, `y`, `angle`; `com` 2-D; scalar inertia)
/// or spatial (`position`, then `rotation` steps or a `matrix`; `com` 3-D; inertia tensor).
fn lower_pose_body(
    cx: &mut Ctx<'_>,
    b: &ast::BodySrc,
    bi: usize,
    coordinates: &[String],
    checks: &ast::Checks,
) -> Option<PoseBody> {
    let path = format!("bodies[{bi}]");
    let p = &b.pose;
    let planar_keys = [("x", &p.x), ("y", &p.y), ("angle", &p.angle)];
    let spatial = p.position.is_some();
    let stray: Vec<&str> = if spatial {
        planar_keys
            .iter()
            .filter(|(_, v)| v.is_some())
            .map(|(k, _)| *k)
            .collect()
    } else {
        let mut v: Vec<&str> = planar_keys
            .iter()
            .filter(|(_, v)| v.is_none())
            .map(|(k, _)| *k)
            .collect();
        if p.rotation.is_some() || p.matrix.is_some() {
            v.push("position");
        }
        v
    };
    if !stray.is_empty() || (p.rotation.is_some() && p.matrix.is_some()) {
        let message = if spatial && !stray.is_empty() {
            format!(
                "body `{}` mixes a spatial `position` with planar `{}`",
                b.name,
                stray.join("`, `")
            )
        } else if spatial {
            format!("body `{}` gives both `rotation` and `matrix`", b.name)
        } else {
            format!(
                "the pose of body `{}` lacks `{}`",
                b.name,
                stray.join("`, `")
            )
        };
        cx.report(
            Diagnostic::error("E0075", message)
                .at(format!("{path}.pose"))
                .label("not a planar or a spatial pose")
                .help("a pose is planar `{x, y, angle}` or spatial `{position: [x, y, z], rotation: [{z: …}, …]}` (or `matrix:` instead of `rotation:`)"),
        );
        return None;
    }
    let vars = coordinates;
    let zero = || Expr::num(0.0);
    if !spatial {
        let x = cx.expr_with(p.x.as_ref()?, &format!("{path}.pose.x"), vars);
        let y = cx.expr_with(p.y.as_ref()?, &format!("{path}.pose.y"), vars);
        let angle = cx.expr_with(p.angle.as_ref()?, &format!("{path}.pose.angle"), vars);
        let com = cx.opt_vec2(
            b.com.as_ref(),
            &format!("{path}.com"),
            "centre of mass",
            &[],
        );
        let izz = match &b.inertia {
            None => Some(zero()),
            Some(ast::ScalarOr::Scalar(r)) => cx.expr(r, &format!("{path}.inertia")),
            Some(ast::ScalarOr::Other(_)) => {
                cx.report(
                    Diagnostic::error("E0040", format!("planar body `{}` takes one moment of inertia", b.name))
                        .at(format!("{path}.inertia"))
                        .label("a tensor for a planar body")
                        .help("give the moment about the plane normal through the centre of mass, or make the body spatial (`position:`)"),
                );
                None
            }
        };
        // The planar checks are sign checks only: the tensor (0, 0, I) of a planar body need not
        // satisfy the triangle inequality, so `lower_mass_properties` is not used here.
        let mass = cx.expr(&b.mass, &format!("{path}.mass"));
        for (what, e) in [("mass", &mass), ("inertia", &izz)] {
            if let Some(e) = e {
                if e.eval(&cx.defaults) < 0.0 {
                    cx.report(
                        Diagnostic::error(
                            if what == "mass" { "E0030" } else { "E0031" },
                            format!("body `{}` has a negative {what}", b.name),
                        )
                        .at(format!("{path}.{what}"))
                        .label("negative"),
                    );
                }
            }
        }
        let [cx_, cy] = com?;
        return Some(PoseBody {
            name: b.name.clone(),
            position: [x?, y?, zero()],
            rotation: Rotation::Axes(vec![(2, angle?)]),
            mass: mass?,
            com: [cx_, cy, zero()],
            inertia: [zero(), zero(), izz?, zero(), zero(), zero()],
            planar: true,
        });
    }
    let position = cx.opt_vec3_with(p.position.as_ref(), &format!("{path}.pose.position"), vars);
    let rotation = if let Some(rows) = &p.matrix {
        lower_rotation_matrix(cx, rows, &format!("{path}.pose.matrix"), &b.name, vars)
    } else {
        let mut steps = Vec::new();
        let mut ok = true;
        for (si, step) in p.rotation.iter().flatten().enumerate() {
            let spath = format!("{path}.pose.rotation[{si}]");
            match step.0.as_slice() {
                [(axis, e)] if matches!(axis.as_str(), "x" | "y" | "z") => {
                    let k = usize::from(axis == "y") + 2 * usize::from(axis == "z");
                    match cx.expr_with(e, &format!("{spath}.{axis}"), vars) {
                        Some(e) => steps.push((k, e)),
                        None => ok = false,
                    }
                }
                _ => {
                    cx.report(
                        Diagnostic::error("E0075", "a rotation step is one elementary rotation")
                            .at(&spath)
                            .label("expected `{x: angle}`, `{y: angle}` or `{z: angle}`")
                            .help("write `rotation: [{z: theta}, {y: phi}]` for Rz(theta)·Ry(phi)"),
                    );
                    ok = false;
                }
            }
        }
        ok.then_some(Rotation::Axes(steps))
    };
    let com = cx.opt_vec3(b.com.as_ref(), &format!("{path}.com"));
    let tensor = match &b.inertia {
        None => None,
        Some(ast::ScalarOr::Other(t)) => Some(t),
        Some(ast::ScalarOr::Scalar(_)) => {
            cx.report(
                Diagnostic::error(
                    "E0040",
                    format!("spatial body `{}` needs an inertia tensor", b.name),
                )
                .at(format!("{path}.inertia"))
                .label("one moment for a spatial body")
                .help("give `{xx, yy, zz, xy, xz, yz}` about the centre of mass in body axes"),
            );
            return None;
        }
    };
    let (mass, inertia) = lower_mass_properties(
        cx,
        &format!("body `{}`", b.name),
        &path,
        &b.mass,
        tensor,
        checks,
    );
    Some(PoseBody {
        name: b.name.clone(),
        position: position?,
        rotation: rotation?,
        mass: mass?,
        com: com?,
        inertia: inertia?,
        planar: false,
    })
}

/// A rotation matrix given by rows, checked orthonormal with determinant +1 at a few
/// coordinate values (E0076), since a wrong entry would silently give a non-rigid body.
fn lower_rotation_matrix(
    cx: &mut Ctx<'_>,
    rows: &[Vec<RawExpr>],
    path: &str,
    body: &str,
    vars: &[String],
) -> Option<Rotation> {
    if rows.len() != 3 || rows.iter().any(|r| r.len() != 3) {
        cx.report(
            Diagnostic::error("E0040", "a rotation matrix has 3 rows of 3 entries")
                .at(path)
                .label("wrong dimension"),
        );
        return None;
    }
    let mut m: Vec<Option<Expr>> = Vec::new();
    for (i, row) in rows.iter().enumerate() {
        for (j, e) in row.iter().enumerate() {
            m.push(cx.expr_with(e, &format!("{path}[{i}][{j}]"), vars));
        }
    }
    let m: Vec<Expr> = m.into_iter().collect::<Option<_>>()?;
    let r: [[Expr; 3]; 3] = [0, 1, 2].map(|i| [0, 1, 2].map(|j| m[3 * i + j].clone()));
    let samples: [Vec<f64>; 3] = [
        vec![0.0; vars.len()],
        (0..vars.len()).map(|i| 0.4 + 0.9 * i as f64).collect(),
        (0..vars.len()).map(|i| -1.1 + 0.37 * i as f64).collect(),
    ];
    // Samples where an entry is undefined (outside the expressions' domain) say nothing about
    // orthonormality and are skipped; at least one must be usable.
    let mut checked = 0;
    for qv in &samples {
        let v = r
            .clone()
            .map(|row| row.map(|e| e.eval_at(&cx.defaults, qv)));
        if v.iter().flatten().any(|x| !x.is_finite()) {
            continue;
        }
        checked += 1;
        let mut err = 0.0f64;
        for i in 0..3 {
            for j in 0..3 {
                let dot: f64 = (0..3).map(|k| v[k][i] * v[k][j]).sum();
                err = err.max((dot - if i == j { 1.0 } else { 0.0 }).abs());
            }
        }
        let det = v[0][0] * (v[1][1] * v[2][2] - v[1][2] * v[2][1])
            - v[0][1] * (v[1][0] * v[2][2] - v[1][2] * v[2][0])
            + v[0][2] * (v[1][0] * v[2][1] - v[1][1] * v[2][0]);
        if !(err <= 1e-9 && det > 0.0) {
            let at: Vec<String> = vars
                .iter()
                .zip(qv)
                .map(|(n, x)| format!("{n} = {x}"))
                .collect();
            cx.report(
                Diagnostic::error(
                    "E0076",
                    format!(
                        "the rotation matrix of body `{body}` is not a rotation at {}: max |RᵀR − I| = {err:.3e}, det R = {det:.6}",
                        if at.is_empty() { "the default parameters".to_string() } else { at.join(", ") }
                    ),
                )
                .at(path)
                .label("not orthonormal with determinant +1")
                .help("columns are the body axes in base coordinates; or give `rotation:` as elementary rotations"),
            );
            return None;
        }
    }
    if checked == 0 {
        cx.report(
            Diagnostic::error(
                "E0076",
                format!("the rotation matrix of body `{body}` has undefined entries at every sampled configuration"),
            )
            .at(path)
            .label("not finite at the coordinate samples")
            .help("check the entries' domains (sqrt, asin, ln, division), or give `rotation:` as elementary rotations"),
        );
        return None;
    }
    Some(Rotation::Matrix(Box::new(r)))
}

/// The actuated coordinates (all when `actuated` is absent); an unknown or repeated name is
/// reported (E0071). `noun` names what the coordinates are in the file.
fn lower_actuated(
    cx: &mut Ctx<'_>,
    f: &ast::ModelFile,
    coordinates: &[String],
    noun: &str,
) -> Vec<usize> {
    let Some(list) = &f.actuated else {
        return (0..coordinates.len()).collect();
    };
    let mut actuated = Vec::new();
    for (i, name) in list.iter().enumerate() {
        match coordinates.iter().position(|c| c == name) {
            Some(k) if !actuated.contains(&k) => actuated.push(k),
            _ => cx.report(
                Diagnostic::error(
                    "E0071",
                    format!("`{name}` is not a {noun} (or is listed twice)"),
                )
                .at(format!("actuated[{i}]"))
                .label("not an actuated coordinate"),
            ),
        }
    }
    actuated
}

/// The named outputs, expressions of the coordinates; their names become methods (E0041).
fn lower_outputs(
    cx: &mut Ctx<'_>,
    f: &ast::ModelFile,
    coordinates: &[String],
) -> Vec<(String, Expr)> {
    let mut outputs = Vec::new();
    for (name, raw) in &f.outputs.0 {
        let path = format!("outputs.{name}");
        if let Some(why) = names::snake_problem(name) {
            let loc = cx.locator.key(cx.source, &path);
            let hint = names::suggest(name, &|c| f.outputs.0.iter().any(|(n, _)| n == c));
            cx.report(
                Diagnostic::error(
                    "E0041",
                    format!("output name `{name}` is not a valid identifier: {why}"),
                )
                .at(&path)
                .located(loc)
                .label("not a snake_case identifier")
                .help(format!("outputs become methods: lowercase snake_case starting with a letter, not a keyword, e.g. `{hint}`")),
            );
        }
        if let Some(e) = cx.expr_with(raw, &path, coordinates) {
            outputs.push((name.clone(), e));
        }
    }
    outputs
}

/// The positions of the independent coordinates among `coordinates`; an unknown or repeated
/// name is reported (E0071) and skipped. `noun` names what the coordinates are in the file.
fn resolve_independent(
    cx: &mut Ctx<'_>,
    names: &[String],
    coordinates: &[String],
    noun: &str,
) -> Vec<usize> {
    let mut independent = Vec::new();
    for (i, name) in names.iter().enumerate() {
        match coordinates.iter().position(|c| c == name) {
            Some(k) if !independent.contains(&k) => independent.push(k),
            _ => {
                let mut d = Diagnostic::error(
                    "E0071",
                    format!("`{name}` is not a {noun} (or is listed twice)"),
                )
                .at(format!("independent[{i}]"))
                .label("not an independent coordinate");
                if let Some(c) = did_you_mean(name, coordinates.iter().map(String::as_str)) {
                    d = d.help(format!("did you mean `{c}`?"));
                }
                cx.report(d);
            }
        }
    }
    independent
}

fn lower_tasks(cx: &mut Ctx<'_>, f: &ast::ModelFile, link_of: &[Option<usize>]) -> Vec<Task> {
    let mut vars: Vec<String> = TASK_VARIABLES.iter().map(|s| s.to_string()).collect();
    vars.extend(f.joints.iter().map(|j| j.name.clone()));
    if !f.tasks.0.is_empty() {
        for p in &cx.names.clone() {
            if vars.contains(p) || p == ORIENTATION {
                cx.report(
                    Diagnostic::error(
                        "E0062",
                        format!("parameter `{p}` has the name of a task variable"),
                    )
                    .at(format!("parameters.{p}"))
                    .located(cx.locator.key(cx.source, &format!("parameters.{p}")))
                    .label("ambiguous in task coordinates")
                    .help("rename the parameter (task coordinates use x, y, z, r11…r33, roll, pitch, yaw, orientation and the joint names)"),
                );
            }
        }
    }
    if !f.tasks.0.is_empty() {
        for (i, j) in f.joints.iter().enumerate() {
            if TASK_VARIABLES.contains(&j.name.as_str()) || j.name == ORIENTATION {
                let path = format!("joints[{i}].name");
                cx.report(
                    Diagnostic::error(
                        "E0062",
                        format!("joint `{}` has the name of a task variable", j.name),
                    )
                    .at(&path)
                    .label("ambiguous in task coordinates")
                    .help(format!("task coordinates read `{}` as the task-frame quantity: rename the joint, e.g. `q_{}`", j.name, j.name)),
                );
            }
        }
    }
    let mut out = Vec::new();
    for (name, t) in &f.tasks.0 {
        let path = format!("tasks.{name}");
        if let Some(why) = names::snake_problem(name) {
            let hint = names::suggest(name, &|c| f.tasks.0.iter().any(|(n, _)| n == c));
            cx.report(
                Diagnostic::error(
                    "E0041",
                    format!("task name `{name}` is not a valid identifier: {why}"),
                )
                .at(&path)
                .located(cx.locator.key(cx.source, &path))
                .label("not a snake_case identifier")
                .help(format!("tasks become methods and structs: lowercase snake_case starting with a letter, not a keyword, e.g. `{hint}`")),
            );
        }
        if out.iter().any(|x: &Task| &x.name == name) {
            cx.report(
                Diagnostic::error("E0020", format!("task `{name}` is defined twice"))
                    .at(&path)
                    .label("duplicate"),
            );
        }
        let joint = f
            .links
            .iter()
            .position(|l| l.name == t.link)
            .and_then(|li| link_of.iter().position(|x| *x == Some(li)));
        if joint.is_none() {
            let mut d = Diagnostic::error(
                "E0060",
                format!(
                    "task `{name}` is on link `{}`, which does not exist",
                    t.link
                ),
            )
            .at(format!("{path}.link"))
            .label("unknown link");
            if let Some(c) = did_you_mean(&t.link, f.links.iter().map(|l| l.name.as_str())) {
                d = d.help(format!("did you mean `{c}`?"));
            }
            cx.report(d);
        }
        let point = cx.opt_vec3(t.point.as_ref(), &format!("{path}.point"));
        if t.coordinates.is_empty() {
            cx.report(
                Diagnostic::error("E0061", format!("task `{name}` has no coordinates"))
                    .at(format!("{path}.coordinates"))
                    .label("empty"),
            );
        }
        let is_orientation = |r: &ast::RawExpr| r.0.trim() == ORIENTATION;
        let orientation_at: Vec<usize> = (t.coordinates.iter().enumerate())
            .filter(|(_, r)| is_orientation(r))
            .map(|(i, _)| i)
            .collect();
        if let Some(&second) = orientation_at.get(1) {
            cx.report(
                Diagnostic::error(
                    "E0061",
                    format!("task `{name}` lists `{ORIENTATION}` more than once"),
                )
                .at(format!("{path}.coordinates[{second}]"))
                .label("second orientation")
                .help("`orientation` already stands for all three orientation coordinates"),
            );
        }
        let orientation = orientation_at.first().copied();
        let dimension = t.coordinates.len() + if orientation.is_some() { 2 } else { 0 };
        if let Some(dim) = t.dimension {
            if dim != dimension {
                let counted = if orientation.is_some() {
                    " (`orientation` counts three)"
                } else {
                    ""
                };
                cx.report(
                    Diagnostic::error(
                        "E0061",
                        format!(
                            "task `{name}` declares dimension {dim} but has {dimension} coordinates{counted}"
                        ),
                    )
                    .at(format!("{path}.coordinates"))
                    .label("wrong dimension"),
                );
            }
        }
        let coords: Vec<Option<Expr>> = t
            .coordinates
            .iter()
            .enumerate()
            .filter(|(_, raw)| !is_orientation(raw))
            .map(|(i, raw)| cx.expr_with(raw, &format!("{path}.coordinates[{i}]"), &vars))
            .collect();
        let mut coordinate_text = Vec::new();
        for raw in &t.coordinates {
            if is_orientation(raw) {
                coordinate_text
                    .extend(["orientation.x", "orientation.y", "orientation.z"].map(String::from));
            } else {
                coordinate_text.push(raw.0.clone());
            }
        }
        if let (Some(joint), Some(point), Some(coordinates), None) = (
            joint,
            point,
            coords.into_iter().collect::<Option<Vec<_>>>(),
            orientation_at.get(1),
        ) {
            out.push(Task {
                name: name.clone(),
                joint,
                point,
                coordinates,
                orientation,
                coordinate_text,
            });
        }
    }
    out
}

/// Parents before children (stable in declaration order), or the joints of a cycle.
fn topological_order(parents: &[Option<usize>]) -> Result<Vec<usize>, Vec<usize>> {
    let n = parents.len();
    let mut depth: Vec<Option<usize>> = vec![None; n];
    for start in 0..n {
        // Walk towards the base until a joint of known depth (or the base) is reached.
        let mut chain = Vec::new();
        let mut j = start;
        let above = loop {
            if let Some(d) = depth[j] {
                break Some(d);
            }
            if let Some(pos) = chain.iter().position(|&c| c == j) {
                return Err(chain[pos..].to_vec());
            }
            chain.push(j);
            match parents[j] {
                Some(p) => j = p,
                None => break None,
            }
        };
        let first = above.map_or(0, |d| d + 1);
        for (k, &c) in chain.iter().rev().enumerate() {
            depth[c] = Some(first + k);
        }
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&i| (depth[i], i));
    Ok(order)
}

fn lower_joint(
    cx: &mut Ctx<'_>,
    j: &ast::JointSrc,
    ji: usize,
    parent: Option<usize>,
    link: Option<Link>,
) -> Option<Joint> {
    let path = format!("joints[{ji}]");
    let kind = match j.kind {
        JointType::Revolute => JointKind::Revolute,
        JointType::Prismatic => JointKind::Prismatic,
    };
    let given: Vec<&str> = [
        ("dh", j.dh.is_some()),
        ("mdh", j.mdh.is_some()),
        ("origin", j.origin.is_some()),
    ]
    .iter()
    .filter(|x| x.1)
    .map(|x| x.0)
    .collect();
    if given.len() != 1 {
        let msg = if given.is_empty() {
            format!("joint `{}` has no placement", j.name)
        } else {
            format!("joint `{}` is placed twice ({})", j.name, given.join(", "))
        };
        cx.report(
            Diagnostic::error("E0023", msg)
                .at(&path)
                .label("placement")
                .help("give exactly one of `dh` (standard DH), `mdh` (modified DH) or `origin` + `axis`"),
        );
        return None;
    }
    let z = [Expr::num(0.0), Expr::num(0.0), Expr::num(1.0)];
    let (placement, before, axis, offset, after) = if let Some(dh) =
        j.dh.as_ref().or(j.mdh.as_ref())
    {
        let key = if j.dh.is_some() { "dh" } else { "mdh" };
        for (k, present) in [("axis", j.axis.is_some()), ("offset", j.offset.is_some())] {
            if present {
                cx.report(
                    Diagnostic::error("E0023", format!("`{k}` cannot be combined with `{key}`"))
                        .at(format!("{path}.{k}"))
                        .label("not used with DH")
                        .help("DH joints move about/along their z axis; the offset is `theta` (revolute) or `d` (prismatic)"),
                );
            }
        }
        let p = format!("{path}.{key}");
        let a = cx.expr(&dh.a, &format!("{p}.a"));
        let alpha = cx.expr(&dh.alpha, &format!("{p}.alpha"));
        let d = cx.expr(&dh.d, &format!("{p}.d"));
        let theta = cx.expr(&dh.theta, &format!("{p}.theta"));
        let (a, alpha, d, theta) = (a?, alpha?, d?, theta?);
        let tx = Elem::Trans([a, Expr::num(0.0), Expr::num(0.0)]);
        let tz = |d: Expr| Elem::Trans([Expr::num(0.0), Expr::num(0.0), d]);
        // Rz(θ) and Tz(d) commute, so the moving factor can always go first (standard) or
        // right after Rx(α)·Tx(a) (modified).
        let (offset, fixed_z) = match kind {
            JointKind::Revolute => (theta, tz(d)),
            JointKind::Prismatic => (d, Elem::RotZ(theta)),
        };
        if key == "dh" {
            // T = Rz(θ) · Tz(d) · Tx(a) · Rx(α)
            (
                Placement::Dh,
                vec![],
                z,
                offset,
                vec![fixed_z, tx, Elem::RotX(alpha)],
            )
        } else {
            // T = Rx(α) · Tx(a) · Rz(θ) · Tz(d)
            (
                Placement::ModifiedDh,
                vec![Elem::RotX(alpha), tx],
                z,
                offset,
                vec![fixed_z],
            )
        }
    } else {
        let o = j.origin.as_ref()?;
        let xyz = cx.opt_vec3(o.xyz.as_ref(), &format!("{path}.origin.xyz"));
        let rpy = cx.opt_vec3(o.rpy.as_ref(), &format!("{path}.origin.rpy"));
        let axis = match &j.axis {
            Some(a) => cx.vec3(a, &format!("{path}.axis")),
            None => Some(z.clone()),
        };
        let offset = match &j.offset {
            Some(r) => cx.expr(r, &format!("{path}.offset")),
            None => Some(Expr::num(0.0)),
        };
        let (xyz, [roll, pitch, yaw], axis, offset) = (xyz?, rpy?, axis?, offset?);
        let a: Vec<f64> = axis.iter().map(|e| e.eval(&cx.defaults)).collect();
        let norm = a.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm < 1e-12 {
            cx.report(
                Diagnostic::error("E0024", format!("joint `{}` has a zero axis", j.name))
                    .at(format!("{path}.axis"))
                    .label("zero vector")
                    .help("give the unit direction of motion in the joint frame, e.g. [0, 0, 1]"),
            );
            return None;
        }
        if (norm - 1.0).abs() > 1e-9 {
            cx.report(
                Diagnostic::error(
                    "E0025",
                    format!("joint `{}` has an axis of length {norm}", j.name),
                )
                .at(format!("{path}.axis"))
                .label("not a unit vector")
                .help(format!(
                    "normalise it: [{}, {}, {}]",
                    a[0] / norm,
                    a[1] / norm,
                    a[2] / norm
                )),
            );
            return None;
        }
        // URDF: T = Trans(xyz) · Rz(yaw) · Ry(pitch) · Rx(roll) · motion
        let before = vec![
            Elem::Trans(xyz),
            Elem::RotZ(yaw),
            Elem::RotY(pitch),
            Elem::RotX(roll),
        ];
        (Placement::Origin, before, axis, offset, vec![])
    };
    Some(Joint {
        name: j.name.clone(),
        kind,
        parent,
        placement,
        before,
        axis,
        offset,
        after,
        link,
        viscous: Expr::num(0.0),
        coulomb: Expr::num(0.0),
    })
}

fn lower_link(cx: &mut Ctx<'_>, l: &ast::LinkSrc, li: usize, checks: &ast::Checks) -> Option<Link> {
    let path = format!("links[{li}]");
    let com = cx.opt_vec3(l.com.as_ref(), &format!("{path}.com"));
    let (mass, inertia) = lower_mass_properties(
        cx,
        &format!("link `{}`", l.name),
        &path,
        &l.mass,
        l.inertia.as_ref(),
        checks,
    );
    let [xx, yy, zz, xy, xz, yz] = inertia?;
    Some(Link {
        name: l.name.clone(),
        mass: mass?,
        com: com?,
        inertia: [xx, yy, zz, xy, xz, yz],
    })
}

/// Mass and inertia tensor `[xx, yy, zz, xy, xz, yz]` of `what` (e.g. "link `l1`") at `path`,
/// checked physical at the default parameters: mass ≥ 0 (E0030), tensor positive semi-definite
/// (E0031) and obeying the triangle inequality (E0032, a warning if `checks` says so).
fn lower_mass_properties(
    cx: &mut Ctx<'_>,
    what: &str,
    path: &str,
    mass: &RawExpr,
    inertia_src: Option<&ast::InertiaSrc>,
    checks: &ast::Checks,
) -> (Option<Expr>, Option<[Expr; 6]>) {
    let mass = cx.expr(mass, &format!("{path}.mass"));
    let zero = RawExpr::zero();
    let comp = |k: &str| -> Option<&RawExpr> {
        let i = inertia_src?;
        match k {
            "xx" => i.xx.as_ref(),
            "yy" => i.yy.as_ref(),
            "zz" => i.zz.as_ref(),
            "xy" => i.xy.as_ref(),
            "xz" => i.xz.as_ref(),
            _ => i.yz.as_ref(),
        }
    };
    let mut inertia = Vec::new();
    for k in ["xx", "yy", "zz", "xy", "xz", "yz"] {
        inertia.push(cx.expr(comp(k).unwrap_or(&zero), &format!("{path}.inertia.{k}")));
    }
    if let Some(m) = mass.as_ref().map(|m| m.eval(&cx.defaults)) {
        if m < 0.0 {
            cx.report(
                Diagnostic::error("E0030", format!("{what} has negative mass {m}"))
                    .at(format!("{path}.mass"))
                    .label("negative")
                    .help(format!(
                        "masses must be ≥ 0 (0 for a massless {})",
                        what.split(' ').next().unwrap_or("body")
                    )),
            );
        }
    }
    let Some(inertia) = inertia.into_iter().collect::<Option<Vec<Expr>>>() else {
        return (mass, None);
    };
    let v: Vec<f64> = inertia.iter().map(|e| e.eval(&cx.defaults)).collect();
    let tensor = [[v[0], v[3], v[4]], [v[3], v[1], v[5]], [v[4], v[5], v[2]]];
    let eig = inertia::symmetric_eigenvalues(tensor);
    let scale = eig.iter().fold(0.0f64, |a, b| a.max(b.abs())).max(1e-300);
    if eig[0] < -1e-12 * scale {
        cx.report(
            Diagnostic::error(
                "E0031",
                format!(
                    "the inertia tensor of {what} is not positive semi-definite (principal moments {:.6e}, {:.6e}, {:.6e})",
                    eig[0], eig[1], eig[2]
                ),
            )
            .at(format!("{path}.inertia"))
            .label("not a physical inertia")
            .help("check the signs of the products of inertia (xy, xz, yz)"),
        );
    } else if eig[0] + eig[1] < eig[2] * (1.0 - 1e-9) {
        let d = Diagnostic {
            severity: match checks.triangle_inequality {
                CheckLevel::Error => crate::diag::Severity::Error,
                CheckLevel::Warn => crate::diag::Severity::Warning,
            },
            ..Diagnostic::error(
                "E0032",
                format!(
                    "the inertia tensor of {what} violates the triangle inequality: principal moments {:.6e} + {:.6e} < {:.6e}",
                    eig[0], eig[1], eig[2]
                ),
            )
        }
        .at(format!("{path}.inertia"))
        .label("no rigid body has these moments")
        .help(match checks.triangle_inequality {
            CheckLevel::Error => "fix the moments, or set `checks: { triangle_inequality: warn }` for a published set known to violate it",
            CheckLevel::Warn => "kept as written: `checks: { triangle_inequality: warn }` is set for this model",
        });
        cx.report(d);
    }
    (mass, inertia.try_into().ok())
}

/// Applies `op` to two expressions (used by importers that build models programmatically).
pub fn bin(op: BinOp, a: Expr, b: Expr) -> Expr {
    Expr::Bin(op, Box::new(a), Box::new(b))
}

/// The closed-chain part of a joint-tree model: coordinates are the joint variables; loops
/// join points on links (or the ground).
fn lower_tree_closure(
    cx: &mut Ctx<'_>,
    f: &ast::ModelFile,
    link_of: &[Option<usize>],
) -> Option<Mechanism> {
    let coordinates: Vec<String> = f.joints.iter().map(|j| j.name.clone()).collect();
    let n = coordinates.len();
    let independent = resolve_independent(cx, &f.independent, &coordinates, "joint");
    let loop_rows: usize = f
        .loops
        .iter()
        .map(|l| l.axes.as_ref().map_or(3, Vec::len))
        .sum();
    let n_constraints = f.constraints.len() + loop_rows;
    let k = f.independent.len();
    if k + n_constraints != n || n_constraints > 3 {
        cx.report(
            Diagnostic::error(
                "E0072",
                format!(
                    "{n} joints with {k} independent need {} constraint equations (at most 3), found {n_constraints}",
                    n.saturating_sub(k)
                ),
            )
            .at(if f.loops.is_empty() { "constraints" } else { "loops" })
            .label("wrong number of constraints")
            .help("each loop axis and each explicit constraint is one equation (a loop closes x, y and z by default)"),
        );
    }
    let constraints: Vec<Option<Expr>> = f
        .constraints
        .iter()
        .enumerate()
        .map(|(i, raw)| cx.expr_with(raw, &format!("constraints[{i}]"), &coordinates))
        .collect();
    let mut loops = Vec::new();
    for (li, lp) in f.loops.iter().enumerate() {
        let path = format!("loops[{li}]");
        let end = |cx: &mut Ctx<'_>,
                   bp: &ast::BodyPointSrc,
                   which: &str|
         -> Option<(Option<usize>, [Expr; 3])> {
            let p = format!("{path}.{which}");
            let pt = cx.point(bp.point.as_ref(), &format!("{p}.point"))?;
            if bp.body == "ground" {
                return Some((None, pt));
            }
            let joint = f
                .links
                .iter()
                .position(|l| l.name == bp.body)
                .and_then(|li| link_of.iter().position(|x| *x == Some(li)));
            match joint {
                Some(j) => Some((Some(j), pt)),
                None => {
                    let mut d = Diagnostic::error(
                        "E0073",
                        format!("loop closure on link `{}`, which does not exist", bp.body),
                    )
                    .at(format!("{p}.body"))
                    .label("unknown link");
                    if let Some(c) = did_you_mean(
                        &bp.body,
                        f.links.iter().map(|l| l.name.as_str()).chain(["ground"]),
                    ) {
                        d = d.help(format!("did you mean `{c}`?"));
                    }
                    cx.report(d);
                    None
                }
            }
        };
        let a = end(cx, &lp.a, "a");
        let b = end(cx, &lp.b, "b");
        let axes = cx.loop_axes(lp.axes.as_ref(), &path, false);
        if let (Some(a), Some(b)) = (a, b) {
            loops.push(PointLoop { a, b, axes });
        }
    }
    let outputs = lower_outputs(cx, f, &coordinates);
    let actuated = lower_actuated(cx, f, &coordinates, "joint");
    Some(Mechanism {
        coordinates,
        independent,
        constraints: constraints.into_iter().collect::<Option<Vec<_>>>()?,
        bodies: Vec::new(),
        outputs,
        forces: Vec::new(),
        loops,
        actuated,
    })
}

#[cfg(test)]
mod tests {
    use super::topological_order;

    #[test]
    fn topological_order_puts_parents_first_and_finds_cycles() {
        assert_eq!(
            topological_order(&[None, Some(0), Some(1)]),
            Ok(vec![0, 1, 2])
        );
        assert_eq!(
            topological_order(&[Some(2), None, Some(1)]),
            Ok(vec![1, 2, 0])
        );
        assert_eq!(
            topological_order(&[None, Some(0), Some(0), Some(2)]),
            Ok(vec![0, 1, 2, 3])
        );
        let cycle = topological_order(&[None, Some(2), Some(1)]).unwrap_err();
        assert_eq!(cycle.len(), 2);
        assert!(topological_order(&[Some(0)]).is_err());
    }
}
