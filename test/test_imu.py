"""The IMU model (model/sensors/imu.py): its measured statistics equal its parameters within
their sampling error, without noise it reads the truth, its delay and seeds behave.
"""

import dataclasses
import math

import numpy as np
import pytest

from hunting_ros.model import load_config
from hunting_ros.model.config.params import ParameterError
from hunting_ros.model.sensors.imu import Channel, Imu, ImuSpec, allan_deviation

QUIET = Channel(0.0, 0.0, 0.0, 0.0)


def _spec(accel=QUIET, gyro=QUIET, rate=100.0, **changes) -> ImuSpec:
    base = ImuSpec(rate, 0.0, 7, "gauss_markov", 100.0, accel, gyro)
    return dataclasses.replace(base, **changes)


def _run(spec: ImuSpec, n: int, index: int = 0, truth=None) -> np.ndarray:
    """(n, 6) outputs for a truth of zeros (or ``truth(k)`` -> (force, rate))."""
    imu = Imu(spec, index)
    out = np.empty((n, 6))
    for k in range(n):
        force, rate = truth(k) if truth else ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        sample = imu.measure(force, rate)
        out[k] = sample.linear_acceleration + sample.angular_velocity
    return out


def test_the_shipped_sensor_is_an_industrial_mems_imu():
    """The config's IMU: 200 Hz, no delay, Gauss-Markov drift over 100 s, the noise densities
    and bias instabilities of an industrial MEMS IMU (ADIS16470-class datasheet values).
    """
    spec = ImuSpec.of(load_config())
    assert (spec.rate, spec.delay, spec.bias_model, spec.correlation_time) == (
        200.0, 0.0, "gauss_markov", 100.0)
    assert spec.accel.noise_density == 2.3e-4 and spec.gyro.noise_density == 1.4e-4
    assert spec.accel.bias_instability == 1.3e-4 and spec.gyro.bias_instability == 3.9e-5


def test_without_noise_it_reads_the_truth():
    """A noiseless IMU's output is its input, to the bit (nothing is added but zeros)."""
    spec = ImuSpec.of(load_config()).noiseless()

    def truth(k):
        return ((math.sin(k), -0.5 * k, 9.81), (1e-3 * k, 0.0, math.cos(k)))
    got = _run(spec, 50, truth=truth)
    want = np.array([truth(k)[0] + truth(k)[1] for k in range(50)])
    assert np.array_equal(got, want)


def test_white_noise_has_the_density_it_is_given():
    """White noise only, N = 2e-3 (unit/sqrt(Hz)) at 100 Hz, 200 000 samples: mean 0 within
    5 standard errors, standard deviation N sqrt(rate) within 2 %, Allan deviation N /
    sqrt(tau) at tau = 0.1 s and 1 s within 10 % (the 1 s figure rests on 2000 clusters:
    its relative error is about 1.6 %), every axis.
    """
    density = 2e-3
    spec = _spec(Channel(density, 0.0, 0.0, 0.0), Channel(density, 0.0, 0.0, 0.0))
    out = _run(spec, 200_000)
    sigma = density * math.sqrt(spec.rate)
    for axis in range(6):
        values = out[:, axis]
        assert abs(values.mean()) < 5 * sigma / math.sqrt(len(values))
        assert values.std() == pytest.approx(sigma, rel=0.02)
        for tau in (0.1, 1.0):
            assert allan_deviation(values, spec.rate, tau) == pytest.approx(
                density / math.sqrt(tau), rel=0.10), (axis, tau)


def test_gauss_markov_drift_has_its_deviation_and_correlation():
    """The drift alone (sigma_b 1e-3, T_c 1 s) over 4000 s at 50 Hz: standard deviation
    sigma_b within 10 % (about 2000 independent stretches: 1.6 % expected), the
    correlation at a lag of T_c exp(-1) within 0.05, at 5 T_c under 0.05.
    """
    spec = _spec(Channel(0.0, 0.0, 0.0, 1e-3), QUIET, rate=50.0, correlation_time=1.0)
    out = _run(spec, 200_000)[:, 1]
    assert out.std() == pytest.approx(1e-3, rel=0.10)
    centred = out - out.mean()

    def correlation(lag):
        return float(np.mean(centred[:-lag] * centred[lag:]) / np.mean(centred ** 2))
    assert correlation(50) == pytest.approx(math.exp(-1.0), abs=0.05)
    assert abs(correlation(250)) < 0.05


def test_random_walk_drift_grows_as_the_root_of_time():
    """As a random walk (sigma_b 1e-3 per sqrt(s)), the drift's increments over 1 s have a
    standard deviation of sigma_b, over 4 s twice that (within 5 %: 20 000 and 5000
    increments), and it starts at 0.
    """
    spec = _spec(QUIET, Channel(0.0, 0.0, 0.0, 1e-3), rate=20.0, bias_model="random_walk")
    out = _run(spec, 400_001)[:, 5]
    assert out[0] == 0.0
    for seconds in (1, 4):
        steps = out[::int(20 * seconds)]
        assert np.diff(steps).std() == pytest.approx(1e-3 * math.sqrt(seconds), rel=0.05)


def test_turn_on_bias_is_drawn_once_per_sensor():
    """The turn-on bias is constant along a run and, over 400 sensors (seeds), has the mean
    and spread it is given (within 4 and 15 %: 1200 draws per channel).
    """
    accel = Channel(0.0, 0.05, 0.02, 0.0)
    spec = _spec(accel, QUIET)
    run = _run(spec, 100)
    assert np.all(run[:, :3] == run[0, :3]) and np.all(run[:, 3:] == 0.0)
    draws = np.array([Imu(dataclasses.replace(spec, seed=s)).turn_on[:3] for s in range(400)])
    assert draws.mean() == pytest.approx(0.05, rel=0.04)
    assert draws.std() == pytest.approx(0.02, rel=0.15)


def test_the_delay_is_whole_samples_and_the_seed_repeats():
    """A delay of 0.03 s at 100 Hz outputs sample k - 3 (the first until three exist); the
    same seed and sensor index give the same measurements, another index or seed other
    ones.
    """
    spec = _spec(rate=100.0, delay=0.031)
    assert spec.delay_samples == 3

    def truth(k):
        return ((float(k), 0.0, 0.0), (0.0, 0.0, 0.0))
    got = _run(spec, 10, truth=truth)[:, 0]
    assert list(got) == [0, 0, 0, 0, 1, 2, 3, 4, 5, 6]
    noisy = ImuSpec.of(load_config())
    assert np.array_equal(_run(noisy, 300), _run(noisy, 300))
    assert not np.array_equal(_run(noisy, 300), _run(noisy, 300, index=1))
    assert not np.array_equal(_run(noisy, 300), _run(dataclasses.replace(noisy, seed=2),
                                                       300))


def test_bad_sensor_parameters_are_refused_naming_them():
    """The schema refuses a rate of 0 and a negative density; the model an unknown drift."""
    with pytest.raises(ParameterError, match="imu_rate"):
        load_config(imu_rate=0.0)
    with pytest.raises(ParameterError, match="gyro_noise_density"):
        load_config(gyro_noise_density=-1.0)
    with pytest.raises(ParameterError, match="imu_bias_model"):
        Imu(_spec(bias_model="pink"))


@pytest.mark.parametrize("bias_model", ["gauss_markov", "random_walk"])
def test_block_drawn_noise_equals_drawing_each_sample(bias_model):
    """The sensor draws its normals 256 samples at a time and applies them in plain floats
    (imu.py); its outputs equal, bit for bit, the same model drawn one sample at a time on
    arrays (white noise, then the drift's drive), past a block's end.
    """
    spec = _spec(accel=Channel(2e-3, 0.01, 0.02, 3e-3), gyro=Channel(1e-4, 1e-3, 2e-3, 1e-5),
                 bias_model=bias_model)
    imu = Imu(spec, 3)
    rng = np.random.Generator(np.random.PCG64([spec.seed, 3]))
    sigma_b = np.array([3e-3] * 3 + [1e-5] * 3)
    if bias_model == "gauss_markov":
        phi = math.exp(-spec.period / spec.correlation_time)
        drive, drift = sigma_b * math.sqrt(1 - phi ** 2), sigma_b * rng.standard_normal(6)
    else:
        phi, drive, drift = 1.0, sigma_b * math.sqrt(spec.period), np.zeros(6)
    turn_on = (np.array([0.01] * 3 + [1e-3] * 3)
               + np.array([0.02] * 3 + [2e-3] * 3) * rng.standard_normal(6))
    white = np.array([2e-3] * 3 + [1e-4] * 3) * math.sqrt(spec.rate)
    truths = np.random.default_rng(1).standard_normal((600, 6))
    for truth in truths:
        value = truth + turn_on + drift + white * rng.standard_normal(6)
        drift = phi * drift + drive * rng.standard_normal(6)
        sample = imu.measure(truth[:3], truth[3:])
        assert sample.linear_acceleration + sample.angular_velocity == tuple(value)
