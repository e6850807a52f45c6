//! The floating-base oracle on the importer's models against Pinocchio (opt-in, not CI): the
//! vendored `iqv import-urdf --floating` files of `tests/fixtures/floating/` (solo12, go1,
//! anymal) and Pinocchio's free-flyer model of the same URDFs, at the states
//! `tests/pinocchio/floating_oracle.py` writes (`IQV_PIN_IMPORTED`, one directory per robot).
//! Joints are matched by name (Pinocchio orders them its own way), links and named frames with
//! Pinocchio's BODY frames of the same URDF link.

use iqv_tests::oracle_floating::FloatingOracle;
use nalgebra::{Matrix3, SVector, Vector3};

const NV: usize = 18;
const NQ: usize = 19;

/// Largest `|a − b| / max(1, |b|)`.
fn diff(x: &[f64], y: &[f64]) -> f64 {
    assert_eq!(x.len(), y.len());
    (x.iter().zip(y))
        .map(|(a, b)| (a - b).abs() / b.abs().max(1.0))
        .fold(0.0, f64::max)
}

/// One robot: returns the worst differences by quantity and the number of states.
fn compare(dir: &std::path::Path) -> (Vec<(String, f64)>, usize, usize) {
    let yaml = std::fs::read_to_string(dir.join("model.yaml")).expect("model file");
    let model = match iqv_compiler::load_model_str("model.yaml", &yaml) {
        Ok((m, _)) => m.numeric(None),
        Err(e) => panic!("{}: model does not load: {e}", dir.display()),
    };
    let o = FloatingOracle::<NV, NQ>::new(&model).expect("oracle builds");
    let text = std::fs::read_to_string(dir.join("states.txt")).expect("states file");
    let mut blocks = text.split("\n\n").filter(|b| !b.trim().is_empty());
    let header = blocks.next().expect("joint names");
    let pin_joints: Vec<&str> = header.split_whitespace().skip(1).collect();
    // perm[k]: Pinocchio's index of the model's joint k.
    let perm: Vec<usize> = (model.joints.iter())
        .map(|j| {
            (pin_joints.iter().position(|p| *p == j.name))
                .unwrap_or_else(|| panic!("joint {} not in Pinocchio's model", j.name))
        })
        .collect();
    assert_eq!(perm.len(), NV - 6);
    // Velocity index in Pinocchio's order of the model's velocity index i (q: one more).
    let pv = |i: usize| if i < 6 { i } else { 6 + perm[i - 6] };
    let pq = |i: usize| if i < 7 { i } else { 7 + perm[i - 7] };
    // The model's link frames (root first) and named frames by URDF link name.
    let root = "base_1";
    let urdf = |n: &str| {
        if n == root {
            "base".to_string()
        } else {
            n.to_string()
        }
    };
    let root_name = model
        .floating
        .as_ref()
        .expect("a floating base")
        .name
        .clone();
    let link_names: Vec<String> = std::iter::once(root_name)
        .chain(model.joints.iter().map(|j| j.link.name.clone()))
        .map(|n| urdf(&n))
        .collect();
    let frame_names: Vec<String> = model.frames.iter().map(|f| urdf(&f.name)).collect();

    let mut worst: Vec<(String, f64)> = Vec::new();
    let mut note = |what: &str, d: f64| match worst.iter_mut().find(|(w, _)| w == what) {
        Some((_, x)) => *x = x.max(d),
        None => worst.push((what.to_string(), d)),
    };
    let (mut states, mut frames) = (0, 0);
    for block in blocks {
        let row = |key: &str| -> Option<Vec<f64>> {
            let line = block.lines().find(|l| l.split(' ').next() == Some(key))?;
            Some(
                line.split(' ')
                    .skip(1)
                    .map(|x| x.parse().unwrap())
                    .collect(),
            )
        };
        let need = |key: &str| row(key).unwrap_or_else(|| panic!("no `{key}` row"));
        let to_q = |x: &[f64]| SVector::<f64, NQ>::from_fn(|i, _| x[pq(i)]);
        let to_v = |x: &[f64]| SVector::<f64, NV>::from_fn(|i, _| x[pv(i)]);
        let (q, v, a) = (to_q(&need("q")), to_v(&need("v")), to_v(&need("a")));
        let tau = to_v(&need("tau"));
        let ours = o.inverse_dynamics(&q, &v, &a);
        note(
            "base wrench (rnea rows 0..6)",
            diff(&ours.as_slice()[..6], &tau.as_slice()[..6]),
        );
        note(
            "joint torques (rnea)",
            diff(&ours.as_slice()[6..], &tau.as_slice()[6..]),
        );
        let m_pin = need("M");
        let m = o.mass_matrix(&q);
        let m_perm: Vec<f64> = (0..NV * NV)
            .map(|k| m_pin[pv(k / NV) * NV + pv(k % NV)])
            .collect();
        let m_ours: Vec<f64> = (0..NV * NV).map(|k| m[(k / NV, k % NV)]).collect();
        note("M (crba)", diff(&m_ours, &m_perm));
        note(
            "G",
            diff(o.gravity(&q).as_slice(), to_v(&need("g")).as_slice()),
        );
        note("T", diff(&[o.kinetic_energy(&q, &v)], &need("T")));
        note("V", diff(&[o.potential_energy(&q)], &need("V")));
        // Pinocchio's aba has no joint friction (go1's `<dynamics>`): hand the oracle τ + F(v).
        let tau_r = to_v(&need("tau_r")) + o.friction(&v);
        let fd = o
            .forward_dynamics(&q, &v, &tau_r)
            .expect("M positive definite");
        note(
            "FD (aba)",
            diff(fd.as_slice(), to_v(&need("aba")).as_slice()),
        );
        let poses = (o.body_poses(&q).into_iter().zip(&link_names))
            .chain(o.named_frame_poses(&q).into_iter().zip(&frame_names));
        for ((r, p), name) in poses {
            let Some(want) = row(&format!("P_{name}")) else {
                panic!("{name}: no Pinocchio BODY frame of that name")
            };
            let wr = Matrix3::from_row_slice(&want[..9]);
            let wp = Vector3::new(want[9], want[10], want[11]);
            note("frame rotation", diff(r.as_slice(), wr.as_slice()));
            note("frame position", diff(p.as_slice(), wp.as_slice()));
            frames += 1;
        }
        states += 1;
    }
    (worst, states, frames / states.max(1))
}

#[test]
#[ignore = "needs IQV_PIN_IMPORTED from tests/pinocchio/floating_oracle.py (Pinocchio)"]
fn pinocchio_imported() {
    let Ok(dir) = std::env::var("IQV_PIN_IMPORTED") else {
        println!("IQV_PIN_IMPORTED not set: nothing to compare");
        return;
    };
    for robot in ["solo12", "go1", "anymal"] {
        let (worst, states, frames) = compare(&std::path::Path::new(&dir).join(robot));
        println!(
            "oracle vs Pinocchio, imported {robot} (tests/fixtures/floating), {states} states, \
             {frames} frames each (max |Δ| / max(1, |x|)):"
        );
        for (what, x) in &worst {
            println!("  {what:<32} {x:.1e}");
        }
        assert!(states >= 100, "{robot}: {states} states");
        for (what, x) in &worst {
            // FD solves with M (condition up to ~1e5 for light legs): its rounding is that × ε.
            let bound = if what == "FD (aba)" { 1e-9 } else { 1e-12 };
            assert!(*x < bound, "{robot}: {what}: {x:e}");
        }
    }
}
