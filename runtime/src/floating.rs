//! Configuration-space operations of a floating-base model (Pinocchio's free-flyer convention).
//!
//! A floating-base model with `n` joints has `n_q = n + 7` configuration coordinates and
//! `n_v = n + 6` velocity coordinates:
//!
//! - `q = [p_b (3) | quat (x, y, z, w) (4) | joints (n)]`: the base position in the world frame
//!   and the base orientation as a unit quaternion (base to world);
//! - `v = [v_b (3) | ω_b (3) | q̇_joints (n)]`: the linear velocity of the base origin and the
//!   angular velocity of the base, both **in the base frame**.
//!
//! So `q̇ ≠ v`: [`configuration_rate`] is the map `q̇ = G(q) v`, and a configuration moves along
//! a velocity by [`integrate`] (`q ⊕ v dt`, the SE(3) exponential on the base, the sum on the
//! joints), undone by [`difference`] (its logarithm). Rows 0..6 of `M v` are the robot's total
//! momentum in the base frame about the base origin; [`momentum_world`] turns them into the
//! world-frame momentum that a passive robot in zero gravity conserves.
//!
//! Sizes are const generics checked at compile time (`NQ == NV + 1`, `NV ≥ 6`).

use crate::real::Real;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// Compile-time check of the two sizes (evaluated when a function is instantiated).
struct Sizes<const NQ: usize, const NV: usize>;
impl<const NQ: usize, const NV: usize> Sizes<NQ, NV> {
    const OK: () = assert!(
        NV >= 6 && NQ == NV + 1,
        "floating base: need NQ == NV + 1 and NV >= 6"
    );
}

/// The total momentum in world axes: `linear = P`, `angular = L_O` about the world origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Momentum<S: Real> {
    /// Linear momentum `P` (world axes).
    pub linear: Vector3<S>,
    /// Angular momentum about the world origin `L_O = Σ (I ω + p × m ṗ)` (world axes).
    pub angular: Vector3<S>,
}

/// The rotation (base to world) of the quaternion `(x, y, z, w)`, assumed unit.
#[must_use]
pub fn rotation<S: Real>(quat: &[S; 4]) -> Matrix3<S> {
    let [x, y, z, w] = *quat;
    let one = S::of(1.0);
    let two = S::of(2.0);
    Matrix3::new(
        one - two * (y * y + z * z),
        two * (x * y - z * w),
        two * (x * z + y * w),
        two * (x * y + z * w),
        one - two * (x * x + z * z),
        two * (y * z - x * w),
        two * (x * z - y * w),
        two * (y * z + x * w),
        one - two * (x * x + y * y),
    )
}

fn base<S: Real, const NQ: usize>(q: &SVector<S, NQ>) -> (Vector3<S>, [S; 4]) {
    (Vector3::new(q[0], q[1], q[2]), [q[3], q[4], q[5], q[6]])
}

/// Hamilton product `a ⊗ b` of `(x, y, z, w)` quaternions.
fn mul<S: Real>(a: &[S; 4], b: &[S; 4]) -> [S; 4] {
    let (va, wa) = (Vector3::new(a[0], a[1], a[2]), a[3]);
    let (vb, wb) = (Vector3::new(b[0], b[1], b[2]), b[3]);
    let v = vb * wa + va * wb + va.cross(&vb);
    [v[0], v[1], v[2], wa * wb - va.dot(&vb)]
}

/// `q / |q|`; a zero or non-finite quaternion passes its NaN on (no panic).
fn normalize<S: Real>(q: &[S; 4]) -> [S; 4] {
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).root();
    [q[0] / n, q[1] / n, q[2] / n, q[3] / n]
}

/// The neutral configuration: base at the world origin, identity orientation, joints zero.
#[must_use]
pub fn neutral<S: Real, const NQ: usize>() -> SVector<S, NQ> {
    let mut q = SVector::zeros();
    q[6] = S::of(1.0);
    q
}

/// `q̇ = G(q) v`: `ṗ = R_b v_b`, `d quat/dt = ½ quat ⊗ (ω_b, 0)`, joints `q̇_j = v_j`.
///
/// Tangent to the unit sphere when `quat` is unit, so it is the rate that the configuration
/// functions of `q` (poses, `x(q)` of tasks) are differentiated along.
#[must_use]
pub fn configuration_rate<S: Real, const NQ: usize, const NV: usize>(
    q: &SVector<S, NQ>,
    v: &SVector<S, NV>,
) -> SVector<S, NQ> {
    let () = Sizes::<NQ, NV>::OK;
    let (_, quat) = base(q);
    let pd = rotation(&quat) * Vector3::new(v[0], v[1], v[2]);
    let half = S::of(0.5);
    let d = mul(&quat, &[v[3] * half, v[4] * half, v[5] * half, S::of(0.0)]);
    let mut out = SVector::zeros();
    out[0] = pd[0];
    out[1] = pd[1];
    out[2] = pd[2];
    out[3] = d[0];
    out[4] = d[1];
    out[5] = d[2];
    out[6] = d[3];
    for j in 6..NV {
        out[j + 1] = v[j];
    }
    out
}

/// `(B, C)` with `V(φ) = I + B φ̂ + C φ̂²`, the left Jacobian of SO(3): `B = (1 − cos θ)/θ²`,
/// `C = (θ − sin θ)/θ³`, series below `S::SMALL_ANGLE`.
fn left_jacobian_coefficients<S: Real>(theta2: S) -> (S, S) {
    let theta = theta2.root();
    if theta < S::SMALL_ANGLE {
        (
            S::of(0.5) - theta2 / S::of(24.0),
            S::of(1.0 / 6.0) - theta2 / S::of(120.0),
        )
    } else {
        let (s, c) = theta.sincos();
        ((S::of(1.0) - c) / theta2, (theta - s) / (theta2 * theta))
    }
}

/// `q ⊕ v dt`: the base moves by the SE(3) exponential of the base-frame twist `(v_b, ω_b) dt`
/// (`R ← R exp(ω_b dt)`, `p ← p + R V(ω_b dt) v_b dt`, exact for a constant twist), the joints
/// by `q_j + v_j dt`. The quaternion is renormalised, so rounding does not accumulate.
#[must_use]
pub fn integrate<S: Real, const NQ: usize, const NV: usize>(
    q: &SVector<S, NQ>,
    v: &SVector<S, NV>,
    dt: S,
) -> SVector<S, NQ> {
    let () = Sizes::<NQ, NV>::OK;
    let (p, quat) = base(q);
    let lin = Vector3::new(v[0], v[1], v[2]) * dt;
    let phi = Vector3::new(v[3], v[4], v[5]) * dt;
    let theta2 = phi.norm_squared();
    let (b, c) = left_jacobian_coefficients(theta2);
    let k = phi.cross_matrix();
    let step = (Matrix3::identity() + k * b + k * k * c) * lin;
    let p1 = p + rotation(&quat) * step;
    // exp(φ) as a quaternion: (sin(θ/2)/θ φ, cos(θ/2)).
    let theta = theta2.root();
    let (s, w) = if theta < S::SMALL_ANGLE {
        (
            S::of(0.5) - theta2 / S::of(48.0),
            S::of(1.0) - theta2 / S::of(8.0),
        )
    } else {
        let (sh, ch) = (theta * S::of(0.5)).sincos();
        (sh / theta, ch)
    };
    let dq = [phi[0] * s, phi[1] * s, phi[2] * s, w];
    let quat1 = normalize(&mul(&quat, &dq));
    let mut out = *q;
    for i in 0..3 {
        out[i] = p1[i];
    }
    for i in 0..4 {
        out[3 + i] = quat1[i];
    }
    for j in 6..NV {
        out[j + 1] = q[j + 1] + v[j] * dt;
    }
    out
}

/// `q1 ⊖ q0`: the velocity `v` with `integrate(q0, v, 1) = q1`, the base part the SE(3)
/// logarithm of `M0⁻¹ M1` (rotation angle at most π), the joints `q1_j − q0_j`. Both
/// quaternions are normalised first; `q` and `−q` give the same result.
#[must_use]
pub fn difference<S: Real, const NQ: usize, const NV: usize>(
    q0: &SVector<S, NQ>,
    q1: &SVector<S, NQ>,
) -> SVector<S, NV> {
    let () = Sizes::<NQ, NV>::OK;
    let (p0, quat0) = base(q0);
    let (p1, quat1) = base(q1);
    let r0t = rotation(&normalize(&quat0)).transpose();
    let r = r0t * rotation(&normalize(&quat1));
    let phi = crate::so3::log(&r);
    let theta2 = phi.norm_squared();
    // V(φ)⁻¹ = I − ½ φ̂ + D φ̂², D = (1 − (θ/2) cot(θ/2)) / θ²  (finite for θ ≤ π).
    let theta = theta2.root();
    let d = if theta < S::SMALL_ANGLE {
        S::of(1.0 / 12.0) + theta2 / S::of(720.0)
    } else {
        let (s, c) = theta.sincos();
        (S::of(1.0) - theta * s / (S::of(2.0) * (S::of(1.0) - c))) / theta2
    };
    let k = phi.cross_matrix();
    let lin = (Matrix3::identity() - k * S::of(0.5) + k * k * d) * (r0t * (p1 - p0));
    let mut out = SVector::zeros();
    for i in 0..3 {
        out[i] = lin[i];
        out[3 + i] = phi[i];
    }
    for j in 6..NV {
        out[j] = q1[j + 1] - q0[j + 1];
    }
    out
}

/// The total momentum in world axes from the mass matrix `M(q)` (`n_v × n_v`) and `v`.
///
/// Rows 0..6 of `M v` are `∂T/∂v_b` and `∂T/∂ω_b`: the linear momentum `h_lin` and the angular
/// momentum about the base origin `h_ang`, both in the base frame. In the world:
/// `P = R_b h_lin`, `L_O = R_b h_ang + p_b × P`.
#[must_use]
pub fn momentum_world<S: Real, const NQ: usize, const NV: usize>(
    q: &SVector<S, NQ>,
    mass_matrix: &SMatrix<S, NV, NV>,
    v: &SVector<S, NV>,
) -> Momentum<S> {
    let () = Sizes::<NQ, NV>::OK;
    let (p, quat) = base(q);
    let r = rotation(&quat);
    let h = mass_matrix.fixed_rows::<6>(0) * v;
    let linear = r * Vector3::new(h[0], h[1], h[2]);
    let angular = r * Vector3::new(h[3], h[4], h[5]) + p.cross(&linear);
    Momentum { linear, angular }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix6, UnitQuaternion, Vector6};

    use crate::test_rng::Rng;

    impl Rng {
        fn config(&mut self) -> SVector<f64, 9> {
            let mut q = SVector::<f64, 9>::from_fn(|_, _| 0.0);
            for i in 0..9 {
                q[i] = 2.0 * self.next();
            }
            let n = q.fixed_rows::<4>(3).norm();
            for i in 3..7 {
                q[i] /= n;
            }
            q
        }
        fn velocity(&mut self, scale: f64) -> SVector<f64, 8> {
            SVector::<f64, 8>::from_fn(|_, _| scale * self.next())
        }
    }

    /// Distance of configurations: positions, joints, and the quaternions up to sign (`q` and
    /// `−q` are the same rotation).
    fn dist(a: &SVector<f64, 9>, b: &SVector<f64, 9>) -> f64 {
        let (qa, qb) = (a.fixed_rows::<4>(3), b.fixed_rows::<4>(3));
        let mut d = (qa - qb).amax().min((qa + qb).amax());
        for i in [0, 1, 2, 7, 8] {
            d = d.max((a[i] - b[i]).abs());
        }
        d
    }

    #[test]
    fn rotation_matches_nalgebra() {
        let mut rng = Rng(7);
        for _ in 0..200 {
            let q = rng.config();
            let uq =
                UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[6], q[3], q[4], q[5]));
            let r = rotation(&[q[3], q[4], q[5], q[6]]);
            assert!((r - uq.to_rotation_matrix().into_inner()).amax() < 1e-15);
        }
    }

    /// `difference(q, integrate(q, v, 1)) = v` for rotations below π, and
    /// `integrate(q0, difference(q0, q1), 1) = q1` for any pair, at random states, small
    /// (series branch) and large twists.
    #[test]
    fn exp_log_round_trip() {
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
        let mut worst = (0.0f64, 0.0f64);
        for k in 0..2000 {
            let q = rng.config();
            let scale = [1e-7, 1e-5, 0.3, 1.7][k % 4];
            let v = rng.velocity(scale);
            if v.fixed_rows::<3>(3).norm() >= 3.1 {
                continue;
            }
            let q1 = integrate(&q, &v, 1.0);
            assert!((q1.fixed_rows::<4>(3).norm() - 1.0).abs() < 1e-15);
            let back: SVector<f64, 8> = difference(&q, &q1);
            worst.0 = worst.0.max((back - v).amax());
            let q2 = rng.config();
            let d: SVector<f64, 8> = difference(&q, &q2);
            worst.1 = worst.1.max(dist(&integrate(&q, &d, 1.0), &q2));
        }
        assert!(worst.0 < 1e-13, "log(exp(v)) - v: {:e}", worst.0);
        assert!(worst.1 < 1e-13, "exp(log(q1)) vs q1: {:e}", worst.1);
    }

    /// A constant base twist is a screw motion: integrating it in many small steps gives the
    /// same configuration as one step (the exponential is exact, not first order).
    #[test]
    fn integrate_composes_along_a_constant_twist() {
        let mut rng = Rng(11);
        let q = rng.config();
        let v = rng.velocity(1.5);
        let mut qs = q;
        for _ in 0..1000 {
            qs = integrate(&qs, &v, 1e-3);
        }
        let q1 = integrate(&q, &v, 1.0);
        assert!(dist(&qs, &q1) < 1e-12, "{:e}", dist(&qs, &q1));
    }

    /// `G(q) v` equals the central difference of `t ↦ integrate(q, v, t)` at 0.
    #[test]
    fn rate_matches_finite_differences_of_integrate() {
        let mut rng = Rng(3);
        let h = 1e-5;
        let mut worst = 0.0f64;
        for _ in 0..200 {
            let q = rng.config();
            let v = rng.velocity(2.0);
            let fd = (integrate(&q, &v, h) - integrate(&q, &v, -h)) / (2.0 * h);
            let g = configuration_rate(&q, &v);
            worst = worst.max((fd - g).amax());
            // Tangent to the unit sphere.
            assert!(g.fixed_rows::<4>(3).dot(&q.fixed_rows::<4>(3)).abs() < 1e-15);
        }
        assert!(worst < 1e-9, "{worst:e}");
    }

    #[test]
    fn neutral_is_identity() {
        let q: SVector<f64, 9> = neutral();
        assert_eq!(rotation(&[q[3], q[4], q[5], q[6]]), Matrix3::identity());
        assert_eq!(q.amax(), 1.0);
        let v: SVector<f64, 8> = difference(&q, &q);
        assert_eq!(v.amax(), 0.0);
    }

    /// One rigid body (mass `m`, centre of mass `c` and inertia `I_c` about it, in the base
    /// frame): `M` is its spatial inertia about the base origin, and the momentum computed by
    /// hand is `P = m ṗ_c` (`ṗ_c = R(v + ω × c)`) and `L_O = R I_c ω + p_c × P`.
    #[test]
    fn momentum_of_a_single_rigid_body_by_hand() {
        let mut rng = Rng(5);
        for _ in 0..50 {
            let m = 1.0 + rng.next().abs();
            let c = Vector3::new(rng.next(), rng.next(), rng.next()) * 0.3;
            let a = Matrix3::from_fn(|_, _| rng.next());
            let ic = a * a.transpose() + Matrix3::identity() * 0.1;
            let cx = c.cross_matrix();
            let mut mm = Matrix6::zeros();
            mm.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&(Matrix3::identity() * m));
            mm.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-cx * m));
            mm.fixed_view_mut::<3, 3>(3, 0).copy_from(&(cx * m));
            mm.fixed_view_mut::<3, 3>(3, 3)
                .copy_from(&(ic - cx * cx * m));
            let q7 = rng.config();
            let q = SVector::<f64, 7>::from_fn(|i, _| q7[i]);
            let v = Vector6::from_fn(|_, _| rng.next());
            let got = momentum_world(&q, &mm, &v);
            let r = rotation(&[q[3], q[4], q[5], q[6]]);
            let (vb, w) = (
                Vector3::new(v[0], v[1], v[2]),
                Vector3::new(v[3], v[4], v[5]),
            );
            let p_c = Vector3::new(q[0], q[1], q[2]) + r * c;
            let lin = r * (vb + w.cross(&c)) * m;
            let ang = r * ic * w + p_c.cross(&lin);
            assert!((got.linear - lin).amax() < 1e-13);
            assert!((got.angular - ang).amax() < 1e-13);
        }
    }

    #[test]
    fn non_finite_is_not_a_panic() {
        let q = SVector::<f64, 9>::from_element(f64::NAN);
        let v = SVector::<f64, 8>::from_element(1.0);
        assert!(integrate(&q, &v, 0.1).iter().all(|x| x.is_nan()));
        let z = SVector::<f64, 9>::zeros();
        let d: SVector<f64, 8> = difference(&z, &z);
        assert!(d.fixed_rows::<3>(3).iter().all(|x| x.is_nan()));
    }

    #[test]
    fn f32_agrees_with_f64() {
        let mut rng = Rng(9);
        for _ in 0..200 {
            let q = rng.config();
            let v = rng.velocity(1.0);
            let q32 = q.map(|x| x as f32);
            let v32 = v.map(|x| x as f32);
            let a = integrate(&q32, &v32, 0.01).map(f64::from);
            let b = integrate(&q32.map(f64::from), &v32.map(f64::from), 0.01);
            assert!((a - b).amax() < 1e-5, "{:e}", (a - b).amax());
        }
    }
}
