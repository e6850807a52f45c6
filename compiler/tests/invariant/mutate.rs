//! Mutations of the bundled models: each model as is, then renamed to awkward names, with zero
//! masses and inertias, links or bodies dropped, constraints dropped, values scaled by 1e±150,
//! colliding task and output names, a carriage return in the doc, frozen coordinates (constant
//! pivots) and no gravity. Edited through `serde_yaml::Value`, so every mutation stays a
//! well-formed model file and `check` decides whether it is a valid one.

use super::names;
use super::{Case, Rng};
use serde_yaml::{Mapping, Value};
use std::path::Path;

fn key(s: &str) -> Value {
    Value::String(s.to_string())
}

fn get_mut<'a>(v: &'a mut Value, k: &str) -> Option<&'a mut Value> {
    v.as_mapping_mut()?.get_mut(key(k))
}

fn seq_mut<'a>(v: &'a mut Value, k: &str) -> Option<&'a mut Vec<Value>> {
    get_mut(v, k)?.as_sequence_mut()
}

fn names_in(v: &Value, k: &str) -> Vec<String> {
    v.get(k)
        .and_then(Value::as_sequence)
        .map(|s| {
            s.iter()
                .filter_map(|e| e.get("name").and_then(Value::as_str).map(str::to_string))
                .collect()
        })
        .unwrap_or_default()
}

fn keys_of(v: &Value, k: &str) -> Vec<String> {
    v.get(k)
        .and_then(Value::as_mapping)
        .map(|m| {
            m.keys()
                .filter_map(|k| k.as_str().map(str::to_string))
                .collect()
        })
        .unwrap_or_default()
}

/// Replaces the identifier `from` (and `from_dot`, the rate spelling in forces) by `to` in `s`.
fn replace_ident(s: &str, from: &str, to: &str) -> String {
    let mut out = String::new();
    let mut word = String::new();
    let flush = |word: &mut String, out: &mut String| {
        if word == from {
            out.push_str(to);
        } else if word.strip_suffix("_dot") == Some(from) {
            out.push_str(&format!("{to}_dot"));
        } else {
            out.push_str(word);
        }
        word.clear();
    };
    for c in s.chars() {
        if c.is_alphanumeric() || c == '_' {
            word.push(c);
        } else {
            flush(&mut word, &mut out);
            out.push(c);
        }
    }
    flush(&mut word, &mut out);
    out
}

/// Renames an identifier everywhere: string values (names and expressions) and the keys of the
/// named mappings (`parameters`, `tasks`, `outputs`).
fn rename_everywhere(v: &mut Value, from: &str, to: &str, top: bool) {
    match v {
        Value::String(s) => *s = replace_ident(s, from, to),
        Value::Sequence(xs) => xs
            .iter_mut()
            .for_each(|x| rename_everywhere(x, from, to, false)),
        Value::Mapping(m) => {
            for (k, x) in m.iter_mut() {
                let named = top && matches!(k.as_str(), Some("parameters" | "tasks" | "outputs"));
                if named {
                    if let Value::Mapping(inner) = x {
                        let renamed: Mapping = std::mem::take(inner)
                            .into_iter()
                            .map(|(k2, mut v2)| {
                                rename_everywhere(&mut v2, from, to, false);
                                let k2 = match k2.as_str() {
                                    Some(s) if s == from => key(to),
                                    _ => k2,
                                };
                                (k2, v2)
                            })
                            .collect();
                        *inner = renamed;
                        continue;
                    }
                }
                if k.as_str() != Some("name") || !top {
                    rename_everywhere(x, from, to, false);
                }
            }
        }
        _ => {}
    }
}

/// Sets every `key` entry of the mappings in the sequence `list` to `to` (or removes it).
fn set_in_list(v: &mut Value, list: &str, k: &str, to: Option<Value>) {
    if let Some(xs) = seq_mut(v, list) {
        for x in xs.iter_mut().filter_map(Value::as_mapping_mut) {
            match &to {
                Some(t) => {
                    x.insert(key(k), t.clone());
                }
                None => {
                    x.remove(key(k));
                }
            }
        }
    }
}

fn scale_parameters(v: &mut Value, factor: f64) {
    if let Some(Value::Mapping(m)) = get_mut(v, "parameters") {
        for (_, x) in m.iter_mut() {
            if let Some(f) = x.as_f64() {
                *x = Value::from(f * factor);
            }
        }
    }
}

/// Keeps the first `n` joints of a joint model (links, friction entries and tasks follow).
fn truncate_joints(v: &mut Value, n: usize) {
    let joints = names_in(v, "joints");
    if joints.len() <= n {
        return;
    }
    let kept: Vec<String> = joints[..n].to_vec();
    if let Some(js) = seq_mut(v, "joints") {
        js.truncate(n);
    }
    if let Some(ls) = seq_mut(v, "links") {
        ls.retain(|l| {
            l.get("joint")
                .and_then(Value::as_str)
                .is_some_and(|j| kept.iter().any(|k| k == j))
        });
    }
    let last_link = names_in(v, "links").last().cloned();
    if let Some(Value::Mapping(f)) = get_mut(v, "friction") {
        for (_, x) in f.iter_mut() {
            if let Some(s) = x.as_sequence_mut() {
                s.truncate(n);
            }
        }
    }
    if let (Some(Value::Mapping(t)), Some(last)) = (get_mut(v, "tasks"), last_link) {
        for (_, task) in t.iter_mut() {
            if let Some(m) = task.as_mapping_mut() {
                m.insert(key("link"), key(&last));
                m.remove(key("dimension"));
                if let Some(Value::Sequence(cs)) = m.get_mut(key("coordinates")) {
                    cs.retain(|c| {
                        let s = c.as_str().unwrap_or("");
                        joints[n..]
                            .iter()
                            .all(|j| replace_ident(s, j, "\u{0}") == s)
                    });
                }
            }
        }
    }
}

fn text(v: &Value) -> String {
    serde_yaml::to_string(v).expect("a Value serializes")
}

/// Every bundled model and its mutations. Without `uncut`, models with more than four joints are
/// first cut to three (their full text is compiled by `generated/` already, and a 7-DOF model
/// costs rustc about as much as forty small ones); without `full` (the CI setting) each model
/// gets three of its mutations.
pub fn bundled_cases(models_dir: &Path, seed: u64, full: bool, uncut: bool) -> Vec<Case> {
    let mut files: Vec<_> = std::fs::read_dir(models_dir)
        .expect("models/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    files.sort();
    let mut out = Vec::new();
    for (fi, path) in files.iter().enumerate() {
        let file = path.file_name().unwrap().to_string_lossy().into_owned();
        let src = std::fs::read_to_string(path).expect("model readable");
        let mut base: Value = serde_yaml::from_str(&src).expect("bundled model is YAML");
        let mut label = file.clone();
        if !uncut && names_in(&base, "joints").len() > 4 {
            truncate_joints(&mut base, 3);
            label = format!("{file} cut to 3 joints");
        }
        let mut rng = Rng::for_case(seed ^ 0xb0d1ed, fi as u64);
        let mut cases = Vec::new();
        let mut push = |what: &str, v: &Value| {
            cases.push(Case {
                label: format!("{label}: {what}"),
                yaml: text(v),
                compile_baked: true,
            });
        };
        push("as is", &base);
        let mechanism = base.get("coordinates").is_some();
        let tree_closed = !mechanism && base.get("independent").is_some();

        let mut v = base.clone();
        set_in_list(&mut v, "links", "mass", Some(Value::from(0)));
        set_in_list(&mut v, "bodies", "mass", Some(Value::from(0)));
        push("zero masses", &v);

        let mut v = base.clone();
        set_in_list(&mut v, "links", "inertia", None);
        set_in_list(&mut v, "bodies", "inertia", None);
        push("no inertia", &v);

        let mut v = base.clone();
        set_in_list(&mut v, "links", "mass", Some(Value::from(0)));
        set_in_list(&mut v, "links", "inertia", None);
        set_in_list(&mut v, "links", "com", None);
        set_in_list(&mut v, "bodies", "mass", Some(Value::from(0)));
        set_in_list(&mut v, "bodies", "inertia", None);
        set_in_list(&mut v, "bodies", "com", None);
        push("everything massless", &v);

        if let Some(n) = base.get("links").and_then(Value::as_sequence).map(Vec::len) {
            // Massless joints: a link removed from the middle, then every link.
            let mut v = base.clone();
            seq_mut(&mut v, "links").unwrap().remove(n / 2);
            if let Some(Value::Mapping(t)) = get_mut(&mut v, "tasks") {
                t.clear();
            }
            push("middle link dropped (massless joint)", &v);
            let mut v = base.clone();
            seq_mut(&mut v, "links").unwrap().clear();
            if let Some(m) = v.as_mapping_mut() {
                m.remove(key("tasks"));
                m.remove(key("loops"));
            }
            push("all links dropped", &v);
        }
        if let Some(n) = base
            .get("bodies")
            .and_then(Value::as_sequence)
            .map(Vec::len)
        {
            if n > 1 {
                let mut v = base.clone();
                let dropped = names_in(&base, "bodies")[n - 1].clone();
                seq_mut(&mut v, "bodies").unwrap().truncate(n - 1);
                let on = |x: &Value, k: &str| {
                    x.get(k).and_then(|p| p.get("body")).and_then(Value::as_str)
                        == Some(dropped.as_str())
                };
                if let Some(ls) = seq_mut(&mut v, "loops") {
                    ls.retain(|l| !on(l, "a") && !on(l, "b"));
                }
                if let Some(fs) = seq_mut(&mut v, "forces") {
                    fs.retain(|f| f.get("body").and_then(Value::as_str) != Some(dropped.as_str()));
                }
                push("last body dropped", &v);
            }
        }
        if mechanism || tree_closed {
            // No constraints: every coordinate independent.
            let mut v = base.clone();
            let coords = base.get("coordinates").cloned().unwrap_or_else(|| {
                Value::Sequence(
                    names_in(&base, "joints")
                        .into_iter()
                        .map(Value::String)
                        .collect(),
                )
            });
            let m = v.as_mapping_mut().unwrap();
            m.remove(key("constraints"));
            m.remove(key("loops"));
            m.insert(key("independent"), coords);
            push("constraints dropped, all coordinates independent", &v);
        }
        if mechanism {
            // Constant pivots: the first independent coordinate frozen at 0 in every pose, so
            // nothing depends on it and its rows of M are constant.
            let mut v = base.clone();
            if let Some(c) = base
                .get("independent")
                .and_then(|s| s.get(0))
                .and_then(Value::as_str)
            {
                if let Some(bs) = get_mut(&mut v, "bodies") {
                    rename_everywhere(bs, c, "0", false);
                }
                push(&format!("coordinate `{c}` frozen in the poses"), &v);
            }
            let mut v = base.clone();
            let m = v.as_mapping_mut().unwrap();
            let mut outs = Mapping::new();
            outs.insert(key("x"), Value::from(1.5));
            outs.insert(key("x_rate"), Value::from(0));
            outs.insert(key("new"), Value::from("2"));
            m.insert(key("outputs"), Value::Mapping(outs));
            push("outputs `x`, `x_rate`, `new`", &v);
        }
        for (factor, what) in [
            (1e150, "parameters scaled by 1e150"),
            (1e-150, "parameters scaled by 1e-150"),
        ] {
            let mut v = base.clone();
            scale_parameters(&mut v, factor);
            push(what, &v);
        }
        let mut v = base.clone();
        v.as_mapping_mut()
            .unwrap()
            .insert(key("gravity"), serde_yaml::from_str("[0, 0, 0]").unwrap());
        push("no gravity", &v);

        let mut v = base.clone();
        v.as_mapping_mut()
            .unwrap()
            .insert(key("doc"), key("carriage\rreturn, \"quotes\", */ and \\"));
        push("doc with a bare carriage return", &v);

        // Awkward renames: the model, a parameter, a joint or coordinate, a task, an output.
        let model_name = base
            .get("name")
            .and_then(Value::as_str)
            .unwrap_or("m")
            .to_string();
        for _ in 0..2 {
            let to = names::awkward(&mut rng);
            let mut v = base.clone();
            v.as_mapping_mut().unwrap().insert(key("name"), key(&to));
            push(&format!("model renamed `{model_name}` → {to:?}"), &v);
        }
        let mut renames = Vec::new();
        for (what, list) in [
            ("parameter", keys_of(&base, "parameters")),
            ("joint", names_in(&base, "joints")),
            (
                "coordinate",
                base.get("coordinates")
                    .and_then(Value::as_sequence)
                    .map(|s| {
                        s.iter()
                            .filter_map(|x| x.as_str().map(str::to_string))
                            .collect()
                    })
                    .unwrap_or_default(),
            ),
            ("task", keys_of(&base, "tasks")),
            ("output", keys_of(&base, "outputs")),
        ] {
            if !list.is_empty() {
                renames.push((what, rng.pick(&list).clone()));
            }
        }
        for (what, from) in renames {
            let to = names::awkward(&mut rng);
            let mut v = base.clone();
            rename_everywhere(&mut v, &from, &to, true);
            push(&format!("{what} renamed `{from}` → {to:?}"), &v);
        }
        if let Some(first) = keys_of(&base, "tasks").first() {
            // Two tasks whose CamelCase names collide.
            let mut v = base.clone();
            if let Some(Value::Mapping(t)) = get_mut(&mut v, "tasks") {
                let task = t.get(key(first)).cloned().unwrap();
                t.clear();
                t.insert(key("a_1"), task.clone());
                t.insert(key("a1"), task);
            }
            push("tasks `a_1` and `a1`", &v);
        }
        if full {
            out.extend(cases);
        } else {
            // The model as is and three of its mutations, a different three for each model, so
            // that across the bundled models every kind of mutation is compiled.
            let k = cases.len() - 1;
            out.extend(
                cases
                    .into_iter()
                    .enumerate()
                    .filter(|(j, _)| *j == 0 || (j - 1 + k - (3 * fi) % k) % k < 3)
                    .map(|(_, c)| c),
            );
        }
    }
    out
}
