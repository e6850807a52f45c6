//! The stacked least-squares problem through an SVD (needs `std`): resolves condition numbers
//! up to ~1e12 where the normal equations stop at ~1e7, and can estimate per-joint noise for a
//! second, weighted pass.

use super::{Estimate, IdentifyError};
use crate::regressor::BaseRegressor;
use nalgebra::{DMatrix, DVector, SMatrix, SVector};
use std::vec::Vec;

/// Singular values below this fraction of the largest count as rank loss.
pub const STACKED_RANK_TOL: f64 = 1e-12;

/// How the rows of joint `j` are weighted.
///
/// # Example
/// ```
/// use iqv_runtime::identify::Weighting;
/// use iqv_runtime::nalgebra::SVector;
/// // Torque noise of 0.5 N·m on joints 1–3 and 0.01 N·m on the wrist: w_j = 1/σ_j².
/// let sigma = SVector::<f64, 6>::from([0.5, 0.5, 0.5, 0.01, 0.01, 0.01]);
/// let given = Weighting::Given(sigma.map(|s| 1.0 / (s * s)));
/// // Or let a first pass estimate them from the residuals.
/// let two_step = Weighting::<6>::PerJointNoise;
/// # let _ = (given, two_step);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Weighting<const N: usize> {
    /// Ordinary least squares.
    Uniform,
    /// `w_j` given (e.g. `1/σ_j²`); finite and positive.
    Given(SVector<f64, N>),
    /// Two passes (Gautier's weighted least squares): OLS, then `w_j = 1/σ̂_j²` from each
    /// joint's OLS residual variance.
    PerJointNoise,
}

/// A stacked fit: the estimate and, per joint, the RMS residual and the weight used.
#[derive(Clone, Debug, PartialEq)]
pub struct StackedEstimate<const N: usize, const B: usize> {
    pub estimate: Estimate<B>,
    /// RMS of the unweighted residual `τ_j − (Y_b π̂)_j` per joint.
    pub joint_residual_rms: SVector<f64, N>,
    pub weights: SVector<f64, N>,
}

/// Estimates `π_b` from logged samples `(q_k, q̇_k, q̈_k, τ_k)` (equal lengths) by least squares
/// on the stacked base regressor.
///
/// # Errors
/// [`IdentifyError::LengthMismatch`], [`IdentifyError::NonFinite`] (first bad sample),
/// [`IdentifyError::InvalidWeight`], [`IdentifyError::TooFewSamples`],
/// [`IdentifyError::RankDeficient`] (a singular value below [`STACKED_RANK_TOL`] of the
/// largest).
///
/// # Example
/// ```
/// use iqv_models::puma560::Puma560;
/// use iqv_runtime::excitation::Fourier;
/// use iqv_runtime::identify::{identify_stacked, Weighting};
/// use iqv_runtime::nalgebra::{SMatrix, SVector};
/// use iqv_runtime::regressor::BaseRegressor;
/// use iqv_runtime::trajectory::Trajectory;
/// use iqv_runtime::Dynamics;
/// let robot = Puma560::default();
/// let path = Fourier::new(
///     0.4 * std::f64::consts::PI,
///     SVector::from([0.0, -0.6, 0.5, 0.0, 0.4, 0.0]),
///     SMatrix::<f64, 6, 3>::from_fn(|i, l| 0.3 / (1.0 + (i + l) as f64)),
///     SMatrix::<f64, 6, 3>::from_fn(|i, l| if (i + l) % 2 == 0 { 0.2 } else { -0.2 }),
/// ).unwrap();
/// // A logged run: samples of (q, q̇, q̈, τ); here noiseless, from the model itself.
/// let samples: Vec<_> = (0..400).map(|k| path.sample(k as f64 * 0.0125)).collect();
/// let q: Vec<_> = samples.iter().map(|r| r.q).collect();
/// let qd: Vec<_> = samples.iter().map(|r| r.qd).collect();
/// let qdd: Vec<_> = samples.iter().map(|r| r.qdd).collect();
/// let tau: Vec<_> = samples.iter().map(|r| robot.inverse_dynamics(&r.q, &r.qd, &r.qdd)).collect();
/// let fit = identify_stacked::<6, 36, _>(&robot, &q, &qd, &qdd, &tau, Weighting::Uniform)?;
/// let truth = robot.base_parameters();
/// assert!((fit.estimate.parameters - truth).amax() < 1e-6 * truth.amax());
/// # Ok::<(), iqv_runtime::identify::IdentifyError>(())
/// ```
pub fn identify_stacked<const N: usize, const B: usize, R: BaseRegressor<N, B>>(
    model: &R,
    q: &[SVector<f64, N>],
    qd: &[SVector<f64, N>],
    qdd: &[SVector<f64, N>],
    tau: &[SVector<f64, N>],
    weighting: Weighting<N>,
) -> Result<StackedEstimate<N, B>, IdentifyError> {
    let k = q.len();
    for len in [qd.len(), qdd.len(), tau.len()] {
        if len != k {
            return Err(IdentifyError::LengthMismatch {
                expected: k,
                found: len,
            });
        }
    }
    if k * N < B || k == 0 {
        return Err(IdentifyError::TooFewSamples {
            rows: k * N,
            parameters: B,
        });
    }
    let finite = |v: &SVector<f64, N>| v.iter().all(|x| x.is_finite());
    let mut ys: Vec<SMatrix<f64, N, B>> = Vec::with_capacity(k);
    for i in 0..k {
        if !(finite(&q[i]) && finite(&qd[i]) && finite(&qdd[i]) && finite(&tau[i])) {
            return Err(IdentifyError::NonFinite { sample: i });
        }
        let y = model.base_regressor(&q[i], &qd[i], &qd[i], &qdd[i]);
        if !y.iter().all(|x| x.is_finite()) {
            return Err(IdentifyError::NonFinite { sample: i });
        }
        ys.push(y);
    }
    let solve = |w: &SVector<f64, N>| -> Result<StackedEstimate<N, B>, IdentifyError> {
        let sw = w.map(f64::sqrt);
        let mut a = DMatrix::<f64>::zeros(k * N, B);
        let mut b = DVector::<f64>::zeros(k * N);
        for (i, y) in ys.iter().enumerate() {
            for j in 0..N {
                for c in 0..B {
                    a[(i * N + j, c)] = sw[j] * y[(j, c)];
                }
                b[i * N + j] = sw[j] * tau[i][j];
            }
        }
        let svd = a.svd(true, true);
        let sv = &svd.singular_values;
        let max = sv.max();
        let min = sv.min();
        let rank = sv.iter().filter(|&&s| s > STACKED_RANK_TOL * max).count();
        let condition = if min > 0.0 { max / min } else { f64::INFINITY };
        if rank < B || max.is_nan() || max <= 0.0 {
            return Err(IdentifyError::RankDeficient {
                rank,
                parameters: B,
                condition,
            });
        }
        let (Some(u), Some(vt)) = (&svd.u, &svd.v_t) else {
            return Err(IdentifyError::RankDeficient {
                rank: 0,
                parameters: B,
                condition,
            });
        };
        // π = V Σ⁻¹ Uᵀ b, cov ∝ V Σ⁻² Vᵀ.
        let ub = u.transpose() * &b;
        let mut pi = SVector::<f64, B>::zeros();
        for c in 0..B {
            let coef = ub[c] / sv[c];
            for i in 0..B {
                pi[i] += vt[(c, i)] * coef;
            }
        }
        let mut res_w = 0.0;
        let mut joint = SVector::<f64, N>::zeros();
        for (i, y) in ys.iter().enumerate() {
            let r = tau[i] - y * pi;
            for j in 0..N {
                joint[j] += r[j] * r[j];
                res_w += w[j] * r[j] * r[j];
            }
        }
        let dof = (k * N).saturating_sub(B).max(1) as f64;
        let var = res_w / dof;
        let std_dev = SVector::<f64, B>::from_fn(|i, _| {
            let d: f64 = (0..B).map(|c| (vt[(c, i)] / sv[c]).powi(2)).sum();
            (var * d).sqrt()
        });
        Ok(StackedEstimate {
            estimate: Estimate {
                parameters: pi,
                condition,
                std_dev,
                residual_rms: (res_w / (k * N) as f64).sqrt(),
                rows: k * N,
            },
            joint_residual_rms: joint.map(|s| (s / k as f64).sqrt()),
            weights: *w,
        })
    };
    match weighting {
        Weighting::Uniform => solve(&SVector::repeat(1.0)),
        Weighting::Given(w) => {
            if let Some(joint) = (0..N).find(|&j| !(w[j].is_finite() && w[j] > 0.0)) {
                return Err(IdentifyError::InvalidWeight { joint });
            }
            solve(&w)
        }
        Weighting::PerJointNoise => {
            let first = solve(&SVector::repeat(1.0))?;
            // σ̂_j² from the OLS residuals (dof shared out over the joints); a joint fitted
            // exactly keeps weight 1 relative to the others' scale.
            let scale = (k as f64 - B as f64 / N as f64).max(1.0) / k as f64;
            let var = first.joint_residual_rms.map(|r| r * r / scale);
            let floor = var.max() * 1e-12;
            let w = var.map(|v| {
                if v > floor {
                    1.0 / v
                } else {
                    1.0 / floor.max(1e-300)
                }
            });
            solve(&w)
        }
    }
}
