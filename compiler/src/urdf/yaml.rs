//! Output: the imported bodies written as model YAML (names made valid, numbers that round-trip,
//! the doc string that says what the import changed).

use std::collections::BTreeSet;
use std::fmt::Write as _;

use urdf_rs::JointType;

use super::geometry::{matrix_to_rpy, tidy_vec, Frame};
use super::mass::{combine, MassProps};
use super::mimic;
use super::tree::Tree;
use super::walk::Imported;
use super::{list, ImportOptions, Inertials, PARAMETERS_PER_LINK};
use crate::model::MAX_PARAMETERS;

use crate::model::RUST_KEYWORDS;

/// Lowercase ASCII letters, digits and single `_` (other characters become `_`), no leading or
/// trailing `_`; possibly empty.
pub(super) fn snake(s: &str) -> String {
    let mut out = String::new();
    for c in s.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.is_empty() && !out.ends_with('_') {
            out.push('_');
        }
    }
    while out.ends_with('_') {
        out.pop();
    }
    out
}

/// A model name: a snake_case identifier that is not a Rust keyword.
pub(super) fn model_name(s: &str) -> String {
    let n = snake(s);
    if n.is_empty() {
        "robot".to_string()
    } else if n.starts_with(|c: char| c.is_ascii_digit()) {
        format!("robot_{n}")
    } else if RUST_KEYWORDS.contains(&n.as_str()) {
        format!("{n}_robot")
    } else {
        n
    }
}

/// A number that reads back as the same `f64` (and never `-0.0`).
pub(super) fn num(x: f64) -> String {
    let x = if x == 0.0 { 0.0 } else { x };
    format!("{x:?}")
}

pub(super) fn nums(v: &[f64]) -> String {
    format!(
        "[{}]",
        v.iter().map(|&x| num(x)).collect::<Vec<_>>().join(", ")
    )
}

/// A YAML string: plain when that is unambiguous, double-quoted otherwise.
pub(super) fn yaml_str(s: &str) -> String {
    const RESERVED: [&str; 13] = [
        "null", "true", "false", "yes", "no", "on", "off", "y", "n", "inf", "infinity", "nan", "",
    ];
    let plain = s.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | '/'))
        && !RESERVED.contains(&s.to_ascii_lowercase().as_str());
    if plain {
        return s.to_string();
    }
    let mut out = String::from('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() || matches!(c, '\u{2028}' | '\u{2029}' | '\u{feff}') => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A name for prose (doc string, comments): control characters replaced.
pub(super) fn prose(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_control() || matches!(c, '\u{2028}' | '\u{2029}' | '\u{feff}') {
                '?'
            } else {
                c
            }
        })
        .collect()
}

/// A body's inertial values with their parameter prefixes, in the order written: mass, centre
/// of mass, inertia `xx, yy, zz, xy, xz, yz`.
pub(super) fn inertial_values(p: &MassProps) -> [(&'static str, f64); PARAMETERS_PER_LINK] {
    let i = &p.inertia;
    [
        ("m", p.mass),
        ("cx", p.com[0]),
        ("cy", p.com[1]),
        ("cz", p.com[2]),
        ("ixx", i[0][0]),
        ("iyy", i[1][1]),
        ("izz", i[2][2]),
        ("ixy", i[0][1]),
        ("ixz", i[0][2]),
        ("iyz", i[1][2]),
    ]
}

pub(super) fn write_yaml(
    tree: &Tree<'_>,
    imp: &Imported,
    opts: &ImportOptions,
    tip: Option<usize>,
    free_joint: Option<usize>,
    snap_doc: &[String],
    named: bool,
) -> String {
    let robot = tree.robot;
    let lname = |l: usize| prose(tree.link_name(l));
    let jname = |j: usize| prose(&robot.joints[j].name);

    // Output link (and frame) names: URDF names, except that `base` is reserved for the ground.
    let urdf_names: BTreeSet<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
    let out_name = |l: usize| {
        let n = tree.link_name(l);
        if n != "base" {
            return n.to_string();
        }
        (1..)
            .map(|k| format!("base_{k}"))
            .find(|c| !urdf_names.contains(c.as_str()))
            .unwrap_or_default()
    };
    let link_names: Vec<String> = imp.bodies.iter().map(|b| out_name(b.link)).collect();
    // The root body of a floating base.
    let root_name = imp.root.as_ref().map(|_| out_name(imp.base));
    // Parameter suffixes: snake_case link names (the root's first), made unique.
    let mut used = BTreeSet::new();
    let mut suffixes: Vec<String> = root_name
        .iter()
        .chain(&link_names)
        .map(|n| {
            let s = match snake(n) {
                s if s.is_empty() => "link".to_string(),
                s => s,
            };
            let unique = (1..)
                .map(|k| {
                    if k == 1 {
                        s.clone()
                    } else {
                        format!("{s}_{k}")
                    }
                })
                .find(|c| !used.contains(c))
                .unwrap_or_default();
            used.insert(unique.clone());
            unique
        })
        .collect();
    let root_suffix = root_name.as_ref().map(|_| suffixes.remove(0));

    // Doc string.
    let mut doc = vec![format!(
        "Imported from the URDF robot `{}` by `iqv import-urdf`.",
        prose(&robot.name)
    )];
    match tip {
        Some(t) => doc.push(format!(
            "Only the chain from link `{}` to link `{}` is imported.",
            lname(imp.base),
            lname(t)
        )),
        None if opts.base_link.is_some() && imp.visited < robot.links.len() => doc.push(format!(
            "Only link `{}` and the links below it are imported.",
            lname(imp.base)
        )),
        None => {}
    }
    let fixed_names: Vec<String> = imp.fixed_to_base.iter().map(|&l| lname(l)).collect();
    let mut base_line = if imp.root.is_some() {
        format!(
            "Link `{}`{} is the free-floating base (`base: floating`, the link with `joint: \
             base`): q starts with its position and unit quaternion (x, y, z, w) in the world, v \
             with its linear and angular velocity in its own frame",
            lname(imp.base),
            match &root_name {
                Some(r) if r != tree.link_name(imp.base) => {
                    format!(" (`{}` here: `base` is a reserved name)", prose(r))
                }
                _ => String::new(),
            }
        )
    } else {
        format!(
            "Link `{}` is the fixed base; its mass properties are not part of the model",
            lname(imp.base)
        )
    };
    match (&imp.root, fixed_names.is_empty()) {
        (_, true) => base_line.push('.'),
        (Some(_), false) => {
            let _ = write!(
                base_line,
                "; the links fixed to it ({}) are merged into it.",
                list(&fixed_names)
            );
        }
        (None, false) => {
            let _ = write!(
                base_line,
                ", nor are those of the links fixed to it ({}).",
                list(&fixed_names)
            );
        }
    }
    doc.push(base_line);
    if let Some(j) = free_joint {
        let above = tree.joint_links[j].0;
        doc.push(format!(
            "The URDF's floating joint `{}` is this base; link `{}` above it, the world, is not \
             part of the model.",
            jname(j),
            lname(above)
        ));
    }
    let continuous = imp
        .bodies
        .iter()
        .any(|b| robot.joints[b.joint].joint_type == JointType::Continuous);
    doc.push(format!(
        "{}Joint limits, calibration and safety controllers are not imported.",
        if continuous {
            "Continuous joints are revolute joints here. "
        } else {
            ""
        }
    ));
    let merged: Vec<String> = imp
        .bodies
        .iter()
        .zip(&link_names)
        .flat_map(|(b, n)| {
            b.merged.iter().map(move |&(l, j, _)| {
                format!("`{}` into `{}` (joint `{}`)", lname(l), prose(n), jname(j))
            })
        })
        .collect();
    if !merged.is_empty() {
        doc.push(format!(
            "Links on fixed joints are merged into the link that carries them: {}.",
            merged.join(", ")
        ));
    }
    doc.push(if named {
        "Masses, centres of mass and inertias (about the centre of mass, in link axes) are the \
         parameters `m_<link>`, `cx_<link>`…, `ixx_<link>`…; links without `<inertial>` are \
         massless."
            .to_string()
    } else {
        format!(
            "Masses, centres of mass and inertias (about the centre of mass, in link axes) are \
             numbers, not parameters{}; links without `<inertial>` are massless.",
            if opts.inertials == Inertials::Auto {
                format!(
                    " ({} of them would exceed the {MAX_PARAMETERS} parameters a model may declare)",
                    (imp.bodies.len() + usize::from(imp.root.is_some())) * PARAMETERS_PER_LINK
                )
            } else {
                String::new()
            }
        )
    });
    let has_friction = imp.bodies.iter().any(|b| {
        robot.joints[b.joint]
            .dynamics
            .as_ref()
            .is_some_and(|d| d.damping != 0.0 || d.friction != 0.0)
    });
    if has_friction {
        doc.push(
            "Joint friction comes from `<dynamics>`: damping is viscous, friction is Coulomb \
             friction."
                .to_string(),
        );
    }
    if !imp.triangle_violated.is_empty() {
        let names: Vec<String> = imp.triangle_violated.iter().map(|&l| lname(l)).collect();
        doc.push(format!(
            "The inertias of {} violate the triangle inequality; the check is a warning here.",
            list(&names)
        ));
    }
    if !imp.noise_zeroed.is_empty() {
        let names: Vec<String> = imp.noise_zeroed.iter().map(|&l| lname(l)).collect();
        doc.push(format!(
            "The URDF inertias of {} are rounding noise (below the link's mass at 1 µm) and not \
             positive semi-definite; they are imported as zero (point masses).",
            list(&names)
        ));
    }
    for b in &imp.bodies {
        let (Some(m), Some(c)) = (
            &robot.joints[b.joint].mimic,
            mimic::coupling(robot, imp, opts.mimic, b.joint),
        ) else {
            continue;
        };
        let (a, off) = (m.multiplier.unwrap_or(1.0), m.offset.unwrap_or(0.0));
        doc.push(match c {
            mimic::Coupling::Reduced { .. } => format!(
                "Joint `{}` mimics joint `{}` in the URDF (multiplier {a}, offset {off}): it is \
                 no coordinate here (`mimic:`).",
                jname(b.joint),
                prose(&m.joint),
            ),
            mimic::Coupling::Independent(why) => format!(
                "WARNING: joint `{}` mimics joint `{}` in the URDF (multiplier {a}, offset {off}); \
                 here it is an independent coordinate ({why}) and the coupling is not enforced.",
                jname(b.joint),
                prose(&m.joint),
            ),
        });
    }

    doc.extend(snap_doc.iter().map(|l| prose(l)));

    let mut y = String::new();
    let _ = writeln!(
        y,
        "# Generated by `iqv import-urdf` from the URDF robot `{}`.",
        prose(&robot.name)
    );
    let name = model_name(opts.name.as_deref().unwrap_or(&robot.name));
    let _ = writeln!(y, "name: {name}");
    y.push_str("doc: |-\n");
    for line in &doc {
        let _ = writeln!(y, "  {line}");
    }
    y.push_str("gravity: [0, 0, -9.81]\n");
    if imp.root.is_some() {
        y.push_str("base: floating\n");
    }
    if !imp.triangle_violated.is_empty() {
        y.push_str("checks: { triangle_inequality: warn }\n");
    }

    // Parameters.
    let props: Vec<MassProps> = imp.bodies.iter().map(|b| combine(&b.parts)).collect();
    let root_props = imp.root.as_deref().map(combine);
    if named {
        y.push_str("parameters:\n");
        let root = root_props.iter().zip(&root_suffix).zip(&root_name);
        for ((p, s), n) in root.chain(props.iter().zip(&suffixes).zip(&link_names)) {
            let _ = writeln!(y, "  # {}", prose(n));
            for (key, v) in inertial_values(p) {
                let _ = writeln!(y, "  {key}_{s}: {}", num(v));
            }
        }
    }

    // Joints.
    y.push_str("joints:\n");
    for b in &imp.bodies {
        let j = &robot.joints[b.joint];
        let kind = match j.joint_type {
            JointType::Prismatic => "prismatic",
            _ => "revolute",
        };
        let parent = match (b.parent, &root_name) {
            (None, Some(r)) => yaml_str(r),
            (None, None) => "base".to_string(),
            (Some(p), _) => yaml_str(&link_names[p]),
        };
        let _ = writeln!(y, "  - name: {}", yaml_str(&j.name));
        if j.joint_type == JointType::Continuous {
            y.push_str("    # continuous in the URDF\n");
        }
        let _ = writeln!(y, "    type: {kind}");
        let _ = writeln!(y, "    parent: {parent}");
        let _ = writeln!(
            y,
            "    origin: {{ xyz: {}, rpy: {} }}",
            nums(&b.xyz),
            nums(&b.rpy)
        );
        let _ = writeln!(y, "    axis: {}", nums(&b.axis));
        if let Some(mimic::Coupling::Reduced {
            master,
            multiplier,
            offset,
        }) = mimic::coupling(robot, imp, opts.mimic, b.joint)
        {
            let _ = writeln!(
                y,
                "    mimic: {{ joint: {}, multiplier: {}, offset: {} }}",
                yaml_str(&master),
                num(multiplier),
                num(offset)
            );
        }
    }

    // Links: the floating base's root body first.
    y.push_str("links:\n");
    let root_link = (root_props.iter().zip(&root_suffix).zip(&root_name)).map(|((p, s), n)| {
        let fixed: Vec<(usize, usize)> = (imp.fixed_to_base.iter())
            .filter_map(|&l| Some((l, tree.parent_joint[l]?)))
            .collect();
        ("base".to_string(), fixed, s, n, p)
    });
    let moving = (imp
        .bodies
        .iter()
        .zip(&suffixes)
        .zip(&link_names)
        .zip(&props))
    .map(|(((b, s), n), p)| {
        let merged = b.merged.iter().map(|&(l, j, _)| (l, j)).collect();
        (yaml_str(&robot.joints[b.joint].name), merged, s, n, p)
    });
    for (joint, merged, s, n, p) in root_link.chain(moving) {
        let _ = writeln!(y, "  - name: {}", yaml_str(n));
        let _ = writeln!(y, "    joint: {joint}");
        for (l, j) in merged {
            let _ = writeln!(
                y,
                "    # includes link `{}` (fixed joint `{}`){}",
                lname(l),
                jname(j),
                if robot.links[l].inertial.mass.value == 0.0 {
                    ", massless"
                } else {
                    ""
                }
            );
        }
        if named {
            let _ = writeln!(y, "    mass: m_{s}");
            let _ = writeln!(y, "    com: [cx_{s}, cy_{s}, cz_{s}]");
            let _ = writeln!(
                y,
                "    inertia: {{ xx: ixx_{s}, yy: iyy_{s}, zz: izz_{s}, xy: ixy_{s}, xz: ixz_{s}, yz: iyz_{s} }}"
            );
        } else {
            let v = inertial_values(p).map(|(_, v)| num(v));
            let _ = writeln!(y, "    mass: {}", v[0]);
            let _ = writeln!(y, "    com: [{}, {}, {}]", v[1], v[2], v[3]);
            let _ = writeln!(
                y,
                "    inertia: {{ xx: {}, yy: {}, zz: {}, xy: {}, xz: {}, yz: {} }}",
                v[4], v[5], v[6], v[7], v[8], v[9]
            );
        }
    }

    if has_friction {
        let (viscous, coulomb): (Vec<f64>, Vec<f64>) = imp
            .bodies
            .iter()
            .map(|b| {
                robot.joints[b.joint]
                    .dynamics
                    .as_ref()
                    .map_or((0.0, 0.0), |d| (d.damping, d.friction))
            })
            .unzip();
        y.push_str("friction:\n");
        let _ = writeln!(y, "  viscous: {}", nums(&viscous));
        let _ = writeln!(y, "  coulomb: {}", nums(&coulomb));
    }

    // Named frames: links fixed to the base, then the merged links body by body.
    let on_base = imp.fixed_to_base.iter().zip(&imp.base_frames);
    let base_name = root_name.as_deref().map_or("base".to_string(), yaml_str);
    let frames: Vec<(usize, String, &Frame)> = on_base
        .map(|(&l, f)| (l, base_name.clone(), f))
        .chain(
            imp.bodies
                .iter()
                .zip(&link_names)
                .flat_map(|(b, n)| b.merged.iter().map(move |(l, _, f)| (*l, yaml_str(n), f))),
        )
        .collect();
    if !frames.is_empty() {
        y.push_str("frames:\n");
        for (l, on, f) in frames {
            let _ = writeln!(y, "  - name: {}", yaml_str(&out_name(l)));
            let _ = writeln!(y, "    link: {on}");
            let _ = writeln!(
                y,
                "    origin: {{ xyz: {}, rpy: {} }}",
                nums(&tidy_vec(f.pos)),
                nums(&tidy_vec(matrix_to_rpy(&f.rot)))
            );
        }
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_sanitised() {
        assert_eq!(model_name("UR5e Arm"), "ur5e_arm");
        assert_eq!(model_name("3-DOF  arm!"), "robot_3_dof_arm");
        assert_eq!(model_name("type"), "type_robot");
        assert_eq!(model_name("--"), "robot");
        assert_eq!(yaml_str("link_1"), "link_1");
        assert_eq!(yaml_str("a: b"), "\"a: b\"");
        assert_eq!(yaml_str("yes"), "\"yes\"");
        assert_eq!(yaml_str("1st"), "\"1st\"");
        assert_eq!(num(-0.0), "0.0");
        assert_eq!(num(1e-5), "1e-5");
    }
}
