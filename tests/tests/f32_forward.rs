//! `ForwardDynamics<N, f32>` of the checked-in single-precision models (issue 15) against the
//! `f64` forward dynamics, over 1000 random states per model (`tests/src/accuracy_forward.rs`
//! draws them: `q` in ±π, `q̇` in ±2, `τ` the inverse dynamics of a `q̈` in ±5, all rounded to
//! `f32`): the max and 99th percentile of the normwise relative error of `q̈`, the residual
//! `M q̈ + C q̇ + G + F − τ` computed in `f32`, and `M⁻¹`. The slider-crank (a closed chain)
//! has the runtime's numeric default in both scalars, now generic too.
//!
//! Measured on x86-64 (2026-12-24, see `ACCURACY.md`): the bounds below are about 6–10× that;
//! they catch a wrong term (an error of order 1) and a loss of precision beyond rounding.

use iqv_runtime::forward::numeric_forward_dynamics_into;
use iqv_runtime::nalgebra::SVector;
use iqv_runtime::{ForwardDynamics, Real};
use iqv_tests::accuracy::{Summary, STATES};
use iqv_tests::accuracy_forward::{forward_samples, inverse_samples, Sample};
use iqv_tests::rng::Rng;

/// Largest normwise relative error of `q̈` accepted at any state (measured: 3.4e-5, the
/// slider-crank's numeric default; 2.2e-5 planar2, 1.4e-5 ur5, 1.3e-5 panda).
const QDD_MAX: f64 = 2e-4;
/// Largest normwise error in units of the perturbation bound `κ(M) ε₃₂` (measured: 103, the
/// slider-crank; 0.0007 for the PUMA, whose κ(M) ≈ 1e5 does not show in its error).
const KAPPA_UNITS: f64 = 1000.0;
/// Largest `f32` residual relative to `‖τ‖∞` (measured: 2.7e-6 ≈ 23 ε₃₂, yasukawa_heavy).
const RESIDUAL: f64 = 2e-5;

struct Outcome {
    name: &'static str,
    qdd: Summary,
    units: Summary,
    residual: Summary,
    kappa: Summary,
}

fn summarize(name: &'static str, s: &[Sample]) -> Outcome {
    let eps = f64::from(f32::EPSILON);
    let col = |f: &dyn Fn(&Sample) -> f64| Summary::of(&s.iter().map(f).collect::<Vec<_>>());
    Outcome {
        name,
        qdd: col(&|x| x.qdd.0),
        units: col(&|x| x.qdd.0 / (x.kappa * eps)),
        residual: col(&|x| x.residual.0),
        kappa: col(&|x| x.kappa),
    }
}

fn run<const N: usize, A, B>(a: &A, b: &B, seed: u64) -> Outcome
where
    A: ForwardDynamics<N>,
    B: ForwardDynamics<N, f32>,
{
    let s = forward_samples(a, b, seed).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.len(), STATES);
    summarize(A::NAME, &s)
}

#[test]
fn f32_forward_dynamics_agrees_with_f64() {
    use iqv_models::f32 as s;
    use iqv_models::*;
    let results = [
        run(&ddarm::Ddarm::default(), &s::ddarm::Ddarm::default(), 1),
        run(&panda::Panda::default(), &s::panda::Panda::default(), 2),
        run(
            &planar2::Planar2::default(),
            &s::planar2::Planar2::default(),
            3,
        ),
        run(
            &planar2_contact::Planar2Contact::default(),
            &s::planar2_contact::Planar2Contact::default(),
            4,
        ),
        run(
            &puma560::Puma560::default(),
            &s::puma560::Puma560::default(),
            5,
        ),
        run(
            &slider_crank::SliderCrank::default(),
            &s::slider_crank::SliderCrank::default(),
            6,
        ),
        run(&ur5::Ur5::default(), &s::ur5::Ur5::default(), 7),
        run(
            &yasukawa::Yasukawa::default(),
            &s::yasukawa::Yasukawa::default(),
            8,
        ),
        run(
            &yasukawa_heavy::YasukawaHeavy::default(),
            &s::yasukawa_heavy::YasukawaHeavy::default(),
            9,
        ),
    ];
    let mut table =
        String::from("model            q̈ max     q̈ p99     /(κε) max  residual max  κ(M) max\n");
    for r in &results {
        table.push_str(&format!(
            "{:<16} {:.2e}  {:.2e}  {:.2e}   {:.2e}      {:.2e}\n",
            r.name, r.qdd.max, r.qdd.p99, r.units.max, r.residual.max, r.kappa.max
        ));
    }
    eprintln!("f32 forward dynamics against f64, {STATES} states per model:\n{table}");
    for r in &results {
        assert!(r.qdd.max <= QDD_MAX, "{}: q̈ error\n{table}", r.name);
        assert!(
            r.units.max <= KAPPA_UNITS,
            "{}: beyond κ ε\n{table}",
            r.name
        );
        assert!(r.residual.max <= RESIDUAL, "{}: residual\n{table}", r.name);
        assert!(r.qdd.p99 <= r.qdd.max && r.qdd.median <= r.qdd.p99);
        // Not exact: the f32 code really computes in single precision.
        assert!(r.qdd.max > 1e-8, "{}: f32 equals f64?\n{table}", r.name);
    }
}

#[test]
fn f32_inverse_mass_matrix_agrees_with_f64() {
    use iqv_models::f32 as s;
    use iqv_models::*;
    let check = |name: &str, e: Vec<(f64, f64)>| {
        let n = Summary::of(&e.iter().map(|x| x.0).collect::<Vec<_>>());
        eprintln!(
            "{name:<16} M⁻¹ normwise max {:.2e}, p99 {:.2e}",
            n.max, n.p99
        );
        assert!(n.max <= QDD_MAX && n.max > 1e-9, "{name}: {n:?}");
    };
    let ok = |r: Result<Vec<(f64, f64)>, String>| r.unwrap_or_else(|e| panic!("{e}"));
    check(
        "panda",
        ok(inverse_samples(
            &panda::Panda::default(),
            &s::panda::Panda::default(),
            12,
        )),
    );
    check(
        "puma560",
        ok(inverse_samples(
            &puma560::Puma560::default(),
            &s::puma560::Puma560::default(),
            15,
        )),
    );
    check(
        "ur5",
        ok(inverse_samples(
            &ur5::Ur5::default(),
            &s::ur5::Ur5::default(),
            17,
        )),
    );
    check(
        "yasukawa_heavy",
        ok(inverse_samples(
            &yasukawa_heavy::YasukawaHeavy::default(),
            &s::yasukawa_heavy::YasukawaHeavy::default(),
            19,
        )),
    );
}

/// The generated `f32` override against the runtime's numeric default in `f32` (generic now):
/// two `f32` algorithms on the same inputs agree to the conditioning bound.
#[test]
fn generated_f32_override_matches_the_f32_numeric_default() {
    let model = iqv_models::f32::puma560::Puma560::default();
    let mut rng = Rng::new(41);
    let pi = std::f64::consts::PI;
    for _ in 0..200 {
        let q = rng.svector::<6>(-pi, pi).map(f32::of);
        let qd = rng.svector::<6>(-2.0, 2.0).map(f32::of);
        let tau = rng.svector::<6>(-20.0, 20.0).map(f32::of);
        let generated = model.forward_dynamics(&q, &qd, &tau).expect("regular");
        let mut numeric = SVector::<f32, 6>::zeros();
        numeric_forward_dynamics_into(&model, &q, &qd, &tau, &mut numeric).expect("regular");
        let d = (generated - numeric).map(Real::wide).amax() / numeric.map(Real::wide).amax();
        assert!(d < 1e-2, "{d:e}: {generated:?} vs {numeric:?}");
    }
}
