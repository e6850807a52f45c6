//! Both forward-dynamics algorithms, each forced (`dynamics::Options::forward_algorithm`), against
//! the independent oracle: the symbolic `q̈` of `LᵀDL` and of the articulated-body algorithm,
//! evaluated on the DAG at the default parameters, satisfies `M q̈ + C q̇ + G + F = τ` with the
//! oracle's `M`, `C q̇`, `G`, `F` at 100 random states per tree model (the bundled ones and the
//! fixed-base quadruped of `tests/models/`), relative 1e-10. The emitted body of the algorithm
//! each model chooses is checked by `forward_dynamics.rs`.

use iqv_compiler::dynamics::forward::Algorithm;
use iqv_compiler::dynamics::{derive, Options};
use iqv_compiler::expr::{Graph, Sym};
use iqv_runtime::nalgebra::SVector;
use iqv_tests::oracle::Oracle;
use iqv_tests::rng::Rng;
use iqv_tests::workspace_root;
use std::path::Path;

const STATES: usize = 100;
const REL: f64 = 1e-10;

fn check<const N: usize>(path: &Path) {
    let (model, _) = iqv_compiler::load_model(path).unwrap_or_else(|e| panic!("{e}"));
    let ora = Oracle::<N>::new(&model.numeric(None)).unwrap();
    let params: Vec<f64> = model.params.iter().map(|p| p.default).collect();
    let name = path.display();
    for alg in [Algorithm::Ltdl, Algorithm::Aba] {
        let mut g = Graph::new();
        let opts = Options {
            forward_dynamics: true,
            forward_algorithm: Some(alg),
            skip_christoffel: true,
            ..Default::default()
        };
        let fd = derive(&model, &mut g, &opts)
            .forward_dynamics
            .unwrap_or_else(|| panic!("{name}: no forward dynamics"));
        assert_eq!(fd.algorithm, alg);
        assert_eq!(fd.pivots.len(), N);
        let mut rng = Rng::new(0xfdc ^ N as u64);
        for _ in 0..STATES {
            let (q, qd, _) = rng.state::<N>();
            let tau: SVector<f64, N> = rng.svector(-20.0, 20.0);
            let env = |s: Sym| match s {
                Sym::Param(i) => params[i as usize],
                Sym::Q(i) => q[i as usize],
                Sym::Qd(i) => qd[i as usize],
                Sym::Input(i) => tau[i as usize],
                other => panic!("{name}: unexpected symbol {other:?}"),
            };
            let qdd = SVector::<f64, N>::from_vec(g.eval(&fd.qdd, &env));
            let m = ora.mass_matrix(&q);
            let (c, gr, f) = (ora.coriolis(&q, &qd), ora.gravity(&q), ora.friction(&qd));
            let residual = m * qdd + c + gr + f - tau;
            let scale = (m * qdd).amax() + c.amax() + gr.amax() + f.amax() + tau.amax();
            assert!(
                residual.amax() <= REL * scale,
                "{name} {alg:?}: M q̈ + C q̇ + G + F − τ = {residual} (scale {scale:e}) at q = {q}"
            );
            let pivots: Vec<_> = fd.pivots.iter().map(|p| p.1).collect();
            assert!(
                g.eval(&pivots, &env).iter().all(|&d| d > 0.0),
                "{name} {alg:?}: a pivot is not positive at q = {q}"
            );
        }
    }
}

macro_rules! models {
    ($($module:ident :: $ty:ident [$n:literal]),* $(,)?) => {
        $(
            #[test]
            fn $module() {
                let path = workspace_root().join("models").join(concat!(stringify!($module), ".yaml"));
                check::<$n>(&path);
            }
        )*
    };
}

iqv_tests::bundled_models!(models);

#[test]
fn quadruped12_tree() {
    check::<12>(&workspace_root().join("tests/models/quadruped12.yaml"));
}
