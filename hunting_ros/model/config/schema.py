"""
The parameter schema: every parameter of hunting_ros declared once.

One :class:`Spec` per parameter gives its name, section, kind, default, unit, description,
range or choices, whether it may change at run time, and (for the numbers the compiled
kernels read) its slot in the packed vector. Everything else is derived from this table:
the validation (one function per kind), the ``Config`` dataclasses (``config/params.py``), the
packed vector ``packed.P`` and ``pack.pack``, the shipped ``config/wheelset.yaml``, the
ROS parameter descriptors (``ros/parameters.py``), ``docs/PARAMETERS.md`` and the CLI's
``--set NAME=VALUE``. Adding a parameter is one entry here.

``hunting params --yaml`` / ``--markdown`` print the generated files.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import yaml

KINDS = ("float", "int", "bool", "choice", "str")


class ParameterError(ValueError):
    """A parameter or configuration value is invalid."""


@dataclass(frozen=True)
class Section:
    """A group of parameters: one ``Config`` dataclass and one heading of the YAML/docs."""

    name: str  # attribute of Config: config.wheelset, config.options, ...
    class_name: str  # dataclass name
    heading: str  # YAML comment and docs heading


SECTIONS = (
    Section("options", "ModelOptions", "model structure (read-only at run time)"),
    Section("operating", "Operating", "operating point and integration"),
    Section("wheelset", "Wheelset", "seed Table 2: mechanical parameters"),
    Section("material", "ContactMaterial",
            "contact constants the paper needs but omits (docs/MODEL.md section 3)"),
    Section("track", "TrackSettings",
            "track irregularity (a seed-free extension, docs/MODEL.md section 9)"),
    Section("creep", "CreepLaw",
            "creep law: the seed's linear Kalker law or a saturated one (docs/MODEL.md "
            "section 11)"),
    Section("safety", "SafetySettings",
            "running safety, EN 14363 / UIC 518 (docs/MODEL.md section 10)"),
    Section("wheel_rail", "WheelRail",
            "wheel and rail profiles and the track's geometry (docs/PROFILES.md); the seed's "
            "cone on knife-edge rails by default"),
    Section("sensors", "SensorSettings",
            "the IMU model of every body that carries one (noise, bias, bias drift, rate, "
            "delay; docs/MODEL.md section 13)"),
    Section("actuators", "ActuatorSettings",
            "actuators on each wheelset: a lateral force and a yaw torque through a "
            "first-order lag with rate and magnitude limits (docs/MODEL.md section 14)"),
    Section("controller", "ControllerSettings",
            "the example controller's law, yaw-rate damping (model/control.py): what "
            "yaw_damper_controller runs and, with closed_loop, what the analyses close the "
            "loop with (docs/MODEL.md section 14)"),
    Section("bogie", "BogieSettings",
            "model bogie: the Cooperrider bogie's frame, suspension and wheelsets (docs/MODEL.md "
            "section 15; values from DTU's DYTSI Cooperrider input, each with its source); "
            "the wheel/rail contact is the wheelset section's and wheel_rail's"),
    Section("car", "CarSettings",
            "model car: a car body on two bogies of the bogie section (docs/MODEL.md section "
            "17; values from DTU's DYTSI Cooperrider car, each with its source)"),
    Section("node", "NodeSettings", "sim_node settings (the model ignores them)"),
)
SECTION_NAMES = tuple(s.name for s in SECTIONS)


@dataclass(frozen=True)
class Spec:
    """One parameter.

    :param low, high: bounds of a float or int; ``low_open``/``high_open`` exclude them
    :param slot: name of its entry in the packed vector ``packed.P`` (kernel inputs only);
        a bool packs as 1/0, a choice as its index in ``choices``
    """

    name: str
    section: str
    kind: str
    default: Any
    unit: str  # SI unit; "-" dimensionless; "" for bools, choices and strings
    description: str
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple[str, ...] = ()
    runtime: bool = False
    slot: str | None = None

    def __post_init__(self) -> None:
        if self.kind not in KINDS or self.section not in SECTION_NAMES:
            raise ValueError(f"bad schema entry {self.name!r}")
        if self.kind in ("float", "int") and (self.low is None or self.high is None):
            raise ValueError(f"schema entry {self.name!r} needs finite bounds")
        if self.kind == "choice" and self.default not in self.choices:
            raise ValueError(f"schema entry {self.name!r}: default not among its choices")
        validate(self, self.default)  # the default must be valid itself

    @property
    def interval(self) -> str:
        """The range in interval notation, e.g. ``(0, 150]``."""
        return (f"{'(' if self.low_open else '['}{self.low:g}, {self.high:g}"
                f"{')' if self.high_open else ']'}")

    @property
    def unit_text(self) -> str:
        """Unit for messages: empty for dimensionless and unit-less parameters."""
        return "" if self.unit in ("", "-") else f" {self.unit}"


# ----- validation: one function per kind -----

def _number(spec: Spec, value: Any, cast: type) -> float | int:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or (
            cast is int and not isinstance(value, int)):
        kind = "an integer" if cast is int else "a number"
        raise ParameterError(f"`{spec.name}` must be {kind}{spec.unit_text and ' in'}"
                             f"{spec.unit_text}, got {value!r}")
    number = cast(value)
    below = number <= spec.low if spec.low_open else number < spec.low
    above = number >= spec.high if spec.high_open else number > spec.high
    if not math.isfinite(number) or below or above:
        raise ParameterError(f"`{spec.name}` must be in {spec.interval}{spec.unit_text}, "
                             f"got {value!r}")
    return number


def validate_float(spec: Spec, value: Any) -> float:
    """A finite number inside the range (an int is accepted and becomes a float)."""
    return float(_number(spec, value, float))


def validate_int(spec: Spec, value: Any) -> int:
    """An integer inside the range (a bool is not an integer here)."""
    return int(_number(spec, value, int))


def validate_bool(spec: Spec, value: Any) -> bool:
    """True or false, nothing else."""
    if not isinstance(value, bool):
        raise ParameterError(f"`{spec.name}` must be true or false, got {value!r}")
    return value


def validate_choice(spec: Spec, value: Any) -> str:
    """One of the declared choices."""
    if not isinstance(value, str) or value not in spec.choices:
        raise ParameterError(f"`{spec.name}` must be one of {', '.join(spec.choices)}, "
                             f"got {value!r}")
    return value


def validate_str(spec: Spec, value: Any) -> str:
    """Any string."""
    if not isinstance(value, str):
        raise ParameterError(f"`{spec.name}` must be a string, got {value!r}")
    return value


VALIDATORS = {"float": validate_float, "int": validate_int, "bool": validate_bool,
              "choice": validate_choice, "str": validate_str}


def validate(spec: Spec, value: Any) -> Any:
    """``value`` checked and converted for ``spec``; raises :class:`ParameterError`."""
    return VALIDATORS[spec.kind](spec, value)


# ----- the table -----

def _f(name, section, default, unit, description, low, high, *, lo_open=False, hi_open=False,
       runtime=False, slot=None) -> Spec:
    return Spec(name, section, "float", default, unit, description, low, high, lo_open,
                hi_open, runtime=runtime, slot=slot)


def _b(name, section, default, description, slot=None) -> Spec:
    return Spec(name, section, "bool", default, "", description, slot=slot)


def _c(name, section, default, choices, description, slot=None) -> Spec:
    return Spec(name, section, "choice", default, "", description, choices=choices, slot=slot)


TRACK_KINDS = ("none", "erri_low", "erri_high", "fra_1", "fra_2", "fra_3", "fra_4", "fra_5",
               "fra_6", "file")  # model/track.py
MAX_SPEED = 150.0  # [m/s] far above any tested hunting speed; guards against unit slips
MAX_AXLE_LOAD = 1.0e6  # [N] 100 t on one axle: beyond any freight axle
_BIG = 1e12  # upper bound of stiffness- and damping-like constants (a unit slip guard)

SCHEMA: tuple[Spec, ...] = (
    # --- model structure ---
    _c("model", "options", "3dof", ("2dof", "3dof", "bogie", "car"),
       "equations of motion: 2dof (seed section 3), 3dof (seed section 2), bogie (two "
       "2dof-type wheelsets in a frame, the Cooperrider bogie: docs/MODEL.md section 15), or "
       "car (a car body on two such bogies: section 17)",
       slot="MODEL"),
    _c("contact", "options", "dcc", ("scc", "dcc"),
       "creep coefficients: scc (seed Table 2) or dcc (seed Eqs. 32-47)", slot="DCC"),
    _c("hertz_method", "options", "fit", ("fit", "exact"),
       "Hertz m, n: fit (seed Eqs. 46-47) or exact (complete elliptic integrals)",
       slot="HERTZ_EXACT"),
    Spec("dcc_iterations", "options", "int", 3, "-",
         "fixed-point passes normal load <-> creep coefficients (3dof dcc)", 1, 20,
         slot="DCC_ITER"),
    _b("gravitational_stiffness", "options", True,
       "2dof: lateral gravitational stiffness W lam/(a - lam r0)", slot="SW_GRAV"),
    _b("roll_coupling", "options", True,
       "2dof: roll rate of seed Eq. 22 in the lateral creepage", slot="SW_ROLL"),
    _b("gyroscopic", "options", True,
       "2dof: spin x roll-rate yaw moment I_y Omega phi_dot", slot="SW_GYRO"),
    _b("spin", "options", True, "2dof: f12 and f22 spin terms of seed Eqs. 24-25",
       slot="SW_SPIN"),
    _b("spin_moment", "options", True,
       "2dof, bogie, car: each contact's spin moment M_z = f12 xi_y - f22 xi_sp of seed "
       "Eq. 25 (false: none, DYTSI's contact: its creep forces F_x, F_y only, MODEL.md 17.1)",
       slot="SW_MZ"),
    _b("load_transfer", "options", False,
       "2dof, bogie, car: each wheelset's wheel loads from its roll balance (the lateral "
       "contact forces' lever r0, the suspension's roll moment, the gyroscopic I_y Omega "
       "psi_dot) instead of W/2 each, in the creep saturation, DCC's coefficients and the "
       "normal loads' lateral part (MODEL.md 17.3)", slot="SW_LOAD"),
    _b("free_spin", "options", False,
       "2dof, bogie, car: each wheelset's spin speed settles where its creep forces' "
       "torques about the axle cancel (DYTSI's wheelset spins freely, its BETA), instead of "
       "staying V / r_bar (MODEL.md 17.5)", slot="SW_FREE_SPIN"),
    _b("longitudinal_suspension", "options", True,
       "3dof: the yaw springs also restrain x (docs/MODEL.md E9)", slot="SW_LONG"),
    # --- operating point and integration ---
    _f("speed", "operating", 20.0, "m/s", "forward speed V", 0.0, MAX_SPEED, lo_open=True,
       runtime=True, slot="SPEED"),
    _f("axle_load", "operating", 0.0, "N", "external vertical load W_ext at the axle midpoint",
       0.0, MAX_AXLE_LOAD, runtime=True, slot="W_EXT"),
    _f("time_step", "operating", 5e-4, "s",
       "fixed outer step of the RK4 stepper; substeps are added when stiff", 1e-6, 0.01),
    _f("initial_lateral_displacement", "operating", 1e-3, "m",
       "y at t = 0 and after a reset; starts hunting above the critical speed", -0.05, 0.05,
       lo_open=True, hi_open=True),
    # --- seed Table 2 ---
    _f("m", "wheelset", 1800.0, "kg", "wheelset mass m_w", 0.0, 1e5, lo_open=True, slot="M"),
    _f("Ix", "wheelset", 625.7, "kg m^2", "roll moment of inertia I_wx", 0.0, 1e5,
       lo_open=True, slot="IX"),
    _f("Iy", "wheelset", 133.92, "kg m^2", "spin moment of inertia I_wy", 0.0, 1e5,
       lo_open=True, slot="IY"),
    _f("Iz", "wheelset", 625.7, "kg m^2",
       "yaw moment of inertia; not in Table 2, = Ix (docs/MODEL.md E8)", 0.0, 1e5,
       lo_open=True, slot="IZ"),
    _f("r0", "wheelset", 0.533, "m", "wheel rolling radius", 0.0, 2.0, lo_open=True,
       slot="R0"),
    _f("lam", "wheelset", 0.05, "-", "wheel conicity lambda", 0.0, 1.0, lo_open=True,
       hi_open=True, slot="LAM"),
    _f("a", "wheelset", 0.7176, "m", "half track gauge", 0.0, 2.0, lo_open=True, slot="A"),
    _f("b", "wheelset", 1.0, "m", "half yaw-spring arm", 0.0, 5.0, lo_open=True, slot="B"),
    _f("Cy", "wheelset", 2.1e4, "N s/m", "lateral damping of the primary suspension", 0.0,
       _BIG, slot="CY"),
    _f("Ky", "wheelset", 8.67e4, "N/m", "lateral stiffness of the primary suspension", 0.0,
       _BIG, slot="KY"),
    _f("Kpsi", "wheelset", 8.67e4, "N/m", "yaw (longitudinal) spring stiffness, Table 2's K_x",
       0.0, _BIG, slot="KPSI"),
    _f("Kr", "wheelset", 1.617e7, "N/m", "lateral rail stiffness at the flange", 0.0, _BIG,
       slot="KR"),
    _f("delta", "wheelset", 0.00923, "m", "flange clearance", 0.0, 0.05, lo_open=True,
       slot="DELTA"),
    _f("C1", "wheelset", 1.9230e4, "N s/m", "yaw damper coefficient (seed Eq. 20)", 0.0, _BIG,
       slot="C1"),
    _f("C2", "wheelset", 5.1400e5, "N s^2/m^2", "yaw damper coefficient (seed Eq. 20)", 0.0,
       _BIG, slot="C2"),
    _f("C3", "wheelset", 3.1127e6, "N s^3/m^3", "yaw damper coefficient (seed Eq. 20)", 0.0,
       _BIG, slot="C3"),
    _f("C4", "wheelset", 5.1400e6, "N s^4/m^4", "yaw damper coefficient (seed Eq. 20)", 0.0,
       _BIG, slot="C4"),
    _f("f11", "wheelset", 6.728e6, "N", "lateral creep coefficient (SCC)", 0.0, _BIG,
       slot="F11"),
    _f("f12", "wheelset", 1.2e3, "N m", "lateral/spin creep coefficient (SCC)", 0.0, _BIG,
       slot="F12"),
    _f("f22", "wheelset", 1000.0, "N m^2", "spin creep coefficient (SCC)", 0.0, _BIG,
       slot="F22"),
    _f("f33", "wheelset", 6.728e6, "N", "longitudinal creep coefficient (SCC)", 0.0, _BIG,
       slot="F33"),
    _f("g", "wheelset", 9.81, "m/s^2", "gravitational acceleration", 0.0, 100.0,
       lo_open=True, slot="G_ACC"),
    # --- contact constants the seed omits ---
    _f("E_w", "material", 2.1e11, "Pa", "Young's modulus of the wheel", 0.0, 1e13,
       lo_open=True),
    _f("nu_w", "material", 0.28, "-", "Poisson's ratio of the wheel", 0.0, 0.5, hi_open=True),
    _f("E_r", "material", 2.1e11, "Pa", "Young's modulus of the rail", 0.0, 1e13,
       lo_open=True),
    _f("nu_r", "material", 0.28, "-", "Poisson's ratio of the rail", 0.0, 0.5, hi_open=True),
    _f("wheel_transverse_curvature", "material", 0.0, "1/m",
       "1/R'_w, wheel profile across the tread; 0 = cone", 0.0, 100.0),
    _f("rail_rolling_curvature", "material", 0.0, "1/m",
       "1/R_r, rail along the track; 0 = straight rail", 0.0, 100.0),
    _f("rail_crown_radius", "material", 0.3, "m",
       "R'_r, rail head crown radius (R300 of UIC60/60E1)", 0.0, 100.0, lo_open=True),
    # --- track irregularity ---
    _c("track_irregularity", "track", "erri_low", TRACK_KINDS,
       "lateral alignment of the rails: none (the seed's perfect track), ERRI/ORE B176 low "
       "or high level, FRA class 1-6, or file"),
    _f("track_scale", "track", 0.25, "-",
       "factor on the alignment's amplitude (0.25: docs/MODEL.md 9.3 says why)", 0.0, 10.0),
    Spec("track_seed", "track", "int", 1, "-",
         "seed of the realisation: the same seed gives the same track", 0, 2 ** 31 - 1),
    Spec("track_file", "track", "str", "", "",
         "CSV of distance [m], alignment [m] for track_irregularity `file`"),
    _f("track_min_wavelength", "track", 3.0, "m",
       "shortest wavelength of the alignment (EN 14363: 3 m)", 0.5, 1000.0),
    _f("track_max_wavelength", "track", 150.0, "m",
       "longest wavelength of the alignment (EN 14363: 150 m)", 1.0, 10000.0),
    # --- creep law ---
    _c("creep_law", "creep", "linear", ("linear", "shen_hedrick_elkins", "polach"),
       "tangential contact: linear (seed Eqs. 23-25, unsaturated), shen_hedrick_elkins "
       "(Johnson-Vermeulen saturation of the resultant) or polach (Polach 2000)",
       slot="CREEP_LAW"),
    _f("friction_coefficient", "creep", 0.3, "-",
       "wheel/rail friction mu that bounds the creep forces (saturated laws)", 0.0, 2.0,
       lo_open=True, slot="MU"),
    _f("polach_ka", "creep", 1.0, "-",
       "Polach's reduction factor in the area of adhesion k_A (1: Kalker's initial slope)",
       0.0, 10.0, lo_open=True, slot="POLACH_KA"),
    _f("polach_ks", "creep", 1.0, "-",
       "Polach's reduction factor in the area of slip k_S (1: Kalker's initial slope)",
       0.0, 10.0, lo_open=True, slot="POLACH_KS"),
    _f("polach_friction_ratio", "creep", 1.0, "-",
       "A = mu_inf / mu_0 of Polach's falling friction (1: constant friction)", 0.0, 1.0,
       slot="POLACH_A"),
    _f("polach_friction_decay", "creep", 0.0, "s/m",
       "B of Polach's falling friction mu = mu_0 ((1 - A) exp(-B w) + A), w the slip "
       "speed", 0.0, 100.0, slot="POLACH_B"),
    # --- wheel/rail profiles and track geometry (model/wheel_rail/profiles.py, geometry.py) ---
    Spec("wheel_profile", "wheel_rail", "str", "cone", "",
         "wheel profile: cone (the seed's, conicity lam), s1002, uic519a, uic519b, uic519h, "
         "uic519i (EN 15302 Annex D) or a profile file (two columns in mm, or SIMPACK .prw)"),
    Spec("wheel_profile_right", "wheel_rail", "str", "", "",
         "the right wheel's profile if it differs (as wheel_profile); empty = the same"),
    Spec("rail_profile", "wheel_rail", "str", "knife_edge", "",
         "rail profile: knife_edge (the seed's), 60e1, suic519a (EN 15302 Annex D, already "
         "inclined 1:20) or a profile file (two columns in mm, or SIMPACK .prr)"),
    _f("rail_inclination", "wheel_rail", 0.025, "-",
       "rail inclination as a slope (0.025 = 1:40, 0.05 = 1:20; 0 for a profile that comes "
       "inclined); not used by the knife edge", 0.0, 0.1),
    _f("track_gauge", "wheel_rail", 1.435, "m",
       "track gauge between the gauge points, 14 mm below the rail tops", 1.0, 1.7),
    _f("flange_back_spacing", "wheel_rail", 1.360, "m",
       "distance between the wheels' flange back faces", 0.9, 1.7),
    _f("wheel_radius_left", "wheel_rail", 0.0, "m",
       "rolling radius of the left wheel at its taping line; 0 = r0 (with the cone model, "
       "whose radii are r0, only 0)", 0.0, 1.0),
    _f("wheel_radius_right", "wheel_rail", 0.0, "m",
       "rolling radius of the right wheel at its taping line; 0 = r0", 0.0, 1.0),
    _f("lateral_shift_max", "wheel_rail", 0.012, "m",
       "the contact-geometry table covers lateral shifts of +- this", 0.001, 0.05),
    _f("jump_width", "wheel_rail", 5e-5, "m",
       "width over which the dynamics' table passes a jump of the contact point, centred "
       "on the jump's located shift (0: the jump exactly, met by the stepper as a step of "
       "the forces; continuation's Newton needs a width, MODEL.md 12)", 0.0, 1e-3),
    _b("conicity_roll", "wheel_rail", False,
       "equivalent conicity (EN 15302) from Delta r with the roll of the rigid wheelset "
       "solved (true) or each wheel on its own rail at zero roll (false: what Annex E's "
       "reference values need, docs/PROFILES.md); the contact-geometry table and the "
       "dynamics always solve the roll"),
    _f("profile_smoothing", "wheel_rail", 0.0, "-",
       "smoothing-spline penalty for measured profile files (0: interpolate the points)",
       0.0, 1e3),
    _c("contact_geometry", "wheel_rail", "auto",
       ("auto", "seed", "cone_table", "profiles", "rsgeo"),
       "what the dynamics take the contact geometry from: seed (the seed's cone formulas, "
       "contact fixed at +-a; cone on knife_edge only), cone_table (the same geometry "
       "tabulated and interpolated as profiles are: the check of the table path), profiles "
       "(the contact-geometry table of the profiles, contact point moving), rsgeo (an "
       "RSGEO table of DTU's tools, rsgeo_file: its radii, angles, contact points, Hertz "
       "semi-axes and Kalker coefficients, the flange in it; the profiles unused); "
       "auto = seed for the cone on knife_edge, profiles otherwise (MODEL.md 12, 17.1)"),
    Spec("rsgeo_file", "wheel_rail", "str", "", "",
         "the RSGEO file of contact_geometry rsgeo (DYTSI's input/RSGEO/*/RSGEO.dat "
         "format; `hunting rsgeo` writes one from the profiles)"),
    Spec("rsgeo_table", "wheel_rail", "int", 0, "-",
         "which table of rsgeo_file (0: the first, DYTSI's at rest)", 0, 1000),
    _c("flange_model", "wheel_rail", "auto", ("auto", "clearance", "geometry"),
       "where the flange spring k_r takes hold: clearance (the seed's dead band, "
       "delta) or geometry (the profiles' flange point, where the contact angle "
       "is steepest; a profiles table only); auto = clearance with the seed's cone, "
       "geometry with profiles (MODEL.md 12)"),
    _c("hertz_curvatures", "wheel_rail", "auto", ("auto", "seed", "profiles"),
       "the curvatures of DCC's Hertz ellipse: seed (the material section's constants, "
       "the same for both wheels) or profiles (each wheel's and rail's at its contact "
       "point from the contact-geometry table); auto = profiles on a profiles table with "
       "a rail profile, seed otherwise (MODEL.md 12.1)"),
    # --- running safety ---
    _c("y_over_q_criterion", "safety", "en14363", ("en14363", "nadal"),
       "derailment limit of the 2 m sliding mean of Y/Q: en14363 (y_over_q_limit) or "
       "nadal (from flange_angle_deg and nadal_friction)"),
    _f("y_over_q_limit", "safety", 0.8, "-", "(Y/Q)_lim of EN 14363", 0.0, 5.0, lo_open=True),
    _f("flange_angle_deg", "safety", 70.0, "deg", "flange angle gamma for Nadal's limit "
       "with the seed's cone; on profiles with a flange the profiles' own (the steepest "
       "contact angle, MODEL.md 12)",
       0.0, 90.0, lo_open=True, hi_open=True),
    _f("nadal_friction", "safety", 0.36, "-", "flange/rail friction mu for Nadal's limit",
       0.0, 1.0),
    _f("prudhomme_alpha", "safety", 1.0, "-",
       "alpha of Prud'homme's limit alpha (10 + P0/3) kN on sum Y (1: locomotives and "
       "coaches, 0.85: freight wagons)", 0.0, 2.0, lo_open=True),
    _f("instability_frequency", "safety", 0.0, "Hz",
       "centre f0 of the instability criterion's band f0 +- 2 Hz; 0 = the linear hunting "
       "frequency at the current speed and load", 0.0, 50.0),
    _b("hold_on_derailment", "safety", True,
       "hold the simulation (ERROR) while a wheel's Y/Q exceeds its limit, as a derailment"),
    _f("frame_peak_limit", "safety", 8.0, "m/s^2",
       "bogie: peak criterion on the frame's band-passed lateral acceleration above each "
       "wheelset (docs/MODEL.md 16; set to your standard's value)", 0.0, 1000.0,
       lo_open=True),
    Spec("frame_peak_count", "safety", "int", 6, "-",
         "bogie: successive peaks above frame_peak_limit that raise the peak criterion",
         1, 1000),
    # --- sensors: one IMU model (model/sensors/imu.py), the Gazebo SDF noise fields ---
    _f("imu_rate", "sensors", 200.0, "Hz", "IMU sample rate", 0.0, 10000.0, lo_open=True),
    _f("imu_delay", "sensors", 0.0, "s",
       "IMU output delay, in whole samples (rounded to the sample period)", 0.0, 1.0),
    _f("frame_imu_height", "sensors", 0.0, "m",
       "bogie: height of the frame's IMUs (above each wheelset, x = +-b) above the "
       "frame's centre of mass", -2.0, 2.0),
    Spec("imu_seed", "sensors", "int", 1, "-",
         "seed of the IMU's noise and bias draws: the same seed, the same measurements",
         0, 2 ** 31 - 1),
    _c("imu_bias_model", "sensors", "gauss_markov", ("gauss_markov", "random_walk"),
       "bias drift: a first-order Gauss-Markov process (bias instability the stationary "
       "standard deviation, with its correlation time) or a random walk (bias instability "
       "its standard deviation after 1 s)"),
    _f("imu_bias_correlation_time", "sensors", 100.0, "s",
       "correlation time of the Gauss-Markov bias (Gazebo dynamic_bias_correlation_time)",
       0.0, 1e6, lo_open=True),
    _f("accel_noise_density", "sensors", 2.3e-4, "m/s^2/sqrt(Hz)",
       "accelerometer white noise density (an industrial MEMS IMU: 23 ug/sqrt(Hz)); the "
       "per-sample standard deviation is it times sqrt(imu_rate)", 0.0, 10.0),
    _f("accel_bias", "sensors", 0.0, "m/s^2",
       "accelerometer turn-on bias, mean (Gazebo bias_mean), each axis", -10.0, 10.0),
    _f("accel_bias_stddev", "sensors", 0.0, "m/s^2",
       "spread of the accelerometer turn-on bias, drawn once per run (Gazebo bias_stddev)",
       0.0, 10.0),
    _f("accel_bias_instability", "sensors", 1.3e-4, "m/s^2",
       "accelerometer bias drift (Gazebo dynamic_bias_stddev; random walk: per sqrt(s))",
       0.0, 10.0),
    _f("gyro_noise_density", "sensors", 1.4e-4, "rad/s/sqrt(Hz)",
       "gyroscope white noise density (0.008 deg/s/sqrt(Hz))", 0.0, 1.0),
    _f("gyro_bias", "sensors", 0.0, "rad/s", "gyroscope turn-on bias, mean, each axis",
       -1.0, 1.0),
    _f("gyro_bias_stddev", "sensors", 0.0, "rad/s",
       "spread of the gyroscope turn-on bias, drawn once per run", 0.0, 1.0),
    _f("gyro_bias_instability", "sensors", 3.9e-5, "rad/s",
       "gyroscope bias drift (8 deg/h; random walk: per sqrt(s))", 0.0, 1.0),
    # --- actuators (model/actuators.py) ---
    _f("actuator_bandwidth", "actuators", 20.0, "Hz",
       "-3 dB bandwidth of the actuators' first-order lag (an electromechanical actuator "
       "of active wheelset control: 10-30 Hz)", 0.0, 1e6, lo_open=True),
    _f("lateral_force_limit", "actuators", 20000.0, "N",
       "largest lateral force an actuator applies to its wheelset", 0.0, 1e7, lo_open=True),
    _f("lateral_force_rate_limit", "actuators", 1e6, "N/s",
       "fastest change of the applied lateral force", 0.0, 1e12, lo_open=True),
    _f("yaw_torque_limit", "actuators", 10000.0, "N m",
       "largest yaw torque an actuator applies to its wheelset", 0.0, 1e7, lo_open=True),
    _f("yaw_torque_rate_limit", "actuators", 5e5, "N m/s",
       "fastest change of the applied yaw torque", 0.0, 1e12, lo_open=True),
    # --- the example controller (model/control.py) ---
    _b("closed_loop", "controller", False,
       "the analyses (critical-speed, map) close the loop with the law below"),
    _f("yaw_rate_gain", "controller", 20000.0, "N m s/rad",
       "K of the yaw torque -K x the filtered yaw rate", 0.0, 1e8),
    _f("controller_period", "controller", 0.005, "s",
       "the law's sampling period T (the IMU's stamps)", 1e-4, 10.0),
    _f("yaw_rate_filter", "controller", 0.0, "Hz",
       "first-order low-pass on the yaw rate; 0: none", 0.0, 1e4),
    # --- the bogie (model: bogie; vehicles/bogie.py, docs/MODEL.md section 15). Sources:
    # DYTSI = DTU's DYTSI, input/InputFiles/inputTransient-Cooperrider.xml (XML) and
    # src/Models/CooperriderModel.cpp (CPP), its Cooperrider car; "per side": one of the two
    # elements left and right of each wheelset or of the frame ---
    _f("bogie_wheelset_mass", "bogie", 1022.0, "kg",
       "mass of each wheelset (replaces wheelset.m for the bogie; DYTSI CPP)", 0.0, 1e5,
       lo_open=True, slot="BG_MW"),
    _f("bogie_wheelset_yaw_inertia", "bogie", 678.0, "kg m^2",
       "yaw inertia of each wheelset (replaces wheelset.Iz; DYTSI CPP)", 0.0, 1e5,
       lo_open=True, slot="BG_IWZ"),
    _f("bogie_wheelset_spin_inertia", "bogie", 80.0, "kg m^2",
       "spin inertia of each wheelset, the gyroscopic term (replaces wheelset.Iy; DYTSI "
       "CPP)", 0.0, 1e5, lo_open=True, slot="BG_IWY"),
    _f("frame_mass", "bogie", 2918.9, "kg",
       "bogie frame mass (DYTSI CPP); up to 1e9: a frame held still", 0.0, 1e9,
       lo_open=True, slot="BG_MF"),
    _f("frame_yaw_inertia", "bogie", 6780.0, "kg m^2", "frame yaw inertia (DYTSI CPP)",
       0.0, 1e10, lo_open=True, slot="BG_IFZ"),
    _f("frame_roll_inertia", "bogie", 6780.0, "kg m^2", "frame roll inertia (DYTSI CPP)",
       0.0, 1e10, lo_open=True, slot="BG_IFX"),
    _f("carried_mass", "bogie", 22194.0, "kg",
       "car-body mass the bogie carries: its weight shares the normal loads only (half of "
       "DYTSI CPP's 44388 kg car body, which runs straight)", 0.0, 1e6, slot="BG_MC"),
    _f("semi_wheelbase", "bogie", 1.074, "m",
       "half the axle distance: wheelsets at +-this from the frame centre (DYTSI XML u2)",
       0.0, 5.0, lo_open=True, slot="BG_B"),
    _f("frame_height", "bogie", 0.0762, "m",
       "height of the frame's centre of mass above the axles, where the primary lateral "
       "springs act (DYTSI XML h1)", 0.0, 2.0, slot="BG_H1"),
    _f("primary_lateral_stiffness", "bogie", 1.823e6, "N/m",
       "primary lateral spring, per side (DYTSI XML k1)", 0.0, _BIG, slot="BG_K1"),
    _f("primary_lateral_damping", "bogie", 0.0, "N s/m",
       "primary lateral damper, per side (DYTSI XML D5)", 0.0, _BIG, slot="BG_D5"),
    _f("primary_longitudinal_stiffness", "bogie", 3.646e6, "N/m",
       "primary longitudinal spring, per side: with the lever, the wheelset's yaw "
       "stiffness 2 k2 s1^2 (DYTSI XML k2)", 0.0, _BIG, slot="BG_K2"),
    _f("primary_lever", "bogie", 0.62, "m",
       "lateral half-distance of the primary springs (DYTSI XML s1)", 0.0, 5.0,
       lo_open=True, slot="BG_S1"),
    _f("primary_vertical_stiffness", "bogie", 3.646e6, "N/m",
       "primary vertical spring, per side: the frame's roll stiffness 4 k3 s1^2 (DYTSI XML "
       "k3)", 0.0, _BIG, slot="BG_K3"),
    _f("secondary_lateral_stiffness", "bogie", 1.823e5, "N/m",
       "secondary lateral spring frame - car body, per side (DYTSI XML k4)", 0.0, _BIG,
       slot="BG_K4"),
    _f("secondary_lateral_damping", "bogie", 2.92e4, "N s/m",
       "secondary lateral damper, per side (DYTSI XML D2)", 0.0, _BIG, slot="BG_D2"),
    _f("secondary_lateral_height", "bogie", 0.6584, "m",
       "height of the secondary lateral elements above the frame's centre of mass (DYTSI "
       "XML s2)", -5.0, 5.0, slot="BG_S2"),
    _f("secondary_vertical_stiffness", "bogie", 3.333e5, "N/m",
       "secondary vertical spring, per side: roll stiffness 2 k5 s3^2 (DYTSI XML k5)", 0.0,
       _BIG, slot="BG_K5"),
    _f("secondary_vertical_damping", "bogie", 2.0e4, "N s/m",
       "secondary vertical damper, per side (DYTSI XML D1)", 0.0, _BIG, slot="BG_D1"),
    _f("secondary_vertical_lever", "bogie", 0.68, "m",
       "lateral half-distance of the secondary vertical elements (DYTSI XML s3)", 0.0, 5.0,
       slot="BG_S3"),
    _f("primary_vertical_seat_height", "bogie", 0.0, "m",
       "height above the frame's centre of mass where the primary vertical springs hold the "
       "frame, for their preload's roll moment (MODEL.md 17.4; DYTSI XML v1 = 0.6488; 0: "
       "the preloads' moments left out)", -5.0, 5.0),
    _f("secondary_vertical_seat_height", "bogie", 0.0, "m",
       "height above the frame's centre of mass where the secondary vertical springs bear "
       "on the frame, for their preload's roll moment (MODEL.md 17.4; DYTSI XML v1 + v2 = "
       "0.9488; 0: left out)", -5.0, 5.0),
    _f("secondary_yaw_stiffness", "bogie", 903350.0, "N m/rad",
       "secondary yaw (torsional) spring frame - car body (DYTSI XML k6, which its car "
       "model does not use: it has the yaw dampers below instead)", 0.0, _BIG,
       slot="BG_K6"),
    _f("secondary_yaw_damping", "bogie", 0.0, "N s/m",
       "secondary longitudinal yaw damper, per side (DYTSI XML D6 = 166669 in its car; 0 "
       "here: the classical bogie has the torsional spring)", 0.0, _BIG, slot="BG_D6"),
    _f("yaw_damper_lever", "bogie", 1.35, "m",
       "lateral half-distance of the yaw dampers (DYTSI CPP a + l1 + l2)", 0.0, 5.0,
       slot="BG_S4"),
    _f("bogie_flange_clearance", "bogie", 0.00923, "m",
       "flange clearance of the dead-band flange spring, the cone's (seed Table 2: "
       "Kaas-Petersen's own value was not reachable, docs/MODEL.md 15)", 0.0, 0.05,
       lo_open=True, slot="BG_DELTA"),
    _f("bogie_flange_stiffness", "bogie", 1.617e7, "N/m",
       "lateral rail stiffness at the flange (seed Table 2, as the clearance)", 0.0, _BIG,
       slot="BG_KR"),
    # --- the car (model: car; vehicles/car.py, docs/MODEL.md section 17): a car body on two
    # bogies of the bogie section. Sources: DYTSI src/Models/CooperriderModel.cpp (CPP) and
    # input/InputFiles/inputTransient-Cooperrider.xml (XML) ---
    _f("car_body_mass", "car", 44388.0, "kg", "car body mass (DYTSI CPP); half of its "
       "weight on each bogie (replaces carried_mass for the car)", 0.0, 1e7, lo_open=True,
       slot="CAR_MC"),
    _f("car_body_yaw_inertia", "car", 5.6e6, "kg m^2", "car body yaw inertia (DYTSI CPP Iz)",
       0.0, 1e10, lo_open=True, slot="CAR_ICZ"),
    _f("car_body_roll_inertia", "car", 2.8e5, "kg m^2",
       "car body roll inertia (DYTSI CPP Ix)", 0.0, 1e10, lo_open=True, slot="CAR_ICX"),
    _f("bogie_half_spacing", "car", 7.5, "m",
       "half the distance between the bogie centres (DYTSI XML u1)", 0.0, 50.0, lo_open=True,
       slot="CAR_L"),
    _f("car_body_seat_height", "car", 0.9, "m",
       "height of the car body's centre of mass above the seats of the secondary lateral "
       "springs (DYTSI XML h2 - s2 = 1.5584 - 0.6584)", -5.0, 5.0, slot="CAR_H"),
    _f("car_body_vertical_seat_depth", "car", 0.0, "m",
       "depth below the car body's centre of mass where the secondary vertical springs bear "
       "on it: their preload m_c g gives the roll moment m_c g v4 phi_c (MODEL.md 17.4; "
       "DYTSI XML v4 = 0.3096; 0: left out)", -5.0, 5.0),
    # --- sim_node ---
    _f("publish_rate", "node", 100.0, "Hz", "output rate in sim time, at most 1/time_step",
       0.1, 10000.0),
    _f("real_time_factor", "node", 1.0, "-",
       "sim seconds per wall second; 0 = as fast as possible", 0.0, 1000.0, runtime=True),
    _b("publish_clock", "node", True,
       "publish sim time on /clock (header stamps are sim time; README 'Time')"),
    _f("flange_hold_time", "node", 1.0, "s",
       "flange_contact stays true this long (sim time) after the last contact", 0.0, 60.0),
    _f("diagnostics_rate", "node", 1.0, "Hz",
       "/diagnostics rate, plus one message on every change", 0.01, 100.0),
    _f("marker_rate", "node", 20.0, "Hz",
       "wheelset_markers rate in sim time; 0 = no markers", 0.0, 1000.0),
    _f("marker_exaggeration", "node", 20.0, "-",
       "scale of the lateral motion (y, yaw, roll) in wheelset_markers", 1.0, 1000.0,
       runtime=True),
    _f("marker_force_scale", "node", 2e-5, "m/N",
       "length of the creep-force arrows in wheelset_markers per newton", 0.0, 1.0),
    _b("record", "node", False, "record every output and accepted command to an MCAP bag"),
    Spec("record_path", "node", "str", "", "",
         "bag folder; empty = runs/sim_<UTC time>_<pid> in the working directory"),
    _f("record_split_size", "node", 0.0, "MB",
       "start a new .mcap file of the bag after this much; 0 = never", 0.0, 1e6),
    _f("record_split_duration", "node", 0.0, "s",
       "start a new .mcap file after this much sim time; 0 = never", 0.0, 1e7),
    Spec("foxglove_port", "node", "int", 0, "-",
         "Foxglove WebSocket server on this TCP port (8765 is Foxglove's); 0 = off",
         0, 65535),
    Spec("foxglove_host", "node", "str", "127.0.0.1", "",
         "address the Foxglove server binds to (0.0.0.0: every interface)"),
    _c("executor", "node", "events", ("events", "single_threaded"),
       "rclpy executor of `ros2 run`: Jazzy's EventsExecutor (rclpy.experimental; half the "
       "CPU per simulated second, bench/bench_publish.py), or SingleThreadedExecutor"),
    _c("stepping", "node", "free", ("free", "lockstep"),
       "free: sim time runs on its own (real_time_factor); lockstep: it advances only when "
       "asked, a control period at a time (cmd/step, the ~/step service)"),
    _b("synchronous", "node", False,
       "lockstep: each control period waits for a cmd/yaw_torque or cmd/lateral_force "
       "stamped with its start (a controller answering the IMU), at most sync_timeout"),
    _f("control_period", "node", 0.005, "s",
       "a control period: the lockstep's unit, a whole number of time steps", 1e-6, 10.0),
    _f("sync_timeout", "node", 1.0, "s",
       "synchronous: wall time a period waits for its command before it steps on with the "
       "last one held (counted on /diagnostics)", 0.0, 3600.0, lo_open=True),
    _b("publisher_thread", "node", True,
       "DDS writes from a thread of their own, through rcl with the GIL released "
       "(ros/outbox.py; bench/bench_publish.py); false: on the stepping thread"),
)

BY_NAME: dict[str, Spec] = {spec.name: spec for spec in SCHEMA}
assert len(BY_NAME) == len(SCHEMA), "duplicate parameter names in the schema"
RUNTIME = tuple(spec.name for spec in SCHEMA if spec.runtime)
# parameters rclpy declares itself on every Jazzy node (a `ros2 param dump` carries them),
# and the QoS overrides rclpy reads only for publishers created with overriding options
# (none here): a params file may set them, rclpy applies or ignores them as it does
ROS_BUILTIN = frozenset({"use_sim_time", "start_type_description_service"})
ROS_BUILTIN_PREFIXES = ("qos_overrides.",)


def ros_builtin(name: str) -> bool:
    """Whether ``name`` is a parameter rclpy itself handles, not the schema's."""
    return name in ROS_BUILTIN or name.startswith(ROS_BUILTIN_PREFIXES)


def spec(name: str) -> Spec:
    """The entry of ``name``; raises :class:`ParameterError` for an unknown name."""
    try:
        return BY_NAME[name]
    except KeyError:
        raise ParameterError(f"unknown parameter `{name}`") from None


def check(name: str, value: Any) -> Any:
    """``value`` validated for the parameter ``name`` (``check('speed', 30)`` -> 30.0)."""
    return validate(spec(name), value)


def defaults() -> dict[str, Any]:
    """Every parameter's default, in schema order."""
    return {s.name: s.default for s in SCHEMA}


def packed_slots() -> list[Spec]:
    """The entries the kernels read, in packed-vector order."""
    return [s for s in SCHEMA if s.slot]


# ----- generated files -----

def yaml_value(value: Any) -> str:
    """``value`` as it is written in a YAML parameter file."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        text = repr(value)
        mantissa, _, exponent = text.partition("e")
        if "." not in mantissa and exponent:  # YAML 1.1 reads 1e-05 as a string
            text = f"{mantissa}.0e{exponent}"
        return text
    if isinstance(value, str):  # quoted only where YAML would read something else
        return value if value and yaml.safe_load(value) == value else f'"{value}"'
    return str(value)


def _comment(s: Spec) -> str:
    return f"{s.description}{f' [{s.unit}]' if s.unit else ''}"


def yaml_text() -> str:
    """``config/wheelset.yaml``: every default in the ROS 2 parameter-file shape."""
    lines = [
        "# GENERATED from hunting_ros/model/config/schema.py by",
        "#   hunting params --yaml > config/wheelset.yaml",
        "# Do not edit: change the schema (test/test_schema.py fails when they differ).",
        "# The nominal wheelset of seed Table 2 plus the constants the paper omits, in the",
        "# ROS 2 parameter-file shape: sim_node reads it with --ros-args --params-file, the",
        "# CLI and the tests with hunting_ros.model.params.load_config. Run-time parameters",
        "# (settable while the node runs) are marked [run time]; docs/PARAMETERS.md has ranges.",
        "/**:",
        "  ros__parameters:",
    ]
    for section in SECTIONS:
        lines.append(f"    # --- {section.heading} ---")
        for s in (s for s in SCHEMA if s.section == section.name):
            entry = f"    {s.name}: {yaml_value(s.default)}"
            flag = " [run time]" if s.runtime else ""
            lines.append(f"{entry:<40} # {_comment(s)}{flag}")
    return "\n".join(lines) + "\n"


def markdown_text() -> str:
    """``docs/PARAMETERS.md``: the table of every parameter."""
    out = [
        "# Parameters",
        "",
        "<!-- GENERATED from hunting_ros/model/config/schema.py by "
        "`hunting params --markdown > docs/PARAMETERS.md`; do not edit. -->",
        "",
        "Every parameter of `sim_node`, `config/wheelset.yaml` and the CLI's `--set NAME=VALUE`,"
        " with its default, unit and allowed values. *Run time* parameters may change while "
        "the node runs (`ros2 param set`, or the `cmd/*` topics for speed and load); the "
        "others are read-only once the node has started. The ROS parameter descriptors carry "
        "the same ranges (`ros2 param describe /sim_node speed`).",
        "",
    ]
    for section in SECTIONS:
        out += [f"## {section.heading[0].upper()}{section.heading[1:]}", "",
                "| name | default | unit | allowed | run time | meaning |",
                "|---|---|---|---|---|---|"]
        for s in (s for s in SCHEMA if s.section == section.name):
            if s.kind in ("float", "int"):
                allowed = s.interval + (" integer" if s.kind == "int" else "")
            elif s.kind == "choice":
                allowed = ", ".join(f"`{c}`" for c in s.choices)
            elif s.kind == "bool":
                allowed = "true, false"
            else:
                allowed = "text"
            out.append(f"| `{s.name}` | `{yaml_value(s.default)}` | {s.unit or ''} | "
                       f"{allowed} | {'yes' if s.runtime else ''} | {s.description} |")
        out.append("")
    return "\n".join(out)
