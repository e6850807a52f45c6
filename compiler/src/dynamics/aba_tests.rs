//! The articulated-body algorithm against `M q̈ + C q̇ + G = τ` (CRBA `M`, Newton–Euler bias) and
//! the `LᵀDL` solve on random trees with physical inertias, evaluated on the DAG.

use super::super::forward::ltdl_solve;
use super::super::recursion_tests::{random_tree, Rng};
use super::super::{crba, newton_euler};
use super::aba;
use crate::expr::{Graph, Id, Sym};

/// Physical inertial parameters for every body (`m > 0`, `I_c` positive definite), joint rates
/// and torques.
fn physical_env(rng: &mut Rng, n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut params = Vec::with_capacity(10 * n);
    for _ in 0..n {
        let m = 1.5 + rng.next();
        let c = [0.5 * rng.next(), 0.5 * rng.next(), 0.5 * rng.next()];
        let a: Vec<f64> = (0..9).map(|_| 0.5 * rng.next()).collect();
        // I_c = A Aᵀ + 0.05·1, then Ī = I_c + m (|c|² 1 − c cᵀ).
        let ic = |i: usize, j: usize| {
            (0..3).map(|k| a[3 * i + k] * a[3 * j + k]).sum::<f64>()
                + if i == j { 0.05 } else { 0.0 }
        };
        let cc: f64 = c.iter().map(|x| x * x).sum();
        let ib = |i: usize, j: usize| ic(i, j) + m * (if i == j { cc } else { 0.0 } - c[i] * c[j]);
        params.extend([m, m * c[0], m * c[1], m * c[2]]);
        params.extend([ib(0, 0), ib(1, 1), ib(2, 2), ib(0, 1), ib(0, 2), ib(1, 2)]);
    }
    let qd = (0..n).map(|_| 2.0 * rng.next()).collect();
    let tau = (0..n).map(|_| 5.0 * rng.next()).collect();
    (params, qd, tau)
}

fn eval(g: &Graph, ids: &[Id], env: &(Vec<f64>, Vec<f64>, Vec<f64>)) -> Vec<f64> {
    g.eval(ids, &|s| match s {
        Sym::Param(i) => env.0[i as usize],
        Sym::Qd(i) => env.1[i as usize],
        Sym::Input(i) => env.2[i as usize],
        _ => unreachable!("no q or q̈ in a fixed-state tree"),
    })
}

#[test]
fn aba_solves_the_equations_of_motion_and_equals_ltdl_on_random_trees() {
    let mut rng = Rng::new(0xaba_0001);
    let mut trees = 0;
    for n in 1..=8 {
        for _ in 0..6 {
            let mut g = Graph::new();
            let (bs, order) = random_tree(&mut g, &mut rng, n);
            let qd: Vec<Id> = (0..n).map(|i| g.sym(Sym::Qd(i as u32))).collect();
            let tau: Vec<Id> = (0..n).map(|i| g.sym(Sym::Input(i as u32))).collect();
            let zeros = vec![g.zero(); n];
            let grav = [rng.next(), rng.next(), -9.81].map(|x| g.num(x));
            let m = crba::crba(&mut g, &bs, &order);
            let bias = newton_euler::newton_euler(&mut g, &bs, &order, &qd, &zeros, Some(grav));
            let (qdd, pivots) = aba(&mut g, &bs, &order, &qd, &tau, grav);
            let rhs: Vec<Id> = (0..n).map(|i| g.sub(tau[i], bias[i])).collect();
            let parents: Vec<Option<usize>> = bs.iter().map(|b| b.parent).collect();
            let (want, ltdl_pivots) = ltdl_solve(&mut g, &parents, &order, &m, rhs);
            for _ in 0..3 {
                let env = physical_env(&mut rng, n);
                let x = eval(&g, &qdd, &env);
                let b = eval(&g, &bias, &env);
                let flat: Vec<Id> = m.iter().flatten().copied().collect();
                let mv = eval(&g, &flat, &env);
                for i in 0..n {
                    let mq: f64 = (0..n).map(|j| mv[i * n + j] * x[j]).sum();
                    let r = mq + b[i] - env.2[i];
                    let scale = 1.0 + env.2[i].abs() + b[i].abs() + mq.abs();
                    assert!(r.abs() <= 1e-10 * scale, "n {n}, row {i}: residual {r}");
                }
                let y = eval(&g, &want, &env);
                for (i, (a, l)) in x.iter().zip(&y).enumerate() {
                    assert!(
                        (a - l).abs() <= 1e-9 * (1.0 + l.abs()),
                        "n {n}, q̈[{i}]: aba {a} vs ltdl {l}"
                    );
                }
                // The same pivots, joint by joint (both eliminate the tips first).
                assert_eq!(
                    pivots.iter().map(|p| p.0).collect::<Vec<_>>(),
                    ltdl_pivots.iter().map(|p| p.0).collect::<Vec<_>>()
                );
                let pa = eval(&g, &pivots.iter().map(|p| p.1).collect::<Vec<_>>(), &env);
                let pl = eval(
                    &g,
                    &ltdl_pivots.iter().map(|p| p.1).collect::<Vec<_>>(),
                    &env,
                );
                for (a, l) in pa.iter().zip(&pl) {
                    assert!(*a > 0.0 && (a - l).abs() <= 1e-10 * (1.0 + l.abs()));
                }
            }
            trees += 1;
        }
    }
    assert_eq!(trees, 48);
}

#[test]
fn a_massless_tip_has_a_zero_pivot() {
    let mut rng = Rng::new(0xaba_0002);
    let n = 4;
    let mut g = Graph::new();
    let (bs, order) = random_tree(&mut g, &mut rng, n);
    let qd: Vec<Id> = (0..n).map(|i| g.sym(Sym::Qd(i as u32))).collect();
    let tau: Vec<Id> = (0..n).map(|i| g.sym(Sym::Input(i as u32))).collect();
    let grav = [0.0, 0.0, -9.81].map(|x| g.num(x));
    let (_, pivots) = aba(&mut g, &bs, &order, &qd, &tau, grav);
    // The last joint is a leaf (no body has a larger parent index); its pivot is first.
    assert_eq!(pivots[0].0, n - 1);
    let mut env = physical_env(&mut rng, n);
    env.0[10 * (n - 1)..].iter_mut().for_each(|x| *x = 0.0);
    let d = eval(&g, &[pivots[0].1], &env)[0];
    assert_eq!(d, 0.0);
}
