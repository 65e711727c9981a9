"""rosbag2-compatible MCAP recording and crash-tolerant reading; no rclpy (DESIGN.md 5).

The node hands the writer CDR bytes from rclpy's serialiser; the reader decodes with
mcap-ros2-support. Message definitions and type hashes come from the message packages'
share folders (``.msg`` and ``.json``), located through AMENT_PREFIX_PATH.
"""


class RecordingError(Exception):
    """A recording cannot be written or read."""
