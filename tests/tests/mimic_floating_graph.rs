//! Mimic joints on a floating base (issue 13), on the symbolic graph: random floating trees
//! (revolute and prismatic joints on the trunk and on each other, tilted origins and axes, mimic
//! joints of earlier or later joints with random multipliers and offsets, friction on every
//! joint) derived by `dynamics::derive` and evaluated on the DAG, against the free-flyer oracle
//! reduced numerically by its own `L = diag(I₆, A)` (`iqv_tests::oracle_mimic::FloatingReduced`,
//! which shares nothing with the generator): `M`, `G`, `C v`, `F`, `τ`, both energies, the
//! Coriolis matrix (`C·v = C v`, `Ṁ − 2C` skew, `Ṁ` against central differences of the
//! oracle's `M_r`), link-frame poses and world-aligned Jacobians; the generated forward
//! dynamics (`LᵀDL` on `M_r`'s elimination tree) against the oracle's reduced one at random
//! `τ`, its pivots positive, and its `M_r⁻¹` against the oracle's `M_r` (`M_r⁻¹ M_r = I`).

use iqv_compiler::dynamics::{derive, Options, Quantities};
use iqv_compiler::expr::{Graph, Id, Sym};
use iqv_runtime::nalgebra::{SMatrix, SVector};
use iqv_tests::oracle_mimic::FloatingReduced;
use iqv_tests::rng::Rng;

const STATES: usize = 12;
const REL: f64 = 1e-9;

fn v3(rng: &mut Rng, lo: f64, hi: f64) -> String {
    let x: Vec<String> = (0..3)
        .map(|_| format!("{:?}", rng.uniform(lo, hi)))
        .collect();
    format!("[{}]", x.join(", "))
}

/// Principal-ish moments in `[lo, 1.9 lo]` (so the triangle inequality holds) and small
/// products.
fn inertia(rng: &mut Rng, lo: f64) -> String {
    let d: Vec<f64> = (0..3).map(|_| lo * rng.uniform(1.0, 1.9)).collect();
    let o = |rng: &mut Rng| rng.uniform(-0.05, 0.05) * lo;
    format!(
        "{{ xx: {:?}, yy: {:?}, zz: {:?}, xy: {:?}, xz: {:?}, yz: {:?} }}",
        d[0],
        d[1],
        d[2],
        o(rng),
        o(rng),
        o(rng)
    )
}

/// A floating tree of `nj` joints of which `nm` mimic an independent joint.
fn random_model(rng: &mut Rng, nj: usize, nm: usize) -> String {
    let mut mimic: Vec<bool> = vec![false; nj];
    while mimic.iter().filter(|&&m| m).count() < nm {
        mimic[rng.next_u64() as usize % nj] = true;
    }
    let masters: Vec<usize> = (0..nj).filter(|&j| !mimic[j]).collect();
    let mut y = format!(
        "name: rand\nbase: floating\ngravity: [{:?}, {:?}, -9.81]\nlinks:\n  - {{ name: trunk, joint: base, mass: {:?}, com: {}, inertia: {} }}\n",
        rng.uniform(-0.5, 0.5),
        rng.uniform(-0.5, 0.5),
        rng.uniform(2.0, 6.0),
        v3(rng, -0.05, 0.05),
        inertia(rng, 0.05)
    );
    for j in 0..nj {
        y += &format!(
            "  - {{ name: l{j}, joint: j{j}, mass: {:?}, com: {}, inertia: {} }}\n",
            rng.uniform(0.2, 1.5),
            v3(rng, -0.1, 0.1),
            inertia(rng, 0.004)
        );
    }
    y += "joints:\n";
    for j in 0..nj {
        let parent = if j == 0 || rng.next_f64() < 0.3 {
            "trunk".to_string()
        } else {
            format!("l{}", rng.next_u64() as usize % j)
        };
        let kind = if rng.next_f64() < 0.25 {
            "prismatic"
        } else {
            "revolute"
        };
        let axis: Vec<f64> = (0..3).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let norm = axis.iter().map(|a| a * a).sum::<f64>().sqrt();
        let axis: Vec<String> = axis.iter().map(|a| format!("{:?}", a / norm)).collect();
        y += &format!(
            "  - {{ name: j{j}, type: {kind}, parent: {parent}, origin: {{ xyz: {}, rpy: {} }}, axis: [{}]",
            v3(rng, -0.3, 0.3),
            v3(rng, -1.0, 1.0),
            axis.join(", ")
        );
        if mimic[j] {
            let m = masters[rng.next_u64() as usize % masters.len()];
            let sign = if rng.next_f64() < 0.5 { -1.0 } else { 1.0 };
            y += &format!(
                ", mimic: {{ joint: j{m}, multiplier: {:?}, offset: {:?} }}",
                sign * rng.uniform(0.3, 2.0),
                rng.uniform(-0.5, 0.5)
            );
        }
        y += " }\n";
    }
    let list = |rng: &mut Rng, hi: f64| -> String {
        let x: Vec<String> = (0..nj)
            .map(|_| format!("{:?}", rng.uniform(0.0, hi)))
            .collect();
        x.join(", ")
    };
    y += &format!(
        "friction:\n  viscous: [{}]\n  coulomb: [{}]\n",
        list(rng, 0.3),
        list(rng, 0.05)
    );
    y
}

/// Worst relative errors per quantity, over all trees and states.
#[derive(Default)]
struct Worst(Vec<(&'static str, f64)>);

impl Worst {
    fn check<const R: usize, const C: usize>(
        &mut self,
        what: &'static str,
        got: &SMatrix<f64, R, C>,
        want: &SMatrix<f64, R, C>,
        scale: f64,
        tol: f64,
        yaml: &str,
    ) {
        let err = (got - want).amax() / (1.0 + scale);
        assert!(
            err <= tol,
            "{what}: relative error {err:e}\ngenerated {got}oracle {want}model:\n{yaml}"
        );
        match self.0.iter_mut().find(|(w, _)| *w == what) {
            Some((_, e)) => *e = e.max(err),
            None => self.0.push((what, err)),
        }
    }
}

fn mat<const R: usize, const C: usize>(vals: &[f64]) -> SMatrix<f64, R, C> {
    SMatrix::<f64, R, C>::from_row_slice(vals)
}

fn flat(rows: &[Vec<Id>]) -> Vec<Id> {
    rows.iter().flatten().copied().collect()
}

/// `trees` random trees of `NJ` joints of which `NJ − (NV − 6)` are mimic joints.
fn check<const NJ: usize, const NVF: usize, const NQF: usize, const NV: usize, const NQ: usize>(
    seed: u64,
    trees: usize,
) -> Worst {
    let mut worst = Worst::default();
    let mut rng = Rng::new(seed);
    for _ in 0..trees {
        let yaml = random_model(&mut rng, NJ, NJ + 6 - NV);
        let (model, _) = iqv_compiler::load_model_str("rand.yaml", &yaml)
            .unwrap_or_else(|e| panic!("{e}\n{yaml}"));
        let o = FloatingReduced::<NVF, NQF, NV, NQ>::new(&model.numeric(None))
            .unwrap_or_else(|e| panic!("{e}\n{yaml}"));
        let params = model.defaults();
        let mut g = Graph::new();
        let opts = Options {
            forward_dynamics: true,
            ..Default::default()
        };
        let qs: Quantities = derive(&model, &mut g, &opts);
        assert_eq!(qs.dof, NV);
        let fd = qs
            .forward_dynamics
            .as_ref()
            .expect("generated forward dynamics with mimic joints");
        for _ in 0..STATES {
            let mut q: SVector<f64, NQ> = rng.svector(-1.5, 1.5);
            let n = q.fixed_rows::<4>(3).norm();
            for i in 3..7 {
                q[i] /= n;
            }
            let v: SVector<f64, NV> = rng.svector(-1.0, 1.0);
            let vd: SVector<f64, NV> = rng.svector(-2.0, 2.0);
            let tau_in: SVector<f64, NV> = rng.svector(-5.0, 5.0);
            let ev = |ids: &[Id]| -> Vec<f64> {
                g.eval(ids, &|s| match s {
                    Sym::Param(i) => params[i as usize],
                    Sym::Q(i) => q[i as usize],
                    Sym::Qd(i) => v[i as usize],
                    Sym::Qdd(i) => vd[i as usize],
                    Sym::Input(i) => tau_in[i as usize],
                    other => panic!("unexpected symbol {other:?}"),
                })
            };
            let vec = |ids: &[Id]| SVector::<f64, NV>::from_vec(ev(ids));
            let m: SMatrix<f64, NV, NV> = mat(&ev(&flat(&qs.mass_matrix)));
            let mo = o.mass_matrix(&q);
            worst.check("M", &m, &mo, mo.amax(), REL, &yaml);
            let gr = o.gravity(&q);
            worst.check("G", &vec(&qs.gravity), &gr, gr.amax(), REL, &yaml);
            let cv = o.coriolis(&q, &v);
            worst.check("C v", &vec(&qs.coriolis_vector), &cv, cv.amax(), REL, &yaml);
            let f = o.friction(&v);
            worst.check("F", &vec(&qs.friction), &f, f.amax(), REL, &yaml);
            let tau = o.inverse_dynamics(&q, &v, &vd) + f;
            let scale = (mo * vd).amax() + cv.amax() + gr.amax() + f.amax();
            worst.check("tau", &vec(&qs.inverse_dynamics), &tau, scale, REL, &yaml);
            // Forward dynamics: the oracle's v̇ at τ_in, and M_r v̇ + C v + G + F = τ_in.
            let vd_fd = vec(&fd.qdd);
            let vd_o = o
                .forward_dynamics(&q, &v, &tau_in)
                .unwrap_or_else(|| panic!("oracle M_r not positive definite\n{yaml}"));
            worst.check("FD v̇", &vd_fd, &vd_o, vd_o.amax(), REL, &yaml);
            let res = mo * vd_fd + cv + gr + f;
            let scale = tau_in.amax() + cv.amax() + gr.amax() + f.amax();
            worst.check("FD residual", &res, &tau_in, scale, 1e-10, &yaml);
            for p in ev(&fd.pivots.iter().map(|p| p.1).collect::<Vec<_>>()) {
                assert!(p > 0.0 && p.is_finite(), "pivot {p}\n{yaml}");
            }
            let inv: SMatrix<f64, NV, NV> = mat(&ev(&flat(&fd.inverse_mass_matrix)));
            let eye = SMatrix::<f64, NV, NV>::identity();
            worst.check("M⁻¹ M", &(inv * mo), &eye, 0.0, 1e-10, &yaml);
            let e = ev(&[qs.kinetic_energy, qs.potential_energy]);
            let (t, pe) = (o.kinetic_energy(&q, &v), o.potential_energy(&q));
            let one = |x: f64| SMatrix::<f64, 1, 1>::new(x);
            worst.check("T", &one(e[0]), &one(t), t.abs(), REL, &yaml);
            worst.check("V", &one(e[1]), &one(pe), pe.abs(), REL, &yaml);
            // The Coriolis matrix: C·v = C v; Ṁ − 2C skew; Ṁ = dM_r/dt along the joint
            // coordinates (M does not depend on the base pose).
            let c: SMatrix<f64, NV, NV> = mat(&ev(&flat(&qs.coriolis_matrix)));
            let md: SMatrix<f64, NV, NV> = mat(&ev(&flat(&qs.mass_matrix_dot)));
            worst.check("C·v", &(c * v), &cv, cv.amax(), REL, &yaml);
            let n = md - c * 2.0;
            let zero = SMatrix::<f64, NV, NV>::zeros();
            worst.check(
                "Ṁ − 2C skew",
                &(n + n.transpose()),
                &zero,
                md.amax(),
                REL,
                &yaml,
            );
            let h = 1e-6;
            let mut qdot = SVector::<f64, NQ>::zeros();
            for k in 6..NV {
                qdot[k + 1] = v[k];
            }
            let fd = (o.mass_matrix(&(q + qdot * h)) - o.mass_matrix(&(q - qdot * h))) / (2.0 * h);
            worst.check("Ṁ (finite differences)", &md, &fd, fd.amax(), 1e-7, &yaml);
            // Link frames: world poses and Jacobians over v_r.
            let poses = o.body_poses(&q);
            let jacs = o.body_jacobians(&q);
            for j in 0..NJ {
                let fr = &qs.frames[j];
                let r: SMatrix<f64, 3, 3> = mat(&ev(&flat(&fr.rotation.map(|r| r.to_vec()))));
                let p = SVector::<f64, 3>::from_vec(ev(&fr.position));
                let (ro, po) = poses[1 + j];
                worst.check("frame rotation", &r, &ro, 1.0, REL, &yaml);
                worst.check("frame position", &p, &po, po.amax(), REL, &yaml);
                let jac: SMatrix<f64, 6, NV> = mat(&ev(&flat(&fr.jacobian)));
                let jo = jacs[1 + j];
                worst.check("frame Jacobian", &jac, &jo, jo.amax(), REL, &yaml);
            }
        }
    }
    worst
}

fn report(w: &Worst, what: &str) {
    for (q, e) in &w.0 {
        println!("{what}: {q}: worst relative error {e:.1e}");
    }
}

/// Ten trees of six joints, two of them mimic joints (120 states).
#[test]
fn random_floating_trees_with_two_mimic_joints() {
    let w = check::<6, 12, 13, 10, 11>(0x13_f1, 10);
    report(&w, "6 joints, 4 coordinates");
}

/// Five trees of five joints, three of them mimic joints: several joints may follow one (60
/// states).
#[test]
fn random_floating_trees_with_three_mimic_joints() {
    let w = check::<5, 11, 12, 8, 9>(0x13_f2, 5);
    report(&w, "5 joints, 2 coordinates");
}
