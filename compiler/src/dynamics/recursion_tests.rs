//! The recursions against each other on random trees, evaluated numerically on the DAG.
//!
//! Bodies are drawn at random (one state of a random tree: parents, rotations, offsets, joint
//! kinds and arbitrary unit axes), with inertial parameters as free symbols that the tests set to
//! random values — including `m = 0` with `h ≠ 0` and inertias that no rigid body has, as the
//! grouped base parameters give. The spatial RNEA (`rnea`) is the reference.

use super::algebra::{self, V3};
use super::bodies::Body;
use super::spatial::inertia_mul;
use super::{bodies, christoffel, crba, energy, newton_euler, rnea};
use crate::expr::{Differentiator, Graph, Id, Sym};

pub(super) struct Rng(u64);

impl Rng {
    pub(super) fn new(seed: u64) -> Rng {
        Rng(seed | 1)
    }
    /// Uniform in `[-1, 1)`.
    pub(super) fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    fn unit(&mut self) -> [f64; 3] {
        loop {
            let v = [self.next(), self.next(), self.next()];
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if n > 0.1 {
                return v.map(|x| x / n);
            }
        }
    }
}

/// A random tree of `n` bodies at one state; inertial parameters are `Sym::Param` symbols
/// (10 per body: m, h, Ī), joint rates and accelerations `Sym::Qd`/`Sym::Qdd`.
pub(super) fn random_tree(g: &mut Graph, rng: &mut Rng, n: usize) -> (Vec<Body>, Vec<usize>) {
    let mut bs = Vec::with_capacity(n);
    for i in 0..n {
        let parent = if i == 0 || rng.next() < -0.6 {
            None
        } else {
            Some(((rng.next() + 1.0) * 0.5 * i as f64) as usize % i)
        };
        // A coordinate axis half of the time, so the folds of the sparse case are exercised.
        let u = if rng.next() < 0.0 {
            let k = ((rng.next() + 1.0) * 1.5) as usize % 3;
            let mut e = [0.0; 3];
            e[k] = 1.0;
            e
        } else {
            rng.unit()
        };
        let u: V3 = u.map(|x| g.num(x));
        let axis = rng.unit().map(|x| g.num(x));
        let angle = g.num(3.0 * rng.next());
        let rot = algebra::rot_unit(g, axis, angle);
        let r: V3 = [rng.next(), rng.next(), rng.next()].map(|x| g.num(x));
        // Half of the bodies keep `E = E_q·E_fixed` factored (as revolute joints do), with a
        // second random rotation as the joint's part; the reference RNEA reads `e` whole.
        let (e, e_motion) = if rng.next() < 0.0 {
            let axis2 = rng.unit().map(|x| g.num(x));
            let angle2 = g.num(3.0 * rng.next());
            let m = algebra::rot_unit(g, axis2, angle2);
            (algebra::mul_m(g, &m, &rot), Some(m))
        } else {
            (rot, None)
        };
        let p = |g: &mut Graph, k: usize| g.sym(Sym::Param((10 * i + k) as u32));
        let mass = p(g, 0);
        let h = [p(g, 1), p(g, 2), p(g, 3)];
        let ibar = [p(g, 4), p(g, 5), p(g, 6), p(g, 7), p(g, 8), p(g, 9)];
        bs.push(Body {
            parent,
            revolute: rng.next() < 0.4,
            u,
            e,
            r,
            e_fixed: rot,
            r_fixed: r,
            e_motion,
            mass,
            h,
            ibar,
        });
    }
    (bs, (0..n).collect())
}

/// Random values for every symbol; every third body massless (but with a first moment).
pub(super) fn random_env(rng: &mut Rng, n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut params: Vec<f64> = (0..10 * n).map(|_| 2.0 * rng.next()).collect();
    for i in (0..n).step_by(3) {
        params[10 * i] = 0.0;
    }
    let qd = (0..n).map(|_| 2.0 * rng.next()).collect();
    let qdd = (0..n).map(|_| 2.0 * rng.next()).collect();
    (params, qd, qdd)
}

pub(super) fn close(a: &[f64], b: &[f64], what: &str) {
    assert_eq!(a.len(), b.len());
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= 1e-10 * (1.0 + x.abs().max(y.abs())),
            "{what}[{i}]: {x} vs {y}"
        );
    }
}

fn inputs(g: &mut Graph, n: usize) -> (Vec<Id>, Vec<Id>) {
    let qd = (0..n).map(|i| g.sym(Sym::Qd(i as u32))).collect();
    let qdd = (0..n).map(|i| g.sym(Sym::Qdd(i as u32))).collect();
    (qd, qdd)
}

fn eval(g: &Graph, ids: &[Id], env: &(Vec<f64>, Vec<f64>, Vec<f64>)) -> Vec<f64> {
    g.eval(ids, &|s| match s {
        Sym::Param(i) => env.0[i as usize],
        Sym::Qd(i) => env.1[i as usize],
        Sym::Qdd(i) => env.2[i as usize],
        _ => unreachable!("no q in a fixed-state tree"),
    })
}

#[test]
fn customised_newton_euler_equals_spatial_rnea_on_random_trees() {
    let mut rng = Rng::new(0x5eed_0001);
    for n in 1..=7 {
        for _ in 0..8 {
            let mut g = Graph::new();
            let (bs, order) = random_tree(&mut g, &mut rng, n);
            let (qd, qdd) = inputs(&mut g, n);
            let zeros = vec![g.zero(); n];
            let grav: V3 = [rng.next(), rng.next(), -9.81].map(|x| g.num(x));
            let cases = [
                (&qd, &qdd, Some(grav), "tau"),
                (&qd, &zeros, None, "C qd"),
                (&zeros, &zeros, Some(grav), "G"),
            ];
            for (v, a, gr, what) in cases {
                let want = rnea::rnea(&mut g, &bs, &order, v, a, gr).0;
                let got = newton_euler::newton_euler(&mut g, &bs, &order, v, a, gr);
                let env = random_env(&mut rng, n);
                close(&eval(&g, &got, &env), &eval(&g, &want, &env), what);
            }
            let want = rnea::rnea(&mut g, &bs, &order, &zeros, &zeros, Some(grav)).0;
            let got = newton_euler::gravity_torques(&mut g, &bs, &order, grav);
            let env = random_env(&mut rng, n);
            close(&eval(&g, &got, &env), &eval(&g, &want, &env), "G composite");
            // T = ½ Σ vᵀ I v from the spatial velocities
            let (_, vel) = rnea::rnea(&mut g, &bs, &order, &qd, &zeros, None);
            let mut terms = Vec::new();
            for (b, &v) in bs.iter().zip(&vel) {
                let iv = inertia_mul(&mut g, b.mass, b.h, &b.ibar, v);
                terms.push((algebra::dot(&mut g, &v.0, &iv.0), 0.5));
                terms.push((algebra::dot(&mut g, &v.1, &iv.1), 0.5));
            }
            let want = g.sum_terms(0.0, terms);
            let got = energy::kinetic(&mut g, &bs, &order, &qd);
            let env = random_env(&mut rng, n);
            close(&eval(&g, &[got], &env), &eval(&g, &[want], &env), "T");
        }
    }
}

#[test]
fn random_trees_are_trees_with_both_joint_kinds() {
    // The generator itself: otherwise the test above could pass on chains of one joint kind.
    let mut rng = Rng::new(0x5eed_0001);
    let (mut branches, mut prismatic, mut revolute, mut factored) = (0, 0, 0, 0);
    for _ in 0..20 {
        let mut g = Graph::new();
        let (bs, _) = random_tree(&mut g, &mut rng, 6);
        for (i, b) in bs.iter().enumerate() {
            if i > 0 && b.parent != Some(i - 1) {
                branches += 1;
            }
            factored += usize::from(b.e_motion.is_some());
            if b.revolute {
                revolute += 1;
            } else {
                prismatic += 1;
            }
        }
    }
    assert!(branches > 10 && prismatic > 10 && revolute > 10 && factored > 10);
}

/// A tree with prismatic and revolute joints, arbitrary axes and a branch.
const TREE: &str = r#"
name: tree4
gravity: [0.3, -0.2, -9.81]
parameters: { l1: 0.4, l2: 0.7, m1: 3.0, m2: 2.0, m3: 1.2, m4: 0.7, a: 0.3 }
joints:
  - { name: q1, type: revolute, dh: { d: l1, alpha: pi/2, theta: 0.1 } }
  - { name: q2, type: revolute, mdh: { a: l2, alpha: -pi/3 } }
  - { name: q3, type: prismatic, origin: { xyz: [0.1, 0.2, 0.05], rpy: [0.3, -0.4, 0.5] }, axis: [0.6, 0, 0.8], offset: 0.2 }
  - { name: q4, type: revolute, parent: link2, origin: { xyz: [0, a, 0], rpy: [1.0, 0, 0] }, axis: [0, 0.6, 0.8] }
  - { name: q5, type: revolute, parent: link4, origin: { xyz: [0.2, 0, 0.1], rpy: [0, 0.7, 0] }, axis: [1, 0, 0] }
links:
  - { name: link1, joint: q1, mass: m1, com: [0.01, -0.1, 0.02], inertia: { xx: 0.05, yy: 0.04, zz: 0.03, xy: 0.001, xz: -0.002, yz: 0.003 } }
  - { name: link2, joint: q2, mass: m2, com: [0.2, 0.01, -0.03], inertia: { xx: 0.02, yy: 0.06, zz: 0.05, xz: 0.004 } }
  - { name: link3, joint: q3, mass: m3, com: [0.0, 0.05, 0.1], inertia: { xx: 0.01, yy: 0.012, zz: 0.009 } }
  - { name: link4, joint: q4, mass: m4, com: [0.05, 0.0, 0.02], inertia: { xx: 0.003, yy: 0.004, zz: 0.005, xy: 0.0005 } }
  - { name: link5, joint: q5, mass: 0.4, com: [0.0, 0.1, 0.0], inertia: { xx: 0.002, yy: 0.001, zz: 0.002 } }
"#;

#[test]
fn skew_form_and_rates_equal_the_christoffel_sums() {
    let (model, _) = crate::load_model_str("t.yaml", TREE).expect("valid model");
    let n = model.dof();
    let mut g = Graph::new();
    let inp = bodies::Inputs {
        params: model.defaults().iter().map(|&p| g.num(p)).collect(),
        q: (0..n).map(|i| g.sym(Sym::Q(i as u32))).collect(),
        qd: (0..n).map(|i| g.sym(Sym::Qd(i as u32))).collect(),
        qdd: vec![],
    };
    let (bs, _) = bodies::bodies(&model, &mut g, &inp);
    let m = crba::crba(&mut g, &bs, &model.order);
    let mut dm = Differentiator::new();
    let dmdq: Vec<Vec<Vec<Id>>> = (0..n)
        .map(|k| {
            (0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| dm.diff(&mut g, m[i][j], Sym::Q(k as u32)))
                        .collect()
                })
                .collect()
        })
        .collect();
    let skew = christoffel::skew_form(&mut g, &dmdq, &inp.qd);
    let sums = christoffel::christoffel_sums(&mut g, &dmdq, &inp.qd);
    let mdot = christoffel::partial_sums(&mut g, &dmdq, &inp.qd);
    let mut rates = super::rates::Rates::new(&inp.qd);
    let rated: Vec<Vec<Id>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| rates.rate(&mut g, &mut dm, m[i][j]))
                .collect()
        })
        .collect();
    let mut rng = Rng::new(0x5eed_0002);
    for _ in 0..20 {
        let q: Vec<f64> = (0..n).map(|_| 3.0 * rng.next()).collect();
        let qd: Vec<f64> = (0..n).map(|_| 2.0 * rng.next()).collect();
        let at = |ids: &[Vec<Id>]| -> Vec<f64> {
            let flat: Vec<Id> = ids.iter().flatten().copied().collect();
            g.eval(&flat, &|s| match s {
                Sym::Q(i) => q[i as usize],
                Sym::Qd(i) => qd[i as usize],
                _ => unreachable!(),
            })
        };
        let (cs, cc, md, mr) = (at(&skew), at(&sums), at(&mdot), at(&rated));
        close(&cs, &cc, "skew C vs Christoffel C");
        close(&mr, &md, "rate pass vs partial sums");
        for i in 0..n {
            for j in 0..n {
                let a = md[i * n + j] - 2.0 * cs[i * n + j];
                let b = md[j * n + i] - 2.0 * cs[j * n + i];
                assert!((a + b).abs() < 1e-12, "Mdot - 2C not skew at ({i},{j})");
            }
        }
    }
}

#[test]
fn composite_rigid_body_mass_matrix_equals_rnea_columns_on_random_trees() {
    // Column j of M is the RNEA's joint force at q̇ = 0, q̈ = e_j, without gravity.
    let mut rng = Rng::new(0x5eed_0003);
    for n in 1..=7 {
        for _ in 0..6 {
            let mut g = Graph::new();
            let (bs, order) = random_tree(&mut g, &mut rng, n);
            let m = crba::crba(&mut g, &bs, &order);
            let zeros = vec![g.zero(); n];
            let env = random_env(&mut rng, n);
            for j in 0..n {
                let mut unit = zeros.clone();
                unit[j] = g.one();
                let want = rnea::rnea(&mut g, &bs, &order, &zeros, &unit, None).0;
                let got: Vec<Id> = (0..n).map(|i| m[i][j]).collect();
                close(&eval(&g, &got, &env), &eval(&g, &want, &env), "M column");
            }
        }
    }
}
