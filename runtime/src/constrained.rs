//! Closed-chain mechanisms: holonomic constraints `Φ(Q) = 0` implemented by generated code, and
//! the constrained forward dynamics
//! ```text
//! [M  Φ_Qᵀ] [Q̈]   [τ − C Q̇ − G]
//! [Φ_Q  0 ] [λ] = [−Φ̇_Q Q̇ − 2α Φ̇ − β² Φ]
//! ```
//! (Baumgarte stabilisation with `α`, `β`; `α = β = 0` is the exact index-1 form), solved with
//! static matrices through the Schur complement `Φ_Q M⁻¹ Φ_Qᵀ`. The constraint force on the
//! coordinates is `F = −Φ_Qᵀ λ`. A singular configuration (`Φ_Q` rank-deficient: a dead point of
//! a linkage) or an indefinite `M` is an error value, never NaN.

use crate::control::{check, ControlError, Index};
use crate::model::{CoriolisMatrix, Dynamics};
use crate::real::Real;
use nalgebra::{SMatrix, SVector};

/// Holonomic constraints of an `N`-coordinate mechanism with `K` constraints.
pub trait Constraints<const N: usize, const K: usize, S: Real = f64> {
    /// Indices of the independent coordinates `q ⊂ Q`.
    const INDEPENDENT: &'static [usize];
    /// Indices of the coordinates that carry actuator inputs (`B_u` as a selection).
    const ACTUATED: &'static [usize];
    /// Number of closed-form stages the compiler found for the dependent coordinates (0: none;
    /// use [`solve_dependent`]).
    const CLOSED_FORM_STAGES: usize;
    /// Stage `stage` of the closed form: the coordinate it solves, its two candidate values
    /// (computed from `q` with the earlier stages' coordinates filled in) and whether the
    /// coordinate is an angle (candidates are then equal modulo 2π choices). `None` where the
    /// configuration has no real solution (unreachable) or the stage does not exist.
    fn closed_form_candidates(
        &self,
        stage: usize,
        q: &SVector<S, N>,
    ) -> Option<(usize, [S; 2], bool)>;
    /// Generalized applied forces `Q_A(Q, Q̇) = Σ J_Pᵀ F + J_ωᵀ τ` of the model's `forces` (base-
    /// frame forces at body points and torques on the bodies).
    fn applied_forces_into(&self, q: &SVector<S, N>, qd: &SVector<S, N>, out: &mut SVector<S, N>);
    /// `Φ(Q)`.
    fn constraint_into(&self, q: &SVector<S, N>, out: &mut SVector<S, K>);
    /// `Φ_Q = ∂Φ/∂Q`.
    fn constraint_jacobian_into(&self, q: &SVector<S, N>, out: &mut SMatrix<S, K, N>);
    /// `Φ̇_Q Q̇` (the acceleration-level bias: `Φ̈ = Φ_Q Q̈ + Φ̇_Q Q̇`).
    fn constraint_bias_into(&self, q: &SVector<S, N>, qd: &SVector<S, N>, out: &mut SVector<S, K>);

    /// By-value `Q_A(Q, Q̇)`.
    fn applied_forces(&self, q: &SVector<S, N>, qd: &SVector<S, N>) -> SVector<S, N> {
        let mut out = SVector::zeros();
        self.applied_forces_into(q, qd, &mut out);
        out
    }
    /// By-value `Φ(Q)`.
    fn constraint(&self, q: &SVector<S, N>) -> SVector<S, K> {
        let mut out = SVector::zeros();
        self.constraint_into(q, &mut out);
        out
    }
    /// By-value `Φ_Q`.
    fn constraint_jacobian(&self, q: &SVector<S, N>) -> SMatrix<S, K, N> {
        let mut out = SMatrix::zeros();
        self.constraint_jacobian_into(q, &mut out);
        out
    }
    /// By-value `Φ̇_Q Q̇`.
    fn constraint_bias(&self, q: &SVector<S, N>, qd: &SVector<S, N>) -> SVector<S, K> {
        let mut out = SVector::zeros();
        self.constraint_bias_into(q, qd, &mut out);
        out
    }
}

/// `Φ_p` is singular here (a dead point of the linkage): `L(q)` does not exist.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SingularConfiguration {
    /// `det Φ_p`.
    pub det: f64,
    /// The product of the row norms of `Φ_Q` it was compared with.
    pub scale: f64,
}

impl core::fmt::Display for SingularConfiguration {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "singular configuration: det Φ_p = {:e} (scale {:e}), the dependent coordinates are not determined",
            self.det, self.scale
        )
    }
}

impl core::error::Error for SingularConfiguration {}

impl From<SingularConfiguration> for ControlError {
    fn from(e: SingularConfiguration) -> Self {
        ControlError::Singular {
            quantity: "Φ_p at a dead point; det Φ_p",
            index: Index::Scalar,
            value: e.det,
        }
    }
}

/// The reduced map `L(q) = ∂Q/∂q = [−Φ_p⁻¹Φ_q ; I]` (rows in coordinate order) of an
/// `N`-coordinate mechanism with `D` independent coordinates, and its rate.
pub trait ReducedMap<const N: usize, const D: usize, S: Real = f64> {
    /// `L(Q)`; an error at a dead point (`Φ_p` singular).
    fn reduced_map_into(
        &self,
        q: &SVector<S, N>,
        out: &mut SMatrix<S, N, D>,
    ) -> Result<(), SingularConfiguration>;
    /// `L̇(Q, Q̇) = Σ_k ∂L/∂Q_k Q̇_k`.
    fn reduced_map_dot_into(
        &self,
        q: &SVector<S, N>,
        qd: &SVector<S, N>,
        out: &mut SMatrix<S, N, D>,
    ) -> Result<(), SingularConfiguration>;
}

/// The reduced model in the independent coordinates `q` (Fung & Chang eqs. 9–10): along the
/// manifold `Q̇ = L q̇`, so `Lᵀ(M L q̈ + N1 q̇ + G) = Lᵀ(U + Q_A)` with
/// `A = LᵀML` (d×d, the Lyapunov weight of the controller), `N1 = ML̇ + CL` (n×d) and `LᵀG`.
/// Generated models emit the three in one fused body; [`reduced_dynamics_composed`] computes
/// them from `M`, `C`, `G`, `L` and `L̇` (the baseline it is benchmarked against).
pub trait ReducedDynamics<const N: usize, const D: usize, S: Real = f64>:
    ReducedMap<N, D, S>
{
    /// `A`, `N1` and `LᵀG` at `(Q, Q̇)`; an error at a dead point.
    fn reduced_dynamics_into(
        &self,
        q: &SVector<S, N>,
        qd: &SVector<S, N>,
        a: &mut SMatrix<S, D, D>,
        n1: &mut SMatrix<S, N, D>,
        lg: &mut SVector<S, D>,
    ) -> Result<(), SingularConfiguration>;
}

/// `(A, N1, LᵀG)` by matrix products of the generated `M`, `C`, `G`, `L` and `L̇`.
#[allow(clippy::type_complexity)]
pub fn reduced_dynamics_composed<const N: usize, const D: usize, M>(
    model: &M,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> Result<(SMatrix<f64, D, D>, SMatrix<f64, N, D>, SVector<f64, D>), SingularConfiguration>
where
    M: Dynamics<N> + CoriolisMatrix<N> + ReducedMap<N, D>,
{
    let (mut m, mut c, mut g) = (SMatrix::zeros(), SMatrix::zeros(), SVector::zeros());
    model.joint_space_terms_into(q, qd, &mut m, &mut c, &mut g);
    let (mut l, mut ld) = (SMatrix::zeros(), SMatrix::zeros());
    model.reduced_map_into(q, &mut l)?;
    model.reduced_map_dot_into(q, qd, &mut ld)?;
    Ok((l.transpose() * m * l, m * ld + c * l, l.transpose() * g))
}

/// Baumgarte stabilisation gains (`0, 0`: none).
///
/// # Example
/// ```
/// use iqv_runtime::constrained::Baumgarte;
/// // Drift of Φ decays like a critically damped second-order system at about 20 rad/s.
/// let stab = Baumgarte { alpha: 20.0, beta: 20.0 };
/// assert_eq!(Baumgarte::default(), Baumgarte { alpha: 0.0, beta: 0.0 }); // exact index-1 form
/// # let _ = stab;
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Baumgarte {
    pub alpha: f64,
    pub beta: f64,
}

/// Accelerations and multipliers of the constrained motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstrainedAcceleration<const N: usize, const K: usize> {
    pub qdd: SVector<f64, N>,
    pub lambda: SVector<f64, K>,
}

/// Solves the KKT system above for `(Q̈, λ)` under the generalized force `tau`.
///
/// # Errors
/// [`ControlError::NonFiniteValue`] naming the input, `Φ_Q`, `M(Q)` entry, `Q̈` joint or `λ`
/// row that is not finite; [`ControlError::NotPositiveDefinite`] for an indefinite `M`;
/// [`ControlError::Singular`] of `Φ_Q M⁻¹ Φ_Qᵀ` with its failed pivot at a dead point.
pub fn forward_dynamics<const N: usize, const K: usize, M>(
    model: &M,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    tau: &SVector<f64, N>,
    stab: Baumgarte,
) -> Result<ConstrainedAcceleration<N, K>, ControlError>
where
    M: Dynamics<N> + CoriolisMatrix<N> + Constraints<N, K>,
{
    check::joints("q", q)?;
    check::joints("qd", qd)?;
    check::joints("generalized force τ", tau)?;
    let (mut m, mut c, mut g) = (SMatrix::zeros(), SMatrix::zeros(), SVector::zeros());
    model.joint_space_terms_into(q, qd, &mut m, &mut c, &mut g);
    let rhs = tau - c * qd - g - model.friction(qd);
    let jq = model.constraint_jacobian(q);
    check::matrix("constraint Jacobian Φ_Q", &jq)?;
    let mut gamma = -model.constraint_bias(q, qd);
    if stab.alpha != 0.0 || stab.beta != 0.0 {
        gamma -= (jq * qd) * (2.0 * stab.alpha) + model.constraint(q) * (stab.beta * stab.beta);
    }
    let chol = check::inertia_cholesky("M(Q)", &m)?;
    let minv_jt = chol.solve(&jq.transpose());
    let minv_rhs = chol.solve(&rhs);
    let lambda = check::cholesky("Φ_Q M⁻¹ Φ_Qᵀ", jq * minv_jt)?.solve(&(jq * minv_rhs - gamma));
    let qdd = minv_rhs - minv_jt * lambda;
    check::joints("constrained acceleration Q̈", &qdd)?;
    check::rows("multiplier λ", &lambda)?;
    Ok(ConstrainedAcceleration { qdd, lambda })
}

/// The force the constraints exert on the coordinates, `F = −Φ_Qᵀλ` (standard sign: with it
/// the unconstrained equations `M Q̈ + C Q̇ + G = U + Q_A + F` hold).
pub fn constraint_forces<const N: usize, const K: usize, M>(
    model: &M,
    q: &SVector<f64, N>,
    lambda: &SVector<f64, K>,
) -> SVector<f64, N>
where
    M: Constraints<N, K>,
{
    -(model.constraint_jacobian(q).transpose() * lambda)
}

/// The longest fixed integration step the runtime accepts, in seconds ([`rk4_step`], the
/// fixed-step simulators of [`crate::sim`]). Fixed-step RK4 of a mechanism needs steps well
/// below its fastest time constant (milliseconds for the bundled robots); a step of seconds is
/// a unit slip or a corrupted input, and its result would be finite nonsense or overflow.
pub const MAX_FIXED_STEP: f64 = 1.0;

/// Whether `dt` is a valid fixed step: finite, positive and at most [`MAX_FIXED_STEP`]
/// (subnormal steps are valid; the step count they imply is checked by the simulators).
#[must_use]
pub(crate) fn valid_fixed_step(dt: f64) -> bool {
    dt > 0.0 && dt <= MAX_FIXED_STEP
}

/// One fixed RK4 step of the constrained motion under a generalized force `u` held over the
/// step (a sampled-data controller), with Baumgarte stabilisation `stab`.
///
/// # Errors
/// [`ControlError::InvalidStep`] unless `0 < dt ≤ MAX_FIXED_STEP` (NaN included), checked
/// first; [`ControlError::NonFiniteValue`] for a non-finite state, force or result;
/// [`ControlError::NotPositiveDefinite`] for an indefinite `M` and [`ControlError::Singular`]
/// at a dead point, from [`forward_dynamics`] at any stage.
pub fn rk4_step<const N: usize, const K: usize, M>(
    model: &M,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    u: &SVector<f64, N>,
    dt: f64,
    stab: Baumgarte,
) -> Result<(SVector<f64, N>, SVector<f64, N>), ControlError>
where
    M: Dynamics<N> + CoriolisMatrix<N> + Constraints<N, K>,
{
    if !valid_fixed_step(dt) {
        return Err(ControlError::InvalidStep { dt });
    }
    check::joints("q", q)?;
    check::joints("qd", qd)?;
    check::joints("input u", u)?;
    let acc =
        |q: &SVector<f64, N>, qd: &SVector<f64, N>| -> Result<SVector<f64, N>, ControlError> {
            Ok(forward_dynamics::<N, K, M>(model, q, qd, u, stab)?.qdd)
        };
    let k1 = (*qd, acc(q, qd)?);
    let k2 = (
        qd + k1.1 * (dt / 2.0),
        acc(&(q + k1.0 * (dt / 2.0)), &(qd + k1.1 * (dt / 2.0)))?,
    );
    let k3 = (
        qd + k2.1 * (dt / 2.0),
        acc(&(q + k2.0 * (dt / 2.0)), &(qd + k2.1 * (dt / 2.0)))?,
    );
    let k4 = (qd + k3.1 * dt, acc(&(q + k3.0 * dt), &(qd + k3.1 * dt))?);
    let q_new = q + (k1.0 + k2.0 * 2.0 + k3.0 * 2.0 + k4.0) * (dt / 6.0);
    let qd_new = qd + (k1.1 + k2.1 * 2.0 + k3.1 * 2.0 + k4.1) * (dt / 6.0);
    check::joints("q after the step", &q_new)?;
    check::joints("qd after the step", &qd_new)?;
    Ok((q_new, qd_new))
}

/// Newton's method on `Φ(Q) = 0` for the dependent coordinates, the independent ones held:
/// `p = σ(q)` from the guess in `q`, until `max |Φ| ≤ tol` within `max_iter` iterations. Also
/// the projection of a drifted state back onto the position manifold.
///
/// # Errors
/// [`ControlError::InvalidTolerance`] unless `tol` is finite and `≥ 0` (checked first);
/// [`ControlError::NonFiniteValue`] for a non-finite guess or iterate;
/// [`ControlError::Singular`] at a dead point (`Φ_p` singular);
/// [`ControlError::NoConvergence`] if `max_iter` iterations do not reach `tol`.
pub fn solve_dependent<const N: usize, const K: usize, M>(
    model: &M,
    q: &SVector<f64, N>,
    tol: f64,
    max_iter: usize,
) -> Result<SVector<f64, N>, ControlError>
where
    M: Constraints<N, K>,
{
    let indep = M::INDEPENDENT;
    let dependent: [usize; K] = {
        let mut d = [0usize; K];
        let mut k = 0;
        for i in 0..N {
            if !indep.contains(&i) && k < K {
                d[k] = i;
                k += 1;
            }
        }
        d
    };
    if !(tol.is_finite() && tol >= 0.0) {
        return Err(ControlError::InvalidTolerance { tol });
    }
    check::joints("guess Q", q)?;
    let mut q = *q;
    for _ in 0..max_iter {
        let phi = model.constraint(&q);
        check::rows("constraint Φ(Q)", &phi)?;
        if phi.amax() <= tol {
            return Ok(q);
        }
        let jq = model.constraint_jacobian(&q);
        let jp = SMatrix::<f64, K, K>::from_fn(|r, c| jq[(r, dependent[c])]);
        // Gauss–Newton through the normal equations (Cholesky works for any static K).
        let step = check::cholesky("Φ_pᵀ Φ_p (Newton step)", jp.transpose() * jp)?
            .solve(&(jp.transpose() * phi));
        for (c, &i) in dependent.iter().enumerate() {
            q[i] -= step[c];
        }
        check::joints("Newton iterate Q", &q)?;
    }
    let residual = model.constraint(&q).amax();
    if residual <= tol {
        return Ok(q);
    }
    Err(ControlError::NoConvergence {
        residual,
        iterations: max_iter,
    })
}

/// Removes the velocity component that violates `Φ_Q Q̇ = 0`, in the kinetic-energy metric:
/// `Q̇ ← Q̇ − M⁻¹Φ_Qᵀ (Φ_Q M⁻¹ Φ_Qᵀ)⁻¹ Φ_Q Q̇`.
pub fn project_velocity<const N: usize, const K: usize, M>(
    model: &M,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> Result<SVector<f64, N>, ControlError>
where
    M: Dynamics<N> + CoriolisMatrix<N> + Constraints<N, K>,
{
    let jq = model.constraint_jacobian(q);
    let m = model.mass_matrix(q);
    check::matrix("constraint Jacobian Φ_Q", &jq)?;
    let chol = check::inertia_cholesky("M(Q)", &m)?;
    let minv_jt = chol.solve(&jq.transpose());
    let s = check::cholesky("Φ_Q M⁻¹ Φ_Qᵀ", jq * minv_jt)?;
    Ok(qd - minv_jt * s.solve(&(jq * qd)))
}

/// The dependent coordinates in closed form (where the compiler found one), taking at every
/// stage the candidate nearest to the guess (angles shifted by whole turns towards it).
/// `Singular` if there is no closed form or the configuration is unreachable.
pub fn solve_dependent_closed_form<const N: usize, const K: usize, M>(
    model: &M,
    guess: &SVector<f64, N>,
) -> Result<SVector<f64, N>, ControlError>
where
    M: Constraints<N, K>,
{
    if M::CLOSED_FORM_STAGES == 0 {
        return Err(ControlError::Singular {
            quantity: "closed form of the dependent coordinates (the model has none)",
            index: Index::Scalar,
            value: f64::NAN,
        });
    }
    let mut q = *guess;
    for stage in 0..M::CLOSED_FORM_STAGES {
        let (i, cands, angle) =
            model
                .closed_form_candidates(stage, &q)
                .ok_or(ControlError::Singular {
                    quantity: "closed-form stage (no real solution: unreachable)",
                    index: Index::Row(stage),
                    value: f64::NAN,
                })?;
        let g = guess[i];
        let near = |c: f64| {
            if angle {
                let turns = crate::math::floor((g - c) / core::f64::consts::TAU + 0.5);
                c + turns * core::f64::consts::TAU
            } else {
                c
            }
        };
        let (a, b) = (near(cands[0]), near(cands[1]));
        q[i] = if (a - g).abs() <= (b - g).abs() { a } else { b };
        if !q[i].is_finite() {
            return Err(ControlError::NonFiniteValue {
                quantity: "closed-form coordinate",
                index: Index::Joint(i),
                value: q[i],
            });
        }
    }
    Ok(q)
}
