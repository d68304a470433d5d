"""report.html in a real browser: every kind of results folder is made by the tirelab binary
(TIRELAB_CLI) in a temporary folder, its page opened from file:// in Debian's Chromium through
Playwright, and what the page plots compared with what the folder's results.json and journals hold,
read here independently of the page's own JSON document.

    TIRELAB_CLI=target/release/tirelab python -m pytest tests/browser -q
    TIRELAB_WRITE_SCREENSHOTS=1 ...     also writes docs/guide/img/report-<kind>.png

The browser is the system's Chromium (CHROMIUM, default /usr/bin/chromium), never one Playwright
downloads: CI installs Debian's package, and the tests must not fetch a browser of their own."""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import shutil
import subprocess
import time
import tomllib
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from decimal import ROUND_HALF_UP, Decimal
from pathlib import Path

import pytest
from playwright.sync_api import TimeoutError as PlaywrightTimeout
from playwright.sync_api import sync_playwright

REPO = Path(__file__).resolve().parents[2]
STUDIES = REPO / "studies"
IMG = REPO / "docs" / "guide" / "img"
WRITE_SCREENSHOTS = os.environ.get("TIRELAB_WRITE_SCREENSHOTS") == "1"

# A page that is not drawn by then is hung, not slow (the largest page draws in a few seconds).
HANG_MS = 60_000
VIEWPORT = {"width": 1280, "height": 1400}

# Shipped studies left out because they take too long for a test meant to run in a few minutes on
# two cores (seconds measured on two cores with the release binary; the rest take 20 s or less).
# The optimiser benchmarks run hundreds of optimisations (minutes). robust.toml's page is still
# tested, on a copy with two short runs (ROBUST_RUNS); with TIRELAB_WRITE_SCREENSHOTS=1 the study
# itself runs, so that the guide's picture is of the shipped study.
SLOW = {
    "optimiser-benchmark": "minutes",
    "optimiser-benchmark-seeds-6-10": "minutes",
    "softening-vs-hardening": "76 s",
    "softening-vs-hardening-envelope": "50 s",
    "robust": "49 s",
    "shift-optimise": "35 s",
    "envelope": "31 s",
}
ROBUST_RUNS = ("nominal-1", "robust-1")
ROBUST_BUDGET = 40

# The variables of a batch scheduler or a thread pool that change what a run does (as in
# tests/common/mod.rs and python/tests): inside a Slurm array task every study would run as a shard.
SCHEDULER_VARIABLES = (
    "SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_MIN", "SLURM_ARRAY_TASK_MAX",
    "SLURM_ARRAY_TASK_STEP", "SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_JOB_ID", "SLURM_JOB_ID",
    "JOB_COMPLETION_INDEX", "RAYON_NUM_THREADS",
)


def study_file(path: Path) -> dict:
    with path.open("rb") as f:
        return tomllib.load(f)


@dataclass
class Job:
    """One results folder: the commands that make it ({out}: the folder, {tmp}: the session's
    temporary folder), run one after the other from the repository."""

    name: str
    kind: str
    steps: list[list[str]]
    seconds_hint: float  # for the order of the runs: the longest first
    multi_objective: bool = False


def jobs() -> list[Job]:
    out = []
    for f in sorted(STUDIES.glob("*.toml")):
        if f.stem in SLOW:
            continue
        study = study_file(f)
        kind, multi = study["kind"], len(study.get("problem", {}).get("objectives", [])) >= 2
        out.append(Job(f.stem, kind, [["study", f"studies/{f.name}", "--out", "{out}", "--quiet"]],
                       seconds_hint=18 if multi else 6 if kind == "optimise" else 1, multi_objective=multi))
    robust = "studies/robust.toml" if WRITE_SCREENSHOTS else "{tmp}/robust.toml"
    out.append(Job("robust", "optimise", [["study", robust, "--out", "{out}", "--quiet"]],
                   seconds_hint=50 if WRITE_SCREENSHOTS else 5))
    # A multi-objective study over two shards and merged: its front and hypervolume are made
    # across the shards' runs, the merge's hardest part.
    out.append(Job("pareto-merged", "optimise", [
        ["study", "studies/pareto.toml", "--shard", "0/2", "--out", "{tmp}/pareto-shard-0", "--quiet"],
        ["study", "studies/pareto.toml", "--shard", "1/2", "--out", "{tmp}/pareto-shard-1", "--quiet"],
        ["merge", "{tmp}/pareto-shard-0", "{tmp}/pareto-shard-1", "--out", "{out}"],
    ], seconds_hint=19, multi_objective=True))
    out.append(Job("sensitivity-sobol", "sensitivity", [
        ["sensitivity", "studies/optimise-cubic-split.toml", "--samples", "16", "--out", "{out}", "--quiet"]],
        seconds_hint=1))
    out.append(Job("sensitivity-morris", "sensitivity", [
        ["sensitivity", "studies/optimise-cubic-split.toml", "--method", "morris", "--trajectories", "10",
         "--out", "{out}", "--quiet"]], seconds_hint=1))
    out.append(Job("discrepancy-stiffer-tires", "discrepancy", [
        ["discrepancy", "examples/measured/stiffer-tires", "--out", "{out}", "--quiet"]], seconds_hint=35))
    out.append(Job("calibration", "calibration", [
        ["discrepancy-calibration", "--seed", "3", "--sets", "4", "--out", "{out}", "--quiet"]], seconds_hint=25))
    return out


JOBS = {j.name: j for j in jobs()}
OPTIMISE = [n for n, j in JOBS.items() if j.kind == "optimise"]
MULTI_OBJECTIVE = [n for n, j in JOBS.items() if j.multi_objective]
# One page per report kind for the pictures (docs/guide/img/report-<kind>.png).
SHOTS = {
    "parametric": "chapter5",
    "optimise": "optimise-cubic-split",
    "pareto": "pareto",
    "robust": "robust",
    "sensitivity": "sensitivity-sobol",
    "discrepancy": "discrepancy-stiffer-tires",
    "shift": "shift",
}


def hermetic_env() -> dict:
    return {k: v for k, v in os.environ.items() if k not in SCHEDULER_VARIABLES and not k.startswith("SLURM_")}


# --- T.fmt, written again from its rule --------------------------------------------------------

MINUS = "\u2212"


def _round(d: Decimal, exponent: int) -> Decimal:
    # Number.prototype.toPrecision / toExponential pick the nearest decimal of the exact binary
    # value, and the larger one on a tie: half up on the magnitude.
    return d.quantize(Decimal(1).scaleb(exponent), rounding=ROUND_HALF_UP)


def fmt(x, digits: int = 4) -> str:
    """What the page's T.fmt shows for x: `digits` significant digits, String(Number(
    x.toPrecision(digits))) from 1e-3 to 1e6, else x.toExponential(digits - 1); every minus sign
    is U+2212."""
    if x is None:
        return "—"
    if isinstance(x, bool):
        return "true" if x else "false"
    if not isinstance(x, (int, float)):
        return str(x)
    if math.isnan(x):
        return "NaN"
    if math.isinf(x):
        return "∞" if x > 0 else "−∞"
    if x == 0:
        return "0"
    m = abs(Decimal(x))
    sign = "-" if x < 0 else ""
    if abs(x) >= 1e6 or abs(x) < 1e-3:
        e = m.adjusted()
        q = _round(m.scaleb(-e), 1 - digits)
        if q >= 10:
            q, e = _round(q / 10, 1 - digits), e + 1
        s = f"{sign}{q}e{'+' if e >= 0 else '-'}{abs(e)}"
    else:
        v = float(_round(m, m.adjusted() - digits + 1))
        s = repr(v)  # the shortest round trip, as JavaScript's Number#toString; fixed in this range
        s = sign + (s[:-2] if s.endswith(".0") else s)
    return s.replace("-", MINUS)


def test_fmt_rule_examples():
    """The Python rule itself, on values whose JavaScript output is known."""
    assert fmt(2.302310652806494) == "2.302"
    assert fmt(12.68918174145363) == "12.69"
    assert fmt(123400.0) == "123400"
    assert fmt(999999.6) == "1000000"
    assert fmt(0.0012345) == "0.001234"  # the double is 0.00123449999...
    assert fmt(1234.5) == "1235"  # an exact tie: the larger
    assert fmt(1234567.0) == "1.235e+6"
    assert fmt(1e-5) == "1.000e" + MINUS + "5"
    assert fmt(-4.4806287569088e-09) == MINUS + "4.481e" + MINUS + "9"
    assert fmt(-1.5) == MINUS + "1.5"
    assert fmt(10.0) == "10"
    assert fmt(0) == "0"


# --- the results folders -----------------------------------------------------------------------


@dataclass
class Folder:
    path: Path
    seconds: float = 0.0
    error: str | None = None


@dataclass
class Session:
    cli: Path
    tmp: Path
    folders: dict[str, Folder] = field(default_factory=dict)

    def folder(self, name: str) -> Path:
        f = self.folders[name]
        if f.error:
            pytest.fail(f"making the results folder {name} failed:\n{f.error}")
        return f.path

    def run(self, *args: str, check: bool = True) -> subprocess.CompletedProcess:
        p = subprocess.run([str(self.cli), *args], cwd=REPO, env=hermetic_env(), capture_output=True,
                           text=True, timeout=900)
        if check and p.returncode != 0:
            raise RuntimeError(f"tirelab {' '.join(args)} exited {p.returncode}:\n{p.stderr[-4000:]}")
        return p


def the_binary(tmp: Path) -> Path:
    """A copy of the tirelab binary, so that every folder, rebuilt page and merge of the session
    comes from one build even if the binary is rebuilt while the tests run (a rebuild removes it
    for a moment: wait for it)."""
    src = Path(os.environ.get("TIRELAB_CLI", REPO / "target" / "release" / "tirelab"))
    deadline = time.monotonic() + 180
    while True:
        try:
            dst = tmp / "tirelab"
            shutil.copy2(src, dst)
            subprocess.run([str(dst), "--version"], check=True, capture_output=True, timeout=30)
            return dst
        except (OSError, subprocess.SubprocessError) as e:
            if time.monotonic() > deadline:
                pytest.exit(f"no working tirelab binary at {src} (TIRELAB_CLI): {e}", returncode=2)
            time.sleep(2)


def robust_copy(tmp: Path) -> None:
    """robust.toml with two of its runs, each with a short budget: the same robust problem and
    page (a nominal and a robust run, the recommended designs through the sample)."""
    text = (STUDIES / "robust.toml").read_text()
    head, *runs = re.split(r"(?m)^(?=\[\[runs\]\])", text)
    kept = [re.sub(r"(?m)^budget = \d+", f"budget = {ROBUST_BUDGET}", r)
            for r in runs if re.search(r'(?m)^name = "(%s)"' % "|".join(ROBUST_RUNS), r)]
    assert len(kept) == len(ROBUST_RUNS), "robust.toml no longer has the runs " + ", ".join(ROBUST_RUNS)
    (tmp / "robust.toml").write_text(head + "".join(kept))


@pytest.fixture(scope="session")
def session(tmp_path_factory, timing_log) -> Session:
    tmp = tmp_path_factory.mktemp("reports")
    s = Session(cli=the_binary(tmp), tmp=tmp)
    robust_copy(tmp)

    def make(job: Job) -> Folder:
        out = tmp / job.name
        t0 = time.perf_counter()
        try:
            for step in job.steps:
                s.run(*[a.replace("{out}", str(out)).replace("{tmp}", str(tmp)) for a in step])
            return Folder(out, time.perf_counter() - t0)
        except Exception as e:  # recorded: the folder's own tests fail with it, the others run
            return Folder(out, time.perf_counter() - t0, str(e))

    # Two at a time, the longest first: the machine has two cores and each run uses both for its
    # parallel part; two runs together keep them busy through the serial parts too.
    order = sorted(JOBS.values(), key=lambda j: -j.seconds_hint)
    t0 = time.perf_counter()
    with ThreadPoolExecutor(max_workers=2) as pool:
        done = dict(zip([j.name for j in order], pool.map(make, order)))
    for name in JOBS:
        s.folders[name] = done[name]
        timing_log["folders"][name] = done[name].seconds
    timing_log["folders"]["(all, wall time)"] = time.perf_counter() - t0
    return s


# --- the browser -------------------------------------------------------------------------------


@pytest.fixture(scope="session")
def browser():
    exe = os.environ.get("CHROMIUM", "/usr/bin/chromium")
    if not Path(exe).exists():
        pytest.fail(f"no Chromium at {exe} (CHROMIUM); install Debian's chromium package")
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=exe, args=["--no-sandbox", "--enable-unsafe-swiftshader"])
        yield b
        b.close()


@dataclass
class Opened:
    page: object
    problems: list[str]  # console errors and uncaught page errors
    warnings: list[str]
    seconds: float
    ready: bool


def open_report(browser, folder: Path) -> Opened:
    page = browser.new_page(viewport=VIEWPORT)
    problems, warnings = [], []

    def console(m):
        if m.type == "error":
            problems.append(f"console error: {m.text}")
        elif m.type == "warning":
            warnings.append(m.text)

    page.on("console", console)
    page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
    # An error before the renderer defines window.tirelab (in the plotting library, say) must end
    # the wait too.
    page.add_init_script("window.addEventListener('error', () => { window.__failed = true; });")
    t0 = time.perf_counter()
    page.goto((folder / "report.html").as_uri())
    page.wait_for_function("() => window.__failed || (window.tirelab && (window.tirelab.ready || "
                           "window.tirelab.errors.length > 0))", timeout=HANG_MS)
    seconds = time.perf_counter() - t0
    ready = page.evaluate("() => !!(window.tirelab && window.tirelab.ready)")
    caught = page.evaluate("() => (window.tirelab && window.tirelab.errors) || []")
    problems += [f"tirelab.errors: {e}" for e in caught if not any(e in p for p in problems)]
    if ready:
        frames(page)
    return Opened(page, problems, warnings, seconds, ready)


def draw_all(page) -> None:
    """Draw the charts the page leaves until they near the viewport (tirelab.drawAll)."""
    page.evaluate("() => window.tirelab.drawAll && window.tirelab.drawAll()")
    frames(page)


def scroll_through(page) -> list[str]:
    """Scroll to the end of the page half a screen at a time, as a reader does; returns the ids
    of the visible chart boxes still not drawn after that (a chart drawn only when it nears the
    viewport must have been drawn by then)."""
    y = 0
    while y < page.evaluate("() => document.documentElement.scrollHeight"):
        page.evaluate("y => window.scrollTo(0, y)", y)
        frames(page)
        y += VIEWPORT["height"] // 2
    try:
        page.wait_for_function("() => !window.tirelab.waiting || window.tirelab.waiting() === 0", timeout=5000)
    except PlaywrightTimeout:
        pass  # the boxes still waiting are listed below
    page.evaluate("() => window.scrollTo(0, 0)")
    frames(page)
    return page.evaluate("""() => [...document.querySelectorAll('.chart')]
      .filter(b => !b.querySelector('canvas') && b.offsetParent !== null).map(b => b.id)""")


def frames(page, n: int = 2) -> None:
    """Let the charts paint (ECharts draws its canvas on an animation frame)."""
    page.evaluate("n => new Promise(r => { const f = k => k ? requestAnimationFrame(() => f(k - 1)) : r(); f(n); })", n)


@pytest.fixture
def opened(browser):
    pages = []

    def go(folder: Path) -> Opened:
        o = open_report(browser, folder)
        pages.append(o.page)
        return o

    yield go
    for p in pages:
        p.close()


CHARTS_JS = """() => Object.fromEntries(Object.entries(tirelab.charts).filter(([, c]) => !c.isDisposed()).map(
  ([id, c]) => [id, { width: c.getWidth(), height: c.getHeight(),
    series: (c.getOption().series || []).map(s => ({ id: s.id ?? null, name: s.name ?? null, type: s.type,
      n: (s.data || []).length })) }]))"""

SERIES_DATA_JS = """([chart, key, value]) => tirelab.charts[chart].getOption().series
  .filter(s => s[key] === value).map(s => s.data)"""

# Every scatter point of grid 0 of a chart, with its pixel in the chart's box.
POINTS_JS = """(id) => { const c = tirelab.charts[id], out = [];
  c.getOption().series.forEach(s => {
    if (s.type !== 'scatter' || (s.xAxisIndex || 0) !== 0) return;
    (s.data || []).forEach((d, i) => { const v = Array.isArray(d) ? d : d.value;
      const px = c.convertToPixel({ gridIndex: 0 }, [v[0], v[1]]);
      out.push({ series: s.id ?? s.name, name: s.name, i, v, px, inside: c.containPixel({ gridIndex: 0 }, px) }); });
  });
  return out; }"""

DESIGN_JS = """() => { const d = document.getElementById('design');
  return { title: d.dataset.design ?? null, heading: d.querySelector('h2')?.textContent ?? null,
    facts: [...d.querySelectorAll('dl.facts > dt')].map(dt => [dt.textContent, dt.nextElementSibling?.textContent ?? null]) }; }"""

# Text a renderer shows when it formats a missing value by accident.
LEAKED = re.compile(r"(?<![A-Za-z])(undefined|NaN|null)|\[object \w+\]")


def charts(page) -> dict:
    return page.evaluate(CHARTS_JS)


def series_by_id(chart: dict) -> dict:
    return {s["id"]: s["n"] for s in chart["series"] if s["id"] is not None}


def journal(path: Path) -> list[dict]:
    """A journal's evaluations (every line after the header), read without the page's code."""
    lines = path.read_text().splitlines()
    assert lines and "tirelab_journal" in json.loads(lines[0]), path
    return [json.loads(line) for line in lines[1:] if line.strip()]


def plotted(entries: list[dict]) -> tuple[list[dict], list[dict]]:
    """The evaluations with an objective (a failed simulation has none), feasible and not: an
    evaluation is feasible when it violates no constraint (its violation is absent or <= 0)."""
    sim = [e for e in entries if e.get("objective") is not None]
    feasible = [e for e in sim if (e.get("violation") or 0) <= 0]
    infeasible = [e for e in sim if (e.get("violation") or 0) > 0]
    return feasible, infeasible


def results(folder: Path) -> dict:
    return json.loads((folder / "results.json").read_text())


def calibration(folder: Path) -> dict:
    return json.loads((folder / "calibration.json").read_text())


def click_at(page, chart_id: str, px) -> None:
    """A real mouse click on a chart at a pixel of its box (convertToPixel's coordinates)."""
    canvas = page.locator(f"#chart-{chart_id} canvas").first
    canvas.scroll_into_view_if_needed()
    box = canvas.bounding_box()
    x, y = box["x"] + px[0], box["y"] + px[1]
    assert 0 <= x < VIEWPORT["width"] and 0 <= y < VIEWPORT["height"], (chart_id, px, box)
    page.mouse.click(x, y)


def isolated(points: list[dict], candidates: list[dict], min_px: float) -> list[tuple[float, dict]]:
    """The candidates inside the grid with no other point within min_px (a click there can only hit
    that point), the most isolated first."""
    out = []
    for c in candidates:
        if not c["inside"]:
            continue
        d = min((math.dist(c["px"], o["px"]) for o in points if o is not c), default=math.inf)
        if d >= min_px:
            out.append((d, c))
    return sorted(out, key=lambda t: -t[0])


# --- every page --------------------------------------------------------------------------------


def screenshot(page, kind: str, tmp: Path, log: dict) -> Path:
    """The page as it opens, 1280 px wide and its first 1400 px (the viewport)."""
    shots = tmp / "screenshots"
    shots.mkdir(exist_ok=True)
    png = shots / f"report-{kind}.png"
    page.screenshot(path=str(png))
    log["screenshots"] = str(shots)
    return png


def publish(png: Path) -> None:
    """The picture for the guide, docs/guide/img/report-<kind>.png."""
    IMG.mkdir(parents=True, exist_ok=True)
    dst = IMG / png.name
    try:  # a 256-colour palette keeps the picture a few hundred kilobytes at most
        from PIL import Image

        Image.open(png).convert("RGB").quantize(colors=256).save(dst, optimize=True)
    except ImportError:
        shutil.copyfile(png, dst)
    assert dst.stat().st_size < 300_000, f"{dst}: {dst.stat().st_size} bytes"


@pytest.mark.parametrize("name", list(JOBS))
def test_page_draws_without_an_error(name, session, opened, timing_log):
    """The page opens from file:// with no console error and no uncaught error, reaches
    tirelab.ready, draws every chart as the reader scrolls down, and every chart has a size and
    plots at least one point. The page of each report kind (SHOTS) is photographed as it opens:
    always to the session's folder, and with TIRELAB_WRITE_SCREENSHOTS=1 for the guide too (if
    it draws without an error)."""
    o = opened(session.folder(name))
    timing_log["render"][name] = o.seconds
    if o.warnings:
        timing_log["warnings"][name] = o.warnings
    kind = next((k for k, n in SHOTS.items() if n == name), None)
    png = screenshot(o.page, kind, session.tmp, timing_log) if kind else None
    assert not o.problems, "\n".join(o.problems)
    assert o.ready
    assert o.page.evaluate("() => document.body.dataset.ready") == "1"
    if png and WRITE_SCREENSHOTS:
        publish(png)
    undrawn = scroll_through(o.page)
    assert not undrawn, f"charts not drawn when scrolled to: {undrawn}"
    draw_all(o.page)  # those in a closed part of the page
    assert not o.problems, "\n".join(o.problems)
    cs = charts(o.page)
    assert cs, "the page draws no chart"
    empty = [k for k, c in cs.items() if sum(s["n"] for s in c["series"]) == 0]
    assert not empty, f"charts with no point: {empty}"
    flat = [k for k, c in cs.items() if not (c["width"] > 0 and c["height"] > 0)]
    assert not flat, f"charts with no size: {flat}"
    text = o.page.inner_text("body")
    leaks = [text[max(0, m.start() - 60):m.end() + 20].replace("\n", " | ") for m in LEAKED.finditer(text)]
    assert not leaks, "missing values shown as text:\n" + "\n".join(leaks[:10])


@pytest.mark.parametrize("name", list(JOBS))
def test_report_command_rebuilds_the_same_page(name, session):
    """`tirelab report DIR` on the finished folder writes the page the run wrote, byte for byte,
    and touches no other file of the folder."""
    folder = session.folder(name)

    def files():
        return {p.relative_to(folder): hashlib.sha256(p.read_bytes()).hexdigest()
                for p in sorted(folder.rglob("*")) if p.is_file() and p.name != "report.html"}

    page = folder / "report.html"
    written, before = page.read_bytes(), files()
    try:
        session.run("report", str(folder))
        rebuilt = page.read_bytes()
        assert files() == before
        if rebuilt != written:
            i = next((k for k, (a, b) in enumerate(zip(written, rebuilt)) if a != b), min(len(written), len(rebuilt)))
            j = max(0, i - 80)
            pytest.fail(f"tirelab report wrote a different page ({len(rebuilt)} bytes, the run "
                        f"{len(written)}): first difference at byte {i}:\n run: {written[j:i + 80]!r}\n"
                        f" report: {rebuilt[j:i + 80]!r}")
    finally:
        page.write_bytes(written)  # the other tests use the page the run wrote


def page_parts(html: str) -> tuple[str, dict, str]:
    m = re.search(r'<script type="application/json" id="tirelab-data">(.*?)</script>', html, re.S)
    return html[:m.start()], json.loads(m.group(1)), html[m.end():]


def json_diff(a, b, path="") -> list[str]:
    if type(a) is not type(b):
        return [f"{path}: {a!r:.80} / {b!r:.80}"]
    if isinstance(a, dict):
        out = []
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                out.append(f"{path}/{k}: only in the {'merged' if k in b else 'unsharded'} page")
            else:
                out += json_diff(a[k], b[k], f"{path}/{k}")
        return out
    if isinstance(a, list):
        if len(a) != len(b):
            return [f"{path}: {len(a)} items / {len(b)}"]
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in json_diff(x, y, f"{path}[{i}]")]
    return [] if a == b else [f"{path}: {a!r:.80} / {b!r:.80}"]


def test_merged_page_is_the_unsharded_page(session):
    """A study run over two shards and merged gives the very page of the unsharded run: the page
    leaves timing out, and the merge writes the same results.json and journals (timing aside)."""
    whole = (session.folder("pareto") / "report.html").read_text()
    merged = (session.folder("pareto-merged") / "report.html").read_text()
    if merged != whole:
        (a0, a, a1), (b0, b, b1) = page_parts(whole), page_parts(merged)
        diffs = json_diff(a, b)
        pytest.fail("the merged page differs from the unsharded one: "
                    f"outside its data {'no' if (a0, a1) == (b0, b1) else 'yes'}; in its data:\n"
                    + "\n".join(diffs[:20]))


# --- the other pages: what their charts plot, as far as their renderers are settled -------------


def expected_points(job: Job, folder: Path) -> dict[str, dict[str, int]]:
    """{chart id: {series name: points}} read from the folder's results, for the charts whose
    layout is known (the other kinds' renderers are young; these are the series they draw now)."""
    if job.kind == "calibration":
        n = sum(1 for b in calibration(folder)["bins"] if b["sets"] > 0)
        return {"reliability": {"fraction right": n, "its interval": n}}
    if job.kind == "sensitivity":
        s = json.loads((folder / "sensitivity.json").read_text())
        n = len(s["variable_names"])
        if s["analysis"]["method"] == "morris":
            return {"morris": {"μ*": n, "σ": n}}
        return {"sobol": {"S1 (first order)": n, "ST (total)": n}}
    r = results(folder)
    if job.kind == "parametric":
        c = r["configurations"]
        return {"gamma": {x["name"]: len(x["speeds_kmh"]) for x in c},
                "summary": {"mean γRMS": len(c), "max γRMS": len(c)}}
    if job.kind == "shift":
        n = len(r["shift"]["designs"])
        return {"a8": {"A(8) at the seat surface": n}, "vdv": {"daily VDV at the seat surface": n}}
    if job.kind == "discrepancy":
        n = len(r["compare"]["speeds_kmh"])
        return {"gamma": {"measured (mean of the runs)": n, "base model": n, "augmented model": n}}
    raise AssertionError(job.kind)


@pytest.mark.parametrize("name", [n for n, j in JOBS.items() if j.kind != "optimise"])
def test_page_plots_its_results(name, session, opened):
    """The points of the main charts of a parametric, shift, discrepancy or sensitivity page are
    as many as its results hold: one per configuration, design, speed or variable."""
    folder = session.folder(name)
    o = opened(folder)
    assert o.ready and not o.problems, o.problems
    draw_all(o.page)
    cs = charts(o.page)
    for chart, want in expected_points(JOBS[name], folder).items():
        assert chart in cs, f"no chart {chart!r} (the page has {sorted(cs)})"
        got = {s["name"]: s["n"] for s in cs[chart]["series"] if s["name"] in want}
        assert got == want, chart


def test_shift_page_draws_the_directive_values_its_results_state(session, opened):
    """The action and limit lines of the A(8) and VDV charts are the values results.json states
    its hours against, not values the page keeps."""
    folder = session.folder("shift")
    d = results(folder)["directive"]
    o = opened(folder)
    assert o.ready and not o.problems, o.problems
    draw_all(o.page)
    lines = o.page.evaluate("""() => Object.fromEntries(["a8", "vdv"].map((id) => [id,
        window.tirelab.charts[id].getOption().series[0].markLine.data.map((x) => x.yAxis)]))""")
    assert lines == {"a8": [d["a8_action_ms2"], d["a8_limit_ms2"]],
                     "vdv": [d["vdv_action_ms175"], d["vdv_limit_ms175"]]}


def test_robust_page_states_the_comparison_results_json_holds(session, opened):
    """A robust study's page shows each run's own and recommended sample statistic and the
    verdict against the seed spread, as results.json's robust_comparison states them."""
    folder = session.folder("robust")
    c = results(folder)["robust_comparison"]
    o = opened(folder)
    assert o.ready and not o.problems, o.problems
    assert o.page.inner_text("#robust-verdict") == c["verdict"]
    shown = o.page.evaluate("""() => [...document.getElementById("robust-verdict")
        .previousElementSibling.querySelectorAll("tbody tr")].map((tr) => tr.cells[0].textContent)""")
    assert shown == [r["name"] for r in c["runs"]]


def test_calibration_page_draws_each_bin_where_calibration_json_puts_it(session, opened):
    """The reliability diagram's points are the occupied bins' (mean stated confidence, fraction
    right) and its whiskers their intervals, in calibration.json's order; the page says whether the
    check found the confidence calibrated, as calibration.json does."""
    folder = session.folder("calibration")
    c = calibration(folder)
    o = opened(folder)
    assert o.ready and not o.problems, o.problems
    draw_all(o.page)
    series = o.page.evaluate("""() => Object.fromEntries(window.tirelab.charts.reliability.getOption()
        .series.map((s) => [s.name, s.data]))""")
    bins = [b for b in c["bins"] if b["sets"] > 0]
    assert series["fraction right"] == [[b["mean_confidence"], b["observed"]] for b in bins]
    assert series["its interval"] == [[b["mean_confidence"], b["observed_lo"], b["observed_hi"]] for b in bins]
    said = o.page.inner_text("#calibrated")
    assert said.startswith("Calibrated" if c["calibrated"] else "Not calibrated"), said
    rows = o.page.query_selector_all("table.sets tbody tr")
    assert len(rows) == c["sets"]


def test_discrepancy_page_states_the_verdicts_status(session, opened):
    """The verdict's status (firm or doubtful) and its confidence are on the page as results.json
    states them, and a doubtful verdict's reason is shown beside the verdict."""
    folder = session.folder("discrepancy-stiffer-tires")
    r = results(folder)
    o = opened(folder)
    assert o.ready and not o.problems, o.problems
    facts = o.page.evaluate("""() => Object.fromEntries([...document.querySelectorAll("#verdict dt")]
        .map((dt) => [dt.textContent, dt.nextElementSibling.textContent]))""")
    assert facts["status"] == r["status"]
    assert 0.0 <= r["confidence"] <= 1.0
    assert o.page.inner_text("#verdict-confidence") == f"{100 * r['confidence']:.0f} %"
    shown = o.page.query_selector("#doubtful")
    assert (shown is not None) == (r["status"] == "doubtful")
    if shown is not None:
        assert r["status_reason"] in shown.inner_text()
    # The jitter removal and the named form's residual test, as results.json states them.
    jitter = o.page.inner_text("#jitter-removed")
    assert jitter == ("yes" if r["jitter"]["removed"] else "no") + ": " + r["jitter"]["reason"], jitter
    form = o.page.inner_text("#residual-form")
    assert form.startswith(r["residual"]["form"] + ": "), form
    assert ("structured residual" in form) == r["residual"]["structured"], form


# --- the optimisation page ---------------------------------------------------------------------


@pytest.mark.parametrize("name", OPTIMISE)
def test_optimisation_page_plots_every_evaluation(name, session, opened):
    """Each run's feasible and infeasible evaluations, its best so far, the parallel coordinates,
    the Pareto front and the hypervolume: the points plotted are the journals' and results.json's."""
    folder = session.folder(name)
    res = results(folder)
    o = opened(folder)
    assert o.ready and not o.problems, o.problems
    page = o.page
    draw_all(page)
    runs = res["runs"]
    counts = {}
    for run in runs:
        feasible, infeasible = plotted(journal(folder / run["journal"]))
        # The journal and results.json agree (else the page could not agree with both).
        assert len(feasible) == run["feasible_evaluations"], run["name"]
        counts[run["name"]] = (feasible, infeasible)

    def check_evaluations(show_infeasible: bool):
        ev = series_by_id(charts(page)["evaluations"])
        for run in runs:
            r = run["name"]
            feasible, infeasible = counts[r]
            assert ev[f"{r}:feasible"] == len(feasible), r
            if show_infeasible:
                assert ev[f"{r}:infeasible"] == len(infeasible), r
            else:
                assert ev.get(f"{r}:infeasible", 0) == 0, r
            best = [[i + 1, b] for i, b in enumerate(run["best_so_far"]) if b is not None]
            assert page.evaluate(SERIES_DATA_JS, ["evaluations", "id", f"{r}:best"]) == [best], r
            # Which evaluations: the scatter's x is the evaluation's index + 1.
            xs = page.evaluate(SERIES_DATA_JS, ["evaluations", "id", f"{r}:feasible"])[0]
            assert sorted(p[0] - 1 for p in xs) == sorted(e["index"] for e in feasible), r
            for p in xs:
                assert p[1] == pytest.approx(feasible_objective[r][p[0] - 1], rel=1e-6), (r, p)
        total = sum(len(f) + (len(i) if show_infeasible else 0) for f, i in counts.values())
        assert page.evaluate("() => tirelab.counts.evaluations") == total
        par = {s["name"]: s["n"] for s in charts(page)["parallel"]["series"]}
        first = counts[runs[0]["name"]]
        assert par == {"feasible": len(first[0]), "infeasible": len(first[1]) if show_infeasible else 0}

    feasible_objective = {r: {e["index"]: e["objective"] for e in f} for r, (f, _) in counts.items()}
    check_evaluations(True)
    page.uncheck("#show-infeasible")
    frames(page)
    check_evaluations(False)
    page.check("#show-infeasible")
    frames(page)
    check_evaluations(True)

    rec = page.locator("#recommended tbody tr")
    assert rec.count() == len(res["recommended"])

    cs = charts(page)
    objectives = [ob["name"] for ob in res.get("objectives") or []]
    if len(objectives) >= 2 and res.get("pareto") is not None:
        pareto = res["pareto"]
        pairs = [(a, b) for a in range(len(objectives)) for b in range(a + 1, len(objectives))]
        fronts = page.evaluate(SERIES_DATA_JS, ["pareto", "name", "front"])
        assert [len(f) for f in fronts] == [len(pareto)] * len(pairs)
        for (a, b), data in zip(pairs, fronts):
            want = [[m["objectives"][objectives[a]], m["objectives"][objectives[b]], k] for k, m in enumerate(pareto)]
            assert data == want, (objectives[a], objectives[b])
        assert page.evaluate("() => tirelab.counts.pareto") == len(pareto)
        if res.get("hypervolume", {}).get("reference_truck"):
            stars = [s["n"] for s in cs["pareto"]["series"] if s["name"] == "reference truck"]
            assert stars == [1] * len(pairs)
        hv = {s["name"]: s["n"] for s in cs["hypervolume"]["series"]}
        want = {r["run"]: len(r["per_evaluation"]) for r in res["hypervolume"]["runs"]}
        assert hv == want
        assert want == {r["name"]: r["evaluations"] for r in runs}
    else:
        assert "pareto" not in cs and "hypervolume" not in cs


@pytest.mark.parametrize("name", OPTIMISE)
def test_clicking_an_evaluation_opens_its_design(name, session, opened):
    """A mouse click on an evaluation's point (feasible, and an infeasible one where a run has
    any) shows that evaluation in the drill-down, with its objective as the journal holds it; a
    click on a recommended design's row shows that design."""
    folder = session.folder(name)
    res = results(folder)
    o = opened(folder)
    assert o.ready and not o.problems, o.problems
    page = o.page
    draw_all(page)
    entries = {r["name"]: {e["index"]: e for e in journal(folder / r["journal"])} for r in res["runs"]}
    optimiser = {r["name"]: r["optimiser"] for r in res["runs"]}
    points = page.evaluate(POINTS_JS, "evaluations")
    picks = []
    for suffix in (":feasible", ":infeasible"):
        ok = isolated(points, [p for p in points if p["series"].endswith(suffix)], 10)
        if ok:
            picks.append(ok[0][1])
    assert picks, "no evaluation point stands clear of the others"
    for p in picks:
        run, idx = p["series"].rsplit(":", 1)[0], p["v"][0] - 1
        e = entries[run][idx]
        click_at(page, "evaluations", p["px"])
        frames(page)
        d = page.evaluate(DESIGN_JS)
        assert d["title"] == f"{run} #{idx}", (p, d["title"])
        facts = dict(d["facts"])
        assert facts["run"] == f"{run} ({optimiser[run]})"
        assert facts["evaluation"] == fmt(idx)
        assert facts["objective"] == fmt(e["objective"])
        feasible = e["objective"] is not None and (e.get("violation") or 0) <= 0
        assert feasible == p["series"].endswith(":feasible"), p
        assert facts["feasible"] == ("yes" if feasible else "no")
        for k, ob in enumerate(res.get("objectives") or []):
            assert facts[f"objective {ob['name']}"] == fmt(e["objectives"][k]), ob["name"]
        assert not page.evaluate("() => tirelab.errors"), page.evaluate("() => tirelab.errors")
    # A row of the recommended designs' table opens that design.
    k = len(res["recommended"]) - 1
    r = res["recommended"][k]
    page.locator("#recommended tbody tr").nth(k).click()
    frames(page)
    d = page.evaluate(DESIGN_JS)
    assert d["title"] == f"recommended {r['name']}"
    facts = dict(d["facts"])
    assert facts["tire file"] == r["tire_file"]
    assert facts["objective"] == fmt(r["objective"])
    assert not o.problems, o.problems


@pytest.mark.parametrize("name", MULTI_OBJECTIVE)
def test_clicking_a_pareto_point_opens_that_member(name, session, opened):
    """A mouse click on a front point shows that Pareto member: its objectives and tire file as
    results.json holds them."""
    folder = session.folder(name)
    res = results(folder)
    o = opened(folder)
    assert o.ready and not o.problems, o.problems
    page = o.page
    draw_all(page)
    pareto, names = res["pareto"], [ob["name"] for ob in res["objectives"]]
    points = page.evaluate(POINTS_JS, "pareto")
    front = [p for p in points if p["name"] == "front"]
    assert len(front) == len(pareto)
    picks = isolated(points, front, 16)[:3]
    assert picks, "no front point stands clear of the others"
    for _, p in picks:
        m = pareto[p["v"][2]]
        assert p["v"][:2] == [m["objectives"][names[0]], m["objectives"][names[1]]]
        click_at(page, "pareto", p["px"])
        frames(page)
        d = page.evaluate(DESIGN_JS)
        assert d["title"] == f"Pareto member {m['name']}" + (" (knee)" if m.get("knee") else ""), d["title"]
        facts = dict(d["facts"])
        for n in names:
            assert facts[f"front objective {n}"] == fmt(m["objectives"][n]), (m["name"], n)
        assert facts["tire file"] == m["tire_file"]
        assert (folder / m["tire_file"]).is_file(), m["tire_file"]
        assert facts["certified range (cm)"] == " / ".join(fmt(x) for x in m["certified_range_cm"])
        assert facts["run"].startswith(m["run"] + " (")
        assert facts["evaluation"] == fmt(m["evaluation"])
    assert not o.problems, o.problems


def test_page_fmt_follows_its_rule(session, opened):
    """T.fmt, which formats every number of every page, against the rule written again here."""
    o = opened(session.folder("optimise-cubic-split"))
    assert o.ready, o.problems
    xs = [2.302310652806494, 12.68918174145363, 123400.0, 999999.6, 0.0012345, 1234567.0, 1e-5,
          -4.4806287569088e-09, -1.5, 10.0, 0.0, -0.00123456, 1234.5, 0.5, 2.5e-4, -3.2e7, 1e21]
    got = o.page.evaluate("xs => xs.map(x => tirelab.fmt(x))", xs)
    assert got == [fmt(x) for x in xs]


@pytest.mark.parametrize("name", MULTI_OBJECTIVE[:1])
def test_brushing_an_axis_keeps_the_designs_inside_its_range(name, session, opened):
    """A range brushed on the first parallel axis (the first design variable) keeps exactly the
    plotted evaluations whose value lies in it, counted here from the journal and the study's
    bounds, not from the page's document."""
    folder = session.folder(name)
    res = results(folder)
    run = res["runs"][0]
    lo, hi = run["variables"][0]["lo"], run["variables"][0]["hi"]
    entries = [e for e in journal(folder / run["journal"]) if e.get("objective") is not None]
    values = sorted(lo + e["projected"][0] * (hi - lo) for e in entries)

    def boundary(q: float) -> float:
        # The page holds 4 significant digits of a value: an end of the range sits in a gap
        # between two evaluations wider than that rounding, so that both sides count alike.
        k = int(q * len(values))
        for j in range(k, len(values) - 1):
            if values[j + 1] - values[j] > 2e-3 * abs(values[j + 1]):
                return 0.5 * (values[j] + values[j + 1])
        pytest.fail("no gap in the first variable's values to brush at")

    a, b = boundary(0.25), boundary(0.6)
    inside = [v for v in values if a <= v <= b]
    o = opened(folder)
    assert o.ready and not o.problems, o.problems
    draw_all(o.page)
    assert o.page.locator("#parallel-run").input_value() == run["name"]
    count = o.page.evaluate("""([a, b]) => { const c = tirelab.charts.parallel;
        const ax = c.getModel().getComponent('parallelAxis', 0);
        c.dispatchAction({ type: 'axisAreaSelect', parallelAxisId: ax.id, intervals: [[a, b]] });
        return tirelab.brushed.length; }""", [a, b])
    assert count == len(inside), (count, len(inside))
    text = o.page.locator("#brushed-count").inner_text()
    assert text.startswith(f"{len(inside)} of {len(entries)} designs"), text
    assert 0 < len(inside) < len(entries)


def test_ten_thousand_evaluations_draw_every_point(session, opened, timing_log):
    """tests/browser/ten-thousand.toml (10 000 NSGA-II evaluations): every evaluation is plotted
    and on the parallel coordinates. The time from navigation to drawn is printed, not asserted
    (the hang guard aside): it is a measurement, reported with the machine it ran on."""
    out = session.tmp / "ten-thousand"
    t0 = time.perf_counter()
    session.run("study", str(Path(__file__).with_name("ten-thousand.toml")), "--out", str(out), "--quiet")
    timing_log["folders"]["ten-thousand"] = time.perf_counter() - t0
    run = results(out)["runs"][0]
    feasible, infeasible = plotted(journal(out / run["journal"]))
    assert len(feasible) + len(infeasible) == 10_000
    o = opened(out)
    assert o.ready and not o.problems, o.problems
    timing_log["render"]["ten-thousand"] = o.seconds
    t1 = time.perf_counter()
    draw_all(o.page)
    timing_log["render"]["ten-thousand, every chart"] = o.seconds + time.perf_counter() - t1
    got = series_by_id(charts(o.page)["evaluations"])
    assert got[f"{run['name']}:feasible"] == len(feasible)
    assert got[f"{run['name']}:infeasible"] == len(infeasible)
    par = charts(o.page)["parallel"]["series"]
    assert sum(s["n"] for s in par) == 10_000
