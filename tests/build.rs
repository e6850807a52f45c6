//! Baked-parameter builds of two bundled models, for the benchmarks (parameters folded into
//! constants, as `Config::bake_parameters(true)` gives a downstream crate), and the UR10 as
//! imported from its URDF (`models/ur10.yaml`, run-time parameters), for the usability tests,
//! the mimic-joint gripper fixture (`models/gripper.yaml`), its floating-base counterpart
//! (`models/floating_gripper.yaml`: mimic joints on a floating trunk) and a fixed-base quadruped tree
//! (`models/quadruped12.yaml`, dynamics and forward dynamics only); the floating-base Unitree Go1
//! (`fixtures/floating/go1.yaml`, its vendored `import-urdf --floating` text with four foot
//! tasks appended) with its dynamics, leg and foot frames and tasks, for the oracle comparison;
//! the bundled floating solo12 with its regressor (opt-in, not in `generated/`: it would double
//! the bundled module), for the floating-regressor tests; and the PUMA 560 with ABA forced and
//! solo12 with `LᵀDL` forced (`Config::forward_algorithm`: each the algorithm its count did not
//! choose; modules `puma560_aba`, `solo12_ltdl`, dynamics and forward dynamics only), for the
//! forward-dynamics test and bench that measure the count's choice against the other.
fn main() -> Result<(), iqv_compiler::Error> {
    let baked = ["../models/puma560.yaml", "../models/panda.yaml"];
    let imported = [
        "models/ur10.yaml",
        "models/gripper.yaml",
        "models/floating_gripper.yaml",
        "models/quadruped12.yaml",
    ];
    let go1 = "fixtures/floating/go1.yaml";
    let solo12 = "../models/solo12.yaml";
    for m in baked.iter().chain(&imported).chain([&go1, &solo12]) {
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
    // The fixture stays byte for byte the importer's output: the contact points (its merged
    // foot links, named frames) are added here.
    let text = std::fs::read_to_string(go1).expect("the go1 fixture is readable");
    let path = std::path::Path::new(&out).join("go1_with_feet.yaml");
    let feet = ["FR", "FL", "RR", "RL"]
        .map(|l| {
            let t = l.to_lowercase();
            format!("  {t}_foot: {{ link: {l}_foot, coordinates: [x, y, z], dimension: 3 }}\n")
        })
        .concat();
    std::fs::write(&path, format!("{text}tasks:\n{feet}")).expect("OUT_DIR is writable");
    // The twelve link frames and the four feet, not the 30 sensor and rotor frames (fixed on
    // the base or a link, they would double the module and the crate's build time).
    let mut only: Vec<String> = vec!["dynamics".into(), "tasks".into()];
    for leg in ["FR", "FL", "RR", "RL"] {
        for link in ["hip", "thigh", "calf", "foot"] {
            only.push(format!("frame:{leg}_{link}"));
        }
    }
    iqv_compiler::Config::new()
        .out_dir(&out)
        .cargo_directives(false)
        .quantities(&only)
        .compile(&[path])?;
    let only: Vec<String> = [
        "dynamics",
        "mass_matrix_dot",
        "coriolis_matrix",
        "regressor",
    ]
    .map(String::from)
    .to_vec();
    iqv_compiler::Config::new()
        .out_dir(&out)
        .cargo_directives(false)
        .quantities(&only)
        .compile(&[solo12])?;
    let forced = [
        (
            "../models/puma560.yaml",
            "puma560",
            iqv_compiler::ForwardAlgorithm::Aba,
        ),
        (solo12, "solo12", iqv_compiler::ForwardAlgorithm::Ltdl),
    ];
    for (model, name, alg) in forced {
        // The same model under a module name of its own (`name:` is the module).
        let text = std::fs::read_to_string(model).expect("the bundled model is readable");
        let renamed = format!("{name}_{}", alg.name());
        let text = text.replacen(
            &format!("\nname: {name}\n"),
            &format!("\nname: {renamed}\n"),
            1,
        );
        assert!(
            text.contains(&format!("\nname: {renamed}\n")),
            "{model}: no `name: {name}` line"
        );
        let path = std::path::Path::new(&out).join(format!("{renamed}.yaml"));
        std::fs::write(&path, text).expect("OUT_DIR is writable");
        iqv_compiler::Config::new()
            .out_dir(&out)
            .cargo_directives(false)
            .quantities(&["dynamics", "forward_dynamics"])
            .forward_algorithm(alg)
            .compile(&[path])?;
    }
    Ok(())
}
