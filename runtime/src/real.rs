//! The scalar the runtime's traits are generic over: `f64` (the default everywhere) or `f32`
//! (single-precision FPUs, issue 15).
//!
//! [`Real`] is nalgebra's [`RealField`] (the controllers need `cholesky` and `try_inverse`)
//! plus `Copy` (simba's scalars are only `Clone`) and a few methods of our own. Those have
//! names simba does not use (`root`, not `sqrt`), so a call in generic code never resolves to
//! simba's math: for `f32` without `std`, simba's `mul_add` is `libm::fmaf`, a software FMA
//! many times slower than `a * b + c`. Ours go through [`crate::math`], whose dispatch policy
//! (fused only where it is one instruction) is the same for both scalars.
//!
//! Errors and reports stay `f64`: a failed pivot stores `x.wide()`, which is exact.

use core::fmt::LowerExp;
use nalgebra::RealField;

/// A floating-point scalar of the runtime: implemented for `f32` and `f64` only.
pub trait Real: RealField + Copy + LowerExp {
    /// `"f32"` or `"f64"`.
    const NAME: &'static str;
    /// The machine epsilon (the distance from 1 to the next larger number).
    const EPS: Self;
    /// Relative pivot size below which a rank-revealing factorization calls a matrix singular.
    const RANK_TOL: Self;
    /// Below this angle the two-term series of `sin θ / θ` and `(1 − cos θ) / θ²` are exact
    /// to this scalar's rounding ([`crate::so3`]).
    const SMALL_ANGLE: Self;

    /// The nearest value of this scalar (exact for `f64`, round to nearest for `f32`).
    fn of(x: f64) -> Self;
    /// The exact `f64` value.
    fn wide(self) -> f64;
    /// `self * b + c`, fused only where that is one instruction ([`crate::math::mul_add`]).
    #[must_use]
    fn fmadd(self, b: Self, c: Self) -> Self;
    /// `(sin self, cos self)`.
    fn sincos(self) -> (Self, Self);
    /// Square root.
    #[must_use]
    fn root(self) -> Self;
    /// Four-quadrant arctangent of `self / x` (`self` is `y`).
    #[must_use]
    fn arctan2(self, x: Self) -> Self;
    /// Sign with `sgn(±0) = 0` and `sgn(NaN) = NaN` ([`crate::math::sign`]).
    #[must_use]
    fn sgn(self) -> Self;
    /// `e^self` (not `exp`: simba's `ComplexField::exp` would make `x.exp()` ambiguous, and
    /// for `f32` without `std` simba's is not the facade's).
    #[must_use]
    fn exponential(self) -> Self;
    /// `self` raised to the real power `y` ([`crate::math::powf`]).
    #[must_use]
    fn pow(self, y: Self) -> Self;
}

impl Real for f64 {
    const NAME: &'static str = "f64";
    const EPS: Self = f64::EPSILON;
    const RANK_TOL: Self = 1e-12;
    const SMALL_ANGLE: Self = 1e-4;

    #[inline(always)]
    fn of(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn wide(self) -> f64 {
        self
    }
    #[inline(always)]
    fn fmadd(self, b: Self, c: Self) -> Self {
        crate::math::mul_add(self, b, c)
    }
    #[inline(always)]
    fn sincos(self) -> (Self, Self) {
        crate::math::sin_cos(self)
    }
    #[inline(always)]
    fn root(self) -> Self {
        crate::math::sqrt(self)
    }
    #[inline(always)]
    fn arctan2(self, x: Self) -> Self {
        crate::math::atan2(self, x)
    }
    #[inline(always)]
    fn sgn(self) -> Self {
        crate::math::sign(self)
    }
    #[inline(always)]
    fn exponential(self) -> Self {
        crate::math::exp(self)
    }
    #[inline(always)]
    fn pow(self, y: Self) -> Self {
        crate::math::powf(self, y)
    }
}

impl Real for f32 {
    const NAME: &'static str = "f32";
    const EPS: Self = f32::EPSILON;
    // About 1000 ε, as 1e-12 is for f64 (4500 ε).
    const RANK_TOL: Self = 1e-4;
    // The series' next terms (θ⁴/120, θ⁴/720) are below f32's ε/2 for θ < 0.01.
    const SMALL_ANGLE: Self = 1e-2;

    #[inline(always)]
    fn of(x: f64) -> Self {
        // Round to nearest, ties to even; out of range gives ±inf, NaN stays NaN.
        #[allow(clippy::cast_possible_truncation)]
        let y = x as f32;
        y
    }
    #[inline(always)]
    fn wide(self) -> f64 {
        f64::from(self)
    }
    #[inline(always)]
    fn fmadd(self, b: Self, c: Self) -> Self {
        crate::math::f32::mul_add(self, b, c)
    }
    #[inline(always)]
    fn sincos(self) -> (Self, Self) {
        crate::math::f32::sin_cos(self)
    }
    #[inline(always)]
    fn root(self) -> Self {
        crate::math::f32::sqrt(self)
    }
    #[inline(always)]
    fn arctan2(self, x: Self) -> Self {
        crate::math::f32::atan2(self, x)
    }
    #[inline(always)]
    fn sgn(self) -> Self {
        crate::math::f32::sign(self)
    }
    #[inline(always)]
    fn exponential(self) -> Self {
        crate::math::f32::exp(self)
    }
    #[inline(always)]
    fn pow(self, y: Self) -> Self {
        crate::math::f32::powf(self, y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every f32 class survives the trip through f64: normal, subnormal, ±0, ±inf, extremes.
    #[test]
    fn f32_round_trips_through_wide() {
        let special = [
            0.0f32,
            -0.0,
            f32::MIN_POSITIVE,
            f32::MIN_POSITIVE / 3.0, // subnormal
            f32::from_bits(1),       // smallest subnormal
            f32::MAX,
            f32::MIN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::EPSILON,
            0.1,
            -1.5e-7,
        ];
        for x in special {
            assert_eq!(f32::of(x.wide()).to_bits(), x.to_bits(), "{x:e}");
        }
        // A grid over every binade (bits stepped by a prime, so mantissas vary too).
        let mut bits = 0u32;
        while bits < 0x7f80_0000 {
            for x in [f32::from_bits(bits), -f32::from_bits(bits)] {
                assert_eq!(f32::of(x.wide()).to_bits(), x.to_bits(), "{x:e}");
            }
            bits += 65_521;
        }
        assert!(f32::of(f32::NAN.wide()).is_nan());
    }

    /// `of` rounds to nearest, ties to even, and overflows to infinity.
    #[test]
    fn f32_of_rounds_to_nearest() {
        assert_eq!(f32::of(0.1), 0.1f32);
        let one_ulp = f64::from(f32::EPSILON);
        // Halfway between 1 and the next f32: ties to the even mantissa (1).
        assert_eq!(f32::of(1.0 + one_ulp / 2.0), 1.0);
        // Just above halfway rounds up.
        assert_eq!(f32::of(1.0 + one_ulp * 0.5000001), 1.0 + f32::EPSILON);
        // Halfway between 1 + ε and 1 + 2ε: ties to even (1 + 2ε).
        assert_eq!(f32::of(1.0 + one_ulp * 1.5), 1.0 + 2.0 * f32::EPSILON);
        assert_eq!(f32::of(1e39), f32::INFINITY);
        assert_eq!(f32::of(-1e39), f32::NEG_INFINITY);
        assert_eq!(f32::of(1e-50), 0.0);
        assert!(f32::of(f64::NAN).is_nan());
    }

    #[test]
    fn f64_conversions_are_the_identity() {
        for x in [0.0, -0.0, 0.1, 1e300, -1e-310, f64::MAX, f64::INFINITY] {
            assert_eq!(f64::of(x).to_bits(), x.to_bits());
            assert_eq!(x.wide().to_bits(), x.to_bits());
        }
    }

    /// The methods reach the same math as the facades, for both scalars.
    #[test]
    fn methods_dispatch_to_the_math_module() {
        for x in [-2.5f64, -0.3, 0.0, 0.7, 3.0] {
            assert_eq!(x.sincos(), crate::math::sin_cos(x));
            assert_eq!(x.abs().root(), crate::math::sqrt(x.abs()));
            assert_eq!(x.arctan2(0.4), crate::math::atan2(x, 0.4));
            assert_eq!(x.sgn(), crate::math::sign(x));
            assert_eq!(x.exponential(), crate::math::exp(x));
            assert_eq!(x.abs().pow(0.7), crate::math::powf(x.abs(), 0.7));
            assert_eq!(x.fmadd(1.5, -0.25), crate::math::mul_add(x, 1.5, -0.25));
            let y = f32::of(x);
            assert_eq!(y.sincos(), crate::math::f32::sin_cos(y));
            assert_eq!(y.abs().root(), crate::math::f32::sqrt(y.abs()));
            assert_eq!(y.arctan2(0.4), crate::math::f32::atan2(y, 0.4));
            assert_eq!(y.sgn(), crate::math::f32::sign(y));
            assert_eq!(y.exponential(), crate::math::f32::exp(y));
            assert_eq!(y.abs().pow(0.7), crate::math::f32::powf(y.abs(), 0.7));
            assert_eq!(
                y.fmadd(1.5, -0.25),
                crate::math::f32::mul_add(y, 1.5, -0.25)
            );
        }
        assert_eq!(<f32 as Real>::NAME, "f32");
        assert_eq!(<f64 as Real>::NAME, "f64");
    }
}
