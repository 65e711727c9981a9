"""Benchmark of limit-cycle continuation: one whole branch, Hopf point to 60 m/s, one core.

Cases of issue 12 (targets: 2DOF SCC 0 kN < 10 s, 3DOF DCC 18 kN < 60 s) and the other
paper cases on request; after one warm-up run (numba's compiled kernels load from cache),
``--repeat`` runs per case; prints the median, min and max wall time, the number of
cycles on the branch and the wall time per cycle. Run:
``source .ci/env && python bench/bench_continuation.py``.
"""

from __future__ import annotations

import argparse
import statistics
import time

from hunting_ros.analysis.continuation import continue_case, summarise
from hunting_ros.model import load_config

CASES = {"2dof-scc-0kN": ("2dof", "scc", 0.0, 10.0),
         "3dof-dcc-18kN": ("3dof", "dcc", 18000.0, 60.0)}
MORE = {"2dof-dcc-120kN": ("2dof", "dcc", 120000.0, None),
        "3dof-scc-18kN": ("3dof", "scc", 18000.0, None)}


def one(model: str, contact: str, load: float, speed_max: float) -> tuple[float, int, dict]:
    config = load_config(model=model, contact=contact, axle_load=load,
                         track_irregularity="none")
    start = time.perf_counter()
    branches = continue_case(config, 30.0, speed_max)
    wall = time.perf_counter() - start
    return wall, sum(len(b.points) for b in branches), summarise(branches)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--speed-max", type=float, default=60.0)
    parser.add_argument("--all", action="store_true", help="also 2dof DCC 120 kN, 3dof SCC 18 kN")
    args = parser.parse_args()
    cases = {**CASES, **(MORE if args.all else {})}
    one("2dof", "scc", 0.0, 47.0)  # warm-up: load the compiled kernels
    print(f"{'case':16} {'median s':>9} {'min':>7} {'max':>7} {'target':>7} {'cycles':>7} "
          f"{'ms/cycle':>9}  Hopf -> flange onset [m/s]")
    for name, (model, contact, load, target) in cases.items():
        runs = [one(model, contact, load, args.speed_max) for _ in range(args.repeat)]
        walls = [r[0] for r in runs]
        median = statistics.median(walls)
        cycles, summary = runs[0][1], runs[0][2]
        verdict = "-" if target is None else f"<{target:g}"
        print(f"{name:16} {median:9.2f} {min(walls):7.2f} {max(walls):7.2f} {verdict:>7} "
              f"{cycles:7d} {1000 * median / cycles:9.1f}  {summary['hopf_speed']} -> "
              f"{summary['flange_onset_speed']}"
              + ("" if target is None or median < target else "  TARGET MISSED"))


if __name__ == "__main__":
    main()
