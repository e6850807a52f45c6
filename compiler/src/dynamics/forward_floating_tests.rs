//! Floating-base forward dynamics (`forward::forward_dynamics_floating`, `LᵀDL` and ABA with the
//! root's 6×6 articulated inertia) on random floating trees with physical inertias, evaluated
//! on the DAG: `M v̇ + C v + G = τ` (CRBA `M`,
//! Newton–Euler `C v`, composite `G`), positive pivots, `M⁻¹ M = 1`, and no fill-in below the
//! root (a leg's `L` row reaches only its own chain and the six base coordinates).

use super::bodies::Inputs;
use super::forward::{floating_tree, forward_dynamics_floating, Algorithm, FloatingTerms};
use super::recursion_tests::{random_tree, Rng};
use super::root_tests::random_root;
use super::{crba, newton_euler};
use crate::expr::{Graph, Id, Sym};

/// Physical inertial parameters of `k` bodies (`m > 0`, `I_c` positive definite), as
/// `[m, m c, Ī (xx, yy, zz, xy, xz, yz)]` about the body origin.
fn physical(rng: &mut Rng, k: usize) -> Vec<f64> {
    let mut params = Vec::with_capacity(10 * k);
    for _ in 0..k {
        let m = 1.5 + rng.next();
        let c = [0.5 * rng.next(), 0.5 * rng.next(), 0.5 * rng.next()];
        let a: Vec<f64> = (0..9).map(|_| 0.5 * rng.next()).collect();
        let ic = |i: usize, j: usize| {
            (0..3).map(|l| a[3 * i + l] * a[3 * j + l]).sum::<f64>()
                + if i == j { 0.05 } else { 0.0 }
        };
        let cc: f64 = c.iter().map(|x| x * x).sum();
        let ib = |i: usize, j: usize| ic(i, j) + m * (if i == j { cc } else { 0.0 } - c[i] * c[j]);
        params.extend([m, m * c[0], m * c[1], m * c[2]]);
        params.extend([ib(0, 0), ib(1, 1), ib(2, 2), ib(0, 1), ib(0, 2), ib(1, 2)]);
    }
    params
}

/// Parameters, `Qd` (joints `0..n`, root `n..n+6`) and `τ` in `v` order (root first).
struct Env {
    params: Vec<f64>,
    qd: Vec<f64>,
    tau: Vec<f64>,
}

fn eval(g: &Graph, ids: &[Id], e: &Env) -> Vec<f64> {
    g.eval(ids, &|s| match s {
        Sym::Param(i) => e.params[i as usize],
        Sym::Qd(i) => e.qd[i as usize],
        Sym::Input(i) => e.tau[i as usize],
        _ => unreachable!("no q or q̈ in a fixed-state tree"),
    })
}

#[test]
fn floating_forward_dynamics_solves_the_equations_of_motion_on_random_trees() {
    let mut rng = Rng::new(0xffd_0001);
    let mut trees = 0;
    for n in 1..=7 {
        for _ in 0..6 {
            let mut g = Graph::new();
            let (bs, order) = random_tree(&mut g, &mut rng, n);
            let root = random_root(&mut g, &mut rng, n);
            let moving = root.without(&mut g, false);
            let inp = Inputs {
                params: Vec::new(),
                q: Vec::new(),
                qd: (0..n).map(|i| g.sym(Sym::Qd(i as u32))).collect(),
                qdd: Vec::new(),
            };
            let zeros = vec![g.zero(); n];
            let grav = [rng.next(), rng.next(), -9.81].map(|x| g.num(x));
            let m = crba::crba_root(&mut g, &bs, &order, Some(&root));
            let cv = newton_euler::newton_euler_root(
                &mut g,
                &bs,
                &order,
                &inp.qd,
                &zeros,
                None,
                Some(&moving),
            );
            let gt = newton_euler::gravity_torques_root(&mut g, &bs, &order, grav, Some(&root));
            let friction = vec![g.zero(); n + 6];
            let terms = FloatingTerms {
                bs: &bs,
                order: &order,
                inp: &inp,
                gravity: grav,
                moving: &moving,
                mass_matrix: &m,
                coriolis_vector: &cv,
                gravity_torque: &gt,
                friction: &friction,
            };
            for only in [Algorithm::Ltdl, Algorithm::Aba] {
                let fd = forward_dynamics_floating(&mut g, &terms, Some(only));
                assert_eq!(fd.algorithm, only);
                assert_eq!(fd.qdd.len(), n + 6);
                assert_eq!(fd.pivots.len(), n + 6);
                // The six base coordinates are eliminated last.
                let last: Vec<usize> = fd.pivots[n..].iter().map(|p| p.0).collect();
                assert_eq!(last, [5, 4, 3, 2, 1, 0]);
                let flat: Vec<Id> = m.iter().flatten().copied().collect();
                let inv: Vec<Id> = fd.inverse_mass_matrix.iter().flatten().copied().collect();
                let nv = n + 6;
                for _ in 0..3 {
                    let e = Env {
                        params: physical(&mut rng, n + 1),
                        qd: (0..nv).map(|_| 2.0 * rng.next()).collect(),
                        tau: (0..nv).map(|_| 5.0 * rng.next()).collect(),
                    };
                    let x = eval(&g, &fd.qdd, &e);
                    let b: Vec<f64> = eval(&g, &cv, &e)
                        .iter()
                        .zip(eval(&g, &gt, &e))
                        .map(|(c, g)| c + g)
                        .collect();
                    let mv = eval(&g, &flat, &e);
                    for i in 0..nv {
                        let mq: f64 = (0..nv).map(|j| mv[i * nv + j] * x[j]).sum();
                        let r = mq + b[i] - e.tau[i];
                        let scale = 1.0 + e.tau[i].abs() + b[i].abs() + mq.abs();
                        assert!(r.abs() <= 1e-10 * scale, "n {n}, row {i}: residual {r}");
                    }
                    let pv = eval(&g, &fd.pivots.iter().map(|p| p.1).collect::<Vec<_>>(), &e);
                    assert!(pv.iter().all(|d| *d > 0.0), "n {n}: pivots {pv:?}");
                    let iv = eval(&g, &inv, &e);
                    for i in 0..nv {
                        for j in 0..nv {
                            let s: f64 = (0..nv).map(|k| iv[i * nv + k] * mv[k * nv + j]).sum();
                            let want = if i == j { 1.0 } else { 0.0 };
                            assert!((s - want).abs() <= 1e-9, "n {n}: (M⁻¹M)[{i}][{j}] = {s}");
                        }
                    }
                }
            }
            trees += 1;
        }
    }
    assert_eq!(trees, 42);
}

#[test]
fn the_floating_tree_hangs_every_leg_on_the_dense_base_block() {
    let mut rng = Rng::new(0xffd_0002);
    let mut g = Graph::new();
    let (bs, order) = random_tree(&mut g, &mut rng, 6);
    let (parents, forder) = floating_tree(&bs, &order);
    assert_eq!(
        &parents[..6],
        &[None, Some(0), Some(1), Some(2), Some(3), Some(4)]
    );
    for (j, b) in bs.iter().enumerate() {
        assert_eq!(parents[6 + j], Some(b.parent.map_or(5, |p| p + 6)));
    }
    // Every coordinate after its parent.
    for (pos, &k) in forder.iter().enumerate() {
        if let Some(p) = parents[k] {
            assert!(forder[..pos].contains(&p), "{k} before its parent {p}");
        }
    }
    assert_eq!(forder.len(), 12);
}

#[test]
fn a_massless_floating_robot_has_a_zero_pivot_not_a_nan() {
    let mut rng = Rng::new(0xffd_0003);
    let n = 3;
    let mut g = Graph::new();
    let (bs, order) = random_tree(&mut g, &mut rng, n);
    let root = random_root(&mut g, &mut rng, n);
    let moving = root.without(&mut g, false);
    let inp = Inputs {
        params: Vec::new(),
        q: Vec::new(),
        qd: (0..n).map(|i| g.sym(Sym::Qd(i as u32))).collect(),
        qdd: Vec::new(),
    };
    let zeros = vec![g.zero(); n];
    let grav = [0.0, 0.0, -9.81].map(|x| g.num(x));
    let m = crba::crba_root(&mut g, &bs, &order, Some(&root));
    let cv =
        newton_euler::newton_euler_root(&mut g, &bs, &order, &inp.qd, &zeros, None, Some(&moving));
    let gt = newton_euler::gravity_torques_root(&mut g, &bs, &order, grav, Some(&root));
    let friction = vec![g.zero(); n + 6];
    let terms = FloatingTerms {
        bs: &bs,
        order: &order,
        inp: &inp,
        gravity: grav,
        moving: &moving,
        mass_matrix: &m,
        coriolis_vector: &cv,
        gravity_torque: &gt,
        friction: &friction,
    };
    let e = Env {
        params: vec![0.0; 10 * (n + 1)],
        qd: vec![0.5; n + 6],
        tau: vec![1.0; n + 6],
    };
    // The first pivot eliminated (a tip) is exactly zero, by either algorithm: the emitted test
    // returns `Err` before its reciprocal is taken.
    for only in [Algorithm::Ltdl, Algorithm::Aba] {
        let fd = forward_dynamics_floating(&mut g, &terms, Some(only));
        let d = eval(&g, &[fd.pivots[0].1], &e)[0];
        assert_eq!(d, 0.0, "{only:?}");
    }
}
