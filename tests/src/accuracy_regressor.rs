//! The regressor rows of the accuracy study ([`crate::accuracy`]): the `f32` standard and base
//! regressors, each times its `f32` parameter vector (`π`, `π_b` rounded once from `f64`),
//! against the `f64` code, over [`STATES`] random states.
//!
//! - `Y π`: the `f32` `Y(q, q̇, q̈) π` against the `f64` inverse dynamics `τ`;
//! - `Y_b π_b`: the `f32` `Y_b(q, q̇, q̇, q̈) π_b` against `τ`;
//! - `Y_b π_b (q̇_r ≠ q̇)`: the Slotine–Li form at an independent `q̇_r` (what adaptive control
//!   evaluates) against the `f64` `Y_b π_b` at the same inputs.

use iqv_runtime::nalgebra::{SMatrix, SVector};
use iqv_runtime::{BaseRegressor, Dynamics, Real, StandardRegressor};

use crate::accuracy::{errors, ModelStudy, Row, Summary, FLOOR, STATES};
use crate::rng::Rng;

fn wide<const R: usize, const C: usize>(m: &SMatrix<f32, R, C>) -> SMatrix<f64, R, C> {
    m.map(Real::wide)
}

fn rounded<const N: usize>(rng: &mut Rng, lo: f64, hi: f64) -> SVector<f32, N> {
    rng.svector::<N>(lo, hi).map(f32::of)
}

/// The three regressor rows of one model, appended to `study`. `A` is the `f64` model, `S`
/// the same model in `f32`.
pub fn regressor_rows<const N: usize, const P: usize, const B: usize, A, S>(
    study: &mut ModelStudy,
    a: &A,
    b: &S,
    seed: u64,
) where
    A: Dynamics<N> + StandardRegressor<N, P> + BaseRegressor<N, B>,
    S: StandardRegressor<N, P, f32> + BaseRegressor<N, B, f32>,
{
    let mut rng = Rng::new(seed);
    let (pi32, pib32) = (b.standard_parameters(), b.base_parameters());
    let pib = a.base_parameters();
    let names = ["Y π", "Y_b π_b", "Y_b π_b (q̇_r ≠ q̇)"];
    let (mut norm, mut comp) = (vec![Vec::new(); 3], vec![Vec::new(); 3]);
    let pi = std::f64::consts::PI;
    for _ in 0..STATES {
        let q32 = rounded::<N>(&mut rng, -pi, pi);
        let qd32 = rounded::<N>(&mut rng, -2.0, 2.0);
        let qdd32 = rounded::<N>(&mut rng, -5.0, 5.0);
        let qdr32 = rounded::<N>(&mut rng, -2.0, 2.0);
        let (q, qd, qdd, qdr) = (wide(&q32), wide(&qd32), wide(&qdd32), wide(&qdr32));
        let tau = a.inverse_dynamics(&q, &qd, &qdd);
        let sl = a.base_regressor(&q, &qd, &qdr, &qdd) * pib;
        let y32 = b.standard_regressor(&q32, &qd32, &qdd32) * pi32;
        let yb32 = b.base_regressor(&q32, &qd32, &qd32, &qdd32) * pib32;
        let sl32 = b.base_regressor(&q32, &qd32, &qdr32, &qdd32) * pib32;
        for (i, (have, want)) in [(y32, tau), (yb32, tau), (sl32, sl)].iter().enumerate() {
            let (n, c) = errors(&wide(have), want, 0.0, FLOOR);
            norm[i].push(n);
            comp[i].push(c);
        }
    }
    study.rows.extend(
        names
            .iter()
            .zip(norm.iter().zip(&comp))
            .map(|(q, (n, c))| Row {
                quantity: (*q).to_string(),
                normwise: Summary::of(n),
                componentwise: Summary::of(c),
            }),
    );
}
