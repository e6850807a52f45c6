//! One joint-space controller step (state → torque, including M, C, G and the factorization)
//! with the generated model against the same law on the numeric oracle + nalgebra's
//! Cholesky / UDUᵀ (`iqv_tests::baseline`), same run. Read the ratio per group.

use criterion::{criterion_group, criterion_main, Criterion};
use iqv_runtime::control::joint::{Gains, GvcWeighting, JointController, Law};
use iqv_runtime::nalgebra::SVector;
use iqv_runtime::trajectory::{Quintic, Trajectory};
use iqv_runtime::{CoriolisMatrix, Dynamics, Factorizations, MassMatrixDot};
use iqv_tests::oracle::Oracle;
use iqv_tests::rng::Rng;
use iqv_tests::{baseline, workspace_root};
use std::hint::black_box;

fn bench_model<
    const N: usize,
    M: Dynamics<N> + CoriolisMatrix<N> + MassMatrixDot<N> + Factorizations<N> + Default,
>(
    c: &mut Criterion,
    name: &str,
) {
    let m = M::default();
    let (model, _) =
        iqv_compiler::load_model(&workspace_root().join(format!("models/{name}.yaml"))).unwrap();
    let o = Oracle::<N>::new(&model.numeric(None)).unwrap();
    let mut rng = Rng::new(11);
    let traj = Quintic::new(rng.svector(-1.0, 1.0), rng.svector(-1.0, 1.0), 1.0).unwrap();
    let g = Gains {
        kd: SVector::repeat(10.0),
        slope: SVector::repeat(15.0),
        kp: SVector::repeat(150.0),
    };
    let states: Vec<(f64, SVector<f64, N>, SVector<f64, N>)> = (0..64)
        .map(|_| {
            (
                rng.uniform(0.0, 1.0),
                rng.svector(-2.0, 2.0),
                rng.svector(-1.0, 1.0),
            )
        })
        .collect();
    for (label, law) in [
        ("classical", Law::Classical),
        ("gvc", Law::Gvc(GvcWeighting::R1)),
        ("nqv", Law::Nqv),
        ("ngvc", Law::Ngvc),
    ] {
        let mut group = c.benchmark_group(format!("{name}/{label}"));
        group.bench_function("generated", |b| {
            let mut ctl = JointController::new(&m, traj, law, g);
            let mut i = 0;
            b.iter(|| {
                i = (i + 1) % states.len();
                let (t, q, qd) = &states[i];
                black_box(ctl.step(*t, black_box(q), black_box(qd)).unwrap())
            })
        });
        group.bench_function("oracle", |b| {
            let mut i = 0;
            b.iter(|| {
                i = (i + 1) % states.len();
                let (t, q, qd) = &states[i];
                black_box(
                    baseline::torque(&o, law, &g, &traj.sample(*t), black_box(q), black_box(qd))
                        .unwrap(),
                )
            })
        });
        group.finish();
    }
}

fn benches(c: &mut Criterion) {
    bench_model::<3, iqv_models::yasukawa::Yasukawa>(c, "yasukawa");
    bench_model::<6, iqv_models::puma560::Puma560>(c, "puma560");
    bench_model::<7, iqv_models::panda::Panda>(c, "panda");
}

criterion_group! {
    name = control;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(300))
        .measurement_time(std::time::Duration::from_secs(1))
        .sample_size(30);
    targets = benches
}
criterion_main!(control);
