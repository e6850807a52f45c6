//! Tests of the emitter passes: each pass on a small handcrafted DAG (the statement list still
//! evaluates to the DAG's values, and the operation counts drop as expected), snapshots of
//! their effect, and every pass on every function of bundled models.

use super::body::{self, Passes};
use super::ir::{Ir, Style};
use super::split;
use super::stats::OpStats;
use crate::expr::{Graph, Id, Sym};
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

/// Symbol values of a pseudo-random point `seed` (deterministic, away from zero).
fn env(seed: u64) -> impl Fn(Sym) -> f64 {
    move |s| {
        let i = match s {
            Sym::Param(i) => i,
            Sym::Q(i) => 100 + i,
            Sym::Qd(i) => 200 + i,
            Sym::Qdd(i) => 300 + i,
            Sym::Input(i) => 400 + i,
            Sym::Prepared(i) => 500 + i,
        };
        let mut x = (seed * 7919 + u64::from(i) * 104_729 + 1) ^ 0x9E37_79B9_7F4A_7C15;
        x ^= x >> 33;
        x = x.wrapping_mul(0xff51_afd7_ed55_8ccd);
        x ^= x >> 33;
        0.5 + (x % 10_000) as f64 / 10_000.0 * if i % 2 == 0 { 1.0 } else { -1.0 }
    }
}

/// The IR agrees with the DAG at a few points, to `1e-12` of the largest magnitude involved.
fn assert_agrees(g: &Graph, roots: &[Id], ir: &Ir) {
    for seed in 0..4 {
        let e = env(seed);
        let want = g.eval(roots, &e);
        let got = ir.eval(&e);
        for (i, (w, v)) in want.iter().zip(&got).enumerate() {
            let scale = w.abs().max(1.0);
            assert!(
                (w - v).abs() <= 1e-12 * scale,
                "output {i} at point {seed}: DAG {w}, IR {v}"
            );
        }
    }
}

fn param(i: usize) -> TokenStream {
    let f = format_ident!("k{}", i);
    quote!(p.#f)
}

fn no_input(_: u32) -> (TokenStream, &'static str) {
    unreachable!("no kernel inputs in these tests")
}

fn stats(ir: &Ir, fma: bool) -> OpStats {
    body::print(ir, &param, &no_input, Style { fma }, super::Scalar::F64).stats
}

/// `roots` with `passes`, checked against the DAG; returns the printed function and its counts.
fn run(g: &Graph, roots: &[Id], passes: Passes) -> (String, OpStats) {
    let mut ir = body::optimize(g, roots, passes);
    assert_agrees(g, roots, &ir);
    split::run(&mut ir);
    assert_agrees(g, roots, &ir);
    let b = body::print(
        &ir,
        &param,
        &no_input,
        Style { fma: passes.fma },
        super::Scalar::F64,
    );
    let (stmts, outs) = (&b.stmts, &b.outputs);
    let n = proc_macro2::Literal::usize_unsuffixed(outs.len());
    let f = quote!(fn f() -> [f64; #n] { #(#stmts)* [#(#outs),*] });
    let file = syn::parse2(f).expect("the printed body parses");
    (prettyplease::unparse(&file), b.stats)
}

fn only(f: impl Fn(&mut Passes)) -> Passes {
    let mut p = Passes::NONE;
    f(&mut p);
    p
}

fn syms(g: &mut Graph, n: u32) -> Vec<Id> {
    (0..n).map(|i| g.sym(Sym::Q(i))).collect()
}

#[test]
fn sum_reuse_takes_contained_and_scaled_sums() {
    let mut g = Graph::new();
    let x = syms(&mut g, 6);
    // s₁ = 2a + 3b + c; s₂ = s₁ + d (flattened); s₃ = 4a + 6b + 2c + e (2·s₁ + e);
    // s₄ = s₂ + x₅ + 1.5.
    let s1 = g.sum_terms(0.0, [(x[0], 2.0), (x[1], 3.0), (x[2], 1.0)]);
    let s2 = g.add(s1, x[3]);
    let s3 = g.sum_terms(0.0, [(x[0], 4.0), (x[1], 6.0), (x[2], 2.0), (x[4], 1.0)]);
    let s4 = g.sum_terms(1.5, [(s2, 1.0), (x[5], 1.0)]);
    let roots = [s1, s2, s3, s4];
    let (_, before) = run(&g, &roots, Passes::NONE);
    let (text, after) = run(&g, &roots, only(|p| p.sum_reuse = true));
    // s₂: 3 adds + 2 muls → 1 add; s₃: 3 adds + 3 muls → 1 add + 1 mul;
    // s₄ (2a + 3b + c + d + x₅ + 1.5): 5 adds + 2 muls → 2 adds (reusing s₂).
    assert_eq!((before.add, before.mul), (2 + 3 + 3 + 5, 2 + 2 + 3 + 2));
    assert_eq!((after.add, after.mul), (2 + 1 + 1 + 2, 2 + 1));
    insta::assert_snapshot!(text);
}

#[test]
fn sum_reuse_needs_every_term_with_one_scale() {
    let mut g = Graph::new();
    let x = syms(&mut g, 4);
    let s1 = g.sum_terms(0.0, [(x[0], 1.0), (x[1], 1.0), (x[2], 1.0)]);
    // Not all terms, and not one common scale: nothing to reuse.
    let s2 = g.sum_terms(0.0, [(x[0], 1.0), (x[1], 1.0), (x[3], 1.0)]);
    let s3 = g.sum_terms(0.0, [(x[0], 2.0), (x[1], 2.0), (x[2], 3.0)]);
    let roots = [s1, s2, s3];
    let (_, before) = run(&g, &roots, Passes::NONE);
    let (_, after) = run(&g, &roots, only(|p| p.sum_reuse = true));
    assert_eq!(before, after);
}

#[test]
fn term_reuse_reads_emitted_products_in_sums() {
    let mut g = Graph::new();
    let x = syms(&mut g, 4);
    // t = 4e-5·x₀ is an output (an emitted product); s = x₃ + 4e-5·x₀ multiplies it again
    // unless its term reads t.
    let k = g.num(4e-5);
    let t = g.mul(k, x[0]);
    let s = g.sum_terms(0.0, [(x[3], 1.0), (x[0], 4e-5)]);
    // Not a match: the same factor with another coefficient costs one multiplication either way.
    let other = g.sum_terms(0.0, [(x[3], 1.0), (x[0], 2e-5)]);
    let roots = [t, s, other];
    let (_, before) = run(&g, &roots, Passes::NONE);
    let (text, after) = run(&g, &roots, only(|p| p.term_reuse = true));
    assert_eq!((before.add, before.mul), (2, 3));
    assert_eq!((after.add, after.mul), (2, 2));
    insta::assert_snapshot!(text);
}

#[test]
fn term_reuse_takes_a_product_times_one_more_factor() {
    use super::ir::{Rhs, Stmt, Term, Val};
    // t0 = 2·a·b; t1 = c + 2·a·b·d (a product inlined into its sum) → t1 = c + t0·d.
    let [a, b, c, d] = [0, 1, 2, 3].map(|i| Val::Sym(Sym::Q(i)));
    let mut ir = Ir {
        stmts: vec![
            Stmt {
                dst: 0,
                rhs: Rhs::Prod {
                    k: 2.0,
                    num: vec![a, b],
                    den: vec![],
                },
            },
            Stmt {
                dst: 1,
                rhs: Rhs::Sum {
                    c: 0.0,
                    terms: vec![
                        Term::new(1.0, c),
                        Term {
                            k: 2.0,
                            fs: vec![b, d, a],
                        },
                    ],
                },
            },
        ],
        outputs: vec![Val::Tmp(0), Val::Tmp(1)],
        next: 2,
    };
    let e = env(1);
    let want = ir.eval(&e);
    let before = stats(&ir, false);
    super::term_reuse::run(&mut ir);
    let got = ir.eval(&e);
    for (w, v) in want.iter().zip(&got) {
        assert!((w - v).abs() <= 1e-14 * w.abs().max(1.0));
    }
    let after = stats(&ir, false);
    assert_eq!((before.mul, after.mul), (2 + 3, 2 + 1));
    assert_eq!(before.add, after.add);
}

#[test]
fn one_reciprocal_per_denominator_used_more_than_once() {
    let mut g = Graph::new();
    let x = syms(&mut g, 6);
    let dd = g.add(x[4], x[5]);
    let a = g.div(x[0], dd);
    let b = g.div(x[1], dd);
    let c = g.prod(&[x[2], x[3]]);
    let c = g.div(c, dd);
    let once = g.div(x[0], x[5]);
    let roots = [a, b, c, once];
    let (_, before) = run(&g, &roots, Passes::NONE);
    let (text, after) = run(&g, &roots, only(|p| p.reciprocal = true));
    assert_eq!((before.div, before.mul), (4, 1));
    // One `1.0 / (x₄ + x₅)` and three multiplications by it; `x₀ / x₅` stays a division.
    assert_eq!((after.div, after.mul), (2, 1 + 3));
    insta::assert_snapshot!(text);
}

#[test]
fn common_coefficients_and_operands_are_factored() {
    let mut g = Graph::new();
    let x = syms(&mut g, 6);
    // ½·x₀x₁ + ½·x₀x₂ − ½·x₃ + x₄x₅ + x₄x₁: ½ in three terms, then x₀ in two, x₄ in two.
    let p01 = g.prod(&[x[0], x[1]]);
    let p02 = g.prod(&[x[0], x[2]]);
    let p45 = g.prod(&[x[4], x[5]]);
    let p41 = g.prod(&[x[4], x[1]]);
    let s = g.sum_terms(
        0.0,
        [(p01, 0.5), (p02, 0.5), (x[3], -0.5), (p45, 1.0), (p41, 1.0)],
    );
    let (_, before) = run(&g, &[s], Passes::NONE);
    let (text, after) = run(&g, &[s], only(|p| p.common_factor = true));
    // Before: 4 products + 3 coefficients = 7 muls, 4 adds.
    // After: ½·(x₀·(x₁ + x₂) − x₃) + x₄·(x₅ + x₁): 3 muls, 4 adds.
    assert_eq!((before.add, before.mul), (4, 7));
    assert_eq!((after.add, after.mul), (4, 3));
    insta::assert_snapshot!(text);
}

#[test]
fn fma_fuses_products_that_feed_a_sum() {
    let mut g = Graph::new();
    let x = syms(&mut g, 5);
    let p01 = g.prod(&[x[0], x[1]]);
    let p23 = g.prod(&[x[2], x[3]]);
    let shared = g.prod(&[x[1], x[2]]);
    // x₀x₁ − x₂x₃ + 3x₄ + x₁x₂ (x₁x₂ is also an output: kept, read as a plain summand).
    let s = g.sum_terms(0.0, [(p01, 1.0), (p23, -1.0), (x[4], 3.0), (shared, 1.0)]);
    let roots = [s, shared];
    let (_, before) = run(&g, &roots, Passes::NONE);
    let (text, after) = run(&g, &roots, only(|p| p.fma = true));
    assert_eq!((before.add, before.mul, before.fma), (3, 4, 0));
    assert_eq!((after.add, after.mul, after.fma), (0, 1, 3));
    assert_eq!(before.arithmetic(), after.arithmetic());
    assert!(text.contains("mul_add(-q[2], q[3],"), "{text}");
    insta::assert_snapshot!(text);
}

#[test]
fn split_chains_long_sums_and_products_without_new_operations() {
    let mut g = Graph::new();
    let x = syms(&mut g, 40);
    let terms: Vec<(Id, f64)> = x.iter().enumerate().map(|(i, v)| (*v, i as f64)).collect();
    let s = g.sum_terms(2.0, terms);
    let p = g.prod(&x);
    let d = g.div(x[0], p);
    let roots = [s, p, d];
    for fma in [false, true] {
        let mut ir = body::optimize(&g, &roots, only(|p| p.fma = fma));
        let whole = stats(&ir, fma);
        split::run_with(&mut ir, 7);
        assert_agrees(&g, &roots, &ir);
        assert_eq!(stats(&ir, fma), whole);
        assert!(ir.stmts.len() > 6);
    }
}

/// Every pass on every function of a bundled model: values unchanged, and no function costs
/// more (a fused multiply-add counted as the multiplication and addition it replaces).
fn check_model(source: &str, bake: bool) -> (OpStats, OpStats) {
    let (model, _) = crate::load_model_str("m.yaml", source).expect("bundled model loads");
    let mut g = Graph::new();
    let opts = crate::dynamics::Options {
        bake_parameters: bake,
        ..Default::default()
    };
    let qs = crate::dynamics::derive(&model, &mut g, &opts);
    let flat = |m: &[Vec<Id>]| m.iter().flatten().copied().collect::<Vec<_>>();
    let functions = [
        flat(&qs.mass_matrix),
        flat(&qs.coriolis_matrix),
        qs.coriolis_vector.clone(),
        qs.inverse_dynamics.clone(),
        qs.gravity.clone(),
        vec![qs.kinetic_energy],
    ];
    let (mut before, mut after) = (OpStats::default(), OpStats::default());
    for roots in functions {
        let (_, b) = run(&g, &roots, Passes::NONE);
        let (_, a) = run(&g, &roots, Passes::ALL);
        assert!(a.arithmetic() <= b.arithmetic(), "{a:?} after {b:?}");
        before += b;
        after += a;
    }
    (before, after)
}

#[test]
fn passes_keep_bundled_models_exact_and_never_cost_more() {
    for bake in [false, true] {
        let (b, a) = check_model(include_str!("../../../models/puma560.yaml"), bake);
        assert!(a.instructions() * 10 < b.instructions() * 8, "{a:?} {b:?}");
        check_model(include_str!("../../../models/planar2.yaml"), bake);
    }
}

#[test]
fn passes_on_a_two_link_arm() {
    let source = include_str!("../../../models/planar2.yaml");
    let (model, _) = crate::load_model_str("planar2.yaml", source).expect("loads");
    let mut g = Graph::new();
    let opts = crate::dynamics::Options {
        bake_parameters: false,
        ..Default::default()
    };
    let qs = crate::dynamics::derive(&model, &mut g, &opts);
    let roots = &qs.inverse_dynamics;
    let (before, _) = run(&g, roots, Passes::NONE);
    let (after, _) = run(&g, roots, Passes::ALL);
    insta::assert_snapshot!(format!("before:\n{before}\nafter:\n{after}"));
}

#[test]
fn partial_sums_share_the_overlap_of_two_sums() {
    let mut g = Graph::new();
    let x = syms(&mut g, 6);
    // s₁ = x₀ + 2x₁ + 3x₂ + x₃; s₂ = x₀ + 2x₁ + 3x₂ + x₄ (shares three terms, not contained);
    // s₃ = x₀ + 2x₁ + x₅ (shares two of the partial sum's terms: its own, again).
    let s1 = g.sum_terms(0.0, [(x[0], 1.0), (x[1], 2.0), (x[2], 3.0), (x[3], 1.0)]);
    let s2 = g.sum_terms(0.0, [(x[0], 1.0), (x[1], 2.0), (x[2], 3.0), (x[4], 1.0)]);
    let s3 = g.sum_terms(0.0, [(x[0], 1.0), (x[1], 2.0), (x[5], 1.0)]);
    let roots = [s1, s2, s3];
    let (_, before) = run(&g, &roots, Passes::NONE);
    let (text, after) = run(&g, &roots, only(|p| p.partial_sums = true));
    assert_eq!((before.add, before.mul), (3 + 3 + 2, 2 + 2 + 1));
    // p = x₀ + 2x₁ + 3x₂ (2 adds, 2 muls), s₁ = p + x₃, s₂ = p + x₄; s₃ shares x₀ + 2x₁ only
    // with s₁'s old terms, now inside p: s₃ keeps its own sum.
    assert!(after.add + after.mul < before.add + before.mul, "{text}");
    insta::assert_snapshot!(text);
}

#[test]
fn partial_sums_leave_disjoint_and_contained_sums() {
    let mut g = Graph::new();
    let x = syms(&mut g, 5);
    // One shared term only, and a sum whose terms are all in a later one (sum reuse's case).
    let s1 = g.sum_terms(0.0, [(x[0], 1.0), (x[1], 2.0)]);
    let s2 = g.sum_terms(0.0, [(x[0], 1.0), (x[2], 2.0)]);
    let s3 = g.sum_terms(0.0, [(x[3], 1.0), (x[4], 1.0)]);
    let s4 = g.sum_terms(1.0, [(x[3], 1.0), (x[4], 1.0), (x[2], 1.0)]);
    let roots = [s1, s2, s3, s4];
    let (_, before) = run(&g, &roots, Passes::NONE);
    let (_, after) = run(&g, &roots, only(|p| p.partial_sums = true));
    assert_eq!(before, after);
}

#[test]
fn squares_take_the_root_of_even_products() {
    let mut g = Graph::new();
    let x = syms(&mut g, 3);
    // 3·x₀²x₁² (4 muls) → 3·(x₀x₁)² (3 muls); x₀²x₁²x₂² + x₂ reads the same way inside a sum;
    // x₀²x₁ is not a square and stays.
    let sq = g.prod(&[x[0], x[0], x[1], x[1]]);
    let k = g.num(3.0);
    let p = g.mul(k, sq);
    let cube = g.prod(&[x[0], x[0], x[1], x[1], x[2], x[2]]);
    let s = g.sum_terms(0.0, [(cube, 2.0), (x[2], 1.0)]);
    let odd = g.prod(&[x[0], x[0], x[1]]);
    let roots = [p, s, odd];
    let (_, before) = run(&g, &roots, only(|p| p.fma = true));
    let (text, after) = run(
        &g,
        &roots,
        only(|p| {
            p.fma = true;
            p.squares = true;
        }),
    );
    assert!(after.arithmetic() < before.arithmetic(), "{text}");
    insta::assert_snapshot!(text);
}

#[test]
fn scaling_moves_a_shared_coefficient_into_its_readers() {
    let mut g = Graph::new();
    let x = syms(&mut g, 4);
    // a = 2·x₀ + 2·x₁ read by x₂ + 3a and x₃ − 5a: stored as x₀ + x₁, the readers take 6 and
    // −10 (`sum_terms_whole`: the DAG keeps `a` as a sum of its own).
    let a = g.sum_terms(0.0, [(x[0], 2.0), (x[1], 2.0)]);
    let s1 = g.sum_terms_whole(0.0, [(x[2], 1.0), (a, 3.0)]);
    let s2 = g.sum_terms_whole(0.0, [(x[3], 1.0), (a, -5.0)]);
    let roots = [s1, s2];
    let (_, before) = run(&g, &roots, Passes::NONE);
    let (text, after) = run(&g, &roots, only(|p| p.scaling = true));
    assert_eq!((before.add, before.mul), (3, 4));
    assert_eq!((after.add, after.mul), (3, 2));
    assert!(text.contains("6.0 *") && text.contains("10.0 *"), "{text}");
    insta::assert_snapshot!(text);
}

#[test]
fn scaling_keeps_outputs_and_lists_it_cannot_improve() {
    let mut g = Graph::new();
    let x = syms(&mut g, 3);
    // 3·x₀x₁ is an output and read by x₂ + a: nothing to move.
    let p = g.prod(&[x[0], x[1]]);
    let a = g.scale(p, 3.0);
    let s = g.sum_terms(0.0, [(x[2], 1.0), (a, 1.0)]);
    let roots = [a, s];
    let (none, before) = run(&g, &roots, Passes::NONE);
    let (text, after) = run(&g, &roots, only(|p| p.scaling = true));
    assert_eq!(before, after);
    assert_eq!(none, text);
}

#[test]
fn pairs_share_two_factors_of_several_products() {
    let mut g = Graph::new();
    let x = syms(&mut g, 5);
    // x₀x₁x₂, x₀x₁x₃, 2·x₀x₁x₄: x₀x₁ once, then one multiplication less in each.
    let a = g.prod(&[x[0], x[1], x[2]]);
    let b = g.prod(&[x[0], x[1], x[3]]);
    let c = g.prod(&[x[0], x[1], x[4]]);
    let c = g.scale(c, 2.0);
    let roots = [a, b, c];
    let (_, before) = run(&g, &roots, Passes::NONE);
    let (text, after) = run(&g, &roots, only(|p| p.pairs = true));
    assert_eq!(before.mul, 7);
    assert_eq!(after.mul, 5);
    insta::assert_snapshot!(text);
}
