//! Stage 3: symbolic dynamics on the shared expression DAG.
//!
//! The recursive algorithms run on symbolic values (as SYMORO's customised Newton–Euler does),
//! so every intermediate is a shared node and nothing is ever multiplied out:
//! - spatial recursive Newton–Euler (Featherstone) for `τ`, `C q̇` and `G`;
//! - the composite-rigid-body algorithm for `M`;
//! - Christoffel symbols from memoised partial derivatives `∂M/∂q_k` for `C` and `Ṁ`;
//! - energies from the same body velocities.
//!
//! Each body is expressed in its joint's *motion frame* (the joint frame after the joint's own
//! motion), where the motion subspace is the constant axis `u`: for DH joints `u = z`, so `S`
//! selects one component and the projections cost nothing. The link's inertia is moved into
//! that frame once, from parameters only.

mod algebra;
mod pose_body;

use crate::expr::{Differentiator, Graph, Id, Sym};
use crate::model::{Elem, Expr, JointKind, Mechanism, Model};
use algebra::{Sym3, M3, V3};
use pose_body::PoseKinematics;

/// What to derive symbolically and how.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// Replace parameters by their default values (constant folding then removes them).
    pub bake_parameters: bool,
}

/// The symbolic quantities of one mechanism, all nodes of one graph.
#[derive(Clone, Debug)]
pub struct Quantities {
    pub dof: usize,
    /// `M(q)`, full (symmetric entries share one node).
    pub mass_matrix: Vec<Vec<Id>>,
    /// `Ṁ(q, q̇)`.
    pub mass_matrix_dot: Vec<Vec<Id>>,
    /// Christoffel-form `C(q, q̇)`.
    pub coriolis_matrix: Vec<Vec<Id>>,
    /// `C(q, q̇) q̇` by Newton–Euler.
    pub coriolis_vector: Vec<Id>,
    pub gravity: Vec<Id>,
    pub friction: Vec<Id>,
    pub inverse_dynamics: Vec<Id>,
    pub kinetic_energy: Id,
    pub potential_energy: Id,
    /// World pose and geometric Jacobian of every link frame, in joint order.
    pub frames: Vec<Frame>,
    /// Task maps, in model order.
    pub tasks: Vec<TaskQuantities>,
    /// Holonomic constraints of a closed-chain mechanism.
    pub constraints: Option<ConstraintQuantities>,
}

/// One step of a closed-form dependent solution: constraint `A sin p + B cos p + C = 0` (or
/// `a p + C = 0`) in the single coordinate `p` still unknown, its other terms known.
#[derive(Clone, Debug)]
pub struct ClosedFormStage {
    pub coordinate: usize,
    /// The two solutions `δ ± acos(−C/R)` (`δ = atan2(A, B)`, `R = √(A² + B²)`), or the linear
    /// solution twice.
    pub candidates: [Id; 2],
    /// Must lie in [−1, 1] for a real solution (0 for a linear stage).
    pub ratio: Id,
    /// Must be non-zero (`R`, or the linear coefficient).
    pub scale: Id,
}

/// `Φ(Q)`, `Φ_Q = ∂Φ/∂Q` and the acceleration bias `Φ̇_Q Q̇` of a closed-chain mechanism.
#[derive(Clone, Debug)]
pub struct ConstraintQuantities {
    pub phi: Vec<Id>,
    /// m×n, row-major.
    pub jacobian: Vec<Vec<Id>>,
    pub bias: Vec<Id>,
    pub independent: Vec<usize>,
    /// `L(q) = ∂Q/∂q` (n×d, rows of the dependent coordinates `−Φ_p⁻¹Φ_q`, of the independent
    /// ones unit rows) and `L̇ = Σ_k ∂L/∂Q_k Q̇_k`.
    pub reduced_map: Vec<Vec<Id>>,
    pub reduced_map_dot: Vec<Vec<Id>>,
    /// `det Φ_p` and the product of the row norms of `Φ_Q`: the map is singular (a dead point)
    /// where `|det Φ_p|` is negligible against that scale.
    pub det: Id,
    pub det_scale: Id,
    /// Named outputs: (name, value, rate).
    pub outputs: Vec<(String, Id, Id)>,
    /// Generalized applied forces `Q_A(Q, Q̇) = Σ J_Pᵀ F + J_ωᵀ τ`.
    pub applied: Vec<Id>,
    /// A closed-form solution of the dependent coordinates, one at a time, if the compiler
    /// found one (empty otherwise).
    pub closed_form: Vec<ClosedFormStage>,
    pub actuated: Vec<usize>,
    /// The reduced model in the independent coordinates: `A = LᵀML` (d×d), `N1 = ML̇ + CL`
    /// (n×d) and `LᵀG` (d).
    pub reduced_inertia: Vec<Vec<Id>>,
    pub n1: Vec<Vec<Id>>,
    pub reduced_gravity: Vec<Id>,
}

/// A link frame in base coordinates.
#[derive(Clone, Debug)]
pub struct Frame {
    /// The link's name (or the joint's, for a joint without a link).
    pub name: String,
    /// Columns are the frame's axes in base coordinates.
    pub rotation: [[Id; 3]; 3],
    pub position: [Id; 3],
    /// Geometric Jacobian, 6×n row-major: rows 0–2 the origin's linear velocity, rows 3–5 the
    /// angular velocity, both in base coordinates.
    pub jacobian: Vec<Vec<Id>>,
}

/// `x(q)`, `J = ∂x/∂q`, `J̇` and `J̇ q̇` of one task.
#[derive(Clone, Debug)]
pub struct TaskQuantities {
    pub name: String,
    pub value: Vec<Id>,
    pub jacobian: Vec<Vec<Id>>,
    pub jacobian_dot: Vec<Vec<Id>>,
    pub jacobian_dot_qd: Vec<Id>,
}

/// A rigid body in its motion frame, with the transform from its parent's motion frame.
struct Body {
    parent: Option<usize>,
    revolute: bool,
    /// Joint axis (unit) in the body frame.
    u: V3,
    /// Rotation parent → body coordinates (`v_body = E v_parent`).
    e: M3,
    /// Body origin in parent coordinates.
    r: V3,
    mass: Id,
    /// First moment `m·c` in body coordinates.
    h: V3,
    /// Rotational inertia about the body origin.
    ibar: Sym3,
}

/// Symbol nodes for the inputs.
struct Inputs {
    params: Vec<Id>,
    q: Vec<Id>,
    qd: Vec<Id>,
    qdd: Vec<Id>,
}

/// Pose `(R, p)` of a sequence of elementary transforms.
fn pose(g: &mut Graph, elems: &[Elem], params: &[Id]) -> (M3, V3) {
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

fn expr3(g: &mut Graph, e: &[Expr; 3], params: &[Id]) -> V3 {
    [
        e[0].to_dag(g, params),
        e[1].to_dag(g, params),
        e[2].to_dag(g, params),
    ]
}

/// Bodies in joint order, and each joint's `after` pose (link frame in the motion frame).
fn bodies(model: &Model, g: &mut Graph, inp: &Inputs) -> (Vec<Body>, Vec<(M3, V3)>) {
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
        let (rot, pos) = match j.kind {
            JointKind::Revolute => {
                let rm = algebra::rot_unit(g, u, var);
                (algebra::mul_m(g, &rf, &rm), pf)
            }
            JointKind::Prismatic => {
                let d = algebra::scale(g, u, var);
                let moved = algebra::mul_v(g, &rf, d);
                (rf, algebra::add(g, pf, moved))
            }
        };
        // Inertia of the link, moved into the motion frame.
        let (ra, pa) = &afters[i];
        let (mass, h, ibar) = match &j.link {
            None => {
                let z = g.zero();
                (z, [z; 3], [z; 6])
            }
            Some(l) => {
                let m = l.mass.to_dag(g, params);
                let c_link = expr3(g, &l.com, params);
                let rc = algebra::mul_v(g, ra, c_link);
                let c = algebra::add(g, *pa, rc);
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
        };
        out.push(Body {
            parent: j.parent,
            revolute: j.kind == JointKind::Revolute,
            u,
            e: algebra::transpose(&rot),
            r: pos,
            mass,
            h,
            ibar,
        });
    }
    (out, afters)
}

/// World poses of the motion frames, then of the link frames, and the geometric Jacobians.
fn frames(
    model: &Model,
    g: &mut Graph,
    bs: &[Body],
    afters: &[(M3, V3)],
    order: &[usize],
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
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let (ra, pa) = &afters[i];
        let rot = algebra::mul_m(g, &rw[i], ra);
        let off = algebra::mul_v(g, &rw[i], *pa);
        let pos = algebra::add(g, pw[i], off);
        let z = g.zero();
        let mut jac = vec![vec![z; n]; 6];
        let mut j = Some(i);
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
    out
}

/// Task values and their Jacobians, by exact differentiation.
fn tasks(
    model: &Model,
    g: &mut Graph,
    inp: &Inputs,
    frames: &[Frame],
    dm: &mut Differentiator,
) -> Vec<TaskQuantities> {
    let n = model.dof();
    let mut out = Vec::new();
    for t in &model.tasks {
        let f = &frames[t.joint];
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
        vars.extend(inp.q.iter().copied());
        let value: Vec<Id> = t
            .coordinates
            .iter()
            .map(|c| c.to_dag_with(g, &inp.params, &vars))
            .collect();
        let jacobian: Vec<Vec<Id>> = value.iter().map(|&x| gradient(g, dm, x, n)).collect();
        let jacobian_dot: Vec<Vec<Id>> = jacobian
            .iter()
            .map(|row| row.iter().map(|&jij| rate(g, dm, jij, &inp.qd)).collect())
            .collect();
        let jacobian_dot_qd = jacobian_dot
            .iter()
            .map(|row| algebra::dot(g, row, &inp.qd))
            .collect();
        out.push(TaskQuantities {
            name: t.name.clone(),
            value,
            jacobian,
            jacobian_dot,
            jacobian_dot_qd,
        });
    }
    out
}

/// The coordinate `q_k` as a differentiation variable.
fn q_sym(k: usize) -> Sym {
    Sym::Q(u32::try_from(k).expect("internal compiler error: too many coordinates"))
}

/// `∂x/∂q`, one entry per coordinate.
fn gradient(g: &mut Graph, dm: &mut Differentiator, x: Id, n: usize) -> Vec<Id> {
    (0..n).map(|k| dm.diff(g, x, q_sym(k))).collect()
}

/// `ẋ = Σ_k ∂x/∂q_k q̇_k`, the rate of `x(q)` along the motion.
fn rate(g: &mut Graph, dm: &mut Differentiator, x: Id, qd: &[Id]) -> Id {
    let terms: Vec<(Id, f64)> = qd
        .iter()
        .enumerate()
        .map(|(k, &v)| {
            let d = dm.diff(g, x, q_sym(k));
            (g.mul(d, v), 1.0)
        })
        .collect();
    g.sum_terms(0.0, terms)
}

/// A spatial vector `[angular; linear]`.
type Spatial = (V3, V3);

/// `I·v` for a body's spatial inertia: `[Ī ω + h × v; m v − h × ω]`.
fn inertia_mul(g: &mut Graph, m: Id, h: V3, ibar: &Sym3, v: Spatial) -> Spatial {
    let (w, lin) = v;
    let iw = algebra::sym_mul_v(g, ibar, w);
    let hv = algebra::cross(g, h, lin);
    let n = algebra::add(g, iw, hv);
    let mv = algebra::scale(g, lin, m);
    let hw = algebra::cross(g, h, w);
    (n, algebra::sub(g, mv, hw))
}

/// Motion transform parent → body: `[E ω; E (v − r × ω)]`.
fn xform_motion(g: &mut Graph, b: &Body, v: Spatial) -> Spatial {
    let w = algebra::mul_v(g, &b.e, v.0);
    let rw = algebra::cross(g, b.r, v.0);
    let d = algebra::sub(g, v.1, rw);
    (w, algebra::mul_v(g, &b.e, d))
}

/// Force transform body → parent (`Xᵀ f`): `[Eᵀ n + r × Eᵀ f; Eᵀ f]`.
fn xform_force_up(g: &mut Graph, b: &Body, f: Spatial) -> Spatial {
    let fl = algebra::mul_tv(g, &b.e, f.1);
    let nl = algebra::mul_tv(g, &b.e, f.0);
    let rf = algebra::cross(g, b.r, fl);
    (algebra::add(g, nl, rf), fl)
}

/// Motion subspace times a scalar.
fn s_times(g: &mut Graph, b: &Body, x: Id) -> Spatial {
    let z = algebra::zero3(g);
    let ux = algebra::scale(g, b.u, x);
    if b.revolute {
        (ux, z)
    } else {
        (z, ux)
    }
}

/// `Sᵀ f`.
fn s_dot(g: &mut Graph, b: &Body, f: Spatial) -> Id {
    algebra::dot(g, &b.u, if b.revolute { &f.0 } else { &f.1 })
}

/// Recursive Newton–Euler; returns the joint forces and the body velocities.
fn rnea(
    g: &mut Graph,
    bs: &[Body],
    order: &[usize],
    qd: &[Id],
    qdd: &[Id],
    gravity: Option<V3>,
) -> (Vec<Id>, Vec<Spatial>) {
    let n = bs.len();
    let z3 = algebra::zero3(g);
    let base_acc = match gravity {
        // A fictitious base acceleration −g accounts for gravity (Featherstone).
        Some(gv) => (z3, [g.neg(gv[0]), g.neg(gv[1]), g.neg(gv[2])]),
        None => (z3, z3),
    };
    let mut v: Vec<Spatial> = vec![(z3, z3); n];
    let mut a: Vec<Spatial> = vec![(z3, z3); n];
    let mut f: Vec<Spatial> = vec![(z3, z3); n];
    for &i in order {
        let b = &bs[i];
        let (vp, ap) = match b.parent {
            Some(p) => (v[p], a[p]),
            None => ((z3, z3), base_acc),
        };
        let vj = s_times(g, b, qd[i]);
        let xv = xform_motion(g, b, vp);
        let vi = (algebra::add(g, xv.0, vj.0), algebra::add(g, xv.1, vj.1));
        let xa = xform_motion(g, b, ap);
        let aj = s_times(g, b, qdd[i]);
        // v ×m vj = [ω × ωj; ω × vj + v × ωj]
        let c_ang = algebra::cross(g, vi.0, vj.0);
        let c1 = algebra::cross(g, vi.0, vj.1);
        let c2 = algebra::cross(g, vi.1, vj.0);
        let c_lin = algebra::add(g, c1, c2);
        let ang = algebra::add(g, xa.0, aj.0);
        let lin = algebra::add(g, xa.1, aj.1);
        let ai = (algebra::add(g, ang, c_ang), algebra::add(g, lin, c_lin));
        let ia = inertia_mul(g, b.mass, b.h, &b.ibar, ai);
        let iv = inertia_mul(g, b.mass, b.h, &b.ibar, vi);
        // v ×* (I v) = [ω × n + v × f; ω × f]
        let t1 = algebra::cross(g, vi.0, iv.0);
        let t2 = algebra::cross(g, vi.1, iv.1);
        let t3 = algebra::cross(g, vi.0, iv.1);
        let fa = algebra::add(g, t1, t2);
        let fi0 = algebra::add(g, ia.0, fa);
        let fi1 = algebra::add(g, ia.1, t3);
        v[i] = vi;
        a[i] = ai;
        f[i] = (fi0, fi1);
    }
    let mut tau = vec![g.zero(); n];
    for &i in order.iter().rev() {
        let b = &bs[i];
        tau[i] = s_dot(g, b, f[i]);
        if let Some(p) = b.parent {
            let up = xform_force_up(g, b, f[i]);
            f[p] = (algebra::add(g, f[p].0, up.0), algebra::add(g, f[p].1, up.1));
        }
    }
    (tau, v)
}

/// Composite inertia `Xᵀ I X` moved from a body to its parent's frame.
fn inertia_up(g: &mut Graph, b: &Body, m: Id, h: V3, ibar: &Sym3) -> (V3, Sym3) {
    let y = algebra::mul_tv(g, &b.e, h);
    let mr = algebra::scale(g, b.r, m);
    let h_up = algebra::add(g, mr, y);
    let et = algebra::transpose(&b.e);
    let rot = algebra::rotate_sym(g, &et, ibar);
    let r = b.r;
    let rr = algebra::dot(g, &r, &r);
    let ry = algebra::dot(g, &r, &y);
    let mut out = rot;
    for (k, (i, j)) in [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)]
        .into_iter()
        .enumerate()
    {
        // m(|r|² δ − r rᵀ) + 2(r·y) δ − r yᵀ − y rᵀ
        let rirj = g.mul(r[i], r[j]);
        let riyj = g.mul(r[i], y[j]);
        let yirj = g.mul(y[i], r[j]);
        let mut terms = vec![(rot[k], 1.0), (riyj, -1.0), (yirj, -1.0)];
        let mrr = if i == j { g.sub(rr, rirj) } else { g.neg(rirj) };
        terms.push((g.mul(m, mrr), 1.0));
        if i == j {
            terms.push((ry, 2.0));
        }
        out[k] = g.sum_terms(0.0, terms);
    }
    (h_up, out)
}

/// Composite-rigid-body algorithm: the lower triangle of `M`, mirrored.
fn crba(g: &mut Graph, bs: &[Body], order: &[usize]) -> Vec<Vec<Id>> {
    let n = bs.len();
    let mut mc: Vec<Id> = bs.iter().map(|b| b.mass).collect();
    let mut hc: Vec<V3> = bs.iter().map(|b| b.h).collect();
    let mut ic: Vec<Sym3> = bs.iter().map(|b| b.ibar).collect();
    for &i in order.iter().rev() {
        if let Some(p) = bs[i].parent {
            let (h_up, i_up) = inertia_up(g, &bs[i], mc[i], hc[i], &ic[i]);
            mc[p] = g.add(mc[p], mc[i]);
            hc[p] = algebra::add(g, hc[p], h_up);
            for k in 0..6 {
                ic[p][k] = g.add(ic[p][k], i_up[k]);
            }
        }
    }
    let z = g.zero();
    let mut m = vec![vec![z; n]; n];
    let one = g.one();
    for i in 0..n {
        let b = &bs[i];
        let s = s_times(g, b, one);
        let mut f = inertia_mul(g, mc[i], hc[i], &ic[i], s);
        m[i][i] = s_dot(g, b, f);
        let mut j = i;
        while let Some(p) = bs[j].parent {
            f = xform_force_up(g, &bs[j], f);
            j = p;
            let mij = s_dot(g, &bs[j], f);
            m[i][j] = mij;
            m[j][i] = mij;
        }
    }
    m
}

/// `Ṁ` and the Christoffel-form `C(q, q̇)` from `M`, through the memoised `∂M/∂q_k`.
fn christoffel(
    g: &mut Graph,
    mass_matrix: &[Vec<Id>],
    inp: &Inputs,
    dm: &mut Differentiator,
) -> (Vec<Vec<Id>>, Vec<Vec<Id>>) {
    let n = mass_matrix.len();
    // ∂M/∂q_k, shared between Ṁ and the Christoffel symbols.
    let mut dmdq = vec![vec![vec![g.zero(); n]; n]; n]; // [k][i][j]
    for (k, dk) in dmdq.iter_mut().enumerate() {
        for i in 0..n {
            for j in 0..=i {
                let d = dm.diff(g, mass_matrix[i][j], q_sym(k));
                dk[i][j] = d;
                dk[j][i] = d;
            }
        }
    }
    let mut mass_matrix_dot = vec![vec![g.zero(); n]; n];
    let mut coriolis_matrix = vec![vec![g.zero(); n]; n];
    for i in 0..n {
        for j in 0..n {
            let terms: Vec<(Id, f64)> = (0..n)
                .map(|k| (g.mul(dmdq[k][i][j], inp.qd[k]), 1.0))
                .collect();
            mass_matrix_dot[i][j] = g.sum_terms(0.0, terms);
            // C_ij = Σ_k ½ (∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i) q̇_k
            let mut terms = Vec::new();
            for k in 0..n {
                let gamma = g.sum_terms(
                    0.0,
                    [
                        (dmdq[k][i][j], 0.5),
                        (dmdq[j][i][k], 0.5),
                        (dmdq[i][j][k], -0.5),
                    ],
                );
                terms.push((g.mul(gamma, inp.qd[k]), 1.0));
            }
            coriolis_matrix[i][j] = g.sum_terms(0.0, terms);
        }
    }

    (mass_matrix_dot, coriolis_matrix)
}

/// Derives every quantity of [`Quantities`] for `model` into `g`.
pub fn derive(model: &Model, g: &mut Graph, opts: &Options) -> Quantities {
    let n = model.dof();
    let params: Vec<Id> = model
        .params
        .iter()
        .enumerate()
        .map(|(i, p)| {
            if opts.bake_parameters {
                g.num(p.default)
            } else {
                g.sym(Sym::Param(i as u32))
            }
        })
        .collect();
    let idx = |i: usize| u32::try_from(i).expect("internal compiler error: too many joints");
    let inp = Inputs {
        q: (0..n).map(|i| g.sym(Sym::Q(idx(i)))).collect(),
        qd: (0..n).map(|i| g.sym(Sym::Qd(idx(i)))).collect(),
        qdd: (0..n).map(|i| g.sym(Sym::Qdd(idx(i)))).collect(),
        params,
    };
    if let Some(mech) = model.mechanism.as_ref().filter(|_| model.joints.is_empty()) {
        return derive_mechanism(model, mech, g, &inp);
    }
    let (bs, afters) = bodies(model, g, &inp);
    let order = &model.order;
    let gravity = expr3(g, &model.gravity, &inp.params);
    let zeros = vec![g.zero(); n];

    let mass_matrix = crba(g, &bs, order);
    let (gravity_torque, _) = rnea(g, &bs, order, &zeros, &zeros, Some(gravity));
    let (coriolis_vector, velocities) = rnea(g, &bs, order, &inp.qd, &zeros, None);
    let (rigid, _) = rnea(g, &bs, order, &inp.qd, &inp.qdd, Some(gravity));

    let friction: Vec<Id> = model
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| {
            let fv = j.viscous.to_dag(g, &inp.params);
            let fc = j.coulomb.to_dag(g, &inp.params);
            let visc = g.mul(fv, inp.qd[i]);
            let sgn = g.call(crate::expr::Func::Sign, inp.qd[i]);
            let coul = g.mul(fc, sgn);
            g.add(visc, coul)
        })
        .collect();
    let inverse_dynamics: Vec<Id> = rigid
        .iter()
        .zip(&friction)
        .map(|(&t, &f)| g.add(t, f))
        .collect();

    let mut dm = Differentiator::new();
    let (mass_matrix_dot, coriolis_matrix) = christoffel(g, &mass_matrix, &inp, &mut dm);

    // T = ½ Σ vᵢᵀ Iᵢ vᵢ from the Newton–Euler velocities.
    let mut ke_terms = Vec::new();
    for (b, &v) in bs.iter().zip(&velocities) {
        let iv = inertia_mul(g, b.mass, b.h, &b.ibar, v);
        ke_terms.push((algebra::dot(g, &v.0, &iv.0), 0.5));
        ke_terms.push((algebra::dot(g, &v.1, &iv.1), 0.5));
    }
    let kinetic_energy = g.sum_terms(0.0, ke_terms);

    // V = −Σ (mᵢ gᵀ oᵢ + g_iᵀ hᵢ), with gᵀoᵢ accumulated along the tree in local coordinates.
    let mut g_local: Vec<V3> = vec![gravity; n];
    let mut height: Vec<Id> = vec![g.zero(); n];
    let mut pe_terms = Vec::new();
    for &i in order {
        let b = &bs[i];
        let (gp, hp) = match b.parent {
            Some(p) => (g_local[p], height[p]),
            None => (gravity, g.zero()),
        };
        let gr = algebra::dot(g, &gp, &b.r);
        height[i] = g.add(hp, gr);
        g_local[i] = algebra::mul_v(g, &b.e, gp);
        pe_terms.push((g.mul(b.mass, height[i]), -1.0));
        pe_terms.push((algebra::dot(g, &g_local[i], &b.h), -1.0));
    }
    let potential_energy = g.sum_terms(0.0, pe_terms);

    let frames = frames(model, g, &bs, &afters, order);
    let tasks = tasks(model, g, &inp, &frames, &mut dm);
    // A joint tree closed by loops: constraints from the link frames' kinematics.
    let constraints = model.mechanism.as_ref().map(|mech| {
        let placed: Vec<(M3, V3)> = frames.iter().map(|f| (f.rotation, f.position)).collect();
        let phi = constraint_rows(g, &inp, mech, &placed);
        let mut cq = constraint_quantities(g, &mut dm, &inp, mech, phi, &[]);
        reduced_dynamics(g, &mut cq, &mass_matrix, &coriolis_matrix, &gravity_torque);
        cq
    });

    Quantities {
        dof: n,
        mass_matrix,
        mass_matrix_dot,
        coriolis_matrix,
        coriolis_vector,
        gravity: gravity_torque,
        friction,
        inverse_dynamics,
        kinetic_energy,
        potential_energy,
        frames,
        tasks,
        constraints,
    }
}

/// A closed-chain mechanism from first principles: `T = Σ ½ (m |ṗ_c|² + ω_bᵀ I ω_b)`, so
/// `M = Σ (m J_cᵀ J_c + J_ωᵀ I J_ω)` with the Jacobians of each body's centre of mass and its
/// body-frame angular Jacobian; `V = −Σ m g·p_c`, `G = ∂V/∂Q`; Christoffel `C` from `M`; and
/// the constraints (explicit, then the loop closures' rows).
fn derive_mechanism(model: &Model, mech: &Mechanism, g: &mut Graph, inp: &Inputs) -> Quantities {
    let n = model.dof();
    let mut dm = Differentiator::new();
    let grav = expr3(g, &model.gravity, &inp.params);
    let z = g.zero();
    let mut mass_matrix = vec![vec![z; n]; n];
    let mut ke_terms = Vec::new();
    let mut pe_terms = Vec::new();
    let kin: Vec<PoseKinematics> = mech
        .bodies
        .iter()
        .map(|b| PoseKinematics::new(g, &mut dm, b, inp))
        .collect();
    for (b, k) in mech.bodies.iter().zip(&kin) {
        let m = b.mass.to_dag(g, &inp.params);
        let inertia: Sym3 = b.inertia.clone().map(|e| e.to_dag(g, &inp.params));
        let com = expr3(g, &b.com, &inp.params);
        let pc = k.point(g, com);
        let jc: [Vec<Id>; 3] = pc.map(|x| gradient(g, &mut dm, x, n));
        let col = |i: usize| [jc[0][i], jc[1][i], jc[2][i]];
        let iw: Vec<V3> = k
            .omega_body
            .iter()
            .map(|&w| algebra::sym_mul_v(g, &inertia, w))
            .collect();
        for i in 0..n {
            for j in 0..=i {
                let lin = algebra::dot(g, &col(i), &col(j));
                let rot = algebra::dot(g, &k.omega_body[i], &iw[j]);
                let ml = g.mul(m, lin);
                let t = g.add(ml, rot);
                mass_matrix[i][j] = g.add(mass_matrix[i][j], t);
                mass_matrix[j][i] = mass_matrix[i][j];
            }
        }
        let v = jc.clone().map(|jr| algebra::dot(g, &jr, &inp.qd));
        let mut w = algebra::zero3(g);
        for (wk, &qd) in k.omega_body.iter().zip(&inp.qd) {
            let t = algebra::scale(g, *wk, qd);
            w = algebra::add(g, w, t);
        }
        let v2 = algebra::dot(g, &v, &v);
        let iw_all = algebra::sym_mul_v(g, &inertia, w);
        let w2 = algebra::dot(g, &w, &iw_all);
        ke_terms.push((g.mul(m, v2), 0.5));
        ke_terms.push((w2, 0.5));
        let gp = algebra::dot(g, &grav, &pc);
        pe_terms.push((g.mul(m, gp), -1.0));
    }
    let kinetic_energy = g.sum_terms(0.0, ke_terms);
    let potential_energy = g.sum_terms(0.0, pe_terms);
    let gravity = gradient(g, &mut dm, potential_energy, n);
    let (mass_matrix_dot, coriolis_matrix) = christoffel(g, &mass_matrix, inp, &mut dm);
    let coriolis_vector: Vec<Id> = coriolis_matrix
        .iter()
        .map(|row| algebra::dot(g, row, &inp.qd))
        .collect();
    let inverse_dynamics: Vec<Id> = (0..n)
        .map(|i| {
            let mq = algebra::dot(g, &mass_matrix[i], &inp.qdd);
            g.sum(&[mq, coriolis_vector[i], gravity[i]])
        })
        .collect();
    let placed: Vec<(M3, V3)> = kin.iter().map(|k| (k.rotation, k.origin)).collect();
    let phi = constraint_rows(g, inp, mech, &placed);
    let mut cq = constraint_quantities(g, &mut dm, inp, mech, phi, &kin);
    reduced_dynamics(g, &mut cq, &mass_matrix, &coriolis_matrix, &gravity);
    Quantities {
        dof: n,
        mass_matrix,
        mass_matrix_dot,
        coriolis_matrix,
        coriolis_vector,
        gravity,
        friction: vec![z; n],
        inverse_dynamics,
        kinetic_energy,
        potential_energy,
        frames: Vec::new(),
        tasks: Vec::new(),
        constraints: Some(cq),
    }
}

/// `Φ`: the explicit constraints, then one row per loop-closure axis, with each loop end
/// `(rotation, position)`-placed by `placed` (link frames of a joint tree, pose bodies).
fn constraint_rows(g: &mut Graph, inp: &Inputs, mech: &Mechanism, placed: &[(M3, V3)]) -> Vec<Id> {
    let mut phi: Vec<Id> = mech
        .constraints
        .iter()
        .map(|c| c.to_dag_with(g, &inp.params, &inp.q))
        .collect();
    for lp in &mech.loops {
        let point = |g: &mut Graph, end: &(Option<usize>, [Expr; 3])| -> V3 {
            let p = expr3(g, &end.1, &inp.params);
            match end.0 {
                None => p,
                Some(i) => {
                    let rp = algebra::mul_v(g, &placed[i].0, p);
                    algebra::add(g, placed[i].1, rp)
                }
            }
        };
        let (pa, pb) = (point(g, &lp.a), point(g, &lp.b));
        for &axis in &lp.axes {
            phi.push(g.sub(pa[axis], pb[axis]));
        }
    }
    phi
}

/// Φ_Q, Φ̇_Q Q̇, the reduced map and its rate, the closed form, the outputs and the applied
/// forces of a mechanism with constraints `phi`.
fn constraint_quantities(
    g: &mut Graph,
    dm: &mut Differentiator,
    inp: &Inputs,
    mech: &Mechanism,
    phi: Vec<Id>,
    kin: &[PoseKinematics],
) -> ConstraintQuantities {
    let n = inp.q.len();
    let z = g.zero();
    let jacobian: Vec<Vec<Id>> = phi.iter().map(|&f| gradient(g, dm, f, n)).collect();
    // Φ̇_Q Q̇ = Σ_k ∂(Φ_Q Q̇)/∂Q_k Q̇_k
    let bias: Vec<Id> = jacobian
        .iter()
        .map(|row| {
            let v = algebra::dot(g, row, &inp.qd);
            rate(g, dm, v, &inp.qd)
        })
        .collect();
    let (reduced_map, det, det_scale) = reduced_map(g, n, &jacobian, &mech.independent);
    let reduced_map_dot: Vec<Vec<Id>> = reduced_map
        .iter()
        .map(|row| row.iter().map(|&x| rate(g, dm, x, &inp.qd)).collect())
        .collect();
    let outputs = mech
        .outputs
        .iter()
        .map(|(name, e)| {
            let y = e.to_dag_with(g, &inp.params, &inp.q);
            (name.clone(), y, rate(g, dm, y, &inp.qd))
        })
        .collect();
    let closed_form = closed_form(g, &phi, &mech.independent, n).unwrap_or_default();
    // Applied forces: expressions over Q then Q̇, mapped by the point's Jacobian and the
    // body's base-frame angular Jacobian.
    let mut qvars = inp.q.clone();
    qvars.extend(inp.qd.iter().copied());
    let mut applied = vec![z; n];
    for f in &mech.forces {
        let k = kin.get(f.body).expect("internal compiler error: a force on a body without pose kinematics (joint trees reject `forces`)");
        let local = expr3(g, &f.point, &inp.params);
        let p = k.point(g, local);
        let jp: [Vec<Id>; 3] = p.map(|x| gradient(g, dm, x, n));
        let force = f
            .force
            .clone()
            .map(|e| e.to_dag_with(g, &inp.params, &qvars));
        let torque = f
            .torque
            .clone()
            .map(|e| e.to_dag_with(g, &inp.params, &qvars));
        for (c, a) in applied.iter_mut().enumerate() {
            let fw = algebra::dot(g, &[jp[0][c], jp[1][c], jp[2][c]], &force);
            let tw = algebra::dot(g, &k.omega_base[c], &torque);
            let w = g.add(fw, tw);
            *a = g.add(*a, w);
        }
    }
    ConstraintQuantities {
        phi,
        jacobian,
        bias,
        independent: mech.independent.clone(),
        reduced_map,
        reduced_map_dot,
        det,
        det_scale,
        outputs,
        closed_form,
        applied,
        actuated: mech.actuated.clone(),
        reduced_inertia: Vec::new(),
        n1: Vec::new(),
        reduced_gravity: Vec::new(),
    }
}

/// Fills the reduced model of `cq` from `M`, Christoffel `C` and `G`: `A = LᵀML`,
/// `N1 = ML̇ + CL`, `LᵀG`.
fn reduced_dynamics(
    g: &mut Graph,
    cq: &mut ConstraintQuantities,
    m: &[Vec<Id>],
    c: &[Vec<Id>],
    grav: &[Id],
) {
    let (l, ld) = (&cq.reduced_map, &cq.reduced_map_dot);
    let (n, d) = (m.len(), cq.independent.len());
    let col = |x: &[Vec<Id>], j: usize| -> Vec<Id> { x.iter().map(|row| row[j]).collect() };
    let ml: Vec<Vec<Id>> = (0..n)
        .map(|i| (0..d).map(|j| algebra::dot(g, &m[i], &col(l, j))).collect())
        .collect();
    let mut a = vec![vec![g.zero(); d]; d];
    for i in 0..d {
        for j in 0..=i {
            a[i][j] = algebra::dot(g, &col(l, i), &col(&ml, j));
            a[j][i] = a[i][j];
        }
    }
    let n1 = (0..n)
        .map(|i| {
            (0..d)
                .map(|j| {
                    let mld = algebra::dot(g, &m[i], &col(ld, j));
                    let cl = algebra::dot(g, &c[i], &col(l, j));
                    g.add(mld, cl)
                })
                .collect()
        })
        .collect();
    cq.reduced_gravity = (0..d).map(|j| algebra::dot(g, &col(l, j), grav)).collect();
    cq.reduced_inertia = a;
    cq.n1 = n1;
}

/// `L = [−Φ_p⁻¹Φ_q ; I]` (rows in coordinate order), `det Φ_p` and the scale for the
/// singularity test. `Φ_p⁻¹` by the adjugate, so up to three constraints.
fn reduced_map(
    g: &mut Graph,
    n: usize,
    jac: &[Vec<Id>],
    independent: &[usize],
) -> (Vec<Vec<Id>>, Id, Id) {
    let k = jac.len();
    let dependent: Vec<usize> = (0..n).filter(|i| !independent.contains(i)).collect();
    let phi_p: Vec<Vec<Id>> = jac
        .iter()
        .map(|r| dependent.iter().map(|&c| r[c]).collect())
        .collect();
    let phi_q: Vec<Vec<Id>> = jac
        .iter()
        .map(|r| independent.iter().map(|&c| r[c]).collect())
        .collect();
    let det = determinant(g, &phi_p);
    let norms: Vec<Id> = jac
        .iter()
        .map(|r| {
            let s = algebra::dot(g, r, r);
            g.call(crate::expr::Func::Sqrt, s)
        })
        .collect();
    let det_scale = g.prod(&norms);
    let inv_det = g.call(crate::expr::Func::Recip, det);
    // adj(Φ_p)_ij = (−1)^{i+j} minor_ji
    let adj: Vec<Vec<Id>> = (0..k)
        .map(|i| {
            (0..k)
                .map(|j| {
                    let minor: Vec<Vec<Id>> = (0..k)
                        .filter(|&r| r != j)
                        .map(|r| (0..k).filter(|&c| c != i).map(|c| phi_p[r][c]).collect())
                        .collect();
                    let m = determinant(g, &minor);
                    if (i + j) % 2 == 0 {
                        m
                    } else {
                        g.neg(m)
                    }
                })
                .collect()
        })
        .collect();
    let z = g.zero();
    let mut l = vec![vec![z; independent.len()]; n];
    for (jj, &c) in independent.iter().enumerate() {
        l[c][jj] = g.one();
    }
    for (ii, &row) in dependent.iter().enumerate() {
        for jj in 0..independent.len() {
            // −(adj · Φ_q)_{ii, jj} / det
            let terms: Vec<Id> = (0..k).map(|t| g.mul(adj[ii][t], phi_q[t][jj])).collect();
            let s = g.sum(&terms);
            let v = g.mul(s, inv_det);
            l[row][jj] = g.neg(v);
        }
    }
    (l, det, det_scale)
}

/// Determinant by cofactor expansion (small matrices only).
fn determinant(g: &mut Graph, m: &[Vec<Id>]) -> Id {
    match m.len() {
        0 => g.one(),
        1 => m[0][0],
        n => {
            let mut terms = Vec::with_capacity(n);
            for c in 0..n {
                let minor: Vec<Vec<Id>> = m[1..]
                    .iter()
                    .map(|r| (0..n).filter(|&j| j != c).map(|j| r[j]).collect())
                    .collect();
                let d = determinant(g, &minor);
                terms.push((g.mul(m[0][c], d), if c % 2 == 0 { 1.0 } else { -1.0 }));
            }
            g.sum_terms(0.0, terms)
        }
    }
}

/// Solves the dependent coordinates one at a time where each step is a constraint in a single
/// unknown coordinate of the form `A sin p + B cos p + C` or `a p + C`; `None` if that fails.
fn closed_form(
    g: &mut Graph,
    phi: &[Id],
    independent: &[usize],
    n: usize,
) -> Option<Vec<ClosedFormStage>> {
    let mut known: Vec<bool> = (0..n).map(|i| independent.contains(&i)).collect();
    let mut remaining: Vec<Id> = phi.to_vec();
    let mut stages = Vec::new();
    while known.iter().any(|k| !k) {
        let mut progress = false;
        for ci in 0..remaining.len() {
            let f = remaining[ci];
            let unknown: Vec<usize> = (0..n)
                .filter(|&k| !known[k] && g.depends_on(f, q_sym(k)))
                .collect();
            if unknown.len() != 1 {
                continue;
            }
            let p = unknown[0];
            let Some(stage) = solve_single(g, f, p) else {
                continue;
            };
            stages.push(stage);
            known[p] = true;
            remaining.remove(ci);
            progress = true;
            break;
        }
        if !progress {
            return None;
        }
    }
    Some(stages)
}

/// `f = A sin p + B cos p + C` or `a p + C` → the closed-form stage for `p`.
fn solve_single(g: &mut Graph, f: Id, p: usize) -> Option<ClosedFormStage> {
    use crate::expr::{Func, Node};
    let ps = Sym::Q(u32::try_from(p).ok()?);
    let q = g.sym(ps);
    let (s, c) = (
        g.find(&Node::Call(Func::Sin, q)),
        g.find(&Node::Call(Func::Cos, q)),
    );
    let terms: Vec<(Id, f64)> = match g.node(f).clone() {
        Node::Add(k, ts) => {
            let mut v: Vec<(Id, f64)> = ts.iter().map(|(t, k)| (*t, k.get())).collect();
            if k.get() != 0.0 {
                let kc = g.num(k.get());
                v.push((kc, 1.0));
            }
            v
        }
        _ => vec![(f, 1.0)],
    };
    let (mut a, mut b, mut lin, mut rest) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (t, k) in terms {
        if !g.depends_on(t, ps) {
            rest.push((t, k));
            continue;
        }
        // t = X · w with w ∈ {sin p, cos p, p} to the first power and X free of p.
        let factors: Vec<(Id, i32)> = match g.node(t).clone() {
            Node::Mul(c0, fs) => {
                let mut v: Vec<(Id, i32)> = fs.to_vec();
                if c0.get() != 1.0 {
                    let kc = g.num(c0.get());
                    v.push((kc, 1));
                }
                v
            }
            _ => vec![(t, 1)],
        };
        let dep: Vec<&(Id, i32)> = factors
            .iter()
            .filter(|(b0, _)| g.depends_on(*b0, ps))
            .collect();
        if dep.len() != 1 || dep[0].1 != 1 {
            return None;
        }
        let w = dep[0].0;
        let others: Vec<(Id, i32)> = factors.iter().filter(|(b0, _)| *b0 != w).copied().collect();
        let x = g.product(k, others);
        if Some(w) == s {
            a.push(x);
        } else if Some(w) == c {
            b.push(x);
        } else if w == q {
            lin.push(x);
        } else {
            return None;
        }
    }
    let cst = g.sum_terms(0.0, rest);
    if !lin.is_empty() {
        if !a.is_empty() || !b.is_empty() {
            return None;
        }
        let la = g.sum(&lin);
        let sol = g.div(cst, la);
        let sol = g.neg(sol);
        let zero = g.zero();
        return Some(ClosedFormStage {
            coordinate: p,
            candidates: [sol, sol],
            ratio: zero,
            scale: la,
        });
    }
    let (av, bv) = (g.sum(&a), g.sum(&b));
    let a2 = g.powi(av, 2);
    let b2 = g.powi(bv, 2);
    let r2 = g.add(a2, b2);
    let r = g.call(Func::Sqrt, r2);
    let delta = g.atan2(av, bv);
    let ncst = g.neg(cst);
    let ratio = g.div(ncst, r);
    let ac = g.call(Func::Acos, ratio);
    Some(ClosedFormStage {
        coordinate: p,
        candidates: [g.add(delta, ac), g.sub(delta, ac)],
        ratio,
        scale: r,
    })
}
