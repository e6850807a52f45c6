//! The Fung–Chang step's numeric part (`iqv_runtime::control::fung::step_at`, exported as
//! `control::step::fung`), run on an operation-counting scalar and a closed-chain stand-in whose
//! kernels cost nothing, equals the compiler's closed form (`iqv_compiler::emit::step_cost::
//! fung_numeric`) for several shapes (N, K, D), every actuation and every switching: the closed
//! form is saturation below −1, above +1 or inside the layer is one negation less, `sgn` one
//! call instead of the division and two negations.

use iqv_compiler::emit::step_cost::{fung_numeric, ChainShape, FungActuation};
use iqv_opcount::stub::{c, tuple, ChainStub};
use iqv_opcount::{count, Counted, Counts};
use iqv_runtime::control::fung::{Actuation, FungGains, Switching};
use iqv_runtime::control::step;
use iqv_runtime::nalgebra::SVector;
use iqv_runtime::trajectory::Reference;

const ACTUATIONS: [(FungActuation, Actuation); 3] = [
    (FungActuation::AllCoordinates, Actuation::AllCoordinates),
    (FungActuation::Independent, Actuation::Independent),
    (FungActuation::Declared, Actuation::Declared),
];

/// The counted operations of one step on the stand-in.
fn counted<const N: usize, const K: usize, const D: usize>(
    actuation: Actuation,
    switching: Switching,
) -> Counts {
    let gains = FungGains {
        slope: SVector::<Counted, D>::repeat(c(5.0)),
        alpha: c(1.0),
        k: c(1.0),
        lambda_d: SVector::<Counted, K>::repeat(c(-15.0)),
    };
    let q: SVector<Counted, N> = SVector::from_fn(|i, _| c(0.1 * i as f64));
    let qd = SVector::from_fn(|i, _| c(-0.2 + 0.05 * i as f64));
    let q_a = SVector::from_fn(|i, _| c(0.3 * i as f64));
    let r = Reference {
        q: SVector::<Counted, D>::repeat(c(-1.0)),
        qd: SVector::repeat(c(0.1)),
        qdd: SVector::repeat(c(-0.4)),
    };
    let stub = ChainStub::<N, K, D>;
    let (out, n) = count(|| step::fung(&stub, &gains, switching, actuation, &q, &qd, &q_a, &r));
    let out = out.unwrap_or_else(|e| panic!("{actuation:?}: {e}"));
    assert!(out.u.iter().all(|u| u.0.is_finite()), "{actuation:?}");
    n
}

fn check<const N: usize, const K: usize, const D: usize>() {
    for all_actuated in [true, false] {
        let shape = ChainShape {
            n: N,
            k: K,
            d: D,
            all_actuated,
        };
        assert_eq!(
            shape.actuation(),
            if all_actuated {
                FungActuation::AllCoordinates
            } else {
                FungActuation::Declared
            }
        );
    }
    for (name, actuation) in ACTUATIONS {
        let shape = ChainShape {
            n: N,
            k: K,
            d: D,
            all_actuated: true,
        };
        let w = fung_numeric(shape, name);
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
        let at = |switching| tuple(counted::<N, K, D>(actuation, switching));
        // A tiny layer of either sign: s1ᵀLᵀY1/ε is far below −1 for one, above +1 for the other.
        let (a, b) = (
            at(Switching::Saturation { width: 1e-9 }),
            at(Switching::Saturation { width: -1e-9 }),
        );
        let (worst, other) = if a[4] >= b[4] { (a, b) } else { (b, a) };
        let ctx = format!("{name:?}, (N, K, D) = ({N}, {K}, {D}): [add, mul, div, fma, neg, sqrt, sin_cos, other]");
        assert_eq!(worst, want, "{ctx}, below −1");
        let mut less = want;
        less[4] -= 1;
        assert_eq!(other, less, "{ctx}, above +1");
        assert_eq!(
            at(Switching::Saturation { width: 1e9 }),
            less,
            "{ctx}, inside"
        );
        // sgn: one call, no division, no negation of the saturation.
        let mut sign = want;
        sign[2] -= 1;
        sign[4] -= 2;
        sign[7] += 1;
        assert_eq!(at(Switching::Sign), sign, "{ctx}, sgn");
    }
}

/// One to four constraints, one to six independent coordinates: the `D×D` inverse of the
/// declared actuation in its cofactor forms (D ≤ 4) and by elimination (5, 6).
#[test]
fn the_closed_form_is_the_counted_fung_step() {
    check::<2, 1, 1>();
    check::<3, 1, 2>();
    check::<3, 2, 1>();
    check::<4, 2, 2>();
    check::<4, 3, 1>();
    check::<5, 2, 3>();
    check::<6, 3, 3>();
    check::<6, 2, 4>();
    check::<7, 2, 5>();
    check::<8, 4, 4>();
    check::<9, 3, 6>();
}
