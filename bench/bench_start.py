"""Benchmark of sim_node's first start: cold (empty numba cache) and warm, two trees side
by side.

Launches ``python -m hunting_ros.ros.sim_node`` (default config: 3dof DCC) from each
given source tree with its own numba cache folder, and times from the launch to the first
``/diagnostics`` message and to the first ``wheelset_state``: cold (the folder emptied
first) and warm (the same folder again). ``--before PATH``: a checkout of an earlier
commit (e.g. ``git worktree add /tmp/before 2507d19``) measured in the same run.
Run: ``source .ci/env && python bench/bench_start.py [--before /tmp/before]``.
"""

from __future__ import annotations

import argparse
import os
import random
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("ROS_DOMAIN_ID", str(random.randint(101, 200)))
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from hunting_ros.ros.inprocess import RELIABLE, Probe, make_executor, ros_context, spin_until  # noqa: E402

HERE = Path(__file__).resolve().parents[1]


def start(tree: Path, cache: Path) -> tuple[float, float]:
    """(s to the first /diagnostics, s to the first wheelset_state) of one launch."""
    env = {**os.environ, "PYTHONPATH": str(tree), "NUMBA_CACHE_DIR": str(cache)}
    with ros_context() as ctx:
        probe = Probe(ctx, {"/diagnostics": (DiagnosticArray, RELIABLE),
                            "wheelset_state": (JointState, RELIABLE)})
        ex = make_executor(ctx, probe.node)
        t0 = time.monotonic()
        proc = subprocess.Popen([sys.executable, "-m", "hunting_ros.ros.sim_node"], cwd=tree,
                                env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        try:
            first = {}

            def started() -> bool:
                if probe.count("/diagnostics") and "diag" not in first:
                    first["diag"] = time.monotonic()
                return probe.count("wheelset_state") > 0 or proc.poll() is not None
            spin_until(ex, started, 300.0, step=0.01)
            state = time.monotonic() - t0
            diag = first.get("diag", time.monotonic()) - t0
            if probe.count("wheelset_state") == 0:
                raise RuntimeError(f"no wheelset_state from {tree}: "
                                   f"{proc.stderr.read().decode()[-2000:]}")
        finally:
            proc.terminate()
            proc.wait(timeout=30)
    return diag, state


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--before", type=Path, help="an earlier source tree, measured too")
    parser.add_argument("--repeat", type=int, default=2)
    args = parser.parse_args()
    trees = {"this tree": HERE} | ({"before": args.before} if args.before else {})
    results = {name: {"cold": [], "warm": []} for name in trees}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.repeat):
            for name, tree in trees.items():  # alternating: the machine's drift hits both
                cache = Path(tmp) / f"{name.replace(' ', '_')}"
                shutil.rmtree(cache, ignore_errors=True)
                results[name]["cold"].append(start(tree, cache))
                results[name]["warm"].append(start(tree, cache))
    for name, runs in results.items():
        for kind, values in runs.items():
            diag = statistics.median(v[0] for v in values)
            state = statistics.median(v[1] for v in values)
            print(f"{name:10} {kind}: first /diagnostics {diag:5.1f} s, first wheelset_state "
                  f"{state:5.1f} s (median of {len(values)}: "
                  + ", ".join(f"{v[0]:.1f}/{v[1]:.1f}" for v in values) + ")", flush=True)


if __name__ == "__main__":
    main()
