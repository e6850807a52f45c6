//! Adaptive sliding-mode control (Slotine & Li 1987): track a trajectory with a model whose
//! inertial parameters are unknown or wrong (an unknown payload), and learn them on the way.
//!
//! What it does, in plain words: the controller computes the feedforward torque the model
//! would need for the *reference* motion, with its current parameter estimate, plus a damping
//! term on the sliding variable; and it moves the estimate in the direction that reduces the
//! sliding variable's energy. It needs only the base regressor ([`BaseRegressor`]): no mass
//! matrix, no inverse, no factorization.
//!
//! The gains that matter:
//! - `Λ` (`slope`): the bandwidth of the sliding surface `s = ė + Λe`; on `s = 0` each joint's
//!   error decays as `e^{−λt}`. Larger is stiffer and more sensitive to noise and sampling.
//! - `K_D` (`kd`): the damping that drives `s` to 0 (the Lyapunov function decreases by
//!   `sᵀ K_D s`). It must dominate what the estimate does not yet know.
//! - `Γ` (`gamma`, diagonal): the adaptation rate of each base parameter. Too small: the estimate
//!   barely moves; too large: the discrete update (at the controller's sample time) oscillates
//!   and the Lyapunov decrease is lost to the sampling error. Scale it to the parameters'
//!   magnitudes (a mass in kg and an inertia in kg m² are not alike).
//!
//! Conventions (those of [`crate::control::joint`]): `e = q_d − q`, `q̇_r = q̇_d + Λe`,
//! `q̈_r = q̈_d + Λė`, `s = q̇_r − q̇ = ė + Λe`. The law, from the paper:
//! ```text
//! τ   = Y_b(q, q̇, q̇_r, q̈_r) π̂ + K_D s (+ τ_switch)          (the control law)
//! π̂̇  = Γ Y_bᵀ(q, q̇, q̇_r, q̈_r) s                            (the adaptation law)
//! V   = ½ sᵀ M(q) s + ½ π̃ᵀ Γ⁻¹ π̃,   π̃ = π̂ − π
//! ```
//! `Y_b π = M q̈_r + C(q, q̇) q̇_r + G + F(q̇)` with the Christoffel `C`, so the closed loop is
//! `M ṡ + C s + K_D s = −Y_b π̃` and, because `Ṁ − 2C` is skew, `V̇ = −sᵀ K_D s ≤ 0`. (With
//! `s = q̇ − q̇_r` instead, both `K_D s` and the update change sign.) Friction in `Y_b` is at the
//! measured `q̇`, as the plant feels it, so it cancels exactly too.
//!
//! Discrete time: the estimate is integrated inside the controller by explicit Euler at the
//! elapsed time between calls, `π̂_k = P(π̂_{k−1} + (t_k − t_{k−1}) Γ Y_{k−1}ᵀ s_{k−1})`, then
//! the torque of call `k` uses `π̂_k`. A repeated call at the same time changes nothing; a call
//! back in time is [`ControlError::InvalidStep`]. `P` is the projection onto the box
//! [`Bounds`]: with a diagonal `Γ` it is the projection in the `Γ⁻¹` metric, so when the true
//! parameters are inside the box it never increases `π̃ᵀΓ⁻¹π̃`.
//!
//! Fixed rate: [`step_at`] (`control::step::adaptive`) is the same law for an interrupt handler,
//! its state (settings, estimate, pending rate, sample period `h`) in a caller-owned
//! [`AdaptiveStep`], the reference sample in, no time, no `f64`, all-or-nothing on an error.
//! [`AdaptiveController::step`] runs that code with `h = t − t_prev` rounded to `S`, so its
//! torques and estimates are what they were; the truth diagnostics stay in the controller.
//!
//! Scalar: the gains, bounds, estimate and diagnostics are in the regressor's scalar `S`
//! (`f64` unless `R: BaseRegressor<N, B, f32>`); the `f64` [`Controller`] boundary rounds `q`,
//! `q̇` in and widens `τ` out, the trajectory is sampled in `f64` and rounded, the sample time
//! stays `f64`. A generated `f32` module (`--scalar f32`, e.g. `iqv_models::f32::puma560`)
//! implements `BaseRegressor<N, B, f32>`, with `base_parameters` the `f64` map of its
//! parameters rounded once (`tests/tests/f32_regressor.rs`: on the PUMA 560 at 1 kHz the
//! `f32` law tracks as the `f64` one does).

use super::check;
use super::joint::Switching;
use super::step::switching_term;
use super::{ControlError, Controller};
use crate::real::Real;
use crate::regressor::BaseRegressor;
use crate::trajectory::{Reference, Trajectory};
use nalgebra::{SMatrix, SVector};

/// The gains of [`AdaptiveController`] (all diagonal).
///
/// # Example
/// ```
/// use iqv_runtime::control::adaptive::AdaptiveGains;
/// use iqv_runtime::nalgebra::SVector;
/// // 6 joints, 36 base parameters (the PUMA 560): adapt all of them at the same rate.
/// let gains = AdaptiveGains::<6, 36> {
///     slope: SVector::repeat(8.0),
///     kd: SVector::from([40.0, 60.0, 15.0, 0.3, 0.3, 0.05]),
///     gamma: SVector::repeat(0.5),
/// };
/// # let _ = gains;
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveGains<const N: usize, const B: usize, S: Real = f64> {
    /// `Λ`: bandwidth of the sliding surface (1/s), positive.
    pub slope: SVector<S, N>,
    /// `K_D`: damping on `s`, positive.
    pub kd: SVector<S, N>,
    /// `Γ`: adaptation rate per base parameter, non-negative (0 freezes a parameter).
    pub gamma: SVector<S, B>,
}

impl<const N: usize, const B: usize, S: Real> AdaptiveGains<N, B, S> {
    /// The same gains in scalar `T` (each value rounded once, exact when widening).
    #[must_use]
    pub fn cast<T: Real>(&self) -> AdaptiveGains<N, B, T> {
        AdaptiveGains {
            slope: super::joint::cast(&self.slope),
            kd: super::joint::cast(&self.kd),
            gamma: super::joint::cast(&self.gamma),
        }
    }
}

/// Box bounds of the parameter projection: `lower ≤ π̂ ≤ upper` (each may be infinite).
///
/// # Example
/// ```
/// use iqv_runtime::control::adaptive::Bounds;
/// use iqv_runtime::nalgebra::SVector;
/// // Each of 3 parameters within ±50 % of its nominal value.
/// let nominal = SVector::from([2.0, 0.5, 0.125]);
/// let b = Bounds::around(&nominal, &(nominal * 0.5));
/// assert_eq!(b.upper, SVector::from([3.0, 0.75, 0.1875]));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds<const B: usize, S: Real = f64> {
    pub lower: SVector<S, B>,
    pub upper: SVector<S, B>,
}

impl<const B: usize, S: Real> Bounds<B, S> {
    /// `center ± width` per parameter (`width ≥ 0`).
    #[must_use]
    pub fn around(center: &SVector<S, B>, width: &SVector<S, B>) -> Self {
        Bounds {
            lower: center - width.abs(),
            upper: center + width.abs(),
        }
    }

    /// The same bounds in scalar `T` (each value rounded once, exact when widening).
    #[must_use]
    pub fn cast<T: Real>(&self) -> Bounds<B, T> {
        Bounds {
            lower: super::joint::cast(&self.lower),
            upper: super::joint::cast(&self.upper),
        }
    }

    fn project(&self, p: &mut SVector<S, B>) {
        for i in 0..B {
            p[i] = p[i].max(self.lower[i]).min(self.upper[i]);
        }
    }
}

/// What the last step computed, for logs and plots.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveDiagnostics<const N: usize, S: Real = f64> {
    pub e: SVector<S, N>,
    pub s: SVector<S, N>,
    pub tau: SVector<S, N>,
    /// `‖π̂ − π‖` (NaN without [`AdaptiveController::truth`]).
    pub parameter_error: S,
    /// `½ π̃ᵀ Γ⁻¹ π̃` over the adapted parameters (NaN without the truth).
    pub parameter_energy: S,
    /// `½ sᵀ M s` with the true `M` (`M s` from the regressor at the truth; NaN without it).
    pub sliding_energy: S,
    /// `V` = the two energies above (NaN without the truth).
    pub lyapunov: S,
    /// How many parameters the projection held at a bound in this step.
    pub projected: usize,
}

impl<const N: usize, S: Real> Default for AdaptiveDiagnostics<N, S> {
    fn default() -> Self {
        let nan = S::of(f64::NAN);
        AdaptiveDiagnostics {
            e: SVector::zeros(),
            s: SVector::zeros(),
            tau: SVector::zeros(),
            parameter_error: nan,
            parameter_energy: nan,
            sliding_energy: nan,
            lyapunov: nan,
            projected: 0,
        }
    }
}

/// Slotine–Li adaptive sliding-mode control on a base regressor `R`.
///
/// # Example
/// ```
/// use iqv_models::puma560::Puma560;
/// use iqv_runtime::control::adaptive::{AdaptiveController, AdaptiveGains};
/// use iqv_runtime::control::Controller;
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::trajectory::Quintic;
/// let puma = Puma560::default(); // implements BaseRegressor<6, 36>
/// let start = SVector::from([0.0, -0.6, 0.5, 0.0, 0.4, 0.0]);
/// let traj = Quintic::new(start, start + SVector::repeat(0.5), 2.0)?;
/// let gains = AdaptiveGains::<6, 36> {
///     slope: SVector::repeat(8.0),
///     kd: SVector::from([40.0, 60.0, 15.0, 0.3, 0.3, 0.05]),
///     gamma: SVector::repeat(0.5),
/// };
/// // The estimate starts at the model's own base parameters.
/// let mut ctl = AdaptiveController::new(&puma, traj, gains);
/// let tau = ctl.torque(0.0, &start, &SVector::zeros())?;
/// assert!(tau.iter().all(|t| t.is_finite()));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug)]
pub struct AdaptiveController<'a, const N: usize, const B: usize, R, T, S: Real = f64> {
    pub model: &'a R,
    pub trajectory: T,
    pub gains: AdaptiveGains<N, B, S>,
    /// Optional switching term, as in the other sliding-mode laws (`+K sat(s/φ)` or `+K sgn s`).
    pub switching: Switching<N, S>,
    /// Projection of the estimate (none: unbounded).
    pub bounds: Option<Bounds<B, S>>,
    /// The true base parameters, when known (simulation): only for the diagnostics.
    pub truth: Option<SVector<S, B>>,
    estimate: SVector<S, B>,
    /// `(t, Γ Y_bᵀ s)` of the last call: the rate applied over the next interval.
    pending: Option<(f64, SVector<S, B>)>,
    last: AdaptiveDiagnostics<N, S>,
}

impl<'a, const N: usize, const B: usize, R, T, S: Real> AdaptiveController<'a, N, B, R, T, S>
where
    R: BaseRegressor<N, B, S>,
    T: Trajectory<N>,
{
    /// A controller starting from the model's own parameters, `π̂(0) = model.base_parameters()`.
    pub fn new(model: &'a R, trajectory: T, gains: AdaptiveGains<N, B, S>) -> Self {
        AdaptiveController {
            model,
            trajectory,
            gains,
            switching: Switching::None,
            bounds: None,
            truth: None,
            estimate: model.base_parameters(),
            pending: None,
            last: AdaptiveDiagnostics::default(),
        }
    }

    /// The current estimate `π̂`.
    pub fn estimate(&self) -> &SVector<S, B> {
        &self.estimate
    }

    /// Restart from `estimate` (projected), forgetting the pending update.
    pub fn reset(&mut self, estimate: SVector<S, B>) {
        self.estimate = estimate;
        if let Some(b) = &self.bounds {
            b.project(&mut self.estimate);
        }
        self.pending = None;
    }

    /// The quantities of the last step.
    pub fn last(&self) -> &AdaptiveDiagnostics<N, S> {
        &self.last
    }

    /// One control step at sample time `t`: applies the pending adaptation over
    /// `t − t_prev`, then computes the torque with the new estimate, all in the scalar `S`
    /// (the arithmetic of the fixed-rate [`step_at`], with `h = t − t_prev` rounded to `S`).
    /// A failed step changes nothing.
    pub fn step(
        &mut self,
        t: f64,
        q: &SVector<S, N>,
        qd: &SVector<S, N>,
    ) -> Result<SVector<S, N>, ControlError> {
        check::state(t, q, qd)?;
        if let Some((t_prev, _)) = self.pending {
            if t < t_prev {
                return Err(ControlError::InvalidStep { dt: t - t_prev });
            }
        }
        let r = self.trajectory.sample(t).cast::<S>();
        let (pending, h) = match &self.pending {
            Some((t_prev, rate)) => (Some(rate), S::of(t - t_prev)),
            None => (None, S::zero()),
        };
        let law = Law {
            gains: &self.gains,
            switching: &self.switching,
            bounds: self.bounds.as_ref(),
        };
        let a = law.advance(self.model, &self.estimate, pending, h, q, qd, &r)?;
        self.estimate = a.estimate;
        self.pending = Some((t, a.rate));

        let g = &self.gains;
        let mut d = AdaptiveDiagnostics {
            e: a.record.e,
            s: a.record.s,
            tau: a.record.tau,
            projected: a.record.projected,
            ..AdaptiveDiagnostics::default()
        };
        if let Some(truth) = &self.truth {
            let s = a.record.s;
            let err = self.estimate - truth;
            d.parameter_error = err.norm();
            d.parameter_energy = check::sum(
                (0..B)
                    .filter(|&i| g.gamma[i] > S::zero())
                    .map(|i| err[i] * err[i] / g.gamma[i]),
            ) * S::of(0.5);
            // M s = Y_b(q, 0, 0, s) π − Y_b(q, 0, 0, 0) π (gravity cancels, F(0) = 0).
            let zero = SVector::zeros();
            let ys = self.model.base_regressor(q, &zero, &zero, &s);
            let y0 = self.model.base_regressor(q, &zero, &zero, &zero);
            d.sliding_energy = s.dot(&((ys - y0) * truth)) * S::of(0.5);
            d.lyapunov = d.sliding_energy + d.parameter_energy;
        }
        self.last = d;
        Ok(a.record.tau)
    }
}

/// The law's settings, borrowed from the controller or from [`AdaptiveStep`].
struct Law<'s, const N: usize, const B: usize, S: Real> {
    gains: &'s AdaptiveGains<N, B, S>,
    switching: &'s Switching<N, S>,
    bounds: Option<&'s Bounds<B, S>>,
}

/// What one step computed, committed by the caller only if the step succeeded.
struct Advanced<const N: usize, const B: usize, S: Real> {
    estimate: SVector<S, B>,
    rate: SVector<S, B>,
    record: AdaptiveRecord<N, S>,
}

impl<const N: usize, const B: usize, S: Real> Law<'_, N, B, S> {
    /// The law's one source: `π̂ = P(π̂ + h · pending)` (if a rate is pending), then
    /// `τ = Y_b π̂ + K_D s + τ_switch` and the next rate `Γ Y_bᵀ s`, nothing written.
    #[allow(clippy::too_many_arguments)]
    fn advance<R: BaseRegressor<N, B, S>>(
        &self,
        model: &R,
        estimate: &SVector<S, B>,
        pending: Option<&SVector<S, B>>,
        h: S,
        q: &SVector<S, N>,
        qd: &SVector<S, N>,
        r: &Reference<N, S>,
    ) -> Result<Advanced<N, B, S>, ControlError> {
        check::joints("q", q)?;
        check::joints("qd", qd)?;
        check::joints("reference q_d", &r.q)?;
        check::joints("reference qd_d", &r.qd)?;
        check::joints("reference qdd_d", &r.qdd)?;
        let g = self.gains;
        let e = r.q - q;
        let ed = r.qd - qd;
        let qd_r = r.qd + g.slope.component_mul(&e);
        let qdd_r = r.qdd + g.slope.component_mul(&ed);
        let s = qd_r - qd;

        // π̂_k = P(π̂_{k−1} + h Γ Y_{k−1}ᵀ s_{k−1}).
        let mut estimate = *estimate;
        let mut projected = 0;
        if let Some(rate) = pending {
            let next = estimate + rate * h;
            estimate = next;
            if let Some(b) = self.bounds {
                b.project(&mut estimate);
                projected = (0..B).filter(|&i| estimate[i] != next[i]).count();
            }
        }

        let mut y = SMatrix::<S, N, B>::zeros();
        model.base_regressor_into(q, qd, &qd_r, &qdd_r, &mut y);
        let tau = y * estimate + g.kd.component_mul(&s) + switching_term(self.switching, &s);
        let rate = g.gamma.component_mul(&(y.transpose() * s));
        check::joints("adaptive torque Y π̂ + k_D s + switching", &tau)?;
        check::rows("adaptation rate Γ Yᵀ s", &rate)?;
        Ok(Advanced {
            estimate,
            rate,
            record: AdaptiveRecord {
                e,
                s,
                tau,
                projected,
            },
        })
    }
}

/// The byproducts of the last fixed-rate step (copies, no extra arithmetic).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveRecord<const N: usize, S: Real = f64> {
    /// `e = q_d − q`.
    pub e: SVector<S, N>,
    /// `s = ė + Λe`.
    pub s: SVector<S, N>,
    /// The command.
    pub tau: SVector<S, N>,
    /// How many parameters the projection held at a bound in this step.
    pub projected: usize,
}

impl<const N: usize, S: Real> Default for AdaptiveRecord<N, S> {
    fn default() -> Self {
        AdaptiveRecord {
            e: SVector::zeros(),
            s: SVector::zeros(),
            tau: SVector::zeros(),
            projected: 0,
        }
    }
}

/// The caller-owned state of the adaptive law's fixed-rate step ([`step_at`], exported as
/// `control::step::adaptive`): the settings of [`AdaptiveController`], the sample period, the
/// estimate and the rate pending from the last step.
///
/// # Example
/// ```
/// use iqv_models::puma560::Puma560;
/// use iqv_runtime::control::adaptive::AdaptiveGains;
/// use iqv_runtime::control::step::{self, AdaptiveStep};
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::regressor::BaseRegressor;
/// use iqv_runtime::trajectory::Reference;
/// let puma = Puma560::default();
/// let gains = AdaptiveGains::<6, 36> {
///     slope: SVector::repeat(8.0),
///     kd: SVector::from([40.0, 60.0, 15.0, 0.3, 0.3, 0.05]),
///     gamma: SVector::repeat(0.5),
/// };
/// // At 1 kHz, from the model's own base parameters.
/// let mut st = AdaptiveStep::new(gains, puma.base_parameters(), 1e-3);
/// let q = SVector::from([0.0, -0.6, 0.5, 0.0, 0.4, 0.0]);
/// let r = Reference::hold(q + SVector::repeat(0.01));
/// let tau = step::adaptive(&puma, &mut st, &q, &SVector::zeros(), &r)?;
/// assert_eq!(st.last.tau, tau);
/// // The first step only set the rate; the second applies it over one period.
/// let before = st.estimate;
/// step::adaptive(&puma, &mut st, &q, &SVector::zeros(), &r)?;
/// assert_ne!(st.estimate, before);
/// // A failed step (a non-finite velocity) leaves the whole state as it was.
/// let kept = st;
/// let bad = SVector::from([f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0]);
/// assert!(step::adaptive(&puma, &mut st, &q, &bad, &r).is_err());
/// assert_eq!(st, kept);
/// # Ok::<(), iqv_runtime::control::ControlError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveStep<const N: usize, const B: usize, S: Real = f64> {
    pub gains: AdaptiveGains<N, B, S>,
    /// Optional switching term (`+K sat(s/φ)` or `+K sgn s`).
    pub switching: Switching<N, S>,
    /// Projection of the estimate (none: unbounded).
    pub bounds: Option<Bounds<B, S>>,
    /// The sample period `h` (seconds): each step integrates the pending rate over it.
    pub period: S,
    /// The estimate `π̂`.
    pub estimate: SVector<S, B>,
    /// `Γ Y_bᵀ s` of the last step, applied at the next (none before the first step).
    pub pending: Option<SVector<S, B>>,
    /// What the last step computed.
    pub last: AdaptiveRecord<N, S>,
}

impl<const N: usize, const B: usize, S: Real> AdaptiveStep<N, B, S> {
    /// The state at `estimate` with `gains`, sample period `period`, no switching term, no
    /// bounds and nothing pending.
    pub fn new(gains: AdaptiveGains<N, B, S>, estimate: SVector<S, B>, period: S) -> Self {
        AdaptiveStep {
            gains,
            switching: Switching::None,
            bounds: None,
            period,
            estimate,
            pending: None,
            last: AdaptiveRecord::default(),
        }
    }
}

/// The fixed-rate step of the adaptive law (for an interrupt handler, `super::step::adaptive`):
/// at `(q, q̇)` and the reference sample `r`, applies the pending rate over `st.period`, then
/// returns the torque with the new estimate; nothing allocated, no time, no `f64`. All of `st`
/// is written, or (on an error) nothing.
///
/// # Errors
/// A non-finite input, period, torque or rate, or a negative period ([`ControlError`]).
pub fn step_at<const N: usize, const B: usize, R, S: Real>(
    model: &R,
    st: &mut AdaptiveStep<N, B, S>,
    q: &SVector<S, N>,
    qd: &SVector<S, N>,
    r: &Reference<N, S>,
) -> Result<SVector<S, N>, ControlError>
where
    R: BaseRegressor<N, B, S>,
{
    check::scalar("sample period h", st.period)?;
    if st.period < S::zero() {
        return Err(ControlError::InvalidStep {
            dt: st.period.wide(),
        });
    }
    let law = Law {
        gains: &st.gains,
        switching: &st.switching,
        bounds: st.bounds.as_ref(),
    };
    let a = law.advance(
        model,
        &st.estimate,
        st.pending.as_ref(),
        st.period,
        q,
        qd,
        r,
    )?;
    st.estimate = a.estimate;
    st.pending = Some(a.rate);
    st.last = a.record;
    Ok(a.record.tau)
}

/// The `f64` boundary: `q`, `q̇` rounded to `S`, the torque widened (the identity for `f64`).
impl<const N: usize, const B: usize, R, T, S: Real> Controller<N>
    for AdaptiveController<'_, N, B, R, T, S>
where
    R: BaseRegressor<N, B, S>,
    T: Trajectory<N>,
{
    fn torque(
        &mut self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, ControlError> {
        let tau = self.step(t, &q.map(S::of), &qd.map(S::of))?;
        Ok(tau.map(Real::wide))
    }

    /// `e1…`, `s1…`, the estimate `pi1…` (up to twelve), and with the truth the parameter
    /// error, the two energies and `lyapunov`.
    fn diagnostics(&self, sink: &mut dyn FnMut(&str, f64)) {
        let d = &self.last;
        super::log_vector(sink, "e", &d.e);
        super::log_vector(sink, "s", &d.s);
        super::log_vector(sink, "pi", &self.estimate);
        sink("param_error", d.parameter_error.wide());
        sink("param_energy", d.parameter_energy.wide());
        sink("sliding_energy", d.sliding_energy.wide());
        sink("lyapunov", d.lyapunov.wide());
        sink("projected", d.projected as f64);
    }
}
