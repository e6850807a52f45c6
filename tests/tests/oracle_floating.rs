//! Self-tests of the floating-base oracle (`iqv_tests::oracle_floating`): its algorithms against
//! each other (Newton–Euler, composite rigid bodies, energies, momentum), finite differences,
//! closed forms for one free rigid body, the fixed-base oracle on the joint block, the runtime's
//! `floating` module on the conventions, and conservation along its own simulation.

use iqv_compiler::model::NumericModel;
use iqv_runtime::floating;
use iqv_tests::oracle::Oracle;
use iqv_tests::oracle_floating::{quaternion_rotation, FloatingOracle};
use iqv_tests::rng::Rng;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// A quadruped-like tree: a trunk with an off-centre centre of mass and a full inertia, two
/// three-joint legs (one ending in a prismatic joint, tilted joint origins, a non-principal
/// axis), an arm on the trunk, and named frames on the trunk and the feet. Gravity is tilted
/// so every component matters.
const QUAD: &str = "name: quad
base: floating
gravity: [0.3, -0.2, -9.81]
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
frames:
  - { name: imu, link: trunk, origin: { xyz: [0.05, 0.0, 0.04], rpy: [0.0, 0.0, 0.3] } }
  - { name: fl_foot, link: fl_shank, origin: { xyz: [0.0, 0.0, -0.2] } }
  - { name: hr_foot, link: hr_shank, origin: { xyz: [0.0, 0.0, -0.1] } }
";

const NJ: usize = 7;
const NV: usize = 13;
const NQ: usize = 14;

fn numeric(yaml: &str) -> NumericModel {
    match iqv_compiler::load_model_str("quad.yaml", yaml) {
        Ok((model, _)) => model.numeric(None),
        Err(e) => panic!("model does not load: {e}"),
    }
}

fn oracle() -> FloatingOracle<NV, NQ> {
    FloatingOracle::new(&numeric(QUAD)).expect("oracle builds")
}

fn state(rng: &mut Rng) -> (SVector<f64, NQ>, SVector<f64, NV>, SVector<f64, NV>) {
    rng.floating_state(1.0, 2.0)
}

/// Largest `|a − b| / max(1, |b|)` over the entries.
fn rel<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>, b: &SMatrix<f64, R, C>) -> f64 {
    (a - b)
        .iter()
        .zip(b.iter())
        .map(|(d, y)| d.abs() / y.abs().max(1.0))
        .fold(0.0, f64::max)
}

#[test]
fn construction_checks_the_model() {
    let fixed = numeric(
        "name: arm\nlinks: [{ name: l, joint: j, mass: 1 }]\njoints: [{ name: j, type: revolute, dh: {a: 1} }]\n",
    );
    assert!(FloatingOracle::<7, 8>::new(&fixed)
        .unwrap_err()
        .contains("fixed base"));
    let e = FloatingOracle::<12, 13>::new(&numeric(QUAD)).unwrap_err();
    assert!(e.contains("n_v = 13"), "{e}");
}

/// RNEA is affine in `v̇`: its central differences are the columns of `M`.
#[test]
fn mass_matrix_is_the_rnea_derivative_in_vdot() {
    let o = oracle();
    let mut rng = Rng::new(1);
    let mut worst = 0.0f64;
    for _ in 0..50 {
        let (q, v, vd) = state(&mut rng);
        let m = o.mass_matrix(&q);
        // Affine in v̇, so a step of 1 is exact up to rounding.
        let h = 1.0;
        let mut fd = SMatrix::<f64, NV, NV>::zeros();
        for k in 0..NV {
            let mut e = SVector::<f64, NV>::zeros();
            e[k] = h;
            let col = (o.inverse_dynamics(&q, &v, &(vd + e))
                - o.inverse_dynamics(&q, &v, &(vd - e)))
                / (2.0 * h);
            fd.set_column(k, &col);
        }
        worst = worst.max(rel(&m, &fd));
        assert!((m - m.transpose()).amax() < 1e-14, "symmetric");
        assert!(m.cholesky().is_some(), "positive definite");
    }
    println!("M vs d RNEA / d v̇: {worst:.1e}");
    assert!(worst < 1e-12, "{worst:e}");
}

/// `M` does not depend on the base pose; `C v` is RNEA without acceleration and gravity, and
/// gravity superposes: `RNEA(q, v, 0) − G = C v`.
#[test]
fn coriolis_is_rnea_without_acceleration_minus_gravity() {
    let o = oracle();
    let mut rng = Rng::new(2);
    for _ in 0..50 {
        let (q, v, _) = state(&mut rng);
        let (q2, _, _) = state(&mut rng);
        let mut moved = q2;
        for i in 7..NQ {
            moved[i] = q[i];
        }
        assert!(rel(&o.mass_matrix(&moved), &o.mass_matrix(&q)) < 1e-13);
        let zero = SVector::<f64, NV>::zeros();
        let cv = o.inverse_dynamics(&q, &v, &zero) - o.gravity(&q);
        assert!(rel(&cv, &o.coriolis(&q, &v)) < 1e-12);
        // C v is quadratic in v.
        assert!(rel(&o.coriolis(&q, &(v * 2.0)), &(o.coriolis(&q, &v) * 4.0)) < 1e-12);
    }
}

/// The kinetic energy from the bodies' velocities is `½ vᵀ M v`, and the momentum from them is
/// rows 0..6 of `M v` moved into world axes by the runtime's `floating::momentum_world`.
#[test]
fn energy_and_momentum_agree_with_the_mass_matrix() {
    let o = oracle();
    let mut rng = Rng::new(3);
    for _ in 0..100 {
        let (q, v, _) = state(&mut rng);
        let m = o.mass_matrix(&q);
        let t = o.kinetic_energy(&q, &v);
        assert!((t - 0.5 * v.dot(&(m * v))).abs() < 1e-13 * t.max(1.0));
        let ours = o.momentum(&q, &v);
        let rt = floating::momentum_world(&q, &m, &v);
        assert!((ours.linear - rt.linear).amax() < 1e-13);
        assert!((ours.angular - rt.angular).amax() < 1e-13);
    }
}

/// With the base fixed (zero base twist and acceleration) the joint rows are the fixed-base
/// oracle's at the same joint angles, gravity seen in base axes; the joint block of `M` is the
/// fixed-base `M` at any base pose.
#[test]
fn joint_block_matches_the_fixed_base_oracle() {
    let nm = numeric(QUAD);
    let o = oracle();
    let fixed = Oracle::<NJ>::new(&nm).expect("fixed oracle");
    let mut rng = Rng::new(4);
    let mut worst = 0.0f64;
    for _ in 0..100 {
        let (q, v, vd) = state(&mut rng);
        let qj = SVector::<f64, NJ>::from_fn(|i, _| q[7 + i]);
        let vj = SVector::<f64, NJ>::from_fn(|i, _| v[6 + i]);
        let vdj = SVector::<f64, NJ>::from_fn(|i, _| vd[6 + i]);
        let mut vf = v;
        let mut vdf = vd;
        for i in 0..6 {
            vf[i] = 0.0;
            vdf[i] = 0.0;
        }
        let (rb, _) = o.base_pose(&q);
        let g_base = rb.transpose() * o.gravity_vector();
        let tau = o.inverse_dynamics(&q, &vf, &vdf);
        let tj = SVector::<f64, NJ>::from_fn(|i, _| tau[6 + i]);
        worst = worst.max(rel(&tj, &fixed.rnea(&qj, &vj, &vdj, &g_base)));
        let m = o.mass_matrix(&q);
        let mj = SMatrix::<f64, NJ, NJ>::from_fn(|r, c| m[(6 + r, 6 + c)]);
        worst = worst.max(rel(&mj, &fixed.mass_matrix(&qj)));
    }
    println!("joint block vs fixed-base oracle: {worst:.1e}");
    assert!(worst < 1e-12, "{worst:e}");
}

/// One free rigid body (the root, one massless joint): `M` is its spatial inertia about the base
/// origin, and the base wrench is Newton–Euler in the body frame by hand,
/// `f = m (v̇_c + ω × v_c) − m Rᵀg` at the centre of mass, `n_c = I ω̇ + ω × I ω`, moved to the
/// base origin.
#[test]
fn single_rigid_body_by_hand() {
    let yaml = "name: brick
base: floating
gravity: [0.1, 0.2, -9.81]
links:
  - { name: body, joint: base, mass: 2.5, com: [0.1, -0.05, 0.2], inertia: { xx: 0.02, yy: 0.03, zz: 0.04, xy: 0.001, xz: -0.002, yz: 0.003 } }
joints:
  - { name: idle, type: revolute, parent: body, origin: { xyz: [0, 0, 0] }, axis: [0, 0, 1] }
";
    let nm = numeric(yaml);
    let o = FloatingOracle::<7, 8>::new(&nm).unwrap();
    let (m, c) = (2.5, Vector3::new(0.1, -0.05, 0.2));
    let ic = Matrix3::new(0.02, 0.001, -0.002, 0.001, 0.03, 0.003, -0.002, 0.003, 0.04);
    let g = Vector3::new(0.1, 0.2, -9.81);
    let mut rng = Rng::new(5);
    for _ in 0..50 {
        let mut q: SVector<f64, 8> = rng.svector(-1.0, 1.0);
        let n = q.fixed_rows::<4>(3).norm();
        for i in 3..7 {
            q[i] /= n;
        }
        let v: SVector<f64, 7> = rng.svector(-1.0, 1.0);
        let vd: SVector<f64, 7> = rng.svector(-1.0, 1.0);
        let r = quaternion_rotation(q[3], q[4], q[5], q[6]);
        let (vb, w) = (
            v.fixed_rows::<3>(0).into_owned(),
            v.fixed_rows::<3>(3).into_owned(),
        );
        let (ab, dw) = (
            vd.fixed_rows::<3>(0).into_owned(),
            vd.fixed_rows::<3>(3).into_owned(),
        );
        // Body-frame velocity and acceleration of the centre of mass (Coriolis form).
        let vc = vb + w.cross(&c);
        let f = (ab + dw.cross(&c) + w.cross(&vc)) * m - r.transpose() * g * m;
        let nc = ic * dw + w.cross(&(ic * w));
        let n0 = nc + c.cross(&f);
        let tau = o.inverse_dynamics(&q, &v, &vd);
        for i in 0..3 {
            assert!(
                (tau[i] - f[i]).abs() < 1e-12,
                "force {i}: {} vs {}",
                tau[i],
                f[i]
            );
            assert!((tau[3 + i] - n0[i]).abs() < 1e-12, "moment {i}");
        }
        assert_eq!(tau[6], 0.0);
        let mm = o.mass_matrix(&q);
        let cx = c.cross_matrix();
        let spatial = [
            [Matrix3::identity() * m, -cx * m],
            [cx * m, ic - cx * cx * m],
        ];
        for (bi, row) in spatial.iter().enumerate() {
            for (bj, block) in row.iter().enumerate() {
                let got = mm.fixed_view::<3, 3>(3 * bi, 3 * bj).into_owned();
                assert!((got - block).amax() < 1e-14, "block ({bi}, {bj})");
            }
        }
    }
}

/// The oracle's `G(q) v` is the runtime's `floating::configuration_rate`, and both are the rate of
/// `q ⊕ v dt` (runtime `integrate`); frame Jacobians times `v` are the central differences of the
/// frame poses along it (linear rows world velocity, angular rows world ω).
#[test]
fn jacobians_match_finite_differences_along_integrate() {
    let o = oracle();
    let mut rng = Rng::new(6);
    let h = 1e-6;
    let mut worst = 0.0f64;
    for _ in 0..50 {
        let (q, v, _) = state(&mut rng);
        let rate = o.configuration_rate(&q, &v);
        assert!((rate - floating::configuration_rate(&q, &v)).amax() < 1e-14);
        let (qp, qm) = (
            floating::integrate(&q, &v, h),
            floating::integrate(&q, &v, -h),
        );
        assert!(((qp - qm) / (2.0 * h) - rate).amax() < 1e-8);
        let poses = |q: &SVector<f64, NQ>| {
            let mut p = o.body_poses(q);
            p.extend(o.named_frame_poses(q));
            p
        };
        let mut jacs = o.body_jacobians(&q);
        jacs.extend(o.named_frame_jacobians(&q));
        let (pp, pm) = (poses(&qp), poses(&qm));
        assert_eq!(jacs.len(), 1 + NJ + 3);
        for (k, jac) in jacs.iter().enumerate() {
            let jv = jac * v;
            let lin = (pp[k].1 - pm[k].1) / (2.0 * h);
            let ang = iqv_runtime::so3::log(&(pp[k].0 * pm[k].0.transpose())) / (2.0 * h);
            for i in 0..3 {
                worst = worst
                    .max((jv[i] - lin[i]).abs())
                    .max((jv[3 + i] - ang[i]).abs());
            }
        }
    }
    println!("J v vs finite differences of the poses: {worst:.1e}");
    assert!(worst < 1e-8, "{worst:e}");
}

/// `J̇ v` of the named frames is the central difference of `J(q(t)) v` along `q(t) = q ⊕ v t`
/// (`v` constant): the frame acceleration is then `J v̇ + J̇ v`.
#[test]
fn jdot_v_matches_finite_differences_of_the_jacobian() {
    let o = oracle();
    let mut rng = Rng::new(10);
    let h = 1e-6;
    let mut worst = 0.0f64;
    for _ in 0..50 {
        let (q, v, _) = state(&mut rng);
        let (qp, qm) = (
            floating::integrate(&q, &v, h),
            floating::integrate(&q, &v, -h),
        );
        let (jp, jm) = (o.named_frame_jacobians(&qp), o.named_frame_jacobians(&qm));
        for (k, jdv) in o.named_frame_jdot_v(&q, &v).iter().enumerate() {
            let fd = (jp[k] - jm[k]) * v / (2.0 * h);
            worst = worst.max(rel(jdv, &fd));
        }
    }
    println!("J̇ v vs finite differences of J v: {worst:.1e}");
    assert!(worst < 1e-7, "{worst:e}");
}

/// Forward dynamics inverts Newton–Euler at 100 random states.
#[test]
fn forward_dynamics_inverts_rnea() {
    let o = oracle();
    let mut rng = Rng::new(7);
    let mut worst = 0.0f64;
    for _ in 0..100 {
        let (q, v, vd) = state(&mut rng);
        let tau = o.inverse_dynamics(&q, &v, &vd);
        let back = o
            .forward_dynamics(&q, &v, &tau)
            .expect("M positive definite");
        worst = worst.max(rel(&back, &vd));
    }
    println!("FD(ID(v̇)) vs v̇: {worst:.1e}");
    assert!(worst < 1e-10, "{worst:e}");
}

/// Along a short driven run of the oracle's own forward dynamics, `dT/dt = vᵀ(τ − G)` (central
/// differences of `T` against the power at the same instant), and `T + V` changes by the work
/// of `τ`.
#[test]
fn power_balance_along_a_short_run() {
    let o = oracle();
    let mut rng = Rng::new(8);
    let (mut q, mut v, _) = state(&mut rng);
    // Moderate torques: the light shanks (2e-4 kg m²) would otherwise spin up to hundreds of
    // rad/s within the run, and the finite differences would measure the step, not the model.
    let tau: SVector<f64, NV> = rng.svector(-0.3, 0.3);
    let dt = 1e-4;
    let mut traj = vec![(q, v)];
    for _ in 0..200 {
        (q, v) = o.rk4_step(&q, &v, &tau, dt).expect("regular");
        traj.push((q, v));
    }
    let t = |k: usize| o.kinetic_energy(&traj[k].0, &traj[k].1);
    let e = |k: usize| t(k) + o.potential_energy(&traj[k].0);
    let power = |k: usize| traj[k].1.dot(&(tau - o.gravity(&traj[k].0)));
    let mut worst = 0.0f64;
    let mut work = 0.0;
    for k in 1..traj.len() - 1 {
        let dtdt = (t(k + 1) - t(k - 1)) / (2.0 * dt);
        worst = worst.max((dtdt - power(k)).abs() / power(k).abs().max(1.0));
    }
    for k in 0..traj.len() - 1 {
        // Simpson on each step would need midpoints; the trapezoid is second order.
        work += 0.5 * dt * (traj[k].1.dot(&tau) + traj[k + 1].1.dot(&tau));
    }
    let balance = (e(traj.len() - 1) - e(0) - work).abs() / work.abs().max(1.0);
    let vmax = traj.iter().map(|(_, v)| v.amax()).fold(0.0, f64::max);
    println!("dT/dt vs vᵀ(τ − G): {worst:.1e}; energy balance {balance:.1e} (max |v| {vmax:.1})");
    assert!(worst < 1e-6, "{worst:e}");
    assert!(balance < 1e-6, "{balance:e}");
}

/// Passive in zero gravity, from a random state: linear and angular momentum (world, about the
/// world origin) and the energy stay constant along the oracle's own RK4 run.
#[test]
fn momentum_is_conserved_in_zero_gravity() {
    let mut o = oracle();
    o.set_gravity(Vector3::zeros());
    let mut rng = Rng::new(9);
    let (mut q, mut v, _) = state(&mut rng);
    let zero = SVector::<f64, NV>::zeros();
    let p0 = o.momentum(&q, &v);
    let e0 = o.kinetic_energy(&q, &v);
    let dt = 1e-3;
    for _ in 0..500 {
        (q, v) = o.rk4_step(&q, &v, &zero, dt).expect("regular");
    }
    let p1 = o.momentum(&q, &v);
    let dl = (p1.linear - p0.linear).norm() / p0.linear.norm();
    let da = (p1.angular - p0.angular).norm() / p0.angular.norm();
    let de = (o.kinetic_energy(&q, &v) - e0).abs() / e0;
    println!(
        "0.5 s passive, dt 1e-3: |ΔP|/|P| {dl:.1e}, |ΔL|/|L| {da:.1e}, |ΔT|/T {de:.1e} (|P| {:.3}, |L| {:.3})",
        p0.linear.norm(),
        p0.angular.norm()
    );
    assert!(dl < 1e-9 && da < 1e-9 && de < 1e-9, "{dl:e} {da:e} {de:e}");
    assert!(p0.linear.norm() > 0.1 && p0.angular.norm() > 0.1);
}

/// A random floating tree of 8 joints (random parents, listed children first, revolute and
/// prismatic, random unit axes and joint origins, off-centre masses): the same cross-checks as
/// on the quadruped, so the oracle does not pass by the shape of one fixture.
fn random_tree(rng: &mut Rng) -> String {
    let f = |x: f64| format!("{x:.6}");
    let mut links = vec![format!(
        "  - {{ name: root, joint: base, mass: {}, com: [{}, {}, {}], inertia: {{ xx: 0.05, yy: 0.07, zz: 0.09, xy: 0.004 }} }}",
        f(rng.uniform(1.0, 4.0)),
        f(rng.uniform(-0.1, 0.1)),
        f(rng.uniform(-0.1, 0.1)),
        f(rng.uniform(-0.1, 0.1))
    )];
    let mut joints = Vec::new();
    for i in 0..8 {
        let parent = match (rng.next_u64() % (i as u64 + 1)) as usize {
            0 => "base".to_string(),
            p => format!("l{}", p - 1),
        };
        let kind = if rng.uniform(0.0, 1.0) < 0.25 {
            "prismatic"
        } else {
            "revolute"
        };
        let axis: SVector<f64, 3> = rng.svector(-1.0, 1.0);
        let axis = axis / axis.norm();
        // Axes at full precision: six decimals would miss unit length by more than the
        // lowering allows.
        joints.push(format!(
            "  - {{ name: j{i}, type: {kind}, parent: {parent}, origin: {{ xyz: [{}, {}, {}], rpy: [{}, {}, {}] }}, axis: [{:?}, {:?}, {:?}] }}",
            f(rng.uniform(-0.3, 0.3)),
            f(rng.uniform(-0.3, 0.3)),
            f(rng.uniform(-0.3, 0.3)),
            f(rng.uniform(-1.0, 1.0)),
            f(rng.uniform(-1.0, 1.0)),
            f(rng.uniform(-1.0, 1.0)),
            axis[0],
            axis[1],
            axis[2]
        ));
        let (a, b, c) = (
            rng.uniform(1.0, 2.0),
            rng.uniform(1.0, 2.0),
            rng.uniform(1.0, 2.0),
        );
        links.push(format!(
            "  - {{ name: l{i}, joint: j{i}, mass: {}, com: [{}, {}, {}], inertia: {{ xx: {}, yy: {}, zz: {}, yz: {} }} }}",
            f(rng.uniform(0.2, 1.5)),
            f(rng.uniform(-0.2, 0.2)),
            f(rng.uniform(-0.2, 0.2)),
            f(rng.uniform(-0.2, 0.2)),
            f(a * 1e-2),
            f(b * 1e-2),
            f(c * 1e-2),
            f(0.1e-2)
        ));
    }
    joints.reverse();
    format!(
        "name: tree\nbase: floating\ngravity: [0.5, 0.3, -9.81]\nlinks:\n{}\njoints:\n{}\n",
        links.join("\n"),
        joints.join("\n")
    )
}

#[test]
fn random_trees_pass_the_same_cross_checks() {
    let mut rng = Rng::new(11);
    let (mut worst, mut worst_fd) = (0.0f64, 0.0f64);
    for _ in 0..10 {
        let yaml = random_tree(&mut rng);
        let nm = numeric(&yaml);
        let o = FloatingOracle::<14, 15>::new(&nm).expect("oracle builds");
        let fixed = Oracle::<8>::new(&nm).expect("fixed oracle");
        for _ in 0..10 {
            let mut q: SVector<f64, 15> = rng.svector(-2.0, 2.0);
            let n = q.fixed_rows::<4>(3).norm();
            for i in 3..7 {
                q[i] /= n;
            }
            let v: SVector<f64, 14> = rng.svector(-1.0, 1.0);
            let vd: SVector<f64, 14> = rng.svector(-1.0, 1.0);
            let m = o.mass_matrix(&q);
            assert!(m.cholesky().is_some());
            let id = |a: &SVector<f64, 14>| o.inverse_dynamics(&q, &v, a);
            for k in 0..14 {
                let mut e = SVector::<f64, 14>::zeros();
                e[k] = 1.0;
                worst = worst.max(rel(&(id(&(vd + e)) - id(&vd)), &m.column(k).into_owned()));
            }
            let t = o.kinetic_energy(&q, &v);
            worst = worst.max((t - 0.5 * v.dot(&(m * v))).abs() / t.max(1.0));
            let mo = o.momentum(&q, &v);
            let rt = floating::momentum_world(&q, &m, &v);
            worst = worst.max(
                (mo.linear - rt.linear)
                    .amax()
                    .max((mo.angular - rt.angular).amax()),
            );
            let qj = SVector::<f64, 8>::from_fn(|i, _| q[7 + i]);
            let mj = SMatrix::<f64, 8, 8>::from_fn(|r, c| m[(6 + r, 6 + c)]);
            worst = worst.max(rel(&mj, &fixed.mass_matrix(&qj)));
            let back = o.forward_dynamics(&q, &v, &id(&vd)).expect("regular");
            worst_fd = worst_fd.max(rel(&back, &vd));
        }
    }
    println!("random floating trees: {worst:.1e} (FD∘ID {worst_fd:.1e})");
    assert!(worst < 1e-12, "{worst:e}");
    assert!(worst_fd < 1e-10, "{worst_fd:e}");
}

/// The oracle against Pinocchio on solo12: `tests/pinocchio/floating_oracle.py` writes the model
/// and Pinocchio's results into `$IQV_PIN_FLOATING` and runs this (not part of CI).
#[test]
#[ignore = "needs Pinocchio: run tests/pinocchio/floating_oracle.py"]
fn pinocchio_solo12() {
    let Ok(dir) = std::env::var("IQV_PIN_FLOATING") else {
        println!("IQV_PIN_FLOATING not set: nothing to compare");
        return;
    };
    let dir = std::path::Path::new(&dir);
    let yaml = std::fs::read_to_string(dir.join("solo12_floating.yaml")).expect("model file");
    let o = FloatingOracle::<18, 19>::new(&numeric(&yaml)).expect("oracle builds");
    let text = std::fs::read_to_string(dir.join("states.txt")).expect("states file");
    let mut worst: Vec<(String, f64)> = Vec::new();
    let mut note = |what: &str, d: f64| match worst.iter_mut().find(|(w, _)| w == what) {
        Some((_, x)) => *x = x.max(d),
        None => worst.push((what.to_string(), d)),
    };
    let mut states = 0;
    for block in text.split("\n\n").filter(|b| !b.trim().is_empty()) {
        let row = |key: &str| -> Vec<f64> {
            let line = (block.lines())
                .find(|l| l.split(' ').next() == Some(key))
                .unwrap_or_else(|| panic!("no `{key}` row"));
            line.split(' ')
                .skip(1)
                .map(|x| x.parse().unwrap())
                .collect()
        };
        let q = SVector::<f64, 19>::from_column_slice(&row("q"));
        let v = SVector::<f64, 18>::from_column_slice(&row("v"));
        let a = SVector::<f64, 18>::from_column_slice(&row("a"));
        let d = |x: &[f64], y: &[f64]| {
            (x.iter().zip(y))
                .map(|(a, b)| (a - b).abs() / b.abs().max(1.0))
                .fold(0.0, f64::max)
        };
        note(
            "τ (rnea)",
            d(o.inverse_dynamics(&q, &v, &a).as_slice(), &row("tau")),
        );
        // Row-major from numpy; M is symmetric, so the order does not matter.
        note("M (crba)", d(o.mass_matrix(&q).as_slice(), &row("M")));
        note("G", d(o.gravity(&q).as_slice(), &row("g")));
        note("T", d(&[o.kinetic_energy(&q, &v)], &row("T")));
        note("V", d(&[o.potential_energy(&q)], &row("V")));
        let tau_r = SVector::<f64, 18>::from_column_slice(&row("tau_r"));
        let fd = o
            .forward_dynamics(&q, &v, &tau_r)
            .expect("M positive definite");
        note("FD (aba)", d(fd.as_slice(), &row("aba")));
        let sv = o.mass_matrix(&q).singular_values();
        note("(cond M, not a difference)", sv.max() / sv.min());
        let jacs = o.named_frame_jacobians(&q);
        let poses = o.named_frame_poses(&q);
        let jdv = o.named_frame_jdot_v(&q, &v);
        for (k, foot) in ["fl_foot", "fr_foot", "hl_foot", "hr_foot"]
            .iter()
            .enumerate()
        {
            let j = row(&format!("J_{foot}"));
            // numpy writes row-major, nalgebra stores column-major.
            let ours: Vec<f64> = (0..6)
                .flat_map(|r| (0..18).map(move |c| (r, c)))
                .map(|(r, c)| jacs[k][(r, c)])
                .collect();
            note("foot J (LOCAL_WORLD_ALIGNED)", d(&ours, &j));
            note(
                "foot position",
                d(poses[k].1.as_slice(), &row(&format!("p_{foot}"))),
            );
            note(
                "foot J̇ v (classical, LWA)",
                d(jdv[k].as_slice(), &row(&format!("a_{foot}"))),
            );
        }
        states += 1;
    }
    println!("oracle vs Pinocchio, solo12 floating, {states} states (max |Δ| / max(1, |x|)):");
    for (what, x) in &worst {
        println!("  {what:<32} {x:.1e}");
    }
    assert!(states >= 100, "{states} states");
    for (what, x) in &worst {
        // FD solves with M, whose condition number (light legs under a 1.2 kg trunk) is
        // printed: its rounding is that times ε.
        let bound = match what.as_str() {
            "FD (aba)" => 1e-9,
            "(cond M, not a difference)" => f64::INFINITY,
            _ => 1e-13,
        };
        assert!(*x < bound, "{what}: {x:e}");
    }
}
