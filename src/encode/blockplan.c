/* Block plans (encode/blockplan.h). */
#include "encode/blockplan.h"

#include <stdlib.h>
#include <string.h>

#include "common/codec.h"
#include "common/diag.h"

int rpl_block_plan_static(rpl_block_plan *plan, uint32_t nframes, uint32_t kint)
{
    memset(plan, 0, sizeof *plan);
    if (!nframes || !kint)
        return RPL_ERR_INVALID_ARG;
    const uint32_t nb = (nframes + kint - 1) / kint;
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

int rpl_block_plan_adaptive(rpl_block_plan *plan, const rpl_anim *a, const rpl_hierarchy *h0,
                            uint32_t kint, const rpl_encoder_params *params, rpl_diag *diag)
{
    (void)a;
    (void)h0;
    (void)kint;
    (void)params;
    memset(plan, 0, sizeof *plan);
    return rpl_fail(diag, RPL_ERR_UNSUPPORTED, RPL_NOWHERE,
                    "encode: the adaptive hierarchy is not built yet");
}
