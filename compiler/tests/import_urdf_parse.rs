//! The URDF reader: what does not affect dynamics is skipped, and every error has a position.
#![cfg(feature = "cli")]

use std::path::PathBuf;

use iqv_compiler::urdf::{urdf_to_yaml, ImportError, ImportOptions};

const PLANAR: &str = include_str!("fixtures/urdf/planar2.urdf");
const TEXTURE: &str = include_str!("fixtures/urdf/texture.urdf");
const MALFORMED: &str = include_str!("fixtures/urdf/malformed.urdf");

fn err(urdf: &str) -> ImportError {
    match urdf_to_yaml(urdf, &ImportOptions::default()) {
        Ok(yaml) => panic!("expected an error, got\n{yaml}"),
        Err(e) => e,
    }
}

/// `(line, column, message)` of an error the reader reports.
fn parse_err(urdf: &str) -> (usize, usize, String) {
    match err(urdf) {
        ImportError::Parse {
            line,
            column,
            message,
        } => (line, column, message),
        e => panic!("expected a parse error, got {e:?}"),
    }
}

#[test]
fn textures_visuals_limits_gazebo_and_transmissions_do_not_matter() {
    let opts = ImportOptions::default();
    let plain = urdf_to_yaml(PLANAR, &opts).unwrap();
    let decorated = urdf_to_yaml(TEXTURE, &opts).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(decorated, plain);
}

#[test]
fn a_missing_attribute_names_its_line_and_column() {
    let (line, column, message) = parse_err(MALFORMED);
    assert_eq!((line, column), (13, 7), "{message}");
    assert!(
        message.contains("`<mass>`") && message.contains("`value`"),
        "{message}"
    );
    let shown = err(MALFORMED).to_string();
    assert!(shown.contains("line 13, column 7"), "{shown}");
}

/// A one-joint robot with `joint` as the joint element's content and attributes.
fn one_joint(joint_attrs: &str, joint_body: &str) -> String {
    format!(
        "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"><inertial><mass value=\"1\"/>\
         <inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>\n\
         <joint {joint_attrs}>\n{joint_body}\n</joint>\n</robot>\n"
    )
}

#[test]
fn malformed_joints_are_located() {
    let body = "<parent link=\"a\"/><child link=\"b\"/>";
    let cases = [
        (
            one_joint("name=\"j\" type=\"hinge\"", body),
            4,
            1,
            "`hinge`",
        ),
        (one_joint("type=\"revolute\"", body), 4, 1, "`name`"),
        (
            one_joint("name=\"j\" type=\"revolute\"", "<child link=\"b\"/>"),
            4,
            1,
            "no `<parent>`",
        ),
        (
            one_joint(
                "name=\"j\" type=\"revolute\"",
                &format!("{body}<axis xyz=\"0 1\"/>"),
            ),
            5,
            36,
            "three numbers",
        ),
        (
            one_joint(
                "name=\"j\" type=\"revolute\"",
                &format!("{body}<origin xyz=\"0 x 0\"/>"),
            ),
            5,
            36,
            "not a number: `x`",
        ),
        (
            one_joint(
                "name=\"j\" type=\"revolute\"",
                &format!("{body}<child link=\"b\"/>"),
            ),
            5,
            36,
            "a second `<child>`",
        ),
    ];
    for (urdf, line, column, needle) in cases {
        let (l, c, message) = parse_err(&urdf);
        assert_eq!((l, c), (line, column), "{message}\n{urdf}");
        assert!(message.contains(needle), "{message} lacks {needle}");
    }
    let (l, c, message) = parse_err("<!-- x -->\n<model name=\"r\"/>");
    assert_eq!((l, c), (2, 1));
    assert!(message.contains("not `<robot>`"), "{message}");
    let (l, c, message) = parse_err("<robot name=\"a\"/>\n  <robot name=\"b\"/>");
    assert_eq!((l, c), (2, 3));
    assert!(message.contains("a second `<robot>`"), "{message}");
}

#[test]
fn errors_about_a_link_or_joint_point_at_its_declaration() {
    let twice = PLANAR.replacen(
        "<link name=\"link2\">",
        "<link name=\"link1\"/>\n  <link name=\"link2\">",
        1,
    );
    let line = twice
        .lines()
        .position(|l| l.trim() == "<link name=\"link1\"/>")
        .unwrap()
        + 1;
    let e = err(&twice);
    assert!(
        matches!(e.kind(), ImportError::DuplicateLink(l) if l == "link1"),
        "{e:?}"
    );
    match &e {
        ImportError::At {
            line: l, column, ..
        } => assert_eq!((*l, *column), (line, 3), "{e}"),
        _ => panic!("no position: {e:?}"),
    }
    assert!(
        e.to_string().starts_with(&format!(
            "line {line}, column 3: link `link1` is defined twice"
        )),
        "{e}"
    );
}

/// example-robot-data's robots directory in the Pinocchio cache of `tests/pinocchio/run.sh`
/// (`PIN_CACHE_DIR`, default `target/pinocchio-cache`), if it is there.
fn robot_dir() -> Option<PathBuf> {
    let cache = std::env::var_os("PIN_CACHE_DIR").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/pinocchio-cache"),
        PathBuf::from,
    );
    let lib = cache.join("venv/lib");
    std::fs::read_dir(lib).ok()?.flatten().find_map(|python| {
        let dir = python
            .path()
            .join("site-packages/cmeel.prefix/share/example-robot-data/robots");
        dir.is_dir().then_some(dir)
    })
}

#[test]
fn icub_and_romeo_import_when_the_pinocchio_cache_is_present() {
    let Some(dir) = robot_dir() else {
        println!(
            "note: skipped: no example-robot-data (set PIN_CACHE_DIR to the cache of \
             tests/pinocchio/run.sh)"
        );
        return;
    };
    for (path, dof) in [
        ("icub_description/robots/icub.urdf", 32),
        ("icub_description/robots/icub_reduced.urdf", 29),
        ("romeo_description/urdf/romeo.urdf", 55),
        ("romeo_description/urdf/romeo_small.urdf", 31),
    ] {
        let text = std::fs::read_to_string(dir.join(path)).unwrap();
        let yaml = urdf_to_yaml(&text, &ImportOptions::default())
            .unwrap_or_else(|e| panic!("{path}: {e}"));
        let (model, _) = iqv_compiler::load_model_str(path, &yaml)
            .unwrap_or_else(|e| panic!("{path}: the imported YAML does not load:\n{e}"));
        assert_eq!(model.numeric(None).joints.len(), dof, "{path}");
    }
}

#[test]
fn inertia_noise_below_a_micrometre_is_a_point_mass_and_more_is_an_error() {
    // iCub's `l_ankle_2`: zeros and one product of inertia of 1.4e-20 kg m² for 0.27 kg.
    let with = |ixz: &str| {
        format!(
            "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"><inertial>\
             <mass value=\"0.2675\"/><inertia ixx=\"0\" ixy=\"0\" ixz=\"{ixz}\" iyy=\"0\" \
             iyz=\"0\" izz=\"0\"/></inertial></link>\n<joint name=\"j\" type=\"revolute\">\
             <parent link=\"a\"/><child link=\"b\"/><origin xyz=\"1 0 0\"/></joint>\n</robot>\n"
        )
    };
    let yaml = urdf_to_yaml(&with("1.35525e-20"), &ImportOptions::default()).unwrap();
    assert!(yaml.contains("imported as zero (point masses)"), "{yaml}");
    let (model, _) = iqv_compiler::load_model_str("r.yaml", &yaml).unwrap();
    assert_eq!(model.numeric(None).joints[0].link.mass, 0.2675);
    // 1e-12 kg m² is above 0.2675 kg × (1 µm)²: a real, non-physical tensor.
    let e = err(&with("1e-12"));
    assert!(
        matches!(e.kind(), ImportError::NotPositiveSemiDefinite { .. }),
        "{e:?}"
    );
    assert!(e.to_string().starts_with("line 3, column 1:"), "{e}");
}
