/* The hierarchies of a sequence, block by block: built on an animation (decimation, and the
 * encoder's adaptive block plan) or collected from a decoder; see ripple/edit.h. */
#include "edit/blocks.h"

#include <stdlib.h>
#include <string.h>

#include <ripple/io.h>

#include "common/diag.h"
#include "common/params.h"
#include "decode/decoder_internal.h"
#include "encode/blockplan.h"
#include "encode/decimate.h"

void rpl_edit_hierarchy_default_params(rpl_edit_hierarchy_params *p)
{
    if (!p)
        return;
    memset(p, 0, sizeof *p);
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    p->remove_fraction = dp.remove_fraction;
    p->min_vertices = dp.min_vertices;
    rpl_encoder_default_params(&p->adapt);
    p->adapt.hierarchy = RPL_HIERARCHY_STATIC; /* the encoder's auto is for streams */
    /* every block the quadric rule finds is taken (no trials): its own threshold */
    p->adapt.block_threshold = RPL_ENCODER_QUADRIC_BLOCK_THRESHOLD;
}

int rpl_edit_blocks_create(rpl_edit_blocks **out)
{
    if (!out)
        return RPL_ERR_INVALID_ARG;
    *out = calloc(1, sizeof **out);
    if (!*out)
        return RPL_ERR_NOMEM;
    (*out)->last_block = UINT32_MAX;
    return RPL_OK;
}

void rpl_edit_blocks_destroy(rpl_edit_blocks **b)
{
    if (!b || !*b)
        return;
    for (uint32_t i = 0; i < (*b)->n; i++)
        rpl_hierarchy_free(&(*b)->h[i]);
    free((*b)->first);
    free((*b)->h);
    free(*b);
    *b = NULL;
}

uint32_t rpl_edit_blocks_count(const rpl_edit_blocks *b)
{
    return b ? b->n : 0;
}

int rpl_edit_blocks_get(const rpl_edit_blocks *b, uint32_t i, uint32_t *first_frame,
                        uint32_t *levels)
{
    if (!b || i >= b->n)
        return RPL_ERR_RANGE;
    if (first_frame)
        *first_frame = b->first[i];
    if (levels)
        *levels = b->h[i].nlevels;
    return RPL_OK;
}

/* Room for one more block starting at frame first (zeroed); NULL when out of memory. */
static rpl_hierarchy *push(rpl_edit_blocks *b, uint32_t first)
{
    if (b->n == b->cap) {
        const uint32_t cap = b->cap ? 2 * b->cap : 4;
        uint32_t *nf = realloc(b->first, sizeof *nf * cap);
        if (!nf)
            return NULL;
        b->first = nf;
        rpl_hierarchy *nh = realloc(b->h, sizeof *nh * cap);
        if (!nh)
            return NULL;
        b->h = nh;
        b->cap = cap;
    }
    b->first[b->n] = first;
    memset(&b->h[b->n], 0, sizeof b->h[b->n]);
    return &b->h[b->n++];
}

int rpl_edit_blocks_add_decoded(rpl_edit_blocks *b, const rpl_decoder *d, rpl_diag *diag)
{
    if (!b || !d)
        return RPL_ERR_INVALID_ARG;
    const rpl_hierarchy *h = NULL;
    uint32_t first = 0;
    int st = rpl_decoder_frame_hierarchy(d, &h, &first);
    if (st < 0)
        return rpl_fail(diag, st, RPL_NOWHERE, "no decoded frame to take a hierarchy from (%s)",
                        rpl_strerror(st));
    if (first == b->last_block)
        return RPL_OK;
    if (b->last_block != UINT32_MAX && first < b->last_block)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "frames out of order: block at frame %u after the one at %u", first,
                        b->last_block);
    b->last_block = first;
    /* blocks on one hierarchy (e.g. a static stream's random-access blocks) are one block */
    if (b->n > 0 && rpl_hierarchy_equal(h, &b->h[b->n - 1]))
        return RPL_OK;
    rpl_hierarchy *dst = push(b, first);
    if (!dst)
        return rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE, "out of memory");
    st = rpl_hierarchy_copy(dst, NULL, h);
    if (st < 0) {
        b->n--; /* dst holds nothing on failure */
        return rpl_fail(diag, st, RPL_NOWHERE, "copying the hierarchy of the block at frame %u: %s",
                        first, rpl_strerror(st));
    }
    return RPL_OK;
}

/* The time-varying hierarchy from b's only block (frame 0's): the encoder's block plan with
 * ep's adaptive options and no random-access blocks (kint = the frame count); each later
 * block's hierarchy is moved into b. */
static int adaptive_blocks(rpl_edit_blocks *b, const rpl_mesh *mesh, const float *frames,
                           uint32_t nframes, const rpl_encoder_params *ep, rpl_diag *diag)
{
    rpl_anim a; /* a view: the planner only reads it */
    memset(&a, 0, sizeof a);
    a.mesh = *mesh;
    a.nframes = nframes;
    a.frames = (float *)frames;
    rpl_block_plan plan;
    int st = rpl_block_plan_adaptive(&plan, &a, &b->h[0], nframes, ep, NULL, NULL, diag);
    for (uint32_t i = 1; st >= 0 && i < plan.nblocks; i++) {
        rpl_hierarchy *h = push(b, plan.b[i].first_frame);
        if (!h) {
            st = RPL_ERR_NOMEM;
            break;
        }
        *h = plan.b[i].h;
        memset(&plan.b[i].h, 0, sizeof plan.b[i].h);
    }
    rpl_block_plan_free(&plan);
    return st;
}

int rpl_edit_blocks_build(rpl_edit_blocks **out, const rpl_mesh *mesh, const float *frames,
                          uint32_t nframes, const rpl_edit_hierarchy_params *p, rpl_diag *diag)
{
    if (!out)
        return RPL_ERR_INVALID_ARG;
    *out = NULL;
    if (!mesh || !frames || nframes == 0 || !mesh->tris)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "rpl_edit_blocks_build: NULL argument or no frame");
    rpl_edit_hierarchy_params def;
    if (!p) {
        rpl_edit_hierarchy_default_params(&def);
        p = &def;
    }
    RPL_TRY(RPL_PARAMS_CHECK_LAYOUT("rpl_edit_blocks_build: adapt (rpl_encoder_params)",
                                    "rpl_edit_hierarchy_default_params", &p->adapt,
                                    RPL_ENCODER_PARAMS_LAYOUT, diag));
    const int adaptive = p->adapt.hierarchy == RPL_HIERARCHY_ADAPTIVE;
    if (p->reference_frame >= nframes)
        return rpl_fail(diag, RPL_ERR_RANGE, RPL_NOWHERE,
                        "reference frame %u out of range 0..%u", p->reference_frame, nframes - 1);
    if (adaptive && p->reference_frame != 0)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "the adaptive hierarchy is built on frame 0, not frame %u",
                        p->reference_frame);
    if (p->adapt.hierarchy > RPL_HIERARCHY_ADAPTIVE)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "hierarchy %u: static or adaptive (auto is the encoder's)",
                        p->adapt.hierarchy);
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    dp.remove_fraction = p->remove_fraction;
    dp.min_vertices = p->min_vertices;
    int st = rpl_edit_blocks_create(out);
    if (st < 0)
        return st;
    rpl_hierarchy *h0 = push(*out, 0);
    const size_t n3 = 3 * (size_t)mesh->nverts;
    st = h0 ? rpl_decimate(h0, mesh->tris, mesh->ntris, mesh->nverts,
                           frames + n3 * p->reference_frame, &dp, NULL, diag)
            : RPL_ERR_NOMEM;
    if (st < 0 && h0)
        (*out)->n--;
    if (st >= 0 && adaptive)
        st = adaptive_blocks(*out, mesh, frames, nframes, &p->adapt, diag);
    if (st < 0)
        rpl_edit_blocks_destroy(out);
    return st;
}
