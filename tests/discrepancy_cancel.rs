//! Ctrl-C during a discrepancy run: the workflow stops at the next calibration with
//! `Error::Interrupted` (exit code 130) and a message saying nothing was written.
//! Its own test binary: the stop request is process-wide.

use tirelab::discrepancy::measured::MeasuredSet;
use tirelab::discrepancy::synth::{synth, SynthSpec};
use tirelab::discrepancy::{run, Options};
use tirelab::effects::Effects;
use tirelab::error::Error;

#[test]
fn an_interrupted_run_stops_with_a_message_and_no_result() {
    let d = tempfile::tempdir().unwrap();
    let spec = SynthSpec {
        tire: "pneumatic".into(),
        effects: Effects::default(),
        noise_ms2: 0.05,
        seed: 5,
        speeds_kmh: vec![3.0, 6.0, 9.0, 12.0],
        runs_per_speed: 1,
        speed_jitter: 0.01,
        traces: false,
        sample_rate_hz: 1000.0,
        forms: vec![],
        coloured_noise: None,
    };
    synth(&spec, d.path()).unwrap();
    let set = MeasuredSet::load(d.path()).unwrap();
    tirelab::cancel::request();
    let e = run(&set, &Options::default()).unwrap_err();
    tirelab::cancel::reset();
    assert!(matches!(e, Error::Interrupted { .. }), "{e}");
    assert_eq!(e.exit_code(), 130);
    let msg = e.to_string();
    assert!(
        msg.contains("discrepancy") && msg.contains("nothing was written"),
        "{msg}"
    );
    // Once the request is cleared, the same run completes.
    assert!(run(&set, &Options::default()).is_ok());
}
