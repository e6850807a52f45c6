//! Identities between the symbolic quantities, evaluated numerically on the DAG: they tie the
//! Newton–Euler, composite-rigid-body and Christoffel derivations to each other. (The
//! independent numeric oracle in `tests/` checks them against separately written algorithms.)

mod common;

use common::{xorshift, Eval};

const SPATIAL: &str = r#"
name: spatial4
gravity: [0.3, -0.2, -9.81]
parameters: { l1: 0.4, l2: 0.7, m1: 3.0, m2: 2.0, m3: 1.2, m4: 0.7, a: 0.3 }
joints:
  - { name: q1, type: revolute, dh: { d: l1, alpha: pi/2, theta: 0.1 } }
  - { name: q2, type: revolute, mdh: { a: l2, alpha: -pi/3 } }
  - { name: q3, type: prismatic, origin: { xyz: [0.1, 0.2, 0.05], rpy: [0.3, -0.4, 0.5] }, axis: [0.6, 0, 0.8], offset: 0.2 }
  - { name: q4, type: revolute, parent: link2, origin: { xyz: [0, a, 0], rpy: [1.0, 0, 0] }, axis: [0, 0.6, 0.8] }
links:
  - { name: link1, joint: q1, mass: m1, com: [0.01, -0.1, 0.02], inertia: { xx: 0.05, yy: 0.04, zz: 0.03, xy: 0.001, xz: -0.002, yz: 0.003 } }
  - { name: link2, joint: q2, mass: m2, com: [0.2, 0.01, -0.03], inertia: { xx: 0.02, yy: 0.06, zz: 0.05, xz: 0.004 } }
  - { name: link3, joint: q3, mass: m3, com: [0.0, 0.05, 0.1], inertia: { xx: 0.01, yy: 0.012, zz: 0.009 } }
  - { name: link4, joint: q4, mass: m4, com: [0.05, 0.0, 0.02], inertia: { xx: 0.003, yy: 0.004, zz: 0.005, xy: 0.0005 } }
friction: { viscous: [0.1, 0.2, 0.3, 0.4], coulomb: [0.5, 0.0, 0.1, 0.0] }
"#;

fn states(n: usize, count: usize) -> Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let mut r = xorshift(0x9e3779b97f4a7c15, -2.0, 4.0);
    (0..count)
        .map(|_| {
            let q = (0..n).map(|_| r()).collect();
            let qd = (0..n).map(|_| r()).collect();
            let qdd = (0..n).map(|_| r()).collect();
            (q, qd, qdd)
        })
        .collect()
}

#[test]
fn newton_euler_crba_and_christoffel_agree() {
    let e = Eval::new(SPATIAL);
    let n = e.qs.dof;
    let zero = vec![0.0; n];
    for (q, qd, qdd) in states(n, 50) {
        let m = e.mat(&e.qs.mass_matrix, &q, &qd);
        let gvec = e.at(&e.qs.gravity, &q, &zero, &zero);
        let cqd = e.at(&e.qs.coriolis_vector, &q, &qd, &zero);
        let fr = e.at(&e.qs.friction, &q, &qd, &zero);
        let tau = e.at(&e.qs.inverse_dynamics, &q, &qd, &qdd);
        let c = e.mat(&e.qs.coriolis_matrix, &q, &qd);
        let md = e.mat(&e.qs.mass_matrix_dot, &q, &qd);
        for i in 0..n {
            let mqdd: f64 = (0..n).map(|j| m[i][j] * qdd[j]).sum();
            let want = mqdd + cqd[i] + gvec[i] + fr[i];
            assert!(
                (tau[i] - want).abs() < 1e-9 * (1.0 + want.abs()),
                "tau[{i}] {} vs {want}",
                tau[i]
            );
            let cq: f64 = (0..n).map(|j| c[i][j] * qd[j]).sum();
            assert!(
                (cq - cqd[i]).abs() < 1e-9 * (1.0 + cqd[i].abs()),
                "C qd [{i}] {cq} vs {}",
                cqd[i]
            );
            for j in 0..n {
                assert_eq!(m[i][j], m[j][i]);
                let skew = md[i][j] - 2.0 * c[i][j] + md[j][i] - 2.0 * c[j][i];
                assert!(skew.abs() < 1e-9, "Mdot - 2C not skew at ({i},{j}): {skew}");
            }
        }
        let ke = e.at(&[e.qs.kinetic_energy], &q, &qd, &zero)[0];
        let quad: f64 = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .map(|(i, j)| 0.5 * qd[i] * m[i][j] * qd[j])
            .sum();
        assert!(
            (ke - quad).abs() < 1e-9 * (1.0 + ke.abs()),
            "KE {ke} vs {quad}"
        );
        // dV/dq = G by central differences
        let h = 1e-6;
        for k in 0..n {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[k] += h;
            qm[k] -= h;
            let vp = e.at(&[e.qs.potential_energy], &qp, &zero, &zero)[0];
            let vm = e.at(&[e.qs.potential_energy], &qm, &zero, &zero)[0];
            let dv = (vp - vm) / (2.0 * h);
            assert!(
                (dv - gvec[k]).abs() < 1e-6 * (1.0 + dv.abs()),
                "dV/dq{k} {dv} vs G {}",
                gvec[k]
            );
        }
    }
}

#[test]
fn planar_two_link_matches_textbook() {
    let src = r#"
name: planar2
gravity: [0, -9.81, 0]
parameters: { l1: 1.0, l2: 0.8, m1: 2.0, m2: 1.5, i1: 0.1, i2: 0.08 }
joints:
  - { name: q1, type: revolute, dh: { a: l1 } }
  - { name: q2, type: revolute, dh: { a: l2 } }
links:
  - { name: link1, joint: q1, mass: m1, com: [-0.5, 0, 0], inertia: { xx: 0.01, yy: i1, zz: i1 } }
  - { name: link2, joint: q2, mass: m2, com: [-0.4, 0, 0], inertia: { xx: 0.01, yy: i2, zz: i2 } }
"#;
    let e = Eval::new(src);
    let (l1, lc1, lc2, m1, m2, i1, i2) = (1.0, 0.5, 0.4, 2.0, 1.5, 0.1, 0.08);
    for (q, qd, _) in states(2, 20) {
        let m = e.mat(&e.qs.mass_matrix, &q, &qd);
        let c2 = q[1].cos();
        let m11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i1 + i2;
        let m12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
        let m22 = m2 * lc2 * lc2 + i2;
        for (got, want) in [(m[0][0], m11), (m[0][1], m12), (m[1][1], m22)] {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
        let gv = e.at(&e.qs.gravity, &q, &[0.0; 2], &[0.0; 2]);
        let g = 9.81;
        let g1 = (m1 * lc1 + m2 * l1) * g * q[0].cos() + m2 * lc2 * g * (q[0] + q[1]).cos();
        let g2 = m2 * lc2 * g * (q[0] + q[1]).cos();
        assert!(
            (gv[0] - g1).abs() < 1e-12 && (gv[1] - g2).abs() < 1e-12,
            "{gv:?} vs {g1} {g2}"
        );
    }
}
