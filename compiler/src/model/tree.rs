//! Serial chains and trees: joint order, joints with their placement, links and their mass
//! properties.

use super::ctx::Ctx;
use super::{inertia, Elem, Expr, Joint, JointKind, Link, Placement};
use crate::diag::Diagnostic;
use crate::parse::ast::{self, CheckLevel, JointType, RawExpr};

/// Parents before children (stable in declaration order), or the joints of a cycle.
pub(super) fn topological_order(parents: &[Option<usize>]) -> Result<Vec<usize>, Vec<usize>> {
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

pub(super) fn lower_joint(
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
        mimic: None,
    })
}

pub(super) fn lower_link(
    cx: &mut Ctx<'_>,
    l: &ast::LinkSrc,
    li: usize,
    checks: &ast::Checks,
) -> Option<Link> {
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
pub(super) fn lower_mass_properties(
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
