//! Checks folded at generation time. Where a run-time test of the emitted code (a pivot, a
//! determinant, a closed-form stage's ratio and scale) meets a constant, the test is decided
//! here: a valid constant needs no run-time test (the emitter drops it), an invalid one is a
//! diagnostic at the part of the model that causes it. Also the resource limits of emission.

use crate::decompose::Kernels;
use crate::diag::Diagnostic;
use crate::dynamics::Quantities;
use crate::emit::scalar::{to_f32, Scalar};
use crate::expr::{Func, Graph, Id, Node};
use crate::model::Model;

/// Most statements one generated function may have: a hard stop for runaway output. Release
/// builds compile straight-line functions far longer than any bundled one (Panda's largest has
/// about 1 200 `let`s); debug builds crash rustc's debug-info writer from about 4 000 nested
/// `let`s, which warning E0124 reports from 3 000 (see `tests/scale/README.md`).
pub const MAX_FUNCTION_STATEMENTS: usize = 200_000;

/// Most `let` statements of one generated function before E0124 warns that a `dev` build with
/// debug info may overflow rustc's stack: LLVM's DWARF writer recurses once per nested lexical
/// scope, and every `let` of a straight-line function nests one. Measured with rustc 1.95.0 on
/// its default stack (`-g`, one function of chained `let`s, `tests/scale/README.md`): 3000
/// compile, 4000 overflow; the 12-joint floating quadrupeds' largest functions have about 1750.
pub const DEBUG_INFO_LETS: usize = 3000;

/// Terms of a sum (factors of a product) emitted in one Rust expression; longer ones are split
/// into a chain of `let`s so that no expression nests deeper than this (rustc, syn and
/// prettyplease recurse along operator chains).
pub const MAX_EXPRESSION_TERMS: usize = 256;

/// The dead-point test of the reduced map: `|det Φ_p|` above the scalar's tolerance (`1e-9`
/// for `f64`, [`Scalar::det_tol`]) times the row-norm product.
pub fn det_ok(det: f64, scale: f64, scalar: Scalar) -> bool {
    det.abs() > scalar.det_tol() * scale
}

/// The feasibility test of a closed-form stage.
pub fn stage_ok(ratio: f64, scale: f64) -> bool {
    ratio.abs() <= 1.0 && scale != 0.0 && scale.is_finite()
}

/// YAML path of generalized coordinate `i` (a joint of a tree, or a declared coordinate).
fn coordinate_path(model: &Model, i: usize) -> String {
    if model.joints.is_empty() {
        format!("coordinates[{i}]")
    } else {
        // Mimic joints are no coordinates.
        format!("joints[{}]", model.coordinate_joints().get(i).unwrap_or(&i))
    }
}

/// Name of generalized coordinate `i`.
fn coordinate_name(model: &Model, i: usize) -> &str {
    match &model.mechanism {
        Some(m) => m.coordinates.get(i).map_or("?", String::as_str),
        None => (model.coordinate_joints().get(i)).map_or("?", |&j| model.joints[j].name.as_str()),
    }
}

/// Where the constraint rows come from.
fn constraints_path(model: &Model) -> &'static str {
    match &model.mechanism {
        Some(m) if m.constraints.is_empty() && !m.loops.is_empty() => "loops",
        _ => "constraints",
    }
}

/// Diagnostics of the constant checks (errors and warnings, unlocated: the caller locates them
/// by path), for code in `scalar`.
pub fn constants(model: &Model, g: &Graph, qs: &Quantities, scalar: Scalar) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    // A structurally zero diagonal entry of M: the factorization pivots of that coordinate are
    // the constant 0 and M is singular for every q.
    for i in 0..qs.dof {
        if !g.is_zero(qs.mass_matrix[i][i]) {
            continue;
        }
        // A floating base's six rows come first.
        let base = if model.floating.is_some() { 6 } else { 0 };
        if i < base {
            // One error for the base, however many of its six directions are empty.
            if i > 0 && (0..i).any(|k| g.is_zero(qs.mass_matrix[k][k])) {
                continue;
            }
            out.push(
                Diagnostic::error(
                    "E0042",
                    "the mass matrix is singular for every q: the floating base and its joints move no mass or inertia along one of its six directions",
                )
                .at("base")
                .label("floating base")
                .help("give the root link (`joint: base`) a mass and a rotational inertia"),
            );
            continue;
        }
        let i = i - base;
        let name = coordinate_name(model, i);
        let path = coordinate_path(model, i);
        let d = if model.mechanism.is_none() {
            Diagnostic::error(
                "E0042",
                format!("the mass matrix is singular for every q: joint `{name}` moves no mass"),
            )
            .label("carries no mass or inertia, and neither do the links after it")
            .help("give this joint (or a link after it) a mass or inertia, or remove the joint")
        } else {
            Diagnostic::warning(
                "E0042",
                format!(
                    "the mass matrix is singular for every Q: coordinate `{name}` moves no mass; \
                     the factorizations of M always return NotPositiveDefinite"
                ),
            )
            .label("carries no mass or inertia")
            .help("controllers of a closed chain use the reduced inertia A = LᵀML; give a body on this coordinate a mass to factor M")
        };
        out.push(d.at(path));
    }
    let Some(cq) = &qs.constraints else {
        return out;
    };
    if let (Some(det), Some(scale)) = (g.as_const(cq.det), g.as_const(cq.det_scale)) {
        if !det_ok(det, scale, scalar) {
            out.push(
                Diagnostic::error(
                    "E0043",
                    format!(
                        "the constraints never determine the dependent coordinates: det Φ_p is the constant {det}"
                    ),
                )
                .at(constraints_path(model))
                .label("singular for every Q")
                .help("each dependent coordinate must appear in the constraints; check `independent` and the constraint equations"),
            );
        }
    }
    for st in &cq.closed_form {
        if let (Some(ratio), Some(scale)) = (g.as_const(st.ratio), g.as_const(st.scale)) {
            if !stage_ok(ratio, scale) {
                let name = coordinate_name(model, st.coordinate);
                out.push(
                    Diagnostic::error(
                        "E0044",
                        format!(
                            "the constraints have no solution for coordinate `{name}` at any Q \
                             (closed form: ratio {ratio}, scale {scale})"
                        ),
                    )
                    .at(constraints_path(model))
                    .label("cannot be assembled")
                    .help("check the lengths in the constraint equations: the loop cannot close"),
                );
            }
        }
    }
    out
}

/// The nodes the emitter writes, grouped by the part of the model they come from:
/// (what, YAML path, roots).
fn groups(model: &Model, qs: &Quantities) -> Vec<(String, String, Vec<Id>)> {
    let flat = |m: &[Vec<Id>]| m.iter().flatten().copied().collect::<Vec<_>>();
    let mut dynamics = flat(&qs.mass_matrix);
    dynamics.extend(flat(&qs.mass_matrix_dot));
    dynamics.extend(flat(&qs.coriolis_matrix));
    for v in [&qs.coriolis_vector, &qs.gravity, &qs.inverse_dynamics] {
        dynamics.extend(v);
    }
    dynamics.extend([qs.kinetic_energy, qs.potential_energy]);
    for f in &qs.frames {
        dynamics.extend(f.rotation.iter().flatten());
        dynamics.extend(f.position);
        dynamics.extend(flat(&f.jacobian));
    }
    let bodies = if model.joints.is_empty() {
        "bodies"
    } else {
        "links"
    };
    let mut out = vec![
        ("the dynamics".to_string(), bodies.to_string(), dynamics),
        (
            "the friction".to_string(),
            "friction".to_string(),
            qs.friction.clone(),
        ),
    ];
    for (t, tq) in model.tasks.iter().zip(&qs.tasks) {
        let mut r = tq.value.clone();
        if let Some((_, rot)) = &tq.orientation {
            r.extend(rot.iter().flatten());
        }
        r.extend(flat(&tq.jacobian));
        r.extend(flat(&tq.jacobian_dot));
        r.extend(&tq.jacobian_dot_qd);
        out.push((format!("task `{}`", t.name), format!("tasks.{}", t.name), r));
    }
    if let Some(c) = &qs.constraints {
        let mut r = c.phi.clone();
        r.extend(flat(&c.jacobian));
        r.extend(&c.bias);
        r.extend(flat(&c.reduced_map));
        r.extend(flat(&c.reduced_map_dot));
        r.extend([c.det, c.det_scale]);
        for s in &c.closed_form {
            r.extend(s.candidates);
            r.extend([s.ratio, s.scale]);
        }
        r.extend(flat(&c.reduced_inertia));
        r.extend(flat(&c.n1));
        r.extend(&c.reduced_gravity);
        out.push((
            "the constraints".to_string(),
            constraints_path(model).to_string(),
            r,
        ));
        for (name, y, rate) in &c.outputs {
            out.push((
                format!("output `{name}`"),
                format!("outputs.{name}"),
                vec![*y, *rate],
            ));
        }
        out.push((
            "the applied forces".to_string(),
            "forces".to_string(),
            c.applied.clone(),
        ));
    }
    out
}

/// The first constant that is not a finite number, or a function of a constant whose value is
/// not (`1/0`, `ln(0)`, `sqrt(-1)` kept unfolded), among the nodes needed for `roots`.
fn first_non_finite(g: &Graph, roots: &[Id]) -> Option<String> {
    g.reachable(roots)
        .into_iter()
        .find_map(|id| match g.node(id) {
            Node::Const(c) if !c.get().is_finite() => Some(format!("the constant {}", c.get())),
            Node::Call(f, a) => g
                .as_const(*a)
                .map(|c| (c, f.apply(c)))
                .filter(|(_, v)| !v.is_finite())
                .map(|(c, v)| match f {
                    Func::Recip => format!("`1 / {c}` = {v}"),
                    _ => format!("`{}({c})` = {v}", f.name()),
                }),
            Node::Mul(_, fs) => fs.iter().find_map(|(b, e)| {
                let c = g.as_const(*b)?;
                let v = c.powi(*e);
                (!v.is_finite()).then(|| match e {
                    -1 => format!("`1 / {c}` = {v}"),
                    _ => format!("`{c}^{e}` = {v}"),
                })
            }),
            Node::Pow(a, b) => match (g.as_const(*a), g.as_const(*b)) {
                (Some(x), Some(y)) if !x.powf(y).is_finite() => {
                    Some(format!("`{x}^{y}` = {}", x.powf(y)))
                }
                _ => None,
            },
            _ => None,
        })
}

/// A value that is not a finite number in anything the emitter writes (a division by a
/// constant zero, a function of a constant outside its domain, an overflow of constants):
/// never emitted as `1.0 / 0.0`, `inf` or `NaN`, reported at the part of the model it comes from.
/// `kernels`: also the factorization kernels (`None` where a warned-about singular `M` makes
/// some of their divisions constant zeros on purpose).
pub fn non_finite(
    model: &Model,
    g: &Graph,
    qs: &Quantities,
    kernels: Option<&Kernels>,
) -> Option<Diagnostic> {
    let found = groups(model, qs)
        .into_iter()
        .find_map(|(what, path, roots)| first_non_finite(g, &roots).map(|v| (what, path, v)))
        .or_else(|| {
            let kernels = kernels?;
            let roots: Vec<Id> = kernels
                .kernels
                .iter()
                .flat_map(|k| {
                    let mut v = match &k.output {
                        crate::decompose::Output::Matrix(v) => v.clone(),
                        crate::decompose::Output::Ldlt { l, d } => {
                            l.iter().chain(d).copied().collect()
                        }
                    };
                    v.extend(k.pivots.iter().map(|p| p.1));
                    v
                })
                .collect();
            first_non_finite(&kernels.graph, &roots)
                .map(|v| ("the factorizations".to_string(), String::new(), v))
        });
    let (what, path, v) = found?;
    Some(
        Diagnostic::error(
            "E0045",
            format!("{what} would compute {v}: not a finite number for any q"),
        )
        .at(path)
        .label("a division by zero or a value out of range")
        .help("check the constant parts of these expressions (a divisor that cancels to 0, ln or sqrt of a constant out of range, huge values)"),
    )
}

/// The constants (and coefficients) of the nodes needed for `roots`.
fn constants_of(g: &Graph, roots: &[Id]) -> Vec<f64> {
    let mut out = Vec::new();
    for id in g.reachable(roots) {
        match g.node(id) {
            Node::Const(c) => out.push(c.get()),
            Node::Add(c, ts) => {
                out.push(c.get());
                out.extend(ts.iter().map(|t| t.1.get()));
            }
            Node::Mul(c, _) => out.push(c.get()),
            _ => {}
        }
    }
    out
}

/// The range of single precision (E0048), for `--scalar f32`: a finite constant beyond
/// `f32::MAX` (it would be `inf`) is an error; a nonzero one that rounds to 0 or to a subnormal
/// (below `f32::MIN_POSITIVE`, precision lost) is a warning. Each names the quantity: the first
/// offending constant of a parameter default, a part of the model, or the factorizations.
pub fn f32_range(
    model: &Model,
    g: &Graph,
    qs: &Quantities,
    kernels: Option<&Kernels>,
) -> Vec<Diagnostic> {
    let mut found: Vec<(String, String, Vec<f64>)> = model
        .params
        .iter()
        .map(|p| {
            (
                format!("the default of parameter `{}`", p.name),
                format!("parameters.{}", p.name),
                vec![p.default],
            )
        })
        .collect();
    // The most specific part first (the dynamics include the friction and the frames), each
    // constant reported once.
    for (what, path, roots) in groups(model, qs).into_iter().rev() {
        let values = constants_of(g, &roots);
        found.push((what, path, values));
    }
    if let Some(k) = kernels {
        let roots: Vec<Id> = k
            .kernels
            .iter()
            .flat_map(|k| {
                let mut v = match &k.output {
                    crate::decompose::Output::Matrix(v) => v.clone(),
                    crate::decompose::Output::Ldlt { l, d } => l.iter().chain(d).copied().collect(),
                };
                v.extend(k.pivots.iter().map(|p| p.1));
                v
            })
            .collect();
        found.push((
            "the factorizations".to_string(),
            String::new(),
            constants_of(&k.graph, &roots),
        ));
    }
    let mut out = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for (what, path, values) in found {
        let new: Vec<f64> = values
            .iter()
            .copied()
            .filter(|v| v.is_finite() && !seen.contains(&v.to_bits()))
            .collect();
        seen.extend(values.iter().map(|v| v.to_bits()));
        let finite = new.iter().copied();
        if let Some(v) = finite.clone().find(|v| to_f32(*v).is_infinite()) {
            out.push(
                Diagnostic::error(
                    "E0048",
                    format!(
                        "{what} has the constant {v:e}, beyond the range of `f32` (largest {:e})",
                        f32::MAX
                    ),
                )
                .at(path.clone())
                .label("would be infinite in single precision")
                .help("change the units of the model so that its constants stay below 3.4e38, or generate in `f64`"),
            );
        }
        if let Some(v) = finite
            .clone()
            .find(|v| *v != 0.0 && to_f32(*v).abs() < f32::MIN_POSITIVE)
        {
            let r = to_f32(v);
            let became = if r == 0.0 {
                "0".to_string()
            } else {
                format!("the subnormal {r:e}, with fewer significant bits")
            };
            out.push(
                Diagnostic::warning(
                    "E0048",
                    format!("{what} has the constant {v:e}, which is {became} in `f32`"),
                )
                .at(path)
                .label("below the normal range of single precision (1.2e-38)")
                .help("change the units of the model so that its constants stay above 1.2e-38, or generate in `f64`"),
            );
        }
    }
    out
}

/// The statement limit, for a function of `stmts` statements.
pub fn too_long(function: &str, stmts: usize) -> Option<Diagnostic> {
    (stmts > MAX_FUNCTION_STATEMENTS).then(|| {
        Diagnostic::error(
            "E0047",
            format!(
                "the generated function `{function}` would have {stmts} statements, more than the limit of {MAX_FUNCTION_STATEMENTS}"
            ),
        )
        .label("too large to compile")
        .help("reduce the model: fewer joints or tasks, simpler expressions, or bake the parameters (`--bake`) so constants fold")
    })
}

/// E0124 (a warning): the functions of `counts` (name, `let` statements) past
/// [`DEBUG_INFO_LETS`], largest first, with the remedy for a `dev` build.
pub fn debug_info_depth(counts: &[(String, usize)]) -> Option<Diagnostic> {
    let mut deep: Vec<&(String, usize)> = counts
        .iter()
        .filter(|(_, n)| *n > DEBUG_INFO_LETS)
        .collect();
    deep.sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
    let (first, n) = deep.first().map(|(f, n)| (f.as_str(), *n))?;
    let others = match deep.len() {
        1 => String::new(),
        2 => ", and 1 other function has as many".to_string(),
        k => format!(", and {} other functions have as many", k - 1),
    };
    Some(
        Diagnostic::warning(
            "E0124",
            format!(
                "the generated function `{first}` has {n} `let` statements (more than {DEBUG_INFO_LETS}){others}: a `dev` build with debug info may overflow rustc's stack on such a function (SIGSEGV in LLVM's debug-info writer)"
            ),
        )
        .help("in the crate that includes this model set `[profile.dev.package.<crate>] debug = false` (or build with `RUST_MIN_STACK=268435456`); release builds are not affected; `--only`/`--skip` generate fewer functions"),
    )
}
