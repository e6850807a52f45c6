//! Fung & Chang's force/motion sliding-mode control of closed-chain mechanisms.
//!
//! # In plain terms
//!
//! A closed chain (slider-crank, quick-return, toggle, four-bar) has more coordinates `Q` than
//! degrees of freedom: the loop closure `Φ(Q) = 0` ties the dependent coordinates to the
//! independent ones, and holding the loop together takes internal forces, the Lagrange
//! multipliers `λ`. This law does two things at once: it drives the independent coordinates
//! to a trajectory (a sliding surface on their error, with a switching term of magnitude `α`
//! that dominates the model's own torque), and, when every coordinate has an actuator, it
//! sets the internal force to a desired `λ_d` (a proportional loop with gain `K`). With fewer
//! actuators (a single crank motor) the motion is the same but `λ` is whatever the dynamics
//! give. The gains that matter: `slope` (Λ, 1/s, the error's decay rate once sliding),
//! `alpha` (the switching magnitude, relative to the model torque `Y1`; 1 in the paper) and
//! `k` (how strongly a multiplier error is corrected); a boundary layer
//! ([`Switching::Saturation`]) trades a small steady error for no chattering.
//!
//! ```
//! use iqv_models::slider_crank::SliderCrank;
//! use iqv_runtime::constrained::solve_dependent;
//! use iqv_runtime::control::fung::{FungController, FungGains};
//! use iqv_runtime::nalgebra::{SVector, Vector1, Vector2};
//! use iqv_runtime::trajectory::SetPoint;
//!
//! let crank = SliderCrank::default(); // Q = [φ, θ], θ independent
//! let gains = FungGains {
//!     slope: Vector1::new(5.0),
//!     alpha: 1.0,
//!     k: 1.0,
//!     lambda_d: Vector1::new(-15.0),
//! };
//! let ctl = FungController::<2, 1, 1, _, _>::new(&crank, SetPoint::new(Vector1::new(5.76)), gains);
//! // A consistent state: φ from the loop closure at θ = 4.712 rad.
//! let q = solve_dependent::<2, 1, _>(&crank, &Vector2::new(-0.3, 4.712), 1e-14, 50)?;
//! let step = ctl.step(0.0, &q, &SVector::zeros(), &SVector::zeros())?;
//! assert!(step.u.iter().all(|u| u.is_finite()));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # The equations
//!
//! Fung & Chang's eqs. 13–17 and 25, in the standard sign convention
//! (`M Q̈ + C Q̇ + G + Φ_Qᵀ λ = U + Q_A`, `M` positive definite):
//!
//! ```text
//! e_m = q − q_d,  s1 = ė_m + Λ e_m,  q̇_r = q̇_d − Λ e_m,  q̈_r = q̈_d − Λ ė_m
//! Y1 = M L q̈_r + N1 q̇_r + G        (N1 = M L̇ + C L; the regressor with one parameter α = 1)
//! ϕ = −α sgn(s1ᵀ Lᵀ Y1)             (or sat(·/ε): a boundary layer of width ε)
//! U = Y1 ϕ − L s1 + Φ_Qᵀ λ_c − Q_A,   λ_c = λ_d − K (λ − λ_d)
//! ```
//! `V = ½ s1ᵀ A s1` (`A = LᵀML`) gives `V̇ ≤ −s1ᵀLᵀL s1`. The multiplier depends on `λ_c`
//! affinely (`λ = λ0 + λ_c`, with `λ0` the multiplier the rest of `U` produces), so the algebraic
//! loop is solved exactly: `λ = λ_d + λ0/(1 + K)`.
//!
//! The chapter prints its equations with `M`, `C`, `G`, `Q_A` negated; mapped to this convention,
//! `λ_std = −λ_paper` and `U_std = −U_paper` (mechanisms.md §5). Its reported constraint forces
//! are `Φ_Qᵀ λ_std` in this convention.
//!
//! Actuation decides whether λ can be regulated: with [`Actuation::AllCoordinates`] `U` acts on
//! every coordinate (the chapter's law); with [`Actuation::Independent`] only the independent
//! coordinates are driven (`U = P LᵀU0`, the same reduced motion), and λ is then fixed by the
//! dynamics. [`FungController::new`] follows the model's `actuated:` declaration
//! ([`Actuation::from_model`]): all coordinates if it lists them all, otherwise
//! [`Actuation::Declared`], which drives the declared coordinates `B` with the same reduced
//! motion, `U = B (LᵀB)⁻¹ LᵀU0`.
//!
//! Fixed rate: [`step_at`] (`control::step::fung`) is the law without time; `iqv stats` prints
//! its worst-case count as the `step:fung` row (see `control::step`'s `# Cost`).

use super::joint::{cast, saturate};
use super::ControlError;
use crate::constrained::{Constraints, ReducedMap};
use crate::model::{CoriolisMatrix, Dynamics};
use crate::real::Real;
use crate::trajectory::{Reference, Trajectory};
use nalgebra::{SMatrix, SVector};

/// Which coordinates carry actuator inputs.
///
/// # Example
/// ```
/// use iqv_models::slider_crank::SliderCrank;
/// use iqv_runtime::control::fung::Actuation;
/// // The slider-crank declares both coordinates actuated (`actuated:` in its YAML).
/// assert_eq!(Actuation::from_model::<2, 1, SliderCrank>(), Actuation::AllCoordinates);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Actuation {
    /// `U ∈ ℝⁿ` on every coordinate (needed to regulate λ).
    #[default]
    AllCoordinates,
    /// Only the independent coordinates (e.g. a crank motor).
    Independent,
    /// The coordinates of the model's `actuated:` ([`Constraints::ACTUATED`]); as many as there
    /// are independent coordinates (else [`ControlError::InvalidActuation`]).
    Declared,
}

impl Actuation {
    /// What the model's `actuated:` declares: [`Actuation::AllCoordinates`] if it lists every
    /// coordinate (the default of the YAML), otherwise [`Actuation::Declared`].
    #[must_use]
    pub fn from_model<const N: usize, const K: usize, M: Constraints<N, K>>() -> Self {
        Self::of_actuated::<N>(M::ACTUATED)
    }

    /// [`Actuation::from_model`] from the model's `ACTUATED` list (any scalar).
    fn of_actuated<const N: usize>(actuated: &[usize]) -> Self {
        let all = (0..N).all(|i| actuated.contains(&i));
        if all {
            Actuation::AllCoordinates
        } else {
            Actuation::Declared
        }
    }
}

/// The switching function of (25) (was `Switch`; the same name as the joint-space laws'
/// [`super::joint::Switching`]). The width is `f64` for every scalar: a controller in `f32`
/// rounds it when it divides by it.
///
/// # Example
/// ```
/// use iqv_runtime::control::fung::Switching;
/// // A boundary layer of width 0.01 instead of sgn: no chattering, an O(0.01) steady error.
/// let smooth = Switching::Saturation { width: 0.01 };
/// # let _ = smooth;
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Switching {
    /// `sgn(x)`.
    Sign,
    /// `sat(x / width)`: a boundary layer.
    Saturation {
        /// Layer width ε.
        width: f64,
    },
}

/// Gains of the force/motion law.
///
/// # Example
/// ```
/// use iqv_runtime::control::fung::FungGains;
/// use iqv_runtime::nalgebra::Vector1;
/// // One independent coordinate, one constraint: Λ = 5 1/s, α = 1, K = 1, λ_d = −15 N.
/// let gains = FungGains { slope: Vector1::new(5.0), alpha: 1.0, k: 1.0, lambda_d: Vector1::new(-15.0) };
/// # let _ = gains;
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FungGains<const D: usize, const K: usize, S: Real = f64> {
    /// Slope Λ [1/s] of the sliding surface `s1 = ė_m + Λe_m` (was `lambda`; λ is the
    /// constraint multiplier here).
    pub slope: SVector<S, D>,
    /// α (the switching magnitude; 1 in the chapter).
    pub alpha: S,
    /// Force-error gain K.
    pub k: S,
    /// Desired multiplier, standard sign.
    pub lambda_d: SVector<S, K>,
}

impl<const D: usize, const K: usize, S: Real> FungGains<D, K, S> {
    /// The same gains in scalar `T` (each value rounded once, exact when widening).
    #[must_use]
    pub fn cast<T: Real>(&self) -> FungGains<D, K, T> {
        FungGains {
            slope: cast(&self.slope),
            alpha: T::of(self.alpha.wide()),
            k: T::of(self.k.wide()),
            lambda_d: cast(&self.lambda_d),
        }
    }
}

/// What the last step computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FungStep<const N: usize, const D: usize, const K: usize, S: Real = f64> {
    /// Generalized force on the coordinates.
    pub u: SVector<S, N>,
    pub s1: SVector<S, D>,
    pub e: SVector<S, D>,
    /// The multiplier this `u` produces (standard sign).
    pub lambda: SVector<S, K>,
    /// The commanded multiplier λ_c.
    pub lambda_c: SVector<S, K>,
}

/// The force/motion controller for an `N`-coordinate mechanism with `K` constraints and `D`
/// independent coordinates, tracking `trajectory` (of the independent coordinates).
///
/// # Example
/// ```
/// use iqv_models::slider_crank::SliderCrank;
/// use iqv_runtime::control::fung::{Actuation, FungController, FungGains, Switching};
/// use iqv_runtime::nalgebra::Vector1;
/// use iqv_runtime::trajectory::SetPoint;
/// let crank = SliderCrank::default();
/// let gains = FungGains { slope: Vector1::new(5.0), alpha: 1.0, k: 1.0, lambda_d: Vector1::new(-15.0) };
/// let mut ctl = FungController::<2, 1, 1, _, _>::new(&crank, SetPoint::new(Vector1::new(5.76)), gains);
/// ctl.switching = Switching::Saturation { width: 0.01 };
/// ctl.actuation = Actuation::Independent; // a crank motor only: λ is not regulated
/// # let _ = ctl;
/// ```
#[derive(Clone, Debug)]
pub struct FungController<'a, const N: usize, const K: usize, const D: usize, M, T, S: Real = f64> {
    pub model: &'a M,
    pub trajectory: T,
    pub gains: FungGains<D, K, S>,
    /// The switching function (was `switch`).
    pub switching: Switching,
    /// Which coordinates carry inputs; [`FungController::new`] takes the model's `actuated:`.
    pub actuation: Actuation,
}

impl<'a, const N: usize, const K: usize, const D: usize, M, T, S: Real>
    FungController<'a, N, K, D, M, T, S>
where
    M: Dynamics<N, S> + CoriolisMatrix<N, S> + Constraints<N, K, S> + ReducedMap<N, D, S>,
    T: Trajectory<D>,
{
    /// The law with `sgn` switching and the model's declared actuation
    /// ([`Actuation::from_model`]).
    pub fn new(model: &'a M, trajectory: T, gains: FungGains<D, K, S>) -> Self {
        FungController {
            model,
            trajectory,
            gains,
            switching: Switching::Sign,
            actuation: Actuation::of_actuated::<N>(<M as Constraints<N, K, S>>::ACTUATED),
        }
    }

    /// One step at `(Q, Q̇)` with applied forces `q_a`, in the model's scalar `S` (the
    /// trajectory is sampled in `f64` and rounded); the law is [`step_at`].
    pub fn step(
        &self,
        t: f64,
        q: &SVector<S, N>,
        qd: &SVector<S, N>,
        q_a: &SVector<S, N>,
    ) -> Result<FungStep<N, D, K, S>, ControlError> {
        super::check::scalar("t", t)?;
        // q and q̇ are checked before the sample, as they always were.
        super::check::joints("q", q)?;
        super::check::joints("qd", qd)?;
        let r = self.trajectory.sample(t).cast::<S>();
        step_at(
            self.model,
            &self.gains,
            self.switching,
            self.actuation,
            q,
            qd,
            q_a,
            &r,
        )
    }
}

/// The fixed-rate step of the law (for an interrupt handler, `super::step::fung`): at
/// `(Q, Q̇)` with applied forces `q_a` and the reference sample `r` of the independent
/// coordinates; nothing allocated, no time, no `f64`.
///
/// # Errors
/// A non-finite input or result, a failed factorization of `M` or of the Schur complement,
/// or an invalid declared actuation ([`ControlError`]).
#[allow(clippy::too_many_arguments)]
pub fn step_at<const N: usize, const K: usize, const D: usize, M, S: Real>(
    m: &M,
    g: &FungGains<D, K, S>,
    switching: Switching,
    actuation: Actuation,
    q: &SVector<S, N>,
    qd: &SVector<S, N>,
    q_a: &SVector<S, N>,
    r: &Reference<D, S>,
) -> Result<FungStep<N, D, K, S>, ControlError>
where
    M: Dynamics<N, S> + CoriolisMatrix<N, S> + Constraints<N, K, S> + ReducedMap<N, D, S>,
{
    super::check::joints("q", q)?;
    super::check::joints("qd", qd)?;
    super::check::joints("applied forces Q_A", q_a)?;
    let indep = <M as Constraints<N, K, S>>::INDEPENDENT;
    let qi = SVector::<S, D>::from_fn(|i, _| q[indep[i]]);
    let qdi = SVector::<S, D>::from_fn(|i, _| qd[indep[i]]);
    let e = qi - r.q;
    let ed = qdi - r.qd;
    let s1 = ed + g.slope.component_mul(&e);
    let qd_r = r.qd - g.slope.component_mul(&e);
    let qdd_r = r.qdd - g.slope.component_mul(&ed);

    let (mut mm, mut c, mut grav) = (SMatrix::zeros(), SMatrix::zeros(), SVector::zeros());
    m.joint_space_terms_into(q, qd, &mut mm, &mut c, &mut grav);
    let (mut l, mut ld) = (SMatrix::<S, N, D>::zeros(), SMatrix::<S, N, D>::zeros());
    m.reduced_map_into(q, &mut l)?;
    m.reduced_map_dot_into(q, qd, &mut ld)?;
    let n1 = mm * ld + c * l;
    let y1 = mm * l * qdd_r + n1 * qd_r + grav;
    let sw = s1.dot(&(l.transpose() * y1));
    let phi = -g.alpha
        * match switching {
            Switching::Sign => sw.sgn(),
            Switching::Saturation { width } => saturate(sw / S::of(width)),
        };
    let u_motion = y1 * phi - l * s1 - q_a;
    let u0 = match actuation {
        Actuation::AllCoordinates => u_motion,
        Actuation::Independent => {
            let reduced = l.transpose() * u_motion;
            let mut u = SVector::<S, N>::zeros();
            for (i, &k) in indep.iter().enumerate() {
                u[k] = reduced[i];
            }
            u
        }
        Actuation::Declared => {
            declared_input_of::<N, D, S>(<M as Constraints<N, K, S>>::ACTUATED, &l, &u_motion)?
        }
    };
    // λ0: the multiplier of U0 alone (KKT through the Schur complement).
    let jq = m.constraint_jacobian(q);
    let bias = m.constraint_bias(q, qd);
    let chol = super::check::inertia_cholesky("M(Q)", &mm)?;
    let rhs = u0 + q_a - c * qd - grav - m.friction(qd);
    let minv_jt = chol.solve(&jq.transpose());
    let schur = jq * minv_jt;
    let schur = super::check::cholesky("Φ_Q M⁻¹ Φ_Qᵀ", schur)?;
    let lambda0 = schur.solve(&(jq * chol.solve(&rhs) + bias));
    let (lambda, lambda_c, u) = match actuation {
        Actuation::AllCoordinates => {
            let lambda = g.lambda_d + lambda0 / (S::one() + g.k);
            let lambda_c = g.lambda_d - (lambda - g.lambda_d) * g.k;
            (lambda, lambda_c, u0 + jq.transpose() * lambda_c)
        }
        // Φ_Qᵀλ_c is not realisable with these inputs: λ is what the dynamics give.
        Actuation::Independent | Actuation::Declared => (lambda0, SVector::zeros(), u0),
    };
    super::check::joints("input U", &u)?;
    super::check::rows("multiplier λ", &lambda)?;
    Ok(FungStep {
        u,
        s1,
        e,
        lambda,
        lambda_c,
    })
}

/// [`declared_input_of`] with the `ACTUATED` list of the `f64` model `M`.
#[cfg(test)]
fn declared_input<const N: usize, const K: usize, const D: usize, M: Constraints<N, K>>(
    l: &SMatrix<f64, N, D>,
    u_motion: &SVector<f64, N>,
) -> Result<SVector<f64, N>, ControlError> {
    declared_input_of::<N, D, f64>(M::ACTUATED, l, u_motion)
}

/// `U = B (LᵀB)⁻¹ LᵀU0` on the declared coordinates `B = act` (the same reduced force `LᵀU`).
fn declared_input_of<const N: usize, const D: usize, S: Real>(
    act: &[usize],
    l: &SMatrix<S, N, D>,
    u_motion: &SVector<S, N>,
) -> Result<SVector<S, N>, ControlError> {
    if act.len() != D || act.iter().any(|&k| k >= N) {
        return Err(ControlError::InvalidActuation {
            actuated: act.len(),
            independent: D,
        });
    }
    // (LᵀB)_ij = L[act[j], i]
    let ltb = SMatrix::<S, D, D>::from_fn(|i, j| l[(act[j], i)]);
    let w = ltb
        .try_inverse()
        .map(|inv| inv * (l.transpose() * u_motion))
        .ok_or(ControlError::InvalidActuation {
            actuated: act.len(),
            independent: D,
        })?;
    let mut u = SVector::<S, N>::zeros();
    for (j, &k) in act.iter().enumerate() {
        u[k] = w[j];
    }
    Ok(u)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Only what the actuation logic reads: `ACTUATED`.
    struct Declared<const A: usize>;

    impl<const A: usize> Constraints<2, 1> for Declared<A> {
        const INDEPENDENT: &'static [usize] = &[1];
        const ACTUATED: &'static [usize] = if A == 2 { &[0, 1] } else { &[A] };
        const CLOSED_FORM_STAGES: usize = 0;
        fn closed_form_candidates(
            &self,
            _: usize,
            _: &SVector<f64, 2>,
        ) -> Option<(usize, [f64; 2], bool)> {
            None
        }
        fn applied_forces_into(
            &self,
            _: &SVector<f64, 2>,
            _: &SVector<f64, 2>,
            _: &mut SVector<f64, 2>,
        ) {
        }
        fn constraint_into(&self, _: &SVector<f64, 2>, _: &mut SVector<f64, 1>) {}
        fn constraint_jacobian_into(&self, _: &SVector<f64, 2>, _: &mut SMatrix<f64, 1, 2>) {}
        fn constraint_bias_into(
            &self,
            _: &SVector<f64, 2>,
            _: &SVector<f64, 2>,
            _: &mut SVector<f64, 1>,
        ) {
        }
    }

    #[test]
    fn the_declared_actuation_is_the_default_and_keeps_the_reduced_force() {
        assert_eq!(
            Actuation::from_model::<2, 1, Declared<2>>(),
            Actuation::AllCoordinates
        );
        assert_eq!(
            Actuation::from_model::<2, 1, Declared<0>>(),
            Actuation::Declared
        );
        // L = [−Φ_p⁻¹Φ_q; 1] for the dependent coordinate 0 and the independent 1.
        let l = SMatrix::<f64, 2, 1>::new(-0.7, 1.0);
        let u0 = SVector::<f64, 2>::new(3.0, -2.0);
        for a in [0, 1] {
            let u = if a == 0 {
                declared_input::<2, 1, 1, Declared<0>>(&l, &u0).unwrap()
            } else {
                declared_input::<2, 1, 1, Declared<1>>(&l, &u0).unwrap()
            };
            // Only the declared coordinate is driven, with the same reduced force LᵀU.
            assert_eq!(u[1 - a], 0.0);
            assert!(((l.transpose() * u)[0] - (l.transpose() * u0)[0]).abs() < 1e-12);
        }
        // Two actuators for one independent coordinate: not this law's case.
        assert_eq!(
            declared_input::<2, 1, 1, Declared<2>>(&l, &u0),
            Err(ControlError::InvalidActuation {
                actuated: 2,
                independent: 1
            })
        );
    }
}
