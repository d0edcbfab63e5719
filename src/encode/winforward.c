/* The window encoder's forward transforms; see winforward.h. */
#include "encode/winforward.h"

#include <string.h>

#include "common/kernels.h"

void rpl_win_ftable_init(rpl_win_ftable *w, const rpl_win_basis *b)
{
    w->len = b->len;
    for (uint32_t t = 0; t < RPL_WIN_MAX; t++)
        for (uint32_t k = 0; k < RPL_WIN_MAX; k++)
            w->ft[t][k] = k < b->len && t < b->len ? b->f[k][t] : 0.0;
}

/* The reference: rpl_win_forward()'s loop, entry by entry. */
static void forward3_c(const rpl_win_ftable *w, const rpl_win_traj3 *d,
                       rpl_win_traj3 *D)
{
    const uint32_t L = w->len;
    for (unsigned c = 0; c < 3; c++)
        for (uint32_t k = 0; k < (L + 3) / 4 * 4; k++) {
            double s = 0;
            for (uint32_t t = 0; t < L; t++)
                s += w->ft[t][k] * d->v[c][t];
            D->v[c][k] = s;
        }
}

#if RPL_KERNELS_VEC

/* The 32-byte vectors never cross this file's functions. */
#pragma GCC diagnostic ignored "-Wpsabi"

typedef double v4d __attribute__((vector_size(32)));

_Static_assert(RPL_WIN_MAX % 8 == 0, "a group of eight frequencies stays within a row");

/* Eight frequencies k .. k + 7 per step, the three entries' sums side by side (a frame's
 * three values broadcast once for the eight): each lane starts at +0 and adds its products
 * in t order, as the reference does. The rows of ft are RPL_WIN_MAX wide and zero beyond
 * len, so the last group's extra lanes read zeros and write +0 (up to the next multiple of
 * 8, within RPL_WIN_MAX). */
static inline __attribute__((always_inline)) void
forward3_body(const rpl_win_ftable *w, const rpl_win_traj3 *d, rpl_win_traj3 *D)
{
    const uint32_t L = w->len;
    for (uint32_t k = 0; k < L; k += 8) {
        v4d a0 = {0, 0, 0, 0}, a1 = a0, a2 = a0, b0 = a0, b1 = a0, b2 = a0;
        for (uint32_t t = 0; t < L; t++) {
            v4d f, g;
            memcpy(&f, &w->ft[t][k], sizeof f);
            memcpy(&g, &w->ft[t][k + 4], sizeof g);
            const v4d x0 = {d->v[0][t], d->v[0][t], d->v[0][t], d->v[0][t]};
            const v4d x1 = {d->v[1][t], d->v[1][t], d->v[1][t], d->v[1][t]};
            const v4d x2 = {d->v[2][t], d->v[2][t], d->v[2][t], d->v[2][t]};
            a0 = a0 + f * x0;
            a1 = a1 + f * x1;
            a2 = a2 + f * x2;
            b0 = b0 + g * x0;
            b1 = b1 + g * x1;
            b2 = b2 + g * x2;
        }
        memcpy(&D->v[0][k], &a0, sizeof a0);
        memcpy(&D->v[1][k], &a1, sizeof a1);
        memcpy(&D->v[2][k], &a2, sizeof a2);
        memcpy(&D->v[0][k + 4], &b0, sizeof b0);
        memcpy(&D->v[1][k + 4], &b1, sizeof b1);
        memcpy(&D->v[2][k + 4], &b2, sizeof b2);
    }
}

static void forward3_vec(const rpl_win_ftable *w, const rpl_win_traj3 *d,
                         rpl_win_traj3 *D)
{
    forward3_body(w, d, D);
}

#if RPL_KERNELS_AVX2
__attribute__((target("avx2"))) static void forward3_avx2(const rpl_win_ftable *w,
                                                          const rpl_win_traj3 *d,
                                                          rpl_win_traj3 *D)
{
    forward3_body(w, d, D);
}
#endif

#endif

rpl_win_forward3_fn rpl_win_forward3_get(unsigned flags)
{
    flags &= rpl_cpu_flags();
#if RPL_KERNELS_AVX2
    if (flags & RPL_CPU_AVX2)
        return forward3_avx2;
#endif
#if RPL_KERNELS_VEC
    if (flags & RPL_CPU_VEC)
        return forward3_vec;
#endif
    return forward3_c;
}
