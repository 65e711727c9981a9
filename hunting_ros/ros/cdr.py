"""
CDR bytes of the tick-rate messages, packed directly: one ``struct`` call per message.

rclpy's ``serialize_message`` converts the Python message to C first and costs 12 µs for a
Float64 and 32 µs for a JointState on this kind of machine; the layout of these messages
is fixed for a run (the joint names, frame ids and array lengths never change), so each
becomes a :class:`Template`: the constant parts (encapsulation header, lengths, strings)
written once, the numbers packed per message. The encoding is XCDR1 little-endian as
rmw_fastrtps writes it (encapsulation ``00 01 00 00``; every primitive aligned to its size
counted from after the header; a string is its uint32 length with the terminating NUL,
then its bytes; a sequence its uint32 count, then its elements). Fast-CDR leaves
alignment padding uninitialised (bytes such as ``66 61 73 74``, "fast", appear in
``serialize_message`` output); here it is zero. test_cdr.py holds every template to
``serialize_message`` byte for byte outside the padding, and to ``deserialize_message``.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence

HEADER = b"\x00\x01\x00\x00"  # CDR little-endian encapsulation, no options


class Template:
    """A message layout: constants fixed at build time, numbers (slots) per message.

    Build it field by field in message order (``string``, ``u32``, ``f64``, ...), then
    :meth:`pack` the slot values in the order they were declared.
    """

    def __init__(self) -> None:
        self._fmt = ["<4s"]
        self._args: list = [HEADER]
        self._slots: list[int] = []
        self._size = 0  # payload bytes so far (alignment counts from after the header)
        self.padding: list[tuple[int, int]] = []  # (offset in the bytes, length)

    def _align(self, n: int) -> None:
        pad = -self._size % n
        if pad:
            self._fmt.append(f"{pad}x")
            self.padding.append((4 + self._size, pad))
            self._size += pad

    def _put(self, code: str, size: int, value=None, slot: bool = False) -> Template:
        self._align(size)
        self._fmt.append(code)
        if slot:
            self._slots.append(len(self._args))
        self._args.append(value)
        self._size += size
        return self

    def u32(self, value: int | None = None) -> Template:
        """A uint32: the constant ``value``, or a slot if None."""
        return self._put("I", 4, value, value is None)

    def i32(self, value: int | None = None) -> Template:
        """An int32: the constant ``value``, or a slot if None."""
        return self._put("i", 4, value, value is None)

    def f64(self, count: int = 1) -> Template:
        """``count`` float64 slots."""
        for _ in range(count):
            self._put("d", 8, None, True)
        return self

    def boolean(self) -> Template:
        """A bool slot (one byte)."""
        return self._put("?", 1, None, True)

    def string(self, text: str) -> Template:
        """A constant string."""
        data = text.encode("utf-8") + b"\x00"
        self.u32(len(data))
        self._fmt.append(f"{len(data)}s")
        self._args.append(data)
        self._size += len(data)
        return self

    def strings(self, texts: Sequence[str]) -> Template:
        """A constant sequence of strings."""
        self.u32(len(texts))
        for text in texts:
            self.string(text)
        return self

    def f64_sequence(self, count: int) -> Template:
        """A float64 sequence of ``count`` slots (never empty: Fast-DDS pads an empty one
        with 4 bytes that rosbags rejects).
        """
        if count < 1:
            raise ValueError("an empty float64 sequence is never published")
        return self.u32(count).f64(count)

    def stamp(self) -> Template:
        """builtin_interfaces/Time: int32 sec, uint32 nanosec slots."""
        return self.i32().u32()

    def header(self, frame_id: str) -> Template:
        """std_msgs/Header: the stamp slots, a constant frame id."""
        return self.stamp().string(frame_id)

    def end(self) -> Template:
        """Close the layout: Fast-CDR pads the message to a multiple of 4 bytes. Then
        :meth:`pack` becomes one ``struct.pack`` of the whole message with the constants
        bound in place (a function generated once per layout, as ``namedtuple`` makes its
        methods: 0.2 µs per Float64 here, against 0.6 µs through a bytearray copy).
        """
        self._align(4)
        namespace = {"_struct": struct.Struct("".join(self._fmt))}
        slots = set(self._slots)
        names = [f"v{k}" for k in range(len(self._slots))]
        args, k = [], 0
        for i, value in enumerate(self._args):
            if i in slots:
                args.append(names[k])
                k += 1
            else:
                namespace[f"c{i}"] = value
                args.append(f"c{i}")
        source = (f"def pack({', '.join(names)}):\n"
                  f"    return _struct.pack({', '.join(args)})\n")
        exec(source, namespace)  # noqa: S102 - built from this class's own names only
        self.pack = namespace["pack"]
        return self

    @property
    def slots(self) -> int:
        """How many values :meth:`pack` takes."""
        return len(self._slots)

    def pack(self, *values) -> bytes:
        """The message's bytes with ``values`` in the slots, in declaration order (set by
        :meth:`end`; a layout not yet ended cannot pack).
        """
        raise RuntimeError("Template.end() was not called")


def split_stamp(ns: int) -> tuple[int, int]:
    """(sec, nanosec) of a ROS time in nanoseconds."""
    return ns // 1_000_000_000, ns % 1_000_000_000


FLOAT64 = Template().f64().end()  # std_msgs/Float64
BOOL = Template().boolean().end()  # std_msgs/Bool
CLOCK = Template().stamp().end()  # rosgraph_msgs/Clock


def joint_state(names: Sequence[str], frame_id: str = "") -> Template:
    """sensor_msgs/JointState of fixed ``names``: stamp, then position, velocity and
    effort (len(names) each).
    """
    n = len(names)
    return (Template().header(frame_id).strings(names).f64_sequence(n).f64_sequence(n)
            .f64_sequence(n).end())


def wrench_stamped(frame_id: str) -> Template:
    """geometry_msgs/WrenchStamped: stamp, then force x y z and torque x y z."""
    return Template().header(frame_id).f64(6).end()


def float64_multi_array(dims: Sequence[tuple[str, int, int]], count: int,
                        data_offset: int = 0) -> Template:
    """std_msgs/Float64MultiArray with constant ``dims`` (label, size, stride) and
    ``count`` data slots.
    """
    t = Template().u32(len(dims))
    for label, size, stride in dims:
        t.string(label).u32(size).u32(stride)
    return t.u32(data_offset).f64_sequence(count).end()
