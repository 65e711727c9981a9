"""
The flow map of the wheelset for shooting: periodic orbits and their Floquet multipliers.

``Flow`` integrates the reduced state (the coordinates of the linearisation,
``linear.reduced_states``: y, psi and rates for the 2dof; x, y, psi, their rates and the
spin rate for the 3dof; the spin angle is ignorable) over a time T at a speed V with the
same compiled RK4 as every other run, in N = ceil(T / time_step) equal steps of T / N (its
stiffness substeps included; on a contact-geometry table TABLE_STEP_DIVISOR times as many,
and a step that may cross a break of the table BREAK_REFINE times more), on the seed's
perfect track. The continuation of limit
cycles (``analysis/continuation.py``) is built on it.
"""

from __future__ import annotations

import math
from functools import cached_property

import numpy as np

from ..config.packed import P
from ..config.params import Config
from ..vehicles.kernels import kernel_for
from ..vehicles.layout import CAR_PARTS, Out, State
from ..vehicles.pack import pack
from ..wheel_rail.kernel_table import kernel_geometry
from .linear import equilibrium, jacobian, perfect_track, reduced_states

# On a contact-geometry table the flow map is integrated in steps this much finer than
# time_step: where the contact point jumps (S1002/60E1 at +-0.22 mm) the table changes its
# slopes within one 0.1 mm interval, which a hunting wheelset crosses in a few time steps,
# and the monodromy matrix (forward differences of the map) loses its trivial multiplier:
# 2dof SCC S1002/60E1 at 22-26 m/s, the trivial multiplier 0.98-1.09 at time_step (at 24
# m/s merged with the leading one into 0.94 +- 0.09j), 0.98-1.01 at a quarter of it,
# 0.999-1.002 at a sixteenth; the leading one 0.82-0.91, 0.88-0.91 and 0.890-0.897, where a
# perturbed run decays by 0.889 per period (docs/ANALYSIS.md)
TABLE_STEP_DIVISOR = 4
# and a step that may cross a break of the table (a jump's passage, a flange point: where
# the right-hand side bends within micrometres or kinks) is split BREAK_REFINE times more
# (rk4.near_break): the fixed-step map's derivative is wrong by O(dt) there, depending on
# where in a step the crossing falls. 3DOF DCC 0 kN S1002/60E1 on a flange cycle at 24 m/s:
# the trivial multiplier 1.0976 at a quarter of time_step, 1.012 at a sixteenth, 0.992 at
# a sixty-fourth, everywhere (docs/ANALYSIS.md)
BREAK_REFINE = 16

# the continuation's units of the reduced coordinates (m, rad, m/s, rad/s) and of T and V
SCALES = {"x": 1e-4, "y": 1e-3, "yaw": 1e-3, "vx": 1e-3, "vy": 1e-2, "vyaw": 1e-2,
          "vspin": 1e-2, "roll": 1e-3, "vroll": 1e-2}


def scale_of(label: str) -> float:
    """The unit of a reduced coordinate by its name: the bogie's ``y1``, ``yawf``,
    ``vrollf``, the car's ``yf2``, ``vyawc`` ... as the wheelset's ``y``, ``yaw``,
    ``vroll`` (layout.BogieState, CarState).
    """
    return SCALES[label if label in SCALES else label.rstrip("1234fc")]


def with_breaks(p: np.ndarray, geometry, refine: int) -> np.ndarray:
    """``p`` with the breaks of its contact-geometry table appended for rk4.near_break,
    as sorted distinct shifts: both nodes of each break (where one smooth stretch of the
    table ends and the next begins: the ends of a jump's or a flange point's passage, or
    its two sides at one shift), and the flange spring's kinks (P.FLANGE_L, P.FLANGE_R);
    steps that may meet one are split ``refine`` times.
    """
    shifts = geometry.shifts
    ends = np.flatnonzero(np.diff(geometry.stretch) != 0)
    points = np.unique(np.concatenate([shifts[ends], shifts[ends + 1],
                                       [p[P.FLANGE_L], p[P.FLANGE_R]]]))
    out = np.concatenate([p, points])
    out[P.BREAKS_OFF], out[P.BREAKS_N], out[P.REFINE] = len(p), len(points), refine
    return out


class Flow:
    """Phi(u, T, V): the reduced state after a time T at speed V.

    What the continuation needs of a flow (``analysis/continuation.py`` follows any object
    with these): ``n``, ``scales`` (n), ``period_scale``, ``speed_scale``, the indices
    ``y`` (amplitude measure), ``yaw`` and ``vy`` (phase condition u[vy] = 0), ``delta``
    (flange clearance, inf for none), ``max_amplitude``, ``__call__``, ``orbit``,
    ``equilibrium`` and ``hopf_mode``; optionally ``mirror`` (the lateral mirror's signs,
    or None), ``wheelset_ys`` (every wheelset's y) and,
    for branches from runs, ``config``.

    :param config: the wheelset, with its creep law (its track is ignored: the perfect
        one is used)
    """

    period_scale = 0.1  # [s]
    speed_scale = 1.0  # [m/s]
    max_amplitude = 0.03  # [m] of y: a branch is not followed beyond

    def __init__(self, config: Config) -> None:
        config = perfect_track(config, own_law=True)
        self.config = config
        self.p = pack(config)
        self.dt = config.operating.time_step
        if self.p[P.GEOM_N] > 0.0:
            self.dt /= TABLE_STEP_DIVISOR
            self.p = with_breaks(self.p, kernel_geometry(config), BREAK_REFINE)
        self.states = reduced_states(config)
        self._index = list(self.states)  # positions of the reduced state in the full one
        self.labels = tuple(s.name.lower() for s in self.states)
        self.n = len(self.states)
        self.y = self.states.index(State.Y)
        self.yaw = self.states.index(State.YAW)
        self.vy = self.states.index(State.VY)
        self.wheelset_ys = tuple(i for i, name in enumerate(self.labels)  # every wheelset's y
                                 if name == "y" or (name[0] == "y" and name[1:].isdigit()))
        self.scales = np.array([scale_of(name) for name in self.labels])
        self.kernel = kernel_for(config)

    @cached_property
    def mirror(self) -> np.ndarray | None:
        """The lateral mirror (y -> -y) on the reduced state: -1 on every lateral, yaw and
        roll coordinate and rate, +1 on the longitudinal ones and the spin rate (3dof's
        x, vx, vspin); None where this flow does not commute with it (its right-hand side
        at a test state against the mirror image's, and its equilibrium: an asymmetric
        table, say). A cycle is symmetric when Phi(u, T/2) = R u (analysis/continuation).
        """
        sign = np.array([1.0 if name.startswith(("x", "vx", "vspin")) else -1.0
                         for name in self.labels])
        eq = self.equilibrium(30.0)  # sets the speed the rates are taken at
        u = eq + self.scales * np.random.default_rng(7).uniform(-1.0, 1.0, self.n)
        f_u, f_m = self._rates(u), self._rates(sign * u)
        symmetric = (np.allclose(f_m, sign * f_u, rtol=1e-9,
                                 atol=1e-9 * float(np.abs(f_u).max()))
                     and np.allclose(eq[sign < 0.0], 0.0, atol=1e-12))
        return sign if symmetric else None

    def _rates(self, u: np.ndarray) -> np.ndarray:
        s, ds = self._full(u), np.zeros(self.kernel.n_state)
        self.kernel.deriv(s, self.p, ds, np.zeros(self.kernel.n_out))
        return ds[self._index]

    def at_rest(self, state: np.ndarray, parts: tuple[str, ...]) -> np.ndarray:
        """A copy of the car's full ``state`` with its ``parts`` (of "leading", "trailing",
        "body": layout.CAR_PARTS) at rest on the centre line.
        """
        if self.config.options.model != "car":
            raise ValueError(f"at_rest: parts of a car, not of the {self.config.options.model}")
        out = np.array(state, dtype=float)
        for part in parts:
            out[CAR_PARTS[part]] = 0.0
        return out

    def reduce(self, state: np.ndarray) -> np.ndarray:
        """The reduced state of a full one."""
        return np.asarray(state)[self._index]

    def _full(self, u: np.ndarray) -> np.ndarray:
        s = np.zeros(self.kernel.n_state)
        s[self._index] = u
        return s

    def __call__(self, u: np.ndarray, period: float, speed: float) -> np.ndarray:
        """The reduced state a time ``period`` after ``u`` at ``speed``; NaN if the state
        stopped being finite.
        """
        s = self._full(u)
        self.p[P.SPEED] = speed
        steps = max(1, math.ceil(period / self.dt - 1e-9))
        done, _ = self.kernel.rk4(s, self.p, period / steps, steps)
        if done != steps:
            return np.full(self.n, np.nan)
        return s[self._index]

    def orbit(self, u: np.ndarray, period: float, speed: float, samples: int = 400,
              loads: bool = False):
        """The reduced state at ``samples`` instants over one period, (samples, n); with
        ``loads`` also the smaller of the two normal loads min(N_L, N_R) [N] at each.
        """
        s = self._full(u)
        self.p[P.SPEED] = speed
        steps = max(samples, math.ceil(period / self.dt - 1e-9))
        steps += -steps % samples
        per = steps // samples
        out = np.empty((samples, self.n))
        lightest = np.empty(samples)
        ds, outputs = np.zeros(s.size), np.zeros(self.kernel.n_out)
        for k in range(samples):
            out[k] = s[self._index]
            if loads:
                self.kernel.deriv(s, self.p, ds, outputs)
                lightest[k] = min(outputs[Out.N_L], outputs[Out.N_R])
            self.kernel.rk4(s, self.p, period / steps, per)
        return (out, lightest) if loads else out

    def equilibrium(self, speed: float) -> np.ndarray:
        """The centred equilibrium's reduced state at ``speed``."""
        self.p[P.SPEED] = speed
        return equilibrium(self.config, self.p)[self._index]

    def hopf_mode(self, speed: float) -> tuple[np.ndarray, float]:
        """Eigenvector (complex, reduced) and angular frequency of the least stable
        oscillatory mode of the linearisation at ``speed`` (with the config's creep law).
        """
        matrix, _, _ = jacobian(self.config, speed, own_law=True)
        values, vectors = np.linalg.eig(matrix)
        oscillatory = np.nonzero(np.abs(values.imag) > 1e-6)[0]
        k = oscillatory[np.argmax(values[oscillatory].real)]
        return vectors[:, k], abs(float(values[k].imag))

    @property
    def delta(self) -> float:
        """The flange clearance [m]: where the flange spring takes hold, the nearer side
        (delta, or a profiles table's flange points: MODEL.md 12).
        """
        return min(float(self.p[P.FLANGE_L]), -float(self.p[P.FLANGE_R]))
