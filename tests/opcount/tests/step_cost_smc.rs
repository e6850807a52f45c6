//! The observer-based fixed-rate steps (`iqv_runtime::smc::step`), run on the counting scalar
//! and the stand-in kernels, equal the compiler's closed form
//! (`iqv_compiler::emit::step_cost::smc_numeric`) for every option (convergence law, observer
//! discretization, limits) on several shapes; the `iqv stats` row (`smc_worst`) bounds every
//! option and each of its categories is met by one; on a pose task, with every `so3` branch of
//! the orientation error (`x ⊖ x_d`) added. The constraint, force and hybrid steps likewise, on
//! several `P`, `R` and splits `MX + MF = M`, with the count growing in `P` and `R` (so the rows'
//! `P = M`, `R = M` bound every shape) and the hybrid row the maximum over the splits.

use iqv_compiler::emit::stats::OpStats;
use iqv_compiler::emit::step_cost::{
    orientation_difference, orientation_worst, smc_hybrid_worst, smc_numeric, smc_worst,
    SmcConvergence, SmcDiscretization, SmcOptions, SmcTask,
};
use iqv_opcount::stub::{c, tuple, PoseStub, Stub, TaskStub};
use iqv_opcount::{count, Counted, Counts};
use iqv_runtime::kinematics::TaskMap;
use iqv_runtime::nalgebra::{SMatrix, SVector};
use iqv_runtime::smc::{
    step, AffineTaskConstraint, ConfigurationTask, ConstraintTask, Convergence, Discretization,
    ForceTask, HybridTask, Limits, Observer, OperationalTask, Posture, SlidingLaw,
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

fn posture<const N: usize>() -> Posture<N, SetPoint<N>, Counted> {
    Posture::new(
        SetPoint::new(SVector::<f64, N>::zeros()),
        SVector::repeat(c(25.0)),
        SVector::repeat(c(10.0)),
    )
    .unwrap()
}

/// `P` rows of the identity (`S` selects the first `P` task coordinates).
fn selection<const P: usize, const M: usize>() -> SMatrix<Counted, P, M> {
    SMatrix::from_fn(|i, j| c(if i == j { 1.0 } else { 0.0 }))
}

/// The constraint step holding `S (x ⊖ x₀)` on `map`: the counts of the second and third
/// steps and `φ`'s rows `k0..k0 + 3` (an orientation block when `P = M`) of the second.
fn constraint_on<const N: usize, const M: usize, const P: usize, F>(
    o: SmcOptions,
    map: F,
    origin: SVector<Counted, M>,
    k0: usize,
) -> (Counts, Counts, [f64; 3])
where
    F: TaskMap<N, M, Counted> + Copy,
{
    let mut task =
        ConstraintTask::<N, P, Counted>::new(SVector::repeat(c(10.0)), law(o), observer(o))
            .unwrap();
    let cst = AffineTaskConstraint {
        map,
        selection: selection::<P, M>(),
        origin,
    };
    let posture = posture::<N>();
    let r0 = Reference::hold(SVector::<Counted, N>::repeat(c(0.3)));
    let mut block = [f64::NAN; 3];
    let (second, third) = three(|k| {
        let (q, qd) = state::<N>(k);
        match step::constraint(&Stub::<N>, &cst, &mut task, &posture, c(H), &q, &qd, &r0) {
            Ok((t, phi)) => {
                if k == 1 && k0 + 3 <= P {
                    block = [phi[k0].0, phi[k0 + 1].0, phi[k0 + 2].0];
                }
                t.iter().all(|x| x.0.is_finite())
            }
            Err(_) => false,
        }
    });
    (second, third, block)
}

fn constraint<const N: usize, const M: usize, const P: usize>(o: SmcOptions) -> (Counts, Counts) {
    let (second, third, _) =
        constraint_on::<N, M, P, _>(o, TaskStub::<M>, SVector::repeat(c(1.0)), 0);
    (second, third)
}

fn force<const N: usize, const M: usize, const R: usize>(o: SmcOptions) -> (Counts, Counts) {
    let mut task =
        ForceTask::<N, M, R, Counted>::new(SVector::repeat(c(50.0)), law(o), observer(o)).unwrap();
    // Full-rank contact directions, not aligned with the task axes.
    let phi_x = SMatrix::<Counted, R, M>::from_fn(|i, j| {
        c(if i == j {
            1.0
        } else {
            0.05 * (i + 2 * j) as f64
        })
    });
    let lambda_ref = SVector::<Counted, R>::repeat(c(5.0));
    let f0 = SVector::<Counted, M>::from_fn(|i, _| c(0.5 - 0.1 * i as f64));
    three(|k| {
        let (q, _) = state::<N>(k);
        let lambda = SVector::<Counted, R>::from_fn(|i, _| c(3.0 + 0.1 * (i + k) as f64));
        step::force(
            &Stub::<N>,
            &TaskStub::<M>,
            &mut task,
            c(H),
            &q,
            &phi_x,
            &lambda,
            &lambda_ref,
            &f0,
        )
        .is_ok_and(|t| t.iter().all(|x| x.0.is_finite()))
    })
}

/// The hybrid step on `map` with the force rows `0..MF`, options `ox` (motion) and `of`
/// (force); the reference `r`.
fn hybrid_on<const N: usize, const M: usize, const MX: usize, const MF: usize, F>(
    ox: SmcOptions,
    of: SmcOptions,
    map: &F,
    r: &Reference<M, Counted>,
) -> (Counts, Counts)
where
    F: TaskMap<N, M, Counted>,
{
    let mut task = HybridTask::<N, M, MX, MF, Counted>::new(
        core::array::from_fn(|i| i),
        SVector::repeat(c(10.0)),
        SVector::repeat(c(0.01)),
        (law(ox), observer(ox)),
        (law(of), observer(of)),
    )
    .unwrap();
    three(|k| {
        let (q, qd) = state::<N>(k);
        let lambda_f = SVector::<Counted, MF>::from_fn(|i, _| c(20.0 + (i + k) as f64));
        step::hybrid(&Stub::<N>, map, &mut task, c(H), &q, &qd, r, &lambda_f)
            .is_ok_and(|t| t.iter().all(|x| x.0.is_finite()))
    })
}

fn task_reference<const M: usize>() -> Reference<M, Counted> {
    Reference {
        q: SVector::repeat(c(1.0)),
        qd: SVector::repeat(c(0.1)),
        qdd: SVector::repeat(c(-0.4)),
    }
}

fn hybrid<const N: usize, const M: usize, const MX: usize, const MF: usize>(
    o: SmcOptions,
) -> (Counts, Counts) {
    hybrid_on::<N, M, MX, MF, _>(o, o, &TaskStub::<M>, &task_reference())
}

fn le(a: OpStats, b: OpStats) -> bool {
    want(a).iter().zip(want(b)).all(|(x, y)| *x <= y)
}

#[test]
fn the_constraint_closed_form_is_the_counted_step_and_grows_with_p() {
    macro_rules! shapes {
        ($($n:literal, $m:literal: $($p:literal)*;)*) => {$(
            $(check(SmcTask::Constraint { m: $m, p: $p }, $n, constraint::<$n, $m, $p>);)*
            let ps = [$($p),*];
            for w in ps.windows(2) {
                let (a, b) = (SmcTask::Constraint { m: $m, p: w[0] }, SmcTask::Constraint { m: $m, p: w[1] });
                assert!(le(smc_worst(a, $n), smc_worst(b, $n)), "{a:?} > {b:?}, N = {}", $n);
            }
        )*};
    }
    shapes! {
        1, 1: 1;
        2, 2: 1 2;
        3, 3: 1 2 3;
        6, 6: 1 2 3 4 5 6;
        7, 6: 1 3 6;
    }
}

#[test]
fn the_force_closed_form_is_the_counted_step_and_grows_with_r() {
    macro_rules! shapes {
        ($($n:literal, $m:literal: $($r:literal)*;)*) => {$(
            $(check(SmcTask::Force { m: $m, r: $r }, $n, force::<$n, $m, $r>);)*
            let rs = [$($r),*];
            for w in rs.windows(2) {
                let (a, b) = (SmcTask::Force { m: $m, r: w[0] }, SmcTask::Force { m: $m, r: w[1] });
                assert!(le(smc_worst(a, $n), smc_worst(b, $n)), "{a:?} > {b:?}, N = {}", $n);
            }
        )*};
    }
    shapes! {
        1, 1: 1;
        2, 2: 1 2;
        3, 2: 1 2;
        3, 3: 1 2 3;
        6, 6: 1 2 3 4 5 6;
        7, 6: 1 3 6;
    }
}

#[test]
fn the_hybrid_closed_form_is_the_counted_step_and_the_row_is_the_worst_split() {
    macro_rules! shapes {
        ($($n:literal, $m:literal: $($mx:literal $mf:literal),*;)*) => {$(
            let mut met = OpStats::default();
            $(
                let task = SmcTask::Hybrid { m: $m, mx: $mx, mf: $mf };
                check(task, $n, hybrid::<$n, $m, $mx, $mf>);
                let w = smc_worst(task, $n);
                for (x, y) in [(&mut met.add, w.add), (&mut met.mul, w.mul), (&mut met.div, w.div),
                    (&mut met.neg, w.neg), (&mut met.sqrt, w.sqrt), (&mut met.other_calls, w.other_calls)] {
                    *x = (*x).max(y);
                }
            )*
            assert_eq!(Some(met), smc_hybrid_worst($n, $m), "N = {}, M = {}", $n, $m);
        )*};
    }
    // Every split of each shape.
    shapes! {
        2, 2: 1 1;
        3, 3: 1 2, 2 1;
        4, 3: 1 2, 2 1;
        6, 6: 1 5, 2 4, 3 3, 4 2, 5 1;
        7, 6: 1 5, 3 3, 5 1, 2 4, 4 2;
    }
    assert_eq!(smc_hybrid_worst(3, 1), None);
}

/// Different options in the two blocks cost no more than the row (each category's worst
/// option is the same whatever the block's size).
#[test]
fn mixed_hybrid_options_are_bounded_by_the_row() {
    fn mixed<const N: usize, const M: usize, const MX: usize, const MF: usize>() {
        let bound = want(smc_hybrid_worst(N, M).unwrap());
        for ox in SmcOptions::all().into_iter().filter(|o| !o.limits) {
            for of in SmcOptions::all().into_iter().filter(|o| o.limits) {
                let (second, _) =
                    hybrid_on::<N, M, MX, MF, _>(ox, of, &TaskStub::<M>, &task_reference());
                let got = tuple(second);
                for i in 0..8 {
                    assert!(got[i] <= bound[i], "{ox:?} / {of:?}: {got:?} > {bound:?}");
                }
            }
        }
    }
    mixed::<2, 2, 1, 1>();
    mixed::<3, 3, 1, 2>();
    mixed::<6, 6, 2, 4>();
}

/// Every option with every `so3` branch, as [`check_oriented`]: `run` gives the counts and the
/// error block; the bound is `task`'s `smc_worst` plus `orientation_worst`, met per category.
fn check_oriented_task(
    task: SmcTask,
    n: usize,
    run: impl Fn(SmcOptions, &Case) -> (Counts, [f64; 3]),
) {
    let mut bound = smc_worst(task, n);
    bound += orientation_worst();
    let bound = want(bound);
    let mut met = [0usize; 8];
    for o in SmcOptions::all() {
        for case in cases() {
            let (counts, e) = run(o, &case);
            let at = format!("{task:?}, N = {n}, {o:?}, {:?} ⊖ {:?}", case.a, case.b);
            assert_eq!(taken(e), case.log, "{at}: the log's branch (e = {e:?})");
            let mut closed = smc_numeric(task, n, o);
            closed += orientation_difference(case.exp_a, case.exp_b, case.log);
            let got = tuple(counts);
            assert_eq!(got, want(closed), "{at}");
            for i in 0..8 {
                assert!(got[i] <= bound[i], "{at}: {got:?} > {bound:?}");
                met[i] = met[i].max(got[i]);
            }
        }
    }
    assert_eq!(met, bound, "{task:?}, N = {n}");
}

/// A reference (or origin) whose rows `K..K + 3` are `case.b`, the others 1.
fn pose_point<const M: usize, const K: usize>(case: &Case) -> SVector<Counted, M> {
    SVector::from_fn(|i, _| {
        c(if (K..K + 3).contains(&i) {
            case.b[i - K]
        } else {
            1.0
        })
    })
}

#[test]
fn the_oriented_constraint_and_hybrid_steps_are_their_option_plus_their_branch() {
    fn constraint_pose<const N: usize, const M: usize, const K: usize>() {
        check_oriented_task(SmcTask::Constraint { m: M, p: M }, N, |o, case| {
            let map = PoseStub::<M, K> { rotation: case.a };
            let (second, _, e) = constraint_on::<N, M, M, _>(o, map, pose_point::<M, K>(case), K);
            (second, e)
        });
    }
    fn hybrid_pose<
        const N: usize,
        const M: usize,
        const K: usize,
        const MX: usize,
        const MF: usize,
    >() {
        check_oriented_task(
            SmcTask::Hybrid {
                m: M,
                mx: MX,
                mf: MF,
            },
            N,
            |o, case| {
                let map = PoseStub::<M, K> { rotation: case.a };
                let r = Reference {
                    q: pose_point::<M, K>(case),
                    qd: SVector::repeat(c(0.1)),
                    qdd: SVector::repeat(c(-0.4)),
                };
                // The step's error block, computed apart (uncounted: the step does not return it).
                let (q, _) = state::<N>(1);
                let e = TaskMap::<N, M, Counted>::difference(&map, &map.value(&q), &r.q);
                let (second, _) = hybrid_on::<N, M, MX, MF, _>(o, o, &map, &r);
                (second, [e[K].0, e[K + 1].0, e[K + 2].0])
            },
        );
    }
    constraint_pose::<3, 3, 0>();
    constraint_pose::<6, 6, 3>();
    constraint_pose::<7, 6, 3>();
    hybrid_pose::<3, 3, 0, 1, 2>();
    hybrid_pose::<6, 6, 3, 3, 3>();
    hybrid_pose::<7, 6, 3, 5, 1>();
}
