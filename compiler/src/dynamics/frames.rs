//! Base-frame poses and geometric Jacobians of every link frame, then of the named frames.

use super::algebra::{self, M3, V3};
use super::bodies::{pose, Body};
use super::root::{Root, BASE_NV};
use super::Frame;
use crate::expr::{Graph, Id};
use crate::model::Model;

/// World poses of the motion frames, then of the link frames, and the geometric Jacobians;
/// then the named frames (`model.frames`), each its link frame times its fixed origin.
pub(super) fn frames(
    model: &Model,
    g: &mut Graph,
    bs: &[Body],
    afters: &[(M3, V3)],
    order: &[usize],
    params: &[Id],
) -> Vec<Frame> {
    let n = bs.len();
    let ident = algebra::identity(g);
    let zero = algebra::zero3(g);
    let mut rw: Vec<M3> = vec![ident; n];
    let mut pw: Vec<V3> = vec![zero; n];
    for &i in order {
        let b = &bs[i];
        let rel = algebra::transpose(&b.e);
        let (rp, pp) = match b.parent {
            Some(p) => (rw[p], pw[p]),
            None => (ident, zero),
        };
        rw[i] = algebra::mul_m(g, &rp, &rel);
        let d = algebra::mul_v(g, &rp, b.r);
        pw[i] = algebra::add(g, pp, d);
    }
    // Joint axes in base coordinates.
    let axes: Vec<V3> = (0..n).map(|i| algebra::mul_v(g, &rw[i], bs[i].u)).collect();
    // Jacobian of a point at `pos` on the link of joint `i` (`None`: the base, all zero).
    let jacobian = |g: &mut Graph, pos: V3, i: Option<usize>| {
        let z = g.zero();
        let mut jac = vec![vec![z; n]; 6];
        let mut j = i;
        while let Some(k) = j {
            let a = axes[k];
            let (lin, ang) = if bs[k].revolute {
                let lever = algebra::sub(g, pos, pw[k]);
                (algebra::cross(g, a, lever), a)
            } else {
                (a, zero)
            };
            for r in 0..3 {
                jac[r][k] = lin[r];
                jac[3 + r][k] = ang[r];
            }
            j = bs[k].parent;
        }
        jac
    };
    let mut out = Vec::with_capacity(n + model.frames.len());
    for i in 0..n {
        let (ra, pa) = &afters[i];
        let rot = algebra::mul_m(g, &rw[i], ra);
        let off = algebra::mul_v(g, &rw[i], *pa);
        let pos = algebra::add(g, pw[i], off);
        let jac = jacobian(g, pos, Some(i));
        let j = &model.joints[i];
        out.push(Frame {
            name: j
                .link
                .as_ref()
                .map_or_else(|| j.name.clone(), |l| l.name.clone()),
            rotation: rot,
            position: pos,
            jacobian: jac,
        });
    }
    for f in &model.frames {
        let (ro, po) = pose(g, &f.origin, params);
        let (rl, pl) = match f.joint {
            Some(i) => (out[i].rotation, out[i].position),
            None => (ident, zero),
        };
        let rotation = algebra::mul_m(g, &rl, &ro);
        let off = algebra::mul_v(g, &rl, po);
        let position = algebra::add(g, pl, off);
        let jacobian = jacobian(g, position, f.joint);
        out.push(Frame {
            name: f.name.clone(),
            rotation,
            position,
            jacobian,
        });
    }
    out
}

/// The frames of a floating base in the world (plan 1.4): `frames` relative to the root (as
/// [`frames`] gives them) composed with the base pose `(R_b, p_b)`, and their Jacobians over
/// `v = [v_b | ω_b | q̇]`, rows world-aligned (Pinocchio's `LOCAL_WORLD_ALIGNED`): base
/// columns linear `[R_b, −R_b [p_rel]×]`, angular `[0, R_b]`, joint columns `R_b J_rel`.
pub(super) fn in_world(g: &mut Graph, frames: Vec<Frame>, root: &Root) -> Vec<Frame> {
    let rb = root.rot;
    frames
        .into_iter()
        .map(|f| {
            let rotation = algebra::mul_m(g, &rb, &f.rotation);
            let moved = algebra::mul_v(g, &rb, f.position);
            let position = algebra::add(g, root.pos, moved);
            let n = f.jacobian[0].len();
            let z = g.zero();
            let mut jac = vec![vec![z; BASE_NV + n]; 6];
            let p = f.position;
            for k in 0..3 {
                // Column k of R_b and of −R_b [p]× = R_b (e_k × p).
                for r in 0..3 {
                    jac[r][k] = rb[r][k];
                    jac[3 + r][3 + k] = rb[r][k];
                }
                let mut ek = [z; 3];
                ek[k] = g.one();
                let ekp = algebra::cross(g, ek, p);
                let col = algebra::mul_v(g, &rb, ekp);
                for r in 0..3 {
                    jac[r][3 + k] = col[r];
                }
            }
            for c in 0..n {
                let lin = [0, 1, 2].map(|r| f.jacobian[r][c]);
                let ang = [3, 4, 5].map(|r| f.jacobian[r][c]);
                let lin = algebra::mul_v(g, &rb, lin);
                let ang = algebra::mul_v(g, &rb, ang);
                for r in 0..3 {
                    jac[r][BASE_NV + c] = lin[r];
                    jac[3 + r][BASE_NV + c] = ang[r];
                }
            }
            Frame {
                name: f.name,
                rotation,
                position,
                jacobian: jac,
            }
        })
        .collect()
}
