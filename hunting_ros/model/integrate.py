"""
Fixed-step RK4 integrator with stiffness-limited substeps, for real time and offline runs.

The creep forces damp like 2 f/(m V): stiff at low speed (about 7e3 1/s for the 2dof
lateral mode and 4e4 1/s for the 3dof longitudinal/spin mode at 1 m/s). Each outer step
of ``time_step`` is split into the fewest equal RK4 substeps that keep h * rho <= 2 (RK4's
real-axis stability bound is 2.785), rho estimated from the creep coefficients in force at
the start of the step. The outer step stays fixed, so the node steps on a regular grid and a
run is deterministic. Accuracy against scipy's Radau is measured in test/test_integrate.py.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from .equations import (
    deriv_2dcc,
    deriv_2scc,
    deriv_3dcc,
    deriv_3scc,
    rates_2dcc,
    rates_2scc,
    rates_3dcc,
    rates_3scc,
    state_values,
    store_values,
    track_at,
)
from .layout import N_OUT, N_STATE, Out, P, State
from .outputs import Snapshot, snapshot
from .params import Config, ParameterError, check
from .system import pack, set_axle_load

STABILITY_LIMIT = 2.0  # h * rho kept at or below this (RK4 real-axis bound 2.785)


@njit(cache=True, inline="always")
def stiffness_bound(p, f11, f22, f33):
    """Largest creep-damping rate rho [1/s] of the creep coefficients in force (the
    largest of the two wheels' f11, f22, f33).
    """
    m, iz = p[P.M], p[P.IZ]
    lateral = 2.0 * f11 / m * 1.1  # 1.1: roll gain of the lateral creepage
    yaw = 2.0 * (f33 * p[P.A] ** 2 + f22) / iz
    rho = max(lateral, yaw)
    if p[P.MODEL3] > 0.5:
        rolling = 2.0 * f33 * (1.0 / m + p[P.R0] ** 2 / p[P.IY])
        rho = max(rho, rolling)
    return rho / p[P.SPEED] + math.sqrt(p[P.KR] / m)


# The integrator holds the state and its stages as tuples of the N_STATE values (in
# registers, as a C integrator holds them in local arrays): stores into caller arrays
# between the stages would make every parameter load wait on them.
assert N_STATE == 9, "the tuple helpers below"
ZERO_STATE = (0.0,) * N_STATE  # the start of the stages' sum


@njit(cache=True, inline="always")
def _axpy(y, c, k):
    """The sum y + c k, element by element."""
    return (y[0] + c * k[0], y[1] + c * k[1], y[2] + c * k[2], y[3] + c * k[3],
            y[4] + c * k[4], y[5] + c * k[5], y[6] + c * k[6], y[7] + c * k[7],
            y[8] + c * k[8])


@njit(cache=True, inline="always")
def _finite(y):
    for i in range(N_STATE):
        if not math.isfinite(y[i]):
            return False
    return True


@njit(cache=True, inline="always")
def _rk4(rates, dcc, s, p, dt, n_steps):
    """Classical RK4 on the derivative-only kernel ``rates`` (inlined where this is, in
    rk4_2scc, ...: one compiled loop per kernel, the kernel inlined at its one call site,
    the four stages being a loop); ``dcc``: the coefficients vary, so the stiffness bound
    is taken at each step. The stages are summed as k1 + 2 k2 + 2 k3 + k4, left to right.
    """
    substeps = 0
    # static coefficients: the bound is the table's, once per call (the speed is fixed)
    nsub = 1 if dcc else max(1, int(math.ceil(dt * stiffness_bound(
        p, p[P.F11], p[P.F22], p[P.F33]) / STABILITY_LIMIT)))
    h = dt / nsub
    y = state_values(s)
    for step in range(n_steps):
        j = 0
        while j < nsub:
            total = ZERO_STATE
            stage_state = y
            for stage in range(4):
                k, f11, f22, f33 = rates(stage_state, p)
                if stage == 0 and j == 0 and dcc:  # the bound at the step's start
                    rho = stiffness_bound(p, f11, f22, f33)
                    nsub = max(1, int(math.ceil(dt * rho / STABILITY_LIMIT)))
                    h = dt / nsub
                total = _axpy(total, 1.0 if stage == 0 or stage == 3 else 2.0, k)
                if stage < 3:
                    stage_state = _axpy(y, h if stage == 2 else 0.5 * h, k)
            new = _axpy(y, h / 6.0, total)
            if not _finite(new):
                store_values(s, y)
                return step, substeps
            y = new
            substeps += 1
            j += 1
    store_values(s, y)
    return n_steps, substeps


@njit(cache=True)
def rk4_2scc(s, p, dt, n_steps):
    return _rk4(rates_2scc, False, s, p, dt, n_steps)


@njit(cache=True)
def rk4_2dcc(s, p, dt, n_steps):
    return _rk4(rates_2dcc, True, s, p, dt, n_steps)


@njit(cache=True)
def rk4_3scc(s, p, dt, n_steps):
    return _rk4(rates_3scc, False, s, p, dt, n_steps)


@njit(cache=True)
def rk4_3dcc(s, p, dt, n_steps):
    return _rk4(rates_3dcc, True, s, p, dt, n_steps)


@njit(cache=True)
def rk4_steps(s, p, dt, n_steps, work, out):
    """Advance ``s`` in place by ``n_steps`` outer steps of ``dt``, each split into the
    fewest RK4 substeps that keep h rho <= STABILITY_LIMIT (rho from the coefficients at
    the step's start), on the specialised derivative-only kernel of ``p``'s model and
    contact law (chosen once per call). ``out`` is not written (see ``advance_2scc``...).

    :param work: (5, N_STATE) array, not used here (the advance functions write work[0])
    :returns: (steps done, substeps done); fewer steps than asked if the state went
        non-finite (the state is then left at the last finite value)
    """
    kind = (2 if p[P.MODEL3] > 0.5 else 0) + (1 if p[P.DCC] > 0.5 else 0)
    if kind == 0:
        return rk4_2scc(s, p, dt, n_steps)
    if kind == 1:
        return rk4_2dcc(s, p, dt, n_steps)
    if kind == 2:
        return rk4_3scc(s, p, dt, n_steps)
    return rk4_3dcc(s, p, dt, n_steps)


# The stepper's advance, one per model and contact law: the steps (rk4_X), then one
# evaluation at the final state so that ``out`` (forces, loads, coefficients) and
# ``work[0]`` (the derivative) describe it, for publishing. Stepper picks one at
# construction, so a node compiles only its own case on its first start (rk4_steps and
# deriv, which pick by p, compile all four).
@njit(cache=True)
def advance_2scc(s, p, dt, n_steps, work, out):
    done, substeps = rk4_2scc(s, p, dt, n_steps)
    deriv_2scc(s, p, work[0], out)
    return done, substeps


@njit(cache=True)
def advance_2dcc(s, p, dt, n_steps, work, out):
    done, substeps = rk4_2dcc(s, p, dt, n_steps)
    deriv_2dcc(s, p, work[0], out)
    return done, substeps


@njit(cache=True)
def advance_3scc(s, p, dt, n_steps, work, out):
    done, substeps = rk4_3scc(s, p, dt, n_steps)
    deriv_3scc(s, p, work[0], out)
    return done, substeps


@njit(cache=True)
def advance_3dcc(s, p, dt, n_steps, work, out):
    done, substeps = rk4_3dcc(s, p, dt, n_steps)
    deriv_3dcc(s, p, work[0], out)
    return done, substeps


ADVANCE = {("2dof", "scc"): (advance_2scc, deriv_2scc),
           ("2dof", "dcc"): (advance_2dcc, deriv_2dcc),
           ("3dof", "scc"): (advance_3scc, deriv_3scc),
           ("3dof", "dcc"): (advance_3dcc, deriv_3dcc)}


RECORD_COLUMNS = (State.Y, State.YAW, State.VY, State.VYAW)  # on the track; + the speed


@njit(cache=True)
def rk4_record(s, p, dt, n_samples, every, speed_rate, work, out, rec):
    """Advance ``s`` by ``n_samples * every`` steps, recording y, psi, y_dot, psi_dot and
    the speed into ``rec[k]`` every ``every`` steps; the speed changes by ``speed_rate``
    [m/s^2] per simulated second (0: constant; the ramp of the GENSYS one-run method).

    :returns: number of samples recorded (fewer if the state went non-finite)
    """
    v0 = p[P.SPEED]
    steps = 0
    for k in range(n_samples):
        if speed_rate != 0.0:
            for _ in range(every):
                p[P.SPEED] = max(v0 + speed_rate * steps * dt, 0.1)
                done, _sub = rk4_steps(s, p, dt, 1, work, out)
                if done != 1:
                    return k
                steps += 1
        else:
            done, _sub = rk4_steps(s, p, dt, every, work, out)
            if done != every:
                return k
            steps += every
        # on the track: relative to the rails' alignment (identical on a perfect track)
        yt, dyt, ddyt = track_at(p, s[State.DIST])
        rec[k, 0] = s[State.Y] - yt
        rec[k, 1] = s[State.YAW] - dyt
        rec[k, 2] = s[State.VY] - p[P.SPEED] * dyt
        rec[k, 3] = s[State.VYAW] - p[P.SPEED] * ddyt
        rec[k, 4] = p[P.SPEED]
    return n_samples


@njit(cache=True, parallel=True)
def rk4_record_lanes(states, ps, dt, n_samples, every, work, out, rec, done):
    """:func:`rk4_record` (constant speed) on independent lanes, one per row of ``states``
    and ``ps`` (e.g. the speeds of a sweep), spread over numba's threads: each lane runs
    exactly the single-run code, so it equals a run of its own bit for bit.

    :param work: (lanes, 5, N_STATE); :param out: (lanes, N_OUT)
    :param rec: (lanes, n_samples, 5); ``done[lane]`` gets the samples recorded
    """
    for lane in prange(states.shape[0]):
        done[lane] = rk4_record(states[lane], ps[lane], dt, n_samples, every, 0.0,
                                work[lane], out[lane], rec[lane])


def initial_state(y0: float = 0.0) -> np.ndarray:
    """State at rest on the centre line but for a lateral offset ``y0`` [m]."""
    s = np.zeros(N_STATE)
    s[State.Y] = y0
    return s


class Stepper:
    """Owns a state, a packed parameter vector and the scratch space of one simulation.

    The typed edge of the model: what may change at run time changes through validated
    setters, and :meth:`snapshot` names what the state shows; callers never index arrays.

    :param config: the wheelset, contact and operating point
    """

    def __init__(self, config: Config) -> None:
        self.config = config
        self.p = pack(config)
        self.dt = config.operating.time_step
        self.work = np.zeros((5, N_STATE))
        self.out = np.zeros(N_OUT)
        self._advance, self._deriv = ADVANCE[(config.options.model, config.options.contact)]
        self.reset()

    def reset(self, state: np.ndarray | None = None) -> None:
        """Back to the initial state (the config's initial lateral displacement) at the
        distance reached: the vehicle does not jump back along the track.
        """
        y0 = self.config.operating.initial_lateral_displacement
        distance = self.state[State.DIST] if hasattr(self, "state") else 0.0
        if state is None:
            state = initial_state(y0)
            state[State.DIST] = distance
        self.state = np.array(state, dtype=float)
        self.steps = 0
        self.substeps = 0
        self._deriv(self.state, self.p, self.work[0], self.out)  # what snapshot() names

    @property
    def speed(self) -> float:
        """Forward speed V in force [m/s]."""
        return float(self.p[P.SPEED])

    def set_speed(self, value: float) -> float:
        """Set V [m/s] (validated by the schema); returns the value in force."""
        self.p[P.SPEED] = check("speed", value)
        return self.speed

    @property
    def axle_load(self) -> float:
        """External axle load W_ext in force [N]."""
        return float(self.p[P.W_EXT])

    def set_axle_load(self, value: float) -> float:
        """Set W_ext [N] (validated by the schema); returns the value in force."""
        set_axle_load(self.p, check("axle_load", value))
        return self.axle_load

    def set(self, name: str, value: float) -> float:
        """Set the run-time model parameter ``name`` (``speed`` or ``axle_load``)."""
        setters = {"speed": self.set_speed, "axle_load": self.set_axle_load}
        if name not in setters:
            raise ParameterError(f"`{name}` cannot change during a simulation")
        return setters[name](value)

    @property
    def time(self) -> float:
        """Simulated time since the last reset [s] (steps times the fixed outer step)."""
        return self.steps * self.dt

    def advance(self, n_steps: int) -> bool:
        """Take ``n_steps`` outer steps; False if the state stopped being finite."""
        done, sub = self._advance(self.state, self.p, self.dt, n_steps, self.work, self.out)
        self.steps += done
        self.substeps += sub
        return done == n_steps

    def snapshot(self) -> Snapshot:
        """The current state, forces, coefficients and health by name."""
        return snapshot(self.time, self.p, self.state, self.work[0], self.out)

    @property
    def lateral_displacement(self) -> float:
        """Lateral displacement on the track, y - y_t [m] (cheaper than a snapshot)."""
        return float(self.out[Out.Y_REL])

    @property
    def yaw_angle(self) -> float:
        """Yaw angle to the track tangent, psi - dy_t/ds [rad]."""
        return float(self.out[Out.YAW_REL])

    @property
    def distance(self) -> float:
        """Distance travelled along the track [m]."""
        return float(self.state[State.DIST])


@dataclass(frozen=True)
class Trace:
    """y, psi, their rates and the speed sampled every ``sample_dt`` (sweeps and ramps)."""

    y: np.ndarray  # [m]
    yaw: np.ndarray  # [rad]
    vy: np.ndarray  # [m/s]
    vyaw: np.ndarray  # [rad/s]
    speed: np.ndarray  # [m/s]
    state: np.ndarray  # the final full state (to continue from)
    success: bool  # False if the state stopped being finite (the arrays end there)

    @staticmethod
    def concatenate(parts: list[Trace]) -> Trace:
        """One trace of consecutive parts."""
        return Trace(*(np.concatenate([getattr(t, k) for t in parts])
                       for k in ("y", "yaw", "vy", "vyaw", "speed")),
                     parts[-1].state, all(t.success for t in parts))


def trace(config: Config, duration: float, sample_dt: float, y0: float = 0.0,
          state: np.ndarray | None = None, speed_rate: float = 0.0) -> Trace:
    """Integrate ``duration`` seconds from ``state`` (default at rest with y = ``y0``),
    sampling every ``sample_dt``; the speed changes by ``speed_rate`` [m/s^2] per simulated
    second (the one-run ramp), starting from the config's.
    """
    p = pack(config)
    s = initial_state(y0) if state is None else state.copy()
    dt = config.operating.time_step
    every = max(1, int(round(sample_dt / dt)))
    n = int(round(duration / (every * dt)))
    rec = np.zeros((n, len(RECORD_COLUMNS) + 1))
    done = rk4_record(s, p, dt, n, every, speed_rate, np.zeros((5, N_STATE)),
                      np.zeros(N_OUT), rec)
    return Trace(rec[:done, 0], rec[:done, 1], rec[:done, 2], rec[:done, 3], rec[:done, 4],
                 s, done == n)


def trace_lanes(configs: list[Config], duration: float, sample_dt: float, y0: float = 0.0,
                states: list[np.ndarray | None] | None = None,
                threads: int = 0) -> list[Trace]:
    """:func:`trace` (constant speed) of several configurations of one model stepped
    together over ``threads`` of numba's threads (0: all of them; :func:`rk4_record_lanes`);
    each result equals its own ``trace`` exactly. With ``threads`` 1 (inside worker
    processes, which are parallel already) the lanes are traced one after the other, which
    is as fast. The configurations share the time step and the packed length (one track).
    """
    states = states or [None] * len(configs)
    if threads == 1 or len(configs) == 1:
        return [trace(c, duration, sample_dt, y0, st) for c, st in zip(configs, states)]
    import numba

    most = numba.config.NUMBA_NUM_THREADS
    numba.set_num_threads(most if threads <= 0 else min(threads, most))
    packed = [pack(c) for c in configs]
    if len({len(q) for q in packed}) > 1 or len({c.operating.time_step for c in configs}) > 1:
        raise ParameterError("trace_lanes: lanes must share the time step and the track")
    dt = configs[0].operating.time_step
    every = max(1, int(round(sample_dt / dt)))
    n = int(round(duration / (every * dt)))
    lanes = len(configs)
    s = np.array([initial_state(y0) if st is None else st.copy() for st in states])
    rec = np.zeros((lanes, n, len(RECORD_COLUMNS) + 1))
    done = np.zeros(lanes, dtype=np.int64)
    rk4_record_lanes(s, np.array(packed), dt, n, every, np.zeros((lanes, 5, N_STATE)),
                     np.zeros((lanes, N_OUT)), rec, done)
    return [Trace(r[:k, 0], r[:k, 1], r[:k, 2], r[:k, 3], r[:k, 4], s[i], k == n)
            for i, (r, k) in enumerate(zip(rec, done))]


@dataclass(frozen=True)
class SimulationResult:
    """Sampled trajectory of one run (``states[:, State.Y]`` etc.)."""

    t: np.ndarray  # sample times [s]
    states: np.ndarray  # (len(t), N_STATE)
    outputs: np.ndarray  # (len(t), N_OUT), see layout.Out
    success: bool
    message: str


def simulate(config: Config, duration: float, state0: np.ndarray | None = None,
             sample_every: int = 1) -> SimulationResult:
    """Integrate ``duration`` seconds, sampling every ``sample_every`` outer steps."""
    stepper = Stepper(config)
    if state0 is not None:
        stepper.reset(state0)
    n_total = int(round(duration / stepper.dt))
    n_samples = n_total // sample_every + 1
    t = np.empty(n_samples)
    states = np.empty((n_samples, N_STATE))
    outputs = np.empty((n_samples, N_OUT))
    t[0], states[0], outputs[0] = 0.0, stepper.state, stepper.out
    for k in range(1, n_samples):
        if not stepper.advance(sample_every):
            return SimulationResult(t[:k], states[:k], outputs[:k], False,
                                    f"state not finite at t = {stepper.time:.4f} s")
        t[k], states[k], outputs[k] = stepper.time, stepper.state, stepper.out
    return SimulationResult(t, states, outputs, True, "ok")
