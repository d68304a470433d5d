//! Performance targets: one speed, the 14-speed sweep on one and two threads,
//! a batch of sweeps (`sweep_batch`, longest run first) on one and two threads, the chapter-5
//! study, the cost of one right-hand-side call, and the sweep's floor (its recorded
//! right-hand-side calls replayed with nothing else, plus the γRMS criterion) with the sweep's
//! ratio to it. Run with `cargo bench --bench simulate`.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use tirelab::criteria::GammaRmsSettings;
use tirelab::road::Course;
use tirelab::sim::integrate::OdeSystem;
use tirelab::sim::{RhsCalls, SimParams};
use tirelab::tire::TireSet;
use tirelab::truck::{default_speeds, sweep_batch, Truck};
use tirelab::vehicle::Vehicle;

fn truck() -> Truck {
    Truck::new(Vehicle::fd20(), TireSet::builtin("pneumatic").unwrap()).unwrap()
}

/// The γRMS-only path (what sweeps and objectives use).
fn fast_params() -> SimParams {
    SimParams {
        contact_stats: false,
        ..Default::default()
    }
}

fn benches(c: &mut Criterion) {
    let t = truck();
    let eq = t.equilibrium().unwrap();
    let g = GammaRmsSettings::default();
    let p = fast_params();
    let speeds = default_speeds();

    let s = t.sweep(&speeds, &p, &g).unwrap();
    eprintln!(
        "sweep: {} RHS evaluations, {} steps, {} rejected, {} events over 14 speeds",
        s.rhs_evals,
        s.runs.iter().map(|r| r.stats.steps).sum::<u64>(),
        s.runs.iter().map(|r| r.stats.rejected).sum::<u64>(),
        s.runs.iter().map(|r| r.stats.events).sum::<u64>()
    );

    c.bench_function("one speed (10 km/h, pneumatic, gamma_rms)", |b| {
        b.iter(|| t.gamma_rms(&eq, black_box(10.0), &p, &g).unwrap().0)
    });
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        c.bench_function(&format!("14-speed sweep, {threads} thread(s)"), |b| {
            b.iter(|| {
                pool.install(|| {
                    t.sweep(black_box(&speeds), &p, &g)
                        .unwrap()
                        .mean_gamma_rms_ms2
                })
            })
        });
    }
    // A batch of sweeps (the three built-in sets at two damping values, 84 runs), as a design
    // study or an optimiser generation evaluates them.
    let batch: Vec<Truck> = ["pneumatic", "solid", "mixed"]
        .iter()
        .flat_map(|n| {
            let set = TireSet::builtin(n).unwrap();
            [1.0, 2.0].map(|k| {
                let (f, r) = (set.front.damping_n_s_per_m, set.rear.damping_n_s_per_m);
                Truck::new(Vehicle::fd20(), set.clone().with_damping(k * f, k * r)).unwrap()
            })
        })
        .collect();
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        c.bench_function(
            &format!("batch of 6 sweeps (84 runs), {threads} thread(s)"),
            |b| {
                b.iter(|| {
                    pool.install(|| {
                        sweep_batch(black_box(&batch), &speeds, &p, &g)
                            .unwrap()
                            .len()
                    })
                })
            },
        );
    }

    let full = SimParams::default();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    c.bench_function("14-speed sweep with contact statistics, 1 thread", |b| {
        b.iter(|| {
            pool.install(|| {
                t.sweep(black_box(&speeds), &full, &g)
                    .unwrap()
                    .mean_gamma_rms_ms2
            })
        })
    });

    // The whole chapter 5 (24 configurations x 14 speeds + 24 EN 13059 runs).
    let study = tirelab::study::Study::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/chapter5.toml"
    )))
    .unwrap();
    let opts = tirelab::study::run::RunOptions::default();
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        c.bench_function(
            &format!("chapter-5 study (360 runs), {threads} thread(s)"),
            |b| b.iter(|| pool.install(|| tirelab::study::run::run(&study, &opts).unwrap().runs)),
        );
    }

    let model = t.model(&Course::single_obstacle(), 10.0);
    let y = eq.state();
    c.bench_function("RHS call, crossing the obstacle", |b| {
        let mut i = 0u32;
        b.iter(|| {
            i = i.wrapping_add(1);
            let tt = 0.35 + f64::from(i % 512) * 1e-3;
            model.rhs(black_box(tt), black_box(&y))
        })
    });
    c.bench_function("RHS call, flat ground", |b| {
        b.iter(|| model.rhs(black_box(2.5), black_box(&y)))
    });

    floor(c, &t, &speeds, &p, &g);
}

/// The floor of a sweep: the right-hand-side calls its tolerance needs, recorded from the real
/// runs and replayed on the model alone, plus the γRMS filter and criterion on each run's
/// samples; no integrator, no sampling, no events. The sweep's time over it is what the
/// integrator and the output add.
fn floor(c: &mut Criterion, t: &Truck, speeds: &[f64], p: &SimParams, g: &GammaRmsSettings) {
    let eq = t.equilibrium().unwrap();
    let models: Vec<_> = speeds
        .iter()
        .map(|&v| t.model(&Course::single_obstacle(), v))
        .collect();
    let recs: Vec<RhsCalls> = models
        .iter()
        .map(|m| RhsCalls::record(m, &eq, p).unwrap())
        .collect();
    let sweep = t.sweep(speeds, p, g).unwrap();
    // The recorded runs are the sweep's own: same samples, same calls (plus the one call at the
    // static pose of each run that starts at rest).
    for (r, run) in recs.iter().zip(&sweep.runs) {
        let (gr, _) =
            tirelab::criteria::gamma_rms(&r.response().seat_accel_ms2, r.response().dt_s, g);
        assert_eq!(gr, run.gamma_rms_ms2);
    }
    let calls: usize = recs.iter().map(|r| r.len()).sum();
    eprintln!(
        "floor: {calls} recorded RHS calls against the sweep's {} RHS evaluations",
        sweep.rhs_evals
    );
    let floor_once = || {
        recs.iter()
            .map(|r| {
                let resp = r.response();
                r.replay() + tirelab::criteria::gamma_rms(&resp.seat_accel_ms2, resp.dt_s, g).0
            })
            .sum::<f64>()
    };
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    c.bench_function(
        "14-speed sweep floor (RHS calls replayed + γRMS criterion), 1 thread",
        |b| b.iter(|| black_box(floor_once())),
    );
    // The ratio, from interleaved rounds on the pool's one thread (both on the same core and
    // its caches): each round times 10 sweeps, then (after one untimed replay, so that the
    // recorded calls are in cache as a run's states are in registers) 10 floors; medians of 41
    // rounds' means.
    let (mut ts, mut tf) = (vec![], vec![]);
    for _ in 0..41 {
        let (s, f) = one.install(|| {
            let t0 = std::time::Instant::now();
            for _ in 0..10 {
                black_box(t.sweep(speeds, p, g).unwrap().mean_gamma_rms_ms2);
            }
            let s = t0.elapsed().as_secs_f64() / 10.0;
            black_box(floor_once());
            let t1 = std::time::Instant::now();
            for _ in 0..10 {
                black_box(floor_once());
            }
            (s, t1.elapsed().as_secs_f64() / 10.0)
        });
        ts.push(s);
        tf.push(f);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    // Each round's own ratio, too: its sweeps and floors ran within some 50 ms of each other,
    // so a change of the machine's speed between rounds moves them less; their quartiles show
    // how far the rounds spread.
    let mut per_round: Vec<f64> = ts.iter().zip(&tf).map(|(s, f)| s / f).collect();
    per_round.sort_by(f64::total_cmp);
    let (s, f) = (median(&mut ts), median(&mut tf));
    eprintln!(
        "sweep / floor: {:.2} (sweep {:.2} ms, floor {:.2} ms, medians of 41 rounds, 1 thread)",
        s / f,
        s * 1e3,
        f * 1e3
    );
    eprintln!(
        "sweep / floor per round: quartiles {:.2} / {:.2} / {:.2} (41 rounds)",
        per_round[10], per_round[20], per_round[30]
    );
}

criterion_group! {
    name = simulate;
    config = Criterion::default().sample_size(50).measurement_time(std::time::Duration::from_secs(3));
    targets = benches
}
criterion_main!(simulate);
