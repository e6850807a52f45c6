//! The adaptive law's fixed-rate step (`iqv_runtime::control::step::adaptive`), run on an
//! operation-counting scalar and a regressor stand-in whose kernel costs nothing, equals the
//! compiler's closed form (`iqv_compiler::emit::step_cost::adaptive_numeric`) for several
//! (N, B) and every switching: worst with a pending rate and every `s_i/φ_i` below −1; the first
//! step (nothing pending) is `B` products and additions less, a step inside the layer or above
//! +1 one negation per joint less; the projection (active here) costs nothing.

use iqv_compiler::emit::step_cost::{adaptive_numeric, AdaptiveSwitching};
use iqv_opcount::stub::{c, tuple, RegressorStub};
use iqv_opcount::{count, Counted};
use iqv_runtime::control::adaptive::{AdaptiveGains, Bounds};
use iqv_runtime::control::joint::Switching;
use iqv_runtime::control::step::{self, AdaptiveStep};
use iqv_runtime::nalgebra::SVector;
use iqv_runtime::regressor::BaseRegressor;
use iqv_runtime::trajectory::Reference;

fn want(w: iqv_compiler::emit::stats::OpStats) -> [usize; 8] {
    [
        w.add,
        w.mul,
        w.div,
        w.fma,
        w.neg,
        w.sqrt,
        w.sin_cos + w.sin_cos_single,
        w.other_calls,
    ]
}

/// The counted first and second step with `switching` (layer `width` of either sign: `s` is
/// the same sign on every joint, so a tiny width puts every `s_i/φ_i` below −1 or above +1).
fn counted<const N: usize, const B: usize>(switching: Switching<N, Counted>) -> [[usize; 8]; 2] {
    let gains = AdaptiveGains {
        slope: SVector::<Counted, N>::repeat(c(8.0)),
        kd: SVector::repeat(c(20.0)),
        gamma: SVector::<Counted, B>::repeat(c(5.0)),
    };
    let stub = RegressorStub::<N, B>;
    let start = stub.base_parameters();
    let mut st = AdaptiveStep::new(gains, start, c(1e-3));
    st.switching = switching;
    // A tight box: the update leaves it, the projection holds every parameter.
    st.bounds = Some(Bounds::around(&start, &SVector::repeat(c(1e-9))));
    let q: SVector<Counted, N> = SVector::from_fn(|i, _| c(0.1 * i as f64));
    let qd = SVector::repeat(c(0.0));
    let r = Reference {
        q: q.map(|x| c(x.0 - 1.0)),
        qd: SVector::repeat(c(0.0)),
        qdd: SVector::repeat(c(0.0)),
    };
    let mut out = [[0; 8]; 2];
    for o in &mut out {
        let (tau, n) = count(|| step::adaptive(&stub, &mut st, &q, &qd, &r));
        assert!(tau.is_ok_and(|t| t.iter().all(|x| x.0.is_finite())));
        assert!(st.last.s.iter().all(|s| s.0 < 0.0), "{:?}", st.last.s);
        *o = tuple(n);
    }
    assert_eq!(st.last.projected, B, "the projection was active");
    out
}

fn check<const N: usize, const B: usize>() {
    let ctx = format!("(N, B) = ({N}, {B}): [add, mul, div, fma, neg, sqrt, sin_cos, other]");
    let sat = |w: f64| Switching::Saturation {
        gain: SVector::repeat(c(2.0)),
        width: SVector::repeat(c(w)),
    };
    let worst = want(adaptive_numeric(N, B, AdaptiveSwitching::Saturation));
    let [first, second] = counted::<N, B>(sat(1e-9));
    assert_eq!(second, worst, "{ctx}, below −1");
    let mut no_rate = worst;
    no_rate[0] -= B;
    no_rate[1] -= B;
    assert_eq!(first, no_rate, "{ctx}, first step");
    let mut less = worst;
    less[4] -= N;
    assert_eq!(counted::<N, B>(sat(-1e-9))[1], less, "{ctx}, above +1");
    assert_eq!(counted::<N, B>(sat(1e9))[1], less, "{ctx}, inside");
    let sign = Switching::Sign {
        gain: SVector::repeat(c(2.0)),
    };
    let w = want(adaptive_numeric(N, B, AdaptiveSwitching::Sign));
    assert_eq!(counted::<N, B>(sign)[1], w, "{ctx}, sgn");
    let w = want(adaptive_numeric(N, B, AdaptiveSwitching::None));
    assert_eq!(counted::<N, B>(Switching::None)[1], w, "{ctx}, none");
    for k in 0..8 {
        assert!(w[k] <= worst[k] && less[k] <= worst[k], "{ctx}");
    }
}

#[test]
fn the_closed_form_is_the_counted_adaptive_step() {
    check::<1, 1>();
    check::<2, 5>();
    check::<3, 9>();
    check::<6, 36>();
    check::<7, 43>();
}
