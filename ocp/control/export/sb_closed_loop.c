/* sb_closed_loop.c -- an example closed loop: the exported controller against the exported
 * forward dynamics, torque held over each period, one RK4 step per period (the integrator of
 * spraybench's simulator). Not part of the library.
 *
 *   sb_closed_loop [plain|updating] < input > output
 *
 * input: "n T h", then q0 (6 numbers), qd0 (6), then n rows of q_ref qd_ref qdd_ref (18) at
 * t_k = k h; output: n rows of q qd (the state at t_{k+1}), tau (applied on [t_k, t_{k+1}])
 * and the update flag.
 */
#include <stdio.h>

#include "sb_controller.h"
#include "sb_controller_updating.h"
#include "sb_dynamics.h"

static int ode(const double x[12], const double tau[6], double xdot[12]) {
    int i;
    for (i = 0; i < 6; ++i) xdot[i] = x[6 + i];
    return sb_forward_dynamics(x, x + 6, tau, xdot + 6);
}

static int rk4(double x[12], const double tau[6], double h) {
    double k1[12], k2[12], k3[12], k4[12], y[12];
    int i, rc = ode(x, tau, k1);
    for (i = 0; i < 12; ++i) y[i] = x[i] + 0.5 * h * k1[i];
    rc |= ode(y, tau, k2);
    for (i = 0; i < 12; ++i) y[i] = x[i] + 0.5 * h * k2[i];
    rc |= ode(y, tau, k3);
    for (i = 0; i < 12; ++i) y[i] = x[i] + h * k3[i];
    rc |= ode(y, tau, k4);
    for (i = 0; i < 12; ++i) x[i] = x[i] + (h / 6.0) * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    return rc;
}

static int read_n(double *v, int n) {
    int i;
    for (i = 0; i < n; ++i) {
        if (scanf("%lf", &v[i]) != 1) return 1;
    }
    return 0;
}

int main(int argc, char **argv) {
    long n, k;
    double T, h, x[12], ref[18], tau[6];
    int i, updating = argc > 1 && argv[1][0] == 'u';
    sb_updating_state state;
    sb_updating_init(&state);
    if (scanf("%ld %lf %lf", &n, &T, &h) != 3 || read_n(x, 12) != 0) {
        fprintf(stderr, "sb_closed_loop: bad header\n");
        return 2;
    }
    for (k = 0; k < n; ++k) {
        int rc;
        if (read_n(ref, 18) != 0) {
            fprintf(stderr, "sb_closed_loop: bad reference row %ld\n", k);
            return 2;
        }
        rc = updating ? sb_controller_updating(&state, x, x + 6, ref, ref + 6, ref + 12, T, tau)
                      : sb_controller(x, x + 6, ref, ref + 6, ref + 12, T, tau);
        if (rc != SB_OK || rk4(x, tau, h) != SB_OK) {
            fprintf(stderr, "sb_closed_loop: return code %d at step %ld\n", rc, k);
            return 1;
        }
        for (i = 0; i < 12; ++i) printf("%.17g ", x[i]);
        for (i = 0; i < 6; ++i) printf("%.17g ", tau[i]);
        printf("%d\n", updating ? state.updated : 1);
    }
    return 0;
}
