//! The joint-space laws built from the numeric oracle and nalgebra's factorizations: the
//! baseline the generated controllers are benchmarked against (same law, same arithmetic
//! outside the model terms).

use crate::oracle::Oracle;
use iqv_runtime::control::joint::{Gains, GvcWeighting, Law};
use iqv_runtime::nalgebra::{SMatrix, SVector, UDU};
use iqv_runtime::trajectory::Reference;

/// `C(q, q̇) v` of the Christoffel matrix by polarization of the Newton–Euler quadratic form:
/// `c(u) = C(q, u) u` is `Γ(u, u)` with `Γ` symmetric, so `Γ(q̇, v) = (c(q̇+v) − c(q̇−v)) / 4`.
pub fn coriolis_times<const N: usize>(
    o: &Oracle<N>,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    v: &SVector<f64, N>,
) -> SVector<f64, N> {
    (o.coriolis(q, &(qd + v)) - o.coriolis(q, &(qd - v))) * 0.25
}

/// One step of `law` on the oracle: `τ = M q̈_r + C q̇_r + G + K_v s + k_P e`.
pub fn torque<const N: usize>(
    o: &Oracle<N>,
    law: Law,
    g: &Gains<N>,
    r: &Reference<N>,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> Option<SVector<f64, N>> {
    let e = r.q - q;
    let qd_r = r.qd + g.slope.component_mul(&e);
    let qdd_r = r.qdd + g.slope.component_mul(&(r.qd - qd));
    let s = qd_r - qd;
    let m = o.mass_matrix(q);
    let ff = m * qdd_r + coriolis_times(o, q, qd, &qd_r) + o.gravity(q) + o.friction(&qd_r);
    let kd = SMatrix::<f64, N, N>::from_diagonal(&g.kd);
    let kp_e = g.kp.component_mul(&e);
    Some(match law {
        Law::Classical => ff + kd * s,
        Law::Gvc(w) => {
            // M = L N Lᵀ from nalgebra's Cholesky M = R Rᵀ: L = R diag(1/R_kk), N_k = R_kk².
            let r = m.cholesky()?.l();
            let diag = r.diagonal();
            let l = r * SMatrix::from_diagonal(&diag.map(|x| 1.0 / x));
            let weight = match w {
                GvcWeighting::R1 => kd,
                GvcWeighting::R2 => SMatrix::from_diagonal(&diag.map(|x| x * x)) * kd,
            };
            ff + l * weight * (l.transpose() * s) + kp_e
        }
        Law::Nqv => {
            // M = U D Uᵀ (nalgebra's UDU, U unit upper) = Wᵀ D W with W = Uᵀ; Φ_Q = D^½ W.
            let udu = UDU::new(m)?;
            let phi = SMatrix::from_diagonal(&udu.d.map(f64::sqrt)) * udu.u.transpose();
            ff + phi.transpose() * kd * phi * s + kp_e
        }
        Law::Ngvc => {
            let phi = m.cholesky()?.l().transpose();
            ff + phi.transpose() * kd * phi * s + kp_e
        }
    })
}

/// One operational-space step of `law` on the oracle, with the task Jacobian and its rate by
/// central differences of the oracle's forward kinematics `fk` (as a numeric library without
/// analytic task Jacobians would do) and nalgebra's Cholesky for the damped left inverse.
#[allow(clippy::too_many_arguments)]
pub fn task_torque<const N: usize, const M: usize>(
    o: &Oracle<N>,
    fk: &dyn Fn(&SVector<f64, N>) -> SVector<f64, M>,
    law: Law,
    g: &iqv_runtime::control::operational::TaskGains<N, M>,
    r: &Reference<M>,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> Option<SVector<f64, N>> {
    let jac = |q: &SVector<f64, N>| jacobian_by_differences(fk, q);
    let j = jac(q);
    let hd = 1e-5;
    let jd = (jac(&(q + qd * hd)) - jac(&(q - qd * hd))) / (2.0 * hd);
    let a = j.transpose() * j + SMatrix::<f64, N, N>::identity() * g.damping;
    let ai = a.cholesky()?.inverse();
    let pinv = ai * j.transpose();
    let pinv_dot = -(ai * (jd.transpose() * j + j.transpose() * jd) * ai * j.transpose())
        + ai * jd.transpose();
    let e = r.q - fk(q);
    let v = r.qd + g.slope.component_mul(&e);
    let qd_r = pinv * v;
    let qdd_r = pinv_dot * v + pinv * (r.qdd + g.slope.component_mul(&(r.qd - j * qd)));
    let s = qd_r - qd;
    let mm = o.mass_matrix(q);
    let ff = mm * qdd_r + coriolis_times(o, q, qd, &qd_r) + o.gravity(q) + o.friction(&qd_r);
    let kd = SMatrix::<f64, N, N>::from_diagonal(&g.kd);
    let fb = match law {
        Law::Classical => kd * s,
        Law::Ngvc => {
            let phi = mm.cholesky()?.l().transpose();
            phi.transpose() * kd * phi * s
        }
        _ => return None,
    };
    Some(ff + fb + j.transpose() * g.kp.component_mul(&e))
}

/// The task Jacobian `∂fk/∂q` by central differences (step 1e-6), as a numeric library without
/// analytic task Jacobians would compute it.
pub fn jacobian_by_differences<const N: usize, const M: usize>(
    fk: &dyn Fn(&SVector<f64, N>) -> SVector<f64, M>,
    q: &SVector<f64, N>,
) -> SMatrix<f64, M, N> {
    let h = 1e-6;
    let mut j = SMatrix::<f64, M, N>::zeros();
    for k in 0..N {
        let mut e = SVector::<f64, N>::zeros();
        e[k] = h;
        j.set_column(k, &((fk(&(q + e)) - fk(&(q - e))) / (2.0 * h)));
    }
    j
}
