"""
Figures in the style of the seed's: bifurcation diagrams (amplitude and Poincare peaks
against speed, frequency against speed) and phase portraits (seed Figs. 6-13).

matplotlib with the Agg backend, PNG files; no ROS.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .results import (
    CaseResult,
    ContinuationCase,
    CyclePoint,
    LyapunovExponent,
    Portrait,
    RampAnalysis,
    StabilityMap,
    SweepPoint,
)


def _save(fig, path: str | Path, dpi: int) -> Path:
    """Lay out, write as PNG and close a figure."""
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


_COLOURS = ["tab:blue", "tab:red", "tab:green", "tab:purple", "tab:orange", "tab:brown",
            "tab:pink", "tab:gray", "tab:olive", "tab:cyan"]


def _points(res: CaseResult, branch: str) -> list[SweepPoint]:
    return [p for p in res.all_points(branch) if p.max_abs_y is not None]


def bifurcation_figure(results: Sequence[CaseResult], path: str | Path, title: str = "",
                       delta: float | None = 0.00923, frequency: bool = True) -> Path:
    """Amplitude (max |y| and Poincare peaks, both branches) and dominant frequency
    against speed, one colour per case; vertical dotted lines at the linear critical
    speeds. Small-disturbance branch: filled markers; large: open markers.
    """
    rows = 2 if frequency else 1
    fig, axes = plt.subplots(rows, 1, figsize=(8, 4.2 * rows), sharex=True, squeeze=False)
    amp, freq = axes[0, 0], axes[-1, 0] if frequency else None
    for colour, res in zip(_COLOURS * 3, results):
        for branch, face in (("small", colour), ("large", "none")):
            pts = _points(res, branch)
            speeds = [p.speed for p in pts]
            amp.plot(speeds, [1000 * p.max_abs_y for p in pts], "-" if branch == "small"
                     else "--", color=colour, lw=1.0, alpha=0.6)
            done = [p for p in pts if p.steady not in ("growing", "decaying")]
            open_ = [p for p in pts if p.steady in ("growing", "decaying")]
            amp.scatter([p.speed for p in done], [1000 * p.max_abs_y for p in done],
                        s=18, facecolors=face, edgecolors=colour,
                        label=f"{res.case.label}" if branch == "small" else None)
            amp.scatter([p.speed for p in open_], [1000 * p.max_abs_y for p in open_], s=22,
                        marker="x", color=colour, linewidths=0.8)
            peak_v = [p.speed for p in pts for _ in p.y_peaks]
            peak_y = [1000 * y for p in pts for y in p.y_peaks]
            amp.scatter(peak_v, peak_y, s=3, color=colour, alpha=0.5)
            if freq is not None:
                fpts = [p for p in pts if p.frequency and p.hunting]
                freq.scatter([p.speed for p in fpts], [p.frequency for p in fpts],
                             s=14, facecolors=face, edgecolors=colour)
        if res.linear_critical_speed:
            for ax in axes[:, 0]:
                ax.axvline(res.linear_critical_speed, color=colour, ls=":", lw=1.0)
    if delta:
        amp.axhline(1000 * delta, color="k", ls="--", lw=0.8)
        amp.text(amp.get_xlim()[1], 1000 * delta, "flange clearance ", va="bottom", ha="right",
                 fontsize=8)
    amp.set_ylabel("lateral amplitude max |y| [mm]")
    amp.legend(fontsize=8, loc="center left")
    amp.grid(alpha=0.3)
    if freq is not None:
        freq.set_ylabel("hunting frequency [Hz]")
        freq.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("forward speed V [m/s]")
    fig.suptitle((title + "\n" if title else "") + "filled: small disturbance, open: large; "
                 "x: not converged (bound); dots: Poincare peaks; dotted: linear V_cr",
                 fontsize=10)
    return _save(fig, path, 110)


def phase_portrait_figure(portraits: Sequence[tuple[str, Portrait]], path: str | Path,
                          title: str = "") -> Path:
    """y-y_dot and psi-psi_dot for each (label, run_portrait result), side by side."""
    fig, axes = plt.subplots(2, len(portraits), figsize=(3.6 * len(portraits), 6.4),
                             squeeze=False)
    for col, (label, run) in enumerate(portraits):
        every = slice(None, None, 5)  # 10 ms
        ax = axes[0, col]
        ax.plot(1000 * run.y[every], run.vy[every], lw=0.5)
        ax.axvline(1000 * run.delta, color="k", ls="--", lw=0.6)
        ax.axvline(-1000 * run.delta, color="k", ls="--", lw=0.6)
        ax.set_title(label, fontsize=9)
        ax.set_xlabel("y [mm]")
        ax.set_ylabel("y_dot [m/s]")
        ax = axes[1, col]
        ax.plot(1000 * run.yaw[every], run.vyaw[every], lw=0.5, color="tab:red")
        ax.set_xlabel("psi [mrad]")
        ax.set_ylabel("psi_dot [rad/s]")
    fig.suptitle(title, fontsize=11)
    return _save(fig, path, 80)


def poincare_figure(result: LyapunovExponent, run, skip: int, delta: float,
                    path: str | Path, last: float = 10.0) -> Path:
    """The Poincare section y_dot = 0 (+ to -) of a run, (y, psi) at each crossing after
    its first ``skip`` samples (the transient), and its phase portrait over the ``last``
    seconds (``run``: a Trace sampled every 2 ms); titled with the run's largest Lyapunov
    exponent.
    """
    from .steady import section_points

    ys, yaws = section_points(run.y[skip:], run.vy[skip:], run.yaw[skip:])
    fig, (left, right) = plt.subplots(1, 2, figsize=(9.6, 4.2))
    left.plot(1000 * ys, 1000 * yaws, ".", ms=2.5)
    left.set_xlabel("y at y_dot = 0 [mm]")
    left.set_ylabel("psi at y_dot = 0 [mrad]")
    spread = f", y spread {1e6 * float(np.ptp(ys)):.3g} µm" if len(ys) else ""
    left.set_title(f"Poincare section ({len(ys)} crossings{spread})", fontsize=9)
    left.locator_params(nbins=5)
    tail = slice(max(skip, len(run.y) - int(round(last / 0.002))), None)
    right.plot(1000 * run.y[tail], run.vy[tail], lw=0.5)
    for side in (-1.0, 1.0):
        right.axvline(1000 * side * delta, color="k", ls="--", lw=0.6)
    right.set_xlabel("y [mm]")
    right.set_ylabel("y_dot [m/s]")
    right.set_title(f"phase portrait, last {last:g} s", fontsize=9)
    if result.exponent is not None:
        head = (f"largest Lyapunov exponent {result.exponent:+.4f} ± {result.error:.4f} 1/s"
                f" ({result.verdict})")
    else:
        head = "the run failed"
    fig.suptitle(f"{result.model} {result.contact} at {result.speed:g} m/s: {head}",
                 fontsize=10)
    return _save(fig, path, 90)


_SPECIAL_MARKERS = {"hopf": ("o", "Hopf"), "fold": ("s", "fold"),
                    "period_doubling": ("D", "period doubling"), "torus": ("^", "torus"),
                    "branch_point": ("P", "branch point"),
                    "pitchfork": ("X", "pitchfork (symmetry breaking)"),
                    "flange_onset": ("v", "flange onset")}


def _runs(points: Sequence[CyclePoint]) -> list[list[CyclePoint]]:
    """Consecutive points of equal stability, each run sharing its end point with the next."""
    runs: list[list[CyclePoint]] = []
    for p in points:
        if runs and runs[-1][-1].stable == p.stable:
            runs[-1].append(p)
        else:
            if runs:
                runs[-1].append(p)  # close the gap at the change
            runs.append([p])
    return runs


def continuation_figure(cases: Sequence[ContinuationCase], path: str | Path, title: str = "",
                        delta: float | None = 0.00923,
                        sweeps: Sequence[CaseResult] = (),
                        labels: Sequence[str] | None = None) -> Path:
    """Limit-cycle branches of ``hunting continuation``: amplitude max |y|, hunting
    frequency and the largest non-trivial Floquet multiplier against speed, one colour per
    case; stable cycles solid, unstable dashed, the equilibrium (y = 0) solid up to the
    Hopf point and dashed beyond; special points marked; the brute-force sweep's points
    (``sweeps``, matched by case) overlaid as small markers; ``labels`` in place of the
    cases' own (one per case).
    """
    fig, axes = plt.subplots(3, 1, figsize=(8, 10), sharex=True,
                             gridspec_kw={"height_ratios": [3, 1.4, 1.4]})
    amp, freq, mult = axes
    speeds_all = [c.speed_min for c in cases] + [c.speed_max for c in cases]
    by_case = {r.case: r for r in sweeps}
    kinds_seen: set[str] = set()
    mixed_laws = len({c.creep_law for c in cases}) > 1
    for n, (colour, case) in enumerate(zip(_COLOURS * 3, cases)):
        label = case.label if labels is None else labels[n]
        if case.creep_law != "linear":
            label += f", {case.creep_law} mu {case.friction_coefficient:g}"
        elif mixed_laws:
            label += ", linear creep (seed)"
        hopf = case.hopf_speed
        if hopf is not None:
            amp.plot([min(speeds_all), hopf], [0, 0], "-", color=colour, lw=1.5)
            amp.plot([hopf, max(speeds_all)], [0, 0], "--", color=colour, lw=1.0)
        else:  # stable equilibrium over the whole range: say so in the legend
            amp.plot([min(speeds_all), max(speeds_all)], [0, 0], "-", color=colour, lw=1.5,
                     label=f"{label}: no Hopf point in range")
        labelled = hopf is None  # the legend names the case once (on its first line drawn)
        for b, branch in enumerate(case.branches):
            pts = [p for p in branch.points if case.speed_min <= p.speed <= case.speed_max]
            for run in _runs(pts):
                style = "-" if run[0].stable else "--"
                v = [p.speed for p in run]
                amp.plot(v, [1000 * p.amplitude_y for p in run], style, color=colour,
                         lw=1.6 if b == 0 else 1.0, label=None if labelled else label)
                labelled = True
                freq.plot(v, [p.frequency for p in run], style, color=colour, lw=1.2)
                mult.plot(v, [p.largest_multiplier for p in run], style, color=colour, lw=1.2)
            for s in branch.specials:
                marker, _ = _SPECIAL_MARKERS[s.kind]
                kinds_seen.add(s.kind)
                amp.scatter([s.speed], [1000 * s.amplitude_y], marker=marker, s=46,
                            facecolors="white", edgecolors=colour, linewidths=1.4, zorder=5)
        res = by_case.get(case.case)
        if res is not None:
            for branch, face in (("small", colour), ("large", "none")):
                pts = _points(res, branch)
                amp.scatter([p.speed for p in pts], [1000 * p.max_abs_y for p in pts], s=12,
                            marker=".", facecolors=face, edgecolors=colour, alpha=0.7)
    for kind in _SPECIAL_MARKERS:
        if kind in kinds_seen:
            marker, name = _SPECIAL_MARKERS[kind]
            amp.scatter([], [], marker=marker, s=46, facecolors="white", edgecolors="k",
                        label=name)
    if delta:
        amp.axhline(1000 * delta, color="k", ls=":", lw=0.8)
        amp.text(max(speeds_all), 1000 * delta, "flange clearance ", va="bottom", ha="right",
                 fontsize=8)
    mult.axhline(1.0, color="k", ls=":", lw=0.8)
    amp.set_ylabel("amplitude max |y| [mm]")
    amp.legend(fontsize=8, loc="upper left")
    freq.set_ylabel("frequency [Hz]")
    mult.set_ylabel("largest |Floquet\nmultiplier|")
    mult.set_xlabel("forward speed V [m/s]")
    for ax in axes:
        ax.grid(alpha=0.3)
    overlay = "\ndots: brute-force sweep (filled small, open large disturbance)" if sweeps \
        else ""
    fig.suptitle((title + "\n" if title else "") + "continuation: stable solid, unstable "
                 "dashed (equilibrium at y = 0)" + overlay, fontsize=10)
    return _save(fig, path, 110)


def map_figure(result: StabilityMap, path: str | Path, title: str = "") -> Path:
    """A ``hunting map`` result: for one parameter the critical speeds against it; for two
    a heat map with contour lines of each critical speed (linear, and nonlinear when
    computed), the nominal point (the configuration without the grid) marked.
    """
    import numpy as np

    axes_ = result.axes
    kinds = ["linear"] + (["nonlinear"] if result.nonlinear_method != "none" else [])
    names = {"linear": "linear (Hopf) critical speed",
             "nonlinear": f"nonlinear critical speed ({result.nonlinear_method})"}
    nominal = result.nominal
    nominal_speed = {"linear": nominal.linear_critical_speed,
                     "nonlinear": nominal.nonlinear_critical_speed}

    def label(axis):
        return f"{axis.name} [{axis.unit}]" if axis.unit not in ("", "-") else axis.name
    if len(axes_) == 1:
        fig, ax = plt.subplots(figsize=(7.5, 4.5))
        x = axes_[0].values
        for kind, style in zip(kinds, ("o-", "s--")):
            ax.plot(x, result.grid(kind), style, ms=4, label=names[kind])
            if nominal_speed[kind] is not None:
                ax.plot([nominal.values[axes_[0].name]], [nominal_speed[kind]], "k*", ms=12)
        ax.plot([], [], "k*", ms=10, label="nominal (config without the grid)")
        ax.set_xlabel(label(axes_[0]))
        ax.set_ylabel("critical speed [m/s]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    else:
        fig, panels = plt.subplots(1, len(kinds), figsize=(6.8 * len(kinds), 5.2),
                                   squeeze=False)
        x, y = np.array(axes_[1].values), np.array(axes_[0].values)
        for ax, kind in zip(panels[0], kinds):
            z = result.grid(kind)
            mesh = ax.pcolormesh(x, y, z, shading="nearest", cmap="viridis")
            if np.isfinite(z).sum() > 3 and len(x) > 1 and len(y) > 1:
                lines = ax.contour(x, y, z, colors="w", linewidths=0.7)
                ax.clabel(lines, fmt="%.0f", fontsize=7)
            fig.colorbar(mesh, ax=ax, label=f"{names[kind]} [m/s]")
            nx, ny = nominal.values[axes_[1].name], nominal.values[axes_[0].name]
            ax.plot([nx], [ny], "r*", ms=14, mec="k", label="nominal")
            ax.set_xlabel(label(axes_[1]))
            ax.set_ylabel(label(axes_[0]))
            ax.set_title(names[kind], fontsize=9)
            ax.legend(fontsize=8, loc="upper right")
        fig.text(0.01, 0.01, "white: no critical speed in the search range", fontsize=7)
    fig.suptitle((title + "\n" if title else "") + f"{result.model} {result.contact}, "
                 "seed's perfect track", fontsize=10)
    return _save(fig, path, 110)


def ramp_figure(results: Sequence[RampAnalysis], t, y, vy, path, track: str = "",
                delta: float | None = None, onset_amplitude: float = 5e-4) -> None:
    """The bifurcation diagram of a ramp recording and its running-safety quantities.

    Top: amplitude and frequency against speed, one colour per axle load (dots up, crosses
    down), the flange clearance and each load's linear critical speed marked; the phase
    portrait of the whole run. Bottom: Y/Q, |sum Y| and the instability r.m.s. (window
    maxima) against speed with each load's limit.

    :param track: the track irregularity, for the title
    :param onset_amplitude: envelope below which no frequency is drawn [m]
    """
    fig, axes = plt.subplots(2, 3, figsize=(16, 8.5))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for colour, res in zip(colours, results):
        kn = f"{res.axle_load / 1000:g} kN"
        for branch, marker in (("up", "."), ("down", "x"), ("hold", "+")):
            pts = [p for p in res.points if p.branch == branch]
            if not pts:
                continue
            speeds = [p.speed for p in pts]
            axes[0, 0].plot(speeds, [1000 * p.max_abs_y for p in pts], marker,
                            color=colour, ms=3, label=f"{kn}, {branch}")
            fp = [p for p in pts if p.frequency and p.max_abs_y > onset_amplitude]
            axes[0, 1].plot([p.speed for p in fp], [p.frequency for p in fp],
                            marker, color=colour, ms=3)
            for ax, attr, scale in ((axes[1, 0], "y_over_q_max", 1.0),
                                    (axes[1, 1], "track_shift_force_max", 1e-3),
                                    (axes[1, 2], "instability_rms_max", 1e-3)):
                vals = [(p.speed, getattr(p, attr) * scale) for p in pts
                        if getattr(p, attr) is not None]
                if vals:
                    ax.plot(*zip(*vals), marker, color=colour, ms=3)
        if res.linear_critical_speed:
            for ax in axes.flat[[0, 1, 3, 4, 5]]:
                ax.axvline(res.linear_critical_speed, color=colour, ls="--", lw=0.8)
        if res.nonlinear_critical_speed:
            axes[0, 0].axvline(res.nonlinear_critical_speed, color=colour, ls=":", lw=1.2)
        if res.limits is not None:
            lim = res.limits
            for ax, value in ((axes[1, 0], lim.y_over_q),
                              (axes[1, 1], 1e-3 * lim.track_shift_force),
                              (axes[1, 2], 1e-3 * lim.instability)):
                ax.axhline(value, color=colour, ls="-.", lw=0.8)
    if delta:
        axes[0, 0].axhline(1000 * delta, color="k", ls="-", lw=0.6)
        axes[0, 0].text(axes[0, 0].get_xlim()[0], 1000 * delta, " flange clearance",
                        va="bottom", fontsize=7)
    labels = [("speed [m/s]", "max |y - y_t| per 1 s [mm]"), ("speed [m/s]", "frequency [Hz]"),
              ("y - y_t [mm]", "y_dot [m/s]"), ("speed [m/s]", "Y/Q, 2 m mean [-]"),
              ("speed [m/s]", "|sum Y| [kN]"), ("speed [m/s]", "instability r.m.s. [kN]")]
    step = max(1, len(y) // 20000)
    axes[0, 2].plot(1000 * y[::step], vy[::step], lw=0.3)
    axes[0, 2].set_title("phase portrait, whole run", fontsize=9)
    axes[0, 0].legend(fontsize=7)
    for ax, (xl, yl) in zip(axes.flat, labels):
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.grid(alpha=0.3)
    loads = ", ".join(f"{r.axle_load / 1000:g}" for r in results)
    title = (f"{results[0].model} {results[0].contact}, axle loads {loads} kN, track {track}"
             if results else "ramp recording")
    fig.suptitle(title + " -- dashed: linear critical speed, dotted: "
                 "nonlinear (on the way down), dash-dot: EN 14363 limits", fontsize=10)
    _save(fig, path, 100)


def contact_figure(g, inputs, path: str | Path) -> Path:
    """A contact-geometry table (``results.ContactGeometry``): the left wheel and rail
    with the contact points of every shift marked on both (coloured by shift), Delta r,
    the contact angles and the roll against the shift at rail level.

    :param inputs: the ``model.geometry.GeometryInput`` the table was made from
    """
    import numpy as np

    fig, axes = plt.subplots(2, 2, figsize=(12, 8.5))
    ax = axes[0, 0]
    left, _ = inputs.sides()
    yw = np.linspace(*inputs.wheel_left.span, 800)
    wy, wz = left.wheel_points(yw, 0.0, 0.0)
    centre = int(np.argmin(np.abs(g.shift)))
    height = g.lift[centre] + 0.5 * (inputs.radius_left + inputs.radius_right)
    ax.plot(1000 * wy, 1000 * (wz + height), color="tab:blue", lw=1.2, label="left wheel")
    if left.rail_y is not None:
        ax.plot(1000 * left.rail_y, 1000 * left.rail_z, color="k", lw=1.2, label="left rail")
    colours = plt.cm.coolwarm((g.shift - g.shift.min()) / max(np.ptp(g.shift), 1e-12))
    rail_z = (np.zeros_like(g.rail_y_left) if left.rail_curve is None
              else left.rail_curve(g.rail_y_left))
    ax.scatter(1000 * g.rail_y_left, 1000 * rail_z, c=colours, s=6, zorder=3,
               label="contact points (colour: shift)")
    ax.set_xlabel("Y [mm] (track, left rail)")
    ax.set_ylabel("Z [mm]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=8)
    ax.set_title("profiles at the centred position", fontsize=9)
    y = 1000 * g.shift_at_rail
    for ax, values, label in ((axes[0, 1], 1000 * g.delta_r, "Delta r = r_left - r_right [mm]"),
                              (axes[1, 1], 1000 * g.roll, "roll [mrad]")):
        ax.plot(y, values, lw=1.2)
        ax.set_ylabel(label)
    axes[1, 0].plot(y, np.degrees(g.angle_left), lw=1.2, label="left")
    axes[1, 0].plot(y, np.degrees(g.angle_right), lw=1.2, label="right")
    axes[1, 0].set_ylabel("contact angle [deg]")
    axes[1, 0].legend(fontsize=8)
    for ax in (axes[0, 1], axes[1, 0], axes[1, 1]):
        ax.set_xlabel("lateral shift at rail level [mm]")
        ax.grid(alpha=0.3)
        for jump in g.jumps:
            ax.axvline(1000 * float(np.interp(jump, g.shift, g.shift_at_rail)), color="grey",
                       ls=":", lw=0.8)
    fig.suptitle(f"{g.wheel_left} / {g.wheel_right} on {g.rail}, inclination "
                 f"{g.rail_inclination:g}, gauge {1000 * g.track_gauge:g} mm -- dotted: "
                 "jumps of the contact point", fontsize=10)
    return _save(fig, path, 100)


def conicity_figure(c, path: str | Path) -> Path:
    """Tan gamma_e against amplitude by EN 15302 Annex B and C, 3 mm marked."""
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    ax.plot(1000 * c.amplitude, c.klingel, lw=1.5, label="Annex B (kinematic equation)")
    ax.plot(1000 * c.amplitude, c.regression, lw=1.0, ls="--",
            label="Annex C (linear regression)")
    if c.annex is not None:  # EN 15302 Annex E's reference and Annex F's band
        a = c.annex
        ax.fill_between(1000 * a.amplitude, a.lower, a.upper, color="C2", alpha=0.2, lw=0,
                        label=f"Annex F's band ({a.case})")
        ax.plot(1000 * a.amplitude, a.reference, color="C2", lw=1.0,
                label=f"Annex E's reference ({a.case})")
        bad = ~a.inside
        if bad.any():
            ax.plot(1000 * a.amplitude[bad], a.got[bad], "rx", ms=7, label="outside the band")
    ax.axvline(3.0, color="grey", ls=":", lw=0.8)
    ax.plot([3.0], [c.at_3mm], "ko", ms=5, label=f"3 mm: {c.at_3mm:.3f}")
    ax.set_xlabel("amplitude [mm]")
    ax.set_ylabel("equivalent conicity tan gamma_e [-]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"{c.wheel_left} / {c.wheel_right} on {c.rail}, inclination "
                 f"{c.rail_inclination:g}, Delta r "
                 f"{'with the roll solved' if c.roll_solved else 'at zero roll'}", fontsize=10)
    return _save(fig, path, 100)
