"""Writes the scratch Rust crate of the benchmark (called by run.sh).

    python mkcrate.py CRATE_DIR RUNTIME_DIR ROBOT...

Expects CRATE_DIR/src/rt/ROBOT.rs and CRATE_DIR/src/baked/ROBOT.rs (`iqv generate` without and
with --bake) and writes Cargo.toml, .cargo/config.toml and src/robots.rs. The model type and its
degree of freedom are read from the generated `impl Dynamics<N> for Type` line, the parameter
counts from `impl StandardRegressor<N, P>` and `impl BaseRegressor<N, B>`.
"""

import os
import re
import sys

CARGO_TOML = """\
[package]
name = "gen_bench"
version = "0.0.0"
edition = "2021"
publish = false

# Its own workspace: the crate lives under the iqv repository's target directory.
[workspace]

[dependencies]
iqv-runtime = {{ path = "{runtime}" }}
# clock_gettime(CLOCK_THREAD_CPUTIME_ID), as the C++ harness times.
libc = "0.2"

[profile.release]
opt-level = 3
# One codegen unit, as the C++ harness is one translation unit.
codegen-units = 1
debug = false
"""

# target-cpu=native here rather than in RUSTFLAGS, so it applies to this crate's builds only.
CARGO_CONFIG = """\
[build]
rustflags = ["-C", "target-cpu=native"]
"""

ALLOW = (
    "#[allow(clippy::all, clippy::pedantic, unused_variables, unused_imports, dead_code, "
    "non_snake_case, unused_parens, unused_mut)]"
)


def write_if_changed(path, text):
    """Leaves an unchanged file alone, so cargo does not rebuild the crate for nothing."""
    try:
        if open(path).read() == text:
            return
    except FileNotFoundError:
        pass
    with open(path, "w") as f:
        f.write(text)


def model_type(path):
    """(type, DOF, standard parameter count, base parameter count) of a generated module."""
    text = open(path).read()
    m = re.search(r"impl\s+(?:[\w:]+::)?Dynamics\s*<\s*(\d+)\s*>\s+for\s+(\w+)", text)
    if not m:
        sys.exit(f"{path}: no `impl Dynamics<N> for Type` found")
    ty, n = m.group(2), int(m.group(1))
    counts = []
    for trait in ("StandardRegressor", "BaseRegressor"):
        r = re.search(rf"impl\s+(?:[\w:]+::)?{trait}\s*<\s*{n}\s*,\s*(\d+)\s*>\s+for\s+{ty}\b", text)
        if not r:
            sys.exit(f"{path}: no `impl {trait}<{n}, _> for {ty}` (generate with the `regressor` group)")
        counts.append(int(r.group(1)))
    return ty, n, counts[0], counts[1]


def main():
    crate, runtime, robots = sys.argv[1], sys.argv[2], sys.argv[3:]
    os.makedirs(os.path.join(crate, ".cargo"), exist_ok=True)
    write_if_changed(os.path.join(crate, "Cargo.toml"), CARGO_TOML.format(runtime=os.path.abspath(runtime)))
    write_if_changed(os.path.join(crate, ".cargo", "config.toml"), CARGO_CONFIG)
    mods, arms = [], []
    for robot in robots:
        ty, n, p, b = model_type(os.path.join(crate, "src", "rt", f"{robot}.rs"))
        ty_b, n_b, p_b, b_b = model_type(os.path.join(crate, "src", "baked", f"{robot}.rs"))
        if n != n_b:
            sys.exit(f"{robot}: run-time model {ty}<{n}> but baked {ty_b}<{n_b}>")
        for mode in ("rt", "baked"):
            mods.append(f'#[path = "{mode}/{robot}.rs"]\n{ALLOW}\n#[rustfmt::skip]\nmod {mode}_{robot};')
        arms.append(f'        "{robot}" => bench!(rt_{robot}::{ty}, baked_{robot}::{ty_b}, {n}, ({p}, {b}), ({p_b}, {b_b}), args),')
    text = "// Written by tests/pinocchio/mkcrate.py.\nuse super::*;\n\n"
    text += "\n".join(mods) + "\n\n"
    text += "pub fn run(robot: &str, args: (&str, &str, &str)) -> bool {\n    match robot {\n"
    text += "\n".join(arms) + "\n        _ => return false,\n    }\n    true\n}\n"
    write_if_changed(os.path.join(crate, "src", "robots.rs"), text)


if __name__ == "__main__":
    main()
