//! `import-urdf --snap-angles`: origin angles near a multiple of π/2 become exact, only when
//! asked, only within the tolerance, and every change is named.
#![cfg(feature = "cli")]
// The inexact quarter turns (1.5708, 3.1416, ...) are what this file tests.
#![allow(clippy::approx_constant)]

use std::f64::consts::{FRAC_PI_2, PI};

use iqv_compiler::expr::Graph;
use iqv_compiler::urdf::snap::{snap_angle, snap_urdf, MAX_SNAP_TOLERANCE};
use iqv_compiler::urdf::{urdf_to_yaml, ImportError, ImportOptions};
use iqv_compiler::{generate_str, GenerateOptions};

/// A 3-DOF arm whose frames are written the way many URDFs write them: quarter turns to five
/// digits (`1.5708`, error 3.7e-6), eleven digits (error 4.9e-12, still beyond the compiler's
/// 1e-12 trig folding) and `3.1416`, next to a genuine 0.3 rad that must stay. The visual origin
/// is not imported, so it must stay as written too.
const ARM: &str = r#"<?xml version="1.0"?>
<robot name="quarter_turns">
  <link name="base"/>
  <link name="l1">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 1.5708"/>
      <mass value="2"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.01"/>
    </inertial>
    <visual><origin xyz="0 0 0" rpy="1.5708 0 0"/><geometry><box size="1 1 1"/></geometry></visual>
  </link>
  <link name="l2">
    <inertial>
      <origin xyz="0.2 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <link name="l3">
    <inertial>
      <origin xyz="0.1 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/>
  </joint>
  <joint name="upper" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.1" rpy="1.5708   0.3 -3.1416"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="l2"/><child link="l3"/>
    <origin xyz="0.3 0 0" rpy="-1.57079632679 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/>
  </joint>
</robot>
"#;

fn snapped(tol: f64) -> ImportOptions {
    ImportOptions {
        snap_angles: Some(tol),
        ..Default::default()
    }
}

/// add + mul + div + 2·fma of every generated function.
fn ops(yaml: &str) -> usize {
    let g = generate_str("arm.yaml", yaml, &GenerateOptions::default()).unwrap();
    g.stats
        .iter()
        .map(|(_, s)| s.add + s.mul + s.div + 2 * s.fma)
        .sum()
}

#[test]
fn angles_snap_to_the_nearest_quarter_turn_within_the_tolerance() {
    assert_eq!(snap_angle(1.5708, 1e-4), Some(FRAC_PI_2));
    assert_eq!(snap_angle(-1.5708, 1e-4), Some(-FRAC_PI_2));
    assert_eq!(snap_angle(3.1416, 1e-4), Some(PI));
    assert_eq!(snap_angle(-3.14159265359, 1e-9), Some(-PI));
    assert_eq!(snap_angle(4.7124, 1e-4), Some(3.0 * FRAC_PI_2));
    assert_eq!(snap_angle(2e-5, 1e-4), Some(0.0));
    // Tolerance respected: 1.5708 is 3.67e-6 from π/2.
    assert_eq!(snap_angle(1.5708, 3.6e-6), None);
    assert_eq!(snap_angle(1.5708, 3.7e-6), Some(FRAC_PI_2));
    // Already exact, or not near a quarter turn, or not a number: nothing to do.
    assert_eq!(snap_angle(FRAC_PI_2, 1e-4), None);
    assert_eq!(snap_angle(0.0, 1e-4), None);
    assert_eq!(snap_angle(0.7854, 1e-2), None);
    assert_eq!(snap_angle(0.3, 1e-2), None);
    assert_eq!(snap_angle(f64::NAN, 1e-2), None);
    assert_eq!(snap_angle(f64::INFINITY, 1e-2), None);
}

#[test]
fn snapped_angles_are_exact_and_make_exact_rotations() {
    let out = snap_urdf(ARM, 1e-4).unwrap();
    let rpy = |joint: &str| {
        let at = out.text.find(&format!("joint name=\"{joint}\"")).unwrap();
        let s = &out.text[at..];
        let s = &s[s.find("rpy=\"").unwrap() + 5..];
        let v: Vec<f64> = s[..s.find('"').unwrap()]
            .split_whitespace()
            .map(|t| t.parse().unwrap())
            .collect();
        v
    };
    assert_eq!(rpy("upper"), [FRAC_PI_2, 0.3, -PI]);
    assert_eq!(rpy("elbow"), [-FRAC_PI_2, 0.0, 0.0]);
    // The compiler folds their sines and cosines to exact 0 and ±1 (the structural zeros that
    // snapping is for); the angles as written fold to rounding noise.
    let mut g = Graph::new();
    for x in [FRAC_PI_2, -PI, -FRAC_PI_2] {
        let (c, s) = (g.num(x), g.num(x));
        let (c, s) = (g.cos(c), g.sin(s));
        let (c, s) = (g.as_const(c).unwrap(), g.as_const(s).unwrap());
        assert!(c.fract() == 0.0 && s.fract() == 0.0, "{x}: {c} {s}");
    }
    let c = g.num(1.5708);
    let c = g.cos(c);
    assert_ne!(g.as_const(c), Some(0.0));
    // End to end: the snapped model has fewer operations than the one written.
    let before = urdf_to_yaml(ARM, &ImportOptions::default()).unwrap();
    let after = urdf_to_yaml(ARM, &snapped(1e-4)).unwrap();
    let (ops_before, ops_after) = (ops(&before), ops(&after));
    assert!(ops_after < ops_before, "{ops_after} !< {ops_before}");
}

#[test]
fn only_the_imported_origins_change_and_the_rest_is_kept_byte_for_byte() {
    let out = snap_urdf(ARM, 1e-4).unwrap();
    let places: Vec<(String, &str)> = out
        .snapped
        .iter()
        .map(|s| (s.place.clone(), s.component))
        .collect();
    assert_eq!(
        places,
        [
            ("link `l1` inertial".to_string(), "yaw"),
            ("joint `upper`".to_string(), "roll"),
            ("joint `upper`".to_string(), "yaw"),
            ("joint `elbow`".to_string(), "roll"),
        ]
    );
    // The visual origin and the 0.3 are left; the spacing inside the value is kept.
    assert!(out
        .text
        .contains(r#"<visual><origin xyz="0 0 0" rpy="1.5708 0 0"/>"#));
    assert!(out
        .text
        .contains(r#"rpy="1.5707963267948966   0.3 -3.141592653589793""#));
    // Undoing the four respellings gives back the input exactly.
    let undone = out
        .text
        .replace(
            r#"rpy="1.5707963267948966   0.3 -3.141592653589793""#,
            r#"rpy="1.5708   0.3 -3.1416""#,
        )
        .replace(
            r#"rpy="-1.5707963267948966 0 0""#,
            r#"rpy="-1.57079632679 0 0""#,
        )
        .replace(r#"rpy="0 0 1.5707963267948966""#, r#"rpy="0 0 1.5708""#);
    assert_eq!(undone, ARM);
}

#[test]
fn nothing_is_snapped_by_default() {
    let yaml = urdf_to_yaml(ARM, &ImportOptions::default()).unwrap();
    assert!(yaml.contains("rpy: [1.5708, 0.3, -3.1416]"), "{yaml}");
    assert!(yaml.contains("rpy: [-1.57079632679, 0.0, 0.0]"), "{yaml}");
    assert!(!yaml.contains("snapped"), "{yaml}");
    // A tolerance below every error snaps nothing and says nothing.
    let tight = urdf_to_yaml(ARM, &snapped(1e-13)).unwrap();
    assert_eq!(tight, yaml);
    assert!(snap_urdf(ARM, 1e-13).unwrap().snapped.is_empty());
}

#[test]
fn the_tolerance_is_respected() {
    // 4.9e-12 (elbow) snaps, 3.7e-6 (1.5708) and 7.3e-6 (3.1416) do not.
    let out = snap_urdf(ARM, 1e-6).unwrap();
    let names: Vec<&str> = out.snapped.iter().map(|s| s.place.as_str()).collect();
    assert_eq!(names, ["joint `elbow`"]);
    let yaml = urdf_to_yaml(ARM, &snapped(1e-6)).unwrap();
    assert!(yaml.contains("rpy: [1.5708, 0.3, -3.1416]"), "{yaml}");
    assert!(
        yaml.contains("rpy: [-1.5707963267948966, 0.0, 0.0]"),
        "{yaml}"
    );
    // Every change stays within the tolerance.
    for tol in [1e-6, 1e-5, 1e-4] {
        for s in snap_urdf(ARM, tol).unwrap().snapped {
            assert!((s.to - s.from).abs() <= tol, "{s}");
        }
    }
}

#[test]
fn the_doc_and_the_messages_name_every_change() {
    let out = snap_urdf(ARM, 1e-4).unwrap();
    let msg = out.snapped[1].to_string();
    assert!(msg.contains("joint `upper`"), "{msg}");
    assert!(msg.contains("roll 1.5708 → π/2"), "{msg}");
    assert!(msg.contains("-3.673e-6"), "{msg}");
    assert!(out.snapped[2].to_string().contains("yaw -3.1416 → -π"));
    let yaml = urdf_to_yaml(ARM, &snapped(1e-4)).unwrap();
    let doc = &yaml[yaml.find("doc:").unwrap()..yaml.find("gravity:").unwrap()];
    assert!(doc.contains("snapped"), "{doc}");
    for s in &out.snapped {
        assert!(doc.contains(&s.to_string()), "{doc} lacks {s}");
    }
    // The model loads.
    iqv_compiler::load_model_str("arm.yaml", &yaml).unwrap();
}

#[test]
fn the_snapped_urdf_is_the_snapped_model() {
    // What `--snapped-urdf` writes, imported as it is, is the model `--snap-angles` imports
    // (the doc string aside): another tool loading that file computes the same dynamics.
    let out = snap_urdf(ARM, 1e-4).unwrap();
    let strip_doc = |y: String| {
        let (a, b) = (y.find("doc:").unwrap(), y.find("gravity:").unwrap());
        format!("{}{}", &y[..a], &y[b..])
    };
    let direct = strip_doc(urdf_to_yaml(ARM, &snapped(1e-4)).unwrap());
    let via_file = strip_doc(urdf_to_yaml(&out.text, &ImportOptions::default()).unwrap());
    assert_eq!(direct, via_file);
}

#[test]
fn bad_tolerances_are_refused() {
    for tol in [
        0.0,
        -1e-4,
        f64::NAN,
        f64::INFINITY,
        2.0 * MAX_SNAP_TOLERANCE,
    ] {
        match urdf_to_yaml(ARM, &snapped(tol)) {
            Err(ImportError::SnapTolerance(t)) => assert!(t == tol || t.is_nan()),
            other => panic!("{tol}: {other:?}"),
        }
    }
    // Malformed XML is still reported with its position, not a panic.
    let broken = ARM.replace("</robot>", "</robt>");
    let r = snap_urdf(&broken, 1e-4);
    assert!(matches!(r, Err(ImportError::Xml { .. })), "{r:?}");
}
