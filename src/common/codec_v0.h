/* Internal: what the encoder and the decoder of stream v0 share (docs/bitstream.md,
 * "Codec v0"): the coder block of the header, the BLCK payload, the contexts of the
 * coefficient residuals. */
#ifndef RPL_COMMON_CODEC_V0_H
#define RPL_COMMON_CODEC_V0_H

#include <stdint.h>
#include <string.h>

#include "common/pyramid.h"
#include "common/rcmodel.h"

#define RPL_CODER_VERSION 0
/** u8 version, f64 rel_step, f64 iframe_ratio, f64 tangent_ratio, f64 deadzone, u8 sweeps */
#define RPL_CODER_BLOCK_SIZE 34
/** Residual classes of a coefficient's previous residual: 0, +-1, other. */
#define RPL_CODEC_NCLASS 3
/** Largest gs_sweeps a decoder accepts (bounds the work per frame). */
#define RPL_CODEC_MAX_SWEEPS 64

typedef struct rpl_coder_block {
    uint8_t version;
    double rel_step, iframe_ratio, tangent_ratio, deadzone;
    uint8_t gs_sweeps;
} rpl_coder_block;

static inline void rpl_put_f64(uint8_t *p, double v)
{
    uint64_t u;
    memcpy(&u, &v, 8);
    for (int i = 0; i < 8; i++)
        p[i] = (uint8_t)(u >> (8 * i));
}

static inline double rpl_get_f64(const uint8_t *p)
{
    uint64_t u = 0;
    for (int i = 0; i < 8; i++)
        u |= (uint64_t)p[i] << (8 * i);
    double v;
    memcpy(&v, &u, 8);
    return v;
}

static inline void rpl_coder_block_write(const rpl_coder_block *c, uint8_t out[RPL_CODER_BLOCK_SIZE])
{
    out[0] = c->version;
    rpl_put_f64(out + 1, c->rel_step);
    rpl_put_f64(out + 9, c->iframe_ratio);
    rpl_put_f64(out + 17, c->tangent_ratio);
    rpl_put_f64(out + 25, c->deadzone);
    out[33] = c->gs_sweeps;
}

/** Context set of coefficient entry i (coefficient i / 3, component i % 3) of level lv
 * whose previous residual had class cls. */
static inline size_t rpl_codec_ctx_index(uint32_t lv, size_t i, uint8_t cls)
{
    return ((size_t)lv * 2 + (i % 3 != 0)) * RPL_CODEC_NCLASS + cls;
}

static inline uint8_t rpl_codec_class(int32_t r)
{
    return r == 0 ? 0 : (r == 1 || r == -1) ? 1 : 2;
}

#endif
