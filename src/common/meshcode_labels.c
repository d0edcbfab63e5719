/* The coded MESH payload, section 2: the input id of every vertex (common/meshcode_internal.h). */
#include "common/meshcode_internal.h"

#include <stdlib.h>
#include <string.h>

/* ---- 2. labels ------------------------------------------------------------------------ */

/* CSR adjacency of the traversal vertices 0 .. nv - 1 over all triangles (each edge of a
 * triangle once per triangle; repeated corners give no edge). */
static int build_adjacency(const mc_state *s, uint32_t nv, uint32_t **off_out, uint32_t **adj_out)
{
    const uint32_t T = s->hd->ntris, *tr = s->t.tris;
    uint32_t *off = rpl_calloc(s->mem, (size_t)nv + 1, sizeof *off);
    uint32_t *adj = rpl_alloc(s->mem, sizeof *adj * (6 * (size_t)T + 1));
    if (!off || !adj) {
        rpl_free(s->mem, off);
        rpl_free(s->mem, adj);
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
    uint32_t *fill = rpl_alloc(s->mem, sizeof *fill * ((size_t)nv + 1));
    if (!fill) {
        rpl_free(s->mem, off);
        rpl_free(s->mem, adj);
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
    rpl_free(s->mem, fill);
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

int mc_code_labels(mc_state *s)
{
    const rpl_rc_io *io = s->io;
    mc_ctx *cx = s->cx;
    const uint32_t V = s->hd->nverts, R = s->t.nv;
    s->label = rpl_alloc(s->mem, sizeof(uint32_t) * (V ? V : 1));
    uint8_t *taken = rpl_calloc(s->mem, V ? V : 1, 1); /* label used */
    uint32_t *stamp = rpl_alloc(s->mem, sizeof(uint32_t) * (R ? R : 1));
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
    rpl_free(s->mem, taken);
    rpl_free(s->mem, stamp);
    rpl_free(s->mem, off);
    rpl_free(s->mem, adj);
    return st;
}

