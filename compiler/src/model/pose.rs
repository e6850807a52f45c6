//! Bodies of a closed-chain mechanism placed by pose expressions of the coordinates.

use super::ctx::Ctx;
use super::tree::lower_mass_properties;
use super::{Expr, PoseBody, Rotation};
use crate::diag::Diagnostic;
use crate::parse::ast::{self, RawExpr};

/// A body placed by pose expressions: planar (`x`, `y`, `angle`; `com` 2-D; scalar inertia)
/// or spatial (`position`, then `rotation` steps or a `matrix`; `com` 3-D; inertia tensor).
pub(super) fn lower_pose_body(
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
pub(super) fn lower_rotation_matrix(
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
