//! The invariant: if `iqv check` accepts a model, `iqv generate` with the same options succeeds
//! (no error, no panic) — with run-time parameters, with baked parameters (`--bake`), and in
//! single precision (`--scalar f32`, run-time parameters) — and
//! its output compiles, with warnings allowed, in an edition 2021 and an edition 2024 crate.
//!
//! The cases are random valid-looking models (`invariant/models.rs`) and mutations of every
//! bundled model (`invariant/mutate.rs`); every accepted one is compiled in one batch crate per
//! edition (`invariant/batch.rs`), so a run costs one `cargo check`. `cargo check` rather than
//! `cargo build`: the generated code is monomorphic (concrete `impl Dynamics<N> for T`, no
//! generic functions of its own), so every error it can contain — resolution, type inference
//! (E0689), trait bounds, borrow checking, `const` evaluation — is a front-end error that `check`
//! reports; code generation adds only LLVM's time.
//!
//! Knobs (fixed defaults, so CI is reproducible):
//! `IQV_INVARIANT_SEED` (decimal or 0x-hex), `IQV_INVARIANT_CASES` (random models, default 60),
//! `IQV_INVARIANT_FULL=1` (every mutation of every bundled model and every name in the sweep),
//! `IQV_INVARIANT_UNCUT=1` (the bundled 6- and 7-DOF arms whole instead of cut to 3 joints),
//! `IQV_INVARIANT_RUSTC=0` (stop after generation, for large local campaigns).
//! Failing models are written to `target/invariant-batch/failures/` (YAML and errors).

mod invariant;

use invariant::batch::{self, Batch, Unit};
use invariant::{models, mutate, sweep, Case};
use iqv_compiler::input::check_str_with;
use iqv_compiler::{generate_str, Error, GenerateOptions, Limits, Scalar};
use std::collections::BTreeMap;
use std::fmt::Write;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

const DEFAULT_SEED: u64 = 0x11_c0de;
const DEFAULT_CASES: usize = 60;

fn env_u64(name: &str) -> Option<u64> {
    let v = std::env::var(name).ok()?;
    let v = v.trim();
    match v.strip_prefix("0x") {
        Some(h) => u64::from_str_radix(h, 16).ok(),
        None => v.parse().ok(),
    }
}

/// What happened to one case before rustc.
enum Front {
    Rejected,
    /// Generated code: run-time parameters, baked, then f32.
    Generated(Vec<(&'static str, Unit)>),
    /// A violation before rustc: generate failed or something panicked.
    Violation(String),
}

fn panic_text(p: Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(non-string panic payload)".into())
}

fn internal_error(e: &Error) -> bool {
    e.reports()
        .iter()
        .any(|r| r.diagnostics.iter().any(|d| d.code == "E0049"))
}

fn front(case: &Case) -> Front {
    let file = "model.yaml";
    let mut units = Vec::new();
    let mut accepted = false;
    // Single precision with run-time parameters as a third variant (issue 15): its own
    // checks (E0048, E0106) decide what it accepts, and its code must compile as well.
    for (variant, bake, scalar) in [
        ("params", false, Scalar::F64),
        ("baked", true, Scalar::F64),
        ("f32", false, Scalar::F32),
    ] {
        let opts = GenerateOptions {
            bake_parameters: bake,
            scalar,
            ..GenerateOptions::default()
        };
        // `check_str_with` is what `iqv check [--bake]` runs (validation and the
        // generation-time checks for these options). It turns a panic into E0049, so a
        // rejection with E0049 is a violation, not a rejection.
        let limits = Limits::default();
        match catch_unwind(AssertUnwindSafe(|| {
            check_str_with(file, &case.yaml, &opts, &limits)
        })) {
            Err(p) => {
                return Front::Violation(format!("check ({variant}) panicked: {}", panic_text(p)))
            }
            Ok(Err(e)) if internal_error(&e) => {
                return Front::Violation(format!(
                    "check ({variant}) reported an internal compiler error:\n{e}"
                ))
            }
            Ok(Err(_)) => continue,
            Ok(Ok(_)) => accepted = true,
        }
        match catch_unwind(AssertUnwindSafe(|| generate_str(file, &case.yaml, &opts))) {
            Err(p) => {
                return Front::Violation(format!(
                    "check accepted, generate ({variant}) panicked: {}",
                    panic_text(p)
                ))
            }
            Ok(Err(e)) => {
                return Front::Violation(format!(
                    "check accepted, generate ({variant}) failed:\n{e}"
                ))
            }
            Ok(Ok(_)) if bake && !case.compile_baked => {}
            Ok(Ok(g)) => units.push((
                variant,
                Unit {
                    module: g.module,
                    code: g.code,
                },
            )),
        }
    }
    if !accepted {
        return Front::Rejected;
    }
    Front::Generated(units)
}

/// Runs `front` on all cases on two threads (the order of results is the order of cases).
fn front_all(cases: &[Case]) -> Vec<Front> {
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Front>>> = Mutex::new((0..cases.len()).map(|_| None).collect());
    // The panics are caught and reported; keep the default hook's noise out of the log.
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                if i >= cases.len() {
                    break;
                }
                let r = front(&cases[i]);
                results.lock().unwrap()[i] = Some(r);
            });
        }
    });
    std::panic::set_hook(hook);
    results
        .into_inner()
        .unwrap()
        .into_iter()
        .map(|r| r.expect("every case ran"))
        .collect()
}

/// The smallest reproducer of each class found so far (`fixtures/invariant/*.yaml`, the first
/// line says which class), compiled in both variants on every run.
fn reproducers() -> Vec<Case> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/invariant");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("fixtures/invariant exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| Case {
            label: format!(
                "fixtures/invariant/{}",
                p.file_name().unwrap().to_string_lossy()
            ),
            yaml: std::fs::read_to_string(&p).expect("fixture readable"),
            compile_baked: true,
        })
        .collect()
}

/// A short class key for a violation: the first line with model-specific names elided (a
/// quoted word is kept when it is short lowercase, like a method name, or a `{float}` type).
fn class_of(text: &str) -> String {
    let first = text.lines().next().unwrap_or("");
    let mut out = String::new();
    for (i, part) in first.split('`').enumerate() {
        if i % 2 == 0 {
            out.push_str(part);
        } else if part.starts_with('{')
            || (part.len() <= 10 && part.chars().all(|c| c.is_ascii_lowercase() || c == '_'))
        {
            out.push_str(&format!("`{part}`"));
        } else {
            out.push_str("`…`");
        }
    }
    out.chars().take(140).collect()
}

#[test]
fn check_implies_generate_and_compile() {
    let started = std::time::Instant::now();
    let seed = env_u64("IQV_INVARIANT_SEED").unwrap_or(DEFAULT_SEED);
    let n_random = env_u64("IQV_INVARIANT_CASES").map_or(DEFAULT_CASES, |n| n as usize);
    let full = std::env::var_os("IQV_INVARIANT_FULL").is_some();

    let mut cases: Vec<Case> = (0..n_random)
        .map(|i| models::random_case(seed, i))
        .collect();
    let uncut = std::env::var_os("IQV_INVARIANT_UNCUT").is_some();
    cases.extend(mutate::bundled_cases(
        &batch::workspace_root().join("models"),
        seed,
        full,
        uncut,
    ));
    let n_bundled = cases.len() - n_random;
    cases.extend(sweep::sweep_cases(seed, 4, full));
    let n_sweep = cases.len() - n_random - n_bundled;
    cases.extend(reproducers());
    let fronts = front_all(&cases);
    let gen_secs = started.elapsed().as_secs_f64();

    // Violations per case: (case index, stage/edition, text).
    let mut violations: Vec<(usize, String, String)> = Vec::new();
    let mut units = Vec::new();
    let mut owner = Vec::new(); // unit -> (case, variant)
    let mut accepted = 0;
    // Accepted random cases with mimic joints (`models::add_mimics`).
    let mimic = (fronts.iter().zip(&cases))
        .filter(|(f, c)| !matches!(f, Front::Rejected) && c.label.contains(", mimic"))
        .count();
    for (i, f) in fronts.into_iter().enumerate() {
        match f {
            Front::Rejected => {}
            Front::Violation(v) => {
                accepted += 1;
                violations.push((i, "generate".into(), v));
            }
            Front::Generated(us) => {
                accepted += 1;
                for (variant, u) in us {
                    owner.push((i, variant));
                    units.push(u);
                }
            }
        }
    }
    let bytes: usize = units.iter().map(|u| u.code.len()).sum();

    let out_dir = batch::target_root().join("invariant-batch");
    // `IQV_INVARIANT_RUSTC=0` stops after generation: a quick local campaign over many more
    // models for the violations before rustc (generate errors and panics).
    let outcome = if std::env::var("IQV_INVARIANT_RUSTC").is_ok_and(|v| v == "0") {
        Default::default()
    } else {
        Batch::new(out_dir.join("crates"), "iqv-invariant").check(&units)
    };
    for f in &outcome.failures {
        let (case, variant) = owner[f.unit];
        violations.push((
            case,
            format!("rustc, edition {}, {variant}", f.edition),
            f.errors.join("\n"),
        ));
    }
    violations.sort_by_key(|v| v.0);

    eprintln!(
        "invariant: seed {seed:#x}, {} cases ({n_random} random + {n_bundled} bundled mutations + {n_sweep} name sweep + {} reproducers), {accepted} accepted by check ({mimic} with mimic joints), \
         {} units ({:.1} MB) compiled in 2 editions; generation {gen_secs:.1} s, cargo check {:?} s, total {:.1} s",
        cases.len(),
        cases.len() - n_random - n_bundled - n_sweep,
        units.len(),
        bytes as f64 / 1e6,
        outcome.rounds.iter().map(|s| (s * 10.0).round() / 10.0).collect::<Vec<_>>(),
        started.elapsed().as_secs_f64()
    );

    // Failing models go to target/invariant-batch/failures/ as well as into the message.
    let fail_dir = out_dir.join("failures");
    let _ = std::fs::remove_dir_all(&fail_dir);
    let mut classes: BTreeMap<String, Vec<usize>> = BTreeMap::new();
    let mut details = String::new();
    let mut by_case: BTreeMap<usize, Vec<(String, String)>> = BTreeMap::new();
    for (case, stage, text) in &violations {
        // rustc errors one per line; a generate failure is one message (its first line).
        let lines = if stage == "generate" { 1 } else { 8 };
        for line in text.lines().filter(|l| !l.starts_with(' ')).take(lines) {
            let key = format!("[{}] {}", stage.split(',').next().unwrap(), class_of(line));
            let v = classes.entry(key).or_default();
            if !v.contains(case) {
                v.push(*case);
            }
        }
        by_case
            .entry(*case)
            .or_default()
            .push((stage.clone(), text.clone()));
    }
    std::fs::create_dir_all(&fail_dir).unwrap();
    for (case, stages) in &by_case {
        let c = &cases[*case];
        let mut report = format!("case {case}: {}\n", c.label);
        for (stage, text) in stages {
            let _ = writeln!(report, "  {stage}:");
            for l in text.lines().take(12) {
                let _ = writeln!(report, "    {l}");
            }
        }
        std::fs::write(fail_dir.join(format!("case{case:04}.yaml")), &c.yaml).unwrap();
        std::fs::write(fail_dir.join(format!("case{case:04}.txt")), &report).unwrap();
        let _ = writeln!(
            details,
            "{report}  yaml:\n{}",
            c.yaml
                .lines()
                .map(|l| format!("    {l}\n"))
                .collect::<String>()
        );
    }
    let mut summary = String::new();
    for (class, cs) in &classes {
        let shown: Vec<String> = cs.iter().take(12).map(|c| c.to_string()).collect();
        let _ = writeln!(
            summary,
            "  {class}  — {} case(s): {}{}",
            cs.len(),
            shown.join(", "),
            if cs.len() > 12 { ", …" } else { "" }
        );
    }
    assert!(
        outcome.unattributed.is_empty(),
        "the batch crate failed for a reason no unit explains:\n{}",
        outcome.unattributed.join("\n")
    );
    assert!(
        violations.is_empty(),
        "`check` accepted {} model(s) whose generation failed or whose code does not compile \
         (seed {seed:#x}; YAML and errors also in {}):\n\nclasses:\n{summary}\n{details}",
        by_case.len(),
        fail_dir.display()
    );
}

/// The harness can fail: a unit with a known rustc error (E0689, the constant-pivot class of
/// issue 11) is blamed on exactly that unit and edition, and its neighbours pass.
#[test]
fn batch_attributes_rustc_errors_to_units() {
    let good = generate_str(
        "m.yaml",
        include_str!("fixtures/ok/tiny.yaml"),
        &GenerateOptions::default(),
    )
    .expect("tiny.yaml generates");
    let bad = Unit {
        module: "broken".into(),
        code: "pub fn f() -> bool {\n    let v = 0.0;\n    v.is_finite()\n}\n".into(),
    };
    let gen2024 = Unit {
        module: "kw".into(),
        code: "pub fn gen() {}\n".into(),
    };
    let units = vec![
        Unit {
            module: good.module.clone(),
            code: good.code.clone(),
        },
        bad,
        Unit {
            module: good.module,
            code: good.code,
        },
        gen2024,
    ];
    let dir = batch::target_root().join("invariant-batch/selftest");
    let outcome = Batch::new(dir, "iqv-invariant-selftest").check(&units);
    assert!(
        outcome.unattributed.is_empty(),
        "{:?}",
        outcome.unattributed
    );
    let blamed: Vec<(usize, &str)> = outcome
        .failures
        .iter()
        .map(|f| (f.unit, f.edition))
        .collect();
    assert_eq!(
        blamed,
        [(1, "2021"), (1, "2024"), (3, "2024")],
        "{:#?}",
        outcome.failures
    );
    assert!(
        outcome.failures[0].errors[0].contains("E0689"),
        "{:#?}",
        outcome.failures
    );
    assert!(
        outcome.failures[0].errors[0].contains("v.is_finite()"),
        "{:#?}",
        outcome.failures
    );
}
