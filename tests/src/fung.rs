//! Fung & Chang's slider-crank experiment (§4.1; mechanisms.md §2, §6, §7) on the generated
//! first-principles model `models/slider_crank.yaml`, in the standard sign convention
//! (λ_d = −15 is the chapter's 15).
//!
//! Set-up: θ(0) = 4.712 rad, φ(0) from Φ = 0, rest; set-point θ_d = 5.76 rad; Λ = 5, α = 1,
//! K = 1 (not given in the chapter), Q_A = 0; sampled-data control (torque held over each
//! 0.2 ms RK4 step); horizon 2 s.

use iqv_models::slider_crank::SliderCrank;
use iqv_runtime::constrained::{
    constraint_forces, forward_dynamics, rk4_step, solve_dependent, Baumgarte,
};
use iqv_runtime::control::fung::{Actuation, FungController, FungGains, Switching};
use iqv_runtime::control::ControlError;
use iqv_runtime::nalgebra::{SVector, Vector1, Vector2};
use iqv_runtime::trajectory::SetPoint;
use iqv_runtime::Constraints;

/// A sampled run: time series of the quantities the chapter plots.
#[derive(Debug, Default)]
pub struct FungRun {
    pub t: Vec<f64>,
    pub theta: Vec<f64>,
    pub phi: Vec<f64>,
    pub x_b: Vec<f64>,
    /// Generalized forces on φ and θ (standard sign).
    pub u: Vec<[f64; 2]>,
    pub s1: Vec<f64>,
    /// The controller's multiplier λ (its prediction from its model), standard sign.
    pub lambda: Vec<f64>,
    /// The plant's multiplier: the KKT solve of the simulated mechanism under the applied
    /// input at the logged instant, standard sign. The claims are judged on this one.
    pub lambda_plant: Vec<f64>,
    /// The chapter's constraint forces f1 = l cosφ λ_paper, f2 = −r cosθ λ_paper, from the
    /// plant's λ.
    pub f: Vec<[f64; 2]>,
    /// Largest |Φ| along the run (drift monitor).
    pub max_drift: f64,
}

impl FungRun {
    /// First time after which |θ − θ_d| stays within `fraction·|e(0)|`.
    pub fn band_time(&self, theta_d: f64, fraction: f64) -> Option<f64> {
        let e0 = (self.theta[0] - theta_d).abs();
        let last_out = self
            .theta
            .iter()
            .rposition(|th| (th - theta_d).abs() > fraction * e0)?;
        self.t.get(last_out + 1).copied()
    }

    /// Mean of a series over the last `window` seconds.
    pub fn tail_mean(&self, v: &[f64], window: f64) -> f64 {
        let t_end = self.t.last().copied().unwrap_or(0.0);
        let xs: Vec<f64> = self
            .t
            .iter()
            .zip(v)
            .filter(|(t, _)| **t >= t_end - window)
            .map(|(_, x)| *x)
            .collect();
        xs.iter().sum::<f64>() / xs.len().max(1) as f64
    }
}

pub const THETA0: f64 = 4.712;
pub const THETA_D: f64 = 5.76;

/// Runs the slider-crank force/motion controller.
pub fn slider_crank(
    actuation: Actuation,
    switch: Switching,
    k: f64,
) -> Result<FungRun, ControlError> {
    let m = SliderCrank::default();
    let gains = FungGains {
        slope: Vector1::new(5.0),
        alpha: 1.0,
        k,
        lambda_d: Vector1::new(-15.0),
    };
    let mut ctl =
        FungController::<2, 1, 1, _, _>::new(&m, SetPoint::new(Vector1::new(THETA_D)), gains);
    ctl.switching = switch;
    ctl.actuation = actuation;
    let mut q = solve_dependent::<2, 1, _>(&m, &Vector2::new(-0.3, THETA0), 1e-14, 50)?;
    let mut qd = Vector2::zeros();
    let (dt, steps, every) = (2e-4, 10_000, 10);
    let mut run = FungRun::default();
    let stab = Baumgarte {
        alpha: 20.0,
        beta: 20.0,
    };
    for i in 0..=steps {
        let t = i as f64 * dt;
        let step = ctl.step(t, &q, &qd, &SVector::zeros())?;
        if i % every == 0 {
            let lam = step.lambda[0];
            let plant = forward_dynamics::<2, 1, _>(&m, &q, &qd, &step.u, stab)?.lambda;
            run.t.push(t);
            run.phi.push(q[0]);
            run.theta.push(q[1]);
            run.x_b.push(m.x_b(&q));
            run.u.push([step.u[0], step.u[1]]);
            run.s1.push(step.s1[0]);
            run.lambda.push(lam);
            run.lambda_plant.push(plant[0]);
            // The chapter reports Φ_Qᵀλ_std = −F (its f1 = l cosφ λ_paper, f2 = −r cosθ λ_paper).
            let f = -constraint_forces::<2, 1, _>(&m, &q, &plant);
            run.f.push([f[0], f[1]]);
        }
        run.max_drift = run.max_drift.max(m.constraint(&q)[0].abs());
        if i < steps {
            (q, qd) = rk4_step::<2, 1, _>(&m, &q, &qd, &step.u, dt, stab)?;
        }
    }
    Ok(run)
}

/// Applied generalized forces `Q_A(Q, Q̇)`.
pub type AppliedForces<'a, const N: usize> =
    &'a dyn Fn(&SVector<f64, N>, &SVector<f64, N>) -> SVector<f64, N>;

/// A run of any one-DOF-independent mechanism under the force/motion law.
#[derive(Debug, Default)]
pub struct MechRun<const N: usize, const K: usize> {
    pub t: Vec<f64>,
    pub q: Vec<SVector<f64, N>>,
    pub qd: Vec<SVector<f64, N>>,
    pub u: Vec<SVector<f64, N>>,
    /// The controller's multipliers (its model's prediction).
    pub lambda: Vec<SVector<f64, K>>,
    /// The plant's multipliers: the simulated mechanism's KKT solve under `u + Q_A`.
    pub lambda_plant: Vec<SVector<f64, K>>,
    pub s1: Vec<f64>,
    pub max_drift: f64,
}

impl<const N: usize, const K: usize> MechRun<N, K> {
    /// The independent coordinate (index `i`) over time.
    pub fn coordinate(&self, i: usize) -> Vec<f64> {
        self.q.iter().map(|q| q[i]).collect()
    }

    /// First time after which |x − target| stays within `fraction·|x(0) − target|`.
    pub fn band_time(&self, x: &[f64], target: f64, fraction: f64) -> Option<f64> {
        let e0 = (x[0] - target).abs();
        let last_out = x.iter().rposition(|v| (v - target).abs() > fraction * e0)?;
        self.t.get(last_out + 1).copied()
    }
}

/// The force/motion law on a mechanism with one independent coordinate: start at `q_guess`
/// (dependent coordinates solved from Φ = 0), at rest; set-point `target`; applied forces `q_a`.
#[allow(clippy::too_many_arguments)]
pub fn run_mechanism<const N: usize, const K: usize, M>(
    model: &M,
    q_guess: SVector<f64, N>,
    target: f64,
    q_a: AppliedForces<'_, N>,
    actuation: Actuation,
    switch: Switching,
    lambda_d: SVector<f64, K>,
    t_end: f64,
) -> Result<MechRun<N, K>, ControlError>
where
    M: iqv_runtime::Dynamics<N>
        + iqv_runtime::CoriolisMatrix<N>
        + Constraints<N, K>
        + iqv_runtime::ReducedMap<N, 1>,
{
    let gains = FungGains {
        slope: Vector1::new(5.0),
        alpha: 1.0,
        k: 1.0,
        lambda_d,
    };
    let mut ctl =
        FungController::<N, K, 1, _, _>::new(model, SetPoint::new(Vector1::new(target)), gains);
    ctl.switching = switch;
    ctl.actuation = actuation;
    let mut q = solve_dependent::<N, K, _>(model, &q_guess, 1e-14, 50)?;
    let mut qd = SVector::<f64, N>::zeros();
    let dt = 2e-4;
    let steps = (t_end / dt).round() as usize;
    let mut run = MechRun::default();
    let stab = Baumgarte {
        alpha: 20.0,
        beta: 20.0,
    };
    for i in 0..=steps {
        let t = i as f64 * dt;
        let qa = q_a(&q, &qd);
        let step = ctl.step(t, &q, &qd, &qa)?;
        if i % 10 == 0 {
            let plant = forward_dynamics::<N, K, _>(model, &q, &qd, &(step.u + qa), stab)?;
            run.lambda_plant.push(plant.lambda);
            run.t.push(t);
            run.q.push(q);
            run.qd.push(qd);
            run.u.push(step.u);
            run.lambda.push(step.lambda);
            run.s1.push(step.s1[0]);
        }
        run.max_drift = run.max_drift.max(model.constraint(&q).amax());
        if i < steps {
            (q, qd) = rk4_step::<N, K, _>(model, &q, &qd, &(step.u + qa), dt, stab)?;
        }
    }
    Ok(run)
}

/// The quick-return experiment: θ from π to 4.712 rad, λ_d = (−15, −15) (the chapter's 15).
pub fn quick_return() -> Result<MechRun<3, 2>, ControlError> {
    let m = iqv_models::quick_return::QuickReturn::default();
    run_mechanism::<3, 2, _>(
        &m,
        SVector::from([0.0, 0.0, std::f64::consts::PI]),
        4.712,
        &|_, _| SVector::zeros(),
        Actuation::AllCoordinates,
        Switching::Sign,
        Vector2::new(-15.0, -15.0),
        2.0,
    )
}

/// Joint friction for the toggle study (\[R\]): viscous 0.02 N·m·s on the crank and Coulomb
/// friction μ m_B g = 0.49 N on slider B (smoothed by tanh over 1 mm/s), mapped through ∂x_B/∂Q.
pub fn toggle_friction(
    m: &iqv_models::toggle::Toggle,
    q: &SVector<f64, 3>,
    qd: &SVector<f64, 3>,
) -> SVector<f64, 3> {
    let jb = SVector::<f64, 3>::from_fn(|k, _| {
        let mut e = SVector::<f64, 3>::zeros();
        e[k] = 1.0;
        m.x_b_rate(q, &e)
    });
    let fb = -0.1 * 0.5 * 9.81 * (jb.dot(qd) / 1e-3).tanh();
    jb * fb + SVector::from([0.0, 0.0, -0.02 * qd[2]])
}

/// The toggle experiment without and with joint friction: θ1 from 4.712 to 5.76 rad.
pub fn toggle() -> Result<[MechRun<3, 2>; 2], ControlError> {
    let m = iqv_models::toggle::Toggle::default();
    let guess = SVector::from([1.1, -0.7, 4.712]);
    let run = |with: bool| {
        let fric = |q: &SVector<f64, 3>, qd: &SVector<f64, 3>| toggle_friction(&m, q, qd);
        let none = |_: &SVector<f64, 3>, _: &SVector<f64, 3>| SVector::zeros();
        let f: AppliedForces<'_, 3> = if with { &fric } else { &none };
        run_mechanism::<3, 2, _>(
            &m,
            guess,
            5.76,
            f,
            Actuation::AllCoordinates,
            Switching::Sign,
            Vector2::new(-15.0, -15.0),
            2.0,
        )
    };
    Ok([run(false)?, run(true)?])
}
