/* Internal: what the encoder and the decoder of codec v2 share (docs/bitstream.md, "Codec
 * v2"): the coder block of the header, the INDX and BLCK payloads. The coefficient coding
 * itself is common/coefmodel.h. Every field is little-endian; f64 is IEEE 754 binary64. */
#ifndef RPL_COMMON_CODEC_H
#define RPL_COMMON_CODEC_H

#include <stdint.h>

#include "common/bytes.h"

/** The newest coder version (the decoder reads RPL_CODER_VERSION_MIN ... this one). The
 * encoder writes it for a stream with windows and window_ctx (the default): v9 is v8 (its
 * coder block, the steps shaped or not) with the window contexts of docs/bitstream.md
 * "Codec v9" (common/winmodel.h, rpl_win_nbr_ctx()). */
#define RPL_CODER_VERSION 9
/** v8: v7 with the shaping's four bytes in the coder block (docs/bitstream.md "Codec v8"),
 * written where the steps are shaped per vertex (shape_alpha4 > 0) and window_ctx is 0. */
#define RPL_CODER_VERSION_V8 8
/** The version of a window stream whose detail bands may learn a basis (window_basis_detail
 * > 0, the default) and whose steps are not shaped: v7 extends v6 only by their
 * learned-basis bins (docs/bitstream.md "Codec v7"). */
#define RPL_CODER_VERSION_V7 7
/** The version of a window stream whose detail bands take no learned basis
 * (window_basis_detail 0):
 * v6, v5 with band 0's virtual neighbours (docs/bitstream.md "Codec v6"). */
#define RPL_CODER_VERSION_V6 6
/** The version of a stream without windows (rpl_coder_block.window 0): the encoder writes v3,
 * which v4 extends only by the window (and v5, v4 with each window band's basis coded, and
 * v6, v5 with band 0's virtual neighbours, and v7, v6 with the detail bands' learned bases,
 * by nothing more in the coder block). */
#define RPL_CODER_VERSION_V3 3
/** The oldest coder version the decoder still reads: v1 is v2 with every block a random-access
 * block on the HIER hierarchy, a 12-byte BLCK head and no INDX flags; v2 is v3 with every
 * random-access block's weights from its own I-frame (docs/bitstream.md, "Codec v3"). */
#define RPL_CODER_VERSION_MIN 1
/** v1, v2: u8 version, f64 rel_step, iframe_ratio, tangent_ratio, deadzone, u8 gs_sweeps,
 * u8 relax_rule, u8 iframe_rule, u8 start, u8 even_first, f64 gs_step, f64 feature_sigma,
 * u32 keyframe_interval, u32 blocks, u16 long_lag (64 bytes); v3 adds f64
 * block_iframe_ratio (72 bytes); v4 adds u8 window (73 bytes); v5's, v6's and v7's are v4's. */
#define RPL_CODER_BLOCK_SIZE_V2 64
#define RPL_CODER_BLOCK_SIZE_V3 72
#define RPL_CODER_BLOCK_SIZE 73
/** v8 adds u8 shape_alpha4, u8 shape_clamp, u8 shape_tangent, u8 shape_levels (77 bytes). */
#define RPL_CODER_BLOCK_SIZE_V8 77
/** The first coder version whose steps are shaped per vertex (common/shape.h). */
#define RPL_CODER_SHAPE_VERSION 8
/** The coder block's size in coder version `version`. */
static inline unsigned rpl_coder_block_size(unsigned version)
{
    return version >= RPL_CODER_SHAPE_VERSION ? RPL_CODER_BLOCK_SIZE_V8
           : version >= 4                     ? RPL_CODER_BLOCK_SIZE
           : version == 3                     ? RPL_CODER_BLOCK_SIZE_V3
                                              : RPL_CODER_BLOCK_SIZE_V2;
}
/** Largest gs_sweeps a decoder accepts (bounds the work per frame). */
#define RPL_CODEC_MAX_SWEEPS 64

typedef struct rpl_coder_block {
    uint8_t version;
    double rel_step;      /**< informative: the step relative to the bbox diagonal */
    double iframe_ratio;  /**< an I-frame's steps are iframe_ratio x the block's */
    double tangent_ratio; /**< tangential steps are tangent_ratio x the normal step */
    double deadzone;      /**< z of the I-frame's re-analysis (rpl_quantize) */
    uint8_t gs_sweeps;    /**< interpolation sweeps of σ */
    uint8_t relax_rule;   /**< rpl_relax_rule of the block pyramids (from the I-frame) */
    uint8_t iframe_rule;  /**< rpl_relax_rule of the I-frame pyramid (geometry-free) */
    uint8_t start;        /**< σ's starting point (rpl_sweep_start) */
    uint8_t even_first;   /**< rpl_pyramid_params.even_first */
    double gs_step;       /**< the sweeps' relaxation factor (1 Gauss-Seidel, > 1 over) */
    double feature_sigma; /**< RPL_RELAX_BILATERAL's edge-stopping scale */
    uint32_t keyframe_interval; /**< informative: the encoder's block length, 0 = one block */
    uint32_t blocks;      /**< blocks in the stream, >= 1 */
    uint16_t long_lag;    /**< the long-term prediction's lag (common/coefmodel.h), 0: none */
    /** v3: the I-frames of the random-access blocks after the first are intra-coded in the
     * weights of the stream's first I-frame with block_iframe_ratio x the block's steps (v1,
     * v2: every random-access block's I-frame is coded with geometry-free weights at
     * iframe_ratio, and its decoded geometry gives the block's weights) */
    double block_iframe_ratio;
    /** v4 - v6: the window W, 0 (every P-frame on its own, as v3) or 2 .. RPL_WIN_MAX: a
     * block's P-frames are coded in windows of W frames (common/winmodel.h); v1-v3: 0 */
    uint8_t window;
    /** v8: the per-vertex step scales of the block pyramids' detail levels
     * (common/shape.h: rpl_shape's alpha4, clamp, tangent, levels); v1-v7: none (all 0) */
    uint8_t shape_alpha4, shape_clamp, shape_tangent, shape_levels;
} rpl_coder_block;

/* v8's shaping bytes (at 73): their own functions, as each version's additions are. */
static inline void rpl_coder_block_write_shape(const rpl_coder_block *c, uint8_t *out)
{
    out[73] = c->shape_alpha4;
    out[74] = c->shape_clamp;
    out[75] = c->shape_tangent;
    out[76] = c->shape_levels;
}

static inline void rpl_coder_block_read_shape(rpl_coder_block *c, const uint8_t *in)
{
    const int v8 = c->version >= RPL_CODER_SHAPE_VERSION;
    c->shape_alpha4 = v8 ? in[73] : 0;
    c->shape_clamp = v8 ? in[74] : 0;
    c->shape_tangent = v8 ? in[75] : 0;
    c->shape_levels = v8 ? in[76] : 0;
}

/** Writes c (rpl_coder_block_size(c->version) bytes). */
static inline void rpl_coder_block_write(const rpl_coder_block *c, uint8_t *out)
{
    out[0] = c->version;
    rpl_store_f64(out + 1, c->rel_step);
    rpl_store_f64(out + 9, c->iframe_ratio);
    rpl_store_f64(out + 17, c->tangent_ratio);
    rpl_store_f64(out + 25, c->deadzone);
    out[33] = c->gs_sweeps;
    out[34] = c->relax_rule;
    out[35] = c->iframe_rule;
    out[36] = c->start;
    out[37] = c->even_first;
    rpl_store_f64(out + 38, c->gs_step);
    rpl_store_f64(out + 46, c->feature_sigma);
    rpl_store_le32(out + 54, c->keyframe_interval);
    rpl_store_le32(out + 58, c->blocks);
    out[62] = (uint8_t)c->long_lag;
    out[63] = (uint8_t)(c->long_lag >> 8);
    if (c->version >= 3)
        rpl_store_f64(out + 64, c->block_iframe_ratio);
    if (c->version >= 4)
        out[72] = c->window;
    if (c->version >= RPL_CODER_SHAPE_VERSION)
        rpl_coder_block_write_shape(c, out);
}

/** Reads a coder block of rpl_coder_block_size(in[0]) bytes (the caller checked the size). */
static inline void rpl_coder_block_read(rpl_coder_block *c, const uint8_t *in)
{
    c->version = in[0];
    c->rel_step = rpl_load_f64(in + 1);
    c->iframe_ratio = rpl_load_f64(in + 9);
    c->tangent_ratio = rpl_load_f64(in + 17);
    c->deadzone = rpl_load_f64(in + 25);
    c->gs_sweeps = in[33];
    c->relax_rule = in[34];
    c->iframe_rule = in[35];
    c->start = in[36];
    c->even_first = in[37];
    c->gs_step = rpl_load_f64(in + 38);
    c->feature_sigma = rpl_load_f64(in + 46);
    c->keyframe_interval = rpl_load_le32(in + 54);
    c->blocks = rpl_load_le32(in + 58);
    c->long_lag = (uint16_t)(in[62] | in[63] << 8);
    c->block_iframe_ratio = c->version >= 3 ? rpl_load_f64(in + 64) : c->iframe_ratio;
    c->window = c->version >= 4 ? in[72] : 0;
    rpl_coder_block_read_shape(c, in);
}

/** INDX payload: u32 blocks, then per block u32 first_frame, u32 frames, u64 offset (the
 * absolute stream offset of the block's BLCK chunk). v2: bit 31 of frames set = the block
 * continues the previous one (RPL_BLCK_SEAMLESS), so it is not a seek point. */
#define RPL_INDX_ENTRY_SIZE 16
#define RPL_INDX_CONTINUES 0x80000000u
static inline size_t rpl_indx_size(uint32_t blocks)
{
    return 4 + (size_t)RPL_INDX_ENTRY_SIZE * blocks;
}

typedef struct rpl_block_entry {
    uint32_t first_frame, frames;
    uint64_t offset;
    uint8_t kind; /**< RPL_BLCK_* (v1: RPL_BLCK_STREAM) */
} rpl_block_entry;

/** BLCK payload. v1: u32 block index, u32 first_frame, u32 frames, f64 coarse_step, then f64
 * step[k] for k = 0 .. L - 2 (12 + 8 L bytes). v2: u32 block index, u32 first_frame, u32
 * frames, u8 kind, u8 weights (RPL_WEIGHTS_*, seamless blocks; else 0), 2 zero bytes, the steps, then by kind nothing (RPL_BLCK_STREAM), the
 * block's hierarchy as a HIER payload (RPL_BLCK_OWN) or the transition from the previous
 * block's hierarchy (RPL_BLCK_SEAMLESS, common/transition.h). */
#define RPL_BLCK_HEAD_SIZE_V1 12
#define RPL_BLCK_HEAD_SIZE 16
/** Every step of a BLCK (coarse_step and step[k]) is positive, finite and below this: the
 * decoder refuses a larger one (decode/decoder.c), and the encoder's steps stay below it
 * (encode/steps.h: at most the largest power of two below it, 2^99). */
#define RPL_STEP_LIMIT 1e30
enum {
    RPL_BLCK_STREAM = 0,   /**< random access: I-frame, the HIER chunk's hierarchy */
    RPL_BLCK_OWN = 1,      /**< random access: I-frame, its own hierarchy */
    RPL_BLCK_SEAMLESS = 2, /**< continues: P-frames only, a transition, weights from the last
                                decoded frame, contexts carried over */
    RPL_BLCK_KINDS = 3
};
/** A seamless block's byte 13: where its relaxation weights come from. */
enum {
    RPL_WEIGHTS_LAST_FRAME = 0, /**< the last decoded frame */
    RPL_WEIGHTS_REFERENCE = 1,  /**< the decoded I-frame of the last random-access block */
    RPL_WEIGHTS_SOURCES = 2
};
/** The fixed part (head and steps) of a BLCK payload of coder version `version`. */
static inline size_t rpl_blck_size(uint32_t nlevels, unsigned version)
{
    return (version == 1 ? RPL_BLCK_HEAD_SIZE_V1 : RPL_BLCK_HEAD_SIZE) + 8 * (size_t)nlevels;
}

#endif
