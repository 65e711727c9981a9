"""sim_node on the car (issue 35): every wheelset's and body's topics from the topic table
(the leading bogie on the wheelset's and the bogie's rows, the trailing bogie under
rear_bogie/, the car body's state), each carrying its own body, and exact resim of all.
"""

import math

import numpy as np
import pytest

from hunting_ros.model.solve.integrate import Stepper
from hunting_ros.model.vehicles.layout import BogieState, CarState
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
        last["wheelset_markers"] = probe.last("wheelset_markers")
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


def test_markers_and_the_live_scene_draw_the_whole_car(car_run):
    """wheelset_markers on the car: the trailing bogie's wheelsets 2 L and 2 L + 2 b behind
    the leading wheelset, its frame between them, the car body over both bogies, at the
    exaggerated lateral positions of the state's slots; the Foxglove scene the same.
    """
    from hunting_ros.model.config.params import from_flat
    from hunting_ros.model.vehicles.outputs import (
        body_snapshot,
        frame_snapshot,
        rear_bogie_slots,
        snapshot,
        trailing_slots,
    )
    from hunting_ros.ros.markers import WheelsetMarkers
    from hunting_ros.ros.messages import stamp
    from hunting_ros.ros.scene import WheelsetScene

    config = from_flat({"model": "car", "speed": SPEED, "track_irregularity": "none"})
    b, half = config.bogie.semi_wheelbase, config.car.bogie_half_spacing
    by_ns = {}
    for m in car_run[2]["wheelset_markers"].markers:
        by_ns.setdefault(m.ns, []).append(m)
        p = m.pose.position
        assert all(map(math.isfinite, (p.x, p.y, p.z, m.pose.orientation.w)))
    assert len(by_ns["rear_wheelset"]) == 3 and len(by_ns["rear_trailing_wheelset"]) == 3
    assert by_ns["rear_wheelset"][0].pose.position.x == pytest.approx(-2 * half)
    assert by_ns["rear_trailing_wheelset"][0].pose.position.x == pytest.approx(
        -2 * half - 2 * b)
    assert by_ns["rear_frame"][0].pose.position.x == pytest.approx(-2 * half - b)
    assert by_ns["car_body"][0].pose.position.x == pytest.approx(-half - b)
    # drawn from a stepped car: where each part's state puts it
    stepper = Stepper(config)
    stepper.state[BogieState.Y1] = stepper.state[CarState.Y3] = 0.004
    stepper.advance(3000)
    s, k = stepper, 20.0
    lead, trail = rear_bogie_slots(s.p)
    vehicle = (snapshot(0.0, s.p, s.state, s.work[0], s.out, trailing_slots(s.p)),
               frame_snapshot(s.p, s.out),
               snapshot(0.0, s.p, s.state, s.work[0], s.out, lead),
               snapshot(0.0, s.p, s.state, s.work[0], s.out, trail),
               frame_snapshot(s.p, s.out, 1), body_snapshot(s.p, s.out))
    markers = WheelsetMarkers(config.wheelset.a, config.wheelset.r0, 1e-5)
    markers.add_bogie(b)
    markers.add_car(half)
    drawn = {}  # each part's first marker: the axle of a wheelset, the box of a body
    for m in markers.build(stamp(0), s.snapshot(), 0.0, k, vehicle).markers:
        drawn.setdefault(m.ns, m)
    state = s.state
    for ns, slot in (("rear_wheelset", CarState.Y3), ("rear_trailing_wheelset", CarState.Y4),
                     ("rear_frame", CarState.YF2), ("car_body", CarState.YC)):
        assert drawn[ns].pose.position.y == pytest.approx(k * float(state[slot]), rel=1e-9)
    assert abs(state[CarState.Y3]) > 1e-5 and state[CarState.Y3] != state[BogieState.Y1]
    scene = WheelsetScene(config.wheelset.a, config.wheelset.r0, 1e-5)
    scene.add_bogie(b)
    bogie_only = scene.build(0, s.snapshot(), 0.0, k, vehicle[:2])[0].encode()
    scene.add_car(half)
    update = scene.build(0, s.snapshot(), 0.0, k, vehicle)[0].encode()  # protobuf
    for ident in (b"rear_wheelset", b"rear_trailing_wheelset", b"rear_frame", b"car_body"):
        assert ident in update and ident not in bogie_only
