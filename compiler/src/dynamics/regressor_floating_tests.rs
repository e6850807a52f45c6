//! The floating-base regressor ([`regressor::derive`] on `base: floating`) against the floating
//! dynamics of [`super::derive`] on random floating trees (revolute and prismatic joints,
//! coordinate and general axes, branches on the root, friction on some): `Y π = τ`,
//! `Y_b π_b = M v̇_r + C(q, v) v_r + G + F(v)` with the recursive `C`, `Y_b(v_r = v) π_b = τ`, and
//! `b` = the numerical rank of `Y_b` stacked at random states.

use super::recursion_tests::Rng;
use super::regressor;
use super::{derive, Options};
use crate::expr::{Graph, Id, Sym};
use crate::model::{lower, Model};
use crate::parse::parse;

fn num(x: f64) -> String {
    format!("{x:.4}")
}

/// A random floating tree of `n` joints as a model file, and how many of its revolute joints
/// have an axis that is not a coordinate axis.
fn random_model(rng: &mut Rng, n: usize, friction: bool) -> (String, usize) {
    let mut general = 0;
    let mut joints = String::new();
    let mut links = String::from(
        "  - { name: trunk, joint: base, mass: 3.0, com: [0.02, -0.01, 0.03], inertia: { xx: 0.05, yy: 0.06, zz: 0.08, xy: 0.001 } }\n",
    );
    for i in 0..n {
        let parent = if i == 0 || rng.next() < -0.5 {
            "trunk".to_string()
        } else {
            format!("l{}", ((rng.next() + 1.0) * 0.5 * i as f64) as usize % i)
        };
        let kind = if rng.next() < -0.5 {
            "prismatic"
        } else {
            "revolute"
        };
        let axis = if rng.next() < 0.0 {
            let k = ((rng.next() + 1.0) * 1.5) as usize % 3;
            let mut e = [0.0; 3];
            e[k] = if rng.next() < 0.0 { -1.0 } else { 1.0 };
            e
        } else {
            let v = [rng.next(), rng.next(), rng.next() + 1.5];
            let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            general += usize::from(kind == "revolute");
            v.map(|x| x / l)
        };
        let v3 = |rng: &mut Rng, s: f64| {
            format!(
                "[{}, {}, {}]",
                num(s * rng.next()),
                num(s * rng.next()),
                num(s * rng.next())
            )
        };
        let (xyz, rpy) = (v3(rng, 0.3), v3(rng, 1.5));
        joints.push_str(&format!(
            "  - {{ name: j{i}, type: {kind}, parent: {parent}, origin: {{ xyz: {xyz}, rpy: {rpy} }}, axis: [{}, {}, {}] }}\n",
            axis[0], axis[1], axis[2]
        ));
        let d = |rng: &mut Rng| num(0.03 + 0.01 * rng.next());
        let o = |rng: &mut Rng| num(0.002 * rng.next());
        links.push_str(&format!(
            "  - {{ name: l{i}, joint: j{i}, mass: {}, com: {}, inertia: {{ xx: {}, yy: {}, zz: {}, xy: {}, xz: {}, yz: {} }} }}\n",
            num(1.0 + 0.5 * rng.next()),
            v3(rng, 0.1),
            d(rng),
            d(rng),
            d(rng),
            o(rng),
            o(rng),
            o(rng)
        ));
    }
    let fr = if friction {
        let list = |rng: &mut Rng| {
            (0..n)
                .map(|_| num(0.5 + 0.4 * rng.next()))
                .collect::<Vec<_>>()
                .join(", ")
        };
        format!(
            "friction: {{ viscous: [{}], coulomb: [{}] }}\n",
            list(rng),
            list(rng)
        )
    } else {
        String::new()
    };
    let src = format!(
        "name: tree\nbase: floating\ngravity: [0.3, -0.2, -9.81]\njoints:\n{joints}links:\n{links}{fr}"
    );
    (src, general)
}

fn model(src: &str) -> Model {
    let parsed = parse("m.yaml", src).unwrap_or_else(|r| panic!("{}\n{src}", r.render()));
    lower("m.yaml", src, &parsed)
        .unwrap_or_else(|r| panic!("{}\n{src}", r.render()))
        .0
}

struct State {
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    w: Vec<f64>,
}

fn state(rng: &mut Rng, n: usize) -> State {
    let mut q: Vec<f64> = (0..n + 7).map(|_| rng.next()).collect();
    let l = q[3..7].iter().map(|x| x * x).sum::<f64>().sqrt();
    q[3..7].iter_mut().for_each(|x| *x /= l);
    let mut r = |k: usize| (0..k).map(|_| 2.0 * rng.next()).collect::<Vec<f64>>();
    State {
        q,
        v: r(n + 6),
        a: r(n + 6),
        w: r(n + 6),
    }
}

fn at(g: &Graph, ids: &[Id], s: &State, params: &[f64]) -> Vec<f64> {
    g.eval(ids, &|x| match x {
        Sym::Q(i) => s.q[i as usize],
        Sym::Qd(i) => s.v[i as usize],
        Sym::Qdd(i) => s.a[i as usize],
        Sym::Input(i) => s.w[i as usize],
        Sym::Param(i) => params[i as usize],
        other => unreachable!("{other:?}"),
    })
}

fn mat_vec(m: &[f64], x: &[f64]) -> Vec<f64> {
    let c = x.len();
    (0..m.len() / c)
        .map(|i| (0..c).map(|j| m[i * c + j] * x[j]).sum())
        .collect()
}

/// Worst `|a − b| / (1 + max |b|)`.
fn error(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = 1.0 + b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

/// Numerical rank by Gaussian elimination with full pivoting, columns scaled to unit norm.
pub(super) fn rank(rows: &[Vec<f64>], tol: f64) -> usize {
    let mut a: Vec<Vec<f64>> = rows.to_vec();
    let cols = a.first().map_or(0, Vec::len);
    for j in 0..cols {
        let norm = a.iter().map(|r| r[j] * r[j]).sum::<f64>().sqrt();
        if norm > 0.0 {
            a.iter_mut().for_each(|r| r[j] /= norm);
        }
    }
    let mut rank = 0;
    let mut free: Vec<usize> = (0..cols).collect();
    while rank < a.len() && !free.is_empty() {
        let mut best = (0.0, 0, 0);
        for (i, r) in a.iter().enumerate().skip(rank) {
            for (fj, &j) in free.iter().enumerate() {
                if r[j].abs() > best.0 {
                    best = (r[j].abs(), i, fj);
                }
            }
        }
        if best.0 <= tol {
            break;
        }
        a.swap(rank, best.1);
        let j = free.swap_remove(best.2);
        let pivot = a[rank].clone();
        for r in a.iter_mut().skip(rank + 1) {
            let f = r[j] / pivot[j];
            for &k in &free {
                r[k] -= f * pivot[k];
            }
            r[j] = 0.0;
        }
        rank += 1;
    }
    rank
}

#[test]
fn floating_regressor_reproduces_the_floating_dynamics_on_random_trees() {
    let mut rng = Rng::new(0xf1_0a7e);
    let (mut worst_y, mut worst_b, mut worst_tau) = (0.0f64, 0.0f64, 0.0f64);
    let mut bs = Vec::new();
    for n in 1..=5 {
        for k in 0..4 {
            let (src, general) = random_model(&mut rng, n, k % 2 == 1);
            let m = model(&src);
            let r = regressor::derive(&m, true).expect("a floating tree has a regressor");
            assert_eq!(r.dof, n + 6);
            let p = r.standard_values.len();
            assert_eq!(p, 10 * (n + 1) + if k % 2 == 1 { 2 * n } else { 0 });
            assert!(
                r.standard_names[0].starts_with("trunk."),
                "{:?}",
                r.standard_names
            );
            let mut g = Graph::new();
            let opts = Options {
                bake_parameters: true,
                ..Default::default()
            };
            let qs = derive(&m, &mut g, &opts);
            let none: [f64; 0] = [];
            let pi = r.graph.eval(&r.standard_values, &|_| unreachable!("baked"));
            let pi_b: Vec<f64> = {
                let values: Vec<Id> = r.base.iter().map(|b| b.value).collect();
                let start = r.pi_start as usize;
                r.graph.eval(&values, &|s| match s {
                    Sym::Param(i) => pi[i as usize - start],
                    other => unreachable!("{other:?}"),
                })
            };
            let b = r.base.len();
            let mut stacked = Vec::new();
            for _ in 0..(3 * b / (n + 6) + 4) {
                let s = state(&mut rng, n);
                let y = at(&r.graph, &r.standard.concat(), &s, &none);
                let tau = at(&g, &qs.inverse_dynamics, &s, &none);
                worst_y = worst_y.max(error(&mat_vec(&y, &pi), &tau));
                let yb = at(&r.graph, &r.base_regressor.concat(), &s, &none);
                let mm = at(&g, &qs.mass_matrix.concat(), &s, &none);
                let cm = at(&g, &qs.coriolis_matrix.concat(), &s, &none);
                let gr = at(&g, &qs.gravity, &s, &none);
                let fr = at(&g, &qs.friction, &s, &none);
                let want: Vec<f64> = (0..n + 6)
                    .map(|i| {
                        let ma: f64 = (0..n + 6).map(|j| mm[i * (n + 6) + j] * s.a[j]).sum();
                        let cw: f64 = (0..n + 6).map(|j| cm[i * (n + 6) + j] * s.w[j]).sum();
                        ma + cw + gr[i] + fr[i]
                    })
                    .collect();
                worst_b = worst_b.max(error(&mat_vec(&yb, &pi_b), &want));
                let own = State {
                    w: s.v.clone(),
                    ..s
                };
                let yb = at(&r.graph, &r.base_regressor.concat(), &own, &none);
                let tau = at(&g, &qs.inverse_dynamics, &own, &none);
                worst_tau = worst_tau.max(error(&mat_vec(&yb, &pi_b), &tau));
                stacked.extend(yb.chunks(b).map(<[f64]>::to_vec));
            }
            // A revolute joint about a general axis keeps `h − (h·u) u` and `Ī − a (1 − u uᵀ)`
            // as three and six Cartesian values: two more than its motion can tell apart
            // (`grouping`'s limitation, fixed bases alike); coordinate axes are minimal.
            assert_eq!(
                rank(&stacked, 1e-9),
                b - 2 * general,
                "rank of stacked Y_b\n{src}"
            );
            bs.push((n, b, general));
        }
    }
    eprintln!("floating regressor: Y π − τ {worst_y:.1e}, Y_b π_b − (M v̇_r + C v_r + G + F) {worst_b:.1e}, Y_b(v) π_b − τ {worst_tau:.1e}; (n, b, general axes) {bs:?}");
    assert!(worst_y < 1e-12, "{worst_y}");
    assert!(worst_b < 1e-12, "{worst_b}");
    assert!(worst_tau < 1e-12, "{worst_tau}");
}

/// The root's own ten values all survive grouping (six degrees of freedom leave nothing
/// invariant), and a fixed base of the same tree has fewer base parameters than the floating
/// one sees: the base wrench rows see the root and what its children grouped into it.
#[test]
fn the_root_keeps_its_ten_and_the_floating_tree_sees_more() {
    let mut rng = Rng::new(0xf1_0a7f);
    for n in 1..=4 {
        let (src, _) = random_model(&mut rng, n, false);
        let m = model(&src);
        let r = regressor::derive(&m, true).expect("floating regressor");
        let root: Vec<&str> = r
            .base
            .iter()
            .filter(|b| b.name.starts_with("base:"))
            .map(|b| b.name.as_str())
            .collect();
        assert_eq!(root.len(), 10, "{root:?}");
        // The same joints on the fixed ground: the root link's parameters are gone and the
        // joints on it are grounded.
        let fixed_src = src
            .replace("base: floating\n", "")
            .replace("parent: trunk", "parent: base")
            .lines()
            .filter(|l| !l.contains("joint: base"))
            .collect::<Vec<_>>()
            .join("\n");
        let fixed = regressor::derive(&model(&fixed_src), true).expect("fixed regressor");
        assert!(
            r.base.len() > fixed.base.len(),
            "floating b {} vs fixed {}",
            r.base.len(),
            fixed.base.len()
        );
    }
}
