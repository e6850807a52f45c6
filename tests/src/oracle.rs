//! An independent numeric dynamics oracle.
//!
//! Written from the textbook (Craig, *Introduction to Robotics*, ch. 6; Siciliano et al.,
//! *Robotics: Modelling, Planning and Control*, §7.5; Featherstone, *Rigid Body Dynamics
//! Algorithms*, ch. 5–6), with plain 3-vectors in the **world** frame and no code shared with
//! the symbolic compiler: it reads only the evaluated [`NumericModel`].
//!
//! * [`Oracle::inverse_dynamics`]: recursive Newton–Euler. Outward pass: angular velocity and
//!   acceleration of each link and the linear velocity and acceleration of its centre of mass;
//!   gravity enters as an upward acceleration of the base. Inward pass: the net wrench of each
//!   subtree, as a force and a moment about the world origin, projected on the joint axis.
//! * [`Oracle::mass_matrix`]: composite rigid bodies. Each subtree is lumped into one body (mass,
//!   first moment, inertia about the world origin); the wrench that a unit acceleration of joint
//!   `i` needs on it gives column `i` on joint `i` and its ancestors.
//!
//! Everything after [`Oracle::new`] works on fixed-size arrays and nalgebra static matrices: no
//! heap allocation, so it can serve as a numeric baseline in benchmarks.

use iqv_compiler::model::{JointKind, NumericModel, Pose};
use nalgebra::{Cholesky, Matrix3, SMatrix, SVector, Vector3};

/// One joint and the link it carries, in the oracle's own representation.
#[derive(Clone, Copy, Debug)]
struct Body {
    parent: Option<usize>,
    prismatic: bool,
    /// Joint frame in the parent link frame.
    before_r: Matrix3<f64>,
    before_p: Vector3<f64>,
    /// Unit axis in the joint frame.
    axis: Vector3<f64>,
    offset: f64,
    /// Link frame in the moved joint frame.
    after_r: Matrix3<f64>,
    after_p: Vector3<f64>,
    mass: f64,
    /// Centre of mass in the link frame.
    com: Vector3<f64>,
    /// Inertia about the centre of mass, link axes.
    inertia: Matrix3<f64>,
    viscous: f64,
    coulomb: f64,
}

/// World-frame geometry of every link at one configuration.
#[derive(Clone, Copy, Debug)]
struct Frames<const N: usize> {
    /// Link frame orientation.
    rot: [Matrix3<f64>; N],
    /// Link frame origin.
    pos: [Vector3<f64>; N],
    /// Joint axis (unit).
    z: [Vector3<f64>; N],
    /// A point on the joint axis (the joint frame origin).
    o: [Vector3<f64>; N],
    /// Centre of mass.
    c: [Vector3<f64>; N],
    /// Inertia about the centre of mass, world axes.
    iw: [Matrix3<f64>; N],
}

/// Velocities and accelerations of every link.
#[derive(Clone, Copy, Debug)]
struct Motion<const N: usize> {
    w: [Vector3<f64>; N],
    dw: [Vector3<f64>; N],
    /// Velocity of the centre of mass.
    v: [Vector3<f64>; N],
    /// Acceleration of the centre of mass (including the fictitious base acceleration `-g`).
    a: [Vector3<f64>; N],
}

/// Independent numeric rigid-body dynamics for a mechanism of `N` joints.
#[derive(Clone, Debug)]
pub struct Oracle<const N: usize> {
    bodies: [Body; N],
    /// Joint indices ordered so that every parent precedes its children.
    order: [usize; N],
    gravity: Vector3<f64>,
    /// Named frames: the carrying joint's link (`None`: the base) and the fixed origin in it.
    named: Vec<(Option<usize>, Matrix3<f64>, Vector3<f64>)>,
}

fn pose(p: &Pose) -> (Matrix3<f64>, Vector3<f64>) {
    (
        Matrix3::from_fn(|i, j| p.rotation[i][j]),
        Vector3::new(p.translation[0], p.translation[1], p.translation[2]),
    )
}

/// `[a]×`, the cross-product matrix.
fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Rotation by `angle` about the unit `axis` (Rodrigues).
fn axis_angle(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    let k = skew(axis);
    Matrix3::identity() * c + k * s + axis * axis.transpose() * (1.0 - c)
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

impl<const N: usize> Oracle<N> {
    /// Builds the oracle. Fails when the model does not have exactly `N` joints, when a parent
    /// index is out of range or the parents form a cycle, or when an axis is not a unit vector.
    pub fn new(model: &NumericModel) -> Result<Self, String> {
        if model.joints.len() != N {
            return Err(format!(
                "model `{}` has {} joints, the oracle was instantiated for {}",
                model.name,
                model.joints.len(),
                N
            ));
        }
        let mut bodies = Vec::with_capacity(N);
        for (i, j) in model.joints.iter().enumerate() {
            if let Some(p) = j.parent {
                if p >= N || p == i {
                    return Err(format!("joint `{}`: invalid parent index {p}", j.name));
                }
            }
            let axis = Vector3::new(j.axis[0], j.axis[1], j.axis[2]);
            if (axis.norm() - 1.0).abs() > 1e-9 {
                return Err(format!(
                    "joint `{}`: axis {:?} is not a unit vector (norm {})",
                    j.name,
                    j.axis,
                    axis.norm()
                ));
            }
            let (before_r, before_p) = pose(&j.before);
            let (after_r, after_p) = pose(&j.after);
            let l = &j.link;
            bodies.push(Body {
                parent: j.parent,
                prismatic: matches!(j.kind, JointKind::Prismatic),
                before_r,
                before_p,
                axis,
                offset: j.offset,
                after_r,
                after_p,
                mass: l.mass,
                com: Vector3::new(l.com[0], l.com[1], l.com[2]),
                inertia: Matrix3::from_fn(|r, c| l.inertia[r][c]),
                viscous: j.viscous,
                coulomb: j.coulomb,
            });
        }
        // Depth of each joint in the tree; a chain longer than N means a cycle.
        let mut depth = vec![0usize; N];
        for (i, d) in depth.iter_mut().enumerate() {
            let mut k = i;
            while let Some(p) = bodies[k].parent {
                *d += 1;
                if *d > N {
                    return Err(format!(
                        "joint `{}`: the parent chain has a cycle",
                        model.joints[i].name
                    ));
                }
                k = p;
            }
        }
        let mut order_v: Vec<usize> = (0..N).collect();
        order_v.sort_by_key(|&i| depth[i]);
        let mut named = Vec::with_capacity(model.frames.len());
        for f in &model.frames {
            if f.joint.is_some_and(|j| j >= N) {
                return Err(format!("frame `{}`: invalid joint index", f.name));
            }
            let (r, p) = pose(&f.origin);
            named.push((f.joint, r, p));
        }
        let bodies: [Body; N] = bodies.try_into().expect("length checked");
        let order: [usize; N] = order_v.try_into().expect("length checked");
        Ok(Oracle {
            bodies,
            order,
            gravity: Vector3::new(model.gravity[0], model.gravity[1], model.gravity[2]),
            named,
        })
    }

    /// Gravitational acceleration in base coordinates.
    pub fn gravity_vector(&self) -> Vector3<f64> {
        self.gravity
    }

    /// World-frame geometry at `q`.
    fn frames(&self, q: &SVector<f64, N>) -> Frames<N> {
        let zero = Vector3::zeros();
        let mut f = Frames {
            rot: [Matrix3::identity(); N],
            pos: [zero; N],
            z: [zero; N],
            o: [zero; N],
            c: [zero; N],
            iw: [Matrix3::zeros(); N],
        };
        for &i in &self.order {
            let b = &self.bodies[i];
            let (rp, pp) = match b.parent {
                Some(p) => (f.rot[p], f.pos[p]),
                None => (Matrix3::identity(), zero),
            };
            // Joint frame before the motion.
            let rj = rp * b.before_r;
            let pj = pp + rp * b.before_p;
            let s = q[i] + b.offset;
            // Joint frame after the motion.
            let (rm, pm) = if b.prismatic {
                (rj, pj + rj * (b.axis * s))
            } else {
                (rj * axis_angle(&b.axis, s), pj)
            };
            let r = rm * b.after_r;
            f.rot[i] = r;
            f.pos[i] = pm + rm * b.after_p;
            f.z[i] = rj * b.axis;
            f.o[i] = pj;
            f.c[i] = f.pos[i] + r * b.com;
            f.iw[i] = r * b.inertia * r.transpose();
        }
        f
    }

    /// Outward recursion: link velocities and accelerations, the base accelerating at `a0`.
    fn motion(
        &self,
        f: &Frames<N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
        a0: Vector3<f64>,
    ) -> Motion<N> {
        let zero = Vector3::zeros();
        let mut m = Motion {
            w: [zero; N],
            dw: [zero; N],
            v: [zero; N],
            a: [zero; N],
        };
        for &i in &self.order {
            let b = &self.bodies[i];
            // Parent angular motion and the motion of a reference point `pr` of the parent.
            let (wp, dwp, pr, vp, ap) = match b.parent {
                Some(p) => (m.w[p], m.dw[p], f.c[p], m.v[p], m.a[p]),
                None => (zero, zero, zero, zero, a0),
            };
            let z = f.z[i];
            if b.prismatic {
                // The child's COM slides along z, fixed in the parent (Coriolis 2 ω × v_rel).
                let d = f.c[i] - pr;
                m.w[i] = wp;
                m.dw[i] = dwp;
                m.v[i] = vp + wp.cross(&d) + z * qd[i];
                m.a[i] = ap
                    + dwp.cross(&d)
                    + wp.cross(&wp.cross(&d))
                    + wp.cross(&z) * (2.0 * qd[i])
                    + z * qdd[i];
            } else {
                // The joint point lies on the axis: it moves with parent and child alike.
                let d = f.o[i] - pr;
                let vo = vp + wp.cross(&d);
                let ao = ap + dwp.cross(&d) + wp.cross(&wp.cross(&d));
                let w = wp + z * qd[i];
                let dw = dwp + z * qdd[i] + wp.cross(&z) * qd[i];
                let r = f.c[i] - f.o[i];
                m.w[i] = w;
                m.dw[i] = dw;
                m.v[i] = vo + w.cross(&r);
                m.a[i] = ao + dw.cross(&r) + w.cross(&w.cross(&r));
            }
        }
        m
    }

    /// Newton–Euler with an arbitrary gravity vector (base coordinates), without friction.
    pub fn rnea(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
        gravity: &Vector3<f64>,
    ) -> SVector<f64, N> {
        let f = self.frames(q);
        let m = self.motion(&f, qd, qdd, -gravity);
        // Net force and moment about the world origin on each subtree.
        let mut force = [Vector3::zeros(); N];
        let mut moment = [Vector3::zeros(); N];
        for &i in &self.order {
            let b = &self.bodies[i];
            let fi = m.a[i] * b.mass;
            let iw = f.iw[i];
            let ni = iw * m.dw[i] + m.w[i].cross(&(iw * m.w[i]));
            force[i] = fi;
            moment[i] = ni + f.c[i].cross(&fi);
        }
        let mut tau = SVector::<f64, N>::zeros();
        for &i in self.order.iter().rev() {
            let b = &self.bodies[i];
            let (fi, ni) = (force[i], moment[i]);
            tau[i] = if b.prismatic {
                f.z[i].dot(&fi)
            } else {
                // Moment about the joint point.
                f.z[i].dot(&(ni - f.o[i].cross(&fi)))
            };
            if let Some(p) = b.parent {
                force[p] += fi;
                moment[p] += ni;
            }
        }
        tau
    }

    /// World pose (orientation, origin) of each link frame.
    pub fn link_poses(&self, q: &SVector<f64, N>) -> [(Matrix3<f64>, Vector3<f64>); N] {
        let f = self.frames(q);
        let mut out = [(Matrix3::identity(), Vector3::zeros()); N];
        for (i, o) in out.iter_mut().enumerate() {
            *o = (f.rot[i], f.pos[i]);
        }
        out
    }

    /// World pose of each named frame: its link's pose composed with the fixed origin.
    pub fn named_frame_poses(&self, q: &SVector<f64, N>) -> Vec<(Matrix3<f64>, Vector3<f64>)> {
        let f = self.frames(q);
        (self.named.iter())
            .map(|(j, r, p)| match j {
                Some(i) => (f.rot[*i] * r, f.pos[*i] + f.rot[*i] * p),
                None => (*r, *p),
            })
            .collect()
    }

    /// World position of each link's centre of mass.
    pub fn com_positions(&self, q: &SVector<f64, N>) -> [Vector3<f64>; N] {
        self.frames(q).c
    }

    /// Rigid-body inverse dynamics `M qdd + C qd + G`, without friction.
    pub fn inverse_dynamics(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        self.rnea(q, qd, qdd, &self.gravity)
    }

    /// Joint-space inertia matrix by the composite-rigid-body algorithm.
    pub fn mass_matrix(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        let f = self.frames(q);
        // Composite of each subtree: mass, first moment and inertia about the world origin.
        let mut mc = [0.0; N];
        let mut hc = [Vector3::zeros(); N];
        let mut ic = [Matrix3::zeros(); N];
        for i in 0..N {
            let m = self.bodies[i].mass;
            let c = f.c[i];
            mc[i] = m;
            hc[i] = c * m;
            ic[i] = f.iw[i] + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * m;
        }
        for &i in self.order.iter().rev() {
            if let Some(p) = self.bodies[i].parent {
                mc[p] += mc[i];
                hc[p] += hc[i];
                ic[p] += ic[i];
            }
        }
        let mut mm = SMatrix::<f64, N, N>::zeros();
        for i in 0..N {
            let z = f.z[i];
            // Rate of momentum of composite i under a unit acceleration of joint i, at rest:
            // linear `l`, angular about the world origin `h`.
            let (l, h) = if self.bodies[i].prismatic {
                (z * mc[i], hc[i].cross(&z))
            } else {
                let o = f.o[i];
                (
                    z.cross(&(hc[i] - o * mc[i])),
                    ic[i] * z - hc[i].cross(&z.cross(&o)),
                )
            };
            // Transmitted through joint i and every ancestor joint j.
            let mut j = Some(i);
            while let Some(k) = j {
                let v = if self.bodies[k].prismatic {
                    f.z[k].dot(&l)
                } else {
                    f.z[k].dot(&(h - f.o[k].cross(&l)))
                };
                mm[(k, i)] = v;
                mm[(i, k)] = v;
                j = self.bodies[k].parent;
            }
        }
        mm
    }

    /// Gravity torques `G(q)`.
    pub fn gravity(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        let z = SVector::<f64, N>::zeros();
        self.rnea(q, &z, &z, &self.gravity)
    }

    /// Coriolis and centrifugal torques `C(q, qd) qd`.
    pub fn coriolis(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        let z = SVector::<f64, N>::zeros();
        self.rnea(q, qd, &z, &Vector3::zeros())
    }

    /// Joint friction `viscous · qd + coulomb · sign(qd)`, `sign(0) = 0`.
    pub fn friction(&self, qd: &SVector<f64, N>) -> SVector<f64, N> {
        SVector::<f64, N>::from_fn(|i, _| {
            let b = &self.bodies[i];
            b.viscous * qd[i] + b.coulomb * sign(qd[i])
        })
    }

    /// Kinetic energy `Σ ½ m v_c² + ½ ωᵀ I ω` from the link velocities.
    pub fn kinetic_energy(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> f64 {
        let f = self.frames(q);
        let z = SVector::<f64, N>::zeros();
        let m = self.motion(&f, qd, &z, Vector3::zeros());
        let mut t = 0.0;
        for i in 0..N {
            let w = m.w[i];
            t += 0.5 * self.bodies[i].mass * m.v[i].norm_squared() + 0.5 * w.dot(&(f.iw[i] * w));
        }
        t
    }

    /// Potential energy `-Σ m gᵀ c` (zero with every centre of mass at the base origin).
    pub fn potential_energy(&self, q: &SVector<f64, N>) -> f64 {
        let f = self.frames(q);
        let mut v = 0.0;
        for i in 0..N {
            v -= self.bodies[i].mass * self.gravity.dot(&f.c[i]);
        }
        v
    }

    /// Total mechanical energy.
    pub fn total_energy(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> f64 {
        self.kinetic_energy(q, qd) + self.potential_energy(q)
    }

    /// `qdd` from `M qdd = tau - C qd - G - F`, or `None` if `M` is not positive definite.
    pub fn try_forward_dynamics(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau: &SVector<f64, N>,
    ) -> Option<SVector<f64, N>> {
        let zero = SVector::<f64, N>::zeros();
        // C qd + G in one Newton–Euler pass.
        let bias = self.rnea(q, qd, &zero, &self.gravity);
        let rhs = tau - bias - self.friction(qd);
        Cholesky::new(self.mass_matrix(q)).map(|ch| ch.solve(&rhs))
    }

    /// `qdd` from `M qdd = tau - C qd - G - F`.
    ///
    /// # Panics
    /// If the mass matrix is not positive definite (e.g. a joint that moves no mass).
    pub fn forward_dynamics(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        self.try_forward_dynamics(q, qd, tau)
            .expect("mass matrix is not positive definite")
    }
}
