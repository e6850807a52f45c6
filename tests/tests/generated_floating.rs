//! The generated floating-base model (`models/solo12.yaml`, `iqv_models::solo12`) against the
//! independent free-flyer oracle (`iqv_tests::oracle_floating`) at random states: `M`, `C v`,
//! `G`, `τ`, `T`, `V` at relative 1e-10; the generated `C` through `C·v = C v`, `Ṁ − 2C`
//! skew and `Ṁ = C + Cᵀ`, and `Ṁ` against central differences of the oracle's `M` along
//! `q ⊕ v t`; every link and named frame's world pose and world-aligned Jacobian (`n_v` columns), and the
//! Jacobian against the rate of the pose along `q ⊕ v t`; the foot tasks (`TaskMap<18, M, f64, 19>`):
//! `x`, `J` and `J̇ v` against the oracle's named frames, `J v` and `J̇ v` against central
//! differences of `x` along `q ⊕ v t`. The model's sizes and names: `Dynamics<18, f64, 19>`, `FloatingBase<18, 19>`.

use iqv_models::solo12::{Solo12, Solo12FlFootPose};
use iqv_runtime::floating;
use iqv_runtime::{
    so3, CoriolisMatrix, Dynamics, FloatingBase, FrameKinematics, MassMatrixDot, Mechanism, TaskMap,
};
use iqv_tests::oracle_floating::FloatingOracle;
use iqv_tests::rng::Rng;
use nalgebra::{SMatrix, SVector};

const NV: usize = 18;
const NQ: usize = 19;
const STATES: usize = 120;

fn oracle() -> FloatingOracle<NV, NQ> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../models/solo12.yaml");
    let src = std::fs::read_to_string(path).expect("models/solo12.yaml");
    let (model, _) = iqv_compiler::load_model_str("solo12.yaml", &src)
        .unwrap_or_else(|e| panic!("solo12 does not load: {e}"));
    FloatingOracle::new(&model.numeric(None)).expect("oracle builds")
}

/// A random configuration (unit quaternion, joints in ±1.5 rad), velocity and acceleration.
fn state(rng: &mut Rng) -> (SVector<f64, NQ>, SVector<f64, NV>, SVector<f64, NV>) {
    let mut q: SVector<f64, NQ> = rng.svector(-1.5, 1.5);
    let n = q.fixed_rows::<4>(3).norm();
    for i in 3..7 {
        q[i] /= n;
    }
    (q, rng.svector(-2.0, 2.0), rng.svector(-3.0, 3.0))
}

/// `max |a − b| / max |b|`: normwise relative to the quantity's largest entry (stricter than
/// an absolute error where that is below one).
fn rel<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>, b: &SMatrix<f64, R, C>) -> f64 {
    (a - b).amax() / b.amax().max(f64::MIN_POSITIVE)
}

#[test]
fn sizes_and_names() {
    assert_eq!(Solo12::DOF, NV);
    assert_eq!(<Solo12 as Mechanism<NV, NQ>>::NAME, "solo12");
    let v = <Solo12 as Mechanism<NV, NQ>>::JOINT_NAMES;
    assert_eq!(
        &v[..7],
        ["base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz", "FL_HAA"]
    );
    let q = <Solo12 as FloatingBase<NV, NQ>>::CONFIGURATION_NAMES;
    assert_eq!(
        &q[..8],
        ["base_px", "base_py", "base_pz", "base_qx", "base_qy", "base_qz", "base_qw", "FL_HAA"]
    );
    assert_eq!(&q[7..], &v[6..]);
    assert_eq!(<Solo12 as FloatingBase<NV, NQ>>::ROOT_LINK, "base_link");
}

#[test]
fn dynamics_match_the_oracle() {
    let model = Solo12::default();
    let o = oracle();
    let mut rng = Rng::new(0x5010_0012);
    let mut worst = [0.0f64; 6];
    for _ in 0..STATES {
        let (q, v, a) = state(&mut rng);
        let errs = [
            rel(&model.mass_matrix(&q), &o.mass_matrix(&q)),
            rel(&model.coriolis_vector(&q, &v), &o.coriolis(&q, &v)),
            rel(&model.gravity(&q), &o.gravity(&q)),
            rel(
                &model.inverse_dynamics(&q, &v, &a),
                &(o.inverse_dynamics(&q, &v, &a) + o.friction(&v)),
            ),
            (model.kinetic_energy(&q, &v) - o.kinetic_energy(&q, &v)).abs()
                / o.kinetic_energy(&q, &v).abs().max(1.0),
            (model.potential_energy(&q) - o.potential_energy(&q)).abs()
                / o.potential_energy(&q).abs().max(1.0),
        ];
        for (w, e) in worst.iter_mut().zip(errs) {
            *w = w.max(e);
        }
    }
    let names = ["M", "C v", "G", "tau", "T", "V"];
    for (n, w) in names.iter().zip(worst) {
        assert!(w < 1e-10, "{n}: worst relative error {w:e}");
    }
    eprintln!(
        "solo12 vs oracle, worst relative errors over {STATES} states: {names:?} = {worst:?}"
    );
}

#[test]
fn coriolis_matrix_and_mass_matrix_rate() {
    let model = Solo12::default();
    let o = oracle();
    let mut rng = Rng::new(0x5010_0013);
    let (mut w_cv, mut w_skew, mut w_sum, mut w_fd) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for _ in 0..STATES {
        let (q, v, _) = state(&mut rng);
        let c = model.coriolis_matrix(&q, &v);
        let md = model.mass_matrix_dot(&q, &v);
        w_cv = w_cv.max(rel(&(c * v), &o.coriolis(&q, &v)));
        let s = md - 2.0 * c;
        let scale = md.amax().max(c.amax()).max(1.0);
        w_skew = w_skew.max((s + s.transpose()).amax() / scale);
        w_sum = w_sum.max(rel(&(c + c.transpose()), &md));
        // Ṁ along q ⊕ v t: central differences of the oracle's M (its error is O(h²)).
        let h = 1e-5;
        let plus = o.mass_matrix(&floating::integrate(&q, &v, h));
        let minus = o.mass_matrix(&floating::integrate(&q, &v, -h));
        let fd = (plus - minus) / (2.0 * h);
        w_fd = w_fd.max((fd - md).amax() / md.amax().max(1.0));
    }
    eprintln!("solo12: C·v {w_cv:.1e}, Ṁ − 2C skew {w_skew:.1e}, C + Cᵀ vs Ṁ {w_sum:.1e}, Ṁ vs finite differences {w_fd:.1e}");
    assert!(w_cv < 1e-10, "C·v vs the oracle's C v: {w_cv:e}");
    assert!(w_skew < 1e-10, "Ṁ − 2C not skew: {w_skew:e}");
    assert!(w_sum < 1e-10, "C + Cᵀ vs Ṁ: {w_sum:e}");
    assert!(w_fd < 1e-7, "Ṁ vs finite differences: {w_fd:e}");
}

#[test]
fn joint_space_terms_agree_with_the_separate_functions() {
    let model = Solo12::default();
    let mut rng = Rng::new(0x5010_0014);
    for _ in 0..10 {
        let (q, v, _) = state(&mut rng);
        let (mut m, mut c, mut g) = (SMatrix::zeros(), SMatrix::zeros(), SVector::zeros());
        model.joint_space_terms_into(&q, &v, &mut m, &mut c, &mut g);
        assert!(rel(&m, &model.mass_matrix(&q)) < 1e-12);
        assert!(rel(&c, &model.coriolis_matrix(&q, &v)) < 1e-12);
        assert!(rel(&g, &model.gravity(&q)) < 1e-12);
    }
}

#[test]
fn frames_match_the_oracle() {
    let model = Solo12::default();
    let o = oracle();
    let frames = <Solo12 as FrameKinematics<NV, f64, NQ>>::FRAMES;
    // The twelve link frames, then the four feet (named frames: the merged URDF foot links).
    assert_eq!(frames.len(), 16, "{frames:?}");
    assert_eq!(frames[12], "FL_FOOT");
    let mut rng = Rng::new(0x5010_0015);
    let (mut w_pose, mut w_jac, mut w_rate) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..STATES {
        let (q, v, _) = state(&mut rng);
        // The oracle lists the root body first; the named frames after the link frames.
        let poses: Vec<_> = (o.body_poses(&q).into_iter().skip(1))
            .chain(o.named_frame_poses(&q))
            .collect();
        let jacs: Vec<_> = (o.body_jacobians(&q).into_iter().skip(1))
            .chain(o.named_frame_jacobians(&q))
            .collect();
        for k in 0..frames.len() {
            let (mut r, mut p) = (SMatrix::<f64, 3, 3>::zeros(), SVector::<f64, 3>::zeros());
            model.frame_pose_into(k, &q, &mut r, &mut p).unwrap();
            let mut j = SMatrix::<f64, 6, NV>::zeros();
            model.frame_jacobian_into(k, &q, &mut j).unwrap();
            let (ro, po) = poses[k];
            w_pose = w_pose.max((r - ro).amax()).max(rel(&p, &po));
            w_jac = w_jac.max(rel(&j, &jacs[k]));
            // J v is the rate of the pose: the origin's velocity and ω from Ṙ Rᵀ.
            let h = 1e-6;
            let (mut rp, mut pp) = (SMatrix::<f64, 3, 3>::zeros(), SVector::<f64, 3>::zeros());
            let (mut rm, mut pm) = (SMatrix::<f64, 3, 3>::zeros(), SVector::<f64, 3>::zeros());
            model
                .frame_pose_into(k, &floating::integrate(&q, &v, h), &mut rp, &mut pp)
                .unwrap();
            model
                .frame_pose_into(k, &floating::integrate(&q, &v, -h), &mut rm, &mut pm)
                .unwrap();
            let pd = (pp - pm) / (2.0 * h);
            let w = ((rp - rm) / (2.0 * h)) * r.transpose();
            let jv = j * v;
            let fd = SVector::<f64, 6>::new(pd.x, pd.y, pd.z, w[(2, 1)], w[(0, 2)], w[(1, 0)]);
            w_rate = w_rate.max(rel(&jv, &fd));
        }
    }
    eprintln!(
        "solo12 frames: pose {w_pose:.1e}, Jacobian {w_jac:.1e}, J v vs pose rate {w_rate:.1e}"
    );
    assert!(
        w_pose < 1e-10 && w_jac < 1e-10,
        "pose {w_pose:e}, Jacobian {w_jac:e}"
    );
    assert!(w_rate < 1e-7, "J v vs the rate of the pose: {w_rate:e}");
    let mut j = SMatrix::<f64, 6, NV>::zeros();
    assert!(model
        .frame_jacobian_into(16, &SVector::zeros(), &mut j)
        .is_err());
}

/// Worst errors of a task against the oracle's named frame `k` (rows `rows` of its Jacobian
/// and `J̇ v`) and against central differences of the task's `x` along `q ⊕ v t` (position
/// rows): `[x, J, J̇ v, J v (differences), J̇ v (differences), J̇·v vs J̇ v]`.
fn task_errors<T: TaskMap<NV, M, f64, NQ>, const M: usize>(
    task: &T,
    o: &FloatingOracle<NV, NQ>,
    k: usize,
    rows: &[usize],
    seed: u64,
) -> [f64; 6] {
    let mut rng = Rng::new(seed);
    let mut worst = [0.0f64; 6];
    for _ in 0..STATES {
        let (q, v, _) = state(&mut rng);
        let x = task.value(&q);
        let j = task.jacobian(&q);
        let jdv = task.jacobian_dot_qd(&q, &v);
        let (ro, po) = o.named_frame_poses(&q)[k];
        let jo = o.named_frame_jacobians(&q)[k];
        let jdvo = o.named_frame_jdot_v(&q, &v)[k];
        let mut e = [0.0f64; 6];
        e[0] = rel(&x.fixed_rows::<3>(0).into_owned(), &po);
        if T::ORIENTATION == Some(3) {
            let phi = x.fixed_rows::<3>(3).into_owned();
            e[0] = e[0].max((so3::exp(&phi) - ro).amax());
        }
        let pick = |m: &SMatrix<f64, 6, NV>| SMatrix::<f64, M, NV>::from_fn(|r, c| m[(rows[r], c)]);
        e[1] = rel(&j, &pick(&jo));
        e[2] = rel(&jdv, &SVector::<f64, M>::from_fn(|r, _| jdvo[rows[r]]));
        // Along q ⊕ v t with v constant, ẋ = J v and ẍ = J̇ v.
        let h = 1e-4;
        let xp = task.value(&floating::integrate(&q, &v, h));
        let xm = task.value(&floating::integrate(&q, &v, -h));
        let (p, pp, pm) = (
            [0, 1, 2].map(|r| x[r]),
            [0, 1, 2].map(|r| xp[r]),
            [0, 1, 2].map(|r| xm[r]),
        );
        // J v by a smaller step: the first difference's O(h²) error is the larger one.
        let h1 = 1e-6;
        let (x1p, x1m) = (
            task.value(&floating::integrate(&q, &v, h1)),
            task.value(&floating::integrate(&q, &v, -h1)),
        );
        let fd1 = SVector::<f64, 3>::from_fn(|r, _| (x1p[r] - x1m[r]) / (2.0 * h1));
        let fd2 = SVector::<f64, 3>::from_fn(|r, _| (pp[r] - 2.0 * p[r] + pm[r]) / (h * h));
        e[3] = rel(&(j * v).fixed_rows::<3>(0).into_owned(), &fd1);
        e[4] = rel(&jdv.fixed_rows::<3>(0).into_owned(), &fd2);
        e[5] = rel(&(task.jacobian_dot(&q, &v) * v), &jdv);
        for (w, e) in worst.iter_mut().zip(e) {
            *w = w.max(e);
        }
    }
    worst
}

#[test]
fn foot_tasks_match_the_oracle() {
    let model = Solo12::default();
    let o = oracle();
    let names = [
        "x",
        "J",
        "J̇ v",
        "J v (differences)",
        "J̇ v (differences)",
        "J̇·v",
    ];
    let bounds = [1e-10, 1e-10, 1e-10, 1e-7, 1e-5, 1e-10];
    // Named frames in order FL, FR, HL, HR (the oracle's named-frame index).
    let feet = [
        task_errors(&model.fl_foot(), &o, 0, &[0, 1, 2], 0x5010_0016),
        task_errors(&model.fr_foot(), &o, 1, &[0, 1, 2], 0x5010_0017),
        task_errors(&model.hl_foot(), &o, 2, &[0, 1, 2], 0x5010_0018),
        task_errors(&model.hr_foot(), &o, 3, &[0, 1, 2], 0x5010_0019),
        task_errors(
            &model.fl_foot_pose(),
            &o,
            0,
            &[0, 1, 2, 3, 4, 5],
            0x5010_001a,
        ),
    ];
    for (t, w) in ["fl_foot", "fr_foot", "hl_foot", "hr_foot", "fl_foot_pose"]
        .iter()
        .zip(feet)
    {
        eprintln!("solo12 task {t} over {STATES} states: {names:?} = {w:?}");
        for ((n, e), b) in names.iter().zip(w).zip(bounds) {
            assert!(e < b, "{t}: {n} worst relative error {e:e} (bound {b:e})");
        }
    }
    assert_eq!(
        <Solo12FlFootPose as TaskMap<NV, 6, f64, NQ>>::ORIENTATION,
        Some(3)
    );
}
