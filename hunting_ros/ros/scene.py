"""
The live view's 3D scene: the wheelset on its track as ``foxglove.SceneUpdate`` with its
``foxglove.FrameTransforms`` (what ``tf2_msgs``, not on PyPI, would carry on a ROS install).

Frames: ``track`` (fixed: REP 103, x along the track, y left, z up, the origin on the
centre line at rail-top height, travelling with the wheelset) and ``wheelset`` (the axle
centre, yawed and rolled), its transform from the snapshot, the lateral motion exaggerated
as in ``wheelset_markers`` (``markers.drawn``: both draw the same parts in the same
places). The rails and sleepers sit in ``track``; axle and wheels in ``wheelset``; the
contact points, creep-force and normal-load arrows in ``track``; with real profiles their
cross-sections too (entity ``profiles`` in ``track``, as ``wheelset_markers`` draws them).
A pure builder: the Foxglove SDK's message types, no server.
"""

from __future__ import annotations

import math

from foxglove.messages import (
    ArrowPrimitive,
    Color,
    CubePrimitive,
    CylinderPrimitive,
    FrameTransform,
    FrameTransforms,
    LinePrimitive,
    LinePrimitiveLineType,
    Point3,
    Pose,
    Quaternion,
    SceneEntity,
    SceneUpdate,
    SpherePrimitive,
    TextPrimitive,
    Timestamp,
    Vector3,
)

from ..model.vehicles.outputs import Snapshot
from ..model.wheel_rail.sections import Sections
from .markers import (
    BODY_COLOR,
    FRAME_COLOR,
    LOAD_SCALE,
    PALETTE,
    RAIL_LENGTH,
    SECTION_WIDTH,
    SLEEPER_SPACING,
    DrawnFrame,
    drawn,
    drawn_body,
    drawn_frame,
    label,
    turn_quaternion,
)

TRACK, WHEELSET = "track", "wheelset"
GREY, BROWN, STEEL, RED, GREEN, ORANGE, WHITE = (
    Color(r=r, g=g, b=b, a=1.0) for r, g, b in PALETTE.values())  # the markers' colours
FRAME = Color(r=FRAME_COLOR.r, g=FRAME_COLOR.g, b=FRAME_COLOR.b, a=FRAME_COLOR.a)
BODY = Color(r=BODY_COLOR[0], g=BODY_COLOR[1], b=BODY_COLOR[2], a=BODY_COLOR[3])
IDENTITY = Quaternion(x=0.0, y=0.0, z=0.0, w=1.0)
# Rx(-90 deg): a cylinder's axis (z) onto the axle's (y); Ry(+90 deg): an arrow's (x) down
AXLE_TURN = Quaternion(x=-math.sin(math.pi / 4), y=0.0, z=0.0, w=math.cos(math.pi / 4))
DOWN = Quaternion(x=0.0, y=math.sin(math.pi / 4), z=0.0, w=math.cos(math.pi / 4))


def timestamp(ns: int) -> Timestamp:
    """A Foxglove timestamp of nanoseconds."""
    return Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)


def _pose(x: float, y: float, z: float, q: Quaternion = IDENTITY) -> Pose:
    return Pose(position=Vector3(x=x, y=y, z=z), orientation=q)


def _arrow(start: tuple[float, float, float], q: Quaternion, length: float,
           color: Color) -> ArrowPrimitive:
    head = min(0.08, 0.4 * length)
    return ArrowPrimitive(pose=_pose(*start, q), shaft_length=max(length - head, 0.0),
                          shaft_diameter=0.03, head_length=head, head_diameter=0.06,
                          color=color)


def _line(points: list, color: Color) -> LinePrimitive:
    return LinePrimitive(type=LinePrimitiveLineType.LineStrip, pose=_pose(0.0, 0.0, 0.0),
                         thickness=SECTION_WIDTH, scale_invariant=False, points=points,
                         color=color)


class WheelsetScene:
    """Builds the scene and transforms of an instant.

    :param a: half gauge (contact-point spacing / 2) [m]
    :param r0: rolling radius [m]
    :param force_scale: creep-force arrow length per newton [m/N]
    """

    def __init__(self, a: float, r0: float, force_scale: float,
                 sections: Sections | None = None) -> None:
        self.a, self.r0, self.force_scale = a, r0, force_scale
        self.sections = sections
        self.bogie_b: float | None = None  # a bogie's semi-wheelbase (add_bogie)
        self.car_l: float | None = None  # the car's bogie half spacing (add_car)
        self.rail_lines = [] if sections is None else [
            _line([Point3(x=0.0, y=float(u), z=float(v)) for u, v in zip(y, z)], GREY)
            for y, z in sections.rails]

    def add_bogie(self, b: float) -> None:
        """Draw a bogie of semi-wheelbase ``b``: entities ``trailing_wheelset`` and
        ``frame`` in ``track``, placed as ``wheelset_markers`` places them.
        """
        self.bogie_b = b

    def add_car(self, half_spacing: float) -> None:
        """Draw the car (after :meth:`add_bogie`): entities ``rear_wheelset``,
        ``rear_trailing_wheelset``, ``rear_frame`` and ``car_body``, placed as
        ``wheelset_markers`` places them.
        """
        self.car_l = half_spacing

    def _wheelset(self, at, ident: str, snap: Snapshot, x0: float,
                  exaggeration: float) -> SceneEntity:
        a, r0 = self.a, self.r0
        d = drawn(snap, a, r0, exaggeration, x0=x0)
        qx, qy, qz, qw = turn_quaternion(d.yaw, d.roll, axle=True)
        q = Quaternion(x=qx, y=qy, z=qz, w=qw)
        return SceneEntity(
            timestamp=at, frame_id=TRACK, id=ident,
            cylinders=[CylinderPrimitive(pose=_pose(*d.centre, q),
                                         size=Vector3(x=0.16, y=0.16, z=2 * a + 0.3),
                                         bottom_scale=1.0, top_scale=1.0, color=STEEL)]
            + [CylinderPrimitive(pose=_pose(*centre, q),
                                 size=Vector3(x=2 * r0, y=2 * r0, z=0.14), bottom_scale=1.0,
                                 top_scale=1.0, color=RED if d.flange_side == name else STEEL)
               for centre, name in zip(d.wheels, ("left", "right"))])

    @staticmethod
    def _box(at, ident: str, f: DrawnFrame, color: Color) -> SceneEntity:
        qx, qy, qz, qw = turn_quaternion(f.yaw, f.roll, axle=False)
        return SceneEntity(timestamp=at, frame_id=TRACK, id=ident, cubes=[CubePrimitive(
            pose=_pose(*f.centre, Quaternion(x=qx, y=qy, z=qz, w=qw)),
            size=Vector3(x=f.size[0], y=f.size[1], z=f.size[2]), color=color)])

    def _bogie(self, at, trailing: Snapshot, frame, exaggeration: float) -> list:
        a, r0, b = self.a, self.r0, self.bogie_b
        return [self._wheelset(at, "trailing_wheelset", trailing, -2.0 * b, exaggeration),
                self._box(at, "frame", drawn_frame(frame, b, a, r0, exaggeration), FRAME)]

    def _car(self, at, leading: Snapshot, trailing: Snapshot, frame, body,
             exaggeration: float) -> list:
        a, r0, b, half = self.a, self.r0, self.bogie_b, self.car_l
        x0 = -2.0 * half
        return [self._wheelset(at, "rear_wheelset", leading, x0, exaggeration),
                self._wheelset(at, "rear_trailing_wheelset", trailing, x0 - 2.0 * b,
                               exaggeration),
                self._box(at, "rear_frame", drawn_frame(frame, b, a, r0, exaggeration, x0),
                          FRAME),
                self._box(at, "car_body", drawn_body(body, half, b, a, r0, exaggeration),
                          BODY)]

    def build(self, time_ns: int, snap: Snapshot, distance: float, exaggeration: float,
              vehicle=None) -> tuple[SceneUpdate, FrameTransforms]:
        """The scene update and frame transforms for ``snap`` after ``distance`` [m]
        (``vehicle``: the bogie's trailing and frame snapshots, with :meth:`add_bogie`).
        """
        a, r0 = self.a, self.r0
        d = drawn(snap, a, r0, exaggeration)
        at = timestamp(time_ns)
        qx, qy, qz, qw = turn_quaternion(d.yaw, d.roll, axle=False)
        transforms = FrameTransforms(transforms=[FrameTransform(
            timestamp=at, parent_frame_id=TRACK, child_frame_id=WHEELSET,
            translation=Vector3(x=d.centre[0], y=d.centre[1], z=d.centre[2]),
            rotation=Quaternion(x=qx, y=qy, z=qz, w=qw))])
        offset = -(distance % SLEEPER_SPACING)
        n = int(RAIL_LENGTH / SLEEPER_SPACING / 2)
        track = SceneEntity(
            timestamp=at, frame_id=TRACK, id="track",
            cubes=[CubePrimitive(pose=_pose(0.0, side * a, -0.04),
                                 size=Vector3(x=RAIL_LENGTH, y=0.07, z=0.08), color=GREY)
                   for side in (1.0, -1.0)]
            + [CubePrimitive(pose=_pose(offset + j * SLEEPER_SPACING, 0.0, -0.13),
                             size=Vector3(x=0.25, y=2.6, z=0.1), color=BROWN)
               for j in range(-n, n + 1)])
        wheelset = SceneEntity(
            timestamp=at, frame_id=WHEELSET, id="wheelset",
            cylinders=[CylinderPrimitive(pose=_pose(0.0, 0.0, 0.0, AXLE_TURN),
                                         size=Vector3(x=0.16, y=0.16, z=2 * a + 0.3),
                                         bottom_scale=1.0, top_scale=1.0, color=STEEL)]
            + [CylinderPrimitive(pose=_pose(0.0, side * a, 0.0, AXLE_TURN),
                                 size=Vector3(x=2 * r0, y=2 * r0, z=0.14), bottom_scale=1.0,
                                 top_scale=1.0, color=RED if d.flange_side == name else STEEL)
               for side, name in ((1.0, "left"), (-1.0, "right"))])
        arrows = []
        for (px, py, pz), (fx, fy), load in zip(d.contacts, d.creep, d.loads):
            length = self.force_scale * math.hypot(fx, fy)
            if length > 1e-4:
                half = 0.5 * math.atan2(fy, fx)
                arrows.append(_arrow((px, py, pz), Quaternion(x=0.0, y=0.0, z=math.sin(half),
                                                              w=math.cos(half)),
                                     length, ORANGE))
            if load > 0.0:
                arrows.append(_arrow((px, py, pz + LOAD_SCALE * load), DOWN,
                                     LOAD_SCALE * load, GREEN))
        contacts = SceneEntity(
            timestamp=at, frame_id=TRACK, id="contacts",
            spheres=[SpherePrimitive(pose=_pose(*p), size=Vector3(x=0.06, y=0.06, z=0.06),
                                     color=ORANGE) for p in d.contacts],
            arrows=arrows,
            texts=[TextPrimitive(
                pose=_pose(0.0, 0.0, 2 * r0 + 0.5), billboard=True, font_size=14.0,
                scale_invariant=True, color=WHITE,
                text=label(snap, exaggeration))])
        entities = [track, wheelset, contacts]
        if self.bogie_b is not None and vehicle is not None:
            entities += self._bogie(at, *vehicle[:2], exaggeration)
            if self.car_l is not None and len(vehicle) == 6:
                entities += self._car(at, *vehicle[2:], exaggeration)
        if self.sections is not None:  # the cross-sections as wheelset_markers draws them
            wheels = []
            for i, name in enumerate(("left", "right")):
                ys, zs = self.sections.wheel_in_track(i, snap.lateral_displacement)
                wheels.append(_line([Point3(x=0.0, y=u, z=v) for u, v in
                                     zip(ys.tolist(), zs.tolist())],
                                    RED if d.flange_side == name else STEEL))
            entities.append(SceneEntity(timestamp=at, frame_id=TRACK, id="profiles",
                                        lines=self.rail_lines + wheels))
        return SceneUpdate(entities=entities), transforms
