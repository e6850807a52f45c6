//! The passive floating-base simulator (`iqv_runtime::sim::floating`) on the independent
//! floating-base oracle (through its runtime trait impls): conservation of the world momentum
//! in zero gravity, of `T + V`, `P_x`, `P_y` and `L_z` under gravity along `z`, agreement with
//! the oracle's own RK4 step, and errors instead of NaN. Then the same conservation laws on
//! the generated solo12 (`iqv_models::solo12`) with its generated forward dynamics.

use iqv_compiler::model::NumericModel;
use iqv_models::solo12::Solo12;
use iqv_runtime::floating::Momentum;
use iqv_runtime::sim::floating::{simulate_floating, FloatingLog, FloatingOptions, JointTorque};
use iqv_runtime::sim::SimError;
use iqv_runtime::{Dynamics, ForwardDynamics, Mechanism, NotPositiveDefinite};
use iqv_tests::oracle_floating::FloatingOracle;
use iqv_tests::rng::Rng;
use nalgebra::{SMatrix, SVector, Vector3};

/// A quadruped-like tree (two legs, one ending in a prismatic joint, and an arm on a trunk with
/// an off-centre centre of mass and full inertias), no friction.
const QUAD: &str = "name: quad
base: floating
gravity: [0.0, 0.0, -9.81]
links:
  - { name: trunk, joint: base, mass: 6.0, com: [0.02, -0.01, 0.03], inertia: { xx: 0.05, yy: 0.21, zz: 0.23, xy: 0.003, xz: -0.004, yz: 0.002 } }
  - { name: fl_hip, joint: fl_hx, mass: 0.7, com: [0.0, 0.05, 0.0], inertia: { xx: 0.001, yy: 0.0012, zz: 0.0011, xy: 0.0001 } }
  - { name: fl_thigh, joint: fl_hy, mass: 1.1, com: [0.0, 0.0, -0.1], inertia: { xx: 0.006, yy: 0.006, zz: 0.001, xz: 0.0002 } }
  - { name: fl_shank, joint: fl_kn, mass: 0.3, com: [0.0, 0.0, -0.1], inertia: { xx: 0.002, yy: 0.002, zz: 0.0002 } }
  - { name: hr_hip, joint: hr_hx, mass: 0.7, com: [0.0, -0.05, 0.0], inertia: { xx: 0.001, yy: 0.0012, zz: 0.0011 } }
  - { name: hr_thigh, joint: hr_hy, mass: 1.1, com: [0.01, 0.0, -0.1], inertia: { xx: 0.006, yy: 0.006, zz: 0.001 } }
  - { name: hr_shank, joint: hr_kn, mass: 0.3, com: [0.0, 0.0, -0.05], inertia: { xx: 0.002, yy: 0.002, zz: 0.0002 } }
  - { name: arm, joint: arm_yaw, mass: 0.5, com: [0.1, 0.0, 0.02], inertia: { xx: 0.0005, yy: 0.003, zz: 0.003, yz: 0.0001 } }
joints:
  - { name: fl_hx, type: revolute, parent: trunk, origin: { xyz: [0.2, 0.1, 0.0] }, axis: [1, 0, 0] }
  - { name: fl_hy, type: revolute, origin: { xyz: [0.0, 0.05, 0.0], rpy: [0.1, 0.0, 0.2] }, axis: [0, 1, 0] }
  - { name: fl_kn, type: revolute, origin: { xyz: [0.0, 0.0, -0.2] }, axis: [0, 0.6, 0.8] }
  - { name: hr_hx, type: revolute, parent: base, origin: { xyz: [-0.2, -0.1, 0.0], rpy: [0.0, 0.3, 0.0] }, axis: [1, 0, 0] }
  - { name: hr_hy, type: revolute, origin: { xyz: [0.0, -0.05, 0.0] }, axis: [0, 1, 0] }
  - { name: hr_kn, type: prismatic, origin: { xyz: [0.0, 0.0, -0.2] }, axis: [0, 0, 1] }
  - { name: arm_yaw, type: revolute, parent: trunk, origin: { xyz: [0.0, 0.0, 0.1], rpy: [0.5, -0.2, 0.1] }, axis: [0, 0, 1] }
";

const NV: usize = 13;
const NQ: usize = 14;

/// The step of the conservation runs (2 s each), the plan's 1e-4. The passive runs meet 1e-9
/// at 5e-4 with room (drift ~1e-14), but with the joint springs of [`springs`] (about 40 rad/s
/// on the light links) 5e-4 gives 1.1e-9; each test prints its drift.
const DT: f64 = 1e-4;
const T_END: f64 = 2.0;

fn oracle(gravity: [f64; 3]) -> FloatingOracle<NV, NQ> {
    let model: NumericModel = match iqv_compiler::load_model_str("quad.yaml", QUAD) {
        Ok((model, _)) => model.numeric(None),
        Err(e) => panic!("model does not load: {e}"),
    };
    let mut o = FloatingOracle::new(&model).expect("oracle builds");
    o.set_gravity(Vector3::from(gravity));
    o
}

/// A random configuration (any quaternion: the simulator normalises it) and velocity.
fn state(seed: u64) -> (SVector<f64, NQ>, SVector<f64, NV>) {
    let mut rng = Rng::new(seed);
    (rng.svector(-1.5, 1.5), rng.svector(-1.0, 1.0))
}

/// `q` with a unit quaternion.
fn unit(mut q: SVector<f64, NQ>) -> SVector<f64, NQ> {
    let n = q.fixed_rows::<4>(3).norm();
    q.fixed_rows_mut::<4>(3).unscale_mut(n);
    q
}

fn run(
    model: &FloatingOracle<NV, NQ>,
    seed: u64,
    torque: Option<JointTorque<'_, NV, NQ>>,
) -> FloatingLog<NV, NQ> {
    let (q0, v0) = state(seed);
    let opts = FloatingOptions {
        log_every: 0.01,
        joint_torque: torque,
        ..FloatingOptions::new(DT)
    };
    simulate_floating(model, q0, v0, T_END, &opts).expect("the run succeeds")
}

/// Largest `|x(t) − x(0)|` over the log, divided by `scale`.
fn drift<const V: usize, const Q: usize, const K: usize>(
    log: &FloatingLog<V, Q>,
    scale: f64,
    x: impl Fn(&iqv_runtime::sim::floating::FloatingSample<V, Q>) -> SVector<f64, K>,
) -> f64 {
    let x0 = x(&log.rows()[0]);
    (log.rows().iter())
        .map(|r| (x(r) - x0).norm() / scale)
        .fold(0.0, f64::max)
}

fn linear(m: &Momentum<f64>) -> SVector<f64, 3> {
    m.linear
}

fn angular(m: &Momentum<f64>) -> SVector<f64, 3> {
    m.angular
}

/// Internal PD springs on the joints: forces between bodies, so they change neither `P` nor
/// `L_O` (the base wrench stays zero).
fn springs(_t: f64, q: &SVector<f64, NQ>, v: &SVector<f64, NV>, out: &mut [f64]) {
    for (j, tau) in out.iter_mut().enumerate() {
        *tau = -3.0 * q[7 + j] - 0.05 * v[6 + j];
    }
}

/// Zero gravity, passive and with internal joint torques, two random states: the world
/// linear and angular momentum stay constant to 1e-9 of their size over 2 s. The logged
/// momentum (the runtime's `momentum_world` from `M v`) is also checked against the oracle's
/// own, summed from the bodies' velocities.
#[test]
fn zero_gravity_conserves_the_world_momentum() {
    let o = oracle([0.0; 3]);
    let torque: JointTorque<'_, NV, NQ> = &springs;
    for seed in [1, 2] {
        for input in [None, Some(torque)] {
            let log = run(&o, seed, input);
            let m0 = log.rows()[0].momentum;
            assert!(m0.linear.norm() > 0.1 && m0.angular.norm() > 0.1);
            let dp = drift(&log, m0.linear.norm(), |r| linear(&r.momentum));
            let dl = drift(&log, m0.angular.norm(), |r| angular(&r.momentum));
            println!(
                "seed {seed}, joint torque {}: 2 s at dt {DT:e}: max |ΔP|/|P| {dp:.1e}, \
                 max |ΔL_O|/|L_O| {dl:.1e} (|P| {:.3}, |L_O| {:.3})",
                input.is_some(),
                m0.linear.norm(),
                m0.angular.norm()
            );
            assert!(dp < 1e-9 && dl < 1e-9, "{dp:e} {dl:e}");
            for r in log.rows().iter().step_by(50) {
                let own = o.momentum(&r.q, &r.v);
                assert!((own.linear - r.momentum.linear).norm() < 1e-12 * m0.linear.norm());
                assert!((own.angular - r.momentum.angular).norm() < 1e-12 * m0.angular.norm());
            }
            // The motion is not trivial: the base turns and the joints move.
            let last = log.rows()[log.len() - 1];
            assert!((last.v - log.rows()[0].v).amax() > 0.05);
        }
    }
}

/// The same check fails for a momentum taken wrongly on purpose: rows 0..6 of `M v` left in the
/// base frame (not rotated to the world), or the angular part about the base origin (not the
/// world origin). So the 1e-9 above is a real test of the simulated motion.
#[test]
fn the_conservation_check_catches_a_wrong_momentum() {
    let o = oracle([0.0; 3]);
    let log = run(&o, 1, None);
    let base_frame = |r: &iqv_runtime::sim::floating::FloatingSample<NV, NQ>| {
        let h = o.mass_matrix(&r.q) * r.v;
        SVector::<f64, 6>::from_fn(|i, _| h[i])
    };
    let about_base = |r: &iqv_runtime::sim::floating::FloatingSample<NV, NQ>| {
        let p = Vector3::new(r.q[0], r.q[1], r.q[2]);
        r.momentum.angular - p.cross(&r.momentum.linear)
    };
    let m0 = log.rows()[0].momentum;
    let scale = m0.linear.norm() + m0.angular.norm();
    let wrong_frame = drift(&log, scale, base_frame);
    let wrong_point = drift(&log, m0.angular.norm(), about_base);
    println!("base-frame momentum drifts {wrong_frame:.1e}, L about the base {wrong_point:.1e}");
    assert!(wrong_frame > 1e-2 && wrong_point > 1e-2);
}

/// Gravity along `−z`: `T + V` constant to 1e-9 of `|T| + |V|`, and the components gravity does
/// not act on, `P_x`, `P_y` (to 1e-9 of `|P|`) and `L_z` (to 1e-9 of `|L_O|`); `P_z` changes by
/// exactly `m g t`.
#[test]
fn gravity_keeps_energy_horizontal_momentum_and_vertical_angular_momentum() {
    let o = oracle([0.0, 0.0, -9.81]);
    let mass = 6.0 + 2.0 * (0.7 + 1.1) + 0.3 + 0.3 + 0.5;
    for seed in [4, 5] {
        let log = run(&o, seed, None);
        let r0 = log.rows()[0];
        let scale = r0.kinetic.abs() + r0.potential.abs();
        let de = drift(&log, scale, |r| {
            SVector::<f64, 1>::new(r.kinetic + r.potential)
        });
        let (p0, l0) = (r0.momentum.linear.norm(), r0.momentum.angular.norm());
        let dpxy = drift(&log, p0, |r| {
            r.momentum.linear.fixed_rows::<2>(0).into_owned()
        });
        let dlz = drift(&log, l0, |r| SVector::<f64, 1>::new(r.momentum.angular.z));
        let vmove = drift(&log, scale, |r| SVector::<f64, 1>::new(r.potential));
        println!(
            "seed {seed}: 2 s at dt {DT:e}: max |Δ(T+V)|/(|T|+|V|) {de:.1e}, max |ΔP_xy|/|P| \
             {dpxy:.1e}, max |ΔL_z|/|L_O| {dlz:.1e} (V moves by {vmove:.2} of |T|+|V|)"
        );
        assert!(
            de < 1e-9 && dpxy < 1e-9 && dlz < 1e-9,
            "{de:e} {dpxy:e} {dlz:e}"
        );
        assert!(vmove > 0.1, "gravity did work");
        let last = log.rows()[log.len() - 1];
        let dpz = last.momentum.linear.z - r0.momentum.linear.z;
        assert!((dpz + mass * 9.81 * T_END).abs() < 1e-9 * mass * 9.81 * T_END);
    }
}

/// The simulator's step is the oracle's own RK4 step (same embedded scheme, quaternion
/// normalised after the step), computed independently.
#[test]
fn steps_match_the_oracle_rk4() {
    let o = oracle([0.3, -0.2, -9.81]);
    let (q0, v0) = state(7);
    let q0 = unit(q0);
    let log = simulate_floating(&o, q0, v0, 0.05, &FloatingOptions::new(1e-3)).unwrap();
    let (mut q, mut v) = (q0, v0);
    let zero = SVector::<f64, NV>::zeros();
    for r in log.rows() {
        assert!(
            (r.q - q).amax() < 1e-12 && (r.v - v).amax() < 1e-12,
            "t = {}",
            r.t
        );
        (q, v) = o.rk4_step(&q, &v, &zero, 1e-3).unwrap();
    }
    assert_eq!(log.len(), 51);
    let names = FloatingLog::<NV, NQ>::names();
    let at = |n: &str| names.iter().position(|x| x == n);
    assert_eq!(names.len(), 1 + NQ + 2 * NV + 8);
    assert_eq!(
        (at("qw"), at("q1"), at("q7"), at("wz"), at("qd1")),
        (Some(7), Some(8), Some(14), Some(20), Some(21))
    );
    assert_eq!(
        (at("tau_nz"), at("tau1"), at("T"), at("Lz")),
        (Some(33), Some(34), Some(41), Some(48))
    );
    let csv = log.to_csv_string();
    let row1: Vec<f64> = csv
        .lines()
        .nth(2)
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(row1.len(), names.len());
    assert_eq!(
        (row1[0], row1[21], row1[41]),
        (log.rows()[1].t, log.rows()[1].v[6], log.rows()[1].kinetic)
    );
}

/// The trait impls forward to the oracle: the runtime's numeric forward dynamics (through
/// `Dynamics<NV, f64, NQ>`) agrees with the oracle's own and inverts its inverse dynamics.
#[test]
fn oracle_trait_impls_are_consistent() {
    let o = oracle([0.3, -0.2, -9.81]);
    let (q, v) = state(8);
    let q = unit(q);
    let tau = SVector::<f64, NV>::from_fn(|i, _| if i < 6 { 0.0 } else { 0.1 * i as f64 });
    let own = o.forward_dynamics(&q, &v, &tau).expect("regular");
    let vd = ForwardDynamics::forward_dynamics(&o, &q, &v, &tau).expect("regular");
    assert!((vd - own).amax() < 1e-12);
    assert!((Dynamics::inverse_dynamics(&o, &q, &v, &vd) - tau).amax() < 1e-10);
    let e = Dynamics::total_energy(&o, &q, &v);
    assert!((e - o.kinetic_energy(&q, &v) - o.potential_energy(&q)).abs() < 1e-12);
}

/// A joint torque that turns NaN, a state that is not finite and a massless body are errors
/// (with the log so far), not panics or NaN rows.
#[test]
fn bad_input_is_an_error() {
    let o = oracle([0.0, 0.0, -9.81]);
    let (q0, v0) = state(9);
    let nan_later = |t: f64, _: &SVector<f64, NQ>, _: &SVector<f64, NV>, out: &mut [f64]| {
        out[2] = if t > 0.01 { f64::NAN } else { 0.0 };
    };
    let opts = FloatingOptions {
        joint_torque: Some(&nan_later),
        ..FloatingOptions::new(1e-3)
    };
    let e = simulate_floating(&o, q0, v0, 0.1, &opts).unwrap_err();
    match e.error {
        SimError::NonFinite {
            t, quantity, index, ..
        } => assert!(t > 0.01 && quantity == "joint torque" && index == 8, "{e}"),
        other => panic!("{other}"),
    }
    assert!(
        !e.log.is_empty()
            && e.log
                .rows()
                .iter()
                .all(|r| r.v.iter().all(|x| x.is_finite()))
    );
    let mut v_inf = v0;
    v_inf[7] = f64::INFINITY;
    let e = simulate_floating(&o, q0, v_inf, 0.1, &FloatingOptions::new(1e-3)).unwrap_err();
    assert!(matches!(e.error, SimError::NonFinite { t, index: 7, .. } if t == 0.0));
    let massless = QUAD
        .replace(
            "mass: 0.3, com: [0.0, 0.0, -0.1]",
            "mass: 0.0, com: [0.0, 0.0, -0.1]",
        )
        .replace(
            "xx: 0.002, yy: 0.002, zz: 0.0002 } }\n  - { name: hr_hip",
            "xx: 0.0, yy: 0.0, zz: 0.0 } }\n  - { name: hr_hip",
        );
    let model = iqv_compiler::load_model_str("quad.yaml", &massless)
        .map(|(m, _)| m.numeric(None))
        .expect("loads");
    let o = FloatingOracle::<NV, NQ>::new(&model).expect("builds");
    let e = simulate_floating(&o, q0, v0, 0.1, &FloatingOptions::new(1e-3)).unwrap_err();
    assert_eq!(e.error, SimError::NotPositiveDefinite { t: 0.0 }, "{e}");
}

/// The generated solo12 without gravity: its generated forward dynamics with `τ + G(q)` (so
/// `M v̇ = τ − C v`), `G` and `V` zero; everything else is the generated model's. Its gravity
/// is baked into the module (no parameters), so this is how the zero-gravity run uses the
/// generated `LᵀDL` body.
struct Weightless(Solo12);

impl Mechanism<18, 19> for Weightless {
    const NAME: &'static str = "solo12 without gravity";
    const JOINT_NAMES: [&'static str; 18] = <Solo12 as Mechanism<18, 19>>::JOINT_NAMES;
    const PARAMETER_NAMES: &'static [&'static str] = &[];
}

impl Dynamics<18, f64, 19> for Weightless {
    fn mass_matrix_into(&self, q: &SVector<f64, 19>, out: &mut SMatrix<f64, 18, 18>) {
        self.0.mass_matrix_into(q, out);
    }
    fn coriolis_vector_into(
        &self,
        q: &SVector<f64, 19>,
        v: &SVector<f64, 18>,
        out: &mut SVector<f64, 18>,
    ) {
        self.0.coriolis_vector_into(q, v, out);
    }
    fn gravity_into(&self, _q: &SVector<f64, 19>, out: &mut SVector<f64, 18>) {
        out.fill(0.0);
    }
    fn friction_into(&self, v: &SVector<f64, 18>, out: &mut SVector<f64, 18>) {
        self.0.friction_into(v, out);
    }
    fn inverse_dynamics_into(
        &self,
        q: &SVector<f64, 19>,
        v: &SVector<f64, 18>,
        vd: &SVector<f64, 18>,
        out: &mut SVector<f64, 18>,
    ) {
        self.0.inverse_dynamics_into(q, v, vd, out);
        *out -= self.0.gravity(q);
    }
    fn kinetic_energy(&self, q: &SVector<f64, 19>, v: &SVector<f64, 18>) -> f64 {
        self.0.kinetic_energy(q, v)
    }
    fn potential_energy(&self, _q: &SVector<f64, 19>) -> f64 {
        0.0
    }
}

impl ForwardDynamics<18, f64, 19> for Weightless {
    fn forward_dynamics_into(
        &self,
        q: &SVector<f64, 19>,
        v: &SVector<f64, 18>,
        tau: &SVector<f64, 18>,
        out: &mut SVector<f64, 18>,
    ) -> Result<(), NotPositiveDefinite> {
        self.0
            .forward_dynamics_into(q, v, &(tau + self.0.gravity(q)), out)
    }
}

/// A random solo12 state: unit quaternion, joints in ±1.5 rad, `v` in ±1.
fn solo_state(seed: u64) -> (SVector<f64, 19>, SVector<f64, 18>) {
    let mut rng = Rng::new(seed);
    let q: SVector<f64, 19> = rng.svector(-1.5, 1.5);
    (unit_solo(q), rng.svector(-1.0, 1.0))
}

fn unit_solo(mut q: SVector<f64, 19>) -> SVector<f64, 19> {
    let n = q.fixed_rows::<4>(3).norm();
    q.fixed_rows_mut::<4>(3).unscale_mut(n);
    q
}

fn solo_run<M: ForwardDynamics<18, f64, 19>>(model: &M, seed: u64) -> FloatingLog<18, 19> {
    let (q0, v0) = solo_state(seed);
    let opts = FloatingOptions {
        log_every: 0.01,
        ..FloatingOptions::new(DT)
    };
    simulate_floating(model, q0, v0, T_END, &opts).expect("the run succeeds")
}

/// The generated solo12 in zero gravity: the world linear and angular momentum stay constant
/// to 1e-9 of their size over 2 s (the generated forward dynamics in every RK4 stage).
#[test]
fn generated_solo12_in_zero_gravity_conserves_the_world_momentum() {
    let model = Weightless(Solo12::default());
    for seed in [21, 22] {
        let log = solo_run(&model, seed);
        let m0 = log.rows()[0].momentum;
        assert!(m0.linear.norm() > 0.1 && m0.angular.norm() > 0.01);
        let dp = drift(&log, m0.linear.norm(), |r| linear(&r.momentum));
        let dl = drift(&log, m0.angular.norm(), |r| angular(&r.momentum));
        println!(
            "solo12 seed {seed}, zero gravity: 2 s at dt {DT:e}: max |ΔP|/|P| {dp:.1e}, \
             max |ΔL_O|/|L_O| {dl:.1e} (|P| {:.3}, |L_O| {:.3})",
            m0.linear.norm(),
            m0.angular.norm()
        );
        assert!(dp < 1e-9 && dl < 1e-9, "{dp:e} {dl:e}");
        let last = log.rows()[log.len() - 1];
        assert!(
            (last.v - log.rows()[0].v).amax() > 0.05,
            "the motion is not trivial"
        );
    }
}

/// The generated solo12 under its own gravity (`−9.81 z`): `T + V` constant to 1e-9 of
/// `|T| + |V|`, `P_x`, `P_y` and `L_z` to 1e-9 of `|P|`, `|L_O|`.
#[test]
fn generated_solo12_under_gravity_conserves_energy() {
    let model = Solo12::default();
    for seed in [23, 24] {
        let log = solo_run(&model, seed);
        let r0 = log.rows()[0];
        let scale = r0.kinetic.abs() + r0.potential.abs();
        let de = drift(&log, scale, |r| {
            SVector::<f64, 1>::new(r.kinetic + r.potential)
        });
        let (p0, l0) = (r0.momentum.linear.norm(), r0.momentum.angular.norm());
        let dpxy = drift(&log, p0, |r| {
            r.momentum.linear.fixed_rows::<2>(0).into_owned()
        });
        let dlz = drift(&log, l0, |r| SVector::<f64, 1>::new(r.momentum.angular.z));
        let vmove = drift(&log, scale, |r| SVector::<f64, 1>::new(r.potential));
        println!(
            "solo12 seed {seed}, gravity: 2 s at dt {DT:e}: max |Δ(T+V)|/(|T|+|V|) {de:.1e}, \
             max |ΔP_xy|/|P| {dpxy:.1e}, max |ΔL_z|/|L_O| {dlz:.1e} (V moves by {vmove:.2})"
        );
        assert!(
            de < 1e-9 && dpxy < 1e-9 && dlz < 1e-9,
            "{de:e} {dpxy:e} {dlz:e}"
        );
        assert!(vmove > 0.1, "gravity did work");
    }
}

/// The generated solo12's simulated steps are the oracle's own RK4 steps (its independent
/// forward dynamics), to 1e-10 of the state's size over 50 steps.
#[test]
fn generated_solo12_steps_match_the_oracle_rk4() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../models/solo12.yaml");
    let src = std::fs::read_to_string(path).expect("models/solo12.yaml");
    let (model, _) = iqv_compiler::load_model_str("solo12.yaml", &src).expect("loads");
    let o = FloatingOracle::<18, 19>::new(&model.numeric(None)).expect("builds");
    let (q0, v0) = solo_state(25);
    let log = simulate_floating(
        &Solo12::default(),
        q0,
        v0,
        0.05,
        &FloatingOptions::new(1e-3),
    )
    .expect("the run succeeds");
    let (mut q, mut v) = (q0, v0);
    let zero = SVector::<f64, 18>::zeros();
    for r in log.rows() {
        let scale = 1.0 + v.amax();
        assert!(
            (r.q - q).amax() < 1e-10 * scale && (r.v - v).amax() < 1e-10 * scale,
            "t = {}",
            r.t
        );
        (q, v) = o.rk4_step(&q, &v, &zero, 1e-3).expect("regular");
    }
    assert_eq!(log.len(), 51);
}
