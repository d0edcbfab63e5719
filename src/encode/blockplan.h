/* Internal (encoder only): the block structure of a stream (docs/bitstream.md, "Codec v2"):
 * where blocks start, of which kind (common/codec.h RPL_BLCK_*), on which hierarchy. The
 * static plan cuts the frames every keyframe_interval frames, all on the first frame's
 * hierarchy; the adaptive plan (blockification, paper §3.4) runs the hierarchy adaptation
 * (encode/adapt.h) over the frames and starts a block where the adapted hierarchy beats the
 * current block's on the quadric error by more than the threshold. Planning reads only the
 * input frames, never the coded ones, so it can run ahead of the coding (on another thread)
 * and its result does not depend on the thread count. */
#ifndef RPL_ENCODE_BLOCKPLAN_H
#define RPL_ENCODE_BLOCKPLAN_H

#include <stdint.h>

#include <ripple/encoder.h>
#include <ripple/io.h>

#include "common/hierarchy.h"
#include "encode/adapt.h"

typedef struct rpl_plan_block {
    uint32_t first_frame, frames;
    uint8_t kind;    /**< RPL_BLCK_*; block 0 is RPL_BLCK_STREAM */
    uint8_t weights; /**< RPL_BLCK_SEAMLESS: RPL_WEIGHTS_* */
    rpl_hierarchy h; /**< RPL_BLCK_OWN, RPL_BLCK_SEAMLESS: the block's hierarchy (owned, same
                          level sizes as the stream's); RPL_BLCK_STREAM: empty (the stream's) */
    uint64_t swaps, rep_changes, teleports; /**< the adaptation's operations from the start
                          of the previous block to this one's: what its transition or own
                          hierarchy carries (0 for block 0) */
} rpl_plan_block;

typedef struct rpl_block_plan {
    uint64_t swaps, rep_changes, teleports; /**< every operation the adaptation applied,
                          those after the last block's start included */
    uint32_t nblocks;
    rpl_plan_block *b; /**< nblocks, in frame order, covering every frame once (the adaptive
                            plan allocates room for one block per frame at once, so the
                            array never moves while a coder reads the finished blocks) */
} rpl_block_plan;

/** Called by the adaptive planner each time blocks 0 .. ready-1 are final (their entries are
 * not written again), and once more at the end with every block. */
typedef void (*rpl_plan_publish)(void *user, uint32_t ready);

/** How many blocks nframes frames make in blocks of kint frames (kint >= 1; the last may be
 * shorter): ceil(nframes / kint), without overflow for any kint. */
static inline uint32_t rpl_block_count(uint32_t nframes, uint32_t kint)
{
    return nframes / kint + (nframes % kint != 0);
}

/** Blocks of kint frames (kint >= 1; the last may be shorter), every one RPL_BLCK_STREAM.
 * plan is zeroed first. RPL_OK or RPL_ERR_NOMEM. */
int rpl_block_plan_static(rpl_block_plan *plan, uint32_t nframes, uint32_t kint);

/** The adaptive plan of animation a from hierarchy h0 (rpl_decimate's on frame 0 with the
 * default decimation parameters): random-access blocks every kint frames (after the first:
 * RPL_BLCK_OWN with the adapted hierarchy, or with params->block_trial RPL_BLCK_STREAM, the
 * stream's), adaptive blocks between them as params says (hierarchy, teleport,
 * block_threshold, min_block, block_start, block_trial). plan is zeroed first. RPL_OK, RPL_ERR_NOMEM,
 * or the adapter's errors (diag says). */
int rpl_block_plan_adaptive(rpl_block_plan *plan, const rpl_anim *a, const rpl_hierarchy *h0,
                            uint32_t kint, const rpl_encoder_params *params,
                            rpl_plan_publish publish, void *user, rpl_diag *diag);

/** rpl_block_plan_adaptive with the adapter's parameters ap (NULL: the defaults with
 * params->teleport and params->adapt_first_level, which is what rpl_block_plan_adaptive
 * runs; a given ap is used as it is). For measurements
 * (bench/bench_blocks): the stream format does not depend on them. */
int rpl_block_plan_adaptive_ap(rpl_block_plan *plan, const rpl_anim *a, const rpl_hierarchy *h0,
                               uint32_t kint, const rpl_encoder_params *params,
                               const rpl_adapt_params *ap, rpl_plan_publish publish,
                               void *user, rpl_diag *diag);

void rpl_block_plan_free(rpl_block_plan *plan);

#endif
