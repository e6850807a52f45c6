//! Test support for the iqv workspace: an independent numeric dynamics oracle, a deterministic
//! PRNG and path helpers.

pub mod arms;
pub mod oracle;
pub mod rng;

use std::path::PathBuf;

/// The workspace root (the parent of this crate's directory).
pub fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests crate has a parent directory")
        .to_path_buf()
}

/// Bundled models generated with baked parameters (constants folded), for benchmarks.
pub mod baked {
    iqv_runtime::include_mechanism!(pub puma560);
    iqv_runtime::include_mechanism!(pub panda);
}

pub mod baseline;
pub mod bilateral;
pub mod claims_herman;
pub mod claims_mech;
pub mod claims_op;
pub mod herman;
pub mod herman_op;
pub mod plot;
pub mod plot_op;
pub mod reports;
pub mod verdict;

/// Calls `$callback! { module::Type[DOF], ... }` with every bundled model, so a test file
/// covers them all (`generated_vs_oracle` checks the list against `models/`).
#[macro_export]
macro_rules! bundled_models {
    ($callback:ident) => {
        $callback! {
            ddarm::Ddarm[3],
            panda::Panda[7],
            planar2::Planar2[2],
            planar2_contact::Planar2Contact[2],
            puma560::Puma560[6],
            ur5::Ur5[6],
            yasukawa::Yasukawa[3],
            yasukawa_heavy::YasukawaHeavy[3],
        }
    };
}
pub mod fung;
pub mod planar_oracle;
pub mod plot_bilateral;
pub mod plot_fung;
pub mod plot_sabanovic;
pub mod regressor_oracle;
pub mod sabanovic;

/// Maximal runs of `true` in `flags`, as `[t_first, t_last]`.
pub fn intervals(t: &[f64], flags: &[bool]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, (&ti, &c)) in t.iter().zip(flags).enumerate() {
        match (c, start) {
            (true, None) => start = Some(ti),
            (false, Some(s)) => {
                out.push((s, t[i - 1]));
                start = None;
            }
            _ => {}
        }
    }
    if let (Some(s), Some(&last)) = (start, t.last()) {
        out.push((s, last));
    }
    out
}
