//! The depth-first walk from the base link: moving joints become bodies, links on fixed
//! joints are merged into the body that carries them, and every inertia is checked. With a
//! floating base the base link and the links fixed to it are one more body, the root.

use std::collections::BTreeSet;

use urdf_rs::JointType;

use super::geometry::{matrix_to_rpy, tidy_vec, Frame, Vec3, IDENTITY};
use super::mass::{mass_props, MassProps};
use super::tree::Tree;
use super::ImportError;
use crate::model::inertia::symmetric_eigenvalues;

/// One moving joint of the output with the rigid body it carries.
pub(super) struct Body {
    /// URDF joint and its child link.
    pub(super) joint: usize,
    pub(super) link: usize,
    /// Body the joint hangs on (`None`: the base).
    pub(super) parent: Option<usize>,
    pub(super) xyz: Vec3,
    pub(super) rpy: Vec3,
    pub(super) axis: Vec3,
    /// Mass properties of the link and of everything fixed to it, in the link frame.
    pub(super) parts: Vec<MassProps>,
    /// Links merged into this body through fixed joints: (link, fixed joint, the link's frame
    /// in this body's link frame).
    pub(super) merged: Vec<(usize, usize, Frame)>,
}

/// How the depth-first walk reached a link.
pub(super) enum Via {
    Base,
    Fixed {
        joint: usize,
        body: Option<usize>,
        frame: Frame,
    },
    Moving {
        joint: usize,
        parent: Option<usize>,
        /// The parent link's frame in the parent body's frame (`None`: identical).
        frame: Option<Frame>,
    },
}

pub(super) struct Imported {
    pub(super) base: usize,
    pub(super) bodies: Vec<Body>,
    /// Links fixed to the base (their mass properties are dropped).
    pub(super) fixed_to_base: Vec<usize>,
    /// Their frames in the base frame, in the same order.
    pub(super) base_frames: Vec<Frame>,
    /// A floating base: the mass properties of the base link and of the links fixed to it, in
    /// the base link frame (`None`: a fixed base, whose mass properties are dropped unchecked).
    pub(super) root: Option<Vec<MassProps>>,
    /// Whether some link's inertia violates the triangle inequality.
    pub(super) triangle_violated: Vec<usize>,
    /// Links whose inertia was rounding noise that is not positive semi-definite (set to zero).
    pub(super) noise_zeroed: Vec<usize>,
    /// Number of URDF links visited.
    pub(super) visited: usize,
}

/// An inertia tensor that is not positive semi-definite but smaller than the link's mass at
/// this radius (metres) is taken for rounding noise of a point mass.
pub(super) const NOISE_RADIUS: f64 = 1e-6;

pub(super) fn check_finite(
    values: &[f64],
    what: impl FnOnce() -> String,
) -> Result<(), ImportError> {
    if values.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(ImportError::NonFinite { what: what() })
    }
}

/// The walk from `base` (`floating`: the base link is a free-floating root body whose mass
/// counts; else the fixed ground).
pub(super) fn walk(
    tree: &Tree<'_>,
    base: usize,
    only: Option<&BTreeSet<usize>>,
    floating: bool,
) -> Result<Imported, ImportError> {
    let robot = tree.robot;
    let mut out = Imported {
        base,
        bodies: Vec::new(),
        fixed_to_base: Vec::new(),
        base_frames: Vec::new(),
        root: floating.then(Vec::new),
        triangle_violated: Vec::new(),
        noise_zeroed: Vec::new(),
        visited: 0,
    };
    let mut seen = vec![false; robot.links.len()];
    let mut stack = vec![(base, Via::Base)];
    while let Some((l, via)) = stack.pop() {
        if std::mem::replace(&mut seen[l], true) {
            return Err(ImportError::Cycle(tree.link_name(l).to_string()));
        }
        out.visited += 1;
        // Where this link's frame is: in which body, at which transform (None: the body frame).
        let (body, frame) = match via {
            Via::Base => (None, None),
            Via::Fixed { joint, body, frame } => {
                match body {
                    Some(b) => out.bodies[b].merged.push((l, joint, frame)),
                    None => {
                        out.fixed_to_base.push(l);
                        out.base_frames.push(frame);
                    }
                }
                (body, Some(frame))
            }
            Via::Moving {
                joint,
                parent,
                frame,
            } => {
                let j = &robot.joints[joint];
                let raw_axis = *j.axis.xyz;
                let norm = raw_axis.iter().map(|x| x * x).sum::<f64>().sqrt();
                if norm < 1e-12 {
                    return Err(ImportError::ZeroAxis {
                        joint: j.name.clone(),
                    });
                }
                let axis = raw_axis.map(|x| x / norm);
                let (xyz, rpy) = match frame {
                    None => (*j.origin.xyz, *j.origin.rpy),
                    // A pure translation (the common case) keeps the URDF angles as written.
                    Some(f) if f.rot == IDENTITY => {
                        (f.then(&Frame::from_pose(&j.origin)).pos, *j.origin.rpy)
                    }
                    Some(f) => {
                        let t = f.then(&Frame::from_pose(&j.origin));
                        (tidy_vec(t.pos), tidy_vec(matrix_to_rpy(&t.rot)))
                    }
                };
                out.bodies.push(Body {
                    joint,
                    link: l,
                    parent,
                    xyz,
                    rpy,
                    axis,
                    parts: Vec::new(),
                    merged: Vec::new(),
                });
                (Some(out.bodies.len() - 1), None)
            }
        };

        // Mass properties (a fixed base's are dropped unchecked).
        if body.is_some() || out.root.is_some() {
            let props = checked_props(tree, l, frame.as_ref(), &mut out)?;
            match (body, out.root.as_mut()) {
                (Some(b), _) => out.bodies[b].parts.push(props),
                (None, Some(root)) => root.push(props),
                (None, None) => {}
            }
        }

        // Children, pushed in reverse so that they are visited in declaration order.
        for &ji in tree.child_joints[l].iter().rev() {
            if only.is_some_and(|set| !set.contains(&ji)) {
                continue;
            }
            let j = &robot.joints[ji];
            check_finite(
                &j.origin
                    .xyz
                    .iter()
                    .chain(j.origin.rpy.iter())
                    .copied()
                    .collect::<Vec<_>>(),
                || format!("the `<origin>` of joint `{}`", j.name),
            )?;
            let child = tree.joint_links[ji].1;
            let via = match j.joint_type {
                JointType::Fixed => Via::Fixed {
                    joint: ji,
                    body,
                    frame: frame
                        .unwrap_or(Frame::IDENTITY)
                        .then(&Frame::from_pose(&j.origin)),
                },
                JointType::Revolute | JointType::Continuous | JointType::Prismatic => {
                    check_finite(&*j.axis.xyz, || {
                        format!("the `<axis>` of joint `{}`", j.name)
                    })?;
                    Via::Moving {
                        joint: ji,
                        parent: body,
                        frame,
                    }
                }
                // Under the root: the URDF's way of saying "floating base".
                JointType::Floating if l == base && body.is_none() => {
                    return Err(ImportError::FloatingJoint {
                        joint: j.name.clone(),
                        child: tree.link_name(child).to_string(),
                    })
                }
                JointType::Floating | JointType::Planar | JointType::Spherical => {
                    return Err(ImportError::UnsupportedJoint {
                        joint: j.name.clone(),
                        kind: format!("{:?}", j.joint_type).to_lowercase(),
                    })
                }
            };
            stack.push((child, via));
        }
    }
    Ok(out)
}

/// Link `l`'s mass properties in `frame` (`None`: its own), checked: finite, mass not
/// negative, inertia positive semi-definite (rounding noise of a point mass is zeroed, a
/// triangle-inequality violation recorded).
fn checked_props(
    tree: &Tree<'_>,
    l: usize,
    frame: Option<&Frame>,
    out: &mut Imported,
) -> Result<MassProps, ImportError> {
    let link = &tree.robot.links[l];
    let inertial = &link.inertial;
    let i = &inertial.inertia;
    check_finite(
        &[
            inertial.mass.value,
            i.ixx,
            i.ixy,
            i.ixz,
            i.iyy,
            i.iyz,
            i.izz,
        ]
        .into_iter()
        .chain(*inertial.origin.xyz)
        .chain(*inertial.origin.rpy)
        .collect::<Vec<_>>(),
        || format!("the `<inertial>` of link `{}`", link.name),
    )?;
    if inertial.mass.value < 0.0 {
        return Err(ImportError::NegativeMass {
            link: link.name.clone(),
            mass: inertial.mass.value,
        });
    }
    let tensor = [
        [i.ixx, i.ixy, i.ixz],
        [i.ixy, i.iyy, i.iyz],
        [i.ixz, i.iyz, i.izz],
    ];
    let eig = symmetric_eigenvalues(tensor);
    let scale = eig.iter().fold(0.0f64, |a, b| a.max(b.abs())).max(1e-300);
    let mut inertial = inertial.clone();
    if eig[0] < -1e-12 * scale {
        // iCub writes `ixz="1.35525e-20"` and zeros for a 0.27 kg link: below the
        // inertia of its mass at 1 µm, that is rounding noise of a point mass.
        if scale > inertial.mass.value * NOISE_RADIUS * NOISE_RADIUS {
            return Err(ImportError::NotPositiveSemiDefinite {
                link: link.name.clone(),
                moments: eig,
            });
        }
        inertial.inertia = urdf_rs::Inertia::default();
        out.noise_zeroed.push(l);
    } else if eig[0] + eig[1] < eig[2] * (1.0 - 1e-9) {
        out.triangle_violated.push(l);
    }
    Ok(mass_props(&inertial, frame))
}
