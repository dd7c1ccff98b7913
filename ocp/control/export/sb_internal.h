/* sb_internal.h -- shared helpers of the exported library (not part of the public API). */
#ifndef SB_INTERNAL_H
#define SB_INTERNAL_H

#include "sb_casadi.h"

/* Work-array sizes: the largest over the generated functions (at least 1, as C99 has no
 * zero-length arrays). */
#define SB_SZ_ARG @SZ_ARG@
#define SB_SZ_RES @SZ_RES@
#define SB_SZ_IW @SZ_IW@
#define SB_SZ_W @SZ_W@

/* 1 if all n values are finite, else 0. */
int sb_all_finite(const double *x, int n);

/* SB_OK, SB_ERR_NONFINITE or SB_ERR_HORIZON for the inputs of a controller call. */
int sb_check_inputs(const double q[6], const double qd[6], const double q_ref[6],
                    const double qd_ref[6], const double qdd_ref[6], double T);

/* Point arg[0..5] at the law's inputs (q, qd, q_ref, qd_ref, qdd_ref, T). */
void sb_law_args(const double **arg, const double q[6], const double qd[6],
                 const double q_ref[6], const double qd_ref[6], const double qdd_ref[6],
                 const double *T);

#endif /* SB_INTERNAL_H */
