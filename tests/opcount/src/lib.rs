//! [`Counted`]: an `f64` that counts its floating-point operations (issue 15), so a test can
//! run the runtime's generic code (the fixed-rate step) and pin its operation count.
//!
//! Every operation computes in `f64` (the values are the `f64` code's) and bumps a per-thread
//! counter in the categories of the compiler's `OpStats`: `add` (also subtraction), `mul`,
//! `div`, `fma` (`Real::fmadd`), `neg`, `sqrt`, `sin_cos`, `other` (every other function).
//! Comparisons, copies and conversions (`Real::of`, `wide`, `from_f64`) are free, as in
//! `iqv stats`. [`count`] runs a closure and returns what it did.

pub mod stub;

use approx::{AbsDiffEq, RelativeEq, UlpsEq};
use core::cell::Cell;
use core::fmt;
use core::ops::{
    Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Rem, RemAssign, Sub, SubAssign,
};
use iqv_runtime::Real;
use num_traits::{FromPrimitive, Num, One, Signed, Zero};
use simba::scalar::{ComplexField, Field, RealField, SubsetOf};
use simba::simd::SimdValue;

/// Operations counted by [`count`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    pub add: usize,
    pub mul: usize,
    pub div: usize,
    pub fma: usize,
    pub neg: usize,
    pub sqrt: usize,
    pub sin_cos: usize,
    pub other: usize,
}

thread_local! {
    static COUNTS: Cell<Counts> = const { Cell::new(Counts {
        add: 0, mul: 0, div: 0, fma: 0, neg: 0, sqrt: 0, sin_cos: 0, other: 0,
    }) };
}

fn bump(f: impl FnOnce(&mut Counts)) {
    COUNTS.with(|c| {
        let mut v = c.get();
        f(&mut v);
        c.set(v);
    });
}

/// Runs `f` and returns its result with the operations it performed on [`Counted`] values.
pub fn count<R>(f: impl FnOnce() -> R) -> (R, Counts) {
    let before = COUNTS.with(|c| c.replace(Counts::default()));
    let r = f();
    let got = COUNTS.with(|c| c.replace(before));
    (r, got)
}

/// An `f64` that counts its operations (see the crate docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, PartialOrd)]
pub struct Counted(pub f64);

impl fmt::Display for Counted {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(&self.0, f)
    }
}

impl fmt::LowerExp for Counted {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::LowerExp::fmt(&self.0, f)
    }
}

macro_rules! binary {
    ($($tr:ident $m:ident $atr:ident $am:ident $op:tt $field:ident;)*) => {$(
        impl $tr for Counted {
            type Output = Counted;
            #[inline]
            // The `+= 1` is the counter, not the operation.
            #[allow(clippy::suspicious_arithmetic_impl)]
            fn $m(self, o: Counted) -> Counted {
                bump(|c| c.$field += 1);
                Counted(self.0 $op o.0)
            }
        }
        impl $atr for Counted {
            #[inline]
            fn $am(&mut self, o: Counted) {
                *self = $tr::$m(*self, o);
            }
        }
    )*};
}

binary! {
    Add add AddAssign add_assign + add;
    Sub sub SubAssign sub_assign - add;
    Mul mul MulAssign mul_assign * mul;
    Div div DivAssign div_assign / div;
    Rem rem RemAssign rem_assign % other;
}

impl Neg for Counted {
    type Output = Counted;
    #[inline]
    #[allow(clippy::suspicious_arithmetic_impl)]
    fn neg(self) -> Counted {
        bump(|c| c.neg += 1);
        Counted(-self.0)
    }
}

impl Zero for Counted {
    fn zero() -> Self {
        Counted(0.0)
    }
    fn is_zero(&self) -> bool {
        self.0 == 0.0
    }
}

impl One for Counted {
    fn one() -> Self {
        Counted(1.0)
    }
}

impl Num for Counted {
    type FromStrRadixErr = num_traits::ParseFloatError;
    fn from_str_radix(s: &str, radix: u32) -> Result<Self, Self::FromStrRadixErr> {
        f64::from_str_radix(s, radix).map(Counted)
    }
}

impl Signed for Counted {
    fn abs(&self) -> Self {
        bump(|c| c.other += 1);
        Counted(self.0.abs())
    }
    fn abs_sub(&self, o: &Self) -> Self {
        bump(|c| c.other += 1);
        Counted(Signed::abs_sub(&self.0, &o.0))
    }
    fn signum(&self) -> Self {
        bump(|c| c.other += 1);
        Counted(Signed::signum(&self.0))
    }
    fn is_positive(&self) -> bool {
        self.0 > 0.0
    }
    fn is_negative(&self) -> bool {
        self.0 < 0.0
    }
}

impl FromPrimitive for Counted {
    fn from_i64(n: i64) -> Option<Self> {
        f64::from_i64(n).map(Counted)
    }
    fn from_u64(n: u64) -> Option<Self> {
        f64::from_u64(n).map(Counted)
    }
    fn from_f64(n: f64) -> Option<Self> {
        Some(Counted(n))
    }
}

impl AbsDiffEq for Counted {
    type Epsilon = Counted;
    fn default_epsilon() -> Self {
        Counted(f64::EPSILON)
    }
    fn abs_diff_eq(&self, o: &Self, eps: Self) -> bool {
        self.0.abs_diff_eq(&o.0, eps.0)
    }
}

impl RelativeEq for Counted {
    fn default_max_relative() -> Self {
        Counted(f64::default_max_relative())
    }
    fn relative_eq(&self, o: &Self, eps: Self, rel: Self) -> bool {
        self.0.relative_eq(&o.0, eps.0, rel.0)
    }
}

impl UlpsEq for Counted {
    fn default_max_ulps() -> u32 {
        f64::default_max_ulps()
    }
    fn ulps_eq(&self, o: &Self, eps: Self, ulps: u32) -> bool {
        self.0.ulps_eq(&o.0, eps.0, ulps)
    }
}

impl SimdValue for Counted {
    const LANES: usize = 1;
    type Element = Counted;
    type SimdBool = bool;
    fn splat(val: Self) -> Self {
        val
    }
    fn extract(&self, _: usize) -> Self {
        *self
    }
    // simba declares these `unsafe`; the bodies are safe (one lane).
    #[allow(unsafe_code)]
    unsafe fn extract_unchecked(&self, _: usize) -> Self {
        *self
    }
    fn replace(&mut self, _: usize, val: Self) {
        *self = val;
    }
    #[allow(unsafe_code)]
    unsafe fn replace_unchecked(&mut self, _: usize, val: Self) {
        *self = val;
    }
    fn select(self, cond: bool, other: Self) -> Self {
        if cond {
            self
        } else {
            other
        }
    }
}

impl Field for Counted {}

impl SubsetOf<Counted> for Counted {
    fn to_superset(&self) -> Counted {
        *self
    }
    fn from_superset_unchecked(e: &Counted) -> Self {
        *e
    }
    fn is_in_subset(_: &Counted) -> bool {
        true
    }
}

impl SubsetOf<Counted> for f64 {
    fn to_superset(&self) -> Counted {
        Counted(*self)
    }
    fn from_superset_unchecked(e: &Counted) -> Self {
        e.0
    }
    fn is_in_subset(_: &Counted) -> bool {
        true
    }
}

impl SubsetOf<Counted> for f32 {
    fn to_superset(&self) -> Counted {
        Counted(f64::from(*self))
    }
    fn from_superset_unchecked(e: &Counted) -> Self {
        #[allow(clippy::cast_possible_truncation)]
        let y = e.0 as f32;
        y
    }
    fn is_in_subset(_: &Counted) -> bool {
        true
    }
}

/// A counted call of an `f64` function: `$field` names the category.
macro_rules! call {
    ($field:ident, $e:expr) => {{
        bump(|c| c.$field += 1);
        Counted($e)
    }};
}

impl ComplexField for Counted {
    type RealField = Counted;
    fn from_real(re: Self) -> Self {
        re
    }
    fn real(self) -> Self {
        self
    }
    fn imaginary(self) -> Self {
        Counted(0.0)
    }
    fn modulus(self) -> Self {
        call!(other, self.0.abs())
    }
    fn modulus_squared(self) -> Self {
        self * self
    }
    fn argument(self) -> Self {
        call!(
            other,
            if self.0 >= 0.0 {
                0.0
            } else {
                core::f64::consts::PI
            }
        )
    }
    fn norm1(self) -> Self {
        call!(other, self.0.abs())
    }
    fn scale(self, factor: Self) -> Self {
        self * factor
    }
    fn unscale(self, factor: Self) -> Self {
        self / factor
    }
    fn floor(self) -> Self {
        call!(other, self.0.floor())
    }
    fn ceil(self) -> Self {
        call!(other, self.0.ceil())
    }
    fn round(self) -> Self {
        call!(other, self.0.round())
    }
    fn trunc(self) -> Self {
        call!(other, self.0.trunc())
    }
    fn fract(self) -> Self {
        call!(other, self.0.fract())
    }
    fn mul_add(self, a: Self, b: Self) -> Self {
        call!(fma, self.0.mul_add(a.0, b.0))
    }
    fn abs(self) -> Self {
        call!(other, self.0.abs())
    }
    fn hypot(self, o: Self) -> Self {
        call!(other, self.0.hypot(o.0))
    }
    fn recip(self) -> Self {
        call!(div, 1.0 / self.0)
    }
    fn conjugate(self) -> Self {
        self
    }
    fn sin(self) -> Self {
        call!(other, self.0.sin())
    }
    fn cos(self) -> Self {
        call!(other, self.0.cos())
    }
    fn sin_cos(self) -> (Self, Self) {
        bump(|c| c.sin_cos += 1);
        let (s, c) = self.0.sin_cos();
        (Counted(s), Counted(c))
    }
    fn tan(self) -> Self {
        call!(other, self.0.tan())
    }
    fn asin(self) -> Self {
        call!(other, self.0.asin())
    }
    fn acos(self) -> Self {
        call!(other, self.0.acos())
    }
    fn atan(self) -> Self {
        call!(other, self.0.atan())
    }
    fn sinh(self) -> Self {
        call!(other, self.0.sinh())
    }
    fn cosh(self) -> Self {
        call!(other, self.0.cosh())
    }
    fn tanh(self) -> Self {
        call!(other, self.0.tanh())
    }
    fn asinh(self) -> Self {
        call!(other, self.0.asinh())
    }
    fn acosh(self) -> Self {
        call!(other, self.0.acosh())
    }
    fn atanh(self) -> Self {
        call!(other, self.0.atanh())
    }
    fn log(self, base: Self) -> Self {
        call!(other, self.0.log(base.0))
    }
    fn log2(self) -> Self {
        call!(other, self.0.log2())
    }
    fn log10(self) -> Self {
        call!(other, self.0.log10())
    }
    fn ln(self) -> Self {
        call!(other, self.0.ln())
    }
    fn ln_1p(self) -> Self {
        call!(other, self.0.ln_1p())
    }
    fn sqrt(self) -> Self {
        call!(sqrt, self.0.sqrt())
    }
    fn exp(self) -> Self {
        call!(other, self.0.exp())
    }
    fn exp2(self) -> Self {
        call!(other, self.0.exp2())
    }
    fn exp_m1(self) -> Self {
        call!(other, self.0.exp_m1())
    }
    fn powi(self, n: i32) -> Self {
        call!(other, self.0.powi(n))
    }
    fn powf(self, n: Self) -> Self {
        call!(other, self.0.powf(n.0))
    }
    fn powc(self, n: Self) -> Self {
        call!(other, self.0.powf(n.0))
    }
    fn cbrt(self) -> Self {
        call!(other, self.0.cbrt())
    }
    fn is_finite(&self) -> bool {
        self.0.is_finite()
    }
    fn try_sqrt(self) -> Option<Self> {
        (self.0 >= 0.0).then(|| call!(sqrt, self.0.sqrt()))
    }
}

impl RealField for Counted {
    fn is_sign_positive(&self) -> bool {
        self.0.is_sign_positive()
    }
    fn is_sign_negative(&self) -> bool {
        self.0.is_sign_negative()
    }
    fn copysign(self, sign: Self) -> Self {
        Counted(self.0.copysign(sign.0))
    }
    fn max(self, o: Self) -> Self {
        Counted(self.0.max(o.0))
    }
    fn min(self, o: Self) -> Self {
        Counted(self.0.min(o.0))
    }
    fn clamp(self, lo: Self, hi: Self) -> Self {
        Counted(self.0.clamp(lo.0, hi.0))
    }
    fn atan2(self, o: Self) -> Self {
        call!(other, self.0.atan2(o.0))
    }
    fn min_value() -> Option<Self> {
        Some(Counted(f64::MIN))
    }
    fn max_value() -> Option<Self> {
        Some(Counted(f64::MAX))
    }
    fn pi() -> Self {
        Counted(core::f64::consts::PI)
    }
    fn two_pi() -> Self {
        Counted(core::f64::consts::TAU)
    }
    fn frac_pi_2() -> Self {
        Counted(core::f64::consts::FRAC_PI_2)
    }
    fn frac_pi_3() -> Self {
        Counted(core::f64::consts::FRAC_PI_3)
    }
    fn frac_pi_4() -> Self {
        Counted(core::f64::consts::FRAC_PI_4)
    }
    fn frac_pi_6() -> Self {
        Counted(core::f64::consts::FRAC_PI_6)
    }
    fn frac_pi_8() -> Self {
        Counted(core::f64::consts::FRAC_PI_8)
    }
    fn frac_1_pi() -> Self {
        Counted(core::f64::consts::FRAC_1_PI)
    }
    fn frac_2_pi() -> Self {
        Counted(core::f64::consts::FRAC_2_PI)
    }
    fn frac_2_sqrt_pi() -> Self {
        Counted(core::f64::consts::FRAC_2_SQRT_PI)
    }
    fn e() -> Self {
        Counted(core::f64::consts::E)
    }
    fn log2_e() -> Self {
        Counted(core::f64::consts::LOG2_E)
    }
    fn log10_e() -> Self {
        Counted(core::f64::consts::LOG10_E)
    }
    fn ln_2() -> Self {
        Counted(core::f64::consts::LN_2)
    }
    fn ln_10() -> Self {
        Counted(core::f64::consts::LN_10)
    }
}

/// The runtime's own methods, counted in the categories `iqv stats` uses (`fmadd` as one fused
/// multiply-add, `sincos` as one pair).
impl Real for Counted {
    const NAME: &'static str = "counted f64";
    const EPS: Self = Counted(f64::EPSILON);
    const RANK_TOL: Self = Counted(1e-12);
    const SMALL_ANGLE: Self = Counted(1e-4);
    fn of(x: f64) -> Self {
        Counted(x)
    }
    fn wide(self) -> f64 {
        self.0
    }
    fn fmadd(self, b: Self, c: Self) -> Self {
        call!(fma, iqv_runtime::math::mul_add(self.0, b.0, c.0))
    }
    fn sincos(self) -> (Self, Self) {
        bump(|c| c.sin_cos += 1);
        let (s, c) = iqv_runtime::math::sin_cos(self.0);
        (Counted(s), Counted(c))
    }
    fn root(self) -> Self {
        call!(sqrt, iqv_runtime::math::sqrt(self.0))
    }
    fn arctan2(self, x: Self) -> Self {
        call!(other, iqv_runtime::math::atan2(self.0, x.0))
    }
    fn sgn(self) -> Self {
        call!(other, iqv_runtime::math::sign(self.0))
    }
    fn exponential(self) -> Self {
        call!(other, iqv_runtime::math::exp(self.0))
    }
    fn pow(self, y: Self) -> Self {
        call!(other, iqv_runtime::math::powf(self.0, y.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_each_category_and_computes_in_f64() {
        let (x, c) = count(|| {
            let (a, b) = (Counted(1.5), Counted(-0.25));
            let y = a * b + a / b - a;
            -y.root().fmadd(a, b)
        });
        let want = -((1.5f64 * -0.25 + 1.5 / -0.25 - 1.5).sqrt() * 1.5 - 0.25);
        assert!(x.0.is_nan() == want.is_nan());
        assert_eq!(
            c,
            Counts {
                add: 2,
                mul: 1,
                div: 1,
                fma: 1,
                neg: 1,
                sqrt: 1,
                ..Counts::default()
            }
        );
        // Counting is per call: a second run starts from zero.
        let (_, c) = count(|| Counted(2.0) * Counted(3.0));
        assert_eq!(c.mul, 1);
        assert_eq!(c.add, 0);
    }

    #[test]
    fn nalgebra_runs_on_it() {
        use nalgebra::{SMatrix, SVector};
        let m = SMatrix::<Counted, 2, 2>::from_fn(|i, j| Counted((i + 2 * j) as f64));
        let v = SVector::<Counted, 2>::from_fn(|i, _| Counted(i as f64 + 1.0));
        let (w, c) = count(|| m * v);
        assert_eq!(w[1].0, 1.0 * 1.0 + 3.0 * 2.0);
        assert!(c.mul >= 4, "{c:?}");
    }
}
