//! The model-discrepancy workflow: compare a measurement set with the base model, explain the
//! gap by calibrating each catalogued physical effect ([`crate::effects`]) with the optimisation
//! driver, select a model by forward selection and a backward check ([`select`]) scored by BIC
//! on fitted speeds and by χ² on held-out speeds, let a generic smooth discrepancy compete
//! ([`generic`]: "unexplained" when it wins), give the named model's intervals
//! ([`uncertainty`]), BIC weights and inclusion probabilities ([`evidence`]) and
//! identifiability ([`identifiability`]), and write the augmented model.

pub mod align;
pub mod benchmark;
pub mod confidence;
pub mod forms;
pub mod measured;
pub mod prior;
pub mod reliability;
pub mod synth;

mod calibrate;
pub mod compare;
mod data;
pub mod evidence;
pub mod generic;
pub mod identifiability;
mod local;
mod passes;
pub mod select;
pub mod spectra;
pub mod uncertainty;

pub use data::Jitter;
pub use passes::{Cost, RunSpeeds};

use std::fmt::Write as _;

use serde::Serialize;

use crate::effects::{Effects, CATALOGUE};
use crate::error::Error;
use crate::truck::Truck;
use calibrate::Calibration;
use compare::{overlays, phase_residuals};
pub use compare::{Compare, Overlay, PhaseResidual};
use data::{nominal, predict, Data};
use evidence::{Inclusion, ModelScore, Stability};
use generic::{Generic, Location, Residual};
use identifiability::Identifiability;
use measured::MeasuredSet;
use select::{pays, within_noise, Ctx, Fitted, Step};
pub use spectra::{fingerprint, fingerprint_quiet, BANDS};
use uncertainty::ParamValue;

/// Knobs of the workflow.
#[derive(Debug, Clone)]
pub struct Options {
    /// Hold out every `held_out_every`-th distinct speed (from the second).
    pub held_out_every: usize,
    /// Calibration evaluations per parameter of the first global start (at least 40); a single
    /// effect's further starts (`select::SINGLE_STARTS`) have half of it each, a joint refit
    /// one start plus its warm start.
    pub evaluations_per_param: usize,
    pub seed: u64,
    /// Use the traces' spectra when the set has traces.
    pub use_traces: bool,
    /// Show a progress bar (calibrations) on standard error when it is a terminal.
    pub progress: bool,
    /// How each traced run's actual speed enters the named model's fit.
    pub run_speeds: RunSpeeds,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            held_out_every: 3,
            evaluations_per_param: 60,
            seed: 1,
            use_traces: true,
            progress: false,
            run_speeds: RunSpeeds::Simulated,
        }
    }
}

/// Bootstrap resamples of the named model's intervals (one model evaluation each) and of the
/// inclusion probabilities (linearised refits: no evaluation).
const INTERVAL_RESAMPLES: usize = 40;
const INCLUSION_RESAMPLES: usize = 200;

/// One ranked candidate: a catalogue effect fitted alone on the fitted speeds.
#[derive(Debug, Clone, Serialize)]
pub struct Candidate {
    pub name: String,
    /// The fitted values; for the named effects, refitted jointly on every speed with their
    /// intervals.
    pub parameters: Vec<ParamValue>,
    pub n_params: usize,
    pub chi2_fit: f64,
    pub n_fit: usize,
    pub bic: f64,
    /// BIC of the base model minus this candidate's (positive: evidence for the effect).
    pub delta_bic: f64,
    /// Its BIC weight among every model fitted ([`Outcome::models`]).
    pub bic_weight: f64,
    pub gap_fit: f64,
    pub gap_held_out: f64,
    /// χ² on the held-out speeds (predicted, not fitted).
    pub chi2_held_out: f64,
    pub evaluations: usize,
    /// χ² (fitted speeds) of each independent start after its polish (their spread says whether the
    /// calibration converged).
    pub starts_chi2: Vec<f64>,
    /// The best two starts agree (Δχ² ≤ 1 + 0.1 % of χ²); `None` for the base model.
    pub converged: Option<bool>,
    /// The fit stopped on the calibration box's edge and was refitted in the parameters'
    /// plausible range (docs/model.md#effects).
    pub widened: bool,
    /// For an effect with a flexible form (the damping law's quadratic terms): the test of it
    /// against the plain form, and whether it was adopted.
    pub form: Option<select::FormTest>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Outcome {
    /// The first (largest) named effect, `"unexplained"` when the generic discrepancy wins, or
    /// `None`: "no significant missing effect".
    pub named_effect: Option<String>,
    /// The second named effect of a mix.
    pub second_effect: Option<String>,
    pub verdict: String,
    /// Candidates whose evidence is within 2 (BIC) of the winner: the data cannot tell them apart.
    pub indistinguishable: Vec<String>,
    pub evidence_margin: Option<f64>,
    pub ranking: Vec<Candidate>,
    /// The forward selection and backward check, step by step.
    pub selection: Vec<Step>,
    /// Every model fitted, with its BIC weight.
    pub models: Vec<ModelScore>,
    /// The generic discrepancy hypothesis fitted on the fitted speeds.
    pub generic: Generic,
    /// Where the discrepancy lies, when the verdict is "unexplained".
    pub unexplained: Option<Location>,
    /// Bootstrap inclusion probability of each effect the final decision tested.
    pub inclusion: Vec<Inclusion>,
    /// How often the selection's whole decision replays over the same resamples.
    pub verdict_stability: Stability,
    /// The probability that the verdict is right, calibrated on synthetic sets drawn from a
    /// stated prior ([`confidence`]; docs/guide/discrepancy.md#confidence).
    pub confidence: Option<f64>,
    /// Whether the named effect's catalogue form leaves a structured residual on the held-out
    /// speeds, and which form won against a smooth residual on top of it ([`Residual`]).
    pub residual: Option<Residual>,
    /// The named model's parameters with their intervals, `effect.parameter`-ordered as `effects`.
    pub intervals: Vec<(String, ParamValue)>,
    /// The factor √(χ²/ν) the intervals are inflated by (1 when the fit is within the noise).
    pub interval_inflation: Option<f64>,
    pub identifiability: Option<Identifiability>,
    pub compare: Compare,
    /// Held-out RMS relative error of γRMS, base and augmented model.
    pub gap_before: f64,
    pub gap_after: f64,
    pub gap_before_fit: f64,
    pub gap_after_fit: f64,
    /// The augmented model's effects, largest first, refitted on every speed.
    pub effects: Effects,
    /// The augmented model's predictions at the measured speeds.
    pub augmented_gamma_rms_ms2: Vec<f64>,
    pub base_consistent_with_noise: bool,
    pub used_traces: bool,
    /// Measured against simulated traces and spectra at a few speeds.
    pub overlays: Vec<Overlay>,
    /// How the runs' speeds entered the final fit ([`Options::run_speeds`]), and whether the
    /// second pass ran (a model named, with traces, not [`RunSpeeds::Nominal`]).
    pub run_speeds: RunSpeeds,
    pub second_pass: bool,
    /// Whether the first pass compared the effects with the runs' speed jitter removed
    /// (`None` with [`RunSpeeds::Nominal`]).
    pub jitter: Option<Jitter>,
    pub cost: Cost,
    /// What the fits could not settle: a fit refitted beyond its calibration
    /// box, a value on the limit of its plausible range (a bound, not an estimate), a
    /// calibration whose best two starts disagree.
    pub warnings: Vec<String>,
    /// Whether the verdict rests on settled fits ([`Status`]); `status_reason` says why not.
    pub status: Status,
    pub status_reason: Option<String>,
    /// Wall time of each stage (s), in order: timing, not a result (`results.json`'s
    /// `timing.stages`).
    #[serde(skip)]
    pub stage_times: Vec<(&'static str, f64)>,
}

/// The workflow's stages, named on the progress bar as they start and timed.
struct Stages<'a> {
    bar: &'a indicatif::ProgressBar,
    current: Option<(&'static str, std::time::Instant)>,
    done: Vec<(&'static str, f64)>,
}

impl<'a> Stages<'a> {
    fn new(bar: &'a indicatif::ProgressBar) -> Self {
        Stages {
            bar,
            current: None,
            done: vec![],
        }
    }

    /// End the current stage and start `name`.
    fn enter(&mut self, name: &'static str) {
        self.close();
        self.bar.set_message(name);
        self.current = Some((name, std::time::Instant::now()));
    }

    fn close(&mut self) {
        if let Some((n, t)) = self.current.take() {
            self.done.push((n, t.elapsed().as_secs_f64()));
        }
    }

    fn finish(mut self) -> Vec<(&'static str, f64)> {
        self.close();
        self.done
    }
}

/// How far a verdict can be trusted on what the fits themselves show.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Every parameter of the named model was estimated inside its range.
    Firm,
    /// A parameter of the named model stopped on a limit of its plausible range (or of the
    /// calibration box): the data would have it beyond what the catalogue's form allows, so
    /// the effect named may be a stand-in for another, and its size is a bound, not an
    /// estimate. The benchmark counts how often such verdicts are right
    /// ([`benchmark::CaseResult::doubtful`]).
    Doubtful,
}

fn candidate(f: &Fitted, bic_base: f64) -> Candidate {
    let name = f.names.first().copied().unwrap_or("none");
    let ps = match name {
        "none" => &[],
        n => calibrate::fitted_params(n, f.flexible),
    };
    let bounds = calibrate::bounds(&f.names, f.wide, f.flexible);
    Candidate {
        name: name.into(),
        parameters: ps
            .iter()
            .zip(&f.x)
            .zip(&bounds)
            .map(|((p, x), b)| ParamValue {
                on_bound: calibrate::on_limit(*x, *b),
                widened: f.wide,
                ..ParamValue::point(p.name, p.lo + x * (p.hi - p.lo))
            })
            .collect(),
        n_params: f.x.len(),
        chi2_fit: f.chi2_fit,
        n_fit: f.n_fit,
        bic: f.bic,
        delta_bic: bic_base - f.bic,
        bic_weight: f64::NAN,
        gap_fit: f.gap_fit,
        gap_held_out: f.gap_held,
        chi2_held_out: f.chi2_held,
        evaluations: f.evaluations,
        starts_chi2: f.starts.clone(),
        converged: f.converged(),
        widened: f.wide,
        form: f.form.clone(),
    }
}

fn model_score(f: &Fitted) -> ModelScore {
    ModelScore {
        effects: f.names.iter().map(|s| s.to_string()).collect(),
        n_params: f.x.len(),
        chi2_fit: f.chi2_fit,
        bic: f.bic,
        chi2_held_out: f.chi2_held,
        gap_held_out: f.gap_held,
        bic_weight: f64::NAN,
    }
}

/// Run the workflow on a measurement set.
pub fn run(set: &MeasuredSet, o: &Options) -> Result<Outcome, Error> {
    // One step per global calibration: the catalogue, then the joint fits of the selection,
    // added to the length when they start.
    let bar = crate::progress::bar(
        (CATALOGUE.len() * select::SINGLE_STARTS) as u64,
        "discrepancy",
        "calibrations",
        o.progress,
    );
    let mut stages = Stages::new(&bar);
    stages.enter("runs' speeds and noise");
    let base = Truck::new(set.vehicle.clone(), set.tires.clone())?;
    let data = Data::new(set, o, &base)?;
    let with_bands = !data.traces.is_empty();
    stages.enter("compare");
    let base_pred = predict(&base, &data.sim_speeds, with_bands)?;
    let compare = compare_step(set, o, &base, &data, &base_pred)?;
    let ctx = Ctx {
        base: &base,
        data: &data,
        o,
        bar: &bar,
    };
    let base_fit = ctx.score(vec![], false, &[], 0)?;
    let consistent = within_noise(base_fit.chi2_fit, base_fit.n_fit);
    let (gap_before, gap_before_fit) = (base_fit.gap_held, base_fit.gap_fit);
    stages.enter("catalogue fits");
    let singles: Vec<Fitted> = CATALOGUE
        .iter()
        .map(|n| {
            let plain = ctx.fit(vec![n], false, None, select::SINGLE_STARTS)?;
            ctx.flexible_form(plain)
        })
        .collect::<Result<_, Error>>()?;
    stages.enter("settle");
    let (singles, unsettled) = ctx.settle(&base_fit, singles)?;
    stages.enter("selection");
    let generic = generic::fit(&data, &base_pred);
    let sel = select::select(&ctx, &base_fit, &singles)?;
    let generic_fit = as_fitted(&generic);
    // "Unexplained", with the base model inconsistent with the noise: either the
    // generic discrepancy pays for itself (ΔBIC > 10 with every coefficient counted, and
    // clearly better on the held-out speeds) over the best the catalogue does, or no named
    // effect pays at all and the residual has structure in speed that the noise does not
    // explain (the generic discrepancy gains ΔBIC > 10 on the fitted speeds). A discrepancy
    // sharper in speed than the spacing of the speeds (a shifted resonance) defeats any smooth
    // function on the held-out speeds: that is the second case.
    let unexplained = !consistent
        && (pays(&sel.model, &generic_fit)
            || (sel.chosen.is_empty() && base_fit.bic - generic.bic > 10.0));

    // The evidence: BIC weights over every model fitted.
    let mut fitted: Vec<Fitted> = vec![base_fit.clone()];
    for f in sel.fitted.iter() {
        if !fitted.iter().any(|g| g.names == f.names) {
            fitted.push(f.clone());
        }
    }
    let mut models: Vec<ModelScore> = fitted.iter().map(model_score).collect();
    // The generic discrepancy's coefficients are its parameters (no catalogue box).
    models.push(ModelScore {
        effects: vec!["generic".into()],
        n_params: generic.n_params,
        ..model_score(&generic_fit)
    });
    let weights = evidence::bic_weights(&models.iter().map(|m| m.bic).collect::<Vec<_>>());
    models
        .iter_mut()
        .zip(&weights)
        .for_each(|(m, w)| m.bic_weight = *w);
    let mut ranking: Vec<Candidate> = std::iter::once(&base_fit)
        .chain(&singles)
        .map(|f| candidate(f, base_fit.bic))
        .collect();
    for c in ranking.iter_mut() {
        let key: Vec<String> = if c.name == "none" {
            vec![]
        } else {
            vec![c.name.clone()]
        };
        c.bic_weight = models
            .iter()
            .find(|m| m.effects == key)
            .map_or(f64::NAN, |m| m.bic_weight);
    }
    ranking.sort_by(|a, b| a.bic.total_cmp(&b.bic));
    stages.enter("inclusion bootstrap");
    let boot = evidence::inclusion(
        &ctx,
        &base_fit,
        &singles,
        &sel.tests,
        &sel.chosen,
        o.seed,
        INCLUSION_RESAMPLES,
    )?;

    let mut out = Outcome {
        named_effect: None,
        second_effect: None,
        verdict: String::new(),
        indistinguishable: vec![],
        evidence_margin: None,
        ranking,
        selection: sel.path.clone(),
        models,
        generic: generic.clone(),
        unexplained: None,
        inclusion: boot.inclusion,
        verdict_stability: boot.stability,
        confidence: None,
        residual: None,
        intervals: vec![],
        interval_inflation: None,
        identifiability: None,
        compare,
        gap_before,
        gap_after: gap_before,
        gap_before_fit,
        gap_after_fit: gap_before_fit,
        effects: Effects::default(),
        augmented_gamma_rms_ms2: vec![],
        base_consistent_with_noise: consistent,
        used_traces: with_bands,
        overlays: vec![],
        run_speeds: o.run_speeds,
        second_pass: false,
        jitter: data.jitter.clone(),
        cost: Cost::default(),
        warnings: vec![],
        status: Status::Firm,
        status_reason: None,
        stage_times: vec![],
    };
    let mut data2: Option<Data> = None;
    // The simulations and speed estimates of a second pass's extra round (below).
    let mut extra_rounds = (0usize, 0usize);
    let best_single = singles
        .iter()
        .min_by(|a, b| a.bic.total_cmp(&b.bic))
        .expect("a catalogue");
    let second_pass = o.run_speeds != RunSpeeds::Nominal && with_bands;
    stages.enter(if second_pass {
        "second pass and the named model"
    } else {
        "the named model"
    });
    if consistent {
        out.verdict =
            "no significant missing effect: the base model explains the data within the noise"
                .into();
    } else if second_pass && sel.chosen.is_empty() {
        // No catalogue effect named: the base model is the model, and the speeds estimated
        // against it are the second pass's. The decision between "no effect"
        // and "unexplained" is taken again at them: a run's speed off its nominal one by a
        // driver's jitter is itself a discrepancy in speed at the nominal speeds.
        data2 = Some(data.at_speeds(set, data.run_speeds.clone(), o.run_speeds, &base)?);
        let d2 = data2.as_ref().expect("just set");
        let (_, base2) = second_pass_ctx(&base, d2, o, &bar)?;
        let generic2 = generic::fit(d2, &predict(&base, &d2.sim_speeds, true)?);
        out.second_pass = true;
        out.gap_before = base2.gap_held;
        out.gap_before_fit = base2.gap_fit;
        out.gap_after = base2.gap_held;
        out.gap_after_fit = base2.gap_fit;
        out.generic = generic2.clone();
        let consistent2 = within_noise(base2.chi2_fit, base2.n_fit);
        out.base_consistent_with_noise = consistent2;
        if consistent2 {
            out.verdict = "no significant missing effect: at the runs' estimated speeds the base model explains the data within the noise".into();
        } else if pays(&base2, &as_fitted(&generic2)) || base2.bic - generic2.bic > 10.0 {
            let loc = generic::locate(d2, &out.compare);
            out.named_effect = Some("unexplained".into());
            out.verdict = unexplained_verdict(&base2, &generic2, &loc);
            out.unexplained = Some(loc);
        } else {
            out.verdict = format!(
                "no significant missing effect: no candidate improves the evidence enough (best: {}, ΔBIC {:.1}), and at the runs' estimated speeds no smooth discrepancy pays either",
                best_single.names[0],
                base_fit.bic - best_single.bic
            );
        }
    } else if unexplained {
        let loc = generic::locate(&data, &out.compare);
        out.named_effect = Some("unexplained".into());
        out.verdict = unexplained_verdict(&sel.model, &generic, &loc);
        out.unexplained = Some(loc);
    } else if sel.chosen.is_empty() {
        out.verdict = format!(
            "no significant missing effect: no candidate improves the evidence enough (best: {}, ΔBIC {:.1})",
            best_single.names[0],
            base_fit.bic - best_single.bic
        );
    } else if second_pass {
        // The second pass: every run's speed estimated against the model the
        // selection named (fitted on the fitted speeds), and that model refitted at them.
        let cal = ctx.cal_of(&sel.model, true);
        let mut fitted_model = base.clone().with_effects(cal.effects(&sel.model.x));
        let against = format!("fitted: {}", sel.chosen.join(" + "));
        // With the jitter taken out of the first pass by speeds estimated against the base
        // model, the first pass's fit carries the base model's bias in them (a common shift
        // of a speed's runs, which the scatter test cannot see): the runs' speeds are
        // estimated against it, the model refitted at them, and the speeds estimated again
        // against that refit before the final fit.
        let rounds = if data.jitter.as_ref().is_some_and(|j| j.removed) {
            2
        } else {
            1
        };
        let mut x = sel.model.x.clone();
        for round in 0..rounds {
            let mut runs = align::estimate_all(&fitted_model, &set.traces, &against)?;
            for (r, first) in runs.iter_mut().zip(&data.run_speeds) {
                r.base_model_speed_kmh = first.speed_kmh;
            }
            let d = data.at_speeds(set, runs, o.run_speeds, &fitted_model)?;
            if round + 1 < rounds {
                let (ctx_r, _) = second_pass_ctx(&base, &d, o, &bar)?;
                let f = ctx_r.fit(sel.chosen.clone(), sel.model.flexible, Some(x), 0)?;
                fitted_model = base
                    .clone()
                    .with_effects(ctx_r.cal_of(&f, true).effects(&f.x));
                x = f.x;
                extra_rounds.0 += d.sim_speeds.simulations();
                extra_rounds.1 += d.run_speeds.iter().map(|r| r.simulations).sum::<usize>();
            } else {
                data2 = Some(d);
            }
        }
        let d2 = data2.as_ref().expect("just set");
        let (ctx2, base2) = second_pass_ctx(&base, d2, o, &bar)?;
        let refit = ctx2.fit(sel.chosen.clone(), sel.model.flexible, Some(x), 0)?;
        out.gap_before = base2.gap_held;
        out.gap_before_fit = base2.gap_fit;
        out.second_pass = true;
        named(&ctx2, &sel, &refit, &singles, &base2, o, &mut out)?;
    } else {
        named(&ctx, &sel, &sel.model, &singles, &base_fit, o, &mut out)?;
    }
    stages.enter("augmented model and overlays");
    let last = data2.as_ref().unwrap_or(&data);
    let augmented = base.clone().with_effects(out.effects.clone());
    // At the nominal speeds: what `sweep --model` on the written model file gives.
    let at_nominal = nominal(&data.speeds);
    out.augmented_gamma_rms_ms2 = predict(&augmented, &at_nominal, false)?
        .iter()
        .map(|p| p.gamma)
        .collect();
    if with_bands {
        out.overlays = overlays(set, &base, &augmented, &last.run_speeds)?;
    }
    out.compare.run_speeds = last.run_speeds.clone();
    out.stage_times = stages.finish();
    bar.finish_and_clear();
    out.warnings = warnings(&out.ranking, &out.intervals, &unsettled);
    out.confidence = Some(confidence::of(&out));
    out.cost = Cost {
        first_pass_simulations: data.sim_speeds.simulations(),
        second_pass_simulations: data2.as_ref().map_or(0, |d| d.sim_speeds.simulations())
            + extra_rounds.0,
        speed_estimate_simulations: extra_rounds.1
            + data.run_speeds.iter().map(|r| r.simulations).sum::<usize>()
            + data2
                .as_ref()
                .map_or(0, |d| d.run_speeds.iter().map(|r| r.simulations).sum()),
        other_simulations: at_nominal.simulations()
            + data.jitter.as_ref().map_or(0, |j| j.simulations)
            + data.slope_simulations
            + data2.as_ref().map_or(0, |d| d.slope_simulations),
    };
    Ok(out)
}

/// The report's warnings: per candidate (its single fit), for the named model's final fit, and
/// the `unsettled` fits' of [`select::Ctx::settle`], which replace their candidate's own word on
/// convergence.
fn warnings(
    ranking: &[Candidate],
    intervals: &[(String, ParamValue)],
    unsettled: &[select::Unsettled],
) -> Vec<String> {
    let mut w = vec![];
    let limit = |e: &str, p: &ParamValue| {
        format!(
            "{e}.{} = {} is on the limit of {}: a bound, not an estimate",
            p.name,
            crate::limits::fmt_num(p.value),
            if p.widened {
                "its plausible range"
            } else {
                "the calibration box"
            }
        )
    };
    for c in ranking.iter().filter(|c| c.name != "none") {
        let named = intervals.iter().any(|(e, _)| *e == c.name);
        if c.widened {
            w.push(format!(
                "{}: its fit stopped on the calibration box's edge and was refitted in the plausible range",
                c.name
            ));
        }
        if !named {
            w.extend(
                c.parameters
                    .iter()
                    .filter(|p| p.on_bound)
                    .map(|p| limit(&c.name, p)),
            );
        }
        if c.converged == Some(false) && !unsettled.iter().any(|u| u.effect == c.name) {
            let starts: Vec<String> = c.starts_chi2.iter().map(|v| format!("{v:.1}")).collect();
            w.push(format!(
                "{}: its calibration did not converge (its starts' χ² {}: the best two disagree): more search may lower its χ²",
                c.name,
                starts.join(" / ")
            ));
        }
    }
    w.extend(
        intervals
            .iter()
            .filter(|(_, p)| p.on_bound)
            .map(|(e, p)| limit(e, p)),
    );
    w.extend(unsettled.iter().map(|u| u.warning.clone()));
    w
}

/// The generic discrepancy in the selection's terms.
fn as_fitted(g: &Generic) -> Fitted {
    Fitted {
        names: vec![],
        x: vec![],
        chi2_fit: g.chi2_fit,
        n_fit: g.n_fit,
        bic: g.bic,
        chi2_held: g.chi2_held_out,
        gap_fit: g.gap_fit,
        gap_held: g.gap_held_out,
        evaluations: 0,
        wide: false,
        starts: vec![],
        flexible: false,
        form: None,
    }
}

/// The second pass's context at the re-estimated speeds `d2`, and the base model
/// scored there.
fn second_pass_ctx<'a>(
    base: &'a Truck,
    d2: &'a Data,
    o: &'a Options,
    bar: &'a indicatif::ProgressBar,
) -> Result<(Ctx<'a>, Fitted), Error> {
    let ctx = Ctx {
        base,
        data: d2,
        o,
        bar,
    };
    let base2 = ctx.score(vec![], false, &[], 0)?;
    Ok((ctx, base2))
}

fn unexplained_verdict(named: &Fitted, g: &Generic, loc: &Location) -> String {
    let against = if named.names.is_empty() {
        "no catalogue effect pays on BIC and on the held-out speeds, and".to_string()
    } else {
        format!(
            "the best named model ({}) does not explain the data, and",
            named.names.join(" + ")
        )
    };
    let speeds: Vec<String> = loc.speeds_kmh.iter().map(|v| format!("{v}")).collect();
    let bands: Vec<String> = loc
        .bands_hz
        .iter()
        .map(|(a, b)| format!("{a}–{b} Hz"))
        .collect();
    format!(
        "unexplained discrepancy: {against} a smooth discrepancy in speed ({} parameters) gains ΔBIC {:.1} over it (held-out χ² {:.1} against {:.1}); it lies at {} km/h{}{}",
        g.n_params,
        named.bic - g.bic,
        g.chi2_held_out,
        named.chi2_held,
        if speeds.is_empty() { "no single".into() } else { speeds.join(", ") },
        if bands.is_empty() { String::new() } else { format!(", in the bands {}", bands.join(", ")) },
        loc.crossing_part
            .as_ref()
            .map_or(String::new(), |p| format!(", mostly in the {p} of the crossing"))
    )
}

/// The named model: refit on every speed, intervals, identifiability, the verdict. `model` is
/// the selection's model fitted on the fitted speeds of `ctx`'s data.
fn named(
    ctx: &Ctx,
    sel: &select::Selection,
    model: &Fitted,
    singles: &[Fitted],
    base_fit: &Fitted,
    o: &Options,
    out: &mut Outcome,
) -> Result<(), Error> {
    let chosen = sel.chosen.clone();
    // On every speed the optimum may lie beyond the calibration box even when the fit on the
    // fitted speeds did not: the same refit in the plausible range then.
    let (x, wide) = if model.wide {
        (
            local::polish(&ctx.cal_of(model, false), &model.x, 6)?.x,
            true,
        )
    } else {
        let (x, _, wide, _) = ctx.polish_start(&chosen, model.flexible, false, &model.x, 6)?;
        (x, wide)
    };
    let cal = Calibration {
        wide,
        ..ctx.cal_of(model, false)
    };
    let iv = uncertainty::intervals(&cal, &x, o.seed, INTERVAL_RESAMPLES)?;
    let ident = identifiability::check(&chosen, model.flexible, &iv.jacobian);
    out.effects = cal.effects(&x);
    out.gap_after = model.gap_held;
    out.gap_after_fit = model.gap_fit;
    for c in out.ranking.iter_mut() {
        if chosen.contains(&c.name.as_str()) {
            c.parameters = iv
                .params
                .iter()
                .filter(|(e, _)| *e == c.name)
                .map(|(_, p)| p.clone())
                .collect();
        }
    }
    let first = singles
        .iter()
        .find(|s| s.names[0] == chosen[0])
        .expect("a single fit");
    out.indistinguishable = singles
        .iter()
        .filter(|s| s.names[0] != chosen[0] && s.bic - first.bic < 2.0)
        .map(|s| s.names[0].to_string())
        .collect();
    let runner = singles
        .iter()
        .filter(|s| s.names[0] != chosen[0])
        .min_by(|a, b| a.bic.total_cmp(&b.bic));
    out.evidence_margin = runner.map(|r| r.bic - first.bic);
    let confounded: Vec<String> = ident
        .confounded_effects
        .iter()
        .map(|(a, b)| format!("{a} and {b}"))
        .collect();
    out.verdict = format!(
        "missing effect: {}{} (ΔBIC {:.1} over the base model{}; held-out γRMS gap {:.1} % → {:.1} %)",
        chosen.join(" + "),
        if confounded.is_empty() {
            String::new()
        } else {
            format!(
                "; {} are confounded: the data cannot tell them apart, both are named",
                confounded.join(", ")
            )
        },
        base_fit.bic - model.bic,
        out.evidence_margin
            .filter(|_| chosen.len() == 1)
            .map_or(String::new(), |m| format!(", {m:.1} over the runner-up")),
        out.gap_before * 100.0,
        out.gap_after * 100.0
    );
    // The catalogue's form may name the effect and still not be the data's: a smooth
    // residual on top of it is tried where the held-out gap stays above the noise floor.
    let (_, _, pred) = ctx.cal_of(model, true).chi2_at(&model.x)?;
    let res = generic::residual(ctx.data, model, &pred, base_fit.gap_held);
    if res.structured {
        let _ = write!(
            out.verdict,
            "; its catalogue form leaves a structured residual: {:.0} % of the held-out gap is left (held-out gap {:.1} % against a noise floor of {:.1} %), {}",
            100.0 * res.unexplained_fraction,
            100.0 * res.gap_held_out_catalogue,
            100.0 * res.gap_noise_floor,
            if res.flexible_won() {
                format!(
                    "and a smooth discrepancy on top of it predicts the held-out speeds better (χ² {:.1} → {:.1}): the data's form of the effect is not the catalogue's",
                    res.chi2_held_out_catalogue,
                    res.chi2_held_out_flexible.unwrap_or(f64::NAN)
                )
            } else {
                "and no smooth discrepancy on top of it predicts the held-out speeds better: the rest is unexplained".to_string()
            }
        );
    }
    out.residual = Some(res);
    // A value the fit could not leave is a bound, not an estimate: the verdict
    // says so, it does not report it silently.
    if let Some(stuck) = stuck_text(&iv.params) {
        let _ = write!(out.verdict, "; {stuck}");
        (out.status, out.status_reason) = status_of(&iv.params);
    }
    out.named_effect = Some(chosen[0].to_string());
    out.second_effect = chosen.get(1).map(|s| s.to_string());
    out.intervals = iv.params;
    out.interval_inflation = Some(iv.inflation);
    out.identifiability = Some(ident);
    Ok(())
}

/// "a.x, b.y stopped on the limit of their range: …" for the named model's parameters that sit on
/// a limit of the box they were fitted in, or None.
fn stuck_text(params: &[(String, ParamValue)]) -> Option<String> {
    let stuck: Vec<String> = params
        .iter()
        .filter(|(_, p)| p.on_bound)
        .map(|(e, p)| format!("{e}.{}", p.name))
        .collect();
    (!stuck.is_empty()).then(|| {
        format!(
            "{} stopped on the limit of {} range: a bound, not an estimate",
            stuck.join(", "),
            if stuck.len() == 1 { "its" } else { "their" }
        )
    })
}

/// A verdict whose named model has a parameter on a limit is doubtful ([`Status::Doubtful`]),
/// with the reason; otherwise firm.
fn status_of(params: &[(String, ParamValue)]) -> (Status, Option<String>) {
    match stuck_text(params) {
        Some(stuck) => (
            Status::Doubtful,
            Some(format!(
                "{stuck}; the data would take it beyond what the form allows, so the named effect may stand in for another"
            )),
        ),
        None => (Status::Firm, None),
    }
}

/// The compare step: the base model's residuals per speed, per band and per part of the crossing.
fn compare_step(
    set: &MeasuredSet,
    o: &Options,
    base: &Truck,
    data: &Data,
    base_pred: &[data::Prediction],
) -> Result<Compare, Error> {
    let mean_meas: Vec<f64> = (0..data.speeds.len())
        .map(|i| {
            let g: Vec<f64> = data.rows.iter().filter(|r| r.0 == i).map(|r| r.1).collect();
            g.iter().sum::<f64>() / g.len() as f64
        })
        .collect();
    let mut band_res = vec![0.0; data.bands_used];
    for (i, lb, _, _) in &data.traces {
        for b in 0..data.bands_used {
            band_res[b] +=
                (lb[b] - base_pred[*i].bands[b].max(1e-9).ln()) / data.traces.len() as f64;
        }
    }
    Ok(Compare {
        speeds_kmh: data.speeds.clone(),
        relative_residual: mean_meas
            .iter()
            .zip(base_pred)
            .map(|(m, p)| m / p.gamma - 1.0)
            .collect(),
        measured_mean_gamma_rms_ms2: mean_meas.clone(),
        base_gamma_rms_ms2: base_pred.iter().map(|p| p.gamma).collect(),
        held_out: data.held.clone(),
        band_log_residual: band_res,
        bands_hz: BANDS[..data.bands_used].to_vec(),
        noise_rel_gamma: data.s_rel,
        noise_log_band: data.s_band,
        phase_residual: if o.use_traces {
            phase_residuals(set, base, &data.run_speeds)?
        } else {
            None
        },
        run_speeds: data.run_speeds.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn param(name: &str, on_bound: bool) -> (String, ParamValue) {
        (
            "mast-mode".to_string(),
            ParamValue {
                on_bound,
                ..ParamValue::point(name, 1.0)
            },
        )
    }

    #[test]
    fn a_named_parameter_on_a_limit_makes_the_verdict_doubtful_and_says_which() {
        let free = [param("mass_kg", false), param("freq_hz", false)];
        assert_eq!(status_of(&free), (Status::Firm, None));
        let (status, why) = status_of(&[param("mass_kg", false), param("freq_hz", true)]);
        assert_eq!(status, Status::Doubtful);
        let why = why.unwrap();
        assert!(
            why.starts_with("mast-mode.freq_hz stopped on the limit of its range"),
            "{why}"
        );
        assert!(!why.contains("mass_kg"), "{why}");
        let (_, why) = status_of(&[param("mass_kg", true), param("freq_hz", true)]);
        assert!(why
            .unwrap()
            .contains("mast-mode.mass_kg, mast-mode.freq_hz stopped on the limit of their range"));
        let json = serde_json::to_value(Status::Doubtful).unwrap();
        assert_eq!(json, "doubtful");
    }
}
