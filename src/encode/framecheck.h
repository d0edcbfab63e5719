/* Internal (encoder only): what every coded frame is checked against before it counts, the
 * block coder's trial frames included (encode/blockcode.h). The encoder refuses
 * (RPL_ERR_RANGE, naming the frame, and the vertex where there is one) what would not decode
 * to within the error the caller's step asks for:
 *
 * - a value the quantiser clamps to +-2^30 steps (a step too fine for the coefficients, which
 *   rpl_encode_steps() rules out for the coarsest positions but not for the details);
 * - a reconstruction beyond the float range (the decoder would refuse the stream);
 * - when a bound is set (rpl_encode_steps() raised the coarse step beyond what the asked
 *   steps allow: encode/steps.h), a vertex decoded farther than that bound once each
 *   coordinate's error is reduced by the float spacing there.
 *
 * Deterministic: exact comparisons on the frame's numbers. Thread-safe (no state). */
#ifndef RPL_ENCODE_FRAMECHECK_H
#define RPL_ENCODE_FRAMECHECK_H

#include <stddef.h>
#include <stdint.h>

#include <ripple/common.h>

#include "common/quant.h"

/** What a frame is checked against; zero bounds: no bound check. */
typedef struct rpl_frame_check {
    double rel;         /**< the caller's relative step (for messages) */
    double bound;       /**< > 0: check every vertex against it */
    double bound_block; /**< the same for a v3 later random-access block's I-frame, coded at
                             block_iframe_ratio x the steps */
    double max_abs;     /**< the largest |coordinate| (for messages) */
} rpl_frame_check;

/** Frame f's analysis clamped `clamped` values: RPL_OK when none, else RPL_ERR_RANGE with
 * diag filled. */
int rpl_frame_check_clamped(const rpl_frame_check *chk, uint32_t f, uint64_t clamped,
                            rpl_diag *diag);

/** rpl_codec_end_frame() on frame f returned st (< 0; bad and fd as it set them): a
 * reconstruction beyond the float range (RPL_ERR_FORMAT) becomes RPL_ERR_RANGE naming the
 * vertex, any other error is passed on with fd's message. Returns the error, diag filled. */
int rpl_frame_check_end_failed(uint32_t f, int st, size_t bad, const rpl_diag *fd,
                               rpl_diag *diag);

/** Frame f's input x and its reconstruction recf (3 * nverts floats each) against chk's bound
 * (bound_block when block_iframe: the frame is a later random-access block's I-frame, coded
 * at block_iframe_ratio x the steps); q the frame's quantiser (for the message). RPL_OK, or
 * RPL_ERR_RANGE naming the first vertex beyond it, diag filled. */
int rpl_frame_check_bound(const rpl_frame_check *chk, uint32_t f, int block_iframe,
                          const float *x, const float *recf, uint32_t nverts,
                          const rpl_quantizer *q, rpl_diag *diag);

#endif
