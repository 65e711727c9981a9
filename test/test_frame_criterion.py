"""The bogie frame's IMUs and EN 14363's frame criterion (issue 34), without ROS: the IMUs
read the frame's kinematics from the equations' second derivatives, their noise has its
parameters' statistics, and the criterion does what the standard's wording says.
"""

import math

import numpy as np
import pytest

from hunting_ros.model.config.params import from_flat
from hunting_ros.model.safety import (
    FRAME_STEP,
    FRAME_WINDOW,
    FrameCriterion,
    frame_criterion_of,
    frame_limit,
)
from hunting_ros.model.sensors.imu import allan_deviation
from hunting_ros.model.solve.plant import Plant
from hunting_ros.model.vehicles.layout import BogieState
from hunting_ros.model.vehicles.pack import bogie_mass

QUIET = {"accel_noise_density": 0.0, "gyro_noise_density": 0.0,
         "accel_bias_instability": 0.0, "gyro_bias_instability": 0.0}


def _bogie(**values):
    return from_flat({"model": "bogie", "track_irregularity": "none", **values})


def _truth(stepper, x: float, z: float):
    """What an IMU at (x, 0, z) on the frame reads, from the kernel's derivative at the
    stepper's state (numpy cross products, small-angle omega; not outputs.py's code).
    """
    rate = np.empty_like(stepper.state)
    out = np.empty_like(stepper.out)
    stepper.kernel.deriv(stepper.state, stepper.p, rate, out)
    s = stepper.state
    yaw, roll = s[BogieState.YAWF], s[BogieState.ROLLF]
    vyaw, vroll = s[BogieState.VYAWF], s[BogieState.VROLLF]
    ayaw, aroll = rate[BogieState.VYAWF], rate[BogieState.VROLLF]
    cz, sz, cx, sx = math.cos(yaw), math.sin(yaw), math.cos(roll), math.sin(roll)
    rz = np.array([[cz, -sz, 0.0], [sz, cz, 0.0], [0.0, 0.0, 1.0]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cx, -sx], [0.0, sx, cx]])
    turn = rz @ rx  # the frame's axes in the track's (yawed, then rolled)
    # omega = psi_dot z + phi_dot x', x' the yawed x axis; alpha its time derivative
    x_axis = rz @ np.array([1.0, 0.0, 0.0])
    omega = vyaw * np.array([0.0, 0.0, 1.0]) + vroll * x_axis
    alpha = (ayaw * np.array([0.0, 0.0, 1.0]) + aroll * x_axis
             + vroll * np.cross(vyaw * np.array([0.0, 0.0, 1.0]), x_axis))
    r = turn @ np.array([x, 0.0, z])
    acc = (np.array([0.0, rate[BogieState.VYF], 0.0]) + np.cross(alpha, r)
           + np.cross(omega, np.cross(omega, r))
           + np.array([0.0, 0.0, stepper.config.wheelset.g]))
    return turn.T @ acc, turn.T @ omega


def test_noiseless_frame_imus_read_the_frames_kinematics():
    """Without noise each frame IMU reads, to 1e-9, the rigid frame's point acceleration
    at (+-b, 0, h) from the kernel's second derivatives and its angular velocity; and that
    acceleration is the rate of the point's velocity (a central difference of the states,
    to 1e-3 of its amplitude: the second derivative is the right one).
    """
    h = 0.3
    config = _bogie(speed=75.0, initial_lateral_displacement=0.004, frame_imu_height=h,
                    imu_rate=1000.0, **QUIET)
    plant = Plant(config)
    b = config.bogie.semi_wheelbase
    plant.take_frame_samples()
    worst, lateral, velocity = 0.0, [], []
    for _ in range(3000):  # 3 s at 1 kHz: the hunting cycle grows
        plant.advance(plant.imu_every)
        lead, trail = plant.take_frame_samples()[-1]
        for sample, x in ((lead, b), (trail, -b)):
            force, omega = _truth(plant.stepper, x, h)
            worst = max(worst, np.max(np.abs(np.array(sample.linear_acceleration) - force)),
                        np.max(np.abs(np.array(sample.angular_velocity) - omega)))
        s = plant.stepper.state
        lateral.append(lead.linear_acceleration[1]
                       - 9.81 * math.sin(s[BogieState.ROLLF]))  # gravity's share out
        velocity.append(s[BogieState.VYF] + b * s[BogieState.VYAWF]
                        - h * s[BogieState.VROLLF])
    assert worst < 1e-9
    lateral, velocity = np.array(lateral), np.array(velocity)
    dt = 1.0 / config.sensors.imu_rate
    difference = (velocity[2:] - velocity[:-2]) / (2.0 * dt)
    amplitude = np.max(np.abs(lateral))
    assert amplitude > 0.5  # [m/s^2]: the frame moves
    # a central difference errs by (w dt)^2 / 6 of the amplitude, 1e-4 at 3.6 Hz and 1 ms
    # (the flange's harmonics more): 1e-3
    assert np.max(np.abs(difference - lateral[1:-1])) < 1e-3 * amplitude


def test_frame_imu_noise_has_its_parameters_statistics():
    """On a bogie at rest (its truth exactly (0, 0, g)) each frame IMU's accelerometer noise
    has the standard deviation N sqrt(rate) and the Allan deviation N / sqrt(tau) at two
    averaging times, within their sampling errors; the two sensors draw their own noise.
    """
    density = 2.3e-3
    config = _bogie(speed=1.0, initial_lateral_displacement=0.0,
                    accel_noise_density=density, accel_bias_instability=0.0,
                    gyro_bias_instability=0.0)
    plant = Plant(config)
    n = 40_000  # 200 s at 200 Hz
    plant.advance(n * plant.imu_every)
    pairs = plant.take_frame_samples()
    assert len(pairs) == n + 1
    rate = config.sensors.imu_rate
    for which in (0, 1):
        y = np.array([p[which].linear_acceleration[1] for p in pairs[1:]])
        sigma = density * math.sqrt(rate)
        assert abs(np.mean(y)) < 4 * sigma / math.sqrt(n)
        assert np.std(y) == pytest.approx(sigma, rel=4 / math.sqrt(2 * n))
        for tau in (0.1, 2.0):
            clusters = n / (tau * rate)
            assert allan_deviation(y, rate, tau) == pytest.approx(
                density / math.sqrt(tau), rel=3 / math.sqrt(clusters))
    lead = np.array([p[0].linear_acceleration[1] for p in pairs[1:]])
    trail = np.array([p[1].linear_acceleration[1] for p in pairs[1:]])
    assert abs(np.corrcoef(lead, trail)[0, 1]) < 4 / math.sqrt(n)


def test_the_limit_is_en_14363s_of_the_bogie_mass():
    """(12 - m_b/5)/2 with m_b in t; the Cooperrider bogie: frame plus two wheelsets."""
    assert frame_limit(5000.0) == pytest.approx(5.5)
    assert frame_limit(10000.0) == pytest.approx(5.0)
    config = _bogie()
    assert bogie_mass(config) == pytest.approx(2918.9 + 2 * 1022.0)


def _sine(criterion, amplitude, frequency, speed, seconds, rate=200.0):
    for k in range(int(seconds * rate)):
        t = k / rate
        value = amplitude * math.sin(2 * math.pi * frequency * t)
        criterion.update(0, t, speed, value)
        criterion.update(1, t, speed, 0.5 * value)
    return criterion


def test_sliding_rms_of_a_sine_in_the_band_and_its_first_value_at_100_m():
    """A sine at f0 of amplitude A: the r.m.s. over 100 m is A / sqrt(2) (2 %); nothing is
    evaluated before 100 m are run, then every 10 m; a sine outside the band is damped.
    """
    speed, f0 = 50.0, 4.0
    crit = FrameCriterion(200.0, 4.0, 8.0, 6, f0)
    _sine(crit, 6.0, f0, speed, 0.99 * FRAME_WINDOW / speed)
    assert crit.sample().rms == (0.0, 0.0)
    _sine(crit, 6.0, f0, speed, 10.0)
    rms = crit.sample().rms
    assert rms[0] == pytest.approx(6.0 / math.sqrt(2), rel=0.02)
    assert rms[1] == pytest.approx(3.0 / math.sqrt(2), rel=0.02)
    assert crit.sample().exceeded == ("frame_rms_leading",)
    assert crit.channels[0].next_eval - crit.channels[0].distance <= FRAME_STEP
    far = _sine(FrameCriterion(200.0, 5.5, 8.0, 6, f0), 6.0, 12.0, speed, 10.0)
    assert far.sample().rms[0] < 0.2 * 6.0 / math.sqrt(2)


def test_peak_criterion_counts_successive_half_cycles_above_its_limit():
    """Half-cycle peaks above the limit count up (6 raise it); one below starts afresh;
    a sample not after the last one (a delay's repeat, a re-offer) is ignored.
    """
    crit = _sine(FrameCriterion(200.0, 50.0, 8.0, 6, 4.0), 10.0, 4.0, 50.0, 3.0)
    assert crit.sample().peaks[0] >= 20 and "frame_peaks_leading" in crit.sample().exceeded
    assert crit.sample().peaks[1] == 0  # 5 m/s^2 peaks
    before = crit.channels[0].distance
    crit.update(0, 1.0, 50.0, 1e3)  # an old sample again
    assert crit.channels[0].distance == before
    quiet = _sine(FrameCriterion(200.0, 50.0, 8.0, 6, 4.0), 7.9, 4.0, 50.0, 3.0)
    assert quiet.sample().peaks == (0, 0)


def test_the_recordings_criterion_is_the_live_ones_on_the_same_samples():
    """frame_criterion_of (hunting analyze) on the samples a plant's monitor took, with a
    speed command and a reset between them, gives what the monitor gave, exactly.
    """
    from hunting_ros.model.safety import FrameMonitor

    config = _bogie(speed=80.0, initial_lateral_displacement=0.008)
    plant = Plant(config)
    monitor = FrameMonitor(config, 80.0, 0.0)
    dt_ns = int(round(config.operating.time_step * 1e9))
    commands, taken, live = [], [], []

    def step(n):
        plant.advance(n)
        pairs = plant.take_frame_samples()
        monitor.take(pairs)
        taken.extend(pairs)
        live.append(monitor.sample().rms)

    step(1)
    for _ in range(300):
        step(20)
    plant.stepper.set("speed", 90.0)
    monitor.operating_point(90.0, 0.0)
    commands.append((plant.steps * dt_ns, "speed", 90.0))
    for _ in range(300):
        step(20)
    plant.reset()
    monitor.reset()
    commands.append((plant.steps * dt_ns, "reset", None))
    for _ in range(400):
        step(20)
    lateral = np.array([[p[0].linear_acceleration[1], p[1].linear_acceleration[1]]
                        for p in taken])
    out = frame_criterion_of(config, lateral, commands, 0)
    assert out["frame_rms_leading"][-1] == live[-1][0] > 0.0
    assert out["frame_rms_trailing"][-1] == live[-1][1]
    at_speed = [p[0].speed for p in taken]
    assert at_speed[0] == 80.0 and at_speed[-1] == 90.0


def test_the_cars_trailing_bogie_frame_imus_read_its_frame():
    """On the car the plant carries four frame IMUs: the leading bogie's two as on the
    bogie, then the trailing bogie's, whose lateral reading (gravity's share out) is the
    rate of its own sensor points' lateral velocity from the state vector's trailing-frame
    slots (a central difference, to 1e-3 of its amplitude), not the leading frame's.
    """
    from hunting_ros.model.vehicles.layout import CarState

    h = 0.3
    config = from_flat({"model": "car", "track_irregularity": "none", "speed": 90.0,
                        "initial_lateral_displacement": 0.004, "frame_imu_height": h,
                        "imu_rate": 1000.0, **QUIET})
    plant = Plant(config)
    assert len(plant.frame_imus) == 4
    assert len({imu.index for imu in plant.frame_imus}) == 4  # each its own noise stream
    b = config.bogie.semi_wheelbase
    plant.take_frame_samples()
    lateral, velocity, leading = [], [], []
    for _ in range(3000):  # 3 s at 1 kHz
        plant.advance(plant.imu_every)
        samples = plant.take_frame_samples()[-1]
        assert len(samples) == 4
        s = plant.stepper.state
        for which, x in ((2, b), (3, -b)):
            lateral.append(samples[which].linear_acceleration[1]
                           - 9.81 * math.sin(s[CarState.ROLLF2]))
            velocity.append(s[CarState.VYF2] + x * s[CarState.VYAWF2]
                            - h * s[CarState.VROLLF2])
        leading.append(samples[0].linear_acceleration[1])
    lateral = np.array(lateral).reshape(-1, 2)
    velocity = np.array(velocity).reshape(-1, 2)
    dt = 1.0 / config.sensors.imu_rate
    difference = (velocity[2:] - velocity[:-2]) / (2.0 * dt)
    amplitude = np.max(np.abs(lateral))
    assert amplitude > 0.5  # [m/s^2]: the trailing bogie's frame moves
    assert np.max(np.abs(difference - lateral[1:-1])) < 1e-3 * amplitude
    # and it is not the leading frame's reading
    assert np.max(np.abs(np.array(leading) - lateral[:, 0])) > 0.1 * amplitude
