//! The `skytop` command line.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};

use crate::fmu::Fmu;
use crate::master::Coupling;
use crate::run::{run_scenario, RunOptions};
use crate::scenario::{Scenario, BUILTIN, DEFAULT};

/// The benchmark's default scenario: the report's 1963 live firing (its
/// figures in the README are for it).
const BENCH_DEFAULT: &str = "live-firing";

const EXAMPLES: &str = "\
Examples:
  skytop list
  skytop run                                   # the default scenario, live-firing-mode4
  skytop run step-response-live --out out
  skytop run live-firing --set stand.dof=1     # the 1963 system on the 1-DOF stand
  skytop run live-firing-mode3 --stop 20 --fixed-step --record-for-replay
  skytop replay out/live-firing-mode3/replay.csv
  skytop run my-experiment.toml --step 5e-4
  skytop run live-firing --stop 10 --fixed-step --coupling jacobi
  skytop bench                                 # skytop vs fmpy vs libcosim, live-firing
  skytop package --out fmus
  skytop validate fmus/ThrustStand.fmu
  skytop validate fmus/StandWithController.ssp
  skytop validate                              # every built-in FMU
  skytop info fmus/MassController.fmu
  skytop reproduce --out docs                  # docs/reproduce.md and .html";

#[derive(Debug, Parser)]
#[command(
    name = "skytop",
    version,
    about = "FMI 2.0 co-simulation master for the resonance thrust stand (NAVWEPS Report 8354)",
    after_help = EXAMPLES
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// `--coupling` values.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum CouplingArg {
    GaussSeidel,
    Jacobi,
}

impl From<CouplingArg> for Coupling {
    fn from(c: CouplingArg) -> Self {
        match c {
            CouplingArg::GaussSeidel => Coupling::GaussSeidel,
            CouplingArg::Jacobi => Coupling::Jacobi,
        }
    }
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a built-in scenario or a scenario file.
    #[command(after_help = EXAMPLES)]
    Run {
        /// A built-in scenario name (see `skytop list`) or a TOML file.
        #[arg(default_value = DEFAULT)]
        scenario: String,
        /// Override a parameter: INSTANCE.VARIABLE=VALUE (repeatable);
        /// recorded in summary.json.
        #[arg(long = "set", value_name = "INST.VAR=VALUE")]
        set: Vec<String>,
        /// Parent directory of the result directory `<scenario>` (or
        /// `<scenario>-2`, `-3`, … where earlier runs are: none is replaced).
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Maximum communication step [s], positive.
        #[arg(long, allow_hyphen_values = true)]
        step: Option<f64>,
        /// Stop time [s] instead of the scenario's.
        #[arg(long, allow_hyphen_values = true)]
        stop: Option<f64>,
        /// Fixed communication steps of --step: no zero-crossing location.
        #[arg(long)]
        fixed_step: bool,
        /// Coupling order: gauss-seidel (stand, then controller with the
        /// stand's new outputs) or jacobi (both from the outputs at the start
        /// of the step, as libcosim's fixed-step algorithm).
        #[arg(long, value_enum)]
        coupling: Option<CouplingArg>,
        /// Directory with the built-in FMUs (`<modelIdentifier>.fmu`);
        /// default $SKYTOP_FMU_DIR; if neither holds them they are packaged
        /// from the binaries built beside skytop.
        #[arg(long)]
        fmu_dir: Option<PathBuf>,
        /// Turn on the FMUs' debug logging.
        #[arg(long)]
        log: bool,
        /// Also record every input of INSTANCE and write `replay.csv`, an
        /// input file for that FMU alone (fmpy --input-file, or `skytop
        /// replay`); the fmpy command is printed and in summary.json.
        #[arg(long, value_name = "INSTANCE", num_args = 0..=1, default_missing_value = "controller")]
        record_for_replay: Option<String>,
    },
    /// Run one FMU alone on a `replay.csv` that `skytop run
    /// --record-for-replay` wrote, with the parameters of that run (its
    /// summary.json beside the file), and compare with the recorded run.
    Replay {
        /// The `replay.csv` of a result directory.
        recorded: PathBuf,
        /// Parent directory of the result directory `<scenario>-replay`.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Directory with the built-in FMUs, as for `run`.
        #[arg(long)]
        fmu_dir: Option<PathBuf>,
    },
    /// Wall time of a scenario under skytop, fmpy and libcosim (the same
    /// FMUs, the same fixed step), and the ratios.
    Bench {
        /// A built-in scenario name or a TOML file.
        #[arg(default_value = BENCH_DEFAULT)]
        scenario: String,
        /// Stop time [s] instead of the scenario's (e.g. a short smoke run).
        #[arg(long)]
        stop: Option<f64>,
        /// Python with fmpy and libcosimpy; default $SKYTOP_PYTHON, else .venv/bin/python.
        #[arg(long)]
        python: Option<PathBuf>,
        /// Only time skytop.
        #[arg(long)]
        skytop_only: bool,
    },
    /// List the built-in scenarios.
    List,
    /// Package the skytop FMUs, and the coupled system as an SSP.
    Package {
        /// Directory the FMUs and StandWithController.ssp are written to
        /// (created if missing; existing archives are replaced).
        #[arg(long, default_value = "fmus")]
        out: PathBuf,
    },
    /// Structural checks and a smoke run of FMUs (files, or built-in FMU
    /// names packaged from the built binaries; none: every built-in FMU),
    /// and of SSP files (the system structure, the FMUs it holds, its
    /// connections and parameter bindings).
    Validate {
        /// `.fmu` or `.ssp` files, or built-in FMU names (e.g. ThrustStand).
        fmus: Vec<String>,
    },
    /// Model name, GUID, capabilities, default experiment and variables
    /// (with their descriptions) of an FMU.
    Info {
        /// The `.fmu` file.
        fmu: PathBuf,
    },
    /// Both reports' figures and numbers beside the simulated ones:
    /// DIR/reproduce.md and a self-contained DIR/reproduce.html.
    Reproduce {
        /// Directory of reproduce.md and reproduce.html.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Only Part A (NAVWEPS 8354) or Part B (NASA 1969).
        #[arg(long)]
        part: Option<String>,
    },
}

/// Runs the parsed command.
pub fn execute(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Run {
            scenario,
            set,
            out,
            step,
            stop,
            fixed_step,
            coupling,
            fmu_dir,
            log,
            record_for_replay,
        } => {
            let s = Scenario::resolve(&scenario)?;
            if let Some(d) = &fmu_dir {
                if !d.is_dir() {
                    bail!("--fmu-dir {}: no such directory", d.display());
                }
            }
            if out.exists() && !out.is_dir() {
                bail!("--out {}: exists and is not a directory", out.display());
            }
            if let Some(stop) = stop {
                if !(stop.is_finite() && stop > s.start) {
                    bail!(
                        "--stop {stop}: must be after the scenario's start time ({} s)",
                        s.start
                    );
                }
            }
            let options = RunOptions {
                out_dir: Some(out),
                fmu_dir,
                max_step: step,
                progress: true,
                logging: log,
                stop,
                fixed_step,
                coupling: coupling.map(Coupling::from),
                overrides: set,
                record_for_replay,
            };
            crate::run::catch_interrupts();
            let summary = run_scenario(&s, &options)?;
            print!("{}", crate::output::summary_table(&summary));
            Ok(())
        }
        Command::Replay {
            recorded,
            out,
            fmu_dir,
        } => {
            crate::run::catch_interrupts();
            let report = crate::replay::replay(&recorded, &out, fmu_dir.as_deref())?;
            print!("{report}");
            Ok(())
        }
        Command::Bench {
            scenario,
            stop,
            python,
            skytop_only,
        } => {
            let s = Scenario::resolve(&scenario)?;
            let options = crate::bench::BenchOptions {
                stop,
                python,
                skytop_only,
            };
            let report = crate::bench::bench(&s, &options)?;
            print!("{report}");
            Ok(())
        }
        Command::List => {
            let width = BUILTIN.iter().map(|(n, _)| n.len()).max().unwrap_or(0);
            for (name, _) in BUILTIN {
                let desc = Scenario::builtin(name)
                    .and_then(Result::ok)
                    .map(|s| s.description)
                    .unwrap_or_default();
                let mark = if *name == DEFAULT { "*" } else { " " };
                println!("{mark} {name:<width$}  {desc}");
            }
            Ok(())
        }
        Command::Package { out } => {
            let paths = crate::package::package_all(&out)?;
            let ssp = crate::package::package_ssp(&out, &paths)?;
            for p in paths.iter().chain(std::iter::once(&ssp)) {
                println!("{}", p.display());
            }
            Ok(())
        }
        Command::Validate { fmus } => {
            let paths = if fmus.is_empty() {
                crate::registry::FMUS
                    .iter()
                    .map(crate::package::builtin_fmu_path)
                    .collect::<Result<Vec<_>>>()?
            } else {
                fmus.iter()
                    .map(|f| match crate::registry::find(f) {
                        Some(fmu) => crate::package::builtin_fmu_path(fmu),
                        None => Ok(PathBuf::from(f)),
                    })
                    .collect::<Result<Vec<_>>>()?
            };
            let mut first = None;
            for path in &paths {
                if paths.len() > 1 {
                    println!("{}", path.display());
                }
                let checks = if path.extension().is_some_and(|e| e == "ssp") {
                    crate::validate::validate_ssp(path)
                } else {
                    crate::validate::validate(path)
                };
                for c in checks {
                    match &c.problem {
                        None => println!("ok    {}", c.name),
                        Some(p) => {
                            println!("FAIL  {}: {p}", c.name);
                            first.get_or_insert_with(|| p.clone());
                        }
                    }
                }
            }
            if let Some(first) = first {
                bail!("{first}");
            }
            Ok(())
        }
        Command::Reproduce { out, part } => {
            let (report, md, html) = crate::reproduce::reproduce(&out, part.as_deref())?;
            print!("{}", crate::reproduce::render::summary(&report));
            println!("{}\n{}", md.display(), html.display());
            Ok(())
        }
        Command::Info { fmu } => {
            let f = Fmu::load(&fmu)?;
            let md = f.model_description();
            println!("file          {}", fmu.display());
            println!("model name    {}", md.model_name);
            println!("guid          {}", md.guid);
            println!("identifier    {}", md.co_simulation.model_identifier);
            println!(
                "FMI version   {} (binary reports {})",
                md.fmi_version,
                f.version()
            );
            if let Some(t) = &md.generation_tool {
                println!("generated by  {t}");
            }
            println!(
                "capabilities  canGetAndSetFMUstate={} canSerializeFMUstate={} canHandleVariableCommunicationStepSize={}",
                md.co_simulation.can_get_and_set_fmu_state,
                md.co_simulation.can_serialize_fmu_state,
                md.co_simulation.can_handle_variable_communication_step_size
            );
            if let Some(d) = &md.description {
                println!("description   {d}");
            }
            if let Some(de) = &md.default_experiment {
                let f =
                    |what: &str, v: Option<f64>, unit: &str| v.map(|v| format!("{what} {v}{unit}"));
                let parts: Vec<String> = [
                    f("start", de.start_time, " s"),
                    f("stop", de.stop_time, " s"),
                    f("step", de.step_size, " s"),
                    f("tolerance", de.tolerance, ""),
                ]
                .into_iter()
                .flatten()
                .collect();
                println!("experiment    {}", parts.join(", "));
            }
            println!();
            let w = md
                .variables
                .iter()
                .map(|v| v.name.len())
                .max()
                .unwrap_or(4)
                .max(4);
            println!(
                "{:<w$}  {:>5}  {:<8}  {:<20}  {:<11}  {:<10}  {:<12}  description",
                "name", "vr", "type", "causality", "variability", "unit", "start"
            );
            for v in &md.variables {
                println!(
                    "{:<w$}  {:>5}  {:<8}  {:<20}  {:<11}  {:<10}  {:<12}  {}",
                    v.name,
                    v.value_reference,
                    v.var_type.as_str(),
                    v.causality.as_str(),
                    crate::fmu::variability_name(v.variability),
                    v.unit.as_deref().unwrap_or(""),
                    v.start.as_deref().unwrap_or(""),
                    v.description.as_deref().unwrap_or("")
                );
            }
            Ok(())
        }
    }
}

/// Entry point: parse, execute, map errors to a one-line message and exit 1.
pub fn main_with_args() -> i32 {
    let cli = Cli::parse();
    match execute(cli).context("skytop") {
        Ok(()) => 0,
        Err(e) => {
            // One line: the chain without the leading "skytop" context.
            let msg: Vec<String> = e.chain().skip(1).map(|c| c.to_string()).collect();
            eprintln!("error: {}", msg.join(": "));
            1
        }
    }
}
