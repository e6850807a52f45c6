//! Operational-space tasks: coordinates of a point on a link or a named frame.

use super::ctx::Ctx;
use super::expr::did_you_mean;
use super::{names, Expr, NamedFrame, Task, ORIENTATION, TASK_VARIABLES};
use crate::diag::Diagnostic;
use crate::parse::ast;

/// The tasks; each names the link (looked up first) or the named frame that carries its point.
pub(super) fn lower_tasks(
    cx: &mut Ctx<'_>,
    f: &ast::ModelFile,
    link_of: &[Option<usize>],
    frames: &[NamedFrame],
) -> Vec<Task> {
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
        let frame = match f.links.iter().position(|l| l.name == t.link) {
            Some(li) => link_of.iter().position(|x| *x == Some(li)),
            None => (frames.iter().position(|fr| fr.name == t.link)).map(|k| f.joints.len() + k),
        };
        if frame.is_none() && super::floating::is_root_link_name(f, &t.link) {
            cx.report(
                Diagnostic::error(
                    "E0060",
                    format!(
                        "task `{name}` is on the floating root link `{}`: not supported yet",
                        t.link
                    ),
                )
                .at(format!("{path}.link"))
                .label("the root body")
                .help("declare a named frame on the root link (`frames:`) and put the task on it"),
            );
        } else if frame.is_none() {
            let mut d = Diagnostic::error(
                "E0060",
                format!(
                    "task `{name}` is on link `{}`, which does not exist",
                    t.link
                ),
            )
            .at(format!("{path}.link"))
            .label("unknown link");
            let known = (f.links.iter().map(|l| l.name.as_str()))
                .chain(frames.iter().map(|fr| fr.name.as_str()));
            if let Some(c) = did_you_mean(&t.link, known) {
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
        if let (Some(frame), Some(point), Some(coordinates), None) = (
            frame,
            point,
            coords.into_iter().collect::<Option<Vec<_>>>(),
            orientation_at.get(1),
        ) {
            out.push(Task {
                name: name.clone(),
                frame,
                point,
                coordinates,
                orientation,
                coordinate_text,
            });
        }
    }
    out
}
