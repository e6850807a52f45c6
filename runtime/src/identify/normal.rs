//! Allocation-free least squares: accumulate the normal equations sample by sample.

use super::eigen::symmetric_eigen;
use super::IdentifyError;
use crate::math::sqrt;
use crate::regressor::BaseRegressor;
use nalgebra::{SMatrix, SVector};

/// Pivots below this fraction of the largest eigenvalue of `Σ Y_bᵀ W Y_b` count as rank loss:
/// a condition number of the stacked regressor above `1/√(1e-14) = 1e7`. The normal equations
/// square the condition, so they cannot resolve more; use [`super::identify_stacked`] (SVD of
/// the stacked regressor) beyond that.
pub const NORMAL_RANK_TOL: f64 = 1e-14;

/// `Σ Y_bᵀ W Y_b`, `Σ Y_bᵀ W τ` and `Σ τᵀ W τ` over the samples added so far, with a constant
/// per-joint weight `W = diag(w)` (e.g. `w_j = 1/σ_j²` for torque noise of deviation `σ_j`).
///
/// # Example
/// ```
/// use iqv_models::puma560::Puma560;
/// use iqv_runtime::excitation::Fourier;
/// use iqv_runtime::identify::NormalEquations;
/// use iqv_runtime::nalgebra::{SMatrix, SVector};
/// use iqv_runtime::regressor::BaseRegressor;
/// use iqv_runtime::trajectory::Trajectory;
/// use iqv_runtime::Dynamics;
///
/// let robot = Puma560::default();
/// // A 3-harmonic excitation at 0.2 Hz around a nominal posture.
/// let a = SMatrix::<f64, 6, 3>::from_fn(|i, l| 0.3 / (1.0 + (i + l) as f64));
/// let b = SMatrix::<f64, 6, 3>::from_fn(|i, l| 0.2 * if (i + l) % 2 == 0 { 1.0 } else { -1.0 });
/// let path = Fourier::new(0.4 * std::f64::consts::PI, SVector::from([0.0, -0.6, 0.5, 0.0, 0.4, 0.0]), a, b).unwrap();
/// let mut ne = NormalEquations::<6, 36>::new();
/// for k in 0..500 {
///     let r = path.sample(k as f64 * 0.01);
///     let tau = robot.inverse_dynamics(&r.q, &r.qd, &r.qdd); // "measured" torque
///     ne.add(&robot, &r.q, &r.qd, &r.qdd, &tau)?;
/// }
/// let fit = ne.solve()?;
/// // The fit explains the torques; `std_dev` and `condition` say how well each parameter is known.
/// assert!(fit.residual_rms < 1e-6 * (1.0 + fit.parameters.amax()));
/// # let _ = robot.base_parameters();
/// # Ok::<(), iqv_runtime::identify::IdentifyError>(())
/// ```
#[derive(Clone, Debug)]
pub struct NormalEquations<const N: usize, const B: usize> {
    weights: SVector<f64, N>,
    a: SMatrix<f64, B, B>,
    r: SVector<f64, B>,
    tt: f64,
    samples: usize,
}

/// The result of a least-squares fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate<const B: usize> {
    /// `π̂_b`.
    pub parameters: SVector<f64, B>,
    /// Condition number (2-norm) of the stacked weighted regressor `W^½ Y_b`.
    pub condition: f64,
    /// Standard deviation of each estimate, `σ̂ √((Σ Y_bᵀWY_b)⁻¹)_ii`, from the residual
    /// variance `σ̂² = ‖W^½(τ − Y_b π̂)‖² / (rows − B)` (Gautier's relative deviation is
    /// `std_dev_i / |π̂_i|`: small for well-excited parameters).
    pub std_dev: SVector<f64, B>,
    /// RMS of the weighted residual over all rows.
    pub residual_rms: f64,
    /// Rows (samples × N).
    pub rows: usize,
}

impl<const N: usize, const B: usize> Default for NormalEquations<N, B> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize, const B: usize> NormalEquations<N, B> {
    /// Empty, unit weights.
    #[must_use]
    pub fn new() -> Self {
        Self {
            weights: SVector::repeat(1.0),
            a: SMatrix::zeros(),
            r: SVector::zeros(),
            tt: 0.0,
            samples: 0,
        }
    }

    /// Empty, with per-joint weights (finite and positive, else
    /// [`IdentifyError::InvalidWeight`]).
    pub fn with_weights(weights: SVector<f64, N>) -> Result<Self, IdentifyError> {
        if let Some(joint) = (0..N).find(|&j| !(weights[j].is_finite() && weights[j] > 0.0)) {
            return Err(IdentifyError::InvalidWeight { joint });
        }
        Ok(Self {
            weights,
            ..Self::new()
        })
    }

    /// Samples added.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Adds one sample `(q, q̇, q̈, τ)`: its regressor is `Y_b(q, q̇, q̇, q̈)`. A sample with a
    /// non-finite entry (or regressor) is refused and leaves the sums unchanged
    /// ([`IdentifyError::NonFinite`] with `sample` = the number of samples added before it).
    pub fn add<R: BaseRegressor<N, B>>(
        &mut self,
        model: &R,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
        tau: &SVector<f64, N>,
    ) -> Result<(), IdentifyError> {
        let finite = |v: &SVector<f64, N>| v.iter().all(|x| x.is_finite());
        let err = IdentifyError::NonFinite {
            sample: self.samples,
        };
        if !(finite(q) && finite(qd) && finite(qdd) && finite(tau)) {
            return Err(err);
        }
        let mut y = SMatrix::<f64, N, B>::zeros();
        model.base_regressor_into(q, qd, qd, qdd, &mut y);
        if !y.iter().all(|x| x.is_finite()) {
            return Err(err);
        }
        self.add_rows(&y, tau);
        Ok(())
    }

    /// Adds a sample given by its regressor rows `y` and torque `tau` (both finite).
    pub fn add_rows(&mut self, y: &SMatrix<f64, N, B>, tau: &SVector<f64, N>) {
        let mut wy = *y;
        for j in 0..N {
            let w = self.weights[j];
            for k in 0..B {
                wy[(j, k)] *= w;
            }
        }
        // A += Yᵀ W Y (upper triangle, mirrored in `solve`), r += Yᵀ W τ.
        self.a += y.transpose() * wy;
        self.r += wy.transpose() * tau;
        self.tt += tau.dot(&self.weights.component_mul(tau));
        self.samples += 1;
    }

    /// The weighted least-squares estimate.
    ///
    /// # Errors
    /// [`IdentifyError::TooFewSamples`] with fewer rows than parameters,
    /// [`IdentifyError::RankDeficient`] when an eigenvalue of `Σ Y_bᵀ W Y_b` is below
    /// [`NORMAL_RANK_TOL`] times the largest (unexcited or unidentifiable parameters).
    pub fn solve(&self) -> Result<Estimate<B>, IdentifyError> {
        let rows = self.samples * N;
        if rows < B || self.samples == 0 {
            return Err(IdentifyError::TooFewSamples {
                rows,
                parameters: B,
            });
        }
        let a = (self.a + self.a.transpose()) * 0.5;
        let (lambda, v) = symmetric_eigen(a);
        let max = lambda.max();
        let tol = NORMAL_RANK_TOL * max;
        let rank = lambda.iter().filter(|&&l| l > tol).count();
        let condition = if lambda.min() > 0.0 {
            sqrt(max / lambda.min())
        } else {
            f64::INFINITY
        };
        if rank < B || max.is_nan() || max <= 0.0 || !condition.is_finite() {
            return Err(IdentifyError::RankDeficient {
                rank,
                parameters: B,
                condition,
            });
        }
        // π = V Λ⁻¹ Vᵀ r; (A⁻¹)_ii = Σ_k V_ik² / λ_k.
        let vr = v.transpose() * self.r;
        let coef = vr.component_div(&lambda);
        let pi = v * coef;
        let ss = (self.tt - 2.0 * pi.dot(&self.r) + pi.dot(&(a * pi))).max(0.0);
        let dof = rows.saturating_sub(B).max(1) as f64;
        let var = ss / dof;
        let std_dev = SVector::<f64, B>::from_fn(|i, _| {
            let d: f64 = (0..B).map(|k| v[(i, k)] * v[(i, k)] / lambda[k]).sum();
            sqrt(var * d)
        });
        Ok(Estimate {
            parameters: pi,
            condition,
            std_dev,
            residual_rms: sqrt(ss / rows as f64),
            rows,
        })
    }
}
