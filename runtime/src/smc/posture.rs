//! A secondary joint-space torque `τ₀` for the null space of a task (23), (25).
//!
//! In plain terms: a computed-torque PD toward a joint posture, used for what a task leaves
//! free (the elbow of a redundant arm while the tool holds a pose). Its gains `K_P`, `K_D` are
//! rates (1/s², 1/s), not torques: they are multiplied by the nominal inertia.
//!
//! ```text
//! τ₀ = A_n (q̈_d + K_P (q_d − q) + K_D (q̇_d − q̇)) [+ C_n q̇ + G_n]
//! ```
//! a computed-torque posture PD toward a joint trajectory, optionally with the nominal model's
//! Coriolis and gravity torques. Only `Γᵀ τ₀` reaches the joints; since `A_n⁻¹ Γᵀ A_n = Γ`, the
//! sliding motion `Γ q̈ = A_n⁻¹ Γᵀ (τ₀ − τ_dis)` then reads `Γ (q̈ − a₀) ≈ 0` with `a₀` the PD
//! acceleration: the posture error decays in the directions the task leaves free. Without the
//! bias terms, gravity in the null space is resisted by the PD alone.

use super::InvalidGain;
use crate::model::{CoriolisMatrix, Dynamics};
use crate::real::Real;
use crate::trajectory::{Reference, Trajectory};
use nalgebra::{SMatrix, SVector};

/// The posture PD of the null space.
///
/// # Example
/// ```
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::smc::Posture;
/// use iqv_runtime::trajectory::SetPoint;
/// // Pull a 7-DOF arm toward a home posture at about 5 rad/s, critically damped.
/// let home = SetPoint::new(SVector::<f64, 7>::from([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8]));
/// let posture = Posture::new(home, SVector::repeat(25.0), SVector::repeat(10.0))?;
/// # let _ = posture;
/// # Ok::<(), iqv_runtime::smc::InvalidGain>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Posture<const N: usize, T, S: Real = f64> {
    /// The desired joint motion `q_d(t)`.
    pub trajectory: T,
    kp: SVector<S, N>,
    kd: SVector<S, N>,
    /// Add the nominal `C q̇ + G` (default on).
    pub bias_compensation: bool,
}

impl<const N: usize, T: Trajectory<N>, S: Real> Posture<N, T, S> {
    /// A posture PD with stiffness `kp` (1/s²) and damping `kd` (1/s), both non-negative.
    ///
    /// # Errors
    /// [`InvalidGain`] for negative or non-finite gains.
    pub fn new(trajectory: T, kp: SVector<S, N>, kd: SVector<S, N>) -> Result<Self, InvalidGain> {
        if !kp
            .iter()
            .chain(kd.iter())
            .all(|x| x.is_finite() && *x >= S::zero())
        {
            return Err(InvalidGain("posture gains must be finite and non-negative"));
        }
        Ok(Self {
            trajectory,
            kp,
            kd,
            bias_compensation: true,
        })
    }

    /// `τ₀` at time `t` and state `(q, q̇)` for the nominal inertia `a_n` and, with bias
    /// compensation, the nominal `C q̇ + G` in `bias`.
    #[must_use]
    pub fn torque_with(
        &self,
        t: f64,
        q: &SVector<S, N>,
        qd: &SVector<S, N>,
        a_n: &SMatrix<S, N, N>,
        bias: &SVector<S, N>,
    ) -> SVector<S, N> {
        self.torque_from(&self.trajectory.sample(t).cast::<S>(), q, qd, a_n, bias)
    }

    /// `τ₀` with `A_n`, `C q̇` and `G` from the nominal `model`; returns `(τ₀, A_n)`.
    pub fn torque<Mdl: Dynamics<N, S> + CoriolisMatrix<N, S> + ?Sized>(
        &self,
        model: &Mdl,
        t: f64,
        q: &SVector<S, N>,
        qd: &SVector<S, N>,
    ) -> (SVector<S, N>, SMatrix<S, N, N>) {
        self.torque_sampled(model, &self.trajectory.sample(t).cast::<S>(), q, qd)
    }
}

/// The posture on a reference sample `r = (q_d, q̇_d, q̈_d)` (the fixed-rate step: no time).
impl<const N: usize, T, S: Real> Posture<N, T, S> {
    /// [`Posture::torque_with`] for the sample `r`.
    #[must_use]
    pub fn torque_from(
        &self,
        r: &Reference<N, S>,
        q: &SVector<S, N>,
        qd: &SVector<S, N>,
        a_n: &SMatrix<S, N, N>,
        bias: &SVector<S, N>,
    ) -> SVector<S, N> {
        let a0 = r.qdd + self.kp.component_mul(&(r.q - q)) + self.kd.component_mul(&(r.qd - qd));
        let mut tau0 = a_n * a0;
        if self.bias_compensation {
            tau0 += bias;
        }
        tau0
    }

    /// [`Posture::torque`] for the sample `r`: `(τ₀, A_n)`.
    pub fn torque_sampled<Mdl: Dynamics<N, S> + CoriolisMatrix<N, S> + ?Sized>(
        &self,
        model: &Mdl,
        r: &Reference<N, S>,
        q: &SVector<S, N>,
        qd: &SVector<S, N>,
    ) -> (SVector<S, N>, SMatrix<S, N, N>) {
        let mut a_n = SMatrix::zeros();
        let mut bias = SVector::zeros();
        if self.bias_compensation {
            let (mut c, mut g) = (SMatrix::zeros(), SVector::zeros());
            model.joint_space_terms_into(q, qd, &mut a_n, &mut c, &mut g);
            bias = c * qd + g;
        } else {
            model.mass_matrix_into(q, &mut a_n);
        }
        (self.torque_from(r, q, qd, &a_n, &bias), a_n)
    }
}
