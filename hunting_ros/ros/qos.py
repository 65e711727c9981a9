"""
QoS and message classes of the topic table (``recording.topics``) as rclpy objects.

The one place a QoS profile is built: sim_node, replay_node, the in-process tools and the
tests take theirs from here.
"""

from __future__ import annotations

import importlib

import yaml
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from ..recording import RecordingError
from ..recording.topics import LATCHED_1, OUTPUTS, RELIABLE_10, Qos, Topic

_RELIABILITY = {"reliable": ReliabilityPolicy.RELIABLE,
                "best_effort": ReliabilityPolicy.BEST_EFFORT}
_DURABILITY = {"volatile": DurabilityPolicy.VOLATILE,
               "transient_local": DurabilityPolicy.TRANSIENT_LOCAL}


def profile(qos: Qos) -> QoSProfile:
    """The rclpy profile of a table QoS."""
    return QoSProfile(depth=qos.depth, reliability=_RELIABILITY[qos.reliability],
                      durability=_DURABILITY[qos.durability])


RELIABLE = profile(RELIABLE_10)  # reliable, volatile, depth 10: commands and most outputs
LATCHED = profile(LATCHED_1)  # reliable, transient_local, depth 1: published on change


def message_class(type_name: str):
    """The generated class of 'pkg/msg/Type'."""
    pkg, kind, name = type_name.split("/")
    try:
        return getattr(importlib.import_module(f"{pkg}.{kind}"), name)
    except (ImportError, AttributeError) as exc:
        raise RecordingError(f"message type {type_name} is not installed: {exc}") from exc


def subscriber_view(topics: tuple[Topic, ...] = OUTPUTS) -> dict:
    """{name: (message class, QoS profile)} of ``topics`` (what a monitoring node
    subscribes to: ``inprocess.Probe``).
    """
    return {t.name: (message_class(t.type), profile(t.qos)) for t in topics}


def qos_from_metadata(text: str | None) -> QoSProfile:
    """QoS of a recorded ``offered_qos_profiles`` (reliable, volatile, 10 if absent)."""
    try:
        offered = yaml.safe_load(text)[0] if text else {}
    except (yaml.YAMLError, IndexError, TypeError, KeyError):
        offered = {}
    if not isinstance(offered, dict):
        offered = {}
    return profile(Qos("best_effort" if offered.get("reliability") == "best_effort"
                       else "reliable",
                       "transient_local" if offered.get("durability") == "transient_local"
                       else "volatile", int(offered.get("depth", 10) or 10)))
