//! The observer-based fixed-rate steps (`iqv_runtime::smc::step`), run on the counting scalar
//! and the stand-in kernels, equal the compiler's closed form
//! (`iqv_compiler::emit::step_cost::smc_numeric`) for every option (convergence law, observer
//! discretization, limits) on several shapes; the `iqv stats` row (`smc_worst`) bounds every
//! option and each of its categories is met by one; on a pose task, with every `so3` branch of
//! the orientation error (`x ⊖ x_d`) added.

use iqv_compiler::emit::stats::OpStats;
use iqv_compiler::emit::step_cost::{
    orientation_difference, orientation_worst, smc_numeric, smc_worst, SmcConvergence,
    SmcDiscretization, SmcOptions, SmcTask,
};
use iqv_opcount::stub::{c, tuple, PoseStub, Stub, TaskStub};
use iqv_opcount::{count, Counted, Counts};
use iqv_runtime::nalgebra::SVector;
use iqv_runtime::smc::{
    step, ConfigurationTask, Convergence, Discretization, Limits, Observer, OperationalTask,
    Posture, SlidingLaw,
};
use iqv_runtime::trajectory::{Reference, SetPoint};

mod common;
use common::{cases, taken, Case};

const H: f64 = 1e-3;

fn law<const M: usize>(o: SmcOptions) -> SlidingLaw<M, Counted> {
    let convergence = match o.convergence {
        SmcConvergence::Relay => Convergence::Relay {
            gain: SVector::repeat(c(5.0)),
        },
        SmcConvergence::UnitVector => Convergence::UnitVector {
            gain: SVector::repeat(c(5.0)),
        },
        SmcConvergence::LinearPlusSign => Convergence::LinearPlusSign {
            rho: c(25.0),
            rho1: c(0.5),
        },
        SmcConvergence::Power => Convergence::Power {
            rho: c(25.0),
            eta: c(0.5),
        },
        SmcConvergence::Linear => Convergence::Linear { rho: c(25.0) },
    };
    let law = SlidingLaw::new(convergence).unwrap();
    if o.limits {
        // Tight enough that some components clamp.
        law.with_limits(Limits::symmetric(SVector::repeat(c(0.5))).unwrap())
    } else {
        law
    }
}

fn observer<const M: usize>(o: SmcOptions) -> Observer<M, Counted> {
    let kind = match o.discretization {
        SmcDiscretization::ExplicitStep => Discretization::ExplicitStep,
        SmcDiscretization::ZeroOrderHold => Discretization::ZeroOrderHold,
        SmcDiscretization::FilteredDifference => Discretization::FilteredDifference,
    };
    Observer::new(SVector::repeat(c(200.0)), kind).unwrap()
}

fn state<const N: usize>(k: usize) -> (SVector<Counted, N>, SVector<Counted, N>) {
    let q = SVector::from_fn(|i, _| c(0.1 * i as f64 + 0.01 * k as f64));
    let qd = SVector::from_fn(|i, _| c(-0.2 + 0.05 * i as f64));
    (q, qd)
}

fn want(s: OpStats) -> [usize; 8] {
    [
        s.add,
        s.mul,
        s.div,
        s.fma,
        s.neg,
        s.sqrt,
        s.sin_cos,
        s.other_calls,
    ]
}

/// Three samples `h` apart: the first starts the observer, the second (counted, the worst:
/// `h` changed, so the decay is recomputed) and the third (same `h`) must cost no more.
fn three(mut step: impl FnMut(usize) -> bool) -> (Counts, Counts) {
    assert!(step(0));
    let (ok, second) = count(|| step(1));
    assert!(ok);
    let (ok, third) = count(|| step(2));
    assert!(ok);
    (second, third)
}

fn configuration<const N: usize>(o: SmcOptions) -> (Counts, Counts) {
    let mut task = ConfigurationTask::new(SVector::repeat(c(10.0)), law(o), observer(o)).unwrap();
    let r = Reference {
        q: SVector::repeat(c(1.0)),
        qd: SVector::repeat(c(0.1)),
        qdd: SVector::repeat(c(-0.4)),
    };
    three(|k| {
        let (q, qd) = state::<N>(k);
        step::configuration(&Stub::<N>, &mut task, c(H), &q, &qd, &r)
            .is_ok_and(|t| t.iter().all(|x| x.0.is_finite()))
    })
}

fn operational<const N: usize, const M: usize>(o: SmcOptions) -> (Counts, Counts) {
    let mut task =
        OperationalTask::<N, M, Counted>::new(SVector::repeat(c(10.0)), law(o), observer(o))
            .unwrap();
    let posture = Posture::new(
        SetPoint::new(SVector::<f64, N>::zeros()),
        SVector::repeat(c(25.0)),
        SVector::repeat(c(10.0)),
    )
    .unwrap();
    let r = Reference {
        q: SVector::<Counted, M>::repeat(c(1.0)),
        qd: SVector::repeat(c(0.1)),
        qdd: SVector::repeat(c(-0.4)),
    };
    let r0 = Reference {
        q: SVector::<Counted, N>::repeat(c(0.3)),
        qd: SVector::repeat(c(0.0)),
        qdd: SVector::repeat(c(0.1)),
    };
    three(|k| {
        let (q, qd) = state::<N>(k);
        step::operational(
            &Stub::<N>,
            &TaskStub::<M>,
            &mut task,
            &posture,
            c(H),
            &q,
            &qd,
            &r,
            &r0,
        )
        .is_ok_and(|(t, _)| t.iter().all(|x| x.0.is_finite()))
    })
}

/// Every option: the counted second step is the closed form, the third no more; the row bounds
/// all and meets each category.
fn check(task: SmcTask, n: usize, run: impl Fn(SmcOptions) -> (Counts, Counts)) {
    let worst = want(smc_worst(task, n));
    let mut met = [0usize; 8];
    for o in SmcOptions::all() {
        let (second, third) = run(o);
        let (second, third) = (tuple(second), tuple(third));
        assert_eq!(
            second,
            want(smc_numeric(task, n, o)),
            "{task:?}, N = {n}, {o:?}: [add, mul, div, fma, neg, sqrt, sin_cos, other]"
        );
        for i in 0..8 {
            assert!(
                third[i] <= second[i],
                "{task:?} {o:?}: {third:?} > {second:?}"
            );
            assert!(
                second[i] <= worst[i],
                "{task:?} {o:?}: {second:?} > {worst:?}"
            );
            met[i] = met[i].max(second[i]);
        }
    }
    assert_eq!(met, worst, "{task:?}, N = {n}");
}

#[test]
fn the_configuration_closed_form_is_the_counted_step() {
    check(SmcTask::Configuration, 1, configuration::<1>);
    check(SmcTask::Configuration, 2, configuration::<2>);
    check(SmcTask::Configuration, 3, configuration::<3>);
    check(SmcTask::Configuration, 5, configuration::<5>);
    check(SmcTask::Configuration, 6, configuration::<6>);
    check(SmcTask::Configuration, 7, configuration::<7>);
}

#[test]
fn the_operational_closed_form_is_the_counted_step() {
    macro_rules! shapes {
        ($($n:literal: $($m:literal)*;)*) => {
            $($(check(SmcTask::Operational { m: $m }, $n, operational::<$n, $m>);)*)*
        };
    }
    shapes! {
        1: 1;
        2: 1 2;
        3: 1 2 3;
        5: 3 5;
        6: 2 3 6;
        7: 3 6 7;
    }
}

/// The operational step on a pose stub (orientation block at rows `K..K + 3`) whose error
/// `x ⊖ x_d` drives `case`'s branches: the counts of the second step and its error block.
fn oriented<const N: usize, const M: usize, const K: usize>(
    o: SmcOptions,
    case: &Case,
) -> (Counts, [f64; 3]) {
    let mut task =
        OperationalTask::<N, M, Counted>::new(SVector::repeat(c(10.0)), law(o), observer(o))
            .unwrap();
    let posture = Posture::new(
        SetPoint::new(SVector::<f64, N>::zeros()),
        SVector::repeat(c(25.0)),
        SVector::repeat(c(10.0)),
    )
    .unwrap();
    // x = value (the block `a`), x_d = the reference (the block `b`): e = a ⊖ b.
    let map = PoseStub::<M, K> { rotation: case.a };
    let r = Reference {
        q: SVector::<Counted, M>::from_fn(|i, _| {
            c(if (K..K + 3).contains(&i) {
                case.b[i - K]
            } else {
                1.0
            })
        }),
        qd: SVector::repeat(c(0.1)),
        qdd: SVector::repeat(c(-0.4)),
    };
    let r0 = Reference::hold(SVector::<Counted, N>::repeat(c(0.3)));
    let mut block = [f64::NAN; 3];
    let (second, _) = three(|k| {
        let (q, qd) = state::<N>(k);
        match step::operational(
            &Stub::<N>,
            &map,
            &mut task,
            &posture,
            c(H),
            &q,
            &qd,
            &r,
            &r0,
        ) {
            Ok((t, e)) => {
                if k == 1 {
                    block = [e[K].0, e[K + 1].0, e[K + 2].0];
                }
                t.iter().all(|x| x.0.is_finite())
            }
            Err(_) => false,
        }
    });
    (second, block)
}

/// Every option with every `so3` branch: the count is the option's closed form plus the
/// branch's, the row (`smc_worst` + `orientation_worst`) bounds them all and each of its
/// categories is met.
fn check_oriented<const N: usize, const M: usize, const K: usize>() {
    let task = SmcTask::Operational { m: M };
    let mut bound = smc_worst(task, N);
    bound += orientation_worst();
    let bound = want(bound);
    let mut met = [0usize; 8];
    for o in SmcOptions::all() {
        for case in cases() {
            let (n, e) = oriented::<N, M, K>(o, &case);
            let at = format!(
                "N = {N}, M = {M}, K = {K}, {o:?}, {:?} ⊖ {:?}",
                case.a, case.b
            );
            assert_eq!(taken(e), case.log, "{at}: the log's branch (e = {e:?})");
            let mut closed = smc_numeric(task, N, o);
            closed += orientation_difference(case.exp_a, case.exp_b, case.log);
            let got = tuple(n);
            assert_eq!(got, want(closed), "{at}");
            for i in 0..8 {
                assert!(got[i] <= bound[i], "{at}: {got:?} > {bound:?}");
                met[i] = met[i].max(got[i]);
            }
        }
    }
    assert_eq!(met, bound, "N = {N}, M = {M}, K = {K}");
}

/// Shapes with `M ≤ N` (the task force needs a full-rank `J`).
#[test]
fn the_oriented_operational_step_is_its_option_plus_its_branch() {
    check_oriented::<3, 3, 0>();
    check_oriented::<4, 3, 0>();
    check_oriented::<6, 6, 3>();
    check_oriented::<7, 6, 3>();
    check_oriented::<7, 7, 4>();
}
