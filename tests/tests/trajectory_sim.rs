//! Reference trajectories (`iqv_runtime::trajectory`) and closed-loop simulation
//! (`iqv_runtime::sim`) on the generated models.

use iqv_models::planar2::{Planar2, Planar2Params};
use iqv_models::yasukawa::Yasukawa;
use iqv_runtime::control::{ControlError, Controller, Index};
use iqv_runtime::nalgebra::{SMatrix, SVector, Vector1, Vector2, Vector3};
use iqv_runtime::sim::{
    convergence_time, simulate_rk4, simulate_rk45, simulate_rk4_with, tracking_error_norm, Plant,
    Rk45Options, Rk4Options, Sample, SimError, TorqueUpdate,
};
use iqv_runtime::trajectory::{
    CubicSpline, Outside, Polynomial, Quintic, Reference, SetPoint, Trajectory, TrajectoryError,
};
use iqv_runtime::{CoriolisMatrix, Dynamics, ForwardDynamics, MassMatrixDot, Mechanism};
use std::f64::consts::FRAC_PI_2;

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

/// `τ = 0`: the passive mechanism.
struct ZeroTorque;

impl<const N: usize> Controller<N> for ZeroTorque {
    fn torque(
        &mut self,
        _t: f64,
        _q: &SVector<f64, N>,
        _qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, ControlError> {
        Ok(SVector::zeros())
    }
}

/// PD plus gravity compensation `τ = G(q) + Kp e + Kd ė`, `e = q_d − q`, around a trajectory.
struct PdGravity<'a, const N: usize, M: Dynamics<N>, T: Trajectory<N>> {
    model: &'a M,
    reference: T,
    kp: f64,
    kd: f64,
    e: SVector<f64, N>,
}

impl<const N: usize, M: Dynamics<N>, T: Trajectory<N>> Controller<N> for PdGravity<'_, N, M, T> {
    fn torque(
        &mut self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, ControlError> {
        let r = self.reference.sample(t);
        self.e = r.q - q;
        Ok(self.model.gravity(q) + self.e * self.kp + (r.qd - qd) * self.kd)
    }

    fn diagnostics(&self, sink: &mut dyn FnMut(&str, f64)) {
        for i in 0..N {
            sink(&format!("e{}", i + 1), self.e[i]);
        }
        sink("enorm", self.e.norm());
    }
}

/// Computed torque `τ = M(q)(q̈_d + Kd ė + Kp e) + C q̇ + G`: with the plant's own model the
/// error obeys `ë + Kd ė + Kp e = 0` exactly.
struct ComputedTorque<'a, const N: usize, M: Dynamics<N>, T: Trajectory<N>> {
    model: &'a M,
    reference: T,
    kp: f64,
    kd: f64,
}

impl<const N: usize, M: Dynamics<N>, T: Trajectory<N>> Controller<N>
    for ComputedTorque<'_, N, M, T>
{
    fn torque(
        &mut self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, ControlError> {
        let r = self.reference.sample(t);
        let v = r.qdd + (r.qd - qd) * self.kd + (r.q - q) * self.kp;
        Ok(self.model.inverse_dynamics(q, qd, &v))
    }
}

/// A 1-DOF mass–spring–damper written as a `Dynamics<1>` model: `M = m`, `C = 0`,
/// `G(q) = k q` (the spring, potential `½ k q²`), `F(q̇) = c q̇`.
#[derive(Debug)]
struct Oscillator {
    m: f64,
    k: f64,
    c: f64,
}

impl Mechanism<1> for Oscillator {
    const NAME: &'static str = "oscillator";
    const JOINT_NAMES: [&'static str; 1] = ["x"];
    const PARAMETER_NAMES: &'static [&'static str] = &["m", "k", "c"];
}

// The numeric default: a hand-written model opts in.
impl ForwardDynamics<1> for Oscillator {}

impl Dynamics<1> for Oscillator {
    fn mass_matrix_into(&self, _q: &SVector<f64, 1>, out: &mut SMatrix<f64, 1, 1>) {
        out[(0, 0)] = self.m;
    }
    fn coriolis_vector_into(
        &self,
        _q: &SVector<f64, 1>,
        _qd: &SVector<f64, 1>,
        out: &mut SVector<f64, 1>,
    ) {
        out[0] = 0.0;
    }
    fn gravity_into(&self, q: &SVector<f64, 1>, out: &mut SVector<f64, 1>) {
        out[0] = self.k * q[0];
    }
    fn friction_into(&self, qd: &SVector<f64, 1>, out: &mut SVector<f64, 1>) {
        out[0] = self.c * qd[0];
    }
    fn inverse_dynamics_into(
        &self,
        q: &SVector<f64, 1>,
        qd: &SVector<f64, 1>,
        qdd: &SVector<f64, 1>,
        out: &mut SVector<f64, 1>,
    ) {
        out[0] = self.m * qdd[0] + self.k * q[0] + self.c * qd[0];
    }
    fn kinetic_energy(&self, _q: &SVector<f64, 1>, qd: &SVector<f64, 1>) -> f64 {
        0.5 * self.m * qd[0] * qd[0]
    }
    fn potential_energy(&self, q: &SVector<f64, 1>) -> f64 {
        0.5 * self.k * q[0] * q[0]
    }
}

impl MassMatrixDot<1> for Oscillator {
    fn mass_matrix_dot_into(
        &self,
        _q: &SVector<f64, 1>,
        _qd: &SVector<f64, 1>,
        out: &mut SMatrix<f64, 1, 1>,
    ) {
        out[(0, 0)] = 0.0;
    }
}

impl CoriolisMatrix<1> for Oscillator {
    fn coriolis_matrix_into(
        &self,
        _q: &SVector<f64, 1>,
        _qd: &SVector<f64, 1>,
        out: &mut SMatrix<f64, 1, 1>,
    ) {
        out[(0, 0)] = 0.0;
    }
    fn joint_space_terms_into(
        &self,
        q: &SVector<f64, 1>,
        qd: &SVector<f64, 1>,
        m: &mut SMatrix<f64, 1, 1>,
        c: &mut SMatrix<f64, 1, 1>,
        gravity: &mut SVector<f64, 1>,
    ) {
        self.mass_matrix_into(q, m);
        self.coriolis_matrix_into(q, qd, c);
        self.gravity_into(q, gravity);
    }
}

impl Oscillator {
    /// Exact `(x(t), ẋ(t))` of the free underdamped motion from `(x0, v0)`.
    fn exact(&self, x0: f64, v0: f64, t: f64) -> (f64, f64) {
        let sigma = self.c / (2.0 * self.m);
        let wd = (self.k / self.m - sigma * sigma).sqrt();
        let (a, b) = (x0, (v0 + sigma * x0) / wd);
        let (s, c) = (wd * t).sin_cos();
        let env = (-sigma * t).exp();
        let x = env * (a * c + b * s);
        let v = env * ((b * wd - sigma * a) * c - (a * wd + sigma * b) * s);
        (x, v)
    }
}

const OSC: Oscillator = Oscillator {
    m: 1.5,
    k: 4.0,
    c: 0.3,
};

fn last_state<const N: usize>(log: &iqv_runtime::sim::Log) -> (SVector<f64, N>, SVector<f64, N>) {
    let i = log.len() - 1;
    (log.q::<N>(i).unwrap(), log.qd::<N>(i).unwrap())
}

/// Central differences of `q` and `q̇` of a trajectory against its `q̇` and `q̈`.
fn check_derivatives<const N: usize>(tr: &impl Trajectory<N>, times: &[f64], tol: f64) {
    let h = 1e-5;
    for &t in times {
        let (lo, mid, hi) = (tr.sample(t - h), tr.sample(t), tr.sample(t + h));
        let fd_v = (hi.q - lo.q) / (2.0 * h);
        let fd_a = (hi.qd - lo.qd) / (2.0 * h);
        let scale = 1.0 + mid.qd.norm() + mid.qdd.norm();
        assert!(
            (fd_v - mid.qd).norm() < tol * scale,
            "t = {t}: velocity {:?} vs finite difference {:?}",
            mid.qd,
            fd_v
        );
        assert!(
            (fd_a - mid.qdd).norm() < tol * scale,
            "t = {t}: acceleration {:?} vs finite difference {:?}",
            mid.qdd,
            fd_a
        );
    }
}

fn sci(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.3e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn grid(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a + (b - a) * (i as f64 + 0.5) / n as f64)
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Trajectories
// ---------------------------------------------------------------------------------------------

#[test]
fn quintic_boundary_conditions_and_peak_velocity() {
    let start = Vector3::new(0.1, -0.5, 2.0);
    let goal = Vector3::new(1.3, 0.5, -1.0);
    let tf = 2.5;
    let tr = Quintic::new(start, goal, tf).unwrap();
    let r0 = tr.sample(0.0);
    let r1 = tr.sample(tf);
    assert_eq!(r0, Reference::hold(start));
    assert_eq!(r1.q, goal);
    assert_eq!(r1.qd, Vector3::zeros());
    assert_eq!(r1.qdd, Vector3::zeros());
    // Just inside the interval the boundary values are approached continuously.
    let e = 1e-6;
    let a = tr.sample(e);
    let b = tr.sample(tf - e);
    assert!((a.q - start).norm() < 1e-12 && a.qd.norm() < 1e-9 && a.qdd.norm() < 1e-4);
    assert!((b.q - goal).norm() < 1e-12 && b.qd.norm() < 1e-9 && b.qdd.norm() < 1e-4);
    // Holds outside.
    assert_eq!(tr.sample(-3.0), Reference::hold(start));
    assert_eq!(tr.sample(tf + 7.0), Reference::hold(goal));
    assert_eq!(tr.sample(f64::NAN), Reference::hold(start));
    // Peak velocity 1.875 Δθ / t_f at mid-time, and it is the maximum.
    let peak = (goal - start) * (1.875 / tf);
    assert!((tr.sample(tf / 2.0).qd - peak).norm() < 1e-14);
    assert!((tr.peak_velocity() - peak).norm() < 1e-15);
    let max_speed = grid(0.0, tf, 2001)
        .iter()
        .map(|&t| tr.sample(t).qd[2].abs())
        .fold(0.0, f64::max);
    assert!(max_speed <= peak[2].abs() + 1e-12);
    assert!(max_speed > peak[2].abs() * 0.999_999);
    // A delayed start.
    let late = Quintic::starting_at(1.0, start, goal, tf).unwrap();
    assert_eq!(late.sample(1.0 + tf / 3.0), tr.sample(tf / 3.0));
    assert_eq!(late.end_time(), 1.0 + tf);
}

#[test]
fn constructors_reject_bad_input() {
    let z = Vector2::zeros();
    let nan = Vector2::new(f64::NAN, 0.0);
    assert_eq!(
        Quintic::new(z, z, 0.0),
        Err(TrajectoryError::NonPositiveDuration)
    );
    assert_eq!(
        Quintic::new(z, z, -1.0),
        Err(TrajectoryError::NonPositiveDuration)
    );
    assert_eq!(
        Quintic::new(z, z, f64::INFINITY),
        Err(TrajectoryError::NonFinite)
    );
    assert_eq!(Quintic::new(nan, z, 1.0), Err(TrajectoryError::NonFinite));
    assert_eq!(
        Polynomial::<2, 3>::new(0.0, 1.0, [[0.0, f64::NAN, 0.0], [0.0; 3]]),
        Err(TrajectoryError::NonFinite)
    );
    assert_eq!(
        Polynomial::<2, 3>::new(2.0, 1.0, [[0.0; 3]; 2]),
        Err(TrajectoryError::NonPositiveDuration)
    );
    assert_eq!(
        CubicSpline::<2, 1>::new([0.0], [z]),
        Err(TrajectoryError::TooFewKnots)
    );
    assert_eq!(
        CubicSpline::<2, 4>::new([0.0, 1.0, 0.5, 2.0], [z; 4]),
        Err(TrajectoryError::KnotsNotIncreasing { index: 2 })
    );
    assert_eq!(
        CubicSpline::<2, 3>::new([0.0, 1.0, 2.0], [z, nan, z]),
        Err(TrajectoryError::NonFinite)
    );
    // Display is informative.
    let msg = TrajectoryError::KnotsNotIncreasing { index: 2 }.to_string();
    assert!(msg.contains("knot 2"), "{msg}");
}

fn sample_spline() -> CubicSpline<2, 5> {
    CubicSpline::new(
        [0.0, 0.4, 1.5, 1.7, 3.0],
        [
            Vector2::new(0.0, 1.0),
            Vector2::new(0.8, 0.2),
            Vector2::new(-0.3, 0.9),
            Vector2::new(-0.1, 1.4),
            Vector2::new(1.0, -0.5),
        ],
    )
    .unwrap()
}

fn sample_polynomial() -> Polynomial<2, 6> {
    Polynomial::new(
        0.5,
        2.0,
        [
            [0.1, -0.4, 0.7, 0.3, -0.25, 0.05],
            [1.0, 0.0, -2.0, 0.5, 0.0, 0.1],
        ],
    )
    .unwrap()
}

#[test]
fn derivatives_match_finite_differences() {
    let quintic = Quintic::new(Vector2::new(0.2, -1.0), Vector2::new(1.5, 0.7), 1.7).unwrap();
    check_derivatives(&quintic, &grid(0.0, 1.7, 40), 1e-7);
    let poly = sample_polynomial();
    check_derivatives(&poly, &grid(0.5, 2.0, 40), 1e-7);
    check_derivatives(
        &poly.with_outside(Outside::Extrapolate),
        &grid(-1.0, 4.0, 40),
        1e-7,
    );
    let spline = sample_spline();
    // Grid points avoid the knots by at least the difference step (q⃛ jumps there).
    check_derivatives(&spline, &grid(0.0, 3.0, 60), 1e-6);
    let with_v = CubicSpline::with_end_velocities(
        [0.0, 1.0, 2.0],
        [Vector1::new(0.0), Vector1::new(2.0), Vector1::new(1.0)],
        Vector1::new(-1.0),
        Vector1::new(3.0),
    )
    .unwrap();
    check_derivatives(&with_v, &grid(0.0, 2.0, 30), 1e-6);
    let set = SetPoint::new(Vector2::new(0.3, -0.2));
    check_derivatives(&set, &[-1.0, 0.0, 5.0], 1e-12);
    assert_eq!(set.sample(3.0), Reference::hold(Vector2::new(0.3, -0.2)));
}

#[test]
fn polynomial_horner_and_clamping() {
    let poly = sample_polynomial();
    let (t0, t1) = poly.interval();
    for &t in &grid(t0, t1, 17) {
        let r = poly.sample(t);
        let x = t - t0;
        for j in 0..2 {
            let c = &poly.coefficients()[j];
            let p: f64 = (0..6).map(|k| c[k] * x.powi(k as i32)).sum();
            let dp: f64 = (1..6).map(|k| k as f64 * c[k] * x.powi(k as i32 - 1)).sum();
            let ddp: f64 = (2..6)
                .map(|k| (k * (k - 1)) as f64 * c[k] * x.powi(k as i32 - 2))
                .sum();
            assert!((r.q[j] - p).abs() < 1e-14);
            assert!((r.qd[j] - dp).abs() < 1e-13);
            assert!((r.qdd[j] - ddp).abs() < 1e-12);
        }
    }
    // Hold (the default): the end position, zero velocity and acceleration.
    let end = poly.with_outside(Outside::Extrapolate).sample(t1);
    assert_eq!(poly.sample(t1 + 1.0), Reference::hold(end.q));
    assert_eq!(poly.sample(t1), Reference::hold(end.q));
    assert_eq!(
        poly.sample(t0 - 1.0),
        Reference::hold(Vector2::new(0.1, 1.0))
    );
    // Extrapolate: the polynomial beyond the interval.
    let ext = poly.with_outside(Outside::Extrapolate).sample(t1 + 1.0);
    let x: f64 = t1 + 1.0 - t0;
    let c = &poly.coefficients()[0];
    let p: f64 = (0..6).map(|k| c[k] * x.powi(k as i32)).sum();
    assert!((ext.q[0] - p).abs() < 1e-12);
}

#[test]
fn spline_interpolates_knots_with_continuous_derivatives() {
    let sp = sample_spline();
    for (t, q) in sp.times().iter().zip(sp.positions()) {
        assert!((sp.sample(*t).q - q).norm() < 1e-14, "knot at t = {t}");
    }
    // Clamped: zero velocity at the ends, then it holds.
    let (first, last) = (sp.times()[0], sp.times()[4]);
    assert!(sp.sample(first + 1e-12).qd.norm() < 1e-9);
    assert!(sp.sample(last - 1e-12).qd.norm() < 1e-9);
    assert_eq!(sp.sample(-1.0), Reference::hold(sp.positions()[0]));
    assert_eq!(sp.sample(10.0), Reference::hold(sp.positions()[4]));
    // C² at the interior knots.
    let e = 1e-9;
    for &t in &sp.times()[1..4] {
        let (a, b) = (sp.sample(t - e), sp.sample(t + e));
        assert!((a.q - b.q).norm() < 1e-7, "q jumps at {t}");
        assert!((a.qd - b.qd).norm() < 1e-7, "q̇ jumps at {t}");
        assert!((a.qdd - b.qdd).norm() < 1e-6, "q̈ jumps at {t}");
    }
    // Clamped with the right end velocities, the spline reproduces any cubic exactly.
    let cubic = |t: f64| 0.3 - 1.2 * t + 0.8 * t * t - 0.15 * t * t * t;
    let dcubic = |t: f64| -1.2 + 1.6 * t - 0.45 * t * t;
    let times = [0.0, 0.7, 1.1, 2.5, 3.0, 4.2];
    let sp = CubicSpline::with_end_velocities(
        times,
        times.map(|t| Vector1::new(cubic(t))),
        Vector1::new(dcubic(0.0)),
        Vector1::new(dcubic(4.2)),
    )
    .unwrap();
    for &t in &grid(0.0, 4.2, 50) {
        let r = sp.sample(t);
        assert!((r.q[0] - cubic(t)).abs() < 1e-12);
        assert!((r.qd[0] - dcubic(t)).abs() < 1e-12);
        assert!((r.qdd[0] - (1.6 - 0.9 * t)).abs() < 1e-11);
    }
}

#[test]
fn trajectories_by_reference_and_dyn() {
    fn at_one<T: Trajectory<2>>(t: T) -> Reference<2> {
        t.sample(1.0)
    }
    let sp = sample_spline();
    assert_eq!(at_one::<&CubicSpline<2, 5>>(&sp), sp.sample(1.0));
    let boxed: &dyn Trajectory<2> = &sp;
    assert_eq!(at_one(boxed), sp.sample(1.0));
}

// ---------------------------------------------------------------------------------------------
// Integrators
// ---------------------------------------------------------------------------------------------

fn oscillator_error(dt: f64, torque: TorqueUpdate) -> f64 {
    // The same mass–spring–damper twice: as a passive plant (spring and damper in the model),
    // or as a free mass under a PD controller τ = −k x − c ẋ (the closed loop is the same ODE).
    let (x0, v0, t_end) = (1.0, 0.5, 5.0);
    let (x, v) = OSC.exact(x0, v0, t_end);
    let log = match torque {
        TorqueUpdate::PerStage => simulate_rk4_with(
            &Plant::new(&OSC),
            &mut ZeroTorque,
            Vector1::new(x0),
            Vector1::new(v0),
            t_end,
            &Rk4Options {
                log_every: 1.0,
                ..Rk4Options::new(dt)
            },
        ),
        TorqueUpdate::ZeroOrderHold => {
            let free = Oscillator {
                m: OSC.m,
                k: 0.0,
                c: 0.0,
            };
            struct Spring;
            impl Controller<1> for Spring {
                fn torque(
                    &mut self,
                    _t: f64,
                    q: &Vector1<f64>,
                    qd: &Vector1<f64>,
                ) -> Result<Vector1<f64>, ControlError> {
                    Ok(-q * OSC.k - qd * OSC.c)
                }
            }
            simulate_rk4(
                &Plant::new(&free),
                &mut Spring,
                Vector1::new(x0),
                Vector1::new(v0),
                t_end,
                dt,
                1.0,
            )
        }
    }
    .unwrap();
    let (q, qd) = last_state::<1>(&log);
    assert_eq!(*log.t().last().unwrap(), t_end);
    ((q[0] - x).powi(2) + (qd[0] - v).powi(2)).sqrt()
}

#[test]
fn rk4_is_fourth_order_on_a_closed_form_oscillator() {
    let dts = [0.1, 0.05, 0.025, 0.0125];
    let errs: Vec<f64> = dts
        .iter()
        .map(|&dt| oscillator_error(dt, TorqueUpdate::PerStage))
        .collect();
    let orders: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    println!(
        "RK4 per-stage errors {}, observed orders {orders:.3?}",
        sci(&errs)
    );
    for p in &orders {
        assert!((p - 4.0).abs() < 0.15, "observed order {p}");
    }
    // The sampled-data loop (torque held over each step) converges to the continuous-time loop
    // only at first order.
    let zoh: Vec<f64> = dts
        .iter()
        .map(|&dt| oscillator_error(dt, TorqueUpdate::ZeroOrderHold))
        .collect();
    let zoh_orders: Vec<f64> = zoh.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    println!(
        "RK4 zero-order-hold errors {}, observed orders {zoh_orders:.3?}",
        sci(&zoh)
    );
    for p in &zoh_orders {
        assert!((p - 1.0).abs() < 0.15, "observed ZOH order {p}");
    }
}

#[test]
fn rk4_order_on_planar2_against_a_tight_rk45_reference() {
    let arm = Planar2::default();
    let plant = Plant::new(&arm);
    let (q0, qd0) = (Vector2::new(0.3, -0.8), Vector2::new(1.0, 2.0));
    let reference = simulate_rk45(
        &plant,
        &mut ZeroTorque,
        q0,
        qd0,
        1.0,
        &Rk45Options {
            rtol: 1e-13,
            atol: 1e-13,
            ..Rk45Options::default()
        },
    )
    .unwrap();
    let (qr, vr) = last_state::<2>(&reference);
    println!(
        "planar2 RK45 reference (rtol 1e-13): {} steps, {} rejected",
        reference.stats().steps,
        reference.stats().rejected
    );
    let dts = [0.01, 0.005, 0.0025, 0.00125];
    let mut errs = Vec::new();
    for dt in dts {
        let log = simulate_rk4(&plant, &mut ZeroTorque, q0, qd0, 1.0, dt, 0.5).unwrap();
        let (q, qd) = last_state::<2>(&log);
        errs.push(((q - qr).norm_squared() + (qd - vr).norm_squared()).sqrt());
        if dt == 0.01 {
            assert_eq!(log.stats().steps, 100);
            assert_eq!(log.stats().rhs_evaluations, 400);
            assert_eq!(log.stats().controller_calls, 101);
            // Passive energy drift of the RK4 run.
            let e: Vec<f64> = log
                .column("T")
                .unwrap()
                .iter()
                .zip(log.column("V").unwrap())
                .map(|(t, v)| t + v)
                .collect();
            let drift = (e[2] - e[0]).abs();
            println!(
                "planar2 RK4 dt = 0.01 energy drift over 1 s: {drift:.3e} J of {:.3} J",
                e[0]
            );
            assert!(drift < 1e-4 * e[0].abs());
        }
    }
    let orders: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    println!(
        "planar2 RK4 errors vs reference at dt = {dts:?}: {}, orders {orders:.3?}",
        sci(&errs)
    );
    for p in &orders {
        assert!((p - 4.0).abs() < 0.5, "observed order {p}");
    }
    assert!(errs[3] < 5e-8);
}

#[test]
fn rk45_meets_its_tolerance_on_the_oscillator() {
    let (x0, v0, t_end) = (1.0, 0.5, 10.0);
    for (rtol, atol) in [(1e-6, 1e-9), (1e-9, 1e-12)] {
        let opts = Rk45Options {
            rtol,
            atol,
            log_every: 0.5,
            ..Rk45Options::default()
        };
        let log = simulate_rk45(
            &Plant::new(&OSC),
            &mut ZeroTorque,
            Vector1::new(x0),
            Vector1::new(v0),
            t_end,
            &opts,
        )
        .unwrap();
        let mut worst: f64 = 0.0;
        for i in 0..log.len() {
            let t = log.t()[i];
            let (x, v) = OSC.exact(x0, v0, t);
            let (q, qd) = (log.q::<1>(i).unwrap()[0], log.qd::<1>(i).unwrap()[0]);
            worst = worst.max((q - x).abs()).max((qd - v).abs());
        }
        let s = log.stats();
        println!(
            "RK45 rtol {rtol:e}: max error {worst:.3e} over {t_end} s, {} steps ({} rejected), {} evaluations",
            s.steps, s.rejected, s.rhs_evaluations
        );
        // Global error stays within a small multiple of the local tolerance.
        assert!(worst < 20.0 * rtol, "max error {worst:e} at rtol {rtol:e}");
        assert_eq!(log.len(), 21);
    }
}

#[test]
fn rk45_conserves_energy_of_passive_yasukawa() {
    let arm = Yasukawa::default();
    let plant = Plant::new(&arm);
    let (q0, qd0) = (Vector3::new(0.3, 0.5, -0.4), Vector3::new(1.0, -1.5, 2.0));
    let opts = Rk45Options {
        rtol: 1e-10,
        atol: 1e-12,
        log_every: 0.01,
        ..Rk45Options::default()
    };
    let log = simulate_rk45(&plant, &mut ZeroTorque, q0, qd0, 2.0, &opts).unwrap();
    let e0 = arm.total_energy(&q0, &qd0);
    let t0 = arm.kinetic_energy(&q0, &qd0);
    let (tc, vc) = (log.column("T").unwrap(), log.column("V").unwrap());
    let drift = tc
        .iter()
        .zip(vc)
        .map(|(t, v)| (t + v - e0).abs())
        .fold(0.0, f64::max);
    let rel = drift / e0.abs();
    let s = log.stats();
    println!(
        "yasukawa passive RK45 rtol 1e-10 over 2 s: E0 = {e0:.6} J (T0 = {t0:.3}), max |ΔE|/|E0| = {rel:.3e}, {} steps ({} rejected), {} evaluations",
        s.steps, s.rejected, s.rhs_evaluations
    );
    assert!(e0.abs() > 1.0);
    assert!(rel < 1e-8, "relative energy drift {rel:e}");
    assert_eq!(log.len(), 201);
    // The arm really moved.
    let (q, _) = last_state::<3>(&log);
    assert!((q - q0).norm() > 0.5);
}

#[test]
fn extra_viscous_friction_dissipates_energy() {
    let arm = Planar2::default();
    let plant = Plant::new(&arm).with_extra_viscous(Vector2::new(0.5, 0.3));
    let opts = Rk45Options {
        rtol: 1e-10,
        atol: 1e-12,
        log_every: 0.05,
        ..Rk45Options::default()
    };
    let log = simulate_rk45(
        &plant,
        &mut ZeroTorque,
        Vector2::new(0.5, 0.5),
        Vector2::new(2.0, -1.0),
        3.0,
        &opts,
    )
    .unwrap();
    let e: Vec<f64> = (0..log.len())
        .map(|i| log.column("T").unwrap()[i] + log.column("V").unwrap()[i])
        .collect();
    for w in e.windows(2) {
        assert!(w[1] <= w[0] + 1e-9, "energy rose: {} -> {}", w[0], w[1]);
    }
    assert!(e[0] - e[e.len() - 1] > 1.0);
}

// ---------------------------------------------------------------------------------------------
// Closed loop
// ---------------------------------------------------------------------------------------------

#[test]
fn pd_gravity_compensation_reaches_a_set_point() {
    let arm = Planar2::default();
    let model = Planar2::default();
    let goal = Vector2::new(1.0, -0.5);
    let mut ctrl = PdGravity {
        model: &model,
        reference: SetPoint::new(goal),
        kp: 60.0,
        kd: 15.0,
        e: Vector2::zeros(),
    };
    let log = simulate_rk4(
        &Plant::new(&arm),
        &mut ctrl,
        Vector2::new(-0.5, 0.8),
        Vector2::zeros(),
        5.0,
        1e-3,
        0.01,
    )
    .unwrap();
    let err = tracking_error_norm::<2>(&log, &SetPoint::new(goal));
    let tc = convergence_time(log.t(), &err, 1e-3).expect("converges");
    println!(
        "planar2 PD + gravity: ‖e‖ < 1e-3 from t = {tc:.3} s, final ‖e‖ = {:.2e}",
        err[err.len() - 1]
    );
    assert!(tc > 0.1 && tc < 4.0, "convergence time {tc}");
    assert!(err[err.len() - 1] < 1e-5);
    // The controller's diagnostics were logged at the logged states.
    let enorm = log.column("enorm").unwrap();
    for (a, b) in enorm.iter().zip(&err) {
        assert!((a - b).abs() < 1e-14, "{a} vs {b}");
    }
    let e1 = log.column("e1").unwrap();
    assert_eq!(e1.len(), log.len());
    assert_eq!(
        log.names()[..11],
        ["t", "q1", "q2", "qd1", "qd2", "tau1", "tau2", "T", "V", "e1", "e2"]
    );
    // The logged torque is the one applied at that sample.
    let i = 37;
    let (q, qd) = (log.q::<2>(i).unwrap(), log.qd::<2>(i).unwrap());
    let tau = model.gravity(&q) + (goal - q) * 60.0 - qd * 15.0;
    assert!((log.tau::<2>(i).unwrap() - tau).norm() < 1e-12);
}

#[test]
fn constant_disturbance_gives_the_predicted_offset() {
    let arm = Planar2::default();
    let goal = Vector2::new(0.4, 0.9);
    let d = Vector2::new(3.0, -2.0);
    let dist = move |_t: f64| d;
    let plant = Plant::new(&arm).with_disturbance(&dist);
    let mut ctrl = PdGravity {
        model: &arm,
        reference: SetPoint::new(goal),
        kp: 50.0,
        kd: 12.0,
        e: Vector2::zeros(),
    };
    let log = simulate_rk4(&plant, &mut ctrl, goal, Vector2::zeros(), 6.0, 2e-3, 0.1).unwrap();
    // At rest: G(q) + Kp (q_d − q) + d − G(q) = 0, so q = q_d + d / Kp.
    let (q, qd) = last_state::<2>(&log);
    assert!((q - (goal + d / 50.0)).norm() < 1e-6, "{q:?}");
    assert!(qd.norm() < 1e-6);
    assert!(format!("{plant:?}").contains("planar2"));
}

#[test]
fn computed_torque_tracks_a_quintic_with_the_predicted_error() {
    // With a perfect model the error obeys ë + Kd ė + Kp e = 0; critically damped, ω = 8:
    // e(t) = e0 (1 + ω t) e^(−ω t) for ė(0) = 0.
    let arm = Yasukawa::default();
    let start = Vector3::new(0.0, 0.3, -0.6);
    let goal = Vector3::new(1.2, -0.4, 0.9);
    let quintic = Quintic::new(start, goal, 1.5).unwrap();
    let w: f64 = 8.0;
    let mut ctrl = ComputedTorque {
        model: &arm,
        reference: &quintic,
        kp: w * w,
        kd: 2.0 * w,
    };
    let e0 = Vector3::new(0.05, -0.03, 0.02);
    let opts = Rk45Options {
        rtol: 1e-10,
        atol: 1e-12,
        log_every: 0.02,
        ..Rk45Options::default()
    };
    let log = simulate_rk45(
        &Plant::new(&arm),
        &mut ctrl,
        start - e0,
        Vector3::zeros(),
        2.0,
        &opts,
    )
    .unwrap();
    let mut worst: f64 = 0.0;
    for i in 0..log.len() {
        let t = log.t()[i];
        let want = e0 * ((1.0 + w * t) * (-w * t).exp());
        let got = quintic.sample(t).q - log.q::<3>(i).unwrap();
        worst = worst.max((got - want).norm());
    }
    println!(
        "yasukawa computed torque on a quintic: max |e − e_exact| = {worst:.2e}, {} RK45 steps",
        log.stats().steps
    );
    assert!(worst < 1e-7, "{worst:e}");
    let err = tracking_error_norm::<3>(&log, &quintic);
    let tc = convergence_time(log.t(), &err, 1e-3).unwrap();
    // (1 + 8t) e^(−8t) · ‖e0‖ = 1e-3 near t ≈ 0.86 s.
    assert!(tc > 0.7 && tc < 1.0, "{tc}");
}

// ---------------------------------------------------------------------------------------------
// Failures are values
// ---------------------------------------------------------------------------------------------

/// Planar2 with `i1 = −0.75`: `det M = 1/6 − cos²(q2)/4`, positive definite only for
/// `|cos q2| < √(2/3)` (around `q2 = ±π/2`).
fn broken_arm() -> Planar2 {
    Planar2::new(Planar2Params {
        i1: -0.75,
        ..Planar2Params::DEFAULT
    })
}

#[test]
fn a_non_positive_definite_plant_is_an_error_value() {
    let arm = broken_arm();
    let plant = Plant::new(&arm);
    let z = Vector2::zeros();
    assert!(plant
        .forward_dynamics(0.0, &Vector2::new(0.0, FRAC_PI_2), &z, &z)
        .is_ok());
    assert_eq!(
        plant.forward_dynamics(1.5, &Vector2::new(0.0, 0.0), &z, &z),
        Err(SimError::NotPositiveDefinite { t: 1.5 })
    );
    // Starting where M is fine and moving q2 into the bad region.
    let (q0, qd0) = (Vector2::new(0.0, FRAC_PI_2), Vector2::new(0.0, -3.0));
    let rk4 = simulate_rk4(&plant, &mut ZeroTorque, q0, qd0, 2.0, 1e-3, 0.01);
    let rk45 = simulate_rk45(
        &plant,
        &mut ZeroTorque,
        q0,
        qd0,
        2.0,
        &Rk45Options::default(),
    );
    println!("broken plant: RK4 {rk4:?}\n               RK45 {rk45:?}");
    for r in [rk4, rk45] {
        let failure = r.unwrap_err();
        // The rows before the failure come back with it.
        assert!(!failure.log.is_empty());
        let e = failure.error;
        assert!(
            matches!(
                e,
                SimError::NotPositiveDefinite { .. }
                    | SimError::NonFinite { .. }
                    | SimError::StepSizeUnderflow { .. }
            ),
            "{e:?}"
        );
        let t = e.time().unwrap();
        assert!(t > 0.0 && t < 2.0, "{e}");
    }
    // Negative link mass: M₂₂ < 0 everywhere, so the very first evaluation fails.
    let negative = Planar2::new(Planar2Params {
        m2: -5.0,
        ..Planar2Params::DEFAULT
    });
    assert_eq!(
        simulate_rk4(
            &Plant::new(&negative),
            &mut ZeroTorque,
            z,
            z,
            1.0,
            1e-3,
            0.0
        )
        .unwrap_err()
        .error,
        SimError::NotPositiveDefinite { t: 0.0 }
    );
}

#[test]
fn controller_failures_are_error_values() {
    struct Failing {
        at: f64,
        nan: bool,
    }
    impl Controller<2> for Failing {
        fn torque(
            &mut self,
            t: f64,
            _q: &Vector2<f64>,
            _qd: &Vector2<f64>,
        ) -> Result<Vector2<f64>, ControlError> {
            match t >= self.at {
                false => Ok(Vector2::zeros()),
                true if self.nan => Ok(Vector2::new(f64::NAN, 0.0)),
                true => Err(ControlError::Singular {
                    quantity: "test controller",
                    index: Index::Scalar,
                    value: 0.0,
                }),
            }
        }
    }
    let arm = Planar2::default();
    let plant = Plant::new(&arm);
    let z = Vector2::zeros();
    let err = simulate_rk4(
        &plant,
        &mut Failing {
            at: 0.5,
            nan: false,
        },
        z,
        z,
        1.0,
        0.01,
        0.0,
    )
    .unwrap_err()
    .error;
    assert!(
        matches!(err, SimError::Control { t, error: ControlError::Singular { quantity: "test controller", .. } } if (t - 0.5).abs() < 1e-9),
        "{err:?}"
    );
    let err = simulate_rk4(
        &plant,
        &mut Failing { at: 0.5, nan: true },
        z,
        z,
        1.0,
        0.01,
        0.0,
    )
    .unwrap_err()
    .error;
    assert!(
        matches!(err, SimError::NonFinite { t, quantity: "controller torque", index: 0, .. } if (t - 0.5).abs() < 1e-9),
        "{err:?}"
    );
    // Bad arguments.
    assert_eq!(
        simulate_rk4(&plant, &mut ZeroTorque, z, z, 1.0, 0.0, 0.0).map_err(SimError::from),
        Err(SimError::InvalidStep { dt: 0.0 })
    );
    assert!(matches!(
        simulate_rk4(&plant, &mut ZeroTorque, z, z, f64::NAN, 0.01, 0.0).map_err(SimError::from),
        Err(SimError::InvalidHorizon { t_end }) if t_end.is_nan()
    ));
    assert!(matches!(
        simulate_rk4(
            &plant,
            &mut ZeroTorque,
            Vector2::new(f64::NAN, 0.0),
            z,
            1.0,
            0.01,
            0.0
        )
        .unwrap_err()
        .error,
        SimError::NonFinite {
            t: 0.0,
            quantity: "initial q",
            index: 0,
            ..
        }
    ));
    // A step limit.
    let opts = Rk45Options {
        max_steps: 5,
        rtol: 1e-12,
        atol: 1e-12,
        ..Rk45Options::default()
    };
    let err = simulate_rk45(
        &plant,
        &mut ZeroTorque,
        Vector2::new(0.5, 0.0),
        z,
        1.0,
        &opts,
    )
    .unwrap_err()
    .error;
    assert!(
        matches!(err, SimError::StepBudgetExceeded { steps: 5, .. }),
        "{err:?}"
    );
}

// ---------------------------------------------------------------------------------------------
// Logs
// ---------------------------------------------------------------------------------------------

fn short_log() -> iqv_runtime::sim::Log {
    let arm = Planar2::default();
    let mut ctrl = PdGravity {
        model: &arm,
        reference: Quintic::new(Vector2::zeros(), Vector2::new(1.0, 0.5), 0.5).unwrap(),
        kp: 40.0,
        kd: 10.0,
        e: Vector2::zeros(),
    };
    simulate_rk4(
        &Plant::new(&arm),
        &mut ctrl,
        Vector2::new(0.1, -0.1),
        Vector2::new(0.3, 1e-7),
        0.5,
        1e-3,
        0.05,
    )
    .unwrap()
}

fn parse_csv(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn csv_round_trips_bit_for_bit() {
    let log = short_log();
    let text = log.to_csv_string();
    let (header, rows) = parse_csv(&text);
    assert_eq!(header, log.names());
    assert_eq!(rows.len(), log.len());
    for (i, row) in rows.iter().enumerate() {
        let want = log.row(i).unwrap();
        assert_eq!(row.len(), want.len());
        for (a, b) in row.iter().zip(&want) {
            assert_eq!(a.to_bits(), b.to_bits(), "row {i}");
        }
    }
    // On disk, written atomically (no temporary file left next to it), overwriting.
    let dir = std::env::temp_dir().join(format!("iqv-trajectory-sim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.csv");
    std::fs::write(&path, "stale").unwrap();
    log.write_csv(&path).unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), text);
    let entries: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
    assert_eq!(entries.len(), 1);
    assert!(log.write_csv(dir.join("missing-dir/run.csv")).is_err());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn log_sampling_rate_is_respected() {
    let arm = Planar2::default();
    let plant = Plant::new(&arm);
    let (q0, qd0) = (Vector2::new(0.2, 0.1), Vector2::zeros());
    // RK4, log_every a multiple of dt.
    let log = simulate_rk4(&plant, &mut ZeroTorque, q0, qd0, 1.0, 1e-3, 0.01).unwrap();
    assert_eq!(log.len(), 101);
    for (i, t) in log.t().iter().enumerate() {
        assert!((t - i as f64 * 0.01).abs() < 1e-12, "row {i}: t = {t}");
    }
    assert_eq!(log.stats().steps, 1000);
    // Every step, and an end time that is not a multiple of the sampling period.
    let every = simulate_rk4(&plant, &mut ZeroTorque, q0, qd0, 0.1, 1e-3, 0.0).unwrap();
    assert_eq!(every.len(), 101);
    let odd = simulate_rk4(&plant, &mut ZeroTorque, q0, qd0, 1.0005, 1e-3, 0.01).unwrap();
    assert_eq!(odd.len(), 102);
    assert_eq!(odd.t()[0], 0.0);
    assert_eq!(*odd.t().last().unwrap(), 1.0005);
    assert!((odd.t()[100] - 1.0).abs() < 1e-12);
    // First and last always, even with a period longer than the run.
    let sparse = simulate_rk4(&plant, &mut ZeroTorque, q0, qd0, 0.3, 1e-3, 10.0).unwrap();
    assert_eq!(sparse.t(), [0.0, 0.3]);
    // RK45 lands exactly on the sample times, without more steps than needed.
    let free = simulate_rk45(
        &plant,
        &mut ZeroTorque,
        q0,
        qd0,
        1.0,
        &Rk45Options::default(),
    )
    .unwrap();
    let opts = Rk45Options {
        log_every: 0.1,
        ..Rk45Options::default()
    };
    let sampled = simulate_rk45(&plant, &mut ZeroTorque, q0, qd0, 1.0, &opts).unwrap();
    assert_eq!(sampled.len(), 11);
    for (i, t) in sampled.t().iter().enumerate() {
        assert_eq!(*t, i as f64 * 0.1);
    }
    println!(
        "RK45 default tolerances, planar2 1 s: {} steps free, {} steps logging every 0.1 s",
        free.stats().steps,
        sampled.stats().steps
    );
    assert_eq!(free.len(), free.stats().steps + 1);
    assert!(sampled.stats().steps <= free.stats().steps + 10);
    // t_end = 0: one row.
    let zero = simulate_rk45(&plant, &mut ZeroTorque, q0, qd0, 0.0, &opts).unwrap();
    assert_eq!(zero.len(), 1);
}

#[test]
fn user_channels_become_columns() {
    let arm = Planar2::default();
    let tip = |s: &Sample<'_, 2>, sink: &mut dyn FnMut(&str, f64)| {
        sink("x_tip", s.q[0].cos() + (s.q[0] + s.q[1]).cos());
        sink("power", s.tau.dot(s.qd));
    };
    let opts = Rk4Options {
        log_every: 0.1,
        torque: TorqueUpdate::PerStage,
        channels: Some(&tip),
        ..Rk4Options::new(0.01)
    };
    let log = simulate_rk4_with(
        &Plant::new(&arm),
        &mut ZeroTorque,
        Vector2::new(0.3, 0.2),
        Vector2::zeros(),
        1.0,
        &opts,
    )
    .unwrap();
    let x = log.column("x_tip").unwrap();
    assert_eq!(x.len(), log.len());
    for i in 0..log.len() {
        let q = log.q::<2>(i).unwrap();
        assert_eq!(x[i], q[0].cos() + (q[0] + q[1]).cos());
    }
    assert!(log.column("power").unwrap().iter().all(|p| *p == 0.0));
    assert!(log.column("nope").is_none());
    assert!(log.q::<3>(0).is_none());
}

#[test]
fn convergence_time_cases() {
    let t = [0.0, 1.0, 2.0, 3.0, 4.0];
    assert_eq!(
        convergence_time(&t, &[5.0, 0.5, 2.0, 0.5, 0.1], 1.0),
        Some(3.0)
    );
    assert_eq!(
        convergence_time(&t, &[0.5, 0.5, 0.2, 0.5, 0.1], 1.0),
        Some(0.0)
    );
    assert_eq!(convergence_time(&t, &[0.5, 0.5, 0.2, 0.5, 1.0], 1.0), None);
    assert_eq!(
        convergence_time(&t, &[0.5, f64::NAN, 0.2, 0.5, 0.1], 1.0),
        Some(2.0)
    );
    assert_eq!(convergence_time(&[], &[], 1.0), None);
}
