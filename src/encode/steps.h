/* Internal: the quantiser steps the encoder writes in every BLCK (docs/bitstream.md, "BLCK
 * payload"), from the caller's relative step and the animation's extent, kept within what the
 * format carries and what the quantiser counts, so that no input gives a stream its decoder
 * refuses or a value the coder cannot represent:
 *
 * - every step is at most RPL_ENCODE_STEP_MAX = 2^99, the largest power of two below the
 *   format's RPL_STEP_LIMIT = 10^30 that the decoder checks (common/codec.h): an extent of
 *   10^27 and more (10^34 at the default step) gets steps finer than asked, which only
 *   lowers the error;
 * - the coarsest positions, coded in global coordinates, are at most 2^29 steps of the
 *   I-frame: its coarse step is at least 2^-29 of the largest coordinate magnitude M. That
 *   raises the coarse step only when the asked one is below M / 2^29, 1/32 to 1/64 of a
 *   float's spacing at M (an animation far from the origin, or a step near the float
 *   precision of its coordinates), so the added error stays below the input's own precision;
 * - when that floor exceeds 2^99 (M above 2^127, near FLT_MAX), the I-frame ratio is raised
 *   instead (at most to 1: M < 2^128 for any float).
 * The floor can make the error bound larger than the asked steps give (coordinates of very
 * different magnitudes, e.g. one at 1e30 and one at 3e38): the encoder then checks every
 * decoded vertex against the asked bound (encode/framecheck.h).
 *
 * Deterministic: powers of two and the caller's numbers only. */
#ifndef RPL_ENCODE_STEPS_H
#define RPL_ENCODE_STEPS_H

#include <math.h>
#include <stdint.h>

#include "common/codec.h"

/** The largest step the encoder writes: the largest power of two below RPL_STEP_LIMIT
 * (2^99 = 6.3e29 for 10^30), so that scaling by it stays exact. */
#define RPL_ENCODE_STEP_MAX ldexp(1.0, ilogb(nextafter(RPL_STEP_LIMIT, 0.0)))
/** The coarsest positions quantise to at most 2^RPL_ENCODE_COARSE_BITS steps (half the
 * quantiser's range, RPL_QUANT_MAX = 2^30, which leaves room for rounding). */
#define RPL_ENCODE_COARSE_BITS 29

/** The most levels a pyramid has (rpl_hierarchy: nlevels <= 64), so at most 63 detail steps. */
#define RPL_ENCODE_MAX_STEPS 64

typedef struct rpl_step_plan {
    double step[RPL_ENCODE_MAX_STEPS]; /**< detail step of level k (0 the finest) */
    double coarse_step;                /**< the coarsest positions' */
    double asked[RPL_ENCODE_MAX_STEPS]; /**< the steps as asked, before the cap */
    double asked_coarse;               /**< the coarse step as asked, before cap and floor */
    double iframe_ratio;               /**< the caller's, or larger (see above) */
    int capped;                        /**< some step was lowered to RPL_ENCODE_STEP_MAX */
    int floored;                       /**< the coarse step was raised for M */
} rpl_step_plan;

/** The first I-frame's ratio the encoder plans with: asked (rpl_encoder_params.iframe_ratio,
 * in [0, 1]) when positive, else by the number of random-access blocks:
 * RPL_ENCODER_IFRAME_RATIO_ONE_BLOCK for one, RPL_ENCODER_IFRAME_RATIO_TWO_BLOCKS for two,
 * RPL_ENCODER_IFRAME_RATIO_BLOCKS for more. Always in (0, 1], so 0 never reaches the
 * steps. */
double rpl_encode_iframe_ratio(double asked, uint32_t blocks);

/** The steps of a pyramid with n + 1 levels (n <= RPL_ENCODE_MAX_STEPS - 1 detail levels):
 * step[k] = min(rel * diagonal * level_ratio^k, 2^99), coarse_step = half the coarsest
 * detail step (half of min(rel * diagonal, 2^99) when n = 0), raised to the floor above for
 * max_abs (the largest |coordinate| of every frame), with iframe_ratio raised when needed.
 * Arguments as rpl_encoder_params checks them (rel, level_ratio and iframe_ratio positive,
 * diagonal positive and finite, max_abs finite). */
void rpl_encode_steps(uint32_t n, double rel, double diagonal, double level_ratio,
                      double iframe_ratio, double max_abs, rpl_step_plan *out);

#endif
