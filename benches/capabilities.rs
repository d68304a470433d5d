//! What a user waits on: each capability through the library path the CLI takes,
//! outputs written to a fresh temporary folder per iteration (so an optimisation never resumes a
//! journal). The chapter-5 study, 300-evaluation optimisations of
//! `studies/optimise-cubic-split.toml` (its surrogate run, and CMA-ES on the same problem for
//! contrast), the Pareto study `studies/pareto.toml` at a reduced budget, and the discrepancy
//! workflow on `examples/measured/stiffer-tires`, and one shift evaluation (time domain and
//! spectral fast path) with the whole `studies/shift.toml`. The Sobol analysis is `benches/sensitivity.rs`,
//! the sweep and the batch of sweeps `benches/simulate.rs`.
//!
//! Run with `cargo bench --bench capabilities` (about 6 min: the surrogate run alone is ~13 s
//! per iteration and criterion takes at least 10), or one capability with a filter, e.g.
//! `cargo bench --bench capabilities -- pareto`.

use std::path::{Path, PathBuf};

use criterion::{criterion_group, criterion_main, Criterion};
use tirelab::study::optimise::OptimiseStudy;
use tirelab::study::AnyStudy;

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn optimise_study(rel: &str) -> OptimiseStudy {
    match AnyStudy::load(&repo(rel)).unwrap() {
        AnyStudy::Optimise(s) => *s,
        _ => panic!("{rel}: an optimisation study"),
    }
}

/// What `tirelab study FILE --out DIR` runs for an optimisation study: the runs, the report.
fn run_optimise(study: &OptimiseStudy) -> usize {
    let dir = tempfile::tempdir().unwrap();
    let (res, tires) = tirelab::study::optimise::run(study, dir.path(), false, false).unwrap();
    tirelab::report::write_optimise(&res, &tires, dir.path())
        .unwrap()
        .len()
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

fn chapter5(c: &mut Criterion) {
    let study = tirelab::study::Study::load(&repo("studies/chapter5.toml")).unwrap();
    let opts = tirelab::study::run::RunOptions::default();
    let pool = pool(2);
    c.bench_function("chapter-5 study, report written, 2 threads", |b| {
        b.iter(|| {
            pool.install(|| {
                let dir = tempfile::tempdir().unwrap();
                let res = tirelab::study::run::run(&study, &opts).unwrap();
                tirelab::report::write_study(&study, &res, dir.path())
                    .unwrap()
                    .len()
            })
        })
    });
}

fn optimise(c: &mut Criterion) {
    let base = optimise_study("studies/optimise-cubic-split.toml");
    let surrogate = base.runs.iter().find(|r| r.name == "surrogate").unwrap();
    assert_eq!(
        surrogate.budget, 300,
        "the study's surrogate run is the 300-evaluation target"
    );
    let mut study = base.clone();
    study.runs = vec![surrogate.clone()];
    let pool = pool(2);
    c.bench_function(
        "optimise-cubic-split, surrogate, 300 evaluations, 2 threads",
        |b| b.iter(|| pool.install(|| run_optimise(&study))),
    );
    let mut cma = surrogate.clone();
    cma.name = "cmaes".into();
    cma.optimiser = "cmaes".into();
    study.runs = vec![cma];
    c.bench_function(
        "optimise-cubic-split, CMA-ES, 300 evaluations, 2 threads",
        |b| b.iter(|| pool.install(|| run_optimise(&study))),
    );
}

fn pareto(c: &mut Criterion) {
    let mut study = optimise_study("studies/pareto.toml");
    // A tenth of the study's budgets (NSGA-II 480 -> 48: two generations of 24; ParEGO 160 ->
    // 16), so one iteration is a couple of seconds; the full study is timed in docs/lab/pareto.md.
    for r in &mut study.runs {
        r.budget /= 10;
    }
    let pool = pool(2);
    c.bench_function(
        "pareto, budgets / 10 (NSGA-II 48, ParEGO 16), 2 threads",
        |b| b.iter(|| pool.install(|| run_optimise(&study))),
    );
}

fn discrepancy(c: &mut Criterion) {
    let set =
        tirelab::discrepancy::measured::MeasuredSet::load(&repo("examples/measured/stiffer-tires"))
            .unwrap();
    let opts = tirelab::discrepancy::Options::default();
    let pool = pool(2);
    c.bench_function(
        "discrepancy, examples/measured/stiffer-tires, 2 threads",
        |b| {
            b.iter(|| {
                pool.install(|| {
                    let dir = tempfile::tempdir().unwrap();
                    let out = tirelab::discrepancy::run(&set, &opts).unwrap();
                    tirelab::report::write_discrepancy(&set, &out, dir.path(), 0.0)
                        .unwrap()
                        .len()
                })
            })
        },
    );
}

/// One evaluation of `studies/shift.toml`'s day for one design (the pneumatic truck): 14 floor
/// records and events, on the time-domain reference and on the spectral fast path; and the
/// whole study (every design and its obstacle sweep, report written).
fn shift(c: &mut Criterion) {
    let AnyStudy::Shift(study) = AnyStudy::load(&repo("studies/shift.toml")).unwrap() else {
        panic!("studies/shift.toml: a shift study")
    };
    let truck = study.designs[0].truck.clone();
    let sim = tirelab::sim::SimParams::default();
    let pool = pool(2);
    for method in [
        tirelab::shift::FloorMethod::Time,
        tirelab::shift::FloorMethod::Spectral,
    ] {
        let mut shift = study.shift.clone();
        shift.floor_method = method;
        c.bench_function(
            &format!("one shift evaluation, {method:?}, 2 threads"),
            |b| b.iter(|| pool.install(|| shift.evaluate(&truck, &sim).unwrap().a8_ms2)),
        );
    }
    let label = format!(
        "shift study, {} designs, report written, 2 threads",
        study.designs.len()
    );
    c.bench_function(&label, |b| {
        b.iter(|| {
            pool.install(|| {
                let dir = tempfile::tempdir().unwrap();
                let res = tirelab::study::shift::run(&study, &sim, false).unwrap();
                tirelab::report::write_shift(&res, dir.path())
                    .unwrap()
                    .len()
            })
        })
    });
}

criterion_group! {
    name = capabilities;
    // Seconds per iteration: criterion's minimum of 10 samples, one flat batch each.
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(std::time::Duration::from_millis(1))
        .measurement_time(std::time::Duration::from_secs(1));
    targets = chapter5, optimise, pareto, discrepancy, shift
}
criterion_main!(capabilities);
