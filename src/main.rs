//! The `tirelab` command line: parse, call the library, print.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::{Args, Parser, Subcommand, ValueEnum};
use tirelab::discrepancy::RunSpeeds as RunSpeedsArg;

use tirelab::console::{self, note};
use tirelab::criteria::GammaRmsSettings;
use tirelab::error::{Error, InputError};
use tirelab::fsutil;
use tirelab::output::{self, Format, SimulateReport, SweepReport};
use tirelab::plot::{self, Chart, Series};
use tirelab::sim::{Method, SimParams};
use tirelab::tire::{TireSet, BUILTIN_TIRE_SETS};
use tirelab::truck::{self, Truck};
use tirelab::vehicle::{Vehicle, Wheel};

#[derive(Parser)]
#[command(
    name = "tirelab",
    version,
    about = "Forklift-truck tire design lab: the INRS FD20 model over the EN 13059 obstacle",
    long_about = "Simulates a KOMATSU FD20 forklift truck (rigid chassis on four INRS tires) crossing \
                  the 1 x 15 cm obstacle of EN 13059, and evaluates the seat vibration: the report's \
                  gamma_RMS (max 1-s RMS of the 10 Hz low-passed seat acceleration), ISO 2631-1 Wk \
                  a_w, MTVV, VDV, crest factor and the EN 13059 a_w."
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// One run at one speed: every criterion, and optionally the time history and a plot.
    Simulate(SimulateArgs),
    /// γRMS per speed over a speed sweep (default 2..15 km/h), in parallel, for one or more tire sets.
    Sweep(SweepArgs),
    /// Static equilibrium and the heave / pitch / roll modes of the linearised truck.
    Modes(ModesArgs),
    /// Tilt-table stability [conv §9]: wheel loads, lateral lift / tip and forward tip angles,
    /// unladen and with a payload in travel and raised.
    Stability(StabilityArgs),
    /// Run a study file (a base configuration and variants) and write its report.
    Study(StudyArgs),
    /// Merge the shard folders of a sharded study (`study --shard`) or sensitivity analysis
    /// (`sensitivity --shard`) into the outputs of an unsharded run.
    Merge(MergeArgs),
    /// Global sensitivity of an optimisation study's objective to its design variables (Sobol
    /// indices with bootstrap intervals, or Morris screening), over the box or around a design.
    Sensitivity(SensitivityArgs),
    /// Find where a measurement set and the model disagree, name the missing effect, add it.
    Discrepancy(DiscrepancyArgs),
    /// Generate a measurement set from the model with an effect hidden in it.
    Synth(SynthArgs),
    /// The discrepancy benchmark matrix: generated sets (exact, alternative, paired, absent,
    /// unexplained) through the workflow, scored; writes benchmark.json and benchmark.md.
    DiscrepancyBenchmark(BenchmarkArgs),
    /// Built-in tire sets.
    #[command(subcommand)]
    Tire(TireCmd),
    /// The built-in vehicle.
    #[command(subcommand)]
    Vehicle(VehicleCmd),
}

#[derive(Subcommand)]
enum TireCmd {
    /// Print a built-in tire set as TOML (a template for --tire FILE.toml).
    Show {
        /// pneumatic, solid or mixed.
        name: String,
    },
    /// List the built-in tire sets.
    List,
    /// Print the linear set with the tire set's tangent stiffness at the truck's own static
    /// point (per axle, at its most loaded wheel; unladen, or with --payload-kg) as TOML: the
    /// "same static stiffness, no curvature" counterpart of a non-linear law [issue 10 §2].
    Linearise {
        /// A built-in set or a tire-set TOML file.
        name: String,
        #[command(flatten)]
        truck: TruckArgs,
    },
}

#[derive(Subcommand)]
enum VehicleCmd {
    /// Print the built-in KOMATSU FD20 as TOML (a template for --vehicle FILE.toml).
    Show,
}

#[derive(Args, Clone)]
struct TruckArgs {
    /// A model file (a truck with model extensions, as `tirelab discrepancy` writes it); it
    /// replaces --tire and --vehicle.
    #[arg(long, value_name = "FILE")]
    model: Option<PathBuf>,
    /// Vehicle: `fd20` (built-in) or a vehicle TOML file.
    #[arg(long, default_value = "fd20")]
    vehicle: String,
    /// Viscous damping of all four tires (N s/m), replacing the tire set's own.
    #[arg(long, value_name = "N_S_PER_M", allow_negative_numbers = true)]
    damping: Option<f64>,
    /// Viscous damping of the front tires (N s/m).
    #[arg(
        long,
        value_name = "N_S_PER_M",
        conflicts_with = "damping",
        allow_negative_numbers = true
    )]
    damping_front: Option<f64>,
    /// Viscous damping of the rear tires (N s/m).
    #[arg(
        long,
        value_name = "N_S_PER_M",
        conflicts_with = "damping",
        allow_negative_numbers = true
    )]
    damping_rear: Option<f64>,
    /// Payload on the forks (kg; the FD20's rated load is 2000), carried in travel [conv §9]:
    /// a 1 m cube 0.95 m ahead of the front axle, or the vehicle file's [payload]. Default: the
    /// vehicle file's payload, else none.
    #[arg(long, value_name = "KG", allow_negative_numbers = true)]
    payload_kg: Option<f64>,
    /// Static only: vibration runs carry the load in travel [conv §9], so this is rejected
    /// here; use `tirelab stability --lift-m`.
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    lift_m: Option<f64>,
}

#[derive(Clone, Copy, ValueEnum)]
enum MethodName {
    /// Dormand–Prince 5(4), adaptive, stepping onto the contact kinks (default).
    Dopri5,
    /// Classical RK4, fixed step (reference).
    Rk4,
}

#[derive(Args, Clone)]
struct NumArgs {
    /// Integrator.
    #[arg(long, value_enum, default_value = "dopri5")]
    method: MethodName,
    /// DOPRI5 tolerance (relative to 1 cm / 10 mrad / 0.1 m/s state scales).
    #[arg(long, default_value_t = 1e-5, allow_negative_numbers = true)]
    tolerance: f64,
    /// RK4 step (ms).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    step_ms: f64,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
}

#[derive(Args, Clone)]
struct OutArgs {
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    format: Format,
    /// Write the output to this file instead of standard output.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
}

#[derive(Args)]
struct SimulateArgs {
    /// Tire set: pneumatic, solid, mixed or a tire-set TOML file.
    #[arg(long, default_value = "pneumatic")]
    tire: String,
    /// Speed (km/h), in (0, 30].
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    speed: f64,
    #[command(flatten)]
    truck: TruckArgs,
    #[command(flatten)]
    num: NumArgs,
    /// Output format of the criteria (printed on standard output).
    #[arg(long, value_enum, default_value = "table")]
    format: Format,
    /// Write the time history (time, raw / filtered / Wk-weighted seat acceleration, wheel
    /// deflections and forces) as CSV to this file.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Plot the seat acceleration and wheel deflections (.svg or .png).
    #[arg(long)]
    plot: Option<PathBuf>,
}

#[derive(Args)]
struct SweepArgs {
    /// Tire set(s), comma-separated: pneumatic, solid, mixed or tire-set TOML files.
    #[arg(long, default_value = "pneumatic,solid,mixed")]
    tire: String,
    /// Speeds (km/h): start:stop:step (inclusive) or a list, e.g. 2:15:1 or 5,7.5,10.
    #[arg(long, default_value = "2:15:1")]
    speeds: String,
    #[command(flatten)]
    truck: TruckArgs,
    #[command(flatten)]
    num: NumArgs,
    #[command(flatten)]
    out: OutArgs,
    /// Plot γRMS against speed (.svg or .png).
    #[arg(long)]
    plot: Option<PathBuf>,
}

#[derive(Args)]
struct DiscrepancyArgs {
    /// The measurement set folder (measured.toml, gamma_rms.csv, optional traces/).
    dir: PathBuf,
    /// Output folder (default: results/discrepancy-<folder name>/).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Ignore the traces (γRMS only).
    #[arg(long)]
    no_traces: bool,
    /// How each traced run's actual speed (estimated from its trace) enters the named model's
    /// fit: re-estimated against the named model and refitted, each run simulated at its own
    /// speed (simulated), one simulation per speed with a first-order correction per run
    /// (corrected: cheaper, but it biased the sensor offsets in the benchmark matrix), or not
    /// at all (nominal: estimates reported only).
    #[arg(long, default_value = "simulated", value_parser = RunSpeedsArg::NAMES)]
    run_speeds: String,
    /// Seed of the calibrations.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

#[derive(Args)]
struct BenchmarkArgs {
    /// Seeds (comma-separated): one set per cell and seed.
    #[arg(long, value_delimiter = ',', default_values_t = [11u64, 12])]
    seeds: Vec<u64>,
    /// Sensor noise levels (m/s², comma-separated).
    #[arg(long, value_delimiter = ',', default_values_t = [0.05, 0.15])]
    noise: Vec<f64>,
    /// With traces, without (γRMS only), or both.
    #[arg(long, default_value = "both", value_parser = ["both", "with", "without"])]
    traces: String,
    /// Catalogue effects of the exact/alternative/paired cells (comma-separated; default all).
    #[arg(long, value_delimiter = ',')]
    effects: Vec<String>,
    /// Cells (comma-separated): exact, alternative, paired, absent, unexplained (default all).
    #[arg(long, value_delimiter = ',', value_parser = ["exact", "alternative", "paired", "absent", "unexplained"])]
    kinds: Vec<String>,
    /// Speed jitter of every set (fraction).
    #[arg(long, default_value_t = 0.02)]
    jitter: f64,
    /// The workflow's `discrepancy --run-speeds`.
    #[arg(long, default_value = "simulated", value_parser = RunSpeedsArg::NAMES)]
    run_speeds: String,
    /// Output folder (benchmark.json, benchmark.md).
    #[arg(long)]
    out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

#[derive(Args)]
struct SynthArgs {
    /// Hidden effect(s): NAME:param=value,... (repeat for a mix), or `none` (with --form: the
    /// forms alone).
    #[arg(long, required = true)]
    effect: Vec<String>,
    /// Tire set: pneumatic, solid, mixed or a tire-set TOML file.
    #[arg(long, default_value = "pneumatic")]
    tire: String,
    /// White noise on the raw trace (m/s² RMS).
    #[arg(long, default_value_t = 0.05, allow_negative_numbers = true)]
    noise: f64,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Speeds (km/h): start:stop:step or a list.
    #[arg(long, default_value = "2:15:1")]
    speeds: String,
    /// Runs per speed.
    #[arg(long, default_value_t = 2)]
    runs: usize,
    /// Speed jitter (fraction): actual = nominal × (1 ± jitter).
    #[arg(long, default_value_t = 0.01)]
    jitter: f64,
    /// Write γRMS only (no traces/).
    #[arg(long)]
    no_traces: bool,
    /// Alternative form of an effect (repeatable): damping-table[:speeds_kmh=5/10/12,front=..,rear=..],
    /// progressive-stiffness:front_per_cm=G,rear_per_cm=G, hysteretic-mount:freq_hz=F,loss_factor=E,
    /// obstacle-heights:heights_m=H1/H2/.., pitch-inertia:factor=K.
    #[arg(long)]
    form: Vec<String>,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
}

#[derive(Args)]
struct StudyArgs {
    /// The study file (TOML).
    #[arg(required_unless_present = "list")]
    file: Option<PathBuf>,
    /// Validate the study file (and every file it names) without running it.
    #[arg(long, conflicts_with = "list")]
    check: bool,
    /// List the study files of a folder.
    #[arg(long, value_name = "DIR", num_args = 0..=1, default_missing_value = "studies")]
    list: Option<PathBuf>,
    /// Output folder (default: results/<study name>/).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Optimisation studies: continue from the journals in the output folder (a killed run gives
    /// the same result as an uninterrupted one).
    #[arg(long)]
    resume: bool,
    /// Run only shard I of N (0-based: 0 <= I < N) of the study's independent items, journaled
    /// in the output folder (default results/<study>-shard-I-of-N/); a rerun skips the items
    /// already done; `tirelab merge` joins the shards. Without it, a Slurm array task
    /// (SLURM_ARRAY_TASK_ID, _MIN, _STEP, _COUNT) or a Kubernetes Indexed Job pod
    /// (JOB_COMPLETION_INDEX with --shard-count) runs its own shard.
    #[arg(long, value_name = "I/N", conflicts_with = "list")]
    shard: Option<String>,
    /// The shard count N with JOB_COMPLETION_INDEX (the Indexed Job's `completions`).
    #[arg(long, value_name = "N", conflicts_with = "list")]
    shard_count: Option<usize>,
    #[command(flatten)]
    num: NumArgs,
}

#[derive(Args)]
struct MergeArgs {
    /// The shard folders (each written by `tirelab study FILE --shard I/N --out DIR` or
    /// `tirelab sensitivity STUDY --shard I/N --out DIR`).
    #[arg(required = true, value_name = "DIR")]
    dirs: Vec<PathBuf>,
    /// Output folder of the merged study.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

#[derive(Args)]
struct SensitivityArgs {
    /// The optimisation study (TOML): its design variables, bounds, constraints and objective.
    file: PathBuf,
    /// sobol (first-order and total indices) or morris (elementary effects: μ*, σ).
    #[arg(long, default_value = "sobol")]
    method: String,
    /// Sobol: base samples N, a power of two (N (d + 2) evaluations).
    #[arg(
        long,
        value_name = "N",
        default_value = "64",
        allow_negative_numbers = true
    )]
    samples: String,
    /// Seed of the Sobol scramble, the Morris trajectories and the bootstrap.
    #[arg(long, default_value = "1", allow_negative_numbers = true)]
    seed: String,
    /// Bootstrap replicates of the 95 % intervals.
    #[arg(
        long,
        value_name = "B",
        default_value = "1000",
        allow_negative_numbers = true
    )]
    bootstrap: String,
    /// Morris: trajectories r (r (d + 1) evaluations).
    #[arg(
        long,
        value_name = "R",
        default_value = "10",
        allow_negative_numbers = true
    )]
    trajectories: String,
    /// Morris: grid levels p (even).
    #[arg(
        long,
        value_name = "P",
        default_value = "4",
        allow_negative_numbers = true
    )]
    levels: String,
    /// Analyse a neighbourhood of a design instead of the whole box: `reference` (the study's
    /// reference truck), `centre` (of the box), a built-in tire set or a tire-set file (e.g. an
    /// optimum the study exported).
    #[arg(long, value_name = "DESIGN")]
    around: Option<String>,
    /// Half-width of the neighbourhood, a fraction of each variable's range (default 0.1).
    #[arg(long, value_name = "FRACTION", allow_negative_numbers = true)]
    radius: Option<String>,
    /// The study run whose problem is analysed (default: the first).
    #[arg(long, value_name = "NAME")]
    run: Option<String>,
    /// Output folder (default: results/sensitivity-<study name>/).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// What is printed on standard output: text (a table) or json (sensitivity.json).
    #[arg(long, default_value = "text")]
    format: String,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Evaluate only shard I of N (0-based) of the design's sample blocks (4 Sobol rows or one
    /// Morris trajectory each), journaled in the output folder (default
    /// results/sensitivity-<study>-shard-I-of-N/); a rerun skips the blocks done; `tirelab merge`
    /// joins the shards. Without it, a Slurm array task or a Kubernetes Indexed Job pod (with
    /// --shard-count) runs its own shard, as for `study`.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// The shard count N with JOB_COMPLETION_INDEX (the Indexed Job's `completions`).
    #[arg(long, value_name = "N")]
    shard_count: Option<usize>,
}

#[derive(Args)]
struct StabilityArgs {
    /// Tire set: pneumatic, solid, mixed or a tire-set TOML file.
    #[arg(long, default_value = "pneumatic")]
    tire: String,
    /// Vehicle: `fd20` (built-in) or a vehicle TOML file (its [payload], if any, gives the
    /// load's geometry and default mass).
    #[arg(long, default_value = "fd20")]
    vehicle: String,
    /// A model file (a truck with model extensions); it replaces --tire and --vehicle.
    #[arg(long, value_name = "FILE")]
    model: Option<PathBuf>,
    /// Payload (kg; rated 2000). 0: the unladen case only. Default: the vehicle file's
    /// payload, else 0.
    #[arg(long, value_name = "KG", allow_negative_numbers = true)]
    payload_kg: Option<f64>,
    /// Fork lift height of the raised case (m); the load's CoG is 0.5 m above it [conv §9].
    #[arg(long, value_name = "M", default_value_t = tirelab::statics::DEFAULT_LIFT_M, allow_negative_numbers = true)]
    lift_m: f64,
    #[command(flatten)]
    out: OutArgs,
}

#[derive(Args)]
struct ModesArgs {
    /// Tire set: pneumatic, solid, mixed or a tire-set TOML file.
    #[arg(long, default_value = "pneumatic")]
    tire: String,
    #[command(flatten)]
    truck: TruckArgs,
    #[command(flatten)]
    out: OutArgs,
}

fn main() -> ExitCode {
    // clap's own printing (help, version, usage errors) must not panic or lie either.
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        // A usage error is one line, like every other bad input [issue #8 §4].
        Err(e) if e.use_stderr() => {
            note(&usage_error(&e));
            return ExitCode::from(e.exit_code() as u8);
        }
        Err(e) => {
            return match e.print() {
                Err(w) if !e.use_stderr() && w.kind() != std::io::ErrorKind::BrokenPipe => {
                    note(&format!("error: {}", console::stdout_error(w)));
                    ExitCode::FAILURE
                }
                _ => ExitCode::from(e.exit_code() as u8),
            };
        }
    };
    install_ctrlc(cli.cmd.stops_cooperatively());
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        // `tirelab ... | head -1`: the reader has what it wanted.
        Err(Error::BrokenPipe) => ExitCode::SUCCESS,
        Err(e) => {
            note(&format!("error: {e}"));
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

/// `--run-speeds` (clap has checked it is one of [`RunSpeedsArg::NAMES`]).
fn run_speeds_arg(s: &str) -> RunSpeedsArg {
    RunSpeedsArg::parse(s).expect("clap checked the value")
}

/// clap's usage error as one line: its first line (what is wrong, with the flag and the value),
/// the values a flag accepts when there is a fixed list, and clap's suggestion when it has one.
fn usage_error(e: &clap::Error) -> String {
    use clap::error::{ContextKind, ContextValue};
    let rendered = e.render().to_string();
    let mut line = rendered
        .lines()
        .next()
        .unwrap_or("error: bad usage")
        .trim_end()
        .to_string();
    let strings = |k| match e.get(k) {
        Some(ContextValue::Strings(v)) if !v.is_empty() => Some(v.join(", ")),
        Some(ContextValue::String(v)) => Some(v.clone()),
        _ => None,
    };
    // "the following required arguments were not provided:" lists them on the next lines.
    if e.kind() == clap::error::ErrorKind::MissingRequiredArgument {
        if let Some(missing) = strings(ContextKind::InvalidArg) {
            line += &format!(" {missing}");
        }
    }
    if let Some(valid) = strings(ContextKind::ValidValue) {
        line += &format!(": expected one of {valid}");
    }
    if let Some(similar) = strings(ContextKind::SuggestedArg)
        .or_else(|| strings(ContextKind::SuggestedValue))
        .or_else(|| strings(ContextKind::SuggestedSubcommand))
    {
        line += &format!(" (did you mean {similar}?)");
    }
    line
}

impl Cmd {
    /// Whether the command's library loops check [`tirelab::cancel`] (then Ctrl-C stops them
    /// cleanly: journals intact, no partial file); the others end at once on Ctrl-C.
    fn stops_cooperatively(&self) -> bool {
        matches!(
            self,
            Cmd::Study(_)
                | Cmd::Sensitivity(_)
                | Cmd::Discrepancy(_)
                | Cmd::Synth(_)
                | Cmd::DiscrepancyBenchmark(_)
        )
    }
}

/// Ctrl-C: ask the running loops to stop at their next check ([`tirelab::cancel::request`]),
/// which ends the run with one line "error: interrupted: ..." and 130; a second Ctrl-C, or one
/// during a command that does not check, ends the process at once with 130 (128 + SIGINT).
fn install_ctrlc(cooperative: bool) {
    let r = ctrlc::set_handler(move || {
        if !cooperative || tirelab::cancel::requested() {
            std::process::exit(130);
        }
        tirelab::cancel::request();
    });
    if let Err(e) = r {
        note(&format!("warning: no Ctrl-C handler: {e}"));
    }
}

fn run(cli: Cli) -> Result<(), Error> {
    match cli.cmd {
        Cmd::Tire(TireCmd::Show { name }) => {
            let set = TireSet::builtin(&name).ok_or_else(|| {
                InputError::new(
                    "tire show",
                    &name,
                    format!(
                        "unknown tire set: expected one of {}",
                        BUILTIN_TIRE_SETS.join(", ")
                    ),
                )
            })?;
            console::out(&set.to_toml())
        }
        Cmd::Tire(TireCmd::Linearise { name, truck }) => {
            let tr = build_truck(&name, &truck)?;
            let (set, _) = tr.tangent_linear_tires().map_err(|e| {
                InputError::new(
                    "tire linearise",
                    &name,
                    format!("no static equilibrium: {e}"),
                )
            })?;
            console::out(&set.to_toml())
        }
        Cmd::Tire(TireCmd::List) => {
            let mut text = String::new();
            for n in BUILTIN_TIRE_SETS {
                let s = TireSet::builtin(n).expect("built-in");
                text += &format!(
                    "{n:<10} {} / {}: {}\n",
                    s.front.name, s.rear.name, s.description
                );
            }
            console::out(&text)
        }
        Cmd::Vehicle(VehicleCmd::Show) => console::out(&Vehicle::fd20().to_toml()),
        Cmd::Modes(a) => modes(a),
        Cmd::Stability(a) => stability(a),
        Cmd::Study(a) => study(a),
        Cmd::Merge(a) => merge(a),
        Cmd::Sensitivity(a) => sensitivity(a),
        Cmd::Discrepancy(a) => discrepancy(a),
        Cmd::Synth(a) => synth(a),
        Cmd::DiscrepancyBenchmark(a) => discrepancy_benchmark(a),
        Cmd::Simulate(a) => simulate(a),
        Cmd::Sweep(a) => sweep(a),
    }
}

fn build_truck(tire: &str, t: &TruckArgs) -> Result<Truck, Error> {
    let (mut vehicle, mut set, effects) = match &t.model {
        Some(p) => {
            let m = tirelab::model_file::load(p)?;
            (m.vehicle, m.tires, m.effects)
        }
        None => (
            Vehicle::load(&t.vehicle)?,
            TireSet::load(tire)?,
            Default::default(),
        ),
    };
    let check = |field: &str, v: Option<f64>| -> Result<Option<f64>, InputError> {
        v.map(|x| {
            // Truck::new warns about an unusual value (once); here the range.
            tirelab::limits::DAMPING_N_S_PER_M
                .check(field, x)
                .map_err(|e| e.in_source("command line"))
        })
        .transpose()
    };
    let all = check("--damping", t.damping)?;
    let front = check("--damping-front", t.damping_front)?.or(all);
    let rear = check("--damping-rear", t.damping_rear)?.or(all);
    if let Some(c) = front {
        set.front.damping_n_s_per_m = c;
    }
    if let Some(c) = rear {
        set.rear.damping_n_s_per_m = c;
    }
    if let Some(h) = t.lift_m {
        return Err(InputError::new(
            "--lift-m",
            h,
            "vibration runs carry the load in travel only [conv §9]; a raised load is a \
             tilt-table case: use `tirelab stability --lift-m`",
        )
        .in_source("command line")
        .into());
    }
    if let Some(kg) = t.payload_kg {
        let kg = tirelab::statics::check_payload_kg("--payload-kg", kg)
            .map_err(|e| e.in_source("command line"))?;
        let p = tirelab::statics::payload_of(&vehicle, kg);
        vehicle = vehicle.with_payload(p);
    }
    let (tire_source, vehicle_source) = match &t.model {
        Some(p) => (
            format!("--model {}", p.display()),
            format!("--model {}", p.display()),
        ),
        None => (format!("--tire {tire}"), format!("--vehicle {}", t.vehicle)),
    };
    let truck = Truck::new(vehicle, set)
        .map_err(|e| e.in_source(&t.vehicle))?
        .with_effects(effects);
    // No static pose is bad input: say which file and which law (or payload) [issue #8 §4].
    truck.checked_equilibrium(&tire_source, &vehicle_source)?;
    Ok(truck)
}

fn sim_params(n: &NumArgs, record_wheels: bool) -> Result<SimParams, Error> {
    let method = match n.method {
        MethodName::Dopri5 => Method::Dopri5 {
            tolerance: n.tolerance,
            max_step_s: 0.05,
            exact_output: false,
        },
        MethodName::Rk4 => Method::Rk4 {
            step_s: n.step_ms * 1e-3,
        },
    };
    let p = SimParams {
        method,
        record_wheels,
        ..Default::default()
    };
    p.validate().map_err(|e| {
        let e = match (n.method, e.field.as_str()) {
            (MethodName::Rk4, "step_s") => InputError::new(
                "--step-ms",
                tirelab::limits::fmt_num(n.step_ms),
                tirelab::limits::RK4_STEP_MS.expected(),
            ),
            (_, "tolerance") => InputError::new(
                "--tolerance",
                tirelab::limits::fmt_num(n.tolerance),
                e.reason,
            ),
            _ => e,
        };
        e.in_source("command line")
    })?;
    Ok(p)
}

/// `--threads` and `RAYON_NUM_THREADS`, checked against [`tirelab::limits::THREADS`].
fn check_threads(threads: Option<usize>) -> Result<Option<usize>, Error> {
    let env = std::env::var_os("RAYON_NUM_THREADS");
    Ok(tirelab::limits::threads(threads, env.as_deref())
        .map_err(|e| e.in_source("command line"))?)
}

/// The RK4 step against the truck's fastest mode ([`Truck::check_step`]), named `--step-ms`.
fn check_step(truck: &Truck, p: &SimParams, n: &NumArgs) -> Result<(), Error> {
    truck.check_step(&p.method).map_err(|e| {
        InputError {
            field: "--step-ms".into(),
            value: tirelab::limits::fmt_num(n.step_ms),
            ..e
        }
        .in_source("command line")
        .into()
    })
}

fn with_pool<T: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> T + Send,
) -> Result<(T, usize), Error> {
    match check_threads(threads)? {
        None => Ok((f(), rayon::current_num_threads())),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| InputError::new("--threads", n, e.to_string()))?;
            Ok((pool.install(f), n))
        }
    }
}

/// `text` to the `--out` file (atomically: see `tirelab::fsutil`) or to standard output.
fn emit(text: &str, out: Option<&PathBuf>) -> Result<(), Error> {
    match out {
        Some(path) => fsutil::write_atomic(path, text.as_bytes()),
        None => console::out(text),
    }
}

fn synth(a: SynthArgs) -> Result<(), Error> {
    let mut effects = vec![];
    for e in &a.effect {
        let e = tirelab::effects::Effect::parse(e, "--effect")
            .map_err(|e| e.in_source("command line"))?;
        if !e.is_none() {
            effects.push(e);
        }
    }
    let spec = tirelab::discrepancy::synth::SynthSpec {
        tire: a.tire.clone(),
        effects: tirelab::effects::Effects(effects),
        noise_ms2: a.noise,
        seed: a.seed,
        speeds_kmh: truck::parse_speeds(&a.speeds).map_err(|e| e.in_source("command line"))?,
        runs_per_speed: a.runs,
        speed_jitter: a.jitter,
        traces: !a.no_traces,
        sample_rate_hz: 1000.0,
        forms: a
            .form
            .iter()
            .map(|f| {
                tirelab::discrepancy::forms::Form::parse(f, "--form")
                    .map_err(|e| e.in_source("command line"))
            })
            .collect::<Result<_, _>>()?,
    };
    let _lock = fsutil::lock_dir(&a.out)?;
    tirelab::discrepancy::synth::synth_with_progress(&spec, &a.out, true)?;
    console::out(&format!("measurement set written to {}\n", a.out.display()))
}

fn discrepancy_benchmark(a: BenchmarkArgs) -> Result<(), Error> {
    use tirelab::discrepancy::benchmark::{self as bench, Kind};
    let spec = bench::Spec {
        seeds: a.seeds.clone(),
        noise_ms2: a.noise.clone(),
        traces: match a.traces.as_str() {
            "with" => vec![true],
            "without" => vec![false],
            _ => vec![true, false],
        },
        effects: if a.effects.is_empty() {
            bench::Spec::default().effects
        } else {
            a.effects.clone()
        },
        kinds: if a.kinds.is_empty() {
            Kind::ALL.to_vec()
        } else {
            Kind::ALL
                .iter()
                .copied()
                .filter(|k| a.kinds.iter().any(|n| n == k.name()))
                .collect()
        },
        speed_jitter: a.jitter,
        progress: true,
    };
    // Every argument is checked before the first (slow) case runs.
    bench::cases(&spec)?;
    let _lock = fsutil::lock_dir(&a.out)?;
    let t0 = Instant::now();
    let (b, threads) = with_pool(a.threads, || {
        bench::benchmark(
            &spec,
            &tirelab::discrepancy::Options {
                run_speeds: run_speeds_arg(&a.run_speeds),
                ..Default::default()
            },
        )
    })?;
    let b = b?;
    let wall = t0.elapsed().as_secs_f64();
    fsutil::ensure_dir(&a.out)?;
    let mut json = serde_json::to_value(&b).expect("serialisable");
    json["timing"] = serde_json::json!({ "wall_time_s": wall, "threads": threads });
    fsutil::write_atomic(
        &a.out.join("benchmark.json"),
        (serde_json::to_string_pretty(&json).expect("serialisable") + "\n").as_bytes(),
    )?;
    let md = format!(
        "# Discrepancy benchmark\n\n{}\nWall time {:.0} s on {} threads.\n",
        bench::markdown(&b),
        wall,
        threads
    );
    fsutil::write_atomic(&a.out.join("benchmark.md"), md.as_bytes())?;
    console::out(&format!(
        "{} cases; benchmark.json and benchmark.md in {} ({:.0} s)\n",
        b.results.len(),
        a.out.display(),
        wall
    ))
}

fn discrepancy(a: DiscrepancyArgs) -> Result<(), Error> {
    let set = tirelab::discrepancy::measured::MeasuredSet::load(&a.dir)?;
    let opts = tirelab::discrepancy::Options {
        use_traces: !a.no_traces,
        run_speeds: run_speeds_arg(&a.run_speeds),
        seed: a.seed,
        progress: true,
        ..Default::default()
    };
    let name = a
        .dir
        .file_name()
        .map_or("set".to_string(), |n| n.to_string_lossy().into_owned());
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("results").join(format!("discrepancy-{name}")));
    let _lock = fsutil::lock_dir(&dir)?;
    let t0 = Instant::now();
    let (out, _) = with_pool(a.threads, || tirelab::discrepancy::run(&set, &opts))?;
    let out = out?;
    let wall = t0.elapsed().as_secs_f64();
    let files = tirelab::report::write_discrepancy(&set, &out, &dir, wall)?;
    console::out(&format!(
        "{}\n  {} files in {} ({:.1} s)\n",
        out.verdict,
        files.len(),
        dir.display(),
        wall
    ))
}

fn study(a: StudyArgs) -> Result<(), Error> {
    use tirelab::study::AnyStudy;
    if let Some(dir) = &a.list {
        let mut text = String::new();
        for (path, s) in tirelab::study::list(dir)? {
            text += &match s {
                Ok(s) => format!(
                    "{:<40} {:<45} {}\n",
                    path.display(),
                    s.summary(),
                    s.description().lines().next().unwrap_or("")
                ),
                Err(e) => format!("{:<40} invalid: {e}\n", path.display()),
            };
        }
        return console::out(&text);
    }
    let file = a.file.as_ref().expect("clap requires FILE unless --list");
    let any = AnyStudy::load(file)?;
    // The numeric flags are checked by --check too (they would be at the start of the run).
    sim_params(&a.num, false)?;
    check_threads(a.num.threads)?;
    // Both kinds simulate with the command line's integrator settings, validated as for sweep.
    let sim = SimParams {
        contact_stats: false,
        ..sim_params(&a.num, false)?
    };
    let env = |k: &str| std::env::var(k).ok();
    let shard = tirelab::shard::Shard::resolve(a.shard.as_deref(), a.shard_count, &env)
        .map_err(|e| e.in_source("command line"))?;
    if a.check {
        let part = shard.map_or(String::new(), |(s, _)| {
            let target = tirelab::shard::Target::Study {
                study: any.clone(),
                sim,
            };
            let (mine, all) = tirelab::shard::count(&target, s);
            format!("; shard {s}: {mine} of {all} items")
        });
        return console::out(&format!(
            "{}: valid: study {}, {}{part}\n",
            file.display(),
            any.name(),
            any.summary()
        ));
    }
    if let Some((shard, from)) = shard {
        if let AnyStudy::Parametric(study) = &any {
            for c in &study.configurations {
                check_step(&c.truck, &sim, &a.num)
                    .map_err(|e| InputError::new(&c.name, "", e.to_string()))?;
            }
        }
        let target = tirelab::shard::Target::Study { study: any, sim };
        return run_shard(
            a.out.as_ref(),
            &target,
            shard,
            &from,
            a.num.threads,
            a.quiet,
        );
    }
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("results").join(any.name()));
    // One run at a time per output folder, for the whole run (journals included).
    let _lock = fsutil::lock_dir(&dir)?;
    let mut text = String::new();
    match any {
        AnyStudy::Parametric(study) => {
            let opts = tirelab::study::run::RunOptions {
                sim,
                progress: !a.quiet,
                ..Default::default()
            };
            for c in &study.configurations {
                check_step(&c.truck, &opts.sim, &a.num)
                    .map_err(|e| InputError::new(&c.name, "", e.to_string()))?;
            }
            let (res, _) = with_pool(a.num.threads, || tirelab::study::run::run(&study, &opts))?;
            let res = res?;
            let files = tirelab::report::write_study(&study, &res, &dir)?;
            let agree = res.statements.iter().filter(|s| s.agrees).count();
            text += &format!(
                "study {}: {} runs in {:.3} s on {} threads; {} files in {}\n",
                study.name,
                res.runs,
                res.timing.wall_time_s,
                res.timing.threads,
                files.len(),
                dir.display()
            );
            if !res.statements.is_empty() {
                text += &format!(
                    "  {agree} of {} statements of the report agree (see report.md)\n",
                    res.statements.len()
                );
            }
        }
        AnyStudy::Optimise(mut study) => {
            study.set_sim(sim);
            let (res, _) = with_pool(a.num.threads, || {
                tirelab::study::optimise::run(&study, &dir, a.resume, !a.quiet)
            })?;
            let (res, tires) = res?;
            let files = tirelab::report::write_optimise(&res, &tires, &dir)?;
            text += &format!(
                "study {}: {} optimisation runs in {:.2} s on {} threads; {} files in {}\n",
                study.name,
                res.runs.len(),
                res.timing.wall_time_s,
                res.timing.threads,
                files.len(),
                dir.display()
            );
            for r in &res.recommended {
                text += &format!(
                    "  {:<28} mean γRMS {:.4} m/s² ({:+.1} % vs {}), {} evaluations -> {}\n",
                    r.name,
                    r.mean_gamma_rms_ms2,
                    -r.improvement * 100.0,
                    res.reference.name,
                    r.evaluations,
                    dir.join(&r.tire_file).display()
                );
            }
            for r in res.runs.iter().filter(|r| r.feasible_evaluations == 0) {
                text += &format!(
                    "  {:<28} no feasible design in {} evaluations: nothing recommended\n",
                    r.name, r.evaluations
                );
            }
        }
    }
    console::out(&text)
}

/// One shard of a study or a sensitivity analysis ([`tirelab::shard::run_shard`]).
fn run_shard(
    out: Option<&PathBuf>,
    target: &tirelab::shard::Target,
    shard: tirelab::shard::Shard,
    from: &str,
    threads: Option<usize>,
    quiet: bool,
) -> Result<(), Error> {
    let dir = out.cloned().unwrap_or_else(|| target.default_dir(shard));
    let _lock = fsutil::lock_dir(&dir)?;
    let (r, _) = with_pool(threads, || {
        tirelab::shard::run_shard(target, shard, &dir, !quiet)
    })?;
    let r = r?;
    let what = match target {
        tirelab::shard::Target::Study { .. } => "study",
        tirelab::shard::Target::Sensitivity(_) => "sensitivity of study",
    };
    console::out(&format!(
        "{what} {} shard {} (from {from}): {} of {} items; {} run, {} skipped (journaled before) in {:.3} s; journal {}\n",
        target.name(),
        r.shard,
        r.assigned,
        r.total,
        r.ran,
        r.skipped,
        r.wall_time_s,
        r.journal.display()
    ))
}

fn merge(a: MergeArgs) -> Result<(), Error> {
    let m = tirelab::shard::merge(&a.dirs, &a.out)?;
    // A sensitivity analysis prints its table, as unsharded.
    let table = m
        .sensitivity
        .as_ref()
        .map_or(String::new(), |r| tirelab::sensitivity::output::to_text(r));
    let what = if m.sensitivity.is_some() {
        "sensitivity of study"
    } else {
        "study"
    };
    console::out(&format!(
        "{table}{what} {}: merged {} shards, {} items in {:.3} s; {} files in {}\n",
        m.study,
        m.shards,
        m.items,
        m.wall_time_s,
        m.files.len(),
        a.out.display()
    ))
}

fn sensitivity(a: SensitivityArgs) -> Result<(), Error> {
    use tirelab::limits;
    use tirelab::sensitivity::{self, parse_count, problem, Method, Settings};
    let cl = |e: InputError| Error::from(e.in_source("command line"));
    let count = |flag: &str, text: &str, l: &limits::Limit| parse_count(flag, text, l).map_err(cl);
    let settings = Settings {
        method: Method::parse("--method", &a.method).map_err(cl)?,
        samples: count("--samples", &a.samples, &limits::SENSITIVITY_SAMPLES)? as usize,
        seed: count("--seed", &a.seed, &limits::SENSITIVITY_SEED)? as u32,
        bootstrap: count("--bootstrap", &a.bootstrap, &limits::SENSITIVITY_BOOTSTRAP)? as usize,
        trajectories: count(
            "--trajectories",
            &a.trajectories,
            &limits::MORRIS_TRAJECTORIES,
        )? as usize,
        levels: count("--levels", &a.levels, &limits::MORRIS_LEVELS)? as usize,
    };
    let json = match a.format.as_str() {
        "text" => false,
        "json" => true,
        other => {
            return Err(cl(InputError::new(
                "--format",
                other,
                "expected text or json",
            )))
        }
    };
    let radius = match &a.radius {
        None => None,
        Some(t) => {
            let v: f64 = t.trim().parse().map_err(|_| {
                cl(InputError::new(
                    "--radius",
                    t,
                    format!("not a number: {}", limits::SENSITIVITY_RADIUS.expected()),
                ))
            })?;
            Some(
                limits::SENSITIVITY_RADIUS
                    .check("--radius", v)
                    .map_err(cl)?,
            )
        }
    };
    check_threads(a.threads)?;
    let study = match tirelab::study::AnyStudy::load(&a.file)? {
        tirelab::study::AnyStudy::Optimise(s) => s,
        tirelab::study::AnyStudy::Parametric(s) => {
            return Err(InputError::new(
                "kind",
                "parametric",
                format!(
                    "study {} has no design variables: sensitivity needs an optimisation study (kind = \"optimise\")",
                    s.name
                ),
            )
            .in_source(a.file.display().to_string())
            .into())
        }
    };
    let opts = problem::Options {
        settings,
        run: a.run.clone(),
        around: a.around.clone(),
        radius,
        progress: !a.quiet,
    };
    let env = |k: &str| std::env::var(k).ok();
    let shard = tirelab::shard::Shard::resolve(a.shard.as_deref(), a.shard_count, &env)
        .map_err(|e| e.in_source("command line"))?;
    if let Some((shard, from)) = shard {
        if json {
            return Err(cl(InputError::new(
                "--format",
                "json",
                "a shard writes only its journal, not sensitivity.json: merge the shards (tirelab merge DIR... --out DIR)",
            )));
        }
        let p = problem::Prepared::new(&study, &opts)?;
        let target = tirelab::shard::Target::Sensitivity(Box::new(p));
        return run_shard(a.out.as_ref(), &target, shard, &from, a.threads, a.quiet);
    }
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| problem::default_dir(&study));
    let _lock = fsutil::lock_dir(&dir)?;
    let (res, threads) = with_pool(a.threads, || problem::run(&study, &opts))?;
    let (report, wall) = res?;
    let files = sensitivity::output::write(&report, &dir)?;
    let mut text = if json {
        sensitivity::output::to_json(&report)
    } else {
        sensitivity::output::to_text(&report)
    };
    if !json {
        text += &format!(
            "{} evaluations in {:.2} s on {} threads; {} files in {}\n",
            report.evaluations,
            wall,
            threads,
            files.len(),
            dir.display()
        );
    }
    console::out(&text)
}

fn stability(a: StabilityArgs) -> Result<(), Error> {
    use tirelab::statics;
    let (vehicle, tires) = match &a.model {
        Some(p) => {
            let m = tirelab::model_file::load(p)?;
            let tires = statics::static_tires(&m.tires, &m.effects)
                .map_err(|e| e.in_source(p.display().to_string()))?;
            (m.vehicle, tires)
        }
        None => (Vehicle::load(&a.vehicle)?, TireSet::load(&a.tire)?),
    };
    let cl = |e: InputError| e.in_source("command line");
    let kg = match a.payload_kg {
        Some(kg) => statics::check_payload_kg("--payload-kg", kg).map_err(cl)?,
        None => vehicle.payload.map_or(0.0, |p| p.mass_kg),
    };
    let lift = statics::check_lift_m("--lift-m", a.lift_m).map_err(cl)?;
    let s = statics::stability(&vehicle, &tires, kg, lift)?;
    let text = match a.out.format {
        Format::Table => s.to_table(),
        Format::Csv => s.to_csv(),
        Format::Json => output::json(&s),
    };
    emit(&text, a.out.out.as_ref())
}

fn modes(a: ModesArgs) -> Result<(), Error> {
    let truck = build_truck(&a.tire, &a.truck)?;
    let m = truck.modes()?;
    let text = match a.out.format {
        Format::Table => output::modes_table(&truck.tires.name, &m),
        Format::Csv => output::modes_csv(&m),
        Format::Json => output::json(&serde_json::json!({ "tire": truck.tires.name, "modal": m })),
    };
    emit(&text, a.out.out.as_ref())
}

fn simulate(a: SimulateArgs) -> Result<(), Error> {
    let speed =
        truck::validate_speed("--speed", a.speed).map_err(|e| e.in_source("command line"))?;
    let truck = build_truck(&a.tire, &a.truck)?;
    let trace_path = a.out.clone();
    let params = sim_params(&a.num, trace_path.is_some() || a.plot.is_some())?;
    check_step(&truck, &params, &a.num)?;
    let gamma = GammaRmsSettings::default();
    let ((report, run), _) = with_pool(a.num.threads, || {
        SimulateReport::compute(&truck, speed, &params, &gamma)
    })
    .and_then(|(r, n)| Ok((r?, n)))?;
    for w in truck
        .tires
        .stiffness_warnings(&run.criteria.max_deflection_m)
    {
        console::note(&format!("warning: {} km/h: {w}", speed));
    }
    for w in truck.tires.range_warnings(run.response.max_deflection_m) {
        console::note(&format!("warning: {w}"));
    }
    let text = match a.format {
        Format::Table => output::simulate_table(&report),
        Format::Csv => output::simulate_csv(&report),
        Format::Json => output::json(&report),
    };
    console::out(&text)?;
    let wheels = run.response.wheels.as_ref();
    if let (Some(path), Some(w)) = (trace_path.as_ref(), wheels) {
        emit(
            &output::trace_csv(
                run.response.dt_s,
                &run.response.seat_accel_ms2,
                &run.filtered_ms2,
                &run.weighted_ms2,
                w,
            ),
            Some(path),
        )?;
    }
    if let (Some(path), Some(w)) = (a.plot.as_ref(), wheels) {
        let dt = run.response.dt_s;
        let t: Vec<f64> = (0..run.response.seat_accel_ms2.len())
            .map(|k| k as f64 * dt)
            .collect();
        let accel = Chart::new(
            format!(
                "{} at {} km/h: seat-base vertical acceleration",
                truck.tires.name, speed
            ),
            "time (s)",
            "acceleration (m/s²)",
            vec![
                Series {
                    label: "raw".into(),
                    x: t.clone(),
                    y: run.response.seat_accel_ms2.clone(),
                    markers: false,
                },
                Series {
                    label: "10 Hz low-pass (γRMS input)".into(),
                    x: t.clone(),
                    y: run.filtered_ms2.clone(),
                    markers: false,
                },
            ],
        );
        let defl = Chart::new(
            "tire deflection (R − z)",
            "time (s)",
            "deflection (cm)",
            Wheel::ALL
                .iter()
                .enumerate()
                .map(|(i, wh)| Series {
                    label: wh.label().into(),
                    x: t.clone(),
                    y: w.deflection_m.iter().map(|d| d[i] * 100.0).collect(),
                    markers: false,
                })
                .collect(),
        );
        plot::draw(path, &[accel, defl])?;
    }
    Ok(())
}

fn sweep(a: SweepArgs) -> Result<(), Error> {
    let speeds = truck::parse_speeds(&a.speeds).map_err(|e| e.in_source("command line"))?;
    let names: Vec<&str> = a
        .tire
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .collect();
    if names.is_empty() {
        return Err(InputError::new("--tire", &a.tire, "no tire set given")
            .in_source("command line")
            .into());
    }
    // A model file defines the truck: one sweep.
    let names: Vec<&str> = if a.truck.model.is_some() {
        vec!["model"]
    } else {
        names
    };
    let trucks = names
        .iter()
        .map(|n| build_truck(n, &a.truck))
        .collect::<Result<Vec<_>, _>>()?;
    let params = SimParams {
        contact_stats: false,
        ..sim_params(&a.num, false)?
    };
    for truck in &trucks {
        check_step(truck, &params, &a.num)?;
    }
    let gamma = GammaRmsSettings::default();
    let mut reports = vec![];
    let bar = tirelab::progress::bar((trucks.len() * speeds.len()) as u64, "sweep", "runs", true);
    let step = || bar.inc(1);
    for truck in &trucks {
        let (report, _) = with_pool(a.num.threads, || {
            SweepReport::compute(truck, &speeds, &params, &gamma, &step)
        })?;
        let report = report?;
        let sweep = &report.sweep;
        for w in truck.tires.stiffness_warnings(&sweep.max_deflection_m()) {
            console::note(&format!("warning: {}: {w}", sweep.tire));
        }
        for w in truck.tires.range_warnings(sweep.max_deflection_m()) {
            console::note(&format!("warning: {w}"));
        }
        reports.push(report);
    }
    bar.finish_and_clear();
    let text = match a.out.format {
        Format::Table => output::sweep_table(&reports),
        Format::Csv => output::sweep_csv(&reports),
        Format::Json => output::sweep_json(&reports),
    };
    emit(&text, a.out.out.as_ref())?;
    if let Some(path) = &a.plot {
        let chart = Chart::new(
            "γRMS over one 1 x 15 cm obstacle (max 1-s RMS, 10 Hz low-pass)",
            "speed (km/h)",
            "γRMS (m/s²)",
            reports
                .iter()
                .map(|r| Series {
                    label: format!("{} (mean {:.3})", r.sweep.tire, r.sweep.mean_gamma_rms_ms2),
                    x: r.sweep.speeds_kmh.clone(),
                    y: r.sweep.gamma_rms_ms2.clone(),
                    markers: true,
                })
                .collect(),
        );
        plot::draw(path, &[chart])?;
        if a.out.out.is_some() || a.out.format == Format::Table {
            note(&format!("plot written to {}", path.display()));
        }
    }
    Ok(())
}
