/* Internal (encoder only): the binary range encoder. The decoder is src/common/rangedec.h;
 * the probability model and the signed-integer binarisation are src/common/rcmodel.h.
 *
 * The coder (LZMA-style, our own code). State: low, the bottom of the current interval, and
 * range, its width; low holds 32 bits of the window plus one carry bit (bit 32), range is in
 * [2^24, 2^32) between symbols. A context-coded bin splits the interval at
 * bound = (range >> 15) * p0 (a multiply, no division): 0 keeps [low, low + bound), 1 keeps
 * [low + bound, low + range). A bypass bin halves range. When range drops below 2^24 the top
 * byte of low is shifted out (renormalisation, at most two bytes per context bin and one per
 * bypass bin).
 *
 * Carry: a shifted-out byte may still be incremented by a later carry out of low. The byte
 * is therefore held back ("cache"), together with the run of 0xFF bytes that followed it
 * ("pending"): a carry turns cache into cache + 1 and the 0xFFs into 0x00s, no carry emits
 * them unchanged. A byte below 0xFF with no carry settles everything held before it. The
 * stream conceptually starts with a 0x00 byte that no carry can reach (the whole interval is
 * below 1.0); it is never written.
 *
 * Flush: finish picks, in [low, low + range), the value with the most trailing zero bytes
 * (range >= 2^24 guarantees at least three of the four window bytes are zero), writes the
 * held bytes and the window, and drops the window's trailing zero bytes: the decoder reads
 * missing bytes as zeros (up to 4 of them, rangedec.h). An empty stream is 0 bytes.
 *
 * Errors stick: an allocation failure or an argument outside the documented range sets the
 * error, later calls do nothing, and rpl_rc_enc_finish() returns it. */
#ifndef RPL_ENCODE_RANGEENC_H
#define RPL_ENCODE_RANGEENC_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>

#include "common/rcio.h"
#include "common/rcmodel.h"

typedef struct rpl_rc_enc {
    uint64_t low;     /**< interval bottom: window (bits 0..31) + carry (bit 32) */
    uint32_t range;   /**< interval width, >= 2^24 between symbols */
    uint8_t cache;    /**< the last byte shifted out, held for a carry */
    uint8_t has_cache; /**< 0 until the first real byte (the virtual 0x00 is never written) */
    int err;          /**< 0 or the first RPL_ERR_* (sticky) */
    size_t pending;   /**< 0xFF bytes held after cache */
    uint8_t *buf;     /**< output, owned by the encoder */
    size_t size, cap; /**< bytes written, bytes allocated */
} rpl_rc_enc;

/** Empty encoder with no buffer yet (allocates on the first output byte). */
void rpl_rc_enc_init(rpl_rc_enc *e);

/** Starts a new stream, keeping the buffer (one stream per frame, no reallocation). Clears
 * the error. Contexts belong to the caller and are not touched. */
void rpl_rc_enc_reset(rpl_rc_enc *e);

/** Frees the buffer; e is left as after rpl_rc_enc_init(). */
void rpl_rc_enc_free(rpl_rc_enc *e);

/** Flushes and hands out the stream: *buf (owned by e, valid until the next reset / free;
 * NULL when size is 0) and *size. Returns RPL_OK, or the sticky error (RPL_ERR_NOMEM,
 * RPL_ERR_INVALID_ARG, RPL_ERR_RANGE) with *buf = NULL, *size = 0. No symbol may follow
 * before rpl_rc_enc_reset(). */
int rpl_rc_enc_finish(rpl_rc_enc *e, const uint8_t **buf, size_t *size);

/** Not part of the API: moves the top byte of low out (carry handling above). */
void rpl_rc_enc_shift_low(rpl_rc_enc *e);

/** Encodes one bin whose probability of 0 is p0 (in (0, 2^15), rcmodel.h): the interval
 * step every context kind shares, before the renormalisation (rpl_rc_enc_norm()). */
static inline void rpl_rc_enc_step(rpl_rc_enc *e, unsigned p0, unsigned bin)
{
    uint32_t bound = (e->range >> RPL_RC_PROB_BITS) * p0;
    if (bin) {
        e->low += bound;
        e->range -= bound;
    } else {
        e->range = bound;
    }
}

/** Brings the range back to >= 2^24 after rpl_rc_enc_step(). The bit functions below adapt
 * their context between the two: the context's p0 is then still in a register (the call
 * here would make the compiler load it again). */
static inline void rpl_rc_enc_norm(rpl_rc_enc *e)
{
    /* range >= 2^9 here (rcmodel.h), so at most two iterations. */
    while (e->range < (1u << 24)) {
        e->range <<= 8;
        rpl_rc_enc_shift_low(e);
    }
}

/** Codes bin (0 or 1; any nonzero is 1) with context c, then adapts c. */
static inline void rpl_rc_enc_bit(rpl_rc_enc *e, rpl_rc_prob *c, unsigned bin)
{
    rpl_rc_enc_step(e, c->p0, bin);
    rpl_rc_prob_update(c, bin);
    rpl_rc_enc_norm(e);
}

/** Encodes one bin with the two-rate context c (the window contexts, rcmodel.h) and adapts
 * it, with both rates when two is 1 (codec v9), with one when 0 (c->cap == RPL_RC_RATE_MAX):
 * rpl_rc_mix_update_k(). The rpl_rc_enc_m*() functions take two from their caller, a
 * constant per band, not a test per bin. */
static inline void rpl_rc_enc_mbit(rpl_rc_enc *e, rpl_rc_mix *c, unsigned bin, int two)
{
    rpl_rc_enc_step(e, rpl_rc_mix_p0(c), bin);
    rpl_rc_mix_update_k(c, bin, two);
    rpl_rc_enc_norm(e);
}

/** The information coded so far, in bits: every byte shifted out of low (written or held)
 * plus what the interval's width has taken of the 32-bit window. Statistics only (where the
 * bits of a frame go); the difference across a run of symbols is their cost to within a
 * fraction of a bit. */
static inline double rpl_rc_enc_bits(const rpl_rc_enc *e)
{
    return 8.0 * (double)(e->size + e->pending + e->has_cache) + 32.0 - log2((double)e->range);
}

/** Codes the nbits (0..32) low bits of value, most significant first, each with
 * probability 1/2. nbits > 32 sets RPL_ERR_INVALID_ARG. */
void rpl_rc_enc_bypass(rpl_rc_enc *e, uint32_t value, unsigned nbits);

/** The encoding side of common/rcio.h over e (e must outlive the returned value). */
rpl_rc_io rpl_rc_io_encoder(rpl_rc_enc *e);

/** Codes v in [-(2^31 - 1), 2^31 - 1] with the binarisation of rcmodel.h and context set s
 * (adapted). INT32_MIN sets RPL_ERR_RANGE and codes nothing. */
void rpl_rc_enc_sint(rpl_rc_enc *e, rpl_rc_sint_ctx *s, int32_t v);

/** Encodes a wide signed integer (rcmodel.h) with context set s (adapted); v == INT32_MIN
 * sets the error RPL_ERR_RANGE. */
void rpl_rc_enc_wide(rpl_rc_enc *e, rpl_rc_wide_ctx *s, int32_t v);

/** rpl_rc_enc_sint() with the two-rate set s, whose zero flag, sign and first magnitude bin
 * take the contexts zero, sign and mag0 (winmodel.h); two: rpl_rc_enc_mbit(). */
void rpl_rc_enc_msint(rpl_rc_enc *e, rpl_rc_msint_ctx *s, rpl_rc_mix *zero, rpl_rc_mix *sign,
                      rpl_rc_mix *mag0, int32_t v, int two);

/** rpl_rc_enc_wide() with the two-rate set s (two: rpl_rc_enc_mbit()). */
void rpl_rc_enc_mwide(rpl_rc_enc *e, rpl_rc_mwide_ctx *s, int32_t v, int two);

#endif
