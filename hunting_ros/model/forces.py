"""Nonlinear suspension elements: flange contact (seed Eq. 19), yaw damper (seed Eq. 20)."""

from numba import njit


@njit(cache=True)
def flange_force(y, delta, kr):
    """Flange force F_T, seed Eq. 19 (odd; zero inside the clearance) [N]."""
    if y > delta:
        return kr * (y - delta)
    if y < -delta:
        # CORRECTED seed Eq. 19: +K_r (y + delta); the seed's minus sign would push outward
        return kr * (y + delta)
    return 0.0


@njit(cache=True)
def damper_force(v, c1, c2, c3, c4):
    """Yaw damper force F_d(V_psi), seed Eq. 20, odd in the relative speed V_psi [N]."""
    av = abs(v)
    return v * (c1 + av * (c2 + av * (c3 + av * c4)))  # seed Eq. 20, both branches
