//! Joint-space IQV controllers: the torque form against the quasi-velocity form, the identities
//! of the IQV note (§3, §4.4), skew-symmetry of the quasi-velocity Coriolis matrices, and error
//! values instead of NaN.

use iqv_runtime::control::joint::{Form, Gains, GvcWeighting, JointController, Law, Ordering};
use iqv_runtime::control::{ControlError, Index};
use iqv_runtime::nalgebra::{SMatrix, SVector};
use iqv_runtime::trajectory::Quintic;
use iqv_runtime::{CoriolisMatrix, Dynamics, Factorizations, Ldlt, MassMatrixDot};
use iqv_tests::rng::Rng;

const LAWS: [Law; 5] = [
    Law::Classical,
    Law::Gvc(GvcWeighting::R1),
    Law::Gvc(GvcWeighting::R2),
    Law::Nqv,
    Law::Ngvc,
];

fn gains<const N: usize>(rng: &mut Rng) -> Gains<N> {
    Gains {
        kd: rng.svector(1.0, 20.0),
        slope: rng.svector(5.0, 30.0),
        kp: rng.svector(10.0, 200.0),
    }
}

fn forms_agree<
    const N: usize,
    M: Dynamics<N> + CoriolisMatrix<N> + MassMatrixDot<N> + Factorizations<N> + Default,
>(
    model: &str,
) {
    let m = M::default();
    let mut rng = Rng::new(0xc0 + model.len() as u64);
    for _ in 0..100 {
        let traj = Quintic::new(rng.svector(-2.0, 2.0), rng.svector(-2.0, 2.0), 1.0).unwrap();
        let (q, qd, _) = rng.state::<N>();
        let t = rng.uniform(0.0, 1.2);
        let g = gains::<N>(&mut rng);
        for law in LAWS {
            for ordering in [Ordering::FromBase, Ordering::FromTip] {
                let mut c = JointController::new(&m, traj, law, g);
                c.ordering = Some(ordering);
                let torque = c.step(t, &q, &qd).unwrap();
                c.form = Form::QuasiVelocity;
                let quasi = c.step(t, &q, &qd).unwrap();
                let err = (torque - quasi).amax();
                assert!(
                    err <= 1e-8 * (1.0 + torque.amax()),
                    "{model} {law:?} {ordering:?}: torque {torque} vs quasi-velocity {quasi}"
                );
            }
        }
        // NQV eliminated from the base is NGVC.
        let mut nqv_base = JointController::new(&m, traj, Law::Nqv, g);
        nqv_base.ordering = Some(Ordering::FromBase);
        let a = nqv_base.step(t, &q, &qd).unwrap();
        let b = JointController::new(&m, traj, Law::Ngvc, g)
            .step(t, &q, &qd)
            .unwrap();
        assert!(
            (a - b).amax() <= 1e-9 * (1.0 + a.amax()),
            "{model}: NQV from base ≠ NGVC"
        );
        // GVC from the tip reports the articulated inertias D_k as its pivots.
        let mut gvc_tip = JointController::new(&m, traj, Law::Gvc(GvcWeighting::R1), g);
        gvc_tip.ordering = Some(Ordering::FromTip);
        gvc_tip.step(t, &q, &qd).unwrap();
        let mut f = Ldlt::<N>::default();
        m.ldlt_from_tip_into(&m.mass_matrix(&q), &mut f).unwrap();
        // The controller's M comes from `joint_space_terms`, whose body is emitted (and
        // rounded, e.g. by fused multiply-adds) independently of `mass_matrix`.
        let pivots = gvc_tip.last().pivots;
        assert!(
            (pivots - f.d).amax() <= 1e-12 * f.d.amax(),
            "{model}: {pivots:?} vs {:?}",
            f.d
        );
    }
}

/// §4.4: with a scalar k_D = κI every normalized law has velocity gain κM, so NQV, NGVC and
/// GVC-R2 give the same torque: feedforward + κ M s + k_P e.
fn scalar_gain_identity<
    const N: usize,
    M: Dynamics<N> + CoriolisMatrix<N> + MassMatrixDot<N> + Factorizations<N> + Default,
>(
    model: &str,
) {
    let m = M::default();
    let mut rng = Rng::new(0x44);
    for _ in 0..50 {
        let traj = Quintic::new(rng.svector(-2.0, 2.0), rng.svector(-2.0, 2.0), 1.0).unwrap();
        let (q, qd, _) = rng.state::<N>();
        let t = rng.uniform(0.0, 1.0);
        let mut g = gains::<N>(&mut rng);
        g.kd = SVector::repeat(7.5);
        let torques: Vec<_> = [Law::Nqv, Law::Ngvc, Law::Gvc(GvcWeighting::R2)]
            .into_iter()
            .map(|law| {
                JointController::new(&m, traj, law, g)
                    .step(t, &q, &qd)
                    .unwrap()
            })
            .collect();
        for w in torques.windows(2) {
            assert!(
                (w[0] - w[1]).amax() <= 1e-8 * (1.0 + w[0].amax()),
                "{model}: {} vs {}",
                w[0],
                w[1]
            );
        }
        // R1 does not have the property (unless M is diagonal).
        let mut classical = JointController::new(&m, traj, Law::Classical, g);
        let cl = classical.step(t, &q, &qd).unwrap();
        let s = classical.last().s;
        let e = classical.last().e;
        let kappa_m = (m.mass_matrix(&q) - SMatrix::identity()) * s * 7.5;
        let want = cl + kappa_m + g.kp.component_mul(&e);
        assert!(
            (torques[0] - want).amax() <= 1e-8 * (1.0 + want.amax()),
            "{model}: κM identity"
        );
    }
}

/// C_ϑ = Φ⁻ᵀ C Φ⁻¹ − Φ̇ Φ⁻¹ is skew for both normalized factors; Ṅ − 2C_ν is skew for GVC.
fn quasi_velocity_coriolis_is_skew<
    const N: usize,
    M: Dynamics<N> + CoriolisMatrix<N> + MassMatrixDot<N> + Factorizations<N> + Default,
>(
    model: &str,
) {
    let m = M::default();
    let mut rng = Rng::new(0x5e);
    for _ in 0..100 {
        let (q, qd, _) = rng.state::<N>();
        let mm = m.mass_matrix(&q);
        let md = m.mass_matrix_dot(&q, &qd);
        let c = m.coriolis_matrix(&q, &qd);
        let scale = 1.0 + c.amax() + md.amax();
        // NGVC
        let (mut phi, mut phid) = (SMatrix::<f64, N, N>::zeros(), SMatrix::<f64, N, N>::zeros());
        m.cholesky_upper_into(&mm, &mut phi).unwrap();
        m.cholesky_upper_dot_into(&phi, &md, &mut phid);
        // NQV: Φ_Q = D^½ W
        let (mut f, mut fd) = (Ldlt::<N>::default(), Ldlt::<N>::default());
        m.ldlt_from_tip_into(&mm, &mut f).unwrap();
        m.ldlt_from_tip_dot_into(&f, &md, &mut fd);
        let sd = f.d.map(f64::sqrt);
        let phi_q = SMatrix::from_diagonal(&sd) * f.l;
        let phi_q_dot = SMatrix::from_diagonal(&(fd.d.component_div(&sd) * 0.5)) * f.l
            + SMatrix::from_diagonal(&sd) * fd.l;
        for (name, p, pd) in [("NGVC", phi, phid), ("NQV", phi_q, phi_q_dot)] {
            let pi = p.try_inverse().unwrap();
            let c_theta = pi.transpose() * c * pi - pd * pi;
            let asym = (c_theta + c_theta.transpose()).amax();
            assert!(
                asym <= 1e-8 * scale,
                "{model} {name}: C_ϑ + C_ϑᵀ = {asym:e}"
            );
        }
        // GVC: C_ν = Υᵀ(CΥ + MΥ̇), Ṅ − 2C_ν skew.
        let (mut b, mut bd) = (Ldlt::<N>::default(), Ldlt::<N>::default());
        m.ldlt_from_base_into(&mm, &mut b).unwrap();
        m.ldlt_from_base_dot_into(&b, &md, &mut bd);
        let ups = b.l.transpose().try_inverse().unwrap();
        let ups_dot = -(ups * bd.l.transpose() * ups);
        let c_nu = ups.transpose() * (c * ups + mm * ups_dot);
        let k = SMatrix::from_diagonal(&bd.d) - c_nu * 2.0;
        let asym = (k + k.transpose()).amax();
        assert!(
            asym <= 1e-8 * scale * (1.0 + mm.amax()),
            "{model} GVC: Ṅ − 2C_ν not skew ({asym:e})"
        );
    }
}

macro_rules! models {
    ($($module:ident :: $ty:ident [$n:literal]),* $(,)?) => {$(
        mod $module {
            type M = iqv_models::$module::$ty;
            #[test]
            fn torque_and_quasi_velocity_forms_agree() {
                super::forms_agree::<$n, M>(stringify!($module));
            }
            #[test]
            fn normalized_laws_share_the_scalar_gain_identity() {
                super::scalar_gain_identity::<$n, M>(stringify!($module));
            }
            #[test]
            fn quasi_velocity_coriolis_matrices_are_skew() {
                super::quasi_velocity_coriolis_is_skew::<$n, M>(stringify!($module));
            }
        }
    )*};
}

iqv_tests::bundled_models!(models);

#[test]
fn an_indefinite_model_is_an_error_not_nan() {
    use iqv_models::planar2::{Planar2, Planar2Params};
    let bad = Planar2::new(Planar2Params {
        m2: -50.0,
        ..Planar2Params::default()
    });
    let traj = Quintic::new(SVector::from([0.0, 0.0]), SVector::from([1.0, 1.0]), 1.0).unwrap();
    let g = Gains {
        kd: SVector::repeat(10.0),
        slope: SVector::repeat(15.0),
        kp: SVector::repeat(150.0),
    };
    for law in LAWS {
        let mut c = JointController::new(&bad, traj, law, g);
        let r = c.step(0.1, &SVector::from([0.2, 0.3]), &SVector::zeros());
        assert!(
            matches!(r, Err(ControlError::NotPositiveDefinite(_))),
            "{law:?}: {r:?}"
        );
    }
    let good = Planar2::default();
    let mut c = JointController::new(&good, traj, Law::Nqv, g);
    let r = c.step(0.1, &SVector::from([f64::NAN, 0.3]), &SVector::zeros());
    // The input and the joint are named.
    assert!(
        matches!(
            r,
            Err(ControlError::NonFiniteValue {
                quantity: "q",
                index: Index::Joint(0),
                ..
            })
        ),
        "{r:?}"
    );
}
