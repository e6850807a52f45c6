//! The checked-in single-precision models (`iqv_models::f32`, issue 15) against their `f64`
//! counterparts: a first accuracy check, not the study (that is `ACCURACY.md`, I8).
//!
//! 1000 random states per model (`q` uniform in ±π, `q̇` in ±2, `q̈` in ±5), rounded to `f32`
//! first so that the `f64` code sees the same inputs: what is compared is the error of the
//! `f32` computation alone. The metric is normwise, `‖y₃₂ − y₆₄‖∞ / ‖y₆₄‖∞`, with the norm of
//! `C q̇` floored at `1e-3 ·` that of `τ` (a relative error of `C q̇` at `q̇ ≈ 0` means nothing).
//! The largest errors seen (x86-64, 2026-12-24) are 2.5e-6 for `τ` and 1.4e-5 for `C q̇`
//! (yasukawa); the bound, `TOLERANCE`, is 7 times that: it catches a wrong constant or a
//! missing term (errors of order 1), and a loss of precision well beyond rounding.

use iqv_runtime::nalgebra::{SMatrix, SVector};
use iqv_runtime::{Dynamics, Mechanism};
use iqv_tests::rng::Rng;

/// The largest normwise relative error accepted for `M`, `C q̇`, `G` and `τ`.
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

/// Largest errors of `M`, `C q̇`, `G`, `τ` over the states.
fn compare<const N: usize, A: Dynamics<N>, B: Dynamics<N, f32>>(
    a: &A,
    b: &B,
    seed: u64,
) -> [f64; 4] {
    let mut rng = Rng::new(seed);
    let mut worst = [0.0f64; 4];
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
        let errs = [
            rel(&b.mass_matrix(&q32), &a.mass_matrix(&q), 0.0),
            rel(
                &b.coriolis_vector(&q32, &qd32),
                &a.coriolis_vector(&q, &qd),
                floor,
            ),
            rel(&b.gravity(&q32), &a.gravity(&q), floor),
            rel(&b.inverse_dynamics(&q32, &qd32, &qdd32), &tau, 0.0),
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
    let mut table = String::from("model            M         C q̇       G         τ\n");
    for (name, e) in &results {
        table.push_str(&format!(
            "{name:<16} {:.2e}  {:.2e}  {:.2e}  {:.2e}\n",
            e[0], e[1], e[2], e[3]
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
