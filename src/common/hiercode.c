/* The range-coded HIER payload: one walker for both sides (common/hiercode.h). */
#include "common/hiercode.h"

#include <stdlib.h>
#include <string.h>

#include "common/diag.h"

#define NONE UINT32_MAX
#define LEVEL_CTX 4
#define CAND_CTX 16 /* position (0, 1, 2, more) x more candidates left x two neighbours in it */
#define CAND_MAX 64 /* candidates listed at most; the rest are reached by the escape */
#define HC_PASSES 4 /* passes over the non-representatives before the last one */

typedef struct hc_ctx {
    rpl_rc_prob size[LEVEL_CTX][RPL_RC_UINT_CTX];
    rpl_rc_prob rep[LEVEL_CTX][2][3][3];
    rpl_rc_prob cand[LEVEL_CTX][CAND_CTX];
} hc_ctx;

_Static_assert(sizeof(hc_ctx) <= RPL_HIERCODE_CTX_BYTES, "memory model: RPL_HIERCODE_CTX_BYTES");

typedef struct hc_scratch {
    uint32_t *off, *adj; /* CSR adjacency of the level */
    uint32_t *lab;       /* cluster of each vertex (NONE: not known yet) */
    uint8_t *isrep;
    uint8_t *ready;      /* in the current pass */
    uint32_t *count;     /* per cluster: neighbours of the current vertex in it */
    rpl_mem *mem;        /* the arrays' context: the hierarchy's */
} hc_scratch;

static void scratch_free(hc_scratch *s)
{
    rpl_free(s->mem, s->off);
    rpl_free(s->mem, s->adj);
    rpl_free(s->mem, s->lab);
    rpl_free(s->mem, s->isrep);
    rpl_free(s->mem, s->ready);
    rpl_free(s->mem, s->count);
}

/* CSR adjacency of level l (each triangle edge in both directions, repeats kept). */
static int adjacency(const rpl_level *l, hc_scratch *s)
{
    const uint32_t n = l->nverts;
    memset(s->off, 0, sizeof(uint32_t) * ((size_t)n + 1));
    for (size_t c = 0; c < 3 * (size_t)l->ntris; c++)
        s->off[l->tris[c] + 1] += 2;
    for (uint32_t v = 0; v < n; v++)
        s->off[v + 1] += s->off[v];
    uint32_t *fill = rpl_alloc(s->mem, sizeof(uint32_t) * ((size_t)n + 1));
    if (!fill)
        return RPL_ERR_NOMEM;
    memcpy(fill, s->off, sizeof(uint32_t) * ((size_t)n + 1));
    for (uint32_t t = 0; t < l->ntris; t++) {
        const uint32_t *v = l->tris + 3 * (size_t)t;
        for (int k = 0; k < 3; k++) {
            uint32_t a = v[k], b = v[(k + 1) % 3];
            s->adj[fill[a]++] = b;
            s->adj[fill[b]++] = a;
        }
    }
    rpl_free(s->mem, fill);
    return RPL_OK;
}

static int bad(rpl_diag *diag, uint32_t level, int64_t vertex, const char *what, uint64_t v)
{
    rpl_place at = RPL_NOWHERE;
    at.vertex = vertex;
    return rpl_fail(diag, RPL_ERR_FORMAT, at, "HIER: level %u vertex %lld: %s (%llu)", level,
                    (long long)vertex, what, (unsigned long long)v);
}

/* The cluster of non-representative x: among the clusters of its known neighbours, or the
 * escape. */
static int code_cluster(const rpl_rc_io *io, const rpl_level *sf, uint32_t k, uint32_t x,
                        uint32_t nc, unsigned bits, rpl_rc_prob ctx[CAND_CTX], uint32_t *cand,
                        uint32_t *cnt, hc_scratch *s, rpl_diag *diag)
{
    uint32_t n = 0;
    for (uint32_t e = s->off[x]; e < s->off[x + 1]; e++) {
        uint32_t c = s->lab[s->adj[e]];
        if (c != NONE && s->count[c]++ == 0 && n < CAND_MAX)
            cand[n++] = c;
    }
    for (uint32_t i = 0; i < n; i++)
        cnt[i] = s->count[cand[i]];
    for (uint32_t e = s->off[x]; e < s->off[x + 1]; e++) /* reset for the next vertex */
        if (s->lab[s->adj[e]] != NONE)
            s->count[s->lab[s->adj[e]]] = 0;
    for (uint32_t i = 1; i < n; i++) { /* most neighbours first, then the smaller */
        uint32_t c = cand[i], m = cnt[i], j = i;
        while (j > 0 && (cnt[j - 1] < m || (cnt[j - 1] == m && cand[j - 1] > c))) {
            cand[j] = cand[j - 1];
            cnt[j] = cnt[j - 1];
            j--;
        }
        cand[j] = c;
        cnt[j] = m;
    }
    const uint32_t want = sf ? sf->parent[x] : 0;
    uint32_t pick = NONE;
    for (uint32_t i = 0; i < n && pick == NONE; i++)
        if (io->bit(io->self, &ctx[(i < 3 ? i : 3) * 4 + (n - i > 1 ? 2 : 0) + (cnt[i] > 1)],
                    cand[i] == want))
            pick = cand[i];
    if (pick == NONE) { /* the escape: a cluster that is not a candidate */
        pick = io->bypass(io->self, want, bits);
        int listed = 0;
        for (uint32_t i = 0; i < n; i++)
            listed |= cand[i] == pick;
        if (pick >= nc || listed)
            return bad(diag, k - 1, x, "a cluster out of range or already refused", pick);
    }
    s->lab[x] = pick;
    return RPL_OK;
}

static int code_step(const rpl_rc_io *io, const rpl_hierarchy *src, rpl_hierarchy *h,
                     uint32_t k, hc_ctx *cx, hc_scratch *s, rpl_hier_level_check check,
                     void *user, rpl_diag *diag)
{
    const rpl_level *f = &h->levels[k - 1];
    const uint32_t nf = f->nverts, lc = k - 1 < LEVEL_CTX ? k - 1 : LEVEL_CTX - 1;
    const rpl_level *sf = src ? &src->levels[k - 1] : NULL, *sc = src ? &src->levels[k] : NULL;
    uint32_t nc = src ? sc->nverts : 0;
    nc = rpl_rc_io_uint(io, cx->size[lc], nf - 1 - nc); /* coded as nf - 1 - nc */
    if (nc >= nf)
        return bad(diag, k, -1, "a level size below 1", nc);
    nc = nf - 1 - nc;
    if (check) /* the level's size is known, nothing is allocated for it yet */
        RPL_TRY(check(user, k, nc, f->ntris, diag));
    RPL_TRY(adjacency(f, s));
    /* representatives */
    uint32_t reps = 0;
    for (uint32_t x = 0; x < nf; x++) {
        unsigned nr = 0, nn = 0;
        for (uint32_t e = s->off[x]; e < s->off[x + 1]; e++) {
            uint32_t y = s->adj[e];
            if (y < x) {
                nr += s->isrep[y];
                nn += !s->isrep[y];
            }
        }
        unsigned want = src ? sc->rep[sf->parent[x]] == x : 0;
        unsigned isolated = s->off[x] == s->off[x + 1];
        s->isrep[x] = (uint8_t)io->bit(io->self,
                                       &cx->rep[lc][isolated][nr < 2 ? nr : 2][nn < 2 ? nn : 2],
                                       want);
        s->lab[x] = s->isrep[x] ? reps++ : NONE;
        if (reps > nc)
            return bad(diag, k - 1, x, "more representatives than the level's size", nc);
    }
    if (io->error(io->self))
        return RPL_ERR_TRUNCATED;
    if (reps != nc)
        return bad(diag, k - 1, -1, "fewer representatives than the level's size", reps);
    /* clusters of the others, in passes: a pass takes, in vertex order, the vertices with a
     * neighbour whose cluster was known when the pass began, so that a member is coded after
     * the member that links it to its representative; the last pass takes the rest */
    const unsigned bits = rpl_rc_bits_for(nc);
    uint32_t cand[CAND_MAX], cnt[CAND_MAX];
    for (uint32_t pass = 0; pass <= HC_PASSES && !io->error(io->self); pass++) {
        for (uint32_t x = 0; x < nf; x++) /* mark the pass's vertices (known at its start) */
            if (s->lab[x] == NONE) {
                s->ready[x] = pass == HC_PASSES;
                for (uint32_t e = s->off[x]; e < s->off[x + 1] && !s->ready[x]; e++)
                    s->ready[x] = s->lab[s->adj[e]] != NONE;
            }
        /* the coder's error is sticky and changes only as it codes: tested after each
         * vertex coded, not at every vertex (the same vertices coded) */
        for (uint32_t x = 0; x < nf; x++) {
            if (s->lab[x] != NONE || !s->ready[x])
                continue;
            RPL_TRY(code_cluster(io, sf, k, x, nc, bits, cx->cand[lc], cand, cnt, s, diag));
            if (io->error(io->self))
                break;
        }
    }
    if (io->error(io->self))
        return RPL_ERR_TRUNCATED;
    return rpl_hierarchy_push_level(h, s->lab, s->isrep, diag);
}

int rpl_hiercode(const rpl_rc_io *io, const rpl_hierarchy *src, uint32_t nlevels,
                 rpl_hierarchy *h, rpl_hier_level_check check, void *user, rpl_diag *diag)
{
    if (!io || !h || h->nlevels != 1 || (io->encoding && (!src || src->nlevels != nlevels)))
        return RPL_ERR_INVALID_ARG;
    if (!io->encoding)
        src = NULL;
    if (src && src->levels[0].nverts != h->levels[0].nverts)
        return RPL_ERR_INVALID_ARG;
    const uint32_t n0 = h->levels[0].nverts;
    const size_t na = 6 * (size_t)h->levels[0].ntris + 1; /* level 0 has the most triangles */
    hc_scratch s;
    s.mem = h->mem;
    s.off = rpl_alloc(s.mem, sizeof(uint32_t) * ((size_t)n0 + 1));
    s.adj = rpl_alloc(s.mem, sizeof(uint32_t) * na);
    s.lab = rpl_alloc(s.mem, sizeof(uint32_t) * (n0 ? n0 : 1));
    s.isrep = rpl_alloc(s.mem, n0 ? n0 : 1);
    s.ready = rpl_alloc(s.mem, n0 ? n0 : 1);
    s.count = rpl_calloc(s.mem, n0 ? n0 : 1, sizeof(uint32_t));
    hc_ctx *cx = rpl_alloc(s.mem, sizeof *cx);
    int st = RPL_ERR_NOMEM;
    if (!s.off || !s.adj || !s.lab || !s.isrep || !s.ready || !s.count || !cx)
        goto done;
    rpl_rc_prob_init_array((rpl_rc_prob *)cx, sizeof *cx / sizeof(rpl_rc_prob));
    st = RPL_OK;
    for (uint32_t k = 1; k < nlevels && st >= 0; k++) {
        if (src) { /* canonical: the i-th representative is cluster i */
            const rpl_level *sf = &src->levels[k - 1], *sc = &src->levels[k];
            if (sf->nverts != h->levels[k - 1].nverts || !sf->parent || !sc->rep) {
                st = RPL_ERR_INVALID_ARG;
                break;
            }
        }
        st = code_step(io, src, h, k, cx, &s, check, user, diag);
    }
done:
    scratch_free(&s);
    rpl_free(s.mem, cx);
    return st;
}
