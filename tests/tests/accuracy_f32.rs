//! `ACCURACY.md` must be what the accuracy study of the `f32` code gives today (as
//! `reproduction_fresh` checks `REPRODUCTION.md`), and the study's numbers stay within the
//! bounds pinned here (issue 15, I8). The bounds are about 5–10× the values measured on
//! x86-64 (2026-12-24): they catch a wrong constant or a lost term, and a loss of precision
//! well beyond rounding, without failing on a different `libm`.

use iqv_tests::accuracy::{worst, STATES};
use iqv_tests::accuracy_report::{markdown, run, Study, COMMAND};
use iqv_tests::workspace_root;
use std::sync::OnceLock;

fn study() -> &'static Study {
    static S: OnceLock<Result<Study, String>> = OnceLock::new();
    match S.get_or_init(run) {
        Ok(s) => s,
        Err(e) => panic!("the accuracy study failed: {e}"),
    }
}

#[test]
fn accuracy_md_is_fresh() {
    let want = markdown(study());
    let path = workspace_root().join("ACCURACY.md");
    let have = std::fs::read_to_string(&path).unwrap_or_default();
    if have != want {
        let first = have
            .lines()
            .zip(want.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(have.lines().count().min(want.lines().count()));
        panic!(
            "{} is stale (first difference at line {}):\n  file: {}\n  now:  {}\nrun `{COMMAND}` and review the diff",
            path.display(),
            first + 1,
            have.lines().nth(first).unwrap_or("<end of file>"),
            want.lines().nth(first).unwrap_or("<end of file>"),
        );
    }
}

/// Every serial model, every quantity, at least 1000 states; the task maps of the models that
/// declare them.
#[test]
fn the_study_covers_every_serial_model() {
    let s = study();
    let names: Vec<&str> = s.models.iter().map(|m| m.name).collect();
    assert_eq!(
        names,
        [
            "ddarm",
            "panda",
            "planar2",
            "planar2_contact",
            "puma560",
            "ur5",
            "yasukawa",
            "yasukawa_heavy"
        ]
    );
    for m in &s.models {
        assert!(m.by_ratio.len() >= 1000, "{}: too few states", m.name);
        for q in [
            "M", "C q̇", "G", "τ", "L (base)", "N (base)", "W (tip)", "D (tip)", "Φ",
        ] {
            assert!(m.row(q).is_some(), "{}: no row {q}", m.name);
        }
        assert_eq!(
            m.by_ratio.len(),
            STATES,
            "{}: a factorization failed (or too few states)",
            m.name
        );
    }
    let tasks = |name: &str| {
        s.models.iter().find(|m| m.name == name).map_or(0, |m| {
            m.rows.iter().filter(|r| r.quantity.ends_with(" J")).count()
        })
    };
    assert_eq!(
        [
            tasks("panda"),
            tasks("puma560"),
            tasks("ur5"),
            tasks("yasukawa")
        ],
        [1, 1, 2, 2]
    );
    assert_eq!(s.loops.len(), 6);
}

/// Pinned normwise and componentwise bounds (measured: the values in `ACCURACY.md`).
#[test]
fn errors_stay_within_the_pinned_bounds() {
    let s = study();
    // (quantity, normwise bound, componentwise bound)
    let bounds = [
        ("M", 5e-6, 5e-4),
        ("C q̇", 1e-4, 3e-3),
        ("G", 1e-5, 5e-4),
        ("τ", 2e-5, 2e-3),
        ("L (base)", 3e-5, 5e-3),
        ("N (base)", 1e-5, 5e-5),
        ("W (tip)", 5e-6, 1e-3),
        ("D (tip)", 2e-5, 5e-5),
        ("Φ", 5e-6, 1e-3),
        ("ΦᵀΦ − M₃₂ (backward)", 2e-6, 3e-4),
    ];
    for (q, n, c) in bounds {
        let (wn, wc) = worst(&s.models, q);
        assert!(wn <= n, "{q}: normwise {wn:e} > {n:e}");
        assert!(wc <= c, "{q}: componentwise {wc:e} > {c:e}");
        // Not zero: the f32 code really computes in single precision.
        assert!(wn > 1e-9, "{q}: normwise {wn:e}");
    }
    for m in &s.models {
        for r in m.rows.iter().filter(|r| {
            r.quantity.ends_with(" x") || r.quantity.ends_with(" J") || r.quantity.ends_with(" J̇q̇")
        }) {
            assert!(
                r.normwise.max < 1e-4 && r.componentwise.max < 1e-2,
                "{} {}: {:?}",
                m.name,
                r.quantity,
                r
            );
            assert!(r.normwise.p99 <= r.normwise.max && r.normwise.median <= r.normwise.p99);
        }
    }
}

/// The claims of the findings: the factorization's own error is small against `M`'s rounding,
/// so mixed precision gains nothing and exact scaling changes nothing.
#[test]
fn the_remedies_measure_as_the_findings_say() {
    for m in &study().models {
        let c = |q: &str| m.row(q).map(|r| r.componentwise.max).unwrap_or(f64::NAN);
        let (f32_path, kernel, mixed) = (
            c("Φ"),
            c("Φ, f32 kernel on M₆₄ rounded"),
            c("Φ, mixed precision"),
        );
        assert!(kernel <= f32_path, "{}: {kernel:e} > {f32_path:e}", m.name);
        assert!(
            (0.5..2.0).contains(&(mixed / f32_path)),
            "{}: mixed {mixed:e} vs f32 {f32_path:e}",
            m.name
        );
        assert_eq!(
            m.row("Φ").map(|r| (r.normwise, r.componentwise)),
            m.row("Φ, power-of-two scaling")
                .map(|r| (r.normwise, r.componentwise)),
            "{}: scaling changed the rounding",
            m.name
        );
    }
}

/// At 1 kHz the `f32` loops track as the `f64` loops do.
#[test]
fn f32_loops_track_as_f64_loops_do() {
    for l in &study().loops {
        assert!(
            (0.9..1.1).contains(&(l.max32 / l.max64)),
            "{}: max error f32 {:e} vs f64 {:e}",
            l.name,
            l.max32,
            l.max64
        );
        assert!(l.max64 < 2e-2, "{}: f64 tracking {:e}", l.name, l.max64);
        assert!(l.apart > 0.0, "{}: the f32 run equals the f64 run", l.name);
        let bound = if l.name.contains("Fung") { 5e-3 } else { 1e-6 };
        assert!(l.apart < bound, "{}: apart {:e}", l.name, l.apart);
    }
}

/// The `f32` regressors times their `f32` parameter vectors (`π`, `π_b` rounded once from the
/// `f64` maps) on the models that have them: about as accurate as the `f32` `τ` itself
/// (measured, 2026-12-24: normwise ≤ 1.1e-6, componentwise ≤ 1.0e-4).
#[test]
fn regressor_errors_stay_within_the_pinned_bounds() {
    let s = study();
    let with: Vec<&str> = s
        .models
        .iter()
        .filter(|m| m.row("Y π").is_some())
        .map(|m| m.name)
        .collect();
    assert_eq!(with, ["panda", "puma560"]);
    for q in ["Y π", "Y_b π_b", "Y_b π_b (q̇_r ≠ q̇)"] {
        let (wn, wc) = worst(&s.models, q);
        assert!(wn <= 1e-5, "{q}: normwise {wn:e}");
        assert!(wc <= 1e-3, "{q}: componentwise {wc:e}");
        assert!(wn > 1e-9, "{q}: normwise {wn:e}: not single precision?");
    }
    for m in s.models.iter().filter(|m| with.contains(&m.name)) {
        let tau = m.row("τ").map_or(f64::NAN, |r| r.normwise.max);
        for q in ["Y π", "Y_b π_b"] {
            let r = m.row(q).map_or(f64::NAN, |r| r.normwise.max);
            assert!(r <= 5.0 * tau, "{} {q}: {r:e} vs τ {tau:e}", m.name);
        }
    }
}

/// The forward-dynamics rows (`tests/src/accuracy_forward.rs`): on every model, within pinned
/// bounds (about 10× the measured values), and the finding of the section: the residual of
/// the `f32` solve is a few tens of ε₃₂, and the worst-conditioned `M` loses far less than
/// `κ(M) ε₃₂` (the error follows the rounding of `M` and the bias, not `κ(M)`).
#[test]
fn forward_dynamics_rows_stay_within_the_pinned_bounds() {
    let s = study();
    // (quantity, normwise bound, componentwise bound)
    let bounds = [
        ("q̈ = FD", 2e-4, 5e-2),
        ("FD residual (backward)", 3e-5, 5e-3),
        ("M⁻¹", 2e-4, 5e-2),
    ];
    for m in &s.models {
        for (q, _, _) in bounds {
            let r = m.row(q).unwrap_or_else(|| panic!("{}: no row {q}", m.name));
            assert!(r.normwise.p99 <= r.normwise.max && r.normwise.median <= r.normwise.p99);
        }
    }
    for (q, n, c) in bounds {
        let (wn, wc) = worst(&s.models, q);
        assert!(wn <= n, "{q}: normwise {wn:e} > {n:e}");
        assert!(wc <= c, "{q}: componentwise {wc:e} > {c:e}");
        assert!(wn > 1e-9, "{q}: normwise {wn:e}");
    }
    let fd = |m: &iqv_tests::accuracy::ModelStudy| m.row("q̈ = FD").map_or(0.0, |r| r.normwise.max);
    let stiff = s
        .models
        .iter()
        .max_by(|a, b| a.kappa.max.total_cmp(&b.kappa.max))
        .expect("models");
    let units = stiff
        .row("q̈ = FD / (κ ε₃₂)")
        .map_or(f64::NAN, |r| r.normwise.max);
    assert!(
        units < 0.1 && fd(stiff) <= 2e-4,
        "{}: κ(M) {:e}, q̈ error {:e} = {units:e} κ ε₃₂",
        stiff.name,
        stiff.kappa.max,
        fd(stiff)
    );
    let residual = worst(&s.models, "FD residual (backward)").0;
    assert!(residual < 100.0 * f64::from(f32::EPSILON), "{residual:e}");
}
