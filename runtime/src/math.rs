//! Scalar math that works with `std` and with `libm` alike.
//!
//! `core` has no `sin`, `sqrt`, ... for `f64`; these wrappers pick `std`'s methods when the `std`
//! feature is on and `libm` otherwise, so generated code is identical in both builds.

macro_rules! unary {
    ($t:ty; $(#[$doc:meta] $name:ident => $libm:ident;)*) => {$(
        #[$doc]
        #[inline(always)]
        #[must_use]
        pub fn $name(x: $t) -> $t {
            #[cfg(feature = "std")]
            { x.$name() }
            #[cfg(not(feature = "std"))]
            { libm::$libm(x) }
        }
    )*};
}

unary! {
    f64;
    /// Sine.
    sin => sin;
    /// Cosine.
    cos => cos;
    /// Tangent.
    tan => tan;
    /// Square root.
    sqrt => sqrt;
    /// Exponential.
    exp => exp;
    /// Natural logarithm.
    ln => log;
    /// Hyperbolic tangent.
    tanh => tanh;
    /// Arcsine.
    asin => asin;
    /// Arccosine.
    acos => acos;
    /// Largest integer not above `x`.
    floor => floor;
}

/// Sine and cosine of the same angle, computed together.
#[inline(always)]
#[must_use]
pub fn sin_cos(x: f64) -> (f64, f64) {
    #[cfg(feature = "std")]
    {
        x.sin_cos()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::sincos(x)
    }
}

pub use crate::trig::sin_cos_n;

/// Four-quadrant arctangent of `y / x`.
#[inline(always)]
#[must_use]
pub fn atan2(y: f64, x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        y.atan2(x)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::atan2(y, x)
    }
}

/// `x` raised to the real power `y`.
#[inline(always)]
#[must_use]
pub fn powf(x: f64, y: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.powf(y)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::pow(x, y)
    }
}

/// Absolute value (in `core`).
#[inline(always)]
#[must_use]
pub fn abs(x: f64) -> f64 {
    x.abs()
}

/// Sign with `sign(±0) = 0`, as used by Coulomb friction (`f64::signum` gives `±1` at `±0`);
/// `sign(NaN)` is NaN.
#[inline(always)]
#[must_use]
pub fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        // ±0 → 0; NaN stays NaN, so a bad input is not turned into "no force".
        x * 0.0
    }
}

/// `a * b + c`, fused (one rounding) where the target has hardware FMA and the `std` feature
/// is on, `a * b + c` (two roundings) otherwise.
///
/// A software fused multiply-add is many times slower than the two operations it replaces, so
/// the fused form is used only where it is one instruction: `f64::mul_add` (std) lowers to
/// LLVM's `fma`, a single `vfmadd` under `cfg(target_feature = "fma")` (x86-64 with
/// `-C target-cpu=native` or `-C target-feature=+fma`), or `fmadd`, which every AArch64 CPU
/// has. Without std there is no
/// such path on stable Rust 1.95: `core::f64::math::mul_add` is unstable (`core_float_math`),
/// the `core::arch` FMA intrinsics need `unsafe` (forbidden in this crate), and `libm::fma`
/// selects an implementation at run time behind a function pointer (a call per operation), so
/// `no_std` builds use `a * b + c`. The results differ only by rounding (about an ulp).
#[inline(always)]
#[must_use]
pub fn mul_add(a: f64, b: f64, c: f64) -> f64 {
    #[cfg(all(feature = "std", any(target_feature = "fma", target_arch = "aarch64")))]
    {
        a.mul_add(b, c)
    }
    #[cfg(not(all(feature = "std", any(target_feature = "fma", target_arch = "aarch64"))))]
    {
        a * b + c
    }
}

/// The same functions for `f32` (the facade `codegen_f32` of single-precision generated code),
/// with `std`'s `f32` methods or `libm`'s `f32` functions (`sinf`, `sqrtf`, ...).
///
/// `mul_add` follows the `f64` policy above, for the same reasons. Facts that matter on a
/// single-precision microcontroller: without `std`, `libm`'s `sqrtf` is hardware only for
/// sse2, aarch64 and wasm (on `thumbv7em` it is integer code, not `VSQRT.F32`), and a fused
/// `VFMA.F32` is out of reach on stable Rust (`core::f32::math` is unstable).
pub mod f32 {
    unary! {
        f32;
        /// Sine.
        sin => sinf;
        /// Cosine.
        cos => cosf;
        /// Tangent.
        tan => tanf;
        /// Square root.
        sqrt => sqrtf;
        /// Exponential.
        exp => expf;
        /// Natural logarithm.
        ln => logf;
        /// Hyperbolic tangent.
        tanh => tanhf;
        /// Arcsine.
        asin => asinf;
        /// Arccosine.
        acos => acosf;
        /// Largest integer not above `x`.
        floor => floorf;
    }

    /// Sine and cosine of the same angle, computed together.
    #[inline(always)]
    #[must_use]
    pub fn sin_cos(x: f32) -> (f32, f32) {
        #[cfg(feature = "std")]
        {
            x.sin_cos()
        }
        #[cfg(not(feature = "std"))]
        {
            libm::sincosf(x)
        }
    }

    /// The batch form of [`sin_cos`] that generated code calls for its joint angles. In `f32`
    /// it is one library call per angle: the branch-free `f64` kernels of `crate::trig` have no
    /// single-precision counterpart yet.
    #[inline(always)]
    #[must_use]
    pub fn sin_cos_n<const K: usize>(x: [f32; K]) -> ([f32; K], [f32; K]) {
        let mut s = [0.0; K];
        let mut c = [0.0; K];
        for i in 0..K {
            (s[i], c[i]) = sin_cos(x[i]);
        }
        (s, c)
    }

    /// Four-quadrant arctangent of `y / x`.
    #[inline(always)]
    #[must_use]
    pub fn atan2(y: f32, x: f32) -> f32 {
        #[cfg(feature = "std")]
        {
            y.atan2(x)
        }
        #[cfg(not(feature = "std"))]
        {
            libm::atan2f(y, x)
        }
    }

    /// `x` raised to the real power `y`.
    #[inline(always)]
    #[must_use]
    pub fn powf(x: f32, y: f32) -> f32 {
        #[cfg(feature = "std")]
        {
            x.powf(y)
        }
        #[cfg(not(feature = "std"))]
        {
            libm::powf(x, y)
        }
    }

    /// Absolute value (in `core`).
    #[inline(always)]
    #[must_use]
    pub fn abs(x: f32) -> f32 {
        x.abs()
    }

    /// Sign with `sign(±0) = 0` and `sign(NaN) = NaN`, as [`super::sign`].
    #[inline(always)]
    #[must_use]
    pub fn sign(x: f32) -> f32 {
        if x > 0.0 {
            1.0
        } else if x < 0.0 {
            -1.0
        } else {
            x * 0.0
        }
    }

    /// `a * b + c`, fused under exactly the conditions of [`super::mul_add`].
    #[inline(always)]
    #[must_use]
    pub fn mul_add(a: f32, b: f32, c: f32) -> f32 {
        #[cfg(all(feature = "std", any(target_feature = "fma", target_arch = "aarch64")))]
        {
            a.mul_add(b, c)
        }
        #[cfg(not(all(feature = "std", any(target_feature = "fma", target_arch = "aarch64"))))]
        {
            a * b + c
        }
    }

    #[cfg(test)]
    mod tests {
        /// Distance in units in the last place (0 for equal values, also ±0).
        fn ulps(a: f32, b: f32) -> u32 {
            fn key(x: f32) -> i64 {
                // Sign-magnitude bits to a monotone integer line.
                let b = i64::from(x.to_bits() & 0x7fff_ffff);
                if x.is_sign_negative() {
                    -b
                } else {
                    b
                }
            }
            assert!(a.is_finite() && b.is_finite(), "{a} vs {b}");
            u32::try_from((key(a) - key(b)).unsigned_abs()).unwrap_or(u32::MAX)
        }

        /// `f(x)` in f32 against the f64 function at the same (exactly widened) point, rounded
        /// once: at most `tol` ulps apart on the grid.
        fn check(name: &str, f: fn(f32) -> f32, g: fn(f64) -> f64, lo: f32, hi: f32, tol: u32) {
            let n = 20_000;
            for i in 0..=n {
                let x = lo + (hi - lo) * (i as f32 / n as f32);
                let want = g(f64::from(x)) as f32;
                if want.is_finite() {
                    let (got, e) = (f(x), ulps(f(x), want));
                    assert!(
                        e <= tol,
                        "{name}({x:e}) = {got:e}, f64 gives {want:e}: {e} ulp"
                    );
                }
            }
        }

        #[test]
        fn ulps_counts_across_zero() {
            assert_eq!(ulps(1.0, 1.0 + f32::EPSILON), 1);
            assert_eq!(ulps(0.0, -0.0), 0);
            assert_eq!(ulps(f32::from_bits(1), -f32::from_bits(1)), 2);
            assert_eq!(ulps(1.0, 2.0), 1 << 23);
        }

        #[test]
        fn unary_functions_agree_with_f64_within_two_ulp() {
            use crate::math as m;
            check("sin", super::sin, m::sin, -10.0, 10.0, 2);
            check("cos", super::cos, m::cos, -10.0, 10.0, 2);
            check("tan", super::tan, m::tan, -1.5, 1.5, 2);
            check("sqrt", super::sqrt, m::sqrt, 0.0, 1e4, 0);
            check("exp", super::exp, m::exp, -80.0, 80.0, 2);
            check("ln", super::ln, m::ln, 1e-30, 1e30, 2);
            check("ln", super::ln, m::ln, 0.5, 2.0, 2);
            check("tanh", super::tanh, m::tanh, -10.0, 10.0, 2);
            check("asin", super::asin, m::asin, -1.0, 1.0, 2);
            check("acos", super::acos, m::acos, -1.0, 1.0, 2);
            check("floor", super::floor, m::floor, -100.0, 100.0, 0);
            check("abs", super::abs, m::abs, -3.0, 3.0, 0);
            check("sign", super::sign, m::sign, -3.0, 3.0, 0);
            check("sin_cos.0", |x| super::sin_cos(x).0, m::sin, -10.0, 10.0, 2);
            check("sin_cos.1", |x| super::sin_cos(x).1, m::cos, -10.0, 10.0, 2);
        }

        #[test]
        fn binary_functions_agree_with_f64_within_two_ulp() {
            let grid = |n: usize, lo: f32, hi: f32| {
                (0..=n).map(move |i| lo + (hi - lo) * (i as f32 / n as f32))
            };
            for y in grid(150, -5.0, 5.0) {
                for x in grid(150, -5.0, 5.0) {
                    let want = crate::math::atan2(f64::from(y), f64::from(x)) as f32;
                    let e = ulps(super::atan2(y, x), want);
                    assert!(e <= 2, "atan2({y:e}, {x:e}): {e} ulp");
                }
            }
            for x in grid(150, 0.01, 20.0) {
                for y in grid(150, -6.0, 6.0) {
                    let want = crate::math::powf(f64::from(x), f64::from(y)) as f32;
                    if want.is_finite() && want.abs() >= f32::MIN_POSITIVE {
                        let e = ulps(super::powf(x, y), want);
                        assert!(e <= 2, "powf({x:e}, {y:e}): {e} ulp");
                    }
                }
            }
            // mul_add: one rounding (fused) or two of a·b + c; a·b is exact in f64, so the
            // f64 value is the exact one to within its own rounding.
            for a in grid(60, -3.0, 3.0) {
                for b in grid(60, -2.0, 7.0) {
                    let c = 0.3f32;
                    let exact = f64::from(a) * f64::from(b) + f64::from(c);
                    let err = (f64::from(super::mul_add(a, b, c)) - exact).abs();
                    let bound = f64::from(f32::EPSILON) * (f64::from(a * b).abs() + 0.3);
                    assert!(err <= bound, "mul_add({a}, {b}, {c}): error {err:e}");
                }
            }
        }

        #[test]
        fn sign_of_zero_and_nan() {
            assert_eq!(super::sign(0.0), 0.0);
            assert_eq!(super::sign(-0.0), 0.0);
            assert_eq!(super::sign(-2.0), -1.0);
            assert!(super::sign(f32::NAN).is_nan());
        }
    }
}
