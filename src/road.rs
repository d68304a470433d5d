//! The test track: obstacles and the extent of a run [R §III-1] (docs/model.md#obstacle).

use serde::{Deserialize, Serialize};

pub use crate::tire::Obstacle;

/// Obstacle length l (m) of EN 13059 [R §III-1].
pub const OBSTACLE_LENGTH_M: f64 = 0.15;
/// Obstacle height h (m) of EN 13059 [R §III-1].
pub const OBSTACLE_HEIGHT_M: f64 = 0.01;
/// Distance between the two EN 13059 obstacles (m) [R §III-1], leading edge to leading edge.
pub const EN13059_SPACING_M: f64 = 10.0;

/// Where a run starts and stops, and what lies on the track.
///
/// The front wheel centres start `run_in_m` before the first obstacle's leading edge [A6 elan];
/// the record ends `settle_s` after the rear wheel centres are `run_out_m` past the last
/// obstacle's trailing edge (docs/model.md#obstacle). Track coordinates: x = 0 at the first leading
/// edge.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Course {
    /// The obstacles along the track, leading edges in increasing order.
    pub obstacles: Vec<Obstacle>,
    /// How far the front wheel centres start before the first leading edge (m; 1.0, App. 6 `elan`).
    pub run_in_m: f64,
    /// How far past the last trailing edge the rear wheel centres go before the settling time
    /// starts (m; 0.3).
    pub run_out_m: f64,
    /// Free decay recorded after that (s; 2.0).
    pub settle_s: f64,
}

impl Course {
    /// One 1 × 15 cm obstacle: the γRMS run (docs/model.md#obstacle).
    pub fn single_obstacle() -> Self {
        Course {
            obstacles: vec![Obstacle {
                start_m: 0.0,
                length_m: OBSTACLE_LENGTH_M,
                height_m: OBSTACLE_HEIGHT_M,
            }],
            run_in_m: 1.0,
            run_out_m: 0.3,
            settle_s: 2.0,
        }
    }

    /// Two obstacles 10 m apart: the EN 13059 run (docs/model.md#en13059).
    pub fn en13059() -> Self {
        let mut c = Self::single_obstacle();
        c.obstacles.push(Obstacle {
            start_m: EN13059_SPACING_M,
            length_m: OBSTACLE_LENGTH_M,
            height_m: OBSTACLE_HEIGHT_M,
        });
        c
    }

    /// The single-obstacle run's extent with no obstacle on the track (flat-road check).
    pub fn flat() -> Self {
        let mut c = Self::single_obstacle();
        c.obstacles.clear();
        c
    }

    /// Track position of the front wheel centres at t = 0.
    pub fn start_front_m(&self) -> f64 {
        self.obstacles.first().map_or(0.0, |o| o.start_m) - self.run_in_m
    }

    /// Track position the rear wheel centres must reach before the settle time starts.
    pub fn end_rear_m(&self) -> f64 {
        let last_trailing = self
            .obstacles
            .last()
            .map_or(OBSTACLE_LENGTH_M, |o| o.start_m + o.length_m);
        last_trailing + self.run_out_m
    }

    /// Record duration (s) at `speed_m_s` for a truck of wheelbase `wheelbase_m`.
    pub fn duration_s(&self, speed_m_s: f64, wheelbase_m: f64) -> f64 {
        (self.end_rear_m() + wheelbase_m - self.start_front_m()) / speed_m_s + self.settle_s
    }

    /// The obstacle that governs a print centred at `x_m` (the nearest one).
    #[inline(always)]
    pub fn obstacle_near(&self, x_m: f64) -> Option<&Obstacle> {
        match self.obstacles.len() {
            0 => None,
            1 => self.obstacles.first(),
            _ => self.obstacles.iter().min_by(|a, b| {
                let da = (x_m - a.start_m - 0.5 * a.length_m).abs();
                let db = (x_m - b.start_m - 0.5 * b.length_m).abs();
                da.total_cmp(&db)
            }),
        }
    }
}
