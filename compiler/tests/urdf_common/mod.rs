//! Shared by the URDF import tests: rigid-body helpers (poses, mass properties) and forward
//! kinematics computed straight from the URDF (read with urdf-rs), independently of the
//! importer, and of the imported model.
// Each test binary uses a different part of this module.
#![allow(dead_code)]

use std::collections::BTreeMap;

use iqv_compiler::model::{JointKind, Model, NumericModel};
use iqv_compiler::urdf::{urdf_to_yaml, ImportError, ImportOptions};

pub type V3 = [f64; 3];
pub type M3 = [[f64; 3]; 3];

// ---------------------------------------------------------------------------------------------
// Independent rigid-body helpers.

#[derive(Clone, Copy, Debug)]
pub struct T {
    pub r: M3,
    pub p: V3,
}

pub const I3: M3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
pub const ID: T = T { r: I3, p: [0.0; 3] };

pub fn mm(a: &M3, b: &M3) -> M3 {
    let mut m = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            for k in 0..3 {
                m[i][j] += a[i][k] * b[k][j];
            }
        }
    }
    m
}

pub fn mv(a: &M3, v: &V3) -> V3 {
    let mut out = [0.0; 3];
    for i in 0..3 {
        for k in 0..3 {
            out[i] += a[i][k] * v[k];
        }
    }
    out
}

pub fn tr(a: &M3) -> M3 {
    let mut m = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = a[j][i];
        }
    }
    m
}

pub fn add(a: &V3, b: &V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

impl T {
    pub fn then(&self, o: &T) -> T {
        T {
            r: mm(&self.r, &o.r),
            p: add(&self.p, &mv(&self.r, &o.p)),
        }
    }
    pub fn apply(&self, v: &V3) -> V3 {
        add(&self.p, &mv(&self.r, v))
    }
}

/// Rotation by `angle` about the unit vector `u` (Rodrigues).
pub fn rot(u: V3, angle: f64) -> M3 {
    let (s, c) = angle.sin_cos();
    let k = [[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]];
    let k2 = mm(&k, &k);
    let mut m = I3;
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] += s * k[i][j] + (1.0 - c) * k2[i][j];
        }
    }
    m
}

pub fn unit(v: V3) -> V3 {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    [v[0] / n, v[1] / n, v[2] / n]
}

/// URDF `<origin>`: `Trans(xyz)·Rz(yaw)·Ry(pitch)·Rx(roll)`, built from elementary rotations.
pub fn origin(p: &urdf_rs::Pose) -> T {
    let [r, pi, y] = *p.rpy;
    let rz = rot([0.0, 0.0, 1.0], y);
    let ry = rot([0.0, 1.0, 0.0], pi);
    let rx = rot([1.0, 0.0, 0.0], r);
    T {
        r: mm(&mm(&rz, &ry), &rx),
        p: *p.xyz,
    }
}

pub fn pose(p: &iqv_compiler::model::Pose) -> T {
    T {
        r: p.rotation,
        p: p.translation,
    }
}

/// Mass, centre of mass and inertia about the centre of mass, in world axes.
#[derive(Clone, Debug)]
pub struct Body {
    pub m: f64,
    pub c: V3,
    pub i: M3,
}

pub fn combine(parts: &[Body]) -> Body {
    let m: f64 = parts.iter().map(|b| b.m).sum();
    let mut c = [0.0; 3];
    for b in parts {
        for (ck, bk) in c.iter_mut().zip(b.c) {
            *ck += b.m * bk / m;
        }
    }
    let mut i = [[0.0; 3]; 3];
    for b in parts {
        let d = [b.c[0] - c[0], b.c[1] - c[1], b.c[2] - c[2]];
        let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        for a in 0..3 {
            for e in 0..3 {
                let delta = if a == e { d2 } else { 0.0 };
                i[a][e] += b.i[a][e] + b.m * (delta - d[a] * d[e]);
            }
        }
    }
    Body { m, c, i }
}

pub fn in_world(frame: &T, m: f64, c: V3, i: &M3) -> Body {
    Body {
        m,
        c: frame.apply(&c),
        i: mm(&mm(&frame.r, i), &tr(&frame.r)),
    }
}

/// World poses of all URDF links at joint values `q` (by joint name; missing ones are 0).
pub fn urdf_fk(robot: &urdf_rs::Robot, q: &BTreeMap<&str, f64>) -> BTreeMap<String, T> {
    let children: Vec<&str> = robot.joints.iter().map(|j| j.child.link.as_str()).collect();
    let mut poses = BTreeMap::new();
    for l in &robot.links {
        if !children.contains(&l.name.as_str()) {
            poses.insert(l.name.clone(), ID);
        }
    }
    while poses.len() < robot.links.len() {
        for j in &robot.joints {
            let (Some(parent), false) = (
                poses.get(&j.parent.link).copied(),
                poses.contains_key(&j.child.link),
            ) else {
                continue;
            };
            let qi = q.get(j.name.as_str()).copied().unwrap_or(0.0);
            let axis = unit(*j.axis.xyz);
            let motion = match j.joint_type {
                urdf_rs::JointType::Fixed => ID,
                urdf_rs::JointType::Prismatic => T {
                    r: I3,
                    p: [axis[0] * qi, axis[1] * qi, axis[2] * qi],
                },
                _ => T {
                    r: rot(axis, qi),
                    p: [0.0; 3],
                },
            };
            let t = parent.then(&origin(&j.origin)).then(&motion);
            poses.insert(j.child.link.clone(), t);
        }
    }
    poses
}

/// The world-frame mass properties of a URDF link.
pub fn urdf_body(robot: &urdf_rs::Robot, poses: &BTreeMap<String, T>, link: &str) -> Body {
    let l = robot.links.iter().find(|l| l.name == link).unwrap();
    let inertial = &l.inertial;
    let frame = poses[link].then(&origin(&inertial.origin));
    let i = &inertial.inertia;
    let tensor = [
        [i.ixx, i.ixy, i.ixz],
        [i.ixy, i.iyy, i.iyz],
        [i.ixz, i.iyz, i.izz],
    ];
    in_world(&frame, inertial.mass.value, [0.0; 3], &tensor)
}

/// World poses of the model's links at `q`.
pub fn model_fk(m: &NumericModel, q: &[f64]) -> Vec<T> {
    let mut out: Vec<T> = Vec::new();
    for (i, j) in m.joints.iter().enumerate() {
        let parent = match j.parent {
            None => ID,
            Some(p) => {
                assert!(p < i, "parents come first");
                out[p]
            }
        };
        let a = q[i] + j.offset;
        let motion = match j.kind {
            JointKind::Revolute => T {
                r: rot(j.axis, a),
                p: [0.0; 3],
            },
            JointKind::Prismatic => T {
                r: I3,
                p: [j.axis[0] * a, j.axis[1] * a, j.axis[2] * a],
            },
        };
        out.push(
            parent
                .then(&pose(&j.before))
                .then(&motion)
                .then(&pose(&j.after)),
        );
    }
    out
}

pub fn model_body(m: &NumericModel, poses: &[T], joint: &str) -> Body {
    let i = m.joints.iter().position(|j| j.name == joint).unwrap();
    let l = &m.joints[i].link;
    in_world(&poses[i], l.mass, l.com, &l.inertia)
}

pub fn assert_close(what: &str, got: &[f64], want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(want) {
        assert!(
            (g - w).abs() <= tol * (1.0 + w.abs()),
            "{what}: got {got:?}, want {want:?}"
        );
    }
}

pub fn flat(m: &M3) -> Vec<f64> {
    m.iter().flatten().copied().collect()
}

pub fn assert_same_body(what: &str, got: &Body, want: &Body) {
    assert_close(&format!("{what} mass"), &[got.m], &[want.m], 1e-12);
    assert_close(&format!("{what} com"), &got.c, &want.c, 1e-12);
    assert_close(
        &format!("{what} inertia"),
        &flat(&got.i),
        &flat(&want.i),
        1e-12,
    );
}

pub fn assert_same_pose(what: &str, got: &T, want: &T) {
    assert_close(
        &format!("{what} rotation"),
        &flat(&got.r),
        &flat(&want.r),
        1e-12,
    );
    assert_close(&format!("{what} position"), &got.p, &want.p, 1e-12);
}

// ---------------------------------------------------------------------------------------------

pub fn import(urdf: &str, opts: &ImportOptions) -> (String, Model) {
    let yaml = urdf_to_yaml(urdf, opts).unwrap_or_else(|e| panic!("import failed: {e}"));
    let (model, report) = iqv_compiler::load_model_str("x.yaml", &yaml)
        .unwrap_or_else(|e| panic!("the imported YAML does not load:\n{e}\n{yaml}"));
    assert!(
        report.diagnostics.is_empty(),
        "unexpected warnings:\n{}\n{yaml}",
        report.render()
    );
    (yaml, model)
}

pub fn names(m: &NumericModel) -> Vec<&str> {
    m.joints.iter().map(|j| j.name.as_str()).collect()
}

pub fn import_err(urdf: &str, opts: &ImportOptions) -> ImportError {
    match urdf_to_yaml(urdf, opts) {
        Ok(yaml) => panic!("expected an error, got\n{yaml}"),
        Err(e) => e,
    }
}

/// Compares the model with the URDF at `q` (by URDF joint name): every model link frame is the
/// URDF frame of its link, every model body is the union of the URDF links merged into it, and
/// the whole moving system has the same mass, centre of mass and inertia.
pub fn check_against_urdf(
    urdf: &str,
    m: &NumericModel,
    q: &BTreeMap<&str, f64>,
    bodies: &[(&str, &str, &[&str])],
) {
    let robot = urdf_rs::read_from_string(urdf).unwrap();
    let uposes = urdf_fk(&robot, q);
    let qv: Vec<f64> = m
        .joints
        .iter()
        .map(|j| q.get(j.name.as_str()).copied().unwrap_or(0.0))
        .collect();
    let mposes = model_fk(m, &qv);
    assert_eq!(m.joints.len(), bodies.len());
    let mut all_urdf = Vec::new();
    let mut all_model = Vec::new();
    for &(joint, link, merged) in bodies {
        let i = m.joints.iter().position(|j| j.name == joint).unwrap();
        assert_eq!(m.joints[i].link.name, link);
        assert_same_pose(&format!("frame of {link}"), &mposes[i], &uposes[link]);
        let parts: Vec<Body> = std::iter::once(link)
            .chain(merged.iter().copied())
            .map(|l| urdf_body(&robot, &uposes, l))
            .collect();
        let want = combine(&parts);
        let got = model_body(m, &mposes, joint);
        assert_same_body(&format!("body {link}"), &got, &want);
        all_urdf.extend(parts);
        all_model.push(got);
    }
    assert_same_body("whole mechanism", &combine(&all_model), &combine(&all_urdf));
}
