//! Rotations as rotation vectors (axis × angle, `|φ| ≤ π`): the SO(3) exponential and
//! logarithm, and the orientation difference of pose tasks, which never wraps.
//!
//! A task declared with the `orientation` coordinate (`coordinates: [x, y, z, orientation]`)
//! reports its link frame's rotation `R` as the rotation vector `φ = log R`, and its Jacobian
//! rows for those coordinates are the angular-velocity rows of the geometric Jacobian (base
//! coordinates). The controllers compare orientations by [`difference`]:
//! `φ_d ⊖ φ = log(R_d Rᵀ)`, the rotation that takes the current frame to the desired one,
//! expressed in the base frame, so that its rate is `ω_d − ω` near zero and its size is the
//! angle between the two frames (at most π), whatever the two rotation vectors are. Unlike a
//! difference of roll–pitch–yaw angles it has no ±π wrap and no singularity at pitch = ±π/2.
//!
//! The functions are generic over the scalar ([`Real`]); for `f64` they do the same operations
//! in the same order as the `f64`-only version did, so `f64` results are unchanged bit for bit.

use crate::real::Real;
use nalgebra::{Matrix3, Vector3};

// Below `S::SMALL_ANGLE` the series of `sin θ / θ` and `(1 − cos θ) / θ²` are used (1e-4 for
// f64, where their next terms are below 1e-17).

/// `exp(φ̂)`: the rotation by `|φ|` about `φ` (Rodrigues' formula).
#[must_use]
pub fn exp<S: Real>(phi: &Vector3<S>) -> Matrix3<S> {
    let t2 = phi.norm_squared();
    let t = t2.root();
    let (a, b) = if t < S::SMALL_ANGLE {
        (S::of(1.0) - t2 / S::of(6.0), S::of(0.5) - t2 / S::of(24.0))
    } else {
        let (s, c) = t.sincos();
        (s / t, (S::of(1.0) - c) / t2)
    };
    let k = phi.cross_matrix();
    Matrix3::identity() + k * a + k * k * b
}

/// `log R` as a rotation vector `φ` with `|φ| ≤ π`, for a rotation matrix `R`.
///
/// The angle comes from `atan2(‖vee(R − Rᵀ)‖/2, (tr R − 1)/2)`, accurate over `[0, π]`; the
/// axis from the skew part away from π and from the symmetric part `(R + Rᵀ)/2 − cos θ I =
/// (1 − cos θ) a aᵀ` near π, where the skew part vanishes (at exactly π, `φ` and `−φ` are the
/// same rotation; the sign follows the skew part while it is nonzero).
#[must_use]
pub fn log<S: Real>(r: &Matrix3<S>) -> Vector3<S> {
    let half = S::of(0.5);
    // vee(R − Rᵀ)/2 = sin θ · a.
    let v = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    ) * half;
    let s = v.norm();
    let c = (r.trace() - S::of(1.0)) * half;
    let theta = s.arctan2(c);
    if c > -half {
        // θ < 2π/3: the skew part carries the axis well.
        let k = if theta < S::SMALL_ANGLE {
            S::of(1.0) + theta * theta / S::of(6.0)
        } else {
            theta / s
        };
        return v * k;
    }
    // Near π: the column of the symmetric part with the largest diagonal entry (compared
    // exactly in f64, which orders NaN as `f64::total_cmp` does).
    let b = (r + r.transpose()) * half - Matrix3::identity() * c;
    let i = (0..3)
        .max_by(|&i, &j| b[(i, i)].wide().total_cmp(&b[(j, j)].wide()))
        .unwrap_or(0);
    let col = b.column(i).into_owned();
    let norm = col.norm();
    if norm.wide().is_nan() || norm <= S::of(0.0) {
        // Not a rotation (or NaN): pass the NaN/zero on rather than panic.
        return v * S::of(f64::NAN);
    }
    let mut axis = col / norm;
    if axis.dot(&v) < S::of(0.0) {
        axis = -axis;
    }
    axis * theta
}

/// `log R` of a row-major rotation matrix, as the generated `value` of an `orientation`
/// task writes it (the facades export it concretely, `codegen::rotation_vector`).
#[must_use]
pub fn rotation_vector<S: Real>(r: [[S; 3]; 3]) -> [S; 3] {
    let m = Matrix3::new(
        r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2],
    );
    let phi = log(&m);
    [phi[0], phi[1], phi[2]]
}

/// `a ⊖ b = log(exp(a) exp(b)ᵀ)`: the rotation vector, in base coordinates, of the rotation
/// that takes orientation `b` to orientation `a` (both rotation vectors). `|a ⊖ b| ≤ π` is the
/// angle between them, continuous in both however often either rotates through π.
#[must_use]
pub fn difference<S: Real>(a: &Vector3<S>, b: &Vector3<S>) -> Vector3<S> {
    log(&(exp(a) * exp(b).transpose()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;
    use nalgebra::{Rotation3, Unit};

    use crate::test_rng::Rng;

    impl Rng {
        fn unit(&mut self) -> Vector3<f64> {
            loop {
                let v = Vector3::new(self.next(), self.next(), self.next());
                let n = v.norm();
                if n > 0.1 && n <= 1.0 {
                    return v / n;
                }
            }
        }
    }

    fn rot(phi: &Vector3<f64>) -> Matrix3<f64> {
        Rotation3::from_scaled_axis(*phi).into_inner()
    }

    #[test]
    fn exp_matches_nalgebra_at_random_rotations() {
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
        for _ in 0..500 {
            let phi = rng.unit() * (PI * (rng.next() + 1.0) * 0.5);
            assert!((exp(&phi) - rot(&phi)).abs().max() < 1e-14, "{phi:?}");
        }
        for t in [0.0, 1e-12, 1e-6, 0.9e-4, 1.1e-4] {
            let phi = Vector3::new(0.3, -0.4, 0.866).normalize() * t;
            assert!((exp(&phi) - rot(&phi)).abs().max() < 1e-15, "{t}");
        }
    }

    /// Generic random rotations: nalgebra's own `scaled_axis` is the oracle.
    #[test]
    fn log_matches_nalgebra_scaled_axis_at_random_rotations() {
        let mut rng = Rng(42);
        for _ in 0..2000 {
            let axis = rng.unit();
            let angle = PI * (rng.next() + 1.0) * 0.5;
            let r = Rotation3::from_axis_angle(&Unit::new_normalize(axis), angle);
            let oracle = r.scaled_axis();
            let got = log(r.matrix());
            // nalgebra's axis from the skew part loses digits as sin θ → 0; compare where it
            // is well conditioned, and to the construction everywhere.
            if angle < 3.0 {
                assert!(
                    (got - oracle).norm() < 1e-12,
                    "{angle}: {got:?} vs {oracle:?}"
                );
            }
            assert!((got - axis * angle).norm() < 1e-9, "{angle}: {got:?}");
            assert!((exp(&got) - r.matrix()).abs().max() < 1e-14);
        }
    }

    #[test]
    fn log_near_zero() {
        let a = Vector3::new(1.0, 2.0, -2.0) / 3.0;
        for t in [0.0, 1e-300, 1e-15, 1e-10, 1e-6, 0.99e-4, 1.01e-4, 1e-3, 0.1] {
            let r = rot(&(a * t));
            let got = log(&r);
            assert!((got - a * t).norm() <= 1e-16 + 1e-14 * t, "{t}: {got:?}");
        }
        assert_eq!(log(&Matrix3::<f64>::identity()), Vector3::zeros());
    }

    /// θ → π from below, and exactly π, where the skew part vanishes: the symmetric part gives
    /// the axis; the oracle is the construction (nalgebra's `scaled_axis` degrades here).
    #[test]
    fn log_near_pi_against_the_construction() {
        let mut rng = Rng(7);
        for _ in 0..300 {
            let a = rng.unit();
            for eps in [0.0, 1e-14, 1e-10, 1e-7, 1e-4, 1e-2, 0.5, 1.047, 1.048] {
                let t = PI - eps;
                let r = rot(&(a * t));
                let got = log(&r);
                let err = (got - a * t).norm();
                if eps == 0.0 {
                    // φ and −φ are the same rotation at π.
                    let err = err.min((got + a * t).norm());
                    assert!(err < 1e-10, "π: {got:?} vs {:?}", a * t);
                } else {
                    // The axis' sign comes from sin θ ≈ ε: exact when the skew part is above
                    // rounding (ε ≳ 1e-15); θ itself is always accurate.
                    assert!(err < 1e-10, "π − {eps}: {got:?} vs {:?}", a * t);
                }
                assert!((got.norm() - t).abs() < 1e-12, "angle at π − {eps}");
                assert!((exp(&got) - r).abs().max() < 1e-14, "exp log at π − {eps}");
            }
        }
    }

    /// The tool-pointing-down case: two rotations near π about x, 0.2 rad apart across the
    /// wrap: the difference is the 0.2 rad between them, not 2π − 0.2.
    #[test]
    fn difference_across_pi_is_the_short_rotation() {
        let x = Vector3::x();
        let down = x * (PI - 0.05); // roll π − 0.05
        let target = -x * (PI - 0.15); // roll π + 0.15, read as −π + 0.15
        let e = difference(&target, &down);
        assert!((e - x * 0.2).norm() < 1e-12, "{e:?}");
        // Antisymmetric and zero on the diagonal.
        assert!((difference(&down, &target) + e).norm() < 1e-12);
        assert!(difference(&down, &down).norm() < 1e-15);
        // At random pairs: exp(a ⊖ b)·exp(b) = exp(a), and |a ⊖ b| ≤ π.
        let mut rng = Rng(99);
        for _ in 0..500 {
            let a = rng.unit() * (PI * (rng.next() + 1.0) * 0.5);
            let b = rng.unit() * (PI * (rng.next() + 1.0) * 0.5);
            let d = difference(&a, &b);
            assert!(d.norm() <= PI + 1e-12);
            assert!((exp(&d) * exp(&b) - exp(&a)).abs().max() < 1e-13);
        }
    }

    #[test]
    fn rotation_vector_reads_rows() {
        let phi = Vector3::new(0.1, -0.7, 0.4);
        let m = rot(&phi);
        let rows = [
            [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
            [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
            [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
        ];
        let got = rotation_vector(rows);
        assert!((Vector3::from(got) - phi).norm() < 1e-14);
    }

    #[test]
    fn non_finite_input_is_not_a_panic() {
        let r = Matrix3::from_element(f64::NAN);
        assert!(log(&r).iter().all(|x| x.is_nan()));
        assert!(log(&Matrix3::<f64>::zeros())
            .iter()
            .all(|x| !x.is_infinite()));
        let r = Matrix3::from_element(f32::NAN);
        assert!(log(&r).iter().all(|x| x.is_nan()));
    }

    /// The f32 functions agree with f64 to a few ε (relative to the angle) over the whole
    /// range, including the series band (θ < 0.01) and near π.
    #[test]
    fn f32_agrees_with_f64() {
        let mut rng = Rng(2024);
        let eps = f64::from(f32::EPSILON);
        for k in 0..3000 {
            let angle = match k % 3 {
                0 => PI * (rng.next() + 1.0) * 0.5,
                1 => 0.02 * (rng.next() + 1.0) * 0.5,
                _ => PI - 0.5 * (rng.next() + 1.0) * 0.5,
            };
            let phi = rng.unit() * angle;
            // Compare at the same (rounded) input, so only the computation differs.
            let phi32 = phi.map(|x| x as f32);
            let phi64 = phi32.map(f64::from);
            let e32 = exp(&phi32).map(f64::from);
            let e64 = exp(&phi64);
            assert!(
                (e32 - e64).amax() < 8.0 * eps,
                "exp at {angle}: {:e}",
                (e32 - e64).amax()
            );
            let r32 = e64.map(|x| x as f32);
            let l32 = log(&r32).map(f64::from);
            let l64 = log(&r32.map(f64::from));
            assert!(
                (l32 - l64).norm() < 64.0 * eps * (1.0 + angle),
                "log at {angle}: {:e}",
                (l32 - l64).norm()
            );
        }
        let rows = [[1.0f32, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]];
        let got = rotation_vector(rows);
        assert!(
            (got[0] - core::f32::consts::FRAC_PI_2).abs() < 4e-7,
            "{got:?}"
        );
        assert_eq!((got[1], got[2]), (0.0, 0.0));
    }
}
