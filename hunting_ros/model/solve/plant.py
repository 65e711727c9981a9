"""
The wheelset as a plant a controller closes a loop on (issue 36): the stepper, its two
actuators (``actuators.py``) and its axle-box IMU (``sensors/imu.py``), stepped together.

Per outer step, the actuators move towards their commands first (their applied values then
act through the step, held: the kernels read them from the packed slots ACT_*), and the
IMU takes a sample at each multiple of its period, of the axle box's exact motion at that
instant (``outputs.axle_box_motion``); on the bogie, so do the frame's two IMUs above the
wheelsets (``outputs.frame_point_motion`` at x = +-b, z = ``frame_imu_height``; sensor
indices 1 and 2 of the seed, so each draws its own noise); on the car, both bogies' frames
carry them (the trailing bogie's: indices 3 and 4). While both actuators are
settled (at their commands, or held at their limits) the steps go in one kernel call up to
the next sample, as a run without actuators does; while either moves, one step per call.
Everything is
deterministic: the same configuration and the same commands at the same steps give the
same run.
"""

from __future__ import annotations

from ..actuators import KINDS, Actuator, ActuatorSpec
from ..config.packed import P
from ..config.params import Config, ParameterError
from ..sensors.imu import Imu, ImuSample, ImuSpec
from ..vehicles.outputs import axle_box_motion, frame_point_motion
from .integrate import Stepper

SLOTS = {"lateral_force": int(P.ACT_LATERAL_FORCE), "yaw_torque": int(P.ACT_YAW_TORQUE)}


class Plant:
    """A :class:`Stepper` with its actuators and its IMU.

    :param config: the wheelset, its actuators (``actuators`` section) and IMU (``sensors``)
    :param stepper: an existing stepper of ``config`` (the node's), or a new one
    """

    def __init__(self, config: Config, stepper: Stepper | None = None) -> None:
        self.config = config
        self.stepper = stepper or Stepper(config)
        dt = self.stepper.dt
        self.actuators = {kind: Actuator(ActuatorSpec.of(config, kind), dt) for kind in KINDS}
        self.imu = Imu(ImuSpec.of(config))
        every = 1.0 / (self.imu.spec.rate * dt)
        self.imu_every = max(1, int(round(every)))
        if abs(self.imu_every - every) > 1e-6 * every:
            raise ParameterError(f"`imu_rate` {self.imu.spec.rate:g} Hz is not a whole number "
                                 f"of time steps of {dt:g} s")
        self.steps = 0  # outer steps since the start (resets keep counting: the IMU does)
        # the bogie frames' IMUs (above the leading, the trailing wheelset; the car: the
        # leading bogie's, then the trailing bogie's) and where they sit: (x, z, bogie)
        self.frame_imus: list[Imu] = []
        bogies = {"bogie": (0,), "car": (0, 1)}.get(config.options.model, ())
        if bogies:
            spec = ImuSpec.of(config)
            b, z = config.bogie.semi_wheelbase, config.sensors.frame_imu_height
            self._frame_at = tuple((x, z, bogie) for bogie in bogies for x in (b, -b))
            self.frame_imus = [Imu(spec, 1 + i) for i in range(len(self._frame_at))]
        self.frame_samples: list[tuple[ImuSample, ...]] = []  # outputs not yet taken
        self.last_sample: ImuSample = self._sample()  # the IMU's first, at step 0

    def command(self, kind: str, value: float) -> float:
        """Hold ``value`` as the command of actuator ``kind``; returns it."""
        if kind not in self.actuators:
            raise ParameterError(f"no actuator `{kind}` (one of {', '.join(KINDS)})")
        return self.actuators[kind].set_command(value)

    @property
    def applied(self) -> dict[str, float]:
        """What each actuator applies now."""
        return {kind: a.applied for kind, a in self.actuators.items()}

    @property
    def limited(self) -> dict[str, str]:
        """Which limit held each actuator at its last step ("" none)."""
        return {kind: a.limited for kind, a in self.actuators.items()}

    def _settled(self) -> bool:
        """Both actuators at their commands (or held at their limits) and in the slots."""
        p = self.stepper.p
        return all(a.settled and p[SLOTS[kind]] == a.applied
                   for kind, a in self.actuators.items())

    def advance(self, n_steps: int) -> tuple[bool, list[ImuSample]]:
        """Take ``n_steps`` outer steps; (all finite, the IMU's outputs meanwhile)."""
        samples = []
        stepper, p = self.stepper, self.stepper.p
        left = n_steps
        while left > 0:
            if self._settled():
                n = min(left, self.imu_every - self.steps % self.imu_every)
            else:
                n = 1
                for kind, actuator in self.actuators.items():
                    p[SLOTS[kind]] = actuator.step()
            if not stepper.advance(n):
                return False, samples
            self.steps += n
            left -= n
            if self.steps % self.imu_every == 0:
                self.last_sample = self._sample()
                samples.append(self.last_sample)
        return True, samples

    def _sample(self) -> ImuSample:
        """The IMU's sample of the motion now (its output, delayed as it is); the frame
        IMUs' outputs go to :attr:`frame_samples`.
        """
        s = self.stepper
        speed = s.speed
        force, rate = axle_box_motion(s.p, s.state, s.work[0], s.out)
        if self.frame_imus:
            self.frame_samples.append(tuple(
                imu.measure(*frame_point_motion(s.p, s.out, x, z, bogie), speed)
                for imu, (x, z, bogie) in zip(self.frame_imus, self._frame_at)))
        return self.imu.measure(force, rate, speed)

    def take_frame_samples(self) -> list[tuple[ImuSample, ...]]:
        """The frame IMUs' outputs since the last call, oldest first: each a tuple of the
        IMUs in :attr:`frame_imus`' order (leading, trailing; on the car then the trailing
        bogie's leading, trailing).
        """
        taken, self.frame_samples = self.frame_samples, []
        return taken

    def reset(self) -> None:
        """The wheelset back to its initial state, the actuators to rest (the IMU goes on,
        as a sensor on a vehicle does).
        """
        self.stepper.reset()
        for kind, actuator in self.actuators.items():
            actuator.reset()
            self.stepper.p[SLOTS[kind]] = 0.0
