"""
sim_node's start-up: the kernels loaded (on a first start compiled, tens of seconds) while
the node answers, and what comes meanwhile kept to apply once they are.

The node's publishers, subscriptions, parameter services and reset service exist before
the kernels are loaded. Parameter sets and commands that come early are validated as
always and, if good, accepted at once and kept in :class:`Pending`; a reset (service,
topic or live view) is kept too and its service call answered at once. Once the kernels
are loaded the node applies what was kept, in the order it came, before its first step;
nothing is refused for being early and no call waits for the compiler. /diagnostics
beats meanwhile (OK, "starting", how long, what is kept).

A stop signal while the kernels load ends the start-up within a spin (50 ms):
:func:`load_kernels` raises :class:`StartupStopped` and leaves the loading thread behind
(``runner.run_node`` then ends the process without waiting for it). numba writes each
cache file to a temporary name and renames it, the index last, so a compile cut short
leaves no half-written entry: the next start compiles what is missing.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

from rclpy.executors import SingleThreadedExecutor

from ..model.config.params import ParameterError
from ..model.safety import SafetyMonitor
from ..model.solve.integrate import Stepper
from ..recording.topics import COMMANDS, OUTPUTS
from . import diagnostics, signals

SPIN = 0.05  # [s] the executor's wait while the kernels load
KEPT_MESSAGE = "the kernels are loading: kept, applied once they are loaded (in order)"


class StartupStopped(Exception):
    """A stop signal came while the kernels were loading."""


class Pending:
    """Requests accepted before the kernels were loaded, in the order they came."""

    def __init__(self) -> None:
        self._items: list[tuple[str, str, object, str]] = []
        self.kept = 0  # ever kept (/diagnostics while starting)

    def keep(self, kind: str, name: str, value, source: str) -> None:
        """Keep a ``set`` of parameter ``name`` to ``value``, or a ``reset``."""
        self._items.append((kind, name, value, source))
        self.kept += 1

    def take(self) -> list[tuple[str, str, object, str]]:
        """Everything kept, oldest first; the queue is empty after."""
        items, self._items = self._items, []
        return items

    def __len__(self) -> int:
        return len(self._items)


def rates(publish_rate: float, marker_rate: float, dt: float) -> tuple[int, int, str]:
    """(steps per published instant, published instants per marker array or 0, a warning
    or "") of the node's rates on its time step.
    """
    steps = max(1, int(round(1.0 / (publish_rate * dt))))
    warning = ""
    if abs(steps * dt * publish_rate - 1.0) > 1e-6:
        warning = (f"publish_rate {publish_rate:g} Hz is not a whole number of time steps; "
                   f"publishing every {steps} steps ({1.0 / (steps * dt):g} Hz)")
    markers = 0 if marker_rate == 0 else max(1, int(round(1.0 / (marker_rate * steps * dt))))
    return steps, markers, warning


def banner(config, stepper, steps_per_publish: int, factor: float) -> str:
    """The line the node logs once it steps: what runs, at which rates."""
    from .. import __version__

    dt = config.operating.time_step
    return (f"hunting_ros {__version__}: {config.options.model} {config.options.contact}, "
            f"V = {stepper.speed:g} m/s, W_ext = {stepper.axle_load:g} N, time step "
            f"{dt * 1000:g} ms, publishing at {1.0 / (steps_per_publish * dt):g} Hz, "
            f"real-time factor {factor:g}")


def outputs(settings, model: str = ""):
    """The output rows of the topic table this node has: a row's ``condition`` true and its
    vehicle one the node's ``model`` has (``Topic.exists_for``).
    """
    return [t for t in OUTPUTS if (not t.condition or getattr(settings, t.condition))
            and t.exists_for(model)]


def subscribe(node) -> dict:
    """The node's subscriptions of the topic table's commands, by command."""
    from .qos import message_class, profile

    handlers = {"speed": lambda msg: node._command("speed", msg.data),
                "axle_load": lambda msg: node._command("axle_load", msg.data),
                "reset": lambda _msg: node.reset("cmd/reset"),
                "yaw_torque": lambda msg: node._control("on_actuator", "yaw_torque", msg),
                "lateral_force": lambda msg: node._control("on_actuator", "lateral_force",
                                                           msg),
                "step": lambda msg: node._control("on_step", msg)}
    return {kind: node.create_subscription(message_class(t.type), t.name, handlers[kind],
                                           profile(t.qos))
            for kind, t in COMMANDS.items()}


def build_model(config, steps_per_publish: int):
    """((the stepper, the running-safety monitor), whether a kernel was compiled): the
    stepper's kernels loaded or compiled (``load_kernels`` runs this on its thread).
    """
    stepper = Stepper(config)
    compiled = stepper.warm_up()
    try:
        safety = SafetyMonitor(config, steps_per_publish * config.operating.time_step,
                               stepper.speed, stepper.axle_load)
    except ValueError as error:
        raise ParameterError(f"`publish_rate` {config.node.publish_rate:g} Hz is too low for "
                             f"the instability criterion: {error}") from None
    return (stepper, safety), compiled


def load_kernels(node, build: Callable, beat: Callable[[dict, str], None],
                 stop: threading.Event | None, live=None):
    """Run ``build`` (-> (result, whether anything was compiled)) on a thread while
    ``node`` spins on its own executor: its services answer, its subscriptions take
    commands, ``beat(pairs, message)`` publishes /diagnostics at its rate.

    :param stop: abandons the start-up when set (default: the executable's stop signals)
    :raises StartupStopped: a stop came first (the thread is left to end with the process)
    :returns: ``build``'s result; its error re-raised here, in the node's thread
    """
    stop = stop or signals.requested()
    opt = node.config.options
    case = f"{opt.model} {opt.contact}"
    node.get_logger().info(f"loading the {case} kernels (a first start compiles them, "
                           "20-40 s; `hunting warmup` does it ahead)")
    built: dict = {}
    done = threading.Event()

    def run() -> None:
        try:
            built["result"], built["compiled"] = build()
        except BaseException as exc:  # re-raised below, in the node's thread
            built["error"] = exc
        finally:
            done.set()
    start = time.monotonic()
    thread = threading.Thread(target=run, name="sim_node kernels", daemon=True)
    thread.start()

    def publish() -> None:
        beat({"phase": "starting", "model": opt.model, "contact": opt.contact,
              "waiting_s": f"{time.monotonic() - start:.1f}",
              "kept_requests": str(node.pending.kept)}, diagnostics.starting(case))
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    timer = node.create_timer(1.0 / node.settings.diagnostics_rate, publish,
                              clock=node._steady)
    publish()
    try:
        while not done.is_set() and node.context.ok():
            if stop is not None and stop.is_set():
                abandoned.append(thread)
                raise StartupStopped(f"stopped while the {case} kernels were loading "
                                     f"({time.monotonic() - start:.1f} s in)")
            executor.spin_once(timeout_sec=SPIN)
            if live is not None:
                live.drain()  # the live view's requests: kept as the others
    finally:
        node.destroy_timer(timer)
        executor.remove_node(node)
        executor.shutdown()
    if not done.is_set():  # the context was shut down under us
        abandoned.append(thread)
        raise StartupStopped(f"the context ended while the {case} kernels were loading")
    error = built.get("error")
    if error is not None:
        raise error
    how = "compiled (first start)" if built["compiled"] else "loaded from the cache"
    node.get_logger().info(f"{case} kernels {how} in {time.monotonic() - start:.1f} s")
    return built["result"]


abandoned: list[threading.Thread] = []  # loading threads left running by a stop


def still_loading() -> bool:
    """Whether a loading thread abandoned by a stop is still running (in this process)."""
    return any(t.is_alive() for t in abandoned)
