/* Block plans (encode/blockplan.h). */
#include "encode/blockplan.h"

#include <stdlib.h>
#include <string.h>

#include "common/codec.h"
#include "common/diag.h"
#include "encode/adapt.h"
#include "encode/encoder_internal.h"

int rpl_block_plan_static(rpl_block_plan *plan, uint32_t nframes, uint32_t kint)
{
    memset(plan, 0, sizeof *plan);
    if (!nframes || !kint)
        return RPL_ERR_INVALID_ARG;
    const uint32_t nb = rpl_block_count(nframes, kint);
    plan->b = calloc(nb, sizeof *plan->b);
    if (!plan->b)
        return RPL_ERR_NOMEM;
    plan->nblocks = nb;
    for (uint32_t b = 0; b < nb; b++) {
        rpl_plan_block *pb = &plan->b[b];
        pb->first_frame = b * kint;
        pb->frames = nframes - pb->first_frame < kint ? nframes - pb->first_frame : kint;
        pb->kind = RPL_BLCK_STREAM;
    }
    return RPL_OK;
}

void rpl_block_plan_free(rpl_block_plan *plan)
{
    if (!plan)
        return;
    for (uint32_t b = 0; plan->b && b < plan->nblocks; b++)
        rpl_hierarchy_free(&plan->b[b].h);
    free(plan->b);
    memset(plan, 0, sizeof *plan);
}

/* Appends a block to plan (room for cap, one per frame: never more blocks than frames). */
static rpl_plan_block *plan_push(rpl_block_plan *plan, uint32_t cap)
{
    if (plan->nblocks == cap)
        return NULL;
    rpl_plan_block *pb = &plan->b[plan->nblocks++];
    memset(pb, 0, sizeof *pb);
    return pb;
}

int rpl_block_plan_adaptive(rpl_block_plan *plan, const rpl_anim *a, const rpl_hierarchy *h0,
                            uint32_t kint, const rpl_encoder_params *params,
                            rpl_plan_publish publish, void *user, rpl_diag *diag)
{
    return rpl_block_plan_adaptive_ap(plan, a, h0, kint, params, NULL, publish, user, diag);
}

int rpl_block_plan_adaptive_ap(rpl_block_plan *plan, const rpl_anim *a, const rpl_hierarchy *h0,
                               uint32_t kint, const rpl_encoder_params *params,
                               const rpl_adapt_params *app, rpl_plan_publish publish,
                               void *user, rpl_diag *diag)
{
    memset(plan, 0, sizeof *plan);
    if (!a || !h0 || !params || !kint || !a->nframes)
        return RPL_ERR_INVALID_ARG;
    plan->b = calloc(a->nframes, sizeof *plan->b);
    if (!plan->b)
        return RPL_ERR_NOMEM;
    const uint32_t nv = a->mesh.nverts, nf = a->nframes;
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    rpl_adapt_params ap;
    rpl_adapt_default_params(&ap);
    ap.teleport = params->teleport;
    /* By default the finest clustering (level 0 -> 1) stays as built: its changes are most
     * of a transition's bytes and raise the tangential details σ leaves (docs/adapt.md,
     * "Adaptive hierarchy in the codec": cloth-flag x1.03-1.07 with it, x0.95-1.00 without). */
    ap.first_level = params->adapt_first_level;
    if (app)
        ap = *app;
    rpl_adapter *ad = NULL;
    int st = rpl_adapter_create(&ad, h0, a->mesh.tris, a->mesh.ntris, nv, a->frames, &dp, &ap,
                                diag);
    if (st < 0) {
        rpl_block_plan_free(plan);
        return st;
    }
    const uint32_t cap = nf;
    rpl_plan_block *pb = plan_push(plan, cap);
    pb->first_frame = 0;
    pb->kind = RPL_BLCK_STREAM;
    const rpl_hierarchy *cur = h0; /* the current block's */
    uint32_t start = 0;
    rpl_adapt_stats as;
    memset(&as, 0, sizeof as);
    uint64_t swaps0 = 0, reps0 = 0, tele0 = 0;
    const double keep = 1.0 - params->block_threshold;
    /* A looping motion (long-term prediction on): a block start discards the long-term
     * prediction's history, which a transition cannot carry, so the plan cuts only at the
     * random-access points (horse-gallop, lag 24 of 48 frames: one adaptive cut cost x1.2-1.37
     * with transitions of 0.004 bpvf; docs/adapt.md). The adapter still runs: random-access
     * blocks take its hierarchy (without trials). */
    const uint32_t lag = params->long_term_lag >= 0 ? (uint32_t)params->long_term_lag
                                                    : rpl_encode_loop_lag(a);
    for (uint32_t f = 1; f < nf && st >= 0; f++) {
        const float *x = a->frames + 3 * (size_t)nv * f;
        const double after0 = as.error_after;
        if ((st = rpl_adapter_improve(ad, x, &as)) < 0)
            break;
        const double adapted = as.error_after - after0; /* this frame's, after adapting */
        const int ra = f % kint == 0;
        int cut = ra;
        /* an adaptive block of min_block frames at least, also before the next random-access
         * block or the end */
        const uint32_t next_ra = (f / kint + 1) * (uint64_t)kint < nf ? (f / kint + 1) * kint : nf;
        if (!ra && !lag && f - start >= params->min_block && next_ra - f >= params->min_block) {
            double e = 0;
            if ((st = rpl_adapter_error(ad, cur, x, &e)) < 0)
                break;
            cut = adapted < keep * e;
        }
        if (!cut)
            continue;
        plan->b[plan->nblocks - 1].frames = f - start;
        if (publish)
            publish(user, plan->nblocks);
        pb = plan_push(plan, cap); /* f > first frame of the last block: room is left */
        pb->swaps = as.swaps - swaps0;
        pb->rep_changes = as.rep_changes - reps0;
        pb->teleports = as.teleports - tele0;
        swaps0 = as.swaps;
        reps0 = as.rep_changes;
        tele0 = as.teleports;
        pb->first_frame = start = f;
        pb->weights = params->block_start == RPL_BLOCK_START_SEAMLESS_LAST
                          ? RPL_WEIGHTS_LAST_FRAME
                          : RPL_WEIGHTS_REFERENCE;
        if (ra && params->block_trial) {
            /* With trials only what a trial decides changes the hierarchy: a random-access
             * block takes the stream's (an own one is coded whole, 1-4 KB, and cost cloth-flag
             * and elastic-cow 4-5 % at --keyframe-interval 30); the next proposal is coded
             * from it. */
            pb->kind = RPL_BLCK_STREAM;
            cur = h0;
            continue;
        }
        pb->kind = ra || params->block_start == RPL_BLOCK_START_IFRAME ? RPL_BLCK_OWN
                                                                       : RPL_BLCK_SEAMLESS;
        if ((st = rpl_adapter_get(ad, &pb->h, diag)) < 0)
            break;
        cur = &pb->h;
    }
    if (st >= 0) {
        plan->b[plan->nblocks - 1].frames = nf - start;
    }
    plan->swaps = as.swaps;
    plan->rep_changes = as.rep_changes;
    plan->teleports = as.teleports;
    rpl_adapter_free(ad);
    if (st >= 0 && publish)
        publish(user, plan->nblocks);
    return st; /* on failure the caller frees the plan (a coder may still read its blocks) */
}
