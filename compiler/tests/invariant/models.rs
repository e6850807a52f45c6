//! Random valid-looking models: serial chains and trees (standard/modified DH and URDF-style
//! origin + axis, revolute and prismatic, 1–6 joints), joint trees closed by constraints or
//! loops, pose-body mechanisms (planar and spatial bodies, equations and loop closures, forces,
//! outputs, actuated), tasks, friction and parameters used in expressions. Names come from
//! `names.rs` some of the time; values are degenerate some of the time (zero masses, massless
//! joints, constant pivots, no constraints, zero inertia, huge and tiny magnitudes).
//!
//! The text is written directly (not through serde) so that what is tested is exactly what a
//! user could type.

use super::names::{self, fresh};
use super::{q, seq, Case, Rng};

/// Probability that a name slot gets an awkward name.
const P_AWKWARD: f64 = 0.12;

struct Gen<'a> {
    rng: &'a mut Rng,
    params: Vec<String>,
    out: String,
}

impl Gen<'_> {
    fn line(&mut self, s: impl AsRef<str>) {
        self.out.push_str(s.as_ref());
        self.out.push('\n');
    }

    fn param(&mut self) -> Option<String> {
        (!self.params.is_empty()).then(|| self.rng.pick(&self.params).clone())
    }

    /// A non-negative magnitude (length, mass, inertia): a literal, a parameter or an
    /// expression of parameters, sometimes zero, huge or tiny.
    fn magnitude(&mut self) -> String {
        let lit = [
            "1", "0.5", "0.1", "2", "0.3", "1.5", "0", "1e-150", "1e150", "1e-300", "4.2e7",
        ];
        match self.rng.below(10) {
            0..=3 => self.rng.pick(&lit).to_string(),
            4..=6 => self.param().unwrap_or_else(|| "0.7".into()),
            _ => match self.param() {
                None => "2*0.25".into(),
                Some(p) => {
                    let forms = [
                        "{p}/2",
                        "{p}*{p}",
                        "{p}^2/12",
                        "2*{p} + 0.1",
                        "sqrt({p})",
                        "abs({p})",
                        "({p} + 1)*(1 + {p})",
                    ];
                    self.rng.pick(&forms).replace("{p}", &p)
                }
            },
        }
    }

    /// A signed length or offset.
    fn coord(&mut self) -> String {
        match self.rng.below(4) {
            0 => "0".into(),
            1 => format!("-{}", self.magnitude()),
            _ => self.magnitude(),
        }
    }

    fn angle(&mut self) -> String {
        let a = ["0", "pi/2", "-pi/2", "pi", "0.3", "-1.1", "2*pi", "pi/4"];
        if self.rng.chance(0.15) {
            if let Some(p) = self.param() {
                return p;
            }
        }
        self.rng.pick(&a).to_string()
    }

    fn vec3(&mut self) -> String {
        let v = [self.coord(), self.coord(), self.coord()];
        seq(&v)
    }

    fn inertia_tensor(&mut self) -> Option<String> {
        match self.rng.below(8) {
            0 | 1 => None,
            2 => Some("{ xx: 0, yy: 0, zz: 0 }".into()),
            3 | 4 => {
                let k = self.magnitude();
                Some(format!("{{ xx: {0}, yy: {0}, zz: {0} }}", q(&k)))
            }
            5 => {
                let set = self.rng.pick(&[
                    ["0.1", "0.2", "0.25"],
                    ["2", "3", "4"],
                    ["1e-6", "1e-6", "1e-6"],
                    ["1e150", "1e150", "1e150"],
                ]);
                Some(format!(
                    "{{ xx: {}, yy: {}, zz: {} }}",
                    set[0], set[1], set[2]
                ))
            }
            6 => Some("{ xx: 1, yy: 1, zz: 1, xy: 0.01, xz: -0.02, yz: 0.005 }".into()),
            _ => Some("{ zz: 0 }".into()),
        }
    }

    fn header(&mut self, name: &str) {
        self.line(format!("name: {}", q(name)));
        if let Some(d) = names::doc(self.rng) {
            self.line(format!("doc: {}", q(&d)));
        }
        let gravity = [
            "",
            "[0, 0, -9.81]",
            "[0, -9.81, 0]",
            "[0, 0, 0]",
            "[9.81, 0, 0]",
            "[0, 0, -1e150]",
        ];
        let g = *self.rng.pick(&gravity);
        if !g.is_empty() {
            self.line(format!("gravity: {g}"));
        }
        if self.rng.chance(0.2) {
            self.line("checks: { triangle_inequality: warn }");
        }
        let n = self.rng.below(6);
        let mut used = Vec::new();
        if n > 0 {
            self.line("parameters:");
        }
        for i in 0..n {
            let name = fresh(self.rng, "p", i, P_AWKWARD, &mut used);
            let v = *self.rng.pick(&[
                "1", "0.5", "2", "0.25", "0", "1e-150", "1e150", "3.7", "1e-5",
            ]);
            self.line(format!("  {}: {v}", q(&name)));
            self.params.push(name);
        }
    }
}

/// Joints and links of a serial chain or tree; returns (joint names, link names).
fn joints_and_links(g: &mut Gen<'_>, tree: bool) -> (Vec<String>, Vec<String>) {
    // Mostly small: rustc's time grows with the generated size, which grows fast with DOF.
    let n = *g.rng.pick(&[1, 1, 2, 2, 2, 3, 3, 3, 4, 4, 5, 6]);
    let mut used = Vec::new();
    let mut joints = Vec::new();
    let mut links: Vec<(String, String)> = Vec::new(); // (link, joint)
    g.line("joints:");
    for i in 0..n {
        let name = fresh(g.rng, "j", i, P_AWKWARD, &mut used);
        let kind = if g.rng.chance(0.75) {
            "revolute"
        } else {
            "prismatic"
        };
        let mut fields = vec![format!("name: {}", q(&name)), format!("type: {kind}")];
        if tree && i > 0 && g.rng.chance(0.4) && !links.is_empty() {
            let parent = if g.rng.chance(0.3) {
                "base".to_string()
            } else {
                g.rng.pick(&links).0.clone()
            };
            fields.push(format!("parent: {}", q(&parent)));
        } else if i == 0 && g.rng.chance(0.3) {
            fields.push("parent: base".into());
        }
        match g.rng.below(3) {
            p @ (0 | 1) => {
                let mut dh = Vec::new();
                for (k, v) in [
                    ("a", g.coord()),
                    ("alpha", g.angle()),
                    ("d", g.coord()),
                    ("theta", g.angle()),
                ] {
                    if g.rng.chance(0.6) {
                        dh.push(format!("{k}: {}", q(&v)));
                    }
                }
                fields.push(format!(
                    "{}: {{ {} }}",
                    if p == 0 { "dh" } else { "mdh" },
                    dh.join(", ")
                ));
            }
            _ => {
                let mut origin = Vec::new();
                if g.rng.chance(0.8) {
                    origin.push(format!("xyz: {}", g.vec3()));
                }
                if g.rng.chance(0.5) {
                    let rpy = [g.angle(), g.angle(), g.angle()];
                    origin.push(format!("rpy: {}", seq(&rpy)));
                }
                fields.push(format!("origin: {{ {} }}", origin.join(", ")));
                let axes = [
                    "[0, 0, 1]",
                    "[0, 1, 0]",
                    "[1, 0, 0]",
                    "[0, 0, -1]",
                    "[0.6, 0.8, 0]",
                    "[0, 0.7071067811865476, 0.7071067811865476]",
                ];
                fields.push(format!("axis: {}", g.rng.pick(&axes)));
                if g.rng.chance(0.3) {
                    fields.push(format!("offset: {}", q(&g.angle())));
                }
            }
        }
        g.line(format!("  - {{ {} }}", fields.join(", ")));
        // A joint without a link moves a massless body (a documented feature).
        if !g.rng.chance(0.15) {
            let lname = fresh(g.rng, "link", i, P_AWKWARD, &mut used);
            links.push((lname, name.clone()));
        }
        joints.push(name);
    }
    if !links.is_empty() {
        g.line("links:");
    }
    for (lname, joint) in links.clone() {
        let mass = if g.rng.chance(0.15) {
            "0".to_string()
        } else {
            g.magnitude()
        };
        let mut fields = vec![
            format!("name: {}", q(&lname)),
            format!("joint: {}", q(&joint)),
            format!("mass: {}", q(&mass)),
        ];
        if g.rng.chance(0.6) {
            fields.push(format!("com: {}", g.vec3()));
        }
        if let Some(t) = g.inertia_tensor() {
            fields.push(format!("inertia: {t}"));
        }
        g.line(format!("  - {{ {} }}", fields.join(", ")));
    }
    if g.rng.chance(0.3) {
        let v: Vec<String> = (0..n)
            .map(|_| {
                if g.rng.chance(0.3) {
                    "0".into()
                } else {
                    g.magnitude()
                }
            })
            .collect();
        let mut fr = vec![format!("viscous: {}", seq(&v))];
        if g.rng.chance(0.5) {
            let c: Vec<String> = (0..n).map(|_| g.magnitude()).collect();
            fr.push(format!("coulomb: {}", seq(&c)));
        }
        g.line(format!("friction: {{ {} }}", fr.join(", ")));
    }
    (joints, links.into_iter().map(|l| l.0).collect())
}

fn tasks(g: &mut Gen<'_>, joints: &[String], links: &[String]) {
    if links.is_empty() || !g.rng.chance(0.5) {
        return;
    }
    g.line("tasks:");
    let mut used = Vec::new();
    // CamelCase collisions are the point of a few of these.
    let pairs = [
        ("a_1", "a1"),
        ("tip_2", "tip2"),
        ("x", "x_rate"),
        ("ab_c", "a_bc"),
    ];
    let collide = g.rng.chance(0.1).then(|| *g.rng.pick(&pairs));
    let n = if collide.is_some() {
        2
    } else {
        g.rng.between(1, 3)
    };
    for i in 0..n {
        let name = match collide {
            Some((a, b)) => {
                if i == 0 {
                    a.to_string()
                } else {
                    b.to_string()
                }
            }
            None => fresh(g.rng, "task", i, 0.25, &mut used),
        };
        let link = g.rng.pick(links).clone();
        let mut coords = Vec::new();
        let k = g.rng.between(1, 6);
        for _ in 0..k {
            let c = match g.rng.below(9) {
                0..=2 => g.rng.pick(&["x", "y", "z"]).to_string(),
                3 => g.rng.pick(&["roll", "pitch", "yaw"]).to_string(),
                4 => g.rng.pick(&["r11", "r23", "r32", "r33"]).to_string(),
                5 => g.rng.pick(joints).clone(),
                6 => format!("sin({}) + x", g.rng.pick(joints)),
                7 => match g.param() {
                    Some(p) => format!("{p}*x - y"),
                    None => "x + y".into(),
                },
                // A constant coordinate: a zero row of J.
                _ => g.rng.pick(&["2", "0", "pi"]).to_string(),
            };
            coords.push(c);
        }
        g.line(format!("  {}:", q(&name)));
        g.line(format!("    link: {}", q(&link)));
        if g.rng.chance(0.5) {
            let p = g.vec3();
            g.line(format!("    point: {p}"));
        }
        g.line(format!("    coordinates: {}", seq(&coords)));
        if g.rng.chance(0.3) {
            g.line(format!("    dimension: {k}"));
        }
    }
}

/// An equation in the coordinates `cs` (one constraint row).
fn equation(g: &mut Gen<'_>, cs: &[String]) -> String {
    let a = g.rng.pick(cs).clone();
    let b = g.rng.pick(cs).clone();
    let p = g.param().unwrap_or_else(|| "0.5".into());
    let forms = [
        "{p}*sin({a}) - 0.3*sin({b})",
        "{a} - 2*{b}",
        "cos({a}) + {b} - 1",
        "{a}*{b}",
        "{a}^2 + {b}^2 - 1",
        "{a} - {b}",
        "{p}*cos({a}) + 0.2*cos({b}) - 0.4",
        "0*{a}",
    ];
    g.rng
        .pick(&forms)
        .replace("{a}", &a)
        .replace("{b}", &b)
        .replace("{p}", &p)
}

/// A function of the coordinates (a pose entry): constant, linear or trigonometric.
fn pose_expr(g: &mut Gen<'_>, cs: &[String]) -> String {
    let a = g.rng.pick(cs).clone();
    let b = g.rng.pick(cs).clone();
    let p = g.magnitude();
    let forms = [
        "0",
        "{p}",
        "{a}",
        "-{a}",
        "{p}*cos({a})",
        "{p}*sin({a})",
        "{p}*cos({a}) + 0.3*cos({b})",
        "{a} + {b}",
        "{a} - pi/2",
        "{p}*{a}",
    ];
    g.rng
        .pick(&forms)
        .replace("{a}", &a)
        .replace("{b}", &b)
        .replace("{p}", &p)
}

/// Constraints as equations and as loop closures; `k` rows in all.
fn closures(
    g: &mut Gen<'_>,
    k: usize,
    vars: &[String],
    bodies: &[(String, bool)],
    spatial_points: bool,
) {
    let mut eqs = Vec::new();
    let mut loops = Vec::new();
    let mut left = k;
    while left > 0 {
        if !bodies.is_empty() && g.rng.chance(0.4) {
            let (a, sa) = g.rng.pick(bodies).clone();
            let (b, sb) = if g.rng.chance(0.3) {
                ("ground".to_string(), false)
            } else {
                g.rng.pick(bodies).clone()
            };
            let three = spatial_points || sa || sb;
            let dims = if three { 3 } else { 2 };
            let n = g.rng.between(1, left.min(dims));
            let all = ["x", "y", "z"];
            let axes: Vec<String> = all[..dims].iter().take(n).map(|s| s.to_string()).collect();
            let pa: Vec<String> = (0..if three || sa { 3 } else { 2 })
                .map(|_| g.coord())
                .collect();
            let pb: Vec<String> = (0..if three || sb { 3 } else { 2 })
                .map(|_| g.coord())
                .collect();
            loops.push(format!(
                "  - {{ a: {{ body: {}, point: {} }}, b: {{ body: {}, point: {} }}, axes: {} }}",
                q(&a),
                seq(&pa),
                q(&b),
                seq(&pb),
                seq(&axes)
            ));
            left -= n;
        } else {
            eqs.push(equation(g, vars));
            left -= 1;
        }
    }
    if !eqs.is_empty() {
        g.line(format!("constraints: {}", seq(&eqs)));
    }
    if !loops.is_empty() {
        g.line("loops:");
        for l in loops {
            g.line(l);
        }
    }
}

fn independent_of(g: &mut Gen<'_>, vars: &[String], k: usize) -> Vec<String> {
    let mut pool = vars.to_vec();
    let mut out = Vec::new();
    while out.len() < vars.len() - k {
        let i = g.rng.below(pool.len());
        out.push(pool.remove(i));
    }
    out
}

/// A closed chain of pose bodies in named coordinates.
fn pose_mechanism(g: &mut Gen<'_>) {
    let n = g.rng.between(1, 4);
    let mut used = Vec::new();
    let cs: Vec<String> = (0..n)
        .map(|i| fresh(g.rng, "c", i, P_AWKWARD, &mut used))
        .collect();
    let k = g.rng.below(n.min(4)); // 0..=min(3, n-1) constraints; 0 = no constraints
    let k = k.min(3);
    g.line(format!("coordinates: {}", seq(&cs)));
    let ind = independent_of(g, &cs, k);
    g.line(format!("independent: {}", seq(&ind)));
    let nb = g.rng.between(1, 4);
    let mut bodies = Vec::new();
    g.line("bodies:");
    for i in 0..nb {
        let name = fresh(g.rng, "b", i, P_AWKWARD, &mut used);
        let spatial = g.rng.chance(0.3);
        let mass = if g.rng.chance(0.15) {
            "0".to_string()
        } else {
            g.magnitude()
        };
        let mut fields = vec![format!("name: {}", q(&name))];
        if spatial {
            let pos = [pose_expr(g, &cs), pose_expr(g, &cs), pose_expr(g, &cs)];
            let mut pose = vec![format!("position: {}", seq(&pos))];
            match g.rng.below(3) {
                0 => {}
                1 => {
                    let steps: Vec<String> = (0..g.rng.between(1, 3))
                        .map(|_| {
                            format!(
                                "{{ {}: {} }}",
                                g.rng.pick(&["x", "y", "z"]),
                                q(&pose_expr(g, &cs))
                            )
                        })
                        .collect();
                    pose.push(format!("rotation: [{}]", steps.join(", ")));
                }
                _ => {
                    let c = g.rng.pick(&cs).clone();
                    pose.push(format!(
                        "matrix: [[{0}, {1}, 0], [{2}, {0}, 0], [0, 0, 1]]",
                        q(&format!("cos({c})")),
                        q(&format!("-sin({c})")),
                        q(&format!("sin({c})"))
                    ));
                }
            }
            fields.push(format!("pose: {{ {} }}", pose.join(", ")));
            fields.push(format!("mass: {}", q(&mass)));
            if g.rng.chance(0.5) {
                fields.push(format!("com: {}", g.vec3()));
            }
            if let Some(t) = g.inertia_tensor() {
                fields.push(format!("inertia: {t}"));
            }
        } else {
            let (x, y, a) = (pose_expr(g, &cs), pose_expr(g, &cs), pose_expr(g, &cs));
            fields.push(format!(
                "pose: {{ x: {}, y: {}, angle: {} }}",
                q(&x),
                q(&y),
                q(&a)
            ));
            fields.push(format!("mass: {}", q(&mass)));
            if g.rng.chance(0.5) {
                let c = [g.coord(), g.coord()];
                fields.push(format!("com: {}", seq(&c)));
            }
            if g.rng.chance(0.6) {
                let i = if g.rng.chance(0.2) {
                    "0".to_string()
                } else {
                    g.magnitude()
                };
                fields.push(format!("inertia: {}", q(&i)));
            }
        }
        g.line(format!("  - {{ {} }}", fields.join(", ")));
        bodies.push((name, spatial));
    }
    closures(g, k, &cs, &bodies, false);
    forces(g, &cs, &bodies);
    outputs(g, &cs);
    if g.rng.chance(0.3) {
        let act: Vec<String> = cs.iter().filter(|_| g.rng.chance(0.6)).cloned().collect();
        g.line(format!("actuated: {}", seq(&act)));
    }
}

fn forces(g: &mut Gen<'_>, cs: &[String], bodies: &[(String, bool)]) {
    if !g.rng.chance(0.5) {
        return;
    }
    g.line("forces:");
    let mut used = Vec::new();
    for i in 0..g.rng.between(1, 3) {
        let name = fresh(g.rng, "f", i, P_AWKWARD, &mut used);
        let (body, spatial) = g.rng.pick(bodies).clone();
        let c = g.rng.pick(cs).clone();
        let dims = if spatial { 3 } else { 2 };
        let mut fields = vec![format!("name: {}", q(&name)), format!("body: {}", q(&body))];
        let comp = |g: &mut Gen<'_>| match g.rng.below(4) {
            0 => "0".to_string(),
            1 => format!("-0.5*{c}_dot"),
            2 => format!("-{}*sign({c}_dot)", g.magnitude()),
            _ => g.magnitude(),
        };
        if g.rng.chance(0.7) {
            let f: Vec<String> = (0..dims).map(|_| comp(g)).collect();
            if g.rng.chance(0.5) {
                let p: Vec<String> = (0..dims).map(|_| g.coord()).collect();
                fields.push(format!("point: {}", seq(&p)));
            }
            fields.push(format!("force: {}", seq(&f)));
        } else if spatial {
            let t: Vec<String> = (0..3).map(|_| comp(g)).collect();
            fields.push(format!("torque: {}", seq(&t)));
        } else {
            fields.push(format!("torque: {}", q(&comp(g))));
        }
        g.line(format!("  - {{ {} }}", fields.join(", ")));
    }
}

fn outputs(g: &mut Gen<'_>, cs: &[String]) {
    if !g.rng.chance(0.5) {
        return;
    }
    g.line("outputs:");
    let mut used = Vec::new();
    if g.rng.chance(0.1) {
        // An output and another output named like its rate.
        used.extend(["x".to_string(), "x_rate".to_string()]);
        let (a, b) = (pose_expr(g, cs), pose_expr(g, cs));
        g.line(format!("  x: {}", q(&a)));
        g.line(format!("  x_rate: {}", q(&b)));
    }
    for i in 0..g.rng.between(1, 3) {
        let name = fresh(g.rng, "out", i, 0.25, &mut used);
        let e = pose_expr(g, cs);
        g.line(format!("  {}: {}", q(&name), q(&e)));
    }
}

/// Which kind of model a random case is.
pub const KINDS: [&str; 4] = ["serial", "tree", "joint mechanism", "pose mechanism"];

/// The `i`-th random case of the run with `seed`.
pub fn random_case(seed: u64, i: usize) -> Case {
    let mut rng = Rng::for_case(seed, i as u64);
    let kind = rng.below(KINDS.len());
    let name = if rng.chance(0.25) {
        names::awkward(&mut rng)
    } else {
        format!("model{i}")
    };
    let mut g = Gen {
        rng: &mut rng,
        params: Vec::new(),
        out: String::new(),
    };
    g.header(&name);
    let mut tree_joints = None;
    match kind {
        0 | 1 => {
            let (joints, links) = joints_and_links(&mut g, kind == 1);
            tasks(&mut g, &joints, &links);
            tree_joints = Some(joints);
        }
        2 => {
            let (joints, links) = joints_and_links(&mut g, true);
            let n = joints.len();
            let k = g.rng.below(n.min(4)).min(3);
            let ind = independent_of(&mut g, &joints, k);
            g.line(format!("independent: {}", seq(&ind)));
            let bodies: Vec<(String, bool)> = links.iter().map(|l| (l.clone(), true)).collect();
            closures(&mut g, k, &joints, &bodies, true);
        }
        _ => pose_mechanism(&mut g),
    }
    let (yaml, mimic) = match tree_joints {
        Some(joints) => add_mimics(g.out, &joints, seed, i),
        None => (g.out, false),
    };
    let kind = if mimic {
        format!("{}, mimic", KINDS[kind])
    } else {
        KINDS[kind].to_string()
    };
    Case {
        label: format!("random #{i} ({kind}, seed {seed:#x})"),
        yaml,
        compile_baked: true,
    }
}

/// Mimic joints (issue 13) on about half of the serial and tree cases, drawn from a stream of
/// their own so that every other draw, and so every case without them, stays as it was: some
/// joint lines get `mimic:` of an earlier joint (rarely a later one, which may close a cycle:
/// E0027), with a constant multiplier and offset.
fn add_mimics(yaml: String, joints: &[String], seed: u64, i: usize) -> (String, bool) {
    let mut rng = Rng::for_case(seed ^ 0x313c_0005, i as u64);
    if joints.len() < 2 || !rng.chance(0.5) {
        return (yaml, false);
    }
    let mut out = String::with_capacity(yaml.len() + 64);
    let (mut in_joints, mut j, mut added) = (false, 0, false);
    for line in yaml.lines() {
        if line == "joints:" {
            in_joints = true;
        } else if in_joints && !line.starts_with("  - {") {
            in_joints = false;
        }
        let mut line = line.to_string();
        if in_joints && line.starts_with("  - {") {
            if j > 0 && line.ends_with(" }") && rng.chance(0.5) {
                let master = if rng.chance(0.9) {
                    rng.below(j)
                } else {
                    rng.below(joints.len())
                };
                let a = rng.pick(&["-1", "1", "0.5", "-2.5", "1e-3"]);
                let b = rng.pick(&["0", "0.1", "-0.7"]);
                line.truncate(line.len() - 2);
                line.push_str(&format!(
                    ", mimic: {{ joint: {}, multiplier: {a}, offset: {b} }} }}",
                    q(&joints[master])
                ));
                added = true;
            }
            j += 1;
        }
        out.push_str(&line);
        out.push('\n');
    }
    (out, added)
}
