"""
The wheelset (the bogie, the car) drawn at the marker rate: ``wheelset_markers`` for
RViz and Foxglove's 3D panel over ROS (``markers.py``) and, with the live view on, the
same parts as a Foxglove SDK scene (``scene.py``; its types imported only then), each
built only when someone listens. The lateral motion is exaggerated by
``marker_exaggeration`` (settable at run time).
"""

from __future__ import annotations

from ..model.config.params import Config
from ..model.vehicles.outputs import Snapshot
from ..model.wheel_rail.sections import cross_sections
from . import messages
from .markers import WheelsetMarkers


class Drawings:
    """Both drawings of one wheelset (``live``: the live view is on)."""

    def __init__(self, config: Config, live: bool) -> None:
        w, s = config.wheelset, config.node
        sections = cross_sections(config)  # None on the seed's knife edges
        self.exaggeration = s.marker_exaggeration
        self.markers = WheelsetMarkers(w.a, w.r0, s.marker_force_scale, sections)
        self.scene = None
        if live:
            from .scene import WheelsetScene  # the Foxglove SDK's types: only when on

            self.scene = WheelsetScene(w.a, w.r0, s.marker_force_scale, sections)
        model = config.options.model
        if model in ("bogie", "car"):  # its (the car's leading bogie's) trailing wheelset
            #                            and frame too; the car's trailing bogie and body
            for drawing in (self.markers, self.scene):
                if drawing is not None:
                    drawing.add_bogie(config.bogie.semi_wheelbase)
                    if model == "car":
                        drawing.add_car(config.car.bogie_half_spacing)

    def draw(self, fanout, publisher, live, ns: int, snap: Snapshot, vehicle=None) -> None:
        """Build and send the drawings of ``snap`` at ``ns`` that someone takes
        (``vehicle``: the bogie's ``messages.BogieInstant``: its trailing wheelset and
        frame drawn; the car's ``CarInstant``: those of both bogies and the car body).
        """
        parts = None if vehicle is None else vehicle.drawn()
        if fanout.wanted(publisher):
            fanout.emit(publisher, self.markers.build(messages.stamp(ns), snap, snap.distance,
                                                      self.exaggeration, parts))
        if live is not None and live.wants_scene():
            live.log_scene(*self.scene.build(ns, snap, snap.distance, self.exaggeration,
                                             parts), ns)
