"""sim_node on the car (issue 35): every wheelset's and body's topics from the topic table
(the leading bogie on the wheelset's and the bogie's rows, the trailing bogie under
rear_bogie/, the car body's state), each carrying its own body, and exact resim of all.
"""

import math

import numpy as np
import pytest

from hunting_ros.model.solve.integrate import Stepper
from hunting_ros.model.vehicles.layout import CarState
from hunting_ros.recording.runs import load_run, resimulate
from hunting_ros.recording.topics import BOGIE_TOPICS, CAR_TOPICS
from hunting_ros.ros.qos import subscriber_view
from hunting_ros.ros.sim_node import SimNode

from rosutil import Probe, make_executor, overrides, ros_context, wait_for

pytestmark = pytest.mark.ros

SPEED = 90.0  # [m/s] the default car's flange cycle comes from a fold at 71.76 m/s
UNTIL = 6.0  # [s] of sim time: 540 m, past the frame criterion's first 100 m window


@pytest.fixture(scope="module")
def car_run(tmp_path_factory):
    """A recorded car run at 90 m/s from 9 mm; what a probe saw of every topic."""
    path = tmp_path_factory.mktemp("car") / "run"
    with ros_context() as ctx:
        node = SimNode(context=ctx, parameter_overrides=overrides(
            model="car", record=True, record_path=str(path), real_time_factor=0.0,
            speed=SPEED, track_irregularity="none", initial_lateral_displacement=0.009))
        probe = Probe(ctx, subscriber_view())
        ex = make_executor(ctx, node, probe.node)
        wait_for(ex, lambda: node.sim_time > UNTIL, f"{UNTIL} s of sim time", 300.0)
        wait_for(ex, lambda: all(probe.count(t.name) > 0 for t in CAR_TOPICS)
                 and probe.last("/diagnostics") is not None, "the car's topics at the probe")
        seen = {t.name: probe.count(t.name) for t in BOGIE_TOPICS + CAR_TOPICS}
        last = {t.name: probe.last(t.name) for t in BOGIE_TOPICS + CAR_TOPICS}
        diagnostics = {kv.key: kv.value for kv in probe.last("/diagnostics").status[0].values}
        node.destroy_node()
    return path, seen, last, diagnostics


def test_every_car_topic_arrives_with_its_frame_and_names(car_run):
    """Each row the bogie and the car add to the topic table is published on the car; the
    trailing bogie's stamped rows name their own frames, the car body its three coordinates,
    /diagnostics the trailing bogie's frame criterion and wheelsets and the car body.
    """
    _path, seen, last, diagnostics = car_run
    assert all(count > 0 for count in seen.values()), seen
    body = last["car_body/state"]
    assert list(body.name) == ["y", "yaw", "roll"]
    assert len(body.position) == len(body.velocity) == len(body.effort) == 3
    imu = last["rear_bogie/frame/imu_trailing"]
    assert imu.header.frame_id == "rear_frame_imu_trailing"
    assert imu.orientation_covariance[0] == -1.0
    assert 9.0 < imu.linear_acceleration.z < 10.5  # gravity's support, +z up
    assert last["rear_bogie/creep_forces/left"].header.frame_id == "rear_wheel_left_contact"
    assert (last["rear_bogie/trailing/creep_forces/right"].header.frame_id
            == "rear_trailing_wheel_right_contact")
    assert len(last["rear_bogie/trailing/wheelset_state"].position) == 6
    assert list(last["rear_bogie/frame/state"].name) == ["y", "yaw", "roll"]
    rear_rms = last["rear_bogie/running_safety/frame_acceleration_rms"].data
    lead_rms = last["running_safety/frame_acceleration_rms"].data
    assert len(rear_rms) == 2 and min(rear_rms) > 0.1  # [m/s^2] 540 m of hunting: computed
    assert max(abs(a - b) for a, b in zip(rear_rms, lead_rms)) > 1e-3  # the rear's own
    for key in ("rear_frame_rms_leading_mps2", "rear_trailing_y_over_q_left",
                "rear_leading_lateral_displacement_m", "car_body_lateral_displacement_m",
                "frame_rms_leading_mps2", "trailing_y_over_q_left"):
        assert key in diagnostics, key


def test_a_car_run_re_simulates_exactly(car_run):
    """The stored configuration reproduces every wheelset and body of the car exactly: the
    leading bogie's and the trailing bogie's, and the car body's.
    """
    run = load_run(car_run[0])
    assert len(run.car) == len(run.trailing) == len(run.frame) == len(run.t) > 100
    result = resimulate(run)
    assert result.samples == len(run.t)
    assert result.max_abs_y_deviation == 0.0 and result.max_abs_yaw_deviation == 0.0
    assert result.max_abs_bogie_deviation == 0.0


def test_the_rear_rows_carry_the_trailing_bogie_and_the_body_of_the_state(car_run):
    """What rear_bogie/ and car_body/ carry is the car's state vector at those instants
    (its trailing bogie's wheelsets and frame and the car body's slots, layout.CarState,
    read from a plain Stepper stepped to each recorded instant), not the leading bogie's:
    the whole car hunts, the trailing bogie with its own phase.
    """
    run = load_run(car_run[0])
    stepper = Stepper(run.config)
    dt = run.time_step
    slots = [CarState.Y3, CarState.YAW3, CarState.Y4, CarState.YAW4, CarState.YF2,
             CarState.YAWF2, CarState.ROLLF2, CarState.YC, CarState.YAWC, CarState.ROLLC]
    steps, worst = 0, 0.0
    picks = np.linspace(0, len(run.t) - 1, 40).astype(int)
    for k in picks:
        target = int(round(run.t[k] / dt))
        stepper.advance(target - steps)
        steps = target
        state = stepper.state
        worst = max(worst, max(abs(float(state[s]) - float(v))
                               for s, v in zip(slots, run.car[k])))
    assert worst == 0.0
    rear_y, lead_y = run.car[:, 0], run.y
    late = run.t > 3.0
    amplitude = np.max(np.abs(rear_y[late]))
    assert amplitude > 1e-3  # [m]: the trailing bogie hunts too
    assert np.max(np.abs(rear_y[late] - lead_y[late])) > 0.1 * amplitude  # its own motion
    assert np.max(np.abs(run.car[late, 7])) < 0.5 * amplitude  # the car body sways less
    assert all(math.isfinite(v) for v in run.car.ravel())
