//! Folding faults of the smart constructors (issue 11, item 5): a fold that is not a finite
//! `f64` is recorded, never silently replaced by another value.

use super::*;

fn fault(g: &mut Graph) -> String {
    g.take_fold_fault().expect("a fold fault").what
}

#[test]
fn an_overflowing_product_of_constants_is_a_fault() {
    let mut g = Graph::new();
    let x = g.sym(Sym::Q(0));
    let big = g.num(1e200);
    let p = g.prod(&[big, x, big]);
    assert!(fault(&mut g).contains("1e200"));
    // Below the limit the coefficient is the IEEE product, not dropped.
    let k = g.num(1e150);
    let p2 = g.prod(&[k, x, k]);
    assert!(g.fold_fault().is_none());
    assert_eq!(
        g.node(p2),
        &Node::Mul(Num::new(1e150 * 1e150), vec![(x, 1)].into())
    );
    let _ = p;
}

#[test]
fn an_infinite_constant_in_a_sum_is_a_fault_not_a_cancellation() {
    let mut g = Graph::new();
    let x = g.sym(Sym::Q(0));
    let big = g.num(1.7e308);
    g.sum(&[big, x, big]);
    assert!(fault(&mut g).contains("sum of the constants"));
    // A coefficient that overflows too.
    let s = g.sum_terms(0.0, [(x, 1.7e308), (x, 1.7e308)]);
    assert!(fault(&mut g).contains("coefficient"));
    let _ = s;
    // Genuine cancellation is still folded.
    let a = g.num(0.1);
    let b = g.num(0.2);
    let c = g.num(-0.3);
    let z = g.sum(&[a, b, c]);
    assert!(g.is_zero(z) && g.fold_fault().is_none());
}

#[test]
fn non_finite_functions_of_constants_and_division_by_zero_are_faults() {
    let mut g = Graph::new();
    let zero = g.zero();
    let two = g.num(2.0);
    let big = g.num(1e3);
    g.call(Func::Ln, zero);
    assert_eq!(fault(&mut g), "ln(0.0) is -inf");
    g.call(Func::Asin, two);
    assert_eq!(fault(&mut g), "asin(2.0) is NaN");
    g.call(Func::Exp, big);
    assert_eq!(fault(&mut g), "exp(1000.0) is inf");
    g.call(Func::Recip, zero);
    assert!(g.take_fold_fault().is_some());
    let e = g.num(1e3 + 0.5);
    g.pow(big, e);
    assert!(fault(&mut g).contains("is inf"));
    let x = g.sym(Sym::Q(0));
    g.div(x, zero);
    assert_eq!(fault(&mut g), "a division by the constant 0");
    // Finite folds are not faults, and the first fault is kept.
    let one = g.one();
    g.call(Func::Ln, one);
    g.div(x, two);
    assert!(g.fold_fault().is_none());
    g.call(Func::Ln, zero);
    g.call(Func::Asin, two);
    assert_eq!(fault(&mut g), "ln(0.0) is -inf");
}

#[test]
fn folded_quotients_are_ieee_quotients() {
    // `c · k⁻¹` differs from `c / k` for some pairs; the fold must give the quotient.
    let mut g = Graph::new();
    let mut seen_difference = false;
    for (a, b) in [
        (1.0, 3.0),
        (2.0, 3.0),
        (5.0, 7.0),
        (0.1, 0.7),
        (1e-3, 49.0),
        (7.0, 49.0),
    ] {
        let (na, nb) = (g.num(a), g.num(b));
        let q = g.div(na, nb);
        assert_eq!(g.as_const(q), Some(a / b), "{a} / {b}");
        seen_difference |= a * (1.0 / b) != a / b;
    }
    assert!(
        seen_difference,
        "the cases must include one where c·k⁻¹ ≠ c/k"
    );
}

#[test]
fn trig_of_nan_and_infinity_is_nan() {
    for f in [Func::Sin, Func::Cos] {
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(f.apply(x).is_nan(), "{}({x})", f.name());
        }
    }
    assert_eq!(Func::Sin.apply(std::f64::consts::PI), 0.0);
}
