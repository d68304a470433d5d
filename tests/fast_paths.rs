//! The shortcuts of the sweep's fast path (docs/model.md#integrator) give the answers of the plain
//! paths: the single switching function, the batch scheduler, the per-step deflection bounds and
//! the coarser tolerance of the free decay; the contact statistics against the wheel traces; and
//! the run loop's refusal of a state beyond the small-angle model.

use tirelab::criteria::GammaRmsSettings;
use tirelab::road::Course;
use tirelab::sim::integrate::{OdeSystem, MAX_SWITCHES};
use tirelab::sim::{simulate, Method, SimParams};
use tirelab::tire::TireSet;
use tirelab::truck::{default_speeds, sweep_batch, Truck};
use tirelab::vehicle::Vehicle;

fn truck(name: &str) -> Truck {
    Truck::new(Vehicle::fd20(), TireSet::builtin(name).unwrap()).unwrap()
}

fn fast() -> SimParams {
    SimParams {
        contact_stats: false,
        ..Default::default()
    }
}

/// `switch(j)` is `switches()[j]` bit for bit, over the whole crossing and in the air.
#[test]
fn one_switching_function_equals_the_full_set() {
    for name in ["pneumatic", "solid", "mixed"] {
        let t = truck(name);
        let y0 = t.equilibrium().unwrap().state();
        let m = t.model(&Course::single_obstacle(), 3.0);
        let mut g = [0.0; MAX_SWITCHES];
        for step in 0..4000 {
            let time = step as f64 * 1.5e-3;
            // Heave from 2 cm up (wheels in the air) to 3 cm down, pitched and rolled.
            let mut y = y0;
            y[0] += 0.02 - 0.05 * ((step * 37) % 101) as f64 / 100.0;
            y[1] += 0.01 * ((step % 7) as f64 - 3.0) / 3.0;
            y[2] += 0.01 * ((step % 5) as f64 - 2.0) / 2.0;
            let n = m.switches(time, &y, &mut g);
            for (j, &gj) in g.iter().enumerate().take(n) {
                assert_eq!(
                    m.switch(time, &y, j).to_bits(),
                    gj.to_bits(),
                    "{name}: t = {time}, function {j}"
                );
            }
        }
    }
}

/// A batch gives each truck's own sweep, bit for bit, at one and at two threads.
#[test]
fn batch_equals_the_single_sweeps_at_one_and_two_threads() {
    let trucks = [truck("pneumatic"), truck("solid"), truck("mixed")];
    let speeds = [2.0, 7.5, 15.0, 4.0];
    let g = GammaRmsSettings::default();
    let single: Vec<_> = trucks
        .iter()
        .map(|t| t.sweep(&speeds, &fast(), &g).unwrap())
        .collect();
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let batch = pool.install(|| sweep_batch(&trucks, &speeds, &fast(), &g).unwrap());
        assert_eq!(batch.len(), 3);
        for (b, s) in batch.iter().zip(&single) {
            assert_eq!(b, s, "{threads} thread(s), {}", s.tire);
            assert_eq!(b.speeds_kmh, speeds);
        }
    }
    assert!(sweep_batch(&[], &speeds, &fast(), &g).unwrap().is_empty());
}

/// The extreme deflections of the fast path (per-step bounds, samples only where a bound
/// reaches the extremes so far) equal those of the full path (every sample evaluated from the
/// interpolated state) to round-off; a skipped extreme would differ by micrometres.
#[test]
fn deflection_extremes_survive_the_per_step_bounds() {
    for name in ["pneumatic", "solid", "mixed"] {
        let t = truck(name);
        let eq = t.equilibrium().unwrap();
        for v in [2.0, 6.0, 11.0, 15.0] {
            let m = t.model(&Course::single_obstacle(), v);
            let a = simulate(&m, &eq, &fast()).unwrap();
            let full = SimParams {
                record_wheels: true,
                ..fast()
            };
            let b = simulate(&m, &eq, &full).unwrap();
            for i in 0..4 {
                for (x, y) in [
                    (a.max_deflection_m[i], b.max_deflection_m[i]),
                    (a.min_deflection_m[i], b.min_deflection_m[i]),
                ] {
                    assert!(
                        (x - y).abs() < 1e-13,
                        "{name} {v} km/h wheel {i}: {x} vs {y}"
                    );
                }
            }
        }
    }
}

/// The coarser tolerance after the last obstacle saves work and keeps every γRMS within
/// 0.02 % of a converged reference (tolerance 1e-10 everywhere, no tail factor), a fifth of
/// the 0.1 % budget; a factor far too large (1000) is caught by the same check.
#[test]
fn coarser_free_decay_keeps_gamma_rms_converged() {
    let g = GammaRmsSettings::default();
    let speeds = default_speeds();
    for name in ["pneumatic", "mixed"] {
        let t = truck(name);
        let reference = SimParams {
            method: Method::Dopri5 {
                tolerance: 1e-10,
                max_step_s: 0.01,
                exact_output: false,
            },
            tail_tolerance_factor: 1.0,
            ..fast()
        };
        let truth = t.sweep(&speeds, &reference, &g).unwrap().gamma_rms_ms2;
        let err = |f: f64| {
            let p = SimParams {
                tail_tolerance_factor: f,
                ..fast()
            };
            let s = t.sweep(&speeds, &p, &g).unwrap();
            let e = s
                .gamma_rms_ms2
                .iter()
                .zip(&truth)
                .map(|(a, b)| (a / b - 1.0).abs())
                .fold(0.0, f64::max);
            (e, s.rhs_evals)
        };
        let (e1, n1) = err(1.0);
        let (e, n) = err(tirelab::sim::TAIL_TOLERANCE_FACTOR);
        assert!(e < 2e-4, "{name}: {e}");
        assert!(n < n1, "{name}: {n} RHS calls vs {n1} without the factor");
        assert!(e < e1 + 1e-4, "{name}: {e} vs {e1} without the factor");
        let (e_bad, _) = err(1000.0);
        assert!(e_bad > 2e-4, "{name}: factor 1000 gives {e_bad}");
    }
}

#[test]
fn tail_tolerance_factor_is_validated() {
    for bad in [0.5, f64::NAN, 1e4] {
        let p = SimParams {
            tail_tolerance_factor: bad,
            ..Default::default()
        };
        let e = p.validate().unwrap_err();
        assert_eq!(e.field, "tail_tolerance_factor", "{bad}");
    }
    assert!(SimParams::default().validate().is_ok());
}

/// The peak contact force the sweep's fast path records (polynomial interpolation of the
/// step between samples, flat-ground law far from obstacles) is the largest force of the full
/// per-sample wheel traces, at every set and at low, middle and high speed; and it is at
/// least the static load (the rest phase is sampled too). The two paths interpolate the step
/// differently (the fast path's quartic in θ against the dense state), which moves a sample
/// by a few parts in 10⁶: the tolerance is 10⁻⁴ relative.
#[test]
fn peak_force_equals_the_largest_traced_force() {
    for name in ["pneumatic", "solid", "mixed"] {
        let t = truck(name);
        let eq = t.equilibrium().unwrap();
        for speed in [2.0, 8.0, 15.0] {
            let course = Course::single_obstacle();
            let stats = SimParams::default();
            let traced = SimParams {
                record_wheels: true,
                ..Default::default()
            };
            let a = t.simulate(&course, speed, &eq, &stats).unwrap();
            let b = t.simulate(&course, speed, &eq, &traced).unwrap();
            let peak = a
                .peak_force_n
                .expect("contact statistics are on by default");
            let tr = b.wheels.expect("traced");
            for i in 0..4 {
                let max = tr.force_n.iter().fold(0.0f64, |m, f| m.max(f[i]));
                assert!(
                    (peak[i] - max).abs() <= 1e-4 * max,
                    "{name} {speed} km/h wheel {i}: peak {} against traced {max}",
                    peak[i]
                );
                assert!(peak[i] >= eq.wheel_loads_n[i] * (1.0 - 1e-9));
            }
            assert!(simulate_off_has_no_peak(&t, speed));
        }
    }
}

/// The air time of each wheel (contact statistics: samples with no elastic contact force) is
/// the same on the fast path as on the plain one, which the wheel traces force; and on the plain
/// path a wheel in the air carries no traced force. The two paths interpolate a step differently
/// (see above), so a sample right at a lift-off or a landing may fall either side: the tolerance
/// is two samples per wheel and run. At least one run must leave the ground, or the check would
/// hold nothing.
#[test]
fn air_time_is_the_same_on_both_paths_and_carries_no_force() {
    let mut lifted = 0;
    for name in ["pneumatic", "solid", "mixed"] {
        let t = truck(name);
        let eq = t.equilibrium().unwrap();
        for speed in [5.0, 10.0, 15.0] {
            let course = Course::single_obstacle();
            let traced = SimParams {
                record_wheels: true,
                ..Default::default()
            };
            let a = t
                .simulate(&course, speed, &eq, &SimParams::default())
                .unwrap();
            let b = t.simulate(&course, speed, &eq, &traced).unwrap();
            let fast = a.air_time_s.expect("contact statistics are on by default");
            let plain = b.air_time_s.expect("contact statistics are on by default");
            let tr = b.wheels.expect("traced");
            for i in 0..4 {
                assert!(
                    (fast[i] - plain[i]).abs() <= 2.0 * b.dt_s + 1e-12,
                    "{name} {speed} km/h wheel {i}: air time {} s on the fast path, {} s on the plain one",
                    fast[i],
                    plain[i]
                );
                let unloaded = tr.force_n.iter().filter(|f| f[i] <= 0.0).count();
                assert!(
                    plain[i] <= unloaded as f64 * b.dt_s + 1e-12,
                    "{name} {speed} km/h wheel {i}: {} s in the air but {unloaded} samples without force",
                    plain[i]
                );
                lifted += usize::from(fast[i] > 0.0);
            }
        }
    }
    assert!(
        lifted > 0,
        "no run left the ground: the check holds nothing"
    );
}

/// A pitch or a roll beyond 0.2 rad is outside the small-angle model (docs/model.md): the run
/// stops with that reason, whichever of the two it is.
#[test]
fn a_state_beyond_the_small_angle_model_is_refused() {
    let t = truck("pneumatic");
    let eq = t.equilibrium().unwrap();
    for (pitch, roll) in [(0.25, eq.roll_rad), (eq.pitch_rad, 0.25)] {
        let start = tirelab::sim::Equilibrium {
            pitch_rad: pitch,
            roll_rad: roll,
            ..eq
        };
        let e = t
            .simulate(
                &Course::single_obstacle(),
                5.0,
                &start,
                &SimParams::default(),
            )
            .expect_err("a state beyond the small-angle model");
        assert!(
            e.to_string().contains("small-angle"),
            "pitch {pitch}, roll {roll}: {e}"
        );
    }
}

fn simulate_off_has_no_peak(t: &Truck, speed: f64) -> bool {
    let eq = t.equilibrium().unwrap();
    let r = t
        .simulate(&Course::single_obstacle(), speed, &eq, &fast())
        .unwrap();
    r.peak_force_n.is_none() && r.air_time_s.is_none()
}

/// Once every print is past the obstacle's reach (`clear_of_obstacles_s`), the flat-ground
/// right-hand side and switching functions of the free decay are the full ones bit for bit,
/// over lifted, deflected and pitched states; before that instant they differ (the obstacle is
/// in reach), so the check would catch a wrong boundary.
/// The static state moved by a deterministic, step-dependent amount: heave, pitch and roll by
/// up to a few cm / cm-equivalent, heave and pitch rates set, so the comparisons of the fast
/// right-hand sides with the plain one cover lift-off, deep contact and both signs.
fn perturbed<const N: usize>(y0: [f64; N], step: usize) -> [f64; N] {
    let mut y = y0;
    y[0] += 0.02 - 0.05 * ((step * 37) % 101) as f64 / 100.0;
    y[1] += 0.01 * ((step % 7) as f64 - 3.0) / 3.0;
    y[2] += 0.01 * ((step % 5) as f64 - 2.0) / 2.0;
    y[3] = 0.3 * ((step % 11) as f64 - 5.0) / 5.0;
    y[4] = 0.2 * ((step % 3) as f64 - 1.0);
    y
}

#[test]
fn flat_ground_evaluation_equals_the_full_one_after_the_obstacle() {
    for name in ["pneumatic", "solid", "mixed"] {
        let t = truck(name);
        let y0 = t.equilibrium().unwrap().state();
        for v in [0.5, 2.0, 9.0, 30.0] {
            let m = t.model(&Course::single_obstacle(), v);
            let clear = m.clear_of_obstacles_s().unwrap();
            let (mut g, mut gf) = ([0.0; MAX_SWITCHES], [0.0; MAX_SWITCHES]);
            for step in 0..500 {
                let time = clear + 1e-6 / (v / 3.6) + step as f64 * 7e-3;
                let y = perturbed(y0, step);
                let (a, b) = (m.rhs(time, &y), m.rhs_flat(time, &y));
                assert_eq!(
                    a.map(f64::to_bits),
                    b.map(f64::to_bits),
                    "{name} {v} km/h t {time}"
                );
                let n = m.switches(time, &y, &mut g);
                assert_eq!(n, m.switches_flat(&y, &mut gf));
                for j in 0..n {
                    assert_eq!(
                        g[j].to_bits(),
                        gf[j].to_bits(),
                        "{name} {v} km/h t {time} g{j}"
                    );
                }
            }
            // Over the rear axle's crossing the obstacle is in reach and the two differ.
            let x_rear = m.course.obstacles[0].start_m + m.vehicle.wheelbase_m;
            let t_rear = (x_rear - m.x0_m) / m.speed_m_s;
            let mut y = y0;
            y[0] += 0.01;
            let (a, b) = (m.rhs(t_rear, &y), m.rhs_flat(t_rear, &y));
            assert_ne!(a, b, "{name} {v} km/h: the rear wheel is on the obstacle");
        }
    }
}

/// The right-hand side with the wheels as lanes ([`WheelLanes`], the one the runs integrate)
/// is the plain per-wheel one bit for bit: over the whole course (the rest, both axles'
/// crossings, the gap and the free decay), over lifted, deflected, pitched and rolled states,
/// with one and two obstacles, with edited stations (damping per wheel) and a static load; its
/// flat form is `rhs_flat` after the obstacle; and the switching functions it computes
/// alongside (`rhs_switches`, the integrator's last stage) are `TruckModel::switches`.
#[test]
fn four_wide_right_hand_side_equals_the_plain_one() {
    use tirelab::sim::lanes::WheelLanes;
    for name in ["pneumatic", "solid", "mixed"] {
        let t = truck(name);
        let y0 = t.equilibrium().unwrap().state();
        let mut two = Course::single_obstacle();
        let mut second = two.obstacles[0];
        second.start_m += 1.1;
        second.height_m *= 0.6;
        two.obstacles.push(second);
        for (course, v) in [
            (Course::single_obstacle(), 0.5),
            (Course::single_obstacle(), 2.0),
            (Course::single_obstacle(), 9.0),
            (two.clone(), 4.0),
            (Course::flat(), 5.0),
        ] {
            let mut m = t.model(&course, v);
            if v == 4.0 {
                for (i, s) in m.stations.iter_mut().enumerate() {
                    s.damping_n_s_per_m *= 1.0 + 0.3 * i as f64;
                }
                m.static_load = Some((900.0, 0.4, 0.05));
            }
            let lanes = WheelLanes::new(&m);
            let (mut g, mut gp) = ([0.0; MAX_SWITCHES], [0.0; MAX_SWITCHES]);
            let t_end = course.duration_s(m.speed_m_s, m.vehicle.wheelbase_m);
            let clear = m.clear_of_obstacles_s();
            // Non-zero switching functions compared: the ground contacts' (four per state)
            // and, near an obstacle, its edges' and kinks'.
            let mut active = 0;
            for step in 0..6000 {
                let time = t_end * step as f64 / 6000.0;
                let mut y = perturbed(y0, step);
                y[5] = 0.1 * ((step % 13) as f64 - 6.0) / 6.0;
                let plain = m.rhs(time, &y).map(f64::to_bits);
                let four = lanes.rhs(&m, time, &y, false).map(f64::to_bits);
                assert_eq!(four, plain, "{name} {v} km/h t {time}");
                // With the switching functions alongside: the same derivative, and the
                // plain switching functions, bit for bit.
                g.fill(f64::NAN);
                let (fused, n) = lanes.rhs_switches(&m, time, &y, &mut g);
                assert_eq!(fused.map(f64::to_bits), plain, "{name} {v} km/h t {time}");
                assert_eq!(n, m.switches(time, &y, &mut gp));
                for j in 0..n {
                    assert_eq!(
                        g[j].to_bits(),
                        gp[j].to_bits(),
                        "{name} {v} km/h t {time} g{j}"
                    );
                }
                active += g[..n].iter().filter(|&&x| x != 0.0).count();
                if clear.is_some_and(|c| time >= c + 1e-6 / m.speed_m_s) {
                    let flat = lanes.rhs(&m, time, &y, true).map(f64::to_bits);
                    assert_eq!(flat, plain, "{name} {v} km/h t {time} (flat)");
                }
            }
            // On the flat course only the ground contacts; with an obstacle its functions
            // are more than as many again (59 206 to 119 490 for the three tires).
            if course.obstacles.is_empty() {
                assert_eq!(active, 4 * 6000, "{name} {v} km/h");
            } else {
                assert!(active > 2 * 4 * 6000, "{name} {v} km/h: {active}");
            }
        }
    }
}
