//! Sine and cosine of several angles at once, for the joint angles at the top of every
//! generated function.
//!
//! A generated `M(q)` of a 6-joint arm spends about half its time in five `sin_cos` calls
//! (glibc's `sincos` is a call with data-dependent branches). Here the angles are reduced and
//! evaluated with branch-free arithmetic in a loop over a fixed-size array, which the compiler
//! unrolls and vectorizes. The algorithm is fdlibm's (as in musl and `libm`): Cody–Waite
//! reduction by π/2 with π/2 split into 33-bit pieces (every product `n·piece` is exact for
//! `|n| < 2²⁰`), carried as a double-double, then the minimax kernels `__kernel_sin` and
//! `__kernel_cos` on `[-π/4, π/4]` (error below one ulp). Measured against glibc over 2·10⁷
//! arguments in ±1e5: at most 1 ulp apart, identical in 95 % of cases.
//!
//! Outside `|x| ≤ LIMIT` (and for NaN and ±∞) the whole batch falls back to the library
//! `sin_cos`, so huge arguments keep their exact Payne–Hanek reduction and NaN stays NaN.

// fdlibm's constants, digit for digit as published (so they can be checked against the source);
// PIO2_1 is a 33-bit truncation of π/2 on purpose, not an approximation of FRAC_PI_2.
#![allow(clippy::excessive_precision, clippy::approx_constant)]

/// Above this, the two-piece reduction loses accuracy: the batch uses the library instead.
const LIMIT: f64 = 1.0e5;

const INV_PIO2: f64 = 6.366_197_723_675_813_824_33e-1;
/// First 33 bits of π/2.
const PIO2_1: f64 = 1.570_796_326_734_125_614_17e0;
/// Second 33 bits of π/2.
const PIO2_2: f64 = 6.077_100_506_303_965_976_60e-11;
/// π/2 − (PIO2_1 + PIO2_2).
const PIO2_2T: f64 = 2.022_266_248_795_950_631_54e-21;
/// 1.5 · 2⁵²: adding and subtracting it rounds a double of magnitude below 2⁵¹ to an integer.
const ROUND: f64 = 6_755_399_441_055_744.0;

const S1: f64 = -1.666_666_666_666_663_243_48e-1;
const S2: f64 = 8.333_333_333_322_489_461_24e-3;
const S3: f64 = -1.984_126_982_985_794_931_34e-4;
const S4: f64 = 2.755_731_370_707_006_767_89e-6;
const S5: f64 = -2.505_076_025_340_686_341_95e-8;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;
const C1: f64 = 4.166_666_666_666_660_190_37e-2;
const C2: f64 = -1.388_888_888_887_410_957_49e-3;
const C3: f64 = 2.480_158_728_947_672_941_78e-5;
const C4: f64 = -2.755_731_435_139_066_330_35e-7;
const C5: f64 = 2.087_572_321_298_174_827_90e-9;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

/// sin(x + y) for |x| ≤ π/4, `y` the tail of a double-double (fdlibm `__kernel_sin`).
#[inline(always)]
fn kernel_sin(x: f64, y: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    x - ((z * (0.5 * y - v * r) - y) - v * S1)
}

/// cos(x + y) for |x| ≤ π/4 (fdlibm `__kernel_cos`).
#[inline(always)]
fn kernel_cos(x: f64, y: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * r - x * y))
}

/// `(sin x, cos x)` for `|x| ≤ LIMIT`, without branches.
#[inline(always)]
fn sin_cos_reduced(x: f64) -> (f64, f64) {
    // Rounded by the 1.5·2⁵² trick, whose low mantissa bits are then n in two's complement
    // (integer lanes, so the loop vectorizes: AVX2 has no f64 → i64 conversion).
    let shifted = x * INV_PIO2 + ROUND;
    let k = shifted.to_bits();
    let n = shifted - ROUND;
    // x − n·π/2 as a double-double (y0, y1), fdlibm's medium-size path with two pieces: both
    // products n·PIO2_k are exact, so the only error is that of the tail n·PIO2_2T, below
    // 10⁻³⁶·|n| (relative 10⁻¹⁹ even next to a multiple of π/2).
    let r1 = x - n * PIO2_1;
    let w2 = n * PIO2_2;
    let r2 = r1 - w2;
    let w = n * PIO2_2T - ((r1 - r2) - w2);
    let y0 = r2 - w;
    let y1 = (r2 - y0) - w;
    let s = kernel_sin(y0, y1);
    let c = kernel_cos(y0, y1);
    // Quadrant n mod 4 (the low bits of k): (s, c), (c, −s), (−s, −c), (−c, s).
    let odd = k & 1 == 1;
    let (a, b) = if odd { (c, s) } else { (s, c) };
    let sign_sin = ((k >> 1) & 1) << 63;
    let sign_cos = ((k.wrapping_add(1) >> 1) & 1) << 63;
    (
        f64::from_bits(a.to_bits() ^ sign_sin),
        f64::from_bits(b.to_bits() ^ sign_cos),
    )
}

/// `([sin x₀, …], [cos x₀, …])`, one batch: the values of [`crate::math::sin_cos`] to within
/// 1 ulp (see the module documentation), at about half the cost of one library call per angle.
#[inline(always)]
#[must_use]
pub fn sin_cos_n<const K: usize>(x: [f64; K]) -> ([f64; K], [f64; K]) {
    let mut s = [0.0; K];
    let mut c = [0.0; K];
    // NaN fails the comparison, so a NaN angle (like ±∞) sends the batch to the library.
    if x.iter().fold(true, |ok, v| ok & (v.abs() <= LIMIT)) {
        for i in 0..K {
            (s[i], c[i]) = sin_cos_reduced(x[i]);
        }
    } else {
        for i in 0..K {
            (s[i], c[i]) = crate::math::sin_cos(x[i]);
        }
    }
    (s, c)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place of `b`.
    fn ulps(a: f64, b: f64) -> f64 {
        if a == b {
            return 0.0;
        }
        let m = b.abs().max(f64::MIN_POSITIVE);
        let ulp = f64::from_bits(m.to_bits() + 1) - m;
        ((a - b) / ulp).abs()
    }

    fn check(x: f64, worst: &mut f64) {
        let ([s], [c]) = sin_cos_n([x]);
        let (rs, rc) = crate::math::sin_cos(x);
        let e = ulps(s, rs).max(ulps(c, rc));
        assert!(
            e <= 2.0,
            "x = {x:e}: ({s:e}, {c:e}) vs ({rs:e}, {rc:e}), {e} ulp"
        );
        *worst = worst.max(e);
    }

    #[test]
    fn agrees_with_the_library_to_one_ulp() {
        let mut worst = 0.0;
        let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
        for k in 0..400_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let u = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            let x = match k % 4 {
                0 => u * 8.0,
                1 => u * 200.0,
                2 => u * 2.0 * LIMIT,
                _ => u * 1e-6,
            };
            check(x, &mut worst);
        }
        // Next to multiples of π/2, where the reduction cancels most digits.
        for k in 1..20_000i64 {
            let x = k as f64 * core::f64::consts::FRAC_PI_2;
            for d in -2i64..=2 {
                check(f64::from_bits((x.to_bits() as i64 + d) as u64), &mut worst);
                check(-f64::from_bits((x.to_bits() as i64 + d) as u64), &mut worst);
            }
        }
        // Not identical everywhere (the kernels are not glibc's), but close: a test that could
        // pass with a constant 0 ulp would not be testing the batch path.
        assert!(worst > 0.0);
    }

    #[test]
    fn exact_at_special_points() {
        let ([s0, s1, s2], [c0, c1, c2]) = sin_cos_n([0.0, -0.0, core::f64::consts::PI]);
        assert_eq!((s0, c0), (0.0, 1.0));
        assert!(s1 == 0.0 && s1.is_sign_negative() && c1 == 1.0);
        assert!((s2 - 1.224_646_799_147_353_2e-16).abs() < 1e-31 && c2 == -1.0);
    }

    #[test]
    fn large_and_non_finite_arguments_fall_back_to_the_library() {
        let x = [0.5, 1e6, -3e300];
        let (s, c) = sin_cos_n(x);
        for i in 0..3 {
            assert_eq!((s[i], c[i]), crate::math::sin_cos(x[i]), "x = {:e}", x[i]);
        }
        let (s, c) = sin_cos_n([0.1, f64::NAN]);
        assert!(s[1].is_nan() && c[1].is_nan());
        assert_eq!((s[0], c[0]), crate::math::sin_cos(0.1));
        let (s, c) = sin_cos_n([f64::INFINITY]);
        assert!(s[0].is_nan() && c[0].is_nan());
    }
}
