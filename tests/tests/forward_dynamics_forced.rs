//! The forward dynamics of the algorithm each model's count did not choose, forced by
//! `Config::forward_algorithm` (`iqv_tests::forced`, built by `tests/build.rs`), against the
//! bundled module's (the count's choice): the PUMA 560 by ABA against its `LᵀDL`, solo12 by
//! `LᵀDL` over `v` against its ABA with the root. Equal to relative 1e-10 at 100 random states.

use iqv_runtime::nalgebra::SVector;
use iqv_runtime::ForwardDynamics;
use iqv_tests::rng::Rng;

const STATES: usize = 100;
const REL: f64 = 1e-10;

fn close<const N: usize>(what: &str, a: &SVector<f64, N>, b: &SVector<f64, N>) {
    let scale = 1.0 + a.amax().max(b.amax());
    assert!(
        (a - b).amax() <= REL * scale,
        "{what}: forced {a} vs default {b}"
    );
}

#[test]
fn puma560_aba_equals_the_default_ltdl() {
    let (forced, default) = (
        iqv_tests::forced::puma560_aba::Puma560Aba::default(),
        iqv_models::puma560::Puma560::default(),
    );
    let mut rng = Rng::new(0xaba6);
    for _ in 0..STATES {
        let (q, qd, _) = rng.state::<6>();
        let tau: SVector<f64, 6> = rng.svector(-20.0, 20.0);
        let (mut a, mut b) = (SVector::zeros(), SVector::zeros());
        forced.forward_dynamics_into(&q, &qd, &tau, &mut a).unwrap();
        default
            .forward_dynamics_into(&q, &qd, &tau, &mut b)
            .unwrap();
        close(&format!("puma560 at q = {q}"), &a, &b);
    }
}

#[test]
fn solo12_ltdl_equals_the_default_aba() {
    let (forced, default) = (
        iqv_tests::forced::solo12_ltdl::Solo12Ltdl::default(),
        iqv_models::solo12::Solo12::default(),
    );
    let mut rng = Rng::new(0x1d1);
    for _ in 0..STATES {
        let mut q: SVector<f64, 19> = rng.svector(-1.5, 1.5);
        let n = q.fixed_rows::<4>(3).norm();
        q.fixed_rows_mut::<4>(3).unscale_mut(n);
        let v: SVector<f64, 18> = rng.svector(-2.0, 2.0);
        let tau: SVector<f64, 18> = rng.svector(-20.0, 20.0);
        let (mut a, mut b) = (SVector::zeros(), SVector::zeros());
        forced.forward_dynamics_into(&q, &v, &tau, &mut a).unwrap();
        default.forward_dynamics_into(&q, &v, &tau, &mut b).unwrap();
        close(&format!("solo12 at q = {q}"), &a, &b);
    }
}
