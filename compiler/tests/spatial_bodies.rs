//! Spatial pose-expression bodies: a planar mechanism rewritten with spatial bodies (position
//! `(x, y, 0)`, rotation `[{z: angle}]`, a full inertia tensor, 3-D forces and torques) gives
//! the same generated quantities as the planar form; a rotation given as elementary steps and
//! as a matrix give the same quantities; and a force and torque on a spatial body map to the
//! generalized forces of their virtual work (checked against poses written out here).

mod common;

use common::{xorshift, Eval};
use iqv_compiler::expr::Id;
use serde_yaml::{Mapping, Value};

/// Every generated quantity of a mechanism at one state, in a fixed order.
fn eval_all(src: &str, q: &[f64], qd: &[f64]) -> Vec<f64> {
    let e = Eval::new(src);
    let (qs, c) = (&e.qs, e.qs.constraints.as_ref().unwrap());
    let mut ids: Vec<Id> = c.phi.clone();
    ids.extend(c.jacobian.iter().flatten());
    ids.extend(&c.bias);
    ids.extend(c.reduced_map.iter().flatten());
    ids.extend(c.reduced_map_dot.iter().flatten());
    ids.extend(&c.applied);
    ids.extend(c.outputs.iter().flat_map(|(_, y, yd)| [*y, *yd]));
    ids.extend(qs.mass_matrix.iter().flatten());
    ids.extend(qs.coriolis_matrix.iter().flatten());
    ids.extend(&qs.gravity);
    ids.push(qs.kinetic_energy);
    ids.push(qs.potential_energy);
    e.at(&ids, q, qd, &[])
}

fn key(s: &str) -> Value {
    Value::String(s.into())
}

fn seq(items: Vec<Value>) -> Value {
    Value::Sequence(items)
}

/// The planar model `src` with every body, force and loop closure written in spatial form.
fn as_spatial(src: &str) -> String {
    let mut doc: Value = serde_yaml::from_str(src).unwrap();
    let m = doc.as_mapping_mut().unwrap();
    for b in m.get_mut("bodies").unwrap().as_sequence_mut().unwrap() {
        let b = b.as_mapping_mut().unwrap();
        let pose = b.get("pose").unwrap().as_mapping().unwrap().clone();
        let mut step = Mapping::new();
        step.insert(key("z"), pose.get("angle").unwrap().clone());
        let mut spatial = Mapping::new();
        spatial.insert(
            key("position"),
            seq(vec![
                pose.get("x").unwrap().clone(),
                pose.get("y").unwrap().clone(),
                Value::from(0),
            ]),
        );
        spatial.insert(key("rotation"), seq(vec![Value::Mapping(step)]));
        b.insert(key("pose"), Value::Mapping(spatial));
        if let Some(Value::Sequence(c)) = b.get_mut("com") {
            c.push(Value::from(0));
        }
        // Moments about x and y never act in planar motion; they are given so the tensor is
        // physical (triangle inequality), and must not change anything.
        let moment = b.get("inertia").cloned().unwrap_or(Value::from(0));
        let mut tensor = Mapping::new();
        for k in ["xx", "yy", "zz"] {
            tensor.insert(key(k), moment.clone());
        }
        b.insert(key("inertia"), Value::Mapping(tensor));
    }
    if let Some(Value::Sequence(forces)) = m.get_mut("forces") {
        for f in forces {
            let f = f.as_mapping_mut().unwrap();
            if let Some(Value::Sequence(v)) = f.get_mut("force") {
                v.push(Value::from(0));
            }
            if let Some(t) = f.get("torque").cloned() {
                f.insert(key("torque"), seq(vec![Value::from(0), Value::from(0), t]));
            }
        }
    }
    if let Some(Value::Sequence(loops)) = m.get_mut("loops") {
        for l in loops {
            let l = l.as_mapping_mut().unwrap();
            if !l.contains_key("axes") {
                l.insert(key("axes"), seq(vec![key("x"), key("y")]));
            }
        }
    }
    serde_yaml::to_string(&doc).unwrap()
}

fn rng(seed: u64) -> impl FnMut() -> f64 {
    xorshift(seed, -3.0, 6.0)
}

fn assert_same(a: &str, b: &str, n: usize, seed: u64) {
    let mut r = rng(seed);
    for _ in 0..50 {
        let q: Vec<f64> = (0..n).map(|_| r()).collect();
        let qd: Vec<f64> = (0..n).map(|_| r()).collect();
        let (x, y) = (eval_all(a, &q, &qd), eval_all(b, &q, &qd));
        assert_eq!(x.len(), y.len());
        for (i, (u, v)) in x.iter().zip(&y).enumerate() {
            assert!(
                (u - v).abs() <= 1e-10 * (1.0 + u.abs()),
                "quantity {i}: {u} vs {v}"
            );
        }
    }
}

#[test]
fn planar_mechanisms_written_with_spatial_bodies_are_unchanged() {
    // The four-bar gets an extra force and torque so the torque path is compared too.
    let four_bar = include_str!("../../models/four_bar.yaml").replace(
        "outputs:",
        "forces:\n  - { name: load, body: coupler, point: [0.1, 0.02], force: [1.5, -2*theta2_dot], torque: 0.3*theta3 }\noutputs:",
    );
    for (name, src, n) in [
        (
            "slider_crank",
            include_str!("../../models/slider_crank.yaml").to_string(),
            2,
        ),
        (
            "quick_return",
            include_str!("../../models/quick_return.yaml").to_string(),
            3,
        ),
        (
            "toggle",
            include_str!("../../models/toggle.yaml").to_string(),
            3,
        ),
        ("four_bar", four_bar, 3),
    ] {
        let spatial = as_spatial(&src);
        assert!(spatial.contains("position"), "{name}: rewritten");
        assert_same(&src, &spatial, n, 7);
    }
}

const RSSP: &str = include_str!("../../models/rssp.yaml");

#[test]
fn rotation_steps_and_rotation_matrix_agree() {
    let steps = "rotation: [{ z: psi }, { y: -beta }]";
    assert!(RSSP.contains(steps));
    // A torque on the rod, so the base-frame angular Jacobian (not only the body-frame one
    // in M) is compared too.
    let with_torque = RSSP.replace(
        "outputs:",
        "  - { name: twist, body: rod, torque: [0.3, -0.2, 0.5*psi_dot] }\noutputs:",
    );
    assert!(with_torque.contains("twist"));
    let rssp = with_torque.as_str();
    // Rz(ψ)·Ry(−β) written out by rows.
    let matrix = rssp.replace(
        steps,
        "matrix: [[cos(psi)*cos(beta), -sin(psi), -cos(psi)*sin(beta)], [sin(psi)*cos(beta), cos(psi), -sin(psi)*sin(beta)], [sin(beta), 0, cos(beta)]]",
    );
    assert_same(rssp, &matrix, 4, 11);
}

/// Rod pose of the RSSP written out: `R = Rz(ψ)·Ry(−β)`, origin on the crank pin.
fn rod_point(q: &[f64], p: [f64; 3]) -> [f64; 3] {
    let (r, psi, beta, theta) = (0.1, q[0], q[1], q[3]);
    let (sp, cp, sb, cb) = (psi.sin(), psi.cos(), beta.sin(), beta.cos());
    let rot = [
        [cp * cb, -sp, -cp * sb],
        [sp * cb, cp, -sp * sb],
        [sb, 0.0, cb],
    ];
    let o = [r * theta.cos(), r * theta.sin(), 0.0];
    [0, 1, 2].map(|i| o[i] + (0..3).map(|j| rot[i][j] * p[j]).sum::<f64>())
}

#[test]
fn spatial_force_and_torque_map_to_their_virtual_work() {
    // A force at an off-axis rod point and a torque on the rod, both constant.
    let (pt, f, tau) = ([0.12, 0.03, -0.02], [1.5, -2.0, 0.7], [0.3, -0.4, 0.25]);
    let src = RSSP.replace(
        "  - { name: crank_bearing, body: crank, torque: [0, 0, -b1*theta_dot] }\n",
        &format!("  - {{ name: load, body: rod, point: {pt:?}, force: {f:?}, torque: {tau:?} }}\n"),
    );
    let src = src.replace(
        "  - { name: slider_damping, body: slider, force: [-c3*s_dot, 0, 0] }\n",
        "",
    );
    assert!(src.contains("name: load") && !src.contains("damping"));
    let e = Eval::new(&src);
    let applied = &e.qs.constraints.as_ref().unwrap().applied;
    let mut r = rng(3);
    for _ in 0..50 {
        let q: Vec<f64> = (0..4).map(|_| r()).collect();
        // The forces are constant: Q̇ = 0.
        let got = e.at(applied, &q, &[0.0; 4], &[]);
        for k in 0..4 {
            // δW = F·δp + τ·δφ, with δφ from the rotation's change: [δφ]× = δR Rᵀ.
            let h = 1e-6;
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[k] += h;
            qm[k] -= h;
            let dp: Vec<f64> = (0..3)
                .map(|i| (rod_point(&qp, pt)[i] - rod_point(&qm, pt)[i]) / (2.0 * h))
                .collect();
            // Rotation columns from differences of the frame's axis points.
            let axis = |q: &[f64], j: usize| {
                let mut e = [0.0; 3];
                e[j] = 1.0;
                let (a, o) = (rod_point(q, e), rod_point(q, [0.0; 3]));
                [a[0] - o[0], a[1] - o[1], a[2] - o[2]]
            };
            let rot = |q: &[f64]| [0, 1, 2].map(|j| axis(q, j)); // rot[j] = column j
            let (rp, rm, r0) = (rot(&qp), rot(&qm), rot(&q));
            // W = δR Rᵀ = Σ_j δc_j c_jᵀ
            let w = |a: usize, b: usize| {
                (0..3)
                    .map(|j| (rp[j][a] - rm[j][a]) / (2.0 * h) * r0[j][b])
                    .sum::<f64>()
            };
            let dphi = [w(2, 1), w(0, 2), w(1, 0)];
            let want: f64 = (0..3).map(|i| f[i] * dp[i] + tau[i] * dphi[i]).sum();
            assert!(
                (got[k] - want).abs() < 1e-7,
                "Q_A[{k}] = {} vs virtual work {want}",
                got[k]
            );
        }
    }
}
