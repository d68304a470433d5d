//! Ranges of the truck: the tires [R §II] (radius, shock advance, damping, load-law and
//! shape-factor coefficients; docs/model.md#contact, docs/model.md#tire-data) and the vehicle [R
//! §I] (mass, inertia, geometry, gravity; docs/model.md#vehicle) with its payload
//! (docs/model.md#payload).

use super::Limit;

// ---- tires ----------------------------------------------------------------------------------

/// Unloaded wheel radius (m): 0.34 / 0.27 on the FD20 (docs/model.md#vehicle); industrial-truck
/// wheels run from about 0.1 m (small solid tires) to 0.6 m; above 1 m it is not a forklift wheel.
pub const TIRE_RADIUS_M: Limit = Limit {
    lo: 0.05,
    hi: 1.0,
    unit: "m",
    reason: "forklift wheels: 0.27 / 0.34 m on the FD20 (docs/model.md#vehicle)",
    usual: Some((0.1, 0.6)),
};

/// Shock advance Δ (m) [App. 4]: 0.045 to 0.07 in the tire data (docs/model.md#tire-data); it must
/// also stay below the radius.
pub const SHOCK_ADVANCE_M: Limit = Limit {
    lo: 0.0,
    hi: 0.3,
    unit: "m",
    reason: "the half-extension of the virtual obstacle: 0.045-0.07 m in docs/model.md#tire-data",
    usual: Some((0.0, 0.15)),
};

/// Viscous damping C of one tire (N s/m): 1600 / 2500 / 3000 in the tire data
/// (docs/model.md#tire-data), 1000-5000 in the report's study [R §V-2]. The critical damping of one
/// FD20 wheel station is about 2 √(k m/4) ≈ 45 000 N s/m: 1e5 is twice it, a rigid link rather than
/// a tire (1e12 hung the adaptive integrator).
pub const DAMPING_N_S_PER_M: Limit = Limit {
    lo: 0.0,
    hi: 1e5,
    unit: "N s/m",
    reason:
        "docs/model.md#tire-data: 1600-3000; twice the critical damping of a wheel station is 1e5",
    usual: Some((100.0, 20_000.0)),
};

/// Linear coefficient c1 of the load law (N/cm) [R §II-2]: 2947-9454 in the report; 1e5 is the
/// "near rigid" tire of the stability model (docs/model.md#stability). Below 100 N/cm the truck's
/// weight sinks a tire beyond its radius.
pub const LAW_C1_N_PER_CM: Limit = Limit {
    lo: 100.0,
    hi: 1e5,
    unit: "N/cm",
    reason: "R §II-2: 2947-9454 N/cm; 1e5 is the near-rigid tire of docs/model.md#stability",
    usual: Some((1000.0, 20_000.0)),
};

/// Quadratic coefficient c2 (N/cm²): −1570 to 5188 in the report [R §II-2, §V-1-3].
pub const LAW_C2_N_PER_CM2: Limit = Limit {
    lo: -2e4,
    hi: 2e4,
    unit: "N/cm²",
    reason: "R §II-2, §V-1-3: -1570 to 5188 N/cm²",
    usual: None,
};

/// Cubic coefficient c3 (N/cm³): −86 to 810 in the report [R §II-2].
pub const LAW_C3_N_PER_CM3: Limit = Limit {
    lo: -1e4,
    hi: 1e4,
    unit: "N/cm³",
    reason: "R §II-2: -86 to 810 N/cm³",
    usual: None,
};

/// A shape-factor coefficient (a0..a5, dimensionless) [R §II-1]: |a_i| ≤ 28.1 in the tire data
/// (docs/model.md#tire-data). The clamped polynomial is a fraction in [0, 1]; far larger
/// coefficients are a typing error (and 1e300 overflows to NaN forces).
pub const SHAPE_COEFFICIENT: Limit = Limit {
    lo: -100.0,
    hi: 100.0,
    unit: "",
    reason: "docs/model.md#tire-data: the measured coefficients are within ±28.1",
    usual: None,
};

// ---- vehicle and payload ----------------------------------------------------------------------

/// Total mass (kg): 3420 for the FD20 [R §I-1]; counterbalance forklift trucks weigh 1-50 t,
/// the smallest stackers about 0.5 t. A lighter body on stiff, heavily damped tires has modes
/// of 1e5 1/s that no explicit integrator crosses in reasonable time (measured: 100 kg with
/// 1e5 N s/m dampers gives |λ| = 2.8e5 1/s).
pub const VEHICLE_MASS_KG: Limit = Limit {
    lo: 500.0,
    hi: 50_000.0,
    unit: "kg",
    reason: "R §I-1: 3420 kg; forklift trucks weigh 1-50 t",
    usual: Some((1000.0, 50_000.0)),
};

/// Roll / pitch inertia about the CoG (kg m²): 1450 / 3100 for the FD20 [R §I-3].
pub const INERTIA_KG_M2: Limit = Limit {
    lo: 1.0,
    hi: 1e6,
    unit: "kg m²",
    reason: "R §I-3: 1450 / 3100 kg m²",
    usual: None,
};

/// Radius of gyration √(I/m) of roll and pitch (m): 0.65 / 0.95 for the FD20 [R §I-3], 1.19 laden
/// (docs/model.md#payload). A body of a few metres cannot have 3 m; a truck about 1 m wide cannot
/// have less than 0.25 m, and below it the roll/pitch modes reach hundreds of hertz (a tiny
/// inertia) and the integrator crawls.
pub const GYRATION_RADIUS_M: Limit = Limit {
    lo: 0.25,
    hi: 3.0,
    unit: "m",
    reason: "√(I/m): 0.65 m roll, 0.95 m pitch for the FD20 (R §I-3)",
    usual: None,
};

/// Wheelbase (m): 1.675 for the FD20 \[A6\].
pub const WHEELBASE_M: Limit = Limit {
    lo: 0.5,
    hi: 5.0,
    unit: "m",
    reason: "A6: 1.675 m for the FD20",
    usual: None,
};

/// Front / rear track between tire centres (m): 0.965 / 0.94 for the FD20 \[A6\]
/// (docs/model.md#vehicle).
pub const TRACK_M: Limit = Limit {
    lo: 0.3,
    hi: 3.0,
    unit: "m",
    reason: "docs/model.md#vehicle: 0.965 / 0.94 m for the FD20",
    usual: None,
};

/// Seat-base accelerometer forward / left of the CoG (m): −0.13 / 0.32 [R §III-1]. The seat is
/// on the chassis, so within a few metres of the CoG (1e6 m was accepted before).
pub const SEAT_OFFSET_M: Limit = Limit {
    lo: -3.0,
    hi: 3.0,
    unit: "m",
    reason: "R §III-1: -0.13 / 0.32 m; the seat is on the chassis",
    usual: None,
};

/// Gravity (m/s²): 9.81 (docs/model.md#vehicle); the Earth's surface spans 9.78 (equator) to 9.83
/// (poles).
pub const GRAVITY_M_PER_S2: Limit = Limit {
    lo: 9.7,
    hi: 9.9,
    unit: "m/s²",
    reason: "Earth's surface gravity is 9.78-9.83 m/s²; the report uses 9.81",
    usual: None,
};

/// Height of the truck's own CoG above the ground (m): 0.64 for the FD20 [R §I-2-3].
pub const COG_HEIGHT_M: Limit = Limit {
    lo: 0.05,
    hi: 5.0,
    unit: "m",
    reason: "R §I-2-3: 0.64 m for the FD20",
    usual: None,
};

/// Payload mass (kg; docs/model.md#payload): the FD20 is rated 2000 kg; counterbalance trucks carry
/// up to about their own mass, so more than 5000 kg is unusual and more than 20 000 kg is not a
/// forklift load.
pub const PAYLOAD_MASS_KG: Limit = Limit {
    lo: 0.0,
    hi: 20_000.0,
    unit: "kg",
    reason: "docs/model.md#payload: the FD20 is rated 2000 kg",
    usual: Some((0.0, 5000.0)),
};

/// Payload CoG ahead of the front axle (m; docs/model.md#payload): 0.95 (fork face 0.45 m + load
/// centre 0.5 m). Load centres run to about 1.2 m; negative is a load behind the front axle.
pub const PAYLOAD_AHEAD_M: Limit = Limit {
    lo: -1.0,
    hi: 3.0,
    unit: "m",
    reason: "docs/model.md#payload: 0.95 m (fork face 0.45 m + 0.5 m load centre)",
    usual: Some((0.0, 1.5)),
};

/// Payload CoG left of the centre line (m; docs/model.md#payload): 0.
pub const PAYLOAD_LEFT_M: Limit = Limit {
    lo: -1.0,
    hi: 1.0,
    unit: "m",
    reason: "docs/model.md#payload: 0 (on the centre line); the forks are about 1 m wide",
    usual: None,
};

/// Payload CoG height (m; docs/model.md#payload): 0.6 in travel, lift + 0.5 raised (3.5 m at a 3.0
/// m lift); forklift masts lift to about 7.5 m.
pub const PAYLOAD_HEIGHT_M: Limit = Limit {
    lo: 0.05,
    hi: 8.0,
    unit: "m",
    reason: "docs/model.md#payload: 0.6 m in travel, 3.5 m raised; masts lift to about 7.5 m",
    usual: None,
};

/// Side of the payload cube (m; docs/model.md#payload): 1.0.
pub const PAYLOAD_CUBE_SIDE_M: Limit = Limit {
    lo: 0.1,
    hi: 3.0,
    unit: "m",
    reason: "docs/model.md#payload: a 1 m cube (a pallet load)",
    usual: None,
};
