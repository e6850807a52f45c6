//! The rigid bodies of a joint tree in their joint's motion frames, from the model's placements.

use super::algebra::{self, Sym3, M3, V3};
use crate::expr::{Graph, Id};
use crate::model::{Elem, Expr, JointKind, Link, Model};

/// A rigid body in its motion frame, with the transform from its parent's motion frame.
pub(super) struct Body {
    pub(super) parent: Option<usize>,
    pub(super) revolute: bool,
    /// Joint axis (unit) in the body frame.
    pub(super) u: V3,
    /// Rotation parent → body coordinates (`v_body = E v_parent`).
    pub(super) e: M3,
    /// Body origin in parent coordinates.
    pub(super) r: V3,
    /// The joint's fixed transform (the motion frame at `q = −offset`): rotation parent → body
    /// and origin in parent coordinates, parameter-only. [`super::grouping`] moves the parts of
    /// the inertia that the joint's motion leaves invariant through it.
    pub(super) e_fixed: M3,
    pub(super) r_fixed: V3,
    /// The joint's own rotation `E_q` when `e = E_q·e_fixed` is applied as its two factors
    /// (revolute joints): a fixed rotation that is close to but not exactly a quarter turn
    /// (URDF `rpy: 1.5708`) then costs its own nonzero entries once per vector, instead of
    /// filling every entry of `e` with a product of a trigonometric and a constant factor.
    pub(super) e_motion: Option<M3>,
    pub(super) mass: Id,
    /// First moment `m·c` in body coordinates.
    pub(super) h: V3,
    /// Rotational inertia about the body origin.
    pub(super) ibar: Sym3,
}

impl Body {
    /// `E v`: parent → body coordinates.
    pub(super) fn down(&self, g: &mut Graph, v: V3) -> V3 {
        match &self.e_motion {
            Some(m) => {
                let f = algebra::mul_v(g, &self.e_fixed, v);
                algebra::mul_v(g, m, f)
            }
            None => algebra::mul_v(g, &self.e, v),
        }
    }

    /// `Eᵀ v`: body → parent coordinates.
    pub(super) fn up(&self, g: &mut Graph, v: V3) -> V3 {
        match &self.e_motion {
            Some(m) => {
                let f = algebra::mul_tv(g, m, v);
                algebra::mul_tv(g, &self.e_fixed, f)
            }
            None => algebra::mul_tv(g, &self.e, v),
        }
    }

    /// `Eᵀ S E` for a symmetric `S` in body coordinates: the same matrix in parent coordinates.
    pub(super) fn sym_up(&self, g: &mut Graph, s: &Sym3) -> Sym3 {
        match &self.e_motion {
            Some(m) => {
                let joint = algebra::rotate_sym(g, &algebra::transpose(m), s);
                algebra::rotate_sym(g, &algebra::transpose(&self.e_fixed), &joint)
            }
            None => algebra::rotate_sym(g, &algebra::transpose(&self.e), s),
        }
    }
}

/// Symbol nodes for the inputs.
pub(super) struct Inputs {
    pub(super) params: Vec<Id>,
    pub(super) q: Vec<Id>,
    pub(super) qd: Vec<Id>,
    pub(super) qdd: Vec<Id>,
}

/// Pose `(R, p)` of a sequence of elementary transforms.
pub(super) fn pose(g: &mut Graph, elems: &[Elem], params: &[Id]) -> (M3, V3) {
    let mut r = algebra::identity(g);
    let mut p = algebra::zero3(g);
    for e in elems {
        match e {
            Elem::Trans(v) => {
                let v = [
                    v[0].to_dag(g, params),
                    v[1].to_dag(g, params),
                    v[2].to_dag(g, params),
                ];
                let d = algebra::mul_v(g, &r, v);
                p = algebra::add(g, p, d);
            }
            Elem::RotX(a) | Elem::RotY(a) | Elem::RotZ(a) => {
                let axis = match e {
                    Elem::RotX(_) => 0,
                    Elem::RotY(_) => 1,
                    _ => 2,
                };
                let a = a.to_dag(g, params);
                let rot = algebra::rot_axis(g, axis, a);
                r = algebra::mul_m(g, &r, &rot);
            }
        }
    }
    (r, p)
}

pub(super) fn expr3(g: &mut Graph, e: &[Expr; 3], params: &[Id]) -> V3 {
    [
        e[0].to_dag(g, params),
        e[1].to_dag(g, params),
        e[2].to_dag(g, params),
    ]
}

/// Mass, first moment `m·c` and rotational inertia about the origin of a link whose frame is
/// `(ra, pa)` in the body's frame.
pub(super) fn link_inertia(
    g: &mut Graph,
    l: &Link,
    ra: &M3,
    pa: V3,
    params: &[Id],
) -> (Id, V3, Sym3) {
    let m = l.mass.to_dag(g, params);
    let c_link = expr3(g, &l.com, params);
    let rc = algebra::mul_v(g, ra, c_link);
    let c = algebra::add(g, pa, rc);
    let ic: Sym3 = [0, 1, 2, 3, 4, 5].map(|k| l.inertia[k].to_dag(g, params));
    let ic = algebra::rotate_sym(g, ra, &ic);
    let h = algebra::scale(g, c, m);
    // Ī = I_c + m (|c|² 1 − c cᵀ)
    let cc = algebra::dot(g, &c, &c);
    let mut ibar = ic;
    for (k, (a, b)) in [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)]
        .into_iter()
        .enumerate()
    {
        let ab = g.mul(c[a], c[b]);
        let shift = if a == b { g.sub(cc, ab) } else { g.neg(ab) };
        let shift = g.mul(m, shift);
        ibar[k] = g.add(ic[k], shift);
    }
    (m, h, ibar)
}

/// Bodies in joint order, and each joint's `after` pose (link frame in the motion frame).
pub(super) fn bodies(model: &Model, g: &mut Graph, inp: &Inputs) -> (Vec<Body>, Vec<(M3, V3)>) {
    let params = &inp.params;
    // `after` of each joint: link frame in the motion frame.
    let afters: Vec<(M3, V3)> = model
        .joints
        .iter()
        .map(|j| pose(g, &j.after, params))
        .collect();
    let mut out = Vec::with_capacity(model.dof());
    for (i, j) in model.joints.iter().enumerate() {
        let u = expr3(g, &j.axis, params);
        // Fixed part: parent motion frame → this joint frame (before motion).
        let (mut rf, mut pf) = pose(g, &j.before, params);
        if let Some(p) = j.parent {
            let (ra, pa) = &afters[p];
            let rotated = algebra::mul_v(g, ra, pf);
            pf = algebra::add(g, *pa, rotated);
            rf = algebra::mul_m(g, ra, &rf);
        }
        let offset = j.offset.to_dag(g, params);
        let var = g.add(inp.q[i], offset);
        let (rot, pos, e_motion) = match j.kind {
            JointKind::Revolute => {
                let rm = algebra::rot_unit(g, u, var);
                // A signed permutation (a DH twist of 0 or ±π/2) is free either way; factored,
                // it measured ±6 operations of noise on the bundled models.
                let dense = rf.iter().flatten().filter(|&&x| !g.is_zero(x)).count() > 3;
                let motion = dense.then(|| algebra::transpose(&rm));
                (algebra::mul_m(g, &rf, &rm), pf, motion)
            }
            JointKind::Prismatic => {
                let d = algebra::scale(g, u, var);
                let moved = algebra::mul_v(g, &rf, d);
                (rf, algebra::add(g, pf, moved), None)
            }
        };
        // Inertia of the link, moved into the motion frame.
        let (ra, pa) = &afters[i];
        let (mass, h, ibar) = match &j.link {
            None => {
                let z = g.zero();
                (z, [z; 3], [z; 6])
            }
            Some(l) => link_inertia(g, l, ra, *pa, params),
        };
        out.push(Body {
            parent: j.parent,
            revolute: j.kind == JointKind::Revolute,
            u,
            e: algebra::transpose(&rot),
            r: pos,
            e_fixed: algebra::transpose(&rf),
            r_fixed: pf,
            e_motion,
            mass,
            h,
            ibar,
        });
    }
    (out, afters)
}
