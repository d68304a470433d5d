"""Shared fixtures: the repository, the CLI binary the parity tests compare with, and small
study files written for the tests."""

import json
import os
import subprocess
from pathlib import Path

import pytest

PYTHON_DIR = Path(__file__).resolve().parents[1]
REPO = PYTHON_DIR.parent
STUDIES = REPO / "studies"


# The variables of a batch scheduler or a thread pool that change what a run does (the Rust tests'
# list, tests/common/mod.rs): inside a Slurm array task every study would run as a shard.
SCHEDULER_VARIABLES = (
    "SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_MIN", "SLURM_ARRAY_TASK_MAX",
    "SLURM_ARRAY_TASK_STEP", "SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_JOB_ID", "SLURM_JOB_ID",
    "JOB_COMPLETION_INDEX", "RAYON_NUM_THREADS",
)


@pytest.fixture(autouse=True)
def hermetic(monkeypatch):
    """Every test runs as outside a batch task: the library in this process and the CLI and
    Python children it starts see none of the scheduler's variables (a test that wants one sets
    it with monkeypatch after this)."""
    for k in list(os.environ):
        if k in SCHEDULER_VARIABLES or k.startswith("SLURM_"):
            monkeypatch.delenv(k)


@pytest.fixture(scope="session")
def cli() -> Path:
    """The `tirelab` binary built from this repository (TIRELAB_CLI overrides); built with
    `cargo build --release` when absent."""
    exe = Path(os.environ.get("TIRELAB_CLI", REPO / "target" / "release" / "tirelab"))
    if not exe.exists():
        subprocess.run(
            ["cargo", "build", "--release", "--bin", "tirelab"], cwd=REPO, check=True
        )
    assert exe.exists(), exe
    return exe


def run_cli(cli: Path, *args: str, check: bool = True) -> subprocess.CompletedProcess:
    """Run the CLI; with `check`, fail on a non-zero exit."""
    p = subprocess.run([str(cli), *args], capture_output=True, text=True, cwd=REPO)
    if check:
        assert p.returncode == 0, p.stderr
    return p


def cli_json(cli: Path, *args: str) -> dict:
    return json.loads(run_cli(cli, *args).stdout)


def cli_error(cli: Path, *args: str) -> str:
    """The one-line message the CLI prints for a failing command (without `error: `)."""
    p = run_cli(cli, *args, check=False)
    assert p.returncode == 2, (p.returncode, p.stderr)
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), p.stderr
    return lines[0][len("error: "):]


SMALL_OPTIMISE = """\
schema_version = 1
name = "py-small"
kind = "optimise"
description = "A small cubic design problem for the Python tests."

[problem]
tire = "pneumatic"
speeds_kmh = "4:13:3"

[problem.design]
family = "cubic"
split = "independent"
c1_n_per_cm = [2000, 10000]
c2_n_per_cm2 = [-2000, 2000]
c3_n_per_cm3 = [-400, 400]
damping_n_s_per_m = [1000, 2000]

[problem.constraints]
max_static_deflection_cm = 1.6
min_stiffness_n_per_cm = 1500
stiffness_range_cm = 4.0

[[runs]]
name = "random"
optimiser = "random"
seed = 3
budget = 12

[[runs]]
name = "cmaes"
optimiser = "cmaes"
seed = 1
budget = 10
"""


@pytest.fixture()
def small_study(tmp_path: Path) -> Path:
    p = tmp_path / "py-small.toml"
    p.write_text(SMALL_OPTIMISE)
    return p


@pytest.fixture(scope="session")
def cubic_study() -> Path:
    return STUDIES / "optimise-cubic-split.toml"
