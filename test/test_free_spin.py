"""The 2dof-type wheelsets' free spin (issue 35, ``free_spin``, MODEL.md 17.5): DYTSI's
wheelsets spin freely (its BETA), so the creep forces' torques about each axle cancel.

Independent checks: on a profiles table at a large shift (the wheels' radii r_L, r_R
from the table, ``lookup.geometry_at``) the longitudinal creep forces' torques
r_L F_xL + r_R F_xR of each wheelset vanish with it (linear creep: exactly; the spin
speed's one unknown makes them so), and do not without; on the seed's cone, where the two
linear model is the same with it and without (the torques it removes are of second order).
"""

import numpy as np
import pytest

from hunting_ros.model.config.params import from_flat
from hunting_ros.model.vehicles.kernels import kernel_for
from hunting_ros.model.vehicles.layout import TRAILING, BogieState, Out
from hunting_ros.model.vehicles.pack import pack
from hunting_ros.model.wheel_rail.lookup import geometry_at

B = BogieState
PROFILES = {"contact_geometry": "profiles", "wheel_profile": "s1002", "rail_profile": "60e1"}


def _outputs(**changes):
    config = from_flat({"model": "bogie", "speed": 80.0, "track_irregularity": "none",
                        **changes})
    kernel = kernel_for(config)
    p = pack(config)
    s = np.zeros(kernel.n_state)
    s[B.Y1], s[B.VY1], s[B.YAW1], s[B.VYAW1] = 6e-3, 0.05, 1e-3, 0.2
    s[B.Y2], s[B.VYAW2] = -5e-3, -0.15
    ds, out = np.zeros(kernel.n_state), np.zeros(kernel.n_out)
    kernel.deriv(s, p, ds, out)
    return config, p, s, ds, out


@pytest.mark.parametrize("contact", ["scc", "dcc"])
def test_the_creep_torques_about_each_axle_cancel_on_a_table(contact):
    """S1002/60E1, wheelsets at 6 and -5 mm (radii apart by millimetres, their mean off
    r0): with free_spin the creep forces' torques about each axle sum to zero (1e-9 of
    either wheel's), without it they do not (the spin held at V / r_bar brakes both
    wheels).
    """
    residuals = {}
    for free in (False, True):
        config, p, s, _, out = _outputs(contact=contact, creep_law="linear", free_spin=free,
                                        **PROFILES)
        r0 = config.wheelset.r0
        for base, y in ((0, s[B.Y1]), (TRAILING, s[B.Y2])):
            rl, rr = geometry_at(p, y)[:2]
            left = (r0 + rl) * out[base + Out.FX_L]
            right = (r0 + rr) * out[base + Out.FX_R]
            residuals[free, base] = abs(left + right) / max(abs(left), abs(right))
            assert abs(left) > 1.0  # [N m]: the wheels do pull
    assert max(residuals[True, b] for b in (0, TRAILING)) < 1e-9
    assert min(residuals[False, b] for b in (0, TRAILING)) > 1e-3


@pytest.mark.parametrize("where", ["cone", "profiles"])
def test_it_leaves_the_linear_model_alone(where):
    """The torques it removes are of second order at the centred run (the radii's
    difference times the creepages; on symmetric profiles also the radii's mean offset and
    the levers' difference, both even or odd in y): the Jacobian at the centred equilibrium,
    so the linear critical speed, is the same with it and without, on the cone and on
    S1002/60E1; away from the centre it does change the derivative.
    """
    from hunting_ros.model.solve import linear

    table = PROFILES if where == "profiles" else {}
    j = {free: linear.jacobian(from_flat({"model": "bogie", "contact": "dcc",
                                          "track_irregularity": "none", "free_spin": free,
                                          **table}), 80.0)[0] for free in (False, True)}
    assert np.max(np.abs(j[True] - j[False])) < 1e-7 * np.max(np.abs(j[False]))
    *_, ds0, _ = _outputs(contact="dcc", **table)
    *_, ds1, _ = _outputs(contact="dcc", free_spin=True, **table)
    # at 6 mm: the wheelsets' accelerations change (on the cone by 1e-7 of them, the
    # radii's difference times the creepages; on the profiles by several per cent)
    accelerations = [B.VY1, B.VYAW1, B.VY2, B.VYAW2]
    change = np.max(np.abs(ds1 - ds0)) / np.max(np.abs(ds0[accelerations]))
    assert change > (1e-2 if where == "profiles" else 1e-8)
