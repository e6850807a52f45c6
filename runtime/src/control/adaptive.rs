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
//! Scalar: the gains, bounds, estimate and diagnostics are in the regressor's scalar `S`
//! (`f64` unless `R: BaseRegressor<N, B, f32>`); the `f64` [`Controller`] boundary rounds `q`,
//! `q̇` in and widens `τ` out, the trajectory is sampled in `f64` and rounded, the sample time
//! stays `f64`. A generated `f32` module (`--scalar f32`, e.g. `iqv_models::f32::puma560`)
//! implements `BaseRegressor<N, B, f32>`, with `base_parameters` the `f64` map of its
//! parameters rounded once (`tests/tests/f32_regressor.rs`: on the PUMA 560 at 1 kHz the
//! `f32` law tracks as the `f64` one does).

use super::check;
use super::joint::Switching;
use super::{ControlError, Controller};
use crate::real::Real;
use crate::regressor::BaseRegressor;
use crate::trajectory::Trajectory;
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
    /// `t − t_prev`, then computes the torque with the new estimate, all in the scalar `S`.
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
        let g = &self.gains;
        let e = r.q - q;
        let ed = r.qd - qd;
        let qd_r = r.qd + g.slope.component_mul(&e);
        let qdd_r = r.qdd + g.slope.component_mul(&ed);
        let s = qd_r - qd;

        // π̂_k = P(π̂_{k−1} + h Γ Y_{k−1}ᵀ s_{k−1}).
        let mut projected = 0;
        if let Some((t_prev, rate)) = self.pending {
            let next = self.estimate + rate * S::of(t - t_prev);
            self.estimate = next;
            if let Some(b) = &self.bounds {
                b.project(&mut self.estimate);
                projected = (0..B).filter(|&i| self.estimate[i] != next[i]).count();
            }
        }

        let mut y = SMatrix::<S, N, B>::zeros();
        self.model.base_regressor_into(q, qd, &qd_r, &qdd_r, &mut y);
        let tau = y * self.estimate + g.kd.component_mul(&s) + self.switching_term(&s);
        let rate = g.gamma.component_mul(&(y.transpose() * s));
        check::joints("adaptive torque Y π̂ + k_D s + switching", &tau)?;
        check::rows("adaptation rate Γ Yᵀ s", &rate)?;
        self.pending = Some((t, rate));

        let mut d = AdaptiveDiagnostics {
            e,
            s,
            tau,
            projected,
            ..AdaptiveDiagnostics::default()
        };
        if let Some(truth) = &self.truth {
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
        Ok(tau)
    }

    fn switching_term(&self, s: &SVector<S, N>) -> SVector<S, N> {
        match &self.switching {
            Switching::None => SVector::zeros(),
            Switching::Sign { gain } => gain.component_mul(&s.map(S::sgn)),
            Switching::Saturation { gain, width } => {
                let sat = s.zip_map(width, |si, w| super::joint::saturate(si / w));
                gain.component_mul(&sat)
            }
        }
    }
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
