"""The wheels' load transfer of the 2dof-type wheelsets (issue 35, ``load_transfer``,
MODEL.md 17.3): each wheelset's wheel loads from its roll balance.

Independent check: a wheelset in quasi-static roll equilibrium (its roll inertia times the
kinematic roll acceleration neglected) about its centre, with the rails' vertical loads
Q_L, Q_R at the contacts' levers e_L, e_R, their lateral forces Y_L, Y_R at r0 below the
axle, the suspension's roll moment M_s (the bogie's primary vertical springs: 2 k3 s1^2
phi_f on each wheelset) and the spinning wheelset's gyroscopic moment (a frame that yaws
with it but does not spin: I_x phi_dd = M_x + I_y Omega psi_dot, Omega = V / r0):
e_L Q_L - e_R Q_R + r0 (Y_L + Y_R) + M_s + I_y Omega psi_dot = 0 and Q_L + Q_R = W.
"""

import numpy as np
import pytest

from hunting_ros.model.config.params import from_flat
from hunting_ros.model.vehicles.kernels import kernel_for
from hunting_ros.model.vehicles.layout import TRAILING, BogieState, Out
from hunting_ros.model.vehicles.pack import axle_mass, pack

B = BogieState


def _bogie_outputs(**changes):
    config = from_flat({"model": "bogie", "contact": "scc", "speed": 60.0,
                        "track_irregularity": "none", **changes})
    kernel = kernel_for(config)
    p = pack(config)
    s = np.zeros(kernel.n_state)
    s[B.Y1], s[B.VY1], s[B.YAW1], s[B.VYAW1] = 3e-3, 0.05, 1e-3, 0.2
    s[B.Y2], s[B.VYAW2] = -2e-3, -0.15
    s[B.ROLLF] = 2e-3
    ds, out = np.zeros(kernel.n_state), np.zeros(kernel.n_out)
    kernel.deriv(s, p, ds, out)
    return config, s, out


@pytest.mark.parametrize("law", ["linear", "shen_hedrick_elkins"])
def test_each_wheelsets_loads_close_its_roll_balance(law):
    """Both wheelsets of a displaced, yawing bogie with a rolled frame (SCC on the seed's
    cone): Q_L + Q_R = W to 1e-9; the loads are found from the lateral forces before the
    transfer changes them, so the balance's residual is r0 times that change: with linear
    creep (coefficients and creep forces independent of the load) exactly the normal
    loads' lateral part, -r0 (Q_L - Q_R) tan(delta0), to 1e-9 of the largest term; with
    SHE (the creep forces saturate at each wheel's own load) within 10 % of the loads'
    moment e (Q_L - Q_R). The transfer's direction is the moments': the suspension's and
    the gyroscopic one's take load off the left wheel when positive.
    """
    config, s, out = _bogie_outputs(load_transfer=True, creep_law=law)
    bg = config.bogie
    weight = axle_mass(config) * config.wheelset.g
    r0, iy = config.wheelset.r0, bg.bogie_wheelset_spin_inertia
    omega = config.operating.speed / r0
    tan_d0 = config.wheelset.lam  # the seed's cone: tan(delta0) = lam
    m_s = 2.0 * bg.primary_vertical_stiffness * bg.primary_lever ** 2 * s[B.ROLLF]
    e = config.wheelset.a  # the seed's cone: contacts at +-a
    for base, vyaw in ((0, s[B.VYAW1]), (TRAILING, s[B.VYAW2])):
        q_l, q_r = out[base + Out.Q_L], out[base + Out.Q_R]
        y_l, y_r = out[base + Out.Y_L], out[base + Out.Y_R]
        assert q_l + q_r == pytest.approx(weight, rel=1e-9)
        terms = (e * q_l, -e * q_r, r0 * (y_l + y_r), m_s, iy * omega * vyaw)
        residual = sum(terms)
        if law == "linear":
            assert residual == pytest.approx(-r0 * (q_l - q_r) * tan_d0,
                                             abs=1e-9 * max(map(abs, terms)))
        else:
            assert abs(residual) < 0.1 * abs(e * (q_l - q_r))
        assert abs(q_l - q_r) > 1e-3 * weight  # a transfer there is
        if abs(r0 * (y_l + y_r)) < 0.5 * abs(m_s + iy * omega * vyaw):  # the moments lead
            assert np.sign(q_l - q_r) == -np.sign(m_s + iy * omega * vyaw)


def test_without_it_the_wheels_share_the_load():
    """load_transfer false (the default): Q_L = Q_R = W/2 whatever the motion."""
    config, _, out = _bogie_outputs()
    weight = axle_mass(config) * config.wheelset.g
    for base in (0, TRAILING):
        assert out[base + Out.Q_L] == out[base + Out.Q_R] == pytest.approx(0.5 * weight)


def _turn(axis: int, angle: float) -> np.ndarray:
    """The rotation by ``angle`` about the coordinate axis ``axis`` (0 x, 1 y, 2 z)."""
    c, s = np.cos(angle), np.sin(angle)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    out = np.eye(3)
    out[i, i] = out[j, j] = c
    out[i, j], out[j, i] = -s, s
    return out


def test_the_gyroscopic_roll_moment_is_the_spin_inertias():
    """Independent reference for the I_y Omega psi_dot above, and against DYTSI's
    (I_y - I_z) Omega psi_dot (MODEL.md 17.6): the Newton-Euler equation of a rigid body,
    the moment about its centre tau = dH/dt with H = R I R^T omega in the track frame
    (x forward, y left, z up), for an axisymmetric wheelset (I_x = I_z, the bogie's 678,
    I_y its spin inertia 80 kg m^2: DYTSI's) turned by R = Rz(psi) Rx(phi) Ry(Omega t),
    rolling forward at Omega = V / r0 (125 m/s), hunting in yaw and roll at 5 Hz by
    1e-4 rad. The moment's component on the yawed wheelset's roll axis Rz(psi) x is
    I_x phi_dd - I_y Omega psi_dot to second order in the angles (4e-8 of the gyroscopic
    term here); DYTSI's term is off by I_z Omega psi_dot, 8.5 times the moment itself
    and of the other sign. The yaw component is I_z psi_dd + I_y Omega phi_dot (the yaw
    equation's gyroscopic term, MODEL.md 3).
    """
    config = from_flat({"model": "bogie", "contact": "scc", "speed": 125.0})
    i_x = i_z = config.bogie.bogie_wheelset_yaw_inertia
    i_y = config.bogie.bogie_wheelset_spin_inertia
    assert (i_x, i_y) == (678.0, 80.0)  # DYTSI's CooperriderOrthogonalModel.cpp
    omega = config.operating.speed / config.wheelset.r0
    w, amp = 2 * np.pi * 5.0, 1e-4
    inertia = np.diag([i_x, i_y, i_z])

    def angles(t):  # psi, phi, theta and their rates and accelerations
        return ((amp * np.sin(w * t), amp * w * np.cos(w * t), -amp * w * w * np.sin(w * t)),
                (amp * np.sin(w * t + 0.7), amp * w * np.cos(w * t + 0.7),
                 -amp * w * w * np.sin(w * t + 0.7)),
                (omega * t, omega, 0.0))

    def momentum(t):
        (psi, dpsi, _), (phi, dphi, _), (theta, dtheta, _) = angles(t)
        yawed, rolled = _turn(2, psi), _turn(2, psi) @ _turn(0, phi)
        turn = rolled @ _turn(1, theta)
        rate = dpsi * np.array([0.0, 0.0, 1.0]) + dphi * yawed[:, 0] + dtheta * rolled[:, 1]
        return turn @ inertia @ turn.T @ rate

    h = 1e-5
    roll_err, dytsi_err, yaw_err, gyro = [], [], [], []
    for t in np.linspace(0.0, 0.2, 41):
        moment = (momentum(t + h) - momentum(t - h)) / (2 * h)
        (psi, dpsi, ddpsi), (_, dphi, ddphi), _ = angles(t)
        roll_axis = _turn(2, psi)[:, 0]
        roll = moment @ roll_axis
        gyro.append(abs(i_y * omega * dpsi))
        roll_err.append(abs(roll - (i_x * ddphi - i_y * omega * dpsi)))
        dytsi_err.append(abs(roll - (i_x * ddphi - (i_y - i_z) * omega * dpsi)))
        yaw_err.append(abs(moment[2] - (i_z * ddpsi + i_y * omega * dphi)))
    scale = max(gyro)  # 59 N m
    assert max(roll_err) < 1e-6 * scale  # seen 4e-8
    assert max(yaw_err) < 1e-6 * scale
    # DYTSI's roll moment is off by I_z Omega psi_dot, I_z / I_y = 8.5 times the moment
    assert np.allclose(dytsi_err, np.array(gyro) * i_z / i_y, rtol=1e-6, atol=1e-6 * scale)
