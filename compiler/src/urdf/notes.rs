//! What the import changed about the robot, said on stderr by the CLI (the YAML `doc:` is read
//! later, if ever): mass left out with a tip link, a legged robot imported fixed-base, the
//! floating base and its mass, mimic couplings not enforced.

use std::collections::BTreeSet;

use super::geometry::Frame;
use super::list;
use super::tree::Tree;
use super::walk::Imported;
use urdf_rs::JointType;

/// At most this many link names are listed in one note.
const MAX_NAMES: usize = 6;

fn mass(tree: &Tree<'_>, l: usize) -> f64 {
    tree.robot.links[l].inertial.mass.value
}

/// `l` is `base` or below it.
fn below(tree: &Tree<'_>, base: usize, mut l: usize) -> bool {
    for _ in 0..=tree.robot.links.len() {
        if l == base {
            return true;
        }
        match tree.parent_joint[l] {
            Some(j) => l = tree.joint_links[j].0,
            None => return false,
        }
    }
    false
}

fn some_names(tree: &Tree<'_>, links: &[usize]) -> String {
    let names: Vec<String> = links
        .iter()
        .take(MAX_NAMES)
        .map(|&l| tree.link_name(l).to_string())
        .collect();
    let more = links.len().saturating_sub(MAX_NAMES);
    if more > 0 {
        format!("{} and {more} more", list(&names))
    } else {
        list(&names)
    }
}

/// How far below the root link (at `q = 0`) a chain must reach to count as a leg: solo12's legs
/// reach 0.32 m; fingers of a hand (up), arms (sideways) and casters (up from the footprint) do
/// not qualify.
const LEG_DROP: f64 = 0.15;

/// Moving joints in the subtree hanging from joint `j`, and the lowest `z` (in the frame `at`
/// of `j`'s parent link, at `q = 0`) of the links in it.
fn chain_below(tree: &Tree<'_>, j: usize, at: Frame) -> (usize, f64) {
    let (mut n, mut low) = (0, f64::INFINITY);
    let mut stack = vec![(j, at)];
    while let Some((j, at)) = stack.pop() {
        let joint = &tree.robot.joints[j];
        if joint.joint_type != JointType::Fixed {
            n += 1;
        }
        let frame = at.then(&Frame::from_pose(&joint.origin));
        low = low.min(frame.pos[2]);
        for &c in &tree.child_joints[tree.joint_links[j].1] {
            stack.push((c, frame));
        }
    }
    (n, low)
}

/// The URDF tree from `root` looks like a legged robot: the root (with the links fixed to it)
/// has mass, and at least two chains of two or more moving joints hang from it and reach
/// [`LEG_DROP`] below it. Returns the root's mass and the number of such legs.
fn legged(tree: &Tree<'_>, root: usize) -> Option<(f64, usize)> {
    let mut body_mass = 0.0;
    let mut legs = 0;
    let mut stack = vec![(root, Frame::IDENTITY)];
    while let Some((l, at)) = stack.pop() {
        body_mass += mass(tree, l);
        for &j in &tree.child_joints[l] {
            let joint = &tree.robot.joints[j];
            if joint.joint_type == JointType::Fixed {
                stack.push((
                    tree.joint_links[j].1,
                    at.then(&Frame::from_pose(&joint.origin)),
                ));
            } else {
                let (n, low) = chain_below(tree, j, at);
                if n >= 2 && low < -LEG_DROP {
                    legs += 1;
                }
            }
        }
    }
    (body_mass > 0.0 && legs >= 2).then_some((body_mass, legs))
}

/// The notes for an import from `base` (`tip`: the tip link, if one was given).
pub(super) fn notes(
    tree: &Tree<'_>,
    imp: &Imported,
    base: usize,
    tip: Option<usize>,
    how: super::mimic::MimicImport,
) -> Vec<String> {
    let robot = tree.robot;
    let mut notes = Vec::new();
    let mut kept: BTreeSet<usize> = imp.fixed_to_base.iter().copied().collect();
    kept.insert(base);
    for b in &imp.bodies {
        kept.insert(b.link);
        kept.extend(b.merged.iter().map(|&(l, _, _)| l));
    }
    if let Some(tip) = tip {
        let dropped: Vec<usize> = (0..robot.links.len())
            .filter(|&l| !kept.contains(&l) && below(tree, base, l))
            .collect();
        if !dropped.is_empty() {
            let kg: f64 = dropped.iter().map(|&l| mass(tree, l)).sum();
            notes.push(format!(
                "note: tip link `{}`: {} links below `{}` and off the chain to the tip are left \
                 out, {kg:.3} kg in all: {}",
                tree.link_name(tip),
                dropped.len(),
                tree.link_name(base),
                some_names(tree, &dropped)
            ));
        }
    }
    let root = tree.top_of(base).unwrap_or(base);
    if root != base {
        let above: Vec<usize> = (0..robot.links.len())
            .filter(|&l| !kept.contains(&l) && !below(tree, base, l))
            .collect();
        let kg: f64 = above.iter().map(|&l| mass(tree, l)).sum();
        notes.push(format!(
            "note: base link `{}`: {} links that are not below it are left out, {kg:.3} kg in \
             all: {}",
            tree.link_name(base),
            above.len(),
            some_names(tree, &above)
        ));
    }
    match &imp.root {
        None => notes.extend(legged_note(tree, root, base)),
        Some(parts) => notes.push(floating_note(tree, imp, parts)),
    }
    for b in &imp.bodies {
        let (Some(m), Some(c)) = (
            &robot.joints[b.joint].mimic,
            super::mimic::coupling(robot, imp, how, b.joint),
        ) else {
            continue;
        };
        notes.push(super::mimic::note(
            &robot.joints[b.joint].name,
            &m.joint,
            m.multiplier.unwrap_or(1.0),
            m.offset.unwrap_or(0.0),
            &c,
        ));
    }
    notes
}

/// A fixed-base import of what looks like a legged robot: says what is dropped and points to
/// `--floating`.
fn legged_note(tree: &Tree<'_>, root: usize, base: usize) -> Option<String> {
    let (kg, chains) = legged(tree, root)?;
    let trunk = if root == base {
        format!("its mass ({kg:.3} kg) is dropped")
    } else {
        format!(
            "`{}` is fixed to the ground instead, and the trunk `{}` ({kg:.3} kg) is dropped",
            tree.link_name(base),
            tree.link_name(root)
        )
    };
    Some(format!(
        "note: this looks like a legged robot ({chains} chains of moving joints reach down from \
         root link `{}`), but it is imported fixed-base: {trunk}. `--floating` gives it a \
         free-floating base.",
        tree.link_name(root)
    ))
}

/// The floating base: which link, its mass (with the links fixed to it) and the robot's.
fn floating_note(tree: &Tree<'_>, imp: &Imported, root: &[super::mass::MassProps]) -> String {
    let kg: f64 = root.iter().map(|p| p.mass).sum();
    let all = kg
        + (imp.bodies.iter().flat_map(|b| &b.parts))
            .map(|p| p.mass)
            .sum::<f64>();
    let with = if imp.fixed_to_base.is_empty() {
        String::new()
    } else {
        format!(
            " with the links fixed to it ({})",
            some_names(tree, &imp.fixed_to_base)
        )
    };
    let massless = if kg == 0.0 {
        "; it is massless: the base's mass and inertia are those of the links on its joints"
    } else {
        ""
    };
    format!(
        "warning: link `{}` is a free-floating base (`base: floating`, q = [position (3), \
         quaternion x y z w (4), joints], v = [linear, angular velocity in the base frame, joint \
         rates]): {kg:.3} kg{with}, of {all:.3} kg in all{massless}",
        tree.link_name(imp.base)
    )
}

/// A URDF `floating` joint taken for the floating base: says so, and that its `<origin>` (a
/// constant offset of the base pose) is not imported.
pub(super) fn free_joint(tree: &Tree<'_>, j: usize) -> Vec<String> {
    let joint = &tree.robot.joints[j];
    let (above, below) = tree.joint_links[j];
    let mut notes = vec![format!(
        "note: floating joint `{}` is the floating base: link `{}` is its root body, link `{}` \
         (the world) is not part of the model",
        joint.name,
        tree.link_name(below),
        tree.link_name(above)
    )];
    if *joint.origin.xyz != [0.0; 3] || *joint.origin.rpy != [0.0; 3] {
        notes.push(format!(
            "warning: the `<origin>` of floating joint `{}` is not imported: the base pose in q \
             is the world pose of link `{}` itself",
            joint.name,
            tree.link_name(below)
        ));
    }
    notes
}
