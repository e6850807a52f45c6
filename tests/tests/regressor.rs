//! Issue 12: the regressors against the independent numeric oracle (`iqv_tests::oracle`).
//!
//! DAG level, for every bundled joint-tree model and a friction fixture: the derived `Y`, `Y_b`
//! (Slotine–Li form), `C q̇ + G` and energy regressors, evaluated with `expr::eval` at 100 random
//! states and random standard parameters (each link's mass, centre of mass and inertia
//! perturbed, so every column is exercised, not only the model's values) against the oracle's
//! Newton–Euler of the same perturbed model; the rank of `Y_b` stacked over random states is `b`.
//! Compiled: the generated puma560 and panda through the runtime traits, against the generated
//! `M`, `C`, `G`, `F` and τ, and `from_standard_parameters` round trips.

use iqv_compiler::dynamics::regressor::{derive, Regressors};
use iqv_compiler::expr::{Id, Sym};
use iqv_compiler::model::{Model, NumericModel};
use iqv_models::{panda::Panda, puma560::Puma560};
use iqv_runtime::codegen::NonPhysicalKind;
use iqv_runtime::nalgebra::{DMatrix, SMatrix, SVector};
use iqv_runtime::{BaseRegressor, CoriolisMatrix, Dynamics, StandardRegressor};
use iqv_tests::oracle::Oracle;
use iqv_tests::rng::Rng;
use iqv_tests::workspace_root;

const STATES: usize = 100;
const REL: f64 = 1e-9;

/// The README's example: standard DH, a URDF-placed prismatic joint, friction.
const FRICTION_FIXTURE: &str = r#"
name: fixture
parameters: { l1: 0.5, l2: 0.8, m1: 10.0, m2: 8.0, m3: 4.0, fv: 2.0 }
joints:
  - { name: theta1, type: revolute, dh: { a: 0, alpha: pi/2, d: l1, theta: 0 } }
  - { name: theta2, type: revolute, dh: { a: l2, alpha: 0 } }
  - name: wrist
    type: prismatic
    origin: { xyz: [0, 0, 0.1], rpy: [0, pi/2, 0] }
    axis: [0, 0, 1]
    offset: 0.05
links:
  - { name: link1, joint: theta1, mass: m1, com: [0, -0.1, 0], inertia: { xx: 0.3, yy: 0.5, zz: 0.25, xz: 0.02 } }
  - { name: link2, joint: theta2, mass: m2, com: [-0.4, 0, 0], inertia: { xx: 0.1, yy: 0.6, zz: 0.6 } }
  - { name: tool, joint: wrist, mass: m3, com: [0, 0, 0.05], inertia: { xx: 0.02, yy: 0.02, zz: 0.01 } }
friction:
  viscous: [fv, fv, 10]
  coulomb: [0.5, 0.5, 0]
"#;

/// The ten standard parameters of a link (mass, centre of mass, inertia about it).
fn standard_of(m: f64, c: [f64; 3], i: [[f64; 3]; 3]) -> [f64; 10] {
    let cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
    let io = |a: usize, b: usize| i[a][b] + m * (if a == b { cc } else { 0.0 } - c[a] * c[b]);
    [
        m,
        m * c[0],
        m * c[1],
        m * c[2],
        io(0, 0),
        io(0, 1),
        io(1, 1),
        io(0, 2),
        io(1, 2),
        io(2, 2),
    ]
}

/// A random perturbation of the model's links and friction, and its `π`.
fn perturbed(model: &Model, rng: &mut Rng, has_friction: bool) -> (NumericModel, Vec<f64>) {
    let mut nm = model.numeric(None);
    let mut pi = Vec::new();
    for (j, joint) in nm.joints.iter_mut().enumerate() {
        if model.joints[j].link.is_none() {
            continue;
        }
        let l = &mut joint.link;
        l.mass = rng.uniform(0.5, 3.0);
        for k in 0..3 {
            l.com[k] = rng.uniform(-0.3, 0.3);
        }
        let mut i = [[0.0; 3]; 3];
        for a in 0..3 {
            for b in a..3 {
                let v = if a == b {
                    rng.uniform(0.05, 0.4)
                } else {
                    rng.uniform(-0.02, 0.02)
                };
                i[a][b] = v;
                i[b][a] = v;
            }
        }
        l.inertia = i;
        pi.extend(standard_of(l.mass, l.com, l.inertia));
    }
    if has_friction {
        for j in nm.joints.iter_mut() {
            j.viscous = rng.uniform(0.0, 3.0);
            j.coulomb = rng.uniform(0.0, 1.0);
        }
        pi.extend(nm.joints.iter().map(|j| j.viscous));
        pi.extend(nm.joints.iter().map(|j| j.coulomb));
    }
    (nm, pi)
}

#[derive(Clone, Copy)]
struct Env<'a> {
    params: &'a [f64],
    pi: &'a [f64],
    q: &'a [f64],
    qd: &'a [f64],
    qdd: &'a [f64],
    qd_r: &'a [f64],
}

fn eval(r: &Regressors, roots: &[Id], e: &Env<'_>) -> Vec<f64> {
    let start = r.pi_start as usize;
    r.graph.eval(roots, &|s| match s {
        Sym::Param(i) if (i as usize) < start => e.params[i as usize],
        Sym::Param(i) => e.pi[i as usize - start],
        Sym::Q(i) => e.q[i as usize],
        Sym::Qd(i) => e.qd[i as usize],
        Sym::Qdd(i) => e.qdd[i as usize],
        Sym::Input(i) => e.qd_r[i as usize],
        Sym::Prepared(_) => panic!("no prepared values in the regressor graph"),
    })
}

fn mat_times(m: &[Vec<Id>], r: &Regressors, e: &Env<'_>, x: &[f64]) -> Vec<f64> {
    m.iter()
        .map(|row| {
            let v = eval(r, row, e);
            v.iter().zip(x).map(|(a, b)| a * b).sum()
        })
        .collect()
}

fn close(what: &str, a: &[f64], b: &[f64]) {
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for (x, y) in a.iter().zip(b) {
        assert!(
            (x - y).abs() <= REL * (1.0 + scale),
            "{what}: {a:?} vs oracle {b:?}"
        );
    }
}

fn rank(rows: &[Vec<f64>]) -> usize {
    let (m, n) = (rows.len(), rows[0].len());
    let a = DMatrix::from_fn(m, n, |i, j| rows[i][j]);
    // Columns scaled to unit norm, so the rank does not depend on the parameters' units.
    let mut a = a;
    for mut c in a.column_iter_mut() {
        let nrm = c.norm();
        if nrm > 0.0 {
            c /= nrm;
        }
    }
    let s = a.singular_values();
    let tol = s.max() * 1e-9;
    s.iter().filter(|&&x| x > tol).count()
}

/// Everything at the DAG level for one model with `N` joints; returns `(p, b)`.
fn check_dag<const N: usize>(model: &Model) -> (usize, usize) {
    let r = derive(model, false).expect("a joint tree");
    let has_friction =
        r.standard_values.len() > 10 * model.joints.iter().filter(|j| j.link.is_some()).count();
    let defaults: Vec<f64> = model.params.iter().map(|p| p.default).collect();
    let mut rng = Rng::new(0x12 ^ model.name.len() as u64);
    let mut stacked = Vec::new();
    for s in 0..STATES {
        let (nm, pi) = perturbed(model, &mut rng, has_friction);
        let ora = Oracle::<N>::new(&nm).unwrap();
        let (q, qd, qdd) = rng.state::<N>();
        let qd_r = rng.svector::<N>(-2.0, 2.0);
        let e = Env {
            params: &defaults,
            pi: &pi,
            q: q.as_slice(),
            qd: qd.as_slice(),
            qdd: qdd.as_slice(),
            qd_r: qd_r.as_slice(),
        };
        let tau = ora.inverse_dynamics(&q, &qd, &qdd) + ora.friction(&qd);
        close("Y π", &mat_times(&r.standard, &r, &e, &pi), tau.as_slice());
        // π(p) is the model's own vector.
        if s == 0 {
            let (_, own) = perturbed_none(model, has_friction);
            close("π(p)", &eval(&r, &r.standard_values, &e), &own);
        }
        let values: Vec<Id> = r.base.iter().map(|b| b.value).collect();
        let pib = eval(&r, &values, &e);
        // Y_b(q, q̇, q̇, q̈) π_b = τ
        let same = Env {
            qd_r: qd.as_slice(),
            ..e
        };
        close(
            "Y_b π_b",
            &mat_times(&r.base_regressor, &r, &same, &pib),
            tau.as_slice(),
        );
        // Slotine–Li: M q̈_r + Γ(q̇, q̇_r) + G + F, Γ by polarization of the oracle's C(q, v) v.
        let e = Env {
            qdd: qdd.as_slice(),
            ..same
        };
        let e = Env {
            qd_r: qd_r.as_slice(),
            ..e
        };
        let gamma = ora.coriolis(&q, &((qd + qd_r) * 0.5)) - ora.coriolis(&q, &((qd - qd_r) * 0.5));
        let want = ora.mass_matrix(&q) * qdd + gamma + ora.gravity(&q) + ora.friction(&qd);
        close(
            "Y_b(q, q̇, q̇_r, q̈_r) π_b",
            &mat_times(&r.base_regressor, &r, &e, &pib),
            want.as_slice(),
        );
        let cg = ora.coriolis(&q, &qd) + ora.gravity(&q);
        close(
            "Y_cg π_b",
            &mat_times(&r.coriolis_gravity, &r, &e, &pib),
            cg.as_slice(),
        );
        // Energy: φ π_b = H + const(π): compare differences between two states.
        let (q2, qd2, _) = rng.state::<N>();
        let e2 = Env {
            q: q2.as_slice(),
            qd: qd2.as_slice(),
            ..e
        };
        let h = |e: &Env<'_>| -> f64 {
            eval(&r, &r.energy, e)
                .iter()
                .zip(&pib)
                .map(|(a, b)| a * b)
                .sum()
        };
        let dh = h(&e) - h(&e2);
        let want = ora.total_energy(&q, &qd) - ora.total_energy(&q2, &qd2);
        let scale = ora.total_energy(&q, &qd).abs() + ora.total_energy(&q2, &qd2).abs();
        assert!(
            (dh - want).abs() <= REL * (1.0 + scale),
            "{}: energy {dh} vs {want}",
            model.name
        );
        if s < 30 {
            for row in &r.base_regressor {
                stacked.push(eval(&r, row, &e));
            }
        }
    }
    let b = r.base.len();
    assert_eq!(rank(&stacked), b, "{}: rank of stacked Y_b", model.name);
    (r.standard_values.len(), b)
}

/// The model's own `π` (unperturbed).
fn perturbed_none(model: &Model, has_friction: bool) -> (NumericModel, Vec<f64>) {
    let nm = model.numeric(None);
    let mut pi = Vec::new();
    for (j, joint) in nm.joints.iter().enumerate() {
        if model.joints[j].link.is_some() {
            let l = &joint.link;
            pi.extend(standard_of(l.mass, l.com, l.inertia));
        }
    }
    if has_friction {
        pi.extend(nm.joints.iter().map(|j| j.viscous));
        pi.extend(nm.joints.iter().map(|j| j.coulomb));
    }
    (nm, pi)
}

fn check_model(model: &Model) -> (usize, usize) {
    match model.dof() {
        1 => check_dag::<1>(model),
        2 => check_dag::<2>(model),
        3 => check_dag::<3>(model),
        4 => check_dag::<4>(model),
        5 => check_dag::<5>(model),
        6 => check_dag::<6>(model),
        7 => check_dag::<7>(model),
        n => panic!("no oracle instantiated for {n} joints"),
    }
}

#[test]
fn every_bundled_joint_tree_regressor_matches_the_oracle() {
    let mut seen = Vec::new();
    let dir = workspace_root().join("models");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
        .collect();
    files.sort();
    for f in files {
        let model = iqv_compiler::load_model(&f).unwrap().0;
        if model.floating.is_some() {
            continue; // floating (solo12): tests/regressor_floating.rs, the free-flyer oracle
        }
        if derive(&model, false).is_none() {
            continue; // closed chain: no regressor (E0102)
        }
        let (p, b) = check_model(&model);
        seen.push((model.name.clone(), p, b));
    }
    let b = |name: &str| seen.iter().find(|s| s.0 == name).map(|s| s.2);
    // Gautier–Khalil / Khalil & Dombre: 36 for the PUMA 560 (6R, no friction); the same
    // grouping gives 36 for the UR5 and 43 for the Panda.
    assert_eq!(b("puma560"), Some(36), "{seen:?}");
    assert_eq!(b("ur5"), Some(36), "{seen:?}");
    assert_eq!(b("panda"), Some(43), "{seen:?}");
    assert!(seen.len() >= 6, "{seen:?}");
}

#[test]
fn friction_and_prismatic_fixture_matches_the_oracle() {
    let (model, _) = iqv_compiler::load_model_str("fixture.yaml", FRICTION_FIXTURE).unwrap();
    let (p, b) = check_model(&model);
    // 3 links + viscous and Coulomb per joint.
    assert_eq!(p, 36);
    let r = derive(&model, false).unwrap();
    assert!(
        r.base.iter().filter(|x| x.name.ends_with(":fv")).count() == 3,
        "{b}"
    );
}

#[test]
fn generated_standard_regressor_times_pi_is_tau() {
    fn run<const N: usize, const P: usize, M: StandardRegressor<N, P> + Dynamics<N> + Default>() {
        let gen = M::default();
        let pi = gen.standard_parameters();
        let mut rng = Rng::new(7);
        for _ in 0..STATES {
            let (q, qd, qdd) = rng.state::<N>();
            let tau = gen.inverse_dynamics(&q, &qd, &qdd);
            let y = gen.standard_regressor(&q, &qd, &qdd);
            close("generated Y π", (y * pi).as_slice(), tau.as_slice());
        }
    }
    run::<6, 60, Puma560>();
    run::<7, 70, Panda>();
}

#[test]
fn generated_base_regressor_is_m_qdd_r_plus_c_qd_r_plus_g() {
    fn run<
        const N: usize,
        const B: usize,
        M: BaseRegressor<N, B> + CoriolisMatrix<N> + Dynamics<N> + Default,
    >() {
        let gen = M::default();
        let pib = gen.base_parameters();
        let mut rng = Rng::new(8);
        let mut out = SMatrix::<f64, N, B>::zeros();
        for _ in 0..STATES {
            let (q, qd, qdd_r) = rng.state::<N>();
            let qd_r = rng.svector::<N>(-2.0, 2.0);
            gen.base_regressor_into(&q, &qd, &qd_r, &qdd_r, &mut out);
            let want = gen.mass_matrix(&q) * qdd_r
                + gen.coriolis_matrix(&q, &qd) * qd_r
                + gen.gravity(&q)
                + gen.friction(&qd);
            close("generated Y_b π_b", (out * pib).as_slice(), want.as_slice());
        }
    }
    run::<6, 36, Puma560>();
    run::<7, 43, Panda>();
}

#[test]
fn generated_coriolis_gravity_and_energy_regressors() {
    let gen = Puma560::default();
    let pib = gen.base_parameters();
    let mut rng = Rng::new(9);
    let mut out = SMatrix::<f64, 6, 36>::zeros();
    for _ in 0..STATES {
        let (q, qd, _) = rng.state::<6>();
        gen.coriolis_gravity_regressor_into(&q, &qd, &mut out);
        let want = gen.coriolis_vector(&q, &qd) + gen.gravity(&q);
        close("C q̇ + G", (out * pib).as_slice(), want.as_slice());
        let (q2, qd2, _) = rng.state::<6>();
        let dh =
            gen.energy_regressor(&q, &qd).dot(&pib) - gen.energy_regressor(&q2, &qd2).dot(&pib);
        let want = gen.total_energy(&q, &qd) - gen.total_energy(&q2, &qd2);
        assert!(
            (dh - want).abs() < 1e-9 * (1.0 + want.abs()),
            "{dh} vs {want}"
        );
    }
}

#[test]
fn standard_parameters_round_trip_and_non_physical_vectors_are_errors() {
    let puma = Puma560::default();
    let pi = puma.standard_parameters();
    let back = Puma560::from_standard_parameters(&pi).expect("the model's own π is physical");
    assert!((back.standard_parameters() - pi).amax() < 1e-12);
    // PUMA's published link-3 moments violate the triangle inequality; the model accepts them
    // (`checks: warn`), so does from_standard_parameters.
    let panda = Panda::default();
    let pi7 = panda.standard_parameters();
    let back = Panda::from_standard_parameters(&pi7).unwrap();
    assert!((back.standard_parameters() - pi7).amax() < 1e-12);
    assert!((back.base_parameters() - panda.base_parameters()).amax() < 1e-12);
    // A changed payload round-trips too.
    let mut heavier = pi7;
    heavier[60] *= 1.5;
    heavier[61] *= 1.5;
    heavier[62] *= 1.5;
    heavier[63] *= 1.5;
    let h = Panda::from_standard_parameters(&heavier).unwrap();
    assert!((h.standard_parameters() - heavier).amax() < 1e-12);
    assert!((h.params().m7 - 1.5 * panda.params().m7).abs() < 1e-12);
    let kind = |v: &SVector<f64, 70>| Panda::from_standard_parameters(v).unwrap_err();
    let mut neg = pi7;
    neg[10] = -1.0;
    let e = kind(&neg);
    assert_eq!((e.link, e.kind), ("link2", NonPhysicalKind::NegativeMass));
    let mut indefinite = pi7;
    indefinite[4] = -1.0;
    assert_eq!(
        kind(&indefinite).kind,
        NonPhysicalKind::NotPositiveSemidefinite
    );
    let mut tri = pi7;
    tri[9] += 10.0; // I_zz of link 1 far above I_xx + I_yy
    assert_eq!(kind(&tri).kind, NonPhysicalKind::TriangleInequality);
    let mut nan = pi7;
    nan[0] = f64::NAN;
    assert_eq!(kind(&nan).kind, NonPhysicalKind::NotFinite);
    // PUMA link 1's products of inertia are constants (0) in the model file.
    let mut product = pi;
    product[5] = 0.01;
    let e = Puma560::from_standard_parameters(&product).unwrap_err();
    assert_eq!(
        (e.link, e.kind),
        ("link1", NonPhysicalKind::NotRepresentable)
    );
    assert_eq!(Puma560::STANDARD_PARAMETER_NAMES[10], "link2.m");
    assert_eq!(Puma560::BASE_PARAMETER_NAMES.len(), 36);
}
