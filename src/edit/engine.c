/* The editor: filtering the details of one frame, synthesis with constraints, basis
 * smoothing and the authoring of replicator edits; see editor.h and edit.h. */
#include "edit/engine.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "encode/analysis.h"

static void free_tables(rpl_edit_engine *ed)
{
    for (uint32_t k = 0; k < ed->nanc; k++) {
        if (ed->anc)
            free(ed->anc[k]);
        if (ed->ndesc)
            free(ed->ndesc[k]);
    }
    free(ed->anc);
    free(ed->ndesc);
    ed->anc = NULL;
    ed->ndesc = NULL;
    ed->nanc = 0;
}

void rpl_edit_engine_free(rpl_edit_engine *ed)
{
    if (!ed)
        return;
    free_tables(ed);
    if (ed->have_work)
        rpl_pyramid_work_free(&ed->w);
    rpl_topology_free(&ed->topo0);
    rpl_frame_stencil_free(&ed->st0);
    free(ed->coef);
    free(ed->cframes);
    free(ed->F0);
    free(ed->xg);
    free(ed->acc);
    free(ed->uacc);
    free(ed->sum);
    free(ed->cw);
    free(ed->ct);
    free(ed->cnt);
    free(ed->touched);
    free(ed->utouched);
    free(ed->ccnt);
    free(ed->ctouched);
    memset(ed, 0, sizeof *ed);
}

int rpl_edit_engine_init(rpl_edit_engine *ed, const rpl_mesh *mesh, const float *frames, uint32_t nframes,
                    rpl_edit_provider prov)
{
    if (!ed)
        return RPL_ERR_INVALID_ARG;
    memset(ed, 0, sizeof *ed);
    if (!mesh || !frames || nframes == 0 || !prov.get || mesh->nverts == 0)
        return RPL_ERR_INVALID_ARG;
    ed->nverts = mesh->nverts;
    ed->nframes = nframes;
    ed->frames = frames;
    ed->prov = prov;
    int st = rpl_topology_build(&ed->topo0, NULL, mesh->tris, mesh->ntris, mesh->nverts, NULL);
    if (st >= 0)
        st = rpl_frame_stencil_build(&ed->st0, NULL, &ed->topo0, NULL, 0);
    if (st < 0) {
        rpl_edit_engine_free(ed);
        return st;
    }
    const size_t nv = mesh->nverts;
    ed->F0 = malloc(sizeof(double) * 9 * nv);
    ed->xg = malloc(sizeof(double) * 3 * nv);
    ed->acc = calloc(3 * nv, sizeof(double));
    ed->uacc = calloc(3 * nv, sizeof(double));
    ed->sum = malloc(sizeof(double) * 3 * nv);
    ed->cw = calloc(nv, sizeof(double));
    ed->ct = calloc(3 * nv, sizeof(double));
    ed->cnt = calloc(nv, sizeof(uint32_t));
    ed->touched = malloc(sizeof(uint32_t) * nv);
    ed->utouched = malloc(sizeof(uint32_t) * nv);
    ed->ccnt = calloc(nv, sizeof(uint32_t));
    ed->ctouched = malloc(sizeof(uint32_t) * nv);
    if (!ed->F0 || !ed->xg || !ed->acc || !ed->uacc || !ed->sum || !ed->cw || !ed->ct ||
        !ed->cnt || !ed->touched || !ed->utouched || !ed->ccnt || !ed->ctouched) {
        rpl_edit_engine_free(ed);
        return RPL_ERR_NOMEM;
    }
    return RPL_OK;
}

/* Sizes the work, coefficient buffers and hierarchy tables for p (once per basis). */
static int prepare(rpl_edit_engine *ed, const rpl_pyramid *p, uint64_t id)
{
    if (ed->have_work && ed->wp == p && ed->wid == id)
        return RPL_OK;
    if (p->params.wavelet_only || !p->stencil_all || !p->relax ||
        p->h->levels[0].nverts != ed->nverts)
        return RPL_ERR_INVALID_ARG;
    if (ed->have_work)
        rpl_pyramid_work_free(&ed->w);
    ed->have_work = 0;
    free_tables(ed);
    int st = rpl_pyramid_work_init(&ed->w, NULL, p);
    if (st < 0)
        return st;
    ed->have_work = 1;
    size_t nc = rpl_pyramid_ncoef(p, RPL_MODE_EDITING);
    if (nc > ed->ncoef) {
        free(ed->coef);
        free(ed->cframes);
        ed->coef = malloc(sizeof(double) * 3 * nc);
        ed->cframes = malloc(sizeof(double) * 9 * nc);
        ed->ncoef = ed->coef && ed->cframes ? nc : 0;
        if (!ed->ncoef)
            return RPL_ERR_NOMEM;
    }
    const rpl_hierarchy *h = p->h;
    ed->anc = calloc(h->nlevels, sizeof *ed->anc);
    ed->ndesc = calloc(h->nlevels, sizeof *ed->ndesc);
    if (!ed->anc || !ed->ndesc)
        return RPL_ERR_NOMEM;
    ed->nanc = h->nlevels;
    for (uint32_t k = 0; k < h->nlevels; k++) {
        ed->anc[k] = malloc(sizeof(uint32_t) * ed->nverts);
        ed->ndesc[k] = calloc(h->levels[k].nverts ? h->levels[k].nverts : 1, sizeof(uint32_t));
        if (!ed->anc[k] || !ed->ndesc[k])
            return RPL_ERR_NOMEM;
        for (uint32_t v = 0; v < ed->nverts; v++) {
            uint32_t u = k == 0 ? v : h->levels[k - 1].parent[ed->anc[k - 1][v]];
            ed->anc[k][v] = u;
            ed->ndesc[k][u]++;
        }
    }
    ed->wp = p;
    ed->wid = id;
    return RPL_OK;
}

void rpl_edit_engine_frames0(rpl_edit_engine *ed, uint32_t f, double *frames)
{
    const float *x = ed->frames + 3 * (size_t)ed->nverts * f;
    for (size_t i = 0; i < 3 * (size_t)ed->nverts; i++)
        ed->xg[i] = x[i];
    rpl_frames_compute(&ed->st0, ed->xg, frames);
}

/* Band gains: the product over band edits of 1 + t (gain - 1), per level and component. */
static void apply_bands(rpl_edit_engine *ed, const rpl_edit_set *s, const rpl_pyramid *p, uint32_t f)
{
    const uint32_t n = p->nlevels - 1;
    for (uint32_t k = 0; k < n; k++) {
        double gn = 1.0, gt = 1.0;
        for (uint32_t b = 0; b < s->nbands; b++) {
            const rpl_edit_band *B = &s->bands[b];
            if (k >= B->nlevels)
                continue;
            double t = rpl_edit_keys_eval(&B->keys, f);
            gn *= 1.0 + t * (B->gain_n[k] - 1.0);
            gt *= 1.0 + t * (B->gain_t[k] - 1.0);
        }
        if (gn == 1.0 && gt == 1.0)
            continue;
        double *c = ed->coef + 3 * rpl_pyramid_coef_offset(p, RPL_MODE_EDITING, k);
        for (uint32_t v = 0; v < p->h->levels[k].nverts; v++) {
            c[3 * v] *= gn;
            c[3 * v + 1] *= gt;
            c[3 * v + 2] *= gt;
        }
    }
}

/* The groups pooled with group i: under averaging semantics those of the same authoring frame
 * and level, else i alone. */
static int same_pool(const rpl_edit_set *s, uint32_t i, uint32_t j)
{
    if (s->semantics == RPL_EDIT_CUMULATIVE)
        return i == j;
    return s->groups[i].frame == s->groups[j].frame && s->groups[i].level == s->groups[j].level;
}

/* Replicators: pooled per finest vertex, averaged over each level-k vertex's descendants,
 * added to its detail in its canonical frame (F0 holds frame f's finest frames). */
static void apply_groups(rpl_edit_engine *ed, const rpl_edit_set *s, const rpl_pyramid *p, uint32_t f)
{
    const uint32_t n = p->nlevels - 1;
    for (uint32_t i = 0; i < s->ngroups; i++) {
        int first = 1; /* i starts a pool: no earlier group belongs to it */
        for (uint32_t j = 0; j < i && first; j++)
            if (same_pool(s, i, j))
                first = 0;
        if (!first)
            continue;
        uint32_t ntouched = 0;
        for (uint32_t j = i; j < s->ngroups; j++) {
            if (!same_pool(s, i, j))
                continue;
            const rpl_edit_group *G = &s->groups[j];
            const double t = rpl_edit_keys_eval(&G->keys, f);
            if (t == 0.0)
                continue; /* absent on this frame: neither adds nor counts in the mean */
            for (uint32_t r = 0; r < G->nrep; r++) {
                const uint32_t v = G->vert[r];
                if (ed->cnt[v]++ == 0)
                    ed->touched[ntouched++] = v;
                double d[3] = {t * G->e[3 * r], t * G->e[3 * r + 1], t * G->e[3 * r + 2]}, g[3];
                rpl_frame_local_to_global(ed->F0 + 9 * (size_t)v, d, g);
                rpl_frame_add_global(ed->acc + 3 * (size_t)v, g);
            }
        }
        const uint32_t k = s->groups[i].level < n ? s->groups[i].level : n;
        uint32_t nut = 0;
        for (uint32_t q = 0; q < ntouched; q++) {
            const uint32_t v = ed->touched[q], u = ed->anc[k][v];
            const double inv = 1.0 / (double)ed->cnt[v];
            double *a = ed->uacc + 3 * (size_t)u;
            if (ed->ccnt[u] == 0) {
                ed->ccnt[u] = 1; /* marks u as listed (ccnt is free outside synthesis) */
                ed->utouched[nut++] = u;
            }
            for (int c = 0; c < 3; c++) {
                a[c] += ed->acc[3 * (size_t)v + c] * inv;
                ed->acc[3 * (size_t)v + c] = 0.0;
            }
            ed->cnt[v] = 0;
        }
        double *block = ed->coef + 3 * rpl_pyramid_coef_offset(p, RPL_MODE_EDITING, k);
        const double *fr = ed->cframes + 9 * rpl_pyramid_coef_offset(p, RPL_MODE_EDITING, k);
        for (uint32_t q = 0; q < nut; q++) {
            const uint32_t u = ed->utouched[q];
            double *a = ed->uacc + 3 * (size_t)u;
            const double inv = 1.0 / (double)ed->ndesc[k][u];
            double g[3] = {a[0] * inv, a[1] * inv, a[2] * inv};
            double *c = block + 3 * (size_t)u;
            if (k == n) {
                rpl_frame_add_global(c, g); /* the coarsest level holds global positions */
            } else {
                const double zero[3] = {0, 0, 0};
                double d[3];
                rpl_frame_to_local(g, zero, fr + 9 * (size_t)u, d);
                rpl_frame_add_global(c, d);
            }
            a[0] = a[1] = a[2] = 0.0;
            ed->ccnt[u] = 0;
        }
    }
}

/* Constraints on level j's positions x (frame f, unedited positions xg). */
static void apply_constraints(rpl_edit_engine *ed, const rpl_edit_set *s, const rpl_pyramid *p,
                              uint32_t f, uint32_t j, double *x)
{
    const uint32_t n = p->nlevels - 1;
    const uint32_t *vid = p->h->levels[j].vid;
    uint32_t nt = 0;
    for (uint32_t i = 0; i < s->ncons; i++) {
        const rpl_edit_constraint *C = &s->cons[i];
        const uint32_t top = C->level < n ? C->level : n;
        if (j > top)
            continue;
        const double w = C->weight * rpl_edit_keys_eval(&C->keys, f);
        const double *tg = C->target;
        if (C->ntraj > 0)
            tg = C->traj + 3 * (size_t)(f < C->ntraj ? f : C->ntraj - 1);
        const uint32_t u = ed->anc[j][C->vertex];
        if (ed->ccnt[u]++ == 0)
            ed->ctouched[nt++] = u;
        const double *xu = ed->xg + 3 * (size_t)vid[u], *xv = ed->xg + 3 * (size_t)C->vertex;
        ed->cw[u] += w;
        for (int c = 0; c < 3; c++)
            ed->ct[3 * (size_t)u + c] += w * (tg[c] + (xu[c] - xv[c]));
    }
    for (uint32_t q = 0; q < nt; q++) {
        const uint32_t u = ed->ctouched[q];
        const double sw = ed->cw[u], wbar = sw / (double)ed->ccnt[u];
        double *xu = x + 3 * (size_t)u;
        if (sw != 0.0) {
            for (int c = 0; c < 3; c++) {
                const double tbar = ed->ct[3 * (size_t)u + c] / sw;
                xu[c] = wbar == 1.0 ? tbar : (1.0 - wbar) * xu[c] + wbar * tbar;
            }
        }
        ed->cw[u] = 0.0;
        ed->ct[3 * (size_t)u] = ed->ct[3 * (size_t)u + 1] = ed->ct[3 * (size_t)u + 2] = 0.0;
        ed->ccnt[u] = 0;
    }
}

/* Editing-mode synthesis (as rpl_pyramid_synthesize) with the constraints after each level. */
static void synthesize(rpl_edit_engine *ed, const rpl_edit_set *s, const rpl_pyramid *p, uint32_t f,
                       double *out)
{
    rpl_pyramid_work *w = &ed->w;
    const uint32_t n = p->nlevels - 1;
    memcpy(w->x[n], ed->coef, sizeof(double) * 3 * p->h->levels[n].nverts);
    if (s->ncons)
        apply_constraints(ed, s, p, f, n, w->x[n]);
    const double *c = ed->coef + 3 * (size_t)p->h->levels[n].nverts;
    for (uint32_t k = n; k >= 1; k--) {
        double *fine = w->x[k - 1];
        rpl_pyramid_subdivide(p, k, RPL_MODE_EDITING, w->x[k], fine, w->tmp);
        const uint32_t nv = p->h->levels[k - 1].nverts;
        rpl_frames_compute(&p->stencil_all[k - 1], fine, w->frames);
        for (uint32_t v = 0; v < nv; v++)
            rpl_frame_add_local(fine + 3 * (size_t)v, w->frames + 9 * (size_t)v,
                                c + 3 * (size_t)v);
        c += 3 * (size_t)nv;
        if (s->ncons)
            apply_constraints(ed, s, p, f, k - 1, fine);
    }
    memcpy(out, w->x[0], sizeof(double) * 3 * ed->nverts);
}

int rpl_edit_check_index(rpl_diag *diag, const char *what, uint32_t index, uint32_t count)
{
    if (index < count)
        return RPL_OK;
    if (diag)
        snprintf(diag->message, sizeof diag->message, "%s %u out of range 0..%u", what, index,
                 count - 1);
    return RPL_ERR_RANGE;
}

int rpl_edit_engine_apply(rpl_edit_engine *ed, const rpl_edit_set *s, uint32_t f, const rpl_pyramid *p,
                     uint64_t id, double *out, rpl_diag *diag)
{
    if (!ed || !s || !p || !out)
        return RPL_ERR_INVALID_ARG;
    int st = rpl_edit_check_index(diag, "frame", f, ed->nframes);
    if (st < 0)
        return st;
    for (uint32_t i = 0; i < s->ncons; i++)
        if (s->cons[i].vertex >= ed->nverts)
            return RPL_ERR_RANGE;
    for (uint32_t i = 0; i < s->ngroups; i++)
        for (uint32_t r = 0; r < s->groups[i].nrep; r++)
            if (s->groups[i].vert[r] >= ed->nverts)
                return RPL_ERR_RANGE;
    st = prepare(ed, p, id);
    if (st < 0)
        return st;
    const float *xyz = ed->frames + 3 * (size_t)ed->nverts * f;
    rpl_pyramid_analyze(p, &ed->w, RPL_MODE_EDITING, xyz, ed->coef, ed->cframes);
    if (s->nbands)
        apply_bands(ed, s, p, f);
    if (s->ngroups || s->ncons) /* F0 and xg (the unedited positions) of frame f */
        rpl_edit_engine_frames0(ed, f, ed->F0);
    if (s->ngroups)
        apply_groups(ed, s, p, f);
    synthesize(ed, s, p, f, out);
    return RPL_OK;
}

int rpl_edit_engine_frame(rpl_edit_engine *ed, const rpl_edit_set *s, uint32_t f, uint32_t window,
                     double *out, uint32_t *nbases, rpl_diag *diag)
{
    if (!ed || !s || !out)
        return RPL_ERR_INVALID_ARG;
    int st = rpl_edit_check_index(diag, "frame", f, ed->nframes);
    if (st < 0)
        return st;
    const uint32_t lo = f > window ? f - window : 0;
    const uint32_t hi = ed->nframes - 1 - f > window ? f + window : ed->nframes - 1;
    const size_t n3 = 3 * (size_t)ed->nverts;
    uint32_t used = 0;
    if (window == 0 || !ed->prov.id) {
        const rpl_pyramid *p;
        uint64_t id;
        st = ed->prov.get(ed->prov.ctx, f, &p, &id, diag);
        if (st >= 0)
            st = rpl_edit_engine_apply(ed, s, f, p, id, out, diag);
        if (nbases)
            *nbases = 1;
        return st;
    }
    /* Each distinct basis once, weighted by the number of window frames using it: the same
     * result as processing frame f with every window frame's pyramid (identical pyramids
     * give identical results), with only the distinct ones run. */
    memset(out, 0, sizeof(double) * n3);
    for (uint32_t j = lo; j <= hi; j++) {
        const uint64_t id = ed->prov.id(ed->prov.ctx, j);
        int seen = 0;
        for (uint32_t q = lo; q < j && !seen; q++)
            seen = ed->prov.id(ed->prov.ctx, q) == id;
        if (seen)
            continue;
        uint32_t count = 0;
        for (uint32_t q = j; q <= hi; q++)
            count += ed->prov.id(ed->prov.ctx, q) == id;
        const rpl_pyramid *p;
        uint64_t gid;
        st = ed->prov.get(ed->prov.ctx, j, &p, &gid, diag);
        if (st >= 0)
            st = rpl_edit_engine_apply(ed, s, f, p, gid, ed->sum, diag);
        if (st < 0)
            return st;
        for (size_t i = 0; i < n3; i++)
            out[i] += (double)count * ed->sum[i];
        used++;
    }
    const double inv = 1.0 / (double)(hi - lo + 1);
    for (size_t i = 0; i < n3; i++)
        out[i] *= inv;
    if (nbases)
        *nbases = used;
    return RPL_OK;
}

static int frame_pyramid(rpl_edit_engine *ed, uint32_t f, const rpl_pyramid **p, rpl_diag *diag)
{
    int st = rpl_edit_check_index(diag, "frame", f, ed->nframes);
    if (st < 0)
        return st;
    uint64_t id;
    st = ed->prov.get(ed->prov.ctx, f, p, &id, diag);
    if (st >= 0)
        st = prepare(ed, *p, id);
    return st;
}

int rpl_edit_engine_top_level(rpl_edit_engine *ed, uint32_t f, uint32_t *top, rpl_diag *diag)
{
    const rpl_pyramid *p;
    int st = frame_pyramid(ed, f, &p, diag);
    if (st >= 0)
        *top = p->nlevels - 1;
    return st;
}

int rpl_edit_engine_group_from_global(rpl_edit_engine *ed, uint32_t f, uint32_t level, const uint32_t *vert,
                                 uint32_t n, const double *disp, rpl_edit_group *g)
{
    memset(g, 0, sizeof *g);
    g->level = level;
    g->frame = f;
    g->vert = malloc(sizeof(uint32_t) * (n ? n : 1));
    g->e = malloc(sizeof(double) * 3 * (n ? n : 1));
    if (!g->vert || !g->e) {
        rpl_edit_group_free(g);
        return RPL_ERR_NOMEM;
    }
    rpl_edit_engine_frames0(ed, f, ed->F0);
    const double zero[3] = {0, 0, 0};
    for (uint32_t i = 0; i < n; i++) {
        g->vert[i] = vert[i];
        /* e_v = F0_v^T e': the replicator in the finest vertex's canonical frame */
        rpl_frame_to_local(disp + 3 * (size_t)i, zero, ed->F0 + 9 * (size_t)vert[i],
                           g->e + 3 * (size_t)i);
    }
    g->nrep = n;
    return RPL_OK;
}

int rpl_edit_engine_drag(rpl_edit_engine *ed, uint32_t f, uint32_t vertex, uint32_t level,
                    const double offset[3], rpl_edit_group *g, rpl_diag *diag)
{
    memset(g, 0, sizeof *g);
    const rpl_pyramid *p;
    int st = frame_pyramid(ed, f, &p, diag);
    if (st < 0)
        return st;
    st = rpl_edit_check_index(diag, "vertex", vertex, ed->nverts);
    if (st >= 0)
        st = rpl_edit_check_index(diag, "level", level, p->nlevels);
    if (st < 0)
        return st;
    /* V: every finest vertex that u = r^level(vertex) represents; e' = e on the unedited
     * frame (the paper's F^c_u F_u^{-1} is the identity there). */
    const uint32_t u = ed->anc[level][vertex];
    uint32_t nv = 0;
    for (uint32_t v = 0; v < ed->nverts; v++)
        if (ed->anc[level][v] == u)
            ed->touched[nv++] = v;
    double *disp = malloc(sizeof(double) * 3 * nv);
    if (!disp)
        return RPL_ERR_NOMEM;
    for (uint32_t i = 0; i < nv; i++)
        memcpy(disp + 3 * (size_t)i, offset, 3 * sizeof(double));
    uint32_t *vs = malloc(sizeof(uint32_t) * nv);
    if (!vs) {
        free(disp);
        return RPL_ERR_NOMEM;
    }
    memcpy(vs, ed->touched, sizeof(uint32_t) * nv);
    st = rpl_edit_engine_group_from_global(ed, f, level, vs, nv, disp, g);
    free(vs);
    free(disp);
    return st;
}

int rpl_edit_engine_emboss(rpl_edit_engine *ed, uint32_t f, uint32_t level, const uint32_t *vert,
                      uint32_t n, const double *target, rpl_edit_set *s, rpl_diag *diag)
{
    const rpl_pyramid *p;
    int st = frame_pyramid(ed, f, &p, diag);
    if (st < 0)
        return st;
    st = rpl_edit_check_index(diag, "level", level, p->nlevels);
    if (st < 0)
        return st;
    for (uint32_t i = 0; i < n; i++)
        if (vert[i] >= ed->nverts || (i > 0 && vert[i] <= vert[i - 1]))
            return RPL_ERR_RANGE;
    rpl_edit_set fit; /* this emboss's groups alone: the fit ignores the other edits */
    rpl_edit_set_init(&fit);
    fit.semantics = s->semantics;
    double *x = malloc(sizeof(double) * 3 * ed->nverts);
    double *res = malloc(sizeof(double) * 3 * (n ? n : 1));
    if (!x || !res) {
        st = RPL_ERR_NOMEM;
        goto done;
    }
    for (uint32_t k = level + 1; k-- > 0;) {
        uint64_t id;
        st = ed->prov.get(ed->prov.ctx, f, &p, &id, diag);
        if (st >= 0)
            st = rpl_edit_engine_apply(ed, &fit, f, p, id, x, diag);
        if (st < 0)
            goto done;
        for (uint32_t i = 0; i < n; i++)
            for (int c = 0; c < 3; c++)
                res[3 * (size_t)i + c] =
                    target[3 * (size_t)i + c] - x[3 * (size_t)vert[i] + c];
        rpl_edit_group g;
        st = rpl_edit_engine_group_from_global(ed, f, k, vert, n, res, &g);
        if (st >= 0) {
            st = rpl_edit_set_add_group(&fit, &g);
            rpl_edit_group_free(&g);
        }
        if (st < 0)
            goto done;
    }
    for (uint32_t i = 0; i < fit.ngroups && st >= 0; i++)
        st = rpl_edit_set_add_group(s, &fit.groups[i]);
done:
    free(x);
    free(res);
    rpl_edit_set_free(&fit);
    return st;
}
