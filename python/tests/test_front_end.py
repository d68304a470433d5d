"""Python as a first-class front end: what the CLI accepts, refuses or computes, Python accepts,
refuses or computes the same way (both go through the application layer), and the argument
types a user reaches for work."""

import pickle
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import tirelab

from conftest import SMALL_OPTIMISE, STUDIES, run_cli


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


CTRL_C_CHILD = """
import sys, time, tirelab
try:
    tirelab.run_study(sys.argv[1], out=sys.argv[2], threads=1)
except KeyboardInterrupt as e:
    print(f"stopped_at={time.time()!r}", "interrupted:", e, flush=True)
    # The stop request was cleared: the same process runs the next study to its end.
    tirelab.run_study(sys.argv[3], out=sys.argv[4], threads=1)
    print("then ran", sys.argv[3], flush=True)
    sys.exit(130)
print("finished", flush=True)
"""


def test_ctrl_c_stops_run_study(tmp_path):
    """Ctrl-C during ``run_study`` stops it within moments (not when the study ends), with
    the library's message naming how to resume, and the process can run studies again."""
    study = tmp_path / "long.toml"
    # Budgets far beyond what the test waits for: several minutes of work on one thread.
    study.write_text(
        SMALL_OPTIMISE.replace("budget = 12", "budget = 10000")
    )
    out = tmp_path / "out"
    small = tmp_path / "small.toml"
    small.write_text(SMALL_OPTIMISE)
    child = subprocess.Popen(
        [sys.executable, "-c", CTRL_C_CHILD, str(study), str(out), str(small), str(tmp_path / "o2")],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    journal = out / "journals" / "random.jsonl"
    deadline = time.monotonic() + 120
    while not (journal.exists() and journal.read_text().count("\n") >= 3):
        assert child.poll() is None, child.communicate()
        assert time.monotonic() < deadline, "the study never started journaling"
        time.sleep(0.05)
    sent = time.time()
    child.send_signal(signal.SIGINT)
    stdout, stderr = child.communicate(timeout=120)
    assert child.returncode == 130, (stdout, stderr)
    assert "interrupted" in stdout and "resume" in stdout, stdout
    assert "then ran" in stdout, (stdout, stderr)
    stopped_s = float(stdout.split("stopped_at=")[1].split()[0]) - sent
    # The run stops after the evaluation in progress: one evaluation of this problem is four
    # speeds on one thread, well under 10 s even on a loaded machine, against minutes for the
    # whole budget.
    assert 0 <= stopped_s < 10, stopped_s
    assert journal.read_text().count("\n") < 10000
