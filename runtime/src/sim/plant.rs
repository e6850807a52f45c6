//! The simulated robot: a generated model plus terms the controller does not know about.

use super::SimError;
use crate::forward::ForwardDynamics;
use core::fmt;
use nalgebra::{SMatrix, SVector};

/// The plant of a closed-loop simulation.
///
/// Its forward dynamics are
/// `q̈ = M(q)⁻¹ (τ + τ_dist(t) − C(q, q̇) q̇ − G(q) − F(q̇) − b ∘ q̇)`
/// with `b` = [`Plant::extra_viscous`] and `τ_dist` = [`Plant::disturbance`].
///
/// The plant's `model` may have different parameters from the model inside the controller
/// (another instance of the same generated struct, or another type altogether), which is how
/// model mismatch is simulated.
///
/// # Example
/// ```
/// use iqv_models::planar2::{Planar2, Planar2Params};
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::sim::Plant;
/// // The real arm: a heavier second link than the controller's model, plus joint friction and
/// // a constant torque disturbance on the first joint.
/// let real = Planar2::new(Planar2Params { m2: 1.2 * Planar2Params::DEFAULT.m2, ..Planar2Params::DEFAULT });
/// let push = |_t: f64| SVector::from([0.5, 0.0]);
/// let plant = Plant::new(&real)
///     .with_extra_viscous(SVector::from([0.1, 0.05]))
///     .with_disturbance(&push);
/// let qdd = plant.forward_dynamics(0.0, &SVector::zeros(), &SVector::zeros(), &SVector::zeros())?;
/// assert!(qdd.iter().all(|a| a.is_finite()));
/// # Ok::<(), iqv_runtime::sim::SimError>(())
/// ```
pub struct Plant<'a, const N: usize, M: ForwardDynamics<N> + ?Sized> {
    /// The rigid-body model that moves.
    pub model: &'a M,
    /// Additional viscous joint friction `b` (N·m·s/rad per joint), on top of the model's own
    /// `F(q̇)`.
    pub extra_viscous: SVector<f64, N>,
    /// An external joint torque `τ_dist(t)` added to the controller's torque.
    pub disturbance: Option<&'a dyn Fn(f64) -> SVector<f64, N>>,
}

impl<'a, const N: usize, M: ForwardDynamics<N> + ?Sized> Plant<'a, N, M> {
    /// The bare model: no extra friction, no disturbance.
    #[must_use]
    pub fn new(model: &'a M) -> Self {
        Self {
            model,
            extra_viscous: SVector::zeros(),
            disturbance: None,
        }
    }

    /// With additional viscous friction `b ∘ q̇`.
    #[must_use]
    pub fn with_extra_viscous(mut self, b: SVector<f64, N>) -> Self {
        self.extra_viscous = b;
        self
    }

    /// With an external disturbance torque `τ_dist(t)`.
    #[must_use]
    pub fn with_disturbance(mut self, disturbance: &'a dyn Fn(f64) -> SVector<f64, N>) -> Self {
        self.disturbance = Some(disturbance);
        self
    }

    /// Joint accelerations under the torque `tau` at time `t` and state `(q, q̇)`.
    ///
    /// The model's [`ForwardDynamics`] on `τ + τ_dist(t) − b ∘ q̇` (the generated factorization
    /// for a generated model); does not allocate.
    ///
    /// # Errors
    /// [`SimError::NotPositiveDefinite`] if a pivot of `M(q)` is not positive;
    /// [`SimError::NonFinite`] if `M`, the right-hand side or the result is NaN or infinite.
    pub fn forward_dynamics(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, SimError> {
        let mut force = *tau;
        if let Some(d) = self.disturbance {
            force += d(t);
        }
        force -= self.extra_viscous.component_mul(qd);
        let mut qdd = SVector::<f64, N>::zeros();
        let solved = self.model.forward_dynamics_into(q, qd, &force, &mut qdd);
        let finite = qdd.iter().all(|a| a.is_finite());
        match solved {
            Ok(()) if finite => Ok(qdd),
            // Cold path: the first failing quantity, in the order the checks always had.
            _ => Err(self.diagnose(t, q, qd, &force)),
        }
    }

    /// Why the forward dynamics failed: a non-finite `M(q)`, else a non-finite force
    /// `τ − C q̇ − G − F` (a diverging velocity), else a failed pivot, else a non-finite `q̈`.
    fn diagnose(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        force: &SVector<f64, N>,
    ) -> SimError {
        let mut m = SMatrix::<f64, N, N>::zeros();
        self.model.mass_matrix_into(q, &mut m);
        if let Err(e) = SimError::check_finite(t, "plant M(q) (column-major entry)", m.as_slice()) {
            return e;
        }
        let mut rhs = *force;
        let mut tmp = SVector::<f64, N>::zeros();
        self.model.coriolis_vector_into(q, qd, &mut tmp);
        rhs -= tmp;
        self.model.gravity_into(q, &mut tmp);
        rhs -= tmp;
        self.model.friction_into(qd, &mut tmp);
        rhs -= tmp;
        if rhs.iter().any(|x| !x.is_finite()) {
            // Usually a run-away velocity overflowed C q̇ (and turned every joint NaN): name the
            // joint with the fastest velocity, the one that diverged.
            let index = qd.iamax();
            return SimError::NonFinite {
                t,
                quantity:
                    "plant force τ − C q̇ − G − F (a diverging velocity: the fastest joint's q̇)",
                index,
                value: qd[index],
            };
        }
        let mut qdd = SVector::<f64, N>::zeros();
        if self
            .model
            .forward_dynamics_into(q, qd, force, &mut qdd)
            .is_err()
        {
            return SimError::NotPositiveDefinite { t };
        }
        SimError::check_finite(t, "plant acceleration q̈", qdd.as_slice())
            .err()
            .unwrap_or(SimError::NotPositiveDefinite { t })
    }
}

impl<const N: usize, M: ForwardDynamics<N> + ?Sized> Clone for Plant<'_, N, M> {
    fn clone(&self) -> Self {
        Self {
            model: self.model,
            extra_viscous: self.extra_viscous,
            disturbance: self.disturbance,
        }
    }
}

impl<const N: usize, M: ForwardDynamics<N> + ?Sized> fmt::Debug for Plant<'_, N, M> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Plant")
            .field("model", &M::NAME)
            .field("extra_viscous", &self.extra_viscous.as_slice())
            .field("disturbance", &self.disturbance.map(|_| "Fn(f64) -> τ"))
            .finish()
    }
}
