//! Stand-ins for the generated kernels, for the step-cost pins (`tests/step_cost*.rs`): their
//! values are computed in plain `f64` (uncounted), so a count holds only the step's own
//! arithmetic.

use crate::{Counted, Counts};
use iqv_runtime::constrained::{Constraints, ReducedMap, SingularConfiguration};
use iqv_runtime::factor::{Factorizations, Ldlt, NotPositiveDefinite};
use iqv_runtime::model::{CoriolisMatrix, Dynamics, Mechanism};
use iqv_runtime::nalgebra::{SMatrix, SVector};
use iqv_runtime::trajectory::Reference;

/// Kernels that return fixed values computed in plain `f64` (uncounted): only the step's own
/// arithmetic is counted.
#[derive(Clone, Copy, Debug)]
pub struct Stub<const N: usize>;

pub fn c(x: f64) -> Counted {
    Counted(x)
}

/// A dense symmetric positive definite `M` (diagonally dominant).
pub fn mass<const N: usize>() -> SMatrix<f64, N, N> {
    SMatrix::from_fn(|i, j| {
        if i == j {
            2.0 + i as f64
        } else {
            0.3 / (1.0 + (i + j) as f64)
        }
    })
}

/// `M = L D Lᵀ` from the base in f64 (`L` unit lower triangular).
pub fn ldlt<const N: usize>(m: &SMatrix<f64, N, N>) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
    let mut l = SMatrix::<f64, N, N>::identity();
    let mut d = SVector::<f64, N>::zeros();
    for j in 0..N {
        d[j] = m[(j, j)] - (0..j).map(|k| l[(j, k)] * l[(j, k)] * d[k]).sum::<f64>();
        for i in j + 1..N {
            l[(i, j)] =
                (m[(i, j)] - (0..j).map(|k| l[(i, k)] * l[(j, k)] * d[k]).sum::<f64>()) / d[j];
        }
    }
    (l, d)
}

pub fn wrap<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> SMatrix<Counted, R, C> {
    m.map(Counted)
}

impl<const N: usize> Mechanism<N> for Stub<N> {
    const NAME: &'static str = "stub";
    const JOINT_NAMES: [&'static str; N] = ["j"; N];
    const PARAMETER_NAMES: &'static [&'static str] = &[];
}

impl<const N: usize> Dynamics<N, Counted> for Stub<N> {
    fn mass_matrix_into(&self, _: &SVector<Counted, N>, out: &mut SMatrix<Counted, N, N>) {
        *out = wrap(&mass::<N>());
    }
    fn coriolis_vector_into(
        &self,
        _: &SVector<Counted, N>,
        _: &SVector<Counted, N>,
        out: &mut SVector<Counted, N>,
    ) {
        *out = SVector::from_fn(|i, _| c(0.1 * i as f64));
    }
    fn gravity_into(&self, _: &SVector<Counted, N>, out: &mut SVector<Counted, N>) {
        *out = SVector::from_fn(|i, _| c(1.0 + i as f64));
    }
    fn friction_into(&self, _: &SVector<Counted, N>, out: &mut SVector<Counted, N>) {
        *out = SVector::from_fn(|i, _| c(0.05 * i as f64));
    }
    fn inverse_dynamics_into(
        &self,
        _: &SVector<Counted, N>,
        _: &SVector<Counted, N>,
        _: &SVector<Counted, N>,
        out: &mut SVector<Counted, N>,
    ) {
        *out = SVector::zeros();
    }
    fn kinetic_energy(&self, _: &SVector<Counted, N>, _: &SVector<Counted, N>) -> Counted {
        c(0.0)
    }
    fn potential_energy(&self, _: &SVector<Counted, N>) -> Counted {
        c(0.0)
    }
}

impl<const N: usize> CoriolisMatrix<N, Counted> for Stub<N> {
    fn coriolis_matrix_into(
        &self,
        _: &SVector<Counted, N>,
        _: &SVector<Counted, N>,
        out: &mut SMatrix<Counted, N, N>,
    ) {
        *out = SMatrix::from_fn(|i, j| c(0.01 * (i as f64 - j as f64)));
    }
    fn joint_space_terms_into(
        &self,
        q: &SVector<Counted, N>,
        qd: &SVector<Counted, N>,
        m: &mut SMatrix<Counted, N, N>,
        cc: &mut SMatrix<Counted, N, N>,
        g: &mut SVector<Counted, N>,
    ) {
        self.mass_matrix_into(q, m);
        self.coriolis_matrix_into(q, qd, cc);
        self.gravity_into(q, g);
    }
}

impl<const N: usize> Factorizations<N, Counted> for Stub<N> {
    fn ldlt_from_base_into(
        &self,
        _: &SMatrix<Counted, N, N>,
        out: &mut Ldlt<N, Counted>,
    ) -> Result<(), NotPositiveDefinite> {
        let (l, d) = ldlt(&mass::<N>());
        *out = Ldlt {
            l: wrap(&l),
            d: wrap(&d),
        };
        Ok(())
    }
    fn ldlt_from_tip_into(
        &self,
        m: &SMatrix<Counted, N, N>,
        out: &mut Ldlt<N, Counted>,
    ) -> Result<(), NotPositiveDefinite> {
        // Any valid (W, D) will do: the counts do not depend on the values.
        self.ldlt_from_base_into(m, out)?;
        out.l = out.l.transpose();
        Ok(())
    }
    fn cholesky_upper_into(
        &self,
        _: &SMatrix<Counted, N, N>,
        out: &mut SMatrix<Counted, N, N>,
    ) -> Result<(), NotPositiveDefinite> {
        let (l, d) = ldlt(&mass::<N>());
        *out = wrap(&(SMatrix::from_diagonal(&d.map(f64::sqrt)) * l.transpose()));
        Ok(())
    }
    fn ldlt_from_base_dot_into(
        &self,
        _: &Ldlt<N, Counted>,
        _: &SMatrix<Counted, N, N>,
        _: &mut Ldlt<N, Counted>,
    ) {
    }
    fn ldlt_from_tip_dot_into(
        &self,
        _: &Ldlt<N, Counted>,
        _: &SMatrix<Counted, N, N>,
        _: &mut Ldlt<N, Counted>,
    ) {
    }
    fn cholesky_upper_dot_into(
        &self,
        _: &SMatrix<Counted, N, N>,
        _: &SMatrix<Counted, N, N>,
        _: &mut SMatrix<Counted, N, N>,
    ) {
    }
}

pub fn tuple(c: Counts) -> [usize; 8] {
    [
        c.add, c.mul, c.div, c.fma, c.neg, c.sqrt, c.sin_cos, c.other,
    ]
}

/// A position-only task map (no orientation rows) whose kernels return fixed values computed in
/// plain `f64` (uncounted): a full-rank `J` of `M` rows.
#[derive(Clone, Copy, Debug)]
pub struct TaskStub<const M: usize>;

impl<const N: usize, const M: usize> iqv_runtime::kinematics::TaskMap<N, M, Counted>
    for TaskStub<M>
{
    const NAME: &'static str = "task";
    const COORDINATES: [&'static str; M] = ["x"; M];
    fn value_into(&self, _: &SVector<Counted, N>, out: &mut SVector<Counted, M>) {
        *out = SVector::from_fn(|i, _| c(0.2 * i as f64));
    }
    fn jacobian_into(&self, _: &SVector<Counted, N>, out: &mut SMatrix<Counted, M, N>) {
        *out = SMatrix::from_fn(|i, j| {
            c(if i == j {
                1.0
            } else {
                0.1 * (i + 2 * j) as f64
            })
        });
    }
    fn jacobian_dot_into(
        &self,
        _: &SVector<Counted, N>,
        _: &SVector<Counted, N>,
        out: &mut SMatrix<Counted, M, N>,
    ) {
        *out = SMatrix::from_fn(|i, j| c(0.01 * (i + j) as f64));
    }
    fn jacobian_dot_qd_into(
        &self,
        _: &SVector<Counted, N>,
        _: &SVector<Counted, N>,
        out: &mut SVector<Counted, M>,
    ) {
        *out = SVector::zeros();
    }
}

#[derive(Clone, Copy, Debug)]
pub struct NoReference;
impl<const M: usize> iqv_runtime::control::operational::TaskReference<M, Counted> for NoReference {
    fn task_reference(&self, _: f64) -> Reference<M, Counted> {
        unreachable!("step_at takes the sample")
    }
}

/// A task map with an orientation block (a rotation vector at rows `K..K + 3` of `M`) whose
/// kernels return fixed values computed in plain `f64` (uncounted): the rows outside the block
/// and the full-rank `J`, `J̇` as [`TaskStub`]'s, the block's value `rotation`, so a test picks
/// the orientation `b` of `x_d ⊖ x` (and with `x_d`, which `so3` branches the step takes).
#[derive(Clone, Copy, Debug)]
pub struct PoseStub<const M: usize, const K: usize> {
    pub rotation: [f64; 3],
}

impl<const N: usize, const M: usize, const K: usize> iqv_runtime::kinematics::TaskMap<N, M, Counted>
    for PoseStub<M, K>
{
    const NAME: &'static str = "pose";
    const COORDINATES: [&'static str; M] = ["x"; M];
    const ORIENTATION: Option<usize> = Some(K);
    fn value_into(&self, _: &SVector<Counted, N>, out: &mut SVector<Counted, M>) {
        *out = SVector::from_fn(|i, _| {
            c(if (K..K + 3).contains(&i) {
                self.rotation[i - K]
            } else {
                0.2 * i as f64
            })
        });
    }
    fn jacobian_into(&self, q: &SVector<Counted, N>, out: &mut SMatrix<Counted, M, N>) {
        <TaskStub<M> as iqv_runtime::kinematics::TaskMap<N, M, Counted>>::jacobian_into(
            &TaskStub, q, out,
        );
    }
    fn jacobian_dot_into(
        &self,
        q: &SVector<Counted, N>,
        qd: &SVector<Counted, N>,
        out: &mut SMatrix<Counted, M, N>,
    ) {
        <TaskStub<M> as iqv_runtime::kinematics::TaskMap<N, M, Counted>>::jacobian_dot_into(
            &TaskStub, q, qd, out,
        );
    }
    fn jacobian_dot_qd_into(
        &self,
        _: &SVector<Counted, N>,
        _: &SVector<Counted, N>,
        out: &mut SVector<Counted, M>,
    ) {
        *out = SVector::zeros();
    }
}

/// Coordinate indices for the constrained stand-in's `INDEPENDENT` and `ACTUATED` (slices of
/// it; shapes up to 16 coordinates).
const COORDS: [usize; 16] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15];

/// A closed chain of `N` coordinates, `K` constraints and `D = N − K` independent coordinates
/// (the last `D`; the first `D` are the declared actuators), for `control::fung::step_at`: its
/// kernels return fixed values computed in plain `f64` (uncounted), the dynamics of [`Stub`]
/// and a full-rank `Φ_Q`.
#[derive(Clone, Copy, Debug)]
pub struct ChainStub<const N: usize, const K: usize, const D: usize>;

impl<const N: usize, const K: usize, const D: usize> Mechanism<N> for ChainStub<N, K, D> {
    const NAME: &'static str = "chain_stub";
    const JOINT_NAMES: [&'static str; N] = ["j"; N];
    const PARAMETER_NAMES: &'static [&'static str] = &[];
}

impl<const N: usize, const K: usize, const D: usize> Dynamics<N, Counted> for ChainStub<N, K, D> {
    fn mass_matrix_into(&self, q: &SVector<Counted, N>, out: &mut SMatrix<Counted, N, N>) {
        Stub::<N>.mass_matrix_into(q, out);
    }
    fn coriolis_vector_into(
        &self,
        q: &SVector<Counted, N>,
        qd: &SVector<Counted, N>,
        out: &mut SVector<Counted, N>,
    ) {
        Stub::<N>.coriolis_vector_into(q, qd, out);
    }
    fn gravity_into(&self, q: &SVector<Counted, N>, out: &mut SVector<Counted, N>) {
        Stub::<N>.gravity_into(q, out);
    }
    fn friction_into(&self, qd: &SVector<Counted, N>, out: &mut SVector<Counted, N>) {
        Stub::<N>.friction_into(qd, out);
    }
    fn inverse_dynamics_into(
        &self,
        q: &SVector<Counted, N>,
        qd: &SVector<Counted, N>,
        qdd: &SVector<Counted, N>,
        out: &mut SVector<Counted, N>,
    ) {
        Stub::<N>.inverse_dynamics_into(q, qd, qdd, out);
    }
    fn kinetic_energy(&self, _: &SVector<Counted, N>, _: &SVector<Counted, N>) -> Counted {
        c(0.0)
    }
    fn potential_energy(&self, _: &SVector<Counted, N>) -> Counted {
        c(0.0)
    }
}

impl<const N: usize, const K: usize, const D: usize> CoriolisMatrix<N, Counted>
    for ChainStub<N, K, D>
{
    fn coriolis_matrix_into(
        &self,
        q: &SVector<Counted, N>,
        qd: &SVector<Counted, N>,
        out: &mut SMatrix<Counted, N, N>,
    ) {
        Stub::<N>.coriolis_matrix_into(q, qd, out);
    }
    fn joint_space_terms_into(
        &self,
        q: &SVector<Counted, N>,
        qd: &SVector<Counted, N>,
        m: &mut SMatrix<Counted, N, N>,
        cc: &mut SMatrix<Counted, N, N>,
        g: &mut SVector<Counted, N>,
    ) {
        Stub::<N>.joint_space_terms_into(q, qd, m, cc, g);
    }
}

impl<const N: usize, const K: usize, const D: usize> Constraints<N, K, Counted>
    for ChainStub<N, K, D>
{
    const INDEPENDENT: &'static [usize] = COORDS.split_at(K).1.split_at(D).0;
    const ACTUATED: &'static [usize] = COORDS.split_at(D).0;
    const CLOSED_FORM_STAGES: usize = 0;
    fn closed_form_candidates(
        &self,
        _: usize,
        _: &SVector<Counted, N>,
    ) -> Option<(usize, [Counted; 2], bool)> {
        None
    }
    fn applied_forces_into(
        &self,
        _: &SVector<Counted, N>,
        _: &SVector<Counted, N>,
        out: &mut SVector<Counted, N>,
    ) {
        *out = SVector::zeros();
    }
    fn constraint_into(&self, _: &SVector<Counted, N>, out: &mut SVector<Counted, K>) {
        *out = SVector::zeros();
    }
    /// `[I_K | W]`: full row rank.
    fn constraint_jacobian_into(&self, _: &SVector<Counted, N>, out: &mut SMatrix<Counted, K, N>) {
        *out = SMatrix::from_fn(|i, j| {
            c(if i == j {
                1.0
            } else if j >= K {
                0.2 * (1 + i + j) as f64
            } else {
                0.0
            })
        });
    }
    fn constraint_bias_into(
        &self,
        _: &SVector<Counted, N>,
        _: &SVector<Counted, N>,
        out: &mut SVector<Counted, K>,
    ) {
        *out = SVector::from_fn(|i, _| c(0.03 * i as f64));
    }
}

impl<const N: usize, const K: usize, const D: usize> ReducedMap<N, D, Counted>
    for ChainStub<N, K, D>
{
    /// `[L_p ; I_D]` with a generic `L_p` (the counts do not depend on `Φ_Q L = 0`), so that
    /// `LᵀB` on the declared coordinates is invertible.
    fn reduced_map_into(
        &self,
        _: &SVector<Counted, N>,
        out: &mut SMatrix<Counted, N, D>,
    ) -> Result<(), SingularConfiguration> {
        *out = SMatrix::from_fn(|i, j| {
            c(if i < K {
                if i == j {
                    1.5
                } else {
                    -0.1 * (1 + i + 2 * j) as f64
                }
            } else if i - K == j {
                1.0
            } else {
                0.0
            })
        });
        Ok(())
    }
    fn reduced_map_dot_into(
        &self,
        _: &SVector<Counted, N>,
        _: &SVector<Counted, N>,
        out: &mut SMatrix<Counted, N, D>,
    ) -> Result<(), SingularConfiguration> {
        *out = SMatrix::from_fn(|i, j| c(if i < K { 0.01 * (i + j) as f64 } else { 0.0 }));
        Ok(())
    }
}

/// A base regressor of `N` joints and `B` parameters whose kernel returns fixed values computed
/// in plain `f64` (uncounted), for `control::adaptive::step_at`.
#[derive(Clone, Copy, Debug)]
pub struct RegressorStub<const N: usize, const B: usize>;

impl<const N: usize, const B: usize> Mechanism<N> for RegressorStub<N, B> {
    const NAME: &'static str = "regressor_stub";
    const JOINT_NAMES: [&'static str; N] = ["j"; N];
    const PARAMETER_NAMES: &'static [&'static str] = &[];
}

impl<const N: usize, const B: usize> iqv_runtime::regressor::BaseRegressor<N, B, Counted>
    for RegressorStub<N, B>
{
    fn base_parameters(&self) -> SVector<Counted, B> {
        SVector::from_fn(|i, _| c(1.0 + 0.1 * i as f64))
    }
    fn base_regressor_into(
        &self,
        _: &SVector<Counted, N>,
        _: &SVector<Counted, N>,
        _: &SVector<Counted, N>,
        _: &SVector<Counted, N>,
        out: &mut SMatrix<Counted, N, B>,
    ) {
        *out = SMatrix::from_fn(|i, j| c(0.1 + 0.01 * (i + 3 * j) as f64));
    }
}
