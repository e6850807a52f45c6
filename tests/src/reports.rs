//! The four paper reports (`herman`, `herman_op`, `fung`, `sabanovic`): each runs its
//! experiments, writes the text report with its verdict table, and (given an output directory)
//! its CSV logs and SVG figures. The report binaries and `reproduce` call these; the
//! `reproduction_fresh` test calls them without an output directory.

use crate::claims_mech::{FungMeasured, SabanovicMeasured};
use crate::sabanovic::{
    run_contact, run_force_task, run_hybrid_task, summarize, ContactSetup, Law,
};
use crate::verdict::{table, Claim};
use iqv_runtime::control::fung::{Actuation, Switching};
use std::fmt::Write as _;
use std::path::Path;

/// Any error of a report run.
pub type Error = Box<dyn std::error::Error>;

/// One report: its text (ending with the verdict table) and its verdicts.
#[derive(Debug)]
pub struct Report {
    /// The binary's name, which is also the default output directory under `target/`.
    pub name: &'static str,
    pub title: &'static str,
    pub text: String,
    pub claims: Vec<Claim>,
}

impl Report {
    fn new(name: &'static str, title: &'static str, body: String, claims: Vec<Claim>) -> Self {
        let text = format!("{body}\n{}", table(title, &claims));
        Report {
            name,
            title,
            text,
            claims,
        }
    }

    /// Writes `report.txt` into `out` (if given).
    fn save(self, out: Option<&Path>) -> Result<Self, Error> {
        if let Some(out) = out {
            std::fs::write(out.join("report.txt"), &self.text)?;
        }
        Ok(self)
    }
}

fn prepare(out: Option<&Path>) -> Result<(), Error> {
    if let Some(out) = out {
        std::fs::create_dir_all(out)?;
    }
    Ok(())
}

fn wrote(paths: Vec<std::path::PathBuf>) {
    for p in paths {
        eprintln!("wrote {}", p.display());
    }
}

/// Herman's joint-space experiments (Figs. 2–4).
pub fn herman(out: Option<&Path>) -> Result<Report, Error> {
    prepare(out)?;
    let yas = crate::herman::yasukawa()?;
    let dd = crate::herman::ddarm()?;
    let dd_gvc = crate::herman::ddarm_gvc()?;
    let kd_yas = crate::herman_kd::yasukawa(&yas[0])?;
    let kd_dd = crate::herman_kd::ddarm(&dd_gvc)?;
    let kd_nqv = crate::herman_kd::ddarm_nqv(&dd[0])?;
    if let Some(out) = out {
        for (robot, runs) in [("yasukawa", &yas[..]), ("ddarm", &dd[..])] {
            for r in runs {
                let name = r
                    .label
                    .replace(['(', ')', '=', ' '], "")
                    .replace('Λ', "lambda");
                r.log.write_csv(out.join(format!("{robot}_{name}.csv")))?;
            }
        }
        dd_gvc.log.write_csv(out.join("ddarm_GVC.csv"))?;
        let dd_matched = crate::herman_kd::matched_run(
            &iqv_models::ddarm::Ddarm::default(),
            &kd_dd,
            "CL (k_D matched)",
        )?;
        wrote(crate::plot_herman_more::joint_space_figures(
            out,
            &yas,
            &dd,
            &dd_gvc,
            &[&kd_yas, &kd_dd, &kd_nqv],
            dd_matched.as_ref().zip(kd_dd.matched.map(|p| p.kd)),
        )?);
    }
    let mut body = crate::herman::report(&yas, &dd, &dd_gvc);
    body.push_str(
        "\nCL with a larger k_D (p. 275), settling t(‖e‖<1e-3) compared with the IQV run:\n",
    );
    body.push_str(&crate::herman_kd::report(&kd_yas));
    body.push_str(&crate::herman_kd::report(&kd_dd));
    body.push_str(&crate::herman_kd::report(&kd_nqv));
    let mut claims = crate::claims_herman::claims(&yas, &dd, &dd_gvc);
    claims.push(crate::claims_herman::kd_claim(&[&kd_yas, &kd_dd, &kd_nqv]));
    Report::new(
        "herman",
        "Herman 2011, joint space (C1–C12, C22 k_D)",
        body,
        claims,
    )
    .save(out)
}

/// Herman's operational-space experiments (Figs. 5–8).
pub fn herman_op(out: Option<&Path>) -> Result<Report, Error> {
    prepare(out)?;
    let gvc = crate::herman_op::gvc_case()?;
    let ngvc = crate::herman_op::ngvc_case()?;
    if let Some(out) = out {
        for (case, runs) in [("fig6", &gvc[..]), ("fig7", &ngvc[..])] {
            for r in runs {
                r.log
                    .write_csv(out.join(format!("{case}_{}.csv", r.label.replace(' ', "_"))))?;
            }
        }
        wrote(crate::plot_op::figures(out, &gvc, &ngvc)?);
        wrote(crate::plot_herman_more::operational_figures(out, &ngvc)?);
    }
    let mut body = crate::herman_op::report(&gvc, &ngvc);
    body.push_str(&crate::herman_op::report_more(&gvc, &ngvc));
    let mut claims = crate::claims_op::claims(&gvc, &ngvc);
    claims.extend(crate::claims_op::claims_more(&ngvc));
    let title = "Herman 2011, operational space (C13–C21)";
    Report::new("herman_op", title, body, claims).save(out)
}

/// Fung & Chang's slider-crank, quick-return and toggle experiments (Figs. 5–11).
pub fn fung(out: Option<&Path>) -> Result<Report, Error> {
    use crate::fung as f;
    prepare(out)?;
    let e = |e: iqv_runtime::control::ControlError| e.to_string();
    let slider = f::slider_crank(Actuation::AllCoordinates, Switching::Sign, 1.0).map_err(e)?;
    let crank_only = f::slider_crank(Actuation::Independent, Switching::Sign, 1.0).map_err(e)?;
    let qr = f::quick_return().map_err(e)?;
    let tg = f::toggle().map_err(e)?;
    let qrm = iqv_models::quick_return::QuickReturn::default();
    let tgm = iqv_models::toggle::Toggle::default();
    let qr_xc: Vec<f64> = qr.q.iter().map(|q| qrm.x_c(q)).collect();
    let tg_xb = [0, 1].map(|i| tg[i].q.iter().map(|q| tgm.x_b(q)).collect::<Vec<f64>>());

    let mut r = String::new();
    writeln!(r, "Fung & Chang 2011, force/motion SMC (standard sign convention; λ_d = −15 ≙ the chapter's 15)")?;
    let t2 = slider.band_time(f::THETA_D, 0.02);
    let lam = slider.tail_mean(&slider.lambda_plant, 0.5);
    let lam_c = slider.tail_mean(&slider.lambda, 0.5);
    let f1: Vec<f64> = slider.f.iter().map(|f| f[0]).collect();
    let f2: Vec<f64> = slider.f.iter().map(|f| f[1]).collect();
    writeln!(r, "slider-crank: θ {:.3} → {:.4} rad, 2 % band from {} s; x_B {:.4} → {:.4} m; plant λ → {:.3} (λ(0) {:.3}; controller's λ → {:.3}, λ(0) {:.3}); f1 → {:.3} N, f2 → {:.3} N (plant λ); max |Φ| {:.1e}",
        slider.theta[0], slider.theta.last().unwrap_or(&f64::NAN), t2.map_or("never".into(), |t| format!("{t:.3}")), slider.x_b[0], slider.x_b.last().unwrap_or(&f64::NAN), lam,
        slider.lambda_plant.first().unwrap_or(&f64::NAN), lam_c, slider.lambda.first().unwrap_or(&f64::NAN),
        slider.tail_mean(&f1, 0.5), slider.tail_mean(&f2, 0.5), slider.max_drift)?;
    writeln!(
        r,
        "slider-crank, crank torque only: plant λ → {:.3} (not regulated; controller's {:.3})",
        crank_only.tail_mean(&crank_only.lambda_plant, 0.5),
        crank_only.tail_mean(&crank_only.lambda, 0.5)
    )?;
    let th = qr.coordinate(2);
    let lq = qr
        .lambda_plant
        .last()
        .map_or([f64::NAN; 2], |l| [l[0], l[1]]);
    let lc = qr.lambda.last().map_or([f64::NAN; 2], |l| [l[0], l[1]]);
    writeln!(
        r,
        "quick-return: θ π → {:.4} rad, 2 % band from {} s; x_C {:.3} → {:.3} m; plant λ → ({:.4}, {:.4}), controller's ({:.4}, {:.4})",
        th.last().unwrap_or(&f64::NAN),
        qr.band_time(&th, 4.712, 0.02)
            .map_or("never".into(), |t| format!("{t:.3}")),
        qr_xc[0],
        qr_xc.last().unwrap_or(&f64::NAN),
        lq[0],
        lq[1],
        lc[0],
        lc[1]
    )?;
    let du = tg[0]
        .u
        .iter()
        .zip(&tg[1].u)
        .fold(0.0f64, |a, (x, y)| a.max((x[2] - y[2]).abs()));
    let peak = tg[0].u.iter().fold(0.0f64, |a, x| a.max(x[2].abs()));
    for (i, label) in ["without", "with"].iter().enumerate() {
        writeln!(
            r,
            "toggle {label} friction: x_B {:.4} → {:.4} m; plant λ → {:.4?}",
            tg_xb[i][0],
            tg_xb[i].last().unwrap_or(&f64::NAN),
            tg[i].lambda_plant.last().map(|l| l.as_slice().to_vec())
        )?;
    }
    writeln!(
        r,
        "toggle: crank torques differ by at most {du:.4} N·m of {peak:.4} N·m ({:.1} %)",
        100.0 * du / peak
    )?;
    writeln!(r, "{}", crate::fung_report::constraint_force_line(&qr, &tg))?;
    let extra = crate::fung_report::run().map_err(e)?;
    write!(r, "{}", crate::fung_report::text(&extra)?)?;
    let claims = crate::claims_mech::fung(&FungMeasured {
        slider: &slider,
        quick_return: &qr,
        qr_xc: &qr_xc,
        toggle: &tg,
        toggle_xb: &tg_xb,
        extra: &extra,
    });
    if let Some(out) = out {
        wrote(crate::plot_fung::figures(
            out, &slider, &qr, qr_xc, &tg, tg_xb,
        )?);
        wrote(crate::plot_fung::extra_figures(out, &extra)?);
    }
    let title = "Fung & Chang 2011, closed-chain mechanisms (F1–F16)";
    Report::new("fung", title, r, claims).save(out)
}

/// Šabanović & Uzunović's planar contact, force, hybrid and bilateral experiments.
pub fn sabanovic(out: Option<&Path>) -> Result<Report, Error> {
    prepare(out)?;
    let (compliant, stiff) = (ContactSetup::default(), ContactSetup::stiff());
    let regimes = [
        (
            "compliant obstacle (K_e = 2000 N/m, the notes' values)",
            &compliant,
        ),
        ("stiff obstacle (K_e = 1e5 N/m, relay K = 1000 N)", &stiff),
    ];
    let mut r = String::new();
    writeln!(r, "Šabanović & Uzunović 2022, planar contact example (reconstructed [R]; plant heavier than nominal, joint friction)")?;
    let mut runs = Vec::new();
    let mut summaries = Vec::new();
    for (regime, setup) in regimes {
        for law in [Law::Observer, Law::Classical] {
            let run = run_contact(setup, law)?;
            let s = summarize(setup, &run);
            writeln!(
                r,
                "{regime}, {}: {} contact transitions ({} contacts); free-motion error ≤ {:.2e} m; |y − y_ref| in contact ≤ {:.2e} m; x-force error RMS {:.3} N, max {:.3} N (λ_ref = {} N)",
                law.label(), s.transitions, s.contacts_made, s.free_error, s.contact_y_error, s.force_rms, s.force_max, setup.force_ref
            )?;
            runs.push((regime, setup, law, run));
            summaries.push(s);
        }
    }
    let force = run_force_task(&compliant, 3.0)?;
    writeln!(
        r,
        "force task: |λ − λ_ref| ≤ {:.4} N after 0.3 s (λ_ref = 10 + 3 sin 2t N), σ band {:.2e}",
        force.force_error(0.3),
        force.sigma_band(0.3)[0]
    )?;
    let hybrid = run_hybrid_task(&compliant, 3.0)?;
    let band = hybrid.sigma_band(0.3);
    writeln!(
        r,
        "hybrid task: σ bands {:.2e} (motion), {:.2e} (force) after 0.3 s, {} contact transitions",
        band[0], band[1], hybrid.contacts.transitions
    )?;
    let demo = crate::bilateral::demo()?;
    let more = crate::sabanovic_more::run(&mut r, &summaries, &demo)?;
    let mut claims = crate::claims_mech::sabanovic(&SabanovicMeasured {
        compliant: [&summaries[0], &summaries[1]],
        stiff: [&summaries[2], &summaries[3]],
        ref_radius: compliant.ref_radius,
        force_ref: compliant.force_ref,
        demo: &demo,
    });
    claims.extend(crate::claims_smc::sabanovic_more(
        &more.measured(&summaries),
    ));
    // The bilateral and replay numbers are in the S5/S6 rows of the table.
    if let Some(out) = out {
        wrote(crate::plot_bilateral::figures(out, &demo)?);
        let refs: Vec<_> = runs
            .iter()
            .map(|(regime, setup, law, run)| (*regime, *setup, *law, run))
            .collect();
        wrote(crate::plot_sabanovic::figures(out, &refs, &force, &hybrid)?);
        wrote(more.figures(out)?);
    }
    let title = "Šabanović & Uzunović 2022, observer-based SMC (S1–S11)";
    Report::new("sabanovic", title, r, claims).save(out)
}

/// The four reports in order; with `target`, each writes into `target/<name>`.
pub fn all(target: Option<&Path>) -> Result<Vec<Report>, Error> {
    let dir = |name: &str| target.map(|t| t.join(name));
    Ok(vec![
        herman(dir("herman").as_deref())?,
        herman_op(dir("herman_op").as_deref())?,
        fung(dir("fung").as_deref())?,
        sabanovic(dir("sabanovic").as_deref())?,
    ])
}

/// The command that regenerates `REPRODUCTION.md`.
pub const COMMAND: &str = "cargo run --release -p iqv-tests --bin reproduce";

/// `REPRODUCTION.md`: the verdict tables of all four reports and where their files go.
pub fn reproduction_md(reports: &[Report]) -> String {
    use crate::verdict::Verdict;
    let mut s = String::new();
    let _ = writeln!(s, "# Reproduction: verdicts on the papers' claims\n");
    let _ = writeln!(
        s,
        "Generated by `{COMMAND}` (do not edit; the `reproduction_fresh` test fails when this file is stale). \
         Each verdict is computed from the numbers measured in that run against a threshold taken from the \
         paper's statement (the threshold column); claims ids are those of `../shared/reference/iqv_theory.md` §7 \
         (C1–C22) and `mechanisms.md` §7–8 (F, S). [R] marks reconstructions.\n"
    );
    let _ = writeln!(
        s,
        "| report | holds | holds partly | does not hold | not reproducible | files |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for r in reports {
        let n = |v: Verdict| r.claims.iter().filter(|c| c.verdict == v).count();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | `target/{}/` (report.txt, CSV logs, SVG figures; `--bin {}`) |",
            r.title,
            n(Verdict::Holds),
            n(Verdict::HoldsPartly),
            n(Verdict::DoesNotHold),
            n(Verdict::NotReproducible),
            r.name,
            r.name
        );
    }
    for r in reports {
        let _ = writeln!(s, "\n{}", table(r.title, &r.claims).trim_end());
    }
    s
}

/// `REPRODUCTION.md` with the sensitivity study's section (`sensitivity_report::section`) after
/// the verdict tables; [`without_sensitivity`] undoes it.
pub fn with_sensitivity(md: &str, section: &str) -> String {
    format!("{md}\n{section}")
}

/// The part of `REPRODUCTION.md` before the sensitivity section (all of it if there is none):
/// what `reproduction_md` writes, which the freshness test compares.
pub fn without_sensitivity(md: &str) -> &str {
    let heading = format!("\n{}", crate::sensitivity_report::HEADING);
    md.split_once(&heading).map_or(md, |(before, _)| before)
}
