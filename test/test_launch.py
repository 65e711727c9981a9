"""launch/sim.launch.py and the Foxglove layout: what a ROS user starts and looks at.

The launch and launch_ros packages are not on PyPI: the launch file runs here against
small stand-ins that record what it asks for, which is what the real ones would execute.
"""

import ast
import importlib.util
import json
import sys
import types
from pathlib import Path

import pytest

from hunting_ros.model.config.schema import BY_NAME
from hunting_ros.ros.qos import subscriber_view

pytestmark = pytest.mark.ros

OUTPUT_TOPICS = subscriber_view()  # the published topics of the topic table

ROOT = Path(__file__).resolve().parents[1]


class _Recorded:
    def __init__(self, *args, **kwargs):
        self.args, self.kwargs = args, kwargs


class _LaunchConfiguration:
    def __init__(self, name):
        self.name = name

    def perform(self, context):
        return context[self.name]


@pytest.fixture
def launch_module(monkeypatch):
    """sim.launch.py imported with stand-ins for launch, launch_ros and the ament index."""
    fakes = {
        "launch": {"LaunchDescription": _Recorded},
        "launch.actions": {"DeclareLaunchArgument": _Recorded, "OpaqueFunction": _Recorded},
        "launch.substitutions": {"LaunchConfiguration": _LaunchConfiguration},
        "launch_ros": {},
        "launch_ros.actions": {"Node": _Recorded},
        "ament_index_python": {},
        "ament_index_python.packages": {
            "get_package_share_directory": lambda pkg: f"/opt/share/{pkg}"},
    }
    for name, attrs in fakes.items():
        module = types.ModuleType(name)
        module.__dict__.update(attrs)
        monkeypatch.setitem(sys.modules, name, module)
    spec = importlib.util.spec_from_file_location("sim_launch", ROOT / "launch" / "sim.launch.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_launch_file_starts_sim_node_with_the_shipped_params(launch_module):
    """The launch file names hunting_ros / sim_node (an installed executable), the shipped
    params file by default, and passes only the overrides that were given, typed.
    """
    description = launch_module.generate_launch_description()
    *arguments, opaque = description.args[0]
    declared = {a.args[0]: a.kwargs["default_value"] for a in arguments}
    assert declared["params_file"] == "/opt/share/hunting_ros/config/wheelset.yaml"
    # every override a parameter; foxglove:=true is foxglove_port:=8765
    assert set(declared) - {"params_file", "foxglove"} <= set(BY_NAME)
    setup = (ROOT / "setup.py").read_text()
    (executables,) = [ast.literal_eval(node.value) for node in ast.parse(setup).body
                      if isinstance(node, ast.Assign)
                      and getattr(node.targets[0], "id", "") == "EXECUTABLES"]
    assert executables["sim_node"] == "hunting_ros.ros.entry:sim_node"
    assert "f\"{name} = {target}\"" in setup  # the console scripts are made from them
    assert 'glob("config/*.yaml")' in setup and 'glob("launch/*.launch.py")' in setup
    context = dict(declared, speed="55", record="true")
    (node,) = opaque.kwargs["function"](context)
    assert (node.kwargs["package"], node.kwargs["executable"]) == ("hunting_ros", "sim_node")
    params_file, overrides = node.kwargs["parameters"]
    assert params_file == declared["params_file"]
    assert overrides == {"speed": 55.0, "record": True}
    (node,) = opaque.kwargs["function"](dict(declared, foxglove="true"))
    assert node.kwargs["parameters"][1] == {"foxglove_port": 8765}
    (node,) = opaque.kwargs["function"](dict(declared, foxglove="true", foxglove_port="9000"))
    assert node.kwargs["parameters"][1] == {"foxglove_port": 9000}


def _leaves(tree):
    if isinstance(tree, str):
        return [tree]
    return _leaves(tree["first"]) + _leaves(tree["second"])


def _field_exists(msg_type, path: str) -> bool:
    """Whether ``field.sub[3].x`` is a field path of ``msg_type``."""
    import importlib

    current = msg_type
    for part in path.split("."):
        name = part.split("[")[0]
        fields = current.get_fields_and_field_types()
        if name not in fields:
            return False
        kind = fields[name]
        base = kind.split("<")[-1].rstrip(">").split("[")[0]
        if "/" in base:  # a nested message 'pkg/Type'
            pkg, cls = base.split("/")
            current = getattr(importlib.import_module(f"{pkg}.msg"), cls)
    return True


def test_foxglove_layout_plots_what_the_node_publishes():
    """The shipped Foxglove layout is valid JSON, every panel of the layout tree has a
    config, and every plotted path is a field of a topic sim_node publishes.
    """
    layout = json.loads((ROOT / "foxglove" / "hunting_layout.json").read_text())
    assert set(_leaves(layout["layout"])) == set(layout["configById"])
    topics = {("/" + t).replace("//", "/"): msg for t, (msg, _) in OUTPUT_TOPICS.items()}
    paths = [p["value"] for cfg in layout["configById"].values() for p in cfg.get("paths", [])]
    assert len(paths) >= 8
    for value in paths:
        topic = next(t for t in sorted(topics, key=len, reverse=True)
                     if value.startswith(t + "."))
        assert _field_exists(topics[topic], value[len(topic) + 1:]), value
    three_d = layout["configById"]["3D!wheelset"]
    assert three_d["followTf"] == "track" and "/wheelset_markers" in three_d["topics"]
    assert 'glob("foxglove/*.json")' in (ROOT / "setup.py").read_text()


def _plots_fields_of_topics(name: str, needed: tuple[str, ...]) -> dict:
    """The layout ``foxglove/name``, checked: every panel of its tree configured, a plotted
    path on each ``needed`` topic, every plotted path a field of a published topic.
    """
    layout = json.loads((ROOT / "foxglove" / name).read_text())
    assert set(_leaves(layout["layout"])) == set(layout["configById"])
    topics = {("/" + t).replace("//", "/"): msg for t, (msg, _) in OUTPUT_TOPICS.items()}
    paths = [p["value"] for cfg in layout["configById"].values() for p in cfg.get("paths", [])]
    for topic in needed:
        assert any(p.startswith(topic + ".") for p in paths), topic
    for value in paths:
        topic = next(t for t in sorted(topics, key=len, reverse=True)
                     if value.startswith(t + "."))
        assert _field_exists(topics[topic], value[len(topic) + 1:]), value
    return layout


def test_bogie_layout_plots_both_wheelsets_the_frame_imus_and_the_criterion():
    """foxglove/hunting_bogie_layout.json: every panel configured, every plotted path a
    field of a topic the node publishes on the bogie (both wheelsets, the frame, its IMUs,
    the criterion), the criterion drawn against the shipped bogie's limit.
    """
    from hunting_ros.model import load_config
    from hunting_ros.model.config.params import from_flat, to_flat
    from hunting_ros.model.safety import frame_limit
    from hunting_ros.model.vehicles.pack import bogie_mass

    layout = _plots_fields_of_topics("hunting_bogie_layout.json", (
        "/trailing/wheelset_state", "/frame/state", "/frame/imu_leading",
        "/frame/imu_trailing", "/running_safety/frame_acceleration_rms"))
    bogie = from_flat({**to_flat(load_config()), "model": "bogie"})
    line = layout["configById"]["Plot!criterion"]["referenceLines"][0]["value"]
    assert line == pytest.approx(frame_limit(bogie_mass(bogie)), abs=1e-4)
    assert "/wheelset_markers" in layout["configById"]["3D!bogie"]["topics"]


def test_car_layout_plots_all_four_wheelsets_both_frames_the_body_and_both_criteria():
    """foxglove/hunting_car_layout.json: every panel configured, every plotted path a field
    of a topic the node publishes on the car (the trailing bogie's rows under rear_bogie/,
    the car body's state), both frames' criteria against the shipped car's bogie limit, the
    3D panel aimed at the car's middle (-L - b).
    """
    from hunting_ros.model import load_config
    from hunting_ros.model.config.params import from_flat, to_flat
    from hunting_ros.model.safety import frame_limit
    from hunting_ros.model.vehicles.pack import bogie_mass

    layout = _plots_fields_of_topics("hunting_car_layout.json", (
        "/wheelset_state", "/trailing/wheelset_state", "/rear_bogie/wheelset_state",
        "/rear_bogie/trailing/wheelset_state", "/frame/state", "/rear_bogie/frame/state",
        "/car_body/state", "/rear_bogie/frame/imu_leading", "/rear_bogie/frame/imu_trailing",
        "/rear_bogie/running_safety/frame_acceleration_rms",
        "/running_safety/frame_acceleration_rms"))
    car = from_flat({**to_flat(load_config()), "model": "car"})
    line = layout["configById"]["Plot!criterion"]["referenceLines"][0]["value"]
    assert line == pytest.approx(frame_limit(bogie_mass(car)), abs=1e-4)
    three_d = layout["configById"]["3D!car"]
    assert "/wheelset_markers" in three_d["topics"]
    assert three_d["cameraState"]["target"][0] == pytest.approx(
        -car.car.bogie_half_spacing - car.bogie.semi_wheelbase, abs=1e-3)


def test_live_layout_is_the_recording_layout_drawing_the_scene():
    """foxglove/hunting_live_layout.json (the live view's) is hunting_layout.json with the
    3D panel drawing the live view's /foxglove/scene (and its frame transforms) instead of
    the markers: the two layouts cannot drift apart.
    """
    base = json.loads((ROOT / "foxglove" / "hunting_layout.json").read_text())
    live = json.loads((ROOT / "foxglove" / "hunting_live_layout.json").read_text())
    assert live["configById"]["3D!wheelset"]["topics"] == {
        "/foxglove/scene": {"visible": True}, "/wheelset_markers": {"visible": False}}
    live["configById"]["3D!wheelset"]["topics"] = base["configById"]["3D!wheelset"]["topics"]
    assert live == base
