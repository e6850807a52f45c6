//! Every bundled model in `models/*.yaml` loads, and its numbers look sane.
//!
//! Besides loading, the test prints (run with `--nocapture`) the warnings report and a short
//! numeric summary per model: total mass, reach and tip position at q = 0, the diagonal of the
//! mass matrix and the gravity torques at q = 0. Those are computed here from
//! [`NumericModel`] with a few lines of textbook kinematics (Jacobian form of M and G), independent
//! of the symbolic pipeline. A few cross-checks pin down choices documented in `models/MODELS.md`.

use iqv_compiler::model::{JointKind, NumericModel};
use std::path::{Path, PathBuf};

type M3 = [[f64; 3]; 3];
type V3 = [f64; 3];

fn models_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../models")
}

fn bundled() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(models_dir())
        .expect("models/ exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    files.sort();
    files
}

fn mul(a: &M3, b: &M3) -> M3 {
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    r
}

fn mv(a: &M3, v: &V3) -> V3 {
    [0, 1, 2].map(|i| (0..3).map(|k| a[i][k] * v[k]).sum())
}

fn transpose(a: &M3) -> M3 {
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = a[j][i];
        }
    }
    r
}

fn cross(a: &V3, b: &V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: &V3, b: &V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn sub(a: &V3, b: &V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn norm(a: &V3) -> f64 {
    dot(a, a).sqrt()
}

/// Rotation by `angle` about the unit `axis` (Rodrigues).
fn axis_angle(axis: &V3, angle: f64) -> M3 {
    let (s, c) = angle.sin_cos();
    let [x, y, z] = *axis;
    let t = 1.0 - c;
    [
        [c + x * x * t, x * y * t - z * s, x * z * t + y * s],
        [y * x * t + z * s, c + y * y * t, y * z * t - x * s],
        [z * x * t - y * s, z * y * t + x * s, c + z * z * t],
    ]
}

#[derive(Clone, Copy)]
struct Frame {
    r: M3,
    p: V3,
}

impl Frame {
    const I: Frame = Frame {
        r: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        p: [0.0; 3],
    };
    fn then(&self, r: &M3, p: &V3) -> Frame {
        let q = mv(&self.r, p);
        Frame {
            r: mul(&self.r, r),
            p: [self.p[0] + q[0], self.p[1] + q[1], self.p[2] + q[2]],
        }
    }
}

/// Per joint: world axis, a point on it (joint origin), the link frame.
struct Kin {
    axis: Vec<V3>,
    origin: Vec<V3>,
    link: Vec<Frame>,
}

fn kinematics(m: &NumericModel, q: &[f64]) -> Kin {
    let n = m.joints.len();
    let mut k = Kin {
        axis: vec![[0.0; 3]; n],
        origin: vec![[0.0; 3]; n],
        link: vec![Frame::I; n],
    };
    // Parents come before children in a serial chain written base to tip; iterate until all done
    // so trees in any order work too.
    let mut done = vec![false; n];
    while done.iter().any(|d| !d) {
        for i in 0..n {
            let j = &m.joints[i];
            let parent = match j.parent {
                None => Frame::I,
                Some(p) if done[p] => k.link[p],
                Some(_) => continue,
            };
            if done[i] {
                continue;
            }
            let jf = parent.then(&j.before.rotation, &j.before.translation);
            let a = mv(&jf.r, &j.axis);
            let s = q[i] + j.offset;
            let moved = match j.kind {
                JointKind::Revolute => jf.then(&axis_angle(&j.axis, s), &[0.0; 3]),
                JointKind::Prismatic => jf.then(&Frame::I.r, &j.axis.map(|x| x * s)),
            };
            k.axis[i] = a;
            k.origin[i] = jf.p;
            k.link[i] = moved.then(&j.after.rotation, &j.after.translation);
            done[i] = true;
        }
    }
    k
}

/// Whether joint `j` moves link `l` (j is `l` or one of its ancestors).
fn moves(m: &NumericModel, j: usize, l: usize) -> bool {
    let mut c = Some(l);
    while let Some(x) = c {
        if x == j {
            return true;
        }
        c = m.joints[x].parent;
    }
    false
}

/// Mass matrix and gravity vector (G = ∂V/∂q, the torque that holds the arm still).
fn mass_and_gravity(m: &NumericModel, q: &[f64]) -> (Vec<Vec<f64>>, Vec<f64>) {
    let n = m.joints.len();
    let k = kinematics(m, q);
    let mut mm = vec![vec![0.0; n]; n];
    let mut g = vec![0.0; n];
    for l in 0..n {
        let link = &m.joints[l].link;
        let f = &k.link[l];
        let c = {
            let d = mv(&f.r, &link.com);
            [f.p[0] + d[0], f.p[1] + d[1], f.p[2] + d[2]]
        };
        let iw = mul(&mul(&f.r, &link.inertia), &transpose(&f.r));
        // Jacobian columns of the COM velocity and the angular velocity.
        let mut jv = vec![[0.0; 3]; n];
        let mut jw = vec![[0.0; 3]; n];
        for j in 0..n {
            if !moves(m, j, l) {
                continue;
            }
            match m.joints[j].kind {
                JointKind::Revolute => {
                    jw[j] = k.axis[j];
                    jv[j] = cross(&k.axis[j], &sub(&c, &k.origin[j]));
                }
                JointKind::Prismatic => jv[j] = k.axis[j],
            }
        }
        for a in 0..n {
            g[a] -= link.mass * dot(&m.gravity, &jv[a]);
            for b in 0..n {
                mm[a][b] += link.mass * dot(&jv[a], &jv[b]) + dot(&jw[a], &mv(&iw, &jw[b]));
            }
        }
    }
    (mm, g)
}

fn fmt(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{x:.4}")).collect();
    format!("[{}]", parts.join(", "))
}

fn load(name: &str) -> iqv_compiler::model::Model {
    let path = models_dir().join(format!("{name}.yaml"));
    iqv_compiler::load_model(&path)
        .unwrap_or_else(|e| panic!("{e}"))
        .0
}

#[test]
fn every_bundled_model_loads() {
    let files = bundled();
    assert!(!files.is_empty(), "no models in {}", models_dir().display());
    let mut failures = Vec::new();
    for path in &files {
        // `check`: validation and the generation-time checks, as `iqv check` runs them.
        match iqv_compiler::check(path) {
            Err(e) => failures.push(format!("{e}")),
            Ok((model, _)) if model.mechanism.is_some() => {
                // Closed-chain mechanisms have no joint tree to sanity-check here
                // (tests/tests/mechanisms.rs checks them against closed forms).
                println!(
                    "== {} (closed-chain mechanism): {} coordinates",
                    model.name,
                    model.dof()
                );
            }
            Ok((model, report)) => {
                let warnings = report.render();
                let num = model.numeric(None);
                let n = model.dof();
                let q0 = vec![0.0; n];
                let kin = kinematics(&num, &q0);
                let mass: f64 = num.joints.iter().map(|j| j.link.mass).sum();
                let tip = kin.link[n - 1].p;
                let reach = kin.link.iter().map(|f| norm(&f.p)).fold(0.0, f64::max);
                let (mm, g) = mass_and_gravity(&num, &q0);
                let diag: Vec<f64> = (0..n).map(|i| mm[i][i]).collect();
                println!(
                    "== {} ({}): {n} DOF, {} parameters, {} warning(s)",
                    model.name,
                    path.file_name().unwrap().to_string_lossy(),
                    model.params.len(),
                    report.diagnostics.len()
                );
                if !warnings.is_empty() {
                    println!("{warnings}");
                }
                println!(
                    "   total mass {mass:.4} kg; at q = 0: tip {}, max frame distance {reach:.4} m",
                    fmt(&tip)
                );
                println!("   M(0) diagonal {}", fmt(&diag));
                println!("   G(0) {}", fmt(&g));
                for (i, d) in diag.iter().enumerate() {
                    assert!(*d > 0.0, "{}: M[{i}][{i}] = {d} at q = 0", model.name);
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

/// The theory note's placeholder Yasukawa arm, written as the note did it: proximal (Craig)
/// frames with z along each joint axis and the raw placeholder tensors. The DH model in
/// `yasukawa.yaml` claims to be the same bodies (with link 1's inert moment jzz1 changed).
const YASUKAWA_PROXIMAL: &str = r#"
name: yasukawa_proximal
checks: { triangle_inequality: warn }
joints:
  - { name: q1, type: revolute, mdh: { d: 0.5 } }
  - { name: q2, type: revolute, mdh: { alpha: pi/2 } }
  - { name: q3, type: revolute, mdh: { a: 0.8 } }
links:
  - { name: l1, joint: q1, mass: 10, com: [0.01, 0.01, 0], inertia: { xx: 0.3, yy: 0.05, zz: 0.5, xz: 0.02 } }
  - { name: l2, joint: q2, mass: 8, com: [0.4, 0, 0], inertia: { xx: 0.1, yy: 0.6, zz: 0.6 } }
  - { name: l3, joint: q3, mass: 4, com: [0.4, 0, 0], inertia: { xx: 0.05, yy: 0.3, zz: 0.3 } }
"#;

fn assert_close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    for (x, y) in a.iter().zip(b) {
        assert!(
            (x - y).abs() <= tol * (1.0 + y.abs()),
            "{what}: {} vs {}",
            fmt(a),
            fmt(b)
        );
    }
}

#[test]
fn yasukawa_dh_mapping_reproduces_the_proximal_placeholder() {
    let dh = load("yasukawa").numeric(None);
    let (prox, _) = iqv_compiler::load_model_str("p.yaml", YASUKAWA_PROXIMAL).unwrap();
    let prox = prox.numeric(None);
    for q in [
        [0.0, 0.0, 0.0],
        [0.3, -1.1, 0.7],
        [2.0, 0.4, -2.5],
        [-1.0, 1.57, 0.2],
    ] {
        let (ma, ga) = mass_and_gravity(&dh, &q);
        let (mb, gb) = mass_and_gravity(&prox, &q);
        assert_close(&ma.concat(), &mb.concat(), 1e-12, "M");
        assert_close(&ga, &gb, 1e-12, "G");
    }
}

#[test]
fn link_one_inert_components_do_not_matter() {
    // Changing the components the docs call dynamically inert leaves M and G unchanged.
    for (name, inert) in [
        (
            "yasukawa",
            &["jxx1", "jzz1", "jxy1", "jxz1", "jyz1", "cy1"][..],
        ),
        (
            "yasukawa_heavy",
            &["jxx1", "jzz1", "jxy1", "jxz1", "jyz1", "cy1"][..],
        ),
        (
            "ddarm",
            &["jxx1", "jzz1", "jxy1", "jxz1", "jyz1", "cy1"][..],
        ),
        ("puma560", &["i1xx", "i1zz", "c1y"][..]),
    ] {
        let model = load(name);
        let base = model.defaults();
        let mut changed = base.clone();
        for p in inert {
            let i = model.params.iter().position(|x| &x.name == p).unwrap();
            changed[i] += 0.37;
        }
        let a = model.numeric(Some(&base));
        let b = model.numeric(Some(&changed));
        let q = vec![0.4; model.dof()];
        let (ma, ga) = mass_and_gravity(&a, &q);
        let (mb, gb) = mass_and_gravity(&b, &q);
        assert_close(&ma.concat(), &mb.concat(), 1e-12, name);
        assert_close(&ga, &gb, 1e-12, name);
    }
}

#[test]
fn puma560_gravity_load_matches_the_robotics_toolbox() {
    // Corke's documented example: p560.gravload(qn) with qn = [0, pi/4, pi, 0, pi/4, 0]
    // gives [0, 31.6399, 6.0351, 0, 0.0283, 0] N m (torque that holds the arm).
    let m = load("puma560").numeric(None);
    let pi = std::f64::consts::PI;
    let (_, g) = mass_and_gravity(&m, &[0.0, pi / 4.0, pi, 0.0, pi / 4.0, 0.0]);
    println!("puma560 G(qn) = {}", fmt(&g));
    assert_close(
        &g,
        &[0.0, 31.6399, 6.0351, 0.0, 0.0283, 0.0],
        1e-4,
        "gravload(qn)",
    );
}

#[test]
fn yasukawa_kinetic_energy_magnitude_matches_the_note() {
    // Theory note §5.1/§8: the light placeholder was chosen so that the closed-loop runs on the
    // joint-space quintic (theta_i = (pi/3, pi, -pi/2) to theta_f = (-2pi/3, 0, pi/2) in 1 s, start
    // offset +0.2 rad) peak at K ~ 113 J. The desired trajectory alone gives ~94 J; check the
    // magnitude only.
    let m = load("yasukawa").numeric(None);
    let pi = std::f64::consts::PI;
    let (qi, qf) = ([pi / 3.0, pi, -pi / 2.0], [-2.0 * pi / 3.0, 0.0, pi / 2.0]);
    let mut kmax: f64 = 0.0;
    for s in 0..=1000 {
        let t = s as f64 / 1000.0;
        let shape = 10.0 * t.powi(3) - 15.0 * t.powi(4) + 6.0 * t.powi(5);
        let rate = 30.0 * t.powi(2) - 60.0 * t.powi(3) + 30.0 * t.powi(4);
        let q: Vec<f64> = (0..3).map(|i| qi[i] + (qf[i] - qi[i]) * shape).collect();
        let qd: Vec<f64> = (0..3).map(|i| (qf[i] - qi[i]) * rate).collect();
        let (mm, _) = mass_and_gravity(&m, &q);
        let k: f64 = (0..3)
            .map(|a| (0..3).map(|b| 0.5 * qd[a] * mm[a][b] * qd[b]).sum::<f64>())
            .sum();
        kmax = kmax.max(k);
    }
    println!("yasukawa: peak kinetic energy along the desired quintic {kmax:.1} J");
    assert!((60.0..=150.0).contains(&kmax), "K_peak = {kmax}");
}
