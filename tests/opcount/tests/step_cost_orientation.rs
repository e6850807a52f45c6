//! The operational step (`TaskController::step_at`) on a task with an orientation block, run on
//! the operation-counting scalar at states that drive each branch of its `so3` difference
//! (`exp` of the desired and of the current orientation by series or Rodrigues, `log` by
//! series, skew part, or near π with and without the sign flip): each count is the compiler's
//! closed form of that branch (`iqv_compiler::emit::step_cost::orientation_difference` on top of
//! `task_numeric`), none exceeds the reported worst case (`task_numeric_oriented`, each
//! category's maximum over the branches) and each category's maximum is reached, for
//! N = 1..7, M = 3, 4, 6, 7 (both pseudo-inverses) and the block at different rows.

use iqv_compiler::emit::stats::OpStats;
use iqv_compiler::emit::step_cost::{
    cortex_m4f_cycles, orientation_branches, orientation_difference, task_numeric,
    task_numeric_oriented, StepLaw,
};
use iqv_opcount::stub::{c, tuple, NoReference, PoseStub, Stub};
use iqv_opcount::{count, Counted, Counts};
use iqv_runtime::control::joint::{GvcWeighting, Law};
use iqv_runtime::control::operational::{TaskController, TaskGains};
use iqv_runtime::nalgebra::SVector;
use iqv_runtime::trajectory::Reference;

mod common;
use common::{cases, taken, Case};

const LAWS: [(StepLaw, Law); 5] = [
    (StepLaw::Classical, Law::Classical),
    (StepLaw::GvcR1, Law::Gvc(GvcWeighting::R1)),
    (StepLaw::GvcR2, Law::Gvc(GvcWeighting::R2)),
    (StepLaw::Nqv, Law::Nqv),
    (StepLaw::Ngvc, Law::Ngvc),
];

/// One counted step of `law` on the pose stub with the orientation block at rows `K..K + 3`
/// and `x ⊖ x_d` of `case`; returns the counts and the error block.
fn counted<const N: usize, const M: usize, const K: usize>(
    law: Law,
    case: &Case,
) -> (Counts, [f64; 3]) {
    let gains = TaskGains {
        kd: SVector::<Counted, N>::repeat(c(20.0)),
        slope: SVector::<Counted, M>::repeat(c(10.0)),
        kp: SVector::<Counted, M>::repeat(c(50.0)),
        damping: c(1e-3),
    };
    let stub = Stub::<N>;
    let map = PoseStub::<M, K> { rotation: case.b };
    let mut ctl = TaskController::new(&stub, map, NoReference, law, gains);
    let q: SVector<Counted, N> = SVector::from_fn(|i, _| c(0.1 * i as f64));
    let qd = SVector::from_fn(|i, _| c(-0.2 + 0.05 * i as f64));
    let xd = SVector::<Counted, M>::from_fn(|i, _| {
        c(if (K..K + 3).contains(&i) {
            case.a[i - K]
        } else {
            1.0
        })
    });
    let r = Reference {
        q: xd,
        qd: SVector::repeat(c(0.1)),
        qdd: SVector::repeat(c(-0.4)),
    };
    let (tau, n) = count(|| ctl.step_at(&q, &qd, &r));
    assert!(
        tau.is_ok_and(|t| t.iter().all(|x| x.0.is_finite())),
        "{law:?}"
    );
    let e = ctl.last().e;
    (n, [e[K].0, e[K + 1].0, e[K + 2].0])
}

fn want(s: OpStats) -> [usize; 8] {
    [
        s.add,
        s.mul,
        s.div,
        s.fma,
        s.neg,
        s.sqrt,
        s.sin_cos + s.sin_cos_single,
        s.other_calls,
    ]
}

fn check<const N: usize, const M: usize, const K: usize>() {
    for (name, law) in LAWS {
        let worst = task_numeric_oriented(name, N, M);
        let (lo, hi) = cortex_m4f_cycles(&worst);
        let mut max = [0usize; 8];
        for case in cases() {
            let (n, e) = counted::<N, M, K>(law, &case);
            let at = format!(
                "{name:?}, N = {N}, M = {M}, K = {K}, {:?} ⊖ {:?}",
                case.a, case.b
            );
            assert_eq!(taken(e), case.log, "{at}: the log's branch (e = {e:?})");
            let mut branch = task_numeric(name, N, M);
            branch += orientation_difference(case.exp_a, case.exp_b, case.log);
            let got = tuple(n);
            assert_eq!(
                got,
                want(branch),
                "{at}: [add, mul, div, fma, neg, sqrt, sin_cos, other]"
            );
            // Within the worst case, in every category and in the estimated cycles.
            let bound = want(worst);
            assert!(
                got.iter().zip(bound).all(|(g, w)| *g <= w),
                "{at}: {got:?} vs {bound:?}"
            );
            let (l, h) = cortex_m4f_cycles(&branch);
            assert!(l <= lo && h <= hi, "{at}: cycles");
            for (m, g) in max.iter_mut().zip(got) {
                *m = (*m).max(g);
            }
        }
        // ... and tight: each category's bound is what some branch does.
        assert_eq!(
            max,
            want(worst),
            "{name:?}, N = {N}, M = {M}: the worst case is not reached"
        );
    }
}

/// The states drive every branch combination of the compiler's list, and only those.
#[test]
fn the_cases_cover_every_branch() {
    let cases = cases();
    let branches = orientation_branches();
    for c in &cases {
        assert!(branches.contains(&(c.exp_a, c.exp_b, c.log)), "{c:?}");
    }
    for b in branches {
        let hit = cases.iter().any(|c| (c.exp_a, c.exp_b, c.log) == b);
        assert!(hit, "{b:?} is not driven");
    }
}

/// Both pseudo-inverses (left for M ≥ N, right below); a pose (position then rotation vector,
/// K = 3), a bare rotation vector (M = 3) and blocks elsewhere.
#[test]
fn each_branch_is_its_closed_form_and_the_worst_is_reported() {
    macro_rules! shapes {
        ($($n:literal: $(($m:literal, $k:literal))*;)*) => { $($(check::<$n, $m, $k>();)*)* };
    }
    shapes! {
        1: (3, 0) (6, 3);
        2: (3, 0) (4, 1) (6, 3);
        3: (3, 0) (6, 3) (6, 0);
        4: (3, 0) (6, 3);
        5: (3, 0) (6, 3) (7, 4);
        6: (3, 0) (6, 3) (7, 2);
        7: (3, 0) (6, 3) (7, 4);
    }
}
