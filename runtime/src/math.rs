//! Scalar math that works with `std` and with `libm` alike.
//!
//! `core` has no `sin`, `sqrt`, ... for `f64`; these wrappers pick `std`'s methods when the `std`
//! feature is on and `libm` otherwise, so generated code is identical in both builds.

macro_rules! unary {
    ($(#[$doc:meta] $name:ident => $libm:ident;)*) => {$(
        #[$doc]
        #[inline(always)]
        #[must_use]
        pub fn $name(x: f64) -> f64 {
            #[cfg(feature = "std")]
            { x.$name() }
            #[cfg(not(feature = "std"))]
            { libm::$libm(x) }
        }
    )*};
}

unary! {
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
