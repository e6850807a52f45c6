//! One operational-space controller step with the generated model and task map against the
//! same law on the numeric oracle with finite-difference task Jacobians and nalgebra's
//! Cholesky (`iqv_tests::baseline::task_torque`), same run.

use criterion::{criterion_group, criterion_main, Criterion};
use iqv_runtime::control::joint::Law;
use iqv_runtime::control::operational::{Direct, TaskController, TaskGains};
use iqv_runtime::nalgebra::{SVector, Vector3};
use iqv_runtime::trajectory::{Quintic, Trajectory};
use iqv_runtime::TaskMap;
use iqv_tests::oracle::Oracle;
use iqv_tests::rng::Rng;
use iqv_tests::{baseline, workspace_root};
use std::hint::black_box;

fn oracle<const N: usize>(name: &str) -> Oracle<N> {
    let (m, _) =
        iqv_compiler::load_model(&workspace_root().join(format!("models/{name}.yaml"))).unwrap();
    Oracle::new(&m.numeric(None)).unwrap()
}

fn bench<const N: usize, const M: usize, F: TaskMap<N, M> + Copy, Mdl>(
    c: &mut Criterion,
    name: &str,
    model: &Mdl,
    map: F,
    o: &Oracle<N>,
    fk: &dyn Fn(&SVector<f64, N>) -> SVector<f64, M>,
) where
    Mdl: iqv_runtime::Dynamics<N> + iqv_runtime::CoriolisMatrix<N> + iqv_runtime::Factorizations<N>,
{
    let mut rng = Rng::new(5);
    let q_goal = rng.svector::<N>(-1.0, 1.0);
    let traj = Quintic::new(map.value(&(q_goal * 0.9)), map.value(&q_goal), 1.0).unwrap();
    let gains = TaskGains {
        kd: SVector::repeat(10.0),
        slope: SVector::repeat(20.0),
        kp: SVector::repeat(20.0),
        damping: 0.25,
    };
    let states: Vec<(f64, SVector<f64, N>, SVector<f64, N>)> = (0..64)
        .map(|_| {
            (
                rng.uniform(0.0, 1.0),
                q_goal + rng.svector(-0.3, 0.3),
                rng.svector(-1.0, 1.0),
            )
        })
        .collect();
    for (label, law) in [("classical", Law::Classical), ("ngvc", Law::Ngvc)] {
        let mut group = c.benchmark_group(format!("{name}/op_{label}"));
        group.bench_function("generated", |b| {
            let mut ctl = TaskController::new(model, map, Direct(traj), law, gains);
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
                    baseline::task_torque(
                        o,
                        fk,
                        law,
                        &gains,
                        &traj.sample(*t),
                        black_box(q),
                        black_box(qd),
                    )
                    .unwrap(),
                )
            })
        });
        group.finish();
    }
}

/// Roll–pitch–yaw of R = Rz(yaw) Ry(pitch) Rx(roll).
fn rpy(r: &iqv_runtime::nalgebra::Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        r[(2, 1)].atan2(r[(2, 2)]),
        (-r[(2, 0)]).atan2(r[(0, 0)].hypot(r[(1, 0)])),
        r[(1, 0)].atan2(r[(0, 0)]),
    )
}

fn benches(c: &mut Criterion) {
    let yas = iqv_models::yasukawa::Yasukawa::default();
    let oy = oracle::<3>("yasukawa");
    let fk_y = |q: &SVector<f64, 3>| {
        let p = oy.link_poses(q)[2].1;
        SVector::<f64, 5>::from([p[0], p[1], p[2], q[0], q[1] + q[2]])
    };
    bench(c, "yasukawa", &yas, yas.tool(), &oy, &fk_y);
    let puma = iqv_models::puma560::Puma560::default();
    let op = oracle::<6>("puma560");
    let fk_p = |q: &SVector<f64, 6>| {
        let (r, p) = op.link_poses(q)[5];
        let a = rpy(&r);
        SVector::<f64, 6>::from([p[0], p[1], p[2], a[0], a[1], a[2]])
    };
    bench(c, "puma560", &puma, puma.flange(), &op, &fk_p);
}

criterion_group! {
    name = task_control;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(300))
        .measurement_time(std::time::Duration::from_secs(1))
        .sample_size(30);
    targets = benches
}
criterion_main!(task_control);
