//! One classical RK4 step of `q̈ = a(q, q̇)`, for the tests' own energy-conservation checks (kept
//! apart from `iqv_runtime::sim`, which those checks are an oracle for).

use nalgebra::SVector;

/// Advances `(q, q̇)` by `dt`.
pub fn rk4_step<const N: usize>(
    q: &mut SVector<f64, N>,
    qd: &mut SVector<f64, N>,
    dt: f64,
    accel: impl Fn(&SVector<f64, N>, &SVector<f64, N>) -> SVector<f64, N>,
) {
    let k1 = (*qd, accel(q, qd));
    let k2 = (
        *qd + k1.1 * (dt / 2.0),
        accel(&(*q + k1.0 * (dt / 2.0)), &(*qd + k1.1 * (dt / 2.0))),
    );
    let k3 = (
        *qd + k2.1 * (dt / 2.0),
        accel(&(*q + k2.0 * (dt / 2.0)), &(*qd + k2.1 * (dt / 2.0))),
    );
    let k4 = (
        *qd + k3.1 * dt,
        accel(&(*q + k3.0 * dt), &(*qd + k3.1 * dt)),
    );
    *q += (k1.0 + k2.0 * 2.0 + k3.0 * 2.0 + k4.0) * (dt / 6.0);
    *qd += (k1.1 + k2.1 * 2.0 + k3.1 * 2.0 + k4.1) * (dt / 6.0);
}
