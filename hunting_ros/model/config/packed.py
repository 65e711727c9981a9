"""The packed parameter vector the compiled kernels read (``P``): the schema's slots in
schema order, then the slots derived from the configuration (``DERIVED_SLOTS``), then the
tables appended after them (track, contact geometry). Filled by ``vehicles.pack``.
"""

from enum import IntEnum

from .schema import packed_slots

# the DCC shape table (wheel_rail.hertz.shape_table) in the packed vector: each of the six
# functions of sin^2(psi) as a polynomial of this degree (in powers of t, shape_series)
SHAPE_FUNCTIONS = ("F11", "F12", "F22", "F33", "m", "n")
SHAPE_DEGREE = 8
SHAPE_SIZE = len(SHAPE_FUNCTIONS) * (SHAPE_DEGREE + 1)

# Packed-vector slots computed from the configuration, not parameters themselves
# (pack.pack fills them); the parameter slots come first, from the schema's `slot`s.
DERIVED_SLOTS = (
    ("HERTZ_K12", "K1 + K2, seed Eqs. 40-41 [1/Pa]"),
    ("HERTZ_K3", "A + B, seed Eq. 42 [1/m]"),
    ("HERTZ_D1", "1/R_w - 1/R'_w, wheel curvature difference [1/m]"),
    ("HERTZ_D2", "1/R_r - 1/R'_r, rail curvature difference [1/m]"),
    ("SHEAR", "combined shear modulus G, seed Eq. 36 [Pa]"),
    ("DELTA0", "contact angle of the conical tread, atan(lam) [rad]"),
    ("SIN_DELTA0", "sin(DELTA0) [-]"),
    ("COS_DELTA0", "cos(DELTA0) [-]"),
    ("KPHI", "roll per lateral displacement lam/(a - lam r0), seed Eq. 22 [1/m]"),
    ("CZ", "lam a/(a - lam r0)^2 of seed Eq. 21 [1/m]"),
    ("TRACK_N", "samples of the track table appended after the slots (0: perfect track)"),
    ("TRACK_GRID", "distance between the track table's samples [m]"),
    ("STATIC_SCALE", "Hertz scale of seed Eqs. 38-39 at the static wheel load (m g + W) / "
                     "(2 cos delta0) [m]: the DCC kernels' first pass (pack.set_axle_load)"),
    ("STATIC_SCALE_LOAD", "the W_EXT STATIC_SCALE holds for (any other: computed afresh)"),
    ("SHAPE_UMAX", "sin^2(psi) up to which the shape table holds (0: the formulas)"),
    ("SHAPE_TSCALE", "2 / SHAPE_UMAX: sin^2(psi) to the table's variable t + 1"),
    ("GEOM_N", "nodes of the contact-geometry table appended after the track table (0: "
               "the seed's cone formulas); a jump of the geometry is two nodes at one shift"),
    ("GEOM_Y0", "the table's first lateral shift [m]"),
    ("GEOM_RATE", "1 / the width of the table's lookup buckets (the rows' spacing) [1/m]"),
    ("GEOM_BUCKETS", "lookup buckets of the table: for each, the node it starts in"),
    ("GEOM_OFF", "index of the table in the packed vector"),
    ("GEOM_HERTZ", "1: DCC takes each wheel's Hertz ellipse from the table's HL*/HR* columns "
                   "(the profiles' curvatures, MODEL.md 12.1); 0: the seed's constants"),
    ("FLANGE_L", "lateral shift beyond which the flange spring k_r acts on the left "
                 "wheel: delta, or the table's flange point [m]"),
    ("FLANGE_R", "and on the right wheel (negative) [m]"),
    ("ROLLING_RADIUS", "the centred rolling radius, Omega = V / it: r0, or on a table the "
                       "mean of its centre row's radii [m]"),
    ("REFINE", "RK4 steps whose reach meets a break of the contact geometry are split into "
               "this many (0 or 1: none; periodic.Flow's own copy of the vector only)"),
    ("BREAKS_N", "breaks (REFINE): sorted distinct shifts y, at BREAKS_OFF"),
    ("BREAKS_OFF", "index of the BREAKS_N breaks in the packed vector"),
    ("ACT_LATERAL_FORCE", "lateral force the wheelset's actuator applies [N] "
                          "(actuators.py; set while running, 0 without)"),
    ("ACT_YAW_TORQUE", "yaw torque the wheelset's actuator applies [N m]"),
    ("AXLE_MASS", "mass whose weight one axle carries [kg]: the wheelset's M, or for the bogie "
                  "its wheelset plus half the frame and half the carried car body"),
    ("FRAME_PRELOAD_ROLL", "the vertical springs' preloads' roll moment on a bogie frame per "
                           "radian of its roll, g (m_carried h_s - (m_carried + m_f) h_p) "
                           "[N m/rad] (MODEL.md 17.4; 0 with the seat heights 0)"),
    ("BODY_PRELOAD_ROLL", "and on the car body, m_c g v4 [N m/rad]"),
    ("YAW_LIFT", "c of the yaw's lift -c (sec(psi) - 1) in the 3dof: lam a (seed Eq. 21), "
                 "on a table tan(gamma) e at the centre [m]"),
) + tuple((f"SHAPE_{i}", "coefficient of the shape table (hertz.shape_table)")
          for i in range(SHAPE_SIZE))


# The packed parameter vector read by the kernels (built by ``pack.pack``): the schema's
# slots in schema order (SPEED, W_EXT, M, ..., a choice as its index: MODEL = 1 for 3dof,
# 2 for the bogie,
# DCC = 1 for dcc), then DERIVED_SLOTS. A track irregularity's table (y_t, dy_t/ds,
# d2y_t/ds2, TRACK_N samples each, model/track.py) follows at index N_PARAM, then the
# contact-geometry table at GEOM_OFF (model/kernel_table.KernelGeometry.packed): per node the
# values of the columns of Geom, then their slopes d/dy (GEOM_N nodes), then the nodes'
# shifts, then per lookup bucket the index of the node it starts in (GEOM_BUCKETS), then
# per node the inverse width of the interval it starts, then per node that interval's
# quintics of C2_COLUMNS (QUINTIC coefficients).
P = IntEnum("P", [s.slot for s in packed_slots()] + [name for name, _ in DERIVED_SLOTS],
            module=__name__, qualname="P", start=0)


N_PARAM = len(P)
