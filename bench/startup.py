"""Whole-process times, interleaved and repeated: the median of ``--runs`` runs of each command.

The machine is shared, so each round runs every command once, one after the other, and the ratio
is taken between medians of the same rounds.  Cases:

- ``analyze``: ``armrank analyze scara`` (table view) against ``python -c "import numpy, sympy"``
  (target <= 1.5x);
- ``sweep2r``: ``armrank sweep <2R URDF> --over q1=-pi:pi:181 --over q2=-pi:pi:181 --technique
  reference --sensed ee --workers 1 -o sweep.json`` (the bench's 2R arm; target <= 5 s), beside
  the same sweep of the symbolic ``planar-chain --n 2`` preset;
- ``dh``: ``armrank analyze`` of bench/dh3_twisted.toml and bench/dh4_twisted.toml (twists of +-pi/2),
  ``--engine auto`` and ``--engine symbolic`` (target: any DH spec with n <= 4 in <= 5 s);
- ``report``: the five formats of ``make report`` in one call against one ``armrank report scara
  two-link -o paper.pdf`` (target <= 1.3x).

    python bench/startup.py [--case analyze|sweep2r|dh|report|all] [--runs 7] [--md bench/results/startup.md]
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

BIN = os.path.dirname(sys.executable)
ARMRANK = os.path.join(BIN, "armrank")


CPU: dict[str, list[float]] = {}  # user + system seconds of each command's runs, beside the wall times


def timed(cmd: list[str]) -> float:
    c = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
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


def analyze_case(runs: int) -> list[str]:
    cmds = {"armrank analyze scara": [ARMRANK, "analyze", "scara"],
            "python -c 'import numpy, sympy'": [sys.executable, "-c", "import numpy, sympy"]}
    t = rounds(cmds, runs)
    a, b = (statistics.median(v) for v in t.values())
    lines = HEAD + [row(f"`{k}`", v, cmds[k]) for k, v in t.items()]
    ratio = a / b
    cpu = cpu_median(cmds["armrank analyze scara"]) / cpu_median(cmds["python -c 'import numpy, sympy'"])
    lines += ["", f"ratio of the wall-time medians: **{ratio:.2f}x** (target <= 1.5x: "
                  f"{'met' if ratio <= 1.5 else f'missed by {ratio - 1.5:.2f}x'}); of the CPU-time medians {cpu:.2f}x"]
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


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="all", choices=["analyze", "sweep2r", "dh", "report", "all"])
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument("--md", default=None, help="write the tables to this markdown file")
    a = ap.parse_args(argv)
    lines = [f"machine: {platform.machine()}, {os.cpu_count()} cores (shared), Python {platform.python_version()}, "
             f"load average {os.getloadavg()[0]:.2f} at the start; median of {a.runs} interleaved runs", ""]
    if a.case in ("analyze", "all"):
        lines += ["### Start-up", ""] + analyze_case(a.runs) + [""]
    if a.case in ("sweep2r", "all"):
        lines += ["### The 181 x 181 2R sweep, whole process, one worker", ""] + sweep_case(a.runs) + [""]
    if a.case in ("dh", "all"):
        lines += ["### DH arms with twists of +-pi/2, whole `analyze`", ""] + dh_case(a.runs) + [""]
    if a.case in ("report", "all"):
        lines += ["### `make report` (one call, five formats) against one PDF", ""] + report_case(a.runs) + [""]
    lines.append(f"load average {os.getloadavg()[0]:.2f} at the end")
    text = "\n".join(lines) + "\n"
    print(text)
    if a.md:
        with open(a.md, "w") as f:
            f.write(text)


if __name__ == "__main__":
    sys.exit(main())
