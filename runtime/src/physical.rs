//! Building link inertias back from standard parameters (issue 12): the generated
//! `from_standard_parameters` calls [`link_from_standard`] per link and reports a non-physical
//! vector as [`NonPhysicalParameters`], never by panicking.

use core::fmt;

/// Why a standard-parameter vector describes no rigid body (or no value of the model's
/// parameters).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NonPhysicalKind {
    /// A NaN or infinite value.
    NotFinite,
    /// `m < 0`.
    NegativeMass,
    /// `m = 0` with a non-zero first moment `m c`.
    MasslessWithFirstMoment,
    /// The inertia about the centre of mass is not positive semi-definite.
    NotPositiveSemidefinite,
    /// The principal moments about the centre of mass violate the triangle inequality.
    TriangleInequality,
    /// A negative viscous or Coulomb friction coefficient.
    NegativeFriction,
    /// The value is physical, but the model file fixes this field to an expression (a
    /// constant, a shared or compound parameter) that the new parameters do not reproduce.
    NotRepresentable,
}

/// A non-physical standard-parameter vector: which link (or joint, for friction) and why.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NonPhysicalParameters {
    /// The link's name (the joint's for friction).
    pub link: &'static str,
    pub kind: NonPhysicalKind,
}

impl fmt::Display for NonPhysicalParameters {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let why = match self.kind {
            NonPhysicalKind::NotFinite => "a standard parameter is not finite",
            NonPhysicalKind::NegativeMass => "the mass is negative",
            NonPhysicalKind::MasslessWithFirstMoment => "the mass is zero but m·c is not",
            NonPhysicalKind::NotPositiveSemidefinite => {
                "the inertia about the centre of mass is not positive semi-definite"
            }
            NonPhysicalKind::TriangleInequality => {
                "the principal moments violate the triangle inequality"
            }
            NonPhysicalKind::NegativeFriction => "a friction coefficient is negative",
            NonPhysicalKind::NotRepresentable => {
                "the model file fixes this value and the parameters do not reproduce it"
            }
        };
        write!(f, "`{}`: {why}", self.link)
    }
}

impl core::error::Error for NonPhysicalParameters {}

/// Whether the symmetric `a` (`[xx, yy, zz, xy, xz, yz]`) is positive semi-definite, by its
/// seven principal minors, each against a tolerance relative to `a`'s scale.
fn psd(a: [f64; 6]) -> bool {
    let [xx, yy, zz, xy, xz, yz] = a;
    let s = a.iter().fold(0.0f64, |m, x| m.max(crate::math::abs(*x)));
    let t = 1e-12;
    let d2 = [xx * yy - xy * xy, xx * zz - xz * xz, yy * zz - yz * yz];
    let d3 = xx * (yy * zz - yz * yz) - xy * (xy * zz - yz * xz) + xz * (xy * yz - yy * xz);
    [xx, yy, zz].iter().all(|&d| d >= -t * s)
        && d2.iter().all(|&d| d >= -t * s * s)
        && d3 >= -t * s * s * s
}

/// The model-file fields of a link, `[m, c_x, c_y, c_z, I_xx, I_yy, I_zz, I_xy, I_xz, I_yz]`
/// (centre of mass and inertia about it, link-frame axes), from its ten standard parameters
/// `[m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz]` (inertia about the link-frame
/// origin). `triangle` also requires the triangle inequality of the principal moments (the
/// positive semi-definiteness of `½ tr(I) 1 − I`).
pub fn link_from_standard(
    link: &'static str,
    v: &[f64; 10],
    triangle: bool,
) -> Result<[f64; 10], NonPhysicalParameters> {
    let err = |kind| NonPhysicalParameters { link, kind };
    if v.iter().any(|x| !x.is_finite()) {
        return Err(err(NonPhysicalKind::NotFinite));
    }
    let m = v[0];
    let h = [v[1], v[2], v[3]];
    let hn = h.iter().fold(0.0f64, |a, x| a.max(crate::math::abs(*x)));
    if m < 0.0 {
        return Err(err(NonPhysicalKind::NegativeMass));
    }
    let c = if m == 0.0 {
        if hn > 0.0 {
            return Err(err(NonPhysicalKind::MasslessWithFirstMoment));
        }
        [0.0; 3]
    } else {
        [h[0] / m, h[1] / m, h[2] / m]
    };
    // I_c = Ī − m (|c|² 1 − c cᵀ), Ī = [xx, xy, yy, xz, yz, zz] in π's order.
    let cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
    let ic = [
        v[4] - m * (cc - c[0] * c[0]),
        v[6] - m * (cc - c[1] * c[1]),
        v[9] - m * (cc - c[2] * c[2]),
        v[5] + m * c[0] * c[1],
        v[7] + m * c[0] * c[2],
        v[8] + m * c[1] * c[2],
    ];
    if !psd(ic) {
        return Err(err(NonPhysicalKind::NotPositiveSemidefinite));
    }
    if triangle {
        let half = 0.5 * (ic[0] + ic[1] + ic[2]);
        let sigma = [
            half - ic[0],
            half - ic[1],
            half - ic[2],
            -ic[3],
            -ic[4],
            -ic[5],
        ];
        if !psd(sigma) {
            return Err(err(NonPhysicalKind::TriangleInequality));
        }
    }
    Ok([
        m, c[0], c[1], c[2], ic[0], ic[1], ic[2], ic[3], ic[4], ic[5],
    ])
}

/// Whether the model's fields `have` (recomputed from the new parameters) reproduce `want`, to
/// a tolerance relative to the largest of `want` (pass one group of like quantities: the mass,
/// the centre of mass, the inertia).
pub fn reproduces(have: &[f64], want: &[f64]) -> bool {
    let s = want.iter().fold(0.0f64, |m, x| m.max(crate::math::abs(*x)));
    have.len() == want.len()
        && have
            .iter()
            .zip(want)
            .all(|(h, w)| crate::math::abs(h - w) <= 1e-9 * s)
}

/// [`reproduces`] for a single-precision model: its fields are recomputed from parameters
/// rounded to `f32` (relative error up to `2⁻²⁴ ≈ 6e-8` each, more for a compound field), so
/// the tolerance is `1e-6` (about 8 `f32` ε) of the largest of `want`.
pub fn reproduces_f32(have: &[f64], want: &[f64]) -> bool {
    let s = want.iter().fold(0.0f64, |m, x| m.max(crate::math::abs(*x)));
    have.len() == want.len()
        && have
            .iter()
            .zip(want)
            .all(|(h, w)| crate::math::abs(h - w) <= 1e-6 * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn standard(m: f64, c: [f64; 3], ic: [f64; 6]) -> [f64; 10] {
        let cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
        [
            m,
            m * c[0],
            m * c[1],
            m * c[2],
            ic[0] + m * (cc - c[0] * c[0]),
            ic[3] - m * c[0] * c[1],
            ic[1] + m * (cc - c[1] * c[1]),
            ic[4] - m * c[0] * c[2],
            ic[5] - m * c[1] * c[2],
            ic[2] + m * (cc - c[2] * c[2]),
        ]
    }

    #[test]
    fn round_trip_and_rejections() {
        let ic = [0.3, 0.4, 0.5, 0.01, -0.02, 0.03];
        let v = standard(2.0, [0.1, -0.2, 0.3], ic);
        let f = link_from_standard("l", &v, true).unwrap();
        let want = [2.0, 0.1, -0.2, 0.3, 0.3, 0.4, 0.5, 0.01, -0.02, 0.03];
        for (a, b) in f.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{f:?}");
        }
        let kind = |v: &[f64; 10], t| link_from_standard("l", v, t).unwrap_err().kind;
        let mut neg = v;
        neg[0] = -1.0;
        assert_eq!(kind(&neg, true), NonPhysicalKind::NegativeMass);
        let mut nan = v;
        nan[7] = f64::NAN;
        assert_eq!(kind(&nan, true), NonPhysicalKind::NotFinite);
        let massless = [0.0, 0.1, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0];
        assert_eq!(
            kind(&massless, true),
            NonPhysicalKind::MasslessWithFirstMoment
        );
        let indefinite = standard(1.0, [0.0; 3], [1.0, 1.0, -0.1, 0.0, 0.0, 0.0]);
        assert_eq!(
            kind(&indefinite, true),
            NonPhysicalKind::NotPositiveSemidefinite
        );
        // 0.066 + 0.0125 < 0.086 (PUMA link 3 as published): PSD, but no rigid body.
        let tri = standard(4.8, [0.0; 3], [0.066, 0.086, 0.0125, 0.0, 0.0, 0.0]);
        assert_eq!(kind(&tri, true), NonPhysicalKind::TriangleInequality);
        assert!(link_from_standard("l", &tri, false).is_ok());
        // A massless link with a rotational inertia only (PUMA link 1) is accepted.
        let rot = [0.0, 0.0, 0.0, 0.0, 0.175, 0.0, 0.35, 0.0, 0.0, 0.175];
        assert!(link_from_standard("l", &rot, true).is_ok());
    }
}
