"""The same bytes on every machine: every golden report, and the README's CI recipe, under other numerical kernels.

A change of CPU changes the BLAS kernels (OpenBLAS picks one per CPU), numpy's SIMD loops and the thread count;
on one x86 machine ``OPENBLAS_CORETYPE``, ``NPY_DISABLE_CPU_FEATURES`` and ``OPENBLAS_NUM_THREADS`` stand in
for another machine.  Before reports/precision.py, ``details.distance.s`` (a Nelder-Mead minimiser) moved in
its 4th-5th digit under them and a neglected round-off coupling in its 8th.  Each setting runs in fresh
processes (the variables are read when the libraries load): ``tests/golden/make_golden.py`` into a tmp dir,
compared byte for byte with the committed goldens, then the README recipe (``armrank report scara two-link
-o new.json``; ``armrank diff tests/golden/paper.json new.json`` exits 0 with "no change").  Two settings run at
a time (2 cores); only settings this machine can run are tried (a kernel for a CPU feature it lacks dies of
SIGILL, numpy refuses to disable a feature that is not dispatched), found by a short trial process.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
GOLDEN = REPO / "tests" / "golden"
FILES = sorted(p.name for p in GOLDEN.iterdir() if p.suffix in (".json", ".html", ".md", ".tex"))
CORETYPES = ("Haswell", "SkylakeX", "Zen", "Sandybridge", "Prescott")
# the features; numpy >= 2.4 dispatches them as the groups X86_V3 (AVX2, FMA3) and X86_V4 (AVX512)
NPY_FEATURES = ("AVX512F", "AVX512_SKX", "AVX2", "FMA3", "X86_V4", "X86_V3")
KERNEL_VARS = ("OPENBLAS_CORETYPE", "NPY_DISABLE_CPU_FEATURES", "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")

TRIAL = r"""
import ctypes, glob, os, numpy as np, scipy.linalg
a = np.random.default_rng(0).random((64, 64))
np.linalg.svd(a + 1j * a); scipy.linalg.qr(a); a @ a  # every kernel the reports use: a SIGILL kills the trial
core = "?"
for lib in glob.glob(os.path.join(os.path.dirname(os.path.dirname(np.__file__)), "numpy.libs", "*openblas*")):
    for name in ("scipy_openblas_get_corename64_", "scipy_openblas_get_corename", "openblas_get_corename"):
        f = getattr(ctypes.CDLL(lib), name, None)
        if f is not None:
            f.restype = ctypes.c_char_p
            core = f().decode()
            break
print(core)
"""


def template_env(**extra: str) -> dict:
    e = {k: v for k, v in os.environ.items() if k not in KERNEL_VARS}
    e.update(PYTHONSAFEPATH="1", ARMRANK_CACHE_DIR="", OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    e.update(extra)
    return e


def _trial(**extra: str) -> str | None:
    """The OpenBLAS core a fresh process runs under ``extra`` (None: it could not run)."""
    r = subprocess.run([sys.executable, "-W", "error::ImportWarning", "-c", TRIAL], env=template_env(**extra),
                       capture_output=True, text=True, timeout=120)
    return r.stdout.strip() if r.returncode == 0 else None


def _npy_features() -> str | None:
    """The issue's SIMD features that this numpy dispatches and this CPU has (numpy refuses others)."""
    code = ("from numpy._core._multiarray_umath import __cpu_dispatch__ as d, __cpu_features__ as f; "
            f"print(' '.join(x for x in {NPY_FEATURES!r} if x in d and f.get(x)))")
    r = subprocess.run([sys.executable, "-c", code], env=template_env(), capture_output=True, text=True, timeout=120)
    return r.stdout.strip() or None if r.returncode == 0 else None


def settings() -> tuple[list[tuple[str, dict]], list[str]]:
    """The kernel settings to run (name, variables) and the ones skipped, with why."""
    run: list[tuple[str, dict]] = []
    skipped: list[str] = []
    default = _trial()
    cores = {default}
    for ct in CORETYPES:
        core = _trial(OPENBLAS_CORETYPE=ct)
        if core is None:
            skipped.append(f"OPENBLAS_CORETYPE={ct}: a process cannot run it on this CPU")
        elif core in cores and core.lower() != ct.lower():
            skipped.append(f"OPENBLAS_CORETYPE={ct}: this build runs it as {core}, already covered")
        else:
            cores.add(core)
            run.append((f"coretype-{ct}({core})", {"OPENBLAS_CORETYPE": ct}))
    feats = _npy_features()
    if feats and _trial(NPY_DISABLE_CPU_FEATURES=feats) is not None:
        run.append((f"npy-disable-{feats.replace(' ', '+')}", {"NPY_DISABLE_CPU_FEATURES": feats}))
    else:
        skipped.append(f"NPY_DISABLE_CPU_FEATURES: none of {' '.join(NPY_FEATURES)} is dispatched on this CPU")
    run += [("threads-1", {"OPENBLAS_NUM_THREADS": "1"}), ("threads-2", {"OPENBLAS_NUM_THREADS": "2", "OMP_NUM_THREADS": "2"})]
    return run, skipped


def _cli(*args: str, env: dict, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", "from armrank.cli.main import main; main()", *args],
                          capture_output=True, text=True, cwd=cwd, env=env, timeout=300)


def run_setting(name: str, extra: dict, tmp: Path) -> list[str]:
    """Regenerate every golden and run the README recipe under one setting; the problems found."""
    out = tmp / name
    out.mkdir()
    env = template_env(**extra)
    problems = []
    r = subprocess.run([sys.executable, str(GOLDEN / "make_golden.py"), str(out)], env=env, capture_output=True,
                       text=True, timeout=300, cwd=tmp)
    if r.returncode != 0:
        return [f"{name}: make_golden.py failed: {r.stderr[-2000:]}"]
    problems += [f"{name}: {f} differs from tests/golden/{f}" for f in FILES
                 if (out / f).read_bytes() != (GOLDEN / f).read_bytes()]
    made = _cli("report", "scara", "two-link", "-o", "new.json", env=env, cwd=out)
    if made.returncode != 0:
        return problems + [f"{name}: armrank report failed: {made.stderr[-2000:]}"]
    diff = _cli("diff", str(GOLDEN / "paper.json"), "new.json", env=env, cwd=out)
    if diff.returncode != 0 or "no change" not in diff.stdout:
        problems.append(f"{name}: the README recipe's diff exits {diff.returncode}: {diff.stdout[-3000:]}{diff.stderr[-1000:]}")
    if (out / "new.json").read_bytes() != (GOLDEN / "paper.json").read_bytes():
        problems.append(f"{name}: the README recipe's new.json is not the golden paper.json byte for byte")
    return problems


@pytest.mark.slow
def test_goldens_and_the_ci_recipe_are_the_same_bytes_under_every_kernel(tmp_path, capsys):
    start = time.monotonic()
    run, skipped = settings()
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(lambda s: run_setting(s[0], s[1], tmp_path), run))
    problems = [p for r in results for p in r]
    with capsys.disabled():
        print(f"\nkernel settings run: {', '.join(n for n, _ in run)}; skipped: {'; '.join(skipped) or 'none'}; "
              f"{time.monotonic() - start:.0f} s")
    assert len(run) >= 4, f"too few kernel settings could run: {run} (skipped: {skipped})"
    assert not problems, "\n".join(problems)
