"""
The bogie: two 2dof-type wheelsets in a frame (lateral, yaw, roll), the Cooperrider bogie.

docs/MODEL.md section 15. Each wheelset has the seed's 2DOF contact (``wheelset_2dof.
wheelset_contact``: every wheel through ``wheel_rail.wheel``, the flange spring, the
gravitational stiffness), on the track at its own distance; the primary suspension ties it
to the frame, the secondary ties the frame to a car body that runs straight on the centre
line. Small angles, linear springs and dampers, each a pair left and right:

- primary lateral (k1, D5) between the wheelset's centre and the frame at the axle's height,
  h1 below the frame's centre of mass; its deflection d_i = y_i - y_f - x_i psi_f - h1 phi_f
  with x_i = +b (leading), -b (trailing);
- primary longitudinal (k2) at +-s1: the yaw moment 2 k2 s1^2 (psi_i - psi_f);
- primary vertical (k3) at +-s1 of each wheelset: the frame's roll moment 2 k3 s1^2 phi_f
  each (the wheelsets' own roll, the cone's few microradians, left out);
- secondary lateral (k4, D2) at s2 above the frame's centre of mass: u = y_f - s2 phi_f;
- secondary vertical (k5, D1) at +-s3: the roll moment 2 s3^2 (k5 phi_f + D1 phi_f_dot);
- secondary yaw: the torsional spring k6 and longitudinal dampers D6 at +-s4.

The state is ``layout.BogieState`` (the leading wheelset in the wheelset's slots), the
outputs two wheelset blocks of ``layout.Out`` then ``layout.FrameOut``.
"""

from numba import njit

from ..config.packed import P
from ..track import track_at
from .layout import TRAILING, FrameOut, Out, bogie_values
from .wheelset_2dof import wheelset_contact


@njit(cache=True, inline="always")
def _wheelset(p, out, base, dcc, want_out, y, yaw, vy, vyaw, dist, weight, speed,
              roll_moment):
    """The rails' lateral force and yaw moment on one wheelset at ``dist`` (on the track:
    relative to the rails' alignment there, MODEL.md 9.2), its coefficient bounds, and its
    outputs' track values.
    """
    yt, dyt, ddyt = track_at(p, dist)
    y_r = y - yt
    vy_r = vy - speed * dyt
    (fy, fyr, grav_y, flange, creep_yaw, mz, mzr, gyro, f11, f22, f33, dphi,
     ddphi) = wheelset_contact(p, out, base, dcc, want_out, y_r, vy_r, yaw - dyt,
                               vyaw - speed * ddyt, weight, speed, roll_moment)
    if want_out:
        out[base + Out.TRACK_Y] = yt
    force = fy + fyr + grav_y - flange
    moment = creep_yaw + mz + mzr + gyro
    return force, moment, f11, f22, f33, dphi, ddphi, vy_r, ddyt


@njit(cache=True, inline="always")
def bogie_block(p, out, obase, dcc, want_out, y1, yaw1, vy1, vyaw1, y2, yaw2, vy2, vyaw2,
                yf, yawf, rollf, vyf, vyawf, vrollf, dist, weight, speed, act_y, act_yaw,
                cy, cyaw, croll, cvy, cvyaw, cvroll):
    """One bogie on the track under a car body (MODEL.md 15; the car, 17): its wheelsets'
    and frame's accelerations, and what its secondary suspension does to the frame. The car
    body's motion where this bogie's secondary acts: ``cy`` the lateral displacement of its
    secondary lateral springs' seat, ``cyaw``, ``croll`` its yaw and roll, and their rates
    ``cv*`` (all 0: a car body running straight, the bogie of ``equations_bogie``). The
    outputs go to the bogie's block at ``obase`` (its two Out blocks and its FrameOut
    slots). ``act_y``, ``act_yaw``: the actuators' force and torque on the leading
    wheelset.

    :returns: (ay1, ayaw1, ay2, ayaw2, ayf, ayawf, arollf, the secondary's lateral force,
        yaw moment and roll moment on the frame, f11, f22, f33 maxima)
    """
    b, h1, s1 = p[P.BG_B], p[P.BG_H1], p[P.BG_S1]
    mw, iwz = p[P.M], p[P.IZ]
    # the primary vertical springs' roll moment on each wheelset, the frame's reaction
    # (with load_transfer it moves load between the wheels, MODEL.md 17.3)
    m_wheelset = 2.0 * p[P.BG_K3] * s1 * s1 * rollf
    q1, m1, f11a, f22a, f33a, dphi1, ddphi1, vyr1, ddyt1 = _wheelset(
        p, out, obase, dcc, want_out, y1, yaw1, vy1, vyaw1, dist, weight, speed,
        m_wheelset)
    q2, m2, f11b, f22b, f33b, dphi2, ddphi2, vyr2, ddyt2 = _wheelset(
        p, out, obase + TRAILING, dcc, want_out, y2, yaw2, vy2, vyaw2, dist - 2.0 * b,
        weight, speed, m_wheelset)
    # primary lateral: deflections and the force on the frame (the wheelset gets -F)
    d1 = y1 - yf - b * yawf - h1 * rollf
    d2 = y2 - yf + b * yawf - h1 * rollf
    vd1 = vy1 - vyf - b * vyawf - h1 * vrollf
    vd2 = vy2 - vyf + b * vyawf - h1 * vrollf
    k1, c5 = 2.0 * p[P.BG_K1], 2.0 * p[P.BG_D5]  # the pair left and right
    fp1 = k1 * d1 + c5 * vd1
    fp2 = k1 * d2 + c5 * vd2
    # primary longitudinal: the yaw moments on the frame (the wheelset gets -M)
    kyaw = 2.0 * p[P.BG_K2] * s1 * s1
    mp1 = kyaw * (yaw1 - yawf)
    mp2 = kyaw * (yaw2 - yawf)
    # secondary lateral at s2 above the frame's centre of mass, to the car body's seat
    s2 = p[P.BG_S2]
    u = yf - s2 * rollf - cy
    vu = vyf - s2 * vrollf - cvy
    fs = -2.0 * (p[P.BG_K4] * u + p[P.BG_D2] * vu)
    # roll: primary vertical (two wheelsets) to the ground, secondary vertical to the car
    # body; yaw: secondary
    s3, s4 = p[P.BG_S3], p[P.BG_S4]
    kroll_p = 4.0 * p[P.BG_K3] * s1 * s1
    kroll_s = 2.0 * p[P.BG_K5] * s3 * s3
    croll_s = 2.0 * p[P.BG_D1] * s3 * s3
    cyaw_s = 2.0 * p[P.BG_D6] * s4 * s4
    rel_roll, rel_vroll = rollf - croll, vrollf - cvroll
    rel_yaw, rel_vyaw = yawf - cyaw, vyawf - cvyaw
    m_roll_s = -(kroll_s * rel_roll + croll_s * rel_vroll)
    m_yaw_s = -(p[P.BG_K6] * rel_yaw + cyaw_s * rel_vyaw)
    ay1 = (q1 - fp1 + act_y) / mw
    ay2 = (q2 - fp2) / mw
    ayaw1 = (m1 - mp1 + act_yaw) / iwz
    ayaw2 = (m2 - mp2) / iwz
    ayf = (fp1 + fp2 + fs) / p[P.BG_MF]
    ayawf = (b * (fp1 - fp2) + mp1 + mp2 + m_yaw_s) / p[P.BG_IFZ]
    # the vertical springs' preloads stay vertical at their rolled seats (MODEL.md 17.4)
    arollf = (h1 * (fp1 + fp2) - s2 * fs - kroll_p * rollf + m_roll_s
              + p[P.FRAME_PRELOAD_ROLL] * rollf) / p[P.BG_IFX]
    if want_out:
        out[obase + Out.AROLL] = dphi1 * (ay1 - speed * speed * ddyt1) + ddphi1 * vyr1 * vyr1
        out[obase + TRAILING + Out.AROLL] = (dphi2 * (ay2 - speed * speed * ddyt2)
                                             + ddphi2 * vyr2 * vyr2)
        out[obase + FrameOut.Y] = yf
        out[obase + FrameOut.YAW] = yawf
        out[obase + FrameOut.ROLL] = rollf
        out[obase + FrameOut.VY] = vyf
        out[obase + FrameOut.VYAW] = vyawf
        out[obase + FrameOut.VROLL] = vrollf
        out[obase + FrameOut.AY] = ayf
        out[obase + FrameOut.AYAW] = ayawf
        out[obase + FrameOut.AROLL] = arollf
        out[obase + FrameOut.CONTACT_Y1] = q1
        out[obase + FrameOut.CONTACT_YAW1] = m1
        out[obase + FrameOut.CONTACT_Y2] = q2
        out[obase + FrameOut.CONTACT_YAW2] = m2
        out[obase + FrameOut.DAMPING_POWER] = (c5 * (vd1 * vd1 + vd2 * vd2)
                                               + 2.0 * p[P.BG_D2] * vu * vu
                                               + cyaw_s * rel_vyaw * rel_vyaw
                                               + croll_s * rel_vroll * rel_vroll)
        out[obase + FrameOut.SPRING_ENERGY] = 0.5 * (
            k1 * (d1 * d1 + d2 * d2) + kyaw * ((yaw1 - yawf) ** 2 + (yaw2 - yawf) ** 2)
            + 2.0 * p[P.BG_K4] * u * u + p[P.BG_K6] * rel_yaw * rel_yaw
            + kroll_p * rollf * rollf + kroll_s * rel_roll * rel_roll)
    return (ay1, ayaw1, ay2, ayaw2, ayf, ayawf, arollf, fs, m_yaw_s, m_roll_s,
            max(f11a, f11b), max(f22a, f22b), max(f33a, f33b))


@njit(cache=True, inline="always")
def equations_bogie(s, p, out, dcc, want_out):
    """The bogie's state derivative (BogieState order) and, if ``want_out``, its outputs:
    one ``bogie_block`` under a car body that runs straight.

    :returns: (derivative tuple, f11, f22, f33): the largest creep coefficients of the four
        wheels (the integrator's stiffness bound)
    """
    speed = p[P.SPEED]
    (_x, y1, yaw1, _sp, _vx, vy1, vyaw1, _vsp, dist, y2, yaw2, vy2, vyaw2, yf, yawf, rollf,
     vyf, vyawf, vrollf) = bogie_values(s)
    weight = p[P.AXLE_MASS] * p[P.G_ACC] + p[P.W_EXT]  # each axle's share
    # the actuators (MODEL.md 14) act on the leading wheelset, the one cmd/ topics name
    (ay1, ayaw1, ay2, ayaw2, ayf, ayawf, arollf, _fs, _my, _mr, f11, f22, f33) = bogie_block(
        p, out, 0, dcc, want_out, y1, yaw1, vy1, vyaw1, y2, yaw2, vy2, vyaw2, yf, yawf,
        rollf, vyf, vyawf, vrollf, dist, weight, speed, p[P.ACT_LATERAL_FORCE],
        p[P.ACT_YAW_TORQUE], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    ds = (0.0, vy1, vyaw1, 0.0, 0.0, ay1, ayaw1, 0.0, speed, vy2, vyaw2, ay2, ayaw2, vyf,
          vyawf, vrollf, ayf, ayawf, arollf)
    return ds, f11, f22, f33
