/* The context model of window coding and its window decoder; see winmodel.h. */
#include "common/winmodel.h"

#include <stdlib.h>
#include <string.h>

#include <ripple/common.h>

#include "common/kernels.h"      /* the kernel table */
#include "common/payload_hier.h" /* RPL_HIER_MAX_LEVELS */

#if RPL_KERNELS_AVX2
#include <immintrin.h>
#endif

#ifdef RPL_WIN_DUMP
#include <stdio.h>
/* A measurement build's hook (meson setup -Dc_args=-DRPL_WIN_DUMP; never a default build):
 * the decoder's view of every window coefficient it decodes, appended to the file named by
 * the environment's RPL_WIN_DUMP_DEC, so that context maps can be evaluated offline with the
 * same adaptive model (bench/winctx_measure.c reads it). Records of int32 words, each
 * starting with a letter:
 *   'H' nbands, the bands' sizes, then per coefficient of band 0 the count and indices of
 *       its earlier neighbours (rpl_win_model_bind()'s lists), then per band b >= 1 and
 *       coefficient jj of it (its odd vertex on level nbands - 1 - b) the count and
 *       band-local indices of its neighbours on that level's triangles that are odd
 *       vertices too (any order, repeats possible);
 *   'Z' a random-access block's reset;   'W' L, a window's start;
 *   'B' band, mode, kind (RPL_WIN_LEARNED when learned);
 *   'C' band, j, parent (-1: none), top, nk, then 3 x nk values (component-major: the
 *       transform coefficients; band 0: the residuals from rpl_win_tpred()).
 * Not thread-safe; decode only (the encoder shares bind and reset: leave the variable unset
 * when encoding). */
static FILE *dump_dec(void)
{
    static FILE *f;
    const char *path = getenv("RPL_WIN_DUMP_DEC");
    if (path && !f)
        f = fopen(path, "ab");
    return path ? f : NULL;
}

static void dump_words(const int32_t *w, size_t n)
{
    FILE *f = dump_dec();
    if (f)
        fwrite(w, sizeof *w, n, f);
}

static void dump_hier(const rpl_win_model *wm, const rpl_hierarchy *h)
{
    FILE *f = dump_dec();
    if (!f)
        return;
    const uint32_t nb = h->nlevels;
    int32_t w[2] = {'H', (int32_t)nb};
    fwrite(w, sizeof *w, 2, f);
    for (uint32_t b = 0; b < nb; b++) {
        int32_t cnt = (int32_t)h->levels[nb - 1].nverts;
        if (b) {
            const uint32_t k = nb - b; /* band b: level k - 1's odd vertices */
            cnt = 0;
            for (uint32_t x = 0; x < h->levels[k - 1].nverts; x++)
                cnt += !rpl_hierarchy_is_even(h, k, x);
        }
        fwrite(&cnt, sizeof cnt, 1, f);
    }
    for (uint32_t j = 0; j < wm->nb0; j++) { /* band 0: its earlier neighbours */
        const int32_t d = (int32_t)(wm->nstart[j + 1] - wm->nstart[j]);
        fwrite(&d, sizeof d, 1, f);
        fwrite(wm->nbr + wm->nstart[j], sizeof *wm->nbr, wm->nstart[j + 1] - wm->nstart[j], f);
    }
    for (uint32_t b = 1; b < nb; b++) {
        const uint32_t k = nb - b;
        const rpl_level *L = &h->levels[k - 1];
        int32_t *idx = malloc(sizeof *idx * (L->nverts + 1));
        uint32_t *deg = calloc(L->nverts + 1, sizeof *deg);
        int32_t *adj = malloc(sizeof *adj * (6 * (size_t)L->ntris + 1));
        uint32_t *st = calloc(L->nverts + 1, sizeof *st);
        int32_t n = 0;
        if (!idx || !deg || !adj || !st) { /* the dump is cut short: the reader says so */
            free(idx);
            free(deg);
            free(adj);
            free(st);
            return;
        }
        for (uint32_t x = 0; x < L->nverts; x++)
            idx[x] = rpl_hierarchy_is_even(h, k, x) ? -1 : n++;
        for (uint32_t t = 0; t < L->ntris; t++)
            for (int e = 0; e < 3; e++) {
                const uint32_t a = L->tris[3 * t + e], c = L->tris[3 * t + (e + 1) % 3];
                if (idx[a] >= 0 && idx[c] >= 0)
                    deg[a]++, deg[c]++;
            }
        for (uint32_t x = 0; x < L->nverts; x++)
            st[x + 1] = st[x] + deg[x];
        memset(deg, 0, sizeof *deg * L->nverts);
        for (uint32_t t = 0; t < L->ntris; t++)
            for (int e = 0; e < 3; e++) {
                const uint32_t a = L->tris[3 * t + e], c = L->tris[3 * t + (e + 1) % 3];
                if (idx[a] >= 0 && idx[c] >= 0) {
                    adj[st[a] + deg[a]++] = idx[c];
                    adj[st[c] + deg[c]++] = idx[a];
                }
            }
        for (uint32_t x = 0; x < L->nverts; x++)
            if (idx[x] >= 0) {
                const int32_t d = (int32_t)deg[x];
                fwrite(&d, sizeof d, 1, f);
                fwrite(adj + st[x], sizeof *adj, deg[x], f);
            }
        free(idx);
        free(deg);
        free(adj);
        free(st);
    }
}
#else
#define dump_words(w, n) ((void)0)
#define dump_hier(wm, h) ((void)0)
#endif

void rpl_win_model_free(rpl_win_model *wm)
{
    if (!wm)
        return;
    rpl_mem *m = wm->mem;
    rpl_free(m, wm->mode_ctx);
    rpl_free(m, wm->basis_ctx);
    rpl_free(m, wm->dlearn_ctx);
    rpl_free(m, wm->kind);
    rpl_free(m, wm->top_ctx);
    rpl_free(m, wm->ctx);
    rpl_free(m, wm->top);
    rpl_free(m, wm->mode);
    rpl_free(m, wm->basis);
    rpl_free(m, wm->wctx);
    rpl_free(m, wm->nstart);
    rpl_free(m, wm->nbr);
    rpl_free(m, wm->c0);
    rpl_free(m, wm->vn);
    rpl_free(m, wm->vnbr);
    rpl_free(m, wm->sgn_ctx);
    rpl_free(m, wm->lean);
    rpl_free(m, wm->cv);
    rpl_free(m, wm->dstart);
    rpl_free(m, wm->dnbr);
    memset(wm, 0, sizeof *wm);
}

int rpl_win_model_init(rpl_win_model *wm, rpl_mem *mem, uint32_t nbands, size_t ncoef,
                       unsigned version)
{
    memset(wm, 0, sizeof *wm);
    wm->mem = mem;
    wm->nbands = nbands;
    wm->ncoef = ncoef;
    wm->basis_bin = rpl_win_basis_bin(version);
    wm->learn_detail = rpl_win_learn_detail(version);
    wm->pieces = rpl_win_pieces(version);
    wm->nbctx = rpl_win_nbr_ctx(version);
    wm->fast = wm->nbctx ? RPL_RC_MIX_FAST : RPL_RC_RATE_MAX;
    wm->mode_ctx = rpl_alloc(mem, sizeof *wm->mode_ctx * 3 * (size_t)nbands);
    wm->basis_ctx = rpl_alloc(mem, sizeof *wm->basis_ctx * RPL_WIN_KINDS * (size_t)nbands);
    wm->dlearn_ctx = rpl_alloc(mem, sizeof *wm->dlearn_ctx * (nbands ? nbands : 1));
    wm->kind = rpl_alloc(mem, nbands ? nbands : 1);
    wm->top_ctx = rpl_alloc(mem, sizeof *wm->top_ctx * rpl_win_top_count(wm));
    wm->ctx = rpl_alloc(mem, sizeof *wm->ctx * (size_t)nbands * RPL_WIN_SETS_PER_BAND);
    wm->top = rpl_alloc(mem, ncoef ? ncoef : 1);
    wm->mode = rpl_alloc(mem, nbands ? nbands : 1);
    wm->basis = rpl_alloc(mem, sizeof *wm->basis * RPL_WIN_TABLES);
    wm->wctx = rpl_alloc(mem, sizeof *wm->wctx * RPL_WIN_WSETS);
    if (wm->nbctx) {
        wm->sgn_ctx = rpl_alloc(mem, sizeof *wm->sgn_ctx * (nbands ? nbands : 1) * 3 *
                                         RPL_WIN_GROUPS * RPL_WIN_SGN_CTX);
        wm->cv = rpl_alloc(mem, (ncoef ? ncoef : 1) * 3 * RPL_WIN_MAX);
        wm->lean = rpl_alloc(mem, sizeof *wm->lean * (nbands ? nbands : 1) *
                                      RPL_WIN_SETS_PER_BAND * RPL_WIN_LEAN_CELLS * 2);
    }
    if (!wm->mode_ctx || !wm->basis_ctx || !wm->dlearn_ctx || !wm->kind || !wm->top_ctx ||
        !wm->ctx || !wm->top || !wm->mode || !wm->basis || !wm->wctx ||
        (wm->nbctx && (!wm->sgn_ctx || !wm->cv || !wm->lean))) {
        rpl_win_model_free(wm);
        return RPL_ERR_NOMEM;
    }
    rpl_kernels_init(&wm->kern, 4, RPL_CPU_ALL);
    rpl_win_model_reset(wm);
    return RPL_OK;
}

void rpl_win_model_reset(rpl_win_model *wm)
{
    rpl_rc_prob_init_array(wm->mode_ctx, 3 * (size_t)wm->nbands);
    rpl_rc_prob_init_array(wm->basis_ctx, RPL_WIN_KINDS * (size_t)wm->nbands);
    rpl_rc_mix_init_array(wm->top_ctx, rpl_win_top_count(wm), wm->fast);
    rpl_rc_msint_ctx_init_array(wm->ctx, (size_t)wm->nbands * RPL_WIN_SETS_PER_BAND, wm->fast);
    rpl_rc_mwide_ctx_init_array(wm->wctx, RPL_WIN_WSETS, wm->fast);
    if (wm->nbctx) {
        rpl_rc_mix_init_array(wm->sgn_ctx,
                              (size_t)wm->nbands * 3 * RPL_WIN_GROUPS * RPL_WIN_SGN_CTX, wm->fast);
        rpl_rc_mix_init_array(wm->lean,
                              (size_t)wm->nbands * RPL_WIN_SETS_PER_BAND * RPL_WIN_LEAN_CELLS * 2,
                              wm->fast);
    }
    rpl_rc_prob_init_array(&wm->learn_ctx, 1);
    rpl_rc_sint_ctx_init_array(wm->learn_sctx, RPL_WIN_LEARN_SETS);
    rpl_rc_prob_init_array(wm->dlearn_ctx, wm->nbands ? wm->nbands : 1);
    rpl_rc_sint_ctx_init_array(wm->dlearn_sctx, RPL_WIN_LEARN_SETS);
    memset(wm->top, 0, wm->ncoef);
    memset(wm->mode, 0, wm->nbands);
    memset(wm->kind, 0, wm->nbands);
    dump_words((const int32_t[]){'Z'}, 1);
}

void rpl_win_model_copy(rpl_win_model *dst, const rpl_win_model *src)
{
    memcpy(dst->mode_ctx, src->mode_ctx, sizeof *dst->mode_ctx * 3 * (size_t)src->nbands);
    memcpy(dst->basis_ctx, src->basis_ctx,
           sizeof *dst->basis_ctx * RPL_WIN_KINDS * (size_t)src->nbands);
    memcpy(dst->top_ctx, src->top_ctx, sizeof *dst->top_ctx * rpl_win_top_count(src));
    memcpy(dst->ctx, src->ctx, sizeof *dst->ctx * (size_t)src->nbands * RPL_WIN_SETS_PER_BAND);
    memcpy(dst->wctx, src->wctx, sizeof *dst->wctx * RPL_WIN_WSETS);
    if (src->nbctx) { /* (cv is rewritten before it is read: rpl_win_sign_ctx()) */
        memcpy(dst->sgn_ctx, src->sgn_ctx,
               sizeof *dst->sgn_ctx * (size_t)src->nbands * 3 * RPL_WIN_GROUPS * RPL_WIN_SGN_CTX);
        memcpy(dst->lean, src->lean,
               sizeof *dst->lean * (size_t)src->nbands * RPL_WIN_SETS_PER_BAND *
                   RPL_WIN_LEAN_CELLS * 2);
    }
    dst->learn_ctx = src->learn_ctx;
    memcpy(dst->learn_sctx, src->learn_sctx, sizeof dst->learn_sctx);
    memcpy(dst->dlearn_ctx, src->dlearn_ctx,
           sizeof *dst->dlearn_ctx * (src->nbands ? src->nbands : 1));
    memcpy(dst->dlearn_sctx, src->dlearn_sctx, sizeof dst->dlearn_sctx);
    memcpy(dst->top, src->top, src->ncoef);
    memcpy(dst->mode, src->mode, src->nbands);
    memcpy(dst->kind, src->kind, src->nbands);
}

/* Sorts each list [start[v], start[v + 1]) of nbr ascending and drops repeats, compacting
 * the lists in place (start rewritten): the lists are short (a vertex's edges). */
static void lists_unique(uint32_t *start, uint32_t *nbr, size_t n)
{
    uint32_t w = 0;
    for (size_t v = 0; v < n; v++) {
        const uint32_t a = start[v], e = start[v + 1];
        for (uint32_t i = a + 1; i < e; i++) /* insertion sort */
            for (uint32_t k = i; k > a && nbr[k - 1] > nbr[k]; k--) {
                const uint32_t x = nbr[k];
                nbr[k] = nbr[k - 1];
                nbr[k - 1] = x;
            }
        start[v] = w;
        for (uint32_t i = a; i < e; i++)
            if (i == a || nbr[i] != nbr[i - 1])
                nbr[w++] = nbr[i];
    }
    start[n] = w;
}

/* Codec v9's lists of the detail bands (rpl_win_model.dstart, dnbr) for hierarchy h: band
 * b >= 1 holds level k - 1's odd vertices (k = nlevels - b) in ascending order, after the
 * coarsest level's band 0 and the bands before it (rpl_pyramid_coef_offset()); coefficient
 * j's list is the odd vertices u < j of its level sharing a triangle edge with it. Indices
 * at or beyond wm->ncoef (a hierarchy of another size: none the codec binds) are left out.
 * Allocates *start (ncoef + 1) and *nbr (at most 3 per triangle edge of the levels 0 ..
 * n - 1, + 1) and two scratch arrays (level 0's vertices + 1, ncoef + 1). RPL_OK or
 * RPL_ERR_NOMEM (nothing allocated). */
static int bind_detail(rpl_win_model *wm, const rpl_hierarchy *h, const rpl_topology *topo,
                       uint32_t **start_out, uint32_t **nbr_out)
{
    rpl_mem *m = wm->mem;
    const size_t nc = wm->ncoef;
    const uint32_t nb = h->nlevels;
    size_t cap = 0;
    for (uint32_t k = 1; k < nb; k++)
        cap += 3 * (size_t)h->levels[k - 1].ntris;
    uint32_t *start = rpl_calloc(m, nc + 1, sizeof *start);
    uint32_t *nbr = rpl_alloc(m, sizeof *nbr * (cap + 1));
    uint32_t *rank = rpl_alloc(m, sizeof *rank * ((size_t)h->levels[0].nverts + 1));
    uint32_t *fill = rpl_alloc(m, sizeof *fill * (nc + 1));
    if (!start || !nbr || !rank || !fill) {
        rpl_free(m, start);
        rpl_free(m, nbr);
        rpl_free(m, rank);
        rpl_free(m, fill);
        return RPL_ERR_NOMEM;
    }
    /* pass 0 counts each coefficient's entries, pass 1 fills them */
    for (int pass = 0; pass < 2; pass++) {
        if (pass) {
            for (size_t j = 0; j < nc; j++)
                start[j + 1] += start[j];
            memcpy(fill, start, sizeof *fill * (nc + 1));
        }
        size_t off = h->levels[nb - 1].nverts; /* band 1's first coefficient */
        for (uint32_t b = 1; b < nb; b++) {
            const uint32_t k = nb - b;
            const rpl_level *L = &h->levels[k - 1];
            size_t r = off;
            for (uint32_t x = 0; x < L->nverts; x++)
                rank[x] = rpl_hierarchy_is_even(h, k, x) ? UINT32_MAX
                                                         : (uint32_t)(r < nc ? r++ : nc);
            /* a corner's rank, or UINT32_MAX when it is out of range (not an edge here) or
             * even; ranks at or beyond nc are left out as well (the same test) */
            const uint32_t nvl = L->nverts, lim = nc < UINT32_MAX ? (uint32_t)nc : UINT32_MAX;
            if (topo) {
                /* the level's edges, each once, sorted by (lo, hi) vertex: the ranks grow with
                 * the vertex index, so coefficient hi's entries come in increasing lo, each
                 * once (what lists_unique() makes of the triangles' sides) */
                const rpl_topology *T = &topo[k - 1];
                for (uint32_t e = 0; e < T->nedges; e++) {
                    const uint32_t ra = rank[T->edge_v[2 * (size_t)e]],
                                   rc = rank[T->edge_v[2 * (size_t)e + 1]];
                    if (ra >= lim || rc >= lim) /* ra < rc: lo < hi, both odd */
                        continue;
                    if (pass)
                        nbr[fill[rc]++] = ra;
                    else
                        start[rc + 1]++;
                }
                off = r;
                continue;
            }
            const uint32_t *tr = L->tris;
            for (uint32_t t = 0; t < L->ntris; t++, tr += 3) {
                /* the sides (0 1), (1 2), (2 0) in that order, as (e, e + 1 mod 3) */
                const uint32_t r0 = tr[0] < nvl ? rank[tr[0]] : UINT32_MAX,
                               r1 = tr[1] < nvl ? rank[tr[1]] : UINT32_MAX,
                               r2 = tr[2] < nvl ? rank[tr[2]] : UINT32_MAX;
                const uint32_t ea[3] = {r0, r1, r2}, eb[3] = {r1, r2, r0};
                for (int e = 0; e < 3; e++) {
                    const uint32_t ra = ea[e], rc = eb[e];
                    /* lim <= UINT32_MAX: out of range and even corners fail the same test */
                    if (ra >= lim || rc >= lim || ra == rc)
                        continue;
                    const uint32_t hi = ra > rc ? ra : rc, lo = ra > rc ? rc : ra;
                    if (pass)
                        nbr[fill[hi]++] = lo;
                    else
                        start[hi + 1]++;
                }
            }
            off = r;
        }
    }
    if (!topo)
        lists_unique(start, nbr, nc);
    rpl_free(m, rank);
    rpl_free(m, fill);
    *start_out = start;
    *nbr_out = nbr;
    return RPL_OK;
}

int rpl_win_model_bind(rpl_win_model *wm, const rpl_hierarchy *h)
{
    return rpl_win_model_bind_topo(wm, h, NULL);
}

int rpl_win_model_bind_topo(rpl_win_model *wm, const rpl_hierarchy *h, const rpl_topology *topo)
{
    const rpl_level *C = &h->levels[h->nlevels - 1];
    const uint32_t nv = C->nverts;
    rpl_mem *m = wm->mem;
    uint32_t *start = rpl_calloc(m, (size_t)nv + 1, sizeof *start);
    uint32_t *nbr = rpl_alloc(m, sizeof *nbr * (6 * (size_t)C->ntris + 1));
    int32_t *c0 = rpl_calloc(m, (size_t)nv * 3 * RPL_WIN_MAX + 1, sizeof *c0);
    /* v6: the virtual lists, empty until rpl_win_model_place() fills them */
    uint8_t *vn = wm->pieces ? rpl_calloc(m, (size_t)nv + 1, 1) : NULL;
    uint32_t *vnbr = wm->pieces ? rpl_alloc(m, sizeof *vnbr * ((size_t)nv * RPL_WIN_PIECE_K + 1))
                                : NULL;
    uint32_t *fill = rpl_alloc(m, sizeof *fill * ((size_t)nv + 1));
    uint32_t *dstart = NULL, *dnbr = NULL;
    if (!start || !nbr || !c0 || !fill || (wm->pieces && (!vn || !vnbr)))
        goto nomem;
    /* each triangle's three edges, the earlier vertex a neighbour of the later one; counted,
     * then filled, then each list sorted and made unique in place */
    for (uint32_t t = 0; t < C->ntris; t++)
        for (int e = 0; e < 3; e++) {
            const uint32_t a = C->tris[3 * (size_t)t + e], b = C->tris[3 * (size_t)t + (e + 1) % 3];
            if (a != b && a < nv && b < nv)
                start[(a > b ? a : b) + 1]++;
        }
    for (uint32_t v = 0; v < nv; v++)
        start[v + 1] += start[v];
    memcpy(fill, start, sizeof *fill * ((size_t)nv + 1));
    for (uint32_t t = 0; t < C->ntris; t++)
        for (int e = 0; e < 3; e++) {
            const uint32_t a = C->tris[3 * (size_t)t + e], b = C->tris[3 * (size_t)t + (e + 1) % 3];
            if (a != b && a < nv && b < nv)
                nbr[fill[a > b ? a : b]++] = a > b ? b : a;
        }
    lists_unique(start, nbr, nv);
    rpl_free(m, fill);
    fill = NULL;
    if (wm->nbctx && bind_detail(wm, h, topo, &dstart, &dnbr) < 0)
        goto nomem;
    /* every allocation succeeded: the new lists replace the old (a failure above leaves the
     * model bound to its previous hierarchy, untouched) */
    rpl_free(m, wm->nstart);
    rpl_free(m, wm->nbr);
    rpl_free(m, wm->c0);
    rpl_free(m, wm->vn);
    rpl_free(m, wm->vnbr);
    wm->nstart = start;
    wm->nbr = nbr;
    wm->c0 = c0;
    wm->vn = vn;
    wm->vnbr = vnbr;
    if (wm->nbctx) {
        rpl_free(m, wm->dstart);
        rpl_free(m, wm->dnbr);
        wm->dstart = dstart;
        wm->dnbr = dnbr;
    }
    wm->nb0 = nv;
    dump_hier(wm, h);
    return RPL_OK;
nomem:
    rpl_free(m, start);
    rpl_free(m, nbr);
    rpl_free(m, c0);
    rpl_free(m, vn);
    rpl_free(m, vnbr);
    rpl_free(m, fill);
    return RPL_ERR_NOMEM;
}

uint64_t rpl_win_piece_work(const rpl_win_model *wm)
{
    uint64_t w = 0; /* at most nb0^2 / 2 < 2^63 */
    for (uint32_t j = 1; j < wm->nb0; j++)
        if (wm->nstart[j] == wm->nstart[j + 1])
            w += j;
    return w;
}

/* The window m of the virtual neighbours' search (docs/bitstream.md "Codec v6"): the largest
 * m whose search, each lonely j >= 1 (without earlier neighbours) over u in
 * [max(0, j - m), j), takes F(m) = the sum of min(j, m) <= RPL_WIN_PIECE_BUDGET distance
 * evaluations; nb0 when the whole search fits (W <= the budget: every window is [0, j)).
 * The lonely j ascend j_1 < ... < j_P; with S_i = j_1 + ... + j_i, F(m) = S_i + m (P - i)
 * for m in [j_i, j_(i+1)], so the first i with F(j_(i+1)) over the budget places m there.
 * O(nb0); 0 when P exceeds the budget. */
static uint32_t piece_window(const rpl_win_model *wm)
{
    uint64_t p = 0;
    for (uint32_t j = 1; j < wm->nb0; j++)
        p += wm->nstart[j] == wm->nstart[j + 1];
    uint64_t s = 0; /* S_i <= the budget, j p < nb0^2 < 2^64 - 2^33: no overflow */
    for (uint32_t j = 1; j < wm->nb0; j++) {
        if (wm->nstart[j] != wm->nstart[j + 1])
            continue;
        if (s + (uint64_t)j * p > RPL_WIN_PIECE_BUDGET)
            return (uint32_t)((RPL_WIN_PIECE_BUDGET - s) / p); /* in [j_i, j) */
        s += j;
        p--; /* the lonely vertices after j */
    }
    return wm->nb0;
}

void rpl_win_model_place(rpl_win_model *wm, const rpl_hierarchy *h, const float *pos)
{
    if (!wm->pieces)
        return;
    const rpl_level *C = &h->levels[h->nlevels - 1];
    const uint32_t nv = wm->nb0;
    memset(wm->vn, 0, nv);
    if (!pos || C->nverts != nv)
        return;
    const uint32_t m = piece_window(wm);
    if (!m)
        return; /* more lonely vertices than the budget: none (v5's prediction) */
    const unsigned kmax = RPL_WIN_PIECE_K;
    for (uint32_t j = 1; j < nv; j++) {
        if (wm->nstart[j] != wm->nstart[j + 1])
            continue; /* it has earlier neighbours: their mean predicts it */
        const float *pj = pos + 3 * (size_t)C->vid[j];
        uint32_t *best = wm->vnbr + (size_t)j * RPL_WIN_PIECE_K;
        double bd[RPL_WIN_PIECE_K];
        unsigned n = 0;
        /* the kmax nearest u in the window [j - m, j) in order of (distance, index): u
         * ascends, so an equal distance never displaces an earlier index */
        for (uint32_t u = j > m ? j - m : 0; u < j; u++) {
            const float *pu = pos + 3 * (size_t)C->vid[u];
            const double dx = (double)pu[0] - (double)pj[0], dy = (double)pu[1] - (double)pj[1],
                         dz = (double)pu[2] - (double)pj[2];
            const double d = dx * dx + dy * dy + dz * dz;
            if (n == kmax && !(d < bd[n - 1]))
                continue;
            unsigned i = n < kmax ? n++ : n - 1;
            for (; i > 0 && d < bd[i - 1]; i--) {
                bd[i] = bd[i - 1];
                best[i] = best[i - 1];
            }
            bd[i] = d;
            best[i] = u;
        }
        wm->vn[j] = (uint8_t)n;
    }
}

void rpl_win_model_set_len(rpl_win_model *wm, uint32_t len)
{
    if (wm->len == len)
        return;
    wm->len = len;
    for (unsigned k = 0; k < RPL_WIN_KINDS; k++)
        rpl_win_basis_init(&wm->basis[k], len, k);
}

void rpl_win_predict(const rpl_win_model *wm, const rpl_coef_model *m, size_t i, unsigned mode,
                     int32_t *p)
{
    const uint32_t L = wm->len;
    if (mode == RPL_COEF_INTRA) {
        for (uint32_t t = 0; t < L; t++)
            p[t] = 0;
    } else if (mode == RPL_COEF_DELTA) {
        for (uint32_t t = 0; t < L; t++)
            p[t] = m->prev[i];
    } else if (mode == RPL_COEF_LINEAR) {
        const int64_t q1 = m->prev[i], d = q1 - m->prev2[i];
        for (uint32_t t = 0; t < L; t++) {
            int64_t v = q1 + (int64_t)(t + 1) * d;
            p[t] = (int32_t)(v > RPL_QUANT_MAX ? RPL_QUANT_MAX : v < -RPL_QUANT_MAX ? -RPL_QUANT_MAX : v);
        }
    } else {
        /* slot (t0 + t) % lag still holds frame t0 + t - lag for t < L <= lag (the window's
         * frames are stored only once it is decoded) */
        for (uint32_t t = 0; t < L; t++)
            p[t] = m->ring[(size_t)((m->t + t) % m->lag) * 3 * m->ncoef + i];
    }
}

_Static_assert(RPL_WIN_MAX_BANDS >= RPL_HIER_MAX_LEVELS, "a band per level");

int rpl_win_store_init(rpl_win_store *s, rpl_mem *mem, size_t ncoef, uint32_t cap)
{
    memset(s, 0, sizeof *s);
    s->ncoef = ncoef;
    s->cap = cap;
    s->res = rpl_alloc(mem, sizeof *s->res * 3 * (ncoef ? ncoef : 1) * cap);
    return s->res ? RPL_OK : RPL_ERR_NOMEM;
}

void rpl_win_store_free(rpl_win_store *s, rpl_mem *mem)
{
    if (!s)
        return;
    rpl_free(mem, s->res);
    memset(s, 0, sizeof *s);
}

void rpl_win_store_begin(rpl_win_store *s, uint32_t len)
{
    rpl_win_coded *w = &s->win[s->nwin++];
    w->len = len;
    w->row = s->frames;
    s->frames += len;
}

/* Band b's learned basis after its bin (r - 1 in 3 bypass bins, then the vectors' entries)
 * into wm->basis[RPL_WIN_LEARNED]. RPL_OK, or RPL_ERR_FORMAT when r > L, an entry leaves
 * +-2^RPL_WIN_LEARN_BITS or the vectors are degenerate (rpl_win_basis_learned()). */
static int decode_learned(rpl_win_model *wm, rpl_rc_dec *rd, uint32_t b, unsigned kind)
{
    const uint32_t L = wm->len, r = rpl_rc_dec_bypass(rd, 3) + 1;
    if (r > L)
        return RPL_ERR_FORMAT;
    int32_t q[RPL_WIN_LEARN_MAX * RPL_WIN_MAX];
    const int64_t qmax = 1 << RPL_WIN_LEARN_BITS;
    for (uint32_t k = 0; k < r; k++) {
        int64_t prev = 0;
        for (uint32_t t = 0; t < L; t++) {
            const int64_t v = prev + rpl_rc_dec_sint(rd, rpl_win_learn_ctx(wm, b, k, t));
            if (v > qmax || v < -qmax)
                return RPL_ERR_FORMAT;
            q[k * L + t] = (int32_t)(prev = v);
        }
    }
    return rpl_win_basis_learned(&wm->basis[RPL_WIN_LEARNED], L, q, r, kind) ? RPL_ERR_FORMAT
                                                                               : RPL_OK;
}

/* Coefficient j of band b (mode, ng frequency groups; the band's basis wm->kind[b]) into
 * rows out: its top, then each entry's transform coefficients and residual trajectory.
 * RPL_OK or RPL_ERR_FORMAT. two = wm->nbctx as a constant: decode_coef() below instantiates
 * both, so codec v4 .. v8's copy has no v9 test per bin (rpl_rc_mix_update_k()) and none of
 * v9's lookups; v9's copy decodes band 0 (v9's detail bands: decode_detail9(), the same
 * symbols read cheaper). */
static inline __attribute__((always_inline)) int
decode_coef_k(rpl_win_model *wm, const rpl_coef_model *m, rpl_rc_dec *rd, int32_t *out,
              uint32_t b, size_t j, unsigned mode, unsigned ng, size_t *bad_entry, const int two)
{
    const uint32_t L = wm->len;
    const size_t row = 3 * m->ncoef;
    const rpl_win_basis *basis = &wm->basis[wm->kind[b]];
    unsigned top = 0;
    const unsigned ntop = two ? rpl_win_nbr_top(wm, j) : 0;
    while (top < ng && rpl_rc_dec_mbit(rd, rpl_win_top_ctx_at(wm, m, b, j, top, ntop, two), two))
        top++;
    const unsigned ptop = rpl_win_parent_top(wm, m, j);
    wm->top[j] = (uint8_t)top;
    const uint32_t nk = rpl_win_top_nk(top, L);
#ifdef RPL_WIN_DUMP
    int32_t dw[6 + 3 * RPL_WIN_MAX] = {'C', (int32_t)b, (int32_t)j,
                                       m->parent[j] == RPL_COEF_NO_PARENT ? -1
                                                                          : (int32_t)m->parent[j],
                                       (int32_t)top, (int32_t)nk};
#endif
    for (unsigned c = 0; c < 3; c++) {
        const size_t i = 3 * j + c;
        int32_t coef[RPL_WIN_MAX];
        int32_t prev = 0;
        if (b == 0) {
            /* wide residuals from the neighbours' prediction, at every frequency (the
             * prediction stands where none is coded) */
            int32_t *c0 = wm->c0 + i * RPL_WIN_MAX;
            for (uint32_t k = 0; k < L; k++) {
                const int32_t r =
                    k < nk ? rpl_rc_dec_mwide(rd, rpl_win_wctx(wm, c, k, prev, mode), two) : 0;
                const int64_t v = (int64_t)r + rpl_win_tpred(wm, j, c, k);
                if (v > RPL_QUANT_MAX || v < -RPL_QUANT_MAX) {
                    *bad_entry = i;
                    return RPL_ERR_FORMAT;
                }
                coef[k] = c0[k] = (int32_t)v;
                prev = r;
#ifdef RPL_WIN_DUMP
                if (k < nk)
                    dw[6 + c * nk + k] = r;
#endif
            }
            rpl_win_residual(&wm->kern, basis, coef, L, out + i, row);
            continue;
        }
        for (uint32_t k = 0; k < nk; k++) {
            const size_t si = rpl_win_ctx_index(b, c, k, prev, ptop, mode);
            rpl_rc_msint_ctx *set = &wm->ctx[si];
            rpl_rc_mix *zero = &set->zero, *mag0 = &set->mag[0], *sign = &set->sign;
            if (two) {
                zero = rpl_win_lean_at(
                    wm, si, rpl_win_lean_cell(wm, j, c, k, rpl_win_comp_max(wm, j, c, k)));
                mag0 = zero + 1;
                sign = rpl_win_sign_ctx(wm, set, b, c, k, j, prev, mode);
            }
            const int32_t v = rpl_rc_dec_msint(rd, set, zero, sign, mag0, two);
            if (v > RPL_QUANT_MAX || v < -RPL_QUANT_MAX) {
                *bad_entry = i;
                return RPL_ERR_FORMAT;
            }
            coef[k] = prev = v;
#ifdef RPL_WIN_DUMP
            dw[6 + c * nk + k] = v;
#endif
        }
        if (two)
            rpl_win_cv_store(wm, i, coef, nk);
        rpl_win_residual(&wm->kern, basis, coef, nk, out + i, row);
    }
#ifdef RPL_WIN_DUMP
    dump_words(dw, 6 + 3 * nk);
#endif
    return RPL_OK;
}

/* Codec v9's earlier neighbours of a detail coefficient whose sums decode_detail9() takes
 * 8 frequencies at a time in 16-bit lanes (exact: |sum| <= NBR_ROWS * 127); more neighbours
 * take the scalar sums. */
#define NBR_ROWS 4
/* nbr_sums16() reads and writes whole chunks of 8 frequencies within a row of RPL_WIN_MAX */
_Static_assert(RPL_WIN_MAX % 8 == 0, "rows of whole 8-frequency chunks");

typedef int8_t nbr_v8b __attribute__((vector_size(8)));
typedef int16_t nbr_v8h __attribute__((vector_size(16)));

/* The earlier neighbours' sums of coefficient j's entries of component c at k < nk (in
 * chunks of 8 up to nk rounded up, within the row: decode_detail9() writes a neighbour's rows
 * whole, 0 from its nk on, before j reads them): s[k] their values' sum, a[k] their magnitudes' sum (rpl_win_sign_ctx()'s and
 * rpl_win_lean_cell()'s sums), from the n rows np when n <= NBR_ROWS, else from the CSR
 * [q0, q1) of wm->dnbr with s clamped to +-INT16_MAX and a to INT16_MAX (the classes read
 * the sign of s and whether a reaches 5: both kept). */
static inline __attribute__((always_inline)) void
nbr_sums16(const rpl_win_model *wm, const int8_t *const *np, uint32_t n, uint32_t q0, uint32_t q1,
           unsigned c, uint32_t nk, int16_t *s, int16_t *a)
{
    const uint32_t ck = c * RPL_WIN_MAX;
    if (n <= NBR_ROWS) {
        for (uint32_t k = 0; k < nk; k += 8) {
            nbr_v8h vs = {0}, va = {0};
            for (uint32_t q = 0; q < n; q++) {
                nbr_v8b x;
                memcpy(&x, np[q] + ck + k, sizeof x);
                const nbr_v8h w = __builtin_convertvector(x, nbr_v8h), m = w < 0; /* -1, 0 */
                vs += w;
                va += (w ^ m) - m;
            }
            memcpy(s + k, &vs, sizeof vs);
            memcpy(a + k, &va, sizeof va);
        }
        return;
    }
    for (uint32_t k = 0; k < nk; k++) {
        int32_t sum = 0, mag = 0; /* |.| <= 127 (q1 - q0) < 2^31 */
        for (uint32_t q = q0; q < q1; q++) {
            const int v = wm->cv[(size_t)wm->dnbr[q] * 3 * RPL_WIN_MAX + ck + k];
            sum += v;
            mag += v < 0 ? -v : v;
        }
        s[k] = (int16_t)(sum > INT16_MAX ? INT16_MAX : sum < -INT16_MAX ? -INT16_MAX : sum);
        a[k] = (int16_t)(mag > INT16_MAX ? INT16_MAX : mag);
    }
}

/* Component c (a constant: decode_detail9() instantiates each) of codec v9's detail
 * coefficient j: its values at k < nk into coef and wm->cv (rpl_win_cv_store()'s bytes),
 * each zero flag in its lean cell, each sign in its context by the neighbours' sum. gt[g] is
 * rpl_win_ctx_gterm(g, the parent's top) for each group g coded. cm[k] is
 * the largest |value| at k of the components before c, and takes c's. RPL_OK or
 * RPL_ERR_FORMAT. */
static inline __attribute__((always_inline)) int
decode_comp9(rpl_win_model *wm, rpl_rc_dec *rd, uint32_t b, size_t j, const unsigned c,
             uint32_t nk, const unsigned *gt, unsigned mode, const int8_t *const *np,
             uint32_t n, uint32_t q0, uint32_t q1, uint32_t *cm, int32_t *coef,
             size_t *bad_entry)
{
    const size_t i = 3 * j + c;
    int8_t *d = wm->cv + i * RPL_WIN_MAX;
    int16_t ss[RPL_WIN_MAX], ns[RPL_WIN_MAX];
    if (n)
        nbr_sums16(wm, np, n, q0, q1, c, nk, ss, ns);
    else
        for (uint32_t k = 0; k < nk; k++)
            ss[k] = ns[k] = 0;
    /* rpl_win_ctx_index(b, c, k, prev, ptop, mode) as its terms: the component's (sb), the
     * group's (gt[g], the coefficient's), the previous value's (pt: RPL_WIN_CTX_K0 at k = 0,
     * then 0 after a zero, rpl_win_ctx_pterm() of a nonzero value only where one is read) */
    const size_t sb = rpl_win_ctx_base(b, c, mode);
    unsigned pt = RPL_WIN_CTX_K0;
    /* rpl_win_sign_ctx_of() the same way: rpl_win_sign_base(), the group's term, the term of
     * the sum and of sq (0 at k = 0 and after a zero, rpl_win_sign_prev() after a nonzero) */
    rpl_rc_mix *const sg = wm->sgn_ctx + rpl_win_sign_base(b, c, mode);
    unsigned sq = 0;
    for (uint32_t k = 0; k < nk; k++) {
        const unsigned g = rpl_win_group(k);
        const size_t si = sb + gt[g] + pt;
        rpl_rc_mix *zero =
            rpl_win_lean_at(wm, si, rpl_win_lean_cell_of((uint32_t)ns[k], c, c ? cm[k] : 0));
        int32_t v = 0;
        pt = 0;
        const unsigned sqk = sq;
        sq = 0;
        if (rpl_rc_dec_mbit_split(rd, zero, 1)) {
            v = rpl_rc_dec_msint_nz(rd, &wm->ctx[si],
                                    sg + rpl_win_sign_gterm(g) + rpl_win_sign_term(ss[k], sqk),
                                    zero + 1, 1);
            if (v > RPL_QUANT_MAX || v < -RPL_QUANT_MAX) {
                *bad_entry = i;
                return RPL_ERR_FORMAT;
            }
            if (c < 2) {
                const uint32_t av = (uint32_t)(v < 0 ? -v : v);
                cm[k] = c == 0 || av > cm[k] ? av : cm[k];
            }
            pt = rpl_win_ctx_pterm(v);
            sq = rpl_win_sign_prev(v);
            d[k] = rpl_win_cv_clamp(v); /* (a zero: the row's zero, decode_detail9()) */
        } else if (c == 0) {
            cm[k] = 0;
        }
        coef[k] = v;
    }
    return RPL_OK; /* (the row past nk: zeroed by decode_detail9()) */
}

/* decode_coef_k() with two = 1 for a detail band b >= 1: the same symbols with the same
 * contexts, read cheaper. The neighbours' rows are found once per coefficient (not per
 * frequency and feature); an entry's neighbour sum and magnitude sum are one pass, 8
 * frequencies at a time (nbr_sums16()); the sign's context is picked only once the zero
 * flag said nonzero (most values are zero); the components' max (rpl_win_comp_max()) is
 * kept from the values just decoded instead of read back from wm->cv. The classes are the
 * shared rpl_win_lean_cell_of() and rpl_win_sign_ctx_of(), the values kept
 * rpl_win_cv_clamp()'s: what the encoder reads. */
static int decode_detail9(rpl_win_model *wm, const rpl_coef_model *m, rpl_rc_dec *rd,
                          int32_t *out, uint32_t b, size_t j, unsigned mode, unsigned ng,
                          size_t *bad_entry)
{
    const uint32_t L = wm->len;
    const size_t row = 3 * m->ncoef;
    const rpl_win_basis *basis = &wm->basis[wm->kind[b]];
    const uint32_t q0 = wm->dstart[j], q1 = wm->dstart[j + 1], n = q1 - q0;
    const int8_t *np[NBR_ROWS];
    unsigned ntop = 0;
    for (uint32_t q = q0; q < q1; q++) {
        const uint32_t u = wm->dnbr[q];
        ntop = wm->top[u] > ntop ? wm->top[u] : ntop;
        if (q - q0 < NBR_ROWS)
            np[q - q0] = wm->cv + (size_t)u * 3 * RPL_WIN_MAX;
    }
    unsigned top = 0;
    while (top < ng && rpl_rc_dec_mbit(rd, rpl_win_top_ctx_at(wm, m, b, j, top, ntop, 1), 1))
        top++;
    const unsigned ptop = rpl_win_parent_top(wm, m, j);
    wm->top[j] = (uint8_t)top;
    const uint32_t nk = rpl_win_top_nk(top, L);
    int32_t coef[3][RPL_WIN_MAX];
    uint32_t cm[RPL_WIN_MAX];
    unsigned gt[RPL_WIN_GROUPS]; /* rpl_win_ctx_gterm() of each group coded (g < top) */
    for (unsigned g = 0; g < top; g++)
        gt[g] = rpl_win_ctx_gterm(g, ptop);
    /* the three rows whole, before their k < nk are written (rpl_win_cv_store()'s zeros from
     * nk on): a few stores of a constant size, where a memset per entry of its L - nk bytes
     * was a call (and most coefficients code nothing) */
    memset(wm->cv + 3 * j * RPL_WIN_MAX, 0, 3 * RPL_WIN_MAX);
    if (decode_comp9(wm, rd, b, j, 0, nk, gt, mode, np, n, q0, q1, cm, coef[0],
                     bad_entry) < 0 ||
        decode_comp9(wm, rd, b, j, 1, nk, gt, mode, np, n, q0, q1, cm, coef[1],
                     bad_entry) < 0 ||
        decode_comp9(wm, rd, b, j, 2, nk, gt, mode, np, n, q0, q1, cm, coef[2],
                     bad_entry) < 0)
        return RPL_ERR_FORMAT;
    for (unsigned c = 0; c < 3; c++)
        rpl_win_residual(&wm->kern, basis, coef[c], nk, out + 3 * j + c, row);
#ifdef RPL_WIN_DUMP
    int32_t dw[6 + 3 * RPL_WIN_MAX] = {'C', (int32_t)b, (int32_t)j,
                                       m->parent[j] == RPL_COEF_NO_PARENT ? -1
                                                                          : (int32_t)m->parent[j],
                                       (int32_t)top, (int32_t)nk};
    for (unsigned c = 0; c < 3; c++)
        for (uint32_t k = 0; k < nk; k++)
            dw[6 + c * nk + k] = coef[c][k];
    dump_words(dw, 6 + 3 * nk);
#endif
    return RPL_OK;
}

/* Coefficient j of band b (decode_coef_k()): RPL_OK or RPL_ERR_FORMAT. */
static int decode_coef(rpl_win_model *wm, const rpl_coef_model *m, rpl_rc_dec *rd,
                       int32_t *out, uint32_t b, size_t j, unsigned mode, unsigned ng,
                       size_t *bad_entry)
{
    if (!wm->nbctx)
        return decode_coef_k(wm, m, rd, out, b, j, mode, ng, bad_entry, 0);
    return b ? decode_detail9(wm, m, rd, out, b, j, mode, ng, bad_entry)
             : decode_coef_k(wm, m, rd, out, b, j, mode, ng, bad_entry, 1);
}

int rpl_win_decode_part(rpl_win_model *wm, const rpl_coef_model *m, rpl_rc_dec *rd,
                        rpl_win_store *s, int lok, rpl_win_cursor *cur, size_t budget,
                        size_t *bad_entry)
{
    const unsigned ng = rpl_win_group(wm->len - 1) + 1;
    rpl_win_coded *w = &s->win[s->nwin - 1];
    int32_t *out = s->res + (size_t)w->row * 3 * s->ncoef;
    for (; cur->band < m->nbands; cur->band++, cur->mode_read = 0) {
        const uint32_t b = cur->band;
#ifdef RPL_WIN_DUMP
        if (b == 0 && !cur->mode_read)
            dump_words((const int32_t[]){'W', (int32_t)wm->len}, 2);
#endif
        if (!cur->mode_read) {
            rpl_rc_prob *mc = &wm->mode_ctx[3 * (size_t)b];
            unsigned mode = RPL_COEF_INTRA;
            if (rpl_rc_dec_bit(rd, &mc[0])) {
                mode = RPL_COEF_DELTA;
                if (rpl_rc_dec_bit(rd, &mc[1]))
                    mode = lok && rpl_rc_dec_bit(rd, &mc[2]) ? RPL_COEF_LONG : RPL_COEF_LINEAR;
            }
            wm->mode[b] = w->mode[b] = (uint8_t)mode;
            wm->kind[b] = (uint8_t)(wm->basis_bin
                                        ? rpl_rc_dec_bit(rd, rpl_win_basis_ctx(wm, b, mode))
                                        : rpl_win_mode_kind(mode));
            if (rpl_win_learn_ok(wm, b, m->band_start[b + 1] - m->band_start[b]) &&
                rpl_rc_dec_bit(rd, rpl_win_learn_bin(wm, b))) {
                /* the band's learned basis, completed by the fixed one K names */
                if (decode_learned(wm, rd, b, wm->kind[b]) < 0) {
                    *bad_entry = RPL_WIN_BAD_BASIS;
                    return RPL_ERR_FORMAT;
                }
                wm->kind[b] = RPL_WIN_LEARNED;
            }
            cur->mode_read = 1;
            cur->coef = m->band_start[b];
#ifdef RPL_WIN_DUMP
            dump_words((const int32_t[]){'B', (int32_t)b, wm->mode[b], wm->kind[b]}, 4);
#endif
        }
        for (; cur->coef < m->band_start[b + 1]; cur->coef++) {
            if (!budget)
                return 0;
            budget--;
            if (decode_coef(wm, m, rd, out, b, cur->coef, wm->mode[b], ng, bad_entry) < 0)
                return RPL_ERR_FORMAT;
        }
    }
    return 1;
}

/* Band entries [i0, i1) of frame t of a linear band: prediction q1 + (t + 1)(q1 - q2),
 * clamped, plus residual r. q1, q2: the model's, the frames before the window. */
static void linear_band(size_t i0, size_t i1, const int32_t *r, const int32_t *q1,
                        const int32_t *q2, uint32_t t, int32_t *row)
{
    for (size_t i = i0; i < i1; i++) {
        const int64_t v = q1[i] + (int64_t)(t + 1) * ((int64_t)q1[i] - q2[i]);
        const int32_t p =
            (int32_t)(v > RPL_QUANT_MAX ? RPL_QUANT_MAX : v < -RPL_QUANT_MAX ? -RPL_QUANT_MAX : v);
        row[i] = rpl_win_value(p, r[i]);
    }
}

/* rpl_kernels.win_values: frame_band() of a mode whose prediction is a value per entry (p;
 * NULL: 0, intra), entries [0, n). The C reference. */
void rpl_win_values_c(size_t n, const int32_t *r, const int32_t *p, int32_t *row)
{
    for (size_t i = 0; i < n; i++)
        row[i] = rpl_win_value(p ? p[i] : 0, r[i]);
}

#if RPL_KERNELS_AVX2
/* rpl_win_values_c() on AVX2, eight entries per step, the same integers: p + r in wrapping
 * 32-bit lanes, and where that wrapped (p and r of one sign, the sum of the other) the true
 * sum lies beyond the int32 range on r's side, so beyond the clamp: the lane takes r's
 * extreme; then the clamp to +-2^30 (rpl_win_value()). The tail entries by the reference. */
__attribute__((target("avx2"))) void rpl_win_values_avx2(size_t n, const int32_t *r,
                                                         const int32_t *p, int32_t *row)
{
    const __m256i hi = _mm256_set1_epi32(RPL_QUANT_MAX), lo = _mm256_set1_epi32(-RPL_QUANT_MAX);
    const __m256i top = _mm256_set1_epi32(INT32_MAX);
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        const __m256i rv = _mm256_loadu_si256((const __m256i *)(r + i));
        __m256i v = rv;
        if (p) {
            const __m256i pv = _mm256_loadu_si256((const __m256i *)(p + i));
            v = _mm256_add_epi32(pv, rv);
            const __m256i wrap = _mm256_and_si256(_mm256_xor_si256(pv, v),
                                                  _mm256_xor_si256(rv, v));
            /* r's extreme: INT32_MAX for r >= 0, INT32_MIN for r < 0 */
            const __m256i ext = _mm256_xor_si256(_mm256_srai_epi32(rv, 31), top);
            v = _mm256_castps_si256(_mm256_blendv_ps(_mm256_castsi256_ps(v),
                                                     _mm256_castsi256_ps(ext),
                                                     _mm256_castsi256_ps(wrap)));
        }
        v = _mm256_max_epi32(_mm256_min_epi32(v, hi), lo);
        _mm256_storeu_si256((__m256i *)(row + i), v);
    }
    for (; i < n; i++)
        row[i] = rpl_win_value(p ? p[i] : 0, r[i]);
}
#endif

void rpl_win_frame(const rpl_kernels *k, const rpl_win_store *s, uint32_t w, uint32_t t,
                   const rpl_coef_model *m, int32_t *row)
{
    const rpl_win_coded *x = &s->win[w];
    const size_t n3 = 3 * m->ncoef;
    const int32_t *r = s->res + (size_t)(x->row + t) * n3;
    const int32_t *lt = m->lag ? m->ring + (size_t)(m->t % m->lag) * n3 : NULL;
    const int32_t *q1 = m->prev, *q2 = m->prev2;
    for (uint32_t b = 0; b < m->nbands; b++) {
        const size_t i0 = 3 * m->band_start[b], i1 = 3 * m->band_start[b + 1];
        switch (x->mode[b]) {
        case RPL_COEF_INTRA:
            k->win_values(i1 - i0, r + i0, NULL, row + i0);
            break;
        case RPL_COEF_DELTA:
            k->win_values(i1 - i0, r + i0, q1 + i0, row + i0);
            break;
        case RPL_COEF_LINEAR:
            linear_band(i0, i1, r, q1, q2, t, row);
            break;
        default: /* long-term (a stream with a lag: lt is set) */
            k->win_values(i1 - i0, r + i0, lt ? lt + i0 : NULL, row + i0);
            break;
        }
    }
}
