//! Bilateral master–slave control of two 1-DOF devices (teleoperation with force feedback).
//!
//! In plain terms: an operator moves the master; the slave follows its position, and the
//! operator feels the force the slave meets (the two forces are driven to balance). One
//! sliding variable holds both goals, position tracking and force balance, and one observer
//! estimates everything the devices' nominal inertias do not explain. The gains: `c_bx` (the
//! position-error decay rate), `k_f` (the weight of the force balance), the observer's `l` and
//! the law's `ρ`.
//!
//! The paper's (33)–(35), in the consistent form of the notes (§8, structure 7).
//!
//! Master and slave, with the human force `f_h` on the master and the environment force `f_e`
//! on the slave (both counted positive when they push the device back):
//! ```text
//! a_m ẍ_m + b_m + g_m = τ_m − f_h (+ τ_op),     a_s ẍ_s + b_s + g_s = τ_s − f_e        (33)
//! ```
//! stacked as `A q̈ + b + g + f = τ_b` with `q = [x_m, x_s]`, `A = diag(a_m, a_s)`,
//! `f = [f_h − τ_op, f_e]`. The task is position tracking `e_x = x_s − x_m → 0` together with
//! the force balance `f_h + f_e → 0` (the operator feels the environment):
//! ```text
//! σ_b = [ė_x + c_bx e_x ; k_f (f_h + f_e)] = J_b q̇ + C_b q + ξ(x_op, x_e)               (34)
//! ```
//! With spring-damper contacts `f_h = d_h ė_mo + k_h e_mo` (`e_mo = x_m − x_op`) and
//! `f_e = d_e ė_se + k_e e_se` (`e_se = x_s − x_e`):
//! ```text
//! J_b = [[−1, 1], [k_f d_h, k_f d_e]],   C_b = [[−c_bx, c_bx], [k_f k_h, k_f k_e]],
//! ξ   = [0 ; −k_f (d_h ẋ_op + k_h x_op + d_e ẋ_e + k_e x_e)]
//! ```
//! (the notes' matrix form is `k_f = 1`). With `τ_b = J_bᵀ f_b` the error dynamics are
//! `σ̇_b = Γ (f_b − f_b^eq)`, `Γ = J_b A⁻¹ J_bᵀ`,
//! `f_b^eq = Γ⁻¹ [J_b A⁻¹ (b + g + f) − C_b q̇ − ξ̇]` (the print mixes `τ_b` and `f_b` and omits
//! `Γ⁻¹` on the last terms), and the control (35) is `f_b = f̂_b^eq − ρ Γ⁻¹ Ψ(σ_b)` with the
//! observer (6) on the nominal `Γ` (`A = diag(â_m, â_s)`).
//!
//! Two ways to form `σ_b` ([`BilateralTask::step_model`], [`BilateralTask::step_measured`]):
//! from the contact models and the operator and environment positions (34), or — the practical
//! one — from the measured forces, `σ_b2 = k_f (f_h + f_e)`. Both use the same `J_b`: its force
//! row `k_f [d_h, d_e]` says how the force sum responds to the devices' accelerations, so the
//! measured form still needs nominal contact dampings (they enter only `Γ` and `τ_b = J_bᵀ f_b`;
//! a mismatch, such as `d_e = 0` in free motion, is left to the observer). `J_b` is singular when
//! `d_h + d_e = 0` ([`ControlError::Singular`]).
//!
//! **Scaling** ([`BilateralManifold::with_scaling`], "bilateral control with scaling position and
//! force", §4): a position scale `α` and a force scale `β` turn the two goals into
//! `x_s = α x_m` and `f_h + β f_e = 0` (micromanipulation: `α < 1`, the slave moves less than
//! the hand, `β > 1`, the operator feels the environment amplified). The same structure with
//! `e_x = x_s − α x_m`, `σ_b2 = k_f (f_h + β f_e)`:
//! ```text
//! J_b = [[−α, 1], [k_f d_h, k_f β d_e]],   C_b = [[−c_bx α, c_bx], [k_f k_h, k_f β k_e]],
//! ξ   = [0 ; −k_f (d_h ẋ_op + k_h x_op + β (d_e ẋ_e + k_e x_e))]
//! ```
//! (`α = β = 1` is the unscaled manifold above).
//!
//! In sliding `σ_b = 0`: `ė_x = −c_bx e_x` and `d_h ė_mo + k_h e_mo + d_e ė_se + k_e e_se = 0`
//! (in free motion the master follows the operator with no force; in contact the common mode
//! settles where the two springs balance).
//!
//! Scalar: every type is generic over `S: Real = f64` (the sample time `dt` stays `f64`).
//! [`BilateralTask::new`] is the `f64` constructor (its callers pass literals);
//! [`BilateralTask::from_parts`] builds a task in any scalar.

use super::configuration::TaskStep;
use super::law::SlidingLaw;
use super::observer::Observer;
use super::projector::project;
use super::{log_vector, InvalidGain};
use crate::control::{check, ControlError};
use crate::real::Real;
use nalgebra::{Matrix2, Vector2};

/// A spring-damper contact `f = d ė + k e` (damping `d`, stiffness `k`, both ≥ 0).
///
/// # Example
/// ```
/// use iqv_runtime::smc::SpringDamper;
/// // A stiff wall: 2 kN/m, 20 N·s/m.
/// let wall = SpringDamper::new(20.0, 2000.0)?;
/// assert_eq!(wall.force(0.01, 0.0), 20.0); // 1 cm of penetration
/// # Ok::<(), iqv_runtime::smc::InvalidGain>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpringDamper<S: Real = f64> {
    damping: S,
    stiffness: S,
}

impl<S: Real> SpringDamper<S> {
    /// A contact with damping `d` (N s/m) and stiffness `k` (N/m).
    ///
    /// # Errors
    /// [`InvalidGain`] if `d` or `k` is negative or not finite.
    pub fn new(damping: S, stiffness: S) -> Result<Self, InvalidGain> {
        let ok = |x: S| x.is_finite() && x >= S::zero();
        if ok(damping) && ok(stiffness) {
            Ok(Self { damping, stiffness })
        } else {
            Err(InvalidGain(
                "contact damping and stiffness must be finite and non-negative",
            ))
        }
    }

    /// The damping `d`.
    #[must_use]
    pub fn damping(&self) -> S {
        self.damping
    }

    /// The stiffness `k`.
    #[must_use]
    pub fn stiffness(&self) -> S {
        self.stiffness
    }

    /// `d ė + k e`.
    #[must_use]
    pub fn force(&self, e: S, e_dot: S) -> S {
        self.damping * e_dot + self.stiffness * e
    }

    /// The same contact in scalar `T` (each value rounded once).
    #[must_use]
    pub fn cast<T: Real>(&self) -> SpringDamper<T> {
        SpringDamper {
            damping: T::of(self.damping.wide()),
            stiffness: T::of(self.stiffness.wide()),
        }
    }
}

/// The position and velocity of a 1-DOF point (the operator's hand `x_op` or the wall `x_e`).
///
/// # Example
/// ```
/// use iqv_runtime::smc::Motion;
/// let operator = Motion::new(0.05, 0.1); // position 5 cm, moving at 10 cm/s
/// # let _ = operator;
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion<S: Real = f64> {
    /// Position.
    pub x: S,
    /// Velocity.
    pub xd: S,
}

impl<S: Real> Motion<S> {
    /// `(x, ẋ)`.
    #[must_use]
    pub fn new(x: S, xd: S) -> Self {
        Self { x, xd }
    }
}

/// The bilateral manifold (34): `c_bx`, `k_f` and the nominal operator and environment contacts.
///
/// # Example
/// ```
/// use iqv_runtime::smc::{BilateralManifold, SpringDamper};
/// // Position error decays at 20 1/s; force balance weighted 0.05; hand and wall contacts.
/// let manifold = BilateralManifold::new(
///     20.0,
///     0.05,
///     SpringDamper::new(5.0, 300.0)?,
///     SpringDamper::new(20.0, 2000.0)?,
/// )?;
/// # let _ = manifold;
/// # Ok::<(), iqv_runtime::smc::InvalidGain>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BilateralManifold<S: Real = f64> {
    c_bx: S,
    k_f: S,
    operator: SpringDamper<S>,
    environment: SpringDamper<S>,
    /// Position scale `α` (`x_s = α x_m`) and force scale `β` (`f_h = −β f_e`).
    alpha: S,
    beta: S,
}

impl<S: Real> BilateralManifold<S> {
    /// A manifold with position slope `c_bx` (1/s), force scale `k_f` (m/(N s), so that both
    /// rows of `σ_b` are velocities) and the nominal contacts of the operator (`d_h`, `k_h`)
    /// and the environment (`d_e`, `k_e`).
    ///
    /// # Errors
    /// [`InvalidGain`] if `c_bx` or `k_f` is not finite and positive.
    pub fn new(
        c_bx: S,
        k_f: S,
        operator: SpringDamper<S>,
        environment: SpringDamper<S>,
    ) -> Result<Self, InvalidGain> {
        if !(c_bx.is_finite() && c_bx > S::zero()) {
            return Err(InvalidGain("c_bx must be finite and positive"));
        }
        if !(k_f.is_finite() && k_f > S::zero()) {
            return Err(InvalidGain("k_f must be finite and positive"));
        }
        Ok(Self {
            c_bx,
            k_f,
            operator,
            environment,
            alpha: S::one(),
            beta: S::one(),
        })
    }

    /// The same manifold in scalar `T` (each value rounded once).
    #[must_use]
    pub fn cast<T: Real>(&self) -> BilateralManifold<T> {
        BilateralManifold {
            c_bx: T::of(self.c_bx.wide()),
            k_f: T::of(self.k_f.wide()),
            operator: self.operator.cast(),
            environment: self.environment.cast(),
            alpha: T::of(self.alpha.wide()),
            beta: T::of(self.beta.wide()),
        }
    }

    /// The manifold with position scale `α` (`x_s = α x_m`) and force scale `β`
    /// (`f_h + β f_e = 0`), see the module documentation.
    ///
    /// # Errors
    /// [`InvalidGain`] if `α` or `β` is not finite and positive.
    pub fn with_scaling(mut self, alpha: S, beta: S) -> Result<Self, InvalidGain> {
        let ok = |x: S| x.is_finite() && x > S::zero();
        if !(ok(alpha) && ok(beta)) {
            return Err(InvalidGain(
                "position and force scales must be finite and positive",
            ));
        }
        self.alpha = alpha;
        self.beta = beta;
        Ok(self)
    }

    /// The position scale `α` and the force scale `β` (1, 1 unless scaled).
    #[must_use]
    pub fn scaling(&self) -> (S, S) {
        (self.alpha, self.beta)
    }

    /// The position slope `c_bx`.
    #[must_use]
    pub fn c_bx(&self) -> S {
        self.c_bx
    }

    /// The force scale `k_f`.
    #[must_use]
    pub fn k_f(&self) -> S {
        self.k_f
    }

    /// The nominal operator contact (`d_h`, `k_h`).
    #[must_use]
    pub fn operator(&self) -> &SpringDamper<S> {
        &self.operator
    }

    /// The nominal environment contact (`d_e`, `k_e`).
    #[must_use]
    pub fn environment(&self) -> &SpringDamper<S> {
        &self.environment
    }

    /// `J_b = [[−α, 1], [k_f d_h, k_f β d_e]]`.
    #[must_use]
    pub fn jacobian(&self) -> Matrix2<S> {
        Matrix2::new(
            -self.alpha,
            S::one(),
            self.k_f * self.operator.damping,
            self.k_f * self.beta * self.environment.damping,
        )
    }

    /// `C_b = [[−c_bx α, c_bx], [k_f k_h, k_f β k_e]]`.
    #[must_use]
    pub fn position_matrix(&self) -> Matrix2<S> {
        Matrix2::new(
            -self.c_bx * self.alpha,
            self.c_bx,
            self.k_f * self.operator.stiffness,
            self.k_f * self.beta * self.environment.stiffness,
        )
    }

    /// `ξ = [0 ; −k_f (d_h ẋ_op + k_h x_op + β (d_e ẋ_e + k_e x_e))]`.
    #[must_use]
    pub fn offset(&self, operator: &Motion<S>, environment: &Motion<S>) -> Vector2<S> {
        Vector2::new(
            S::zero(),
            -self.k_f
                * (self.operator.force(operator.x, operator.xd)
                    + self.beta * self.environment.force(environment.x, environment.xd)),
        )
    }

    /// `σ_b = J_b q̇ + C_b q + ξ` from the contact models (34).
    #[must_use]
    pub fn sigma_model(
        &self,
        q: &Vector2<S>,
        qd: &Vector2<S>,
        operator: &Motion<S>,
        environment: &Motion<S>,
    ) -> Vector2<S> {
        self.jacobian() * qd + self.position_matrix() * q + self.offset(operator, environment)
    }

    /// `σ_b = [ė_x + c_bx e_x ; k_f (f_h + β f_e)]` (`e_x = x_s − α x_m`) from the measured
    /// forces.
    #[must_use]
    pub fn sigma_measured(&self, q: &Vector2<S>, qd: &Vector2<S>, f_h: S, f_e: S) -> Vector2<S> {
        Vector2::new(
            (qd[1] - self.alpha * qd[0]) + self.c_bx * (q[1] - self.alpha * q[0]),
            self.k_f * (f_h + self.beta * f_e),
        )
    }
}

/// The bilateral task (35): the manifold, the nominal inertias `â_m`, `â_s`, the law and the
/// observer on `Γ = J_b A⁻¹ J_bᵀ`.
///
/// # Example
/// ```
/// use iqv_runtime::nalgebra::{SVector, Vector2};
/// use iqv_runtime::smc::{BilateralManifold, BilateralTask, Convergence, Discretization, Observer, SlidingLaw, SpringDamper};
/// let manifold = BilateralManifold::new(20.0, 0.05, SpringDamper::new(5.0, 300.0)?, SpringDamper::new(20.0, 2000.0)?)?;
/// let mut task = BilateralTask::new(
///     manifold,
///     Vector2::new(0.5, 0.8), // nominal master and slave inertias [kg]
///     SlidingLaw::new(Convergence::Linear { rho: 25.0 })?,
///     Observer::new(SVector::repeat(200.0), Discretization::ZeroOrderHold)?,
/// )?;
/// // One sample from the measured forces: master and slave at rest, the hand pushing 1 N.
/// let tau = task.step_measured(1e-3, &Vector2::zeros(), &Vector2::zeros(), 1.0, 0.0)?;
/// assert!(tau.iter().all(|t| t.is_finite()));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BilateralTask<S: Real = f64> {
    /// The manifold (34); a caller may swap it, e.g. to the contact model in contact.
    pub manifold: BilateralManifold<S>,
    a_n: Vector2<S>,
    /// The control law (20) on `f_b`.
    pub law: SlidingLaw<2, S>,
    /// The observer (6) on `Γ = J_b A⁻¹ J_bᵀ`.
    pub observer: Observer<2, S>,
    last: TaskStep<2, 2, S>,
}

impl BilateralTask {
    /// A task with the nominal inertias `a_n = [â_m, â_s]` (kg, finite and positive), in
    /// `f64` ([`BilateralTask::from_parts`] for any scalar: pinned, so that a caller's float
    /// literals need no annotation).
    ///
    /// # Errors
    /// [`InvalidGain`] if an inertia is not finite and positive.
    pub fn new(
        manifold: BilateralManifold,
        a_n: Vector2<f64>,
        law: SlidingLaw<2>,
        observer: Observer<2>,
    ) -> Result<Self, InvalidGain> {
        Self::from_parts(manifold, a_n, law, observer)
    }
}

impl<S: Real> BilateralTask<S> {
    /// [`BilateralTask::new`] in the scalar `S`.
    ///
    /// # Errors
    /// [`InvalidGain`] if an inertia is not finite and positive.
    pub fn from_parts(
        manifold: BilateralManifold<S>,
        a_n: Vector2<S>,
        law: SlidingLaw<2, S>,
        observer: Observer<2, S>,
    ) -> Result<Self, InvalidGain> {
        if !a_n.iter().all(|a| a.is_finite() && *a > S::zero()) {
            return Err(InvalidGain(
                "nominal inertias a_m, a_s must be finite and positive",
            ));
        }
        Ok(Self {
            manifold,
            a_n,
            law,
            observer,
            last: TaskStep::default(),
        })
    }

    /// The nominal inertias `[â_m, â_s]`.
    #[must_use]
    pub fn nominal_inertia(&self) -> &Vector2<S> {
        &self.a_n
    }

    /// `(Γ, Γ⁻¹)` with `Γ = J_b A⁻¹ J_bᵀ`.
    ///
    /// # Errors
    /// [`ControlError::Singular`] if `J_b` is singular (`d_h + d_e = 0`).
    pub fn inverse_inertia(&self) -> Result<(Matrix2<S>, Matrix2<S>), ControlError> {
        let p = project(
            &Matrix2::from_diagonal(&self.a_n),
            &self.manifold.jacobian(),
        )?;
        Ok((p.omega, p.inertia))
    }

    /// The quantities of the last step (`torque` is `τ_b = [τ_m, τ_s]`).
    #[must_use]
    pub fn last(&self) -> &TaskStep<2, 2, S> {
        &self.last
    }

    /// One sample from the measured forces `f_h`, `f_e` and the device state `q = [x_m, x_s]`,
    /// `q̇`, `dt` after the previous one (0 for the first). Returns `τ_b = [τ_m, τ_s]`.
    ///
    /// # Errors
    /// [`ControlError::NonFiniteValue`] for non-finite inputs, [`ControlError::Singular`] for a
    /// singular `J_b`, [`ControlError::InvalidStep`] for a `dt` the observer refuses (negative,
    /// NaN, infinite; see [`Observer::update`](super::observer::Observer::update)).
    pub fn step_measured(
        &mut self,
        dt: f64,
        q: &Vector2<S>,
        qd: &Vector2<S>,
        f_h: S,
        f_e: S,
    ) -> Result<Vector2<S>, ControlError> {
        check::joints("device position q", q)?;
        check::joints("device velocity q̇", qd)?;
        check::scalar("operator force f_h", f_h)?;
        check::scalar("environment force f_e", f_e)?;
        let sigma = self.manifold.sigma_measured(q, qd, f_h, f_e);
        self.step_sigma(dt, &sigma)
    }

    /// One sample with `σ_b = J_b q̇ + C_b q + ξ` from the contact models, the operator's
    /// `x_op` and the environment's `x_e` (34).
    ///
    /// # Errors
    /// As [`BilateralTask::step_measured`].
    pub fn step_model(
        &mut self,
        dt: f64,
        q: &Vector2<S>,
        qd: &Vector2<S>,
        operator: &Motion<S>,
        environment: &Motion<S>,
    ) -> Result<Vector2<S>, ControlError> {
        check::joints("device position q", q)?;
        check::joints("device velocity q̇", qd)?;
        check::scalar("operator position x_op", operator.x)?;
        check::scalar("operator velocity ẋ_op", operator.xd)?;
        check::scalar("environment position x_e", environment.x)?;
        check::scalar("environment velocity ẋ_e", environment.xd)?;
        let sigma = self.manifold.sigma_model(q, qd, operator, environment);
        self.step_sigma(dt, &sigma)
    }

    /// One sample for an already formed `σ_b`: `f_b = f̂_b^eq − ρ Γ⁻¹ Ψ(σ_b)`, `τ_b = J_bᵀ f_b`.
    ///
    /// # Errors
    /// As [`BilateralTask::step_measured`].
    pub fn step_sigma(&mut self, dt: f64, sigma: &Vector2<S>) -> Result<Vector2<S>, ControlError> {
        check::rows("bilateral sliding variable σ_b", sigma)?;
        let (_, gamma_inv) = self.inverse_inertia()?;
        let estimate = self.observer.update(dt, sigma, &gamma_inv)?;
        let force = self.law.force(&estimate, sigma, &gamma_inv)?;
        self.observer.apply(&force)?;
        let torque = check::checked_joints(
            "bilateral torque J_bᵀ f_b",
            self.manifold.jacobian().transpose() * force,
        )?;
        self.last = TaskStep {
            sigma: *sigma,
            estimate,
            force,
            torque,
        };
        Ok(torque)
    }

    /// Logs `sigma1 sigma2` (`σ_b`), `ueq1 ueq2` (`f̂_b^eq`), `f1 f2` (`f_b`) and `tau1 tau2`
    /// (`τ_m`, `τ_s`) of the last step.
    pub fn diagnostics(&self, sink: &mut dyn FnMut(&str, f64)) {
        self.last.diagnostics(sink);
        log_vector(sink, "tau", &self.last.torque);
    }
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::*;
    use crate::control::Index;
    use crate::smc::law::Convergence;
    use crate::smc::observer::Discretization;

    fn manifold() -> BilateralManifold {
        manifold_with(25.0)
    }

    fn manifold_with(c_bx: f64) -> BilateralManifold {
        BilateralManifold::new(
            c_bx,
            0.02,
            SpringDamper::new(10.0, 400.0).unwrap(),
            SpringDamper::new(40.0, 4000.0).unwrap(),
        )
        .unwrap()
    }

    fn task(m: BilateralManifold) -> BilateralTask {
        BilateralTask::new(
            m,
            Vector2::new(0.5, 0.8),
            SlidingLaw::new(Convergence::Linear { rho: 40.0 }).unwrap(),
            Observer::new(Vector2::repeat(300.0), Discretization::ZeroOrderHold).unwrap(),
        )
        .unwrap()
    }

    /// With the contact forces given by the models, the model form (34) and the measured form
    /// give the same `σ_b`, and `Γ = J_b A⁻¹ J_bᵀ` is the nominal inverse inertia.
    #[test]
    fn model_and_measured_forms_agree() {
        let m = manifold();
        let (q, qd) = (Vector2::new(0.1, 0.13), Vector2::new(-0.4, 0.7));
        let (op, env) = (Motion::new(0.08, 0.2), Motion::new(0.125, -0.05));
        let f_h = m.operator().force(q[0] - op.x, qd[0] - op.xd);
        let f_e = m.environment().force(q[1] - env.x, qd[1] - env.xd);
        let a = m.sigma_model(&q, &qd, &op, &env);
        let b = m.sigma_measured(&q, &qd, f_h, f_e);
        std::println!("σ model {a:?}, measured {b:?}");
        assert!((a - b).amax() < 1e-12, "{a} vs {b}");
        let (g, gi) = task(m).inverse_inertia().unwrap();
        let j = m.jacobian();
        let want = j * Matrix2::from_diagonal(&Vector2::new(2.0, 1.25)) * j.transpose();
        assert!((g - want).amax() < 1e-12);
        assert!((g * gi - Matrix2::identity()).amax() < 1e-10);
    }

    /// On the nominal plant with always-attached contacts (the model form is then exact), σ_b
    /// falls by three orders of magnitude in 0.3 s and the sliding dynamics hold: `e_x` decays
    /// at `c_bx` (`ė_x = −c_bx e_x`). The tail of σ_b is the observer's lag on `f_b^eq`, which
    /// moves with the sliding motion, so it decays with the sliding modes rather than at ρ; a
    /// slope `c_bx = 8 ≪ ρ = 150` and an observer at `l = 2000` (above the force mode of the
    /// sliding motion, `(k_h + k_e)/(d_h + d_e) = 88` 1/s) keep that tail small.
    #[test]
    fn scaled_model_and_measured_forms_agree() {
        let m = manifold().with_scaling(0.25, 4.0).unwrap();
        let (q, qd) = (Vector2::new(0.1, 0.03), Vector2::new(-0.4, 0.2));
        let (op, env) = (Motion::new(0.08, 0.2), Motion::new(0.025, -0.05));
        let f_h = m.operator().force(q[0] - op.x, qd[0] - op.xd);
        let f_e = m.environment().force(q[1] - env.x, qd[1] - env.xd);
        let a = m.sigma_model(&q, &qd, &op, &env);
        let b = m.sigma_measured(&q, &qd, f_h, f_e);
        let want = Vector2::new(
            (qd[1] - 0.25 * qd[0]) + m.c_bx() * (q[1] - 0.25 * q[0]),
            m.k_f() * (f_h + 4.0 * f_e),
        );
        assert!((a - b).amax() < 1e-12, "{a} vs {b}");
        assert!((b - want).amax() < 1e-12, "{b} vs {want}");
        assert_eq!(manifold().scaling(), (1.0, 1.0));
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(manifold().with_scaling(bad, 1.0).is_err());
            assert!(manifold().with_scaling(1.0, bad).is_err());
        }
    }

    #[test]
    fn the_sliding_dynamics_hold_on_the_nominal_plant() {
        let c_bx = 8.0;
        let m = manifold_with(c_bx);
        let mut t = BilateralTask::new(
            m,
            Vector2::new(0.5, 0.8),
            SlidingLaw::new(Convergence::Linear { rho: 150.0 }).unwrap(),
            Observer::new(Vector2::repeat(2000.0), Discretization::ZeroOrderHold).unwrap(),
        )
        .unwrap();
        let a = Vector2::new(0.5, 0.8);
        let (op, env) = (Motion::new(0.0, 0.0), Motion::new(0.0, 0.0));
        let (mut q, mut qd) = (Vector2::new(0.01, -0.02), Vector2::new(0.0, 0.0));
        let dt = 1e-4;
        let (mut norms, mut ex) = (std::vec::Vec::new(), std::vec::Vec::new());
        for k in 0..4000 {
            let tau = t
                .step_model(if k == 0 { 0.0 } else { dt }, &q, &qd, &op, &env)
                .unwrap();
            norms.push(t.last().sigma.norm());
            ex.push(q[1] - q[0]);
            let f = Vector2::new(
                m.operator().force(q[0], qd[0]),
                m.environment().force(q[1], qd[1]),
            );
            let qdd = (tau - f).component_div(&a);
            qd += qdd * dt;
            q += qd * dt;
        }
        let drop = norms[3000] / norms[0];
        let rate = (ex[2000] / ex[3000]).ln() / 0.1;
        std::println!("σ(0.3)/σ(0) = {drop:.2e}, e_x decay rate {rate:.2} 1/s (c_bx = {c_bx})");
        assert!(drop < 1e-3, "{drop}");
        assert!((rate / c_bx - 1.0).abs() < 0.02, "{rate}");
    }

    #[test]
    fn invalid_gains_singular_jacobian_and_non_finite_inputs() {
        assert!(SpringDamper::new(-1.0, 1.0).is_err());
        assert!(SpringDamper::new(1.0, f64::NAN).is_err());
        let sd = SpringDamper::new(1.0, 1.0).unwrap();
        assert!(BilateralManifold::new(0.0, 1.0, sd, sd).is_err());
        assert!(BilateralManifold::new(1.0, -1.0, sd, sd).is_err());
        assert!(BilateralManifold::new(f64::INFINITY, 1.0, sd, sd).is_err());
        let m = manifold();
        let law = SlidingLaw::new(Convergence::Linear { rho: 1.0 }).unwrap();
        let obs = Observer::new(Vector2::repeat(10.0), Discretization::ZeroOrderHold).unwrap();
        assert!(BilateralTask::new(m, Vector2::new(1.0, 0.0), law, obs).is_err());
        assert!(BilateralTask::new(m, Vector2::new(f64::NAN, 1.0), law, obs).is_err());
        // No damping at either end: the force row of J_b is zero.
        let rigid = SpringDamper::new(0.0, 100.0).unwrap();
        let mut s = task(BilateralManifold::new(1.0, 1.0, rigid, rigid).unwrap());
        let z = Vector2::zeros();
        assert!(matches!(
            s.step_measured(0.0, &z, &z, 1.0, 1.0),
            Err(ControlError::Singular {
                quantity: "Φ A_n⁻¹ Φᵀ",
                index: Index::Pivot(_),
                ..
            })
        ));
        let mut t = task(m);
        assert!(matches!(
            t.step_measured(0.0, &z, &z, f64::NAN, 0.0),
            Err(ControlError::NonFiniteValue {
                quantity: "operator force f_h",
                index: Index::Scalar,
                ..
            })
        ));
        assert_eq!(
            t.step_measured(0.0, &Vector2::new(0.0, f64::INFINITY), &z, 0.0, 0.0),
            Err(ControlError::NonFiniteValue {
                quantity: "device position q",
                index: Index::Joint(1),
                value: f64::INFINITY
            })
        );
        assert!(matches!(
            t.step_model(0.0, &z, &z, &Motion::new(f64::NAN, 0.0), &Motion::default()),
            Err(ControlError::NonFiniteValue {
                quantity: "operator position x_op",
                ..
            })
        ));
        assert!(t.step_measured(0.0, &z, &z, 1.0, -0.5).is_ok());
        let mut names = std::vec::Vec::new();
        t.diagnostics(&mut |n, _| names.push(std::string::String::from(n)));
        assert_eq!(
            names,
            ["sigma1", "sigma2", "ueq1", "ueq2", "f1", "f2", "tau1", "tau2"]
        );
    }
}
