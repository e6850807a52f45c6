//! [`slotine_li::reference_torques`] on random trees (floating and fixed): `w = v` is the
//! Newton–Euler `τ`; in general it is `M a + C(q, v) w + G` with `M`, `G` and the recursive `C`
//! of [`coriolis`]; for a fixed base it equals the polarization form of the fixed-base
//! regressor, for a floating base it does not (the reason floating bases use it).

use super::recursion_tests::{close, random_env, random_tree, Rng};
use super::root_tests::random_root;
use super::slotine_li::{reference_torques, RootReference};
use super::{coriolis, crba, newton_euler};
use crate::expr::{Graph, Id, Sym};

struct Env {
    p: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    w: Vec<f64>,
}

fn env(rng: &mut Rng, n: usize, floating: bool) -> Env {
    let extra = if floating { 6 } else { 0 };
    let (mut p, mut qd, mut qdd) = random_env(rng, n + usize::from(floating));
    if floating {
        p[10 * n] = 1.0 + rng.next().abs();
        qd.truncate(n);
        qdd.truncate(n);
        qd.extend((0..6).map(|_| 2.0 * rng.next()));
        qdd.extend((0..6).map(|_| 2.0 * rng.next()));
    }
    let w = (0..n + extra).map(|_| 2.0 * rng.next()).collect();
    Env { p, qd, qdd, w }
}

fn eval(g: &Graph, ids: &[Id], e: &Env) -> Vec<f64> {
    g.eval(ids, &|s| match s {
        Sym::Param(i) => e.p[i as usize],
        Sym::Qd(i) => e.qd[i as usize],
        Sym::Qdd(i) => e.qdd[i as usize],
        Sym::Input(i) => e.w[i as usize],
        _ => unreachable!("no q in a fixed-state tree"),
    })
}

/// The values of `Sym::Qd`/`Qdd`/`Input` in output order (root's six first, then the joints).
fn ordered(x: &[f64], n: usize, floating: bool) -> Vec<f64> {
    if floating {
        x[n..n + 6].iter().chain(&x[..n]).copied().collect()
    } else {
        x.to_vec()
    }
}

fn mat_vec(m: &[f64], x: &[f64]) -> Vec<f64> {
    let nv = x.len();
    (0..nv)
        .map(|i| (0..nv).map(|j| m[i * nv + j] * x[j]).sum())
        .collect()
}

#[test]
fn reference_torques_are_m_a_plus_recursive_c_w_plus_g() {
    let mut rng = Rng::new(0x51_07_11);
    let mut asymmetric = 0.0f64;
    for n in 1..=6 {
        for _ in 0..6 {
            let mut g = Graph::new();
            let (bs, order) = random_tree(&mut g, &mut rng, n);
            let root = random_root(&mut g, &mut rng, n);
            let sym = |g: &mut Graph, f: fn(u32) -> Sym, k: usize| g.sym(f(k as u32));
            let qd: Vec<Id> = (0..n).map(|i| sym(&mut g, Sym::Qd, i)).collect();
            let qdd: Vec<Id> = (0..n).map(|i| sym(&mut g, Sym::Qdd, i)).collect();
            let w: Vec<Id> = (0..n).map(|i| sym(&mut g, Sym::Input, i)).collect();
            let zeros = vec![g.zero(); n];
            let grav = [rng.next(), rng.next(), -9.81].map(|x| g.num(x));
            let w_root = (
                [3, 4, 5].map(|k| sym(&mut g, Sym::Input, n + k)),
                [0, 1, 2].map(|k| sym(&mut g, Sym::Input, n + k)),
            );
            let reference = RootReference {
                root: &root,
                w: w_root,
                a: (root.wd, root.vd),
            };
            let got = reference_torques(
                &mut g,
                &bs,
                &order,
                (&qd, &w, &qdd),
                Some(grav),
                Some(&reference),
            );
            let m = crba::crba_root(&mut g, &bs, &order, Some(&root));
            let c = coriolis::coriolis_root(&mut g, &bs, &order, &qd, Some(&root));
            let still = root.without(&mut g, true);
            let gr = newton_euler::gravity_torques_root(&mut g, &bs, &order, grav, Some(&still));
            let e = env(&mut rng, n, true);
            let mm = eval(&g, &m.concat(), &e);
            let cm = eval(&g, &c.concat(), &e);
            let (a, wv) = (ordered(&e.qdd, n, true), ordered(&e.w, n, true));
            let want: Vec<f64> = mat_vec(&mm, &a)
                .iter()
                .zip(mat_vec(&cm, &wv))
                .zip(eval(&g, &gr, &e))
                .map(|((x, y), z)| x + y + z)
                .collect();
            close(&eval(&g, &got, &e), &want, "M a + C w + G");

            // w = v: the Newton–Euler τ.
            let own = RootReference {
                root: &root,
                w: (root.w, root.v),
                a: (root.wd, root.vd),
            };
            let tau = reference_torques(
                &mut g,
                &bs,
                &order,
                (&qd, &qd, &qdd),
                Some(grav),
                Some(&own),
            );
            let ne = newton_euler::newton_euler_root(
                &mut g,
                &bs,
                &order,
                &qd,
                &qdd,
                Some(grav),
                Some(&root),
            );
            let e = env(&mut rng, n, true);
            close(&eval(&g, &tau, &e), &eval(&g, &ne, &e), "w = v: τ");

            // The polarization of h(v) = C(v) v is the symmetric part of C(v) w, not C(v) w.
            let half = |g: &mut Graph, a: &[Id], b: &[Id], k: f64| -> Vec<Id> {
                a.iter()
                    .zip(b)
                    .map(|(&x, &y)| g.sum_terms(0.0, [(x, 0.5), (y, 0.5 * k)]))
                    .collect()
            };
            let (plus, minus) = (half(&mut g, &qd, &w, 1.0), half(&mut g, &qd, &w, -1.0));
            let twist = |g: &mut Graph, k: f64| {
                let mut r = root.without(g, false);
                r.v =
                    [0, 1, 2].map(|i| g.sum_terms(0.0, [(root.v[i], 0.5), (w_root.1[i], 0.5 * k)]));
                r.w =
                    [0, 1, 2].map(|i| g.sum_terms(0.0, [(root.w[i], 0.5), (w_root.0[i], 0.5 * k)]));
                r
            };
            let (rp, rm) = (twist(&mut g, 1.0), twist(&mut g, -1.0));
            let hp = newton_euler::newton_euler_root(
                &mut g,
                &bs,
                &order,
                &plus,
                &zeros,
                None,
                Some(&rp),
            );
            let hm = newton_euler::newton_euler_root(
                &mut g,
                &bs,
                &order,
                &minus,
                &zeros,
                None,
                Some(&rm),
            );
            let e = env(&mut rng, n, true);
            let wv = ordered(&e.w, n, true);
            let cm = eval(&g, &c.concat(), &e);
            let pol: Vec<f64> = eval(&g, &hp, &e)
                .iter()
                .zip(eval(&g, &hm, &e))
                .map(|(a, b)| a - b)
                .collect();
            // C(v) w and C(w) v: C is linear in v, so C(w) = Σ_k w_k ∂C/∂v_k — from C(v) w
            // at v and w swapped, i.e. ½(C(v) w + C(w) v) = pol.
            let cw = mat_vec(&cm, &wv);
            let diff: f64 = pol
                .iter()
                .zip(&cw)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            asymmetric =
                asymmetric.max(diff / (1.0 + cw.iter().map(|x| x.abs()).fold(0.0, f64::max)));
        }
    }
    assert!(
        asymmetric > 1e-3,
        "polarization would equal the recursive C w on floating trees ({asymmetric})"
    );
}

#[test]
fn fixed_base_reference_torques_equal_the_polarization_form() {
    let mut rng = Rng::new(0x51_07_12);
    for n in 1..=6 {
        for _ in 0..6 {
            let mut g = Graph::new();
            let (bs, order) = random_tree(&mut g, &mut rng, n);
            let sym = |g: &mut Graph, f: fn(u32) -> Sym, k: usize| g.sym(f(k as u32));
            let qd: Vec<Id> = (0..n).map(|i| sym(&mut g, Sym::Qd, i)).collect();
            let qdd: Vec<Id> = (0..n).map(|i| sym(&mut g, Sym::Qdd, i)).collect();
            let w: Vec<Id> = (0..n).map(|i| sym(&mut g, Sym::Input, i)).collect();
            let zeros = vec![g.zero(); n];
            let grav = [rng.next(), rng.next(), -9.81].map(|x| g.num(x));
            let got = reference_torques(&mut g, &bs, &order, (&qd, &w, &qdd), Some(grav), None);
            let half = |g: &mut Graph, k: f64| -> Vec<Id> {
                qd.iter()
                    .zip(&w)
                    .map(|(&x, &y)| g.sum_terms(0.0, [(x, 0.5), (y, 0.5 * k)]))
                    .collect()
            };
            let (plus, minus) = (half(&mut g, 1.0), half(&mut g, -1.0));
            let y1 = newton_euler::newton_euler(&mut g, &bs, &order, &plus, &qdd, Some(grav));
            let y2 = newton_euler::newton_euler(&mut g, &bs, &order, &minus, &zeros, None);
            let c = coriolis::coriolis(&mut g, &bs, &order, &qd);
            let e = env(&mut rng, n, false);
            let pol: Vec<f64> = eval(&g, &y1, &e)
                .iter()
                .zip(eval(&g, &y2, &e))
                .map(|(a, b)| a - b)
                .collect();
            close(
                &eval(&g, &got, &e),
                &pol,
                "fixed: recursion vs polarization",
            );
            // and both are C(q, q̇) w + …: the C·w part alone.
            let cw0 = reference_torques(&mut g, &bs, &order, (&qd, &w, &zeros), None, None);
            let cm = eval(&g, &c.concat(), &e);
            close(
                &eval(&g, &cw0, &e),
                &mat_vec(&cm, &ordered(&e.w, n, false)),
                "fixed: C w",
            );
        }
    }
}
