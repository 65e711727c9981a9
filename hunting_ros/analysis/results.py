"""
The analysis results: frozen records with their JSON keys (DESIGN.md section 6).

What ``critical-speed``, ``sweep``, ``continuation``, ``map``, ``paper-figures`` and
``analyze`` compute is one of these; the algorithms build them, the reporter
(``report.py``) and the plots read them, and ``from_json`` reads back what ``to_json``
wrote (also JSON of earlier versions with the same keys). docs/ANALYSIS.md defines every
quantity.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model.config.records import Record, key

TRIVIAL_TOL = 0.1  # a cycle's stability is told only if its trivial multiplier is this near 1
# a motion with a wheel unloaded (N <= 0) at least this share of its samples is outside the
# model, rigid contact on both wheels: neither hunting nor stable (sweep and continuation)
LIFTED_SHARE = 0.5


def lifted(normal_min: np.ndarray) -> bool:
    """Whether samples of min(N_L, N_R) [N] have a wheel unloaded LIFTED_SHARE of the time."""
    return bool(normal_min.size) and float(np.mean(normal_min <= 0.0)) >= LIFTED_SHARE


@dataclass(frozen=True)
class Case(Record):
    """One model x contact x load combination."""

    model: str = key("model")
    contact: str = key("contact")
    axle_load: float = key("axle_load_n")  # [N]

    @property
    def label(self) -> str:
        """Short label for plots: '3dof dcc 18 kN'."""
        return f"{self.model} {self.contact} {self.axle_load / 1000:g} kN"


def _coefficients_json(values: tuple[float, float, float, float]) -> dict:
    f11, f12, f22, f33 = values
    return {"f11_n": f11, "f12_nm": f12, "f22_nm2": f22, "f33_n": f33}


def _coefficients_value(data: dict) -> tuple[float, float, float, float]:
    return (data["f11_n"], data["f12_nm"], data["f22_nm2"], data["f33_n"])


@dataclass(frozen=True)
class ModeComponent(Record):
    """One body's share of the hunting mode: amplitude relative to the leading wheelset's
    lateral displacement (m/m or rad/m) and phase to it [deg] (``linear.mode_shape``).
    """

    state: str = key("state")
    amplitude: float = key("amplitude_per_y1", digits=4)
    phase: float = key("phase_deg", digits=1)


@dataclass(frozen=True)
class CriticalSpeed(Record):
    """Linear (Hopf) critical speed of one case (``hunting critical-speed``)."""

    model: str = key("model")
    contact: str = key("contact")
    axle_load: float = key("axle_load_n")  # [N]
    speed: float | None = key("linear_critical_speed_mps", digits=4)  # None: stable
    frequency: float | None = key("hunting_frequency_hz", digits=4)  # at the speed [Hz]
    # f11, f12, f22, f33 at the centre [N, N m, N m^2, N]
    creep_coefficients: tuple[float, float, float, float] = key(
        "creep_coefficients", encode=_coefficients_json, decode=_coefficients_value)
    success: bool = True
    message: str = "ok"
    # the hunting mode at the speed (the bogie's: which bodies move, in which phase)
    mode_shape: tuple[ModeComponent, ...] = key("mode_shape", item=ModeComponent,
                                                present=lambda r: bool(r.mode_shape),
                                                default=())


@dataclass(frozen=True)
class ControlledCriticalSpeed(Record):
    """The critical speed with the yaw-rate controller closing the loop (``hunting
    critical-speed --controller``, analysis/closed_loop.py), beside the open loop's.
    """

    model: str = key("model")
    contact: str = key("contact")
    axle_load: float = key("axle_load_n")  # [N]
    gain: float = key("yaw_rate_gain_nms")  # K [N m s/rad]
    period: float = key("control_period_s")  # T [s]
    filter_cutoff: float = key("filter_cutoff_hz")  # [Hz]
    speed: float | None = key("controlled_critical_speed_mps", digits=4)  # None: stable
    frequency: float | None = key("hunting_frequency_hz", digits=4)
    open_loop: CriticalSpeed = key("open_loop", item=CriticalSpeed)
    success: bool = True
    message: str = "ok"
    latency: float = key("command_latency_s", default=0.0)  # [s] each command's, late


@dataclass(frozen=True)
class EquivalentCones(Record):
    """A profile model's linear critical speed beside the cones that stand for it
    (``hunting critical-speed --equivalent-cone``, MODEL.md 12): the cone of the profiles'
    equivalent conicity at an amplitude (EN 15302), and the cone of the table's slope of
    Delta r / 2 at the centre (its small-amplitude conicity).
    """

    profiles: CriticalSpeed = key("profiles", item=CriticalSpeed)
    amplitude: float = key("amplitude_m")  # [m]
    conicity: float = key("equivalent_conicity", digits=6)  # tan gamma_e at the amplitude
    cone: CriticalSpeed = key("equivalent_cone", item=CriticalSpeed)
    centre_conicity: float = key("centre_conicity", digits=6)  # d(Delta r / 2)/dy at 0
    centre_cone: CriticalSpeed = key("centre_cone", item=CriticalSpeed)


@dataclass(frozen=True)
class SweepPoint(Record):
    """One simulated point of a brute-force sweep and its steady state.

    ``steady`` is one of steady.STEADY_STATES, "failed" (the state stopped being finite),
    "unsettled": two or more Poincare peaks that the cycle's Floquet multipliers show to
    be a slow transient, not a period doubling (docs/ANALYSIS.md), or "wheel_lift": the
    settled motion keeps a wheel unloaded (a normal load <= 0) at least half the time
    (LIFTED_SHARE), outside the model; such a point counts neither as hunting
    nor as stable.
    """

    speed: float = key("speed_mps")
    branch: str = key("branch")  # small | large (the initial disturbance)
    max_abs_y: float | None = key("max_abs_y_m")  # steady amplitude [m]
    max_abs_psi: float | None = key("max_abs_psi_rad")
    y_peaks: tuple[float, ...] = key("y_peaks_m")  # distinct Poincare peaks [m]
    frequency: float | None = key("frequency_hz")  # of the analysed window [Hz]
    flange_contact: bool | None = key("flange_contact")
    steady: str = key("steady")
    hunting: bool = key("hunting")
    simulated: float = key("simulated_s")  # simulated time including extensions [s]
    # the largest Lyapunov exponent of the settled motion and its error [1/s] (sweep
    # --lyapunov: analysis/lyapunov.py; written only where measured)
    lyapunov: float | None = key("largest_lyapunov_exponent_per_s", digits=6, default=None,
                                 present=lambda p: p.lyapunov is not None)
    lyapunov_error: float | None = key("lyapunov_error_per_s", digits=6, default=None,
                                       present=lambda p: p.lyapunov is not None)


@dataclass(frozen=True)
class LyapunovExponent(Record):
    """The largest Lyapunov exponent of a run (``hunting lyapunov``, analysis/lyapunov.py):
    Benettin's two trajectories, renormalised every ``interval``.
    """

    model: str = key("model")
    contact: str = key("contact")
    speed: float = key("speed_mps")
    exponent: float | None = key("largest_lyapunov_exponent_per_s", digits=6)  # [1/s]
    error: float | None = key("standard_error_per_s", digits=6)  # [1/s], of the blocks
    interval: float = key("renormalisation_interval_s")
    measured: float = key("measured_s")  # simulated time counted (after the transient)
    verdict: str = key("verdict")  # chaotic | periodic | decaying | failed
    final_y: float | None = key("final_abs_y_m")  # |y| at the end: rest or a cycle


@dataclass(frozen=True)
class RampRun(Record):
    """The one-run (GENSYS) deceleration of a case: its envelope against speed."""

    speeds: tuple[float, ...] = key("speeds_mps")
    envelope: tuple[float, ...] = key("envelope_m")  # 1 s windows
    collapse_speed: float | None = key("collapse_speed_mps")
    forced_envelope: float = key("forced_envelope_m")  # noise floor (0 on a perfect track)
    hunting_at_start: bool = key("hunting_at_start")


@dataclass(frozen=True)
class Portrait:
    """A trajectory for a phase portrait (seed Fig. 13)."""

    y: np.ndarray  # [m]
    vy: np.ndarray  # [m/s]
    yaw: np.ndarray  # [rad]
    vyaw: np.ndarray  # [rad/s]
    delta: float  # flange clearance [m]


@dataclass(frozen=True)
class CaseResult(Record):
    """Everything a sweep found for one case (a JSON object of ``hunting sweep``)."""

    case: Case
    points: tuple[SweepPoint, ...] = key("points", item=SweepPoint, default=())
    linear_critical_speed: float | None = key("linear_critical_speed_mps", digits=4,
                                              default=None)
    nonlinear_critical_speed: float | None = key("nonlinear_critical_speed_mps", digits=4,
                                                 default=None)
    nonlinear_critical_speed_ramp: float | None = key("nonlinear_critical_speed_ramp_mps",
                                                      digits=4, default=None)
    sweep_onset_speed: float | None = key("sweep_onset_speed_mps", digits=4, default=None)
    flange_onset_speed: float | None = key("flange_onset_speed_mps", digits=4, default=None)
    hopf_type: str | None = key("hopf_type", default=None)
    period_doubling_speed: float | None = key("period_doubling_speed_mps", digits=4,
                                              default=None)
    hunting_frequency: float | None = None  # linear, at the critical speed [Hz]
    ramp: RampRun | None = None
    refined: tuple[SweepPoint, ...] = ()  # extra points inside the grid's brackets

    def to_json(self) -> dict:
        """DESIGN.md section 6 keys: the case's, then the speeds, then the points."""
        return {**self.case.to_json(), **super().to_json()}

    @classmethod
    def from_json(cls, data, **extra):
        """The result of a ``hunting sweep --json`` object (points only, no ramp)."""
        return super().from_json(data, case=Case.from_json(data), **extra)

    def all_points(self, branch: str | None = None) -> list[SweepPoint]:
        """Grid and refined points (of one branch), by speed."""
        return sorted((p for p in self.points + self.refined
                       if branch is None or p.branch == branch), key=lambda p: p.speed)

    @property
    def unsettled_doubling_speeds(self) -> tuple[float, ...]:
        """Speeds of the points whose peaks looked like a period doubling but were a slow
        transient (Floquet check), in order.
        """
        return tuple(sorted({p.speed for p in self.points if p.steady == "unsettled"}))

    @property
    def wheel_lift_speeds(self) -> tuple[float, ...]:
        """Speeds of the points whose settled motion lifts a wheel (outside the model),
        grid and refinements, in order.
        """
        return tuple(sorted({p.speed for p in self.points + self.refined
                             if p.steady == "wheel_lift"}))


def _complex_pairs(values) -> list[list[float]]:
    return [[float(m.real), float(m.imag)] for m in values]


def _complex_array(pairs) -> np.ndarray:
    return np.array([complex(re, im) for re, im in pairs], dtype=complex)


def _complex_pair(value: complex) -> list[float]:
    return [float(value.real), float(value.imag)]


@dataclass(frozen=True)
class CyclePoint(Record):
    """One periodic orbit of a continuation branch."""

    speed: float = key("speed_mps")  # [m/s]
    period: float = key("period_s")  # [s]
    frequency: float = key("frequency_hz")  # 1 / period [Hz]
    amplitude_y: float = key("amplitude_y_m")  # max |y| over the orbit [m]
    amplitude_yaw: float = key("amplitude_yaw_rad")  # max |psi| over the orbit [rad]
    # non-trivial Floquet multipliers (complex)
    multipliers: np.ndarray = key("multipliers", encode=_complex_pairs, decode=_complex_array)
    trivial: complex = key("trivial_multiplier", encode=_complex_pair,
                           decode=lambda v: complex(*v))  # the one along the flow, ideally 1
    stable_flag: bool = key("stable", default=None)  # as written (derived from multipliers)
    flange: bool = key("flange_contact", default=False)  # max |y| > delta
    state: np.ndarray | None = None  # reduced state at the section (y_dot = 0)
    tangent: np.ndarray | None = None  # of the branch at this point (scaled units)
    # a wheel unloaded (N <= 0) LIFTED_SHARE of the orbit (None: not known, read from JSON)
    wheel_lift: bool | None = None
    # max |y| of any wheelset over the orbit [m] (a bogie's, a car's; None: read from JSON)
    amplitude_wheelsets: float | None = None

    @property
    def stable(self) -> bool:
        """All non-trivial multipliers inside the unit circle."""
        return bool(np.all(np.abs(self.multipliers) < 1.0))

    def __post_init__(self) -> None:
        object.__setattr__(self, "stable_flag", self.stable)

    @property
    def resolved(self) -> bool:
        """Whether the monodromy is accurate enough to judge stability by: its trivial
        multiplier (1 exactly for the flow) within TRIVIAL_TOL of 1. A few of the 3DOF's
        flange cycles on profiles miss it (hundreds before the flow map split its steps
        at the table's breaks: docs/ANALYSIS.md "A wheelset on real profiles").
        """
        return abs(abs(self.trivial) - 1.0) <= TRIVIAL_TOL

    @property
    def loaded(self) -> bool:
        """Not known to lift a wheel: inside the model (rigid contact on both wheels)."""
        return not self.wheel_lift

    @property
    def largest_multiplier(self) -> float:
        """Modulus of the largest non-trivial multiplier."""
        return float(np.max(np.abs(self.multipliers))) if len(self.multipliers) else 0.0


@dataclass(frozen=True)
class SpecialPoint(Record):
    """A bifurcation (or the flange onset) located on a branch."""

    kind: str = key("kind")  # hopf, fold, period_doubling, torus, branch_point, pitchfork,
    #                          flange_onset (analysis/continuation.py)
    speed: float = key("speed_mps", digits=4)  # [m/s]
    period: float = key("period_s")  # [s]
    amplitude_y: float = key("amplitude_y_m")  # [m]
    beside_stable: bool = key("beside_stable", default=True)  # a stable cycle beside it


@dataclass(frozen=True)
class Branch(Record):
    """A followed branch of limit cycles."""

    label: str = key("label")
    period_multiple: int = key("period_multiple")  # 1: from the Hopf point; 2: doubled
    success: bool = key("success")
    message: str = key("message")
    specials: tuple[SpecialPoint, ...] = key("special_points", item=SpecialPoint)
    points: tuple[CyclePoint, ...] = key("points", item=CyclePoint)


@dataclass(frozen=True)
class ContinuationCase(Record):
    """The followed branches of one case and the speeds read off them
    (a JSON object of ``hunting continuation``).
    """

    model: str = key("model")
    contact: str = key("contact")
    axle_load: float = key("axle_load_n")
    creep_law: str = key("creep_law", default="linear")
    friction_coefficient: float | None = key("friction_coefficient", default=None)
    speed_min: float = key("speed_min_mps", default=None)
    speed_max: float = key("speed_max_mps", default=None)
    time_step: float = key("time_step_s", default=None)
    linear_critical_speed: float | None = key("linear_critical_speed_mps", digits=4,
                                              default=None)
    hopf_speed: float | None = key("hopf_speed_mps", digits=4, default=None)
    hopf_type: str | None = key("hopf_type", default=None)
    nonlinear_critical_speed: float | None = key("nonlinear_critical_speed_mps", digits=4,
                                                 default=None)
    flange_onset_speed: float | None = key("flange_onset_speed_mps", digits=4, default=None)
    fold_speeds: tuple[float, ...] = key("fold_speeds_mps", default=())
    period_doubling_speeds: tuple[float, ...] = key("period_doubling_speeds_mps", default=())
    torus_speeds: tuple[float, ...] = key("torus_speeds_mps", default=())
    # a real multiplier through +1 where the branch does not fold (written only when found)
    branch_point_speeds: tuple[float, ...] = key(
        "branch_point_speeds_mps", default=(), present=lambda r: bool(r.branch_point_speeds))
    # branch points where a symmetric cycle loses its symmetry (written only when found)
    pitchfork_speeds: tuple[float, ...] = key(
        "pitchfork_speeds_mps", default=(), present=lambda r: bool(r.pitchfork_speeds))
    # cycles whose stability the monodromy cannot tell (CyclePoint.resolved): how many, and
    # the range of their speeds (empty: none)
    unresolved_points: int = key("unresolved_points", default=0)
    unresolved_speeds: tuple[float, ...] = key("unresolved_speed_range_mps", default=())
    # cycles that keep a wheel unloaded LIFTED_SHARE of their orbit (outside the model, not
    # taken for the nonlinear critical speed): how many, and the range of their speeds
    wheel_lift_points: int = key("wheel_lift_points", default=0)
    wheel_lift_speeds: tuple[float, ...] = key("wheel_lift_speed_range_mps", default=())
    branches: tuple[Branch, ...] = key("branches", item=Branch, default=())

    @property
    def case(self) -> Case:
        """The model x contact x load."""
        return Case(self.model, self.contact, self.axle_load)

    @property
    def label(self) -> str:
        """Short label: '3dof dcc 18 kN'."""
        return self.case.label

    @property
    def success(self) -> bool:
        """Whether the main branch was followed."""
        return bool(self.branches and self.branches[0].success)


@dataclass(frozen=True)
class SweepWithContinuation(Record):
    """``sweep --method both``: a sweep's case with the continuation of the same case."""

    sweep: CaseResult
    continuation: ContinuationCase = key("continuation", item=ContinuationCase)

    def to_json(self) -> dict:
        """The sweep's object with its continuation under ``continuation``."""
        return {**self.sweep.to_json(), **super().to_json()}

    @classmethod
    def from_json(cls, data, **extra):
        """Both halves of a ``sweep --method both`` object."""
        return super().from_json(data, sweep=CaseResult.from_json(data), **extra)


@dataclass(frozen=True)
class Axis(Record):
    """One varied parameter of a map and its values."""

    name: str = key("name")
    unit: str = key("unit")
    values: tuple[float, ...] = key("values")


@dataclass(frozen=True)
class MapPoint(Record):
    """The critical speeds at one grid point of a map (``values``: parameter -> value)."""

    values: dict = key("values")
    linear_critical_speed: float | None = key("linear_critical_speed_mps", digits=4)
    hunting_frequency: float | None = key("hunting_frequency_hz", digits=4)
    message: str = key("message")
    method: str = "none"  # the nonlinear method: none | ramp | continuation
    nonlinear_critical_speed: float | None = key(
        "nonlinear_critical_speed_mps", digits=4, default=None,
        present=lambda p: p.method != "none")
    hopf_type: str | None = key("hopf_type", default=None,
                                present=lambda p: p.method == "continuation")

    @classmethod
    def from_json(cls, data, **extra):
        """A point of a map's JSON (or its cache); the method from the keys present."""
        method = ("continuation" if "hopf_type" in data else
                  "ramp" if "nonlinear_critical_speed_mps" in data else "none")
        return super().from_json(data, **{"method": method, **extra})


@dataclass(frozen=True)
class StabilityMap(Record):
    """Critical speeds over a grid of one or two parameters (``hunting map``)."""

    model: str = key("model")
    contact: str = key("contact")
    nonlinear_method: str = key("nonlinear_method")
    speed_min: float = key("speed_min_mps")
    speed_max: float = key("speed_max_mps")
    axes: tuple[Axis, ...] = key("axes", item=Axis)
    nominal: MapPoint = key("nominal", item=MapPoint)  # the config without the grid
    points: tuple[MapPoint, ...] = key("points", item=MapPoint)  # first axis slowest
    cache: str | None = key("cache", default=None)
    request: str = key("request", default="")

    def grid(self, what: str = "linear") -> np.ndarray:
        """The linear (or ``nonlinear``) critical speed over the axes (NaN: none)."""
        attr = "nonlinear_critical_speed" if what == "nonlinear" else "linear_critical_speed"
        values = [np.nan if getattr(p, attr) is None else getattr(p, attr) for p in self.points]
        return np.array(values, dtype=float).reshape([len(a.values) for a in self.axes])


@dataclass(frozen=True)
class RampPoint(Record):
    """One 1 s window of a ramp recording."""

    speed: float = key("speed_mps")  # mean over the window [m/s]
    branch: str = key("branch")  # up | down | hold
    max_abs_y: float = key("max_abs_y_m")
    frequency: float | None = key("frequency_hz")
    flange_contact: bool = key("flange_contact")
    time: float = key("time_s")  # window start [s]
    y_over_q_max: float | None = key("y_over_q_max", default=None)
    track_shift_force_max: float | None = key("track_shift_force_max_n", default=None)
    instability_rms_max: float | None = key("instability_rms_max_n", default=None)


def _exceeded(limit: str):
    return key(f"{limit}_limit_exceeded_speed_mps", default=None)


@dataclass(frozen=True)
class RampAnalysis(Record):
    """One constant-load stretch of a ramp recording (``hunting analyze``)."""

    model: str = key("model")
    contact: str = key("contact")
    axle_load: float = key("axle_load_n")
    linear_critical_speed: float | None = key("linear_critical_speed_mps")
    nonlinear_critical_speed: float | None = key("nonlinear_critical_speed_mps")
    onset_speed_up: float | None = key("hunting_onset_speed_up_mps")
    # first speed on the way up at which each running-safety quantity exceeds its limit
    instability_exceeded: float | None = _exceeded("instability")
    y_over_q_exceeded: float | None = _exceeded("y_over_q")
    track_shift_force_exceeded: float | None = _exceeded("track_shift_force")
    points: tuple[RampPoint, ...] = key("points", item=RampPoint, default=())
    limits: Any = None  # the running-safety limits at this load (model.safety.Limits)

    @property
    def limit_exceeded_speed(self) -> dict[str, float | None]:
        """Running-safety quantity -> first speed on the way up above its limit."""
        return {"y_over_q": self.y_over_q_exceeded,
                "track_shift_force": self.track_shift_force_exceeded,
                "instability_rms": self.instability_exceeded}


def _array(values) -> np.ndarray:
    return np.asarray(values, float)


@dataclass(frozen=True)
class ProfilePair(Record):
    """The profiles a wheel/rail result is of."""

    wheel_left: str = key("wheel_profile_left")
    wheel_right: str = key("wheel_profile_right")
    rail: str = key("rail_profile")
    rail_inclination: float = key("rail_inclination")


@dataclass(frozen=True)
class ContactGeometry(ProfilePair):
    """The contact-geometry table of a wheelset on its track (``hunting contact``)."""

    track_gauge: float = key("track_gauge_m")
    flange_back_spacing: float = key("flange_back_spacing_m")
    radius_left: float = key("wheel_radius_left_m")
    radius_right: float = key("wheel_radius_right_m")
    shift: np.ndarray = key("shift_m", decode=_array)  # of the axle centre
    shift_at_rail: np.ndarray = key("shift_at_rail_m", decode=_array)
    delta_r: np.ndarray = key("delta_r_m", decode=_array)  # r_left - r_right
    roll: np.ndarray = key("roll_rad", decode=_array)
    lift: np.ndarray = key("lift_m", decode=_array)
    radius_l: np.ndarray = key("rolling_radius_left_m", decode=_array)
    radius_r: np.ndarray = key("rolling_radius_right_m", decode=_array)
    angle_left: np.ndarray = key("contact_angle_left_rad", decode=_array)
    angle_right: np.ndarray = key("contact_angle_right_rad", decode=_array)
    wheel_y_left: np.ndarray = key("wheel_contact_left_m", decode=_array)  # local y
    wheel_y_right: np.ndarray = key("wheel_contact_right_m", decode=_array)
    rail_y_left: np.ndarray = key("rail_contact_left_m", decode=_array)  # |Y| on track
    rail_y_right: np.ndarray = key("rail_contact_right_m", decode=_array)
    wheel_curvature_left: np.ndarray = key("wheel_curvature_left_1pm", decode=_array)
    wheel_curvature_right: np.ndarray = key("wheel_curvature_right_1pm", decode=_array)
    rail_curvature_left: np.ndarray = key("rail_curvature_left_1pm", decode=_array)
    rail_curvature_right: np.ndarray = key("rail_curvature_right_1pm", decode=_array)
    two_point: np.ndarray = key("two_point_contact", decode=lambda v: np.asarray(v, bool))
    jumps: tuple[float, ...] = key("jumps_m")  # shifts where a contact point jumps
    flange_onset: float | None = key("flange_contact_shift_m", default=None)  # left flange
    tan_gamma_e_3mm: float | None = key("equivalent_conicity_3mm", default=None)

    COLUMNS = ("shift", "shift_at_rail", "delta_r", "roll", "lift", "radius_l", "radius_r",
               "angle_left", "angle_right", "wheel_y_left", "wheel_y_right", "rail_y_left",
               "rail_y_right", "wheel_curvature_left", "wheel_curvature_right",
               "rail_curvature_left", "rail_curvature_right", "two_point")


@dataclass(frozen=True)
class AnnexCheck(Record):
    """A curve beside EN 15302 Annex E's reference results (``hunting conicity
    --en15302``): at each reference amplitude the reference, Annex F's band and this
    curve's Annex B value.
    """

    case: str = key("case")
    amplitude: np.ndarray = key("amplitude_m", decode=_array)
    reference: np.ndarray = key("reference_tan_gamma_e", decode=_array)
    upper: np.ndarray = key("band_upper", decode=_array)
    lower: np.ndarray = key("band_lower", decode=_array)
    got: np.ndarray = key("tan_gamma_e_annex_b", decode=_array)

    @property
    def inside(self) -> np.ndarray:
        """At each amplitude, whether the curve lies within the band."""
        return (self.lower - 1e-9 <= self.got) & (self.got <= self.upper + 1e-9)

    @property
    def outside(self) -> np.ndarray:
        """The amplitudes [m] at which the curve leaves the band."""
        return self.amplitude[~self.inside]


@dataclass(frozen=True)
class ConicityCurve(ProfilePair):
    """Equivalent conicity against amplitude (``hunting conicity``, EN 15302)."""

    amplitude: np.ndarray = key("amplitude_m", decode=_array)
    klingel: np.ndarray = key("tan_gamma_e_annex_b", decode=_array)
    regression: np.ndarray = key("tan_gamma_e_annex_c", decode=_array)
    at_3mm: float = key("tan_gamma_e_3mm")  # Annex B at 3 mm (EN 14363's value)
    equilibrium: float = key("equilibrium_shift_m")  # the off-centre running position
    e0: float = key("e0_m")
    r0: float = key("r0_m")
    # Delta r with the rigid wheelset's roll solved, or each wheel at zero roll
    # (``conicity_roll``; files before it: solved)
    roll_solved: bool = key("roll_solved", default=True)
    annex: AnnexCheck | None = key("en15302", item=AnnexCheck, default=None,
                                   present=lambda c: c.annex is not None)


@dataclass(frozen=True)
class FrameCriterionResult(Record):
    """EN 14363's frame criterion of a bogie recording, from its IMU samples
    (``hunting analyze``; docs/MODEL.md 16).
    """

    samples: int = key("samples")  # distinct samples of each frame IMU
    distance: float = key("distance_m")  # run by the last one [m]
    rms_limit: float = key("rms_limit_mps2")  # (12 - m_b/5)/2 [m/s^2]
    max_rms: tuple[float, float] = key("max_rms_mps2")  # leading, trailing [m/s^2]
    first_exceeded: float | None = key("first_exceeded_s")  # of the r.m.s. [s], or None
    first_exceeded_speed: float | None = key("first_exceeded_speed_mps")
    max_peaks: tuple[int, int] = key("max_successive_peaks")
    peak_count: int = key("peak_count")  # successive peaks that raise the peak criterion
    first_peaks_exceeded: float | None = key("first_peaks_exceeded_s")  # [s], or None
    # the largest |live - recomputed| r.m.s. where the node's topic was recorded [m/s^2]
    live_difference: float | None = key("live_difference_mps2")
