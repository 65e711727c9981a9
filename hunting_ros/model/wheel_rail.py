"""
The configuration's wheel/rail geometry: its profiles placed, its contact-geometry table,
and the EN 15302 Annex E reference combinations (docs/PROFILES.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import profiles
from .conicity import Conicity, DeltaR, conicity
from .geometry import ContactTable, GeometryInput, table
from .params import Config, ParameterError

TABLE_POINTS_PER_MM = 20  # rows of the contact-geometry table per mm of shift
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


def contact_table(config: Config, points: int | None = None) -> ContactTable:
    """The contact-geometry table of ``config`` over +- ``lateral_shift_max``."""
    half = config.wheel_rail.lateral_shift_max
    count = points or int(2 * round(half * 1000 * TABLE_POINTS_PER_MM / 2)) + 1
    return table(geometry_input(config), half, count)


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
