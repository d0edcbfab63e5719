/* The mesh pyramid: per-level operators, subdivision σ and synthesis; see pyramid.h. */
#include "common/pyramid.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/diag.h"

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
    p->keep_topology = 0;
    p->kernels_off = 0;
    memset(&p->shape, 0, sizeof p->shape);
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
            rpl_free(p->mem, p->odd[k]);
        if (p->scale && k + 1 < p->nlevels)
            rpl_free(p->mem, p->scale[k]);
    }
    rpl_free(p->mem, p->scale);
    rpl_free(p->mem, p->topo);
    rpl_free(p->mem, p->relax);
    rpl_free(p->mem, p->stencil);
    rpl_free(p->mem, p->stencil_all);
    rpl_free(p->mem, p->odd);
    rpl_free(p->mem, p->nodd);
    rpl_free(p->mem, p->sweep);
    rpl_free(p->mem, p->startp);
    rpl_free(p->mem, p->sizes);
    memset(p, 0, sizeof *p);
}

void rpl_pyramid_sizes(const rpl_pyramid *p, rpl_sizes *s)
{
    s->nlevels = p->nlevels;
    for (uint32_t k = 0; k < p->nlevels; k++)
        s->level[k] = p->sizes[k];
}

void rpl_pyramid_free_topology(rpl_mem *mem, rpl_topology *topo, uint32_t n)
{
    if (!topo)
        return;
    for (uint32_t k = 0; k < n; k++)
        rpl_topology_free(&topo[k]);
    rpl_free(mem, topo);
}

void rpl_pyramid_drop_topology(rpl_pyramid *p)
{
    if (!p || !p->topo)
        return;
    rpl_pyramid_free_topology(p->mem, p->topo, p->nlevels);
    p->topo = NULL;
}

rpl_topology *rpl_pyramid_take_topology(rpl_pyramid *p)
{
    if (!p)
        return NULL;
    rpl_topology *t = p->topo;
    p->topo = NULL;
    return t;
}

/* The build; with check set, h is validated as it goes (rpl_pyramid_build_checked()); given
 * (taken: NULL or h->nlevels topologies of h's levels, wavelet_only) replaces the topology
 * builds (rpl_pyramid_build_from()). */
static int build(rpl_pyramid *p, rpl_mem *mem, const rpl_hierarchy *h, const float *ref,
                 const rpl_pyramid_params *params, int check, rpl_diag *diag,
                 rpl_topology *given)
{
    const uint32_t ngiven = h && h->levels ? h->nlevels : 0;
    if (!p) {
        rpl_pyramid_free_topology(mem, given, ngiven);
        return RPL_ERR_INVALID_ARG;
    }
    memset(p, 0, sizeof *p);
    p->mem = mem;
    if (!h || !ref || h->nlevels < 1 || !h->levels ||
        (given && !(params && params->wavelet_only))) {
        rpl_pyramid_free_topology(mem, given, ngiven);
        return RPL_ERR_INVALID_ARG;
    }
    /* structure first: everything below indexes through parent, rep and the triangles */
    if (check) {
        const int cs = rpl_hierarchy_check_structure(h, diag);
        if (cs < 0) {
            rpl_pyramid_free_topology(mem, given, ngiven);
            return cs;
        }
    }
    rpl_hierarchy_ref href; /* level 0's topology, which each level is checked against */
    memset(&href, 0, sizeof href);
    uint32_t n = h->nlevels;
    p->h = h;
    p->nlevels = n;
    if (params)
        p->params = *params;
    else
        rpl_pyramid_default_params(&p->params);
    const int full = !p->params.wavelet_only; /* also what editing mode and reports need */
    const int keep = full || p->params.keep_topology; /* the levels' topologies stay in topo */
    rpl_relax_params rp = p->params.relax;
    rp.interp_only = full ? rp.interp_only : 1;
    p->max_level_verts = h->levels[0].nverts;
    p->stride = full ? 3 : 4;
    rpl_kernels_init(&p->kern, p->stride, RPL_CPU_ALL & ~p->params.kernels_off);
    if (keep)
        p->topo = rpl_calloc(mem, n, sizeof *p->topo);
    if (full) {
        p->relax = rpl_calloc(mem, n, sizeof *p->relax);
        p->stencil_all = rpl_calloc(mem, n, sizeof *p->stencil_all);
    }
    p->stencil = rpl_calloc(mem, n, sizeof *p->stencil);
    p->odd = rpl_calloc(mem, n, sizeof *p->odd);
    p->nodd = rpl_calloc(mem, n, sizeof *p->nodd);
    p->sweep = rpl_calloc(mem, n, sizeof *p->sweep);
    p->startp = rpl_calloc(mem, n, sizeof *p->startp);
    p->sizes = rpl_calloc(mem, n, sizeof *p->sizes);
    const int shaped = p->params.shape.alpha4 != 0;
    if (shaped)
        p->scale = rpl_calloc(mem, n, sizeof *p->scale);
    double *pos = NULL; /* the level's reference positions, while its rows are computed */
    /* wavelet_only: each level's topology (unless kept) and rows live only while the level
     * is built */
    rpl_topology tlocal;
    rpl_relax rlocal;
    memset(&tlocal, 0, sizeof tlocal);
    memset(&rlocal, 0, sizeof rlocal);
    int st = RPL_OK;
    if ((unsigned)p->params.start >= RPL_START_COUNT) {
        st = RPL_ERR_INVALID_ARG;
        goto fail;
    }
    if ((keep && !p->topo) || (full && (!p->relax || !p->stencil_all)) || !p->stencil ||
        !p->odd || !p->nodd || !p->sweep || !p->startp || !p->sizes || (shaped && !p->scale)) {
        st = RPL_ERR_NOMEM;
        goto fail;
    }
    for (uint32_t k = 0; k < n; k++) {
        const rpl_level *L = &h->levels[k];
        /* level k's topology: built, or the given one (moved into topo when kept) */
        rpl_topology *T = keep ? &p->topo[k] : given ? &given[k] : &tlocal;
        if (!given)
            st = rpl_topology_build(T, mem, L->tris, L->ntris, L->nverts, NULL);
        else if (T != &given[k]) {
            *T = given[k];
            memset(&given[k], 0, sizeof given[k]);
        }
        if (st < 0)
            goto fail;
        /* a level is checked before anything is built on it (its operators, the odd set
         * of the step above it) */
        if (check && k == 0 && (st = rpl_hierarchy_ref_init(&href, mem, h, T)) < 0)
            goto fail;
        if (check && (st = rpl_hierarchy_check_level(h, k, T, &href, diag)) < 0)
            goto fail;
        if (keep && !full)
            rpl_topology_drop_loops(T); /* kept for the operators only (memory) */
        rpl_level_sizes *z = &p->sizes[k];
        z->nverts = L->nverts;
        z->ntris = L->ntris;
        z->edges = T->nedges;
        for (uint32_t v = 0; v < L->nverts; v++)
            if (T->ring_start[v + 1] - T->ring_start[v] > z->ring_max)
                z->ring_max = T->ring_start[v + 1] - T->ring_start[v];
        if (k + 1 == n)
            break;
        rpl_relax *R = full ? &p->relax[k] : &rlocal;
        uint32_t nodd = 0;
        for (uint32_t v = 0; v < L->nverts; v++)
            nodd += !rpl_hierarchy_is_even(h, k + 1, v);
        p->nodd[k] = nodd;
        if (nodd > p->max_odd)
            p->max_odd = nodd;
        p->odd[k] = rpl_alloc(mem, sizeof(uint32_t) * (nodd ? nodd : 1));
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
        pos = rpl_alloc(mem, sizeof(double) * 3 * (size_t)(L->nverts ? L->nverts : 1));
        uint8_t *want = full ? NULL : rpl_calloc(mem, L->nverts ? L->nverts : 1, 1);
        if (!pos || (!full && !want)) {
            rpl_free(mem, want);
            st = RPL_ERR_NOMEM;
            goto fail;
        }
        for (uint32_t i = 0; want && i < nodd; i++)
            want[p->odd[k][i]] = 1;
        for (uint32_t v = 0; v < L->nverts; v++)
            for (int c = 0; c < 3; c++)
                pos[3 * (size_t)v + c] = ref[3 * (size_t)L->vid[v] + c];
        st = rpl_relax_build_some(R, mem, T, pos, &rp, want);
        rpl_free(mem, want);
        if (st >= 0 && rpl_shape_level(&p->params.shape, k)) {
            if (!(p->scale[k] = rpl_alloc(mem, sizeof(double) * (nodd ? nodd : 1))))
                st = RPL_ERR_NOMEM;
            else
                rpl_shape_scales(&p->params.shape, T, pos, p->odd[k], nodd, p->scale[k]);
        }
        rpl_free(mem, pos);
        pos = NULL;
        if (st < 0)
            goto fail;
        z->rows = R->interp.start[L->nverts];
        st = rpl_start_plan_build(&p->startp[k], mem, p->params.start, h, k + 1, T, &R->interp,
                                  p->odd[k], nodd);
        if (st < 0)
            goto fail;
        st = rpl_frame_stencil_build(&p->stencil[k], mem, T, p->odd[k], nodd);
        if (st >= 0 && full)
            st = rpl_frame_stencil_build(&p->stencil_all[k], mem, T, NULL, 0);
        if (st >= 0)
            st = rpl_frame_stencil_set_stride(&p->stencil[k], p->stride);
        if (st < 0)
            goto fail;
        p->startp[k].stride = p->stride;
        z->start = p->startp[k].start[p->startp[k].n];
        z->odd_ring = p->stencil[k].start[nodd];
        z->nm_tris = p->stencil[k].tri_start[nodd];
        if (!keep)
            rpl_topology_free(T); /* the sweep plan reads the rows only (lower peak) */
        uint8_t *fixed = NULL;
        if (p->params.even_first) {
            fixed = rpl_alloc(mem, L->nverts ? L->nverts : 1);
            if (!fixed) {
                st = RPL_ERR_NOMEM;
                goto fail;
            }
            for (uint32_t v = 0; v < L->nverts; v++)
                fixed[v] = (uint8_t)rpl_hierarchy_is_even(h, k + 1, v);
        }
        st = rpl_sweep_plan_build_at(&p->sweep[k], mem, &R->interp, L->nverts, p->odd[k],
                                     nodd, fixed, p->stride);
        rpl_free(mem, fixed);
        if (st < 0)
            goto fail;
        z->sweep_rows = p->sweep[k].gstart[p->sweep[k].ngroups];
        z->sweep_groups = p->sweep[k].ngroups;
        z->sweep_fixed = p->sweep[k].nbase ? p->sweep[k].bstart[p->sweep[k].nbase] : 0;
        rpl_relax_free(&rlocal);
    }
    rpl_topology_free(&tlocal);
    rpl_hierarchy_ref_free(&href);
    rpl_pyramid_free_topology(mem, given, n); /* the coarsest level's, and the array */
    return RPL_OK;
fail:
    rpl_relax_free(&rlocal);
    rpl_topology_free(&tlocal);
    rpl_hierarchy_ref_free(&href);
    rpl_free(mem, pos);
    rpl_pyramid_free_topology(mem, given, n);
    rpl_pyramid_free(p);
    return st;
}

int rpl_pyramid_build(rpl_pyramid *p, rpl_mem *mem, const rpl_hierarchy *h, const float *ref,
                      const rpl_pyramid_params *params)
{
    return build(p, mem, h, ref, params, 0, NULL, NULL);
}

int rpl_pyramid_build_from(rpl_pyramid *p, rpl_mem *mem, const rpl_hierarchy *h,
                           const float *ref, const rpl_pyramid_params *params,
                           rpl_topology *topo)
{
    return build(p, mem, h, ref, params, 0, NULL, topo);
}

int rpl_pyramid_build_checked(rpl_pyramid *p, rpl_mem *mem, const rpl_hierarchy *h,
                              const float *ref, const rpl_pyramid_params *params,
                              rpl_diag *diag)
{
    return build(p, mem, h, ref, params, 1, diag, NULL);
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

int rpl_pyramid_work_init(rpl_pyramid_work *w, rpl_mem *mem, const rpl_pyramid *p)
{
    memset(w, 0, sizeof *w);
    w->mem = mem;
    w->nlevels = p->nlevels;
    w->x = rpl_calloc(mem, p->nlevels, sizeof *w->x);
    size_t m = p->max_level_verts ? p->max_level_verts : 1;
    /* one block for tmp and the level arrays, each stride * (nverts or 1) doubles: with
     * stride 4 a multiple of 32 bytes, so from an aligned start no vertex straddles two
     * cache lines; zeroed (the fourth doubles are 0) */
    size_t total = p->stride * m;
    for (uint32_t k = 0; k < p->nlevels; k++)
        total += p->stride * (size_t)(p->h->levels[k].nverts ? p->h->levels[k].nverts : 1);
    w->block = rpl_calloc_aligned(mem, total * sizeof(double), RPL_MEM_VECTOR_ALIGN);
    w->sigma = p->params.wavelet_only ? NULL : rpl_alloc(mem, sizeof(double) * 3 * m);
    /* editing mode's frames (wavelet mode keeps one frame at a time) */
    w->frames = p->params.wavelet_only ? NULL : rpl_alloc(mem, sizeof(double) * 9 * m);
    if (!w->x || !w->block || (!p->params.wavelet_only && (!w->sigma || !w->frames))) {
        rpl_pyramid_work_free(w);
        return RPL_ERR_NOMEM;
    }
    double *at = w->block;
    w->tmp = at;
    at += p->stride * m;
    for (uint32_t k = 0; k < p->nlevels; k++) {
        w->x[k] = at;
        at += p->stride * (size_t)(p->h->levels[k].nverts ? p->h->levels[k].nverts : 1);
    }
    return RPL_OK;
}

int rpl_pyramid_work_add_frames(rpl_pyramid_work *w, const rpl_pyramid *p)
{
    if (w->frames)
        return RPL_OK;
    w->frames = rpl_alloc(w->mem, sizeof(double) * 9 * (size_t)(p->max_odd ? p->max_odd : 1));
    return w->frames ? RPL_OK : RPL_ERR_NOMEM;
}

void rpl_pyramid_work_free(rpl_pyramid_work *w)
{
    if (!w)
        return;
    rpl_free(w->mem, w->x);
    rpl_free(w->mem, w->block);
    rpl_free(w->mem, w->sigma);
    rpl_free(w->mem, w->frames);
    memset(w, 0, sizeof *w);
}

void rpl_pyramid_subdivide(const rpl_pyramid *p, uint32_t k, rpl_pyramid_mode mode,
                           const double *coarse, double *fine, double *tmp)
{
    const rpl_level *F = &p->h->levels[k - 1];
    const uint32_t nv = F->nverts;
    /* 1. Every vertex starts at its cluster's position (copied only where it is read: the
     * start rows overwrite the others first), */
    const rpl_start_plan *P = &p->startp[k - 1];
    p->kern.cluster(fine, coarse, F->parent, P->cluster, P->cluster ? P->ncluster : nv);
    /* then odd vertices move by their start rows. */
    p->kern.start_run(P, fine);
    /* 2. Interpolation: Gauss-Seidel over the odd vertices, in increasing index, evens fixed
     * (the order is part of the format; the wave schedule reproduces it exactly). */
    const rpl_sweep_plan *S = &p->sweep[k - 1];
    const double *base = NULL;
    if (p->params.even_first && p->params.gs_sweeps > 0) {
        p->kern.sweep_base(S, fine, tmp); /* evens never move during the sweeps */
        base = tmp;
    }
    for (uint32_t it = 0; it < p->params.gs_sweeps; it++)
        p->kern.sweep_run(S, p->params.gs_step, fine, base);
    if (mode != RPL_MODE_EDITING)
        return;
    /* 3. Smoothing: Jacobi over every vertex (all read from the previous sweep's copy, so the
     * result does not depend on the order: no bias). Only here are the rows read: a
     * wavelet_only pyramid has none (relax NULL), and a full pyramid has stride 3. */
    const rpl_relax *R = &p->relax[k - 1];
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

/* Level arrays in and out of the pyramid's layout: x (stride per vertex) from / to n
 * 3-vectors. */
static void level_in(const rpl_pyramid *p, double *x, const double *v3, uint32_t n)
{
    if (p->stride == 3) {
        memcpy(x, v3, sizeof(double) * 3 * (size_t)n);
        return;
    }
    for (uint32_t v = 0; v < n; v++)
        for (int c = 0; c < 3; c++)
            x[4 * (size_t)v + c] = v3[3 * (size_t)v + c];
}

static void level_out(const rpl_pyramid *p, double *v3, const double *x, uint32_t n)
{
    if (p->stride == 3) {
        if (v3 != x)
            memcpy(v3, x, sizeof(double) * 3 * (size_t)n);
        return;
    }
    for (uint32_t v = 0; v < n; v++)
        for (int c = 0; c < 3; c++)
            v3[3 * (size_t)v + c] = x[4 * (size_t)v + c];
}

void rpl_pyramid_synthesize(const rpl_pyramid *p, rpl_pyramid_work *w, rpl_pyramid_mode mode,
                            const double *coef, double *out)
{
    const uint32_t n = p->nlevels - 1;
    const size_t stride = p->stride;
    level_in(p, w->x[n], coef, p->h->levels[n].nverts);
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
                double f[9], *gi = g + stride * i;
                rpl_frame_of(S, fine, i, f);
                rpl_frame_local_to_global(f, c + 3 * (size_t)i, gi);
                if (stride == 4)
                    gi[3] = 0.0;
            }
            p->kern.add_details(fine, odd, nodd, g);
            c += 3 * (size_t)nodd;
        } else {
            /* editing mode: a full pyramid (stride 3) */
            const uint32_t nv = p->h->levels[k - 1].nverts;
            rpl_frames_compute(&p->stencil_all[k - 1], fine, w->frames);
            for (uint32_t v = 0; v < nv; v++)
                rpl_frame_add_local(fine + 3 * (size_t)v, w->frames + 9 * (size_t)v,
                                    c + 3 * (size_t)v);
            c += 3 * (size_t)nv;
        }
    }
    if (out)
        level_out(p, out, w->x[0], p->h->levels[0].nverts);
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

void rpl_pyramid_synthesize_level(const rpl_pyramid *p, rpl_pyramid_work *w,
                                  const rpl_quantizer *q, const int32_t *qc, uint32_t level)
{
    const uint32_t n = p->nlevels - 1;
    const uint32_t nn = p->h->levels[n].nverts;
    const size_t stride = p->stride;
    for (uint32_t v = 0; v < nn; v++)
        for (int c = 0; c < 3; c++)
            w->x[n][stride * v + (size_t)c] = (double)qc[3 * (size_t)v + (size_t)c] * q->coarse_step;
    rpl_pyramid_synthesize_from(p, w, q, qc, n, level);
}

void rpl_pyramid_synthesize_from(const rpl_pyramid *p, rpl_pyramid_work *w,
                                 const rpl_quantizer *q, const int32_t *qc, uint32_t from,
                                 uint32_t level)
{
    const uint32_t n = p->nlevels - 1;
    /* the details of the levels above from come first in qc (coarsest first) */
    const int32_t *c = qc + 3 * (size_t)p->h->levels[n].nverts;
    for (uint32_t k = n; k > from; k--)
        c += 3 * (size_t)p->nodd[k - 1];
    for (uint32_t k = from; k > level; k--) {
        double *fine = w->x[k - 1];
        rpl_pyramid_subdivide(p, k, RPL_MODE_WAVELET, w->x[k], fine, w->tmp);
        const uint32_t nodd = p->nodd[k - 1];
        const double sn = q->step[k - 1], st = q->tangent_ratio * q->step[k - 1];
        /* the global details (w->tmp is free after σ), added once all are known: every
         * frame comes from σ(M_k) as a whole */
        p->kern.frames_details(&p->stencil[k - 1], fine, c, sn, st,
                               rpl_pyramid_step_scale(p, k - 1), p->params.shape.tangent,
                               w->tmp);
        p->kern.add_details(fine, p->odd[k - 1], nodd, w->tmp);
        c += 3 * (size_t)nodd;
    }
}

void rpl_pyramid_synthesize_quantized(const rpl_pyramid *p, rpl_pyramid_work *w,
                                      const rpl_quantizer *q, const int32_t *qc, double *out)
{
    rpl_pyramid_synthesize_level(p, w, q, qc, 0);
    if (out)
        level_out(p, out, w->x[0], p->h->levels[0].nverts);
}

uint32_t rpl_pyramid_synthesize_quantized_float(const rpl_pyramid *p, rpl_pyramid_work *w,
                                                const rpl_quantizer *q, const int32_t *qc,
                                                float *out)
{
    rpl_pyramid_synthesize_level(p, w, q, qc, 0);
    return p->kern.to_float(w->x[0], p->h->levels[0].nverts, out);
}

uint32_t rpl_pyramid_level_float(const rpl_pyramid *p, const rpl_pyramid_work *w,
                                 uint32_t level, float *out)
{
    return p->kern.to_float(w->x[level], p->h->levels[level].nverts, out);
}
