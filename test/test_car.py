"""The car (issue 35, vehicles/car.py): a car body on two bogies. Each bogie in it is the
bogie model; the suspension is internal (the rails' forces alone change the car's lateral
momentum and its yaw moment); a flanging run keeps its energy balance.
"""

import numpy as np
import pytest

from hunting_ros.model import load_config, simulate
from hunting_ros.model.solve import linear
from hunting_ros.model.vehicles.kernels import kernel_for
from hunting_ros.model.vehicles.layout import (
    CAR_PARTS,
    N_CAR_STATE,
    TRAILING_BOGIE,
    CarOut,
    FrameOut,
)
from hunting_ros.model.vehicles.layout import BogieState as B
from hunting_ros.model.vehicles.layout import CarState as C
from hunting_ros.model.vehicles.pack import pack

BOGIE = ("Y1", "YAW1", "Y2", "YAW2", "YF", "YAWF", "ROLLF", "VY1", "VYAW1", "VY2", "VYAW2",
         "VYF", "VYAWF", "VROLLF")
TRAILING = ("Y3", "YAW3", "Y4", "YAW4", "YF2", "YAWF2", "ROLLF2", "VY3", "VYAW3", "VY4",
            "VYAW4", "VYF2", "VYAWF2", "VROLLF2")
DAMPED = {"primary_lateral_damping": 4e3, "secondary_yaw_damping": 1.66669e5}


def _slot(name: str) -> int:
    return int(B[name]) if name in B.__members__ else int(C[name])


def test_the_car_parts_are_its_bodies_slots():
    """CAR_PARTS (a continuation's run started with one bogie hunting sets the other and
    the car body at rest by them): the three slices tile the state, each bogie's holds
    exactly its wheelsets' and frame's slots, the body's the car body's.
    """
    slots = {name: set(range(N_CAR_STATE)[CAR_PARTS[name]]) for name in CAR_PARTS}
    assert set.union(*slots.values()) == set(range(N_CAR_STATE))
    assert sum(map(len, slots.values())) == N_CAR_STATE
    assert {_slot(n) for n in BOGIE} <= slots["leading"] and {int(m) for m in B} <= slots[
        "leading"]
    assert {_slot(n) for n in TRAILING} == slots["trailing"]
    assert {int(m) for m in C if m.name.endswith("C")} == slots["body"]
    from hunting_ros.model.solve.periodic import Flow

    state = np.arange(1.0, N_CAR_STATE + 1.0)
    rested = Flow(load_config(model="car", contact="dcc")).at_rest(state, ("trailing", "body"))
    assert np.array_equal(rested != 0.0, [k in slots["leading"] for k in range(N_CAR_STATE)])
    assert state[0] == 1.0  # a copy
    with pytest.raises(ValueError, match="parts of a car, not of the bogie"):
        Flow(load_config(model="bogie", contact="dcc")).at_rest(state[:19], ("body",))


@pytest.mark.parametrize("which", [BOGIE, TRAILING])
def test_each_bogie_in_the_car_is_the_bogie_model(which):
    """The car's Jacobian restricted to either bogie's states equals the bogie model's (its
    carried mass half the car body), entry for entry; the car body's states couple into it.
    """
    car = load_config(model="car", contact="dcc", **DAMPED)
    bogie = load_config(model="bogie", contact="dcc", carried_mass=0.5 * car.car.car_body_mass,
                        **DAMPED)
    j_car, _, _ = linear.jacobian(car, 60.0)
    j_bogie, _, _ = linear.jacobian(bogie, 60.0)
    car_states = [int(s) for s in linear.reduced_states(car)]
    bogie_states = [int(s) for s in linear.reduced_states(bogie)]
    rows = [car_states.index(_slot(n)) for n in which]
    own = [bogie_states.index(int(B[n])) for n in BOGIE]
    block = j_car[np.ix_(rows, rows)]
    reference = j_bogie[np.ix_(own, own)]
    scale = np.max(np.abs(reference), axis=1, keepdims=True)
    assert np.max(np.abs(block - reference) / scale) < 1e-6
    body = [car_states.index(int(C[n])) for n in ("YC", "YAWC", "ROLLC")]
    assert np.max(np.abs(j_car[np.ix_(rows, body)])) > 10.0  # the car body is coupled [1/s^2]


def test_the_suspension_is_internal():
    """At a displaced, moving state the eight bodies' lateral accelerations times their
    masses sum to the rails' lateral forces, and their yaw moments about the car's centre
    (rotation plus the lateral forces' arms) to the rails' moments: the suspension's forces
    cancel between the bodies (1e-9 of the rails' force).
    """
    config = load_config(model="car", contact="dcc", speed=60.0, **DAMPED)
    kernel = kernel_for(config)
    p = pack(config)
    rng = np.random.default_rng(3)
    s = np.zeros(kernel.n_state)
    s[C.Y3:] = 1e-3 * rng.standard_normal(kernel.n_state - int(C.Y3))
    for name in ("Y1", "YAW1", "VY1", "VYAW1", "Y2", "YAW2", "VY2", "VYAW2", "YF", "YAWF",
                 "ROLLF", "VYF", "VYAWF", "VROLLF"):
        s[B[name]] = 1e-3 * rng.standard_normal()
    s[B.DIST] = 10.0
    ds, out = np.zeros(kernel.n_state), np.zeros(kernel.n_out)
    kernel.deriv(s, p, ds, out)
    bg, car = config.bogie, config.car
    mw, iw, mf, ifz = (bg.bogie_wheelset_mass, bg.bogie_wheelset_yaw_inertia, bg.frame_mass,
                       bg.frame_yaw_inertia)
    b, half = bg.semi_wheelbase, car.bogie_half_spacing
    wheelsets = ((B.VY1, B.VYAW1, half + b, 0, FrameOut.CONTACT_Y1, FrameOut.CONTACT_YAW1),
                 (B.VY2, B.VYAW2, half - b, 0, FrameOut.CONTACT_Y2, FrameOut.CONTACT_YAW2),
                 (C.VY3, C.VYAW3, -half + b, TRAILING_BOGIE, FrameOut.CONTACT_Y1,
                  FrameOut.CONTACT_YAW1),
                 (C.VY4, C.VYAW4, -half - b, TRAILING_BOGIE, FrameOut.CONTACT_Y2,
                  FrameOut.CONTACT_YAW2))
    force = moment = rails_force = rails_moment = 0.0
    for vy, vyaw, x, block, qy, qyaw in wheelsets:
        force += mw * ds[vy]
        moment += iw * ds[vyaw] + x * mw * ds[vy]
        rails_force += out[block + qy]
        rails_moment += out[block + qyaw] + x * out[block + qy]
    for vy, vyaw, x in ((B.VYF, B.VYAWF, half), (C.VYF2, C.VYAWF2, -half)):
        force += mf * ds[vy]
        moment += ifz * ds[vyaw] + x * mf * ds[vy]
    force += car.car_body_mass * ds[C.VYC]
    moment += car.car_body_yaw_inertia * ds[C.VYAWC]
    assert abs(rails_force) > 100.0
    assert abs(force - rails_force) < 1e-9 * abs(rails_force)
    assert abs(moment - rails_moment) < 1e-9 * (abs(rails_moment) + half * abs(rails_force))
    assert out[CarOut.AY] == ds[C.VYC]


def test_energy_balance_of_a_flanging_car():
    """DCC, 60 m/s, the leading wheelset 12 mm off: the kinetic energy of the eleven bodies
    plus both bogies' springs changes by the rails' work less both bogies' dampers'
    dissipation, to 1e-3 of the work (every damper acting).
    """
    config = load_config(model="car", contact="dcc", speed=60.0,
                         initial_lateral_displacement=0.012, time_step=2e-4,
                         secondary_vertical_damping=2e4, **DAMPED)
    run = simulate(config, 1.0)
    assert run.success
    x, out, t = run.states, run.outputs, run.t
    assert np.max(np.abs(out[:, 16])) > 0.0, "the run should flange"
    bg, car = config.bogie, config.car
    mw, iw = bg.bogie_wheelset_mass, bg.bogie_wheelset_yaw_inertia
    kinetic = 0.5 * (car.car_body_mass * x[:, C.VYC] ** 2
                     + car.car_body_yaw_inertia * x[:, C.VYAWC] ** 2
                     + car.car_body_roll_inertia * x[:, C.VROLLC] ** 2)
    energy = kinetic.copy()
    power = np.zeros(len(t))
    for block, ws, frame in ((0, (B.VY1, B.VYAW1, B.VY2, B.VYAW2), (B.VYF, B.VYAWF, B.VROLLF)),
                             (TRAILING_BOGIE, (C.VY3, C.VYAW3, C.VY4, C.VYAW4),
                              (C.VYF2, C.VYAWF2, C.VROLLF2))):
        vy1, vyaw1, vy2, vyaw2 = ws
        energy += 0.5 * (mw * (x[:, vy1] ** 2 + x[:, vy2] ** 2)
                         + iw * (x[:, vyaw1] ** 2 + x[:, vyaw2] ** 2)
                         + bg.frame_mass * x[:, frame[0]] ** 2
                         + bg.frame_yaw_inertia * x[:, frame[1]] ** 2
                         + bg.frame_roll_inertia * x[:, frame[2]] ** 2)
        energy += out[:, block + FrameOut.SPRING_ENERGY]
        power += (out[:, block + FrameOut.CONTACT_Y1] * x[:, vy1]
                  + out[:, block + FrameOut.CONTACT_YAW1] * x[:, vyaw1]
                  + out[:, block + FrameOut.CONTACT_Y2] * x[:, vy2]
                  + out[:, block + FrameOut.CONTACT_YAW2] * x[:, vyaw2]
                  - out[:, block + FrameOut.DAMPING_POWER])
    work = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(t))])
    gross = np.trapezoid(np.abs(power), t)
    assert gross > energy[0]
    assert np.abs(energy - energy[0] - work).max() < 1e-3 * gross


@pytest.mark.parametrize("model", ["bogie", "car"])
def test_the_preloads_roll_moments_are_the_weights_at_the_rolled_seats(model):
    """DYTSI's vertical springs push along z with the weight above them at seats that roll
    with the body (MODEL.md 17.4): the roll equations' stiffness changes by exactly
    m_c g v4 / I_cx on the car body and g (m_carried h_s - (m_carried + m_f) h_p) / I_fx on
    each frame (m_carried: the bogie's carried mass, on the car half the car body), and
    nothing else in the Jacobian moves.
    """
    seats = {"primary_vertical_seat_height": 0.6488,
             "secondary_vertical_seat_height": 0.9488}
    if model == "car":
        seats["car_body_vertical_seat_depth"] = 0.3096
    plain = load_config(model=model, contact="dcc", **DAMPED)
    seated = load_config(model=model, contact="dcc", **DAMPED, **seats)
    j0, _, _ = linear.jacobian(plain, 60.0)
    j1, _, _ = linear.jacobian(seated, 60.0)
    states = [int(s) for s in linear.reduced_states(plain)]
    bg, g = plain.bogie, plain.wheelset.g
    carried = 0.5 * plain.car.car_body_mass if model == "car" else bg.carried_mass
    frame = g * (carried * 0.9488 - (carried + bg.frame_mass) * 0.6488) / bg.frame_roll_inertia
    expected = np.zeros_like(j0)
    pairs = [(B.VROLLF, B.ROLLF, frame)]
    if model == "car":
        pairs += [(C.VROLLF2, C.ROLLF2, frame),
                  (C.VROLLC, C.ROLLC, plain.car.car_body_mass * g * 0.3096
                   / plain.car.car_body_roll_inertia)]
    for row, col, value in pairs:
        expected[states.index(int(row)), states.index(int(col))] = value
    assert abs(frame) > 1.0  # [1/s^2]: a change the check can see
    scale = np.max(np.abs(j0))
    assert np.max(np.abs((j1 - j0) - expected)) < 1e-9 * scale
