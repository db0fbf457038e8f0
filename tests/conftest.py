import os
import subprocess
import sys

import pytest

os.environ.pop("NO_COLOR", None)
os.environ.pop("TEXTUAL_THEME", None)
os.environ.setdefault("ARMRANK_CACHE_DIR", "")  # no on-disk equation cache: tests typeset afresh (tests/test_engine.py tests it)

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run_cli(*args: str, cwd: str | None = None, env: dict | None = None, timeout: float = 300) -> subprocess.CompletedProcess:
    """Run ``armrank`` as a user would, in a subprocess."""
    e = dict(os.environ)
    e["PYTHONSAFEPATH"] = "1"
    if env:
        e.update(env)
    return subprocess.run(
        [sys.executable, "-c", "from armrank.cli.main import main; main()", *args],
        capture_output=True, text=True, cwd=cwd or REPO, env=e, timeout=timeout,
    )


@pytest.fixture(scope="session")
def paper():
    """Analyses of the paper's two arms at the origin, by the one path the command line takes."""
    from armrank.core.analysis.pipeline import Request, analyze_request

    return {name: analyze_request(Request(name)) for name in ("scara", "two-link")}


@pytest.fixture(scope="session")
def pendubot_placement():
    """``armrank placement pendubot`` at the origin, once per session (the golden report and the oracle test)."""
    from armrank.core.analysis.placement import placement

    return placement("pendubot")


_HAO: dict = {}


def hao_model(n: int, **params: float):
    """The verbatim eq. (9) chain, built once per n for the whole session (kernels shared by with_params)."""
    from armrank.core.arms.paper_models import hao

    if n not in _HAO:
        _HAO[n] = hao(n)
    return _HAO[n].with_params(params) if params else _HAO[n]


def pytest_collection_modifyitems(config, items):
    """A test that compares an SVG snapshot (the ``snap_compare`` fixture) is marked ``snapshot``: snapshots are
    of one Textual release (the test extra's), so ``make test-textual-range`` deselects them."""
    for item in items:
        if "snap_compare" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.snapshot)
