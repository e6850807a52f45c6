//! `iqv`: generate, check and inspect mechanism models, and plot simulation logs, from the
//! command line.

mod plot;
mod progress;

use clap::{Args, Parser, Subcommand, ValueEnum};
use iqv_compiler::input::{self, Limits};
use iqv_compiler::output::check_unique_generated;
use iqv_compiler::Generated;
use iqv_compiler::{
    display_path,
    emit::{stats, step_cost},
    regenerate, synthetic, Error, GenerateOptions,
};
use progress::Stages;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

#[derive(Parser, Debug)]
#[command(
    name = "iqv",
    version,
    about = "Compile YAML mechanism descriptions into unrolled Rust dynamics"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Largest input file in bytes (default 1 MiB).
    #[arg(long, global = true, default_value_t = input::MAX_INPUT_BYTES)]
    max_input_bytes: u64,
    /// Largest YAML size after alias expansion, in nodes plus scalar bytes (default 2 Mi).
    #[arg(long, global = true, default_value_t = input::MAX_YAML_EXPANSION)]
    max_yaml_expansion: u64,
}

/// Which quantities to generate (names as in the model file's `generate:` list), and in which
/// scalar.
#[derive(Args, Debug, Clone, Default)]
struct Select {
    /// Generate only these (comma-separated), replacing the model's `generate:` list:
    /// dynamics, forward_dynamics, inverse_mass_matrix, mass_matrix_dot, coriolis_matrix, factorizations, frames,
    /// tasks, constraints, all (every default group), regressor (opt-in), frame:<link>,
    /// task:<name>.
    #[arg(long, value_delimiter = ',', value_name = "QUANTITIES")]
    only: Option<Vec<String>>,
    /// Leave these out (comma-separated, same names).
    #[arg(long, value_delimiter = ',', value_name = "QUANTITIES")]
    skip: Vec<String>,
    /// Floating-point type of the generated code: f64, or f32 for single-precision FPUs
    /// (constants rounded once; the regressor is not available).
    #[arg(long, default_value = "f64", value_name = "f32|f64")]
    scalar: iqv_compiler::Scalar,
    /// Forward-dynamics algorithm: auto (the cheaper by exact operation count), or forced: ltdl
    /// (`M = LᵀDL` from the tips) or aba (articulated-body algorithm).
    #[arg(long, default_value = "auto", value_name = "auto|ltdl|aba")]
    forward_algorithm: iqv_compiler::ForwardAlgorithm,
}

impl Select {
    fn options(self, bake: bool) -> GenerateOptions {
        GenerateOptions {
            bake_parameters: bake,
            only: self.only,
            skip: self.skip,
            scalar: self.scalar,
            forward_algorithm: self.forward_algorithm,
            ..GenerateOptions::default()
        }
    }
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Generate Rust modules; to a directory with -o, else to stdout.
    Generate {
        /// Model files (YAML).
        #[arg(required = true)]
        models: Vec<PathBuf>,
        /// Output directory (one `<name>.rs` per model).
        #[arg(short, long)]
        out_dir: Option<PathBuf>,
        /// Bake parameter defaults into the code as constants.
        #[arg(long)]
        bake: bool,
        /// Print no summary or progress on stderr.
        #[arg(short, long)]
        quiet: bool,
        /// Print every generation stage on stderr (by default only once a model has taken
        /// more than a second).
        #[arg(long, conflicts_with = "quiet")]
        progress: bool,
        #[command(flatten)]
        select: Select,
    },
    /// Validate models and print diagnostics; exit 1 if any has an error.
    Check {
        #[arg(required = true)]
        models: Vec<PathBuf>,
        /// Check for baked parameters, as `generate --bake` compiles them (constants folded with
        /// the parameter defaults, so e.g. a zero default mass makes M singular).
        #[arg(long)]
        bake: bool,
        #[command(flatten)]
        select: Select,
    },
    /// Operation counts per generated function.
    Stats {
        /// Model files (YAML).
        models: Vec<PathBuf>,
        /// Also synthetic chains with 2..=N joints (N <= 64).
        #[arg(long)]
        synthetic: Option<usize>,
        /// Bake parameters (counts without run-time parameter arithmetic).
        #[arg(long)]
        bake: bool,
        /// Print every model's generation stages on stderr (by default only once the command
        /// has taken more than a second).
        #[arg(long)]
        progress: bool,
        #[command(flatten)]
        select: Select,
    },
    /// Regenerate `generated/` from `models/` (with --check: list stale files, exit 1 if any).
    Regenerate {
        #[arg(long)]
        check: bool,
        /// Workspace root (default: the current directory).
        #[arg(long, default_value = ".")]
        root: PathBuf,
        /// Print every model's generation stages on stderr (by default only once the command
        /// has taken more than a second).
        #[arg(long)]
        progress: bool,
    },
    /// Convert a URDF file into a model YAML.
    ImportUrdf {
        urdf: PathBuf,
        /// Output file (default: stdout).
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Model name (default: from the URDF robot name).
        #[arg(long)]
        name: Option<String>,
        /// Import only the chain from this link...
        #[arg(long)]
        base_link: Option<String>,
        /// ...to this link.
        #[arg(long)]
        tip_link: Option<String>,
        /// Make joint and inertial origin angles within TOL rad of a multiple of π/2 exact
        /// (e.g. 1e-4; at most 0.01). Changes the model by up to TOL: each change is printed
        /// and written in the model's doc. Off by default.
        #[arg(long, value_name = "TOL")]
        snap_angles: Option<f64>,
        /// Also write the URDF with the snapped angles here (for other tools to load).
        #[arg(long, value_name = "PATH", requires = "snap_angles")]
        snapped_urdf: Option<PathBuf>,
        /// Link masses, centres of mass and inertias: named parameters (`m_<link>`, …) while
        /// they fit in the 1000-parameter limit, numbers past it with a warning (`auto`); or
        /// always `named` (past the limit the model does not load, E0046), or always `inline`.
        #[arg(long, value_enum, default_value_t = InertialsArg::Auto)]
        inertials: InertialsArg,
        /// `<mimic>` joints: `reduce` writes the coupling as the model's `mimic:` (the joint is
        /// no coordinate; needs its master joint imported, else it stays independent), or
        /// `independent` keeps every joint a coordinate, the coupling not enforced (as
        /// Pinocchio loads a URDF). A warning on stderr names each mimic joint either way.
        #[arg(long, value_enum, default_value_t = MimicArg::Reduce)]
        mimic: MimicArg,
        /// A free-floating base (`base: floating`): the base link is a root body with six
        /// degrees of freedom, carrying its mass and that of the links fixed to it (default: the
        /// fixed ground, its mass dropped). A URDF `floating` joint on the root link makes its
        /// child that body.
        #[arg(long)]
        floating: bool,
        /// Print every stage on stderr (by default only once the import has taken more than a
        /// second).
        #[arg(long)]
        progress: bool,
    },
    /// Print the YAML of a synthetic N-link spatial chain (for scaling studies; N <= 64).
    Synth { dof: usize },
    /// Print a joint tree's standard parameters and base-parameter grouping (issue 12).
    BaseParams {
        /// Model files (YAML).
        #[arg(required = true)]
        models: Vec<PathBuf>,
        /// Coefficients from the parameter defaults (numbers) instead of expressions.
        #[arg(long)]
        bake: bool,
        /// Print every stage on stderr (by default only once the command has taken more than a
        /// second).
        #[arg(long)]
        progress: bool,
    },
    /// Draw a simulation log (CSV, as the runtime's `write_csv` writes it) as an SVG figure:
    /// one panel per channel family (`q1..qN` → `q`), units from `name [unit]` headers,
    /// channels with unit `phase` shaded where non-zero.
    Plot {
        /// The log (CSV).
        log: PathBuf,
        /// The SVG to write (through a temporary file renamed into place).
        #[arg(short, long)]
        output: PathBuf,
        /// Channels to draw (comma-separated names or patterns with `*` and `?`, e.g.
        /// `q*,tau1`); default: every channel but the x axis and the phases.
        #[arg(long, value_delimiter = ',', value_name = "CHANNELS")]
        channels: Vec<String>,
        /// One panel of these channels (comma-separated patterns); repeat for more panels.
        #[arg(long = "panel", value_name = "CHANNELS", conflicts_with = "channels")]
        panels: Vec<String>,
        /// The x channel (default `t`, else the first column).
        #[arg(long)]
        x: Option<String>,
        /// Also shade where these channels are non-zero (comma-separated patterns).
        #[arg(long, value_delimiter = ',', value_name = "CHANNELS")]
        shade: Vec<String>,
        /// Figure title (default: the log's file name).
        #[arg(long)]
        title: Option<String>,
        /// Draw every sample (by default a long log is thinned to the extremes of 2000
        /// stretches per channel, which looks the same and keeps the SVG small).
        #[arg(long)]
        full_resolution: bool,
        /// Print every stage on stderr (by default only once the command has taken more than a
        /// second).
        #[arg(long)]
        progress: bool,
    },
}

/// `iqv base-params`: the standard parameters (with the model's values) and every base
/// parameter as a combination of them.
fn base_params(
    models: &[PathBuf],
    bake: bool,
    limits: &Limits,
    stages: &Stages,
) -> Result<ExitCode, Error> {
    use iqv_compiler::expr::Sym;
    let mut ok = true;
    for m in models {
        stages.stage(&format!("{}: reading", m.display()));
        let (model, warnings) = input::load_model_with(m, limits)?;
        eprint!("{}", warnings.render());
        stages.stage(&format!(
            "{}: deriving the regressor and its base parameters",
            m.display()
        ));
        let Some(r) = iqv_compiler::dynamics::regressor::derive(&model, bake) else {
            let (code, what) = if model.has_mimic() {
                ("E0105", "a model with mimic joints")
            } else {
                ("E0102", "a closed-chain mechanism")
            };
            eprintln!(
                "error[{code}]: {}: the regressor is not available for {what}",
                m.display()
            );
            ok = false;
            continue;
        };
        let defaults: Vec<f64> = model.params.iter().map(|p| p.default).collect();
        let pi = r.graph.eval(&r.standard_values, &|s| match s {
            Sym::Param(i) => defaults.get(i as usize).copied().unwrap_or(0.0),
            _ => 0.0,
        });
        println!(
            "{}: {} DOF, p = {} standard parameters, b = {} base parameters",
            model.name,
            r.dof,
            r.standard_values.len(),
            r.base.len()
        );
        println!("standard parameters (link frame, about its origin; model values):");
        for (k, (name, v)) in r.standard_names.iter().zip(&pi).enumerate() {
            println!("  π[{k:>3}] {name:<16} {v:>14.6e}");
        }
        println!("base parameters (grouped values in each joint's motion frame):");
        for l in iqv_compiler::emit::regressor::base_parameter_lines(&model, &r) {
            println!("  {l}");
        }
    }
    Ok(if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let limits = Limits {
        max_input_bytes: cli.max_input_bytes,
        max_yaml_expansion: cli.max_yaml_expansion,
    };
    match run(cli.command, &limits) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}

/// Reads and compiles one model file under `limits`; the file name and text come back for the
/// duplicate-module check.
fn compile_file(
    path: &Path,
    opts: &GenerateOptions,
    limits: &Limits,
) -> Result<(String, String, Generated), Error> {
    let source = input::read_source(path, limits)?;
    let file = display_path(path);
    let g = input::generate_str_with(&file, &source, opts, limits)?;
    Ok((file, source, g))
}

fn run(cmd: Command, limits: &Limits) -> Result<ExitCode, Error> {
    match cmd {
        Command::BaseParams {
            models,
            bake,
            progress,
        } => base_params(
            &models,
            bake,
            limits,
            &Stages::new("base-params", progress, false),
        ),
        Command::Plot {
            log,
            output,
            channels,
            panels,
            x,
            shade,
            title,
            full_resolution,
            progress,
        } => {
            let stages = Stages::new(log.display().to_string(), progress, false);
            plot::run(
                plot::Request {
                    log,
                    output,
                    channels,
                    panels,
                    x,
                    shade,
                    title,
                    full_resolution,
                },
                &stages,
            )?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Generate {
            models,
            out_dir,
            bake,
            quiet,
            progress,
            select,
        } => {
            let base = select.options(bake);
            let mut all = Vec::new();
            let mut times = Vec::new();
            let mut failed = Vec::new();
            for m in &models {
                let t = Instant::now();
                let opts = GenerateOptions {
                    progress: (!quiet)
                        .then(|| progress::per_file(&m.display().to_string(), progress)),
                    ..base.clone()
                };
                match compile_file(m, &opts, limits) {
                    Ok(x) => {
                        all.push(x);
                        times.push(t.elapsed());
                    }
                    Err(Error::Model(r)) => failed.extend(r),
                    Err(e) => return Err(e),
                }
            }
            if !failed.is_empty() {
                return Err(Error::Model(failed));
            }
            // Also for stdout: two modules of one name in one stream are as broken.
            check_unique_generated(&all)?;
            for ((file, source, g), elapsed) in all.iter().zip(&times) {
                eprint!("{}", g.warnings.render());
                let dest = match &out_dir {
                    Some(dir) => {
                        let path = dir.join(format!("{}.rs", g.module));
                        let changed = iqv_compiler::write_if_changed(&path, g.code.as_bytes())?;
                        format!(
                            "{}{}",
                            path.display(),
                            if changed { "" } else { " (unchanged)" }
                        )
                    }
                    None => {
                        let mut out = std::io::stdout().lock();
                        let _ = out.write_all(g.code.as_bytes());
                        "stdout".to_string()
                    }
                };
                if !quiet {
                    summary(g, &dof_label(file, source, g.dof), &dest, *elapsed);
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Check {
            models,
            bake,
            select,
        } => {
            let mut ok = true;
            let opts = select.options(bake);
            for m in &models {
                match input::check_with(m, &opts, limits) {
                    Ok((model, warnings)) => {
                        eprint!("{}", warnings.render());
                        println!(
                            "{}: ok ({} {}, {} parameters, {} warning{})",
                            m.display(),
                            model.dof(),
                            if model.mechanism.is_some() || model.has_mimic() {
                                "coordinates"
                            } else {
                                "joints"
                            },
                            model.params.len(),
                            warnings.diagnostics.len(),
                            if warnings.diagnostics.len() == 1 {
                                ""
                            } else {
                                "s"
                            }
                        );
                    }
                    Err(e) => {
                        ok = false;
                        eprintln!("{e}");
                    }
                }
            }
            Ok(if ok {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            })
        }
        Command::Stats {
            models,
            synthetic,
            bake,
            progress,
            select,
        } => {
            let opts = select.options(bake);
            let printer = progress::per_model("stats", progress);
            let with_progress = |name: String| GenerateOptions {
                progress: Some(iqv_compiler::Progress(std::sync::Arc::new({
                    let printer = printer.clone();
                    move |stage: &str| printer.stage(&format!("{name}: {stage}"))
                }))),
                ..opts.clone()
            };
            if let Some(max) = synthetic {
                synthetic::check_dof(max)?;
            }
            let mut rows: Vec<(String, Generated, std::time::Duration)> = Vec::new();
            for m in &models {
                let t = Instant::now();
                let (_, _, g) = compile_file(m, &with_progress(m.display().to_string()), limits)?;
                rows.push((m.display().to_string(), g, t.elapsed()));
            }
            if let Some(max) = synthetic {
                for n in 2..=max {
                    let t = Instant::now();
                    let g = iqv_compiler::generate_str(
                        &format!("chain{n}.yaml"),
                        &synthetic::chain_yaml(n),
                        &with_progress(format!("synthetic chain{n}")),
                    )?;
                    rows.push((format!("synthetic chain{n}"), g, t.elapsed()));
                }
            }
            for (name, g, elapsed) in &rows {
                println!(
                    "{name}: {} DOF, {} graph nodes, generated in {:.1} ms",
                    g.dof,
                    g.graph_nodes,
                    elapsed.as_secs_f64() * 1e3
                );
                println!("  {:<22}{}", "function", stats::HEADER);
                for (f, s) in &g.stats {
                    println!("  {f:<22}{s}");
                }
                print_step_rows(g);
            }
            if rows.len() > 1 {
                println!(
                    "\nsummary (add+mul+div per function, an fma counted as a mul and an add):"
                );
                // Functions every model has; task maps differ from model to model.
                let names = [
                    "mass_matrix",
                    "coriolis_matrix",
                    "coriolis_vector",
                    "gravity",
                    "inverse_dynamics",
                    "joint_space_terms",
                    "ldlt_from_base",
                    "cholesky_upper",
                ];
                print!("{:<28}{:>4}", "model", "dof");
                for n in &names {
                    print!(
                        " {:>12}",
                        n.trim_end_matches("_matrix").trim_end_matches("_energy")
                    );
                }
                println!();
                for (name, g, _) in &rows {
                    print!("{name:<28}{:>4}", g.dof);
                    for n in &names {
                        let ops = g
                            .stats
                            .iter()
                            .find(|s| s.0 == *n)
                            .map_or(0, |s| s.1.arithmetic());
                        print!(" {ops:>12}");
                    }
                    println!();
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Regenerate {
            check,
            root,
            progress,
        } => {
            let p = progress::per_model("regenerate", progress);
            let out = regenerate::run_with_progress(&root, check, Some(&p))?;
            for p in &out.stale {
                println!(
                    "{} {}",
                    if check { "stale:" } else { "wrote:" },
                    rel(&root, p)
                );
            }
            for p in &out.orphans {
                println!("orphan (no model in models/): {}", rel(&root, p));
            }
            for m in &out.undeclared {
                println!("not declared in generated/src/lib.rs: `#[rustfmt::skip] pub mod {m};`");
            }
            if check && !out.is_fresh() {
                eprintln!("generated/ is stale; run `{}`", regenerate::COMMAND);
                return Ok(ExitCode::FAILURE);
            }
            if !out.orphans.is_empty() || !out.undeclared.is_empty() {
                return Ok(ExitCode::FAILURE);
            }
            if out.stale.is_empty() {
                println!("generated/ is up to date ({} files)", out.files.len());
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::ImportUrdf {
            urdf,
            output,
            name,
            base_link,
            tip_link,
            snap_angles,
            snapped_urdf,
            inertials,
            mimic,
            floating,
            progress,
        } => {
            let stages = Stages::new(urdf.display().to_string(), progress, false);
            stages.stage("reading");
            let text = input::read_source(&urdf, limits)?;
            let usage = |e| Error::Usage(format!("{}: {e}", urdf.display()));
            if let Some(tol) = snap_angles {
                let s = iqv_compiler::urdf::snap::snap_urdf(&text, tol).map_err(usage)?;
                for a in &s.snapped {
                    eprintln!("snapped {a}");
                }
                if s.snapped.is_empty() {
                    eprintln!("no angle is within {tol:e} rad of a multiple of π/2: none snapped");
                }
                if let Some(p) = &snapped_urdf {
                    iqv_compiler::write_if_changed(p, s.text.as_bytes())?;
                    eprintln!("wrote {}", p.display());
                }
            }
            let opts = iqv_compiler::urdf::ImportOptions {
                name,
                base_link,
                tip_link,
                snap_angles,
                inertials: match inertials {
                    InertialsArg::Auto => iqv_compiler::urdf::Inertials::Auto,
                    InertialsArg::Named => iqv_compiler::urdf::Inertials::Named,
                    InertialsArg::Inline => iqv_compiler::urdf::Inertials::Inline,
                },
                mimic: match mimic {
                    MimicArg::Reduce => iqv_compiler::urdf::MimicImport::Reduce,
                    MimicArg::Independent => iqv_compiler::urdf::MimicImport::Independent,
                },
                floating,
            };
            stages.stage("converting to a model");
            let imported = iqv_compiler::urdf::import(&text, &opts).map_err(usage)?;
            for note in &imported.notes {
                eprintln!("{note}");
            }
            let yaml = imported.yaml;
            // Validate what we produce before handing it over.
            stages.stage("checking the model");
            iqv_compiler::load_model_str("imported.yaml", &yaml)?;
            match output {
                Some(p) => {
                    iqv_compiler::write_if_changed(&p, yaml.as_bytes())?;
                    eprintln!("wrote {}", p.display());
                }
                None => print!("{yaml}"),
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Synth { dof } => {
            synthetic::check_dof(dof)?;
            print!("{}", synthetic::chain_yaml(dof));
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// `import-urdf --inertials` (the CLI's copy of [`iqv_compiler::urdf::Inertials`]).
#[derive(Clone, Copy, Debug, ValueEnum)]
enum InertialsArg {
    Auto,
    Named,
    Inline,
}

/// `import-urdf --mimic` (the CLI's copy of [`iqv_compiler::urdf::MimicImport`]).
#[derive(Clone, Copy, Debug, ValueEnum)]
enum MimicArg {
    Reduce,
    Independent,
}

fn rel(root: &Path, p: &Path) -> String {
    p.strip_prefix(root).unwrap_or(p).display().to_string()
}

/// "6 DOF", or for a closed-chain mechanism its independent coordinates: "1 DOF (3
/// coordinates)" (the model is parsed again, which is cheap next to generation).
fn dof_label(file: &str, source: &str, coordinates: usize) -> String {
    match iqv_compiler::load_model_str(file, source) {
        Ok((model, _)) => match &model.mechanism {
            Some(m) => format!("{} DOF ({coordinates} coordinates)", m.independent.len()),
            None => format!("{coordinates} DOF"),
        },
        Err(_) => format!("{coordinates} DOF"),
    }
}

fn summary(g: &Generated, dof: &str, dest: &str, elapsed: std::time::Duration) {
    eprintln!(
        "{}: {dof} -> {dest} ({} lines, {:.1} ms)",
        g.module,
        g.code.lines().count(),
        elapsed.as_secs_f64() * 1e3
    );
    eprintln!("  {:<22}{}", "function", stats::HEADER);
    for (f, s) in &g.stats {
        eprintln!("  {f:<22}{s}");
    }
}

/// The fixed-rate controller step's worst-case counts (`step:<law>`: the kernels it calls plus
/// its own arithmetic, `emit::step_cost`) and what they predict for a Cortex-M4F, labelled as
/// the estimate it is.
fn print_step_rows(g: &Generated) {
    // The steps take `Dynamics<N, S>` with `q` of length `N`: none runs on a floating base.
    if g.floating {
        return;
    }
    let mut rows = step_cost::rows(&g.stats, g.dof);
    rows.extend(step_cost::task_rows(&g.stats, g.dof, &g.tasks));
    rows.extend(step_cost::smc_rows(&g.stats, g.dof, &g.tasks));
    rows.extend(step_cost::fung_rows(&g.stats, g.chain));
    rows.extend(step_cost::adaptive_rows(&g.stats, g.dof, g.base_parameters));
    if rows.is_empty() {
        return;
    }
    // The rows' own header: their names (`step:task_nqv@flange_rpy`) outgrow the 22 columns of
    // the functions' table.
    let w = rows
        .iter()
        .map(|r| r.0.len() + 2)
        .max()
        .unwrap_or(0)
        .max(22);
    println!("  {:<w$}{}", "step", stats::HEADER);
    for (f, s) in &rows {
        println!("  {f:<w$}{s}");
    }
    println!(
        "  Cortex-M4F estimate, f32, not measured (1 cycle per add/mul, div 14, libm sqrt 50-100, \
         sin_cos 120-200, x1.5-2.5 for spills; f64 there is soft-float, 30-50x):"
    );
    for (f, s) in &rows {
        let (lo, hi) = step_cost::cortex_m4f_cycles(s);
        // At 168 MHz (an STM32F4).
        println!(
            "  {f:<w$}{lo:>7}-{hi} cycles, {:.0}-{:.0} us at 168 MHz",
            lo as f64 / 168.0,
            hi as f64 / 168.0
        );
    }
}
