"""The 2dof on contact-geometry tables (issue 21, MODEL.md 12): the seed's cone through the
table path equals the seed's formulas; the moving contact point of a cone on knife-edge
rails and what it changes; the linearisation sees the table's slopes; S1002 on 60E1 hunts
below its linear critical speed (a subcritical Hopf point); clear errors.
"""

import math

import numpy as np
import pytest

from hunting_ros.model import Stepper, load_config, wheel_rail
from hunting_ros.model.integrate import trace
from hunting_ros.model.kernels import deriv
from hunting_ros.model.layout import N_OUT, N_STATE, Out, State
from hunting_ros.model.linear import hopf_speed
from hunting_ros.model.params import ParameterError
from hunting_ros.model.system import pack

PERFECT = {"track_irregularity": "none"}


def _outputs(config, states):
    p = pack(config)
    rows = []
    for s in states:
        ds, out = np.zeros(N_STATE), np.zeros(N_OUT)
        deriv(s, p, ds, out)
        rows.append(np.concatenate([ds, out]))
    return np.array(rows)


@pytest.mark.parametrize("contact", ["scc", "dcc"])
def test_the_seeds_cone_through_the_table_equals_the_seeds_formulas(contact):
    """3 s at 55 m/s from 10 mm (flange contact): y, psi and their rates, and every
    derivative and output along the way, within 1e-12 of each column's largest value; the
    roll acceleration within 1e-10 (its d2 phi/dy2 v_y^2 part is zero for a cone, and on a
    table the rounding of the tabulated roll divided by the grid squared: 6e-12 measured).
    """
    seed = load_config(model="2dof", contact=contact, speed=55.0, **PERFECT)
    table = seed.replace(contact_geometry="cone_table")
    a = trace(seed, 3.0, 0.005, y0=0.010)
    b = trace(table, 3.0, 0.005, y0=0.010)
    assert a.success and b.success and np.abs(a.y).max() > seed.wheelset.delta
    for name in ("y", "yaw", "vy", "vyaw"):
        x, z = getattr(a, name), getattr(b, name)
        assert np.abs(x - z).max() <= 1e-12 * np.abs(x).max(), name
    states = np.zeros((len(a.y), N_STATE))
    states[:, State.Y], states[:, State.YAW] = a.y, a.yaw
    states[:, State.VY], states[:, State.VYAW] = a.vy, a.vyaw
    got, want = _outputs(table, states), _outputs(seed, states)
    scale = np.maximum(np.abs(want).max(axis=0), 1e-300)
    worst = np.abs(got - want).max(axis=0) / scale
    aroll = N_STATE + Out.AROLL
    assert worst[aroll] <= 1e-10
    worst[aroll] = 0.0
    assert worst.max() <= 1e-12, int(np.argmax(worst))


def test_linear_critical_speed_on_the_table_path():
    """The seed's cone tabulated has the formulas' linear critical speed (1e-9)."""
    seed = load_config(model="2dof", contact="scc", **PERFECT)
    assert hopf_speed(seed.replace(contact_geometry="cone_table")).speed == pytest.approx(
        hopf_speed(seed).speed, rel=1e-9)


def test_the_moving_contact_point_of_a_cone_on_knife_edges(monkeypatch):
    """The cone on knife-edge rails through the contact-geometry solver (contact point
    moving across the tread, lever a -+ y, Delta r and roll of the exact kinematics) hunts
    about 1.2 m/s earlier than the seed's fixed contact (measured 1.15 m/s); its linear
    critical speed is that of a table holding only its slopes at the centre (1e-6).
    """
    seed = load_config(model="2dof", contact="scc", **PERFECT)
    moving = seed.replace(contact_geometry="profiles")
    v_fixed, v_moving = hopf_speed(seed).speed, hopf_speed(moving).speed
    assert 0.8 < v_fixed - v_moving < 1.6, (v_fixed, v_moving)
    geometry = wheel_rail.kernel_geometry(moving)
    assert geometry.flange == (math.inf, -math.inf)  # a cone has no flange
    centre = geometry.values.shape[1] // 2
    y = geometry.y0 + geometry.grid * np.arange(geometry.values.shape[1])
    slopes = np.repeat(geometry.slopes[:, centre:centre + 1], len(y), axis=1)
    tangent = wheel_rail.KernelGeometry(
        geometry.y0, geometry.grid,
        geometry.values[:, centre:centre + 1] + slopes * (y - y[centre]), slopes,
        geometry.flange)
    key = next(k for k, v in wheel_rail._TABLES.items() if v is geometry)
    monkeypatch.setitem(wheel_rail._TABLES, key, tangent)
    assert hopf_speed(moving).speed == pytest.approx(v_moving, rel=1e-6)


def test_s1002_on_60e1_hunts_below_its_linear_critical_speed():
    """S1002 on 60E1 1:40 (2dof scc): at 0.9 of the linear critical speed a small
    disturbance dies out and a large one settles into hunting on the flanges (a
    subcritical Hopf point: the contact point jumps at 0.22 mm, the equivalent conicity
    rises with the amplitude); the flange spring takes hold at the profiles' flange points
    (+-6.2 mm), which the run reaches and is held at.
    """
    config = load_config(model="2dof", contact="scc", wheel_profile="s1002",
                         rail_profile="60e1", **PERFECT)
    v_lin = hopf_speed(config).speed
    assert 25.0 < v_lin < 45.0, v_lin
    flange = wheel_rail.kernel_geometry(config).flange
    assert 0.0059 < flange[0] < 0.0065 and flange[1] == pytest.approx(-flange[0], abs=2e-5)
    small = trace(config.replace(speed=0.9 * v_lin), 20.0, 0.005, y0=0.0001)
    large = trace(config.replace(speed=0.9 * v_lin), 20.0, 0.005, y0=0.004)
    assert small.success and large.success
    assert np.abs(small.y[-400:]).max() < 0.2 * 0.0001
    amplitude = np.abs(large.y[-400:]).max()
    assert flange[0] < amplitude < flange[0] + 0.001, amplitude
    stepper = Stepper(config.replace(speed=0.9 * v_lin, initial_lateral_displacement=0.004))
    seen = False
    for _ in range(400):
        stepper.advance(50)
        seen |= stepper.snapshot().health.flange_contact
    assert seen and stepper.snapshot().health.valid


def test_profile_geometry_errors():
    """Each wrong combination: one ParameterError naming what to change."""
    base = load_config(model="2dof", **PERFECT)
    cases = [
        (dict(model="3dof", wheel_profile="s1002", rail_profile="60e1"), "2dof"),
        (dict(contact_geometry="seed", wheel_profile="s1002", rail_profile="60e1"),
         "s1002"),
        (dict(contact_geometry="cone_table", flange_model="geometry"), "flange_model"),
        (dict(contact_geometry="profiles", flange_model="geometry"), "no flange"),
    ]
    for changes, words in cases:
        with pytest.raises(ParameterError, match=words):
            pack(base.replace(**changes))


def test_leaving_the_table_holds_the_run():
    """A table of +-2 mm and a 3 mm start: the snapshot is invalid, the reason names the
    shift and lateral_shift_max.
    """
    config = load_config(model="2dof", contact_geometry="profiles", lateral_shift_max=0.002,
                         initial_lateral_displacement=0.003, **PERFECT)
    health = Stepper(config).snapshot().health
    assert not health.valid and "lateral_shift_max" in health.reason \
        and "3.00 mm" in health.reason


def test_equivalent_cones_beside_the_profile_model(tmp_path, capsys):
    """`critical-speed --equivalent-cone`: for the seed's cone all three are the seed's
    (tan gamma_e = lam); for S1002/60E1 the cone of tan gamma_e(3 mm) = 0.181 hunts well
    below the profile model and the JSON reads back; a bad amplitude exits 2 naming it.
    """
    import json

    from hunting_ros.analysis.critical_speed import equivalent_cones
    from hunting_ros.analysis.results import EquivalentCones
    from hunting_ros.cli import main

    seed = load_config(model="2dof", contact="scc", **PERFECT)
    cones = equivalent_cones(seed)
    assert cones.conicity == pytest.approx(seed.wheelset.lam, abs=1e-6)
    assert cones.centre_conicity == seed.wheelset.lam
    for other in (cones.cone, cones.centre_cone):
        assert other.speed == pytest.approx(cones.profiles.speed, rel=1e-4)
    out = tmp_path / "cones.json"
    assert main(["critical-speed", "--model", "2dof", "--contact", "scc", "--set",
                 "wheel_profile=s1002", "--set", "rail_profile=60e1", "--equivalent-cone",
                 "--json", str(out)]) == 0
    got = EquivalentCones.from_json(json.loads(out.read_text()))
    assert got.conicity == pytest.approx(0.181, abs=0.002)
    assert got.cone.speed < got.profiles.speed - 3.0
    assert "cone of tan gamma_e(3 mm)" in capsys.readouterr().out
    assert main(["critical-speed", "--equivalent-cone", "12"]) == 2
    assert "--equivalent-cone 12" in capsys.readouterr().err
