//! The fixed-rate step's numeric part (`iqv_runtime::control::step`), run on an
//! operation-counting scalar and a stub model whose kernels cost nothing, equals the compiler's
//! closed form (`iqv_compiler::emit::step_cost`) for N = 1..7 and every law, in the worst case
//! (friction compensation on, saturation switching, every |s/φ| inside the layer or not).

use iqv_compiler::emit::step_cost::{numeric, task_numeric, StepLaw};
use iqv_opcount::{count, Counted, Counts};
use iqv_runtime::control::joint::{Gains, GvcWeighting, Law, Ordering, Switching};
use iqv_runtime::control::step::{self, JointStep};
use iqv_runtime::factor::{Factorizations, Ldlt, NotPositiveDefinite};
use iqv_runtime::model::{CoriolisMatrix, Dynamics, Mechanism};
use iqv_runtime::nalgebra::{SMatrix, SVector};
use iqv_runtime::trajectory::Reference;

/// Kernels that return fixed values computed in plain `f64` (uncounted): only the step's own
/// arithmetic is counted.
struct Stub<const N: usize>;

fn c(x: f64) -> Counted {
    Counted(x)
}

/// A dense symmetric positive definite `M` (diagonally dominant).
fn mass<const N: usize>() -> SMatrix<f64, N, N> {
    SMatrix::from_fn(|i, j| {
        if i == j {
            2.0 + i as f64
        } else {
            0.3 / (1.0 + (i + j) as f64)
        }
    })
}

/// `M = L D Lᵀ` from the base in f64 (`L` unit lower triangular).
fn ldlt<const N: usize>(m: &SMatrix<f64, N, N>) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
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

fn wrap<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> SMatrix<Counted, R, C> {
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

const LAWS: [(StepLaw, Law, Ordering); 5] = [
    (StepLaw::Classical, Law::Classical, Ordering::FromBase),
    (
        StepLaw::GvcR1,
        Law::Gvc(GvcWeighting::R1),
        Ordering::FromBase,
    ),
    (
        StepLaw::GvcR2,
        Law::Gvc(GvcWeighting::R2),
        Ordering::FromBase,
    ),
    (StepLaw::Nqv, Law::Nqv, Ordering::FromTip),
    (StepLaw::Ngvc, Law::Ngvc, Ordering::FromBase),
];

/// The counted operations of one step of `law` on the stub, with saturation switching of width
/// `width` and every `s_i` negative (small width: every `s_i/φ_i` saturates at −1, the worst
/// case; large: none does).
fn counted<const N: usize>(law: Law, ordering: Ordering, width: f64) -> Counts {
    let gains = Gains {
        kd: SVector::repeat(c(20.0)),
        slope: SVector::repeat(c(10.0)),
        kp: SVector::repeat(c(50.0)),
    };
    let mut st = JointStep::new(law, gains);
    st.ordering = ordering;
    st.switching = Switching::Saturation {
        gain: SVector::repeat(c(2.0)),
        width: SVector::repeat(c(width)),
    };
    let q: SVector<Counted, N> = SVector::from_fn(|i, _| c(0.1 * i as f64));
    let qd = SVector::from_fn(|i, _| c(-0.2 + 0.05 * i as f64));
    // e = −1 on every joint: s = ė + Λe < 0.
    let r = Reference {
        q: q.map(|x| c(x.0 - 1.0)),
        qd: SVector::repeat(c(0.1)),
        qdd: SVector::repeat(c(-0.4)),
    };
    let (tau, n) = count(|| step::step(&Stub::<N>, &mut st, &q, &qd, &r));
    assert!(
        tau.is_ok_and(|t| t.iter().all(|x| x.0.is_finite())),
        "{law:?}"
    );
    assert!(
        st.last.s.iter().all(|s| s.0 < 0.0),
        "{law:?}: s = {:?}",
        st.last.s
    );
    n
}

fn tuple(c: Counts) -> [usize; 8] {
    [
        c.add, c.mul, c.div, c.fma, c.neg, c.sqrt, c.sin_cos, c.other,
    ]
}

fn check<const N: usize>() {
    for (name, law, ordering) in LAWS {
        let w = numeric(name, N);
        let want = [
            w.add,
            w.mul,
            w.div,
            w.fma,
            w.neg,
            w.sqrt,
            w.sin_cos + w.sin_cos_single,
            w.other_calls,
        ];
        let worst = tuple(counted::<N>(law, ordering, 1e-9));
        assert_eq!(
            worst, want,
            "{name:?}, N = {N}: [add, mul, div, fma, neg, sqrt, sin_cos, other]"
        );
        // Inside the boundary layer: one negation less per joint, nothing else changes.
        let mut inside = want;
        inside[4] -= N;
        assert_eq!(
            tuple(counted::<N>(law, ordering, 1e9)),
            inside,
            "{name:?}, N = {N}, inside the layer"
        );
    }
}

#[test]
fn the_closed_form_is_the_counted_step() {
    check::<1>();
    check::<2>();
    check::<3>();
    check::<4>();
    check::<5>();
    check::<6>();
    check::<7>();
}

/// A position-only task map (no orientation rows) whose kernels return fixed values computed in
/// plain `f64` (uncounted): a full-rank `J` of `M` rows.
struct TaskStub<const M: usize>;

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

struct NoReference;
impl<const M: usize> iqv_runtime::control::operational::TaskReference<M, Counted> for NoReference {
    fn task_reference(&self, _: f64) -> Reference<M, Counted> {
        unreachable!("step_at takes the sample")
    }
}

/// The counted operations of one operational step (`TaskController::step_at`) of `law`.
fn counted_task<const N: usize, const M: usize>(law: Law) -> Counts {
    use iqv_runtime::control::operational::{TaskController, TaskGains};
    let gains = TaskGains {
        kd: SVector::<Counted, N>::repeat(c(20.0)),
        slope: SVector::<Counted, M>::repeat(c(10.0)),
        kp: SVector::<Counted, M>::repeat(c(50.0)),
        damping: c(1e-3),
    };
    let stub = Stub::<N>;
    let mut ctl = TaskController::new(&stub, TaskStub::<M>, NoReference, law, gains);
    let q: SVector<Counted, N> = SVector::from_fn(|i, _| c(0.1 * i as f64));
    let qd = SVector::from_fn(|i, _| c(-0.2 + 0.05 * i as f64));
    let r = Reference {
        q: SVector::<Counted, M>::repeat(c(1.0)),
        qd: SVector::repeat(c(0.1)),
        qdd: SVector::repeat(c(-0.4)),
    };
    let (tau, n) = count(|| ctl.step_at(&q, &qd, &r));
    assert!(
        tau.is_ok_and(|t| t.iter().all(|x| x.0.is_finite())),
        "{law:?}"
    );
    n
}

fn check_task<const N: usize, const M: usize>() {
    for (name, law, _) in LAWS {
        let w = task_numeric(name, N, M);
        let want = [w.add, w.mul, w.div, w.fma, w.neg, w.sqrt, 0, 0];
        assert_eq!(
            tuple(counted_task::<N, M>(law)),
            want,
            "{name:?}, N = {N}, M = {M}: [add, mul, div, fma, neg, sqrt, sin_cos, other]"
        );
    }
}

/// Both pseudo-inverses (left for M ≥ N, right below) on every shape up to 7 × 8.
#[test]
fn the_task_closed_form_is_the_counted_operational_step() {
    macro_rules! shapes {
        ($($n:literal: $($m:literal)*;)*) => { $($(check_task::<$n, $m>();)*)* };
    }
    shapes! {
        1: 1 2 3 6;
        2: 1 2 3 4 6;
        3: 1 2 3 4 5 6;
        4: 1 2 3 4 5 6;
        5: 1 2 3 5 6;
        6: 1 2 3 6 7;
        7: 1 3 6 7 8;
    }
}
