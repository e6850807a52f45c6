//! The Šabanović & Uzunović experiments of issue 16 part 2, run together for the `sabanovic`
//! report: the functional-relationship task (13) ([`crate::sabanovic_functional`]), scaled
//! bilateral control and the moved-wall replay ([`crate::bilateral`]), the disturbance
//! observer next to the equivalent-control observer ([`crate::sabanovic_dob`]); the y-forces
//! of Figs. 3 and 6 come from the contact runs' summaries.

use crate::bilateral::{
    moved_wall, run_bilateral, scaled_errors, BilateralLog, Demo, MovedWall, ScaledErrors, Scaling,
    Scenario,
};
use crate::claims_smc::MoreMeasured;
use crate::plot::PlotError;
use crate::sabanovic::ContactSummary;
use crate::sabanovic_dob::{self as dob, DobRun, DobSetup, DobSummary, Estimator};
use crate::sabanovic_functional::{self as functional, FunctionalRun, FunctionalSetup};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The wall shifts \[m\] and replay force weights `k h` \[m/(N s)\] of the moved-wall study.
pub const SHIFTS: [f64; 3] = [0.001, -0.001, 0.005];
pub const KHS: [f64; 3] = [0.0, 0.01, 0.1];

/// Everything the new experiments measured.
#[derive(Debug)]
pub struct More {
    pub functional_setup: FunctionalSetup,
    pub functional: FunctionalRun,
    pub scaling: Scaling,
    pub scaled_scenario: Scenario,
    pub scaled_log: BilateralLog,
    pub scaled: ScaledErrors,
    pub dob_setup: DobSetup,
    /// EC, DOB, DOB without ẍ_ref ([`Estimator::ALL`]).
    pub dob_runs: Vec<DobRun>,
    pub dob: Vec<DobSummary>,
    pub moved: Vec<MovedWall>,
    pub k_e: f64,
}

type Error = Box<dyn std::error::Error>;

/// Runs the experiments and writes their report lines into `r`; `contact` are the four contact
/// summaries (laws (i), (ii) on the compliant, then the stiff obstacle), `demo` the bilateral
/// session whose recording the moved-wall study replays.
pub fn run(r: &mut String, contact: &[ContactSummary], demo: &Demo) -> Result<More, Error> {
    let functional_setup = FunctionalSetup::default();
    let f = functional::run(&functional_setup)?;
    let band = f.xi_band(0.5);
    writeln!(
        r,
        "functional relationship (13), cam ξ = [q2 − r sin q1; q1 − θ_ref(t)] on a rotary and a linear device (heavier than nominal, friction, unknown spring load and a {} N step): max |ξ1| {:.2e} m, max |ξ2| {:.2e} rad after 0.5 s; q1 turns {:.2} rad",
        functional_setup.step,
        band[0],
        band[1],
        f.q.last().map_or(f64::NAN, |q| q[0])
    )?;
    let scaling = Scaling::STANDARD;
    let scaled_scenario = Scenario::scaled(scaling)?;
    let scaled_log = run_bilateral(&scaled_scenario)?;
    let scaled = scaled_errors(&scaled_log, scaling);
    writeln!(
        r,
        "scaled bilateral control (α = {}, β = {}, wall at {} m): max |x_s − αx_m| {:.2e} m, max |f_h + βf_e| in contact {:.3} N of max βf_e {:.3} N",
        scaling.alpha, scaling.beta, scaled_scenario.wall.x_e, scaled.position, scaled.force, scaled.peak_force
    )?;
    let dob_setup = DobSetup::default();
    let mut dob_runs = Vec::new();
    let mut dob_sums = Vec::new();
    for which in Estimator::ALL {
        let run = dob::run(&dob_setup, which)?;
        let s = dob::summarize(&dob_setup, &run);
        writeln!(
            r,
            "{}: tracking RMS {:.2e} m, step peak {:.2e} m, loaded RMS {:.2e} m, force variation {:.1} N/s",
            which.label(),
            s.tracking_rms,
            s.step_peak,
            s.loaded_rms,
            s.force_variation
        )?;
        dob_runs.push(run);
        dob_sums.push(s);
    }
    let labels = ["compliant (i)", "compliant (ii)", "stiff (i)", "stiff (ii)"];
    for (label, s) in labels.iter().zip(contact) {
        writeln!(
            r,
            "y-force in contact (Figs. 3, 6), {label}: RMS {:.3} N, max {:.3} N",
            s.y_force_rms, s.y_force_max
        )?;
    }
    let sc = Scenario::standard();
    let moved = moved_wall(&sc, &demo.bilateral, &SHIFTS, &KHS)?;
    for m in &moved {
        writeln!(
            r,
            "moved-wall replay, Δx_e = {:+.1} mm, kh = {}: hold-phase f_rep − f_rec {:.3} N ((37): {:.3} N), x_rep − x_rec {:.2e} m (f_rec {:.3} N)",
            1e3 * m.shift,
            m.kh,
            m.force_error,
            m.predicted,
            m.position_error,
            m.recorded
        )?;
    }
    Ok(More {
        functional_setup,
        functional: f,
        scaling,
        scaled_scenario,
        scaled_log,
        scaled,
        dob_setup,
        dob_runs,
        dob: dob_sums,
        moved,
        k_e: sc.wall.contact.stiffness(),
    })
}

impl More {
    /// The numbers the verdicts S7–S11 read.
    pub fn measured<'a>(&'a self, contact: &'a [ContactSummary]) -> MoreMeasured<'a> {
        MoreMeasured {
            functional: self.functional.xi_band(0.5),
            cam_radius: self.functional_setup.radius,
            scaling: self.scaling,
            scaled: &self.scaled,
            scaled_equilibrium: self.scaled_scenario.scaled_equilibrium(),
            dob: [&self.dob[0], &self.dob[1], &self.dob[2]],
            contact: [&contact[0], &contact[1], &contact[2], &contact[3]],
            moved: &self.moved,
            k_e: self.k_e,
        }
    }

    /// Writes the figures of the new experiments into `out`.
    ///
    /// # Errors
    /// A drawing or I/O error.
    pub fn figures(&self, out: &Path) -> Result<Vec<PathBuf>, PlotError> {
        let mut paths = crate::plot_sabanovic::more_figures(
            out,
            &self.functional_setup,
            &self.functional,
            &self.dob_setup,
            &self.dob_runs,
        )?;
        paths.extend(crate::plot_bilateral::more_figures(
            out,
            self.scaling,
            &self.scaled_log,
            &self.moved,
        )?);
        Ok(paths)
    }
}
