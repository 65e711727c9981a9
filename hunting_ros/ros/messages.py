"""
The messages of an instant: pure builders from the model's named snapshot to ROS messages.

No node, no publisher: :class:`TickMessages` turns a ``model.outputs.Snapshot`` and the
running-safety sample into the messages of the topic table's tick-rate topics, in the
order they are published and recorded; the markers are ``markers.py``'s, the diagnostics
``diagnostics.py``'s. The message objects are made once and updated in place.
"""

from __future__ import annotations

from builtin_interfaces.msg import Time
from geometry_msgs.msg import WrenchStamped
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Empty, Float64, Float64MultiArray, MultiArrayDimension

from ..model.outputs import COEFFICIENT_LABELS, JOINT_NAMES, Snapshot
from ..model.safety import SafetySample


def stamp(ns: int) -> Time:
    """A ROS time of nanoseconds on the ROS time line."""
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def flag(value: bool) -> Bool:
    """A std_msgs/Bool (flange_contact, running_safety/alarm)."""
    return Bool(data=bool(value))


def clock(at: Time) -> Clock:
    """A /clock message."""
    return Clock(clock=at)


def command(kind: str, value: float | None):
    """The message of an accepted command as it is recorded on its cmd/ topic."""
    return Empty() if kind == "reset" else Float64(data=float(value))


class TickMessages:
    """The tick-rate messages of the topic table (``recording.topics``, rate ``tick``)."""

    def __init__(self) -> None:
        self.state = JointState(name=list(JOINT_NAMES))
        self.left = WrenchStamped()
        self.left.header.frame_id = "wheel_left_contact"
        self.right = WrenchStamped()
        self.right.header.frame_id = "wheel_right_contact"
        self.ratio = Float64MultiArray()
        self.ratio.layout.dim = [MultiArrayDimension(label="y_over_q_left_right", size=2,
                                                     stride=2)]
        self.coefficients = Float64MultiArray()
        self.coefficients.layout.dim = [
            MultiArrayDimension(label="wheel_left_right", size=2, stride=8),
            MultiArrayDimension(label=",".join(COEFFICIENT_LABELS), size=4, stride=4)]

    def build(self, snap: Snapshot, sample: SafetySample, at: Time) -> list[tuple[str, object]]:
        """(topic, message) of one published instant, in publishing order."""
        state = self.state
        state.header.stamp = at
        state.position, state.velocity, state.effort = (list(snap.position),
                                                        list(snap.velocity), list(snap.effort))
        for wrench, contact in ((self.left, snap.left), (self.right, snap.right)):
            wrench.header.stamp = at
            wrench.wrench.force.x = contact.longitudinal_force
            wrench.wrench.force.y = contact.lateral_force
            wrench.wrench.force.z = contact.normal_load
            wrench.wrench.torque.z = contact.spin_moment
        self.coefficients.data = snap.coefficients
        self.ratio.data = list(sample.y_over_q)
        return [
            ("lateral_displacement", Float64(data=snap.lateral_displacement)),
            ("yaw_angle", Float64(data=snap.yaw_angle)),
            ("wheelset_state", state),
            ("creep_forces/left", self.left),
            ("creep_forces/right", self.right),
            ("creep_coefficients", self.coefficients),
            ("track/lateral_alignment", Float64(data=snap.track_alignment)),
            ("running_safety/y_over_q", self.ratio),
            ("running_safety/track_shift_force", Float64(data=sample.track_shift_force)),
            ("running_safety/instability_rms", Float64(data=sample.instability_rms)),
        ]
