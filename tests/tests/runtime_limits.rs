//! Issue 11, item 10: the runtime's simulators and integrators validate their step, horizon,
//! tolerances, log interval and step budget up front, bound their allocations, never abort or
//! loop without end, and report each failure with the one error variant that means it.
//!
//! The regression tests are the adversarial cases as reported; the property tests draw the
//! arguments from a pool of awkward values (0, −0, negative, NaN, ±∞, subnormal, huge) with a
//! fixed seed and check every outcome against an independent statement of the rules.

use iqv_models::planar2::Planar2;
use iqv_models::slider_crank::SliderCrank;
use iqv_runtime::constrained::{
    forward_dynamics, rk4_step, solve_dependent, Baumgarte, MAX_FIXED_STEP,
};
use iqv_runtime::control::{ControlError, Controller, Index};
use iqv_runtime::nalgebra::{Matrix2, SVector, Vector2};
use iqv_runtime::sim::dae::{simulate_constrained, DaeOptions};
use iqv_runtime::sim::{
    simulate_rk4, simulate_rk45, simulate_rk4_with, Log, Plant, Rk45Options, Rk4Options, SimError,
    DEFAULT_MAX_LOG_ROWS, RESERVE_ROWS,
};
use iqv_runtime::smc::observer::{Discretization, Observer};
use iqv_runtime::trajectory::{CubicSpline, Polynomial, Quintic, Trajectory, TrajectoryError};
use iqv_tests::rng::Rng;
use std::time::{Duration, Instant};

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

/// Fails (NaN torque) from `at` on: every later trial step of an adaptive integrator fails.
struct NanAfter(f64);

impl<const N: usize> Controller<N> for NanAfter {
    fn torque(
        &mut self,
        t: f64,
        _q: &SVector<f64, N>,
        _qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, ControlError> {
        Ok(SVector::repeat(if t >= self.0 { f64::NAN } else { 0.0 }))
    }
}

fn q0() -> Vector2<f64> {
    Vector2::new(0.5, -0.3)
}

/// A slider-crank state on the constraint manifold.
fn crank_state(m: &SliderCrank) -> (Vector2<f64>, Vector2<f64>) {
    let q = solve_dependent::<2, 1, _>(m, &Vector2::new(-0.3, 0.4), 1e-14, 50).unwrap();
    (q, Vector2::zeros())
}

/// Runs `f` and checks it returned within `limit` (the cases must fail before doing work).
fn quick<T>(limit: Duration, f: impl FnOnce() -> T) -> T {
    let start = Instant::now();
    let out = f();
    let took = start.elapsed();
    assert!(took < limit, "took {took:?}");
    out
}

// ---------------------------------------------------------------------------------------------
// Regression tests: the reported cases
// ---------------------------------------------------------------------------------------------

/// `dt = 1e-8, t_end = 100, log_every = 0` asked for 1e10 log rows (80 GB per column group) and
/// aborted; it is refused before anything is allocated.
#[test]
fn rk4_tiny_step_long_horizon_is_refused_up_front() {
    let arm = Planar2::default();
    let plant = Plant::new(&arm);
    let z = Vector2::zeros();
    let err = quick(Duration::from_secs(1), || {
        simulate_rk4(&plant, &mut ZeroTorque, q0(), z, 100.0, 1e-8, 0.0)
    })
    .unwrap_err()
    .error;
    // 1e10 steps are above the default budget of 1e8 steps, which runs out at t = 1.
    assert_eq!(
        err,
        SimError::StepBudgetExceeded {
            t: 1e8 * 1e-8,
            steps: 100_000_000
        }
    );
    assert!(err.to_string().contains("raise max_steps"), "{err}");
    // With an unlimited budget, the log limit refuses it instead: 1e10 + 1 rows.
    let opts = Rk4Options {
        max_steps: usize::MAX,
        ..Rk4Options::new(1e-8)
    };
    let err = quick(Duration::from_secs(1), || {
        simulate_rk4_with(&plant, &mut ZeroTorque, q0(), z, 100.0, &opts)
    })
    .unwrap_err()
    .error;
    assert!(
        matches!(err, SimError::LogTooLarge { max_rows, t } if max_rows == DEFAULT_MAX_LOG_ROWS && (t - 0.01).abs() < 1e-12),
        "{err:?}"
    );
    assert!(err.to_string().contains("raise max_log_rows"), "{err}");
    // Logging every 1 s keeps the log small; the step budget still applies.
    let err = simulate_rk4(&plant, &mut ZeroTorque, q0(), z, 100.0, 1e-8, 1.0)
        .unwrap_err()
        .error;
    assert!(
        matches!(err, SimError::StepBudgetExceeded { .. }),
        "{err:?}"
    );
}

/// A log that fits is reserved only up to `RESERVE_ROWS` and then grows.
#[test]
fn rk4_log_reservation_is_bounded() {
    let arm = Planar2::default();
    let plant = Plant::new(&arm);
    let z = Vector2::zeros();
    // 20 001 rows, more than the reservation.
    let log = simulate_rk4(&plant, &mut ZeroTorque, q0(), z, 2.0, 1e-4, 0.0).unwrap();
    assert_eq!(log.len(), 20_001);
    const { assert!(RESERVE_ROWS < 20_001) };
    // A short run reserves what it needs (the initial, 11 logged and the final row) or less.
    let log = simulate_rk4(&plant, &mut ZeroTorque, q0(), z, 1.0, 1e-3, 0.1).unwrap();
    assert_eq!(log.len(), 11);
    assert!(log.capacity() <= 12, "{}", log.capacity());
}

/// RK45 with `h_min = 0` and `max_steps = usize::MAX` grew its log without bound; it now stops
/// at the row limit, and a run whose every trial step fails stops at the relative step floor.
#[test]
fn rk45_without_minimum_step_or_budget_terminates() {
    let arm = Planar2::default();
    let plant = Plant::new(&arm);
    let z = Vector2::zeros();
    let unlimited = Rk45Options {
        h_min: 0.0,
        max_steps: usize::MAX,
        log_every: 0.0,
        max_log_rows: 2_000,
        ..Rk45Options::default()
    };
    // A passive pendulum for a million seconds, logging every step: the log limit ends it.
    let err = quick(Duration::from_secs(20), || {
        simulate_rk45(&plant, &mut ZeroTorque, q0(), z, 1e6, &unlimited)
    })
    .unwrap_err()
    .error;
    assert!(
        matches!(err, SimError::LogTooLarge { t, max_rows: 2_000 } if t > 0.0 && t < 1e6),
        "{err:?}"
    );
    // Every trial from t = 0.5 on fails: the step shrinks to the relative floor 10 ε t and the
    // run returns the failure there instead of shrinking forever.
    let err = quick(Duration::from_secs(20), || {
        simulate_rk45(&plant, &mut NanAfter(0.5), q0(), z, 1.0, &unlimited)
    })
    .unwrap_err()
    .error;
    // (The error's time is the stage that failed, right at 0.5.)
    assert!(
        matches!(err, SimError::NonFinite { t, .. } if (0.5..0.5 + 1e-9).contains(&t)),
        "{err:?}"
    );
    // A maximum step so small that the budget cannot reach t_end is refused up front.
    let tiny = Rk45Options {
        h_max: 5e-324,
        max_steps: 1_000,
        ..unlimited
    };
    let err = quick(Duration::from_secs(1), || {
        simulate_rk45(&plant, &mut ZeroTorque, q0(), z, 1.0, &tiny)
    })
    .unwrap_err()
    .error;
    assert!(
        matches!(err, SimError::StepBudgetExceeded { steps: 1_000, .. }),
        "{err:?}"
    );
    // The default options keep a row limit.
    assert_eq!(
        Rk45Options::<2>::default().max_log_rows,
        DEFAULT_MAX_LOG_ROWS
    );
}

/// `constrained::rk4_step` accepted −1, 0 and 1e6 and reported a NaN step as an indefinite
/// inertia matrix.
#[test]
fn constrained_rk4_step_refuses_bad_steps() {
    let m = SliderCrank::default();
    let (q, qd) = crank_state(&m);
    let u = Vector2::zeros();
    let step = |dt: f64| rk4_step::<2, 1, _>(&m, &q, &qd, &u, dt, Baumgarte::default());
    for dt in [
        -1.0,
        0.0,
        -0.0,
        1e6,
        f64::INFINITY,
        f64::NEG_INFINITY,
        -5e-324,
    ] {
        assert_eq!(step(dt), Err(ControlError::InvalidStep { dt }), "dt = {dt}");
    }
    assert!(
        matches!(step(f64::NAN), Err(ControlError::InvalidStep { dt }) if dt.is_nan()),
        "{:?}",
        step(f64::NAN)
    );
    let above = f64::from_bits(MAX_FIXED_STEP.to_bits() + 1);
    assert_eq!(step(above), Err(ControlError::InvalidStep { dt: above }));
    let (q1, _) = step(1e-3).unwrap();
    assert!(q1.iter().all(|x| x.is_finite()));
    // A non-finite state is reported as such, never as a bad pivot.
    let nan_q = Vector2::new(f64::NAN, q[1]);
    let nan_at_q0 = |r: Result<_, ControlError>| matches!(r, Err(ControlError::NonFiniteValue { quantity: "q", index: Index::Joint(0), value }) if value.is_nan());
    assert!(nan_at_q0(
        rk4_step::<2, 1, _>(&m, &nan_q, &qd, &u, 1e-3, Baumgarte::default()).map(|_| ())
    ));
    assert!(nan_at_q0(
        forward_dynamics::<2, 1, _>(&m, &nan_q, &qd, &u, Baumgarte::default()).map(|_| ())
    ));
    let msg = ControlError::InvalidStep { dt: -1.0 }.to_string();
    assert!(msg.contains("-1e0"), "{msg}");
}

/// The constrained closed loop validates like the others and reports errors with their time.
#[test]
fn dae_simulation_validates_and_bounds() {
    let m = SliderCrank::default();
    let (q, qd) = crank_state(&m);
    let mut passive = |_: f64, _: &Vector2<f64>, _: &Vector2<f64>| Ok(Vector2::zeros());
    let mut run = |t_end: f64, opts: DaeOptions| {
        simulate_constrained::<2, 1, _>(&m, &mut passive, q, qd, t_end, &opts)
            .map_err(SimError::from)
    };
    let base = DaeOptions {
        dt: 1e-3,
        log_every: 1e-3,
        ..DaeOptions::default()
    };
    for dt in [0.0, -1.0, 1e6, f64::INFINITY] {
        assert_eq!(
            run(1.0, DaeOptions { dt, ..base }).unwrap_err(),
            SimError::InvalidStep { dt }
        );
    }
    assert!(matches!(
        run(1.0, DaeOptions { dt: f64::NAN, ..base }),
        Err(SimError::InvalidStep { dt }) if dt.is_nan()
    ));
    assert_eq!(
        run(-1.0, base).unwrap_err(),
        SimError::InvalidHorizon { t_end: -1.0 }
    );
    // 1e11 steps: refused at once, whatever the budget allows.
    let err = quick(Duration::from_secs(1), || {
        run(1e8, DaeOptions { dt: 1e-3, ..base })
    })
    .unwrap_err();
    assert!(
        matches!(err, SimError::StepBudgetExceeded { .. }),
        "{err:?}"
    );
    let err = quick(Duration::from_secs(1), || {
        run(
            1e8,
            DaeOptions {
                max_steps: usize::MAX,
                ..base
            },
        )
    })
    .unwrap_err();
    assert!(matches!(err, SimError::LogTooLarge { .. }), "{err:?}");
    // log_every = 0 logs every step, like the other simulators.
    let log = run(
        0.01,
        DaeOptions {
            log_every: 0.0,
            ..base
        },
    )
    .unwrap();
    assert_eq!(log.t.len(), 11);
    assert_eq!(*log.t.last().unwrap(), 0.01);
    // A step that is not a divisor of t_end ends exactly at t_end with a positive last step.
    let log = run(0.0105, base).unwrap();
    assert_eq!(log.t.len(), 12);
    assert_eq!(*log.t.last().unwrap(), 0.0105);
    // A non-finite initial state is NonFinite at t = 0; a controller error keeps its time.
    let bad_q = Vector2::new(q[0], f64::INFINITY);
    assert!(matches!(
        simulate_constrained::<2, 1, _>(&m, &mut passive, bad_q, qd, 1.0, &base)
            .unwrap_err()
            .error,
        SimError::NonFinite {
            t: 0.0,
            index: 1,
            ..
        }
    ));
    let mut failing = |t: f64, _: &Vector2<f64>, _: &Vector2<f64>| {
        if t >= 0.0045 {
            Err(ControlError::Singular {
                quantity: "test controller",
                index: Index::Scalar,
                value: 0.0,
            })
        } else {
            Ok(Vector2::zeros())
        }
    };
    let failure = simulate_constrained::<2, 1, _>(&m, &mut failing, q, qd, 1.0, &base).unwrap_err();
    // The log up to the failure comes back with the error.
    assert_eq!(failure.log.t.len(), 5);
    let err = failure.error;
    assert!(
        matches!(err, SimError::Control { t, error: ControlError::Singular { quantity: "test controller", .. } } if (t - 0.005).abs() < 1e-12),
        "{err:?}"
    );
}

/// Newton's tolerance and iteration budget are validated and a miss is reported as one.
#[test]
fn solve_dependent_reports_bad_tolerance_and_no_convergence() {
    let m = SliderCrank::default();
    let guess = Vector2::new(-0.3, 0.4);
    for tol in [f64::NAN, -1.0, f64::INFINITY] {
        let r = solve_dependent::<2, 1, _>(&m, &guess, tol, 50);
        assert!(
            matches!(r, Err(ControlError::InvalidTolerance { tol: t }) if t.to_bits() == tol.to_bits()),
            "{r:?}"
        );
    }
    let r = solve_dependent::<2, 1, _>(&m, &Vector2::new(2.0, 0.4), 1e-14, 0);
    assert!(
        matches!(r, Err(ControlError::NoConvergence { residual, iterations: 0 }) if residual > 0.0),
        "{r:?}"
    );
    let r = solve_dependent::<2, 1, _>(&m, &Vector2::new(f64::NAN, 0.4), 1e-14, 50);
    assert!(
        matches!(r, Err(ControlError::NonFiniteValue { quantity: "guess Q", index: Index::Joint(0), value }) if value.is_nan()),
        "{r:?}"
    );
}

/// Trajectory durations too short for their motion were accepted and sampled to NaN.
#[test]
fn trajectories_refuse_durations_that_overflow() {
    let (a, b) = (Vector2::new(0.0, 0.0), Vector2::new(1.0, -1.0));
    assert_eq!(Quintic::new(a, b, 5e-324), Err(TrajectoryError::Overflow));
    assert_eq!(Quintic::new(a, a, 1e-200), Err(TrajectoryError::Overflow));
    assert_eq!(
        Quintic::starting_at(f64::MAX, a, b, f64::MAX),
        Err(TrajectoryError::Overflow)
    );
    let ok = Quintic::new(a, b, 1e-100).unwrap();
    let r = ok.sample(0.5e-100);
    assert!(r.q.iter().chain(&r.qd).chain(&r.qdd).all(|x| x.is_finite()));
    assert_eq!(
        CubicSpline::<2, 3>::new([0.0, 5e-324, 1.0], [a, b, a]),
        Err(TrajectoryError::Overflow)
    );
    assert_eq!(
        Polynomial::<1, 3>::new(-f64::MAX, f64::MAX, [[0.0, 1.0, 0.0]]),
        Err(TrajectoryError::Overflow)
    );
    assert_eq!(
        Polynomial::<1, 4>::new(0.0, 1e120, [[0.0, 0.0, 0.0, 1.0]]),
        Err(TrajectoryError::Overflow)
    );
    assert!(TrajectoryError::Overflow.to_string().contains("too short"));
}

// ---------------------------------------------------------------------------------------------
// Property tests: random arguments from a pool of awkward values
// ---------------------------------------------------------------------------------------------

/// A value from the awkward pool, or a log-uniform positive or negative one.
fn awkward(rng: &mut Rng) -> f64 {
    const POOL: [f64; 20] = [
        0.0,
        -0.0,
        -1.0,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        5e-324,
        f64::MIN_POSITIVE,
        1e-300,
        1e-8,
        1e-3,
        0.01,
        0.1,
        1.0,
        2.0,
        1e6,
        1e300,
        f64::MAX,
        -1e-3,
        -f64::MAX,
    ];
    #[allow(clippy::cast_possible_truncation)]
    let pick = (rng.next_u64() % 26) as usize;
    match POOL.get(pick) {
        Some(&x) => x,
        None if pick.is_multiple_of(2) => 10f64.powf(rng.uniform(-6.0, 1.0)),
        None => -10f64.powf(rng.uniform(-6.0, 1.0)),
    }
}

/// A step budget or row limit: small, so every run is cheap, with the edges 0 and 1.
fn small_count(rng: &mut Rng) -> usize {
    [0, 1, 2, 7, 60, 300][(rng.next_u64() % 6) as usize]
}

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits()
}

fn valid_fixed_step(dt: f64) -> bool {
    dt > 0.0 && dt <= MAX_FIXED_STEP
}

fn valid_time(x: f64) -> bool {
    x.is_finite() && x >= 0.0
}

/// What every successful log must satisfy.
fn check_log(log: &Log, t_end: f64, max_rows: usize, budget: usize) {
    assert!(log.len() <= max_rows, "{} rows > {max_rows}", log.len());
    assert!(!log.is_empty());
    assert!(
        log.capacity() <= RESERVE_ROWS,
        "capacity {}",
        log.capacity()
    );
    assert_eq!(*log.t().last().unwrap(), t_end);
    let s = log.stats();
    assert!(s.steps + s.rejected <= budget, "{s:?} over budget {budget}");
}

#[test]
fn rk4_arguments_property() {
    let arm = Planar2::default();
    let plant = Plant::new(&arm);
    let z = Vector2::zeros();
    let mut rng = Rng::new(0x11_0a);
    let start = Instant::now();
    let mut outcomes = [0usize; 4];
    for case in 0..20_000 {
        let (dt, t_end, log_every) = (awkward(&mut rng), awkward(&mut rng), awkward(&mut rng));
        let opts = Rk4Options {
            log_every,
            max_steps: small_count(&mut rng),
            max_log_rows: small_count(&mut rng),
            ..Rk4Options::new(dt)
        };
        let r = simulate_rk4_with(&plant, &mut ZeroTorque, q0(), z, t_end, &opts)
            .map_err(SimError::from);
        let ctx = format!(
            "case {case}: dt {dt:e} t_end {t_end:e} log_every {log_every:e} {opts:?} -> {r:?}"
        );
        if !valid_fixed_step(dt) {
            assert!(
                matches!(r, Err(SimError::InvalidStep { dt: d }) if same(d, dt)),
                "{ctx}"
            );
        } else if !valid_time(t_end) {
            assert!(
                matches!(r, Err(SimError::InvalidHorizon { t_end: e }) if same(e, t_end)),
                "{ctx}"
            );
        } else if !valid_time(log_every) {
            assert!(
                matches!(r, Err(SimError::InvalidLogInterval { log_every: l }) if same(l, log_every)),
                "{ctx}"
            );
        } else {
            match &r {
                Ok(log) => {
                    outcomes[0] += 1;
                    check_log(log, t_end, opts.max_log_rows, opts.max_steps);
                }
                Err(SimError::StepBudgetExceeded { t, steps }) => {
                    outcomes[1] += 1;
                    assert!(*steps == opts.max_steps && *t <= t_end, "{ctx}");
                    assert!(t_end / dt > opts.max_steps as f64 * (1.0 - 1e-9), "{ctx}");
                }
                Err(SimError::LogTooLarge { max_rows, t }) => {
                    outcomes[2] += 1;
                    assert!(*max_rows == opts.max_log_rows && *t <= t_end, "{ctx}");
                }
                // Huge steps of a passive pendulum overflow.
                Err(SimError::NonFinite { t, .. }) => {
                    outcomes[3] += 1;
                    assert!(*t > 0.0 && *t <= t_end, "{ctx}");
                }
                Err(_) => panic!("{ctx}"),
            }
        }
    }
    println!(
        "rk4: ok / budget / log / non-finite = {outcomes:?} in {:?}",
        start.elapsed()
    );
    assert!(
        outcomes[0] > 20 && outcomes[1] > 20 && outcomes[2] > 20,
        "{outcomes:?}"
    );
    assert!(start.elapsed() < Duration::from_secs(60));
}

#[test]
fn rk45_arguments_property() {
    let arm = Planar2::default();
    let plant = Plant::new(&arm);
    let z = Vector2::zeros();
    let mut rng = Rng::new(0x11_45);
    let start = Instant::now();
    let mut outcomes = [0usize; 5];
    for case in 0..20_000 {
        let positive = |rng: &mut Rng| {
            let x = awkward(rng);
            if rng.next_u64().is_multiple_of(3) {
                x.abs()
            } else {
                x
            }
        };
        let opts = Rk45Options {
            rtol: positive(&mut rng),
            atol: positive(&mut rng),
            h_init: if rng.next_u64().is_multiple_of(2) {
                0.0
            } else {
                positive(&mut rng)
            },
            h_min: if rng.next_u64().is_multiple_of(2) {
                0.0
            } else {
                positive(&mut rng)
            },
            h_max: if rng.next_u64().is_multiple_of(2) {
                f64::INFINITY
            } else {
                positive(&mut rng)
            },
            max_steps: small_count(&mut rng),
            log_every: if rng.next_u64().is_multiple_of(2) {
                0.0
            } else {
                positive(&mut rng)
            },
            max_log_rows: small_count(&mut rng),
            channels: None,
        };
        let t_end = positive(&mut rng);
        let r =
            simulate_rk45(&plant, &mut ZeroTorque, q0(), z, t_end, &opts).map_err(SimError::from);
        let ctx = format!("case {case}: t_end {t_end:e} {opts:?} -> {r:?}");
        let tol_ok = opts.rtol.is_finite()
            && opts.atol.is_finite()
            && opts.rtol >= 0.0
            && opts.atol >= 0.0
            && (opts.rtol > 0.0 || opts.atol > 0.0);
        let bounds_ok = opts.h_min.is_finite()
            && opts.h_min >= 0.0
            && opts.h_max > 0.0
            && opts.h_min <= opts.h_max
            && opts.h_init.is_finite()
            && opts.h_init >= 0.0;
        if !tol_ok {
            assert!(matches!(r, Err(SimError::InvalidTolerance { .. })), "{ctx}");
        } else if !bounds_ok {
            assert!(
                matches!(r, Err(SimError::InvalidStepBounds { .. })),
                "{ctx}"
            );
        } else if !valid_time(t_end) {
            assert!(matches!(r, Err(SimError::InvalidHorizon { .. })), "{ctx}");
        } else if !valid_time(opts.log_every) {
            assert!(
                matches!(r, Err(SimError::InvalidLogInterval { .. })),
                "{ctx}"
            );
        } else {
            match &r {
                Ok(log) => {
                    outcomes[0] += 1;
                    check_log(log, t_end, opts.max_log_rows, opts.max_steps);
                }
                Err(SimError::StepBudgetExceeded { steps, t }) => {
                    outcomes[1] += 1;
                    assert!(*steps == opts.max_steps && *t <= t_end, "{ctx}");
                }
                Err(SimError::LogTooLarge { max_rows, t }) => {
                    outcomes[2] += 1;
                    assert!(*max_rows == opts.max_log_rows && *t <= t_end, "{ctx}");
                }
                Err(SimError::StepSizeUnderflow { t, h }) => {
                    outcomes[3] += 1;
                    let floor = 10.0 * f64::EPSILON * t.abs();
                    assert!(*t < t_end, "{ctx}");
                    assert!(
                        h.is_nan() || *h < opts.h_min || *h <= floor || t + h <= *t,
                        "{ctx}"
                    );
                }
                Err(SimError::NonFinite { t, .. }) => {
                    outcomes[4] += 1;
                    assert!(*t <= t_end, "{ctx}");
                }
                Err(_) => panic!("{ctx}"),
            }
        }
    }
    println!(
        "rk45: ok / budget / log / underflow / non-finite = {outcomes:?} in {:?}",
        start.elapsed()
    );
    assert!(
        outcomes[0] > 5 && outcomes[1] > 5 && outcomes[2] > 5,
        "{outcomes:?}"
    );
    assert!(start.elapsed() < Duration::from_secs(60));
}

#[test]
fn constrained_arguments_property() {
    let m = SliderCrank::default();
    let (q, qd) = crank_state(&m);
    let mut passive = |_: f64, _: &Vector2<f64>, _: &Vector2<f64>| Ok(Vector2::zeros());
    let mut rng = Rng::new(0x11_dae);
    let start = Instant::now();
    let mut ok = 0;
    for case in 0..6000 {
        let dt = awkward(&mut rng);
        // rk4_step: Ok iff the step is valid; never a bad pivot for this (positive-mass) model.
        let r = rk4_step::<2, 1, _>(&m, &q, &qd, &Vector2::zeros(), dt, Baumgarte::default());
        if valid_fixed_step(dt) {
            assert!(
                matches!(
                    r,
                    Ok(_)
                        | Err(ControlError::NonFiniteValue { .. } | ControlError::Singular { .. })
                ),
                "rk4_step dt {dt:e}: {r:?}"
            );
        } else {
            assert!(
                matches!(r, Err(ControlError::InvalidStep { dt: d }) if same(d, dt)),
                "rk4_step dt {dt:e}: {r:?}"
            );
        }
        let t_end = awkward(&mut rng);
        let opts = DaeOptions {
            dt,
            log_every: small_count(&mut rng) as f64 * dt.abs(),
            max_steps: small_count(&mut rng),
            max_log_rows: small_count(&mut rng),
            project_every: small_count(&mut rng) % 3,
            ..DaeOptions::default()
        };
        let r = simulate_constrained::<2, 1, _>(&m, &mut passive, q, qd, t_end, &opts)
            .map_err(SimError::from);
        let ctx = format!("case {case}: t_end {t_end:e} {opts:?} -> {r:?}");
        if !valid_fixed_step(dt) {
            assert!(
                matches!(r, Err(SimError::InvalidStep { dt: d }) if same(d, dt)),
                "{ctx}"
            );
        } else if !valid_time(t_end) {
            assert!(matches!(r, Err(SimError::InvalidHorizon { .. })), "{ctx}");
        } else {
            match &r {
                Ok(log) => {
                    ok += 1;
                    assert!(log.t.len() <= opts.max_log_rows, "{ctx}");
                    assert!(log.t.capacity() <= RESERVE_ROWS, "{ctx}");
                    assert_eq!(*log.t.last().unwrap(), t_end, "{ctx}");
                }
                Err(
                    SimError::StepBudgetExceeded { t, .. }
                    | SimError::LogTooLarge { t, .. }
                    | SimError::NonFinite { t, .. }
                    | SimError::Constraint { t, .. },
                ) => assert!(*t <= t_end, "{ctx}"),
                Err(_) => panic!("{ctx}"),
            }
        }
    }
    println!("dae: {ok} runs completed in {:?}", start.elapsed());
    assert!(ok > 10, "{ok}");
    assert!(start.elapsed() < Duration::from_secs(60));
}

#[test]
fn sampled_observer_and_trajectory_property() {
    let mut rng = Rng::new(0x11_0b5);
    let gi = Matrix2::identity();
    for kind in [
        Discretization::ExplicitStep,
        Discretization::ZeroOrderHold,
        Discretization::FilteredDifference,
    ] {
        let l = Vector2::new(10.0, 50.0);
        let mut obs = Observer::new(l, kind).unwrap();
        obs.update(0.0, &Vector2::zeros(), &gi).unwrap();
        for _ in 0..500 {
            let dt = awkward(&mut rng);
            let before = obs;
            let r = obs.update(dt, &Vector2::new(0.1, -0.2), &gi);
            let valid = dt.is_finite()
                && dt >= 0.0
                && !(kind == Discretization::ExplicitStep && l.max() * dt >= 2.0);
            if valid {
                assert!(
                    matches!(r, Ok(_) | Err(ControlError::NonFiniteValue { .. })),
                    "{kind:?} dt {dt:e}: {r:?}"
                );
            } else {
                assert!(
                    matches!(r, Err(ControlError::InvalidStep { dt: d }) if same(d, dt)),
                    "{kind:?} dt {dt:e}: {r:?}"
                );
                assert!(before == obs, "an invalid dt changed the observer");
            }
            if r.is_err() {
                obs.reset();
                obs.update(0.0, &Vector2::zeros(), &gi).unwrap();
            }
        }
    }
    // Trajectories: whatever they accept samples to finite values on and around their span.
    for case in 0..2000 {
        let (d, x) = (awkward(&mut rng), awkward(&mut rng));
        let goal = Vector2::new(x, 0.0);
        let check = |r: iqv_runtime::trajectory::Reference<2>, what: &str| {
            assert!(
                r.q.iter().chain(&r.qd).chain(&r.qdd).all(|v| v.is_finite()),
                "case {case} {what}: {r:?}"
            );
        };
        if let Ok(traj) = Quintic::new(Vector2::zeros(), goal, d) {
            for s in [-1.0, 0.0, 0.25, 0.5, 0.999, 1.0, 2.0] {
                check(traj.sample(s * d), "quintic");
            }
        } else if d > 0.0 && d.is_finite() && x.is_finite() {
            assert_eq!(
                Quintic::new(Vector2::zeros(), goal, d),
                Err(TrajectoryError::Overflow)
            );
        }
        if let Ok(spline) = CubicSpline::<2, 3>::new(
            [0.0, d.abs(), 2.0 * d.abs()],
            [Vector2::zeros(), goal, Vector2::zeros()],
        ) {
            let span = 2.0 * d.abs();
            for s in [0.1, 0.5, 0.7, 0.99] {
                check(spline.sample(s * span), "spline");
            }
        }
        if let Ok(p) = Polynomial::<1, 3>::new(0.0, d, [[x, -x, x]]) {
            for s in [0.0, 0.3, 1.0] {
                let r = p.sample(s * d);
                assert!(
                    r.q.iter().chain(&r.qd).chain(&r.qdd).all(|v| v.is_finite()),
                    "case {case} polynomial: {r:?}"
                );
            }
        }
    }
}
