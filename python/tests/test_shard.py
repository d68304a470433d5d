"""Sharded studies and analyses from Python [issue 12 §2]: a small optimisation study and a
Sobol analysis run as shards (`run_study(..., shard=(i, n))`, `sensitivity(..., shard=...)`),
merged (`merge`), give what the unsharded run gives; the CLI merges Python's shards the same;
bad shards raise the CLI's one-line message."""

import json
from pathlib import Path

import pytest

import tirelab

from conftest import run_cli


def masked(results: dict, revision: bool = True) -> dict:
    """results.json without its timing: the `timing` block and each run's `wall_time_s` (and,
    with `revision=False`, the git revision: the CLI binary and the package may be built at
    different commits during development)."""
    r = json.loads(json.dumps(results))
    r.pop("timing")
    if not revision:
        r.pop("git_revision")
    for run in r.get("runs", []):
        run.pop("wall_time_s", None)
    return r


def test_a_sharded_study_merges_to_the_unsharded_run(tmp_path: Path, small_study, cli):
    whole = tirelab.run_study(small_study, out=tmp_path / "whole")
    for n in (2, 3):
        dirs = [tmp_path / f"{n}-{i}" for i in range(n)]
        done = [tirelab.run_study(small_study, out=d, shard=(i, n)) for i, d in enumerate(dirs)]
        assert [d["shard"] for d in done] == [(i, n) for i in range(n)]
        # The reference and the two runs, each in exactly one shard.
        assert sum(d["assigned"] for d in done) == 3 == done[0]["items"]
        assert all(d["kind"] == "optimise" and d["skipped"] == 0 for d in done)
        merged = tirelab.merge(dirs, out=tmp_path / f"merged-{n}")
        assert masked(merged) == masked(whole), n
        on_disk = json.loads((tmp_path / f"merged-{n}" / "results.json").read_text())
        assert on_disk == merged
    # A rerun of a finished shard does nothing; the CLI merges Python's shards alike.
    again = tirelab.run_study(small_study, out=tmp_path / "3-1", shard=(1, 3))
    assert again["ran"] == 0 and again["skipped"] == again["assigned"]
    dirs = [str(tmp_path / f"3-{i}") for i in range(3)]
    run_cli(cli, "merge", *dirs, "--out", str(tmp_path / "cli-merged"))
    cli_results = json.loads((tmp_path / "cli-merged" / "results.json").read_text())
    assert masked(cli_results, revision=False) == masked(whole, revision=False)


def test_a_sharded_sensitivity_analysis_merges_to_the_same_bytes(tmp_path: Path, small_study):
    kw = dict(samples=16, seed=4, bootstrap=200)
    whole = tirelab.sensitivity(small_study, out=tmp_path / "whole", **kw)
    assert whole["evaluations"] == 16 * (len(whole["variable_names"]) + 2)
    dirs = [tmp_path / f"s{i}" for i in range(3)]
    done = [tirelab.sensitivity(small_study, out=d, shard=(i, 3), **kw)
            for i, d in enumerate(dirs)]
    assert sum(d["assigned"] for d in done) == 4  # 16 rows in blocks of 4
    assert all(d["kind"] == "sensitivity" for d in done)
    merged = tirelab.merge(dirs, out=tmp_path / "merged")
    assert merged == whole
    for f in ("sensitivity.json", "sensitivity.svg"):
        assert (tmp_path / "merged" / f).read_bytes() == (tmp_path / "whole" / f).read_bytes(), f
    # A shard of another seed is not of the same analysis.
    other = tmp_path / "other"
    tirelab.sensitivity(small_study, out=other, shard=(2, 3), samples=16, seed=5, bootstrap=200)
    with pytest.raises(tirelab.InputError, match="has --seed 5, .* has --seed 4"):
        tirelab.merge([dirs[0], dirs[1], other], out=tmp_path / "bad")
    assert not (tmp_path / "bad").exists()


def test_bad_shards_raise_the_clis_message(tmp_path: Path, small_study, cli):
    with pytest.raises(tirelab.InputError, match=r"shard = \(3, 3\): I = 3 is not below N = 3"):
        tirelab.run_study(small_study, out=tmp_path / "o", shard=(3, 3))
    with pytest.raises(tirelab.InputError, match=r"shard = \(0, 0\): N: must be in \[1, 10000\]"):
        tirelab.sensitivity(small_study, out=tmp_path / "o", shard=(0, 0))
    assert not (tmp_path / "o").exists()
    d0 = tmp_path / "d0"
    tirelab.run_study(small_study, out=d0, shard=(0, 2))
    p = run_cli(cli, "merge", str(d0), "--out", str(tmp_path / "m"), check=False)
    assert p.returncode == 2
    with pytest.raises(tirelab.InputError) as e:
        tirelab.merge([d0], out=tmp_path / "m")
    assert str(e.value) == p.stderr.strip()[len("error: "):]
    assert "shard 1 of 2 not given" in str(e.value)


def test_report_rewrites_the_page_a_run_wrote_and_refuses_a_folder_without_results(
    tmp_path: Path, small_study, cli
):
    """`tirelab.report` is `tirelab report DIR`: the page a study (or merge) wrote, the same
    bytes, made from the folder alone; a folder without results is one clear InputError."""
    out = tmp_path / "study"
    tirelab.run_study(small_study, out=out)
    page = out / "report.html"
    written = page.read_bytes()
    assert b'id="tirelab-data"' in written
    page.unlink()
    assert Path(tirelab.report(out)) == page
    assert page.read_bytes() == written
    run_cli(cli, "report", str(out))
    assert page.read_bytes() == written
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(tirelab.InputError) as e:
        tirelab.report(empty)
    assert str(e.value).startswith(f"dir = {empty}: expected a results folder"), str(e.value)
    assert list(empty.iterdir()) == []
