//! Tires: load/deflection law, shape factors, shock advance, damping [R ch. II], and the tire
//! sets of the report (pneumatic G1/G2, solid P1/P2, mixed H1/H2) with the values fixed by
//! docs/model.md#tire-data.

pub mod contact;
pub mod law;
pub mod named;

use std::path::Path;

use serde::{Deserialize, Serialize};

pub use contact::{ContactTire, Obstacle, ShapeFactor};
pub use law::{LoadLaw, LoadLawSpec};

use crate::error::{Error, InputError};
use crate::limits::{DAMPING_N_S_PER_M, SHOCK_ADVANCE_M, TIRE_RADIUS_M};

/// The most a wheel with `law`, ground-print factor `flat` and radius `radius_m` carries
/// before it bottoms out (N), and the deflection where it does (m), sampled every 0.05 % of
/// the radius ([`Tire::capacity`]).
pub fn law_capacity(law: &LoadLaw, flat: f64, radius_m: f64) -> (f64, f64) {
    let n = 2000;
    let (mut fmax, mut zmax) = (0.0f64, 0.0);
    for k in 1..=n {
        let z = radius_m * k as f64 / n as f64;
        let f = flat * law.force_n(z);
        if f > fmax {
            fmax = f;
            zmax = z;
        }
    }
    (fmax, zmax)
}

/// One tire model (front or rear).
#[derive(Debug, Clone, PartialEq)]
pub struct Tire {
    /// Tire name (`G1`, `P2`, or a tire file's own name).
    pub name: String,
    /// Unloaded wheel radius R (m).
    pub radius_m: f64,
    /// Shock advance Δ (m): half-extension of the virtual obstacle [App. 4].
    pub shock_advance_m: f64,
    /// Viscous damping C (N s/m).
    pub damping_n_s_per_m: f64,
    /// Load/deflection law F(δ) measured on a flat plane, in SI (δ in m, F in N;
    /// docs/model.md#tire-data).
    pub law: LoadLaw,
    /// Upper shape factor P_h (obstacle print), ascending powers.
    pub upper_shape: ShapeFactor,
    /// Lower shape factor P_b (ground print), ascending powers.
    pub lower_shape: ShapeFactor,
    /// Deflection range (cm, as the laws) over which the law's stiffness is certified
    /// (k ≥ the optimisation's floor on [0, range]); `sweep`/`simulate` warn beyond it.
    /// `None` for measured tires.
    pub certified_range_cm: Option<f64>,
}

impl Tire {
    /// The most a wheel of this tire carries on a flat ground print before it bottoms out
    /// (N, with the ground print's factor P_b(1)), and the deflection where it does (m): the
    /// static loads its law can hold (docs/model.md#contact). Sampled every 0.05 % of the
    /// radius; past the maximum the law softens (negative stiffness) or the tire bottoms out.
    pub fn capacity(&self) -> (f64, f64) {
        law_capacity(&self.law, self.lower_shape.eval(1.0), self.radius_m)
    }

    /// What the law covers, for a message: the most it carries, where, and the radius (and the
    /// certified range, when the tire has one).
    pub fn capacity_text(&self) -> String {
        let (f, z) = self.capacity();
        let certified = self
            .certified_range_cm
            .map_or_else(String::new, |r| format!(", certified to {r} cm"));
        format!(
            "{} carries at most {f:.0} N per wheel (at {:.1} cm; radius {:.0} cm{certified})",
            self.name,
            z * 100.0,
            self.radius_m * 100.0
        )
    }

    /// A warning when a run's largest deflection (m) leaves the certified range.
    pub fn range_warning(&self, max_deflection_m: f64) -> Option<String> {
        let r = self.certified_range_cm?;
        (max_deflection_m * 100.0 > r).then(|| {
            format!(
                "tire {}: the run reaches {:.2} cm, beyond its certified range of {r} cm (the stiffness floor is not certified there)",
                self.name,
                max_deflection_m * 100.0
            )
        })
    }
}

impl Tire {
    /// The contact model of this tire (docs/model.md#contact), with the flat-ground factor P_b(1)
    /// and the shape factors' clamp points precomputed.
    pub fn contact(&self) -> ContactTire {
        ContactTire {
            radius_m: self.radius_m,
            shock_advance_m: self.shock_advance_m,
            damping_n_s_per_m: self.damping_n_s_per_m,
            law: self.law,
            upper: self.upper_shape,
            lower: self.lower_shape,
            flat_factor: self.lower_shape.eval(1.0),
            upper_kinks: self.upper_shape.clamp_kinks(),
            lower_kinks: self.lower_shape.clamp_kinks(),
        }
    }
}

/// A front/rear pair, as fitted on the truck.
#[derive(Debug, Clone, PartialEq)]
pub struct TireSet {
    /// Name of the set (`pneumatic`, or a tire file's `name`).
    pub name: String,
    /// One-line description (empty when the file gives none).
    pub description: String,
    /// Tire of both front wheels (FL, FR).
    pub front: Tire,
    /// Tire of both rear wheels (RL, RR).
    pub rear: Tire,
}

/// Names of the built-in tire sets.
pub const BUILTIN_TIRE_SETS: [&str; 3] = ["pneumatic", "solid", "mixed"];

fn tire(
    name: &str,
    radius_m: f64,
    law: [f64; 3],
    upper: [f64; 6],
    lower: [f64; 6],
    shock_advance_m: f64,
    damping: f64,
) -> Tire {
    Tire {
        name: name.into(),
        radius_m,
        shock_advance_m,
        damping_n_s_per_m: damping,
        law: LoadLaw::from_cm(law[0], law[1], law[2]),
        upper_shape: ShapeFactor::new(&upper).expect("built-in shape factor"),
        lower_shape: ShapeFactor::new(&lower).expect("built-in shape factor"),
        certified_range_cm: None,
    }
}

impl TireSet {
    /// A built-in set by name (the table of docs/model.md#tire-data).
    pub fn builtin(name: &str) -> Option<TireSet> {
        let (front, rear, desc) = match name {
            "pneumatic" => (
                tire(
                    "G1",
                    0.34,
                    [5788.0, 1024.0, -86.0],
                    [-0.001062, -0.158293, 10.159708, -19.527659, 14.265972, -3.739172],
                    [0.020459, 0.100238, -0.920485, 17.352577, -28.061820, 12.504640],
                    0.070,
                    1600.0,
                ),
                tire(
                    "G2",
                    0.27,
                    [5719.0, 474.0, 0.0],
                    [-0.003185, -0.281056, 9.030262, -15.842308, 10.893064, -2.798085],
                    [-0.042564, -0.923795, 6.528285, -0.226016, -10.706915, 6.368179],
                    0.050,
                    1600.0,
                ),
                "pneumatic tires inflated at 10 bar, G1 front (68 cm) / G2 rear (54 cm) [R §II]",
            ),
            "solid" => (
                tire(
                    "P1",
                    0.34,
                    [3655.0, 5188.0, 176.0],
                    [-0.003721, -0.300187, 6.517820, -8.840850, 4.617628, -0.991967],
                    [-0.001228, -1.156796, 10.727185, -13.137664, 3.579162, 0.988859],
                    0.050,
                    2500.0,
                ),
                tire(
                    "P2",
                    0.27,
                    [6600.0, 865.0, 398.0],
                    [-0.000091, -0.183172, 6.510233, -8.613286, 3.524886, -0.238756],
                    [-0.007583, -2.117782, 13.736148, -18.260364, 9.090475, -1.446549],
                    0.045,
                    2500.0,
                ),
                "solid tires, P1 front (68 cm) / P2 rear (54 cm) [R §II]",
            ),
            "mixed" => (
                tire(
                    "H1",
                    0.34,
                    [7144.0, 503.0, 630.0],
                    [-0.000439, -0.296328, 7.231672, -10.064918, 4.717954, -0.588420],
                    [0.000099, -0.792396, 7.093846, -4.054526, -5.162269, 3.915364],
                    0.060,
                    3000.0,
                ),
                tire(
                    "H2",
                    0.27,
                    [6775.0, -1231.0, 810.0],
                    [-0.003541, 0.031157, 6.591950, -10.740428, 6.749230, -1.628748],
                    [-0.017393, -0.501015, 3.268253, 6.376905, -15.656030, 7.507269],
                    0.0475,
                    3000.0,
                ),
                "mixed tires (pneumatic with an inner elastomer ring), H1 front / H2 rear [R §II]; \
                 shock advances are (docs/model.md#tire-data) means of the pneumatic and solid values",
            ),
            _ => return None,
        };
        Some(TireSet {
            name: name.into(),
            description: desc.into(),
            front,
            rear,
        })
    }

    /// A built-in name or a path to a tire-set TOML file (named `--tire` in errors).
    pub fn load(name_or_path: &str) -> Result<TireSet, Error> {
        Self::load_as(name_or_path, "--tire")
    }

    /// A built-in name or a path to a tire-set TOML file, `field` naming the flag or key in
    /// errors. An argument that looks like a path ([`crate::error::looks_like_path`]) and cannot be read is
    /// reported as the file it is ("no such file or directory", "file name too long"...), not
    /// as an unknown set name.
    pub fn load_as(name_or_path: &str, field: &str) -> Result<TireSet, Error> {
        if let Some(set) = Self::builtin(name_or_path) {
            return Ok(set);
        }
        let path = Path::new(name_or_path);
        let expected = format!(
            "expected one of {} or the path of a tire-set TOML file",
            BUILTIN_TIRE_SETS.join(", ")
        );
        match std::fs::metadata(path) {
            Ok(m) if m.is_dir() => Err(InputError::new(
                field,
                name_or_path,
                "is a folder: expected a tire-set TOML file",
            )
            .into()),
            Ok(_) => Self::from_file(path),
            Err(e) if crate::error::looks_like_path(name_or_path) => Err(InputError::new(
                field,
                name_or_path,
                format!("{} ({expected})", crate::error::os_reason(&e)),
            )
            .into()),
            Err(_) => Err(InputError::new(
                field,
                name_or_path,
                format!("unknown tire set and no such file: {expected}"),
            )
            .into()),
        }
    }

    /// Every value inside its range (as a file would be checked), without rebuilding the set.
    pub fn validate(&self) -> Result<(), InputError> {
        self.to_spec().resolve().map(|_| ())
    }

    /// Read a tire-set file (the TOML that `tirelab tire show` prints), checking every value; a
    /// bad value names the file.
    pub fn from_file(path: &Path) -> Result<TireSet, Error> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::from_toml(&text).map_err(|e| e.in_source(path.display().to_string()).into())
    }

    /// Parse and check a tire-set TOML text.
    pub fn from_toml(text: &str) -> Result<TireSet, InputError> {
        let spec: TireSetSpec = crate::toml_util::parse(text)?;
        spec.resolve()
    }

    /// The set in its serde form (laws back in the report's N/cm units).
    pub fn to_spec(&self) -> TireSetSpec {
        TireSetSpec {
            name: self.name.clone(),
            description: Some(self.description.clone()),
            front: TireSpec::from_tire(&self.front),
            rear: TireSpec::from_tire(&self.rear),
        }
    }

    /// The set as a tire-set TOML file, readable by [`TireSet::from_toml`].
    pub fn to_toml(&self) -> String {
        toml::to_string(&self.to_spec()).expect("a tire set always serialises")
    }

    /// Warnings for the wheels (FL, FR, RL, RR) whose largest deflection (m) leaves their
    /// tire's certified range.
    pub fn range_warnings(&self, max_deflection_m: [f64; 4]) -> Vec<String> {
        let front = max_deflection_m[0].max(max_deflection_m[1]);
        let rear = max_deflection_m[2].max(max_deflection_m[3]);
        [
            self.front.range_warning(front),
            self.rear.range_warning(rear),
        ]
        .into_iter()
        .flatten()
        .collect()
    }

    /// The linear set with each axle's tangent stiffness at a static deflection: front
    /// `F = F'_front(z_front) z`, rear likewise (z in m), every other property (shape factors,
    /// damping, radius) unchanged. With the static point at the truck's own equilibrium, this
    /// separates a law's gain into its static stiffness (this set) and its curvature (the
    /// rest).
    pub fn tangent_linear(&self, static_deflection_m: [f64; 2]) -> TireSet {
        let lin = |t: &Tire, z: f64| Tire {
            name: format!("{} tangent", t.name),
            law: LoadLaw {
                c1_n_per_m: t.law.stiffness_n_per_m(z),
                c2_n_per_m2: 0.0,
                c3_n_per_m3: 0.0,
            },
            certified_range_cm: None,
            ..t.clone()
        };
        TireSet {
            name: format!("{} tangent-linear", self.name),
            description: format!(
                "{}, linear with the tangent stiffness at {:.4} / {:.4} cm (front / rear)",
                self.name,
                static_deflection_m[0] * 100.0,
                static_deflection_m[1] * 100.0
            ),
            front: lin(&self.front, static_deflection_m[0]),
            rear: lin(&self.rear, static_deflection_m[1]),
        }
    }

    /// The same set with both dampers replaced (N s/m).
    pub fn with_damping(mut self, front_n_s_per_m: f64, rear_n_s_per_m: f64) -> Self {
        self.front.damping_n_s_per_m = front_n_s_per_m;
        self.rear.damping_n_s_per_m = rear_n_s_per_m;
        self
    }
}

/// A law whose tangent stiffness reaches zero or below inside the deflection a run reached
/// (docs/model.md#tire-data): past that point the tire stops carrying more load.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StiffnessWarning {
    /// FL, FR, RL or RR.
    pub wheel: &'static str,
    /// Name of the tire on that wheel.
    pub tire: String,
    /// Deflection where the tangent stiffness reaches zero (m).
    pub zero_stiffness_m: f64,
    /// Largest ground deflection R − z the run reached at that wheel (m).
    pub reached_m: f64,
}

impl std::fmt::Display for StiffnessWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "wheel {} (tire {}): the load/deflection law's tangent stiffness reaches zero at \
             {:.2} cm, inside the {:.2} cm deflection the run reached (past it the tire gives way: \
             more deflection carries less load)",
            self.wheel,
            self.tire,
            self.zero_stiffness_m * 100.0,
            self.reached_m * 100.0
        )
    }
}

impl TireSet {
    /// The wheels whose law's tangent stiffness reaches zero or below within the largest
    /// deflection each reached (`max_deflection_m`, FL, FR, RL, RR: the ground deflection
    /// R − z of a run or a sweep, the report's "wheel deflection" [R §V-1-3-1]).
    pub fn stiffness_warnings(&self, max_deflection_m: &[f64; 4]) -> Vec<StiffnessWarning> {
        crate::vehicle::Wheel::ALL
            .iter()
            .enumerate()
            .filter_map(|(i, w)| {
                let t = if w.is_front() {
                    &self.front
                } else {
                    &self.rear
                };
                let reached = max_deflection_m[i];
                let z = t.law.first_nonpositive_stiffness_m(reached)?;
                Some(StiffnessWarning {
                    wheel: w.label(),
                    tire: t.name.clone(),
                    zero_stiffness_m: z,
                    reached_m: reached,
                })
            })
            .collect()
    }
}

/// Serde form of one tire.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TireSpec {
    /// Tire name.
    pub name: String,
    /// Unloaded wheel radius R (m).
    pub radius_m: f64,
    /// Shock advance Δ (m): half-extension of the virtual obstacle (App. 4, docs/model.md#contact).
    pub shock_advance_m: f64,
    /// Viscous damping C on the wheel-centre vertical velocity (N s/m).
    pub damping_n_s_per_m: f64,
    /// Upper shape factor P_h, ascending powers a0..a5.
    pub upper_shape: Vec<f64>,
    /// Lower shape factor P_b, ascending powers a0..a5.
    pub lower_shape: Vec<f64>,
    /// Load/deflection law, in the report's cm units or in SI (one system per law).
    pub law: LoadLawSpec,
    /// Certified stiffness range (cm), written by optimisation studies.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub certified_range_cm: Option<f64>,
}

impl TireSpec {
    /// The serde form of a tire (law in the report's units).
    pub fn from_tire(t: &Tire) -> Self {
        TireSpec {
            name: t.name.clone(),
            radius_m: t.radius_m,
            shock_advance_m: t.shock_advance_m,
            damping_n_s_per_m: t.damping_n_s_per_m,
            upper_shape: t.upper_shape.coefficients().to_vec(),
            lower_shape: t.lower_shape.coefficients().to_vec(),
            law: LoadLawSpec::from_law_cm(&t.law),
            certified_range_cm: t.certified_range_cm,
        }
    }

    /// Check every value against its range in [`crate::limits`] and the two physical rules of
    /// docs/model.md#contact (`P_h(0) ≤ 0`, `P_b(1) > 0`), warning on unusual values.
    pub fn resolve(&self) -> Result<Tire, InputError> {
        let radius_m = TIRE_RADIUS_M.check_warn("radius_m", self.radius_m)?;
        let shock = SHOCK_ADVANCE_M.check_warn("shock_advance_m", self.shock_advance_m)?;
        if shock >= radius_m {
            return Err(InputError::new(
                "shock_advance_m",
                shock,
                format!("must be smaller than the radius ({radius_m} m)"),
            ));
        }
        let damping = DAMPING_N_S_PER_M.check_warn("damping_n_s_per_m", self.damping_n_s_per_m)?;
        let law = self.law.resolve().map_err(|e| e.under("law"))?;
        let upper = ShapeFactor::new(&self.upper_shape).map_err(|e| e.under("upper_shape"))?;
        let lower = ShapeFactor::new(&self.lower_shape).map_err(|e| e.under("lower_shape"))?;
        if upper.raw(0.0) > 0.0 {
            return Err(InputError::new(
                "upper_shape[0]",
                upper.raw(0.0),
                "must be <= 0: P_h(0) is the obstacle's share of the load when the print does not touch it",
            ));
        }
        if lower.eval(1.0) <= 0.0 {
            return Err(InputError::new(
                "lower_shape",
                format!("P_b(1) = {}", lower.raw(1.0)),
                "the ground shape factor must be > 0 on flat ground (ratio 1), or the tire carries no load",
            ));
        }
        let certified_range_cm = match self.certified_range_cm {
            None => None,
            Some(r) if r.is_finite() && (0.0..=radius_m * 100.0).contains(&r) => Some(r),
            Some(r) => {
                return Err(InputError::new(
                    "certified_range_cm",
                    r,
                    format!("must be within 0..={} cm (the radius)", radius_m * 100.0),
                ))
            }
        };
        Ok(Tire {
            certified_range_cm,
            name: self.name.clone(),
            radius_m,
            shock_advance_m: shock,
            damping_n_s_per_m: damping,
            law,
            upper_shape: upper,
            lower_shape: lower,
        })
    }
}

/// Serde form of a tire set (`tirelab tire show NAME` prints it; `--tire FILE` reads it).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TireSetSpec {
    /// Name of the set.
    pub name: String,
    /// One-line description.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Front tire.
    pub front: TireSpec,
    /// Rear tire.
    pub rear: TireSpec,
}

impl TireSetSpec {
    /// Check both tires; an error names the `front` or `rear` table.
    pub fn resolve(&self) -> Result<TireSet, InputError> {
        Ok(TireSet {
            name: self.name.clone(),
            description: self.description.clone().unwrap_or_default(),
            front: self.front.resolve().map_err(|e| e.under("front"))?,
            rear: self.rear.resolve().map_err(|e| e.under("rear"))?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run warns exactly when it goes beyond the certified range (docs/guide/envelope.md: the
    /// working range), not inside it, and a tire without a certified range never warns.
    #[test]
    fn the_range_warning_fires_beyond_the_certified_range_only() {
        let mut tire = TireSet::builtin("pneumatic").unwrap().front;
        assert_eq!(tire.range_warning(0.5), None);
        tire.certified_range_cm = Some(3.0);
        assert_eq!(tire.range_warning(0.0299), None);
        let w = tire.range_warning(0.0301).expect("beyond 3 cm warns");
        assert!(w.contains("3.01 cm") && w.contains("3 cm"), "{w}");
    }

    #[test]
    fn builtins_round_trip_through_toml() {
        for name in BUILTIN_TIRE_SETS {
            let set = TireSet::builtin(name).unwrap();
            let text = set.to_toml();
            let back = TireSet::from_toml(&text).unwrap();
            assert_eq!(set.front.name, back.front.name);
            for (a, b) in [(&set.front, &back.front), (&set.rear, &back.rear)] {
                assert!((a.law.c1_n_per_m - b.law.c1_n_per_m).abs() < 1e-6);
                assert!((a.law.c2_n_per_m2 - b.law.c2_n_per_m2).abs() < 1e-4);
                assert!((a.law.c3_n_per_m3 - b.law.c3_n_per_m3).abs() < 1e-2);
                assert_eq!(a.upper_shape, b.upper_shape);
                assert_eq!(a.lower_shape, b.lower_shape);
                assert_eq!(a.radius_m, b.radius_m);
            }
        }
    }

    #[test]
    fn g1_cubic_is_negative_as_in_the_report() {
        // [R §II-2] prints -86; the source's +86 is not followed (docs/model.md#tire-data).
        let g = TireSet::builtin("pneumatic").unwrap();
        assert!((g.front.law.c3_n_per_m3 + 86e6).abs() < 1e-3);
    }

    #[test]
    fn bad_tire_files_name_the_field() {
        let good = TireSet::builtin("pneumatic").unwrap().to_toml();
        let bad = good.replacen("radius_m = 0.34", "radius_m = -0.34", 1);
        let e = TireSet::from_toml(&bad).unwrap_err();
        assert_eq!(e.field, "front.radius_m");
        let bad = good.replacen("radius_m = 0.34", "radius_m = nan", 1);
        assert!(TireSet::from_toml(&bad)
            .unwrap_err()
            .to_string()
            .contains("finite"));
        let bad = good.replacen("c1_n_per_cm = 5788.0", "c1_n_per_cm = -5.0", 1);
        let e = TireSet::from_toml(&bad).unwrap_err();
        assert_eq!(e.field, "front.law.c1_n_per_cm", "{e}");
        let bad = good.replacen("shock_advance_m = 0.07", "shock_advance = 0.07", 1);
        let e = TireSet::from_toml(&bad).unwrap_err();
        assert!(e.to_string().contains("shock_advance"), "{e}");
    }

    #[test]
    fn unknown_name_is_an_input_error() {
        let e = TireSet::load("pnuematic").unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().contains("pnuematic"));
    }
}
