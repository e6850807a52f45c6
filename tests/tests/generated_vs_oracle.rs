//! Every bundled model's generated code against the independent numeric oracle (world-frame
//! Newton–Euler and composite rigid bodies, `iqv_tests::oracle`), at 100 random states each,
//! plus the structural identities and a passive energy-conservation run.

use iqv_runtime::nalgebra::{SMatrix, SVector};
use iqv_runtime::{CoriolisMatrix, Dynamics, MassMatrixDot};
use iqv_tests::oracle::Oracle;
use iqv_tests::rng::Rng;
use iqv_tests::workspace_root;

const STATES: usize = 100;
const REL: f64 = 1e-9;

fn oracle<const N: usize>(model: &str) -> Oracle<N> {
    let path = workspace_root()
        .join("models")
        .join(format!("{model}.yaml"));
    let (m, _) = iqv_compiler::load_model(&path).unwrap_or_else(|e| panic!("{e}"));
    Oracle::new(&m.numeric(None)).unwrap()
}

/// |a − b| ≤ REL·(1 + scale), with `scale` the magnitude of the quantity being compared.
fn close_vec<const N: usize>(what: &str, a: &SVector<f64, N>, b: &SVector<f64, N>, scale: f64) {
    let err = (a - b).amax();
    assert!(
        err <= REL * (1.0 + scale),
        "{what}: generated {a} vs oracle {b} (error {err:e})"
    );
}

fn close_mat<const N: usize>(what: &str, a: &SMatrix<f64, N, N>, b: &SMatrix<f64, N, N>) {
    let err = (a - b).amax();
    assert!(
        err <= REL * (1.0 + b.amax()),
        "{what}: error {err:e}\ngenerated {a}oracle {b}"
    );
}

fn check<const N: usize, M: Dynamics<N> + CoriolisMatrix<N> + MassMatrixDot<N> + Default>(
    model: &str,
) {
    let gen = M::default();
    let ora = oracle::<N>(model);
    let mut rng = Rng::new(0x1d5 ^ model.len() as u64);
    for _ in 0..STATES {
        let (q, qd, qdd) = rng.state::<N>();
        let m = gen.mass_matrix(&q);
        close_mat("M", &m, &ora.mass_matrix(&q));
        assert_eq!(m, m.transpose(), "{model}: M not symmetric");
        assert!(
            m.cholesky().is_some(),
            "{model}: M not positive definite at {q}"
        );

        let g = ora.gravity(&q);
        close_vec("G", &gen.gravity(&q), &g, g.amax());
        let c = ora.coriolis(&q, &qd);
        close_vec("C qd", &gen.coriolis_vector(&q, &qd), &c, c.amax());
        let tau = ora.inverse_dynamics(&q, &qd, &qdd) + ora.friction(&qd);
        let scale = (m * qdd).amax() + c.amax() + g.amax();
        close_vec("tau", &gen.inverse_dynamics(&q, &qd, &qdd), &tau, scale);
        close_vec("F", &gen.friction(&qd), &ora.friction(&qd), 1.0);

        // Christoffel C reproduces C qd, and Ṁ − 2C is skew.
        let cm = gen.coriolis_matrix(&q, &qd);
        // The fused controller terms are the same numbers as the separate functions.
        let (mut tm, mut tc, mut tg) = (SMatrix::zeros(), SMatrix::zeros(), SVector::zeros());
        gen.joint_space_terms_into(&q, &qd, &mut tm, &mut tc, &mut tg);
        // (Shared subexpressions may associate differently: equal to rounding.)
        close_mat("fused M", &tm, &m);
        close_mat("fused C", &tc, &cm);
        close_vec("fused G", &tg, &gen.gravity(&q), g.amax());
        close_vec("C(q,qd) qd", &(cm * qd), &c, c.amax());
        let md = gen.mass_matrix_dot(&q, &qd);
        let x = rng.svector::<N>(-1.0, 1.0);
        let skew = x.dot(&((md - 2.0 * cm) * x));
        assert!(
            skew.abs() < 1e-9 * (1.0 + md.amax() + cm.amax()),
            "{model}: xᵀ(Ṁ−2C)x = {skew:e}"
        );

        // Ṁ against a central difference of M along qd.
        let h = 1e-6;
        let fd = (gen.mass_matrix(&(q + qd * h)) - gen.mass_matrix(&(q - qd * h))) / (2.0 * h);
        let err = (md - fd).amax();
        assert!(
            err < 1e-6 * (1.0 + md.amax()),
            "{model}: Ṁ vs finite difference {err:e}"
        );

        let ke = gen.kinetic_energy(&q, &qd);
        assert!(
            (ke - ora.kinetic_energy(&q, &qd)).abs() < REL * (1.0 + ke.abs()),
            "{model}: T"
        );
        assert!(
            (ke - 0.5 * qd.dot(&(m * qd))).abs() < REL * (1.0 + ke.abs()),
            "{model}: T ≠ ½ q̇ᵀMq̇"
        );
        let v = gen.potential_energy(&q);
        assert!(
            (v - ora.potential_energy(&q)).abs() < REL * (1.0 + v.abs()),
            "{model}: V"
        );
    }
}

/// Passive motion (τ = 0, friction off), RK4 over 2 s: the total energy stays constant to
/// 1e-6 of the energy scale `max(T) + max|V − V₀|` seen along the run.
fn energy<const N: usize, M: Dynamics<N> + Default>(model: &str) {
    let gen = M::default();
    let accel = |q: &SVector<f64, N>, qd: &SVector<f64, N>| {
        let rhs = -(gen.coriolis_vector(q, qd) + gen.gravity(q));
        gen.mass_matrix(q)
            .cholesky()
            .expect("M positive definite")
            .solve(&rhs)
    };
    let mut rng = Rng::new(42);
    let mut q = rng.svector::<N>(-1.5, 1.5);
    let mut qd = rng.svector::<N>(-1.0, 1.0);
    let e0 = gen.total_energy(&q, &qd);
    let v0 = gen.potential_energy(&q);
    let (dt, steps) = (2.5e-4, 8000);
    let (mut drift, mut scale) = (0.0f64, gen.kinetic_energy(&q, &qd));
    for _ in 0..steps {
        iqv_tests::ode::rk4_step(&mut q, &mut qd, dt, accel);
        drift = drift.max((gen.total_energy(&q, &qd) - e0).abs());
        scale = scale
            .max(gen.kinetic_energy(&q, &qd))
            .max((gen.potential_energy(&q) - v0).abs());
    }
    println!(
        "{model}: energy drift {:.2e} of scale {scale:.3e} J over 2 s",
        drift / scale
    );
    assert!(
        drift <= 1e-6 * scale,
        "{model}: energy drift {drift:e} J of {scale:e} J"
    );
}

macro_rules! models {
    ($($module:ident :: $ty:ident [$n:literal]),* $(,)?) => {
        $(
            mod $module {
                use super::*;
                #[test]
                fn matches_oracle() {
                    check::<$n, iqv_models::$module::$ty>(stringify!($module));
                }
                #[test]
                fn conserves_energy() {
                    energy::<$n, iqv_models::$module::$ty>(stringify!($module));
                }
            }
        )*
        const COVERED: &[&str] = &[$(stringify!($module)),*];
    };
}

iqv_tests::bundled_models!(models);

#[test]
fn every_bundled_model_is_covered() {
    let files = iqv_compiler::regenerate::model_files(&workspace_root()).unwrap();
    let (mut serial, mut mechanisms, mut floating) = (Vec::new(), Vec::new(), Vec::new());
    for p in &files {
        let name = p.file_stem().unwrap().to_string_lossy().into_owned();
        let (model, _) = iqv_compiler::load_model(p).unwrap();
        if model.floating.is_some() {
            floating.push(name);
        } else if model.mechanism.is_some() {
            mechanisms.push(name);
        } else {
            serial.push(name);
        }
    }
    assert_eq!(
        serial, COVERED,
        "add new serial models to `iqv_tests::bundled_models!`"
    );
    // Closed-chain mechanisms have no serial-chain oracle; tests/tests/mechanisms*.rs and
    // spatial_mechanism.rs cover them with their own oracles.
    assert_eq!(
        mechanisms,
        [
            "four_bar",
            "four_bar_joints",
            "quick_return",
            "rssp",
            "slider_crank",
            "toggle"
        ],
        "add new mechanisms to tests/tests/mechanisms*.rs (rssp: spatial_mechanism.rs)"
    );
    // Floating bases have their own oracle (`oracle_floating`), in generated_floating.rs.
    assert_eq!(
        floating,
        ["solo12"],
        "add new floating models to tests/tests/generated_floating.rs"
    );
}
