//! The generated forward dynamics (`ForwardDynamics`, the algorithm each model's count chose) of
//! every bundled serial/tree model and a fixed-base quadruped against the independent oracle:
//! `M q̈ + C q̇ + G + F = τ` with the oracle's `M`, `C q̇`, `G` at 100 random states each; the
//! numeric default agrees; a massless leaf is a located pivot error, not a NaN. The generated `M⁻¹` (inherent `inverse_mass_matrix_into`,
//! from the same `LᵀDL` factors) times the oracle's `M` is the identity.

use iqv_runtime::forward::numeric_forward_dynamics_into;
use iqv_runtime::nalgebra::{SMatrix, SVector};
use iqv_runtime::sim::{Plant, SimError};
use iqv_runtime::{Dynamics, ForwardDynamics, NotPositiveDefinite};
use iqv_tests::oracle::Oracle;
use iqv_tests::rng::Rng;
use iqv_tests::workspace_root;

const STATES: usize = 100;
const REL: f64 = 1e-10;

fn oracle<const N: usize>(path: &std::path::Path) -> Oracle<N> {
    let (m, _) = iqv_compiler::load_model(path).unwrap_or_else(|e| panic!("{e}"));
    Oracle::new(&m.numeric(None)).unwrap()
}

fn check<const N: usize, M: ForwardDynamics<N> + InverseMass<N> + Default>(model: &str) {
    let path = workspace_root()
        .join("models")
        .join(format!("{model}.yaml"));
    check_at::<N, M>(model, &path);
}

/// The generated inherent `inverse_mass_matrix_into`, for the generic check.
trait InverseMass<const N: usize> {
    fn inverse(&self, q: &SVector<f64, N>) -> Result<SMatrix<f64, N, N>, NotPositiveDefinite>;
}

macro_rules! inverse_mass {
    ($($path:ident :: $module:ident :: $ty:ident [$n:literal]),* $(,)?) => {
        $(
            impl InverseMass<$n> for $path::$module::$ty {
                fn inverse(
                    &self,
                    q: &SVector<f64, $n>,
                ) -> Result<SMatrix<f64, $n, $n>, NotPositiveDefinite> {
                    let mut out = SMatrix::repeat(7.0);
                    self.inverse_mass_matrix_into(q, &mut out).map(|()| out)
                }
            }
        )*
    };
}

macro_rules! inverse_mass_models {
    ($($module:ident :: $ty:ident [$n:literal]),* $(,)?) => {
        inverse_mass!($(iqv_models :: $module :: $ty [$n]),*);
    };
}

iqv_tests::bundled_models!(inverse_mass_models);
mod imported {
    pub use iqv_tests::imported::quadruped12;
}
inverse_mass!(imported::quadruped12::Quadruped12[12]);

fn check_at<const N: usize, M: ForwardDynamics<N> + InverseMass<N> + Default>(
    model: &str,
    path: &std::path::Path,
) {
    let gen = M::default();
    let ora = oracle::<N>(path);
    let mut rng = Rng::new(0xfd ^ model.len() as u64);
    for _ in 0..STATES {
        let (q, qd, _) = rng.state::<N>();
        let tau: SVector<f64, N> = rng.svector(-20.0, 20.0);
        let qdd = gen
            .forward_dynamics(&q, &qd, &tau)
            .unwrap_or_else(|e| panic!("{model}: {e} at {q}"));
        let m = ora.mass_matrix(&q);
        let (c, g, f) = (ora.coriolis(&q, &qd), ora.gravity(&q), ora.friction(&qd));
        let residual = m * qdd + c + g + f - tau;
        let scale = (m * qdd).amax() + c.amax() + g.amax() + f.amax() + tau.amax();
        assert!(
            residual.amax() <= REL * scale,
            "{model}: M q̈ + C q̇ + G + F − τ = {residual} (scale {scale:e}) at q = {q}"
        );
        let mut numeric = SVector::zeros();
        numeric_forward_dynamics_into(&gen, &q, &qd, &tau, &mut numeric).unwrap();
        assert!(
            (numeric - qdd).amax() <= 1e-8 * (1.0 + qdd.amax()),
            "{model}: generated {qdd} vs numeric {numeric}"
        );
        // M⁻¹ from the same factors: the oracle's M times it is the identity.
        let inv = gen
            .inverse(&q)
            .unwrap_or_else(|e| panic!("{model}: {e} at {q}"));
        let err = (m * inv - SMatrix::<f64, N, N>::identity()).amax();
        let cond = m.amax() * inv.amax();
        assert!(
            err <= REL * N as f64 * cond,
            "{model}: M M⁻¹ − 1 = {err:e} (‖M‖‖M⁻¹‖ {cond:e}) at q = {q}"
        );
        assert_eq!(inv, inv.transpose(), "{model}: M⁻¹ symmetric");
    }
}

macro_rules! models {
    ($($module:ident :: $ty:ident [$n:literal]),* $(,)?) => {
        $(
            #[test]
            fn $module() {
                check::<$n, iqv_models::$module::$ty>(stringify!($module));
            }
        )*
    };
}

iqv_tests::bundled_models!(models);

/// A branched tree: four 3-joint legs on a fixed base (`tests/models/quadruped12.yaml`).
#[test]
fn quadruped12() {
    let path = workspace_root().join("tests/models/quadruped12.yaml");
    check_at::<12, iqv_tests::imported::quadruped12::Quadruped12>("quadruped12", &path);
}

#[test]
fn a_massless_leaf_is_a_located_pivot_error() {
    use iqv_models::planar2::{Planar2, Planar2Params};
    let arm = Planar2::new(Planar2Params {
        m2: 0.0,
        i2: 0.0,
        ..Planar2Params::DEFAULT
    });
    let (q, qd, tau) = (
        SVector::from([0.3, -0.7]),
        SVector::from([0.2, 0.1]),
        SVector::from([1.0, 0.0]),
    );
    let mut out = SVector::<f64, 2>::repeat(7.0);
    // Generated: the tip is eliminated first, its pivot is its own (zero) inertia.
    let e = arm
        .forward_dynamics_into(&q, &qd, &tau, &mut out)
        .unwrap_err();
    assert_eq!(
        e,
        NotPositiveDefinite {
            joint: 1,
            value: 0.0
        }
    );
    assert_eq!(
        out,
        SVector::<f64, 2>::repeat(7.0),
        "nothing written on failure"
    );
    assert!(e.to_string().contains("joint 1"), "{e}");
    // M⁻¹ from the same factors fails at the same pivot, writing nothing.
    let mut inv = SMatrix::<f64, 2, 2>::repeat(7.0);
    let ei = arm.inverse_mass_matrix_into(&q, &mut inv).unwrap_err();
    assert_eq!(ei, e);
    assert_eq!(inv, SMatrix::<f64, 2, 2>::repeat(7.0));
    // Numeric default (Cholesky from the base): the same joint.
    let e = numeric_forward_dynamics_into(&arm, &q, &qd, &tau, &mut out).unwrap_err();
    assert_eq!(e.joint, 1);
    assert!(e.value.abs() < 1e-12, "{e:?}");
    // The simulator reports it as such, not as a NaN.
    let r = Plant::new(&arm).forward_dynamics(0.5, &q, &qd, &tau);
    assert_eq!(r, Err(SimError::NotPositiveDefinite { t: 0.5 }));
    // And the regular arm is fine at the same state.
    let ok = Planar2::default().forward_dynamics(&q, &qd, &tau).unwrap();
    let back = Planar2::default().inverse_dynamics(&q, &qd, &ok);
    assert!((back - tau).amax() < 1e-12);
}
