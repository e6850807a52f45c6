//! The recursive `C` against the Christoffel symbols of the CRBA's `M`, on random trees that
//! move: evaluated numerically on the DAG at random `q`, `q̇` and inertial parameters.

use super::algebra::{self, V3};
use super::bodies::Body;
use super::recursion_tests::{close, Rng};
use super::{christoffel, coriolis, crba};
use crate::expr::{Differentiator, Graph, Id, Sym};

/// A random tree of `n` bodies in `q`: each joint a fixed random placement followed by a
/// rotation about or a translation along its axis (a coordinate axis half of the time, else
/// arbitrary), inertial parameters `Sym::Param` (10 per body).
fn moving_tree(g: &mut Graph, rng: &mut Rng, n: usize) -> Vec<Body> {
    let mut bs = Vec::with_capacity(n);
    for i in 0..n {
        let parent = if i == 0 || rng.next() < -0.6 {
            None
        } else {
            Some(((rng.next() + 1.0) * 0.5 * i as f64) as usize % i)
        };
        let u: [f64; 3] = if rng.next() < 0.0 {
            let mut e = [0.0; 3];
            e[((rng.next() + 1.0) * 1.5) as usize % 3] = 1.0;
            e
        } else {
            loop {
                let v = [rng.next(), rng.next(), rng.next()];
                let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                if l > 0.1 {
                    break v.map(|x| x / l);
                }
            }
        };
        let u: V3 = u.map(|x| g.num(x));
        let axis: V3 = [rng.next(), rng.next(), rng.next() + 1.5].map(|x| g.num(x));
        let norm = {
            let d = algebra::dot(g, &axis, &axis);
            g.call(crate::expr::Func::Sqrt, d)
        };
        let axis = [0, 1, 2].map(|k| g.div(axis[k], norm));
        let angle = g.num(3.0 * rng.next());
        let rf = algebra::rot_unit(g, axis, angle);
        let pf: V3 = [rng.next(), rng.next(), rng.next()].map(|x| g.num(x));
        let q = g.sym(Sym::Q(i as u32));
        let revolute = rng.next() < 0.2;
        // Some revolute bodies keep `E = E_q·E_fixed` factored (as near-quarter-turn joints
        // do), so the CRBA behind the reference reads the two factors and the recursion `e`.
        let mut e_motion = None;
        let (rot, pos) = if revolute {
            let rm = algebra::rot_unit(g, u, q);
            if rng.next() < 0.0 {
                e_motion = Some(algebra::transpose(&rm));
            }
            (algebra::mul_m(g, &rf, &rm), pf)
        } else {
            let d = algebra::scale(g, u, q);
            let moved = algebra::mul_v(g, &rf, d);
            (rf, algebra::add(g, pf, moved))
        };
        let p = |g: &mut Graph, k: usize| g.sym(Sym::Param((10 * i + k) as u32));
        bs.push(Body {
            parent,
            revolute,
            u,
            e: algebra::transpose(&rot),
            r: pos,
            e_fixed: algebra::transpose(&rf),
            r_fixed: pf,
            e_motion,
            mass: p(g, 0),
            h: [p(g, 1), p(g, 2), p(g, 3)],
            ibar: [p(g, 4), p(g, 5), p(g, 6), p(g, 7), p(g, 8), p(g, 9)],
        });
    }
    bs
}

#[test]
fn recursive_coriolis_equals_the_christoffel_symbols_on_random_trees() {
    let mut rng = Rng::new(0x5eed_0c0f);
    let (mut prismatic, mut revolute) = (0, 0);
    for n in 1..=6 {
        for _ in 0..6 {
            let mut g = Graph::new();
            let bs = moving_tree(&mut g, &mut rng, n);
            prismatic += bs.iter().filter(|b| !b.revolute).count();
            revolute += bs.iter().filter(|b| b.revolute).count();
            let order: Vec<usize> = (0..n).collect();
            let qd: Vec<Id> = (0..n).map(|i| g.sym(Sym::Qd(i as u32))).collect();
            let m = crba::crba(&mut g, &bs, &order);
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
            let want = christoffel::christoffel_sums(&mut g, &dmdq, &qd);
            let mdot = christoffel::partial_sums(&mut g, &dmdq, &qd);
            let got = coriolis::coriolis(&mut g, &bs, &order, &qd);
            for _ in 0..3 {
                let mut params: Vec<f64> = (0..10 * n).map(|_| 2.0 * rng.next()).collect();
                // Massless bodies with a first moment, as the grouped base parameters give.
                for i in (0..n).step_by(3) {
                    params[10 * i] = 0.0;
                }
                let q: Vec<f64> = (0..n).map(|_| 3.0 * rng.next()).collect();
                let v: Vec<f64> = (0..n).map(|_| 2.0 * rng.next()).collect();
                let at = |ids: &[Vec<Id>]| -> Vec<f64> {
                    let flat: Vec<Id> = ids.iter().flatten().copied().collect();
                    g.eval(&flat, &|s| match s {
                        Sym::Param(i) => params[i as usize],
                        Sym::Q(i) => q[i as usize],
                        Sym::Qd(i) => v[i as usize],
                        _ => unreachable!(),
                    })
                };
                let (w, c, md) = (at(&want), at(&got), at(&mdot));
                close(&c, &w, "recursive C vs Christoffel C");
                // Ṁ = C + Cᵀ
                let sym: Vec<f64> = (0..n * n).map(|k| c[k] + c[(k % n) * n + k / n]).collect();
                close(&sym, &md, "C + Cᵀ vs Ṁ");
            }
        }
    }
    assert!(prismatic > 10 && revolute > 10, "{prismatic} {revolute}");
}
