//! The runtime traits in single precision (issue 15): a pendulum written by hand the way the
//! generated f32 code is (concrete `f32`, the `codegen_f32` facade), used through the traits'
//! provided methods and through a function generic over the scalar that also takes an f64
//! bundled model.

use iqv_models::planar2::Planar2;
use iqv_runtime::codegen_f32::*;
use iqv_runtime::Real;

/// A point mass `m` on a massless rod `l`, `q = 0` hanging down, viscous friction `b`.
#[derive(Clone, Copy, Debug)]
struct Pendulum {
    m: f32,
    l: f32,
    g: f32,
    b: f32,
}

impl Mechanism<1> for Pendulum {
    const NAME: &'static str = "pendulum";
    const JOINT_NAMES: [&'static str; 1] = ["swing"];
    const PARAMETER_NAMES: &'static [&'static str] = &[];
}

impl Dynamics<1, f32> for Pendulum {
    fn mass_matrix_into(&self, _q: &SVector<f32, 1>, out: &mut SMatrix<f32, 1, 1>) {
        out[(0, 0)] = self.m * self.l * self.l;
    }
    fn coriolis_vector_into(
        &self,
        _q: &SVector<f32, 1>,
        _qd: &SVector<f32, 1>,
        out: &mut SVector<f32, 1>,
    ) {
        out[0] = 0.0;
    }
    fn gravity_into(&self, q: &SVector<f32, 1>, out: &mut SVector<f32, 1>) {
        out[0] = self.m * self.g * self.l * sin(q[0]);
    }
    fn friction_into(&self, qd: &SVector<f32, 1>, out: &mut SVector<f32, 1>) {
        out[0] = self.b * qd[0];
    }
    fn inverse_dynamics_into(
        &self,
        q: &SVector<f32, 1>,
        qd: &SVector<f32, 1>,
        qdd: &SVector<f32, 1>,
        out: &mut SVector<f32, 1>,
    ) {
        let (s, _) = sin_cos(q[0]);
        let ml = self.m * self.l;
        out[0] = mul_add(ml * self.l, qdd[0], mul_add(ml * self.g, s, self.b * qd[0]));
    }
    fn kinetic_energy(&self, _q: &SVector<f32, 1>, qd: &SVector<f32, 1>) -> f32 {
        0.5 * self.m * self.l * self.l * qd[0] * qd[0]
    }
    fn potential_energy(&self, q: &SVector<f32, 1>) -> f32 {
        -self.m * self.g * self.l * cos(q[0])
    }
}

impl Factorizations<1, f32> for Pendulum {
    fn ldlt_from_base_into(
        &self,
        m: &SMatrix<f32, 1, 1>,
        out: &mut Ldlt<1, f32>,
    ) -> Result<(), NotPositiveDefinite> {
        self.ldlt_from_tip_into(m, out)
    }
    fn ldlt_from_tip_into(
        &self,
        m: &SMatrix<f32, 1, 1>,
        out: &mut Ldlt<1, f32>,
    ) -> Result<(), NotPositiveDefinite> {
        let d = m[(0, 0)];
        if !(d > 0.0 && d.is_finite()) {
            return Err(NotPositiveDefinite {
                joint: 0,
                value: d.wide(),
            });
        }
        out.l[(0, 0)] = 1.0;
        out.d[0] = d;
        Ok(())
    }
    fn cholesky_upper_into(
        &self,
        m: &SMatrix<f32, 1, 1>,
        out: &mut SMatrix<f32, 1, 1>,
    ) -> Result<(), NotPositiveDefinite> {
        let mut f = Ldlt::default();
        self.ldlt_from_tip_into(m, &mut f)?;
        out[(0, 0)] = sqrt(f.d[0]);
        Ok(())
    }
    fn ldlt_from_base_dot_into(
        &self,
        _f: &Ldlt<1, f32>,
        mdot: &SMatrix<f32, 1, 1>,
        out: &mut Ldlt<1, f32>,
    ) {
        out.l[(0, 0)] = 0.0;
        out.d[0] = mdot[(0, 0)];
    }
    fn ldlt_from_tip_dot_into(
        &self,
        f: &Ldlt<1, f32>,
        mdot: &SMatrix<f32, 1, 1>,
        out: &mut Ldlt<1, f32>,
    ) {
        self.ldlt_from_base_dot_into(f, mdot, out);
    }
    fn cholesky_upper_dot_into(
        &self,
        phi: &SMatrix<f32, 1, 1>,
        mdot: &SMatrix<f32, 1, 1>,
        out: &mut SMatrix<f32, 1, 1>,
    ) {
        out[(0, 0)] = mdot[(0, 0)] / (2.0 * phi[(0, 0)]);
    }
}

const ARM: Pendulum = Pendulum {
    m: 1.5,
    l: 0.7,
    g: 9.81,
    b: 0.2,
};

/// `‖τ − (M q̈ + C q̇ + G + F)‖∞ / ‖τ‖∞`, widened: generic over the scalar, so it takes the f32
/// pendulum and an f64 generated model alike (the scalar is inferred from the model).
fn relative_residual<const N: usize, S: Real, M: Dynamics<N, S>>(
    model: &M,
    q: &SVector<S, N>,
    qd: &SVector<S, N>,
    qdd: &SVector<S, N>,
) -> f64 {
    let tau = model.inverse_dynamics(q, qd, qdd);
    let parts = model.mass_matrix(q) * qdd
        + model.coriolis_vector(q, qd)
        + model.gravity(q)
        + model.friction(qd);
    (tau - parts).amax().wide() / tau.amax().wide()
}

#[test]
fn the_f32_pendulum_matches_its_closed_form_in_f64() {
    let (m, l, g, b) = (ARM.m.wide(), ARM.l.wide(), ARM.g.wide(), ARM.b.wide());
    let eps = f64::from(f32::EPSILON);
    for i in 0..200 {
        let q = f32::of(-3.0 + 0.03 * f64::from(i));
        let qd = f32::of(2.0 - 0.02 * f64::from(i));
        let qdd = f32::of(0.5 * f64::from(i % 7) - 1.5);
        let (q64, qd64, qdd64) = (q.wide(), qd.wide(), qdd.wide());
        let tau = ARM.inverse_dynamics(
            &SVector::from([q]),
            &SVector::from([qd]),
            &SVector::from([qdd]),
        )[0];
        let want = m * l * l * qdd64 + m * g * l * q64.sin() + b * qd64;
        let scale = m * l * l * qdd64.abs() + m * g * l + b * qd64.abs();
        assert!(
            (tau.wide() - want).abs() <= 8.0 * eps * scale,
            "τ at q = {q}"
        );

        let e = ARM.total_energy(&SVector::from([q]), &SVector::from([qd]));
        let e_want = 0.5 * m * l * l * qd64 * qd64 - m * g * l * q64.cos();
        let e_scale = 0.5 * m * l * l * qd64 * qd64 + m * g * l;
        assert!(
            (e.wide() - e_want).abs() <= 8.0 * eps * e_scale,
            "E at q = {q}"
        );
    }
}

#[test]
fn provided_methods_and_generic_code_take_either_scalar() {
    // f32 pendulum: the fused inverse dynamics against the four parts, to rounding.
    let r32 = relative_residual(
        &ARM,
        &SVector::from([0.4f32]),
        &SVector::from([-1.1f32]),
        &SVector::from([2.5f32]),
    );
    assert!(r32 < 1e-6, "{r32:e}");
    // The bundled f64 model through the same function: rounding of f64.
    let r64 = relative_residual(
        &Planar2::default(),
        &SVector::from([0.4, -0.2]),
        &SVector::from([-1.1, 0.3]),
        &SVector::from([2.5, -0.7]),
    );
    assert!(r64 < 1e-14, "{r64:e}");
}

#[test]
fn f32_factorizations_and_their_errors() {
    let m = ARM.mass_matrix(&SVector::from([0.3f32]));
    let mut f = Ldlt::<1, f32>::default();
    ARM.ldlt_from_base_into(&m, &mut f).expect("positive pivot");
    assert_eq!(f.d[0], ARM.m * ARM.l * ARM.l);
    let mut phi = SMatrix::<f32, 1, 1>::zeros();
    ARM.cholesky_upper_into(&m, &mut phi)
        .expect("positive pivot");
    assert!((phi[(0, 0)] * phi[(0, 0)] - m[(0, 0)]).abs() <= 2.0 * f32::EPSILON * m[(0, 0)]);
    // The error carries the exact pivot, widened to f64.
    let bad = SMatrix::<f32, 1, 1>::new(-0.1);
    let err = ARM.ldlt_from_tip_into(&bad, &mut f).unwrap_err();
    assert_eq!(err.value, f64::from(-0.1f32));
    assert!(err.to_string().contains("not positive definite"), "{err}");
}
