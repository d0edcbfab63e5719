/* Internal: rate control for rpl_encode_anim() (include/ripple/encoder.h, target_bpvf,
 * max_error, quality). The encoder is deterministic in rel_step, so rate control is a search
 * over rel_step that re-runs the whole encoder with the target cleared; nothing inside the
 * codec knows about it. */
#ifndef RPL_ENCODE_RATECONTROL_H
#define RPL_ENCODE_RATECONTROL_H

#include <ripple/encoder.h>

/** The finest relative step the search tries: below it the step approaches the float
 * precision of the input (2^-24 relative), and a finer step only codes rounding noise. */
#define RPL_RATECTL_MIN_STEP 1e-6

/** Encodes the search may run for target_bpvf and max_error (a last encode that restores
 * the caller's reconstruction buffer comes on top). */
#define RPL_RATECTL_MAX_PASSES 12

/** Nonzero when p asks for rate control (any of the three targets is nonzero). */
int rpl_ratectl_has_target(const rpl_encoder_params *p);

/** rpl_encode_anim() with a target: validates the targets (RPL_ERR_INVALID_ARG: more than one
 * set, negative, NaN, quality outside [1, 100]), chooses rel_step (params->rel_step is
 * ignored) and returns that stream, with stats->chosen_rel_step, passes and
 * measured_max_error filled. RPL_ERR_RANGE when the target cannot be met on this input
 * (diag says why and what the reachable end gives). Same contract as rpl_encode_anim()
 * otherwise. */
int rpl_encode_rate_controlled(const struct rpl_anim *a, const rpl_encoder_params *params,
                               uint8_t **out, size_t *size, rpl_encode_stats *stats,
                               rpl_diag *diag);

#endif
