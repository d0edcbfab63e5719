/* The coded MESH payload, section 3: the input's triangle order (common/meshcode_internal.h). */
#include "common/meshcode_internal.h"

#include <stdlib.h>
#include <string.h>

/* ---- 3. triangle order ---------------------------------------------------------------- */

typedef struct order_lists {
    uint32_t *head, *next, *prev; /* per vertex: its corners not placed yet */
    uint32_t *count;
    uint32_t *stamp; /* per vertex: 1 + the triangle it was last a candidate for */
    uint8_t *inrec;  /* per vertex: 1 while it is in the recent list */
} order_lists;

static void order_remove(order_lists *o, const uint32_t *lt, uint32_t c)
{
    uint32_t v = lt[c];
    if (o->prev[c] != NONE)
        o->next[o->prev[c]] = o->next[c];
    else
        o->head[v] = o->next[c];
    if (o->next[c] != NONE)
        o->prev[o->next[c]] = o->prev[c];
    o->count[v]--;
}

/* Rotation k of traversal triangle t in label space. */
static void rotated(const uint32_t *lt, uint32_t c, uint32_t out[3])
{
    static const uint8_t next[3] = {1, 2, 0}, prev[3] = {2, 0, 1};
    const uint32_t *t = lt + (c - c % 3);
    out[0] = lt[c];
    out[1] = t[next[c % 3]];
    out[2] = t[prev[c % 3]];
}

_Static_assert(ORDER_RECENT <= 32, "a bit of mc_code_order()'s live per recent entry");

/* The lowest set bit of m != 0. */
static inline unsigned lowest_bit(uint32_t m)
{
#if defined(__GNUC__) || defined(__clang__)
    return (unsigned)__builtin_ctz(m);
#else
    unsigned k = 0;
    while (!(m >> k & 1))
        k++;
    return k;
#endif
}

/* A directed edge a -> b as one key. */
static inline uint64_t dir_edge(uint32_t a, uint32_t b)
{
    return (uint64_t)a << 32 | b;
}

/* The previous triangle's edges reversed (the directed edges a neighbour of it has), for
 * order_key(). */
static void reversed_edges(const uint32_t *P, uint64_t e[3])
{
    e[0] = dir_edge(P[1], P[0]);
    e[1] = dir_edge(P[2], P[1]);
    e[2] = dir_edge(P[0], P[2]);
}

/* 0 when triangle r (its three corners in any rotation: the same directed edges) shares an
 * edge with P, reversed (a neighbour), else 1; pe is reversed_edges(P), NULL without a
 * previous triangle. */
static unsigned order_key(const uint32_t *r, const uint64_t *pe)
{
    if (!pe)
        return 1;
    const uint64_t a = dir_edge(r[0], r[1]), b = dir_edge(r[1], r[2]), c = dir_edge(r[2], r[0]);
    for (int k = 0; k < 3; k++)
        if (a == pe[k] || b == pe[k] || c == pe[k])
            return 0;
    return 1;
}

int mc_code_order(mc_state *s, const uint32_t *lt)
{
    const rpl_rc_io *io = s->io;
    mc_ctx *cx = s->cx;
    const uint32_t V = s->hd->nverts, T = s->hd->ntris;
    const size_t nc = 3 * (size_t)T;
    order_lists o;
    o.head = rpl_alloc(s->mem, sizeof(uint32_t) * (V ? V : 1));
    o.count = rpl_calloc(s->mem, V ? V : 1, sizeof(uint32_t));
    o.stamp = rpl_calloc(s->mem, V ? V : 1, sizeof(uint32_t));
    o.inrec = rpl_calloc(s->mem, V ? V : 1, 1);
    o.next = rpl_alloc(s->mem, sizeof(uint32_t) * (nc ? nc : 1));
    o.prev = rpl_alloc(s->mem, sizeof(uint32_t) * (nc ? nc : 1));
    uint32_t *t2i = rpl_alloc(s->mem, sizeof(uint32_t) * (T ? T : 1)); /* encoding: input triangle -> corner */
    uint8_t *placed = rpl_calloc(s->mem, T ? T : 1, 1);
    int st = RPL_ERR_NOMEM;
    if (!o.head || !o.count || !o.stamp || !o.inrec || !o.next || !o.prev || !t2i || !placed)
        goto done;
    memset(o.head, 0xff, sizeof(uint32_t) * (V ? V : 1));
    for (size_t c = nc; c-- > 0;) { /* lists in increasing corner order */
        uint32_t v = lt[c];
        o.next[c] = o.head[v];
        o.prev[c] = NONE;
        if (o.head[v] != NONE)
            o.prev[o.head[v]] = (uint32_t)c;
        o.head[v] = (uint32_t)c;
        o.count[v]++;
    }
    if (s->src) /* input triangle i: the traversal corner that is its corner 0 */
        for (uint32_t t = 0; t < T; t++) {
            uint32_t k = s->tsrc[t] % 3;
            t2i[s->tsrc[t] / 3] = 3 * t + (3 - k) % 3;
        }
    /* recent first corners, most recent first; bit k of live: recent[k] has triangles left
     * (a count changes only for the corners of the triangle placed, which then move to the
     * front with their new bit), so the candidates skip the others without reading them */
    uint32_t recent[ORDER_RECENT], nrec = 0, minl = 0, maxseen = 0, live = 0;
    const uint32_t *P = NULL;
    for (uint32_t i = 0; i < T; i++) {
        if (io_failed(s)) {
            st = RPL_ERR_TRUNCATED;
            goto done;
        }
        const uint32_t want = s->src ? t2i[i] : 0; /* the corner that starts triangle i */
        uint32_t v0 = s->src ? lt[want] : 0;
        /* candidates for the first corner */
        uint32_t cand[ORDER_CANDS], n = 0;
        while (minl < V && !o.count[minl])
            minl++;
        /* the pool: the previous triangle's corners, the lowest vertex with triangles left,
         * the one after P's first, the one after the highest seen, then the recent ones */
        uint32_t pool[3 + 3], np = 0;
        if (P) {
            pool[np++] = P[0];
            pool[np++] = P[2];
            pool[np++] = P[1];
        }
        pool[np++] = minl;
        if (P)
            pool[np++] = P[0] + 1;
        pool[np++] = maxseen + 1;
        for (uint32_t k = 0; k < np; k++) { /* n < np <= 6 < ORDER_CANDS */
            uint32_t v = pool[k];
            if (v >= V || !o.count[v] || o.stamp[v] == i + 1)
                continue;
            o.stamp[v] = i + 1; /* listed for triangle i */
            cand[n++] = v;
        }
        for (uint32_t m = live; m && n < ORDER_CANDS; m &= m - 1) { /* recent: all below V */
            uint32_t v = recent[lowest_bit(m)];
            if (o.stamp[v] == i + 1)
                continue;
            o.stamp[v] = i + 1;
            cand[n++] = v;
        }
        uint32_t idx = NONE;
        for (uint32_t k = 0; s->src && k < n; k++)
            if (cand[k] == v0)
                idx = k;
        if (n && io->bit(io->self, &cx->ord_hit[P != NULL], idx != NONE)) {
            v0 = cand[rpl_rc_io_index(io, cx->ord_cand, ORDER_CANDS, n, idx)];
        } else {
            int64_t ref = P ? P[0] : 0;
            int64_t d = rpl_rc_io_sint(io, &cx->ord_esc, (int64_t)v0 - ref);
            if (d == INT64_MIN || ref + d < 0 || ref + d >= V || !o.count[ref + d]) {
                st = bad(s, "order: triangle %llu: vertex %llu has no triangle left", i,
                         (uint64_t)(ref + d));
                goto done;
            }
            v0 = (uint32_t)(ref + d);
        }
        /* which of v0's triangles: the first ORDER_OPTS of its list, neighbours of the
         * previous triangle first (a stable sort), then an escape when there are more */
        uint32_t opt[ORDER_OPTS + 1], key[ORDER_OPTS], no = 0;
        uint64_t pe[3];
        if (P)
            reversed_edges(P, pe);
        for (uint32_t c = o.head[v0]; c != NONE && no < ORDER_OPTS; c = o.next[c]) {
            uint32_t kk = order_key(lt + (c - c % 3), P ? pe : NULL), m = no++;
            while (m > 0 && key[m - 1] > kk) {
                opt[m] = opt[m - 1];
                key[m] = key[m - 1];
                m--;
            }
            opt[m] = c;
            key[m] = kk;
        }
        const int escape = o.count[v0] > ORDER_OPTS;
        uint32_t nopt = no + (uint32_t)escape, pick = escape ? no : 0;
        for (uint32_t k = 0; s->src && k < no; k++)
            if (opt[k] == want)
                pick = k;
        pick = rpl_rc_io_index(io, cx->ord_opt[clampu(nopt, 4) - 1], ORDER_OPTS, nopt, pick);
        uint32_t c = pick < no ? opt[pick] : NONE;
        if (c == NONE) { /* the triangle's traversal index and rotation */
            uint32_t tt = io->bypass(io->self, want / 3, rpl_rc_bits_for(T));
            uint32_t k = io->bit(io->self, &cx->ord_rot[0], want % 3 != 0);
            if (k)
                k += io->bit(io->self, &cx->ord_rot[1], want % 3 == 2);
            if (tt >= T || placed[tt] || lt[3 * tt + k] != v0) {
                st = bad(s, "order: triangle %llu: escape to traversal triangle %llu", i, tt);
                goto done;
            }
            c = 3 * tt + k;
        }
        const uint32_t tt = c / 3;
        placed[tt] = 1;
        for (uint32_t k = 0; k < 3; k++) {
            order_remove(&o, lt, 3 * tt + k);
            s->ocorner[3 * (size_t)i + k] = 3 * tt + (c % 3 + k) % 3;
        }
        uint32_t *out = s->otris + 3 * (size_t)i;
        rotated(lt, c, out);
        P = out;
        for (int k = 2; k >= 0; k--) { /* recent corners: move to front */
            uint32_t v = out[k], m = 0;
            if (o.inrec[v]) /* searched only when it is there */
                while (recent[m] != v)
                    m++;
            else
                m = nrec;
            if (m == nrec && nrec < ORDER_RECENT)
                nrec++;
            if (m == nrec) { /* v is new and the list full: its last vertex drops out */
                m = nrec - 1;
                o.inrec[recent[m]] = 0;
            }
            o.inrec[v] = 1;
            memmove(recent + 1, recent, sizeof *recent * m);
            recent[0] = v;
            /* the bits below m move up with their entries, m's (v's old slot, the dropped
             * vertex's or an empty one) goes, v's is its count's */
            const uint64_t below = ((uint64_t)1 << m) - 1;
            live = (uint32_t)((live & ~((below << 1) | 1)) | (live & below) << 1 |
                              (o.count[v] != 0));
            if (v > maxseen)
                maxseen = v;
        }
    }
    st = RPL_OK;
done:
    rpl_free(s->mem, o.head);
    rpl_free(s->mem, o.count);
    rpl_free(s->mem, o.stamp);
    rpl_free(s->mem, o.inrec);
    rpl_free(s->mem, o.next);
    rpl_free(s->mem, o.prev);
    rpl_free(s->mem, t2i);
    rpl_free(s->mem, placed);
    return st;
}

