//! The generated floating-base forward dynamics (`ForwardDynamics<18, f64, 19>` of
//! `iqv_models::solo12`, `LᵀDL` over `v` with the root's 6×6 block dense) against the
//! independent free-flyer oracle at random states: `v̇` solves the oracle's `M v̇ + C v + G = τ`
//! and equals its Cholesky solve at relative 1e-10, as does the generated `M⁻¹` against the
//! inverse of the oracle's `M`; the runtime's numeric default agrees; a state that is not
//! finite is `Err`, never NaN.

use iqv_models::solo12::Solo12;
use iqv_runtime::forward::numeric_forward_dynamics_into;
use iqv_runtime::ForwardDynamics;
use iqv_tests::oracle_floating::FloatingOracle;
use iqv_tests::rng::Rng;
use nalgebra::{SMatrix, SVector};

const NV: usize = 18;
const NQ: usize = 19;
const STATES: usize = 120;

fn oracle() -> FloatingOracle<NV, NQ> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../models/solo12.yaml");
    let src = std::fs::read_to_string(path).expect("models/solo12.yaml");
    let (model, _) = iqv_compiler::load_model_str("solo12.yaml", &src)
        .unwrap_or_else(|e| panic!("solo12 does not load: {e}"));
    FloatingOracle::new(&model.numeric(None)).expect("oracle builds")
}

fn state(rng: &mut Rng) -> (SVector<f64, NQ>, SVector<f64, NV>, SVector<f64, NV>) {
    rng.floating_state(2.0, 5.0)
}

/// `max |a − b| / max |b|`.
fn rel<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>, b: &SMatrix<f64, R, C>) -> f64 {
    (a - b).amax() / b.amax().max(f64::MIN_POSITIVE)
}

#[test]
fn forward_dynamics_match_the_oracle() {
    let model = Solo12::default();
    let o = oracle();
    let mut rng = Rng::new(0xffd_0012);
    let mut worst = [0.0f64; 4];
    for _ in 0..STATES {
        let (q, v, tau) = state(&mut rng);
        let vd = model
            .forward_dynamics(&q, &v, &tau)
            .expect("M is positive definite");
        let m = o.mass_matrix(&q);
        let bias = o.coriolis(&q, &v) + o.gravity(&q) + o.friction(&v);
        // The residual of the oracle's equations of motion, relative to their largest term.
        let mvd = m * vd;
        let scale = mvd.amax().max(bias.amax()).max(tau.amax());
        let residual = (mvd + bias - tau).amax() / scale;
        let want = o.forward_dynamics(&q, &v, &tau).expect("regular");
        let mut numeric = SVector::zeros();
        numeric_forward_dynamics_into(&model, &q, &v, &tau, &mut numeric).expect("regular");
        let mut inv = SMatrix::<f64, NV, NV>::zeros();
        model
            .inverse_mass_matrix_into(&q, &mut inv)
            .expect("M is positive definite");
        let inv_want = m.try_inverse().expect("regular");
        let errs = [
            residual,
            rel(&vd, &want),
            rel(&numeric, &want),
            rel(&inv, &inv_want),
        ];
        for (w, e) in worst.iter_mut().zip(errs) {
            *w = w.max(e);
        }
    }
    println!(
        "solo12 over {STATES} states: residual {:.1e}, v̇ vs oracle {:.1e}, numeric default vs \
         oracle {:.1e}, M⁻¹ {:.1e}",
        worst[0], worst[1], worst[2], worst[3]
    );
    assert!(worst.iter().all(|w| *w < 1e-10), "{worst:?}");
}

/// A non-finite configuration or velocity is `Err` (a pivot that is not finite), with `out`
/// untouched, not NaN accelerations.
#[test]
fn a_state_that_is_not_finite_is_an_error() {
    let model = Solo12::default();
    let mut rng = Rng::new(0xffd_0013);
    let (q, v, tau) = state(&mut rng);
    let mut bad_q = q;
    bad_q[9] = f64::NAN;
    let mut out = SVector::<f64, NV>::from_element(7.0);
    let e = model
        .forward_dynamics_into(&bad_q, &v, &tau, &mut out)
        .expect_err("a NaN joint angle");
    assert!(!e.value.is_finite(), "{e:?}");
    assert!(out.iter().all(|x| *x == 7.0), "out is unchanged");
    let mut inv = SMatrix::<f64, NV, NV>::zeros();
    assert!(model.inverse_mass_matrix_into(&bad_q, &mut inv).is_err());
    // A configuration that is fine gives finite accelerations for any finite velocity.
    let vd = model.forward_dynamics(&q, &v, &tau).expect("regular");
    assert!(vd.iter().all(|x| x.is_finite()));
}
