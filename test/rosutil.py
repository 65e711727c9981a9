"""Helpers for node tests: private contexts, spinning until a condition, probe nodes."""

from __future__ import annotations

import time
from contextlib import contextmanager

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


@contextmanager
def ros_context():
    """A private rclpy context, shut down on exit."""
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    try:
        yield ctx
    finally:
        rclpy.try_shutdown(context=ctx)


def spin_until(executor, predicate, timeout: float, step: float = 0.02) -> bool:
    """Spin ``executor`` until ``predicate()`` is true or ``timeout`` wall seconds pass."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        executor.spin_once(timeout_sec=step)
    return predicate()


def overrides(**values) -> list[Parameter]:
    """Parameter overrides for SimNode(parameter_overrides=...)."""
    return [Parameter(k, value=v) for k, v in values.items()]


class Probe:
    """A node that records every message on the given topics: {topic: [(msg, wall time)]}."""

    def __init__(self, ctx, topics: dict, name: str = "probe") -> None:
        self.node = Node(name, context=ctx)
        self.msgs: dict[str, list] = {t: [] for t in topics}
        for topic, (msg_type, qos) in topics.items():
            self.node.create_subscription(msg_type, topic, self._store(topic), qos)

    def _store(self, topic):
        def callback(msg):
            self.msgs[topic].append((msg, time.monotonic()))
        return callback

    def last(self, topic):
        """Latest message on ``topic`` (None before the first)."""
        return self.msgs[topic][-1][0] if self.msgs[topic] else None


def make_executor(ctx, *nodes) -> SingleThreadedExecutor:
    """A single-threaded executor in ``ctx`` with ``nodes`` added."""
    executor = SingleThreadedExecutor(context=ctx)
    for node in nodes:
        executor.add_node(node)
    return executor
