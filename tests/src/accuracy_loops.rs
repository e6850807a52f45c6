//! The closed loops of the accuracy study (issue 15, I8): a controller running on the `f32`
//! model against the same controller on the `f64` model, each sampled at 1 kHz (zero-order
//! hold) on the same `f64` plant. What is reported is each loop's tracking error and how far
//! the two runs drift apart.

use iqv_runtime::constrained::{rk4_step, solve_dependent, Baumgarte};
use iqv_runtime::control::fung::{FungController, FungGains};
use iqv_runtime::control::gains::Design;
use iqv_runtime::control::joint::{GvcWeighting, JointController, Law};
use iqv_runtime::control::{ControlError, Controller};
use iqv_runtime::forward::ForwardDynamics;
use iqv_runtime::nalgebra::{SVector, Vector1, Vector2};
use iqv_runtime::sim::{simulate_rk4, Plant};
use iqv_runtime::smc::{
    ConfigurationController, ConfigurationTask, Convergence, Discretization, Observer, SlidingLaw,
};
use iqv_runtime::trajectory::{Quintic, SetPoint, Trajectory};
use iqv_runtime::{CoriolisMatrix, Dynamics, Factorizations, MassMatrixDot, Real};

/// The sample time of every loop.
pub const DT: f64 = 1e-3;
/// Errors are measured after the initial error has decayed.
pub const SETTLE: f64 = 0.3;
/// The slider-crank's set-point move takes ≈ 0.8 s: its error is measured from here on.
pub const FUNG_SETTLE: f64 = 1.0;
/// The initial error of the joint loops in every joint (rad).
pub const Q0_OFFSET: f64 = 0.02;

/// One loop in both scalars: max and RMS tracking error of each after [`SETTLE`], and the
/// largest distance between the two runs' coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopRow {
    pub name: String,
    pub max64: f64,
    pub rms64: f64,
    pub max32: f64,
    pub rms32: f64,
    pub apart: f64,
}

/// Max and RMS of the errors `e` sampled at `t`, from `from` on.
fn tracking(t: &[f64], e: &[f64], from: f64) -> (f64, f64) {
    let (mut max, mut sum, mut n) = (0.0_f64, 0.0, 0.0);
    for (t, e) in t.iter().zip(e) {
        if *t >= from {
            max = max.max(e.abs());
            sum += e * e;
            n += 1.0;
        }
    }
    (max, (sum / f64::max(n, 1.0)).sqrt())
}

/// Runs `c64` and `c32` on `plant` from `q0` for `horizon` s; the error is `‖q − q_ref‖∞`.
fn both<const N: usize, P, C64, C32, T>(
    name: String,
    plant: &P,
    mut c64: C64,
    mut c32: C32,
    traj: &T,
    q0: SVector<f64, N>,
    horizon: f64,
) -> Result<LoopRow, String>
where
    P: ForwardDynamics<N>,
    C64: Controller<N>,
    C32: Controller<N>,
    T: Trajectory<N>,
{
    let plant = Plant::new(plant);
    let z = SVector::zeros();
    let a = simulate_rk4(&plant, &mut c64, q0, z, horizon, DT, 0.0).map_err(|e| e.to_string())?;
    let b = simulate_rk4(&plant, &mut c32, q0, z, horizon, DT, 0.0).map_err(|e| e.to_string())?;
    let err = |log: &iqv_runtime::sim::Log| -> Vec<f64> {
        (0..log.len())
            .map(|i| {
                (traj.sample(log.t()[i]).q - log.q::<N>(i).unwrap_or_else(SVector::zeros)).amax()
            })
            .collect()
    };
    let (ea, eb) = (err(&a), err(&b));
    let (max64, rms64) = tracking(a.t(), &ea, SETTLE);
    let (max32, rms32) = tracking(b.t(), &eb, SETTLE);
    let apart = (0..a.len().min(b.len()))
        .map(|i| {
            (a.q::<N>(i).unwrap_or_else(SVector::zeros)
                - b.q::<N>(i).unwrap_or_else(SVector::zeros))
            .amax()
        })
        .fold(0.0, f64::max);
    Ok(LoopRow {
        name,
        max64,
        rms64,
        max32,
        rms32,
        apart,
    })
}

/// A joint-space law with the gains of `Design::for_sample_time(DT)` tracking a quintic move
/// of `move_time` s, from [`Q0_OFFSET`] off the reference, for `move_time + 0.5` s.
pub fn joint_loop<const N: usize, A, B>(
    a: &A,
    b: &B,
    law: Law,
    start: [f64; N],
    goal: [f64; N],
    move_time: f64,
) -> Result<LoopRow, String>
where
    A: ForwardDynamics<N> + CoriolisMatrix<N> + MassMatrixDot<N> + Factorizations<N>,
    B: Dynamics<N, f32> + CoriolisMatrix<N, f32> + MassMatrixDot<N, f32> + Factorizations<N, f32>,
{
    // The start on the f32 grid, so both controllers design their gains at the same q.
    let start = SVector::from(start).map(f32::of).map(Real::wide);
    let traj = Quintic::new(start, SVector::from(goal), move_time).map_err(|e| e.to_string())?;
    let design = Design::for_sample_time(DT);
    let e = |e: ControlError| e.to_string();
    let c64 = JointController::from_design(a, traj, law, &start, &design, None).map_err(e)?;
    let c32 = JointController::from_design(b, traj, law, &start.map(f32::of), &design, None)
        .map_err(e)?;
    let label = match law {
        Law::Gvc(GvcWeighting::R1) => "GVC R1".to_string(),
        other => format!("{other:?}").to_uppercase(),
    };
    both(
        format!("{} {label}", A::NAME),
        a,
        c64,
        c32,
        &traj,
        start + SVector::repeat(Q0_OFFSET),
        move_time + 0.5,
    )
}

/// The configuration task of `smc` (the equivalent-control observer, ZOH discretization, the
/// linear sliding law) on the Yasukawa arm, with the gains of its doc example, tracking a
/// quintic that starts 0.1 rad off the initial state.
pub fn observer_loop() -> Result<LoopRow, String> {
    use iqv_models::f32::yasukawa::Yasukawa as Y32;
    use iqv_models::yasukawa::Yasukawa;
    fn task<S: Real>() -> Result<ConfigurationTask<3, S>, String> {
        let e = |e: iqv_runtime::smc::InvalidGain| e.to_string();
        ConfigurationTask::new(
            SVector::repeat(S::of(10.0)),
            SlidingLaw::new(Convergence::Linear { rho: S::of(25.0) }).map_err(e)?,
            Observer::new(SVector::repeat(S::of(200.0)), Discretization::ZeroOrderHold)
                .map_err(e)?,
        )
        .map_err(e)
    }
    let (a, b) = (Yasukawa::default(), Y32::default());
    let q0 = SVector::from([0.0, 0.3, 0.8]);
    let traj = Quintic::new(
        q0 + SVector::repeat(0.1),
        SVector::from([0.9, -0.2, 1.4]),
        1.5,
    )
    .map_err(|e| e.to_string())?;
    let c64 = ConfigurationController::new(&a, traj, task::<f64>()?);
    let c32 = ConfigurationController::new(&b, traj, task::<f32>()?);
    both(
        "yasukawa smc configuration".to_string(),
        &a,
        c64,
        c32,
        &traj,
        q0,
        2.0,
    )
}

/// The input `u(t, Q, Q̇)` of one of the two crank controllers.
type CrankLaw<'a> =
    dyn FnMut(f64, &Vector2<f64>, &Vector2<f64>) -> Result<Vector2<f64>, ControlError> + 'a;
/// The sample times and coordinates of a crank run.
type CrankRun = (Vec<f64>, Vec<Vector2<f64>>);

/// Fung & Chang's law on the slider-crank (the set-up of [`crate::fung`], all coordinates
/// actuated, `sgn` switching) sampled at 1 kHz: the input is held over five 0.2 ms RK4 steps
/// of the constrained `f64` plant. The error is the crank angle's, `θ − θ_d`.
pub fn fung_loop() -> Result<LoopRow, String> {
    use crate::fung::{THETA0, THETA_D};
    use iqv_models::f32::slider_crank::SliderCrank as S32;
    use iqv_models::slider_crank::SliderCrank;
    let (a, b) = (SliderCrank::default(), S32::default());
    let gains = FungGains {
        slope: Vector1::new(5.0),
        alpha: 1.0,
        k: 1.0,
        lambda_d: Vector1::new(-15.0),
    };
    let target = SetPoint::new(Vector1::new(THETA_D));
    let c64 = FungController::<2, 1, 1, _, _>::new(&a, target, gains);
    let c32 = FungController::<2, 1, 1, _, _, f32>::new(&b, target, gains.cast::<f32>());
    let stab = Baumgarte {
        alpha: 20.0,
        beta: 20.0,
    };
    let e = |e: ControlError| e.to_string();
    let q0 = solve_dependent::<2, 1, _>(&a, &Vector2::new(-0.3, THETA0), 1e-14, 50).map_err(e)?;
    let q0 = q0.map(f32::of).map(Real::wide);
    let (samples, sub) = (2000, 5);
    let run = |u_of: &mut CrankLaw<'_>| -> Result<CrankRun, ControlError> {
        let (mut q, mut qd) = (q0, Vector2::zeros());
        let (mut t_log, mut q_log) = (Vec::new(), Vec::new());
        for i in 0..=samples {
            let t = i as f64 * DT;
            t_log.push(t);
            q_log.push(q);
            if i == samples {
                break;
            }
            let u = u_of(t, &q, &qd)?;
            for _ in 0..sub {
                (q, qd) = rk4_step::<2, 1, _>(&a, &q, &qd, &u, DT / sub as f64, stab)?;
            }
        }
        Ok((t_log, q_log))
    };
    let (ta, qa) = run(&mut |t, q, qd| Ok(c64.step(t, q, qd, &SVector::zeros())?.u)).map_err(e)?;
    let (tb, qb) = run(&mut |t, q, qd| {
        let s = c32.step(t, &q.map(f32::of), &qd.map(f32::of), &SVector::zeros())?;
        Ok(s.u.map(Real::wide))
    })
    .map_err(e)?;
    let err = |q: &[Vector2<f64>]| q.iter().map(|q| q[1] - THETA_D).collect::<Vec<_>>();
    // The set-point move takes ≈ 0.8 s: the error is measured once the crank is in its band.
    let (max64, rms64) = tracking(&ta, &err(&qa), FUNG_SETTLE);
    let (max32, rms32) = tracking(&tb, &err(&qb), FUNG_SETTLE);
    let apart = qa
        .iter()
        .zip(&qb)
        .map(|(a, b)| (a - b).amax())
        .fold(0.0, f64::max);
    Ok(LoopRow {
        name: "slider_crank Fung–Chang".to_string(),
        max64,
        rms64,
        max32,
        rms32,
        apart,
    })
}

/// Every loop of the study: GVC R1 and NGVC on the PUMA 560 and the Panda, Fung–Chang on the
/// slider-crank, the observer-based configuration task on the Yasukawa arm.
pub fn all_loops() -> Result<Vec<LoopRow>, String> {
    use iqv_models::f32 as s;
    use iqv_models::{panda, puma560};
    let (puma, puma32) = (puma560::Puma560::default(), s::puma560::Puma560::default());
    let (panda, panda32) = (panda::Panda::default(), s::panda::Panda::default());
    let mut out = Vec::new();
    for law in [Law::Gvc(GvcWeighting::R1), Law::Ngvc] {
        out.push(joint_loop(
            &puma,
            &puma32,
            law,
            [0.0, -0.6, 0.5, 0.0, 0.4, 0.0],
            [0.8, 0.2, -0.3, 0.8, -0.4, 0.8],
            1.5,
        )?);
    }
    for law in [Law::Gvc(GvcWeighting::R1), Law::Ngvc] {
        out.push(joint_loop(
            &panda,
            &panda32,
            law,
            [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8],
            [0.8, 0.4, -0.6, -1.2, 0.8, 1.0, 0.0],
            1.5,
        )?);
    }
    out.push(fung_loop()?);
    out.push(observer_loop()?);
    Ok(out)
}
