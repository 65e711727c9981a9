"""
Limit-cycle continuation with Floquet stability: hunting branches followed exactly.

Periodic orbits are solved by single shooting on the compiled RK4 (``model.periodic.Flow``):
unknowns the reduced state u at a section, the period T and the speed V; equations
Phi(u, T, V) - u = 0 and the phase condition y_dot(0) = 0 (the orbit starts where y is
extreme). The branch is followed in V by pseudo-arclength continuation (predictor along
the tangent, Newton corrector orthogonal to it, step adapted to the corrector's
convergence) in scaled variables (mm, mrad, cm/s, 0.1 s, m/s). It starts at the Hopf point
from the critical eigenvector with a 0.1 mm amplitude, or (``from_runs``) from the cycle a
run settles on at a given speed from the sweep's large disturbance, followed both ways: the
large cycle, which on a car need not be joined to the Hopf point's branch within a range
the shooting can afford (docs/ANALYSIS.md). The Jacobian is by forward
differences of whole periods; its first block plus the identity is the monodromy matrix,
whose eigenvalues are the Floquet multipliers (the one nearest 1 along the flow is the
trivial one and is reported apart). Special points are found by sign changes between
points and located by a secant on the arclength to 0.002 m/s: folds (dV/ds = 0), period
doubling (a real multiplier through -1; the period-2 branch is then started along its
eigenvector and continued itself), torus bifurcations (a complex pair through |mu| = 1),
branch points (a real multiplier through +1 where the branch does not fold), and the
flange onset (max |y| = delta). Where the flow commutes with the lateral mirror R
(``Flow.mirror``: every vehicle on straight track), a cycle is symmetric when
Phi(u, T/2) = R u; its monodromy is then G^2 with G = R DPhi(T/2), and a branch point
whose critical multiplier of G is -1 is a symmetry-breaking **pitchfork**: the symmetric
cycle sheds a pair of asymmetric ones, mirror images of each other. Followed from the
asymmetric side, that pair is one curve folding in V at the pitchfork; where a branch
past a fold runs onto the mirror images of its own cycles, the fold is reported as the
pitchfork and the mirrored cycles are dropped. From a pitchfork found on a symmetric
cycle the asymmetric branch is started along the critical eigenvector and followed
(``asymmetric``). The flange force is piecewise linear: where an
orbit touches the flange the difference quotients straddle the kink, which costs the
corrector iterations (quadratic convergence becomes linear-ish) but not the accuracy of
the converged orbit, whose residual is at the integration tolerance (docs/ANALYSIS.md).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import replace

import numpy as np

from ..model.config.params import Config, ParameterError, from_flat, to_flat
from ..model.solve.integrate import trace
from ..model.solve.linear import HopfSearch, hopf_speed
from ..model.solve.periodic import Flow
from .results import Branch, ContinuationCase, CyclePoint, SpecialPoint, lifted
from .steady import crossing_frequency
from .tasks import run_tasks

START_AMPLITUDE = 1e-4  # [m] of y on the first cycle beside the Hopf point
COLLAPSED = 0.2  # a corrected cycle below this times START_AMPLITUDE, the previous one
# above twice that: the corrector fell onto the centred equilibrium, which solves the
# shooting equations at any period (S1002's 2dof from 0.15 mm, its step grown to the
# first jump's passage), and the step is retried halved
FD_STEP = 1e-7  # forward-difference step in scaled units: small enough for the profiles'
# tables, where an orbit passing a jump's 0.05 mm passage bends the flow sharply (1e-6
# left the Jacobian 1e-3 wrong there and Newton linear: docs/ANALYSIS.md)
STEP_TOL = 1e-8  # Newton converged: the step below this and the residual below RESIDUAL_TOL
RESIDUAL_TOL = 1e-6  # (scaled units: about 1 nm)
LOCATE_TOL = 0.002  # [m/s] special points located to this
BRANCH_MIN_SLOPE = 0.01  # |dV/ds| of the unit tangent (scaled) a branch point needs on both
# sides: the branch moves in V through it
MAX_TURN = math.cos(math.radians(30.0))  # a step whose tangent turns more than this is halved
MIN_TURN_STEP = 1e-3  # (down to this step, scaled units)
RUN_Y0 = 0.011  # [m] of y where a run starting a branch begins: the sweep's large disturbance
# (sweep.BRANCH_Y0["large"], in flange contact)
RUN_SETTLE = 30.0  # [s] it runs before its cycle is taken (the frequency from its 2nd half)
RUN_SAMPLE = 1e-3  # [s] its recording interval
RUN_DECELERATION = 0.5  # [m/s^2] from the range's top to its speed (sweep.RAMP_FAST's)
HUNTING = ("all", "leading", "trailing")  # which bogies of a car hunt when a run starts
RUN_DECAYING = 0.9  # its last quarter's max |y| below this times the third's: coming to rest
RETRACE_AFTER = 0.1  # arclength past a fold (scaled): if the point there lies on the branch's
RETRACE_TOL = 0.01  # path before the fold (closer than this, scaled units), the branch turned
# back on itself; past a fold the other side is about the arclength travelled away
SYMMETRIC_TOL = 1e-4  # a cycle is symmetric when |Phi(u, T/2) - R u| is below this times |u|
# (scaled; the car's symmetric cycles 1e-7 to 5e-6, its asymmetric ones 0.16 and more)
ASYMMETRIC_OFFSET = 0.02  # an asymmetric branch starts this far (of the cycle's size) off the
# symmetric cycle at the pitchfork, along the critical eigenvector (DYTSI's car: 0.01 m/s)
MIRROR_SAMPLES = 400  # the mirror image's section found on an orbit of this many samples
STABILITY_TESTS = ("period_doubling", "torus", "branch_point")  # read off the multipliers:
# sought only
# between cycles whose monodromy is accurate (CyclePoint.resolved)


class Continuation:
    """Pseudo-arclength continuation of the limit cycles of one configuration.

    :param speed_min, speed_max: the range the branch is followed in [m/s]
    :param step: initial arclength step (scaled units); ``step_max`` its largest
    :param progress: called with the speed of each new point
    """

    def __init__(self, config: Config | None, speed_min: float, speed_max: float,
                 step: float = 0.05, step_max: float = 0.5, max_points: int = 600,
                 progress: Callable[[float], None] | None = None, flow=None) -> None:
        self.flow = Flow(config) if flow is None else flow  # any flow as model.periodic's
        self.speed_min, self.speed_max = speed_min, speed_max
        self.step, self.step_max, self.max_points = step, step_max, max_points
        self.progress = progress
        self.scale = np.concatenate([self.flow.scales, [self.flow.period_scale,
                                                        self.flow.speed_scale]])
        self.n = self.flow.n

    # ----- the shooting equations in scaled variables -----
    def _unpack(self, w: np.ndarray) -> tuple[np.ndarray, float, float]:
        z = w * self.scale
        return z[:self.n], float(z[self.n]), float(z[self.n + 1])

    def residual(self, w: np.ndarray) -> np.ndarray:
        """(Phi(u, T, V) - u) / scale and the phase condition y_dot(0) = 0."""
        u, period, speed = self._unpack(w)
        end = self.flow(u, period, speed)
        return np.concatenate([(end - u) / self.scale[:self.n],
                               [u[self.flow.vy] / self.scale[self.flow.vy]]])

    def jacobian(self, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(residual, its Jacobian by forward differences)."""
        r0 = self.residual(w)
        jac = np.empty((self.n + 1, self.n + 2))
        for j in range(self.n + 2):
            dw = w.copy()
            dw[j] += FD_STEP
            jac[:, j] = (self.residual(dw) - r0) / FD_STEP
        return r0, jac

    def _correct(self, w: np.ndarray, extra: Callable[[np.ndarray], tuple[float, np.ndarray]]
                 ) -> tuple[np.ndarray, np.ndarray, int] | None:
        """Newton on residual(w) = 0 and extra(w) = 0; (w, Jacobian, iterations)."""
        for iteration in range(1, 13):
            r, jac = self.jacobian(w)
            if not np.all(np.isfinite(r)):
                return None
            value, row = extra(w)
            system = np.vstack([jac, row])
            rhs = -np.concatenate([r, [value]])
            try:
                delta = np.linalg.solve(system, rhs)
            except np.linalg.LinAlgError:
                return None
            w = w + delta
            if np.linalg.norm(delta) < STEP_TOL and np.linalg.norm(r) < RESIDUAL_TOL:
                r, jac = self.jacobian(w)
                return w, jac, iteration
            if np.linalg.norm(delta) > 10.0:
                return None  # diverging
        return None

    def _tangent(self, jac: np.ndarray, previous: np.ndarray) -> np.ndarray:
        system = np.vstack([jac, previous])
        t = np.linalg.solve(system, np.concatenate([np.zeros(self.n + 1), [1.0]]))
        t /= np.linalg.norm(t)
        return t if t @ previous >= 0 else -t

    def _point(self, w: np.ndarray, jac: np.ndarray, tangent: np.ndarray) -> CyclePoint:
        u, period, speed = self._unpack(w)
        monodromy = jac[:self.n, :self.n] + np.eye(self.n)
        values = np.linalg.eigvals(monodromy)
        k = int(np.argmin(np.abs(values - 1.0)))
        orbit, normal_min = self.flow.orbit(u, period, speed, loads=True)
        amp_y = float(np.abs(orbit[:, self.flow.y]).max())
        ys = list(getattr(self.flow, "wheelset_ys", None) or (self.flow.y,))
        return CyclePoint(speed, period, 1.0 / period, amp_y,
                          float(np.abs(orbit[:, self.flow.yaw]).max()),
                          np.delete(values, k), complex(values[k]),
                          flange=bool(amp_y > self.flow.delta), state=u, tangent=tangent,
                          wheel_lift=lifted(normal_min),
                          amplitude_wheelsets=float(np.abs(orbit[:, ys]).max()))

    # ----- starting -----
    def start_at_hopf(self, hopf: float) -> tuple[CyclePoint, SpecialPoint] | None:
        """The first cycle beside the Hopf point at speed ``hopf``, from its critical
        eigenvector.
        """
        vector, omega = self.flow.hopf_mode(hopf)
        eq = self.flow.equilibrium(hopf)
        phase = math.pi / 2 - np.angle(vector[self.flow.vy])  # y_dot(0) = 0
        shape = np.real(vector * np.exp(1j * phase))
        if shape[self.flow.y] < 0:
            shape = -shape
        u0 = eq + START_AMPLITUDE * shape / shape[self.flow.y]
        w = np.concatenate([u0, [2 * math.pi / omega, hopf]]) / self.scale
        target = (eq[self.flow.y] + START_AMPLITUDE) / self.scale[self.flow.y]
        row = np.zeros(self.n + 2)
        row[self.flow.y] = 1.0
        solved = self._correct(w, lambda v: (v[self.flow.y] - target, row))
        if solved is None:
            return None
        w, jac, _ = solved
        tangent = self._tangent(jac, row)  # towards larger amplitude
        special = SpecialPoint("hopf", hopf, 2 * math.pi / omega, 0.0)
        return self._point(w, jac, tangent), special

    def start_from(self, u: np.ndarray, period: float, speed: float) -> CyclePoint | None:
        """A cycle at fixed ``speed`` from a guess (a state near the section u[vy] = 0 and
        the period), with its tangent towards higher speed.
        """
        w = np.concatenate([u, [period, speed]]) / self.scale
        row = np.zeros(self.n + 2)
        row[-1] = 1.0
        solved = self._correct(w, lambda v: (v[-1] - w[-1], row))
        if solved is None:
            return None
        w, jac, _ = solved
        return self._point(w, jac, self._tangent(jac, row))

    def cycle_near(self, u: np.ndarray, period: float, speed: float) -> CyclePoint | None:
        """The period-1 cycle nearest the state ``u`` of a run (``period`` its guess) at
        fixed ``speed``: the run's state carried on to its next section (y at its maximum,
        y_dot = 0) over one guessed period, then solved by :meth:`start_from`.
        """
        orbit = self.flow.orbit(u, period, speed, samples=200)
        vy = orbit[:, self.flow.vy]
        cross = np.nonzero((vy[:-1] > 0.0) & (vy[1:] <= 0.0))[0]
        start = (orbit[cross[0] + 1] if cross.size
                 else orbit[int(np.argmax(orbit[:, self.flow.y]))])
        return self.start_from(start, period, speed)

    def start_from_run(self, speed: float, top: float | None = None, hunting: str = "all",
                       settle: float = RUN_SETTLE) -> tuple[CyclePoint | None, str, bool]:
        """The cycle a run settles on at ``speed``, or None, why not and whether the run
        came to rest (a result, not a failure) (of a ``Flow`` of a
        config: its perfect track and own creep law): from y = RUN_Y0 ``settle`` seconds
        at ``top`` (default ``speed``), down at RUN_DECELERATION to ``speed`` (the
        one-run method's way onto the large cycle), then ``settle`` seconds there; a car
        with ``hunting`` "leading" or "trailing" has its other bogie and its body set at
        rest where the deceleration ends: the branch on which one bogie hunts, if the
        run stays on it.
        """
        if hunting not in HUNTING:
            raise ParameterError(f"hunting {hunting!r}: one of {', '.join(HUNTING)}")
        if hunting != "all" and self.flow.config.options.model != "car":
            raise ParameterError(f"hunting {hunting!r}: one bogie hunting is the car's "
                                 f"(model car), not the {self.flow.config.options.model}'s")
        top = speed if top is None else max(top, speed)
        start = trace(self.flow.config.replace(speed=top), settle, RUN_SAMPLE, RUN_Y0)
        state = start.state
        if start.success and top > speed:
            state = trace(self.flow.config.replace(speed=top), (top - speed) / RUN_DECELERATION,
                          RUN_SAMPLE, state=state, speed_rate=-RUN_DECELERATION).state
        if hunting != "all":
            state = self.flow.at_rest(state, ("trailing" if hunting == "leading" else
                                              "leading", "body"))
        run = trace(self.flow.config.replace(speed=speed), settle, RUN_SAMPLE, state=state)
        if not (start.success and run.success):
            return None, f"the run from {RUN_Y0 * 1e3:g} mm at {top:g} m/s failed", False
        half, last = len(run.y) // 2, 3 * len(run.y) // 4
        before, after = (float(np.abs(run.y[half:last]).max()),
                         float(np.abs(run.y[last:]).max()))
        frequency = crossing_frequency(run.y[half:], run.vy[half:], RUN_SAMPLE, floor=1e-5)
        if not frequency or after < RUN_DECAYING * before:
            return None, (f"no cycle: the run at {speed:g} m/s came to rest (max|y| "
                          f"{1e3 * before:.3g} then {1e3 * after:.3g} mm over the last "
                          f"quarters of {settle:g} s)"), True
        point = self.cycle_near(self.flow.reduce(run.state), 1.0 / frequency, speed)
        if point is None:
            return None, (f"the cycle of the run at {speed:g} m/s ({frequency:.3f} Hz) did "
                          "not converge"), False
        return point, "", False

    # ----- following -----
    def follow(self, first: CyclePoint, label: str, multiple: int = 1,
               floor: float = 0.0) -> Branch:
        """Continue from ``first`` (with its tangent) until the speed range ends, or (a
        branch from a run) its cycles' max |y| falls below ``floor`` [m]: there it nears
        the Hopf point, whose own branch starts at START_AMPLITUDE; followed on, it would
        pass through the centred motion onto the same cycles half a period on, and round
        its loop again.
        """
        points, specials = [first], []
        w = self._pack(first)
        path = [w]  # the points' scaled unknowns
        fold_at = specials_at = None  # how many points and specials the branch had when it
        since_fold = 0.0  #            last folded, and the arclength since
        tangent = first.tangent
        step = self.step
        message = "speed range left"
        while len(points) < self.max_points:
            predicted = w + step * tangent
            solved = self._correct(predicted, lambda v, t=tangent, p=predicted: (
                float(t @ (v - p)), t))
            if solved is None:
                step *= 0.5
                if step < 1e-4:
                    message = f"corrector failed at {points[-1].speed:.3f} m/s"
                    break
                continue
            w_new, jac, iterations = solved
            new_tangent = self._tangent(jac, tangent)
            if new_tangent @ tangent < MAX_TURN and step > MIN_TURN_STEP:
                step *= 0.5  # the branch turned sharply within the step: a fold may lie
                continue  # inside it, narrower than the step, and be stepped over
            point = self._point(w_new, jac, new_tangent)
            if (point.amplitude_y < COLLAPSED * START_AMPLITUDE
                    and points[-1].amplitude_y > 2.0 * COLLAPSED * START_AMPLITUDE):
                step *= 0.5  # the corrector fell onto the equilibrium (a trivial "cycle")
                if step < 1e-4:
                    message = f"corrector failed at {points[-1].speed:.3f} m/s"
                    break
                continue
            found = self._specials_between(points[-1], point, w, tangent)
            specials += found
            since_fold += float(np.linalg.norm(w_new - w))
            if any(f.kind == "fold" for f in found):
                fold_at, specials_at, since_fold = len(points), len(specials), 0.0
            points.append(point)
            path.append(w_new)
            if self.progress:
                self.progress(point.speed)
            w, tangent = w_new, new_tangent
            if (fold_at is not None and since_fold >= RETRACE_AFTER
                    and _distance_to_path(w_new, path[:fold_at]) < RETRACE_TOL):
                fold = next(f for f in reversed(specials) if f.kind == "fold")
                points, specials = points[:fold_at], specials[:specials_at]
                message = (f"turned back onto its own cycles at the fold at {fold.speed:.3f} "
                           "m/s (a multiplier at +1 there; the other branch through it not "
                           "resolved by the shooting): the retraced cycles dropped")
                break
            if fold_at is not None and since_fold >= RETRACE_AFTER:
                image = self.mirror_image(w_new)
                if image is not None and _distance_to_path(image, path[:fold_at]) < RETRACE_TOL:
                    k = max(i for i, f in enumerate(specials[:specials_at]) if f.kind == "fold")
                    pitchfork = replace(specials[k], kind="pitchfork")
                    points = points[:fold_at]
                    specials = [*specials[:k], pitchfork, *specials[k + 1:specials_at]]
                    message = (f"ran onto the mirror images of its own cycles past "
                               f"{pitchfork.speed:.3f} m/s: a symmetry-breaking pitchfork, "
                               "where this branch's asymmetric cycles and their mirror "
                               "images meet a symmetric cycle (the mirrored cycles dropped)")
                    break
            step = min(self.step_max, step * (1.5 if iterations <= 3 else 0.7))
            if not self.speed_min <= point.speed <= self.speed_max:
                break
            if point.amplitude_y > self.flow.max_amplitude:
                message = f"amplitude beyond {self.flow.max_amplitude:g}"
                break
            if point.amplitude_wheelsets < floor:
                message = (f"near the Hopf point: every wheelset's max|y| below "
                           f"{1e3 * floor:g} mm at {point.speed:.3f} m/s")
                break
        else:
            message = "point budget used"
        return Branch(label, multiple, True, message, tuple(specials), tuple(points))

    def _pack(self, point: CyclePoint) -> np.ndarray:
        return np.concatenate([point.state, [point.period, point.speed]]) / self.scale

    # ----- the lateral mirror -----
    def asymmetry(self, w: np.ndarray) -> float | None:
        """|Phi(u, T/2) - R u| / |u| in scaled units over the mirror's odd coordinates
        (0 on a symmetric cycle); None where the flow has no mirror (``Flow.mirror``).
        """
        sign = getattr(self.flow, "mirror", None)
        if sign is None:
            return None
        u, period, speed = self._unpack(w)
        s = self.scale[:self.n]
        half = self.flow(u, 0.5 * period, speed)
        odd = sign < 0.0
        size = float(np.linalg.norm((u / s)[odd]))
        return float(np.linalg.norm(((half - sign * u) / s)[odd])) / max(size, 1e-300)

    def mirror_image(self, w: np.ndarray) -> np.ndarray | None:
        """The scaled unknowns of the mirror image R Phi(., t) of the cycle at ``w``, at its
        own section (y at its maximum: the branch's phase), or None where the flow has no
        mirror or the cycle is symmetric (its image is itself, half a period on).
        """
        sign = getattr(self.flow, "mirror", None)
        if sign is None or self.asymmetry(w) < SYMMETRIC_TOL:
            return None
        u, period, speed = self._unpack(w)
        orbit = self.flow.orbit(sign * u, period, speed, samples=MIRROR_SAMPLES)
        vy = orbit[:, self.flow.vy]
        cross = np.nonzero((vy[:-1] > 0.0) & (vy[1:] <= 0.0))[0]
        if not cross.size:
            return None
        k = int(cross[0])
        dt = period / MIRROR_SAMPLES * vy[k] / (vy[k] - vy[k + 1])  # to y_dot = 0
        image = self.flow(orbit[k], dt, speed) if dt > 0.0 else orbit[k]
        return np.concatenate([image, [period, speed]]) / self.scale

    def half_period_multipliers(self, w: np.ndarray) -> np.ndarray:
        """Eigenvalues of G = R DPhi(u, T/2) of the symmetric cycle at ``w`` (forward
        differences as :meth:`jacobian`): G^2 is its monodromy; the trivial one is +1.
        """
        return np.linalg.eigvals(self._half_period_map(w))

    def _half_period_map(self, w: np.ndarray) -> np.ndarray:
        sign = self.flow.mirror
        u, period, speed = self._unpack(w)
        s = self.scale[:self.n]
        base = self.flow(u, 0.5 * period, speed)
        g = np.empty((self.n, self.n))
        for j in range(self.n):
            du = u.copy()
            du[j] += FD_STEP * s[j]
            g[:, j] = sign * (self.flow(du, 0.5 * period, speed) - base) / s / FD_STEP
        return g

    def asymmetric_start(self, near: CyclePoint) -> CyclePoint | None:
        """The first cycle of the asymmetric branch born at a pitchfork: the symmetric
        cycle ``near`` it displaced along the eigenvector of G's eigenvalue nearest -1 by
        ASYMMETRIC_OFFSET of its size (scaled), solved with that displacement held and the
        speed free; its tangent away from the symmetric cycle. None if nothing converged
        or what did is symmetric (the corrector fell back onto the symmetric cycle).
        """
        w = self._pack(near)
        offset = ASYMMETRIC_OFFSET * float(np.linalg.norm(w[:self.n]))
        solved = self._displaced(w, w, self._half_period_map(w), offset)
        if solved is None or self.asymmetry(solved[0]) < SYMMETRIC_TOL:
            return None
        w2, jac, row = solved
        return self._point(w2, jac, self._tangent(jac, row))

    def _displaced(self, w: np.ndarray, start: np.ndarray, matrix: np.ndarray,
                   offset: float) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """A new branch's first cycle: ``start`` (``w``'s unknowns, its period perhaps
        changed) moved ``offset`` (scaled) along the real eigenvector of ``matrix``'s
        eigenvalue nearest -1, solved with that displacement from ``w`` held: (unknowns,
        Jacobian, the held direction's row) or None.
        """
        values, vectors = np.linalg.eig(matrix)
        direction = np.real(vectors[:, int(np.argmin(np.abs(values + 1.0)))])
        direction /= np.linalg.norm(direction)
        row = np.zeros(self.n + 2)
        row[:self.n] = direction
        start = start.copy()
        start[:self.n] += offset * direction
        target = float(row @ w) + offset
        solved = self._correct(start, lambda v: (float(row @ v) - target, row))
        return None if solved is None else (solved[0], solved[1], row)

    def _branch_kind(self, point: CyclePoint) -> str:
        """"pitchfork" for a branch point on a symmetric cycle whose critical multiplier of
        the half-period map is -1 (the symmetry breaks), else "branch_point".
        """
        w = self._pack(point)
        asym = self.asymmetry(w)
        if asym is None or asym >= SYMMETRIC_TOL:
            return "branch_point"
        values = self.half_period_multipliers(w)
        values = np.delete(values, int(np.argmin(np.abs(values - 1.0))))  # the trivial one
        minus, plus = np.min(np.abs(values + 1.0)), np.min(np.abs(values - 1.0))
        return "pitchfork" if minus < plus else "branch_point"

    # ----- special points -----
    def _tests(self, point: CyclePoint) -> dict[str, float]:
        """Test functions whose sign changes mark the special points."""
        mult = point.multipliers
        real = mult[np.abs(mult.imag) < 1e-7].real
        pairs = mult[mult.imag > 1e-7]
        return {
            "fold": float(point.tangent[self.n + 1]),
            "period_doubling": float(np.min(real + 1.0)) if real.size else 1.0,
            "torus": float(np.max(np.abs(pairs)) - 1.0) if pairs.size else -1.0,
            # det(M - I) over the non-trivial multipliers: changes sign where a real one
            # passes +1, at a fold and at a branch point (the branch goes on: a symmetric
            # cycle losing its symmetry, a pitchfork of cycles)
            "branch_point": float(np.prod(mult - 1.0).real),
            "flange_onset": point.amplitude_y - self.flow.delta,
        }

    def _specials_between(self, a: CyclePoint, b: CyclePoint, w_a: np.ndarray,
                          tangent_a: np.ndarray) -> list[SpecialPoint]:
        found = []
        ta, tb = self._tests(a), self._tests(b)
        arc = float(np.linalg.norm(self._pack(b) - w_a))
        for kind in ta:
            if kind in STABILITY_TESTS and not (a.resolved and b.resolved):
                continue  # the multipliers there cannot tell (CyclePoint.resolved)
            if kind == "branch_point" and (ta["fold"] * tb["fold"] < 0.0 or min(
                    abs(ta["fold"]), abs(tb["fold"])) < BRANCH_MIN_SLOPE):
                continue  # a multiplier through +1 at a fold is the fold's; on a branch
                #           standing (nearly) still in V (linear creep on the cone, every
                #           cycle's multiplier at 1) the sign change is noise
            if ta[kind] * tb[kind] < 0.0:
                found.append(self._locate(kind, w_a, tangent_a, arc, ta[kind], tb[kind], b,
                                          (a.stable and a.loaded) or (b.stable and b.loaded)))
        return found

    def _locate(self, kind: str, w_a: np.ndarray, tangent: np.ndarray, arc: float,
                fa: float, fb: float, b: CyclePoint, beside_stable: bool) -> SpecialPoint:
        """Secant (regula falsi) on the arclength from ``w_a`` to the point ``b`` for the
        test function ``kind`` (values ``fa``, ``fb`` at the ends).
        """
        lo, hi, f_lo, f_hi = 0.0, arc, fa, fb
        best = b
        for _ in range(20):
            s = lo - f_lo * (hi - lo) / (f_hi - f_lo) if f_hi != f_lo else 0.5 * (lo + hi)
            s = min(max(s, lo + 0.05 * (hi - lo)), hi - 0.05 * (hi - lo))
            predicted = w_a + s * tangent
            solved = self._correct(predicted, lambda v, t=tangent, p=predicted: (
                float(t @ (v - p)), t))
            if solved is None:
                break
            w, jac, _ = solved
            point = self._point(w, jac, self._tangent(jac, tangent))
            value = self._tests(point)[kind]
            best = point
            if value * f_lo > 0:
                lo, f_lo = s, value
            else:
                hi, f_hi = s, value
            if abs(self._unpack(w_a + hi * tangent)[2] - self._unpack(w_a + lo * tangent)[2]) \
                    < LOCATE_TOL:
                break
        if kind == "branch_point":
            kind = self._branch_kind(best)
        return SpecialPoint(kind, best.speed, best.period, best.amplitude_y, beside_stable)

    def period_two_start(self, near: CyclePoint) -> CyclePoint | None:
        """The first cycle of the period-2 branch born at a period doubling: the period-1
        cycle ``near`` it displaced along the eigenvector of the multiplier -1.
        """
        w = self._pack(near)
        _, jac = self.jacobian(w)
        start = w.copy()
        start[self.n] *= 2.0
        solved = self._displaced(w, start, jac[:self.n, :self.n] + np.eye(self.n),
                                 0.2)  # scaled units along the eigenvector
        if solved is None:
            return None
        w2, jac2, row = solved
        if abs(self._unpack(w2)[1] / 2 - near.period) > 0.5 * near.period:
            return None
        return self._point(w2, jac2, self._tangent(jac2, row))


def _distance_to_path(w: np.ndarray, path: Sequence[np.ndarray]) -> float:
    """Distance from ``w`` to the polyline through ``path`` (scaled units)."""
    best = math.inf
    for a, b in zip(path[:-1], path[1:]):
        d = b - a
        t = min(max(float((w - a) @ d / (d @ d)), 0.0), 1.0) if d @ d > 0 else 0.0
        best = min(best, float(np.linalg.norm(w - a - t * d)))
    if len(path) == 1:
        best = float(np.linalg.norm(w - path[0]))
    return best


def continue_case(config: Config, speed_min: float, speed_max: float,
                  period_two: bool = True, step_max: float = 0.5,
                  progress: Callable[[float], None] | None = None,
                  found: HopfSearch | None = None, from_runs: Sequence = (),
                  travelled: Callable[[float], None] | None = None,
                  hopf_branch: bool = True, asymmetric: bool = True,
                  done: Callable[[list[Branch]], None] | None = None) -> list[Branch]:
    """The hunting branch from the Hopf point (and period-2 branches born on it), then the
    branches through the cycles runs settle on at the speeds ``from_runs`` (each a speed,
    or (speed, "leading" | "trailing"): a car with one bogie hunting; :func:`from_run`).

    :param progress: called with the speed of each new point of the Hopf point's branches
    :param found: the model's own Hopf point (``hopf_speed(config, own_law=True)``) if the
        caller has it
    :param travelled: called with the speed travelled (|dV|) at each new point of the
        branches from runs, which go down and up
    :param hopf_branch: False: the branches from runs only (the Hopf point's speed is still
        found and reported; its branch is a first branch with no points that says so)
    :param asymmetric: follow the asymmetric branch from each pitchfork found on a
        symmetric cycle (:func:`asymmetric_branches`)
    :param done: called with the branches followed so far as each one ends (a caller's
        partial result: a stopped run keeps them)
    """
    finished: list[Branch] = []

    def partial(group: list[Branch]) -> None:  # the branches of the group under way
        if done:
            done(finished + group)

    found = found or hopf_speed(config, own_law=True)  # the followed model's own Hopf point
    if found.speed is None:  # a result (no hunting in the scan), not a failure
        main = [Branch("period 1", 1, True, f"no Hopf point: {found.message}", (), ())]
    elif not hopf_branch:
        hopf = SpecialPoint("hopf", found.speed, 1.0 / found.frequency, 0.0)
        main = [Branch("period 1", 1, True, f"the Hopf point ({found.speed:.2f} m/s): its "
                       "branch not followed (asked)", (hopf,), ())]
    elif found.speed > speed_max:
        main = [Branch("period 1", 1, True, f"the Hopf point ({found.speed:.2f} m/s) is "
                       f"above the speed range's end ({speed_max:g} m/s)", (), ())]
    else:
        main = _from_hopf(config, found.speed, speed_min, speed_max, period_two, step_max,
                          progress, asymmetric, partial)
    finished += main
    partial([])
    for speed, hunting in map(run_start, from_runs):
        finished += from_run(config, speed, speed_min, speed_max, step_max, travelled,
                             hunting, asymmetric, partial)
    return finished


def run_start(start: float | tuple[float, str]) -> tuple[float, str]:
    """A ``from_runs`` entry as (speed, which bogies hunt): a speed alone is ("all")."""
    return (float(start), "all") if isinstance(start, (int, float)) else (
        float(start[0]), str(start[1]))


def from_run(config: Config, speed: float, speed_min: float, speed_max: float,
             step_max: float = 0.5, travelled: Callable[[float], None] | None = None,
             hunting: str = "all", asymmetric: bool = True,
             done: Callable[[list[Branch]], None] | None = None) -> list[Branch]:
    """The branch through the cycle a run settles on at ``speed`` (from the large
    disturbance at ``speed_max``, brought down; ``hunting``: which bogies of a car hunt,
    :meth:`Continuation.start_from_run`), followed down in speed and up (two branches:
    "run at V m/s, down" and "..., up", "run at V m/s, leading bogie hunting, down" ...;
    one branch with no points and the reason if no cycle was found there), and the
    asymmetric branches from their pitchforks (``asymmetric``); ``done`` is called with
    the branches so far as each one ends.
    """
    done = done or (lambda branches: None)
    label = f"run at {speed:g} m/s" + ("" if hunting == "all" else f", {hunting} bogie "
                                         "hunting")
    if not speed_min <= speed <= speed_max:
        raise ParameterError(f"from_runs: {speed:g} m/s is outside the speed range "
                             f"{speed_min:g}-{speed_max:g} m/s")
    last = [speed]

    def moved(v: float) -> None:
        if travelled:
            travelled(abs(v - last[0]))
        last[0] = v
    cont = Continuation(config, speed_min, speed_max, step_max=step_max, progress=moved)
    first, why, at_rest = cont.start_from_run(speed, speed_max, hunting)
    if first is None:  # at rest: a result (no cycle to follow); else a failure
        return [Branch(label, 1, at_rest, why, (), ())]
    out: list[Branch] = []
    for sign, way in ((-1.0, "down"), (1.0, "up")):
        last[0] = speed
        branch = cont.follow(replace(first, tangent=sign * first.tangent), f"{label}, {way}",
                             floor=START_AMPLITUDE)
        done([*out, branch])
        out += (asymmetric_branches(cont, branch, START_AMPLITUDE,
                                    lambda b, now=list(out): done(now + b))
                if asymmetric else [branch])
    return out


def _from_hopf(config: Config, hopf_speed_: float, speed_min: float, speed_max: float,
               period_two: bool, step_max: float,
               progress: Callable[[float], None] | None, asymmetric: bool = True,
               done: Callable[[list[Branch]], None] | None = None) -> list[Branch]:
    """The branch from the Hopf point at ``hopf_speed_``, the period-2 branches and (with
    ``asymmetric``) the asymmetric ones born on it; ``done`` called with the branches so
    far as each ends.
    """
    done = done or (lambda branches: None)
    # the branch is followed from the Hopf point even if it lies below the range
    cont = Continuation(config, min(speed_min, hopf_speed_ - 1.0), speed_max,
                        step_max=step_max, progress=progress)
    started = cont.start_at_hopf(hopf_speed_)
    if started is None:
        return [Branch("period 1", 1, False, "no first cycle converged beside the Hopf "
                       f"point at {hopf_speed_:.2f} m/s", (), ())]
    first, hopf = started
    main = cont.follow(first, "period 1")
    main = replace(main, specials=(hopf, *main.specials))
    done([main])
    branches: list[Branch] = []
    if period_two:
        for special in [s for s in main.specials if s.kind == "period_doubling"]:
            near = min(main.points, key=lambda p: abs(p.speed - special.speed))
            start = cont.period_two_start(near)
            if start is None:
                main = replace(main, message=main.message + "; no period-2 branch found at "
                               f"{special.speed:.2f} m/s")
                continue
            branches.append(cont.follow(start, f"period 2 from {special.speed:.2f} m/s", 2))
            done([main, *branches])
    if asymmetric:
        main, *born = asymmetric_branches(cont, main, 0.0,
                                          lambda b: done([*b[:1], *branches, *b[1:]]))
        branches += born
    return [main, *branches]


def asymmetric_branches(cont: Continuation, branch: Branch, floor: float = 0.0,
                        done: Callable[[list[Branch]], None] | None = None) -> list[Branch]:
    """``branch`` and the asymmetric branches born at its pitchforks: at each pitchfork
    found on a symmetric cycle of it (not one where an asymmetric branch met its mirror
    images), the branch started by :meth:`Continuation.asymmetric_start` from the nearest
    point and followed away from the symmetric one ("asymmetric from V m/s"); where none
    converged, ``branch``'s message says so. ``done`` is called with the list so far as
    each asymmetric branch ends.
    """
    out: list[Branch] = []
    for special in [s for s in branch.specials if s.kind == "pitchfork"]:
        near = min(branch.points, key=lambda p: abs(p.speed - special.speed))
        asym = cont.asymmetry(cont._pack(near))
        if asym is None or asym >= SYMMETRIC_TOL:
            continue  # met from the asymmetric side
        start = cont.asymmetric_start(near)
        if start is None:
            branch = replace(branch, message=branch.message + "; no asymmetric branch "
                             f"found at {special.speed:.2f} m/s")
            continue
        out.append(cont.follow(start, f"asymmetric from {special.speed:.2f} m/s",
                               floor=floor))
        if done:
            done([branch, *out])
    return [branch, *out]


def summarise(branches: Sequence[Branch]) -> dict:
    """The speeds a user asks for first, from the followed branches (ContinuationCase's
    fields).

    The nonlinear critical speed is the lowest speed at which a stable cycle was found
    (of the cycles whose stability the monodromy can tell, CyclePoint.resolved, and that
    keep both wheels loaded, CyclePoint.loaded; the others are counted, with the range of
    their speeds):
    the Hopf speed when the branch leaves it stable towards higher speeds
    (supercritical), else the fold where an unstable branch turns stable. None when the
    branch leaves the speed range below its Hopf point unstable: a stable cycle may then
    exist below the range (S1002/60E1's 3dof below 15 m/s), and the lowest one found in
    the range would overstate the speed; None too when the branch stops (corrector
    failed, point budget) below its Hopf point unstable without having been stable below
    it (S1002/60E1 3dof at gauge 1438 mm: supercritical, a fold 0.24 m/s above the Hopf
    point, then unstable down to 66 m/s where it stalled: "82.30" would have been its
    Hopf speed).
    """
    main = branches[0]
    hopf = next((s for s in main.specials if s.kind == "hopf"), None)
    hopf_type = None
    if hopf is not None and main.points:
        first = main.points[0]
        hopf_type = ("supercritical" if first.speed >= hopf.speed and first.stable else
                     "subcritical" if first.speed < hopf.speed and not first.stable else
                     "degenerate")
    candidates = [p.speed for b in branches for p in b.points
                  if p.stable and p.resolved and p.loaded]
    candidates += [s.speed for b in branches for s in b.specials
                   if s.kind == "fold" and s.beside_stable]
    if hopf_type == "supercritical":
        candidates.append(hopf.speed)
    last = main.points[-1] if main.points else None
    if (last is not None and hopf is not None and not last.stable
            and last.speed < hopf.speed and (
                main.message == "speed range left"
                or not any(p.stable and p.speed < hopf.speed for p in main.points))):
        candidates = []  # ended below unstable: lower than any found (docstring)

    def speeds(kind: str) -> tuple[float, ...]:
        found: list[SpecialPoint] = []  # a point found on two branches (a fold of the
        for s in (s for b in branches for s in b.specials if s.kind == kind):  # Hopf
            if not any(abs(s.speed - f.speed) < 5 * LOCATE_TOL  # point's branch met again
                       and abs(s.amplitude_y - f.amplitude_y) < 1e-5 for f in found):
                found.append(s)  # from a run) is listed once
        return tuple(round(s.speed, 4) for s in found)
    flange = speeds("flange_onset")
    unresolved = [p.speed for b in branches for p in b.points if not p.resolved]
    lifts = [p.speed for b in branches for p in b.points if not p.loaded]
    return {
        "hopf_speed": None if hopf is None else round(hopf.speed, 4),
        "hopf_type": hopf_type,
        "nonlinear_critical_speed": round(min(candidates), 4) if candidates else None,
        "flange_onset_speed": flange[0] if flange else None,
        "fold_speeds": speeds("fold"),
        "period_doubling_speeds": speeds("period_doubling"),
        "torus_speeds": speeds("torus"),
        "branch_point_speeds": speeds("branch_point"),
        "pitchfork_speeds": speeds("pitchfork"),
        "unresolved_points": len(unresolved),
        "unresolved_speeds": ((round(min(unresolved), 4), round(max(unresolved), 4))
                              if unresolved else ()),
        "wheel_lift_points": len(lifts),
        "wheel_lift_speeds": ((round(min(lifts), 4), round(max(lifts), 4)) if lifts else ()),
    }


def run_continuation(flat: dict, model: str, contact: str, axle_load: float,
                     speed_min: float, speed_max: float, period_two: bool = True,
                     progress: Callable[[float], None] | None = None,
                     from_runs: Sequence = (),
                     travelled: Callable[[float], None] | None = None,
                     hopf_branch: bool = True, asymmetric: bool = True,
                     partial: Callable[[ContinuationCase], None] | None = None
                     ) -> ContinuationCase:
    """One case on plain arguments (for local processes or Dask, like the sweep's
    points), on the seed's perfect track (``progress``, ``from_runs``, ``travelled``,
    ``hopf_branch``, ``asymmetric``: as :func:`continue_case`'s); ``partial`` is called
    with the case as far as it got each time a branch ends.
    """
    config = from_flat({**flat, "model": model, "contact": contact, "axle_load": axle_load,
                        "track_irregularity": "none"})
    own = hopf_speed(config, own_law=True)
    # what `critical-speed` reports (the linear law's linearisation, MODEL.md 11)
    linear = own if config.creep.creep_law == "linear" else hopf_speed(config)

    def case(branches: list[Branch]) -> ContinuationCase:
        return ContinuationCase(model, contact, axle_load, config.creep.creep_law,
                                config.creep.friction_coefficient, speed_min, speed_max,
                                config.operating.time_step, linear.speed,
                                **summarise(branches), branches=tuple(branches))
    branches = continue_case(config, speed_min, speed_max, period_two, progress=progress,
                             found=own, from_runs=from_runs, travelled=travelled,
                             hopf_branch=hopf_branch, asymmetric=asymmetric,
                             done=(lambda b: partial(case(b))) if partial else None)
    return case(branches)


def continuation_cases(cases: Sequence[tuple[str, str, float]], config: Config,
                       speed_min: float, speed_max: float, jobs: int = 1,
                       scheduler: str | None = None, period_two: bool = True,
                       progress: Callable[[float, float], None] | None = None,
                       from_runs: Sequence = (), hopf_branch: bool = True,
                       asymmetric: bool = True,
                       partial: Callable[[list[ContinuationCase]], None] | None = None
                       ) -> list[ContinuationCase]:
    """Every (model, contact, axle load) case, serially (``progress(advance, total)`` called
    with the speed advanced along each branch, total the speed range times the cases and
    the branches: the Hopf point's, and one for each of ``from_runs``, whose speed travelled
    down and up counts up to one range), on ``jobs`` processes or on a Dask scheduler (one
    case's worth as each case ends); results in case order. ``partial`` (serially only)
    is called with the cases so far, the last one as far as it got, each time a branch
    ends: what a stopped run keeps.
    """
    flat = to_flat(config)
    span = speed_max - speed_min
    per_case = span * (int(hopf_branch) + len(from_runs))
    total = per_case * len(cases)
    if jobs <= 1 and not scheduler:
        results = []
        for case in cases:
            reached, went = [speed_min], [0.0]

            def advance(speed: float, reached=reached) -> None:
                if progress and speed > reached[0]:
                    progress(min(speed, speed_max) - reached[0], total)
                    reached[0] = min(speed, speed_max)

            def travel(dv: float, went=went) -> None:
                step = min(dv, span * len(from_runs) - went[0])
                if progress and step > 0.0:
                    progress(step, total)
                    went[0] += step
            results.append(run_continuation(
                flat, *case, speed_min, speed_max, period_two, advance, tuple(from_runs),
                travel, hopf_branch, asymmetric,
                (lambda c, done=list(results): partial([*done, c])) if partial else None))
            if progress:
                progress(per_case - (reached[0] - speed_min) * hopf_branch - went[0], total)
        return results
    tasks = [(run_continuation, (flat, *case, speed_min, speed_max, period_two, None,
                                 tuple(from_runs), None, hopf_branch, asymmetric))
             for case in cases]
    return run_tasks(tasks, jobs, scheduler,
                     (lambda n: progress(n * per_case, total)) if progress else None)
