/* Internal (encoder only, and the tests): encoding with a given block plan. */
#ifndef RPL_ENCODE_ENCODER_INTERNAL_H
#define RPL_ENCODE_ENCODER_INTERNAL_H

#include <ripple/encoder.h>

#include "encode/blockplan.h"

/** rpl_encode_anim() on hierarchy h0 (HIER; valid, built for a's connectivity) with the
 * blocks of plan (which must cover a's frames, block 0 RPL_BLCK_STREAM, every other
 * hierarchy with h0's level sizes). Rate-control targets are ignored. Same errors. */
int rpl_encode_planned(const struct rpl_anim *a, const rpl_encoder_params *params,
                       const rpl_hierarchy *h0, const rpl_block_plan *plan, uint8_t **out,
                       size_t *size, rpl_encode_stats *stats, rpl_diag *diag);

#endif
