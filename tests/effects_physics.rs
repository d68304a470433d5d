//! The catalogue effects (docs/model.md#effects) tested as physics: each against a closed form
//! or a computation written here from the documented equations, never against the effect code
//! itself. The FD20 data are written out from docs/model.md#vehicle (its table and the wheel
//! positions below it), so a change in how an effect is applied shows as a disagreement with
//! the documented physics. Figures and the deliberate breaks these tests catch:
//! docs/testing/effects.md.

use std::f64::consts::PI;

use tirelab::effects::{Effect, Effects};
use tirelab::road::Course;
use tirelab::sim::integrate::{Method, OdeSystem};
use tirelab::sim::mast::MastTruck;
use tirelab::sim::SimParams;
use tirelab::tire::{LoadLaw, ShapeFactor, TireSet};
use tirelab::vehicle::Vehicle;
use tirelab::Truck;

// The FD20 as docs/model.md#vehicle gives it.
const MASS_KG: f64 = 3420.0;
const ROLL_INERTIA: f64 = 1450.0;
const PITCH_INERTIA: f64 = 3100.0;
const GRAVITY: f64 = 9.81;
/// (a, b) forward / left of the CoG of FL, FR, RL, RR (docs/model.md#vehicle).
const WHEELS: [(f64, f64); 4] = [
    (0.87, 0.45),
    (0.87, -0.515),
    (-0.805, 0.4375),
    (-0.805, -0.5025),
];
/// The seat-base accelerometer, forward / left of the CoG (docs/model.md#vehicle).
const SEAT: (f64, f64) = (-0.13, 0.32);

fn truck(effects: &[&str]) -> Truck {
    Truck::new(Vehicle::fd20(), TireSet::builtin("pneumatic").unwrap())
        .unwrap()
        .with_effects(Effects(
            effects
                .iter()
                .map(|e| Effect::parse(e, "effect").unwrap())
                .collect(),
        ))
}

/// Output derivatives from the right-hand side at the sampled state, so that the recorded
/// contact forces and the seat acceleration belong to the same state (SimParams docs).
fn exact_params() -> SimParams {
    SimParams {
        method: Method::Dopri5 {
            tolerance: 1e-7,
            max_step_s: 0.01,
            exact_output: true,
        },
        record_wheels: true,
        ..SimParams::default()
    }
}

// ---------------------------------------------------------------------------------------------
// mast-mode: a mass on a vertical spring-damper attached to the chassis at `position_m` forward
// of the CoG (docs/model.md#effects). With k = m ω², c = 2 ζ m ω and the attachment point's
// motion x_b = Z + a θ, the mass obeys m ẍ = −k (x − x_b) − c (ẋ − ẋ_b): a base-excited
// oscillator, whose displacement transmissibility is
//     H(r) = (1 + j 2ζr) / (1 − r² + j 2ζr),  |H| = √((1 + (2ζr)²) / ((1 − r²)² + (2ζr)²)),
// and whose free decay with the base held is x(t) = X e^{−ζωt} (cos ω_d t + ζ/√(1−ζ²) sin ω_d t).
// ---------------------------------------------------------------------------------------------

/// The mast mass driven by a prescribed chassis motion: the chassis states are set from
/// `base(t) -> (Z, θ, Ż, θ̇)` and only the mass's two states are integrated (classical RK4 written
/// here, `steps` steps of `dt`, from `x0` above its rest height), its acceleration taken from
/// the effect's right-hand side. Returns the mass displacement from its rest height at each step.
fn drive_mast(
    mast: &MastTruck,
    eq: [f64; 3],
    base: impl Fn(f64) -> (f64, f64, f64, f64),
    x0: f64,
    dt: f64,
    steps: usize,
) -> Vec<f64> {
    let a = mast.position_m;
    let rest = eq[0] + a * eq[1];
    let accel = |t: f64, x: f64, v: f64| {
        let (z, th, zd, thd) = base(t);
        let y = [z, th, eq[2], x, zd, thd, 0.0, v];
        mast.rhs(t, &y)[7]
    };
    let (mut x, mut v) = (rest + x0, 0.0);
    let mut out = Vec::with_capacity(steps + 1);
    out.push(x - rest);
    for n in 0..steps {
        let t = n as f64 * dt;
        let (k1x, k1v) = (v, accel(t, x, v));
        let (k2x, k2v) = (
            v + 0.5 * dt * k1v,
            accel(t + 0.5 * dt, x + 0.5 * dt * k1x, v + 0.5 * dt * k1v),
        );
        let (k3x, k3v) = (
            v + 0.5 * dt * k2v,
            accel(t + 0.5 * dt, x + 0.5 * dt * k2x, v + 0.5 * dt * k2v),
        );
        let (k4x, k4v) = (v + dt * k3v, accel(t + dt, x + dt * k3x, v + dt * k3v));
        x += dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        v += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        out.push(x - rest);
    }
    out
}

/// Steady-state transmissibility of the mast mass to a harmonic motion of its attachment point,
/// measured by projecting the response on sin / cos over whole periods, against the closed form.
#[test]
fn mast_mode_is_a_base_excited_oscillator() {
    let mut worst: f64 = 0.0;
    for (mass, f, zeta, pos) in [(300.0, 6.0, 0.1, 1.3), (800.0, 3.5, 0.3, 1.5)] {
        let t = truck(&[&format!(
            "mast-mode:mass_kg={mass},freq_hz={f},damping_ratio={zeta},position_m={pos}"
        )]);
        let model = t.model(&Course::flat(), 10.0);
        let eq = t.equilibrium().unwrap();
        let q = [eq.heave_m, eq.pitch_rad, eq.roll_rad];
        let mast = MastTruck::new(&model, mass, f, zeta, pos);
        let w = 2.0 * PI * f;
        for r in [0.5, 0.9, 1.0, 1.1, 2.0, 3.0] {
            let om = r * w;
            let period = 2.0 * PI / om;
            // Half the attachment point's motion from heave, half from pitch (a θ), so that a
            // wrong lever arm shows.
            let xb = 1e-3;
            let base = |t: f64| {
                let (s, c) = (om * t).sin_cos();
                (
                    q[0] + 0.5 * xb * s,
                    q[1] + 0.5 * xb / pos * s,
                    0.5 * xb * om * c,
                    0.5 * xb / pos * om * c,
                )
            };
            // Settle until the free transient e^{−ζωt} is below 1e-10, then 10 whole periods.
            let per = 400;
            let dt = period / per as f64;
            let settle = ((23.0 / (zeta * w)) / period).ceil() as usize;
            let x = drive_mast(&mast, q, base, 0.0, dt, (settle + 10) * per);
            let (mut ys, mut yc) = (0.0, 0.0);
            for (n, v) in x.iter().enumerate().skip(settle * per).take(10 * per) {
                let (s, c) = (om * n as f64 * dt).sin_cos();
                ys += v * s;
                yc += v * c;
            }
            let norm = 2.0 / (10 * per) as f64 / xb;
            let (re, im) = (ys * norm, yc * norm);
            // Closed form H = (1 + j2ζr) / (1 − r² + j2ζr).
            let (nr, ni) = (1.0, 2.0 * zeta * r);
            let (dr, di) = (1.0 - r * r, 2.0 * zeta * r);
            let d2 = dr * dr + di * di;
            let (hr, hi) = ((nr * dr + ni * di) / d2, (ni * dr - nr * di) / d2);
            let mag = ((1.0 + (2.0 * zeta * r).powi(2)) / d2).sqrt();
            let err = ((re - hr).powi(2) + (im - hi).powi(2)).sqrt() / mag;
            eprintln!(
                "mast m={mass} f={f} ζ={zeta} r={r}: |H| {:.8} (closed form {mag:.8}), phase {:.6} rad ({:.6}), rel. error {err:.2e}",
                (re * re + im * im).sqrt(),
                im.atan2(re),
                hi.atan2(hr)
            );
            worst = worst.max(err);
            // RK4 at 400 steps per period errs by ~1e-8 near resonance: measured worst 5e-9
            // (at r = 1). Tolerance 1e-7; a mast damping off by 1 % moves |H| at r = 1 by ~1 %.
            assert!(
                err < 1e-7,
                "mast m={mass} f={f} ζ={zeta} r={r}: transmissibility ({re:.6}, {im:.6}) vs closed form ({hr:.6}, {hi:.6}), rel. error {err:.2e}"
            );
        }
    }
    eprintln!("worst relative error {worst:.2e}");
}

/// With the chassis held at rest, a displaced mast mass rings at ω_d = ω √(1 − ζ²) and decays
/// with the log decrement 2πζ/√(1 − ζ²): the whole trajectory against the closed form.
#[test]
fn mast_mode_free_decay() {
    for (mass, f, zeta) in [(300.0, 6.0, 0.1), (800.0, 3.5, 0.02)] {
        let t = truck(&[&format!(
            "mast-mode:mass_kg={mass},freq_hz={f},damping_ratio={zeta},position_m=1.3"
        )]);
        let model = t.model(&Course::flat(), 10.0);
        let eq = t.equilibrium().unwrap();
        let q = [eq.heave_m, eq.pitch_rad, eq.roll_rad];
        let mast = MastTruck::new(&model, mass, f, zeta, 1.3);
        let w = 2.0 * PI * f;
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let x0 = 1e-3;
        let dt = 1e-4;
        let steps = (3.0 / dt) as usize;
        let x = drive_mast(&mast, q, |_| (q[0], q[1], 0.0, 0.0), x0, dt, steps);
        let mut worst: f64 = 0.0;
        for (n, v) in x.iter().enumerate() {
            let tn = n as f64 * dt;
            let exact = x0
                * (-zeta * w * tn).exp()
                * ((wd * tn).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * tn).sin());
            worst = worst.max((v - exact).abs() / x0);
        }
        // Log decrement over the first ten damped periods, from the closed form's peaks.
        let td = 2.0 * PI / wd;
        let at = |tt: f64| x[(tt / dt).round() as usize];
        let measured = (at(0.0) / at(10.0 * td)).ln() / 10.0;
        let closed = 2.0 * PI * zeta / (1.0 - zeta * zeta).sqrt();
        eprintln!(
            "mast free decay m={mass} f={f} ζ={zeta}: worst |x − closed form| / X = {worst:.2e}; log decrement {measured:.6} (closed form {closed:.6})"
        );
        // RK4 with ω dt ≤ 0.004: measured worst 6e-12 of X over 3 s. Tolerance 1e-9; a
        // frequency off by 0.1 % makes ~1e-2 after 18 periods, a damping ratio off by 1 % ~1e-3.
        assert!(
            worst < 1e-9,
            "mast free decay m={mass} f={f} ζ={zeta}: worst error {worst:.2e} of X"
        );
        // The samples at whole damped periods are the peaks (ẋ = 0 there), read to the nearest
        // 0.1 ms: agreement to the 6 digits printed. Tolerance 1e-5 relative.
        assert!(
            (measured - closed).abs() < 1e-5 * closed,
            "log decrement {measured} vs {closed}"
        );
    }
}

/// The mast's force acts on the chassis at the attachment point (Newton's third law): the heave
/// gains F/M, the pitch a F/Iyy, the roll nothing, the mass −F/m, with F = k (x − x_b) +
/// c (ẋ − ẋ_b), k = m ω², c = 2ζ m ω — written out from the doc, at arbitrary states.
#[test]
fn mast_mode_reaction_on_the_chassis() {
    let (mass, f, zeta, pos) = (500.0, 4.0, 0.15, 1.4);
    let t = truck(&[&format!(
        "mast-mode:mass_kg={mass},freq_hz={f},damping_ratio={zeta},position_m={pos}"
    )]);
    let model = t.model(&Course::single_obstacle(), 10.0);
    let mast = MastTruck::new(&model, mass, f, zeta, pos);
    let w = 2.0 * PI * f;
    let (k, c) = (mass * w * w, 2.0 * zeta * mass * w);
    for (i, y) in [
        [-0.012, 0.001, -0.0016, -0.011, 0.05, -0.02, 0.01, 0.08],
        [-0.015, -0.002, 0.001, -0.020, -0.10, 0.03, -0.02, 0.00],
        [-0.010, 0.003, 0.000, -0.004, 0.00, 0.00, 0.00, -0.30],
    ]
    .iter()
    .enumerate()
    {
        let tt = 0.3 + 0.1 * i as f64;
        let chassis = [y[0], y[1], y[2], y[4], y[5], y[6]];
        let inner = model.rhs(tt, &chassis);
        let d = mast.rhs(tt, y);
        let force = k * (y[3] - (y[0] + pos * y[1])) + c * (y[7] - (y[4] + pos * y[5]));
        let expect = [
            y[4],
            y[5],
            y[6],
            y[7],
            inner[3] + force / MASS_KG,
            inner[4] + pos * force / PITCH_INERTIA,
            inner[5],
            -force / mass,
        ];
        for j in 0..8 {
            assert!(
                (d[j] - expect[j]).abs() <= 1e-12 * expect[j].abs().max(1.0),
                "state {i}, derivative {j}: {} vs {}",
                d[j],
                expect[j]
            );
        }
    }
}

/// The mast's weight is a static point load at `position_m`: the static wheel loads carry
/// (M + m) g and its moment a m g about the CoG, and the truck with its mast then sits still on
/// a flat road.
#[test]
fn mast_mode_statics() {
    let (mass, pos) = (800.0, 1.5);
    let t = truck(&[&format!(
        "mast-mode:mass_kg={mass},freq_hz=3.5,damping_ratio=0.15,position_m={pos}"
    )]);
    let eq = t.equilibrium().unwrap();
    let l = eq.wheel_loads_n;
    let sum: f64 = l.iter().sum();
    let pitch: f64 = (0..4).map(|i| WHEELS[i].0 * l[i]).sum();
    let roll: f64 = (0..4).map(|i| WHEELS[i].1 * l[i]).sum();
    let w = (MASS_KG + mass) * GRAVITY;
    eprintln!(
        "mast statics: ΣF − (M + m) g = {:.2e} N, Σ aF − a m g = {:.2e} N m, Σ bF = {roll:.2e} N m",
        sum - w,
        pitch - pos * mass * GRAVITY
    );
    // The equilibrium is solved to a residual of 1e-11 m g ≈ 3e-7 N (docs/model.md#vehicle):
    // measured 1.2e-7 N. Tolerance 1e-9 (M + m) g ≈ 4e-5 N; the mast 1 mm off moves Σ aF by
    // 8 N m. The attachment has no lateral offset from the CoG (src/sim/mast.rs: no roll
    // moment), so Σ bF = 0.
    assert!((sum - w).abs() < 1e-9 * w, "ΣF {sum} vs (M + m) g {w}");
    assert!(
        (pitch - pos * mass * GRAVITY).abs() < 1e-9 * w,
        "Σ aF {pitch} vs a m g {}",
        pos * mass * GRAVITY
    );
    assert!(roll.abs() < 1e-9 * w, "Σ bF {roll}");
    let p = SimParams {
        skip_rest: false,
        ..SimParams::default()
    };
    let r = t.simulate(&Course::flat(), 10.0, &eq, &p).unwrap();
    let peak = r.seat_accel_ms2.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    // A static load misplaced by 1 mm leaves ~1e-3 m/s² of ringing.
    assert!(peak < 1e-8, "the truck with its mast at rest moves: {peak}");
}

/// The limit of a vanishing mast: with a 1 g mast the truck is the plain truck (the mast's mass
/// is 3e-7 of the chassis'), so the mast path's seat signal (its own integrator state, its own
/// output of Z̈ + x θ̈ + y φ̈) must be the plain path's, sample for sample, over the obstacle.
#[test]
fn a_vanishing_mast_leaves_the_plain_truck() {
    let plain = truck(&[]);
    let mast = truck(&["mast-mode:mass_kg=0.001,freq_hz=3.5,damping_ratio=0.15,position_m=1.5"]);
    let p = exact_params();
    for speed in [4.0, 9.0, 14.0] {
        let a = plain
            .simulate(
                &Course::single_obstacle(),
                speed,
                &plain.equilibrium().unwrap(),
                &p,
            )
            .unwrap();
        let b = mast
            .simulate(
                &Course::single_obstacle(),
                speed,
                &mast.equilibrium().unwrap(),
                &p,
            )
            .unwrap();
        assert_eq!(a.seat_accel_ms2.len(), b.seat_accel_ms2.len());
        let peak = a.seat_accel_ms2.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let worst = a
            .seat_accel_ms2
            .iter()
            .zip(&b.seat_accel_ms2)
            .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
        eprintln!("vanishing mast at {speed} km/h: worst |Δa| {worst:.2e} m/s² (peak {peak:.3})");
        // Measured: at most 2.3e-5 of the peak (9 km/h), the two integrators' different step
        // sequences at a tolerance of 1e-7 (the mast adds two states). Tolerance 1e-4 of the
        // peak; the sensor's 0.13 m lever on the wrong side moves a by ~0.3 θ̈, about 1 m/s².
        assert!(
            worst < 1e-4 * peak,
            "{speed} km/h: the 1 g mast's seat signal is {worst:.3e} m/s² off the plain truck's (peak {peak:.3})"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// sensor-position: the accelerometer read at (x_s + dx, y_s + dy) from the CoG. Rigid-body
// kinematics at small angles (docs/model.md#vehicle): a = Z̈ + x θ̈ + y φ̈, pitch nose up and roll
// left side up positive, so a point forward sees +x θ̈ and a point left +y φ̈.
// ---------------------------------------------------------------------------------------------

/// The seat signal with the sensor moved, against Newton–Euler written here from the recorded
/// contact forces (Z̈ = ΣF/M − g, θ̈ = Σ a_i F_i / Iyy, φ̈ = Σ b_i F_i / Ixx), sample by sample;
/// and the motion itself (the wheel deflections) unchanged by where the sensor sits.
#[test]
fn sensor_position_is_rigid_body_kinematics() {
    let base = truck(&[]);
    let eq = base.equilibrium().unwrap();
    let p = exact_params();
    let r0 = base
        .simulate(&Course::single_obstacle(), 6.0, &eq, &p)
        .unwrap();
    for (dx, dy) in [(0.3, -0.3), (-0.4, 0.2), (0.0, 0.5), (0.6, 0.0)] {
        let t = truck(&[&format!("sensor-position:dx_m={dx},dy_m={dy}")]);
        let r = t
            .simulate(&Course::single_obstacle(), 6.0, &eq, &p)
            .unwrap();
        let w = r.wheels.as_ref().unwrap();
        assert_eq!(
            w.deflection_m,
            r0.wheels.as_ref().unwrap().deflection_m,
            "moving the sensor moved the truck"
        );
        let (xs, ys) = (SEAT.0 + dx, SEAT.1 + dy);
        let mut worst: f64 = 0.0;
        let mut peak: f64 = 0.0;
        for (k, f) in w.force_n.iter().enumerate() {
            let fz: f64 = f.iter().sum();
            let my: f64 = (0..4).map(|i| WHEELS[i].0 * f[i]).sum();
            let mx: f64 = (0..4).map(|i| WHEELS[i].1 * f[i]).sum();
            let a = fz / MASS_KG - GRAVITY + xs * my / PITCH_INERTIA + ys * mx / ROLL_INERTIA;
            worst = worst.max((r.seat_accel_ms2[k] - a).abs());
            peak = peak.max(a.abs());
        }
        eprintln!(
            "sensor dx={dx} dy={dy}: worst |a − Newton–Euler| {worst:.2e} m/s² (peak {peak:.3} m/s²)"
        );
        // Same forces, same formula in exact arithmetic: measured 6e-15 m/s² (rounding).
        // Tolerance 1e-12; a sensor offset off by 1 mm changes a by ~1e-3 θ̈ ≈ 1e-3 m/s².
        assert!(
            worst < 1e-12,
            "sensor dx={dx} dy={dy}: seat acceleration off rigid-body kinematics by {worst:.3e} m/s²"
        );
    }
}

/// The same kinematics from the motion alone: the pose (Z, θ, φ) solved from three recorded
/// wheel deflections (w_i = Z + a_i θ + b_i φ, the fourth must agree: the body is rigid), then
/// differentiated twice. Independent of the forces; holds the sign conventions.
#[test]
fn sensor_position_from_the_pose() {
    let base = truck(&[]);
    let eq = base.equilibrium().unwrap();
    let p = exact_params();
    let (dx, dy) = (0.3, -0.3);
    let t = truck(&[&format!("sensor-position:dx_m={dx},dy_m={dy}")]);
    let r = t
        .simulate(&Course::single_obstacle(), 6.0, &eq, &p)
        .unwrap();
    let w = r.wheels.as_ref().unwrap();
    // Solve FL, FR, RL for (Z, θ, φ) by Cramer's rule.
    let m = [
        [1.0, WHEELS[0].0, WHEELS[0].1],
        [1.0, WHEELS[1].0, WHEELS[1].1],
        [1.0, WHEELS[2].0, WHEELS[2].1],
    ];
    let det3 = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det3(&m);
    let pose: Vec<[f64; 3]> = w
        .deflection_m
        .iter()
        .map(|def| {
            let rhs = [-def[0], -def[1], -def[2]];
            let mut out = [0.0; 3];
            for (c, o) in out.iter_mut().enumerate() {
                let mut mc = m;
                for row in 0..3 {
                    mc[row][c] = rhs[row];
                }
                *o = det3(&mc) / d;
            }
            out
        })
        .collect();
    let mut rigid: f64 = 0.0;
    for (q, def) in pose.iter().zip(&w.deflection_m) {
        let rr = q[0] + WHEELS[3].0 * q[1] + WHEELS[3].1 * q[2];
        rigid = rigid.max((rr + def[3]).abs());
    }
    assert!(rigid < 1e-12, "RR off the rigid plane by {rigid:.3e} m");
    let dt = r.dt_s;
    let (xs, ys) = (SEAT.0 + dx, SEAT.1 + dy);
    let (mut se, mut sa) = (0.0, 0.0);
    for k in 1..pose.len() - 1 {
        let acc = |j: usize| (pose[k + 1][j] - 2.0 * pose[k][j] + pose[k - 1][j]) / (dt * dt);
        let a = acc(0) + xs * acc(1) + ys * acc(2);
        let e = r.seat_accel_ms2[k] - a;
        se += e * e;
        sa += r.seat_accel_ms2[k].powi(2);
    }
    let rel = (se / sa).sqrt();
    eprintln!("sensor from the pose: RMS |a − d²(pose)/dt²| / RMS a = {rel:.2e}");
    // Central second differences at 1 kHz err by ~(ω dt)²/12 ≈ 1e-4 on the body modes' content
    // and smear the contact kinks over a sample: measured 2.1e-4. Tolerance 1e-3; dx with its
    // sign flipped moves it by ~0.6 θ̈ / a, tens of per cent.
    assert!(
        rel < 1e-3,
        "seat acceleration vs the pose's second derivative: {rel:.3e}"
    );
}

// ---------------------------------------------------------------------------------------------
// sensor-mount-resonance: the accelerometer on a spring-damper mount, a base-excited
// single-DOF whose absolute acceleration follows H(s) = (2ζω s + ω²) / (s² + 2ζω s + ω²)
// (docs/model.md#effects), discretised by the bilinear transform prewarped at the mount's
// frequency: the digital response at f is H(j ω_f) with ω_f = ω tan(π f / fs) / tan(π f0 / fs).
// ---------------------------------------------------------------------------------------------

const DAMPING: f64 = 20000.0;

/// DTFT of a record at `f` Hz.
fn dtft(x: &[f64], f: f64, fs: f64) -> (f64, f64) {
    let (mut re, mut im) = (0.0, 0.0);
    for (n, v) in x.iter().enumerate() {
        let (s, c) = (2.0 * PI * f * n as f64 / fs).sin_cos();
        re += v * c;
        im -= v * s;
    }
    (re, im)
}

/// The mount's frequency response: the ratio of the spectra of the seat signal with and without
/// the mount, where the seat signal has energy, against the closed form.
#[test]
fn sensor_mount_transmissibility() {
    let base = truck(&[]);
    let base = Truck {
        tires: base.tires.clone().with_damping(DAMPING, DAMPING),
        ..base
    };
    let eq = base.equilibrium().unwrap();
    let p = SimParams::default();
    let fs = p.sample_rate_hz;
    let x = base
        .simulate(&Course::single_obstacle(), 10.0, &eq, &p)
        .unwrap()
        .seat_accel_ms2;
    for (f0, zeta) in [(15.0, 0.1), (25.0, 0.05), (60.0, 0.3)] {
        let t = base.clone().with_effects(Effects(vec![Effect::parse(
            &format!("sensor-mount-resonance:freq_hz={f0},damping_ratio={zeta}"),
            "effect",
        )
        .unwrap()]));
        let y = t
            .simulate(&Course::single_obstacle(), 10.0, &eq, &p)
            .unwrap()
            .seat_accel_ms2;
        assert_eq!(x.len(), y.len());
        // The filter sees a record that starts at rest and ends quiet (the heavy tire damping):
        // the part of its output cut off at the end is negligible.
        let quiet = x[x.len() - 1].abs() / x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(quiet < 1e-6, "the record does not end quiet: {quiet:.2e}");
        let freqs: Vec<f64> = (2..=200).map(|i| 0.5 * i as f64).collect();
        let spec: Vec<(f64, f64)> = freqs.iter().map(|&f| dtft(&x, f, fs)).collect();
        let big = spec.iter().map(|s| s.0.hypot(s.1)).fold(0.0, f64::max);
        let w0 = 2.0 * PI * f0;
        let (mut worst, mut worst_analog, mut used): (f64, f64, usize) = (0.0, 0.0, 0);
        for (&f, &(xr, xi)) in freqs.iter().zip(&spec) {
            if xr.hypot(xi) < 2e-3 * big {
                continue;
            }
            used += 1;
            let (yr, yi) = dtft(&y, f, fs);
            let d = xr * xr + xi * xi;
            let (hr, hi) = ((yr * xr + yi * xi) / d, (yi * xr - yr * xi) / d);
            let h = |w: f64| {
                // (2ζω0 jw + ω0²) / (ω0² − w² + j 2ζω0 w)
                let (nr, ni) = (w0 * w0, 2.0 * zeta * w0 * w);
                let (dr, di) = (w0 * w0 - w * w, 2.0 * zeta * w0 * w);
                let dd = dr * dr + di * di;
                ((nr * dr + ni * di) / dd, (ni * dr - nr * di) / dd)
            };
            let warped = w0 * (PI * f / fs).tan() / (PI * f0 / fs).tan();
            let (cr, ci) = h(warped);
            let (ar, ai) = h(2.0 * PI * f);
            let mag = cr.hypot(ci);
            let err = (hr - cr).hypot(hi - ci) / mag;
            worst = worst.max(err);
            worst_analog = worst_analog.max((hr - ar).hypot(hi - ai) / ar.hypot(ai));
        }
        let (rr, ri) = {
            let (xr, xi) = dtft(&x, f0, fs);
            let (yr, yi) = dtft(&y, f0, fs);
            let d = xr * xr + xi * xi;
            ((yr * xr + yi * xi) / d, (yi * xr - yr * xi) / d)
        };
        let peak = ((1.0 + 4.0 * zeta * zeta) / (4.0 * zeta * zeta)).sqrt();
        eprintln!(
            "mount f0={f0} ζ={zeta}: {used} frequencies, worst rel. error {worst:.2e} vs the prewarped form, {worst_analog:.2e} vs the analog one; |H(f0)| {:.6} (closed form √(1+4ζ²)/(2ζ) = {peak:.6})",
            rr.hypot(ri)
        );
        assert!(used >= 20, "too few frequencies with energy: {used}");
        // The filter is linear, starts at rest (the truck at rest reads 0) and the record ends
        // quiet, so the ratio of the spectra is its response: measured worst 6.5e-6 of |H| (at
        // the weakest frequencies used, 0.2 % of the spectrum's peak), 4e-7 at f0. Tolerance
        // 5e-5; the unwarped analog form is 3-5 % off, a damping ratio off by 1 % moves
        // |H(f0)| by ~1 %.
        assert!(
            worst < 5e-5,
            "mount f0={f0} ζ={zeta}: frequency response off its closed form by {worst:.3e}"
        );
        assert!(
            (rr.hypot(ri) - peak).abs() < 1e-5 * peak,
            "mount f0={f0} ζ={zeta}: |H(f0)| {} vs {peak}",
            rr.hypot(ri)
        );
    }
}

/// The neutral mount (1e9 Hz) and a mount at or above 0.45 × the sample rate leave the signal
/// as it is (docs/model.md#effects: a rigid mount changes nothing).
#[test]
fn sensor_mount_rigid_is_neutral() {
    let base = truck(&[]);
    let eq = base.equilibrium().unwrap();
    let p = SimParams::default();
    let x = base
        .simulate(&Course::single_obstacle(), 10.0, &eq, &p)
        .unwrap()
        .seat_accel_ms2;
    for e in [
        "sensor-mount-resonance",
        "sensor-mount-resonance:freq_hz=450,damping_ratio=0.1",
    ] {
        let y = truck(&[e])
            .simulate(&Course::single_obstacle(), 10.0, &eq, &p)
            .unwrap()
            .seat_accel_ms2;
        assert_eq!(x, y, "{e}");
    }
}

// ---------------------------------------------------------------------------------------------
// obstacle-height: every obstacle's height replaced. The INRS contact (docs/model.md#contact),
// computed here for a wheel at height z above the ground over an obstacle of height h:
// δ = R − z, δ_o = R − z + h, L = 2√(R² − z²), L_o = 2√(R² − (z − h)²),
// r_h = |print_o ∩ [0, l]| / L_o, r_b = 1 − |print ∩ [−Δ, l + Δ]| / L,
// F_e = P_b(r_b) F(δ) [δ > 0] + P_h(r_h) F(δ_o) [δ_o > 0], P clamped to [0, 1].
// ---------------------------------------------------------------------------------------------

fn poly_clamped(s: &ShapeFactor, r: f64) -> f64 {
    s.coefficients()
        .iter()
        .rev()
        .fold(0.0, |acc, c| acc * r + c)
        .clamp(0.0, 1.0)
}

fn law(l: &LoadLaw, d: f64) -> f64 {
    l.c1_n_per_m * d + l.c2_n_per_m2 * d * d + l.c3_n_per_m3 * d * d * d
}

fn chord(r: f64, d: f64) -> f64 {
    if d >= r {
        0.0
    } else {
        2.0 * (r * r - d * d).sqrt()
    }
}

fn overlap(a0: f64, a1: f64, b0: f64, b1: f64) -> f64 {
    (a1.min(b1) - a0.max(b0)).max(0.0)
}

/// The elastic force of every wheel, at poses from the static one to a wheel lifted off the
/// ground onto the obstacle top, across the obstacle, for heights across the calibration box,
/// against the hand computation; and the course's heights and extent.
#[test]
fn obstacle_height_contact_geometry() {
    let tires = TireSet::builtin("pneumatic").unwrap();
    let base = truck(&[]);
    let eq = base.equilibrium().unwrap();
    let v_kmh = 10.0;
    let v = v_kmh / 3.6;
    let mut checked = 0;
    let mut on_top = 0;
    let mut worst: f64 = 0.0;
    for h in [0.004, 0.01, 0.013, 0.025] {
        let t = truck(&[&format!("obstacle-height:height_m={h}")]);
        let en = t.model(&Course::en13059(), v_kmh);
        assert!(en.course.obstacles.iter().all(|o| o.height_m == h));
        assert_eq!(en.course.obstacles.len(), 2);
        let model = t.model(&Course::single_obstacle(), v_kmh);
        let base_model = base.model(&Course::single_obstacle(), v_kmh);
        // The extent of a run does not depend on the height (docs/model.md#obstacle).
        assert_eq!(
            model.course.duration_s(v, 1.675),
            base_model.course.duration_s(v, 1.675)
        );
        let l = 0.15;
        for lift in [0.0, 0.004, 0.008, 0.016] {
            let mut y = eq.state();
            y[0] += lift;
            for (i, &(a, b)) in WHEELS.iter().enumerate() {
                let tire = if i < 2 { &tires.front } else { &tires.rear };
                let (r, da) = (tire.radius_m, tire.shock_advance_m);
                // Front wheel centres at −1 m at t = 0 (docs/model.md#obstacle); the rear ones one
                // wheelbase behind.
                let x_off = if i < 2 { 0.0 } else { -1.675 };
                for rel in [-0.3, -0.12, -0.05, 0.0, 0.04, 0.075, 0.12, 0.15, 0.2, 0.27] {
                    let tt = (rel - x_off + 1.0) / v;
                    let wv = y[0] + a * y[1] + b * y[2];
                    let z = r + wv;
                    let (dl, dlo) = (r - z, r - z + h);
                    let (lg, lo) = (chord(r, z), chord(r, z - h));
                    let rh = if lo > 0.0 {
                        overlap(rel - lo / 2.0, rel + lo / 2.0, 0.0, l) / lo
                    } else if (0.0..=l).contains(&rel) {
                        1.0
                    } else {
                        0.0
                    };
                    let rb = if lg > 0.0 {
                        1.0 - overlap(rel - lg / 2.0, rel + lg / 2.0, -da, l + da) / lg
                    } else if rel > -da && rel < l + da {
                        0.0
                    } else {
                        1.0
                    };
                    let mut fe = 0.0;
                    if dl > 0.0 {
                        fe += poly_clamped(&tire.lower_shape, rb) * law(&tire.law, dl);
                    }
                    if dlo > 0.0 {
                        fe += poly_clamped(&tire.upper_shape, rh) * law(&tire.law, dlo);
                    }
                    let got = model.wheel(i, tt, &y);
                    worst = worst.max((got.elastic_n - fe).abs() / fe.abs().max(1.0));
                    // Measured 9e-14 relative (rounding: the code evaluates the polynomials by
                    // Estrin's scheme, this test by Horner's). Tolerance 1e-11; 0.1 mm of
                    // height moves F_e on the obstacle by tens of N.
                    assert!(
                        (got.elastic_n - fe).abs() <= 1e-11 * fe.abs().max(1.0),
                        "h={h} lift={lift} wheel {i} rel={rel}: F_e {} vs hand {fe}",
                        got.elastic_n
                    );
                    assert!((got.deflection_m - dl).abs() < 1e-15);
                    checked += 1;
                    if dl <= 0.0 && fe > 0.0 {
                        on_top += 1;
                    }
                }
            }
        }
    }
    eprintln!(
        "obstacle height: {checked} contact evaluations, {on_top} on the obstacle top only, worst rel. error {worst:.2e}"
    );
    assert!(on_top > 0, "no pose reached the obstacle top alone");
}

// ---------------------------------------------------------------------------------------------
// stiffness-error: each axle's law scaled by its factor. Statics written here: the static pose
// solves ΣF_i = M g, Σ a_i F_i = 0, Σ b_i F_i = 0 with F_i = P_b(1) k_axle F(δ_i),
// δ_i = −(Z + a_i θ + b_i φ) (docs/model.md#vehicle, "Where a run starts").
// ---------------------------------------------------------------------------------------------

/// The static pose solved by Newton's method written here.
fn static_pose(tires: &TireSet, kf: f64, kr: f64) -> ([f64; 3], [f64; 4]) {
    let pb = [&tires.front, &tires.rear].map(|t| poly_clamped(&t.lower_shape, 1.0));
    let laws = [&tires.front.law, &tires.rear.law];
    let force = |i: usize, d: f64| {
        let ax = usize::from(i >= 2);
        let k = [kf, kr][ax];
        let l = laws[ax];
        (
            pb[ax] * k * law(l, d),
            pb[ax] * k * (l.c1_n_per_m + 2.0 * l.c2_n_per_m2 * d + 3.0 * l.c3_n_per_m3 * d * d),
        )
    };
    let mut q = [-0.01, 0.0, 0.0];
    for _ in 0..50 {
        let mut r = [-MASS_KG * GRAVITY, 0.0, 0.0];
        let mut j = [[0.0; 3]; 3];
        for (i, &(a, b)) in WHEELS.iter().enumerate() {
            let s = [1.0, a, b];
            let d = -(q[0] + a * q[1] + b * q[2]);
            let (f, kd) = force(i, d);
            for row in 0..3 {
                r[row] += s[row] * f;
                for col in 0..3 {
                    j[row][col] -= s[row] * kd * s[col];
                }
            }
        }
        // Solve J dq = −r by Cramer's rule.
        let det3 = |m: &[[f64; 3]; 3]| {
            m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
        };
        let d = det3(&j);
        for c in 0..3 {
            let mut mc = j;
            for row in 0..3 {
                mc[row][c] = -r[row];
            }
            q[c] += det3(&mc) / d;
        }
    }
    let loads = [0, 1, 2, 3].map(|i| force(i, -(q[0] + WHEELS[i].0 * q[1] + WHEELS[i].1 * q[2])).0);
    (q, loads)
}

/// The static pose and wheel loads with each axle's law scaled, against the statics solved
/// here; the unscaled ones against the reference figures of docs/model.md#vehicle.
#[test]
fn stiffness_error_statics() {
    let tires = TireSet::builtin("pneumatic").unwrap();
    let (q, loads) = static_pose(&tires, 1.0, 1.0);
    // docs/model.md#vehicle: FL 8673 N, FR 7452 N, RL 9246 N, RR 8180 N; heave −12.83 mm,
    // pitch +1.159 mrad, roll −1.621 mrad (printed to 1 N and 4 digits).
    for (got, doc) in loads.iter().zip([8673.0, 7452.0, 9246.0, 8180.0]) {
        assert!((got - doc).abs() <= 0.5, "hand statics {loads:?}");
    }
    assert!((q[0] * 1e3 + 12.83).abs() <= 0.005, "{q:?}");
    assert!((q[1] * 1e3 - 1.159).abs() <= 0.0005, "{q:?}");
    assert!((q[2] * 1e3 + 1.621).abs() <= 0.0005, "{q:?}");
    for (kf, kr) in [
        (1.0, 1.0),
        (1.08, 1.08),
        (0.85, 0.9),
        (0.7, 1.3),
        (1.3, 0.7),
    ] {
        let t = truck(&[&format!(
            "stiffness-error:front_factor={kf},rear_factor={kr}"
        )]);
        let eq = t.equilibrium().unwrap();
        let (q, loads) = static_pose(&tires, kf, kr);
        let dq = [eq.heave_m - q[0], eq.pitch_rad - q[1], eq.roll_rad - q[2]];
        let dl = (0..4)
            .map(|i| (eq.wheel_loads_n[i] - loads[i]).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "stiffness kf={kf} kr={kr}: pose − hand ({:.2e}, {:.2e}, {:.2e}), loads − hand ≤ {dl:.2e} N; heave {:.4} mm",
            dq[0],
            dq[1],
            dq[2],
            eq.heave_m * 1e3
        );
        // Both Newton solutions converge to rounding: measured 2e-14 m (rad) and 2e-8 N.
        // Tolerances 1e-12 and 1e-6 N; a factor off by 0.1 % moves the heave by ~1e-5 m.
        assert!(
            dq.iter().all(|d| d.abs() < 1e-12),
            "kf={kf} kr={kr}: pose {dq:?} off the hand statics"
        );
        assert!(dl < 1e-6, "kf={kf} kr={kr}: loads off by {dl} N");
    }
}

/// Over the obstacle as on flat ground, the elastic force of each wheel scales by its axle's
/// factor exactly (F_e is linear in the law, docs/model.md#contact).
#[test]
fn stiffness_error_scales_each_axle() {
    let (kf, kr) = (0.85, 1.2);
    let base = truck(&[]);
    let t = truck(&[&format!(
        "stiffness-error:front_factor={kf},rear_factor={kr}"
    )]);
    let eq = base.equilibrium().unwrap();
    let m0 = base.model(&Course::single_obstacle(), 8.0);
    let m1 = t.model(&Course::single_obstacle(), 8.0);
    let v = 8.0 / 3.6;
    let mut n = 0;
    for rel in [-0.5, -0.1, 0.0, 0.07, 0.15, 0.22] {
        for i in 0..4 {
            let x_off = if i < 2 { 0.0 } else { -1.675 };
            let tt = (rel - x_off + 1.0) / v;
            let mut y = eq.state();
            y[0] += 0.002;
            let (e0, e1) = (m0.wheel(i, tt, &y).elastic_n, m1.wheel(i, tt, &y).elastic_n);
            let k = if i < 2 { kf } else { kr };
            assert!(
                (e1 - k * e0).abs() <= 1e-12 * e0.abs().max(1.0),
                "wheel {i} rel={rel}: {e1} vs {k} × {e0}"
            );
            n += usize::from(e0 > 0.0);
        }
    }
    assert!(n > 12, "{n}");
}

// ---------------------------------------------------------------------------------------------
// speed-dependent-damping: per axle C(v) = C10 + slope (v − 10) + curv (v − 10)², clipped at 0,
// in place of the constant C (docs/model.md#effects), in the contact force
// F = max(F_e − C ẇ, 0) while F_e > 0 (docs/model.md#contact).
// ---------------------------------------------------------------------------------------------

/// The damping of each wheel and its contact force with the wheel moving, at speeds across the
/// range, against the documented law; it clips at 0 where the line goes negative.
#[test]
fn speed_dependent_damping_law() {
    let (c10f, sf, qf, c10r, sr, qr) = (1300.0, -80.0, -15.0, 1250.0, -40.0, 10.0);
    let t = truck(&[&format!(
        "speed-dependent-damping:front_c10={c10f},front_slope={sf},rear_c10={c10r},rear_slope={sr},front_curv={qf},rear_curv={qr}"
    )]);
    let eq = t.equilibrium().unwrap();
    let mut clipped = 0;
    for v in [0.5, 2.0, 5.0, 10.0, 13.0, 15.0, 20.0, 30.0] {
        let m = t.model(&Course::single_obstacle(), v);
        let dv = v - 10.0;
        let cf = (c10f + sf * dv + qf * dv * dv).max(0.0);
        let cr = (c10r + sr * dv + qr * dv * dv).max(0.0);
        clipped += usize::from(cf == 0.0);
        for (i, &(a, b)) in WHEELS.iter().enumerate() {
            let c = if i < 2 { cf } else { cr };
            assert_eq!(m.stations[i].damping_n_s_per_m, c, "v={v} wheel {i}");
            // The force with the wheel moving (flat ground, t = 0: 1 m before the obstacle).
            let mut y = eq.state();
            y[3] = 0.05;
            y[4] = -0.02;
            y[5] = 0.03;
            let e = m.wheel(i, 0.0, &y);
            let wdot = y[3] + a * y[4] + b * y[5];
            let expect = (e.elastic_n - c * wdot).max(0.0);
            assert!(
                (e.force_n - expect).abs() <= 1e-9 * expect.max(1.0),
                "v={v} wheel {i}: force {} vs {expect}",
                e.force_n
            );
        }
    }
    // The front quadratic goes negative at 30 km/h: 1300 − 1600 − 6000 < 0.
    assert!(clipped >= 1);
}
