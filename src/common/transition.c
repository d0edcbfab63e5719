/* Hierarchy transitions: one walker for both sides (common/transition.h has the format). */
#include "common/transition.h"

#include <stdlib.h>
#include <string.h>

#include "common/diag.h"
#include "common/rangedec.h"

#define NONE UINT32_MAX
#define LEVEL_CTX 4 /* levels 0, 1, 2 and the rest have their own contexts */
#define CAND_CTX 8  /* candidate bins: positions 0..6 and the rest */

typedef struct tr_ctx {
    rpl_rc_prob unchanged[LEVEL_CTX];
    rpl_rc_prob nremove[33], gap_remove[33], gap_add[33];
    rpl_rc_prob changed[LEVEL_CTX][2];
    rpl_rc_prob cand[LEVEL_CTX][CAND_CTX];
} tr_ctx;

_Static_assert(sizeof(tr_ctx) <= RPL_TRANSITION_CTX_BYTES, "memory model: RPL_TRANSITION_CTX_BYTES");

static int cmp_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return (x > y) - (x < y);
}

static unsigned bit_length(uint32_t v)
{
    unsigned n = 0;
    while (v) {
        n++;
        v >>= 1;
    }
    return n;
}

/* Per-level scratch, sized once for level 0 (the largest). */
typedef struct tr_scratch {
    rpl_mem *mem;
    uint32_t *newpos;  /* nv0: vid -> new level-k index, NONE elsewhere */
    uint32_t *oldpos;  /* nv0: vid -> old level-k index, NONE elsewhere */
    uint32_t *cand_c;  /* n: C, then the non-kept list */
    uint32_t *lab;     /* n: decided clusters (new level-k index of the representative) */
    uint32_t *pred;    /* n: predicted clusters */
    uint32_t *reps;    /* n: the representatives in order (escape ranks) */
    uint8_t *isrep;    /* n */
    uint32_t *off;     /* n + 1: CSR adjacency of the new level k */
    uint32_t *adj;     /* 6 * ntris */
    uint32_t *cnt;     /* n */
} tr_scratch;

static void scratch_free(tr_scratch *s)
{
    rpl_free(s->mem, s->newpos);
    rpl_free(s->mem, s->oldpos);
    rpl_free(s->mem, s->cand_c);
    rpl_free(s->mem, s->lab);
    rpl_free(s->mem, s->pred);
    rpl_free(s->mem, s->reps);
    rpl_free(s->mem, s->isrep);
    rpl_free(s->mem, s->off);
    rpl_free(s->mem, s->adj);
    rpl_free(s->mem, s->cnt);
}

/* CSR neighbour lists of level l (duplicates allowed: an edge shared by two triangles lists
 * its ends twice, which the candidate collection removes). */
static void build_adjacency(const rpl_level *l, tr_scratch *s)
{
    const uint32_t n = l->nverts;
    memset(s->cnt, 0, sizeof(uint32_t) * n);
    for (size_t t = 0; t < 3 * (size_t)l->ntris; t++)
        s->cnt[l->tris[t]] += 2;
    s->off[0] = 0;
    for (uint32_t v = 0; v < n; v++)
        s->off[v + 1] = s->off[v] + s->cnt[v];
    memcpy(s->cnt, s->off, sizeof(uint32_t) * n);
    for (size_t t = 0; t < l->ntris; t++) {
        const uint32_t *tr = l->tris + 3 * t;
        for (int i = 0; i < 3; i++) {
            uint32_t a = tr[i], b = tr[(i + 1) % 3], c = tr[(i + 2) % 3];
            s->adj[s->cnt[a]++] = b;
            s->adj[s->cnt[a]++] = c;
        }
    }
}

/* The level-(k+1) cluster of level-k vertex x of h, as the level-k index of its
 * representative. */
static uint32_t target_label(const rpl_hierarchy *h, uint32_t k, uint32_t x)
{
    return h->levels[k + 1].rep[h->levels[k].parent[x]];
}

static int fail_at(rpl_diag *diag, uint32_t k, int64_t x, const char *what)
{
    rpl_place at = RPL_NOWHERE;
    at.vertex = x;
    if (x >= 0)
        return rpl_fail(diag, RPL_ERR_FORMAT, at, "transition: level %u, vertex %lld: %s", k,
                        (long long)x, what);
    return rpl_fail(diag, RPL_ERR_FORMAT, at, "transition: level %u: %s", k, what);
}

/* Codes level k: the new level k is out->levels[k]. */
static int code_level(const rpl_hierarchy *from, const rpl_hierarchy *to,
                      const rpl_tr_coder *io, tr_ctx *cx, tr_scratch *s, rpl_hierarchy *out,
                      uint32_t k, rpl_diag *diag)
{
    const rpl_level *nl = &out->levels[k], *ol = &from->levels[k], *ol1 = &from->levels[k + 1];
    const uint32_t n = nl->nverts, n1 = ol1->nverts;
    const unsigned lc = k < LEVEL_CTX ? k : LEVEL_CTX - 1;
    for (uint32_t x = 0; x < n; x++)
        s->newpos[nl->vid[x]] = x;
    for (uint32_t x = 0; x < ol->nverts; x++)
        s->oldpos[ol->vid[x]] = x;

    /* the candidates C: old representatives still on level k */
    uint32_t nc = 0;
    for (uint32_t j = 0; j < n1; j++) {
        uint32_t p = s->newpos[ol1->vid[j]];
        if (p != NONE)
            s->cand_c[nc++] = p;
    }
    memset(s->isrep, 0, n);
    for (uint32_t i = 0; i < nc; i++)
        s->isrep[s->cand_c[i]] = 1;
    /* the prediction (representatives not final yet: recomputed below) */
    for (uint32_t x = 0; x < n; x++) {
        uint32_t o = s->oldpos[nl->vid[x]], p = NONE;
        if (o != NONE)
            p = s->newpos[ol1->vid[ol->parent[o]]];
        s->pred[x] = p;
    }

    /* 1. unchanged: every old representative kept, and every vertex in its predicted cluster */
    unsigned same = 0;
    if (to) {
        same = nc == n1;
        for (uint32_t x = 0; same && x < n; x++) {
            uint32_t t = target_label(to, k, x);
            same = t == x ? s->isrep[x] : s->pred[x] == t && !s->isrep[x];
        }
    }
    same = io->bit(io->self, &cx->unchanged[lc], same);
    if (same) {
        if (nc != n1)
            return fail_at(diag, k, -1, "unchanged, but representatives left the level");
        for (uint32_t x = 0; x < n; x++) {
            if (s->isrep[x])
                s->lab[x] = x;
            else if (s->pred[x] == NONE)
                return fail_at(diag, k, x, "unchanged, but no predicted cluster");
            else
                s->lab[x] = s->pred[x];
        }
    } else {
        /* 2. removals among C, then additions among the rest */
        uint32_t m = 0;
        if (to)
            for (uint32_t i = 0; i < nc; i++)
                m += target_label(to, k, s->cand_c[i]) != s->cand_c[i];
        m = rpl_rc_io_uint(io, cx->nremove, m);
        if (m == NONE || m > nc)
            return fail_at(diag, k, -1, "more removals than representatives");
        int64_t prev = -1;
        for (uint32_t r = 0; r < m; r++) {
            uint32_t p = (uint32_t)(prev + 1);
            if (to)
                while (target_label(to, k, s->cand_c[p]) == s->cand_c[p])
                    p++;
            uint32_t gap = rpl_rc_io_uint(io, cx->gap_remove, p - (uint32_t)(prev + 1));
            if (gap == NONE || (uint64_t)prev + 1 + gap >= nc)
                return fail_at(diag, k, -1, "a removal past the representatives");
            prev += 1 + (int64_t)gap;
            s->isrep[s->cand_c[prev]] = 0;
        }
        const uint32_t kept = nc - m, add = n1 - kept;
        uint32_t nfree = 0;
        for (uint32_t x = 0; x < n; x++)
            if (!s->isrep[x])
                s->cand_c[nfree++] = x;
        if (add > nfree)
            return fail_at(diag, k, -1, "more representatives than vertices");
        prev = -1;
        for (uint32_t r = 0; r < add; r++) {
            uint32_t p = (uint32_t)(prev + 1);
            if (to)
                while (p < nfree && target_label(to, k, s->cand_c[p]) != s->cand_c[p])
                    p++;
            uint32_t gap = rpl_rc_io_uint(io, cx->gap_add, p - (uint32_t)(prev + 1));
            if (gap == NONE || (uint64_t)prev + 1 + gap >= nfree)
                return fail_at(diag, k, -1, "an added representative past the vertices");
            prev += 1 + (int64_t)gap;
            s->isrep[s->cand_c[prev]] = 1;
        }
        /* predictions only to clusters that still exist */
        uint32_t nr = 0;
        for (uint32_t x = 0; x < n; x++) {
            if (s->isrep[x])
                s->reps[nr++] = x;
            if (s->pred[x] != NONE && !s->isrep[s->pred[x]])
                s->pred[x] = NONE;
        }
        const unsigned rank_bits = bit_length(n1 - 1) ? bit_length(n1 - 1) : 1;

        /* 3. the clusters */
        build_adjacency(nl, s);
        for (uint32_t x = 0; x < n; x++) {
            if (s->isrep[x]) {
                s->lab[x] = x;
                continue;
            }
            const uint32_t pr = s->pred[x];
            const uint32_t t = to ? target_label(to, k, x) : NONE;
            unsigned changed = 1;
            if (pr != NONE) {
                unsigned border = 0;
                for (uint32_t e = s->off[x]; e < s->off[x + 1] && !border; e++) {
                    uint32_t y = s->adj[e];
                    border = (s->isrep[y] ? y : s->pred[y]) != pr;
                }
                changed = io->bit(io->self, &cx->changed[lc][border], t != pr);
            }
            if (!changed) {
                s->lab[x] = pr;
                continue;
            }
            /* candidates: distinct neighbour clusters other than pr, increasing (sorted
             * with qsort: a hostile mesh may give one vertex any valence) */
            uint32_t *cand = s->cnt, ncand = 0;
            for (uint32_t e = s->off[x]; e < s->off[x + 1]; e++) {
                uint32_t y = s->adj[e];
                uint32_t c = s->isrep[y] ? y : y < x ? s->lab[y] : s->pred[y];
                if (c != NONE && c != pr)
                    cand[ncand++] = c;
            }
            qsort(cand, ncand, sizeof *cand, cmp_u32);
            uint32_t nd = 0;
            for (uint32_t i = 0; i < ncand; i++)
                if (!nd || cand[nd - 1] != cand[i])
                    cand[nd++] = cand[i];
            ncand = nd;
            uint32_t chosen = NONE;
            for (uint32_t i = 0; i < ncand; i++) {
                rpl_rc_prob *c = &cx->cand[lc][i < CAND_CTX ? i : CAND_CTX - 1];
                if (io->bit(io->self, c, t == cand[i])) {
                    chosen = cand[i];
                    break;
                }
            }
            if (chosen == NONE) { /* escape: the rank among the representatives */
                uint32_t rank = 0;
                if (to) {
                    uint32_t lo = 0, hi = nr;
                    while (lo < hi) {
                        uint32_t mid = lo + (hi - lo) / 2;
                        if (s->reps[mid] < t)
                            lo = mid + 1;
                        else
                            hi = mid;
                    }
                    rank = lo;
                }
                rank = io->bypass(io->self, rank, rank_bits);
                if (rank >= nr)
                    return fail_at(diag, k, x, "cluster rank out of range");
                chosen = s->reps[rank];
            }
            s->lab[x] = chosen;
        }
    }
    for (uint32_t x = 0; x < n; x++)
        s->newpos[nl->vid[x]] = NONE;
    for (uint32_t x = 0; x < ol->nverts; x++)
        s->oldpos[ol->vid[x]] = NONE;
    return rpl_hierarchy_push_level(out, s->lab, s->isrep, diag);
}

int rpl_transition_code(const rpl_hierarchy *from, const rpl_hierarchy *to,
                        const rpl_tr_coder *io, rpl_hierarchy *out, rpl_mem *mem,
                        rpl_diag *diag)
{
    if (!from || !io || !out || !from->nlevels)
        return RPL_ERR_INVALID_ARG;
    memset(out, 0, sizeof *out);
    if (to) {
        if (to->nlevels != from->nlevels)
            return RPL_ERR_INVALID_ARG;
        for (uint32_t k = 0; k < from->nlevels; k++)
            if (to->levels[k].nverts != from->levels[k].nverts)
                return RPL_ERR_INVALID_ARG;
    }
    const rpl_level *l0 = &from->levels[0];
    const uint32_t nv0 = l0->nverts;
    tr_scratch s;
    memset(&s, 0, sizeof s);
    s.mem = mem;
    tr_ctx *cx = rpl_alloc(mem, sizeof *cx);
    int st = RPL_ERR_NOMEM;
    s.newpos = rpl_alloc(mem, sizeof(uint32_t) * (nv0 ? nv0 : 1));
    s.oldpos = rpl_alloc(mem, sizeof(uint32_t) * (nv0 ? nv0 : 1));
    s.cand_c = rpl_alloc(mem, sizeof(uint32_t) * (nv0 ? nv0 : 1));
    s.lab = rpl_alloc(mem, sizeof(uint32_t) * (nv0 ? nv0 : 1));
    s.pred = rpl_alloc(mem, sizeof(uint32_t) * (nv0 ? nv0 : 1));
    s.reps = rpl_alloc(mem, sizeof(uint32_t) * (nv0 ? nv0 : 1));
    s.isrep = rpl_alloc(mem, nv0 ? nv0 : 1);
    s.off = rpl_alloc(mem, sizeof(uint32_t) * ((size_t)nv0 + 1));
    s.adj = rpl_alloc(mem, sizeof(uint32_t) * (6 * (size_t)l0->ntris + 1));
    /* cnt doubles as the candidate list: at most the largest row (2 per triangle corner) */
    const size_t ncnt = nv0 > 2 * (size_t)l0->ntris ? nv0 : 2 * (size_t)l0->ntris;
    s.cnt = rpl_alloc(mem, sizeof(uint32_t) * (ncnt + 1));
    if (!cx || !s.newpos || !s.oldpos || !s.cand_c || !s.lab || !s.pred || !s.reps ||
        !s.isrep || !s.off || !s.adj || !s.cnt)
        goto done;
    for (uint32_t v = 0; v < nv0; v++)
        s.newpos[v] = s.oldpos[v] = NONE;
    memset(cx, 0, sizeof *cx);
    rpl_rc_prob_init_array(&cx->unchanged[0], sizeof *cx / sizeof(rpl_rc_prob));
    if ((st = rpl_hierarchy_init(out, mem, l0->tris, l0->ntris, nv0)) < 0)
        goto done;
    for (uint32_t k = 0; k + 1 < from->nlevels; k++)
        if ((st = code_level(from, to, io, cx, &s, out, k, diag)) < 0)
            goto done;
    for (uint32_t k = 1; k < from->nlevels; k++)
        if (out->levels[k].nverts != from->levels[k].nverts) {
            st = fail_at(diag, k, -1, "the level changed size");
            goto done;
        }
    if (to && !rpl_hierarchy_equal(out, to)) {
        st = rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                      "transition: the coded hierarchy differs from the target");
        goto done;
    }
    st = RPL_OK;
done:
    if (st < 0)
        rpl_hierarchy_free(out);
    scratch_free(&s);
    rpl_free(mem, cx);
    return st;
}

int rpl_transition_decode(const rpl_hierarchy *from, const uint8_t *buf, size_t size,
                          rpl_hierarchy *out, rpl_mem *mem, rpl_diag *diag)
{
    if (!from || !out || (!buf && size))
        return RPL_ERR_INVALID_ARG;
    rpl_rc_dec rd;
    rpl_rc_dec_init(&rd, buf, size);
    rpl_tr_coder io = rpl_rc_io_decoder(&rd);
    int st = rpl_transition_code(from, NULL, &io, out, mem, diag);
    if (st == RPL_ERR_NOMEM)
        return st;
    /* a stream that ran out explains a bad symbol better than the symbol itself */
    int rst = rpl_rc_dec_error(&rd) ? rpl_rc_dec_error(&rd) : st < 0 ? st : rpl_rc_dec_end(&rd);
    if (rst < 0 && (st >= 0 || rpl_rc_dec_error(&rd))) {
        if (st >= 0)
            rpl_hierarchy_free(out);
        rpl_place at = RPL_NOWHERE;
        at.byte = (int64_t)rpl_rc_dec_consumed(&rd);
        return rpl_fail(diag, rst, at, "transition: byte %lld: %s", (long long)at.byte,
                        rpl_strerror(rst));
    }
    return st;
}
