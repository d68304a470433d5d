//! The optimiser benchmark (`studies/optimiser-benchmark.toml`, docs/lab/optimiser-benchmark.md):
//! the surrogate's median best is below Nelder–Mead's and CMA-ES's after 50 and after 100
//! evaluations, on the benchmark's own 8-variable tire problem and seeds, and the lab notes'
//! table prints what the runs give (`common::assert_printed`), so that neither the claim nor the
//! table can drift silently.
//!
//! CI: seeds 1–5 of the three optimisers the claim names (15 runs of 100 evaluations). The
//! whole table (random and particle swarm too) and the seeds 6–10 study are behind `#[ignore]`:
//! `cargo test --release --test optimiser_benchmark -- --ignored`.

mod common;
use common::assert_printed;

use std::path::Path;

use rayon::prelude::*;
use tirelab::optimise::optimise;
use tirelab::study::optimise::{OptimiseStudy, RawOptimiseStudy};

fn study(file: &str) -> OptimiseStudy {
    let text = std::fs::read_to_string(Path::new("studies").join(file)).unwrap();
    let raw: RawOptimiseStudy = toml::from_str(&text).unwrap();
    OptimiseStudy::validate(raw, Path::new("studies")).unwrap()
}

fn lab() -> String {
    std::fs::read_to_string("docs/lab/optimiser-benchmark.md").unwrap()
}

/// The figures of one optimiser over the study's seeds: best after 50 and after 100
/// evaluations per seed (from `best_so_far`, as the lab notes read `results.json`), and the
/// evaluations until the best is ≤ 1.00 m/s² (`None`: not reached).
struct Figures {
    after_50: Vec<f64>,
    after_100: Vec<f64>,
    to_target: Vec<Option<usize>>,
}

/// Run `optimiser` on every run of `study` that names it (each with its own seed and budget),
/// as `tirelab study` does (batch of 2, no journal).
fn figures(s: &OptimiseStudy, optimiser: &str) -> Figures {
    let runs: Vec<_> = s.runs.iter().filter(|r| r.optimiser == optimiser).collect();
    assert_eq!(runs.len(), 5, "{optimiser}");
    // The runs are independent: two at a time (each one's batch runs in parallel too, and the
    // result does not depend on the thread count: tests/optimise.rs).
    let outs: Vec<_> = runs
        .par_iter()
        .map(|r| {
            assert_eq!(r.budget, 100);
            optimise(
                &r.problem,
                &r.optimiser,
                r.seed,
                r.budget,
                r.batch,
                None,
                false,
                None,
            )
            .unwrap()
        })
        .collect();
    let at = |o: &tirelab::optimise::RunOutcome, n: usize| o.best_so_far[n - 1].unwrap();
    Figures {
        after_50: outs.iter().map(|o| at(o, 50)).collect(),
        after_100: outs.iter().map(|o| at(o, 100)).collect(),
        to_target: outs
            .iter()
            .map(|o| {
                o.best_so_far
                    .iter()
                    .position(|b| b.is_some_and(|b| b <= 1.00))
                    .map(|i| i + 1)
            })
            .collect(),
    }
}

fn median(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The lab table's row of an optimiser: its cells after the label, as printed.
fn row(text: &str, label: &str) -> Vec<String> {
    let line = text
        .lines()
        .find(|l| l.starts_with(&format!("| {label} ")))
        .unwrap_or_else(|| panic!("no row {label:?}"));
    line.trim_matches('|')
        .split('|')
        .skip(1)
        .map(|c| c.trim().replace("**", ""))
        .collect()
}

/// The row's cells hold the figures: medians after 50 and 100 at 4 decimals, every seed's best
/// after 100, and the evaluations to ≤ 1.00 (median and how many seeds reached it).
fn assert_row(cells: &[String], what: &str, f: &Figures) {
    let line = cells.join(" | ");
    assert_printed(
        &line,
        &format!("{what} median after 50"),
        median(&f.after_50),
        &cells[0],
    );
    assert_printed(
        &line,
        &format!("{what} median after 100"),
        median(&f.after_100),
        &cells[1],
    );
    let seeds: Vec<String> = f.after_100.iter().map(|b| format!("{b:.4}")).collect();
    assert_eq!(
        cells[2],
        seeds.join(" / "),
        "{what}: best after 100 per seed"
    );
    let reached: Vec<f64> = f.to_target.iter().flatten().map(|&n| n as f64).collect();
    let target = if reached.is_empty() {
        format!("– (0/{})", f.to_target.len())
    } else {
        // The median of the seeds that reached the target (the lower-upper mean when even).
        let mut r = reached.clone();
        r.sort_by(f64::total_cmp);
        let m = if r.len() % 2 == 1 {
            r[r.len() / 2]
        } else {
            0.5 * (r[r.len() / 2 - 1] + r[r.len() / 2])
        };
        format!("{m} ({}/{})", r.len(), f.to_target.len())
    };
    assert_eq!(cells[3], target, "{what}: evaluations to <= 1.00");
}

/// The claim of docs/lab/optimiser-benchmark.md#the-comparison: "its median at or below the best
/// of Nelder–Mead and CMA-ES after 50 and after 100 evaluations", on seeds 1–5. Measured:
/// after 50, 0.8788 against 1.1023 (Nelder–Mead) and 1.1766 (CMA-ES), a 20 % margin; after 100,
/// 0.8454 against 0.8999 and 0.8669, 2.5 %; every surrogate seed ends on the vertex optimum
/// 0.8454. The margins asserted are half of those measured, and the table's figures are
/// asserted at their printed 4 decimals (the runs are deterministic).
#[test]
fn the_surrogate_beats_nelder_mead_and_cmaes_after_50_and_100_evaluations() {
    let s = study("optimiser-benchmark.toml");
    let text = lab();
    let sur = figures(&s, "surrogate");
    let nm = figures(&s, "nelder-mead");
    let cma = figures(&s, "cmaes");
    let (s50, s100) = (median(&sur.after_50), median(&sur.after_100));
    let rival50 = median(&nm.after_50).min(median(&cma.after_50));
    let rival100 = median(&nm.after_100).min(median(&cma.after_100));
    eprintln!("after 50: surrogate {s50:.4}, best rival {rival50:.4}");
    eprintln!("after 100: surrogate {s100:.4}, best rival {rival100:.4}");
    assert!(
        s50 <= 0.90 * rival50,
        "after 50 evaluations the surrogate's median {s50:.4} is not 10 % below the best of Nelder–Mead and CMA-ES, {rival50:.4}"
    );
    assert!(
        s100 <= (1.0 - 0.0125) * rival100,
        "after 100 evaluations the surrogate's median {s100:.4} is not 1.25 % below the best of Nelder–Mead and CMA-ES, {rival100:.4}"
    );
    // Every seed of the surrogate reaches the vertex optimum within 100 evaluations (0.8454 at
    // 4 decimals: the lab notes' "every seed on the vertex").
    for (i, b) in sur.after_100.iter().enumerate() {
        assert_eq!(format!("{b:.4}"), "0.8454", "surrogate seed {}", i + 1);
    }
    assert_row(&row(&text, "GP + EI × PoF (surrogate)"), "surrogate", &sur);
    assert_row(
        &row(&text, "Nelder–Mead (argmin, seeded simplex)"),
        "Nelder–Mead",
        &nm,
    );
    assert_row(&row(&text, "CMA-ES"), "CMA-ES", &cma);
}

/// The rest of the table of seeds 1–5 (random search and the particle swarm), and the table of
/// seeds 6–10 (`studies/optimiser-benchmark-seeds-6-10.toml`), where the claim holds too:
/// 0.9432 against 1.2929 / 1.3840 after 50, 0.8454 against 0.9167 / 0.9924 after 100.
#[test]
#[ignore = "a minute or two: 35 runs of 100 evaluations of the 8-variable tire problem"]
fn the_whole_benchmark_tables_are_what_the_runs_give() {
    let text = lab();
    let s = study("optimiser-benchmark.toml");
    // The seeds 1–5 table is the first, the seeds 6–10 table the second.
    let (first, second) = text.split_at(text.find("seeds 6–10 (").unwrap());
    assert_row(
        &row(first, "random (Latin hypercube)"),
        "random",
        &figures(&s, "random"),
    );
    assert_row(
        &row(first, "particle swarm (argmin)"),
        "particle swarm",
        &figures(&s, "particle-swarm"),
    );
    let s = study("optimiser-benchmark-seeds-6-10.toml");
    let sur = figures(&s, "surrogate");
    let nm = figures(&s, "nelder-mead");
    let cma = figures(&s, "cmaes");
    for (label, f) in [
        ("random (Latin hypercube)", figures(&s, "random")),
        ("particle swarm", figures(&s, "particle-swarm")),
    ] {
        assert_row(&row(second, label), label, &f);
    }
    assert_row(&row(second, "GP + EI × PoF"), "surrogate", &sur);
    assert_row(&row(second, "Nelder–Mead"), "Nelder–Mead", &nm);
    assert_row(&row(second, "CMA-ES"), "CMA-ES", &cma);
    let rival50 = median(&nm.after_50).min(median(&cma.after_50));
    let rival100 = median(&nm.after_100).min(median(&cma.after_100));
    assert!(median(&sur.after_50) <= 0.90 * rival50);
    assert!(median(&sur.after_100) <= (1.0 - 0.0125) * rival100);
}
