//! Velocities and accelerations from sampled positions: a Savitzky–Golay differentiator.
//!
//! A real robot logs `q` (encoders) and `τ` (motor currents); `q̈` for the regressor has to be
//! computed. Each estimate is the derivative at the centre of the least-squares polynomial of
//! degree `d` through the `2m + 1` samples around it: a zero-phase FIR filter (no delay, which
//! matters because `q̈` and `τ` must stay aligned) that is exact for polynomials of degree `d`
//! and a low-pass for the noise. The window sets the trade-off: the noise gain on `q̈` falls as
//! `m^{-5/2}`, the bias on a sinusoid of frequency `f` grows as `(2π f m h)^{d+1}` (`d` even
//! gives `d + 1` for free by symmetry).

use super::IdentifyError;

/// Highest supported polynomial degree.
pub const MAX_DEGREE: usize = 6;

/// A Savitzky–Golay differentiator for samples spaced `h` apart.
///
/// # Example
/// ```
/// use iqv_runtime::identify::SavitzkyGolay;
/// // Positions sampled at 200 Hz; degree 4 over 21 samples.
/// let h = 0.005;
/// let q: Vec<f64> = (0..100).map(|i| (i as f64 * h).sin()).collect();
/// let sg = SavitzkyGolay::new(10, 4, h)?;
/// let [_, qd, qdd] = sg.at(&q, 50).unwrap();
/// let t = 50.0 * h;
/// assert!((qd - t.cos()).abs() < 1e-6 && (qdd + t.sin()).abs() < 1e-4);
/// assert!(sg.at(&q, 5).is_none()); // too close to the start
/// # Ok::<(), iqv_runtime::identify::IdentifyError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SavitzkyGolay {
    half_window: usize,
    degree: usize,
    h: f64,
    /// Rows 0–2 of the inverse Gram matrix of the normalized abscissae `u = j/m`.
    ginv: [[f64; MAX_DEGREE + 1]; 3],
}

impl SavitzkyGolay {
    /// Window `2 half_window + 1`, polynomial degree `degree` (2 ≤ degree ≤ 6,
    /// degree < 2 half_window + 1), sample spacing `h > 0`.
    pub fn new(half_window: usize, degree: usize, h: f64) -> Result<Self, IdentifyError> {
        if !(2..=MAX_DEGREE).contains(&degree) || degree > 2 * half_window {
            return Err(IdentifyError::InvalidFilter);
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(IdentifyError::InvalidFilter);
        }
        let k = degree + 1;
        let m = half_window as f64;
        // Gram matrix G_kl = Σ_j u_j^{k+l}, then its inverse by Gauss–Jordan (k ≤ 7, and the
        // normalized abscissae keep it well conditioned).
        let mut g = [[0.0; 2 * (MAX_DEGREE + 1)]; MAX_DEGREE + 1];
        for j in -(half_window as i64)..=(half_window as i64) {
            let u = j as f64 / m;
            let mut pow = [1.0; 2 * MAX_DEGREE + 1];
            for e in 1..2 * k - 1 {
                pow[e] = pow[e - 1] * u;
            }
            for r in 0..k {
                for c in r..k {
                    g[r][c] += pow[r + c];
                }
            }
        }
        for r in 0..k {
            for c in 0..r {
                g[r][c] = g[c][r];
            }
            g[r][k + r] = 1.0;
        }
        for col in 0..k {
            let piv = (col..k)
                .max_by(|&a, &b| g[a][col].abs().total_cmp(&g[b][col].abs()))
                .unwrap_or(col);
            g.swap(col, piv);
            let d = g[col][col];
            if d.abs() < 1e-300 {
                return Err(IdentifyError::InvalidFilter);
            }
            for c in 0..2 * k {
                g[col][c] /= d;
            }
            for r in 0..k {
                if r != col {
                    let f = g[r][col];
                    for c in 0..2 * k {
                        g[r][c] -= f * g[col][c];
                    }
                }
            }
        }
        let mut ginv = [[0.0; MAX_DEGREE + 1]; 3];
        for (r, row) in ginv.iter_mut().enumerate() {
            row[..k].copy_from_slice(&g[r][k..2 * k]);
        }
        Ok(SavitzkyGolay {
            half_window,
            degree,
            h,
            ginv,
        })
    }

    /// Half the window (samples lost at each end).
    pub fn half_window(&self) -> usize {
        self.half_window
    }

    /// `[x, ẋ, ẍ]` smoothed at sample `i` of `x`, or `None` within `half_window` of an end.
    pub fn at(&self, x: &[f64], i: usize) -> Option<[f64; 3]> {
        let m = self.half_window;
        if i < m || i + m >= x.len() {
            return None;
        }
        let k = self.degree + 1;
        // Moments Σ_j u_j^p x_{i+j}; the fitted coefficients are c = G⁻¹ moments.
        let mut mom = [0.0; MAX_DEGREE + 1];
        let mf = m as f64;
        for (jj, &xv) in x[i - m..=i + m].iter().enumerate() {
            let u = (jj as f64 - mf) / mf;
            let mut p = 1.0;
            for slot in mom.iter_mut().take(k) {
                *slot += p * xv;
                p *= u;
            }
        }
        let c = |r: usize| (0..k).map(|p| self.ginv[r][p] * mom[p]).sum::<f64>();
        let s = mf * self.h;
        Some([c(0), c(1) / s, 2.0 * c(2) / (s * s)])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_on_polynomials_and_refuses_bad_windows() {
        let h = 0.01;
        let x: [f64; 41] = core::array::from_fn(|i| {
            let t = i as f64 * h;
            1.0 - 2.0 * t + 3.0 * t * t + 0.5 * t * t * t * t
        });
        let f = SavitzkyGolay::new(6, 4, h).unwrap();
        let t = 20.0 * h;
        let [v, d, dd] = f.at(&x, 20).unwrap();
        assert!((v - (1.0 - 2.0 * t + 3.0 * t * t + 0.5 * t.powi(4))).abs() < 1e-12);
        assert!((d - (-2.0 + 6.0 * t + 2.0 * t.powi(3))).abs() < 1e-10);
        assert!((dd - (6.0 + 6.0 * t * t)).abs() < 1e-8, "{dd}");
        assert_eq!(f.at(&x, 5), None);
        assert_eq!(f.at(&x, 35), None);
        assert!(f.at(&x, 34).is_some());
        assert_eq!(
            SavitzkyGolay::new(1, 4, h),
            Err(IdentifyError::InvalidFilter)
        );
        assert_eq!(
            SavitzkyGolay::new(5, 7, h),
            Err(IdentifyError::InvalidFilter)
        );
        assert_eq!(
            SavitzkyGolay::new(5, 2, 0.0),
            Err(IdentifyError::InvalidFilter)
        );
    }
}
