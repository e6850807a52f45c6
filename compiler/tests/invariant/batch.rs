//! One batch crate per edition that includes every generated file of a run, checked by one
//! `cargo check` (both editions are members of one workspace, so they build in parallel and
//! share the dependency artifacts in one target directory that persists between runs).
//!
//! Each generated file is included the way `iqv_runtime::include_mechanism!` includes it (a
//! `pub mod <model name>` with the lints allowed that the macro allows), inside a wrapper
//! module `uNNNN` per unit that stands for the user's crate root: it also names the runtime crate
//! (`use iqv_runtime::…`), as a crate that calls the macro does, so a model module that shadows
//! `iqv_runtime` is caught. rustc's errors are mapped back to units by file name (`uNNNN.rs`)
//! or, for errors in the wrapper, by line of `lib.rs`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

pub const EDITIONS: [&str; 2] = ["2021", "2024"];

/// One generated file to compile.
#[derive(Clone, Debug)]
pub struct Unit {
    /// The model's module name (`Generated::module`).
    pub module: String,
    pub code: String,
}

/// rustc errors of one unit in one edition.
#[derive(Clone, Debug)]
pub struct UnitErrors {
    pub unit: usize,
    pub edition: &'static str,
    /// `error[E0689]: can't call method …` lines, with the offending line of generated code.
    pub errors: Vec<String>,
}

/// The outcome of checking a batch.
#[derive(Debug, Default)]
pub struct Outcome {
    pub failures: Vec<UnitErrors>,
    /// Errors cargo reported that name no unit (the whole batch failed for another reason).
    pub unattributed: Vec<String>,
    /// Seconds per cargo invocation.
    pub rounds: Vec<f64>,
}

fn write_if_changed(path: &Path, bytes: &[u8]) {
    if std::fs::read(path).is_ok_and(|old| old == bytes) {
        return;
    }
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, bytes).unwrap_or_else(|e| panic!("write {}: {e}", path.display()));
}

/// The workspace root (the compiler crate's parent).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// `$CARGO_TARGET_DIR` or `<workspace>/target`.
pub fn target_root() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join("target"))
}

/// A batch workspace at `dir` whose packages are called `<prefix>-ed2021` and `<prefix>-ed2024`.
#[derive(Debug)]
pub struct Batch {
    pub dir: PathBuf,
    pub prefix: String,
}

impl Batch {
    pub fn new(dir: PathBuf, prefix: &str) -> Batch {
        Batch {
            dir,
            prefix: prefix.to_string(),
        }
    }

    fn unit_file(i: usize) -> String {
        format!("u{i:04}.rs")
    }

    /// Writes the workspace, the unit files and each edition's `lib.rs` (without `excluded`).
    /// Returns, per edition, the `lib.rs` line ranges of each unit.
    fn write(
        &self,
        units: &[Unit],
        excluded: &BTreeMap<&str, Vec<usize>>,
    ) -> BTreeMap<&'static str, Vec<(usize, usize, usize)>> {
        let root = workspace_root();
        let members: Vec<String> = EDITIONS.iter().map(|e| format!("\"ed{e}\"")).collect();
        write_if_changed(
            &self.dir.join("Cargo.toml"),
            format!("# Written by compiler/tests/check_implies_compiles.rs.\n[workspace]\nresolver = \"2\"\nmembers = [{}]\n", members.join(", ")).as_bytes(),
        );
        // The workspace's lock file pins the same dependency versions: cargo drops the entries
        // the batch does not use and keeps the versions of the others (`--locked` would refuse
        // to drop them, so `unlocked_versions` checks the result instead).
        let lock = std::fs::read(root.join("Cargo.lock")).expect("workspace Cargo.lock");
        let copy = self.dir.join("workspace.lock");
        if std::fs::read(&copy).ok().as_deref() != Some(&lock[..])
            || !self.dir.join("Cargo.lock").exists()
        {
            write_if_changed(&self.dir.join("Cargo.lock"), &lock);
            write_if_changed(&copy, &lock);
        }
        let mut spans = BTreeMap::new();
        for ed in EDITIONS {
            let pkg = self.dir.join(format!("ed{ed}"));
            write_if_changed(
                &pkg.join("Cargo.toml"),
                format!(
                    "[package]\nname = \"{}-ed{ed}\"\nversion = \"0.0.0\"\nedition = \"{ed}\"\npublish = false\n\n[lib]\npath = \"src/lib.rs\"\n\n[dependencies]\niqv-runtime = {{ path = {:?} }}\n",
                    self.prefix,
                    root.join("runtime").display().to_string()
                )
                .as_bytes(),
            );
            let mut lib = String::from("// Written by compiler/tests/check_implies_compiles.rs; one wrapper module per unit.\n#![allow(warnings)]\n");
            let mut ranges = Vec::new();
            let skip = excluded.get(ed).cloned().unwrap_or_default();
            for (i, u) in units.iter().enumerate() {
                write_if_changed(&pkg.join("src").join(Self::unit_file(i)), u.code.as_bytes());
                if skip.contains(&i) {
                    continue;
                }
                let first = lib.lines().count() + 1;
                lib.push_str(&format!(
                    "pub mod u{i:04} {{\n    #[allow(clippy::all, clippy::pedantic, clippy::nursery, unused_variables, unused_imports)]\n    #[rustfmt::skip]\n    pub mod {} {{\n        include!(\"{}\");\n    }}\n    #[allow(unused_imports)]\n    use iqv_runtime::Mechanism as _;\n}}\n",
                    u.module,
                    Self::unit_file(i)
                ));
                ranges.push((first, lib.lines().count(), i));
            }
            write_if_changed(&pkg.join("src/lib.rs"), lib.as_bytes());
            // Unit files of an earlier, larger run would only confuse a reader of the directory.
            for i in units.len().. {
                if std::fs::remove_file(pkg.join("src").join(Self::unit_file(i))).is_err() {
                    break;
                }
            }
            spans.insert(ed, ranges);
        }
        spans
    }

    fn cargo(&self) -> (bool, String, f64) {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let t = std::time::Instant::now();
        let out = Command::new(cargo)
            .args([
                "check",
                "--offline",
                "--workspace",
                "--message-format=short",
                "--manifest-path",
            ])
            .arg(self.dir.join("Cargo.toml"))
            .arg("--target-dir")
            .arg(target_root().join("invariant-batch/target"))
            // The outer test run's settings are not the batch's.
            .env_remove("RUSTFLAGS")
            .env_remove("CARGO_ENCODED_RUSTFLAGS")
            .env_remove("CARGO_BUILD_RUSTFLAGS")
            .output()
            .expect("run cargo");
        (
            out.status.success(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
            t.elapsed().as_secs_f64(),
        )
    }

    /// Packages of the batch's lock file whose version the workspace's lock file does not have.
    fn unlocked_versions(&self) -> Vec<String> {
        let pairs = |text: &str| -> Vec<String> {
            let mut out = Vec::new();
            let mut name = None;
            for l in text.lines() {
                if let Some(n) = l.strip_prefix("name = ") {
                    name = Some(n.to_string());
                } else if let (Some(v), Some(n)) = (l.strip_prefix("version = "), name.take()) {
                    out.push(format!("{n} {v}"));
                }
            }
            out
        };
        let ws = pairs(
            &std::fs::read_to_string(workspace_root().join("Cargo.lock")).unwrap_or_default(),
        );
        let batch =
            pairs(&std::fs::read_to_string(self.dir.join("Cargo.lock")).unwrap_or_default());
        batch
            .into_iter()
            .filter(|p| !ws.contains(p) && !p.contains(&self.prefix))
            .collect()
    }

    /// Checks every unit in both editions. A failing unit is excluded and the rest is checked
    /// again (an error can hide others, e.g. resolution errors stop type checking), until the
    /// remaining units compile or a round finds no unit to blame.
    pub fn check(&self, units: &[Unit]) -> Outcome {
        let mut outcome = Outcome::default();
        let mut excluded: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
        for _round in 0..6 {
            let spans = self.write(units, &excluded);
            let (ok, stderr, secs) = self.cargo();
            outcome.rounds.push(secs);
            let unlocked = self.unlocked_versions();
            if !unlocked.is_empty() {
                outcome.unattributed.push(format!(
                    "the batch resolved versions the workspace does not lock: {unlocked:?}"
                ));
                return outcome;
            }
            if ok {
                outcome.unattributed.clear();
                return outcome;
            }
            let (found, unattributed) = self.attribute(&stderr, &spans, units);
            outcome.unattributed = unattributed;
            if found.is_empty() {
                if outcome.unattributed.is_empty() {
                    outcome.unattributed.push(stderr);
                }
                return outcome;
            }
            for f in found {
                excluded.entry(f.edition).or_default().push(f.unit);
                outcome.failures.push(f);
            }
        }
        outcome
            .unattributed
            .push("still failing after 6 rounds of excluding failing units".into());
        outcome
    }

    /// Maps `--message-format=short` lines (`ed2021/src/u0007.rs:12:5: error[E0689]: …`) to units.
    fn attribute(
        &self,
        stderr: &str,
        spans: &BTreeMap<&'static str, Vec<(usize, usize, usize)>>,
        units: &[Unit],
    ) -> (Vec<UnitErrors>, Vec<String>) {
        let mut found: BTreeMap<(&'static str, usize), Vec<String>> = BTreeMap::new();
        let mut unattributed = Vec::new();
        for line in stderr.lines() {
            let Some((loc, msg)) = split_location(line) else {
                if line.starts_with("error")
                    && !line.starts_with("error: could not compile")
                    && !line.contains("previous error")
                {
                    unattributed.push(line.to_string());
                }
                continue;
            };
            if !msg.starts_with("error") {
                continue;
            }
            let (file, line_no) = loc;
            let Some(ed) = EDITIONS
                .iter()
                .copied()
                .find(|e| file.contains(&format!("ed{e}/")))
            else {
                unattributed.push(line.to_string());
                continue;
            };
            let name = Path::new(&file)
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let unit = if let Some(n) = name
                .strip_prefix('u')
                .and_then(|n| n.strip_suffix(".rs"))
                .and_then(|n| n.parse::<usize>().ok())
            {
                Some(n)
            } else if name == "lib.rs" {
                spans[ed]
                    .iter()
                    .find(|(a, b, _)| (*a..=*b).contains(&line_no))
                    .map(|r| r.2)
            } else {
                None
            };
            match unit.filter(|&u| u < units.len()) {
                Some(u) => {
                    let src = if name == "lib.rs" {
                        std::fs::read_to_string(self.dir.join(format!("ed{ed}/src/lib.rs")))
                            .unwrap_or_default()
                    } else {
                        units[u].code.clone()
                    };
                    let code_line = src
                        .lines()
                        .nth(line_no.saturating_sub(1))
                        .unwrap_or("")
                        .trim();
                    let code_line: String = code_line.chars().take(160).collect();
                    found
                        .entry((ed, u))
                        .or_default()
                        .push(format!("{msg}\n        at {name}:{line_no}: {code_line}"));
                }
                None => unattributed.push(line.to_string()),
            }
        }
        let found = found
            .into_iter()
            .map(|((edition, unit), errors)| UnitErrors {
                unit,
                edition,
                errors,
            })
            .collect();
        (found, unattributed)
    }
}

/// `path:line:col: rest` → ((path, line), rest).
fn split_location(line: &str) -> Option<((String, usize), &str)> {
    let rs = line.find(".rs:")?;
    let (path, rest) = line.split_at(rs + 3);
    let mut parts = rest[1..].splitn(3, ':');
    let l = parts.next()?.parse().ok()?;
    let _col: usize = parts.next()?.parse().ok()?;
    let msg = parts.next()?.trim_start();
    Some(((path.to_string(), l), msg))
}
