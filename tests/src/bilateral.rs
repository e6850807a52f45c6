//! Bilateral master–slave control (33)–(35) and haptic motion reproduction (36)–(37) on two
//! simulated 1-DOF devices (`iqv_runtime::smc::bilateral`, `iqv_runtime::smc::reproduction`).
//!
//! The plant, written here and unknown to the controller beyond the nominal inertias:
//! ```text
//! a_m ẍ_m = τ_m − f_h − b_m ẋ_m − F_m tanh(ẋ_m / v₀)
//! a_s ẍ_s = τ_s − f_e − b_s ẋ_s − F_s tanh(ẋ_s / v₀)
//! f_h = d_h (ẋ_m − ẋ_op) + k_h (x_m − x_op)                    (operator: spring-damper to x_op(t))
//! f_e = max(0, d_e ẋ_s + k_e (x_s − x_e)) if x_s > x_e, else 0   (a wall, touched only when penetrated)
//! ```
//! The operator's hand `x_op(t)` moves from 0 through the wall at `x_e` and back; the control is
//! sampled (τ held over each sample, RK4 substeps). [`demo`] runs the bilateral session, records
//! the slave, replays the recording on the slave alone and returns the logs for plotting.

use iqv_runtime::control::{ControlError, Index};
use iqv_runtime::nalgebra::{Vector1, Vector2, Vector4};
use iqv_runtime::smc::bilateral::{BilateralManifold, BilateralTask, Motion, SpringDamper};
use iqv_runtime::smc::law::{Convergence, SlidingLaw};
use iqv_runtime::smc::observer::{Discretization, Observer};
use iqv_runtime::smc::reproduction::{
    nominal_gain, RecordError, Recorder, Recording, ReplayTask, Sample,
};
use iqv_runtime::smc::InvalidGain;

/// What can stop a demo run.
#[derive(Debug, thiserror::Error)]
pub enum DemoError {
    #[error("control: {0}")]
    Control(ControlError),
    #[error("{0}")]
    Gain(InvalidGain),
    #[error("recording: {0}")]
    Record(RecordError),
}

impl From<ControlError> for DemoError {
    fn from(e: ControlError) -> Self {
        DemoError::Control(e)
    }
}

impl From<InvalidGain> for DemoError {
    fn from(e: InvalidGain) -> Self {
        DemoError::Gain(e)
    }
}

impl From<RecordError> for DemoError {
    fn from(e: RecordError) -> Self {
        DemoError::Record(e)
    }
}

/// A 1-DOF device: mass, viscous friction and Coulomb friction smoothed by `tanh(v / v₀)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Device {
    pub mass: f64,
    pub viscous: f64,
    pub coulomb: f64,
    pub v0: f64,
}

impl Device {
    /// The friction force `b v + F tanh(v / v₀)`.
    pub fn friction(&self, v: f64) -> f64 {
        self.viscous * v + self.coulomb * (v / self.v0).tanh()
    }
}

/// The environment of the slave.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wall {
    /// Surface position `x_e`.
    pub x_e: f64,
    /// True contact damping `d_e` and stiffness `k_e`.
    pub contact: SpringDamper,
    /// Contact only when penetrated (`x_s > x_e`, and never pulling); otherwise the slave is
    /// attached to `x_e` by the spring-damper at all times.
    pub unilateral: bool,
}

impl Wall {
    /// `f_e` at slave state `(x, ẋ)`.
    pub fn force(&self, x: f64, xd: f64) -> f64 {
        let f = self.contact.force(x - self.x_e, xd);
        if !self.unilateral {
            f
        } else if x > self.x_e {
            f.max(0.0)
        } else {
            0.0
        }
    }

    /// Whether the slave touches the wall.
    pub fn in_contact(&self, x: f64, xd: f64) -> bool {
        self.force(x, xd) > 0.0 || (!self.unilateral && x > self.x_e)
    }
}

/// How the controller forms `σ_b`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Form {
    /// `σ_b2 = k_f (f_h + f_e)` from the measured forces.
    #[default]
    Measured,
    /// `σ_b = J_b q̇ + C_b q + ξ(x_op, x_e)` from the nominal contact models (34).
    Model,
}

/// A bilateral session: devices, operator, wall, controller gains and timing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scenario {
    pub master: Device,
    pub slave: Device,
    /// Nominal inertias `[â_m, â_s]`.
    pub nominal: Vector2<f64>,
    /// True operator contact `d_h`, `k_h`.
    pub operator: SpringDamper,
    pub wall: Wall,
    /// The manifold (its contacts are the controller's nominal ones).
    pub manifold: BilateralManifold,
    pub rho: f64,
    /// Observer bandwidth (rad/s).
    pub l: f64,
    /// Control sample time and RK4 substeps per sample.
    pub t_sample: f64,
    pub substeps: usize,
    pub t_end: f64,
    /// Operator excursion: `x_op` moves 0 → `reach` over [0.2, 1.0] s, holds to 2.0 s and returns
    /// to 0 over [2.0, 2.8] s.
    pub reach: f64,
    pub form: Form,
}

fn smoothstep(s: f64) -> (f64, f64) {
    let s = s.clamp(0.0, 1.0);
    (
        s * s * s * (10.0 - 15.0 * s + 6.0 * s * s),
        30.0 * s * s * (1.0 - s) * (1.0 - s),
    )
}

impl Scenario {
    /// The default session: mismatched masses (nominal 0.5 and 0.7 kg, true 0.6 and 0.9 kg),
    /// friction on both devices, a 500 N/m hand, a 5000 N/m wall at 40 mm reached by a 60 mm
    /// excursion of the operator.
    pub fn standard() -> Self {
        let operator = SpringDamper::new(15.0, 500.0).expect("valid");
        let wall = SpringDamper::new(40.0, 5000.0).expect("valid");
        // Nominal contacts of the controller: both dampings off by 25–33 %.
        let nominal_operator = SpringDamper::new(20.0, 500.0).expect("valid");
        let nominal_wall = SpringDamper::new(50.0, 5000.0).expect("valid");
        Scenario {
            master: Device {
                mass: 0.6,
                viscous: 2.0,
                coulomb: 0.8,
                v0: 5e-3,
            },
            slave: Device {
                mass: 0.9,
                viscous: 3.0,
                coulomb: 1.2,
                v0: 5e-3,
            },
            nominal: Vector2::new(0.5, 0.7),
            operator,
            wall: Wall {
                x_e: 0.04,
                contact: wall,
                unilateral: true,
            },
            manifold: BilateralManifold::new(40.0, 0.01, nominal_operator, nominal_wall)
                .expect("valid"),
            rho: 60.0,
            l: 1000.0,
            t_sample: 2e-4,
            substeps: 4,
            t_end: 3.5,
            reach: 0.06,
            form: Form::Measured,
        }
    }

    /// The operator's hand `(x_op, ẋ_op)` at `t`.
    pub fn operator_motion(&self, t: f64) -> Motion {
        let (a, da) = smoothstep((t - 0.2) / 0.8);
        let (b, db) = smoothstep((t - 2.0) / 0.8);
        Motion::new(self.reach * (a - b), self.reach * (da - db) / 0.8)
    }

    /// `f_h` at master state `(x, ẋ)` and time `t`.
    pub fn hand_force(&self, t: f64, x: f64, xd: f64) -> f64 {
        let op = self.operator_motion(t);
        self.operator.force(x - op.x, xd - op.xd)
    }

    /// The plant's state derivative for the held torques.
    fn rate(&self, t: f64, s: &Vector4<f64>, tau: &Vector2<f64>) -> Vector4<f64> {
        let f_h = self.hand_force(t, s[0], s[1]);
        let f_e = self.wall.force(s[2], s[3]);
        Vector4::new(
            s[1],
            (tau[0] - f_h - self.master.friction(s[1])) / self.master.mass,
            s[3],
            (tau[1] - f_e - self.slave.friction(s[3])) / self.slave.mass,
        )
    }
}

/// One RK4 step of `ṡ = f(t, s)`.
fn rk4<const K: usize>(
    t: f64,
    s: &iqv_runtime::nalgebra::SVector<f64, K>,
    h: f64,
    f: impl Fn(f64, &iqv_runtime::nalgebra::SVector<f64, K>) -> iqv_runtime::nalgebra::SVector<f64, K>,
) -> iqv_runtime::nalgebra::SVector<f64, K> {
    let k1 = f(t, s);
    let k2 = f(t + h / 2.0, &(s + k1 * (h / 2.0)));
    let k3 = f(t + h / 2.0, &(s + k2 * (h / 2.0)));
    let k4 = f(t + h, &(s + k3 * h));
    s + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0)
}

/// The samples of a bilateral session.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BilateralLog {
    pub t: Vec<f64>,
    pub x_op: Vec<f64>,
    pub x_m: Vec<f64>,
    pub x_s: Vec<f64>,
    pub v_s: Vec<f64>,
    pub f_h: Vec<f64>,
    pub f_e: Vec<f64>,
    pub tau_m: Vec<f64>,
    pub tau_s: Vec<f64>,
    /// `σ_b` as the controller formed it.
    pub sigma: Vec<[f64; 2]>,
    pub contact: Vec<bool>,
}

impl BilateralLog {
    /// The maximal time intervals with the slave in contact.
    pub fn contact_intervals(&self) -> Vec<(f64, f64)> {
        crate::intervals(&self.t, &self.contact)
    }

    /// The position error `x_s − x_m`.
    pub fn position_error(&self) -> Vec<f64> {
        self.x_s.iter().zip(&self.x_m).map(|(s, m)| s - m).collect()
    }

    /// The force sum `f_h + f_e`.
    pub fn force_sum(&self) -> Vec<f64> {
        self.f_h.iter().zip(&self.f_e).map(|(h, e)| h + e).collect()
    }
}

/// The bilateral controller of a scenario.
pub fn bilateral_task(sc: &Scenario) -> Result<BilateralTask, DemoError> {
    let law = SlidingLaw::new(Convergence::Linear { rho: sc.rho })?;
    let obs = Observer::new(Vector2::repeat(sc.l), Discretization::ZeroOrderHold)?;
    Ok(BilateralTask::new(sc.manifold, sc.nominal, law, obs)?)
}

/// Runs a bilateral session from rest at the origin.
pub fn run_bilateral(sc: &Scenario) -> Result<BilateralLog, DemoError> {
    let mut task = bilateral_task(sc)?;
    let steps = (sc.t_end / sc.t_sample).round() as usize;
    let h = sc.t_sample / sc.substeps as f64;
    let mut s = Vector4::zeros();
    let mut log = BilateralLog::default();
    for k in 0..=steps {
        let t = k as f64 * sc.t_sample;
        let (q, qd) = (Vector2::new(s[0], s[2]), Vector2::new(s[1], s[3]));
        let f_h = sc.hand_force(t, s[0], s[1]);
        let f_e = sc.wall.force(s[2], s[3]);
        let dt = if k == 0 { 0.0 } else { sc.t_sample };
        let tau = match sc.form {
            Form::Measured => task.step_measured(dt, &q, &qd, f_h, f_e)?,
            Form::Model => task.step_model(
                dt,
                &q,
                &qd,
                &sc.operator_motion(t),
                &Motion::new(sc.wall.x_e, 0.0),
            )?,
        };
        let sigma = task.last().sigma;
        log.t.push(t);
        log.x_op.push(sc.operator_motion(t).x);
        log.x_m.push(s[0]);
        log.x_s.push(s[2]);
        log.v_s.push(s[3]);
        log.f_h.push(f_h);
        log.f_e.push(f_e);
        log.tau_m.push(tau[0]);
        log.tau_s.push(tau[1]);
        log.sigma.push([sigma[0], sigma[1]]);
        log.contact.push(sc.wall.in_contact(s[2], s[3]));
        for j in 0..sc.substeps {
            let tj = t + j as f64 * h;
            s = rk4(tj, &s, h, |t, s| sc.rate(t, s, &tau));
        }
        if let Some(i) = s.iter().position(|v| !v.is_finite()) {
            return Err(ControlError::NonFiniteValue {
                quantity: "simulated device state",
                index: Index::Row(i),
                value: s[i],
            }
            .into());
        }
    }
    Ok(log)
}

/// Replay settings: manifold weights and controller of (36).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReplaySettings {
    /// Slope `c_bx` of the recorded `σ_bx^rec`.
    pub c_bx: f64,
    pub k: f64,
    pub h: f64,
    pub rho: f64,
    pub l: f64,
    /// The wall of the replay (the recording's, or a moved one).
    pub wall: Wall,
}

impl ReplaySettings {
    /// `c_bx = 30`, `k = 2`, `h = 0.005` (`k h = 0.01` m/(N s); `k ≠ 1` separates the general
    /// sliding dynamics (37) from the print's), ρ = 60, `l = 1000`, the scenario's wall.
    pub fn standard(sc: &Scenario) -> Self {
        ReplaySettings {
            c_bx: 30.0,
            k: 2.0,
            h: 0.005,
            rho: 60.0,
            l: 1000.0,
            wall: sc.wall,
        }
    }
}

/// A replay next to its recording.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReplayLog {
    pub t: Vec<f64>,
    pub x_rec: Vec<f64>,
    pub x_rep: Vec<f64>,
    pub f_rec: Vec<f64>,
    pub f_rep: Vec<f64>,
    pub sigma: Vec<f64>,
    pub contact: Vec<bool>,
}

/// Records the slave of a bilateral log into a caller-side buffer (the runtime's [`Recorder`]).
pub fn record(log: &BilateralLog, c_bx: f64) -> Result<Vec<Sample>, DemoError> {
    let mut buf = vec![Sample::default(); log.t.len()];
    let mut rec = Recorder::new(&mut buf, c_bx)?;
    for i in 0..log.t.len() {
        rec.push(log.t[i], log.x_s[i], log.v_s[i], log.f_e[i])?;
    }
    let n = rec.len();
    buf.truncate(n);
    Ok(buf)
}

/// Replays the slave of `log` on the slave device alone (no operator), from the recording's
/// initial state.
pub fn replay(
    sc: &Scenario,
    log: &BilateralLog,
    set: &ReplaySettings,
) -> Result<ReplayLog, DemoError> {
    let samples = record(log, set.c_bx)?;
    let recording = Recording::new(&samples, set.c_bx)?;
    let k_rep = nominal_gain(
        sc.nominal[1],
        set.k,
        set.h,
        sc.manifold.environment().damping(),
    );
    let law = SlidingLaw::new(Convergence::Linear { rho: set.rho })?;
    let obs = Observer::new(Vector1::new(set.l), Discretization::ZeroOrderHold)?;
    let mut task = ReplayTask::new(set.k, set.h, k_rep, law, obs)?;
    let h = sc.t_sample / sc.substeps as f64;
    let mut s = Vector2::new(log.x_s[0], log.v_s[0]);
    let mut out = ReplayLog::default();
    let dev = sc.slave;
    let wall = set.wall;
    for (k, &t) in log.t.iter().enumerate() {
        let f_e = wall.force(s[0], s[1]);
        let dt = if k == 0 { 0.0 } else { t - log.t[k - 1] };
        let tau = task.step(dt, t, &recording, s[0], s[1], f_e)?;
        out.t.push(t);
        out.x_rec.push(log.x_s[k]);
        out.x_rep.push(s[0]);
        out.f_rec.push(log.f_e[k]);
        out.f_rep.push(f_e);
        out.sigma.push(task.last().sigma[0]);
        out.contact.push(wall.in_contact(s[0], s[1]));
        for j in 0..sc.substeps {
            let tj = t + j as f64 * h;
            s = rk4(tj, &s, h, |_, s| {
                Vector2::new(
                    s[1],
                    (tau - wall.force(s[0], s[1]) - dev.friction(s[1])) / dev.mass,
                )
            });
        }
        if let Some(i) = s.iter().position(|v| !v.is_finite()) {
            return Err(ControlError::NonFiniteValue {
                quantity: "simulated device state",
                index: Index::Row(i),
                value: s[i],
            }
            .into());
        }
    }
    Ok(out)
}

/// The bilateral session and its replay, for tests and figures.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Demo {
    pub bilateral: BilateralLog,
    pub replay: ReplayLog,
}

/// Runs [`Scenario::standard`] and replays its slave with [`ReplaySettings::standard`].
pub fn demo() -> Result<Demo, DemoError> {
    let sc = Scenario::standard();
    let bilateral = run_bilateral(&sc)?;
    let replay = replay(&sc, &bilateral, &ReplaySettings::standard(&sc))?;
    Ok(Demo { bilateral, replay })
}

/// Bilateral control with scaled position and force (§4: "bilateral control with scaling
/// position and force … can be solved in the same way"): the slave moves `α` times the master
/// and the operator feels `β` times the environment force, `x_s = α x_m`, `f_h + β f_e = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scaling {
    pub alpha: f64,
    pub beta: f64,
}

impl Scaling {
    /// `α = 0.5`, `β = 3` (micromanipulation-like: motion scaled down, force scaled up) \[R\].
    pub const STANDARD: Scaling = Scaling {
        alpha: 0.5,
        beta: 3.0,
    };
}

impl Scenario {
    /// [`Scenario::standard`] with the manifold scaled by `s` and the wall moved to 20 mm, so
    /// that the operator's 60 mm excursion (30 mm at the slave) reaches it.
    pub fn scaled(s: Scaling) -> Result<Self, DemoError> {
        let mut sc = Scenario::standard();
        sc.manifold = sc.manifold.with_scaling(s.alpha, s.beta)?;
        sc.wall.x_e = 0.02;
        Ok(sc)
    }

    /// The master's static position in the hold phase (`x_op = reach`, at rest) where the
    /// scaled force balance `f_h + β f_e = 0` holds with the slave at `α x_m` in contact:
    /// `k_h (x − reach) + β k_e (α x − x_e) = 0` (true contacts).
    pub fn scaled_equilibrium(&self) -> f64 {
        let (alpha, beta) = self.manifold.scaling();
        let (k_h, k_e) = (self.operator.stiffness(), self.wall.contact.stiffness());
        (k_h * self.reach + beta * k_e * self.wall.x_e) / (k_h + beta * alpha * k_e)
    }
}

/// How well a (scaled) session holds its two relations, measured on the devices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScaledErrors {
    /// Largest `|x_s − α x_m|` over the run \[m\].
    pub position: f64,
    /// Largest `|f_h + β f_e|` in contact, 50 ms after each contact switch excluded \[N\].
    pub force: f64,
    /// Largest `β f_e` (the force the operator should feel) \[N\].
    pub peak_force: f64,
    /// Largest `x_m`, `x_s` \[m\] (the ratio shows the scaling).
    pub master_peak: f64,
    pub slave_peak: f64,
}

/// The relations of `log` under scaling `s`.
pub fn scaled_errors(log: &BilateralLog, s: Scaling) -> ScaledErrors {
    let max_abs = |v: &mut dyn Iterator<Item = f64>| v.fold(0.0f64, |a, x| a.max(x.abs()));
    let switches: Vec<f64> = log
        .contact_intervals()
        .iter()
        .flat_map(|&(a, e)| [a, e])
        .collect();
    ScaledErrors {
        position: max_abs(
            &mut log
                .x_s
                .iter()
                .zip(&log.x_m)
                .map(|(xs, xm)| xs - s.alpha * xm),
        ),
        force: max_abs(&mut (0..log.t.len()).filter_map(|i| {
            let settled = log.contact[i] && switches.iter().all(|w| (log.t[i] - w).abs() > 0.05);
            settled.then(|| log.f_h[i] + s.beta * log.f_e[i])
        })),
        peak_force: max_abs(&mut log.f_e.iter().map(|f| s.beta * f)),
        master_peak: max_abs(&mut log.x_m.iter().copied()),
        slave_peak: max_abs(&mut log.x_s.iter().copied()),
    }
}

/// One replay of the moved-wall study: the wall moved by `shift`, force weight `k h`.
#[derive(Clone, Debug, PartialEq)]
pub struct MovedWall {
    /// `x_e^rep − x_e^rec` \[m\].
    pub shift: f64,
    /// The replay manifold's force weight `k h` \[m/(N s)\] (0: position-only replay).
    pub kh: f64,
    /// Mean `f_rep − f_rec` and `x_rep − x_rec` over the hold phase (see [`HOLD`]).
    pub force_error: f64,
    pub position_error: f64,
    /// (37) in the hold phase: `f_rep − f_rec = −K_e Δ c_bx/(c_bx + k h K_e)` (static, linear
    /// contact, contact kept) \[N\].
    pub predicted: f64,
    /// Recorded mean force over the hold phase \[N\].
    pub recorded: f64,
    pub log: ReplayLog,
}

/// The hold phase of [`Scenario::standard`]'s operator, settled: `[1.3, 1.9]` s.
pub const HOLD: (f64, f64) = (1.3, 1.9);

/// Replays the recording of `log` with the wall moved by each of `shifts`, for the force
/// weights `k h` of `khs` (with `k = 2`, `h = kh/2`; `kh = 0` is a position-only replay).
pub fn moved_wall(
    sc: &Scenario,
    log: &BilateralLog,
    shifts: &[f64],
    khs: &[f64],
) -> Result<Vec<MovedWall>, DemoError> {
    let mut out = Vec::new();
    for &kh in khs {
        for &shift in shifts {
            let mut set = ReplaySettings::standard(sc);
            set.h = kh / set.k;
            set.wall.x_e += shift;
            let r = replay(sc, log, &set)?;
            let mean = |f: &dyn Fn(usize) -> f64| {
                let idx: Vec<usize> = (0..r.t.len())
                    .filter(|&i| r.t[i] >= HOLD.0 && r.t[i] <= HOLD.1)
                    .collect();
                idx.iter().map(|&i| f(i)).sum::<f64>() / idx.len().max(1) as f64
            };
            let k_e = sc.wall.contact.stiffness();
            out.push(MovedWall {
                shift,
                kh,
                force_error: mean(&|i| r.f_rep[i] - r.f_rec[i]),
                position_error: mean(&|i| r.x_rep[i] - r.x_rec[i]),
                predicted: -k_e * shift * set.c_bx / (set.c_bx + kh * k_e),
                recorded: mean(&|i| r.f_rec[i]),
                log: r,
            });
        }
    }
    Ok(out)
}
