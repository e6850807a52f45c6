//! Expression size and constant folding (issue 11, items 4–6 and the "known:" hint of 11):
//! long operator chains compile on a small stack, folds are exact IEEE or refused at their
//! place in the YAML, and NaN propagates through the evaluator like through `f64`.

use iqv_compiler::expr::{Func, Graph, Sym};
use iqv_compiler::input::{generate_str_with, load_model_str_with};
use iqv_compiler::model::expr::resolve_with;
use iqv_compiler::parse::syntax;
use iqv_compiler::{generate_str, load_model_str, Error, GenerateOptions, Limits};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(0x5eed_0011),
        failure_persistence: None,
        ..Config::default()
    }
}

/// Stack for the tests that must not recurse along a chain: far below the 8 MiB main thread
/// and the 2 MiB default test thread, so a regression to recursion per term overflows.
const SMALL_STACK: usize = 512 * 1024;

fn on_small_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new()
        .stack_size(SMALL_STACK)
        .spawn(f)
        .expect("spawn")
        .join()
        .expect("no stack overflow or panic")
}

/// A one-joint model whose link mass is `mass` and whose com x is `com`.
fn model(mass: &str, com: &str) -> String {
    format!(
        "name: chain\ngravity: [0, -9.81, 0]\nparameters:\n  l: 1.0\n  m: 2.0\n  k: 1.0e200\n\
         joints:\n  - name: q1\n    type: revolute\n    parent: base\n    dh: {{ a: l, alpha: 0, d: 0, theta: 0 }}\n\
         links:\n  - name: link1\n    joint: q1\n    mass: \"{mass}\"\n    com: [\"{com}\", 0, 0]\n    inertia: {{ xx: 0, yy: 1, zz: 1 }}\n"
    )
}

/// The one error of a refused model: (code, YAML path, located?, rendered text).
fn refusal(src: &str) -> (String, String, bool, String) {
    match load_model_str_with("m.yaml", src, &big_limits()) {
        Ok(_) => panic!("accepted"),
        Err(Error::Model(reports)) => {
            let d = &reports[0].diagnostics[0];
            (
                d.code.to_string(),
                d.path.clone(),
                d.location.is_some(),
                reports[0].render(),
            )
        }
        Err(e) => panic!("unexpected error {e}"),
    }
}

/// Input limits raised past the megabyte expressions: these tests are about expression length;
/// the input limits have their own tests in input_output.rs.
fn big_limits() -> Limits {
    Limits {
        max_input_bytes: 8 << 20,
        max_yaml_expansion: 16 << 20,
    }
}

/// `check` then `generate` (run-time and baked parameters) of `src`; the code of each.
fn check_and_generate(src: String) -> Result<(String, String), String> {
    on_small_stack(move || {
        let limits = big_limits();
        load_model_str_with("m.yaml", &src, &limits).map_err(|e| format!("{e}"))?;
        let rt = generate_str_with("m.yaml", &src, &GenerateOptions::default(), &limits)
            .map_err(|e| format!("{e}"))?;
        let baked = generate_str_with(
            "m.yaml",
            &src,
            &GenerateOptions {
                bake_parameters: true,
                ..Default::default()
            },
            &limits,
        )
        .map_err(|e| format!("{e}"))?;
        Ok((rt.code, baked.code))
    })
}

fn chain(op: &str, term: impl Fn(usize) -> String, n: usize) -> String {
    (0..n).map(term).collect::<Vec<_>>().join(op)
}

#[test]
fn eleven_thousand_term_chains_compile_on_a_small_stack() {
    let n = 11_000;
    // `m/n + m/2n + …`, `n·m − m − …` fold to one term; `m·l·l·…` and `m/l/l/…` to `m·l^±n`.
    let sum = chain(" + ", |i| format!("m/{}", n * (i % 2 + 1)), n);
    let diff = format!("{n}*m - {}", chain(" - ", |_| "m".into(), n - 1));
    let prod = format!("m * {}", chain(" * ", |_| "l".into(), n));
    let quot = format!("m / {}", chain(" / ", |_| "l".into(), n));
    for (what, mass) in [("+", sum), ("-", diff), ("*", prod), ("/", quot)] {
        let src = model(&mass, "-0.5");
        let (rt, baked) = check_and_generate(src).unwrap_or_else(|e| panic!("{what}: {e}"));
        assert!(rt.contains("fn mass_matrix_into"), "{what}");
        assert!(baked.contains("fn mass_matrix_into"), "{what}");
    }
}

#[test]
fn an_eleven_thousand_term_chain_of_distinct_terms_compiles_on_a_small_stack() {
    // Every term is its own node: the sum stays 11k terms wide through derivation.
    let com = chain(" + ", |i| format!("sqrt(l + {i})/1000000"), 11_000);
    let (rt, _) = check_and_generate(model("m", &com)).unwrap_or_else(|e| panic!("{e}"));
    assert!(rt.matches("sqrt(").count() >= 11_000);
}

#[test]
fn thousands_of_pythagorean_pairs_in_one_sum_fold_on_a_small_stack() {
    // Each `sin²a + cos²a` pair collapses to 1 (was one recursion level of `sum_terms` per pair).
    let n = 4000;
    let mass = chain(" + ", |i| format!("m*sin(l + {i})^2 + m*cos(l + {i})^2"), n);
    let (rt, baked) = check_and_generate(model(&mass, "-0.5")).unwrap_or_else(|e| panic!("{e}"));
    // Every pair folds: the same code as for the mass `4000*m`.
    let want = check_and_generate(model(&format!("{n}*m"), "-0.5")).unwrap();
    assert!(rt == want.0, "run-time parameters");
    assert!(baked == want.1, "baked");
}

#[test]
fn a_power_chain_is_refused_by_the_nesting_limit_with_a_location() {
    let src = model(&chain("^", |_| "l".into(), 11_000), "-0.5");
    let (code, path, located, text) = on_small_stack(move || refusal(&src));
    assert_eq!(
        (code.as_str(), path.as_str(), located),
        ("E0010", "links[0].mass", true)
    );
    assert!(text.contains("nested deeper than"), "{text}");
}

#[test]
fn a_megabyte_expression_compiles_or_is_refused_with_a_location() {
    // 1 MB of `+`: folds to one term.
    let plus = chain(" + ", |_| "m".into(), 1 << 18);
    assert!(plus.len() > 1_000_000);
    let (rt, _) = check_and_generate(model(&plus, "-0.5")).unwrap_or_else(|e| panic!("{e}"));
    assert!(rt.contains("fn mass_matrix_into"));
    // 1 MB of `*` and `/` alternating, cancelling to `m`.
    let muldiv = format!("m{}", " * l / l".repeat(1 << 17));
    assert!(muldiv.len() > 1_000_000);
    check_and_generate(model(&muldiv, "-0.5")).unwrap_or_else(|e| panic!("{e}"));
    // 1 MB of nesting and of unknown names: refused, located.
    for mass in [
        "(".repeat(1 << 20),
        chain("+", |i| format!("p{i}"), 1 << 17),
    ] {
        let src = model(&mass, "-0.5");
        let (code, path, located, _) = on_small_stack(move || refusal(&src));
        assert!(code == "E0010" || code == "E0011", "{code}");
        assert_eq!((path.as_str(), located), ("links[0].mass", true));
    }
}

#[test]
fn overflowing_constant_folds_are_located_errors() {
    // The cases of the issue: an overflowing product of constants (was: coefficient 1), an
    // infinite constant in a sum (was: zeroed), plus undefined functions of constants.
    for mass in [
        "1e200 * m * 1e200",
        "m * 1e200 * 1e200",
        "1e200 * 1e200",
        "m + 1e308 + 1e308",
        "m + 1e308 * 10",
        "m + ln(0)",
        "m + sqrt(0 - 1)",
        "m + 10^400",
        "m + exp(1000)",
        "m*(2 + asin(2))",
    ] {
        let src = model(mass, "-0.5");
        let (code, path, located, text) = refusal(&src);
        assert_eq!(
            (code.as_str(), path.as_str(), located),
            ("E0014", "links[0].mass", true),
            "{mass}: {text}"
        );
        assert!(text.contains("not a finite number"), "{text}");
    }
}

#[test]
fn a_baked_overflow_is_an_error_not_a_wrong_number() {
    // `k = 1e200` folds only when baked: `k·k` in M.
    let src = model("k", "k * 1e-100");
    let rt =
        generate_str("m.yaml", &src, &GenerateOptions::default()).expect("run-time parameters");
    assert!(rt.code.contains("p.k"));
    let err = generate_str(
        "m.yaml",
        &src,
        &GenerateOptions {
            bake_parameters: true,
            ..Default::default()
        },
    )
    .map(|_| ())
    .expect_err("baked k² overflows");
    let text = err.to_string();
    assert!(
        text.contains("E0015") && text.contains("overflows f64"),
        "{text}"
    );
}

#[test]
fn divisions_by_an_identically_zero_expression_are_refused_and_coordinate_divisors_agree() {
    let vars = ["theta".to_string(), "r".to_string()];
    let check = |src: &str| {
        let ast = syntax::parse(src).unwrap();
        resolve_with(&ast, &["l".to_string()], &[1.0], &vars)
            .map(|_| ())
            .map_err(|e| (e.code, e.span, e.message))
    };
    // Identically zero: refused at the divisor, whatever the variables.
    for (src, at) in [
        ("1 / (theta - theta)", 4),
        ("r / (l - l)", 4),
        ("r / (sin(theta)^2 + cos(theta)^2 - 1)", 4),
    ] {
        let (code, span, message) = check(src).expect_err(src);
        assert_eq!((code, span.start), ("E0013", at), "{src}: {message}");
        assert!(message.contains("identically zero"), "{message}");
    }
    // Zero only at some configurations: the same verdict for sine and cosine (accepted).
    for src in [
        "r / sin(theta + 1)",
        "r / cos(theta)",
        "r / sin(theta)",
        "r / (theta - 1)",
    ] {
        assert_eq!(check(src), Ok(()), "{src}");
    }
}

#[test]
fn task_coordinates_from_the_issue_divide_consistently() {
    // Issue 11, item 6, as a model: `x / sin(shoulder + 1)` was rejected and `x / cos(shoulder)`
    // and `1 / (shoulder - shoulder)` (emitted as `1.0 / 0.0`) accepted.
    let task = |c: &str| {
        format!(
            "name: t\njoints:\n  - {{ name: shoulder, type: revolute, dh: {{ a: 1 }} }}\n\
             links:\n  - {{ name: link1, joint: shoulder, mass: 1, inertia: {{ xx: 0.1, yy: 0.1, zz: 0.1 }} }}\n\
             tasks:\n  tip: {{ link: link1, coordinates: [x, \"{c}\"] }}\n"
        )
    };
    for ok in ["x / sin(shoulder + 1)", "x / cos(shoulder)"] {
        let g = generate_str("t.yaml", &task(ok), &GenerateOptions::default());
        assert!(
            g.is_ok(),
            "{ok}: {}",
            g.err().map(|e| e.to_string()).unwrap_or_default()
        );
    }
    let (code, path, located, text) = refusal(&task("1 / (shoulder - shoulder)"));
    assert_eq!(
        (code.as_str(), path.as_str(), located),
        ("E0013", "tasks.tip.coordinates[1]", true),
        "{text}"
    );
}

#[test]
fn the_evaluator_propagates_nan_like_f64() {
    let mut g = Graph::new();
    let x = g.sym(Sym::Q(0));
    for f in [
        Func::Sin,
        Func::Cos,
        Func::Tan,
        Func::Sqrt,
        Func::Abs,
        Func::Exp,
        Func::Ln,
        Func::Tanh,
        Func::Asin,
        Func::Acos,
        Func::Sign,
        Func::Recip,
    ] {
        assert!(f.apply(f64::NAN).is_nan(), "{}(NaN)", f.name());
        let y = g.call(f, x);
        assert!(g.eval1(y, &|_| f64::NAN).is_nan(), "{}", f.name());
    }
    assert!(Func::Sin.apply(f64::INFINITY).is_nan());
    assert!(Func::Cos.apply(f64::NEG_INFINITY).is_nan());
    // Exact at finite multiples of π/2 still.
    assert_eq!(Func::Cos.apply(std::f64::consts::FRAC_PI_2), 0.0);
    assert_eq!(Func::Sin.apply(3.0 * std::f64::consts::FRAC_PI_2), -1.0);
}

#[test]
fn the_known_parameters_hint_is_short_for_a_big_model() {
    // As many as a model may have (E0046 above 1000).
    let params: String = (0..990).map(|i| format!("  p{i}: 1.0\n")).collect();
    let src =
        model("zzz_unknown", "-0.5").replace("parameters:\n", &format!("parameters:\n{params}"));
    let (code, _, _, text) = refusal(&src);
    assert_eq!(code, "E0011");
    let help = text
        .lines()
        .find(|l| l.contains("known:"))
        .expect("a known: hint");
    assert!(help.len() < 200, "{help}");
    assert!(help.contains("and 985 more"), "{help}");
    // A small model still lists every parameter.
    let (_, _, _, text) = refusal(&model("zzz_unknown", "-0.5"));
    assert!(text.contains("(known: l, m, k)"), "{text}");
}

/// Random constant chains with operands from wide magnitudes: `(ops, first, rest)`, where the
/// operators are all additive or all multiplicative (one flat chain), or mixed (then the text
/// is parenthesised left to right).
type ConstChain = (bool, f64, Vec<(char, f64)>);

fn const_chain() -> impl Strategy<Value = ConstChain> {
    let mag = prop_oneof![
        (-3.0f64..3.0),
        (1e150f64..1e200),
        (1e-200f64..1e-150),
        (-1e308f64..-1e307),
        (1e307f64..1e308),
        Just(0.0),
        (0.1f64..10.0),
    ];
    let ops = prop_oneof![
        Just(vec!['+', '-']),
        Just(vec!['*', '/']),
        Just(vec!['+', '-', '*', '/'])
    ];
    (
        ops,
        mag.clone(),
        prop::collection::vec((any::<prop::sample::Index>(), mag), 1..12),
    )
        .prop_map(|(ops, first, rest)| {
            let rest = rest.into_iter().map(|(i, v)| (*i.get(&ops), v)).collect();
            (ops.len() == 4, first, rest)
        })
}

fn lit(v: f64) -> String {
    // `{:e}` is the shortest round-trip form; negative values in parentheses.
    if v < 0.0 {
        format!("(0 - {:e})", -v)
    } else {
        format!("{v:e}")
    }
}

proptest! {
    #![proptest_config(config(256))]

    /// A flat chain of constants folds to the left-to-right IEEE value bit for bit, or is
    /// refused (E0013/E0014) exactly when that value is not finite or a divisor is zero.
    #[test]
    fn constant_chains_fold_exactly_or_are_refused((mixed, first, rest) in const_chain()) {
        let mut text = lit(first);
        let mut want = first;
        let mut zero_divisor = false;
        for (op, v) in &rest {
            text = if mixed {
                format!("({text} {op} {})", lit(*v))
            } else {
                format!("{text} {op} {}", lit(*v))
            };
            let v = if *v < 0.0 { 0.0 - -*v } else { *v };
            zero_divisor |= *op == '/' && v == 0.0;
            want = match op { '+' => want + v, '-' => want - v, '*' => want * v, _ => want / v };
        }
        let ast = syntax::parse(&text).unwrap();
        match resolve_with(&ast, &[], &[], &[]) {
            Ok(e) => {
                prop_assert!(want.is_finite() && !zero_divisor, "{text} accepted, IEEE {want}");
                let mut g = Graph::new();
                let id = e.to_dag(&mut g, &[]);
                prop_assert!(g.fold_fault().is_none());
                let got = g.as_const(id).expect("a constant");
                // The graph normalises -0 to 0; otherwise bit for bit.
                prop_assert_eq!(got.to_bits(), (want + 0.0).to_bits(), "{}", text);
            }
            Err(err) => {
                prop_assert!(!want.is_finite() || zero_divisor, "{text} refused ({}), IEEE {want}", err.message);
                prop_assert!(err.code == "E0013" || err.code == "E0014", "{}", err.code);
            }
        }
    }

}

proptest! {
    #![proptest_config(config(24))]

    /// Random long chains of random operators: check and generate never crash on a small
    /// stack; the value at the defaults is finite (accepted) or the model is refused, located.
    #[test]
    fn random_long_operator_chains_never_crash(
        ops in prop::collection::vec(prop::sample::select(vec![" + ", " - ", " * ", " / ", "^"]), 1..4),
        n in 1000usize..6000,
        seed in any::<u64>(),
    ) {
        let mut s = seed;
        let mut text = String::from("m");
        for _ in 0..n {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let op = ops[(s >> 33) as usize % ops.len()];
            let term = match (s >> 40) % 4 { 0 => "m", 1 => "l", 2 => "2", _ => "sqrt(l + 1)" };
            text.push_str(op);
            text.push_str(if op == " / " && term == "2" { "l" } else { term });
        }
        let src = model(&format!("abs({text}) + 1"), "-0.5");
        let src2 = src.clone();
        let accepted = on_small_stack(move || load_model_str("m.yaml", &src2).is_ok());
        if accepted {
            // Generation succeeds, or refuses a fold of the derivation (`m^m^m^m^m / …` is
            // finite as written but 2^65536 when baked; E0045 located, or E0015): never a
            // crash or a wrong number.
            let r = check_and_generate(src.clone());
            prop_assert!(
                r.as_ref().map_or_else(
                    |e| e.contains("error[E0015]") || e.contains("error[E0045]"),
                    |_| true
                ),
                "{:?}\n{}", r.err(), &src[..src.len().min(2000)]
            );
        } else {
            let (code, path, located, _) = on_small_stack(move || refusal(&src));
            prop_assert!(located, "{code} at {path} unlocated");
            prop_assert!(code.starts_with("E001"), "{code}");
        }
    }
}
