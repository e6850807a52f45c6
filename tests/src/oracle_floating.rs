//! An independent numeric oracle for floating-base models (`base: floating`).
//!
//! Like [`crate::oracle`] it is written from the textbook (Featherstone, *Rigid Body Dynamics
//! Algorithms*, §2, §5–6 for the free-floating base; Siciliano et al. §7.5) with plain
//! 3-vectors in the **world** frame, reads only the evaluated [`NumericModel`], and shares no
//! code with the symbolic compiler (nor with the fixed-base oracle, so the two check each other).
//!
//! Conventions (Pinocchio's free flyer, so results compare one to one):
//! - `q = [p_b (3, world) | quat (x, y, z, w) (4, base → world, assumed unit) | joints]`;
//! - `v = [v_b (3) | ω_b (3) | q̇_joints]`: the velocity of the base origin and the angular
//!   velocity of the base, both in the **base frame**; `v̇` is the time derivative of those
//!   components;
//! - generalized forces `τ = [f_b (3) | n_b (3) | τ_joints]`: the wrench on the root body in the
//!   base frame, moment about the base origin (what Pinocchio's `rnea` returns for the free flyer);
//! - frame Jacobians (`6 × n_v`): linear rows the velocity of the frame origin in world axes,
//!   angular rows the angular velocity in world axes (Pinocchio's `LOCAL_WORLD_ALIGNED`).
//!
//! * [`FloatingOracle::rnea`]: Newton–Euler. Outward pass from the root's twist: angular velocity
//!   and acceleration of every body and the velocity and acceleration of its centre of mass
//!   (gravity as an upward acceleration of the world); inward pass: the net wrench of each subtree
//!   about the world origin, projected on the joint axis, all of it on the root.
//! * [`FloatingOracle::mass_matrix`]: composite rigid bodies; the root block is the spatial
//!   inertia of the whole robot about the base origin, the base–joint blocks the momentum of
//!   composite `i` under a unit rate of joint `i` paired with the base's unit twists.
//! * Energies, momentum, frame poses and Jacobians from the same world-frame geometry, and
//!   [`FloatingOracle::forward_dynamics`] by a Cholesky factorization of `M`.
//!
//! * The runtime traits (`Dynamics<NV, f64, NQ>`, `ForwardDynamics<NV, f64, NQ>`, `FloatingBase`) in
//!   `traits`, forwarding to these methods, so the runtime's generic code runs on the oracle.
//!
//! Allocates (per-body `Vec`s): a test oracle, not a benchmark baseline.

mod traits;

use iqv_compiler::model::{JointKind, NumericModel, Pose};
use nalgebra::{Cholesky, Matrix3, SMatrix, SVector, Vector3};

#[derive(Clone, Copy, Debug)]
struct Body {
    /// Parent joint (`None`: the root body).
    parent: Option<usize>,
    prismatic: bool,
    before_r: Matrix3<f64>,
    before_p: Vector3<f64>,
    axis: Vector3<f64>,
    offset: f64,
    after_r: Matrix3<f64>,
    after_p: Vector3<f64>,
    mass: f64,
    com: Vector3<f64>,
    inertia: Matrix3<f64>,
    viscous: f64,
    coulomb: f64,
}

/// World-frame geometry at one configuration: index 0 is the root body, `1 + j` joint `j`'s link.
#[derive(Clone, Debug)]
struct Geometry {
    rot: Vec<Matrix3<f64>>,
    pos: Vec<Vector3<f64>>,
    /// Joint axis and a point on it (joint frame origin); unused for the root.
    z: Vec<Vector3<f64>>,
    o: Vec<Vector3<f64>>,
    /// Centre of mass and inertia about it in world axes.
    c: Vec<Vector3<f64>>,
    iw: Vec<Matrix3<f64>>,
}

/// Angular velocity and acceleration, centre-of-mass velocity and acceleration (world).
#[derive(Clone, Debug)]
struct Motion {
    w: Vec<Vector3<f64>>,
    dw: Vec<Vector3<f64>>,
    v: Vec<Vector3<f64>>,
    a: Vec<Vector3<f64>>,
}

/// Independent numeric floating-base dynamics: `NV = 6 + joints` velocities, `NQ = NV + 1`
/// configuration coordinates.
#[derive(Clone, Debug)]
pub struct FloatingOracle<const NV: usize, const NQ: usize> {
    /// Index 0 the root body, then the joints (their `parent` indices are joint indices).
    bodies: Vec<Body>,
    /// Joint indices, parents first.
    order: Vec<usize>,
    gravity: Vector3<f64>,
    /// Named frames: carrying joint (`None`: the root body) and origin in its link frame.
    named: Vec<(Option<usize>, Matrix3<f64>, Vector3<f64>)>,
}

/// The total momentum in world axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldMomentum {
    /// `P = Σ m v_c`.
    pub linear: Vector3<f64>,
    /// `L_O = Σ (I ω + c × m v_c)`, about the world origin.
    pub angular: Vector3<f64>,
}

fn pose(p: &Pose) -> (Matrix3<f64>, Vector3<f64>) {
    (
        Matrix3::from_fn(|i, j| p.rotation[i][j]),
        Vector3::new(p.translation[0], p.translation[1], p.translation[2]),
    )
}

fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

fn rodrigues(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    Matrix3::identity() * c + skew(axis) * s + axis * axis.transpose() * (1.0 - c)
}

/// The rotation of a unit quaternion `(x, y, z, w)`.
pub fn quaternion_rotation(x: f64, y: f64, z: f64, w: f64) -> Matrix3<f64> {
    Matrix3::new(
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y - w * z),
        2.0 * (x * z + w * y),
        2.0 * (x * y + w * z),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z - w * x),
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        1.0 - 2.0 * (x * x + y * y),
    )
}

fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

fn v3<const K: usize>(x: &SVector<f64, K>, at: usize) -> Vector3<f64> {
    Vector3::new(x[at], x[at + 1], x[at + 2])
}

impl<const NV: usize, const NQ: usize> FloatingOracle<NV, NQ> {
    /// Fails for a fixed-base model, sizes that do not fit (`NV = 6 + joints`, `NQ = NV + 1`),
    /// bad parent indices or cycles, and axes that are not unit vectors.
    pub fn new(model: &NumericModel) -> Result<Self, String> {
        let Some(root) = &model.floating else {
            return Err(format!("model `{}` has a fixed base", model.name));
        };
        let n = model.joints.len();
        if NV != n + 6 || NQ != NV + 1 {
            return Err(format!(
                "model `{}` has {n} joints: n_v = {}, n_q = {}, the oracle was instantiated for {NV}, {NQ}",
                model.name,
                n + 6,
                n + 7
            ));
        }
        let mut bodies = vec![Body {
            parent: None,
            prismatic: false,
            before_r: Matrix3::identity(),
            before_p: Vector3::zeros(),
            axis: Vector3::zeros(),
            offset: 0.0,
            after_r: Matrix3::identity(),
            after_p: Vector3::zeros(),
            mass: root.mass,
            com: Vector3::from(root.com),
            inertia: Matrix3::from_fn(|r, c| root.inertia[r][c]),
            viscous: 0.0,
            coulomb: 0.0,
        }];
        for (i, j) in model.joints.iter().enumerate() {
            if j.parent.is_some_and(|p| p >= n || p == i) {
                return Err(format!("joint `{}`: invalid parent", j.name));
            }
            let axis = Vector3::from(j.axis);
            if (axis.norm() - 1.0).abs() > 1e-9 {
                return Err(format!("joint `{}`: axis is not a unit vector", j.name));
            }
            let (before_r, before_p) = pose(&j.before);
            let (after_r, after_p) = pose(&j.after);
            bodies.push(Body {
                parent: j.parent,
                prismatic: matches!(j.kind, JointKind::Prismatic),
                before_r,
                before_p,
                axis,
                offset: j.offset,
                after_r,
                after_p,
                mass: j.link.mass,
                com: Vector3::from(j.link.com),
                inertia: Matrix3::from_fn(|r, c| j.link.inertia[r][c]),
                viscous: j.viscous,
                coulomb: j.coulomb,
            });
        }
        let mut depth = vec![0usize; n];
        for (i, d) in depth.iter_mut().enumerate() {
            let mut k = i;
            while let Some(p) = bodies[1 + k].parent {
                *d += 1;
                if *d > n {
                    return Err(format!("joint `{}`: cycle", model.joints[i].name));
                }
                k = p;
            }
        }
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&i| depth[i]);
        let mut named = Vec::new();
        for f in &model.frames {
            if f.joint.is_some_and(|j| j >= n) {
                return Err(format!("frame `{}`: invalid joint", f.name));
            }
            let (r, p) = pose(&f.origin);
            named.push((f.joint, r, p));
        }
        Ok(FloatingOracle {
            bodies,
            order,
            gravity: Vector3::from(model.gravity),
            named,
        })
    }

    /// Gravitational acceleration (world).
    pub fn gravity_vector(&self) -> Vector3<f64> {
        self.gravity
    }

    /// Replaces the gravity vector (e.g. zero for momentum conservation).
    pub fn set_gravity(&mut self, g: Vector3<f64>) {
        self.gravity = g;
    }

    /// Base rotation (base → world) and position.
    pub fn base_pose(&self, q: &SVector<f64, NQ>) -> (Matrix3<f64>, Vector3<f64>) {
        (quaternion_rotation(q[3], q[4], q[5], q[6]), v3(q, 0))
    }

    /// Body index of joint `j`'s link (the root is body 0).
    fn body(j: Option<usize>) -> usize {
        j.map_or(0, |j| j + 1)
    }

    fn geometry(&self, q: &SVector<f64, NQ>) -> Geometry {
        let nb = self.bodies.len();
        let zero = Vector3::zeros();
        let (rb, pb) = self.base_pose(q);
        let mut g = Geometry {
            rot: vec![rb; nb],
            pos: vec![pb; nb],
            z: vec![zero; nb],
            o: vec![zero; nb],
            c: vec![zero; nb],
            iw: vec![Matrix3::zeros(); nb],
        };
        let root = &self.bodies[0];
        g.c[0] = pb + rb * root.com;
        g.iw[0] = rb * root.inertia * rb.transpose();
        for &j in &self.order {
            let k = j + 1;
            let b = &self.bodies[k];
            let p = Self::body(b.parent);
            let (rp, pp) = (g.rot[p], g.pos[p]);
            let rj = rp * b.before_r;
            let pj = pp + rp * b.before_p;
            let s = q[7 + j] + b.offset;
            let (rm, pm) = if b.prismatic {
                (rj, pj + rj * (b.axis * s))
            } else {
                (rj * rodrigues(&b.axis, s), pj)
            };
            let r = rm * b.after_r;
            g.rot[k] = r;
            g.pos[k] = pm + rm * b.after_p;
            g.z[k] = rj * b.axis;
            g.o[k] = pj;
            g.c[k] = g.pos[k] + r * b.com;
            g.iw[k] = r * b.inertia * r.transpose();
        }
        g
    }

    /// Outward pass; the world accelerates at `-gravity`.
    fn motion(
        &self,
        g: &Geometry,
        q: &SVector<f64, NQ>,
        v: &SVector<f64, NV>,
        vd: &SVector<f64, NV>,
        gravity: &Vector3<f64>,
    ) -> Motion {
        let nb = self.bodies.len();
        let zero = Vector3::zeros();
        let mut m = Motion {
            w: vec![zero; nb],
            dw: vec![zero; nb],
            v: vec![zero; nb],
            a: vec![zero; nb],
        };
        let (rb, pb) = self.base_pose(q);
        let (vb, wb) = (v3(v, 0), v3(v, 3));
        // d/dt (R v_b) = R (v̇_b + ω_b × v_b) and d/dt (R ω_b) = R ω̇_b, since Ṙ = R [ω_b]×.
        let w0 = rb * wb;
        let dw0 = rb * v3(vd, 3);
        let vo = rb * vb;
        let ao = rb * (v3(vd, 0) + wb.cross(&vb)) - gravity;
        let r0 = g.c[0] - pb;
        m.w[0] = w0;
        m.dw[0] = dw0;
        m.v[0] = vo + w0.cross(&r0);
        m.a[0] = ao + dw0.cross(&r0) + w0.cross(&w0.cross(&r0));
        for &j in &self.order {
            let k = j + 1;
            let b = &self.bodies[k];
            let p = Self::body(b.parent);
            let (wp, dwp, pr, vp, ap) = (m.w[p], m.dw[p], g.c[p], m.v[p], m.a[p]);
            let (z, qd, qdd) = (g.z[k], v[6 + j], vd[6 + j]);
            if b.prismatic {
                let d = g.c[k] - pr;
                m.w[k] = wp;
                m.dw[k] = dwp;
                m.v[k] = vp + wp.cross(&d) + z * qd;
                m.a[k] = ap
                    + dwp.cross(&d)
                    + wp.cross(&wp.cross(&d))
                    + wp.cross(&z) * (2.0 * qd)
                    + z * qdd;
            } else {
                let d = g.o[k] - pr;
                let vo = vp + wp.cross(&d);
                let ao = ap + dwp.cross(&d) + wp.cross(&wp.cross(&d));
                let w = wp + z * qd;
                let dw = dwp + z * qdd + wp.cross(&z) * qd;
                let r = g.c[k] - g.o[k];
                m.w[k] = w;
                m.dw[k] = dw;
                m.v[k] = vo + w.cross(&r);
                m.a[k] = ao + dw.cross(&r) + w.cross(&w.cross(&r));
            }
        }
        m
    }

    /// Newton–Euler with an arbitrary gravity vector (world), without friction:
    /// `M v̇ + C v + G` with the base wrench in rows 0..6.
    pub fn rnea(
        &self,
        q: &SVector<f64, NQ>,
        v: &SVector<f64, NV>,
        vd: &SVector<f64, NV>,
        gravity: &Vector3<f64>,
    ) -> SVector<f64, NV> {
        let g = self.geometry(q);
        let m = self.motion(&g, q, v, vd, gravity);
        let nb = self.bodies.len();
        // Net force and moment about the world origin on each subtree.
        let mut force = vec![Vector3::zeros(); nb];
        let mut moment = vec![Vector3::zeros(); nb];
        for k in 0..nb {
            let f = m.a[k] * self.bodies[k].mass;
            let iw = g.iw[k];
            force[k] = f;
            moment[k] = iw * m.dw[k] + m.w[k].cross(&(iw * m.w[k])) + g.c[k].cross(&f);
        }
        let mut tau = SVector::<f64, NV>::zeros();
        for &j in self.order.iter().rev() {
            let k = j + 1;
            let (f, n) = (force[k], moment[k]);
            tau[6 + j] = if self.bodies[k].prismatic {
                g.z[k].dot(&f)
            } else {
                g.z[k].dot(&(n - g.o[k].cross(&f)))
            };
            let p = Self::body(self.bodies[k].parent);
            force[p] += f;
            moment[p] += n;
        }
        let (rb, pb) = self.base_pose(q);
        let fb = rb.transpose() * force[0];
        let nb_ = rb.transpose() * (moment[0] - pb.cross(&force[0]));
        for i in 0..3 {
            tau[i] = fb[i];
            tau[3 + i] = nb_[i];
        }
        tau
    }

    /// `M v̇ + C v + G` (no friction).
    pub fn inverse_dynamics(
        &self,
        q: &SVector<f64, NQ>,
        v: &SVector<f64, NV>,
        vd: &SVector<f64, NV>,
    ) -> SVector<f64, NV> {
        self.rnea(q, v, vd, &self.gravity)
    }

    /// `G(q)`.
    pub fn gravity(&self, q: &SVector<f64, NQ>) -> SVector<f64, NV> {
        let z = SVector::zeros();
        self.rnea(q, &z, &z, &self.gravity)
    }

    /// `C(q, v) v`.
    pub fn coriolis(&self, q: &SVector<f64, NQ>, v: &SVector<f64, NV>) -> SVector<f64, NV> {
        self.rnea(q, v, &SVector::zeros(), &Vector3::zeros())
    }

    /// Joint friction (zero on the base rows).
    pub fn friction(&self, v: &SVector<f64, NV>) -> SVector<f64, NV> {
        SVector::from_fn(|i, _| {
            if i < 6 {
                return 0.0;
            }
            let b = &self.bodies[i - 5];
            b.viscous * v[i] + b.coulomb * sign(v[i])
        })
    }

    /// `M(q)` by composite rigid bodies (independent of the base pose).
    pub fn mass_matrix(&self, q: &SVector<f64, NQ>) -> SMatrix<f64, NV, NV> {
        let g = self.geometry(q);
        let nb = self.bodies.len();
        // Composites about the world origin: mass, first moment, inertia.
        let mut mc = vec![0.0; nb];
        let mut hc = vec![Vector3::zeros(); nb];
        let mut ic = vec![Matrix3::zeros(); nb];
        for k in 0..nb {
            let (m, c) = (self.bodies[k].mass, g.c[k]);
            mc[k] = m;
            hc[k] = c * m;
            ic[k] = g.iw[k] + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * m;
        }
        for &j in self.order.iter().rev() {
            let k = j + 1;
            let p = Self::body(self.bodies[k].parent);
            mc[p] += mc[k];
            let (h, i) = (hc[k], ic[k]);
            hc[p] += h;
            ic[p] += i;
        }
        let (rb, pb) = self.base_pose(q);
        let rt = rb.transpose();
        let mut mm = SMatrix::<f64, NV, NV>::zeros();
        for &j in &self.order {
            let k = j + 1;
            let z = g.z[k];
            // Momentum of composite k under a unit rate of joint j (linear, about the origin).
            let (l, h) = if self.bodies[k].prismatic {
                (z * mc[k], hc[k].cross(&z))
            } else {
                let o = g.o[k];
                (
                    z.cross(&(hc[k] - o * mc[k])),
                    ic[k] * z - hc[k].cross(&z.cross(&o)),
                )
            };
            let mut a = Some(j);
            while let Some(i) = a {
                let kk = i + 1;
                let e = if self.bodies[kk].prismatic {
                    g.z[kk].dot(&l)
                } else {
                    g.z[kk].dot(&(h - g.o[kk].cross(&l)))
                };
                mm[(6 + i, 6 + j)] = e;
                mm[(6 + j, 6 + i)] = e;
                a = self.bodies[kk].parent;
            }
            // Paired with the base's unit twists: R e_k (linear), R e_k × (x − p_b) (angular).
            let lb = rt * l;
            let hb = rt * (h - pb.cross(&l));
            for r in 0..3 {
                mm[(r, 6 + j)] = lb[r];
                mm[(6 + j, r)] = lb[r];
                mm[(3 + r, 6 + j)] = hb[r];
                mm[(6 + j, 3 + r)] = hb[r];
            }
        }
        // The whole robot about the base origin, in base axes.
        let m = mc[0];
        let s = rt * (hc[0] - pb * m);
        let pbx = skew(&pb);
        // I_p = Σ (I_c − m [c − p]×²) = I_O + [h]×[p]× + [p]×[h]× − m [p]×², h = Σ m c.
        let hwx = skew(&hc[0]);
        let i_p =
            ic[0] - (pbx.transpose() * hwx + hwx.transpose() * pbx) + pbx.transpose() * pbx * m;
        let ib = rt * i_p * rb;
        let sx = skew(&s);
        for r in 0..3 {
            for c in 0..3 {
                mm[(r, c)] = if r == c { m } else { 0.0 };
                mm[(r, 3 + c)] = -sx[(r, c)];
                mm[(3 + r, c)] = sx[(r, c)];
                mm[(3 + r, 3 + c)] = ib[(r, c)];
            }
        }
        mm
    }

    /// Kinetic energy from the bodies' velocities.
    pub fn kinetic_energy(&self, q: &SVector<f64, NQ>, v: &SVector<f64, NV>) -> f64 {
        let g = self.geometry(q);
        let m = self.motion(&g, q, v, &SVector::zeros(), &Vector3::zeros());
        (0..self.bodies.len())
            .map(|k| {
                0.5 * self.bodies[k].mass * m.v[k].norm_squared()
                    + 0.5 * m.w[k].dot(&(g.iw[k] * m.w[k]))
            })
            .sum()
    }

    /// `V = −Σ m gᵀ c` (zero with every centre of mass at the world origin).
    pub fn potential_energy(&self, q: &SVector<f64, NQ>) -> f64 {
        let g = self.geometry(q);
        -(0..self.bodies.len())
            .map(|k| self.bodies[k].mass * self.gravity.dot(&g.c[k]))
            .sum::<f64>()
    }

    /// Total momentum in world axes from the bodies' velocities.
    pub fn momentum(&self, q: &SVector<f64, NQ>, v: &SVector<f64, NV>) -> WorldMomentum {
        let g = self.geometry(q);
        let m = self.motion(&g, q, v, &SVector::zeros(), &Vector3::zeros());
        let mut out = WorldMomentum {
            linear: Vector3::zeros(),
            angular: Vector3::zeros(),
        };
        for k in 0..self.bodies.len() {
            let p = m.v[k] * self.bodies[k].mass;
            out.linear += p;
            out.angular += g.iw[k] * m.w[k] + g.c[k].cross(&p);
        }
        out
    }

    /// World poses of the root body (first) and of each joint's link frame.
    pub fn body_poses(&self, q: &SVector<f64, NQ>) -> Vec<(Matrix3<f64>, Vector3<f64>)> {
        let g = self.geometry(q);
        g.rot.into_iter().zip(g.pos).collect()
    }

    /// World poses of the named frames.
    pub fn named_frame_poses(&self, q: &SVector<f64, NQ>) -> Vec<(Matrix3<f64>, Vector3<f64>)> {
        let g = self.geometry(q);
        (self.named.iter())
            .map(|(j, r, p)| {
                let k = Self::body(*j);
                (g.rot[k] * r, g.pos[k] + g.rot[k] * p)
            })
            .collect()
    }

    /// Jacobian (`6 × n_v`, world-aligned: linear rows = velocity of the point, angular rows =
    /// angular velocity, world axes) of the point at `point` in the frame of joint `j`'s link
    /// (`None`: the root body).
    fn point_jacobian(
        &self,
        g: &Geometry,
        q: &SVector<f64, NQ>,
        j: Option<usize>,
        point: &Vector3<f64>,
    ) -> SMatrix<f64, 6, NV> {
        let k = Self::body(j);
        let x = g.pos[k] + g.rot[k] * point;
        let (rb, pb) = self.base_pose(q);
        let mut jac = SMatrix::<f64, 6, NV>::zeros();
        let lever = -skew(&(x - pb)) * rb;
        for r in 0..3 {
            for c in 0..3 {
                jac[(r, c)] = rb[(r, c)];
                jac[(r, 3 + c)] = lever[(r, c)];
                jac[(3 + r, 3 + c)] = rb[(r, c)];
            }
        }
        let mut a = j;
        while let Some(i) = a {
            let kk = i + 1;
            let z = g.z[kk];
            let (lin, ang) = if self.bodies[kk].prismatic {
                (z, Vector3::zeros())
            } else {
                (z.cross(&(x - g.o[kk])), z)
            };
            for r in 0..3 {
                jac[(r, 6 + i)] = lin[r];
                jac[(3 + r, 6 + i)] = ang[r];
            }
            a = self.bodies[kk].parent;
        }
        jac
    }

    /// Jacobians of the root body frame (first) and each joint's link frame (at their origins).
    pub fn body_jacobians(&self, q: &SVector<f64, NQ>) -> Vec<SMatrix<f64, 6, NV>> {
        let g = self.geometry(q);
        let zero = Vector3::zeros();
        std::iter::once(None)
            .chain((0..self.bodies.len() - 1).map(Some))
            .map(|j| self.point_jacobian(&g, q, j, &zero))
            .collect()
    }

    /// Jacobians of the named frames (at their origins).
    pub fn named_frame_jacobians(&self, q: &SVector<f64, NQ>) -> Vec<SMatrix<f64, 6, NV>> {
        let g = self.geometry(q);
        (self.named.iter())
            .map(|(j, _, p)| self.point_jacobian(&g, q, *j, p))
            .collect()
    }

    /// `J̇ v` of each named frame (world-aligned, at its origin): the classical acceleration of
    /// the frame origin and the angular acceleration at `v̇ = 0` without gravity, so that the
    /// frame's acceleration is `J v̇ + J̇ v` (Pinocchio's `getFrameClassicalAcceleration`,
    /// `LOCAL_WORLD_ALIGNED`, after `forwardKinematics(q, v, 0)`).
    pub fn named_frame_jdot_v(
        &self,
        q: &SVector<f64, NQ>,
        v: &SVector<f64, NV>,
    ) -> Vec<SVector<f64, 6>> {
        let g = self.geometry(q);
        let m = self.motion(&g, q, v, &SVector::zeros(), &Vector3::zeros());
        (self.named.iter())
            .map(|(j, _, p)| {
                let k = Self::body(*j);
                let r = g.pos[k] + g.rot[k] * p - g.c[k];
                let a = m.a[k] + m.dw[k].cross(&r) + m.w[k].cross(&m.w[k].cross(&r));
                SVector::<f64, 6>::new(a.x, a.y, a.z, m.dw[k].x, m.dw[k].y, m.dw[k].z)
            })
            .collect()
    }

    /// `q̇ = G(q) v`: `ṗ = R v_b`, `d quat/dt = ½ Q(quat) ω_b`, joints `q̇_j = v_j`.
    pub fn configuration_rate(
        &self,
        q: &SVector<f64, NQ>,
        v: &SVector<f64, NV>,
    ) -> SVector<f64, NQ> {
        let (rb, _) = self.base_pose(q);
        let pd = rb * v3(v, 0);
        let (x, y, z, w) = (q[3], q[4], q[5], q[6]);
        let qm = SMatrix::<f64, 4, 3>::new(w, -z, y, z, w, -x, -y, x, w, -x, -y, -z);
        let dq = qm * v3(v, 3) * 0.5;
        SVector::from_fn(|i, _| match i {
            0..=2 => pd[i],
            3..=6 => dq[i - 3],
            _ => v[i - 1],
        })
    }

    /// `v̇` from `M v̇ = τ − C v − G − F` (`None` if `M` is not positive definite).
    pub fn forward_dynamics(
        &self,
        q: &SVector<f64, NQ>,
        v: &SVector<f64, NV>,
        tau: &SVector<f64, NV>,
    ) -> Option<SVector<f64, NV>> {
        let bias = self.rnea(q, v, &SVector::zeros(), &self.gravity);
        let rhs = tau - bias - self.friction(v);
        Cholesky::new(self.mass_matrix(q)).map(|ch| ch.solve(&rhs))
    }

    /// One classical RK4 step of `(q̇, v̇) = (G(q) v, FD(q, v, τ))` in the embedded coordinates,
    /// the quaternion normalised after the step (`None` if `M` is singular on the way).
    pub fn rk4_step(
        &self,
        q: &SVector<f64, NQ>,
        v: &SVector<f64, NV>,
        tau: &SVector<f64, NV>,
        dt: f64,
    ) -> Option<(SVector<f64, NQ>, SVector<f64, NV>)> {
        let f = |q: &SVector<f64, NQ>, v: &SVector<f64, NV>| {
            Some((
                self.configuration_rate(q, v),
                self.forward_dynamics(q, v, tau)?,
            ))
        };
        let (k1q, k1v) = f(q, v)?;
        let (k2q, k2v) = f(&(q + k1q * (dt / 2.0)), &(v + k1v * (dt / 2.0)))?;
        let (k3q, k3v) = f(&(q + k2q * (dt / 2.0)), &(v + k2v * (dt / 2.0)))?;
        let (k4q, k4v) = f(&(q + k3q * dt), &(v + k3v * dt))?;
        let mut q1 = q + (k1q + k2q * 2.0 + k3q * 2.0 + k4q) * (dt / 6.0);
        let v1 = v + (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (dt / 6.0);
        let n = (q1[3] * q1[3] + q1[4] * q1[4] + q1[5] * q1[5] + q1[6] * q1[6]).sqrt();
        for i in 3..7 {
            q1[i] /= n;
        }
        Some((q1, v1))
    }
}
