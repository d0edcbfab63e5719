/* The binary range decoder (rangedec.h). */
#include <ripple/common.h>

#include "common/rangedec.h"

void rpl_rc_dec_init(rpl_rc_dec *d, const uint8_t *buf, size_t size)
{
    d->start = buf;
    d->cur = buf;
    d->end = buf ? buf + size : buf;
    d->range = 0xFFFFFFFFu;
    d->code = 0;
    d->pad = 0;
    d->err = RPL_OK;
    /* The encoder never writes the virtual leading 0x00 (rangeenc.h): the window is the
     * first 4 bytes. */
    for (int i = 0; i < 4; i++)
        d->code = (d->code << 8) | rpl_rc_dec_byte(d);
    /* A window of 0xFFFFFFFF is no encoder's (its values lie below 2^32 - 1): left alone, the
     * code would sit outside the interval, lose its top bits in the shifts and could look
     * valid again later, decoding a garbage stream as if it were the encoder's (fuzz_range:
     * 13 bytes of 0xFF read as 1600 ones). */
    if (d->code >= d->range)
        d->err = RPL_ERR_FORMAT;
}

uint32_t rpl_rc_dec_bypass(rpl_rc_dec *d, unsigned nbits)
{
    if (nbits > 32) {
        if (!d->err)
            d->err = RPL_ERR_INVALID_ARG;
        return 0;
    }
    uint32_t v = 0;
    while (nbits--) {
        d->range >>= 1;
        uint32_t bin = d->code >= d->range;
        d->code -= d->range & (0u - bin);
        v = (v << 1) | bin;
        if (d->range < (1u << 24)) {
            d->range <<= 8;
            d->code = (d->code << 8) | rpl_rc_dec_byte(d);
        }
    }
    return v;
}

int32_t rpl_rc_dec_sint_escape(rpl_rc_dec *d, unsigned neg)
{
    /* Escape: k ones (k <= 30 in a valid stream), a 0, k bits; u = 2^k + bits. */
    unsigned k = 0;
    while (rpl_rc_dec_bypass(d, 1)) {
        if (++k > RPL_RC_SINT_EG_MAX_K) {
            if (!d->err)
                d->err = RPL_ERR_FORMAT;
            return 0;
        }
    }
    uint64_t u = (UINT64_C(1) << k) | rpl_rc_dec_bypass(d, k);
    uint64_t m = u + (RPL_RC_SINT_UNARY - 1) + 1; /* |v| = u + 14 */
    if (m > INT32_MAX) {
        if (!d->err)
            d->err = RPL_ERR_FORMAT;
        return 0;
    }
    const int32_t mag = (int32_t)m;
    return neg ? -mag : mag;
}

int rpl_rc_dec_end(const rpl_rc_dec *d)
{
    if (d->err)
        return d->err;
    if (d->cur != d->end || d->code >= d->range)
        return RPL_ERR_FORMAT;
    /* Exact consumption. The last 4 bytes read are the encoder's final window value W: the
     * input's last 4 - pad bytes, then pad zeros (init reads 4, so size + pad >= 4). The
     * interval bottom is L = W - code (mod 2^32, the carry does not matter below). Redo the
     * encoder's flush choice on [L, L + range): it must give W back and have trimmed exactly
     * pad bytes. Appended bytes (zero or not) and most truncations break one or the other. */
    uint32_t w = 0;
    for (uint32_t i = d->pad; i < 4; i++)
        w = (w << 8) | d->end[(ptrdiff_t)i - 4];
    if (d->pad < 4)
        w <<= 8 * d->pad; /* pad == 4: w is 0 (and a shift by 32 is undefined) */
    uint32_t low = w - d->code;
    uint64_t hi = (uint64_t)low + d->range - 1u;
    uint32_t trim = 3;
    uint64_t r = hi & 0xFFFFFFu;
    if ((hi & 0xFFFFFFFFu) <= d->range - 1u) {
        trim = 4;
        r = hi & 0xFFFFFFFFu;
    }
    uint32_t canon = (uint32_t)(hi - r);
    if (canon != w || trim != d->pad)
        return RPL_ERR_FORMAT;
    return RPL_OK;
}

int32_t rpl_rc_dec_wide(rpl_rc_dec *d, rpl_rc_wide_ctx *s)
{
    if (!rpl_rc_dec_bit(d, &s->zero))
        return 0;
    const unsigned neg = rpl_rc_dec_bit(d, &s->sign);
    unsigned e = 0;
    while (e < RPL_RC_WIDE_EXP - 1 && rpl_rc_dec_bit(d, &s->exp[e]))
        e++;
    uint32_t m = 1;
    if (e >= 1) {
        m = 2 | rpl_rc_dec_bit(d, &s->msb[e]);
        if (e >= 2)
            m = (m << (e - 1)) | rpl_rc_dec_bypass(d, e - 1);
    }
    /* e <= 30: m < 2^31 */
    return neg ? -(int32_t)m : (int32_t)m;
}

/* rpl_rc_dec_mwide() for a constant two (each copy straight-line) */
static inline __attribute__((always_inline)) int32_t dec_mwide(rpl_rc_dec *d,
                                                               rpl_rc_mwide_ctx *s, int two)
{
    if (!rpl_rc_dec_mbit(d, &s->zero, two))
        return 0;
    const unsigned neg = rpl_rc_dec_mbit(d, &s->sign, two);
    unsigned e = 0;
    while (e < RPL_RC_WIDE_EXP - 1 && rpl_rc_dec_mbit(d, &s->exp[e], two))
        e++;
    uint32_t m = 1;
    if (e >= 1) {
        m = 2 | rpl_rc_dec_mbit(d, &s->msb[e], two);
        if (e >= 2)
            m = (m << (e - 1)) | rpl_rc_dec_bypass(d, e - 1);
    }
    /* e <= 30: m < 2^31 */
    return neg ? -(int32_t)m : (int32_t)m;
}

int32_t rpl_rc_dec_mwide(rpl_rc_dec *d, rpl_rc_mwide_ctx *s, int two)
{
    return two ? dec_mwide(d, s, 1) : dec_mwide(d, s, 0);
}
