"""
Nodes in one process: private contexts, explicit executors, spinning until a condition.

Used by the demo, the tests and the benchmarks (which must not import from ``test/``).
Nothing here sleeps for a fixed time: every wait spins an executor until a condition holds
or a timeout passes, and says which.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager

import rclpy
from rclpy.executors import Executor, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter

from .qos import LATCHED, RELIABLE

__all__ = ["LATCHED", "RELIABLE", "Probe", "make_executor", "overrides", "ros_context",
           "spin_until"]


@contextmanager
def ros_context() -> Iterator[rclpy.Context]:
    """A private, initialised rclpy context, shut down on exit."""
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    try:
        yield ctx
    finally:
        rclpy.try_shutdown(context=ctx)


def make_executor(ctx: rclpy.Context, *nodes: Node) -> SingleThreadedExecutor:
    """A single-threaded executor in ``ctx`` with ``nodes`` added."""
    executor = SingleThreadedExecutor(context=ctx)
    for node in nodes:
        executor.add_node(node)
    return executor


def spin_until(
    executor: Executor, predicate: Callable[[], object], timeout: float, step: float = 0.02
) -> bool:
    """Spin ``executor`` until ``predicate()`` is true or ``timeout`` wall seconds pass.

    :returns: whether the predicate came true
    """
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        executor.spin_once(timeout_sec=step)
    return bool(predicate())


def overrides(**values: object) -> list[Parameter]:
    """Parameter overrides for ``Node(parameter_overrides=...)``."""
    return [Parameter(k, value=v) for k, v in values.items()]


class Probe:
    """A node that keeps every message of the given topics: ``{topic: [(msg, wall s)]}``.

    :param topics: topic -> (message class, QoS profile)
    """

    def __init__(self, ctx: rclpy.Context, topics: dict, name: str = "probe") -> None:
        self.node = Node(name, context=ctx)
        self.msgs: dict[str, list] = {t: [] for t in topics}
        for topic, (msg_type, qos) in topics.items():
            self.node.create_subscription(msg_type, topic, self._store(topic), qos)

    def _store(self, topic: str) -> Callable[[object], None]:
        def callback(msg: object) -> None:
            self.msgs[topic].append((msg, time.monotonic()))

        return callback

    def last(self, topic: str):
        """Latest message on ``topic`` (None before the first)."""
        return self.msgs[topic][-1][0] if self.msgs[topic] else None

    def count(self, topic: str) -> int:
        """Messages received on ``topic`` so far."""
        return len(self.msgs[topic])
