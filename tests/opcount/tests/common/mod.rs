//! The orientation errors that drive each `so3` branch, shared by the step-cost pins of the
//! operational laws (`step_cost_orientation.rs`) and the observer-based operational step
//! (`step_cost_smc.rs`).

use core::f64::consts::PI;
use iqv_compiler::emit::step_cost::{ExpBranch, LogBranch};

/// `runtime::Real::SMALL_ANGLE` of `Counted` (and `f64`).
pub const SMALL: f64 = 1e-4;

/// Desired `a` and current `b` orientations (rotation vectors) and the branches they drive.
#[derive(Debug)]
pub struct Case {
    pub a: [f64; 3],
    pub b: [f64; 3],
    pub exp_a: ExpBranch,
    pub exp_b: ExpBranch,
    pub log: LogBranch,
}

fn case(a: [f64; 3], b: [f64; 3], log: LogBranch) -> Case {
    let exp = |v: [f64; 3]| {
        if (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt() < SMALL {
            ExpBranch::Series
        } else {
            ExpBranch::Rodrigues
        }
    };
    Case {
        a,
        b,
        exp_a: exp(a),
        exp_b: exp(b),
        log,
    }
}

/// Every feasible combination: 4 `exp` pairs × 4 `log` branches, less the two near-π ones
/// with both `exp`s in the series band (their difference is below 2·SMALL_ANGLE).
pub fn cases() -> Vec<Case> {
    use LogBranch::{NearPi, Series, Skew};
    let no = NearPi { flip: false };
    let flip = NearPi { flip: true };
    let tiny = 0.9 * SMALL;
    vec![
        case([0.2 * SMALL, 0.0, 0.0], [0.0, 0.3 * SMALL, 0.0], Series),
        case([tiny, 0.0, 0.0], [-tiny, 0.0, 0.0], Skew),
        case([tiny, 0.0, 0.0], [1.1 * SMALL, 0.0, 0.0], Series),
        case([1.1 * SMALL, 0.0, 0.0], [tiny, 0.0, 0.0], Series),
        case([0.3, 0.2, -0.1], [0.3, 0.2, -0.1], Series),
        case([0.0, 0.0, 0.0], [0.5, 0.2, 0.0], Skew),
        case([0.1, -0.6, 0.2], [0.0, tiny, 0.0], Skew),
        case([0.5, 0.0, 0.0], [0.0, 0.4, 0.0], Skew),
        // exp(a) exp(b)ᵀ is a rotation about the dominant +x (no flip) or −x (flip) axis.
        case([2.5, 0.3, 0.0], [0.0, 0.0, 0.0], no),
        case([-2.5, -0.3, 0.0], [0.0, 0.0, 0.0], flip),
        case([0.0, 0.0, 0.0], [-2.5, 0.2, 0.1], no),
        case([tiny, 0.0, 0.0], [2.5, 0.2, 0.1], flip),
        case([1.5, 0.1, 0.0], [-1.5, 0.0, 0.1], no),
        case([-1.5, 0.0, 0.2], [1.5, -0.1, 0.0], flip),
        // Across π: two rotations about y 0.2 rad apart read as the short way (skew part).
        case([0.0, PI - 0.05, 0.0], [0.0, -(PI - 0.15), 0.0], Skew),
    ]
}

/// The branch `so3::log` took, read off the error block `e` it returned: the angle `|e|`, and
/// near π the sign of the dominant axis component (the symmetric part's column has a
/// nonnegative entry there, so a negative one is the flip).
pub fn taken(e: [f64; 3]) -> LogBranch {
    let theta = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
    if theta < SMALL {
        LogBranch::Series
    } else if theta < 2.0 * PI / 3.0 {
        LogBranch::Skew
    } else {
        let i = (0..3)
            .max_by(|&i, &j| e[i].abs().total_cmp(&e[j].abs()))
            .unwrap_or(0);
        LogBranch::NearPi { flip: e[i] < 0.0 }
    }
}
