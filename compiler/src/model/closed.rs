//! Closed chains: mechanisms in generalized coordinates (`coordinates:`) and joint trees
//! closed by loops or constraints; their actuated, independent coordinates and outputs.

use super::ctx::{zero3, Ctx};
use super::expr::did_you_mean;
use super::pose::lower_pose_body;
use super::{names, select, AppliedForce, Expr, Mechanism, Model, Param, PointLoop, PoseBody};
use crate::diag::{Diagnostic, Report};
use crate::parse::ast;

/// Validation of a closed-chain mechanism (`coordinates:` instead of `joints:`).
pub(super) fn lower_mechanism(
    file_name: &str,
    source: &str,
    f: &ast::ModelFile,
    mut cx: Ctx<'_>,
    params: Vec<Param>,
    gravity: Option<[Expr; 3]>,
) -> Result<(Model, Report), Report> {
    let coordinates = f.coordinates.clone().unwrap_or_default();
    for key in ["joints", "links", "friction", "frames", "tasks"] {
        let present = match key {
            "joints" => !f.joints.is_empty(),
            "links" => !f.links.is_empty(),
            "friction" => f.friction.is_some(),
            "frames" => !f.frames.is_empty(),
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
            frames: Vec::new(),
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
            floating: None,
        },
        report,
    ))
    .and_then(|(m, r)| select::attach(locator, source, m, f.generate.as_deref(), r))
}

/// The actuated coordinates (all when `actuated` is absent); an unknown or repeated name is
/// reported (E0071). `noun` names what the coordinates are in the file.
pub(super) fn lower_actuated(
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
pub(super) fn lower_outputs(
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
pub(super) fn resolve_independent(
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

/// The closed-chain part of a joint-tree model: coordinates are the joint variables; loops
/// join points on links (or the ground).
pub(super) fn lower_tree_closure(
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
