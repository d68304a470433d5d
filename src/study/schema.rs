//! The raw serde schema of a study file (TOML). Every table denies unknown keys; values are
//! checked when the raw study is validated into a [`super::Study`].

use serde::{Deserialize, Serialize};

/// The study file schema version this build reads.
pub const SCHEMA_VERSION: u32 = 1;

#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawStudy {
    pub schema_version: u32,
    pub name: String,
    /// `parametric` (the only kind of this version).
    pub kind: String,
    #[serde(default)]
    pub description: String,
    /// The configuration every variant starts from.
    #[serde(default)]
    pub base: RawConfig,
    pub variants: Vec<RawConfig>,
    #[serde(default)]
    pub figures: Vec<RawFigure>,
    #[serde(default)]
    pub statements: Vec<RawStatement>,
}

/// A configuration or a variant's overrides. Front/rear keys override one axle; the plain keys
/// both. A variant starts from the base and applies its own keys on top.
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawConfig {
    /// Variant name (required for variants, not allowed in the base).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// A model file (a truck with model extensions, as `tirelab discrepancy` writes it),
    /// relative to the study file; replaces `vehicle` and `tire`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model: Option<String>,
    /// `fd20` or a vehicle TOML file (relative to the study file).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vehicle: Option<String>,
    /// A built-in tire set or a tire-set TOML file (relative to the study file).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tire: Option<String>,
    /// `start:stop:step` or a list of speeds (km/h).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speeds_kmh: Option<toml::Value>,
    /// Payload on the forks (kg), carried in travel (docs/model.md#payload): the vehicle file's
    /// `[payload]` geometry, else the 1 m cube 0.95 m ahead of the front axle; 0 unloads the truck.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub payload_kg: Option<f64>,
    /// Load law of both axles: a named law (`"p1"`..`"q4"`) or a coefficient table with unit
    /// keys (`{ c1_n_per_cm = 6000 }`, or SI `c1_n_per_m`...).
    pub law: Option<toml::Value>,
    pub front_law: Option<toml::Value>,
    pub rear_law: Option<toml::Value>,
    /// Linear law F = k z, k in N/cm (the report's unit).
    pub stiffness_n_per_cm: Option<f64>,
    pub front_stiffness_n_per_cm: Option<f64>,
    pub rear_stiffness_n_per_cm: Option<f64>,
    /// Viscous damping (N s/m).
    pub damping_n_s_per_m: Option<f64>,
    pub front_damping_n_s_per_m: Option<f64>,
    pub rear_damping_n_s_per_m: Option<f64>,
    /// Shock advance Δ (m).
    pub shock_advance_m: Option<f64>,
    pub front_shock_advance_m: Option<f64>,
    pub rear_shock_advance_m: Option<f64>,
    /// Shape factors (ascending powers a0..a5).
    pub front_upper_shape: Option<Vec<f64>>,
    pub front_lower_shape: Option<Vec<f64>>,
    pub rear_upper_shape: Option<Vec<f64>>,
    pub rear_lower_shape: Option<Vec<f64>>,
}

/// A figure of the report.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawFigure {
    /// Identifier, e.g. the report's figure number `V-1`.
    pub id: String,
    pub title: String,
    /// `gamma_vs_speed`, `mean_gamma`, `deflection`, `en13059` or `load_curves`.
    pub kind: String,
    /// Variants shown (default: all).
    pub variants: Option<Vec<String>>,
    /// For `load_curves`: deflection range of the plot (cm, default 4).
    pub max_deflection_cm: Option<f64>,
}

/// A statement of the report, checked against the results.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawStatement {
    /// What the report says.
    pub text: String,
    /// Where it says it (section).
    pub source: String,
    pub check: CheckSpec,
}

/// How a statement is checked.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum CheckSpec {
    /// Mean γRMS strictly increases along `variants`.
    MeanIncreasing { variants: Vec<String> },
    /// The critical speed (speed of the highest γRMS) does not decrease along `variants`.
    CriticalSpeedNondecreasing { variants: Vec<String> },
    /// The spread (max − min) of the mean γRMS over `group` is smaller than over `than`.
    SpreadSmaller {
        group: Vec<String>,
        than: Vec<String>,
    },
    /// Every mean γRMS of `group` is below every mean of `than`.
    AllBelow {
        group: Vec<String>,
        than: Vec<String>,
    },
    /// γRMS decreases along `variants` at every speed.
    PointwiseDecreasing { variants: Vec<String> },
    /// `variant`'s mean is lower than each mean of `group` by more than `margin` (fraction),
    /// while the means of `group` lie within `spread` (fraction of their mean) of each other.
    OutlierLow {
        variant: String,
        group: Vec<String>,
        margin: f64,
        spread: f64,
    },
    /// Over all runs of `variants`, the ranges of the max / min dynamic deflection of the front
    /// and rear tires match the given ranges (cm) within `tolerance_cm`.
    DeflectionRange {
        variants: Vec<String>,
        front_max_cm: [f64; 2],
        rear_max_cm: [f64; 2],
        front_min_cm: [f64; 2],
        rear_min_cm: [f64; 2],
        tolerance_cm: f64,
    },
    /// The variant with the lowest mean γRMS is not the one with the lowest EN 13059 a_w.
    BestDiffers { variants: Vec<String> },
    /// max/min over `variants` of γRMS at `speed_kmh` is at least `at_least`.
    RatioAtSpeed {
        variants: Vec<String>,
        speed_kmh: f64,
        at_least: f64,
    },
    /// max/min over `variants` of the EN 13059 a_w is at least `at_least`.
    En13059Ratio {
        variants: Vec<String>,
        at_least: f64,
    },
    /// Each variant's critical speed lies in `[low_kmh, high_kmh]`.
    CriticalSpeedBetween {
        variants: Vec<String>,
        low_kmh: f64,
        high_kmh: f64,
    },
    /// γRMS(numerator) / γRMS(denominator) at `speed_kmh` (or, without a speed, at the
    /// numerator's critical speed) lies in `[low, high]`.
    RatioBetween {
        numerator: String,
        denominator: String,
        speed_kmh: Option<f64>,
        low: f64,
        high: f64,
    },
}

impl CheckSpec {
    /// Every variant name the check refers to.
    pub fn variant_names(&self) -> Vec<&String> {
        match self {
            CheckSpec::MeanIncreasing { variants }
            | CheckSpec::CriticalSpeedNondecreasing { variants }
            | CheckSpec::PointwiseDecreasing { variants }
            | CheckSpec::DeflectionRange { variants, .. }
            | CheckSpec::BestDiffers { variants }
            | CheckSpec::RatioAtSpeed { variants, .. }
            | CheckSpec::En13059Ratio { variants, .. } => variants.iter().collect(),
            CheckSpec::SpreadSmaller { group, than } | CheckSpec::AllBelow { group, than } => {
                group.iter().chain(than).collect()
            }
            CheckSpec::OutlierLow { variant, group, .. } => {
                std::iter::once(variant).chain(group).collect()
            }
            CheckSpec::CriticalSpeedBetween { variants, .. } => variants.iter().collect(),
            CheckSpec::RatioBetween {
                numerator,
                denominator,
                ..
            } => vec![numerator, denominator],
        }
    }
}
