//! The accuracy study of the single-precision code (issue 15, I8): every bundled serial model
//! generated in `f32` (`iqv_models::f32`) against the same model in `f64`, over random states.
//! `src/bin/accuracy.rs` writes the result as `ACCURACY.md`; `tests/tests/accuracy_f32.rs`
//! checks that the file is what the study gives today and pins its bounds. The closed loops
//! are in [`crate::accuracy_loops`].
//!
//! Each state is rounded to `f32` first and the `f64` code evaluated at the same values, so an
//! error is the error of the `f32` computation alone (the inputs' own rounding is the user's).

use iqv_runtime::nalgebra::{DMatrix, SMatrix, SVector};
use iqv_runtime::{Dynamics, Factorizations, Ldlt, Real, TaskMap};

use crate::rng::Rng;

/// Random states per model.
pub const STATES: usize = 1000;
/// The componentwise floor: entry `i` is compared relative to `max(|y₆₄ᵢ|, FLOOR · den)`, with
/// `den` the normwise denominator, so a relative error of an entry near zero means something.
pub const FLOOR: f64 = 1e-3;

/// Max, 99th percentile and median of a sample.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Summary {
    pub max: f64,
    pub p99: f64,
    pub median: f64,
}

impl Summary {
    /// The summary of `v` (nearest-rank percentiles); all zero for an empty sample.
    pub fn of(v: &[f64]) -> Self {
        if v.is_empty() {
            return Summary::default();
        }
        let mut s = v.to_vec();
        s.sort_by(f64::total_cmp);
        let rank = |p: f64| s[((p * s.len() as f64).ceil() as usize).clamp(1, s.len()) - 1];
        Summary {
            max: s[s.len() - 1],
            p99: rank(0.99),
            median: rank(0.5),
        }
    }
}

/// One quantity of one model: its normwise and componentwise relative errors.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub quantity: String,
    pub normwise: Summary,
    pub componentwise: Summary,
}

/// The rows of one model and its states' inertia ratios `max Mᵢᵢ / min Mᵢᵢ`.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelStudy {
    pub name: &'static str,
    pub dof: usize,
    pub rows: Vec<Row>,
    pub ratio: Summary,
    /// The states' condition numbers `κ(M) = λ_max / λ_min` (of the `f64` `M`).
    pub kappa: Summary,
    /// Per state: the inertia ratio, the componentwise error of `Φ` in `f32`, and of `Φ` by
    /// the mixed-precision remedy (for the table against the ratio).
    pub by_ratio: Vec<[f64; 3]>,
}

impl ModelStudy {
    /// The row of `quantity`.
    pub fn row(&self, quantity: &str) -> Option<&Row> {
        self.rows.iter().find(|r| r.quantity == quantity)
    }
}

/// `‖a − b‖∞ / den` and `maxᵢ |aᵢ − bᵢ| / max(|bᵢ|, floor · den)`, `den = max(‖b‖∞, at_least)`.
pub fn errors<const R: usize, const C: usize>(
    a: &SMatrix<f64, R, C>,
    b: &SMatrix<f64, R, C>,
    at_least: f64,
    floor: f64,
) -> (f64, f64) {
    let den = b.amax().max(at_least).max(f64::MIN_POSITIVE);
    let d = a - b;
    let comp = d
        .iter()
        .zip(b.iter())
        .map(|(d, b)| d.abs() / b.abs().max(floor * den).max(f64::MIN_POSITIVE))
        .fold(0.0, f64::max);
    (d.amax() / den, comp)
}

fn wide<const R: usize, const C: usize>(m: &SMatrix<f32, R, C>) -> SMatrix<f64, R, C> {
    m.map(Real::wide)
}

fn round<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> SMatrix<f32, R, C> {
    m.map(f32::of)
}

/// The errors of each quantity, collected in a fixed order of names.
#[derive(Default)]
struct Collect {
    names: Vec<String>,
    norm: Vec<Vec<f64>>,
    comp: Vec<Vec<f64>>,
}

impl Collect {
    fn push(&mut self, name: &str, (n, c): (f64, f64)) {
        let i = match self.names.iter().position(|x| x == name) {
            Some(i) => i,
            None => {
                self.names.push(name.to_string());
                self.norm.push(Vec::new());
                self.comp.push(Vec::new());
                self.names.len() - 1
            }
        };
        self.norm[i].push(n);
        self.comp[i].push(c);
    }

    fn rows(&self) -> Vec<Row> {
        self.names
            .iter()
            .enumerate()
            .map(|(i, q)| Row {
                quantity: q.clone(),
                normwise: Summary::of(&self.norm[i]),
                componentwise: Summary::of(&self.comp[i]),
            })
            .collect()
    }
}

/// A random state in `f32` (`q` in ±π: the models declare no limits to the runtime, `q̇` in
/// ±2, `q̈` in ±5).
fn state32<const N: usize>(rng: &mut Rng) -> [SVector<f32, N>; 3] {
    let pi = std::f64::consts::PI;
    [
        round(&rng.svector::<N>(-pi, pi)),
        round(&rng.svector::<N>(-2.0, 2.0)),
        round(&rng.svector::<N>(-5.0, 5.0)),
    ]
}

/// `diag(2^kᵢ)` with `2^kᵢ ≈ 1/√Mᵢᵢ`: an exact scaling to a unit diagonal (the remedy that
/// van der Sluis says cannot change the rounding of a Cholesky factorization).
fn power_of_two_scaling<const N: usize>(m: &SMatrix<f32, N, N>) -> SVector<f32, N> {
    SVector::from_fn(|i, _| {
        let k = -(m[(i, i)].wide().log2() / 2.0).round();
        f32::of(k.exp2())
    })
}

/// Joint-space quantities and the three factorizations of one model over [`STATES`] states.
/// `A` is the `f64` model, `B` the same model in `f32`. The task maps are added by
/// [`task_rows`].
pub fn study<const N: usize, A, B>(a: &A, b: &B, seed: u64) -> ModelStudy
where
    A: Dynamics<N> + Factorizations<N>,
    B: Dynamics<N, f32> + Factorizations<N, f32>,
{
    let mut rng = Rng::new(seed);
    let mut c = Collect::default();
    let (mut ratios, mut kappas, mut by_ratio) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..STATES {
        let [q32, qd32, qdd32] = state32::<N>(&mut rng);
        let (q, qd, qdd) = (wide(&q32), wide(&qd32), wide(&qdd32));
        let tau = a.inverse_dynamics(&q, &qd, &qdd);
        let force = FLOOR * tau.amax();
        let (m, m32) = (a.mass_matrix(&q), b.mass_matrix(&q32));
        c.push("M", errors(&wide(&m32), &m, 0.0, FLOOR));
        let cqd = a.coriolis_vector(&q, &qd);
        c.push(
            "C q̇",
            errors(&wide(&b.coriolis_vector(&q32, &qd32)), &cqd, force, FLOOR),
        );
        c.push(
            "G",
            errors(&wide(&b.gravity(&q32)), &a.gravity(&q), force, FLOOR),
        );
        c.push(
            "τ",
            errors(
                &wide(&b.inverse_dynamics(&q32, &qd32, &qdd32)),
                &tau,
                0.0,
                FLOOR,
            ),
        );
        let diag = m.diagonal();
        let ratio = diag.max() / diag.min();
        ratios.push(ratio);
        // Dynamic: the fixed-size eigen solver needs `DimSub` bounds a const N cannot name.
        let eig = DMatrix::from_iterator(N, N, m.iter().copied()).symmetric_eigenvalues();
        kappas.push(eig.max() / eig.min());

        // The factors of the f64 M in f64 (the reference) and of the f32 M in f32.
        let (mut base, mut tip, mut phi) = (Ldlt::default(), Ldlt::default(), SMatrix::zeros());
        let (mut base32, mut tip32, mut phi32) = (
            Ldlt::<N, f32>::default(),
            Ldlt::<N, f32>::default(),
            SMatrix::zeros(),
        );
        let ok = a.ldlt_from_base_into(&m, &mut base).is_ok()
            && a.ldlt_from_tip_into(&m, &mut tip).is_ok()
            && a.cholesky_upper_into(&m, &mut phi).is_ok();
        let ok32 = b.ldlt_from_base_into(&m32, &mut base32).is_ok()
            && b.ldlt_from_tip_into(&m32, &mut tip32).is_ok()
            && b.cholesky_upper_into(&m32, &mut phi32).is_ok();
        if !(ok && ok32) {
            // Counted as an error of 1 (and as infinite backward error): never seen.
            for q in ["L (base)", "N (base)", "W (tip)", "D (tip)", "Φ"] {
                c.push(q, (1.0, 1.0));
            }
            continue;
        }
        c.push("L (base)", errors(&wide(&base32.l), &base.l, 0.0, FLOOR));
        // Pivots are positive: compared entry by entry without a floor.
        c.push("N (base)", errors(&wide(&base32.d), &base.d, 0.0, 0.0));
        c.push("W (tip)", errors(&wide(&tip32.l), &tip.l, 0.0, FLOOR));
        c.push("D (tip)", errors(&wide(&tip32.d), &tip.d, 0.0, 0.0));
        let e_phi = errors(&wide(&phi32), &phi, 0.0, FLOOR);
        c.push("Φ", e_phi);
        // Backward error of the f32 factorization: ΦᵀΦ against the M it factored, in f64.
        let (p, mw) = (wide(&phi32), wide(&m32));
        c.push(
            "ΦᵀΦ − M₃₂ (backward)",
            errors(&(p.transpose() * p), &mw, 0.0, FLOOR),
        );

        // The factorization's own share: the f32 kernel on the rounded f64 M.
        let mut phi_r = SMatrix::<f32, N, N>::zeros();
        let e_round = match b.cholesky_upper_into(&round(&m), &mut phi_r) {
            Ok(()) => errors(&wide(&phi_r), &phi, 0.0, FLOOR),
            Err(_) => (1.0, 1.0),
        };
        c.push("Φ, f32 kernel on M₆₄ rounded", e_round);
        // Remedy 1, mixed precision: the f32 M widened, factored in f64, the factor rounded.
        let (mut base_x, mut phi_x) = (Ldlt::default(), SMatrix::zeros());
        let mixed = a.ldlt_from_base_into(&mw, &mut base_x).is_ok()
            && a.cholesky_upper_into(&mw, &mut phi_x).is_ok();
        let (e_mixed, e_mixed_n) = if mixed {
            (
                errors(&wide(&round(&phi_x)), &phi, 0.0, FLOOR),
                errors(&wide(&round(&base_x.d)), &base.d, 0.0, 0.0),
            )
        } else {
            ((1.0, 1.0), (1.0, 1.0))
        };
        c.push("Φ, mixed precision", e_mixed);
        c.push("N (base), mixed precision", e_mixed_n);
        // Remedy 2, power-of-two scaling S M S, factored in f32, Φ = Φ_s S⁻¹ (all exact).
        let s = power_of_two_scaling(&m32);
        let ms = SMatrix::<f32, N, N>::from_fn(|i, j| m32[(i, j)] * s[i] * s[j]);
        let mut phi_s = SMatrix::<f32, N, N>::zeros();
        let e_scaled = match b.cholesky_upper_into(&ms, &mut phi_s) {
            Ok(()) => {
                let unscaled = SMatrix::<f32, N, N>::from_fn(|i, j| phi_s[(i, j)] / s[j]);
                errors(&wide(&unscaled), &phi, 0.0, FLOOR)
            }
            Err(_) => (1.0, 1.0),
        };
        c.push("Φ, power-of-two scaling", e_scaled);
        by_ratio.push([ratio, e_phi.1, e_mixed.1]);
    }
    ModelStudy {
        name: A::NAME,
        dof: N,
        rows: c.rows(),
        ratio: Summary::of(&ratios),
        kappa: Summary::of(&kappas),
        by_ratio,
    }
}

/// The task map `x`, `J` and `J̇ q̇` of one task over [`STATES`] states, appended to `study`
/// as `name x`, `name J`, `name J̇q̇`. `x` is compared through the `f64` map's
/// `difference` (an orientation's rotation vector wraps at π).
pub fn task_rows<const N: usize, const M: usize, A, B>(
    study: &mut ModelStudy,
    name: &str,
    a: &A,
    b: &B,
    seed: u64,
) where
    A: TaskMap<N, M>,
    B: TaskMap<N, M, f32>,
{
    let mut rng = Rng::new(seed);
    let mut c = Collect::default();
    for _ in 0..STATES {
        let [q32, qd32, _] = state32::<N>(&mut rng);
        let (q, qd) = (wide(&q32), wide(&qd32));
        let x = a.value(&q);
        let dx = a.difference(&wide(&b.value(&q32)), &x);
        c.push(&format!("{name} x"), errors(&(x + dx), &x, 0.0, FLOOR));
        c.push(
            &format!("{name} J"),
            errors(&wide(&b.jacobian(&q32)), &a.jacobian(&q), 0.0, FLOOR),
        );
        c.push(
            &format!("{name} J̇q̇"),
            errors(
                &wide(&b.jacobian_dot_qd(&q32, &qd32)),
                &a.jacobian_dot_qd(&q, &qd),
                0.0,
                FLOOR,
            ),
        );
    }
    study.rows.extend(c.rows());
}

/// Every bundled serial model in `f32` against `f64`, with its task maps.
pub fn all_models() -> Vec<ModelStudy> {
    use iqv_models::f32 as s;
    use iqv_models::*;
    let mut out = Vec::new();
    out.push(study(
        &ddarm::Ddarm::default(),
        &s::ddarm::Ddarm::default(),
        1,
    ));
    {
        let (a, b) = (panda::Panda::default(), s::panda::Panda::default());
        let mut m = study(&a, &b, 2);
        task_rows(&mut m, "flange", &a.flange(), &b.flange(), 12);
        crate::accuracy_regressor::regressor_rows(&mut m, &a, &b, 32);
        out.push(m);
    }
    out.push(study(
        &planar2::Planar2::default(),
        &s::planar2::Planar2::default(),
        3,
    ));
    {
        let (a, b) = (
            planar2_contact::Planar2Contact::default(),
            s::planar2_contact::Planar2Contact::default(),
        );
        let mut m = study(&a, &b, 4);
        task_rows(&mut m, "tip", &a.tip(), &b.tip(), 14);
        out.push(m);
    }
    {
        let (a, b) = (puma560::Puma560::default(), s::puma560::Puma560::default());
        let mut m = study(&a, &b, 5);
        task_rows(&mut m, "flange", &a.flange(), &b.flange(), 15);
        crate::accuracy_regressor::regressor_rows(&mut m, &a, &b, 35);
        out.push(m);
    }
    {
        let (a, b) = (ur5::Ur5::default(), s::ur5::Ur5::default());
        let mut m = study(&a, &b, 7);
        task_rows(&mut m, "flange", &a.flange(), &b.flange(), 17);
        task_rows(&mut m, "flange_rpy", &a.flange_rpy(), &b.flange_rpy(), 27);
        out.push(m);
    }
    {
        let (a, b) = (
            yasukawa::Yasukawa::default(),
            s::yasukawa::Yasukawa::default(),
        );
        let mut m = study(&a, &b, 8);
        task_rows(&mut m, "tool", &a.tool(), &b.tool(), 18);
        task_rows(&mut m, "position", &a.position(), &b.position(), 28);
        out.push(m);
    }
    {
        let (a, b) = (
            yasukawa_heavy::YasukawaHeavy::default(),
            s::yasukawa_heavy::YasukawaHeavy::default(),
        );
        let mut m = study(&a, &b, 9);
        task_rows(&mut m, "tool", &a.tool(), &b.tool(), 19);
        task_rows(&mut m, "position", &a.position(), &b.position(), 29);
        out.push(m);
    }
    out
}

/// Decade bins of the inertia ratio over all models: `(lower edge, states, p99 and max of Φ's
/// componentwise error in f32, max with the mixed-precision remedy)`.
pub fn by_ratio(models: &[ModelStudy]) -> Vec<(f64, usize, Summary, f64)> {
    let mut bins: Vec<(f64, Vec<f64>, f64)> = Vec::new();
    for &[r, e, mixed] in models.iter().flat_map(|m| &m.by_ratio) {
        let edge = 10f64.powi(r.log10().floor() as i32);
        let i = match bins.iter().position(|b| b.0 == edge) {
            Some(i) => i,
            None => {
                bins.push((edge, Vec::new(), 0.0));
                bins.len() - 1
            }
        };
        bins[i].1.push(e);
        bins[i].2 = bins[i].2.max(mixed);
    }
    bins.sort_by(|a, b| a.0.total_cmp(&b.0));
    bins.into_iter()
        .map(|(edge, v, mixed)| (edge, v.len(), Summary::of(&v), mixed))
        .collect()
}

/// The largest normwise and componentwise maxima of `quantity` over the models that have it.
pub fn worst(models: &[ModelStudy], quantity: &str) -> (f64, f64) {
    models
        .iter()
        .filter_map(|m| m.row(quantity))
        .fold((0.0, 0.0), |(n, c), r| {
            (n.max(r.normwise.max), c.max(r.componentwise.max))
        })
}
