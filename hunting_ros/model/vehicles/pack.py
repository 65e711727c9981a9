"""
Bridge from the validated dataclasses to the compiled kernels: the packed parameter vector.

Validation that needs the contact model (ellipse shape inside the Table 1 fit range,
Poisson's ratio of the fits) happens here, at construction, never in the kernels.
"""

from __future__ import annotations

import math

import numpy as np

from ..config.packed import N_PARAM, P
from ..config.params import Config, ParameterError, to_flat
from ..config.schema import packed_slots
from ..track import table as track_table
from ..wheel_rail.hertz import (
    KALKER_FIT_NU,
    KALKER_FIT_RANGE,
    SHAPE_SIZE,
    hertz_curvatures,
    hertz_k12,
    hertz_scale,
    hertz_semi_axes,
    shape_table,
)
from ..wheel_rail.kernel_table import hertz_source, kernel_geometry
from ..wheel_rail.tables import geometry_source


def hertz_constants(config: Config) -> tuple[float, float, float, float]:
    """K1 + K2 (seed Eqs. 40-41), A + B (seed Eq. 42), and the curvature differences."""
    mat = config.material
    k3, d1, d2 = hertz_curvatures(1.0 / config.wheelset.r0,  # wheel rolling radius R_w = r0
                                  mat.wheel_transverse_curvature, mat.rail_rolling_curvature,
                                  1.0 / mat.rail_crown_radius)
    return hertz_k12(mat.E_w, mat.nu_w, mat.E_r, mat.nu_r), k3, d1, d2


def _check_contact(config: Config, k12: float, k3: float, d1: float, d2: float,
                   seed_constants: bool = True) -> None:
    """Refuse DCC where seed Table 1's fits do not hold: Poisson's ratio, and (with the
    seed's constant curvatures, ``seed_constants``) an ellipse outside their b/a range.
    """
    if config.options.contact != "dcc":
        return
    nu = config.material.nu
    if abs(nu - KALKER_FIT_NU) > 0.02:
        raise ParameterError(
            f"combined Poisson's ratio {nu:.3f} is outside the seed Table 1 fits "
            f"(made for nu = {KALKER_FIT_NU}); use `contact: scc` or steel-like materials")
    if not seed_constants:  # each contact's own curvatures: MODEL.md 12.1
        return
    rolling = 1.0 / config.wheelset.r0 + config.material.rail_rolling_curvature
    lateral = config.material.wheel_transverse_curvature + 1.0 / config.material.rail_crown_radius
    if rolling > lateral:
        raise ParameterError(
            "contact ellipse would be longer across the rail than along it "
            f"(curvature along {rolling:.3g} 1/m > across {lateral:.3g} 1/m): b/a > 1 is "
            "outside the seed Table 1 fits; raise `rail_crown_radius` only up to r0")
    a_ax, b_ax = hertz_semi_axes(1.0, 0.0, k12, k3, d1, d2, config.options.hertz_method == "exact")
    ratio = b_ax / a_ax
    lo, hi = KALKER_FIT_RANGE
    if not lo <= ratio <= hi * 1.000001:
        raise ParameterError(
            f"contact ellipse b/a = {ratio:.3f} is outside the seed Table 1 fit range "
            f"[{lo}, {hi}]; the fits are not extrapolated")


def _slot_value(entry, value) -> float:
    if entry.kind == "choice":
        return float(entry.choices.index(value))
    return float(value)  # numbers, and bools as 1.0 / 0.0


def set_axle_load(p: np.ndarray, axle_load: float) -> None:
    """Set W_EXT of a packed vector and the Hertz scale at the static wheel load that goes
    with it (STATIC_SCALE: the first pass of the DCC kernels, which compute it afresh if
    W_EXT was changed without this). The value is the kernels' own: the same expression
    and the same compiled hertz_scale.
    """
    p[P.W_EXT] = axle_load
    static_load = 0.5 * (p[P.AXLE_MASS] * p[P.G_ACC] + p[P.W_EXT]) / p[P.COS_DELTA0]
    p[P.STATIC_SCALE] = hertz_scale(static_load, p[P.HERTZ_K12], p[P.HERTZ_K3])
    p[P.STATIC_SCALE_LOAD] = axle_load


def axle_mass(config: Config) -> float:
    """The mass whose weight one axle carries [kg]: the wheelset's M, or for the bogie its
    wheelset plus half the frame and half the car body it carries (MODEL.md 15; the car's:
    half its car body on each bogie, MODEL.md 17).
    """
    model = config.options.model
    if model not in ("bogie", "car"):
        return config.wheelset.m
    bg = config.bogie
    carried = 0.5 * config.car.car_body_mass if model == "car" else bg.carried_mass
    return bg.bogie_wheelset_mass + 0.5 * (bg.frame_mass + carried)


def bogie_mass(config: Config) -> float:
    """The bogie's own mass, frame and both wheelsets [kg] (EN 14363's m_b)."""
    bg = config.bogie
    return bg.frame_mass + 2.0 * bg.bogie_wheelset_mass


def _pack_bogie(config: Config, p: np.ndarray, geometry_flange: bool) -> None:
    """The bogie's wheelsets in the wheelset slots the wheel/rail code reads (MODEL.md 15):
    their mass, yaw and spin inertia, the axle's share of the frame and car body in the
    normal load, and (on the cone's dead band) the bogie's flange clearance and stiffness.
    """
    bg = config.bogie
    p[P.M] = bg.bogie_wheelset_mass
    p[P.IZ] = bg.bogie_wheelset_yaw_inertia
    p[P.IY] = bg.bogie_wheelset_spin_inertia
    p[P.AXLE_MASS] = axle_mass(config)
    carried = (0.5 * config.car.car_body_mass if config.options.model == "car"
               else bg.carried_mass)
    g = config.wheelset.g
    p[P.FRAME_PRELOAD_ROLL] = g * (carried * bg.secondary_vertical_seat_height
                                   - (carried + bg.frame_mass) * bg.primary_vertical_seat_height)
    p[P.BODY_PRELOAD_ROLL] = (g * config.car.car_body_mass
                              * config.car.car_body_vertical_seat_depth)
    p[P.KR] = bg.bogie_flange_stiffness
    if not geometry_flange:
        p[P.FLANGE_L], p[P.FLANGE_R] = bg.bogie_flange_clearance, -bg.bogie_flange_clearance


def pack(config: Config) -> np.ndarray:
    """Packed float64 parameter vector (``packed.P``) for the kernels.

    Starts from NaN: every schema slot is filled from the config, every derived slot
    (``layout.DERIVED_SLOTS``) computed here, and a slot left unset is an error.
    """
    ws = config.wheelset
    k12, k3, d1, d2 = hertz_constants(config)
    tr = config.track
    table = track_table(tr.track_irregularity, tr.track_scale, tr.track_seed, tr.track_file,
                        tr.track_min_wavelength, tr.track_max_wavelength)
    geometry = kernel_geometry(config)  # None: the seed's cone formulas
    hertz = geometry is not None and geometry.hertz  # DCC on the profiles' curvatures
    hertz_source(config)  # refuses profiles' curvatures where there are none
    _check_contact(config, k12, k3, d1, d2, not hertz)
    _, flange = geometry_source(config)
    if flange == "geometry" and not math.isfinite(geometry.flange[0] - geometry.flange[1]):
        if config.wheel_rail.flange_model == "geometry":
            raise ParameterError(
                f"flange_model geometry: wheel {config.wheel_rail.wheel_profile!r} on rail "
                f"{config.wheel_rail.rail_profile!r} has no flange contact (no contact angle "
                f"of 45 degrees or more within lateral_shift_max); use clearance")
        flange = "clearance"  # auto on flangeless profiles: the seed's dead band
    delta = config.wheelset.delta
    flange_l, flange_r = geometry.flange if flange == "geometry" else (delta, -delta)
    n_track = 0 if table is None else 3 * len(table.y)
    packed = None if geometry is None else geometry.packed()
    n_geom = 0 if packed is None else len(packed)
    p = np.full(N_PARAM + n_track + n_geom, np.nan)
    flat = to_flat(config)
    for entry in packed_slots():
        p[P[entry.slot]] = _slot_value(entry, flat[entry.name])
    derived = {
        "HERTZ_K12": k12,
        "HERTZ_K3": k3,
        "HERTZ_D1": d1,
        "HERTZ_D2": d2,
        "SHEAR": config.material.G,
        "DELTA0": math.atan(ws.lam),  # conical tread: contact angle = cone angle
        "SIN_DELTA0": math.sin(math.atan(ws.lam)),
        "COS_DELTA0": math.cos(math.atan(ws.lam)),
        "KPHI": ws.lam / (ws.a - ws.lam * ws.r0),  # seed Eq. 22
        "CZ": ws.lam * ws.a / (ws.a - ws.lam * ws.r0) ** 2,  # seed Eq. 21
        "TRACK_N": 0.0 if table is None else float(len(table.y)),
        "TRACK_GRID": 0.0 if table is None else table.grid,
        "GEOM_N": 0.0 if geometry is None else float(geometry.values.shape[1]),
        "GEOM_Y0": 0.0 if geometry is None else geometry.y0,
        "GEOM_RATE": 0.0 if geometry is None else 1.0 / geometry.grid,
        "GEOM_BUCKETS": 0.0 if geometry is None else float(len(geometry.buckets)),
        "GEOM_OFF": float(N_PARAM + n_track),
        "GEOM_HERTZ": 1.0 if hertz else 0.0,
        "FLANGE_L": flange_l,
        "FLANGE_R": flange_r,
        "ROLLING_RADIUS": ws.r0 if geometry is None else geometry.rolling_radius(ws.r0),
        "REFINE": 0.0,
        "BREAKS_N": 0.0,
        "BREAKS_OFF": 0.0,
        "YAW_LIFT": ws.lam * ws.a if geometry is None else geometry.yaw_lift,
        "ACT_LATERAL_FORCE": 0.0,  # nothing applied until an actuator is commanded
        "ACT_YAW_TORQUE": 0.0,
        "FRAME_PRELOAD_ROLL": 0.0,  # the bogie's and car's (_pack_bogie)
        "BODY_PRELOAD_ROLL": 0.0,
    }
    for name, value in derived.items():
        p[P[name]] = value
    p[P.AXLE_MASS] = p[P.M]
    if config.options.model in ("bogie", "car"):
        _pack_bogie(config, p, flange == "geometry")
    # DCC: the creep coefficients' shape factors as a checked series (hertz.shape_table)
    u_max, coef = 0.0, np.zeros(SHAPE_SIZE)
    if config.options.contact == "dcc":
        u_max, coef, _ = shape_table(k3, d1, d2, config.material.G,
                                     config.options.hertz_method == "exact")
    p[P.SHAPE_UMAX] = u_max
    p[P.SHAPE_TSCALE] = 2.0 / u_max if u_max > 0.0 else 0.0
    p[P.SHAPE_0:P.SHAPE_0 + SHAPE_SIZE] = coef
    set_axle_load(p, p[P.W_EXT])
    if table is not None:
        p[N_PARAM:N_PARAM + n_track] = table.packed()
    if geometry is not None:
        p[N_PARAM + n_track:] = packed
    unset = [P(i).name for i in np.flatnonzero(np.isnan(p[:N_PARAM]))]
    if unset:
        raise ParameterError(f"packed parameter slots left unset: {', '.join(unset)}")
    return p
