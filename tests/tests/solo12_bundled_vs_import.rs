//! `models/solo12.yaml` (bundled: numbers inline, tasks, a `generate:` list) and
//! `tests/fixtures/floating/solo12.yaml` (the vendored `iqv import-urdf --floating` output:
//! run-time parameters) are the same robot: through the independent floating-base oracle at
//! random states, `M`, `τ = RNEA(q, v, v̇)` and `G` agree to 1e-12 with the joints matched by
//! name, and the named frames (the feet) sit at the same world poses.

use iqv_compiler::model::NumericModel;
use iqv_tests::oracle_floating::FloatingOracle;
use iqv_tests::rng::Rng;
use nalgebra::{SMatrix, SVector};

const NV: usize = 18;
const NQ: usize = 19;

fn numeric(path: &str) -> NumericModel {
    let file = format!("{}/../{path}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{file}: {e}"));
    match iqv_compiler::load_model_str(path, &text) {
        Ok((model, _)) => model.numeric(None),
        Err(e) => panic!("{path} does not load: {e}"),
    }
}

/// Largest `|a − b| / max(1, |b|)`.
fn rel<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>, b: &SMatrix<f64, R, C>) -> f64 {
    (a - b)
        .iter()
        .zip(b.iter())
        .map(|(d, y)| d.abs() / y.abs().max(1.0))
        .fold(0.0, f64::max)
}

#[test]
fn bundled_solo12_is_the_floating_import() {
    let bundled = numeric("models/solo12.yaml");
    let import = numeric("tests/fixtures/floating/solo12.yaml");
    let ob = FloatingOracle::<NV, NQ>::new(&bundled).expect("oracle of the bundled model");
    let oi = FloatingOracle::<NV, NQ>::new(&import).expect("oracle of the import");
    // perm[k]: the import's index of the bundled model's joint k (velocity 6 + k, q 7 + k).
    let perm: Vec<usize> = (bundled.joints.iter())
        .map(|j| {
            (import.joints.iter().position(|i| i.name == j.name))
                .unwrap_or_else(|| panic!("joint {} is not in the import", j.name))
        })
        .collect();
    let vmap = |k: usize| if k < 6 { k } else { 6 + perm[k - 6] };
    let qmap = |k: usize| if k < 7 { k } else { 7 + perm[k - 7] };
    let to_import_q = |q: &SVector<f64, NQ>| {
        let mut r = SVector::<f64, NQ>::zeros();
        (0..NQ).for_each(|k| r[qmap(k)] = q[k]);
        r
    };
    let to_import_v = |v: &SVector<f64, NV>| {
        let mut r = SVector::<f64, NV>::zeros();
        (0..NV).for_each(|k| r[vmap(k)] = v[k]);
        r
    };
    let from_import_v = |v: &SVector<f64, NV>| SVector::<f64, NV>::from_fn(|k, _| v[vmap(k)]);
    let from_import_m =
        |m: &SMatrix<f64, NV, NV>| SMatrix::<f64, NV, NV>::from_fn(|i, j| m[(vmap(i), vmap(j))]);
    // Frames matched by name; both files name the four feet.
    let frame_map: Vec<(usize, usize)> = (bundled.frames.iter().enumerate())
        .map(|(b, f)| {
            let i = (import.frames.iter().position(|g| g.name == f.name))
                .unwrap_or_else(|| panic!("frame {} is not in the import", f.name));
            (b, i)
        })
        .collect();
    assert_eq!(frame_map.len(), 4, "the four feet");

    let mut rng = Rng::new(13);
    let (mut worst_m, mut worst_tau, mut worst_g, mut worst_frame) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for _ in 0..200 {
        let mut q: SVector<f64, NQ> = rng.svector(-1.5, 1.5);
        let n = q.fixed_rows::<4>(3).norm();
        for i in 3..7 {
            q[i] /= n;
        }
        let v: SVector<f64, NV> = rng.svector(-2.0, 2.0);
        let vd: SVector<f64, NV> = rng.svector(-3.0, 3.0);
        let (qi, vi, vdi) = (to_import_q(&q), to_import_v(&v), to_import_v(&vd));
        worst_m = worst_m.max(rel(
            &from_import_m(&oi.mass_matrix(&qi)),
            &ob.mass_matrix(&q),
        ));
        let tau_i = from_import_v(&oi.inverse_dynamics(&qi, &vi, &vdi));
        worst_tau = worst_tau.max(rel(&tau_i, &ob.inverse_dynamics(&q, &v, &vd)));
        worst_g = worst_g.max(rel(&from_import_v(&oi.gravity(&qi)), &ob.gravity(&q)));
        let (fb, fi) = (ob.named_frame_poses(&q), oi.named_frame_poses(&qi));
        for &(b, i) in &frame_map {
            worst_frame = worst_frame
                .max((fb[b].0 - fi[i].0).amax())
                .max((fb[b].1 - fi[i].1).amax());
        }
    }
    println!(
        "bundled vs import, 200 states: M {worst_m:.1e}, tau {worst_tau:.1e}, G {worst_g:.1e}, \
         foot poses {worst_frame:.1e}"
    );
    assert!(worst_m < 1e-12, "M differs by {worst_m:e}");
    assert!(worst_tau < 1e-12, "tau differs by {worst_tau:e}");
    assert!(worst_g < 1e-12, "G differs by {worst_g:e}");
    assert!(worst_frame < 1e-12, "foot poses differ by {worst_frame:e}");
}
