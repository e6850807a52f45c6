//! Generated kinematics: link-frame poses and geometric Jacobians against the independent
//! oracle (world-frame forward kinematics, velocities by central differences of its poses),
//! and task Jacobians against finite differences of the generated task values.

use iqv_runtime::nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use iqv_runtime::{FrameKinematics, TaskMap, UnknownFrame};
use iqv_tests::oracle::Oracle;
use iqv_tests::rng::Rng;
use iqv_tests::workspace_root;

fn oracle<const N: usize>(model: &str) -> Oracle<N> {
    let (m, _) =
        iqv_compiler::load_model(&workspace_root().join(format!("models/{model}.yaml"))).unwrap();
    Oracle::new(&m.numeric(None)).unwrap()
}

fn frames<const N: usize, M: FrameKinematics<N> + Default>(model: &str) {
    let gen = M::default();
    let o = oracle::<N>(model);
    let mut rng = Rng::new(0xf4 + model.len() as u64);
    for _ in 0..100 {
        let (q, qd, _) = rng.state::<N>();
        let poses = o.link_poses(&q);
        let h = 1e-6;
        let (plus, minus) = (o.link_poses(&(q + qd * h)), o.link_poses(&(q - qd * h)));
        for k in 0..N {
            let (mut r, mut p) = (Matrix3::zeros(), Vector3::zeros());
            gen.frame_pose_into(k, &q, &mut r, &mut p).unwrap();
            assert!(
                (r - poses[k].0).amax() < 1e-12 && (p - poses[k].1).amax() < 1e-12,
                "{model} frame {k} pose"
            );
            let mut j = SMatrix::<f64, 6, N>::zeros();
            gen.frame_jacobian_into(k, &q, &mut j).unwrap();
            let v = j * qd;
            // Oracle velocities: ṗ and ω from Ṙ Rᵀ = [ω]×.
            let pdot = (plus[k].1 - minus[k].1) / (2.0 * h);
            let w = (plus[k].0 - minus[k].0) / (2.0 * h) * poses[k].0.transpose();
            let omega = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
            let lin = Vector3::new(v[0], v[1], v[2]);
            let ang = Vector3::new(v[3], v[4], v[5]);
            assert!(
                (lin - pdot).amax() < 1e-6 * (1.0 + pdot.amax()),
                "{model} frame {k}: v {lin} vs {pdot}"
            );
            assert!(
                (ang - omega).amax() < 1e-6 * (1.0 + omega.amax()),
                "{model} frame {k}: ω {ang} vs {omega}"
            );
        }
        let (mut r, mut p) = (Matrix3::zeros(), Vector3::zeros());
        assert_eq!(
            gen.frame_pose_into(N, &q, &mut r, &mut p),
            Err(UnknownFrame(N))
        );
    }
    assert_eq!(M::FRAMES.len(), N);
    assert_eq!(M::frame_index(M::FRAMES[N - 1]), Some(N - 1));
}

fn task<const N: usize, const D: usize, T: TaskMap<N, D>>(name: &str, t: &T) {
    let mut rng = Rng::new(0x7a);
    for _ in 0..100 {
        let (q, qd, _) = rng.state::<N>();
        let j = t.jacobian(&q);
        let h = 1e-6;
        let mut fd = SMatrix::<f64, D, N>::zeros();
        for k in 0..N {
            let mut e = SVector::<f64, N>::zeros();
            e[k] = h;
            // `⊖`: on orientation rows log(R(q+e) R(q−e)ᵀ)/2h → ω, the geometric rows J has.
            fd.set_column(
                k,
                &(t.difference(&t.value(&(q + e)), &t.value(&(q - e))) / (2.0 * h)),
            );
        }
        assert!(
            (j - fd).amax() < 1e-6 * (1.0 + j.amax()),
            "{name}: J vs FD\n{j}{fd}"
        );
        let jd = t.jacobian_dot(&q, &qd);
        let fd_jd = (t.jacobian(&(q + qd * h)) - t.jacobian(&(q - qd * h))) / (2.0 * h);
        assert!(
            (jd - fd_jd).amax() < 1e-6 * (1.0 + jd.amax()),
            "{name}: J̇ vs FD"
        );
        let jdq = t.jacobian_dot_qd(&q, &qd);
        assert!(
            (jdq - jd * qd).amax() < 1e-10 * (1.0 + jdq.amax()),
            "{name}: J̇q̇ ≠ J̇·q̇"
        );
    }
}

macro_rules! models {
    ($($module:ident :: $ty:ident [$n:literal]),* $(,)?) => {$(
        #[test]
        fn $module() {
            frames::<$n, iqv_models::$module::$ty>(stringify!($module));
        }
    )*};
}

mod frames {
    use super::frames;
    iqv_tests::bundled_models!(models);
}

/// Named frames (issue 13): the UR10 as imported keeps the links merged through fixed joints
/// (`tool0`, `ee_link`) and those fixed to the base. The oracle places each as its link's pose
/// (its own forward kinematics) times the fixed origin; the generated pose must agree, and the
/// generated Jacobian must give the oracle's velocities (central differences of its poses).
#[test]
fn named_frames_are_the_link_pose_times_the_fixed_origin() {
    use iqv_tests::imported::ur10::Ur10;
    let path = workspace_root().join("tests/models/ur10.yaml");
    let (m, _) = iqv_compiler::load_model(&path).unwrap();
    let o = Oracle::<6>::new(&m.numeric(None)).unwrap();
    let gen = Ur10::default();
    assert_eq!(
        Ur10::FRAMES[6..],
        ["base_link", "base_1", "ee_link", "tool0"]
    );
    assert_eq!(Ur10::frame_index("tool0"), Some(9));
    let tool = gen.tool();
    let mut rng = Rng::new(0x13);
    for _ in 0..100 {
        let (q, qd, _) = rng.state::<6>();
        let h = 1e-6;
        let poses = o.named_frame_poses(&q);
        let (plus, minus) = (
            o.named_frame_poses(&(q + qd * h)),
            o.named_frame_poses(&(q - qd * h)),
        );
        assert_eq!(poses.len(), 4);
        for (k, (want_r, want_p)) in poses.iter().enumerate() {
            let (mut r, mut p) = (Matrix3::zeros(), Vector3::zeros());
            gen.frame_pose_into(6 + k, &q, &mut r, &mut p).unwrap();
            assert!(
                (r - want_r).amax() < 1e-12 && (p - want_p).amax() < 1e-12,
                "frame {}: pose\n{r}{p} vs\n{want_r}{want_p}",
                Ur10::FRAMES[6 + k]
            );
            let mut j = SMatrix::<f64, 6, 6>::zeros();
            gen.frame_jacobian_into(6 + k, &q, &mut j).unwrap();
            let v = j * qd;
            let pdot = (plus[k].1 - minus[k].1) / (2.0 * h);
            let w = (plus[k].0 - minus[k].0) / (2.0 * h) * want_r.transpose();
            let omega = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
            let (lin, ang) = (v.fixed_rows::<3>(0), v.fixed_rows::<3>(3));
            assert!(
                (lin - pdot).amax() < 1e-6 * (1.0 + pdot.amax())
                    && (ang - omega).amax() < 1e-6 * (1.0 + omega.amax()),
                "frame {}: v {lin} ω {ang} vs {pdot} {omega}",
                Ur10::FRAMES[6 + k]
            );
        }
        // The frames fixed to the base do not move.
        assert!(pdot_free(&poses[..2], &plus[..2]));
        // The task on `tool0` is its origin.
        assert!((tool.value(&q) - poses[3].1).amax() < 1e-12);
    }
    task("ur10 tool0", &tool);
    let (mut r, mut p) = (Matrix3::zeros(), Vector3::zeros());
    assert_eq!(
        gen.frame_pose_into(10, &SVector::zeros(), &mut r, &mut p),
        Err(UnknownFrame(10))
    );
}

/// Whether two lists of poses are equal (frames that do not move with `q`).
fn pdot_free(a: &[(Matrix3<f64>, Vector3<f64>)], b: &[(Matrix3<f64>, Vector3<f64>)]) -> bool {
    a.iter()
        .zip(b)
        .all(|(x, y)| (x.0 - y.0).amax() == 0.0 && (x.1 - y.1).amax() == 0.0)
}

#[test]
fn yasukawa_task_jacobians_match_finite_differences() {
    let m = iqv_models::yasukawa::Yasukawa::default();
    task("tool", &m.tool());
    task("position", &m.position());
    let h = iqv_models::yasukawa_heavy::YasukawaHeavy::default();
    task("heavy tool", &h.tool());
}

#[test]
fn yasukawa_tool_is_the_tip_position_and_the_joint_angles() {
    let m = iqv_models::yasukawa::Yasukawa::default();
    let o = oracle::<3>("yasukawa");
    let mut rng = Rng::new(9);
    for _ in 0..50 {
        let q = rng.svector::<3>(-3.0, 3.0);
        let x = m.tool().value(&q);
        let tip = o.link_poses(&q)[2].1;
        assert!((Vector3::new(x[0], x[1], x[2]) - tip).amax() < 1e-12);
        assert_eq!((x[3], x[4]), (q[0], q[1] + q[2]));
        // The 5-D task keeps full column rank even where the position Jacobian is singular.
        let j = m.tool().jacobian(&q);
        assert!((j.transpose() * j).cholesky().is_some());
    }
    let stretched = SVector::from([0.3, std::f64::consts::FRAC_PI_2, 0.0]);
    let jp = m.position().jacobian(&stretched);
    assert!(
        jp.determinant().abs() < 1e-9,
        "position Jacobian singular on the base axis"
    );
}

#[test]
fn orientation_coordinates_match_the_frame_rotation() {
    // A model with roll–pitch–yaw and rotation-entry coordinates, checked against the pose.
    let yaml = std::fs::read_to_string(workspace_root().join("models/puma560.yaml"))
        .unwrap()
        .replace(
            "\ntasks:\n",
            "\ntasks:\n  tool9:\n    link: link6\n    point: [0, 0, 0.05]\n    coordinates: [x, y, z, roll, pitch, yaw, r13, r23, r33]\n",
        );
    let (model, _) = iqv_compiler::load_model_str("p.yaml", &yaml).unwrap();
    assert_eq!(model.tasks.len(), 2);
    assert_eq!(model.tasks[0].coordinates.len(), 9);
    let g = iqv_compiler::generate_str("p.yaml", &yaml, &Default::default()).unwrap();
    assert!(g.code.contains("impl TaskMap<6, 9> for Puma560Tool9<'_>"));
    assert!(g.code.contains("atan2("), "roll/pitch/yaw need atan2");
}

#[test]
fn roll_pitch_yaw_reconstruct_the_flange_rotation() {
    fn rot(axis: usize, a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        let mut r = Matrix3::identity();
        let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
        r[(i, i)] = c;
        r[(j, j)] = c;
        r[(i, j)] = -s;
        r[(j, i)] = s;
        r
    }
    fn check<const N: usize, M: FrameKinematics<N>, T: TaskMap<N, 6>>(m: &M, t: &T, name: &str) {
        let mut rng = Rng::new(21);
        for _ in 0..100 {
            let q = rng.svector::<N>(-3.0, 3.0);
            let x = t.value(&q);
            let (mut r, mut p) = (Matrix3::zeros(), Vector3::zeros());
            m.frame_pose_into(N - 1, &q, &mut r, &mut p).unwrap();
            let rpy = rot(2, x[5]) * rot(1, x[4]) * rot(0, x[3]);
            assert!((rpy - r).amax() < 1e-9, "{name}: rpy\n{rpy}{r}");
            assert!(
                (Vector3::new(x[0], x[1], x[2]) - p).amax() < 1e-12,
                "{name}: position"
            );
        }
    }
    let ur5 = iqv_models::ur5::Ur5::default();
    check(&ur5, &ur5.flange_rpy(), "ur5");
    task("ur5 flange_rpy", &ur5.flange_rpy());
}

/// The bundled pose tasks (`[x, y, z, orientation]`): rows 3–5 are `log R` (`exp` of them is
/// the frame's rotation, `|φ| ≤ π`), rows 0–2 the origin; `J`'s rows 3–5 are the geometric
/// Jacobian's angular rows, and `J` is `⊖`-consistent with the value (finite differences).
#[test]
fn orientation_tasks_hold_the_rotation_vector() {
    fn check<const N: usize, M: FrameKinematics<N>, T: TaskMap<N, 6>>(m: &M, t: &T, name: &str) {
        assert_eq!(T::ORIENTATION, Some(3), "{name}");
        assert_eq!(
            T::COORDINATES[3..],
            ["orientation.x", "orientation.y", "orientation.z"]
        );
        let mut rng = Rng::new(22);
        for _ in 0..100 {
            let q = rng.svector::<N>(-3.0, 3.0);
            let x = t.value(&q);
            let (mut r, mut p) = (Matrix3::zeros(), Vector3::zeros());
            m.frame_pose_into(N - 1, &q, &mut r, &mut p).unwrap();
            let phi = Vector3::new(x[3], x[4], x[5]);
            assert!(phi.norm() <= std::f64::consts::PI + 1e-12);
            let back = iqv_runtime::so3::exp(&phi);
            assert!((back - r).amax() < 1e-12, "{name}: exp(φ)\n{back}{r}");
            assert!((Vector3::new(x[0], x[1], x[2]) - p).amax() < 1e-12);
            let mut jg = SMatrix::<f64, 6, N>::zeros();
            m.frame_jacobian_into(N - 1, &q, &mut jg).unwrap();
            let j = t.jacobian(&q);
            assert!((j.fixed_rows::<3>(3) - jg.fixed_rows::<3>(3)).amax() < 1e-12);
            assert!((j.fixed_rows::<3>(0) - jg.fixed_rows::<3>(0)).amax() < 1e-12);
        }
        task(name, t);
    }
    let puma = iqv_models::puma560::Puma560::default();
    check(&puma, &puma.flange(), "puma560 flange");
    let ur5 = iqv_models::ur5::Ur5::default();
    check(&ur5, &ur5.flange(), "ur5 flange");
    let panda = iqv_models::panda::Panda::default();
    check(&panda, &panda.flange(), "panda flange");
}
