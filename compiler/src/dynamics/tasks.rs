//! Task maps `x(q)` and their Jacobians by exact differentiation.
//!
//! An `orientation` task's three orientation rows are not differentiated: their value is the
//! rotation vector of the link frame's rotation (computed by the runtime from the 9 entries),
//! their Jacobian rows the frame's geometric angular-velocity rows, and only those rows are
//! differentiated for `J̇` — 3 rows of joint axes instead of the 9 rotation entries' (or three
//! `atan2`s') second derivatives.
//!
//! On a floating base (`base`: `R_b`) `x` is differentiated in the `n_q` configuration entries
//! and mapped onto the velocity, `J_v = ∂x/∂q · G(q)`, and `J̇ v` is the rate along
//! `q̇ = G(q) v` (plan 1.4); orientation rows are the frames' world angular rows.

use super::algebra;
use super::algebra::M3;
use super::bodies::{expr3, Inputs};
use super::partials::{configuration_rate, gradient, rate, velocity_gradient};
use super::root::BASE_NV;
use super::{Frame, TaskQuantities};
use crate::expr::{Differentiator, Graph, Id};
use crate::model::Model;

/// Task values and their Jacobians, by exact differentiation in the coordinates `inp`; the joint
/// variables a coordinate expression names are `joint_q` (a mimic joint's is an expression of
/// its coordinate). `base` is `R_b` of a floating base (`inp.qd` then are the joints' part of `v`).
pub(super) fn tasks(
    model: &Model,
    g: &mut Graph,
    inp: &Inputs,
    joint_q: &[Id],
    frames: &[Frame],
    dm: &mut Differentiator,
    base: Option<&M3>,
) -> Vec<TaskQuantities> {
    let n = model.dof();
    // The velocity `v` and the configuration rate `q̇` the Jacobians' rates are taken along.
    let (v, qdot) = match base {
        Some(rot) => {
            let mut v: Vec<Id> = (0..BASE_NV)
                .map(|k| g.sym(crate::expr::Sym::Qd(k as u32)))
                .collect();
            v.extend_from_slice(&inp.qd);
            let qdot = configuration_rate(g, rot, &v);
            (v, qdot)
        }
        None => (inp.qd.clone(), inp.qd.clone()),
    };
    let mut out = Vec::new();
    for t in &model.tasks {
        let f = &frames[t.frame];
        let point = expr3(g, &t.point, &inp.params);
        let r = f.rotation;
        let rp = algebra::mul_v(g, &r, point);
        let p = algebra::add(g, f.position, rp);
        // Roll–pitch–yaw of R = Rz(yaw) Ry(pitch) Rx(roll).
        let yaw = g.atan2(r[1][0], r[0][0]);
        let c2 = {
            let a = g.powi(r[0][0], 2);
            let b = g.powi(r[1][0], 2);
            let s = g.add(a, b);
            g.call(crate::expr::Func::Sqrt, s)
        };
        let mr31 = g.neg(r[2][0]);
        let pitch = g.atan2(mr31, c2);
        let roll = g.atan2(r[2][1], r[2][2]);
        let mut vars = vec![p[0], p[1], p[2]];
        for row in &r {
            vars.extend_from_slice(row);
        }
        vars.extend([roll, pitch, yaw]);
        vars.extend(joint_q.iter().copied());
        let value: Vec<Id> = t
            .coordinates
            .iter()
            .map(|c| c.to_dag_with(g, &inp.params, &vars))
            .collect();
        let mut jacobian: Vec<Vec<Id>> = value
            .iter()
            .map(|&x| match base {
                Some(rot) => velocity_gradient(g, dm, x, rot, v.len()),
                None => gradient(g, dm, x, n),
            })
            .collect();
        if let Some(k) = t.orientation {
            jacobian.splice(k..k, f.jacobian[3..6].iter().cloned());
        }
        let jacobian_dot: Vec<Vec<Id>> = jacobian
            .iter()
            .map(|row| row.iter().map(|&jij| rate(g, dm, jij, &qdot)).collect())
            .collect();
        let jacobian_dot_qd = jacobian_dot
            .iter()
            .map(|row| algebra::dot(g, row, &v))
            .collect();
        out.push(TaskQuantities {
            name: t.name.clone(),
            value,
            orientation: t.orientation.map(|k| (k, r)),
            jacobian,
            jacobian_dot,
            jacobian_dot_qd,
        });
    }
    out
}
