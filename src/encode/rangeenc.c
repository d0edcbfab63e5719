/* The binary range encoder (rangeenc.h). */
#include <stdlib.h>
#include <string.h>

#include <ripple/common.h>

#include "encode/rangeenc.h"

void rpl_rc_enc_init(rpl_rc_enc *e)
{
    memset(e, 0, sizeof *e);
    rpl_rc_enc_reset(e);
}

void rpl_rc_enc_reset(rpl_rc_enc *e)
{
    e->low = 0;
    e->range = 0xFFFFFFFFu;
    e->cache = 0;
    e->has_cache = 0;
    e->pending = 0;
    e->err = RPL_OK;
    e->size = 0;
}

void rpl_rc_enc_free(rpl_rc_enc *e)
{
    free(e->buf);
    e->buf = NULL;
    e->cap = 0;
    rpl_rc_enc_reset(e);
}

/* Appends one byte, growing the buffer geometrically; on failure the error sticks and the
 * byte is dropped (the stream is lost anyway). */
static void put_byte(rpl_rc_enc *e, unsigned b)
{
    if (e->size == e->cap) {
        if (e->err)
            return;
        size_t cap = e->cap ? e->cap * 2 : 4096;
        uint8_t *nb = cap > e->cap ? realloc(e->buf, cap) : NULL;
        if (!nb) {
            e->err = RPL_ERR_NOMEM;
            return;
        }
        e->buf = nb;
        e->cap = cap;
    }
    e->buf[e->size++] = (uint8_t)b;
}

void rpl_rc_enc_shift_low(rpl_rc_enc *e)
{
    if ((uint32_t)e->low < 0xFF000000u || (e->low >> 32) != 0) {
        /* The top byte is not 0xFF, or a carry came: everything held is final. Without a real
         * cache byte the carry is 0 (the virtual leading 0x00 cannot be reached). */
        unsigned carry = (unsigned)(e->low >> 32);
        if (e->has_cache)
            put_byte(e, e->cache + carry);
        for (; e->pending; e->pending--)
            put_byte(e, 0xFFu + carry);
        e->cache = (uint8_t)(e->low >> 24);
        e->has_cache = 1;
    } else {
        /* 0xFF with no carry yet: a later carry would ripple through it, hold it. */
        e->pending++;
    }
    e->low = (e->low & 0x00FFFFFFu) << 8;
}

void rpl_rc_enc_bypass(rpl_rc_enc *e, uint32_t value, unsigned nbits)
{
    if (nbits > 32) {
        if (!e->err)
            e->err = RPL_ERR_INVALID_ARG;
        return;
    }
    while (nbits--) {
        e->range >>= 1;
        if ((value >> nbits) & 1u)
            e->low += e->range;
        if (e->range < (1u << 24)) {
            e->range <<= 8;
            rpl_rc_enc_shift_low(e);
        }
    }
}

/* The head both signed binarisations share: v != 0, then its sign. Returns |v|, 0 when
 * nothing more is coded (v is 0, or INT32_MIN, which no context codes: a sticky error). */
static uint32_t enc_zero_sign(rpl_rc_enc *e, rpl_rc_prob *zero, rpl_rc_prob *sign, int32_t v)
{
    if (v == INT32_MIN) {
        if (!e->err)
            e->err = RPL_ERR_RANGE;
        return 0;
    }
    rpl_rc_enc_bit(e, zero, v != 0);
    if (v == 0)
        return 0;
    rpl_rc_enc_bit(e, sign, v < 0);
    return (uint32_t)(v < 0 ? -v : v);
}

/* The signed integers' escape after 14 unary ones (m1 = |v| - 1 >= 14): Exp-Golomb order 0
 * of u = m1 - 13 = |v| - 14 in [1, 2^31 - 15]: k ones, a 0, k bits. */
static void enc_escape(rpl_rc_enc *e, uint32_t m1)
{
    uint32_t u = m1 - (RPL_RC_SINT_UNARY - 1);
    unsigned k = 0;
    while ((u >> k) > 1u)
        k++;
    rpl_rc_enc_bypass(e, ((1u << k) - 1u) << 1, k + 1); /* k <= 30: fits 31 bits */
    rpl_rc_enc_bypass(e, u & ((1u << k) - 1u), k);
}

void rpl_rc_enc_sint(rpl_rc_enc *e, rpl_rc_sint_ctx *s, int32_t v)
{
    const uint32_t a = enc_zero_sign(e, &s->zero, &s->sign, v);
    if (!a)
        return;
    uint32_t m1 = a - 1u; /* |v| - 1, < 2^31 - 1 */
    uint32_t n = m1 < RPL_RC_SINT_UNARY ? m1 : RPL_RC_SINT_UNARY;
    for (uint32_t i = 0; i < n; i++)
        rpl_rc_enc_bit(e, &s->mag[i], 1);
    if (m1 < RPL_RC_SINT_UNARY) {
        rpl_rc_enc_bit(e, &s->mag[m1], 0);
        return;
    }
    enc_escape(e, m1);
}

/* The two-rate sets' head: v != 0, then its sign with the caller's context. */
static inline __attribute__((always_inline)) uint32_t
enc_mzero_sign(rpl_rc_enc *e, rpl_rc_mix *zero, rpl_rc_mix *sign, int32_t v, int two)
{
    if (v == INT32_MIN) {
        if (!e->err)
            e->err = RPL_ERR_RANGE;
        return 0;
    }
    rpl_rc_enc_mbit(e, zero, v != 0, two);
    if (v == 0)
        return 0;
    rpl_rc_enc_mbit(e, sign, v < 0, two);
    return (uint32_t)(v < 0 ? -v : v);
}

/* rpl_rc_enc_msint() for a constant two (each copy straight-line) */
static inline __attribute__((always_inline)) void enc_msint(rpl_rc_enc *e, rpl_rc_msint_ctx *s,
                                                            rpl_rc_mix *zero, rpl_rc_mix *sign,
                                                            rpl_rc_mix *mag0, int32_t v, int two)
{
    const uint32_t a = enc_mzero_sign(e, zero, sign, v, two);
    if (!a)
        return;
    uint32_t m1 = a - 1u;
    uint32_t n = m1 < RPL_RC_SINT_UNARY ? m1 : RPL_RC_SINT_UNARY;
    for (uint32_t i = 0; i < n; i++)
        rpl_rc_enc_mbit(e, i ? &s->mag[i] : mag0, 1, two);
    if (m1 < RPL_RC_SINT_UNARY) {
        rpl_rc_enc_mbit(e, m1 ? &s->mag[m1] : mag0, 0, two);
        return;
    }
    enc_escape(e, m1);
}

void rpl_rc_enc_msint(rpl_rc_enc *e, rpl_rc_msint_ctx *s, rpl_rc_mix *zero, rpl_rc_mix *sign,
                      rpl_rc_mix *mag0, int32_t v, int two)
{
    if (two)
        enc_msint(e, s, zero, sign, mag0, v, 1);
    else
        enc_msint(e, s, zero, sign, mag0, v, 0);
}

int rpl_rc_enc_finish(rpl_rc_enc *e, const uint8_t **buf, size_t *size)
{
    *buf = NULL;
    *size = 0;
    if (e->err)
        return e->err;
    /* The value in [low, low + range) with the most trailing zero bytes. k = 24 always
     * succeeds: an interval of width >= 2^24 holds a multiple of 2^24. */
    uint64_t hi = e->low + e->range - 1u;
    unsigned trim = 0;
    for (unsigned k = 4; k >= 3; k--) {
        uint64_t c = hi & ~((UINT64_C(1) << (8 * k)) - 1u);
        if (c >= e->low) {
            e->low = c;
            trim = k;
            break;
        }
    }
    /* Five shifts: the held bytes, then the four window bytes (the last one through the
     * cache). The window's last `trim` bytes are zero; they are dropped. */
    for (int i = 0; i < 5; i++)
        rpl_rc_enc_shift_low(e);
    if (e->err)
        return e->err;
    e->size -= trim;
    *buf = e->size ? e->buf : NULL;
    *size = e->size;
    return RPL_OK;
}

void rpl_rc_enc_wide(rpl_rc_enc *e, rpl_rc_wide_ctx *s, int32_t v)
{
    const uint32_t m = enc_zero_sign(e, &s->zero, &s->sign, v);
    if (!m)
        return;
    unsigned x = 0; /* floor(log2 m) <= 30 */
    while ((m >> x) > 1u)
        x++;
    for (unsigned i = 0; i < x; i++)
        rpl_rc_enc_bit(e, &s->exp[i], 1);
    if (x < RPL_RC_WIDE_EXP - 1)
        rpl_rc_enc_bit(e, &s->exp[x], 0);
    if (x >= 1) {
        rpl_rc_enc_bit(e, &s->msb[x], (m >> (x - 1)) & 1u);
        if (x >= 2)
            rpl_rc_enc_bypass(e, m & ((1u << (x - 1)) - 1u), x - 1);
    }
}

/* rpl_rc_enc_mwide() for a constant two */
static inline __attribute__((always_inline)) void enc_mwide(rpl_rc_enc *e, rpl_rc_mwide_ctx *s,
                                                            int32_t v, int two)
{
    const uint32_t m = enc_mzero_sign(e, &s->zero, &s->sign, v, two);
    if (!m)
        return;
    unsigned x = 0; /* floor(log2 m) <= 30 */
    while ((m >> x) > 1u)
        x++;
    for (unsigned i = 0; i < x; i++)
        rpl_rc_enc_mbit(e, &s->exp[i], 1, two);
    if (x < RPL_RC_WIDE_EXP - 1)
        rpl_rc_enc_mbit(e, &s->exp[x], 0, two);
    if (x >= 1) {
        rpl_rc_enc_mbit(e, &s->msb[x], (m >> (x - 1)) & 1u, two);
        if (x >= 2)
            rpl_rc_enc_bypass(e, m & ((1u << (x - 1)) - 1u), x - 1);
    }
}

void rpl_rc_enc_mwide(rpl_rc_enc *e, rpl_rc_mwide_ctx *s, int32_t v, int two)
{
    if (two)
        enc_mwide(e, s, v, 1);
    else
        enc_mwide(e, s, v, 0);
}

static unsigned enc_bit(void *self, rpl_rc_prob *c, unsigned bin)
{
    rpl_rc_enc_bit(self, c, bin);
    return bin != 0;
}

static uint32_t enc_bypass(void *self, uint32_t value, unsigned nbits)
{
    rpl_rc_enc_bypass(self, value, nbits);
    return nbits < 32 ? value & ((1u << nbits) - 1) : value;
}

static int enc_error(void *self)
{
    return ((rpl_rc_enc *)self)->err;
}

rpl_rc_io rpl_rc_io_encoder(rpl_rc_enc *e)
{
    rpl_rc_io io = {enc_bit, enc_bypass, enc_error, e, 1};
    return io;
}
