"""Running a node as an executable: rclpy init, spin until a signal, orderly shutdown."""

from __future__ import annotations

import os
import sys
import threading
from collections.abc import Callable

import rclpy
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from ..model.config.params import ParameterError
from ..recording import RecordingError
from . import gcwatch, startup
from .live_view import LiveViewError
from .signals import catch_stop_signals


def spin_until_signal(node: Node, until: threading.Event | None = None,
                      stop: threading.Event | None = None) -> None:
    """Spin ``node`` until a stop signal, or until the ``until`` event is set.

    rclpy's own handlers shut the context down from another thread, which races with the
    executor's next wait set ("the given context is not valid", ros2/rclpy#398); here the
    signal only sets a flag and the loop ends between callbacks, so shutdown is orderly.
    """
    stop = stop or catch_stop_signals()
    executor = make_executor(node)
    executor.add_node(node)
    while not stop.is_set() and node.context.ok() and not (until and until.is_set()):
        executor.spin_once(timeout_sec=0.05)
    executor.remove_node(node)


def make_executor(node: Node):
    """The executor the node asks for (its ``executor_kind``: the ``executor``
    parameter): rclpy's SingleThreadedExecutor, or the experimental EventsExecutor of
    Jazzy (less CPU per timer tick, measured in bench/bench_node.py).
    """
    if getattr(node, "executor_kind", "single_threaded") == "events":
        from rclpy.experimental import EventsExecutor

        return EventsExecutor(context=node.context)
    return SingleThreadedExecutor(context=node.context)


def run_node(make_node: Callable[[], Node], name: str, args=None,
             stop: threading.Event | None = None) -> int:
    """Jazzy-form main: init, build, spin until a signal (or the node's ``finished``
    event), close the node (and so its recorder), shut down.

    The stop signals are caught before the node is built: a signal during start-up lets
    the start finish and then closes the node in order, so a recording is complete or was
    never begun. A bad parameter (the schema's check, or rclpy's own of a descriptor's
    range or type), an unusable recording or a live view that cannot start (its port
    taken): one error line, status 2.
    """
    stop = stop or catch_stop_signals()
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = None
    status = 0
    try:
        node = make_node()
        # what start-up made lives as long as the process: out of the collector's walks
        # (a full collection over it took 61 ms, gcwatch.py)
        gcwatch.freeze()
        if stop.is_set():
            node.get_logger().info("stopped during start-up: closing in order")
        spin_until_signal(node, until=getattr(node, "finished", None), stop=stop)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except startup.StartupStopped as exc:
        print(f"{name}: {exc}: stopped", file=sys.stderr)
    except (ParameterError, RecordingError, LiveViewError, InvalidParameterValueException,
            InvalidParameterTypeException) as exc:
        print(f"{name}: error: {exc}", file=sys.stderr)
        status = 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    if startup.still_loading():
        # a stop cut the kernels' loading short: its thread may sit in the compiler for
        # tens of seconds, and interpreter shutdown would wait for (or crash in) it; the
        # node is closed, numba's cache files are whole (startup.py)
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(status)
    return status
