//! The command line's arguments: clap types only. Each converts into the application layer's
//! request ([`tirelab::app`]); no rule lives here.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use tirelab::app::{self, Front, Integrator, Numerics};
use tirelab::output::Format;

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
pub struct Cli {
    #[command(subcommand)]
    pub cmd: Cmd,
}

#[derive(Subcommand)]
pub enum Cmd {
    /// One run at one speed: every criterion, and optionally the time history and a plot.
    Simulate(SimulateArgs),
    /// γRMS per speed over a speed sweep (default 2..15 km/h), in parallel, for one or more tire sets.
    Sweep(SweepArgs),
    /// Static equilibrium and the heave / pitch / roll modes of the linearised truck.
    Modes(ModesArgs),
    /// Tilt-table stability (docs/model.md#stability): wheel loads, lateral lift / tip and forward tip angles,
    /// unladen and with a payload in travel and raised.
    Stability(StabilityArgs),
    /// Run a study file (parametric, optimisation or shift) and write its report.
    Study(StudyArgs),
    /// Merge the shard folders of a sharded study (`study --shard`) or sensitivity analysis
    /// (`sensitivity --shard`) into the outputs of an unsharded run.
    Merge(MergeArgs),
    /// Make report.html again from a finished (or merged) results folder, without simulating:
    /// the page a study, merge, sensitivity, discrepancy or calibration run writes, to open in a
    /// browser.
    Report(ReportArgs),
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
    /// The calibration check of the discrepancy verdicts' confidence and intervals: sets drawn
    /// from the stated prior through the workflow; writes calibration.json, calibration.md and
    /// the reliability diagram (with --fit: the confidence map fitted on these sets).
    DiscrepancyCalibration(CalibrationArgs),
    /// Built-in tire sets.
    #[command(subcommand)]
    Tire(TireCmd),
    /// The built-in vehicle.
    #[command(subcommand)]
    Vehicle(VehicleCmd),
}

#[derive(Subcommand)]
pub enum TireCmd {
    /// Print a built-in tire set as TOML (a template for --tire FILE.toml).
    Show {
        /// pneumatic, solid or mixed.
        name: String,
    },
    /// List the built-in tire sets.
    List,
    /// Print the linear set with the tire set's tangent stiffness at the truck's own static
    /// point (per axle, at its most loaded wheel; unladen, or with --payload-kg) as TOML: the
    /// "same static stiffness, no curvature" counterpart of a non-linear law.
    Linearise {
        /// A built-in set or a tire-set TOML file (none with --model: the model file's set).
        #[arg(required_unless_present = "model")]
        name: Option<String>,
        #[command(flatten)]
        truck: TruckArgs,
    },
}

#[derive(Subcommand)]
pub enum VehicleCmd {
    /// Print the built-in KOMATSU FD20 as TOML (a template for --vehicle FILE.toml).
    Show,
}

#[derive(Args, Clone)]
pub struct TruckArgs {
    /// A model file (a truck with model extensions, as `tirelab discrepancy` writes it); it
    /// replaces --tire and --vehicle, so it is refused beside either.
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// Vehicle: `fd20` (built-in, the default) or a vehicle TOML file.
    #[arg(long)]
    pub vehicle: Option<String>,
    /// Viscous damping of all four tires (N s/m), replacing the tire set's own (refused beside
    /// --damping-front / --damping-rear).
    #[arg(long, value_name = "N_S_PER_M", allow_negative_numbers = true)]
    pub damping: Option<f64>,
    /// Viscous damping of the front tires (N s/m).
    #[arg(long, value_name = "N_S_PER_M", allow_negative_numbers = true)]
    pub damping_front: Option<f64>,
    /// Viscous damping of the rear tires (N s/m).
    #[arg(long, value_name = "N_S_PER_M", allow_negative_numbers = true)]
    pub damping_rear: Option<f64>,
    /// Payload on the forks (kg; the FD20's rated load is 2000), carried in travel (docs/model.md#payload):
    /// a 1 m cube 0.95 m ahead of the front axle, or the vehicle file's [payload]. Default: the
    /// vehicle file's payload, else none.
    #[arg(long, value_name = "KG", allow_negative_numbers = true)]
    pub payload_kg: Option<f64>,
    /// Static only: vibration runs carry the load in travel (docs/model.md#payload), so this is rejected
    /// here; use `tirelab stability --lift-m`.
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub lift_m: Option<f64>,
}

#[derive(Args, Clone)]
pub struct NumArgs {
    /// Integrator.
    #[arg(long, value_enum, default_value = "dopri5")]
    pub method: Integrator,
    /// DOPRI5 tolerance (relative to 1 cm / 10 mrad / 0.1 m/s state scales).
    #[arg(long, default_value_t = 1e-5, allow_negative_numbers = true)]
    pub tolerance: f64,
    /// RK4 step (ms).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub step_ms: f64,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
}

#[derive(Args, Clone)]
pub struct OutArgs {
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
    /// Write the output to this file instead of standard output.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

#[derive(Args)]
pub struct SimulateArgs {
    /// Tire set: pneumatic (the default), solid, mixed or a tire-set TOML file.
    #[arg(long)]
    pub tire: Option<String>,
    /// Speed (km/h); its range is in docs/reference/limits.md.
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    pub speed: f64,
    #[command(flatten)]
    pub truck: TruckArgs,
    #[command(flatten)]
    pub num: NumArgs,
    /// Output format of the criteria (printed on standard output).
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
    /// Write the time history (time, raw / filtered / Wk-weighted seat acceleration, wheel
    /// deflections and forces) as CSV to this file.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Plot the seat acceleration and wheel deflections (.svg or .png).
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

#[derive(Args)]
pub struct SweepArgs {
    /// Tire set(s), comma-separated: pneumatic, solid, mixed or tire-set TOML files (default:
    /// all three built-in sets).
    #[arg(long)]
    pub tire: Option<String>,
    /// Speeds (km/h): start:stop:step (inclusive) or a list, e.g. 2:15:1 or 5,7.5,10.
    #[arg(long, default_value = "2:15:1")]
    pub speeds: String,
    #[command(flatten)]
    pub truck: TruckArgs,
    #[command(flatten)]
    pub num: NumArgs,
    #[command(flatten)]
    pub out: OutArgs,
    /// Plot γRMS against speed (.svg or .png).
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

#[derive(Args)]
pub struct DiscrepancyArgs {
    /// The measurement set folder (measured.toml, gamma_rms.csv, optional traces/).
    pub dir: PathBuf,
    /// Output folder (default: results/discrepancy-<folder name>/).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Ignore the traces (γRMS only).
    #[arg(long)]
    pub no_traces: bool,
    /// How each traced run's actual speed (estimated from its trace) enters the named model's
    /// fit: re-estimated against the named model and refitted, each run simulated at its own
    /// speed (simulated), one simulation per speed with a first-order correction per run
    /// (corrected: cheaper, but it biased the sensor offsets in the benchmark matrix), or not
    /// at all (nominal: estimates reported only).
    #[arg(long, default_value = "simulated", value_parser = tirelab::discrepancy::RunSpeeds::NAMES)]
    pub run_speeds: String,
    /// Seed of the calibrations.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Args)]
pub struct BenchmarkArgs {
    /// Seeds (comma-separated): one set per cell and seed.
    #[arg(long, value_delimiter = ',', default_values_t = [11u64, 12])]
    pub seeds: Vec<u64>,
    /// Sensor noise levels (m/s², comma-separated).
    #[arg(long, value_delimiter = ',', default_values_t = [0.05, 0.15])]
    pub noise: Vec<f64>,
    /// With traces, without (γRMS only), or both.
    #[arg(long, value_enum, default_value = "both")]
    pub traces: app::discrepancy::Traces,
    /// Catalogue effects of the exact/alternative/paired cells (comma-separated; default all).
    #[arg(long, value_delimiter = ',')]
    pub effects: Vec<String>,
    /// Cells (comma-separated): exact, alternative, paired, absent, unexplained (default all).
    #[arg(long, value_delimiter = ',', value_parser = ["exact", "alternative", "paired", "absent", "unexplained"])]
    pub kinds: Vec<String>,
    /// Speed jitter levels (fractions, comma-separated): every cell runs at each.
    #[arg(long, value_delimiter = ',', default_values_t = [0.02])]
    pub jitter: Vec<f64>,
    /// The workflow's `discrepancy --run-speeds`.
    #[arg(long, default_value = "simulated", value_parser = tirelab::discrepancy::RunSpeeds::NAMES)]
    pub run_speeds: String,
    /// Output folder (benchmark.json, benchmark.md).
    #[arg(long)]
    pub out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Args)]
pub struct CalibrationArgs {
    /// Seed of the prior's sequence of sets (the shipped map was fitted on seed 1).
    #[arg(long, default_value_t = 2)]
    pub seed: u64,
    /// Sets drawn: the first SETS of the seed's sequence.
    #[arg(long, default_value_t = 200)]
    pub sets: usize,
    /// Also fit the confidence map on these sets (confidence_map.json).
    #[arg(long)]
    pub fit: bool,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Continue the folder's sets.jsonl (same seed) instead of refusing it.
    #[arg(long)]
    pub resume: bool,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Args)]
pub struct SynthArgs {
    /// Hidden effect(s): NAME:param=value,... (repeat for a mix), or `none` (with --form: the
    /// forms alone).
    #[arg(long, required = true)]
    pub effect: Vec<String>,
    /// Tire set: pneumatic, solid, mixed or a tire-set TOML file.
    #[arg(long, default_value = "pneumatic")]
    pub tire: String,
    /// White noise on the raw trace (m/s² RMS).
    #[arg(long, default_value_t = 0.05, allow_negative_numbers = true)]
    pub noise: f64,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Speeds (km/h): start:stop:step or a list.
    #[arg(long, default_value = "2:15:1")]
    pub speeds: String,
    /// Runs per speed.
    #[arg(long, default_value_t = 2)]
    pub runs: usize,
    /// Speed jitter (fraction): actual = nominal × (1 ± jitter).
    #[arg(long, default_value_t = 0.01)]
    pub jitter: f64,
    /// Write γRMS only (no traces/).
    #[arg(long)]
    pub no_traces: bool,
    /// Alternative form of an effect (repeatable): damping-table[:speeds_kmh=5/10/12,front=..,rear=..],
    /// progressive-stiffness:front_per_cm=G,rear_per_cm=G, hysteretic-mount:freq_hz=F,loss_factor=E,
    /// obstacle-heights:heights_m=H1/H2/.., pitch-inertia:factor=K.
    #[arg(long)]
    pub form: Vec<String>,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Args)]
pub struct StudyArgs {
    /// The study file (TOML).
    #[arg(required_unless_present = "list")]
    pub file: Option<PathBuf>,
    /// Validate the study file (and every file it names) without running it.
    #[arg(long, conflicts_with = "list")]
    pub check: bool,
    /// List the study files of a folder.
    #[arg(long, value_name = "DIR", num_args = 0..=1, default_missing_value = "studies")]
    pub list: Option<PathBuf>,
    /// Output folder (default: results/<study name>/).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Optimisation studies: continue from the journals in the output folder (a killed run gives
    /// the same result as an uninterrupted one).
    #[arg(long)]
    pub resume: bool,
    /// Run only shard I of N (0-based: 0 <= I < N) of the study's independent items, journaled
    /// in the output folder (default results/<study>-shard-I-of-N/); a rerun skips the items
    /// already done; `tirelab merge` joins the shards. Without it, a Slurm array task
    /// (SLURM_ARRAY_TASK_ID, _MIN, _STEP, _COUNT) or a Kubernetes Indexed Job pod
    /// (JOB_COMPLETION_INDEX with --shard-count) runs its own shard.
    #[arg(
        long,
        value_name = "I/N",
        conflicts_with = "list",
        allow_hyphen_values = true
    )]
    pub shard: Option<String>,
    /// The shard count N with JOB_COMPLETION_INDEX (the Indexed Job's `completions`).
    #[arg(long, value_name = "N", conflicts_with = "list")]
    pub shard_count: Option<usize>,
    #[command(flatten)]
    pub num: NumArgs,
}

#[derive(Args)]
pub struct MergeArgs {
    /// The shard folders (each written by `tirelab study FILE --shard I/N --out DIR` or
    /// `tirelab sensitivity STUDY --shard I/N --out DIR`).
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Output folder of the merged study.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

#[derive(Args)]
pub struct ReportArgs {
    /// The results folder (of `tirelab study`, `merge`, `sensitivity` or `discrepancy`).
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
}

#[derive(Args)]
pub struct SensitivityArgs {
    /// The optimisation study (TOML): its design variables, bounds, constraints and objective.
    pub file: PathBuf,
    /// sobol (first-order and total indices) or morris (elementary effects: μ*, σ).
    #[arg(long, default_value = "sobol")]
    pub method: String,
    /// Sobol: base samples N, a power of two (N (d + 2) evaluations).
    #[arg(
        long,
        value_name = "N",
        default_value = "64",
        allow_negative_numbers = true
    )]
    pub samples: String,
    /// Seed of the Sobol scramble, the Morris trajectories and the bootstrap.
    #[arg(long, default_value = "1", allow_negative_numbers = true)]
    pub seed: String,
    /// Bootstrap replicates of the 95 % intervals.
    #[arg(
        long,
        value_name = "B",
        default_value = "1000",
        allow_negative_numbers = true
    )]
    pub bootstrap: String,
    /// Morris: trajectories r (r (d + 1) evaluations).
    #[arg(
        long,
        value_name = "R",
        default_value = "10",
        allow_negative_numbers = true
    )]
    pub trajectories: String,
    /// Morris: grid levels p (even).
    #[arg(
        long,
        value_name = "P",
        default_value = "4",
        allow_negative_numbers = true
    )]
    pub levels: String,
    /// Analyse a neighbourhood of a design instead of the whole box: `reference` (the study's
    /// reference truck), `centre` (of the box), a built-in tire set or a tire-set file (e.g. an
    /// optimum the study exported).
    #[arg(long, value_name = "DESIGN")]
    pub around: Option<String>,
    /// Half-width of the neighbourhood, a fraction of each variable's range (default 0.1).
    #[arg(long, value_name = "FRACTION", allow_negative_numbers = true)]
    pub radius: Option<String>,
    /// The study run whose problem is analysed (default: the first).
    #[arg(long, value_name = "NAME")]
    pub run: Option<String>,
    /// Output folder (default: results/sensitivity-<study name>/).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// What is printed on standard output: text (a table) or json (sensitivity.json).
    #[arg(long, default_value = "text")]
    pub format: String,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Evaluate only shard I of N (0-based) of the design's sample blocks (4 Sobol rows or one
    /// Morris trajectory each), journaled in the output folder (default
    /// results/sensitivity-<study>-shard-I-of-N/); a rerun skips the blocks done; `tirelab merge`
    /// joins the shards. Without it, a Slurm array task or a Kubernetes Indexed Job pod (with
    /// --shard-count) runs its own shard, as for `study`.
    #[arg(long, value_name = "I/N", allow_hyphen_values = true)]
    pub shard: Option<String>,
    /// The shard count N with JOB_COMPLETION_INDEX (the Indexed Job's `completions`).
    #[arg(long, value_name = "N")]
    pub shard_count: Option<usize>,
}

#[derive(Args)]
pub struct StabilityArgs {
    /// Tire set: pneumatic (the default), solid, mixed or a tire-set TOML file.
    #[arg(long)]
    pub tire: Option<String>,
    /// Vehicle: `fd20` (built-in, the default) or a vehicle TOML file (its [payload], if any,
    /// gives the load's geometry and default mass).
    #[arg(long)]
    pub vehicle: Option<String>,
    /// A model file (a truck with model extensions); it replaces --tire and --vehicle, so it is
    /// refused beside either.
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// Payload (kg; rated 2000). 0: the unladen case only. Default: the vehicle file's
    /// payload, else 0.
    #[arg(long, value_name = "KG", allow_negative_numbers = true)]
    pub payload_kg: Option<f64>,
    /// Fork lift height of the raised case (m; default 3.0); the load's CoG is 0.5 m above it
    /// (docs/model.md#stability). Only with a payload: without one there is no raised case.
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub lift_m: Option<f64>,
    #[command(flatten)]
    pub out: OutArgs,
}

#[derive(Args)]
pub struct ModesArgs {
    /// Tire set: pneumatic (the default), solid, mixed or a tire-set TOML file.
    #[arg(long)]
    pub tire: Option<String>,
    #[command(flatten)]
    pub truck: TruckArgs,
    #[command(flatten)]
    pub out: OutArgs,
}

impl TruckArgs {
    /// The request's truck on the tire set `tire`.
    pub fn request(&self, tire: Option<&str>) -> app::truck::TruckRequest {
        app::truck::TruckRequest {
            tire: tire.map(str::to_string),
            vehicle: self.vehicle.clone(),
            model: self.model.clone(),
            damping: self.damping,
            damping_front: self.damping_front,
            damping_rear: self.damping_rear,
            payload_kg: self.payload_kg,
            lift_m: self.lift_m,
        }
    }
}

impl NumArgs {
    /// The request's numerics.
    pub fn numerics(&self) -> Numerics {
        Numerics {
            method: self.method,
            tolerance: self.tolerance,
            step_ms: self.step_ms,
            threads: threads(self.threads),
        }
    }
}

/// `--threads` as the request's (clap has refused a negative count).
pub fn threads(t: Option<usize>) -> Option<i64> {
    t.map(|n| n.min(i64::MAX as usize) as i64)
}

/// Numerics with only `--threads` (the commands that simulate with their own settings).
pub fn threads_only(t: Option<usize>) -> Numerics {
    Numerics {
        threads: threads(t),
        ..Numerics::default()
    }
}

/// The front end every request of the command line names.
pub const FRONT: Front = Front::Cli;
