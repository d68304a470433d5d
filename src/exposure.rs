//! Daily exposure to whole-body vibration (docs/model.md#exposure): the ISO 2631-1 energy-
//! equivalent composition of a day's periods into A(8), the fourth-power sum of their vibration
//! dose values into the day's VDV, and the hours until the exposure action and limit values of
//! Directive 2002/44/EC.
//!
//! A day is a list of [`Period`]s, each with its duration and the frequency-weighted RMS a_w and
//! the VDV it gives over that duration (at the seat surface, vertical axis). Then
//!
//! * `A(8) = √(Σ a_wi² T_i / T_0)`, `T_0` = 8 h (ISO 2631-1 §6.4.2 energy-equivalent composition,
//!   the Directive's Annex A.1);
//! * `VDV_day = (Σ VDV_i⁴)^(1/4)` (ISO 2631-1 §6.3.2: the VDV of successive periods);
//! * each period's share of the day's `A(8)²`: `a_wi² T_i / Σ a_wj² T_j` (shares add to 1);
//! * hours to a value: how long the day's mix (the same periods in the same proportions) may last
//!   before `A(8)` (`A(8) ∝ √T`) or the VDV (`VDV ∝ T^(1/4)`) reaches it.

use serde::{Deserialize, Serialize};

use crate::error::InputError;

/// The reference duration of A(8) (h): ISO 2631-1 §6.4.2, Directive 2002/44/EC Art. 2.
pub const REFERENCE_DAY_H: f64 = 8.0;
/// Daily exposure action value, whole body, A(8) (m/s²): Directive 2002/44/EC Art. 3.2(a).
pub const A8_ACTION_MS2: f64 = 0.5;
/// Daily exposure limit value, whole body, A(8) (m/s²): Directive 2002/44/EC Art. 3.2(b).
pub const A8_LIMIT_MS2: f64 = 1.15;
/// Daily exposure action value expressed as a VDV (m/s^1.75): Directive 2002/44/EC Art. 3.2(a).
pub const VDV_ACTION_MS175: f64 = 9.1;
/// Daily exposure limit value expressed as a VDV (m/s^1.75): Directive 2002/44/EC Art. 3.2(b).
pub const VDV_LIMIT_MS175: f64 = 21.0;

/// The Directive's four whole-body values, as one record a results file carries beside the
/// exposures judged against them (so that a reader, or the browser report, never restates them).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DirectiveValues {
    /// [`A8_ACTION_MS2`].
    pub a8_action_ms2: f64,
    /// [`A8_LIMIT_MS2`].
    pub a8_limit_ms2: f64,
    /// [`VDV_ACTION_MS175`].
    pub vdv_action_ms175: f64,
    /// [`VDV_LIMIT_MS175`].
    pub vdv_limit_ms175: f64,
}

/// Directive 2002/44/EC Art. 3.2, whole body: the values above.
pub const DIRECTIVE: DirectiveValues = DirectiveValues {
    a8_action_ms2: A8_ACTION_MS2,
    a8_limit_ms2: A8_LIMIT_MS2,
    vdv_action_ms175: VDV_ACTION_MS175,
    vdv_limit_ms175: VDV_LIMIT_MS175,
};

/// One period of the day: its duration and the weighted values over that duration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Period {
    /// Duration of the period over the day (h).
    pub hours: f64,
    /// Frequency-weighted RMS acceleration over the period (m/s²).
    pub aw_ms2: f64,
    /// Vibration dose value of the whole period (m/s^1.75).
    pub vdv_ms175: f64,
}

impl Period {
    /// A period of `hours` of a stationary vibration whose weighted record of `record_s`
    /// seconds gave `aw_ms2` and `record_vdv_ms175`: the RMS holds, and the fourth-power
    /// integral grows with the time, `VDV = VDV_record (T / T_record)^(1/4)` (ISO 2631-1 §6.3.2).
    pub fn stationary(hours: f64, aw_ms2: f64, record_vdv_ms175: f64, record_s: f64) -> Self {
        Period {
            hours,
            aw_ms2,
            vdv_ms175: record_vdv_ms175 * (hours * 3600.0 / record_s).powf(0.25),
        }
    }

    /// `count` repetitions of one event whose weighted record lasted `record_s` seconds and
    /// gave `aw_ms2` and `vdv_ms175`: the energies add (`a_w` holds over `count` records) and so
    /// do the fourth powers, `VDV = VDV_event · count^(1/4)`.
    pub fn repeated(count: f64, aw_ms2: f64, vdv_ms175: f64, record_s: f64) -> Self {
        Period {
            hours: count * record_s / 3600.0,
            aw_ms2,
            vdv_ms175: vdv_ms175 * count.powf(0.25),
        }
    }

    /// The period's energy `a_w² T` (m² s⁻⁴ h).
    pub fn energy(&self) -> f64 {
        self.aw_ms2 * self.aw_ms2 * self.hours
    }

    fn validate(&self, field: &str) -> Result<(), InputError> {
        for (name, v) in [
            ("hours", self.hours),
            ("aw_ms2", self.aw_ms2),
            ("vdv_ms175", self.vdv_ms175),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(InputError::new(
                    format!("{field}.{name}"),
                    v,
                    "must be finite and non-negative",
                ));
            }
        }
        Ok(())
    }
}

/// A day's exposure from its periods.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DailyExposure {
    /// Total exposure time of the day (h).
    pub hours: f64,
    /// Daily exposure A(8) (m/s²).
    pub a8_ms2: f64,
    /// The day's vibration dose value (m/s^1.75).
    pub vdv_day_ms175: f64,
    /// Hours of the day's mix until A(8) reaches the action value (`None`: never, no vibration).
    pub hours_to_action_h: Option<f64>,
    /// Hours of the day's mix until A(8) reaches the limit value.
    pub hours_to_limit_h: Option<f64>,
    /// Hours of the day's mix until the VDV reaches the action value.
    pub hours_to_vdv_action_h: Option<f64>,
    /// Hours of the day's mix until the VDV reaches the limit value.
    pub hours_to_vdv_limit_h: Option<f64>,
    /// Each period's share of `A(8)²`, in the order given (they add to 1; all 0 with no
    /// vibration).
    pub shares: Vec<f64>,
}

impl DailyExposure {
    /// Compose a day from its periods (at least one; each with finite non-negative values).
    pub fn compose(periods: &[Period]) -> Result<Self, InputError> {
        if periods.is_empty() {
            return Err(InputError::new(
                "periods",
                "[]",
                "a day needs at least one period",
            ));
        }
        for (i, p) in periods.iter().enumerate() {
            p.validate(&format!("periods[{i}]"))?;
        }
        let hours: f64 = periods.iter().map(|p| p.hours).sum();
        let energy: f64 = periods.iter().map(Period::energy).sum();
        let fourth: f64 = periods.iter().map(|p| p.vdv_ms175.powi(4)).sum();
        let a8 = (energy / REFERENCE_DAY_H).sqrt();
        let vdv = fourth.powf(0.25);
        // A(8) grows as √T for the same mix: T = T_day (value / A8)²; the VDV as T^(1/4):
        // T = T_day (value / VDV)⁴.
        let to_a8 = |value: f64| (a8 > 0.0).then(|| hours * (value / a8).powi(2));
        let to_vdv = |value: f64| (vdv > 0.0).then(|| hours * (value / vdv).powi(4));
        Ok(DailyExposure {
            hours,
            a8_ms2: a8,
            vdv_day_ms175: vdv,
            hours_to_action_h: to_a8(A8_ACTION_MS2),
            hours_to_limit_h: to_a8(A8_LIMIT_MS2),
            hours_to_vdv_action_h: to_vdv(VDV_ACTION_MS175),
            hours_to_vdv_limit_h: to_vdv(VDV_LIMIT_MS175),
            shares: periods
                .iter()
                .map(|p| {
                    if energy > 0.0 {
                        p.energy() / energy
                    } else {
                        0.0
                    }
                })
                .collect(),
        })
    }

    /// The value a front end prints when a limit is never reached.
    pub fn hours_text(h: Option<f64>) -> String {
        match h {
            Some(h) if h >= 1000.0 => format!("{h:.3e}"),
            Some(h) => format!("{h:.2}"),
            None => "never".into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn day(periods: &[(f64, f64)]) -> DailyExposure {
        let p: Vec<Period> = periods
            .iter()
            .map(|&(h, a)| Period {
                hours: h,
                aw_ms2: a,
                vdv_ms175: 0.0,
            })
            .collect();
        DailyExposure::compose(&p).unwrap()
    }

    /// ISO 2631-1 §6.4.2 worked by hand: 1.0 m/s² for 2 h is √(1 · 2 / 8) = 0.5 m/s² A(8), so
    /// exactly the action value after 2 h; the limit 1.15 after 8 · 1.15² = 10.58 h (√(T / 8) = 1.15).
    #[test]
    fn one_metre_per_second_squared_for_two_hours_is_the_action_value() {
        let d = day(&[(2.0, 1.0)]);
        assert_eq!(d.a8_ms2, 0.5);
        assert!((d.hours_to_action_h.unwrap() - 2.0).abs() < 1e-12);
        assert!((d.hours_to_limit_h.unwrap() - 10.58).abs() < 1e-12);
        assert_eq!(d.shares, vec![1.0]);
    }

    /// Two periods: 0.8 m/s² for 3 h and 0.3 m/s² for 5 h give A(8)² = (1.92 + 0.45) / 8 =
    /// 0.29625; shares 1.92 / 2.37 and 0.45 / 2.37. The same mix for T h gives A(8)² = 0.29625
    /// T / 8, which reaches 0.25 at T = 6.751 h.
    #[test]
    fn periods_compose_by_energy_and_their_shares_add_to_one() {
        let d = day(&[(3.0, 0.8), (5.0, 0.3)]);
        assert!((d.a8_ms2 - 0.29625f64.sqrt()).abs() < 1e-15);
        assert!((d.shares[0] - 1.92 / 2.37).abs() < 1e-15);
        assert!((d.shares[1] - 0.45 / 2.37).abs() < 1e-15);
        assert!((d.shares.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        assert!((d.hours_to_action_h.unwrap() - 8.0 * 0.25 / 0.29625).abs() < 1e-12);
        assert_eq!(d.hours, 8.0);
    }

    /// The VDV of a sinusoid of amplitude A over T s is (3 A⁴ T / 8)^(1/4) (∫ sin⁴ = 3T/8); the
    /// day's VDV of N equal events is N^(1/4) times one event's; a stationary signal's VDV grows
    /// as T^(1/4). Checked against `criteria::iso2631::weighted_values` on a sampled sinusoid.
    #[test]
    fn vdv_of_a_sinusoid_and_of_repeated_events() {
        let (amp, f, dt, t) = (2.0, 4.0, 1e-4, 10.0);
        let n = (t / dt) as usize + 1;
        let w: Vec<f64> = (0..n)
            .map(|k| amp * (2.0 * std::f64::consts::PI * f * k as f64 * dt).sin())
            .collect();
        let v = crate::criteria::iso2631::weighted_values(&w, dt);
        let exact = (3.0 * amp.powi(4) * t / 8.0).powf(0.25);
        // Trapezoidal rule on whole periods of a smooth periodic signal: exact to rounding.
        assert!(
            (v.vdv_ms175 - exact).abs() < 1e-9 * exact,
            "{} vs {exact}",
            v.vdv_ms175
        );
        assert!((v.aw_ms2 - amp / 2f64.sqrt()).abs() < 1e-9);

        let one = Period {
            hours: t / 3600.0,
            aw_ms2: v.aw_ms2,
            vdv_ms175: v.vdv_ms175,
        };
        let sixteen = Period::repeated(16.0, v.aw_ms2, v.vdv_ms175, t);
        assert!((sixteen.vdv_ms175 - 2.0 * v.vdv_ms175).abs() < 1e-12);
        let d = DailyExposure::compose(&[one; 16]).unwrap();
        assert!((d.vdv_day_ms175 - sixteen.vdv_ms175).abs() < 1e-12);
        assert!((d.a8_ms2 - DailyExposure::compose(&[sixteen]).unwrap().a8_ms2).abs() < 1e-15);
        // An hour of the stationary signal: VDV = VDV_10s · 360^(1/4).
        let hour = Period::stationary(1.0, v.aw_ms2, v.vdv_ms175, t);
        assert!((hour.vdv_ms175 - exact * 360f64.powf(0.25)).abs() < 1e-9 * exact);
        // The hours to the VDV action value: VDV(T) = VDV_h T^(1/4) = 9.1.
        let d = DailyExposure::compose(&[hour]).unwrap();
        let t_action = (VDV_ACTION_MS175 / hour.vdv_ms175).powi(4);
        assert!((d.hours_to_vdv_action_h.unwrap() - t_action).abs() < 1e-9 * t_action);
    }

    #[test]
    fn no_vibration_never_reaches_a_value() {
        let d = day(&[(8.0, 0.0)]);
        assert_eq!(d.a8_ms2, 0.0);
        assert_eq!(d.hours_to_action_h, None);
        assert_eq!(d.shares, vec![0.0]);
        assert_eq!(DailyExposure::hours_text(None), "never");
    }

    #[test]
    fn bad_periods_are_refused_by_name() {
        assert!(DailyExposure::compose(&[]).is_err());
        let e = DailyExposure::compose(&[Period {
            hours: 1.0,
            aw_ms2: f64::NAN,
            vdv_ms175: 0.0,
        }])
        .unwrap_err();
        assert_eq!(e.field, "periods[0].aw_ms2");
    }
}
