//! Closed-chain mechanisms from first principles (pose bodies, energies, constraints).

use super::algebra::{self, Sym3, M3, V3};
use super::bodies::{expr3, Inputs};
use super::christoffel::christoffel;
use super::constraints::{constraint_quantities, constraint_rows, reduced_dynamics};
use super::partials::gradient;
use super::pose_body::PoseKinematics;
use super::Quantities;
use crate::expr::{Differentiator, Graph, Id};
use crate::model::{Mechanism, Model};

/// A closed-chain mechanism from first principles: `T = Σ ½ (m |ṗ_c|² + ω_bᵀ I ω_b)`, so
/// `M = Σ (m J_cᵀ J_c + J_ωᵀ I J_ω)` with the Jacobians of each body's centre of mass and its
/// body-frame angular Jacobian; `V = −Σ m g·p_c`, `G = ∂V/∂Q`; Christoffel `C` from `M`; and
/// the constraints (explicit, then the loop closures' rows).
pub(super) fn derive_mechanism(
    model: &Model,
    mech: &Mechanism,
    g: &mut Graph,
    inp: &Inputs,
) -> Quantities {
    let n = model.dof();
    let mut dm = Differentiator::new();
    let grav = expr3(g, &model.gravity, &inp.params);
    let z = g.zero();
    let mut mass_matrix = vec![vec![z; n]; n];
    let mut ke_terms = Vec::new();
    let mut pe_terms = Vec::new();
    let kin: Vec<PoseKinematics> = mech
        .bodies
        .iter()
        .map(|b| PoseKinematics::new(g, &mut dm, b, inp))
        .collect();
    for (b, k) in mech.bodies.iter().zip(&kin) {
        let m = b.mass.to_dag(g, &inp.params);
        let inertia: Sym3 = b.inertia.clone().map(|e| e.to_dag(g, &inp.params));
        let com = expr3(g, &b.com, &inp.params);
        let pc = k.point(g, com);
        let jc: [Vec<Id>; 3] = pc.map(|x| gradient(g, &mut dm, x, n));
        let col = |i: usize| [jc[0][i], jc[1][i], jc[2][i]];
        let iw: Vec<V3> = k
            .omega_body
            .iter()
            .map(|&w| algebra::sym_mul_v(g, &inertia, w))
            .collect();
        for i in 0..n {
            for j in 0..=i {
                let lin = algebra::dot(g, &col(i), &col(j));
                let rot = algebra::dot(g, &k.omega_body[i], &iw[j]);
                let ml = g.mul(m, lin);
                let t = g.add(ml, rot);
                mass_matrix[i][j] = g.add(mass_matrix[i][j], t);
                mass_matrix[j][i] = mass_matrix[i][j];
            }
        }
        let v = jc.clone().map(|jr| algebra::dot(g, &jr, &inp.qd));
        let mut w = algebra::zero3(g);
        for (wk, &qd) in k.omega_body.iter().zip(&inp.qd) {
            let t = algebra::scale(g, *wk, qd);
            w = algebra::add(g, w, t);
        }
        let v2 = algebra::dot(g, &v, &v);
        let iw_all = algebra::sym_mul_v(g, &inertia, w);
        let w2 = algebra::dot(g, &w, &iw_all);
        ke_terms.push((g.mul(m, v2), 0.5));
        ke_terms.push((w2, 0.5));
        let gp = algebra::dot(g, &grav, &pc);
        pe_terms.push((g.mul(m, gp), -1.0));
    }
    let kinetic_energy = g.sum_terms(0.0, ke_terms);
    let potential_energy = g.sum_terms(0.0, pe_terms);
    let gravity = gradient(g, &mut dm, potential_energy, n);
    let (mass_matrix_dot, coriolis_matrix) = christoffel(g, &mass_matrix, inp, &mut dm);
    let coriolis_vector: Vec<Id> = coriolis_matrix
        .iter()
        .map(|row| algebra::dot(g, row, &inp.qd))
        .collect();
    let inverse_dynamics: Vec<Id> = (0..n)
        .map(|i| {
            let mq = algebra::dot(g, &mass_matrix[i], &inp.qdd);
            g.sum(&[mq, coriolis_vector[i], gravity[i]])
        })
        .collect();
    let placed: Vec<(M3, V3)> = kin.iter().map(|k| (k.rotation, k.origin)).collect();
    let phi = constraint_rows(g, inp, mech, &placed);
    let mut cq = constraint_quantities(g, &mut dm, inp, mech, phi, &kin);
    reduced_dynamics(g, &mut cq, &mass_matrix, &coriolis_matrix, &gravity);
    Quantities {
        dof: n,
        mass_matrix,
        mass_matrix_dot,
        coriolis_matrix,
        coriolis_vector,
        gravity,
        friction: vec![z; n],
        inverse_dynamics,
        kinetic_energy,
        potential_energy,
        frames: Vec::new(),
        tasks: Vec::new(),
        constraints: Some(cq),
        // Not a joint tree: the numeric default of `ForwardDynamics`.
        forward_dynamics: None,
    }
}
