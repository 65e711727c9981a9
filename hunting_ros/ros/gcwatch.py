"""Python's garbage collector seen from a real-time node: its pauses counted and timed.

A full collection (generation 2) walks every tracked object: in a node's process about
160 000 (rclpy, numba, the model's tables), 61 ms on this project's 2-core machine
(2026-12-22), sixty ticks at 1 kHz. ``runner.run_node`` therefore freezes what start-up
made (``gc.freeze``: the collector no longer walks it; 0.00 ms after), and the node
reports here what the collector still costs (/diagnostics: ``gc_collections``,
``gc_full_collections``, ``gc_pause_max_ms``, ``gc_pause_total_ms``,
``gc_frozen_objects``). Full collections
are rare in a steady run: ``python -m hunting_ros.ros.sim_node`` at 1 kHz publishing for
61 s made 17 collections, none full, the longest 0.35 ms with the start-up frozen and
0.87 ms without (one run each, 2026-12-22). The frozen count is taken once, when
:func:`freeze` freezes: ``gc.get_freeze_count`` walks the whole frozen list (34 ms in the
car's node, 2026-12-24: asked at every /diagnostics beat it stalled 34 ticks a second at
1 kHz). No rclpy: the node holds one.
"""

from __future__ import annotations

import gc
import time

_FROZEN = [0]  # objects frozen by :func:`freeze` (its count when it froze)


def freeze() -> int:
    """``gc.freeze()`` what exists now and note how many objects are frozen (returned)."""
    gc.freeze()
    _FROZEN[0] = gc.get_freeze_count()
    return _FROZEN[0]


class GcWatch:
    """Times every collection from its creation to ``close`` (``gc.callbacks``)."""

    def __init__(self) -> None:
        self.collections = [0, 0, 0]  # per generation
        self.pause_max = 0.0  # [s] the longest collection
        self.pause_total = 0.0  # [s]
        self._started = None
        gc.callbacks.append(self._callback)

    def _callback(self, phase: str, info: dict) -> None:
        if phase == "start":
            self._started = time.perf_counter()
            return
        if self._started is None:  # created during a collection
            return
        pause = time.perf_counter() - self._started
        self._started = None
        self.collections[min(int(info.get("generation", 0)), 2)] += 1
        self.pause_total += pause
        self.pause_max = max(self.pause_max, pause)

    def pairs(self) -> dict[str, str]:
        """The /diagnostics values."""
        return {"gc_full_collections": str(self.collections[2]),
                "gc_collections": str(sum(self.collections)),
                "gc_pause_max_ms": f"{1000 * self.pause_max:.2f}",
                "gc_pause_total_ms": f"{1000 * self.pause_total:.2f}",
                "gc_frozen_objects": str(_FROZEN[0])}

    def close(self) -> None:
        """Stop timing (idempotent)."""
        if self._callback in gc.callbacks:
            gc.callbacks.remove(self._callback)
