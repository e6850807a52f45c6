//! Synthetic serial chains for scaling studies: `n` revolute joints with alternating
//! perpendicular axes (a spatial chain, so no link decouples), generic COMs and inertias.

use crate::Error;

/// Most links of a synthetic chain (`iqv synth N`, `iqv stats --synthetic N`). Generation time
/// grows polynomially with the links (a 64-link chain takes seconds, `stats` builds every chain
/// up to N); the chains exist for scaling studies, where 64 is well past any real arm, so the
/// bound is fixed rather than configurable.
pub const MAX_SYNTHETIC_DOF: usize = 64;

/// Checks the size of a synthetic chain: `1..=`[`MAX_SYNTHETIC_DOF`].
pub fn check_dof(n: usize) -> Result<(), Error> {
    if (1..=MAX_SYNTHETIC_DOF).contains(&n) {
        Ok(())
    } else {
        Err(Error::Usage(format!(
            "a synthetic chain has 1 to {MAX_SYNTHETIC_DOF} links, got {n}"
        )))
    }
}

/// Model YAML for an `n`-link synthetic chain named `chain<n>`.
pub fn chain_yaml(n: usize) -> String {
    let mut s = format!(
        "name: chain{n}\ndoc: Synthetic {n}-link spatial chain (alternating twists) for scaling studies.\ngravity: [0, 0, -9.81]\nparameters:\n"
    );
    for i in 1..=n {
        let f = i as f64;
        s.push_str(&format!(
            "  l{i}: {:?}\n  m{i}: {:?}\n  cx{i}: {:?}\n  cy{i}: {:?}\n  ixx{i}: {:?}\n  iyy{i}: {:?}\n  izz{i}: {:?}\n",
            0.3 + 0.01 * f,
            2.0 + 0.1 * f,
            -0.1 - 0.005 * f,
            0.01 * f,
            0.02 + 0.001 * f,
            0.03 + 0.001 * f,
            0.025 + 0.001 * f,
        ));
    }
    s.push_str("joints:\n");
    for i in 1..=n {
        let alpha = if i % 2 == 1 { "pi/2" } else { "-pi/2" };
        s.push_str(&format!(
            "  - {{ name: q{i}, type: revolute, dh: {{ a: l{i}, alpha: {alpha}, d: 0.05 }} }}\n"
        ));
    }
    s.push_str("links:\n");
    for i in 1..=n {
        s.push_str(&format!(
            "  - {{ name: link{i}, joint: q{i}, mass: m{i}, com: [cx{i}, cy{i}, 0.01], inertia: {{ xx: ixx{i}, yy: iyy{i}, zz: izz{i} }} }}\n"
        ));
    }
    s
}
