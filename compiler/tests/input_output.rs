//! Input and output hardening (issue 11): output files through an exclusive random temporary
//! file, duplicate module names, input size and alias-expansion limits, and the parse
//! diagnostics (invalid UTF-8, several documents, unclosed brackets, non-finite parameters),
//! each as a regression case and a property over its class. Seeds are fixed.

use iqv_compiler::input::{load_model_bytes, load_model_str_with};
use iqv_compiler::output::{check_unique_modules, Planned};
use iqv_compiler::{write_if_changed, Error, Limits};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use std::path::{Path, PathBuf};

fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(0x11_0a_0b),
        failure_persistence: None,
        ..Config::default()
    }
}

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn temp_files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    v.sort();
    v
}

fn bundled() -> Vec<(String, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models");
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (format!("models/{name}"), std::fs::read(&p).unwrap())
        })
        .collect();
    v.sort();
    v
}

/// The single diagnostic of a failed load.
fn only_error(
    r: Result<(iqv_compiler::model::Model, iqv_compiler::Report), Error>,
) -> (String, iqv_compiler::Diagnostic) {
    let e = r.expect_err("must fail");
    let report = &e.reports()[0];
    (e.to_string(), report.diagnostics[0].clone())
}

// ---------------------------------------------------------------------------------------------
// Output files.

#[cfg(unix)]
#[test]
fn planted_symlinks_at_temp_names_are_not_followed() {
    let dir = scratch("io_symlinks");
    let victim = dir.join("victim.txt");
    std::fs::write(&victim, b"precious").unwrap();
    // The old predictable name, and many names of the new shape (random part of 6 characters
    // from tempfile's alphabet): none of them may be written through.
    let mut planted = vec![format!(".arm.rs.{}.tmp", std::process::id())];
    let alphabet: Vec<char> = ('a'..='z').chain('A'..='Z').chain('0'..='9').collect();
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    for _ in 0..500 {
        let mut s = String::new();
        for _ in 0..6 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            s.push(alphabet[(x % alphabet.len() as u64) as usize]);
        }
        planted.push(format!(".arm.rs.{s}.tmp"));
    }
    for name in &planted {
        std::os::unix::fs::symlink(&victim, dir.join(name)).unwrap();
    }
    let out = dir.join("arm.rs");
    assert!(write_if_changed(&out, b"generated").unwrap());
    assert_eq!(std::fs::read(&victim).unwrap(), b"precious");
    assert_eq!(std::fs::read(&out).unwrap(), b"generated");
    for name in &planted {
        let meta = std::fs::symlink_metadata(dir.join(name)).unwrap();
        assert!(meta.file_type().is_symlink(), "{name} was replaced");
    }
    // Exactly the planted names remain: the real temporary file was renamed away.
    assert_eq!(temp_files(&dir).len(), planted.len());
}

#[cfg(unix)]
#[test]
fn a_symlink_at_the_output_itself_is_replaced_not_followed() {
    let dir = scratch("io_symlink_target");
    let victim = dir.join("victim.txt");
    std::fs::write(&victim, b"precious").unwrap();
    let out = dir.join("arm.rs");
    std::os::unix::fs::symlink(&victim, &out).unwrap();
    assert!(write_if_changed(&out, b"generated").unwrap());
    assert_eq!(std::fs::read(&victim).unwrap(), b"precious");
    assert!(!std::fs::symlink_metadata(&out)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(std::fs::read(&out).unwrap(), b"generated");
}

#[test]
fn a_failed_write_leaves_no_temporary_file() {
    // A directory where the file should be: the rename fails after the bytes are written.
    let dir = scratch("io_failed_write");
    let out = dir.join("arm.rs");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("keep"), b"x").unwrap();
    let e = write_if_changed(&out, b"generated").unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e}");
    assert_eq!(temp_files(&dir), Vec::<String>::new());
    assert!(out.join("keep").exists());
    // A file where the directory should be: nothing is created at all.
    let blocker = dir.join("blocker");
    std::fs::write(&blocker, b"x").unwrap();
    assert!(write_if_changed(&blocker.join("arm.rs"), b"generated").is_err());
    assert_eq!(temp_files(&dir), Vec::<String>::new());
    assert_eq!(std::fs::read(&blocker).unwrap(), b"x");
}

#[cfg(unix)]
#[test]
fn new_files_are_not_private_and_existing_ones_keep_their_mode() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("io_modes");
    let out = dir.join("arm.rs");
    write_if_changed(&out, b"one").unwrap();
    let mode = std::fs::metadata(&out).unwrap().permissions().mode() & 0o777;
    // tempfile's default would be 0o600; a generated file is as readable as `fs::write` makes it.
    assert_ne!(mode & 0o044, 0, "mode {mode:o}");
    std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o640)).unwrap();
    write_if_changed(&out, b"two").unwrap();
    let mode = std::fs::metadata(&out).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o640);
}

proptest! {
    #![proptest_config(config(48))]

    /// Random file names (dots, spaces, unicode) in random nested directories: the bytes land,
    /// a second write is a no-op, and no temporary file is left behind.
    #[test]
    fn write_if_changed_over_random_names(
        dirs in prop::collection::vec("[a-z0-9 ._é-]{1,8}", 0..3),
        name in "[a-zA-Z0-9 ._ü-]{1,12}",
        bytes in prop::collection::vec(any::<u8>(), 0..200),
    ) {
        prop_assume!(name != "." && name != ".." && dirs.iter().all(|d| d != "." && d != ".."));
        let root = scratch("io_prop");
        let mut dir = root.clone();
        for d in &dirs {
            dir = dir.join(d);
        }
        let path = dir.join(format!("{name}.rs"));
        prop_assert!(write_if_changed(&path, &bytes).unwrap());
        prop_assert_eq!(std::fs::read(&path).unwrap(), bytes.clone());
        prop_assert!(!write_if_changed(&path, &bytes).unwrap());
        let mut other = bytes.clone();
        other.push(b'\n');
        prop_assert!(write_if_changed(&path, &other).unwrap());
        prop_assert_eq!(std::fs::read(&path).unwrap(), other);
        prop_assert_eq!(temp_files(&dir), Vec::<String>::new());
    }
}

// ---------------------------------------------------------------------------------------------
// Duplicate module names.

proptest! {
    #![proptest_config(config(256))]

    /// Random runs of (file, module): an error exactly when two modules name one file (ignoring
    /// case), and then one report per later model that names the earlier file.
    #[test]
    fn duplicate_modules_are_found_and_named(
        models in prop::collection::vec(("[a-c]{1,2}/[a-z]{1,3}\\.yaml", "[aAbB_]{1,2}"), 1..6),
    ) {
        let sources: Vec<String> = models.iter().map(|(_, m)| format!("name: {m}\n")).collect();
        let planned: Vec<Planned<'_>> = models
            .iter()
            .zip(&sources)
            .map(|((file, module), source)| Planned { file, source, module })
            .collect();
        let mut expected = Vec::new();
        for (i, (file, module)) in models.iter().enumerate() {
            if let Some((first, _)) = models[..i]
                .iter()
                .find(|(_, m)| m.to_lowercase() == module.to_lowercase())
            {
                expected.push((file.clone(), first.clone()));
            }
        }
        match check_unique_modules(&planned) {
            Ok(()) => prop_assert!(expected.is_empty()),
            Err(e) => {
                let reports = e.reports();
                prop_assert_eq!(reports.len(), expected.len());
                for (r, (file, first)) in reports.iter().zip(&expected) {
                    prop_assert_eq!(&r.file, file);
                    let d = &r.diagnostics[0];
                    prop_assert_eq!(d.code, "E0090");
                    prop_assert!(d.message.contains(&format!("`{first}`")), "{}", d.message);
                    let loc = d.location.as_ref().expect("located at `name`");
                    prop_assert_eq!((loc.line, loc.column), (1, 7));
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Input size.

#[test]
fn input_over_the_size_limit_is_refused_with_the_number() {
    let limits = Limits {
        max_input_bytes: 100,
        ..Limits::default()
    };
    let (_, ok) = &bundled()[0];
    let (text, d) = only_error(load_model_bytes("big.yaml", ok.clone(), &limits));
    assert_eq!(d.code, "E0008");
    assert!(
        text.contains("100 bytes") && text.contains("--max-input-bytes"),
        "{text}"
    );
    // Exactly at the limit is fine (as far as size goes).
    let at = Limits {
        max_input_bytes: ok.len() as u64,
        ..Limits::default()
    };
    assert!(load_model_bytes("ok.yaml", ok.clone(), &at).is_ok());
    let text = String::from_utf8(ok.clone()).unwrap();
    let (_, d) = only_error(load_model_str_with("big.yaml", &text, &limits));
    assert_eq!(d.code, "E0008");
}

// ---------------------------------------------------------------------------------------------
// Alias expansion.

/// A random tree of flow sequences with anchors and aliases (`&aN`/`*aN` to earlier anchors
/// only), rendered as YAML, and its expanded size computed independently of the scanner.
#[derive(Clone, Debug)]
enum Node {
    Scalar(String),
    Seq(Vec<Node>),
    Alias(usize),
}

/// Renders `nodes` as sequence items; `anchors[k]` is the expanded size of anchor `a{k}` once
/// its sequence is complete (`None` while it is open: an alias may not point into itself).
fn render_nodes(nodes: &[Node], anchors: &mut Vec<Option<u64>>, out: &mut String) -> u64 {
    let mut size = 0u64;
    for (i, n) in nodes.iter().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        size += render_node(n, anchors, out);
    }
    size
}

fn render_node(n: &Node, anchors: &mut Vec<Option<u64>>, out: &mut String) -> u64 {
    match n {
        Node::Scalar(s) => {
            out.push_str(s);
            1 + s.len() as u64
        }
        Node::Alias(k) => {
            let done: Vec<(usize, u64)> = anchors
                .iter()
                .enumerate()
                .filter_map(|(i, s)| s.map(|s| (i, s)))
                .collect();
            if done.is_empty() {
                out.push('0');
                return 2;
            }
            let (id, size) = done[k % done.len()];
            out.push_str(&format!("*a{id}"));
            size
        }
        Node::Seq(items) => {
            let id = anchors.len();
            anchors.push(None);
            out.push_str(&format!("&a{id} ["));
            let size = 1 + render_nodes(items, anchors, out);
            out.push(']');
            anchors[id] = Some(size);
            size
        }
    }
}

fn node() -> impl Strategy<Value = Node> {
    let leaf = prop_oneof![
        "[a-z0-9]{1,6}".prop_map(Node::Scalar),
        (0usize..16).prop_map(Node::Alias),
        (0usize..16).prop_map(Node::Alias),
    ];
    leaf.prop_recursive(4, 64, 12, |inner| {
        prop::collection::vec(inner, 0..12).prop_map(Node::Seq)
    })
}

proptest! {
    #![proptest_config(config(256))]

    /// Expansions around a small limit: refused (E0009, located) exactly when the independently
    /// computed expanded size passes it.
    #[test]
    fn alias_expansion_is_refused_exactly_above_the_limit(
        nodes in prop::collection::vec(node(), 1..8),
        limit in 50u64..3000,
    ) {
        let mut anchors = Vec::new();
        let mut body = String::new();
        // Document: mapping (1) + key `k` (2) + the sequence (1) + its items.
        let size = 4 + render_nodes(&nodes, &mut anchors, &mut body);
        let text = format!("k: [{body}]\n");
        let limits = Limits { max_yaml_expansion: limit, ..Limits::default() };
        let got = iqv_compiler::parse::parse_with("t.yaml", &text, &limits);
        let refused = match &got {
            Err(r) => r.diagnostics.iter().any(|d| d.code == "E0009" && d.location.is_some()),
            Ok(_) => false,
        };
        prop_assert_eq!(refused, size > limit, "size {} limit {} text {}", size, limit, text);
    }
}

#[test]
fn deep_nesting_is_refused_in_linear_time() {
    // 100 000 nested `[` (200 KB): libyaml's scanner is quadratic in the depth (about 4 minutes
    // before); the event pass refuses it first.
    let text = format!(
        "name: a\ndoc: {}{}\n",
        "[".repeat(100_000),
        "]".repeat(100_000)
    );
    let t = std::time::Instant::now();
    let (rendered, d) = only_error(iqv_compiler::load_model_str("deep.yaml", &text));
    assert_eq!(d.code, "E0009", "{rendered}");
    assert!(rendered.contains("more than 128"), "{rendered}");
    assert!(t.elapsed().as_secs() < 5, "{:?}", t.elapsed());
}

proptest! {
    #![proptest_config(config(64))]

    /// Random mixes of flow sequences, flow mappings and block sequences nested around the
    /// limit: refused (E0009) exactly when deeper than [`MAX_YAML_DEPTH`] (the top-level mapping
    /// counts as one level).
    #[test]
    fn nesting_is_refused_exactly_above_the_limit(kinds in prop::collection::vec(0u8..3, 100..160)) {
        let mut open = String::new();
        let mut close = String::new();
        let mut block = false;
        for (i, k) in kinds.iter().enumerate() {
            if block {
                // Once in block style, stay there (a block node cannot sit inside a flow one).
                open.push_str(&format!("\n{}- ", " ".repeat(i + 1)));
                continue;
            }
            match k {
                0 => { open.push('['); close.insert(0, ']'); }
                1 => { open.push_str("{a: "); close.insert(0, '}'); }
                _ if close.is_empty() => { block = true; open.push_str(&format!("\n{}- ", " ".repeat(i + 1))); }
                _ => { open.push('['); close.insert(0, ']'); }
            }
        }
        let text = format!("doc: {open}1{close}\n");
        let depth = 1 + kinds.len();
        let got = iqv_compiler::parse::parse("t.yaml", &text);
        let too_deep = matches!(&got, Err(r) if r.diagnostics[0].code == "E0009");
        prop_assert_eq!(too_deep, depth > iqv_compiler::parse::scan::MAX_YAML_DEPTH, "depth {} {:?}", depth, got.err().map(|r| r.render()));
    }
}

#[test]
fn many_collections_on_one_line_cost_linear_time() {
    // The bracket check looked up every collection's first character by counting from the start
    // of its line: quadratic on one long line (900 KB took over two minutes). Linear time makes
    // four times the collections cost about four times as much; quadratic would be sixteen.
    let time = |n: usize| {
        let text = format!("name: a\ndoc: [{}]\n", vec!["[]"; n].join(","));
        (0..2)
            .map(|_| {
                let t = std::time::Instant::now();
                let _ = iqv_compiler::parse::parse("long.yaml", &text);
                t.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min)
    };
    let (small, large) = (time(20_000), time(80_000));
    assert!(large < 10.0 * small, "{small} s -> {large} s");
}

#[test]
fn the_issue_alias_bomb_is_refused_quickly() {
    // 31 KB: an 8000-number row and 5000 aliases to it (40 M scalars; 46 s and 2.2 GB before).
    let row = vec!["1"; 8000].join(",");
    let aliases = vec!["*a"; 5000].join(",");
    let text = format!(
        "name: a\ncoordinates: [x]\nbodies:\n  - name: b\n    mass: 1\n    pose:\n      x: 0\n      matrix: [&a [{row}], {aliases}]\n"
    );
    let t = std::time::Instant::now();
    let (rendered, d) = only_error(iqv_compiler::load_model_str("bomb.yaml", &text));
    assert_eq!(d.code, "E0009", "{rendered}");
    assert_eq!(d.location.as_ref().unwrap().line, 8);
    assert!(t.elapsed().as_secs() < 5, "{:?}", t.elapsed());
}

// ---------------------------------------------------------------------------------------------
// Parse diagnostics over the bundled models.

/// 1-based line and column (characters) of byte `at`.
fn line_col(bytes: &[u8], at: usize) -> (usize, usize) {
    let before = &bytes[..at];
    let line_start = before
        .iter()
        .rposition(|&b| b == b'\n')
        .map_or(0, |i| i + 1);
    let col = String::from_utf8_lossy(&before[line_start..])
        .chars()
        .count()
        + 1;
    (before.iter().filter(|&&b| b == b'\n').count() + 1, col)
}

proptest! {
    #![proptest_config(config(64))]

    /// A byte that cannot start or continue UTF-8 anywhere in a bundled model: E0005 at exactly
    /// that line and column.
    #[test]
    fn invalid_utf8_is_located_at_the_first_bad_byte(
        model in 0usize..64, at in any::<prop::sample::Index>(), bad in prop::sample::select(vec![0x80u8, 0xBF, 0xC0, 0xF8, 0xFF]),
    ) {
        let models = bundled();
        let (name, mut bytes) = models[model % models.len()].clone();
        // Insert at a character boundary so the prefix stays valid.
        let mut i = at.index(bytes.len());
        while i < bytes.len() && (bytes[i] & 0xC0) == 0x80 {
            i += 1;
        }
        bytes.insert(i, bad);
        let (text, d) = only_error(load_model_bytes(&name, bytes.clone(), &Limits::default()));
        prop_assert_eq!(d.code, "E0005");
        let loc = d.location.as_ref().unwrap();
        prop_assert_eq!((loc.line, loc.column), line_col(&bytes, i), "{}", text);
        prop_assert_eq!(loc.start, i);
    }

    /// A second document appended to a bundled model: E0006 at its `---`.
    #[test]
    fn a_second_document_is_located(model in 0usize..64, tail in "[a-z]{0,6}") {
        let models = bundled();
        let (name, mut bytes) = models[model % models.len()].clone();
        if !bytes.ends_with(b"\n") {
            bytes.push(b'\n');
        }
        let line = bytes.iter().filter(|&&b| b == b'\n').count() + 1;
        bytes.extend_from_slice(format!("---\nname: x{tail}\n").as_bytes());
        let (text, d) = only_error(load_model_bytes(&name, bytes, &Limits::default()));
        prop_assert_eq!(d.code, "E0006", "{}", text);
        prop_assert_eq!(d.location.as_ref().unwrap().line, line);
    }

    /// The closing bracket of a flow collection that opens and closes on one line, removed: the
    /// error is an unclosed bracket (E0007) at the opening one or a syntax error, never a type
    /// error.
    #[test]
    fn a_removed_closing_bracket_is_a_syntax_error(model in 0usize..64, pick in any::<prop::sample::Index>()) {
        let models = bundled();
        let (name, bytes) = models[model % models.len()].clone();
        let text = String::from_utf8(bytes).unwrap();
        // (offset of the opening bracket, offset of its closing one) of outermost flow
        // collections outside comments and quotes.
        let mut pairs = Vec::new();
        let mut offset = 0;
        for line in text.split_inclusive('\n') {
            let code = if line.trim_start().starts_with('#') {
                ""
            } else {
                line.split(" #").next().unwrap_or("")
            };
            let mut depth = 0;
            let mut open = 0;
            let mut quote = None;
            for (i, c) in code.char_indices() {
                match (quote, c) {
                    (Some(q), c) if c == q => quote = None,
                    (Some(_), _) => {}
                    (None, '"' | '\'') => quote = Some(c),
                    // A flow collection starts a value (`key: [`, `- {`); other brackets are
                    // prose in a block scalar.
                    (None, '[' | '{')
                        if depth > 0 || code[..i].trim_end().ends_with([':', '-']) =>
                    {
                        if depth == 0 {
                            open = offset + i;
                        }
                        depth += 1;
                    }
                    (None, ']' | '}') if depth > 0 => {
                        depth -= 1;
                        if depth == 0 {
                            pairs.push((open, offset + i));
                        }
                    }
                    _ => {}
                }
            }
            offset += line.len();
        }
        prop_assume!(!pairs.is_empty());
        let (open, close) = pairs[pick.index(pairs.len())];
        let mut broken = text.clone();
        broken.remove(close);
        let (rendered, d) = only_error(iqv_compiler::load_model_str(&name, &broken));
        prop_assert!(d.code == "E0007" || d.code == "E0001", "{}", rendered);
        let loc = d.location.as_ref().unwrap();
        if d.code == "E0007" {
            prop_assert_eq!(loc.start, open, "{}", rendered);
        }
    }

    /// A non-finite value for a random parameter of a bundled model: E0002 at that value.
    #[test]
    fn a_non_finite_parameter_is_located_at_its_value(
        model in 0usize..64, pick in any::<prop::sample::Index>(),
        value in prop::sample::select(vec![".inf", "-.inf", ".nan", ".NaN", "1e999", "-1e400"]),
    ) {
        let models = bundled();
        let (name, bytes) = models[model % models.len()].clone();
        let text = String::from_utf8(bytes).unwrap();
        let Ok((m, _)) = iqv_compiler::load_model_str(&name, &text) else {
            return Err(TestCaseError::fail(format!("{name} must load")));
        };
        prop_assume!(!m.params.is_empty());
        // Parameters are written one per line as `  name: value` in the bundled models.
        let lines: Vec<&str> = text.lines().collect();
        let start = lines.iter().position(|l| l.starts_with("parameters:"));
        prop_assume!(start.is_some());
        let start = start.unwrap();
        let param_lines: Vec<usize> = (start + 1..lines.len())
            .take_while(|&i| lines[i].starts_with("  ") || lines[i].trim().is_empty() || lines[i].trim_start().starts_with('#'))
            .filter(|&i| lines[i].starts_with("  ") && !lines[i].trim_start().starts_with('#') && lines[i].contains(':'))
            .collect();
        prop_assume!(!param_lines.is_empty());
        let i = param_lines[pick.index(param_lines.len())];
        let (key, _) = lines[i].trim().split_once(':').unwrap();
        let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
        out[i] = format!("  {key}: {value}");
        let broken = out.join("\n") + "\n";
        let (rendered, d) = only_error(iqv_compiler::load_model_str(&name, &broken));
        prop_assert_eq!(d.code, "E0002", "{}", rendered);
        prop_assert_eq!(&d.path, &format!("parameters.{key}"));
        let loc = d.location.as_ref().unwrap();
        prop_assert_eq!((loc.line, loc.column), (i + 1, key.len() + 5), "{}", rendered);
    }

    /// Random byte mutations of bundled models: never a panic, and every parse-stage error
    /// (E0001–E0009) carries a location.
    #[test]
    fn mutated_models_never_panic_and_parse_errors_are_located(
        model in 0usize..64,
        edits in prop::collection::vec((any::<prop::sample::Index>(), 0u8..4, prop::sample::select(b"[]{}&*:-#\"'\n \xff\xc3!|>?%".to_vec())), 1..4),
    ) {
        let models = bundled();
        let (name, mut bytes) = models[model % models.len()].clone();
        for (at, op, b) in edits {
            let i = at.index(bytes.len());
            match op {
                0 => bytes.insert(i, b),
                1 => { bytes.remove(i); }
                2 => bytes[i] = b,
                _ => bytes.splice(i..i, b"*x &x ".iter().copied()).for_each(drop),
            }
        }
        let got = std::panic::catch_unwind(|| load_model_bytes(&name, bytes, &Limits::default()));
        let got = got.map_err(|_| TestCaseError::fail(format!("panic on a mutation of {name}")))?;
        if let Err(e) = got {
            for r in e.reports() {
                for d in &r.diagnostics {
                    prop_assert!(!d.code.is_empty());
                    if d.code < "E0010" {
                        prop_assert!(d.location.is_some(), "{} unlocated: {}", d.code, e);
                    }
                }
            }
        }
    }
}
