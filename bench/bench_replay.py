"""Benchmark of replay_node's pacing: how closely replayed intervals follow the recorded ones.

Records a real-time sim_node run (100 Hz, ``--seconds`` long), replays it ``--repeat`` times
at rate 1 in a separate process, and prints per replay the median and 99th percentile of
|sent interval - recorded interval| on /lateral_displacement, judged by the DDS source
timestamps (the replay's own send times), then the medians over the replays (target: p99
below 2 ms on an idle machine). Run: ``source .ci/env && python bench/bench_replay.py``.
"""

from __future__ import annotations

import argparse
import os
import random
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

os.environ.setdefault("ROS_DOMAIN_ID", str(random.randint(101, 200)))
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

import numpy as np  # noqa: E402
from rclpy.node import Node  # noqa: E402
from std_msgs.msg import Float64  # noqa: E402

from hunting_ros.recording.reader import read_bag  # noqa: E402
from hunting_ros.ros.inprocess import make_executor, overrides, ros_context, spin_until  # noqa: E402
from hunting_ros.ros.qos import RELIABLE as RELIABLE_10  # noqa: E402
from hunting_ros.ros.sim_node import SimNode  # noqa: E402

TOPIC = "/lateral_displacement"


def record(path: Path, seconds: float) -> list[int]:
    """Record ``seconds`` of a real-time run; the log times [ns] of TOPIC."""
    with ros_context() as ctx:
        node = SimNode(
            context=ctx,
            parameter_overrides=overrides(record=True, record_path=str(path), speed=55.0),
        )
        ex = make_executor(ctx, node)
        if not spin_until(ex, lambda: node.sim_time > seconds, 10 * seconds + 30):
            raise SystemExit("the recording run did not reach its length")
        node.destroy_node()
    rec = read_bag(path)
    return [m.log_time for m in rec.messages if rec.topic_of(m) == TOPIC]


def replay_errors(path: Path, log_times: list[int]) -> np.ndarray:
    """|sent - recorded| interval errors [s] of one replay at rate 1."""
    with ros_context() as ctx:
        probe = Node("bench_probe", context=ctx)
        sent = []
        probe.create_subscription(
            Float64,
            TOPIC,
            lambda _raw, info: sent.append(info["source_timestamp"]),
            RELIABLE_10,
            raw=True,
        )
        ex = make_executor(ctx, probe)
        proc = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "hunting_ros.ros.replay_node",
                "--ros-args",
                "-p",
                f"bag:={path}",
                "-p",
                f"topics:={TOPIC}",
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        spin_until(ex, lambda: proc.poll() is not None, 600.0)
        spin_until(ex, lambda: len(sent) >= len(log_times), 5.0)
        proc.wait(timeout=30)
    recorded = np.diff(np.array(log_times[-len(sent) :], dtype=float)) * 1e-9
    return np.abs(np.diff(np.array(sent, dtype=float)) * 1e-9 - recorded)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument("--seconds", type=float, default=5.0, help="recorded run length")
    parser.add_argument("--repeat", type=int, default=5, help="replays")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        bag = Path(tmp) / "bag"
        log_times = record(bag, args.seconds)
        p50s, p99s = [], []
        for k in range(args.repeat):
            err = replay_errors(bag, log_times)
            p50s.append(np.percentile(err, 50) * 1e3)
            p99s.append(np.percentile(err, 99) * 1e3)
            print(
                f"replay {k + 1}: {len(err)} intervals, |interval error| median "
                f"{p50s[-1]:.3f} ms, p99 {p99s[-1]:.3f} ms",
                flush=True,
            )
    print(
        f"replay pacing, median over {args.repeat} replays: |interval error| median "
        f"{statistics.median(p50s):.3f} ms, p99 {statistics.median(p99s):.3f} ms "
        f"(target p99 < 2 ms)"
    )


if __name__ == "__main__":
    main()
