"""Benchmark of sim_node's publishing (issue 22): before and after, in one run.

For each tree (``--before`` a git revision, checked out into a temporary worktree, and this
tree), sim_node runs as its own process (3dof dcc, the default), with a subscriber on
every output topic in this process (a monitoring tool), and prints, over ``--seconds`` of
wall time each:

- at real-time factor 1, every topic at 1 kHz: the share of overrun ticks;
- at factor 0 (as fast as possible), 100 Hz publishing: the factor reached;
- at factor 1, 100 Hz: the node's CPU time per simulated second (``/proc``);
- this tree with ``publisher_thread:=false`` (its DDS writes on the stepping thread) as a
  third contestant;
- this tree only: the same with rclpy's SingleThreadedExecutor (``executor:=
  single_threaded``; the default is the EventsExecutor), and at factor 1, 100 Hz, with a
  Foxglove client (test/foxglove/live.mjs) subscribed to every channel.

The node's own counters come from its /diagnostics (ticks, overruns, lag resets, sim
time); each window runs from one diagnostics beat to another, timed at their arrival. The
trees take turns, ``--repeat`` rounds, and the medians are printed with every run's figure:
on this 2-core machine the same run varies up to 2x, because the node, the monitor and
both processes' DDS threads share the cores (a reliable reader that falls behind makes the
writer resend). Run: ``source .ci/env && python bench/bench_publish.py [--before REV]
[--seconds S] [--repeat N] [--decode]``.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("ROS_DOMAIN_ID", str(random.randint(101, 200)))
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from rclpy.node import Node  # noqa: E402

from hunting_ros.ros.inprocess import make_executor, ros_context, spin_until  # noqa: E402
from hunting_ros.ros.qos import subscriber_view  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TICKS = os.sysconf("SC_CLK_TCK")
DECODE = [False]  # --decode: the monitor decodes every message (a Python tool's load)


def _cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICKS  # utime + stime


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Monitor:
    """A monitoring process's view: every output topic subscribed raw (counted, not
    decoded: the bench's own load on the 2 cores stays small and the same for both trees),
    /diagnostics decoded with the wall time each arrived.
    """

    def __init__(self, ctx, raw: bool = True, topics: dict | None = None) -> None:
        self.node = Node("bench_monitor", context=ctx)
        topics = subscriber_view() if topics is None else topics
        self.counts = dict.fromkeys(topics, 0)
        self.diagnostics: list[tuple[dict, float]] = []
        for topic, (cls, qos) in topics.items():
            if topic == "/diagnostics":
                self.node.create_subscription(DiagnosticArray, topic, self._diag, qos)
            else:
                self.node.create_subscription(cls, topic, self._counter(topic), qos,
                                              raw=raw)

    def _counter(self, topic: str):
        def count(_data: bytes) -> None:
            self.counts[topic] += 1
        return count

    def _diag(self, msg: DiagnosticArray) -> None:
        pairs = {v.key: v.value for s in msg.status for v in s.values}
        if "ticks" in pairs:
            self.diagnostics.append((pairs, time.monotonic()))


class Run:
    """One node process of ``tree`` with ``params``, watched through /diagnostics."""

    def __init__(self, tree: Path, seconds: float, topics: dict | None = None,
                 **params) -> None:
        self.tree, self.seconds, self.params = tree, seconds, params
        self.topics = topics  # what the monitor subscribes to (None: every output)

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
                monitor = Monitor(ctx, raw=not DECODE[0], topics=self.topics)
                ex = make_executor(ctx, monitor.node)
                beats = monitor.diagnostics
                if not spin_until(ex, lambda: beats, 300.0):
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
                # the window: from one diagnostics beat to the one after ``seconds``, each
                # taken at its arrival (the node sends them at about 1 Hz of wall time)
                n = len(beats)
                spin_until(ex, lambda: len(beats) > n, 5.0)
                first, t0 = beats[-1]
                cpu0 = _cpu_seconds(proc.pid)
                n0 = monitor.counts["lateral_displacement"]
                m0 = sum(monitor.counts.values())
                spin_until(ex, lambda: beats[-1][1] - t0 >= self.seconds, self.seconds + 5)
                last, t1 = beats[-1]
                cpu = _cpu_seconds(proc.pid) - cpu0
                received = monitor.counts["lateral_displacement"] - n0
                messages = sum(monitor.counts.values()) - m0  # every topic's
        finally:
            if client is not None:
                client.kill()
            proc.send_signal(signal.SIGINT)
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()
        wall = t1 - t0
        sim = float(last["sim_time_s"]) - float(first["sim_time_s"])
        ticks = int(last["ticks"]) - int(first["ticks"])
        overruns = int(last["overruns"]) - int(first["overruns"])
        resets = int(last["lag_resets"]) - int(first["lag_resets"])
        return {"factor": sim / wall, "overrun_pct": 100.0 * overruns / max(ticks, 1),
                "lag_resets": resets, "cpu_per_sim_s": cpu / max(sim, 1e-9),
                "received_per_s": received / wall, "messages_per_s": messages / wall}


def worktree(rev: str) -> Path:
    """A temporary checkout of ``rev`` (removed at exit by the caller)."""
    path = Path(tempfile.mkdtemp(prefix="bench_before_"))
    subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "--force",
                    str(path), rev], check=True, capture_output=True)
    return path


FIGURES = {  # name: node parameters (3dof dcc, the default case)
    "1 kHz": {"publish_rate": 1000.0},
    "unthrottled 100 Hz": {"publish_rate": 100.0, "real_time_factor": 0.0},
    "factor 1 100 Hz": {"publish_rate": 100.0},
}


def _median(runs: list[dict], key: str) -> float:
    return statistics.median(r[key] for r in runs)


def _runs(runs: list[dict], key: str, fmt: str, scale: float = 1.0) -> str:
    return ", ".join(format(r[key] * scale, fmt) for r in runs)


def _show(label: str, runs: dict[str, list[dict]]) -> None:
    k, u, c = runs["1 kHz"], runs["unthrottled 100 Hz"], runs["factor 1 100 Hz"]
    resets = sum(r["lag_resets"] for r in k)
    print(f"{label}, medians of {len(k)}:\n"
          f"  factor 1, every topic at 1 kHz: {_median(k, 'overrun_pct'):.2f} % overrun ticks "
          f"(runs: {_runs(k, 'overrun_pct', '.1f')}), factor {_median(k, 'factor'):.3f}, "
          f"lag resets {resets}, lateral_displacement received "
          f"{_median(k, 'received_per_s'):.0f}/s\n"
          f"  factor 0, 100 Hz publishing: factor {_median(u, 'factor'):.2f} "
          f"(runs: {_runs(u, 'factor', '.2f')})\n"
          f"  factor 1, 100 Hz: {_median(c, 'cpu_per_sim_s') * 1000:.0f} ms CPU per simulated "
          f"second (runs: {_runs(c, 'cpu_per_sim_s', '.0f', 1000.0)})", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--before", default="4baf43b",
                        help="the revision to compare with (default: before issue 22)")
    parser.add_argument("--seconds", type=float, default=10.0, help="wall time per figure")
    parser.add_argument("--repeat", type=int, default=3,
                        help="runs per figure and tree, interleaved (medians are printed)")
    parser.add_argument("--decode", action="store_true",
                        help="the monitor decodes every message into Python objects, as "
                        "rclpy tools do (default: counts raw bytes, the least load)")
    args = parser.parse_args()
    DECODE[0] = args.decode
    if not (ROOT / "test/foxglove/node_modules").is_dir():
        raise SystemExit("the Foxglove client's packages are missing: run `npm ci` in "
                         "test/foxglove (bash .ci/test does), then the bench")
    before = worktree(args.before)
    # contestants: label -> (tree, extra node parameters)
    trees = {f"before ({args.before})": (before, {}), "after (this tree)": (ROOT, {}),
             "this tree, publisher_thread false": (ROOT, {"publisher_thread": "false"})}
    s = args.seconds
    results = {label: {name: [] for name in FIGURES} for label in trees}
    try:
        for label, (tree, _extra) in list(trees.items())[:2]:
            print(f"{label}: warming up (compiles its kernels on a first run) ...",
                  flush=True)
            Run(tree, 1.0, publish_rate=100.0).measure()
        for rep in range(args.repeat):  # interleaved: the machine's drift hits both trees
            for name, params in FIGURES.items():
                for label, (tree, extra) in trees.items():
                    results[label][name].append(Run(tree, s, **params, **extra).measure())
            print(f"round {rep + 1} of {args.repeat} done", flush=True)
        for label in trees:
            _show(label, results[label])
        single = Run(ROOT, s, publish_rate=100.0, executor="single_threaded").measure()
        single_1k = Run(ROOT, s, publish_rate=1000.0, executor="single_threaded").measure()
        fox = Run(ROOT, s, publish_rate=100.0).measure(foxglove=True)
        print(f"after, SingleThreadedExecutor: factor 1, 100 Hz "
              f"{single['cpu_per_sim_s'] * 1000:.0f} ms CPU per simulated second; 1 kHz "
              f"{single_1k['overrun_pct']:.2f} % overruns")
        print(f"after, a Foxglove client on every channel: factor {fox['factor']:.3f}, "
              f"{fox['overrun_pct']:.2f} % overruns, lag resets {fox['lag_resets']}, "
              f"{fox['cpu_per_sim_s'] * 1000:.0f} ms CPU per simulated second")
        a, b = results["after (this tree)"], results[f"before ({args.before})"]
        speedup = (_median(a["unthrottled 100 Hz"], "factor")
                   / _median(b["unthrottled 100 Hz"], "factor"))
        cpu = (_median(a["factor 1 100 Hz"], "cpu_per_sim_s")
               / _median(b["factor 1 100 Hz"], "cpu_per_sim_s"))
        print(f"ratios after/before (medians): unthrottled factor {speedup:.2f}x, CPU per "
              f"simulated second at 100 Hz {cpu:.2f}x")
        c = results["this tree, publisher_thread false"]
        thread = (_median(a["unthrottled 100 Hz"], "factor")
                  / _median(c["unthrottled 100 Hz"], "factor"))
        print(f"ratios publisher_thread true/false (medians): unthrottled factor {thread:.2f}x, "
              "1 kHz overrun ticks "
              f"{_median(a['1 kHz'], 'overrun_pct'):.2f} against "
              f"{_median(c['1 kHz'], 'overrun_pct'):.2f} %")
    finally:
        subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(before)],
                       capture_output=True)


if __name__ == "__main__":
    main()
