"""Benchmark of the right-hand side on a contact-geometry table against the seed's cone
formulas (issue 21: aim at most 1.5x), same run, 2dof and 3dof (``--model``).

Each case steps 20 s of simulated time at 30 m/s from a 5 mm disturbance with RK4 at the
configured 0.5 ms step (Stepper, the node's path) on the seed's perfect track (``--track``
another, e.g. erri_low, the shipped config's), ``--repeat`` runs interleaved after a
warm-up: the seed's cone (formulas), the same cone tabulated (cone_table: the same
trajectory through the table path) and S1002 on 60E1 at 1:40 (profiles; under DCC each
wheel's Hertz ellipse from the table, and beside it the seed's constant curvatures on
the same table, MODEL.md 12.1). Prints the median
ns per evaluation and the ratios to the formulas. Run: ``source .ci/env && python
bench/bench_profile_rhs.py [--repeat N] [--track KIND] [--model 2dof,3dof]``.
"""

from __future__ import annotations

import argparse
import statistics
import time

from hunting_ros.model import Stepper, load_config

SPEED, SECONDS, Y0 = 30.0, 20.0, 0.005
CASES = {
    "cone, formulas": {},
    "cone, tabulated": {"contact_geometry": "cone_table"},
    "S1002 / 60E1 1:40": {"wheel_profile": "s1002", "rail_profile": "60e1"},
    # DCC only: the seed's constant Hertz curvatures on the same table (MODEL.md 12.1)
    "S1002, seed's Hertz": {"wheel_profile": "s1002", "rail_profile": "60e1",
                            "hertz_curvatures": "seed"},
}


def per_evaluation(model: str, contact: str, changes: dict, track: str) -> float:
    """Seconds per right-hand-side evaluation of one 20 s run."""
    stepper = Stepper(load_config(model=model, contact=contact, speed=SPEED,
                                  initial_lateral_displacement=Y0, track_irregularity=track,
                                  **changes))
    steps = int(round(SECONDS / stepper.dt))
    start = time.perf_counter()
    for _ in range(100):
        stepper.advance(steps // 100)
    wall = time.perf_counter() - start
    return wall / (4 * stepper.substeps + 100)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7, help="runs per case (median)")
    parser.add_argument("--track", default="none", help="track_irregularity (default none)")
    parser.add_argument("--model", default="2dof,3dof", help="comma list (default both)")
    args = parser.parse_args()
    for model, contact in [(m, c) for m in args.model.split(",") for c in ("scc", "dcc")]:
        cases = {name: changes for name, changes in CASES.items()
                 if contact == "dcc" or "hertz_curvatures" not in changes}
        for changes in cases.values():  # warm-up: compile, tables
            per_evaluation(model, contact, changes, args.track)
        times = {name: [] for name in cases}
        for _ in range(args.repeat):
            for name, changes in cases.items():
                times[name].append(per_evaluation(model, contact, changes, args.track))
        base = statistics.median(times["cone, formulas"])
        print(f"{model} {contact} (median of {args.repeat}, {SECONDS:g} s at {SPEED:g} m/s "
              f"from {1000 * Y0:g} mm, track {args.track}):")
        for name in cases:
            ns = statistics.median(times[name])
            print(f"  {name:20} {1e9 * ns:8.1f} ns per evaluation  {ns / base:5.2f}x")


if __name__ == "__main__":
    main()
