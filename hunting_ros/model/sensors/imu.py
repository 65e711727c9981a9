"""
The IMU model: what an accelerometer and a gyroscope on a body measure, with the noise of a
real sensor (docs/MODEL.md section 13). One model for every body that carries one (the
wheelset's axle box, the bogie frame above each wheelset).

Per axis, at each sample k (period dt = 1 / ``imu_rate``), the measurement of a true value
u_k is, as Gazebo's SDF noise model composes it:

    m_k = u_k + c + b_k + w_k

- w_k: white noise, normal with standard deviation sigma_w = N sqrt(imu_rate), N the noise
  density (``*_noise_density``): its Allan deviation is N / sqrt(tau);
- c: the turn-on bias, drawn once per run from N(``*_bias``, ``*_bias_stddev``^2);
- b_k: the bias drift (``*_bias_instability``, sigma_b), a first-order Gauss-Markov process
  b_{k+1} = phi b_k + sigma_b sqrt(1 - phi^2) e_k, phi = exp(-dt / T_c), started from its
  stationary law (standard deviation sigma_b, correlation exp(-lag / T_c)), or a random
  walk b_{k+1} = b_k + sigma_b sqrt(dt) e_k from 0 (standard deviation sigma_b sqrt(t)).

The output at sample k is the measurement of sample k - d, d = round(``imu_delay`` /
dt) (the first measurement until d samples exist). Every draw comes from one generator
seeded by ``imu_seed`` and the sensor's index, in a fixed order, so a run and its
re-simulation measure the same numbers. The true values are the caller's: the specific
force (acceleration minus gravity, m/s^2) and the angular velocity (rad/s) in the sensor's
axes, REP 145's conventions (an IMU at rest reads +9.81 m/s^2 upwards).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from ..config.params import ParameterError

AXES = 3  # x, y, z of the sensor frame
DRAWN_SAMPLES = 256  # samples' worth of normals drawn from the generator at a time


@dataclass(frozen=True)
class Channel:
    """The noise of one kind of measurement (accelerometer or gyroscope), every axis alike."""

    noise_density: float  # N [unit / sqrt(Hz)]
    bias: float  # turn-on bias mean [unit]
    bias_stddev: float  # its spread [unit]
    bias_instability: float  # sigma_b [unit] (random walk: [unit / sqrt(s)])


@dataclass(frozen=True)
class ImuSpec:
    """An IMU's rate, delay, bias model and the noise of its two channels."""

    rate: float  # [Hz]
    delay: float  # [s]
    seed: int
    bias_model: str  # gauss_markov | random_walk
    correlation_time: float  # [s] (Gauss-Markov)
    accel: Channel
    gyro: Channel

    @classmethod
    def of(cls, config) -> ImuSpec:
        """The IMU of ``config``'s ``sensors`` section."""
        s = config.sensors
        return cls(s.imu_rate, s.imu_delay, s.imu_seed, s.imu_bias_model,
                   s.imu_bias_correlation_time,
                   Channel(s.accel_noise_density, s.accel_bias, s.accel_bias_stddev,
                           s.accel_bias_instability),
                   Channel(s.gyro_noise_density, s.gyro_bias, s.gyro_bias_stddev,
                           s.gyro_bias_instability))

    @property
    def period(self) -> float:
        """Sample period [s]."""
        return 1.0 / self.rate

    @property
    def delay_samples(self) -> int:
        """The delay in whole samples."""
        return int(round(self.delay * self.rate))

    def noiseless(self) -> ImuSpec:
        """The same sensor without noise, bias or drift (its output is the truth, late by
        its delay).
        """
        zero = Channel(0.0, 0.0, 0.0, 0.0)
        return ImuSpec(self.rate, self.delay, self.seed, self.bias_model,
                       self.correlation_time, zero, zero)


@dataclass(frozen=True)
class ImuSample:
    """One output of an IMU: its time and what it reads."""

    time: float  # [s] of the measured instant's sample (the output is ``delay`` later)
    linear_acceleration: tuple[float, float, float]  # specific force [m/s^2]
    angular_velocity: tuple[float, float, float]  # [rad/s]
    # the vehicle's speed at the measured instant [m/s] (the tachometer a test engineer
    # logs beside it; not in the Imu message): the frame criterion's distance
    speed: float = math.nan


class Imu:
    """One sensor: feed it the true values at each of its samples (:meth:`measure`).

    :param spec: the sensor
    :param index: which sensor of the vehicle (0, 1, ...): its own draws from the seed
    """

    def __init__(self, spec: ImuSpec, index: int = 0) -> None:
        if spec.bias_model not in ("gauss_markov", "random_walk"):
            raise ParameterError(f"`imu_bias_model` must be gauss_markov or random_walk, "
                                 f"got {spec.bias_model!r}")
        self.spec, self.index = spec, index
        self._rng = np.random.Generator(np.random.PCG64([spec.seed, index]))
        dt = spec.period
        self._white = np.array([spec.accel.noise_density] * AXES
                               + [spec.gyro.noise_density] * AXES) * math.sqrt(spec.rate)
        sigma_b = np.array([spec.accel.bias_instability] * AXES
                           + [spec.gyro.bias_instability] * AXES)
        if spec.bias_model == "gauss_markov":
            self._phi = math.exp(-dt / spec.correlation_time)
            drive = sigma_b * math.sqrt(1.0 - self._phi ** 2)
            drift = sigma_b * self._rng.standard_normal(2 * AXES)  # stationary
        else:
            self._phi = 1.0
            drive = sigma_b * math.sqrt(dt)
            drift = np.zeros(2 * AXES)
        mean = np.array([spec.accel.bias] * AXES + [spec.gyro.bias] * AXES)
        spread = np.array([spec.accel.bias_stddev] * AXES + [spec.gyro.bias_stddev] * AXES)
        self.turn_on = mean + spread * self._rng.standard_normal(2 * AXES)
        # per sample in plain floats (a live node samples five of these at 200 Hz): the
        # same operations in the same order as on arrays, so the same values
        self._drift, self._drive = drift.tolist(), drive.tolist()
        self._white_l, self._turn_on_l = self._white.tolist(), self.turn_on.tolist()
        # the draws of the next samples, taken from the generator a block at a time: a
        # Generator's normals come in the same sequence whatever the sizes asked for, so
        # each sample gets exactly the 2 x 6 it got drawn one sample at a time (white
        # noise, then the drift's drive)
        self._draws: list[list[float]] = []
        self._next = 0
        self._queue: deque[ImuSample] = deque()
        self.samples = 0

    @property
    def bias(self) -> np.ndarray:
        """The bias now, turn-on plus drift, accelerometer axes then gyroscope axes."""
        return self.turn_on + np.array(self._drift)

    def measure(self, specific_force, angular_velocity, speed: float = math.nan
                ) -> ImuSample:
        """The sensor's next sample of these true values (3 each, sensor axes), and its
        output now: the measurement of ``delay_samples`` samples ago (``speed`` is kept
        with the sample it was measured with).
        """
        if self._next == len(self._draws):
            self._draws = self._rng.standard_normal((DRAWN_SAMPLES, 4 * AXES)).tolist()
            self._next = 0
        draws = self._draws[self._next]
        self._next += 1
        truth = [float(v) for v in specific_force] + [float(v) for v in angular_velocity]
        drift = self._drift
        value = [t + b + d + w * n for t, b, d, w, n in
                 zip(truth, self._turn_on_l, drift, self._white_l, draws)]
        phi = self._phi
        self._drift = [phi * d + g * n for d, g, n in
                       zip(drift, self._drive, draws[2 * AXES:])]
        sample = ImuSample(self.samples * self.spec.period, tuple(value[:AXES]),
                           tuple(value[AXES:]), float(speed))
        self.samples += 1
        self._queue.append(sample)
        while len(self._queue) > self.spec.delay_samples + 1:
            self._queue.popleft()
        return self._queue[0]


def allan_deviation(values: np.ndarray, rate: float, tau: float) -> float:
    """The (non-overlapping) Allan deviation of samples ``values`` taken at ``rate`` [Hz]
    at the averaging time ``tau`` [s]: sqrt(mean((ybar_{j+1} - ybar_j)^2) / 2) of the
    means ybar over consecutive clusters of tau.
    """
    m = int(round(tau * rate))
    clusters = len(values) // m
    if m < 1 or clusters < 3:
        raise ValueError(f"an Allan deviation at {tau:g} s needs at least 3 clusters")
    means = np.asarray(values[:clusters * m], float).reshape(clusters, m).mean(axis=1)
    return float(np.sqrt(0.5 * np.mean(np.diff(means) ** 2)))
