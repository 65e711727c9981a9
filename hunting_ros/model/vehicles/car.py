"""
The car: a car body (lateral, yaw, roll) on two bogies of ``bogie.py``, DYTSI's Cooperrider
car in the lateral plane (docs/MODEL.md section 17).

Each bogie is ``bogie.bogie_block`` with its secondary suspension tied to the car body
instead of to a body running straight: at the bogie centre x_b = +L (leading), -L
(trailing), the secondary lateral springs' seat on the car body, h_c below its centre of
mass, moves by y_c + x_b psi_c + h_c phi_c; the secondary yaw spring and dampers act on
psi_f - psi_c, the secondary vertical springs on phi_f - phi_c. The car body takes the
reactions (the last term: the secondary vertical springs' preload m_c g, vertical at seats
v4 below the centre of mass, MODEL.md 17.4; 0 unless ``car_body_vertical_seat_depth`` set):

    m_c y_c''  = -(F_s1 + F_s2)
    I_cz psi_c'' = -L F_s1 + L F_s2 - M_psi,1 - M_psi,2
    I_cx phi_c'' = -h_c (F_s1 + F_s2) - M_phi,1 - M_phi,2 + m_c g v4 phi_c

(F_s the secondary lateral force on a frame, M its yaw and roll moments). The trailing
bogie's leading wheelset runs 2 L behind the leading one's. The state is
``layout.CarState`` (the leading bogie in the bogie's slots), the outputs the two bogies'
blocks then ``layout.CarOut``.
"""

from numba import njit

from ..config.packed import P
from .bogie import bogie_block
from .layout import TRAILING_BOGIE, CarOut, car_values


@njit(cache=True, inline="always")
def equations_car(s, p, out, dcc, want_out):
    """The car's state derivative (CarState order) and, if ``want_out``, its outputs.

    :returns: (derivative tuple, f11, f22, f33): the largest creep coefficients of the
        eight wheels (the integrator's stiffness bound)
    """
    speed = p[P.SPEED]
    (_x, y1, yaw1, _sp, _vx, vy1, vyaw1, _vsp, dist, y2, yaw2, vy2, vyaw2, yf, yawf, rollf,
     vyf, vyawf, vrollf, y3, yaw3, vy3, vyaw3, y4, yaw4, vy4, vyaw4, yf2, yawf2, rollf2,
     vyf2, vyawf2, vrollf2, yc, yawc, rollc, vyc, vyawc, vrollc) = car_values(s)
    half, hc = p[P.CAR_L], p[P.CAR_H]
    weight = p[P.AXLE_MASS] * p[P.G_ACC] + p[P.W_EXT]  # each axle's share
    seat1 = yc + half * yawc + hc * rollc
    vseat1 = vyc + half * vyawc + hc * vrollc
    seat2 = yc - half * yawc + hc * rollc
    vseat2 = vyc - half * vyawc + hc * vrollc
    (ay1, ayaw1, ay2, ayaw2, ayf, ayawf, arollf, fs1, my1, mr1, f11a, f22a,
     f33a) = bogie_block(p, out, 0, dcc, want_out, y1, yaw1, vy1, vyaw1, y2, yaw2, vy2,
                         vyaw2, yf, yawf, rollf, vyf, vyawf, vrollf, dist, weight, speed,
                         p[P.ACT_LATERAL_FORCE], p[P.ACT_YAW_TORQUE], seat1, yawc, rollc,
                         vseat1, vyawc, vrollc)
    (ay3, ayaw3, ay4, ayaw4, ayf2, ayawf2, arollf2, fs2, my2, mr2, f11b, f22b,
     f33b) = bogie_block(p, out, TRAILING_BOGIE, dcc, want_out, y3, yaw3, vy3, vyaw3, y4,
                         yaw4, vy4, vyaw4, yf2, yawf2, rollf2, vyf2, vyawf2, vrollf2,
                         dist - 2.0 * half, weight, speed, 0.0, 0.0, seat2, yawc, rollc,
                         vseat2, vyawc, vrollc)
    ayc = -(fs1 + fs2) / p[P.CAR_MC]
    ayawc = (half * (fs2 - fs1) - my1 - my2) / p[P.CAR_ICZ]
    arollc = (-hc * (fs1 + fs2) - mr1 - mr2 + p[P.BODY_PRELOAD_ROLL] * rollc) / p[P.CAR_ICX]
    ds = (0.0, vy1, vyaw1, 0.0, 0.0, ay1, ayaw1, 0.0, speed, vy2, vyaw2, ay2, ayaw2, vyf,
          vyawf, vrollf, ayf, ayawf, arollf, vy3, vyaw3, ay3, ayaw3, vy4, vyaw4, ay4, ayaw4,
          vyf2, vyawf2, vrollf2, ayf2, ayawf2, arollf2, vyc, vyawc, vrollc, ayc, ayawc,
          arollc)
    if want_out:
        out[CarOut.Y] = yc
        out[CarOut.YAW] = yawc
        out[CarOut.ROLL] = rollc
        out[CarOut.VY] = vyc
        out[CarOut.VYAW] = vyawc
        out[CarOut.VROLL] = vrollc
        out[CarOut.AY] = ayc
        out[CarOut.AYAW] = ayawc
        out[CarOut.AROLL] = arollc
    return ds, max(f11a, f11b), max(f22a, f22b), max(f33a, f33b)
