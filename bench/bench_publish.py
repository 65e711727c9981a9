"""Benchmark of sim_node's publishing (issue 22): before and after, in one run.

For each tree (``--before`` a git revision, checked out into a temporary worktree, and this
tree), sim_node runs as its own process (3dof dcc, the default), with a subscriber on
every output topic in this process (a monitoring tool), and prints, over ``--seconds`` of
wall time each:

- at real-time factor 1, every topic at 1 kHz: the share of overrun ticks;
- at factor 0 (as fast as possible), 100 Hz publishing: the factor reached;
- at factor 1, 100 Hz: the node's CPU time per simulated second (``/proc``);
- this tree only: the same with rclpy's SingleThreadedExecutor (``executor:=
  single_threaded``; the default is the EventsExecutor), and at factor 1, 100 Hz, with a
  Foxglove client (test/foxglove/live.mjs) subscribed to every channel.

The node's own counters come from its /diagnostics (ticks, overruns, sim time). Run:
``source .ci/env && python bench/bench_publish.py [--before REV] [--seconds S]``.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("ROS_DOMAIN_ID", str(random.randint(101, 200)))
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402

from hunting_ros.ros.inprocess import Probe, make_executor, ros_context, spin_until  # noqa: E402
from hunting_ros.ros.qos import subscriber_view  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TICKS = os.sysconf("SC_CLK_TCK")


def _cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICKS  # utime + stime


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Run:
    """One node process of ``tree`` with ``params``, watched through /diagnostics."""

    def __init__(self, tree: Path, seconds: float, **params) -> None:
        self.tree, self.seconds, self.params = tree, seconds, params

    def measure(self, foxglove: bool = False) -> dict:
        args = [sys.executable, "-m", "hunting_ros.ros.sim_node", "--ros-args"]
        port = _free_port() if foxglove else 0
        params = dict(self.params, **({"foxglove_port": port} if foxglove else {}))
        for name, value in params.items():
            args += ["-p", f"{name}:={value}"]
        env = dict(os.environ, PYTHONPATH=str(self.tree))
        log = tempfile.TemporaryFile("w+")
        proc = subprocess.Popen(args, env=env, stdout=log, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, cwd=tempfile.gettempdir())
        client = None
        try:
            with ros_context() as ctx:
                topics = subscriber_view()
                topics["/diagnostics"] = (DiagnosticArray, topics["/diagnostics"][1])
                probe = Probe(ctx, topics)
                ex = make_executor(ctx, probe.node)

                def pairs():
                    last = probe.last("/diagnostics")
                    return {} if last is None else {v.key: v.value for s in last.status
                                                     for v in s.values}
                if not spin_until(ex, lambda: "ticks" in pairs(), 300.0):
                    log.seek(0)
                    raise RuntimeError(f"the node did not run:\n{log.read()[-3000:]}")
                if foxglove:
                    client = subprocess.Popen(
                        [shutil.which("node"), str(ROOT / "test/foxglove/live.mjs"),
                         f"ws://127.0.0.1:{port}"], cwd=ROOT / "test/foxglove",
                        stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True)
                    spin_until(ex, lambda: False, 2.0)
                    client.stdin.write(json.dumps({"op": "subscribe", "topics": "all"}) + "\n")
                    client.stdin.flush()
                spin_until(ex, lambda: False, 2.0)  # settle: discovery, first ticks
                first = pairs()
                cpu0, t0 = _cpu_seconds(proc.pid), time.monotonic()
                n0 = probe.count("lateral_displacement")
                spin_until(ex, lambda: time.monotonic() - t0 > self.seconds,
                           self.seconds + 5)
                # the diagnostics of the window's end (at most one beat late)
                beat = len(probe.msgs["/diagnostics"])
                spin_until(ex, lambda: len(probe.msgs["/diagnostics"]) > beat, 5.0)
                wall, cpu = time.monotonic() - t0, _cpu_seconds(proc.pid) - cpu0
                last = pairs()
                received = probe.count("lateral_displacement") - n0
        finally:
            if client is not None:
                client.kill()
            proc.send_signal(signal.SIGINT)
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()
        sim = float(last["sim_time_s"]) - float(first["sim_time_s"])
        ticks = int(last["ticks"]) - int(first["ticks"])
        overruns = int(last["overruns"]) - int(first["overruns"])
        return {"factor": sim / wall, "overrun_pct": 100.0 * overruns / max(ticks, 1),
                "cpu_per_sim_s": cpu / max(sim, 1e-9), "received_per_s": received / wall}


def worktree(rev: str) -> Path:
    """A temporary checkout of ``rev`` (removed at exit by the caller)."""
    path = Path(tempfile.mkdtemp(prefix="bench_before_"))
    subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "--force",
                    str(path), rev], check=True, capture_output=True)
    return path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--before", default="4baf43b",
                        help="the revision to compare with (default: before issue 22)")
    parser.add_argument("--seconds", type=float, default=10.0, help="wall time per figure")
    args = parser.parse_args()
    before = worktree(args.before)
    trees = {f"before ({args.before})": before, "after (this tree)": ROOT}
    s = args.seconds
    results = {}
    try:
        for label, tree in trees.items():
            print(f"{label}: warming up (compiles its kernels on a first run) ...",
                  flush=True)
            Run(tree, 1.0, publish_rate=100.0).measure()
            r = results[label] = {
                "1 kHz overruns": Run(tree, s, publish_rate=1000.0).measure(),
                "unthrottled 100 Hz": Run(tree, s, publish_rate=100.0,
                                          real_time_factor=0.0).measure(),
                "factor 1 100 Hz": Run(tree, s, publish_rate=100.0).measure(),
            }
            print(f"  factor 1, every topic at 1 kHz: {r['1 kHz overruns']['overrun_pct']:.2f} "
                  f"% overrun ticks (factor {r['1 kHz overruns']['factor']:.3f})")
            print(f"  factor 0, 100 Hz publishing: factor {r['unthrottled 100 Hz']['factor']:.2f}")
            print(f"  factor 1, 100 Hz: {r['factor 1 100 Hz']['cpu_per_sim_s'] * 1000:.0f} ms "
                  "CPU per simulated second", flush=True)
        after = results["after (this tree)"]
        single = Run(ROOT, s, publish_rate=100.0, executor="single_threaded").measure()
        single_1k = Run(ROOT, s, publish_rate=1000.0, executor="single_threaded").measure()
        fox = Run(ROOT, s, publish_rate=100.0).measure(foxglove=True)
        print(f"after, SingleThreadedExecutor: factor 1, 100 Hz "
              f"{single['cpu_per_sim_s'] * 1000:.0f} ms CPU per simulated second; 1 kHz "
              f"{single_1k['overrun_pct']:.2f} % overruns")
        print(f"after, a Foxglove client on every channel: factor {fox['factor']:.3f}, "
              f"{fox['overrun_pct']:.2f} % overruns, {fox['cpu_per_sim_s'] * 1000:.0f} ms CPU "
              "per simulated second")
        b = results[f"before ({args.before})"]
        speedup = after["unthrottled 100 Hz"]["factor"] / b["unthrottled 100 Hz"]["factor"]
        cpu = after["factor 1 100 Hz"]["cpu_per_sim_s"] / b["factor 1 100 Hz"]["cpu_per_sim_s"]
        print(f"ratios after/before: unthrottled factor {speedup:.2f}x, CPU per simulated "
              f"second at 100 Hz {cpu:.2f}x")
    finally:
        subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(before)],
                       capture_output=True)


if __name__ == "__main__":
    main()
