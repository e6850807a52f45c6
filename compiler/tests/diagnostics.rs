//! Every broken fixture gets a diagnostic with a location, a code and (where one exists) a
//! hint; the rendered reports are snapshots so their wording is reviewed like code.

use iqv_compiler::input::{check_str_with, decode};
use iqv_compiler::{load_model_str, Error, Limits};
use std::path::Path;

fn render(name: &str) -> (String, Error) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/broken")
        .join(name);
    // Bytes, not a `&str`: some fixtures are not UTF-8 on purpose. Then everything `iqv check`
    // does: validation and the generation-time checks (E0042-E0047).
    let bytes = std::fs::read(&path).unwrap();
    let file = format!("broken/{name}");
    let limits = Limits::default();
    let err = decode(&file, bytes, &limits)
        .and_then(|source| check_str_with(&file, &source, &Default::default(), &limits).map(|_| ()))
        .expect_err("fixture must fail");
    (err.to_string(), err)
}

/// (fixture, expected code, expected YAML path)
const CASES: &[(&str, &str, &str)] = &[
    ("yaml_syntax.yaml", "E0001", ""),
    ("wrong_type.yaml", "E0002", "links[0].mass"),
    ("unknown_field.yaml", "E0003", "links[0]"),
    ("unknown_variant.yaml", "E0002", "joints[0].type"),
    ("unknown_parameter.yaml", "E0011", "links[1].mass"),
    ("duplicate_names.yaml", "E0020", "joints[1].name"),
    ("missing_joint.yaml", "E0021", "links[0].joint"),
    ("cycle.yaml", "E0022", "joints[0].parent"),
    ("zero_axis.yaml", "E0024", "joints[0].axis"),
    ("non_unit_axis.yaml", "E0025", "joints[0].axis"),
    ("negative_mass.yaml", "E0030", "links[0].mass"),
    ("not_psd.yaml", "E0031", "links[0].inertia"),
    ("triangle.yaml", "E0032", "links[0].inertia"),
    ("expression_syntax.yaml", "E0010", "joints[0].dh.a"),
    ("division_by_zero.yaml", "E0013", "joints[0].dh.a"),
    ("friction_dimension.yaml", "E0040", "friction.viscous"),
    ("vector_dimension.yaml", "E0040", "links[0].com"),
    ("no_placement.yaml", "E0023", "joints[0]"),
    ("unknown_function.yaml", "E0012", "joints[0].dh.a"),
    ("invalid_name.yaml", "E0041", "name"),
    ("task_unknown_link.yaml", "E0060", "tasks.tip.link"),
    ("task_dimension.yaml", "E0061", "tasks.tip.coordinates"),
    (
        "task_orientation_dimension.yaml",
        "E0061",
        "tasks.tip.coordinates",
    ),
    (
        "task_orientation_twice.yaml",
        "E0061",
        "tasks.tip.coordinates[2]",
    ),
    (
        "task_unknown_variable.yaml",
        "E0011",
        "tasks.tip.coordinates[1]",
    ),
    ("task_shadowed_parameter.yaml", "E0062", "parameters.x"),
    ("frame_unknown_link.yaml", "E0063", "frames[0].link"),
    ("frame_duplicate.yaml", "E0020", "frames[1].name"),
    ("mechanism_with_joints.yaml", "E0070", "joints"),
    ("mechanism_independent.yaml", "E0071", "independent[0]"),
    ("mechanism_constraint_count.yaml", "E0072", "constraints"),
    ("loop_unknown_body.yaml", "E0073", "loops[0].b.body"),
    ("loop_bad_axis.yaml", "E0074", "loops[0].axes[0]"),
    ("force_unknown_body.yaml", "E0073", "forces[0].body"),
    ("tree_loop_count.yaml", "E0072", "loops"),
    ("pose_mixed.yaml", "E0075", "bodies[0].pose"),
    ("rotation_step.yaml", "E0075", "bodies[0].pose.rotation[0]"),
    (
        "rotation_not_orthonormal.yaml",
        "E0076",
        "bodies[0].pose.matrix",
    ),
    ("spatial_torque_dimension.yaml", "E0040", "forces[0].torque"),
    ("force_on_ground.yaml", "E0073", "forces[0].body"),
    ("body_duplicate.yaml", "E0020", "bodies[1].name"),
    ("invalid_utf8.yaml", "E0005", ""),
    ("multi_document.yaml", "E0006", ""),
    ("unclosed_bracket.yaml", "E0007", ""),
    ("unclosed_mapping.yaml", "E0007", ""),
    ("non_finite_parameter.yaml", "E0002", "parameters.m1"),
    ("alias_expansion.yaml", "E0009", ""),
    ("deep_nesting.yaml", "E0009", ""),
    ("name_leading_underscore.yaml", "E0041", "name"),
    ("name_keyword_2024.yaml", "E0041", "parameters.gen"),
    ("massless_joint.yaml", "E0042", "joints[1]"),
    ("constraints_singular.yaml", "E0043", "constraints"),
    ("closed_form_no_solution.yaml", "E0044", "constraints"),
    ("too_many_parameters.yaml", "E0046", "parameters"),
    ("task_camel_collision.yaml", "E0080", "tasks.a1"),
    ("output_rate_collision.yaml", "E0080", "outputs.x_rate"),
    ("joint_named_task_variable.yaml", "E0062", "joints[0].name"),
    ("coordinate_named_rate.yaml", "E0082", "coordinates[1]"),
    ("division_by_cancelled_zero.yaml", "E0045", "tasks.tip"),
    ("fold_overflow.yaml", "E0014", "links[0].mass"),
    ("division_identically_zero.yaml", "E0013", "joints[0].dh.a"),
    ("generate_unknown.yaml", "E0100", "generate[1]"),
    ("generate_unknown_frame.yaml", "E0100", "generate[1]"),
    ("mimic_unknown_joint.yaml", "E0027", "joints[1].mimic.joint"),
    ("mimic_cycle.yaml", "E0027", "joints[1].mimic.joint"),
    (
        "mimic_zero_multiplier.yaml",
        "E0028",
        "joints[1].mimic.multiplier",
    ),
    ("mimic_closed_chain.yaml", "E0029", "joints[1].mimic"),
    ("mimic_regressor.yaml", "E0105", "generate[1]"),
    ("floating_without_root.yaml", "E0051", "base"),
    ("floating_closed_chain.yaml", "E0052", "coordinates"),
];

#[test]
fn every_broken_fixture_is_located_and_coded() {
    for (file, code, path) in CASES {
        let (text, err) = render(file);
        let report = &err.reports()[0];
        let d = report
            .diagnostics
            .iter()
            .find(|d| d.code == *code)
            .unwrap_or_else(|| panic!("{file}: no {code} in\n{text}"));
        if !path.is_empty() {
            assert!(
                d.path.contains(path),
                "{file}: path `{}` is not `{path}`",
                d.path
            );
        }
        let loc = d
            .location
            .as_ref()
            .unwrap_or_else(|| panic!("{file}: no location"));
        assert!(loc.line >= 1 && loc.column >= 1, "{file}: {loc:?}");
        assert!(
            text.contains(code),
            "{file}: rendered report lacks the code"
        );
        assert!(
            text.contains(&format!("broken/{file}:{}:{}", loc.line, loc.column)),
            "{file}: rendered report lacks file:line:col\n{text}"
        );
        insta::assert_snapshot!(file.trim_end_matches(".yaml"), text);
    }
}

#[test]
fn hints_name_the_fix() {
    let (text, _) = render("unknown_parameter.yaml");
    assert!(
        text.contains("did you mean `m1`?") || text.contains("did you mean `m2`?"),
        "{text}"
    );
    let (text, _) = render("missing_joint.yaml");
    assert!(text.contains("did you mean `shoulder`?"), "{text}");
    let (text, _) = render("mimic_unknown_joint.yaml");
    assert!(text.contains("did you mean `finger_left`?"), "{text}");
    // A cycle of mimic joints is reported once, not once per member.
    let (text, err) = render("mimic_cycle.yaml");
    assert_eq!(err.reports()[0].diagnostics.len(), 1, "{text}");
    assert!(text.contains("q2 → q3 → q2"), "{text}");
    let (text, _) = render("frame_unknown_link.yaml");
    assert!(text.contains("did you mean `forearm`?"), "{text}");
    // A frame named like a link frame is a duplicate too.
    let (text, _) = render("frame_duplicate.yaml");
    assert!(
        text.contains("frame `forearm` is already a link frame"),
        "{text}"
    );
    let (text, _) = render("non_unit_axis.yaml");
    assert!(
        text.contains("normalise it: [0.7071067811865475, 0.7071067811865475, 0]"),
        "{text}"
    );
}

#[test]
fn expression_errors_point_at_the_character() {
    let (_, err) = render("expression_syntax.yaml");
    let d = &err.reports()[0].diagnostics[0];
    let loc = d.location.as_ref().unwrap();
    // `a: "l1 * * 2"` — the second `*` is 5 characters into the string.
    let line = "  - { name: q1, type: revolute, dh: { a: \"l1 * * 2\", alpha: pi/2 } }";
    assert_eq!(loc.line, 4);
    assert_eq!(loc.column, line.find("* 2").unwrap() + 1);
}

#[test]
fn all_errors_of_a_file_are_reported_at_once() {
    let (text, err) = render("several_errors.yaml");
    let codes: Vec<&str> = err.reports()[0]
        .diagnostics
        .iter()
        .map(|d| d.code)
        .collect();
    assert!(
        codes.contains(&"E0011") && codes.contains(&"E0021") && codes.contains(&"E0030"),
        "{codes:?}\n{text}"
    );
    insta::assert_snapshot!("several_errors", text);
}

#[test]
fn debug_prints_the_report_too() {
    // build.rs users see `.unwrap()` output, which is Debug.
    let (text, err) = render("missing_joint.yaml");
    assert_eq!(format!("{err:?}"), text);
}

#[test]
fn triangle_inequality_can_be_downgraded_to_a_warning() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/broken/triangle.yaml");
    let source = std::fs::read_to_string(path).unwrap().replace(
        "name: bad",
        "name: ok\nchecks: { triangle_inequality: warn }",
    );
    let (_, warnings) = load_model_str("t.yaml", &source).expect("a warning only");
    assert_eq!(warnings.diagnostics.len(), 1);
    assert_eq!(warnings.diagnostics[0].code, "E0032");
    assert!(!warnings.has_errors());
}

#[test]
fn the_format_documentation_example_compiles() {
    let doc = include_str!("../../models/README.md");
    let yaml = doc
        .split("```yaml\n")
        .nth(1)
        .and_then(|s| s.split("```").next())
        .expect("a yaml block in models/README.md");
    let g = iqv_compiler::generate_str("models/README.md", yaml, &Default::default())
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(g.dof, 3);
    assert!(g.warnings.diagnostics.is_empty(), "{}", g.warnings.render());
}
