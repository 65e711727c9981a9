"""
Brute-force bifurcation sweeps, nonlinear critical speeds, period doubling, phase portraits.

Every simulated point is one call of :func:`run_point` on plain arguments (a flat config
dict, a speed, a branch, a duration), so the same work runs serially, on local processes
(``jobs``) or on a Dask cluster (``scheduler``) with identical results. docs/ANALYSIS.md
defines every quantity; the three critical speeds are never conflated:

- linear (Hopf) critical speed: eigenvalues (``critical_speed.py``);
- nonlinear critical speed: the lowest speed at which a limit cycle persists, by a slow
  deceleration run from hunting (GENSYS one-run method) and by brute force from a large
  disturbance;
- flange-onset speed: the lowest speed at which a steady motion touches the flange, the
  amplitude jump the seed calls hunting velocity.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ..model.config.params import Config, from_flat, to_flat
from ..model.control import YawRateDamper
from ..model.solve.integrate import Trace, initial_state, trace, trace_lanes
from ..model.solve.linear import hunting_mode
from ..model.solve.periodic import Flow
from ..model.vehicles.kernels import kernel_for
from ..model.wheel_rail.kernel_table import flange_clearance
from .closed_loop import ClosedLoopRun, controlled_critical_speed, spectral_radius
from .critical_speed import linear_critical_speed
from .lyapunov import flow_exponent
from .results import Case, CaseResult, Portrait, RampRun, SweepPoint, lifted
from .steady import WINDOW, crossing_frequency, distinct, envelopes, poincare_peaks, steady_state
from .tasks import run_tasks

SAMPLE_DT = 0.002  # [s] recording interval of sweep runs
BRANCH_Y0 = {"small": 1e-4, "large": 0.011}  # initial y [m]; 11 mm starts in flange contact
AMP_FLOOR = 5e-5  # [m] steady amplitude above which a point counts as hunting
HOPF_MARGIN = 0.5  # [m/s] limit cycles this far below V_H make the Hopf point subcritical
RAMP_RATE = -0.01  # [m/s^2] deceleration of the one-run method
RAMP_SETTLE = 10.0  # [s] at the top speed before the ramp starts
RAMP_WINDOW = 1.0  # [s] envelope window of the ramp
REFINE_POINTS = 4  # extra speeds inside the bracketing grid interval (resolution step/5)
ANALYSED_WINDOWS = 3  # the transient criterion's last windows: where the frequency is read


def _config(flat: dict, case: Case, **extra: Any) -> Config:
    return from_flat({**flat, "model": case.model, "contact": case.contact,
                      "axle_load": case.axle_load, **extra})


MAX_EXTENSIONS = 3  # a run not yet at rest or settled is extended up to 3 more durations
LANES_PER_TASK = 16  # speeds per Dask task of a sweep (lanes of one run_points call)


def run_point(flat: dict, case: Case, speed: float, branch: str,
              duration: float, lyapunov: float = 0.0) -> SweepPoint:
    """Simulate one point of a sweep and measure its steady state; :func:`run_points` with
    one speed.
    """
    return run_points(flat, case, [speed], branch, duration, lyapunov=lyapunov)[0]


def run_points(flat: dict, case: Case, speeds: Sequence[float], branch: str,
               duration: float, threads: int = 1, lyapunov: float = 0.0
               ) -> list[SweepPoint]:
    """Simulate the points of one case and branch at ``speeds``, stepped together as lanes
    (``model.trace_lanes``: each lane equals its own run bit for bit; over ``threads`` of
    numba's threads, 0 for all, 1 for none), and measure each steady state (in ``speeds``
    order).

    A run that has not converged (rest, settled or a geometric decay) after ``duration`` is
    continued, up to MAX_EXTENSIONS more times (near bifurcations the transients are
    slow); an irregular one only once. Lanes that are done drop out of the next round.
    ``lyapunov`` > 0: then the largest Lyapunov exponent of each settled motion over that
    many simulated seconds (:func:`with_lyapunov`).
    """
    configs = [_config(flat, case, speed=v) for v in speeds]
    loops = _closed_loops(configs, branch)
    if loops:  # the loop closed with the controller section's law: stable by its radius
        unstable = [spectral_radius(c, v, YawRateDamper.of(c)) > 1.0
                    for c, v in zip(configs, speeds)]
    else:
        unstable = [hunting_mode(c, v).damping_rate > 0.0 for c, v in zip(configs, speeds)]
    chunks: list[list[Trace]] = [[] for _ in speeds]
    results: list[SweepPoint | None] = [None] * len(speeds)
    active = list(range(len(speeds)))
    for extension in range(MAX_EXTENSIONS + 1):
        if loops:  # each run goes on, its actuator and controller with it
            parts = [loops[i].trace(duration, SAMPLE_DT) for i in active]
        else:
            parts = trace_lanes([configs[i] for i in active], duration, SAMPLE_DT,
                                BRANCH_Y0[branch], [chunks[i][-1].state if chunks[i] else
                                                    None for i in active], threads)
        still = []
        for i, part in zip(active, parts):
            chunks[i].append(part)
            run = Trace.concatenate(chunks[i])
            st = steady_state(run.y, SAMPLE_DT) if part.success else None
            if st is not None and extension < MAX_EXTENSIONS and not _done(st, unstable[i],
                                                                          len(chunks[i])):
                still.append(i)
                continue
            # done, failed, or not converged after every extension: measured as it is
            results[i] = _point_result(configs[i], float(speeds[i]), branch, run, st,
                                       unstable[i], len(chunks[i]) * duration)
        active = still
        if not active:
            break
    if lyapunov > 0.0:
        results = [with_lyapunov(c, point, chunks[i][-1].state, lyapunov)
                   for i, (c, point) in enumerate(zip(configs, results))]
    return results


LYAPUNOV_ALIGN = 2.0  # [s] the neighbour turns into the most growing direction first
MEASURED_MOTIONS = ("rest", "settled", "irregular")  # what with_lyapunov measures


def with_lyapunov(config: Config, point: SweepPoint, state: np.ndarray,
                  duration: float) -> SweepPoint:
    """``point`` with the largest Lyapunov exponent of the motion its run ended in (from
    the run's final ``state``, ``duration`` seconds, renormalised every 0.1 s), on the
    seed's perfect track and the open loop only. Only a motion that has arrived (rest,
    settled, irregular) is measured: on a run still growing or decaying towards a cycle
    the two trajectories drift apart in phase (the frequency changes with the amplitude),
    which a finite run reads as a positive exponent; those points, failed runs and the
    others stay unmeasured (None).
    """
    if (point.steady not in MEASURED_MOTIONS or config.track.track_irregularity != "none"
            or config.controller.closed_loop):
        return point
    flow = Flow(config)
    exponent, error, _, _ = flow_exponent(flow, flow.reduce(state), point.speed, duration,
                                          LYAPUNOV_ALIGN, 0.1)
    return dataclasses.replace(point, lyapunov=exponent, lyapunov_error=error)


def _closed_loops(configs: list[Config], branch: str) -> list[ClosedLoopRun]:
    """One closed-loop run per config if their ``controller`` section closes the loop
    (``closed_loop``; analysis/closed_loop.py, as sim_node in synchronous lockstep with
    yaw_damper_controller), started on ``branch``; none otherwise (the open loop's lanes).
    """
    if not configs or not configs[0].controller.closed_loop:
        return []
    return [ClosedLoopRun(c, YawRateDamper.of(c), initial_state(BRANCH_Y0[branch],
                                                                 kernel_for(c).n_state))
            for c in configs]


def _done(st, unstable: bool, n_chunks: int) -> bool:
    """Whether a run's steady state ``st`` needs no more time: converged (but not
    'decaying' to rest where the centred motion is unstable: it nears a cycle), or irregular
    twice (chaos, beating: more time will not settle it).
    """
    to_rest = st.status == "decaying" and unstable
    return (st.converged and not to_rest) or (st.status == "irregular" and n_chunks >= 2)


def _point_result(config: Config, speed: float, branch: str, run: Trace, st,
                  unstable: bool, simulated: float) -> SweepPoint:
    """The point of a finished run and its steady state (None: it failed).

    The frequency is that of the analysed window (the transient criterion's last
    ANALYSED_WINDOWS windows: a settled cycle there, whichever disturbance the run started
    from); two or more Poincare peaks of a settled run are checked against the period-1
    cycle's Floquet multipliers (:func:`doubling_verdict`).
    """
    if st is None:
        return SweepPoint(speed, branch, None, None, (), None, None, "failed", False,
                          simulated)
    y, yaw, vy = run.y, run.yaw, run.vy
    part = slice(st.start, None)
    y_max = float(np.abs(y[part]).max())
    amplitude = st.amplitude
    hunting = (amplitude > AMP_FLOOR and st.status in ("settled", "irregular")) \
        or st.status == "growing"
    if st.status == "decaying" and unstable:
        # the centred motion is unstable here, so a decaying run cannot be going to rest:
        # it approaches a limit cycle from above; its last envelope bounds that cycle
        amplitude, hunting = st.last, st.last > AMP_FLOOR
    # a settled motion carried on a lifted wheel (N <= 0 for at least results.LIFTED_SHARE
    # of its samples) is outside the model, rigid contact on both wheels (the node holds such a
    # state): neither hunting nor stable; a flange cycle that unloads a wheel for moments
    # (a rough track's) stays hunting
    wheel_lift = lifted(run.normal_min[part])
    if wheel_lift:
        hunting = False
    scale = amplitude / y_max if y_max > 0 else 0.0
    tail = slice(max(st.start, len(y) - len(y) // 4), None)  # Poincare set: last quarter
    peaks = poincare_peaks(y[tail], vy[tail])
    y_peaks = tuple(distinct(peaks[peaks > AMP_FLOOR])) if hunting else ()
    analysed = slice(max(0, len(y) - ANALYSED_WINDOWS * int(round(WINDOW / SAMPLE_DT))), None)
    frequency = crossing_frequency(y[analysed], vy[analysed], SAMPLE_DT)
    steady = "wheel_lift" if wheel_lift else st.status
    if steady == "settled" and len(y_peaks) >= 2 and frequency:
        if doubling_verdict(config, speed, run.state, 1.0 / frequency) != "period_doubling":
            steady = "unsettled"
    return SweepPoint(speed, branch, amplitude, float(np.abs(yaw[part]).max() * scale),
                      y_peaks, frequency, bool(hunting and y_max > flange_clearance(config)),
                      steady, bool(hunting), simulated)


def doubling_verdict(config: Config, speed: float, state: np.ndarray,
                     period: float) -> str:
    """Whether a settled run with two or more Poincare peaks has doubled its period, by
    :func:`floquet_verdict` on the period-1 cycle through its final full ``state``; "not
    converged" on a track other than the seed's perfect one, which has no periodic orbit.
    """
    if config.track.track_irregularity != "none":
        return "not converged"
    if config.controller.closed_loop:  # the open loop's Floquet multipliers do not apply
        return "not converged"
    from .continuation import Continuation  # shooting: continuation's own corrector

    cont = Continuation(config, speed, speed)
    return floquet_verdict(cont, cont.flow.reduce(state), period, speed)


def floquet_verdict(cont, u: np.ndarray, period: float, speed: float) -> str:
    """The period-1 cycle nearest the state ``u`` of a run (``period`` its guess), solved
    at fixed ``speed`` by ``cont`` (a ``continuation.Continuation`` on any flow):
    "period_doubling" if the cycle is unstable through a real Floquet multiplier below -1
    (the run's two peaks are a period-2 motion), "slow transient" if it has none (the peaks
    are a mode still decaying, or growing slowly onto the cycle), "not converged" if no
    period-1 cycle was found.
    """
    point = cont.cycle_near(u, period, speed)
    if point is None:
        return "not converged"
    real = point.multipliers[np.abs(point.multipliers.imag) < 1e-7].real
    return "period_doubling" if real.size and real.min() < -1.0 else "slow transient"


RAMP_FAST = -0.5  # [m/s^2] from the top speed down to V_H + RAMP_SLOW_FROM
RAMP_SLOW_FROM = 3.0  # [m/s] above the linear critical speed the slow ramp starts
COLLAPSE_FRACTION = 0.05  # envelope fraction (of its value where the slow ramp starts)
NOISE_FACTOR = 2.0  # on an irregular track: the envelope must fall below 2x the forced one
COLLAPSE_PERSIST = 10  # windows in a row below the threshold (forced motion fluctuates)


def collapse_index(envelope, first: float, noise: float = 0.0) -> int | None:
    """Index of the first of COLLAPSE_PERSIST consecutive windows whose envelope is below
    max(COLLAPSE_FRACTION first, NOISE_FACTOR noise): where a followed cycle has died out.

    :param first: the envelope where the descent starts (the cycle's) [m]
    :param noise: the envelope of the forced response alone (0 on a perfect track) [m]
    """
    if noise >= 0.5 * first:  # no clear floor below the cycle: the noise rule cannot help
        noise = 0.0
    threshold = max(COLLAPSE_FRACTION * first, NOISE_FACTOR * noise)
    run = 0
    for k, value in enumerate(envelope):
        run = run + 1 if value < threshold else 0
        if run == COLLAPSE_PERSIST:
            return k - COLLAPSE_PERSIST + 1
    return None


def forced_envelope(config: Config, speed: float) -> float:
    """Median 1 s envelope of the forced response alone at ``speed`` (30 s after 10 s of
    settling from rest): 0 on a perfect track, the noise floor of the collapse on another.
    """
    if config.track.track_irregularity == "none":
        return 0.0
    run = trace(config.replace(speed=speed), 40.0, SAMPLE_DT, 0.0)
    per = int(round(RAMP_WINDOW / SAMPLE_DT))
    return float(np.median(envelopes(run.y[int(round(10.0 / SAMPLE_DT)):], per)))


RAMP_CHUNK = 50.0  # [s] the slow ramp runs in chunks and stops once the cycle collapsed


def run_ramp(flat: dict, case: Case, speed_max: float, speed_min: float,
             linear_speed: float | None) -> RampRun:
    """One-run method (GENSYS): settle on the hunting cycle at ``speed_max`` from a large
    disturbance, decelerate fast to V_H + 3 m/s, settle there, then decelerate at RAMP_RATE
    towards ``speed_min``. The nonlinear critical speed is where the envelope falls below
    COLLAPSE_FRACTION of its value at the start of the slow ramp (docs/ANALYSIS.md; the
    slow relaxation near the bifurcation makes this lag the true value a little), and on an
    irregular track also below NOISE_FACTOR times the forced response's envelope at
    0.85 V_H, for COLLAPSE_PERSIST windows in a row.
    """
    config = _config(flat, case, speed=speed_max)
    noise = forced_envelope(config, max(speed_min, 0.85 * (linear_speed or speed_max)))
    state = trace(config, RAMP_SETTLE, SAMPLE_DT, BRANCH_Y0["large"]).state
    slow_from = speed_max if linear_speed is None else min(speed_max,
                                                           linear_speed + RAMP_SLOW_FROM)
    if slow_from < speed_max:
        fast = trace(config, (speed_max - slow_from) / abs(RAMP_FAST), SAMPLE_DT,
                     state=state, speed_rate=RAMP_FAST)
        state = fast.state
        slow_from = max(float(fast.speed[-1]), 0.1)
        config = _config(flat, case, speed=slow_from)
    state = trace(config, 2 * RAMP_SETTLE, SAMPLE_DT, state=state).state  # onto this branch
    per = int(round(RAMP_WINDOW / SAMPLE_DT))
    speed, envs, speeds, collapse, first = slow_from, [], [], None, None
    while speed > speed_min and collapse is None:
        chunk = min(RAMP_CHUNK, (speed - speed_min) / abs(RAMP_RATE))
        if chunk < RAMP_WINDOW:
            break
        part = trace(_config(flat, case, speed=speed), chunk, SAMPLE_DT, state=state,
                     speed_rate=RAMP_RATE)
        state = part.state
        env = envelopes(part.y, per)
        envs.extend(env.tolist())
        speeds.extend(part.speed[per // 2::per][:len(env)].tolist())
        speed = float(part.speed[-1])
        first = envs[0] if first is None else first
        if first <= AMP_FLOOR:
            break  # no hunting to follow down
        index = collapse_index(envs, first, noise)
        if index is not None:
            collapse = speeds[index]
    return RampRun(tuple(speeds), tuple(envs), collapse, noise,
                   bool(first is not None and first > AMP_FLOOR))


def run_portrait(flat: dict, case: Case, speed: float, duration: float = 30.0,
                 y0: float = 1e-3) -> Portrait:
    """Trajectory for a phase portrait (y, y_dot, psi, psi_dot), seed Fig. 13."""
    config = _config(flat, case, speed=speed)
    run = trace(config, duration, SAMPLE_DT, y0)
    return Portrait(run.y, run.vy, run.yaw, run.vyaw, flange_clearance(config))


# ----- the sweep of many cases -----

def _first(points: Sequence[SweepPoint], predicate) -> float | None:
    speeds = sorted(p.speed for p in points if predicate(p))
    return speeds[0] if speeds else None


def _bracket(points: Sequence[SweepPoint], branch: str | None,
             predicate) -> tuple[float, float] | None:
    """Grid interval (last speed without, first speed with) the property, or None."""
    chosen = [p for p in points if branch is None or p.branch == branch]
    speeds = sorted({p.speed for p in chosen})
    for lo, hi in zip(speeds, speeds[1:]):
        has_hi = any(predicate(p) for p in chosen if p.speed == hi)
        has_lo = any(predicate(p) for p in chosen if p.speed == lo)
        if has_hi and not has_lo:
            return lo, hi
    return None


def _alive(point: SweepPoint) -> bool:
    return point.hunting


def _touches(point: SweepPoint) -> bool:
    return bool(point.flange_contact)


# what each refinement brackets: (name, branch, property)
REFINEMENTS = (("onset", "small", _alive), ("nonlinear", "large", _alive),
               ("flange", "large", _touches))


def sweep(cases: Sequence[Case], speeds: Sequence[float], duration: float = 20.0,
          config: Config | None = None, jobs: int = 1, scheduler: str | None = None,
          progress: Callable[[int, int], None] | None = None, ramp: bool = True,
          refine: bool = True, keep_track: bool = False, lyapunov: float = 0.0
          ) -> list[CaseResult]:
    """Brute-force bifurcation sweep of every case over ``speeds``, both branches.

    :param duration: simulated seconds per point (at least 3 x WINDOW)
    :param progress: called as ``progress(done_increment, total_so_far)``
    :param ramp: also run the one-run deceleration method per case
    :param refine: refine the brute-force speeds inside their bracketing grid interval
    :param keep_track: keep the config's track irregularity; by default the sweep runs on
        the seed's perfect track, as the paper does
    :param lyapunov: > 0: every point's largest Lyapunov exponent over that many simulated
        seconds of its settled motion (a column: where the motion turns chaotic)
    """
    flat = to_flat(config or Config())
    if not keep_track:
        flat["track_irregularity"] = "none"
    speeds = [float(v) for v in speeds]
    # the points of one case and branch step together as lanes (run_points): locally in
    # this process over `jobs` of numba's threads (faster than a process per point,
    # bench_sweep.py), on Dask in groups per task (fewer, larger tasks)
    size = max(1, min(LANES_PER_TASK, len(speeds))) if scheduler else max(1, len(speeds))
    groups = [speeds[k:k + size] for k in range(0, len(speeds), size)]
    threads = 1 if scheduler else max(1, jobs)
    tasks = [(run_points, (flat, case, group, branch, duration, threads, lyapunov))
             for case in cases for branch in ("small", "large") for group in groups]
    total = [len(cases) * 2 * len(speeds)]

    def tick(n):
        if progress:
            progress(n, total[0])

    lanes = run_tasks(tasks, 1, scheduler, on_result=lambda i, out: tick(len(out)))
    grid: list[tuple[SweepPoint, ...]] = []
    per_case = 2 * len(groups)
    for i in range(len(cases)):
        points = [p for out in lanes[i * per_case:(i + 1) * per_case] for p in out]
        by_branch = {b: [p for p in points if p.branch == b] for b in ("small", "large")}
        # speed-major, small then large
        grid.append(tuple(by_branch[b][k] for k in range(len(speeds))
                          for b in ("small", "large")))
    # round 2: refinements inside the bracketing intervals, and the ramps (all in parallel)
    extra: list[tuple[int, str, tuple]] = []
    linear = []
    for i, (case, points) in enumerate(zip(cases, grid)):
        config_i = _config(flat, case)
        closed = config_i.controller.closed_loop  # the loop's critical speed, and no ramp
        lin = (controlled_critical_speed(config_i, YawRateDamper.of(config_i)) if closed
               else linear_critical_speed(config_i))
        linear.append(lin)
        if refine:
            for what, branch, predicate in REFINEMENTS:
                bracket = _bracket(points, branch, predicate)
                if bracket:
                    lo, hi = bracket
                    for v in np.linspace(lo, hi, REFINE_POINTS + 2)[1:-1]:
                        extra.append((i, what, (run_point, (flat, case, float(v), branch,
                                                            duration, lyapunov))))
        top = [p for p in points if p.branch == "large" and p.speed == max(speeds)]
        if ramp and not closed and speeds and top and top[0].hunting:  # a cycle to follow
            extra.append((i, "ramp", (run_ramp, (flat, case, max(speeds), min(speeds),
                                                 lin.speed))))
    total[0] += len(extra)
    done = run_tasks([task for _, _, task in extra], jobs, scheduler, tick)
    ramps: dict[int, RampRun] = {}
    refined: dict[tuple[int, str], list[SweepPoint]] = {}
    for (i, what, _), out in zip(extra, done):
        if what == "ramp":
            ramps[i] = out
        else:
            refined.setdefault((i, what), []).append(out)
    return [_summarise(case, points, linear[i].speed, linear[i].frequency, ramps.get(i),
                       *(refined.get((i, what), []) for what, _, _ in REFINEMENTS))
            for i, (case, points) in enumerate(zip(cases, grid))]


def _summarise(case: Case, points: tuple[SweepPoint, ...], linear: float | None,
               frequency: float | None, ramp: RampRun | None, fine_onset: list[SweepPoint],
               fine_nonlinear: list[SweepPoint], fine_flange: list[SweepPoint]) -> CaseResult:
    """The case's speeds from its grid points, refinements and ramp (docs/ANALYSIS.md)."""
    onset = _first([p for p in points if p.branch == "small"] + fine_onset, _alive)
    nonlinear = _first([p for p in points if p.branch == "large"] + fine_nonlinear, _alive)
    if onset is not None and (nonlinear is None or onset < nonlinear):
        nonlinear = onset  # a small cycle born at a supercritical Hopf point persists there
    hopf_type = None
    if linear is not None and nonlinear is not None:
        hopf_type = "subcritical" if nonlinear < linear - HOPF_MARGIN else "supercritical"
    # a period doubling only where the cycle settled and its multipliers confirm it
    doubling = _first(points, lambda p: p.steady == "settled" and len(p.y_peaks) >= 2)
    return CaseResult(
        case, points, linear_critical_speed=linear, nonlinear_critical_speed=nonlinear,
        nonlinear_critical_speed_ramp=ramp.collapse_speed if ramp else None,
        sweep_onset_speed=onset, flange_onset_speed=_first(list(points) + fine_flange,
                                                           _touches),
        hopf_type=hopf_type, period_doubling_speed=doubling, hunting_frequency=frequency,
        ramp=ramp, refined=tuple(fine_onset + fine_nonlinear + fine_flange))


def speed_grid(speed_min: float, speed_max: float, step: float) -> list[float]:
    """Speeds from min to max inclusive in ``step`` [m/s], validated."""
    for name, value in (("lowest speed", speed_min), ("highest speed", speed_max),
                        ("speed step", step)):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"the {name} must be a positive number, got {value!r}")
    if speed_max < speed_min:
        raise ValueError(f"the highest speed {speed_max:g} m/s is below the lowest "
                         f"{speed_min:g} m/s")
    n = int(math.floor((speed_max - speed_min) / step + 1e-9)) + 1
    return [round(speed_min + k * step, 10) for k in range(n)]
