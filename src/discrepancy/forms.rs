//! Alternative forms of the catalogue's effects, for generated data only (the benchmark matrix):
//! the same physics as a catalogue effect, in a shape the catalogue's formula does not have, so
//! that the workflow is tested on data it was not built around. Plus one discrepancy no
//! catalogue effect makes (a pitch-inertia error), where the right answer is "unexplained".
//!
//! | form | catalogue effect | how it departs from the catalogue's formula |
//! |---|---|---|
//! | `damping-table` | speed-dependent-damping | per-axle C(v) from a per-speed table (default: the report's Table II-8, pneumatic Ø68 front / Ø54 rear, mean of its MIN and MAX columns), piecewise linear: steeper at high speed, not one straight line |
//! | `progressive-stiffness` | stiffness-error | the error grows with deflection: F'(z) = F(z)(1 + g z), z in cm, per axle |
//! | `hysteretic-mount` | sensor-mount-resonance | structural (hysteretic) damping, a loss factor η constant with frequency, not a viscous ζ |
//! | `obstacle-heights` | obstacle-height | each run crosses one of several obstacles of different heights |
//! | `pitch-inertia` | none | the chassis' pitch inertia Iyy differs from the vehicle data (docs/model.md#vehicle) |
//!
//! The mast mode and the sensor position take their alternative through the catalogue effect
//! itself with values outside the calibration box of [`crate::effects::params`] (a mast mode
//! 2.2 m forward of the CoG, a sensor 0.8 m forward): `--effect` accepts those.

use serde::Serialize;

use crate::effects::Effect;
use crate::error::InputError;
use crate::truck::Truck;

use super::spectra::fft;

/// Table II-8 [R §II-3], pneumatic tires, mean of the MIN and MAX columns (N s/m): Ø68 cm
/// (front, G1) and Ø54 cm (rear, G2) at 5, 10 and 12 km/h.
pub const TABLE_II_8_SPEEDS_KMH: [f64; 3] = [5.0, 10.0, 12.0];
pub const TABLE_II_8_FRONT: [f64; 3] = [1650.0, 1350.0, 1075.0];
pub const TABLE_II_8_REAR: [f64; 3] = [1400.0, 1225.0, 1225.0];

/// One alternative form (see the module's table).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "form", rename_all = "kebab-case")]
pub enum Form {
    /// Per-axle damping C(v) (N s/m) at the listed speeds, linear between them and extended
    /// along the end segments outside (floored at 0).
    DampingTable {
        speeds_kmh: Vec<f64>,
        front_n_s_per_m: Vec<f64>,
        rear_n_s_per_m: Vec<f64>,
    },
    /// F'(z) = F(z)(1 + g z) with z in cm, truncated to the law's cubic: c1' = c1,
    /// c2' = c2 + g c1, c3' = c3 + g c2 (exact for a law with c3 = 0 such as G2; for G1 the
    /// dropped g c3 z⁴ is under 0.1 % of F at 2 cm).
    ProgressiveStiffness { front_per_cm: f64, rear_per_cm: f64 },
    /// The mount's transmissibility with hysteretic damping, applied in the frequency domain:
    /// H(f) = (1 + iη) / (1 − (f/f_n)² + iη). Peak √(1 + η²)/η at f_n (viscous ζ = η/2 has
    /// the same peak), but a −40 dB/decade roll-off above it where the viscous mount's is
    /// −20 dB/decade.
    HystereticMount { freq_hz: f64, loss_factor: f64 },
    /// Run k (from 1) of every speed crosses an obstacle of height `heights_m[(k − 1) mod n]`.
    ObstacleHeights { heights_m: Vec<f64> },
    /// The chassis' pitch inertia multiplied by `factor` (not a catalogue effect).
    PitchInertia { factor: f64 },
}

fn bad(field: &str, value: impl std::fmt::Display, reason: impl Into<String>) -> InputError {
    InputError::new(field, value, reason)
}

fn list(field: &str, key: &str, v: &str) -> Result<Vec<f64>, InputError> {
    v.split('/')
        .map(|x| {
            x.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(format!("{field}.{key}").as_str(), x, "not a finite number"))
        })
        .collect()
}

impl Form {
    /// The catalogue effect this is a form of (`None`: a discrepancy outside the catalogue).
    pub fn catalogue_effect(&self) -> Option<&'static str> {
        match self {
            Form::DampingTable { .. } => Some("speed-dependent-damping"),
            Form::ProgressiveStiffness { .. } => Some("stiffness-error"),
            Form::HystereticMount { .. } => Some("sensor-mount-resonance"),
            Form::ObstacleHeights { .. } => Some("obstacle-height"),
            Form::PitchInertia { .. } => None,
        }
    }

    /// Parse `NAME:key=value,...` (lists separated by `/`), the `synth --form` syntax.
    /// `damping-table` alone is Table II-8.
    pub fn parse(text: &str, field: &str) -> Result<Form, InputError> {
        let (name, rest) = text.split_once(':').unwrap_or((text, ""));
        let mut kv: Vec<(String, String)> = vec![];
        for p in rest.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (k, v) = p
                .split_once('=')
                .ok_or_else(|| bad(field, p, "expected key=value"))?;
            kv.push((k.trim().to_string(), v.trim().to_string()));
        }
        let keys: &[&str] = match name.trim() {
            "damping-table" => &["speeds_kmh", "front", "rear"],
            "progressive-stiffness" => &["front_per_cm", "rear_per_cm"],
            "hysteretic-mount" => &["freq_hz", "loss_factor"],
            "obstacle-heights" => &["heights_m"],
            "pitch-inertia" => &["factor"],
            other => {
                return Err(bad(
                    field,
                    other,
                    "unknown form: expected damping-table, progressive-stiffness, hysteretic-mount, obstacle-heights or pitch-inertia",
                ))
            }
        };
        for (k, _) in &kv {
            if !keys.contains(&k.as_str()) {
                return Err(bad(
                    field,
                    k,
                    format!(
                        "unknown key of {}: expected {}",
                        name.trim(),
                        keys.join(", ")
                    ),
                ));
            }
        }
        let get = |k: &str| kv.iter().find(|p| p.0 == k).map(|p| p.1.as_str());
        let num = |k: &str| -> Result<f64, InputError> {
            let v = get(k).ok_or_else(|| bad(field, k, "missing"))?;
            let x = list(field, k, v)?;
            match x.as_slice() {
                [x] => Ok(*x),
                _ => Err(bad(
                    format!("{field}.{k}").as_str(),
                    v,
                    "expected one number",
                )),
            }
        };
        let f = match name.trim() {
            "damping-table" if kv.is_empty() => Form::DampingTable {
                speeds_kmh: TABLE_II_8_SPEEDS_KMH.to_vec(),
                front_n_s_per_m: TABLE_II_8_FRONT.to_vec(),
                rear_n_s_per_m: TABLE_II_8_REAR.to_vec(),
            },
            "damping-table" => {
                let l = |k: &str| -> Result<Vec<f64>, InputError> {
                    list(field, k, get(k).ok_or_else(|| bad(field, k, "missing"))?)
                };
                Form::DampingTable {
                    speeds_kmh: l("speeds_kmh")?,
                    front_n_s_per_m: l("front")?,
                    rear_n_s_per_m: l("rear")?,
                }
            }
            "progressive-stiffness" => Form::ProgressiveStiffness {
                front_per_cm: num("front_per_cm")?,
                rear_per_cm: num("rear_per_cm")?,
            },
            "hysteretic-mount" => Form::HystereticMount {
                freq_hz: num("freq_hz")?,
                loss_factor: num("loss_factor")?,
            },
            "obstacle-heights" => Form::ObstacleHeights {
                heights_m: list(
                    field,
                    "heights_m",
                    get("heights_m").ok_or_else(|| bad(field, "heights_m", "missing"))?,
                )?,
            },
            _ => Form::PitchInertia {
                factor: num("factor")?,
            },
        };
        f.validate(field)?;
        Ok(f)
    }

    /// Physical validity of the values (the ranges of [`crate::limits::effect_param`] where a
    /// catalogue parameter is the same quantity).
    pub fn validate(&self, field: &str) -> Result<(), InputError> {
        let lim = |effect: &str, param: &str, key: &str, v: f64| -> Result<(), InputError> {
            crate::limits::effect_param(effect, param)
                .expect("a catalogue parameter")
                .check(&format!("{field}.{key}"), v)
                .map(|_| ())
        };
        match self {
            Form::DampingTable {
                speeds_kmh,
                front_n_s_per_m,
                rear_n_s_per_m,
            } => {
                if speeds_kmh.is_empty()
                    || speeds_kmh.len() != front_n_s_per_m.len()
                    || speeds_kmh.len() != rear_n_s_per_m.len()
                {
                    return Err(bad(
                        field,
                        format!(
                            "{} speeds, {} front, {} rear values",
                            speeds_kmh.len(),
                            front_n_s_per_m.len(),
                            rear_n_s_per_m.len()
                        ),
                        "speeds_kmh, front and rear need one value per speed",
                    ));
                }
                if speeds_kmh.windows(2).any(|w| w[1] <= w[0]) {
                    return Err(bad(
                        format!("{field}.speeds_kmh").as_str(),
                        format!("{speeds_kmh:?}"),
                        "speeds must increase strictly",
                    ));
                }
                for &v in speeds_kmh {
                    crate::limits::SPEED_KMH.check(&format!("{field}.speeds_kmh"), v)?;
                }
                for &c in front_n_s_per_m.iter().chain(rear_n_s_per_m) {
                    lim("speed-dependent-damping", "front_c10", "front/rear", c)?;
                }
            }
            Form::ProgressiveStiffness {
                front_per_cm,
                rear_per_cm,
            } => {
                for (k, g) in [("front_per_cm", front_per_cm), ("rear_per_cm", rear_per_cm)] {
                    if !(-0.2..=0.5).contains(g) {
                        return Err(bad(
                            format!("{field}.{k}").as_str(),
                            g,
                            "expected a gain in [-0.2, 0.5] per cm of deflection (a law stiffer by up to 50 % per cm)",
                        ));
                    }
                }
            }
            Form::HystereticMount {
                freq_hz,
                loss_factor,
            } => {
                lim("sensor-mount-resonance", "freq_hz", "freq_hz", *freq_hz)?;
                if !(0.01..=2.0).contains(loss_factor) {
                    return Err(bad(
                        format!("{field}.loss_factor").as_str(),
                        loss_factor,
                        "expected a loss factor in [0.01, 2]",
                    ));
                }
            }
            Form::ObstacleHeights { heights_m } => {
                if heights_m.is_empty() {
                    return Err(bad(field, "heights_m", "at least one height"));
                }
                for &h in heights_m {
                    lim("obstacle-height", "height_m", "heights_m", h)?;
                }
            }
            Form::PitchInertia { factor } => {
                if !(0.5..=2.0).contains(factor) {
                    return Err(bad(
                        format!("{field}.factor").as_str(),
                        factor,
                        "expected a factor in [0.5, 2] on the pitch inertia",
                    ));
                }
            }
        }
        Ok(())
    }

    /// `name:key=value,...` (the `--form` syntax).
    pub fn describe(&self) -> String {
        let l = |v: &[f64]| {
            v.iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join("/")
        };
        match self {
            Form::DampingTable {
                speeds_kmh,
                front_n_s_per_m,
                rear_n_s_per_m,
            } => format!(
                "damping-table:speeds_kmh={},front={},rear={}",
                l(speeds_kmh),
                l(front_n_s_per_m),
                l(rear_n_s_per_m)
            ),
            Form::ProgressiveStiffness {
                front_per_cm,
                rear_per_cm,
            } => format!(
                "progressive-stiffness:front_per_cm={front_per_cm},rear_per_cm={rear_per_cm}"
            ),
            Form::HystereticMount {
                freq_hz,
                loss_factor,
            } => format!("hysteretic-mount:freq_hz={freq_hz},loss_factor={loss_factor}"),
            Form::ObstacleHeights { heights_m } => {
                format!("obstacle-heights:heights_m={}", l(heights_m))
            }
            Form::PitchInertia { factor } => format!("pitch-inertia:factor={factor}"),
        }
    }

    /// The truck of run `run` (from 1) at `speed_kmh`, with this form applied to what acts on
    /// the equations of motion (the mount acts on the signal: [`Form::apply_signal`]).
    pub fn apply_truck(&self, mut truck: Truck, speed_kmh: f64, run: usize) -> Truck {
        match self {
            Form::DampingTable {
                speeds_kmh,
                front_n_s_per_m,
                rear_n_s_per_m,
            } => {
                // The catalogue effect at zero slope and curvature carries the table's value at this speed.
                let e = Effect {
                    name: "speed-dependent-damping".into(),
                    values: vec![
                        table(speeds_kmh, front_n_s_per_m, speed_kmh),
                        0.0,
                        table(speeds_kmh, rear_n_s_per_m, speed_kmh),
                        0.0,
                        0.0,
                        0.0,
                    ],
                };
                truck.effects.0.push(e);
            }
            Form::ProgressiveStiffness {
                front_per_cm,
                rear_per_cm,
            } => {
                for (t, g) in [
                    (&mut truck.tires.front, *front_per_cm),
                    (&mut truck.tires.rear, *rear_per_cm),
                ] {
                    // g per cm is 100 g per m: c2' = c2 + g c1, c3' = c3 + g c2 in SI.
                    let gm = 100.0 * g;
                    let l = &mut t.law;
                    let (c1, c2) = (l.c1_n_per_m, l.c2_n_per_m2);
                    l.c2_n_per_m2 = c2 + gm * c1;
                    l.c3_n_per_m3 += gm * c2;
                }
            }
            Form::ObstacleHeights { heights_m } => {
                let h = heights_m[(run.max(1) - 1) % heights_m.len()];
                truck.effects.0.push(Effect {
                    name: "obstacle-height".into(),
                    values: vec![h],
                });
            }
            Form::PitchInertia { factor } => {
                truck.vehicle.pitch_inertia_kg_m2 *= factor;
            }
            Form::HystereticMount { .. } => {}
        }
        truck
    }

    /// The measured signal through this form's sensor (only the hysteretic mount acts here).
    pub fn apply_signal(&self, a: &mut [f64], dt_s: f64) {
        let Form::HystereticMount {
            freq_hz,
            loss_factor,
        } = self
        else {
            return;
        };
        // Zero-padded to twice the length: the circular convolution does not wrap the decay
        // onto the quiet head of the record.
        let n = (2 * a.len()).next_power_of_two();
        let mut re = vec![0.0; n];
        let mut im = vec![0.0; n];
        re[..a.len()].copy_from_slice(a);
        fft(&mut re, &mut im);
        let df = 1.0 / (n as f64 * dt_s);
        let eta = *loss_factor;
        for k in 0..n {
            // Signed frequency: H(−f) = conj(H(f)) keeps the output real.
            let kk = if k <= n / 2 {
                k as f64
            } else {
                k as f64 - n as f64
            };
            let r = (kk * df / freq_hz).powi(2);
            let (hr, hi) = {
                // (1 + iη) / ((1 − r) + iη·sign)
                let s = if kk < 0.0 { -1.0 } else { 1.0 };
                let (nr, ni) = (1.0, s * eta);
                let (dr, di) = (1.0 - r, s * eta);
                let d = dr * dr + di * di;
                ((nr * dr + ni * di) / d, (ni * dr - nr * di) / d)
            };
            let (x, y) = (re[k], im[k]);
            re[k] = x * hr - y * hi;
            im[k] = x * hi + y * hr;
        }
        // Inverse by conjugation.
        for v in im.iter_mut() {
            *v = -*v;
        }
        fft(&mut re, &mut im);
        for (k, v) in a.iter_mut().enumerate() {
            *v = re[k] / n as f64;
        }
    }
}

/// Piecewise-linear interpolation of `ys` over `xs`, extended along the end segments, ≥ 0.
fn table(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    if xs.len() == 1 {
        return ys[0].max(0.0);
    }
    let k = match xs.iter().position(|&v| v > x) {
        Some(0) => 0,
        Some(k) => k - 1,
        None => xs.len() - 2,
    }
    .min(xs.len() - 2);
    let t = (x - xs[k]) / (xs[k + 1] - xs[k]);
    (ys[k] + t * (ys[k + 1] - ys[k])).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_interpolates_and_extends() {
        let (x, y) = (TABLE_II_8_SPEEDS_KMH, TABLE_II_8_FRONT);
        assert_eq!(table(&x, &y, 10.0), 1350.0);
        assert!((table(&x, &y, 11.0) - 1212.5).abs() < 1e-9);
        // Beyond 12 km/h along the 10–12 segment (−137.5 per km/h), below 5 along 5–10.
        assert!((table(&x, &y, 15.0) - 662.5).abs() < 1e-9);
        assert!((table(&x, &y, 2.0) - 1830.0).abs() < 1e-9);
    }

    #[test]
    fn hysteretic_mount_passes_low_and_cuts_high_frequencies() {
        let dt = 1e-3;
        let n = 4000;
        let sine = |f: f64| -> Vec<f64> {
            (0..n)
                .map(|k| (2.0 * std::f64::consts::PI * f * k as f64 * dt).sin())
                .collect()
        };
        let rms = |v: &[f64]| (v[1000..3000].iter().map(|x| x * x).sum::<f64>() / 2000.0).sqrt();
        let m = Form::HystereticMount {
            freq_hz: 20.0,
            loss_factor: 0.2,
        };
        for (f, gain) in [(1.0, 1.0), (20.0, (1.04f64).sqrt() / 0.2), (100.0, 0.0425)] {
            let mut a = sine(f);
            let r0 = rms(&a);
            m.apply_signal(&mut a, dt);
            let g = rms(&a) / r0;
            // |H| = √(1 + η²) / √((1 − r)² + η²): 1 at 1 Hz, 5.10 at f_n, 0.0425 at 5 f_n.
            assert!(
                (g / gain - 1.0).abs() < 0.03,
                "{f} Hz: gain {g}, expected {gain}"
            );
        }
    }

    #[test]
    fn parse_describe_round_trip_and_errors() {
        for t in [
            "damping-table:speeds_kmh=5/10/12,front=1650/1350/1075,rear=1400/1225/1225",
            "progressive-stiffness:front_per_cm=0.05,rear_per_cm=0.02",
            "hysteretic-mount:freq_hz=15,loss_factor=0.2",
            "obstacle-heights:heights_m=0.012/0.015",
            "pitch-inertia:factor=1.3",
        ] {
            assert_eq!(Form::parse(t, "--form").unwrap().describe(), t);
        }
        assert_eq!(
            Form::parse("damping-table", "--form").unwrap(),
            Form::parse(
                "damping-table:speeds_kmh=5/10/12,front=1650/1350/1075,rear=1400/1225/1225",
                "--form"
            )
            .unwrap()
        );
        for (t, says) in [
            ("wobble", "unknown form"),
            ("hysteretic-mount:freq_hz=15", "loss_factor"),
            (
                "hysteretic-mount:freq_hz=15,loss_factor=0.2,zeta=1",
                "unknown key",
            ),
            (
                "damping-table:speeds_kmh=5/10,front=1,rear=1/2",
                "one value per speed",
            ),
            (
                "damping-table:speeds_kmh=10/5,front=1/2,rear=1/2",
                "increase",
            ),
            ("obstacle-heights:heights_m=0.012/x", "not a finite number"),
            ("obstacle-heights:heights_m=0.5", "heights_m"),
            ("pitch-inertia:factor=9", "factor"),
        ] {
            let e = Form::parse(t, "--form").unwrap_err().to_string();
            assert!(e.contains(says), "{t}: {e}");
        }
    }
}
