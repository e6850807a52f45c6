//! The regressor in single precision (issue 15): the `f32` modules' parameter maps (`f64`,
//! rounded once), their physical-consistency check, and Slotine–Li adaptive control on the
//! `f32` PUMA 560's generated base regressor against the `f64` one, closed at 1 kHz on the
//! same `f64` plant. The per-state accuracy of `Y π` and `Y_b π_b` is in the accuracy study
//! (`ACCURACY.md`, bounds in `tests/accuracy_f32.rs`).

use iqv_models::f32 as single;
use iqv_models::puma560::{Puma560, Puma560Params};
use iqv_runtime::control::adaptive::{AdaptiveController, AdaptiveGains};
use iqv_runtime::control::Controller;
use iqv_runtime::excitation::{Fourier, Limits};
use iqv_runtime::nalgebra::{SMatrix, SVector};
use iqv_runtime::physical::NonPhysicalKind;
use iqv_runtime::sim::{simulate_rk4_with, Log, Plant, Rk4Options};
use iqv_runtime::trajectory::Trajectory;
use iqv_runtime::{BaseRegressor, Dynamics, Real, StandardRegressor};
use iqv_tests::rng::Rng;

type V6 = SVector<f64, 6>;
const B: usize = 36;

fn relative<const R: usize>(a: &SVector<f64, R>, b: &SVector<f64, R>) -> f64 {
    (a - b).amax() / b.amax()
}

/// The `f64` parameters of the `f32` PUMA's parameters, widened (exactly).
fn widened(p: &single::puma560::Puma560Params) -> Puma560Params {
    macro_rules! widen {
        ($($f:ident),*) => { Puma560Params { $($f: f64::from(p.$f)),* } };
    }
    widen!(
        d1, a2, d3, a3, d4, m1, m2, m3, m4, m5, m6, c1x, c1y, c1z, c2x, c2y, c2z, c3x, c3y, c3z,
        c4x, c4y, c4z, c5x, c5y, c5z, c6x, c6y, c6z, i1xx, i1yy, i1zz, i2xx, i2yy, i2zz, i3xx,
        i3yy, i3zz, i4xx, i4yy, i4zz, i5xx, i5yy, i5zz, i6xx, i6yy, i6zz
    )
}

/// `π` and `π_b` of an `f32` module are the `f64` maps of its (rounded) parameters, rounded
/// once: exactly the `f64` module's at the widened parameters, rounded; within a few `f32` ε
/// of the `f64` module's at the model file's values; `base_parameters_of` is the `f64` map.
#[test]
fn parameter_maps_are_f64_rounded_once() {
    let (a, b) = (Puma560::default(), single::puma560::Puma560::default());
    let w = Puma560::new(widened(b.params()));
    assert_eq!(
        b.standard_parameters(),
        w.standard_parameters().map(f32::of)
    );
    assert_eq!(b.base_parameters(), w.base_parameters().map(f32::of));
    assert_eq!(
        b.base_parameters_of(&w.standard_parameters()),
        w.base_parameters()
    );
    let e_pi = relative(
        &b.standard_parameters().map(Real::wide),
        &a.standard_parameters(),
    );
    let e_pib = relative(&b.base_parameters().map(Real::wide), &a.base_parameters());
    eprintln!("puma560: π {e_pi:.1e}, π_b {e_pib:.1e} (f32 against the f64 module)");
    // The parameters' own rounding (2⁻²⁴ each) and one final rounding.
    assert!(
        e_pi > 0.0 && e_pi < 3e-7 && e_pib < 3e-7,
        "{e_pi:e} {e_pib:e}"
    );

    let (a, b) = (
        iqv_models::panda::Panda::default(),
        single::panda::Panda::default(),
    );
    let e_pi = relative(
        &b.standard_parameters().map(Real::wide),
        &a.standard_parameters(),
    );
    let e_pib = relative(&b.base_parameters().map(Real::wide), &a.base_parameters());
    let e_of = relative(
        &b.base_parameters_of(&a.standard_parameters()),
        &a.base_parameters(),
    );
    eprintln!("panda: π {e_pi:.1e}, π_b {e_pib:.1e}, base_parameters_of(π₆₄) {e_of:.1e}");
    assert!(e_pi > 0.0 && e_pi < 3e-7 && e_pib < 3e-7 && e_of < 3e-7);
}

/// `with_standard_parameters` of the `f32` module takes the `f64` `π` (identification's
/// output), keeps the model-file fields it cannot change, and refuses a non-physical block.
#[test]
fn physical_consistency_in_an_f32_module() {
    let (a, b) = (Puma560::default(), single::puma560::Puma560::default());
    let mut pi = a.standard_parameters();
    // A 30 % heavier tool (mass and first moments and inertia of link 6 scale alike).
    for k in 50..60 {
        pi[k] *= 1.3;
    }
    let heavier = b
        .with_standard_parameters(&pi)
        .unwrap_or_else(|e| panic!("{e}"));
    let want = Puma560::default()
        .with_standard_parameters(&pi)
        .unwrap_or_else(|e| panic!("{e}"));
    let (p32, p64) = (heavier.params(), want.params());
    assert_eq!(p32.m6, p64.m6 as f32);
    assert_eq!(p32.i6zz, p64.i6zz as f32);
    assert_eq!(p32.m5, Puma560Params::DEFAULT.m5 as f32);
    // Its π_b in f32 is the f64 model's, rounded (to the parameters' rounding).
    let e = relative(
        &heavier.base_parameters().map(Real::wide),
        &want.base_parameters(),
    );
    assert!(e < 3e-7, "{e:e}");
    // A negative mass is refused, naming the link.
    let mut bad = pi;
    bad[50] = -1.0;
    let err = b.with_standard_parameters(&bad).unwrap_err();
    assert_eq!(err.link, "link6");
    assert!(matches!(err.kind, NonPhysicalKind::NegativeMass), "{err}");
}

// ---- adaptive control at 1 kHz, after tests/adaptive.rs ----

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

/// The nominal parameters in the `f32` module (each rounded once).
fn nominal32() -> single::puma560::Puma560 {
    let n = nominal_params();
    single::puma560::Puma560::new(single::puma560::Puma560Params {
        m6: n.m6 as f32,
        c6z: n.c6z as f32,
        i6xx: n.i6xx as f32,
        i6yy: n.i6yy as f32,
        i6zz: n.i6zz as f32,
        ..single::puma560::Puma560Params::DEFAULT
    })
}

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
const DT: f64 = 1e-3;
const PERIOD: f64 = 4.0;
const T_END: f64 = 5.0 * PERIOD;

/// `Γ_ii = γ / R_ii`, `R` the mean of `Y_bᵀ M⁻¹ Y_b` along a period (as in `tests/adaptive.rs`).
fn normalized_gamma(traj: &Fourier<6, 4>, gamma: f64) -> SVector<f64, B> {
    let m = Puma560::new(nominal_params());
    let mut r = SVector::<f64, B>::zeros();
    let k = 100;
    for i in 0..k {
        let x = traj.sample(traj.period() * i as f64 / k as f64);
        let y = m.base_regressor(&x.q, &x.qd, &x.qd, &x.qdd);
        let minv = m.mass_matrix(&x.q).try_inverse().unwrap();
        r += (y.transpose() * minv * y).diagonal() / k as f64;
    }
    r.map(|d| if d > 1e-12 { gamma / d } else { 0.0 })
}

fn run(ctrl: &mut dyn Controller<6>, traj: &Fourier<6, 4>) -> Log {
    let plant_model = Puma560::new(plant_params());
    let plant = Plant::new(&plant_model);
    let start = traj.sample(0.0);
    simulate_rk4_with(
        &plant,
        ctrl,
        start.q + V6::repeat(0.05),
        start.qd,
        T_END,
        &Rk4Options::new(DT),
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

/// RMS and max of `‖q_d − q‖∞` over `from ≤ t`, and the largest `‖q₃₂ − q₆₄‖∞`.
fn tracking(log: &Log, traj: &Fourier<6, 4>, from: f64) -> (f64, f64) {
    let (mut e2, mut max, mut n) = (0.0, 0.0_f64, 0.0);
    for i in 0..log.len() {
        let t = log.t()[i];
        if t >= from {
            let e = (traj.sample(t).q - log.q::<6>(i).unwrap()).amax();
            e2 += e * e;
            max = max.max(e);
            n += 1.0;
        }
    }
    ((e2 / n).sqrt(), max)
}

/// The adaptive law on the `f32` PUMA's generated base regressor (its `π_b` prior from the
/// `f32` module, gains rounded once) tracks and learns as it does on the `f64` regressor:
/// same plant (a 50 % heavier tool than the model says), same 1 kHz zero-order hold.
#[test]
fn adaptive_control_on_the_f32_base_regressor_at_1_khz() {
    let traj = excitation(0xad1);
    let gains = AdaptiveGains::<6, B> {
        slope: V6::repeat(LAMBDA),
        kd: Puma560::new(nominal_params())
            .mass_matrix(&V6::new(0.0, -0.6, 0.4, 0.0, 0.6, 0.0))
            .diagonal()
            * 30.0,
        gamma: normalized_gamma(&traj, 60.0),
    };
    let (m64, m32) = (Puma560::new(nominal_params()), nominal32());
    let truth = Puma560::new(plant_params()).base_parameters();
    let mut c64 = AdaptiveController::new(&m64, traj, gains);
    let mut c32 = AdaptiveController::new(&m32, traj, gains.cast::<f32>());
    c64.truth = Some(truth);
    c32.truth = Some(truth.map(f32::of));
    let prior = relative(&c32.estimate().map(Real::wide), c64.estimate());
    assert!(prior < 3e-7, "the f32 prior π_b: {prior:e}");
    let (a, b) = (run(&mut c64, &traj), run(&mut c32, &traj));
    assert_eq!(a.len(), b.len());
    let from = T_END - PERIOD;
    let (rms64, max64) = tracking(&a, &traj, from);
    let (rms32, max32) = tracking(&b, &traj, from);
    let (first64, _) = tracking(&a, &traj, 0.0);
    let apart = (0..a.len())
        .map(|i| (a.q::<6>(i).unwrap() - b.q::<6>(i).unwrap()).amax())
        .fold(0.0, f64::max);
    let err = |log: &Log| {
        let c = log.column("param_error").unwrap();
        (c[0], c[c.len() - 1])
    };
    let ((e0_64, e1_64), (e0_32, e1_32)) = (err(&a), err(&b));
    eprintln!(
        "adaptive PUMA 560, 1 kHz, last period of {T_END} s: tracking f64 RMS {rms64:.2e} max \
         {max64:.2e} rad, f32 RMS {rms32:.2e} max {max32:.2e} rad; paths apart {apart:.2e} rad; \
         ‖π̂ − π‖ f64 {e0_64:.3e} -> {e1_64:.3e}, f32 {e0_32:.3e} -> {e1_32:.3e}; \
         whole-run RMS f64 {first64:.2e}"
    );
    // Both learn: tracking in the last period is better than over the whole run, and the
    // parameter error fell.
    assert!(rms64 < 0.5 * first64, "{rms64:e} vs {first64:e}");
    assert!(e1_64 < e0_64 && e1_32 < e0_32);
    // f32 tracks as f64 does, and its path stays near the f64 path.
    assert!(
        (0.8..1.25).contains(&(rms32 / rms64)),
        "RMS f32 {rms32:e} vs f64 {rms64:e}"
    );
    assert!(
        (0.8..1.25).contains(&(max32 / max64)),
        "max f32 {max32:e} vs f64 {max64:e}"
    );
    assert!(
        apart > 0.0 && apart < 0.1 * max64.max(1e-4),
        "apart {apart:e}"
    );
    assert!(
        ((e1_32 - e1_64) / e1_64).abs() < 0.05,
        "estimate error f32 {e1_32:e} vs f64 {e1_64:e}"
    );
}
