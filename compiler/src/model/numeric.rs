//! The model with every expression evaluated: input for numeric oracles and importers.
//!
//! This is data only. Test oracles compute kinematics and dynamics from it with algorithms of
//! their own, independent of the symbolic stages.

use super::{Elem, JointKind, Model};

/// A rigid transform: `rotation` (row-major; its columns are the child axes in parent
/// coordinates) and `translation` (child origin in parent coordinates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub rotation: [[f64; 3]; 3],
    pub translation: [f64; 3],
}

impl Pose {
    /// The identity.
    pub const IDENTITY: Pose = Pose {
        rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        translation: [0.0; 3],
    };

    /// `self · other`.
    pub fn then(&self, other: &Pose) -> Pose {
        let (r, p) = (&self.rotation, &self.translation);
        let mut rot = [[0.0; 3]; 3];
        let mut tr = *p;
        for i in 0..3 {
            for j in 0..3 {
                rot[i][j] = (0..3).map(|k| r[i][k] * other.rotation[k][j]).sum();
            }
            tr[i] += (0..3).map(|k| r[i][k] * other.translation[k]).sum::<f64>();
        }
        Pose {
            rotation: rot,
            translation: tr,
        }
    }

    fn rot(axis: usize, angle: f64) -> Pose {
        let (s, c) = angle.sin_cos();
        let mut r = [[0.0; 3]; 3];
        let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
        r[axis][axis] = 1.0;
        r[i][i] = c;
        r[j][j] = c;
        r[i][j] = -s;
        r[j][i] = s;
        Pose {
            rotation: r,
            translation: [0.0; 3],
        }
    }
}

/// Mass properties: inertia about the centre of mass in link axes.
#[derive(Clone, Debug, PartialEq)]
pub struct NumericLink {
    pub name: String,
    pub mass: f64,
    pub com: [f64; 3],
    pub inertia: [[f64; 3]; 3],
}

/// One joint. The link frame in the parent link frame is
/// `before · motion(axis, q + offset) · after`, where `motion` rotates about (revolute) or
/// translates along (prismatic) the unit `axis` given in the joint frame.
#[derive(Clone, Debug, PartialEq)]
pub struct NumericJoint {
    pub name: String,
    pub kind: JointKind,
    pub parent: Option<usize>,
    pub before: Pose,
    pub axis: [f64; 3],
    pub offset: f64,
    pub after: Pose,
    /// A massless body when the joint carries no link.
    pub link: NumericLink,
    pub viscous: f64,
    pub coulomb: f64,
    /// `Some((k, a, b))`: a mimic joint, `q = a·q_k + b` with `k` an independent joint.
    pub mimic: Option<(usize, f64, f64)>,
}

/// A model with numbers in place of expressions.
#[derive(Clone, Debug, PartialEq)]
pub struct NumericModel {
    pub name: String,
    pub gravity: [f64; 3],
    /// In generalized-coordinate order (mimic joints included: they are no coordinates).
    pub joints: Vec<NumericJoint>,
    /// Named frames, as [`super::Model::frames`].
    pub frames: Vec<NumericFrame>,
    /// The root body of a floating base, as [`super::Model::floating`] (`None`: fixed base).
    pub floating: Option<NumericLink>,
}

/// A named frame: fixed to the link of `joint` (`None`: the base) at `origin` in its frame.
#[derive(Clone, Debug, PartialEq)]
pub struct NumericFrame {
    pub name: String,
    pub joint: Option<usize>,
    pub origin: Pose,
}

fn pose_of(elems: &[Elem], p: &[f64]) -> Pose {
    elems.iter().fold(Pose::IDENTITY, |acc, e| {
        let t = match e {
            Elem::Trans(v) => Pose {
                rotation: Pose::IDENTITY.rotation,
                translation: [v[0].eval(p), v[1].eval(p), v[2].eval(p)],
            },
            Elem::RotX(a) => Pose::rot(0, a.eval(p)),
            Elem::RotY(a) => Pose::rot(1, a.eval(p)),
            Elem::RotZ(a) => Pose::rot(2, a.eval(p)),
        };
        acc.then(&t)
    })
}

impl Model {
    /// Evaluates the model at the given parameter values (`None`: the defaults).
    pub fn numeric(&self, params: Option<&[f64]>) -> NumericModel {
        let defaults = self.defaults();
        let p = params.unwrap_or(&defaults);
        let joints = self
            .joints
            .iter()
            .map(|j| {
                let link = match &j.link {
                    Some(l) => {
                        let i: Vec<f64> = l.inertia.iter().map(|e| e.eval(p)).collect();
                        NumericLink {
                            name: l.name.clone(),
                            mass: l.mass.eval(p),
                            com: [l.com[0].eval(p), l.com[1].eval(p), l.com[2].eval(p)],
                            inertia: [[i[0], i[3], i[4]], [i[3], i[1], i[5]], [i[4], i[5], i[2]]],
                        }
                    }
                    None => NumericLink {
                        name: String::new(),
                        mass: 0.0,
                        com: [0.0; 3],
                        inertia: [[0.0; 3]; 3],
                    },
                };
                NumericJoint {
                    name: j.name.clone(),
                    kind: j.kind,
                    parent: j.parent,
                    before: pose_of(&j.before, p),
                    axis: [j.axis[0].eval(p), j.axis[1].eval(p), j.axis[2].eval(p)],
                    offset: j.offset.eval(p),
                    after: pose_of(&j.after, p),
                    link,
                    viscous: j.viscous.eval(p),
                    coulomb: j.coulomb.eval(p),
                    mimic: (j.mimic.as_ref())
                        .map(|m| (m.joint, m.multiplier.eval(p), m.offset.eval(p))),
                }
            })
            .collect();
        NumericModel {
            name: self.name.clone(),
            gravity: [
                self.gravity[0].eval(p),
                self.gravity[1].eval(p),
                self.gravity[2].eval(p),
            ],
            joints,
            frames: (self.frames.iter())
                .map(|f| NumericFrame {
                    name: f.name.clone(),
                    joint: f.joint,
                    origin: pose_of(&f.origin, p),
                })
                .collect(),
            floating: self.floating.as_ref().map(|l| numeric_link(l, p)),
        }
    }
}

/// A link's mass properties at parameter values `p`.
fn numeric_link(l: &super::Link, p: &[f64]) -> NumericLink {
    let i: Vec<f64> = l.inertia.iter().map(|e| e.eval(p)).collect();
    NumericLink {
        name: l.name.clone(),
        mass: l.mass.eval(p),
        com: [l.com[0].eval(p), l.com[1].eval(p), l.com[2].eval(p)],
        inertia: [[i[0], i[3], i[4]], [i[3], i[1], i[5]], [i[4], i[5], i[2]]],
    }
}
