"""
Bifurcation analysis of a recorded run in which the speed was ramped (``hunting analyze``).

Input are plain arrays (from ``recording.runs.load_run``): time, y, y_dot, commanded speed
and load. Each stretch at one axle load is cut into 1 s windows; a window is ``up``,
``down`` or ``hold`` by the speed change across it. The nonlinear critical speed is read
on the way down exactly as the one-run method of ``sweep.run_ramp`` reads it (envelope
below COLLAPSE_FRACTION of its value where the descent starts); the onset on the way up
is where the envelope, once below ONSET_AMPLITUDE, first exceeds it (it lags the Hopf
speed: growth takes time).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .steady import crossing_frequency
from .sweep import COLLAPSE_FRACTION

WINDOW = 1.0  # [s]
TREND = 5.0  # [s] either side of a window over which the speed trend is judged
ONSET_AMPLITUDE = 5e-4  # [m] envelope that marks hunting on the way up


@dataclass
class RampAnalysis:
    """One constant-load stretch of a ramp recording."""

    axle_load: float
    points: list[dict]
    nonlinear_critical_speed: float | None
    onset_speed_up: float | None

    def as_json(self, model: str, contact: str, linear: float | None) -> dict:
        """Keys as ``hunting sweep`` where they apply."""
        return {"model": model, "contact": contact, "axle_load_n": self.axle_load,
                "linear_critical_speed_mps": linear,
                "nonlinear_critical_speed_mps": self.nonlinear_critical_speed,
                "hunting_onset_speed_up_mps": self.onset_speed_up,
                "points": self.points}


def analyze_ramp(t: np.ndarray, y: np.ndarray, vy: np.ndarray, speed: np.ndarray,
                 load: np.ndarray, delta: float) -> list[RampAnalysis]:
    """Amplitude and frequency against speed, both directions, per axle load."""
    results = []
    for value in sorted(set(np.round(load, 6))):
        sel = np.nonzero(np.isclose(load, value))[0]
        if sel.size < 4:
            continue
        ts, ys, vys, vs = t[sel], y[sel], vy[sel], speed[sel]
        dt = float(np.median(np.diff(ts)))
        per = max(2, int(round(WINDOW / dt)))
        points = []
        reach = int(round(TREND / dt))  # commands come in steps: judge the trend over 10 s
        for start in range(0, len(ts) - per + 1, per):
            w = slice(start, start + per)
            dv = vs[min(start + per - 1 + reach, len(vs) - 1)] - vs[max(start - reach, 0)]
            branch = "up" if dv > 1e-9 else "down" if dv < -1e-9 else "hold"
            amp = float(np.abs(ys[w]).max())
            points.append({"speed_mps": float(vs[w].mean()), "branch": branch,
                           "max_abs_y_m": amp,
                           "frequency_hz": crossing_frequency(ys[w], vys[w], dt),
                           "flange_contact": bool(amp > delta),
                           "time_s": float(ts[start])})
        results.append(RampAnalysis(float(value), points, _collapse(points),
                                    _onset(points)))
    return results


def _collapse(points: list[dict]) -> float | None:
    down = [i for i, p in enumerate(points) if p["branch"] == "down"]
    if not down:
        return None
    first = points[down[0]]["max_abs_y_m"]
    if first <= ONSET_AMPLITUDE:
        return None
    for i in down:
        if points[i]["max_abs_y_m"] < COLLAPSE_FRACTION * first:
            return points[i]["speed_mps"]
    return None


def _onset(points: list[dict]) -> float | None:
    quiet = False  # the start may carry the initial disturbance: wait until it died out
    for p in points:
        if p["branch"] != "up":
            continue
        if p["max_abs_y_m"] <= ONSET_AMPLITUDE:
            quiet = True
        elif quiet:
            return p["speed_mps"]
    return None


def ramp_figure(results: list[RampAnalysis], t, y, vy, path, title: str = "") -> None:
    """Amplitude and frequency against speed (up red, down blue) and the phase portrait."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    for res in results:
        for branch, colour in (("up", "tab:red"), ("down", "tab:blue"), ("hold", "0.6")):
            pts = [p for p in res.points if p["branch"] == branch]
            label = f"{branch}, {res.axle_load / 1000:g} kN"
            axes[0].plot([p["speed_mps"] for p in pts], [1000 * p["max_abs_y_m"] for p in pts],
                         ".", color=colour, ms=3, label=label)
            fp = [p for p in pts if p["frequency_hz"] and p["max_abs_y_m"] > ONSET_AMPLITUDE]
            axes[1].plot([p["speed_mps"] for p in fp], [p["frequency_hz"] for p in fp], ".",
                         color=colour, ms=3)
        if res.nonlinear_critical_speed:
            axes[0].axvline(res.nonlinear_critical_speed, color="tab:blue", ls=":", lw=1)
    axes[0].set_xlabel("speed [m/s]")
    axes[0].set_ylabel("max |y| per 1 s [mm]")
    axes[0].legend(fontsize=7)
    axes[1].set_xlabel("speed [m/s]")
    axes[1].set_ylabel("frequency [Hz]")
    step = max(1, len(y) // 20000)
    axes[2].plot(1000 * y[::step], vy[::step], lw=0.3)
    axes[2].set_xlabel("y [mm]")
    axes[2].set_ylabel("y_dot [m/s]")
    axes[2].set_title("phase portrait, whole run", fontsize=9)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(title or "ramp recording: bifurcation diagram (dotted: nonlinear critical "
                 "speed on the way down)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
