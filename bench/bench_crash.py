"""Benchmark of the recorder's SIGKILL loss window, in wall time.

Starts sim_node as a separate process recording at real-time factor 1, lets a probe receive
its states, kills the node with SIGKILL at a random instant, and measures the wall time
between the kill and the receipt of the last state that the crash-tolerant reader recovers
from the killed bag: what a crash loses. Repeated ``--repeat`` times; prints each window,
the median and the largest (documented bound: the flush interval, 0.5 s).
Run: ``source .ci/env && python bench/bench_crash.py``.
"""

from __future__ import annotations

import argparse
import os
import random
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("ROS_DOMAIN_ID", str(random.randint(101, 200)))
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

from sensor_msgs.msg import JointState  # noqa: E402

from hunting_ros.recording.runs import load_run  # noqa: E402
from hunting_ros.recording.writer import FLUSH_INTERVAL  # noqa: E402
from hunting_ros.ros.inprocess import Probe, make_executor, ros_context, spin_until  # noqa: E402
from hunting_ros.ros.qos import RELIABLE as RELIABLE_10  # noqa: E402


def _stamp_ns(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def loss_window(folder: Path, rng: random.Random) -> float:
    """Wall seconds between a SIGKILL and the receipt of the last recovered state."""
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "hunting_ros.ros.sim_node",
            "--ros-args",
            "-p",
            "record:=true",
            "-p",
            f"record_path:={folder}",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        stdin=subprocess.DEVNULL,
    )
    with ros_context() as ctx:
        probe = Probe(ctx, {"wheelset_state": (JointState, RELIABLE_10)})
        ex = make_executor(ctx, probe.node)
        if not spin_until(ex, lambda: probe.count("wheelset_state") > 100, 120.0):
            proc.kill()
            raise SystemExit("the node process published nothing")
        hold = time.monotonic() + 2.0 + rng.random() * 2.0
        spin_until(ex, lambda: time.monotonic() >= hold, 10.0)
        proc.kill()
        killed = time.monotonic()
        proc.wait(timeout=10)
        received = {_stamp_ns(m): t for m, t in probe.msgs["wheelset_state"]}
    run = load_run(folder)
    last = int(run.stamps[-1])  # the last recorded state, on the stamps' time line
    return killed - received[last]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    rng = random.Random(1)
    windows = []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.repeat):
            windows.append(loss_window(Path(tmp) / f"bag{k}", rng))
            print(f"kill {k + 1}: {windows[-1] * 1e3:.0f} ms of wall time lost", flush=True)
    print(
        f"SIGKILL loss window over {args.repeat} kills: median "
        f"{statistics.median(windows) * 1e3:.0f} ms, largest {max(windows) * 1e3:.0f} ms "
        f"(flush interval {FLUSH_INTERVAL * 1e3:.0f} ms)"
    )


if __name__ == "__main__":
    main()
