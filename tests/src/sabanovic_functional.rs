//! The functional-relationship task (13) beyond the bilateral case: two separate 1-DOF devices,
//! a rotary one (`q1` \[rad\]) and a linear one (`q2` \[m\]), kept in a nonlinear relation by
//! control alone, an "electronic cam": the slider follows `r sin q1` while the rotary device
//! follows `θ_ref(t)`,
//! ```text
//! ξ(q, t) = [q2 − r sin q1 ; q1 − θ_ref(t)],   Ψ = ∂ξ/∂q = [[−r cos q1, 1], [1, 0]]
//! ξ̈ = Ψ q̈ + Ψ̇ q̇ − [0; θ̈_ref] = M_ξ⁻¹ (f_ξ − f_ξ^dis),   M_ξ⁻¹ = Ψ A_n⁻¹ Ψᵀ,   τ = Ψᵀ f_ξ
//! ```
//! (`det Ψ = −1`: ξ = 0 has the unique solution `q1 = θ_ref`, `q2 = r sin θ_ref`, as (13)
//! requires, and `M_ξ` depends on `q1`). The controller is the constraint task of the runtime
//! (`ProjectedTask` with `Φ_q = Ψ`, the observer on `M_ξ`), told only the nominal inertias
//! `A_n = diag(a_n1, a_n2)`; the devices are heavier, have friction, and the slider carries an
//! unknown spring load. Values \[R\]: the paper gives the structure only.

use crate::bilateral::Device;
use crate::sabanovic::ContactError;
use iqv_runtime::control::{ControlError, Index};
use iqv_runtime::nalgebra::{Matrix2, Vector2};
use iqv_runtime::smc::{Convergence, Discretization, Observer, ProjectedTask, SlidingLaw};
use std::f64::consts::PI;

/// The experiment's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FunctionalSetup {
    /// The rotary device (inertia in kg m², friction in N m) and the linear one (kg, N).
    pub rotary: Device,
    pub linear: Device,
    /// Nominal inertias `a_n1` \[kg m²\], `a_n2` \[kg\].
    pub nominal: Vector2<f64>,
    /// Cam radius `r` \[m\].
    pub radius: f64,
    /// The slider's unknown spring load `k (q2 − q2_0)` \[N/m\], and a step force on it \[N\] from
    /// `t_step`.
    pub load_stiffness: f64,
    pub step: f64,
    pub t_step: f64,
    pub c: f64,
    pub rho: f64,
    pub l: f64,
    pub sample: f64,
    pub substeps: usize,
    pub t_end: f64,
}

impl Default for FunctionalSetup {
    fn default() -> Self {
        FunctionalSetup {
            rotary: Device {
                mass: 0.012,
                viscous: 0.01,
                coulomb: 0.02,
                v0: 0.01,
            },
            linear: Device {
                mass: 0.9,
                viscous: 2.0,
                coulomb: 1.0,
                v0: 5e-3,
            },
            nominal: Vector2::new(0.01, 0.7),
            radius: 0.05,
            load_stiffness: 200.0,
            step: 3.0,
            t_step: 2.0,
            c: 30.0,
            rho: 60.0,
            l: 500.0,
            sample: 5e-4,
            substeps: 4,
            t_end: 4.0,
        }
    }
}

impl FunctionalSetup {
    /// `θ_ref(t) = π (t − sin(2t)/2)`: from rest, then about half a turn per second.
    pub fn theta_ref(&self, t: f64) -> (f64, f64) {
        (
            PI * (t - (2.0 * t).sin() / 2.0),
            PI * (1.0 - (2.0 * t).cos()),
        )
    }

    /// `ξ(q, t)` and `ξ̇`.
    pub fn xi(&self, t: f64, q: &Vector2<f64>, qd: &Vector2<f64>) -> (Vector2<f64>, Vector2<f64>) {
        let (th, thd) = self.theta_ref(t);
        let (s, c) = q[0].sin_cos();
        (
            Vector2::new(q[1] - self.radius * s, q[0] - th),
            Vector2::new(qd[1] - self.radius * c * qd[0], qd[0] - thd),
        )
    }

    /// `Ψ = ∂ξ/∂q`.
    pub fn jacobian(&self, q: &Vector2<f64>) -> Matrix2<f64> {
        Matrix2::new(-self.radius * q[0].cos(), 1.0, 1.0, 0.0)
    }

    fn rate(&self, t: f64, s: &[f64; 4], tau: &Vector2<f64>) -> [f64; 4] {
        let load = self.load_stiffness * s[2] + if t >= self.t_step { self.step } else { 0.0 };
        [
            s[1],
            (tau[0] - self.rotary.friction(s[1])) / self.rotary.mass,
            s[3],
            (tau[1] - load - self.linear.friction(s[3])) / self.linear.mass,
        ]
    }
}

/// One run, sampled at the controller's rate.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FunctionalRun {
    pub t: Vec<f64>,
    pub q: Vec<[f64; 2]>,
    /// `ξ` from the plant's `q` (the relation error and the rotary tracking error).
    pub xi: Vec<[f64; 2]>,
    pub tau: Vec<[f64; 2]>,
}

impl FunctionalRun {
    /// Largest `|ξ_i|` after `t0`.
    pub fn xi_band(&self, t0: f64) -> [f64; 2] {
        let mut b = [0.0f64; 2];
        for (t, x) in self.t.iter().zip(&self.xi) {
            if *t >= t0 {
                b[0] = b[0].max(x[0].abs());
                b[1] = b[1].max(x[1].abs());
            }
        }
        b
    }
}

/// Runs the task from rest at `q = (0.3, 0)` (off the relation: `ξ(0) = (−r sin 0.3, 0.3)`).
pub fn run(setup: &FunctionalSetup) -> Result<FunctionalRun, ContactError> {
    let mut task = ProjectedTask::<2, 2>::new(
        Vector2::repeat(setup.c),
        SlidingLaw::new(Convergence::Linear { rho: setup.rho })?,
        Observer::new(Vector2::repeat(setup.l), Discretization::ZeroOrderHold)?,
    )?;
    let a_n = Matrix2::from_diagonal(&setup.nominal);
    let mut s = [0.3, 0.0, 0.0, 0.0];
    let steps = (setup.t_end / setup.sample).round() as usize;
    let h = setup.sample / setup.substeps as f64;
    let mut out = FunctionalRun::default();
    for k in 0..=steps {
        let t = k as f64 * setup.sample;
        let (q, qd) = (Vector2::new(s[0], s[2]), Vector2::new(s[1], s[3]));
        let (xi, xid) = setup.xi(t, &q, &qd);
        let dt = if k == 0 { 0.0 } else { setup.sample };
        let (tau, _) = task.step(dt, &a_n, &setup.jacobian(&q), &xi, &xid, &Vector2::zeros())?;
        out.t.push(t);
        out.q.push([q[0], q[1]]);
        out.xi.push([xi[0], xi[1]]);
        out.tau.push([tau[0], tau[1]]);
        for j in 0..setup.substeps {
            let tj = t + j as f64 * h;
            let add = |a: &[f64; 4], b: &[f64; 4], w: f64| -> [f64; 4] {
                [
                    a[0] + w * b[0],
                    a[1] + w * b[1],
                    a[2] + w * b[2],
                    a[3] + w * b[3],
                ]
            };
            let k1 = setup.rate(tj, &s, &tau);
            let k2 = setup.rate(tj + h / 2.0, &add(&s, &k1, h / 2.0), &tau);
            let k3 = setup.rate(tj + h / 2.0, &add(&s, &k2, h / 2.0), &tau);
            let k4 = setup.rate(tj + h, &add(&s, &k3, h), &tau);
            for i in 0..4 {
                s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        if let Some(i) = s.iter().position(|v| !v.is_finite()) {
            return Err(ControlError::NonFiniteValue {
                quantity: "simulated device state",
                index: Index::Row(i),
                value: s[i],
            }
            .into());
        }
    }
    Ok(out)
}
