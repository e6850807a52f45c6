//! Floating bases (`base: floating`): a free-floating root body instead of the fixed ground.
//!
//! The root body is the link with `joint: base` (a six-DOF free flyer, Pinocchio's convention:
//! `q = [p_b, quat (x, y, z, w), joints]`, `v = [v_b, ω_b (base frame), q̇]`). Joints with
//! `parent: base` or `parent: <root link>` hang on it, exactly as joints hang on the ground of
//! a fixed base, so `Joint::parent == None` keeps meaning "on the base" and every joint-tree
//! stage is unchanged; the root's mass properties are [`super::Model::floating`]. Joint trees
//! only: closed chains (pose bodies or loops) with a floating base are refused.

use super::ctx::Ctx;
use super::tree::lower_link;
use super::Link;
use crate::diag::Diagnostic;
use crate::parse::ast::{BaseKind, LinkSrc, ModelFile};

/// The name of the joint a root link names.
const BASE: &str = "base";

/// Whether `l` is the root body of a floating base (so it is not a joint's link).
pub(super) fn is_root_link(f: &ModelFile, l: &LinkSrc) -> bool {
    f.base == BaseKind::Floating && l.joint == BASE
}

/// Whether `name` is the root link of a floating base (frames on it are fixed to the base).
pub(super) fn is_root_link_name(f: &ModelFile, name: &str) -> bool {
    (f.links.iter()).any(|l| l.name == name && is_root_link(f, l))
}

/// `base: floating` is for joint trees: refuses the first closed-chain key (E0052), reported
/// before the closed-chain lowering so both kinds of model say so.
pub(super) fn check_supported(cx: &mut Ctx<'_>, f: &ModelFile) {
    if f.base != BaseKind::Floating {
        return;
    }
    let closed = [
        ("coordinates", f.coordinates.is_some()),
        ("bodies", !f.bodies.is_empty()),
        ("loops", !f.loops.is_empty()),
        ("constraints", !f.constraints.is_empty()),
        ("independent", !f.independent.is_empty()),
        ("outputs", !f.outputs.0.is_empty()),
        ("actuated", f.actuated.is_some()),
    ];
    // The first such key is enough: a mechanism has several.
    if let Some((key, _)) = closed.into_iter().find(|(_, present)| *present) {
        cx.report(
            Diagnostic::error(
                "E0052",
                format!("`{key}` with `base: floating`: closed chains on a floating base are not supported"),
            )
            .at(key)
            .located(cx.locator.key(cx.source, key))
            .label("closed-chain key")
            .help("a floating base is for joint trees (legged robots, humanoids); remove `base: floating` or this key"),
        );
    }
}

/// The root body of a floating base (`None` for a fixed base or after an error): exactly one
/// link with `joint: base` (E0051 if none, E0026 for a second), no joint named `base` (E0020).
pub(super) fn lower_root(cx: &mut Ctx<'_>, f: &ModelFile) -> Option<Link> {
    if f.base != BaseKind::Floating {
        return None;
    }
    for (i, j) in f.joints.iter().enumerate() {
        if j.name == BASE {
            cx.report(
                Diagnostic::error(
                    "E0020",
                    "`base` is reserved for the floating base: `joint: base` names the root body",
                )
                .at(format!("joints[{i}].name"))
                .label("reserved name")
                .help("rename the joint"),
            );
        }
    }
    let roots: Vec<usize> = (f.links.iter().enumerate())
        .filter(|(_, l)| is_root_link(f, l))
        .map(|(i, _)| i)
        .collect();
    let Some(&first) = roots.first() else {
        cx.report(
            Diagnostic::error("E0051", "a floating base needs its body: no link has `joint: base`")
                .at("base")
                .located(cx.locator.key(cx.source, "base"))
                .label("floating base without a root body")
                .help("add the root link, e.g. `- { name: trunk, joint: base, mass: 5.0, com: [0, 0, 0], inertia: {xx: 0.05, yy: 0.05, zz: 0.08} }`; joints hang on it with `parent: trunk` (or `parent: base`)"),
        );
        return None;
    };
    for &li in &roots[1..] {
        cx.report(
            Diagnostic::error(
                "E0026",
                format!(
                    "the floating base already carries link `{}`",
                    f.links[first].name
                ),
            )
            .at(format!("links[{li}].joint"))
            .label("second root body")
            .help("the floating base is one rigid body: merge the two links, or hang this one on a joint"),
        );
    }
    lower_link(cx, &f.links[first], first, &f.checks)
}

#[cfg(test)]
mod tests {
    use crate::model::{lower, Model};
    use crate::parse::parse;

    fn lowered(src: &str) -> Result<Model, String> {
        let parsed = parse("m.yaml", src).map_err(|r| r.render())?;
        lower("m.yaml", src, &parsed)
            .map(|(m, _)| m)
            .map_err(|r| r.render())
    }

    const QUAD: &str = "name: hopper
base: floating
links:
  - { name: trunk, joint: base, mass: 5.0, com: [0.01, 0, 0], inertia: {xx: 0.05, yy: 0.06, zz: 0.08} }
  - { name: thigh, joint: hip, mass: 1.0, com: [0, 0, -0.1], inertia: {xx: 0.01, yy: 0.01, zz: 0.001} }
  - { name: shin, joint: knee, mass: 0.5, com: [0, 0, -0.1], inertia: {xx: 0.005, yy: 0.005, zz: 0.0005} }
  - { name: arm, joint: shoulder, mass: 0.3 }
joints:
  - { name: hip, type: revolute, parent: trunk, origin: {xyz: [0.2, 0, 0]}, axis: [0, 1, 0] }
  - { name: knee, type: revolute, origin: {xyz: [0, 0, -0.2]}, axis: [0, 1, 0] }
  - { name: shoulder, type: revolute, parent: base, origin: {xyz: [-0.2, 0, 0.1]}, axis: [1, 0, 0] }
frames:
  - { name: imu, link: trunk, origin: {xyz: [0, 0, 0.05]} }
";

    #[test]
    fn root_body_and_joints_on_it() {
        let m = lowered(QUAD).unwrap();
        let root = m.floating.as_ref().expect("floating root");
        assert_eq!(root.name, "trunk");
        assert_eq!(m.joints.len(), 3);
        assert_eq!(m.joints[0].parent, None, "parent: trunk is the root");
        assert_eq!(m.joints[1].parent, Some(0));
        assert_eq!(m.joints[2].parent, None, "parent: base is the root");
        // A frame on the root link is fixed to the base.
        assert_eq!(m.frames.len(), 1);
        assert_eq!(m.frames[0].joint, None);
        let nm = m.numeric(None);
        let nroot = nm.floating.expect("numeric root");
        assert_eq!((nroot.name.as_str(), nroot.mass), ("trunk", 5.0));
        assert_eq!(nroot.com, [0.01, 0.0, 0.0]);
        assert_eq!(nroot.inertia[1][1], 0.06);
    }

    #[test]
    fn fixed_is_the_default() {
        let src = QUAD.replace("base: floating\n", "");
        let e = lowered(&src).unwrap_err();
        assert!(e.contains("E0021") && e.contains("base: floating"), "{e}");
        let src = "name: arm\nlinks: [{ name: l, joint: j, mass: 1 }]\njoints: [{ name: j, type: revolute, dh: {a: 1} }]\n";
        assert!(lowered(src).unwrap().floating.is_none());
    }

    #[test]
    fn diagnostics() {
        let no_root = QUAD.replace("joint: base,", "joint: hip2,");
        let e = lowered(&no_root).unwrap_err();
        assert!(
            e.contains("E0051") && e.contains("a floating base needs its body"),
            "{e}"
        );
        let two = QUAD.replace("joint: shoulder, mass", "joint: base, mass");
        let e = lowered(&two).unwrap_err();
        assert!(
            e.contains("E0026") && e.contains("already carries link `trunk`"),
            "{e}"
        );
        let named_base = QUAD.replace("name: shoulder,", "name: base,");
        let e = lowered(&named_base).unwrap_err();
        assert!(e.contains("E0020") && e.contains("reserved"), "{e}");
        let closed =
            format!("{QUAD}loops:\n  - {{ a: {{ body: shin }}, b: {{ body: arm }}, axes: [x] }}\n");
        let e = lowered(&closed).unwrap_err();
        assert!(e.contains("E0052") && e.contains("`loops`"), "{e}");
        let mech = "name: m\nbase: floating\ncoordinates: [a]\nbodies: [{ name: b, pose: {x: a, y: 0, angle: 0}, mass: 1, inertia: 1 }]\n";
        let e = lowered(mech).unwrap_err();
        assert!(e.contains("E0052") && e.contains("`coordinates`"), "{e}");
        let task = format!("{QUAD}tasks:\n  body: {{ link: trunk, coordinates: [x] }}\n");
        let e = lowered(&task).unwrap_err();
        assert!(
            e.contains("E0060") && e.contains("floating root link"),
            "{e}"
        );
        let task = format!("{QUAD}tasks:\n  body: {{ link: imu, coordinates: [x] }}\n");
        assert!(
            lowered(&task).is_ok(),
            "a task on a frame on the root lowers"
        );
        let bad = QUAD.replace("base: floating", "base: flying");
        assert!(lowered(&bad).unwrap_err().contains("floating"));
    }

    /// Generation builds the dynamics, frames, tasks, forward dynamics and (asked for) the
    /// regressor of a floating base.
    #[test]
    fn generation_of_what_is_built() {
        let no_frames = QUAD.split("frames:").next().unwrap();
        let massless = crate::generate_str("m.yaml", no_frames, &Default::default())
            .unwrap_err()
            .to_string();
        assert!(
            massless.contains("E0042") && massless.contains("joint `shoulder` moves no mass"),
            "{massless}"
        );
        let no_frames = no_frames.replace(
            "{ name: arm, joint: shoulder, mass: 0.3 }",
            "{ name: arm, joint: shoulder, mass: 0.3, com: [0, 0.1, 0] }",
        );
        let no_frames = no_frames.as_str();
        let code = crate::generate_str("m.yaml", no_frames, &Default::default())
            .expect("a floating tree generates")
            .code;
        assert!(
            code.contains("impl Dynamics<9, f64, 10> for Hopper"),
            "{code}"
        );
        assert!(code.contains("impl FloatingBase<9, 10> for Hopper"));
        assert!(code.contains("impl FrameKinematics<9, f64, 10> for Hopper"));
        // The generated forward dynamics over `v` (the default selection has it).
        assert!(code.contains("impl ForwardDynamics<9, f64, 10> for Hopper"));
        assert!(code.contains("fn forward_dynamics_into("));
        let task = format!("{no_frames}tasks:\n  hand: {{ link: arm, coordinates: [x] }}\n");
        let code = crate::generate_str("m.yaml", &task, &Default::default())
            .expect("a task on a floating base generates")
            .code;
        assert!(
            code.contains("impl TaskMap<9, 1, f64, 10> for HopperHand"),
            "{code}"
        );
        // The regressor over `v` (opt-in): the root's ten standard parameters first.
        let opts = crate::GenerateOptions {
            only: Some(vec!["regressor".to_string()]),
            ..Default::default()
        };
        let code = crate::generate_str("m.yaml", no_frames, &opts)
            .expect("a floating regressor generates")
            .code;
        assert!(
            code.contains("impl StandardRegressor<9, 40, f64, 10> for Hopper"),
            "{code}"
        );
        assert!(code.contains("f64, 10> for Hopper"));
        assert!(code.contains("\"trunk.m\""));
        let m = lowered(QUAD).unwrap();
        let r = crate::dynamics::regressor::derive(&m, true).expect("a floating regressor");
        assert_eq!((r.dof, r.standard_values.len()), (9, 40));
    }
}
