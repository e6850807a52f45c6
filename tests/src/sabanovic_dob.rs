//! The disturbance-observer alternative next to the equivalent-control observer (Šabanović &
//! Uzunović, the remark under (13) and ref. \[22\]; `iqv_runtime::smc::dob`), on one task and one
//! disturbance: the contact arm's tip follows a fast circle in free motion (the obstacle moved
//! out of reach), the plant heavier than nominal with joint friction, and a 5 N step force
//! pushes the tip along y from `t_step` on. Three controllers, same `C`, `ρ` and observer
//! bandwidth `l`:
//!
//! * EC: the equivalent-control observer (6) with (20), `f = f̂_eq − ρM_nσ` (ZOH-exact, as in
//!   the contact experiment);
//! * DOB: the disturbance observer on the task velocity, `f = f̂_dis + M_n(ẍ_ref − Cė) − ρM_nσ`
//!   (filtered difference, see the runtime module for why);
//! * DOB without ẍ_ref: the same, with the reference acceleration unknown (0).
//!
//! Values \[R\]: the paper compares the two only in words.

use crate::sabanovic::{ContactError, ContactPlant, ContactSetup};
use iqv_models::planar2_contact::Planar2Contact;
use iqv_runtime::nalgebra::{SVector, Vector2};
use iqv_runtime::smc::{
    Convergence, Discretization, DobTask, Observer, OperationalTask, SlidingLaw,
};
use iqv_runtime::{Dynamics, TaskMap};
use std::f64::consts::PI;

/// Which observer structure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Estimator {
    EquivalentControl,
    Dob,
    /// The DOB with `ẍ_ref = 0` (the reference acceleration not available).
    DobWithoutAccel,
}

impl Estimator {
    pub const ALL: [Estimator; 3] = [
        Estimator::EquivalentControl,
        Estimator::Dob,
        Estimator::DobWithoutAccel,
    ];

    pub fn label(self) -> &'static str {
        match self {
            Estimator::EquivalentControl => "equivalent-control observer",
            Estimator::Dob => "disturbance observer",
            Estimator::DobWithoutAccel => "disturbance observer, ẍ_ref unknown",
        }
    }
}

/// The comparison's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DobSetup {
    /// The plant, gains and sample time (its obstacle is moved out of reach).
    pub arm: ContactSetup,
    /// Reference circle radius \[m\] and period \[s\] (centre `arm.ref_centre`).
    pub radius: f64,
    pub period: f64,
    /// The step force on the tip \[N\] (base y) and when it starts \[s\].
    pub step: f64,
    pub t_step: f64,
    pub t_end: f64,
}

impl Default for DobSetup {
    fn default() -> Self {
        let mut arm = ContactSetup::default();
        arm.obstacle.centre = Vector2::new(5.0, 5.0);
        DobSetup {
            arm,
            radius: 0.1,
            period: 1.0,
            step: 5.0,
            t_step: 1.5,
            t_end: 3.0,
        }
    }
}

impl DobSetup {
    /// Reference position, velocity and acceleration at `t`.
    pub fn reference(&self, t: f64) -> [Vector2<f64>; 3] {
        let w = 2.0 * PI / self.period;
        let (s, c) = (PI + w * t).sin_cos();
        let r = self.radius;
        [
            self.arm.ref_centre + Vector2::new(c, s) * r,
            Vector2::new(-s, c) * (r * w),
            Vector2::new(-c, -s) * (r * w * w),
        ]
    }
}

/// One run: time, tracking error, the tip force and the disturbance estimate's y-component.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DobRun {
    pub t: Vec<f64>,
    /// `‖x − x_ref‖` \[m\].
    pub error: Vec<f64>,
    /// Task force `f` (base x, y) \[N\].
    pub force: Vec<[f64; 2]>,
}

/// What the report and the tests compare.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DobSummary {
    /// RMS of `‖e‖` over `[0.5 s, t_step)` (tracking, no step) \[m\].
    pub tracking_rms: f64,
    /// Largest `‖e‖` over `[t_step, t_step + 0.3 s]` (the step's transient) \[m\].
    pub step_peak: f64,
    /// RMS of `‖e‖` over the last 1 s (tracking with the step force on) \[m\].
    pub loaded_rms: f64,
    /// Total variation of the task force per second over `[0.5 s, t_end]` \[N/s\] (smoothness).
    pub force_variation: f64,
}

/// Runs the task under `which`.
pub fn run(setup: &DobSetup, which: Estimator) -> Result<DobRun, ContactError> {
    let a = &setup.arm;
    let nominal = Planar2Contact::default();
    let law = SlidingLaw::new(Convergence::Linear { rho: a.rho })?;
    let mut ec = OperationalTask::<2, 2>::new(
        Vector2::repeat(a.c),
        law,
        Observer::new(Vector2::repeat(a.observer), Discretization::ZeroOrderHold)?,
    )?;
    let mut dob = DobTask::<2, 2>::new(
        Vector2::repeat(a.c),
        law,
        Observer::new(
            Vector2::repeat(a.observer),
            Discretization::FilteredDifference,
        )?,
    )?;
    let mut plant = ContactPlant::at_rest(a, setup.reference(0.0)[0]);
    let steps = (setup.t_end / a.sample).round() as usize;
    let mut out = DobRun::default();
    for k in 0..=steps {
        let t = k as f64 * a.sample;
        let (x, xd, j) = plant.tip();
        let [xr, xrd, xrdd] = setup.reference(t);
        let a_n = nominal.mass_matrix(&plant.q);
        let dt = if k == 0 { 0.0 } else { a.sample };
        let (e, ed) = (x - xr, xd - xrd);
        let zero = SVector::zeros();
        let tau = match which {
            Estimator::EquivalentControl => ec.step(dt, &a_n, &j, &e, &ed, &zero)?.0,
            Estimator::Dob | Estimator::DobWithoutAccel => {
                let acc = if which == Estimator::Dob {
                    xrdd
                } else {
                    Vector2::zeros()
                };
                dob.step(dt, &a_n, &j, &e, &ed, &xd, &acc, &zero)?
            }
        };
        let f = match which {
            Estimator::EquivalentControl => ec.last().force,
            _ => dob.last().force,
        };
        out.t.push(t);
        out.error.push(e.norm());
        out.force.push([f[0], f[1]]);
        if k < steps {
            // The step force acts on the tip; the controller is not told.
            let push = if t >= setup.t_step {
                Vector2::new(0.0, setup.step)
            } else {
                Vector2::zeros()
            };
            let model = plant.model.tip();
            let jt = model.jacobian(&plant.q).transpose();
            plant.advance(&(tau + jt * push))?;
        }
    }
    Ok(out)
}

/// The summary of a run (see [`DobSummary`]).
pub fn summarize(setup: &DobSetup, r: &DobRun) -> DobSummary {
    let rms = |lo: f64, hi: f64| {
        let v: Vec<f64> =
            r.t.iter()
                .zip(&r.error)
                .filter(|(t, _)| **t >= lo && **t < hi)
                .map(|(_, e)| e * e)
                .collect();
        (v.iter().sum::<f64>() / v.len().max(1) as f64).sqrt()
    };
    let peak =
        r.t.iter()
            .zip(&r.error)
            .filter(|(t, _)| **t >= setup.t_step && **t <= setup.t_step + 0.3)
            .fold(0.0f64, |m, (_, e)| m.max(*e));
    let mut tv = 0.0;
    for i in 1..r.t.len() {
        if r.t[i] >= 0.5 {
            let (a, b) = (r.force[i - 1], r.force[i]);
            tv += (b[0] - a[0]).abs() + (b[1] - a[1]).abs();
        }
    }
    DobSummary {
        tracking_rms: rms(0.5, setup.t_step),
        step_peak: peak,
        loaded_rms: rms(setup.t_end - 1.0, setup.t_end + 1.0),
        force_variation: tv / (setup.t_end - 0.5),
    }
}
