//! Cost of a Sobol analysis: the estimator and bootstrap alone on the
//! Ishigami function (N = 1024, 1000 replicates), and a small analysis of the 8-variable study
//! `studies/optimise-cubic-split.toml` (N = 4: 40 projected designs, each a 14-speed sweep).
//! Run with `cargo bench --bench sensitivity`.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use tirelab::sensitivity::{analyse, problem, Settings};
use tirelab::study::AnyStudy;

fn ishigami(u: &[f64]) -> f64 {
    use std::f64::consts::PI;
    let x: Vec<f64> = u.iter().map(|u| -PI + 2.0 * PI * u).collect();
    x[0].sin() + 7.0 * x[1].sin().powi(2) + 0.1 * x[2].powi(4) * x[0].sin()
}

fn benches(c: &mut Criterion) {
    let settings = Settings {
        samples: 1024,
        ..Default::default()
    };
    c.bench_function(
        "Sobol, Ishigami, N = 1024, 1000 bootstrap replicates",
        |b| {
            b.iter(|| {
                analyse(3, black_box(&settings), |u| Ok(ishigami(u)), "test", false)
                    .unwrap()
                    .sobol
                    .unwrap()
                    .st
            })
        },
    );
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/optimise-cubic-split.toml"
    );
    let AnyStudy::Optimise(study) = AnyStudy::load(std::path::Path::new(path)).unwrap() else {
        panic!("an optimisation study");
    };
    let opts = problem::Options {
        settings: Settings {
            samples: 4,
            ..Default::default()
        },
        run: None,
        around: None,
        radius: None,
        progress: false,
    };
    c.bench_function("Sobol, optimise-cubic-split, N = 4 (40 designs)", |b| {
        b.iter(|| {
            problem::run(black_box(&study), &opts)
                .unwrap()
                .0
                .evaluations
        })
    });
}

criterion_group! {
    name = sensitivity;
    config = Criterion::default().sample_size(10).measurement_time(std::time::Duration::from_secs(3));
    targets = benches
}
criterion_main!(sensitivity);
