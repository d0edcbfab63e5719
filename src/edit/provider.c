/* The blocks provider of per-frame pyramids; see provider.h. */
#include "edit/provider.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int rpl_edit_pyramids_init(rpl_edit_pyramids *b, const rpl_edit_block *blocks, uint32_t nblocks,
                         uint32_t frames_per_basis, const float *frames, uint32_t nverts,
                         uint32_t nframes, uint32_t cache_size, const rpl_pyramid_params *params)
{
    if (!b)
        return RPL_ERR_INVALID_ARG;
    memset(b, 0, sizeof *b);
    if (!blocks || nblocks == 0 || !frames || nframes == 0 || cache_size == 0 ||
        blocks[0].first != 0)
        return RPL_ERR_INVALID_ARG;
    for (uint32_t i = 0; i < nblocks; i++) {
        if (!blocks[i].h || blocks[i].h->nlevels < 1 ||
            blocks[i].h->levels[0].nverts != nverts || blocks[i].first >= nframes ||
            (i > 0 && blocks[i].first <= blocks[i - 1].first))
            return RPL_ERR_INVALID_ARG;
    }
    b->blocks = malloc(sizeof *b->blocks * nblocks);
    b->cache = calloc(cache_size, sizeof *b->cache);
    if (!b->blocks || !b->cache) {
        rpl_edit_pyramids_free(b);
        return RPL_ERR_NOMEM;
    }
    memcpy(b->blocks, blocks, sizeof *b->blocks * nblocks);
    b->nblocks = nblocks;
    b->frames_per_basis = frames_per_basis ? frames_per_basis : UINT32_MAX;
    b->frames = frames;
    b->nverts = nverts;
    b->nframes = nframes;
    b->ncache = cache_size;
    if (params)
        b->params = *params;
    else
        rpl_pyramid_default_params(&b->params);
    b->params.wavelet_only = 0;
    return RPL_OK;
}

void rpl_edit_pyramids_free(rpl_edit_pyramids *b)
{
    if (!b)
        return;
    for (uint32_t i = 0; b->cache && i < b->ncache; i++)
        if (b->cache[i].valid)
            rpl_pyramid_free(&b->cache[i].p);
    free(b->cache);
    free(b->blocks);
    memset(b, 0, sizeof *b);
}

static uint32_t block_of(const rpl_edit_pyramids *b, uint32_t f)
{
    uint32_t i = 0;
    while (i + 1 < b->nblocks && b->blocks[i + 1].first <= f)
        i++;
    return i;
}

uint64_t rpl_edit_pyramids_id(const rpl_edit_pyramids *b, uint32_t f)
{
    if (f >= b->nframes)
        f = b->nframes - 1;
    const uint32_t first = b->blocks[block_of(b, f)].first;
    /* segments restart at each block: a basis never spans two hierarchies */
    return first + (uint64_t)((f - first) / b->frames_per_basis) * b->frames_per_basis;
}

static int blocks_get(void *ctx, uint32_t frame, const rpl_pyramid **p, uint64_t *id,
                      rpl_diag *diag)
{
    rpl_edit_pyramids *b = ctx;
    if (frame >= b->nframes) {
        if (diag)
            snprintf(diag->message, sizeof diag->message,
                     "no pyramid for frame %u: the sequence has %u frames", frame, b->nframes);
        return RPL_ERR_RANGE;
    }
    const uint64_t want = rpl_edit_pyramids_id(b, frame);
    rpl_edit_cached *slot = NULL;
    for (uint32_t i = 0; i < b->ncache; i++)
        if (b->cache[i].valid && b->cache[i].id == want) {
            slot = &b->cache[i];
            break;
        }
    if (!slot) {
        slot = &b->cache[0]; /* an empty slot, else the least recently used */
        for (uint32_t i = 0; i < b->ncache; i++) {
            if (!b->cache[i].valid) {
                slot = &b->cache[i];
                break;
            }
            if (b->cache[i].used < slot->used)
                slot = &b->cache[i];
        }
        if (slot->valid)
            rpl_pyramid_free(&slot->p);
        slot->valid = 0;
        const rpl_hierarchy *h = b->blocks[block_of(b, (uint32_t)want)].h;
        int st = rpl_pyramid_build(&slot->p, NULL, h, b->frames + 3 * (size_t)b->nverts * want,
                                   &b->params);
        if (st < 0) {
            if (diag)
                snprintf(diag->message, sizeof diag->message,
                         "building the pyramid of frame %llu failed", (unsigned long long)want);
            return st;
        }
        rpl_pyramid_drop_topology(&slot->p);
        slot->valid = 1;
        slot->id = want;
        b->builds++;
    }
    slot->used = ++b->clock;
    *p = &slot->p;
    *id = want;
    return RPL_OK;
}

static uint64_t blocks_id(void *ctx, uint32_t frame)
{
    return rpl_edit_pyramids_id(ctx, frame);
}

rpl_edit_provider rpl_edit_pyramids_provider(rpl_edit_pyramids *b)
{
    rpl_edit_provider pr = {blocks_get, blocks_id, b};
    return pr;
}
