//! Does the emitted fused multiply-add pay? M, τ and C of PUMA 560 and Panda (the bundled
//! `generated/` code with run-time parameters, and tests/build.rs's baked builds), each source
//! compiled twice into this binary:
//!
//! * `fused`: as shipped; `mul_add` is the runtime facade's (`codegen::mul_add`), a hardware
//!   `vfmadd` when the build has `target_feature = "fma"` (`-C target-cpu=native` on an FMA
//!   CPU), `a * b + c` otherwise;
//! * `unfused`: the same file included in a module that defines its own
//!   `mul_add(a, b, c) = a * b + c`, which shadows the facade's glob import. This exists only
//!   for this measurement: the runtime has no switch for it.
//!
//! In a default build both are `a * b + c` (so their ratio shows the noise of the run); in a
//! native build `unfused / fused` is what the fusing gains. `tests/benches/fma_ab.sh` runs both
//! builds in alternation and prints the ratios; the numbers are in ARCHITECTURE.md (emitter
//! passes and FMA).

use criterion::measurement::WallTime;
use criterion::{criterion_group, BenchmarkGroup, Criterion};
use iqv_runtime::nalgebra::{SMatrix, SVector};
use iqv_runtime::{CoriolisMatrix, Dynamics};
// By path rather than `iqv_tests::rng`: fma_ab.sh builds this file in a scratch crate that depends
// on the runtime only (no compiler, no bundled models), which keeps its two release builds cheap.
#[allow(dead_code)]
#[path = "../src/rng.rs"]
mod rng;
use rng::Rng;
use std::hint::black_box;
use std::time::Instant;

/// The four files, in a module that may bring its own `mul_add`.
macro_rules! models {
    ($($unfused:item)?) => {
        pub mod puma560 {
            $($unfused)?
            include!("../../generated/src/puma560.rs");
        }
        pub mod panda {
            $($unfused)?
            include!("../../generated/src/panda.rs");
        }
        /// Baked parameters (tests/build.rs; fma_ab.sh's crate has its own build.rs that copies
        /// `iqv generate --bake` output).
        pub mod puma560_baked {
            $($unfused)?
            include!(concat!(env!("OUT_DIR"), "/puma560.rs"));
        }
        pub mod panda_baked {
            $($unfused)?
            include!(concat!(env!("OUT_DIR"), "/panda.rs"));
        }
    };
}

/// The generated code as shipped (the facade's `mul_add`).
#[allow(dead_code, unused_imports, clippy::all, clippy::pedantic)]
#[rustfmt::skip]
mod fused {
    models!();
}

/// The same code with every `mul_add` unfused: a local function shadows the glob-imported
/// `::iqv_runtime::codegen::mul_add` of each included file.
#[allow(dead_code, unused_imports, clippy::all, clippy::pedantic)]
#[rustfmt::skip]
mod unfused {
    models!(
        #[inline(always)]
        fn mul_add(a: f64, b: f64, c: f64) -> f64 {
            a * b + c
        }
    );
}

type State<const N: usize> = (SVector<f64, N>, SVector<f64, N>, SVector<f64, N>);

fn states<const N: usize>() -> Vec<State<N>> {
    let mut rng = Rng::new(7);
    (0..64).map(|_| rng.state::<N>()).collect()
}

/// The two variants agree to rounding (a fused product-sum rounds once instead of twice).
fn check_agreement<const N: usize, A, B>(a: &A, b: &B, xs: &[State<N>])
where
    A: Dynamics<N> + CoriolisMatrix<N>,
    B: Dynamics<N> + CoriolisMatrix<N>,
{
    let close = |x: &[f64], y: &[f64]| {
        let scale = x.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        x.iter().zip(y).all(|(u, v)| (u - v).abs() <= 1e-11 * scale)
    };
    for (q, qd, qdd) in xs {
        assert!(close(
            a.mass_matrix(q).as_slice(),
            b.mass_matrix(q).as_slice()
        ));
        let (ta, tb) = (
            a.inverse_dynamics(q, qd, qdd),
            b.inverse_dynamics(q, qd, qdd),
        );
        assert!(close(ta.as_slice(), tb.as_slice()));
        let (ca, cb) = (a.coriolis_matrix(q, qd), b.coriolis_matrix(q, qd));
        assert!(close(ca.as_slice(), cb.as_slice()));
    }
}

type Group<'a> = BenchmarkGroup<'a, WallTime>;

fn time_m<const N: usize, M: Dynamics<N>>(g: &mut Group, label: &str, m: &M, xs: &[State<N>]) {
    g.bench_function(label, |b| {
        let mut out = SMatrix::<f64, N, N>::zeros();
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) % xs.len();
            m.mass_matrix_into(black_box(&xs[i].0), &mut out);
            black_box(&out);
        })
    });
}

fn time_tau<const N: usize, M: Dynamics<N>>(g: &mut Group, label: &str, m: &M, xs: &[State<N>]) {
    g.bench_function(label, |b| {
        let mut out = SVector::<f64, N>::zeros();
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) % xs.len();
            let (q, qd, qdd) = &xs[i];
            m.inverse_dynamics_into(black_box(q), black_box(qd), black_box(qdd), &mut out);
            black_box(&out);
        })
    });
}

fn time_c<const N: usize, M: CoriolisMatrix<N>>(
    g: &mut Group,
    label: &str,
    m: &M,
    xs: &[State<N>],
) {
    g.bench_function(label, |b| {
        let mut out = SMatrix::<f64, N, N>::zeros();
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) % xs.len();
            m.coriolis_matrix_into(black_box(&xs[i].0), black_box(&xs[i].1), &mut out);
            black_box(&out);
        })
    });
}

/// One group per quantity with `fused` and `unfused` side by side, so the two runs of a quantity
/// are seconds apart and see the same load.
fn bench_model<const N: usize, A, B>(c: &mut Criterion, name: &str, a: A, b: B)
where
    A: Dynamics<N> + CoriolisMatrix<N>,
    B: Dynamics<N> + CoriolisMatrix<N>,
{
    let xs = states::<N>();
    check_agreement(&a, &b, &xs);
    // The parameters go through black_box so the optimiser cannot fold the defaults.
    let (a, b) = (black_box(&a), black_box(&b));
    let mut g = c.benchmark_group(format!("{name}/mass_matrix"));
    time_m(&mut g, "fused", a, &xs);
    time_m(&mut g, "unfused", b, &xs);
    g.finish();
    let mut g = c.benchmark_group(format!("{name}/inverse_dynamics"));
    time_tau(&mut g, "fused", a, &xs);
    time_tau(&mut g, "unfused", b, &xs);
    g.finish();
    let mut g = c.benchmark_group(format!("{name}/coriolis_matrix"));
    time_c(&mut g, "fused", a, &xs);
    time_c(&mut g, "unfused", b, &xs);
    g.finish();
}

fn fma(c: &mut Criterion) {
    use fused as f;
    use unfused as u;
    bench_model::<6, _, _>(
        c,
        "puma560",
        f::puma560::Puma560::default(),
        u::puma560::Puma560::default(),
    );
    bench_model::<7, _, _>(
        c,
        "panda",
        f::panda::Panda::default(),
        u::panda::Panda::default(),
    );
    bench_model::<6, _, _>(
        c,
        "puma560_baked",
        f::puma560_baked::Puma560::default(),
        u::puma560_baked::Puma560::default(),
    );
    bench_model::<7, _, _>(
        c,
        "panda_baked",
        f::panda_baked::Panda::default(),
        u::panda_baked::Panda::default(),
    );
}

criterion_group!(benches, fma);

/// Calls of one variant per timed sample, and samples per variant: the minimum over many short
/// samples, the two variants alternating sample by sample, is what a loaded machine leaves
/// comparable (a preemption only ever adds time, and both variants see the same load).
const CALLS: usize = 64;
const SAMPLES: usize = 400;

/// The minimum time per call of `f` and of `u`, sampled alternately.
fn interleaved(mut f: impl FnMut(usize), mut u: impl FnMut(usize)) -> (f64, f64) {
    let (mut best_f, mut best_u) = (f64::INFINITY, f64::INFINITY);
    let time = |g: &mut dyn FnMut(usize)| {
        let t = Instant::now();
        for i in 0..CALLS {
            g(i);
        }
        t.elapsed().as_secs_f64() * 1e9 / CALLS as f64
    };
    for _ in 0..SAMPLES {
        best_f = best_f.min(time(&mut f));
        best_u = best_u.min(time(&mut u));
    }
    (best_f, best_u)
}

/// `FMA_INTERLEAVED=1`: one line per model and quantity, `fused ns`, `unfused ns` and their
/// ratio, measured by [`interleaved`] instead of criterion (fma_ab.sh uses this).
fn interleaved_model<const N: usize, A, B>(name: &str, a: A, b: B)
where
    A: Dynamics<N> + CoriolisMatrix<N>,
    B: Dynamics<N> + CoriolisMatrix<N>,
{
    let xs = states::<N>();
    check_agreement(&a, &b, &xs);
    let (a, b) = (black_box(&a), black_box(&b));
    let n = xs.len();
    let mut out = SMatrix::<f64, N, N>::zeros();
    let mut v = SVector::<f64, N>::zeros();
    let mut rows = Vec::new();
    let (f, u) = {
        let out2 = &mut SMatrix::<f64, N, N>::zeros();
        interleaved(
            |i| {
                a.mass_matrix_into(black_box(&xs[i % n].0), &mut out);
                black_box(&out);
            },
            |i| {
                b.mass_matrix_into(black_box(&xs[i % n].0), out2);
                black_box(&*out2);
            },
        )
    };
    rows.push(("mass_matrix", f, u));
    let (f, u) = {
        let v2 = &mut SVector::<f64, N>::zeros();
        interleaved(
            |i| {
                let (q, qd, qdd) = &xs[i % n];
                a.inverse_dynamics_into(black_box(q), black_box(qd), black_box(qdd), &mut v);
                black_box(&v);
            },
            |i| {
                let (q, qd, qdd) = &xs[i % n];
                b.inverse_dynamics_into(black_box(q), black_box(qd), black_box(qdd), v2);
                black_box(&*v2);
            },
        )
    };
    rows.push(("inverse_dynamics", f, u));
    let (f, u) = {
        let out2 = &mut SMatrix::<f64, N, N>::zeros();
        interleaved(
            |i| {
                let x = &xs[i % n];
                a.coriolis_matrix_into(black_box(&x.0), black_box(&x.1), &mut out);
                black_box(&out);
            },
            |i| {
                let x = &xs[i % n];
                b.coriolis_matrix_into(black_box(&x.0), black_box(&x.1), out2);
                black_box(&*out2);
            },
        )
    };
    rows.push(("coriolis_matrix", f, u));
    for (q, f, u) in rows {
        println!("{name}/{q}\t{f:.1}\t{u:.1}\t{:.3}", u / f);
    }
}

fn main() {
    if std::env::var_os("FMA_INTERLEAVED").is_some() {
        use fused as f;
        use unfused as u;
        interleaved_model::<6, _, _>(
            "puma560",
            f::puma560::Puma560::default(),
            u::puma560::Puma560::default(),
        );
        interleaved_model::<7, _, _>(
            "panda",
            f::panda::Panda::default(),
            u::panda::Panda::default(),
        );
        interleaved_model::<6, _, _>(
            "puma560_baked",
            f::puma560_baked::Puma560::default(),
            u::puma560_baked::Puma560::default(),
        );
        interleaved_model::<7, _, _>(
            "panda_baked",
            f::panda_baked::Panda::default(),
            u::panda_baked::Panda::default(),
        );
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
