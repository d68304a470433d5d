//! The discrepancy benchmark matrix: for each catalogue effect, sets generated
//! with its exact form, an alternative form of the same physics ([`super::forms`]), paired with
//! a second effect, plus sets with no effect and with a discrepancy no catalogue effect makes;
//! at several noise levels, with and without traces, over several seeds. Each set goes through
//! [`super::run`] and is scored: top-1 accuracy, all effects of a mix found, abstention where
//! it should abstain, and whether the reported parameter intervals cover the truth.
//!
//! The scoring reads the workflow's output through its serialised form (the fields of
//! `results.json`: `named_effect`, `second_effect`, an `effects` list of names or of
//! `{name, values}`, and the named candidates' `parameters` in `ranking`, as
//! `[name, value, σ]` or `{name, value, sigma | lo, hi}`), so a reworked workflow that keeps
//! those field names is re-measured by the same command.

use serde::Serialize;
use serde_json::Value;

use super::forms::Form;
use super::measured::MeasuredSet;
use super::synth::{synth, SynthSpec};
use super::{run, Options};
use crate::effects::{Effect, Effects, CATALOGUE};
use crate::error::{Error, InputError};

/// What a cell of the matrix hides.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kind {
    /// The catalogue effect with the catalogue's formula.
    Exact,
    /// The same physics in another shape ([`alternative`]).
    Alternative,
    /// The exact effect and the next catalogue effect's exact form (cyclic order).
    Paired,
    /// No hidden effect: the right answer is no name.
    Absent,
    /// A pitch-inertia error (no catalogue effect): the right answer is "unexplained".
    Unexplained,
}

impl Kind {
    pub const ALL: [Kind; 5] = [
        Kind::Exact,
        Kind::Alternative,
        Kind::Paired,
        Kind::Absent,
        Kind::Unexplained,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Kind::Exact => "exact",
            Kind::Alternative => "alternative",
            Kind::Paired => "paired",
            Kind::Absent => "absent",
            Kind::Unexplained => "unexplained",
        }
    }
}

/// The exact form of each catalogue effect in the matrix: the first magnitude of
/// tests/discrepancy_catalogue.rs (mast: its mix's 500 kg at 4 Hz).
pub fn exact(effect: &str) -> Effect {
    let text = match effect {
        "speed-dependent-damping" => {
            "speed-dependent-damping:front_c10=1300,front_slope=-80,rear_c10=1250,rear_slope=-40"
        }
        "mast-mode" => "mast-mode:mass_kg=500,freq_hz=4,damping_ratio=0.1,position_m=1.3",
        "sensor-mount-resonance" => "sensor-mount-resonance:freq_hz=15,damping_ratio=0.1",
        "stiffness-error" => "stiffness-error:front_factor=1.08,rear_factor=1.08",
        "sensor-position" => "sensor-position:dx_m=0.3,dy_m=-0.3",
        _ => "obstacle-height:height_m=0.013",
    };
    Effect::parse(text, "benchmark").expect("a valid catalogue effect")
}

/// The alternative form of each catalogue effect: a form of [`super::forms`], or (mast mode,
/// sensor position) the catalogue effect outside its calibration box.
pub fn alternative(effect: &str) -> (Vec<Effect>, Vec<Form>) {
    let form = |t: &str| Form::parse(t, "benchmark").expect("a valid form");
    let eff = |t: &str| Effect::parse(t, "benchmark").expect("a valid effect");
    match effect {
        "speed-dependent-damping" => (vec![], vec![form("damping-table")]),
        // 2.2 m forward of the CoG: a long load on the forks, beyond the box's 0.9–1.8 m.
        "mast-mode" => (
            vec![eff(
                "mast-mode:mass_kg=400,freq_hz=5,damping_ratio=0.1,position_m=2.2",
            )],
            vec![],
        ),
        "sensor-mount-resonance" => (
            vec![],
            vec![form("hysteretic-mount:freq_hz=15,loss_factor=0.2")],
        ),
        "stiffness-error" => (
            vec![],
            vec![form(
                "progressive-stiffness:front_per_cm=0.05,rear_per_cm=0.02",
            )],
        ),
        // 0.8 m forward: beyond the box's ±0.6 m.
        "sensor-position" => (vec![eff("sensor-position:dx_m=0.8,dy_m=-0.4")], vec![]),
        _ => (vec![], vec![form("obstacle-heights:heights_m=0.012/0.015")]),
    }
}

/// What to run.
#[derive(Debug, Clone)]
pub struct Spec {
    pub seeds: Vec<u64>,
    /// Sensor noise levels (m/s² RMS).
    pub noise_ms2: Vec<f64>,
    /// With traces (true) and/or γRMS only (false).
    pub traces: Vec<bool>,
    /// Catalogue effects of the exact / alternative / paired cells.
    pub effects: Vec<String>,
    pub kinds: Vec<Kind>,
    /// Speed jitter levels (fractions; the real speeds differ from nominal): every cell runs at
    /// each, on the same generator seed (the same noise and the same relative jitter draws,
    /// scaled), so that the levels compare like with like.
    pub speed_jitter: Vec<f64>,
    /// Show one line per case on standard error.
    pub progress: bool,
}

impl Default for Spec {
    fn default() -> Self {
        Spec {
            seeds: vec![11, 12],
            noise_ms2: vec![0.05, 0.15],
            traces: vec![true, false],
            effects: CATALOGUE.iter().map(|s| s.to_string()).collect(),
            kinds: Kind::ALL.to_vec(),
            speed_jitter: vec![0.02],
            progress: false,
        }
    }
}

/// One cell × seed × noise × traces.
#[derive(Debug, Clone, Serialize)]
pub struct Case {
    pub kind: Kind,
    /// The catalogue effect of the cell ("none" for absent, "pitch-inertia" for unexplained).
    pub effect: String,
    pub seed: u64,
    /// The set's generator seed (from the seed and the cell).
    pub synth_seed: u64,
    pub noise_ms2: f64,
    pub speed_jitter: f64,
    pub traces: bool,
    /// The hidden effects and forms, as `synth --effect` / `--form` write them.
    pub hidden: Vec<String>,
    /// The catalogue names a right answer names (empty: abstain; ["unexplained"]).
    pub truth: Vec<String>,
    #[serde(skip)]
    effects: Vec<Effect>,
    #[serde(skip)]
    forms: Vec<Form>,
}

/// One parameter's interval against the truth.
#[derive(Debug, Clone, Serialize)]
pub struct Coverage {
    pub effect: String,
    pub param: String,
    pub truth: f64,
    pub value: f64,
    /// The reported 95 % interval (value ± 1.96 σ, or the reported bounds); NaN (`null`) where
    /// the outcome gives none, which never covers ([`covers`]).
    pub lo: f64,
    pub hi: f64,
    pub covered: bool,
}

/// One case's outcome and scores.
#[derive(Debug, Clone, Serialize)]
pub struct CaseResult {
    #[serde(flatten)]
    pub case: Case,
    pub named: Vec<String>,
    pub verdict: String,
    /// The first name is one of the truth's (cases that hide a catalogue effect).
    pub top1: Option<bool>,
    /// Every hidden catalogue effect is named (cases that hide one or more).
    pub all_found: Option<bool>,
    /// The named set equals the truth exactly (a mix completely, or a correct abstention or
    /// "unexplained", with no spurious name).
    pub correct: bool,
    /// The workflow called its own verdict doubtful (a named parameter on a limit:
    /// [`super::Status::Doubtful`]).
    pub doubtful: bool,
    pub coverage: Vec<Coverage>,
    pub gap_before: f64,
    pub gap_after: f64,
    /// The form that won the named effect's residual test (`results.json` `residual.form`;
    /// `None` when nothing was named).
    pub residual_form: Option<String>,
    /// Its held-out gap with the smooth residual on top, when tried.
    pub gap_after_flexible: Option<f64>,
}

/// Aggregates over a group of cases.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    pub kind: Kind,
    pub traces: bool,
    pub noise_ms2: f64,
    pub speed_jitter: f64,
    pub cases: usize,
    pub correct: usize,
    /// Over the cases where it applies.
    pub top1: (usize, usize),
    pub all_found: (usize, usize),
    pub covered: (usize, usize),
    /// Doubtful verdicts: (right, count).
    pub doubtful: (usize, usize),
}

/// The whole matrix.
#[derive(Debug, Clone, Serialize)]
pub struct Benchmark {
    pub seeds: Vec<u64>,
    /// The workflow's [`Options::run_speeds`].
    pub run_speeds: super::RunSpeeds,
    /// The jitter levels of the matrix.
    pub speed_jitter: Vec<f64>,
    pub results: Vec<CaseResult>,
    pub summary: Vec<Row>,
}

fn bad(flag: &str, value: impl std::fmt::Display, reason: &str) -> Error {
    InputError::new(flag, value, reason)
        .in_source("command line")
        .into()
}

/// A cell: kind, effect, hidden effects and forms, the names a right answer gives.
type Cell = (Kind, String, Vec<Effect>, Vec<Form>, Vec<String>);

/// Every case of the spec, in a fixed order.
pub fn cases(spec: &Spec) -> Result<Vec<Case>, Error> {
    for &j in &spec.speed_jitter {
        crate::limits::SPEED_JITTER
            .check("--jitter", j)
            .map_err(|e| Error::from(e.in_source("command line")))?;
    }
    if spec.speed_jitter.is_empty() {
        return Err(bad("--jitter", "", "at least one jitter level"));
    }
    if spec.seeds.is_empty() {
        return Err(bad("--seeds", "", "at least one seed"));
    }
    if spec.noise_ms2.is_empty() || spec.traces.is_empty() || spec.kinds.is_empty() {
        return Err(bad(
            "--noise/--traces/--kinds",
            "",
            "each needs at least one value",
        ));
    }
    for e in &spec.effects {
        if !CATALOGUE.contains(&e.as_str()) {
            return Err(bad(
                "--effects",
                e,
                &format!("unknown effect: expected {}", CATALOGUE.join(", ")),
            ));
        }
    }
    let mut cells: Vec<Cell> = vec![];
    for &k in &spec.kinds {
        match k {
            Kind::Absent => cells.push((k, "none".into(), vec![], vec![], vec![])),
            Kind::Unexplained => cells.push((
                k,
                "pitch-inertia".into(),
                vec![],
                vec![Form::PitchInertia { factor: 1.3 }],
                vec!["unexplained".into()],
            )),
            _ => {
                for e in &spec.effects {
                    let (effects, forms, truth) = match k {
                        Kind::Exact => (vec![exact(e)], vec![], vec![e.clone()]),
                        Kind::Alternative => {
                            let (ef, fo) = alternative(e);
                            (ef, fo, vec![e.clone()])
                        }
                        _ => {
                            let i = CATALOGUE.iter().position(|c| c == e).expect("checked");
                            let other = CATALOGUE[(i + 1) % CATALOGUE.len()];
                            (
                                vec![exact(e), exact(other)],
                                vec![],
                                vec![e.clone(), other.to_string()],
                            )
                        }
                    };
                    cells.push((k, e.clone(), effects, forms, truth));
                }
            }
        }
    }
    let mut out = vec![];
    for &seed in &spec.seeds {
        for &traces in &spec.traces {
            for &noise in &spec.noise_ms2 {
                crate::limits::NOISE_MS2
                    .check("--noise", noise)
                    .map_err(|e| Error::from(e.in_source("command line")))?;
                for (ci, (kind, effect, effects, forms, truth)) in cells.iter().enumerate() {
                    let hidden = described(effects, forms);
                    for &speed_jitter in &spec.speed_jitter {
                        out.push(Case {
                            kind: *kind,
                            effect: effect.clone(),
                            seed,
                            // One set per cell and seed, shared by the noise levels and trace
                            // settings only through the seed: every set is its own draw.
                            synth_seed: seed
                                .wrapping_mul(1_000_003)
                                .wrapping_add(ci as u64 * 101 + (noise * 1000.0) as u64)
                                .wrapping_add(traces as u64 * 7),
                            noise_ms2: noise,
                            speed_jitter,
                            traces,
                            hidden: hidden.clone(),
                            truth: truth.clone(),
                            effects: effects.clone(),
                            forms: forms.clone(),
                        });
                    }
                }
            }
        }
    }
    Ok(out)
}

/// The names an outcome gives, in order: `named_effect`, then `second_effect`, then any names
/// of an `effects` list not yet listed.
fn names(v: &Value) -> Vec<String> {
    let mut out: Vec<String> = vec![];
    let mut add = |s: &str| {
        if s != "none" && !out.iter().any(|o| o == s) {
            out.push(s.to_string());
        }
    };
    if let Some(s) = v["named_effect"].as_str() {
        add(s);
    }
    if let Some(s) = v["second_effect"].as_str() {
        add(s);
    }
    if let Some(list) = v["effects"].as_array() {
        for e in list {
            if let Some(s) = e.as_str().or_else(|| e["name"].as_str()) {
                add(s);
            }
        }
    }
    out
}

/// (name, value, lo, hi) of each reported parameter of the candidate `effect`.
fn intervals(v: &Value, effect: &str) -> Vec<(String, f64, f64, f64)> {
    let Some(c) = v["ranking"]
        .as_array()
        .and_then(|r| r.iter().find(|c| c["name"] == effect))
    else {
        return vec![];
    };
    let mut out = vec![];
    for p in c["parameters"].as_array().into_iter().flatten() {
        let (name, value, lo, hi) = if let Some(a) = p.as_array() {
            let (n, x, s) = (
                a.first().and_then(Value::as_str),
                a.get(1).and_then(Value::as_f64),
                a.get(2).and_then(Value::as_f64),
            );
            match (n, x) {
                // A missing σ (serialised NaN or infinity: `null`) gives no bounds.
                (Some(n), Some(x)) => {
                    let s = s.unwrap_or(f64::NAN);
                    (n.to_string(), x, x - 1.96 * s, x + 1.96 * s)
                }
                _ => continue,
            }
        } else {
            let Some(n) = p["name"].as_str() else {
                continue;
            };
            // A missing value or bound (a point estimate: NaN σ and bounds serialise as `null`)
            // stays NaN: it is reported, and it covers nothing.
            let x = p["value"].as_f64().unwrap_or(f64::NAN);
            match (p["lo"].as_f64(), p["hi"].as_f64(), p["sigma"].as_f64()) {
                (Some(lo), Some(hi), _) => (n.to_string(), x, lo, hi),
                (_, _, Some(s)) => (n.to_string(), x, x - 1.96 * s, x + 1.96 * s),
                _ => (n.to_string(), x, f64::NAN, f64::NAN),
            }
        };
        out.push((name, value, lo, hi));
    }
    out
}

/// Whether the interval [lo, hi] holds `truth`. A missing (NaN) or infinite bound never covers:
/// an interval that bounds nothing says nothing, and counting it as covering would let a fit
/// that failed to give an interval raise the coverage rate.
pub fn covers(lo: f64, hi: f64, truth: f64) -> bool {
    lo.is_finite() && hi.is_finite() && lo <= truth && truth <= hi
}

/// Score one outcome (its serialised form) against a case.
pub fn score(case: &Case, outcome: &Value) -> CaseResult {
    let named = names(outcome);
    let catalogue_truth = matches!(case.kind, Kind::Exact | Kind::Alternative | Kind::Paired);
    let top1 = catalogue_truth.then(|| named.first().is_some_and(|n| case.truth.contains(n)));
    let all_found = catalogue_truth.then(|| case.truth.iter().all(|t| named.contains(t)));
    let correct = named.len() == case.truth.len() && case.truth.iter().all(|t| named.contains(t));
    // Coverage where the truth is a catalogue effect's own parameters and it was named.
    let mut coverage = vec![];
    for e in &case.effects {
        if !named.contains(&e.name) {
            continue;
        }
        let ps = crate::effects::params(&e.name).unwrap_or(&[]);
        let reported = intervals(outcome, &e.name);
        for (p, truth) in ps.iter().zip(&e.values) {
            // A parameter the reported list leaves out is not scored: the fitted form need not
            // have it (the damping's straight form has no curvatures; their truth, 0, is the
            // form's). A named effect that reports no parameter at all is scored, as misses:
            // leaving it out would raise the rate.
            let found = reported.iter().find(|r| r.0 == p.name);
            if found.is_none() && !reported.is_empty() {
                continue;
            }
            let (value, lo, hi) = found.map_or((f64::NAN, f64::NAN, f64::NAN), |r| (r.1, r.2, r.3));
            coverage.push(Coverage {
                effect: e.name.clone(),
                param: p.name.to_string(),
                truth: *truth,
                value,
                lo,
                hi,
                covered: covers(lo, hi, *truth),
            });
        }
    }
    CaseResult {
        case: case.clone(),
        named,
        verdict: outcome["verdict"].as_str().unwrap_or_default().to_string(),
        top1,
        all_found,
        correct,
        doubtful: outcome["status"] == "doubtful",
        coverage,
        gap_before: outcome["gap_before"].as_f64().unwrap_or(f64::NAN),
        gap_after: outcome["gap_after"].as_f64().unwrap_or(f64::NAN),
        residual_form: outcome["residual"]["form"].as_str().map(str::to_string),
        gap_after_flexible: outcome["residual"]["gap_held_out_flexible"].as_f64(),
    }
}

/// Generate one case's set (in a temporary folder), run the workflow and score it.
pub fn run_case(case: &Case, o: &Options) -> Result<CaseResult, Error> {
    Ok(score(case, &run_outcome(case, o)?))
}

/// Generate one case's set (in a temporary folder) and run the workflow: the serialised outcome
/// [`score`] reads.
pub fn run_outcome(case: &Case, o: &Options) -> Result<Value, Error> {
    let d = tempfile::tempdir().map_err(|e| Error::io(std::env::temp_dir(), e))?;
    let spec = SynthSpec {
        tire: "pneumatic".into(),
        effects: Effects(case.effects.clone()),
        noise_ms2: case.noise_ms2,
        seed: case.synth_seed,
        speeds_kmh: (2..=15).map(f64::from).collect(),
        runs_per_speed: 2,
        speed_jitter: case.speed_jitter,
        traces: case.traces,
        sample_rate_hz: 1000.0,
        forms: case.forms.clone(),
        coloured_noise: None,
    };
    synth(&spec, d.path())?;
    let set = MeasuredSet::load(d.path())?;
    let out = run(
        &set,
        &Options {
            use_traces: case.traces,
            seed: case.seed,
            progress: false,
            ..o.clone()
        },
    )?;
    Ok(serde_json::to_value(&out).expect("an outcome serialises"))
}

fn frac((a, b): (usize, usize)) -> String {
    if b == 0 {
        "–".into()
    } else {
        format!("{a}/{b} ({:.0} %)", 100.0 * a as f64 / b as f64)
    }
}

fn summarise(results: &[CaseResult]) -> Vec<Row> {
    let mut rows: Vec<Row> = vec![];
    for r in results {
        let c = &r.case;
        let i = match rows.iter().position(|x| {
            x.kind == c.kind
                && x.traces == c.traces
                && x.noise_ms2 == c.noise_ms2
                && x.speed_jitter == c.speed_jitter
        }) {
            Some(i) => i,
            None => {
                rows.push(Row {
                    kind: c.kind,
                    traces: c.traces,
                    noise_ms2: c.noise_ms2,
                    speed_jitter: c.speed_jitter,
                    cases: 0,
                    correct: 0,
                    top1: (0, 0),
                    all_found: (0, 0),
                    covered: (0, 0),
                    doubtful: (0, 0),
                });
                rows.len() - 1
            }
        };
        let row = &mut rows[i];
        row.cases += 1;
        row.correct += r.correct as usize;
        if let Some(t) = r.top1 {
            row.top1.0 += t as usize;
            row.top1.1 += 1;
        }
        if let Some(t) = r.all_found {
            row.all_found.0 += t as usize;
            row.all_found.1 += 1;
        }
        if r.doubtful {
            row.doubtful.0 += r.correct as usize;
            row.doubtful.1 += 1;
        }
        row.covered.0 += r.coverage.iter().filter(|c| c.covered).count();
        row.covered.1 += r.coverage.len();
    }
    rows
}

/// The headline rates over a set of results: verdicts right over cases, and intervals that
/// cover the truth over intervals scored (a named effect's parameter with no interval is
/// scored and does not cover).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct Rates {
    pub correct: usize,
    pub cases: usize,
    pub covered: usize,
    pub intervals: usize,
}

impl Rates {
    /// The rates of `results` (the matrix's, or a part of it such as the cases with traces).
    pub fn of<'a>(results: impl IntoIterator<Item = &'a CaseResult>) -> Rates {
        results.into_iter().fold(Rates::default(), |a, r| Rates {
            correct: a.correct + usize::from(r.correct),
            cases: a.cases + 1,
            covered: a.covered + r.coverage.iter().filter(|c| c.covered).count(),
            intervals: a.intervals + r.coverage.len(),
        })
    }
}

/// Run the matrix (the cases in order, each workflow run parallel inside).
pub fn benchmark(spec: &Spec, o: &Options) -> Result<Benchmark, Error> {
    let results = run_cases(&cases(spec)?, o, spec.progress)?;
    let summary = summarise(&results);
    Ok(Benchmark {
        seeds: spec.seeds.clone(),
        run_speeds: o.run_speeds,
        speed_jitter: spec.speed_jitter.clone(),
        results,
        summary,
    })
}

/// Run the given cases in order (a subset of [`cases`]), with one line per case on standard
/// error when `progress`.
pub fn run_cases(all: &[Case], o: &Options, progress: bool) -> Result<Vec<CaseResult>, Error> {
    let mut results = vec![];
    for (i, c) in all.iter().enumerate() {
        let r = run_case(c, o)?;
        if progress {
            crate::console::note(&format!(
                "[{}/{}] {} {} seed {} noise {} {}: named {:?} ({})",
                i + 1,
                all.len(),
                c.kind.name(),
                c.effect,
                c.seed,
                c.noise_ms2,
                if c.traces { "traces" } else { "γRMS only" },
                r.named,
                if r.correct { "correct" } else { "wrong" }
            ));
        }
        results.push(r);
    }
    Ok(results)
}

/// What a set hides, as `synth --effect` / `--form` write it: the effects, then the forms.
pub(crate) fn described(effects: &[Effect], forms: &[Form]) -> Vec<String> {
    effects
        .iter()
        .map(|e| e.describe())
        .chain(forms.iter().map(|f| f.describe()))
        .collect()
}

/// `items` joined by " + ", or `empty` when there is none (a table cell).
pub(crate) fn joined(items: &[String], empty: &str) -> String {
    if items.is_empty() {
        empty.to_string()
    } else {
        items.join(" + ")
    }
}

/// How a case's verdict went: right, wrong (a name where another, or none, was right), or
/// abstained (no name where an effect is hidden).
fn outcome_class(r: &CaseResult) -> usize {
    if r.correct {
        0
    } else if r.named.is_empty() {
        2
    } else {
        1
    }
}

/// Per cell effect and jitter level: right / wrong / abstained, the jitter levels as columns.
pub fn jitter_table(b: &Benchmark) -> String {
    use std::fmt::Write as _;
    let mut s = String::from("| cell | effect |");
    for j in &b.speed_jitter {
        let _ = write!(s, " jitter {} % |", j * 100.0);
    }
    s.push_str("\n|---|---|");
    s.push_str(&"---|".repeat(b.speed_jitter.len()));
    s.push('\n');
    let mut rows: Vec<(Kind, &str)> = vec![];
    for r in &b.results {
        let key = (r.case.kind, r.case.effect.as_str());
        if !rows.contains(&key) {
            rows.push(key);
        }
    }
    for (kind, effect) in rows {
        let _ = write!(s, "| {} | {effect} |", kind.name());
        for &j in &b.speed_jitter {
            let mut n = [0usize; 3];
            for r in b.results.iter().filter(|r| {
                r.case.kind == kind && r.case.effect == effect && r.case.speed_jitter == j
            }) {
                n[outcome_class(r)] += 1;
            }
            let _ = write!(s, " {} / {} / {} |", n[0], n[1], n[2]);
        }
        s.push('\n');
    }
    s
}

/// The matrix as a Markdown table (one row per kind × traces × noise) and the totals.
pub fn markdown(b: &Benchmark) -> String {
    use std::fmt::Write as _;
    let mut s = format!(
        "Seeds {:?}, speed jitter {} %, speeds 2–15 km/h, two runs per speed, {} speeds.\n\n| cell | traces | noise (m/s²) | jitter (%) | cases | correct verdict | top-1 | all effects found | intervals cover the truth (95 %) | doubtful verdicts right |\n|---|---|---|---|---|---|---|---|---|---|\n",
        b.seeds,
        b.speed_jitter
            .iter()
            .map(|j| format!("{}", j * 100.0))
            .collect::<Vec<_>>()
            .join(", "),
        b.run_speeds.name()
    );
    for r in &b.summary {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.kind.name(),
            if r.traces { "yes" } else { "no" },
            r.noise_ms2,
            r.speed_jitter * 100.0,
            r.cases,
            frac((r.correct, r.cases)),
            frac(r.top1),
            frac(r.all_found),
            frac(r.covered),
            frac(r.doubtful)
        );
    }
    for traces in [true, false] {
        // The headline rates, counted as the tests count them.
        let r = Rates::of(b.results.iter().filter(|r| r.case.traces == traces));
        if r.cases == 0 {
            continue;
        }
        let _ = writeln!(
            s,
            "| **all** | {} | | | {} | {} | | | {} | |",
            if traces { "yes" } else { "no" },
            r.cases,
            frac((r.correct, r.cases)),
            frac((r.covered, r.intervals))
        );
    }
    let _ = write!(
        s,
        "\nPer cell and jitter level: verdicts right / wrong / abstained (no name where an effect is hidden).\n\n{}",
        jitter_table(b)
    );
    s.push_str("\n| cell | effect | seed | noise | traces | jitter (%) | hidden | named | correct | status | held-out gap: base → named (→ flexible) | form |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in &b.results {
        let c = &r.case;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | `{}` | {} | {} | {} | {:.2} → {:.2}{} % | {} |",
            c.kind.name(),
            c.effect,
            c.seed,
            c.noise_ms2,
            if c.traces { "yes" } else { "no" },
            c.speed_jitter * 100.0,
            joined(&c.hidden, "none"),
            joined(&r.named, "—"),
            if r.correct { "yes" } else { "no" },
            if r.doubtful { "doubtful" } else { "firm" },
            100.0 * r.gap_before,
            100.0 * r.gap_after,
            r.gap_after_flexible
                .map_or(String::new(), |g| format!(" → {:.2}", 100.0 * g)),
            r.residual_form.as_deref().unwrap_or("–")
        );
    }
    s
}
