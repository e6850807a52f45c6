//! The single-precision cost (issue 15, I9): `M`, `τ` and one controller step (GVC R1 and
//! NGVC, gains from `Design::for_sample_time(1e-3)`) on the `f32` and the `f64` models of the
//! PUMA 560 and the Panda, the fixed-rate steps of Fung & Chang (slider-crank) and of the
//! adaptive law (PUMA 560), and the observer-based steps of `smc::step` (configuration,
//! operational on the flange pose) on the PUMA, in one run. Read the `f32`/`f64` ratio per
//! group. On x86-64 scalar SSE has the same latency for both, so expect a ratio near 1; on an
//! FPU without `f64` (a Cortex-M4F) `f64` is emulated in software and the ratio is the point.
//!
//! `cargo bench -p iqv-tests --bench f32 -- --warm-up-time 0.5 --measurement-time 1.5 --noplot`

use criterion::{criterion_group, criterion_main, Criterion};
use iqv_runtime::control::gains::Design;
use iqv_runtime::control::joint::{GvcWeighting, JointController, Law};
use iqv_runtime::nalgebra::SVector;
use iqv_runtime::trajectory::Quintic;
use iqv_runtime::{CoriolisMatrix, Dynamics, Factorizations, MassMatrixDot, Real};
use iqv_tests::rng::Rng;
use std::hint::black_box;

/// 64 states `(t, q, q̇, q̈)`, on the `f32` grid so both scalars see the same values.
type States<const N: usize> = Vec<(f64, SVector<f64, N>, SVector<f64, N>, SVector<f64, N>)>;

fn states<const N: usize>() -> States<N> {
    let mut rng = Rng::new(0xf32);
    let on_grid = |v: SVector<f64, N>| v.map(f32::of).map(Real::wide);
    (0..64)
        .map(|_| {
            let (q, qd, qdd) = rng.state::<N>();
            (rng.uniform(0.0, 1.0), on_grid(q), on_grid(qd), on_grid(qdd))
        })
        .collect()
}

fn bench_model<const N: usize, A, B>(c: &mut Criterion, a: &A, b: &B, name: &str)
where
    A: Dynamics<N> + CoriolisMatrix<N> + MassMatrixDot<N> + Factorizations<N>,
    B: Dynamics<N, f32> + CoriolisMatrix<N, f32> + MassMatrixDot<N, f32> + Factorizations<N, f32>,
{
    let s64 = states::<N>();
    let s32: Vec<_> = s64
        .iter()
        .map(|(t, q, qd, qdd)| (*t, q.map(f32::of), qd.map(f32::of), qdd.map(f32::of)))
        .collect();
    let n = s64.len();

    let mut group = c.benchmark_group(format!("{name}/mass_matrix"));
    group.bench_function("f64", |bch| {
        let mut i = 0;
        bch.iter(|| {
            i = (i + 1) % n;
            black_box(a.mass_matrix(black_box(&s64[i].1)))
        })
    });
    group.bench_function("f32", |bch| {
        let mut i = 0;
        bch.iter(|| {
            i = (i + 1) % n;
            black_box(b.mass_matrix(black_box(&s32[i].1)))
        })
    });
    group.finish();

    let mut group = c.benchmark_group(format!("{name}/inverse_dynamics"));
    group.bench_function("f64", |bch| {
        let mut i = 0;
        bch.iter(|| {
            i = (i + 1) % n;
            let (_, q, qd, qdd) = &s64[i];
            black_box(a.inverse_dynamics(black_box(q), black_box(qd), black_box(qdd)))
        })
    });
    group.bench_function("f32", |bch| {
        let mut i = 0;
        bch.iter(|| {
            i = (i + 1) % n;
            let (_, q, qd, qdd) = &s32[i];
            black_box(b.inverse_dynamics(black_box(q), black_box(qd), black_box(qdd)))
        })
    });
    group.finish();

    let start = s64[0].1;
    let traj = Quintic::new(start, s64[1].1, 1.0).unwrap();
    let design = Design::for_sample_time(1e-3);
    for (label, law) in [("gvc", Law::Gvc(GvcWeighting::R1)), ("ngvc", Law::Ngvc)] {
        let mut c64 = JointController::from_design(a, traj, law, &start, &design, None).unwrap();
        let mut c32 =
            JointController::from_design(b, traj, law, &start.map(f32::of), &design, None).unwrap();
        let mut group = c.benchmark_group(format!("{name}/step_{label}"));
        group.bench_function("f64", |bch| {
            let mut i = 0;
            bch.iter(|| {
                i = (i + 1) % n;
                let (t, q, qd, _) = &s64[i];
                black_box(c64.step(*t, black_box(q), black_box(qd)).unwrap())
            })
        });
        group.bench_function("f32", |bch| {
            let mut i = 0;
            bch.iter(|| {
                i = (i + 1) % n;
                let (t, q, qd, _) = &s32[i];
                black_box(c32.step(*t, black_box(q), black_box(qd)).unwrap())
            })
        });
        group.finish();
    }
}

/// The observer-based fixed-rate steps (`smc::step`, ZOH observer, linear law, `h` = 1 ms):
/// the configuration task and the operational task on the flange pose with a posture, f32 and
/// f64 in one run.
fn bench_smc(c: &mut Criterion) {
    use iqv_models::f32 as s;
    use iqv_models::puma560::Puma560;
    use iqv_runtime::smc::{
        step, ConfigurationTask, Convergence, Discretization, Observer, OperationalTask, Posture,
        SlidingLaw,
    };
    use iqv_runtime::trajectory::{Reference, SetPoint};
    use iqv_runtime::TaskMap;
    let (a, b) = (Puma560::default(), s::puma560::Puma560::default());
    let s64 = states::<6>();
    let s32: Vec<_> = s64
        .iter()
        .map(|(_, q, qd, _)| (q.map(f32::of), qd.map(f32::of)))
        .collect();
    let n = s64.len();
    fn config<S: Real>() -> ConfigurationTask<6, S> {
        let law = SlidingLaw::new(Convergence::Linear { rho: S::of(25.0) }).unwrap();
        let obs = Observer::new(SVector::repeat(S::of(200.0)), Discretization::ZeroOrderHold);
        ConfigurationTask::new(SVector::repeat(S::of(10.0)), law, obs.unwrap()).unwrap()
    }
    fn operational<S: Real>() -> OperationalTask<6, 6, S> {
        let law = SlidingLaw::new(Convergence::Linear { rho: S::of(25.0) }).unwrap();
        let obs = Observer::new(SVector::repeat(S::of(200.0)), Discretization::ZeroOrderHold);
        OperationalTask::new(SVector::repeat(S::of(10.0)), law, obs.unwrap()).unwrap()
    }
    fn posture<S: Real>(q: SVector<f64, 6>) -> Posture<6, SetPoint<6>, S> {
        Posture::new(
            SetPoint::new(q),
            SVector::repeat(S::of(25.0)),
            SVector::repeat(S::of(10.0)),
        )
        .unwrap()
    }
    let goal = s64[1].1;
    let (r64, r32) = (Reference::hold(goal), Reference::hold(goal.map(f32::of)));

    let mut group = c.benchmark_group("puma560/smc_configuration");
    let mut t64 = config::<f64>();
    group.bench_function("f64", |bch| {
        let mut i = 0;
        bch.iter(|| {
            i = (i + 1) % n;
            let (_, q, qd, _) = &s64[i];
            black_box(step::configuration(
                &a,
                &mut t64,
                1e-3,
                black_box(q),
                black_box(qd),
                &r64,
            ))
        })
    });
    let mut t32 = config::<f32>();
    group.bench_function("f32", |bch| {
        let mut i = 0;
        bch.iter(|| {
            i = (i + 1) % n;
            let (q, qd) = &s32[i];
            black_box(step::configuration(
                &b,
                &mut t32,
                1e-3,
                black_box(q),
                black_box(qd),
                &r32,
            ))
        })
    });
    group.finish();

    let mut group = c.benchmark_group("puma560/smc_operational@flange");
    let (map64, map32) = (a.flange(), b.flange());
    let (x64, x32) = (map64.value(&goal), map32.value(&goal.map(f32::of)));
    let (p64, p32) = (posture::<f64>(goal), posture::<f32>(goal));
    let mut t64 = operational::<f64>();
    group.bench_function("f64", |bch| {
        let mut i = 0;
        let rx = Reference::hold(x64);
        bch.iter(|| {
            i = (i + 1) % n;
            let (_, q, qd, _) = &s64[i];
            black_box(step::operational(
                &a,
                &map64,
                &mut t64,
                &p64,
                1e-3,
                black_box(q),
                black_box(qd),
                &rx,
                &r64,
            ))
        })
    });
    let mut t32 = operational::<f32>();
    group.bench_function("f32", |bch| {
        let mut i = 0;
        let rx = Reference::hold(x32);
        bch.iter(|| {
            i = (i + 1) % n;
            let (q, qd) = &s32[i];
            black_box(step::operational(
                &b,
                &map32,
                &mut t32,
                &p32,
                1e-3,
                black_box(q),
                black_box(qd),
                &rx,
                &r32,
            ))
        })
    });
    group.finish();
}

/// The fixed-rate steps of Fung & Chang (slider-crank, its declared actuation, saturation) and
/// of the adaptive law (PUMA 560, bounded, saturation) in `f64` and `f32`: the `step:fung` and
/// `step:adaptive` rows of `iqv stats`, measured.
fn bench_fung_adaptive(c: &mut Criterion) {
    use iqv_models::f32 as s;
    use iqv_models::{puma560, slider_crank};
    use iqv_runtime::constrained::solve_dependent;
    use iqv_runtime::control::adaptive::{AdaptiveGains, Bounds};
    use iqv_runtime::control::fung::{Actuation, FungGains, Switching as FungSwitching};
    use iqv_runtime::control::joint::Switching;
    use iqv_runtime::control::step::{self, AdaptiveStep};
    use iqv_runtime::regressor::BaseRegressor;
    use iqv_runtime::trajectory::Reference;

    let (sc64, sc32) = (
        slider_crank::SliderCrank::default(),
        s::slider_crank::SliderCrank::default(),
    );
    // Consistent states along the crank angle (φ from the loop closure).
    let mut rng = Rng::new(0xf0);
    let chain: Vec<(SVector<f64, 2>, SVector<f64, 2>)> = (0..64)
        .map(|_| {
            let theta = rng.uniform(4.0, 6.0);
            let q = solve_dependent::<2, 1, _>(&sc64, &SVector::from([-0.3, theta]), 1e-14, 50)
                .unwrap()
                .map(f32::of)
                .map(Real::wide);
            (q, SVector::from([0.0, rng.uniform(-1.0, 1.0)]))
        })
        .collect();
    let g64 = FungGains {
        slope: SVector::repeat(5.0),
        alpha: 1.0,
        k: 1.0,
        lambda_d: SVector::repeat(-15.0),
    };
    let g32 = g64.cast::<f32>();
    let actuation = Actuation::from_model::<2, 1, slider_crank::SliderCrank>();
    let sw = FungSwitching::Saturation { width: 0.01 };
    let r64 = Reference::hold(SVector::from([5.76]));
    let r32 = Reference::hold(SVector::from([5.76f32]));
    let n = chain.len();
    let mut group = c.benchmark_group("slider_crank/step_fung");
    group.bench_function("f64", |bch| {
        let mut i = 0;
        bch.iter(|| {
            i = (i + 1) % n;
            let (q, qd) = &chain[i];
            let qa = SVector::zeros();
            black_box(
                step::fung(
                    &sc64,
                    &g64,
                    sw,
                    actuation,
                    black_box(q),
                    black_box(qd),
                    &qa,
                    &r64,
                )
                .unwrap(),
            )
        })
    });
    let chain32: Vec<_> = chain
        .iter()
        .map(|(q, qd)| (q.map(f32::of), qd.map(f32::of)))
        .collect();
    group.bench_function("f32", |bch| {
        let mut i = 0;
        bch.iter(|| {
            i = (i + 1) % n;
            let (q, qd) = &chain32[i];
            let qa = SVector::zeros();
            black_box(
                step::fung(
                    &sc32,
                    &g32,
                    sw,
                    actuation,
                    black_box(q),
                    black_box(qd),
                    &qa,
                    &r32,
                )
                .unwrap(),
            )
        })
    });
    group.finish();

    let (p64, p32) = (puma560::Puma560::default(), s::puma560::Puma560::default());
    let s64 = states::<6>();
    let s32: Vec<_> = s64
        .iter()
        .map(|(_, q, qd, qdd)| (q.map(f32::of), qd.map(f32::of), qdd.map(f32::of)))
        .collect();
    let gains = AdaptiveGains::<6, 36> {
        slope: SVector::repeat(8.0),
        kd: SVector::from([40.0, 60.0, 15.0, 0.3, 0.3, 0.05]),
        gamma: SVector::repeat(0.5),
    };
    let switching = |w: f64| Switching::Saturation {
        gain: SVector::repeat(w),
        width: SVector::repeat(0.05),
    };
    let start = p64.base_parameters();
    let mut st64 = AdaptiveStep::new(gains, start, 1e-3);
    st64.switching = switching(1.0);
    st64.bounds = Some(Bounds::around(&start, &start.map(|p| 0.5 * p.abs() + 0.5)));
    let mut st32 = AdaptiveStep::new(gains.cast::<f32>(), p32.base_parameters(), 1e-3f32);
    st32.switching = Switching::Saturation {
        gain: SVector::repeat(1.0f32),
        width: SVector::repeat(0.05f32),
    };
    st32.bounds = st64.bounds.map(|b| b.cast::<f32>());
    // Each sample continues from the state the last one left (a pending rate: the worst case).
    let mut group = c.benchmark_group("puma560/step_adaptive");
    group.bench_function("f64", |bch| {
        let mut i = 0;
        bch.iter(|| {
            i = (i + 1) % n;
            let (_, q, qd, qdd) = &s64[i];
            let r = Reference {
                q: *q,
                qd: *qd,
                qdd: *qdd,
            };
            let q = q + SVector::repeat(0.01);
            black_box(step::adaptive(&p64, &mut st64, black_box(&q), black_box(qd), &r).unwrap())
        })
    });
    group.bench_function("f32", |bch| {
        let mut i = 0;
        bch.iter(|| {
            i = (i + 1) % n;
            let (q, qd, qdd) = &s32[i];
            let r = Reference {
                q: *q,
                qd: *qd,
                qdd: *qdd,
            };
            let q = q + SVector::repeat(0.01f32);
            black_box(step::adaptive(&p32, &mut st32, black_box(&q), black_box(qd), &r).unwrap())
        })
    });
    group.finish();
}

fn benches(c: &mut Criterion) {
    use iqv_models::f32 as s;
    use iqv_models::{panda, puma560};
    bench_model::<6, _, _>(
        c,
        &puma560::Puma560::default(),
        &s::puma560::Puma560::default(),
        "puma560",
    );
    bench_model::<7, _, _>(
        c,
        &panda::Panda::default(),
        &s::panda::Panda::default(),
        "panda",
    );
    bench_smc(c);
    bench_fung_adaptive(c);
}

criterion_group! {
    name = f32_cost;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(500))
        .measurement_time(std::time::Duration::from_millis(1500))
        .sample_size(30);
    targets = benches
}
criterion_main!(f32_cost);
