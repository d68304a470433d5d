//! The bad-input corpus (three classes: unbounded numbers, silent acceptance, messages):
//! one table row per case (arguments, environment, files → expected exit code and needles).
//! Every case must end with exit 2, no panic, exactly one stderr line starting with "error:"
//! (warnings about unusual values may precede it), every needle in that line, and no new file
//! in the working folder (nothing written, no partial output).

use std::collections::BTreeSet;
use std::path::Path;

mod common;

/// Fixture files a case may write into its (fresh) working folder before running.
#[derive(Clone, Copy)]
enum Fixture {
    /// The built-in pneumatic set as TOML with `from` replaced by `to` (first match only when
    /// `first`).
    Tire(&'static str, &'static str, bool),
    /// The built-in FD20 as TOML with `from` replaced by `to`, or `to` appended when `from` is
    /// empty.
    Vehicle(&'static str, &'static str),
    /// A parametric study with one variant carrying `body` (TOML keys).
    Study(&'static str),
    /// An optimisation study: `problem` keys, `design` keys, `constraints` keys, `run` keys.
    Optimise(&'static str, &'static str, &'static str, &'static str),
    /// A file with this content.
    Text(&'static str),
}

struct Case {
    name: &'static str,
    args: &'static [&'static str],
    env: &'static [(&'static str, &'static str)],
    files: &'static [(&'static str, Fixture)],
    needles: &'static [&'static str],
}

const fn case(
    name: &'static str,
    args: &'static [&'static str],
    needles: &'static [&'static str],
) -> Case {
    Case {
        name,
        args,
        env: &[],
        files: &[],
        needles,
    }
}

const fn with_files(
    name: &'static str,
    files: &'static [(&'static str, Fixture)],
    args: &'static [&'static str],
    needles: &'static [&'static str],
) -> Case {
    Case {
        name,
        args,
        env: &[],
        files,
        needles,
    }
}

use Fixture::*;

const SOFT_FRONT: Fixture = Tire("c1_n_per_cm = 5788.0", "c1_n_per_cm = 150.0", true);
const LIGHT_STIFF: Fixture = Vehicle("mass_kg = 3420.0", "mass_kg = 500.0");

const CASES: &[Case] = &[
    // ---- unbounded numbers -------------------------------------------------------------------
    case(
        "speed too low",
        &["simulate", "--speed", "0.00001"],
        &["--speed", "1e-5", "[0.5, 30] km/h"],
    ),
    case(
        "speed too high",
        &["simulate", "--speed", "31"],
        &["--speed", "31", "km/h"],
    ),
    case(
        "speed nan",
        &["simulate", "--speed", "nan"],
        &["--speed", "finite"],
    ),
    case(
        "speed infinite",
        &["simulate", "--speed", "inf"],
        &["--speed", "finite"],
    ),
    case(
        "tiny speed step",
        &["sweep", "--speeds", "2:15:1e-9"],
        &["--speeds", "[1, 10000] speeds"],
    ),
    case(
        "speed range below the minimum",
        &["sweep", "--speeds", "0.001:2:0.5"],
        &["--speeds", "start", "0.5"],
    ),
    case(
        "threads huge",
        &["simulate", "--threads", "100000"],
        &["--threads", "100000", "[1, 256]"],
    ),
    case(
        "threads zero",
        &["sweep", "--threads", "0"],
        &["--threads", "0", "[1, 256]"],
    ),
    case(
        "rk4 step tiny",
        &["simulate", "--method", "rk4", "--step-ms", "1e-6"],
        &["--step-ms", "1e-6", "[0.01, 10] ms"],
    ),
    case(
        "rk4 step huge",
        &["sweep", "--method", "rk4", "--step-ms", "50"],
        &["--step-ms", "50", "[0.01, 10] ms"],
    ),
    case(
        "rk4 step nan",
        &["simulate", "--method", "rk4", "--step-ms", "nan"],
        &["--step-ms", "NaN", "[0.01, 10] ms"],
    ),
    case(
        "tolerance tiny",
        &["simulate", "--tolerance", "1e-14"],
        &["--tolerance", "1e-14", "[1e-10, 0.01]"],
    ),
    case(
        "tolerance huge",
        &["sweep", "--tolerance", "0.5"],
        &["--tolerance", "0.5"],
    ),
    with_files(
        "budget 2^63-1",
        &[(
            "o.toml",
            Optimise("", "", "", "budget = 9223372036854775807"),
        )],
        &["study", "--check", "o.toml"],
        &[
            "o.toml",
            "runs[0].budget",
            "9223372036854775807",
            "[1, 1e5] evaluations",
        ],
    ),
    with_files(
        "budget 1e11",
        &[("o.toml", Optimise("", "", "", "budget = 100000000000"))],
        &["study", "--check", "o.toml"],
        &["runs[0].budget", "100000000000"],
    ),
    with_files(
        "budget zero",
        &[("o.toml", Optimise("", "", "", "budget = 0"))],
        &["study", "o.toml", "--out", "out"],
        &["runs[0].budget", "= 0"],
    ),
    with_files(
        "robust objective without a robust table",
        &[(
            "o.toml",
            Optimise("", "", "", "budget = 10\nrobust_objective = true"),
        )],
        &["study", "--check", "o.toml"],
        &["runs[0].robust_objective", "no [problem.robust] table"],
    ),
    with_files(
        "batch huge",
        &[(
            "o.toml",
            Optimise("", "", "", "budget = 10\nbatch = 100000"),
        )],
        &["study", "--check", "o.toml"],
        &["runs[0].batch", "100000", "[1, 256]"],
    ),
    with_files(
        "study --check checks --threads",
        &[("s.toml", Study("damping_n_s_per_m = 1600"))],
        &["study", "--check", "s.toml", "--threads", "100000"],
        &["--threads", "100000"],
    ),
    with_files(
        "study --check checks --tolerance",
        &[("s.toml", Study("damping_n_s_per_m = 1600"))],
        &["study", "--check", "s.toml", "--tolerance", "1e-14"],
        &["--tolerance", "1e-14"],
    ),
    with_files(
        "rk4 step too long for a stiff in-range truck",
        &[
            (
                "rigid.toml",
                Tire("c1_n_per_cm = 5788.0", "c1_n_per_cm = 1e5", true),
            ),
            ("light.toml", LIGHT_STIFF),
        ],
        &[
            "sweep",
            "--tire",
            "rigid.toml",
            "--vehicle",
            "light.toml",
            "--damping",
            "1e5",
            "--method",
            "rk4",
            "--step-ms",
            "10",
            "--out",
            "o.csv",
        ],
        &["--step-ms", "too long for this truck", "dopri5"],
    ),
    // ---- no silent acceptance ------------------------------------------------------------------
    case(
        "damping 1e12",
        &["simulate", "--damping", "1e12"],
        &["--damping", "1e12", "[0, 1e5] N s/m"],
    ),
    case(
        "damping negative",
        &["sweep", "--damping-front", "-1"],
        &["--damping-front", "-1"],
    ),
    case(
        "damping nan",
        &["modes", "--damping-rear", "nan"],
        &["--damping-rear", "finite"],
    ),
    case(
        "speeds with nan stop",
        &["sweep", "--speeds", "2:nan:1"],
        &["--speeds", "2:nan:1", "finite"],
    ),
    case(
        "speeds with nan step",
        &["sweep", "--speeds", "2:15:nan"],
        &["--speeds", "finite"],
    ),
    case(
        "speeds duplicated",
        &["sweep", "--speeds", "5,5,5"],
        &["--speeds", "5", "duplicate speed"],
    ),
    case(
        "speeds duplicated as 5 and 5.0",
        &["sweep", "--speeds", "5,7,5.0", "--out", "o.csv"],
        &["--speeds", "duplicate speed"],
    ),
    Case {
        name: "RAYON_NUM_THREADS not a number",
        args: &["simulate"],
        env: &[("RAYON_NUM_THREADS", "abc")],
        files: &[],
        needles: &["RAYON_NUM_THREADS", "abc", "whole number"],
    },
    Case {
        name: "RAYON_NUM_THREADS huge",
        args: &["sweep", "--threads", "2"],
        env: &[("RAYON_NUM_THREADS", "100000")],
        files: &[],
        needles: &["RAYON_NUM_THREADS", "100000", "[1, 256]"],
    },
    with_files(
        "tire stiffness 1e12 N/cm",
        &[(
            "t.toml",
            Tire("c1_n_per_cm = 5788.0", "c1_n_per_cm = 1e12", true),
        )],
        &["simulate", "--tire", "t.toml"],
        &["t.toml", "front.law.c1_n_per_cm", "1e12", "N/cm"],
    ),
    with_files(
        "tire SI cubic 1e15",
        &[(
            "t.toml",
            Tire(
                "c1_n_per_cm = 5719.0\nc2_n_per_cm2 = 474.0\nc3_n_per_cm3 = 0.0",
                "c1_n_per_m = 571900.0\nc3_n_per_m3 = 1e15",
                false,
            ),
        )],
        &["simulate", "--tire", "t.toml"],
        &["t.toml", "rear.law.c3_n_per_m3", "1e15", "N/m³"],
    ),
    with_files(
        "tire radius 5 m",
        &[("t.toml", Tire("radius_m = 0.34", "radius_m = 5.0", true))],
        &["simulate", "--tire", "t.toml"],
        &["t.toml", "front.radius_m", "5", "[0.05, 1] m"],
    ),
    with_files(
        "tire shock advance 0.5 m",
        &[(
            "t.toml",
            Tire("shock_advance_m = 0.05", "shock_advance_m = 0.5", true),
        )],
        &["sweep", "--tire", "t.toml"],
        &["t.toml", "rear.shock_advance_m", "0.5"],
    ),
    with_files(
        "tire damping 1e12",
        &[(
            "t.toml",
            Tire(
                "damping_n_s_per_m = 1600.0",
                "damping_n_s_per_m = 1e12",
                true,
            ),
        )],
        &["modes", "--tire", "t.toml"],
        &["t.toml", "front.damping_n_s_per_m", "1e12"],
    ),
    with_files(
        "shape coefficient 1e300",
        &[("t.toml", Tire("10.159708", "1e300", true))],
        &["simulate", "--tire", "t.toml"],
        &["t.toml", "front.upper_shape[2]", "1e300", "±28.1"],
    ),
    with_files(
        "seat 1e6 m from the CoG",
        &[(
            "v.toml",
            Vehicle(
                "seat_forward_of_cog_m = -0.13",
                "seat_forward_of_cog_m = 1e6",
            ),
        )],
        &["simulate", "--vehicle", "v.toml"],
        &["v.toml", "seat_forward_of_cog_m", "1e6", "[-3, 3] m"],
    ),
    with_files(
        "vehicle mass 1e9",
        &[("v.toml", Vehicle("mass_kg = 3420.0", "mass_kg = 1e9"))],
        &["sweep", "--vehicle", "v.toml"],
        &["v.toml", "mass_kg", "1e9", "kg"],
    ),
    with_files(
        "gravity 98.1",
        &[(
            "v.toml",
            Vehicle("gravity_m_per_s2 = 9.81", "gravity_m_per_s2 = 98.1"),
        )],
        &["simulate", "--vehicle", "v.toml"],
        &["v.toml", "gravity_m_per_s2", "98.1"],
    ),
    with_files(
        "tiny roll inertia",
        &[(
            "v.toml",
            Vehicle("roll_inertia_kg_m2 = 1450.0", "roll_inertia_kg_m2 = 1.5"),
        )],
        &["simulate", "--vehicle", "v.toml"],
        &["v.toml", "roll_inertia_kg_m2", "1.5", "radius of gyration"],
    ),
    with_files(
        "wheelbase 1e6",
        &[(
            "v.toml",
            Vehicle("wheelbase_m = 1.675", "wheelbase_m = 1e6"),
        )],
        &["simulate", "--vehicle", "v.toml"],
        &["v.toml", "wheelbase_m", "1e6"],
    ),
    with_files(
        "cog height 50 m",
        &[(
            "v.toml",
            Vehicle("cog_height_m = 0.64", "cog_height_m = 50.0"),
        )],
        &["modes", "--vehicle", "v.toml"],
        &["v.toml", "cog_height_m", "50"],
    ),
    with_files(
        "payload mass 1e6 kg",
        &[("v.toml", Vehicle("", "\n[payload]\nmass_kg = 1e6\n"))],
        &["simulate", "--vehicle", "v.toml"],
        &["v.toml", "payload.mass_kg", "1e6"],
    ),
    with_files(
        "payload height 100 m",
        &[(
            "v.toml",
            Vehicle("", "\n[payload]\nmass_kg = 2000.0\nheight_m = 100.0\n"),
        )],
        &["simulate", "--vehicle", "v.toml"],
        &["v.toml", "payload.height_m", "100"],
    ),
    with_files(
        "payload 5 m to the side",
        &[(
            "v.toml",
            Vehicle(
                "",
                "\n[payload]\nmass_kg = 2000.0\nleft_of_centre_m = 5.0\n",
            ),
        )],
        &["simulate", "--vehicle", "v.toml"],
        &["v.toml", "payload.left_of_centre_m", "5"],
    ),
    with_files(
        "study variant damping 1e12",
        &[("s.toml", Study("damping_n_s_per_m = 1e12"))],
        &["study", "--check", "s.toml"],
        &["s.toml", "variants[0].damping_n_s_per_m", "1e12"],
    ),
    with_files(
        "study variant stiffness 1e12",
        &[("s.toml", Study("stiffness_n_per_cm = 1e12"))],
        &["study", "s.toml", "--out", "out"],
        &["s.toml", "variants[0].stiffness_n_per_cm", "1e12"],
    ),
    with_files(
        "study variant shock advance 2 m",
        &[("s.toml", Study("front_shock_advance_m = 2.0"))],
        &["study", "--check", "s.toml"],
        &["variants[0].front_shock_advance_m", "2"],
    ),
    with_files(
        "study variant shape coefficient 1e300",
        &[("s.toml", Study("front_upper_shape = [0.0, 1e300]"))],
        &["study", "--check", "s.toml"],
        &["variants[0].front_upper_shape[1]", "1e300"],
    ),
    with_files(
        "study duplicate speeds",
        &[("s.toml", Study("speeds_kmh = [5, 7, 5]"))],
        &["study", "--check", "s.toml"],
        &["variants[0].speeds_kmh[2]", "duplicate speed"],
    ),
    with_files(
        "study speeds with nan",
        &[("s.toml", Study("speeds_kmh = \"2:nan:1\""))],
        &["study", "--check", "s.toml"],
        &["variants[0].speeds_kmh", "finite"],
    ),
    with_files(
        "study speed too low",
        &[("s.toml", Study("speeds_kmh = [0.00001]"))],
        &["study", "--check", "s.toml"],
        &["variants[0].speeds_kmh[0]", "1e-5"],
    ),
    with_files(
        "design bound 1e12",
        &[(
            "o.toml",
            Optimise("", "c1_n_per_cm = [4000, 1e12]", "", "budget = 4"),
        )],
        &["study", "--check", "o.toml"],
        &["problem.design.c1_n_per_cm", "upper bound", "1e5"],
    ),
    with_files(
        "design damping bound negative",
        &[(
            "o.toml",
            Optimise(
                "",
                "c1_n_per_cm = [4000, 8000]\ndamping_n_s_per_m = [-5, 2000]",
                "",
                "budget = 4",
            ),
        )],
        &["study", "--check", "o.toml"],
        &["problem.design.damping_n_s_per_m", "lower bound"],
    ),
    with_files(
        "constraint deflection 1e6 cm",
        &[(
            "o.toml",
            Optimise("", "", "max_static_deflection_cm = 1e6", "budget = 4"),
        )],
        &["study", "--check", "o.toml"],
        &["problem.constraints.max_static_deflection_cm", "1e6", "cm"],
    ),
    with_files(
        "constraint stiffness floor nan",
        &[(
            "o.toml",
            Optimise("", "", "min_stiffness_n_per_cm = nan", "budget = 4"),
        )],
        &["study", "--check", "o.toml"],
        &["constraints.min_stiffness_n_per_cm", "finite"],
    ),
    with_files(
        "objective weight 1e300",
        &[(
            "o.toml",
            Optimise(
                "speeds_kmh = [5, 10]\nobjective = \"weighted\"\nweights = [1e300, 1.0]",
                "",
                "",
                "budget = 4",
            ),
        )],
        &["study", "--check", "o.toml"],
        &["problem.weights[0]", "1e300"],
    ),
    // A key written in a run is the run's; one written in [problem] is the problem's, though
    // the problem is merged into every run before it is checked.
    with_files(
        "design bound 1e12 in a run",
        &[(
            "o.toml",
            Optimise(
                "",
                "",
                "",
                "budget = 4\n[runs.design]\nc1_n_per_cm = [4000, 1e12]",
            ),
        )],
        &["study", "--check", "o.toml"],
        &["o.toml: runs[0].design.c1_n_per_cm", "upper bound"],
    ),
    with_files(
        "constraint deflection 1e6 cm in a run",
        &[(
            "o.toml",
            Optimise(
                "",
                "",
                "",
                "budget = 4\n[runs.constraints]\nmax_static_deflection_cm = 1e6",
            ),
        )],
        &["study", "--check", "o.toml"],
        &["o.toml: runs[0].constraints.max_static_deflection_cm", "1e6"],
    ),
    with_files(
        "unknown objective in [problem]",
        &[("o.toml", Optimise("objective = \"median\"", "", "", "budget = 4"))],
        &["study", "--check", "o.toml"],
        &["o.toml: problem.objective = median", "unknown objective"],
    ),
    with_files(
        "unknown objective in a run",
        &[("o.toml", Optimise("", "", "", "budget = 4\nobjective = \"median\""))],
        &["study", "--check", "o.toml"],
        &["o.toml: runs[0].objective = median", "unknown objective"],
    ),
    with_files(
        "the same objective twice",
        &[(
            "o.toml",
            Optimise(
                "[[problem.objectives]]\nname = \"comfort\"\nmeasure = \"mean_gamma_rms\"\n\
                 [[problem.objectives]]\nname = \"tip\"\nmeasure = \"lateral_tip_deg\"\n\
                 [[problem.objectives]]\nname = \"tip-again\"\nmeasure = \"lateral_tip_deg\"\nsense = \"min\"",
                "",
                "",
                "budget = 4",
            ),
        )],
        &["study", "--check", "o.toml"],
        &[
            "problem.objectives[2].measure = lateral_tip_deg",
            "repeats problem.objectives[1] (\"tip\")",
        ],
    ),
    with_files(
        "the same objective on two load cases of the same payload",
        &[(
            "o.toml",
            Optimise(
                "[[problem.load_cases]]\nname = \"empty\"\npayload_kg = 0\nweight = 1\n\
                 [[problem.load_cases]]\nname = \"bare\"\npayload_kg = 0\nweight = 1\n\
                 [[problem.objectives]]\nname = \"a\"\nmeasure = \"mean_gamma_rms\"\nload_case = \"empty\"\n\
                 [[problem.objectives]]\nname = \"b\"\nmeasure = \"mean_gamma_rms\"\nload_case = \"bare\"",
                "",
                "",
                "budget = 4",
            ),
        )],
        &["study", "--check", "o.toml"],
        &[
            "problem.objectives[1].measure = mean_gamma_rms",
            "repeats problem.objectives[0] (\"a\")",
            "empty and bare both carry 0 kg",
        ],
    ),
    // Every sample of a design the constraints pin (the stiffness floor at the top of the c1
    // bound) projects onto one design: indices of integration noise are refused.
    with_files(
        "sensitivity of a design the constraints pin",
        &[(
            "o.toml",
            Optimise(
                "speeds_kmh = [5, 10]",
                "",
                "min_stiffness_n_per_cm = 8000",
                "budget = 4",
            ),
        )],
        &[
            "sensitivity", "o.toml", "--samples", "4", "--quiet", "--out", "out",
        ],
        &["o.toml: runs[0] = r", "projects onto the same design"],
    ),
    // A lift height without a payload would change nothing: there is no raised case.
    case(
        "lift height without a payload",
        &["stability", "--lift-m", "2.5"],
        &[
            "command line: --lift-m = 2.5",
            "no payload to lift",
            "no --payload-kg and the vehicle has no [payload]",
        ],
    ),
    case(
        "lift height with a zero payload",
        &["stability", "--payload-kg", "0", "--lift-m", "2.5"],
        &["--lift-m = 2.5", "no payload to lift", "--payload-kg is 0"],
    ),
    // A model file replaces the tire set and the vehicle: given beside either, one is dropped.
    with_files(
        "model beside a tire set",
        &[("m.toml", Text("tire = \"pneumatic\"\n"))],
        &["simulate", "--model", "m.toml", "--tire", "solid"],
        &[
            "command line: --tire = solid",
            "--model m.toml replaces the tire set and the vehicle",
        ],
    ),
    with_files(
        "model beside the default tire set written out",
        &[("m.toml", Text("tire = \"pneumatic\"\n"))],
        &["stability", "--model", "m.toml", "--tire", "pneumatic"],
        &["--tire = pneumatic", "--model m.toml replaces"],
    ),
    with_files(
        "model beside a vehicle",
        &[("m.toml", Text("tire = \"pneumatic\"\n"))],
        &["modes", "--model", "m.toml", "--vehicle", "fd20"],
        &["--vehicle = fd20", "--model m.toml replaces"],
    ),
    with_files(
        "model beside a sweep's tire sets",
        &[("m.toml", Text("tire = \"pneumatic\"\n"))],
        &[
            "sweep", "--model", "m.toml", "--tire", "solid,mixed", "--out", "o.csv",
        ],
        &["--tire = solid,mixed", "--model m.toml replaces"],
    ),
    with_files(
        "model beside tire linearise's set",
        &[("m.toml", Text("tire = \"pneumatic\"\n"))],
        &["tire", "linearise", "solid", "--model", "m.toml"],
        &["tire linearise = solid", "--model m.toml replaces the tire set"],
    ),
    case(
        "damping beside an axle's damping",
        &["simulate", "--damping", "1500", "--damping-front", "1800"],
        &[
            "--damping-front = 1800",
            "--damping already sets all four tires",
        ],
    ),
    with_files(
        "optimise duplicate speeds",
        &[(
            "o.toml",
            Optimise("speeds_kmh = [5, 5]", "", "", "budget = 4"),
        )],
        &["study", "--check", "o.toml"],
        &["problem.speeds_kmh[1]", "duplicate speed"],
    ),
    // ---- messages that name the real problem ---------------------------------------------------
    // clap's usage errors, one line like the rest: the flag, the value and what it accepts.
    case(
        "enumerated flag, unknown value",
        &["discrepancy", "set", "--run-speeds", "fast"],
        &[
            "--run-speeds",
            "'fast'",
            "expected one of nominal, corrected, simulated",
        ],
    ),
    case(
        "output format, unknown value",
        &["sweep", "--format", "xml"],
        &["--format", "'xml'", "expected one of"],
    ),
    case(
        "unknown flag",
        &["sweep", "--speed", "3"],
        &["'--speed'", "did you mean"],
    ),
    case("unknown command", &["swep"], &["'swep'", "did you mean"]),
    case(
        "required flag missing",
        &["synth", "--form", "damping-table", "--out", "s"],
        &["required arguments were not provided", "--effect <EFFECT>"],
    ),
    case(
        "flag without its value",
        &["simulate", "--speed"],
        &["--speed", "value is required"],
    ),
    case(
        "missing tire file",
        &["simulate", "--tire", "missing.toml"],
        &["--tire", "missing.toml", "no such file"],
    ),
    case(
        "missing tire path without .toml",
        &["sweep", "--tire", "dir/tires"],
        &["--tire", "dir/tires", "no such file"],
    ),
    case(
        "unknown tire name",
        &["simulate", "--tire", "pnuematic"],
        &[
            "--tire",
            "pnuematic",
            "unknown tire set",
            "pneumatic, solid, mixed",
        ],
    ),
    case(
        "missing vehicle file",
        &["simulate", "--vehicle", "missing.toml"],
        &["--vehicle", "missing.toml", "no such file"],
    ),
    case(
        "unknown vehicle name",
        &["modes", "--vehicle", "fd30"],
        &["--vehicle", "fd30", "unknown vehicle", "fd20"],
    ),
    with_files(
        "tire path under a file",
        &[("f.toml", Text("not a folder"))],
        &["simulate", "--tire", "f.toml/t.toml"],
        &["--tire", "f.toml/t.toml", "not a directory"],
    ),
    with_files(
        "tire argument is a folder",
        &[("d/x", Text(""))],
        &["simulate", "--tire", "d"],
        &["--tire", "d", "is a folder"],
    ),
    with_files(
        "no static equilibrium names the tire file and the law",
        &[("soft.toml", SOFT_FRONT)],
        &["simulate", "--tire", "soft.toml"],
        &["--tire soft.toml", "front.law", "no static equilibrium"],
    ),
    with_files(
        "no static equilibrium in a sweep writes nothing",
        &[("soft.toml", SOFT_FRONT)],
        &["sweep", "--tire", "pneumatic,soft.toml", "--out", "o.csv"],
        &["--tire soft.toml", "front.law", "no static equilibrium"],
    ),
    with_files(
        "no static equilibrium in a study names the variant and the law",
        &[
            ("soft.toml", SOFT_FRONT),
            ("s.toml", Study("tire = \"soft.toml\"")),
        ],
        &["study", "--check", "s.toml"],
        &[
            "s.toml",
            "variants[0].front.law",
            "no static equilibrium",
            "soft.toml",
        ],
    ),
    // A tire set that cannot hold a stability case: the set, the case, its load and what the
    // laws carry.
    with_files(
        "stability on a tire set that cannot carry the laden truck",
        &[(
            "weak.toml",
            Tire(
                "c2_n_per_cm2 = 1024.0\nc3_n_per_cm3 = -86.0",
                "c2_n_per_cm2 = 0.0\nc3_n_per_cm3 = -100.0",
                true,
            ),
        )],
        &["stability", "--tire", "weak.toml", "--payload-kg", "2000"],
        &[
            "command line: --tire = weak.toml",
            "laden-travel case (payload 2000 kg in travel, weight 53170 N)",
            "front tire carries at most 16874 N (at 4.4 cm)",
            "its wheels need about",
        ],
    ),
    with_files(
        "stability on a tire set on which the unladen truck tips",
        &[("soft.toml", SOFT_FRONT)],
        &["stability", "--tire", "soft.toml"],
        &[
            "--tire = soft.toml",
            "unladen case (no payload, weight 33550 N)",
            "the laws cover: front G1 carries at most",
        ],
    ),
    with_files(
        "study names a missing tire file",
        &[("s.toml", Study("tire = \"missing.toml\""))],
        &["study", "--check", "s.toml"],
        &["s.toml", "variants[0].tire", "missing.toml", "no such file"],
    ),
    with_files(
        "study names a missing vehicle file",
        &[("s.toml", Study("vehicle = \"missing.toml\""))],
        &["study", "--check", "s.toml"],
        &[
            "s.toml",
            "variants[0].vehicle",
            "missing.toml",
            "no such file",
        ],
    ),
    with_files(
        "optimise study names a missing tire file",
        &[(
            "o.toml",
            Optimise("tire = \"missing.toml\"", "", "", "budget = 4"),
        )],
        &["study", "--check", "o.toml"],
        &["o.toml", "problem.tire", "missing.toml", "no such file"],
    ),
];

fn tirelab(dir: &Path, args: &[&str], env: &[(&str, &str)]) -> std::process::Output {
    let mut c = common::bin();
    c.args(args).current_dir(dir);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("runs")
}

fn replaced(text: &str, from: &str, to: &str, first: bool) -> String {
    assert!(text.contains(from), "fixture: {from:?} not in the template");
    if first {
        text.replacen(from, to, 1)
    } else {
        text.replace(from, to)
    }
}

fn fixture(f: Fixture, tire: &str, vehicle: &str) -> String {
    match f {
        Tire(from, to, first) => replaced(tire, from, to, first),
        Vehicle("", to) => format!("{vehicle}{to}"),
        Vehicle(from, to) => replaced(vehicle, from, to, true),
        Study(body) => format!(
            "schema_version = 1\nname = \"bad\"\nkind = \"parametric\"\n\n[[variants]]\nname = \"v\"\n{body}\n"
        ),
        Optimise(problem, design, constraints, run) => format!(
            "schema_version = 1\nname = \"bad\"\nkind = \"optimise\"\n\n[problem]\n{problem}\n\n\
             [problem.design]\nfamily = \"linear\"\n{}\n\n[problem.constraints]\n{}\n\n\
             [[runs]]\nname = \"r\"\noptimiser = \"random\"\nseed = 1\n{run}\n",
            if design.is_empty() { "c1_n_per_cm = [4000, 8000]" } else { design },
            if constraints.contains("min_stiffness") {
                constraints.to_string()
            } else {
                format!("min_stiffness_n_per_cm = 1000\n{constraints}")
            },
        ),
        Text(t) => t.to_string(),
    }
}

fn listing(dir: &Path) -> BTreeSet<String> {
    fn walk(d: &Path, root: &Path, out: &mut BTreeSet<String>) {
        for e in std::fs::read_dir(d).unwrap().flatten() {
            let p = e.path();
            out.insert(p.strip_prefix(root).unwrap().display().to_string());
            if p.is_dir() {
                walk(&p, root, out);
            }
        }
    }
    let mut out = BTreeSet::new();
    walk(dir, dir, &mut out);
    out
}

#[test]
fn every_bad_input_is_a_one_line_error_with_exit_2() {
    let scratch = tempfile::tempdir().unwrap();
    let show = |a: &[&str]| {
        let o = tirelab(scratch.path(), a, &[]);
        assert!(o.status.success());
        String::from_utf8(o.stdout).unwrap()
    };
    let tire = show(&["tire", "show", "pneumatic"]);
    let vehicle = show(&["vehicle", "show"]);
    let mut failures = vec![];
    for c in CASES {
        let dir = tempfile::tempdir().unwrap();
        for (name, f) in c.files {
            let p = dir.path().join(name);
            std::fs::create_dir_all(p.parent().unwrap()).unwrap();
            std::fs::write(&p, fixture(*f, &tire, &vehicle)).unwrap();
        }
        let before = listing(dir.path());
        let o = tirelab(dir.path(), c.args, c.env);
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        let errors: Vec<&str> = err.lines().filter(|l| l.starts_with("error:")).collect();
        let others: Vec<&str> = err
            .lines()
            .filter(|l| !l.starts_with("error:") && !l.starts_with("warning:"))
            .collect();
        let mut why = vec![];
        if o.status.code() != Some(2) {
            why.push(format!("exit {:?}", o.status.code()));
        }
        if err.contains("panicked") {
            why.push("panic".into());
        }
        if errors.len() != 1 || !others.is_empty() {
            why.push(format!(
                "{} error lines, {} other lines",
                errors.len(),
                others.len()
            ));
        }
        for n in c.needles {
            if !errors.iter().any(|l| l.contains(n)) {
                why.push(format!("missing {n:?}"));
            }
        }
        let after = listing(dir.path());
        if after != before {
            why.push(format!(
                "left files behind: {:?}",
                after.difference(&before).collect::<Vec<_>>()
            ));
        }
        if !why.is_empty() {
            failures.push(format!(
                "{}: {} — stderr: {}",
                c.name,
                why.join(", "),
                err.trim_end()
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        CASES.len(),
        failures.join("\n")
    );
}

/// A 300-character file name is reported as what it is (the OS reason), not as an unknown set.
#[test]
fn a_300_character_path_says_file_name_too_long() {
    let dir = tempfile::tempdir().unwrap();
    let long = format!("{}.toml", "a".repeat(300));
    for flag in ["--tire", "--vehicle"] {
        let o = tirelab(dir.path(), &["simulate", flag, &long], &[]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.starts_with("error:"), "{err}");
        assert!(
            err.contains(flag) && err.contains("file name too long"),
            "{err}"
        );
    }
}

/// In-range but unusual values are accepted with one warning line each on stderr (once, even
/// when the value is validated several times), and the run succeeds.
#[test]
fn unusual_values_warn_once_and_run() {
    let dir = tempfile::tempdir().unwrap();
    let o = tirelab(
        dir.path(),
        &[
            "sweep",
            "--tire",
            "pneumatic",
            "--damping",
            "50",
            "--speeds",
            "10",
            "--format",
            "csv",
        ],
        &[],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let warnings: Vec<&str> = err.lines().filter(|l| l.starts_with("warning:")).collect();
    assert_eq!(warnings.len(), 1, "{err}");
    assert!(warnings[0].contains("damping_n_s_per_m = 50"), "{err}");
    assert!(warnings[0].contains("usual range"), "{err}");
}

/// The corpus covers every class of bad input handled here; its size is reported.
#[test]
fn corpus_size() {
    assert!(CASES.len() >= 60, "{} cases", CASES.len());
}
