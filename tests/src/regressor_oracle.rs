//! A numeric regressor oracle: the standard and base regressors of a joint tree, computed from
//! the independent Newton–Euler of [`crate::oracle`], sharing nothing with the compiler.
//!
//! * **Standard parameters** (the order of [`iqv_runtime::regressor`]): per link
//!   `[m, h_x, h_y, h_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz]` with `h = m c` and `I` about the
//!   origin of the link's joint (motion) frame `before · motion(axis, q + offset)`, in that frame;
//!   the oracle itself reads mass, centre of mass in the *link* frame (`· after`) and inertia
//!   about the centre of mass in link axes, so [`standard_parameters`] and [`unit_link`] convert
//!   between the two. Then, if the model is built with friction, the viscous and then the
//!   Coulomb coefficient of every joint.
//! * **Columns**: the dynamics are linear in the standard parameters, so column `k` is the
//!   Newton–Euler of a copy of the mechanism whose only inertial parameter is `π = e_k` (the
//!   first-moment columns as `τ(e_m + e_h) − τ(e_m)`, because a body with `h ≠ 0` needs a mass;
//!   the inertia about the joint origin is kept at 0 by a negative central inertia, which
//!   Newton–Euler does not mind). Gravity is in every column (it is linear in the parameters);
//!   friction columns are `q̇_i e_i` and `sgn(q̇_i) e_i`.
//! * **Christoffel form** `C(q, q̇) q̇_r`: the Coriolis torque `c(v) = C(q, v) v` is a quadratic
//!   form in `v`, `c_i(v) = Σ_jk Γ_ijk v_j v_k`, with the Christoffel symbols `Γ_ijk` symmetric in
//!   `(j, k)`; the Christoffel matrix is `C_ij(q, q̇) = Σ_k Γ_ijk q̇_k`, so `C(q, q̇) q̇_r` is the
//!   symmetric bilinear form of `c`, recovered exactly by polarization:
//!   `C(q, q̇) q̇_r = ¼[c(q̇ + q̇_r) − c(q̇ − q̇_r)]`. No derivative is taken: the error is
//!   rounding only (relative ~1e-15 of `|q̇|² + |q̇_r|²`). One column costs two Newton–Euler
//!   passes: `¼[R(q̇ + q̇_r, 2q̈_r, 2g) − R(q̇ − q̇_r, −2q̈_r, −2g)] = M q̈_r + C q̇_r + G`, with
//!   `R(v, a, g)` the Newton–Euler with gravity `g` (linear in `a` and `g`, quadratic in `v`).
//! * **Base parameters** ([`NumericBase`]): Householder QR with column-norm pivoting
//!   (Businger–Golub) of the standard regressor stacked over random states. The rank `b` is the
//!   number of pivots above `1e-9 |R_00|` (the bundled models show a gap of more than six
//!   decades there); the first `b` pivot columns are the base columns, and the others are
//!   `Y_dep = Y_ind β` with `β = R₁₁⁻¹R₁₂`, so `Y π = Y_ind (π_ind + β π_dep)`: `π_b = T π` with
//!   `T = [I β]` (in pivot order). Which columns are chosen differs from the symbolic grouping
//!   (any two base sets are related by an invertible constant map); the count must not.

use crate::oracle::Oracle;
use crate::rng::Rng;
use iqv_compiler::model::NumericModel;
use iqv_runtime::nalgebra::{DMatrix, Matrix3, SMatrix, SVector, Vector3};
use iqv_runtime::{BaseRegressor, Mechanism, StandardRegressor};

/// Inertial parameters per link.
pub const PER_LINK: usize = 10;

fn rot(p: &iqv_compiler::model::Pose) -> (Matrix3<f64>, Vector3<f64>) {
    (
        Matrix3::from_fn(|i, j| p.rotation[i][j]),
        Vector3::new(p.translation[0], p.translation[1], p.translation[2]),
    )
}

/// `[m, h, I_O]` of a link as a 10-vector in the documented order.
fn pack(m: f64, h: Vector3<f64>, i: &Matrix3<f64>) -> [f64; PER_LINK] {
    [
        m,
        h.x,
        h.y,
        h.z,
        i[(0, 0)],
        i[(0, 1)],
        i[(1, 1)],
        i[(0, 2)],
        i[(1, 2)],
        i[(2, 2)],
    ]
}

fn unpack(p: &[f64]) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let i = Matrix3::new(p[4], p[5], p[7], p[5], p[6], p[8], p[7], p[8], p[9]);
    (p[0], Vector3::new(p[1], p[2], p[3]), i)
}

/// `|c|²1 − c cᵀ`: the parallel-axis term per unit mass.
fn shift(c: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::identity() * c.norm_squared() - c * c.transpose()
}

/// The standard parameters of `model` (joint frames, documented order), with the viscous and
/// Coulomb coefficients appended when `friction`.
pub fn standard_parameters(model: &NumericModel, friction: bool) -> Vec<f64> {
    let mut out = Vec::new();
    for j in &model.joints {
        let (ra, pa) = rot(&j.after);
        let l = &j.link;
        let c = pa + ra * Vector3::new(l.com[0], l.com[1], l.com[2]);
        let ic = ra * Matrix3::from_fn(|r, k| l.inertia[r][k]) * ra.transpose();
        out.extend(pack(l.mass, c * l.mass, &(ic + shift(&c) * l.mass)));
    }
    if friction {
        out.extend(model.joints.iter().map(|j| j.viscous));
        out.extend(model.joints.iter().map(|j| j.coulomb));
    }
    out
}

/// `model` with link `link`'s inertial parameters set to `p` (joint frame, documented order,
/// any values: `m = 0` with `h ≠ 0` is refused) and every other link massless, no friction.
pub fn unit_link(model: &NumericModel, link: usize, p: &[f64]) -> Result<NumericModel, String> {
    let mut out = model.clone();
    for (k, j) in out.joints.iter_mut().enumerate() {
        j.viscous = 0.0;
        j.coulomb = 0.0;
        let l = &mut j.link;
        let (m, h, io) = if k == link {
            unpack(p)
        } else {
            (0.0, Vector3::zeros(), Matrix3::zeros())
        };
        let (ra, pa) = rot(&j.after);
        let (c, ic) = if m == 0.0 {
            if h != Vector3::zeros() {
                return Err("a first moment without mass".into());
            }
            (pa, io)
        } else {
            let c = h / m;
            (c, io - shift(&c) * m)
        };
        let cl = ra.transpose() * (c - pa);
        let il = ra.transpose() * ic * ra;
        l.mass = m;
        l.com = [cl.x, cl.y, cl.z];
        l.inertia = [0, 1, 2].map(|r| [0, 1, 2].map(|k| il[(r, k)]));
    }
    Ok(out)
}

/// `M q̈_r + C(q, q̇) q̇_r + G` of one oracle (Christoffel `C` by polarization, see the module).
fn slotine_li<const N: usize>(
    o: &Oracle<N>,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    qd_r: &SVector<f64, N>,
    qdd_r: &SVector<f64, N>,
) -> SVector<f64, N> {
    let g = o.gravity_vector();
    let plus = o.rnea(q, &(qd + qd_r), &(qdd_r * 2.0), &(g * 2.0));
    let minus = o.rnea(q, &(qd - qd_r), &(-qdd_r * 2.0), &(-g * 2.0));
    (plus - minus) * 0.25
}

/// The standard regressor from unit-parameter oracles, any `N`, `P ∈ {10N, 12N}`.
#[derive(Clone, Debug)]
pub struct StandardColumns<const N: usize> {
    /// Per link: the oracle of `e_m`, then of `e_m + e_h{x,y,z}`, then of the six `e_I`.
    units: Vec<Oracle<N>>,
    friction: bool,
}

impl<const N: usize> StandardColumns<N> {
    /// The columns of `model`'s geometry (its inertial values are not used).
    pub fn new(model: &NumericModel, friction: bool) -> Result<Self, String> {
        let mut units = Vec::with_capacity(PER_LINK * N);
        for link in 0..N {
            for k in 0..PER_LINK {
                let mut p = [0.0; PER_LINK];
                if (1..4).contains(&k) {
                    p[0] = 1.0;
                }
                p[k] = 1.0;
                units.push(Oracle::new(&unit_link(model, link, &p)?)?);
            }
        }
        Ok(StandardColumns { units, friction })
    }

    /// The number of standard parameters.
    pub fn len(&self) -> usize {
        PER_LINK * N + if self.friction { 2 * N } else { 0 }
    }

    /// Never empty for `N > 0`.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Column `k` of `Y(q, q̇, q̇_r, q̈_r)` (`F(q̇)` for the friction columns).
    pub fn column(
        &self,
        k: usize,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qd_r: &SVector<f64, N>,
        qdd_r: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        let mut col = SVector::zeros();
        if k < PER_LINK * N {
            col = slotine_li(&self.units[k], q, qd, qd_r, qdd_r);
            if (1..4).contains(&(k % PER_LINK)) {
                let m = &self.units[k - k % PER_LINK];
                col -= slotine_li(m, q, qd, qd_r, qdd_r);
            }
        } else if k < PER_LINK * N + N {
            let i = k - PER_LINK * N;
            col[i] = qd[i];
        } else {
            let i = k - PER_LINK * N - N;
            col[i] = if qd[i] > 0.0 {
                1.0
            } else if qd[i] < 0.0 {
                -1.0
            } else {
                0.0
            };
        }
        col
    }

    /// The whole regressor as an `N × P` dynamic matrix.
    pub fn matrix(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qd_r: &SVector<f64, N>,
        qdd_r: &SVector<f64, N>,
    ) -> DMatrix<f64> {
        let mut y = DMatrix::zeros(N, self.len());
        for k in 0..self.len() {
            y.set_column(k, &self.column(k, q, qd, qd_r, qdd_r));
        }
        y
    }
}

/// Householder QR with column-norm pivoting of `a`: the diagonal of `R` (|R_ii|, descending up
/// to rounding), the permutation (`perm[i]` = original column in position `i`) and `R`.
pub fn pivoted_qr(mut a: DMatrix<f64>) -> (Vec<f64>, Vec<usize>, DMatrix<f64>) {
    let (m, n) = a.shape();
    let mut perm: Vec<usize> = (0..n).collect();
    let kmax = m.min(n);
    let mut diag = Vec::with_capacity(kmax);
    for k in 0..kmax {
        // Pivot: the remaining column of largest norm below row k (recomputed: exact enough).
        let (mut best, mut best_norm) = (k, -1.0);
        for j in k..n {
            let s = a.view((k, j), (m - k, 1)).norm_squared();
            if s > best_norm {
                best = j;
                best_norm = s;
            }
        }
        a.swap_columns(k, best);
        perm.swap(k, best);
        let x = a.view((k, k), (m - k, 1)).clone_owned();
        let alpha = -x[0].signum() * x.norm();
        let mut v = x;
        v[0] -= alpha;
        let vn = v.norm_squared();
        if vn > 0.0 {
            for j in k..n {
                let dot = v.dot(&a.view((k, j), (m - k, 1)));
                let f = 2.0 * dot / vn;
                for i in 0..(m - k) {
                    a[(k + i, j)] -= f * v[i];
                }
            }
        }
        diag.push(a[(k, k)].abs());
    }
    let r = a.rows(0, kmax).upper_triangle();
    (diag, perm, r)
}

/// Base parameters found numerically: `π_b = T π`, `Y_b = Y[:, independent]`.
#[derive(Clone, Debug)]
pub struct NumericBase {
    /// The rank of the stacked regressor (b).
    pub rank: usize,
    /// The standard columns kept, in pivot order.
    pub independent: Vec<usize>,
    /// `T` (`b × P`): `π_b = T π`.
    pub map: DMatrix<f64>,
    /// `|R_ii|` of the pivoted QR (for the gap at the rank).
    pub pivots: Vec<f64>,
}

/// Relative pivot threshold of the rank decision.
pub const RANK_TOL: f64 = 1e-9;

impl NumericBase {
    /// From the regressor of `columns` at `states` random states (seeded), in the
    /// Slotine–Li form with `q̇_r = q̇`, `q̈_r = q̈` (the columns of `τ`).
    pub fn new<const N: usize>(columns: &StandardColumns<N>, states: usize, seed: u64) -> Self {
        let p = columns.len();
        let mut rng = Rng::new(seed);
        let mut stacked = DMatrix::zeros(states * N, p);
        for s in 0..states {
            let (q, qd, qdd) = rng.state::<N>();
            let y = columns.matrix(&q, &qd, &qd, &qdd);
            stacked.view_mut((s * N, 0), (N, p)).copy_from(&y);
        }
        let (pivots, perm, r) = pivoted_qr(stacked);
        let rank = pivots
            .iter()
            .take_while(|&&d| d > RANK_TOL * pivots[0])
            .count();
        let r11 = r.view((0, 0), (rank, rank)).clone_owned();
        let r12 = r.view((0, rank), (rank, p - rank)).clone_owned();
        let beta = r11
            .solve_upper_triangular(&r12)
            .unwrap_or_else(|| DMatrix::zeros(rank, p - rank));
        let mut map = DMatrix::zeros(rank, p);
        for i in 0..rank {
            map[(i, perm[i])] = 1.0;
            for j in 0..(p - rank) {
                // Exact relations come out to rounding; clear their noise.
                let b = beta[(i, j)];
                map[(i, perm[rank + j])] = if b.abs() < 1e-12 { 0.0 } else { b };
            }
        }
        NumericBase {
            rank,
            independent: perm[..rank].to_vec(),
            map,
            pivots,
        }
    }
}

/// An oracle-backed model implementing [`StandardRegressor`] and [`BaseRegressor`]: `P` standard
/// parameters (`10 N`, or `12 N` with friction), `B` base parameters (the numeric rank).
#[derive(Clone, Debug)]
pub struct OracleRegressor<const N: usize, const P: usize, const B: usize> {
    columns: StandardColumns<N>,
    base: NumericBase,
    pi: SVector<f64, P>,
}

impl<const N: usize, const P: usize, const B: usize> OracleRegressor<N, P, B> {
    /// The regressor of `model` (geometry and parameters). Fails if `P` is neither `10 N` nor
    /// `12 N` or the numeric rank is not `B`.
    pub fn new(model: &NumericModel) -> Result<Self, String> {
        let friction = match P {
            p if p == PER_LINK * N => false,
            p if p == (PER_LINK + 2) * N => true,
            _ => return Err(format!("P = {P} is neither 10N nor 12N for N = {N}")),
        };
        let columns = StandardColumns::<N>::new(model, friction)?;
        let states = (2 * P).div_ceil(N).max(4);
        let base = NumericBase::new(&columns, states, 0xba5e ^ P as u64);
        if base.rank != B {
            return Err(format!(
                "`{}`: numeric rank {} of the stacked regressor, B = {B}",
                model.name, base.rank
            ));
        }
        let pi = SVector::from_column_slice(&standard_parameters(model, friction));
        Ok(OracleRegressor { columns, base, pi })
    }

    /// The same geometry (and base) with other standard parameters.
    pub fn with_standard_parameters(&self, pi: SVector<f64, P>) -> Self {
        OracleRegressor {
            columns: self.columns.clone(),
            base: self.base.clone(),
            pi,
        }
    }

    /// The same geometry with the inertial parameters of `model` (same kinematics assumed).
    pub fn with_model(&self, model: &NumericModel) -> Self {
        let pi = standard_parameters(model, self.columns.friction);
        self.with_standard_parameters(SVector::from_column_slice(&pi))
    }

    /// The base decomposition.
    pub fn base(&self) -> &NumericBase {
        &self.base
    }

    /// `T` as a fixed-size matrix.
    pub fn base_map(&self) -> SMatrix<f64, B, P> {
        SMatrix::from_fn(|i, j| self.base.map[(i, j)])
    }
}

impl<const N: usize, const P: usize, const B: usize> Mechanism<N> for OracleRegressor<N, P, B> {
    const NAME: &'static str = "oracle_regressor";
    const JOINT_NAMES: [&'static str; N] = ["q"; N];
    const PARAMETER_NAMES: &'static [&'static str] = &[];
}

impl<const N: usize, const P: usize, const B: usize> StandardRegressor<N, P>
    for OracleRegressor<N, P, B>
{
    fn standard_parameters(&self) -> SVector<f64, P> {
        self.pi
    }

    fn standard_regressor_into(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
        out: &mut SMatrix<f64, N, P>,
    ) {
        for k in 0..P {
            out.set_column(k, &self.columns.column(k, q, qd, qd, qdd));
        }
    }
}

impl<const N: usize, const P: usize, const B: usize> BaseRegressor<N, B>
    for OracleRegressor<N, P, B>
{
    fn base_parameters(&self) -> SVector<f64, B> {
        self.base_map() * self.pi
    }

    fn base_regressor_into(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qd_r: &SVector<f64, N>,
        qdd_r: &SVector<f64, N>,
        out: &mut SMatrix<f64, N, B>,
    ) {
        for (i, &k) in self.base.independent.iter().enumerate() {
            out.set_column(i, &self.columns.column(k, q, qd, qd_r, qdd_r));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::workspace_root;

    fn numeric(model: &str) -> NumericModel {
        let path = workspace_root().join(format!("models/{model}.yaml"));
        let (m, _) = iqv_compiler::load_model(&path).unwrap_or_else(|e| panic!("{e}"));
        m.numeric(None)
    }

    /// `C(q, q̇)` from the Christoffel symbols of the oracle's `M`, with 4th-order central
    /// differences (step 1e-3: truncation ~1e-12·|M'''''|, rounding ~1e-13·|M|).
    fn christoffel_fd<const N: usize>(
        o: &Oracle<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> SMatrix<f64, N, N> {
        let h = 1e-3;
        let dm: Vec<SMatrix<f64, N, N>> = (0..N)
            .map(|k| {
                let at = |s: f64| {
                    let mut x = *q;
                    x[k] += s * h;
                    o.mass_matrix(&x)
                };
                (at(-2.0) - at(2.0) + (at(1.0) - at(-1.0)) * 8.0) / (12.0 * h)
            })
            .collect();
        SMatrix::from_fn(|i, j| {
            (0..N)
                .map(|k| 0.5 * (dm[k][(i, j)] + dm[j][(i, k)] - dm[i][(j, k)]) * qd[k])
                .sum()
        })
    }

    fn check<const N: usize, const P: usize>(model: &str) {
        let nm = numeric(model);
        let friction = P == 12 * N;
        let cols = StandardColumns::<N>::new(&nm, friction).unwrap();
        assert_eq!(cols.len(), P);
        let pi = DMatrix::from_column_slice(P, 1, &standard_parameters(&nm, friction));
        let o = Oracle::<N>::new(&nm).unwrap();
        let mut rng = Rng::new(0x7e6 ^ model.len() as u64);
        for s in 0..100 {
            let (q, qd, qdd) = rng.state::<N>();
            // Y(q, q̇, q̇, q̈) π = τ (friction included).
            let tau = o.inverse_dynamics(&q, &qd, &qdd) + o.friction(&qd);
            let y = cols.matrix(&q, &qd, &qd, &qdd);
            let err = (&y * &pi).column(0) - tau;
            assert!(
                err.amax() < 1e-10 * (1.0 + tau.amax()),
                "{model}: Y π − τ = {err}"
            );
            if s % 10 == 0 {
                // Slotine–Li form against M q̈_r + C(q, q̇) q̇_r + G + F(q̇) with C by
                // finite differences of the oracle's M.
                let qd_r = rng.svector::<N>(-2.0, 2.0);
                let qdd_r = rng.svector::<N>(-5.0, 5.0);
                let c = christoffel_fd(&o, &q, &qd);
                let want = o.mass_matrix(&q) * qdd_r + c * qd_r + o.gravity(&q) + o.friction(&qd);
                let got = cols.matrix(&q, &qd, &qd_r, &qdd_r) * &pi;
                let err = (got.column(0) - want).amax();
                assert!(
                    err < 1e-7 * (1.0 + want.amax()),
                    "{model}: C q̇_r error {err:e}"
                );
            }
        }
    }

    #[test]
    fn regressor_reproduces_the_oracle_on_every_bundled_tree() {
        check::<3, 36>("ddarm");
        check::<7, 70>("panda");
        check::<2, 20>("planar2");
        check::<2, 20>("planar2_contact");
        check::<6, 60>("puma560");
        check::<6, 60>("ur5");
        check::<3, 30>("yasukawa");
        check::<3, 36>("yasukawa_heavy");
    }

    /// Base-parameter counts of the symbolic grouping (ARCHITECTURE.md: PUMA 36, UR5 36, Panda
    /// 43), with a clear gap at the rank, and `Y_b π_b = Y π` at fresh states.
    fn base<const N: usize, const P: usize, const B: usize>(model: &str) {
        let nm = numeric(model);
        let r = OracleRegressor::<N, P, B>::new(&nm).unwrap_or_else(|e| panic!("{e}"));
        let piv = &r.base().pivots;
        let gap = piv[B - 1] / piv.get(B).copied().unwrap_or(f64::MIN_POSITIVE);
        assert!(gap > 1e6, "{model}: pivot gap {gap:e} ({piv:?})");
        let pb = r.base_parameters();
        let mut rng = Rng::new(0xb0b);
        for _ in 0..20 {
            let (q, qd, qdd) = rng.state::<N>();
            let qd_r = rng.svector::<N>(-2.0, 2.0);
            let want = r.standard_regressor(&q, &qd, &qdd) * r.standard_parameters();
            let got = r.base_regressor(&q, &qd, &qd, &qdd) * pb;
            assert!((got - want).amax() < 1e-9 * (1.0 + want.amax()), "{model}");
            let ys = r.columns.matrix(&q, &qd, &qd_r, &qdd);
            let want = ys * DMatrix::from_column_slice(P, 1, r.pi.as_slice());
            let got = r.base_regressor(&q, &qd, &qd_r, &qdd) * pb;
            assert!((got - want.column(0)).amax() < 1e-9 * (1.0 + want.amax()));
        }
    }

    #[test]
    fn base_parameter_counts_match_the_symbolic_grouping() {
        base::<6, 60, 36>("puma560");
        base::<6, 60, 36>("ur5");
        base::<7, 70, 43>("panda");
    }

    #[test]
    fn the_rank_is_refused_when_b_is_wrong() {
        let e = OracleRegressor::<6, 60, 35>::new(&numeric("puma560")).unwrap_err();
        assert!(e.contains("numeric rank 36"), "{e}");
        assert!(OracleRegressor::<6, 61, 36>::new(&numeric("puma560")).is_err());
    }
}
