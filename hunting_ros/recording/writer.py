"""
rosbag2-compatible MCAP bag writer for CDR bytes serialised by rclpy.

A bag is a folder with ``metadata.yaml`` and ``<name>_0.mcap`` (profile ``ros2``,
``ros2msg`` schemas with dependencies, ``cdr`` messages, ``offered_qos_profiles`` channel
metadata, zstd chunks). Crash tolerance: the open chunk is finished and flushed to the
file every ``flush_interval`` seconds of wall time (default 0.5 s), so after SIGKILL or
power loss at most that window of messages is lost and ``reader.read_bag`` recovers the
rest; ``close()`` (SIGINT/SIGTERM) writes the summary and the final metadata.yaml. Any
OSError (a full disk) is raised at once as RecordingError; what was flushed stays readable.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import yaml
from mcap.writer import CompressionType, Writer

from . import RecordingError
from .msgdefs import definition, type_hash

FLUSH_INTERVAL = 0.5  # [s wall] longest stretch of data held in memory
CHUNK_SIZE = 256 * 1024  # [bytes] uncompressed chunk size that also closes a chunk
# The MCAP writer keeps one chunk index (about 2.4 kB with this node's 19 channels,
# measured) per chunk of the open file until it writes the summary: a file is closed and
# the next begun after this many chunks, so memory stays bounded (about 10 MB) however
# long a run records; at real time that is a file every 34 min, unthrottled every ~1 GB
MAX_CHUNKS_PER_FILE = 4096
MESSAGE_OVERHEAD = 31  # [bytes] an MCAP message record's header (opcode, length, fields)
ROS_DISTRO = "jazzy"


def qos_yaml(reliability: str, durability: str, depth: int) -> str:
    """``offered_qos_profiles`` metadata string in the rosbag2 (Jazzy) YAML form."""
    infinite = {"sec": 2147483647, "nsec": 4294967295}
    profile = {"history": "keep_last", "depth": depth, "reliability": reliability,
               "durability": durability, "deadline": infinite, "lifespan": infinite,
               "liveliness": "automatic", "liveliness_lease_duration": infinite,
               "avoid_ros_namespace_conventions": False}
    return yaml.dump([profile], Dumper=_NoAliases, sort_keys=False)


class _NoAliases(yaml.SafeDumper):
    """YAML without &anchors (the QoS string is parsed by other tools too)."""

    def ignore_aliases(self, data):  # noqa: D401
        return True


class BagWriter:
    """Write one rosbag2 MCAP bag, optionally split into several files.

    :param folder: bag folder to create (must not exist, or be empty)
    :param metadata: MCAP metadata records written at the start of every file
    :param flush_interval: wall seconds between forced chunk flushes
    :param split_size: start a new file once the current one holds this many bytes (0: never)
    :param split_duration: start a new file once the current one spans this many seconds of
        log time (0: never); every file repeats the schemas, channels and metadata, so each
        stands alone
    :param max_chunks: start a new file after this many chunks (bounds the memory of the
        chunk index the MCAP summary needs; MAX_CHUNKS_PER_FILE)
    """

    def __init__(self, folder: str | Path, metadata: dict[str, dict[str, str]] | None = None,
                 flush_interval: float = FLUSH_INTERVAL, split_size: int = 0,
                 split_duration: float = 0.0, max_chunks: int = MAX_CHUNKS_PER_FILE) -> None:
        self.folder = Path(folder)
        try:
            if self.folder.exists() and not self.folder.is_dir():
                raise RecordingError(f"bag folder {self.folder} is a file, not a folder")
            if self.folder.is_dir() and any(self.folder.iterdir()):
                raise RecordingError(f"bag folder {self.folder} exists and is not empty: "
                                     "nothing is overwritten, choose another record_path")
            self.folder.mkdir(parents=True, exist_ok=True)
            probe = self.folder / ".hunting_ros_write_test"
            probe.write_bytes(b"")  # a read-only folder fails here, not at the first flush
            probe.unlink()
        except OSError as exc:
            raise RecordingError(f"cannot create bag {self.folder}: {exc}") from exc
        self._metadata = {name: {k: str(v) for k, v in data.items()}
                          for name, data in (metadata or {}).items()}
        self.flush_interval = flush_interval
        self.split_size = int(split_size)
        self.split_duration_ns = int(split_duration * 1e9)
        self.max_chunks = max_chunks
        self._topics: dict[str, dict] = {}
        self._definitions: dict[str, bytes] = {}
        self.files: list[dict] = []
        self._first = self._last = None
        self.count = 0
        self.closed = False
        self._open_file()
        self._write_metadata_yaml()

    @property
    def file_name(self) -> str:
        """Name of the file being written."""
        return self.files[-1]["path"]

    def _open_file(self) -> None:
        name = f"{self.folder.name}_{len(self.files)}.mcap"
        try:
            self._stream = open(self.folder / name, "wb")
            self._writer = Writer(self._stream, chunk_size=CHUNK_SIZE,
                                  compression=CompressionType.ZSTD)
            self._writer.start(profile="ros2", library="hunting_ros")
            for record, data in self._metadata.items():
                self._writer.add_metadata(record, data)
        except OSError as exc:
            raise RecordingError(f"cannot create {self.folder / name}: {exc}") from exc
        self.files.append({"path": name, "first": None, "last": None, "count": 0})
        self._chunks = 0  # chunks closed in this file (an estimate: see MAX_CHUNKS_PER_FILE)
        self._chunk_bytes = 0  # message bytes since the last flush
        self._channels: dict[str, int] = {}
        for topic in self._topics:
            self._register(topic)
        self._last_flush = time.monotonic()

    def _register(self, topic: str) -> None:
        entry = self._topics[topic]
        schema = self._writer.register_schema(entry["type"], "ros2msg",
                                              self._definitions[topic])
        self._channels[topic] = self._writer.register_channel(
            topic, "cdr", schema, {"offered_qos_profiles": entry["offered_qos_profiles"]})

    def add_topic(self, topic: str, type_name: str, qos: str,
                  definition_text: bytes | None = None, description_hash: str | None = None
                  ) -> None:
        """Register ``topic`` of ``type_name`` ('std_msgs/msg/Float64') with its QoS YAML.

        :param definition_text: the ros2msg schema; default from the message package
        :param description_hash: the RIHS01 type hash; default from the message package
        """
        if topic in self._topics:
            return
        self._topics[topic] = {"name": topic, "type": type_name, "serialization_format": "cdr",
                               "offered_qos_profiles": qos,
                               "type_description_hash": description_hash
                               if description_hash is not None else type_hash(type_name),
                               "count": 0}
        self._definitions[topic] = definition_text if definition_text is not None \
            else definition(type_name).encode()
        self._register(topic)

    def _due_split(self, log_time_ns: int) -> bool:
        current = self.files[-1]
        if not current["count"]:
            return False
        if self._chunks + self._chunk_bytes // CHUNK_SIZE >= self.max_chunks:
            return True
        if self.split_size and self._stream.tell() >= self.split_size:
            return True
        return bool(self.split_duration_ns
                    and log_time_ns - current["first"] >= self.split_duration_ns)

    def write(self, topic: str, data: bytes, log_time_ns: int) -> None:
        """Append one CDR message; flushes the chunk when ``flush_interval`` has passed."""
        if self.closed:
            raise RecordingError("bag is closed")
        try:
            if self._due_split(log_time_ns):
                self._finish_file()
                self._open_file()
                self._write_metadata_yaml()
            entry = self._topics[topic]
            self._writer.add_message(self._channels[topic], log_time_ns, data, log_time_ns,
                                     entry["count"])
            self._chunk_bytes += len(data) + MESSAGE_OVERHEAD
            entry["count"] += 1
            self.count += 1
            current = self.files[-1]
            current["count"] += 1
            current["first"] = log_time_ns if current["first"] is None else current["first"]
            current["last"] = log_time_ns
            self._first = log_time_ns if self._first is None else self._first
            self._last = log_time_ns
            if time.monotonic() - self._last_flush >= self.flush_interval:
                self.flush()
        except OSError as exc:
            raise RecordingError(f"writing {self.folder / self.file_name} failed: {exc}") from exc

    def maybe_flush(self) -> None:
        """Flush if ``flush_interval`` has passed since the last flush (call it often)."""
        if not self.closed and time.monotonic() - self._last_flush >= self.flush_interval:
            self.flush()

    def flush(self) -> None:
        """Finish the open chunk and push it to the file."""
        try:
            self._writer.flush()
        except OSError as exc:
            raise RecordingError(f"writing {self.folder / self.file_name} failed: {exc}") from exc
        self._last_flush = time.monotonic()
        # chunks closed so far in this file: the flushed ones and those the size closed
        self._chunks += 1 + self._chunk_bytes // CHUNK_SIZE
        self._chunk_bytes = 0

    def _finish_file(self, extra: dict[str, dict[str, str]] | None = None) -> None:
        for name, data in (extra or {}).items():
            self._writer.add_metadata(name, {k: str(v) for k, v in data.items()})
        self._writer.add_metadata("rosbag2", {"serialized_metadata": self._metadata_text()})
        self._writer.finish()
        self._stream.close()

    def close(self, extra_metadata: dict[str, dict[str, str]] | None = None) -> None:
        """Write the summary, the ``rosbag2`` metadata record and metadata.yaml."""
        if self.closed:
            return
        self.closed = True
        try:
            self._finish_file(extra_metadata)
            self._write_metadata_yaml()
        except OSError as exc:
            raise RecordingError(f"closing {self.folder} failed: {exc}") from exc

    def discard(self) -> None:
        """Remove what this writer created, before any message: a failed start leaves no
        half-made bag behind.
        """
        self.abandon()
        for f in self.files:
            (self.folder / f["path"]).unlink(missing_ok=True)
        (self.folder / "metadata.yaml").unlink(missing_ok=True)
        try:
            self.folder.rmdir()
        except OSError:
            pass

    def abandon(self) -> None:
        """Stop without writing more (after a write error); the file keeps what was flushed."""
        self.closed = True
        try:
            self._stream.close()
        except OSError:
            pass

    def _metadata_text(self) -> str:
        first = self._first or 0
        duration = (self._last or first) - first
        topics = [{"topic_metadata": {k: v for k, v in t.items() if k != "count"},
                   "message_count": t["count"]} for t in self._topics.values()]
        info = {"rosbag2_bagfile_information": {
            "version": 9, "storage_identifier": "mcap",
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": first},
            "message_count": self.count, "topics_with_message_count": topics,
            "compression_format": "", "compression_mode": "",
            "relative_file_paths": [f["path"] for f in self.files],
            "files": [{"path": f["path"], "starting_time": {
                "nanoseconds_since_epoch": f["first"] or 0}, "duration": {
                "nanoseconds": (f["last"] or 0) - (f["first"] or 0)},
                "message_count": f["count"]} for f in self.files],
            "custom_data": {"closed": json.dumps(self.closed)},
            "ros_distro": ROS_DISTRO}}
        return yaml.safe_dump(info, sort_keys=False)

    def _write_metadata_yaml(self) -> None:
        (self.folder / "metadata.yaml").write_text(self._metadata_text())
