/* Internal (encoder only, and the tests): encoding with a given block plan. */
#ifndef RPL_ENCODE_ENCODER_INTERNAL_H
#define RPL_ENCODE_ENCODER_INTERNAL_H

#include <ripple/encoder.h>

#include "common/shape.h"
#include "encode/blockplan.h"

/** rpl_encode_anim() on hierarchy h0 (HIER; valid, built for a's connectivity) with the
 * blocks of plan (which must cover a's frames, block 0 RPL_BLCK_STREAM, every other
 * hierarchy with h0's level sizes). Every block is coded as planned, unless
 * params->hierarchy is RPL_HIERARCHY_ADAPTIVE with block_trial: then each seamless block is
 * a proposal decided by trial (encode/blockcode.h). Rate-control targets are ignored. Same
 * errors. */
int rpl_encode_planned(const struct rpl_anim *a, const rpl_encoder_params *params,
                       const rpl_hierarchy *h0, const rpl_block_plan *plan, uint8_t **out,
                       size_t *size, rpl_encode_stats *stats, rpl_diag *diag);

/** The long-term lag rpl_encode_anim() uses when params->long_term_lag is -1 (encoder.c): the
 * period of a looping motion (2 .. 64), or 0 when the motion does not loop (or the 24 bytes
 * per frame it allocates are not there). Deterministic; thread-safe. The adaptive plan reads it: a block cut discards the
 * long-term prediction's history (blockplan.c). */
uint32_t rpl_encode_loop_lag(const struct rpl_anim *a);

/** What rpl_encode_loop_lag() decides from: means[L] (RPL_COEF_MAX_LAG + 1 entries, 0 where
 * not computed) the mean centred distance between the sampled vertices of frames t and t - L,
 * for L = 1 .. the returned maxl (< 2: too few frames, nothing computed; -1: no memory), by
 * the version among flags & rpl_cpu_flags() (common/kernels.h; every version the same
 * doubles, tests/test_kernels.c). */
int rpl_encode_loop_lag_means(const struct rpl_anim *a, unsigned flags, double *means);

/** What RPL_HIERARCHY_AUTO becomes for a with params (long_term_lag already resolved, >= 0):
 * RPL_HIERARCHY_ADAPTIVE or RPL_HIERARCHY_STATIC (encoder.c says why). */
uint8_t rpl_encode_auto_hierarchy(const struct rpl_anim *a, const rpl_encoder_params *params);

/** Tests only: the coder version of the streams with windows that the encodes after it
 * write without the detail bands' learned basis (window_basis_detail 0),
 * RPL_CODER_VERSION_V6 (the default) or 5 (band 0 without codec v6's virtual
 * neighbours, docs/bitstream.md "Codec v6": so a test measures what they save); anything
 * else is taken as the default. Process-wide: not to be called while an encode runs. */
void rpl_encode_set_window_version(unsigned version);

/** The coder version of a stream with windows (rpl_encode_set_window_version()). */
unsigned rpl_encode_window_version(void);

/** The v8 shaping the encoder states for params (common/shape.h) on hierarchy h, frame0
 * the first frame's positions (3 per M_0 vertex), into sh, and each detail level k's gain
 * into gain[k] (h->nlevels - 1 entries): the arithmetic mean of level k's scales over its
 * odd vertices on frame 0 when shape_alpha4 is RPL_ENCODER_SHAPE_AUTO and the level is
 * shaped, else 1; the encoder divides the level's step by it, so that the shaping moves
 * step between a level's vertices more than between the levels (the level ratio's
 * balance). None (sh all 0, gains 1) when shape_alpha4 is 0, or when it is
 * RPL_ENCODER_SHAPE_AUTO and the coefficient of variation of level 0's l_v on frame 0 is
 * below RPL_ENCODER_SHAPE_MIN_VARIATION (near-uniform meshes, the cloths' 0.09: shaping
 * them costs on both metrics, docs/results.md "Per-vertex steps by default"); else alpha4
 * = shape_alpha4 (or RPL_ENCODER_SHAPE_AUTO_ALPHA4) with the fixed clamp, components and
 * levels below. An explicit shape_alpha4 keeps the level steps (the streams it wrote
 * before). Encoder-only (the format is v8's): sqrt and arithmetic only.
 * Returns RPL_OK or RPL_ERR_NOMEM / a topology error (sh then all 0). */
#define RPL_ENCODER_SHAPE_CLAMP 4
#define RPL_ENCODER_SHAPE_TANGENT 1
#define RPL_ENCODER_SHAPE_LEVELS 255
#define RPL_ENCODER_SHAPE_AUTO_ALPHA4 1
#define RPL_ENCODER_SHAPE_MIN_VARIATION 0.25
int rpl_encode_shape(const rpl_encoder_params *params, const rpl_hierarchy *h,
                     const float *frame0, rpl_shape *sh, double *gain);

#endif
