//! Vibration criteria: the report's γRMS [R eq. 7], ISO 2631-1 Wk evaluation (a_w, MTVV, VDV,
//! crest factor) and the EN 13059 run [R §V-3].

pub mod filter;
pub mod gamma_rms;
pub mod iso2631;

pub use gamma_rms::{gamma_rms, max_moving_rms, GammaRmsSettings};
pub use iso2631::{evaluate as iso2631_evaluate, WeightedValues};
