//! Baked-parameter builds of two bundled models, for the benchmarks (parameters folded into
//! constants, as `Config::bake_parameters(true)` gives a downstream crate), and the UR10 as
//! imported from its URDF (`models/ur10.yaml`, run-time parameters), for the usability tests,
//! the mimic-joint gripper fixture (`models/gripper.yaml`) and a fixed-base quadruped tree
//! (`models/quadruped12.yaml`, dynamics and forward dynamics only).
fn main() -> Result<(), iqv_compiler::Error> {
    let baked = ["../models/puma560.yaml", "../models/panda.yaml"];
    let imported = [
        "models/ur10.yaml",
        "models/gripper.yaml",
        "models/quadruped12.yaml",
    ];
    for m in baked.iter().chain(&imported) {
        println!("cargo:rerun-if-changed={m}");
    }
    // Directives off: the PUMA's documented triangle-inequality warning is not news here.
    let out = std::env::var("OUT_DIR").expect("run by cargo");
    iqv_compiler::Config::new()
        .out_dir(&out)
        .bake_parameters(true)
        .cargo_directives(false)
        .compile(&baked)?;
    iqv_compiler::Config::new()
        .out_dir(&out)
        .cargo_directives(false)
        .compile(&imported)?;
    Ok(())
}
