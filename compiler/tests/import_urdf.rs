//! `import-urdf`: URDF text → model YAML. The YAML must load, and the imported model must be the
//! same mechanism as the URDF: checked against forward kinematics and mass properties computed
//! here, independently of the importer, straight from the URDF (read with urdf-rs).
#![cfg(feature = "cli")]

use std::collections::BTreeMap;

use iqv_compiler::model::{JointKind, Model};
use iqv_compiler::urdf::{urdf_to_yaml, ImportError, ImportOptions, MAX_URDF_DEPTH};

mod urdf_common;
use urdf_common::*;

const PLANAR: &str = include_str!("fixtures/urdf/planar2.urdf");
const ARM3: &str = include_str!("fixtures/urdf/arm3.urdf");
const FLOATING: &str = include_str!("fixtures/urdf/floating.urdf");

#[test]
fn planar_arm_imports_as_written() {
    let (yaml, model) = import(PLANAR, &ImportOptions::default());
    assert_eq!(model.name, "planar_2_link");
    let n = model.numeric(None);
    assert_eq!(names(&n), ["shoulder", "elbow"]);
    assert_eq!(n.joints[0].parent, None);
    assert_eq!(n.joints[1].parent, Some(0));
    assert_eq!(n.joints[0].before.translation, [0.0, 0.0, 0.1]);
    assert_eq!(n.joints[1].before.translation, [1.0, 0.0, 0.0]);
    assert_eq!(n.joints[0].link.name, "link1");
    assert_eq!(n.joints[0].link.mass, 2.0);
    assert_eq!(n.joints[0].link.com, [0.5, 0.0, 0.0]);
    assert_eq!(n.joints[1].link.inertia[2][2], 0.0675);
    assert!(n.joints.iter().all(|j| j.kind == JointKind::Revolute));
    assert_eq!(n.gravity, [0.0, 0.0, -9.81]);
    // Mass properties are tunable parameters.
    let p: Vec<&str> = model.params.iter().map(|p| p.name.as_str()).collect();
    for name in ["m_link1", "cx_link1", "ixx_link1", "iyz_link2"] {
        assert!(p.contains(&name), "{name} missing from {p:?}");
    }
    assert_eq!(model.params.len(), 20);
    assert!(yaml.contains("parent: base\n"), "{yaml}");
    assert!(model.doc.contains("Joint limits") && !model.doc.contains("Continuous"));
    // Deterministic.
    assert_eq!(
        urdf_to_yaml(PLANAR, &ImportOptions::default()).unwrap(),
        yaml
    );

    for q in [[0.0, 0.0], [0.7, -1.9]] {
        let q = BTreeMap::from([("shoulder", q[0]), ("elbow", q[1])]);
        let bodies: &[(&str, &str, &[&str])] =
            &[("shoulder", "link1", &[]), ("elbow", "link2", &[])];
        check_against_urdf(PLANAR, &n, &q, bodies);
    }
}

#[test]
fn model_name_can_be_overridden_and_is_sanitised() {
    let opts = ImportOptions {
        name: Some("My-Arm (v2)".into()),
        ..Default::default()
    };
    let (_, model) = import(PLANAR, &opts);
    assert_eq!(model.name, "my_arm_v2");
    let renamed = PLANAR.replace("Planar 2-Link", "6 DOF");
    let (_, model) = import(&renamed, &ImportOptions::default());
    assert_eq!(model.name, "robot_6_dof");
}

const ARM3_BODIES: &[(&str, &str, &[&str])] = &[
    ("j1", "link1", &[]),
    ("j2", "link2", &["sensor"]),
    ("j3", "link3", &["tool0"]),
    ("aux_joint", "aux", &[]),
];

#[test]
fn arm_with_fixed_joints_matches_the_urdf() {
    let (yaml, model) = import(ARM3, &ImportOptions::default());
    let n = model.numeric(None);
    // Depth first in declaration order; fixed joints are gone.
    assert_eq!(names(&n), ["j1", "j2", "j3", "aux_joint"]);
    let kinds: Vec<JointKind> = n.joints.iter().map(|j| j.kind).collect();
    use JointKind::{Prismatic, Revolute};
    assert_eq!(kinds, [Revolute, Revolute, Prismatic, Revolute]);
    // j1 hangs on `base_link`, which is fixed to the root `world`: on the base.
    assert_eq!(n.joints[0].parent, None);
    // j3 hangs on `sensor`, which is fixed to link2: on link2.
    assert_eq!(n.joints[2].parent, Some(1));
    assert_eq!(n.joints[3].parent, Some(0));
    // The unnormalised URDF axis [0 1 1] is normalised.
    let s = std::f64::consts::FRAC_1_SQRT_2;
    assert_close("j2 axis", &n.joints[1].axis, &[0.0, s, s], 1e-15);

    // Total mass: everything not fixed to the ground (world 100 and base_link 4 are dropped).
    let total: f64 = n.joints.iter().map(|j| j.link.mass).sum();
    assert_close(
        "total mass",
        &[total],
        &[3.0 + 2.0 + 0.5 + 1.0 + 0.2],
        1e-15,
    );

    // link2 and the sensor fixed to it, by hand, in link2 coordinates. The sensor's inertial
    // frame is Rz(0.3) in the sensor frame, which is Ry(π/2) at (0.4, 0, 0.02) in link2: its
    // centre of mass is at (0.43, 0, 0.02), and Ry(π/2) maps the sensor's x, y, z axes to
    // link2's −z, y, x.
    let link2 = &n.joints[1].link;
    assert_eq!(link2.mass, 2.5);
    let c = [(2.0 * 0.2 + 0.5 * 0.43) / 2.5, 0.0, 0.5 * 0.02 / 2.5];
    assert_close("link2 com", &link2.com, &c, 1e-14);
    assert_close(
        "link2 com (decimal)",
        &link2.com,
        &[0.246, 0.0, 0.004],
        1e-14,
    );
    let (sn, cs) = 0.3f64.sin_cos();
    let sensor_xx = 0.001 * cs * cs + 0.002 * sn * sn; // about the sensor's x = link2's −z
    let sensor_yy = 0.001 * sn * sn + 0.002 * cs * cs;
    let sensor_xy = (0.001 - 0.002) * sn * cs;
    let (d1, d2) = ([0.2 - c[0], -c[2]], [0.43 - c[0], 0.02 - c[2]]); // (dx, dz)
    let pa = |a: usize, b: usize| {
        // parallel-axis terms of the two point masses; indices into (x, z)
        let (m1, m2) = (2.0, 0.5);
        if a == b {
            let o = 1 - a;
            m1 * d1[o] * d1[o] + m2 * d2[o] * d2[o]
        } else {
            -(m1 * d1[0] * d1[1] + m2 * d2[0] * d2[1])
        }
    };
    let want = [
        [0.002 + 0.0015 + pa(0, 0), 0.0, pa(0, 1)],
        [
            0.0,
            0.03 + sensor_yy
                + (2.0 * (d1[0].powi(2) + d1[1].powi(2)))
                + 0.5 * (d2[0].powi(2) + d2[1].powi(2)),
            -sensor_xy,
        ],
        [pa(0, 1), -sensor_xy, 0.03 + sensor_xx + pa(1, 1)],
    ];
    assert_close("link2 inertia", &flat(&link2.inertia), &flat(&want), 1e-12);
    assert_close(
        "link2 ixx (decimal)",
        &[link2.inertia[0][0]],
        &[0.00366],
        1e-12,
    );
    assert_close(
        "link2 ixz (decimal)",
        &[link2.inertia[0][2]],
        &[-0.00184],
        1e-12,
    );

    // The massless tool frame adds nothing to link3.
    assert_eq!(n.joints[2].link.mass, 1.0);
    assert_eq!(n.joints[2].link.com, [0.0, 0.0, 0.1]);

    // The composed origin of j3 (Ry(π/2)·Rx(0.3)) is at gimbal lock: recovered canonically.
    let parsed = iqv_compiler::parse::parse("x.yaml", &yaml).unwrap();
    let o = parsed.file.joints[2].origin.as_ref().unwrap();
    let rpy: Vec<f64> = o
        .rpy
        .as_ref()
        .unwrap()
        .iter()
        .map(|e| e.0.parse().unwrap())
        .collect();
    assert_close(
        "j3 rpy",
        &rpy,
        &[0.3, std::f64::consts::FRAC_PI_2, 0.0],
        1e-14,
    );

    // Friction from <dynamics>.
    assert_eq!((n.joints[0].viscous, n.joints[0].coulomb), (0.5, 0.1));
    assert_eq!((n.joints[1].viscous, n.joints[1].coulomb), (0.0, 0.0));
    assert!(model.doc.contains("`sensor` into `link2`"), "{}", model.doc);
    assert!(
        model.doc.contains("Continuous joints are revolute"),
        "{}",
        model.doc
    );

    // Independently: frames and mass properties at several configurations.
    for q in [
        [0.0, 0.0, 0.0, 0.0],
        [0.4, -1.1, 0.15, 0.6],
        [-2.5, 2.0, 0.05, -0.9],
    ] {
        let q = BTreeMap::from([
            ("j1", q[0]),
            ("j2", q[1]),
            ("j3", q[2]),
            ("aux_joint", q[3]),
        ]);
        check_against_urdf(ARM3, &n, &q, ARM3_BODIES);
    }
}

#[test]
fn base_and_tip_select_a_chain() {
    let opts = ImportOptions {
        tip_link: Some("tool0".into()),
        ..Default::default()
    };
    let (_, model) = import(ARM3, &opts);
    let n = model.numeric(None);
    assert_eq!(names(&n), ["j1", "j2", "j3"]);
    assert!(model
        .doc
        .contains("chain from link `world` to link `tool0`"));
    let q = BTreeMap::from([("j1", 0.3), ("j2", 0.8), ("j3", 0.1)]);
    check_against_urdf(ARM3, &n, &q, &ARM3_BODIES[..3]);

    // From link1 up: link1 becomes the ground; frames are relative to it.
    let opts = ImportOptions {
        base_link: Some("link1".into()),
        tip_link: Some("link3".into()),
        ..Default::default()
    };
    let (_, model) = import(ARM3, &opts);
    let n = model.numeric(None);
    assert_eq!(names(&n), ["j2", "j3"]);
    assert_eq!(n.joints[0].parent, None);
    assert_eq!(n.joints[0].link.mass, 2.5);
    // The tool frame is off the chain now, and so is aux.
    let (_, model) = import(
        ARM3,
        &ImportOptions {
            base_link: Some("link1".into()),
            ..Default::default()
        },
    );
    assert_eq!(names(&model.numeric(None)), ["j2", "j3", "aux_joint"]);
}

#[test]
fn errors_name_the_offending_joint_or_link() {
    // A floating joint on the root link: the error points to `--floating`.
    let e = import_err(FLOATING, &ImportOptions::default());
    assert!(
        matches!(e.kind(), ImportError::FloatingJoint { .. }),
        "{e:?}"
    );
    let msg = e.to_string();
    assert!(
        msg.contains("`floating`")
            && msg.contains("`free_base`")
            && msg.contains("--floating")
            && msg.contains("link `body`"),
        "{msg}"
    );
    // Deeper in the tree it is unsupported.
    let deep = ARM3.replace(
        r#"name="j3" type="prismatic""#,
        r#"name="j3" type="floating""#,
    );
    for floating in [false, true] {
        let opts = ImportOptions {
            floating,
            ..Default::default()
        };
        let e = import_err(&deep, &opts);
        assert!(
            matches!(e.kind(), ImportError::UnsupportedJoint { .. }),
            "{e:?}"
        );
    }

    // Leaving the floating joint out with a base link works.
    let (_, model) = import(
        FLOATING,
        &ImportOptions {
            base_link: Some("body".into()),
            ..Default::default()
        },
    );
    assert_eq!(names(&model.numeric(None)), ["arm_joint"]);

    let planar = ARM3.replace(
        r#"name="j3" type="prismatic""#,
        r#"name="j3" type="planar""#,
    );
    let msg = import_err(&planar, &ImportOptions::default()).to_string();
    assert!(msg.contains("`planar`") && msg.contains("`j3`"), "{msg}");

    let msg = import_err(
        ARM3,
        &ImportOptions {
            base_link: Some("link2".into()),
            tip_link: Some("aux".into()),
            ..Default::default()
        },
    )
    .to_string();
    assert!(
        msg.contains("no path") && msg.contains("`link2`") && msg.contains("`aux`"),
        "{msg}"
    );

    let msg = import_err(
        ARM3,
        &ImportOptions {
            tip_link: Some("gripper".into()),
            ..Default::default()
        },
    )
    .to_string();
    assert!(msg.contains("tip link `gripper`"), "{msg}");

    let e = import_err(
        "<robot name=\"r\"><link name=\"a\"></robot>",
        &ImportOptions::default(),
    );
    // Malformed XML is caught by the streaming pre-pass, with its position.
    assert!(
        matches!(e, ImportError::Xml { line: 1, column, .. } if column > 1),
        "{e:?}"
    );
    assert!(
        e.to_string()
            .starts_with("the URDF is not well-formed XML at line 1, column "),
        "{e}"
    );

    let zero_axis = PLANAR.replacen(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 0 0"/>"#, 1);
    let msg = import_err(&zero_axis, &ImportOptions::default()).to_string();
    assert!(
        msg.contains("`shoulder`") && msg.contains("zero axis"),
        "{msg}"
    );

    let unknown = PLANAR.replace(r#"<child link="link2"/>"#, r#"<child link="link9"/>"#);
    let msg = import_err(&unknown, &ImportOptions::default()).to_string();
    assert!(msg.contains("`elbow`") && msg.contains("`link9`"), "{msg}");

    let two_roots = PLANAR.replace(
        "<link name=\"base_link\"/>",
        "<link name=\"base_link\"/><link name=\"stray\"/>",
    );
    let msg = import_err(&two_roots, &ImportOptions::default()).to_string();
    assert!(msg.contains("`base_link`, `stray`"), "{msg}");

    let negative = PLANAR.replace(r#"<mass value="1.25"/>"#, r#"<mass value="-1"/>"#);
    let msg = import_err(&negative, &ImportOptions::default()).to_string();
    assert!(
        msg.contains("`link2`") && msg.contains("negative mass"),
        "{msg}"
    );

    let only_fixed = r#"<robot name="r"><link name="a"/><link name="b"/>
        <joint name="f" type="fixed"><parent link="a"/><child link="b"/></joint></robot>"#;
    let msg = import_err(only_fixed, &ImportOptions::default()).to_string();
    assert!(msg.contains("no revolute"), "{msg}");
}

/// The planar fixture with `elbow` mimicking `shoulder`: `q_elbow = −2 q_shoulder + 0.1`.
fn planar_mimic() -> String {
    PLANAR.replace(
        r#"<limit lower="-2.5""#,
        r#"<mimic joint="shoulder" multiplier="-2" offset="0.1"/><limit lower="-2.5""#,
    )
}

#[test]
fn mimic_joints_become_the_models_mimic_by_default() {
    let urdf = planar_mimic();
    let (yaml, model) = import(&urdf, &ImportOptions::default());
    assert!(
        yaml.contains("mimic: { joint: shoulder, multiplier: -2.0, offset: 0.1 }"),
        "{yaml}"
    );
    // One coordinate; both bodies kept, each still the URDF's link frame at its joint value.
    assert_eq!(model.dof(), 1);
    let n = model.numeric(None);
    assert_eq!(n.joints[1].mimic, Some((0, -2.0, 0.1)));
    assert_eq!(n.joints[0].mimic, None);
    let q = BTreeMap::from([("shoulder", 0.4), ("elbow", -2.0 * 0.4 + 0.1)]);
    check_against_urdf(
        &urdf,
        &n,
        &q,
        &[("shoulder", "link1", &[]), ("elbow", "link2", &[])],
    );
    let notes = iqv_compiler::urdf::import(&urdf, &ImportOptions::default())
        .unwrap()
        .notes;
    assert!(
        notes.iter().any(
            |l| l.starts_with("warning: joint `elbow` mimics joint `shoulder`")
                && l.contains("no coordinate")
                && l.contains("--mimic independent")
        ),
        "{notes:?}"
    );
    assert!(!model.doc.contains("WARNING"), "{}", model.doc);
}

#[test]
fn mimic_independent_keeps_every_joint_a_coordinate_with_a_warning() {
    let opts = ImportOptions {
        mimic: iqv_compiler::urdf::MimicImport::Independent,
        ..ImportOptions::default()
    };
    let urdf = planar_mimic();
    let (yaml, model) = import(&urdf, &opts);
    assert!(!yaml.contains("mimic:"), "{yaml}");
    assert_eq!(model.dof(), 2);
    assert!(
        model.doc.contains(
            "WARNING: joint `elbow` mimics joint `shoulder` in the URDF (multiplier -2, offset \
             0.1); here it is an independent coordinate (--mimic independent)"
        ),
        "{}",
        model.doc
    );
    let notes = iqv_compiler::urdf::import(&urdf, &opts).unwrap().notes;
    assert!(
        notes
            .iter()
            .any(|l| l.contains("independent coordinate (--mimic independent)")),
        "{notes:?}"
    );
}

#[test]
fn a_mimic_joint_whose_master_is_left_out_stays_independent() {
    // With `link1` as the base, `shoulder` is not imported: `elbow` cannot follow it.
    let opts = ImportOptions {
        base_link: Some("link1".into()),
        ..ImportOptions::default()
    };
    let urdf = planar_mimic();
    let (yaml, model) = import(&urdf, &opts);
    assert!(!yaml.contains("mimic:"), "{yaml}");
    assert_eq!(model.dof(), 1);
    assert!(
        model.doc.contains("(its master joint is not imported)"),
        "{}",
        model.doc
    );
}

#[test]
fn awkward_names_and_inertias_still_load() {
    // A link called `base` (reserved in the model), names that need quoting, a link without
    // <inertial>, and an inertia that violates the triangle inequality.
    let urdf = r#"<robot name="odd">
      <link name="world"/>
      <link name="base"/>
      <link name="arm: 1">
        <inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.5" ixy="0" ixz="0" iyz="0"/></inertial>
      </link>
      <joint name="yes" type="continuous"><parent link="world"/><child link="base"/></joint>
      <joint name="j #2" type="revolute"><parent link="base"/><child link="arm: 1"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    </robot>"#;
    let yaml = urdf_to_yaml(urdf, &ImportOptions::default()).unwrap();
    let (model, report) =
        iqv_compiler::load_model_str("x.yaml", &yaml).unwrap_or_else(|e| panic!("{e}\n{yaml}"));
    // The triangle-inequality check is downgraded to a warning, and the doc says why.
    assert!(!report.diagnostics.is_empty() && !report.has_errors());
    assert!(model.doc.contains("triangle inequality"), "{}", model.doc);
    let n = model.numeric(None);
    assert_eq!(names(&n), ["yes", "j #2"]);
    assert_eq!(n.joints[0].link.name, "base_1");
    assert_eq!(n.joints[0].link.mass, 0.0);
    assert_eq!(n.joints[1].link.name, "arm: 1");
    assert_eq!(n.joints[1].parent, Some(0));
    // The URDF default axis is x.
    assert_eq!(n.joints[0].axis, [1.0, 0.0, 0.0]);
    assert!(model.params.iter().any(|p| p.name == "m_arm_1"));
}

/// `PLANAR` with `depth` nested unknown elements inside its first link.
fn nested(depth: usize) -> String {
    let open = "<extra>".repeat(depth);
    let close = "</extra>".repeat(depth);
    let at = PLANAR.find("</link>").expect("a link");
    format!("{}{open}{close}{}", &PLANAR[..at], &PLANAR[at..])
}

/// Runs the import on a thread with a small stack: a stack overflow would abort the process.
fn on_small_stack(text: String) -> Result<String, ImportError> {
    std::thread::Builder::new()
        .stack_size(256 * 1024)
        .spawn(move || urdf_to_yaml(&text, &ImportOptions::default()))
        .unwrap()
        .join()
        .expect("no panic")
}

#[test]
fn deeply_nested_urdf_is_refused_with_its_position() {
    // The issue's case: 30 000 nested unknown elements used to overflow urdf-rs's parser.
    let e = on_small_stack(nested(30_000)).unwrap_err();
    let ImportError::TooDeep {
        line,
        column,
        limit,
    } = e
    else {
        panic!("{e:?}");
    };
    assert_eq!(limit, MAX_URDF_DEPTH);
    let text = nested(30_000);
    let start = text.find("<extra>").unwrap();
    // The element that passes the limit: the robot and link elements count too.
    let depth_of_link = 2;
    let offset = start + "<extra>".len() * (MAX_URDF_DEPTH - depth_of_link);
    let before = &text[..offset];
    assert_eq!(line, before.matches('\n').count() + 1);
    assert_eq!(column, offset - before.rfind('\n').map_or(0, |i| i + 1) + 1);
}

proptest::proptest! {
    #![proptest_config(proptest::test_runner::Config {
        cases: 24,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x0e11),
        failure_persistence: None,
        ..proptest::test_runner::Config::default()
    })]

    /// Nesting around the limit, on a small stack: at or below it the URDF imports as without
    /// the extra elements, above it the error names the limit; never a crash.
    #[test]
    fn nesting_around_the_limit_never_crashes(extra in 0usize..(2 * MAX_URDF_DEPTH)) {
        let total = extra + 2;
        match on_small_stack(nested(extra)) {
            Ok(yaml) => {
                proptest::prop_assert!(total <= MAX_URDF_DEPTH);
                let plain = urdf_to_yaml(PLANAR, &ImportOptions::default()).unwrap();
                proptest::prop_assert_eq!(yaml, plain);
            }
            Err(ImportError::TooDeep { limit, .. }) => {
                proptest::prop_assert!(total > MAX_URDF_DEPTH);
                proptest::prop_assert_eq!(limit, MAX_URDF_DEPTH);
            }
            Err(e) => proptest::prop_assert!(false, "{e:?}"),
        }
    }

    /// Truncated or spliced URDF text: an error (with a position when the XML is malformed),
    /// never a crash.
    #[test]
    fn damaged_urdf_never_crashes(cut in 0usize..4000, junk in "[<>/a-z\"= ]{0,12}") {
        let text = ARM3;
        let mut cut = cut.min(text.len());
        while !text.is_char_boundary(cut) {
            cut -= 1;
        }
        let damaged = format!("{}{junk}{}", &text[..cut], &text[cut..][..(text.len() - cut) / 2]);
        if let Err(ImportError::Xml { line, column, .. }) = on_small_stack(damaged) {
            proptest::prop_assert!(line >= 1 && column >= 1);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Named frames.

const UR5: &str = include_str!("fixtures/urdf/ur5_robot.urdf");

/// Every URDF link that is not a joint's link and not the root is a named frame of the import,
/// at the URDF pose of that link (its carrying link's pose composed with the frame origin, by
/// the forward kinematics of this file) at random joint values.
fn frames_match_the_urdf(urdf: &str, model: &Model, expected: &[&str]) {
    let robot = urdf_rs::read_from_string(urdf).unwrap();
    let n = model.numeric(None);
    let got: Vec<&str> = n.frames.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(got, expected);
    let mut seed = 0x5eed_u64;
    for _ in 0..20 {
        let mut q = BTreeMap::new();
        for j in &n.joints {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            q.insert(
                j.name.as_str(),
                ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 6.0,
            );
        }
        let qv: Vec<f64> = n.joints.iter().map(|j| q[j.name.as_str()]).collect();
        let (uposes, mposes) = (urdf_fk(&robot, &q), model_fk(&n, &qv));
        for f in &n.frames {
            let carrier = f.joint.map_or(ID, |j| mposes[j]);
            // The importer renames a URDF link `base` (the ground's name) to `base_1`.
            let urdf_name = if f.name == "base_1" { "base" } else { &f.name };
            let want = uposes[urdf_name];
            assert_same_pose(
                &format!("frame {}", f.name),
                &carrier.then(&pose(&f.origin)),
                &want,
            );
        }
    }
}

#[test]
fn merged_links_stay_named_frames_at_their_urdf_pose() {
    let (yaml, model) = import(ARM3, &ImportOptions::default());
    assert!(
        yaml.contains("frames:\n  - name: base_link\n    link: base\n"),
        "{yaml}"
    );
    frames_match_the_urdf(ARM3, &model, &["base_link", "sensor", "tool0"]);
    let (yaml, model) = import(UR5, &ImportOptions::default());
    assert!(
        yaml.contains("  - name: tool0\n    link: wrist_3_link\n"),
        "{yaml}"
    );
    frames_match_the_urdf(UR5, &model, &["base_link", "base_1", "ee_link", "tool0"]);
    // A task on `tool0` resolves to its frame, after the six link frames.
    let with_task = format!("{yaml}tasks:\n  tool: {{ link: tool0, coordinates: [x, y, z] }}\n");
    let (m, _) = iqv_compiler::load_model_str("ur5.yaml", &with_task).unwrap();
    assert_eq!(m.tasks[0].frame, 6 + 3);
    // A chain cut at the tip keeps only the frames of links on the path: `tool0` is beyond
    // the tip, `base` (fixed to `base_link`) off the path.
    let opts = ImportOptions {
        tip_link: Some("wrist_2_link".into()),
        ..Default::default()
    };
    let (_, model) = import(UR5, &opts);
    frames_match_the_urdf(UR5, &model, &["base_link"]);
}

/// A chain of `n` revolute links, each with a full inertia, hanging from `base_link`.
fn long_chain(n: usize) -> String {
    let mut u = String::from("<robot name=\"long chain\">\n  <link name=\"base_link\"/>\n");
    for k in 1..=n {
        let m = 1.0 + k as f64 / 64.0;
        u.push_str(&format!(
            "  <link name=\"l{k}\"><inertial><origin xyz=\"0.1 0.01 {c}\" rpy=\"0 0.3 0\"/>\
             <mass value=\"{m}\"/><inertia ixx=\"0.02\" iyy=\"0.03\" izz=\"0.04\" ixy=\"0.001\" \
             ixz=\"-0.002\" iyz=\"0.003\"/></inertial></link>\n",
            c = 0.001 * k as f64
        ));
        let parent = if k == 1 {
            "base_link".to_string()
        } else {
            format!("l{}", k - 1)
        };
        let axis = ["0 0 1", "0 1 0", "1 0 0"][k % 3];
        u.push_str(&format!(
            "  <joint name=\"j{k}\" type=\"revolute\"><parent link=\"{parent}\"/><child \
             link=\"l{k}\"/><origin xyz=\"0.2 0 0.05\" rpy=\"0.1 0 0\"/><axis xyz=\"{axis}\"/>\
             <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n"
        ));
    }
    u.push_str("</robot>\n");
    u
}

#[test]
fn inertials_past_the_parameter_limit_are_written_as_numbers_with_a_warning() {
    use iqv_compiler::model::MAX_PARAMETERS;
    use iqv_compiler::urdf::{import as import_with_notes, Inertials, PARAMETERS_PER_LINK};
    // The largest chain whose inertials fit keeps its parameters, one more link does not.
    let fits = MAX_PARAMETERS / PARAMETERS_PER_LINK;
    let urdf = long_chain(fits);
    let at_limit = import_with_notes(&urdf, &ImportOptions::default()).unwrap();
    assert!(at_limit.notes.is_empty(), "{:?}", at_limit.notes);
    let (_, model) = import(&urdf, &ImportOptions::default());
    assert_eq!(model.params.len(), MAX_PARAMETERS);

    let urdf = long_chain(fits + 1);
    let past = import_with_notes(&urdf, &ImportOptions::default()).unwrap();
    let warning = format!(
        "warning: {} moving links would need {} inertial parameters, more than the \
         {MAX_PARAMETERS} a model may declare (E0046)",
        fits + 1,
        (fits + 1) * PARAMETERS_PER_LINK
    );
    assert!(
        past.notes.iter().any(|n| n.starts_with(&warning)),
        "{:?}",
        past.notes
    );
    assert!(!past.yaml.contains("parameters:"), "{}", past.yaml);
    // The model lowers, without parameters and without warnings, and is the same mechanism as
    // the URDF (frames and every body's mass properties).
    let (_, model) = import(&urdf, &ImportOptions::default());
    assert!(model.params.is_empty());
    assert_eq!(model.dof(), fits + 1);
    assert!(
        model.doc.contains("are numbers, not parameters ("),
        "{}",
        model.doc
    );
    let q: BTreeMap<&str, f64> = BTreeMap::from([("j1", 0.4), ("j50", -0.7), ("j101", 1.1)]);
    let names: Vec<(String, String)> = (1..=fits + 1)
        .map(|k| (format!("j{k}"), format!("l{k}")))
        .collect();
    let bodies: Vec<(&str, &str, &[&str])> = names
        .iter()
        .map(|(j, l)| (j.as_str(), l.as_str(), &[][..]))
        .collect();
    check_against_urdf(&urdf, &model.numeric(None), &q, &bodies);

    // Asked for, named parameters past the limit are refused when the model loads.
    let yaml = urdf_to_yaml(
        &urdf,
        &ImportOptions {
            inertials: Inertials::Named,
            ..Default::default()
        },
    )
    .unwrap();
    let err = iqv_compiler::load_model_str("x.yaml", &yaml).unwrap_err();
    let err = err.to_string();
    assert!(err.contains("E0046"), "{err}");
}

#[test]
fn inline_inertials_are_the_same_numbers_as_the_parameters() {
    use iqv_compiler::urdf::{import as import_with_notes, Inertials};
    let inline = ImportOptions {
        inertials: Inertials::Inline,
        ..Default::default()
    };
    for urdf in [PLANAR, ARM3] {
        let (named_yaml, named) = import(urdf, &ImportOptions::default());
        let (inline_yaml, inlined) = import(urdf, &inline);
        assert!(named_yaml.contains("parameters:"));
        assert!(!inline_yaml.contains("parameters:") && inlined.params.is_empty());
        // Exactly the same numbers: the defaults round-trip, and so do the inline values.
        assert_eq!(named.numeric(None), inlined.numeric(None));
        // Chosen explicitly, it is not a warning.
        assert!(import_with_notes(urdf, &inline).unwrap().notes.is_empty());
    }
}

#[test]
fn cli_warns_on_stderr_and_takes_the_inertials_option() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("import_urdf_inertials");
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = dir.join("chain101.urdf");
    std::fs::write(&urdf, long_chain(101)).unwrap();
    let run = |extra: &[&str]| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_iqv"))
            .arg("import-urdf")
            .arg(&urdf)
            .args(extra)
            .output()
            .expect("run iqv");
        let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
        (o.status.success(), text(&o.stdout), text(&o.stderr))
    };
    let (ok, yaml, err) = run(&[]);
    assert!(ok, "{err}");
    assert!(
        err.contains("warning: 101 moving links would need 1010 inertial parameters"),
        "{err}"
    );
    assert!(!yaml.contains("parameters:") && yaml.contains("    mass: "));
    let (ok, _, err) = run(&["--inertials", "named"]);
    assert!(!ok && err.contains("E0046"), "{err}");
    let (ok, yaml, err) = run(&["--inertials", "inline"]);
    assert!(ok && !err.contains("warning"), "{err}");
    assert!(!yaml.contains("parameters:"));
    let (ok, _, err) = run(&["--inertials", "some"]);
    assert!(!ok && err.contains("named"), "{err}");
}
