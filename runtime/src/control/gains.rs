//! Gains from the model: working gains for any generated model from a few physical choices.
//!
//! # Tuning guide
//!
//! Choose three things, in the words of a control engineer:
//!
//! * **Bandwidth ω [rad/s]** of each joint's (or task coordinate's) tracking-error dynamics.
//!   The error decays like `e^{−ωt}`: ω = 30 rad/s settles in about 0.15 s. Higher ω means
//!   stiffer tracking and less error from model mismatch (the steady error under an unmodelled
//!   torque `Δτ` is about `Δτ / (ω² m)`), but it is limited by the sample time (keep
//!   `ω·T_s ≤ 0.05`, i.e. ω ≤ 50 rad/s at 1 ms: [`Design::for_sample_time`]), by unmodelled
//!   actuator and structural dynamics, and by torque limits.
//! * **Damping ratio ζ** of the same dynamics: 1 is critically damped (no overshoot), below 1
//!   overshoots, above 1 is slower. The classical law has no position gain and is always at
//!   least critically damped (ζ < 1 is taken as 1).
//! * **Robustness margin** against the expected disturbance (the torque the model does not
//!   explain: payload error, friction, …): [`boundary_layer`] builds the switching term
//!   `K sat(s/φ)` with `K = (1 + η) d` for a disturbance bound `d` (from
//!   [`disturbance_bound`]: a relative model error times the gravity and inertial torques at a
//!   reference state). A larger `K` rejects more disturbance; a thinner layer `φ` tracks more
//!   precisely but chatters (a relay at `φ → 0`). `φ` follows from Slotine's balance condition
//!   `K/φ = λ m`: inside the layer the switching term is a velocity gain of the same rate as
//!   the sliding surface, so it neither chatters at the sample rate nor slows the loop.
//!
//! # What the gains do and how they are scaled
//!
//! Every joint-space law of [`super::joint`] closes the loop `M ṡ + (C + K_v) s + k_P e = Δ`
//! with `s = ė + Λe`. Near a reference configuration, with `K_v = κ M` and `k_P = μ M`, each
//! joint's error obeys `ë + (λ + κ) ė + (κλ + μ) e = 0`: matching `s² + 2ζωs + ω²` gives the
//! [`Rates`] `λ` (sliding-surface slope, 1/s, [`Gains::slope`]), `κ` (velocity-feedback rate,
//! 1/s) and `μ` (position-feedback rate, 1/s²). Because `Λ` is kinematic it is the same on every
//! joint; `K_v` and `k_P` are torques and must scale with the inertia, which is what a single
//! gain on every joint gets wrong (a wrist 10⁴ times lighter than the shoulder then sees a rate
//! 10⁴ times higher and the sampled loop diverges). The law's own `K_v` fixes how:
//!
//! | law | `K_v` | `k_D` for `K_v = κ M(q_ref)` |
//! |---|---|---|
//! | classical | `k_D` | `κ m`, `m_i = 1/(M⁻¹)_ii` (diagonal: the coupling is left out) |
//! | GVC, R1 | `L k_D Lᵀ` | `κ N` (the pivots: `ν = Lᵀq̇` has inertia `N`) |
//! | GVC, R2 | `L N k_D Lᵀ` | `κ` on every quasi-velocity |
//! | NQV, NGVC | `Φᵀ k_D Φ` | `κ` on every quasi-velocity (`ϑ = Φq̇` has unit inertia) |
//!
//! So for GVC and the normalized laws `K_v = κ M` holds exactly at `q_ref` (GVC R1) or at every
//! configuration (R2, NQV, NGVC): their gains do not need the inertia at all. The position gain
//! and the switching term are joint-space and diagonal in every law: `k_P = μ m`, `K/φ = λ m`.
//!
//! A diagonal gain `κ D` cannot equal `κ M`; which diagonal matters. With `D = diag(M)` the
//! eigenvalues of the loop matrix `M⁻¹D` have no bound: on strongly coupled arms (the Panda)
//! the largest is many times 1, the sampled loop runs that many times faster than designed and
//! the classical law lost 0.76 rad of tracking (`tests/tests/usability_gains.rs`). With `D_ii = m_i =
//! 1/(M⁻¹)_ii`, the inertia a joint shows while the others move freely, `D^½M⁻¹D^½` has a unit
//! diagonal, so every joint alone has exactly the rate `κ` and no mode is faster than `nκ`.
//!
//! The operational-space laws ([`super::operational`]) use the same `K_v` on the joint-space
//! `s`; their `Λ` acts on the task error (same rate λ on every coordinate) and their `k_P` on
//! the task error through `Jᵀ`: `k_P,i = μ / (J M⁻¹ Jᵀ)_ii`, the inertia seen along task
//! coordinate `i` ([`task_gains`]).
//!
//! ```
//! use iqv_runtime::control::gains::Design;
//! use iqv_runtime::control::joint::Law;
//! let r = Design::new(30.0, 1.0).rates(Law::Nqv);
//! assert_eq!((r.surface, r.velocity, r.position), (30.0, 30.0, 0.0));
//! ```

use super::joint::{Gains, GvcWeighting, Law, Ordering, Switching};
use super::operational::TaskGains;
use super::ControlError;
use crate::factor::{Factorizations, Ldlt};
use crate::kinematics::TaskMap;
use crate::math::sqrt;
use crate::model::Dynamics;
use crate::real::Real;
use nalgebra::{SMatrix, SVector};

/// The physical choices the gains follow from.
///
/// # Example
/// ```
/// use iqv_runtime::control::gains::Design;
/// // A 1 ms controller: ω = 50 rad/s, critically damped.
/// let d = Design::for_sample_time(1e-3);
/// assert_eq!(d, Design::new(50.0, 1.0));
/// // Slower, with a little overshoot.
/// let soft = Design::new(20.0, 0.7);
/// # let _ = soft;
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Design {
    /// Closed-loop bandwidth ω [rad/s] of the tracking-error dynamics.
    pub bandwidth: f64,
    /// Damping ratio ζ (1: critically damped).
    pub damping: f64,
}

/// The rates of the error dynamics a [`Design`] asks for (the inertia-free part of the gains).
///
/// # Example
/// ```
/// use iqv_runtime::control::gains::Design;
/// use iqv_runtime::control::joint::Law;
/// // ζ = 1: λ = κ = ω, no position feedback needed.
/// let r = Design::new(40.0, 1.0).rates(Law::Ngvc);
/// assert_eq!((r.surface, r.velocity, r.position), (40.0, 40.0, 0.0));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rates {
    /// λ [1/s]: slope of the sliding surface `s = ė + λe`.
    pub surface: f64,
    /// κ [1/s]: velocity feedback, `K_v = κ M`.
    pub velocity: f64,
    /// μ [1/s²]: position feedback, `k_P = μ M`.
    pub position: f64,
}

/// `ω·T_s` of [`Design::for_sample_time`].
pub const BANDWIDTH_PER_SAMPLE_RATE: f64 = 0.05;

impl Design {
    /// Bandwidth ω [rad/s] and damping ratio ζ.
    #[must_use]
    pub const fn new(bandwidth: f64, damping: f64) -> Self {
        Design { bandwidth, damping }
    }

    /// Critically damped at the highest bandwidth a sampled loop of period `dt` \[s\] keeps well
    /// inside its stability region (`ω = 0.05 / dt`, e.g. 50 rad/s at 1 ms).
    #[must_use]
    pub fn for_sample_time(dt: f64) -> Self {
        Design::new(BANDWIDTH_PER_SAMPLE_RATE / dt, 1.0)
    }

    /// The rates for `law`: `ζ ≤ 1` gives `λ = κ = ζω`, `μ = ω²(1 − ζ²)`; `ζ > 1` (and the
    /// classical law, which has no position term, for every ζ) gives the two real poles
    /// `λ, κ = ω(ζ ∓ √(ζ² − 1))`, `μ = 0`.
    #[must_use]
    pub fn rates(&self, law: Law) -> Rates {
        let (w, z) = (self.bandwidth, self.damping);
        let z = if law == Law::Classical { z.max(1.0) } else { z };
        if z <= 1.0 {
            Rates {
                surface: z * w,
                velocity: z * w,
                position: w * w * (1.0 - z * z),
            }
        } else {
            let r = sqrt(z * z - 1.0);
            Rates {
                surface: w * (z - r),
                velocity: w * (z + r),
                position: 0.0,
            }
        }
    }

    fn check(&self) -> Result<(), ControlError> {
        let ok = self.bandwidth.is_finite()
            && self.bandwidth > 0.0
            && self.damping.is_finite()
            && self.damping > 0.0;
        if ok {
            Ok(())
        } else {
            Err(ControlError::InvalidDesign {
                bandwidth: self.bandwidth,
                damping: self.damping,
            })
        }
    }
}

/// `m_i = 1 / (M⁻¹)_ii`: the inertia joint `i` shows when the other joints move freely (see
/// the module docs: a diagonal gain `κ m` gives every joint its own rate exactly `κ`, and the
/// loop's fastest mode at most `n κ`, where `κ diag(M)` has no such bound).
fn effective_inertia<const N: usize, S: Real>(
    mm: &SMatrix<S, N, N>,
) -> Result<SVector<S, N>, ControlError> {
    let chol = super::check::inertia_cholesky("M(q_ref)", mm)?;
    let inv = chol.inverse();
    let m = inv.diagonal().map(|x| S::one() / x);
    super::check::joints("effective inertia 1/(M⁻¹)_ii", &m)?;
    Ok(m)
}

fn mass_matrix<const N: usize, S: Real, M: Dynamics<N, S>>(
    model: &M,
    q_ref: &SVector<S, N>,
) -> Result<SMatrix<S, N, N>, ControlError> {
    let mm = model.mass_matrix(q_ref);
    super::check::matrix("M(q_ref)", &mm)?;
    Ok(mm)
}

/// The velocity gain `k_D` of `law` (in its elimination `ordering`) with `K_v = κ M(q_ref)`.
fn velocity_gain<const N: usize, S: Real, M: Dynamics<N, S> + Factorizations<N, S>>(
    model: &M,
    law: Law,
    ordering: Ordering,
    mm: &SMatrix<S, N, N>,
    kappa: f64,
) -> Result<SVector<S, N>, ControlError> {
    let kappa = S::of(kappa);
    Ok(match law {
        Law::Classical => effective_inertia(mm)? * kappa,
        Law::Gvc(GvcWeighting::R1) => {
            let mut f = Ldlt::default();
            match ordering {
                Ordering::FromBase => model.ldlt_from_base_into(mm, &mut f)?,
                Ordering::FromTip => model.ldlt_from_tip_into(mm, &mut f)?,
            }
            f.d * kappa
        }
        Law::Gvc(GvcWeighting::R2) | Law::Nqv | Law::Ngvc => SVector::repeat(kappa),
    })
}

/// Joint-space gains of `law` (eliminated in `ordering`, usually [`Law::default_ordering`])
/// for the error dynamics of `design`, scaled by the inertia at `q_ref` (see the module docs).
/// The rates are computed in `f64` and rounded once to the model's scalar `S`.
///
/// # Errors
/// [`ControlError::InvalidDesign`] for a non-positive or non-finite bandwidth or damping;
/// [`ControlError::NotPositiveDefinite`] if `M(q_ref)` is not; [`ControlError::NonFiniteValue`]
/// if `M(q_ref)` has a NaN.
pub fn joint_gains<const N: usize, S: Real, M: Dynamics<N, S> + Factorizations<N, S>>(
    model: &M,
    law: Law,
    ordering: Ordering,
    q_ref: &SVector<S, N>,
    design: &Design,
) -> Result<Gains<N, S>, ControlError> {
    design.check()?;
    let r = design.rates(law);
    let mm = mass_matrix(model, q_ref)?;
    Ok(Gains {
        kd: velocity_gain(model, law, ordering, &mm, r.velocity)?,
        slope: SVector::repeat(S::of(r.surface)),
        kp: effective_inertia(&mm)? * S::of(r.position),
    })
}

/// A bound on the joint torque the model does not explain, `d = δ (|G(q_ref)| + |M(q_ref)| a)`,
/// for a relative model error `δ` (0.2 for a 20 % payload or mass error) and the largest
/// expected joint accelerations `a` [rad/s² or m/s²] (`|·|` entrywise).
///
/// # Errors
/// [`ControlError::NonFiniteValue`] if the model or the inputs are not finite.
pub fn disturbance_bound<const N: usize, S: Real, M: Dynamics<N, S>>(
    model: &M,
    q_ref: &SVector<S, N>,
    relative_error: f64,
    max_acceleration: &SVector<S, N>,
) -> Result<SVector<S, N>, ControlError> {
    super::check::scalar("relative_error", relative_error)?;
    super::check::joints("max_acceleration", max_acceleration)?;
    let mm = mass_matrix(model, q_ref)?;
    let g = model.gravity(q_ref);
    let d = (g.abs() + mm.abs() * max_acceleration.abs()) * S::of(relative_error.abs());
    super::check::joints("disturbance bound", &d)?;
    Ok(d)
}

/// The switching term `K sat(s/φ)` against a disturbance bound `d` [N·m or N] with a margin
/// `η ≥ 0`: `K = (1 + η) d`, `φ = K / (λ M_ii(q_ref))` (Slotine's balance condition: inside the
/// layer the term is a velocity gain of rate λ). A joint with `d_i = 0` gets no switching.
///
/// # Errors
/// As [`joint_gains`]; [`ControlError::NonFiniteValue`] for a non-finite `d` or `η`.
pub fn boundary_layer<const N: usize, S: Real, M: Dynamics<N, S>>(
    model: &M,
    law: Law,
    q_ref: &SVector<S, N>,
    design: &Design,
    disturbance: &SVector<S, N>,
    margin: f64,
) -> Result<Switching<N, S>, ControlError> {
    design.check()?;
    super::check::joints("disturbance", disturbance)?;
    super::check::scalar("margin", margin)?;
    let lambda = S::of(design.rates(law).surface);
    let m = effective_inertia(&mass_matrix(model, q_ref)?)?;
    let gain = disturbance.abs() * S::of(1.0 + margin.abs());
    // A zero gain with a positive width is no switching at all (and no division by zero).
    let width = SVector::from_fn(|i, _| {
        let w = gain[i] / (lambda * m[i]);
        if w.is_finite() && w > S::zero() {
            w
        } else {
            S::one()
        }
    });
    Ok(Switching::Saturation { gain, width })
}

/// Gains of the operational-space law `law` on task map `map` for `design`, at `q_ref`, with
/// pseudo-inverse damping `damping` (ρ: `(JᵀJ + ρI)⁻¹Jᵀ`; about the square of the smallest
/// singular value of `J` to be trusted, e.g. `1e-4`). `k_D` as [`joint_gains`] (elimination
/// from the base, as [`super::operational::TaskController`] does for GVC and NGVC, from the
/// tip for NQV); `Λ = λ`; `k_P,i = μ / (J M⁻¹ Jᵀ)_ii` (0 for a coordinate `q_ref` does not move).
///
/// # Errors
/// As [`joint_gains`]; [`ControlError::NonFiniteValue`] for a non-finite or negative damping.
pub fn task_gains<const N: usize, const K: usize, S: Real, M, F>(
    model: &M,
    map: &F,
    law: Law,
    q_ref: &SVector<S, N>,
    design: &Design,
    damping: f64,
) -> Result<TaskGains<N, K, S>, ControlError>
where
    M: Dynamics<N, S> + Factorizations<N, S>,
    F: TaskMap<N, K, S>,
{
    design.check()?;
    if !(damping.is_finite() && damping >= 0.0) {
        return Err(ControlError::NonFiniteValue {
            quantity: "damping",
            index: super::Index::Scalar,
            value: damping,
        });
    }
    let r = design.rates(law);
    let mm = mass_matrix(model, q_ref)?;
    let ordering = match law {
        Law::Nqv => Ordering::FromTip,
        _ => Ordering::FromBase,
    };
    let kd = velocity_gain(model, law, ordering, &mm, r.velocity)?;
    let chol = super::check::inertia_cholesky("M(q_ref)", &mm)?;
    let j = map.jacobian(q_ref);
    super::check::matrix("J(q_ref)", &j)?;
    let minv_jt = chol.solve(&j.transpose());
    let position = S::of(r.position);
    let kp = SVector::from_fn(|i, _| {
        let w = (j.row(i) * minv_jt.column(i))[(0, 0)];
        if w > S::zero() && w.is_finite() {
            position / w
        } else {
            S::zero()
        }
    });
    Ok(TaskGains {
        kd,
        slope: SVector::repeat(S::of(r.surface)),
        kp,
        damping: S::of(damping),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poly(law: Law, d: &Design) -> (f64, f64) {
        let r = d.rates(law);
        // s² + (λ + κ)s + (κλ + μ)
        (r.surface + r.velocity, r.velocity * r.surface + r.position)
    }

    #[test]
    fn rates_place_the_poles_of_the_design() {
        for &(w, z) in &[(30.0, 1.0), (50.0, 0.7), (10.0, 1.5), (1.0, 0.2)] {
            let d = Design::new(w, z);
            for law in [Law::Gvc(GvcWeighting::R1), Law::Nqv, Law::Ngvc] {
                let (a1, a0) = poly(law, &d);
                assert!((a1 - 2.0 * z * w).abs() < 1e-9 * w, "{law:?} {w} {z}");
                assert!((a0 - w * w).abs() < 1e-9 * w * w, "{law:?} {w} {z}");
                let r = d.rates(law);
                assert!(r.surface > 0.0 && r.velocity > 0.0 && r.position >= 0.0);
            }
            // The classical law has no position term: at least critically damped.
            let (a1, a0) = poly(Law::Classical, &d);
            assert!((a1 - 2.0 * z.max(1.0) * w).abs() < 1e-9 * w);
            assert!((a0 - w * w).abs() < 1e-9 * w * w);
            assert_eq!(d.rates(Law::Classical).position, 0.0);
        }
    }

    #[test]
    fn invalid_designs_are_errors() {
        for d in [
            Design::new(0.0, 1.0),
            Design::new(f64::NAN, 1.0),
            Design::new(10.0, -1.0),
            Design::new(f64::INFINITY, 1.0),
        ] {
            assert!(matches!(d.check(), Err(ControlError::InvalidDesign { .. })));
        }
        assert!(Design::for_sample_time(1e-3).check().is_ok());
        assert_eq!(Design::for_sample_time(1e-3).bandwidth, 50.0);
    }
}
