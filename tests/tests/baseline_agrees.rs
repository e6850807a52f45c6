//! The benchmark baseline computes the same torques as the generated controllers: otherwise
//! the speed comparison would compare different work.

use iqv_runtime::control::joint::{Gains, GvcWeighting, JointController, Law};
use iqv_runtime::trajectory::{Quintic, Trajectory};
use iqv_tests::oracle::Oracle;
use iqv_tests::rng::Rng;
use iqv_tests::{baseline, workspace_root};

fn check<
    const N: usize,
    M: iqv_runtime::Dynamics<N>
        + iqv_runtime::CoriolisMatrix<N>
        + iqv_runtime::MassMatrixDot<N>
        + iqv_runtime::Factorizations<N>
        + Default,
>(
    name: &str,
) {
    let (model, _) =
        iqv_compiler::load_model(&workspace_root().join(format!("models/{name}.yaml"))).unwrap();
    let o = Oracle::<N>::new(&model.numeric(None)).unwrap();
    let m = M::default();
    let mut rng = Rng::new(3);
    for _ in 0..30 {
        let traj = Quintic::new(rng.svector(-1.0, 1.0), rng.svector(-1.0, 1.0), 1.0).unwrap();
        let g = Gains {
            kd: rng.svector(1.0, 10.0),
            slope: rng.svector(5.0, 20.0),
            kp: rng.svector(10.0, 100.0),
        };
        let (q, qd, _) = rng.state::<N>();
        let t = rng.uniform(0.0, 1.0);
        for law in [
            Law::Classical,
            Law::Gvc(GvcWeighting::R1),
            Law::Gvc(GvcWeighting::R2),
            Law::Nqv,
            Law::Ngvc,
        ] {
            let want = JointController::new(&m, traj, law, g)
                .step(t, &q, &qd)
                .unwrap();
            let got = baseline::torque(&o, law, &g, &traj.sample(t), &q, &qd).unwrap();
            assert!(
                (want - got).amax() < 1e-8 * (1.0 + want.amax()),
                "{name} {law:?}: {want} vs {got}"
            );
        }
    }
}

#[test]
fn baseline_matches_generated_controllers() {
    check::<3, iqv_models::yasukawa::Yasukawa>("yasukawa");
    check::<6, iqv_models::puma560::Puma560>("puma560");
    check::<7, iqv_models::panda::Panda>("panda");
}

#[test]
fn task_baseline_matches_generated_controller() {
    use iqv_runtime::control::operational::{Direct, TaskController, TaskGains};
    use iqv_runtime::nalgebra::SVector;
    use iqv_runtime::TaskMap;
    let (model, _) =
        iqv_compiler::load_model(&workspace_root().join("models/yasukawa.yaml")).unwrap();
    let o = Oracle::<3>::new(&model.numeric(None)).unwrap();
    let m = iqv_models::yasukawa::Yasukawa::default();
    let fk = |q: &SVector<f64, 3>| {
        let p = o.link_poses(q)[2].1;
        SVector::<f64, 5>::from([p[0], p[1], p[2], q[0], q[1] + q[2]])
    };
    let mut rng = Rng::new(8);
    for _ in 0..20 {
        let q = rng.svector::<3>(-1.5, 1.5);
        let qd = rng.svector::<3>(-1.0, 1.0);
        let traj = Quintic::new(m.tool().value(&(q * 0.8)), m.tool().value(&q), 1.0).unwrap();
        let gains = TaskGains {
            kd: SVector::repeat(10.0),
            slope: SVector::repeat(20.0),
            kp: SVector::repeat(20.0),
            damping: 0.25,
        };
        for law in [Law::Classical, Law::Ngvc] {
            let want = TaskController::new(&m, m.tool(), Direct(traj), law, gains)
                .step(0.4, &q, &qd)
                .unwrap();
            let got =
                baseline::task_torque(&o, &fk, law, &gains, &traj.sample(0.4), &q, &qd).unwrap();
            // Finite-difference Jacobians: agreement to their accuracy.
            assert!(
                (want - got).amax() < 1e-4 * (1.0 + want.amax()),
                "{law:?}: {want} vs {got}"
            );
        }
    }
}
