"""Bad input raises the library's exception with the CLI's one-line message."""

import numpy as np
import pytest

import tirelab
from conftest import STUDIES, cli_error


def test_exception_hierarchy():
    assert issubclass(tirelab.InputError, ValueError)
    assert issubclass(tirelab.SimulationError, RuntimeError)


def test_unknown_tire_file_has_the_cli_message(cli):
    msg = cli_error(cli, "sweep", "--tire", "no-such-tire.toml")
    with pytest.raises(tirelab.InputError) as e:
        tirelab.Truck.from_files(tire="no-such-tire.toml")
    assert str(e.value) == msg
    assert "\n" not in msg and "no-such-tire.toml" in msg


def test_bad_vehicle_file_has_the_cli_message(cli, tmp_path):
    bad = tmp_path / "v.toml"
    text = tirelab.Truck.builtin().vehicle_toml().replace("mass_kg = 3420.0", "mass_kg = -1.0")
    bad.write_text(text)
    msg = cli_error(cli, "modes", "--vehicle", str(bad))
    with pytest.raises(tirelab.InputError) as e:
        tirelab.Truck.from_files(vehicle=str(bad))
    assert str(e.value) == msg
    assert "mass_kg = -1" in msg and str(bad) in msg


def test_bad_tire_law_has_the_cli_message(cli, tmp_path):
    bad = tmp_path / "t.toml"
    bad.write_text(tirelab.Truck.builtin().tire_toml().replace(
        "c1_n_per_m = 578800.0", "c1_n_per_m = -5.0"))
    msg = cli_error(cli, "sweep", "--tire", str(bad))
    with pytest.raises(tirelab.InputError) as e:
        tirelab.Truck.from_files(tire=str(bad))
    assert str(e.value) == msg and "c1_n_per_m" in msg


def test_bad_study_file_has_the_cli_message(cli, tmp_path, small_study):
    bad = tmp_path / "bad.toml"
    bad.write_text(small_study.read_text().replace("budget = 12", "budget = 0"))
    msg = cli_error(cli, "study", str(bad))
    for call in (lambda: tirelab.run_study(bad, out=tmp_path / "o"),
                 lambda: tirelab.Problem.from_study(bad)):
        with pytest.raises(tirelab.InputError) as e:
            call()
        assert str(e.value) == msg
    assert not (tmp_path / "o").exists()


def test_payload_out_of_range_has_the_cli_reason(cli):
    msg = cli_error(cli, "sweep", "--payload-kg", "20000")
    with pytest.raises(tirelab.InputError) as e:
        tirelab.Truck.builtin(payload_kg=20000.0)
    # The same check and reason; the CLI names its flag, Python its argument.
    assert msg.split(": ", 2)[2] == str(e.value).split(": ", 1)[1], (msg, str(e.value))


def test_missing_measurement_set_has_the_cli_message(cli, tmp_path):
    msg = cli_error(cli, "discrepancy", str(tmp_path / "nothing"))
    with pytest.raises(tirelab.InputError) as e:
        tirelab.discrepancy(tmp_path / "nothing", out=tmp_path / "o")
    assert str(e.value) == msg


@pytest.mark.parametrize(
    "call, words",
    [
        (lambda: tirelab.Truck.builtin("rubber"), "name = rubber: unknown tire set"),
        (lambda: tirelab.Truck.builtin(payload_kg=-5.0), "payload_kg = -5: payload must be in [0, 10000] kg"),
        (lambda: tirelab.Truck.builtin().sweep([5.0, 40.0]), "speeds[1] = 40: must be in [0.5, 30]"),
        (lambda: tirelab.Truck.builtin().sweep("9:3:1"), "speeds = 9:3:1: stop must be"),
        (lambda: tirelab.Truck.builtin().sweep([]), "speeds = []: no speeds"),
        (lambda: tirelab.Truck.builtin().simulate(float("nan")), "speed = NaN"),
        (lambda: tirelab.Truck.builtin().sweep(threads=0), "threads = 0: must be in [1, 256]"),
        (lambda: tirelab.Truck.builtin().sweep(method="euler"), "method = euler"),
        (lambda: tirelab.Truck.builtin().simulate(5, method="rk4", step_ms=0),
         "step_ms = 0: must be in [0.01, 10] ms"),
        (lambda: tirelab.Truck.from_files(damping=-1.0), "damping = -1: must be in [0, 1e5]"),
        (lambda: tirelab.Truck.from_files(damping=1500.0, damping_front=1800.0),
         "damping_front = 1800: damping already sets all four tires"),
        (lambda: tirelab.Truck.builtin().stability(lift_m=2.5),
         "lift_m = 2.5: there is no payload to lift (no payload_kg and the truck carries none)"),
        (lambda: tirelab.Truck.builtin().stability(0.0, 2.5),
         "lift_m = 2.5: there is no payload to lift (payload_kg is 0)"),
        (lambda: tirelab.Problem.from_study(STUDIES / "tire-sets.toml"),
         "not an optimisation study"),
        (lambda: tirelab.Problem.from_study(STUDIES / "optimise-cubic-split.toml", run="x"),
         "run = x: no run of this name: expected one of surrogate"),
        (lambda: tirelab.Problem.from_study(STUDIES / "optimise-cubic-split.toml",
                                            objective="median"),
         "objective = median: unknown objective"),
    ],
)
def test_bad_arguments_raise_one_line_input_errors(call, words):
    with pytest.raises(tirelab.InputError) as e:
        call()
    assert words in str(e.value)
    assert "\n" not in str(e.value)


def test_bad_design_batches_raise(cubic_study):
    p = tirelab.Problem.from_study(cubic_study)
    with pytest.raises(tirelab.InputError, match=r"X = 2 x 3: expected n x 8"):
        p.evaluate(np.zeros((2, 3)))
    x = np.full((3, 8), 0.5)
    x[2, 4] = np.inf
    with pytest.raises(tirelab.InputError, match=r"X\[2\] = .*must be finite"):
        p.evaluate(x)
    with pytest.raises(tirelab.InputError, match="expected 8 finite"):
        p(np.zeros(7))


def test_discrepancy_run_speeds_is_checked(tmp_path):
    with pytest.raises(tirelab.InputError) as e:
        tirelab.discrepancy(tmp_path / "nothing", out=tmp_path / "o", run_speeds="fast")
    assert "run_speeds = fast" in str(e.value) and "nominal, corrected, simulated" in str(e.value)


def test_a_model_file_beside_a_tire_or_a_vehicle_is_refused(cli, tmp_path):
    model = tmp_path / "m.toml"
    model.write_text('tire = "pneumatic"\n')
    for key, value in (("tire", "solid"), ("vehicle", "fd20")):
        msg = cli_error(cli, "modes", "--model", str(model), f"--{key}", value)
        with pytest.raises(tirelab.InputError) as e:
            tirelab.Truck.from_files(model=str(model), **{key: value})
        # The same rule and reason; the CLI names its flags, Python its arguments.
        assert f"{key} = {value}: model {model} replaces the tire set and the vehicle" in str(e.value)
        assert f"--{key} = {value}: --model {model} replaces" in msg
