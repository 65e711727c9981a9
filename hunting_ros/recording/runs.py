"""
A recorded run as arrays (states, commands, configuration), and its re-simulation.

Both need no ROS graph: the bag is streamed with ``reader.BagReader`` and decoded with
mcap-ros2-support. The re-simulation replays the recording's events in their recorded
order (every state sample, every accepted speed and load command, every reset) on a
``model.Stepper``, at the sim steps they happened: a deterministic stepper reproduces the
recorded states exactly.
"""

from __future__ import annotations

import json
import math
import struct
from array import array
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..model.config.params import Config, ParameterError, from_flat, to_flat
from ..model.config.schema import BY_NAME
from ..model.solve.plant import Plant
from ..model.vehicles.outputs import JOINT_NAMES, bogie_coordinates, car_coordinates
from . import RecordingError
from .reader import BagReader, Decoder
from .results import Resimulation
from .topics import FRAME_STATE, SAFETY, STATE, TRAILING_STATE, topic_of

FRAME_IMUS = ("frame/imu_leading", "frame/imu_trailing")
# the car's trailing bogie and body: each topic's columns of Run.car (outputs.car_coordinates)
CAR_PARTS = {"rear_bogie/wheelset_state": 2, "rear_bogie/trailing/wheelset_state": 2,
             "rear_bogie/frame/state": 3, "car_body/state": 3}

_Y, _YAW = JOINT_NAMES.index("y"), JOINT_NAMES.index("yaw")


# event kinds, coded by their index (the actuators' commands: issue 36)
KINDS = ("state", "speed", "axle_load", "reset", "yaw_torque", "lateral_force")
ACTUATOR_FIELDS = {"yaw_torque": ("torque", "z"), "lateral_force": ("force", "y")}
MAX_RESIM_STEPS = 500_000_000  # a re-simulation longer than this is refused (stored dt)


@dataclass(frozen=True)
class Run:
    """Arrays of a recorded run; times are sim time since the node's start [s]."""

    config: Config
    t: np.ndarray  # sim time of each state: its log time - origin [s]
    position: np.ndarray  # (n, 6): JOINT_NAMES
    velocity: np.ndarray  # (n, 6)
    speed: np.ndarray  # commanded speed in force at each sample [m/s]
    axle_load: np.ndarray  # commanded load in force at each sample [N]
    # (sim time ns, "speed" | "axle_load" | "reset", value; None for a reset)
    commands: list[tuple[int, str, float | None]]
    # every state sample and command in recorded order: sim time [ns], kind (index of
    # KINDS) and value (the sample's index for a state, the command's value)
    event_time: np.ndarray
    event_kind: np.ndarray
    event_value: np.ndarray
    time_step: float
    origin_ns: int = 0  # sim time 0 on the ROS time line (log time - origin = sim time)
    # the node's running-safety quantities at each sample (NaN where not recorded)
    safety: dict[str, np.ndarray] = field(default_factory=dict)
    lost: list[str] = field(default_factory=list)
    complete: bool = True
    # the states' header stamps [ns]: origin + sim time + the wall time the run did not
    # step (lag resets, holds), what a subscriber saw
    stamps: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    # the bogie (empty otherwise): the trailing wheelset's y and yaw at each of its states,
    # the frame's y, yaw, roll, and the frame IMUs' lateral accelerations (leading,
    # trailing) of their distinct samples in order (sample k measured at k / imu_rate)
    trailing: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    frame: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    frame_imu: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    # the car (empty otherwise): at each state, the trailing bogie's leading and trailing
    # wheelsets' y and yaw, its frame's y, yaw, roll, the car body's y, yaw, roll
    car: np.ndarray = field(default_factory=lambda: np.zeros((0, 10)))

    @property
    def y(self) -> np.ndarray:
        """Lateral displacement y at each sample [m]."""
        return self.position[:, _Y]

    @property
    def vy(self) -> np.ndarray:
        """Lateral velocity at each sample [m/s]."""
        return self.velocity[:, _Y]

    @property
    def yaw(self) -> np.ndarray:
        """Yaw angle at each sample [rad]."""
        return self.position[:, _YAW]

    @property
    def events(self) -> Iterator[tuple[int, str, float | int | None]]:
        """(sim time ns, kind, value) of every state and command in recorded order."""
        for time_ns, kind, value in zip(self.event_time, self.event_kind, self.event_value):
            name = KINDS[kind]
            yield (int(time_ns), name, int(value) if name == "state" else
                   None if name == "reset" else float(value))


def _command_kind(topic: str) -> str | None:
    """The command a topic carries, if it changes the run (a step request does not: the
    states it led to are recorded).
    """
    found = topic_of(topic)
    kind = found.command or None if found and found.direction == "in" else None
    return kind if kind in KINDS else None


def _is_state(topic: str) -> bool:
    return topic_of(topic) is STATE


def _bogie_role(topic: str) -> str:
    """"trailing", "frame", "imu0" / "imu1" (the frame IMUs), the car's parts (a
    ``CAR_PARTS`` name) or "".
    """
    found = topic_of(topic)
    if found is not None and found.name in CAR_PARTS:
        return found.name
    if found is TRAILING_STATE:
        return "trailing"
    if found is FRAME_STATE:
        return "frame"
    if found is not None and found.name in FRAME_IMUS:
        return f"imu{FRAME_IMUS.index(found.name)}"
    return ""


def _safety_fields(topic: str) -> tuple[str, ...] | None:
    found = topic_of(topic)
    return found.fields or None if found else None


def _wanted(topic: str) -> bool:
    return (_is_state(topic) or _command_kind(topic) is not None
            or bool(_safety_fields(topic)) or bool(_bogie_role(topic)))


class _Float64:
    """A decoded std_msgs/Float64 (``data`` None if the payload was not one)."""

    __slots__ = ("data",)

    def __init__(self, data: float | None) -> None:
        self.data = data


def _is_float64(reader: BagReader, raw) -> bool:
    channel = reader.channels.get(raw.channel_id)
    schema = reader.schemas.get(channel.schema_id) if channel else None
    return schema is not None and schema.name == "std_msgs/msg/Float64"


def _float64(raw) -> float | None:
    """The value of a CDR std_msgs/Float64 (4-byte encapsulation, an 8-byte double):
    read directly, 50 times faster than the generic decoder for these small messages.
    """
    data = raw.data
    if len(data) < 12 or data[0] != 0 or data[1] not in (0, 1):
        return None
    return struct.unpack_from("<d" if data[1] == 1 else ">d", data, 4)[0]


META_START = "hunting_ros"  # MCAP metadata record written at the start of a run
META_END = "hunting_ros_end"  # and at its clean end


def start_metadata(version: str, config: Config, start_values: dict, state,
                   origin_ns: int, started_utc: str) -> dict[str, dict[str, str]]:
    """The metadata a run's recording starts with: everything :func:`load_run` and
    :func:`resimulate` need (the resolved configuration, the initial state, the time origin).
    """
    return {META_START: {
        "version": version,
        "configuration": json.dumps(to_flat(config)),
        "start_parameters": json.dumps(start_values),
        "initial_state": json.dumps([float(v) for v in state]),
        "sim_time_origin_ns": str(origin_ns),
        "started_utc": started_utc}}


def end_metadata(sim_time: float, steps: int, rejected: int, resets: int
                 ) -> dict[str, dict[str, str]]:
    """The metadata a clean close adds."""
    return {META_END: {"sim_time_s": f"{sim_time:.9f}", "steps": str(steps),
                       "rejected_commands": str(rejected), "resets": str(resets)}}


def _stored_config(path, meta: dict, lost: list[str]) -> tuple[Config, int]:
    """The stored configuration and time origin, validated; names this version does not
    know are reported and ignored (a recording from an older version still reads).
    """
    try:
        values = json.loads(meta["configuration"])
        if not isinstance(values, dict):
            raise ValueError("not a JSON object")
        unknown = sorted(k for k in values if k not in BY_NAME)
        for name in unknown:
            lost.append(f"stored parameter `{name}` is unknown to this version: ignored")
        config = from_flat({k: v for k, v in values.items() if k in BY_NAME})
        origin = int(meta.get("sim_time_origin_ns", "0"))
    except (ValueError, TypeError, ParameterError) as exc:
        raise RecordingError(f"{path}: stored configuration unreadable: {exc}") from None
    return config, origin


def load_run(path: str | Path) -> Run:
    """Read a sim_node recording into arrays, streaming (memory grows with the states
    kept, about 120 bytes a sample, not with the file).

    :raises RecordingError: not a sim_node recording (no configuration, no states, or
        states that do not decode), or a stored value that is invalid
    """
    reader = BagReader(path)
    t_ns, stamps, pos, vel = array("q"), array("q"), array("d"), array("d")
    ev_t, ev_k, ev_v = array("q"), array("b"), array("d")
    commands: list[tuple[int, str, float | None]] = []
    safety: dict[str, array] = {k: array("d") for t in SAFETY for k in t.fields}
    seen_safety: set[str] = set()
    last_state_log = None
    decode = Decoder(reader)
    roles: dict[int, tuple] = {}  # channel -> (topic, is state, safety fields, command)
    bogie: dict[str, array] = {"trailing": array("d"), "frame": array("d")}
    bogie.update({name: array("d") for name in CAR_PARTS})
    imus: list[list[tuple[int, float]]] = [[], []]  # (stamp, lateral) of distinct samples
    for raw in reader.messages(_wanted):
        role = roles.get(raw.channel_id)
        if role is None:
            name = reader.topic_of(raw)
            role = roles[raw.channel_id] = (name, _is_state(name), _safety_fields(name),
                                            _command_kind(name), _is_float64(reader, raw),
                                            _bogie_role(name))
        topic, state, fields, kind, is_float, part = role
        log_time = raw.log_time
        if part:
            msg = decode(raw)
            if msg is None:
                continue
            if part.startswith("imu"):
                stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
                samples = imus[int(part[3])]
                if not samples or stamp > samples[-1][0]:  # a delay's repeats, re-offers
                    samples.append((stamp, float(msg.linear_acceleration.y)))
            elif part == "trailing" or CAR_PARTS.get(part) == 2:  # a wheelset's state
                bogie[part].extend((msg.position[_Y], msg.position[_YAW]))
            else:
                bogie[part].extend(msg.position[:3])
            continue
        if is_float:
            value = _float64(raw)
            if value is None:
                decode.failed.setdefault(topic, "a payload is no CDR float64")
                continue
            msg = _Float64(value)
        else:
            msg = decode(raw)
            if msg is None:
                continue
        if state:
            if len(msg.position) != 6 or len(msg.velocity) != 6:
                raise RecordingError(f"{path}: a wheelset_state has {len(msg.position)} "
                                     "positions, not the 6 of x y z roll yaw spin")
            ev_t.append(log_time)
            ev_k.append(0)
            ev_v.append(len(t_ns))
            t_ns.append(log_time)
            stamps.append(msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec)
            pos.extend(msg.position)
            vel.extend(msg.velocity)
            for values in safety.values():
                values.append(math.nan)
            last_state_log = log_time
            continue
        if fields is not None:
            if log_time == last_state_log:  # published right after its state
                data = list(msg.data) if len(fields) > 1 else [msg.data]
                for name, value in zip(fields, data):
                    safety[name][-1] = float(value)
                    seen_safety.add(name)
            continue
        if kind in ACTUATOR_FIELDS:
            vector, axis = ACTUATOR_FIELDS[kind]
            value = float(getattr(getattr(msg.wrench, vector), axis))
        else:
            value = None if kind == "reset" else float(msg.data)
        commands.append((log_time, kind, value))
        ev_t.append(log_time)
        ev_k.append(KINDS.index(kind))
        ev_v.append(math.nan if value is None else value)
    reader.decode_failures.update(decode.failed)
    lost = reader.lost
    meta = reader.metadata.get(META_START)
    if not meta or "configuration" not in meta:
        raise RecordingError(f"{path} has no hunting_ros configuration metadata: not a "
                             "sim_node recording (or its start was lost)")
    config, origin = _stored_config(path, meta, lost)
    if not len(t_ns):
        why = next((w for t, w in reader.decode_failures.items() if _is_state(t)), None)
        raise RecordingError(f"{path}: cannot decode its wheelset_state messages ({why})"
                             if why else f"{path} holds no wheelset_state messages")
    t = (np.frombuffer(t_ns, dtype=np.int64) - origin) * 1e-9
    speed = np.full(len(t), config.operating.speed)
    load = np.full(len(t), config.operating.axle_load)
    commands = [(c - origin, kind, value) for c, kind, value in commands]
    for stamp_ns, kind, value in commands:  # in recorded order: later ones win
        if kind in ("speed", "axle_load"):
            target = speed if kind == "speed" else load
            target[t * 1e9 >= stamp_ns - 1] = value
    return Run(config, t, np.frombuffer(pos).reshape(-1, 6), np.frombuffer(vel).reshape(-1, 6),
               speed, load, commands, np.frombuffer(ev_t, dtype=np.int64) - origin,
               np.frombuffer(ev_k, dtype=np.int8), np.frombuffer(ev_v),
               config.operating.time_step, origin,
               {k: np.frombuffer(v) for k, v in safety.items() if k in seen_safety},
               lost, reader.complete, np.frombuffer(stamps, dtype=np.int64),
               np.frombuffer(bogie["trailing"]).reshape(-1, 2),
               np.frombuffer(bogie["frame"]).reshape(-1, 3), _frame_imu(imus),
               _car_columns(bogie))


def _car_columns(parts: dict[str, array]) -> np.ndarray:
    """Run.car from the car's topics' values (empty unless each has the same count)."""
    blocks = [np.frombuffer(parts[name]).reshape(-1, n) for name, n in CAR_PARTS.items()]
    if len({len(b) for b in blocks}) != 1:
        return np.zeros((0, 10))
    return np.hstack(blocks)


def _frame_imu(imus: list[list[tuple[int, float]]]) -> np.ndarray:
    """(n, 2) lateral accelerations of the samples both frame IMUs have."""
    n = min(len(s) for s in imus)
    return np.array([[imus[0][k][1], imus[1][k][1]] for k in range(n)]).reshape(-1, 2)


def resimulate(run: Run) -> Resimulation:
    """Re-run the stored configuration through the recorded events; compare the states.

    :raises RecordingError: a stored command that is invalid, or a re-simulation beyond
        MAX_RESIM_STEPS (a stored time step far below the node's)
    """
    plant = Plant(run.config)
    stepper = plant.stepper
    dt_ns = int(round(run.time_step * 1e9))
    total = int(run.event_time.max()) // max(dt_ns, 1) if len(run.event_time) else 0
    if total > MAX_RESIM_STEPS:
        raise RecordingError(f"re-simulating {run.t[-1]:.0f} s at a time step of "
                             f"{run.time_step:g} s needs {total:.3g} steps, more than "
                             f"{MAX_RESIM_STEPS:.0e}: refused")
    steps, compared = 0, 0
    dev_y = dev_yaw = 0.0
    bogie = len(run.trailing) == len(run.t) and len(run.frame) == len(run.t) and len(run.t)
    car = bool(bogie) and len(run.car) == len(run.t)
    dev_bogie = 0.0 if bogie else -1.0
    for time_ns, kind, value in run.events:
        target = int(round(time_ns / dt_ns))
        if target > steps:
            if not plant.advance(target - steps)[0]:
                break
            steps = target
        if kind == "state":
            dev_y = max(dev_y, abs(stepper.lateral_displacement - run.y[value]))
            dev_yaw = max(dev_yaw, abs(stepper.yaw_angle - run.yaw[value]))
            if bogie:
                dev_bogie = max(dev_bogie, _bogie_deviation(stepper, run, value, car))
            compared += 1
        elif kind == "reset":
            plant.reset()
        else:
            try:
                if kind in ACTUATOR_FIELDS:
                    plant.command(kind, value)
                else:
                    stepper.set(kind, value)
            except ParameterError as exc:
                raise RecordingError(f"stored command at {time_ns * 1e-9:.3f} s is invalid: "
                                     f"{exc}") from None
    return Resimulation(compared, float(dev_y), float(dev_yaw), len(run.commands),
                        float(dev_bogie))


def _bogie_deviation(stepper, run: Run, index: int, car: bool = False) -> float:
    """The largest |difference| of the trailing wheelset's y, yaw (on the track) and the
    frame's y, yaw, roll between the stepper now and the recorded state ``index`` (the
    ``car``: also its trailing bogie's and car body's, ``outputs.car_coordinates``).
    """
    now = bogie_coordinates(stepper.out)
    recorded = (*run.trailing[index], *run.frame[index])
    if car:
        now += car_coordinates(stepper.state, stepper.out)
        recorded += tuple(run.car[index])
    return max(abs(float(a) - float(b)) for a, b in zip(now, recorded))
