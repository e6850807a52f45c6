//! Property tests: random and mutated input never panics the parser or the compiler, and the
//! symbolic engine's canonical forms and derivatives agree with direct evaluation.
//! Seeds are fixed so CI runs are reproducible.

use iqv_compiler::expr::{Differentiator, Graph, Sym};
use iqv_compiler::model::expr::resolve;
use iqv_compiler::parse::syntax;
use iqv_compiler::{generate_str, load_model_str, GenerateOptions};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(0x1a2b_3c4d),
        failure_persistence: None,
        ..Config::default()
    }
}

/// Random expression text over x, y, z.
fn expr_text() -> impl Strategy<Value = String> {
    let leaf = prop_oneof![
        (-5.0f64..5.0).prop_map(|v| format!("{v:.3}")),
        Just("x".to_string()),
        Just("y".to_string()),
        Just("z".to_string()),
        Just("pi".to_string()),
    ];
    leaf.prop_recursive(5, 40, 3, |inner| {
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a} + {b})")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a} - {b})")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a} * {b})")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a} / (2 + {b}^2))")),
            (inner.clone(), 0i32..4).prop_map(|(a, n)| format!("({a})^{n}")),
            inner.clone().prop_map(|a| format!("-{a}")),
            inner.clone().prop_map(|a| format!("sin({a})")),
            inner.clone().prop_map(|a| format!("cos({a})")),
            inner.clone().prop_map(|a| format!("sqrt(1 + ({a})^2)")),
            (inner.clone(), inner).prop_map(|(a, b)| format!("atan2({a}, 1 + ({b})^2)")),
        ]
    })
}

const NAMES: [&str; 3] = ["x", "y", "z"];

proptest! {
    #![proptest_config(config(512))]

    #[test]
    fn parser_never_panics_on_arbitrary_text(s in "\\PC{0,40}") {
        let _ = syntax::parse(&s);
    }

    #[test]
    fn dag_evaluates_like_the_expression(src in expr_text(), x in -2.0f64..2.0, y in -2.0f64..2.0, z in -2.0f64..2.0) {
        let names: Vec<String> = NAMES.iter().map(|s| s.to_string()).collect();
        let vals = [x, y, z];
        let ast = syntax::parse(&src).expect("generated text parses");
        let e = resolve(&ast, &names, &vals).expect("resolves");
        let direct = e.eval(&vals);
        prop_assume!(direct.is_finite() && direct.abs() < 1e8);
        let mut g = Graph::new();
        let params: Vec<_> = (0..3).map(|i| g.sym(Sym::Param(i))).collect();
        let root = e.to_dag(&mut g, &params);
        let env = |s: Sym| match s { Sym::Param(i) => vals[i as usize], _ => f64::NAN };
        let via_dag = g.eval1(root, &env);
        prop_assert!((via_dag - direct).abs() <= 1e-9 * (1.0 + direct.abs()), "{src}: dag {via_dag} vs {direct}");

        // d/dx against a central difference.
        let mut d = Differentiator::new();
        let dx = d.diff(&mut g, root, Sym::Param(0));
        let exact = g.eval1(dx, &env);
        let h = 1e-5;
        let f = |xv: f64| e.eval(&[xv, y, z]);
        let fd = (f(x + h) - f(x - h)) / (2.0 * h);
        let curvature = (f(x + h) - 2.0 * direct + f(x - h)).abs() / (h * h);
        prop_assume!(fd.is_finite() && curvature < 1e4);
        prop_assert!((exact - fd).abs() <= 1e-5 * (1.0 + fd.abs() + curvature), "{src}: d/dx {exact} vs {fd}");
    }
}

/// `ast` evaluated directly in `f64` (std functions, left-to-right chains): the reference for
/// how NaN propagates at run time. Names are `x`, `y`, `z` (`vals`) and `pi`.
fn interpret(a: &syntax::Ast, vals: &[f64; 3]) -> f64 {
    use syntax::{AstKind, BinOp};
    let op = |op: BinOp, l: f64, r: f64| match op {
        BinOp::Add => l + r,
        BinOp::Sub => l - r,
        BinOp::Mul => l * r,
        BinOp::Div => l / r,
        BinOp::Pow => l.powf(r),
    };
    match &a.kind {
        AstKind::Num(v) => *v,
        AstKind::Name(n) if n == "pi" => std::f64::consts::PI,
        AstKind::Name(n) => vals[NAMES.iter().position(|m| m == n).expect("a variable")],
        AstKind::Neg(x) => -interpret(x, vals),
        AstKind::Bin(o, l, r) => op(*o, interpret(l, vals), interpret(r, vals)),
        AstKind::Chain(first, rest) => rest.iter().fold(interpret(first, vals), |acc, (o, x)| {
            op(*o, acc, interpret(x, vals))
        }),
        AstKind::Call(f, args) => {
            let x = interpret(&args[0], vals);
            match f.as_str() {
                "sin" => x.sin(),
                "cos" => x.cos(),
                "sqrt" => x.sqrt(),
                "atan2" => x.atan2(interpret(&args[1], vals)),
                other => panic!("no {other} in expr_text"),
            }
        }
    }
}

proptest! {
    #![proptest_config(config(512))]

    /// Issue 11, item 6: the compiler's evaluator says NaN exactly where `f64` does (it said
    /// `sin(NaN) = 0`, `cos(NaN) = 1`), for a NaN in any variable.
    #[test]
    fn the_evaluator_propagates_nan_like_f64(src in expr_text(), which in 0usize..3, y in -2.0f64..2.0) {
        let names: Vec<String> = NAMES.iter().map(|s| s.to_string()).collect();
        let mut vals = [y, 0.5 - y, 1.0 + y];
        vals[which] = f64::NAN;
        let ast = syntax::parse(&src).expect("generated text parses");
        let Ok(e) = resolve(&ast, &names, &[1.0, 1.0, 1.0]) else {
            return Ok(()); // e.g. an identically-zero divisor
        };
        let (got, want) = (e.eval(&vals), interpret(&ast, &vals));
        prop_assert_eq!(got.is_nan(), want.is_nan(), "{}: {} vs f64 {}", src, got, want);
    }
}

/// A valid small model to mutate.
const BASE: &str = include_str!("fixtures/ok/tiny.yaml");

fn mutate(src: &str, pos: usize, kind: u8, junk: &str) -> String {
    let mut chars: Vec<char> = src.chars().collect();
    let pos = pos % chars.len();
    match kind % 5 {
        0 => {
            chars.remove(pos);
        }
        1 => chars.insert(pos, junk.chars().next().unwrap_or('x')),
        2 => {
            let end = (pos + junk.len()).min(chars.len());
            chars.splice(pos..end, junk.chars());
        }
        3 => {
            // Replace a whole line.
            let text: String = chars.iter().collect();
            let mut lines: Vec<&str> = text.lines().collect();
            let i = pos % lines.len();
            lines[i] = junk;
            return lines.join("\n");
        }
        _ => {
            // Swap a number for junk.
            let text: String = chars.iter().collect();
            return text.replacen("0.5", junk, 1);
        }
    }
    chars.into_iter().collect()
}

proptest! {
    #![proptest_config(config(400))]

    #[test]
    fn mutated_models_never_panic(pos in 0usize..2000, kind in 0u8..5, junk in prop_oneof![
        "\\PC{0,12}",
        Just("-1".to_string()),
        Just("0".to_string()),
        Just("1e308".to_string()),
        Just("pi/0".to_string()),
        Just("[1, 2]".to_string()),
        Just("{ xx: -1 }".to_string()),
        Just("  - { name: swing, type: revolute, dh: {} }".to_string()),
        Just("parent: slider".to_string()),
    ]) {
        let src = mutate(BASE, pos, kind, &junk);
        if let Ok(g) = generate_str("m.yaml", &src, &GenerateOptions::default()) {
            prop_assert!(g.code.contains("impl Dynamics<"));
        }
    }

    #[test]
    fn arbitrary_yaml_documents_never_panic(src in "[a-z:{}\\[\\], 0-9\\-\\n.]{0,120}") {
        let _ = load_model_str("m.yaml", &src);
    }
}
