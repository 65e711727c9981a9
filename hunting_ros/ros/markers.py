"""
``wheelset_markers``: the wheelset on its track for Foxglove's 3D panel or RViz.

Everything is in the fixed frame ``track`` (REP 103: x along the track, y left, z up, the
origin on the track centre line at rail-top height, travelling with the wheelset), so no
TF tree is needed: set the display / fixed frame to ``track``. The lateral motion (y, yaw,
roll, z) is drawn ``exaggeration`` times larger than it is, so that millimetres of hunting
show; the sleepers scroll with the distance travelled; creep-force arrows start at the
contact points; a wheel in flange contact turns red. With real profiles (not knife-edge
rails) their cross-sections are drawn too, at true scale in the plane x = 0 (namespace
``profiles``): the rails as placed, each wheel at the wheelset's true lateral shift on
the track, lifted and rolled as the contact geometry puts it (zoom in on a rail to see the
contact).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import Point, Pose, Quaternion, Vector3
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray

from ..model.vehicles.outputs import JOINT_NAMES, Snapshot
from ..model.wheel_rail.sections import Sections

FRAME = "track"
RAIL_LENGTH = 12.0  # [m] drawn track length
SLEEPER_SPACING = 0.6  # [m]
LOAD_SCALE = 5e-6  # [m/N] normal-load arrows: 1 m per 200 kN
SECTION_WIDTH = 0.002  # [m] line width of the profiles' cross-sections

# the colours of the drawing, (r, g, b): the markers' and the live scene's (scene.py)
PALETTE = {"grey": (0.6, 0.6, 0.65), "brown": (0.45, 0.3, 0.2), "steel": (0.3, 0.35, 0.4),
           "red": (0.9, 0.1, 0.1), "green": (0.1, 0.7, 0.2), "orange": (1.0, 0.55, 0.0),
           "white": (1.0, 1.0, 1.0)}
GREY, BROWN, STEEL, RED, GREEN, ORANGE, WHITE = (
    ColorRGBA(r=r, g=g, b=b, a=1.0) for r, g, b in PALETTE.values())


def turn_quaternion(yaw: float, roll: float, axle: bool) -> tuple[float, float, float, float]:
    """(x, y, z, w) of Rz(yaw) Rx(roll) [Rx(-90 deg) for a cylinder whose axis is the
    axle].
    """
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    w, x, y, z = cy * cr, cy * sr, sy * sr, sy * cr  # Rz(yaw) * Rx(roll)
    if axle:  # * Rx(-90 deg): a cylinder's z axis onto the axle's y axis
        c, s = math.cos(-math.pi / 4), math.sin(-math.pi / 4)
        w, x, y, z = w * c - x * s, x * c + w * s, y * c + z * s, z * c - y * s
    return x, y, z, w


def rotate(yaw: float, roll: float, v: tuple[float, float, float]
            ) -> tuple[float, float, float]:
    """Rz(yaw) Rx(roll) v."""
    x, y, z = v
    y, z = y * math.cos(roll) - z * math.sin(roll), y * math.sin(roll) + z * math.cos(roll)
    return x * math.cos(yaw) - y * math.sin(yaw), x * math.sin(yaw) + y * math.cos(yaw), z


@dataclass(frozen=True)
class DrawnWheelset:
    """The wheelset as drawn (lateral motion exaggerated), in the frame ``track``."""

    centre: tuple[float, float, float]  # axle centre
    yaw: float  # [rad], exaggerated
    roll: float
    wheels: tuple[tuple[float, float, float], ...]  # wheel centres, left then right
    contacts: tuple[tuple[float, float, float], ...]  # contact points
    creep: tuple[tuple[float, float], ...]  # creep force (x, y) in the track frame [N]
    loads: tuple[float, float]  # normal loads [N]
    flange_side: str  # left | right | none


def drawn(snap: Snapshot, a: float, r0: float, exaggeration: float,
          x0: float = 0.0) -> DrawnWheelset:
    """Where ``wheelset_markers`` and the Foxglove scene draw the parts of ``snap`` (a
    wheelset ``x0`` ahead of the origin: the bogie's trailing one at -2 b).
    """
    pos = dict(zip(JOINT_NAMES, snap.position))
    k = exaggeration
    y, z, yaw, roll = k * pos["y"], k * pos["z"], k * pos["yaw"], k * pos["roll"]
    cx, cy, cz = x0, y, r0 + z
    wheels, contacts, creep = [], [], []
    for side, contact in ((1.0, snap.left), (-1.0, snap.right)):
        wx, wy, wz = rotate(yaw, roll, (0.0, side * a, 0.0))
        wheels.append((cx + wx, cy + wy, cz + wz))
        px, py, pz = rotate(yaw, roll, (0.0, side * a, -r0))
        contacts.append((cx + px, cy + py, cz + pz))
        fx, fy, _ = rotate(yaw, 0.0, (contact.longitudinal_force, contact.lateral_force, 0.0))
        creep.append((fx, fy))
    return DrawnWheelset((cx, cy, cz), yaw, roll, tuple(wheels), tuple(contacts),
                         tuple(creep), (snap.left.normal_load, snap.right.normal_load),
                         snap.health.flange_side)


@dataclass(frozen=True)
class DrawnFrame:
    """The bogie frame as drawn (a box; lateral motion exaggerated), frame ``track``."""

    centre: tuple[float, float, float]
    yaw: float
    roll: float
    size: tuple[float, float, float]  # length, width, height [m]


FRAME_HEIGHT = 0.25  # [m] the frame's box, drawn this far above the axles
FRAME_COLOR = ColorRGBA(r=0.2, g=0.45, b=0.8, a=0.6)  # a bogie frame's box, translucent
FRAME_THICKNESS = 0.15  # [m]


def drawn_frame(frame, b: float, a: float, r0: float, exaggeration: float,
                x0: float = 0.0) -> DrawnFrame:
    """Where the bogie frame (``outputs.FrameSnapshot``) is drawn: between the axles
    (its leading one at x = ``x0``, its trailing one at x0 - 2 b), above them, yawed and
    rolled.
    """
    y, yaw, roll = (exaggeration * v for v in frame.position)
    return DrawnFrame((x0 - b, y, r0 + FRAME_HEIGHT), yaw, roll,
                      (2.0 * b + 0.8, 2.0 * a + 0.2, FRAME_THICKNESS))


BODY_HEIGHT = 1.6  # [m] the car body's box centre above the axles (a drawing, not its
#                    centre of mass)
BODY_SIZE_Z = 1.2  # [m]
BODY_COLOR = (0.85, 0.85, 0.9, 0.25)  # translucent, so the bogies show through


def drawn_body(body, half_spacing: float, b: float, a: float, r0: float,
               exaggeration: float) -> DrawnFrame:
    """Where the car body (``outputs.FrameSnapshot`` of ``car_body/state``) is drawn: a
    box over both bogies (their centres at x = -b and -2 L - b, the body's at -L - b),
    yawed and rolled as the body is.
    """
    y, yaw, roll = (exaggeration * v for v in body.position)
    return DrawnFrame((-half_spacing - b, y, r0 + BODY_HEIGHT), yaw, roll,
                      (2.0 * half_spacing + 2.0 * b + 3.0, 2.0 * a + 1.2, BODY_SIZE_Z))


def label(snap: Snapshot, exaggeration: float) -> str:
    """The text over the drawn wheelset."""
    pos = dict(zip(JOINT_NAMES, snap.position))
    return (f"V {snap.speed:.1f} m/s  W {snap.axle_load / 1000:.0f} kN  "
            f"y {pos['y'] * 1000:+.2f} mm  yaw {pos['yaw'] * 1000:+.2f} mrad  "
            f"(lateral motion x{exaggeration:g})")


class WheelsetMarkers:
    """Builds the MarkerArray of an instant; the messages are made once and updated in
    place (building them anew cost about 5 ms per array).

    :param a: half gauge (contact-point spacing / 2) [m]
    :param r0: rolling radius [m]
    :param force_scale: creep-force arrow length per newton [m/N]
    """

    def __init__(self, a: float, r0: float, force_scale: float,
                 sections: Sections | None = None) -> None:
        self.a, self.r0, self.force_scale = a, r0, force_scale
        self.sections = sections
        identity = Quaternion(w=1.0)

        def marker(ident: int, kind: int, scale: Vector3, color: ColorRGBA,
                   ns: str = "wheelset", position: Point | None = None) -> Marker:
            return Marker(header=Header(frame_id=FRAME), ns=ns, id=ident, type=kind,
                          action=Marker.ADD, pose=Pose(position=position or Point(),
                                                       orientation=identity),
                          scale=scale, color=color, lifetime=Duration(sec=0, nanosec=0),
                          frame_locked=False)

        self.rails = [marker(k, Marker.CUBE, Vector3(x=RAIL_LENGTH, y=0.07, z=0.08), GREY,
                             "track", Point(x=0.0, y=side * a, z=-0.04))
                      for k, side in ((0, 1.0), (1, -1.0))]
        self.sleepers = marker(2, Marker.CUBE_LIST, Vector3(x=0.25, y=2.6, z=0.1), BROWN,
                               "track")
        n = int(RAIL_LENGTH / SLEEPER_SPACING / 2)
        self.sleepers.points = [Point(z=-0.13) for _ in range(2 * n + 1)]
        self.axle = marker(10, Marker.CYLINDER, Vector3(x=0.16, y=0.16, z=2 * a + 0.3), STEEL)
        self.wheels = [marker(11 + k, Marker.CYLINDER, Vector3(x=2 * r0, y=2 * r0, z=0.14),
                              STEEL) for k in range(2)]
        self.contacts = [marker(21 + k, Marker.SPHERE, Vector3(x=0.06, y=0.06, z=0.06),
                                ORANGE, "contact") for k in range(2)]
        self.creep = [marker(31 + k, Marker.ARROW, Vector3(x=0.03, y=0.06, z=0.08), ORANGE,
                             "creep_force") for k in range(2)]
        self.loads = [marker(41 + k, Marker.ARROW, Vector3(x=0.03, y=0.06, z=0.08), GREEN,
                             "normal_load") for k in range(2)]
        for arrow in self.creep + self.loads:
            arrow.points = [Point(), Point()]
        self.label = marker(50, Marker.TEXT_VIEW_FACING, Vector3(z=0.15), WHITE, "label",
                            Point(z=2 * r0 + 0.5))
        # the profiles' cross-sections at true scale (ns "profiles", x = 0): the rails fixed,
        # the wheels at the true lateral shift, lifted and rolled by the contact geometry
        self.rail_sections, self.wheel_sections = [], []
        if sections is not None:
            for k, (y, z) in enumerate(sections.rails):
                line = marker(60 + k, Marker.LINE_STRIP, Vector3(x=SECTION_WIDTH), GREY,
                              "profiles")
                line.points = [Point(y=float(a), z=float(b)) for a, b in zip(y, z)]
                self.rail_sections.append(line)
            for k, (y, _) in enumerate(sections.wheels):
                line = marker(62 + k, Marker.LINE_STRIP, Vector3(x=SECTION_WIDTH), STEEL,
                              "profiles")
                line.points = [Point() for _ in y]
                self.wheel_sections.append(line)
        # the bogie's trailing wheelset and frame (ns "trailing_wheelset", "frame"), added
        # by :meth:`add_bogie`
        self.bogie: tuple[float, list[Marker]] | None = None
        # the car's trailing bogie (two wheelsets, frame) and body, added by :meth:`add_car`
        self.car: tuple[float, list[Marker]] | None = None
        self._marker = marker
        self.array = MarkerArray(markers=[*self.rails, self.sleepers, self.axle, *self.wheels,
                                          *self.contacts, *self.creep, *self.loads,
                                          self.label, *self.rail_sections,
                                          *self.wheel_sections])

    def add_bogie(self, b: float) -> None:
        """Draw a bogie of semi-wheelbase ``b``: its trailing wheelset (axle, wheels) and
        its frame (a translucent box) join the array.
        """
        a, marker = self.a, self._marker
        parts = self._wheelset_parts(100, "trailing_wheelset")
        parts.append(marker(110, Marker.CUBE, Vector3(x=2 * b + 0.8, y=2 * a + 0.2,
                                                      z=FRAME_THICKNESS), FRAME_COLOR,
                            "frame"))
        self.bogie = (b, parts)
        self.array.markers.extend(parts)

    def _wheelset_parts(self, first: int, ns: str) -> list[Marker]:
        """An axle and its two wheels (ids ``first``, +1, +2)."""
        a, r0, marker = self.a, self.r0, self._marker
        return ([marker(first, Marker.CYLINDER, Vector3(x=0.16, y=0.16, z=2 * a + 0.3),
                        STEEL, ns)]
                + [marker(first + 1 + k, Marker.CYLINDER, Vector3(x=2 * r0, y=2 * r0, z=0.14),
                          STEEL, ns) for k in range(2)])

    def add_car(self, half_spacing: float) -> None:
        """Draw the car (after :meth:`add_bogie`): its trailing bogie's wheelsets
        (``rear_wheelset`` at -2 L, ``rear_trailing_wheelset`` at -2 L - 2 b), its frame
        (``rear_frame``) and the car body over both bogies (``car_body``, translucent).
        """
        b = self.bogie[0]
        a, marker = self.a, self._marker
        parts = self._wheelset_parts(120, "rear_wheelset")
        parts += self._wheelset_parts(130, "rear_trailing_wheelset")
        parts.append(marker(140, Marker.CUBE, Vector3(x=2 * b + 0.8, y=2 * a + 0.2,
                                                      z=FRAME_THICKNESS), FRAME_COLOR,
                            "rear_frame"))
        r, g, bl, al = BODY_COLOR
        parts.append(marker(150, Marker.CUBE, Vector3(x=2 * half_spacing + 2 * b + 3.0,
                                                      y=2 * a + 1.2, z=BODY_SIZE_Z),
                            ColorRGBA(r=r, g=g, b=bl, a=al), "car_body"))
        self.car = (half_spacing, parts)
        self.array.markers.extend(parts)

    def build(self, stamp: Time, snap: Snapshot, distance: float, exaggeration: float,
              vehicle=None) -> MarkerArray:
        """The markers for ``snap`` after ``distance`` [m] travelled (``vehicle``: the
        bogie's trailing snapshot and frame snapshot, with :meth:`add_bogie`).
        """
        d = drawn(snap, self.a, self.r0, exaggeration)
        if self.bogie is not None and vehicle is not None:
            self._draw_bogie(*vehicle[:2], exaggeration)
            if self.car is not None and len(vehicle) == 6:
                self._draw_car(*vehicle[2:], exaggeration)
        for m in self.array.markers:
            m.header.stamp = stamp
        offset = -(distance % SLEEPER_SPACING)
        n = len(self.sleepers.points) // 2
        for j, point in enumerate(self.sleepers.points):
            point.x = offset + (j - n) * SLEEPER_SPACING
        qx, qy, qz, qw = turn_quaternion(d.yaw, d.roll, axle=True)
        turn = Quaternion(x=qx, y=qy, z=qz, w=qw)
        self.axle.pose.position.y, self.axle.pose.position.z = d.centre[1], d.centre[2]
        self.axle.pose.orientation = turn
        for i, name in enumerate(("left", "right")):
            wheel = self.wheels[i]
            p = wheel.pose.position
            p.x, p.y, p.z = d.wheels[i]
            wheel.pose.orientation = turn
            wheel.color = RED if d.flange_side == name else STEEL
            point = self.contacts[i].pose.position
            point.x, point.y, point.z = d.contacts[i]
            fx, fy = d.creep[i]
            start, end = self.creep[i].points
            start.x, start.y, start.z = point.x, point.y, point.z
            end.x, end.y, end.z = (point.x + self.force_scale * fx,
                                   point.y + self.force_scale * fy, point.z)
            top, tip = self.loads[i].points
            top.x, top.y, top.z = point.x, point.y, point.z + LOAD_SCALE * d.loads[i]
            tip.x, tip.y, tip.z = point.x, point.y, point.z
        self.label.text = label(snap, exaggeration)
        if self.sections is not None:
            shift = snap.lateral_displacement  # on the track, as the frame is
            for i, line in enumerate(self.wheel_sections):
                ys, zs = self.sections.wheel_in_track(i, shift)
                for point, y, z in zip(line.points, ys.tolist(), zs.tolist()):
                    point.y, point.z = y, z
                line.color = RED if d.flange_side == ("left", "right")[i] else STEEL
        return self.array

    def _draw_bogie(self, trailing: Snapshot, frame, exaggeration: float) -> None:
        b, (axle, left, right, box) = self.bogie
        self._draw_wheelset((axle, left, right), trailing, -2.0 * b, exaggeration)
        self._draw_box(box, drawn_frame(frame, b, self.a, self.r0, exaggeration))

    def _draw_car(self, leading: Snapshot, trailing: Snapshot, frame, body,
                  exaggeration: float) -> None:
        """The car's trailing bogie (its wheelsets' snapshots and frame) and its body."""
        b = self.bogie[0]
        half, parts = self.car
        x0 = -2.0 * half
        self._draw_wheelset(parts[0:3], leading, x0, exaggeration)
        self._draw_wheelset(parts[3:6], trailing, x0 - 2.0 * b, exaggeration)
        self._draw_box(parts[6], drawn_frame(frame, b, self.a, self.r0, exaggeration, x0))
        self._draw_box(parts[7], drawn_body(body, half, b, self.a, self.r0, exaggeration))

    def _draw_wheelset(self, parts, snap: Snapshot, x0: float, exaggeration: float) -> None:
        """An axle and its wheels (``parts``) where ``snap``'s wheelset is, ``x0`` ahead."""
        axle, left, right = parts
        d = drawn(snap, self.a, self.r0, exaggeration, x0=x0)
        qx, qy, qz, qw = turn_quaternion(d.yaw, d.roll, axle=True)
        turn = Quaternion(x=qx, y=qy, z=qz, w=qw)
        p = axle.pose.position
        p.x, p.y, p.z = d.centre
        axle.pose.orientation = turn
        for wheel, centre, name in ((left, d.wheels[0], "left"), (right, d.wheels[1], "right")):
            p = wheel.pose.position
            p.x, p.y, p.z = centre
            wheel.pose.orientation = turn
            wheel.color = RED if d.flange_side == name else STEEL

    @staticmethod
    def _draw_box(box: Marker, f: DrawnFrame) -> None:
        p = box.pose.position
        p.x, p.y, p.z = f.centre
        qx, qy, qz, qw = turn_quaternion(f.yaw, f.roll, axle=False)
        box.pose.orientation = Quaternion(x=qx, y=qy, z=qz, w=qw)
