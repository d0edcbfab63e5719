/* The coded MESH payload, section 1: the connectivity, a traversal of the
 * triangles (common/meshcode_internal.h). */
#include "common/meshcode_internal.h"

#include <stdlib.h>
#include <string.h>

/* ---- the input's half-edges (encoding) ---------------------------------------------- */

static uint32_t src_hash(const mc_state *s, uint32_t x, uint32_t y)
{
    uint64_t k = ((uint64_t)x << 32 | y) * 0x9E3779B97F4A7C15ull;
    return (uint32_t)(k >> 32) & s->smask;
}

int mc_src_build(mc_state *s)
{
    const uint32_t T = s->hd->ntris, *tr = s->src->tris;
    size_t nb = 1;
    while (nb < 3 * (size_t)T)
        nb <<= 1;
    s->smask = (uint32_t)(nb - 1);
    s->shead = rpl_alloc(s->mem, sizeof(uint32_t) * nb);
    s->snext = rpl_alloc(s->mem, sizeof(uint32_t) * (3 * (size_t)T + 1));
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

int mc_code_traversal(mc_state *s)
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
        /* the vertices that would close p's and q's fans: whether they exist says much about
         * the border bin too (a gate with neither is often a border of the mesh) */
        const uint32_t L = rpl_mtrav_left(t, p, q);
        uint32_t R = rpl_mtrav_right(t, p, q);
        const unsigned lr = (L != NONE) + 2 * (R != NONE);
        if (io->bit(io->self, &cx->border[prev_border][clampu(fq, 3)][lr], s->src && sc == NONE)) {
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
        if (R == L)
            R = NONE;
        unsigned sym = w == NONE ? 0 : w == L ? 1 : w == R ? 2 : 3;
        rpl_rc_prob *c = cx->sym[prev_sym][fp][fq][(L != NONE) + 2 * (R != NONE)];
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

