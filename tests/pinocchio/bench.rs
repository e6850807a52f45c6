//! Generated-code side of the side-by-side benchmark (tests/pinocchio/run.sh copies this file to
//! `src/main.rs` of a scratch crate and writes `src/robots.rs` next to it).
//!
//!   gen_bench values ROBOT STATES OUT   every quantity for every state, both modes, to OUT
//!   gen_bench time   ROBOT STATES MS    time each quantity for about MS ms, print
//!                                       "time MODE.NAME ns"
//!
//! The models are used only through `Default::default()` and the runtime's trait methods. The
//! methods are called on concrete types with every runtime trait in scope (`use iqv_runtime::*`)
//! rather than through generic bounds, so this file keeps compiling when a method moves to
//! another trait of the runtime.

use std::hint::black_box;

#[allow(unused_imports)]
use iqv_runtime::nalgebra::{SMatrix, SVector};
#[allow(unused_imports)]
use iqv_runtime::*;

/// q, q̇, q̈ per state, from the file prepare.py writes ("n K", then K lines of 3n numbers).
fn read_states<const N: usize>(path: &str) -> Vec<[SVector<f64, N>; 3]> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| fail(&format!("{path}: {e}")));
    let mut words = text.split_whitespace();
    let mut next = |what: &str| -> f64 {
        let w = words
            .next()
            .unwrap_or_else(|| fail(&format!("{path}: truncated at {what}")));
        w.parse()
            .unwrap_or_else(|_| fail(&format!("{path}: `{w}` is not a number")))
    };
    let (n, k) = (next("n") as usize, next("K") as usize);
    if n != N {
        fail(&format!("{path} has {n} coordinates, the model {N}"));
    }
    (0..k)
        .map(|_| core::array::from_fn(|_| SVector::from_fn(|_, _| next("a state"))))
        .collect()
}

fn fail(msg: &str) -> ! {
    eprintln!("gen_bench: {msg}");
    std::process::exit(2)
}

/// CPU time of this thread in ms: on a shared machine, time spent descheduled is not counted.
/// (std has no thread CPU clock, hence libc; this crate is a bench, not generated code.)
fn thread_ms() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `t` is a valid, writable timespec and the clock id is a constant Linux knows.
    #[allow(unsafe_code)]
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    if rc != 0 {
        fail("clock_gettime(CLOCK_THREAD_CPUTIME_ID) failed");
    }
    t.tv_sec as f64 * 1e3 + t.tv_nsec as f64 * 1e-6
}

/// Calls `f(state index)` over all states until about `ms` milliseconds of CPU time have passed;
/// ns per call. The same loop as the C++ harness's `time_it`.
fn time_it(nstates: usize, ms: f64, mut f: impl FnMut(usize)) -> f64 {
    for i in 0..nstates {
        f(i); // warm-up
    }
    let mut calls = 0u64;
    let start = thread_ms();
    loop {
        for i in 0..nstates {
            f(i);
        }
        calls += nstates as u64;
        let elapsed = thread_ms() - start;
        if elapsed >= ms {
            return elapsed * 1e6 / calls as f64;
        }
    }
}

/// One line "NAME k v…", matrices row-major (the C++ harness writes the same layout).
fn row<const R: usize, const C: usize>(
    out: &mut String,
    name: &str,
    k: usize,
    m: &SMatrix<f64, R, C>,
) {
    use std::fmt::Write as _;
    let _ = write!(out, "{name} {k}");
    for i in 0..R {
        for j in 0..C {
            let _ = write!(out, " {:?}", m[(i, j)]);
        }
    }
    out.push('\n');
}

/// Values and timings of one model in one mode (`$mode` is "rt" or "baked"). A macro, not a
/// generic function, so that no trait has to be named (see the module comment).
macro_rules! one_mode {
    ($model:expr, $n:literal, $p:literal, $b:literal, $mode:literal, $states:expr, $cmd:expr,
     $arg:expr, $out:expr) => {{
        const N: usize = $n;
        // Standard (P) and base (B) parameter counts of the regressors.
        const P: usize = $p;
        const B: usize = $b;
        let model = &$model;
        let states = &$states;
        let mut m = SMatrix::<f64, N, N>::zeros();
        let mut m2 = SMatrix::<f64, N, N>::zeros();
        let mut v = SVector::<f64, N>::zeros();
        let mut f = Ldlt::<N>::default();
        let mut y = SMatrix::<f64, N, P>::zeros();
        let mut yb = SMatrix::<f64, N, B>::zeros();
        // The factorizations take an already computed M, as Pinocchio's decompose takes data.M.
        let ms: Vec<SMatrix<f64, N, N>> = states.iter().map(|s| model.mass_matrix(&s[0])).collect();
        if $cmd == "values" {
            let out: &mut String = $out;
            // The parameters the regressors multiply (one row, state index 0).
            let (pi, pib) = (model.standard_parameters(), model.base_parameters());
            row(out, concat!($mode, ".pi"), 0, &pi.transpose());
            row(out, concat!($mode, ".pib"), 0, &pib.transpose());
            for (k, [q, qd, qdd]) in states.iter().enumerate() {
                model.mass_matrix_into(q, &mut m);
                row(out, concat!($mode, ".M"), k, &m);
                model.mass_matrix_dot_into(q, qd, &mut m2);
                row(out, concat!($mode, ".Mdot"), k, &m2);
                model.inverse_dynamics_into(q, qd, qdd, &mut v);
                row(out, concat!($mode, ".tau"), k, &v);
                model.coriolis_matrix_into(q, qd, &mut m2);
                row(out, concat!($mode, ".C"), k, &m2);
                model.coriolis_vector_into(q, qd, &mut v);
                row(out, concat!($mode, ".Cqd"), k, &v);
                model.gravity_into(q, &mut v);
                row(out, concat!($mode, ".G"), k, &v);
                model.friction_into(qd, &mut v);
                row(out, concat!($mode, ".F"), k, &v);
                if model.ldlt_from_base_into(&m, &mut f).is_err() {
                    fail(concat!($mode, ": ldlt_from_base failed"));
                }
                row(out, concat!($mode, ".Lbase"), k, &f.l);
                row(out, concat!($mode, ".Dbase"), k, &f.d.transpose());
                if model.ldlt_from_tip_into(&m, &mut f).is_err() {
                    fail(concat!($mode, ": ldlt_from_tip failed"));
                }
                row(out, concat!($mode, ".Ltip"), k, &f.l);
                row(out, concat!($mode, ".Dtip"), k, &f.d.transpose());
                model.standard_regressor_into(q, qd, qdd, &mut y);
                row(out, concat!($mode, ".Y"), k, &y);
                // q̇_r = q̇, q̈_r = q̈: the base regressor of τ.
                model.base_regressor_into(q, qd, qd, qdd, &mut yb);
                row(out, concat!($mode, ".Yb"), k, &yb);
            }
        } else {
            let ms_budget: f64 = $arg;
            let n = states.len();
            let report = |name: &str, ns: f64| println!("time {}.{name} {ns:.3}", $mode);
            report(
                "M",
                time_it(n, ms_budget, |i| {
                    model.mass_matrix_into(black_box(&states[i][0]), &mut m);
                    black_box(&mut m);
                }),
            );
            report(
                "tau",
                time_it(n, ms_budget, |i| {
                    let [q, qd, qdd] = black_box(&states[i]);
                    model.inverse_dynamics_into(q, qd, qdd, &mut v);
                    black_box(&mut v);
                }),
            );
            report(
                "C",
                time_it(n, ms_budget, |i| {
                    let [q, qd, _] = black_box(&states[i]);
                    model.coriolis_matrix_into(q, qd, &mut m);
                    black_box(&mut m);
                }),
            );
            report(
                "Cqd",
                time_it(n, ms_budget, |i| {
                    let [q, qd, _] = black_box(&states[i]);
                    model.coriolis_vector_into(q, qd, &mut v);
                    black_box(&mut v);
                }),
            );
            report(
                "G",
                time_it(n, ms_budget, |i| {
                    model.gravity_into(black_box(&states[i][0]), &mut v);
                    black_box(&mut v);
                }),
            );
            report(
                "Y",
                time_it(n, ms_budget, |i| {
                    let [q, qd, qdd] = black_box(&states[i]);
                    model.standard_regressor_into(q, qd, qdd, &mut y);
                    black_box(&mut y);
                }),
            );
            report(
                "Yb",
                time_it(n, ms_budget, |i| {
                    let [q, qd, qdd] = black_box(&states[i]);
                    model.base_regressor_into(q, qd, qd, qdd, &mut yb);
                    black_box(&mut yb);
                }),
            );
            report(
                "LDLT_base",
                time_it(n, ms_budget, |i| {
                    black_box(model.ldlt_from_base_into(black_box(&ms[i]), &mut f).is_ok());
                    black_box(&mut f);
                }),
            );
            report(
                "LDLT_tip",
                time_it(n, ms_budget, |i| {
                    black_box(model.ldlt_from_tip_into(black_box(&ms[i]), &mut f).is_ok());
                    black_box(&mut f);
                }),
            );
        }
    }};
}

/// Both modes of one robot: `$rt` generated with run-time parameters, `$baked` with `--bake`;
/// after the DOF, each mode's (standard, base) parameter counts.
macro_rules! bench {
    ($rt:ty, $baked:ty, $n:literal, ($($rtpb:literal),*), ($($bkpb:literal),*), $args:expr) => {{
        let (cmd, path, arg): (&str, &str, &str) = $args;
        let states = crate::read_states::<$n>(path);
        // black_box: the optimizer must not see the default parameters as constants, or the
        // run-time-parameter build would quietly become a baked one.
        let rt: $rt = black_box(<$rt as Default>::default());
        let baked: $baked = <$baked as Default>::default();
        let mut out = String::new();
        let budget: f64 = if cmd == "time" {
            arg.parse().unwrap_or(50.0)
        } else {
            0.0
        };
        if cmd == "values" {
            out.push_str("joints");
            for name in <$rt>::JOINT_NAMES {
                out.push(' ');
                out.push_str(name);
            }
            out.push('\n');
        }
        one_mode!(rt, $n, $($rtpb,)* "rt", states, cmd, budget, &mut out);
        one_mode!(baked, $n, $($bkpb,)* "baked", states, cmd, budget, &mut out);
        if cmd == "values" {
            std::fs::write(arg, out).unwrap_or_else(|e| fail(&format!("{arg}: {e}")));
        }
    }};
}

mod robots;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 5 || (args[1] != "values" && args[1] != "time") {
        fail("usage: gen_bench values ROBOT STATES OUT | gen_bench time ROBOT STATES MS");
    }
    if !robots::run(&args[2], (&args[1], &args[3], &args[4])) {
        fail(&format!("unknown robot {}", args[2]));
    }
}
