//! Base-frame poses and geometric Jacobians of every link frame, then of the named frames.

use super::algebra::{self, M3, V3};
use super::bodies::{pose, Body};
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
