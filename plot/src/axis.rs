//! Axis ranges and tick labels.

/// `[lo, hi]` of the finite values, padded; a unit range when there are none, a widened one
/// when they are all equal.
pub(crate) fn axis_range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    // Keep a span the tick generator can work with even for (nearly) constant data.
    let min_span = 1e-9 * lo.abs().max(hi.abs()).max(1e-12);
    if !span.is_finite() {
        // Data near ±f64::MAX: no padding (it would overflow).
        return (lo.max(-f64::MAX / 4.0), hi.min(f64::MAX / 4.0));
    }
    if span < min_span {
        let half = 0.5 * lo.abs().max(hi.abs()).max(1.0) * if lo == 0.0 { 1.0 } else { 0.1 };
        let mid = 0.5 * (lo + hi);
        return (mid - half, mid + half);
    }
    (lo - pad * span, hi + pad * span)
}

/// The tick spacing `plotters` picks for `[lo, hi]` with at most `max_ticks` ticks (a port of
/// its `compute_f64_key_points` search over 1, 2, 5 × 10^k, so the labels get the decimals the
/// ticks need).
pub(crate) fn tick_step(lo: f64, hi: f64, max_ticks: usize) -> f64 {
    let span = hi - lo;
    if !(span.is_finite() && span > f64::EPSILON) || max_ticks == 0 {
        return 1.0;
    }
    let max = max_ticks as f64;
    let rem_euclid = |a: f64, b: f64| {
        let r = a - (a / b).floor() * b;
        if (r - b).abs() < f64::EPSILON {
            0.0
        } else {
            r
        }
    };
    let mut scale = 10f64.powf(span.log10().floor());
    if 1.0 + (span / scale).floor() > max {
        scale *= 10.0;
    }
    // Bounded: the scale shrinks tenfold per round and the tick count grows with it.
    for _ in 0..64 {
        let old = scale;
        for nxt in [2.0, 5.0, 10.0] {
            let step = old / nxt;
            let mut left = lo - rem_euclid(lo, step);
            if left < lo {
                left += step;
            }
            let right = hi - rem_euclid(hi, step);
            if (1.0 + (right - left) / step).round() > max {
                return scale;
            }
            scale = step;
        }
    }
    scale
}

/// A tick label: as many decimals as the tick spacing needs, scientific notation for very
/// large or very small magnitudes.
pub(crate) fn tick_label(v: f64, lo: f64, hi: f64, max_ticks: usize) -> String {
    let step = tick_step(lo, hi, max_ticks);
    if v == 0.0 || v.abs() < step * 1e-6 {
        return "0".into();
    }
    if !(1e-2..1e5).contains(&lo.abs().max(hi.abs())) {
        return format!("{v:.1e}");
    }
    // `ceil` with a little slack: 10^-1 computes as 0.0999…, whose log is just below −1.
    let decimals = (-step.log10() - 1e-9).ceil().clamp(0.0, 6.0) as usize;
    format!("{v:.decimals$}")
}
