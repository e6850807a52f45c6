//! The disturbance-observer (DOB) alternative to the equivalent-control observer, for the same
//! unified task model (14) `ż = v`, `v̇ = Ω (f − f_dis)`.
//!
//! In plain terms: instead of estimating the whole equivalent control `f_eq` from the sliding
//! variable, a classical disturbance observer (the paper's remark under (13), its ref. \[22\])
//! estimates only the disturbance `f_dis` from the task *velocity*, and the controller adds the
//! known part itself: the reference acceleration and the manifold slope through the nominal
//! inertia. Same gains as the other tasks (`C`, the observer's `l`, the law's `ρ`), plus one
//! more input: the reference acceleration `v̇_ref`.
//!
//! The observer is the same filter as (6) driven by `v` instead of `σ`: with `v̇ = Ω(f − f_dis)`,
//! `d/dt f̂_dis + L f̂_dis = L f_dis` (so [`Observer`] serves both, see its module). The control
//! ```text
//! f = f̂_dis + Ω⁻¹ (v̇_ref − C ė) − ρ Ω⁻¹ Ψ(σ),    σ = ė + C e,    τ = Jᵀ f + Γᵀ τ₀
//! ```
//! gives `σ̇ = −ρΨ(σ) + Ω (f̂_dis − f_dis)`, whereas the equivalent-control law gives
//! `σ̇ = −ρΨ(σ) + Ω (f̂_eq − f_eq)` with `f_eq = f_dis + Ω⁻¹(v̇_ref − C ė)`. The two differ only in
//! what the filter's lag acts on: the DOB's estimate lags the disturbance alone, the
//! equivalent-control observer's also the reference-driven part, which the DOB instead needs
//! as an input (`v̇_ref` and the nominal `Ω⁻¹` applied to it). With `v̇_ref` left out (set to 0)
//! the DOB loses that feed-forward entirely: the reference acceleration is then fought only by
//! `ρ`.
//!
//! **Discretization.** Drive the DOB's observer with [`Discretization::FilteredDifference`]:
//! `v` ramps at the task acceleration, and the ZOH form's bias of about `(lT/2)(f_dis − f)`
//! (see [`super::observer`]) is then `(lT/2) Ω⁻¹ v̇`, not small (in the unit test below, 12 rad/s
//! reference: 2.4e-2 with ZOH against 1.1e-3 with the filtered difference). The
//! equivalent-control observer does not have this problem because `σ` stays near 0.
//!
//! [`Discretization::FilteredDifference`]: super::Discretization::FilteredDifference

use super::configuration::TaskStep;
use super::law::SlidingLaw;
use super::observer::Observer;
use super::projector::project;
use super::InvalidGain;
use crate::control::{check, ControlError};
use crate::real::Real;
use nalgebra::{SMatrix, SVector};

/// A task-space tracking task (`M` task coordinates of an `N`-joint arm) on a disturbance
/// observer. `M = N` with `J = I` is the configuration-space task.
///
/// # Example
/// ```
/// use iqv_runtime::nalgebra::{Matrix2, Vector2};
/// use iqv_runtime::smc::{Convergence, Discretization, DobTask, Observer, SlidingLaw};
/// let mut task = DobTask::<2, 2>::new(
///     Vector2::repeat(20.0),
///     SlidingLaw::new(Convergence::Linear { rho: 50.0 })?,
///     Observer::new(Vector2::repeat(300.0), Discretization::ZeroOrderHold)?,
/// )?;
/// let z = Vector2::zeros();
/// let tau = task.step(0.0, &Matrix2::identity(), &Matrix2::identity(), &z, &z, &z, &z, &z)?;
/// assert_eq!(tau, Vector2::zeros());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DobTask<const N: usize, const M: usize, S: Real = f64> {
    c: SVector<S, M>,
    /// The reaching law (its estimate input is `f̂_dis` plus the feed-forward).
    pub law: SlidingLaw<M, S>,
    /// The observer, driven by the task velocity `v`: its estimate is `f̂_dis`.
    pub observer: Observer<M, S>,
    last: TaskStep<N, M, S>,
}

impl<const N: usize, const M: usize, S: Real> DobTask<N, M, S> {
    /// A task with manifold slopes `c`, law and observer.
    ///
    /// # Errors
    /// [`InvalidGain`] if some `cᵢ` is not finite and positive, or if the law is a relay or
    /// unit-vector law (those ignore any estimate, so a disturbance observer has no role).
    pub fn new(
        c: SVector<S, M>,
        law: SlidingLaw<M, S>,
        observer: Observer<M, S>,
    ) -> Result<Self, InvalidGain> {
        if !c.iter().all(|x| x.is_finite() && *x > S::zero()) {
            return Err(InvalidGain("manifold slopes C must be finite and positive"));
        }
        if !law.uses_observer() {
            return Err(InvalidGain(
                "a disturbance-observer task needs a law that uses the estimate (not a relay)",
            ));
        }
        Ok(Self {
            c,
            law,
            observer,
            last: TaskStep::default(),
        })
    }

    /// The quantities of the last step (`estimate` is `f̂_dis`).
    #[must_use]
    pub fn last(&self) -> &TaskStep<N, M, S> {
        &self.last
    }

    /// One sample, `dt` after the previous one (0 for the first): nominal inertia `a_n`, task
    /// Jacobian, task error `e`, its rate `ė`, the task velocity `v = J q̇` (whose rate the
    /// disturbance is defined on), the reference acceleration `v̇_ref` (0 if unknown) and the
    /// null-space torque `τ₀`. Returns the joint torque.
    ///
    /// # Errors
    /// As [`super::ProjectedTask::step`].
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        dt: f64,
        a_n: &SMatrix<S, N, N>,
        jacobian: &SMatrix<S, M, N>,
        e: &SVector<S, M>,
        e_dot: &SVector<S, M>,
        v: &SVector<S, M>,
        accel_ref: &SVector<S, M>,
        tau0: &SVector<S, N>,
    ) -> Result<SVector<S, N>, ControlError> {
        check::rows("task error e", e)?;
        check::rows("task error rate ė", e_dot)?;
        check::rows("reference acceleration v̇_ref", accel_ref)?;
        check::joints("null-space torque τ₀", tau0)?;
        let p = project(a_n, jacobian)?;
        let sigma = e_dot + self.c.component_mul(e);
        let f_dis = self.observer.update(dt, v, &p.inertia)?;
        let feed_forward = p.inertia * (accel_ref - self.c.component_mul(e_dot));
        let force = self
            .law
            .force(&(f_dis + feed_forward), &sigma, &p.inertia)?;
        self.observer.apply(&force)?;
        let torque = check::checked_joints(
            "task torque Jᵀ f + Γᵀ τ₀",
            jacobian.transpose() * force + p.null_space.transpose() * tau0,
        )?;
        self.last = TaskStep {
            sigma,
            estimate: f_dis,
            force,
            torque,
        };
        Ok(torque)
    }
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::*;
    use crate::smc::law::Convergence;
    use crate::smc::observer::Discretization;
    use crate::smc::ProjectedTask;
    use nalgebra::{Matrix2, Vector2};

    fn parts() -> (SlidingLaw<2>, Observer<2>) {
        (
            SlidingLaw::new(Convergence::Linear { rho: 40.0 }).unwrap(),
            Observer::new(Vector2::repeat(250.0), Discretization::FilteredDifference).unwrap(),
        )
    }

    /// A unit-mass-matrix double integrator `q̈ = A⁻¹(τ − d(t))` tracking `q_ref = sin t`-like
    /// references, sampled at 1 ms and integrated exactly over each sample for τ and d held.
    /// Returns the largest |e| after 1 s for the DOB and the equivalent-control task.
    fn track(d: impl Fn(f64) -> Vector2<f64>, w: f64, use_accel: bool) -> (f64, f64) {
        let a = Matrix2::new(1.5, 0.3, 0.3, 0.8);
        let a_inv = a.try_inverse().unwrap();
        let (law, obs) = parts();
        let mut dob = DobTask::<2, 2>::new(Vector2::repeat(15.0), law, obs).unwrap();
        let (law, obs) = parts();
        let mut ec = ProjectedTask::<2, 2>::new(Vector2::repeat(15.0), law, obs).unwrap();
        let t_s = 1e-3;
        let mut worst = [0.0f64; 2];
        for (which, worst) in worst.iter_mut().enumerate() {
            let (mut q, mut qd) = (Vector2::new(0.1, -0.1), Vector2::zeros());
            for k in 0..3000 {
                let t = k as f64 * t_s;
                let r = Vector2::new((w * t).sin(), (w * t).cos());
                let rd = Vector2::new(w * (w * t).cos(), -w * (w * t).sin());
                let rdd = -r * (w * w);
                let (e, ed) = (q - r, qd - rd);
                let dt = if k == 0 { 0.0 } else { t_s };
                let i = Matrix2::identity();
                let tau = if which == 0 {
                    let acc = if use_accel { rdd } else { Vector2::zeros() };
                    dob.step(dt, &a, &i, &e, &ed, &qd, &acc, &Vector2::zeros())
                        .unwrap()
                } else {
                    ec.step(dt, &a, &i, &e, &ed, &Vector2::zeros()).unwrap().0
                };
                if t > 1.0 {
                    *worst = worst.max(e.amax());
                }
                let acc = a_inv * (tau - d(t + t_s / 2.0));
                q += qd * t_s + acc * (t_s * t_s / 2.0);
                qd += acc * t_s;
            }
        }
        (worst[0], worst[1])
    }

    #[test]
    fn rejects_a_constant_disturbance_like_the_equivalent_control_observer() {
        let (dob, ec) = track(|_| Vector2::new(3.0, -2.0), 0.0, true);
        std::println!("constant d, still reference: DOB {dob:.2e}, EC {ec:.2e}");
        assert!(dob < 1e-4 && ec < 1e-4, "{dob} {ec}");
    }

    #[test]
    fn with_the_reference_acceleration_the_dob_lags_less_on_a_fast_reference() {
        let d = |t: f64| Vector2::new(2.0 * (3.0 * t).sin(), 1.0);
        let (dob, ec) = track(d, 12.0, true);
        let (blind, _) = track(d, 12.0, false);
        std::println!(
            "12 rad/s reference: DOB {dob:.2e}, EC {ec:.2e}, DOB without v̇_ref {blind:.2e}"
        );
        // The EC estimate lags A(q̈_ref − Cė) by ~1/l; the DOB's feed-forward has no lag.
        assert!(dob < 0.5 * ec, "DOB {dob} vs EC {ec}");
        // Without v̇_ref the DOB's only answer to the reference acceleration is ρ.
        assert!(blind > 2.0 * ec, "blind DOB {blind} vs EC {ec}");
    }

    #[test]
    fn relay_laws_are_refused() {
        let law = SlidingLaw::new(Convergence::Relay {
            gain: Vector2::repeat(5.0),
        })
        .unwrap();
        let obs = parts().1;
        assert!(DobTask::<2, 2>::new(Vector2::repeat(1.0), law, obs).is_err());
        let (law, obs) = parts();
        assert!(DobTask::<2, 2>::new(Vector2::new(1.0, -1.0), law, obs).is_err());
    }
}
