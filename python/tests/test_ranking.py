"""Python ranks designs exactly as the optimisers' driver does: designs a run of
studies/envelope.toml journaled, feasible and infeasible, scored again through ``Problem``,
give the journal's projection, objective and violation bit for bit, the driver's cost, and the
driver's feasibility."""

import json
import math

import numpy as np
import pytest

import tirelab

from conftest import STUDIES, run_cli

STUDY = STUDIES / "envelope.toml"
#: Entries scored per run and kind (feasible, infeasible), at most: 4 runs x (4 + 4).
PER_KIND = 4


def driver_cost(e):
    """The driver's ranking cost of a journal entry, stated independently of tirelab's code:
    failed -> FAILED_COST; a violated black-box constraint -> INFEASIBLE_COST + violation
    (capped half-way to FAILED_COST); else objective + PROJECTION_PENALTY x distance."""
    if e["objective"] is None:
        return tirelab.FAILED_COST
    v = e.get("violation") or 0.0
    if v > 0:
        return tirelab.INFEASIBLE_COST + min(
            v, 0.5 * (tirelab.FAILED_COST - tirelab.INFEASIBLE_COST)
        )
    return e["objective"] + tirelab.PROJECTION_PENALTY * e["projection_distance"]


@pytest.fixture(scope="module")
def journals(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("envelope")
    run_cli(cli, "study", str(STUDY), "--quiet", "--out", str(out))
    runs = {}
    for path in sorted((out / "journals").glob("*.jsonl")):
        lines = path.read_text().splitlines()
        runs[json.loads(lines[0])["run"]] = [json.loads(l) for l in lines[1:]]
    return runs


def chosen(entries):
    feasible = [e for e in entries if e["objective"] is not None and not e.get("violation")]
    infeasible = [e for e in entries if e.get("violation")]
    return feasible[:PER_KIND] + infeasible[:PER_KIND]


def test_at_least_twenty_designs_of_both_kinds(journals):
    picked = [e for es in journals.values() for e in chosen(es)]
    assert len(picked) >= 20
    assert sum(1 for e in picked if e.get("violation")) >= 8
    assert sum(1 for e in picked if not e.get("violation")) >= 8


def test_proposed_rows_score_as_the_driver_scored_them(journals):
    for run, entries in journals.items():
        problem = tirelab.Problem.from_study(STUDY, run)
        es = chosen(entries)
        r = problem.evaluate(np.array([e["proposed"] for e in es]))
        for i, e in enumerate(es):
            where = f"{run} entry {e['index']}"
            assert r["projected"][i].tolist() == e["projected"], where
            assert r["projection_distance"][i] == e["projection_distance"], where
            assert r["objective"][i] == e["objective"], where
            assert r["violation"][i] == (e.get("violation") or 0.0), where
            assert r["cost"][i] == driver_cost(e), where
            assert list(r["failed_constraints"][i]) == (e.get("failed_constraints") or []), where
            # A violated black-box constraint makes the row infeasible, whatever its objective.
            if e.get("violation"):
                assert not r["feasible"][i] and r["constraints"][i][1] > 0, where
            # The single-row call ranks the same way.
            assert problem(e["proposed"]) == r["cost"][i], where


def test_feasible_is_the_drivers_feasibility_of_the_simulated_design(journals):
    for run, entries in journals.items():
        problem = tirelab.Problem.from_study(STUDY, run)
        es = chosen(entries)
        r = problem.evaluate(np.array([e["projected"] for e in es]), project=False)
        for i, e in enumerate(es):
            driver = e["objective"] is not None and not e.get("violation")
            assert bool(r["feasible"][i]) == driver, f"{run} entry {e['index']}"
            assert r["violation"][i] == (e.get("violation") or 0.0)
            assert r["objective"][i] == e["objective"]
            # G <= 0 exactly when feasible (pymoo's and Optuna's convention).
            assert bool((r["constraints"][i] <= 0).all()) == driver
            assert r["constraints"].shape[1] == len(problem.constraint_names)


def test_a_row_outside_the_box_is_infeasible_but_scored_at_its_projection(journals):
    problem = tirelab.Problem.from_study(STUDY)
    x = np.full(problem.dim, 1.5)
    r = problem.evaluate([x.tolist()])
    assert not r["feasible"][0]
    assert r["constraints"][0][0] > 0 and math.isclose(
        r["constraints"][0][0], r["projection_distance"][0]
    )
    assert ((r["projected"][0] >= 0) & (r["projected"][0] <= 1)).all()
