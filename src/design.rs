//! The design space of a tire optimisation: which physical quantities vary, their units and
//! bounds, and the one map between the optimisers' normalised vector `x ∈ [0, 1]ⁿ` and physical
//! tire laws (this module owns it; nothing else converts).
//!
//! Per axle the load law is `F(z) = c1 z + c2 z² + c3 z³` with z in cm and F in N (the report's
//! form), and a viscous damping C in N s/m. A design may also set seat parameters
//! ([`SeatParameter`], docs/model.md#seat), so that a driver's-day study tunes the tires and the
//! seat together; they enter no tire constraint.

use serde::{Deserialize, Serialize};

use crate::error::{require_finite, InputError};
use crate::limits::{
    fmt_num, Limit, DAMPING_N_S_PER_M, LAW_C1_N_PER_CM, LAW_C2_N_PER_CM2, LAW_C3_N_PER_CM3,
    SPLIT_RATIO,
};
use crate::seat::{Seat, SeatParameter};
use crate::tire::LoadLaw;

/// Polynomial family of the load law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// c1 only.
    Linear,
    /// c1, c2.
    Quadratic,
    /// c1, c2, c3.
    Cubic,
}

impl Family {
    /// Highest power of z in the law: 1, 2 or 3 coefficients per axle.
    pub fn degree(self) -> usize {
        match self {
            Family::Linear => 1,
            Family::Quadratic => 2,
            Family::Cubic => 3,
        }
    }
}

/// Front/rear relation [R §V-1-2].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Split {
    /// The same law and damping front and rear.
    Same,
    /// Independent front and rear laws and dampings.
    Independent,
    /// Rear law = front law × one split-ratio variable (the dampings stay the same).
    Ratio,
}

/// A bound `[lo, hi]` or a fixed value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Range {
    /// The quantity varies between two bounds (`lo < hi`): it becomes a design variable.
    Free {
        /// Lower bound, in the quantity's unit.
        lo: f64,
        /// Upper bound, in the quantity's unit.
        hi: f64,
    },
    /// The quantity is held at this value (also `[x, x]` in a study file).
    Fixed(f64),
}

impl Range {
    /// From a TOML value: a number (fixed) or `[lo, hi]`.
    pub fn from_toml(v: &toml::Value, field: &str) -> Result<Range, InputError> {
        let num = |x: &toml::Value, f: &str| -> Result<f64, InputError> {
            match x {
                toml::Value::Float(v) => require_finite(f, *v),
                toml::Value::Integer(i) => Ok(*i as f64),
                other => Err(InputError::new(f, other, "not a number")),
            }
        };
        match v {
            toml::Value::Array(a) if a.len() == 2 => {
                let lo = num(&a[0], field)?;
                let hi = num(&a[1], field)?;
                if lo > hi {
                    return Err(InputError::new(
                        field,
                        format!("[{lo}, {hi}]"),
                        "lower bound > upper bound",
                    ));
                }
                if lo == hi {
                    return Ok(Range::Fixed(lo));
                }
                Ok(Range::Free { lo, hi })
            }
            toml::Value::Array(a) => Err(InputError::new(
                field,
                format!("{} values", a.len()),
                "bounds are [lower, upper]",
            )),
            other => Ok(Range::Fixed(num(other, field)?)),
        }
    }
}

/// The physical quantity a variable sets: the code reads a variable by this, never by its
/// display name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Coefficient `c{index + 1}` of the front law (both laws unless the split is
    /// `independent`), or of the rear law.
    Coefficient {
        /// The rear law's (`independent` split only).
        rear: bool,
        /// 0, 1, 2 for c1, c2, c3.
        index: usize,
    },
    /// The front (or both axles') viscous damping, or the rear's.
    Damping {
        /// The rear axle's (`independent` split only).
        rear: bool,
    },
    /// Rear law = front law × this (`ratio` split).
    SplitRatio,
    /// A parameter of the shift's seat.
    Seat(SeatParameter),
}

/// One variable of the normalised vector.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Variable {
    /// Display name: the coefficient or damping, prefixed `front ` / `rear ` unless the split is
    /// `same` (`c1`, `front c2`, `rear damping`, `split ratio`...).
    pub name: String,
    /// Unit of the bounds: `N/cm`, `N/cm²`, `N/cm³`, `N s/m`, or `rear/front` for the split ratio.
    pub unit: &'static str,
    /// Physical value at x = 0, in `unit`.
    pub lo: f64,
    /// Physical value at x = 1, in `unit`.
    pub hi: f64,
    /// What it sets.
    #[serde(skip)]
    pub quantity: Quantity,
}

/// Where a physical quantity comes from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Source {
    /// Normalised variable index.
    Var(usize),
    /// A value held constant, in the quantity's unit.
    Fixed(f64),
}

/// The design space, validated.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignSpace {
    /// The law's polynomial family.
    pub family: Family,
    /// How the rear axle relates to the front.
    pub split: Split,
    /// Front law coefficients (N/cm, N/cm², N/cm³) and damping (N s/m).
    pub front: [Source; 4],
    /// Rear: in `Ratio` mode the rear law is front × ratio and these are unused for c1..c3.
    pub rear: [Source; 4],
    /// The split ratio (Ratio mode).
    pub ratio: Option<Source>,
    /// The seat parameters a design sets, in [`SeatParameter::ALL`]'s order (none: the shift's
    /// seat as it is).
    pub seat: Vec<(SeatParameter, Source)>,
    /// The free variables, in the order of the normalised vector x: x_i = 0 is `lo`, 1 is `hi`.
    pub variables: Vec<Variable>,
}

/// Raw bounds of a design space (study file `design` table).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawDesign {
    /// Polynomial family of the laws; required.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub family: Option<Family>,
    /// Front/rear relation; `same` when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub split: Option<Split>,
    /// Bounds `[lo, hi]` or a fixed value for each coefficient (report units) and the damping.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub c1_n_per_cm: Option<toml::Value>,
    /// Bounds or fixed value of c2 (N/cm²); quadratic and cubic families only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub c2_n_per_cm2: Option<toml::Value>,
    /// Bounds or fixed value of c3 (N/cm³); cubic family only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub c3_n_per_cm3: Option<toml::Value>,
    /// Bounds or fixed value of the damping C (N s/m); 1600 N s/m (the pneumatic value of App. 6,
    /// docs/model.md#tire-data) when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damping_n_s_per_m: Option<toml::Value>,
    /// Rear bounds in `independent` mode (default: the front ones).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rear_c1_n_per_cm: Option<toml::Value>,
    /// Rear c2 bounds (N/cm²) in `independent` mode; default: the front ones.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rear_c2_n_per_cm2: Option<toml::Value>,
    /// Rear c3 bounds (N/cm³) in `independent` mode; default: the front ones.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rear_c3_n_per_cm3: Option<toml::Value>,
    /// Rear damping bounds (N s/m) in `independent` mode; default: the front ones.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rear_damping_n_s_per_m: Option<toml::Value>,
    /// `ratio` mode: bounds of rear/front.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub split_ratio: Option<toml::Value>,
    /// Bounds (or fixed values) of the shift seat's parameters: the `[design.seat]` table.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seat: Option<RawSeatDesign>,
}

/// One optional value per seat parameter ([`SeatParameter`]); its fields are the
/// `[design.seat]` keys ([`SeatParameter::key`]). [`RawSeatDesign`] holds a study's bounds as
/// written, [`SeatValues`] the values a design sets.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PerSeatParameter<T> {
    /// Suspension spring (N/m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub suspension_stiffness_n_per_m: Option<T>,
    /// Suspension damper (N s/m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub suspension_damping_n_s_per_m: Option<T>,
    /// Suspension free travel each way (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub suspension_travel_m: Option<T>,
    /// Cushion spring (N/m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cushion_stiffness_n_per_m: Option<T>,
    /// Cushion damper (N s/m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cushion_damping_n_s_per_m: Option<T>,
}

impl<T> Default for PerSeatParameter<T> {
    fn default() -> Self {
        PerSeatParameter {
            suspension_stiffness_n_per_m: None,
            suspension_damping_n_s_per_m: None,
            suspension_travel_m: None,
            cushion_stiffness_n_per_m: None,
            cushion_damping_n_s_per_m: None,
        }
    }
}

impl<T> PerSeatParameter<T> {
    /// The field of one parameter.
    pub fn field(&self, p: SeatParameter) -> &Option<T> {
        match p {
            SeatParameter::SuspensionStiffness => &self.suspension_stiffness_n_per_m,
            SeatParameter::SuspensionDamping => &self.suspension_damping_n_s_per_m,
            SeatParameter::SuspensionTravel => &self.suspension_travel_m,
            SeatParameter::CushionStiffness => &self.cushion_stiffness_n_per_m,
            SeatParameter::CushionDamping => &self.cushion_damping_n_s_per_m,
        }
    }

    fn field_mut(&mut self, p: SeatParameter) -> &mut Option<T> {
        match p {
            SeatParameter::SuspensionStiffness => &mut self.suspension_stiffness_n_per_m,
            SeatParameter::SuspensionDamping => &mut self.suspension_damping_n_s_per_m,
            SeatParameter::SuspensionTravel => &mut self.suspension_travel_m,
            SeatParameter::CushionStiffness => &mut self.cushion_stiffness_n_per_m,
            SeatParameter::CushionDamping => &mut self.cushion_damping_n_s_per_m,
        }
    }

    /// No parameter given.
    pub fn is_empty(&self) -> bool {
        SeatParameter::ALL.iter().all(|p| self.field(*p).is_none())
    }
}

/// Bounds `[lo, hi]` or a fixed value of each seat parameter a design sets. Each needs a seat
/// that has it (a suspension seat has all five, a cushion the last two).
pub type RawSeatDesign = PerSeatParameter<toml::Value>;

impl RawSeatDesign {
    /// The bounds of one parameter, if given.
    pub fn get(&self, p: SeatParameter) -> Option<&toml::Value> {
        self.field(p).as_ref()
    }

    /// `self` with the keys of `over` replacing its own.
    fn merged(&self, over: &RawSeatDesign) -> RawSeatDesign {
        let mut out = self.clone();
        for p in SeatParameter::ALL {
            if let Some(v) = over.get(p) {
                *out.field_mut(p) = Some(v.clone());
            }
        }
        out
    }
}

/// The seat parameters a design sets (docs/model.md#seat), each `None` when the design leaves
/// the seat's own value.
pub type SeatValues = PerSeatParameter<f64>;

impl SeatValues {
    /// The value the design gives a parameter, if any.
    pub fn get(&self, p: SeatParameter) -> Option<f64> {
        *self.field(p)
    }

    /// `seat` with these values: an error naming the parameter when the seat lacks it or the
    /// value is out of its range ([`Seat::with`]).
    pub fn apply(&self, seat: &Seat) -> Result<Seat, InputError> {
        let mut out = seat.clone();
        for p in SeatParameter::ALL {
            if let Some(v) = self.get(p) {
                out = out.with(p, v)?;
            }
        }
        Ok(out)
    }
}

impl RawDesign {
    /// `self` with the keys of `over` replacing its own. A lower-degree family in `over` drops
    /// the base's higher coefficients (the base's quadratic bounds do not apply to a linear run).
    pub fn merged(&self, over: &RawDesign) -> RawDesign {
        let mut base = self.clone();
        if let Some(f) = over.family {
            if f.degree() < 2 {
                base.c2_n_per_cm2 = None;
                base.rear_c2_n_per_cm2 = None;
            }
            if f.degree() < 3 {
                base.c3_n_per_cm3 = None;
                base.rear_c3_n_per_cm3 = None;
            }
        }
        let this = &base;
        macro_rules! pick {
            ($($f:ident),*) => { RawDesign { $($f: over.$f.clone().or_else(|| this.$f.clone())),* } };
        }
        pick!(
            family,
            split,
            c1_n_per_cm,
            c2_n_per_cm2,
            c3_n_per_cm3,
            damping_n_s_per_m,
            rear_c1_n_per_cm,
            rear_c2_n_per_cm2,
            rear_c3_n_per_cm3,
            rear_damping_n_s_per_m,
            split_ratio,
            seat
        )
        .with_seat(match (&this.seat, &over.seat) {
            (Some(b), Some(o)) => Some(b.merged(o)),
            (b, o) => o.clone().or_else(|| b.clone()),
        })
    }

    fn with_seat(mut self, seat: Option<RawSeatDesign>) -> RawDesign {
        self.seat = seat;
        self
    }

    /// Check every bound against the physical range of its quantity ([`crate::limits`]) and build
    /// the design space: each `[lo, hi]` becomes a variable, each single value a fixed quantity.
    pub fn resolve(&self) -> Result<DesignSpace, InputError> {
        let family = self.family.ok_or_else(|| {
            InputError::new("design.family", "", "missing: linear, quadratic or cubic")
        })?;
        let split = self.split.unwrap_or(Split::Same);
        let mut vars = vec![];
        let mut take = |name: String,
                        unit: &'static str,
                        quantity: Quantity,
                        v: Option<&toml::Value>,
                        default: Option<f64>,
                        field: &str|
         -> Result<Source, InputError> {
            let r = match (v, default) {
                (Some(v), _) => {
                    let r = Range::from_toml(v, field)?;
                    // Bounds inside the physical range of the quantity [crate::limits].
                    let limit = match quantity {
                        Quantity::Seat(p) => p.limit(),
                        _ => limit_of(field),
                    };
                    match r {
                        Range::Fixed(x) => {
                            limit.check(field, x)?;
                        }
                        Range::Free { lo, hi } => {
                            limit.check(field, lo).map_err(|e| InputError {
                                value: format!("[{}, {}]", fmt_num(lo), fmt_num(hi)),
                                reason: format!("lower bound {}", e.reason),
                                ..e
                            })?;
                            limit.check(field, hi).map_err(|e| InputError {
                                value: format!("[{}, {}]", fmt_num(lo), fmt_num(hi)),
                                reason: format!("upper bound {}", e.reason),
                                ..e
                            })?;
                        }
                    }
                    r
                }
                (None, Some(d)) => Range::Fixed(d),
                (None, None) => {
                    return Err(InputError::new(
                        field,
                        "",
                        "missing: give bounds [lower, upper] or a fixed value",
                    ))
                }
            };
            Ok(match r {
                Range::Fixed(x) => Source::Fixed(x),
                Range::Free { lo, hi } => {
                    vars.push(Variable {
                        name,
                        unit,
                        lo,
                        hi,
                        quantity,
                    });
                    Source::Var(vars.len() - 1)
                }
            })
        };
        let deg = family.degree();
        let coef = |i: usize| -> (&'static str, &'static str) {
            [("c1", "N/cm"), ("c2", "N/cm²"), ("c3", "N/cm³")][i]
        };
        let front_vals = [&self.c1_n_per_cm, &self.c2_n_per_cm2, &self.c3_n_per_cm3];
        let front_fields = [
            "design.c1_n_per_cm",
            "design.c2_n_per_cm2",
            "design.c3_n_per_cm3",
        ];
        let prefix = if split == Split::Same { "" } else { "front " };
        let mut front = [Source::Fixed(0.0); 4];
        for i in 0..3 {
            if i < deg {
                let (n, u) = coef(i);
                front[i] = take(
                    format!("{prefix}{n}"),
                    u,
                    Quantity::Coefficient {
                        rear: false,
                        index: i,
                    },
                    front_vals[i].as_ref(),
                    None,
                    front_fields[i],
                )?;
            } else if front_vals[i].is_some() {
                return Err(InputError::new(
                    front_fields[i],
                    "",
                    format!("not used by the {family:?} family (remove it)"),
                ));
            }
        }
        front[3] = take(
            format!("{prefix}damping"),
            "N s/m",
            Quantity::Damping { rear: false },
            self.damping_n_s_per_m.as_ref(),
            Some(1600.0),
            "design.damping_n_s_per_m",
        )?;
        let mut rear = front;
        let mut ratio = None;
        match split {
            Split::Same => {}
            Split::Independent => {
                let rv = [
                    &self.rear_c1_n_per_cm,
                    &self.rear_c2_n_per_cm2,
                    &self.rear_c3_n_per_cm3,
                ];
                let rf = [
                    "design.rear_c1_n_per_cm",
                    "design.rear_c2_n_per_cm2",
                    "design.rear_c3_n_per_cm3",
                ];
                for i in 0..deg {
                    let (n, u) = coef(i);
                    let v = rv[i].as_ref().or(front_vals[i].as_ref());
                    let q = Quantity::Coefficient {
                        rear: true,
                        index: i,
                    };
                    rear[i] = take(format!("rear {n}"), u, q, v, None, rf[i])?;
                }
                let v = self
                    .rear_damping_n_s_per_m
                    .as_ref()
                    .or(self.damping_n_s_per_m.as_ref());
                rear[3] = take(
                    "rear damping".into(),
                    "N s/m",
                    Quantity::Damping { rear: true },
                    v,
                    Some(1600.0),
                    "design.rear_damping_n_s_per_m",
                )?;
            }
            Split::Ratio => {
                ratio = Some(take(
                    "split ratio".into(),
                    "rear/front",
                    Quantity::SplitRatio,
                    self.split_ratio.as_ref(),
                    None,
                    "design.split_ratio",
                )?);
            }
        }
        let mut seat = vec![];
        if let Some(raw) = &self.seat {
            for p in SeatParameter::ALL {
                if let Some(v) = raw.get(p) {
                    let field = format!("design.{}", p.name());
                    let s = take(
                        p.label().into(),
                        p.unit(),
                        Quantity::Seat(p),
                        Some(v),
                        None,
                        &field,
                    )?;
                    seat.push((p, s));
                }
            }
            if seat.is_empty() {
                return Err(InputError::new(
                    "design.seat",
                    "{}",
                    format!(
                        "an empty seat table: give bounds of {}",
                        SeatParameter::ALL.map(|p| p.key()).join(", ")
                    ),
                ));
            }
        }
        if split != Split::Independent {
            for (k, v) in [
                ("rear_c1_n_per_cm", &self.rear_c1_n_per_cm),
                ("rear_c2_n_per_cm2", &self.rear_c2_n_per_cm2),
                ("rear_c3_n_per_cm3", &self.rear_c3_n_per_cm3),
                ("rear_damping_n_s_per_m", &self.rear_damping_n_s_per_m),
            ] {
                if v.is_some() {
                    return Err(InputError::new(
                        format!("design.{k}"),
                        "",
                        "only with split = \"independent\"",
                    ));
                }
            }
        }
        if split != Split::Ratio && self.split_ratio.is_some() {
            return Err(InputError::new(
                "design.split_ratio",
                "",
                "only with split = \"ratio\"",
            ));
        }
        if let Some(Source::Fixed(r)) = ratio {
            if r <= 0.0 {
                return Err(InputError::new(
                    "design.split_ratio",
                    r,
                    "the split ratio must be > 0",
                ));
            }
        }
        if vars.is_empty() {
            return Err(InputError::new(
                "design",
                "",
                "empty design space: every variable is fixed",
            ));
        }
        for v in &vars {
            if matches!(v.quantity, Quantity::Damping { .. }) && v.lo < 0.0 {
                return Err(InputError::new(
                    format!("design ({})", v.name),
                    v.lo,
                    "damping must be >= 0",
                ));
            }
            if v.quantity == Quantity::SplitRatio && v.lo <= 0.0 {
                return Err(InputError::new(
                    "design.split_ratio",
                    v.lo,
                    "the split ratio must be > 0",
                ));
            }
        }
        Ok(DesignSpace {
            family,
            split,
            front,
            rear,
            ratio,
            seat,
            variables: vars,
        })
    }
}

/// The physical range of a design key (`design.c1_n_per_cm`, `design.rear_damping_n_s_per_m`...).
fn limit_of(field: &str) -> Limit {
    if field.contains("c1_") {
        LAW_C1_N_PER_CM
    } else if field.contains("c2_") {
        LAW_C2_N_PER_CM2
    } else if field.contains("c3_") {
        LAW_C3_N_PER_CM3
    } else if field.contains("damping") {
        DAMPING_N_S_PER_M
    } else {
        SPLIT_RATIO
    }
}

/// A decoded design: physical laws and dampings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Design {
    /// Front law coefficients in the report's units (N/cm, N/cm², N/cm³).
    pub front_cm: [f64; 3],
    /// Rear law coefficients in the report's units (N/cm, N/cm², N/cm³); in `ratio` mode the front
    /// ones times the split ratio.
    pub rear_cm: [f64; 3],
    /// Front viscous damping C (N s/m).
    pub front_damping_n_s_per_m: f64,
    /// Rear viscous damping C (N s/m).
    pub rear_damping_n_s_per_m: f64,
    /// The seat parameters it sets (none for a tire-only design).
    #[serde(default, skip_serializing_if = "SeatValues::is_empty")]
    pub seat: SeatValues,
}

impl Design {
    /// The front load law in SI (z in m), converted from `front_cm`.
    pub fn front_law(&self) -> LoadLaw {
        LoadLaw::from_cm(self.front_cm[0], self.front_cm[1], self.front_cm[2])
    }
    /// The rear load law in SI (z in m), converted from `rear_cm`.
    pub fn rear_law(&self) -> LoadLaw {
        LoadLaw::from_cm(self.rear_cm[0], self.rear_cm[1], self.rear_cm[2])
    }
}

impl DesignSpace {
    /// Number of free variables: the length of the normalised vector x.
    pub fn dim(&self) -> usize {
        self.variables.len()
    }

    fn value(&self, s: Source, x: &[f64]) -> f64 {
        match s {
            Source::Fixed(v) => v,
            Source::Var(i) => {
                let v = &self.variables[i];
                v.lo + x[i] * (v.hi - v.lo)
            }
        }
    }

    /// The split ratio of `x` (1 outside `ratio` mode).
    pub fn ratio_of(&self, x: &[f64]) -> f64 {
        self.ratio.map_or(1.0, |s| self.value(s, x))
    }

    /// Physical design of a normalised point.
    pub fn decode(&self, x: &[f64]) -> Design {
        let f = [0, 1, 2].map(|i| self.value(self.front[i], x));
        let r = match self.split {
            Split::Ratio => {
                let k = self.ratio_of(x);
                f.map(|c| c * k)
            }
            _ => [0, 1, 2].map(|i| self.value(self.rear[i], x)),
        };
        let mut seat = SeatValues::default();
        for &(p, s) in &self.seat {
            *seat.field_mut(p) = Some(self.value(s, x));
        }
        Design {
            front_cm: f,
            rear_cm: r,
            front_damping_n_s_per_m: self.value(self.front[3], x),
            rear_damping_n_s_per_m: self.value(self.rear[3], x),
            seat,
        }
    }

    /// Affine map of a coefficient of one axle: `(constant, gradient over x)`; for the rear in
    /// `ratio` mode at the given ratio.
    pub fn coefficient_map(&self, rear: bool, j: usize, ratio: f64) -> (f64, Vec<f64>) {
        let n = self.dim();
        let src = if rear && self.split != Split::Ratio {
            self.rear[j]
        } else {
            self.front[j]
        };
        let scale = if rear && self.split == Split::Ratio {
            ratio
        } else {
            1.0
        };
        let mut g = vec![0.0; n];
        let c = match src {
            Source::Fixed(v) => v * scale,
            Source::Var(i) => {
                let v = &self.variables[i];
                g[i] = (v.hi - v.lo) * scale;
                v.lo * scale
            }
        };
        (c, g)
    }

    /// Normalised point of physical values (for starting points), clamped to the box.
    pub fn normalise(&self, name: &str, value: f64) -> Option<(usize, f64)> {
        self.variables.iter().position(|v| v.name == name).map(|i| {
            let v = &self.variables[i];
            (i, ((value - v.lo) / (v.hi - v.lo)).clamp(0.0, 1.0))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn raw(text: &str) -> RawDesign {
        toml::from_str(text).unwrap()
    }

    #[test]
    fn decode_maps_the_box_and_the_split() {
        let d = raw("family = \"quadratic\"\nsplit = \"independent\"\nc1_n_per_cm = [4000, 8000]\nc2_n_per_cm2 = [-500, 500]\ndamping_n_s_per_m = 1600\nrear_c1_n_per_cm = [5000, 7000]")
            .resolve()
            .unwrap();
        assert_eq!(d.dim(), 4);
        let x = d.decode(&[0.5, 0.0, 1.0, 0.5]);
        assert_eq!(x.front_cm, [6000.0, -500.0, 0.0]);
        assert_eq!(x.rear_cm, [7000.0, 0.0, 0.0]);
        assert_eq!(x.front_damping_n_s_per_m, 1600.0);
        let r = raw("family = \"linear\"\nsplit = \"ratio\"\nc1_n_per_cm = [4000, 8000]\nsplit_ratio = [0.5, 1.5]").resolve().unwrap();
        let x = r.decode(&[0.5, 1.0]);
        assert_eq!(x.rear_cm[0], 9000.0);
    }

    /// Seat variables follow the tire variables in x, decode into the design's seat values, and
    /// change the seat they are applied to and nothing else.
    #[test]
    fn seat_variables_decode_into_the_seat() {
        let d = raw("family = \"linear\"\nc1_n_per_cm = [4000, 8000]\n[seat]\nsuspension_stiffness_n_per_m = [4000, 20000]\ncushion_damping_n_s_per_m = 500")
            .resolve()
            .unwrap();
        assert_eq!(d.dim(), 2);
        assert_eq!(
            d.variables[1].quantity,
            Quantity::Seat(SeatParameter::SuspensionStiffness)
        );
        assert_eq!(d.variables[1].unit, "N/m");
        let x = d.decode(&[0.5, 0.25]);
        assert_eq!(x.front_cm[0], 6000.0);
        assert_eq!(x.seat.suspension_stiffness_n_per_m, Some(8000.0));
        assert_eq!(x.seat.cushion_damping_n_s_per_m, Some(500.0));
        assert_eq!(x.seat.suspension_damping_n_s_per_m, None);
        let base = Seat::builtin("suspension").unwrap();
        let seat = x.seat.apply(&base).unwrap();
        assert_eq!(seat.get(SeatParameter::SuspensionStiffness), Some(8000.0));
        assert_eq!(seat.get(SeatParameter::CushionDamping), Some(500.0));
        assert_eq!(
            seat.get(SeatParameter::SuspensionTravel),
            base.get(SeatParameter::SuspensionTravel)
        );
        // A run's seat table overrides the problem's key by key.
        let over: RawDesign = raw("[seat]\nsuspension_stiffness_n_per_m = [5000, 6000]");
        let m = raw("family = \"linear\"\nc1_n_per_cm = [4000, 8000]\n[seat]\nsuspension_stiffness_n_per_m = [4000, 20000]\ncushion_damping_n_s_per_m = 500").merged(&over);
        let seat = m.seat.unwrap();
        assert_eq!(
            seat.cushion_damping_n_s_per_m,
            Some(toml::Value::Integer(500))
        );
        assert_eq!(
            seat.suspension_stiffness_n_per_m,
            Some(toml::Value::Array(vec![5000.into(), 6000.into()]))
        );
        // The seat is the only thing its variables change: a rigid seat has none of them.
        let e = x.seat.apply(&Seat::builtin("rigid").unwrap()).unwrap_err();
        assert_eq!(e.field, "seat.suspension_stiffness_n_per_m", "{e}");
        // A tire-only design serialises as before (no `seat` key).
        let plain = raw("family = \"linear\"\nc1_n_per_cm = [4000, 8000]")
            .resolve()
            .unwrap();
        let json = serde_json::to_string(&plain.decode(&[0.5])).unwrap();
        assert!(!json.contains("seat"), "{json}");
    }

    #[test]
    fn bad_seat_bounds_are_named() {
        let e = raw("family = \"linear\"\nc1_n_per_cm = [4000, 8000]\n[seat]\nsuspension_stiffness_n_per_m = [10, 20000]")
            .resolve()
            .unwrap_err();
        assert_eq!(e.field, "design.seat.suspension_stiffness_n_per_m", "{e}");
        assert!(e.to_string().contains("lower bound"), "{e}");
        let e = raw("family = \"linear\"\nc1_n_per_cm = [4000, 8000]\n[seat]")
            .resolve()
            .unwrap_err();
        assert_eq!(e.field, "design.seat", "{e}");
        let e = toml::from_str::<RawDesign>("family = \"linear\"\n[seat]\nspring = [1, 2]")
            .unwrap_err();
        assert!(e.to_string().contains("spring"), "{e}");
    }

    #[test]
    fn bad_spaces_are_named() {
        let e = raw("family = \"linear\"\nc1_n_per_cm = [8000, 4000]")
            .resolve()
            .unwrap_err();
        assert!(e.to_string().contains("lower bound > upper bound"), "{e}");
        let e = raw("family = \"linear\"\nc1_n_per_cm = 6000\ndamping_n_s_per_m = 1600")
            .resolve()
            .unwrap_err();
        assert!(e.to_string().contains("empty design space"), "{e}");
        let e = raw("family = \"linear\"\nc1_n_per_cm = [4000, 8000]\nc2_n_per_cm2 = [0, 1]")
            .resolve()
            .unwrap_err();
        assert!(e.to_string().contains("not used"), "{e}");
        let e = raw("family = \"linear\"\nc1_n_per_cm = [4000, 1e12]")
            .resolve()
            .unwrap_err();
        assert_eq!(e.field, "design.c1_n_per_cm");
        assert!(
            e.to_string().contains("upper bound must be in [100, 1e5]"),
            "{e}"
        );
        let e =
            raw("family = \"linear\"\nc1_n_per_cm = [4000, 8000]\ndamping_n_s_per_m = [0, 1e9]")
                .resolve()
                .unwrap_err();
        assert_eq!(e.field, "design.damping_n_s_per_m", "{e}");
        let e = raw("family = \"linear\"\nc1_n_per_cm = [4000, nan]")
            .resolve()
            .unwrap_err();
        assert!(e.to_string().contains("finite"), "{e}");
    }
}
