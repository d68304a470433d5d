"""The browser tests' timing log: how long each results folder took to make and each page took to
draw, printed at the end of the run (pytest -q captures what a passing test prints)."""

import pytest

TIMES = pytest.StashKey[dict]()


def _log(config) -> dict:
    if TIMES not in config.stash:
        config.stash[TIMES] = {"folders": {}, "render": {}, "warnings": {}}
    return config.stash[TIMES]


@pytest.fixture(scope="session")
def timing_log(pytestconfig) -> dict:
    """{"folders": {name: seconds}, "render": {name: seconds}, "warnings": {name: [text]}}."""
    return _log(pytestconfig)


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    log = _log(config)
    if log["folders"]:
        terminalreporter.section("results folders (tirelab, two at a time)")
        for name, s in log["folders"].items():
            terminalreporter.write_line(f"{name:32} {s:7.2f} s")
    if log["render"]:
        terminalreporter.section("render time (goto to tirelab.ready)")
        for name, s in log["render"].items():
            terminalreporter.write_line(f"{name:32} {s:7.2f} s")
    if log.get("screenshots"):
        terminalreporter.write_line(f"screenshots in {log['screenshots']}")
    if log["warnings"]:
        terminalreporter.section("console warnings (not failures)")
        for name, lines in log["warnings"].items():
            for line in lines:
                terminalreporter.write_line(f"{name}: {line}")
