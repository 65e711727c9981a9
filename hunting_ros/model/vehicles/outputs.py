"""What a running simulation shows: a named snapshot of state, contact and health.

The typed edge between the compiled kernels (arrays indexed by ``layout``) and the layers
above: the ROS node converts a :class:`Snapshot` to messages, the tests read its fields;
neither indexes the arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..config.packed import P
from .layout import TRAILING, TRAILING_BOGIE, BogieState, CarOut, CarState, FrameOut, Out, State

JOINT_NAMES = ("x", "y", "z", "roll", "yaw", "spin")  # generalised coordinates, REP 103
COEFFICIENT_LABELS = ("f11", "f12", "f22", "f33")


@dataclass(frozen=True)
class WheelContact:
    """Contact of one wheel: creep forces in the contact plane, load and coefficients."""

    longitudinal_force: float  # [N]
    lateral_force: float  # [N]
    normal_load: float  # N [N]
    spin_moment: float  # about the contact normal [N m]
    coefficients: tuple[float, float, float, float]  # f11, f12, f22, f33 (seed Eqs. 32-35)
    semi_axes: tuple[float, float]  # Hertz a (rolling), b (across) [m]; 0 under SCC
    wheel_lateral_force: float  # Y: the rail's lateral force on the wheel, track frame [N]
    wheel_vertical_force: float  # Q: the rail's vertical force on the wheel [N]

    @property
    def wrench(self) -> tuple[float, float, float, float, float, float]:
        """Force x y z, torque x y z of its creep_forces message (force.z the normal load,
        torque.z the spin moment).
        """
        return (self.longitudinal_force, self.lateral_force, self.normal_load,
                0.0, 0.0, self.spin_moment)


@dataclass(frozen=True)
class Applied:
    """What the actuators apply to a wheelset (``actuators.py``)."""

    lateral_force: float = 0.0  # [N]
    yaw_torque: float = 0.0  # [N m]

    @property
    def wrench(self) -> tuple[float, float, float, float, float, float]:
        """Force x y z, torque x y z of its actuators/applied message."""
        return (0.0, self.lateral_force, 0.0, 0.0, 0.0, self.yaw_torque)


@dataclass(frozen=True)
class Health:
    """Flange contact and validity of the current state."""

    flange_contact: bool
    flange_side: str  # "left", "right" or "none"
    clearance: float  # remaining flange clearance delta - |y| [m] (negative in contact)
    valid: bool
    reason: str  # why the state left the model's validity ("" if valid)


@dataclass(frozen=True)
class Snapshot:
    """The simulation at one instant, by name."""

    time: float  # time since the last reset [s]
    speed: float  # V [m/s]
    axle_load: float  # W_ext [N]
    distance: float  # travelled along the track [m]
    track_alignment: float  # lateral alignment y_t of the rails here [m]
    # JOINT_NAMES positions and rates on the track (y and yaw relative to the rails'
    # alignment and its tangent; identical to the absolute ones on a perfect track)
    position: tuple[float, ...]  # [m, rad]
    velocity: tuple[float, ...]  # [m/s, rad/s]
    effort: tuple[float, ...]  # generalised inertial forces, mass x acceleration [N, N m]
    left: WheelContact
    right: WheelContact
    flange_force: float  # F_T, seed Eq. 19 [N]
    health: Health

    @property
    def lateral_displacement(self) -> float:
        """Lateral displacement y [m]."""
        return self.position[JOINT_NAMES.index("y")]

    @property
    def yaw_angle(self) -> float:
        """Yaw angle psi [rad]."""
        return self.position[JOINT_NAMES.index("yaw")]

    @property
    def track_shift_force(self) -> float:
        """Sum Y of the lateral wheel forces on the axle [N]."""
        return self.left.wheel_lateral_force + self.right.wheel_lateral_force

    @property
    def coefficients(self) -> list[float]:
        """f11, f12, f22, f33 of the left wheel, then of the right wheel."""
        return [*self.left.coefficients, *self.right.coefficients]


# the slots read per snapshot, as plain ints (an IntEnum member costs a lookup each time)
_P_M, _P_IX, _P_IY, _P_IZ, _P_SPEED, _P_W = (int(i) for i in (
    P.M, P.IX, P.IY, P.IZ, P.SPEED, P.W_EXT))
_P_GEOM_N, _P_GEOM_Y0 = int(P.GEOM_N), int(P.GEOM_Y0)
_P_G, _S_YAW, _S_VYAW = int(P.G_ACC), int(State.YAW), int(State.VYAW)
_P_FLANGE_L, _P_FLANGE_R = int(P.FLANGE_L), int(P.FLANGE_R)
_O_AZ, _O_VROLL, _O_ROLL = int(Out.AZ), int(Out.VROLL), int(Out.ROLL)
NONE = -1  # a state slot a wheelset does not have (the bogie's trailing x, spin): 0


@dataclass(frozen=True)
class WheelsetSlots:
    """Where one wheelset's values are: its block of ``layout.Out`` and its state slots
    (x, spin, their rates, y and yaw rates, the distance; NONE where it has none).
    """

    out: int  # offset of its Out block
    x: int
    spin: int
    vx: int
    vy: int
    vyaw: int
    vspin: int
    dist: int
    behind: float = 0.0  # [m] behind the distance slot (the trailing wheelset: 2 b)

    def reads(self) -> tuple:
        """The plain-int tuples :func:`snapshot` reads (offsets applied)."""
        o = self.out
        contact = {side: tuple(o + int(Out[f"{name}_{side}"]) for name in
                               ("FX", "FY", "N", "MZ", "F11", "A_AX", "B_AX", "Y", "Q"))
                   for side in ("L", "R")}
        outs = tuple(o + int(i) for i in (Out.Y_REL, Out.Z, Out.ROLL, Out.YAW_REL,
                                          Out.VY_REL, Out.VZ, Out.VROLL, Out.VYAW_REL,
                                          Out.AZ, Out.AROLL, Out.TRACK_Y, Out.FLANGE,
                                          Out.N_L, Out.N_R))
        return contact, outs, (self.x, self.spin, self.vx, self.vy, self.vyaw, self.vspin,
                               self.dist)


LEADING = WheelsetSlots(0, int(State.X), int(State.SPIN), int(State.VX), int(State.VY),
                        int(State.VYAW), int(State.VSPIN), int(State.DIST))
_READS = {LEADING: LEADING.reads()}


def trailing_slots(p: np.ndarray) -> WheelsetSlots:
    """The bogie's trailing wheelset (2 b behind the leading one, ``layout.TRAILING``)."""
    return WheelsetSlots(int(TRAILING), NONE, NONE, NONE, int(BogieState.VY2),
                         int(BogieState.VYAW2), NONE, int(BogieState.DIST),
                         2.0 * float(p[P.BG_B]))


def rear_bogie_slots(p: np.ndarray) -> tuple[WheelsetSlots, WheelsetSlots]:
    """The car's trailing bogie's leading and trailing wheelsets (its bogie block at
    ``layout.TRAILING_BOGIE``; 2 L and 2 L + 2 b behind the car's leading wheelset).
    """
    behind = 2.0 * float(p[P.CAR_L])
    return (WheelsetSlots(int(TRAILING_BOGIE), NONE, NONE, NONE, int(CarState.VY3),
                          int(CarState.VYAW3), NONE, int(BogieState.DIST), behind),
            WheelsetSlots(int(TRAILING_BOGIE + TRAILING), NONE, NONE, NONE,
                          int(CarState.VY4), int(CarState.VYAW4), NONE,
                          int(BogieState.DIST), behind + 2.0 * float(p[P.BG_B])))


def _table_limit(p) -> float:
    """The largest |y - y_t| the contact-geometry table covers (inf: the seed's formulas)."""
    return -float(p[_P_GEOM_Y0]) if p[_P_GEOM_N] > 0.0 else math.inf


def _contact(o: list, slots: tuple) -> WheelContact:
    fx, fy, n, mz, f11, a, b, y, q = slots
    return WheelContact(o[fx], o[fy], o[n], o[mz], tuple(o[f11:f11 + 4]), (o[a], o[b]),
                        o[y], o[q])


def evaluation_lists(state: np.ndarray, rate: np.ndarray, out: np.ndarray
                     ) -> tuple[list, list, list]:
    """One evaluation's arrays as the plain lists :func:`snapshot` reads (state and rate
    with a trailing 0.0 that the NONE slot, -1, reads): made once per instant for all of a
    vehicle's wheelsets.
    """
    s, r = state.tolist(), rate.tolist()
    s.append(0.0)
    r.append(0.0)
    return s, r, out.tolist()


def snapshot(time: float, p: np.ndarray, state: np.ndarray, rate: np.ndarray,
             out: np.ndarray, wheelset: WheelsetSlots = LEADING,
             lists: tuple[list, list, list] | None = None) -> Snapshot:
    """Name the arrays of one evaluation (``rate`` = the state derivative, ``out`` its
    outputs) for one wheelset (the wheelset's, or the bogie's leading or trailing one); z
    and roll follow seed Eqs. 21-22, spin is the perturbation theta. Read through plain
    lists and int slots (a live node takes one per published instant: numpy scalars and
    enum members one by one cost most of its 65 µs before); ``lists``: the same arrays'
    :func:`evaluation_lists`, when the caller has them.
    """
    reads = _READS.get(wheelset)
    if reads is None:
        reads = _READS[wheelset] = wheelset.reads()
    contact, outs, slots = reads
    oy, oz, oroll, oyaw, ovy, ovz, ovroll, ovyaw, oaz, oaroll, otrack, oflange, onl, onr = outs
    sx, sspin, svx, svy, svyaw, svspin, sdist = slots
    s, r, o = lists or evaluation_lists(state, rate, out)
    m, ix, iy, iz = float(p[_P_M]), float(p[_P_IX]), float(p[_P_IY]), float(p[_P_IZ])
    return Snapshot(
        float(time), float(p[_P_SPEED]), float(p[_P_W]), s[sdist] - wheelset.behind,
        o[otrack],
        (s[sx], o[oy], o[oz], o[oroll], o[oyaw], s[sspin]),
        (s[svx], o[ovy], o[ovz], o[ovroll], o[ovyaw], s[svspin]),
        (m * r[svx], m * r[svy], m * o[oaz], ix * o[oaroll], iz * r[svyaw],
         iy * r[svspin]),
        _contact(o, contact["L"]), _contact(o, contact["R"]), o[oflange],
        _health(p, s, o, oy, onl, onr))


def health(p: np.ndarray, state: np.ndarray, out: np.ndarray) -> Health:
    """Flange contact (|y - y_t| > delta, seed Eq. 19) and validity: a finite state and
    both wheels loaded (N > 0). Derailment by the Y/Q criterion is ``safety.py``'s.
    """
    return _health(p, state.tolist(), out.tolist(), int(Out.Y_REL), int(Out.N_L),
                   int(Out.N_R))


def _health(p, state: list, out: list, o_y: int, o_nl: int, o_nr: int) -> Health:
    """Flange contact beyond the flange spring's hold (+-delta, or a profiles table's
    flange points), validity (finite, both wheels loaded, within the table).
    """
    y = out[o_y]
    if not all(map(math.isfinite, state)):
        return Health(False, "none", float("nan"), False, "state is not finite")
    left, right = float(p[_P_FLANGE_L]), float(p[_P_FLANGE_R])
    limit = _table_limit(p)
    side = "left" if y > left else "right" if y < right else "none"
    reason = ""
    if out[o_nl] <= 0.0 or out[o_nr] <= 0.0:
        reason = f"wheel lift (N_L = {out[o_nl]:.0f} N, N_R = {out[o_nr]:.0f} N)"
    elif abs(y) > limit:
        reason = (f"lateral shift {1000 * y:.2f} mm beyond the contact-geometry table's "
                  f"+-{1000 * limit:.1f} mm (lateral_shift_max)")
    return Health(side != "none", side, min(left - y, y - right), reason == "", reason)


def axle_box_motion(p: np.ndarray, state: np.ndarray, rate: np.ndarray, out: np.ndarray
                    ) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """What an IMU on the wheelset's axle box measures, exactly (MODEL.md 13): the specific
    force (acceleration minus gravity) [m/s^2] and the angular velocity [rad/s] in the axle
    box's axes (yawed by psi, then rolled by phi; the axle box does not spin), from the
    state, its derivative ``rate`` (the kernels' second derivatives, not a difference) and
    the outputs of the same evaluation (roll, its rate, the lift's acceleration). The
    motion is the absolute one (inertial), not the one relative to the track.
    """
    ax, ay = float(rate[State.VX]), float(rate[State.VY])
    az = float(out[_O_AZ]) + float(p[_P_G])  # + g: the specific force of gravity's support
    yaw, vyaw = float(state[_S_YAW]), float(state[_S_VYAW])
    roll, vroll = float(out[_O_ROLL]), float(out[_O_VROLL])
    cy, sy = math.cos(yaw), math.sin(yaw)
    cr, sr = math.cos(roll), math.sin(roll)
    fx = cy * ax + sy * ay  # into the yawed frame
    fy = -sy * ax + cy * ay
    force = (fx, cr * fy + sr * az, -sr * fy + cr * az)  # and rolled
    return force, (vroll, vyaw * sr, vyaw * cr)


FRAME_JOINTS = ("y", "yaw", "roll")  # the bogie frame's coordinates (frame/state)


@dataclass(frozen=True)
class FrameSnapshot:
    """The bogie frame at one instant (``layout.FrameOut``): lateral, yaw, roll."""

    position: tuple[float, float, float]  # [m, rad, rad]
    velocity: tuple[float, float, float]  # [m/s, rad/s, rad/s]
    acceleration: tuple[float, float, float]  # from the equations [m/s^2, rad/s^2, rad/s^2]
    effort: tuple[float, float, float]  # m a, I_z yaw accel., I_x roll accel. [N, N m, N m]


BOGIE_BLOCKS = (0, int(TRAILING_BOGIE))  # where a vehicle's bogie's outputs start: the
#                                        bogie's (the car's leading), the car's trailing


def frame_snapshot(p: np.ndarray, out: np.ndarray | list, bogie: int = 0) -> FrameSnapshot:
    """The frame's state and accelerations of one bogie evaluation (``bogie``: 0 the bogie,
    or the car's leading one; 1 the car's trailing one); ``out`` the outputs, or their
    list.
    """
    o = out if isinstance(out, list) else out.tolist()
    offset = BOGIE_BLOCKS[bogie]
    y = FrameOut.Y + offset
    return _rigid(o, y, FrameOut.AY + offset, (float(p[P.BG_MF]), float(p[P.BG_IFZ]),
                                              float(p[P.BG_IFX])))


def body_snapshot(p: np.ndarray, out: np.ndarray | list) -> FrameSnapshot:
    """The car body's state and accelerations (``layout.CarOut``) of one car evaluation
    (``out`` the outputs, or their list).
    """
    return _rigid(out if isinstance(out, list) else out.tolist(), int(CarOut.Y), int(CarOut.AY),
                  (float(p[P.CAR_MC]), float(p[P.CAR_ICZ]), float(p[P.CAR_ICX])))


def _rigid(o: list, y: int, ay: int, inertia: tuple[float, float, float]) -> FrameSnapshot:
    """Lateral, yaw, roll at ``y``.. (positions then rates), accelerations at ``ay``.."""
    acc = (o[ay], o[ay + 1], o[ay + 2])
    return FrameSnapshot((o[y], o[y + 1], o[y + 2]), (o[y + 3], o[y + 4], o[y + 5]), acc,
                         tuple(m * a for m, a in zip(inertia, acc)))


def bogie_coordinates(out: np.ndarray) -> tuple[float, float, float, float, float]:
    """The trailing wheelset's y and yaw on the track and the frame's y, yaw, roll of one
    bogie evaluation (what ``trailing/wheelset_state`` and ``frame/state`` carry).
    """
    return (float(out[TRAILING + Out.Y_REL]), float(out[TRAILING + Out.YAW_REL]),
            float(out[FrameOut.Y]), float(out[FrameOut.YAW]), float(out[FrameOut.ROLL]))


def car_coordinates(state: np.ndarray, out: np.ndarray) -> tuple[float, ...]:
    """What the car adds to its leading bogie's coordinates (``bogie_coordinates``) of one
    car evaluation: the trailing bogie's leading and trailing wheelsets' y and yaw on the
    track (their Out blocks), its frame's y, yaw, roll and the car body's y, yaw, roll
    (from the state vector, ``layout.CarState``): what ``rear_bogie/wheelset_state``,
    ``rear_bogie/trailing/wheelset_state``, ``rear_bogie/frame/state`` and
    ``car_body/state`` carry.
    """
    lead, trail = int(TRAILING_BOGIE), int(TRAILING_BOGIE + TRAILING)
    return (float(out[lead + Out.Y_REL]), float(out[lead + Out.YAW_REL]),
            float(out[trail + Out.Y_REL]), float(out[trail + Out.YAW_REL]),
            *(float(state[i]) for i in (CarState.YF2, CarState.YAWF2, CarState.ROLLF2,
                                        CarState.YC, CarState.YAWC, CarState.ROLLC)))


def frame_point_motion(p: np.ndarray, out: np.ndarray, x: float, z: float, bogie: int = 0
                       ) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """What an IMU fixed to the bogie frame at (x, 0, z) from its centre of mass (frame
    axes: x forward, z up) measures, exactly (MODEL.md 16): the rigid frame's point
    acceleration a_O + alpha x r + omega x (omega x r), minus gravity, in the frame's axes,
    and its angular velocity in the same axes. The frame is turned by yaw psi about the
    track's z, then roll phi about its own x: omega = psi_dot z + phi_dot x' with
    x' = (cos psi, sin psi, 0), alpha its rate; r = R (x, 0, z). The accelerations are the
    equations' second derivatives (``FrameOut.AY``/``AYAW``/``AROLL``), not a difference;
    the frame's centre runs at the vehicle's speed on the centre line (no lengthwise or
    vertical acceleration in the model). ``bogie``: which (as :func:`frame_snapshot`).
    """
    o, offset = out, BOGIE_BLOCKS[bogie]
    ay0, ayaw, aroll = (float(o[FrameOut.AY + offset]), float(o[FrameOut.AYAW + offset]),
                        float(o[FrameOut.AROLL + offset]))
    yaw, roll = float(o[FrameOut.YAW + offset]), float(o[FrameOut.ROLL + offset])
    vyaw, vroll = float(o[FrameOut.VYAW + offset]), float(o[FrameOut.VROLL + offset])
    cy, sy = math.cos(yaw), math.sin(yaw)
    cr, sr = math.cos(roll), math.sin(roll)
    # R = Rz(psi) Rx(phi): its columns are the frame's axes in the track's
    ex, ey, ez = (cy, sy, 0.0), (-sy * cr, cy * cr, sr), (sy * sr, -cy * sr, cr)
    r = tuple(x * a + z * c for a, c in zip(ex, ez))
    w = (vroll * cy, vroll * sy, vyaw)
    al = (aroll * cy - vroll * vyaw * sy, aroll * sy + vroll * vyaw * cy, ayaw)
    wr = _cross(w, r)
    acc = [a + b + c for a, b, c in zip((0.0, ay0, 0.0), _cross(al, r), _cross(w, wr))]
    acc[2] += float(p[_P_G])  # + g: the specific force of gravity's support
    force = tuple(sum(a * e for a, e in zip(acc, axis)) for axis in (ex, ey, ez))
    rate = tuple(sum(a * e for a, e in zip(w, axis)) for axis in (ex, ey, ez))
    return force, rate


def _cross(a, b) -> tuple[float, float, float]:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
