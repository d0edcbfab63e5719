/* Internal: the encoder's estimate of what a bin or a signed integer costs with a given
 * adaptive context (common/rcmodel.h), in bits: -log2 of the model's probability, from a
 * table. The rate-distortion decisions of the coefficient coders (coefenc.h, winenc.h)
 * weigh these against the distortion; the contexts are read, never adapted here.
 * Allocates nothing; a table is immutable after rpl_bitcost_init(). */
#ifndef RPL_ENCODE_BITCOST_H
#define RPL_ENCODE_BITCOST_H

#include <stdint.h>

#include "common/rcmodel.h"

#define RPL_BITCOST_SHIFT 3 /* the table has 2^15 >> 3 entries */

typedef struct rpl_bitcost {
    float cost[(RPL_RC_PROB_ONE >> RPL_BITCOST_SHIFT) + 1]; /**< -log2(p / 2^15) */
} rpl_bitcost;

void rpl_bitcost_init(rpl_bitcost *t);

/** Bits of bin with context c (its probability now, not adapted). */
static inline double rpl_bitcost_bin(const rpl_bitcost *t, const rpl_rc_prob *c, unsigned bin)
{
    unsigned p0 = c->p0;
    unsigned p = bin ? RPL_RC_PROB_ONE - p0 : p0;
    return t->cost[p >> RPL_BITCOST_SHIFT];
}

/** The bits of the escape of a signed integer whose |v| - 1 = m1 >= RPL_RC_SINT_UNARY. */
static inline double rpl_bitcost_escape(uint64_t m1)
{
    uint64_t u = m1 - (RPL_RC_SINT_UNARY - 1);
    unsigned k = 0;
    while ((u >> k) > 1u)
        k++;
    return 2.0 * k + 1.0;
}

/** Bits of the signed integer v with context set s (rcmodel.h binarisation). Inline: the
 * window encoder asks for it at every frequency of every mode it weighs. */
static inline double rpl_bitcost_sint(const rpl_bitcost *t, const rpl_rc_sint_ctx *s, int64_t v)
{
    double b = rpl_bitcost_bin(t, &s->zero, v != 0);
    if (v == 0)
        return b;
    b += rpl_bitcost_bin(t, &s->sign, v < 0);
    uint64_t m1 = (uint64_t)(v < 0 ? -v : v) - 1;
    uint64_t n = m1 < RPL_RC_SINT_UNARY ? m1 : RPL_RC_SINT_UNARY;
    for (uint64_t i = 0; i < n; i++)
        b += rpl_bitcost_bin(t, &s->mag[i], 1);
    if (m1 < RPL_RC_SINT_UNARY)
        return b + rpl_bitcost_bin(t, &s->mag[m1], 0);
    return b + rpl_bitcost_escape(m1);
}

/** Bits of the wide signed integer v with context set s (rcmodel.h). */
double rpl_bitcost_wide(const rpl_bitcost *t, const rpl_rc_wide_ctx *s, int64_t v);

/** Bits of bin with the two-rate context c (rcmodel.h; its probability now). */
static inline double rpl_bitcost_mbin(const rpl_bitcost *t, const rpl_rc_mix *c, unsigned bin)
{
    const unsigned p0 = rpl_rc_mix_p0(c);
    return t->cost[(bin ? RPL_RC_PROB_ONE - p0 : p0) >> RPL_BITCOST_SHIFT];
}

/** Bits of v with the two-rate set s and the contexts zero, sign and mag0 of its zero flag,
 * sign and first magnitude bin (rpl_rc_enc_msint()). */
static inline double rpl_bitcost_msint(const rpl_bitcost *t, const rpl_rc_msint_ctx *s,
                                       const rpl_rc_mix *zero, const rpl_rc_mix *sign,
                                       const rpl_rc_mix *mag0, int64_t v)
{
    double b = rpl_bitcost_mbin(t, zero, v != 0);
    if (v == 0)
        return b;
    b += rpl_bitcost_mbin(t, sign, v < 0);
    uint64_t m1 = (uint64_t)(v < 0 ? -v : v) - 1;
    uint64_t n = m1 < RPL_RC_SINT_UNARY ? m1 : RPL_RC_SINT_UNARY;
    for (uint64_t i = 0; i < n; i++)
        b += rpl_bitcost_mbin(t, i ? &s->mag[i] : mag0, 1);
    if (m1 < RPL_RC_SINT_UNARY)
        return b + rpl_bitcost_mbin(t, m1 ? &s->mag[m1] : mag0, 0);
    return b + rpl_bitcost_escape(m1);
}

/** Bits of the wide v with the two-rate set s (rpl_rc_enc_mwide()). */
double rpl_bitcost_mwide(const rpl_bitcost *t, const rpl_rc_mwide_ctx *s, int64_t v);

#endif
