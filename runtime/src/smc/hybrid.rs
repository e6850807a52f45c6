//! Hybrid position/force control (28)–(31) with row-selection matrices.
//!
//! In plain terms: split the task coordinates into those to be position-controlled (move
//! along a surface) and those to be force-controlled (press into it), each with its own
//! sliding variable and observer. Choose which rows go where with the selections; the gains
//! are `C` and `h` (how much force error counts against position error on the force rows),
//! the observers' `l` and the law's `ρ`.
//!
//! The task errors `e = x − x_ref`, `σ = ė + Ce` are split by selections `S` (m_x×m, motion
//! rows) and `S⊥` (m_f×m, force rows) — row selectors, not m×m diagonal 0/1 matrices, whose
//! `(SJ)A_n⁻¹(SJ)ᵀ` would be singular (mechanisms.md §8.5):
//! ```text
//! σ_x = S σ,   σ_λf = S⊥σ + hλ_f   (h = η D_e⁻¹ > 0: in sliding σ_f = −hλ_f)
//! σ̇_x = (SJ)A_n⁻¹(SJ)ᵀ (f_x − f_x^eq),   σ̇_λf = (S⊥J)A_n⁻¹(S⊥J)ᵀ (f_λ − f_λ^eq)
//! f_x = f̂_x^eq − ρ M_x Ψ(σ_x),   f_λ = f̂_λ^eq − ρ M_λ Ψ(σ_λf),   τ = (SJ)ᵀ f_x + (S⊥J)ᵀ f_λ
//! ```
//! Each block has its own observer; the coupling between the blocks (`(SJ)A_n⁻¹(S⊥J)ᵀ ≠ 0` in
//! general) is part of each block's equivalent control and is estimated with it.

use super::configuration::TaskStep;
use super::law::SlidingLaw;
use super::observer::Observer;
use super::projected::ProjectedTask;
use super::projector::inertia_inverse;
use super::InvalidGain;
use crate::control::{check, ControlError};
use crate::real::Real;
use nalgebra::{SMatrix, SVector};

/// A hybrid task on an `M`-dimensional task coordinate of an `N`-DOF model: `MX` motion rows,
/// `MF` force rows (`MX + MF = M`).
///
/// # Example
/// ```
/// use iqv_runtime::nalgebra::SVector;
/// use iqv_runtime::smc::{Convergence, Discretization, HybridTask, Observer, SlidingLaw};
/// // A planar tip task [x, y]: slide along x (motion row 0), press along y (force row 1).
/// let motion = (
///     SlidingLaw::new(Convergence::<1>::Linear { rho: 25.0 })?,
///     Observer::new(SVector::repeat(200.0), Discretization::ZeroOrderHold)?,
/// );
/// let force = (
///     SlidingLaw::new(Convergence::<1>::Linear { rho: 25.0 })?,
///     Observer::new(SVector::repeat(200.0), Discretization::ZeroOrderHold)?,
/// );
/// let task = HybridTask::<2, 2, 1, 1>::new([1], SVector::repeat(10.0), SVector::from([0.01]), motion, force)?;
/// # let _ = task;
/// # Ok::<(), iqv_runtime::smc::InvalidGain>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HybridTask<
    const N: usize,
    const M: usize,
    const MX: usize,
    const MF: usize,
    S: Real = f64,
> {
    c: SVector<S, M>,
    h: SVector<S, MF>,
    motion_rows: SMatrix<S, MX, M>,
    force_rows: SMatrix<S, MF, M>,
    /// The motion block (`σ_x`).
    pub motion: ProjectedTask<N, MX, S>,
    /// The force block (`σ_λf`).
    pub force: ProjectedTask<N, MF, S>,
}

impl<const N: usize, const M: usize, const MX: usize, const MF: usize, S: Real>
    HybridTask<N, M, MX, MF, S>
{
    /// `force_rows` lists the task rows that are force controlled (the others are motion
    /// controlled, in order); `c > 0` the slopes, `h > 0` the force weights of the force rows.
    ///
    /// # Errors
    /// [`InvalidGain`] unless `MX + MF = M`, the force rows are distinct and in range, and the
    /// gains are finite and positive.
    pub fn new(
        force_rows: [usize; MF],
        c: SVector<S, M>,
        h: SVector<S, MF>,
        motion: (SlidingLaw<MX, S>, Observer<MX, S>),
        force: (SlidingLaw<MF, S>, Observer<MF, S>),
    ) -> Result<Self, InvalidGain> {
        if MX + MF != M {
            return Err(InvalidGain(
                "motion and force rows must add up to the task dimension",
            ));
        }
        if !c
            .iter()
            .chain(h.iter())
            .all(|x| x.is_finite() && *x > S::zero())
        {
            return Err(InvalidGain(
                "slopes C and force weights h must be finite and positive",
            ));
        }
        let mut is_force = [false; M];
        for &r in &force_rows {
            if r >= M || is_force[r] {
                return Err(InvalidGain("force rows must be distinct task rows"));
            }
            is_force[r] = true;
        }
        let mut s = SMatrix::<S, MX, M>::zeros();
        let mut s_perp = SMatrix::<S, MF, M>::zeros();
        let mut k = 0;
        for (r, force) in is_force.iter().enumerate() {
            if !force {
                s[(k, r)] = S::one();
                k += 1;
            }
        }
        for (i, &r) in force_rows.iter().enumerate() {
            s_perp[(i, r)] = S::one();
        }
        Ok(Self {
            c,
            h,
            motion_rows: s,
            force_rows: s_perp,
            motion: ProjectedTask::for_manifold(motion.0, motion.1),
            force: ProjectedTask::for_manifold(force.0, force.1),
        })
    }

    /// The selections `S` (motion rows) and `S⊥` (force rows).
    #[must_use]
    pub fn selections(&self) -> (&SMatrix<S, MX, M>, &SMatrix<S, MF, M>) {
        (&self.motion_rows, &self.force_rows)
    }

    /// The last steps of the motion and the force block.
    #[must_use]
    pub fn last(&self) -> (&TaskStep<N, MX, S>, &TaskStep<N, MF, S>) {
        (self.motion.last(), self.force.last())
    }

    /// One sample: nominal inertia, task Jacobian, error and rate, and the measured forces
    /// `lambda_f` along the force rows (robot on the environment).
    ///
    /// # Errors
    /// As [`ProjectedTask::step`] (either block's Jacobian rank-deficient: `Singular`).
    pub fn step(
        &mut self,
        dt: f64,
        a_n: &SMatrix<S, N, N>,
        jacobian: &SMatrix<S, M, N>,
        e: &SVector<S, M>,
        e_dot: &SVector<S, M>,
        lambda_f: &SVector<S, MF>,
    ) -> Result<SVector<S, N>, ControlError> {
        if !(dt.is_finite() && dt >= 0.0) {
            return Err(ControlError::InvalidStep { dt });
        }
        self.advance(S::of(dt), a_n, jacobian, e, e_dot, lambda_f)
    }

    /// [`HybridTask::step`] with the sample period `h` in `S` (the fixed-rate step,
    /// [`super::step::hybrid`]). All or nothing: an error leaves both blocks as they were.
    ///
    /// # Errors
    /// As [`HybridTask::step`].
    pub fn advance(
        &mut self,
        h: S,
        a_n: &SMatrix<S, N, N>,
        jacobian: &SMatrix<S, M, N>,
        e: &SVector<S, M>,
        e_dot: &SVector<S, M>,
        lambda_f: &SVector<S, MF>,
    ) -> Result<SVector<S, N>, ControlError> {
        check::rows("task error e", e)?;
        check::rows("task error rate ė", e_dot)?;
        check::rows("contact force λ_f", lambda_f)?;
        let sigma = e_dot + self.c.component_mul(e);
        let sigma_x = self.motion_rows * sigma;
        let sigma_f = self.force_rows * sigma + self.h.component_mul(lambda_f);
        let zero = SVector::zeros();
        let a_inv = inertia_inverse(a_n)?;
        let (mut motion, mut force) = (self.motion, self.force);
        let (tx, _) =
            motion.advance_sigma_inv(h, a_inv, &(self.motion_rows * jacobian), &sigma_x, &zero)?;
        let (tf, _) =
            force.advance_sigma_inv(h, a_inv, &(self.force_rows * jacobian), &sigma_f, &zero)?;
        let tau = check::checked_joints("hybrid torque τ_x + τ_f", tx + tf)?;
        (self.motion, self.force) = (motion, force);
        Ok(tau)
    }

    /// Logs the motion block as `sigma…/ueq…/f…` and the force block as `sigma_f…` etc.
    pub fn diagnostics(&self, sink: &mut dyn FnMut(&str, f64)) {
        self.motion.last().diagnostics(sink);
        let f = self.force.last();
        super::log_vector(sink, "sigma_f", &f.sigma);
        super::log_vector(sink, "ueq_f", &f.estimate);
        super::log_vector(sink, "f_f", &f.force);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::smc::law::Convergence;
    use crate::smc::observer::Discretization;
    use nalgebra::{Matrix2, Vector1, Vector2, Vector3};

    fn pair<const K: usize>() -> (SlidingLaw<K>, Observer<K>) {
        (
            SlidingLaw::new(Convergence::Linear { rho: 50.0 }).unwrap(),
            Observer::new(SVector::repeat(300.0), Discretization::ZeroOrderHold).unwrap(),
        )
    }

    #[test]
    fn rows_are_selected_and_the_force_row_carries_h_lambda() {
        let mut t = HybridTask::<2, 2, 1, 1>::new(
            [0],
            Vector2::new(20.0, 10.0),
            Vector1::new(0.01),
            pair(),
            pair(),
        )
        .unwrap();
        let (s, sp) = t.selections();
        assert_eq!(*s, nalgebra::RowVector2::new(0.0, 1.0));
        assert_eq!(*sp, nalgebra::RowVector2::new(1.0, 0.0));
        let a = Matrix2::new(2.0, 0.3, 0.3, 1.0);
        let j = Matrix2::new(0.5, 0.2, -0.1, 0.7);
        let (e, ed) = (Vector2::new(-0.1, 0.02), Vector2::new(0.0, 0.1));
        t.step(0.0, &a, &j, &e, &ed, &Vector1::new(200.0)).unwrap();
        let (m, f) = t.last();
        assert!((m.sigma[0] - (0.1 + 10.0 * 0.02)).abs() < 1e-15);
        assert!((f.sigma[0] - (-2.0 + 0.01 * 200.0)).abs() < 1e-15);
    }

    #[test]
    fn inconsistent_rows_are_rejected() {
        let c = Vector2::repeat(1.0);
        assert!(HybridTask::<2, 2, 1, 1>::new([2], c, Vector1::new(0.1), pair(), pair()).is_err());
        assert!(
            HybridTask::<2, 2, 0, 2>::new([1, 1], c, Vector2::repeat(0.1), pair(), pair()).is_err()
        );
        assert!(HybridTask::<2, 2, 1, 1>::new([0], c, Vector1::new(0.0), pair(), pair()).is_err());
        assert!(HybridTask::<2, 3, 1, 1>::new(
            [0],
            Vector3::repeat(1.0),
            Vector1::new(0.1),
            pair(),
            pair()
        )
        .is_err());
    }
}
