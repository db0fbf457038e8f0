"""Sweep throughput: points per second for 1 and 2 local workers and a Dask cluster.

The arm is the planar 2R chain (identical uniform rods, vertical plane) read from URDF, with the
end effector measured; the grid is q1 x q2.  The Dask run starts a ``distributed.LocalCluster``
with two single-threaded worker processes on loopback (skipped when dask is not installed).

    python bench/sweep.py [--grid 41] [--technique all|reference] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # one BLAS thread per process (2 cores)
os.environ.setdefault("OMP_NUM_THREADS", "1")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", type=int, default=41, help="points per axis")
    ap.add_argument("--technique", default="all", choices=["all", "reference"])
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)

    from armrank.core.analysis.request import Request
    from armrank.core.arms.urdf import planar_chain_urdf
    from armrank.core.sweep.grid import TECHNIQUE_IDS, SweepOptions
    from armrank.core.sweep.run import run_sweep

    path = os.path.join(tempfile.mkdtemp(prefix="armrank-bench-"), "planar2r.urdf")
    with open(path, "w") as f:
        f.write(planar_chain_urdf(2))
    recipe = Request(path, sensed="ee")
    overs = [f"q1=-pi:pi:{a.grid}", f"q2=-pi:pi:{a.grid}"]
    techs = TECHNIQUE_IDS if a.technique == "all" else ("reference",)
    opts = SweepOptions(techniques=techs)
    total = a.grid * a.grid
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"load average {os.getloadavg()[0]:.2f}; grid {a.grid} x {a.grid} = {total} points, techniques: {', '.join(techs)}")
    print("| engine | start-up (s) | wall time (s) | points per second | points per second after start-up |")
    print("|---|---|---|---|---|")
    rows = []
    tiny = ["q1=0,1"]

    def timed(fn):
        t = time.perf_counter()
        res = fn()
        return res, time.perf_counter() - t

    def record(label, fn, startup):
        """``startup``: wall time of a 2-point sweep on the same engine (spawn, import, model build);
        a process pool pays it on every run, a Dask cluster's workers once (they keep the model)."""
        res, dt = timed(fn)
        assert res.done == total
        warm = dt - startup if "pool" in label else dt
        rows.append({"engine": label, "startup_seconds": startup, "seconds": dt, "points_per_second": total / dt,
                     "points_per_second_after_startup": total / warm if warm > 0 else None})
        print(f"| {label} | {startup:.1f} | {dt:.1f} | {total / dt:.0f} | {total / warm:.0f} |", flush=True)
        return res

    _, build = timed(lambda: run_sweep(recipe, tiny, opts))  # import and build once in this process
    ref = record("in-process (1 worker)", lambda: run_sweep(recipe, overs, opts, workers=1), 0.0)
    _, spawn = timed(lambda: run_sweep(recipe, tiny, opts, workers=2))
    record("local process pool, 2 workers", lambda: run_sweep(recipe, overs, opts, workers=2), spawn)
    try:
        import distributed
    except ImportError:
        print("| Dask | - | dask/distributed not installed |")
    else:
        with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                      dashboard_address=None) as cluster, distributed.Client(cluster) as client:
            client.run(lambda: None)  # workers up
            _, first = timed(lambda: run_sweep(recipe, ["q1=0:1:8"], opts, scheduler=cluster.scheduler_address, chunk=1))
            res = record("Dask LocalCluster, 2 worker processes (tcp loopback)",
                         lambda: run_sweep(recipe, overs, opts, scheduler=cluster.scheduler_address), first)
        assert [p.techniques for p in res.points] == [p.techniques for p in ref.points]
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"machine": platform.platform(), "cores": os.cpu_count(), "load_average": os.getloadavg()[0],
                       "grid": a.grid, "techniques": list(techs), "build_seconds": build, "rows": rows}, f, indent=2)


if __name__ == "__main__":
    sys.exit(main())
