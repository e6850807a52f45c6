//! Generated forward dynamics (`M = LᵀDL` from the tips, one straight-line body) against the
//! numeric baseline every `Dynamics` gets by default: generated `M`, `C q̇`, `G`, `F`, then
//! nalgebra's Cholesky (`iqv_runtime::forward::numeric_forward_dynamics_into`). Each group holds
//! `generated` and `numeric` for one model: read the ratio. The `inverse_mass_matrix` groups
//! compare the generated `M⁻¹` from the same factors with generated `M` and nalgebra's
//! `Cholesky::inverse`. The `forward_algorithm` groups time the count's choice against the other
//! algorithm forced (`iqv_tests::forced`: PUMA 560 `LᵀDL` vs ABA, solo12 ABA vs `LᵀDL`), both
//! with run-time parameters, at the same random states.

use criterion::{criterion_group, criterion_main, Criterion};
use iqv_runtime::forward::numeric_forward_dynamics_into;
use iqv_runtime::nalgebra::{Cholesky, SMatrix, SVector};
use iqv_runtime::{Dynamics, ForwardDynamics};
use iqv_tests::rng::Rng;
use std::hint::black_box;

type State<const N: usize> = (SVector<f64, N>, SVector<f64, N>, SVector<f64, N>);

fn states<const N: usize>() -> Vec<State<N>> {
    let mut rng = Rng::new(7);
    (0..64)
        .map(|_| {
            let (q, qd, _) = rng.state::<N>();
            (q, qd, rng.svector(-20.0, 20.0))
        })
        .collect()
}

fn bench_model<const N: usize, M: ForwardDynamics<N> + Default>(c: &mut Criterion, name: &str) {
    let gen = M::default();
    let xs = states::<N>();
    let mut g = c.benchmark_group(format!("{name}/forward_dynamics"));
    g.bench_function("generated", |b| {
        let mut out = SVector::<f64, N>::zeros();
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) % xs.len();
            let (q, qd, tau) = &xs[i];
            let r =
                gen.forward_dynamics_into(black_box(q), black_box(qd), black_box(tau), &mut out);
            let _ = black_box((r, &out));
        })
    });
    g.bench_function("numeric", |b| {
        let mut out = SVector::<f64, N>::zeros();
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) % xs.len();
            let (q, qd, tau) = &xs[i];
            let r = numeric_forward_dynamics_into(
                &gen,
                black_box(q),
                black_box(qd),
                black_box(tau),
                &mut out,
            );
            let _ = black_box((r, &out));
        })
    });
    g.finish();
}

/// The floating-base solo12 (`n_v = 18`, `n_q = 19`): the generated forward dynamics over `v`
/// (ABA with the root, the count's choice) against
/// the numeric default, at random states with a unit quaternion.
fn bench_solo12(c: &mut Criterion) {
    use iqv_models::solo12::Solo12;
    let gen = Solo12::default();
    let xs = solo12_states();
    let mut g = c.benchmark_group("solo12/forward_dynamics");
    g.bench_function("generated", |b| {
        let mut out = SVector::<f64, 18>::zeros();
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) % xs.len();
            let (q, v, tau) = &xs[i];
            let r = gen.forward_dynamics_into(black_box(q), black_box(v), black_box(tau), &mut out);
            let _ = black_box((r, &out));
        })
    });
    g.bench_function("numeric", |b| {
        let mut out = SVector::<f64, 18>::zeros();
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) % xs.len();
            let (q, v, tau) = &xs[i];
            let r = numeric_forward_dynamics_into(
                &gen,
                black_box(q),
                black_box(v),
                black_box(tau),
                &mut out,
            );
            let _ = black_box((r, &out));
        })
    });
    g.finish();
}

/// The count's choice (`default`) against the other algorithm forced, in one group.
fn bench_choice<const N: usize, const NQ: usize, D, F>(
    c: &mut Criterion,
    name: &str,
    [chosen, other]: [&str; 2],
    xs: &[(SVector<f64, NQ>, SVector<f64, N>, SVector<f64, N>)],
) where
    D: ForwardDynamics<N, f64, NQ> + Default,
    F: ForwardDynamics<N, f64, NQ> + Default,
{
    let mut g = c.benchmark_group(format!("{name}/forward_algorithm"));
    fn run<const N: usize, const NQ: usize, M: ForwardDynamics<N, f64, NQ>>(
        m: &M,
        xs: &[(SVector<f64, NQ>, SVector<f64, N>, SVector<f64, N>)],
        b: &mut criterion::Bencher,
    ) {
        let mut out = SVector::<f64, N>::zeros();
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) % xs.len();
            let (q, v, tau) = &xs[i];
            let r = m.forward_dynamics_into(black_box(q), black_box(v), black_box(tau), &mut out);
            let _ = black_box((r, &out));
        })
    }
    let (d, f) = (D::default(), F::default());
    g.bench_function(format!("{chosen} (count)"), |b| run(&d, xs, b));
    g.bench_function(format!("{other} (forced)"), |b| run(&f, xs, b));
    g.finish();
}

/// Random solo12 states: unit quaternion.
fn solo12_states() -> Vec<(SVector<f64, 19>, SVector<f64, 18>, SVector<f64, 18>)> {
    let mut rng = Rng::new(7);
    (0..64)
        .map(|_| {
            let mut q: SVector<f64, 19> = rng.svector(-1.5, 1.5);
            let n = q.fixed_rows::<4>(3).norm();
            q.fixed_rows_mut::<4>(3).unscale_mut(n);
            (q, rng.svector(-2.0, 2.0), rng.svector(-20.0, 20.0))
        })
        .collect()
}

/// `M(q)⁻¹`: the generated body from the `LᵀDL` factors against generated `M` and nalgebra's
/// `Cholesky::inverse`.
macro_rules! bench_inverse {
    ($c:expr, $n:literal, $ty:ty, $name:literal) => {{
        let gen = <$ty>::default();
        let xs = states::<$n>();
        let mut g = $c.benchmark_group(concat!($name, "/inverse_mass_matrix"));
        g.bench_function("generated", |b| {
            let mut out = SMatrix::<f64, $n, $n>::zeros();
            let mut i = 0;
            b.iter(|| {
                i = (i + 1) % xs.len();
                let r = gen.inverse_mass_matrix_into(black_box(&xs[i].0), &mut out);
                let _ = black_box((r, &out));
            })
        });
        g.bench_function("numeric", |b| {
            let mut m = SMatrix::<f64, $n, $n>::zeros();
            let mut i = 0;
            b.iter(|| {
                i = (i + 1) % xs.len();
                gen.mass_matrix_into(black_box(&xs[i].0), &mut m);
                let inv = Cholesky::new(m).map(|c| c.inverse());
                let _ = black_box(inv);
            })
        });
        g.finish();
    }};
}

fn benches(c: &mut Criterion) {
    bench_model::<6, iqv_models::puma560::Puma560>(c, "puma560");
    bench_model::<7, iqv_models::panda::Panda>(c, "panda");
    bench_model::<6, iqv_models::ur5::Ur5>(c, "ur5");
    bench_model::<12, iqv_tests::imported::quadruped12::Quadruped12>(c, "quadruped12");
    bench_solo12(c);
    bench_choice::<6, 6, iqv_models::puma560::Puma560, iqv_tests::forced::puma560_aba::Puma560Aba>(
        c,
        "puma560",
        ["ltdl", "aba"],
        &states::<6>(),
    );
    bench_choice::<18, 19, iqv_models::solo12::Solo12, iqv_tests::forced::solo12_ltdl::Solo12Ltdl>(
        c,
        "solo12",
        ["aba", "ltdl"],
        &solo12_states(),
    );
    bench_inverse!(c, 6, iqv_models::puma560::Puma560, "puma560");
    bench_inverse!(c, 7, iqv_models::panda::Panda, "panda");
    bench_inverse!(c, 6, iqv_models::ur5::Ur5, "ur5");
    bench_inverse!(
        c,
        12,
        iqv_tests::imported::quadruped12::Quadruped12,
        "quadruped12"
    );
}

criterion_group!(forward, benches);
criterion_main!(forward);
