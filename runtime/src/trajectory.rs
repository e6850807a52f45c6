//! Joint-space reference trajectories `t ↦ (q_d, q̇_d, q̈_d)`.
//!
//! Everything here is `no_std` and allocation-free: sizes are const generics and constructors
//! solve whatever they need (the spline's tridiagonal system) in fixed-size arrays on the stack.
//!
//! Behaviour outside the defined time interval is part of each type's contract:
//!
//! | type | before the start | after the end |
//! |---|---|---|
//! | [`Quintic`] | holds `start` (q̇ = q̈ = 0) | holds `goal` (q̇ = q̈ = 0) |
//! | [`Polynomial`] | [`Outside::Hold`] (default): holds `q(t0)`, q̇ = q̈ = 0; [`Outside::Extrapolate`]: evaluates the polynomial | same at `t1` |
//! | [`CubicSpline`] | holds the first knot (q̇ = q̈ = 0) | holds the last knot (q̇ = q̈ = 0) |
//! | [`SetPoint`] | constant | constant |
//!
//! The quintic and the zero-end-velocity spline are therefore C¹ for all `t` (the quintic is C²);
//! a held polynomial is C¹ at its ends only if its end velocities are zero.

use crate::real::Real;
use core::fmt;
use nalgebra::SVector;

/// A desired joint-space state: position, velocity and acceleration.
///
/// # Example
/// ```
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::trajectory::Reference;
/// let r = Reference::hold(SVector::from([0.3, -0.1]));
/// assert_eq!(r.qd, SVector::<f64, 2>::zeros());
/// ```
///
/// Trajectories are sampled in `f64` (so `t` keeps its resolution over long runs); a controller
/// in another scalar rounds the sample once with [`Reference::cast`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference<const N: usize, S: Real = f64> {
    /// Desired position `q_d`.
    pub q: SVector<S, N>,
    /// Desired velocity `q̇_d`.
    pub qd: SVector<S, N>,
    /// Desired acceleration `q̈_d`.
    pub qdd: SVector<S, N>,
}

impl<const N: usize, S: Real> Reference<N, S> {
    /// Standing still at `q` (zero velocity and acceleration).
    #[must_use]
    pub fn hold(q: SVector<S, N>) -> Self {
        Self {
            q,
            qd: SVector::zeros(),
            qdd: SVector::zeros(),
        }
    }

    /// The same reference in scalar `T`: each entry rounded once (exact when widening, the
    /// identity for the same scalar).
    ///
    /// # Example
    /// ```
    /// use iqv_runtime::nalgebra::SVector;
    /// use iqv_runtime::trajectory::Reference;
    /// let r = Reference::hold(SVector::from([0.1, -0.1]));
    /// let single = r.cast::<f32>();
    /// assert_eq!(single.q, SVector::from([0.1f32, -0.1]));
    /// assert_eq!(single.cast::<f64>().q, SVector::from([f64::from(0.1f32), f64::from(-0.1f32)]));
    /// ```
    #[must_use]
    pub fn cast<T: Real>(&self) -> Reference<N, T> {
        let c = |v: &SVector<S, N>| v.map(|x| T::of(x.wide()));
        Reference {
            q: c(&self.q),
            qd: c(&self.qd),
            qdd: c(&self.qdd),
        }
    }
}

/// A joint-space reference that can be sampled at any time `t` (including outside its nominal
/// interval: see the module documentation for each type's convention).
pub trait Trajectory<const N: usize> {
    /// Desired position, velocity and acceleration at time `t`.
    fn sample(&self, t: f64) -> Reference<N>;
}

impl<const N: usize, T: Trajectory<N> + ?Sized> Trajectory<N> for &T {
    fn sample(&self, t: f64) -> Reference<N> {
        (**self).sample(t)
    }
}

/// Why a trajectory could not be constructed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrajectoryError {
    /// A time, position, velocity or coefficient was NaN or infinite.
    NonFinite,
    /// The duration is zero or negative (or the end time is not after the start time).
    NonPositiveDuration,
    /// A spline needs at least two knots.
    TooFewKnots,
    /// Knot times must be strictly increasing; `times[index] <= times[index - 1]`.
    KnotsNotIncreasing {
        /// Index of the first offending knot.
        index: usize,
    },
    /// A duration or knot interval too short for the motion (or a time span too long for
    /// `f64`): a sample's position, velocity or acceleration, or the end time, would overflow
    /// to infinity or NaN.
    Overflow,
}

impl fmt::Display for TrajectoryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TrajectoryError::NonFinite => write!(f, "a trajectory input is NaN or infinite"),
            TrajectoryError::NonPositiveDuration => {
                write!(f, "the trajectory duration must be positive")
            }
            TrajectoryError::TooFewKnots => write!(f, "a spline needs at least two knots"),
            TrajectoryError::KnotsNotIncreasing { index } => write!(
                f,
                "knot times must be strictly increasing, but knot {index} is not after knot {}",
                index - 1
            ),
            TrajectoryError::Overflow => write!(
                f,
                "the trajectory's time span is too short (or too long) for its motion: its \
                 velocity or acceleration would overflow"
            ),
        }
    }
}

impl core::error::Error for TrajectoryError {}

fn all_finite<const N: usize>(v: &SVector<f64, N>) -> bool {
    v.iter().all(|x| x.is_finite())
}

// ---------------------------------------------------------------------------------------------
// Quintic
// ---------------------------------------------------------------------------------------------

/// Point-to-point motion with zero boundary velocity and acceleration (minimum-jerk profile):
/// `q(t) = q_i + (q_f − q_i) s(τ)`, `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵`, `τ = (t − t0)/t_f` clamped to
/// `[0, 1]`.
///
/// Before `t0` it holds `start`, after `t0 + duration` it holds `goal`, both with zero velocity
/// and acceleration; the profile is C² everywhere. The peak speed, at mid-time, is
/// `1.875 |q_f − q_i| / t_f` and the peak acceleration `(10/√3) |q_f − q_i| / t_f²`.
///
/// # Example
/// ```
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::trajectory::{Quintic, Trajectory};
/// // Two joints from rest at [0, 0] to rest at [1, −0.5] in 2 s.
/// let move_ = Quintic::new(SVector::zeros(), SVector::from([1.0, -0.5]), 2.0)?;
/// let mid = move_.sample(1.0);
/// assert!((mid.q[0] - 0.5).abs() < 1e-12); // halfway at mid-time
/// assert!((mid.qd[0] - 1.875 / 2.0).abs() < 1e-12); // the peak speed
/// assert_eq!(move_.sample(3.0).q, SVector::from([1.0, -0.5])); // holds the goal
/// # Ok::<(), iqv_runtime::trajectory::TrajectoryError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quintic<const N: usize> {
    start: SVector<f64, N>,
    goal: SVector<f64, N>,
    t0: f64,
    duration: f64,
}

impl<const N: usize> Quintic<N> {
    /// A move from `start` (at `t = 0`) to `goal` (at `t = duration`).
    ///
    /// # Errors
    /// [`TrajectoryError::NonFinite`] if any input is NaN or infinite;
    /// [`TrajectoryError::NonPositiveDuration`] unless `duration > 0`;
    /// [`TrajectoryError::Overflow`] if the end time, `q_f − q_i`, the peak velocity or the
    /// peak acceleration overflows (e.g. a subnormal `duration`: `1/t_f²` is infinite).
    pub fn new(
        start: SVector<f64, N>,
        goal: SVector<f64, N>,
        duration: f64,
    ) -> Result<Self, TrajectoryError> {
        Self::starting_at(0.0, start, goal, duration)
    }

    /// A move from `start` at time `t0` to `goal` at `t0 + duration`.
    ///
    /// # Errors
    /// As [`Quintic::new`]; `t0` must be finite too.
    pub fn starting_at(
        t0: f64,
        start: SVector<f64, N>,
        goal: SVector<f64, N>,
        duration: f64,
    ) -> Result<Self, TrajectoryError> {
        if !(t0.is_finite() && duration.is_finite() && all_finite(&start) && all_finite(&goal)) {
            return Err(TrajectoryError::NonFinite);
        }
        if duration <= 0.0 {
            return Err(TrajectoryError::NonPositiveDuration);
        }
        // Every sample is bounded by these (|s'| ≤ 1.875, |s''| ≤ 10/√3 < 6).
        let inv = 1.0 / duration;
        let distance = (goal - start).amax();
        if !((t0 + duration).is_finite()
            && (inv * inv).is_finite()
            && (distance * 6.0 * inv * inv).is_finite())
        {
            return Err(TrajectoryError::Overflow);
        }
        Ok(Self {
            start,
            goal,
            t0,
            duration,
        })
    }

    /// Start position.
    #[must_use]
    pub fn start(&self) -> &SVector<f64, N> {
        &self.start
    }
    /// Goal position.
    #[must_use]
    pub fn goal(&self) -> &SVector<f64, N> {
        &self.goal
    }
    /// Start time.
    #[must_use]
    pub fn start_time(&self) -> f64 {
        self.t0
    }
    /// Duration of the move.
    #[must_use]
    pub fn duration(&self) -> f64 {
        self.duration
    }
    /// Time at which the goal is reached.
    #[must_use]
    pub fn end_time(&self) -> f64 {
        self.t0 + self.duration
    }
    /// Peak joint velocities `1.875 (q_f − q_i) / t_f` (reached at mid-time, signed).
    #[must_use]
    pub fn peak_velocity(&self) -> SVector<f64, N> {
        (self.goal - self.start) * (1.875 / self.duration)
    }
}

impl<const N: usize> Trajectory<N> for Quintic<N> {
    fn sample(&self, t: f64) -> Reference<N> {
        let tau = (t - self.t0) / self.duration;
        if tau <= 0.0 || tau.is_nan() {
            // NaN time: hold the start rather than propagate NaN into a controller.
            return Reference::hold(self.start);
        }
        if tau >= 1.0 {
            return Reference::hold(self.goal);
        }
        let (t2, t3) = (tau * tau, tau * tau * tau);
        let s = t3 * (10.0 + tau * (-15.0 + 6.0 * tau));
        let ds = 30.0 * t2 * (1.0 + tau * (-2.0 + tau)); // 30τ²(1 − τ)²
        let dds = 60.0 * tau * (1.0 + tau * (-3.0 + 2.0 * tau)); // 60τ(1 − τ)(1 − 2τ)
        let delta = self.goal - self.start;
        let inv = 1.0 / self.duration;
        Reference {
            q: self.start + delta * s,
            qd: delta * (ds * inv),
            qdd: delta * (dds * inv * inv),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Polynomial
// ---------------------------------------------------------------------------------------------

/// What a [`Polynomial`] does outside `[t0, t1]`.
///
/// # Example
/// ```
/// use iqv_runtime::trajectory::{Outside, Polynomial, Trajectory};
/// // q(t) = t on [0, 1] for one joint.
/// let ramp = Polynomial::<1, 2>::new(0.0, 1.0, [[0.0, 1.0]])?;
/// assert_eq!(ramp.sample(2.0).q[0], 1.0); // held
/// let ramp = ramp.with_outside(Outside::Extrapolate);
/// assert_eq!(ramp.sample(2.0).q[0], 2.0); // extrapolated
/// # Ok::<(), iqv_runtime::trajectory::TrajectoryError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Outside {
    /// Hold the position at the nearer end with zero velocity and acceleration (default: a robot
    /// stops at the end of its path instead of running away along the polynomial).
    #[default]
    Hold,
    /// Evaluate the polynomial anyway.
    Extrapolate,
}

/// A per-joint polynomial `q_j(t) = Σ_k c[j][k] (t − t0)^k` on `[t0, t1]`, `K` coefficients per
/// joint (degree `K − 1`), evaluated with Horner's scheme; the velocity and acceleration are the
/// exact derivatives of the polynomial.
///
/// Outside `[t0, t1]` see [`Outside`] (default [`Outside::Hold`]).
///
/// # Example
/// ```
/// use iqv_runtime::trajectory::{Polynomial, Trajectory};
/// // Joint 0: q = 1 + 2(t − 1)²; joint 1: q = −(t − 1), on [1, 3].
/// let p = Polynomial::<2, 3>::new(1.0, 3.0, [[1.0, 0.0, 2.0], [0.0, -1.0, 0.0]])?;
/// let r = p.sample(2.0);
/// assert_eq!((r.q[0], r.qd[0], r.qdd[0]), (3.0, 4.0, 4.0));
/// assert_eq!(r.qd[1], -1.0);
/// # Ok::<(), iqv_runtime::trajectory::TrajectoryError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Polynomial<const N: usize, const K: usize> {
    coefficients: [[f64; K]; N],
    t0: f64,
    t1: f64,
    outside: Outside,
}

impl<const N: usize, const K: usize> Polynomial<N, K> {
    /// A polynomial on `[t0, t1]` with `coefficients[j][k]` the coefficient of `(t − t0)^k` for
    /// joint `j`, holding its end positions outside the interval.
    ///
    /// # Errors
    /// [`TrajectoryError::NonFinite`] for a non-finite input;
    /// [`TrajectoryError::NonPositiveDuration`] unless `t1 > t0`;
    /// [`TrajectoryError::Overflow`] if `t1 − t0` overflows or the polynomial's value, velocity
    /// or acceleration can overflow on `[t0, t1]` (bounded by `Σ |c_k| (t1 − t0)^k` and its
    /// derivatives). Extrapolated values outside the interval are not bounded.
    pub fn new(t0: f64, t1: f64, coefficients: [[f64; K]; N]) -> Result<Self, TrajectoryError> {
        if !(t0.is_finite() && t1.is_finite())
            || coefficients.iter().flatten().any(|c| !c.is_finite())
        {
            return Err(TrajectoryError::NonFinite);
        }
        if t1 <= t0 {
            return Err(TrajectoryError::NonPositiveDuration);
        }
        let span = t1 - t0;
        let bounded = coefficients.iter().all(|c| {
            // Horner on |c| at the far end bounds |p|, |p'| and |p''| over the interval.
            let (mut p, mut dp, mut ddp) = (0.0_f64, 0.0_f64, 0.0_f64);
            for k in (0..K).rev() {
                ddp = ddp * span + dp;
                dp = dp * span + p;
                p = p * span + c[k].abs();
            }
            p.is_finite() && dp.is_finite() && (2.0 * ddp).is_finite()
        });
        if !(span.is_finite() && bounded) {
            return Err(TrajectoryError::Overflow);
        }
        Ok(Self {
            coefficients,
            t0,
            t1,
            outside: Outside::Hold,
        })
    }

    /// The same polynomial with another out-of-interval behaviour.
    #[must_use]
    pub fn with_outside(mut self, outside: Outside) -> Self {
        self.outside = outside;
        self
    }

    /// The coefficients, `[joint][power]`.
    #[must_use]
    pub fn coefficients(&self) -> &[[f64; K]; N] {
        &self.coefficients
    }
    /// The interval `[t0, t1]`.
    #[must_use]
    pub fn interval(&self) -> (f64, f64) {
        (self.t0, self.t1)
    }

    /// Position, velocity and acceleration of the polynomial itself at `t` (no clamping).
    fn evaluate(&self, t: f64) -> Reference<N> {
        let x = t - self.t0;
        let mut r = Reference::hold(SVector::zeros());
        for j in 0..N {
            let c = &self.coefficients[j];
            // Horner for p, p' and p''/2 at once.
            let (mut p, mut dp, mut ddp) = (0.0, 0.0, 0.0);
            for k in (0..K).rev() {
                ddp = ddp * x + dp;
                dp = dp * x + p;
                p = p * x + c[k];
            }
            r.q[j] = p;
            r.qd[j] = dp;
            r.qdd[j] = 2.0 * ddp;
        }
        r
    }
}

impl<const N: usize, const K: usize> Trajectory<N> for Polynomial<N, K> {
    fn sample(&self, t: f64) -> Reference<N> {
        match self.outside {
            Outside::Extrapolate => self.evaluate(t),
            Outside::Hold => {
                if t <= self.t0 || t.is_nan() {
                    Reference::hold(self.evaluate(self.t0).q)
                } else if t >= self.t1 {
                    Reference::hold(self.evaluate(self.t1).q)
                } else {
                    self.evaluate(t)
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Cubic spline
// ---------------------------------------------------------------------------------------------

/// A C² cubic spline through `K ≥ 2` knots `(t_i, q_i)` with **clamped** end conditions: the end
/// velocities are prescribed (zero by default, [`CubicSpline::new`]), which is what a robot
/// moving from rest to rest needs. (A natural spline, `q̈ = 0` at the ends, would leave the arm
/// with a velocity jump when it stops.)
///
/// The knot accelerations are found in [`CubicSpline::new`] by solving the (diagonally dominant)
/// tridiagonal system with the Thomas algorithm in fixed-size arrays; sampling finds the segment
/// by binary search. Before the first knot the spline holds `q_0`, after the last it holds
/// `q_{K−1}`, both with zero velocity and acceleration (so with zero end velocities `q` and `q̇`
/// are continuous for all `t`; `q̈` jumps to zero at the ends).
///
/// # Example
/// ```
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::trajectory::{CubicSpline, Trajectory};
/// // Through three via points of a 2-joint arm, from rest to rest.
/// let knots = [SVector::from([0.0, 0.0]), SVector::from([0.5, 0.2]), SVector::from([1.0, 0.0])];
/// let path = CubicSpline::new([0.0, 1.0, 2.5], knots)?;
/// assert!((path.sample(1.0).q - knots[1]).amax() < 1e-12);
/// assert_eq!(path.sample(0.0).qd, SVector::<f64, 2>::zeros());
/// # Ok::<(), iqv_runtime::trajectory::TrajectoryError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CubicSpline<const N: usize, const K: usize> {
    times: [f64; K],
    positions: [SVector<f64, N>; K],
    /// Second derivatives at the knots.
    accelerations: [SVector<f64, N>; K],
}

impl<const N: usize, const K: usize> CubicSpline<N, K> {
    /// The spline through the knots with zero velocity at the first and last knot.
    ///
    /// # Errors
    /// [`TrajectoryError::TooFewKnots`] if `K < 2`, [`TrajectoryError::KnotsNotIncreasing`],
    /// [`TrajectoryError::NonFinite`], and [`TrajectoryError::Overflow`] if a knot interval is
    /// too short (or too long) for the motion: an interval, its reciprocal, a slope or a knot
    /// acceleration overflows.
    pub fn new(times: [f64; K], positions: [SVector<f64, N>; K]) -> Result<Self, TrajectoryError> {
        Self::with_end_velocities(times, positions, SVector::zeros(), SVector::zeros())
    }

    /// The spline through the knots with velocity `v_start` at the first knot and `v_end` at the
    /// last (outside the knot range it still holds the end positions with zero velocity).
    ///
    /// # Errors
    /// As [`CubicSpline::new`].
    pub fn with_end_velocities(
        times: [f64; K],
        positions: [SVector<f64, N>; K],
        v_start: SVector<f64, N>,
        v_end: SVector<f64, N>,
    ) -> Result<Self, TrajectoryError> {
        if K < 2 {
            return Err(TrajectoryError::TooFewKnots);
        }
        if times.iter().any(|t| !t.is_finite())
            || !positions.iter().all(all_finite)
            || !all_finite(&v_start)
            || !all_finite(&v_end)
        {
            return Err(TrajectoryError::NonFinite);
        }
        for i in 1..K {
            if times[i] <= times[i - 1] {
                return Err(TrajectoryError::KnotsNotIncreasing { index: i });
            }
        }
        let mut h = [0.0; K];
        for i in 0..K - 1 {
            h[i] = times[i + 1] - times[i];
            let slope = (positions[i + 1] - positions[i]).amax() / h[i];
            let scale = positions[i].amax().max(positions[i + 1].amax()) / h[i];
            // Sampling forms a³/(6h) with a ≤ h: h³ must be finite too.
            let finite = (h[i] * h[i] * h[i]).is_finite()
                && (1.0 / (6.0 * h[i])).is_finite()
                && slope.is_finite()
                && scale.is_finite();
            if !finite {
                return Err(TrajectoryError::Overflow);
            }
        }
        let n = K - 1;
        let mut accelerations = [SVector::<f64, N>::zeros(); K];
        // System rows i = 0..=n on the unknowns M_i (knot second derivatives):
        //   row 0:      2h₀ M₀ + h₀ M₁                         = 6((y₁ − y₀)/h₀ − v₀)
        //   row i:      h_{i−1} M_{i−1} + 2(h_{i−1} + h_i) M_i + h_i M_{i+1}
        //                                     = 6((y_{i+1} − y_i)/h_i − (y_i − y_{i−1})/h_{i−1})
        //   row n:      h_{n−1} M_{n−1} + 2h_{n−1} M_n          = 6(v_n − (y_n − y_{n−1})/h_{n−1})
        let mut sub = [0.0; K];
        let mut diag = [0.0; K];
        let mut sup = [0.0; K];
        diag[0] = 2.0 * h[0];
        sup[0] = h[0];
        for i in 1..n {
            sub[i] = h[i - 1];
            diag[i] = 2.0 * (h[i - 1] + h[i]);
            sup[i] = h[i];
        }
        sub[n] = h[n - 1];
        diag[n] = 2.0 * h[n - 1];
        // Forward elimination of the matrix is the same for every joint.
        let mut c_prime = [0.0; K];
        let mut denom = [0.0; K];
        denom[0] = diag[0];
        c_prime[0] = sup[0] / denom[0];
        for i in 1..=n {
            denom[i] = diag[i] - sub[i] * c_prime[i - 1];
            c_prime[i] = if i < n { sup[i] / denom[i] } else { 0.0 };
        }
        let mut d = [0.0; K];
        for j in 0..N {
            let y = |i: usize| positions[i][j];
            d[0] = 6.0 * ((y(1) - y(0)) / h[0] - v_start[j]);
            for i in 1..n {
                d[i] = 6.0 * ((y(i + 1) - y(i)) / h[i] - (y(i) - y(i - 1)) / h[i - 1]);
            }
            d[n] = 6.0 * (v_end[j] - (y(n) - y(n - 1)) / h[n - 1]);
            // Forward sweep on the right-hand side, then back substitution.
            d[0] /= denom[0];
            for i in 1..=n {
                d[i] = (d[i] - sub[i] * d[i - 1]) / denom[i];
            }
            accelerations[n][j] = d[n];
            for i in (0..n).rev() {
                d[i] -= c_prime[i] * d[i + 1];
                accelerations[i][j] = d[i];
            }
        }
        // A segment's terms are bounded by |M| h² (its curvature over the interval).
        let bounded = (0..n).all(|i| {
            let m = accelerations[i].amax().max(accelerations[i + 1].amax());
            (m * h[i] * h[i]).is_finite()
        });
        if !(accelerations.iter().all(all_finite) && bounded) {
            return Err(TrajectoryError::Overflow);
        }
        Ok(Self {
            times,
            positions,
            accelerations,
        })
    }

    /// Knot times.
    #[must_use]
    pub fn times(&self) -> &[f64; K] {
        &self.times
    }
    /// Knot positions.
    #[must_use]
    pub fn positions(&self) -> &[SVector<f64, N>; K] {
        &self.positions
    }
    /// Second derivatives of the spline at the knots.
    #[must_use]
    pub fn knot_accelerations(&self) -> &[SVector<f64, N>; K] {
        &self.accelerations
    }
}

impl<const N: usize, const K: usize> Trajectory<N> for CubicSpline<N, K> {
    fn sample(&self, t: f64) -> Reference<N> {
        let (first, last) = (self.times[0], self.times[K - 1]);
        if t <= first || t.is_nan() {
            return Reference::hold(self.positions[0]);
        }
        if t >= last {
            return Reference::hold(self.positions[K - 1]);
        }
        // Segment i with times[i] <= t < times[i + 1]: the number of interior knots <= t.
        let i = self.times[1..K - 1].partition_point(|&x| x <= t);
        let (ta, tb) = (self.times[i], self.times[i + 1]);
        let h = tb - ta;
        let (a, b) = (tb - t, t - ta);
        let (ya, yb) = (&self.positions[i], &self.positions[i + 1]);
        let (ma, mb) = (&self.accelerations[i], &self.accelerations[i + 1]);
        let inv6h = 1.0 / (6.0 * h);
        let q = ma * (a * a * a * inv6h)
            + mb * (b * b * b * inv6h)
            + (ya / h - ma * (h / 6.0)) * a
            + (yb / h - mb * (h / 6.0)) * b;
        let qd = mb * (b * b * 3.0 * inv6h) - ma * (a * a * 3.0 * inv6h) + (yb - ya) / h
            - (mb - ma) * (h / 6.0);
        let qdd = (ma * a + mb * b) / h;
        Reference { q, qd, qdd }
    }
}

// ---------------------------------------------------------------------------------------------
// Set-point
// ---------------------------------------------------------------------------------------------

/// A constant position with zero velocity and acceleration.
///
/// # Example
/// ```
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::trajectory::{SetPoint, Trajectory};
/// let hold = SetPoint::new(SVector::from([0.2, 1.0]));
/// assert_eq!(hold.sample(5.0).q, SVector::from([0.2, 1.0]));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SetPoint<const N: usize> {
    /// The position held for all `t`.
    pub q: SVector<f64, N>,
}

impl<const N: usize> SetPoint<N> {
    /// Hold `q` forever.
    #[must_use]
    pub fn new(q: SVector<f64, N>) -> Self {
        Self { q }
    }
}

impl<const N: usize> Trajectory<N> for SetPoint<N> {
    fn sample(&self, _t: f64) -> Reference<N> {
        Reference::hold(self.q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Vector1, Vector2};

    #[test]
    fn quintic_ends_and_midpoint() {
        let tr = Quintic::new(Vector2::new(0.0, 1.0), Vector2::new(2.0, -1.0), 2.0).unwrap();
        assert_eq!(tr.sample(-1.0), Reference::hold(Vector2::new(0.0, 1.0)));
        assert_eq!(tr.sample(3.0), Reference::hold(Vector2::new(2.0, -1.0)));
        let mid = tr.sample(1.0);
        assert!((mid.q - Vector2::new(1.0, 0.0)).norm() < 1e-15);
        assert!((mid.qd - tr.peak_velocity()).norm() < 1e-14);
        assert!(mid.qdd.norm() < 1e-14);
    }

    #[test]
    fn constructors_validate() {
        let z = Vector1::new(0.0);
        assert_eq!(
            Quintic::new(z, z, 0.0),
            Err(TrajectoryError::NonPositiveDuration)
        );
        assert_eq!(
            Quintic::new(z, Vector1::new(f64::NAN), 1.0),
            Err(TrajectoryError::NonFinite)
        );
        assert_eq!(
            Polynomial::<1, 2>::new(1.0, 1.0, [[0.0, 1.0]]),
            Err(TrajectoryError::NonPositiveDuration)
        );
        assert_eq!(
            CubicSpline::<1, 1>::new([0.0], [z]),
            Err(TrajectoryError::TooFewKnots)
        );
        assert_eq!(
            CubicSpline::<1, 3>::new([0.0, 1.0, 1.0], [z; 3]),
            Err(TrajectoryError::KnotsNotIncreasing { index: 2 })
        );
    }

    #[test]
    fn two_knot_spline_is_the_cubic_blend() {
        // Zero end velocities over [0, 1]: q = 3t² − 2t³.
        let sp = CubicSpline::new([0.0, 1.0], [Vector1::new(0.0), Vector1::new(1.0)]).unwrap();
        for &t in &[0.1, 0.25, 0.5, 0.9] {
            let r = sp.sample(t);
            assert!((r.q[0] - (3.0 * t * t - 2.0 * t * t * t)).abs() < 1e-14);
            assert!((r.qd[0] - (6.0 * t - 6.0 * t * t)).abs() < 1e-14);
            assert!((r.qdd[0] - (6.0 - 12.0 * t)).abs() < 1e-13);
        }
    }
}
