//! Passive simulation of a floating-base model (Pinocchio's free flyer, [`crate::floating`]).
//!
//! No controller and no contacts: the base wrench is zero and the joints take an optional
//! torque `τ_j(t, q, v)`. The state is `(q, v)` with `q ∈ ℝ^NQ` (position, unit quaternion,
//! joints) and `v ∈ ℝ^NV` (base-frame twist, joint rates), so the ODE is
//! `q̇ = G(q) v` ([`crate::floating::configuration_rate`]) and `v̇` from the model's
//! [`ForwardDynamics`]. Classical RK4 integrates it in the embedded coordinates (the stage
//! configurations are `q + c h k`, a plain sum in `ℝ^NQ`), and the quaternion is renormalised
//! after every step: fourth order, and `|quat| = 1` does not drift.
//!
//! The log holds, per row, `t`, `q`, `v`, the applied `τ`, the energies `T`, `V` and the total
//! momentum in world axes ([`crate::floating::momentum_world`]): what a passive robot conserves
//! (all of `P`, `L_O` in zero gravity; `T + V`, `P_x`, `P_y` and `L_z` under gravity along `z`).

use super::limits::{check_horizon, check_log_interval, check_step, fixed_step_plan};
use super::log::{csv, write_atomically};
use super::{SimError, SimFailure, DEFAULT_MAX_FIXED_STEPS, DEFAULT_MAX_LOG_ROWS};
use crate::floating::{configuration_rate, momentum_world, Momentum};
use crate::forward::ForwardDynamics;
use core::fmt;
use nalgebra::{SMatrix, SVector};
use std::format;
use std::io;
use std::path::Path;
use std::string::String;
use std::vec::Vec;

/// Joint torques `τ_j(t, q, v)`: written to the slice, one entry per joint (`NV − 6`); the base
/// rows of `τ` stay zero (a passive base).
pub type JointTorque<'a, const NV: usize, const NQ: usize> =
    &'a dyn Fn(f64, &SVector<f64, NQ>, &SVector<f64, NV>, &mut [f64]);

/// Options of [`simulate_floating`].
#[derive(Clone, Copy)]
pub struct FloatingOptions<'a, const NV: usize, const NQ: usize> {
    /// The fixed step (`0 < dt ≤ MAX_FIXED_STEP`); the last step is shortened to end at
    /// `t_end`.
    pub dt: f64,
    /// Log every `log_every` seconds (0: every step); the final state is always logged.
    pub log_every: f64,
    /// The step budget: a run needing more steps is refused up front.
    pub max_steps: usize,
    /// The most rows the log may hold.
    pub max_log_rows: usize,
    /// Joint torques, evaluated at every RK stage (the continuous-time input); `None`: zero.
    pub joint_torque: Option<JointTorque<'a, NV, NQ>>,
}

impl<const NV: usize, const NQ: usize> FloatingOptions<'_, NV, NQ> {
    /// Step `dt`, a row every step, the default limits, no joint torque.
    #[must_use]
    pub fn new(dt: f64) -> Self {
        FloatingOptions {
            dt,
            log_every: 0.0,
            max_steps: DEFAULT_MAX_FIXED_STEPS,
            max_log_rows: DEFAULT_MAX_LOG_ROWS,
            joint_torque: None,
        }
    }
}

impl<const NV: usize, const NQ: usize> fmt::Debug for FloatingOptions<'_, NV, NQ> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("FloatingOptions")
            .field("dt", &self.dt)
            .field("log_every", &self.log_every)
            .field("max_steps", &self.max_steps)
            .field("max_log_rows", &self.max_log_rows)
            .field("joint_torque", &self.joint_torque.map(|_| "Fn"))
            .finish()
    }
}

/// One logged sample of a floating-base run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FloatingSample<const NV: usize, const NQ: usize> {
    /// Time.
    pub t: f64,
    /// Configuration (unit quaternion).
    pub q: SVector<f64, NQ>,
    /// Velocity (base part in the base frame).
    pub v: SVector<f64, NV>,
    /// The applied generalized force (base rows zero).
    pub tau: SVector<f64, NV>,
    /// Kinetic energy `T`.
    pub kinetic: f64,
    /// Potential energy `V`.
    pub potential: f64,
    /// Total momentum in world axes.
    pub momentum: Momentum<f64>,
}

/// The samples of a floating-base run, in time order, with the integrator's step count.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct FloatingLog<const NV: usize, const NQ: usize> {
    rows: Vec<FloatingSample<NV, NQ>>,
    steps: usize,
    rhs_evaluations: usize,
}

impl<const NV: usize, const NQ: usize> FloatingLog<NV, NQ> {
    /// The samples.
    #[must_use]
    pub fn rows(&self) -> &[FloatingSample<NV, NQ>] {
        &self.rows
    }

    /// Number of samples.
    #[must_use]
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether nothing was logged.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Accepted RK4 steps.
    #[must_use]
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Forward-dynamics evaluations.
    #[must_use]
    pub fn rhs_evaluations(&self) -> usize {
        self.rhs_evaluations
    }

    /// Column names of [`FloatingLog::to_csv_string`]: `t`; `q`: `px, py, pz, qx, qy, qz, qw`,
    /// joints `q1…`; `v`: `vx, vy, vz, wx, wy, wz` (base frame), joints `qd1…`; `τ`:
    /// `tau_fx … tau_nz` (the base wrench, zero), `tau1…`; `T`, `V`; the world momentum
    /// `Px, Py, Pz`, `Lx, Ly, Lz` (about the world origin).
    #[must_use]
    pub fn names() -> Vec<String> {
        let fixed = |names: &mut Vec<String>, base: &[&str], joint: &str, n: usize| {
            names.extend(base.iter().map(|b| String::from(*b)));
            names.extend((1..=n.saturating_sub(base.len())).map(|i| format!("{joint}{i}")));
        };
        let mut names = Vec::with_capacity(1 + NQ + 2 * NV + 8);
        names.push(String::from("t"));
        fixed(
            &mut names,
            &["px", "py", "pz", "qx", "qy", "qz", "qw"],
            "q",
            NQ,
        );
        fixed(&mut names, &["vx", "vy", "vz", "wx", "wy", "wz"], "qd", NV);
        let wrench = ["tau_fx", "tau_fy", "tau_fz", "tau_nx", "tau_ny", "tau_nz"];
        fixed(&mut names, &wrench, "tau", NV);
        for n in ["T", "V", "Px", "Py", "Pz", "Lx", "Ly", "Lz"] {
            names.push(String::from(n));
        }
        names
    }

    /// The log as CSV ([`FloatingLog::names`] as header, floats in round-trip `{:?}` form).
    #[must_use]
    pub fn to_csv_string(&self) -> String {
        let rows = self.rows.iter().map(|r| {
            let mut row = Vec::with_capacity(1 + NQ + 2 * NV + 8);
            row.push(r.t);
            row.extend(r.q.iter().chain(r.v.iter()).chain(r.tau.iter()));
            row.push(r.kinetic);
            row.push(r.potential);
            row.extend(r.momentum.linear.iter().chain(r.momentum.angular.iter()));
            row
        });
        csv(&Self::names(), rows)
    }

    /// Writes [`FloatingLog::to_csv_string`] to `path` atomically (as [`super::Log::write_csv`]).
    ///
    /// # Errors
    /// Any I/O error.
    pub fn write_csv(&self, path: impl AsRef<Path>) -> io::Result<()> {
        write_atomically(path.as_ref(), self.to_csv_string().as_bytes())
    }
}

/// `(q̇, v̇, τ)` at one RK stage.
type Rate<const NV: usize, const NQ: usize> =
    (SVector<f64, NQ>, SVector<f64, NV>, SVector<f64, NV>);

struct Run<'m, 'o, const NV: usize, const NQ: usize, M: ?Sized> {
    model: &'m M,
    torque: Option<JointTorque<'o, NV, NQ>>,
    log: FloatingLog<NV, NQ>,
    max_rows: usize,
}

impl<const NV: usize, const NQ: usize, M: ForwardDynamics<NV, f64, NQ> + ?Sized>
    Run<'_, '_, NV, NQ, M>
{
    fn tau(
        &self,
        t: f64,
        q: &SVector<f64, NQ>,
        v: &SVector<f64, NV>,
    ) -> Result<SVector<f64, NV>, SimError> {
        let mut tau = SVector::<f64, NV>::zeros();
        if let Some(f) = self.torque {
            f(t, q, v, &mut tau.as_mut_slice()[6..]);
            SimError::check_finite(t, "joint torque", &tau.as_slice()[6..])
                .map_err(|e| shift_index(e, 6))?;
        }
        Ok(tau)
    }

    /// `(q̇, v̇)` at a stage.
    fn rate(
        &mut self,
        t: f64,
        q: &SVector<f64, NQ>,
        v: &SVector<f64, NV>,
    ) -> Result<Rate<NV, NQ>, SimError> {
        let tau = self.tau(t, q, v)?;
        let mut vd = SVector::<f64, NV>::zeros();
        self.log.rhs_evaluations += 1;
        let solved = self.model.forward_dynamics_into(q, v, &tau, &mut vd);
        if solved.is_err() || vd.iter().any(|a| !a.is_finite()) {
            return Err(self.diagnose(t, q, v, solved.is_err(), &vd));
        }
        Ok((configuration_rate(q, v), vd, tau))
    }

    /// Why the forward dynamics failed: a non-finite `M(q)`, else a failed pivot, else a
    /// non-finite `v̇` (a diverging velocity).
    fn diagnose(
        &self,
        t: f64,
        q: &SVector<f64, NQ>,
        v: &SVector<f64, NV>,
        pivot_failed: bool,
        vd: &SVector<f64, NV>,
    ) -> SimError {
        let mut m = SMatrix::<f64, NV, NV>::zeros();
        self.model.mass_matrix_into(q, &mut m);
        if let Err(e) = SimError::check_finite(t, "M(q) (column-major entry)", m.as_slice()) {
            return e;
        }
        if pivot_failed {
            return SimError::NotPositiveDefinite { t };
        }
        SimError::check_finite(t, "v (the fastest velocity; v̇ is not finite)", v.as_slice())
            .err()
            .unwrap_or_else(|| {
                let index = vd.iter().position(|a| !a.is_finite()).unwrap_or(0);
                SimError::NonFinite {
                    t,
                    quantity: "acceleration v̇",
                    index,
                    value: vd[index],
                }
            })
    }

    fn record(
        &mut self,
        t: f64,
        q: &SVector<f64, NQ>,
        v: &SVector<f64, NV>,
        tau: &SVector<f64, NV>,
    ) -> Result<(), SimError> {
        if self.log.rows.len() >= self.max_rows {
            return Err(SimError::LogTooLarge {
                t,
                max_rows: self.max_rows,
            });
        }
        let mut m = SMatrix::<f64, NV, NV>::zeros();
        self.model.mass_matrix_into(q, &mut m);
        self.log.rows.push(FloatingSample {
            t,
            q: *q,
            v: *v,
            tau: *tau,
            kinetic: self.model.kinetic_energy(q, v),
            potential: self.model.potential_energy(q),
            momentum: momentum_world(q, &m, v),
        });
        Ok(())
    }
}

fn shift_index(e: SimError, by: usize) -> SimError {
    match e {
        SimError::NonFinite {
            t,
            quantity,
            index,
            value,
        } => SimError::NonFinite {
            t,
            quantity,
            index: index + by,
            value,
        },
        other => other,
    }
}

/// `q` with its quaternion (entries 3..7) scaled to unit length.
fn normalized<const NQ: usize>(mut q: SVector<f64, NQ>) -> SVector<f64, NQ> {
    let n = q.fixed_rows::<4>(3).norm();
    for i in 3..7 {
        q[i] /= n;
    }
    q
}

/// Simulates the passive floating-base `model` from `(q0, v0)` at `t = 0` to `t_end` (RK4,
/// step `opts.dt`, see the [module](self) documentation). The quaternion of `q0` is
/// normalised first (any nonzero multiple names the same rotation).
///
/// # Errors
/// Before anything runs: [`SimError::InvalidStep`], [`SimError::InvalidHorizon`],
/// [`SimError::InvalidLogInterval`], [`SimError::StepBudgetExceeded`],
/// [`SimError::LogTooLarge`] as for [`super::simulate_rk4_with`], and [`SimError::NonFinite`] at
/// `t = 0` for a non-finite `q0`, `v0` or a zero quaternion. During the run, the first of:
/// [`SimError::NonFinite`] for a joint torque (index = the row of `v`), `M(q)`, `v̇` or the
/// state, [`SimError::NotPositiveDefinite`] when the factorization of `M(q)` fails. The log
/// up to the failure is kept in the [`SimFailure`].
pub fn simulate_floating<const NV: usize, const NQ: usize, M>(
    model: &M,
    q0: SVector<f64, NQ>,
    v0: SVector<f64, NV>,
    t_end: f64,
    opts: &FloatingOptions<'_, NV, NQ>,
) -> Result<FloatingLog<NV, NQ>, SimFailure<FloatingLog<NV, NQ>>>
where
    M: ForwardDynamics<NV, f64, NQ> + ?Sized,
{
    let dt = opts.dt;
    check_step(dt)?;
    check_horizon(t_end)?;
    check_log_interval(opts.log_every)?;
    SimError::check_finite(0.0, "initial q", q0.as_slice())?;
    SimError::check_finite(0.0, "initial v", v0.as_slice())?;
    let q0 = normalized(q0);
    SimError::check_finite(0.0, "initial q (a zero quaternion)", q0.as_slice())?;
    let log_every = opts.log_every;
    let (n, reserve) = fixed_step_plan(t_end, dt, log_every, opts.max_steps, opts.max_log_rows)?;
    let mut run = Run {
        model,
        torque: opts.joint_torque,
        log: FloatingLog {
            rows: Vec::with_capacity(reserve),
            steps: 0,
            rhs_evaluations: 0,
        },
        max_rows: opts.max_log_rows,
    };
    let tol = 1e-9 * dt;
    let mut next_log = 0.0_f64;
    let (mut q, mut v) = (q0, v0);
    let result = (|| -> Result<(), SimError> {
        for k in 0..n {
            #[allow(clippy::cast_precision_loss)]
            let t = k as f64 * dt;
            let h = if k + 1 == n { t_end - t } else { dt };
            let half = 0.5 * h;
            let (k1q, k1v, tau) = run.rate(t, &q, &v)?;
            if t >= next_log - tol {
                run.record(t, &q, &v, &tau)?;
                if log_every > 0.0 {
                    next_log = (((t + tol) / log_every).floor() + 1.0) * log_every;
                }
            }
            let (k2q, k2v, _) = run.rate(t + half, &(q + k1q * half), &(v + k1v * half))?;
            let (k3q, k3v, _) = run.rate(t + half, &(q + k2q * half), &(v + k2v * half))?;
            let (k4q, k4v, _) = run.rate(t + h, &(q + k3q * h), &(v + k3v * h))?;
            q = normalized(q + (k1q + (k2q + k3q) * 2.0 + k4q) * (h / 6.0));
            v += (k1v + (k2v + k3v) * 2.0 + k4v) * (h / 6.0);
            SimError::check_finite(t + h, "q", q.as_slice())?;
            SimError::check_finite(t + h, "v", v.as_slice())?;
            run.log.steps += 1;
        }
        let tau = run.tau(t_end, &q, &v)?;
        run.record(t_end, &q, &v, &tau)
    })();
    match result {
        Ok(()) => Ok(run.log),
        Err(error) => Err(SimFailure {
            error,
            log: std::boxed::Box::new(run.log),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::floating::rotation;
    use crate::model::{Dynamics, Mechanism};
    use nalgebra::{Matrix3, Vector3};

    /// One free rigid body, centre of mass at the base origin: `M = diag(m I, I_c)`,
    /// `C v = (ω × m v_b, ω × I_c ω)`, `G = (−m Rᵀ g, 0)`.
    struct Brick {
        m: f64,
        inertia: Matrix3<f64>,
        g: Vector3<f64>,
    }

    impl Mechanism<6, 7> for Brick {
        const NAME: &'static str = "brick";
        const JOINT_NAMES: [&'static str; 6] = ["vx", "vy", "vz", "wx", "wy", "wz"];
        const PARAMETER_NAMES: &'static [&'static str] = &[];
    }

    fn parts(v: &SVector<f64, 6>) -> (Vector3<f64>, Vector3<f64>) {
        (
            v.fixed_rows::<3>(0).into_owned(),
            v.fixed_rows::<3>(3).into_owned(),
        )
    }

    impl Dynamics<6, f64, 7> for Brick {
        fn mass_matrix_into(&self, _q: &SVector<f64, 7>, out: &mut SMatrix<f64, 6, 6>) {
            *out = SMatrix::zeros();
            out.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&(Matrix3::identity() * self.m));
            out.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.inertia);
        }
        fn coriolis_vector_into(
            &self,
            _q: &SVector<f64, 7>,
            v: &SVector<f64, 6>,
            out: &mut SVector<f64, 6>,
        ) {
            let (vb, w) = parts(v);
            let f = w.cross(&vb) * self.m;
            let n = w.cross(&(self.inertia * w));
            *out = SVector::from([f.x, f.y, f.z, n.x, n.y, n.z]);
        }
        fn gravity_into(&self, q: &SVector<f64, 7>, out: &mut SVector<f64, 6>) {
            let f = -(rotation(&[q[3], q[4], q[5], q[6]]).transpose() * self.g) * self.m;
            *out = SVector::from([f.x, f.y, f.z, 0.0, 0.0, 0.0]);
        }
        fn friction_into(&self, _v: &SVector<f64, 6>, out: &mut SVector<f64, 6>) {
            *out = SVector::zeros();
        }
        fn inverse_dynamics_into(
            &self,
            q: &SVector<f64, 7>,
            v: &SVector<f64, 6>,
            vd: &SVector<f64, 6>,
            out: &mut SVector<f64, 6>,
        ) {
            let (mut c, mut g) = (SVector::zeros(), SVector::zeros());
            self.coriolis_vector_into(q, v, &mut c);
            self.gravity_into(q, &mut g);
            *out = self.mass_matrix(q) * vd + c + g;
        }
        fn kinetic_energy(&self, _q: &SVector<f64, 7>, v: &SVector<f64, 6>) -> f64 {
            let (vb, w) = parts(v);
            0.5 * self.m * vb.norm_squared() + 0.5 * w.dot(&(self.inertia * w))
        }
        fn potential_energy(&self, q: &SVector<f64, 7>) -> f64 {
            -self.m * self.g.dot(&Vector3::new(q[0], q[1], q[2]))
        }
    }

    impl ForwardDynamics<6, f64, 7> for Brick {}

    fn brick(m: f64, g: f64) -> Brick {
        Brick {
            m,
            inertia: Matrix3::new(0.3, 0.01, 0.0, 0.01, 0.5, 0.02, 0.0, 0.02, 0.9),
            g: Vector3::new(0.0, 0.0, -g),
        }
    }

    fn start() -> (SVector<f64, 7>, SVector<f64, 6>) {
        (
            SVector::from([0.1, -0.2, 0.3, 0.2, -0.1, 0.3, 0.9]),
            SVector::from([0.4, -0.3, 0.2, 1.5, -2.0, 0.7]),
        )
    }

    /// A tumbling brick (Dzhanibekov-like, all three axes excited) conserves its world
    /// momentum and energy; under gravity `P_z` grows as `m g t` and `T + V` stays.
    #[test]
    fn a_free_brick_conserves_momentum_and_energy() {
        let (q0, v0) = start();
        let opts = FloatingOptions {
            log_every: 0.1,
            ..FloatingOptions::new(1e-3)
        };
        let log = simulate_floating(&brick(2.0, 0.0), q0, v0, 1.0, &opts).unwrap();
        assert_eq!((log.len(), log.steps()), (11, 1000)); // t = 0, 0.1, …, 0.9 and the end
        let (a, b) = (log.rows()[0], log.rows()[log.len() - 1]);
        assert!((b.t - 1.0).abs() < 1e-15);
        assert!((b.momentum.linear - a.momentum.linear).amax() < 1e-12);
        assert!((b.momentum.angular - a.momentum.angular).amax() < 1e-9);
        assert!((b.kinetic - a.kinetic).abs() < 1e-9 * a.kinetic);
        assert!((b.q.fixed_rows::<4>(3).norm() - 1.0).abs() < 1e-15);

        let log = simulate_floating(&brick(2.0, 9.81), q0, v0, 1.0, &opts).unwrap();
        let (a, b) = (log.rows()[0], log.rows()[log.len() - 1]);
        let e = |s: &FloatingSample<6, 7>| s.kinetic + s.potential;
        assert!((e(&b) - e(&a)).abs() < 1e-9 * e(&a).abs());
        let dp = b.momentum.linear - a.momentum.linear;
        assert!((dp - Vector3::new(0.0, 0.0, -2.0 * 9.81)).amax() < 1e-9);
    }

    #[test]
    fn failures_are_errors_with_the_log_kept() {
        let (q0, v0) = start();
        let opts = FloatingOptions::new(1e-3);
        let massless = simulate_floating(&brick(0.0, 9.81), q0, v0, 0.1, &opts).unwrap_err();
        assert_eq!(massless.error, SimError::NotPositiveDefinite { t: 0.0 });
        let mut bad = q0;
        bad[4] = f64::NAN;
        let e = simulate_floating(&brick(1.0, 0.0), bad, v0, 0.1, &opts).unwrap_err();
        assert!(matches!(e.error, SimError::NonFinite { index: 4, .. }));
        let mut zero = q0;
        zero.fixed_rows_mut::<4>(3).fill(0.0);
        let e = simulate_floating(&brick(1.0, 0.0), zero, v0, 0.1, &opts).unwrap_err();
        assert!(matches!(e.error, SimError::NonFinite { t, .. } if t == 0.0));
        // A velocity that overflows: the run stops at a finite time with what it logged.
        let fast = SVector::from([0.0, 0.0, 0.0, 1e150, 1e150, 0.0]);
        let e = simulate_floating(&brick(1.0, 0.0), q0, fast, 0.1, &opts).unwrap_err();
        assert!(matches!(e.error, SimError::NonFinite { .. }), "{e}");
        assert_eq!(
            simulate_floating(&brick(1.0, 0.0), q0, v0, 0.1, &FloatingOptions::new(0.0))
                .unwrap_err()
                .error,
            SimError::InvalidStep { dt: 0.0 }
        );
    }

    #[test]
    fn csv_has_one_named_column_per_value() {
        let (q0, v0) = start();
        let log = simulate_floating(&brick(1.0, 9.81), q0, v0, 0.01, &FloatingOptions::new(5e-3))
            .unwrap();
        let csv = log.to_csv_string();
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(header.len(), 1 + 7 + 12 + 8);
        assert_eq!(
            (header[1], header[7], header[8], header[14], header[20], header[27]),
            ("px", "qw", "vx", "tau_fx", "T", "Lz")
        );
        assert_eq!(lines.count(), log.len());
    }
}
