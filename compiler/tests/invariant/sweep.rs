//! A name sweep: one tiny model per (slot, name), the name in that one slot and ordinary names
//! elsewhere, so that each name that `check` accepts in a slot reaches rustc once (the random
//! models draw awkward names too, but by chance). Slots: model, parameter, joint, link, task
//! (a 1-DOF arm) and coordinate, body, force, output (a 2-coordinate planar mechanism).

use super::names::{self, GENERATED, KEYWORDS, UNDERSCORES};
use super::{q, Case, Rng};

const ARM: &str = r#"name: {M}
parameters: { {P}: 0.5 }
joints:
  - { name: {J}, type: revolute, dh: { a: {P} } }
links:
  - { name: {L}, joint: {J}, mass: 1, com: [-0.25, 0, 0], inertia: { xx: 0.01, yy: 0.02, zz: 0.02 } }
tasks:
  {T}: { link: {L}, coordinates: [x, y, {J}] }
"#;

const MECHANISM: &str = r#"name: {M}
parameters: { {P}: 0.5 }
coordinates: [{C}, c2]
independent: [{C}]
constraints: ["sin(c2) - 0.5*sin({C})"]
bodies:
  - { name: {B}, pose: { x: "{P}*cos({C})", y: "{P}*sin({C})", angle: {C} }, mass: 1, inertia: 0.1 }
  - { name: b2, pose: { x: 0, y: 0, angle: c2 }, mass: 1, inertia: 0.1 }
forces:
  - { name: {F}, body: {B}, torque: "-0.1*{C}_dot" }
outputs:
  {O}: "{C} + 1"
"#;

// The constraint is nonlinear in `c2` so that `Φ_p` is not a constant (a constant determinant
// is its own defect class, found by the random models; here it would only add noise).

/// (placeholder, default, template) per slot.
const SLOTS: [(&str, &str, &str); 9] = [
    ("model", "M", ARM),
    ("parameter", "P", ARM),
    ("joint", "J", ARM),
    ("link", "L", ARM),
    ("task", "T", ARM),
    ("coordinate", "C", MECHANISM),
    ("body", "B", MECHANISM),
    ("force", "F", MECHANISM),
    ("output", "O", MECHANISM),
];

const DEFAULTS: [(&str, &str); 9] = [
    ("M", "sweep"),
    ("P", "len"),
    ("J", "j1"),
    ("L", "link1"),
    ("T", "tip"),
    ("C", "c1"),
    ("B", "b1"),
    ("F", "f1"),
    ("O", "out1"),
];

/// Names every run sweeps: the ones issue 11 reports and their neighbours.
pub const PRIORITY: &[&str] = &[
    "gen",
    "_1",
    "__",
    "_a",
    "iqv_runtime",
    "params",
    "new",
    "default",
    "mechanism",
    "dynamics",
    "constraints",
    "x_rate",
    "p",
    "q",
    "out",
    "sin",
    "t0",
    "dof",
    "core",
    "std",
    "self_",
    "option",
];

fn instantiate(template: &str, slot: &str, name: &str) -> String {
    let mut s = template.to_string();
    for (ph, default) in DEFAULTS {
        let v = if ph == slot { name } else { default };
        // `{P}*cos(…)` and `{C}_dot` sit inside expression strings: the raw name goes there,
        // a quoted one everywhere else.
        s = s.replace(&format!("\"{{{ph}}}"), &format!("\"{v}"));
        s = s.replace(&format!("*{{{ph}}}"), &format!("*{v}"));
        s = s.replace(&format!("({{{ph}}})"), &format!("({v})"));
        s = s.replace(&format!("{{{ph}}}_dot"), &format!("{v}_dot"));
        s = s.replace(&format!("{{{ph}}}"), &q(v));
    }
    s
}

/// The sweep: `PRIORITY` plus `extra` names drawn with `seed` in every slot; with `full`, every
/// name of every set.
pub fn sweep_cases(seed: u64, extra: usize, full: bool) -> Vec<Case> {
    let mut list: Vec<String> = PRIORITY.iter().map(|s| s.to_string()).collect();
    if full {
        for n in KEYWORDS
            .iter()
            .chain(UNDERSCORES)
            .chain(GENERATED)
            .chain(names::EXOTIC)
        {
            list.push(n.to_string());
        }
    } else {
        let mut rng = Rng::for_case(seed ^ 0x5eed, 0);
        for _ in 0..extra {
            list.push(names::awkward(&mut rng));
        }
    }
    let mut seen = Vec::new();
    list.retain(|n| {
        let fresh = !seen.contains(n);
        seen.push(n.clone());
        fresh
    });
    let mut out = Vec::new();
    for (what, ph, template) in SLOTS {
        for n in &list {
            out.push(Case {
                label: format!("sweep: {what} named {n:?}"),
                yaml: instantiate(template, ph, n),
                compile_baked: full,
            });
        }
    }
    out
}
