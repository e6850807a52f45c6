//! Excitation trajectories for identification: a finite Fourier series per joint (Swevers,
//! Ganseman, Tükel, De Schutter & Van Brussel 1997), kept within joint limits, and a cheap
//! optimisation of its coefficients for the condition number of the regressor along it.
//!
//! What it is for: identification is only as good as the motion it sees. A periodic,
//! band-limited motion lets the log be averaged over periods, keeps `q̈` free of the high
//! frequencies that differentiation amplifies, and is smooth at the ends of a period. Per joint
//! `i`, with fundamental `ω_f` and `L` harmonics:
//! ```text
//! q_i(t)  = q_i0 + Σ_l  a_il/(ω_f l) sin(ω_f l t) − b_il/(ω_f l) cos(ω_f l t)
//! q̇_i(t)  =        Σ_l  a_il cos(ω_f l t) + b_il sin(ω_f l t)
//! q̈_i(t)  =        Σ_l −a_il ω_f l sin(ω_f l t) + b_il ω_f l cos(ω_f l t)
//! ```
//! Limits are met through the analytic bounds `|q_i − q_i0| ≤ Σ_l √(a²+b²)/(ω_f l)`,
//! `|q̇_i| ≤ Σ_l √(a²+b²)`, `|q̈_i| ≤ Σ_l ω_f l √(a²+b²)` (exact maxima are at most these), by
//! scaling each joint's coefficients ([`Fourier::scale_to_limits`]); so the trajectory never
//! leaves the limits, between samples or not.
//!
//! [`optimize_condition`] is a random search: perturb every coefficient, rescale to the limits,
//! keep the candidate if the condition number of the stacked base regressor at `grid` points
//! per period is lower, and halve the step after a run of failures. It costs `iterations ×
//! grid` regressor evaluations; no gradient, no allocation.

use crate::identify::symmetric_eigen;
use crate::math::{sin_cos, sqrt};
use crate::regressor::BaseRegressor;
use crate::trajectory::{Reference, Trajectory};
use core::fmt;
use nalgebra::{SMatrix, SVector};

/// Why an excitation could not be built or optimised.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ExcitationError {
    /// A coefficient, limit or frequency is NaN, or infinite where it must be finite.
    NonFinite,
    /// `ω_f ≤ 0`, or fewer than 2 grid points.
    InvalidSetting,
    /// The offset `q_i0` of joint `joint` is not strictly inside its position limits.
    OffsetOutsideLimits { joint: usize },
    /// Joint `joint` has no motion (all its coefficients are 0), so it cannot be scaled.
    NoMotion { joint: usize },
}

impl fmt::Display for ExcitationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ExcitationError::NonFinite => write!(f, "a coefficient or limit is NaN or infinite"),
            ExcitationError::InvalidSetting => {
                write!(
                    f,
                    "the fundamental must be positive and the grid at least 2 points"
                )
            }
            ExcitationError::OffsetOutsideLimits { joint } => {
                write!(
                    f,
                    "joint {joint}: the offset is not inside the position limits"
                )
            }
            ExcitationError::NoMotion { joint } => {
                write!(f, "joint {joint}: all coefficients are zero")
            }
        }
    }
}

impl core::error::Error for ExcitationError {}

/// Joint limits of an excitation: positions, and symmetric velocity and acceleration bounds
/// (`f64::INFINITY` for none).
///
/// # Example
/// ```
/// use iqv_runtime::excitation::Limits;
/// use iqv_runtime::nalgebra::SVector;
/// let limits = Limits::<2> {
///     q_min: SVector::from([-1.0, -2.0]),
///     q_max: SVector::from([1.0, 2.0]),
///     qd_max: SVector::repeat(2.0),
///     qdd_max: SVector::repeat(f64::INFINITY), // no acceleration limit
/// };
/// # let _ = limits;
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits<const N: usize> {
    pub q_min: SVector<f64, N>,
    pub q_max: SVector<f64, N>,
    pub qd_max: SVector<f64, N>,
    pub qdd_max: SVector<f64, N>,
}

/// A finite Fourier series per joint (see the module).
///
/// # Example
/// ```
/// use iqv_runtime::excitation::{Fourier, Limits};
/// use iqv_runtime::nalgebra::{SMatrix, SVector};
/// use iqv_runtime::trajectory::Trajectory;
/// // Two joints, two harmonics, a 10 s period.
/// let mut f = Fourier::new(
///     std::f64::consts::TAU / 10.0,
///     SVector::from([0.0, 0.5]),
///     SMatrix::<f64, 2, 2>::new(1.0, 0.5, -0.8, 0.3),
///     SMatrix::<f64, 2, 2>::new(0.2, -0.4, 0.6, 0.1),
/// )?;
/// let limits = Limits::<2> {
///     q_min: SVector::from([-1.0, -0.5]),
///     q_max: SVector::from([1.0, 1.5]),
///     qd_max: SVector::repeat(1.0),
///     qdd_max: SVector::repeat(2.0),
/// };
/// f.scale_to_limits(&limits, 0.95)?; // now within the limits everywhere
/// assert!(f.within(&limits));
/// let r = f.sample(3.0);
/// assert!(r.q[1] <= 1.5 && r.qd[0].abs() <= 1.0);
/// # Ok::<(), iqv_runtime::excitation::ExcitationError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fourier<const N: usize, const L: usize> {
    /// Fundamental `ω_f` (rad/s); the period is `2π/ω_f`.
    pub omega: f64,
    pub q0: SVector<f64, N>,
    /// Sine coefficients of `q̇` (`a_il`, rad/s).
    pub a: SMatrix<f64, N, L>,
    /// Cosine coefficients of `q̇` (`b_il`, rad/s).
    pub b: SMatrix<f64, N, L>,
}

impl<const N: usize, const L: usize> Fourier<N, L> {
    /// A series with the given fundamental, offset and coefficients.
    pub fn new(
        omega: f64,
        q0: SVector<f64, N>,
        a: SMatrix<f64, N, L>,
        b: SMatrix<f64, N, L>,
    ) -> Result<Self, ExcitationError> {
        if !(omega.is_finite() && omega > 0.0) {
            return Err(ExcitationError::InvalidSetting);
        }
        let all = q0.iter().chain(a.iter()).chain(b.iter());
        if !all.into_iter().all(|x| x.is_finite()) {
            return Err(ExcitationError::NonFinite);
        }
        Ok(Fourier { omega, q0, a, b })
    }

    /// The period `2π/ω_f`.
    pub fn period(&self) -> f64 {
        core::f64::consts::TAU / self.omega
    }

    /// Per joint the analytic bounds on `|q − q0|`, `|q̇|`, `|q̈|` (see the module).
    pub fn bounds(&self) -> [SVector<f64, N>; 3] {
        let mut out = [SVector::zeros(); 3];
        for i in 0..N {
            for l in 0..L {
                let w = self.omega * (l + 1) as f64;
                let amp = sqrt(self.a[(i, l)] * self.a[(i, l)] + self.b[(i, l)] * self.b[(i, l)]);
                out[0][i] += amp / w;
                out[1][i] += amp;
                out[2][i] += amp * w;
            }
        }
        out
    }

    /// Whether the analytic bounds are within `limits`.
    pub fn within(&self, limits: &Limits<N>) -> bool {
        let [p, v, a] = self.bounds();
        (0..N).all(|i| {
            self.q0[i] - p[i] >= limits.q_min[i]
                && self.q0[i] + p[i] <= limits.q_max[i]
                && v[i] <= limits.qd_max[i]
                && a[i] <= limits.qdd_max[i]
        })
    }

    /// Scales each joint's coefficients so that its tightest bound is `fill` (0 < fill ≤ 1)
    /// of its limit: up or down, so the motion uses the room it has.
    pub fn scale_to_limits(
        &mut self,
        limits: &Limits<N>,
        fill: f64,
    ) -> Result<(), ExcitationError> {
        if !(fill > 0.0 && fill <= 1.0) {
            return Err(ExcitationError::InvalidSetting);
        }
        let [p, v, a] = self.bounds();
        for i in 0..N {
            let room = (limits.q_max[i] - self.q0[i]).min(self.q0[i] - limits.q_min[i]);
            if room.is_nan() || limits.qd_max[i].is_nan() || limits.qdd_max[i].is_nan() {
                return Err(ExcitationError::NonFinite);
            }
            if room.is_nan() || room <= 0.0 {
                return Err(ExcitationError::OffsetOutsideLimits { joint: i });
            }
            if p[i].is_nan() || p[i] <= 0.0 {
                return Err(ExcitationError::NoMotion { joint: i });
            }
            let k = (room / p[i])
                .min(limits.qd_max[i] / v[i])
                .min(limits.qdd_max[i] / a[i])
                * fill;
            if !k.is_finite() {
                return Err(ExcitationError::NonFinite);
            }
            for l in 0..L {
                self.a[(i, l)] *= k;
                self.b[(i, l)] *= k;
            }
        }
        Ok(())
    }
}

impl<const N: usize, const L: usize> Trajectory<N> for Fourier<N, L> {
    fn sample(&self, t: f64) -> Reference<N> {
        let mut r = Reference::hold(self.q0);
        for l in 0..L {
            let w = self.omega * (l + 1) as f64;
            let (s, c) = sin_cos(w * t);
            for i in 0..N {
                let (a, b) = (self.a[(i, l)], self.b[(i, l)]);
                r.q[i] += (a * s - b * c) / w;
                r.qd[i] += a * c + b * s;
                r.qdd[i] += (b * c - a * s) * w;
            }
        }
        r
    }
}

/// The condition number of the base regressor stacked at `grid` equally spaced times of one
/// period of `traj` (`Y_b(q_d, q̇_d, q̇_d, q̈_d)`; `∞` if rank deficient).
pub fn condition_number<const N: usize, const B: usize, const L: usize, R: BaseRegressor<N, B>>(
    model: &R,
    traj: &Fourier<N, L>,
    grid: usize,
) -> f64 {
    let mut a = SMatrix::<f64, B, B>::zeros();
    let mut y = SMatrix::<f64, N, B>::zeros();
    let dt = traj.period() / grid as f64;
    for k in 0..grid {
        let r = traj.sample(k as f64 * dt);
        model.base_regressor_into(&r.q, &r.qd, &r.qd, &r.qdd, &mut y);
        a += y.transpose() * y;
    }
    let (l, _) = symmetric_eigen(a);
    let (max, min) = (l.max(), l.min());
    if min > 0.0 && max.is_finite() {
        sqrt(max / min)
    } else {
        f64::INFINITY
    }
}

/// The result of [`optimize_condition`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Optimized<const N: usize, const L: usize> {
    pub trajectory: Fourier<N, L>,
    /// Condition number of the start, scaled to the limits.
    pub before: f64,
    pub after: f64,
    /// Candidates accepted.
    pub accepted: usize,
}

/// Random search on the coefficients for a low condition number (see the module): `start` is
/// scaled to `limits` (fill 0.95), then `iterations` candidates are tried, each a relative
/// perturbation of every coefficient by up to `±step` (uniform, from a xorshift generator
/// seeded with `seed`).
///
/// # Example
/// ```
/// use iqv_models::puma560::Puma560;
/// use iqv_runtime::excitation::{optimize_condition, Fourier, Limits};
/// use iqv_runtime::nalgebra::{SMatrix, SVector};
/// let robot = Puma560::default();
/// let start = Fourier::new(
///     std::f64::consts::TAU / 5.0,
///     SVector::from([0.0, -0.6, 0.5, 0.0, 0.4, 0.0]),
///     SMatrix::<f64, 6, 2>::from_fn(|i, l| 0.3 / (1.0 + (i + l) as f64)),
///     SMatrix::<f64, 6, 2>::from_fn(|i, l| if (i + l) % 2 == 0 { 0.2 } else { -0.2 }),
/// )?;
/// let limits = Limits {
///     q_min: SVector::repeat(-1.5),
///     q_max: SVector::repeat(1.5),
///     qd_max: SVector::repeat(1.0),
///     qdd_max: SVector::repeat(3.0),
/// };
/// // A short search (10 candidates, 15 grid points per period); more iterations lower it further.
/// let best = optimize_condition(&robot, &start, &limits, 15, 10, 0.3, 1)?;
/// assert!(best.after <= best.before && best.trajectory.within(&limits));
/// # Ok::<(), iqv_runtime::excitation::ExcitationError>(())
/// ```
#[allow(clippy::too_many_arguments)]
pub fn optimize_condition<
    const N: usize,
    const B: usize,
    const L: usize,
    R: BaseRegressor<N, B>,
>(
    model: &R,
    start: &Fourier<N, L>,
    limits: &Limits<N>,
    grid: usize,
    iterations: usize,
    step: f64,
    seed: u64,
) -> Result<Optimized<N, L>, ExcitationError> {
    if grid < 2 || !(step.is_finite() && step > 0.0) {
        return Err(ExcitationError::InvalidSetting);
    }
    let fill = 0.95;
    let mut best = *start;
    best.scale_to_limits(limits, fill)?;
    let before = condition_number(model, &best, grid);
    let mut best_cond = before;
    let mut state = seed | 1;
    let mut uniform = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let (mut step, mut fails, mut accepted) = (step, 0, 0);
    // The scale of a coefficient's perturbation: the joint's largest coefficient.
    for _ in 0..iterations {
        let mut cand = best;
        for i in 0..N {
            let scale = (0..L)
                .map(|l| best.a[(i, l)].abs().max(best.b[(i, l)].abs()))
                .fold(0.0, f64::max);
            for l in 0..L {
                cand.a[(i, l)] += step * scale * uniform();
                cand.b[(i, l)] += step * scale * uniform();
            }
        }
        if cand.scale_to_limits(limits, fill).is_err() {
            continue;
        }
        let c = condition_number(model, &cand, grid);
        if c < best_cond {
            best = cand;
            best_cond = c;
            accepted += 1;
            fails = 0;
        } else {
            fails += 1;
            if fails >= 8 {
                step *= 0.5;
                fails = 0;
            }
        }
    }
    Ok(Optimized {
        trajectory: best,
        before,
        after: best_cond,
        accepted,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_are_consistent_and_limits_hold() {
        let a = SMatrix::<f64, 2, 3>::new(0.5, -0.2, 0.1, 0.3, 0.4, -0.6);
        let b = SMatrix::<f64, 2, 3>::new(0.1, 0.2, -0.3, -0.2, 0.1, 0.05);
        let mut f = Fourier::new(0.7, SVector::<f64, 2>::new(0.1, -0.2), a, b).unwrap();
        let h = 1e-5;
        for k in 0..20 {
            let t = k as f64 * 0.37;
            let (m, p, r) = (f.sample(t - h), f.sample(t + h), f.sample(t));
            assert!(((p.q - m.q) / (2.0 * h) - r.qd).amax() < 1e-8);
            assert!(((p.qd - m.qd) / (2.0 * h) - r.qdd).amax() < 1e-8);
            // Periodic.
            assert!((f.sample(t + f.period()).q - r.q).amax() < 1e-12);
        }
        let limits = Limits {
            q_min: SVector::<f64, 2>::new(-0.5, -0.4),
            q_max: SVector::<f64, 2>::new(0.3, 1.0),
            qd_max: SVector::<f64, 2>::new(0.5, f64::INFINITY),
            qdd_max: SVector::<f64, 2>::repeat(f64::INFINITY),
        };
        f.scale_to_limits(&limits, 1.0).unwrap();
        assert!(f.within(&limits));
        let [p, v, _] = f.bounds();
        // Joint 0 is held by its velocity (0.5) or its room (0.2); joint 1 by its room (0.2).
        assert!(((p[0] - 0.2).abs() < 1e-12) || ((v[0] - 0.5).abs() < 1e-12));
        assert!((p[1] - 0.2).abs() < 1e-12);
        for k in 0..2000 {
            let r = f.sample(k as f64 * 0.01);
            for i in 0..2 {
                assert!(r.q[i] >= limits.q_min[i] - 1e-12 && r.q[i] <= limits.q_max[i] + 1e-12);
                assert!(r.qd[i].abs() <= limits.qd_max[i] + 1e-12);
            }
        }
        let mut bad = f;
        bad.q0[0] = 0.3;
        assert_eq!(
            bad.scale_to_limits(&limits, 1.0),
            Err(ExcitationError::OffsetOutsideLimits { joint: 0 })
        );
        assert_eq!(
            Fourier::new(0.0, f.q0, a, b),
            Err(ExcitationError::InvalidSetting)
        );
    }
}
