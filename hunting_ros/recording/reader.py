"""
Streaming, crash-tolerant reader for rosbag2 MCAP bags (ours and other ros2 MCAP files).

The stock MCAP readers need the summary at the end of the file, which a killed recorder
never wrote. This one reads records from the start, one at a time, with bounded memory
whatever the file holds: a chunk is decompressed only if it declares at most
MAX_CHUNK bytes (32 MiB) and compresses no better than MAX_RATIO (1000:1, a
decompression bomb otherwise), its CRC is checked and its records are walked twice
(structure first, then messages one by one), so a damaged chunk is skipped whole and
reported; a record or chunk claiming more than is left is a truncation; after garbage
the reader resynchronises on the next plausible chunk. Any other record above
MAX_RECORD (16 MiB) is damage, never allocated. Special files (FIFOs, devices) are
refused before they are opened. Messages come out in file order (this project's writer
writes them in log-time order), split bags file by file; a file that is not MCAP is
reported and the others are read. Messages decode with mcap-ros2-support.
"""

from __future__ import annotations

import contextlib
import io
import os
import stat
import struct
import zlib
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import zstandard
from mcap.records import Schema

from . import RecordingError
from .results import FileInfo, RecordingInfo

MAGIC = b"\x89MCAP0\r\n"
MAX_RECORD = 16 * 1024 * 1024  # [bytes] larger non-chunk records are damage
MAX_CHUNK = 32 * 1024 * 1024  # [bytes] larger chunks (compressed or not) are damage
MAX_RATIO = 1000  # uncompressed / compressed above which a chunk over 1 MiB is a bomb
OP_HEADER, OP_FOOTER, OP_SCHEMA, OP_CHANNEL, OP_MESSAGE, OP_CHUNK = 1, 2, 3, 4, 5, 6
OP_METADATA, OP_DATA_END = 0x0C, 0x0F
KNOWN_OPS = set(range(1, 0x10))
FILE_IDS = 1 << 16  # channel and schema ids of file k are k * FILE_IDS + id
_BLOCK = 1 << 20  # [bytes] read size of the resynchronisation search


@dataclass(frozen=True)
class Channel:
    """A channel record (``id`` is unique over the files of a bag)."""

    id: int
    schema_id: int
    topic: str
    encoding: str
    metadata: dict


@dataclass(frozen=True)
class RawMessage:
    """A message record: CDR bytes as written."""

    channel_id: int
    sequence: int
    log_time: int  # [ns]
    publish_time: int  # [ns]
    data: bytes


@dataclass
class FileStatus:
    """What reading one file found."""

    path: Path
    footer: bool = False  # closed properly: footer and closing magic
    messages: int = 0
    lost: list[str] = field(default_factory=list)
    readable: bool = True  # an MCAP file at all


class _Cursor:
    """Reads fields of one record body (a bytes-like object) with bounds checks."""

    def __init__(self, buf, pos: int = 0, end: int | None = None) -> None:
        self.buf, self.pos = buf, pos
        self.end = len(buf) if end is None else end

    def take(self, n: int) -> bytes:
        if n < 0 or self.pos + n > self.end:
            raise ValueError("record runs past its end")
        out = bytes(self.buf[self.pos:self.pos + n])
        self.pos += n
        return out

    def u16(self) -> int:
        return struct.unpack("<H", self.take(2))[0]

    def u32(self) -> int:
        return struct.unpack("<I", self.take(4))[0]

    def u64(self) -> int:
        return struct.unpack("<Q", self.take(8))[0]

    def string(self) -> str:
        return self.take(self.u32()).decode("utf-8")

    def str_map(self) -> dict:
        stop = self.pos + self.u32()
        if stop > self.end:
            raise ValueError("map runs past its record")
        out = {}
        while self.pos < stop:
            key = self.string()
            out[key] = self.string()
        return out


def _regular_file(path: Path) -> int:
    """Size of ``path``, refusing anything but a regular file (a FIFO would block)."""
    try:
        info = os.stat(path)
    except OSError as exc:
        raise RecordingError(f"cannot read {path}: {exc}") from exc
    if not stat.S_ISREG(info.st_mode):
        raise RecordingError(f"{path} is not a regular file")
    return info.st_size


def mcap_files(run: str | Path) -> list[Path]:
    """The ``.mcap`` files of a bag folder (in split order) or a single file."""
    run = Path(run)
    if run.is_dir():
        def order(path: Path):  # name_0, name_1, ..., name_10 in split order
            stem, _, index = path.stem.rpartition("_")
            return (stem, int(index)) if index.isdigit() else (path.stem, -1)
        files = sorted(run.glob("*.mcap"), key=order)
        if not files:
            raise RecordingError(f"{run} holds no .mcap file")
        return files
    if not run.exists():
        raise RecordingError(f"no such recording: {run}")
    return [run]


class BagReader:
    """Stream the messages of a recording (bag folder or file), file by file.

    Schemas, channels, metadata and the damage found accumulate as the files are read:
    they are complete once :meth:`messages` has run to the end.

    :raises RecordingError: no recording there, or not one file is MCAP
    """

    def __init__(self, run: str | Path) -> None:
        self.run = Path(run)
        self.paths = mcap_files(run)
        self.schemas: dict[int, Schema] = {}
        self.channels: dict[int, Channel] = {}
        self.metadata: dict[str, dict[str, str]] = {}
        self.files: list[FileStatus] = []
        self.decode_failures: dict[str, str] = {}  # topic -> why it does not decode

    @property
    def lost(self) -> list[str]:
        """Every damage found, ``file: what`` (a single-file bag without the prefix), and
        every topic that does not decode.
        """
        many = len(self.paths) > 1
        return [f"{f.path.name}: {x}" if many else x for f in self.files for x in f.lost] + [
            f"topic {t}: cannot decode ({why}); its messages are skipped"
            for t, why in self.decode_failures.items()]

    @property
    def complete(self) -> bool:
        """Every file read was closed properly and nothing was lost."""
        return bool(self.files) and all(f.footer and not f.lost for f in self.files)

    def topic_of(self, message: RawMessage) -> str:
        """Topic name of ``message`` ('?' if its channel was lost)."""
        channel = self.channels.get(message.channel_id)
        return channel.topic if channel else "?"

    def messages(self, topics: Iterable[str] | Callable[[str], bool] | None = None
                 ) -> Iterator[RawMessage]:
        """Every readable message (of ``topics``: names, or a test of the name), file by
        file.
        """
        if topics is None or callable(topics):
            wanted = topics
        else:
            names = set(topics)
            wanted = names.__contains__
        self.files = []
        self._wanted_cache: dict[int, bool] = {}
        for index, path in enumerate(self.paths):
            status = FileStatus(path)
            self.files.append(status)
            try:
                yield from self._file(path, index, status, wanted)
            except RecordingError as exc:
                status.readable = False
                status.lost.append(str(exc))
        if not any(f.readable for f in self.files):
            raise RecordingError(self.files[0].lost[0] if len(self.files) == 1 else
                                 f"{self.run}: no file is readable MCAP ("
                                 + "; ".join(x for f in self.files for x in f.lost) + ")")

    # ----- one file -----
    def _file(self, path: Path, index: int, status: FileStatus, wanted) -> Iterator[RawMessage]:
        size = _regular_file(path)
        try:
            handle = open(path, "rb")
        except OSError as exc:
            raise RecordingError(f"cannot read {path}: {exc}") from exc
        with handle:
            if size < len(MAGIC) or handle.read(len(MAGIC)) != MAGIC:
                raise RecordingError(f"{path} is not an MCAP file (bad magic)")
            pos = len(MAGIC)
            base = index * FILE_IDS
            while pos < size:
                if size - pos < 9:
                    status.lost.append(f"truncated: {size - pos} bytes at offset {pos} are "
                                       "no record")
                    break
                handle.seek(pos)
                head = handle.read(9)
                opcode, length = head[0], struct.unpack_from("<Q", head, 1)[0]
                limit = MAX_CHUNK + 64 if opcode == OP_CHUNK else MAX_RECORD
                if opcode not in KNOWN_OPS or length > min(limit, size - pos - 9):
                    nxt = _resync(handle, pos, size)
                    if opcode in KNOWN_OPS and length <= limit and nxt is None:
                        status.lost.append(f"truncated: record at offset {pos} needs {length} "
                                           f"bytes, {size - pos - 9} left")
                    elif opcode in KNOWN_OPS and length > limit:
                        status.lost.append(f"damaged: record at offset {pos} claims {length} "
                                           f"bytes (cap {limit}); skipped")
                    else:
                        stop = nxt if nxt is not None else size
                        status.lost.append(f"damaged: {stop - pos} bytes at offset {pos} "
                                           "skipped")
                    if nxt is None:
                        break
                    pos = nxt
                    continue
                body = handle.read(length)
                try:
                    if opcode == OP_CHUNK:
                        for msg in _chunk(body, base, self, status):
                            if self._wants(wanted, msg):
                                yield msg
                    elif opcode == OP_FOOTER:
                        tail = handle.read(len(MAGIC) + 1)
                        if tail[:len(MAGIC)] != MAGIC:
                            status.lost.append(f"truncated: closing magic incomplete "
                                               f"({len(tail)} of {len(MAGIC)} bytes)")
                        else:
                            status.footer = True
                        break
                    else:
                        msg = _record(opcode, _Cursor(body), base, self)
                        if msg is not None:
                            status.messages += 1
                            if self._wants(wanted, msg):
                                yield msg
                except (ValueError, UnicodeDecodeError, struct.error,
                        zstandard.ZstdError) as exc:
                    status.lost.append(f"damaged record (opcode {opcode}) at offset {pos}: "
                                       f"{exc}")
                pos += 9 + length
            else:
                status.lost.append("file not closed (no footer): the tail after the last "
                                   "flushed chunk is missing")
            if not status.footer and not any("not closed" in x or "closing magic" in x
                                             for x in status.lost):
                status.lost.append("file not closed (no footer)")

    def _wants(self, wanted, msg: RawMessage) -> bool:
        """``wanted(topic)`` of the message's channel, asked once per channel."""
        if wanted is None:
            return True
        known = self._wanted_cache.get(msg.channel_id)
        if known is None:
            channel = self.channels.get(msg.channel_id)
            known = self._wanted_cache[msg.channel_id] = bool(channel and wanted(channel.topic))
        return known


def _record(opcode: int, body: _Cursor, base: int, reader: BagReader) -> RawMessage | None:
    """Apply a schema, channel or metadata record; return a message record's message."""
    if opcode == OP_SCHEMA:
        sid = base + body.u16()
        name, encoding = body.string(), body.string()
        reader.schemas[sid] = Schema(id=sid, name=name, encoding=encoding,
                                     data=body.take(body.u32()))
    elif opcode == OP_CHANNEL:
        cid, sid = base + body.u16(), base + body.u16()
        topic, encoding = body.string(), body.string()
        reader.channels[cid] = Channel(cid, sid, topic, encoding, body.str_map())
    elif opcode == OP_MESSAGE:
        cid, seq = base + body.u16(), body.u32()
        log_time, publish_time = body.u64(), body.u64()
        return RawMessage(cid, seq, log_time, publish_time, body.take(body.end - body.pos))
    elif opcode == OP_METADATA:
        name = body.string()
        reader.metadata[name] = body.str_map()
    return None


def _chunk(body: bytes, base: int, reader: BagReader, status: FileStatus
           ) -> Iterator[RawMessage]:
    """The messages of one chunk, checked whole before the first is given out."""
    cur = _Cursor(body)
    cur.u64()  # message start time
    cur.u64()  # message end time
    size = cur.u64()
    crc = cur.u32()
    compression = cur.string()
    data_len = cur.u64()
    if size > MAX_CHUNK:
        raise ValueError(f"chunk claims {size} bytes uncompressed (cap {MAX_CHUNK})")
    if size > (1 << 20) and size > MAX_RATIO * max(data_len, 1):
        raise ValueError(f"chunk of {data_len} bytes claims {size} uncompressed: a "
                         "decompression bomb")
    data = cur.take(data_len)
    if compression == "zstd":
        records = zstandard.ZstdDecompressor().decompress(data, max_output_size=size)
    elif compression == "":
        records = data
    else:
        raise ValueError(f"unsupported chunk compression {compression!r}")
    del data
    if len(records) != size or (crc and zlib.crc32(records) != crc):
        raise ValueError("chunk CRC or size mismatch")
    view = memoryview(records)
    end = len(records)
    pos = 0
    while pos < end:  # first walk the structure: a bad chunk yields nothing
        if end - pos < 9:
            raise ValueError("record inside a chunk runs past it")
        opcode, length = records[pos], struct.unpack_from("<Q", records, pos + 1)[0]
        pos += 9
        if length > end - pos:
            raise ValueError("record inside a chunk runs past it")
        if opcode == OP_MESSAGE:
            if length < 22:
                raise ValueError("message record too short")
        else:
            _record_check(opcode, _Cursor(view, pos, pos + length))
        pos += length
    pos = 0
    while pos < end:  # then give the messages out, one by one
        opcode, length = records[pos], struct.unpack_from("<Q", records, pos + 1)[0]
        pos += 9
        if opcode == OP_MESSAGE:
            cid, seq, log_time, publish_time = struct.unpack_from("<HIQQ", records, pos)
            status.messages += 1
            yield RawMessage(base + cid, seq, log_time, publish_time,
                             records[pos + 22:pos + length])
        else:
            _record(opcode, _Cursor(view, pos, pos + length), base, reader)
        pos += length


def _record_check(opcode: int, body: _Cursor) -> None:
    """Parse a schema, channel or metadata record without keeping it (the first walk)."""
    if opcode == OP_SCHEMA:
        body.u16()
        body.string()
        body.string()
        body.take(body.u32())
    elif opcode == OP_CHANNEL:
        body.u16()
        body.u16()
        body.string()
        body.string()
        body.str_map()
    elif opcode == OP_METADATA:
        body.string()
        body.str_map()


def _resync(handle, start: int, size: int) -> int | None:
    """Next offset after ``start`` that looks like the start of a chunk record: opcode 6,
    a length that fits the file, and a compression string "" or "zstd" where it belongs.
    The file is searched in blocks that overlap by the 64 bytes a chunk header needs.
    """
    pos = start + 1
    while pos < size:
        handle.seek(pos)
        block = handle.read(_BLOCK + 64)
        if len(block) < 45:
            return None
        limit = min(len(block), _BLOCK)
        at = block.find(bytes([OP_CHUNK]), 0, limit)
        while at >= 0:
            if at + 45 <= len(block):
                length = struct.unpack_from("<Q", block, at + 1)[0]
                comp_len = struct.unpack_from("<I", block, at + 9 + 28)[0]
                if 40 <= length <= min(MAX_CHUNK + 64, size - pos - at - 9) and \
                        comp_len in (0, 4) and bytes(block[at + 41:at + 41 + comp_len]) in (
                            b"", b"zstd"):
                    return pos + at
            at = block.find(bytes([OP_CHUNK]), at + 1, limit)
        pos += limit
    return None


@dataclass
class Recovered:
    """All of a recording in memory (replay and tests; the CLI streams instead)."""

    path: Path
    schemas: dict[int, Schema]
    channels: dict[int, Channel]
    messages: list[RawMessage]
    metadata: dict[str, dict[str, str]]
    lost: list[str]
    complete: bool

    def topic_of(self, message: RawMessage) -> str:
        """Topic name of ``message`` ('?' if its channel was lost)."""
        channel = self.channels.get(message.channel_id)
        return channel.topic if channel else "?"


def read_bag(run: str | Path, topics: Iterable[str] | None = None) -> Recovered:
    """Every message of a recording (of ``topics``, if given) in memory, in file order."""
    reader = BagReader(run)
    messages = list(reader.messages(topics))
    return Recovered(Path(run), reader.schemas, reader.channels, messages, reader.metadata,
                     reader.lost, reader.complete)


class Decoder:
    """Decodes raw messages with mcap-ros2-support, one decoder per channel; a channel
    whose schema or payloads do not decode is reported once and skipped.
    """

    def __init__(self, reader: BagReader | Recovered) -> None:
        from mcap_ros2.decoder import DecoderFactory

        self.reader = reader
        self._factory = DecoderFactory()
        self._decoders: dict[int, object] = {}
        self.failed: dict[str, str] = {}  # topic -> why it does not decode

    def __call__(self, msg: RawMessage):
        """The decoded message, or None if its channel does not decode."""
        channel = self.reader.channels.get(msg.channel_id)
        if channel is None or channel.topic in self.failed:
            return None
        try:
            decoder = self._decoders.get(msg.channel_id)
            if decoder is None:
                noise = io.StringIO()  # the vendored msg parser prints before it raises
                with contextlib.redirect_stderr(noise):
                    decoder = self._factory.decoder_for(
                        channel.encoding, self.reader.schemas.get(channel.schema_id))
                if decoder is None:
                    raise ValueError(f"no decoder for encoding {channel.encoding!r}")
                self._decoders[msg.channel_id] = decoder
            return decoder(msg.data)
        except Exception as exc:  # noqa: BLE001 - any malformed schema or payload
            self.failed[channel.topic] = f"{type(exc).__name__}: {exc}"
            return None


def decoded(reader: BagReader | Recovered,
            topics: Iterable[str] | Callable[[str], bool] | None = None
            ) -> Iterator[tuple[str, int, object]]:
    """(topic, log_time_ns, message) for every decodable message of ``topics``; a channel
    that does not decode is reported in the reader's loss list (once) and skipped.
    """
    if topics is None or callable(topics):
        wanted = topics
    else:
        wanted = set(topics).__contains__
    decoder = Decoder(reader)
    if isinstance(reader, Recovered):
        stream = (m for m in reader.messages if wanted is None or wanted(reader.topic_of(m)))
    else:
        stream = reader.messages(wanted)
    for msg in stream:
        value = decoder(msg)
        if value is not None:
            yield reader.topic_of(msg), msg.log_time, value
    if isinstance(reader, Recovered):
        reader.lost.extend(f"topic {t}: cannot decode ({why}); its messages are skipped"
                           for t, why in decoder.failed.items())
    else:
        reader.decode_failures.update(decoder.failed)


def info(run: str | Path) -> RecordingInfo:
    """Topics, counts, duration, completeness and damage of a recording (streamed)."""
    reader = BagReader(run)
    counts: dict[int, int] = {}
    first = last = None
    total = 0
    for msg in reader.messages():
        counts[msg.channel_id] = counts.get(msg.channel_id, 0) + 1
        first = msg.log_time if first is None else min(first, msg.log_time)
        last = msg.log_time if last is None else max(last, msg.log_time)
        total += 1
    topics: dict[str, dict] = {}
    for cid, n in counts.items():
        channel = reader.channels.get(cid)
        name = channel.topic if channel else "?"
        schema = reader.schemas.get(channel.schema_id) if channel else None
        entry = topics.setdefault(name, {"type": schema.name if schema else "?", "count": 0})
        entry["count"] += n
    return RecordingInfo(
        total, (last - first) / 1e9 if total else 0.0, topics, reader.complete,
        not reader.complete or _metadata_yaml_stale(reader.run, total), tuple(reader.lost),
        tuple(FileInfo(f.path.name, f.messages, f.footer, f.readable) for f in reader.files),
        reader.metadata.get("hunting_ros", {}))


def _metadata_yaml_stale(run: Path, total: int) -> bool:
    """Whether a bag folder's metadata.yaml is missing or counts other than the files."""
    if not run.is_dir():
        return False
    import yaml

    try:
        meta = yaml.safe_load((run / "metadata.yaml").read_text())
        return int(meta["rosbag2_bagfile_information"]["message_count"]) != total
    except (OSError, yaml.YAMLError, KeyError, TypeError, ValueError):
        return True
