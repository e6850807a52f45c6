//! The URDF reader: one quick-xml streaming pass that keeps only what the dynamics need.
//!
//! urdf-rs (whose types are still used for the result) deserialises every element, so a
//! `<texture/>` without `filename` inside a visual material (iCub, Romeo) made the whole import
//! fail, and its errors carried no position. This pass reads `robot@name`, each link's
//! `<inertial>` and each joint's type, `origin`, `parent`, `child`, `axis`, `dynamics` and
//! `mimic`; everything else (visuals, collisions, materials, limits, `gazebo`, `transmission`, …)
//! is skipped unread. Every error names the line and column of the offending element.

use super::scan::line_col;
use super::ImportError;
use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;
use urdf_rs::{
    Axis, Dynamics, Inertia, Inertial, Joint, JointType, Link, LinkName, Mass, Mimic, Pose, Robot,
    Vec3,
};

/// A parsed URDF and where each link and joint was declared (1-based line, column; same order
/// as `robot.links` and `robot.joints`).
pub struct Parsed {
    pub robot: Robot,
    pub link_at: Vec<(usize, usize)>,
    pub joint_at: Vec<(usize, usize)>,
    /// The `<robot>` element.
    pub robot_at: (usize, usize),
}

/// What the element being read is, for the elements whose children matter.
enum Open {
    Robot,
    Link,
    Inertial,
    Joint,
    /// An element whose content is ignored (counts nesting until its end).
    Skip,
}

/// Joint fields read so far (the required ones are checked at `</joint>`).
struct JointParts {
    name: String,
    kind: JointType,
    origin: Option<Pose>,
    parent: Option<String>,
    child: Option<String>,
    axis: Option<Axis>,
    dynamics: Option<Dynamics>,
    mimic: Option<Mimic>,
    at: (usize, usize),
}

/// A link being read.
struct LinkParts {
    link: Link,
    inertial: Option<InertialParts>,
    at: (usize, usize),
}

/// Inertial fields read so far.
#[derive(Default)]
struct InertialParts {
    origin: Option<Pose>,
    mass: Option<f64>,
    inertia: Option<Inertia>,
    at: (usize, usize),
}

fn err(at: (usize, usize), message: String) -> ImportError {
    ImportError::Parse {
        line: at.0,
        column: at.1,
        message,
    }
}

fn tag(e: &BytesStart) -> String {
    String::from_utf8_lossy(e.name().as_ref()).into_owned()
}

/// Attribute `name` of `e`, unescaped.
fn attr(e: &BytesStart, name: &str, at: (usize, usize)) -> Result<Option<String>, ImportError> {
    for a in e.attributes() {
        let a = a.map_err(|x| err(at, format!("bad attribute in `<{}>`: {x}", tag(e))))?;
        if a.key.as_ref() == name.as_bytes() {
            let v = a
                .unescape_value()
                .map_err(|x| err(at, format!("bad value of `{name}` in `<{}>`: {x}", tag(e))))?;
            return Ok(Some(v.into_owned()));
        }
    }
    Ok(None)
}

fn required(e: &BytesStart, name: &str, at: (usize, usize)) -> Result<String, ImportError> {
    attr(e, name, at)?.ok_or_else(|| err(at, format!("`<{}>` has no `{name}` attribute", tag(e))))
}

fn number(e: &BytesStart, name: &str, v: &str, at: (usize, usize)) -> Result<f64, ImportError> {
    v.trim().parse::<f64>().map_err(|_| {
        err(
            at,
            format!("`{name}` in `<{}>` is not a number: `{v}`", tag(e)),
        )
    })
}

fn number_attr(e: &BytesStart, name: &str, at: (usize, usize)) -> Result<Option<f64>, ImportError> {
    attr(e, name, at)?
        .map(|v| number(e, name, &v, at))
        .transpose()
}

fn vec3_attr(e: &BytesStart, name: &str, at: (usize, usize)) -> Result<Option<Vec3>, ImportError> {
    let Some(v) = attr(e, name, at)? else {
        return Ok(None);
    };
    let parts = v
        .split_whitespace()
        .map(|s| number(e, name, s, at))
        .collect::<Result<Vec<_>, _>>()?;
    match parts[..] {
        [x, y, z] => Ok(Some(Vec3([x, y, z]))),
        _ => Err(err(
            at,
            format!(
                "`{name}` in `<{}>` needs three numbers, not {}: `{v}`",
                tag(e),
                parts.len()
            ),
        )),
    }
}

fn pose(e: &BytesStart, at: (usize, usize)) -> Result<Pose, ImportError> {
    Ok(Pose {
        xyz: vec3_attr(e, "xyz", at)?.unwrap_or_default(),
        rpy: vec3_attr(e, "rpy", at)?.unwrap_or_default(),
    })
}

fn once<T>(
    slot: &mut Option<T>,
    value: T,
    what: &str,
    at: (usize, usize),
) -> Result<(), ImportError> {
    if slot.is_some() {
        return Err(err(at, format!("a second `<{what}>` in the same element")));
    }
    *slot = Some(value);
    Ok(())
}

fn joint_type(v: &str, at: (usize, usize)) -> Result<JointType, ImportError> {
    Ok(match v {
        "revolute" => JointType::Revolute,
        "continuous" => JointType::Continuous,
        "prismatic" => JointType::Prismatic,
        "fixed" => JointType::Fixed,
        "floating" => JointType::Floating,
        "planar" => JointType::Planar,
        "spherical" => JointType::Spherical,
        other => return Err(err(at, format!("unknown joint type `{other}`"))),
    })
}

/// Reads `text` (well-formed: [`super::scan::check`] ran first).
pub fn parse(text: &str) -> Result<Parsed, ImportError> {
    let mut reader = Reader::from_str(text);
    let mut stack: Vec<Open> = Vec::new();
    let mut robot: Option<Robot> = None;
    let mut robot_at = (1, 1);
    let (mut link_at, mut joint_at) = (Vec::new(), Vec::new());
    let mut link: Option<LinkParts> = None;
    let mut joint: Option<JointParts> = None;
    loop {
        let at = line_col(text, reader.buffer_position() as usize);
        let (e, empty) = match reader.read_event() {
            Ok(Event::Start(e)) => (e, false),
            Ok(Event::Empty(e)) => (e, true),
            Ok(Event::End(_)) => {
                match stack.pop() {
                    Some(Open::Link) => finish_link(&mut link, &mut robot, &mut link_at)?,
                    Some(Open::Joint) => finish_joint(&mut joint, &mut robot, &mut joint_at)?,
                    _ => {}
                }
                continue;
            }
            Ok(Event::Eof) => break,
            Ok(_) => continue,
            Err(x) => return Err(err(at, x.to_string())),
        };
        let name = tag(&e);
        let open = match (stack.last(), name.as_str()) {
            (None, "robot") if robot.is_some() => {
                return Err(err(at, "a second `<robot>` element".into()))
            }
            (None, "robot") => {
                robot_at = at;
                robot = Some(Robot {
                    name: attr(&e, "name", at)?.unwrap_or_default(),
                    version: attr(&e, "version", at)?,
                    links: Vec::new(),
                    joints: Vec::new(),
                    materials: Vec::new(),
                });
                Open::Robot
            }
            (None, other) => {
                return Err(err(
                    at,
                    format!("the document element is `<{other}>`, not `<robot>`"),
                ))
            }
            (Some(Open::Robot), "link") => {
                link = Some(LinkParts {
                    link: Link {
                        name: required(&e, "name", at)?,
                        inertial: Inertial::default(),
                        visual: Vec::new(),
                        collision: Vec::new(),
                    },
                    inertial: None,
                    at,
                });
                Open::Link
            }
            (Some(Open::Robot), "joint") => {
                joint = Some(JointParts {
                    name: required(&e, "name", at)?,
                    kind: joint_type(&required(&e, "type", at)?, at)?,
                    origin: None,
                    parent: None,
                    child: None,
                    axis: None,
                    dynamics: None,
                    mimic: None,
                    at,
                });
                Open::Joint
            }
            (Some(Open::Link), "inertial") => {
                let l = link.as_mut().expect("inside a link");
                let parts = InertialParts {
                    at,
                    ..Default::default()
                };
                once(&mut l.inertial, parts, "inertial", at)?;
                Open::Inertial
            }
            (Some(Open::Inertial), _) => {
                let l = link.as_mut().expect("inside a link");
                let parts = l.inertial.as_mut().expect("inside an inertial");
                match name.as_str() {
                    "origin" => once(&mut parts.origin, pose(&e, at)?, "origin", at)?,
                    "mass" => {
                        let v = number(&e, "value", &required(&e, "value", at)?, at)?;
                        once(&mut parts.mass, v, "mass", at)?;
                    }
                    "inertia" => {
                        let get = |k: &str| number(&e, k, &required(&e, k, at)?, at);
                        let i = Inertia {
                            ixx: get("ixx")?,
                            ixy: get("ixy")?,
                            ixz: get("ixz")?,
                            iyy: get("iyy")?,
                            iyz: get("iyz")?,
                            izz: get("izz")?,
                        };
                        once(&mut parts.inertia, i, "inertia", at)?;
                    }
                    _ => {}
                }
                Open::Skip
            }
            (Some(Open::Joint), _) => {
                let j = joint.as_mut().expect("inside a joint");
                match name.as_str() {
                    "origin" => once(&mut j.origin, pose(&e, at)?, "origin", at)?,
                    "parent" => once(&mut j.parent, required(&e, "link", at)?, "parent", at)?,
                    "child" => once(&mut j.child, required(&e, "link", at)?, "child", at)?,
                    "axis" => {
                        let xyz = vec3_attr(&e, "xyz", at)?
                            .ok_or_else(|| err(at, "`<axis>` has no `xyz` attribute".into()))?;
                        once(&mut j.axis, Axis { xyz }, "axis", at)?;
                    }
                    "dynamics" => {
                        let d = Dynamics {
                            damping: number_attr(&e, "damping", at)?.unwrap_or(0.0),
                            friction: number_attr(&e, "friction", at)?.unwrap_or(0.0),
                        };
                        once(&mut j.dynamics, d, "dynamics", at)?;
                    }
                    "mimic" => {
                        let m = Mimic {
                            joint: required(&e, "joint", at)?,
                            multiplier: number_attr(&e, "multiplier", at)?,
                            offset: number_attr(&e, "offset", at)?,
                        };
                        once(&mut j.mimic, m, "mimic", at)?;
                    }
                    _ => {}
                }
                Open::Skip
            }
            // Visuals, collisions, materials, limits, gazebo, transmissions, …
            _ => Open::Skip,
        };
        if empty {
            match open {
                Open::Link => finish_link(&mut link, &mut robot, &mut link_at)?,
                Open::Joint => finish_joint(&mut joint, &mut robot, &mut joint_at)?,
                _ => {}
            }
        } else {
            stack.push(open);
        }
    }
    let robot = robot.ok_or_else(|| err((1, 1), "there is no `<robot>` element".into()))?;
    Ok(Parsed {
        robot,
        link_at,
        joint_at,
        robot_at,
    })
}

fn finish_link(
    link: &mut Option<LinkParts>,
    robot: &mut Option<Robot>,
    link_at: &mut Vec<(usize, usize)>,
) -> Result<(), ImportError> {
    let LinkParts {
        mut link,
        inertial,
        at,
    } = link.take().expect("a link was opened");
    if let Some(parts) = inertial {
        let missing = |what: &str| {
            err(
                parts.at,
                format!("the `<inertial>` of link `{}` has no `<{what}>`", link.name),
            )
        };
        link.inertial = Inertial {
            origin: parts.origin.unwrap_or_default(),
            mass: Mass {
                value: parts.mass.ok_or_else(|| missing("mass"))?,
            },
            inertia: parts.inertia.ok_or_else(|| missing("inertia"))?,
        };
    }
    robot.as_mut().expect("inside the robot").links.push(link);
    link_at.push(at);
    Ok(())
}

fn finish_joint(
    joint: &mut Option<JointParts>,
    robot: &mut Option<Robot>,
    joint_at: &mut Vec<(usize, usize)>,
) -> Result<(), ImportError> {
    let j = joint.take().expect("a joint was opened");
    let missing = |what: &str| err(j.at, format!("joint `{}` has no `<{what}>`", j.name));
    let joint = Joint {
        parent: LinkName {
            link: j.parent.clone().ok_or_else(|| missing("parent"))?,
        },
        child: LinkName {
            link: j.child.clone().ok_or_else(|| missing("child"))?,
        },
        name: j.name,
        joint_type: j.kind,
        origin: j.origin.unwrap_or_default(),
        axis: j.axis.unwrap_or_default(),
        limit: Default::default(),
        calibration: None,
        dynamics: j.dynamics,
        mimic: j.mimic,
        safety_controller: None,
    };
    robot.as_mut().expect("inside the robot").joints.push(joint);
    joint_at.push(j.at);
    Ok(())
}
