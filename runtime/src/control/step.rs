//! The fixed-rate step of the joint-space laws (issue 15): measured state and reference sample
//! in, torque out, for an interrupt handler.
//!
//! All state is in the caller-owned [`JointStep`] (gains, switching term, elimination order and
//! the byproducts of the last step); nothing is allocated, nothing panics (an error is a
//! [`ControlError`]: a non-finite input, a failed pivot, a non-finite torque), there is no `f64`
//! and no time: the caller samples its reference. Torque form only (the quasi-velocity form
//! inverts the factor). [`super::joint::JointController::step`] runs the same code, so each law
//! has one source, and where both succeed the step is bitwise the controller's torque (the
//! classical controller also factors `M` for its diagnostics, so a non-positive-definite `M` is
//! an error there and not in [`classical`]). Fung & Chang's law
//! ([`fung`]), the adaptive law ([`adaptive`], its estimate in [`AdaptiveStep`]) and the
//! operational laws (`TaskController::step_at`) have the same form, and so do the
//! observer-based tasks ([`crate::smc::step`]).
//!
//! # Cost
//! One step is the emitted kernels it calls (`joint_space_terms`, `friction` and the law's
//! factorization, counted exactly by `iqv stats`) plus the arithmetic here, a closed form in N
//! per law in its worst case (friction compensation on, saturation switching). `iqv stats`
//! prints the sum as the `step:<law>` rows, with what they predict for a Cortex-M4F; the
//! closed form (`compiler/src/emit/step_cost/`) is pinned to this code by an
//! operation-counting scalar (`tests/opcount/tests/step_cost.rs`). The operational step's
//! `step:task_<law>@<task>` rows count a pose task's orientation error at each category's
//! maximum over the `so3` branches (`tests/opcount/tests/step_cost_orientation.rs` pins every
//! branch). nalgebra's generic
//! matrix-vector product costs `3N² − N` multiplications (its `gemv` scales by `α = β = 1`,
//! which the compiler folds away for `f32`/`f64`), so the count is an upper bound.
//!
//! [`fung`] is the `step:fung` row of a closed chain: its kernels (`joint_space_terms`,
//! `reduced_map`, `reduced_map_dot`, `constraint_jacobian`, `constraint_bias`, `friction`) and a
//! closed form in N coordinates, K constraints and D independent coordinates for the model's
//! declared actuation, saturation below −1 (`compiler/src/emit/step_cost/fung.rs`, pinned by
//! `tests/opcount/tests/step_cost_fung.rs` for every actuation and switching). [`adaptive`] is
//! `step:adaptive`: `base_regressor` and a closed form in N and the B base parameters, with a
//! pending rate and saturation below −1 (`step_cost/adaptive.rs`, `step_cost_adaptive.rs`).
//!
//! ```
//! use iqv_models::planar2::Planar2;
//! use iqv_runtime::control::joint::{Gains, Law};
//! use iqv_runtime::control::step::{self, JointStep};
//! use iqv_runtime::nalgebra::SVector;
//! use iqv_runtime::trajectory::Reference;
//!
//! let arm = Planar2::default();
//! let gains = Gains { kd: SVector::repeat(20.0), slope: SVector::repeat(10.0), kp: SVector::repeat(50.0) };
//! let mut st = JointStep::new(Law::Ngvc, gains);
//! let r = Reference::hold(SVector::from([0.3, 0.1]));
//! // In the interrupt handler: measure, step, write the command.
//! let tau = step::step(&arm, &mut st, &SVector::from([0.25, 0.1]), &SVector::zeros(), &r)?;
//! assert!(tau.iter().all(|t| t.is_finite()));
//! // The record keeps what the step computed: the error e = q_d − q and the command.
//! assert!((st.last.e[0] - 0.05).abs() < 1e-12 && st.last.e[1] == 0.0);
//! assert_eq!(st.last.tau, tau);
//! // A step that fails (here the damping of an absurd rate overflows) is an error and
//! // leaves the whole record as the last good step left it, the factor's pivots included.
//! let before = st.last;
//! let wild = SVector::from([1e308, 0.0]);
//! assert!(step::step(&arm, &mut st, &SVector::from([0.9, 1.2]), &wild, &r).is_err());
//! assert_eq!(st.last, before);
//! # Ok::<(), iqv_runtime::control::ControlError>(())
//! ```

/// The adaptive law (Slotine–Li) as a fixed-rate step: the estimate, the rate pending from the
/// last sample and the sample period live in the caller-owned [`AdaptiveStep`]
/// ([`super::adaptive::step_at`]); [`super::adaptive::AdaptiveController::step`] runs the same
/// code with `h = t − t_prev`.
pub use super::adaptive::{step_at as adaptive, AdaptiveRecord, AdaptiveStep};
/// Fung & Chang's force/motion law on a constrained mechanism, as a fixed-rate step: it keeps no
/// state between samples, so the caller owns only its gains ([`super::fung::step_at`]). The
/// operational-space laws' step is [`super::operational::TaskController::step_at`] (the
/// controller is the caller-owned state).
pub use super::fung::step_at as fung;
use super::joint::{saturate, Gains, GvcWeighting, Law, Ordering, Switching};
use super::{check, ControlError};
use crate::factor::{Factorizations, Ldlt};
use crate::model::{CoriolisMatrix, Dynamics};
use crate::real::Real;
use crate::trajectory::Reference;
use nalgebra::{SMatrix, SVector};

/// The caller-owned state of a joint-space step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointStep<const N: usize, S: Real = f64> {
    pub law: Law,
    pub gains: Gains<N, S>,
    pub switching: Switching<N, S>,
    /// Add the model's friction at the reference velocity, `F(q̇_r)`.
    pub friction_compensation: bool,
    /// Elimination order of the factor (GVC, NQV, NGVC; the classical law has none).
    pub ordering: Ordering,
    /// What the last step computed.
    pub last: StepRecord<N, S>,
}

/// The byproducts of the last step (copies, no extra arithmetic), for logs and diagnostics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepRecord<const N: usize, S: Real = f64> {
    /// `e = q_d − q`.
    pub e: SVector<S, N>,
    /// `s = ė + Λe`.
    pub s: SVector<S, N>,
    /// `M(q)`.
    pub mass: SMatrix<S, N, N>,
    /// `N_k` (GVC), `D_k` (NQV from the tip) or `Φ_kk²` (NGVC); zero for the classical law.
    pub pivots: SVector<S, N>,
    /// `Lᵀ` (GVC), `Φ_Q` or `Φ` (normalized laws); zero for the classical law.
    pub factor: SMatrix<S, N, N>,
    /// The command.
    pub tau: SVector<S, N>,
}

impl<const N: usize, S: Real> Default for StepRecord<N, S> {
    fn default() -> Self {
        StepRecord {
            e: SVector::zeros(),
            s: SVector::zeros(),
            mass: SMatrix::zeros(),
            pivots: SVector::zeros(),
            factor: SMatrix::zeros(),
            tau: SVector::zeros(),
        }
    }
}

impl<const N: usize, S: Real> JointStep<N, S> {
    /// The state of `law` with `gains`, no switching term, friction compensation on and the
    /// law's own elimination order.
    pub fn new(law: Law, gains: Gains<N, S>) -> Self {
        JointStep {
            law,
            gains,
            switching: Switching::None,
            friction_compensation: true,
            ordering: law.default_ordering(),
            last: StepRecord::default(),
        }
    }
}

/// The terms every law shares (the feedforward and the sliding variable).
pub(crate) struct Terms<const N: usize, S: Real> {
    pub(crate) e: SVector<S, N>,
    pub(crate) s: SVector<S, N>,
    pub(crate) qd_r: SVector<S, N>,
    pub(crate) qdd_r: SVector<S, N>,
    pub(crate) mm: SMatrix<S, N, N>,
    pub(crate) c: SMatrix<S, N, N>,
    pub(crate) grav: SVector<S, N>,
    pub(crate) fric: SVector<S, N>,
    pub(crate) kp_e: SVector<S, N>,
    pub(crate) feedforward: SVector<S, N>,
}

/// `e`, `s`, `q̇_r`, `q̈_r`, the model terms and `M q̈_r + C q̇_r + G + F(q̇_r)`.
pub(crate) fn terms<const N: usize, M, S: Real>(
    model: &M,
    st: &JointStep<N, S>,
    q: &SVector<S, N>,
    qd: &SVector<S, N>,
    r: &Reference<N, S>,
) -> Result<Terms<N, S>, ControlError>
where
    M: Dynamics<N, S> + CoriolisMatrix<N, S>,
{
    check::joints("q", q)?;
    check::joints("qd", qd)?;
    check::joints("reference q_d", &r.q)?;
    check::joints("reference qd_d", &r.qd)?;
    check::joints("reference qdd_d", &r.qdd)?;
    let g = &st.gains;
    let e = r.q - q;
    let ed = r.qd - qd;
    let qd_r = r.qd + g.slope.component_mul(&e);
    let qdd_r = r.qdd + g.slope.component_mul(&ed);
    let s = qd_r - qd;
    let (mut mm, mut c, mut grav) = (SMatrix::zeros(), SMatrix::zeros(), SVector::zeros());
    model.joint_space_terms_into(q, qd, &mut mm, &mut c, &mut grav);
    let fric = if st.friction_compensation {
        model.friction(&qd_r)
    } else {
        SVector::zeros()
    };
    let kp_e = match st.law {
        Law::Classical => SVector::zeros(),
        _ => g.kp.component_mul(&e),
    };
    let feedforward = mm * qdd_r + c * qd_r + grav + fric;
    Ok(Terms {
        e,
        s,
        qd_r,
        qdd_r,
        mm,
        c,
        grav,
        fric,
        kp_e,
        feedforward,
    })
}

/// `(L, N)` with `M = L N Lᵀ` in `ordering` (`L = Wᵀ` from the tip).
pub(crate) fn gvc_factor<const N: usize, M, S: Real>(
    model: &M,
    ordering: Ordering,
    mm: &SMatrix<S, N, N>,
) -> Result<Ldlt<N, S>, ControlError>
where
    M: Factorizations<N, S>,
{
    let mut f = Ldlt::default();
    match ordering {
        Ordering::FromBase => model.ldlt_from_base_into(mm, &mut f)?,
        Ordering::FromTip => {
            model.ldlt_from_tip_into(mm, &mut f)?;
            f.l = f.l.transpose();
        }
    }
    Ok(f)
}

/// `(Φ, pivots)` of the normalized laws: `Φ_Q = D^½ W` from the tip (NQV), the upper
/// Cholesky factor from the base (NGVC).
pub(crate) fn normalized_factor<const N: usize, M, S: Real>(
    model: &M,
    ordering: Ordering,
    mm: &SMatrix<S, N, N>,
) -> Result<(SMatrix<S, N, N>, SVector<S, N>), ControlError>
where
    M: Factorizations<N, S>,
{
    if ordering == Ordering::FromTip {
        let mut f = Ldlt::default();
        model.ldlt_from_tip_into(mm, &mut f)?;
        let sqrt_d = f.d.map(S::root);
        Ok((SMatrix::from_diagonal(&sqrt_d) * f.l, f.d))
    } else {
        let mut phi = SMatrix::zeros();
        model.cholesky_upper_into(mm, &mut phi)?;
        Ok((phi, phi.diagonal().map(|x| x * x)))
    }
}

/// The classical law's torque before switching: `feedforward + k_D s`.
pub(crate) fn classical_torque<const N: usize, S: Real>(
    st: &JointStep<N, S>,
    t: &Terms<N, S>,
) -> SVector<S, N> {
    t.feedforward + SMatrix::from_diagonal(&st.gains.kd) * t.s
}

/// The GVC weight `k_D` (R1) or `N k_D` (R2) as a matrix.
pub(crate) fn gvc_weight<const N: usize, S: Real>(
    weighting: GvcWeighting,
    kd: &SVector<S, N>,
    f: &Ldlt<N, S>,
) -> SMatrix<S, N, N> {
    let kd = SMatrix::from_diagonal(kd);
    match weighting {
        GvcWeighting::R2 => SMatrix::from_diagonal(&f.d) * kd,
        GvcWeighting::R1 => kd,
    }
}

/// The GVC torque before switching: `feedforward + L W Lᵀ s + k_P e` (`ξ = Lᵀ s`).
pub(crate) fn gvc_torque<const N: usize, S: Real>(
    t: &Terms<N, S>,
    f: &Ldlt<N, S>,
    weight: &SMatrix<S, N, N>,
) -> SVector<S, N> {
    let xi = f.l.transpose() * t.s;
    t.feedforward + f.l * weight * xi + t.kp_e
}

/// The normalized torque before switching: `feedforward + Φᵀ k_D Φ s + k_P e`.
pub(crate) fn normalized_torque<const N: usize, S: Real>(
    st: &JointStep<N, S>,
    t: &Terms<N, S>,
    phi: &SMatrix<S, N, N>,
) -> SVector<S, N> {
    let zeta = phi * t.s;
    t.feedforward + phi.transpose() * (SMatrix::from_diagonal(&st.gains.kd) * zeta) + t.kp_e
}

/// `τ_switch` for `s`.
pub(crate) fn switching_term<const N: usize, S: Real>(
    switching: &Switching<N, S>,
    s: &SVector<S, N>,
) -> SVector<S, N> {
    match switching {
        Switching::None => SVector::zeros(),
        Switching::Sign { gain } => gain.component_mul(&s.map(S::sgn)),
        Switching::Saturation { gain, width } => {
            let sat = s.zip_map(width, |si, w| saturate(si / w));
            gain.component_mul(&sat)
        }
    }
}

/// Adds the switching term to `tau`, checks the sum and records the step with the law's
/// `pivots` and `factor` (all of it or, on an error, nothing: `st.last` stays the last good step).
pub(crate) fn finish<const N: usize, S: Real>(
    st: &mut JointStep<N, S>,
    t: &Terms<N, S>,
    tau: SVector<S, N>,
    pivots: SVector<S, N>,
    factor: SMatrix<S, N, N>,
) -> Result<SVector<S, N>, ControlError> {
    let switching = switching_term(&st.switching, &t.s);
    let total = tau + switching;
    if !total.iter().all(|x| x.is_finite()) {
        // Only on failure: which term went bad (the feedback costs N subtractions).
        let feedback = tau - t.feedforward;
        check::terms(
            &[
                ("torque: feedforward M q̈_r + C q̇_r + G + F", &t.feedforward),
                ("torque: feedback K_v s + k_P e", &feedback),
                ("torque: switching term", &switching),
            ],
            &total,
        )?;
    }
    st.last.e = t.e;
    st.last.s = t.s;
    st.last.mass = t.mm;
    st.last.tau = total;
    st.last.pivots = pivots;
    st.last.factor = factor;
    Ok(total)
}

/// Slotine–Li (Herman's (28)): `τ = M q̈_r + C q̇_r + G + F + k_D s + τ_switch`.
///
/// # Errors
/// [`ControlError::NonFiniteValue`] for a non-finite input or torque.
pub fn classical<const N: usize, M, S: Real>(
    model: &M,
    st: &mut JointStep<N, S>,
    q: &SVector<S, N>,
    qd: &SVector<S, N>,
    r: &Reference<N, S>,
) -> Result<SVector<S, N>, ControlError>
where
    M: Dynamics<N, S> + CoriolisMatrix<N, S>,
{
    let t = terms(model, st, q, qd, r)?;
    let tau = classical_torque(st, &t);
    finish(st, &t, tau, SVector::zeros(), SMatrix::zeros())
}

/// GVC (Herman's (30)) with `weighting`, in `st.ordering`.
///
/// # Errors
/// As [`classical`], and [`ControlError::NotPositiveDefinite`] if `M(q)` does not factor.
pub fn gvc<const N: usize, M, S: Real>(
    model: &M,
    st: &mut JointStep<N, S>,
    weighting: GvcWeighting,
    q: &SVector<S, N>,
    qd: &SVector<S, N>,
    r: &Reference<N, S>,
) -> Result<SVector<S, N>, ControlError>
where
    M: Dynamics<N, S> + CoriolisMatrix<N, S> + Factorizations<N, S>,
{
    let t = terms(model, st, q, qd, r)?;
    let f = gvc_factor(model, st.ordering, &t.mm)?;
    let weight = gvc_weight(weighting, &st.gains.kd, &f);
    let tau = gvc_torque(&t, &f, &weight);
    finish(st, &t, tau, f.d, f.l.transpose())
}

/// NQV (Herman's (42), `st.ordering` from the tip) or NGVC (from the base): damping in the
/// unit-inertia quasi-velocities `ζ = Φ s`.
///
/// # Errors
/// As [`gvc`].
pub fn normalized<const N: usize, M, S: Real>(
    model: &M,
    st: &mut JointStep<N, S>,
    q: &SVector<S, N>,
    qd: &SVector<S, N>,
    r: &Reference<N, S>,
) -> Result<SVector<S, N>, ControlError>
where
    M: Dynamics<N, S> + CoriolisMatrix<N, S> + Factorizations<N, S>,
{
    let t = terms(model, st, q, qd, r)?;
    let (phi, pivots) = normalized_factor(model, st.ordering, &t.mm)?;
    let tau = normalized_torque(st, &t, &phi);
    finish(st, &t, tau, pivots, phi)
}

/// The step of `st.law`.
///
/// # Errors
/// As the law's function.
pub fn step<const N: usize, M, S: Real>(
    model: &M,
    st: &mut JointStep<N, S>,
    q: &SVector<S, N>,
    qd: &SVector<S, N>,
    r: &Reference<N, S>,
) -> Result<SVector<S, N>, ControlError>
where
    M: Dynamics<N, S> + CoriolisMatrix<N, S> + Factorizations<N, S>,
{
    match st.law {
        Law::Classical => classical(model, st, q, qd, r),
        Law::Gvc(w) => gvc(model, st, w, q, qd, r),
        Law::Nqv | Law::Ngvc => normalized(model, st, q, qd, r),
    }
}
