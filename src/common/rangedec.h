/* Internal: the binary range decoder, the mirror of src/encode/rangeenc.h (which describes
 * the coder); the probability model and the signed-integer binarisation are rcmodel.h.
 *
 * State: code = (encoder's chosen value - low) in the current 32-bit window, and range.
 * Invariant for a valid stream: code < range, range in [2^24, 2^32) between symbols.
 *
 * Memory: the decoder reads a caller-owned [buf, buf + size) and never reads outside it; it
 * does not allocate. The encoder drops up to 4 trailing zero bytes, so past the end the
 * decoder feeds zeros: the first 4 are legitimate padding, a 5th means the stream is too
 * short for the symbols asked for and sets the sticky error RPL_ERR_TRUNCATED (dav1d getbits
 * style: the decoder keeps going on zeros, the caller checks rpl_rc_dec_error() once per
 * frame). Other errors: an Exp-Golomb escape that would overflow int32 (RPL_ERR_FORMAT),
 * rpl_rc_dec_bypass() with nbits > 32 (RPL_ERR_INVALID_ARG). The first error is kept.
 *
 * Hostile input costs bounded work: every call reads a bounded number of bins (a signed
 * integer at most 2 + 14 context bins + 61 bypass bins), whatever the bytes say.
 *
 * End of stream: rpl_rc_dec_end() checks that the input was consumed exactly: every byte
 * read, a final state a valid stream reaches (code < range), and the last window equal to
 * the encoder's flush choice for the final interval with exactly the trimmed bytes padded.
 * So any appended bytes, zero or not, are caught. A first window of 0xFFFFFFFF (no encoder's)
 * is RPL_ERR_FORMAT at once. The decoder does not guarantee that an accepted stream is the
 * encoder's byte for byte for the decoded symbols (fuzz_range found non-canonical streams
 * that decode; the frame's container checksum is what detects damage). A stream truncated by more than one byte
 * needs more padding than the flush can have trimmed (the flush trims >= 3 of 4 bytes) and
 * sets RPL_ERR_TRUNCATED (more than 4 bytes short always; 2..4 bytes in practice, unless the
 * wrong symbols decoded from the zeros happen to need fewer bytes). One byte short can pass
 * with wrong last symbols: the decoder follows the value the bytes give, and a zero-padded
 * window is often a valid flush. The container carries each frame's byte length. */
#ifndef RPL_COMMON_RANGEDEC_H
#define RPL_COMMON_RANGEDEC_H

#include <stddef.h>
#include <stdint.h>

#include <ripple/common.h>

#include "common/rcmodel.h"

/** Zero bytes past the end a valid stream may need (the encoder's trimmed flush). */
#define RPL_RC_DEC_PAD 4

typedef struct rpl_rc_dec {
    const uint8_t *cur, *end; /**< next byte, end of input (cur <= end) */
    const uint8_t *start;     /**< the input's first byte */
    uint32_t range;           /**< interval width, >= 2^24 between symbols */
    uint32_t code;            /**< offset of the coded value in the interval */
    uint32_t pad;             /**< zero bytes fed past the end, <= RPL_RC_DEC_PAD */
    int err;                  /**< 0 or the first RPL_ERR_* (sticky) */
} rpl_rc_dec;

/** Starts decoding [buf, buf + size) (buf may be NULL when size is 0). Reads the first 4
 * bytes. Never fails; a short input shows up in the error flag. */
void rpl_rc_dec_init(rpl_rc_dec *d, const uint8_t *buf, size_t size);

/** The next input byte, or a padding zero past the end (the error is set past the padding).
 * Inline, no call: a decoder state copied into a caller's local variable can stay in
 * registers. */
static inline unsigned rpl_rc_dec_byte(rpl_rc_dec *d)
{
    if (d->cur < d->end)
        return *d->cur++;
    if (d->pad < RPL_RC_DEC_PAD)
        d->pad++;
    else if (!d->err)
        d->err = RPL_ERR_TRUNCATED;
    return 0;
}

/** Decodes one bin whose probability of 0 is p0 (in (0, 2^15), rcmodel.h): the interval
 * step every context kind shares, before the renormalisation (rpl_rc_dec_norm()). The
 * update selects between both outcomes without a branch on the bin. */
static inline unsigned rpl_rc_dec_step(rpl_rc_dec *d, unsigned p0)
{
    const uint32_t bound = (d->range >> RPL_RC_PROB_BITS) * p0;
    const unsigned bin = d->code >= bound;
    const uint32_t code1 = d->code - bound, range1 = d->range - bound;
    d->code = bin ? code1 : d->code;
    d->range = bin ? range1 : bound;
    return bin;
}

/** Brings the range back to >= 2^24 after rpl_rc_dec_step(). The bit functions below adapt
 * their context between the two: the context's p0 is then still in a register (the input
 * reads here would make the compiler load it again). */
static inline void rpl_rc_dec_norm(rpl_rc_dec *d)
{
    while (d->range < (1u << 24)) {
        d->range <<= 8;
        d->code = (d->code << 8) | rpl_rc_dec_byte(d);
    }
}

/** Decodes one bin with context c and adapts c (exactly as the encoder did). */
static inline unsigned rpl_rc_dec_bit(rpl_rc_dec *d, rpl_rc_prob *c)
{
    const unsigned bin = rpl_rc_dec_step(d, c->p0);
    rpl_rc_prob_update(c, bin);
    rpl_rc_dec_norm(d);
    return bin;
}

/** Decodes one bin with the two-rate context c (the window contexts, rcmodel.h) and adapts
 * it, with both rates when two is 1 (codec v9), with one when 0 (c->cap == RPL_RC_RATE_MAX):
 * rpl_rc_mix_update_k(). The rpl_rc_dec_m*() functions take two from their caller, a
 * constant per band, not a test per bin. */
static inline unsigned rpl_rc_dec_mbit(rpl_rc_dec *d, rpl_rc_mix *c, int two)
{
    const unsigned bin = rpl_rc_dec_step(d, rpl_rc_mix_p0(c));
    rpl_rc_mix_update_k(c, bin, two);
    rpl_rc_dec_norm(d);
    return bin;
}

/** rpl_rc_dec_mbit(d, c, two) as two paths by the bin (the same state after), for a bin
 * its caller branches on anyway (codec v9's zero flags, mostly 0; the magnitudes' unary
 * bins): each path updates only its side of the estimates (rpl_rc_mix_update_known()). */
static inline __attribute__((always_inline)) unsigned rpl_rc_dec_mbit_split(rpl_rc_dec *d,
                                                                            rpl_rc_mix *c,
                                                                            int two)
{
    const uint32_t bound = (d->range >> RPL_RC_PROB_BITS) * rpl_rc_mix_p0(c);
    const rpl_rc_mix_step *st = rpl_rc_mix_step_of(c->n);
    c->n = st->next;
    if (d->code >= bound) {
        d->code -= bound;
        d->range -= bound;
        rpl_rc_mix_update_known(c, st, 1, two);
        rpl_rc_dec_norm(d);
        return 1;
    }
    d->range = bound;
    rpl_rc_mix_update_known(c, st, 0, two);
    rpl_rc_dec_norm(d);
    return 0;
}

/** Decodes nbits (0..32) equiprobable bins, most significant first. */
uint32_t rpl_rc_dec_bypass(rpl_rc_dec *d, unsigned nbits);

/** Not part of the API: rpl_rc_dec_sint()'s Exp-Golomb escape, after the 14 unary ones. */
int32_t rpl_rc_dec_sint_escape(rpl_rc_dec *d, unsigned neg);

/** Decodes a signed integer with context set s (adapted). Returns 0 and sets the error on an
 * escape that overflows int32. Inline: the zero flag, sign and unary prefix (the escape is a
 * call). */
static inline int32_t rpl_rc_dec_sint(rpl_rc_dec *d, rpl_rc_sint_ctx *s)
{
    if (!rpl_rc_dec_bit(d, &s->zero))
        return 0;
    const unsigned neg = rpl_rc_dec_bit(d, &s->sign);
    uint32_t m1 = 0; /* |v| - 1 */
    while (m1 < RPL_RC_SINT_UNARY && rpl_rc_dec_bit(d, &s->mag[m1]))
        m1++;
    if (m1 == RPL_RC_SINT_UNARY)
        return rpl_rc_dec_sint_escape(d, neg);
    const int32_t mag = (int32_t)(m1 + 1u);
    return neg ? -mag : mag;
}

/** Decodes a wide signed integer (rcmodel.h) with context set s (adapted); |v| <= 2^31 - 1
 * always (bounded work: at most 63 bins). */
int32_t rpl_rc_dec_wide(rpl_rc_dec *d, rpl_rc_wide_ctx *s);

/** rpl_rc_dec_sint() with the two-rate set s, whose zero flag, sign and first magnitude bin
 * take the contexts zero, sign and mag0 (codec v9's are not the set's own: winmodel.h). */
static inline __attribute__((always_inline)) int32_t
rpl_rc_dec_msint_nz(rpl_rc_dec *d, rpl_rc_msint_ctx *s, rpl_rc_mix *sign, rpl_rc_mix *mag0,
                    int two);

static inline int32_t rpl_rc_dec_msint(rpl_rc_dec *d, rpl_rc_msint_ctx *s, rpl_rc_mix *zero,
                                       rpl_rc_mix *sign, rpl_rc_mix *mag0, int two)
{
    if (!rpl_rc_dec_mbit(d, zero, two))
        return 0;
    return rpl_rc_dec_msint_nz(d, s, sign, mag0, two);
}

/* rpl_rc_dec_msint_nz()'s magnitude (the unary bins, first mag0's, then the escape) with
 * the sign neg already read: the signed value. */
static inline __attribute__((always_inline)) int32_t
rpl_rc_dec_mmag(rpl_rc_dec *d, rpl_rc_msint_ctx *s, rpl_rc_mix *mag0, const unsigned neg,
                int two)
{
    uint32_t m1 = 0; /* |v| - 1 */
    while (m1 < RPL_RC_SINT_UNARY && rpl_rc_dec_mbit_split(d, m1 ? &s->mag[m1] : mag0, two))
        m1++;
    if (m1 == RPL_RC_SINT_UNARY)
        return rpl_rc_dec_sint_escape(d, neg);
    const int32_t mag = (int32_t)(m1 + 1u);
    return neg ? -mag : mag;
}

/** rpl_rc_dec_msint() after a zero flag of 1: the sign, the magnitude. For a caller that
 * picks the sign's context only once the value is known to be nonzero (the window decoder
 * of codec v9: most values are zero, and the sign's context costs a neighbour sum). Always
 * inlined: its callers pass two as a constant. */
static inline __attribute__((always_inline)) int32_t
rpl_rc_dec_msint_nz(rpl_rc_dec *d, rpl_rc_msint_ctx *s, rpl_rc_mix *sign, rpl_rc_mix *mag0,
                    int two)
{
    /* two paths by the sign (rpl_rc_dec_mbit_split()), each with the magnitude's copy */
    if (rpl_rc_dec_mbit_split(d, sign, two))
        return rpl_rc_dec_mmag(d, s, mag0, 1, two);
    return rpl_rc_dec_mmag(d, s, mag0, 0, two);
}

/** rpl_rc_dec_wide() with the two-rate set s (two: rpl_rc_dec_mbit()). */
int32_t rpl_rc_dec_mwide(rpl_rc_dec *d, rpl_rc_mwide_ctx *s, int two);

/** 0, or the first error (negative RPL_ERR_*). */
static inline int rpl_rc_dec_error(const rpl_rc_dec *d)
{
    return d->err;
}

/** Input bytes consumed so far (not counting padding). */
static inline size_t rpl_rc_dec_consumed(const rpl_rc_dec *d)
{
    return (size_t)(d->cur - d->start);
}

/** After the last symbol: RPL_OK when the stream was exactly consumed and ends in a valid
 * state; the sticky error if any; RPL_ERR_FORMAT for trailing bytes or an impossible final
 * state. */
int rpl_rc_dec_end(const rpl_rc_dec *d);

#endif
