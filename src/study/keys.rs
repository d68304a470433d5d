//! Every key of a study file, parametric and optimisation, in one table ([`PARAMETRIC`],
//! [`OPTIMISE`]): its path, type, unit, default, accepted values and meaning.
//!
//! docs/reference/study-files.md is generated from these tables ([`markdown`]). The accepted
//! values are not restated here: a range is the [`crate::limits`] entry the validation checks
//! (printed with its name in `limits::ALL`), and a closed set of names is read from the code
//! that parses it (serde's own list of an enum's variants, [`crate::optimise::OPTIMISERS`],
//! [`crate::objective::Measure::ALL`], ...). The tests below keep three things equal: the
//! committed reference and the generated text; the keys here and the keys the serde schemas
//! accept (every table denies unknown keys, and serde's error lists the fields it knows); and
//! each documented range and the one the validation enforces at that key.

use serde::de::DeserializeOwned;

use crate::limits::{self, Limit};

/// One key of a study file.
#[derive(Debug, Clone, Copy)]
pub struct KeySpec {
    /// Dotted path from the file's root; `[]` marks an array of tables (`variants[].tire`).
    pub path: &'static str,
    /// The TOML type(s) accepted.
    pub ty: &'static str,
    /// Unit of the value ("" for none).
    pub unit: &'static str,
    /// What applies when the key is left out ("required" when it may not be).
    pub default: &'static str,
    /// The accepted values.
    pub range: Allowed,
    /// One line on what the key means.
    pub doc: &'static str,
}

/// The accepted values of a key.
#[derive(Debug, Clone, Copy)]
pub enum Allowed {
    /// Any value of the type (free text, a seed).
    Any,
    /// The range of a [`crate::limits`] entry (one of `limits::ALL`), as the validation checks it.
    Limit(Limit),
    /// A [`crate::limits`] entry converted to another unit (factor × the bounds), as the
    /// validation checks it (the SI law keys).
    Scaled(Limit, f64, &'static str),
    /// A closed set of names, read from the code that parses them.
    Names(fn() -> Vec<String>),
    /// A rule the validation checks that is not a plain range, in words.
    Rule(fn() -> String),
}

/// The names of a unit-variant enum as its serde derive spells them (its error on an unknown
/// variant lists every variant it accepts).
pub fn serde_names<T: DeserializeOwned>() -> Vec<String> {
    use serde::de::value::{Error, StrDeserializer};
    use serde::de::IntoDeserializer;
    let probe: StrDeserializer<'_, Error> = "zz-not-a-variant".into_deserializer();
    match T::deserialize(probe) {
        Ok(_) => vec![],
        Err(e) => backticked_after_expected(&e.to_string()),
    }
}

/// The names serde quotes after "expected" in its unknown-variant / unknown-field errors:
/// "expected one of `a`, `b`", "expected `a` or `b`", "expected `a`".
pub(crate) fn backticked_after_expected(msg: &str) -> Vec<String> {
    let Some((_, tail)) = msg.split_once("expected") else {
        return vec![];
    };
    tail.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

fn family() -> Vec<String> {
    serde_names::<crate::design::Family>()
}
fn split() -> Vec<String> {
    serde_names::<crate::design::Split>()
}
fn monotonicity() -> Vec<String> {
    serde_names::<crate::constraints::Monotonicity>()
}
fn sense() -> Vec<String> {
    serde_names::<crate::objective::Sense>()
}
fn objective_kind() -> Vec<String> {
    serde_names::<crate::objective::ObjectiveKind>()
}
fn check_kind() -> Vec<String> {
    // The check is an internally tagged enum: its variants are the values of `kind`.
    match crate::toml_util::parse::<super::CheckSpec>("kind = \"zz-not-a-kind\"") {
        Ok(_) => vec![],
        Err(e) => backticked_after_expected(&e.reason),
    }
}
fn measure() -> Vec<String> {
    crate::objective::Measure::ALL
        .iter()
        .map(|(n, _)| n.to_string())
        .collect()
}
fn optimiser() -> Vec<String> {
    crate::optimise::OPTIMISERS
        .iter()
        .map(|n| n.to_string())
        .collect()
}
fn figure_kind() -> Vec<String> {
    super::FigureKind::NAMES
        .iter()
        .map(|n| n.to_string())
        .collect()
}
fn kind_parametric() -> Vec<String> {
    vec!["parametric".into()]
}
fn kind_optimise() -> Vec<String> {
    vec!["optimise".into()]
}
fn kind_shift() -> Vec<String> {
    vec!["shift".into()]
}
fn floor_method() -> Vec<String> {
    serde_names::<crate::shift::FloorMethod>()
}
fn floor_class() -> Vec<String> {
    crate::floor::CLASSES
        .iter()
        .map(|(c, _)| c.to_string())
        .collect()
}
fn seat_rule() -> String {
    format!(
        "a built-in seat ({}) or a seat file, relative to the study file (docs/model.md#seat)",
        code_list(&crate::seat::BUILTIN_SEATS.map(String::from))
    )
}
fn floor_name_rule() -> String {
    "a name of the shift's `floors`".into()
}
fn floor_band_rule() -> String {
    "above `n_min_cycles_per_m`, and at least 10 harmonics (`length_m` × the band)".into()
}
fn hours_rule() -> String {
    "`hours` or `share`, not both; the segments add up to at most 24 h, and the crossings' records fit in their segment".into()
}
fn schema_version() -> Vec<String> {
    vec![super::SCHEMA_VERSION.to_string()]
}

fn name_rule() -> String {
    "letters, digits, `-`, `_`, `.`; unique (it names files and folders)".into()
}
fn variant_name_rule() -> String {
    "non-empty, unique among the variants".into()
}
fn tire_rule() -> String {
    format!(
        "{} or a tire-set TOML file (relative to the study file)",
        code_list(&crate::tire::BUILTIN_TIRE_SETS.map(String::from))
    )
}
fn vehicle_rule() -> String {
    "`fd20` or a vehicle TOML file (relative to the study file)".into()
}
fn file_rule() -> String {
    "a model file (relative to the study file), as `tirelab discrepancy` writes it".into()
}
fn law_rule() -> String {
    format!(
        "a named law ({}) or a coefficient table (the `law.*` keys below)",
        code_list(
            &crate::tire::named::named_law_names()
                .split(", ")
                .map(String::from)
                .collect::<Vec<_>>()
        )
    )
}
fn speeds_rule() -> String {
    format!(
        "each in {}; at most {} speeds, none twice",
        limit_text(&limits::SPEED_KMH),
        limits::fmt_num(limits::SPEED_COUNT.hi)
    )
}
fn payload_rule() -> String {
    format!(
        "[0, {}] kg (0 unloads the truck)",
        limits::fmt_num(crate::statics::MAX_PAYLOAD_KG)
    )
}
fn load_case_payload_rule() -> String {
    format!(
        "[0, {}] kg (twice the FD20's rated load)",
        limits::fmt_num(2.0 * crate::vehicle::Payload::RATED_KG)
    )
}
fn shape_rule() -> String {
    format!(
        "1 to {} coefficients, each in {}",
        crate::tire::contact::MAX_SHAPE_COEFFICIENTS,
        limit_text(&limits::SHAPE_COEFFICIENT)
    )
}
fn nonnegative() -> String {
    ">= 0".into()
}
fn weight_rule() -> String {
    ">= 0; not all zero".into()
}
fn finite() -> String {
    "a finite number".into()
}
fn tip_angle_rule() -> String {
    "[0, 90) degrees".into()
}
fn fraction_rule() -> String {
    "(0, 1]".into()
}
fn statistic_rule() -> String {
    "`mean` or `quantile`".into()
}
fn objectives_rule() -> String {
    format!("2 to {} objectives", crate::study::optimise::MAX_OBJECTIVES)
}
fn at_least_one() -> String {
    "at least one".into()
}
fn robust_payload_rule() -> String {
    format!(
        "`[lo, hi]`, lo <= hi, each in {}",
        limit_text(&limits::PAYLOAD_MASS_KG)
    )
}
fn variant_list_rule() -> String {
    "names of variants".into()
}
fn ordered_pair_rule() -> String {
    "`[lo, hi]` (cm)".into()
}

use Allowed::{Any, Limit as L, Names, Rule, Scaled};

const fn key(
    path: &'static str,
    ty: &'static str,
    unit: &'static str,
    default: &'static str,
    range: Allowed,
    doc: &'static str,
) -> KeySpec {
    KeySpec {
        path,
        ty,
        unit,
        default,
        range,
        doc,
    }
}

/// The keys of a parametric study (`kind = "parametric"`). A variant's keys (`variants[].*`)
/// are also the keys of `[base]` (except `name`): the base is what every variant starts from.
#[rustfmt::skip]
pub const PARAMETRIC: &[KeySpec] = &[
    key("schema_version", "integer", "", "required", Names(schema_version), "the study-file schema this tirelab reads"),
    key("name", "string", "", "required", Rule(name_rule), "the study's name: it names the output files"),
    key("kind", "string", "", "required", Names(kind_parametric), "the study kind"),
    key("description", "string", "", "\"\"", Any, "free text, copied into the report"),
    key("base", "table", "", "empty", Any, "the configuration every variant starts from (the `variants[].*` keys except `name`)"),
    key("variants", "array of tables", "", "required", Rule(at_least_one), "the configurations simulated, each a sweep over its speeds"),
    key("variants[].name", "string", "", "required", Rule(variant_name_rule), "the variant's name (not allowed in `[base]`)"),
    key("variants[].model", "string", "", "none", Rule(file_rule), "a truck with model extensions; replaces `vehicle` and `tire`"),
    key("variants[].vehicle", "string", "", "\"fd20\"", Rule(vehicle_rule), "the vehicle"),
    key("variants[].tire", "string", "", "\"pneumatic\"", Rule(tire_rule), "the tire set; a variant that names one does not inherit the base's tire overrides"),
    key("variants[].speeds_kmh", "string or array of numbers", "km/h", "\"2:15:1\"", Rule(speeds_rule), "the speeds of the sweep: `\"start:stop:step\"` or a list"),
    key("variants[].payload_kg", "number", "kg", "the vehicle file's payload (none on the FD20)", Rule(payload_rule), "payload on the forks in travel (docs/model.md#payload)"),
    key("variants[].law", "string or table", "", "the tire set's", Rule(law_rule), "load law of both axles"),
    key("variants[].front_law", "string or table", "", "the tire set's", Rule(law_rule), "load law of the front axle"),
    key("variants[].rear_law", "string or table", "", "the tire set's", Rule(law_rule), "load law of the rear axle"),
    key("variants[].law.c1_n_per_cm", "number", "N/cm", "required in the cm form", L(limits::LAW_C1_N_PER_CM), "linear coefficient of F(z) = c1 z + c2 z² + c3 z³, z in cm (the report's form); also in `front_law`, `rear_law`"),
    key("variants[].law.c2_n_per_cm2", "number", "N/cm²", "0", L(limits::LAW_C2_N_PER_CM2), "quadratic coefficient (cm form)"),
    key("variants[].law.c3_n_per_cm3", "number", "N/cm³", "0", L(limits::LAW_C3_N_PER_CM3), "cubic coefficient (cm form)"),
    key("variants[].law.c1_n_per_m", "number", "N/m", "required in the SI form", Scaled(limits::LAW_C1_N_PER_CM, 1e2, "N/m"), "linear coefficient, SI form (never mixed with the cm keys)"),
    key("variants[].law.c2_n_per_m2", "number", "N/m²", "0", Scaled(limits::LAW_C2_N_PER_CM2, 1e4, "N/m²"), "quadratic coefficient, SI form"),
    key("variants[].law.c3_n_per_m3", "number", "N/m³", "0", Scaled(limits::LAW_C3_N_PER_CM3, 1e6, "N/m³"), "cubic coefficient, SI form"),
    key("variants[].stiffness_n_per_cm", "number", "N/cm", "the tire set's law", L(limits::LAW_C1_N_PER_CM), "a linear law F = k z on both axles (conflicts with `law`)"),
    key("variants[].front_stiffness_n_per_cm", "number", "N/cm", "the tire set's law", L(limits::LAW_C1_N_PER_CM), "a linear law on the front axle (conflicts with `front_law`)"),
    key("variants[].rear_stiffness_n_per_cm", "number", "N/cm", "the tire set's law", L(limits::LAW_C1_N_PER_CM), "a linear law on the rear axle (conflicts with `rear_law`)"),
    key("variants[].damping_n_s_per_m", "number", "N s/m", "the tire set's", L(limits::DAMPING_N_S_PER_M), "viscous damping of both axles"),
    key("variants[].front_damping_n_s_per_m", "number", "N s/m", "the tire set's", L(limits::DAMPING_N_S_PER_M), "viscous damping of the front axle"),
    key("variants[].rear_damping_n_s_per_m", "number", "N s/m", "the tire set's", L(limits::DAMPING_N_S_PER_M), "viscous damping of the rear axle"),
    key("variants[].shock_advance_m", "number", "m", "the tire set's", L(limits::SHOCK_ADVANCE_M), "shock advance Δ of both axles (less than the radius)"),
    key("variants[].front_shock_advance_m", "number", "m", "the tire set's", L(limits::SHOCK_ADVANCE_M), "shock advance Δ of the front axle"),
    key("variants[].rear_shock_advance_m", "number", "m", "the tire set's", L(limits::SHOCK_ADVANCE_M), "shock advance Δ of the rear axle"),
    key("variants[].front_upper_shape", "array of numbers", "", "the tire set's", Rule(shape_rule), "front upper shape factor, ascending powers a0..a5"),
    key("variants[].front_lower_shape", "array of numbers", "", "the tire set's", Rule(shape_rule), "front lower shape factor, ascending powers a0..a5"),
    key("variants[].rear_upper_shape", "array of numbers", "", "the tire set's", Rule(shape_rule), "rear upper shape factor, ascending powers a0..a5"),
    key("variants[].rear_lower_shape", "array of numbers", "", "the tire set's", Rule(shape_rule), "rear lower shape factor, ascending powers a0..a5"),
    key("figures", "array of tables", "", "none", Any, "the report's figures, drawn from the results"),
    key("figures[].id", "string", "", "required", Any, "identifier, e.g. the report's figure number `V-1`"),
    key("figures[].title", "string", "", "required", Any, "the figure's title"),
    key("figures[].kind", "string", "", "required", Names(figure_kind), "what the figure shows"),
    key("figures[].variants", "array of strings", "", "every variant", Rule(variant_list_rule), "the variants shown"),
    key("figures[].max_deflection_cm", "number", "cm", "4", L(limits::PLOT_DEFLECTION_CM), "deflection range of a `load_curves` plot"),
    key("statements", "array of tables", "", "none", Any, "statements of the report, each checked against the results"),
    key("statements[].text", "string", "", "required", Any, "what the report says"),
    key("statements[].source", "string", "", "required", Any, "where it says it (section)"),
    key("statements[].check", "table", "", "required", Any, "how the statement is checked: a `kind` and its keys"),
    key("statements[].check.kind", "string", "", "required", Names(check_kind), "the check (see the table of check kinds)"),
    key("statements[].check.variants", "array of strings", "", "required", Rule(variant_list_rule), "the variants compared, in the order the check reads them"),
    key("statements[].check.group", "array of strings", "", "required", Rule(variant_list_rule), "the first group of variants"),
    key("statements[].check.than", "array of strings", "", "required", Rule(variant_list_rule), "the group `group` is compared with"),
    key("statements[].check.variant", "string", "", "required", Rule(variant_list_rule), "the one variant compared with `group`"),
    key("statements[].check.margin", "number", "fraction", "required", Rule(nonnegative), "how much lower than each of `group` the variant's mean is"),
    key("statements[].check.spread", "number", "fraction", "required", Rule(nonnegative), "how close the means of `group` are to each other (of their mean)"),
    key("statements[].check.front_max_cm", "array of 2 numbers", "cm", "required", Rule(ordered_pair_rule), "range of the front tires' largest dynamic deflection over the runs"),
    key("statements[].check.rear_max_cm", "array of 2 numbers", "cm", "required", Rule(ordered_pair_rule), "range of the rear tires' largest dynamic deflection"),
    key("statements[].check.front_min_cm", "array of 2 numbers", "cm", "required", Rule(ordered_pair_rule), "range of the front tires' smallest dynamic deflection"),
    key("statements[].check.rear_min_cm", "array of 2 numbers", "cm", "required", Rule(ordered_pair_rule), "range of the rear tires' smallest dynamic deflection"),
    key("statements[].check.tolerance_cm", "number", "cm", "required", Rule(nonnegative), "how far the measured ranges may lie from the given ones"),
    key("statements[].check.speed_kmh", "number", "km/h", "required (`ratio_between`: the numerator's critical speed)", L(limits::SPEED_KMH), "the speed the γRMS are compared at"),
    key("statements[].check.at_least", "number", "", "required", Rule(nonnegative), "the smallest max/min ratio that passes"),
    key("statements[].check.low_kmh", "number", "km/h", "required", Rule(ordered_low), "lowest critical speed that passes"),
    key("statements[].check.high_kmh", "number", "km/h", "required", Rule(ordered_high), "highest critical speed that passes"),
    key("statements[].check.numerator", "string", "", "required", Rule(variant_list_rule), "the variant whose γRMS is divided"),
    key("statements[].check.denominator", "string", "", "required", Rule(variant_list_rule), "the variant it is divided by"),
    key("statements[].check.low", "number", "", "required", Rule(ordered_low), "lowest ratio that passes"),
    key("statements[].check.high", "number", "", "required", Rule(ordered_high), "highest ratio that passes"),
];

fn ordered_low() -> String {
    "finite, <= the upper bound".into()
}
fn ordered_high() -> String {
    "finite, >= the lower bound".into()
}

/// What each kind of statement check asserts (`statements[].check.kind`); a test keeps the
/// kinds equal to the ones serde accepts.
#[rustfmt::skip]
pub const CHECK_KINDS: &[(&str, &str)] = &[
    ("mean_increasing", "the mean γRMS strictly increases along `variants`"),
    ("critical_speed_nondecreasing", "the critical speed (of the highest γRMS) does not decrease along `variants`"),
    ("spread_smaller", "the spread (max − min) of the mean γRMS over `group` is smaller than over `than`"),
    ("all_below", "every mean γRMS of `group` is below every mean of `than`"),
    ("pointwise_decreasing", "γRMS decreases along `variants` at every speed"),
    ("outlier_low", "`variant`'s mean is lower than each mean of `group` by more than `margin`, the means of `group` within `spread` of each other"),
    ("deflection_range", "the ranges of the largest / smallest dynamic deflections over the runs of `variants` match the given ones within `tolerance_cm`"),
    ("best_differs", "the variant of lowest mean γRMS is not the one of lowest EN 13059 a_w"),
    ("ratio_at_speed", "max/min over `variants` of the γRMS at `speed_kmh` is at least `at_least`"),
    ("en13059_ratio", "max/min over `variants` of the EN 13059 a_w is at least `at_least`"),
    ("critical_speed_between", "each variant's critical speed lies in [`low_kmh`, `high_kmh`]"),
    ("ratio_between", "γRMS(`numerator`) / γRMS(`denominator`) at `speed_kmh` (else at the numerator's critical speed) lies in [`low`, `high`]"),
];

/// The keys of an optimisation study (`kind = "optimise"`). A run's `design` and `constraints`
/// tables take the keys of `problem.design` and `problem.constraints` and override them for
/// that run.
#[rustfmt::skip]
pub const OPTIMISE: &[KeySpec] = &[
    key("schema_version", "integer", "", "required", Names(schema_version), "the study-file schema this tirelab reads"),
    key("name", "string", "", "required", Rule(name_rule), "the study's name: it names the output files"),
    key("kind", "string", "", "required", Names(kind_optimise), "the study kind"),
    key("description", "string", "", "\"\"", Any, "free text, copied into the report"),
    key("problem", "table", "", "required", Any, "the design problem every run solves"),
    key("problem.model", "string", "", "none", Rule(file_rule), "a truck with model extensions: its vehicle, tires (shape factors, shock advances) and effects are the problem's; replaces `vehicle` and `tire`"),
    key("problem.vehicle", "string", "", "\"fd20\"", Rule(vehicle_rule), "the vehicle"),
    key("problem.tire", "string", "", "\"pneumatic\"", Rule(tire_rule), "the base tire set: the designs keep its shape factors and shock advances"),
    key("problem.reference", "string", "", "the base tire set (or the model)", Rule(tire_rule), "the nominal truck the optimum is compared with; its equilibrium gives the design wheel loads"),
    key("problem.speeds_kmh", "string or array of numbers", "km/h", "\"2:15:1\"", Rule(speeds_rule), "the speeds of every sweep"),
    key("problem.objective", "string", "", "\"mean\"", Names(objective_kind), "the single objective: mean or max γRMS over the speeds, their weighted mean, the EN 13059 a_w, or the shift's A(8), daily VDV or hours to the action value (maximised; needs `problem.shift`)"),
    key("problem.weights", "array of numbers", "", "required with `objective = \"weighted\"`", L(limits::OBJECTIVE_WEIGHT), "one weight per speed (a site's speed distribution); not all zero"),
    key("problem.design", "table", "", "required (`family`, `c1_n_per_cm`)", Any, "the design space: which law coefficients and dampings vary, within which bounds"),
    key("problem.design.family", "string", "", "required", Names(family), "polynomial family of the load law: c1; c1, c2; c1, c2, c3"),
    key("problem.design.split", "string", "", "\"same\"", Names(split), "front/rear relation: one law; independent laws; rear = front × `split_ratio`"),
    key("problem.design.c1_n_per_cm", "`[lo, hi]` or number", "N/cm", "required", L(limits::LAW_C1_N_PER_CM), "bounds (or a fixed value) of the linear coefficient"),
    key("problem.design.c2_n_per_cm2", "`[lo, hi]` or number", "N/cm²", "required for `quadratic`, `cubic`", L(limits::LAW_C2_N_PER_CM2), "bounds of the quadratic coefficient (not allowed for `linear`)"),
    key("problem.design.c3_n_per_cm3", "`[lo, hi]` or number", "N/cm³", "required for `cubic`", L(limits::LAW_C3_N_PER_CM3), "bounds of the cubic coefficient (only for `cubic`)"),
    key("problem.design.damping_n_s_per_m", "`[lo, hi]` or number", "N s/m", "1600 (fixed)", L(limits::DAMPING_N_S_PER_M), "bounds of the viscous damping"),
    key("problem.design.rear_c1_n_per_cm", "`[lo, hi]` or number", "N/cm", "the front bounds", L(limits::LAW_C1_N_PER_CM), "rear bounds of c1 (only with `split = \"independent\"`)"),
    key("problem.design.rear_c2_n_per_cm2", "`[lo, hi]` or number", "N/cm²", "the front bounds", L(limits::LAW_C2_N_PER_CM2), "rear bounds of c2 (only with `split = \"independent\"`)"),
    key("problem.design.rear_c3_n_per_cm3", "`[lo, hi]` or number", "N/cm³", "the front bounds", L(limits::LAW_C3_N_PER_CM3), "rear bounds of c3 (only with `split = \"independent\"`)"),
    key("problem.design.rear_damping_n_s_per_m", "`[lo, hi]` or number", "N s/m", "the front bounds", L(limits::DAMPING_N_S_PER_M), "rear bounds of the damping (only with `split = \"independent\"`)"),
    key("problem.design.split_ratio", "`[lo, hi]` or number", "rear/front", "required with `split = \"ratio\"`", L(limits::SPLIT_RATIO), "bounds of the rear law as a multiple of the front law"),
    key("problem.design.seat", "table", "", "none (the shift's seat as it is)", Any, "seat parameters as design variables, tuned with the tires (needs `problem.shift` and a shift objective or measure; the seat must have each one); the optimum's seat is exported under `seats/`"),
    key("problem.design.seat.suspension_stiffness_n_per_m", "`[lo, hi]` or number", "N/m", "none", L(limits::SEAT_STIFFNESS_N_PER_M), "bounds of the suspension's spring (suspension seats)"),
    key("problem.design.seat.suspension_damping_n_s_per_m", "`[lo, hi]` or number", "N s/m", "none", L(limits::SEAT_DAMPING_N_S_PER_M), "bounds of the suspension's damper (suspension seats)"),
    key("problem.design.seat.suspension_travel_m", "`[lo, hi]` or number", "m", "none", L(limits::SEAT_TRAVEL_M), "bounds of the suspension's free travel each way (suspension seats)"),
    key("problem.design.seat.cushion_stiffness_n_per_m", "`[lo, hi]` or number", "N/m", "none", L(limits::SEAT_STIFFNESS_N_PER_M), "bounds of the cushion's spring (cushion and suspension seats)"),
    key("problem.design.seat.cushion_damping_n_s_per_m", "`[lo, hi]` or number", "N s/m", "none", L(limits::SEAT_DAMPING_N_S_PER_M), "bounds of the cushion's damper (cushion and suspension seats)"),
    key("problem.constraints", "table", "", "required (`min_stiffness_n_per_cm`)", Any, "what a design must satisfy to be buildable and safe"),
    key("problem.constraints.min_stiffness_n_per_cm", "number", "N/cm", "required", L(limits::CONSTRAINT_STIFFNESS_N_PER_CM), "stiffness floor k(z) >= k_min on [0, `stiffness_range_cm`], certified exactly"),
    key("problem.constraints.stiffness_range_cm", "number", "cm", "4", L(limits::STIFFNESS_RANGE_CM), "the working range of the stiffness certificate"),
    key("problem.constraints.max_static_deflection_cm", "number", "cm", "none", L(limits::STATIC_DEFLECTION_CM), "largest static deflection under the design wheel load"),
    key("problem.constraints.min_static_deflection_cm", "number", "cm", "none", L(limits::STATIC_DEFLECTION_CM), "smallest static deflection (<= `max_static_deflection_cm`)"),
    key("problem.constraints.stability_stiffness_n_per_cm", "number", "N/cm", "none", L(limits::CONSTRAINT_STIFFNESS_N_PER_CM), "stiffness floor on [0, δ_max] (needs `max_static_deflection_cm`): soft tires hurt stability"),
    key("problem.constraints.monotonicity", "string", "", "\"any\"", Names(monotonicity), "the stiffness decreasing (softening) or increasing (hardening) with deflection"),
    key("problem.constraints.design_load_n", "number", "N", "the most loaded wheel of each axle of the reference truck", L(limits::DESIGN_LOAD_N), "one design wheel load for both axles, e.g. the report's 8500 N static point"),
    key("problem.constraints.laden_max_static_deflection_cm", "number", "cm", "none", L(limits::STATIC_DEFLECTION_CM), "static deflection limit of every laden load case and of the rated load, at the design's own equilibrium (needs a laden case or `capacity_factor`)"),
    key("problem.constraints.capacity_factor", "number", "× the rated-load static wheel load", "none", L(limits::CAPACITY_FACTOR), "load capacity: the law carries this multiple within `capacity_deflection_cm` (the two go together)"),
    key("problem.constraints.capacity_deflection_cm", "number", "cm", "none", L(limits::STATIC_DEFLECTION_CM), "the deflection allowed at the capacity load"),
    key("problem.constraints.working_range_margin_cm", "number", "cm", "0", Rule(nonnegative), "k >= k_min up to the largest dynamic deflection of the design's own sweeps plus this margin"),
    key("problem.constraints.max_air_time_s", "number", "s", "none", Rule(nonnegative), "the longest time any wheel may spend in the air in one run"),
    key("problem.constraints.laden_max_air_time_s", "number", "s", "`max_air_time_s`", Rule(nonnegative), "the same for the laden load cases (needs `max_air_time_s`)"),
    key("problem.constraints.max_peak_force_factor", "number", "× the wheel's largest static load", "none", L(limits::PEAK_FORCE_FACTOR), "the largest contact force of each wheel in any run"),
    key("problem.constraints.min_lateral_tip_deg", "number", "degrees", "none", Rule(tip_angle_rule), "floor of the laden-raised lateral tip angle (docs/model.md#stability)"),
    key("problem.constraints.min_forward_tip_deg", "number", "degrees", "none", Rule(tip_angle_rule), "floor of the laden-raised forward tip angle (docs/model.md#stability)"),
    key("problem.constraints.tip_floor_fraction", "number", "of the reference truck's angles", "none", Rule(fraction_rule), "both tip floors as a fraction of the reference truck's (instead of the two angles)"),
    key("problem.load_cases", "array of tables", "", "one case, `unladen` (0 kg, weight 1)", Rule(at_least_one), "the load cases the objective weights (docs/model.md#payload)"),
    key("problem.load_cases[].name", "string", "", "required", Rule(name_rule), "the case's name, as objectives and reports name it"),
    key("problem.load_cases[].payload_kg", "number", "kg", "required", Rule(load_case_payload_rule), "payload in travel"),
    key("problem.load_cases[].weight", "number", "", "required", Rule(weight_rule), "the case's weight in the objective"),
    key("problem.objectives", "array of tables", "", "none (a single objective)", Rule(objectives_rule), "several objectives: a multi-objective problem whose Pareto front is reported"),
    key("problem.objectives[].name", "string", "", "required", Rule(name_rule), "the objective's name"),
    key("problem.objectives[].measure", "string", "", "required", Names(measure), "what it measures: comfort (γRMS, a_w) of one load case, a laden-raised tip angle, or the shift's A(8), daily VDV or hours to the action value"),
    key("problem.objectives[].load_case", "string", "", "the only load case (required with several)", Any, "the load case of a comfort measure (a `problem.load_cases` name); not allowed for the tip angles and the shift's measures"),
    key("problem.objectives[].sense", "string", "", "min for comfort and dose, max for the tip angles and the hours", Names(sense), "minimised or maximised"),
    key("problem.objectives[].reference", "number", "the measure's", "the reference truck's value, 10 % worse", Rule(finite), "hypervolume reference coordinate"),
    key("problem.robust", "table", "", "none", Any, "uncertain conditions whose fixed sample scores every design (single-objective only)"),
    key("problem.robust.samples", "integer", "conditions", "8", L(limits::ROBUST_SAMPLES), "size of the fixed sample"),
    key("problem.robust.seed", "integer", "", "1", Any, "seed of the sample"),
    key("problem.robust.stiffness_tolerance", "number", "fraction", "0", L(limits::ROBUST_TOLERANCE), "relative half-width of each axle's law factor (0.05: ±5 %)"),
    key("problem.robust.damping_tolerance", "number", "fraction", "0", L(limits::ROBUST_TOLERANCE), "relative half-width of each axle's damping factor"),
    key("problem.robust.payload_kg", "array of 2 numbers", "kg", "none (the load cases)", Rule(robust_payload_rule), "payload range in travel, uniform; replaces the load cases"),
    key("problem.robust.statistic", "string", "", "\"mean\"", Rule(statistic_rule), "what the robust objective takes of the sample"),
    key("problem.robust.quantile", "number", "", "0.9", L(limits::ROBUST_QUANTILE), "the quantile of `statistic = \"quantile\"`"),
    key("problem.shift", "table", "", "none", Any, "a driver's day, for the exposure objectives and measures: the keys of a shift study's `shift` (below)"),
    key("runs", "array of tables", "", "required", Rule(at_least_one), "the optimisation runs, each on the problem with its own overrides"),
    key("runs[].name", "string", "", "required", Rule(name_rule), "the run's name: it names its folder"),
    key("runs[].optimiser", "string", "", "required", Names(optimiser), "the method (nsga2 and parego need `problem.objectives`)"),
    key("runs[].seed", "integer", "", "required", Any, "the optimiser's seed: the same seed gives the same run"),
    key("runs[].budget", "integer", "evaluations", "required", L(limits::BUDGET), "evaluations of the run (each a speed sweep per load case)"),
    key("runs[].batch", "integer", "points", "2", L(limits::BATCH), "points evaluated in parallel per step"),
    key("runs[].population", "integer", "designs", "4 per design variable within 12..=40", L(limits::POPULATION), "NSGA-II's population (only for `nsga2`; at most the budget)"),
    key("runs[].robust_objective", "bool", "", "true", Any, "optimise the robust statistic (true) or the nominal objective (needs `[problem.robust]`)"),
    key("runs[].objective", "string", "", "`problem.objective`", Names(objective_kind), "the run's own single objective"),
    key("runs[].group", "string", "", "none", Rule(name_rule), "the run's front (multi-objective only; every run names one or none does)"),
    key("runs[].design", "table", "", "`problem.design`", Any, "`problem.design` keys overriding the problem's for this run"),
    key("runs[].constraints", "table", "", "`problem.constraints`", Any, "`problem.constraints` keys overriding the problem's for this run"),
];

/// The keys of a `[shift]` table under `$p` (`shift` in a shift study, `problem.shift` in an
/// optimisation study).
macro_rules! shift_keys {
    ($p:literal) => {
        [
            key($p, "table", "", "required", Any, "the driver's day (docs/model.md#shift)"),
            key(concat!($p, ".seat"), "string", "", "required", Rule(seat_rule), "the seat between the cab floor and the driver"),
            key(concat!($p, ".floor_method"), "string", "", "\"time\"", Names(floor_method), "the floor records: the time-domain reference, or the linearised periodic response (docs/model.md#floor)"),
            key(concat!($p, ".warm_up_s"), "number", "s", "5", L(limits::SHIFT_WARM_UP_S), "travel before each floor record's window"),
            key(concat!($p, ".floors"), "table of tables", "", "required", Any, "the floors, by name"),
            key(concat!($p, ".floors.*.class"), "string", "", "required unless `gd_n0_m3`", Names(floor_class), "ISO 8608 class: G_d(n0) is its geometric mean"),
            key(concat!($p, ".floors.*.gd_n0_m3"), "number", "m³", "the class's", L(limits::FLOOR_GD_N0_M3), "G_d(n0) given directly (instead of `class`)"),
            key(concat!($p, ".floors.*.waviness"), "number", "", "2", L(limits::FLOOR_WAVINESS), "waviness w of G_d(n) = G_d(n0) (n / 0.1)^-w"),
            key(concat!($p, ".floors.*.n_min_cycles_per_m"), "number", "cycles/m", "0.05", L(limits::FLOOR_N_MIN_CYCLES_PER_M), "lowest spatial frequency"),
            key(concat!($p, ".floors.*.n_max_cycles_per_m"), "number", "cycles/m", "10", Rule(floor_band_rule), "highest spatial frequency (range `FLOOR_N_MAX_CYCLES_PER_M`)"),
            key(concat!($p, ".floors.*.length_m"), "number", "m", "100", L(limits::FLOOR_LENGTH_M), "length of the periodic profile: one floor record"),
            key(concat!($p, ".floors.*.left_right_correlation"), "number", "", "0", L(limits::FLOOR_CORRELATION), "correlation of the right track with the left"),
            key(concat!($p, ".floors.*.seed"), "integer", "", "1", Any, "seed of the profile's phases"),
            key(concat!($p, ".segments"), "array of tables", "", "required", Rule(at_least_one), "the day's segments, in order"),
            key(concat!($p, ".segments[].name"), "string", "", "required", Rule(name_rule), "the segment's name (unique)"),
            key(concat!($p, ".segments[].hours"), "number", "h", "required unless `share`", Rule(hours_rule), "the segment's duration (range `SEGMENT_HOURS`)"),
            key(concat!($p, ".segments[].share"), "number", "of 8 h", "none", L(limits::SEGMENT_SHARE), "the duration as a share of the 8-h day (instead of `hours`)"),
            key(concat!($p, ".segments[].payload_kg"), "number", "kg", "0", L(limits::PAYLOAD_MASS_KG), "payload in travel (docs/model.md#payload)"),
            key(concat!($p, ".segments[].floor"), "string", "", "required", Rule(floor_name_rule), "the segment's floor"),
            key(concat!($p, ".segments[].speeds_kmh"), "array of numbers", "km/h", "required", L(limits::SPEED_KMH), "the speeds driven on the floor"),
            key(concat!($p, ".segments[].speed_shares"), "array of numbers", "", "equal shares", L(limits::OBJECTIVE_WEIGHT), "share of the floor time at each speed (normalised; not all zero)"),
            key(concat!($p, ".segments[].events"), "array of tables", "", "none", Any, "obstacle crossings during the segment"),
            key(concat!($p, ".segments[].events[].name"), "string", "", "required", Any, "the event's name in reports"),
            key(concat!($p, ".segments[].events[].per_hour"), "number", "per hour", "required", L(limits::EVENTS_PER_HOUR), "crossings per hour of the segment"),
            key(concat!($p, ".segments[].events[].speed_kmh"), "number", "km/h", "required", L(limits::SPEED_KMH), "crossing speed"),
            key(concat!($p, ".segments[].events[].height_m"), "number", "m", "0.01", L(limits::EVENT_HEIGHT_M), "obstacle height"),
            key(concat!($p, ".segments[].events[].length_m"), "number", "m", "0.15", L(limits::EVENT_LENGTH_M), "obstacle length along the track"),
        ]
    };
}

/// The keys of an optimisation study's `[problem.shift]`: the day its exposure objectives
/// (`a8_ms2`, `vdv_day_ms175`, `hours_to_action_h`) and measures are taken on.
#[rustfmt::skip]
pub const OPTIMISE_SHIFT: &[KeySpec] = &shift_keys!("problem.shift");

/// The keys of a shift study (`kind = "shift"`).
#[rustfmt::skip]
pub const SHIFT: &[KeySpec] = &{
    const TOP: [KeySpec; 4] = [
        key("schema_version", "integer", "", "required", Names(schema_version), "the study-file schema this tirelab reads"),
        key("name", "string", "", "required", Rule(name_rule), "the study's name: it names the output folder"),
        key("kind", "string", "", "required", Names(kind_shift), "the study kind"),
        key("description", "string", "", "\"\"", Any, "free text, copied into the report"),
    ];
    const DAY: [KeySpec; 27] = shift_keys!("shift");
    const DESIGNS: [KeySpec; 5] = [
        key("designs", "array of tables", "", "required", Rule(at_least_one), "the tire designs compared"),
        key("designs[].name", "string", "", "required", Rule(name_rule), "the design's name (unique)"),
        key("designs[].tire", "string", "", "required", Rule(tire_rule), "its tire set"),
        key("designs[].vehicle", "string", "", "\"fd20\"", Rule(vehicle_rule), "its vehicle"),
        key("designs[].seat", "string", "", "`shift.seat`", Rule(seat_rule), "its own seat in place of the shift's (e.g. a seat an optimisation exported with its tires); left out of the ranking against the obstacle criterion"),
    ];
    let mut all = [TOP[0]; 36];
    let mut i = 0;
    while i < 36 {
        all[i] = if i < 4 { TOP[i] } else if i < 31 { DAY[i - 4] } else { DESIGNS[i - 31] };
        i += 1;
    }
    all
};

/// `a`, `b` and `c` as inline code, comma-separated.
fn code_list(names: &[String]) -> String {
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The name of a limit in `limits::ALL`.
pub fn limit_name(l: &Limit) -> Option<&'static str> {
    limits::ALL
        .iter()
        .find(|(_, _, x)| x == l)
        .map(|(n, ..)| *n)
}

fn limit_text(l: &Limit) -> String {
    format!(
        "[{}, {}] {}",
        limits::fmt_num(l.lo),
        limits::fmt_num(l.hi),
        l.unit
    )
}

impl Allowed {
    /// The accepted values, as the reference prints them.
    pub fn text(&self) -> String {
        match self {
            Allowed::Any => String::new(),
            Allowed::Limit(l) => format!(
                "{} ([`{}`](limits.md))",
                limit_text(l),
                limit_name(l).unwrap_or("?")
            ),
            Allowed::Scaled(l, factor, unit) => format!(
                "{} ([`{}`](limits.md) × {})",
                limit_text(&l.scaled(*factor, unit)),
                limit_name(l).unwrap_or("?"),
                limits::fmt_num(*factor)
            ),
            Allowed::Names(f) => code_list(&f()),
            Allowed::Rule(f) => f(),
        }
    }
}

fn table(out: &mut String, keys: &[KeySpec]) {
    out.push_str(
        "| key | type | unit | default | accepted | meaning |\n|---|---|---|---|---|---|\n",
    );
    for k in keys {
        out.push_str(&format!(
            "| `{}` | {} | {} | {} | {} | {} |\n",
            k.path,
            cell(k.ty),
            cell(k.unit),
            cell(k.default),
            cell(&k.range.text()),
            cell(k.doc)
        ));
    }
}

fn cell(s: &str) -> String {
    s.replace('|', "\\|")
}

/// The keys of one kind of statement check, as serde lists them.
pub(crate) fn check_fields(kind: &str) -> Vec<String> {
    let probe = format!("kind = \"{kind}\"\nzz_not_a_key = 0\n");
    match crate::toml_util::parse::<super::CheckSpec>(&probe) {
        Ok(_) => vec![],
        Err(e) => backticked_after_expected(&e.reason),
    }
}

/// docs/reference/study-files.md.
pub fn markdown() -> String {
    let mut out = String::from(
        "# Study-file reference\n\n\
         Generated from the tables the validation is checked against (`src/study/keys.rs`); a test \
         fails when this file and the code differ (`TIRELAB_WRITE_REFERENCE=1 cargo test --release \
         --lib study_file_reference` rewrites it). Ranges name their entry in the \
         [limits table](limits.md); closed sets are read from the code that parses them. Every \
         table of a study file refuses unknown keys. Paths are dotted from the file's root; `[]` \
         marks an array of tables (`[[variants]]`). Walk-throughs: \
         [first study](../guide/first-study.md), [first optimisation](../guide/first-optimisation.md).\n\n\
         ## Parametric studies (`kind = \"parametric\"`)\n\n\
         A base configuration and named variants that override any part of it. `[base]` takes \
         every `variants[].*` key except `name`; a variant applies its own keys on top of the base. \
         The plain law, damping and shock keys set both axles, the `front_` / `rear_` keys one. \
         The coefficient table of `law` is also the table of `front_law` and `rear_law`; it uses \
         either the cm keys or the SI keys, never both.\n\n",
    );
    table(&mut out, PARAMETRIC);
    out.push_str("\n### Statement checks\n\nThe `kind` of `statements[].check` and the keys each kind takes (all required unless the table above says otherwise):\n\n| kind | keys | passes when |\n|---|---|---|\n");
    for (kind, doc) in CHECK_KINDS {
        out.push_str(&format!(
            "| `{kind}` | {} | {} |\n",
            code_list(&check_fields(kind)),
            cell(doc)
        ));
    }
    out.push_str(
        "\n## Optimisation studies (`kind = \"optimise\"`)\n\n\
         A design problem (design space, constraints, objective) and the runs that solve it. \
         `runs[].design` and `runs[].constraints` take the keys of `problem.design` and \
         `problem.constraints` and override them for their run (a lower-degree `family` drops \
         the problem's higher coefficients). The global sensitivity of a problem's objective is \
         set on the command line (`tirelab sensitivity`, [commands](commands.md)), not in the \
         study file.\n\n",
    );
    table(&mut out, OPTIMISE);
    out.push_str("\n### `problem.shift`\n\nThe keys of a shift study's `shift` table (below), under `problem.shift`.\n\n");
    table(&mut out, OPTIMISE_SHIFT);
    out.push_str(
        "\n<a id=\"shift\"></a>\n## Shift studies (`kind = \"shift\"`)\n\n\
         A driver's day (docs/model.md#shift) and the tire designs it compares \
         ([guide](../guide/shift.md)). `floors.*` stands for each floor's name.\n\n",
    );
    table(&mut out, SHIFT);
    out
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeSet;
    use std::path::Path;

    use super::*;
    use crate::study::optimise::{OptimiseStudy, RawOptimiseStudy};
    use crate::study::Study;

    /// The kinds of statement check that accept `field` (from serde's own field lists).
    fn kinds_with(field: &str) -> Vec<String> {
        check_kind()
            .into_iter()
            .filter(|k| check_fields(k).iter().any(|f| f == field))
            .collect()
    }

    /// The fields serde accepts in a table of type `T` (its deny_unknown_fields error lists them).
    fn fields_of<T: DeserializeOwned + std::fmt::Debug>() -> Vec<String> {
        let e = crate::toml_util::parse::<T>("zz_not_a_key = 0\n").unwrap_err();
        let f = backticked_after_expected(&e.reason);
        assert!(!f.is_empty(), "{e}");
        f
    }

    /// Every key path of a table type, under `prefix`.
    fn paths(prefix: &str, fields: Vec<String>) -> BTreeSet<String> {
        fields
            .into_iter()
            .map(|f| {
                if prefix.is_empty() {
                    f
                } else {
                    format!("{prefix}.{f}")
                }
            })
            .collect()
    }

    /// Every key path of a `[shift]` table under `prefix` (`floors.*` for each floor).
    fn shift_paths(prefix: &str) -> BTreeSet<String> {
        use crate::shift::{RawEvent, RawSegment, RawShift};
        let mut out = BTreeSet::from([prefix.to_string()]);
        out.extend(paths(prefix, fields_of::<RawShift>()));
        out.extend(paths(
            &format!("{prefix}.floors.*"),
            fields_of::<crate::floor::FloorSpec>(),
        ));
        out.extend(paths(
            &format!("{prefix}.segments[]"),
            fields_of::<RawSegment>(),
        ));
        out.extend(paths(
            &format!("{prefix}.segments[].events[]"),
            fields_of::<RawEvent>(),
        ));
        out
    }

    fn documented(keys: &[KeySpec]) -> BTreeSet<String> {
        keys.iter().map(|k| k.path.to_string()).collect()
    }

    /// The keys of the tables match the keys the serde schemas accept, both ways.
    #[test]
    fn every_accepted_key_is_documented_and_every_documented_key_accepted() {
        use crate::study::schema::{RawConfig, RawFigure, RawStatement, RawStudy};
        let mut accepted = paths("", fields_of::<RawStudy>());
        accepted.extend(paths("variants[]", fields_of::<RawConfig>()));
        accepted.extend(paths(
            "variants[].law",
            fields_of::<crate::tire::LoadLawSpec>(),
        ));
        accepted.extend(paths("figures[]", fields_of::<RawFigure>()));
        accepted.extend(paths("statements[]", fields_of::<RawStatement>()));
        accepted.insert("statements[].check.kind".into());
        for kind in check_kind() {
            accepted.extend(paths("statements[].check", check_fields(&kind)));
        }
        let doc = documented(PARAMETRIC);
        assert_eq!(
            accepted.difference(&doc).collect::<Vec<_>>(),
            Vec::<&String>::new(),
            "parametric keys the schema accepts but src/study/keys.rs does not document"
        );
        assert_eq!(
            doc.difference(&accepted).collect::<Vec<_>>(),
            Vec::<&String>::new(),
            "parametric keys documented but not accepted"
        );

        use crate::study::optimise::{RawObjective, RawProblem, RawRun};
        let mut accepted = paths("", fields_of::<RawOptimiseStudy>());
        accepted.extend(paths("problem", fields_of::<RawProblem>()));
        accepted.extend(paths(
            "problem.design",
            fields_of::<crate::design::RawDesign>(),
        ));
        accepted.extend(paths(
            "problem.design.seat",
            fields_of::<crate::design::RawSeatDesign>(),
        ));
        accepted.extend(paths(
            "problem.constraints",
            fields_of::<crate::constraints::RawConstraints>(),
        ));
        accepted.extend(paths(
            "problem.load_cases[]",
            fields_of::<crate::objective::LoadCase>(),
        ));
        accepted.extend(paths("problem.objectives[]", fields_of::<RawObjective>()));
        accepted.extend(paths(
            "problem.robust",
            fields_of::<crate::robust::RawRobust>(),
        ));
        accepted.extend(paths("runs[]", fields_of::<RawRun>()));
        accepted.extend(shift_paths("problem.shift"));
        let mut doc = documented(OPTIMISE);
        doc.extend(documented(OPTIMISE_SHIFT));
        assert_eq!(
            accepted.difference(&doc).collect::<Vec<_>>(),
            Vec::<&String>::new(),
            "optimisation keys the schema accepts but src/study/keys.rs does not document"
        );
        assert_eq!(
            doc.difference(&accepted).collect::<Vec<_>>(),
            Vec::<&String>::new(),
            "optimisation keys documented but not accepted"
        );
        let mut accepted = paths("", fields_of::<crate::study::shift::RawShiftStudy>());
        accepted.extend(shift_paths("shift"));
        accepted.extend(paths(
            "designs[]",
            fields_of::<crate::study::shift::RawDesign>(),
        ));
        let doc = documented(SHIFT);
        assert_eq!(
            accepted.symmetric_difference(&doc).collect::<Vec<_>>(),
            Vec::<&String>::new(),
            "shift-study keys accepted but not documented, or documented but not accepted"
        );
        // One row per key.
        assert_eq!(PARAMETRIC.len(), documented(PARAMETRIC).len());
        assert_eq!(OPTIMISE.len(), documented(OPTIMISE).len());
        assert_eq!(SHIFT.len(), documented(SHIFT).len());
        // The check kinds described are the ones serde accepts.
        assert_eq!(
            CHECK_KINDS
                .iter()
                .map(|(k, _)| k.to_string())
                .collect::<Vec<_>>(),
            check_kind()
        );
        // Every check key is some kind's.
        for k in PARAMETRIC {
            if let Some(f) = k.path.strip_prefix("statements[].check.") {
                assert!(f == "kind" || !kinds_with(f).is_empty(), "{f}");
            }
        }
    }

    /// Every range names an entry of `limits::ALL`, and every closed set is non-empty.
    #[test]
    fn ranges_are_limits_and_names_are_read_from_the_code() {
        for k in PARAMETRIC
            .iter()
            .chain(OPTIMISE)
            .chain(OPTIMISE_SHIFT)
            .chain(SHIFT)
        {
            match k.range {
                Allowed::Limit(l) | Allowed::Scaled(l, ..) => {
                    assert!(limit_name(&l).is_some(), "{}: not in limits::ALL", k.path)
                }
                Allowed::Names(f) => assert!(!f().is_empty(), "{}", k.path),
                _ => {}
            }
        }
        assert_eq!(family(), ["linear", "quadratic", "cubic"]);
        assert_eq!(
            objective_kind(),
            [
                "mean",
                "max",
                "weighted",
                "en13059",
                "a8_ms2",
                "vdv_day_ms175",
                "hours_to_action_h"
            ]
        );
        assert_eq!(floor_method(), ["time", "spectral"]);
        assert_eq!(sense(), ["min", "max"]);
    }

    /// The key paths of a TOML value (array elements under `[]`).
    fn walk(prefix: &str, v: &toml::Value, out: &mut BTreeSet<String>) {
        match v {
            toml::Value::Table(t) => {
                for (k, v) in t {
                    let p = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    out.insert(p.clone());
                    walk(&p, v, out);
                }
            }
            toml::Value::Array(a) => {
                for v in a.iter().filter(|v| v.is_table()) {
                    walk(&format!("{prefix}[]"), v, out);
                }
            }
            _ => {}
        }
    }

    /// The canonical path of a key as written: `[base]` is documented as `variants[]`, a run's
    /// design and constraints as the problem's, the per-axle law tables as `law`.
    fn canonical(p: &str) -> String {
        let p = p
            .replacen("base.", "variants[].", 1)
            .replace("].front_law.", "].law.")
            .replace("].rear_law.", "].law.");
        let p = if p == "base" { "base".to_string() } else { p };
        // A floor's keys under its name: `shift.floors.warehouse.class` is `floors.*.class`.
        let p = match p.split_once("floors.") {
            Some((head, rest)) if !rest.is_empty() => match rest.split_once('.') {
                Some((_, key)) => format!("{head}floors.*.{key}"),
                // The floor's own table is the `floors` table's entry.
                None => format!("{head}floors"),
            },
            _ => p,
        };
        for t in ["design", "constraints"] {
            if let Some(rest) = p.strip_prefix(&format!("runs[].{t}.")) {
                return format!("problem.{t}.{rest}");
            }
        }
        p
    }

    /// Every key a shipped study uses is documented (a shipped study is a maximal example).
    #[test]
    fn the_shipped_studies_use_documented_keys() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies");
        let mut n = 0;
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_none_or(|x| x != "toml") {
                continue;
            }
            let v: toml::Value = toml::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
            let doc = match v.get("kind").and_then(|k| k.as_str()) {
                Some("optimise") => {
                    let mut d = documented(OPTIMISE);
                    d.extend(documented(OPTIMISE_SHIFT));
                    d
                }
                Some("shift") => documented(SHIFT),
                _ => documented(PARAMETRIC),
            };
            let mut used = BTreeSet::new();
            walk("", &v, &mut used);
            for u in used {
                assert!(
                    doc.contains(&canonical(&u)),
                    "{}: {u} is not in src/study/keys.rs",
                    p.display()
                );
            }
            n += 1;
        }
        assert!(n >= 10, "{n} studies");
    }

    const PARAMETRIC_BASE: &str = r#"
schema_version = 1
name = "t"
kind = "parametric"
[[variants]]
name = "a"
[[figures]]
id = "f"
title = "f"
kind = "load_curves"
"#;

    const OPTIMISE_BASE: &str = r#"
schema_version = 1
name = "t"
kind = "optimise"
[problem]
speeds_kmh = [5, 10]
[problem.design]
family = "linear"
c1_n_per_cm = [4000, 8000]
[problem.constraints]
min_stiffness_n_per_cm = 1000
[[runs]]
name = "r"
optimiser = "random"
seed = 1
budget = 4
"#;

    const SHIFT_BASE: &str = r#"
schema_version = 1
name = "t"
kind = "shift"
[shift]
seat = "rigid"
[shift.floors.f]
gd_n0_m3 = 16e-6
[[shift.segments]]
name = "s"
share = 0.125
floor = "f"
speeds_kmh = [10]
[[shift.segments.events]]
name = "e"
per_hour = 1
speed_kmh = 10
[[designs]]
name = "d"
tire = "pneumatic"
"#;

    /// Set `path` (a documented path, `[]` → the first element) in `doc` to `value`.
    fn set(doc: &mut toml::Value, path: &str, value: toml::Value) {
        let parts: Vec<&str> = path.split('.').collect();
        let mut at = doc;
        for (i, part) in parts.iter().enumerate() {
            let (name, array) = match part.strip_suffix("[]") {
                Some(n) => (n, true),
                None => (*part, false),
            };
            let t = at.as_table_mut().expect("a table on the path");
            if i + 1 == parts.len() {
                t.insert(name.into(), value);
                return;
            }
            let next = t.entry(name).or_insert_with(|| {
                if array {
                    toml::Value::Array(vec![toml::Value::Table(Default::default())])
                } else {
                    toml::Value::Table(Default::default())
                }
            });
            at = if array {
                &mut next.as_array_mut().expect("an array")[0]
            } else {
                next
            };
        }
    }

    /// A value just outside `l`, as the key's type takes it.
    fn outside(k: &KeySpec, l: &Limit) -> toml::Value {
        let bad = l.hi * 2.0 + 1.0;
        let scalar = if k.ty == "integer" {
            toml::Value::Integer(bad as i64)
        } else {
            toml::Value::Float(bad)
        };
        if k.ty.starts_with("array") || k.ty.contains("array of numbers") {
            toml::Value::Array(vec![scalar])
        } else {
            scalar
        }
    }

    /// What a study needs beside the key for the key's check to be reached.
    fn scaffold(path: &str) -> &'static [(&'static str, &'static str)] {
        match path {
            "variants[].law.c2_n_per_cm2" | "variants[].law.c3_n_per_cm3" => {
                &[("variants[].law.c1_n_per_cm", "6000")]
            }
            "variants[].law.c2_n_per_m2" | "variants[].law.c3_n_per_m3" => {
                &[("variants[].law.c1_n_per_m", "600000")]
            }
            "problem.weights" => &[
                ("problem.objective", "\"weighted\""),
                ("problem.speeds_kmh", "[10]"),
            ],
            "problem.design.c2_n_per_cm2" => &[("problem.design.family", "\"quadratic\"")],
            "problem.design.c3_n_per_cm3" => &[
                ("problem.design.family", "\"cubic\""),
                ("problem.design.c2_n_per_cm2", "0"),
            ],
            "problem.design.rear_c2_n_per_cm2" => &[
                ("problem.design.split", "\"independent\""),
                ("problem.design.family", "\"quadratic\""),
                ("problem.design.c2_n_per_cm2", "0"),
            ],
            "problem.design.rear_c3_n_per_cm3" => &[
                ("problem.design.split", "\"independent\""),
                ("problem.design.family", "\"cubic\""),
                ("problem.design.c2_n_per_cm2", "0"),
                ("problem.design.c3_n_per_cm3", "0"),
            ],
            p if p.starts_with("problem.design.rear_") => {
                &[("problem.design.split", "\"independent\"")]
            }
            "problem.design.split_ratio" => &[("problem.design.split", "\"ratio\"")],
            "problem.constraints.capacity_factor" => {
                &[("problem.constraints.capacity_deflection_cm", "5")]
            }
            "problem.constraints.capacity_deflection_cm" => {
                &[("problem.constraints.capacity_factor", "1.8")]
            }
            "problem.constraints.laden_max_static_deflection_cm" => {
                &[("problem.constraints.capacity_factor", "1.8"), ("problem.constraints.capacity_deflection_cm", "5")]
            }
            "problem.robust.quantile" => &[("problem.robust.statistic", "\"quantile\"")],
            "runs[].population" => &[
                ("runs[].optimiser", "\"nsga2\""),
                ("runs[].budget", "2000"),
                (
                    "problem.objectives",
                    "[{ name = \"a\", measure = \"mean_gamma_rms\" }, { name = \"b\", measure = \"lateral_tip_deg\" }]",
                ),
            ],
            "statements[].check.speed_kmh" => &[
                ("statements[].text", "\"t\""),
                ("statements[].source", "\"s\""),
                ("statements[].check.kind", "\"ratio_at_speed\""),
                ("statements[].check.variants", "[\"a\", \"a\"]"),
                ("statements[].check.at_least", "1"),
            ],
            _ => &[],
        }
    }

    fn value(text: &str) -> toml::Value {
        toml::from_str::<toml::Table>(&format!("v = {text}")).unwrap()["v"].clone()
    }

    /// Each documented range is the one the validation enforces at that key: a value just
    /// outside it is refused, naming the key, with the limit's own words.
    #[test]
    fn the_validation_refuses_each_key_outside_its_documented_range() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies");
        let mut checked = 0;
        for (kind, keys, base) in [
            ("parametric", PARAMETRIC, PARAMETRIC_BASE),
            ("optimise", OPTIMISE, OPTIMISE_BASE),
            ("shift", SHIFT, SHIFT_BASE),
        ] {
            for k in keys {
                let (l, shown) = match k.range {
                    Allowed::Limit(l) => (l, l),
                    Allowed::Scaled(l, f, u) => (l.scaled(f, u), l.scaled(f, u)),
                    _ => continue,
                };
                let mut doc: toml::Value = toml::from_str(base).unwrap();
                for (p, v) in scaffold(k.path) {
                    set(&mut doc, p, value(v));
                }
                // A floor's keys on the base's floor `f`.
                set(&mut doc, &k.path.replace(".*.", ".f."), outside(k, &l));
                let text = toml::to_string(&doc).unwrap();
                let err = match kind {
                    "parametric" => Study::from_toml(&text, &dir).err(),
                    "optimise" => crate::toml_util::parse::<RawOptimiseStudy>(&text)
                        .and_then(|raw| OptimiseStudy::validate(raw, &dir))
                        .err(),
                    _ => crate::toml_util::parse::<crate::study::shift::RawShiftStudy>(&text)
                        .and_then(|raw| crate::study::shift::ShiftStudy::validate(raw, &dir))
                        .err(),
                };
                let err = err.unwrap_or_else(|| panic!("{}: accepted\n{text}", k.path));
                let leaf = k.path.rsplit('.').next().unwrap();
                assert!(
                    err.field.contains(leaf) && err.reason.contains(&shown.expected()),
                    "{}: refused as `{err}`, not with {}\n{text}",
                    k.path,
                    shown.expected()
                );
                checked += 1;
            }
        }
        assert!(checked >= 30, "{checked}");
    }

    /// docs/reference/study-files.md is the generated text.
    #[test]
    fn study_file_reference_is_the_generated_one() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/reference/study-files.md");
        let text = markdown();
        if std::env::var_os("TIRELAB_WRITE_REFERENCE").is_some() {
            std::fs::write(path, &text).expect("write the reference");
        }
        let committed = std::fs::read_to_string(path).unwrap_or_default();
        assert!(
            committed == text,
            "docs/reference/study-files.md differs from src/study/keys.rs: regenerate it with \
             TIRELAB_WRITE_REFERENCE=1 cargo test --release --lib study_file_reference"
        );
    }
}
