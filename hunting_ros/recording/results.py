"""
The recording results: what ``info``, ``repair`` and ``resim`` found, as frozen records.

JSON keys as ``hunting info/repair/resim --json`` write them (``model.records``); the
text is ``analysis.report``'s.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..model.config.records import Record, key


@dataclass(frozen=True)
class FileInfo(Record):
    """One file of a bag."""

    path: str = key("path")  # the file name inside the bag folder
    messages: int = key("messages")
    closed: bool = key("closed")  # has its footer
    readable: bool = key("readable")


@dataclass(frozen=True)
class RecordingInfo(Record):
    """Topics, counts, duration, completeness and damage of a recording."""

    message_count: int = key("message_count")
    duration: float = key("duration_s")  # first to last log time [s]
    topics: dict = key("topics")  # name -> {"type": ..., "count": ...}
    complete: bool = key("complete")
    needs_repair: bool = key("needs_repair")
    lost: tuple[str, ...] = key("lost")
    files: tuple[FileInfo, ...] = key("files", item=FileInfo)
    configuration: dict = key("configuration")  # the hunting_ros metadata record


@dataclass(frozen=True)
class Repair(Record):
    """What ``hunting repair`` wrote."""

    out: str = key("out")  # the new bag folder
    messages: int = key("messages")
    topics: dict = key("topics")  # topic -> messages recovered
    lost: tuple[str, ...] = key("lost")  # what the source had lost


@dataclass(frozen=True)
class Resimulation(Record):
    """How far a re-simulation of a recording is from it."""

    samples: int = key("samples")  # states compared
    max_abs_y_deviation: float = key("max_abs_y_deviation_m")
    max_abs_yaw_deviation: float = key("max_abs_yaw_deviation_rad")
    commands: int = key("commands", default=0)  # recorded commands replayed
    # the bogie: the trailing wheelset's y, yaw and the frame's y, yaw, roll [m, rad]; the
    # car: also its trailing bogie's and car body's (written only for such a recording)
    max_abs_bogie_deviation: float = key("max_abs_bogie_deviation", default=-1.0,
                                         present=lambda r: r.max_abs_bogie_deviation >= 0.0)
