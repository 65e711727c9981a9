"""Named indices of the wheelsets' state vector and outputs, and the tuple helpers.

The compiled kernels take plain float64 arrays; these enums (with ``config.packed.P`` and
``wheel_rail.lookup.Geom``) are the only place where positions are defined. Only
``model/`` indexes them (test/test_layers.py): the other layers use ``Stepper``'s setters
and named snapshots.
"""

from enum import IntEnum

from numba import njit


class State(IntEnum):
    """State vector of both models (the 2dof model holds x, theta and their rates at 0)."""

    X = 0  # longitudinal displacement from the nominal rolling position [m]
    Y = 1  # lateral displacement, REP 103 left positive [m]
    YAW = 2  # yaw angle psi [rad]
    SPIN = 3  # spin perturbation theta on top of Omega t [rad]
    VX = 4  # x_dot [m/s]
    VY = 5  # y_dot [m/s]
    VYAW = 6  # psi_dot [rad/s]
    VSPIN = 7  # theta_dot [rad/s]
    DIST = 8  # distance travelled along the track [m] (where the track alignment is read)


N_STATE = len(State)


class Out(IntEnum):
    """Quantities evaluated with the state derivative (forces, loads, coefficients)."""

    N_L = 0  # normal load, left wheel [N]
    N_R = 1
    FX_L = 2  # longitudinal creep force in the contact plane, left [N]
    FY_L = 3  # lateral creep force in the contact plane, left [N]
    MZ_L = 4  # spin moment about the contact normal, left [N m]
    FX_R = 5
    FY_R = 6
    MZ_R = 7
    F11_L = 8  # creep coefficients in use, left wheel (seed Eqs. 32-35)
    F12_L = 9
    F22_L = 10
    F33_L = 11
    F11_R = 12
    F12_R = 13
    F22_R = 14
    F33_R = 15
    FLANGE = 16  # flange force F_T, seed Eq. 19 [N]
    Z = 17  # vertical displacement from seed Eq. 21 [m]
    VZ = 18
    ROLL = 19  # roll angle phi from seed Eq. 22 [rad]
    VROLL = 20
    A_AX_L = 21  # Hertz semi-axis along the rolling direction, left [m]
    B_AX_L = 22  # Hertz semi-axis across the rail, left [m]
    A_AX_R = 23
    B_AX_R = 24
    AZ = 25  # z_ddot from seed Eq. 21 [m/s^2]
    AROLL = 26  # phi_ddot from seed Eq. 22 [rad/s^2]
    Y_L = 27  # lateral force of the rail on the left wheel, track frame [N] (EN 14363 Y)
    Y_R = 28
    Q_L = 29  # vertical force of the rail on the left wheel [N] (EN 14363 Q)
    Q_R = 30
    TRACK_Y = 31  # lateral alignment y_t of the rails at the wheelset [m]
    Y_REL = 32  # y - y_t: lateral displacement on the track [m]
    YAW_REL = 33  # psi - dy_t/ds: yaw angle to the track tangent [rad]
    VY_REL = 34  # d(y - y_t)/dt [m/s]
    VYAW_REL = 35  # d(psi - dy_t/ds)/dt [rad/s]


N_OUT = len(Out)


# the kernels read the state in State order, from an array or a tuple (the integrator's)
assert [int(v) for v in State] == list(range(9)), "state_values and the derivative tuples"


@njit(cache=True, inline="always")
def state_values(s):
    """x, y, psi, theta, x_dot, y_dot, psi_dot, theta_dot, distance (State order) of an
    array or a tuple.
    """
    return s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7], s[8]


@njit(cache=True, inline="always")
def store_values(a, values):
    """Write the N_STATE ``values`` (a tuple in State order) into the array ``a``."""
    for i in range(N_STATE):
        a[i] = values[i]


@njit(cache=True, inline="always")
def write_coefficients(out, offset, side, f11, f12, f22, f33, a_ax, b_ax):
    """One wheel's creep coefficients and semi-axes into the outputs of the wheelset whose
    block starts at ``offset`` (0, or the bogie's trailing wheelset's block).
    """
    base = offset + (Out.F11_L if side == 0 else Out.F11_R)
    axes = offset + (Out.A_AX_L if side == 0 else Out.A_AX_R)
    out[base] = f11
    out[base + 1] = f12
    out[base + 2] = f22
    out[base + 3] = f33
    out[axes] = a_ax
    out[axes + 1] = b_ax


# ----- the bogie (vehicles/bogie.py): the leading wheelset where a wheelset's values are,
# so that every driver, topic and reader of a wheelset reads the leading wheelset -----
class BogieState(IntEnum):
    """State vector of the bogie: State's nine slots (the leading wheelset's y, psi, their
    rates and the distance; x, theta and their rates held at 0), then the rest.
    """

    Y1 = State.Y  # leading wheelset, lateral [m]
    YAW1 = State.YAW  # leading wheelset, yaw [rad]
    VY1 = State.VY
    VYAW1 = State.VYAW
    DIST = State.DIST  # distance of the leading wheelset along the track [m]
    Y2 = 9  # trailing wheelset, lateral [m]
    YAW2 = 10  # trailing wheelset, yaw [rad]
    VY2 = 11
    VYAW2 = 12
    YF = 13  # frame, lateral [m]
    YAWF = 14  # frame, yaw [rad]
    ROLLF = 15  # frame, roll about +x (REP 103: the left side up) [rad]
    VYF = 16
    VYAWF = 17
    VROLLF = 18


N_BOGIE_STATE = 19
TRAILING = N_OUT  # the trailing wheelset's outputs: Out's slots from this offset


class FrameOut(IntEnum):
    """The bogie's outputs after its two wheelsets' blocks of Out."""

    Y = 2 * N_OUT  # frame lateral [m]
    YAW = 2 * N_OUT + 1
    ROLL = 2 * N_OUT + 2
    VY = 2 * N_OUT + 3
    VYAW = 2 * N_OUT + 4
    VROLL = 2 * N_OUT + 5
    AY = 2 * N_OUT + 6  # frame accelerations from the equations (the IMUs' input)
    AYAW = 2 * N_OUT + 7
    AROLL = 2 * N_OUT + 8
    CONTACT_Y1 = 2 * N_OUT + 9  # the rails' lateral force on the leading wheelset [N]
    CONTACT_YAW1 = 2 * N_OUT + 10  # and their yaw moment on it [N m]
    CONTACT_Y2 = 2 * N_OUT + 11
    CONTACT_YAW2 = 2 * N_OUT + 12
    DAMPING_POWER = 2 * N_OUT + 13  # power the suspension's dampers dissipate [W]
    SPRING_ENERGY = 2 * N_OUT + 14  # energy stored in the suspension's springs [J]


N_BOGIE_OUT = 2 * N_OUT + len(FrameOut)
assert [int(v) for v in FrameOut] == list(range(2 * N_OUT, N_BOGIE_OUT))


@njit(cache=True, inline="always")
def bogie_values(s):
    """The 19 values of a bogie state (array or tuple) as a tuple, in BogieState order."""
    return (s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7], s[8], s[9], s[10], s[11],
            s[12], s[13], s[14], s[15], s[16], s[17], s[18])


@njit(cache=True, inline="always")
def store_bogie(a, values):
    """Write the 19 ``values`` of a bogie state into the array ``a``."""
    for i in range(N_BOGIE_STATE):
        a[i] = values[i]


# ----- the car (vehicles/car.py): a car body on two bogies; the leading bogie where the
# bogie's values are (so every reader of a bogie reads the leading one), then the trailing
# bogie's, then the car body's -----
class CarState(IntEnum):
    """State vector of the car: BogieState's 19 slots for the leading bogie, the trailing
    bogie's wheelsets (3 leading, 4 trailing) and frame, then the car body.
    """

    Y3 = 19  # trailing bogie, leading wheelset, lateral [m]
    YAW3 = 20
    VY3 = 21
    VYAW3 = 22
    Y4 = 23  # trailing bogie, trailing wheelset
    YAW4 = 24
    VY4 = 25
    VYAW4 = 26
    YF2 = 27  # trailing bogie frame: lateral, yaw, roll, and their rates
    YAWF2 = 28
    ROLLF2 = 29
    VYF2 = 30
    VYAWF2 = 31
    VROLLF2 = 32
    YC = 33  # car body: lateral [m], yaw, roll [rad], and their rates
    YAWC = 34
    ROLLC = 35
    VYC = 36
    VYAWC = 37
    VROLLC = 38


N_CAR_STATE = 39
CAR_PARTS = {  # the car's state slots by body group (a run started with one bogie hunting)
    "leading": slice(0, N_BOGIE_STATE),  # the leading bogie (its wheelsets and frame)
    "trailing": slice(N_BOGIE_STATE, int(CarState.YC)),
    "body": slice(int(CarState.YC), N_CAR_STATE),
}
TRAILING_BOGIE = N_BOGIE_OUT  # the trailing bogie's outputs: the bogie's from this offset
#                               (its two Out blocks, then its FrameOut slots)


class CarOut(IntEnum):
    """The car's outputs after its two bogies' blocks."""

    Y = 2 * N_BOGIE_OUT  # car body lateral [m]
    YAW = 2 * N_BOGIE_OUT + 1
    ROLL = 2 * N_BOGIE_OUT + 2
    VY = 2 * N_BOGIE_OUT + 3
    VYAW = 2 * N_BOGIE_OUT + 4
    VROLL = 2 * N_BOGIE_OUT + 5
    AY = 2 * N_BOGIE_OUT + 6  # car body accelerations from the equations
    AYAW = 2 * N_BOGIE_OUT + 7
    AROLL = 2 * N_BOGIE_OUT + 8


N_CAR_OUT = 2 * N_BOGIE_OUT + len(CarOut)
assert [int(v) for v in CarOut] == list(range(2 * N_BOGIE_OUT, N_CAR_OUT))


@njit(cache=True, inline="always")
def car_values(s):
    """The 39 values of a car state (array or tuple) as a tuple, in CarState order."""
    return (s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7], s[8], s[9], s[10], s[11],
            s[12], s[13], s[14], s[15], s[16], s[17], s[18], s[19], s[20], s[21], s[22],
            s[23], s[24], s[25], s[26], s[27], s[28], s[29], s[30], s[31], s[32], s[33],
            s[34], s[35], s[36], s[37], s[38])


@njit(cache=True, inline="always")
def store_car(a, values):
    """Write the 39 ``values`` of a car state into the array ``a``."""
    for i in range(N_CAR_STATE):
        a[i] = values[i]
