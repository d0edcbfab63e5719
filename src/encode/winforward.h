/* Internal: the window encoder's forward transforms (encode/winenc.h): a coefficient's three
 * entries' residual trajectories through common/wintransform.h's forward transform at once,
 * vectorised over the frequencies, four lanes side by side.
 *
 * Same bits: every output D[c][k] is rpl_win_forward()'s sum, 0 plus f[k][t] * d[c][t] for
 * t = 0 .. L - 1 in that order, one IEEE product and sum at a time (a lane is one scalar
 * sum, never a reassociated one; the project builds with -ffp-contract=off, and the AVX2
 * version is built without FMA). tests/test_winforward.c compares every version the
 * machine has with rpl_win_forward() bit for bit at every L.
 *
 * Versions: the C reference; GCC / clang vector extensions at the build's baseline
 * instruction set; on x86-64, the same for AVX2 (a function target attribute), picked at
 * run time from the CPU (common/kernels.h's rpl_cpu_flags()).
 *
 * Threads: a table is immutable after rpl_win_ftable_init(); the transforms are reentrant
 * and allocate nothing. */
#ifndef RPL_ENCODE_WINFORWARD_H
#define RPL_ENCODE_WINFORWARD_H

#include <stdint.h>

#include "common/wintransform.h"

/** A basis transposed for the lanes: ft[t][k] = f[k][t] for k, t < len, 0 elsewhere. */
typedef struct rpl_win_ftable {
    uint32_t len;
    double ft[RPL_WIN_MAX][RPL_WIN_MAX];
} rpl_win_ftable;

/** A coefficient's three entries over a window: v[c][t] (a struct, so that it passes as a
 * const pointer in C11). */
typedef struct rpl_win_traj3 {
    double v[3][RPL_WIN_MAX];
} rpl_win_traj3;

/** D->v[c][k] = sum_t f[k][t] d->v[c][t] for c < 3 and k < len (rpl_win_forward() of each
 * entry); the frequencies from len to the next multiple of 4 are written too (0), and
 * the vector versions write 0 up to the next multiple of 8 (within RPL_WIN_MAX). */
typedef void (*rpl_win_forward3_fn)(const rpl_win_ftable *w, const rpl_win_traj3 *d,
                                    rpl_win_traj3 *D);

/** The table of basis b. */
void rpl_win_ftable_init(rpl_win_ftable *w, const rpl_win_basis *b);

/** The fastest version among the kernel sets flags allows (flags & rpl_cpu_flags(); 0: the
 * C reference). Thread-safe. */
rpl_win_forward3_fn rpl_win_forward3_get(unsigned flags);

#endif
