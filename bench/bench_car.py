"""Benchmark of the car (issue 35): what a 10 s segment costs, against DYTSI, and whether
sim_node holds real time on it.

1. CPU time (process time) of a 10 s segment of the car on DYTSI's inputs
   (config/dytsi_cooperrider.yaml on DYTSI's RSGEO table, as bench/peer_dytsi.py runs it):
   a decaying one (100 m/s from the input's 0.1 mm) and a hunting one (125 m/s from the
   same: the cycle grows to the flange within the segment), medians of R; beside DYTSI's
   CPU for the same segments and the ratios: timed in this run, in turns with the
   project's (``--dytsi INPUT``: the input folder of bench/peer_dytsi.sh's build, with
   its InputFiles/peer-one-100.xml and peer-one-125.xml, and the program at
   ../build/src/DYTSI; run in a scratch copy, CPU from the child's rusage), or given
   (``--dytsi-decaying S --dytsi-hunting S``, from peer_dytsi.sh's timed runs).
2. sim_node with that car at 125 m/s (hunting) as ``ros2 run`` starts it, its own process,
   watched by a monitoring process that subscribes raw (counts, does not decode) to every
   output topic, or to the wheelset's rows only (DESIGN.md section 4's table: what a tool
   made for the wheelset watches): at real-time factor 1 publishing at 1 kHz, 500 Hz and
   250 Hz (overrun ticks, aim < 1 %; factor; lag resets; the node's CPU per simulated
   second; messages the monitor received per second), and unthrottled at 100 Hz; medians of
   R, the cases in turns (``bench_publish.Run``: the node's counters from its
   /diagnostics). Not in-process: a probe in the node's process decoding every message on
   the node's executor thread (46 tick topics at 1 kHz: rclpy's take and deserialise cost
   about 120 µs a message) measures the probe, not the node.

Run: ``source .ci/env && PYTHONPATH=$PWD python bench/bench_car.py --rsgeo RSGEO.dat
[--repeats R] [--seconds S] [--dytsi INPUT | --dytsi-decaying S --dytsi-hunting S]
[--no-node]``.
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
from pathlib import Path

os.environ.setdefault("ROS_DOMAIN_ID", str(random.randint(101, 200)))
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_publish import ROOT, Run  # noqa: E402
from peer_dytsi import RAMP_START, Project  # noqa: E402

from hunting_ros.recording.topics import OUTPUTS  # noqa: E402
from hunting_ros.ros.qos import subscriber_view  # noqa: E402

SEGMENTS = {"decaying": 100.0, "hunting": 125.0}  # [m/s]
DYTSI_INPUTS = {"decaying": "peer-one-100", "hunting": "peer-one-125"}  # peer_dytsi.sh's


class Dytsi:
    """DYTSI's single 10 s segments, run in a scratch copy of its input folder."""

    def __init__(self, folder: str) -> None:
        source = Path(folder).resolve()
        self.program = source.parent / "build" / "src" / "DYTSI"
        missing = [str(p) for p in [self.program, source / "RSGEO"] +
                   [source / "InputFiles" / f"{n}.xml" for n in DYTSI_INPUTS.values()]
                   if not p.exists()]
        if missing:
            raise SystemExit(f"bench_car: --dytsi {folder}: missing {', '.join(missing)} "
                             "(run bench/peer_dytsi.sh first)")
        self.scratch = Path(tempfile.mkdtemp(prefix="bench_car_dytsi_"))
        shutil.copytree(source / "RSGEO", self.scratch / "RSGEO")
        shutil.copytree(source / "InputFiles", self.scratch / "InputFiles")

    def cpu(self, name: str) -> float:
        """User + system CPU [s] of DYTSI on the segment ``name`` (decaying, hunting)."""
        with open(self.scratch / f"{name}.log", "w") as log:
            child = subprocess.Popen([str(self.program), "-T", "-nt",
                                      f"InputFiles/{DYTSI_INPUTS[name]}.xml"],
                                     cwd=self.scratch, stdout=log, stderr=subprocess.STDOUT,
                                     stdin=subprocess.DEVNULL)
            _, status, usage = os.wait4(child.pid, 0)
        code = os.waitstatus_to_exitcode(status)
        if code != 0:
            raise SystemExit(f"bench_car: DYTSI failed on {name} (exit {code}; "
                             f"{self.scratch / f'{name}.log'})")
        return usage.ru_utime + usage.ru_stime


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rsgeo", required=True, help="DYTSI's RSGEO.dat (1o40)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=10.0, help="wall time per node run")
    parser.add_argument("--dytsi-decaying", type=float, help="DYTSI's CPU [s], 10 s at 100 m/s")
    parser.add_argument("--dytsi-hunting", type=float, help="DYTSI's CPU [s], 10 s at 125 m/s")
    parser.add_argument("--dytsi", metavar="INPUT", help="time DYTSI in this run: its input "
                        "folder of bench/peer_dytsi.sh's build")
    parser.add_argument("--no-node", action="store_true", help="part 1 only")
    args = parser.parse_args()
    project = Project(args.rsgeo)
    given = {"decaying": args.dytsi_decaying, "hunting": args.dytsi_hunting}
    peer = Dytsi(args.dytsi) if args.dytsi else None
    print(f"1. a 10 s segment of the car (RK4, dt {project.stepper.dt:g} s), CPU medians "
          f"of {args.repeats}" + (", DYTSI timed in turns in this run:" if peer else ":"),
          flush=True)
    for name, speed in SEGMENTS.items():
        cpus, theirs, amplitude = [], [], 0.0
        for _ in range(args.repeats):
            _, ys, _, cpu = project.segment(speed, project.start(RAMP_START))
            cpus.append(cpu)
            amplitude = max(abs(ys["Leading Bogie - Leading Wheelset[ID 3]"][-200:]))
            if peer:
                theirs.append(peer.cpu(name))
        median = statistics.median(cpus)
        line = (f"   {name:9} {speed:5.1f} m/s: project {median:.3f} s (runs "
                f"{', '.join(f'{c:.3f}' for c in cpus)}; |y1| last 2 s {1000 * amplitude:.3f} mm)")
        if theirs:
            other = statistics.median(theirs)
            line += (f"; DYTSI {other:.2f} s (runs {', '.join(f'{c:.2f}' for c in theirs)}):"
                     f" {other / median:.0f}x")
        elif given[name]:
            line += f"; DYTSI {given[name]:.1f} s (given): {given[name] / median:.0f}x"
        print(line, flush=True)
    if peer:
        shutil.rmtree(peer.scratch, ignore_errors=True)
    if args.no_node:
        return
    params = dict(model="car", contact="dcc", contact_geometry="rsgeo",
                  rsgeo_file=str(Path(args.rsgeo).resolve()), speed=125.0,
                  **_node_overrides())
    every = subscriber_view()
    wheelset = subscriber_view(tuple(t for t in OUTPUTS if t.vehicle == ""))
    cases = {  # name: (monitor's topics, node parameters)
        "every topic, 1 kHz": (every, {"publish_rate": 1000.0}),
        "every topic, 500 Hz": (every, {"publish_rate": 500.0}),
        "every topic, 250 Hz": (every, {"publish_rate": 250.0}),
        "the wheelset's rows, 1 kHz": (wheelset, {"publish_rate": 1000.0}),
        "every topic, 100 Hz, factor 0": (every, {"publish_rate": 100.0,
                                                  "real_time_factor": 0.0}),
    }
    print(f"2. sim_node on the car at 125 m/s (hunting) as its own process, a monitor "
          f"process subscribed (raw) to {len(every)} output topics or the wheelset's "
          f"{len(wheelset)}; factor 1 unless said; medians of {args.repeats}, runs in turns:",
          flush=True)
    Run(ROOT, 1.0, **params, publish_rate=100.0).measure()  # warm-up (kernels' cache)
    results: dict[str, list[dict]] = {name: [] for name in cases}
    for _ in range(args.repeats):
        for name, (topics, extra) in cases.items():
            results[name].append(Run(ROOT, args.seconds, topics, **params, **extra).measure())
    for name, runs in results.items():
        med = {key: statistics.median(r[key] for r in runs) for key in runs[0]}
        shares = ", ".join(f"{r['overrun_pct']:.2f}" for r in runs)
        print(f"   {name}: factor {med['factor']:.3f}, overrun ticks "
              f"{med['overrun_pct']:.2f} % (runs {shares}), "
              f"lag resets {max(r['lag_resets'] for r in runs)}, node CPU "
              f"{1000 * med['cpu_per_sim_s']:.0f} ms per simulated s, monitor received "
              f"{med['messages_per_s']:.0f} messages/s", flush=True)


def _node_overrides() -> dict:
    """The DYTSI configuration's values as node parameters (those the file sets)."""
    import yaml

    text = Path("config/dytsi_cooperrider.yaml").read_text()
    values = yaml.safe_load(text)["/**"]["ros__parameters"]
    values.pop("model", None)
    values.pop("contact", None)
    values.pop("speed", None)
    values.pop("rsgeo_file", None)
    values.pop("contact_geometry", None)
    return values


if __name__ == "__main__":
    main()
