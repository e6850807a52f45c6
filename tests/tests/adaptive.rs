//! Slotine–Li adaptive control of a PUMA 560 carrying a tool whose mass and inertia are 50 %
//! larger than the controller's model says: tracking converges, the Lyapunov function does
//! not increase, the estimate converges to the true base parameters under persistent
//! excitation, and the adaptive law tracks better than the non-adaptive GVC and NGVC laws
//! given the same wrong model.
//!
//! The controller's regressor is the generated one (`Puma560: BaseRegressor<6, 36>`, base
//! parameters of the symbolic grouping, `Puma560::BASE_PARAMETER_NAMES`); the checks are
//! generic over `BaseRegressor<6, 36>`, and the numeric oracle checks the regressor itself in
//! `tests/regressor.rs`.

use iqv_models::puma560::{Puma560, Puma560Params};
use iqv_runtime::control::adaptive::{AdaptiveController, AdaptiveGains, Bounds};
use iqv_runtime::control::joint::{Gains, GvcWeighting, JointController, Law};
use iqv_runtime::control::{ControlError, Controller, Index};
use iqv_runtime::excitation::{Fourier, Limits};
use iqv_runtime::nalgebra::{SMatrix, SVector};
use iqv_runtime::sim::{simulate_rk4_with, Log, Plant, Rk4Options};
use iqv_runtime::trajectory::Trajectory;
use iqv_runtime::{BaseRegressor, Dynamics};
use iqv_tests::rng::Rng;

type V6 = SVector<f64, 6>;
const B: usize = 36;
type VB = SVector<f64, B>;

/// The controller's model: the PUMA 560 with a 2 kg tool on link 6.
fn nominal_params() -> Puma560Params {
    Puma560Params {
        m6: 2.0,
        c6z: 0.05,
        i6xx: 0.01,
        i6yy: 0.01,
        i6zz: 0.005,
        ..Puma560Params::DEFAULT
    }
}

/// The plant: the tool's mass and inertia 50 % larger.
fn plant_params() -> Puma560Params {
    let n = nominal_params();
    Puma560Params {
        m6: 1.5 * n.m6,
        i6xx: 1.5 * n.i6xx,
        i6yy: 1.5 * n.i6yy,
        i6zz: 1.5 * n.i6zz,
        ..n
    }
}

/// The controller's regressor (the generated model with the nominal parameters) and the true `π_b`.
fn regressors() -> (impl BaseRegressor<6, B>, VB) {
    (
        Puma560::new(nominal_params()),
        Puma560::new(plant_params()).base_parameters(),
    )
}

/// A persistently exciting reference: a 4-harmonic Fourier series with a 4 s period.
fn excitation(seed: u64) -> Fourier<6, 4> {
    let mut rng = Rng::new(seed);
    let a = SMatrix::<f64, 6, 4>::from_fn(|_, _| rng.uniform(-1.0, 1.0));
    let b = SMatrix::<f64, 6, 4>::from_fn(|_, _| rng.uniform(-1.0, 1.0));
    let q0 = V6::new(0.0, -0.6, 0.4, 0.0, 0.6, 0.0);
    let room = V6::new(1.0, 0.7, 0.7, 1.2, 0.9, 1.2);
    let limits = Limits {
        q_min: q0 - room,
        q_max: q0 + room,
        qd_max: V6::new(1.5, 1.5, 1.5, 2.5, 2.5, 2.5),
        qdd_max: V6::repeat(8.0),
    };
    let mut f = Fourier::new(std::f64::consts::TAU / 4.0, q0, a, b).unwrap();
    f.scale_to_limits(&limits, 1.0).unwrap();
    f
}

const LAMBDA: f64 = 8.0;
/// The normalized adaptation gain (see `normalized_gamma`).
const GAMMA: f64 = 60.0;

/// `K_D` proportional to the nominal model's joint inertia at the reference's centre (the
/// wrist's is 1e-3 of the base's: one gain for all would be too soft or numerically stiff).
fn kd() -> V6 {
    let q0 = V6::new(0.0, -0.6, 0.4, 0.0, 0.6, 0.0);
    Puma560::new(nominal_params()).mass_matrix(&q0).diagonal() * 30.0
}

fn adaptive_gains(gamma: VB) -> AdaptiveGains<6, B> {
    AdaptiveGains {
        slope: V6::repeat(LAMBDA),
        kd: kd(),
        gamma,
    }
}

/// `Γ_ii = γ / R_ii` with `R` the mean of `Y_bᵀ M⁻¹ Y_b` along one period of the reference
/// (nominal `M`): a diagonal preconditioner that gives every parameter the same adaptation
/// frequency `√γ`-ish and the quasi-static rate `γ M/K_D` (K_D ∝ M here), whatever its units.
fn normalized_gamma<R: BaseRegressor<6, B>>(reg: &R, traj: &Fourier<6, 4>, gamma: f64) -> VB {
    let m = Puma560::new(nominal_params());
    let mut r = VB::zeros();
    let k = 100;
    for i in 0..k {
        let x = traj.sample(traj.period() * i as f64 / k as f64);
        let y = reg.base_regressor(&x.q, &x.qd, &x.qd, &x.qdd);
        let minv = m.mass_matrix(&x.q).try_inverse().unwrap();
        let w = y.transpose() * minv * y;
        r += w.diagonal() / k as f64;
    }
    r.map(|d| if d > 1e-12 { gamma / d } else { 0.0 })
}

/// `√(mean ‖Y_b (π̂ − π)‖²)` along one period of the reference: the torque error of an estimate.
fn torque_error<R: BaseRegressor<6, B>>(reg: &R, traj: &Fourier<6, 4>, err: &VB) -> f64 {
    let k = 100;
    let s: f64 = (0..k)
        .map(|i| {
            let x = traj.sample(traj.period() * i as f64 / k as f64);
            (reg.base_regressor(&x.q, &x.qd, &x.qd, &x.qdd) * err).norm_squared()
        })
        .sum();
    (s / k as f64).sqrt()
}

/// Runs `ctrl` on the plant from 0.05 rad off the reference's start.
fn run(ctrl: &mut dyn Controller<6>, traj: &Fourier<6, 4>, t_end: f64, dt: f64) -> Log {
    let plant_model = Puma560::new(plant_params());
    let plant = Plant::new(&plant_model);
    let start = traj.sample(0.0);
    let opts = Rk4Options::new(dt);
    simulate_rk4_with(
        &plant,
        ctrl,
        start.q + V6::repeat(0.05),
        start.qd,
        t_end,
        &opts,
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

/// RMS of `‖q_d − q‖` and of `‖τ‖` over the rows with `from ≤ t < to`.
fn rms_in(log: &Log, traj: &Fourier<6, 4>, from: f64, to: f64) -> (f64, f64) {
    let (mut e2, mut t2, mut n) = (0.0, 0.0, 0);
    for i in 0..log.len() {
        let t = log.t()[i];
        if t >= from && t < to {
            e2 += (traj.sample(t).q - log.q::<6>(i).unwrap()).norm_squared();
            t2 += log.tau::<6>(i).unwrap().norm_squared();
            n += 1;
        }
    }
    ((e2 / n as f64).sqrt(), (t2 / n as f64).sqrt())
}

/// `V = ½ sᵀ M s + ½ π̃ᵀ Γ⁻¹ π̃` does not increase along the closed loop (sampled at 2 kHz,
/// zero-order hold), and the controller's `V` (with `M s` from the regressor) matches `V` with
/// the plant's `M` from the generated model.
fn lyapunov_check<R: BaseRegressor<6, B>>(reg: &R, truth: VB) {
    let traj = excitation(0xad1);
    let gamma = normalized_gamma(reg, &traj, GAMMA);
    let mut ctrl = AdaptiveController::new(reg, traj, adaptive_gains(gamma));
    ctrl.truth = Some(truth);
    let dt = 5e-4;
    let log = run(&mut ctrl, &traj, 1.0, dt);
    let v = log.column("lyapunov").unwrap();
    let sliding = log.column("sliding_energy").unwrap();
    let plant_model = Puma560::new(plant_params());
    let (mut worst_rise, mut worst_m) = (0.0f64, 0.0f64);
    let mut dissipated = 0.0;
    let kd = kd();
    for i in 0..log.len() {
        // Independent ½ sᵀ M s from the log and the plant's M.
        let t = log.t()[i];
        let r = traj.sample(t);
        let (q, qd) = (log.q::<6>(i).unwrap(), log.qd::<6>(i).unwrap());
        let s = (r.qd + (r.q - q) * LAMBDA) - qd;
        let vs = 0.5 * s.dot(&(plant_model.mass_matrix(&q) * s));
        worst_m = worst_m.max((vs - sliding[i]).abs() / (1e-12 + vs));
        if i > 0 {
            worst_rise = worst_rise.max((v[i] - v[i - 1]) / v[0]);
            dissipated += dt * s.dot(&kd.component_mul(&s));
        }
    }
    let last = log.len() - 1;
    let balance = (v[last] + dissipated - v[0]) / v[0];
    eprintln!(
        "V: {:.4e} -> {:.4e} over 1 s; largest one-step rise {worst_rise:.2e} V(0); \
         energy balance (V(T) + ∫sᵀK_D s − V(0))/V(0) = {balance:.2e}; \
         ½sᵀMs regressor vs plant M: {worst_m:.1e}",
        v[0], v[last]
    );
    assert!(worst_m < 1e-9, "½ sᵀ M s: {worst_m:e}");
    assert!(
        worst_rise < 1e-6,
        "V rose by {worst_rise:e} V(0) in one step"
    );
    assert!(v[last] < 0.9 * v[0]);
    assert!(balance.abs() < 0.02, "energy balance {balance:e}");
}

#[test]
fn lyapunov_function_does_not_increase() {
    let (reg, truth) = regressors();
    lyapunov_check(&reg, truth);
}

/// RMS over the rows with `from ≤ t < to` of `‖τ − τ*‖`, with `τ*` the torque the true plant
/// needs for the reference motion (its inverse dynamics at `q_d, q̇_d, q̈_d`): how far a law's
/// command is from the ideal feedforward.
fn torque_gap(log: &Log, traj: &Fourier<6, 4>, from: f64, to: f64) -> f64 {
    let plant_model = Puma560::new(plant_params());
    let (mut g2, mut n) = (0.0, 0);
    for i in 0..log.len() {
        let t = log.t()[i];
        if t >= from && t < to {
            let r = traj.sample(t);
            let ideal = plant_model.inverse_dynamics(&r.q, &r.qd, &r.qdd);
            g2 += (log.tau::<6>(i).unwrap() - ideal).norm_squared();
            n += 1;
        }
    }
    (g2 / n as f64).sqrt()
}

/// Tracking converges, `π̂_b → π_b` under the persistently exciting reference, and the adaptive
/// law beats GVC and NGVC run with the same wrong model, same `Λ`, `K_D`.
///
/// Why 150 s: with the normalized diagonal `Γ` each direction of `π̃` decays at a rate
/// proportional to an eigenvalue of the reference's normalized information matrix
/// (`D^{-1/2} R D^{-1/2}`, `R` the mean of `Y_bᵀ M⁻¹ Y_b` over a period); for this reference
/// they span 1.3e-2 … 4.5, so the slowest direction has a time constant of about 20 s at
/// `γ = 120`, while the fastest must stay well below the sliding bandwidth `K_D/M = 30/s`.
/// Measured: ‖π̃‖ 0.75 → 0.43 (45 s), 0.19 (90 s), 0.054 (180 s), 0.046 (360 s: the floor
/// the 1 ms sampling leaves).
fn convergence_and_comparison<R: BaseRegressor<6, B>>(reg: &R, truth: VB) {
    let traj = excitation(0xad1);
    let (t_end, dt, period) = (CONVERGENCE_HORIZON, 1e-3, 4.0);
    let gamma = normalized_gamma(reg, &traj, CONVERGENCE_GAMMA);
    let start = reg.base_parameters();
    let mut ctrl = AdaptiveController::new(reg, traj, adaptive_gains(gamma));
    ctrl.truth = Some(truth);
    // Projection: every base parameter within ±(50 % + 0.5) of the nominal value.
    ctrl.bounds = Some(Bounds::around(&start, &start.map(|p| 0.5 * p.abs() + 0.5)));
    let log = run(&mut ctrl, &traj, t_end, dt);
    let err0 = (start - truth).norm();
    let err = (ctrl.estimate() - truth).norm();
    let terr0 = torque_error(reg, &traj, &(start - truth));
    let terr = torque_error(reg, &traj, &(ctrl.estimate() - truth));
    eprintln!("torque error of the estimate along the reference: {terr0:.3e} -> {terr:.3e} N m");
    let mut worst_big = 0.0f64;
    for i in 0..B {
        let rel = (ctrl.estimate()[i] - truth[i]).abs() / truth[i].abs().max(1e-12);
        // The parameters that carry the torque: |π_b,i| > 1 % of the largest.
        if truth[i].abs() > 0.01 * truth.amax() {
            worst_big = worst_big.max(rel);
        }
        eprintln!(
            "pi_b[{i:2}] {:8} true {:+.5e} start {:+.5e} end {:+.5e} gamma {:.2e}",
            Puma560::BASE_PARAMETER_NAMES[i],
            truth[i],
            start[i],
            ctrl.estimate()[i],
            gamma[i]
        );
    }
    // ‖π̃‖ along the run, from the controller's log, at a few instants.
    let pe = log.column("param_error").unwrap();
    let at = |t: f64| pe[log.t().iter().position(|&x| x >= t).unwrap_or(pe.len() - 1)];
    let trend: Vec<f64> = (1..=5).map(|k| at(t_end * k as f64 / 5.0)).collect();
    let (e_first, tau_first) = rms_in(&log, &traj, 0.0, period);
    let (e_ad, tau_ad) = rms_in(&log, &traj, t_end - period, t_end + 1.0);
    let gap_first = torque_gap(&log, &traj, 0.0, period);
    let gap_ad = torque_gap(&log, &traj, t_end - period, t_end + 1.0);
    eprintln!(
        "adaptive: ‖π̃‖ {err0:.4} -> {err:.4} (at T/5 … T: {trend:.4?}); largest relative error \
         of the parameters above 1 % of the largest: {worst_big:.2e}; RMS ‖e‖ first period \
         {e_first:.2e}, last {e_ad:.2e}; RMS ‖τ‖ {tau_first:.1} / {tau_ad:.1}; RMS ‖τ − τ*‖ \
         {gap_first:.3} / {gap_ad:.3} N m"
    );
    assert!(terr < 0.03 * terr0, "torque error {terr0} -> {terr}");
    assert!(err < 0.15 * err0, "‖π̃‖ {err0} -> {err}");
    assert!(
        trend.windows(2).all(|w| w[1] < w[0]),
        "‖π̃‖ does not fall steadily: {trend:?}"
    );
    assert!(worst_big < 0.05, "a large parameter is {worst_big:e} off");
    assert!(
        e_ad < 0.05 * e_first,
        "tracking did not converge: {e_first} -> {e_ad}"
    );

    let nominal_model = Puma560::new(nominal_params());
    let gains = Gains {
        kd: kd(),
        slope: V6::repeat(LAMBDA),
        kp: V6::zeros(),
    };
    // The same velocity gain in each law's own terms: GVC (R1) `L k_D Lᵀ` with the joint-space
    // `K_D` above; NGVC `Φᵀ k Φ ≈ k M` acts on normalized velocities, so `k = 30` (1/s) gives
    // the adaptive law's `K_D = 30 diag M`. Their error with the wrong model is periodic once
    // the start transient (`e^{−Λt}`, Λ = 8/s) is gone: three periods show it.
    for (law, gains) in [
        (Law::Gvc(GvcWeighting::R1), gains),
        (Law::Ngvc, ngvc_gains(gains)),
    ] {
        let mut c = JointController::new(&nominal_model, traj, law, gains);
        let t_fixed = 3.0 * period;
        let l = run(&mut c, &traj, t_fixed, dt);
        let (e, tau) = rms_in(&l, &traj, t_fixed - period, t_fixed + 1.0);
        let gap = torque_gap(&l, &traj, t_fixed - period, t_fixed + 1.0);
        eprintln!(
            "{law:?} (wrong payload): last period RMS ‖e‖ {e:.2e}, RMS ‖τ‖ {tau:.1}, \
             RMS ‖τ − τ*‖ {gap:.3} N m"
        );
        assert!(e_ad < 0.05 * e, "{law:?}: adaptive {e_ad} vs {e}");
        assert!(
            gap_ad < 0.2 * gap,
            "{law:?}: torque gap adaptive {gap_ad} vs {gap}"
        );
    }
}

/// NGVC's `k` on normalized velocities that matches `K_D = 30 diag M`.
fn ngvc_gains(g: Gains<6>) -> Gains<6> {
    Gains {
        kd: V6::repeat(30.0),
        ..g
    }
}

/// The run of `convergence_and_comparison` (s) and its adaptation gain.
const CONVERGENCE_HORIZON: f64 = 150.0;
const CONVERGENCE_GAMMA: f64 = 120.0;

#[test]
fn tracking_and_parameters_converge_and_beat_gvc_ngvc() {
    let (reg, truth) = regressors();
    convergence_and_comparison(&reg, truth);
}

#[test]
fn projection_holds_bounds_and_bad_input_is_an_error() {
    let (reg, _) = regressors();
    let traj = excitation(3);
    let start = reg.base_parameters();
    let mut ctrl = AdaptiveController::new(&reg, traj, adaptive_gains(VB::repeat(1e3)));
    let width = VB::repeat(1e-3);
    ctrl.bounds = Some(Bounds::around(&start, &width));
    let q = traj.sample(0.0).q + V6::repeat(0.3);
    for k in 0..5 {
        ctrl.torque(k as f64 * 1e-2, &q, &V6::zeros()).unwrap();
    }
    let dev = (ctrl.estimate() - start).amax();
    assert!(dev <= 1e-3 + 1e-15, "{dev}");
    assert!(ctrl.last().projected > 0);
    // A repeated call at the same time changes nothing; going back in time is an error.
    let before = *ctrl.estimate();
    ctrl.torque(0.04, &q, &V6::zeros()).unwrap();
    assert_eq!(*ctrl.estimate(), before);
    assert!(matches!(
        ctrl.torque(0.01, &q, &V6::zeros()),
        Err(ControlError::InvalidStep { .. })
    ));
    let mut bad = q;
    bad[2] = f64::NAN;
    assert!(matches!(
        ctrl.torque(0.05, &bad, &V6::zeros()),
        Err(ControlError::NonFiniteValue {
            quantity: "q",
            index: Index::Joint(2),
            value
        }) if value.is_nan()
    ));
}
