//! Constrained forward dynamics and a Fung–Chang controller step on the generated mechanisms,
//! against a numeric baseline in the same run: hand-written poses with finite-difference M, C q̇,
//! G, Φ_Q and Φ̇_Q Q̇, and nalgebra's LU on the dynamic KKT matrix (`iqv_tests::planar_oracle`).
//! The reduced model `A = LᵀML`, `N1 = ML̇ + CL`, `LᵀG` is timed as generated (one fused body)
//! against its composition from the generated M, C, G, L and L̇ by matrix products.

use criterion::{criterion_group, criterion_main, Criterion};
use iqv_runtime::constrained::{
    forward_dynamics, reduced_dynamics_composed, solve_dependent, Baumgarte, Constraints,
    ReducedDynamics, ReducedMap,
};
use iqv_runtime::control::fung::{FungController, FungGains};
use iqv_runtime::nalgebra::{SMatrix, SVector, Vector1};
use iqv_runtime::trajectory::SetPoint;
use iqv_runtime::{CoriolisMatrix, Dynamics};
use iqv_tests::planar_oracle::{self, PlanarOracle};
use iqv_tests::rng::Rng;
use std::hint::black_box;

fn bench<const N: usize, const K: usize, M>(
    c: &mut Criterion,
    name: &str,
    m: &M,
    o: &PlanarOracle,
    guess: SVector<f64, N>,
) where
    M: Dynamics<N>
        + CoriolisMatrix<N>
        + Constraints<N, K>
        + ReducedMap<N, 1>
        + ReducedDynamics<N, 1>,
{
    let mut rng = Rng::new(3);
    let states: Vec<(SVector<f64, N>, SVector<f64, N>, SVector<f64, N>)> = (0..32)
        .map(|_| {
            let mut g = guess;
            g[N - 1] += rng.uniform(-0.2, 0.2);
            let q = solve_dependent::<N, K, _>(m, &g, 1e-14, 50).unwrap();
            (q, rng.svector(-1.0, 1.0), rng.svector(-1.0, 1.0))
        })
        .collect();
    // The numeric baseline of both groups: the oracle's forward dynamics.
    let oracle = |b: &mut criterion::Bencher| {
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) % states.len();
            let (q, qd, tau) = &states[i];
            black_box(
                o.forward_dynamics(
                    black_box(q.as_slice()),
                    black_box(qd.as_slice()),
                    tau.as_slice(),
                )
                .unwrap(),
            )
        })
    };
    let mut g = c.benchmark_group(format!("{name}/forward_dynamics"));
    g.bench_function("generated", |b| {
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) % states.len();
            let (q, qd, tau) = &states[i];
            black_box(
                forward_dynamics::<N, K, _>(
                    m,
                    black_box(q),
                    black_box(qd),
                    black_box(tau),
                    Baumgarte::default(),
                )
                .unwrap(),
            )
        })
    });
    g.bench_function("oracle", oracle);
    g.finish();
    let mut g = c.benchmark_group(format!("{name}/reduced_dynamics"));
    g.bench_function("generated", |b| {
        let mut i = 0;
        let (mut a, mut n1, mut lg) = (SMatrix::zeros(), SMatrix::zeros(), SVector::zeros());
        b.iter(|| {
            i = (i + 1) % states.len();
            let (q, qd, _) = &states[i];
            m.reduced_dynamics_into(black_box(q), black_box(qd), &mut a, &mut n1, &mut lg)
                .unwrap();
            black_box((&a, &n1, &lg));
        })
    });
    g.bench_function("composed", |b| {
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) % states.len();
            let (q, qd, _) = &states[i];
            black_box(reduced_dynamics_composed::<N, 1, _>(m, black_box(q), black_box(qd)).unwrap())
        })
    });
    g.finish();
    // The controller step: generated model terms + KKT multiplier (the baseline is its forward
    // dynamics evaluation, the dominant cost of the same step built numerically).
    let gains = FungGains {
        slope: Vector1::new(5.0),
        alpha: 1.0,
        k: 1.0,
        lambda_d: SVector::<f64, K>::repeat(-15.0),
    };
    let ctl = FungController::<N, K, 1, _, _>::new(
        m,
        SetPoint::new(Vector1::new(guess[N - 1] + 0.5)),
        gains,
    );
    let mut g = c.benchmark_group(format!("{name}/fung_step"));
    g.bench_function("generated", |b| {
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) % states.len();
            let (q, qd, _) = &states[i];
            black_box(
                ctl.step(0.1, black_box(q), black_box(qd), &SVector::zeros())
                    .unwrap(),
            )
        })
    });
    g.bench_function("oracle", oracle);
    g.finish();
}

fn benches(c: &mut Criterion) {
    let sc = iqv_models::slider_crank::SliderCrank::default();
    bench::<2, 1, _>(
        c,
        "slider_crank",
        &sc,
        &planar_oracle::slider_crank(),
        SVector::from([-0.3, 4.712]),
    );
    let qr = iqv_models::quick_return::QuickReturn::default();
    bench::<3, 2, _>(
        c,
        "quick_return",
        &qr,
        &planar_oracle::quick_return(),
        SVector::from([0.0, 0.0, 3.3]),
    );
    let tg = iqv_models::toggle::Toggle::default();
    bench::<3, 2, _>(
        c,
        "toggle",
        &tg,
        &planar_oracle::toggle(),
        SVector::from([1.1, -0.7, 4.9]),
    );
}

criterion_group! {
    name = mechanisms;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(300))
        .measurement_time(std::time::Duration::from_secs(1))
        .sample_size(30);
    targets = benches
}
criterion_main!(mechanisms);
