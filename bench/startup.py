"""Whole-process times, interleaved and repeated: the median of ``--runs`` runs of each command.

The machine is shared, so each round runs every command once, one after the other, and the ratio
is taken between medians of the same rounds.  Cases:

- ``analyze``: ``armrank analyze scara`` (table view) against ``python -c "import numpy, sympy"``
  (target <= 1.5x), warm (bytecode written by an untimed first round) and cold (no bytecode, empty disk cache);
- ``sweep2r``: ``armrank sweep <2R URDF> --over q1=-pi:pi:181 --over q2=-pi:pi:181 --technique
  reference --sensed ee --workers 1 -o sweep.json`` (the bench's 2R arm; target <= 5 s), beside
  the same sweep of the symbolic ``planar-chain --n 2`` preset;
- ``dh``: ``armrank analyze`` of bench/dh3_twisted.toml and bench/dh4_twisted.toml (twists of +-pi/2),
  ``--engine auto`` and ``--engine symbolic`` (target: any DH spec with n <= 4 in <= 5 s);
- ``report``: the five formats of ``make report`` in one call against one ``armrank report scara
  two-link -o paper.pdf`` (target <= 1.3x);
- ``chain``: ``armrank analyze planar-chain --n 6 --format json`` and ``--n 30`` against the whole process of
  sympy.physics.mechanics' KanesMethod deriving and linearizing the same 6-link chain (bench/peers.py; targets
  <= 0.35x and <= 0.6x), and the 6-link analysis with ``OPENBLAS_NUM_THREADS=2`` (OpenBLAS's own default on
  this machine: what the command did before it chose one thread).

``--load`` runs one ``nice -n 10`` busy loop per core beside the whole run (bench/load.py): a user's laptop
with a build or a browser open.

    python bench/startup.py [--case analyze|sweep2r|dh|report|chain|all] [--runs 7] [--load] [--md FILE]
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from load import busy, describe

BIN = os.path.dirname(sys.executable)
ARMRANK = os.path.join(BIN, "armrank")


CPU: dict[str, list[float]] = {}  # user + system seconds of each command's runs, beside the wall times

# The commands run as a user's do: with bytecode.  PYTHONDONTWRITEBYTECODE (set in some shells and CI images) would
# leave an editable checkout without any, and every run would compile armrank's ~70 modules again (0.2 s of a
# 0.75 s `armrank analyze scara`); the untimed first round writes them.  The cold rows of the analyze case say what
# a run without any bytecode costs.
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def timed(cmd: list[str], env: dict[str, str] | None = None) -> float:
    c = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=ENV if env is None else env)
    wall = time.perf_counter() - t
    d = resource.getrusage(resource.RUSAGE_CHILDREN)
    CPU.setdefault(" ".join(cmd), []).append(d.ru_utime + d.ru_stime - c.ru_utime - c.ru_stime)
    return wall


def rounds(cmds: dict[str, list[str]], runs: int) -> dict[str, list[float]]:
    """Every command once per round, ``runs`` rounds (plus one untimed round that warms the caches)."""
    for cmd in cmds.values():
        timed(cmd)
    out: dict[str, list[float]] = {k: [] for k in cmds}
    CPU.clear()
    for _ in range(runs):
        for k, cmd in cmds.items():
            out[k].append(timed(cmd))
    return out


def cpu_median(cmd: list[str]) -> float:
    return statistics.median(CPU[" ".join(cmd)])


def row(label: str, times: list[float], cmd: list[str]) -> str:
    return (f"| {label} | {statistics.median(times):.3f} | {min(times):.3f} | {max(times):.3f} | "
            f"{cpu_median(cmd):.3f} | {' '.join(f'{t:.2f}' for t in times)} |")


HEAD = ["| command | median wall (s) | best (s) | worst (s) | median CPU, user + sys (s) | runs, wall (s) |",
        "|---|---|---|---|---|---|"]


def analyze_case(runs: int, before: str | None = None) -> list[str]:
    """``before``: a checkout of an earlier commit whose ``armrank analyze scara`` runs in the same rounds (``PYTHONPATH``)."""
    cmds = {"armrank analyze scara": [ARMRANK, "analyze", "scara"],
            "python -c 'import numpy, sympy'": [sys.executable, "-c", "import numpy, sympy"]}
    old = {} if before is None else {"before: armrank analyze scara": ["env", f"PYTHONPATH={before}", sys.executable, "-m",
                                                                        "armrank", "analyze", "scara"]}
    t = rounds({**cmds, **old}, runs)
    a, b = (statistics.median(t[k]) for k in cmds)
    lines = HEAD + [row(f"`{k}`", v, {**cmds, **old}[k]) for k, v in t.items()]
    if before is not None:
        lines += ["", f"before / now (wall-time medians): {statistics.median(t['before: armrank analyze scara']) / b:.2f}x "
                      f"`import numpy, sympy` before, {a / b:.2f}x now"]
    ratio = a / b
    cpu = cpu_median(cmds["armrank analyze scara"]) / cpu_median(cmds["python -c 'import numpy, sympy'"])
    lines += ["", f"ratio of the wall-time medians: **{ratio:.2f}x** (target <= 1.5x: "
                  f"{'met' if ratio <= 1.5 else f'missed by {ratio - 1.5:.2f}x'}); of the CPU-time medians {cpu:.2f}x"]
    return lines + [""] + cold_case(cmds, min(runs, 3))


def cold_case(cmds: dict[str, list[str]], runs: int) -> list[str]:
    """The same commands on a fresh machine: no bytecode of any module (each run with an empty
    ``PYTHONPYCACHEPREFIX``: numpy, sympy and armrank compiled from source, as after ``pip install --no-compile``) and
    an empty armrank disk cache (``ARMRANK_CACHE_DIR``: the typeset equations of reports; ``analyze`` reads none).
    Interleaved like the warm rounds, without a warm-up."""
    out: dict[str, list[float]] = {k: [] for k in cmds}
    CPU.clear()
    for _ in range(runs):
        for k, cmd in cmds.items():
            with tempfile.TemporaryDirectory(prefix="armrank-cold-") as d:
                os.mkdir(os.path.join(d, "cache"))
                out[k].append(timed(cmd, {**ENV, "PYTHONPYCACHEPREFIX": os.path.join(d, "pyc"),
                                          "ARMRANK_CACHE_DIR": os.path.join(d, "cache")}))
    a, b = (statistics.median(v) for v in out.values())
    lines = ["Cold (first run on a fresh machine: no bytecode anywhere, empty disk cache):", ""]
    lines += HEAD + [row(f"`{k}`, cold", v, cmds[k]) for k, v in out.items()]
    lines += ["", f"cold ratio of the wall-time medians: **{a / b:.2f}x**"]
    return lines


def sweep_case(runs: int) -> list[str]:
    from armrank.core.arms.urdf import planar_chain_urdf

    d = tempfile.mkdtemp(prefix="armrank-bench-")
    urdf = os.path.join(d, "planar2r.urdf")
    with open(urdf, "w") as f:
        f.write(planar_chain_urdf(2))
    over = ["--over", "q1=-pi:pi:181", "--over", "q2=-pi:pi:181", "--technique", "reference", "--sensed", "ee", "--workers", "1"]
    cmds = {"armrank sweep planar2r.urdf (181 x 181)": [ARMRANK, "sweep", urdf, *over, "-o", os.path.join(d, "a.json")],
            "armrank sweep planar-chain --n 2 (181 x 181)": [ARMRANK, "sweep", "planar-chain", "--n", "2", *over,
                                                              "-o", os.path.join(d, "b.json")]}
    t = rounds(cmds, runs)
    lines = HEAD + [row(f"`{k}`", v, cmds[k]) for k, v in t.items()]
    m = statistics.median(next(iter(t.values())))
    lines += ["", f"URDF sweep, median: **{m:.2f} s** (target <= 5 s: {'met' if m <= 5 else f'missed by {m - 5:.2f} s'})"]
    return lines


def dh_case(runs: int) -> list[str]:
    here = os.path.dirname(os.path.abspath(__file__))
    cmds = {f"armrank analyze {name} --engine {engine}": [ARMRANK, "analyze", os.path.join(here, name), "--engine", engine]
            for name in ("dh3_twisted.toml", "dh4_twisted.toml") for engine in ("auto", "symbolic")}
    t = rounds(cmds, runs)
    lines = HEAD + [row(f"`{k}`", v, cmds[k]) for k, v in t.items()]
    worst = max(statistics.median(v) for v in t.values())
    lines += ["", f"slowest median: **{worst:.2f} s** (target <= 5 s: {'met' if worst <= 5 else f'missed by {worst - 5:.2f} s'})"]
    return lines


def report_case(runs: int) -> list[str]:
    d = tempfile.mkdtemp(prefix="armrank-bench-")
    five = [x for ext in ("json", "html", "md", "tex", "pdf") for x in ("-o", os.path.join(d, f"paper.{ext}"))]
    cmds = {"armrank report scara two-link -o paper.pdf": [ARMRANK, "report", "scara", "two-link", "-o", os.path.join(d, "one.pdf")],
            "armrank report scara two-link (make report: json, html, md, tex, pdf)": [ARMRANK, "report", "scara", "two-link", *five]}
    t = rounds(cmds, runs)
    one, all5 = (statistics.median(v) for v in t.values())
    lines = HEAD + [row(f"`{k}`", v, cmds[k]) for k, v in t.items()]
    ratio = all5 / one
    lines += ["", f"ratio of the wall-time medians: **{ratio:.2f}x** (target <= 1.3x: "
                  f"{'met' if ratio <= 1.3 else f'missed by {ratio - 1.3:.2f}x'})"]
    return lines


KANE6 = ("import sys; sys.path.insert(0, {here!r}); import peers; peers.{how}(6, absolute={absolute})")


def chain_case(runs: int, before: str | None = None) -> list[str]:
    """``before``: a checkout of an earlier commit, whose 6-link analysis runs beside (``PYTHONPATH``, the same
    interpreter), with the thread variables unset (what a user had) and with one thread."""
    here = os.path.dirname(os.path.abspath(__file__))
    peers = {(how, absolute): f"KanesMethod, 6-link chain, {'absolute' if absolute else 'relative'} angles, derive + "
             + ("linearize" if how == "kane" else "Jacobians of forcing_full at the point") + " (whole process)"
             for absolute in (False, True) for how in ("kane", "kane_jacobian")}
    issue = peers["kane", True]  # the formulation of issue 25's 3.95 s
    six = ["-m", "armrank", "analyze", "planar-chain", "--n", "6", "--format", "json"]
    old = {} if before is None else {
        "before, thread variables unset: armrank analyze planar-chain --n 6 --format json":
            ["env", "-u", "OPENBLAS_NUM_THREADS", "-u", "OMP_NUM_THREADS", "-u", "MKL_NUM_THREADS", f"PYTHONPATH={before}",
             sys.executable, *six],
        "before, OPENBLAS_NUM_THREADS=1: armrank analyze planar-chain --n 6 --format json":
            ["env", "OPENBLAS_NUM_THREADS=1", f"PYTHONPATH={before}", sys.executable, *six],
        "before, thread variables unset: armrank analyze planar-chain --n 30 --format json":
            ["env", "-u", "OPENBLAS_NUM_THREADS", "-u", "OMP_NUM_THREADS", "-u", "MKL_NUM_THREADS", f"PYTHONPATH={before}",
             sys.executable, *six[:-3], "30", "--format", "json"]}
    cmds = {**old, "armrank analyze planar-chain --n 6 --format json": [ARMRANK, "analyze", "planar-chain", "--n", "6", "--format", "json"],
            "armrank analyze planar-chain --n 30 --format json": [ARMRANK, "analyze", "planar-chain", "--n", "30", "--format", "json"],
            "OPENBLAS_NUM_THREADS=2 armrank analyze planar-chain --n 6 --format json":
                ["env", "OPENBLAS_NUM_THREADS=2", ARMRANK, "analyze", "planar-chain", "--n", "6", "--format", "json"],
            **{name: [sys.executable, "-c", KANE6.format(here=here, how=how, absolute=absolute)]
               for (how, absolute), name in peers.items()}}
    cmds = {k: (["env", "-u", "OPENBLAS_NUM_THREADS", "-u", "OMP_NUM_THREADS", "-u", "MKL_NUM_THREADS", *v]
                if v[0] == ARMRANK else v) for k, v in cmds.items()}  # the command's own choice: nothing set
    t = rounds(cmds, runs)
    med = {k: statistics.median(v) for k, v in t.items()}
    lines = HEAD + [row(f"`{k}`" if k not in peers.values() else k, v, cmds[k]) for k, v in t.items()]
    fastest = min(peers.values(), key=med.__getitem__)
    for n, target in ((6, 0.35), (30, 0.6)):
        for peer, what in ((issue, "the issue's formulation: absolute angles, km.linearize"), (fastest, "the fastest")):
            mine = f"armrank analyze planar-chain --n {n} --format json"
            r = med[mine] / med[peer]
            cpu = cpu_median(cmds[mine]) / cpu_median(cmds[peer])  # far steadier than the wall time on a loaded machine
            lines.append(f"\n`--n {n}` / KanesMethod (n = 6, {what}): **{r:.2f}x** (target <= {target}x: "
                         f"{'met' if r <= target else f'missed by {r / target:.2f}x'}); of the CPU-time medians {cpu:.2f}x")
    two = med["OPENBLAS_NUM_THREADS=2 armrank analyze planar-chain --n 6 --format json"]
    lines.append(f"\ntwo BLAS threads / one: {two / med['armrank analyze planar-chain --n 6 --format json']:.2f}x")
    return lines


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="all", choices=["analyze", "sweep2r", "dh", "report", "chain", "all"])
    ap.add_argument("--load", action="store_true", help="one nice -n 10 busy loop per core beside the run (bench/load.py)")
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument("--md", default=None, help="write the tables to this markdown file")
    ap.add_argument("--before", default=None, help="analyze, chain: a checkout of an earlier commit to time beside (PYTHONPATH)")
    a = ap.parse_args(argv)
    with busy(None if a.load else 0) as loops:
        lines = _cases(a)
        lines.append(describe(loops))
    text = "\n".join(lines) + "\n"
    print(text)
    if a.md:
        with open(a.md, "w") as f:
            f.write(text)


def _cases(a) -> list[str]:
    lines = [f"machine: {platform.machine()}, {os.cpu_count()} cores (shared), Python {platform.python_version()}, "
             f"load average {os.getloadavg()[0]:.2f} at the start; median of {a.runs} interleaved runs", ""]
    if a.case in ("analyze", "all"):
        lines += ["### Start-up", ""] + analyze_case(a.runs, a.before) + [""]
    if a.case in ("sweep2r", "all"):
        lines += ["### The 181 x 181 2R sweep, whole process, one worker", ""] + sweep_case(a.runs) + [""]
    if a.case in ("dh", "all"):
        lines += ["### DH arms with twists of +-pi/2, whole `analyze`", ""] + dh_case(a.runs) + [""]
    if a.case in ("report", "all"):
        lines += ["### `make report` (one call, five formats) against one PDF", ""] + report_case(a.runs) + [""]
    if a.case in ("chain", "all"):
        lines += ["### Planar chains against KanesMethod, whole process", ""] + chain_case(a.runs, a.before) + [""]
    lines.append(f"load average {os.getloadavg()[0]:.2f} at the end")
    return lines


if __name__ == "__main__":
    sys.exit(main())
