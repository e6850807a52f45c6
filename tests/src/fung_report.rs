//! The `fung` report's part for the issue-16 experiments ([`crate::fung_experiments`]): runs
//! them once, and prints their numbers. The verdicts are in [`crate::claims_mech`].

use crate::fung_cases::{CaseRun, Feedback, TOLD};
use crate::fung_experiments as x;
use iqv_models::quick_return::QuickReturn;
use iqv_runtime::control::ControlError;
use std::fmt::Write as _;

/// When the steady-state window starts in the 2 s set-point runs (the last 0.5 s).
pub const STEADY: f64 = 1.5;
/// When the periodic run's judged part starts (after the first turn).
pub const PERIODIC_FROM: f64 = 1.0;

/// Every run of the issue-16 experiments.
#[derive(Debug)]
pub struct Extra {
    /// Load, fraction told, run.
    pub slider: Vec<(x::SliderLoad, f64, CaseRun<2, 1>)>,
    /// Fraction told, run (in [`TOLD`] order).
    pub quick_return: Vec<(f64, CaseRun<3, 2>)>,
    pub toggle: Vec<(f64, CaseRun<3, 2>)>,
    /// K, run: F_E unknown, λ from the model / an ideal sensor / a sampled sensor.
    pub k_model: Vec<(f64, CaseRun<2, 1>)>,
    pub k_sensor: Vec<(f64, CaseRun<2, 1>)>,
    pub k_sampled: Vec<(f64, CaseRun<2, 1>)>,
    /// K, run: F_E told exactly.
    pub k_exact: Vec<(f64, CaseRun<2, 1>)>,
    /// Told exactly, unaware.
    pub periodic: [CaseRun<3, 2>; 2],
    pub lambda_start: x::LambdaStart,
}

/// Runs every experiment.
pub fn run() -> Result<Extra, ControlError> {
    let told = |f: &dyn Fn(f64) -> Result<CaseRun<3, 2>, ControlError>| {
        TOLD.iter()
            .map(|&(t, _)| Ok((t, f(t)?)))
            .collect::<Result<Vec<_>, ControlError>>()
    };
    Ok(Extra {
        slider: x::slider_crank_table()?,
        quick_return: told(&x::quick_return_cut)?,
        toggle: told(&x::toggle_loaded)?,
        k_model: x::k_study(Feedback::Model)?,
        k_sensor: x::k_study(Feedback::Sensor)?,
        k_sampled: x::k_study(Feedback::SampledSensor)?,
        k_exact: x::k_study_exact()?,
        periodic: [
            x::quick_return_periodic(1.0)?,
            x::quick_return_periodic(0.0)?,
        ],
        lambda_start: x::lambda_start()?,
    })
}

fn told_label(t: f64) -> &'static str {
    TOLD.iter().find(|(v, _)| *v == t).map_or("?", |(_, l)| l)
}

/// One line of a set-point case: band time, steady error, steady force error.
pub fn case_line<const N: usize, const K: usize>(r: &CaseRun<N, K>) -> String {
    let tb = r
        .band_time(0.02)
        .map_or("never".to_string(), |t| format!("{t:.3} s"));
    format!(
        "2 % band from {tb}, |e| ≤ {:.2e} rad and |λ − λ_d| ≤ {:.3} N on the last 0.5 s",
        r.error_after(STEADY),
        r.force_error_after(STEADY)
    )
}

/// The stroke and the working/return time ratio of the ram over the judged turns.
pub fn periodic_stroke(r: &CaseRun<3, 2>) -> (f64, f64) {
    let m = QuickReturn::default();
    let idx: Vec<usize> = (0..r.t.len())
        .filter(|&i| r.t[i] >= PERIODIC_FROM)
        .collect();
    let xc: Vec<f64> = idx.iter().map(|&i| m.x_c(&r.q[i])).collect();
    let hi = xc.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let lo = xc.iter().copied().fold(f64::INFINITY, f64::min);
    let (mut up, mut down) = (0usize, 0usize);
    for &i in &idx {
        if m.x_c_rate(&r.q[i], &r.qd[i]) > 0.0 {
            up += 1;
        } else {
            down += 1;
        }
    }
    let ratio = up.max(down) as f64 / up.min(down).max(1) as f64;
    (hi - lo, ratio)
}

fn k_cell(r: &CaseRun<2, 1>) -> String {
    match r.diverged_at {
        Some(t) => format!("diverges at {t:.3} s"),
        None => format!("{:.3}", r.force_error_after(STEADY)),
    }
}

/// The report lines.
pub fn text(e: &Extra) -> Result<String, std::fmt::Error> {
    let mut s = String::new();
    writeln!(s, "\nApplied forces (all [R]): slider-crank F_E = {} N, F_B = Coulomb μ m_B g (μ = {}); quick-return cutting force P = {} N; toggle F_C = {} N plus slider-B friction. \"told\" = the fraction of Q_A passed to the controller (K = 1, λ from its model).", x::F_E, x::MU, x::P_CUT, x::F_C)?;
    for (load, told, r) in &e.slider {
        writeln!(
            s,
            "slider-crank, {}, {}: {}",
            load.label(),
            told_label(*told),
            case_line(r)
        )?;
    }
    for (told, r) in &e.quick_return {
        writeln!(
            s,
            "quick-return, P, {}: {}",
            told_label(*told),
            case_line(r)
        )?;
    }
    for (told, r) in &e.toggle {
        writeln!(
            s,
            "toggle, F_C + friction, {}: {}",
            told_label(*told),
            case_line(r)
        )?;
    }
    writeln!(s, "\nForce gain K (slider-crank, F_E unknown; steady max |λ − λ_d| [N] on the last 0.5 s; exact: F_E told, max |λ − λ_d| over the whole run):")?;
    writeln!(
        s,
        "| K | λ from the model | ideal sensor | sampled sensor | exact, whole run |"
    )?;
    writeln!(s, "|---|---|---|---|---|")?;
    for i in 0..e.k_model.len() {
        writeln!(
            s,
            "| {} | {} | {} | {} | {:.3} |",
            e.k_model[i].0,
            k_cell(&e.k_model[i].1),
            k_cell(&e.k_sensor[i].1),
            k_cell(&e.k_sampled[i].1),
            e.k_exact[i].1.force_error_after(0.0)
        )?;
    }
    for (r, label) in e.periodic.iter().zip(["told exactly", "unaware"]) {
        let (stroke, ratio) = periodic_stroke(r);
        writeln!(
            s,
            "quick-return periodic (θ_d = π + 2π t, {} turns, P on the working stroke), {label}: after the first turn |e| ≤ {:.2e} rad, |λ − λ_d| ≤ {:.3} N (RMS {:.3} N: the sgn switching flips U along Φ_Qᵀ as well); stroke {stroke:.3} m, time ratio {ratio:.2} (both fixed by the [R] geometry)",
            crate::fung_experiments::QR_CYCLES,
            r.error_after(PERIODIC_FROM),
            r.force_error_after(PERIODIC_FROM),
            r.force_rms_after(PERIODIC_FROM)
        )?;
    }
    let l = &e.lambda_start;
    writeln!(s, "\nλ(0) (standard sign, λ_d = −15; the chapter's Fig. 6a starts at 0): exact controller and plant {:.3} (→ {:.3}); chapter's representation in both {:.3} (→ {:.3}); chapter's in the controller on the exact plant {:.3} (→ {:.3}; μ = m2 g = {:.3} N predicted between them); passive at rest, U = 0: exact {:.3}, chapter {:.3}; sampled sensor (K = 1) reading 0 before t = 0: reading {:.1}, plant {:.3}, plant λ logged every 10th sample on the last 0.5 s in [{:.3}, {:.3}] (it alternates from sample to sample: K = 1 is the one-sample loop's stability limit)",
        l.exact.0, l.exact.1, l.chapter.0, l.chapter.1, l.chapter_on_exact.0, l.chapter_on_exact.1, l.mu,
        l.passive.0, l.passive.1, l.sampled.0, l.sampled.1, l.sampled_tail.0, l.sampled_tail.1)?;
    Ok(s)
}

/// The chapter's constraint forces at the end of the nominal quick-return and toggle runs
/// (Figs. 8b–d, 11b–d; `f = Φ_Qᵀ λ_std`, the chapter's sign) and the toggle's x_C.
pub fn constraint_force_line(
    qr: &crate::fung::MechRun<3, 2>,
    tg: &[crate::fung::MechRun<3, 2>; 2],
) -> String {
    let qrm = QuickReturn::default();
    let tgm = iqv_models::toggle::Toggle::default();
    let last = |f: Vec<iqv_runtime::nalgebra::SVector<f64, 3>>| {
        f.last().map_or([f64::NAN; 3], |f| [f[0], f[1], f[2]])
    };
    let fq = last(x::constraint_forces(&qrm, &qr.q, &qr.lambda_plant));
    let ft = last(x::constraint_forces(&tgm, &tg[0].q, &tg[0].lambda_plant));
    let xc: Vec<f64> = tg[0].q.iter().map(|q| tgm.x_c(q)).collect();
    format!(
        "constraint forces at the end (plant λ, chapter sign): quick-return f1..f3 = ({:.3}, {:.3}, {:.3}); toggle f1..f3 = ({:.3}, {:.3}, {:.3}); toggle x_C {:.4} → {:.4} m",
        fq[0], fq[1], fq[2], ft[0], ft[1], ft[2],
        xc.first().copied().unwrap_or(f64::NAN),
        xc.last().copied().unwrap_or(f64::NAN)
    )
}
