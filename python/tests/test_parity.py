"""The binding returns what the CLI prints, bit for bit, on the same inputs."""

import json

import numpy as np
import pytest

import tirelab
from conftest import cli_json, run_cli

# Fields that describe the run rather than the model: timing, and the git revision (the CLI
# binary and the package may be built at different commits during development).
TIMING = ("wall_time_s", "threads", "git_revision")


def strip_timing(d):
    """A copy of a result without its timing fields (wall time, thread count), recursively."""
    if isinstance(d, dict):
        return {k: strip_timing(v) for k, v in d.items() if k not in TIMING}
    if isinstance(d, list):
        return [strip_timing(v) for v in d]
    if isinstance(d, np.ndarray):
        return d.tolist()
    return d


@pytest.mark.parametrize("tire", ["pneumatic", "solid", "mixed"])
def test_sweep_is_bit_identical_to_the_cli(cli, tire):
    ref = cli_json(cli, "sweep", "--tire", tire, "--format", "json")
    got = tirelab.Truck.builtin(tire).sweep("2:15:1")
    assert isinstance(got["gamma_rms_ms2"], np.ndarray)
    assert got["gamma_rms_ms2"].dtype == np.float64
    # Exact float equality, speed by speed.
    assert got["gamma_rms_ms2"].tolist() == ref["gamma_rms_ms2"]
    assert got["speeds_kmh"].tolist() == ref["speeds_kmh"]
    for k in ("mean_gamma_rms_ms2", "max_gamma_rms_ms2", "critical_speed_kmh", "rhs_evals"):
        assert got[k] == ref[k], k
    assert got["en13059"] == ref["en13059"]
    # Everything else too (equilibrium, per-speed runs, provenance), timing aside.
    assert strip_timing(got) == strip_timing(ref)


def test_sweep_speed_list_threads_and_method_match_the_cli(cli):
    ref = cli_json(
        cli, "sweep", "--tire", "mixed", "--speeds", "3,7.5,12", "--method", "rk4",
        "--step-ms", "2", "--threads", "1", "--format", "json",
    )
    got = tirelab.Truck.builtin("mixed").sweep(
        np.array([3.0, 7.5, 12.0]), method="rk4", step_ms=2.0, threads=1
    )
    assert got["gamma_rms_ms2"].tolist() == ref["gamma_rms_ms2"]
    assert got["provenance"]["threads"] == 1
    assert strip_timing(got) == strip_timing(ref)


def test_laden_truck_matches_the_cli_with_the_same_vehicle_file(cli, tmp_path):
    laden = tirelab.Truck.builtin("pneumatic", payload_kg=2000.0)
    assert laden.payload_kg == 2000.0
    vehicle = tmp_path / "fd20-laden.toml"
    vehicle.write_text(laden.vehicle_toml())
    ref = cli_json(
        cli, "sweep", "--tire", "pneumatic", "--vehicle", str(vehicle), "--format", "json"
    )
    got = laden.sweep()
    assert got["gamma_rms_ms2"].tolist() == ref["gamma_rms_ms2"]
    assert strip_timing(got) == strip_timing(ref)
    # The payload changes the answer (it is not silently dropped).
    unladen = tirelab.Truck.builtin("pneumatic").sweep()
    assert got["mean_gamma_rms_ms2"] != unladen["mean_gamma_rms_ms2"]
    assert laden.with_payload(None).sweep()["gamma_rms_ms2"].tolist() == (
        unladen["gamma_rms_ms2"].tolist()
    )


def test_from_files_and_damping_flags_match_the_cli(cli, tmp_path):
    tire = tmp_path / "solid.toml"
    tire.write_text(run_cli(cli, "tire", "show", "solid").stdout)
    ref = cli_json(
        cli, "sweep", "--tire", str(tire), "--damping-front", "1800", "--speeds", "5:11:2",
        "--format", "json",
    )
    t = tirelab.Truck.from_files(tire=str(tire), damping_front=1800.0)
    assert t.damping_n_s_per_m == (1800.0, 2500.0)
    got = t.sweep("5:11:2")
    assert strip_timing(got) == strip_timing(ref)


def test_simulate_gives_every_criterion_of_the_cli_and_the_time_history(cli, tmp_path):
    trace = tmp_path / "trace.csv"
    ref = cli_json(
        cli, "simulate", "--tire", "pneumatic", "--speed", "9", "--format", "json",
        "--out", str(trace),
    )
    got = tirelab.Truck.builtin("pneumatic").simulate(9.0)
    arrays = ("time_s", "seat_accel_ms2", "filtered_ms2", "weighted_ms2", "deflection_m",
              "force_n")
    for k in ref:
        if k != "provenance":
            assert got[k] == ref[k], k
    assert strip_timing(got["provenance"]) == strip_timing(ref["provenance"])
    n = len(got["seat_accel_ms2"])
    assert got["deflection_m"].shape == (n, 4) and got["force_n"].shape == (n, 4)
    assert got["time_s"][-1] == pytest.approx(ref["duration_s"])
    # The time history is the CLI's --out trace (printed with 6 decimals there).
    rows = np.loadtxt(trace, delimiter=",", skiprows=1)
    assert rows.shape[0] == n
    assert np.allclose(rows[:, 1], got["seat_accel_ms2"], atol=1e-5)
    assert np.allclose(rows[:, 2], got["filtered_ms2"], atol=1e-5)
    # The γRMS of the run is the max 1-s RMS of the filtered trace [R eq. 7]: the criterion and
    # the returned history belong together.
    f = got["filtered_ms2"]
    w = int(round(1.0 / (got["time_s"][1] - got["time_s"][0])))
    assert np.sqrt(np.convolve(f * f, np.ones(w) / w, "valid")).max() == pytest.approx(
        got["gamma_rms_ms2"], rel=2e-3
    )
    assert set(arrays) <= set(got)


def test_modes_match_the_cli(cli):
    ref = cli_json(cli, "modes", "--tire", "solid", "--format", "json")
    assert tirelab.Truck.builtin("solid").modes() == ref


def test_model_file_truck_matches_the_cli(cli, tmp_path):
    model = tmp_path / "model.toml"
    model.write_text(
        'tire = "pneumatic"\n\n[[effects]]\nname = "stiffness-error"\n'
        "front_factor = 1.1\nrear_factor = 0.95\n"
    )
    ref = cli_json(cli, "sweep", "--model", str(model), "--speeds", "6:12:3",
                   "--format", "json")
    t = tirelab.Truck.from_files(model=str(model))
    assert t.effects == ["stiffness-error:front_factor=1.1,rear_factor=0.95"]
    assert strip_timing(t.sweep("6:12:3")) == strip_timing(ref)


def test_run_study_writes_and_returns_what_the_cli_writes(cli, tmp_path, small_study):
    a, b = tmp_path / "cli", tmp_path / "py"
    run_cli(cli, "study", str(small_study), "--out", str(a), "--quiet")
    got = tirelab.run_study(small_study, out=b)
    ref = json.loads((a / "results.json").read_text())
    assert got == json.loads((b / "results.json").read_text())
    assert strip_timing(got) == strip_timing(ref)
    assert got["recommended"][0]["improvement"] == ref["recommended"][0]["improvement"]
    # The same files: tire sets, journals, report, plots.
    files = lambda d: sorted(p.relative_to(d).as_posix() for p in d.rglob("*") if p.is_file())
    assert files(a) == files(b)
    assert (a / "tires" / "cmaes.toml").read_text() == (b / "tires" / "cmaes.toml").read_text()


def test_parametric_study_matches_the_cli(cli, tmp_path):
    from conftest import STUDIES

    a, b = tmp_path / "cli", tmp_path / "py"
    run_cli(cli, "study", str(STUDIES / "tire-sets.toml"), "--out", str(a), "--quiet")
    got = tirelab.run_study(STUDIES / "tire-sets.toml", out=b, threads=1)
    ref = json.loads((a / "results.json").read_text())
    assert strip_timing(got) == strip_timing(ref)
    assert (a / "gamma_rms.csv").read_text() == (b / "gamma_rms.csv").read_text()


def test_discrepancy_matches_the_cli(cli, tmp_path):
    meas = tmp_path / "set"
    run_cli(
        cli, "synth", "--effect", "stiffness-error:front_factor=1.15,rear_factor=1.15",
        "--speeds", "3:14:1", "--runs", "1", "--no-traces", "--out", str(meas),
    )
    a, b = tmp_path / "cli", tmp_path / "py"
    run_cli(cli, "discrepancy", str(meas), "--out", str(a))
    got = tirelab.discrepancy(meas, out=b)
    ref = json.loads((a / "results.json").read_text())
    assert strip_timing(got) == strip_timing(ref)
    assert got["named_effect"] == ref["named_effect"]
    assert (a / "augmented-model.toml").read_text() == (b / "augmented-model.toml").read_text()


def test_payload_kg_matches_the_cli_flag(cli):
    ref = cli_json(cli, "sweep", "--tire", "solid", "--payload-kg", "1500", "--speeds", "4:14:5",
                   "--format", "json")
    got = tirelab.Truck.builtin("solid", payload_kg=1500.0).sweep("4:14:5")
    assert got["gamma_rms_ms2"].tolist() == ref["gamma_rms_ms2"]
    assert strip_timing(got) == strip_timing(ref)


# No lift height without a payload: there is no raised case (docs/model.md#stability).
@pytest.mark.parametrize("tire, kg, lift", [("pneumatic", "2000", "3.0"), ("mixed", "800", "1.5"),
                                            ("solid", "0", None)])
def test_stability_matches_the_cli(cli, tire, kg, lift):
    lift_flag = [] if lift is None else ["--lift-m", lift]
    ref = cli_json(cli, "stability", "--tire", tire, "--payload-kg", kg, *lift_flag,
                   "--format", "json")
    got = tirelab.Truck.builtin(tire).stability(float(kg), None if lift is None else float(lift))
    assert got == ref


def test_stability_is_the_librarys_table_with_the_conv_9_figures():
    # Checked against the reference figures of docs/model.md#stability too (pneumatic, rated load, 3.0 m lift; tolerance 0.05°
    # as tests/stability.rs).
    t = tirelab.Truck.builtin("pneumatic")
    s = t.stability(2000.0, 3.0)
    assert s["tire"] == "pneumatic"
    cases = {c["name"]: c for c in s["cases"]}
    assert list(cases) == ["unladen", "laden-travel", "laden-raised"]
    assert abs(cases["unladen"]["lateral_lift_deg"] - 31.28) <= 0.05
    assert abs(cases["laden-raised"]["lateral_lift_deg"] - 3.09) <= 0.05
    assert abs(cases["laden-raised"]["lateral_tip_deg"] - 12.19) <= 0.05
    assert abs(cases["laden-travel"]["forward_tip_deg"] - 16.59) <= 0.05
    assert abs(cases["laden-raised"]["forward_tip_deg"] - 5.53) <= 0.05
    assert "forward_tip_deg" not in cases["unladen"]
    # The truck's own payload is the default; unladen gives the unladen case only.
    assert tirelab.Truck.builtin("pneumatic", payload_kg=2000.0).stability() == s
    assert [c["name"] for c in t.stability()["cases"]] == ["unladen"]
    with pytest.raises(tirelab.InputError, match="lift_m = 12: lift height must be in"):
        t.stability(2000.0, 12.0)


def test_exposure_objectives_match_the_cli_shift_study(cli, tmp_path):
    """The shift objectives through the Python Problem (studies/shift-optimise.toml) give the
    day the CLI's shift study gives the same design's exact tire file, bit for bit."""
    from conftest import STUDIES

    p = tirelab.Problem.from_study(STUDIES / "shift-optimise.toml")
    assert p.objective == "a8_ms2"
    x = np.full(p.dim, 0.5)
    r = p.evaluate(x[None, :])
    assert r["objective"][0] == r["a8_ms2"][0]
    hours = p.with_objective("hours_to_action_h").evaluate(x[None, :])
    assert hours["objective"][0] == -hours["hours_to_action_h"][0]
    assert hours["hours_to_action_h"][0] == r["hours_to_action_h"][0]
    vdv = p.with_objective("vdv_day_ms175").evaluate(x[None, :])
    assert vdv["objective"][0] == r["vdv_day_ms175"][0]

    tire = tmp_path / "x.toml"
    tire.write_text(p.truck(r["projected"][0], project=False).tire_toml())
    text = (STUDIES / "shift.toml").read_text()
    head = text[: text.index("[[designs]]")]
    study = tmp_path / "shift.toml"
    study.write_text(head + f'[[designs]]\nname = "x"\ntire = "{tire}"\n')
    out = tmp_path / "out"
    run_cli(cli, "study", str(study), "--out", str(out), "--quiet")
    day = json.loads((out / "results.json").read_text())["shift"]["designs"][0]
    assert day["a8_ms2"] == r["a8_ms2"][0]
    assert day["vdv_day_ms175"] == r["vdv_day_ms175"][0]
    assert day["hours_to_action_h"] == r["hours_to_action_h"][0]
    assert day["hours_to_limit_h"] == r["hours_to_limit_h"][0]


def test_seat_variables_give_the_cli_shift_studys_day_on_the_exported_seat(cli, tmp_path):
    """A problem that tunes the seat with the tires (run ``tire-and-seat`` of
    studies/shift-optimise.toml): its design's tire file and seat file, written by the Python
    Problem, give the CLI's shift study the Python day bit for bit; the shift's own seat gives
    another day, so the seat variables act."""
    from conftest import STUDIES

    p = tirelab.Problem.from_study(STUDIES / "shift-optimise.toml", run="tire-and-seat")
    names = p.names
    assert names[-2:] == ["seat suspension stiffness", "seat suspension damping"]
    assert p.units[-2:] == ["N/m", "N s/m"]
    x = np.full(p.dim, 0.5)
    r = p.evaluate(x[None, :])
    projected = r["projected"][0]
    design = p.decode(projected)
    assert design["seat"]["suspension_stiffness_n_per_m"] == 4000 + projected[-2] * 16000
    tires_only = tirelab.Problem.from_study(STUDIES / "shift-optimise.toml")
    assert tires_only.seat_toml(np.full(tires_only.dim, 0.5)) is None

    tire = tmp_path / "x.toml"
    tire.write_text(p.truck(projected, project=False).tire_toml())
    seat = tmp_path / "seat.toml"
    seat.write_text(p.seat_toml(projected, project=False))
    text = (STUDIES / "shift.toml").read_text()
    head = text[: text.index("[[designs]]")]
    study = tmp_path / "shift.toml"
    study.write_text(
        head
        + f'[[designs]]\nname = "x"\ntire = "{tire}"\nseat = "{seat}"\n'
        + f'[[designs]]\nname = "x on the shift\'s seat"\ntire = "{tire}"\n'
    )
    out = tmp_path / "out"
    run_cli(cli, "study", str(study), "--out", str(out), "--quiet")
    own, base = json.loads((out / "results.json").read_text())["shift"]["designs"]
    assert own["a8_ms2"] == r["a8_ms2"][0]
    assert own["vdv_day_ms175"] == r["vdv_day_ms175"][0]
    assert abs(base["a8_ms2"] - own["a8_ms2"]) > 1e-3 * own["a8_ms2"]
