/* The range coder's two-sided interface and its binarisations (common/rcio.h). */
#include "common/rcio.h"

static unsigned dec_bit(void *self, rpl_rc_prob *c, unsigned bin)
{
    (void)bin;
    return rpl_rc_dec_bit(self, c);
}

static uint32_t dec_bypass(void *self, uint32_t value, unsigned nbits)
{
    (void)value;
    return rpl_rc_dec_bypass(self, nbits);
}

static int dec_error(void *self)
{
    return rpl_rc_dec_error(self);
}

rpl_rc_io rpl_rc_io_decoder(rpl_rc_dec *d)
{
    rpl_rc_io io = {dec_bit, dec_bypass, dec_error, d, 0};
    return io;
}

uint32_t rpl_rc_io_uint(const rpl_rc_io *io, rpl_rc_prob ctx[RPL_RC_UINT_CTX], uint32_t v)
{
    uint64_t w = (uint64_t)v + 1;
    unsigned n = 0;
    while (n < 32 && (w >> (n + 1)))
        n++; /* n = floor(log2 w), 0..32 */
    unsigned got = 0;
    for (;;) {
        unsigned more = io->bit(io->self, &ctx[got < 32 ? got : 32], got < n);
        if (!more)
            break;
        if (++got > 31)
            return UINT32_MAX; /* w < 2^32 has at most 31 extra bits */
    }
    uint64_t low = got ? io->bypass(io->self, (uint32_t)(w & ((1ull << got) - 1)), got) : 0;
    uint64_t r = ((1ull << got) | low) - 1;
    return r < UINT32_MAX ? (uint32_t)r : UINT32_MAX;
}

void rpl_rc_sctx_init(rpl_rc_sctx *s)
{
    rpl_rc_prob_init(&s->zero);
    rpl_rc_prob_init(&s->sign);
    rpl_rc_prob_init_array(s->mag, RPL_RC_UINT_CTX);
}

int64_t rpl_rc_io_sint(const rpl_rc_io *io, rpl_rc_sctx *s, int64_t v)
{
    if (!io->bit(io->self, &s->zero, v != 0))
        return 0;
    unsigned neg = io->bit(io->self, &s->sign, v < 0);
    uint64_t m = v < 0 ? (uint64_t)0 - (uint64_t)v : (uint64_t)v;
    uint32_t u = rpl_rc_io_uint(io, s->mag, m ? (uint32_t)(m - 1) : 0);
    if (u == UINT32_MAX)
        return INT64_MIN;
    int64_t r = (int64_t)u + 1;
    return neg ? -r : r;
}

uint32_t rpl_rc_io_index(const rpl_rc_io *io, rpl_rc_prob *ctx, unsigned nctx, uint32_t n,
                         uint32_t v)
{
    uint32_t i = 0;
    while (i + 1 < n && io->bit(io->self, &ctx[i < nctx ? i : nctx - 1], i < v))
        i++;
    return i;
}
