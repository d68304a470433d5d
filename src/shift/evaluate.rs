//! One truck on a shift: every floor record and every event simulated (in parallel, collected in
//! order), put through the seat, weighted by Wk and composed into the day (docs/model.md#shift).

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::{FloorMethod, Segment, Shift};
use crate::criteria::iso2631::{evaluate_from, WeightedValues};
use crate::error::{Error, InputError, SimError};
use crate::exposure::{DailyExposure, Period};
use crate::road::Course;
use crate::sim::{self, Equilibrium, SimParams};
use crate::truck::Truck;
use crate::vehicle::Payload;

/// One speed of a segment's floor time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpeedDose {
    /// Speed (km/h).
    pub speed_kmh: f64,
    /// Hours of the day at this speed on the floor.
    pub hours: f64,
    /// a_w at the seat surface (m/s²).
    pub aw_ms2: f64,
    /// VDV at the seat surface over those hours (m/s^1.75).
    pub vdv_ms175: f64,
    /// a_w at the seat base, the truck's floor (m/s²).
    pub floor_aw_ms2: f64,
    /// Length of the evaluated record: one period of the floor (s).
    pub record_s: f64,
    /// Smallest ground deflection of each wheel in the record (m; negative: it lifted); `None`
    /// on the spectral path.
    pub min_deflection_m: Option<[f64; 4]>,
    /// Time each wheel spent in the air in the record (s); `None` on the spectral path.
    pub air_time_s: Option<[f64; 4]>,
    /// End-stop contacts of a suspension seat in the record.
    pub end_stop_contacts: Option<usize>,
}

/// One kind of event of a segment, over the whole segment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EventDose {
    /// Its name.
    pub name: String,
    /// Crossings in the segment.
    pub count: f64,
    /// Crossing speed (km/h).
    pub speed_kmh: f64,
    /// Hours its records take (count × record).
    pub hours: f64,
    /// a_w at the seat surface over one crossing's record (m/s²).
    pub aw_ms2: f64,
    /// VDV at the seat surface of all crossings (m/s^1.75).
    pub vdv_ms175: f64,
    /// a_w at the seat base over one crossing's record (m/s²).
    pub floor_aw_ms2: f64,
    /// One crossing's record (s): 1 m of run-in to 2 s after the rear wheels are clear.
    pub record_s: f64,
    /// End-stop contacts of a suspension seat in one crossing's record.
    pub end_stop_contacts: Option<usize>,
}

/// One segment of the day.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SegmentDose {
    /// Its name.
    pub name: String,
    /// Its hours.
    pub hours: f64,
    /// Energy-equivalent a_w over the segment at the seat surface (m/s²).
    pub aw_ms2: f64,
    /// VDV of the segment at the seat surface (m/s^1.75).
    pub vdv_ms175: f64,
    /// Its share of the day's A(8)² (the shares add to 1).
    pub share: f64,
    /// Energy-equivalent a_w over the segment at the seat base (m/s²).
    pub floor_aw_ms2: f64,
    /// SEAT factor of the segment: a_w at the surface over a_w at the base (ISO 10326-1).
    pub seat_factor: f64,
    /// Its floor time, speed by speed.
    pub speeds: Vec<SpeedDose>,
    /// Its events.
    pub events: Vec<EventDose>,
}

/// A truck's day.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShiftDose {
    /// Daily exposure A(8) at the seat surface (m/s²).
    pub a8_ms2: f64,
    /// The day's VDV at the seat surface (m/s^1.75).
    pub vdv_day_ms175: f64,
    /// Hours of this day's mix until A(8) reaches 0.5 m/s² (`null`: never).
    pub hours_to_action_h: Option<f64>,
    /// Hours until A(8) reaches 1.15 m/s².
    pub hours_to_limit_h: Option<f64>,
    /// Hours until the VDV reaches 9.1 m/s^1.75.
    pub hours_to_vdv_action_h: Option<f64>,
    /// Hours until the VDV reaches 21 m/s^1.75.
    pub hours_to_vdv_limit_h: Option<f64>,
    /// A(8) at the seat base (m/s²): the day on a rigid seat.
    pub floor_a8_ms2: f64,
    /// The day's SEAT factor: A(8) at the surface over A(8) at the base.
    pub seat_factor: f64,
    /// The segments, in the shift's order.
    pub segments: Vec<SegmentDose>,
}

/// What one job measured: seat-surface and seat-base values over its record.
struct Measured {
    seat: WeightedValues,
    floor: WeightedValues,
    record_s: f64,
    min_deflection_m: Option<[f64; 4]>,
    air_time_s: Option<[f64; 4]>,
    end_stop_contacts: Option<usize>,
}

#[derive(Clone, Copy)]
enum Job {
    /// (segment, speed index).
    Floor(usize, usize),
    /// (segment, event index).
    Event(usize, usize),
}

/// A segment's truck, pose and floor tracks.
struct Prepared {
    truck: Truck,
    eq: Equilibrium,
    print_m: [f64; 2],
    tracks: [sim::floor::AxleTracks; 2],
}

impl Shift {
    /// How many independent simulations one evaluation runs.
    pub fn runs(&self) -> usize {
        self.segments
            .iter()
            .map(|s| s.speeds.len() + s.events.len())
            .sum()
    }

    /// `truck` (unladen: each segment adds its payload) driven through the shift. Every run is
    /// independent and deterministic, so the result is the same bits whatever the thread count.
    pub fn evaluate(&self, truck: &Truck, sim: &SimParams) -> Result<ShiftDose, Error> {
        self.evaluate_observed(truck, sim, &|| {})
    }

    /// [`Shift::evaluate`], calling `done` after each run (the CLI's progress bar).
    pub fn evaluate_observed(
        &self,
        truck: &Truck,
        sim: &SimParams,
        done: &(dyn Fn() + Sync),
    ) -> Result<ShiftDose, Error> {
        // The seat record alone is used: without contact statistics (or traces) an event's
        // record is the same bits whoever calls (a design problem keeps them on for its
        // constraints' sweeps).
        let sim = &SimParams {
            contact_stats: false,
            record_wheels: false,
            ..*sim
        };
        let prepared = self
            .segments
            .iter()
            .map(|s| self.prepare(truck, s))
            .collect::<Result<Vec<_>, SimError>>()?;
        let mut jobs = vec![];
        for (i, s) in self.segments.iter().enumerate() {
            jobs.extend((0..s.speeds.len()).map(|j| Job::Floor(i, j)));
            jobs.extend((0..s.events.len()).map(|j| Job::Event(i, j)));
        }
        let measured: Vec<Result<Measured, Error>> = jobs
            .par_iter()
            .map(|&job| {
                let m = self.run(job, &prepared, sim);
                done();
                m
            })
            .collect();
        let mut measured = measured.into_iter();
        let mut segments = vec![];
        let (mut seat_periods, mut floor_periods) = (vec![], vec![]);
        for s in &self.segments {
            let floor_runs: Vec<Measured> = (0..s.speeds.len())
                .map(|_| measured.next().expect("one result per job"))
                .collect::<Result<_, _>>()?;
            let event_runs: Vec<Measured> = (0..s.events.len())
                .map(|_| measured.next().expect("one result per job"))
                .collect::<Result<_, _>>()?;
            let d = compose_segment(s, &floor_runs, &event_runs)?;
            seat_periods.push(Period {
                hours: d.hours,
                aw_ms2: d.aw_ms2,
                vdv_ms175: d.vdv_ms175,
            });
            floor_periods.push(Period {
                hours: d.hours,
                aw_ms2: d.floor_aw_ms2,
                vdv_ms175: 0.0,
            });
            segments.push(d);
        }
        let day = DailyExposure::compose(&seat_periods)?;
        let floor_day = DailyExposure::compose(&floor_periods)?;
        for (seg, share) in segments.iter_mut().zip(&day.shares) {
            seg.share = *share;
        }
        Ok(ShiftDose {
            a8_ms2: day.a8_ms2,
            vdv_day_ms175: day.vdv_day_ms175,
            hours_to_action_h: day.hours_to_action_h,
            hours_to_limit_h: day.hours_to_limit_h,
            hours_to_vdv_action_h: day.hours_to_vdv_action_h,
            hours_to_vdv_limit_h: day.hours_to_vdv_limit_h,
            floor_a8_ms2: floor_day.a8_ms2,
            seat_factor: ratio(day.a8_ms2, floor_day.a8_ms2),
            segments,
        })
    }

    fn prepare(&self, truck: &Truck, s: &Segment) -> Result<Prepared, SimError> {
        let mut t = truck.clone();
        t.vehicle = t
            .vehicle
            .with_payload((s.payload_kg > 0.0).then(|| Payload::travel(s.payload_kg)));
        let eq = t.equilibrium()?;
        let model = t.model(&Course::flat(), 10.0);
        let print_m = sim::floor::static_print_lengths_m(&model, &eq);
        let tracks = [
            s.floor.track_pair(print_m[0]),
            s.floor.track_pair(print_m[1]),
        ];
        Ok(Prepared {
            truck: t,
            eq,
            print_m,
            tracks,
        })
    }

    fn run(&self, job: Job, prepared: &[Prepared], sim: &SimParams) -> Result<Measured, Error> {
        match job {
            Job::Floor(i, j) => {
                let s = &self.segments[i];
                let p = &prepared[i];
                let speed = s.speeds[j].0;
                let model = p.truck.model(&Course::flat(), speed);
                let (record, start, dt, min_d, air) = match self.floor_method {
                    FloorMethod::Time => {
                        let r =
                            sim::floor::simulate(&model, &p.eq, &p.tracks, self.warm_up_s, sim)?;
                        let (min_d, air) = (r.min_deflection_m, r.air_time_s);
                        (
                            r.seat_accel_ms2,
                            r.window_start,
                            r.dt_s,
                            Some(min_d),
                            Some(air),
                        )
                    }
                    FloorMethod::Spectral => {
                        let r = sim::spectral::periodic_response(
                            &model,
                            &p.eq,
                            &s.floor,
                            p.print_m,
                            sim.sample_rate_hz,
                        );
                        // The period's last `warm_up_s` before it (the record is periodic):
                        // the seat and the Wk filter settle over them, as in the time domain.
                        let n = r.seat_accel_ms2.len();
                        let w = ((self.warm_up_s / r.dt_s).round() as usize).min(n);
                        let record = r.seat_accel_ms2[n - w..]
                            .iter()
                            .chain(&r.seat_accel_ms2)
                            .copied()
                            .collect();
                        (record, w, r.dt_s, None, None)
                    }
                };
                self.measure(&record, start, dt, speed, min_d, air)
            }
            Job::Event(i, j) => {
                let e = &self.segments[i].events[j];
                let p = &prepared[i];
                let r = p.truck.simulate(&e.course(), e.speed_kmh, &p.eq, sim)?;
                self.measure(&r.seat_accel_ms2, 0, r.dt_s, e.speed_kmh, None, None)
            }
        }
    }

    /// The seat on a record, and the weighted values of its surface and base from `start` on.
    fn measure(
        &self,
        record: &[f64],
        start: usize,
        dt: f64,
        speed_kmh: f64,
        min_deflection_m: Option<[f64; 4]>,
        air_time_s: Option<[f64; 4]>,
    ) -> Result<Measured, Error> {
        let seat = self
            .seat
            .surface_acceleration(record, dt)
            .map_err(|e| SimError::Diverged {
                speed_kmh,
                time_s: 0.0,
                wheel: None,
                reason: format!("seat: {e}"),
            })?;
        Ok(Measured {
            seat: evaluate_from(&seat.surface_accel_ms2, dt, start),
            floor: evaluate_from(record, dt, start),
            record_s: (record.len() - start).saturating_sub(1) as f64 * dt,
            min_deflection_m,
            air_time_s,
            end_stop_contacts: seat.suspension.map(|u| u.end_stop_contacts),
        })
    }
}

fn ratio(a: f64, b: f64) -> f64 {
    if b > 0.0 {
        a / b
    } else {
        1.0
    }
}

/// A segment from its floor records (one per speed) and its events' records.
fn compose_segment(
    s: &Segment,
    floor: &[Measured],
    events: &[Measured],
) -> Result<SegmentDose, Error> {
    let mut event_doses = vec![];
    let (mut seat_p, mut base_p) = (vec![], vec![]);
    for (e, m) in s.events.iter().zip(events) {
        let count = e.per_hour * s.hours;
        let p = Period::repeated(count, m.seat.aw_ms2, m.seat.vdv_ms175, m.record_s);
        base_p.push(Period::repeated(count, m.floor.aw_ms2, 0.0, m.record_s));
        event_doses.push(EventDose {
            name: e.name.clone(),
            count,
            speed_kmh: e.speed_kmh,
            hours: p.hours,
            aw_ms2: m.seat.aw_ms2,
            vdv_ms175: p.vdv_ms175,
            floor_aw_ms2: m.floor.aw_ms2,
            record_s: m.record_s,
            end_stop_contacts: m.end_stop_contacts,
        });
        seat_p.push(p);
    }
    let event_hours: f64 = event_doses.iter().map(|e| e.hours).sum();
    let floor_hours = s.hours - event_hours;
    if floor_hours < 0.0 {
        return Err(InputError::new(
            format!("segments.{}.events", s.name),
            format!("{event_hours:.3} h of crossings"),
            format!(
                "the crossings' records take longer than the segment's {} h",
                s.hours
            ),
        )
        .into());
    }
    let mut speed_doses = vec![];
    for (&(speed, share), m) in s.speeds.iter().zip(floor) {
        let hours = floor_hours * share;
        let p = Period::stationary(hours, m.seat.aw_ms2, m.seat.vdv_ms175, m.record_s);
        base_p.push(Period::stationary(hours, m.floor.aw_ms2, 0.0, m.record_s));
        speed_doses.push(SpeedDose {
            speed_kmh: speed,
            hours,
            aw_ms2: m.seat.aw_ms2,
            vdv_ms175: p.vdv_ms175,
            floor_aw_ms2: m.floor.aw_ms2,
            record_s: m.record_s,
            min_deflection_m: m.min_deflection_m,
            air_time_s: m.air_time_s,
            end_stop_contacts: m.end_stop_contacts,
        });
        seat_p.push(p);
    }
    let energy = |p: &[Period]| p.iter().map(Period::energy).sum::<f64>();
    let aw = |p: &[Period]| {
        if s.hours > 0.0 {
            (energy(p) / s.hours).sqrt()
        } else {
            0.0
        }
    };
    let (seat_aw, base_aw) = (aw(&seat_p), aw(&base_p));
    Ok(SegmentDose {
        name: s.name.clone(),
        hours: s.hours,
        aw_ms2: seat_aw,
        vdv_ms175: seat_p
            .iter()
            .map(|p| p.vdv_ms175.powi(4))
            .sum::<f64>()
            .powf(0.25),
        share: 0.0,
        floor_aw_ms2: base_aw,
        seat_factor: ratio(seat_aw, base_aw),
        speeds: speed_doses,
        events: event_doses,
    })
}
