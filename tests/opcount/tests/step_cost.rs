//! The fixed-rate step's numeric part (`iqv_runtime::control::step`), run on an
//! operation-counting scalar and a stub model whose kernels cost nothing, equals the compiler's
//! closed form (`iqv_compiler::emit::step_cost`) for N = 1..7 and every law, in the worst case
//! (friction compensation on, saturation switching, every |s/φ| inside the layer or not).

use iqv_compiler::emit::step_cost::{numeric, task_numeric, StepLaw};
use iqv_opcount::stub::{c, tuple, NoReference, Stub, TaskStub};
use iqv_opcount::{count, Counted, Counts};
use iqv_runtime::control::joint::{Gains, GvcWeighting, Law, Ordering, Switching};
use iqv_runtime::control::step::{self, JointStep};
use iqv_runtime::nalgebra::SVector;
use iqv_runtime::trajectory::Reference;

const LAWS: [(StepLaw, Law, Ordering); 5] = [
    (StepLaw::Classical, Law::Classical, Ordering::FromBase),
    (
        StepLaw::GvcR1,
        Law::Gvc(GvcWeighting::R1),
        Ordering::FromBase,
    ),
    (
        StepLaw::GvcR2,
        Law::Gvc(GvcWeighting::R2),
        Ordering::FromBase,
    ),
    (StepLaw::Nqv, Law::Nqv, Ordering::FromTip),
    (StepLaw::Ngvc, Law::Ngvc, Ordering::FromBase),
];

/// The counted operations of one step of `law` on the stub, with saturation switching of width
/// `width` and every `s_i` negative (small width: every `s_i/φ_i` saturates at −1, the worst
/// case; large: none does).
fn counted<const N: usize>(law: Law, ordering: Ordering, width: f64) -> Counts {
    let gains = Gains {
        kd: SVector::repeat(c(20.0)),
        slope: SVector::repeat(c(10.0)),
        kp: SVector::repeat(c(50.0)),
    };
    let mut st = JointStep::new(law, gains);
    st.ordering = ordering;
    st.switching = Switching::Saturation {
        gain: SVector::repeat(c(2.0)),
        width: SVector::repeat(c(width)),
    };
    let q: SVector<Counted, N> = SVector::from_fn(|i, _| c(0.1 * i as f64));
    let qd = SVector::from_fn(|i, _| c(-0.2 + 0.05 * i as f64));
    // e = −1 on every joint: s = ė + Λe < 0.
    let r = Reference {
        q: q.map(|x| c(x.0 - 1.0)),
        qd: SVector::repeat(c(0.1)),
        qdd: SVector::repeat(c(-0.4)),
    };
    let (tau, n) = count(|| step::step(&Stub::<N>, &mut st, &q, &qd, &r));
    assert!(
        tau.is_ok_and(|t| t.iter().all(|x| x.0.is_finite())),
        "{law:?}"
    );
    assert!(
        st.last.s.iter().all(|s| s.0 < 0.0),
        "{law:?}: s = {:?}",
        st.last.s
    );
    n
}

fn check<const N: usize>() {
    for (name, law, ordering) in LAWS {
        let w = numeric(name, N);
        let want = [
            w.add,
            w.mul,
            w.div,
            w.fma,
            w.neg,
            w.sqrt,
            w.sin_cos + w.sin_cos_single,
            w.other_calls,
        ];
        let worst = tuple(counted::<N>(law, ordering, 1e-9));
        assert_eq!(
            worst, want,
            "{name:?}, N = {N}: [add, mul, div, fma, neg, sqrt, sin_cos, other]"
        );
        // Inside the boundary layer: one negation less per joint, nothing else changes.
        let mut inside = want;
        inside[4] -= N;
        assert_eq!(
            tuple(counted::<N>(law, ordering, 1e9)),
            inside,
            "{name:?}, N = {N}, inside the layer"
        );
    }
}

#[test]
fn the_closed_form_is_the_counted_step() {
    check::<1>();
    check::<2>();
    check::<3>();
    check::<4>();
    check::<5>();
    check::<6>();
    check::<7>();
}

/// The counted operations of one operational step (`TaskController::step_at`) of `law`.
fn counted_task<const N: usize, const M: usize>(law: Law) -> Counts {
    use iqv_runtime::control::operational::{TaskController, TaskGains};
    let gains = TaskGains {
        kd: SVector::<Counted, N>::repeat(c(20.0)),
        slope: SVector::<Counted, M>::repeat(c(10.0)),
        kp: SVector::<Counted, M>::repeat(c(50.0)),
        damping: c(1e-3),
    };
    let stub = Stub::<N>;
    let mut ctl = TaskController::new(&stub, TaskStub::<M>, NoReference, law, gains);
    let q: SVector<Counted, N> = SVector::from_fn(|i, _| c(0.1 * i as f64));
    let qd = SVector::from_fn(|i, _| c(-0.2 + 0.05 * i as f64));
    let r = Reference {
        q: SVector::<Counted, M>::repeat(c(1.0)),
        qd: SVector::repeat(c(0.1)),
        qdd: SVector::repeat(c(-0.4)),
    };
    let (tau, n) = count(|| ctl.step_at(&q, &qd, &r));
    assert!(
        tau.is_ok_and(|t| t.iter().all(|x| x.0.is_finite())),
        "{law:?}"
    );
    n
}

fn check_task<const N: usize, const M: usize>() {
    for (name, law, _) in LAWS {
        let w = task_numeric(name, N, M);
        let want = [w.add, w.mul, w.div, w.fma, w.neg, w.sqrt, 0, 0];
        assert_eq!(
            tuple(counted_task::<N, M>(law)),
            want,
            "{name:?}, N = {N}, M = {M}: [add, mul, div, fma, neg, sqrt, sin_cos, other]"
        );
    }
}

/// Both pseudo-inverses (left for M ≥ N, right below) on every shape up to 7 × 8.
#[test]
fn the_task_closed_form_is_the_counted_operational_step() {
    macro_rules! shapes {
        ($($n:literal: $($m:literal)*;)*) => { $($(check_task::<$n, $m>();)*)* };
    }
    shapes! {
        1: 1 2 3 6;
        2: 1 2 3 4 6;
        3: 1 2 3 4 5 6;
        4: 1 2 3 4 5 6;
        5: 1 2 3 5 6;
        6: 1 2 3 6 7;
        7: 1 3 6 7 8;
    }
}
