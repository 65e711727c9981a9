"""The bag writer's bound on memory: a file holds at most ``max_chunks`` chunks."""

import struct

from hunting_ros.recording.reader import info, read_bag
from hunting_ros.recording.topics import BY_NAME
from hunting_ros.recording.writer import BagWriter


def _float64(value: float) -> bytes:
    """CDR of a std_msgs/Float64 (little-endian encapsulation, then the double)."""
    return b"\x00\x01\x00\x00" + struct.pack("<d", value)


def test_files_split_at_the_chunk_bound_and_every_message_reads_back(tmp_path):
    """Ten messages, a chunk flushed after each, at most three chunks a file: four files
    (3 + 3 + 3 + 1), one complete bag whose messages all read back in order.
    """
    topic = BY_NAME["lateral_displacement"]
    writer = BagWriter(tmp_path / "bag", max_chunks=3)
    writer.add_topic("/lateral_displacement", topic.type, topic.qos.offered_yaml)
    for k in range(10):
        writer.write("/lateral_displacement", _float64(k * 0.001), 1_000_000 * (k + 1))
        writer.flush()
    writer.close()
    assert [f["count"] for f in writer.files] == [3, 3, 3, 1]
    data = info(tmp_path / "bag")
    assert data.complete and not data.needs_repair and data.message_count == 10
    values = [struct.unpack_from("<d", m.data, 4)[0] for m in read_bag(tmp_path / "bag").messages]
    assert values == [k * 0.001 for k in range(10)]


def test_a_short_recording_stays_one_file(tmp_path):
    """Without splits asked for, a recording far below the bound is one file."""
    topic = BY_NAME["yaw_angle"]
    writer = BagWriter(tmp_path / "bag")
    writer.add_topic("/yaw_angle", topic.type, topic.qos.offered_yaml)
    for k in range(2000):
        writer.write("/yaw_angle", _float64(0.0), 1_000_000 * (k + 1))
        if k % 100 == 0:
            writer.flush()
    writer.close()
    assert len(writer.files) == 1 and writer.count == 2000
