"""The garbage collector's pauses as the node reports them (ros/gcwatch.py); the frozen
start-up of the executable is checked in test_sim_node_process.py.
"""

import gc

from hunting_ros.ros import gcwatch
from hunting_ros.ros.gcwatch import GcWatch


def test_a_full_collection_is_counted_and_timed():
    """A forced full collection over a few thousand cyclic objects is counted as one of
    generation 2 and timed; after ``close`` nothing more is counted.
    """
    watch = GcWatch()
    try:
        junk = [[] for _ in range(20000)]
        for a, b in zip(junk, junk[1:]):
            a.append(b)
            b.append(a)
        del junk
        before = watch.collections[2]
        gc.collect(2)
        assert watch.collections[2] == before + 1
        assert watch.pause_max > 0.0 and watch.pause_total >= watch.pause_max
        values = watch.pairs()
        assert int(values["gc_full_collections"]) == watch.collections[2]
        assert float(values["gc_pause_max_ms"]) > 0.0
        assert float(values["gc_pause_total_ms"]) >= float(values["gc_pause_max_ms"])
        try:
            frozen = gcwatch.freeze()
            assert frozen == gc.get_freeze_count() > 0
            assert int(watch.pairs()["gc_frozen_objects"]) == frozen
        finally:
            gc.unfreeze()
    finally:
        watch.close()
    counted = sum(watch.collections)
    gc.collect(2)
    watch.close()  # idempotent
    assert sum(watch.collections) == counted
    assert watch._callback not in gc.callbacks
