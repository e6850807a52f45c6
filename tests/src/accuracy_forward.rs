//! Forward dynamics and `M⁻¹` in `f32` against `f64` (issue 15): the samples behind the rows
//! `q̈ = FD` and `M⁻¹` of the accuracy study ([`crate::accuracy`], `ACCURACY.md`) and the
//! checks of `tests/tests/f32_forward.rs`.
//!
//! A state is `q` in ±π, `q̇` in ±2 and `τ = ID₆₄(q, q̇, q̈)` for `q̈` in ±5, each rounded to
//! `f32`, so both scalars solve the same problem and an error is the `f32` computation's own.
//! Forward dynamics solves with `M`: its error is bounded by about `κ(M) ε₃₂` times the
//! errors of `M` and of the bias, so the samples carry `κ(M)` (of the `f64` `M`) too.

use iqv_runtime::nalgebra::{DMatrix, SMatrix, SVector};
use iqv_runtime::{Dynamics, ForwardDynamics, NotPositiveDefinite, Real};
use std::fmt::Write;

use crate::accuracy::{errors, ModelStudy, Row, Summary, FLOOR, STATES};
use crate::rng::Rng;

/// The generated `inverse_mass_matrix_into` (an inherent method of each model) as a trait, so
/// that the comparison is generic.
pub trait InverseMass<const N: usize, S: Real = f64> {
    /// `M(q)⁻¹` into `out`.
    ///
    /// # Errors
    /// The model's [`NotPositiveDefinite`].
    fn inverse_mass(
        &self,
        q: &SVector<S, N>,
        out: &mut SMatrix<S, N, N>,
    ) -> Result<(), NotPositiveDefinite>;
}

macro_rules! inverse_mass {
    ($($m:ident :: $t:ident, $n:literal;)*) => {$(
        impl InverseMass<$n> for iqv_models::$m::$t {
            fn inverse_mass(
                &self,
                q: &SVector<f64, $n>,
                out: &mut SMatrix<f64, $n, $n>,
            ) -> Result<(), NotPositiveDefinite> {
                self.inverse_mass_matrix_into(q, out)
            }
        }
        impl InverseMass<$n, f32> for iqv_models::f32::$m::$t {
            fn inverse_mass(
                &self,
                q: &SVector<f32, $n>,
                out: &mut SMatrix<f32, $n, $n>,
            ) -> Result<(), NotPositiveDefinite> {
                self.inverse_mass_matrix_into(q, out)
            }
        }
    )*};
}

inverse_mass! {
    ddarm::Ddarm, 3;
    panda::Panda, 7;
    planar2::Planar2, 2;
    planar2_contact::Planar2Contact, 2;
    puma560::Puma560, 6;
    ur5::Ur5, 6;
    yasukawa::Yasukawa, 3;
    yasukawa_heavy::YasukawaHeavy, 3;
}

/// One state's errors, each `(normwise, componentwise)` as [`errors`] gives them.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    /// `κ(M) = λ_max / λ_min` of the `f64` `M`.
    pub kappa: f64,
    /// `q̈₃₂` against `q̈₆₄` (both by each scalar's `ForwardDynamics`).
    pub qdd: (f64, f64),
    /// The `f32` residual `M q̈ + C q̇ + G + F − τ`, computed in `f32` (by the `f32` inverse
    /// dynamics at `q̈₃₂`), relative to `τ` (the backward error of the `f32` solve).
    pub residual: (f64, f64),
}

/// [`STATES`] states of one model's forward dynamics. Both scalars must accept every state
/// (a pivot failing in one only is an error naming the state).
///
/// # Errors
/// The model, the state and the scalar whose forward dynamics failed.
pub fn forward_samples<const N: usize, A, B>(a: &A, b: &B, seed: u64) -> Result<Vec<Sample>, String>
where
    A: ForwardDynamics<N>,
    B: ForwardDynamics<N, f32>,
{
    let mut rng = Rng::new(seed);
    let pi = std::f64::consts::PI;
    let mut out = Vec::with_capacity(STATES);
    for k in 0..STATES {
        let q32 = rng.svector::<N>(-pi, pi).map(f32::of);
        let qd32 = rng.svector::<N>(-2.0, 2.0).map(f32::of);
        let qdd_in = rng.svector::<N>(-5.0, 5.0).map(f32::of).map(Real::wide);
        let (q, qd) = (q32.map(Real::wide), qd32.map(Real::wide));
        let tau32 = a.inverse_dynamics(&q, &qd, &qdd_in).map(f32::of);
        let tau = tau32.map(Real::wide);
        let fail = |s: &str, e: NotPositiveDefinite| {
            format!(
                "{}: state {k}, q = {q:?}: {s} forward dynamics failed: {e:?}",
                A::NAME
            )
        };
        let qdd = a
            .forward_dynamics(&q, &qd, &tau)
            .map_err(|e| fail("f64", e))?;
        let qdd32 = b
            .forward_dynamics(&q32, &qd32, &tau32)
            .map_err(|e| fail("f32", e))?;
        let r32 = b.inverse_dynamics(&q32, &qd32, &qdd32) - tau32;
        let m = a.mass_matrix(&q);
        let eig = DMatrix::from_iterator(N, N, m.iter().copied()).symmetric_eigenvalues();
        out.push(Sample {
            kappa: eig.max() / eig.min(),
            qdd: errors(&qdd32.map(Real::wide), &qdd, 0.0, FLOOR),
            // `τ + r` against `τ`: normwise `‖r‖ / ‖τ‖`, componentwise against each `|τᵢ|`.
            residual: errors(&(tau + r32.map(Real::wide)), &tau, 0.0, FLOOR),
        });
    }
    Ok(out)
}

/// `M⁻¹` in `f32` against `f64` over [`STATES`] states (`q` in ±π): `(normwise,
/// componentwise)` per state, the failing state an error.
///
/// # Errors
/// The model, the state and the scalar whose `M⁻¹` failed.
pub fn inverse_samples<const N: usize, A, B>(
    a: &A,
    b: &B,
    seed: u64,
) -> Result<Vec<(f64, f64)>, String>
where
    A: Dynamics<N> + InverseMass<N>,
    B: Dynamics<N, f32> + InverseMass<N, f32>,
{
    let mut rng = Rng::new(seed);
    let pi = std::f64::consts::PI;
    let mut out = Vec::with_capacity(STATES);
    for k in 0..STATES {
        let q32 = rng.svector::<N>(-pi, pi).map(f32::of);
        let q = q32.map(Real::wide);
        let (mut inv, mut inv32) = (SMatrix::zeros(), SMatrix::zeros());
        let fail = |s: &str, e: NotPositiveDefinite| {
            format!("{}: state {k}: {s} M⁻¹ failed: {e:?}", A::NAME)
        };
        a.inverse_mass(&q, &mut inv).map_err(|e| fail("f64", e))?;
        b.inverse_mass(&q32, &mut inv32)
            .map_err(|e| fail("f32", e))?;
        out.push(errors(&inv32.map(Real::wide), &inv, 0.0, FLOOR));
    }
    Ok(out)
}

/// The rows `q̈ = FD`, `FD residual (backward)`, `q̈ = FD / (κ ε₃₂)` (the normwise error in units
/// of the conditioning bound: below 1 where `κ(M)` explains it) and `M⁻¹`.
fn rows(samples: &[Sample], inverse: &[(f64, f64)]) -> Vec<Row> {
    let eps = f64::from(f32::EPSILON);
    let row = |q: &str, n: Vec<f64>, c: Vec<f64>| Row {
        quantity: q.to_string(),
        normwise: Summary::of(&n),
        componentwise: Summary::of(&c),
    };
    let col = |f: fn(&Sample) -> f64| samples.iter().map(f).collect::<Vec<_>>();
    vec![
        row("q̈ = FD", col(|s| s.qdd.0), col(|s| s.qdd.1)),
        row(
            "q̈ = FD / (κ ε₃₂)",
            samples.iter().map(|s| s.qdd.0 / (s.kappa * eps)).collect(),
            samples.iter().map(|s| s.qdd.1 / (s.kappa * eps)).collect(),
        ),
        row(
            "FD residual (backward)",
            col(|s| s.residual.0),
            col(|s| s.residual.1),
        ),
        row(
            "M⁻¹",
            inverse.iter().map(|e| e.0).collect(),
            inverse.iter().map(|e| e.1).collect(),
        ),
    ]
}

fn add<const N: usize, A, B>(study: &mut ModelStudy, a: &A, b: &B, seed: u64) -> Result<(), String>
where
    A: ForwardDynamics<N> + InverseMass<N>,
    B: ForwardDynamics<N, f32> + InverseMass<N, f32>,
{
    let s = forward_samples(a, b, seed)?;
    let i = inverse_samples(a, b, seed + 100)?;
    study.rows.extend(rows(&s, &i));
    Ok(())
}

/// Appends the forward-dynamics rows to each model's study (matched by name).
///
/// # Errors
/// A forward dynamics or `M⁻¹` that failed in one scalar.
pub fn add_rows(models: &mut [ModelStudy]) -> Result<(), String> {
    use iqv_models::f32 as s;
    use iqv_models::*;
    for m in models.iter_mut() {
        match m.name {
            "ddarm" => add(m, &ddarm::Ddarm::default(), &s::ddarm::Ddarm::default(), 31),
            "panda" => add(m, &panda::Panda::default(), &s::panda::Panda::default(), 32),
            "planar2" => add(
                m,
                &planar2::Planar2::default(),
                &s::planar2::Planar2::default(),
                33,
            ),
            "planar2_contact" => add(
                m,
                &planar2_contact::Planar2Contact::default(),
                &s::planar2_contact::Planar2Contact::default(),
                34,
            ),
            "puma560" => add(
                m,
                &puma560::Puma560::default(),
                &s::puma560::Puma560::default(),
                35,
            ),
            "ur5" => add(m, &ur5::Ur5::default(), &s::ur5::Ur5::default(), 37),
            "yasukawa" => add(
                m,
                &yasukawa::Yasukawa::default(),
                &s::yasukawa::Yasukawa::default(),
                38,
            ),
            "yasukawa_heavy" => add(
                m,
                &yasukawa_heavy::YasukawaHeavy::default(),
                &s::yasukawa_heavy::YasukawaHeavy::default(),
                39,
            ),
            other => Err(format!("no forward-dynamics rows for model {other}")),
        }?;
    }
    Ok(())
}

/// The `ACCURACY.md` section: per model, `κ(M)` and the forward-dynamics rows, and where
/// `f32` loses.
pub fn markdown_section(w: &mut String, models: &[ModelStudy]) {
    let e = |x: f64| format!("{x:.1e}");
    let cell = |m: &ModelStudy, q: &str, f: fn(&Row) -> f64| e(m.row(q).map_or(f64::NAN, f));
    let _ = writeln!(w, "\n## Forward dynamics and `M⁻¹`\n");
    let _ = writeln!(
        w,
        "`ForwardDynamics<N, f32>` (the generated LTDL or ABA, as in `f64`) against the `f64` \
         forward dynamics on the same rounded `(q, q̇, τ)`, `τ` the `f64` inverse dynamics of a \
         random `q̈` in ±5; `M⁻¹` by `inverse_mass_matrix_into`. Solving with `M` multiplies \
         the errors of `M` and of the bias by up to `κ(M)`: `/ (κ ε₃₂)` is the normwise error \
         in units of that bound. The residual \
         `M q̈ + C q̇ + G + F − τ`, computed in `f32` at `q̈₃₂`, is relative to `‖τ‖∞`.\n"
    );
    let _ = writeln!(
        w,
        "| model | κ(M) max | κ(M) median | q̈ normwise max | p99 | q̈ componentwise max | p99 | \
         / (κ ε₃₂) max | residual max | M⁻¹ normwise max | p99 |\n\
         |---|---|---|---|---|---|---|---|---|---|---|"
    );
    for m in models {
        let _ = writeln!(
            w,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            m.name,
            e(m.kappa.max),
            e(m.kappa.median),
            cell(m, "q̈ = FD", |r| r.normwise.max),
            cell(m, "q̈ = FD", |r| r.normwise.p99),
            cell(m, "q̈ = FD", |r| r.componentwise.max),
            cell(m, "q̈ = FD", |r| r.componentwise.p99),
            cell(m, "q̈ = FD / (κ ε₃₂)", |r| r.normwise.max),
            cell(m, "FD residual (backward)", |r| r.normwise.max),
            cell(m, "M⁻¹", |r| r.normwise.max),
            cell(m, "M⁻¹", |r| r.normwise.p99),
        );
    }
    let fd = |m: &ModelStudy| m.row("q̈ = FD").map_or(0.0, |r| r.normwise.max);
    let (Some(worst), Some(stiff)) = (
        models.iter().max_by(|a, b| fd(a).total_cmp(&fd(b))),
        models
            .iter()
            .max_by(|a, b| a.kappa.max.total_cmp(&b.kappa.max)),
    ) else {
        return;
    };
    let units = |m: &ModelStudy| m.row("q̈ = FD / (κ ε₃₂)").map_or(0.0, |r| r.normwise.max);
    let residual = models
        .iter()
        .filter_map(|m| m.row("FD residual (backward)"))
        .map(|r| r.normwise.max)
        .fold(0.0, f64::max);
    let _ = writeln!(
        w,
        "\nWhere `f32` loses: {} ({} normwise, κ(M) at most {}); componentwise, the small \
         entries of `q̈` lose up to {}. The worst-conditioned model, {} (κ(M) up to {}: the \
         wrist's small inertias against the base's), loses {}, {} of `κ(M) ε₃₂`: at these \
         sizes the error of `q̈` is the rounding of `M` and of the bias carried through, not \
         `κ(M)` times it, and the `f32` solve is backward stable (residual at most {} of \
         `‖τ‖∞`, {:.0} ε₃₂).",
        worst.name,
        e(fd(worst)),
        e(worst.kappa.max),
        e(models
            .iter()
            .filter_map(|m| m.row("q̈ = FD"))
            .map(|r| r.componentwise.max)
            .fold(0.0, f64::max)),
        stiff.name,
        e(stiff.kappa.max),
        e(fd(stiff)),
        e(units(stiff)),
        e(residual),
        residual / f64::from(f32::EPSILON)
    );
}
