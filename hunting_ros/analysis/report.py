"""
Text, CSV and Markdown of every result: the one place results are formatted.

The algorithms return records (``results.py``, ``recording.results``); the CLI verbs hand
them here and write what comes back to a file or the terminal. JSON is each record's own
``to_json``; nothing here computes. Recording results (info, repair, re-simulation) are
formatted from their fields, so this module needs no import of the recording layer.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Sequence

import numpy as np

from ..model.config.records import rounded
from .results import (
    TRIVIAL_TOL,
    CaseResult,
    ContinuationCase,
    ControlledCriticalSpeed,
    CriticalSpeed,
    EquivalentCones,
    LyapunovExponent,
    RampAnalysis,
    StabilityMap,
)


def _speed(value: float | None) -> str:
    return "   -  " if value is None else f"{value:6.2f}"


def _mps(value: float | None) -> str:
    """A speed in running text, as every verb rounds it: '49.22 m/s', or 'none'."""
    return "none" if value is None else f"{value:.2f} m/s"


def _cell(value: float | None) -> str:
    return "-" if value is None else f"{value:.2f}"


def _cells(values: Iterable[float]) -> str:
    return ", ".join(f"{v:.2f}" for v in values) or "-"


def csv_text(header: Sequence[str], rows: Iterable[Sequence]) -> str:
    """CSV of a header and rows (the csv module's dialect: None as empty, CRLF lines)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    writer.writerow(header)
    writer.writerows(rows)
    return buffer.getvalue()


# ----- critical-speed -----
def critical_speed_line(r: CriticalSpeed) -> str:
    """One readable line: speed in m/s and km/h, frequency."""
    head = f"{r.model} {r.contact} axle load {r.axle_load:.0f} N:"
    if r.speed is None:
        return f"{head} no linear critical speed ({r.message})"
    line = (f"{head} linear critical speed {r.speed:.2f} m/s ({r.speed * 3.6:.1f} km/h), "
            f"hunting frequency {r.frequency:.3f} Hz")
    if r.mode_shape:
        line += "\n" + mode_shape_lines(r)
    return line


def mode_shape_lines(r: CriticalSpeed) -> str:
    """The hunting mode's shape: each displacement's amplitude per the leading wheelset's
    lateral one and its phase to it.
    """
    unit = {"y": "m/m", "p": "rad/m"}
    rows = [f"  {c.state:<5} {c.amplitude:9.4f} {unit.get(c.state[0], 'rad/m'):<5} "
            f"{c.phase:+7.1f} deg" for c in r.mode_shape]
    return "  hunting mode (amplitude per y1, phase to y1):\n" + "\n".join(rows)


def controlled_critical_speed_line(r: ControlledCriticalSpeed) -> str:
    """The closed loop's critical speed beside the open loop's."""
    law = (f"yaw-rate gain {r.gain:g} N m s/rad every {r.period * 1000:g} ms"
           + (f", filter {r.filter_cutoff:g} Hz" if r.filter_cutoff else "")
           + (f", commands {r.latency * 1000:g} ms late" if r.latency else ""))
    head = f"{r.model} {r.contact} axle load {r.axle_load:.0f} N with {law}:"
    open_loop = ("stable" if r.open_loop.speed is None
                 else f"{r.open_loop.speed:.2f} m/s")
    if r.speed is None:
        return f"{head} no critical speed ({r.message}); open loop {open_loop}"
    return (f"{head} critical speed {r.speed:.2f} m/s ({r.speed * 3.6:.1f} km/h), hunting "
            f"frequency {r.frequency:.3f} Hz; open loop {open_loop}")


def lyapunov_line(r: LyapunovExponent) -> str:
    """The largest Lyapunov exponent, its error and what it says."""
    head = f"{r.model} {r.contact} at {r.speed:g} m/s"
    if r.exponent is None:
        return f"{head}: the run failed after {r.measured:g} s (a state stopped being finite)"
    what = {"chaotic": "chaotic", "periodic": "zero within the error: a periodic (or "
            "quasi-periodic) motion", "decaying": "the motion comes to rest"}[r.verdict]
    return (f"{head}: largest Lyapunov exponent {r.exponent:+.5f} +- {r.error:.5f} 1/s over "
            f"{r.measured:g} s (renormalised every {r.interval:g} s): {what}; final |y| "
            f"{r.final_y * 1000:.3f} mm")


def equivalent_cones_lines(r: EquivalentCones) -> str:
    """The profile model's line, then the two cones' (``--equivalent-cone``)."""
    def speed(c: CriticalSpeed) -> str:
        return "stable" if c.speed is None else f"{c.speed:.2f} m/s"
    return "\n".join([
        f"profiles:  {critical_speed_line(r.profiles)}",
        f"cone of tan gamma_e({1000 * r.amplitude:g} mm) = {r.conicity:.4f}: "
        f"{speed(r.cone)}",
        f"cone of the centre slope {r.centre_conicity:.4f}: {speed(r.centre_cone)}"])


def critical_speed_markdown(rows: Sequence[CriticalSpeed]) -> str:
    """Markdown table of critical speeds (the README table)."""
    lines = ["| model | contact | axle load [kN] | linear critical speed [m/s] | "
             "hunting frequency [Hz] | f11 at centre [MN] |",
             "|---|---|---:|---:|---:|---:|"]
    for r in rows:
        freq = "-" if r.frequency is None else f"{r.frequency:.3f}"
        lines.append(f"| {r.model} | {r.contact} | {r.axle_load / 1000:.0f} | "
                     f"{_cell(r.speed)} | {freq} | {r.creep_coefficients[0] / 1e6:.3f} |")
    return "\n".join(lines)


# ----- sweep -----
def sweep_line(r: CaseResult) -> str:
    """One line per case: its critical speeds and Hopf type."""
    line = (f"{r.case.label:22} linear {_speed(r.linear_critical_speed)}  onset "
            f"{_speed(r.sweep_onset_speed)}  nonlinear {_speed(r.nonlinear_critical_speed)} "
            f"(ramp {_speed(r.nonlinear_critical_speed_ramp)})  flange "
            f"{_speed(r.flange_onset_speed)}  {r.hopf_type or '-':12} period doubling "
            f"{_speed(r.period_doubling_speed)} m/s")
    unsettled = r.unsettled_doubling_speeds
    if unsettled:
        line += f" (unsettled peaks at {_cells(unsettled)} m/s: Floquet-checked, none)"
    lift = r.wheel_lift_speeds
    if lift:
        line += (f"; a wheel lifts (outside the model, not counted) at {len(lift)} speeds, "
                 f"{lift[0]:.2f}-{lift[-1]:.2f} m/s")
    return line


SWEEP_CSV_HEADER = ("model", "contact", "axle_load_n", "speed_mps", "branch", "max_abs_y_m",
                    "max_abs_psi_rad", "frequency_hz", "flange_contact", "hunting", "steady",
                    "y_peaks_m")


SWEEP_LYAPUNOV_COLUMNS = ("largest_lyapunov_exponent_per_s", "lyapunov_error_per_s")


def sweep_csv(results: Sequence[CaseResult]) -> str:
    """One row per point, grid and refined, by speed then branch; the Lyapunov columns
    where the sweep measured them (``sweep --lyapunov``).
    """
    points = [(r, p) for r in results
              for p in sorted(r.points + r.refined, key=lambda q: (q.speed, q.branch))]
    measured = any(p.lyapunov is not None for _, p in points)
    rows = []
    for r, p in points:
        row = [r.case.model, r.case.contact, r.case.axle_load, p.speed, p.branch,
               p.max_abs_y, p.max_abs_psi, p.frequency, p.flange_contact, p.hunting,
               p.steady, " ".join(f"{v:.6g}" for v in p.y_peaks)]
        rows.append(row + ([p.lyapunov, p.lyapunov_error] if measured else []))
    header = SWEEP_CSV_HEADER + (SWEEP_LYAPUNOV_COLUMNS if measured else ())
    return csv_text(header, rows)


def critical_speeds_markdown(results: Sequence[CaseResult]) -> str:
    """Markdown table of the sweep's critical speeds of every case, each column naming
    its method (paper-figures' critical_speeds.md).
    """
    lines = ["| model | contact | axle load [kN] | linear (Hopf), eigenvalues [m/s] | "
             "sweep onset, brute force small [m/s] | nonlinear, brute force large [m/s] | "
             "nonlinear, ramp [m/s] | flange onset, brute force [m/s] | Hopf type, brute "
             "force | period doubling, brute force + Floquet check [m/s] |",
             "|---|---|---:|---:|---:|---:|---:|---:|---|---:|"]
    for r in results:
        doubling = _cell(r.period_doubling_speed)
        if r.unsettled_doubling_speeds:
            doubling += f" (unsettled at {_cells(r.unsettled_doubling_speeds)})"
        lines.append(
            f"| {r.case.model} | {r.case.contact} | {r.case.axle_load / 1000:g} | "
            f"{_cell(r.linear_critical_speed)} | {_cell(r.sweep_onset_speed)} | "
            f"{_cell(r.nonlinear_critical_speed)} | {_cell(r.nonlinear_critical_speed_ramp)} | "
            f"{_cell(r.flange_onset_speed)} | {r.hopf_type or '-'} | {doubling} |")
    return "\n".join(lines)


# ----- continuation -----
def _unresolved(c: ContinuationCase) -> str:
    """The case line's note of cycles whose stability the monodromy cannot tell."""
    if not c.unresolved_points:
        return ""
    lo, hi = c.unresolved_speeds
    return (f"; stability unresolved at {c.unresolved_points} cycles, {lo:.2f}-{hi:.2f} m/s "
            f"(trivial multiplier off 1 by more than {TRIVIAL_TOL:g})")


def _wheel_lift(c: ContinuationCase) -> str:
    """The case line's note of cycles that lift a wheel (outside the model)."""
    if not c.wheel_lift_points:
        return ""
    lo, hi = c.wheel_lift_speeds
    return (f"; a wheel lifts at {c.wheel_lift_points} cycles, {lo:.2f}-{hi:.2f} m/s "
            "(outside the model, not counted)")


def continuation_table(results: Sequence[ContinuationCase]) -> str:
    """One line per case, then one per special point (plain text)."""
    lines = []
    for c in results:
        main = c.branches[0]
        lines.append(f"{c.label:22} Hopf {_speed(rounded(c.hopf_speed))} "
                     f"({c.hopf_type or '-'})  nonlinear "
                     f"{_speed(rounded(c.nonlinear_critical_speed))}  flange "
                     f"{_speed(rounded(c.flange_onset_speed))}  points "
                     f"{sum(len(b.points) for b in c.branches)}: {main.message}"
                     + _unresolved(c) + _wheel_lift(c))
        lines += [f"{c.label:22} {b.label}: {len(b.points)} points, {b.message}"
                  for b in c.branches[1:]]
    lines.append("")
    lines.append(f"{'case':22} {'branch':26} {'special point':16} {'V [m/s]':>8} "
                 f"{'period [s]':>10} {'max|y| [mm]':>11}")
    for c in results:
        for b in c.branches:
            for s in b.specials:
                lines.append(f"{c.label:22} {b.label:26} {s.kind:16} "
                             f"{round(s.speed, 4):8.3f} {s.period:10.4f} "
                             f"{1000 * s.amplitude_y:11.3f}")
    return "\n".join(lines)


CONTINUATION_CSV_HEADER = ("model", "contact", "axle_load_n", "branch", "speed_mps",
                           "period_s", "frequency_hz", "amplitude_y_m", "amplitude_yaw_rad",
                           "stable", "flange_contact", "largest_multiplier_abs",
                           "trivial_multiplier_abs")


def continuation_csv(results: Sequence[ContinuationCase]) -> str:
    """One row per cycle of every branch."""
    rows = []
    for c in results:
        for b in c.branches:
            for p in b.points:
                rows.append([c.model, c.contact, c.axle_load, b.label, p.speed, p.period,
                             p.frequency, p.amplitude_y, p.amplitude_yaw, p.stable, p.flange,
                             max(math.hypot(m.real, m.imag) for m in p.multipliers),
                             math.hypot(p.trivial.real, p.trivial.imag)])
    return csv_text(CONTINUATION_CSV_HEADER, rows)


def continuation_markdown(results: Sequence[ContinuationCase]) -> str:
    """Markdown table of the continuation's speeds of every case."""
    lines = ["| model | contact | axle load [kN] | Hopf [m/s] | Hopf type | nonlinear [m/s] | "
             "flange onset [m/s] | folds [m/s] | period doubling [m/s] | torus [m/s] |",
             "|---|---|---:|---:|---|---:|---:|---:|---:|---:|"]
    for c in results:
        lines.append(
            f"| {c.model} | {c.contact} | {c.axle_load / 1000:g} | "
            f"{_cell(rounded(c.hopf_speed))} | {c.hopf_type or '-'} | "
            f"{_cell(rounded(c.nonlinear_critical_speed))} | "
            f"{_cell(rounded(c.flange_onset_speed))} | "
            f"{_cells(c.fold_speeds)} | {_cells(c.period_doubling_speeds)} | "
            f"{_cells(c.torus_speeds)} |")
    return "\n".join(lines)


# ----- map -----
def map_summary(result: StabilityMap) -> str:
    """The ranges of the map's critical speeds and the nominal point's."""
    import numpy as np

    linear = result.grid("linear")
    found = linear[np.isfinite(linear)]
    shape = " x ".join(f"{len(a.values)} {a.name}" for a in result.axes)
    nominal = result.nominal.to_json()
    lines = [f"{result.model} {result.contact} map over {shape}: linear critical speed "
             + (f"{found.min():.2f} to {found.max():.2f} m/s" if found.size else "none found")
             + f" ({linear.size - found.size} points without); nominal "
             f"{nominal['linear_critical_speed_mps']} m/s"]
    if result.nonlinear_method != "none":
        nl = result.grid("nonlinear")
        ok = nl[np.isfinite(nl)]
        lines.append(f"  nonlinear ({result.nonlinear_method}): "
                     + (f"{ok.min():.2f} to {ok.max():.2f} m/s" if ok.size else "none found")
                     + f"; nominal {nominal.get('nonlinear_critical_speed_mps')} m/s")
    if result.cache:
        lines.append(f"  points kept in {result.cache} (a rerun of the same request resumes)")
    return "\n".join(lines)


def map_csv(result: StabilityMap) -> str:
    """One row per grid point: the varied values, then the speeds (as in the JSON)."""
    names = [a.name for a in result.axes]
    keys = ["linear_critical_speed_mps", "hunting_frequency_hz"] + (
        ["nonlinear_critical_speed_mps"] if result.nonlinear_method != "none" else [])
    rows = []
    for point in result.points:
        data = point.to_json()
        rows.append([point.values[n] for n in names] + [data.get(k) for k in keys])
    return csv_text(names + keys, rows)


# ----- analyze -----
def analysis_lines(results: Sequence[RampAnalysis], lost: Sequence[str] = ()) -> str:
    """One line per load of a ramp recording, then what the recording lost."""
    lines = []
    for r in results:
        exceeded = ", ".join(f"{k} from {v:.2f} m/s" for k, v in
                             r.limit_exceeded_speed.items() if v is not None) or "none"
        lines.append(f"{r.model} {r.contact} {r.axle_load / 1000:g} kN: linear "
                     f"{_mps(r.linear_critical_speed)}, nonlinear (down) "
                     f"{_mps(r.nonlinear_critical_speed)}, onset (up) "
                     f"{_mps(r.onset_speed_up)}; running-safety limits exceeded: {exceeded}")
    lines += [f"  lost: {line}" for line in lost]
    return "\n".join(lines)


def frame_criterion_lines(result) -> str:
    """The bogie's frame criterion of a recording (``results.FrameCriterionResult``)."""
    r = result
    first = ("r.m.s. never exceeded" if r.first_exceeded is None else
             f"r.m.s. first exceeded at {r.first_exceeded:.2f} s "
             f"({_mps(r.first_exceeded_speed)})")
    if r.first_peaks_exceeded is not None:
        first += f", peaks at {r.first_peaks_exceeded:.2f} s"
    live = ("" if r.live_difference is None else
            f"; live topic vs recomputed: largest difference {r.live_difference:.3g} m/s^2")
    return (f"frame criterion (EN 14363, from {r.samples} samples of each frame IMU over "
            f"{r.distance:.0f} m): sliding r.m.s. max {r.max_rms[0]:.3g} (leading), "
            f"{r.max_rms[1]:.3g} (trailing) against {r.rms_limit:.3g} m/s^2; successive "
            f"peaks max {max(r.max_peaks)} (limit {r.peak_count}); {first}{live}")


# ----- recordings (fields of recording.results' records) -----
def info_text(info, run: str) -> str:
    """What a recording holds (``recording.results.RecordingInfo``), for the terminal."""
    import json

    lines = [f"{run}: {info.message_count} messages over {info.duration:.3f} s, "
             f"{'complete' if info.complete else 'INCOMPLETE'}"]
    for name, topic in sorted(info.topics.items()):
        lines.append(f"  {name:44} {topic['type']:40} {topic['count']:8d}")
    conf = info.configuration
    try:
        cfg = json.loads(conf.get("configuration", "{}"))
        if not isinstance(cfg, dict):
            raise ValueError("not an object")
    except ValueError:
        lines.append("  configuration: stored, but not readable JSON")
    else:
        if cfg:
            lines.append(f"  configuration: {cfg.get('model')} {cfg.get('contact')}, V = "
                         f"{cfg.get('speed')} m/s, W_ext = {cfg.get('axle_load')} N, time "
                         f"step {cfg.get('time_step')} s, track "
                         f"{cfg.get('track_irregularity', 'none')} (hunting_ros "
                         f"{conf.get('version', '?')})")
    lines += [f"  lost: {line}" for line in info.lost]
    if info.needs_repair:
        lines.append(f"  this bag needs repair for other readers: hunting repair {run}")
    return "\n".join(lines)


def repair_text(result) -> str:
    """What ``hunting repair`` wrote (``recording.results.Repair``)."""
    lines = [f"wrote {result.out}: {result.messages} messages on {len(result.topics)} "
             "topics, complete and indexed"]
    lines += [f"  not recoverable: {line}" for line in result.lost]
    return "\n".join(lines)


def resimulation_text(result) -> str:
    """How far a re-simulation is from the recording (``recording.results.Resimulation``)."""
    text = (f"re-simulated {result.samples} samples with {result.commands} commands: "
            f"largest deviation |y| {result.max_abs_y_deviation:.3g} m, |psi| "
            f"{result.max_abs_yaw_deviation:.3g} rad")
    if result.max_abs_bogie_deviation >= 0.0:
        text += (f"; the other wheelsets and bodies {result.max_abs_bogie_deviation:.3g} "
                 "(m or rad)")
    return text


# ----- params -----
def params_table(entries) -> str:
    """The parameter schema as a plain table (``model.schema.SCHEMA``)."""
    from ..model.config.schema import yaml_value

    lines = []
    for s in entries:
        allowed = (s.interval if s.kind in ("float", "int") else
                   "|".join(s.choices) if s.kind == "choice" else s.kind)
        lines.append(f"{s.name:30} {yaml_value(s.default):>12} {s.unit:10} {allowed:24} "
                     f"{'run time' if s.runtime else '':8} {s.description}")
    return "\n".join(lines)


def params_json(entries) -> list[dict]:
    """The parameter schema as JSON objects."""
    return [{"name": s.name, "section": s.section, "kind": s.kind, "default": s.default,
             "unit": s.unit, "description": s.description, "low": s.low, "high": s.high,
             "low_open": s.low_open, "high_open": s.high_open, "choices": list(s.choices),
             "runtime": s.runtime} for s in entries]


# ----- contact geometry and conicity -----
def contact_summary(g) -> str:
    """What a contact-geometry table shows first (``results.ContactGeometry``)."""
    wheels = g.wheel_left if g.wheel_left == g.wheel_right else \
        f"{g.wheel_left} (left) / {g.wheel_right} (right)"
    lines = [f"{wheels} on {g.rail}, inclination {g.rail_inclination:g}, gauge "
             f"{1000 * g.track_gauge:g} mm, flange backs {1000 * g.flange_back_spacing:g} mm:"
             f" {len(g.shift)} shifts over +-{1000 * max(abs(g.shift)):.1f} mm"]
    centre = int(np.argmin(np.abs(g.shift)))
    lines.append(f"  centred: contact at {1000 * g.wheel_y_left[centre]:+.2f} mm on the wheel "
                 f"(from its taping line), angle {math.degrees(g.angle_left[centre]):.2f} deg")
    lines.append("  jumps of the contact point at shifts [mm]: "
                 + (", ".join(f"{1000 * j:+.4f}" for j in g.jumps) or "none"))
    lines.append("  left flange contact from a shift of "
                 + ("-" if g.flange_onset is None else f"{1000 * g.flange_onset:.3f}") + " mm")
    if g.tan_gamma_e_3mm is not None:
        lines.append(f"  equivalent conicity at 3 mm (EN 15302 Annex B): "
                     f"{g.tan_gamma_e_3mm:.4f}")
    return "\n".join(lines)


def contact_csv(g) -> str:
    """One row per shift of the table, SI units."""
    data = g.to_json()
    keys = [k for k in data if isinstance(data[k], list) and k != "jumps_m"
            and len(data[k]) == len(g.shift)]
    return csv_text(keys, zip(*(data[k] for k in keys)))


def conicity_lines(c) -> str:
    """Tan gamma_e against amplitude, a line per mm (``results.ConicityCurve``)."""
    lines = [f"{c.wheel_left} / {c.wheel_right} on {c.rail}: equilibrium "
             f"{1000 * c.equilibrium:+.3f} mm, tan gamma_e at 3 mm {c.at_3mm:.4f} "
             f"({'roll solved' if c.roll_solved else 'zero roll, EN 15302 Annex E'})",
             f"{'amplitude [mm]':>15} {'Annex B':>9} {'Annex C':>9}"]
    for a, b, r in zip(c.amplitude, c.klingel, c.regression):
        if abs(1000 * a - round(1000 * a)) < 1e-6:
            lines.append(f"{1000 * a:15.1f} {b:9.4f} {r:9.4f}")
    if c.annex is not None:
        lines.append(annex_line(c.annex))
    return "\n".join(lines)


def annex_line(check) -> str:
    """How a curve stands against EN 15302 Annex E/F (``results.AnnexCheck``)."""
    n, out = len(check.amplitude), check.outside
    text = (f"EN 15302 {check.case}: {n - len(out)} of {n} amplitudes "
            f"{1000 * check.amplitude[0]:g}-{1000 * check.amplitude[-1]:g} mm within Annex "
            f"F's band (largest deviation {np.abs(check.got - check.reference).max():.4f})")
    if len(out):
        where = np.nonzero(~check.inside)[0]
        text += "; outside: " + ", ".join(
            f"{1000 * check.amplitude[k]:.1f} mm ({check.got[k]:.4f} against "
            f"{check.reference[k]:.3f}, band {check.lower[k]:.3f}-{check.upper[k]:.3f})"
            for k in where)
    return text


def conicity_csv(c) -> str:
    """One row per amplitude."""
    return csv_text(("amplitude_m", "tan_gamma_e_annex_b", "tan_gamma_e_annex_c"),
                    zip(c.amplitude, c.klingel, c.regression))
