"""What ``armrank analyze`` of a paper preset loads and does at start-up (issue 25: <= 1.5x ``import numpy, sympy``).

Each guard runs the command in a subprocess and reads its ``sys.modules`` at exit, so it fails when a module
that a preset never needs comes back into the start-up path; the equivalences check that the faster forms give
the same numbers bit for bit (the reports' bytes must not change).
"""

from __future__ import annotations

import gc
import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import REPO

# Loaded by `armrank analyze scara` before this issue, never needed by it: the URDF and MJCF readers (and XML) to
# tell a preset name from a robot file, the PDF writer's modules (logging) for `report --help`'s list of formats,
# numpy.ma for np.unique's first call.
NOT_FOR_A_PRESET = ("armrank.core.arms.mjcf", "armrank.core.arms.urdf", "armrank.core.arms.urdf_xml", "xml.etree.ElementTree",
                    "armrank.reports.render", "armrank.reports.pdf", "logging", "numpy.ma", "scipy")

PROBE = """
import atexit, gc, sys
def report():
    mods = sorted(m for m in {mods!r} if m in sys.modules)
    sys.__stderr__.write("MODULES " + ",".join(mods) + " GC " + ",".join(str(s["collections"]) for s in gc.get_stats()) + "\\n")
atexit.register(report)
sys.argv = ["armrank", *{args!r}]
from armrank.cli.main import main
main()
"""


def _probe(*args: str) -> tuple[list[str], list[int], str]:
    code = PROBE.format(mods=NOT_FOR_A_PRESET, args=list(args))
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, timeout=300,
                       env={"PYTHONSAFEPATH": "1", "PATH": "/usr/bin:/bin", "HOME": "/tmp", "ARMRANK_CACHE_DIR": ""})
    assert r.returncode == 0, r.stderr
    line = next(x for x in r.stderr.splitlines() if x.startswith("MODULES "))
    mods, gcs = line[len("MODULES "):].split(" GC ")
    return [m for m in mods.split(",") if m], [int(c) for c in gcs.split(",")], r.stdout


@pytest.mark.parametrize("args", [("analyze", "scara"), ("analyze", "two-link", "--format", "json")])
def test_a_paper_preset_loads_no_robot_reader_pdf_writer_or_numpy_ma(args):
    loaded, _, out = _probe(*args)
    assert loaded == [], f"armrank {' '.join(args)} loaded {loaded}"
    assert "controllab" in out  # it did run the analysis


def test_no_garbage_collection_while_the_libraries_load():
    """cli/collector.py: the young generation is not collected during start-up (default: ~190 collections for
    scara), and the defaults come back for the techniques, which do collect."""
    _, gcs, _ = _probe("analyze", "scara")
    assert 0 < gcs[0] < 100, gcs


def test_the_collector_settles_back_to_the_thresholds_it_found():
    from armrank.cli import collector

    before = gc.get_threshold()
    collector.starting()
    assert gc.get_threshold()[0] == collector.START_THRESHOLD and gc.get_threshold()[1:] == before[1:]
    seen = []
    cb = collector.settling(lambda k, total, text: seen.append((k, gc.get_threshold()[0])), 3)
    cb(0, 4, "deriving")
    cb(3, 4, "running")
    assert seen == [(0, collector.START_THRESHOLD), (3, before[0])] and gc.get_threshold() == before
    collector.settle()  # a second settle changes nothing
    assert gc.get_threshold() == before
    gc.unfreeze()


def test_report_help_names_every_format():
    """`report -o`'s help is filled in when shown (cli/main.py _FormatsHelp), with the formats of reports/render.py."""
    from click.testing import CliRunner

    from armrank.cli.main import cli
    from armrank.reports.render import FORMATS

    out = CliRunner().invoke(cli, ["report", "--help"], terminal_width=200).output
    assert "the format comes from the suffix: " + " ".join(FORMATS) + " (repeat -o" in out and "{formats}" not in out


def test_distinct_is_np_unique_bit_for_bit():
    """distance._distinct against np.unique: sorted, duplicates dropped, of 0.0 and -0.0 the first one given."""
    from armrank.core.linear.distance import _distinct

    rng = np.random.default_rng(3)
    for _ in range(3000):
        k = int(rng.integers(0, 25))
        z = np.round(rng.standard_normal(k), int(rng.integers(0, 3))) + 1j * np.round(np.abs(rng.standard_normal(k)), 1)
        if rng.random() < 0.5:
            z = np.concatenate([z, z[: k // 2], rng.choice([0.0, -0.0], size=3) + 1j * rng.choice([0.0, -0.0, 1.0])])
            rng.shuffle(z)
        a, b = np.unique(z), _distinct(z)
        assert a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    nan = np.array([1.0, np.nan, 1.0, np.nan + 1j], complex)
    assert np.unique(nan).tobytes() == _distinct(nan).tobytes()


def test_probing_all_techniques_together_gives_each_ones_perturbation():
    """analysis.analyze probes the techniques together (inputs.perturbations): the same numbers as one at a time."""
    from armrank.core.analysis.pipeline import build, choose_io, choose_point
    from armrank.core.analysis.request import Request
    from armrank.core.linear import inputs
    from armrank.core.linear.registry import REGISTRY

    request = Request.parse("planar-chain", n=3, at="q=0.1,0.2,0.3")
    arm = build(request)
    io = choose_io(request, arm)
    point = choose_point(request, arm.model, io)
    probed = [(t.run, t.run(arm.model, point, io)) for t in REGISTRY]
    together = inputs.perturbations(probed, arm.model, point, io)
    alone = [inputs.perturbation(run, arm.model, point, io, r) for run, r in probed]
    assert together == alone and all(p.inexact for p in together)
    assert {"q1", "m1", "l1"} <= set(together[0].inexact)


def test_json_of_a_preset_is_unchanged_by_the_start_up_work():
    """The canonical JSON of two-link through the command (collector, lazy imports) equals the in-process one."""
    from armrank.core.analysis.pipeline import build_analysis
    from armrank.reports.canonical import analysis_json

    _, _, out = _probe("analyze", "two-link", "--format", "json")
    assert json.loads(out) == json.loads(analysis_json(build_analysis("two-link")))
    assert out == analysis_json(build_analysis("two-link"))


def test_a_refused_input_leaves_the_collector_as_it_found_it():
    """An ``analyze`` whose input is refused before the techniques ran (in process: CliRunner, a notebook) gives
    the thresholds back: it left the young generation at a million for the rest of the process (a later test saw
    1,000,000 as the 'default')."""
    from click.testing import CliRunner

    from armrank.cli.main import cli

    before = gc.get_threshold()
    r = CliRunner().invoke(cli, ["analyze", "two-link", "--at", "q=0,,0"])
    assert r.exit_code == 2 and "coordinate 2 is empty" in r.output, r.output
    assert gc.get_threshold() == before
    r = CliRunner().invoke(cli, ["analyze", "two-link", "--at", "q=1,2,3"])
    assert r.exit_code == 2 and gc.get_threshold() == before
    gc.unfreeze()
