//! Closed loops of the observer-based sliding-mode tasks (`iqv_runtime::smc`, Šabanović &
//! Uzunović 2022) on generated models under model mismatch: the controller knows the bundled
//! parameters (`A_n`), the plant carries a payload and scaled inertias plus viscous and
//! (smoothed) Coulomb friction that no controller models.
//!
//! Each run logs the controller's `σ` and `û_eq` and, from the true plant, the true
//! equivalent control `u_eq = u − Ω⁻¹ σ̇` (σ̇ from the true acceleration under the applied
//! torque; `Ω` the nominal one, as in (18)). The tests check that σ reaches and stays in a band,
//! that `û_eq` converges to `u_eq`, and for the projected tasks that the null-space torque does
//! not reach the task (`Φ Γ = 0` at every sample) while the posture converges.

use iqv_models::panda::{Panda, PandaParams};
use iqv_models::planar2::Planar2;
use iqv_models::yasukawa::{Yasukawa, YasukawaParams, YasukawaPosition};
use iqv_runtime::control::operational::{Direct, PoseQuintic, TaskReference};
use iqv_runtime::control::{ControlError, Controller, Index};
use iqv_runtime::nalgebra::{SMatrix, SVector};
use iqv_runtime::sim::{simulate_rk4_with, Log, Plant, Rk4Options};
use iqv_runtime::smc::{
    project, AffineTaskConstraint, ConfigurationController, ConfigurationTask,
    ConstraintController, Convergence, Discretization, Observer, OperationalController, Posture,
    ProjectedTask, SlidingLaw, TaskConstraint,
};
use iqv_runtime::trajectory::{Quintic, SetPoint, Trajectory};
use iqv_runtime::{CoriolisMatrix, Dynamics, ForwardDynamics, Mechanism, TaskMap};

/// Sample time of the controller (and RK4 step); `l T = 0.1` for the observer below.
const DT: f64 = 5e-4;
const L: f64 = 200.0;
const RHO: f64 = 25.0;

// ---------------------------------------------------------------------------------------------
// The true plant: a generated model with different parameters plus unmodelled friction.

/// `model` with joint friction `F(q̇) = b q̇ + f_c tanh(q̇/ε)` that the controllers do not know.
struct Rough<'a, M, const N: usize> {
    model: &'a M,
    viscous: SVector<f64, N>,
    coulomb: SVector<f64, N>,
    eps: f64,
}

impl<'a, M, const N: usize> Rough<'a, M, N> {
    fn new(model: &'a M, viscous: [f64; N], coulomb: [f64; N], eps: f64) -> Self {
        Self {
            model,
            viscous: viscous.into(),
            coulomb: coulomb.into(),
            eps,
        }
    }
}

impl<const N: usize, M: Mechanism<N>> Mechanism<N> for Rough<'_, M, N> {
    const NAME: &'static str = M::NAME;
    const JOINT_NAMES: [&'static str; N] = M::JOINT_NAMES;
    const PARAMETER_NAMES: &'static [&'static str] = M::PARAMETER_NAMES;
}

// The numeric forward dynamics of the perturbed terms.
impl<const N: usize, M: Dynamics<N>> ForwardDynamics<N> for Rough<'_, M, N> {}

impl<const N: usize, M: Dynamics<N>> Dynamics<N> for Rough<'_, M, N> {
    fn mass_matrix_into(&self, q: &SVector<f64, N>, out: &mut SMatrix<f64, N, N>) {
        self.model.mass_matrix_into(q, out);
    }
    fn coriolis_vector_into(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        out: &mut SVector<f64, N>,
    ) {
        self.model.coriolis_vector_into(q, qd, out);
    }
    fn gravity_into(&self, q: &SVector<f64, N>, out: &mut SVector<f64, N>) {
        self.model.gravity_into(q, out);
    }
    fn friction_into(&self, qd: &SVector<f64, N>, out: &mut SVector<f64, N>) {
        self.model.friction_into(qd, out);
        *out += self.viscous.component_mul(qd)
            + self
                .coulomb
                .component_mul(&qd.map(|v| (v / self.eps).tanh()));
    }
    fn inverse_dynamics_into(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
        out: &mut SVector<f64, N>,
    ) {
        self.model.inverse_dynamics_into(q, qd, qdd, out);
        let mut f = SVector::zeros();
        self.friction_into(qd, &mut f);
        let mut own = SVector::zeros();
        self.model.friction_into(qd, &mut own);
        *out += f - own;
    }
    fn kinetic_energy(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> f64 {
        self.model.kinetic_energy(q, qd)
    }
    fn potential_energy(&self, q: &SVector<f64, N>) -> f64 {
        self.model.potential_energy(q)
    }
}

/// Yasukawa with a 2 kg payload on link 3 (its COM moved outward) and 30 % larger link-2/3
/// inertias.
fn heavy_yasukawa() -> Yasukawa {
    let d = YasukawaParams::DEFAULT;
    Yasukawa::new(YasukawaParams {
        m3: d.m3 + 2.0,
        cx3: 0.55,
        jyy2: 1.3 * d.jyy2,
        jzz2: 1.3 * d.jzz2,
        jyy3: 1.3 * d.jyy3,
        jzz3: 1.3 * d.jzz3,
        ..d
    })
}

/// Unmodelled friction of the Yasukawa plant (smaller on the light distal joint).
fn rough_yasukawa(m: &Yasukawa) -> Rough<'_, Yasukawa, 3> {
    Rough::new(m, [2.0, 2.0, 1.0], [3.0, 3.0, 1.5], 0.05)
}

/// Unmodelled friction of the Panda plant (of the order of Gaz et al.'s identified values).
fn rough_panda(m: &Panda) -> Rough<'_, Panda, 7> {
    Rough::new(
        m,
        [0.5, 0.5, 0.5, 0.5, 0.2, 0.2, 0.1],
        [0.5, 0.5, 0.5, 0.5, 0.2, 0.2, 0.1],
        0.1,
    )
}

/// Unmodelled friction of the planar arm.
fn rough_planar2(m: &Planar2) -> Rough<'_, Planar2, 2> {
    Rough::new(m, [0.5, 0.5], [1.0, 1.0], 0.05)
}

/// Panda with a 1 kg payload on link 7 and 25 % larger inertias of links 5–7.
fn heavy_panda() -> Panda {
    let mut p = PandaParams::DEFAULT;
    p.m7 += 1.0;
    p.m6 *= 1.25;
    p.m5 *= 1.25;
    for i in [
        &mut p.i5xx,
        &mut p.i5yy,
        &mut p.i5zz,
        &mut p.i6xx,
        &mut p.i6yy,
        &mut p.i6zz,
        &mut p.i7xx,
        &mut p.i7yy,
        &mut p.i7zz,
    ] {
        *i *= 1.25;
    }
    Panda::new(p)
}

// ---------------------------------------------------------------------------------------------
// Log helpers.

fn col<'l>(log: &'l Log, name: &str) -> &'l [f64] {
    log.column(name)
        .unwrap_or_else(|| panic!("no column {name} in {:?}", log.names()))
}

/// `max |prefix_i|` over rows with `t ≥ t0` and `i = 1…k`.
fn max_after(log: &Log, prefix: &str, k: usize, t0: f64) -> f64 {
    let t = log.t();
    (1..=k)
        .flat_map(|i| {
            let c = col(log, &format!("{prefix}{i}"));
            c.iter()
                .zip(t)
                .filter(move |(_, t)| **t >= t0)
                .map(|(v, _)| v.abs())
        })
        .fold(0.0, f64::max)
}

/// `max |name|` over rows with `t ≥ t0`.
fn max_col_after(log: &Log, name: &str, t0: f64) -> f64 {
    col(log, name)
        .iter()
        .zip(log.t())
        .filter(|(_, t)| **t >= t0)
        .fold(0.0, |m, (v, _)| m.max(v.abs()))
}

/// A run: the log and, per row, the true equivalent control `u − Ω⁻¹σ̇` from the true plant.
struct Run<const K: usize> {
    log: Log,
    truth: Vec<SVector<f64, K>>,
}

impl<const K: usize> Run<K> {
    /// `max |û_eq,i − u_eq,i|` and `max |u_eq,i|` over `t ≥ t0`.
    fn estimate_error(&self, t0: f64) -> (f64, f64) {
        let t = self.log.t();
        let (mut err, mut scale): (f64, f64) = (0.0, 0.0);
        for i in 0..K {
            let est = col(&self.log, &format!("ueq{}", i + 1));
            for r in (0..t.len()).filter(|r| t[*r] >= t0) {
                err = err.max((est[r] - self.truth[r][i]).abs());
                scale = scale.max(self.truth[r][i].abs());
            }
        }
        (err, scale)
    }
}

/// Simulates `ctl` on `plant` from rest at `q0` and evaluates `truth(t, q, q̇, τ, q̈)` at
/// every logged row, with `q̈` the true plant's acceleration under the applied torque.
fn simulate<const N: usize, const K: usize, Tru: ForwardDynamics<N>>(
    plant: &Plant<'_, N, Tru>,
    ctl: &mut impl Controller<N>,
    q0: SVector<f64, N>,
    t_end: f64,
    truth: impl Fn(
        f64,
        &SVector<f64, N>,
        &SVector<f64, N>,
        &SVector<f64, N>,
        &SVector<f64, N>,
    ) -> SVector<f64, K>,
) -> Run<K> {
    let log = simulate_rk4_with(
        plant,
        ctl,
        q0,
        SVector::zeros(),
        t_end,
        &Rk4Options::new(DT),
    )
    .unwrap();
    let truth = (0..log.len())
        .map(|i| {
            let (t, q, qd, tau) = (
                log.t()[i],
                log.q::<N>(i).unwrap(),
                log.qd::<N>(i).unwrap(),
                log.tau::<N>(i).unwrap(),
            );
            let qdd = plant.forward_dynamics(t, &q, &qd, &tau).unwrap();
            truth(t, &q, &qd, &tau, &qdd)
        })
        .collect();
    Run { log, truth }
}

fn observer<const M: usize>(kind: Discretization) -> Observer<M> {
    Observer::new(SVector::repeat(L), kind).unwrap()
}

// ---------------------------------------------------------------------------------------------
// Configuration space (21).

/// Tracks `traj` from `q0` with law `law`; logs the true `τ_eq = τ − A_n σ̇`.
#[allow(clippy::too_many_arguments)]
fn configuration_run<const N: usize, Nom: Dynamics<N>, Tru: ForwardDynamics<N>>(
    nominal: &Nom,
    plant: &Plant<'_, N, Tru>,
    traj: Quintic<N>,
    q0: SVector<f64, N>,
    law: SlidingLaw<N>,
    kind: Discretization,
    c: f64,
    t_end: f64,
) -> Run<N> {
    let task = ConfigurationTask::new(SVector::repeat(c), law, observer(kind)).unwrap();
    let mut ctl = ConfigurationController::new(nominal, traj, task);
    simulate(plant, &mut ctl, q0, t_end, |t, q, qd, tau, qdd| {
        let r = traj.sample(t);
        let sigma_dot = qdd - r.qdd + (qd - r.qd) * c;
        tau - nominal.mass_matrix(q) * sigma_dot
    })
}

fn linear_law<const M: usize>() -> SlidingLaw<M> {
    SlidingLaw::new(Convergence::Linear { rho: RHO }).unwrap()
}

#[test]
fn configuration_task_tracks_under_payload_and_friction_on_yasukawa() {
    let nominal = Yasukawa::default();
    let truth = heavy_yasukawa();
    let rough = rough_yasukawa(&truth);
    let plant = Plant::new(&rough);
    let q0 = SVector::from([0.0, 0.3, 0.8]);
    // The reference starts 0.1 rad off the initial state in every joint.
    let traj = Quintic::new(
        q0 + SVector::repeat(0.1),
        SVector::from([0.9, -0.2, 1.4]),
        1.5,
    )
    .unwrap();
    for kind in [
        Discretization::ExplicitStep,
        Discretization::ZeroOrderHold,
        Discretization::FilteredDifference,
    ] {
        let run = configuration_run(&nominal, &plant, traj, q0, linear_law(), kind, 10.0, 2.0);
        let band = max_after(&run.log, "sigma", 3, 0.3);
        let (err, scale) = run.estimate_error(0.3);
        let e_end = *col(&run.log, "e_norm").last().unwrap();
        println!(
            "yasukawa configuration {kind:?}: |σ| ≤ {band:.2e} rad/s after 0.3 s, \
             |û_eq − τ_eq| ≤ {err:.3} N·m of |τ_eq| ≤ {scale:.1}, ‖e(2 s)‖ = {e_end:.1e}"
        );
        // Initial |σ| = 1.1 rad/s; σ must drop by more than two orders and stay there.
        assert!(max_after(&run.log, "sigma", 3, 0.0) > 0.5);
        // During the motion the band is set by the observer lag on the friction transients
        // (|σ| ≈ Ω Δu / (l + ρ)); once the reference stops, σ settles far below it.
        assert!(band < 2e-2, "{kind:?}: σ band {band}");
        let rest = max_after(&run.log, "sigma", 3, 1.7);
        assert!(rest < 1e-3, "{kind:?}: σ at rest {rest}");
        assert!(
            err < 0.02 * scale,
            "{kind:?}: estimate error {err} of {scale}"
        );
        assert!(e_end < 1e-3, "{kind:?}: final error {e_end}");
    }
}

#[test]
fn configuration_task_tracks_under_payload_and_friction_on_panda() {
    let nominal = Panda::default();
    let truth = heavy_panda();
    let rough = rough_panda(&truth);
    let plant = Plant::new(&rough);
    let q0 = SVector::from([0.0, -0.3, 0.0, -1.8, 1.57, 1.0, 0.0]);
    let goal = q0 + SVector::from([0.4, 0.3, -0.3, 0.4, -0.3, 0.3, 0.5]);
    let traj = Quintic::new(q0 + SVector::repeat(0.05), goal, 1.0).unwrap();
    let run = configuration_run(
        &nominal,
        &plant,
        traj,
        q0,
        linear_law(),
        Discretization::ZeroOrderHold,
        10.0,
        1.5,
    );
    let band = max_after(&run.log, "sigma", 7, 0.3);
    let (err, scale) = run.estimate_error(0.3);
    println!(
        "panda configuration: |σ| ≤ {band:.2e} rad/s after 0.3 s, \
         |û_eq − τ_eq| ≤ {err:.3} N·m of {scale:.1}"
    );
    assert!(max_after(&run.log, "sigma", 7, 0.0) > 0.4);
    // The band is widest in the low-inertia directions of A_n (joints 1 and 3 are nearly
    // aligned here, joint 7 is light): a torque error of 0.03 N·m gives |σ| of a few 1e-2.
    assert!(band < 5e-2, "σ band {band}");
    let rest = max_after(&run.log, "sigma", 7, 1.2);
    assert!(rest < 5e-3, "σ at rest {rest}");
    assert!(err < 0.02 * scale, "estimate error {err} of {scale}");
}

/// Every convergence term holds σ in a band on the planar arm (the relay laws, which do not use
/// the observer, in a wider one: their chattering is about `T Ω K`; the purely linear law in a
/// wider one than the laws with a switching or non-Lipschitz term, which reject the observer's
/// lag on the friction transients better).
#[test]
fn every_law_variant_slides_on_planar2() {
    let nominal = Planar2::default();
    let truth = Planar2::new(iqv_models::planar2::Planar2Params {
        m2: 1.5,
        i2: 0.125,
        ..Default::default()
    });
    let rough = rough_planar2(&truth);
    let plant = Plant::new(&rough);
    let q0 = SVector::from([-1.2, 0.8]);
    let traj = Quintic::new(q0 + SVector::repeat(0.1), SVector::from([-0.4, 1.5]), 1.0).unwrap();
    let cases = [
        (
            "relay",
            Convergence::Relay {
                gain: SVector::from([60.0, 30.0]),
            },
            0.3,
        ),
        (
            "unit vector",
            Convergence::UnitVector {
                gain: SVector::from([70.0, 40.0]),
            },
            0.3,
        ),
        (
            "linear + sign",
            Convergence::LinearPlusSign {
                rho: RHO,
                rho1: 2.0,
            },
            5e-3,
        ),
        ("power", Convergence::Power { rho: RHO, eta: 0.5 }, 5e-3),
        ("linear", Convergence::Linear { rho: RHO }, 3e-2),
    ];
    for (name, conv, band_limit) in cases {
        let law = SlidingLaw::new(conv).unwrap();
        let run = configuration_run(
            &nominal,
            &plant,
            traj,
            q0,
            law,
            Discretization::ZeroOrderHold,
            10.0,
            1.5,
        );
        let band = max_after(&run.log, "sigma", 2, 0.4);
        let (err, scale) = run.estimate_error(0.4);
        println!(
            "planar2 {name}: |σ| ≤ {band:.2e} after 0.4 s; |û_eq − τ_eq| ≤ {err:.2} of {scale:.1}"
        );
        assert!(band < band_limit, "{name}: σ band {band}");
        // With a switching term (relay, unit vector, ρ₁ sign σ) the true u_eq switches too,
        // through ΔA q̈, and only its mean can be estimated: check the continuous laws.
        if matches!(conv, Convergence::Linear { .. } | Convergence::Power { .. }) {
            assert!(
                err < 0.03 * scale,
                "{name}: estimate error {err} of {scale}"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Constraint space (22)–(23).

/// Holds `constraint` with the posture `posture` in the null space; logs the true `f_eq`.
fn constraint_run<const N: usize, const P: usize, Nom, Tru, Cst, T>(
    nominal: &Nom,
    plant: &Plant<'_, N, Tru>,
    constraint: Cst,
    posture: Posture<N, T>,
    q0: SVector<f64, N>,
    c: f64,
    t_end: f64,
) -> Run<P>
where
    Nom: Dynamics<N> + CoriolisMatrix<N>,
    Tru: ForwardDynamics<N>,
    Cst: TaskConstraint<N, P> + Copy,
    T: Trajectory<N>,
{
    let task = ProjectedTask::new(
        SVector::repeat(c),
        linear_law(),
        observer(Discretization::ZeroOrderHold),
    )
    .unwrap();
    let mut ctl = ConstraintController::new(nominal, constraint, posture, task);
    simulate(plant, &mut ctl, q0, t_end, |_, q, qd, tau, qdd| {
        let jac = constraint.jacobian(q);
        let p = project(&nominal.mass_matrix(q), &jac).unwrap();
        let sigma_dot = jac * qdd + constraint.bias(q, qd) + jac * qd * c;
        // f = Φ^#ᵀ τ exactly, since Φ A⁻¹ Γᵀ = 0.
        p.inverse.transpose() * tau - p.inertia * sigma_dot
    })
}

#[test]
fn constraint_task_holds_a_plane_on_yasukawa_while_the_posture_moves() {
    let nominal = Yasukawa::default();
    let truth = heavy_yasukawa();
    let rough = rough_yasukawa(&truth);
    let plant = Plant::new(&rough);
    let q0 = SVector::from([0.0, 0.3, 0.8]);
    let z0 = nominal.position().value(&q0)[2] + 0.02;
    // Tip height z = z0 (2 cm above the start); the posture swings joint 1 and folds the arm.
    let plane = AffineTaskConstraint {
        map: nominal.position(),
        selection: SMatrix::<f64, 1, 3>::new(0.0, 0.0, 1.0),
        origin: SVector::from([0.0, 0.0, z0]),
    };
    let goal = SVector::from([1.0, 0.5, 0.5]);
    let posture = Posture::new(
        Quintic::new(q0, goal, 1.5).unwrap(),
        SVector::repeat(100.0),
        SVector::repeat(20.0),
    )
    .unwrap();
    let run = constraint_run(&nominal, &plant, plane, posture, q0, 10.0, 2.0);
    let band = max_after(&run.log, "sigma", 1, 0.3);
    let phi = max_after(&run.log, "phi", 1, 0.6);
    let leak = max_col_after(&run.log, "null_leak", 0.0);
    let (err, scale) = run.estimate_error(0.3);
    let q_end = run.log.q::<3>(run.log.len() - 1).unwrap();
    println!(
        "yasukawa plane: |σ_φ| ≤ {band:.2e} m/s after 0.3 s, |φ| ≤ {phi:.2e} m after 0.6 s, \
         max|Φ_q Γ| = {leak:.1e}, |f̂_eq − f_eq| ≤ {err:.3} N of {scale:.1}, q(2 s) = {:.3?}",
        q_end.as_slice()
    );
    assert!(
        (col(&run.log, "phi1")[0] + 0.02).abs() < 1e-12,
        "starts 2 cm off the plane"
    );
    assert!(band < 5e-3, "σ band {band}");
    assert!(phi < 5e-4, "φ {phi}");
    assert!(leak < 1e-12, "Φ_q Γ = {leak}");
    assert!(err < 0.02 * scale, "estimate error {err} of {scale}");
    // Joint 1 is free in the plane: the posture brings it to its goal.
    assert!((q_end[0] - goal[0]).abs() < 1e-2, "{q_end}");
}

#[test]
fn constraint_task_holds_a_vertical_line_on_panda() {
    let nominal = Panda::default();
    let truth = heavy_panda();
    let rough = rough_panda(&truth);
    let plant = Plant::new(&rough);
    let q0 = SVector::from([0.0, -0.3, 0.0, -1.8, 1.57, 1.0, 0.0]);
    let x0 = nominal.flange().value(&q0);
    // Flange position on the vertical line through (x0 + 1 cm, y0): φ = (x − x_l, y − y_l).
    let line = AffineTaskConstraint {
        map: nominal.flange(),
        selection: SMatrix::<f64, 2, 6>::from_fn(|i, j| if i == j { 1.0 } else { 0.0 }),
        origin: x0 + SVector::from([0.01, 0.0, 0.0, 0.0, 0.0, 0.0]),
    };
    let posture = Posture::new(
        Quintic::new(
            q0,
            q0 + SVector::from([0.0, 0.3, 0.0, -0.4, 0.3, 0.3, 0.4]),
            1.0,
        )
        .unwrap(),
        SVector::repeat(100.0),
        SVector::repeat(20.0),
    )
    .unwrap();
    let run = constraint_run(&nominal, &plant, line, posture, q0, 10.0, 1.5);
    let band = max_after(&run.log, "sigma", 2, 0.3);
    let phi = max_after(&run.log, "phi", 2, 0.6);
    let leak = max_col_after(&run.log, "null_leak", 0.0);
    let (err, scale) = run.estimate_error(0.3);
    let z = |i: usize| nominal.flange().value(&run.log.q::<7>(i).unwrap())[2];
    let (z_start, z_end) = (z(0), z(run.log.len() - 1));
    println!(
        "panda line: |σ_φ| ≤ {band:.2e} m/s after 0.3 s, |φ| ≤ {phi:.2e} m after 0.6 s, \
         max|Φ_q Γ| = {leak:.1e}, |f̂_eq − f_eq| ≤ {err:.3} N of {scale:.1}, flange z {z_start:.3} → {z_end:.3} m"
    );
    assert!(band < 5e-3, "σ band {band}");
    assert!(phi < 5e-4, "φ {phi}");
    assert!(leak < 1e-12, "Φ_q Γ = {leak}");
    assert!(err < 0.03 * scale, "estimate error {err} of {scale}");
    // The posture moved the flange along the line (z is free), not just held it.
    assert!((z_end - z_start).abs() > 0.05, "z {z_start} → {z_end}");
}

// ---------------------------------------------------------------------------------------------
// Operational space (24)–(25).

/// Tracks the task reference `x_ref` with posture `posture`; logs the true `f_eq`.
#[allow(clippy::too_many_arguments)]
fn operational_run<const N: usize, const M: usize, Nom, Tru, F, R, T>(
    nominal: &Nom,
    plant: &Plant<'_, N, Tru>,
    map: F,
    x_ref: R,
    posture: Posture<N, T>,
    q0: SVector<f64, N>,
    c: f64,
    t_end: f64,
) -> Run<M>
where
    Nom: Dynamics<N> + CoriolisMatrix<N>,
    Tru: ForwardDynamics<N>,
    F: TaskMap<N, M> + Copy,
    R: TaskReference<M> + Copy,
    T: Trajectory<N>,
{
    let task = ProjectedTask::new(
        SVector::repeat(c),
        linear_law(),
        observer(Discretization::ZeroOrderHold),
    )
    .unwrap();
    let mut ctl = OperationalController::new(nominal, map, x_ref, posture, task);
    simulate(plant, &mut ctl, q0, t_end, |t, q, qd, tau, qdd| {
        let j = map.jacobian(q);
        let p = project(&nominal.mass_matrix(q), &j).unwrap();
        let r = x_ref.task_reference(t);
        let sigma_dot = j * qdd + map.jacobian_dot_qd(q, qd) - r.qdd + (j * qd - r.qd) * c;
        p.inverse.transpose() * tau - p.inertia * sigma_dot
    })
}

#[test]
fn operational_task_with_null_space_posture_on_panda() {
    let nominal = Panda::default();
    let truth = heavy_panda();
    let rough = rough_panda(&truth);
    let plant = Plant::new(&rough);
    let flange = nominal.flange();
    let q0 = SVector::from([0.0, -0.3, 0.0, -1.8, 1.57, 1.0, 0.0]);
    let q1 = q0 + SVector::from([0.15, 0.1, -0.1, 0.15, 0.1, -0.1, 0.15]);
    // The task starts 2 cm / 0.02 rad off and ends at the pose of q1; the posture q0 → q1 fixes
    // the one redundant direction, so the arm must end at q1. The orientation turns on SO(3)
    // with the angular velocity the flange's Jacobian rows expect.
    let x_ref = PoseQuintic::new(
        &flange,
        flange.value(&q0) + SVector::repeat(0.02),
        flange.value(&q1),
        1.0,
    )
    .unwrap();
    let posture = Posture::new(
        Quintic::new(q0, q1, 1.0).unwrap(),
        SVector::repeat(100.0),
        SVector::repeat(20.0),
    )
    .unwrap();
    let run = operational_run(&nominal, &plant, flange, x_ref, posture, q0, 10.0, 2.0);
    let band = max_after(&run.log, "sigma", 6, 0.3);
    let leak = max_col_after(&run.log, "null_leak", 0.0);
    let (err, scale) = run.estimate_error(0.3);
    let ex = *col(&run.log, "ex_norm").last().unwrap();
    let q_end = run.log.q::<7>(run.log.len() - 1).unwrap();
    println!(
        "panda operational: |σ_x| ≤ {band:.2e} after 0.3 s, max|J Γ_x| = {leak:.1e}, \
         |f̂_eq − f_eq| ≤ {err:.3} of {scale:.1}, ‖e_x(2 s)‖ = {ex:.1e}, ‖q − q1‖ = {:.1e}",
        (q_end - q1).norm()
    );
    assert!(max_after(&run.log, "sigma", 6, 0.0) > 0.15);
    // During the motion the band is set by the observer lag (friction transients at the stop).
    assert!(band < 3e-2, "σ band {band}");
    let rest = max_after(&run.log, "sigma", 6, 1.2);
    assert!(rest < 5e-3, "σ at rest {rest}");
    assert!(leak < 1e-12, "J Γ_x = {leak}");
    assert!(err < 0.03 * scale, "estimate error {err} of {scale}");
    assert!(ex < 1e-4, "task error {ex}");
    // The posture fixes the redundant direction; what is left is the unmodelled payload gravity
    // and friction in the null space, resisted only by the posture PD (k_P = 100 s⁻²).
    assert!((q_end - q1).norm() < 0.1, "posture {q_end} vs {q1}");
}

/// The horizontal tip position `(x, y)` of the Yasukawa arm: a 2-D task with a 1-D null space.
#[derive(Clone, Copy)]
struct TipXy<'a>(YasukawaPosition<'a>);

impl TaskMap<3, 2> for TipXy<'_> {
    const NAME: &'static str = "tip_xy";
    const COORDINATES: [&'static str; 2] = ["x", "y"];
    fn value_into(&self, q: &SVector<f64, 3>, out: &mut SVector<f64, 2>) {
        *out = self.0.value(q).fixed_rows::<2>(0).into();
    }
    fn jacobian_into(&self, q: &SVector<f64, 3>, out: &mut SMatrix<f64, 2, 3>) {
        *out = self.0.jacobian(q).fixed_rows::<2>(0).into();
    }
    fn jacobian_dot_into(
        &self,
        q: &SVector<f64, 3>,
        qd: &SVector<f64, 3>,
        out: &mut SMatrix<f64, 2, 3>,
    ) {
        *out = self.0.jacobian_dot(q, qd).fixed_rows::<2>(0).into();
    }
    fn jacobian_dot_qd_into(
        &self,
        q: &SVector<f64, 3>,
        qd: &SVector<f64, 3>,
        out: &mut SVector<f64, 2>,
    ) {
        *out = self.0.jacobian_dot_qd(q, qd).fixed_rows::<2>(0).into();
    }
}

#[test]
fn operational_task_with_null_space_posture_on_yasukawa() {
    let nominal = Yasukawa::default();
    let truth = heavy_yasukawa();
    let rough = rough_yasukawa(&truth);
    let plant = Plant::new(&rough);
    let map = TipXy(nominal.position());
    let q0 = SVector::from([0.0, 0.3, 0.8]);
    let q1 = SVector::from([0.6, 0.5, 0.6]);
    let x_ref = Direct(
        Quintic::new(
            map.value(&q0) + SVector::from([0.02, -0.02]),
            map.value(&q1),
            1.0,
        )
        .unwrap(),
    );
    let posture = Posture::new(
        SetPoint::new(q1),
        SVector::repeat(100.0),
        SVector::repeat(20.0),
    )
    .unwrap();
    let run = operational_run(&nominal, &plant, map, x_ref, posture, q0, 10.0, 2.0);
    let band = max_after(&run.log, "sigma", 2, 0.3);
    let leak = max_col_after(&run.log, "null_leak", 0.0);
    let (err, scale) = run.estimate_error(0.3);
    let q_end = run.log.q::<3>(run.log.len() - 1).unwrap();
    println!(
        "yasukawa operational xy: |σ_x| ≤ {band:.2e} after 0.3 s, max|J Γ_x| = {leak:.1e}, \
         |f̂_eq − f_eq| ≤ {err:.3} of {scale:.1}, ‖q − q1‖ = {:.1e}",
        (q_end - q1).norm()
    );
    assert!(band < 1.5e-2, "σ band {band}");
    let rest = max_after(&run.log, "sigma", 2, 1.2);
    assert!(rest < 1e-3, "σ at rest {rest}");
    assert!(leak < 1e-12, "J Γ_x = {leak}");
    // The largest errors are at the stop, where Coulomb friction reverses within ~0.05 rad/s.
    assert!(err < 0.05 * scale, "estimate error {err} of {scale}");
    assert!((q_end - q1).norm() < 0.1, "posture {q_end} vs {q1}");
}

// ---------------------------------------------------------------------------------------------
// Errors instead of NaN.

#[test]
fn a_singular_task_is_an_error_not_nan() {
    let nominal = Yasukawa::default();
    let task = ProjectedTask::<3, 3>::new(
        SVector::repeat(10.0),
        linear_law(),
        observer(Discretization::ZeroOrderHold),
    )
    .unwrap();
    let posture = Posture::new(
        SetPoint::new(SVector::zeros()),
        SVector::zeros(),
        SVector::zeros(),
    )
    .unwrap();
    let x = nominal.position().value(&SVector::zeros());
    let mut ctl = OperationalController::new(
        &nominal,
        nominal.position(),
        Direct(SetPoint::new(x)),
        posture,
        task,
    );
    // Arm stretched (q3 = 0): the 3-D position Jacobian has rank 2.
    let r = ctl.torque(0.0, &SVector::from([0.2, 0.4, 0.0]), &SVector::zeros());
    // The error names the matrix, its third pivot (rounding away from zero) and the value.
    let e = r.unwrap_err();
    assert!(
        matches!(e, ControlError::Singular { quantity: "Φ A_n⁻¹ Φᵀ", index: Index::Pivot(2), value } if value.abs() < 1e-12),
        "{e:?}"
    );
    let text = e.to_string();
    assert!(
        text.starts_with("singular Φ A_n⁻¹ Φᵀ: pivot 2 is ") && text.contains('e'),
        "{text}"
    );
    let r = ctl.torque(0.0, &SVector::from([0.2, 0.4, f64::NAN]), &SVector::zeros());
    assert!(
        matches!(r, Err(ControlError::NonFiniteValue { quantity: "q", index: Index::Joint(2), value }) if value.is_nan()),
        "{r:?}"
    );
    assert!(ctl
        .torque(0.0, &SVector::from([0.2, 0.4, 0.5]), &SVector::zeros())
        .is_ok());
}
