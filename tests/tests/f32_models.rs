//! The checked-in single-precision models (`iqv_models::f32`, issue 15) against their `f64`
//! counterparts: a first accuracy check, not the study (that is `ACCURACY.md`, I8).
//!
//! 1000 random states per model (`q` uniform in ±π, `q̇` in ±2, `q̈` in ±5), rounded to `f32`
//! first so that the `f64` code sees the same inputs: what is compared is the error of the
//! `f32` computation alone. The metric is normwise, `‖y₃₂ − y₆₄‖∞ / ‖y₆₄‖∞`, with the norm of
//! `C q̇` floored at `1e-3 ·` that of `τ` (a relative error of `C q̇` at `q̇ ≈ 0` means nothing).
//! The largest errors seen (x86-64, 2026-12-24) are 2.5e-6 for `τ`, 6.8e-7 for `Φ` and
//! 1.4e-5 for `C q̇` (yasukawa); the bound, `TOLERANCE`, is 7 times that: it catches a wrong
//! constant or a missing term (errors of order 1), and a loss of precision well beyond
//! rounding. Normwise errors are dominated by the large entries: the small ones (the PUMA's
//! wrist pivots) need the componentwise metric of the study.

use iqv_runtime::nalgebra::{SMatrix, SVector};
use iqv_runtime::{Dynamics, Factorizations, Mechanism};
use iqv_tests::rng::Rng;

/// The largest normwise relative error accepted for `M`, `C q̇`, `G`, `τ` and `Φ`.
const TOLERANCE: f64 = 1e-4;
const STATES: usize = 1000;

fn rel<const R: usize, const C: usize>(
    a: &SMatrix<f32, R, C>,
    b: &SMatrix<f64, R, C>,
    floor: f64,
) -> f64 {
    let d = a.map(f64::from) - b;
    d.amax() / b.amax().max(floor).max(f64::MIN_POSITIVE)
}

/// Largest errors of `M`, `C q̇`, `G`, `τ` and the upper Cholesky factor `Φ` of `M` over the
/// states (`Φ` of each scalar's own `M`: the error of `M` and of the factorization together).
fn compare<const N: usize, A, B>(a: &A, b: &B, seed: u64) -> [f64; 5]
where
    A: Dynamics<N> + Factorizations<N>,
    B: Dynamics<N, f32> + Factorizations<N, f32>,
{
    let mut rng = Rng::new(seed);
    let mut worst = [0.0f64; 5];
    let round = |v: SVector<f64, N>| v.map(|x| x as f32);
    for _ in 0..STATES {
        let q32 = round(rng.svector::<N>(-std::f64::consts::PI, std::f64::consts::PI));
        let qd32 = round(rng.svector::<N>(-2.0, 2.0));
        let qdd32 = round(rng.svector::<N>(-5.0, 5.0));
        let (q, qd, qdd) = (
            q32.map(f64::from),
            qd32.map(f64::from),
            qdd32.map(f64::from),
        );
        let tau = a.inverse_dynamics(&q, &qd, &qdd);
        let floor = 1e-3 * tau.amax();
        let (m, m32) = (a.mass_matrix(&q), b.mass_matrix(&q32));
        let mut phi = SMatrix::<f64, N, N>::zeros();
        let mut phi32 = SMatrix::<f32, N, N>::zeros();
        let f64_ok = a.cholesky_upper_into(&m, &mut phi).is_ok();
        let f32_ok = b.cholesky_upper_into(&m32, &mut phi32).is_ok();
        assert_eq!(
            f64_ok,
            f32_ok,
            "{}: the factorization fails in one scalar only",
            A::NAME
        );
        let errs = [
            rel(&m32, &m, 0.0),
            rel(
                &b.coriolis_vector(&q32, &qd32),
                &a.coriolis_vector(&q, &qd),
                floor,
            ),
            rel(&b.gravity(&q32), &a.gravity(&q), floor),
            rel(&b.inverse_dynamics(&q32, &qd32, &qdd32), &tau, 0.0),
            if f64_ok { rel(&phi32, &phi, 0.0) } else { 0.0 },
        ];
        for (w, e) in worst.iter_mut().zip(errs) {
            assert!(e.is_finite(), "{}: a non-finite error", A::NAME);
            *w = w.max(e);
        }
    }
    worst
}

#[test]
fn f32_models_agree_with_f64() {
    use iqv_models::f32 as s;
    use iqv_models::*;
    let results = [
        (
            ddarm::Ddarm::NAME,
            compare(&ddarm::Ddarm::default(), &s::ddarm::Ddarm::default(), 1),
        ),
        (
            panda::Panda::NAME,
            compare(&panda::Panda::default(), &s::panda::Panda::default(), 2),
        ),
        (
            planar2::Planar2::NAME,
            compare(
                &planar2::Planar2::default(),
                &s::planar2::Planar2::default(),
                3,
            ),
        ),
        (
            planar2_contact::Planar2Contact::NAME,
            compare(
                &planar2_contact::Planar2Contact::default(),
                &s::planar2_contact::Planar2Contact::default(),
                4,
            ),
        ),
        (
            puma560::Puma560::NAME,
            compare(
                &puma560::Puma560::default(),
                &s::puma560::Puma560::default(),
                5,
            ),
        ),
        (
            slider_crank::SliderCrank::NAME,
            compare(
                &slider_crank::SliderCrank::default(),
                &s::slider_crank::SliderCrank::default(),
                6,
            ),
        ),
        (
            ur5::Ur5::NAME,
            compare(&ur5::Ur5::default(), &s::ur5::Ur5::default(), 7),
        ),
        (
            yasukawa::Yasukawa::NAME,
            compare(
                &yasukawa::Yasukawa::default(),
                &s::yasukawa::Yasukawa::default(),
                8,
            ),
        ),
        (
            yasukawa_heavy::YasukawaHeavy::NAME,
            compare(
                &yasukawa_heavy::YasukawaHeavy::default(),
                &s::yasukawa_heavy::YasukawaHeavy::default(),
                9,
            ),
        ),
    ];
    let mut table = String::from("model            M         C q̇       G         τ         Φ\n");
    for (name, e) in &results {
        table.push_str(&format!(
            "{name:<16} {:.2e}  {:.2e}  {:.2e}  {:.2e}  {:.2e}\n",
            e[0], e[1], e[2], e[3], e[4]
        ));
    }
    eprintln!("largest normwise relative error of f32 against f64, {STATES} states:\n{table}");
    for (name, e) in &results {
        assert!(
            e.iter().all(|x| *x <= TOLERANCE),
            "{name}: an f32 error above {TOLERANCE:e}:\n{table}"
        );
        // Not exact either: the f32 code really computes in single precision.
        assert!(
            e.iter().any(|x| *x > 1e-9),
            "{name}: f32 equals f64 exactly?\n{table}"
        );
    }
}

/// The `f32` factorizations test their pivots as the `f32` forward dynamics does: a pivot must be
/// a normal `f32` (a subnormal one has lost its digits, and its reciprocal overflows), so
/// `M = diag(1, 1e-39)` fails at joint 1 in all three kernels while `diag(1, 1e-30)` passes;
/// the `f64` kernels accept both.
#[test]
fn f32_factorizations_reject_subnormal_pivots() {
    use iqv_runtime::factor::Ldlt;
    let arm32 = iqv_models::f32::planar2::Planar2::default();
    let arm64 = iqv_models::planar2::Planar2::default();
    for (tiny, fails) in [(1e-39f32, true), (1e-30, false)] {
        assert_eq!(tiny.is_normal(), !fails);
        let m = SMatrix::<f32, 2, 2>::from_diagonal(&SVector::from([1.0, tiny]));
        let mut l = Ldlt::<2, f32>::default();
        let mut phi = SMatrix::<f32, 2, 2>::zeros();
        let results = [
            arm32.ldlt_from_base_into(&m, &mut l),
            arm32.ldlt_from_tip_into(&m, &mut l),
            arm32.cholesky_upper_into(&m, &mut phi),
        ];
        for (k, r) in results.into_iter().enumerate() {
            match r {
                Err(e) => {
                    assert!(fails, "kernel {k}: {tiny:e} is normal, yet {e}");
                    assert_eq!((e.joint, e.value), (1, f64::from(tiny)), "kernel {k}");
                }
                Ok(()) => assert!(!fails, "kernel {k} accepted the subnormal pivot {tiny:e}"),
            }
        }
        let m64 = m.map(f64::from);
        let mut l64 = Ldlt::<2>::default();
        assert!(arm64.ldlt_from_base_into(&m64, &mut l64).is_ok());
    }
}
