//! Hand-written `f32` models for the controller tests: [`Single`] wraps a generated `f64`
//! model (and [`SingleMap`] one of its task maps), widens each input exactly and rounds each
//! result to `f32`, so the laws' own arithmetic runs in `f32`.

use iqv_runtime::constrained::{Constraints, ReducedMap, SingularConfiguration};
use iqv_runtime::nalgebra::{SMatrix, SVector};
use iqv_runtime::{
    CoriolisMatrix, Dynamics, Factorizations, Ldlt, MassMatrixDot, Mechanism, NotPositiveDefinite,
    Real, TaskMap,
};

/// An `f32` model: the `f64` model `M` evaluated at the widened inputs, its results rounded.
#[derive(Default)]
pub struct Single<M>(pub M);

pub fn wide<const R: usize, const C: usize>(m: &SMatrix<f32, R, C>) -> SMatrix<f64, R, C> {
    m.map(Real::wide)
}

pub fn round<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> SMatrix<f32, R, C> {
    m.map(f32::of)
}

pub fn round_ldlt<const N: usize>(f: &Ldlt<N>) -> Ldlt<N, f32> {
    Ldlt {
        l: round(&f.l),
        d: round(&f.d),
    }
}

pub fn wide_ldlt<const N: usize>(f: &Ldlt<N, f32>) -> Ldlt<N> {
    Ldlt {
        l: wide(&f.l),
        d: wide(&f.d),
    }
}

impl<const N: usize, M: Mechanism<N>> Mechanism<N> for Single<M> {
    const NAME: &'static str = M::NAME;
    const JOINT_NAMES: [&'static str; N] = M::JOINT_NAMES;
    const PARAMETER_NAMES: &'static [&'static str] = M::PARAMETER_NAMES;
}

impl<const N: usize, M: Dynamics<N>> Dynamics<N, f32> for Single<M> {
    fn mass_matrix_into(&self, q: &SVector<f32, N>, out: &mut SMatrix<f32, N, N>) {
        *out = round(&self.0.mass_matrix(&wide(q)));
    }
    fn coriolis_vector_into(
        &self,
        q: &SVector<f32, N>,
        qd: &SVector<f32, N>,
        out: &mut SVector<f32, N>,
    ) {
        *out = round(&self.0.coriolis_vector(&wide(q), &wide(qd)));
    }
    fn gravity_into(&self, q: &SVector<f32, N>, out: &mut SVector<f32, N>) {
        *out = round(&self.0.gravity(&wide(q)));
    }
    fn friction_into(&self, qd: &SVector<f32, N>, out: &mut SVector<f32, N>) {
        *out = round(&self.0.friction(&wide(qd)));
    }
    fn inverse_dynamics_into(
        &self,
        q: &SVector<f32, N>,
        qd: &SVector<f32, N>,
        qdd: &SVector<f32, N>,
        out: &mut SVector<f32, N>,
    ) {
        *out = round(&self.0.inverse_dynamics(&wide(q), &wide(qd), &wide(qdd)));
    }
    fn kinetic_energy(&self, q: &SVector<f32, N>, qd: &SVector<f32, N>) -> f32 {
        f32::of(self.0.kinetic_energy(&wide(q), &wide(qd)))
    }
    fn potential_energy(&self, q: &SVector<f32, N>) -> f32 {
        f32::of(self.0.potential_energy(&wide(q)))
    }
}

impl<const N: usize, M: MassMatrixDot<N>> MassMatrixDot<N, f32> for Single<M> {
    fn mass_matrix_dot_into(
        &self,
        q: &SVector<f32, N>,
        qd: &SVector<f32, N>,
        out: &mut SMatrix<f32, N, N>,
    ) {
        *out = round(&self.0.mass_matrix_dot(&wide(q), &wide(qd)));
    }
}

impl<const N: usize, M: CoriolisMatrix<N>> CoriolisMatrix<N, f32> for Single<M> {
    fn coriolis_matrix_into(
        &self,
        q: &SVector<f32, N>,
        qd: &SVector<f32, N>,
        out: &mut SMatrix<f32, N, N>,
    ) {
        *out = round(&self.0.coriolis_matrix(&wide(q), &wide(qd)));
    }
    fn joint_space_terms_into(
        &self,
        q: &SVector<f32, N>,
        qd: &SVector<f32, N>,
        m: &mut SMatrix<f32, N, N>,
        c: &mut SMatrix<f32, N, N>,
        gravity: &mut SVector<f32, N>,
    ) {
        let (mut m64, mut c64, mut g64) = (SMatrix::zeros(), SMatrix::zeros(), SVector::zeros());
        self.0
            .joint_space_terms_into(&wide(q), &wide(qd), &mut m64, &mut c64, &mut g64);
        (*m, *c, *gravity) = (round(&m64), round(&c64), round(&g64));
    }
}

impl<const N: usize, M: Factorizations<N>> Factorizations<N, f32> for Single<M> {
    fn ldlt_from_base_into(
        &self,
        m: &SMatrix<f32, N, N>,
        out: &mut Ldlt<N, f32>,
    ) -> Result<(), NotPositiveDefinite> {
        let mut f = Ldlt::default();
        self.0.ldlt_from_base_into(&wide(m), &mut f)?;
        *out = round_ldlt(&f);
        Ok(())
    }
    fn ldlt_from_tip_into(
        &self,
        m: &SMatrix<f32, N, N>,
        out: &mut Ldlt<N, f32>,
    ) -> Result<(), NotPositiveDefinite> {
        let mut f = Ldlt::default();
        self.0.ldlt_from_tip_into(&wide(m), &mut f)?;
        *out = round_ldlt(&f);
        Ok(())
    }
    fn cholesky_upper_into(
        &self,
        m: &SMatrix<f32, N, N>,
        out: &mut SMatrix<f32, N, N>,
    ) -> Result<(), NotPositiveDefinite> {
        let mut phi = SMatrix::zeros();
        self.0.cholesky_upper_into(&wide(m), &mut phi)?;
        *out = round(&phi);
        Ok(())
    }
    fn ldlt_from_base_dot_into(
        &self,
        f: &Ldlt<N, f32>,
        mdot: &SMatrix<f32, N, N>,
        out: &mut Ldlt<N, f32>,
    ) {
        let mut fd = Ldlt::default();
        self.0
            .ldlt_from_base_dot_into(&wide_ldlt(f), &wide(mdot), &mut fd);
        *out = round_ldlt(&fd);
    }
    fn ldlt_from_tip_dot_into(
        &self,
        f: &Ldlt<N, f32>,
        mdot: &SMatrix<f32, N, N>,
        out: &mut Ldlt<N, f32>,
    ) {
        let mut fd = Ldlt::default();
        self.0
            .ldlt_from_tip_dot_into(&wide_ldlt(f), &wide(mdot), &mut fd);
        *out = round_ldlt(&fd);
    }
    fn cholesky_upper_dot_into(
        &self,
        phi: &SMatrix<f32, N, N>,
        mdot: &SMatrix<f32, N, N>,
        out: &mut SMatrix<f32, N, N>,
    ) {
        let mut o = SMatrix::zeros();
        self.0
            .cholesky_upper_dot_into(&wide(phi), &wide(mdot), &mut o);
        *out = round(&o);
    }
}

/// An `f32` task map: the `f64` map at the widened inputs, its results rounded. `difference`
/// is the trait's own, so the orientation error runs through `so3` in `f32`.
#[derive(Clone, Copy)]
pub struct SingleMap<F>(pub F);

impl<const N: usize, const M: usize, F: TaskMap<N, M>> TaskMap<N, M, f32> for SingleMap<F> {
    const NAME: &'static str = F::NAME;
    const COORDINATES: [&'static str; M] = F::COORDINATES;
    const ORIENTATION: Option<usize> = F::ORIENTATION;
    fn value_into(&self, q: &SVector<f32, N>, out: &mut SVector<f32, M>) {
        *out = round(&self.0.value(&wide(q)));
    }
    fn jacobian_into(&self, q: &SVector<f32, N>, out: &mut SMatrix<f32, M, N>) {
        *out = round(&self.0.jacobian(&wide(q)));
    }
    fn jacobian_dot_into(
        &self,
        q: &SVector<f32, N>,
        qd: &SVector<f32, N>,
        out: &mut SMatrix<f32, M, N>,
    ) {
        *out = round(&self.0.jacobian_dot(&wide(q), &wide(qd)));
    }
    fn jacobian_dot_qd_into(
        &self,
        q: &SVector<f32, N>,
        qd: &SVector<f32, N>,
        out: &mut SVector<f32, M>,
    ) {
        *out = round(&self.0.jacobian_dot_qd(&wide(q), &wide(qd)));
    }
}

impl<const N: usize, const K: usize, M: Constraints<N, K>> Constraints<N, K, f32> for Single<M> {
    const INDEPENDENT: &'static [usize] = M::INDEPENDENT;
    const ACTUATED: &'static [usize] = M::ACTUATED;
    const CLOSED_FORM_STAGES: usize = M::CLOSED_FORM_STAGES;
    fn closed_form_candidates(
        &self,
        stage: usize,
        q: &SVector<f32, N>,
    ) -> Option<(usize, [f32; 2], bool)> {
        self.0
            .closed_form_candidates(stage, &wide(q))
            .map(|(i, [a, b], ok)| (i, [f32::of(a), f32::of(b)], ok))
    }
    fn applied_forces_into(
        &self,
        q: &SVector<f32, N>,
        qd: &SVector<f32, N>,
        out: &mut SVector<f32, N>,
    ) {
        *out = round(&self.0.applied_forces(&wide(q), &wide(qd)));
    }
    fn constraint_into(&self, q: &SVector<f32, N>, out: &mut SVector<f32, K>) {
        *out = round(&self.0.constraint(&wide(q)));
    }
    fn constraint_jacobian_into(&self, q: &SVector<f32, N>, out: &mut SMatrix<f32, K, N>) {
        *out = round(&self.0.constraint_jacobian(&wide(q)));
    }
    fn constraint_bias_into(
        &self,
        q: &SVector<f32, N>,
        qd: &SVector<f32, N>,
        out: &mut SVector<f32, K>,
    ) {
        *out = round(&self.0.constraint_bias(&wide(q), &wide(qd)));
    }
}

impl<const N: usize, const D: usize, M: ReducedMap<N, D>> ReducedMap<N, D, f32> for Single<M> {
    fn reduced_map_into(
        &self,
        q: &SVector<f32, N>,
        out: &mut SMatrix<f32, N, D>,
    ) -> Result<(), SingularConfiguration> {
        let mut l = SMatrix::zeros();
        self.0.reduced_map_into(&wide(q), &mut l)?;
        *out = round(&l);
        Ok(())
    }
    fn reduced_map_dot_into(
        &self,
        q: &SVector<f32, N>,
        qd: &SVector<f32, N>,
        out: &mut SMatrix<f32, N, D>,
    ) -> Result<(), SingularConfiguration> {
        let mut l = SMatrix::zeros();
        self.0.reduced_map_dot_into(&wide(q), &wide(qd), &mut l)?;
        *out = round(&l);
        Ok(())
    }
}

/// `x` rounded to `f32` and widened back: an input both precisions see exactly.
pub fn on_grid<const N: usize>(x: SVector<f64, N>) -> SVector<f64, N> {
    x.map(f32::of).map(Real::wide)
}

impl<const N: usize, const B: usize, M: iqv_runtime::BaseRegressor<N, B>>
    iqv_runtime::BaseRegressor<N, B, f32> for Single<M>
{
    fn base_parameters(&self) -> SVector<f32, B> {
        round(&self.0.base_parameters())
    }
    fn base_regressor_into(
        &self,
        q: &SVector<f32, N>,
        qd: &SVector<f32, N>,
        qd_r: &SVector<f32, N>,
        qdd_r: &SVector<f32, N>,
        out: &mut SMatrix<f32, N, B>,
    ) {
        *out = round(
            &self
                .0
                .base_regressor(&wide(q), &wide(qd), &wide(qd_r), &wide(qdd_r)),
        );
    }
}
