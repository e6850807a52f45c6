//! Every fixed-rate step on the `f32` PUMA 560 and Panda (joint laws, operational laws on the
//! flange pose), Fung & Chang's on the slider-crank and the adaptive law on the PUMA 560's base
//! regressor, with a panic handler that calls an
//! undefined symbol: the release link fails ("undefined reference to
//! `iqv_step_reaches_a_panic`") if the optimised, LTO-linked steps keep any path to a panic.
//! `tests/tests/no_panic_step.rs` builds it and also reads the symbols with `nm`.
//!
//! On a microcontroller target replace `_start` by the board's entry (`cortex-m-rt`'s
//! `#[entry]`); the check is the same link.
#![no_std]
#![no_main]

use core::hint::black_box;
use iqv_models::f32::panda::Panda;
use iqv_models::f32::planar2_contact::Planar2Contact;
use iqv_models::f32::puma560::Puma560;
use iqv_models::f32::slider_crank::SliderCrank;
use iqv_models::f32::yasukawa::Yasukawa;
use iqv_runtime::control::adaptive::{AdaptiveGains, Bounds};
use iqv_runtime::control::fung::{Actuation, FungGains, Switching as FungSwitching};
use iqv_runtime::control::joint::{Gains, GvcWeighting, Law, Ordering, Switching};
use iqv_runtime::control::operational::{Inverse, TaskController, TaskGains, TaskReference};
use iqv_runtime::control::step::{self, AdaptiveStep, JointStep};
use iqv_runtime::control::ControlError;
use iqv_runtime::nalgebra::SVector;
use iqv_runtime::regressor::BaseRegressor;
use iqv_runtime::trajectory::Reference;
use iqv_runtime::TaskMap;
use iqv_runtime::{CoriolisMatrix, Dynamics, Factorizations};

extern "C" {
    /// Never defined: referenced only from the panic handler.
    fn iqv_step_reaches_a_panic() -> !;
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    // SAFETY: never runs; the link fails if this is reachable at all.
    unsafe { iqv_step_reaches_a_panic() }
}

/// Every law, both orderings, both switching terms, on `model`; returns the sum of the torques.
fn all_steps<const N: usize, M>(model: &M) -> f32
where
    M: Dynamics<N, f32> + CoriolisMatrix<N, f32> + Factorizations<N, f32>,
{
    let v = |x: f32| black_box(SVector::<f32, N>::repeat(x));
    let gains = Gains {
        kd: v(20.0),
        slope: v(10.0),
        kp: v(50.0),
    };
    let (q, qd) = (v(0.1), v(-0.2));
    let r = Reference {
        q: v(0.3),
        qd: v(0.0),
        qdd: v(0.0),
    };
    let switchings = [
        Switching::None,
        Switching::Sign { gain: v(1.0) },
        Switching::Saturation {
            gain: v(1.0),
            width: v(0.05),
        },
    ];
    let mut total = 0.0;
    let mut add = |tau: Result<SVector<f32, N>, ControlError>| match tau {
        Ok(t) => total += t.sum(),
        Err(_) => total -= 1.0,
    };
    for switching in switchings {
        for ordering in [Ordering::FromBase, Ordering::FromTip] {
            for law in [
                Law::Classical,
                Law::Gvc(GvcWeighting::R1),
                Law::Gvc(GvcWeighting::R2),
                Law::Nqv,
                Law::Ngvc,
            ] {
                let mut st = JointStep::new(black_box(law), gains);
                st.ordering = black_box(ordering);
                st.switching = switching;
                st.friction_compensation = black_box(true);
                add(step::classical(model, &mut st, &q, &qd, &r));
                add(step::gvc(model, &mut st, GvcWeighting::R1, &q, &qd, &r));
                add(step::gvc(model, &mut st, GvcWeighting::R2, &q, &qd, &r));
                add(step::normalized(model, &mut st, &q, &qd, &r));
                add(step::step(model, &mut st, &q, &qd, &r));
            }
        }
    }
    total
}

/// `TaskController::step_at` never reads its time-based reference: this one is only a type.
struct NoReference;

impl<const M: usize> TaskReference<M, f32> for NoReference {
    fn task_reference(&self, _: f64) -> Reference<M, f32> {
        Reference::hold(SVector::zeros())
    }
}

/// The operational-space laws (50)/(55)/(59) on the task map `map`, both pseudo-inverses.
fn task_steps<const N: usize, const M: usize, Mdl, F>(model: &Mdl, map: F) -> f32
where
    Mdl: Dynamics<N, f32> + CoriolisMatrix<N, f32> + Factorizations<N, f32>,
    F: TaskMap<N, M, f32> + Copy,
{
    let gains = TaskGains {
        kd: black_box(SVector::repeat(20.0)),
        slope: black_box(SVector::repeat(10.0)),
        kp: black_box(SVector::repeat(50.0)),
        damping: black_box(1e-4),
    };
    let (q, qd) = (
        black_box(SVector::repeat(0.1)),
        black_box(SVector::repeat(-0.2)),
    );
    let r = Reference::hold(black_box(SVector::repeat(0.3)));
    let mut total = 0.0;
    for law in [
        Law::Classical,
        Law::Gvc(GvcWeighting::R1),
        Law::Gvc(GvcWeighting::R2),
        Law::Nqv,
        Law::Ngvc,
    ] {
        for inverse in [Inverse::Left, Inverse::Right] {
            let mut ctl = TaskController::new(model, map, NoReference, black_box(law), gains);
            ctl.inverse = black_box(inverse);
            match ctl.step_at(&q, &qd, &r) {
                Ok(t) => total += t.sum(),
                Err(_) => total -= 1.0,
            }
        }
    }
    total
}

/// Fung & Chang's step on the slider-crank, every actuation and switching function.
fn fung_steps(model: &SliderCrank) -> f32 {
    let gains = FungGains {
        slope: black_box(SVector::repeat(5.0)),
        alpha: black_box(1.0),
        k: black_box(1.0),
        lambda_d: black_box(SVector::repeat(-15.0)),
    };
    let (q, qd, q_a) = (
        black_box(SVector::from([5.7, 0.3])),
        black_box(SVector::from([0.1, 0.0])),
        black_box(SVector::zeros()),
    );
    let r = Reference::hold(black_box(SVector::repeat(5.76)));
    let mut total = 0.0;
    for switching in [
        FungSwitching::Sign,
        FungSwitching::Saturation { width: 0.01 },
    ] {
        for actuation in [
            Actuation::AllCoordinates,
            Actuation::Independent,
            Actuation::Declared,
        ] {
            match step::fung::<2, 1, 1, _, f32>(
                model, &gains, switching, actuation, &q, &qd, &q_a, &r,
            ) {
                Ok(s) => total += s.u.sum() + s.lambda.sum(),
                Err(_) => total -= 1.0,
            }
        }
    }
    total
}

/// Every convergence law of the observer-based steps (`smc::step`), without and with limits.
fn smc_laws<const M: usize>() -> [Option<iqv_runtime::smc::SlidingLaw<M, f32>>; 10] {
    use iqv_runtime::smc::{Convergence, Limits, SlidingLaw};
    let v = |x: f32| black_box(SVector::<f32, M>::repeat(x));
    let conv = [
        Convergence::Relay { gain: v(5.0) },
        Convergence::UnitVector { gain: v(5.0) },
        Convergence::LinearPlusSign {
            rho: black_box(25.0),
            rho1: black_box(0.5),
        },
        Convergence::Power {
            rho: black_box(25.0),
            eta: black_box(0.5),
        },
        Convergence::Linear {
            rho: black_box(25.0),
        },
    ];
    let limits = Limits::symmetric(v(40.0)).ok();
    let mut out = [None; 10];
    for (i, c) in conv.into_iter().enumerate() {
        let law = SlidingLaw::new(c).ok();
        out[2 * i] = law;
        out[2 * i + 1] = law.zip(limits).map(|(l, lim)| l.with_limits(lim));
    }
    out
}

fn smc_steps<const N: usize, const M: usize, Mdl, F>(model: &Mdl, map: &F) -> f32
where
    Mdl: Dynamics<N, f32> + CoriolisMatrix<N, f32>,
    F: TaskMap<N, M, f32>,
{
    use iqv_runtime::smc::{
        step as smc, ConfigurationTask, Discretization, Observer, OperationalTask, Posture,
    };
    use iqv_runtime::trajectory::SetPoint;
    let (q, qd) = (
        black_box(SVector::<f32, N>::repeat(0.1)),
        black_box(SVector::<f32, N>::repeat(-0.2)),
    );
    let h = black_box(1e-3f32);
    let mut total = 0.0;
    for kind in [
        Discretization::ExplicitStep,
        Discretization::ZeroOrderHold,
        Discretization::FilteredDifference,
    ] {
        let kind = black_box(kind);
        for law in smc_laws::<N>().into_iter().flatten() {
            let task = Observer::new(black_box(SVector::repeat(200.0)), kind)
                .and_then(|o| ConfigurationTask::new(black_box(SVector::repeat(10.0)), law, o));
            let Ok(mut task) = task else { continue };
            let r = Reference::hold(black_box(SVector::repeat(0.3)));
            for k in 0..3 {
                match smc::configuration(model, &mut task, h * k as f32, &q, &qd, &r) {
                    Ok(t) => total += t.sum(),
                    Err(_) => total -= 1.0,
                }
            }
        }
        for law in smc_laws::<M>().into_iter().flatten() {
            let task = Observer::new(black_box(SVector::repeat(200.0)), kind).and_then(|o| {
                OperationalTask::<N, M, f32>::new(black_box(SVector::repeat(10.0)), law, o)
            });
            let posture = Posture::new(
                SetPoint::new(SVector::<f64, N>::zeros()),
                black_box(SVector::repeat(25.0)),
                black_box(SVector::repeat(10.0)),
            );
            let (Ok(mut task), Ok(mut posture)) = (task, posture) else {
                continue;
            };
            posture.bias_compensation = black_box(true);
            let r = Reference::hold(black_box(SVector::repeat(0.3)));
            let r0 = Reference::hold(black_box(SVector::repeat(0.2)));
            for k in 0..3 {
                match smc::operational(
                    model,
                    map,
                    &mut task,
                    &posture,
                    h * k as f32,
                    &q,
                    &qd,
                    &r,
                    &r0,
                ) {
                    Ok((t, e)) => total += t.sum() + e.sum(),
                    Err(_) => total -= 1.0,
                }
            }
        }
    }
    total
}

/// The force and hybrid smc steps on a 2-D task with one contact direction (planar2_contact).
fn smc_contact_steps<Mdl, F>(model: &Mdl, map: &F) -> f32
where
    Mdl: Dynamics<2, f32>,
    F: TaskMap<2, 2, f32>,
{
    use iqv_runtime::nalgebra::SMatrix;
    use iqv_runtime::smc::{step as smc, Discretization, ForceTask, HybridTask, Observer};
    let q = black_box(SVector::<f32, 2>::from([0.3, 0.8]));
    let qd = black_box(SVector::<f32, 2>::repeat(-0.2));
    let h = black_box(1e-3f32);
    let phi_x = black_box(SMatrix::<f32, 1, 2>::new(0.0, 1.0));
    let (lambda, lambda_ref) = (
        black_box(SVector::from([2.0f32])),
        black_box(SVector::from([5.0f32])),
    );
    let f0 = black_box(SVector::<f32, 2>::repeat(0.5));
    let r = Reference::hold(black_box(SVector::repeat(0.3)));
    let mut total = 0.0;
    for kind in [
        Discretization::ExplicitStep,
        Discretization::ZeroOrderHold,
        Discretization::FilteredDifference,
    ] {
        let kind = black_box(kind);
        for law in smc_laws::<1>().into_iter().flatten() {
            let obs = Observer::new(black_box(SVector::repeat(200.0)), kind);
            if let Ok(mut task) = obs.and_then(|o| {
                ForceTask::<2, 2, 1, f32>::new(black_box(SVector::repeat(50.0)), law, o)
            }) {
                for k in 0..3 {
                    match smc::force(
                        model,
                        map,
                        &mut task,
                        h * k as f32,
                        &q,
                        &phi_x,
                        &lambda,
                        &lambda_ref,
                        &f0,
                    ) {
                        Ok(t) => total += t.sum(),
                        Err(_) => total -= 1.0,
                    }
                }
            }
            let obs = Observer::new(black_box(SVector::repeat(200.0)), kind);
            let task = obs.and_then(|o| {
                HybridTask::<2, 2, 1, 1, f32>::new(
                    [1],
                    black_box(SVector::repeat(10.0)),
                    black_box(SVector::repeat(0.1)),
                    (law, o),
                    (law, o),
                )
            });
            if let Ok(mut task) = task {
                for k in 0..3 {
                    match smc::hybrid(model, map, &mut task, h * k as f32, &q, &qd, &r, &lambda) {
                        Ok(t) => total += t.sum(),
                        Err(_) => total -= 1.0,
                    }
                }
            }
        }
    }
    total
}

/// The adaptive law's fixed-rate step on the `f32` PUMA 560's base regressor: the first step
/// (nothing pending) and the next, with and without bounds, every switching term.
fn adaptive_steps(model: &Puma560) -> f32 {
    let gains = AdaptiveGains::<6, 36, f32> {
        slope: black_box(SVector::repeat(8.0)),
        kd: black_box(SVector::repeat(20.0)),
        gamma: black_box(SVector::repeat(0.5)),
    };
    let (q, qd) = (
        black_box(SVector::repeat(0.1)),
        black_box(SVector::repeat(-0.2)),
    );
    let r = Reference::hold(black_box(SVector::repeat(0.3)));
    let start = model.base_parameters();
    let bounds = Bounds::around(&start, &black_box(SVector::repeat(0.5)));
    let mut total = 0.0;
    for switching in [
        Switching::None,
        Switching::Sign {
            gain: black_box(SVector::repeat(1.0)),
        },
        Switching::Saturation {
            gain: black_box(SVector::repeat(1.0)),
            width: black_box(SVector::repeat(0.05)),
        },
    ] {
        for bounded in [false, true] {
            let mut st = AdaptiveStep::new(gains, start, black_box(1e-3));
            st.switching = switching;
            st.bounds = black_box(bounded).then_some(bounds);
            for _ in 0..2 {
                match step::adaptive(model, &mut st, &q, &qd, &r) {
                    Ok(t) => total += t.sum(),
                    Err(_) => total -= 1.0,
                }
            }
        }
    }
    total
}

/// The entry point of the freestanding Linux binary (never run: the test only links it).
#[cfg(target_os = "linux")]
#[no_mangle]
pub extern "C" fn _start() -> ! {
    let puma = black_box(Puma560::default());
    let panda = black_box(Panda::default());
    black_box(all_steps(&puma));
    black_box(all_steps(&panda));
    black_box(task_steps(&puma, puma.flange()));
    black_box(task_steps(&panda, panda.flange()));
    black_box(fung_steps(&black_box(SliderCrank::default())));
    let yasukawa = black_box(Yasukawa::default());
    black_box(smc_steps(&puma, &puma.flange()));
    black_box(smc_steps(&panda, &panda.flange()));
    black_box(smc_steps(&yasukawa, &yasukawa.position()));
    let contact = black_box(Planar2Contact::default());
    black_box(smc_contact_steps(&contact, &contact.tip()));
    black_box(adaptive_steps(&puma));
    #[cfg(feature = "reachable-panic")]
    {
        let i = black_box(7usize);
        black_box([1.0f32; 3][i]);
    }
    loop {
        core::hint::spin_loop();
    }
}
