//! The chapter's own slider-crank representation (Fung & Chang eq. 27, mapped to the standard
//! sign, mechanisms.md §5): the constraint-equivalent `M`, `N_C`, `N_G` it prints, not the
//! rigid-body ones the generated model derives. On the manifold both give the same motion
//! (`LᵀM_chapter L = LᵀM_exact L`), but their full equations differ by a term along `Φ_Qᵀ`, so
//! the multiplier differs: `λ_std(chapter) − λ_std(exact) = μ = m2 (g + ÿ_G)` (§5 finding 4).
//! That is what the chapter's `λ_d = 15` refers to. Constraints, the reduced map and the
//! outputs are the generated model's (the chapter's Φ, L and L̇ are the same, §5 finding 5).

use iqv_models::slider_crank::SliderCrank;
use iqv_runtime::constrained::SingularConfiguration;
use iqv_runtime::nalgebra::{SMatrix, SVector};
use iqv_runtime::{Constraints, CoriolisMatrix, Dynamics, Mechanism, ReducedMap};

/// g of the generated model (the YAML's gravity) \[R\].
const G: f64 = 9.81;

/// The slider-crank in the chapter's representation (standard sign: `M = −M_paper`, etc.).
#[derive(Clone, Debug, Default)]
pub struct ChapterSliderCrank {
    /// The generated model: parameters, constraints, L, L̇ and x_B.
    pub exact: SliderCrank,
}

impl ChapterSliderCrank {
    fn terms(
        &self,
        q: &SVector<f64, 2>,
        qd: &SVector<f64, 2>,
    ) -> (SMatrix<f64, 2, 2>, SMatrix<f64, 2, 2>, SVector<f64, 2>) {
        let p = self.exact.params();
        let (m1, m2, mb, r, l) = (p.m1, p.m2, p.mb, p.r, p.l);
        let (sp, cp) = q[0].sin_cos();
        let (st, ct) = q[1].sin_cos();
        let (dp, dt) = (qd[0], qd[1]);
        let a = m2 * l * l / 3.0 + mb * l * l * sp * sp;
        let e = (0.5 * m2 + mb) * r * l * st * sp;
        let b = 0.5 * m1 * r * r + (m2 + mb) * r * r * st * st;
        let m = SMatrix::<f64, 2, 2>::new(a, e, e, b);
        // −N_C of eq. (27): the Christoffel matrix of this M (§5 finding 2).
        let c = SMatrix::<f64, 2, 2>::new(
            mb * l * l * dp * sp * cp,
            (0.5 * m2 + mb) * r * l * dt * ct * sp,
            (0.5 * m2 + mb) * r * l * dp * st * cp,
            (m2 + mb) * r * r * dt * st * ct,
        );
        // −N_G: V_chapter = ½ m2 g l sinφ (V_exact − V_chapter = m2 g Φ).
        let g = SVector::<f64, 2>::new(0.5 * m2 * G * l * cp, 0.0);
        (m, c, g)
    }
}

impl Mechanism<2> for ChapterSliderCrank {
    const NAME: &'static str = "slider_crank_chapter";
    const JOINT_NAMES: [&'static str; 2] = ["phi", "theta"];
    const PARAMETER_NAMES: &'static [&'static str] = <SliderCrank as Mechanism<2>>::PARAMETER_NAMES;
}

impl Dynamics<2> for ChapterSliderCrank {
    fn mass_matrix_into(&self, q: &SVector<f64, 2>, out: &mut SMatrix<f64, 2, 2>) {
        *out = self.terms(q, &SVector::zeros()).0;
    }
    fn coriolis_vector_into(
        &self,
        q: &SVector<f64, 2>,
        qd: &SVector<f64, 2>,
        out: &mut SVector<f64, 2>,
    ) {
        *out = self.terms(q, qd).1 * qd;
    }
    fn gravity_into(&self, q: &SVector<f64, 2>, out: &mut SVector<f64, 2>) {
        *out = self.terms(q, &SVector::zeros()).2;
    }
    fn friction_into(&self, _: &SVector<f64, 2>, out: &mut SVector<f64, 2>) {
        *out = SVector::zeros();
    }
    fn inverse_dynamics_into(
        &self,
        q: &SVector<f64, 2>,
        qd: &SVector<f64, 2>,
        qdd: &SVector<f64, 2>,
        out: &mut SVector<f64, 2>,
    ) {
        let (m, c, g) = self.terms(q, qd);
        *out = m * qdd + c * qd + g;
    }
    fn kinetic_energy(&self, q: &SVector<f64, 2>, qd: &SVector<f64, 2>) -> f64 {
        0.5 * qd.dot(&(self.terms(q, qd).0 * qd))
    }
    fn potential_energy(&self, q: &SVector<f64, 2>) -> f64 {
        let p = self.exact.params();
        0.5 * p.m2 * G * p.l * q[0].sin()
    }
}

impl CoriolisMatrix<2> for ChapterSliderCrank {
    fn coriolis_matrix_into(
        &self,
        q: &SVector<f64, 2>,
        qd: &SVector<f64, 2>,
        out: &mut SMatrix<f64, 2, 2>,
    ) {
        *out = self.terms(q, qd).1;
    }
    fn joint_space_terms_into(
        &self,
        q: &SVector<f64, 2>,
        qd: &SVector<f64, 2>,
        m: &mut SMatrix<f64, 2, 2>,
        c: &mut SMatrix<f64, 2, 2>,
        gravity: &mut SVector<f64, 2>,
    ) {
        (*m, *c, *gravity) = self.terms(q, qd);
    }
}

impl Constraints<2, 1> for ChapterSliderCrank {
    const INDEPENDENT: &'static [usize] = <SliderCrank as Constraints<2, 1>>::INDEPENDENT;
    const ACTUATED: &'static [usize] = <SliderCrank as Constraints<2, 1>>::ACTUATED;
    const CLOSED_FORM_STAGES: usize = <SliderCrank as Constraints<2, 1>>::CLOSED_FORM_STAGES;
    fn closed_form_candidates(
        &self,
        stage: usize,
        q: &SVector<f64, 2>,
    ) -> Option<(usize, [f64; 2], bool)> {
        self.exact.closed_form_candidates(stage, q)
    }
    fn applied_forces_into(
        &self,
        q: &SVector<f64, 2>,
        qd: &SVector<f64, 2>,
        out: &mut SVector<f64, 2>,
    ) {
        self.exact.applied_forces_into(q, qd, out);
    }
    fn constraint_into(&self, q: &SVector<f64, 2>, out: &mut SVector<f64, 1>) {
        self.exact.constraint_into(q, out);
    }
    fn constraint_jacobian_into(&self, q: &SVector<f64, 2>, out: &mut SMatrix<f64, 1, 2>) {
        self.exact.constraint_jacobian_into(q, out);
    }
    fn constraint_bias_into(
        &self,
        q: &SVector<f64, 2>,
        qd: &SVector<f64, 2>,
        out: &mut SVector<f64, 1>,
    ) {
        self.exact.constraint_bias_into(q, qd, out);
    }
}

impl ReducedMap<2, 1> for ChapterSliderCrank {
    fn reduced_map_into(
        &self,
        q: &SVector<f64, 2>,
        out: &mut SMatrix<f64, 2, 1>,
    ) -> Result<(), SingularConfiguration> {
        self.exact.reduced_map_into(q, out)
    }
    fn reduced_map_dot_into(
        &self,
        q: &SVector<f64, 2>,
        qd: &SVector<f64, 2>,
        out: &mut SMatrix<f64, 2, 1>,
    ) -> Result<(), SingularConfiguration> {
        self.exact.reduced_map_dot_into(q, qd, out)
    }
}
