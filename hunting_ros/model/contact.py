"""
Wheel/rail contact: Hertz ellipse and Kalker creep coefficients, seed Eqs. 32-47.

Scalar functions compiled with numba so the equations of motion can call them at every
evaluation (dynamic creep coefficients, DCC); they are plain callables from Python too.
The exact Hertz coefficients use complete elliptic integrals by the arithmetic-geometric
mean, checked against ``scipy.special`` in the tests.
"""

import math

import numpy as np
from numba import njit

# seed Table 1: C_ij = c1 (b/a)^c2 + c3, nu = 0.28, valid for 0.1 <= b/a <= 1
KALKER_FIT = {
    "C11": (1.2460, -0.8524, 2.9650),
    "C22": (1.6650, -0.8238, 2.0310),
    "C23": (0.8630, -1.2200, 0.6391),
    "C33": (0.7695, 1.0080, 0.4180),
}
KALKER_FIT_RANGE = (0.1, 1.0)  # b/a range of Kalker's table behind the fits
KALKER_FIT_NU = 0.28


@njit(cache=True)
def hertz_m_fit(theta_deg):
    """Hertz coefficient m, seed Eq. 46 (theta in degrees, MODEL.md E6)."""
    return 37.44 * theta_deg ** -0.7236 - 0.451  # seed Eq. 46


@njit(cache=True)
def hertz_n_fit(theta_deg):
    """Hertz coefficient n, seed Eq. 47 (theta in degrees, MODEL.md E6)."""
    return 0.3626 * math.exp(0.0113 * theta_deg) - 0.259 * math.exp(-0.107 * theta_deg)


@njit(cache=True)
def ellipke(msq):
    """Complete elliptic integrals K(m), E(m) with parameter m = e^2 (AGM)."""
    a = 1.0
    b = math.sqrt(1.0 - msq)
    c = math.sqrt(msq)
    total = 0.5 * c * c  # 2^(n-1) c_n^2 at n = 0
    weight = 0.5
    for _ in range(40):
        if abs(c) < 1e-17:
            break
        c = 0.5 * (a - b)
        a, b = 0.5 * (a + b), math.sqrt(a * b)
        weight *= 2.0
        total += weight * c * c
    k = math.pi / (2.0 * a)
    return k, k * (1.0 - total)


@njit(cache=True)
def _cos_theta_of(esq):
    # (B - A)/(A + B) of an ellipse with eccentricity^2 esq (Johnson, Contact Mechanics 3.4)
    k, e = ellipke(esq)
    return ((2.0 - esq) * e - 2.0 * (1.0 - esq) * k) / (esq * e)


@njit(cache=True)
def hertz_mn_exact(theta_deg):
    """Hertz coefficients m, n from complete elliptic integrals (checks seed Eqs. 46-47)."""
    target = math.cos(math.radians(theta_deg))
    if target <= 1e-12:
        return 1.0, 1.0
    lo, hi = 0.0, 1.0
    for _ in range(80):  # bisection on e^2; cos(theta) rises monotonically with e
        mid = 0.5 * (lo + hi)
        if mid <= 0.0 or _cos_theta_of(mid) < target:
            lo = mid
        else:
            hi = mid
    esq = 0.5 * (lo + hi)
    _, e_int = ellipke(esq)
    m = (2.0 * e_int / (math.pi * (1.0 - esq))) ** (1.0 / 3.0)
    return m, m * math.sqrt(1.0 - esq)


@njit(cache=True)
def hertz_theta_deg(yaw, k3, d1, d2):
    """Hertz angle theta [deg], seed Eq. 43 with K4 = B - A of seed Eq. 44 (corrected)."""
    return hertz_theta_deg_cos2(math.cos(2.0 * yaw), k3, d1, d2)


@njit(cache=True)
def hertz_theta_deg_cos2(cos2yaw, k3, d1, d2):
    """:func:`hertz_theta_deg` from cos(2 psi) (the 3dof has sin and cos of psi at hand)."""
    # CORRECTED seed Eq. 44: square root and differences 1/R - 1/R' (standard B - A)
    k4 = 0.5 * math.sqrt(max(d1 * d1 + d2 * d2 + 2.0 * d1 * d2 * cos2yaw, 0.0))
    return math.degrees(math.acos(min(k4 / k3, 1.0)))  # seed Eq. 43


@njit(cache=True)
def hertz_semi_axes(normal_load, yaw, k12, k3, d1, d2, exact):
    """Hertz semi-axes (a along rolling, b across), seed Eqs. 38-39 [m].

    :param normal_load: wheel normal load N [N]; a lifted wheel (N <= 0) has no patch
    :param yaw: angle between the principal planes, the yaw angle psi [rad]
    :param k12: K1 + K2 [1/Pa]; :param k3: A + B [1/m]
    :param d1: 1/R_w - 1/R'_w; :param d2: 1/R_r - 1/R'_r [1/m]
    :param exact: m, n from elliptic integrals instead of seed Eqs. 46-47
    """
    if normal_load <= 0.0:
        return 0.0, 0.0
    m, n = hertz_shape(yaw, k3, d1, d2, exact)
    scale = hertz_scale(normal_load, k12, k3)
    return m * scale, n * scale


@njit(cache=True)
def hertz_scale(normal_load, k12, k3):
    """[3 pi N (K1 + K2) / (4 K3)]^(1/3) of seed Eqs. 38-39 [m] (a cube root: cheaper
    than the power and as exact).
    """
    return np.cbrt(3.0 * math.pi * normal_load * k12 / (4.0 * k3))


@njit(cache=True)
def hertz_shape(yaw, k3, d1, d2, exact):
    """Hertz m, n at yaw angle ``yaw``: the ellipse's shape, which does not depend on N."""
    return hertz_shape_cos2(math.cos(2.0 * yaw), k3, d1, d2, exact)


@njit(cache=True)
def hertz_shape_cos2(cos2yaw, k3, d1, d2, exact):
    """:func:`hertz_shape` from cos(2 psi)."""
    theta = hertz_theta_deg_cos2(cos2yaw, k3, d1, d2)
    if exact:
        return hertz_mn_exact(theta)
    return hertz_m_fit(theta), hertz_n_fit(theta)


@njit(cache=True)
def kalker_coefficients(b_over_a):
    """Kalker C11, C22, C23, C33 from the seed Table 1 fits (seed Eq. 45)."""
    log_r = math.log(b_over_a)  # one logarithm for the four powers r^c = exp(c log r)
    c11 = 1.2460 * math.exp(-0.8524 * log_r) + 2.9650
    c22 = 1.6650 * math.exp(-0.8238 * log_r) + 2.0310
    c23 = 0.8630 * math.exp(-1.2200 * log_r) + 0.6391
    c33 = 0.7695 * math.exp(1.0080 * log_r) + 0.4180
    return c11, c22, c23, c33


@njit(cache=True)
def creep_coefficients_from_shape(scale, m, n, c11, c22, c23, c33, shear):
    """Seed Eqs. 32-35 with a = m scale, b = n scale and Kalker C_ij already evaluated
    (the shape depends on psi only, the scale on N only: the 3dof iterates on the scale).
    """
    if scale <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    ab = m * n * scale * scale
    g_ab = shear * ab
    root = math.sqrt(ab)
    return g_ab * c22, g_ab * root * c23, g_ab * ab * c33, g_ab * c11


@njit(cache=True)
def creep_coefficients(a_ax, b_ax, shear):
    """Creep coefficients f11, f12, f22, f33 of one wheel, seed Eqs. 32-35.

    The seed names f11 lateral and f33 longitudinal (MODEL.md E7), so f11 uses C22.
    """
    if a_ax <= 0.0 or b_ax <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    c11, c22, c23, c33 = kalker_coefficients(b_ax / a_ax)
    ab = a_ax * b_ax
    return (ab * shear * c22,  # seed Eq. 32
            ab ** 1.5 * shear * c23,  # seed Eq. 33
            ab * ab * shear * c33,  # seed Eq. 34
            ab * shear * c11)  # seed Eq. 35
