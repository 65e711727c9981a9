"""
A recorded run as arrays (states, commands, configuration), and its re-simulation.

Both need no ROS graph: the bag is read with ``reader.read_bag`` and decoded with
mcap-ros2-support; the re-simulation drives ``model.Stepper`` with the recorded commands at
the sim steps they took effect.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..model.integrate import Stepper
from ..model.layout import P, State
from ..model.params import Config, ParameterError, from_flat
from . import RecordingError
from .reader import Recovered, decoded, read_bag


@dataclass
class Run:
    """Arrays of a recorded run; times are sim time [s]."""

    config: Config
    t: np.ndarray  # JointState stamps [s]
    position: np.ndarray  # (n, 6): x y z roll yaw spin
    velocity: np.ndarray  # (n, 6)
    speed: np.ndarray  # commanded speed in force at each sample [m/s]
    axle_load: np.ndarray  # commanded load in force at each sample [N]
    commands: list[tuple[int, str, float]]  # (sim time ns, "speed"|"axle_load", value)
    time_step: float
    lost: list[str] = field(default_factory=list)
    complete: bool = True


def _ends(topic: str, suffix: str) -> bool:
    return topic == "/" + suffix or topic.endswith("/" + suffix)


def load_run(path: str | Path) -> Run:
    """Read a sim_node recording into arrays.

    :raises RecordingError: not a sim_node recording (no configuration or no states)
    """
    rec: Recovered = read_bag(path)
    meta = rec.metadata.get("hunting_ros")
    if not meta or "configuration" not in meta:
        raise RecordingError(f"{path} has no hunting_ros configuration metadata: not a "
                             "sim_node recording (or its start was lost)")
    try:
        config = from_flat(json.loads(meta["configuration"]))
    except (ValueError, ParameterError) as exc:
        raise RecordingError(f"{path}: stored configuration unreadable: {exc}") from exc
    t, pos, vel, commands = [], [], [], []
    for topic, log_time, msg in decoded(rec):
        if _ends(topic, "wheelset_state"):
            t.append(msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec)
            pos.append(list(msg.position))
            vel.append(list(msg.velocity))
        elif _ends(topic, "cmd/speed"):
            commands.append((log_time, "speed", float(msg.data)))
        elif _ends(topic, "cmd/axle_load"):
            commands.append((log_time, "axle_load", float(msg.data)))
    if not t:
        raise RecordingError(f"{path} holds no wheelset_state messages")
    t_arr = np.array(t)
    speed = np.full(len(t), config.operating.speed)
    load = np.full(len(t), config.operating.axle_load)
    commands.sort(key=lambda c: c[0])  # stable: same-step commands keep their order
    for stamp_ns, name, value in commands:
        target = speed if name == "speed" else load
        target[t_arr * 1e9 >= stamp_ns - 1] = value
    return Run(config, t_arr, np.array(pos), np.array(vel), speed, load, commands,
               config.operating.time_step, list(rec.lost), rec.complete)


def resimulate(run: Run) -> dict:
    """Re-run the stored configuration with the recorded commands; compare the states.

    :returns: {"samples", "max_abs_y_deviation_m", "max_abs_yaw_deviation_rad"}
    """
    stepper = Stepper(run.config)
    dt_ns = int(round(run.time_step * 1e9))
    commands = list(run.commands)
    steps = 0
    dev_y = dev_yaw = 0.0
    sample_steps = np.rint(run.t * 1e9 / dt_ns).astype(np.int64)
    for k, target in enumerate(sample_steps):
        while steps < target:
            # apply every command that took effect at or before this step
            while commands and commands[0][0] <= steps * dt_ns:
                _, name, value = commands.pop(0)
                stepper.p[P.SPEED if name == "speed" else P.W_EXT] = value
            nxt = target if not commands else min(target, max(steps + 1, int(
                -(-commands[0][0] // dt_ns))))
            if not stepper.advance(int(nxt - steps)):
                break
            steps = nxt
        dev_y = max(dev_y, abs(stepper.state[State.Y] - run.position[k, 1]))
        dev_yaw = max(dev_yaw, abs(stepper.state[State.YAW] - run.position[k, 4]))
    return {"samples": int(len(sample_steps)), "max_abs_y_deviation_m": float(dev_y),
            "max_abs_yaw_deviation_rad": float(dev_yaw)}
