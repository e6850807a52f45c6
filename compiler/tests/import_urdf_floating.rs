//! `import-urdf --floating`: the base link becomes a free-floating root body. The imported model
//! must lower, carry the URDF's whole mass, and put every link and named frame where the URDF's
//! own forward kinematics (computed here, from urdf-rs, independently of the importer) puts it,
//! at random joint values and a random base pose. Also the vendored legged robots of
//! `tests/fixtures/floating/`.
#![cfg(feature = "cli")]

use std::collections::BTreeMap;

use iqv_compiler::model::{Model, NumericModel};
use iqv_compiler::urdf::{import, Import, ImportError, ImportOptions};

mod urdf_common;
use urdf_common::*;

const ARM3: &str = include_str!("fixtures/urdf/arm3.urdf");
const LEGS2: &str = include_str!("fixtures/urdf/legs2.urdf");
const FLOATING: &str = include_str!("fixtures/urdf/floating.urdf");

fn floating() -> ImportOptions {
    ImportOptions {
        floating: true,
        ..Default::default()
    }
}

/// Imports and lowers (warnings of the checks, such as the triangle inequality, allowed).
fn import_floating(urdf: &str, opts: &ImportOptions) -> (Import, Model) {
    let imp = import(urdf, opts).unwrap_or_else(|e| panic!("import failed: {e}"));
    let (model, _) = iqv_compiler::load_model_str("x.yaml", &imp.yaml)
        .unwrap_or_else(|e| panic!("the imported YAML does not load:\n{e}\n{}", imp.yaml));
    assert!(imp.yaml.contains("\nbase: floating\n"), "{}", imp.yaml);
    assert!(model.floating.is_some());
    (imp, model)
}

fn inv(t: &T) -> T {
    let r = tr(&t.r);
    let p = mv(&r, &t.p);
    T {
        r,
        p: [-p[0], -p[1], -p[2]],
    }
}

/// The rotation of a unit quaternion `(x, y, z, w)`, from rotations about its axis (not the
/// quadratic formula the oracles use).
fn quat_rotation(q: [f64; 4]) -> M3 {
    let s = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt();
    if s == 0.0 {
        return I3;
    }
    rot([q[0] / s, q[1] / s, q[2] / s], 2.0 * s.atan2(q[3]))
}

/// Uniform numbers in [-1, 1) from a 64-bit LCG.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = (self.0)
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// The URDF links below `root` (itself included), and those of them fixed to it.
fn below(robot: &urdf_rs::Robot, root: &str) -> (Vec<String>, Vec<String>) {
    let (mut all, mut fixed) = (vec![root.to_string()], vec![root.to_string()]);
    let mut k = 0;
    while k < all.len() {
        let here = all[k].clone();
        for j in robot.joints.iter().filter(|j| j.parent.link == here) {
            if fixed.contains(&here) && j.joint_type == urdf_rs::JointType::Fixed {
                fixed.push(j.child.link.clone());
            }
            all.push(j.child.link.clone());
        }
        k += 1;
    }
    (all, fixed)
}

/// The URDF link a model link or frame comes from (the importer renames `base`).
fn urdf_name(name: &str) -> &str {
    if name == "base_1" {
        "base"
    } else {
        name
    }
}

/// Compares the floating model of `urdf` (root body: URDF link `root`) with the URDF at
/// `states` random joint values and base poses: the root body, every link frame and named frame,
/// and the whole robot's mass, centre of mass and inertia in the world.
fn check_floating(urdf: &str, n: &NumericModel, root: &str, states: usize) {
    let robot = urdf_rs::read_from_string(urdf).unwrap();
    let base = n.floating.as_ref().expect("a floating model");
    let (links, fixed) = below(&robot, root);
    let mut rng = Rng(0xf10a7);
    for _ in 0..states {
        let mut q = BTreeMap::new();
        for j in &n.joints {
            q.insert(j.name.as_str(), 3.0 * rng.next());
        }
        let qv: Vec<f64> = n.joints.iter().map(|j| q[j.name.as_str()]).collect();
        let quat = [rng.next(), rng.next(), rng.next(), rng.next()];
        let tb = T {
            r: quat_rotation(quat),
            p: [rng.next(), rng.next(), rng.next()],
        };
        let uposes = urdf_fk(&robot, &q);
        // The URDF placed with its root link at the base pose.
        let to_world = tb.then(&inv(&uposes[root]));
        let world: BTreeMap<&str, T> = (links.iter())
            .map(|l| (l.as_str(), to_world.then(&uposes[l])))
            .collect();
        let mposes: Vec<T> = model_fk(n, &qv).iter().map(|p| tb.then(p)).collect();
        for (j, p) in n.joints.iter().zip(&mposes) {
            let name = urdf_name(&j.link.name);
            assert_same_pose(&format!("link {name}"), p, &world[name]);
        }
        for f in &n.frames {
            let carrier = f.joint.map_or(tb, |j| mposes[j]);
            let name = urdf_name(&f.name);
            assert_same_pose(
                &format!("frame {name}"),
                &carrier.then(&pose(&f.origin)),
                &world[name],
            );
        }
        let root_body = in_world(&tb, base.mass, base.com, &base.inertia);
        let parts = |set: &[String]| -> Vec<Body> {
            let poses = set.iter().map(|l| (l.clone(), world[l.as_str()])).collect();
            set.iter().map(|l| urdf_body(&robot, &poses, l)).collect()
        };
        assert_same_body("root body", &root_body, &combine(&parts(&fixed)));
        let mut all_model: Vec<Body> = (n.joints.iter().zip(&mposes))
            .map(|(j, p)| in_world(p, j.link.mass, j.link.com, &j.link.inertia))
            .collect();
        all_model.push(root_body);
        assert_same_body(
            "whole robot",
            &combine(&all_model),
            &combine(&parts(&links)),
        );
    }
}

fn total_mass(n: &NumericModel) -> f64 {
    n.floating.as_ref().map_or(0.0, |b| b.mass) + n.joints.iter().map(|j| j.link.mass).sum::<f64>()
}

#[test]
fn a_floating_arm_keeps_the_root_and_the_links_fixed_to_it() {
    let (imp, model) = import_floating(ARM3, &floating());
    let n = model.numeric(None);
    // World (100 kg) is the root body, base_link (4 kg, rotated) merged into it.
    assert_close("total mass", &[total_mass(&n)], &[110.7], 1e-12);
    assert!(
        imp.yaml.contains("  - name: world\n    joint: base\n"),
        "{}",
        imp.yaml
    );
    assert!(
        imp.yaml
            .contains("    # includes link `base_link` (fixed joint `world_to_base`)\n"),
        "{}",
        imp.yaml
    );
    assert!(
        imp.yaml.contains("  - name: base_link\n    link: world\n"),
        "{}",
        imp.yaml
    );
    assert!(imp.yaml.contains("    parent: world\n"), "{}", imp.yaml);
    let frames: Vec<&str> = n.frames.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(frames, ["base_link", "sensor", "tool0"]);
    check_floating(ARM3, &n, "world", 20);
    // The stderr warning gives the base's mass and the robot's; there is no legged-robot note.
    let warning = imp
        .notes
        .iter()
        .find(|n| n.starts_with("warning: link `world` is a free-floating base"))
        .unwrap_or_else(|| panic!("{:?}", imp.notes));
    assert!(
        warning.contains("104.000 kg with the links fixed to it (`base_link`), of 110.700 kg"),
        "{warning}"
    );
    // The fixed-base import has ten parameters fewer and no `base:`.
    let fixed = import(ARM3, &ImportOptions::default()).unwrap();
    assert!(!fixed.yaml.contains("base: floating"));
    let count = |y: &str| y.lines().filter(|l| l.starts_with("  m_")).count();
    assert_eq!(count(&imp.yaml), count(&fixed.yaml) + 1);
}

#[test]
fn a_legged_robot_imports_floating_without_the_legged_note() {
    let (imp, model) = import_floating(LEGS2, &floating());
    let n = model.numeric(None);
    assert_close("total mass", &[total_mass(&n)], &[8.0], 1e-12);
    check_floating(LEGS2, &n, "trunk", 20);
    assert!(
        !imp.notes.iter().any(|n| n.contains("legged")),
        "{:?}",
        imp.notes
    );
    assert!(
        imp.notes
            .iter()
            .any(|n| n.contains("`trunk` is a free-floating base")
                && n.contains("5.000 kg, of 8.000 kg in all")),
        "{:?}",
        imp.notes
    );
    // The same robot imported fixed-base says `--floating` would keep the trunk.
    let fixed = import(LEGS2, &ImportOptions::default()).unwrap();
    assert!(
        fixed
            .notes
            .iter()
            .any(|n| n.contains("looks like a legged robot")
                && n.contains("`--floating` gives it a free-floating base")),
        "{:?}",
        fixed.notes
    );
}

#[test]
fn a_urdf_floating_joint_on_the_root_is_the_base() {
    let (imp, model) = import_floating(FLOATING, &floating());
    let n = model.numeric(None);
    assert_close("total mass", &[total_mass(&n)], &[11.0], 1e-12);
    assert_eq!(names(&n), ["arm_joint"]);
    assert!(
        imp.yaml.contains("  - name: body\n    joint: base\n"),
        "{}",
        imp.yaml
    );
    assert!(!imp.yaml.contains("world\n"), "{}", imp.yaml);
    check_floating(FLOATING, &n, "body", 20);
    assert!(
        imp.notes
            .iter()
            .any(|n| n.contains("floating joint `free_base` is the floating base")),
        "{:?}",
        imp.notes
    );
    assert!(!imp.notes.iter().any(|n| n.contains("<origin>")));
    // An `<origin>` on the floating joint is a constant offset of the base pose: not imported,
    // said on stderr, and the base pose is the body's own world pose.
    let offset = FLOATING.replace(
        "<child link=\"body\"/>",
        "<child link=\"body\"/>\n    <origin xyz=\"0 0 0.5\" rpy=\"0.1 0 0\"/>",
    );
    let (imp, model) = import_floating(&offset, &floating());
    assert!(
        imp.notes.iter().any(|n| n
            .starts_with("warning: the `<origin>` of floating joint `free_base` is not imported")),
        "{:?}",
        imp.notes
    );
    check_floating(&offset, &model.numeric(None), "body", 5);
}

#[test]
fn a_massless_root_is_a_warning_and_a_massless_robot_an_error() {
    // The trunk without mass: the legs carry the base's inertia (what go1's massless `base`
    // link would be without the `trunk` fixed to it).
    let light = LEGS2.replacen(
        "<inertial><mass value=\"5\"/><inertia ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/></inertial>",
        "",
        1,
    );
    assert_ne!(light, LEGS2);
    let (imp, model) = import_floating(&light, &floating());
    assert_close("mass", &[total_mass(&model.numeric(None))], &[3.0], 1e-12);
    assert!(
        imp.notes
            .iter()
            .any(|n| n.contains("0.000 kg, of 3.000 kg in all; it is massless")),
        "{:?}",
        imp.notes
    );
    // No mass anywhere: the mass matrix would be zero.
    let none = (LEGS2.lines())
        .filter(|l| !l.contains("<inertial>"))
        .collect::<Vec<_>>()
        .join("\n");
    assert!(!none.contains("<mass"));
    let e = import(&none, &floating()).unwrap_err();
    assert!(
        matches!(e.kind(), ImportError::MasslessFloating { .. }),
        "{e:?}"
    );
    assert!(e.to_string().contains("has no mass"), "{e}");
    // Fixed-base, the same robot imports (a massless chain is the user's business there).
    assert!(import(&none, &ImportOptions::default()).is_ok());
}

/// The vendored imports of `tests/fixtures/floating/`: file, URDF below example-robot-data's
/// `robots/`, model name, total mass by Pinocchio 4.1.0 (`computeTotalMass`, free flyer).
const VENDORED: &[(&str, &str, &str, f64)] = &[
    (
        "solo12.yaml",
        "solo_description/robots/solo12.urdf",
        "solo12",
        2.5000027900000004,
    ),
    (
        "go1.yaml",
        "go1_description/urdf/go1.urdf",
        "go1",
        13.100529,
    ),
    (
        "anymal.yaml",
        "anymal_b_simple_description/robots/anymal.urdf",
        "anymal",
        30.475397462000007,
    ),
];

fn vendored(file: &str) -> String {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/floating");
    std::fs::read_to_string(dir.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"))
}

#[test]
fn vendored_legged_robots_lower_with_their_whole_mass() {
    for &(file, _, name, mass) in VENDORED {
        let yaml = vendored(file);
        let (model, _) = iqv_compiler::load_model_str(file, &yaml)
            .unwrap_or_else(|e| panic!("{file} does not load:\n{e}"));
        assert_eq!(model.name, name);
        let n = model.numeric(None);
        assert!(n.floating.is_some(), "{file}");
        assert_eq!(n.joints.len(), 12, "{file}");
        assert_close(&format!("{file} mass"), &[total_mass(&n)], &[mass], 1e-12);
        // Every foot is a named frame (merged through its fixed joint) or a link.
        let feet = (n.frames.iter().map(|f| &f.name))
            .chain(n.joints.iter().map(|j| &j.link.name))
            .filter(|f| f.to_lowercase().contains("foot"))
            .count();
        assert_eq!(feet, 4, "{file}");
    }
}

/// With `IQV_EXAMPLE_ROBOT_DATA` = example-robot-data's `robots/` directory: the vendored files
/// are what the importer writes today, and match their URDFs' forward kinematics and masses.
#[test]
fn vendored_legged_robots_reimport_from_their_urdfs() {
    let Some(dir) = std::env::var_os("IQV_EXAMPLE_ROBOT_DATA") else {
        println!(
            "skipped: IQV_EXAMPLE_ROBOT_DATA is not set (example-robot-data's robots/ directory; \
             the URDFs are not in the repository)"
        );
        return;
    };
    for &(file, urdf, name, _) in VENDORED {
        let path = std::path::Path::new(&dir).join(urdf);
        let Ok(text) = std::fs::read_to_string(&path) else {
            println!("skipped {file}: {} not readable", path.display());
            continue;
        };
        let opts = ImportOptions {
            name: Some(name.into()),
            ..floating()
        };
        let (imp, model) = import_floating(&text, &opts);
        assert!(
            imp.yaml == vendored(file),
            "{file} differs from a fresh import of {}: re-vendor it (MODELS.md)",
            path.display()
        );
        let robot = urdf_rs::read_from_string(&text).unwrap();
        let root = (robot.links.iter())
            .find(|l| !robot.joints.iter().any(|j| j.child.link == l.name))
            .unwrap();
        check_floating(&text, &model.numeric(None), &root.name, 20);
        println!(
            "{file}: re-imported from {}, poses and masses match",
            path.display()
        );
    }
}

/// A cycle beside the tree is an error with `--floating` too, also when a URDF floating joint
/// makes the walk begin below the world link.
#[test]
fn a_cycle_beside_a_floating_joint_is_an_error() {
    let loop_links = r#"  <link name="ring_a"/>
  <link name="ring_b"/>
  <joint name="ring_ab" type="revolute">
    <parent link="ring_a"/>
    <child link="ring_b"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="ring_ba" type="revolute">
    <parent link="ring_b"/>
    <child link="ring_a"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>"#;
    let urdf = FLOATING.replace("</robot>", loop_links);
    let err = import(&urdf, &floating()).expect_err("a cycle must not import");
    let text = err.to_string();
    assert!(text.contains("cycle") && text.contains("ring_"), "{text}");
    // Without the cycle the same file imports (the world link above the floating joint is
    // left out, which is not a cycle).
    import(FLOATING, &floating()).unwrap_or_else(|e| panic!("{e}"));
}
