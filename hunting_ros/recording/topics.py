"""
The topic table: every topic of sim_node once (DESIGN.md section 4), read by all who need it.

sim_node creates its publishers and subscriptions from it, the recorder registers its
channels from it, the run loader finds states, commands and running-safety samples by it,
replay and the docs list it, and test_topics.py holds DESIGN.md's table to it. Types are
ROS type names and QoS plain values, so the table needs no ROS: ``ros/qos.py`` turns them
into rclpy objects. A tick-rate row names what it carries (``source``: an attribute of the
instant, ``ros/messages.Instant``) and, by type, its frame or array layout, so that
``ros/messages.py`` builds it with the builder of its type: adding a topic of a type the
node already publishes is one row here.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from ..model.vehicles.outputs import COEFFICIENT_LABELS, FRAME_JOINTS, JOINT_NAMES
from .writer import qos_yaml


@dataclass(frozen=True)
class Qos:
    """A QoS profile as values (keep-last history)."""

    reliability: str  # reliable | best_effort
    durability: str  # volatile | transient_local
    depth: int

    @property
    def offered_yaml(self) -> str:
        """The rosbag2 ``offered_qos_profiles`` channel metadata of this profile."""
        return qos_yaml(self.reliability, self.durability, self.depth)

    @property
    def text(self) -> str:
        """As DESIGN.md section 4 writes it: 'reliable, volatile, 10'."""
        return f"{self.reliability}, {self.durability}, {self.depth}"


RELIABLE_10 = Qos("reliable", "volatile", 10)
LATCHED_1 = Qos("reliable", "transient_local", 1)


@dataclass(frozen=True)
class Topic:
    """One topic of sim_node."""

    name: str  # relative (namespaced, remappable) unless it starts with /
    type: str  # ROS type name, e.g. std_msgs/msg/Float64
    qos: Qos
    direction: str  # out (published) | in (subscribed)
    content: str  # what it carries, with its unit
    command: str = ""  # an input: the run-time setting it commands (speed, axle_load, reset)
    fields: tuple[str, ...] = ()  # running-safety values it carries, in order (run loader)
    rate: str = "tick"  # out: tick (publish_rate) | marker (marker_rate) | diagnostics |
    #                     change (published when its value changes) | clock | imu (imu_rate)
    condition: str = ""  # a node setting that must be true for it to exist
    source: str = ""  # tick: what it carries, an attribute path of the instant
    #                   (ros/messages.Instant: "snap.yaw_angle", "sample.y_over_q")
    frame: str = ""  # the header's frame_id (stamped types)
    labels: tuple[str, ...] = ()  # JointState: the joints' names
    layout: tuple[tuple[str, int, int], ...] = ()  # Float64MultiArray: (label, size, stride)
    vehicle: str = ""  # the vehicle it exists for ("": every model; "bogie": the bogie and
    #                    the car, whose leading bogie it then carries; "car": the car only)

    @property
    def short_type(self) -> str:
        """'std_msgs/Float64', as DESIGN.md writes types."""
        pkg, _, name = self.type.split("/")
        return f"{pkg}/{name}"

    def exists_for(self, model: str) -> bool:
        """Whether a node of ``model`` has this topic."""
        return not self.vehicle or model in MODELS_OF[self.vehicle]

    def matches(self, recorded: str) -> bool:
        """Whether a recorded (fully qualified) topic name is this topic in any namespace."""
        if self.name.startswith("/"):
            return recorded == self.name
        return recorded == "/" + self.name or recorded.endswith("/" + self.name)


MODELS_OF = {"bogie": ("bogie", "car"), "car": ("car",)}  # the models of a row's vehicle


def _out(name: str, type_: str, content: str, qos: Qos = RELIABLE_10, **kw) -> Topic:
    return Topic(name, type_, qos, "out", content, **kw)


FLOAT64 = "std_msgs/msg/Float64"
MULTI = "std_msgs/msg/Float64MultiArray"
WRENCH = "geometry_msgs/msg/WrenchStamped"


def _in(name: str, type_: str, content: str, command: str) -> Topic:
    return Topic(name, type_, RELIABLE_10, "in", content, command=command)


TOPICS = (
    _in("cmd/speed", FLOAT64, "forward speed V [m/s]", "speed"),
    _in("cmd/axle_load", FLOAT64, "external vertical load W_ext [N]", "axle_load"),
    _in("cmd/reset", "std_msgs/msg/Empty", "back to the initial state (as the reset service)",
        "reset"),
    _in("cmd/yaw_torque", WRENCH, "yaw torque command for the wheelset's actuator, "
        "torque.z [N m] (the other components 0); stamped with the instant it answers",
        "yaw_torque"),
    _in("cmd/lateral_force", WRENCH, "lateral force command for the wheelset's actuator, "
        "force.y [N] (the other components 0); stamped with the instant it answers",
        "lateral_force"),
    _in("cmd/step", "std_msgs/msg/UInt32", "stepping lockstep: advance this many control "
        "periods", "step"),
    _out("lateral_displacement", FLOAT64, "y on the track [m]",
         source="snap.lateral_displacement"),
    _out("yaw_angle", FLOAT64, "psi to the track tangent [rad]", source="snap.yaw_angle"),
    _out("wheelset_state", "sensor_msgs/msg/JointState", "stamped; every generalised "
         "coordinate of the model with position and velocity; arrays never empty",
         source="snap", labels=JOINT_NAMES),
    _out("creep_forces/left", WRENCH, "frame wheel_left_contact: force.x longitudinal and "
         "force.y lateral creep force [N], force.z normal load [N], torque.z spin moment "
         "[N m]", source="snap.left", frame="wheel_left_contact"),
    _out("creep_forces/right", WRENCH, "frame wheel_right_contact, as the left",
         source="snap.right", frame="wheel_right_contact"),
    _out("creep_coefficients", MULTI, "f11, f12, f22, f33 of the left then the right wheel "
         "(labelled layout)", source="snap.coefficients",
         layout=(("wheel_left_right", 2, 8), (",".join(COEFFICIENT_LABELS), 4, 4))),
    _out("flange_contact", "std_msgs/msg/Bool", "published on change", LATCHED_1,
         rate="change"),
    _out("actuators/applied", WRENCH, "what the actuators apply to the wheelset: force.y "
         "lateral force [N], torque.z yaw torque [N m]", source="applied",
         frame="wheelset"),
    _out("axle_box/imu", "sensor_msgs/msg/Imu", "the axle box's IMU at imu_rate: "
         "linear_acceleration (specific force) [m/s^2] and angular_velocity [rad/s] in the "
         "frame axle_box, orientation unknown (REP 145); stamped with the measured instant",
         source="imu", frame="axle_box", rate="imu"),
    _out("track/lateral_alignment", FLOAT64, "track irregularity (lateral alignment) at the "
         "wheelset [m]", source="snap.track_alignment"),
    _out("running_safety/y_over_q", MULTI, "Y/Q of the left, then the right wheel [-]",
         fields=("y_over_q_left", "y_over_q_right"), source="sample.y_over_q",
         layout=(("y_over_q_left_right", 2, 2),)),
    _out("running_safety/track_shift_force", FLOAT64, "sum Y, sum of the lateral wheel forces "
         "on the axle [N]", fields=("track_shift_force",), source="sample.track_shift_force"),
    _out("running_safety/instability_rms", FLOAT64, "sliding r.m.s. of sum Y band-passed "
         "around the hunting frequency (EN 14363 / UIC 518) [N]",
         fields=("instability_rms",), source="sample.instability_rms"),
    _out("running_safety/alarm", "std_msgs/msg/Bool", "true while any running-safety limit is "
         "exceeded (which: on /diagnostics)", LATCHED_1, rate="change"),
    _out("wheelset_markers", "visualization_msgs/msg/MarkerArray", "rails, axle and wheels, "
         "contact and force arrows in the frame track, lateral motion exaggerated",
         rate="marker"),
    _out("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", "~1 Hz and on change: OK / "
         "WARN flange contact / ERROR; speed, load, real-time factor, overruns, refusals, "
         "recorder state", rate="diagnostics"),
    _out("/clock", "rosgraph_msgs/msg/Clock", "sim time", rate="clock",
         condition="publish_clock"),
)


# ----- the bogie (issue 34): the rows above carry its leading wheelset; the trailing one
# has the same under trailing/, the frame its state, an IMU above each wheelset and EN
# 14363's frame criterion -----
TRAILING_PREFIX = "trailing/"
_TRAILING_OF = ("lateral_displacement", "yaw_angle", "wheelset_state", "creep_forces/left",
                "creep_forces/right", "creep_coefficients", "track/lateral_alignment",
                "running_safety/y_over_q", "running_safety/track_shift_force",
                "running_safety/instability_rms")


def _trailing(row: Topic) -> Topic:
    """The trailing wheelset's copy of a leading wheelset's row."""
    source = row.source.replace("snap", "trailing", 1).replace("sample.", "trailing_sample.", 1)
    return replace(row, name=TRAILING_PREFIX + row.name, source=source,
                   content=f"the bogie's trailing wheelset: {row.content}",
                   fields=tuple(f"trailing_{f}" for f in row.fields),
                   frame=f"trailing_{row.frame}" if row.frame else "", vehicle="bogie")


_ROWS = {t.name: t for t in TOPICS}
_IMU_CONTENT = ("the bogie frame's IMU above the {} wheelset at imu_rate: linear_acceleration "
                "(specific force) [m/s^2] and angular_velocity [rad/s] in the frame axes "
                "{}, orientation unknown (REP 145); stamped with the measured instant")
BOGIE_TOPICS = tuple(_trailing(_ROWS[name]) for name in _TRAILING_OF) + (
    _out("frame/state", "sensor_msgs/msg/JointState", "stamped; the bogie frame's lateral "
         "[m], yaw and roll [rad] with velocities and effort (m a, I alpha)",
         source="frame", labels=FRAME_JOINTS, vehicle="bogie"),
    _out("frame/imu_leading", "sensor_msgs/msg/Imu",
         _IMU_CONTENT.format("leading", "frame_imu_leading"), source="imu",
         frame="frame_imu_leading", rate="imu", vehicle="bogie"),
    _out("frame/imu_trailing", "sensor_msgs/msg/Imu",
         _IMU_CONTENT.format("trailing", "frame_imu_trailing"), source="imu",
         frame="frame_imu_trailing", rate="imu", vehicle="bogie"),
    _out("running_safety/frame_acceleration_rms", MULTI, "EN 14363 frame criterion: sliding "
         "r.m.s. over 100 m (every 10 m) of the lateral acceleration above the leading, then "
         "the trailing wheelset, band-passed f0 +- 2 Hz [m/s^2]; limit (12 - m_b/5)/2",
         fields=("frame_rms_leading", "frame_rms_trailing"), source="frame_sample.rms",
         layout=(("frame_rms_leading_trailing", 2, 2),), vehicle="bogie"),
)


# ----- the car (issue 35): the rows above carry its leading bogie; the trailing bogie has
# the same under rear_bogie/ (its leading wheelset's the wheelset's rows, its trailing
# wheelset's the trailing/ rows, its frame's), the car body its state -----
REAR_PREFIX = "rear_bogie/"
_REAR_SOURCE = {"snap": "rear", "sample": "rear_sample", "trailing": "rear_trailing",
                "trailing_sample": "rear_trailing_sample", "frame": "rear_frame",
                "frame_sample": "rear_frame_sample", "imu": "imu"}


def _rear(row: Topic) -> Topic:
    """The car's trailing bogie's copy of a row of its leading bogie."""
    head, dot, rest = row.source.partition(".")
    return replace(row, name=REAR_PREFIX + row.name, source=_REAR_SOURCE[head] + dot + rest,
                   content=f"the car's trailing bogie: {row.content}",
                   fields=tuple(f"rear_{f}" for f in row.fields),
                   frame=f"rear_{row.frame}" if row.frame else "", vehicle="car")


CAR_TOPICS = tuple(_rear(_ROWS[name]) for name in _TRAILING_OF) + tuple(
    _rear(row) for row in BOGIE_TOPICS) + (
    _out("car_body/state", "sensor_msgs/msg/JointState", "stamped; the car body's lateral "
         "[m], yaw and roll [rad] with velocities and effort (m a, I alpha)",
         source="body", labels=FRAME_JOINTS, vehicle="car"),
)
_at = next(i for i, t in enumerate(TOPICS) if t.name == "wheelset_markers")
TOPICS = TOPICS[:_at] + BOGIE_TOPICS + CAR_TOPICS + TOPICS[_at:]
BY_NAME = {t.name: t for t in TOPICS}
OUTPUTS = tuple(t for t in TOPICS if t.direction == "out")
COMMANDS = {t.command: t for t in TOPICS if t.command}
STATE = BY_NAME["wheelset_state"]
TRAILING_STATE = BY_NAME["trailing/wheelset_state"]
FRAME_STATE = BY_NAME["frame/state"]
SAFETY = tuple(t for t in TOPICS if t.fields)
TICK = tuple(t for t in OUTPUTS if t.rate == "tick")  # built each published instant


def topic_of(recorded: str) -> Topic | None:
    """The table's topic of a recorded (fully qualified) name, in any namespace: the
    longest row that matches (``/ns/trailing/yaw_angle`` is ``trailing/yaw_angle``, not
    ``yaw_angle`` in the namespace ``/ns/trailing``).
    """
    found = [t for t in TOPICS if t.matches(recorded)]
    return max(found, key=lambda t: len(t.name)) if found else None


def markdown_table() -> str:
    """The table in DESIGN.md section 4's form (docs/TOPICS.md)."""
    lines = ["| topic | dir | type | QoS | content |", "|---|---|---|---|---|"]
    for t in TOPICS:
        extra = f"; when `{t.condition}` is true" if t.condition else ""
        models = " or ".join(f"`{m}`" for m in MODELS_OF.get(t.vehicle, ()))
        extra += f"; `model:` {models} only" if t.vehicle else ""
        lines.append(f"| `{t.name}` | {t.direction} | {t.short_type} | {t.qos.text} | "
                     f"{t.content}{extra} |")
    return "\n".join(lines) + "\n"
