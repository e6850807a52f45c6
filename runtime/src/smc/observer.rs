//! The equivalent-control observer (6).
//!
//! In plain terms: a low-pass estimate of the "equivalent control", the part of the input
//! that the nominal model does not explain (gravity, friction, mismatch, contact). Its one
//! gain is the bandwidth `l` per component: higher follows disturbances faster but passes
//! more noise and needs `l·T ≪ 1` for the sample time `T`.
//!
//! For a task with `σ̇ = Γ (u − u_eq)` (Γ the task's nominal `Ω`, slowly varying) the observer
//! ```text
//! ξ̇ = −L ξ + L (u + L Γ⁻¹ σ),     û_eq = ξ − L Γ⁻¹ σ,     L = diag(lᵢ) > 0
//! ```
//! gives `d/dt û_eq + L û_eq = L u_eq`: a first-order low-pass of `u_eq = u − Γ⁻¹σ̇` with
//! bandwidth `lᵢ` per component that never differentiates `σ`. It needs only `(u, σ)` and `Γ⁻¹`
//! (the task inertia `A_n`, `M_φ` or `M_n`), which the caller computes from the model.
//!
//! Three discretizations for a sample time `T` ([`Discretization`]):
//!
//! * explicit step: one forward-Euler step of the ξ-equation per sample (stable for `lᵢT < 2`);
//!   a caller that integrates ξ with its own ODE solver uses [`rate`] and [`output`] instead;
//! * ZOH-exact: `ξ_{k+1} = e^{−LT} ξ_k + (I − e^{−LT})(u_k + L Γ_k⁻¹ σ_k)`,
//!   `û_k = ξ_k − L Γ_k⁻¹ σ_k` (exact for `u` and `σ` held over the step; with `σ` ramping over
//!   the step it keeps a bias of about `(lᵢT/2)(u_eq − u)`, which vanishes in closed loop where
//!   `u → u_eq`);
//! * filtered difference: `û_k = e^{−LT} û_{k−1} + (I − e^{−LT})[u_{k−1} − Γ⁻¹(σ_k − σ_{k−1})/T]`
//!   (exact for `σ̇ = Γ(u − u_eq)` with `u`, `u_eq` and `Γ` constant over the step).
//!
//! **Dynamic separation.** Choose `lᵢT ≪ 1` (the discrete filter then matches the continuous
//! one) and the observer bandwidth well above the closed-loop rate ρ of [`super::law`] (say
//! `l ≥ 5ρ`): the estimation error then decays faster than the sliding variable, and the loop
//! behaves as the ideal `σ̇ = −ρΨ(σ)`. The sampled loop with the linear law has its poles near
//! `e^{−lT}` and `e^{−ρT}` only while `(l + ρ)T` stays well below 2.

use super::InvalidGain;
use crate::control::{check, ControlError};
use crate::real::Real;
use nalgebra::{SMatrix, SVector};

/// How [`Observer::update`] advances the observer between samples.
///
/// # Example
/// ```
/// use iqv_runtime::smc::Discretization;
/// assert_eq!(Discretization::default(), Discretization::ZeroOrderHold);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Discretization {
    /// One explicit (forward-Euler) step of the continuous observer per sample.
    ExplicitStep,
    /// The ZOH-exact solution of the ξ-equation with `u` and `σ` held over the sample.
    #[default]
    ZeroOrderHold,
    /// The exact low-pass of the differenced equivalent control `u − Γ⁻¹Δσ/T`.
    FilteredDifference,
}

/// `ξ̇ = −Lξ + L(u + LΓ⁻¹σ)` of the continuous observer (6), for a caller-side integrator.
#[must_use]
pub fn rate<const M: usize, S: Real>(
    l: &SVector<S, M>,
    xi: &SVector<S, M>,
    u: &SVector<S, M>,
    sigma: &SVector<S, M>,
    gamma_inv: &SMatrix<S, M, M>,
) -> SVector<S, M> {
    l.component_mul(&(u + l.component_mul(&(gamma_inv * sigma)) - xi))
}

/// `û_eq = ξ − LΓ⁻¹σ` of the continuous observer (6).
#[must_use]
pub fn output<const M: usize, S: Real>(
    l: &SVector<S, M>,
    xi: &SVector<S, M>,
    sigma: &SVector<S, M>,
    gamma_inv: &SMatrix<S, M, M>,
) -> SVector<S, M> {
    xi - l.component_mul(&(gamma_inv * sigma))
}

/// A sampled equivalent-control observer: call [`Observer::update`] with the new `σ_k` (it
/// returns `û_eq,k`), then [`Observer::apply`] with the input `u_k` actually applied (after
/// saturation), once per sample.
///
/// # Example
/// ```
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::smc::{Discretization, Observer};
/// // Bandwidth 200 rad/s per component: l·T = 0.1 at a 0.5 ms sample time.
/// let obs = Observer::new(SVector::<f64, 3>::repeat(200.0), Discretization::ZeroOrderHold)?
///     // Start from a gravity estimate instead of zero, to avoid the initial transient.
///     .with_initial_estimate(SVector::from([0.0, 12.0, 3.0]));
/// # let _ = obs;
/// # Ok::<(), iqv_runtime::smc::InvalidGain>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observer<const M: usize, S: Real = f64> {
    l: SVector<S, M>,
    kind: Discretization,
    initial: SVector<S, M>,
    started: bool,
    /// ξ_k (explicit step, ZOH).
    xi: SVector<S, M>,
    /// Current sample k: û_k, σ_k, `LΓ_k⁻¹σ_k` and u_k.
    estimate: SVector<S, M>,
    sigma: SVector<S, M>,
    drive: SVector<S, M>,
    u: SVector<S, M>,
    /// Previous sample k − 1 (filtered difference) and the interval between them.
    has_prev: bool,
    prev_estimate: SVector<S, M>,
    prev_sigma: SVector<S, M>,
    prev_u: SVector<S, M>,
    dt: S,
    /// `e^{−L dt}` for the cached `dt` (recomputed only when `dt` changes).
    decay: SVector<S, M>,
}

impl<const M: usize, S: Real> Observer<M, S> {
    /// An observer with bandwidths `l` (rad/s, all finite and positive), estimate 0 at start.
    ///
    /// # Errors
    /// [`InvalidGain`] if some `lᵢ` is not finite and positive.
    pub fn new(l: SVector<S, M>, kind: Discretization) -> Result<Self, InvalidGain> {
        if !l.iter().all(|x| x.is_finite() && *x > S::zero()) {
            return Err(InvalidGain(
                "observer bandwidths must be finite and positive",
            ));
        }
        Ok(Self {
            l,
            kind,
            initial: SVector::zeros(),
            started: false,
            xi: SVector::zeros(),
            estimate: SVector::zeros(),
            sigma: SVector::zeros(),
            drive: SVector::zeros(),
            u: SVector::zeros(),
            has_prev: false,
            prev_estimate: SVector::zeros(),
            prev_sigma: SVector::zeros(),
            prev_u: SVector::zeros(),
            dt: S::zero(),
            decay: SVector::repeat(S::one()),
        })
    }

    /// Starts from the estimate `u0` instead of 0 (e.g. nominal gravity).
    #[must_use]
    pub fn with_initial_estimate(mut self, u0: SVector<S, M>) -> Self {
        self.initial = u0;
        self.reset();
        self
    }

    /// Forgets all samples; the next [`Observer::update`] starts again from the initial estimate.
    pub fn reset(&mut self) {
        self.started = false;
        self.has_prev = false;
        self.estimate = self.initial;
        self.u = self.initial;
    }

    /// The bandwidths `lᵢ`.
    #[must_use]
    pub fn bandwidth(&self) -> &SVector<S, M> {
        &self.l
    }

    /// The discretization.
    #[must_use]
    pub fn discretization(&self) -> Discretization {
        self.kind
    }

    /// The estimate `û_eq` of the current sample.
    #[must_use]
    pub fn estimate(&self) -> &SVector<S, M> {
        &self.estimate
    }

    /// Starts a sample `dt` after the previous one (`dt = 0` re-evaluates the current sample,
    /// e.g. a repeated call at the same time) with the sliding variable `σ_k` and the task
    /// inertia `Γ_k⁻¹`, and returns `û_eq,k`. The first call returns the initial estimate.
    ///
    /// # Errors
    /// [`ControlError::InvalidStep`] for a negative, NaN or infinite `dt`, and under
    /// [`Discretization::ExplicitStep`] for a `dt` with `lᵢ dt ≥ 2` for some `i` (forward Euler
    /// on the observer is unstable there: use [`Discretization::ZeroOrderHold`] or a shorter
    /// sample time), checked before anything else (an invalid `dt` leaves the observer
    /// unchanged); [`ControlError::NonFiniteValue`] for non-finite inputs or estimate.
    pub fn update(
        &mut self,
        dt: f64,
        sigma: &SVector<S, M>,
        gamma_inv: &SMatrix<S, M, M>,
    ) -> Result<SVector<S, M>, ControlError> {
        if !(dt.is_finite() && dt >= 0.0) {
            return Err(ControlError::InvalidStep { dt });
        }
        self.advance(S::of(dt), sigma, gamma_inv)
    }

    /// [`Observer::update`] with the sample period in `S` (the fixed-rate step,
    /// [`super::step`]): no `f64`. For `f64` the two are the same code.
    ///
    /// # Errors
    /// As [`Observer::update`].
    pub fn advance(
        &mut self,
        h: S,
        sigma: &SVector<S, M>,
        gamma_inv: &SMatrix<S, M, M>,
    ) -> Result<SVector<S, M>, ControlError> {
        let two = S::of(2.0);
        let unstable =
            self.kind == Discretization::ExplicitStep && self.l.iter().any(|l| *l * h >= two);
        if !(h.is_finite() && h >= S::zero()) || unstable {
            return Err(ControlError::InvalidStep { dt: h.wide() });
        }
        check::rows("sliding variable σ", sigma)?;
        check::matrix("observer inertia Γ⁻¹", gamma_inv)?;
        let drive = self.l.component_mul(&(gamma_inv * sigma));
        if !self.started {
            self.started = true;
            self.xi = self.initial + drive;
            self.estimate = self.initial;
            self.u = self.initial;
            self.sigma = *sigma;
            self.drive = drive;
            return Ok(self.estimate);
        }
        if h > S::zero() {
            if h != self.dt {
                self.dt = h;
                self.decay = self.l.map(|l| (-l * h).exponential());
            }
            let held = self.u + self.drive;
            match self.kind {
                Discretization::ExplicitStep => {
                    self.xi += self.l.component_mul(&(held - self.xi)) * h;
                }
                Discretization::ZeroOrderHold => {
                    self.xi = self.decay.component_mul(&self.xi)
                        + (SVector::repeat(S::one()) - self.decay).component_mul(&held);
                }
                Discretization::FilteredDifference => {}
            }
            self.has_prev = true;
            self.prev_estimate = self.estimate;
            self.prev_sigma = self.sigma;
            self.prev_u = self.u;
        }
        self.sigma = *sigma;
        self.drive = drive;
        let estimate = match self.kind {
            Discretization::ExplicitStep | Discretization::ZeroOrderHold => self.xi - drive,
            Discretization::FilteredDifference if self.has_prev => {
                let differenced = self.prev_u - gamma_inv * (sigma - self.prev_sigma) / self.dt;
                self.decay.component_mul(&self.prev_estimate)
                    + (SVector::repeat(S::one()) - self.decay).component_mul(&differenced)
            }
            Discretization::FilteredDifference => self.estimate,
        };
        check::rows("observer estimate", &estimate)?;
        if self.kind == Discretization::FilteredDifference {
            self.xi = estimate + drive;
        }
        self.estimate = estimate;
        Ok(estimate)
    }

    /// Records the input `u_k` applied at the current sample (call after [`Observer::update`]).
    ///
    /// # Errors
    /// [`ControlError::NonFiniteValue`] for a non-finite input (the stored input is unchanged).
    pub fn apply(&mut self, u: &SVector<S, M>) -> Result<(), ControlError> {
        check::rows("observer input u", u)?;
        self.u = *u;
        Ok(())
    }
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::*;
    use crate::control::Index;
    use nalgebra::{Matrix2, Vector2};
    use std::string::ToString;

    const KINDS: [Discretization; 3] = [
        Discretization::ExplicitStep,
        Discretization::ZeroOrderHold,
        Discretization::FilteredDifference,
    ];

    /// A coupled SPD task inverse inertia Γ and its inverse.
    fn gamma() -> (Matrix2<f64>, Matrix2<f64>) {
        let g = Matrix2::new(2.0, 0.6, 0.6, 0.9);
        (g, g.try_inverse().unwrap())
    }

    /// Runs the observer on the synthetic plant `σ̇ = Γ(u − u_eq(t))`, integrated exactly over
    /// each sample for `u` held and `u_eq` sampled at the step's midpoint, under an open-loop
    /// input `u(t)`. Returns `(t_k, û_k, u_eq(t_k))` at every sample.
    fn run(
        kind: Discretization,
        l: Vector2<f64>,
        t_sample: f64,
        steps: usize,
        u: impl Fn(f64) -> Vector2<f64>,
        u_eq: impl Fn(f64) -> Vector2<f64>,
    ) -> std::vec::Vec<(f64, Vector2<f64>, Vector2<f64>)> {
        let (g, gi) = gamma();
        let mut obs = Observer::new(l, kind).unwrap();
        let mut sigma = Vector2::new(0.3, -0.2);
        let mut out = std::vec::Vec::new();
        for k in 0..=steps {
            let t = k as f64 * t_sample;
            let dt = if k == 0 { 0.0 } else { t_sample };
            let est = obs.update(dt, &sigma, &gi).unwrap();
            out.push((t, est, u_eq(t)));
            let uk = u(t);
            obs.apply(&uk).unwrap();
            sigma += g * (uk - u_eq(t + 0.5 * t_sample)) * t_sample;
        }
        out
    }

    /// After a step of `u_eq` the error at `t = 1/lᵢ` is `e⁻¹` of the initial one (6).
    #[test]
    fn a_step_is_followed_at_the_designed_bandwidth() {
        let l = Vector2::new(40.0, 100.0);
        let t_sample = 1e-4;
        let step = Vector2::new(5.0, -3.0);
        for kind in KINDS {
            let log = run(
                kind,
                l,
                t_sample,
                2500,
                |t| Vector2::new(t.sin(), 0.5),
                |_| step,
            );
            for i in 0..2 {
                let k = (1.0 / (l[i] * t_sample)).round() as usize;
                let (t, est, ueq) = log[k];
                assert!((t - 1.0 / l[i]).abs() < 1e-9);
                let ratio = (ueq[i] - est[i]) / step[i];
                let err = (ratio - (-1.0f64).exp()).abs();
                // Explicit step: (1 − lT)^{1/(lT)} = e⁻¹(1 − lT/2 + …); ZOH: bias lT/2 · |u − u_eq|/|u_eq|.
                let tol = match kind {
                    Discretization::FilteredDifference => 1e-9,
                    _ => l[i] * t_sample,
                };
                std::println!(
                    "{kind:?} l = {}: e(1/l)/e(0) = {ratio:.6}, |Δ| = {err:.2e}",
                    l[i]
                );
                assert!(
                    err < tol,
                    "{kind:?} component {i}: ratio {ratio}, |Δ| {err:e}"
                );
            }
            // Converged after 10/l_min.
            let (_, est, ueq) = log[2500];
            assert!(
                (est - ueq).amax() < 2e-2 * step.amax(),
                "{kind:?}: {est} vs {ueq}"
            );
        }
    }

    /// A slowly varying `u_eq = U sin ωt` (ω ≪ l) comes out of the first-order filter:
    /// `û = U (sin ωt − (ω/l) cos ωt) / (1 + (ω/l)²)` once the transient has decayed.
    #[test]
    fn a_slow_equivalent_control_is_tracked_with_the_filter_lag() {
        let l = Vector2::new(80.0, 120.0);
        let (amp, w) = (Vector2::new(4.0, -2.0), 3.0);
        let t_sample = 2e-4;
        for kind in KINDS {
            let log = run(
                kind,
                l,
                t_sample,
                10_000,
                |t| Vector2::new(0.2 * t.cos(), -0.1),
                |t| amp * (w * t).sin(),
            );
            let mut worst: f64 = 0.0;
            let mut worst_raw: f64 = 0.0;
            for &(t, est, ueq) in log.iter().filter(|(t, ..)| *t > 0.2) {
                for i in 0..2 {
                    let r = w / l[i];
                    let filtered = amp[i] * ((w * t).sin() - r * (w * t).cos()) / (1.0 + r * r);
                    worst = worst.max((est[i] - filtered).abs() / amp[i].abs());
                    worst_raw = worst_raw.max((est[i] - ueq[i]).abs() / amp[i].abs());
                }
            }
            std::println!(
                "{kind:?}: |û − filtered u_eq| ≤ {worst:.2e} U, |û − u_eq| ≤ {worst_raw:.2e} U"
            );
            assert!(worst < 2e-2, "{kind:?}: {worst}");
            // The lag error is about ω/l of the amplitude, and no more.
            assert!(worst_raw < 1.3 * w / l.min() && worst_raw > 0.5 * w / l.max());
        }
    }

    /// The sampled observer agrees with the continuous one integrated by the caller (RK4 on
    /// [`rate`] with the plant, 10 substeps per sample).
    #[test]
    fn the_caller_integrated_continuous_observer_agrees() {
        let (g, gi) = gamma();
        let l = Vector2::new(30.0, 60.0);
        let u = |t: f64| Vector2::new(0.5 * (2.0 * t).sin(), 1.0);
        let u_eq = |t: f64| Vector2::new(2.0 + (t).cos(), -1.0);
        let (mut sigma, h) = (Vector2::new(0.1, 0.1), 1e-4);
        let mut xi = output(&l, &Vector2::zeros(), &(-sigma), &gi);
        let mut t = 0.0;
        for _ in 0..5000 {
            // State (σ, ξ); u, Γ known functions of t.
            let f = |t: f64, s: &Vector2<f64>, x: &Vector2<f64>| {
                (g * (u(t) - u_eq(t)), rate(&l, x, &u(t), s, &gi))
            };
            let (k1s, k1x) = f(t, &sigma, &xi);
            let (k2s, k2x) = f(t + h / 2.0, &(sigma + k1s * h / 2.0), &(xi + k1x * h / 2.0));
            let (k3s, k3x) = f(t + h / 2.0, &(sigma + k2s * h / 2.0), &(xi + k2x * h / 2.0));
            let (k4s, k4x) = f(t + h, &(sigma + k3s * h), &(xi + k3x * h));
            sigma += (k1s + (k2s + k3s) * 2.0 + k4s) * (h / 6.0);
            xi += (k1x + (k2x + k3x) * 2.0 + k4x) * (h / 6.0);
            t += h;
        }
        // d/dt û = −L(û − u_eq): the continuous observer tracks u_eq with lag ≈ u̇_eq / l.
        let est = output(&l, &xi, &sigma, &gi);
        let lag = Vector2::new(t.sin() / l[0], 0.0);
        assert!((est - u_eq(t) - lag).amax() < 2e-3, "{est} vs {}", u_eq(t));
    }

    #[test]
    fn bad_gains_and_inputs_are_errors() {
        assert!(Observer::<2>::new(Vector2::new(1.0, 0.0), Discretization::ZeroOrderHold).is_err());
        assert!(
            Observer::<2>::new(Vector2::new(1.0, f64::NAN), Discretization::ExplicitStep).is_err()
        );
        let mut o =
            Observer::new(Vector2::new(1.0, 2.0), Discretization::FilteredDifference).unwrap();
        let gi = Matrix2::identity();
        // A bad sample time is an invalid step, never a non-finite value.
        assert!(matches!(
            o.update(f64::NAN, &Vector2::zeros(), &gi),
            Err(ControlError::InvalidStep { dt }) if dt.is_nan()
        ));
        for dt in [-1.0, f64::INFINITY, f64::NEG_INFINITY, -5e-324] {
            assert!(matches!(
                o.update(dt, &Vector2::zeros(), &gi),
                Err(ControlError::InvalidStep { dt: d }) if d == dt
            ));
        }
        // ... also with non-finite inputs: the step is checked first.
        assert!(matches!(
            o.update(-1.0, &Vector2::new(f64::NAN, 0.0), &gi),
            Err(ControlError::InvalidStep { .. })
        ));
        // Forward Euler is refused where it is unstable (l dt ≥ 2), accepted below.
        let mut explicit =
            Observer::new(Vector2::new(10.0, 200.0), Discretization::ExplicitStep).unwrap();
        assert_eq!(
            explicit.update(0.01, &Vector2::zeros(), &gi),
            Err(ControlError::InvalidStep { dt: 0.01 })
        );
        assert!(explicit.update(0.009, &Vector2::zeros(), &gi).is_ok());
        assert!(explicit.update(0.009, &Vector2::zeros(), &gi).is_ok());
        assert_eq!(
            o.update(0.0, &Vector2::new(f64::INFINITY, 0.0), &gi),
            Err(ControlError::NonFiniteValue {
                quantity: "sliding variable σ",
                index: Index::Row(0),
                value: f64::INFINITY
            })
        );
        let e = o.apply(&Vector2::new(0.0, f64::NAN)).unwrap_err();
        assert!(
            matches!(e, ControlError::NonFiniteValue { quantity: "observer input u", index: Index::Row(1), value } if value.is_nan()),
            "{e:?}"
        );
        assert_eq!(e.to_string(), "non-finite observer input u at row 1 (NaN)");
        // A repeated call at the same time does not advance the observer.
        let u0 = Vector2::new(1.0, -1.0);
        let mut o = Observer::new(Vector2::new(10.0, 10.0), Discretization::ZeroOrderHold)
            .unwrap()
            .with_initial_estimate(u0);
        assert_eq!(o.update(0.0, &Vector2::zeros(), &gi).unwrap(), u0);
        o.apply(&Vector2::new(3.0, 3.0)).unwrap();
        let a = o.update(0.01, &Vector2::new(0.1, 0.0), &gi).unwrap();
        let b = o.update(0.0, &Vector2::new(0.1, 0.0), &gi).unwrap();
        assert_eq!(a, b);
        assert!(a != u0);
    }
}
