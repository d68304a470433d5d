//! The objective of a tire design: one speed sweep (speeds in parallel) per load case reduced
//! to one number, the load cases weighted (unladen and laden, docs/model.md#payload), and every
//! constraint of the envelope assessed at the design's own equilibria and sweeps.
//! Pure: no budget, journal or threads here (the optimisation driver owns those).

use serde::{Deserialize, Serialize};

use crate::constraints::envelope::{assess, total_violation, CaseState, ConstraintValue};
use crate::constraints::{Constraints, LoadSet};
use crate::criteria::GammaRmsSettings;
use crate::design::{Design, DesignSpace, SeatValues};
use crate::error::InputError;
use crate::sim::SimParams;
use crate::tire::TireSet;
use crate::truck::Truck;
use crate::vehicle::{Payload, Vehicle};

/// One load case of a design problem: a payload in the travel position (docs/model.md#payload) and
/// its weight in the objective.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadCase {
    /// Name of the case in reports (`unladen`, `laden`...).
    pub name: String,
    /// Mass carried in the travel position (kg): the rated cube of docs/model.md#payload with this
    /// mass; 0 is the unladen truck.
    pub payload_kg: f64,
    /// Weight of the case in the objective; the objective is the weighted mean over the cases
    /// (weights divided by their sum).
    pub weight: f64,
}

impl LoadCase {
    /// The report's only case: the unladen truck.
    pub fn unladen() -> Self {
        LoadCase {
            name: "unladen".into(),
            payload_kg: 0.0,
            weight: 1.0,
        }
    }

    /// The payload of this case in the travel position; `None` when it carries nothing.
    pub fn payload(&self) -> Option<Payload> {
        (self.payload_kg > 0.0).then(|| Payload::travel(self.payload_kg))
    }
}

/// What is minimised.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObjectiveKind {
    /// Mean γRMS over the speeds: the report's global criterion [R §V-1-1].
    Mean,
    /// Highest γRMS over the speeds.
    Max,
    /// Weighted mean (one weight per speed, e.g. a site's speed distribution).
    Weighted(Vec<f64>),
    /// EN 13059 a_w at 10 km/h [R §V-3].
    En13059,
    /// The daily exposure A(8) of the problem's shift at the seat (m/s², docs/model.md#shift).
    #[serde(rename = "a8_ms2")]
    A8,
    /// The day's VDV of the problem's shift at the seat (m/s^1.75).
    #[serde(rename = "vdv_day_ms175")]
    VdvDay,
    /// Hours of the shift's mix until A(8) reaches the action value 0.5 m/s², maximised (the
    /// value minimised is its negative).
    #[serde(rename = "hours_to_action_h")]
    HoursToAction,
}

impl ObjectiveKind {
    /// Whether the objective is a shift's exposure (it needs `[problem.shift]`).
    pub fn is_shift(&self) -> bool {
        matches!(self, Self::A8 | Self::VdvDay | Self::HoursToAction)
    }

    /// The minimised value of a shift objective from a day (the hours to action negated).
    pub fn of_dose(&self, d: &crate::shift::ShiftDose) -> Result<f64, String> {
        match self {
            Self::A8 => Ok(d.a8_ms2),
            Self::VdvDay => Ok(d.vdv_day_ms175),
            Self::HoursToAction => d
                .hours_to_action_h
                .map(|h| -h)
                .ok_or_else(|| "the shift has no vibration: no hours to the action value".into()),
            _ => Err("not a shift objective".into()),
        }
    }

    /// The objective named `name` in a study file (`mean`, `max`, `weighted`, `en13059`, or a
    /// shift's `a8_ms2`, `vdv_day_ms175`, `hours_to_action_h`), with
    /// its per-speed `weights` for `weighted` only: one per speed of the sweep's `n_speeds`, each
    /// in its range in [`crate::limits`], not all zero.
    pub fn parse(name: &str, weights: Option<&[f64]>, n_speeds: usize) -> Result<Self, InputError> {
        match (name, weights) {
            ("mean", None) => Ok(Self::Mean),
            ("max", None) => Ok(Self::Max),
            ("en13059", None) => Ok(Self::En13059),
            ("a8_ms2", None) => Ok(Self::A8),
            ("vdv_day_ms175", None) => Ok(Self::VdvDay),
            ("hours_to_action_h", None) => Ok(Self::HoursToAction),
            ("weighted", Some(w)) => {
                if w.len() != n_speeds {
                    return Err(InputError::new(
                        "weights",
                        w.len(),
                        format!("one weight per speed: {n_speeds} expected"),
                    ));
                }
                for (i, &v) in w.iter().enumerate() {
                    crate::limits::OBJECTIVE_WEIGHT.check(&format!("weights[{i}]"), v)?;
                }
                if w.iter().sum::<f64>() <= 0.0 {
                    return Err(InputError::new(
                        "weights",
                        format!("{w:?}"),
                        "weights must be finite, >= 0 and not all zero",
                    ));
                }
                Ok(Self::Weighted(w.to_vec()))
            }
            ("weighted", None) => Err(InputError::new(
                "weights",
                "",
                "missing: the weighted objective needs one weight per speed",
            )),
            (_, Some(_)) => Err(InputError::new(
                "weights",
                "",
                "only with objective = \"weighted\"",
            )),
            (other, None) => Err(InputError::new(
                "objective",
                other,
                "unknown objective: expected mean, max, weighted, en13059, a8_ms2, vdv_day_ms175 or hours_to_action_h",
            )),
        }
    }
}

/// What a named objective of a multi-objective problem measures (comfort or stability, traded
/// against each other on a Pareto front).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Measure {
    /// Mean γRMS over the speeds of one load case's sweep [R §V-1-1] (m/s²).
    MeanGammaRms,
    /// Highest γRMS over the speeds of one load case's sweep (m/s²).
    MaxGammaRms,
    /// EN 13059 a_w at 10 km/h of one load case [R §V-3] (m/s²).
    En13059Aw,
    /// Lateral tip angle laden raised (rated load at 3.0 m, docs/model.md#stability) (degrees).
    LateralTipDeg,
    /// Forward tip angle laden raised (rated load at 3.0 m, docs/model.md#stability) (degrees).
    ForwardTipDeg,
    /// The problem's shift: daily exposure A(8) at the seat (m/s², docs/model.md#shift).
    A8Ms2,
    /// The problem's shift: the day's VDV at the seat (m/s^1.75).
    VdvDayMs175,
    /// The problem's shift: hours until A(8) reaches the action value (h).
    HoursToActionH,
}

impl Measure {
    /// Every measure by its study-file name.
    pub const ALL: [(&'static str, Measure); 8] = [
        ("mean_gamma_rms", Measure::MeanGammaRms),
        ("max_gamma_rms", Measure::MaxGammaRms),
        ("en13059_aw", Measure::En13059Aw),
        ("lateral_tip_deg", Measure::LateralTipDeg),
        ("forward_tip_deg", Measure::ForwardTipDeg),
        ("a8_ms2", Measure::A8Ms2),
        ("vdv_day_ms175", Measure::VdvDayMs175),
        ("hours_to_action_h", Measure::HoursToActionH),
    ];

    /// Whether the measure belongs to one load case (the tip angles are the laden-raised
    /// case's by definition; a shift's segments carry their own payloads).
    pub fn has_load_case(self) -> bool {
        !matches!(
            self,
            Measure::LateralTipDeg
                | Measure::ForwardTipDeg
                | Measure::A8Ms2
                | Measure::VdvDayMs175
                | Measure::HoursToActionH
        )
    }

    /// Whether the measure is a shift's (it needs `[problem.shift]`).
    pub fn is_shift(self) -> bool {
        matches!(
            self,
            Measure::A8Ms2 | Measure::VdvDayMs175 | Measure::HoursToActionH
        )
    }

    /// The natural sense: comfort and dose are minimised, stability and hours maximised.
    pub fn natural_sense(self) -> Sense {
        match self {
            Measure::LateralTipDeg | Measure::ForwardTipDeg | Measure::HoursToActionH => Sense::Max,
            _ => Sense::Min,
        }
    }
}

/// Whether an objective is minimised or maximised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sense {
    /// The objective is minimised.
    Min,
    /// The objective is maximised.
    Max,
}

impl Sense {
    /// The value as minimised (a maximised objective negated).
    pub fn minimised(self, v: f64) -> f64 {
        match self {
            Sense::Min => v,
            Sense::Max => -v,
        }
    }
}

/// One objective of a multi-objective problem (validated: the load case exists when the
/// measure has one).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NamedObjective {
    /// The objective's name in reports and on the Pareto front.
    pub name: String,
    /// What it measures.
    pub measure: Measure,
    /// Name of the load case (of [`Problem::load_cases`]) it is measured on.
    pub load_case: Option<String>,
    /// Whether it is minimised or maximised (by default the measure's natural sense).
    pub sense: Sense,
    /// The hypervolume reference coordinate given by the study file (else the documented
    /// rule applies: the reference truck's value, 10 % worse).
    pub reference: Option<f64>,
}

/// What the sweeps of [`Problem::evaluate`] already measured for one load case.
#[derive(Debug, Clone, Default)]
struct CaseStats {
    mean: Option<f64>,
    max: Option<f64>,
    aw: Option<f64>,
}

/// A design problem: everything needed to score a normalised design (the problem of one run
/// of an optimisation study; the Python `Problem` wraps it, [`crate::app::problem`]).
///
/// ```
/// use tirelab::app::{problem, Front};
///
/// # let dir = tempfile::tempdir().unwrap();
/// # let study = dir.path().join("lin.toml");
/// // One design variable: the linear stiffness of both axles, 5000..7000 N/cm, on the
/// // pneumatic set's shapes and damping (1600 N s/m).
/// std::fs::write(&study, r#"
/// schema_version = 1
/// name = "lin"
/// kind = "optimise"
/// [problem]
/// tire = "pneumatic"
/// [problem.design]
/// family = "linear"
/// c1_n_per_cm = [5000, 7000]
/// [problem.constraints]
/// min_stiffness_n_per_cm = 1000
/// [[runs]]
/// name = "r"
/// optimiser = "random"
/// seed = 1
/// budget = 10
/// "#).unwrap();
/// let p = problem::load(&problem::ProblemRequest::new(Front::Cli, &study)).unwrap().problem;
/// assert_eq!(p.space.variables.len(), 1);
/// // x = 0.5 is c1 = 6000 N/cm front and rear: mean γRMS 2.373 m/s² in the independent
/// // reference (docs/model.md#reference-figures).
/// let ev = p.evaluate(&[0.5]);
/// let mean = ev.mean_gamma_rms_ms2.unwrap();
/// assert!((mean - 2.373).abs() < 0.01 * 2.373, "{mean}");
/// assert_eq!(ev.violation, 0.0);
/// ```
#[derive(Debug, Clone)]
pub struct Problem {
    /// The truck whose tires are designed (unladen; the load cases add their payloads).
    pub vehicle: Vehicle,
    /// The base tire set: its shape factors and shock advances are kept [R §V: "the shape
    /// factors were always considered as constant"]; laws and dampings come from the design.
    pub base: TireSet,
    /// The design space: which law coefficients and dampings vary, within which bounds.
    pub space: DesignSpace,
    /// The feasibility envelope every design is held to (docs/model.md#payload,
    /// docs/model.md#stability).
    pub constraints: Constraints,
    /// The speeds of each load case's sweep (km/h).
    pub speeds_kmh: Vec<f64>,
    /// What the single objective reduces each sweep to.
    pub objective: ObjectiveKind,
    /// The load cases the objective weights (default: the unladen truck alone).
    pub load_cases: Vec<LoadCase>,
    /// Integrator and sampling settings of every run.
    pub sim: SimParams,
    /// γRMS low-pass and window settings.
    pub gamma: GammaRmsSettings,
    /// Model extensions of the truck the design is optimised for (a model file's effects).
    pub effects: crate::effects::Effects,
    /// The objectives of a multi-objective problem (empty: the single weighted `objective`).
    pub objectives: Vec<NamedObjective>,
    /// Uncertain conditions with their fixed sample (the same for every design); with
    /// `robust_objective` the objective is their statistic, otherwise they only feed the report
    /// (how a nominal optimum fares under them).
    pub robust: Option<crate::robust::Robust>,
    /// Whether the objective is the robust statistic over `robust`'s sample (true) or the nominal
    /// value (false).
    pub robust_objective: bool,
    /// The driver's day (`[problem.shift]`) the exposure objectives and measures are taken on
    /// (docs/model.md#shift).
    pub shift: Option<crate::shift::Shift>,
}

/// The score of one design.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// `None` when the simulation failed (an infinite cost).
    pub objective: Option<f64>,
    /// γRMS per speed of the first load case.
    pub gamma_rms_ms2: Vec<f64>,
    /// Mean γRMS of the first load case.
    pub mean_gamma_rms_ms2: Option<f64>,
    /// Why the design could not be scored (the simulation error), when it failed.
    pub failed: Option<String>,
    /// Mean γRMS of each load case, in order.
    pub case_mean_gamma_rms_ms2: Vec<f64>,
    /// Every constraint, assessed at the design's own equilibria and sweeps.
    pub constraints: Vec<ConstraintValue>,
    /// Total violation (0 = feasible) and the violated constraints.
    pub violation: f64,
    /// Names of the constraints the design violates, empty when it is feasible.
    pub violated: Vec<String>,
    /// The value of each named objective ([`Problem::objectives`], in order; as measured, not
    /// negated); empty for a single-objective problem.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub objectives: Vec<f64>,
    /// The robust figures when the objective is robust (the objective is their statistic).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robust: Option<crate::robust::RobustStats>,
    /// The design's day on the problem's shift, when an objective needs it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shift: Option<ShiftFigures>,
}

/// The headline figures of a design's day (docs/model.md#shift).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ShiftFigures {
    /// Daily exposure A(8) at the seat (m/s²).
    pub a8_ms2: f64,
    /// The day's VDV at the seat (m/s^1.75).
    pub vdv_day_ms175: f64,
    /// Hours until A(8) reaches the action value (`None`: never).
    pub hours_to_action_h: Option<f64>,
    /// Hours until A(8) reaches the limit value.
    pub hours_to_limit_h: Option<f64>,
}

impl From<&crate::shift::ShiftDose> for ShiftFigures {
    fn from(d: &crate::shift::ShiftDose) -> Self {
        ShiftFigures {
            a8_ms2: d.a8_ms2,
            vdv_day_ms175: d.vdv_day_ms175,
            hours_to_action_h: d.hours_to_action_h,
            hours_to_limit_h: d.hours_to_limit_h,
        }
    }
}

impl Problem {
    /// The tire set of a design.
    pub fn tires(&self, d: &Design) -> TireSet {
        let mut t = self.base.clone();
        t.front.law = d.front_law();
        t.rear.law = d.rear_law();
        t.front.damping_n_s_per_m = d.front_damping_n_s_per_m;
        t.rear.damping_n_s_per_m = d.rear_damping_n_s_per_m;
        t
    }

    /// The unladen truck of a design: the problem's vehicle and effects on the design's tires.
    pub fn truck(&self, d: &Design) -> Truck {
        Truck {
            vehicle: self.vehicle.clone(),
            tires: self.tires(d),
            effects: self.effects.clone(),
        }
    }

    /// The truck of a design carrying a payload in the travel position.
    pub fn truck_with(&self, d: &Design, payload: Option<Payload>) -> Truck {
        let mut t = self.truck(d);
        t.vehicle = t.vehicle.with_payload(payload);
        t
    }

    /// Payloads of the laden static cases of the constraints (every load case with a payload,
    /// then the rated load when a capacity is set and no load case carries it).
    pub fn laden_payloads(&self) -> Vec<f64> {
        laden_payloads(&self.load_cases, self.constraints.capacity.is_some())
    }

    /// The design's own wheel loads (most loaded wheel per axle) for the convex rows.
    pub fn own_loads(&self, d: &Design) -> Result<LoadSet, String> {
        let axle = |payload_kg: f64| -> Result<[f64; 2], String> {
            let p = (payload_kg > 0.0).then(|| Payload::travel(payload_kg));
            self.truck_with(d, p)
                .equilibrium()
                .map(|eq| LoadSet::axle_max(eq.wheel_loads_n))
                .map_err(|e| format!("no static equilibrium with {payload_kg} kg: {e}"))
        };
        let laden = if self.constraints.laden.is_empty() {
            vec![]
        } else {
            self.laden_payloads()
                .into_iter()
                .map(axle)
                .collect::<Result<_, _>>()?
        };
        Ok(LoadSet {
            unladen: axle(0.0)?,
            laden,
            rated: match self.constraints.capacity {
                Some(_) => Some(axle(Payload::RATED_KG)?),
                None => None,
            },
        })
    }

    /// Score a (projected) normalised design: the weighted objective over the load cases and
    /// every constraint at the design's own equilibria and sweeps.
    pub fn evaluate(&self, x: &[f64]) -> Evaluation {
        let design = self.space.decode(x);
        let fail = |e: String| Evaluation {
            objective: None,
            failed: Some(e),
            ..Default::default()
        };
        let mut states = vec![];
        let mut objective = 0.0;
        let mut first: Option<(Vec<f64>, Option<f64>)> = None;
        let mut means = vec![];
        let mut stats = vec![];
        for case in &self.load_cases {
            let truck = self.truck_with(&design, case.payload());
            let (obj, g, mean, eq, max_d, air, peak) = if self.objective == ObjectiveKind::En13059 {
                match truck
                    .equilibrium()
                    .and_then(|eq| truck.en13059(&eq, &self.sim).map(|w| (eq, w)))
                {
                    Ok((eq, w)) => (w.aw_ms2, vec![], None, eq, None, None, None),
                    Err(e) => return fail(format!("load case {}: {e}", case.name)),
                }
            } else {
                match truck.sweep(&self.speeds_kmh, &self.sim, &self.gamma) {
                    Ok(s) => {
                        // A shift objective is taken on the shift below; the sweeps still
                        // feed the envelope's constraints.
                        let obj = if self.objective.is_shift() {
                            0.0
                        } else {
                            self.sweep_objective(&s)
                        };
                        let fold = |f: &dyn Fn(&crate::truck::SweepPoint) -> [f64; 4]| {
                            s.runs.iter().map(f).fold([f64::NEG_INFINITY; 4], |a, b| {
                                [0, 1, 2, 3].map(|i| a[i].max(b[i]))
                            })
                        };
                        let max_d = fold(&|r| r.max_deflection_m);
                        let air = s
                            .runs
                            .iter()
                            .all(|r| r.air_time_s.is_some())
                            .then(|| fold(&|r| r.air_time_s.unwrap_or_default()));
                        let peak = s
                            .runs
                            .iter()
                            .all(|r| r.peak_force_n.is_some())
                            .then(|| fold(&|r| r.peak_force_n.unwrap_or_default()));
                        (
                            obj,
                            s.gamma_rms_ms2,
                            Some(s.mean_gamma_rms_ms2),
                            s.equilibrium,
                            Some(max_d),
                            air,
                            peak,
                        )
                    }
                    Err(e) => return fail(format!("load case {}: {e}", case.name)),
                }
            };
            objective += case.weight * obj;
            stats.push(match (&self.objective, mean) {
                (ObjectiveKind::En13059, _) => CaseStats {
                    aw: Some(obj),
                    ..Default::default()
                },
                (_, Some(m)) => CaseStats {
                    mean: Some(m),
                    max: g.iter().cloned().reduce(f64::max),
                    aw: None,
                },
                _ => CaseStats::default(),
            });
            means.push(mean.unwrap_or(f64::NAN));
            if first.is_none() {
                first = Some((g, mean));
            }
            states.push(CaseState {
                name: case.name.clone(),
                payload_kg: case.payload_kg,
                static_deflection_m: eq.deflections_m,
                max_deflection_m: max_d,
                air_time_s: air,
                static_load_n: eq.wheel_loads_n,
                peak_force_n: peak,
            });
        }
        let dose =
            if self.objective.is_shift() || self.objectives.iter().any(|o| o.measure.is_shift()) {
                match self.shift_dose(&self.truck(&design), &design.seat) {
                    Ok(d) => Some(d),
                    Err(e) => return fail(e),
                }
            } else {
                None
            };
        let objectives = if self.objectives.is_empty() {
            vec![]
        } else {
            match self.values(&self.truck(&design), &design.seat, &stats, dose.as_ref()) {
                Ok(v) => v,
                Err(e) => return fail(e),
            }
        };
        let constraints = self.assess(&design, states);
        let (violation, violated) = total_violation(&constraints);
        let (g, mean) = first.unwrap_or_default();
        let nominal = match &dose {
            Some(d) if self.objective.is_shift() => match self.objective.of_dose(d) {
                Ok(v) => v,
                Err(e) => return fail(e),
            },
            _ => objective / self.load_cases.iter().map(|c| c.weight).sum::<f64>(),
        };
        let (objective, robust) = match (&self.robust, self.robust_objective) {
            (Some(r), true) => match self.robust_stats(&design, nominal) {
                Ok(st) => (r.objective(&st), Some(st)),
                Err(e) => return fail(e),
            },
            _ => (nominal, None),
        };
        Evaluation {
            objective: Some(objective),
            robust,
            gamma_rms_ms2: g,
            mean_gamma_rms_ms2: mean,
            failed: None,
            case_mean_gamma_rms_ms2: means,
            constraints,
            violation,
            violated,
            objectives,
            shift: dose.as_ref().map(ShiftFigures::from),
        }
    }

    /// The day of `truck` (unladen: the segments add their payloads) on the problem's shift,
    /// its seat given the design's `seat` values.
    pub fn shift_dose(
        &self,
        truck: &Truck,
        seat: &SeatValues,
    ) -> Result<crate::shift::ShiftDose, String> {
        let shift = self
            .shift
            .as_ref()
            .ok_or("the problem has no [problem.shift] table")?;
        let own;
        let shift = if seat.is_empty() {
            shift
        } else {
            own = crate::shift::Shift {
                seat: self.seat(seat)?,
                ..shift.clone()
            };
            &own
        };
        shift
            .evaluate(truck, &self.sim)
            .map_err(|e| format!("shift: {e}"))
    }

    /// The shift's seat with a design's seat values (the seat a design exports).
    pub fn seat(&self, seat: &SeatValues) -> Result<crate::seat::Seat, String> {
        let shift = self
            .shift
            .as_ref()
            .ok_or("the problem has no [problem.shift] table")?;
        seat.apply(&shift.seat).map_err(|e| e.to_string())
    }

    /// The objective of the design under each of the robust sample's conditions (in order),
    /// with their mean and quantile; `nominal` is the design's own objective. The conditions
    /// are simulated in parallel and collected in order (same bytes at any thread count).
    pub fn robust_stats(
        &self,
        design: &Design,
        nominal: f64,
    ) -> Result<crate::robust::RobustStats, String> {
        use rayon::prelude::*;
        let Some(r) = &self.robust else {
            return Err("the problem has no [problem.robust] conditions".into());
        };
        let values = r
            .conditions
            .par_iter()
            .enumerate()
            .map(|(i, c)| {
                let d = c.apply(design);
                let at = |payload: Option<Payload>| {
                    self.single_objective(&self.truck_with(&d, payload), &d.seat)
                        .map_err(|e| format!("robust condition {i}: {e}"))
                };
                match c.payload_kg {
                    // A shift's segments carry their own payloads.
                    _ if self.objective.is_shift() => at(None),
                    Some(kg) => at((kg > 0.0).then(|| Payload::travel(kg))),
                    None => {
                        let mut sum = 0.0;
                        for case in &self.load_cases {
                            sum += case.weight * at(case.payload())?;
                        }
                        Ok(sum / self.load_cases.iter().map(|c| c.weight).sum::<f64>())
                    }
                }
            })
            .collect::<Result<Vec<f64>, String>>()?;
        Ok(r.stats(nominal, values))
    }

    /// The problem's objective kind on one truck (no constraints).
    fn single_objective(&self, truck: &Truck, seat: &SeatValues) -> Result<f64, String> {
        if self.objective.is_shift() {
            return self.objective.of_dose(&self.shift_dose(truck, seat)?);
        }
        if self.objective == ObjectiveKind::En13059 {
            let eq = truck.equilibrium().map_err(|e| e.to_string())?;
            return truck
                .en13059(&eq, &self.sim)
                .map(|w| w.aw_ms2)
                .map_err(|e| e.to_string());
        }
        let s = truck
            .sweep(&self.speeds_kmh, &self.sim, &self.gamma)
            .map_err(|e| e.to_string())?;
        Ok(self.sweep_objective(&s))
    }

    /// The objective of a sweep (mean, max or weighted γRMS); the EN 13059 objective is a
    /// separate run, handled by the callers before they sweep.
    fn sweep_objective(&self, s: &crate::truck::SweepResult) -> f64 {
        match &self.objective {
            ObjectiveKind::Mean => s.mean_gamma_rms_ms2,
            ObjectiveKind::Max => s.max_gamma_rms_ms2,
            ObjectiveKind::Weighted(w) => {
                s.gamma_rms_ms2
                    .iter()
                    .zip(w)
                    .map(|(a, b)| a * b)
                    .sum::<f64>()
                    / w.iter().sum::<f64>()
            }
            ObjectiveKind::En13059 => unreachable!("the EN 13059 objective does not sweep"),
            ObjectiveKind::A8 | ObjectiveKind::VdvDay | ObjectiveKind::HoursToAction => {
                unreachable!("a shift objective is taken on the shift, not on a sweep")
            }
        }
    }

    /// The named objectives of a truck (unladen vehicle; each load case's payload is added
    /// here), e.g. the reference truck's, which the hypervolume's reference point is built
    /// from. Simulates whatever it needs.
    pub fn objective_values(&self, truck: &Truck) -> Result<Vec<f64>, String> {
        self.values(truck, &SeatValues::default(), &[], None)
    }

    /// The named objectives, reusing what `stats` (per load case, in order) already measured.
    fn values(
        &self,
        truck: &Truck,
        seat: &SeatValues,
        stats: &[CaseStats],
        dose: Option<&crate::shift::ShiftDose>,
    ) -> Result<Vec<f64>, String> {
        let mut raised: Option<crate::statics::StabilityCase> = None;
        let mut own_dose: Option<crate::shift::ShiftDose> = None;
        let mut out = Vec::with_capacity(self.objectives.len());
        for o in &self.objectives {
            let v = if o.measure.is_shift() {
                let d = match dose {
                    Some(d) => d,
                    None => {
                        if own_dose.is_none() {
                            own_dose = Some(
                                self.shift_dose(truck, seat)
                                    .map_err(|e| format!("objective {}: {e}", o.name))?,
                            );
                        }
                        own_dose.as_ref().expect("computed above")
                    }
                };
                match o.measure {
                    Measure::A8Ms2 => d.a8_ms2,
                    Measure::VdvDayMs175 => d.vdv_day_ms175,
                    _ => d.hours_to_action_h.ok_or_else(|| {
                        format!(
                            "objective {}: no vibration, no hours to the action value",
                            o.name
                        )
                    })?,
                }
            } else if o.measure.has_load_case() {
                let name = o.load_case.as_deref().unwrap_or_default();
                let i = self
                    .load_cases
                    .iter()
                    .position(|c| c.name == name)
                    .ok_or_else(|| format!("objective {}: no load case {name}", o.name))?;
                let case = &self.load_cases[i];
                let st = stats.get(i).cloned().unwrap_or_default();
                let mut t = truck.clone();
                t.vehicle = t.vehicle.with_payload(case.payload());
                let known = match o.measure {
                    Measure::MeanGammaRms => st.mean,
                    Measure::MaxGammaRms => st.max,
                    _ => st.aw,
                };
                match known {
                    Some(v) => v,
                    None if o.measure == Measure::En13059Aw => t
                        .equilibrium()
                        .and_then(|eq| t.en13059(&eq, &self.sim))
                        .map(|w| w.aw_ms2)
                        .map_err(|e| format!("objective {} ({}): {e}", o.name, case.name))?,
                    None => {
                        let s = t
                            .sweep(&self.speeds_kmh, &self.sim, &self.gamma)
                            .map_err(|e| format!("objective {} ({}): {e}", o.name, case.name))?;
                        if o.measure == Measure::MeanGammaRms {
                            s.mean_gamma_rms_ms2
                        } else {
                            s.max_gamma_rms_ms2
                        }
                    }
                }
            } else {
                if raised.is_none() {
                    let tires = crate::statics::static_tires(&truck.tires, &truck.effects)
                        .map_err(|e| format!("objective {}: {e}", o.name))?;
                    let s = crate::statics::stability(
                        &truck.vehicle,
                        &tires,
                        Payload::RATED_KG,
                        crate::statics::DEFAULT_LIFT_M,
                    )
                    .map_err(|e| format!("objective {}: {e}", o.name))?;
                    raised =
                        Some(s.case("laden-raised").cloned().ok_or_else(|| {
                            format!("objective {}: no laden-raised case", o.name)
                        })?);
                }
                let c = raised.as_ref().expect("computed above");
                match o.measure {
                    Measure::LateralTipDeg => c.lateral_tip_deg,
                    _ => c
                        .forward_tip_deg
                        .ok_or_else(|| format!("objective {}: no forward tip angle", o.name))?,
                }
            };
            if !v.is_finite() {
                return Err(format!("objective {}: not finite ({v})", o.name));
            }
            out.push(v);
        }
        Ok(out)
    }

    /// The stability table of a design (docs/model.md#stability): unladen, and the rated load in
    /// travel and raised by [`crate::statics::DEFAULT_LIFT_M`].
    pub fn stability(&self, design: &Design) -> Result<crate::statics::Stability, crate::Error> {
        let tires = crate::statics::static_tires(&self.tires(design), &self.effects)?;
        crate::statics::stability(
            &self.vehicle,
            &tires,
            Payload::RATED_KG,
            crate::statics::DEFAULT_LIFT_M,
        )
    }

    fn raised_stability(
        &self,
        design: &Design,
    ) -> Result<crate::statics::StabilityCase, crate::Error> {
        let s = self.stability(design)?;
        s.case("laden-raised").cloned().ok_or_else(|| {
            crate::error::InputError::new("stability", "", "no laden-raised case").into()
        })
    }

    /// Every constraint of the design given its load cases' states (the unladen and laden
    /// static cases that are not load cases are solved here).
    pub fn assess(&self, design: &Design, mut states: Vec<CaseState>) -> Vec<ConstraintValue> {
        let statics = |payload_kg: f64, name: &str| -> Option<CaseState> {
            let p = (payload_kg > 0.0).then(|| Payload::travel(payload_kg));
            self.truck_with(design, p)
                .equilibrium()
                .ok()
                .map(|eq| CaseState {
                    name: name.into(),
                    payload_kg,
                    static_deflection_m: eq.deflections_m,
                    max_deflection_m: None,
                    air_time_s: None,
                    static_load_n: eq.wheel_loads_n,
                    peak_force_n: None,
                })
        };
        if !states.iter().any(|s| s.payload_kg == 0.0) {
            states.extend(statics(0.0, "unladen"));
        }
        let mut missing = vec![];
        if !self.constraints.laden.is_empty() {
            for p in self.laden_payloads() {
                if !states.iter().any(|s| s.payload_kg == p) {
                    match statics(p, "rated") {
                        Some(s) => states.push(s),
                        None => missing.push(p),
                    }
                }
            }
        }
        let rated = self.constraints.capacity.as_ref().map(|_| {
            self.truck_with(design, Some(Payload::travel(Payload::RATED_KG)))
                .equilibrium()
                .map(|eq| LoadSet::axle_max(eq.wheel_loads_n))
                .map_err(|e| e.to_string())
        });
        let mut out = assess(&self.constraints, design, &states, rated);
        if let Some([lat, fwd]) = self.constraints.tip_floor_deg {
            match self.raised_stability(design) {
                Ok(c) => {
                    out.push(ConstraintValue::lower(
                        "lateral_tip_laden_raised",
                        c.lateral_tip_deg,
                        lat,
                        lat.max(1.0),
                    ));
                    out.push(ConstraintValue::lower(
                        "forward_tip_laden_raised",
                        c.forward_tip_deg.unwrap_or(0.0),
                        fwd,
                        fwd.max(1.0),
                    ));
                }
                Err(_) => out.push(ConstraintValue::lower(
                    "lateral_tip_laden_raised",
                    f64::NEG_INFINITY,
                    lat,
                    lat.max(1.0),
                )),
            }
        }
        for p in missing {
            // No static equilibrium at this payload: the tire bottoms out (docs/model.md#payload).
            out.push(ConstraintValue::upper(
                format!("static_equilibrium_{p}_kg"),
                f64::INFINITY,
                0.0,
            ));
        }
        out
    }
}

/// Payloads of the laden static cases: every load case with a payload, then the rated load
/// when `capacity` is set and no load case carries it.
pub fn laden_payloads(cases: &[LoadCase], capacity: bool) -> Vec<f64> {
    let mut p: Vec<f64> = cases
        .iter()
        .filter(|c| c.payload_kg > 0.0)
        .map(|c| c.payload_kg)
        .collect();
    if capacity && !p.contains(&Payload::RATED_KG) {
        p.push(Payload::RATED_KG);
    }
    p
}
