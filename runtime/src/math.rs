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
