//! Candidate scoring and model selection: each catalogue effect calibrated alone
//! on the fitted speeds, then forward selection with a joint refit of every chosen effect (an
//! effect is added only if it pays on BIC, ΔBIC > 10, *and* on the held-out speeds it never
//! saw) and a backward check that each chosen effect still pays once the others are in.

use indicatif::ProgressBar;
use serde::Serialize;

use super::calibrate::{calibrate, fitted_params, has_flexible_form, Calibration};
use super::data::Data;
use super::local::polish;
use super::Options;
use crate::error::Error;
use crate::truck::Truck;

/// At most this many effects in one model: each needs its own evidence, and beyond three the
/// joint fits cost more than the 30-s budget of a run allows.
const MAX_EFFECTS: usize = 3;

/// Levenberg–Marquardt iterations after each global calibration (and of a warm refit).
const POLISH: usize = 12;

/// Levenberg–Marquardt iterations of the refit in the plausible range, from a fit that stopped
/// on the calibration box's edge: it may have far to go.
const POLISH_WIDE: usize = 8;

/// Independent global calibrations (CMA-ES with IPOP restarts, each its own seed and a budget
/// proportional to the parameter count: the first [`Options::evaluations_per_param`] per
/// parameter, the others half of it) of each single effect, and one more when the best two
/// disagree (a single start can stop in a poorer minimum).
pub(crate) const SINGLE_STARTS: usize = 2;

/// Further full-budget starts for a single fit whose calibration did not converge while its
/// starts' disagreement is larger than its BIC distance from the best single fit: a better
/// minimum of that size would change the ranking, so the failed fit must not decide it.
pub(crate) const SETTLE_STARTS: usize = 2;

/// Two starts agree when their χ² differ by at most one (one standard deviation of a
/// parameter) plus 0.1 % of the best: the simulator's time step alone moves χ² by that much at
/// χ² in the thousands.
pub(crate) fn agree(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1.0 + 1e-3 * a.min(b)
}

/// What the selection works with.
pub(crate) struct Ctx<'a> {
    pub(crate) base: &'a Truck,
    pub(crate) data: &'a Data,
    pub(crate) o: &'a Options,
    pub(crate) bar: &'a ProgressBar,
}

/// A combination of catalogue effects fitted on the fitted speeds, scored on both.
#[derive(Debug, Clone)]
pub(crate) struct Fitted {
    pub(crate) names: Vec<&'static str>,
    /// In the normalised box, the effects' parameters in `names` order.
    pub(crate) x: Vec<f64>,
    pub(crate) chi2_fit: f64,
    pub(crate) n_fit: usize,
    pub(crate) bic: f64,
    pub(crate) chi2_held: f64,
    pub(crate) gap_fit: f64,
    pub(crate) gap_held: f64,
    pub(crate) evaluations: usize,
    /// Fitted in the plausible range: the fit had stopped on the calibration box's edge.
    pub(crate) wide: bool,
    /// χ² (fitted speeds) of each polished start, in the order they were tried.
    pub(crate) starts: Vec<f64>,
    /// The effects' flexible forms are fitted ([`fitted_params`]): the damping law's quadratic
    /// terms are free.
    pub(crate) flexible: bool,
    /// The test of the flexible form against the plain one (single fits of an effect that has
    /// one).
    pub(crate) form: Option<FormTest>,
}

impl Fitted {
    /// Whether the best two starts agree ([`agree`]); `None` with fewer than two starts.
    pub(crate) fn converged(&self) -> Option<bool> {
        best_two_agree(&self.starts)
    }
}

/// The lowest two of the χ² values `starts`, lowest first.
fn best_two(starts: &[f64]) -> Vec<f64> {
    let mut c = starts.to_vec();
    c.sort_by(f64::total_cmp);
    c.truncate(2);
    c
}

/// Whether the best two of the χ² values `starts` agree ([`agree`]); `None` with fewer than two.
fn best_two_agree(starts: &[f64]) -> Option<bool> {
    let c = best_two(starts);
    (c.len() == 2).then(|| agree(c[0], c[1]))
}

/// How far the second-best start ended above the best (0 with fewer than two).
fn disagreement(starts: &[f64]) -> f64 {
    match best_two(starts)[..] {
        [a, b] => b - a,
        _ => 0.0,
    }
}

/// χ² consistent with the noise: within three standard deviations of its expectation n.
pub(crate) fn within_noise(chi2: f64, n: usize) -> bool {
    chi2 <= n as f64 + 3.0 * (2.0 * n as f64).sqrt()
}

/// `new` pays for itself over `cur`: ΔBIC > 10 on the fitted speeds, and on the held-out speeds
/// (predicted, not fitted) χ² lower by 30 % and by more than 10. An effect that merely absorbs
/// noise or a calibration's misfit on the fitted speeds fails the second test.
pub(crate) fn pays(cur: &Fitted, new: &Fitted) -> bool {
    cur.bic - new.bic > 10.0 && predicts_better(cur, new)
}

/// On the held-out speeds `new` predicts clearly better than `cur`: χ² lower by 30 % and by
/// more than 10 (the test of [`pays`] and [`form_pays`]).
pub(crate) fn predicts_better(cur: &Fitted, new: &Fitted) -> bool {
    new.chi2_held < 0.7 * cur.chi2_held && cur.chi2_held - new.chi2_held > 10.0
}

/// The flexible form `flex` of an effect already in question is worth its extra terms over the
/// plain form `plain`: positive evidence on the fitted speeds (ΔBIC > 2, Kass & Raftery's
/// "positive"; a new effect needs the strong evidence of [`pays`]), and on the held-out speeds
/// the same test as a new effect's (χ² lower by 30 % and by more than 10). The second test is
/// what stops six damping parameters from bending to the fitted speeds' noise: such fits gained
/// ΔBIC 30–40 there while predicting the held-out speeds no better.
pub(crate) fn form_pays(plain: &Fitted, flex: &Fitted) -> bool {
    plain.bic - flex.bic > 2.0 && predicts_better(plain, flex)
}

/// A single fit that still could decide the ranking after [`Ctx::settle`]'s further starts.
#[derive(Debug, Clone)]
pub(crate) struct Unsettled {
    /// The fit's effects, joined with " + ".
    pub(crate) effect: String,
    /// What the ranking (or the verdict) then rests on, for the report's warnings.
    pub(crate) warning: String,
}

fn n_params(names: &[&'static str], flexible: bool) -> usize {
    names.iter().map(|n| fitted_params(n, flexible).len()).sum()
}

/// The slice of `x` that belongs to effect `which` of `names`.
fn slice(names: &[&'static str], flexible: bool, x: &[f64], which: usize) -> Vec<f64> {
    let a = n_params(&names[..which], flexible);
    x[a..a + n_params(&names[which..=which], flexible)].to_vec()
}

/// The outcome of trying an effect's flexible form against its plain one.
#[derive(Debug, Clone, Serialize)]
pub struct FormTest {
    /// "quadratic": the damping law's per-axle (v − 10 km/h)² terms.
    pub form: String,
    /// The flexible form paid (`form_pays`) and is the one fitted.
    pub adopted: bool,
    /// BIC of the plain form minus the flexible one's.
    pub delta_bic: f64,
    pub chi2_held_out_plain: f64,
    pub chi2_held_out_flexible: f64,
}

impl Ctx<'_> {
    pub(crate) fn cal(
        &self,
        names: Vec<&'static str>,
        fit_only: bool,
        flexible: bool,
    ) -> Calibration<'_> {
        Calibration {
            base: self.base,
            names,
            data: self.data,
            fit_only,
            wide: false,
            flexible,
        }
    }

    /// The calibration `f` was fitted in (its box, calibration or plausible; its forms).
    pub(crate) fn cal_of(&self, f: &Fitted, fit_only: bool) -> Calibration<'_> {
        Calibration {
            wide: f.wide,
            ..self.cal(f.names.clone(), fit_only, f.flexible)
        }
    }

    /// Score `names` at `x` (fitted on the fitted speeds).
    pub(crate) fn score(
        &self,
        names: Vec<&'static str>,
        flexible: bool,
        x: &[f64],
        evaluations: usize,
    ) -> Result<Fitted, Error> {
        let cal = self.cal(names.clone(), true, flexible);
        let (c, n, pred) = cal.chi2_at(x)?;
        Ok(Fitted {
            bic: c + x.len() as f64 * (n as f64).ln(),
            chi2_fit: c,
            n_fit: n,
            chi2_held: self.data.chi2(&pred, false).0,
            gap_fit: self.data.gap(&pred, false),
            gap_held: self.data.gap(&pred, true),
            names,
            x: x.to_vec(),
            evaluations,
            wide: false,
            starts: vec![],
            flexible,
            form: None,
        })
    }

    /// The single fits with [`SETTLE_STARTS`] more starts for each that could decide the
    /// ranking by not having converged: its best two starts disagree by more than its BIC lies
    /// above the best single fit's. The best single fit gets them too when it is far better
    /// than the base model on the fitted speeds (ΔBIC > 10) but predicts the held-out speeds
    /// no better ([`predicts_better`]): the verdict then names nothing, and its starts may
    /// agree on a poor valley (on a bent damping law, both starts of one seed stopped at χ²
    /// 333 with held-out χ² 1731, where another seed's found 84 and 107); when the extra
    /// starts find a lower χ², the effect's flexible form is tried again from there. Returns
    /// the fits and, for each that still could decide the ranking, its effect and the warning
    /// (the ranking then rests on it).
    pub(crate) fn settle(
        &self,
        base: &Fitted,
        mut singles: Vec<Fitted>,
    ) -> Result<(Vec<Fitted>, Vec<Unsettled>), Error> {
        let mut warnings = vec![];
        let best = |s: &[Fitted]| s.iter().map(|f| f.bic).fold(f64::INFINITY, f64::min);
        let first = (0..singles.len()).min_by(|&a, &b| singles[a].bic.total_cmp(&singles[b].bic));
        for i in 0..singles.len() {
            // The best too: a failed fit of it may be why it does not pay against the base model.
            let at_stake = |f: &Fitted, best: f64| {
                f.converged() == Some(false) && f.bic - best < disagreement(&f.starts)
            };
            let refuted = Some(i) == first
                && base.bic - singles[i].bic > 10.0
                && !predicts_better(base, &singles[i]);
            if !at_stake(&singles[i], best(&singles)) && !refuted {
                continue;
            }
            let further = |f: &Fitted| {
                self.more_starts(f.clone(), SETTLE_STARTS, self.o.evaluations_per_param)
            };
            let before = singles[i].chi2_fit;
            singles[i] = further(&singles[i])?;
            if refuted && singles[i].chi2_fit < before && !singles[i].flexible {
                // The form test was made from the poorer valley.
                let mut plain = singles[i].clone();
                plain.form = None;
                singles[i] = self.flexible_form(plain)?;
                // An adopted flexible form has starts of its own (the one from the plain
                // optimum, one global at half the budget): when they disagree, it gets the
                // further starts the plain form got before its ranking rests on it.
                if singles[i].flexible && at_stake(&singles[i], best(&singles)) {
                    singles[i] = further(&singles[i])?;
                }
            }
            let f = &singles[i];
            let b = best(&singles);
            if at_stake(f, b) {
                let two = best_two(&f.starts)
                    .iter()
                    .map(|v| format!("{v:.1}"))
                    .collect::<Vec<_>>()
                    .join(" / ");
                let effect = f.names.join(" + ");
                let head = format!(
                    "{effect}'s calibration did not converge after {} starts (best two χ² {two})",
                    f.starts.len(),
                );
                let warning = if f.bic <= b {
                    format!("{head}, and it is the best candidate: the verdict rests on a fit that may not be its optimum")
                } else {
                    format!(
                        "{head} and lies within their disagreement of the best candidate (ΔBIC {:.1}): the ranking rests on it",
                        f.bic - b
                    )
                };
                warnings.push(Unsettled { effect, warning });
            }
        }
        Ok((singles, warnings))
    }

    /// `f` with `n` more independent global calibrations (`per_param` evaluations per
    /// parameter, each polished); the lowest is kept.
    fn more_starts(&self, mut f: Fitted, n: usize, per_param: usize) -> Result<Fitted, Error> {
        let mut best: Option<(Vec<f64>, f64, bool)> = None;
        for g in 0..n {
            self.bar.inc_length(1);
            let (s, e) = calibrate(
                &self.cal(f.names.clone(), true, f.flexible),
                super::uncertainty::resample_seed(self.o.seed, 4, f.starts.len() + g),
                per_param,
                self.bar,
            )?;
            let (x, c, wide, e2) = self.polish_start(&f.names, f.flexible, true, &s, POLISH)?;
            f.evaluations += e + e2;
            f.starts.push(c);
            if c < best.as_ref().map_or(f.chi2_fit, |b| b.1) {
                best = Some((x, c, wide));
            }
        }
        if let Some((x, _, wide)) = best {
            let mut g = self.score(f.names.clone(), f.flexible, &x, f.evaluations)?;
            g.wide = wide;
            g.starts = f.starts;
            g.form = f.form;
            return Ok(g);
        }
        Ok(f)
    }

    /// Try the flexible form of the single fit `plain`: polished from `plain`
    /// with the extra terms at their neutral value, and one global calibration at half the
    /// budget (a straight line fitted to a bent law can sit in the wrong valley, and the bend's
    /// optimum with it); it replaces
    /// `plain` only when it pays over it ([`form_pays`]), so a straight damping line is not
    /// bent to follow the noise of the fitted speeds.
    pub(crate) fn flexible_form(&self, plain: Fitted) -> Result<Fitted, Error> {
        if plain.flexible || !plain.names.iter().any(|n| has_flexible_form(n)) {
            return Ok(plain);
        }
        let mut warm = vec![];
        for (i, n) in plain.names.iter().enumerate() {
            warm.extend(slice(&plain.names, false, &plain.x, i));
            let all = crate::effects::params(n).expect("catalogue");
            for p in &all[fitted_params(n, false).len()..] {
                warm.push((p.neutral - p.lo) / (p.hi - p.lo));
            }
        }
        let flex = self.fit(plain.names.clone(), true, Some(warm), 0)?;
        let mut flex = self.more_starts(flex, 1, self.o.evaluations_per_param.div_ceil(2))?;
        let adopted = form_pays(&plain, &flex);
        let test = FormTest {
            form: "quadratic".into(),
            adopted,
            delta_bic: plain.bic - flex.bic,
            chi2_held_out_plain: plain.chi2_held,
            chi2_held_out_flexible: flex.chi2_held,
        };
        if adopted {
            // Its own starts only: the straight line's minimum is another model's.
            flex.evaluations += plain.evaluations;
            flex.form = Some(test);
            Ok(flex)
        } else {
            let mut plain = plain;
            plain.evaluations += flex.evaluations;
            plain.form = Some(test);
            Ok(plain)
        }
    }

    /// Polish one start of `names` (`iterations` Levenberg–Marquardt steps; on the fitted
    /// speeds, or on all when not `fit_only`): in the calibration box when the start lies in
    /// it, and again in the plausible range when the polished point stops on the box's edge
    /// (or when the start lies outside the box). Returns (x, χ², in the
    /// plausible range, evaluations).
    pub(crate) fn polish_start(
        &self,
        names: &[&'static str],
        flexible: bool,
        fit_only: bool,
        s: &[f64],
        iterations: usize,
    ) -> Result<(Vec<f64>, f64, bool, usize), Error> {
        crate::cancel::check("the discrepancy run", Some(super::calibrate::RERUN))?;
        let narrow = self.cal(names.to_vec(), fit_only, flexible);
        let wide = Calibration {
            wide: true,
            ..self.cal(names.to_vec(), fit_only, flexible)
        };
        let in_box = s.iter().all(|v| (-1e-12..=1.0 + 1e-12).contains(v));
        if !in_box {
            let p = polish(&wide, s, POLISH_WIDE)?;
            return Ok((p.x, p.chi2, true, p.evaluations));
        }
        let p = polish(&narrow, s, iterations)?;
        let mut evaluations = p.evaluations;
        // On an edge the plausible range extends beyond: the box, not the data, stopped it.
        let stopped =
            p.x.iter()
                .zip(wide.bounds())
                .any(|(v, (lo, hi))| (*v <= 1e-3 && lo < 0.0) || (*v >= 1.0 - 1e-3 && hi > 1.0));
        if stopped {
            let w = polish(&wide, &p.x, POLISH_WIDE)?;
            evaluations += w.evaluations;
            if w.chi2 < p.chi2 {
                return Ok((w.x, w.chi2, true, evaluations));
            }
        }
        Ok((p.x, p.chi2, false, evaluations))
    }

    /// Fit `names` on the fitted speeds: `global` independent global calibrations (one more
    /// when there are at least two and the best two disagree) and the `warm` start when given,
    /// each polished by Levenberg–Marquardt (and refitted in the plausible range when it stops
    /// on the box's edge); the best is kept, every start's χ² recorded.
    pub(crate) fn fit(
        &self,
        names: Vec<&'static str>,
        flexible: bool,
        warm: Option<Vec<f64>>,
        global: usize,
    ) -> Result<Fitted, Error> {
        let mut evaluations = 0;
        let mut done: Vec<(Vec<f64>, f64, bool)> = vec![];
        if let Some(w) = warm {
            let (x, c, wide, e) = self.polish_start(&names, flexible, true, &w, POLISH)?;
            evaluations += e;
            done.push((x, c, wide));
        }
        let n_warm = done.len();
        let mut g = 0;
        let disagree = |done: &[(Vec<f64>, f64, bool)]| {
            let c: Vec<f64> = done[n_warm..].iter().map(|d| d.1).collect();
            best_two_agree(&c) == Some(false)
        };
        while g < global || (g == global && global >= 2 && disagree(&done)) {
            // The first start is the full calibration; the others, at half its budget, check it.
            let (seed, per_param) = match g {
                0 => (self.o.seed, self.o.evaluations_per_param),
                _ => (
                    super::uncertainty::resample_seed(self.o.seed, 3, g),
                    self.o.evaluations_per_param.div_ceil(2),
                ),
            };
            if g >= global {
                self.bar.inc_length(1);
            }
            let (s, e) = calibrate(
                &self.cal(names.clone(), true, flexible),
                seed,
                per_param,
                self.bar,
            )?;
            let (x, c, wide, e2) = self.polish_start(&names, flexible, true, &s, POLISH)?;
            evaluations += e + e2;
            done.push((x, c, wide));
            g += 1;
        }
        let best = done.iter().min_by(|a, b| a.1.total_cmp(&b.1)).cloned();
        let (x, _, wide) =
            best.unwrap_or_else(|| (vec![0.5; n_params(&names, flexible)], f64::NAN, false));
        let mut f = self.score(names, flexible, &x, evaluations)?;
        f.wide = wide;
        f.starts = done.iter().map(|d| d.1).collect();
        Ok(f)
    }
}

/// One model tried at a step of the selection.
#[derive(Debug, Clone, Serialize)]
pub struct Tried {
    pub effects: Vec<String>,
    pub chi2_fit: f64,
    pub bic: f64,
    /// Adding: BIC of the current model minus this one's. Dropping: this model's (without the
    /// effect) minus the current one's, the cost of removing the effect.
    pub delta_bic: f64,
    pub chi2_held_out: f64,
    pub gap_held_out: f64,
    /// Adding: it pays over the current model. Dropping: the effect still pays.
    pub pays: bool,
}

/// One step of the selection path.
#[derive(Debug, Clone, Serialize)]
pub struct Step {
    /// "add" (forward) or "drop" (backward check).
    pub action: String,
    /// The model the step starts from.
    pub from: Vec<String>,
    pub tried: Vec<Tried>,
    /// The effect added or dropped, if any.
    pub chosen: Option<String>,
    pub note: String,
}

/// What the selection found.
pub(crate) struct Selection {
    /// The chosen effects, largest first (by the BIC cost of removing each).
    pub(crate) chosen: Vec<&'static str>,
    /// The chosen model (the base model when nothing was chosen), parameters in `chosen` order.
    pub(crate) model: Fitted,
    pub(crate) path: Vec<Step>,
    /// Every model fitted along the way (for the BIC weights).
    pub(crate) fitted: Vec<Fitted>,
    /// (effect, model with it, model without it): the tests of the final decision, which the
    /// bootstrap inclusion probabilities repeat.
    pub(crate) tests: Vec<(&'static str, Fitted, Fitted)>,
}

fn names_of(f: &Fitted) -> Vec<String> {
    f.names.iter().map(|s| s.to_string()).collect()
}

fn tried(f: &Fitted, delta_bic: f64, pays: bool) -> Tried {
    Tried {
        effects: names_of(f),
        chi2_fit: f.chi2_fit,
        bic: f.bic,
        delta_bic,
        chi2_held_out: f.chi2_held,
        gap_held_out: f.gap_held,
        pays,
    }
}

/// Forward selection from the base model over the single fits `singles`, then the backward
/// check; nothing is added when the base model is within the noise.
pub(crate) fn select(ctx: &Ctx, base: &Fitted, singles: &[Fitted]) -> Result<Selection, Error> {
    let mut path = vec![];
    let mut fitted: Vec<Fitted> = singles.to_vec();
    let mut cur = base.clone();
    let mut last: Vec<Fitted> = singles.to_vec();
    // Step 1: the single fits are already there.
    if within_noise(base.chi2_fit, base.n_fit) {
        path.push(Step {
            action: "add".into(),
            from: vec![],
            tried: vec![],
            chosen: None,
            note: "the base model is within the noise: nothing to add".into(),
        });
    } else {
        loop {
            let best = last.iter().min_by(|a, b| a.bic.total_cmp(&b.bic)).cloned();
            let step_tried = last
                .iter()
                .map(|f| tried(f, cur.bic - f.bic, pays(&cur, f)))
                .collect();
            let from = names_of(&cur);
            let Some(best) = best.filter(|b| pays(&cur, b)) else {
                path.push(Step {
                    action: "add".into(),
                    from,
                    tried: step_tried,
                    chosen: None,
                    note: "the best candidate does not pay on BIC and on the held-out speeds"
                        .into(),
                });
                break;
            };
            let added = *best.names.last().expect("one effect added");
            path.push(Step {
                action: "add".into(),
                from,
                tried: step_tried,
                chosen: Some(added.to_string()),
                note: format!(
                    "ΔBIC {:.1}; held-out χ² {:.1} → {:.1}",
                    cur.bic - best.bic,
                    cur.chi2_held,
                    best.chi2_held
                ),
            });
            cur = best;
            if within_noise(cur.chi2_fit, cur.n_fit) || cur.names.len() >= MAX_EFFECTS {
                path.push(Step {
                    action: "add".into(),
                    from: names_of(&cur),
                    tried: vec![],
                    chosen: None,
                    note: if cur.names.len() >= MAX_EFFECTS {
                        format!("at most {MAX_EFFECTS} effects")
                    } else {
                        "the model is within the noise: nothing more to add".into()
                    },
                });
                last = vec![];
                break;
            }
            // Next step: the other effects that paid on their own against the base model
            // (ΔBIC > 10), each refitted jointly with the chosen ones, from the chosen fit plus
            // its own single fit and from a global calibration.
            let mut next = vec![];
            for s in singles {
                let other = s.names[0];
                if cur.names.contains(&other) || base.bic - s.bic <= 10.0 {
                    continue;
                }
                let mut names = cur.names.clone();
                names.push(other);
                ctx.bar.inc_length(1);
                let warm = [cur.x.clone(), s.x.clone()].concat();
                next.push(ctx.fit(names, cur.flexible || s.flexible, Some(warm), 1)?);
            }
            fitted.extend(next.iter().cloned());
            last = next;
            if last.is_empty() {
                break;
            }
        }
    }
    let add_tests: Vec<(&'static str, Fitted, Fitted)> = last
        .iter()
        .map(|f| (*f.names.last().expect("one added"), f.clone(), cur.clone()))
        .collect();
    if cur.names.is_empty() {
        return Ok(Selection {
            chosen: vec![],
            model: cur,
            path,
            fitted,
            tests: add_tests,
        });
    }
    let before = cur.names.len();
    let (cur, drops) = backward(ctx, base, cur, &mut path, &mut fitted)?;
    // Largest first: by the BIC cost of removing each effect from the final model.
    let cost: Vec<f64> = drops.iter().map(|f| f.bic - cur.bic).collect();
    let mut order: Vec<usize> = (0..cur.names.len()).collect();
    order.sort_by(|a, b| cost[*b].total_cmp(&cost[*a]));
    let mut model = cur.clone();
    model.names = order.iter().map(|&i| cur.names[i]).collect();
    model.x = order
        .iter()
        .flat_map(|&i| slice(&cur.names, cur.flexible, &cur.x, i))
        .collect();
    let mut tests: Vec<(&'static str, Fitted, Fitted)> = order
        .iter()
        .map(|&i| (cur.names[i], cur.clone(), drops[i].clone()))
        .collect();
    // The last forward step's candidates were tried against this model only if the backward
    // check kept it whole.
    if model.names.len() == before {
        tests.extend(add_tests);
    }
    Ok(Selection {
        chosen: model.names.clone(),
        model,
        path,
        fitted,
        tests,
    })
}

/// The model `cur` without its effect `w`: the base model, or a warm refit of the others.
fn without(ctx: &Ctx, base: &Fitted, cur: &Fitted, w: usize) -> Result<Fitted, Error> {
    let names: Vec<&'static str> = (0..cur.names.len())
        .filter(|i| *i != w)
        .map(|i| cur.names[i])
        .collect();
    if names.is_empty() {
        return Ok(base.clone());
    }
    let warm: Vec<f64> = (0..cur.names.len())
        .filter(|i| *i != w)
        .flat_map(|i| slice(&cur.names, cur.flexible, &cur.x, i))
        .collect();
    // The form is kept only while the effect that has it is in.
    let flexible = cur.flexible && names.iter().any(|n| has_flexible_form(n));
    ctx.fit(names, flexible, Some(warm), 0)
}

/// The backward check: each chosen effect must still pay with the others in; while one does
/// not, the one whose removal costs least goes. Returns the final model and, per effect, the
/// model without it.
fn backward(
    ctx: &Ctx,
    base: &Fitted,
    mut cur: Fitted,
    path: &mut Vec<Step>,
    fitted: &mut Vec<Fitted>,
) -> Result<(Fitted, Vec<Fitted>), Error> {
    loop {
        let drops: Vec<Fitted> = (0..cur.names.len())
            .map(|w| without(ctx, base, &cur, w))
            .collect::<Result<_, Error>>()?;
        fitted.extend(drops.iter().filter(|f| !f.names.is_empty()).cloned());
        let step_tried = drops
            .iter()
            .map(|f| tried(f, f.bic - cur.bic, pays(f, &cur)))
            .collect();
        let weakest = (0..drops.len())
            .filter(|&w| !pays(&drops[w], &cur))
            .min_by(|&a, &b| drops[a].bic.total_cmp(&drops[b].bic));
        match weakest {
            Some(w) if cur.names.len() > 1 => {
                path.push(Step {
                    action: "drop".into(),
                    from: names_of(&cur),
                    tried: step_tried,
                    chosen: Some(cur.names[w].to_string()),
                    note: "it no longer pays once the others are in".into(),
                });
                cur = drops[w].clone();
            }
            _ => {
                path.push(Step {
                    action: "drop".into(),
                    from: names_of(&cur),
                    tried: step_tried,
                    chosen: None,
                    note: if cur.names.len() > 1 {
                        "every chosen effect still pays with the others in".into()
                    } else {
                        "one effect: it paid against the base model".into()
                    },
                });
                return Ok((cur, drops));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with_starts(starts: &[f64]) -> Fitted {
        Fitted {
            names: vec![],
            x: vec![],
            chi2_fit: 0.0,
            n_fit: 0,
            bic: 0.0,
            chi2_held: 0.0,
            gap_fit: 0.0,
            gap_held: 0.0,
            evaluations: 0,
            wide: false,
            starts: starts.to_vec(),
            flexible: false,
            form: None,
        }
    }

    fn fitted(bic: f64, chi2_held: f64) -> Fitted {
        Fitted {
            bic,
            chi2_held,
            ..with_starts(&[])
        }
    }

    /// The flexible form needs ΔBIC > 2 *and* a held-out χ² lower by 30 % and by more than 10.
    #[test]
    fn the_flexible_form_must_predict_the_held_out_speeds() {
        let plain = fitted(300.0, 100.0);
        assert!(form_pays(&plain, &fitted(297.9, 69.0)));
        // Better on the fitted speeds alone (the q32 overfit: ΔBIC 41, held-out 250 → 246).
        assert!(!form_pays(&plain, &fitted(259.0, 98.0)));
        assert!(!form_pays(&plain, &fitted(298.1, 50.0)));
        assert!(!form_pays(&fitted(300.0, 20.0), &fitted(250.0, 11.0)));
        // The second-best start, wherever it came, against the best.
        assert!((disagreement(&[304.7, 212.3, 289.2]) - 76.9).abs() < 1e-9);
        assert_eq!(disagreement(&[221.5]), 0.0);
    }

    /// Convergence is judged on the best two starts, whatever order they came in; a start far
    /// above them does not count against it, one lone lower minimum does.
    #[test]
    fn converged_compares_the_best_two_starts() {
        assert_eq!(with_starts(&[221.5]).converged(), None);
        assert_eq!(with_starts(&[1725.0, 221.8, 221.5]).converged(), Some(true));
        assert_eq!(
            with_starts(&[1375.1, 1023.2, 1084.7]).converged(),
            Some(false)
        );
        // 1 + 0.1 % of 2000 = 3: 2002.9 agrees with 2000, 2003.1 does not.
        assert_eq!(with_starts(&[2000.0, 2002.9]).converged(), Some(true));
        assert_eq!(with_starts(&[2000.0, 2003.1]).converged(), Some(false));
    }
}
