//! Mimic joints (issue 13, increment 5): the gripper fixture (`tests/models/gripper.yaml`, six
//! joints of which three mimic others, one through a chain) generated with run-time parameters,
//! against the independent oracle reduced by its own incidence (`iqv_tests::oracle_mimic`) at
//! 100 random states; the skew property of `Ṁ_r − 2C_r`; energy conservation of a passive run;
//! link poses, Jacobians and the task against the oracle's poses; the generated forward dynamics
//! (`LᵀDL` on `M_r`'s elimination tree) against the oracle's and `M_r⁻¹ M_r = I`.

use iqv_runtime::nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use iqv_runtime::{
    CoriolisMatrix, Dynamics, Factorizations, ForwardDynamics, FrameKinematics, Ldlt,
    MassMatrixDot, Mechanism, TaskMap,
};
use iqv_tests::imported::gripper::{Gripper, GripperParams};
use iqv_tests::oracle_mimic::Reduced;
use iqv_tests::rng::Rng;
use iqv_tests::workspace_root;

const STATES: usize = 100;
const REL: f64 = 1e-9;

fn oracle(params: Option<&[f64]>) -> Reduced<6, 3> {
    let path = workspace_root().join("tests/models/gripper.yaml");
    let (m, _) = iqv_compiler::load_model(&path).unwrap_or_else(|e| panic!("{e}"));
    Reduced::new(&m.numeric(params)).unwrap()
}

fn close<const R: usize, const C: usize>(
    what: &str,
    a: &SMatrix<f64, R, C>,
    b: &SMatrix<f64, R, C>,
    scale: f64,
) {
    let err = (a - b).amax();
    assert!(
        err <= REL * (1.0 + scale),
        "{what}: error {err:e}\ngenerated {a}oracle {b}"
    );
}

#[test]
fn mimic_joints_are_no_coordinates() {
    assert_eq!(Gripper::JOINT_NAMES, ["shoulder", "wrist", "finger_left"]);
    // Every link keeps its frame, the mimic joints' links included.
    assert_eq!(
        Gripper::FRAMES,
        [
            "upper_arm",
            "palm",
            "left_finger",
            "right_finger",
            "left_tip",
            "right_tip"
        ]
    );
    let o = oracle(None);
    // The chain tip_right → tip_left → wrist is resolved: −1.5·(0.5·q_wrist + 0.1).
    assert_eq!(o.a[(5, 1)], -0.75);
    assert!((o.b[5] + 0.15).abs() < 1e-15);
    assert_eq!((o.a[(3, 2)], o.b[3]), (-1.0, 0.002));
}

fn matches_oracle(gen: &Gripper, o: &Reduced<6, 3>, seed: u64) {
    let mut rng = Rng::new(seed);
    for _ in 0..STATES {
        let (q, qd, qdd) = rng.state::<3>();
        let m = gen.mass_matrix(&q);
        close("M", &m, &o.mass_matrix(&q), m.amax());
        assert_eq!(m, m.transpose(), "M not symmetric");
        assert!(m.cholesky().is_some(), "M not positive definite at {q}");
        let g = o.gravity(&q);
        close("G", &gen.gravity(&q), &g, g.amax());
        let c = o.coriolis(&q, &qd);
        close("C qd", &gen.coriolis_vector(&q, &qd), &c, c.amax());
        let f = o.friction(&qd);
        close("F", &gen.friction(&qd), &f, f.amax());
        let tau = o.inverse_dynamics(&q, &qd, &qdd) + f;
        let scale = (m * qdd).amax() + c.amax() + g.amax() + f.amax();
        close("tau", &gen.inverse_dynamics(&q, &qd, &qdd), &tau, scale);

        // The Christoffel C reproduces C qd; Ṁ_r − 2C_r is skew; Ṁ_r is the rate of the
        // oracle's M_r along qd.
        let cm = gen.coriolis_matrix(&q, &qd);
        close("C(q, qd) qd", &(cm * qd), &c, c.amax());
        let md = gen.mass_matrix_dot(&q, &qd);
        let x = rng.svector::<3>(-1.0, 1.0);
        let skew = x.dot(&((md - 2.0 * cm) * x));
        assert!(
            skew.abs() < 1e-9 * (1.0 + md.amax() + cm.amax()),
            "xᵀ(Ṁ−2C)x = {skew:e}"
        );
        let n = md - 2.0 * cm;
        assert!(
            (n + n.transpose()).amax() < 1e-9 * (1.0 + n.amax()),
            "Ṁ−2C not skew: {n}"
        );
        let h = 1e-6;
        let fd = (o.mass_matrix(&(q + qd * h)) - o.mass_matrix(&(q - qd * h))) / (2.0 * h);
        let err = (md - fd).amax();
        assert!(
            err < 1e-6 * (1.0 + md.amax()),
            "Ṁ vs finite difference {err:e}"
        );

        // The generated forward dynamics (LᵀDL on M_r's elimination tree) against the
        // oracle's own reduced solve, its M_r⁻¹, and the generated M_r = L D Lᵀ.
        let tau = rng.svector::<3>(-2.0, 2.0);
        let want = o
            .forward_dynamics(&q, &qd, &tau)
            .expect("M_r positive definite");
        let got = gen
            .forward_dynamics(&q, &qd, &tau)
            .expect("M_r positive definite");
        assert!(
            (got - want).amax() < 1e-10 * (1.0 + want.amax()),
            "q̈ {got} vs {want}"
        );
        let residual = o.mass_matrix(&q) * got + o.coriolis(&q, &qd) + g + f - tau;
        assert!(
            residual.amax() < 1e-10 * (1.0 + tau.amax() + g.amax()),
            "M_r q̈ + C q̇ + G + F − τ = {residual}"
        );
        let mut inv = SMatrix::<f64, 3, 3>::zeros();
        gen.inverse_mass_matrix_into(&q, &mut inv)
            .expect("M_r positive definite");
        let eye = SMatrix::<f64, 3, 3>::identity();
        assert!((inv * m - eye).amax() < 1e-10, "M_r⁻¹ M_r = {}", inv * m);
        let mut f = Ldlt::default();
        gen.ldlt_from_base_into(&m, &mut f)
            .expect("M_r positive definite");
        let ldl = f.l * SMatrix::from_diagonal(&f.d) * f.l.transpose();
        assert!((ldl - m).amax() < 1e-12 * (1.0 + m.amax()), "L D Lᵀ ≠ M_r");

        let ke = gen.kinetic_energy(&q, &qd);
        assert!(
            (ke - o.kinetic_energy(&q, &qd)).abs() < REL * (1.0 + ke.abs()),
            "T"
        );
        assert!(
            (ke - 0.5 * qd.dot(&(m * qd))).abs() < REL * (1.0 + ke.abs()),
            "T ≠ ½q̇ᵀMq̇"
        );
        let v = gen.potential_energy(&q);
        assert!(
            (v - o.potential_energy(&q)).abs() < REL * (1.0 + v.abs()),
            "V"
        );
    }
}

#[test]
fn reduced_dynamics_match_the_reduced_oracle() {
    matches_oracle(&Gripper::default(), &oracle(None), 0x13_05);
}

/// The multiplier `tip_ratio` and offset `tip_bias` are run-time parameters: changed, the
/// generated model follows the oracle evaluated at the new values.
#[test]
fn run_time_mimic_parameters() {
    let params = GripperParams {
        tip_ratio: -1.3,
        tip_bias: 0.4,
        m_tip: 0.05,
        ..GripperParams::default()
    };
    let values = [
        params.m_arm,
        params.m_palm,
        params.m_finger,
        params.m_tip,
        params.tip_ratio,
        params.tip_bias,
    ];
    let o = oracle(Some(&values));
    assert_eq!(o.a[(4, 1)], -1.3);
    matches_oracle(&Gripper::new(params), &o, 0x13_06);
}

#[test]
fn frames_and_task_follow_the_mimic_joints() {
    let gen = Gripper::default();
    let o = oracle(None);
    let task = gen.pinch();
    let mut rng = Rng::new(0x13_07);
    for _ in 0..STATES {
        let (q, qd, _) = rng.state::<3>();
        let h = 1e-6;
        let poses = o.link_poses(&q);
        let (plus, minus) = (o.link_poses(&(q + qd * h)), o.link_poses(&(q - qd * h)));
        for (k, (want_r, want_p)) in poses.iter().enumerate() {
            let (mut r, mut p) = (Matrix3::zeros(), Vector3::zeros());
            gen.frame_pose_into(k, &q, &mut r, &mut p).unwrap();
            assert!(
                (r - want_r).amax() < 1e-12 && (p - want_p).amax() < 1e-12,
                "frame {}: pose\n{r}{p} vs\n{want_r}{want_p}",
                Gripper::FRAMES[k]
            );
            let mut j = SMatrix::<f64, 6, 3>::zeros();
            gen.frame_jacobian_into(k, &q, &mut j).unwrap();
            let v = j * qd;
            let pdot = (plus[k].1 - minus[k].1) / (2.0 * h);
            let w = (plus[k].0 - minus[k].0) / (2.0 * h) * want_r.transpose();
            let omega = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
            let (lin, ang) = (v.fixed_rows::<3>(0), v.fixed_rows::<3>(3));
            assert!(
                (lin - pdot).amax() < 1e-6 * (1.0 + pdot.amax())
                    && (ang - omega).amax() < 1e-6 * (1.0 + omega.amax()),
                "frame {}: v {lin} ω {ang} vs {pdot} {omega}",
                Gripper::FRAMES[k]
            );
        }
        // pinch = [x, y, z] of a point on the right tip, and the tip's joint variable
        // (−0.75·q_wrist − 0.15): value, Jacobian and J̇q̇ against the oracle.
        let (r, p) = poses[5];
        let point = |pose: &(Matrix3<f64>, Vector3<f64>), qw: f64| {
            let x = pose.1 + pose.0 * Vector3::new(0.02, 0.0, 0.0);
            SVector::<f64, 4>::new(x[0], x[1], x[2], -0.75 * qw - 0.15)
        };
        let want = point(&(r, p), q[1]);
        assert!((task.value(&q) - want).amax() < 1e-12, "pinch value");
        let xdot =
            (point(&plus[5], q[1] + qd[1] * h) - point(&minus[5], q[1] - qd[1] * h)) / (2.0 * h);
        let jac = task.jacobian(&q);
        assert!(
            (jac * qd - xdot).amax() < 1e-6 * (1.0 + xdot.amax()),
            "pinch J"
        );
        let jd = (task.jacobian(&(q + qd * h)) - task.jacobian(&(q - qd * h))) / (2.0 * h);
        let jdqd = task.jacobian_dot_qd(&q, &qd);
        assert!(
            (jdqd - jd * qd).amax() < 1e-6 * (1.0 + jdqd.amax()),
            "pinch J̇q̇"
        );
    }
}

/// Passive motion (τ = 0, friction off), RK4 over 1 s: the total energy stays constant to 1e-6
/// of the energy scale seen along the run. The oracle's own reduced forward dynamics gives the
/// same trajectory.
#[test]
fn conserves_energy() {
    let gen = Gripper::default();
    let o = oracle(None);
    let accel = |q: &SVector<f64, 3>, qd: &SVector<f64, 3>| {
        let rhs = -(gen.coriolis_vector(q, qd) + gen.gravity(q));
        gen.mass_matrix(q)
            .cholesky()
            .expect("M positive definite")
            .solve(&rhs)
    };
    let mut rng = Rng::new(42);
    let mut q = rng.svector::<3>(-1.5, 1.5);
    let mut qd = rng.svector::<3>(-1.0, 1.0);
    let e0 = gen.total_energy(&q, &qd);
    let v0 = gen.potential_energy(&q);
    let (dt, steps) = (2.5e-4, 4000);
    let (mut drift, mut scale) = (0.0f64, gen.kinetic_energy(&q, &qd));
    for _ in 0..steps {
        iqv_tests::ode::rk4_step(&mut q, &mut qd, dt, accel);
        drift = drift.max((gen.total_energy(&q, &qd) - e0).abs());
        scale = scale
            .max(gen.kinetic_energy(&q, &qd))
            .max((gen.potential_energy(&q) - v0).abs());
        // The oracle's reduced forward dynamics (friction included, so compare without it:
        // at τ = F the friction cancels).
        let tau = o.friction(&qd);
        let want = o
            .forward_dynamics(&q, &qd, &tau)
            .expect("M_r positive definite");
        let got = accel(&q, &qd);
        assert!(
            (got - want).amax() < 1e-8 * (1.0 + want.amax()),
            "q̈ {got} vs {want}"
        );
    }
    println!(
        "gripper: energy drift {:.2e} of scale {scale:.3e} J over 1 s",
        drift / scale
    );
    assert!(
        drift <= 1e-6 * scale,
        "energy drift {drift:e} J of {scale:e} J"
    );
    assert!(scale > 1e-3, "the run moved: scale {scale:e} J");
}
