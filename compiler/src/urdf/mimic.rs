//! URDF `<mimic>` couplings: written as the model's `mimic:` (a coordinate reduction, the
//! default) or left as independent joints, and what the import says about either.

use super::walk::Imported;
use urdf_rs::Robot;

/// How the importer treats `<mimic>` joints.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MimicImport {
    /// `q_j = multiplier · q_master + offset`: the mimic joint is no coordinate (the model's
    /// `mimic:`, an exact coordinate reduction), when its master joint is imported as well.
    #[default]
    Reduce,
    /// Every mimic joint an independent coordinate, the coupling not enforced (what Pinocchio
    /// does with a URDF unless told otherwise).
    Independent,
}

/// What becomes of one joint's `<mimic>`.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Coupling {
    /// Written as `mimic: { joint, multiplier, offset }`.
    Reduced {
        master: String,
        multiplier: f64,
        offset: f64,
    },
    /// Kept an independent coordinate, and why.
    Independent(&'static str),
}

/// The coupling of the imported joint `joint` (a URDF joint index), `None` without `<mimic>`.
pub(super) fn coupling(
    robot: &Robot,
    imp: &Imported,
    how: MimicImport,
    joint: usize,
) -> Option<Coupling> {
    let m = robot.joints[joint].mimic.as_ref()?;
    let multiplier = m.multiplier.unwrap_or(1.0);
    let offset = m.offset.unwrap_or(0.0);
    let master_imported = imp
        .bodies
        .iter()
        .any(|b| robot.joints[b.joint].name == m.joint);
    Some(if how == MimicImport::Independent {
        Coupling::Independent("--mimic independent")
    } else if !master_imported {
        Coupling::Independent("its master joint is not imported")
    } else if multiplier == 0.0 || !multiplier.is_finite() || !offset.is_finite() {
        Coupling::Independent("its multiplier is 0 or not finite")
    } else {
        Coupling::Reduced {
            master: m.joint.clone(),
            multiplier,
            offset,
        }
    })
}

/// The stderr line for one coupling (`name` the mimic joint, `master` the URDF's master).
pub(super) fn note(name: &str, master: &str, a: f64, b: f64, c: &Coupling) -> String {
    match c {
        Coupling::Reduced { .. } => format!(
            "warning: joint `{name}` mimics joint `{master}` (multiplier {a}, offset {b}); it is \
             imported as `mimic:`, q = {a}·q_{master} + {b}, and is no coordinate (--mimic \
             independent keeps it as one)"
        ),
        Coupling::Independent(why) => format!(
            "warning: joint `{name}` mimics joint `{master}` (multiplier {a}, offset {b}); it is \
             imported as an independent coordinate ({why}) and the coupling is not enforced"
        ),
    }
}
