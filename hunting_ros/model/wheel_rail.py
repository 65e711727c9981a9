"""
The configuration's wheel/rail geometry: its profiles placed, its contact-geometry table,
and the EN 15302 Annex E reference combinations (docs/PROFILES.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import PchipInterpolator

from . import profiles
from .conicity import Conicity, DeltaR, conicity
from .geometry import ContactTable, GeometryInput, table
from .layout import N_GEOM, Geom
from .params import Config, ParameterError

TABLE_ROWS_PER_MM = 10  # rows of the contact-geometry table per mm of shift (0.1 mm apart)
FLANGE_MIN_ANGLE = math.radians(45.0)  # a contact this steep is on a flange (S1002: 70 deg)
CONICITY_AMPLITUDES = np.round(np.arange(1.0, 10.05, 0.1), 10) * 1e-3  # [m] 1-10 mm


def geometry_input(config: Config) -> GeometryInput:
    """The profiles and the track of ``config`` (section ``wheel_rail``) ready to solve.

    :raises ParameterError: a profile that cannot be read or used, naming it
    """
    wr, ws = config.wheel_rail, config.wheelset
    right_name = wr.wheel_profile_right or wr.wheel_profile

    def wheel(name: str):
        return (profiles.cone(ws.lam) if name == "cone" else
                profiles.load(name, "wheel", wr.profile_smoothing))
    rail = (profiles.knife_edge() if wr.rail_profile == "knife_edge" else
            profiles.load(wr.rail_profile, "rail", wr.profile_smoothing))
    return GeometryInput(wheel(wr.wheel_profile), wheel(right_name), rail, rail,
                         wr.wheel_radius_left or ws.r0, wr.wheel_radius_right or ws.r0,
                         wr.track_gauge, wr.flange_back_spacing, wr.rail_inclination,
                         knife_half_distance=ws.a)


def _row_count(half: float) -> int:
    """Rows over +-``half`` [m]: TABLE_ROWS_PER_MM, odd (a row at the centre)."""
    return 2 * int(round(half * 1000 * TABLE_ROWS_PER_MM)) + 1


_KEPT = 32  # geometries whose tables a process keeps (each cache below)
_CONTACTS: dict = {}  # geometry key -> ContactTable at the default rows, per process


def _geometry_key(config: Config) -> tuple:
    """All that ``geometry_input`` reads: the key of the per-process caches."""
    ws = config.wheelset
    return config.wheel_rail, ws.r0, ws.a, ws.lam


def _kept(cache: dict, key, make):
    """``cache[key]``, made by ``make()`` the first time (the oldest of _KEPT dropped)."""
    if key not in cache:
        if len(cache) >= _KEPT:
            cache.pop(next(iter(cache)))
        cache[key] = make()
    return cache[key]


def contact_table(config: Config, points: int | None = None) -> ContactTable:
    """The contact-geometry table of ``config`` over +- ``lateral_shift_max``; at the
    default rows computed once per geometry in a process (the kernels' columns, the drawn
    cross-sections and the analyses share it: 2.4 s for S1002/60E1).
    """
    half = config.wheel_rail.lateral_shift_max
    if points is not None:
        return table(geometry_input(config), half, points)
    return _kept(_CONTACTS, _geometry_key(config),
                 lambda: table(geometry_input(config), half, _row_count(half)))


def delta_r_function(contacts: ContactTable, at: str = "rail") -> DeltaR:
    """Delta r against the lateral shift at rail level (EN 15302's) or at the axle."""
    y = contacts.column("shift_at_rail" if at == "rail" else "shift")
    order = np.argsort(y, kind="stable")
    return DeltaR(y[order], contacts.column("delta_r")[order])


def equivalent_conicity(config: Config, amplitudes=CONICITY_AMPLITUDES,
                        contacts: ContactTable | None = None) -> Conicity:
    """Tan gamma_e of ``config``'s wheelset against amplitude (EN 15302 Annex B and C),
    e0 half the distance of the taping lines, r0 the mean nominal radius.
    """
    contacts = contacts or contact_table(config)
    inputs = contacts.inputs
    e0 = 0.5 * inputs.flange_back_spacing - inputs.wheel_left.back
    r0 = 0.5 * (inputs.radius_left + inputs.radius_right)
    return conicity(delta_r_function(contacts), amplitudes, e0, r0)


@dataclass(frozen=True)
class ReferenceCase:
    """One of EN 15302 Annex E's nine profile combinations."""

    name: str
    wheel_right: str
    wheel_left: str
    diameter_right: float  # [m]
    diameter_left: float  # [m]

    def config(self, base: Config | None = None) -> Config:
        """``base`` (default: the shipped config) with this combination's profiles, radii
        and track: rail SUIC519A as given (no further inclination), gauge 1435 mm,
        flange backs 1360 mm.
        """
        return (base or Config()).replace(
            wheel_profile=self.wheel_left, wheel_profile_right=self.wheel_right,
            rail_profile="suic519a", rail_inclination=0.0, track_gauge=1.435,
            flange_back_spacing=1.360, wheel_radius_left=self.diameter_left / 2,
            wheel_radius_right=self.diameter_right / 2, lateral_shift_max=0.0095)


EN15302_CASES = {case.name: case for case in (
    ReferenceCase("E1", "uic519a", "uic519a", 0.920, 0.920),
    ReferenceCase("E2", "uic519b", "uic519b", 0.920, 0.920),
    ReferenceCase("E3", "uic519h", "uic519h", 0.920, 0.920),
    ReferenceCase("E4", "uic519i", "uic519i", 0.920, 0.920),
    ReferenceCase("E5", "uic519a", "uic519a", 0.920, 0.918),
    ReferenceCase("E6", "uic519b", "uic519b", 0.920, 0.918),
    ReferenceCase("E7", "uic519h", "uic519h", 0.920, 0.918),
    ReferenceCase("E8", "uic519i", "uic519i", 0.920, 0.918),
    ReferenceCase("E9", "uic519a", "uic519b", 0.920, 0.920),
)}


def reference_case(name: str) -> ReferenceCase:
    """An Annex E combination by name (E1 ... E9)."""
    try:
        return EN15302_CASES[name.upper()]
    except KeyError:
        raise ParameterError(f"no EN 15302 reference combination `{name}` (E1 ... E9)"
                             ) from None


# ----- the contact geometry the dynamics read (MODEL.md 12) -----

def seed_geometry(config: Config) -> bool:
    """Whether ``config``'s profiles are the seed's: a cone (both wheels, radii r0) on
    knife-edge rails.
    """
    wr = config.wheel_rail
    return (wr.wheel_profile == "cone" and wr.wheel_profile_right in ("", "cone")
            and wr.rail_profile == "knife_edge" and wr.wheel_radius_left in (0.0, config.
                                                                             wheelset.r0)
            and wr.wheel_radius_right in (0.0, config.wheelset.r0))


def geometry_source(config: Config) -> tuple[str, str]:
    """(where the dynamics take the contact geometry from: seed, cone_table or profiles;
    where the flange spring takes hold: clearance or geometry).

    :raises ParameterError: the seed's geometry asked for with other profiles
    """
    wr = config.wheel_rail
    source = wr.contact_geometry
    seed = seed_geometry(config)
    if source == "auto":
        source = "seed" if seed else "profiles"
    if source in ("seed", "cone_table") and not seed:
        raise ParameterError(
            f"contact_geometry {source}: the seed's geometry is a cone on knife-edge rails "
            f"with radii r0, not wheel {wr.wheel_profile!r} on rail {wr.rail_profile!r}; "
            "use contact_geometry profiles (or auto)")
    flange = wr.flange_model
    if flange == "auto":
        flange = "clearance" if source != "profiles" else "geometry"
    if flange == "geometry" and source != "profiles":
        raise ParameterError(f"flange_model geometry needs a profiles table; contact_geometry "
                             f"{source} is the seed's flangeless cone (use clearance)")
    return source, flange


@dataclass(frozen=True)
class KernelGeometry:
    """The contact-geometry table as the kernels read it: on shifts y0 + k grid (k < n),
    each column of ``layout.Geom`` as values and slopes d/dy (cubic Hermite between), and
    the flange points (+-inf: none).
    """

    y0: float  # [m]
    grid: float  # [m]
    values: np.ndarray  # (N_GEOM, n)
    slopes: np.ndarray  # (N_GEOM, n)
    flange: tuple[float, float] = (math.inf, -math.inf)  # flange points, left and right [m]
    yaw_lift: float = 0.0  # c of the 3dof's yaw lift -c (sec psi - 1) [m] (P.YAW_LIFT)

    def packed(self) -> np.ndarray:
        """Node by node, the N_GEOM values, then the N_GEOM slopes (``layout.P.GEOM_OFF``;
        ``equations.geometry_at`` reads them so).
        """
        return np.concatenate([self.values, self.slopes]).T.ravel()

    def rolling_radius(self, r0: float) -> float:
        """The centred rolling radius (P.ROLLING_RADIUS): the mean of the centre row's."""
        k = self.values.shape[1] // 2
        return r0 + 0.5 * float(self.values[Geom.RL][k] + self.values[Geom.RR][k])


def _shifts(config: Config) -> np.ndarray:
    half = config.wheel_rail.lateral_shift_max
    return np.linspace(-half, half, _row_count(half))


def cone_table(config: Config) -> KernelGeometry:
    """The seed's cone geometry as a table, values and slopes exact: r = r0 +- lam y, the
    roll of seed Eq. 22, contact angle delta0 = atan(lam), no unshared spin; the 2dof's
    contact fixed at +-a (seed section 3), the 3dof's on the rail (axle coordinates a -+ y,
    seed Eqs. 3-4) with the lift of seed Eq. 21. Each model on it equals the seed's
    formulas to rounding (tests).
    """
    ws = config.wheelset
    y = _shifts(config)
    lam, a, r0 = ws.lam, ws.a, ws.r0
    kphi = lam / (a - lam * r0)  # seed Eq. 22, as system.pack's KPHI
    cz = lam * a / (a - lam * r0) ** 2  # seed Eq. 21, as system.pack's CZ
    delta0 = math.atan(lam)
    tan_d0 = math.sin(delta0) / math.cos(delta0)  # as the kernel forms it
    ones, zeros = np.ones_like(y), np.zeros_like(y)
    values = np.zeros((N_GEOM, len(y)))
    slopes = np.zeros((N_GEOM, len(y)))
    for col, value, slope in ((Geom.RL, lam * y, lam * ones), (Geom.RR, -lam * y, -lam * ones),
                              (Geom.AL, a * ones, zeros), (Geom.AR, a * ones, zeros),
                              (Geom.TM, tan_d0 * ones, zeros), (Geom.G, kphi * y, kphi * ones),
                              (Geom.PHI, kphi * y, kphi * ones),
                              (Geom.C, (r0 + a * lam) * ones, zeros),
                              (Geom.SD, zeros, zeros),
                              (Geom.EL, a - y, -ones), (Geom.ER, a + y, ones),
                              (Geom.TL, tan_d0 * ones, zeros), (Geom.TR, tan_d0 * ones, zeros),
                              (Geom.Z, cz * y * y, 2.0 * cz * y)):
        values[col], slopes[col] = value, slope
    return KernelGeometry(float(y[0]), float(y[1] - y[0]), values, slopes,
                          yaw_lift=lam * a)


def _profile_columns(config: Config) -> KernelGeometry:
    """The columns of ``layout.Geom`` from the contact-geometry table of the profiles."""
    r0 = config.wheelset.r0
    contacts = contact_table(config)
    y = _shifts(config)
    on_grid = {float(p.shift): p for p in contacts.points}
    rows = [on_grid[float(v)] for v in y]  # the grid rows (a jump adds rows between them)
    # the flange points: where each wheel's contact angle is steepest (jump rows included).
    # Beyond them the rigid kinematics lift the wheel up its flange, which a model with
    # fixed vertical loads cannot carry: the columns hold the flange point's values there
    # and the flange spring k_r takes hold (MODEL.md 12)
    left = max((p for p in contacts.points if p.shift > 0.0), key=lambda p: p.angle[0])
    right = max((p for p in contacts.points if p.shift < 0.0), key=lambda p: p.angle[1])
    flange = (float(left.shift) if left.angle[0] >= FLANGE_MIN_ANGLE else math.inf,
              float(right.shift) if right.angle[1] >= FLANGE_MIN_ANGLE else -math.inf)
    grid_rows = rows
    rows = [left if v > flange[0] else right if v < flange[1] else row
            for v, row in zip(y, grid_rows)]
    # the 3dof's contact points and angles beyond the flange points hold the last tread
    # contact before the jump onto the flange: with the flange's 70 deg contact and the
    # wheel's lift and roll held, the 3dof's normal loads are indeterminate (its 3x3
    # system singular at 67-70 deg, met in flange hunting at 40 m/s); lift and roll are
    # continuous across the jump, so only the contact point's quantities differ
    left_tread = max((p for p in contacts.points if p.shift < flange[0]),
                     key=lambda p: p.shift)
    right_tread = min((p for p in contacts.points if p.shift > flange[1]),
                      key=lambda p: p.shift)
    rows_3dof = [left_tread if v > flange[0] else right_tread if v < flange[1] else row
                 for v, row in zip(y, grid_rows)]
    roll = np.array([p.roll for p in rows])
    radius = np.array([p.radius for p in rows])
    angle = np.array([p.angle for p in rows])
    rail_y = np.array([p.rail_y for p in rows])
    t_l, t_r = np.tan(angle[:, 0] + roll), np.tan(angle[:, 1] - roll)
    at = np.clip(y, *flange[::-1])  # the shift each row was solved at
    lever_l, lever_r = rail_y[:, 0] - at, rail_y[:, 1] + at
    values = np.zeros((N_GEOM, len(y)))
    values[Geom.RL] = radius[:, 0] - r0
    values[Geom.RR] = radius[:, 1] - r0
    values[Geom.AL] = lever_l
    values[Geom.AR] = lever_r
    values[Geom.TM] = 0.5 * (t_l + t_r)
    values[Geom.G] = 0.5 * (t_l - t_r)
    values[Geom.PHI] = roll
    values[Geom.C] = (0.5 * (radius[:, 0] + radius[:, 1]) + 0.25 * (lever_l + lever_r)
                      * (np.tan(angle[:, 0]) + np.tan(angle[:, 1])))
    values[Geom.SD] = (np.sin(angle[:, 1]) - np.sin(angle[:, 0])) / (2.0 * r0)
    # the 3dof's: contact points in the wheelset frame, angles there, the lift
    offsets = [side.wheel_offset for side in contacts.inputs.sides()]
    wheel_y = np.array([p.wheel_y for p in rows_3dof])
    angle_3dof = np.array([p.angle for p in rows_3dof])
    values[Geom.EL] = offsets[0] + wheel_y[:, 0]
    values[Geom.ER] = offsets[1] + wheel_y[:, 1]
    values[Geom.TL] = np.tan(angle_3dof[:, 0])
    values[Geom.TR] = np.tan(angle_3dof[:, 1])
    height = np.array([p.height for p in rows])
    values[Geom.Z] = height - height[len(y) // 2]  # over the centred height (0 there)
    # beyond the flange points roll and lift go on at their slopes on the tread side of
    # the jump: held, they would kink there, and the 3dof's lift acceleration z'' v_y^2
    # (2400 /m times v_y^2 over the 0.1 mm interval) would throw the normal loads negative
    for col, of in ((Geom.PHI, lambda p: p.roll), (Geom.Z, lambda p: p.height)):
        for k, (edge, tread) in enumerate(((flange[0], left_tread), (flange[1], right_tread))):
            if not math.isfinite(edge):
                continue
            inner = [p for p in contacts.points if (p.shift < tread.shift if k == 0 else
                                                    p.shift > tread.shift)]
            before = min(inner, key=lambda p: abs(p.shift - (tread.shift - (1 - 2 * k)
                                                             * 1e-4)))
            slope = (of(tread) - of(before)) / (tread.shift - before.shift)
            beyond = (y > edge) if k == 0 else (y < edge)
            base = of(tread) - (height[len(y) // 2] if col == Geom.Z else 0.0)
            values[col][beyond] = base + slope * (y[beyond] - tread.shift)
    # slopes of a monotone cubic (PCHIP): no overshoot where the contact point jumps
    slopes = np.array([PchipInterpolator(y, v).derivative()(y) for v in values])
    k = len(y) // 2  # the centre row
    yaw_lift = 0.25 * (values[Geom.TL][k] + values[Geom.TR][k]) * (values[Geom.EL][k]
                                                                     + values[Geom.ER][k])
    return KernelGeometry(float(y[0]), float(y[1] - y[0]), values, slopes, flange, yaw_lift)


_TABLES: dict = {}  # geometry key -> KernelGeometry, per process


def kernel_geometry(config: Config) -> KernelGeometry | None:
    """The contact-geometry table of ``config`` as the kernels read it, or None for the
    seed's formulas (``geometry_source``). A profiles table is computed once per geometry
    in a process (2.4 s for S1002/60E1 on the default +-12 mm, 241 shifts).
    """
    source, _ = geometry_source(config)
    if source == "seed":
        return None
    if source == "cone_table":
        return cone_table(config)
    return _kept(_TABLES, _geometry_key(config), lambda: _profile_columns(config))


def flange_clearance(config: Config) -> float:
    """The lateral shift at which the flange takes hold [m]: the seed's delta, or with
    ``flange_model`` geometry the nearer of the profiles' flange points (MODEL.md 12).
    What the analyses call flange contact (max |y| beyond it).
    """
    _, flange = geometry_source(config)
    if flange == "geometry":
        points = kernel_geometry(config).flange
        if math.isfinite(points[0] - points[1]):
            return min(points[0], -points[1])
    return config.wheelset.delta


def flange_angle(config: Config) -> float | None:
    """The wheels' flange angle [deg] (Nadal's gamma): the steepest slope of each wheel
    profile's active flange face, the smaller of the two; None without flange geometry
    (``flange_model`` clearance: the seed's cone, whose ``flange_angle_deg`` is then used).
    """
    _, flange = geometry_source(config)
    if flange != "geometry":
        return None
    inputs = contact_table(config).inputs  # the profiles as loaded once (cached)
    steepest = []
    for wheel in (inputs.wheel_left, inputs.wheel_right):
        lo, hi = wheel.span
        y = np.linspace(lo, hi, int((hi - lo) / 1e-5) + 1)  # 0.01 mm
        steepest.append(math.degrees(math.atan(float(np.max(wheel.height(y, 1))))))
    return min(steepest)


def centre_conicity(config: Config) -> float:
    """The small-amplitude conicity the dynamics see: the slope of Delta r / 2 at the
    centre of the kernel table (lam for the seed's cone formulas).
    """
    table = kernel_geometry(config)
    if table is None:
        return config.wheelset.lam
    k = table.values.shape[1] // 2
    return 0.5 * float(table.slopes[Geom.RL][k] - table.slopes[Geom.RR][k])


# ----- the profiles as drawn (ros/markers.py) -----

SECTION_STEP = 2e-3  # [m] between the drawn points of a cross-section (each point costs the
# node about 1 us per marker array; 2 mm: 103 points per side, chords within 0.04 mm)


@dataclass(frozen=True)
class Sections:
    """The cross-sections of ``config``'s wheels and rails for drawing: the rails placed in
    the track (Y signed, left positive; Z up, rail tops at 0), the wheels about the axle
    centre in the wheelset frame (lateral signed, vertical up), and the contact geometry
    that places the wheels.
    """

    rails: tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]
    wheels: tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]
    shifts: np.ndarray  # the contact table's shifts [m], and at each
    heights: np.ndarray  # the axle centre's height over the rail tops [m]
    rolls: np.ndarray  # and the roll [rad]

    def wheel_in_track(self, side: int, shift: float) -> tuple[np.ndarray, np.ndarray]:
        """Wheel ``side`` (0 left, 1 right) at the axle's lateral ``shift`` on the track,
        lifted and rolled as rigid contact on both rails puts it (the table's lift and roll,
        linear between its rows), in the track (as ``geometry.Side.wheel_points``).
        """
        height = float(np.interp(shift, self.shifts, self.heights))
        roll = float(np.interp(shift, self.shifts, self.rolls))
        lateral, vertical = self.wheels[side]
        c, s = math.cos(roll), math.sin(roll)
        return shift + lateral * c - vertical * s, height + lateral * s + vertical * c


def cross_sections(config: Config) -> Sections | None:
    """The drawn cross-sections of ``config``'s profiles, or None for knife-edge rails (the
    seed's, drawn as the markers' plain rails).
    """
    if config.wheel_rail.rail_profile == "knife_edge":
        return None
    contacts = contact_table(config)  # the kernels' (cached), with its profiles
    rails, wheels = [], []
    for side in contacts.inputs.sides():
        keep = np.arange(0, len(side.rail_y), max(1, int(round(
            SECTION_STEP / np.median(np.diff(side.rail_y))))))
        rails.append((side.sign * side.rail_y[keep], side.rail_z[keep]))
        lo, hi = side.wheel.span
        yw = np.linspace(lo, hi, int((hi - lo) / SECTION_STEP) + 1)
        wheels.append((side.sign * (side.wheel_offset + yw),
                       -(side.radius - side.wheel.height(yw))))
    return Sections(tuple(rails), tuple(wheels), contacts.shift, contacts.column("height"),
                    contacts.column("roll"))
