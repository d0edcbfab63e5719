/* The mesh pyramid: per-level operators, subdivision σ and synthesis; see pyramid.h. */
#include "common/pyramid.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void rpl_pyramid_default_params(rpl_pyramid_params *p)
{
    /* Paper §3.1: 15 Gauss-Seidel sweeps of step 1.0 interpolate; 2 Jacobi sweeps of step 0.5
     * smooth (editing mode). */
    p->gs_sweeps = 15;
    p->gs_step = 1.0;
    p->jacobi_sweeps = 2;
    p->jacobi_step = 0.5;
    p->start = RPL_START_CLUSTER;
    p->even_first = 0;
    p->wavelet_only = 0;
    rpl_relax_default_params(&p->relax);
}

void rpl_pyramid_free(rpl_pyramid *p)
{
    if (!p)
        return;
    for (uint32_t k = 0; k < p->nlevels; k++) {
        if (p->topo)
            rpl_topology_free(&p->topo[k]);
        if (k + 1 < p->nlevels) {
            if (p->relax)
                rpl_relax_free(&p->relax[k]);
            if (p->stencil)
                rpl_frame_stencil_free(&p->stencil[k]);
            if (p->stencil_all)
                rpl_frame_stencil_free(&p->stencil_all[k]);
            if (p->sweep)
                rpl_sweep_plan_free(&p->sweep[k]);
            if (p->startp)
                rpl_start_plan_free(&p->startp[k]);
        }
        if (p->odd)
            free(p->odd[k]);
    }
    free(p->topo);
    free(p->relax);
    free(p->stencil);
    free(p->stencil_all);
    free(p->odd);
    free(p->nodd);
    free(p->sweep);
    free(p->startp);
    memset(p, 0, sizeof *p);
}

void rpl_pyramid_drop_topology(rpl_pyramid *p)
{
    if (!p || !p->topo)
        return;
    for (uint32_t k = 0; k < p->nlevels; k++)
        rpl_topology_free(&p->topo[k]);
    free(p->topo);
    p->topo = NULL;
}

int rpl_pyramid_build(rpl_pyramid *p, const rpl_hierarchy *h, const float *ref,
                      const rpl_pyramid_params *params)
{
    if (!p)
        return RPL_ERR_INVALID_ARG;
    memset(p, 0, sizeof *p);
    if (!h || !ref || h->nlevels < 1 || !h->levels)
        return RPL_ERR_INVALID_ARG;
    uint32_t n = h->nlevels;
    p->h = h;
    p->nlevels = n;
    if (params)
        p->params = *params;
    else
        rpl_pyramid_default_params(&p->params);
    const int full = !p->params.wavelet_only; /* also what editing mode and reports need */
    rpl_relax_params rp = p->params.relax;
    rp.interp_only = full ? rp.interp_only : 1;
    p->max_level_verts = h->levels[0].nverts;
    if (full) {
        p->topo = calloc(n, sizeof *p->topo);
        p->relax = calloc(n, sizeof *p->relax);
        p->stencil_all = calloc(n, sizeof *p->stencil_all);
    }
    p->stencil = calloc(n, sizeof *p->stencil);
    p->odd = calloc(n, sizeof *p->odd);
    p->nodd = calloc(n, sizeof *p->nodd);
    p->sweep = calloc(n, sizeof *p->sweep);
    p->startp = calloc(n, sizeof *p->startp);
    double *pos = NULL; /* the level's reference positions, while its rows are computed */
    /* wavelet_only: each level's topology and rows live only while the level is built */
    rpl_topology tlocal;
    rpl_relax rlocal;
    memset(&tlocal, 0, sizeof tlocal);
    memset(&rlocal, 0, sizeof rlocal);
    int st = RPL_OK;
    if ((unsigned)p->params.start >= RPL_START_COUNT) {
        st = RPL_ERR_INVALID_ARG;
        goto fail;
    }
    if ((full && (!p->topo || !p->relax || !p->stencil_all)) || !p->stencil || !p->odd ||
        !p->nodd || !p->sweep || !p->startp) {
        st = RPL_ERR_NOMEM;
        goto fail;
    }
    for (uint32_t k = 0; k < n; k++) {
        const rpl_level *L = &h->levels[k];
        rpl_topology *T = full ? &p->topo[k] : &tlocal;
        st = rpl_topology_build(T, L->tris, L->ntris, L->nverts, NULL);
        if (st < 0)
            goto fail;
        if (k + 1 == n)
            break;
        rpl_relax *R = full ? &p->relax[k] : &rlocal;
        uint32_t nodd = 0;
        for (uint32_t v = 0; v < L->nverts; v++)
            nodd += !rpl_hierarchy_is_even(h, k + 1, v);
        p->nodd[k] = nodd;
        if (nodd > p->max_odd)
            p->max_odd = nodd;
        p->odd[k] = malloc(sizeof(uint32_t) * (nodd ? nodd : 1));
        if (!p->odd[k]) {
            st = RPL_ERR_NOMEM;
            goto fail;
        }
        nodd = 0;
        for (uint32_t v = 0; v < L->nverts; v++)
            if (!rpl_hierarchy_is_even(h, k + 1, v))
                p->odd[k][nodd++] = v;
        /* Level k's operators: weights from the reference frame restricted to the level
         * (wavelet_only: the odd vertices' rows, all that σ reads). */
        pos = malloc(sizeof(double) * 3 * (size_t)(L->nverts ? L->nverts : 1));
        uint8_t *want = full ? NULL : calloc(L->nverts ? L->nverts : 1, 1);
        if (!pos || (!full && !want)) {
            free(want);
            st = RPL_ERR_NOMEM;
            goto fail;
        }
        for (uint32_t i = 0; want && i < nodd; i++)
            want[p->odd[k][i]] = 1;
        for (uint32_t v = 0; v < L->nverts; v++)
            for (int c = 0; c < 3; c++)
                pos[3 * v + c] = ref[3 * (size_t)L->vid[v] + c];
        st = rpl_relax_build_some(R, T, pos, &rp, want);
        free(want);
        free(pos);
        pos = NULL;
        if (st < 0)
            goto fail;
        st = rpl_start_plan_build(&p->startp[k], p->params.start, h, k + 1, T, &R->interp,
                                  p->odd[k], nodd);
        if (st < 0)
            goto fail;
        st = rpl_frame_stencil_build(&p->stencil[k], T, p->odd[k], nodd);
        if (st >= 0 && full)
            st = rpl_frame_stencil_build(&p->stencil_all[k], T, NULL, 0);
        if (st < 0)
            goto fail;
        rpl_topology_free(&tlocal); /* the sweep plan reads the rows only (lower peak) */
        uint8_t *fixed = NULL;
        if (p->params.even_first) {
            fixed = malloc(L->nverts ? L->nverts : 1);
            if (!fixed) {
                st = RPL_ERR_NOMEM;
                goto fail;
            }
            for (uint32_t v = 0; v < L->nverts; v++)
                fixed[v] = (uint8_t)rpl_hierarchy_is_even(h, k + 1, v);
        }
        st = rpl_sweep_plan_build(&p->sweep[k], &R->interp, L->nverts, p->odd[k], nodd, fixed);
        free(fixed);
        if (st < 0)
            goto fail;
        rpl_relax_free(&rlocal);
    }
    rpl_topology_free(&tlocal);
    return RPL_OK;
fail:
    rpl_relax_free(&rlocal);
    rpl_topology_free(&tlocal);
    free(pos);
    rpl_pyramid_free(p);
    return st;
}

/* Details carried by level k (k < n) in mode. */
static size_t level_details(const rpl_pyramid *p, rpl_pyramid_mode mode, uint32_t k)
{
    return mode == RPL_MODE_WAVELET ? p->nodd[k] : p->h->levels[k].nverts;
}

size_t rpl_pyramid_coef_offset(const rpl_pyramid *p, rpl_pyramid_mode mode, uint32_t k)
{
    uint32_t n = p->nlevels - 1;
    if (k == n)
        return 0;
    size_t off = p->h->levels[n].nverts;
    for (uint32_t j = n; j-- > k + 1;)
        off += level_details(p, mode, j);
    return off;
}

size_t rpl_pyramid_ncoef(const rpl_pyramid *p, rpl_pyramid_mode mode)
{
    /* Level 0's block: its details, or, in a one-level pyramid (nothing was decimated), the
     * coarsest positions, which are then every vertex. */
    size_t last = p->nlevels == 1 ? p->h->levels[0].nverts : level_details(p, mode, 0);
    return rpl_pyramid_coef_offset(p, mode, 0) + last;
}

int rpl_pyramid_work_init(rpl_pyramid_work *w, const rpl_pyramid *p)
{
    memset(w, 0, sizeof *w);
    w->nlevels = p->nlevels;
    w->x = calloc(p->nlevels, sizeof *w->x);
    size_t m = p->max_level_verts ? p->max_level_verts : 1;
    w->tmp = malloc(sizeof(double) * 3 * m);
    w->sigma = p->params.wavelet_only ? NULL : malloc(sizeof(double) * 3 * m);
    /* editing mode's frames (wavelet mode keeps one frame at a time) */
    w->frames = p->params.wavelet_only ? NULL : malloc(sizeof(double) * 9 * m);
    if (!w->x || !w->tmp || (!p->params.wavelet_only && (!w->sigma || !w->frames))) {
        rpl_pyramid_work_free(w);
        return RPL_ERR_NOMEM;
    }
    for (uint32_t k = 0; k < p->nlevels; k++) {
        uint32_t nv = p->h->levels[k].nverts;
        w->x[k] = malloc(sizeof(double) * 3 * (nv ? nv : 1));
        if (!w->x[k]) {
            rpl_pyramid_work_free(w);
            return RPL_ERR_NOMEM;
        }
    }
    return RPL_OK;
}

int rpl_pyramid_work_add_frames(rpl_pyramid_work *w, const rpl_pyramid *p)
{
    if (w->frames)
        return RPL_OK;
    w->frames = malloc(sizeof(double) * 9 * (size_t)(p->max_odd ? p->max_odd : 1));
    return w->frames ? RPL_OK : RPL_ERR_NOMEM;
}

void rpl_pyramid_work_free(rpl_pyramid_work *w)
{
    if (!w)
        return;
    if (w->x)
        for (uint32_t k = 0; k < w->nlevels; k++)
            free(w->x[k]);
    free(w->x);
    free(w->tmp);
    free(w->sigma);
    free(w->frames);
    memset(w, 0, sizeof *w);
}

void rpl_pyramid_subdivide(const rpl_pyramid *p, uint32_t k, rpl_pyramid_mode mode,
                           const double *coarse, double *fine, double *tmp)
{
    const rpl_level *F = &p->h->levels[k - 1];
    const uint32_t *parent = F->parent;
    const uint32_t nv = F->nverts;
    /* 1. Every vertex starts at its cluster's position. */
    for (uint32_t v = 0; v < nv; v++) {
        const double *c = coarse + 3 * (size_t)parent[v];
        fine[3 * v] = c[0];
        fine[3 * v + 1] = c[1];
        fine[3 * v + 2] = c[2];
    }
    rpl_start_run(&p->startp[k - 1], fine);
    /* 2. Interpolation: Gauss-Seidel over the odd vertices, in increasing index, evens fixed
     * (the order is part of the format; the wave schedule reproduces it exactly). */
    const rpl_relax *R = p->relax ? &p->relax[k - 1] : NULL;
    const rpl_sweep_plan *S = &p->sweep[k - 1];
    const double *base = NULL;
    if (p->params.even_first && p->params.gs_sweeps > 0) {
        rpl_sweep_base(S, fine, tmp); /* evens never move during the sweeps */
        base = tmp;
    }
    for (uint32_t it = 0; it < p->params.gs_sweeps; it++)
        rpl_sweep_run(S, p->params.gs_step, fine, base);
    if (mode != RPL_MODE_EDITING)
        return;
    /* 3. Smoothing: Jacobi over every vertex (all read from the previous sweep's copy, so the
     * result does not depend on the order: no bias). */
    const double js = p->params.jacobi_step;
    for (uint32_t it = 0; it < p->params.jacobi_sweeps; it++) {
        memcpy(tmp, fine, sizeof(double) * 3 * nv);
        for (uint32_t v = 0; v < nv; v++) {
            double r[3];
            rpl_relax_apply_row(&R->smooth, v, tmp, r);
            double *x = fine + 3 * (size_t)v;
            const double *o = tmp + 3 * (size_t)v;
            x[0] = (1.0 - js) * o[0] + js * r[0];
            x[1] = (1.0 - js) * o[1] + js * r[1];
            x[2] = (1.0 - js) * o[2] + js * r[2];
        }
    }
}

void rpl_pyramid_synthesize(const rpl_pyramid *p, rpl_pyramid_work *w, rpl_pyramid_mode mode,
                            const double *coef, double *out)
{
    const uint32_t n = p->nlevels - 1;
    memcpy(w->x[n], coef, sizeof(double) * 3 * p->h->levels[n].nverts);
    const double *c = coef + 3 * (size_t)p->h->levels[n].nverts;
    for (uint32_t k = n; k >= 1; k--) {
        double *fine = w->x[k - 1];
        rpl_pyramid_subdivide(p, k, mode, w->x[k], fine, w->tmp);
        /* Frames come from σ(M_k) as a whole, before any detail is added: every frame sees
         * the same predicted mesh, whatever the order of the vertices. */
        if (mode == RPL_MODE_WAVELET) {
            /* the global details first (w->tmp is free after σ), added once all are known */
            const rpl_frame_stencil *S = &p->stencil[k - 1];
            const uint32_t *odd = p->odd[k - 1], nodd = p->nodd[k - 1];
            double *g = w->tmp;
            for (uint32_t i = 0; i < nodd; i++) {
                double f[9];
                rpl_frame_of(S, fine, i, f);
                rpl_frame_local_to_global(f, c + 3 * (size_t)i, g + 3 * (size_t)i);
            }
            for (uint32_t i = 0; i < nodd; i++)
                rpl_frame_add_global(fine + 3 * (size_t)odd[i], g + 3 * (size_t)i);
            c += 3 * (size_t)nodd;
        } else {
            const uint32_t nv = p->h->levels[k - 1].nverts;
            rpl_frames_compute(&p->stencil_all[k - 1], fine, w->frames);
            for (uint32_t v = 0; v < nv; v++)
                rpl_frame_add_local(fine + 3 * (size_t)v, w->frames + 9 * (size_t)v,
                                    c + 3 * (size_t)v);
            c += 3 * (size_t)nv;
        }
    }
    if (out && out != w->x[0])
        memcpy(out, w->x[0], sizeof(double) * 3 * p->h->levels[0].nverts);
}

int rpl_quantizer_check(const rpl_pyramid *p, const rpl_quantizer *q)
{
    /* "!(x > 0 && x < inf)" also rejects NaN */
    if (!q || !(q->coarse_step > 0 && q->coarse_step < INFINITY) ||
        !(q->tangent_ratio > 0 && q->tangent_ratio < INFINITY))
        return RPL_ERR_INVALID_ARG;
    if (p->nlevels > 1 && !q->step)
        return RPL_ERR_INVALID_ARG;
    for (uint32_t k = 0; k + 1 < p->nlevels; k++)
        if (!(q->step[k] > 0 && q->step[k] < INFINITY) ||
            !(q->step[k] * q->tangent_ratio < INFINITY))
            return RPL_ERR_INVALID_ARG;
    return RPL_OK;
}

void rpl_pyramid_synthesize_quantized(const rpl_pyramid *p, rpl_pyramid_work *w,
                                      const rpl_quantizer *q, const int32_t *qc, double *out)
{
    const uint32_t n = p->nlevels - 1;
    const uint32_t nn = p->h->levels[n].nverts;
    for (size_t i = 0; i < 3 * (size_t)nn; i++)
        w->x[n][i] = (double)qc[i] * q->coarse_step;
    const int32_t *c = qc + 3 * (size_t)nn;
    for (uint32_t k = n; k >= 1; k--) {
        double *fine = w->x[k - 1];
        rpl_pyramid_subdivide(p, k, RPL_MODE_WAVELET, w->x[k], fine, w->tmp);
        const rpl_frame_stencil *S = &p->stencil[k - 1];
        const uint32_t *odd = p->odd[k - 1], nodd = p->nodd[k - 1];
        const double sn = q->step[k - 1], st = q->tangent_ratio * q->step[k - 1];
        double *g = w->tmp; /* the global details, added once all are known (as above) */
        for (uint32_t i = 0; i < nodd; i++) {
            const int32_t *qi = c + 3 * (size_t)i;
            double f[9], d[3] = {(double)qi[0] * sn, (double)qi[1] * st, (double)qi[2] * st};
            rpl_frame_of(S, fine, i, f);
            rpl_frame_local_to_global(f, d, g + 3 * (size_t)i);
        }
        for (uint32_t i = 0; i < nodd; i++)
            rpl_frame_add_global(fine + 3 * (size_t)odd[i], g + 3 * (size_t)i);
        c += 3 * (size_t)nodd;
    }
    if (out && out != w->x[0])
        memcpy(out, w->x[0], sizeof(double) * 3 * p->h->levels[0].nverts);
}
