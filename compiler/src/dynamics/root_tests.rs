//! The floating root in the recursions, against the spatial reference (`rnea::rnea_root`) on
//! random floating trees, and on a floating model through `derive`: `M = ∂τ/∂v̇`,
//! `C v = τ(q, v, 0) − G`, `C v = C·v`, `Ṁ` against finite differences, `Ṁ − 2C` skew,
//! `T = ½ vᵀ M v`, and `G` as the rate of `V` along `q ⊕ v dt`.

use super::algebra::V3;
use super::recursion_tests::{close, random_env, random_tree, Rng};
use super::root::{quaternion_rotation, Root};
use super::{coriolis, crba, energy, newton_euler, rnea};
use crate::expr::{Graph, Id, Sym};

/// A root with free inertial symbols `Param(10 n ..)`, twist `Qd(n..n+6)`, twist rate
/// `Qdd(n..n+6)` (`[linear; angular]`) and a random pose.
pub(super) fn random_root(g: &mut Graph, rng: &mut Rng, n: usize) -> Root {
    let p = |g: &mut Graph, k: usize| g.sym(Sym::Param((10 * n + k) as u32));
    let mut quat = [rng.next(), rng.next(), rng.next(), rng.next()];
    let norm = quat.iter().map(|x| x * x).sum::<f64>().sqrt();
    quat.iter_mut().for_each(|x| *x /= norm);
    let quat = quat.map(|x| g.num(x));
    let rot = quaternion_rotation(g, quat);
    let s = |g: &mut Graph, f: fn(u32) -> Sym, k: usize| g.sym(f((n + k) as u32));
    Root {
        mass: p(g, 0),
        h: [p(g, 1), p(g, 2), p(g, 3)],
        ibar: [p(g, 4), p(g, 5), p(g, 6), p(g, 7), p(g, 8), p(g, 9)],
        rot,
        pos: [rng.next(), rng.next(), rng.next()].map(|x| g.num(x)),
        v: [0, 1, 2].map(|k| s(g, Sym::Qd, k)),
        w: [3, 4, 5].map(|k| s(g, Sym::Qd, k)),
        vd: [0, 1, 2].map(|k| s(g, Sym::Qdd, k)),
        wd: [3, 4, 5].map(|k| s(g, Sym::Qdd, k)),
    }
}

type Env = (Vec<f64>, Vec<f64>, Vec<f64>);

/// Values for `n` bodies and the root (which is never massless here).
fn env(rng: &mut Rng, n: usize) -> Env {
    let (mut p, mut qd, mut qdd) = random_env(rng, n + 1);
    p[10 * n] = 1.0 + rng.next().abs();
    qd.extend((0..5).map(|_| 2.0 * rng.next()));
    qdd.extend((0..5).map(|_| 2.0 * rng.next()));
    (p, qd, qdd)
}

fn eval(g: &Graph, ids: &[Id], env: &Env) -> Vec<f64> {
    g.eval(ids, &|s| match s {
        Sym::Param(i) => env.0[i as usize],
        Sym::Qd(i) => env.1[i as usize],
        Sym::Qdd(i) => env.2[i as usize],
        _ => unreachable!("no q in a fixed-state tree"),
    })
}

/// `v` in the order of the outputs: the root's six, then the joints'.
fn velocity(env: &Env, n: usize) -> Vec<f64> {
    let mut v = env.1[n..n + 6].to_vec();
    v.extend_from_slice(&env.1[..n]);
    v
}

#[test]
fn floating_recursions_equal_the_spatial_reference_on_random_trees() {
    let mut rng = Rng::new(0x5eed_0f01);
    for n in 1..=6 {
        for _ in 0..6 {
            let mut g = Graph::new();
            let (bs, order) = random_tree(&mut g, &mut rng, n);
            let root = random_root(&mut g, &mut rng, n);
            let qd: Vec<Id> = (0..n).map(|i| g.sym(Sym::Qd(i as u32))).collect();
            let qdd: Vec<Id> = (0..n).map(|i| g.sym(Sym::Qdd(i as u32))).collect();
            let zeros = vec![g.zero(); n];
            let grav: V3 = [rng.next(), rng.next(), -9.81].map(|x| g.num(x));
            let moving = root.without(&mut g, false);
            let still = root.without(&mut g, true);
            let cases = [
                (&qd, &qdd, Some(grav), &root, "tau"),
                (&qd, &zeros, None, &moving, "C v"),
                (&zeros, &zeros, Some(grav), &still, "G"),
            ];
            for (v, a, gr, r, what) in cases {
                let want = rnea::rnea_root(&mut g, &bs, &order, v, a, gr, Some(r)).0;
                let got = newton_euler::newton_euler_root(&mut g, &bs, &order, v, a, gr, Some(r));
                let e = env(&mut rng, n);
                close(&eval(&g, &got, &e), &eval(&g, &want, &e), what);
            }
            let want = rnea::rnea_root(
                &mut g,
                &bs,
                &order,
                &zeros,
                &zeros,
                Some(grav),
                Some(&still),
            );
            let got = newton_euler::gravity_torques_root(&mut g, &bs, &order, grav, Some(&root));
            let e = env(&mut rng, n);
            close(&eval(&g, &got, &e), &eval(&g, &want.0, &e), "G composite");

            // M: column k is the reference's force at v = 0, v̇ = e_k, without gravity.
            let m = crba::crba_root(&mut g, &bs, &order, Some(&root));
            let e = env(&mut rng, n);
            for k in 0..n + 6 {
                let mut unit = zeros.clone();
                let mut r = still.clone();
                let one = g.one();
                match k {
                    0..=2 => r.vd[k] = one,
                    3..=5 => r.wd[k - 3] = one,
                    _ => unit[k - 6] = one,
                }
                let want = rnea::rnea_root(&mut g, &bs, &order, &zeros, &unit, None, Some(&r)).0;
                let got: Vec<Id> = (0..n + 6).map(|i| m[i][k]).collect();
                close(&eval(&g, &got, &e), &eval(&g, &want, &e), "M column");
            }

            // C·v = C v, and T = ½ vᵀ M v.
            let c = coriolis::coriolis_root(&mut g, &bs, &order, &qd, Some(&root));
            let cv = newton_euler::newton_euler_root(
                &mut g,
                &bs,
                &order,
                &qd,
                &zeros,
                None,
                Some(&moving),
            );
            let t = energy::kinetic_root(&mut g, &bs, &order, &qd, Some(&root));
            let e = env(&mut rng, n);
            let vel = velocity(&e, n);
            let flat: Vec<Id> = c.iter().flatten().copied().collect();
            let cm = eval(&g, &flat, &e);
            let mm: Vec<Id> = m.iter().flatten().copied().collect();
            let mm = eval(&g, &mm, &e);
            let nv = n + 6;
            let prod: Vec<f64> = (0..nv)
                .map(|i| (0..nv).map(|j| cm[i * nv + j] * vel[j]).sum())
                .collect();
            close(&prod, &eval(&g, &cv, &e), "C·v vs C v");
            let quad: f64 = (0..nv)
                .map(|i| {
                    (0..nv)
                        .map(|j| vel[i] * mm[i * nv + j] * vel[j])
                        .sum::<f64>()
                })
                .sum();
            close(&[0.5 * quad], &eval(&g, &[t], &e), "T");
        }
    }
}

/// A floating tree with prismatic and revolute joints, arbitrary axes and a branch.
const FLOATING: &str = r#"
name: hopper
base: floating
gravity: [0.3, -0.2, -9.81]
joints:
  - { name: q1, type: revolute, parent: trunk, origin: { xyz: [0.2, 0.1, -0.05], rpy: [0.2, 0.1, 0] }, axis: [0, 1, 0] }
  - { name: q2, type: revolute, parent: thigh, origin: { xyz: [0, 0, -0.3], rpy: [0, 0, 0.4] }, axis: [0.6, 0, 0.8] }
  - { name: q3, type: prismatic, parent: shin, origin: { xyz: [0.1, 0.2, 0.05], rpy: [0.3, -0.4, 0.5] }, axis: [0, 0, 1], offset: 0.2 }
  - { name: q4, type: revolute, parent: base, origin: { xyz: [-0.2, 0, 0.1], rpy: [1.0, 0, 0] }, axis: [1, 0, 0] }
links:
  - { name: trunk, joint: base, mass: 5.0, com: [0.02, -0.01, 0.03], inertia: { xx: 0.05, yy: 0.06, zz: 0.08, xy: 0.001 } }
  - { name: thigh, joint: q1, mass: 1.0, com: [0.01, -0.1, 0.02], inertia: { xx: 0.05, yy: 0.04, zz: 0.03, xy: 0.001, xz: -0.002, yz: 0.003 } }
  - { name: shin, joint: q2, mass: 0.7, com: [0.2, 0.01, -0.03], inertia: { xx: 0.02, yy: 0.06, zz: 0.05, xz: 0.004 } }
  - { name: foot, joint: q3, mass: 0.2, com: [0.0, 0.05, 0.1], inertia: { xx: 0.01, yy: 0.012, zz: 0.009 } }
  - { name: arm, joint: q4, mass: 0.4, com: [0.0, 0.1, 0.0], inertia: { xx: 0.002, yy: 0.001, zz: 0.002 } }
"#;

struct State {
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
}

fn at(g: &Graph, ids: &[Id], s: &State) -> Vec<f64> {
    g.eval(ids, &|x| match x {
        Sym::Q(i) => s.q[i as usize],
        Sym::Qd(i) => s.v[i as usize],
        Sym::Qdd(i) => s.a[i as usize],
        _ => unreachable!("baked parameters"),
    })
}

/// `q ⊕ v t` to first order on the sphere (`ṗ = R v_b`, `d quat/dt = ½ Q(quat) ω`, joints
/// `q̇`), renormalised: a path through `q` with velocity `v` at `t = 0`.
fn advance(q: &[f64], v: &[f64], t: f64) -> Vec<f64> {
    let [x, y, z, w] = [q[3], q[4], q[5], q[6]];
    let r = [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - z * w),
            2.0 * (x * z + y * w),
        ],
        [
            2.0 * (x * y + z * w),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - x * w),
        ],
        [
            2.0 * (x * z - y * w),
            2.0 * (y * z + x * w),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ];
    let mut out = q.to_vec();
    for i in 0..3 {
        out[i] += t * (0..3).map(|j| r[i][j] * v[j]).sum::<f64>();
    }
    let (wx, wy, wz) = (v[3], v[4], v[5]);
    let dq = [
        0.5 * (w * wx - z * wy + y * wz),
        0.5 * (z * wx + w * wy - x * wz),
        0.5 * (-y * wx + x * wy + w * wz),
        0.5 * (-x * wx - y * wy - z * wz),
    ];
    let mut quat: Vec<f64> = (0..4).map(|k| q[3 + k] + t * dq[k]).collect();
    let norm = quat.iter().map(|x| x * x).sum::<f64>().sqrt();
    quat.iter_mut().for_each(|x| *x /= norm);
    out[3..7].copy_from_slice(&quat);
    for j in 7..q.len() {
        out[j] += t * v[j - 1];
    }
    out
}

#[test]
fn floating_model_quantities_are_consistent() {
    let (model, _) = crate::load_model_str("h.yaml", FLOATING).expect("valid model");
    let mut g = Graph::new();
    let opts = super::Options {
        bake_parameters: true,
        ..Default::default()
    };
    let qs = super::derive(&model, &mut g, &opts);
    let nv = model.joints.len() + 6;
    assert_eq!(qs.dof, nv);
    assert_eq!(qs.mass_matrix.len(), nv);
    assert_eq!(qs.coriolis_matrix.len(), nv);
    let flat = |m: &[Vec<Id>]| m.iter().flatten().copied().collect::<Vec<Id>>();
    let mut rng = Rng::new(0x5eed_0f02);
    for _ in 0..20 {
        let mut q: Vec<f64> = (0..nv + 1).map(|_| 2.0 * rng.next()).collect();
        let norm = q[3..7].iter().map(|x| x * x).sum::<f64>().sqrt();
        q[3..7].iter_mut().for_each(|x| *x /= norm);
        let v: Vec<f64> = (0..nv).map(|_| 2.0 * rng.next()).collect();
        let zero = vec![0.0; nv];
        let s = |q: &[f64], v: &[f64], a: &[f64]| State {
            q: q.to_vec(),
            v: v.to_vec(),
            a: a.to_vec(),
        };
        let here = s(&q, &v, &zero);
        let m = at(&g, &flat(&qs.mass_matrix), &here);
        let gr = at(&g, &qs.gravity, &here);
        let cv = at(&g, &qs.coriolis_vector, &here);
        let c = at(&g, &flat(&qs.coriolis_matrix), &here);
        let md = at(&g, &flat(&qs.mass_matrix_dot), &here);
        let tau0 = at(&g, &qs.inverse_dynamics, &here);
        // M = ∂τ/∂v̇ (τ is affine in v̇).
        for k in 0..nv {
            let mut e = zero.clone();
            e[k] = 1.0;
            let tk = at(&g, &qs.inverse_dynamics, &s(&q, &v, &e));
            let col: Vec<f64> = (0..nv).map(|i| tk[i] - tau0[i]).collect();
            let want: Vec<f64> = (0..nv).map(|i| m[i * nv + k]).collect();
            close(&col, &want, "M column = ∂τ/∂v̇");
        }
        // C v = τ(q, v, 0) − G (no friction in this model), and C·v.
        let diff: Vec<f64> = (0..nv).map(|i| tau0[i] - gr[i]).collect();
        close(&cv, &diff, "C v = τ(q, v, 0) − G");
        let prod: Vec<f64> = (0..nv)
            .map(|i| (0..nv).map(|j| c[i * nv + j] * v[j]).sum())
            .collect();
        close(&prod, &cv, "C·v = C v");
        // Ṁ against central differences of M along q ⊕ v t, and Ṁ − 2C skew.
        let h = 1e-6;
        let mp = at(
            &g,
            &flat(&qs.mass_matrix),
            &s(&advance(&q, &v, h), &v, &zero),
        );
        let mm = at(
            &g,
            &flat(&qs.mass_matrix),
            &s(&advance(&q, &v, -h), &v, &zero),
        );
        for i in 0..nv * nv {
            let fd = (mp[i] - mm[i]) / (2.0 * h);
            assert!(
                (fd - md[i]).abs() < 1e-6 * (1.0 + md[i].abs()),
                "Ṁ[{i}]: {fd} vs {}",
                md[i]
            );
        }
        for i in 0..nv {
            for j in 0..nv {
                let a = md[i * nv + j] - 2.0 * c[i * nv + j];
                let b = md[j * nv + i] - 2.0 * c[j * nv + i];
                assert!(
                    (a + b).abs() < 1e-10 * (1.0 + a.abs()),
                    "Ṁ − 2C not skew at ({i},{j})"
                );
            }
        }
        // T = ½ vᵀ M v; G = the rate of V along q ⊕ v t, per unit v.
        let t = at(&g, &[qs.kinetic_energy], &here)[0];
        let quad: f64 = (0..nv)
            .map(|i| (0..nv).map(|j| v[i] * m[i * nv + j] * v[j]).sum::<f64>())
            .sum();
        close(&[t], &[0.5 * quad], "T = ½ vᵀ M v");
        let vp = at(
            &g,
            &[qs.potential_energy],
            &s(&advance(&q, &v, h), &v, &zero),
        )[0];
        let vm = at(
            &g,
            &[qs.potential_energy],
            &s(&advance(&q, &v, -h), &v, &zero),
        )[0];
        let gv: f64 = (0..nv).map(|i| gr[i] * v[i]).sum();
        let fd = (vp - vm) / (2.0 * h);
        assert!(
            (fd - gv).abs() < 1e-6 * (1.0 + gv.abs()),
            "dV/dt {fd} vs Gᵀv {gv}"
        );
    }
}
