"""
One message's bytes to everyone who takes them: the DDS publisher, the recorder, the live
view. sim_node serialises once (or packs the CDR itself, ``cdr.py``) and hands the bytes
here; nothing is built for a topic no one takes (:meth:`Fanout.wanted`).

The DDS write goes to the outbox's thread when there is one (``outbox.py``: a tick's
messages are handed over together at the tick's end, others at once), or straight to the
publisher's handle (``Publisher.publish`` does the same after a type test). Publishers are
destroyed only on the node's thread, after the outbox is closed.
"""

from __future__ import annotations

from rclpy.serialization import serialize_message

from .messages import TickMessages


class Fanout:
    """The node's sinks: ``outbox`` (or None), ``recorder`` (``run_recorder.RunRecorder``),
    ``live`` (or None); ``pacer`` gives each message's stamp and log time.
    """

    def __init__(self, outbox, recorder, live, pacer) -> None:
        self.outbox, self.recorder, self.live, self.pacer = outbox, recorder, live, pacer
        self._in_tick = False
        self._wanted_now: tuple[list[str], bool] | None = None
        # each publisher's resolved name, asked once: ``Publisher.topic_name`` goes through
        # the handle each time (1.6 µs; at 1 kHz on the car, 48 messages a tick, 6 % of
        # the stepping thread)
        self._names: dict[object, str] = {}

    def name(self, pub) -> str:
        """``pub``'s resolved topic name (fixed for its life)."""
        name = self._names.get(pub)
        if name is None:
            name = self._names[pub] = pub.topic_name
        return name

    def wanted(self, pub) -> bool:
        """Whether anyone takes ``pub``'s messages now: a subscriber (about 1 µs to ask the
        handle; 6 µs through ``Publisher.get_subscription_count``), the recorder, or a
        live-view client.
        """
        return (self.recorder.active or pub.handle.get_subscription_count() > 0
                or (self.live is not None and self.live.wants(self.name(pub))))

    def tick_wanted(self, pubs: dict, clock) -> tuple[list[str], bool]:
        """The tick topics and whether /clock (``clock``, or None) are :meth:`wanted`,
        asked once per timer tick (a subscriber that matches mid-tick gets the next tick's
        instants, as DDS discovery is no faster).
        """
        if self._wanted_now is None:
            self._wanted_now = ([t for t in TickMessages.TOPICS
                                 if t in pubs and self.wanted(pubs[t])],
                                clock is not None and self.wanted(clock))
        return self._wanted_now

    def begin_tick(self) -> None:
        """A timer tick starts: its messages go to the outbox together at its end."""
        self._in_tick = True
        self._wanted_now = None

    def end_tick(self) -> None:
        """The tick's messages to the outbox's thread."""
        self._in_tick = False
        if self.outbox is not None:
            self.outbox.submit()

    def send(self, pub, data: bytes) -> None:
        """Publish CDR ``data``, record the very same bytes, hand them to the live view."""
        if self.outbox is not None:
            self.outbox.add(pub.handle, data)
            if not self._in_tick:
                self.outbox.submit()
        else:
            pub.handle.publish_raw(data)
        name = self.name(pub)
        self.recorder.write(name, data, self.pacer.log_ns)
        if self.live is not None:
            self.live.log(name, data, self.pacer.now_ns)

    def emit(self, pub, msg) -> None:
        """Serialise a message object once (markers, diagnostics, flags) and send it."""
        self.send(pub, serialize_message(msg))
