/* The encoder's bit-cost estimates; see bitcost.h. */
#include "encode/bitcost.h"

#include <math.h>

void rpl_bitcost_init(rpl_bitcost *t)
{
    const size_t n = (RPL_RC_PROB_ONE >> RPL_BITCOST_SHIFT) + 1;
    for (size_t i = 0; i < n; i++) {
        double pr = ((double)(i << RPL_BITCOST_SHIFT) + 0.5 * (1 << RPL_BITCOST_SHIFT)) /
                    RPL_RC_PROB_ONE;
        if (pr > 1 - 1e-6)
            pr = 1 - 1e-6;
        t->cost[i] = (float)-log2(pr);
    }
}

double rpl_bitcost_wide(const rpl_bitcost *t, const rpl_rc_wide_ctx *s, int64_t v)
{
    double b = rpl_bitcost_bin(t, &s->zero, v != 0);
    if (v == 0)
        return b;
    b += rpl_bitcost_bin(t, &s->sign, v < 0);
    const uint64_t m = (uint64_t)(v < 0 ? -v : v);
    unsigned x = 0;
    while ((m >> x) > 1u && x < RPL_RC_WIDE_EXP - 1)
        x++;
    for (unsigned i = 0; i < x; i++)
        b += rpl_bitcost_bin(t, &s->exp[i], 1);
    if (x < RPL_RC_WIDE_EXP - 1)
        b += rpl_bitcost_bin(t, &s->exp[x], 0);
    if (x >= 1)
        b += rpl_bitcost_bin(t, &s->msb[x], (unsigned)(m >> (x - 1)) & 1u) + (double)(x - 1);
    return b;
}

double rpl_bitcost_mwide(const rpl_bitcost *t, const rpl_rc_mwide_ctx *s, int64_t v)
{
    double b = rpl_bitcost_mbin(t, &s->zero, v != 0);
    if (v == 0)
        return b;
    b += rpl_bitcost_mbin(t, &s->sign, v < 0);
    const uint64_t m = (uint64_t)(v < 0 ? -v : v);
    unsigned x = 0;
    while ((m >> x) > 1u && x < RPL_RC_WIDE_EXP - 1)
        x++;
    for (unsigned i = 0; i < x; i++)
        b += rpl_bitcost_mbin(t, &s->exp[i], 1);
    if (x < RPL_RC_WIDE_EXP - 1)
        b += rpl_bitcost_mbin(t, &s->exp[x], 0);
    if (x >= 1)
        b += rpl_bitcost_mbin(t, &s->msb[x], (unsigned)(m >> (x - 1)) & 1u) + (double)(x - 1);
    return b;
}
