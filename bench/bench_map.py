"""Benchmark of stability maps: a 20 x 16 linear map (lam x axle_load, 3DOF DCC) and a
10 x 8 nonlinear map (one-run ramp) on ``--jobs`` processes (default 2), no cache; prints
the wall times and the trends a railway engineer expects to see (critical speed falling
with conicity; with the axle load only under DCC). Run:
``source .ci/env && python bench/bench_map.py``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from hunting_ros.analysis.maps import parse_axis, stability_map
from hunting_ros.model import load_config


def timed(**kwargs):
    start = time.perf_counter()
    result = stability_map(load_config(track_irregularity="none"), cache=None, **kwargs)
    return time.perf_counter() - start, result


def trend(label: str, values: np.ndarray, axis: list) -> None:
    finite = np.isfinite(values)
    print(f"  {label}: " + ", ".join(f"{a:g} -> {v:.1f}" for a, v, ok in
                                     zip(axis, values, finite) if ok))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--skip-nonlinear", action="store_true")
    args = parser.parse_args()
    lam, load = parse_axis("lam=0.02:0.40:20"), parse_axis("axle_load=0:150000:16")
    wall, linear = timed(model="3dof", contact="dcc", axes=[lam, load], jobs=args.jobs)
    grid = linear.grid()
    print(f"linear map 20 x 16 (lam x axle_load), 3dof dcc, {args.jobs} processes: "
          f"{wall:.1f} s wall, {len(linear.points)} points, "
          f"{np.isfinite(grid).sum()} with a critical speed")
    trend("V_cr [m/s] against lam at 0 kN", grid[:, 0], list(lam.values))
    trend("V_cr [m/s] against axle load [N] at lam = 0.04 (DCC)", grid[1, :],
          list(load.values))
    _, scc = timed(model="3dof", contact="scc", axes=[load], jobs=args.jobs)
    trend("V_cr [m/s] against axle load [N] at the nominal lam (SCC)", scc.grid(),
          list(load.values))
    if args.skip_nonlinear:
        return
    lam10, load8 = parse_axis("lam=0.03:0.30:10"), parse_axis("axle_load=0:140000:8")
    wall, nonlinear = timed(model="3dof", contact="dcc", axes=[lam10, load8], jobs=args.jobs,
                            nonlinear="ramp", speed_max=80.0)
    nl = nonlinear.grid("nonlinear")
    print(f"nonlinear map 10 x 8 (ramp, speed max 80 m/s), 3dof dcc, {args.jobs} processes: "
          f"{wall:.1f} s wall, {np.isfinite(nl).sum()} of {nl.size} points with a "
          "nonlinear critical speed")
    lin = nonlinear.grid()
    both = np.isfinite(nl) & np.isfinite(lin)
    print(f"  nonlinear below linear by {np.median((lin - nl)[both]):.2f} m/s (median), "
          f"{(lin - nl)[both].min():.2f} to {(lin - nl)[both].max():.2f}")
    trend("nonlinear V_cr against lam at 0 kN", nl[:, 0], list(lam10.values))


if __name__ == "__main__":
    main()
