//! The `skytop` command line.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand};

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
  skytop sweep noise-mode3                     # a shipped sweep (see `skytop sweep --help`)
  skytop sweep live-firing --param controller.mode=1,3 --param stand.noise_seed=1:20 --set stand.noise_std=3e-6
  skytop package --out fmus
  skytop validate fmus/ThrustStand.fmu
  skytop validate fmus/StandWithController.ssp
  skytop validate                              # every built-in FMU
  skytop info fmus/MassController.fmu
  skytop reproduce --out out/reproduce         # out/reproduce/report.md and report.html";

const SWEEP_HELP: &str = "\
A sweep file (TOML):
  name = \"my-sweep\"                 # result directory out/sweep-my-sweep/
  scenario = \"live-firing-mode3\"    # built-in name or file (relative to this file)
  set = [\"stand.noise_std=3.48e-6\"] # fixed overrides, as --set
  design = \"grid\"                   # or \"latin-hypercube\" with runs = N, seed = S
  primary = \"mass_error_max_pct\"    # the metric summarised and plotted
  [[parameter]]
  name = \"stand.noise_seed\"
  range = [1, 200]                  # integers: every one; reals: points = N
  [[parameter]]
  name = \"controller.K\"
  base = 54289318.93                # swept value u is relative: K = base*(1+u)
  range = [-0.05, 0.05]
  points = 11
  [[metric]]                        # a metric of the sweep's own
  name = \"worst_deviation_m\"
  signal = \"high.x\"                 # recorded (added to the record if not)
  minus = \"free.x\"                  # optional: signal - minus
  reduce = \"max_abs\"                # max_abs rms mean min max final growth
  window = [0.0, 60.0]              # optional [s]

Every run's row goes to results.csv and results.jsonl as it finishes (run,
parameters, the scenario's summary metrics, the sweep metrics, loop time,
error); sweep.json holds the primary metric's statistics (median, the 95th
percentile, the central 95 % band), and PNG plots its distribution and its
value against each swept parameter. A failed run is a row with its error.

Examples:
  skytop sweep noise-mode3 --jobs 2
  skytop sweep lunar-design-chart
  skytop sweep live-firing-mode3 --param stand.noise_seed=1:1000 --lhs 100 --seed 3 \\
      --set stand.noise_std=3.48e-6
  skytop sweep noise-mode4 --shard 0/4 --out /scratch/s   # ... 1/4, 2/4, 3/4
  skytop sweep-merge /scratch/s/sweep-noise-mode4/shard-*-of-4 --out merged";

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
    Run(RunArgs),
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
        /// Skip the master-overhead measurement (one PilotModel alone, and
        /// skytop's mock slave).
        #[arg(long)]
        no_overhead: bool,
        /// Runs of the sweep-scaling measurement (the scenario's noise seed
        /// swept on 1 thread and on all cores); 0 skips it.
        #[arg(long, default_value_t = 20)]
        sweep_runs: usize,
    },
    /// Run a scenario many times over a grid or a Latin hypercube of
    /// parameter values, on all cores; write one table of each run's
    /// parameters and summary metrics, its statistics and plots.
    #[command(after_help = SWEEP_HELP)]
    Sweep(SweepArgs),
    /// Join the tables of a sweep's shards (directories written by
    /// `skytop sweep --shard`) into one, sorted by run.
    SweepMerge {
        /// The shard directories (`out/sweep-<name>/shard-I-of-N`).
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// Where the merged table goes.
        #[arg(long, default_value = "out/merged")]
        out: PathBuf,
        /// Merge even if some shards are missing.
        #[arg(long)]
        partial: bool,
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
    /// DIR/report.md and a self-contained DIR/report.html.
    Reproduce {
        /// Directory of report.md and report.html.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Only Part A (NAVWEPS 8354) or Part B (NASA 1969).
        #[arg(long)]
        part: Option<String>,
    },
}

/// The arguments of `skytop run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// A built-in scenario name (see `skytop list`) or a TOML file.
    #[arg(default_value = DEFAULT)]
    pub scenario: String,
    /// Override a parameter: INSTANCE.VARIABLE=VALUE (repeatable);
    /// recorded in summary.json.
    #[arg(long = "set", value_name = "INST.VAR=VALUE")]
    pub set: Vec<String>,
    /// Parent directory of the result directory `<scenario>` (or
    /// `<scenario>-2`, `-3`, … where earlier runs are: none is replaced).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Maximum communication step [s], positive.
    #[arg(long, allow_hyphen_values = true)]
    pub step: Option<f64>,
    /// Stop time [s] instead of the scenario's.
    #[arg(long, allow_hyphen_values = true)]
    pub stop: Option<f64>,
    /// Fixed communication steps of --step: no zero-crossing location.
    #[arg(long)]
    pub fixed_step: bool,
    /// Coupling order: gauss-seidel (stand, then controller with the
    /// stand's new outputs) or jacobi (both from the outputs at the start
    /// of the step, as libcosim's fixed-step algorithm).
    #[arg(long, value_enum)]
    pub coupling: Option<CouplingArg>,
    /// Directory with the built-in FMUs (`<modelIdentifier>.fmu`);
    /// default $SKYTOP_FMU_DIR; if neither holds them they are packaged
    /// from the binaries built beside skytop.
    #[arg(long)]
    pub fmu_dir: Option<PathBuf>,
    /// Turn on the FMUs' debug logging.
    #[arg(long)]
    pub log: bool,
    /// Also record every input of INSTANCE and write `replay.csv`, an
    /// input file for that FMU alone (fmpy --input-file, or `skytop
    /// replay`); the fmpy command is printed and in summary.json.
    #[arg(long, value_name = "INSTANCE", num_args = 0..=1, default_missing_value = "controller")]
    pub record_for_replay: Option<String>,
}

/// The arguments of `skytop sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// A shipped sweep (noise-mode3, noise-mode4, k-calibration,
    /// lunar-design-chart), a sweep file (TOML with `scenario = ...`),
    /// or a scenario (built-in name or file) swept by --param.
    pub sweep: String,
    /// A swept parameter: INST.VAR=LOW:HIGH[:POINTS] (a range; an
    /// integer range without POINTS is every integer in it) or
    /// INST.VAR=V1,V2,... (values). Repeatable; added to a sweep file's.
    #[arg(long = "param", value_name = "INST.VAR=RANGE|VALUES")]
    pub param: Vec<String>,
    /// A fixed override INST.VAR=VALUE for every run (repeatable).
    #[arg(long = "set", value_name = "INST.VAR=VALUE")]
    pub set: Vec<String>,
    /// Latin hypercube of this many runs (seeded) instead of the grid.
    #[arg(long)]
    pub lhs: Option<usize>,
    /// Seed of the Latin hypercube.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Run only slice I (0-based) of N, e.g. a job array's task index:
    /// --shard $SLURM_ARRAY_TASK_ID/8. Join with `skytop sweep-merge`.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<crate::sweep::Shard>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Parent of the result directory `sweep-<name>/`.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Maximum communication step [s] of every run.
    #[arg(long)]
    pub step: Option<f64>,
    /// Stop time [s] of every run.
    #[arg(long)]
    pub stop: Option<f64>,
    /// Directory with the built-in FMUs (as for `run`).
    #[arg(long)]
    pub fmu_dir: Option<PathBuf>,
}

/// Runs the parsed command.
pub fn execute(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Run(a) => run(a),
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
            no_overhead,
            sweep_runs,
        } => {
            let s = Scenario::resolve(&scenario)?;
            let options = crate::bench::BenchOptions {
                stop,
                python,
                skytop_only,
                skip_overhead: no_overhead,
                sweep_runs,
            };
            let report = crate::bench::bench(&s, &options)?;
            print!("{report}");
            Ok(())
        }
        Command::Sweep(a) => sweep(a),
        Command::SweepMerge {
            shards,
            out,
            partial,
        } => {
            let summary = crate::sweep::merge(&shards, &out, partial)?;
            print!("{}", crate::sweep::summary_text(&summary));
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
        Command::Validate { fmus } => validate(&fmus),
        Command::Reproduce { out, part } => {
            let (report, md, html) = crate::reproduce::reproduce(&out, part.as_deref())?;
            print!("{}", crate::reproduce::render::summary(&report));
            println!("{}\n{}", md.display(), html.display());
            Ok(())
        }
        Command::Info { fmu } => info(&fmu),
    }
}

/// `skytop run`.
fn run(a: RunArgs) -> Result<()> {
    let RunArgs {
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
    } = a;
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

/// `skytop sweep`.
fn sweep(a: SweepArgs) -> Result<()> {
    let SweepArgs {
        sweep,
        param,
        set,
        lhs,
        seed,
        shard,
        jobs,
        out,
        step,
        stop,
        fmu_dir,
    } = a;
    use crate::sweep::{Design, SweepSpec};
    let mut spec = if SweepSpec::is_sweep(&sweep) {
        SweepSpec::resolve(&sweep)?
    } else {
        SweepSpec {
            name: String::new(),
            description: String::new(),
            scenario: sweep.clone(),
            set: Vec::new(),
            design: Design::Grid,
            runs: None,
            seed: 0,
            parameters: Vec::new(),
            metrics: Vec::new(),
            primary: None,
            base_dir: None,
        }
    };
    spec.set.extend(set);
    for p in &param {
        spec.parameters.push(crate::sweep::parse_param(p)?);
    }
    if let Some(n) = lhs {
        spec.design = Design::LatinHypercube;
        spec.runs = Some(n);
    }
    if let Some(s) = seed {
        spec.seed = s;
    }
    let options = crate::sweep::SweepOptions {
        out,
        shard,
        jobs,
        run: RunOptions {
            fmu_dir,
            max_step: step,
            stop,
            ..RunOptions::default()
        },
        progress: true,
        no_plots: false,
    };
    let summary = crate::sweep::sweep(&spec, &options)?;
    print!("{}", crate::sweep::summary_text(&summary));
    Ok(())
}

/// `skytop validate`: every check of each file, a failure's message as the
/// error.
fn validate(fmus: &[String]) -> Result<()> {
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

/// `skytop info`: the model description, and the variables as a table.
fn info(fmu: &std::path::Path) -> Result<()> {
    let f = Fmu::load(fmu)?;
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
        let f = |what: &str, v: Option<f64>, unit: &str| v.map(|v| format!("{what} {v}{unit}"));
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
