/*
 * The 2DOF SCC wheelset (seed section 3, MODEL.md section 5) written plainly in C, as the
 * reference of bench/bench_kernels.py: perfect track, linear Kalker creep with the static
 * coefficients, flange spring, polynomial yaw damper, classical RK4 at a fixed step (the
 * stiffness substeps are not needed at the benchmark's 50 m/s). Indices come from the
 * generated layout.h (the numbers of hunting_ros.model.layout), so the equations read
 * like model/equations.py's deriv2 and use the same packed parameter vector.
 */
#include <math.h>
#include "layout.h"

static double flange_force(double y, double delta, double kr)
{
    if (y > delta) return kr * (y - delta);
    if (y < -delta) return kr * (y + delta);
    return 0.0;
}

static void rates(const double *s, const double *p, double *ds)
{
    const double speed = p[P_SPEED];
    const double y = s[S_Y], yaw = s[S_YAW], vy = s[S_VY], vyaw = s[S_VYAW];
    const double m = p[P_M], r0 = p[P_R0], lam = p[P_LAM], a = p[P_A], b = p[P_B];
    const double kphi = p[P_KPHI];
    const double weight = m * p[P_G_ACC] + p[P_W_EXT];
    const double f11 = p[P_F11], f12 = p[P_F12], f22 = p[P_F22], f33 = p[P_F33];
    const double spin = p[P_SW_SPIN];
    const double roll_gain = 1.0 + p[P_SW_ROLL] * (r0 + a * lam) * kphi;
    const double xi_y = roll_gain * vy / speed - yaw;
    const double xi_x = a * vyaw / speed + lam * y / r0;
    const double xi_sp = vyaw / speed;
    const double fy = -f11 * xi_y - spin * f12 * xi_sp;
    const double mz = spin * (f12 * xi_y - f22 * xi_sp);
    const double fx = f33 * xi_x;
    const double flange = flange_force(y, p[P_DELTA], p[P_KR]);
    const double susp_y = -2.0 * (p[P_KY] * y + p[P_CY] * vy);
    const double grav_y = -p[P_SW_GRAV] * weight * kphi * y;
    const double ay = (2.0 * fy + susp_y + grav_y - flange) / m;
    const double v = b * vyaw, av = fabs(v);
    const double damper = v * (p[P_C1] + av * (p[P_C2] + av * (p[P_C3] + av * p[P_C4])));
    const double gyro = -p[P_SW_GYRO] * p[P_IY] * (speed / r0) * kphi * vy;
    const double myaw = -2.0 * a * fx + 2.0 * mz + gyro - 2.0 * p[P_KPSI] * b * b * yaw
                        - 2.0 * b * damper;
    ds[S_X] = 0.0;
    ds[S_Y] = vy;
    ds[S_YAW] = vyaw;
    ds[S_SPIN] = 0.0;
    ds[S_VX] = 0.0;
    ds[S_VY] = ay;
    ds[S_VYAW] = myaw / p[P_IZ];
    ds[S_DIST] = speed;
}

/* n_steps classical RK4 steps of dt on s (N_STATE values); returns the evaluations made. */
long rk4_run(double *s, const double *p, double dt, long n_steps)
{
    double k1[N_STATE], k2[N_STATE], k3[N_STATE], k4[N_STATE], tmp[N_STATE];
    for (long step = 0; step < n_steps; ++step) {
        rates(s, p, k1);
        for (int i = 0; i < N_STATE; ++i) tmp[i] = s[i] + 0.5 * dt * k1[i];
        rates(tmp, p, k2);
        for (int i = 0; i < N_STATE; ++i) tmp[i] = s[i] + 0.5 * dt * k2[i];
        rates(tmp, p, k3);
        for (int i = 0; i < N_STATE; ++i) tmp[i] = s[i] + dt * k3[i];
        rates(tmp, p, k4);
        for (int i = 0; i < N_STATE; ++i)
            s[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    return 4 * n_steps;
}
