//! Šabanović & Uzunović's contact experiment, reconstructed (mechanisms.md §8, values \[R\]): a
//! planar 2-link arm (`models/planar2_contact.yaml`) follows a circle that runs through a
//! compliant circular obstacle, under
//!
//! * law (i), observer-based: `f_x = f̂_xλ^eq − ρ M_n σ_xλ − ρ₁ M_n sign(σ_xλ)` on the combined
//!   manifold `σ_xλ = sat(ė + Ce) + Hλ` (32), whose x-row force limit is the x-force
//!   reference: in contact the reference lies inside the obstacle, the motion part saturates
//!   at `−h λ_ref` and sliding regulates `λ_x = λ_ref`, while y (with `h = 0`) keeps tracking;
//! * law (ii), classical: `f_x = −K sign(σ_xλ)` on the same manifold, no observer.
//!
//! The plant differs from the nominal model the controller uses (heavier links: a payload) and
//! has joint friction the controller does not know. The environment is the spring-damper
//! obstacle of [`iqv_runtime::sim::contact`] — the notes' compliant one ([`ContactSetup`]'s
//! default) or a stiff one ([`ContactSetup::stiff`]) — sampled with the controller at
//! `T = 1 ms` and integrated by RK4 at 0.1 ms with the torque held (zero-order hold). A force
//! sensor low-pass and an actuator lag are optional (off by default).
//!
//! The same plant runs the force task (26)–(27) and the hybrid task (28)–(31)
//! ([`run_force_task`], [`run_hybrid_task`]).

use iqv_models::planar2_contact::{Planar2Contact, Planar2ContactParams};
use iqv_runtime::control::{ControlError, Index};
use iqv_runtime::nalgebra::{Matrix2, RowVector2, SVector, Vector1, Vector2};
use iqv_runtime::sim::contact::{CircularObstacle, ContactCounter};
use iqv_runtime::smc::{
    Convergence, Discretization, ForceTask, HybridTask, MotionForceTask, Observer, SlidingLaw,
};
use iqv_runtime::{CoriolisMatrix, Dynamics, TaskMap};
use std::f64::consts::PI;

/// Why a run stopped.
#[derive(Debug, thiserror::Error)]
pub enum ContactError {
    #[error("experiment setup: {0}")]
    Gain(iqv_runtime::smc::InvalidGain),
    #[error("controller or plant: {0}")]
    Control(ControlError),
}

// The runtime's error types are `no_std` (Display, no `Error`), so no `#[from]`.
impl From<iqv_runtime::smc::InvalidGain> for ContactError {
    fn from(e: iqv_runtime::smc::InvalidGain) -> Self {
        ContactError::Gain(e)
    }
}

impl From<ControlError> for ContactError {
    fn from(e: ControlError) -> Self {
        ContactError::Control(e)
    }
}

/// Which control law of the experiment.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Law {
    /// (i): observer-based, linear plus a small sign term.
    Observer,
    /// (ii): classical discontinuous `−K sign(σ)`.
    Classical,
}

impl Law {
    pub fn label(self) -> &'static str {
        match self {
            Law::Observer => "(i) observer-based",
            Law::Classical => "(ii) classical sign",
        }
    }
}

/// The experiment's parameters (the seed gives none of them; mechanisms.md §8 \[R\]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactSetup {
    pub obstacle: CircularObstacle,
    /// Reference circle: centre, radius, period; it starts at its leftmost point.
    pub ref_centre: Vector2<f64>,
    pub ref_radius: f64,
    pub ref_period: f64,
    pub t_end: f64,
    /// Controller sample time and plant sub-steps per sample.
    pub sample: f64,
    pub substeps: usize,
    /// The x-force reference: the x-row force limit of σ_xλ \[N\].
    pub force_ref: f64,
    /// Manifold slopes C, force weight h (x row), reaching gains ρ, ρ₁, observer bandwidth.
    pub c: f64,
    pub h: f64,
    pub rho: f64,
    pub rho1: f64,
    pub observer: f64,
    /// Relay gain K of law (ii) \[N\].
    pub relay: f64,
    /// Time constant of the force sensor's first-order low-pass \[s\] (0: ideal sensor).
    pub force_filter: f64,
    /// Actuator bandwidth: the joint torques follow the command through a first-order lag
    /// with this time constant \[s\] (0: ideal actuators). The unmodelled fast dynamics that
    /// make discontinuous control chatter.
    pub actuator_lag: f64,
    /// Plant: point masses \[kg\] (nominal 1, 1), joint viscous [N m s] and Coulomb [N m]
    /// friction (smoothed over 0.01 rad/s) that the controller does not model.
    pub true_masses: [f64; 2],
    pub viscous: f64,
    pub coulomb: f64,
}

impl Default for ContactSetup {
    fn default() -> Self {
        ContactSetup {
            obstacle: CircularObstacle {
                centre: Vector2::new(0.55, 0.35),
                radius: 0.1,
                stiffness: 2000.0,
                damping: 20.0,
            },
            ref_centre: Vector2::new(0.35, 0.35),
            ref_radius: 0.15,
            ref_period: 4.0,
            t_end: 8.0,
            sample: 1e-3,
            substeps: 10,
            force_ref: 10.0,
            c: 20.0,
            h: 0.01,
            rho: 50.0,
            rho1: 5.0,
            observer: 300.0,
            relay: 20.0,
            force_filter: 0.0,
            actuator_lag: 0.0,
            true_masses: [1.2, 1.3],
            viscous: 0.05,
            coulomb: 0.1,
        }
    }
}

impl ContactSetup {
    /// A stiff obstacle (K_e = 10⁵ N/m, D_e = 150 N s/m, a metal surface rather than a soft
    /// one) with the classical law's gain sized to dominate the equivalent force of an impact
    /// (`M_n H λ̇ ≈ 1.5 · 0.01 · K_e · 0.1 m/s ≈ 150 N` plus the contact force), as classical
    /// sliding-mode design requires: K = 1000 N. The regime where discontinuous control
    /// chatters against the surface.
    pub fn stiff() -> Self {
        let mut s = ContactSetup {
            relay: 1000.0,
            ..ContactSetup::default()
        };
        s.obstacle.stiffness = 1e5;
        s.obstacle.damping = 150.0;
        s
    }

    /// The reference position and velocity at `t`.
    pub fn reference(&self, t: f64) -> (Vector2<f64>, Vector2<f64>) {
        let w = 2.0 * PI / self.ref_period;
        let a = PI + w * t;
        let (s, c) = a.sin_cos();
        (
            self.ref_centre + Vector2::new(c, s) * self.ref_radius,
            Vector2::new(-s, c) * (self.ref_radius * w),
        )
    }
}

/// One run, sampled at the controller's rate.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ContactRun {
    pub t: Vec<f64>,
    pub x: Vec<[f64; 2]>,
    pub x_ref: Vec<[f64; 2]>,
    /// The force the tip exerts on the obstacle (the true `λ`, before the sensor), base x, y.
    pub lambda: Vec<[f64; 2]>,
    pub in_contact: Vec<bool>,
    /// Whether the x-row motion part was saturated (the force limit binding).
    pub force_regulated: Vec<bool>,
    pub sigma: Vec<[f64; 2]>,
    pub tau: Vec<[f64; 2]>,
    pub contacts: ContactCounter,
}

impl ContactRun {
    /// The `[first, last]` sample times of the contact phases.
    pub fn contact_intervals(&self) -> Vec<(f64, f64)> {
        crate::intervals(&self.t, &self.in_contact)
    }
}

/// Inverse kinematics of the arm for a tip position, on the branch `q2 ∈ [0, π]`.
pub fn inverse_kinematics(p: &Planar2ContactParams, x: Vector2<f64>) -> Vector2<f64> {
    let c2 = (x.norm_squared() - p.l1 * p.l1 - p.l2 * p.l2) / (2.0 * p.l1 * p.l2);
    let q2 = c2.clamp(-1.0, 1.0).acos();
    let q1 = x[1].atan2(x[0]) - (p.l2 * q2.sin()).atan2(p.l1 + p.l2 * q2.cos());
    Vector2::new(q1, q2)
}

/// The true arm in contact with the obstacle: heavier than nominal, with joint friction and,
/// optionally, actuator lag; stepped over one controller sample with the torque held.
#[derive(Debug)]
pub struct ContactPlant<'a> {
    pub setup: &'a ContactSetup,
    pub model: Planar2Contact,
    pub q: Vector2<f64>,
    pub qd: Vector2<f64>,
    actuator: Vector2<f64>,
}

impl<'a> ContactPlant<'a> {
    /// The plant of `setup` at rest with its tip at `x0` (elbow up).
    pub fn at_rest(setup: &'a ContactSetup, x0: Vector2<f64>) -> Self {
        let model = Planar2Contact::new(Planar2ContactParams {
            m1: setup.true_masses[0],
            m2: setup.true_masses[1],
            ..Planar2ContactParams::default()
        });
        let q = inverse_kinematics(model.params(), x0);
        ContactPlant {
            setup,
            model,
            q,
            qd: Vector2::zeros(),
            actuator: Vector2::zeros(),
        }
    }

    /// Tip position, velocity and Jacobian.
    pub fn tip(&self) -> (Vector2<f64>, Vector2<f64>, Matrix2<f64>) {
        self.tip_at(&self.q, &self.qd)
    }

    fn tip_at(
        &self,
        q: &Vector2<f64>,
        qd: &Vector2<f64>,
    ) -> (Vector2<f64>, Vector2<f64>, Matrix2<f64>) {
        let map = self.model.tip();
        let j = map.jacobian(q);
        (map.value(q), j * qd, j)
    }

    /// The force the tip exerts on the obstacle now.
    pub fn push(&self) -> Vector2<f64> {
        let (x, xd, _) = self.tip();
        -self.setup.obstacle.force(&x, &xd)
    }

    /// `q̈` under the joint torque `tau` and the contact force.
    fn accel(
        &self,
        q: &Vector2<f64>,
        qd: &Vector2<f64>,
        tau: &Vector2<f64>,
    ) -> Result<Vector2<f64>, ControlError> {
        let s = self.setup;
        let (x, xd, j) = self.tip_at(q, qd);
        let f_env = s.obstacle.force(&x, &xd);
        let (mut m, mut c, mut g) = (Matrix2::zeros(), Matrix2::zeros(), Vector2::zeros());
        self.model
            .joint_space_terms_into(q, qd, &mut m, &mut c, &mut g);
        let friction = qd * s.viscous + qd.map(|v| s.coulomb * (v / 0.01).tanh());
        let rhs = tau + j.transpose() * f_env - c * qd - g - friction;
        m.cholesky()
            .map(|ch| ch.solve(&rhs))
            .ok_or(ControlError::Singular {
                quantity: "plant M(q) (Cholesky)",
                index: Index::Scalar,
                value: f64::NAN,
            })
    }

    /// Advances one controller sample with the commanded torque held (RK4 sub-steps; the
    /// actuator lag, if any, stepped exactly and held within each sub-step).
    pub fn advance(&mut self, tau: &Vector2<f64>) -> Result<(), ControlError> {
        let s = self.setup;
        let h = s.sample / s.substeps as f64;
        for _ in 0..s.substeps {
            let torque = if s.actuator_lag > 0.0 {
                let a = (-h / s.actuator_lag).exp();
                self.actuator = self.actuator * a + tau * (1.0 - a);
                self.actuator
            } else {
                *tau
            };
            let (q, qd) = (self.q, self.qd);
            let k1 = self.accel(&q, &qd, &torque)?;
            let v2 = qd + k1 * (h / 2.0);
            let k2 = self.accel(&(q + qd * (h / 2.0)), &v2, &torque)?;
            let v3 = qd + k2 * (h / 2.0);
            let k3 = self.accel(&(q + v2 * (h / 2.0)), &v3, &torque)?;
            let v4 = qd + k3 * h;
            let k4 = self.accel(&(q + v3 * h), &v4, &torque)?;
            self.q += (qd + v2 * 2.0 + v3 * 2.0 + v4) * (h / 6.0);
            self.qd += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        }
        for (quantity, v) in [("plant q", &self.q), ("plant qd", &self.qd)] {
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(ControlError::NonFiniteValue {
                    quantity,
                    index: Index::Joint(i),
                    value: v[i],
                });
            }
        }
        Ok(())
    }
}

/// The force sensor: a first-order low-pass of the true push, sampled.
#[derive(Debug)]
pub struct ForceSensor {
    decay: f64,
    value: Option<Vector2<f64>>,
}

impl ForceSensor {
    pub fn new(setup: &ContactSetup) -> Self {
        let decay = if setup.force_filter > 0.0 {
            (-setup.sample / setup.force_filter).exp()
        } else {
            0.0
        };
        ForceSensor { decay, value: None }
    }

    /// The reading for the true force `push` at this sample.
    pub fn read(&mut self, push: Vector2<f64>) -> Vector2<f64> {
        let v = match self.value {
            None => push,
            Some(v) => v * self.decay + push * (1.0 - self.decay),
        };
        self.value = Some(v);
        v
    }
}

/// Runs the contact experiment under `law`.
pub fn run_contact(setup: &ContactSetup, law: Law) -> Result<ContactRun, ContactError> {
    let nominal = Planar2Contact::default();
    let convergence = match law {
        Law::Observer => Convergence::LinearPlusSign {
            rho: setup.rho,
            rho1: setup.rho1,
        },
        Law::Classical => Convergence::Relay {
            gain: Vector2::repeat(setup.relay),
        },
    };
    let observer = Observer::new(
        Vector2::repeat(setup.observer),
        Discretization::ZeroOrderHold,
    )?;
    // H = diag(h, 0): y stays a pure motion row [R]; the x-row force limit is the reference.
    let mut task = MotionForceTask::<2, 2>::new(
        Vector2::repeat(setup.c),
        Vector2::new(setup.h, 0.0),
        SlidingLaw::new(convergence)?,
        observer,
    )
    .and_then(|t| match law {
        // The force limit of (32) is part of the observer-based design; the classical law
        // switches on the plain combined manifold.
        Law::Observer => t.with_force_limits(
            Vector2::repeat(f64::NEG_INFINITY),
            Vector2::new(setup.force_ref, f64::INFINITY),
        ),
        Law::Classical => Ok(t),
    })?;
    let mut plant = ContactPlant::at_rest(setup, setup.reference(0.0).0);
    let mut sensor = ForceSensor::new(setup);
    let steps = (setup.t_end / setup.sample).round() as usize;
    let mut run = ContactRun::default();
    for k in 0..=steps {
        let t = k as f64 * setup.sample;
        let (x, xd, j) = plant.tip();
        let push = plant.push();
        let lambda = sensor.read(push);
        let (xr, xrd) = setup.reference(t);
        let a_n = nominal.mass_matrix(&plant.q);
        let dt = if k == 0 { 0.0 } else { setup.sample };
        let (tau, _) = task.step(
            dt,
            &a_n,
            &j,
            &(x - xr),
            &(xd - xrd),
            &lambda,
            &SVector::zeros(),
        )?;
        let in_contact = setup.obstacle.in_contact(&x);
        run.contacts.record(in_contact);
        run.t.push(t);
        run.x.push([x[0], x[1]]);
        run.x_ref.push([xr[0], xr[1]]);
        run.lambda.push([push[0], push[1]]);
        run.in_contact.push(in_contact);
        run.force_regulated
            .push((task.motion_part()[0] + setup.h * setup.force_ref).abs() < 1e-12);
        let s = task.last().sigma;
        run.sigma.push([s[0], s[1]]);
        run.tau.push([tau[0], tau[1]]);
        if k < steps {
            plant.advance(&tau)?;
        }
    }
    Ok(run)
}

/// What the tests and the report state about a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactSummary {
    pub transitions: usize,
    pub contacts_made: usize,
    /// Largest tracking error ‖x − x_ref‖ in free motion with the reference outside the
    /// obstacle, after the first 0.5 s \[m\].
    pub free_error: f64,
    /// Largest |y − y_ref| in the middle of the contact phases (from 0.1 s after each starts to
    /// 0.1 s before it ends) \[m\].
    pub contact_y_error: f64,
    /// RMS and largest |λ_x − λ_ref| in the middle of the contact phases \[N\], and the number of
    /// such samples.
    pub force_rms: f64,
    pub force_max: f64,
    pub force_samples: usize,
    /// Share of those samples in which the force limit of (32) was binding.
    pub regulated_share: f64,
    /// RMS and largest |λ_y| over the same samples \[N\] (the y-force panels of Figs. 3 and 6:
    /// y has no force reference, `h = 0` on that row; on the frictionless circle λ_y is the
    /// normal force's y-component).
    pub y_force_rms: f64,
    pub y_force_max: f64,
}

/// The summary of `run` (see [`ContactSummary`]).
pub fn summarize(setup: &ContactSetup, run: &ContactRun) -> ContactSummary {
    let intervals = run.contact_intervals();
    // The middle of each contact phase: 0.1 s after it starts and before it ends.
    let settled = |t: f64| intervals.iter().any(|&(a, b)| t >= a + 0.1 && t < b - 0.1);
    let (mut free, mut ey, mut f2, mut fmax) = (0.0f64, 0.0f64, 0.0, 0.0f64);
    let (mut nf, mut nreg) = (0usize, 0usize);
    let (mut fy2, mut fymax) = (0.0, 0.0f64);
    for i in 0..run.t.len() {
        let (x, r) = (run.x[i], run.x_ref[i]);
        let e = ((x[0] - r[0]).powi(2) + (x[1] - r[1]).powi(2)).sqrt();
        let depth = -setup.obstacle.distance(&Vector2::new(r[0], r[1]));
        if !run.in_contact[i] && depth < 0.0 && run.t[i] > 0.5 {
            free = free.max(e);
        }
        if run.in_contact[i] && settled(run.t[i]) {
            ey = ey.max((x[1] - r[1]).abs());
            let df = run.lambda[i][0] - setup.force_ref;
            f2 += df * df;
            fmax = fmax.max(df.abs());
            nf += 1;
            nreg += usize::from(run.force_regulated[i]);
            let fy = run.lambda[i][1];
            fy2 += fy * fy;
            fymax = fymax.max(fy.abs());
        }
    }
    ContactSummary {
        transitions: run.contacts.transitions,
        contacts_made: run.contacts.contacts_made,
        free_error: free,
        contact_y_error: ey,
        force_rms: (f2 / nf.max(1) as f64).sqrt(),
        force_max: fmax,
        force_samples: nf,
        regulated_share: nreg as f64 / nf.max(1) as f64,
        y_force_rms: (fy2 / nf.max(1) as f64).sqrt(),
        y_force_max: fymax,
    }
}

/// A run of the force or hybrid task: time, the regulated force, its reference, the sliding
/// variables and the tip.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TaskRun {
    pub t: Vec<f64>,
    pub force: Vec<f64>,
    pub force_ref: Vec<f64>,
    /// One entry per sliding variable of the task.
    pub sigma: Vec<Vec<f64>>,
    pub x: Vec<[f64; 2]>,
    pub x_ref: Vec<[f64; 2]>,
    pub contacts: ContactCounter,
}

impl TaskRun {
    /// Largest |σ_i| after `t0`, per sliding variable.
    pub fn sigma_band(&self, t0: f64) -> Vec<f64> {
        let mut band = vec![0.0f64; self.sigma.first().map_or(0, Vec::len)];
        for (t, s) in self.t.iter().zip(&self.sigma) {
            if *t >= t0 {
                for (b, v) in band.iter_mut().zip(s) {
                    *b = b.max(v.abs());
                }
            }
        }
        band
    }

    /// Largest |force − reference| after `t0`.
    pub fn force_error(&self, t0: f64) -> f64 {
        self.t
            .iter()
            .zip(self.force.iter().zip(&self.force_ref))
            .filter(|(t, _)| **t >= t0)
            .fold(0.0f64, |m, (_, (f, r))| m.max((f - r).abs()))
    }
}

fn observer_law<const K: usize>(
    setup: &ContactSetup,
) -> Result<(SlidingLaw<K>, Observer<K>), ContactError> {
    Ok((
        SlidingLaw::new(Convergence::Linear { rho: setup.rho })?,
        Observer::new(
            SVector::repeat(setup.observer),
            Discretization::ZeroOrderHold,
        )?,
    ))
}

/// The force task (26)–(27): the tip presses on the obstacle's left side with the normal force
/// `λ_ref(t) = 10 + 3 sin 2t` N, while the secondary force `f₀` (a PD in the task space,
/// projected by `Γ_λᵀ` onto the surface's tangent) holds the contact point's height.
pub fn run_force_task(setup: &ContactSetup, t_end: f64) -> Result<TaskRun, ContactError> {
    let nominal = Planar2Contact::default();
    let (law, obs) = observer_law::<1>(setup)?;
    let mut task = ForceTask::<2, 2, 1>::new(Vector1::new(setup.obstacle.damping), law, obs)?;
    let start = Vector2::new(
        setup.obstacle.centre[0] - setup.obstacle.radius + 0.002,
        setup.obstacle.centre[1],
    );
    let mut plant = ContactPlant::at_rest(setup, start);
    let mut sensor = ForceSensor::new(setup);
    let mut run = TaskRun::default();
    let steps = (t_end / setup.sample).round() as usize;
    for k in 0..=steps {
        let t = k as f64 * setup.sample;
        let (x, xd, j) = plant.tip();
        let push = sensor.read(plant.push());
        // The pushing direction −n (into the obstacle) and the force along it.
        let n = setup.obstacle.normal(&x).ok_or(ControlError::Singular {
            quantity: "obstacle normal (tip at the centre)",
            index: Index::Scalar,
            value: f64::NAN,
        })?;
        let phi_x = RowVector2::new(-n[0], -n[1]);
        let lambda = Vector1::new(push.dot(&-n));
        let lambda_ref = Vector1::new(10.0 + 3.0 * (2.0 * t).sin());
        let a_n = nominal.mass_matrix(&plant.q);
        let singular = |quantity| ControlError::Singular {
            quantity,
            index: Index::Scalar,
            value: f64::NAN,
        };
        let a_inv = a_n.try_inverse().ok_or(singular("nominal A_n"))?;
        let m_n = (j * a_inv * j.transpose())
            .try_inverse()
            .ok_or(singular("J A_n⁻¹ Jᵀ"))?;
        let f0 = m_n * (Vector2::new(0.0, -400.0 * (x[1] - start[1])) - xd * 40.0);
        let dt = if k == 0 { 0.0 } else { setup.sample };
        let tau = task.step(dt, &a_n, &j, &phi_x, &lambda, &lambda_ref, &f0)?;
        run.contacts.record(setup.obstacle.in_contact(&x));
        run.t.push(t);
        run.force.push(lambda[0]);
        run.force_ref.push(lambda_ref[0]);
        run.sigma.push(vec![task.last().sigma[0]]);
        run.x.push([x[0], x[1]]);
        run.x_ref.push([start[0], start[1]]);
        if k < steps {
            plant.advance(&tau)?;
        }
    }
    Ok(run)
}

/// Hybrid position/force control (28)–(31): the x row is force controlled against the
/// obstacle's left side (`σ_λf = ė_x + c e_x + hλ_x`, reference 2 cm inside the surface), the
/// y row tracks `y_ref = y_c + 0.02 sin 2t` along it.
pub fn run_hybrid_task(setup: &ContactSetup, t_end: f64) -> Result<TaskRun, ContactError> {
    let nominal = Planar2Contact::default();
    let mut task = HybridTask::<2, 2, 1, 1>::new(
        [0],
        Vector2::repeat(setup.c),
        Vector1::new(setup.h),
        observer_law::<1>(setup)?,
        observer_law::<1>(setup)?,
    )?;
    let c = setup.obstacle.centre;
    let surface = c[0] - setup.obstacle.radius;
    let mut plant = ContactPlant::at_rest(setup, Vector2::new(surface + 0.002, c[1]));
    let mut sensor = ForceSensor::new(setup);
    let mut run = TaskRun::default();
    let steps = (t_end / setup.sample).round() as usize;
    for k in 0..=steps {
        let t = k as f64 * setup.sample;
        let (x, xd, j) = plant.tip();
        let push = sensor.read(plant.push());
        let xr = Vector2::new(surface + 0.02, c[1] + 0.02 * (2.0 * t).sin());
        let xrd = Vector2::new(0.0, 0.04 * (2.0 * t).cos());
        let a_n = nominal.mass_matrix(&plant.q);
        let dt = if k == 0 { 0.0 } else { setup.sample };
        let tau = task.step(dt, &a_n, &j, &(x - xr), &(xd - xrd), &Vector1::new(push[0]))?;
        let (m, f) = task.last();
        run.contacts.record(setup.obstacle.in_contact(&x));
        run.t.push(t);
        // In sliding ė_x + c e_x = −hλ_x: the force the x row asks for.
        let e = x - xr;
        let ed = xd - xrd;
        run.force.push(push[0]);
        run.force_ref.push(-(ed[0] + setup.c * e[0]) / setup.h);
        run.sigma.push(vec![m.sigma[0], f.sigma[0]]);
        run.x.push([x[0], x[1]]);
        run.x_ref.push([xr[0], xr[1]]);
        if k < steps {
            plant.advance(&tau)?;
        }
    }
    Ok(run)
}
