//! The quick-return and toggle mechanisms: the chapter's Φ_Q and L (eqs. 42–43, 51–52) at random
//! manifold states, passive constrained motion, and the closed-loop claims of mechanisms.md §7.

use iqv_models::quick_return::QuickReturn;
use iqv_models::toggle::Toggle;
use iqv_runtime::constrained::{forward_dynamics, solve_dependent, Baumgarte};
use iqv_runtime::control::fung::{Actuation, Switching};
use iqv_runtime::nalgebra::{SMatrix, SVector, Vector2, Vector3};
use iqv_runtime::{Constraints, CoriolisMatrix, Dynamics, ReducedMap};
use iqv_tests::fung::{run_mechanism, MechRun};
use iqv_tests::rng::Rng;
use std::f64::consts::PI;

const PHI0: f64 = std::f64::consts::FRAC_PI_2; // toggle arm angle (r2 = √2 · r1)

fn passive<
    const N: usize,
    const K: usize,
    M: Dynamics<N> + CoriolisMatrix<N> + Constraints<N, K>,
>(
    m: &M,
    q0: SVector<f64, N>,
    qd_dir: SVector<f64, N>,
) -> (f64, f64) {
    let (mut q, mut qd) = (q0, qd_dir);
    let e0 = m.total_energy(&q, &qd);
    let zero = SVector::<f64, N>::zeros();
    let (mut drift, mut de, mut scale) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..20_000 {
        (q, qd) = iqv_runtime::constrained::rk4_step::<N, K, _>(
            m,
            &q,
            &qd,
            &zero,
            1e-4,
            Baumgarte::default(),
        )
        .unwrap();
        drift = drift.max(m.constraint(&q).amax());
        de = de.max((m.total_energy(&q, &qd) - e0).abs());
        scale = scale.max(m.kinetic_energy(&q, &qd));
    }
    let _ = forward_dynamics::<N, K, M>;
    (drift, de / scale)
}

#[test]
fn quick_return_constraint_jacobian_and_reduced_map() {
    let m = QuickReturn::default();
    let (d, r, l, s) = (0.4, 0.2, 0.85, 2.167);
    let mut rng = Rng::new(2);
    for _ in 0..100 {
        let theta = rng.uniform(-PI, PI);
        let phi = (r * theta.sin()).atan2(d + r * theta.cos());
        let beta = (l * (1.0 - phi.cos()) / s).asin();
        let q = Vector3::new(phi, beta, theta);
        assert!(m.constraint(&q).amax() < 1e-14);
        let jq = m.constraint_jacobian(&q);
        let want = SMatrix::<f64, 2, 3>::new(
            phi.cos() * (d + r * theta.cos()) + r * theta.sin() * phi.sin(),
            0.0,
            -r * phi.sin() * theta.sin() - r * theta.cos() * phi.cos(),
            -l * phi.sin(),
            s * beta.cos(),
            0.0,
        );
        assert!((jq - want).amax() < 1e-14, "(42)\n{jq}{want}");
        let mut lm = SMatrix::<f64, 3, 1>::zeros();
        m.reduced_map_into(&q, &mut lm).unwrap();
        let dphi = (d * r * theta.cos() + r * r) / (d * d + r * r + 2.0 * d * r * theta.cos());
        let dbeta = l * phi.sin() * dphi / (s * beta.cos());
        assert!(
            (lm - Vector3::new(dphi, dbeta, 1.0)).amax() < 1e-12,
            "(43): {lm}"
        );
        assert!((jq * lm).amax() < 1e-13, "Φ_Q L = 0");
    }
    let q0 = solve_dependent::<3, 2, _>(&m, &Vector3::new(0.1, 0.1, 0.5), 1e-14, 50).unwrap();
    let mut lm = SMatrix::<f64, 3, 1>::zeros();
    m.reduced_map_into(&q0, &mut lm).unwrap();
    let (drift, de) = passive::<3, 2, _>(&m, q0, lm.column(0) * 4.0);
    println!("quick-return passive 2 s: max |Φ| {drift:.1e}, energy drift {de:.1e}");
    assert!(drift < 1e-8 && de < 1e-6);
    assert!(
        (m.x_c(&Vector3::new(0.0, 0.0, PI)) - 2.167).abs() < 1e-12,
        "x_C(0) = S"
    );
}

#[test]
fn toggle_constraint_jacobian_and_reduced_map() {
    let m = Toggle::default();
    let (r1, r3, r4, r5, f, h) = (0.03, 0.1407, 0.03, 0.14, -0.1247, 0.2494);
    let phi = ((r1 * r1 + r4 * r4 - 0.0424f64.powi(2)) / (2.0 * r1 * r4)).acos();
    assert!((phi - PHI0).abs() < 2e-3, "{phi}");
    let mut rng = Rng::new(6);
    for _ in 0..100 {
        let t1 = rng.uniform(4.5, 6.0); // where both rods reach their guides
        let t2 = ((f - r1 * t1.sin()) / r3).asin();
        let t5 = ((h + f - r4 * (t1 + phi).sin()) / r5).asin();
        let q = Vector3::new(t5, t2, t1);
        assert!(m.constraint(&q).amax() < 1e-14);
        let jq = m.constraint_jacobian(&q);
        let want = SMatrix::<f64, 2, 3>::new(
            0.0,
            r3 * t2.cos(),
            r1 * t1.cos(),
            r5 * t5.cos(),
            0.0,
            r4 * (t1 + phi).cos(),
        );
        assert!((jq - want).amax() < 1e-14, "(51)");
        let mut lm = SMatrix::<f64, 3, 1>::zeros();
        m.reduced_map_into(&q, &mut lm).unwrap();
        let want_l = Vector3::new(
            -r4 * (t1 + phi).cos() / (r5 * t5.cos()),
            -r1 * t1.cos() / (r3 * t2.cos()),
            1.0,
        );
        assert!((lm - want_l).amax() < 1e-12, "(52): {lm} vs {want_l}");
    }
    let q0 = solve_dependent::<3, 2, _>(&m, &Vector3::new(1.1, -0.7, 4.712), 1e-14, 50).unwrap();
    assert!(
        (m.x_b(&q0) - 0.104).abs() < 5e-4,
        "x_B(θ1 = 4.712) = {}",
        m.x_b(&q0)
    );
    let mut lm = SMatrix::<f64, 3, 1>::zeros();
    m.reduced_map_into(&q0, &mut lm).unwrap();
    let (drift, de) = passive::<3, 2, _>(&m, q0, lm.column(0) * 2.0);
    println!("toggle passive 2 s: max |Φ| {drift:.1e}, energy drift {de:.1e}");
    assert!(drift < 1e-8 && de < 1e-6);
}

/// Largest `max_k |λ_k − target|` of the plant's multipliers over the last `window` seconds.
fn plant_lambda_deviation(run: &MechRun<3, 2>, target: f64, window: f64) -> f64 {
    let t_end = *run.t.last().unwrap();
    run.t
        .iter()
        .zip(&run.lambda_plant)
        .filter(|(t, _)| **t >= t_end - window)
        .fold(0.0f64, |a, (_, l)| a.max(l.add_scalar(-target).amax()))
}

#[test]
fn quick_return_crank_turns_from_pi_to_4_712_in_about_a_second() {
    let m = QuickReturn::default();
    let run = iqv_tests::fung::quick_return().unwrap();
    let theta = run.coordinate(2);
    let t2 = run.band_time(&theta, 4.712, 0.02).expect("settles");
    let x_c: Vec<f64> = run.q.iter().map(|q| m.x_c(q)).collect();
    let dev = plant_lambda_deviation(&run, -15.0, 0.5);
    println!(
        "quick-return: 2 % band from {t2:.3} s; x_C {:.3} → {:.3} m; plant λ → {}, max |λ − λ_d| on the last 0.5 s {dev:.2e}; controller's λ → {}; max |Φ| {:.1e}",
        x_c[0],
        x_c.last().unwrap(),
        run.lambda_plant.last().unwrap(),
        run.lambda.last().unwrap(),
        run.max_drift
    );
    // "In about 0.9 s" (Fig. 7a): 0.9 ± 0.2 s, as in the verdict (F5). x_C(0) = 2.167 m is not
    // checked: it is S, fixed by construction (mechanisms.md §3).
    assert!((0.7..=1.1).contains(&t2), "{t2}");
    // λ_C → 15 (Fig. 8a): the plant's multipliers within 1 % of λ_d over the last 0.5 s.
    assert!(dev < 0.15, "plant λ leaves the 1 % band: {dev}");
}

#[test]
fn toggle_crank_reaches_5_76_rad_with_and_without_friction() {
    // Without and with the (reconstructed) joint friction of `toggle_friction`: viscous on the
    // crank, Coulomb on B. x_B's ends (0.104 → 0.114 m) are not checked: r1, r3, f were solved
    // to give them at θ1 = 4.712 and 5.76 rad (mechanisms.md §4), so θ1 is what is measured.
    let m = Toggle::default();
    let runs = iqv_tests::fung::toggle().unwrap();
    let mut effort = Vec::new();
    for (run, label) in runs.iter().zip(["without", "with"]) {
        let th = run.coordinate(2);
        let tb = run.band_time(&th, 5.76, 0.02);
        let xb: Vec<f64> = run.q.iter().map(|q| m.x_b(q)).collect();
        let tau: f64 = run.u.iter().map(|u| u[2].abs()).fold(0.0, f64::max);
        let dev = plant_lambda_deviation(run, -15.0, 0.5);
        println!("toggle {label} friction: θ1 2 % band from {tb:?} s; x_B {:.4} → {:.4} m; max |τ_crank| {tau:.4} N·m; plant λ within {dev:.2e} of λ_d on the last 0.5 s; max |Φ| {:.1e}", xb[0], xb.last().unwrap(), run.max_drift);
        // θ1 → 5.76 rad (Fig. 9): stays in the 2 % band over the last half of the run.
        assert!(tb.is_some_and(|t| t < 1.0), "{label}: θ1 band from {tb:?}");
        // λ_C → 15 (Fig. 11a): the plant's multipliers within 1 % over the last 0.5 s.
        assert!(dev < 0.15, "{label}: plant λ leaves the 1 % band: {dev}");
        effort.push(run.u.iter().map(|u| u[2]).collect::<Vec<f64>>());
    }
    // "Control effort almost identical" (Fig. 10c): two curves a reader of one plot cannot tell
    // apart differ by at most a tenth of its range, at every sample (the verdict's F9 threshold).
    let diff = effort[0]
        .iter()
        .zip(&effort[1])
        .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
    let peak = effort[0].iter().fold(0.0f64, |a, x| a.max(x.abs()));
    println!(
        "toggle: max |Δτ_crank| = {diff:.4} N·m of {peak:.4} N·m ({:.1} %)",
        100.0 * diff / peak
    );
    assert!(diff < 0.1 * peak);
}

#[test]
fn four_bar_passes_the_same_checks() {
    use iqv_models::four_bar::FourBar;
    let m = FourBar::default();
    let (a, b, c, d) = (0.1, 0.35, 0.3, 0.4);
    let mut rng = Rng::new(12);
    for _ in 0..100 {
        let t2 = rng.uniform(-PI, PI);
        let q = solve_dependent::<3, 2, _>(&m, &Vector3::new(1.2, 1.9, t2), 1e-14, 50).unwrap();
        assert_eq!(q[2], t2, "the independent coordinate is held");
        // The loop closes: coupler end = rocker end.
        let (t3, t4) = (q[0], q[1]);
        let end_c = Vector2::new(a * t2.cos() + b * t3.cos(), a * t2.sin() + b * t3.sin());
        let end_r = Vector2::new(d + c * t4.cos(), c * t4.sin());
        assert!((end_c - end_r).amax() < 1e-13);
        let mut lm = SMatrix::<f64, 3, 1>::zeros();
        m.reduced_map_into(&q, &mut lm).unwrap();
        assert!((m.constraint_jacobian(&q) * lm).amax() < 1e-12, "Φ_Q L = 0");
        // L against a central difference of the position solution along θ2.
        let h = 1e-6;
        let plus =
            solve_dependent::<3, 2, _>(&m, &Vector3::new(t3, t4, t2 + h), 1e-14, 50).unwrap();
        let minus =
            solve_dependent::<3, 2, _>(&m, &Vector3::new(t3, t4, t2 - h), 1e-14, 50).unwrap();
        assert!(((plus - minus) / (2.0 * h) - lm.column(0)).amax() < 1e-6);
        assert_eq!(m.rocker_angle(&q), t4);
    }
    let q0 = solve_dependent::<3, 2, _>(&m, &Vector3::new(1.2, 1.9, 0.3), 1e-14, 50).unwrap();
    let mut lm = SMatrix::<f64, 3, 1>::zeros();
    m.reduced_map_into(&q0, &mut lm).unwrap();
    let (drift, de) = passive::<3, 2, _>(&m, q0, lm.column(0) * 5.0);
    println!("four-bar passive 2 s: max |Φ| {drift:.1e}, energy drift {de:.1e}");
    assert!(drift < 1e-8 && de < 1e-6);
    let run = run_mechanism::<3, 2, _>(
        &m,
        Vector3::new(1.2, 1.9, 0.3),
        1.3,
        &|_, _| SVector::zeros(),
        Actuation::AllCoordinates,
        Switching::Sign,
        Vector2::new(-2.0, 1.0),
        2.0,
    )
    .unwrap();
    let t2 = run.coordinate(2);
    let tb = run.band_time(&t2, 1.3, 0.02).expect("settles");
    println!(
        "four-bar force/motion: 2 % band from {tb:.3} s, λ → {:?}",
        run.lambda.last().unwrap().as_slice()
    );
    assert!(tb < 1.0 && (run.lambda.last().unwrap() - Vector2::new(-2.0, 1.0)).amax() < 0.01);
}

#[test]
fn hand_written_oracles_agree_for_quick_return_and_toggle() {
    fn check<M: Dynamics<3> + CoriolisMatrix<3> + Constraints<3, 2>>(
        m: &M,
        o: &iqv_tests::planar_oracle::PlanarOracle,
        guess: Vector3<f64>,
        name: &str,
    ) {
        let mut rng = Rng::new(23);
        for _ in 0..20 {
            let mut g = guess;
            g[2] += rng.uniform(-0.3, 0.3);
            let q = solve_dependent::<3, 2, _>(m, &g, 1e-14, 50).unwrap();
            let qd = rng.svector::<3>(-1.0, 1.0);
            let tau = rng.svector::<3>(-2.0, 2.0);
            let gen = forward_dynamics::<3, 2, _>(m, &q, &qd, &tau, Baumgarte::default()).unwrap();
            let (qdd, lam) = o
                .forward_dynamics(q.as_slice(), qd.as_slice(), tau.as_slice())
                .unwrap();
            let err = (gen.qdd - Vector3::new(qdd[0], qdd[1], qdd[2])).amax();
            assert!(
                err < 1e-4 * (1.0 + gen.qdd.amax()),
                "{name}: Q̈ {} vs {qdd}",
                gen.qdd
            );
            assert!(
                (gen.lambda - Vector2::new(lam[0], lam[1])).amax()
                    < 1e-4 * (1.0 + gen.lambda.amax()),
                "{name}: λ"
            );
        }
    }
    check(
        &QuickReturn::default(),
        &iqv_tests::planar_oracle::quick_return(),
        Vector3::new(0.0, 0.0, PI),
        "quick-return",
    );
    check(
        &Toggle::default(),
        &iqv_tests::planar_oracle::toggle(),
        Vector3::new(1.1, -0.7, 4.9),
        "toggle",
    );
}

#[test]
fn declared_slider_friction_matches_the_hand_written_one() {
    use iqv_models::toggle::ToggleParams;
    let m = Toggle::new(ToggleParams {
        mu: 0.1,
        ..ToggleParams::default()
    });
    let plain = Toggle::default();
    let mut rng = Rng::new(41);
    for _ in 0..50 {
        let q = solve_dependent::<3, 2, _>(
            &plain,
            &Vector3::new(1.1, -0.7, rng.uniform(4.6, 5.9)),
            1e-14,
            50,
        )
        .unwrap();
        let qd = rng.svector::<3>(-2.0, 2.0);
        let declared = m.applied_forces(&q, &qd);
        let mut hand = iqv_tests::fung::toggle_friction(&plain, &q, &qd);
        hand[2] += 0.02 * qd[2]; // the hand-written version adds crank viscous friction too
        assert!((declared - hand).amax() < 1e-12, "{declared} vs {hand}");
    }
    assert_eq!(
        plain.applied_forces(&Vector3::new(1.0, -0.7, 5.0), &Vector3::new(1.0, 1.0, 1.0)),
        Vector3::zeros()
    );
}

#[test]
fn dae_simulation_monitors_and_controls_drift() {
    use iqv_runtime::sim::dae::{simulate_constrained, DaeOptions};
    let m = QuickReturn::default();
    let q0 = solve_dependent::<3, 2, _>(&m, &Vector3::new(0.0, 0.0, 3.0), 1e-14, 50).unwrap();
    let mut lm = SMatrix::<f64, 3, 1>::zeros();
    m.reduced_map_into(&q0, &mut lm).unwrap();
    let qd0 = lm.column(0) * 2.0;
    let mut passive = |_: f64, _: &SVector<f64, 3>, _: &SVector<f64, 3>| Ok(SVector::zeros());
    let run = |opts: DaeOptions, t_end: f64, c: &mut iqv_runtime::sim::dae::ControlLaw<'_, 3>| {
        simulate_constrained::<3, 2, _>(&m, c, q0, qd0, t_end, &opts).map_err(|f| f.error)
    };
    // A coarse step without stabilisation drifts; Baumgarte bounds the drift and projection
    // removes it.
    let coarse = DaeOptions {
        dt: 1e-3,
        log_every: 0.05,
        ..DaeOptions::default()
    };
    let free = run(coarse, 2.0, &mut passive).unwrap();
    let projected = run(
        DaeOptions {
            project_every: 1,
            ..coarse
        },
        2.0,
        &mut passive,
    )
    .unwrap();
    let baumgarte = run(
        DaeOptions {
            baumgarte: Baumgarte {
                alpha: 20.0,
                beta: 20.0,
            },
            ..coarse
        },
        2.0,
        &mut passive,
    )
    .unwrap();
    println!(
        "quick-return, dt 1 ms: max |Φ| free {:.1e}, Baumgarte {:.1e}, projected {:.1e}",
        free.max_position_drift, baumgarte.max_position_drift, projected.max_position_drift
    );
    assert!(projected.max_position_drift < 1e-12 && projected.max_velocity_drift < 1e-10);
    assert!(baumgarte.max_position_drift < free.max_position_drift);
    assert_eq!(projected.t.len(), 41);
    let e =
        |log: &iqv_runtime::sim::dae::DaeLog<3, 2>, i: usize| m.total_energy(&log.q[i], &log.qd[i]);
    let e0 = e(&projected, 0);
    let de = (e(&projected, projected.t.len() - 1) - e0).abs() / e0;
    println!("projected run: relative energy change {de:.1e} over 2 s at dt 1 ms");
    assert!(de < 0.05, "{de}");
    // An indefinite model stops with an error value.
    use iqv_models::quick_return::QuickReturnParams;
    let bad = QuickReturn::new(QuickReturnParams {
        m1: -40.0,
        ..QuickReturnParams::default()
    });
    let r = simulate_constrained::<3, 2, _>(&bad, &mut passive, q0, qd0, 0.1, &coarse);
    assert_eq!(
        r.unwrap_err().error,
        iqv_runtime::sim::SimError::NotPositiveDefinite { t: 0.0 }
    );
}

#[test]
fn closed_form_dependent_solutions_match_newton() {
    use iqv_models::four_bar::FourBar;
    use iqv_models::slider_crank::SliderCrank;
    use iqv_runtime::constrained::solve_dependent_closed_form;
    fn check<const N: usize, const K: usize, M: Constraints<N, K>>(
        m: &M,
        guess: SVector<f64, N>,
        name: &str,
    ) {
        let mut rng = Rng::new(77);
        for _ in 0..50 {
            let mut g = guess;
            g[N - 1] += rng.uniform(-0.4, 0.4);
            let newton = solve_dependent::<N, K, _>(m, &g, 1e-14, 50).unwrap();
            let closed = solve_dependent_closed_form::<N, K, _>(m, &g).unwrap();
            assert!(
                (newton - closed).amax() < 1e-10,
                "{name}: {newton} vs {closed}"
            );
            assert!(m.constraint(&closed).amax() < 1e-13);
        }
    }
    assert_eq!(<SliderCrank as Constraints<2, 1>>::CLOSED_FORM_STAGES, 1);
    check(
        &SliderCrank::default(),
        SVector::from([-0.3, 4.712]),
        "slider-crank",
    );
    assert_eq!(<QuickReturn as Constraints<3, 2>>::CLOSED_FORM_STAGES, 2);
    check(
        &QuickReturn::default(),
        SVector::from([0.05, 0.01, 3.3]),
        "quick-return",
    );
    assert_eq!(<Toggle as Constraints<3, 2>>::CLOSED_FORM_STAGES, 2);
    check(
        &Toggle::default(),
        SVector::from([1.1, -0.7, 4.9]),
        "toggle",
    );
    // The four-bar's two constraints each hold both unknowns: no closed form is claimed.
    assert_eq!(<FourBar as Constraints<3, 2>>::CLOSED_FORM_STAGES, 0);
    assert!(solve_dependent_closed_form::<3, 2, _>(
        &FourBar::default(),
        &SVector::from([1.2, 1.9, 0.3])
    )
    .is_err());
    // An unreachable crank angle for a toggle rod is an error value.
    let far = SVector::from([1.1, -0.7, 4.712 + 1.57]);
    let r = solve_dependent_closed_form::<3, 2, _>(&Toggle::default(), &far);
    assert!(r.is_err() || Toggle::default().constraint(&r.unwrap()).amax() < 1e-12);
}

#[test]
fn four_bar_from_joints_equals_four_bar_from_poses() {
    use iqv_models::four_bar::FourBar;
    use iqv_models::four_bar_joints::FourBarJoints;
    let (pose, tree) = (FourBar::default(), FourBarJoints::default());
    assert_eq!(<FourBarJoints as Constraints<3, 2>>::INDEPENDENT, &[0]);
    let mut rng = Rng::new(55);
    for _ in 0..100 {
        // pose Q = [θ3, θ4, θ2]; joint q = [θ2, θ3 − θ2, θ4]
        let qp = rng.svector::<3>(-3.0, 3.0);
        let qdp = rng.svector::<3>(-2.0, 2.0);
        let qj = Vector3::new(qp[2], qp[0] - qp[2], qp[1]);
        let qdj = Vector3::new(qdp[2], qdp[0] - qdp[2], qdp[1]);
        let (tp, tj) = (
            pose.kinetic_energy(&qp, &qdp),
            tree.kinetic_energy(&qj, &qdj),
        );
        assert!((tp - tj).abs() < 1e-9 * (1.0 + tp), "T {tp} vs {tj}");
        let (vp, vj) = (pose.potential_energy(&qp), tree.potential_energy(&qj));
        assert!((vp - vj).abs() < 1e-9 * (1.0 + vp.abs()), "V {vp} vs {vj}");
        assert!(
            (pose.constraint(&qp) - tree.constraint(&qj)).amax() < 1e-12,
            "loop residuals"
        );
    }
    // The joint version passes the mechanism checks too.
    let q0 = solve_dependent::<3, 2, _>(&tree, &Vector3::new(0.3, 0.9, 1.6), 1e-14, 50).unwrap();
    let mut lm = SMatrix::<f64, 3, 1>::zeros();
    tree.reduced_map_into(&q0, &mut lm).unwrap();
    assert!((tree.constraint_jacobian(&q0) * lm).amax() < 1e-12);
    let (drift, de) = passive::<3, 2, _>(&tree, q0, lm.column(0) * 5.0);
    println!("four-bar (joints) passive 2 s: max |Φ| {drift:.1e}, energy drift {de:.1e}");
    assert!(drift < 1e-8 && de < 1e-6);
}

#[test]
fn generated_reduced_dynamics_equal_their_composition() {
    use iqv_models::four_bar::FourBar;
    use iqv_models::four_bar_joints::FourBarJoints;
    use iqv_models::rssp::Rssp;
    use iqv_models::slider_crank::SliderCrank;
    use iqv_runtime::constrained::{reduced_dynamics_composed, ReducedDynamics};
    fn check<const N: usize, const K: usize, M>(m: &M, guess: SVector<f64, N>, name: &str)
    where
        M: Dynamics<N> + CoriolisMatrix<N> + Constraints<N, K> + ReducedDynamics<N, 1>,
    {
        let mut rng = Rng::new(78);
        let mut q = guess;
        for _ in 0..50 {
            // Continuation along the independent coordinate keeps Newton's guesses close.
            let mut g = q;
            g[M::INDEPENDENT[0]] += rng.uniform(-0.2, 0.2);
            q = solve_dependent::<N, K, _>(m, &g, 1e-14, 50)
                .unwrap_or_else(|e| panic!("{name}: {e} from {g}"));
            let qd = SVector::<f64, N>::from_fn(|_, _| rng.uniform(-2.0, 2.0));
            let (mut a, mut n1, mut lg) = (SMatrix::zeros(), SMatrix::zeros(), SVector::zeros());
            m.reduced_dynamics_into(&q, &qd, &mut a, &mut n1, &mut lg)
                .unwrap();
            let (a0, n10, lg0) = reduced_dynamics_composed::<N, 1, _>(m, &q, &qd).unwrap();
            let tol = |x: f64| 1e-10 * (1.0 + x.abs());
            assert!(a[(0, 0)] > 0.0, "{name}: A = {a}");
            assert!((a - a0).amax() < tol(a0.amax()), "{name}: A {a} vs {a0}");
            assert!(
                (n1 - n10).amax() < tol(n10.amax()),
                "{name}: N1 {n1} vs {n10}"
            );
            assert!(
                (lg - lg0).amax() < tol(lg0.amax()),
                "{name}: LᵀG {lg} vs {lg0}"
            );
        }
    }
    check(
        &SliderCrank::default(),
        SVector::from([-0.3, 4.712]),
        "slider-crank",
    );
    check(
        &QuickReturn::default(),
        SVector::from([0.05, 0.01, 3.3]),
        "quick-return",
    );
    check(
        &Toggle::default(),
        SVector::from([1.1, -0.7, 4.9]),
        "toggle",
    );
    check(
        &FourBar::default(),
        SVector::from([1.2, 1.9, 0.3]),
        "four-bar",
    );
    check(
        &FourBarJoints::default(),
        SVector::from([0.3, 0.9, 1.6]),
        "four-bar (joints)",
    );
    check(
        &Rssp::default(),
        SVector::from([0.0, 0.23, 0.43, 0.2]),
        "rssp",
    );
    // At a dead point the reduced model is an error value, not NaN: the slider-crank rod
    // perpendicular to the guide (φ = π/2).
    let dead = SVector::from([std::f64::consts::FRAC_PI_2, 0.3]);
    let (mut a, mut n1, mut lg) = (SMatrix::zeros(), SMatrix::zeros(), SVector::zeros());
    assert!(SliderCrank::default()
        .reduced_dynamics_into(&dead, &SVector::zeros(), &mut a, &mut n1, &mut lg)
        .is_err());
}

#[test]
fn constraint_forces_close_the_unconstrained_equations() {
    use iqv_models::rssp::Rssp;
    use iqv_runtime::constrained::constraint_forces;
    // F = −Φ_Qᵀλ from the KKT solve is exactly what the unconstrained equations lack:
    // M Q̈ + C Q̇ + G − U − Q_A = F (toggle with friction forces, and the spatial RSSP).
    fn check<
        const N: usize,
        const K: usize,
        M: Dynamics<N> + CoriolisMatrix<N> + Constraints<N, K>,
    >(
        m: &M,
        guess: SVector<f64, N>,
    ) {
        let mut rng = Rng::new(79);
        let q = solve_dependent::<N, K, _>(m, &guess, 1e-14, 50).unwrap();
        for _ in 0..20 {
            let qd = SVector::<f64, N>::from_fn(|_, _| rng.uniform(-2.0, 2.0));
            let u = SVector::<f64, N>::from_fn(|_, _| rng.uniform(-5.0, 5.0));
            let qa = m.applied_forces(&q, &qd);
            let acc =
                forward_dynamics::<N, K, _>(m, &q, &qd, &(u + qa), Baumgarte::default()).unwrap();
            let f = constraint_forces::<N, K, _>(m, &q, &acc.lambda);
            let residual = m.inverse_dynamics(&q, &qd, &acc.qdd) - u - qa;
            assert!(
                (residual - f).amax() < 1e-9 * (1.0 + f.amax()),
                "{residual} vs {f}"
            );
            assert!(f.amax() > 0.0);
        }
    }
    check(&Toggle::default(), SVector::from([1.1, -0.7, 4.9]));
    check(&Rssp::default(), SVector::from([0.0, 0.23, 0.43, 0.2]));
}
