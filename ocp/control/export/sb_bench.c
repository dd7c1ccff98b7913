/* sb_bench.c -- timing harness of the exported controller (not part of the library).
 *
 *   sb_bench [controller|updating|dynamics] [ticks] [states.bin]
 *
 * controller, updating: one call per tick of a 1 kHz loop (T = 0.05 s), each call timed with
 * clock_gettime; prints one JSON object with ticks, median_us, p99_us and max_us (and the
 * updates of the held model, and the median cost of an empty timed interval). The states are
 * read from states.bin (ticks rows of 30 doubles: q, qd, q_ref, qd_ref, qdd_ref, native byte
 * order) or else follow a smooth reference (each joint a sine around a mid-reach pose).
 * dynamics: sb_rnea, sb_mass_matrix, sb_forward_dynamics on random states (at least 100);
 * prints the median time per state [us] over chunks of 100 states in 7 rounds.
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "sb_controller.h"
#include "sb_controller_updating.h"
#include "sb_dynamics.h"

static const double PI = 3.14159265358979323846;
static double sink; /* keeps the compiler from dropping the calls */

static double now_us(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return 1e6 * (double)ts.tv_sec + 1e-3 * (double)ts.tv_nsec;
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double quantile(const double *sorted, long n, double p) {
    long i = (long)ceil(p * (double)n) - 1;
    if (i < 0) i = 0;
    if (i >= n) i = n - 1;
    return sorted[i];
}

/* The reference and the measured state at tick k of a 1 kHz loop. */
static void reference(long k, double q[6], double qd[6], double qr[6], double qdr[6],
                      double qddr[6]) {
    static const double mid[6] = {0.0, -0.6, 0.9, 0.0, 0.8, 0.0};
    static const double amp[6] = {0.8, 0.35, 0.45, 0.6, 0.5, 0.9};
    static const double freq[6] = {0.21, 0.17, 0.13, 0.31, 0.27, 0.37};
    double t = 1e-3 * (double)k;
    int j;
    for (j = 0; j < 6; ++j) {
        double w = 2.0 * PI * freq[j];
        qr[j] = mid[j] + amp[j] * sin(w * t);
        qdr[j] = amp[j] * w * cos(w * t);
        qddr[j] = -amp[j] * w * w * sin(w * t);
        q[j] = qr[j] + 1e-3 * cos(3.0 * w * t);
        qd[j] = qdr[j] - 1e-2 * sin(3.0 * w * t);
    }
}

/* Read ticks rows of 30 doubles, or NULL (with a message) on failure. */
static double *read_states(const char *path, long ticks) {
    FILE *f = fopen(path, "rb");
    double *x = malloc((size_t)ticks * 30 * sizeof(double));
    size_t got = 0;
    if (f != NULL && x != NULL) got = fread(x, sizeof(double), (size_t)ticks * 30, f);
    if (f != NULL) fclose(f);
    if (x == NULL || got != (size_t)ticks * 30) {
        fprintf(stderr, "sb_bench: cannot read %ld states from %s\n", ticks, path);
        free(x);
        return NULL;
    }
    return x;
}

static double clock_overhead_us(void) {
    double d[1001];
    int i;
    for (i = 0; i < 1001; ++i) {
        double t0 = now_us();
        d[i] = now_us() - t0;
    }
    qsort(d, 1001, sizeof(double), cmp);
    return d[500];
}

static int bench_loop(int updating, long ticks, const char *path) {
    double *dt = malloc((size_t)ticks * sizeof(double));
    double *states = path != NULL ? read_states(path, ticks) : NULL;
    double q[6], qd[6], qr[6], qdr[6], qddr[6], tau[6];
    sb_updating_state state;
    long k;
    int j;
    if (dt == NULL || (path != NULL && states == NULL)) {
        free(dt);
        return 1;
    }
    sb_updating_init(&state);
    for (k = 0; k < ticks; ++k) {
        double t0, t1;
        int rc;
        if (states != NULL) {
            for (j = 0; j < 6; ++j) {
                const double *s = states + 30 * k;
                q[j] = s[j], qd[j] = s[6 + j], qr[j] = s[12 + j], qdr[j] = s[18 + j];
                qddr[j] = s[24 + j];
            }
        } else {
            reference(k, q, qd, qr, qdr, qddr);
        }
        t0 = now_us();
        rc = updating ? sb_controller_updating(&state, q, qd, qr, qdr, qddr, 0.05, tau)
                      : sb_controller(q, qd, qr, qdr, qddr, 0.05, tau);
        t1 = now_us();
        if (rc != SB_OK) {
            fprintf(stderr, "sb_bench: return code %d at tick %ld\n", rc, k);
            free(dt);
            free(states);
            return 1;
        }
        sink += tau[0];
        dt[k] = t1 - t0;
    }
    qsort(dt, (size_t)ticks, sizeof(double), cmp);
    printf("{\"function\": \"%s\", \"ticks\": %ld, \"median_us\": %.4f, \"p99_us\": %.4f, "
           "\"max_us\": %.4f, \"updates\": %lu, \"clock_overhead_us\": %.4f, "
           "\"sink\": %.3g}\n",
           updating ? "sb_controller_updating" : "sb_controller", ticks,
           quantile(dt, ticks, 0.5), quantile(dt, ticks, 0.99), dt[ticks - 1],
           updating ? state.updates : (unsigned long)ticks, clock_overhead_us(), sink);
    free(dt);
    free(states);
    return 0;
}

static double uniform(unsigned long *s, double lo, double hi) {
    *s = *s * 6364136223846793005UL + 1442695040888963407UL;
    return lo + (hi - lo) * (double)(*s >> 11) / 9007199254740992.0;
}

/* Per-state times [us], timed in chunks of CHUNK states: a chunk that the scheduler preempts
 * is an outlier, and the median over all chunks of all rounds rejects it. */
static int bench_dynamics(long n) {
    enum { ROUNDS = 7, CHUNK = 100 };
    long n_chunks = n / CHUNK, i, c;
    double *x = malloc((size_t)n * 18 * sizeof(double));
    double *times = malloc((size_t)(3 * ROUNDS * n_chunks) * sizeof(double));
    double out[36], med[3];
    unsigned long seed = 12345UL;
    int a, r;
    if (x == NULL || times == NULL || n_chunks < 1) {
        free(x);
        free(times);
        return 1;
    }
    for (i = 0; i < 18 * n; ++i) {
        int j = (int)(i % 18);
        x[i] = j < 6 ? uniform(&seed, -PI, PI) : j < 12 ? uniform(&seed, -2, 2)
                                                       : uniform(&seed, -5, 5);
    }
    for (r = 0; r < ROUNDS; ++r) {
        for (a = 0; a < 3; ++a) {
            for (c = 0; c < n_chunks; ++c) {
                double t0 = now_us();
                for (i = c * CHUNK; i < (c + 1) * CHUNK; ++i) {
                    const double *s = x + 18 * i;
                    if (a == 0) sb_rnea(s, s + 6, s + 12, out);
                    else if (a == 1) sb_mass_matrix(s, out);
                    else sb_forward_dynamics(s, s + 6, s + 12, out);
                    sink += out[0];
                }
                times[(a * ROUNDS + r) * n_chunks + c] = (now_us() - t0) / (double)CHUNK;
            }
        }
    }
    for (a = 0; a < 3; ++a) {
        double *ta = times + a * ROUNDS * n_chunks;
        qsort(ta, (size_t)(ROUNDS * n_chunks), sizeof(double), cmp);
        med[a] = ta[ROUNDS * n_chunks / 2];
    }
    printf("{\"states\": %ld, \"rounds\": %d, \"rnea_us\": %.4f, \"mass_matrix_us\": %.4f, "
           "\"forward_dynamics_us\": %.4f, \"sink\": %.3g}\n", n_chunks * CHUNK, (int)ROUNDS,
           med[0], med[1], med[2], sink);
    free(x);
    free(times);
    return 0;
}

int main(int argc, char **argv) {
    const char *mode = argc > 1 ? argv[1] : "controller";
    long n = argc > 2 ? strtol(argv[2], NULL, 10) : 100000L;
    if (n < 1) {
        fprintf(stderr, "sb_bench: the count must be >= 1\n");
        return 2;
    }
    const char *path = argc > 3 ? argv[3] : NULL;
    if (strcmp(mode, "controller") == 0) return bench_loop(0, n, path);
    if (strcmp(mode, "updating") == 0) return bench_loop(1, n, path);
    if (strcmp(mode, "dynamics") == 0) return bench_dynamics(n);
    fprintf(stderr, "sb_bench: unknown mode '%s' (controller, updating or dynamics)\n", mode);
    return 2;
}
