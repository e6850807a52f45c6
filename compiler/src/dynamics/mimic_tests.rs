//! Both forms of the reduced Coriolis matrix on models with mimic joints: the Christoffel
//! symbols of `M_r` in the coordinates, and the recursion over the joint-level tree reduced as
//! `AᵀCA`; with the emitted `C`, `Ṁ` and `C q̇` of `derive`. Evaluated numerically on the DAG.

use super::bodies::{bodies, Inputs};
use super::mimic::Reduction;
use super::partials::q_sym;
use super::recursion_tests::{close, Rng};
use super::{christoffel, coriolis, derive, grouping, Options};
use crate::expr::{Differentiator, Graph, Id, Sym};

/// A serial chain whose first joint follows the last one (a master below its mimic), and a
/// prismatic mimic with a parameter multiplier and offset; DH placements.
pub(super) const CHAIN: &str = r#"
name: chain
parameters: { k: 0.7, b: 0.05 }
joints:
  - { name: q1, type: revolute, dh: { a: 0.3, alpha: 0.4 }, mimic: { joint: q4, multiplier: -2, offset: 0.3 } }
  - { name: q2, type: revolute, dh: { a: 0.5, alpha: -1.1, d: 0.1 } }
  - { name: q3, type: prismatic, mdh: { a: 0.2, alpha: 0.9, theta: 0.3 }, mimic: { joint: q2, multiplier: k, offset: b } }
  - { name: q4, type: revolute, dh: { a: 0.4, alpha: 0.7 } }
links:
  - { name: l1, joint: q1, mass: 1.5, com: [0.1, 0.02, 0], inertia: { xx: 0.02, yy: 0.03, zz: 0.04, xy: 0.001 } }
  - { name: l2, joint: q2, mass: 1.1, com: [-0.2, 0, 0.03], inertia: { xx: 0.01, yy: 0.02, zz: 0.02 } }
  - { name: l3, joint: q3, mass: 0.8, com: [0, 0.05, 0.1], inertia: { xx: 0.01, yy: 0.01, zz: 0.015, yz: 0.002 } }
  - { name: l4, joint: q4, mass: 0.6, com: [0.05, 0, 0], inertia: { xx: 0.004, yy: 0.006, zz: 0.007 } }
"#;

fn check(name: &str, src: &str) {
    let (model, _) = crate::load_model_str(name, src).unwrap_or_else(|e| panic!("{e}"));
    assert!(model.has_mimic());
    let mut g = Graph::new();
    let qs = derive(&model, &mut g, &Options::default());
    let n = qs.dof;
    assert_eq!(n, model.coordinate_joints().len());
    let sym = |g: &mut Graph, f: fn(u32) -> Sym| -> Vec<Id> {
        (0..n).map(|i| g.sym(f(i as u32))).collect()
    };
    let inp = Inputs {
        params: (0..model.params.len())
            .map(|i| g.sym(Sym::Param(i as u32)))
            .collect(),
        q: sym(&mut g, Sym::Q),
        qd: sym(&mut g, Sym::Qd),
        qdd: sym(&mut g, Sym::Qdd),
    };
    // Christoffel symbols of M_r in the coordinates.
    let mut dm = Differentiator::new();
    let dmdq: Vec<Vec<Vec<Id>>> = (0..n)
        .map(|k| {
            (0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| dm.diff(&mut g, qs.mass_matrix[i][j], q_sym(k)))
                        .collect()
                })
                .collect()
        })
        .collect();
    let want = christoffel::christoffel_sums(&mut g, &dmdq, &inp.qd);
    let mdot = christoffel::partial_sums(&mut g, &dmdq, &inp.qd);
    // The recursion on the joint-level tree, reduced.
    let red = Reduction::new(&model, &mut g, &inp.params).expect("mimic joints");
    let jinp = red.joint_inputs(&mut g, &model, &inp);
    let (bs, _) = bodies(&model, &mut g, &jinp);
    let (bs, _) = grouping::group(&mut g, bs, &model.order, true);
    let rec = coriolis::coriolis(&mut g, &bs, &model.order, &jinp.qd);
    let rec = red.matrix(&mut g, &rec, false);
    let defaults = model.defaults();
    let mut rng = Rng::new(0x13_05 ^ n as u64);
    for _ in 0..20 {
        let q: Vec<f64> = (0..n).map(|_| 3.0 * rng.next()).collect();
        let v: Vec<f64> = (0..n).map(|_| 2.0 * rng.next()).collect();
        let at = |ids: &[Vec<Id>]| -> Vec<f64> {
            let flat: Vec<Id> = ids.iter().flatten().copied().collect();
            g.eval(&flat, &|s| match s {
                Sym::Param(i) => defaults[i as usize],
                Sym::Q(i) => q[i as usize],
                Sym::Qd(i) => v[i as usize],
                _ => 0.0,
            })
        };
        let w = at(&want);
        close(
            &at(&rec),
            &w,
            "AᵀCA (recursion) vs the Christoffel C of M_r",
        );
        close(
            &at(&qs.coriolis_matrix),
            &w,
            "emitted C vs the Christoffel C of M_r",
        );
        let md = at(&mdot);
        close(
            &at(&qs.mass_matrix_dot),
            &md,
            "emitted Ṁ vs Σ ∂M_r/∂q_k q̇_k",
        );
        let c = at(&rec);
        let sym: Vec<f64> = (0..n * n).map(|k| c[k] + c[(k % n) * n + k / n]).collect();
        close(&sym, &md, "C_r + C_rᵀ vs Ṁ_r");
        // C q̇ by Newton–Euler (reduced) is C_r q̇.
        let cqd: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| w[i * n + j] * v[j]).sum())
            .collect();
        close(
            &at(std::slice::from_ref(&qs.coriolis_vector)),
            &cqd,
            "Aᵀ(C q̇) vs C_r q̇",
        );
    }
}

#[test]
fn reduced_coriolis_forms_agree() {
    check(
        "gripper.yaml",
        include_str!("../../../tests/models/gripper.yaml"),
    );
    check(
        "tiny_mimic.yaml",
        include_str!("../../tests/fixtures/ok/tiny_mimic.yaml"),
    );
    check("chain.yaml", CHAIN);
}
