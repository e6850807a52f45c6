//! `smc::factored::project_with_factor` on the generated `L N Lᵀ` of `M` for every task of the
//! bundled models at 100 random states: `Ω` against `J M⁻¹ Jᵀ` with nalgebra's inverse of the
//! generated `M` (1e-10 relative), positive definite where `J` has full row rank, and the
//! projection against `smc::project`; a task with more rows than joints is singular.

use iqv_runtime::control::{ControlError, Index};
use iqv_runtime::nalgebra::SMatrix;
use iqv_runtime::smc::factored::project_with_factor;
use iqv_runtime::smc::project;
use iqv_runtime::{CoriolisMatrix, Dynamics, Factorizations, Ldlt, MassMatrixDot, TaskMap};
use iqv_tests::rng::Rng;

const TOL: f64 = 1e-10;

fn close<const R: usize, const C: usize>(
    what: &str,
    a: &SMatrix<f64, R, C>,
    b: &SMatrix<f64, R, C>,
    tol: f64,
) {
    let err = (a - b).amax();
    assert!(err <= tol * b.amax(), "{what}: error {err:e}\n{a}{b}");
}

fn check<const N: usize, const M: usize, Mdl, F>(model: &Mdl, task: F)
where
    Mdl: Dynamics<N> + CoriolisMatrix<N> + MassMatrixDot<N> + Factorizations<N>,
    F: TaskMap<N, M>,
{
    let name = F::NAME;
    let mut rng = Rng::new(0x7a5c + name.len() as u64 + N as u64);
    let mut regular = 0;
    for _ in 0..100 {
        let (q, _, _) = rng.state::<N>();
        let mm = model.mass_matrix(&q);
        let j = task.jacobian(&q);
        let omega_ref = j * mm.try_inverse().expect("M is invertible") * j.transpose();
        let mut f = Ldlt::default();
        model
            .ldlt_from_base_into(&mm, &mut f)
            .expect("M is positive definite");
        let factored = project_with_factor(&f, &j);
        if M > N {
            assert!(
                matches!(
                    factored,
                    Err(ControlError::Singular {
                        quantity: "Φ A_n⁻¹ Φᵀ",
                        index: Index::Pivot(p),
                        ..
                    }) if p >= N
                ),
                "{name}: {:?}",
                factored.err()
            );
            continue;
        }
        let conditioned = omega_ref
            .try_inverse()
            .is_some_and(|inv| inv.amax() * omega_ref.amax() < 1e8);
        if !conditioned {
            continue; // near a kinematic singularity: Ω⁻¹ is ill-conditioned
        }
        regular += 1;
        let t = factored.expect("regular task");
        close(&format!("{name}: Ω"), &t.omega, &omega_ref, TOL);
        assert_eq!(t.omega, t.omega.transpose(), "{name}: Ω is symmetric");
        assert!(
            t.omega.cholesky().is_some(),
            "{name}: Ω is positive definite"
        );
        let p = project(&mm, &j).expect("regular task");
        let tol = TOL * p.inertia.amax() * t.omega.amax();
        close(&format!("{name}: M_φ"), &t.inertia, &p.inertia, tol);
        close(&format!("{name}: J^#"), &t.inverse, &p.inverse, tol);
        // Γ = 0 for a square task: compare I + Γ (eigenvalues 1 and 2) relatively.
        let id = SMatrix::<f64, N, N>::identity();
        close(
            &format!("{name}: Γ"),
            &(t.null_space + id),
            &(p.null_space + id),
            tol,
        );
    }
    if M <= N {
        assert!(regular > 50, "{name}: only {regular} regular states");
    }
}

#[test]
fn factored_projection_of_every_task_equals_the_inverted_one() {
    let p2 = iqv_models::planar2_contact::Planar2Contact::default();
    check(&p2, p2.tip());
    let y = iqv_models::yasukawa::Yasukawa::default();
    check(&y, y.tool());
    check(&y, y.position());
    let yh = iqv_models::yasukawa_heavy::YasukawaHeavy::default();
    check(&yh, yh.tool());
    check(&yh, yh.position());
    let puma = iqv_models::puma560::Puma560::default();
    check(&puma, puma.flange());
    let ur5 = iqv_models::ur5::Ur5::default();
    check(&ur5, ur5.flange());
    let panda = iqv_models::panda::Panda::default();
    check(&panda, panda.flange());
}
