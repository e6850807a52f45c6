//! Fung & Chang's experiments with a non-zero applied force (issue 16): slider friction F_B and
//! external force F_E on the slider-crank, the cutting force P on the quick-return, the force
//! F_C on the toggle's slider C, each with the controller told the force exactly, a nominal
//! 50 % estimate, or nothing; the force-gain (K) study; the periodic quick-return motion; and
//! the λ(0) question with the chapter's own representation ([`crate::fung_chapter`]).
//!
//! Every force magnitude here is \[R\] (the chapter gives none). Gains as in [`crate::fung`]:
//! Λ = 5, α = 1, sgn switching, RK4 at 0.2 ms with the input held over a step, logged every
//! 2 ms. The quantities judged are the plant's: its coordinates and its multiplier (the KKT
//! solve of the simulated mechanism under the applied input and the true forces).

use crate::fung::AppliedForces;
use iqv_runtime::constrained::{forward_dynamics, rk4_step, solve_dependent, Baumgarte};
use iqv_runtime::control::fung::{FungController, FungGains};
use iqv_runtime::control::ControlError;
use iqv_runtime::nalgebra::{SVector, Vector1};
use iqv_runtime::trajectory::{Reference, Trajectory};
use iqv_runtime::{Constraints, CoriolisMatrix, Dynamics, ReducedMap};

/// Where the force loop's λ comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Feedback {
    /// The runtime's law: λ predicted by the controller's model with the forces it was told
    /// (the algebraic loop solved exactly, `λ = λ_d + λ0/(1+K)`).
    Model,
    /// An ideal force sensor: the plant's λ at the same instant, the loop solved
    /// algebraically (the chapter's implicit assumption).
    Sensor,
    /// A sampled force sensor: the plant's λ of the previous sample (reading 0 before t = 0).
    SampledSensor,
}

/// One experiment's settings.
pub struct Case<'a, const N: usize> {
    /// The forces acting on the plant, `Q_A(Q, Q̇)`.
    pub applied: AppliedForces<'a, N>,
    /// The fraction of `Q_A` the controller is told (1 exact, 0.5 nominal, 0 unaware).
    pub told: f64,
    /// Force gain K.
    pub k: f64,
    pub feedback: Feedback,
    pub t_end: f64,
}

impl<const N: usize> core::fmt::Debug for Case<'_, N> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Case")
            .field("told", &self.told)
            .field("k", &self.k)
            .field("feedback", &self.feedback)
            .field("t_end", &self.t_end)
            .finish_non_exhaustive()
    }
}

/// A logged run.
#[derive(Debug)]
pub struct CaseRun<const N: usize, const K: usize> {
    pub t: Vec<f64>,
    pub q: Vec<SVector<f64, N>>,
    pub qd: Vec<SVector<f64, N>>,
    pub u: Vec<SVector<f64, N>>,
    /// Tracking error of the independent coordinate, `q − q_d(t)`.
    pub e: Vec<f64>,
    /// The plant's multiplier (standard sign).
    pub lambda: Vec<SVector<f64, K>>,
    /// The desired multiplier.
    pub lambda_d: SVector<f64, K>,
    /// Where the multiplier left |λ| ≤ 1e6 (the run stops there), if it did.
    pub diverged_at: Option<f64>,
    pub max_drift: f64,
}

impl<const N: usize, const K: usize> CaseRun<N, K> {
    fn window(&self, from: f64) -> impl Iterator<Item = usize> + '_ {
        (0..self.t.len()).filter(move |&i| self.t[i] >= from)
    }

    /// Largest |e| from `from` on.
    pub fn error_after(&self, from: f64) -> f64 {
        self.window(from).fold(0.0, |a, i| a.max(self.e[i].abs()))
    }

    /// First time after which |e| stays within `fraction·|e(0)|`.
    pub fn band_time(&self, fraction: f64) -> Option<f64> {
        let e0 = self.e.first()?.abs();
        let last = self.e.iter().rposition(|e| e.abs() > fraction * e0)?;
        self.t.get(last + 1).copied()
    }

    /// Largest |λ − λ_d| (any multiplier) from `from` on.
    pub fn force_error_after(&self, from: f64) -> f64 {
        self.window(from)
            .fold(0.0, |a, i| a.max((self.lambda[i] - self.lambda_d).amax()))
    }

    /// RMS of |λ − λ_d| (largest multiplier) from `from` on.
    pub fn force_rms_after(&self, from: f64) -> f64 {
        let idx: Vec<usize> = self.window(from).collect();
        let sq = idx
            .iter()
            .map(|&i| (self.lambda[i] - self.lambda_d).amax().powi(2))
            .sum::<f64>();
        (sq / idx.len().max(1) as f64).sqrt()
    }

    /// Mean of λ − λ_d over `from..`, per multiplier.
    pub fn force_bias_after(&self, from: f64) -> SVector<f64, K> {
        let idx: Vec<usize> = self.window(from).collect();
        idx.iter().fold(SVector::zeros(), |a, &i| {
            a + (self.lambda[i] - self.lambda_d)
        }) / idx.len().max(1) as f64
    }

    /// The last logged time.
    pub fn horizon(&self) -> f64 {
        self.t.last().copied().unwrap_or(0.0)
    }
}

/// A crank turning at a constant rate: `q_d = start + rate·t`.
#[derive(Clone, Copy, Debug)]
pub struct Spin {
    pub start: f64,
    pub rate: f64,
}

impl Trajectory<1> for Spin {
    fn sample(&self, t: f64) -> Reference<1> {
        Reference {
            q: Vector1::new(self.start + self.rate * t),
            qd: Vector1::new(self.rate),
            qdd: Vector1::zeros(),
        }
    }
}

/// The force/motion law with controller model `ctl_model` on the plant `plant` (the same
/// constraints), from `q_guess` at rest, tracking `traj`, with `lambda_d` and `case`.
pub fn run_case<const N: usize, const K: usize, Mc, Mp, T>(
    ctl_model: &Mc,
    plant: &Mp,
    q_guess: SVector<f64, N>,
    traj: T,
    lambda_d: SVector<f64, K>,
    case: &Case<'_, N>,
) -> Result<CaseRun<N, K>, ControlError>
where
    Mc: Dynamics<N> + CoriolisMatrix<N> + Constraints<N, K> + ReducedMap<N, 1>,
    Mp: Dynamics<N> + CoriolisMatrix<N> + Constraints<N, K>,
    T: Trajectory<1>,
{
    let gains = FungGains {
        slope: Vector1::new(5.0),
        alpha: 1.0,
        k: case.k,
        lambda_d,
    };
    let mut ctl = FungController::<N, K, 1, _, _>::new(ctl_model, &traj, gains);
    ctl.actuation = iqv_runtime::control::fung::Actuation::AllCoordinates;
    let indep = <Mc as Constraints<N, K>>::INDEPENDENT[0];
    let mut q = solve_dependent::<N, K, _>(plant, &q_guess, 1e-14, 50)?;
    let mut qd = SVector::<f64, N>::zeros();
    let dt = 2e-4;
    let steps = (case.t_end / dt).round() as usize;
    let stab = Baumgarte {
        alpha: 20.0,
        beta: 20.0,
    };
    let mut run = CaseRun {
        t: Vec::new(),
        q: Vec::new(),
        qd: Vec::new(),
        u: Vec::new(),
        e: Vec::new(),
        lambda: Vec::new(),
        lambda_d,
        diverged_at: None,
        max_drift: 0.0,
    };
    let mut sensed = SVector::<f64, K>::zeros();
    for i in 0..=steps {
        let t = i as f64 * dt;
        let qa = (case.applied)(&q, &qd);
        let told = qa * case.told;
        let u = match case.feedback {
            Feedback::Model => ctl.step(t, &q, &qd, &told)?.u,
            Feedback::Sensor | Feedback::SampledSensor => {
                // U0 alone (λ_c = 0), then λ_c from the measured λ.
                ctl.gains.k = 0.0;
                ctl.gains.lambda_d = SVector::zeros();
                let u0 = ctl.step(t, &q, &qd, &told)?.u;
                let lambda_c = if case.feedback == Feedback::Sensor {
                    let l0 = forward_dynamics::<N, K, _>(plant, &q, &qd, &(u0 + qa), stab)?.lambda;
                    lambda_d - l0 * (case.k / (1.0 + case.k))
                } else {
                    lambda_d - (sensed - lambda_d) * case.k
                };
                u0 + plant.constraint_jacobian(&q).transpose() * lambda_c
            }
        };
        let lambda = forward_dynamics::<N, K, _>(plant, &q, &qd, &(u + qa), stab)?.lambda;
        sensed = lambda;
        if i % 10 == 0 {
            run.t.push(t);
            run.q.push(q);
            run.qd.push(qd);
            run.u.push(u);
            run.e.push(q[indep] - traj.sample(t).q[0]);
            run.lambda.push(lambda);
        }
        run.max_drift = run.max_drift.max(plant.constraint(&q).amax());
        if lambda.amax() > 1e6 {
            run.diverged_at = Some(t);
            break;
        }
        if i < steps {
            (q, qd) = rk4_step::<N, K, _>(plant, &q, &qd, &(u + qa), dt, stab)?;
        }
    }
    Ok(run)
}

/// `Σ_k (∂x/∂Q_k)ᵀ F` for a point force `f` along an output `x` whose rate is `rate(q, q̇)`.
pub fn along<const N: usize>(
    rate: impl Fn(&SVector<f64, N>, &SVector<f64, N>) -> f64,
    q: &SVector<f64, N>,
    f: f64,
) -> SVector<f64, N> {
    SVector::<f64, N>::from_fn(|k, _| {
        let mut e = SVector::<f64, N>::zeros();
        e[k] = 1.0;
        rate(q, &e) * f
    })
}

/// Smooth Coulomb friction `−F tanh(v / 1 mm/s)`.
pub fn coulomb(v: f64, f: f64) -> f64 {
    -f * (v / 1e-3).tanh()
}

/// The estimates compared in every disturbance case.
pub const TOLD: [(f64, &str); 3] = [(1.0, "told exactly"), (0.5, "told 50 %"), (0.0, "unaware")];
