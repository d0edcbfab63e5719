/* The public editor and edit sets (ripple/edit.h) over the edit engine, the pyramid
 * provider and the authoring functions. */
#include "edit/editor.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/diag.h"
#include "edit/author.h"
#include "edit/blocks.h"
#include "edit/edit.h"

void rpl_editor_default_params(rpl_editor_params *p)
{
    if (!p)
        return;
    memset(p, 0, sizeof *p);
    p->basis_frames = 1;
}

void rpl_editor_destroy(rpl_editor **ed)
{
    if (!ed || !*ed)
        return;
    rpl_edit_engine_free(&(*ed)->eng);
    rpl_edit_pyramids_free(&(*ed)->pyr);
    free((*ed)->blk);
    free((*ed)->out);
    free(*ed);
    *ed = NULL;
}

int rpl_editor_create(rpl_editor **out, const rpl_mesh *mesh, const float *frames,
                      uint32_t nframes, const rpl_edit_blocks *blocks, const rpl_editor_params *p,
                      rpl_diag *diag)
{
    if (!out)
        return RPL_ERR_INVALID_ARG;
    *out = NULL;
    if (!mesh || !frames || nframes == 0 || !blocks || blocks->n == 0 || mesh->nverts == 0)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "rpl_editor_create: NULL argument, no frame or no block");
    rpl_editor_params def;
    if (!p) {
        rpl_editor_default_params(&def);
        p = &def;
    }
    if (p->basis_smoothing > 1000)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "basis smoothing window %u out of range 0..1000", p->basis_smoothing);
    for (uint32_t i = 0; i < blocks->n; i++) {
        if (blocks->first[i] >= nframes || (i == 0 && blocks->first[0] != 0))
            return rpl_fail(diag, RPL_ERR_MISMATCH, RPL_NOWHERE,
                            "block %u starts at frame %u: the animation has %u frames", i,
                            blocks->first[i], nframes);
        if (blocks->h[i].levels[0].nverts != mesh->nverts)
            return rpl_fail(diag, RPL_ERR_MISMATCH, RPL_NOWHERE,
                            "block %u's hierarchy has %u vertices, the animation %u", i,
                            blocks->h[i].levels[0].nverts, mesh->nverts);
    }
    rpl_editor *ed = calloc(1, sizeof *ed);
    if (!ed)
        return RPL_ERR_NOMEM;
    ed->mesh = mesh;
    ed->nframes = nframes;
    ed->window = p->basis_smoothing;
    ed->blk = malloc(sizeof *ed->blk * blocks->n);
    ed->out = malloc(sizeof(double) * 3 * (size_t)mesh->nverts);
    int st = ed->blk && ed->out ? RPL_OK : RPL_ERR_NOMEM;
    for (uint32_t i = 0; st >= 0 && i < blocks->n; i++) {
        ed->blk[i].first = blocks->first[i];
        ed->blk[i].h = &blocks->h[i];
    }
    /* basis smoothing over W frames on each side uses up to 2W + 1 pyramids, one more for
     * the next frame's window */
    if (st >= 0)
        st = rpl_edit_pyramids_init(&ed->pyr, ed->blk, blocks->n, p->basis_frames, frames,
                                    mesh->nverts, nframes, 2 * p->basis_smoothing + 2, NULL);
    if (st >= 0)
        st = rpl_edit_engine_init(&ed->eng, mesh, frames, nframes,
                                  rpl_edit_pyramids_provider(&ed->pyr));
    if (st < 0) {
        rpl_editor_destroy(&ed);
        return rpl_fail(diag, st, RPL_NOWHERE, "setting up the editor: %s", rpl_strerror(st));
    }
    *out = ed;
    return RPL_OK;
}

int rpl_editor_levels(rpl_editor *ed, uint32_t frame, uint32_t *levels, rpl_diag *diag)
{
    if (!ed || !levels)
        return RPL_ERR_INVALID_ARG;
    uint32_t top;
    int st = rpl_edit_engine_top_level(&ed->eng, frame, &top, diag);
    if (st >= 0)
        *levels = top + 1;
    return st;
}

int rpl_editor_edit_frame(rpl_editor *ed, const rpl_edit_set *s, uint32_t frame, float *out,
                          rpl_diag *diag)
{
    if (!ed || !s || !out)
        return RPL_ERR_INVALID_ARG;
    uint32_t used = 0;
    int st = rpl_edit_engine_frame(&ed->eng, s, frame, ed->window, ed->out, &used, diag);
    if (st < 0)
        return st;
    const size_t n3 = 3 * (size_t)ed->mesh->nverts;
    for (size_t i = 0; i < n3; i++) {
        out[i] = (float)ed->out[i];
        if (!isfinite(out[i]))
            return rpl_fail(diag, RPL_ERR_NONFINITE,
                            ((rpl_place){-1, -1, -1, frame, (int64_t)(i / 3)}),
                            "the edits take frame %u, vertex %zu out of the float range", frame,
                            i / 3);
    }
    ed->stats.frames_edited++;
    ed->stats.bases_used += used;
    ed->stats.pyramids_built = ed->pyr.builds;
    return RPL_OK;
}

int rpl_editor_edit_all(rpl_editor *ed, const rpl_edit_set *s, float *out,
                        void (*progress)(void *user, uint32_t done, uint32_t total), void *user,
                        rpl_diag *diag)
{
    if (!ed || !s || !out)
        return RPL_ERR_INVALID_ARG;
    const size_t n3 = 3 * (size_t)ed->mesh->nverts;
    for (uint32_t f = 0; f < ed->nframes; f++) {
        int st = rpl_editor_edit_frame(ed, s, f, out + n3 * f, diag);
        if (st < 0)
            return st;
        if (progress)
            progress(user, f + 1, ed->nframes);
    }
    return RPL_OK;
}

void rpl_editor_get_stats(const rpl_editor *ed, rpl_editor_stats *st)
{
    if (!st)
        return;
    memset(st, 0, sizeof *st);
    if (ed) {
        *st = ed->stats;
        st->pyramids_built = ed->pyr.builds;
    }
}

int rpl_edit_set_create(rpl_edit_set **out)
{
    if (!out)
        return RPL_ERR_INVALID_ARG;
    *out = malloc(sizeof **out);
    if (!*out)
        return RPL_ERR_NOMEM;
    rpl_edit_set_init(*out);
    return RPL_OK;
}

void rpl_edit_set_destroy(rpl_edit_set **s)
{
    if (!s || !*s)
        return;
    rpl_edit_set_free(*s);
    free(*s);
    *s = NULL;
}

int rpl_edit_set_set_semantics(rpl_edit_set *s, rpl_edit_semantics sem)
{
    if (!s || (sem != RPL_EDIT_AVERAGING && sem != RPL_EDIT_CUMULATIVE))
        return RPL_ERR_INVALID_ARG;
    s->semantics = sem;
    return RPL_OK;
}

void rpl_edit_set_counts(const rpl_edit_set *s, uint32_t *bands, uint32_t *groups,
                         uint32_t *constraints)
{
    if (bands)
        *bands = s ? s->nbands : 0;
    if (groups)
        *groups = s ? s->ngroups : 0;
    if (constraints)
        *constraints = s ? s->ncons : 0;
}

int rpl_editor_add_band(rpl_editor *ed, rpl_edit_set *s, const rpl_band_edit *e, rpl_diag *diag)
{
    return ed && s && e ? rpl_edit_author_band(&ed->eng, s, e, diag) : RPL_ERR_INVALID_ARG;
}

int rpl_editor_add_drag(rpl_editor *ed, rpl_edit_set *s, const rpl_drag_edit *e, rpl_diag *diag)
{
    return ed && s && e ? rpl_edit_author_drag(&ed->eng, s, e, diag) : RPL_ERR_INVALID_ARG;
}

int rpl_editor_add_brush(rpl_editor *ed, rpl_edit_set *s, const rpl_brush_edit *e,
                         rpl_diag *diag)
{
    return ed && s && e ? rpl_edit_author_brush(&ed->eng, ed->mesh, s, e, diag)
                        : RPL_ERR_INVALID_ARG;
}

int rpl_editor_add_emboss(rpl_editor *ed, rpl_edit_set *s, const rpl_emboss_edit *e,
                          rpl_diag *diag)
{
    return ed && s && e ? rpl_edit_author_emboss(&ed->eng, ed->mesh, s, e, diag)
                        : RPL_ERR_INVALID_ARG;
}

int rpl_editor_add_constraint(rpl_editor *ed, rpl_edit_set *s, const rpl_constraint_edit *e,
                              rpl_diag *diag)
{
    return ed && s && e ? rpl_edit_author_constraint(&ed->eng, s, e, diag)
                        : RPL_ERR_INVALID_ARG;
}
