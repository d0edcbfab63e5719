/* The range-coded MESH payload: one walker for both sides (common/meshcode.h). */
#include "common/meshcode.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/diag.h"
#include "common/meshtrav.h"

#define NONE UINT32_MAX
#define FAN_CTX 9       /* triangles around a vertex: 0 .. 7 and more */
#define SYM_CTX 4       /* the previous gate symbol: C, L, R, S */
#define LABEL_RECENT 32 /* labelled vertices whose neighbours are label candidates */
#define LABEL_CANDS 64  /* at most this many label candidates ... */
#define LABEL_SCAN 1024  /* ... from at most this many neighbour entries */
#define ORDER_RECENT 32 /* recent first corners of the order section */
#define ORDER_CANDS 16  /* first-corner candidates */
#define ORDER_OPTS 16   /* triangles of a vertex offered before an escape */
#define UV_MRU 4        /* texture coordinates remembered per vertex */
#define UV_RAW 15u      /* the value mode of float bits (0 .. 9: decimal digits) */

typedef struct mc_ctx {
    rpl_rc_prob ndeg[RPL_RC_UINT_CTX];
    rpl_rc_prob border[2][4];
    rpl_rc_prob sym[SYM_CTX][FAN_CTX][FAN_CTX][3]; /* exists, is L, is R */
    rpl_rc_prob split_found, split_dir, split_dist[RPL_RC_UINT_CTX];
    rpl_rc_prob fresh_new[2][3];
    /* labels */
    rpl_rc_prob unref_gap[RPL_RC_UINT_CTX];
    rpl_rc_prob lab_hit[2], lab_idx[2][RPL_RC_UINT_CTX];
    rpl_rc_sctx lab_esc;
    /* order */
    rpl_rc_prob ord_hit[2], ord_cand[ORDER_CANDS], ord_opt[4][ORDER_OPTS], ord_rot[2];
    rpl_rc_sctx ord_esc;
    /* texture coordinates */
    rpl_rc_sctx uv_val[2];
    rpl_rc_prob uv_same[2], uv_other, uv_oidx[UV_MRU], uv_fresh;
    rpl_rc_sctx uv_fresh_d;
    /* polygons */
    rpl_rc_prob poly[2][2];
} mc_ctx;

_Static_assert(sizeof(mc_ctx) <= RPL_MESHCODE_CTX_BYTES, "memory model: RPL_MESHCODE_CTX_BYTES");

typedef struct mc_state {
    const rpl_rc_io *io;
    const rpl_mesh_head *hd;
    const rpl_mesh *src; /* encoding only */
    rpl_diag *diag;
    mc_ctx *cx;
    rpl_mtrav t;
    uint32_t ntrav;      /* triangles with three distinct corners (the traversal's) */
    /* encoding only: the input behind the traversal */
    uint32_t *tid;       /* nverts: traversal id of each input vertex (NONE before) */
    uint32_t *oid;       /* nverts: input vertex of each traversal id */
    uint32_t *tsrc;      /* ntris: 3 * input triangle + k: traversal corners 0, 1, 2 are the
                            input's corners k, k + 1, k + 2 */
    uint8_t *done;       /* ntris: input triangle coded */
    uint32_t *shead, *snext, smask; /* input half-edges by (tail, head) */
    uint32_t next_fresh, next_degen; /* input triangles scanned for fresh starts */
    /* both sides */
    uint32_t *label;     /* nverts: input id of each traversal vertex (LABELS) */
    uint32_t *ocorner;   /* 3 * ntris: the traversal corner of every stream corner (ORDER) */
    uint32_t *otris;     /* 3 * ntris: stream triangles (ORDER) */
    float *uvs;          /* 2 * nuvs (UVS) */
    unsigned uv_mode;    /* their value mode: decimal digits 0 .. 9, or UV_RAW */
    uint32_t *tuv;       /* 3 * ntris: texture coordinate of every traversal corner (UVS) */
} mc_state;

static int bad(mc_state *s, const char *fmt, uint64_t a, uint64_t b)
{
    char msg[160];
    snprintf(msg, sizeof msg, fmt, (unsigned long long)a, (unsigned long long)b);
    return rpl_fail(s->diag, RPL_ERR_FORMAT, RPL_NOWHERE, "MESH: %s", msg);
}

/* The coder's sticky error: a stream that ran out stops the walk (the caller reports it). */
static int io_failed(const mc_state *s)
{
    return s->io->error(s->io->self) != 0;
}

static uint32_t clampu(uint32_t v, uint32_t hi)
{
    return v < hi ? v : hi;
}

static int degenerate(const uint32_t *v)
{
    return v[0] == v[1] || v[1] == v[2] || v[2] == v[0];
}

/* ---- the input's half-edges (encoding) ---------------------------------------------- */

static uint32_t src_hash(const mc_state *s, uint32_t x, uint32_t y)
{
    uint64_t k = ((uint64_t)x << 32 | y) * 0x9E3779B97F4A7C15ull;
    return (uint32_t)(k >> 32) & s->smask;
}

static int src_build(mc_state *s)
{
    const uint32_t T = s->hd->ntris, *tr = s->src->tris;
    size_t nb = 1;
    while (nb < 3 * (size_t)T)
        nb <<= 1;
    s->smask = (uint32_t)(nb - 1);
    s->shead = malloc(sizeof(uint32_t) * nb);
    s->snext = malloc(sizeof(uint32_t) * (3 * (size_t)T + 1));
    if (!s->shead || !s->snext)
        return RPL_ERR_NOMEM;
    memset(s->shead, 0xff, sizeof(uint32_t) * nb);
    for (uint32_t c = 3 * T; c-- > 0;) { /* chains in increasing corner order */
        if (degenerate(tr + c - c % 3))
            continue;
        uint32_t h = src_hash(s, tr[c], tr[rpl_mt_next(c)]);
        s->snext[c] = s->shead[h];
        s->shead[h] = c;
    }
    return RPL_OK;
}

/* The first input corner running x -> y in a triangle not coded yet, or NONE. */
static uint32_t src_across(const mc_state *s, uint32_t x, uint32_t y)
{
    const uint32_t *tr = s->src->tris;
    for (uint32_t c = s->shead[src_hash(s, x, y)]; c != NONE; c = s->snext[c])
        if (tr[c] == x && tr[rpl_mt_next(c)] == y && !s->done[c / 3])
            return c;
    return NONE;
}

/* ---- 1. connectivity ------------------------------------------------------------------ */

/* A new vertex: the next traversal id (input vertex vin when encoding). */
static int new_vertex(mc_state *s, uint32_t vin, uint32_t *out)
{
    if (s->t.nv >= s->hd->nverts)
        return bad(s, "connectivity: more than %llu vertices%.0llu", s->hd->nverts, 0);
    *out = s->t.nv++;
    if (s->src) {
        s->tid[vin] = *out;
        s->oid[*out] = vin;
    }
    return RPL_OK;
}

/* A triangle coded corner by corner (a fresh start, or one with a repeated corner: degen). */
static int code_fresh(mc_state *s, int degen)
{
    const rpl_rc_io *io = s->io;
    uint32_t in = 0;
    if (s->src) {
        const uint32_t T = s->hd->ntris, *tr = s->src->tris;
        uint32_t *next = degen ? &s->next_degen : &s->next_fresh;
        while (*next < T && (s->done[*next] || degenerate(tr + 3 * (size_t)*next) != degen))
            (*next)++;
        if (*next == T)
            return RPL_ERR_INVALID_ARG; /* cannot happen: the counts say one is left */
        in = *next;
        s->done[in] = 1;
    }
    uint32_t v[3];
    for (int k = 0; k < 3; k++) {
        uint32_t vin = s->src ? s->src->tris[3 * (size_t)in + k] : 0;
        uint32_t x = s->src ? s->tid[vin] : 0;
        if (io->bit(io->self, &s->cx->fresh_new[degen][k], x == NONE)) {
            RPL_TRY(new_vertex(s, vin, &x));
        } else {
            x = io->bypass(io->self, x, rpl_rc_bits_for(s->t.nv));
            if (x >= s->t.nv)
                return bad(s, "connectivity: triangle %llu: vertex %llu not created yet",
                           s->t.nt, x);
        }
        v[k] = x;
    }
    if (s->src)
        s->tsrc[s->t.nt] = 3 * in;
    if (degen) {
        memcpy(s->t.tris + 3 * (size_t)s->t.nt++, v, sizeof v);
        return RPL_OK;
    }
    if (degenerate(v))
        return bad(s, "connectivity: triangle %llu repeats a corner%.0llu", s->t.nt, 0);
    rpl_mtrav_add(&s->t, v[0], v[1], v[2]);
    return RPL_OK;
}

/* S: the third vertex w of the triangle across (p, q) is on the border elsewhere: its
 * distance along the border (forward from q or backward from p), or its id. */
static int code_split(mc_state *s, uint32_t p, uint32_t q, uint32_t *w)
{
    const rpl_rc_io *io = s->io;
    mc_ctx *cx = s->cx;
    uint32_t dist = 0;
    unsigned dir = 0;
    if (s->src)
        for (unsigned d = 0; d < 2; d++) {
            uint32_t u = d ? p : q;
            for (uint32_t n = 1; n <= RPL_MT_WALK && (!dist || n < dist); n++) {
                u = rpl_mtrav_step(&s->t, u, d);
                if (u == NONE)
                    break;
                if (u == *w) {
                    dist = n;
                    dir = d;
                    break;
                }
            }
        }
    if (io->bit(io->self, &cx->split_found, dist != 0)) {
        dir = io->bit(io->self, &cx->split_dir, dir);
        dist = rpl_rc_io_uint(io, cx->split_dist, dist - 1);
        if (dist >= RPL_MT_WALK)
            return bad(s, "connectivity: triangle %llu: a border walk of %llu steps", s->t.nt,
                       (uint64_t)dist + 1);
        uint32_t u = dir ? p : q;
        for (uint32_t n = 0; n <= dist && u != NONE; n++)
            u = rpl_mtrav_step(&s->t, u, dir);
        if (u == NONE)
            return bad(s, "connectivity: triangle %llu: the border ends after %llu steps",
                       s->t.nt, (uint64_t)dist + 1);
        *w = u;
        return RPL_OK;
    }
    *w = io->bypass(io->self, *w, rpl_rc_bits_for(s->t.nv));
    if (*w >= s->t.nv)
        return bad(s, "connectivity: triangle %llu: vertex %llu not created yet", s->t.nt, *w);
    return RPL_OK;
}

static int code_traversal(mc_state *s)
{
    const rpl_rc_io *io = s->io;
    mc_ctx *cx = s->cx;
    rpl_mtrav *t = &s->t;
    const uint32_t T = s->hd->ntris;
    uint32_t ndeg = 0;
    if (s->src)
        for (uint32_t i = 0; i < T; i++)
            ndeg += (uint32_t)degenerate(s->src->tris + 3 * (size_t)i);
    ndeg = rpl_rc_io_uint(io, cx->ndeg, ndeg);
    if (ndeg > T)
        return bad(s, "connectivity: %llu triangles with a repeated corner of %llu", ndeg, T);
    s->ntrav = T - ndeg;
    unsigned prev_sym = 0, prev_border = 0;
    while (t->nt < s->ntrav) {
        if (io_failed(s))
            return RPL_ERR_TRUNCATED;
        uint32_t g = rpl_mtrav_gate(t);
        if (g == NONE) {
            RPL_TRY(code_fresh(s, 0));
            prev_sym = 0;
            continue;
        }
        const uint32_t p = t->tris[g], q = t->tris[rpl_mt_next(g)];
        const uint32_t sc = s->src ? src_across(s, s->oid[q], s->oid[p]) : NONE;
        const uint32_t fp = clampu(t->fan[p], FAN_CTX - 1), fq = clampu(t->fan[q], FAN_CTX - 1);
        if (io->bit(io->self, &cx->border[prev_border][clampu(fq, 3)], s->src && sc == NONE)) {
            rpl_mtrav_close(t, g); /* nothing across: a border of the mesh */
            prev_border = 1;
            continue;
        }
        prev_border = 0;
        uint32_t win = 0, w = NONE;
        if (s->src) {
            win = s->src->tris[sc - sc % 3 + (sc % 3 + 2) % 3];
            w = s->tid[win];
        }
        const uint32_t L = rpl_mtrav_left(t, p, q);
        uint32_t R = rpl_mtrav_right(t, p, q);
        if (R == L)
            R = NONE;
        unsigned sym = w == NONE ? 0 : w == L ? 1 : w == R ? 2 : 3;
        rpl_rc_prob *c = cx->sym[prev_sym][fp][fq];
        if (!io->bit(io->self, &c[0], sym != 0))
            sym = 0;
        else if (L != NONE && io->bit(io->self, &c[1], sym == 1))
            sym = 1;
        else if (R != NONE && io->bit(io->self, &c[2], sym == 2))
            sym = 2;
        else
            sym = 3;
        if (sym == 0)
            RPL_TRY(new_vertex(s, win, &w));
        else if (sym == 1)
            w = L;
        else if (sym == 2)
            w = R;
        else
            RPL_TRY(code_split(s, p, q, &w));
        if (w == p || w == q)
            return bad(s, "connectivity: triangle %llu repeats vertex %llu", t->nt, w);
        if (s->src) {
            s->tsrc[t->nt] = sc; /* (q, p, w) is the input's corners sc, sc + 1, sc + 2 */
            s->done[sc / 3] = 1;
        }
        rpl_mtrav_add(t, q, p, w);
        prev_sym = sym;
    }
    for (uint32_t i = 0; i < ndeg && !io_failed(s); i++)
        RPL_TRY(code_fresh(s, 1));
    if (io_failed(s))
        return RPL_ERR_TRUNCATED;
    if (s->src) { /* unreferenced input vertices follow, in input order */
        uint32_t n = t->nv;
        for (uint32_t v = 0; v < s->hd->nverts; v++)
            if (s->tid[v] == NONE) {
                s->tid[v] = n;
                s->oid[n++] = v;
            }
    }
    return RPL_OK;
}

/* ---- 2. labels ------------------------------------------------------------------------ */

/* CSR adjacency of the traversal vertices 0 .. nv - 1 over all triangles (each edge of a
 * triangle once per triangle; repeated corners give no edge). */
static int build_adjacency(const mc_state *s, uint32_t nv, uint32_t **off_out, uint32_t **adj_out)
{
    const uint32_t T = s->hd->ntris, *tr = s->t.tris;
    uint32_t *off = calloc((size_t)nv + 1, sizeof *off);
    uint32_t *adj = malloc(sizeof *adj * (6 * (size_t)T + 1));
    if (!off || !adj) {
        free(off);
        free(adj);
        return RPL_ERR_NOMEM;
    }
    for (size_t c = 0; c < 3 * (size_t)T; c++) {
        uint32_t x = tr[c], y = tr[rpl_mt_next((uint32_t)c)];
        if (x != y) {
            off[x + 1]++;
            off[y + 1]++;
        }
    }
    for (uint32_t v = 0; v < nv; v++)
        off[v + 1] += off[v];
    uint32_t *fill = malloc(sizeof *fill * ((size_t)nv + 1));
    if (!fill) {
        free(off);
        free(adj);
        return RPL_ERR_NOMEM;
    }
    memcpy(fill, off, sizeof *fill * ((size_t)nv + 1));
    for (size_t c = 0; c < 3 * (size_t)T; c++) {
        uint32_t x = tr[c], y = tr[rpl_mt_next((uint32_t)c)];
        if (x != y) {
            adj[fill[x]++] = y;
            adj[fill[y]++] = x;
        }
    }
    free(fill);
    *off_out = off;
    *adj_out = adj;
    return RPL_OK;
}

/* The label candidates, generated in order: the unlabelled neighbours (CSR order) of the
 * LABEL_RECENT vertices labelled last, most recent first, each once, at most LABEL_CANDS of
 * them from at most LABEL_SCAN neighbour entries. */
typedef struct label_gen {
    const uint32_t *hist;   /* ring of the last labelled vertices */
    uint32_t nh, hpos;      /* filled entries, next write position */
    const uint32_t *off, *adj, *label;
    uint32_t *stamp;        /* per vertex: the round it was listed in */
    uint32_t round, k, e, end, n, scanned;
} label_gen;

static void label_gen_start(label_gen *g)
{
    g->round++;
    g->k = 0;
    g->e = g->end = 0;
    g->n = g->scanned = 0;
}

static uint32_t label_gen_next(label_gen *g)
{
    while (g->n < LABEL_CANDS && g->scanned < LABEL_SCAN) {
        if (g->e == g->end) {
            if (g->k == g->nh)
                return NONE;
            const uint32_t u = g->hist[(g->hpos + LABEL_RECENT - 1 - g->k++) % LABEL_RECENT];
            g->e = g->off[u];
            g->end = g->off[u + 1];
            continue;
        }
        const uint32_t y = g->adj[g->e++];
        g->scanned++;
        if (g->label[y] == NONE && g->stamp[y] != g->round) {
            g->stamp[y] = g->round;
            g->n++;
            return y;
        }
    }
    return NONE;
}

static int code_labels(mc_state *s)
{
    const rpl_rc_io *io = s->io;
    mc_ctx *cx = s->cx;
    const uint32_t V = s->hd->nverts, R = s->t.nv;
    s->label = malloc(sizeof(uint32_t) * (V ? V : 1));
    uint8_t *taken = calloc(V ? V : 1, 1); /* label used */
    uint32_t *stamp = malloc(sizeof(uint32_t) * (R ? R : 1));
    uint32_t *off = NULL, *adj = NULL;
    int st = RPL_ERR_NOMEM;
    if (!s->label || !taken || !stamp || build_adjacency(s, R, &off, &adj) < 0)
        goto done;
    memset(stamp, 0, sizeof(uint32_t) * (R ? R : 1)); /* rounds start at 1 */
    memset(s->label, 0xff, sizeof(uint32_t) * (V ? V : 1));
    uint32_t hist_buf[LABEL_RECENT];
    /* the unreferenced vertices' labels, increasing */
    int64_t prev = -1;
    for (uint32_t x = R; x < V && !io_failed(s); x++) {
        uint32_t lab = s->src ? s->oid[x] : 0;
        uint32_t gap = rpl_rc_io_uint(io, cx->unref_gap, (uint32_t)(lab - prev - 1));
        if (gap == NONE || prev + 1 + (int64_t)gap >= (int64_t)V) {
            st = bad(s, "labels: unreferenced vertex %llu of %llu out of range", x - R, V - R);
            goto done;
        }
        lab = (uint32_t)(prev + 1 + gap);
        s->label[x] = lab;
        taken[lab] = 1;
        prev = lab;
    }
    /* every other label, increasing: which vertex has it. Candidates: the unlabelled
     * neighbours of the vertices labelled last, most recent first (generated only as far as
     * needed: the encoder stops at its vertex, the decoder at the decoded index) */
    label_gen g = {.hist = hist_buf, .off = off, .adj = adj, .label = s->label,
                   .stamp = stamp};
    unsigned last_hit = 1;
    for (uint32_t lab = 0; lab < V && !io_failed(s); lab++) {
        if (taken[lab])
            continue;
        label_gen_start(&g);
        const uint32_t first = label_gen_next(&g);
        uint32_t x = s->src ? s->tid[lab] : 0, idx = 0, c = first;
        if (s->src)
            while (c != NONE && c != x) {
                c = label_gen_next(&g);
                idx++;
            }
        const unsigned hit =
            first != NONE && io->bit(io->self, &cx->lab_hit[last_hit], s->src && c == x);
        if (hit) {
            idx = rpl_rc_io_uint(io, cx->lab_idx[last_hit], idx);
            if (!s->src) {
                c = first;
                for (uint32_t i = 0; i < idx && c != NONE; i++)
                    c = label_gen_next(&g);
            }
            if (idx == NONE || c == NONE) {
                st = bad(s, "labels: label %llu: candidate %llu out of range", lab, idx);
                goto done;
            }
            x = c;
        } else {
            const int64_t ref = g.nh ? hist_buf[(g.hpos + LABEL_RECENT - 1) % LABEL_RECENT] : 0;
            const int64_t d = rpl_rc_io_sint(io, &cx->lab_esc, (int64_t)x - ref);
            if (d == INT64_MIN || ref + d < 0 || ref + d >= (int64_t)R ||
                s->label[ref + d] != NONE) {
                st = bad(s, "labels: label %llu: no such unlabelled vertex%.0llu", lab, 0);
                goto done;
            }
            x = (uint32_t)(ref + d);
        }
        last_hit = hit;
        s->label[x] = lab;
        hist_buf[g.hpos] = x;
        g.hpos = (g.hpos + 1) % LABEL_RECENT;
        if (g.nh < LABEL_RECENT)
            g.nh++;
    }
    st = io_failed(s) ? RPL_ERR_TRUNCATED : RPL_OK;
done:
    free(taken);
    free(stamp);
    free(off);
    free(adj);
    return st;
}

/* ---- 3. triangle order ---------------------------------------------------------------- */

typedef struct order_lists {
    uint32_t *head, *next, *prev; /* per vertex: its corners not placed yet */
    uint32_t *count;
    uint32_t *stamp; /* per vertex: 1 + the triangle it was last a candidate for */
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
    uint32_t b = c - c % 3, k = c % 3;
    for (uint32_t i = 0; i < 3; i++)
        out[i] = lt[b + (k + i) % 3];
}

/* 0 when rotation (a, b, c) shares an edge with P, reversed (a neighbour), else 1. */
static unsigned order_key(const uint32_t *r, const uint32_t *P)
{
    if (!P)
        return 1;
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++)
            if (r[i] == P[(k + 1) % 3] && r[(i + 1) % 3] == P[k])
                return 0;
    return 1;
}

static int code_order(mc_state *s, const uint32_t *lt)
{
    const rpl_rc_io *io = s->io;
    mc_ctx *cx = s->cx;
    const uint32_t V = s->hd->nverts, T = s->hd->ntris;
    const size_t nc = 3 * (size_t)T;
    order_lists o;
    o.head = malloc(sizeof(uint32_t) * (V ? V : 1));
    o.count = calloc(V ? V : 1, sizeof(uint32_t));
    o.stamp = calloc(V ? V : 1, sizeof(uint32_t));
    o.next = malloc(sizeof(uint32_t) * (nc ? nc : 1));
    o.prev = malloc(sizeof(uint32_t) * (nc ? nc : 1));
    uint32_t *t2i = malloc(sizeof(uint32_t) * (T ? T : 1)); /* encoding: input triangle -> corner */
    uint8_t *placed = calloc(T ? T : 1, 1);
    int st = RPL_ERR_NOMEM;
    if (!o.head || !o.count || !o.stamp || !o.next || !o.prev || !t2i || !placed)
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
    uint32_t recent[ORDER_RECENT], nrec = 0, minl = 0, maxseen = 0;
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
        uint32_t pool[3 + 3 + ORDER_RECENT], np = 0;
        if (P) {
            pool[np++] = P[0];
            pool[np++] = P[2];
            pool[np++] = P[1];
        }
        pool[np++] = minl;
        if (P)
            pool[np++] = P[0] + 1;
        pool[np++] = maxseen + 1;
        for (uint32_t k = 0; k < nrec; k++)
            pool[np++] = recent[k];
        for (uint32_t k = 0; k < np && n < ORDER_CANDS; k++) {
            uint32_t v = pool[k];
            if (v >= V || !o.count[v] || o.stamp[v] == i + 1)
                continue;
            o.stamp[v] = i + 1; /* listed for triangle i */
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
        for (uint32_t c = o.head[v0]; c != NONE && no < ORDER_OPTS; c = o.next[c]) {
            uint32_t r[3];
            rotated(lt, c, r);
            uint32_t kk = order_key(r, P), m = no++;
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
            while (m < nrec && recent[m] != v)
                m++;
            if (m == nrec && nrec < ORDER_RECENT)
                nrec++;
            if (m == nrec)
                m = nrec - 1;
            memmove(recent + 1, recent, sizeof *recent * m);
            recent[0] = v;
            if (v > maxseen)
                maxseen = v;
        }
    }
    st = RPL_OK;
done:
    free(o.head);
    free(o.count);
    free(o.stamp);
    free(o.next);
    free(o.prev);
    free(t2i);
    free(placed);
    return st;
}

/* ---- 4. texture coordinates ----------------------------------------------------------- */

static const double pow10_table[10] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9};

/* Float bits as an ordered integer: a bijection from the 2^32 bit patterns onto
 * [-2^31, 2^31), increasing with the value (-0 is -1, +0 is 0). */
static int64_t float_order(float f)
{
    uint32_t b;
    memcpy(&b, &f, 4);
    return (b >> 31) ? -(int64_t)(b & 0x7fffffffu) - 1 : (int64_t)b;
}

static float float_unorder(int64_t o)
{
    uint32_t b = o >= 0 ? (uint32_t)o : 0x80000000u | (uint32_t)(-1 - o);
    float f;
    memcpy(&f, &b, 4);
    return f;
}

/* The decimal digits of the input's values: the smallest D <= 9 with every value exactly
 * (float)(k / 10^D) for an integer |k| < 2^31, else UV_RAW. */
static unsigned uv_digits(const float *uv, size_t n)
{
    for (unsigned D = 0; D < 10; D++) {
        size_t i = 0;
        for (; i < n; i++) {
            double k = nearbyint((double)uv[i] * pow10_table[D]);
            float back = (float)(k / pow10_table[D]);
            if (!(fabs(k) < 2147483648.0) || memcmp(&back, &uv[i], 4))
                break;
        }
        if (i == n)
            return D;
    }
    return UV_RAW;
}

static int code_uvs(mc_state *s)
{
    const rpl_rc_io *io = s->io;
    mc_ctx *cx = s->cx;
    const uint32_t U = s->hd->nuvs, T = s->hd->ntris, R = s->t.nv;
    const size_t n = 2 * (size_t)U;
    float *uvs = malloc(sizeof(float) * (n ? n : 1));
    uint32_t *tuv = malloc(sizeof(uint32_t) * (3 * (size_t)T + 1)); /* per traversal corner */
    uint32_t *mru = malloc(sizeof(uint32_t) * UV_MRU * (R ? R : 1));
    uint8_t *used = calloc(U ? U : 1, 1);
    int st = RPL_ERR_NOMEM;
    if (!uvs || !tuv || !mru || !used)
        goto done;
    memset(mru, 0xff, sizeof(uint32_t) * UV_MRU * (R ? R : 1));
    unsigned D = s->src ? uv_digits(s->src->uvs, n) : 0;
    D = io->bypass(io->self, D, 4);
    if (D > 9 && D != UV_RAW) {
        st = bad(s, "texture coordinates: value mode %llu%.0llu", D, 0);
        goto done;
    }
    s->uv_mode = D;
    int64_t prev[2] = {0, 0};
    for (size_t i = 0; i < n && !io_failed(s); i++) {
        const int c = (int)(i & 1);
        int64_t v = 0;
        if (s->src)
            v = D == UV_RAW ? float_order(s->src->uvs[i])
                            : (int64_t)nearbyint((double)s->src->uvs[i] * pow10_table[D]);
        const int64_t d = rpl_rc_io_sint(io, &cx->uv_val[c], v - prev[c]);
        if (d != INT64_MIN) /* |prev| < 2^31 and |d| < 2^32: no overflow */
            v = prev[c] + d;
        if (d == INT64_MIN || v < -(int64_t)2147483648 || v > 2147483647) {
            st = bad(s, "texture coordinate %llu: value out of range%.0llu", i / 2, 0);
            goto done;
        }
        prev[c] = v;
        uvs[i] = D == UV_RAW ? float_unorder(v) : (float)((double)v / pow10_table[D]);
        if (!isfinite(uvs[i])) {
            st = bad(s, "texture coordinate %llu is not finite%.0llu", i / 2, 0);
            goto done;
        }
    }
    /* every corner, in traversal order */
    uint32_t last_fresh = NONE;
    for (size_t c = 0; c < 3 * (size_t)T && !io_failed(s); c++) {
        uint32_t *list = mru + UV_MRU * (size_t)s->t.tris[c];
        uint32_t want = 0;
        if (s->src) {
            uint32_t in = s->tsrc[c / 3];
            want = s->src->tri_uvs[in - in % 3 + (in % 3 + c % 3) % 3];
        }
        uint32_t nl = 0, pos = NONE;
        while (nl < UV_MRU && list[nl] != NONE)
            nl++;
        for (uint32_t k = 0; s->src && k < nl; k++)
            if (list[k] == want)
                pos = k;
        uint32_t uv;
        if (nl && io->bit(io->self, &cx->uv_same[nl > 1], pos == 0)) {
            uv = list[0];
        } else if (nl > 1 && io->bit(io->self, &cx->uv_other, pos != NONE)) {
            pos = 1 + rpl_rc_io_index(io, cx->uv_oidx, UV_MRU, nl - 1, pos - 1);
            uv = list[pos];
        } else if (io->bit(io->self, &cx->uv_fresh, s->src && !used[want])) {
            int64_t ref = (int64_t)last_fresh + 1; /* NONE + 1 wraps to 0 */
            if (last_fresh == NONE)
                ref = 0;
            int64_t d = rpl_rc_io_sint(io, &cx->uv_fresh_d, (int64_t)want - ref);
            if (d == INT64_MIN || ref + d < 0 || ref + d >= U || used[ref + d]) {
                st = bad(s, "texture coordinates: corner %llu: no unused index %llu", c,
                         (uint64_t)(ref + d));
                goto done;
            }
            uv = (uint32_t)(ref + d);
            last_fresh = uv;
        } else {
            uv = io->bypass(io->self, want, rpl_rc_bits_for(U));
            if (uv >= U) {
                st = bad(s, "texture coordinates: corner %llu: index %llu out of range", c, uv);
                goto done;
            }
        }
        used[uv] = 1;
        tuv[c] = uv;
        /* move to front */
        uint32_t k = 0;
        while (k < UV_MRU - 1 && list[k] != NONE && list[k] != uv)
            k++;
        memmove(list + 1, list, sizeof *list * k);
        list[0] = uv;
    }
    if (io_failed(s)) {
        st = RPL_ERR_TRUNCATED;
        goto done;
    }
    s->uvs = uvs;
    s->tuv = tuv;
    uvs = NULL;
    tuv = NULL;
    st = RPL_OK;
done:
    free(uvs);
    free(tuv);
    free(mru);
    free(used);
    return st;
}

/* ---- 5. polygons ---------------------------------------------------------------------- */

/* Whether each stream triangle after the first starts a face; the counts must be the
 * head's. Context: the triangle continues the previous one's fan (same first corner, its
 * second corner the previous one's third) and whether the previous one started a face. */
static int code_polygons(mc_state *s, uint8_t *start)
{
    const rpl_rc_io *io = s->io;
    const uint32_t T = s->hd->ntris, *tr = s->otris;
    uint32_t faces = T ? 1 : 0, fanned = 0;
    int prev_start = 1, counted = 0; /* counted: the current face is already in `fanned` */
    if (T)
        start[0] = 1;
    for (uint32_t i = 1; i < T && !io_failed(s); i++) {
        const uint32_t *a = tr + 3 * (size_t)(i - 1), *b = a + 3;
        const unsigned fan = b[0] == a[0] && b[1] == a[2];
        unsigned st = io->bit(io->self, &s->cx->poly[fan][prev_start],
                              s->src ? s->src->poly_start[i] != 0 : 0);
        start[i] = (uint8_t)st;
        if (st) {
            faces++;
            counted = 0;
        } else if (!counted) {
            fanned++;
            counted = 1;
        }
        prev_start = (int)st;
    }
    if (io_failed(s))
        return RPL_ERR_TRUNCATED;
    if (faces != s->hd->npolys || fanned != s->hd->nfanned)
        return bad(s, "polygons: the marks make %llu faces, %llu fanned; the head says otherwise",
                   faces, fanned);
    return RPL_OK;
}

/* ---- the whole payload ---------------------------------------------------------------- */

static void state_free(mc_state *s)
{
    rpl_mtrav_free(&s->t);
    free(s->tid);
    free(s->oid);
    free(s->tsrc);
    free(s->done);
    free(s->shead);
    free(s->snext);
    free(s->label);
    free(s->ocorner);
    free(s->otris);
    free(s->uvs);
    free(s->tuv);
}

static void ctx_init(mc_ctx *cx)
{
    /* every member is an array of rpl_rc_prob or an rpl_rc_sctx (made of them) */
    rpl_rc_prob_init_array((rpl_rc_prob *)cx, sizeof *cx / sizeof(rpl_rc_prob));
}

/* Encoding: src must be what hd describes. */
static int src_matches(const rpl_mesh_head *hd, const rpl_mesh *src)
{
    const uint8_t f = hd->flags;
    if (src->nverts != hd->nverts || src->ntris != hd->ntris || (hd->ntris && !src->tris))
        return 0;
    for (size_t i = 0; i < 3 * (size_t)hd->ntris; i++)
        if (src->tris[i] >= hd->nverts)
            return 0;
    if (f & RPL_MESH_FLAG_UVS) {
        if (!src->tri_uvs || (src->nuvs && !src->uvs) || src->nuvs != hd->nuvs)
            return 0;
        for (size_t i = 0; i < 3 * (size_t)hd->ntris; i++)
            if (src->tri_uvs[i] >= hd->nuvs)
                return 0;
        for (size_t i = 0; i < 2 * (size_t)hd->nuvs; i++)
            if (!isfinite(src->uvs[i]))
                return 0;
    }
    if ((f & RPL_MESH_FLAG_POLYGONS) && (f & RPL_MESH_FLAG_ORDER) && !src->poly_start)
        return 0;
    return 1;
}

int rpl_meshcode(const rpl_rc_io *io, const rpl_mesh_head *hd, const rpl_mesh *src,
                 rpl_stream_mesh *out, rpl_diag *diag)
{
    if (!io || !hd || !out || (io->encoding && !src) || !rpl_mesh_flags_valid(hd->flags) ||
        !(hd->flags & RPL_MESH_FLAG_CODED))
        return RPL_ERR_INVALID_ARG;
    memset(out, 0, sizeof *out);
    if (!io->encoding)
        src = NULL;
    else if (!src_matches(hd, src))
        return RPL_ERR_INVALID_ARG;
    const uint8_t f = hd->flags;
    const uint32_t V = hd->nverts, T = hd->ntris;
    const size_t nc = 3 * (size_t)T;
    mc_state S;
    memset(&S, 0, sizeof S);
    mc_state *s = &S;
    s->io = io;
    s->hd = hd;
    s->src = src;
    s->diag = diag;
    s->cx = malloc(sizeof *s->cx);
    int st = RPL_ERR_NOMEM;
    if (!s->cx || rpl_mtrav_init(&s->t, V, T) < 0)
        goto done;
    ctx_init(s->cx);
    if (src) {
        s->tid = malloc(sizeof(uint32_t) * (V ? V : 1));
        s->oid = malloc(sizeof(uint32_t) * (V ? V : 1));
        s->tsrc = malloc(sizeof(uint32_t) * (T ? T : 1));
        s->done = calloc(T ? T : 1, 1);
        if (!s->tid || !s->oid || !s->tsrc || !s->done || src_build(s) < 0)
            goto done;
        memset(s->tid, 0xff, sizeof(uint32_t) * (V ? V : 1));
    }
    if ((st = code_traversal(s)) < 0)
        goto done;
    if ((f & RPL_MESH_FLAG_LABELS) && (st = code_labels(s)) < 0)
        goto done;
    /* the stream's triangles: the input's order, or the traversal's in stream ids */
    s->otris = malloc(sizeof(uint32_t) * (nc ? nc : 1));
    st = RPL_ERR_NOMEM;
    if (!s->otris)
        goto done;
    const int renum = (f & RPL_MESH_FLAG_RENUMBERED) != 0;
    if (f & RPL_MESH_FLAG_ORDER) {
        uint32_t *lt = malloc(sizeof(uint32_t) * (nc ? nc : 1));
        s->ocorner = malloc(sizeof(uint32_t) * (nc ? nc : 1));
        if (!lt || !s->ocorner) {
            free(lt);
            goto done;
        }
        for (size_t c = 0; c < nc; c++)
            lt[c] = s->label[s->t.tris[c]];
        st = code_order(s, lt);
        free(lt);
        if (st < 0)
            goto done;
    } else {
        for (size_t c = 0; c < nc; c++)
            s->otris[c] = renum ? s->t.tris[c] : s->label[s->t.tris[c]];
    }
    if ((f & RPL_MESH_FLAG_UVS) && (st = code_uvs(s)) < 0)
        goto done;
    uint8_t *pstart = NULL;
    if ((f & RPL_MESH_FLAG_POLYGONS) && (f & RPL_MESH_FLAG_ORDER)) {
        pstart = malloc(T ? T : 1);
        st = RPL_ERR_NOMEM;
        if (!pstart || (st = code_polygons(s, pstart)) < 0) {
            free(pstart);
            goto done;
        }
    }
    /* hand the result over */
    rpl_mesh *m = &out->mesh;
    m->nverts = V;
    m->ntris = T;
    m->tris = s->otris;
    s->otris = NULL;
    m->poly_start = pstart;
    if (f & RPL_MESH_FLAG_POLYGONS) {
        m->npolys = hd->npolys;
        m->nfanned = hd->nfanned;
    } else {
        m->npolys = T;
    }
    if (f & RPL_MESH_FLAG_UVS) {
        m->nuvs = hd->nuvs;
        m->uv_decimals = s->uv_mode <= 9 ? (uint8_t)s->uv_mode : 0;
        m->uvs = s->uvs;
        s->uvs = NULL;
        if (s->ocorner) /* per stream corner */
            for (size_t c = 0; c < nc; c++)
                s->ocorner[c] = s->tuv[s->ocorner[c]];
        m->tri_uvs = s->ocorner ? s->ocorner : s->tuv;
        if (s->ocorner)
            s->ocorner = NULL;
        else
            s->tuv = NULL;
    }
    if (renum && (f & RPL_MESH_FLAG_LABELS)) {
        out->vertex_ids = s->label;
        s->label = NULL;
    } else if (renum && src) {
        out->vertex_ids = s->oid;
        s->oid = NULL;
    }
    out->flags = f;
    st = RPL_OK;
done:
    state_free(s);
    free(s->cx);
    if (st < 0)
        rpl_stream_mesh_free(out);
    return st;
}
