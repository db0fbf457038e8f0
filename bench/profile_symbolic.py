"""cProfile of armrank's symbolic path on the planar chain (derive + full analysis), top lines.

    python bench/profile_symbolic.py [--n 6] [--lines 25]
"""

from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import time


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=6)
    ap.add_argument("--lines", type=int, default=25)
    a = ap.parse_args()
    from armrank.core.analysis.analyze import analyze
    from armrank.core.arms.targets import load_model
    from armrank.core.model.numeric import planar_chain

    analyze(planar_chain(2))  # imports outside the profile
    pr = cProfile.Profile()
    t0 = time.perf_counter()
    pr.enable()
    m = load_model("planar-chain", a.n, engine="symbolic")
    analyze(m)
    pr.disable()
    print(f"planar chain n = {a.n}, symbolic: {time.perf_counter() - t0:.2f} s under cProfile")
    s = io.StringIO()
    pstats.Stats(pr, stream=s).sort_stats("cumulative").print_stats(a.lines)
    print("\n".join(line for line in s.getvalue().splitlines() if line.strip()))


if __name__ == "__main__":
    main()
