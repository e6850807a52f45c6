//! The missing Fung & Chang experiments (issue 16), on [`crate::fung_cases::run_case`]: each
//! applied force with the controller told it exactly, 50 % of it, or nothing; the K study; the
//! periodic quick-return; λ(0) and the chapter's representation. Force magnitudes are \[R\].

use crate::fung::{toggle_friction, THETA0, THETA_D};
use crate::fung_cases::{along, coulomb, run_case, Case, CaseRun, Feedback, Spin, TOLD};
use crate::fung_chapter::ChapterSliderCrank;
use iqv_models::quick_return::QuickReturn;
use iqv_models::slider_crank::SliderCrank;
use iqv_models::toggle::Toggle;
use iqv_runtime::constrained::{forward_dynamics, solve_dependent, Baumgarte};
use iqv_runtime::control::ControlError;
use iqv_runtime::nalgebra::{SVector, Vector1, Vector2};
use iqv_runtime::trajectory::SetPoint;
use iqv_runtime::Constraints;
use std::f64::consts::PI;

/// External force on the slider \[R\]: 5 N against its stroke (x_B grows from 0.343 m).
pub const F_E: f64 = -5.0;
/// Coulomb coefficient of the slider guide \[R\]: F_B = μ m_B g = 1.77 N against ẋ_B.
pub const MU: f64 = 0.1;
/// Cutting force on the quick-return ram \[R\], against its stroke.
pub const P_CUT: f64 = 20.0;
/// Force on the toggle's slider C \[R\], against its stroke.
pub const F_C: f64 = 2.0;
/// The force gains of the K study.
pub const K_SWEEP: [f64; 8] = [0.0, 0.5, 0.9, 1.0, 2.0, 5.0, 10.0, 100.0];
/// Desired multipliers (the chapter's 15, standard sign).
const LD1: f64 = -15.0;

/// Which slider-crank forces act.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SliderLoad {
    Friction,
    External,
    Both,
}

impl SliderLoad {
    pub fn label(self) -> &'static str {
        match self {
            SliderLoad::Friction => "F_B (friction)",
            SliderLoad::External => "F_E (external)",
            SliderLoad::Both => "F_B + F_E",
        }
    }
}

/// The slider-crank's applied forces `J_Bᵀ (F_B + F_E)`.
pub fn slider_forces(
    m: &SliderCrank,
    load: SliderLoad,
    q: &SVector<f64, 2>,
    qd: &SVector<f64, 2>,
) -> SVector<f64, 2> {
    let fb = coulomb(m.x_b_rate(q, qd), MU * m.params().mb * 9.81);
    let f = match load {
        SliderLoad::Friction => fb,
        SliderLoad::External => F_E,
        SliderLoad::Both => fb + F_E,
    };
    along(|q, e| m.x_b_rate(q, e), q, f)
}

/// The slider-crank (θ 4.712 → 5.76 rad, 2 s) under `load`, the controller told `told` of it.
pub fn slider_crank(
    load: SliderLoad,
    told: f64,
    k: f64,
    feedback: Feedback,
) -> Result<CaseRun<2, 1>, ControlError> {
    let m = SliderCrank::default();
    let f = |q: &SVector<f64, 2>, qd: &SVector<f64, 2>| slider_forces(&m, load, q, qd);
    let case = Case {
        applied: &f,
        told,
        k,
        feedback,
        t_end: 2.0,
    };
    let sp = SetPoint::new(Vector1::new(THETA_D));
    run_case(
        &m,
        &m,
        Vector2::new(-0.3, THETA0),
        sp,
        Vector1::new(LD1),
        &case,
    )
}

/// The slider-crank table: every load × every estimate (exact, 50 %, unaware), K = 1.
pub fn slider_crank_table() -> Result<Vec<(SliderLoad, f64, CaseRun<2, 1>)>, ControlError> {
    let mut v = Vec::new();
    for load in [SliderLoad::Friction, SliderLoad::External, SliderLoad::Both] {
        for (told, _) in TOLD {
            v.push((load, told, slider_crank(load, told, 1.0, Feedback::Model)?));
        }
    }
    Ok(v)
}

/// The K study: the slider-crank with F_E unknown to the controller, for each feedback.
pub fn k_study(feedback: Feedback) -> Result<Vec<(f64, CaseRun<2, 1>)>, ControlError> {
    K_SWEEP
        .iter()
        .map(|&k| Ok((k, slider_crank(SliderLoad::External, 0.0, k, feedback)?)))
        .collect()
}

/// The K study with the force told exactly (the force error is then only the reaching
/// phase's): the largest |λ − λ_d| over the run for each K.
pub fn k_study_exact() -> Result<Vec<(f64, CaseRun<2, 1>)>, ControlError> {
    K_SWEEP
        .iter()
        .map(|&k| {
            Ok((
                k,
                slider_crank(SliderLoad::External, 1.0, k, Feedback::Model)?,
            ))
        })
        .collect()
}

/// x_C at θ (dependent coordinates solved).
fn qr_xc_at(m: &QuickReturn, theta: f64) -> Result<f64, ControlError> {
    Ok(m.x_c(&solve_dependent::<3, 2, _>(
        m,
        &SVector::from([0.0, 0.0, theta]),
        1e-14,
        50,
    )?))
}

/// The quick-return (θ π → 4.712 rad, 2 s) with a constant cutting force P against the
/// stroke, the controller told `told` of it.
pub fn quick_return_cut(told: f64) -> Result<CaseRun<3, 2>, ControlError> {
    let m = QuickReturn::default();
    let dir = (qr_xc_at(&m, 4.712)? - qr_xc_at(&m, PI)?).signum();
    let f =
        |q: &SVector<f64, 3>, _: &SVector<f64, 3>| along(|q, e| m.x_c_rate(q, e), q, -dir * P_CUT);
    let case = Case {
        applied: &f,
        told,
        k: 1.0,
        feedback: Feedback::Model,
        t_end: 2.0,
    };
    let sp = SetPoint::new(Vector1::new(4.712));
    run_case(
        &m,
        &m,
        SVector::from([0.0, 0.0, PI]),
        sp,
        Vector2::new(LD1, LD1),
        &case,
    )
}

/// The periodic crank rate \[R\]: one turn per second.
pub const QR_RATE: f64 = 2.0 * PI;
/// Cycles of the periodic run.
pub const QR_CYCLES: f64 = 3.0;

/// Whether the crank is on the slow (working) arc: the pin on the far side of O2, `cos θ > −R/D`.
pub fn working_stroke(m: &QuickReturn, theta: f64) -> bool {
    theta.cos() > -m.params().r / m.params().d
}

/// The periodic quick-return: θ_d = π + 2π t over three turns, the cutting force P against the
/// ram's motion on the working stroke only, the controller told `told` of it.
pub fn quick_return_periodic(told: f64) -> Result<CaseRun<3, 2>, ControlError> {
    let m = QuickReturn::default();
    let f = |q: &SVector<f64, 3>, qd: &SVector<f64, 3>| {
        let p = if working_stroke(&m, q[2]) {
            coulomb(m.x_c_rate(q, qd), P_CUT)
        } else {
            0.0
        };
        along(|q, e| m.x_c_rate(q, e), q, p)
    };
    let case = Case {
        applied: &f,
        told,
        k: 1.0,
        feedback: Feedback::Model,
        t_end: QR_CYCLES,
    };
    let spin = Spin {
        start: PI,
        rate: QR_RATE,
    };
    run_case(
        &m,
        &m,
        SVector::from([0.0, 0.0, PI]),
        spin,
        Vector2::new(LD1, LD1),
        &case,
    )
}

/// The toggle (θ1 4.712 → 5.76 rad, 2 s) with slider-B friction and F_C against slider C's
/// stroke, the controller told `told` of both.
pub fn toggle_loaded(told: f64) -> Result<CaseRun<3, 2>, ControlError> {
    let m = Toggle::default();
    let guess = SVector::from([1.1, -0.7, 4.712]);
    let at = |th: f64| -> Result<f64, ControlError> {
        let mut g = guess;
        g[2] = th;
        Ok(m.x_c(&solve_dependent::<3, 2, _>(&m, &g, 1e-14, 50)?))
    };
    let dir = (at(THETA_D)? - at(4.712)?).signum();
    let f = |q: &SVector<f64, 3>, qd: &SVector<f64, 3>| {
        toggle_friction(&m, q, qd) + along(|q, e| m.x_c_rate(q, e), q, -dir * F_C)
    };
    let case = Case {
        applied: &f,
        told,
        k: 1.0,
        feedback: Feedback::Model,
        t_end: 2.0,
    };
    let sp = SetPoint::new(Vector1::new(THETA_D));
    run_case(&m, &m, guess, sp, Vector2::new(LD1, LD1), &case)
}

/// λ at t = 0 and at the end in each representation, and the passive multiplier at rest.
#[derive(Debug)]
pub struct LambdaStart {
    /// Plant λ(0) and λ(end): controller and plant both exact (the project's runs).
    pub exact: (f64, f64),
    /// Both in the chapter's representation.
    pub chapter: (f64, f64),
    /// Chapter's representation in the controller, the exact (physical) plant.
    pub chapter_on_exact: (f64, f64),
    /// μ = m2 g: the predicted λ_chapter − λ_exact at rest (mechanisms.md §5 finding 4).
    pub mu: f64,
    /// λ of the mechanism at rest at θ(0) with no input: exact, chapter.
    pub passive: (f64, f64),
    /// A sampled force sensor (K = 1) reading 0 before t = 0: the reading at t = 0 and the
    /// plant's λ there.
    pub sampled: (f64, f64),
    /// The sampled-sensor run's plant λ over the last 0.5 s: min and max (K = 1 is the
    /// stability limit of a one-sample loop).
    pub sampled_tail: (f64, f64),
}

fn ends(r: &CaseRun<2, 1>) -> (f64, f64) {
    (
        r.lambda.first().map_or(f64::NAN, |l| l[0]),
        r.lambda.last().map_or(f64::NAN, |l| l[0]),
    )
}

/// The λ(0) study (no applied force, K = 1).
pub fn lambda_start() -> Result<LambdaStart, ControlError> {
    let exact = SliderCrank::default();
    let chapter = ChapterSliderCrank::default();
    let none = |_: &SVector<f64, 2>, _: &SVector<f64, 2>| SVector::<f64, 2>::zeros();
    let case = |feedback| Case {
        applied: &none,
        told: 1.0,
        k: 1.0,
        feedback,
        t_end: 2.0,
    };
    let sp = || SetPoint::new(Vector1::new(THETA_D));
    let q0 = Vector2::new(-0.3, THETA0);
    let ld = Vector1::new(LD1);
    let ee = run_case(&exact, &exact, q0, sp(), ld, &case(Feedback::Model))?;
    let cc = run_case(&chapter, &chapter, q0, sp(), ld, &case(Feedback::Model))?;
    let ce = run_case(&chapter, &exact, q0, sp(), ld, &case(Feedback::Model))?;
    let ss = run_case(&exact, &exact, q0, sp(), ld, &case(Feedback::SampledSensor))?;
    let q = solve_dependent::<2, 1, _>(&exact, &q0, 1e-14, 50)?;
    let z = SVector::<f64, 2>::zeros();
    let stab = Baumgarte::default();
    let pe = forward_dynamics::<2, 1, _>(&exact, &q, &z, &z, stab)?.lambda[0];
    let pc = forward_dynamics::<2, 1, _>(&chapter, &q, &z, &z, stab)?.lambda[0];
    let tail: Vec<f64> =
        ss.t.iter()
            .zip(&ss.lambda)
            .filter(|(t, _)| **t >= ss.horizon() - 0.5)
            .map(|(_, l)| l[0])
            .collect();
    Ok(LambdaStart {
        exact: ends(&ee),
        chapter: ends(&cc),
        chapter_on_exact: ends(&ce),
        mu: exact.params().m2 * 9.81,
        passive: (pe, pc),
        sampled: (0.0, ss.lambda.first().map_or(f64::NAN, |l| l[0])),
        sampled_tail: (
            tail.iter().copied().fold(f64::INFINITY, f64::min),
            tail.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        ),
    })
}

/// The chapter's constraint forces `f = Φ_Qᵀ λ_std` (its `f_i`, paper sign) along a run.
pub fn constraint_forces<const N: usize, const K: usize, M: Constraints<N, K>>(
    m: &M,
    q: &[SVector<f64, N>],
    lambda: &[SVector<f64, K>],
) -> Vec<SVector<f64, N>> {
    q.iter()
        .zip(lambda)
        .map(|(q, l)| m.constraint_jacobian(q).transpose() * l)
        .collect()
}
