"""
The seed's simplified wheelset, 2DOF (y, psi): seed section 3 (Ahmadian-Yang form).

Compiled code on plain arrays (state: ``layout.State``, parameters: ``config.packed.P``,
outputs: ``layout.Out``), inlined into the per-case kernels of ``vehicles/kernels.py``: the state
derivative as a tuple and, when asked, in the same pass the normal loads, creep forces and
coefficients into ``out`` (what the node publishes is what the integrator used). Each
wheel through ``wheel_rail.wheel``. test/reference_kernels.py keeps the kernels as they
were before issue 13, and the tests hold these to them.
"""

import math

from numba import njit

from ..config.packed import P
from ..track import track_at
from ..wheel_rail.creep import LINEAR
from ..wheel_rail.flange import flange_spring
from ..wheel_rail.lookup import Geom, geometry_2dof, hermite, hertz_at, table_interval
from ..wheel_rail.wheel import coefficients, coefficients_at, creep_forces, load_root, shape_at
from .layout import Out, state_values, write_coefficients
from .suspension import damper_force


@njit(cache=True, inline="always")
def wheelset_contact(p, out, base, dcc, want_out, y_r, vy_r, yaw_r, vyaw_r, weight, speed,
                     roll_moment=0.0):
    """The rails' forces on one 2dof-type wheelset (lateral, yaw) on its track-relative
    motion y_r, y_r_dot, psi_r, psi_r_dot: both wheels through ``wheel_rail.wheel``, the
    flange spring (seed Eq. 19), the gravitational stiffness and the gyroscopic moment.
    ``weight``: what the axle carries [N]. Every vehicle built of such wheelsets (the 2dof,
    each wheelset of the bogie) calls this once per wheelset; with ``want_out`` the
    wheelset's outputs go to ``out[base + Out.*]`` (all but AROLL, which needs the
    wheelset's acceleration: the caller writes dphi (ay - V^2 y_t'') + ddphi vy_r^2).
    ``roll_moment``: the suspension's roll moment on the wheelset [N m] (the bogie's
    primary vertical springs), which with ``load_transfer`` moves load between the wheels
    (MODEL.md 17.3); equal loads W/2 without.

    :returns: (fy, fyr, grav_y, flange, creep_yaw, mz, mzr, gyro, f11, f22, f33, dphi,
        ddphi): the
        lateral creep forces of the two wheels, the normal loads' lateral part, the flange
        force, the longitudinal creep forces' yaw moment, the spin moments, the gyroscopic
        moment, and the largest creep coefficients (the integrator's stiffness bound); the
        caller sums them in its own order; dphi/dy and d2phi/dy2 of the roll
    """
    r0, lam, a = p[P.R0], p[P.LAM], p[P.A]
    kphi = p[P.KPHI]
    law = int(p[P.CREEP_LAW])
    normal = 0.0  # seed Eq. 13 with z_ddot = 0, no roll; not needed by the linear SCC rates
    if dcc or law != LINEAR or want_out:
        normal = 0.5 * weight / p[P.COS_DELTA0]
    spin = p[P.SW_SPIN]
    table = p[P.GEOM_N] > 0.0
    hertz = dcc and p[P.GEOM_HERTZ] > 0.5  # each wheel's ellipse from the table
    hl = hr = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    sc = 0.0  # the shared spin's parts cancel between equal wheels
    if table:  # the contact-geometry table (MODEL.md 12): per-wheel radii and levers
        iv = table_interval(p, y_r)
        rl, rr, al, ar, tm, g, phi, c, sd, dphi, ddphi = geometry_2dof(p, iv)
        if hertz:  # MODEL.md 12.1: per wheel
            sc = hermite(p, iv[0] + Geom.SC, iv[1] + Geom.SC, iv[4], iv[5], iv[6], iv[7])
            hl = hertz_at(p, iv, Geom.HL11)
            hr = hertz_at(p, iv, Geom.HR11)
    else:  # the seed's cone: contact fixed at +-a (the names as the table's)
        rl, rr, al, ar = lam * y_r, -lam * y_r, a, a
        tm = p[P.SIN_DELTA0] / p[P.COS_DELTA0]
        g = phi = kphi * y_r
        c, sd, dphi, ddphi = r0 + a * lam, 0.0, kphi, 0.0
    sin2 = 0.0
    if hertz:  # each wheel at the static load (one for both)
        root = load_root(normal)
        f11, f12, f22, f33, a_ax, b_ax = coefficients_at(root, hl)
        f11r, f12r, f22r, f33r, a_axr, b_axr = coefficients_at(root, hr)
    else:  # equal loads and one yaw angle: the right wheel's are the left one's
        sin2 = math.sin(yaw_r) ** 2 if dcc else 0.0
        f11, f12, f22, f33, a_ax, b_ax = coefficients(
            p, dcc, normal, shape_at(p, sin2, 1.0 - 2.0 * sin2, dcc), True)
        f11r, f12r, f22r, f33r, a_axr, b_axr = f11, f12, f22, f33, a_ax, b_ax
    # One set of formulas for both: with the seed's values above each is section 5's
    # expression to the bit (xi_xr = -xi_x, F_xR = -F_x, -(a F_x - a F_xR) = -2 a F_x), but
    # the normal loads' lateral part, whose product the seed groups otherwise.
    # lateral creepage, seed Eq. 27 linearised; roll rate from seed Eq. 22 when switched on
    roll_gain = 1.0 + p[P.SW_ROLL] * c * dphi
    xi_y = roll_gain * vy_r / speed - yaw_r
    # per wheel, seed Eq. 26 left and Eq. 29 right (the left mirrored).
    # The wheelset rolls freely at the centre (spin V / r_bar, r_bar the centred rolling
    # radius: r0 for the seed's, where this is its expression to the bit): a centred
    # contact off r0 brakes neither wheel, which with unequal f33 would turn the wheelset
    rbar = p[P.ROLLING_RADIUS]
    drbar = rbar - r0
    xi_x = -(al * vyaw_r / speed + (rl - drbar) / rbar)
    xi_xr = ar * vyaw_r / speed - (rr - drbar) / rbar
    # spin creepages, seed Eqs. 28, 31: the part the wheels share with opposite signs, sc,
    # cancels between equal coefficients (the seed's; 0 then)
    xi_sp = vyaw_r / speed + sd
    xi_sl = xi_sp - sc
    xi_sr = xi_sp + sc
    # each wheel through the wheel/rail interface (seed Eqs. 23-25, saturated per wheel);
    # the spin switch takes f12 and f22 out of the forces (not out of the coefficients)
    xi_x0, xi_xr0 = xi_x, xi_xr
    xi_x, xi_xr = free_spin(p, xi_x0, xi_xr0, f33, f33r, rl, rr)
    fx, fy, mz = creep_forces(p, law, normal, f11, spin * f12, spin * f22, f33, xi_x, xi_y,
                              xi_sl, speed)
    fxr, fyr, mzr = creep_forces(p, law, normal, f11r, spin * f12r, spin * f22r, f33r,
                                 xi_xr, xi_y, xi_sr, speed)
    flange = flange_spring(y_r, p[P.FLANGE_L], p[P.FLANGE_R], p[P.KR])  # seed Eq. 19
    # lateral parts of N_L, N_R (seed Eqs. 5-6); on a table the wheels' vertical loads
    # weight / 2 each times the contact slopes, the flange's among them (MODEL.md 12)
    if table:
        grav_y = -p[P.SW_GRAV] * weight * g
    else:
        grav_y = -p[P.SW_GRAV] * weight * kphi * y_r
    q_l = q_r = 0.5 * weight
    if p[P.SW_LOAD] > 0.5:  # MODEL.md 17.3: the wheels' loads from the roll balance
        # e_L Q_L - e_R Q_R = -(r0 F_lat + M_susp + I_y Omega psi_dot), Q_L + Q_R = W
        lateral = fy + fyr + grav_y - flange
        x = -(r0 * lateral + roll_moment + p[P.IY] * (speed / r0) * vyaw_r)
        q_l = (weight * ar + x) / (al + ar)
        q_r = weight - q_l
        normal_l, normal_r = q_l / p[P.COS_DELTA0], q_r / p[P.COS_DELTA0]
        if hertz:
            f11, f12, f22, f33, a_ax, b_ax = coefficients_at(load_root(normal_l), hl)
            f11r, f12r, f22r, f33r, a_axr, b_axr = coefficients_at(load_root(normal_r), hr)
        elif dcc:
            shape = shape_at(p, sin2, 1.0 - 2.0 * sin2, dcc)
            f11, f12, f22, f33, a_ax, b_ax = coefficients(p, dcc, normal_l, shape)
            f11r, f12r, f22r, f33r, a_axr, b_axr = coefficients(p, dcc, normal_r, shape)
        xi_x, xi_xr = free_spin(p, xi_x0, xi_xr0, f33, f33r, rl, rr)
        fx, fy, mz = creep_forces(p, law, normal_l, f11, spin * f12, spin * f22, f33, xi_x,
                                  xi_y, xi_sl, speed)
        fxr, fyr, mzr = creep_forces(p, law, normal_r, f11r, spin * f12r, spin * f22r,
                                     f33r, xi_xr, xi_y, xi_sr, speed)
        # the normal loads' lateral part with the loads apart: -(Q_L tan_L - Q_R tan_R)
        grav_y -= p[P.SW_GRAV] * (q_l - q_r) * tm
    mz, mzr = p[P.SW_MZ] * mz, p[P.SW_MZ] * mzr  # spin_moment false: DYTSI's, none
    gyro = -p[P.SW_GYRO] * p[P.IY] * (speed / r0) * dphi * vy_r
    if want_out:
        write_coefficients(out, base, 0, f11, f12, f22, f33, a_ax, b_ax)
        write_coefficients(out, base, 1, f11r, f12r, f22r, f33r, a_axr, b_axr)
        out[base + Out.N_L] = q_l / p[P.COS_DELTA0] if p[P.SW_LOAD] > 0.5 else normal
        out[base + Out.N_R] = q_r / p[P.COS_DELTA0] if p[P.SW_LOAD] > 0.5 else normal
        out[base + Out.FX_L] = fx
        out[base + Out.FY_L] = fy
        out[base + Out.MZ_L] = mz
        out[base + Out.FX_R] = fxr
        out[base + Out.FY_R] = fyr
        out[base + Out.MZ_R] = mzr
        out[base + Out.FLANGE] = flange
        out[base + Out.Z] = 0.0
        out[base + Out.VZ] = 0.0
        out[base + Out.ROLL] = phi
        out[base + Out.VROLL] = dphi * vy_r
        out[base + Out.AZ] = 0.0
        # wheel forces of the rails in the track frame (running safety): the normal loads'
        # lateral parts -N sin(delta0 + phi) left and +N sin(delta0 - phi) right
        # (linearised; they sum to grav_y), the flange force on the flanging wheel;
        # sum Y = m y_dd - the suspension's force - the actuator's
        sw = p[P.SW_GRAV]
        out[base + Out.Y_L] = fy - sw * q_l * (tm + g) - (flange if y_r > 0.0 else 0.0)
        out[base + Out.Y_R] = fyr + sw * q_r * (tm - g) - (flange if y_r < 0.0 else 0.0)
        out[base + Out.Q_L] = q_l
        out[base + Out.Q_R] = q_r
        out[base + Out.Y_REL] = y_r
        out[base + Out.YAW_REL] = yaw_r
        out[base + Out.VY_REL] = vy_r
        out[base + Out.VYAW_REL] = vyaw_r
    return (fy, fyr, grav_y, flange, -(al * fx - ar * fxr), mz, mzr, gyro, max(f11, f11r),
            max(f22, f22r), max(f33, f33r), dphi, ddphi)


@njit(cache=True, inline="always")
def free_spin(p, xi_x, xi_xr, f33, f33r, rl, rr):
    """The longitudinal creepages of a wheelset whose spin is free (``free_spin``, MODEL.md
    17.5): its spin speed's perturbation beta adds r_i beta / V to each wheel's, and with
    the spin's time constant I_y V / (sum f33 r_i^2) (ms) it settles where the creep
    forces' torques about the axle cancel, r_L F_xL + r_R F_xR = 0 (linear creep: exact);
    off, the spin stays V / r_bar (both creepages as given).
    """
    if p[P.SW_FREE_SPIN] < 0.5:
        return xi_x, xi_xr
    r0 = p[P.R0]
    wl, wr = (r0 + rl) * f33, (r0 + rr) * f33r
    u = -(wl * xi_x + wr * xi_xr) / (wl * (r0 + rl) + wr * (r0 + rr))
    return xi_x + (r0 + rl) * u, xi_xr + (r0 + rr) * u


@njit(cache=True, inline="always")
def equations_2dof(s, p, out, dcc, want_out):
    """Simplified 2DOF model (y, psi), seed section 3 with the switches of MODEL.md section 5.

    Linear trigonometry, constant x_dot = theta_dot = 0, equal static normal loads.
    Outputs into ``out`` only if ``want_out``; returns the creep coefficients f11, f22,
    f33 in force (the integrator's stiffness bound).
    """
    speed = p[P.SPEED]
    _x, y, yaw, _spin, _vx, vy, vyaw, _vspin, dist = state_values(s)
    # the rails' lateral alignment at the wheelset: contact, flange and gravity see the
    # motion relative to the track (MODEL.md 9.2), the suspension the absolute one
    yt, dyt, ddyt = track_at(p, dist)
    y_r = y - yt
    vy_r = vy - speed * dyt
    yaw_r = yaw - dyt
    vyaw_r = vyaw - speed * ddyt
    m, b = p[P.M], p[P.B]
    weight = m * p[P.G_ACC] + p[P.W_EXT]
    (fy, fyr, grav_y, flange, creep_yaw, mz, mzr, gyro, f11, f22, f33, dphi,
     ddphi) = wheelset_contact(p, out, 0, dcc, want_out, y_r, vy_r, yaw_r, vyaw_r, weight,
                               speed)
    susp_y = -2.0 * (p[P.KY] * y + p[P.CY] * vy)  # seed Eq. 17
    # seed Eq. 12, plus the actuator's lateral force (MODEL.md 14; 0 without)
    ay = (fy + fyr + susp_y + grav_y - flange + p[P.ACT_LATERAL_FORCE]) / m
    damper = damper_force(b * vyaw, p[P.C1], p[P.C2], p[P.C3], p[P.C4])  # V_psi = b psi_dot
    myaw = (creep_yaw + mz + mzr + gyro
            - 2.0 * p[P.KPSI] * b * b * yaw  # seed Eq. 18
            - 2.0 * b * damper + p[P.ACT_YAW_TORQUE])  # and the actuator's yaw torque
    # the derivative in State order: x, y, psi, theta, their rates, distance
    ds = (0.0, vy, vyaw, 0.0, 0.0, ay, myaw / p[P.IZ], 0.0, speed)  # seed Eq. 16, phi = 0
    if want_out:
        out[Out.AROLL] = dphi * (ay - speed * speed * ddyt) + ddphi * vy_r * vy_r
        out[Out.TRACK_Y] = yt
    return ds, f11, f22, f33
