"""Python as a first-class front end: what the CLI accepts, refuses or computes, Python accepts,
refuses or computes the same way (both go through the application layer), and the argument
types a user reaches for work."""

import pickle
import shutil

import numpy as np
import pytest

import tirelab

from conftest import STUDIES, run_cli


def test_a_duplicate_speed_is_refused_as_on_the_command_line(cli):
    with pytest.raises(tirelab.InputError) as e:
        tirelab.Truck.builtin().sweep([5, 5, 6])
    assert "speeds[1] = 5: duplicate speed" in str(e.value)
    p = run_cli(cli, "sweep", "--speeds", "5,5,6", check=False)
    assert p.returncode == 2 and "duplicate speed" in p.stderr


@pytest.mark.parametrize(
    "speeds",
    [[4, 8], (4.0, 8.0), np.array([4, 8]), np.array([4, 8], dtype=np.float32)],
)
def test_speeds_of_any_real_type(speeds):
    s = tirelab.Truck.builtin().sweep(speeds)
    assert s["speeds_kmh"].tolist() == [4.0, 8.0]


def test_negative_counts_are_refused_with_the_range_not_an_overflow():
    with pytest.raises(tirelab.InputError, match=r"threads = -1: must be in \[1, 256\]"):
        tirelab.Truck.builtin().sweep("5,6", threads=-1)
    with pytest.raises(tirelab.InputError, match=r"shard = \(-1, 2\)"):
        tirelab.run_study(STUDIES / "chapter5.toml", shard=(-1, 2))
    with pytest.raises(tirelab.InputError, match="samples = -4"):
        tirelab.sensitivity(STUDIES / "optimise-cubic-split.toml", samples=-4)


def test_rayon_num_threads_is_checked_as_on_the_command_line(monkeypatch):
    monkeypatch.setenv("RAYON_NUM_THREADS", "lots")
    with pytest.raises(tirelab.InputError, match="environment: RAYON_NUM_THREADS"):
        tirelab.Truck.builtin().sweep("5,6")


def test_the_rk4_step_is_checked_against_the_trucks_fastest_mode():
    truck = tirelab.Truck.from_files(damping=1e5)
    with pytest.raises(tirelab.InputError, match="step_ms = 10: too long for this truck"):
        truck.simulate(5, method="rk4", step_ms=10)
    with pytest.raises(tirelab.InputError, match="step_ms = 10: too long for this truck"):
        truck.sweep("5,6", method="rk4", step_ms=10)


def test_messages_name_keyword_arguments_not_flags():
    with pytest.raises(tirelab.InputError) as e:
        tirelab.sensitivity(STUDIES / "optimise-cubic-split.toml", radius=0.2)
    assert "radius" in str(e.value) and "--" not in str(e.value).split(":")[0]


@pytest.mark.parametrize(
    "make",
    [
        lambda x: x.tolist(),
        lambda x: x.astype(np.float32),
        lambda x: (x > 0.5).astype(np.int64),
    ],
)
def test_evaluate_takes_lists_and_any_real_dtype(cubic_study, make):
    p = tirelab.Problem.from_study(cubic_study)
    x = np.full((2, p.dim), 0.4)
    r = p.evaluate(make(x))
    assert r["cost"].shape == (2,)
    assert p(make(x[0])) == r["cost"][0]


def test_project_false_scores_the_row_as_it_is(cubic_study):
    p = tirelab.Problem.from_study(cubic_study)
    r = p.evaluate(np.full((1, p.dim), 0.45))
    again = p.evaluate(r["projected"], project=False)
    assert again["projected"].tolist() == r["projected"].tolist()
    assert again["objective"][0] == r["objective"][0]


def test_an_unpickled_problem_whose_study_changed_is_refused(tmp_path):
    study = tmp_path / "envelope.toml"
    shutil.copy(STUDIES / "envelope.toml", study)
    p = tirelab.Problem.from_study(study)
    blob = pickle.dumps(p)
    assert pickle.loads(blob).dim == p.dim
    study.write_text(study.read_text().replace("budget = 200", "budget = 199", 1))
    with pytest.raises(tirelab.InputError, match="an input changed since the problem was pickled"):
        pickle.loads(blob)


def test_resume_on_a_parametric_study_warns(tmp_path):
    with pytest.warns(UserWarning, match="no journal"):
        tirelab.run_study(STUDIES / "tire-sets.toml", out=tmp_path / "o", resume=True)


def test_a_shard_with_resume_is_refused(tmp_path):
    with pytest.raises(tirelab.InputError, match="resume"):
        tirelab.run_study(STUDIES / "chapter5.toml", out=tmp_path / "o", shard=(0, 2), resume=True)
