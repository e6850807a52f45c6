//! The generated forward dynamics of models with mimic joints (fixed and floating), evaluated
//! on the DAG: `M_r v̇ + C_r v + G_r + F_r = τ` with `v̇` from the generated body at random `τ`,
//! every pivot positive, `M_r⁻¹ M_r = I`, and the elimination tree covering `M_r`'s pattern.

use super::forward_mimic::{coordinate_order, elimination_tree};
use super::mimic_tests::CHAIN;
use super::recursion_tests::Rng;
use super::{derive, Options};
use crate::expr::{Graph, Id, Sym};

/// A floating trunk with two legs; the second leg's knee follows the first leg's hip, so `M_r`
/// couples the legs below the base (fill outside the joint tree).
const FLOATING: &str = r#"
name: legs
base: floating
gravity: [0.3, -0.2, -9.81]
links:
  - { name: trunk, joint: base, mass: 4.0, com: [0.02, -0.01, 0.03], inertia: { xx: 0.06, yy: 0.08, zz: 0.07, xy: 0.002 } }
  - { name: a1, joint: h1, mass: 0.9, com: [0.05, 0, -0.1], inertia: { xx: 0.004, yy: 0.005, zz: 0.003 } }
  - { name: a2, joint: k1, mass: 0.5, com: [0, 0.02, -0.1], inertia: { xx: 0.002, yy: 0.003, zz: 0.002, yz: 0.0003 } }
  - { name: b1, joint: h2, mass: 0.8, com: [-0.04, 0, -0.1], inertia: { xx: 0.004, yy: 0.004, zz: 0.003 } }
  - { name: b2, joint: k2, mass: 0.6, com: [0, -0.01, -0.12], inertia: { xx: 0.002, yy: 0.002, zz: 0.001 } }
joints:
  - { name: h1, type: revolute, parent: trunk, origin: { xyz: [0.2, 0.1, 0], rpy: [0.1, 0, 0.2] }, axis: [0, 1, 0] }
  - { name: k1, type: revolute, parent: a1, origin: { xyz: [0, 0, -0.25] }, axis: [0.6, 0.8, 0] }
  - { name: h2, type: revolute, parent: trunk, origin: { xyz: [-0.2, -0.1, 0] }, axis: [1, 0, 0] }
  - { name: k2, type: prismatic, parent: b1, origin: { xyz: [0, 0, -0.25], rpy: [0, 0.3, 0] }, axis: [0, 0, 1], mimic: { joint: h1, multiplier: -0.7, offset: 0.1 } }
friction:
  viscous: [0.1, 0.2, 0.15, 0.05]
  coulomb: [0.02, 0.01, 0.03, 0.02]
"#;

fn flat(rows: &[Vec<Id>]) -> Vec<Id> {
    rows.iter().flatten().copied().collect()
}

/// Worst relative residual of the equation of motion over `states`.
fn check(name: &str, src: &str, states: usize) -> f64 {
    let (model, _) = crate::load_model_str(name, src).unwrap_or_else(|e| panic!("{e}"));
    assert!(model.has_mimic());
    let mut worst: f64 = 0.0;
    {
        let mut g = Graph::new();
        let opts = Options {
            forward_dynamics: true,
            ..Default::default()
        };
        let qs = derive(&model, &mut g, &opts);
        let n = qs.dof;
        let fd = qs.forward_dynamics.as_ref().expect("forward dynamics");
        assert_eq!(fd.qdd.len(), n);
        assert_eq!(fd.pivots.len(), n);
        assert_eq!(fd.costs.len(), 2, "both bias candidates counted");
        // Every structural nonzero of M_r lies between a coordinate and an ancestor.
        let order = coordinate_order(&model);
        let parents = elimination_tree(&g, &qs.mass_matrix, &order);
        let related = |a: usize, b: usize| {
            let up = |mut x: usize, y: usize| loop {
                if x == y {
                    return true;
                }
                match parents[x] {
                    Some(p) => x = p,
                    None => return false,
                }
            };
            up(a, b) || up(b, a)
        };
        for i in 0..n {
            for j in 0..n {
                if !g.is_zero(qs.mass_matrix[i][j]) {
                    assert!(related(i, j), "{name}: M_r[{i}][{j}] outside the tree");
                }
            }
        }
        let nq = if model.floating.is_some() { n + 1 } else { n };
        let defaults = model.defaults();
        let mut rng = Rng::new(0x13_fd ^ n as u64);
        for _ in 0..states {
            let mut q: Vec<f64> = (0..nq).map(|_| 3.0 * rng.next()).collect();
            if model.floating.is_some() {
                let norm = q[3..7].iter().map(|x| x * x).sum::<f64>().sqrt();
                q[3..7].iter_mut().for_each(|x| *x /= norm);
            }
            let v: Vec<f64> = (0..n).map(|_| 2.0 * rng.next()).collect();
            let tau: Vec<f64> = (0..n).map(|_| 10.0 * rng.next()).collect();
            let ev = |ids: &[Id]| -> Vec<f64> {
                g.eval(ids, &|s| match s {
                    Sym::Param(i) => defaults[i as usize],
                    Sym::Q(i) => q[i as usize],
                    Sym::Qd(i) => v[i as usize],
                    Sym::Input(i) => tau[i as usize],
                    other => panic!("unexpected symbol {other:?}"),
                })
            };
            let m = ev(&flat(&qs.mass_matrix));
            let vd = ev(&fd.qdd);
            let bias: Vec<f64> = {
                let c = ev(&qs.coriolis_vector);
                let gr = ev(&qs.gravity);
                let f = ev(&qs.friction);
                (0..n).map(|i| c[i] + gr[i] + f[i]).collect()
            };
            let scale = 1.0 + tau.iter().chain(&bias).fold(0.0f64, |a, x| a.max(x.abs()));
            for i in 0..n {
                let r: f64 = (0..n).map(|j| m[i * n + j] * vd[j]).sum::<f64>() + bias[i] - tau[i];
                let e = r.abs() / scale;
                assert!(e < 1e-10, "{name}: row {i}: residual {e:e}");
                worst = worst.max(e);
            }
            for p in ev(&fd.pivots.iter().map(|p| p.1).collect::<Vec<_>>()) {
                assert!(p > 0.0 && p.is_finite(), "{name}: pivot {p}");
            }
            for p in ev(&fd.inverse_pivots.iter().map(|p| p.1).collect::<Vec<_>>()) {
                assert!(p > 0.0 && p.is_finite(), "{name}: inverse pivot {p}");
            }
            let inv = ev(&flat(&fd.inverse_mass_matrix));
            for i in 0..n {
                for j in 0..n {
                    let x: f64 = (0..n).map(|k| inv[i * n + k] * m[k * n + j]).sum();
                    let want = if i == j { 1.0 } else { 0.0 };
                    assert!((x - want).abs() < 1e-10, "{name}: (M⁻¹M)[{i}][{j}] = {x}");
                }
            }
        }
    }
    worst
}

#[test]
fn reduced_forward_dynamics_solves_the_reduced_equation_of_motion() {
    let models = [
        (
            "gripper.yaml",
            include_str!("../../../tests/models/gripper.yaml"),
        ),
        (
            "tiny_mimic.yaml",
            include_str!("../../tests/fixtures/ok/tiny_mimic.yaml"),
        ),
        ("chain.yaml", CHAIN),
        (
            "floating_gripper.yaml",
            include_str!("../../../tests/models/floating_gripper.yaml"),
        ),
        ("legs.yaml", FLOATING),
    ];
    for (name, src) in models {
        let w = check(name, src, 30);
        println!("{name}: worst relative residual {w:.1e}");
    }
}

/// The elimination tree of a pattern with fill: a star on 0 eliminated from the tips has no
/// fill; an arrow whose tips are coupled (1–3) gains the fill 1–2 or 2–3 through the tree.
#[test]
fn elimination_tree_covers_the_fill() {
    let mut g = Graph::new();
    let z = g.zero();
    let x = g.sym(Sym::Input(0));
    let pattern = |edges: &[(usize, usize)]| {
        let mut m = vec![vec![z; 4]; 4];
        for (i, row) in m.iter_mut().enumerate() {
            row[i] = x;
        }
        for &(i, j) in edges {
            m[i][j] = x;
            m[j][i] = x;
        }
        m
    };
    let star = pattern(&[(0, 1), (0, 2), (0, 3)]);
    let order = [0, 1, 2, 3];
    assert_eq!(
        elimination_tree(&g, &star, &order),
        vec![None, Some(0), Some(0), Some(0)]
    );
    // 3 eliminated first reaches 0 and 1: parent 1, and 1 inherits the fill to 0.
    let coupled = pattern(&[(0, 1), (0, 2), (0, 3), (1, 3)]);
    assert_eq!(
        elimination_tree(&g, &coupled, &order),
        vec![None, Some(0), Some(0), Some(1)]
    );
    // Disconnected: two roots.
    let two = pattern(&[(0, 1), (2, 3)]);
    assert_eq!(
        elimination_tree(&g, &two, &order),
        vec![None, Some(0), None, Some(2)]
    );
}
