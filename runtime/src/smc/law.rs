//! The control (20) `f = f̂_eq − ρ Ω⁻¹ Ψ(σ)` and its convergence terms (§8 of the notes).
//!
//! In plain terms: cancel the observer's estimate of the disturbance and push the sliding
//! variable to zero at rate `ρ`. [`Convergence::Linear`] is the default choice with an
//! observer (smooth, `σ` shrinks by `1 − Tρ` per sample); the relay variants need no observer
//! and no model but chatter; [`Limits`] clamp the output to actuator limits.
//!
//! With a perfect estimate `f̂_eq = f_eq` the task error dynamics (18) `σ̇ = Ω(f − f_eq)` become
//! the reaching law (19) `σ̇ = −ρΨ(σ)`. The variants ([`Convergence`]):
//!
//! | variant | `f` | behaviour |
//! |---|---|---|
//! | [`Convergence::Relay`] | `−K sign σ` | no observer, no model; reaches if `K > |f_eq|`, chatters |
//! | [`Convergence::UnitVector`] | `−K σ/‖σ‖` | the same with a unit-vector switching term |
//! | [`Convergence::LinearPlusSign`] | `f̂_eq − ρΩ⁻¹σ − ρ₁Ω⁻¹ sign σ` | robust to a bounded estimation error |
//! | [`Convergence::Power`] | `f̂_eq − ρΩ⁻¹‖σ‖^η sign σ`, `0 < η < 1` | finite-time reaching (non-Lipschitz) |
//! | [`Convergence::Linear`] | `f̂_eq − ρΩ⁻¹σ` | asymptotic; sampled: `σ(k+1) = (1 − Tρ)σ(k)` |
//!
//! `sign` is taken per component with `sign 0 = 0`. The output is clamped to the optional
//! per-component actuator [`Limits`] (the `sat(·)` of the paper); the caller then feeds the
//! clamped `f` to the observer, which is what makes saturation harmless to the estimate.

use super::InvalidGain;
use crate::control::{check, ControlError};
use crate::real::Real;
use nalgebra::{RealField, SMatrix, SVector};

/// The convergence term of the law.
///
/// # Example
/// ```
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::smc::{Convergence, SlidingLaw};
/// // With an observer: σ decays at 25 1/s.
/// let linear = SlidingLaw::new(Convergence::<3>::Linear { rho: 25.0 })?;
/// // Without one: a relay of 5 N·m per joint (must exceed the disturbance).
/// let relay = SlidingLaw::new(Convergence::Relay { gain: SVector::<f64, 3>::repeat(5.0) })?;
/// # let _ = (linear, relay);
/// # Ok::<(), iqv_runtime::smc::InvalidGain>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Convergence<const M: usize, S: Real = f64> {
    /// `f = −K sign(σ)`, `K = diag(gain)` (no observer).
    Relay { gain: SVector<S, M> },
    /// `f = −K σ/‖σ‖` (0 at `σ = 0`), `K = diag(gain)` (no observer).
    UnitVector { gain: SVector<S, M> },
    /// `f = f̂_eq − ρΩ⁻¹σ − ρ₁Ω⁻¹ sign σ`.
    LinearPlusSign { rho: S, rho1: S },
    /// `f = f̂_eq − ρΩ⁻¹‖σ‖^η sign σ` with `0 < η < 1`.
    Power { rho: S, eta: S },
    /// `f = f̂_eq − ρΩ⁻¹σ` (the discrete-time law).
    Linear { rho: S },
}

impl<const M: usize, S: Real> Convergence<M, S> {
    fn validate(&self) -> Result<(), InvalidGain> {
        let positive = |x: S| x.is_finite() && x > S::zero();
        match *self {
            Convergence::Relay { gain } | Convergence::UnitVector { gain } => {
                if !gain.iter().all(|g| g.is_finite() && *g >= S::zero()) {
                    return Err(InvalidGain(
                        "switching gains must be finite and non-negative",
                    ));
                }
            }
            Convergence::LinearPlusSign { rho, rho1 } => {
                if !(positive(rho) && rho1.is_finite() && rho1 >= S::zero()) {
                    return Err(InvalidGain("need ρ > 0 and ρ₁ ≥ 0, finite"));
                }
            }
            Convergence::Power { rho, eta } => {
                if !positive(rho) {
                    return Err(InvalidGain("ρ must be finite and positive"));
                }
                if !(eta > S::zero() && eta < S::one()) {
                    return Err(InvalidGain("the exponent η must lie in (0, 1)"));
                }
            }
            Convergence::Linear { rho } => {
                if !positive(rho) {
                    return Err(InvalidGain("ρ must be finite and positive"));
                }
            }
        }
        Ok(())
    }
}

/// Per-component bounds `lower ≤ f ≤ upper` of the actuator (in the task's units).
///
/// # Example
/// ```
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::smc::{Convergence, Limits, SlidingLaw};
/// // Actuators of ±40 N·m on two joints.
/// let limits = Limits::new(SVector::repeat(-40.0), SVector::repeat(40.0))?;
/// let law = SlidingLaw::new(Convergence::<2>::Linear { rho: 25.0 })?.with_limits(limits);
/// # let _ = law;
/// # Ok::<(), iqv_runtime::smc::InvalidGain>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits<const M: usize, S: Real = f64> {
    lower: SVector<S, M>,
    upper: SVector<S, M>,
}

impl<const M: usize, S: Real> Limits<M, S> {
    /// Bounds with `lower ≤ upper` componentwise (infinite bounds allowed, NaN not).
    ///
    /// # Errors
    /// [`InvalidGain`] if a bound is NaN or `lower > upper`.
    pub fn new(lower: SVector<S, M>, upper: SVector<S, M>) -> Result<Self, InvalidGain> {
        if (0..M).all(|i| lower[i] <= upper[i]) {
            Ok(Self { lower, upper })
        } else {
            Err(InvalidGain("limits need lower ≤ upper (and no NaN)"))
        }
    }

    /// `|fᵢ| ≤ maxᵢ`.
    ///
    /// # Errors
    /// [`InvalidGain`] if some `maxᵢ` is negative or NaN.
    pub fn symmetric(max: SVector<S, M>) -> Result<Self, InvalidGain> {
        Self::new(-max, max)
    }

    /// `f` clamped into the bounds.
    #[must_use]
    pub fn clamp(&self, f: &SVector<S, M>) -> SVector<S, M> {
        // `RealField::max`/`min` are `f64::max`/`min` for `f64` (NaN ignored, as before).
        SVector::from_fn(|i, _| RealField::min(RealField::max(f[i], self.lower[i]), self.upper[i]))
    }
}

/// The control (20) with a convergence term and optional actuator limits.
///
/// # Example
/// ```
/// use iqv_runtime::smc::{Convergence, SlidingLaw};
/// // Finite-time reaching with exponent 0.5.
/// let law = SlidingLaw::new(Convergence::<2>::Power { rho: 20.0, eta: 0.5 })?;
/// assert!(SlidingLaw::new(Convergence::<2>::Linear { rho: -1.0 }).is_err());
/// # let _ = law;
/// # Ok::<(), iqv_runtime::smc::InvalidGain>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlidingLaw<const M: usize, S: Real = f64> {
    convergence: Convergence<M, S>,
    limits: Option<Limits<M, S>>,
}

impl<const M: usize, S: Real> SlidingLaw<M, S> {
    /// A law without limits.
    ///
    /// # Errors
    /// [`InvalidGain`] for gains out of range (ρ ≤ 0, η ∉ (0, 1), negative switching gains).
    pub fn new(convergence: Convergence<M, S>) -> Result<Self, InvalidGain> {
        convergence.validate()?;
        Ok(Self {
            convergence,
            limits: None,
        })
    }

    /// With actuator limits (the `sat` of (20)).
    #[must_use]
    pub fn with_limits(mut self, limits: Limits<M, S>) -> Self {
        self.limits = Some(limits);
        self
    }

    /// The convergence term.
    #[must_use]
    pub fn convergence(&self) -> &Convergence<M, S> {
        &self.convergence
    }

    /// The limits, if any.
    #[must_use]
    pub fn limits(&self) -> Option<&Limits<M, S>> {
        self.limits.as_ref()
    }

    /// Whether the law uses `f̂_eq` and `Ω⁻¹` (all but the relay and unit-vector laws).
    #[must_use]
    pub fn uses_observer(&self) -> bool {
        !matches!(
            self.convergence,
            Convergence::Relay { .. } | Convergence::UnitVector { .. }
        )
    }

    /// The ideal reaching rate `ρΨ(σ)` (19), so that `σ̇ = −ρΨ(σ)` when `f̂_eq = f_eq`; for the
    /// relay and unit-vector laws, which have no such form, the switching force itself.
    #[must_use]
    pub fn reaching(&self, sigma: &SVector<S, M>) -> SVector<S, M> {
        let signs = sigma.map(S::sgn);
        match self.convergence {
            Convergence::Relay { gain } => gain.component_mul(&signs),
            Convergence::UnitVector { gain } => {
                let n = sigma.norm();
                if n > S::zero() {
                    gain.component_mul(sigma) / n
                } else {
                    SVector::zeros()
                }
            }
            Convergence::LinearPlusSign { rho, rho1 } => sigma * rho + signs * rho1,
            Convergence::Power { rho, eta } => signs * (rho * sigma.norm().pow(eta)),
            Convergence::Linear { rho } => sigma * rho,
        }
    }

    /// The force `f` for the estimate `f̂_eq`, sliding variable `σ` and task inertia `Ω⁻¹`
    /// (`A_n`, `M_φ` or `M_n`), clamped to the limits.
    ///
    /// # Errors
    /// [`ControlError::NonFiniteValue`] for non-finite inputs or output.
    pub fn force(
        &self,
        f_eq_hat: &SVector<S, M>,
        sigma: &SVector<S, M>,
        inertia: &SMatrix<S, M, M>,
    ) -> Result<SVector<S, M>, ControlError> {
        check::rows("sliding variable σ", sigma)?;
        check::rows("equivalent-force estimate f̂_eq", f_eq_hat)?;
        check::matrix("task inertia", inertia)?;
        let r = self.reaching(sigma);
        let f = if self.uses_observer() {
            f_eq_hat - inertia * r
        } else {
            -r
        };
        check::checked_rows(
            "task force f",
            match &self.limits {
                Some(l) => l.clamp(&f),
                None => f,
            },
        )
    }
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::*;
    use crate::control::Index;
    use crate::smc::observer::{Discretization, Observer};
    use nalgebra::{Matrix2, Vector2};

    /// A coupled task: `Ω`, `Ω⁻¹` and a bounded, slowly varying `f_eq(t)`.
    fn plant() -> (Matrix2<f64>, Matrix2<f64>, impl Fn(f64) -> Vector2<f64>) {
        let omega = Matrix2::new(0.8, 0.3, 0.3, 0.5);
        let inv = omega.try_inverse().unwrap();
        (omega, inv, |t: f64| {
            Vector2::new(3.0 + (2.0 * t).sin(), -2.0 + 0.5 * t.cos())
        })
    }

    /// Simulates `σ̇ = Ω(f − f_eq)` sampled at `T` with the ZOH observer of bandwidth `l` for
    /// `steps`; returns the ‖σ‖ history and the largest |fᵢ| applied.
    fn simulate(
        law: &SlidingLaw<2>,
        t_sample: f64,
        steps: usize,
        l: f64,
        f_eq: impl Fn(f64) -> Vector2<f64>,
    ) -> (std::vec::Vec<f64>, f64) {
        let (omega, inv, _) = plant();
        let mut obs = Observer::new(Vector2::repeat(l), Discretization::ZeroOrderHold).unwrap();
        let mut sigma = Vector2::new(1.0, -0.6);
        let (mut norms, mut fmax) = (std::vec::Vec::new(), 0.0f64);
        for k in 0..steps {
            let t = k as f64 * t_sample;
            let est = obs
                .update(if k == 0 { 0.0 } else { t_sample }, &sigma, &inv)
                .unwrap();
            let f = law.force(&est, &sigma, &inv).unwrap();
            obs.apply(&f).unwrap();
            fmax = fmax.max(f.amax());
            norms.push(sigma.norm());
            // Exact for f held and f_eq at the midpoint (f_eq is slow).
            sigma += omega * (f - f_eq(t + 0.5 * t_sample)) * t_sample;
        }
        (norms, fmax)
    }

    /// [`simulate`] with `l = 400` and the time-varying `f_eq` of [`plant`].
    fn run(law: &SlidingLaw<2>, t_sample: f64, steps: usize) -> (std::vec::Vec<f64>, f64) {
        simulate(law, t_sample, steps, 400.0, plant().2)
    }

    /// σ enters the band `‖σ‖ < band` by `t_reach` and stays there to the end.
    fn reaches(norms: &[f64], t_sample: f64, band: f64, t_reach: f64) -> Option<f64> {
        let last_out = norms.iter().rposition(|n| *n >= band)?;
        let t = (last_out + 1) as f64 * t_sample;
        assert!(last_out + 1 < norms.len(), "σ ends outside the band {band}");
        assert!(
            t <= t_reach,
            "σ stays in ‖σ‖ < {band} only from t = {t} > {t_reach}"
        );
        Some(t)
    }

    #[test]
    fn every_variant_reaches_a_band_and_stays() {
        let t_sample = 1e-3;
        let cases: [(&str, Convergence<2>, f64, f64); 5] = [
            // Switching without observer: K > |f_eq| componentwise; chattering ~ T Ω K.
            (
                "relay",
                Convergence::Relay {
                    gain: Vector2::new(8.0, 6.0),
                },
                3e-2,
                0.6,
            ),
            (
                "unit vector",
                Convergence::UnitVector {
                    gain: Vector2::new(12.0, 12.0),
                },
                3e-2,
                0.6,
            ),
            (
                "linear + sign",
                Convergence::LinearPlusSign {
                    rho: 20.0,
                    rho1: 0.5,
                },
                2e-3,
                0.6,
            ),
            (
                "power",
                Convergence::Power {
                    rho: 20.0,
                    eta: 0.5,
                },
                2e-3,
                0.6,
            ),
            ("linear", Convergence::Linear { rho: 20.0 }, 1e-3, 0.6),
        ];
        for (name, conv, band, t_reach) in cases {
            let law = SlidingLaw::new(conv).unwrap();
            let (norms, _) = run(&law, t_sample, 1500);
            let t = reaches(&norms, t_sample, band, t_reach);
            let tail = norms[1000..].iter().fold(0.0f64, |a, b| a.max(*b));
            std::println!(
                "{name}: in ‖σ‖ < {band} from t = {t:?}, max ‖σ‖ over [1, 1.5] s = {tail:.2e}"
            );
        }
    }

    #[test]
    fn the_power_law_reaches_in_finite_time_and_the_linear_law_exponentially() {
        // From ‖σ₀‖ ≈ 1.17 with ρ = 10: the scalar finite-time bound of σ̇ = −ρ|σ|^η sign σ is
        // |σ₀|^{1−η} / (ρ(1 − η)) ≈ 0.22 s; the linear law needs ln(‖σ₀‖/b)/ρ ≈ 0.71 s for b = 1e-3.
        let t_sample = 1e-3;
        let power = SlidingLaw::new(Convergence::Power {
            rho: 10.0,
            eta: 0.5,
        })
        .unwrap();
        let linear = SlidingLaw::new(Convergence::Linear { rho: 10.0 }).unwrap();
        let f_eq = |_| Vector2::new(3.0, -2.0);
        let (np, _) = simulate(&power, t_sample, 1200, 400.0, f_eq);
        let (nl, _) = simulate(&linear, t_sample, 1200, 400.0, f_eq);
        let tp = reaches(&np, t_sample, 1e-3, 0.25).unwrap();
        let tl = reaches(&nl, t_sample, 1e-3, 0.9).unwrap();
        std::println!("reaching ‖σ‖ < 1e-3: power {tp:.3} s, linear {tl:.3} s");
        assert!(tl > 0.6, "{tl}");
    }

    #[test]
    fn the_discrete_law_contracts_by_one_minus_t_rho() {
        let (omega, inv, f_eq) = plant();
        let (t_sample, rho) = (2e-3, 25.0);
        let law = SlidingLaw::new(Convergence::Linear { rho }).unwrap();
        // With f̂_eq = f_eq held over the sample: σ(k+1) = (1 − Tρ)σ(k) exactly.
        let mut sigma = Vector2::new(0.5, 0.25);
        for k in 0..50 {
            let fe = f_eq(k as f64 * t_sample);
            let f = law.force(&fe, &sigma, &inv).unwrap();
            let next = sigma + omega * (f - fe) * t_sample;
            assert!((next - sigma * (1.0 - t_sample * rho)).amax() < 1e-14);
            sigma = next;
        }
        // With the observer in the loop (lT = 0.04, constant f_eq) the slow pole of the sampled
        // loop is 1 − Tρ to a few per cent of Tρ (the observer's one-sample delay).
        let t_sample = 1e-4;
        let (norms, _) = simulate(&law, t_sample, 3000, 400.0, |_| Vector2::new(3.0, -2.0));
        let ratio = norms[2000] / norms[1999];
        let rate = (1.0 - ratio) / (t_sample * rho);
        std::println!(
            "observer in the loop: σ(k+1)/σ(k) = {ratio:.6}, 1 − Tρ = {:.6}, rate/ρ = {rate:.4}",
            1.0 - t_sample * rho
        );
        assert!((rate - 1.0).abs() < 0.05, "{ratio}");
    }

    #[test]
    fn limits_clamp_the_force_and_reaching_survives_when_they_exceed_f_eq() {
        let t_sample = 1e-3;
        let limits = Limits::symmetric(Vector2::new(10.0, 8.0)).unwrap();
        let law = SlidingLaw::new(Convergence::Linear { rho: 40.0 })
            .unwrap()
            .with_limits(limits);
        let (norms, fmax) = run(&law, t_sample, 1500);
        assert!(fmax <= 10.0, "{fmax}");
        assert!(fmax > 9.99, "the limit was active at the start ({fmax})");
        reaches(&norms, t_sample, 1e-3, 1.0);
        let f = law
            .force(
                &Vector2::new(100.0, -100.0),
                &Vector2::zeros(),
                &Matrix2::identity(),
            )
            .unwrap();
        assert_eq!(f, Vector2::new(10.0, -8.0));
    }

    #[test]
    fn invalid_gains_and_inputs_are_rejected() {
        for eta in [0.0, 1.0, -0.5, 1.5, f64::NAN] {
            assert!(
                SlidingLaw::<2>::new(Convergence::Power { rho: 1.0, eta }).is_err(),
                "{eta}"
            );
        }
        assert!(SlidingLaw::<2>::new(Convergence::Power { rho: 1.0, eta: 0.7 }).is_ok());
        assert!(SlidingLaw::<2>::new(Convergence::Linear { rho: 0.0 }).is_err());
        assert!(SlidingLaw::<2>::new(Convergence::LinearPlusSign {
            rho: 1.0,
            rho1: -1.0
        })
        .is_err());
        assert!(SlidingLaw::<2>::new(Convergence::Relay {
            gain: Vector2::new(1.0, -1.0)
        })
        .is_err());
        assert!(Limits::new(Vector2::new(1.0, 0.0), Vector2::new(0.0, 1.0)).is_err());
        assert!(Limits::symmetric(Vector2::new(f64::NAN, 1.0)).is_err());
        let law = SlidingLaw::new(Convergence::Linear { rho: 1.0 }).unwrap();
        let r = law.force(
            &Vector2::zeros(),
            &Vector2::new(f64::NAN, 0.0),
            &Matrix2::identity(),
        );
        assert!(
            matches!(r, Err(ControlError::NonFiniteValue { quantity: "sliding variable σ", index: Index::Row(0), value }) if value.is_nan()),
            "{r:?}"
        );
        // No NaN from the unit vector or the power law at σ = 0.
        for conv in [
            Convergence::UnitVector {
                gain: Vector2::repeat(1.0),
            },
            Convergence::Power { rho: 1.0, eta: 0.5 },
        ] {
            let f = SlidingLaw::new(conv).unwrap().force(
                &Vector2::zeros(),
                &Vector2::zeros(),
                &Matrix2::identity(),
            );
            assert_eq!(f, Ok(Vector2::zeros()));
        }
    }
}
