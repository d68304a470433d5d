//! Global sensitivity (which design variables matter for comfort): Sobol indices of the Ishigami
//! function against their closed forms, Morris on a linear function, the CLI on a real optimisation
//! study, the same bytes on one and two threads, and bad input.

use std::path::Path;
use std::process::Output;

use tirelab::sensitivity::{analyse, Method, Settings};

mod common;

/// Ishigami & Homma (1990) with a = 7, b = 0.1 on [−π, π]³.
const A: f64 = 7.0;
const B: f64 = 0.1;

fn ishigami(u: &[f64]) -> f64 {
    use std::f64::consts::PI;
    let x: Vec<f64> = u.iter().map(|u| -PI + 2.0 * PI * u).collect();
    x[0].sin() + A * x[1].sin().powi(2) + B * x[2].powi(4) * x[0].sin()
}

/// The closed forms (Saltelli et al. 2008 §4.9; Sobol' & Levitan 1999):
/// V = a²/8 + bπ⁴/5 + b²π⁸/18 + 1/2, V1 = (1 + bπ⁴/5)²/2, V2 = a²/8, V3 = 0,
/// V13 = b²π⁸ (1/18 − 1/50) = 8 b²π⁸/225, V12 = V23 = V123 = 0.
fn closed_forms() -> ([f64; 3], [f64; 3]) {
    use std::f64::consts::PI;
    let p4 = PI.powi(4);
    let p8 = PI.powi(8);
    let v = A * A / 8.0 + B * p4 / 5.0 + B * B * p8 / 18.0 + 0.5;
    let v1 = 0.5 * (1.0 + B * p4 / 5.0).powi(2);
    let v2 = A * A / 8.0;
    let v13 = 8.0 * B * B * p8 / 225.0;
    ([v1 / v, v2 / v, 0.0], [(v1 + v13) / v, v2 / v, v13 / v])
}

#[test]
fn the_closed_forms_are_the_published_values() {
    // Saltelli et al. 2008 Table 4.1 (a = 7, b = 0.1): S = 0.314, 0.442, 0; ST = 0.558, 0.442, 0.244.
    let (s1, st) = closed_forms();
    for (x, r) in s1
        .iter()
        .chain(&st)
        .zip([0.3139, 0.4424, 0.0, 0.5576, 0.4424, 0.2437])
    {
        assert!((x - r).abs() < 1e-4, "{x} vs {r}");
    }
}

/// N = 2^13 (8192 rows, 40 960 evaluations), seed 1, 1000 bootstrap replicates: every index
/// within its 95 % interval of the closed form and within 0.02 of it.
#[test]
fn ishigami_sobol_indices_match_their_closed_forms() {
    let settings = Settings {
        samples: 1 << 13,
        seed: 1,
        bootstrap: 1000,
        ..Default::default()
    };
    let a = analyse(3, &settings, |u| Ok(ishigami(u)), "test", false).unwrap();
    let so = a.sobol.as_ref().unwrap();
    assert_eq!(a.evaluations, (1 << 13) * 5);
    assert_eq!(a.failed_evaluations, 0);
    assert_eq!(so.rows_used, 1 << 13);
    let (s1, st) = closed_forms();
    for i in 0..3 {
        eprintln!(
            "x{}: S1 {:.4} [{:.4}, {:.4}] (exact {:.4}); ST {:.4} [{:.4}, {:.4}] (exact {:.4})",
            i + 1,
            so.s1[i],
            so.s1_ci[i][0],
            so.s1_ci[i][1],
            s1[i],
            so.st[i],
            so.st_ci[i][0],
            so.st_ci[i][1],
            st[i]
        );
        for (est, ci, exact, what) in [
            (so.s1[i], so.s1_ci[i], s1[i], "S1"),
            (so.st[i], so.st_ci[i], st[i], "ST"),
        ] {
            assert!(
                ci[0] <= est && est <= ci[1],
                "{what}{i}: {est} outside {ci:?}"
            );
            assert!(
                ci[0] <= exact && exact <= ci[1],
                "{what}{}: exact {exact} outside the interval {ci:?} (estimate {est})",
                i + 1
            );
            assert!(
                (est - exact).abs() < 0.02,
                "{what}{}: {est} vs {exact}",
                i + 1
            );
            // An interval of a few hundredths at this N, not a vacuous one.
            assert!(ci[1] - ci[0] < 0.1, "{what}{}: {ci:?}", i + 1);
        }
    }
    // The mean and variance of the sample: 3.5 and V = 13.84.
    assert!((a.mean - 3.5).abs() < 0.05, "{}", a.mean);
}

/// The intervals mean what they say: over 20 seeds at N = 2^10, the 95 % intervals of the six
/// indices cover the closed forms at least 90 % of the time (QMC errors are smaller than the
/// bootstrap's i.i.d. assumption supposes, so the intervals are, if anything, conservative).
#[test]
fn ishigami_intervals_cover_the_closed_forms_over_seeds() {
    let (s1, st) = closed_forms();
    let (mut covered, mut total) = (0, 0);
    let mut worst: f64 = 0.0;
    for seed in 1..=20 {
        let settings = Settings {
            samples: 1 << 10,
            seed,
            bootstrap: 500,
            ..Default::default()
        };
        let so = analyse(3, &settings, |u| Ok(ishigami(u)), "test", false)
            .unwrap()
            .sobol
            .unwrap();
        for i in 0..3 {
            for (ci, est, exact) in [
                (so.s1_ci[i], so.s1[i], s1[i]),
                (so.st_ci[i], so.st[i], st[i]),
            ] {
                total += 1;
                covered += usize::from(ci[0] <= exact && exact <= ci[1]);
                worst = worst.max((est - exact).abs());
            }
        }
    }
    eprintln!("coverage {covered}/{total}, largest error {worst:.4}");
    assert!(
        covered as f64 >= 0.9 * total as f64,
        "coverage {covered}/{total}"
    );
    assert!(worst < 0.08, "largest error {worst}");
}

/// Failed evaluations are left out row-wise and counted, never NaN; too many is an error that
/// names the point.
#[test]
fn failed_evaluations_are_counted_and_left_out() {
    let settings = Settings {
        samples: 1 << 10,
        ..Default::default()
    };
    // Fail on a small corner: x1 > 0.95 and x2 > 0.95.
    let f = |u: &[f64]| {
        if u[0] > 0.95 && u[1] > 0.95 {
            Err(format!("corner at {u:?}"))
        } else {
            Ok(ishigami(u))
        }
    };
    let a = analyse(3, &settings, f, "test", false).unwrap();
    let so = a.sobol.unwrap();
    assert!(a.failed_evaluations > 0 && a.excluded > 0);
    assert_eq!(so.rows_used + a.excluded, 1 << 10);
    assert!(!a.failures.is_empty() && a.failures[0].reason.starts_with("corner"));
    assert!(so.s1.iter().chain(&so.st).all(|v| v.is_finite()));
    // Everything fails on half the cube: an error, naming the first failed point.
    let e = analyse(
        3,
        &settings,
        |u| {
            if u[0] > 0.2 {
                Err("no".into())
            } else {
                Ok(u[0])
            }
        },
        "test",
        false,
    )
    .unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("evaluations failed") && msg.contains("u = ["),
        "{msg}"
    );
    assert_eq!(e.exit_code(), 1);
    // A constant objective has no index.
    let e = analyse(3, &settings, |_| Ok(2.0), "test", false).unwrap_err();
    assert!(e.to_string().contains("does not vary"), "{e}");
}

/// Morris on f = Σ c_i u_i: every elementary effect is c_i exactly, so μ = c_i, μ* = |c_i|
/// (per range width), σ = 0; the ranking follows |c_i|.
#[test]
fn morris_on_a_linear_function_gives_its_coefficients() {
    let c = [3.0, -1.5, 0.25, 0.0, 7.0];
    let settings = Settings {
        method: Method::Morris,
        trajectories: 20,
        levels: 4,
        seed: 5,
        ..Default::default()
    };
    let a = analyse(
        5,
        &settings,
        |u| Ok(u.iter().zip(c).map(|(u, c)| u * c).sum()),
        "test",
        false,
    )
    .unwrap();
    let m = a.morris.unwrap();
    assert_eq!(a.evaluations, 20 * 6);
    for (i, c) in c.iter().enumerate() {
        assert!((m.mu[i] - c).abs() < 1e-9, "{i}: {}", m.mu[i]);
        assert!(
            (m.mu_star[i] - c.abs()).abs() < 1e-9,
            "{i}: {}",
            m.mu_star[i]
        );
        assert!(m.sigma[i] < 1e-9, "{i}: {}", m.sigma[i]);
        assert_eq!(m.effects[i], 20);
    }
    let mut rank: Vec<usize> = (0..5).collect();
    rank.sort_by(|&i, &j| m.mu_star[j].total_cmp(&m.mu_star[i]));
    assert_eq!(rank, vec![4, 0, 1, 2, 3]);
    // On Ishigami, σ sees x1's interaction with x3 and x2's non-linearity; x3 alone has μ ≈ 0
    // (its effect changes sign with sin x1) but a large μ* and σ.
    let a = analyse(
        3,
        &Settings {
            trajectories: 200,
            ..settings
        },
        |u| Ok(ishigami(u)),
        "test",
        false,
    )
    .unwrap();
    let m = a.morris.unwrap();
    assert!(m.sigma.iter().all(|s| *s > 1.0), "{:?}", m.sigma);
    assert!(
        m.mu[2].abs() < 0.3 * m.mu_star[2],
        "{:?} {:?}",
        m.mu,
        m.mu_star
    );
}

fn tirelab(dir: &Path, args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = common::bin();
    c.args(args).current_dir(dir);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().unwrap()
}

fn study_path() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("studies/optimise-cubic-split.toml")
        .display()
        .to_string()
}

/// A small Sobol run of the 8-variable study via the CLI: finite indices in [−0.1, 1.1], the
/// total indices at least the first-order ones within their noise, Σ S1 ≤ 1.1; the files and
/// the table are there.
#[test]
fn a_real_study_runs_through_the_cli() {
    let dir = tempfile::tempdir().unwrap();
    let study = study_path();
    let o = tirelab(
        dir.path(),
        &[
            "sensitivity",
            &study,
            "--samples",
            "64",
            "--out",
            "s",
            "--quiet",
        ],
        &[],
    );
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        out.contains("sum of S1") && out.contains("front c1"),
        "{out}"
    );
    let j: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("s/sensitivity.json")).unwrap())
            .unwrap();
    assert_eq!(j["evaluations"], 64 * 10);
    assert_eq!(j["variable_names"].as_array().unwrap().len(), 8);
    let so = &j["analysis"]["sobol"];
    let vals = |k: &str| -> Vec<f64> {
        so[k]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect()
    };
    let (s1, st) = (vals("S1"), vals("ST"));
    eprintln!("S1 {s1:?}\nST {st:?}");
    for v in s1.iter().chain(&st) {
        assert!(v.is_finite() && (-0.1..=1.1).contains(v), "{v}");
    }
    assert!(s1.iter().sum::<f64>() <= 1.1, "{s1:?}");
    assert!(
        st.iter().sum::<f64>() >= 0.5,
        "the variance is explained: {st:?}"
    );
    let svg = std::fs::read_to_string(dir.path().join("s/sensitivity.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("front c1"));
}

/// Same seed, same bytes on one and two threads (Sobol and Morris, around the reference).
#[test]
fn the_same_seed_gives_the_same_bytes_on_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let study = study_path();
    for (method, extra) in [
        ("sobol", &["--samples", "16"][..]),
        (
            "morris",
            &[
                "--trajectories",
                "4",
                "--around",
                "reference",
                "--radius",
                "0.2",
            ][..],
        ),
    ] {
        let mut files = vec![];
        for threads in ["1", "2"] {
            let out = format!("{method}-{threads}");
            let mut args = vec![
                "sensitivity",
                &study,
                "--method",
                method,
                "--seed",
                "7",
                "--out",
                &out,
                "--quiet",
                "--format",
                "json",
            ];
            args.extend_from_slice(extra);
            let o = tirelab(dir.path(), &args, &[("RAYON_NUM_THREADS", threads)]);
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            let json = std::fs::read(dir.path().join(&out).join("sensitivity.json")).unwrap();
            assert_eq!(json, o.stdout, "--format json prints sensitivity.json");
            let j: serde_json::Value = serde_json::from_slice(&json).unwrap();
            if method == "morris" {
                // The neighbourhood of the reference (pneumatic: front c1 = 5788 N/cm in
                // [2000, 10000]) is ±20 % of each range around it, cut at the bounds.
                let v = &j["variables"][0];
                assert_eq!(v["name"], "front c1");
                assert!((v["centre"].as_f64().unwrap() - 5788.0).abs() < 1e-9, "{v}");
                assert!((v["lo"].as_f64().unwrap() - 4188.0).abs() < 1e-9, "{v}");
                assert!((v["hi"].as_f64().unwrap() - 7388.0).abs() < 1e-9, "{v}");
                let d = &j["variables"][3];
                assert_eq!(d["name"], "front damping");
                assert!((d["lo"].as_f64().unwrap() - 1400.0).abs() < 1e-9, "{d}");
                assert_eq!(j["analysis"]["morris"]["effects"][0], 4);
            } else {
                assert_eq!(j["settings"]["seed"], 7);
                assert_eq!(j["evaluations"], 16 * 10);
            }
            let svg = std::fs::read(dir.path().join(&out).join("sensitivity.svg")).unwrap();
            files.push((json, svg));
        }
        assert!(
            files[0].0 == files[1].0,
            "{method}: sensitivity.json differs between 1 and 2 threads"
        );
        assert!(
            files[0].1 == files[1].1,
            "{method}: sensitivity.svg differs between 1 and 2 threads"
        );
    }
}

/// Every bad flag value: exit 2, one line naming the flag, the value and what was expected,
/// and nothing written.
#[test]
fn bad_flags_are_one_line_errors_naming_the_flag() {
    let study = study_path();
    let cases: &[(&[&str], &[&str])] = &[
        (
            &["--method", "sobel"],
            &["--method", "sobel", "sobol or morris"],
        ),
        (
            &["--samples", "100"],
            &["--samples", "100", "power of two", "64 or 128"],
        ),
        (&["--samples", "2"], &["--samples", "2", "[4, 65536]"]),
        (
            &["--samples", "131072"],
            &["--samples", "131072", "[4, 65536]"],
        ),
        (&["--samples", "-8"], &["--samples", "-8", "[4, 65536]"]),
        (
            &["--samples", "abc"],
            &["--samples", "abc", "not a whole number"],
        ),
        (
            &["--samples", "16.5"],
            &["--samples", "16.5", "not a whole number"],
        ),
        (
            &["--seed", "4294967296"],
            &["--seed", "4294967296", "32-bit"],
        ),
        (&["--seed", "-1"], &["--seed", "-1", "32-bit"]),
        (
            &["--bootstrap", "10"],
            &["--bootstrap", "10", "[100, 10000]"],
        ),
        (&["--bootstrap", "nan"], &["--bootstrap", "nan"]),
        (
            &["--method", "morris", "--trajectories", "1"],
            &["--trajectories", "1", "[2, 10000]"],
        ),
        (
            &["--method", "morris", "--levels", "5"],
            &["--levels", "5", "even"],
        ),
        (
            &["--method", "morris", "--levels", "100"],
            &["--levels", "100", "[2, 64]"],
        ),
        (
            &["--around", "reference", "--radius", "0.9"],
            &["--radius", "0.9", "[0.001, 0.5]"],
        ),
        (
            &["--around", "reference", "--radius", "0"],
            &["--radius", "0", "[0.001, 0.5]"],
        ),
        (
            &["--around", "reference", "--radius", "x"],
            &["--radius", "x", "not a number"],
        ),
        (
            &["--radius", "0.1"],
            &["--radius", "0.1", "only with --around"],
        ),
        (&["--around", "nothing.toml"], &["--around", "nothing.toml"]),
        (
            &["--around", "solid"],
            &["--around", "outside the study's bounds"],
        ),
        (&["--run", "nope"], &["--run", "nope", "surrogate"]),
        (&["--format", "csv"], &["--format", "csv", "text or json"]),
        (&["--threads", "0"], &["--threads", "0"]),
        (
            &["--shard", "3/3"],
            &["--shard", "3/3", "I = 3 is not below N = 3"],
        ),
        (
            &["--shard", "0/0"],
            &["--shard", "0/0", "[1, 10000] shards"],
        ),
        (
            &["--shard-count", "3"],
            &["--shard-count", "3", "needs JOB_COMPLETION_INDEX"],
        ),
        (
            &["--shard", "0/2", "--format", "json"],
            &["--format", "json", "merge the shards"],
        ),
    ];
    let mut failures = vec![];
    for (args, needles) in cases {
        let dir = tempfile::tempdir().unwrap();
        let mut a = vec!["sensitivity", study.as_str(), "--quiet", "--out", "o"];
        a.extend_from_slice(args);
        let o = tirelab(dir.path(), &a, &[]);
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        let mut why = vec![];
        if o.status.code() != Some(2) {
            why.push(format!("exit {:?}", o.status.code()));
        }
        if err.lines().count() != 1 || !err.starts_with("error:") {
            why.push("not one error line".to_string());
        }
        for n in *needles {
            if !err.contains(n) {
                why.push(format!("no {n:?}"));
            }
        }
        if std::fs::read_dir(dir.path()).unwrap().next().is_some() {
            why.push("wrote something".into());
        }
        if !why.is_empty() {
            failures.push(format!("{args:?}: {}: {err}", why.join(", ")));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // A parametric study has no design variables.
    let dir = tempfile::tempdir().unwrap();
    let chapter5 = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/chapter5.toml");
    let o = tirelab(
        dir.path(),
        &["sensitivity", chapter5.to_str().unwrap()],
        &[],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("kind") && err.contains("optimisation study"),
        "{err}"
    );
}

/// Ctrl-C stops the evaluations at the next point: one line, exit 130, nothing written (the
/// output folder the lock created is removed again).
///
/// Synchronised on what the run does, not on time: the signal goes once the lock file exists
/// (the Ctrl-C handler is installed before the command starts, the lock taken before the first
/// evaluation). On one thread the 4096 samples are ~41000 evaluations of ~6 ms each (minutes of
/// work), so the run is certainly still evaluating when the signal lands.
#[test]
fn ctrl_c_stops_with_nothing_written() {
    let dir = tempfile::tempdir().unwrap();
    let study = study_path();
    let mut child = common::bin()
        .args([
            "sensitivity",
            &study,
            "--samples",
            "4096",
            "--threads",
            "1",
            "--out",
            "o",
            "--quiet",
        ])
        .current_dir(dir.path())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    common::wait_for_file(&mut child, &dir.path().join("o/.tirelab.lock"));
    common::sigint(child.id());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains(
            "interrupted: sensitivity optimise-cubic-split/surrogate stopped (nothing was written)"
        ),
        "{err}"
    );
    assert!(!dir.path().join("o").exists(), "nothing written");
}

/// A linear design problem on the pneumatic truck whose stiffness floor (8000 N/cm) is the top
/// of the c1 bound: every sample projects onto c1 = 8000, with `damping` its other variable (or
/// none, fixed at 1600 N s/m).
fn pinned_study(damping: &str) -> String {
    format!(
        "schema_version = 1\nname = \"pinned\"\nkind = \"optimise\"\n\n[problem]\ntire = \"pneumatic\"\n\
         speeds_kmh = [5, 10]\n\n[problem.design]\nfamily = \"linear\"\nc1_n_per_cm = [4000, 8000]\n\
         damping_n_s_per_m = {damping}\n\n[problem.constraints]\nmin_stiffness_n_per_cm = 8000\n\n\
         [[runs]]\nname = \"r\"\noptimiser = \"random\"\nseed = 1\nbudget = 4\n"
    )
}

/// Where every sample projects onto one design, the objective varies by integration noise only:
/// the analysis is refused (exit 2, nothing written). Where the constraints pin one variable
/// and leave the other free, the run succeeds with a warning, the pinned variable's indices are
/// `null` (not noise) and the free one's are defined.
#[test]
fn a_pinned_design_is_refused_and_a_pinned_variable_has_undefined_indices() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("one.toml"), pinned_study("1600")).unwrap();
    let o = tirelab(
        d.path(),
        &[
            "sensitivity",
            "one.toml",
            "--samples",
            "8",
            "--quiet",
            "--out",
            "o1",
        ],
        &[],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("error: one.toml: runs[0] = r: every one of the")
            && err.contains("projects onto the same design")
            && err.contains("no sensitivity index is defined"),
        "{err}"
    );
    assert!(!d.path().join("o1").exists());

    std::fs::write(d.path().join("half.toml"), pinned_study("[1000, 2000]")).unwrap();
    for method in ["sobol", "morris"] {
        let out = format!("o-{method}");
        let o = tirelab(
            d.path(),
            &[
                "sensitivity",
                "half.toml",
                "--samples",
                "8",
                "--method",
                method,
                "--quiet",
                "--out",
                &out,
                "--format",
                "json",
            ],
            &[],
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{err}");
        let warnings: Vec<&str> = err.lines().collect();
        assert_eq!(
            warnings,
            [
                "warning: every projected design has the same c1 (the constraints pin it): its \
              indices are undefined (null), not integration noise"
            ],
            "{err}"
        );
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["variable_names"], serde_json::json!(["c1", "damping"]));
        assert_eq!(v["pinned_variables"], serde_json::json!(["c1"]));
        let a = &v["analysis"];
        let keys: &[&str] = if method == "sobol" {
            &["S1", "ST", "S1_ci", "ST_ci"]
        } else {
            &["mu", "mu_star", "mu_star_ci", "sigma"]
        };
        let table = &a[method];
        for k in keys {
            let c1 = &table[k][0];
            assert!(
                c1.is_null() || c1.as_array().is_some_and(|p| p.iter().all(|x| x.is_null())),
                "{k}: {c1}"
            );
            let damping = &table[k][1];
            assert!(
                damping.is_number() || damping.as_array().is_some_and(|p| p[0].is_number()),
                "{k}: {damping}"
            );
        }
    }
}
