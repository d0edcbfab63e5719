/* Internal: one interface over the range encoder and the range decoder, so that a single
 * "walker" function both codes and decodes a structure and the two sides cannot disagree on
 * a symbol (hierarchy transitions, the MESH and HIER payloads). Encoding, every call codes
 * the value it is given and returns it; decoding, it ignores the value and returns the
 * decoded one. The binarisations below are built on the two primitives, so they too are one
 * code path for both sides.
 *
 * The decoder's side never fails here: a stream that runs out or a prefix no encoder writes
 * shows up as a sticky error of the range decoder (rpl_rc_dec_error()) or as a returned
 * value the caller must range-check (documented per function); the caller checks the
 * decoder's error once per structure. */
#ifndef RPL_COMMON_RCIO_H
#define RPL_COMMON_RCIO_H

#include <stddef.h>
#include <stdint.h>

#include "common/rangedec.h"
#include "common/rcmodel.h"

typedef struct rpl_rc_io {
    /** Encoding: codes bin (0 or 1) with context c and returns it. Decoding: returns the
     * decoded bin (the argument is ignored). c adapts either way. */
    unsigned (*bit)(void *self, rpl_rc_prob *c, unsigned bin);
    /** The same for nbits (0..32) equiprobable bits, most significant first. */
    uint32_t (*bypass)(void *self, uint32_t value, unsigned nbits);
    /** 0, or the coder's sticky error (decoding: the stream ran out or is invalid), so a
     * walker can stop early instead of decoding zeros to the end of its counts. */
    int (*error)(void *self);
    void *self;
    int encoding; /**< 1 when the values passed in are the truth (the encoder) */
} rpl_rc_io;

/** The decoding side over d (d must outlive the returned value). */
rpl_rc_io rpl_rc_io_decoder(rpl_rc_dec *d);

/** Adaptive Elias-gamma contexts: the prefix bin i has context i (the last one for i >= 32). */
#define RPL_RC_UINT_CTX 33

/** Codes v < 2^32 - 1 as Elias-gamma of v + 1: n = floor(log2(v + 1)) in unary with adaptive
 * bins ctx[0..n], then the n low bits of v + 1 in bypass. At most 32 + 31 bins. Decoding
 * returns UINT32_MAX on a prefix no encoder writes (more than 31 ones). */
uint32_t rpl_rc_io_uint(const rpl_rc_io *io, rpl_rc_prob ctx[RPL_RC_UINT_CTX], uint32_t v);

/** Contexts of a signed value: zero flag, sign, magnitude - 1 as a uint. */
typedef struct rpl_rc_sctx {
    rpl_rc_prob zero, sign;
    rpl_rc_prob mag[RPL_RC_UINT_CTX];
} rpl_rc_sctx;

void rpl_rc_sctx_init(rpl_rc_sctx *s);

/** Codes v with |v| <= 2^32 - 1 (the zero bin, the sign bin, |v| - 1 as a uint). Decoding
 * returns INT64_MIN for a value no encoder writes. */
int64_t rpl_rc_io_sint(const rpl_rc_io *io, rpl_rc_sctx *s, int64_t v);

/** Codes v < n (n >= 1; nothing when n == 1) as a truncated unary code: for i = 0 .. v - 1 a
 * 1 with context ctx[min(i, nctx - 1)], then a 0 unless v == n - 1. */
uint32_t rpl_rc_io_index(const rpl_rc_io *io, rpl_rc_prob *ctx, unsigned nctx, uint32_t n,
                         uint32_t v);

/** Bits needed for a value < n in bypass: bit length of n - 1 (0 for n <= 1). */
static inline unsigned rpl_rc_bits_for(uint32_t n)
{
    unsigned b = 0;
    uint32_t m = n ? n - 1 : 0;
    while (m) {
        b++;
        m >>= 1;
    }
    return b;
}

#endif
