//! Issue 12: the generated regressors against a numeric baseline in the same run. The baseline
//! builds `Y` column by column from the independent oracle's Newton–Euler: by linearity
//! `Y e_k = τ(π₀ + e_k) − τ(π₀)`, one oracle per unit parameter vector (prepared outside the
//! timed loop), so `P + 1` recursions per regressor. Read the ratio within each group.

use criterion::{criterion_group, criterion_main, Criterion};
use iqv_compiler::model::NumericModel;
use iqv_models::{panda::Panda, puma560::Puma560};
use iqv_runtime::nalgebra::{SMatrix, SVector};
use iqv_runtime::{BaseRegressor, StandardRegressor};
use iqv_tests::oracle::Oracle;
use iqv_tests::rng::Rng;
use iqv_tests::workspace_root;
use std::hint::black_box;

type State<const N: usize> = (SVector<f64, N>, SVector<f64, N>, SVector<f64, N>);

fn states<const N: usize>() -> Vec<State<N>> {
    let mut rng = Rng::new(7);
    (0..64).map(|_| rng.state::<N>()).collect()
}

/// The model with link `l`'s ten standard parameters `v` (every link of these models has one).
fn with_link(nm: &NumericModel, l: usize, v: &[f64]) -> NumericModel {
    let mut nm = nm.clone();
    let link = &mut nm.joints[l].link;
    let m = v[0];
    let c = [v[1] / m, v[2] / m, v[3] / m];
    let cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
    let io = [[v[4], v[5], v[7]], [v[5], v[6], v[8]], [v[7], v[8], v[9]]];
    for a in 0..3 {
        for b in 0..3 {
            let shift = m * (if a == b { cc } else { 0.0 } - c[a] * c[b]);
            link.inertia[a][b] = io[a][b] - shift;
        }
    }
    link.mass = m;
    link.com = c;
    nm
}

/// `π₀` (every mass raised by 1 kg, so that `c = h/m` exists for every unit perturbation) and
/// one oracle per `π₀ + e_k`.
fn column_oracles<const N: usize>(name: &str, pi: &[f64]) -> (Oracle<N>, Vec<Oracle<N>>) {
    let path = workspace_root().join("models").join(format!("{name}.yaml"));
    let (model, _) = iqv_compiler::load_model(&path).unwrap();
    let mut nm = model.numeric(None);
    let mut p0 = pi.to_vec();
    for l in 0..N {
        p0[10 * l] += 1.0;
        nm = with_link(&nm, l, &p0[10 * l..10 * l + 10]);
    }
    let base = Oracle::<N>::new(&nm).unwrap();
    let cols = (0..10 * N)
        .map(|k| {
            let l = k / 10;
            let mut v = p0[10 * l..10 * l + 10].to_vec();
            v[k % 10] += 1.0;
            Oracle::<N>::new(&with_link(&nm, l, &v)).unwrap()
        })
        .collect();
    (base, cols)
}

fn bench_model<const N: usize, const P: usize, const B: usize, M>(c: &mut Criterion, name: &str)
where
    M: StandardRegressor<N, P> + BaseRegressor<N, B> + Default,
{
    let gen = M::default();
    let xs = states::<N>();
    let (base, cols) = column_oracles::<N>(name, gen.standard_parameters().as_slice());
    let mut g = c.benchmark_group(format!("{name}/standard_regressor"));
    g.bench_function("generated", |b| {
        let mut out = SMatrix::<f64, N, P>::zeros();
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) % xs.len();
            let (q, qd, qdd) = &xs[i];
            gen.standard_regressor_into(black_box(q), black_box(qd), black_box(qdd), &mut out);
            black_box(&out);
        })
    });
    g.bench_function("oracle_columns", |b| {
        let mut out = SMatrix::<f64, N, P>::zeros();
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) % xs.len();
            let (q, qd, qdd) = &xs[i];
            let t0 = base.inverse_dynamics(black_box(q), black_box(qd), black_box(qdd));
            for (k, o) in cols.iter().enumerate() {
                out.set_column(k, &(o.inverse_dynamics(q, qd, qdd) - t0));
            }
            black_box(&out);
        })
    });
    g.finish();
    let mut g = c.benchmark_group(format!("{name}/base_regressor"));
    g.bench_function("generated", |b| {
        let mut out = SMatrix::<f64, N, B>::zeros();
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) % xs.len();
            let (q, qd, qdd) = &xs[i];
            let qd_r = xs[(i + 1) % xs.len()].1;
            gen.base_regressor_into(black_box(q), black_box(qd), &qd_r, black_box(qdd), &mut out);
            black_box(&out);
        })
    });
    g.finish();
}

fn regressors(c: &mut Criterion) {
    bench_model::<6, 60, 36, Puma560>(c, "puma560");
    bench_model::<7, 70, 43, Panda>(c, "panda");
}

criterion_group!(benches, regressors);
criterion_main!(benches);
