"""
``hunting repair``: rewrite a killed, disk-full or damaged bag into a complete one.

What ``ros2 bag reindex`` and ``mcap recover`` do for their readers: every message the
crash-tolerant reader recovers is written again, in its original order with its original
bytes, schema text and QoS, into a new bag with zstd chunks, a summary section and
indexes (what rosbags, mcap's ``make_reader`` and Foxglove's indexed reader need), the
``rosbag2`` metadata record and a ``metadata.yaml`` whose counts are the file's. The MCAP
metadata (configuration, version) is kept, and a ``hunting_ros_repair`` record says what
was lost. Two streaming passes (topics and metadata first, then the messages): memory
stays bounded whatever the bag's size.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from . import RecordingError
from .reader import BagReader
from .results import Repair
from .writer import BagWriter


def default_output(run: str | Path) -> Path:
    """``RUN_repaired`` beside the bag folder or file."""
    run = Path(run)
    return run.with_name(f"{run.stem if run.is_file() else run.name}_repaired")


def _known_hashes(run: Path) -> dict[str, str]:
    """Topic -> RIHS01 type hash from the damaged bag's metadata.yaml, where it has one."""
    try:
        meta = yaml.safe_load((run / "metadata.yaml").read_text())
        return {t["topic_metadata"]["name"]: str(t["topic_metadata"].get(
            "type_description_hash", "")) for t in
            meta["rosbag2_bagfile_information"]["topics_with_message_count"]}
    except (OSError, yaml.YAMLError, KeyError, TypeError):
        return {}


def repair(run: str | Path, out: str | Path | None = None) -> Repair:
    """Rewrite ``run`` into the complete bag folder ``out`` (default ``RUN_repaired``).

    :returns: where it went, how many messages were recovered (per topic), and what the
        source had lost
    :raises RecordingError: ``out`` exists and is not empty, or nothing is readable
    """
    run = Path(run)
    out = Path(out) if out else default_output(run)
    survey = BagReader(run)
    for _ in survey.messages():  # pass 1: schemas, channels and metadata of every file
        pass
    hashes = _known_hashes(run) if run.is_dir() else {}
    metadata = {name: data for name, data in survey.metadata.items() if name != "rosbag2"}
    writer = BagWriter(out, metadata)
    topics_of = {}
    try:
        for cid, channel in survey.channels.items():
            schema = survey.schemas.get(channel.schema_id)
            if schema is None:
                continue  # a channel whose schema was lost cannot be written
            writer.add_topic(channel.topic, schema.name,
                             channel.metadata.get("offered_qos_profiles", ""),
                             definition_text=bytes(schema.data),
                             description_hash=hashes.get(channel.topic, ""))
            topics_of[cid] = channel.topic
        counts: dict[str, int] = {}
        source = BagReader(run)
        for msg in source.messages():  # pass 2: the messages, as they were
            topic = topics_of.get(msg.channel_id)
            if topic is None:
                continue
            writer.write(topic, msg.data, msg.log_time)
            counts[topic] = counts.get(topic, 0) + 1
        lost = source.lost
        writer.close({"hunting_ros_repair": {
            "source": str(run), "messages": str(sum(counts.values())),
            "lost": "\n".join(lost) or "nothing"}})
    except RecordingError:
        writer.abandon()
        raise
    return Repair(str(out), sum(counts.values()), counts, tuple(lost))
