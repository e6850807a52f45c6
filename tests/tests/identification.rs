//! Identification of the PUMA 560's base parameters from a simulated, noisy log: excitation
//! (Fourier series, optimised for the condition number), closed-loop simulation of the true
//! plant, torque noise, `q̇`/`q̈` from Savitzky–Golay differences of noisy `q`, weighted least
//! squares, and the torques it predicts on a separate validation trajectory.
//!
//! The regressor is the generated one (`Puma560` implements `BaseRegressor<6, 36>`; its base
//! parameters are the symbolic grouping's, `Puma560::BASE_PARAMETER_NAMES`). The numeric
//! oracle's regressor (`iqv_tests::regressor_oracle`) checks it in `tests/regressor.rs`.
//!
//! Of the 36 base parameters, 15 are zero for the bundled PUMA (products of inertia, first
//! moments on the joint axis); "well excited" below counts those whose estimate has Gautier's
//! relative deviation under 5 %.

use iqv_models::puma560::Puma560;
use iqv_runtime::control::joint::{Gains, JointController, Law};
use iqv_runtime::excitation::{condition_number, optimize_condition, Fourier, Limits};
use iqv_runtime::identify::{
    identify_stacked, IdentifyError, NormalEquations, SavitzkyGolay, Weighting,
};
use iqv_runtime::nalgebra::{SMatrix, SVector};
use iqv_runtime::sim::{simulate_rk4_with, Plant, Rk4Options, TorqueUpdate};
use iqv_runtime::{BaseRegressor, Dynamics};
use iqv_tests::rng::Rng;

type V6 = SVector<f64, 6>;
const B: usize = 36;

/// The base regressor under test, with the true PUMA 560 parameters.
fn regressor() -> impl BaseRegressor<6, B> {
    Puma560::default()
}

fn limits() -> Limits<6> {
    let q0 = q0();
    let room = V6::new(1.2, 0.8, 0.8, 1.5, 1.0, 1.5);
    Limits {
        q_min: q0 - room,
        q_max: q0 + room,
        qd_max: V6::new(1.5, 1.5, 1.5, 3.0, 3.0, 3.0),
        qdd_max: V6::new(6.0, 6.0, 6.0, 12.0, 12.0, 12.0),
    }
}

fn q0() -> V6 {
    V6::new(0.0, -0.6, 0.4, 0.0, 0.6, 0.0)
}

/// A random 4-harmonic series with a 5 s period.
fn random_fourier(seed: u64) -> Fourier<6, 4> {
    let mut rng = Rng::new(seed);
    let a = SMatrix::<f64, 6, 4>::from_fn(|_, _| rng.uniform(-1.0, 1.0));
    let b = SMatrix::<f64, 6, 4>::from_fn(|_, _| rng.uniform(-1.0, 1.0));
    let mut f = Fourier::new(std::f64::consts::TAU / 5.0, q0(), a, b).unwrap();
    f.scale_to_limits(&limits(), 0.95).unwrap();
    f
}

/// Standard normal deviates (Box–Muller).
fn gauss(rng: &mut Rng) -> f64 {
    let u = rng.next_f64().max(1e-300);
    let v = rng.next_f64();
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// A log of the true plant tracking `traj` for `PERIODS` periods, every `H` seconds.
struct Record {
    q: Vec<V6>,
    tau: Vec<V6>,
}

const DT: f64 = 1e-3;
const H: f64 = 5e-3;
/// Periods of the excitation in one log (5 s each): 15 s at 200 Hz.
const PERIODS: f64 = 3.0;

fn simulate(traj: &Fourier<6, 4>) -> Record {
    let plant_model = Puma560::default();
    let plant = Plant::new(&plant_model);
    // K_D proportional to the joint inertia (the PUMA's wrist is 1e-5 of its base).
    let gains = Gains {
        kd: plant_model.mass_matrix(&q0()).diagonal() * 40.0,
        slope: V6::repeat(20.0),
        kp: V6::zeros(),
    };
    // Computed torque on the true model: the log is what a well-tuned robot would record.
    let mut ctrl = JointController::new(&plant_model, traj, Law::Classical, gains);
    let start = iqv_runtime::trajectory::Trajectory::sample(traj, 0.0);
    let opts = Rk4Options {
        log_every: H,
        torque: TorqueUpdate::PerStage,
        ..Rk4Options::new(DT)
    };
    let t_end = PERIODS * traj.period();
    let log = simulate_rk4_with(&plant, &mut ctrl, start.q, start.qd, t_end, &opts)
        .unwrap_or_else(|e| panic!("{e}"));
    Record {
        q: (0..log.len()).map(|i| log.q(i).unwrap()).collect(),
        tau: (0..log.len()).map(|i| log.tau(i).unwrap()).collect(),
    }
}

/// What a robot measures: `q` with encoder noise `SIGMA_Q`, `τ` with noise `sigma_tau`, and
/// `q̇`, `q̈` from a Savitzky–Golay filter (degree 4, 21 samples = 100 ms at 200 Hz) of `q`.
struct Measured {
    q: Vec<V6>,
    qd: Vec<V6>,
    qdd: Vec<V6>,
    tau: Vec<V6>,
    /// The noiseless torque at the same samples.
    tau_true: Vec<V6>,
}

const SIGMA_Q: f64 = 1e-5;

fn measure(rec: &Record, sigma_tau: &V6, seed: u64) -> Measured {
    let mut rng = Rng::new(seed);
    let n = rec.q.len();
    let qn: Vec<V6> = rec
        .q
        .iter()
        .map(|q| q + V6::from_fn(|_, _| SIGMA_Q * gauss(&mut rng)))
        .collect();
    let sg = SavitzkyGolay::new(10, 4, H).unwrap();
    let m = sg.half_window();
    let mut out = Measured {
        q: vec![],
        qd: vec![],
        qdd: vec![],
        tau: vec![],
        tau_true: vec![],
    };
    let cols: Vec<Vec<f64>> = (0..6).map(|j| qn.iter().map(|q| q[j]).collect()).collect();
    for i in m..n - m {
        let mut d = [V6::zeros(); 3];
        for j in 0..6 {
            let v = sg.at(&cols[j], i).unwrap();
            for k in 0..3 {
                d[k][j] = v[k];
            }
        }
        out.q.push(d[0]);
        out.qd.push(d[1]);
        out.qdd.push(d[2]);
        let noise = V6::from_fn(|j, _| sigma_tau[j] * gauss(&mut rng));
        out.tau.push(rec.tau[i] + noise);
        out.tau_true.push(rec.tau[i]);
    }
    out
}

fn rms_per_joint(a: &[V6], b: &[V6]) -> V6 {
    let mut s = V6::zeros();
    for (x, y) in a.iter().zip(b) {
        s += (x - y).map(|e| e * e);
    }
    s.map(|v| (v / a.len() as f64).sqrt())
}

#[test]
fn puma560_base_parameters_from_a_noisy_log() {
    let reg = regressor();
    let truth = reg.base_parameters();

    // Excitation: a random series, then a short random search on the condition number.
    let start = random_fourier(0xe8c1);
    let opt = optimize_condition(&reg, &start, &limits(), 25, 40, 0.3, 7).unwrap();
    eprintln!(
        "excitation: condition {:.1} -> {:.1} ({} of 40 candidates accepted)",
        opt.before, opt.after, opt.accepted
    );
    assert!(opt.after <= opt.before && opt.trajectory.within(&limits()));
    let traj = opt.trajectory;

    let rec = simulate(&traj);
    // Torque noise: 2 % of each joint's RMS torque, at least 1 mN m (the PUMA's wrist torques
    // are 1e-4 N m: 2 % of that is below any real sensor).
    let rms_tau = rms_per_joint(&rec.tau, &vec![V6::zeros(); rec.tau.len()]);
    let sigma = (rms_tau * 0.02).map(|s| s.max(1e-3));
    let meas = measure(&rec, &sigma, 0x7a0);

    let fit = identify_stacked(
        &reg,
        &meas.q,
        &meas.qd,
        &meas.qdd,
        &meas.tau,
        Weighting::PerJointNoise,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let est = &fit.estimate;
    let cond_log = est.condition;
    eprintln!(
        "log: {} samples, weighted condition {cond_log:.1}, joint residual RMS {:?} (noise {:?})",
        meas.q.len(),
        fit.joint_residual_rms.as_slice(),
        sigma.as_slice()
    );
    let rel_err = (est.parameters - truth).norm() / truth.norm();
    let mut well = 0;
    let (mut worst_well, mut worst_sigma) = (0.0f64, 0.0f64);
    for i in 0..B {
        let (p, t, sd) = (est.parameters[i], truth[i], est.std_dev[i]);
        let rel_sd = sd / p.abs().max(1e-12);
        // Well excited: Gautier's relative deviation below 5 %.
        if rel_sd < 0.05 {
            well += 1;
            worst_well = worst_well.max(((p - t) / t).abs());
        }
        worst_sigma = worst_sigma.max((p - t).abs() / sd);
        eprintln!(
            "pi_b[{i:2}] true {t:+.6e} est {p:+.6e} std {sd:.2e} ({:.2} %)",
            100.0 * rel_sd
        );
    }
    eprintln!("largest |error| / std over all parameters: {worst_sigma:.2}");
    eprintln!(
        "overall relative error {rel_err:.2e}; {well} of {B} parameters with relative std < 5 %, \
         worst relative error among them {worst_well:.2e}"
    );
    assert!(rel_err < 0.02, "overall relative error {rel_err:e}");
    assert!(well >= 12, "only {well} well-excited parameters");
    assert!(
        worst_well < 0.05,
        "worst well-excited relative error {worst_well:e}"
    );
    assert!(
        worst_sigma < 5.0,
        "an estimate {worst_sigma} standard deviations off"
    );

    // The allocation-free normal equations give the same estimate (same weights).
    let mut ne = NormalEquations::<6, B>::with_weights(fit.weights).unwrap();
    for i in 0..meas.q.len() {
        ne.add(&reg, &meas.q[i], &meas.qd[i], &meas.qdd[i], &meas.tau[i])
            .unwrap();
    }
    let ne_fit = ne.solve().unwrap_or_else(|e| panic!("{e}"));
    let diff = (ne_fit.parameters - est.parameters).norm() / est.parameters.norm();
    assert!(diff < 1e-6, "normal equations vs SVD: {diff:e}");
    assert!((ne_fit.condition / cond_log - 1.0).abs() < 1e-4);

    // Validation on another trajectory: predicted torques against the noiseless and the
    // measured ones.
    let val = random_fourier(0x5a11d);
    let vrec = simulate(&val);
    let vmeas = measure(&vrec, &sigma, 0xf00);
    let pred: Vec<V6> = (0..vmeas.q.len())
        .map(|i| {
            let (q, qd, qdd) = (&vmeas.q[i], &vmeas.qd[i], &vmeas.qdd[i]);
            reg.base_regressor(q, qd, qd, qdd) * est.parameters
        })
        .collect();
    let vs_true = rms_per_joint(&pred, &vmeas.tau_true);
    let vs_meas = rms_per_joint(&pred, &vmeas.tau);
    eprintln!(
        "validation RMS error per joint: vs noiseless {:?}, vs measured {:?}, noise {:?}",
        vs_true.as_slice(),
        vs_meas.as_slice(),
        sigma.as_slice()
    );
    for j in 0..6 {
        assert!(
            vs_true[j] < 0.5 * sigma[j],
            "joint {j}: {} vs noise {}",
            vs_true[j],
            sigma[j]
        );
        assert!((vs_meas[j] / sigma[j] - 1.0).abs() < 0.2, "joint {j}");
    }
    let _ = condition_number(&reg, &traj, 25);
}

#[test]
fn bad_logs_are_errors_not_panics() {
    let reg = regressor();
    let z = V6::zeros();
    let q = vec![V6::repeat(0.3); 10];
    // Ten samples at one state: rank deficient.
    match identify_stacked(&reg, &q, &q, &q, &q, Weighting::Uniform) {
        Err(IdentifyError::RankDeficient {
            rank, parameters, ..
        }) => {
            assert!(rank < parameters && parameters == B)
        }
        other => panic!("{other:?}"),
    }
    let mut ne = NormalEquations::<6, B>::new();
    for qi in &q {
        ne.add(&reg, qi, qi, qi, qi).unwrap();
    }
    assert!(matches!(
        ne.solve(),
        Err(IdentifyError::RankDeficient { .. })
    ));
    assert!(matches!(
        NormalEquations::<6, B>::new().solve(),
        Err(IdentifyError::TooFewSamples { rows: 0, .. })
    ));
    let mut bad = q.clone();
    bad[4][2] = f64::NAN;
    assert_eq!(
        identify_stacked(&reg, &q, &q, &bad, &q, Weighting::Uniform).unwrap_err(),
        IdentifyError::NonFinite { sample: 4 }
    );
    assert_eq!(
        ne.add(&reg, &z, &z, &bad[4], &z),
        Err(IdentifyError::NonFinite { sample: 10 })
    );
    assert_eq!(
        identify_stacked(&reg, &q, &q[..9], &q, &q, Weighting::Uniform).unwrap_err(),
        IdentifyError::LengthMismatch {
            expected: 10,
            found: 9
        }
    );
    assert_eq!(
        identify_stacked(&reg, &q[..3], &q[..3], &q[..3], &q[..3], Weighting::Uniform).unwrap_err(),
        IdentifyError::TooFewSamples {
            rows: 18,
            parameters: B
        }
    );
    let mut w = V6::repeat(1.0);
    w[5] = 0.0;
    assert_eq!(
        identify_stacked(&reg, &q, &q, &q, &q, Weighting::Given(w)).unwrap_err(),
        IdentifyError::InvalidWeight { joint: 5 }
    );
    assert_eq!(
        NormalEquations::<6, B>::with_weights(w).unwrap_err(),
        IdentifyError::InvalidWeight { joint: 5 }
    );
}
