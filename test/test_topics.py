"""The topic table (recording/topics.py) against DESIGN.md section 4 and the generated docs."""

import re
from pathlib import Path

import pytest

from hunting_ros.recording.topics import BY_NAME, TOPICS, markdown_table, topic_of

ROOT = Path(__file__).resolve().parents[1]
DESIGN = ROOT / "docs" / "DESIGN.md"  # a copy of the contract (../shared/DESIGN.md)


def _design_rows(text: str) -> list[tuple[str, str, str, str]]:
    """(topic, dir, type, QoS) of section 4's table; "same" QoS is the row above's."""
    section = text.split("## 4.", 1)[1].split("\n## ", 1)[0]
    rows, previous = [], ""
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) < 5 or not cells[0].startswith("`"):
            continue
        qos = previous if cells[3] == "same" else cells[3]
        previous = qos
        for name in re.findall(r"`([^`]+)`", cells[0]):  # a row may name two topics
            rows.append((name, cells[1], cells[2], qos))
    return rows


def test_design_table_is_the_topic_table():
    """Every topic of DESIGN.md section 4 is in the table with its direction, type and QoS
    (reliability, durability where given, depth); the table adds cmd/reset and the
    control interface's rows (DESIGN.md: "the topic table may add the rows ... of the
    control interface"), among them the two command topics DESIGN.md names.
    """
    rows = _design_rows(DESIGN.read_text())
    assert len(rows) >= 15
    for name, direction, type_, qos in rows:
        topic = BY_NAME[name]
        assert (topic.direction, topic.short_type) == (direction, type_), name
        words = [w.strip() for w in qos.split(",")]
        assert words[0] == topic.qos.reliability and int(words[-1]) == topic.qos.depth, name
        if len(words) == 3:
            assert words[1] == topic.qos.durability, name
    control = {"cmd/yaw_torque", "cmd/lateral_force", "cmd/step", "actuators/applied",
               "axle_box/imu"}
    vehicles = {t.name for t in TOPICS if t.vehicle}
    assert {t.name for t in TOPICS} - {r[0] for r in rows} == {"cmd/reset"} | control | vehicles


def test_the_bogie_rows_are_the_ones_design_names():
    """DESIGN.md section 4 on the bogie: the wheelset's rows carry the leading wheelset,
    the trailing wheelset has the same under trailing/ (every tick row of the wheelset
    but the flags, markers and the actuators'), the frame its state and two IMUs, and the
    frame criterion joins the running-safety rows; each exists on the bogie only.
    """
    text = DESIGN.read_text()
    for phrase in ("`trailing/`", "`frame/state`", "`frame/imu_leading`",
                   "`frame/imu_trailing`"):
        assert phrase in text
    bogie = {t.name: t for t in TOPICS if t.vehicle == "bogie"}
    assert all(t.exists_for("bogie") and t.exists_for("car") and not t.exists_for("3dof")
               for t in bogie.values())
    wheelset_ticks = {t.name for t in TOPICS if t.rate == "tick" and t.direction == "out"
                      and not t.vehicle and t.name != "actuators/applied"}
    assert {n for n in bogie if n.startswith("trailing/")} == {
        "trailing/" + n for n in wheelset_ticks}
    assert bogie["frame/state"].short_type == "sensor_msgs/JointState"
    assert {bogie[n].short_type for n in ("frame/imu_leading", "frame/imu_trailing")} == {
        "sensor_msgs/Imu"}
    assert bogie["running_safety/frame_acceleration_rms"].fields  # read back by the loader
    fields = [f for t in TOPICS for f in t.fields]
    assert len(fields) == len(set(fields))  # no two rows fill the same loaded column
    assert "`cmd/yaw_torque` and\n`cmd/lateral_force`" in DESIGN.read_text()


def test_the_car_rows_are_its_trailing_bogies_copies_and_the_car_body():
    """On the car the wheelset's and the bogie's rows carry the leading bogie; the trailing
    bogie has every one of them under rear_bogie/ (its leading wheelset's, its trailing
    wheelset's, its frame's, with their frames and loaded fields prefixed), the car body
    its state; each exists on the car only, and every stamped row names its own frame.
    """
    car = {t.name: t for t in TOPICS if t.vehicle == "car"}
    assert all(t.exists_for("car") and not t.exists_for("bogie") for t in car.values())
    leading_bogie = [t for t in TOPICS if t.direction == "out" and t.exists_for("bogie")
                     and t.rate in ("tick", "imu") and t.name != "actuators/applied"
                     and t.name != "axle_box/imu"]
    assert set(car) == {"rear_bogie/" + t.name for t in leading_bogie} | {"car_body/state"}
    for t in leading_bogie:
        rear = car["rear_bogie/" + t.name]
        assert (rear.type, rear.rate, rear.labels, rear.layout) == (
            t.type, t.rate, t.labels, t.layout)
        assert rear.fields == tuple("rear_" + f for f in t.fields)
        assert rear.frame == ("rear_" + t.frame if t.frame else "")
        assert rear.source.split(".")[0] in ("rear", "rear_sample", "rear_trailing",
                                             "rear_trailing_sample", "rear_frame",
                                             "rear_frame_sample", "imu"), rear.source
    assert car["car_body/state"].labels == ("y", "yaw", "roll")
    frames = [t.frame for t in TOPICS if t.frame]
    assert len(frames) == len(set(frames))  # no two rows share a frame
    assert topic_of("/ns/rear_bogie/trailing/wheelset_state") is car[
        "rear_bogie/trailing/wheelset_state"]
    assert topic_of("/rear_bogie/yaw_angle") is car["rear_bogie/yaw_angle"]


def test_design_copy_is_the_shared_contract():
    """docs/DESIGN.md is the shared contract, where that is beside the checkout."""
    shared = ROOT.parent / "shared" / "DESIGN.md"
    if not shared.exists():
        pytest.skip("no ../shared/DESIGN.md beside this checkout")
    assert DESIGN.read_text() == shared.read_text()


def test_topics_doc_is_generated_from_the_table():
    """docs/TOPICS.md ends with the table's Markdown (it cannot go stale)."""
    assert (ROOT / "docs" / "TOPICS.md").read_text().endswith(markdown_table())


def test_names_are_relative_but_the_global_ones():
    """Relative names (namespaces and remaps apply); /diagnostics and /clock absolute."""
    absolute = {t.name for t in TOPICS if t.name.startswith("/")}
    assert absolute == {"/diagnostics", "/clock"}
    assert all(re.fullmatch(r"/?[a-z_]+(/[a-z_]+)*", t.name) for t in TOPICS)
