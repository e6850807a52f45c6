//! Haptic motion recording and reproduction (36)–(37) (notes §8, structure 8).
//!
//! In plain terms: record a teleoperated run (the slave's motion and the contact force it
//! met), then replay it on the slave alone, reproducing both the motion and the force. The
//! gains: `c_bx` (motion error decay), `k` and `h` (how much force error counts against motion
//! error), the observer's `l` and the law's `ρ`.
//!
//! A bilateral run is recorded as samples of the slave's motion manifold and contact force,
//! ```text
//! σ_bx^rec = c_bx x^rec + ẋ^rec,     f_e^rec
//! ```
//! and replayed on the slave alone (no operator) with the manifold
//! ```text
//! σ = (σ_bx^rep − σ_bx^rec) + k (h f_e^rep − h f_e^rec),     σ̇ = K^rep (f − f_eq)            (36)
//! ```
//! where `K^rep` is the nominal 1-DOF inverse inertia of the replay: with
//! `f_e = D_e(ẋ − ẋ_e) + K_e(x − x_e)` the acceleration enters `σ̇` as `(1 + k h D_e) ẍ`, so
//! `K^rep = (1 + k h D̂_e)/â` in contact and `1/â` in free motion ([`nominal_gain`]); the
//! observer (6) absorbs the difference. The control is `f = f̂_eq − ρ (K^rep)⁻¹ Ψ(σ)`, `τ = f`.
//!
//! In sliding (37), with `e_x = x^rep − x^rec` and `e_xe = x_e^rep − x_e^rec`,
//! ```text
//! (1 + k h D_e) ė_x + (c_bx + k h K_e) e_x = k h D_e ė_xe + k h K_e e_xe
//! ```
//! The print drops `k` on the left-hand side, which is only consistent for `k = 1`; the general-`k`
//! form is the one implemented (see [`sliding_pole`]). In the same environment (`e_xe = 0`)
//! both the motion and the force of the recording are reproduced, with the error decaying at
//! `(c_bx + k h K_e)/(1 + k h D_e)`; in free motion at `c_bx`.
//!
//! Storage: the runtime never allocates. A [`Recorder`] fills a caller-provided
//! `&mut [Sample]`, and a [`Recording`] borrows a `&[Sample]` (linearly interpolated in time,
//! held beyond its ends).
//!
//! Scalar: the recorded values, the task and its gains are generic over `S: Real = f64`;
//! times stay `f64` (a recording of minutes keeps its millisecond resolution).
//! [`Sample::record`] is the `f64` constructor (its callers pass literals);
//! [`Sample::from_state`] records in any scalar (and [`Recorder::new`], [`Recorder::over`]).

use super::configuration::TaskStep;
use super::law::SlidingLaw;
use super::observer::Observer;
use super::InvalidGain;
use crate::control::{check, ControlError};
use crate::real::Real;
use core::fmt;
use nalgebra::{Matrix1, Vector1};

/// One recorded sample: time, `σ_bx^rec = c_bx x + ẋ` and `f_e^rec`.
///
/// # Example
/// ```
/// use iqv_runtime::smc::Sample;
/// let s = Sample::record(0.1, 20.0, 0.01, 0.05, 3.0);
/// assert!((s.sigma_x - 0.25).abs() < 1e-15); // c_bx x + ẋ
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample<S: Real = f64> {
    /// Time (s).
    pub t: f64,
    /// `σ_bx^rec = c_bx x^rec + ẋ^rec` (m/s).
    pub sigma_x: S,
    /// `f_e^rec` (N).
    pub f_e: S,
}

impl Sample {
    /// The sample of the state `(x, ẋ)` and force `f_e` at `t` for the slope `c_bx`, in
    /// `f64` (pinned, so that a caller's float literals need no annotation;
    /// [`Sample::from_state`] for any scalar).
    #[must_use]
    pub fn record(t: f64, c_bx: f64, x: f64, xd: f64, f_e: f64) -> Self {
        Self::from_state(t, c_bx, x, xd, f_e)
    }
}

impl<S: Real> Sample<S> {
    /// [`Sample::record`] in the scalar `S`.
    #[must_use]
    pub fn from_state(t: f64, c_bx: S, x: S, xd: S, f_e: S) -> Self {
        Self {
            t,
            sigma_x: c_bx * x + xd,
            f_e,
        }
    }
}

/// Why a sample or a recording was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RecordError {
    /// The recorder's buffer is full.
    Full,
    /// A sample has a NaN or infinite value.
    NonFinite,
    /// Sample times must increase strictly.
    NotIncreasing,
    /// A recording needs at least one sample.
    Empty,
    /// The slope `c_bx` is out of range.
    Gain(InvalidGain),
}

impl fmt::Display for RecordError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RecordError::Full => write!(f, "the recording buffer is full"),
            RecordError::NonFinite => write!(f, "a recorded value is NaN or infinite"),
            RecordError::NotIncreasing => write!(f, "sample times must increase strictly"),
            RecordError::Empty => write!(f, "a recording needs at least one sample"),
            RecordError::Gain(g) => g.fmt(f),
        }
    }
}

impl core::error::Error for RecordError {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            RecordError::Gain(g) => Some(g),
            _ => None,
        }
    }
}

fn check_slope<S: Real>(c_bx: S) -> Result<(), RecordError> {
    if c_bx.is_finite() && c_bx > S::zero() {
        Ok(())
    } else {
        Err(RecordError::Gain(InvalidGain(
            "c_bx must be finite and positive",
        )))
    }
}

fn check_sample<S: Real>(s: &Sample<S>, prev: Option<&Sample<S>>) -> Result<(), RecordError> {
    if !(s.t.is_finite() && s.sigma_x.is_finite() && s.f_e.is_finite()) {
        return Err(RecordError::NonFinite);
    }
    match prev {
        Some(p) if s.t <= p.t => Err(RecordError::NotIncreasing),
        _ => Ok(()),
    }
}

/// Records samples into a caller-provided buffer.
///
/// # Example
/// ```
/// use iqv_runtime::smc::{Recorder, Sample};
/// let mut buf = [Sample::default(); 100]; // no allocation: the caller owns the storage
/// let mut rec = Recorder::new(&mut buf, 20.0)?;
/// rec.push(0.0, 0.0, 0.0, 0.0)?;
/// rec.push(0.01, 0.001, 0.1, 0.5)?;
/// assert_eq!(rec.len(), 2);
/// let recording = rec.recording()?;
/// # let _ = recording;
/// # Ok::<(), iqv_runtime::smc::RecordError>(())
/// ```
#[derive(Debug)]
pub struct Recorder<'a, S: Real = f64> {
    buf: &'a mut [Sample<S>],
    len: usize,
    c_bx: S,
}

impl<'a> Recorder<'a> {
    /// An empty recorder over `buf` for the slope `c_bx`, in `f64` (pinned, so that a
    /// caller's float literals need no annotation; [`Recorder::over`] for any scalar).
    ///
    /// # Errors
    /// [`RecordError::Gain`] if `c_bx` is not finite and positive.
    pub fn new(buf: &'a mut [Sample], c_bx: f64) -> Result<Self, RecordError> {
        Recorder::over(buf, c_bx)
    }
}

impl<'a, S: Real> Recorder<'a, S> {
    /// [`Recorder::new`] in the scalar `S`.
    ///
    /// # Errors
    /// [`RecordError::Gain`] if `c_bx` is not finite and positive.
    pub fn over(buf: &'a mut [Sample<S>], c_bx: S) -> Result<Self, RecordError> {
        check_slope(c_bx)?;
        Ok(Self { buf, len: 0, c_bx })
    }

    /// Appends the sample of `(x, ẋ, f_e)` at `t`.
    ///
    /// # Errors
    /// [`RecordError::Full`], [`RecordError::NonFinite`] or [`RecordError::NotIncreasing`]; the
    /// recording is unchanged.
    pub fn push(&mut self, t: f64, x: S, xd: S, f_e: S) -> Result<(), RecordError> {
        let s = Sample::from_state(t, self.c_bx, x, xd, f_e);
        check_sample(&s, self.samples().last())?;
        let slot = self.buf.get_mut(self.len).ok_or(RecordError::Full)?;
        *slot = s;
        self.len += 1;
        Ok(())
    }

    /// The samples recorded so far.
    #[must_use]
    pub fn samples(&self) -> &[Sample<S>] {
        &self.buf[..self.len]
    }

    /// The number of samples recorded.
    #[must_use]
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether nothing has been recorded.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The buffer size.
    #[must_use]
    pub fn capacity(&self) -> usize {
        self.buf.len()
    }

    /// The recording so far.
    ///
    /// # Errors
    /// [`RecordError::Empty`] if nothing was recorded.
    pub fn recording(&self) -> Result<Recording<'_, S>, RecordError> {
        Recording::new(self.samples(), self.c_bx)
    }
}

/// A validated recording borrowed from the caller: samples with strictly increasing times.
///
/// # Example
/// ```
/// use iqv_runtime::smc::{Recording, Sample};
/// let samples = [Sample::record(0.0, 20.0, 0.0, 0.0, 0.0), Sample::record(1.0, 20.0, 0.02, 0.0, 4.0)];
/// let recording = Recording::new(&samples, 20.0)?;
/// # let _ = recording;
/// # Ok::<(), iqv_runtime::smc::RecordError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Recording<'a, S: Real = f64> {
    samples: &'a [Sample<S>],
    c_bx: S,
}

impl<'a, S: Real> Recording<'a, S> {
    /// Checks and wraps `samples` recorded with the slope `c_bx`.
    ///
    /// # Errors
    /// [`RecordError::Empty`], [`RecordError::NonFinite`], [`RecordError::NotIncreasing`] or
    /// [`RecordError::Gain`].
    pub fn new(samples: &'a [Sample<S>], c_bx: S) -> Result<Self, RecordError> {
        check_slope(c_bx)?;
        if samples.is_empty() {
            return Err(RecordError::Empty);
        }
        let mut prev = None;
        for s in samples {
            check_sample(s, prev)?;
            prev = Some(s);
        }
        Ok(Self { samples, c_bx })
    }

    /// The samples.
    #[must_use]
    pub fn samples(&self) -> &'a [Sample<S>] {
        self.samples
    }

    /// The slope `c_bx` of `σ_bx^rec`.
    #[must_use]
    pub fn c_bx(&self) -> S {
        self.c_bx
    }

    /// The time span `[t_first, t_last]`.
    #[must_use]
    pub fn span(&self) -> (f64, f64) {
        (self.samples[0].t, self.samples[self.samples.len() - 1].t)
    }

    /// `(σ_bx^rec(t), f_e^rec(t))`, linear between samples and held beyond the ends
    /// (a non-finite `t` gives the first sample).
    #[must_use]
    pub fn at(&self, t: f64) -> (S, S) {
        let s = self.samples;
        // Index of the first sample later than t.
        let i = s.partition_point(|x| x.t <= t);
        if i == 0 {
            return (s[0].sigma_x, s[0].f_e);
        }
        if i == s.len() {
            let last = &s[s.len() - 1];
            return (last.sigma_x, last.f_e);
        }
        let (a, b) = (&s[i - 1], &s[i]);
        // The weight in f64 (times are f64), rounded once.
        let w = S::of((t - a.t) / (b.t - a.t));
        (
            a.sigma_x + w * (b.sigma_x - a.sigma_x),
            a.f_e + w * (b.f_e - a.f_e),
        )
    }
}

/// `K^rep = (1 + k h D̂_e)/â`: how the replay manifold (36) responds to the replay force for a
/// nominal inertia `â` and contact damping `D̂_e` (0 in free motion).
#[must_use]
pub fn nominal_gain<S: Real>(a_n: S, k: S, h: S, d_e: S) -> S {
    (S::one() + k * h * d_e) / a_n
}

/// The pole `(c_bx + k h K_e)/(1 + k h D_e)` (1/s) of the sliding dynamics (37): the rate at
/// which the replay error decays in an unchanged environment.
#[must_use]
pub fn sliding_pole<S: Real>(c_bx: S, k: S, h: S, d_e: S, k_e: S) -> S {
    (c_bx + k * h * k_e) / (S::one() + k * h * d_e)
}

/// The replay task (36): manifold weights `k`, `h`, nominal `K^rep`, law and observer.
///
/// # Example
/// ```
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::smc::reproduction::nominal_gain;
/// use iqv_runtime::smc::{Convergence, Discretization, Observer, ReplayTask, SlidingLaw};
/// // Slave of 0.8 kg in contact with a wall of nominal damping 20 N·s/m; k = 1, h = 0.01.
/// let k_rep = nominal_gain(0.8, 1.0, 0.01, 20.0);
/// let task = ReplayTask::new(
///     1.0,
///     0.01,
///     k_rep,
///     SlidingLaw::new(Convergence::Linear { rho: 25.0 })?,
///     Observer::new(SVector::repeat(200.0), Discretization::ZeroOrderHold)?,
/// )?;
/// # let _ = task;
/// # Ok::<(), iqv_runtime::smc::InvalidGain>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReplayTask<S: Real = f64> {
    k: S,
    h: S,
    k_rep: S,
    /// The control law (20) on the replay force.
    pub law: SlidingLaw<1, S>,
    /// The observer (6) on `Γ = K^rep`.
    pub observer: Observer<1, S>,
    last: TaskStep<1, 1, S>,
    reference: (S, S),
}

impl<S: Real> ReplayTask<S> {
    /// A task with the force weights `k ≥ 0`, `h ≥ 0` (`k h` in m/(N s)) and the nominal inverse
    /// inertia `K^rep > 0` (1/kg, see [`nominal_gain`]).
    ///
    /// # Errors
    /// [`InvalidGain`] for a negative or non-finite `k`, `h`, or a `K^rep` that is not finite
    /// and positive.
    pub fn new(
        k: S,
        h: S,
        k_rep: S,
        law: SlidingLaw<1, S>,
        observer: Observer<1, S>,
    ) -> Result<Self, InvalidGain> {
        let zero = S::zero();
        if !(k.is_finite() && k >= zero && h.is_finite() && h >= zero) {
            return Err(InvalidGain("k and h must be finite and non-negative"));
        }
        if !(k_rep.is_finite() && k_rep > zero) {
            return Err(InvalidGain("K^rep must be finite and positive"));
        }
        Ok(Self {
            k,
            h,
            k_rep,
            law,
            observer,
            last: TaskStep::default(),
            reference: (zero, zero),
        })
    }

    /// The force weight `k h` of the manifold.
    #[must_use]
    pub fn force_weight(&self) -> S {
        self.k * self.h
    }

    /// `K^rep`.
    #[must_use]
    pub fn gain(&self) -> S {
        self.k_rep
    }

    /// The quantities of the last step.
    #[must_use]
    pub fn last(&self) -> &TaskStep<1, 1, S> {
        &self.last
    }

    /// `(σ_bx^rec, f_e^rec)` used in the last step.
    #[must_use]
    pub fn reference(&self) -> (S, S) {
        self.reference
    }

    /// The manifold (36) at `t` for the replay state `(x, ẋ)` and measured force `f_e`.
    ///
    /// # Errors
    /// [`ControlError::NonFiniteValue`] for non-finite inputs.
    pub fn sigma(
        &self,
        recording: &Recording<'_, S>,
        t: f64,
        x: S,
        xd: S,
        f_e: S,
    ) -> Result<S, ControlError> {
        check::scalar("replay time t", t)?;
        check::scalar("replay position x", x)?;
        check::scalar("replay velocity ẋ", xd)?;
        check::scalar("measured force f_e", f_e)?;
        let (sigma_rec, f_rec) = recording.at(t);
        let sigma =
            (recording.c_bx() * x + xd - sigma_rec) + self.k * (self.h * f_e - self.h * f_rec);
        check::scalar("replay sliding variable σ", sigma)?;
        Ok(sigma)
    }

    /// One sample at time `t`, `dt` after the previous one (0 for the first): the replay
    /// force `τ` for the state `(x, ẋ)` and measured `f_e`.
    ///
    /// # Errors
    /// [`ControlError::NonFiniteValue`] for non-finite inputs or output.
    pub fn step(
        &mut self,
        dt: f64,
        t: f64,
        recording: &Recording<'_, S>,
        x: S,
        xd: S,
        f_e: S,
    ) -> Result<S, ControlError> {
        let sigma = Vector1::new(self.sigma(recording, t, x, xd, f_e)?);
        let inertia = Matrix1::new(S::one() / self.k_rep);
        let estimate = self.observer.update(dt, &sigma, &inertia)?;
        let force = self.law.force(&estimate, &sigma, &inertia)?;
        self.observer.apply(&force)?;
        self.reference = recording.at(t);
        self.last = TaskStep {
            sigma,
            estimate,
            force,
            torque: force,
        };
        Ok(force[0])
    }

    /// Logs `sigma1`, `ueq1`, `f1`, and the reference `sigma_rec`, `fe_rec` of the last step.
    pub fn diagnostics(&self, sink: &mut dyn FnMut(&str, f64)) {
        self.last.diagnostics(sink);
        sink("sigma_rec", self.reference.0.wide());
        sink("fe_rec", self.reference.1.wide());
    }
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::*;
    use crate::smc::law::Convergence;
    use crate::smc::observer::Discretization;

    fn replay(k_rep: f64) -> ReplayTask {
        ReplayTask::new(
            1.0,
            0.01,
            k_rep,
            SlidingLaw::new(Convergence::Linear { rho: 50.0 }).unwrap(),
            Observer::new(Vector1::new(400.0), Discretization::ZeroOrderHold).unwrap(),
        )
        .unwrap()
    }

    #[test]
    fn the_recorder_fills_its_buffer_and_the_recording_interpolates() {
        let mut buf = [Sample::default(); 4];
        let mut r = Recorder::new(&mut buf, 10.0).unwrap();
        assert!(r.recording().is_err());
        r.push(0.0, 0.1, 0.5, 0.0).unwrap();
        r.push(0.1, 0.2, 1.0, 2.0).unwrap();
        assert_eq!(r.push(0.1, 0.2, 1.0, 2.0), Err(RecordError::NotIncreasing));
        assert_eq!(r.push(0.2, f64::NAN, 1.0, 2.0), Err(RecordError::NonFinite));
        r.push(0.2, 0.3, 0.0, 4.0).unwrap();
        r.push(0.3, 0.3, 0.0, 4.0).unwrap();
        assert_eq!(r.push(0.4, 0.3, 0.0, 4.0), Err(RecordError::Full));
        assert_eq!((r.len(), r.capacity()), (4, 4));
        let rec = r.recording().unwrap();
        assert_eq!(rec.span(), (0.0, 0.3));
        // σ = 10 x + ẋ: 1.5, 3.0, 3.0, 3.0.
        let (s, f) = rec.at(0.05);
        assert!(
            (s - 2.25).abs() < 1e-12 && (f - 1.0).abs() < 1e-12,
            "{s} {f}"
        );
        assert_eq!(rec.at(-1.0), (1.5, 0.0));
        assert_eq!(rec.at(9.0), (3.0, 4.0));
        assert_eq!(rec.at(0.1), (3.0, 2.0));
        let bad = [
            Sample::record(0.0, 1.0, 0.0, 0.0, 0.0),
            Sample::record(0.0, 1.0, 0.0, 0.0, 0.0),
        ];
        assert_eq!(Recording::new(&bad, 1.0), Err(RecordError::NotIncreasing));
        assert_eq!(Recording::new(&[], 1.0), Err(RecordError::Empty));
        assert!(matches!(
            Recording::new(&bad[..1], 0.0),
            Err(RecordError::Gain(_))
        ));
        assert!(Recorder::new(&mut [], f64::NAN).is_err());
    }

    /// Free-motion replay of a recorded sine on a mass with unknown inertia and friction: the
    /// recorded motion is reproduced (`k h f_e` is zero on both sides).
    #[test]
    fn a_free_motion_recording_is_replayed() {
        let (c_bx, dt) = (20.0, 5e-4);
        let n = 3000;
        let xr = |t: f64| 0.05 * (3.0 * t).sin();
        let vr = |t: f64| 0.15 * (3.0 * t).cos();
        let samples: std::vec::Vec<Sample> = (0..n)
            .map(|i| {
                let t = i as f64 * dt;
                Sample::record(t, c_bx, xr(t), vr(t), 0.0)
            })
            .collect();
        let rec = Recording::new(&samples, c_bx).unwrap();
        let mut task = replay(nominal_gain(1.0, 1.0, 0.01, 0.0));
        let (a, b) = (1.4, 3.0);
        let (mut x, mut v) = (0.02, 0.0);
        let mut worst: f64 = 0.0;
        for i in 0..n {
            let t = i as f64 * dt;
            let tau = task
                .step(if i == 0 { 0.0 } else { dt }, t, &rec, x, v, 0.0)
                .unwrap();
            if t > 0.5 {
                worst = worst.max((x - xr(t)).abs());
            }
            for _ in 0..5 {
                let acc = (tau - b * v) / a;
                v += acc * dt / 5.0;
                x += v * dt / 5.0;
            }
        }
        std::println!("free replay: max |x − x_rec| over t > 0.5 s = {worst:.2e} m");
        assert!(worst < 5e-4, "{worst}");
        let mut names = std::vec::Vec::new();
        task.diagnostics(&mut |n, _| names.push(std::string::String::from(n)));
        assert_eq!(names, ["sigma1", "ueq1", "f1", "sigma_rec", "fe_rec"]);
    }

    #[test]
    fn invalid_gains_and_non_finite_inputs() {
        let law = SlidingLaw::new(Convergence::Linear { rho: 1.0 }).unwrap();
        let obs = Observer::new(Vector1::new(10.0), Discretization::ZeroOrderHold).unwrap();
        assert!(ReplayTask::new(-1.0, 1.0, 1.0, law, obs).is_err());
        assert!(ReplayTask::new(1.0, f64::NAN, 1.0, law, obs).is_err());
        assert!(ReplayTask::new(1.0, 1.0, 0.0, law, obs).is_err());
        assert!(ReplayTask::new(0.0, 0.0, 1.0, law, obs).is_ok());
        let s = [Sample::record(0.0, 1.0, 0.0, 0.0, 0.0)];
        let rec = Recording::new(&s, 1.0).unwrap();
        let mut t = replay(1.0);
        assert!(matches!(
            t.step(0.0, 0.0, &rec, f64::NAN, 0.0, 0.0),
            Err(ControlError::NonFiniteValue {
                quantity: "replay position x",
                index: crate::control::Index::Scalar,
                ..
            })
        ));
        assert_eq!(
            t.step(0.0, f64::INFINITY, &rec, 0.0, 0.0, 0.0),
            Err(ControlError::NonFiniteValue {
                quantity: "replay time t",
                index: crate::control::Index::Scalar,
                value: f64::INFINITY
            })
        );
        assert!(t.step(0.0, 0.0, &rec, 0.0, 0.0, 1.0).is_ok());
    }
}
