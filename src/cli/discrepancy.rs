//! `discrepancy`, `synth` and `discrepancy-benchmark`: requests and printing.

use tirelab::app::discrepancy::{
    self as app_d, BenchmarkRequest, CalibrationRequest, DiscrepancyRequest, SynthRequest,
};
use tirelab::app::simulate::Speeds;
use tirelab::console;
use tirelab::discrepancy::benchmark::Kind;
use tirelab::error::Error;

use super::args::{
    threads_only, BenchmarkArgs, CalibrationArgs, DiscrepancyArgs, SynthArgs, FRONT,
};

pub fn discrepancy(a: DiscrepancyArgs) -> Result<(), Error> {
    let req = DiscrepancyRequest {
        front: FRONT,
        dir: a.dir.clone(),
        out: a.out.clone(),
        use_traces: !a.no_traces,
        run_speeds: app_d::run_speeds(FRONT, &a.run_speeds)?,
        seed: a.seed,
        numerics: threads_only(a.threads),
        progress: !a.quiet,
    };
    let out = app_d::discrepancy(&req)?;
    super::warn(&out.warnings);
    let doubt = out
        .outcome
        .status_reason
        .as_ref()
        .map_or(String::new(), |why| format!("  doubtful: {why}\n"));
    let confidence = out.outcome.confidence.map_or(String::new(), |p| {
        format!(
            "  confidence that the verdict is right: {:.0} % (calibrated on the prior's sets)\n",
            100.0 * p
        )
    });
    console::out(&format!(
        "{}\n{confidence}{doubt}  {} files in {} ({:.1} s)\n",
        out.outcome.verdict,
        out.files.len(),
        out.dir.display(),
        out.wall_time_s
    ))
}

pub fn synth(a: SynthArgs) -> Result<(), Error> {
    let req = SynthRequest {
        front: FRONT,
        effects: a.effect.clone(),
        forms: a.form.clone(),
        tire: a.tire.clone(),
        noise_ms2: a.noise,
        seed: a.seed,
        speeds: Speeds::Text(a.speeds.clone()),
        runs_per_speed: a.runs,
        speed_jitter: a.jitter,
        traces: !a.no_traces,
        out: a.out.clone(),
        progress: !a.quiet,
    };
    app_d::synth(&req)?;
    console::out(&format!("measurement set written to {}\n", a.out.display()))
}

pub fn benchmark(a: BenchmarkArgs) -> Result<(), Error> {
    let req = BenchmarkRequest {
        front: FRONT,
        seeds: a.seeds.clone(),
        noise_ms2: a.noise.clone(),
        traces: a.traces,
        effects: a.effects.clone(),
        kinds: Kind::ALL
            .iter()
            .copied()
            .filter(|k| a.kinds.iter().any(|n| n == k.name()))
            .collect(),
        speed_jitter: a.jitter.clone(),
        run_speeds: app_d::run_speeds(FRONT, &a.run_speeds)?,
        out: a.out.clone(),
        numerics: threads_only(a.threads),
        progress: !a.quiet,
    };
    let out = app_d::benchmark(&req)?;
    console::out(&format!(
        "{} cases; benchmark.json and benchmark.md in {} ({:.0} s)\n",
        out.cases,
        a.out.display(),
        out.wall_time_s
    ))
}

pub fn calibration(a: CalibrationArgs) -> Result<(), Error> {
    let req = CalibrationRequest {
        front: FRONT,
        seed: a.seed,
        sets: a.sets,
        fit: a.fit,
        out: a.out.clone(),
        resume: a.resume,
        numerics: threads_only(a.threads),
        progress: !a.quiet,
    };
    let out = app_d::calibration(&req)?;
    let c = &out.check;
    let mut s = format!(
        "{} sets of seed {} ({} run now, {:.0} s): {} verdicts right, mean stated confidence {:.3}; Brier {:.4} against {:.4} at the base rate; calibrated: {}\n  90 % intervals cover the truth {}/{} ({:.1} %)\n",
        c.sets,
        c.seed,
        out.ran,
        out.wall_time_s,
        c.right,
        c.mean_confidence,
        c.brier,
        c.brier_base_rate,
        if c.calibrated { "yes" } else { "no" },
        c.intervals_covered,
        c.intervals,
        100.0 * c.coverage_90
    );
    if let Some(m) = out.fitted {
        s += &format!("  fitted map: {:?}\n", m.coefficients);
    }
    s += &format!(
        "  calibration.json, calibration.md, reliability.svg and report.html in {}\n",
        a.out.display()
    );
    console::out(&s)
}
