//! Which user names can become which Rust items of the generated module.
//!
//! A model name becomes a module (`pub mod <name>`), a struct (`CamelCase`) and a parameter
//! struct (`<Camel>Params`); a parameter a field; a task an accessor method and a struct
//! `<Camel><Task>`; an output two methods (`<name>`, `<name>_rate`). Generated code is
//! `include!`d into crates of any edition, so a name must be an identifier in all of them
//! (raw identifiers do not exist in 2015), must not be one of the names the module itself
//! imports or defines, and must stay distinct from its siblings after case conversion and
//! suffixing. Every rule is here, so that the checks in `lower` and the emitter agree.

/// Keywords of editions 2015–2024: strict (`async`, `await`, `dyn` from 2018) and reserved
/// (`try` from 2018, `gen` from 2024). Weak keywords (`union`, `raw`, `safe`, `macro_rules`)
/// are identifiers wherever the generated code puts a user name, so they are allowed.
pub const KEYWORDS: [&str; 53] = [
    "as", "break", "const", "continue", "crate", "else", "enum", "extern", "false", "fn", "for",
    "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return",
    "self", "Self", "static", "struct", "super", "trait", "true", "type", "unsafe", "use", "where",
    "while", "async", "await", "dyn", "abstract", "become", "box", "do", "final", "macro",
    "override", "priv", "typeof", "unsized", "virtual", "yield", "try", "gen", "_",
];

/// Crate names a module of the same name would shadow or make ambiguous where the module is
/// declared (`iqv_runtime::include_mechanism!(name)` sits next to these paths).
pub const RESERVED_MODULES: [&str; 7] = [
    "core",
    "std",
    "alloc",
    "proc_macro",
    "test",
    "iqv_runtime",
    "iqv_models",
];

/// Everything `::iqv_runtime::codegen::*` exports, and the prelude types and traits the
/// generated code uses. A struct of the generated module with one of these names would shadow
/// them (a struct with named fields lives in the type namespace only, so `Ok`, `Some`, ... do
/// not clash with the variants the code calls).
pub const SHADOWED: [&str; 50] = [
    "Constraints",
    "ReducedDynamics",
    "ReducedMap",
    "SingularConfiguration",
    "Factorizations",
    "Ldlt",
    "NotPositiveDefinite",
    "ForwardDynamics",
    "FrameKinematics",
    "TaskMap",
    "UnknownFrame",
    "link_from_standard",
    "reproduces",
    "reproduces_f32",
    "NonPhysicalKind",
    "NonPhysicalParameters",
    "BaseRegressor",
    "StandardRegressor",
    "rotation_vector",
    "abs",
    "acos",
    "asin",
    "atan2",
    "cos",
    "exp",
    "ln",
    "mul_add",
    "powf",
    "sign",
    "sin",
    "sin_cos",
    "sin_cos_n",
    "sqrt",
    "tan",
    "tanh",
    "CoriolisMatrix",
    "Dynamics",
    "MassMatrixDot",
    "Mechanism",
    "FloatingBase",
    "SMatrix",
    "SVector",
    "Default",
    "Clone",
    "Copy",
    "Debug",
    "PartialEq",
    "Result",
    "Option",
    "Self",
];

/// Methods every generated model type has, inherent (`new`, `params`, `set_params`,
/// `with_params`) or from the runtime traits it implements (including their provided methods):
/// a task accessor or output method of the same name would clash or shadow them.
pub const MODEL_METHODS: [&str; 64] = [
    "new",
    "params",
    "set_params",
    "with_params",
    "clone",
    "default",
    "eq",
    "coriolis_matrix",
    "coriolis_matrix_into",
    "coriolis_vector",
    "coriolis_vector_into",
    "friction",
    "friction_into",
    "gravity",
    "gravity_into",
    "inverse_dynamics",
    "inverse_dynamics_into",
    "joint_space_terms_into",
    "kinetic_energy",
    "mass_matrix",
    "mass_matrix_dot",
    "mass_matrix_dot_into",
    "mass_matrix_into",
    // Inherent, from the forward dynamics' `LᵀDL` factors.
    "inverse_mass_matrix_into",
    "potential_energy",
    "total_energy",
    "cholesky_upper_dot_into",
    "cholesky_upper_into",
    "ldlt_from_base_dot_into",
    "ldlt_from_base_into",
    "ldlt_from_tip_dot_into",
    "ldlt_from_tip_into",
    "frame_index",
    "frame_jacobian_into",
    "frame_pose_into",
    "applied_forces",
    "applied_forces_into",
    "closed_form_candidates",
    "constraint",
    "constraint_bias",
    "constraint_bias_into",
    "constraint_forces",
    "constraint_into",
    "constraint_jacobian",
    "constraint_jacobian_into",
    "first_bad_pivot",
    "forward_dynamics",
    "forward_dynamics_into",
    "project_velocity",
    "reduced_dynamics_composed",
    "reduced_dynamics_into",
    "reduced_map_dot_into",
    "reduced_map_into",
    "standard_parameters",
    "standard_regressor",
    "standard_regressor_into",
    "base_parameters",
    "base_regressor",
    "base_regressor_into",
    "base_parameters_of",
    "with_standard_parameters",
    "from_standard_parameters",
    "coriolis_gravity_regressor_into",
    "energy_regressor",
];

/// `snake_case` → `CamelCase` (the rule the emitter uses for struct names).
pub fn camel(name: &str) -> String {
    name.split('_')
        .filter(|s| !s.is_empty())
        .map(|s| {
            let mut c = s.chars();
            c.next()
                .map(|f| f.to_ascii_uppercase().to_string() + c.as_str())
                .unwrap_or_default()
        })
        .collect()
}

/// Why `s` is not a lowercase identifier usable in every edition, if it is not: ASCII, a
/// lowercase letter first, then lowercase letters, digits and `_`, not a keyword.
pub fn snake_problem(s: &str) -> Option<String> {
    let Some(first) = s.chars().next() else {
        return Some("it is empty".to_string());
    };
    if !first.is_ascii_lowercase() {
        return Some(format!(
            "it starts with `{first}`, not a lowercase ASCII letter"
        ));
    }
    if let Some(c) = s
        .chars()
        .find(|c| !(c.is_ascii_lowercase() || c.is_ascii_digit() || *c == '_'))
    {
        return Some(format!(
            "`{}` is not a lowercase ASCII letter, digit or `_`",
            c.escape_debug()
        ));
    }
    if KEYWORDS.contains(&s) {
        return Some("it is a Rust keyword (in some edition 2015–2024)".to_string());
    }
    None
}

/// Why `s` cannot be a model (module) name, if it cannot.
pub fn module_problem(s: &str) -> Option<String> {
    if let Some(p) = snake_problem(s) {
        return Some(p);
    }
    if RESERVED_MODULES.contains(&s) {
        return Some(format!("a module `{s}` would shadow the crate `{s}`"));
    }
    let ty = camel(s);
    for t in [ty.clone(), format!("{ty}Params")] {
        if SHADOWED.contains(&t.as_str()) {
            return Some(format!(
                "its struct `{t}` would shadow `{t}`, which the generated code uses"
            ));
        }
    }
    None
}

/// A usable name close to `s`: lowercased, other characters as `_`, leading `_`/digits
/// behind a letter, keywords with a trailing `_`, and distinct from every name in `taken`
/// (`taken` decides collisions; it may compare converted forms).
pub fn suggest(s: &str, taken: &dyn Fn(&str) -> bool) -> String {
    let mut base: String = s
        .chars()
        .map(|c| {
            let c = c.to_ascii_lowercase();
            if c.is_ascii_lowercase() || c.is_ascii_digit() {
                c
            } else {
                '_'
            }
        })
        .collect();
    let trimmed = base.trim_start_matches('_');
    base = if trimmed.starts_with(|c: char| c.is_ascii_lowercase()) {
        trimmed.to_string()
    } else {
        format!("n{trimmed}")
    };
    if base.len() > 1 && base.ends_with('_') && !KEYWORDS.contains(&base.trim_end_matches('_')) {
        base = base.trim_end_matches('_').to_string();
    }
    let ok = |c: &str| module_problem(c).is_none() && !MODEL_METHODS.contains(&c) && !taken(c);
    if ok(&base) {
        return base;
    }
    if ok(&format!("{base}_")) && KEYWORDS.contains(&base.as_str()) {
        return format!("{base}_");
    }
    (2..)
        .map(|k| format!("{base}_{k}"))
        .find(|c| ok(c))
        .expect("an unbounded sequence has a free name")
}

/// Doc text safe for a `#[doc = "…"]` that prettyplease prints as `///` lines: CRLF and bare CR
/// become line breaks, any other control character (tab excepted) its `\u{…}` escape.
pub fn doc_lines(text: &str) -> Vec<String> {
    let text = text.replace("\r\n", "\n").replace('\r', "\n");
    text.split('\n')
        .map(|l| {
            l.chars()
                .map(|c| {
                    if c.is_control() && c != '\t' {
                        c.escape_unicode().to_string()
                    } else {
                        c.to_string()
                    }
                })
                .collect()
        })
        .collect()
}

/// `text` on one line (for the header comment and single-line docs).
pub fn one_line(text: &str) -> String {
    doc_lines(text).join(" ")
}

/// Reports (E0080) task and output names whose generated items clash: a method the model type
/// already has (`new`, trait methods), two methods of one name (`x_rate` next to the rate of
/// output `x`), two structs of one name after case conversion (tasks `a_1` and `a1`), or a task
/// struct that is the model's or the parameter struct (task `params`) or a name the generated
/// code uses (`Result`, `SVector`, ...). Names that are not identifiers are reported elsewhere.
pub(super) fn check_items(cx: &mut super::Ctx<'_>, f: &crate::parse::ast::ModelFile) {
    use crate::diag::Diagnostic;
    let ty = camel(&f.name);
    let params_ty = format!("{ty}Params");
    // (method, what defines it, YAML path)
    let mut methods: Vec<(String, String, String)> = Vec::new();
    let mut structs: Vec<(String, String, String)> = Vec::new();
    for (name, _) in &f.tasks.0 {
        if snake_problem(name).is_some() {
            continue;
        }
        let path = format!("tasks.{name}");
        methods.push((name.clone(), format!("task `{name}`"), path.clone()));
        structs.push((
            format!("{ty}{}", camel(name)),
            format!("task `{name}`"),
            path,
        ));
    }
    for (name, _) in &f.outputs.0 {
        if snake_problem(name).is_some() {
            continue;
        }
        let path = format!("outputs.{name}");
        methods.push((name.clone(), format!("output `{name}`"), path.clone()));
        methods.push((
            format!("{name}_rate"),
            format!("the rate of output `{name}`"),
            path,
        ));
    }
    let all_methods: Vec<String> = methods.iter().map(|m| m.0.clone()).collect();
    let all_structs: Vec<String> = structs.iter().map(|m| m.0.clone()).collect();
    let user = |path: &str| path.split_once('.').map_or(path, |p| p.1).to_string();
    let report =
        |cx: &mut super::Ctx<'_>, path: &str, msg: String, taken: &dyn Fn(&str) -> bool| {
            let hint = suggest(&user(path), taken);
            let loc = cx.locator.key(cx.source, path);
            cx.report(
                Diagnostic::error("E0080", msg)
                    .at(path)
                    .located(loc)
                    .label("name clash in the generated code")
                    .help(format!("rename it, e.g. `{hint}`")),
            );
        };
    let method_taken = |c: &str| {
        let rate = format!("{c}_rate");
        MODEL_METHODS.contains(&c)
            || all_methods
                .iter()
                .any(|m| m == c || *m == rate || format!("{m}_rate") == c)
            || all_structs.contains(&format!("{ty}{}", camel(c)))
    };
    for (i, (m, what, path)) in methods.iter().enumerate() {
        if MODEL_METHODS.contains(&m.as_str()) {
            report(
                cx,
                path,
                format!(
                    "{what} would define the method `{m}`, which every generated model already has"
                ),
                &method_taken,
            );
        } else if let Some((_, other, _)) = methods[..i].iter().find(|o| &o.0 == m) {
            report(
                cx,
                path,
                format!("{what} would define the method `{m}`, as does {other}"),
                &method_taken,
            );
        }
    }
    for (i, (s, what, path)) in structs.iter().enumerate() {
        let clash = if *s == ty {
            Some("the model's struct".to_string())
        } else if *s == params_ty {
            Some("the model's parameter struct".to_string())
        } else if SHADOWED.contains(&s.as_str()) {
            Some("a name the generated code uses".to_string())
        } else {
            structs[..i].iter().find(|o| &o.0 == s).map(|o| o.1.clone())
        };
        if let Some(other) = clash {
            report(
                cx,
                path,
                format!("{what} would define the struct `{s}`, the same name as {other}"),
                &method_taken,
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keywords_and_leading_characters_are_rejected() {
        for k in KEYWORDS {
            assert!(snake_problem(k).is_some(), "{k}");
        }
        for bad in ["_1", "__", "_a", "1a", "A", "aé", "a-b", "", "gen", "try"] {
            assert!(snake_problem(bad).is_some(), "{bad}");
        }
        for good in ["a", "a_1", "a1", "union", "raw", "m__1"] {
            assert_eq!(snake_problem(good), None, "{good}");
        }
    }

    #[test]
    fn module_names_that_shadow_crates_or_the_facade_are_rejected() {
        for bad in [
            "iqv_runtime",
            "core",
            "std",
            "s_matrix",
            "ldlt",
            "self_",
            "dynamics",
        ] {
            assert!(module_problem(bad).is_some(), "{bad}");
        }
        assert_eq!(module_problem("my_arm"), None);
    }

    #[test]
    fn suggestions_are_usable_and_free() {
        let none = |_: &str| false;
        for s in [
            "_1",
            "__",
            "gen",
            "Arm",
            "a-b",
            "ü",
            "iqv_runtime",
            "new",
            "1",
        ] {
            let t = suggest(s, &none);
            assert!(module_problem(&t).is_none(), "{s} -> {t}");
            assert!(!MODEL_METHODS.contains(&t.as_str()), "{s} -> {t}");
        }
        assert_eq!(suggest("gen", &none), "gen_");
        let taken = |c: &str| camel(c) == "A1";
        assert_eq!(suggest("a1", &taken), "a1_2");
    }

    #[test]
    fn docs_never_carry_control_characters() {
        let lines = doc_lines("a\rb\r\nc\nd\u{0}e\u{1b}");
        assert_eq!(lines[..3], ["a", "b", "c"]);
        assert!(lines.iter().all(|l| !l.chars().any(|c| c.is_control())));
    }
}
