"""
The messages of an instant: pure builders from the model's named snapshot to ROS messages.

No node, no publisher: :class:`TickMessages` turns a ``model.outputs.Snapshot`` and the
running-safety sample into the CDR bytes of the topic table's tick-rate topics, in the
order they are published and recorded; the markers are ``markers.py``'s, the diagnostics
``diagnostics.py``'s.
"""

from __future__ import annotations

from operator import attrgetter

from builtin_interfaces.msg import Time
from geometry_msgs.msg import WrenchStamped
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import (
    Bool,
    Empty,
    Float64,
    Float64MultiArray,
    MultiArrayDimension,
    MultiArrayLayout,
)

from ..model.safety import SafetySample
from ..model.vehicles.outputs import Applied, Snapshot
from ..recording.topics import TICK
from . import cdr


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


class Instant:
    """What one published instant shows, as the topic table's ``source`` paths name it:
    ``snap`` (the model's named snapshot), ``sample`` (the running-safety sample),
    ``applied`` (the actuators', ``outputs.Applied``) and ``imu`` (an :class:`ImuReading`);
    on the bogie (``vehicle`` :class:`BogieInstant`) also ``trailing``, ``trailing_sample``
    (its trailing wheelset's), ``frame`` (``outputs.FrameSnapshot``) and ``frame_sample``
    (``safety.FrameSample``); on the car (:class:`CarInstant`) these of its leading bogie,
    the same of its trailing bogie with ``rear`` for ``snap`` and the others prefixed
    ``rear_``, and ``body`` (the car body's ``outputs.FrameSnapshot``).
    """

    __slots__ = ("snap", "sample", "applied", "imu", "trailing", "trailing_sample", "frame",
                 "frame_sample", "rear", "rear_sample", "rear_trailing",
                 "rear_trailing_sample", "rear_frame", "rear_frame_sample", "body")

    def __init__(self, snap: Snapshot | None, sample: SafetySample | None,
                 applied: Applied | None = None, imu=None, vehicle=None) -> None:
        self.snap, self.sample, self.applied, self.imu = snap, sample, applied or NO_FORCE, imu
        if vehicle is not None:
            for name, value in zip(self.__slots__[4:], vehicle):
                setattr(self, name, value)


class BogieInstant(tuple):
    """The bogie's part of an instant: (trailing snapshot, its safety sample, frame
    snapshot, frame criterion sample).
    """

    __slots__ = ()
    model = "bogie"

    def drawn(self) -> tuple:
        """What the drawings draw of it (``drawings.py``): the trailing wheelset's and the
        frame's snapshots.
        """
        return self[0], self[2]


class CarInstant(tuple):
    """The car's part of an instant: its leading bogie's :class:`BogieInstant` values, then
    its trailing bogie's (leading wheelset's snapshot and safety sample, trailing
    wheelset's, frame snapshot, frame criterion sample), then the car body's snapshot.
    """

    __slots__ = ()
    model = "car"

    def drawn(self) -> tuple:
        """What the drawings draw of it: the leading bogie's trailing wheelset and frame,
        the trailing bogie's two wheelsets and frame, the car body (snapshots).
        """
        return self[0], self[2], self[4], self[6], self[8], self[10]


NO_FORCE = Applied()


class ImuReading:
    """An IMU sample as its message carries it: the values and the sensor's white-noise
    variances (the covariance diagonals; REP 145: orientation unknown, covariance[0] -1).
    """

    __slots__ = ("sample", "accel_variance", "gyro_variance")

    def __init__(self, sample, accel_variance: float, gyro_variance: float) -> None:
        self.sample = sample
        self.accel_variance, self.gyro_variance = accel_variance, gyro_variance

    def slots(self) -> tuple[float, ...]:
        """orientation, its covariance, angular_velocity, its covariance,
        linear_acceleration, its covariance: the 37 float64 of sensor_msgs/Imu.
        """
        a, g = self.accel_variance, self.gyro_variance
        return ((0.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
                + self.sample.angular_velocity + (g, 0.0, 0.0, 0.0, g, 0.0, 0.0, 0.0, g)
                + self.sample.linear_acceleration + (a, 0.0, 0.0, 0.0, a, 0.0, 0.0, 0.0, a))


# Per message type: (the CDR template of a row, the template's slot values of the row's
# source value at stamp sec, nanosec, the rclpy object of the same): one builder per type,
# so that a topic is one row of the table (recording/topics.py)
def _float64():
    return (lambda row: cdr.FLOAT64, lambda value, sec, nsec: (value,),
            lambda row, value, at: Float64(data=value))


def _joint_state():
    def obj(row, snap, at):
        msg = JointState(name=list(row.labels))
        msg.header.stamp, msg.header.frame_id = at, row.frame
        msg.position, msg.velocity, msg.effort = (list(snap.position), list(snap.velocity),
                                                  list(snap.effort))
        return msg
    return (lambda row: cdr.joint_state(row.labels, row.frame),
            lambda snap, sec, nsec: (sec, nsec, *snap.position, *snap.velocity,
                                     *snap.effort), obj)


def _wrench_stamped():
    def obj(row, contact, at):
        msg = WrenchStamped()
        msg.header.stamp, msg.header.frame_id = at, row.frame
        f, w = msg.wrench.force, msg.wrench.torque
        f.x, f.y, f.z, w.x, w.y, w.z = contact.wrench
        return msg
    return (lambda row: cdr.wrench_stamped(row.frame),
            lambda contact, sec, nsec: (sec, nsec, *contact.wrench), obj)


def _multi_array():
    def obj(row, values, at):
        return Float64MultiArray(
            layout=MultiArrayLayout(dim=[MultiArrayDimension(label=label, size=size,
                                                             stride=stride)
                                         for label, size, stride in row.layout]),
            data=list(values))
    return (lambda row: cdr.float64_multi_array(row.layout, row.layout[0][2]),
            lambda values, sec, nsec: tuple(values), obj)


def _imu():
    def obj(row, reading, at):
        msg = Imu()
        msg.header.stamp, msg.header.frame_id = at, row.frame
        values = reading.slots()
        q = msg.orientation
        q.x, q.y, q.z, q.w = values[:4]
        msg.orientation_covariance = list(values[4:13])
        w = msg.angular_velocity
        w.x, w.y, w.z = values[13:16]
        msg.angular_velocity_covariance = list(values[16:25])
        a = msg.linear_acceleration
        a.x, a.y, a.z = values[25:28]
        msg.linear_acceleration_covariance = list(values[28:37])
        return msg
    return (lambda row: cdr.Template().header(row.frame).f64(37).end(),
            lambda reading, sec, nsec: (sec, nsec, *reading.slots()), obj)


BUILDERS = {"std_msgs/msg/Float64": _float64(), "sensor_msgs/msg/JointState": _joint_state(),
            "geometry_msgs/msg/WrenchStamped": _wrench_stamped(),
            "std_msgs/msg/Float64MultiArray": _multi_array(), "sensor_msgs/msg/Imu": _imu()}


class Built:
    """One topic's message built by its type's builder from its row (a rate other than the
    tick's: the IMU's).
    """

    def __init__(self, row) -> None:
        self.row = row
        self.template = BUILDERS[row.type][0](row)
        self._slots = BUILDERS[row.type][1]
        self._source = attrgetter(row.source)

    def encode(self, instant: Instant, ns: int) -> bytes:
        """The CDR bytes of the message of ``instant`` stamped ``ns``."""
        return self.template.pack(*self._slots(self._source(instant), ns // 1_000_000_000,
                                               ns % 1_000_000_000))

    def object(self, instant: Instant, at: Time):
        """The same message as an rclpy object (test_cdr.py's reference)."""
        return BUILDERS[self.row.type][2](self.row, self._source(instant), at)


class TickMessages:
    """The tick-rate messages of the topic table (``recording.topics.TICK``), each built by
    the builder of its type from its row.

    :meth:`encode` packs each wanted one straight into its CDR bytes (``cdr.py``: what the
    node publishes, records and sends to the live view); :meth:`objects` builds the same
    messages as rclpy objects, the reference test_cdr.py holds the bytes to.
    """

    TOPICS = tuple(row.name for row in TICK)

    def __init__(self, rows=TICK) -> None:
        self.rows = tuple(rows)
        self.templates = {row.name: BUILDERS[row.type][0](row) for row in self.rows}
        self._encoders = [(row.name, self.templates[row.name].pack, attrgetter(row.source),
                           BUILDERS[row.type][1]) for row in self.rows]

    def encode(self, snap: Snapshot, sample: SafetySample, ns: int, wanted,
               applied: Applied | None = None, vehicle=None) -> list[tuple[str, bytes]]:
        """(topic, CDR bytes) of the ``wanted`` topics of one instant stamped ``ns``, in
        publishing order; nothing is built for the others (``vehicle``: the bogie's
        :class:`BogieInstant`, the car's :class:`CarInstant`).
        """
        sec, nsec = ns // 1_000_000_000, ns % 1_000_000_000
        instant = Instant(snap, sample, applied, vehicle=vehicle)
        return [(topic, pack(*slots(source(instant), sec, nsec)))
                for topic, pack, source, slots in self._encoders if topic in wanted]

    def objects(self, snap: Snapshot, sample: SafetySample, at: Time,
                applied: Applied | None = None, vehicle=None) -> list[tuple[str, object]]:
        """(topic, message) of one instant, in publishing order, as rclpy objects (a
        vehicle's rows only with its ``vehicle``).
        """
        instant = Instant(snap, sample, applied, vehicle=vehicle)
        model = getattr(vehicle, "model", "")
        return [(row.name, BUILDERS[row.type][2](row, attrgetter(row.source)(instant), at))
                for row in self.rows if row.exists_for(model)]
