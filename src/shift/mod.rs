//! A driver's day (docs/model.md#shift): a shift of segments, each with its hours, its payload,
//! its floor, its speed distribution and its discrete events (obstacle crossings per hour),
//! evaluated at the seat surface into the day's A(8), VDV and hours to the Directive's values
//! ([`crate::exposure`]).
//!
//! A study file writes it as a `[shift]` table (docs/reference/study-files.md#shift); this module
//! parses it ([`RawShift`], every table denying unknown keys) and validates it into a [`Shift`]
//! whose invariants hold; [`Shift::evaluate`] scores one truck on it.

mod evaluate;

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

pub use evaluate::{EventDose, SegmentDose, ShiftDose, SpeedDose};

use crate::error::InputError;
use crate::floor::{Floor, FloorSpec};
use crate::limits;
use crate::road::{OBSTACLE_HEIGHT_M, OBSTACLE_LENGTH_M};
use crate::seat::Seat;

/// How a floor segment is simulated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FloorMethod {
    /// The time-domain reference ([`crate::sim::floor`]).
    #[default]
    Time,
    /// The linearised periodic response ([`crate::sim::spectral`]): within its stated tolerance
    /// of the reference while no wheel lifts (docs/model.md#floor).
    Spectral,
}

/// The `[shift]` table as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawShift {
    /// A built-in seat (`rigid`, `cushion`, `suspension`) or a seat file, relative to the study
    /// file (docs/model.md#seat).
    pub seat: String,
    /// `time` (default) or `spectral`.
    #[serde(default)]
    pub floor_method: FloorMethod,
    /// Travel before each floor record's evaluation window (s; default 5): the truck, seat and
    /// Wk filter settle from the static pose.
    #[serde(default = "default_warm_up")]
    pub warm_up_s: f64,
    /// The floors segments refer to, by name.
    pub floors: BTreeMap<String, FloorSpec>,
    /// The day's segments, in order.
    pub segments: Vec<RawSegment>,
}

fn default_warm_up() -> f64 {
    5.0
}

/// One segment of the day as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSegment {
    /// Name in reports.
    pub name: String,
    /// Duration (h); or give `share`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hours: Option<f64>,
    /// Share of the 8-h reference day (0..1): `hours = 8 share`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub share: Option<f64>,
    /// Payload carried in travel (kg; default 0, docs/model.md#payload).
    #[serde(default)]
    pub payload_kg: f64,
    /// Name of its floor in `floors`.
    pub floor: String,
    /// The speeds driven (km/h).
    pub speeds_kmh: Vec<f64>,
    /// Share of the floor time at each speed (default: equal); normalised to sum 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_shares: Option<Vec<f64>>,
    /// Discrete events: obstacle crossings per hour.
    #[serde(default)]
    pub events: Vec<RawEvent>,
}

/// An event as written: an obstacle crossed `per_hour` times an hour.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawEvent {
    /// Name in reports (`dock plate`, `door sill`...).
    pub name: String,
    /// Crossings per hour of the segment.
    pub per_hour: f64,
    /// Crossing speed (km/h).
    pub speed_kmh: f64,
    /// Obstacle height (m; default 0.01, EN 13059's).
    #[serde(default = "default_height")]
    pub height_m: f64,
    /// Obstacle length along the track (m; default 0.15, EN 13059's).
    #[serde(default = "default_length")]
    pub length_m: f64,
}

fn default_height() -> f64 {
    OBSTACLE_HEIGHT_M
}
fn default_length() -> f64 {
    OBSTACLE_LENGTH_M
}

/// A validated shift.
#[derive(Debug, Clone, PartialEq)]
pub struct Shift {
    /// The seat between the floor and the driver.
    pub seat: Seat,
    /// Where the seat came from (built-in name or resolved path).
    pub seat_source: String,
    /// How floor segments are simulated.
    pub floor_method: FloorMethod,
    /// Warm-up of each floor record (s).
    pub warm_up_s: f64,
    /// The segments, in order.
    pub segments: Vec<Segment>,
}

/// A validated segment.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Name in reports.
    pub name: String,
    /// Duration (h).
    pub hours: f64,
    /// Payload in travel (kg).
    pub payload_kg: f64,
    /// Name of its floor.
    pub floor_name: String,
    /// Its floor.
    pub floor: Floor,
    /// (speed km/h, share of the floor time), shares summing to 1.
    pub speeds: Vec<(f64, f64)>,
    /// Its events.
    pub events: Vec<Event>,
}

/// A validated event.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// Name in reports.
    pub name: String,
    /// Crossings per hour.
    pub per_hour: f64,
    /// Crossing speed (km/h).
    pub speed_kmh: f64,
    /// Obstacle height (m).
    pub height_m: f64,
    /// Obstacle length (m).
    pub length_m: f64,
}

/// A built-in seat or a seat file relative to `dir`, with where it came from (the built-in name
/// or the resolved path); an error names `field`.
pub fn resolve_seat(name: &str, dir: &Path, field: &str) -> Result<(Seat, String), InputError> {
    match Seat::builtin(name) {
        Some(s) => Ok((s, name.to_string())),
        None => {
            let p = dir.join(name);
            let s = Seat::load(&p).map_err(|e| InputError::new(field, name, e.to_string()))?;
            Ok((s, p.display().to_string()))
        }
    }
}

impl RawShift {
    /// Validate into a [`Shift`]; the seat file resolves against `dir`.
    pub fn validate(&self, dir: &Path) -> Result<Shift, InputError> {
        let (seat, seat_source) = resolve_seat(&self.seat, dir, "seat")?;
        let warm_up_s = limits::SHIFT_WARM_UP_S.check("warm_up_s", self.warm_up_s)?;
        let mut floors = BTreeMap::new();
        for (name, spec) in &self.floors {
            floors.insert(
                name.clone(),
                spec.resolve()
                    .map_err(|e| e.under(&format!("floors.{name}")))?,
            );
        }
        if self.segments.is_empty() {
            return Err(InputError::new(
                "segments",
                "[]",
                "a shift needs at least one segment",
            ));
        }
        let mut segments = vec![];
        let mut names = std::collections::BTreeSet::new();
        for (i, s) in self.segments.iter().enumerate() {
            let seg = s
                .validate(&floors)
                .map_err(|e| e.under(&format!("segments[{i}]")))?;
            if !names.insert(seg.name.clone()) {
                return Err(InputError::new(
                    format!("segments[{i}].name"),
                    &seg.name,
                    "segment names must be unique",
                ));
            }
            segments.push(seg);
        }
        let total: f64 = segments.iter().map(|s| s.hours).sum();
        if total > 24.0 {
            return Err(InputError::new(
                "segments",
                format!("{total} h"),
                "a day's segments add up to at most 24 h",
            ));
        }
        Ok(Shift {
            seat,
            seat_source,
            floor_method: self.floor_method,
            warm_up_s,
            segments,
        })
    }
}

impl Shift {
    /// Every segment's crossings fit in its hours for a truck of wheelbase `wheelbase_m`: each
    /// crossing's record (1 m of run-in to 2 s after the rear wheels are clear,
    /// docs/model.md#obstacle) is time taken from the floor.
    pub fn check_event_time(&self, wheelbase_m: f64) -> Result<(), InputError> {
        for (i, s) in self.segments.iter().enumerate() {
            let hours: f64 = s
                .events
                .iter()
                .map(|e| {
                    e.per_hour * s.hours * e.course().duration_s(e.speed_kmh / 3.6, wheelbase_m)
                        / 3600.0
                })
                .sum();
            if hours > s.hours {
                return Err(InputError::new(
                    format!("shift.segments[{i}].events"),
                    format!("{hours:.3} h of crossings"),
                    format!(
                        "the crossings' records take longer than the segment's {} h",
                        s.hours
                    ),
                ));
            }
        }
        Ok(())
    }
}

impl Event {
    /// The course of one crossing: its obstacle where the EN 13059 one lies.
    pub fn course(&self) -> crate::road::Course {
        let mut c = crate::road::Course::single_obstacle();
        c.obstacles[0].height_m = self.height_m;
        c.obstacles[0].length_m = self.length_m;
        c
    }
}

/// An element of a number list refused: named by the list's key (as the study file writes it),
/// its place in the reason.
fn element(field: &str, j: usize, r: Result<f64, InputError>) -> Result<f64, InputError> {
    r.map_err(|e| InputError {
        field: field.into(),
        reason: format!("{} (element {} of the list)", e.reason, j + 1),
        ..e
    })
}

impl RawSegment {
    fn validate(&self, floors: &BTreeMap<String, Floor>) -> Result<Segment, InputError> {
        if self.name.trim().is_empty() {
            return Err(InputError::new("name", "\"\"", "a segment needs a name"));
        }
        let hours = match (self.hours, self.share) {
            (Some(h), None) => limits::SEGMENT_HOURS.check("hours", h)?,
            (None, Some(s)) => limits::SEGMENT_SHARE.check("share", s)? * 8.0,
            (Some(_), Some(s)) => {
                return Err(InputError::new(
                    "share",
                    s,
                    "give either `hours` or `share`, not both",
                ))
            }
            (None, None) => {
                return Err(InputError::new(
                    "hours",
                    "",
                    "missing: give `hours` or `share`",
                ))
            }
        };
        limits::PAYLOAD_MASS_KG.check("payload_kg", self.payload_kg)?;
        let floor = floors.get(&self.floor).cloned().ok_or_else(|| {
            InputError::new(
                "floor",
                &self.floor,
                format!(
                    "no such floor: expected one of {}",
                    floors.keys().cloned().collect::<Vec<_>>().join(", ")
                ),
            )
        })?;
        if self.speeds_kmh.is_empty() {
            return Err(InputError::new("speeds_kmh", "[]", "at least one speed"));
        }
        for (j, &v) in self.speeds_kmh.iter().enumerate() {
            element(
                "speeds_kmh",
                j,
                crate::truck::validate_speed("speeds_kmh", v),
            )?;
        }
        let shares = match &self.speed_shares {
            None => vec![1.0; self.speeds_kmh.len()],
            Some(w) => {
                if w.len() != self.speeds_kmh.len() {
                    return Err(InputError::new(
                        "speed_shares",
                        w.len(),
                        format!("one share per speed: {} expected", self.speeds_kmh.len()),
                    ));
                }
                for (j, &x) in w.iter().enumerate() {
                    element(
                        "speed_shares",
                        j,
                        limits::OBJECTIVE_WEIGHT.check("speed_shares", x),
                    )?;
                }
                if w.iter().sum::<f64>() <= 0.0 {
                    return Err(InputError::new(
                        "speed_shares",
                        format!("{w:?}"),
                        "not all zero",
                    ));
                }
                w.clone()
            }
        };
        let sum: f64 = shares.iter().sum();
        let speeds = self
            .speeds_kmh
            .iter()
            .zip(&shares)
            .map(|(&v, &w)| (v, w / sum))
            .collect();
        let mut events = vec![];
        for (j, e) in self.events.iter().enumerate() {
            let f = |k: &str| format!("events[{j}].{k}");
            events.push(Event {
                name: e.name.clone(),
                per_hour: limits::EVENTS_PER_HOUR.check(&f("per_hour"), e.per_hour)?,
                speed_kmh: crate::truck::validate_speed(&f("speed_kmh"), e.speed_kmh)?,
                height_m: limits::EVENT_HEIGHT_M.check(&f("height_m"), e.height_m)?,
                length_m: limits::EVENT_LENGTH_M.check(&f("length_m"), e.length_m)?,
            });
        }
        Ok(Segment {
            name: self.name.clone(),
            hours,
            payload_kg: self.payload_kg,
            floor_name: self.floor.clone(),
            floor,
            speeds,
            events,
        })
    }
}
