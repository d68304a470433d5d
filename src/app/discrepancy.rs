//! The model-discrepancy workflows: a measurement set against the model
//! (`tirelab discrepancy`, `tirelab.discrepancy`), synthetic sets with a hidden effect
//! (`tirelab synth`) and the benchmark matrix that scores the workflow
//! (`tirelab discrepancy-benchmark`). The effects are described in docs/model.md#effects.

use std::path::PathBuf;
use std::time::Instant;

use crate::discrepancy::benchmark::{self as bench, Kind};
use crate::discrepancy::forms::Form;
use crate::discrepancy::measured::MeasuredSet;
use crate::discrepancy::synth::SynthSpec;
use crate::discrepancy::{confidence, reliability};
use crate::discrepancy::{Options, Outcome, RunSpeeds};
use crate::effects::{Effect, Effects};
use crate::error::Error;
use crate::fsutil;

use super::simulate::Speeds;
use super::{Front, Numerics};

/// Parse a `--run-speeds` / `run_speeds=` name.
pub fn run_speeds(front: Front, name: &str) -> Result<RunSpeeds, Error> {
    RunSpeeds::parse(name).ok_or_else(|| {
        front.bad(
            "run_speeds",
            name,
            format!("expected one of {}", RunSpeeds::NAMES.join(", ")),
        )
    })
}

/// `tirelab discrepancy DIR`.
#[derive(Debug, Clone)]
pub struct DiscrepancyRequest {
    /// The front end the request comes from: how its fields are named in errors ([`Front`]).
    pub front: Front,
    /// The measurement set folder (measured.toml, gamma_rms.csv, optional traces/;
    /// docs/guide/discrepancy.md#the-measurement-set): `DIR` / Python's `path`.
    pub dir: PathBuf,
    /// Output folder (default `results/discrepancy-<folder name>/`): `--out` / `out`.
    pub out: Option<PathBuf>,
    /// Use the traces when the set has them: false with `--no-traces` / `no_traces=True`.
    pub use_traces: bool,
    /// How each traced run's estimated speed enters the named model's fit
    /// (docs/guide/discrepancy.md#real-speeds-and-alignment): `--run-speeds` / `run_speeds`,
    /// parsed by [`run_speeds`].
    pub run_speeds: RunSpeeds,
    /// Seed of the calibrations: `--seed` / `seed`.
    pub seed: u64,
    /// Only `threads` is used (`--threads` / `threads`): the fits simulate with the workflow's
    /// own settings.
    pub numerics: Numerics,
    /// Show progress bars on standard error when it is a terminal (the CLI always asks; Python
    /// never does).
    pub progress: bool,
}

impl DiscrepancyRequest {
    /// The default workflow on the set in `dir`.
    pub fn new(front: Front, dir: impl Into<PathBuf>) -> Self {
        let d = Options::default();
        DiscrepancyRequest {
            front,
            dir: dir.into(),
            out: None,
            use_traces: d.use_traces,
            run_speeds: d.run_speeds,
            seed: d.seed,
            numerics: Numerics::default(),
            progress: false,
        }
    }
}

/// What the workflow found, and where its files are.
#[derive(Debug)]
pub struct DiscrepancyOutcome {
    /// The verdict, the candidate ranking and the selection steps (what `results.json` holds,
    /// docs/reference/outputs.md#tirelab-discrepancy).
    pub outcome: Outcome,
    /// Every file written, under `dir`.
    pub files: Vec<PathBuf>,
    /// The output folder the files went to (the request's `out` or its default).
    pub dir: PathBuf,
    /// Wall time of the workflow itself (s), without loading the set.
    pub wall_time_s: f64,
    /// Lines to show the user: a trace whose speed is not its file name's.
    pub warnings: Vec<String>,
}

/// Run the workflow on the request's set and write its report, results and model file.
pub fn discrepancy(req: &DiscrepancyRequest) -> Result<DiscrepancyOutcome, Error> {
    let set = MeasuredSet::load(&req.dir)?;
    req.numerics.threads(req.front)?;
    let opts = Options {
        use_traces: req.use_traces,
        run_speeds: req.run_speeds,
        seed: req.seed,
        progress: req.progress,
        ..Default::default()
    };
    let name = req
        .dir
        .file_name()
        .map_or("set".to_string(), |n| n.to_string_lossy().into_owned());
    let dir = super::out_dir(req.out.as_deref(), format!("discrepancy-{name}"));
    let (_lock, claim) = super::lock_output(req.front, &dir, fsutil::DISCREPANCY_OUTPUT)?;
    let t0 = Instant::now();
    let (out, _) = req
        .numerics
        .with_pool(req.front, || crate::discrepancy::run(&set, &opts))?;
    let out = out?;
    let wall = t0.elapsed().as_secs_f64();
    let files = crate::report::write_discrepancy(&set, &out, &dir, wall)?;
    claim.replace(&files)?;
    // A trace's speed comes from its file name (docs/guide/discrepancy.md): say so when the
    // trace shows another one. After the run, from its own estimates: only the traces whose
    // estimate found no speed near the file name's are searched again.
    let base = crate::truck::Truck::new(set.vehicle.clone(), set.tires.clone())?;
    let (warnings, _) = req.numerics.with_pool(req.front, || {
        crate::discrepancy::align::file_speed_warnings(&base, &set.traces, &out.compare.run_speeds)
    })?;
    Ok(DiscrepancyOutcome {
        outcome: out,
        files,
        dir,
        wall_time_s: wall,
        warnings: warnings?,
    })
}

/// `tirelab synth`: a measurement set from the model with effects hidden in it.
#[derive(Debug, Clone)]
pub struct SynthRequest {
    /// The front end the request comes from: how its fields are named in errors ([`Front`]).
    pub front: Front,
    /// Hidden effects, each `NAME:param=value,...` (docs/model.md#effects); `none` alone hides
    /// nothing (with `forms`: the forms alone): the repeated `--effect`.
    pub effects: Vec<String>,
    /// Alternative forms of effects (`damping-table:...`, `pitch-inertia:factor=K`...;
    /// docs/guide/discrepancy.md#alternative-forms): the repeated `--form`.
    pub forms: Vec<String>,
    /// A built-in tire set or a tire-set TOML file: `--tire`.
    pub tire: String,
    /// White noise on the raw trace (m/s² RMS): `--noise`.
    pub noise_ms2: f64,
    /// Seed of the noise and the speed jitter: `--seed`.
    pub seed: u64,
    /// Nominal speeds of the set (km/h): `--speeds`.
    pub speeds: Speeds,
    /// Runs at each nominal speed, each with its own jitter and noise: `--runs`.
    pub runs_per_speed: usize,
    /// Speed jitter (fraction): actual = nominal × (1 ± jitter): `--jitter`.
    pub speed_jitter: f64,
    /// Write traces beside the γRMS table: false with `--no-traces`.
    pub traces: bool,
    /// Output folder (docs/reference/outputs.md#tirelab-synth): `--out`.
    pub out: PathBuf,
    /// Show a progress bar on standard error when it is a terminal (the CLI always asks).
    pub progress: bool,
}

/// Generate the request's set into its folder.
pub fn synth(req: &SynthRequest) -> Result<(), Error> {
    let front = req.front;
    let mut effects = vec![];
    for e in &req.effects {
        let e = Effect::parse(e, &front.arg("effect")).map_err(|e| front.named(e))?;
        if !e.is_none() {
            effects.push(e);
        }
    }
    let forms = req
        .forms
        .iter()
        .map(|f| Form::parse(f, &front.arg("form")).map_err(|e| front.named(e)))
        .collect::<Result<Vec<_>, _>>()?;
    let spec = SynthSpec {
        tire: req.tire.clone(),
        effects: Effects(effects),
        noise_ms2: req.noise_ms2,
        seed: req.seed,
        speeds_kmh: req.speeds.resolve(front, "speeds")?,
        runs_per_speed: req.runs_per_speed,
        speed_jitter: req.speed_jitter,
        traces: req.traces,
        sample_rate_hz: 1000.0,
        forms,
        coloured_noise: None,
    };
    let _lock = fsutil::lock_dir(&req.out)?;
    crate::discrepancy::synth::synth_with_progress(&spec, &req.out, req.progress)
}

/// Which trace settings the benchmark runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Traces {
    /// With traces and γRMS only.
    Both,
    /// With traces only.
    With,
    /// γRMS only.
    Without,
}

/// `tirelab discrepancy-benchmark`.
#[derive(Debug, Clone)]
pub struct BenchmarkRequest {
    /// The front end the request comes from: how its fields are named in errors ([`Front`]).
    pub front: Front,
    /// Seeds: one synthetic set per cell and seed (docs/guide/discrepancy.md#the-benchmark-matrix):
    /// `--seeds`.
    pub seeds: Vec<u64>,
    /// Sensor noise levels (m/s² RMS): `--noise`.
    pub noise_ms2: Vec<f64>,
    /// Which trace settings each case runs with: `--traces`.
    pub traces: Traces,
    /// Catalogue effects of the exact/alternative/paired cells (empty: all): `--effects`.
    pub effects: Vec<String>,
    /// Cells (empty: all): `--kinds`.
    pub kinds: Vec<Kind>,
    /// Speed jitter levels (fractions): every cell runs at each: `--jitter`.
    pub speed_jitter: Vec<f64>,
    /// The workflow's run-speed mode (as `discrepancy --run-speeds`): `--run-speeds`.
    pub run_speeds: RunSpeeds,
    /// Output folder (benchmark.json, benchmark.md;
    /// docs/reference/outputs.md#tirelab-discrepancy-benchmark): `--out`.
    pub out: PathBuf,
    /// Only `threads` is used (`--threads`): each case runs the workflow with its own settings.
    pub numerics: Numerics,
    /// Show a progress bar on standard error when it is a terminal (the CLI always asks).
    pub progress: bool,
}

/// What the benchmark wrote.
#[derive(Debug)]
pub struct BenchmarkOutcome {
    /// Cases run (the entries of `benchmark.json`'s `results`).
    pub cases: usize,
    /// Wall time of the matrix (s), as `benchmark.json`'s `timing.wall_time_s`.
    pub wall_time_s: f64,
}

/// Run the benchmark matrix and write `benchmark.json` and `benchmark.md`.
pub fn benchmark(req: &BenchmarkRequest) -> Result<BenchmarkOutcome, Error> {
    let spec = bench::Spec {
        seeds: req.seeds.clone(),
        noise_ms2: req.noise_ms2.clone(),
        traces: match req.traces {
            Traces::With => vec![true],
            Traces::Without => vec![false],
            Traces::Both => vec![true, false],
        },
        effects: if req.effects.is_empty() {
            bench::Spec::default().effects
        } else {
            req.effects.clone()
        },
        kinds: if req.kinds.is_empty() {
            Kind::ALL.to_vec()
        } else {
            Kind::ALL
                .iter()
                .copied()
                .filter(|k| req.kinds.contains(k))
                .collect()
        },
        speed_jitter: req.speed_jitter.clone(),
        progress: req.progress,
    };
    // Every argument is checked before the first (slow) case runs.
    bench::cases(&spec)?;
    req.numerics.threads(req.front)?;
    let _lock = fsutil::lock_dir(&req.out)?;
    let t0 = Instant::now();
    let (b, threads) = req.numerics.with_pool(req.front, || {
        bench::benchmark(
            &spec,
            &Options {
                run_speeds: req.run_speeds,
                ..Default::default()
            },
        )
    })?;
    let b = b?;
    let wall = t0.elapsed().as_secs_f64();
    fsutil::ensure_dir(&req.out)?;
    let mut json = serde_json::to_value(&b).expect("serialisable");
    json["timing"] = serde_json::json!({ "wall_time_s": wall, "threads": threads });
    fsutil::write_atomic(
        &req.out.join("benchmark.json"),
        (serde_json::to_string_pretty(&json).expect("serialisable") + "\n").as_bytes(),
    )?;
    let md = format!(
        "# Discrepancy benchmark\n\n{}\nWall time {:.0} s on {} threads.\n",
        bench::markdown(&b),
        wall,
        threads
    );
    fsutil::write_atomic(&req.out.join("benchmark.md"), md.as_bytes())?;
    Ok(BenchmarkOutcome {
        cases: b.results.len(),
        wall_time_s: wall,
    })
}

/// `tirelab discrepancy-calibration`: the calibration check of the verdicts' confidence and
/// of the intervals on sets drawn from the prior (docs/guide/discrepancy.md#confidence).
#[derive(Debug, Clone)]
pub struct CalibrationRequest {
    /// The front end the request comes from: how its fields are named in errors ([`Front`]).
    pub front: Front,
    /// Seed of the prior's sequence of sets: `--seed`.
    pub seed: u64,
    /// Sets drawn (the first `sets` of the seed's sequence): `--sets`.
    pub sets: usize,
    /// Also fit the confidence map on these sets and write it (`confidence_map.json`): `--fit`.
    pub fit: bool,
    /// Output folder (calibration.json, calibration.md, reliability.svg, report.html, sets.jsonl;
    /// docs/reference/outputs.md#tirelab-discrepancy-calibration): `--out`.
    pub out: PathBuf,
    /// Continue from the sets already in the folder's `sets.jsonl`: `--resume`.
    pub resume: bool,
    /// Only `threads` is used (`--threads`).
    pub numerics: Numerics,
    /// Show a progress bar on standard error when it is a terminal (the CLI always asks).
    pub progress: bool,
}

/// What the calibration check found and wrote.
#[derive(Debug)]
pub struct CalibrationOutcome {
    /// The bins, rates and every set's result.
    pub check: reliability::Check,
    /// The map fitted on these sets (`fit`).
    pub fitted: Option<confidence::Map>,
    /// Sets run now (the others were read back from `sets.jsonl`).
    pub ran: usize,
    /// Wall time of this invocation (s), as `calibration.json`'s `timing.wall_time_s`.
    pub wall_time_s: f64,
}

/// The journal of finished sets: a first line naming the seed ([`journal_header`]), then one
/// result per line.
const SETS_FILE: &str = "sets.jsonl";

/// The journal's first line: the seed and the version whose sets it holds.
fn journal_header(seed: u64) -> serde_json::Value {
    serde_json::json!({ "seed": seed, "version": env!("CARGO_PKG_VERSION") })
}

/// The sets of `seed` already in the journal at `path`, each checked against the prior's
/// draw of its index (a journal of another seed or version is refused, not mixed in).
fn read_sets(path: &std::path::Path, seed: u64) -> Result<Vec<reliability::SetResult>, Error> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let bad = |line: usize, why: String| -> Error {
        crate::error::InputError::new(format!("line {line}"), "", why)
            .in_source(path.display().to_string())
            .into()
    };
    let mut lines = text.lines();
    let head: serde_json::Value = lines
        .next()
        .and_then(|l| serde_json::from_str(l).ok())
        .ok_or_else(|| bad(1, "expected the journal's header".into()))?;
    let want = journal_header(seed);
    if head != want {
        return Err(bad(
            1,
            format!("the journal is of {head}, not of {want}: give its own --seed, or a new --out"),
        ));
    }
    let mut out = vec![];
    for (i, l) in lines.enumerate() {
        // A line cut short by an interrupt is the last one: it is run again.
        let Ok(r) = serde_json::from_str::<reliability::SetResult>(l) else {
            break;
        };
        let d = crate::discrepancy::prior::draw(seed, i);
        if r.index != i || r.hidden != d.hidden {
            return Err(bad(
                i + 2,
                format!("set {} is not the prior's set {i} of seed {seed}", r.index),
            ));
        }
        out.push(r);
    }
    Ok(out)
}

/// Run the calibration check and write its files.
pub fn calibration(req: &CalibrationRequest) -> Result<CalibrationOutcome, Error> {
    use std::io::Write as _;
    if req.sets == 0 {
        return Err(req
            .front
            .bad("sets", 0, "at least one set (100 or more for the check)"));
    }
    req.numerics.threads(req.front)?;
    let _lock = fsutil::lock_dir(&req.out)?;
    let journal = req.out.join(SETS_FILE);
    let mut done = if req.resume && journal.exists() {
        read_sets(&journal, req.seed)?
    } else if journal.exists() {
        return Err(req.front.bad(
            "out",
            req.out.display(),
            format!(
                "holds a {SETS_FILE} already: add --resume to continue it, or give a new folder"
            ),
        ));
    } else {
        vec![]
    };
    done.truncate(req.sets);
    fsutil::ensure_dir(&req.out)?;
    // Rewritten whole (header and the sets kept), then appended to set by set.
    let mut text = journal_header(req.seed).to_string() + "\n";
    for r in &done {
        text += &(serde_json::to_string(r).expect("serialisable") + "\n");
    }
    fsutil::write_atomic(&journal, text.as_bytes())?;
    let mut file = std::fs::OpenOptions::new()
        .append(true)
        .open(&journal)
        .map_err(|e| Error::io(&journal, e))?;
    let t0 = Instant::now();
    let bar = crate::progress::bar_with_message(
        req.sets as u64,
        "discrepancy-calibration",
        "sets",
        req.progress,
    );
    bar.set_position(done.len() as u64);
    let first = done.len();
    let (finished, _) = req.numerics.with_pool(req.front, || -> Result<(), Error> {
        for i in first..req.sets {
            crate::cancel::check("the calibration check", Some("run it again with --resume"))?;
            let r = reliability::run_set(req.seed, i)?;
            bar.set_message(format!(
                "set {i}: {} ({})",
                bench::joined(&r.named, "no effect"),
                if r.right { "right" } else { "wrong" }
            ));
            writeln!(file, "{}", serde_json::to_string(&r).expect("serialisable"))
                .and_then(|()| file.sync_data())
                .map_err(|e| Error::io(&journal, e))?;
            done.push(r);
            bar.inc(1);
        }
        Ok(())
    })?;
    finished?;
    bar.finish_and_clear();
    let wall = t0.elapsed().as_secs_f64();
    let check = reliability::check(req.seed, confidence::MAP, done, 0.95);
    let fitted = req.fit.then(|| reliability::refit(&check.results));
    let sigma_scale = req
        .fit
        .then(|| reliability::refit_sigma_scale(&check.results))
        .flatten();
    let mut json = serde_json::to_value(&check).expect("serialisable");
    json["inputs"] = serde_json::json!({ "seed": req.seed, "sets": req.sets });
    json["version"] = env!("CARGO_PKG_VERSION").into();
    json["timing"] = serde_json::json!({ "wall_time_s": wall });
    fsutil::write_atomic(
        &req.out.join("calibration.json"),
        (serde_json::to_string_pretty(&json).expect("serialisable") + "\n").as_bytes(),
    )?;
    reliability::diagram(&check, &req.out.join("reliability.svg"))?;
    let mut md = format!(
        "# Calibration of the discrepancy verdicts' confidence\n\n![reliability diagram](reliability.svg)\n\n{}",
        reliability::markdown(&check)
    );
    if let Some(m) = &fitted {
        let again = reliability::check(req.seed, *m, reliability::restate(&check.results, m), 0.95);
        let _ = std::fmt::Write::write_fmt(
            &mut md,
            format_args!(
                "\n## The map fitted on these sets\n\nCoefficients (intercept, stability log-odds, doubtful, unexplained, no effect, no effect × best ΔBIC/10, named × margin/10): {:?}. On its own training sets: Brier {:.4} against {:.4} at the base rate. The σ scale that makes their 90 % intervals cover 90 %: {}.\n",
                m.coefficients,
                again.brier,
                again.brier_base_rate,
                sigma_scale.map_or("none (no parameter scored)".to_string(), |k| format!("{k:.4}"))
            ),
        );
        fsutil::write_atomic(
            &req.out.join("confidence_map.json"),
            (serde_json::to_string_pretty(&serde_json::json!({
                "map": m,
                "sigma_scale": sigma_scale,
                "seed": req.seed,
                "sets": req.sets,
                "version": env!("CARGO_PKG_VERSION"),
            }))
            .expect("serialisable")
                + "\n")
                .as_bytes(),
        )?;
    }
    fsutil::write_atomic(&req.out.join("calibration.md"), md.as_bytes())?;
    crate::report::write_page(&req.out)?;
    Ok(CalibrationOutcome {
        ran: req.sets - first,
        check,
        fitted,
        wall_time_s: wall,
    })
}
