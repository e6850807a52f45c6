//! A loop-closure declaration and the equivalent explicit constraints give the same generated
//! quantities (evaluated on the DAG at random states).

mod common;

use common::{xorshift, Eval};
use iqv_compiler::expr::Id;

const LOOP: &str = include_str!("../../models/four_bar.yaml");

fn explicit() -> String {
    LOOP.replace(
        "loops:\n  - a: { body: coupler, point: [b, 0] }\n    b: { body: rocker, point: [c, 0] }\n",
        "constraints:\n  - a*cos(theta2) + b*cos(theta3) - d - c*cos(theta4)\n  - a*sin(theta2) + b*sin(theta3) - c*sin(theta4)\n",
    )
}

fn eval_all(src: &str, q: &[f64], qd: &[f64]) -> Vec<f64> {
    let e = Eval::new(src);
    let c = e.qs.constraints.as_ref().unwrap();
    let mut ids: Vec<Id> = c.phi.clone();
    ids.extend(c.jacobian.iter().flatten());
    ids.extend(&c.bias);
    ids.extend(c.reduced_map.iter().flatten());
    ids.extend(c.reduced_map_dot.iter().flatten());
    ids.extend(e.qs.mass_matrix.iter().flatten());
    ids.extend(&e.qs.gravity);
    e.at(&ids, q, qd, &[])
}

#[test]
fn loop_closure_equals_explicit_constraints() {
    let explicit = explicit();
    assert_ne!(explicit, LOOP, "the replacement must have happened");
    let mut r = xorshift(0x5eed, -3.0, 6.0);
    for _ in 0..100 {
        let q = [r(), r(), r()];
        let qd = [r(), r(), r()];
        let a = eval_all(LOOP, &q, &qd);
        let b = eval_all(&explicit, &q, &qd);
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() <= 1e-9 * (1.0 + x.abs()), "{x} vs {y}");
        }
    }
}

#[test]
fn coulomb_friction_as_sign_or_smooth_tanh() {
    // A Coulomb force on the slider, written with `sign` and with the smooth `tanh`.
    let base = include_str!("../../models/slider_crank.yaml");
    let old = "  - { name: external, body: slider, force: [fe, 0] }\n";
    assert!(base.contains(old));
    let applied = |force: &str, q: &[f64], qd: &[f64]| -> Vec<f64> {
        let src = base.replace(
            old,
            &format!("  - {{ name: coulomb, body: slider, force: [\"{force}\", 0] }}\n"),
        );
        let e = Eval::new(&src);
        e.at(&e.qs.constraints.as_ref().unwrap().applied, q, qd, &[])
    };
    // Slider x_B = r cos θ + l cos φ: ẋ_B = −r sin θ θ̇ − l sin φ φ̇, ∂x_B/∂(φ, θ) = (−l sin φ, −r sin θ).
    let (q, qd): ([f64; 2], [f64; 2]) = ([0.3, 2.0], [0.4, -1.5]);
    let (r, l) = (0.1, 0.305);
    let xd = -r * q[1].sin() * qd[1] - l * q[0].sin() * qd[0];
    let xb_dot = "(-r*sin(theta)*theta_dot - l*sin(phi)*phi_dot)";
    let hard = applied(&format!("-2*sign{xb_dot}"), &q, &qd);
    let smooth = applied(&format!("-2*tanh({xb_dot}/0.001)"), &q, &qd);
    let want = -2.0 * xd.signum();
    let dxdq = [-l * q[0].sin(), -r * q[1].sin()];
    for j in 0..2 {
        let w = want * dxdq[j];
        assert!((hard[j] - w).abs() < 1e-12, "{} vs {w}", hard[j]);
    }
    assert!((smooth[0] - hard[0]).abs() < 1e-9 && (smooth[1] - hard[1]).abs() < 1e-9);
    // At rest `sign` gives no force (sign(0) = 0), the smooth form none either.
    let rest = applied(&format!("-2*sign{xb_dot}"), &q, &[0.0, 0.0]);
    assert_eq!(rest, vec![0.0, 0.0]);
}
