//! What the import changed about the robot, said on stderr by the CLI (the YAML `doc:` is read
//! later, if ever): mass left out with a tip link, a legged robot imported fixed-base, mimic
//! couplings not enforced.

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
    if let Some((kg, chains)) = legged(tree, root) {
        let trunk = if root == base {
            format!("its mass ({kg:.3} kg) is dropped")
        } else {
            format!(
                "`{}` is fixed to the ground instead, and the trunk `{}` ({kg:.3} kg) is dropped",
                tree.link_name(base),
                tree.link_name(root)
            )
        };
        notes.push(format!(
            "note: this looks like a legged robot ({chains} chains of moving joints reach down \
             from root link `{}`), but it is imported fixed-base: {trunk}. Floating bases are the \
             next step of issue 13.",
            tree.link_name(root)
        ));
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
