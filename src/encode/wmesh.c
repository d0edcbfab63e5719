/* The editable level mesh; wmesh.h states the invariants. */
#include "encode/wmesh.h"

#include <stdlib.h>
#include <string.h>

#define NONE RPL_WMESH_NONE

void rpl_wmesh_free(rpl_wmesh *w)
{
    free(w->tri);
    free(w->dead);
    free(w->head);
    free(w->cnext);
    free(w->cprev);
    free(w->deg);
    free(w->ntri);
    free(w->mark);
    memset(w, 0, sizeof *w);
}

static void list_push(rpl_wmesh *w, uint32_t v, uint32_t c)
{
    w->cprev[c] = NONE;
    w->cnext[c] = w->head[v];
    if (w->head[v] != NONE)
        w->cprev[w->head[v]] = c;
    w->head[v] = c;
}

static void list_remove(rpl_wmesh *w, uint32_t v, uint32_t c)
{
    if (w->cprev[c] != NONE)
        w->cnext[w->cprev[c]] = w->cnext[c];
    else
        w->head[v] = w->cnext[c];
    if (w->cnext[c] != NONE)
        w->cprev[w->cnext[c]] = w->cprev[c];
}

static uint32_t *alloc_u32(size_t n)
{
    return malloc((n ? n : 1) * sizeof(uint32_t));
}

/* Recounts v's distinct neighbours (marks stamped with a fresh token). */
static uint32_t count_neighbours(rpl_wmesh *w, uint32_t v)
{
    if (++w->token == 0) {
        memset(w->mark, 0, (size_t)w->n * sizeof *w->mark);
        w->token = 1;
    }
    uint32_t k = 0, tok = w->token;
    for (uint32_t c = w->head[v]; c != NONE; c = w->cnext[c]) {
        uint32_t a, b;
        rpl_wmesh_others(w, c, &a, &b);
        if (w->mark[a] != tok) {
            w->mark[a] = tok;
            k++;
        }
        if (w->mark[b] != tok) {
            w->mark[b] = tok;
            k++;
        }
    }
    return k;
}

int rpl_wmesh_init(rpl_wmesh *w, const uint32_t *tris, uint32_t ntris, uint32_t nverts)
{
    memset(w, 0, sizeof *w);
    size_t C = 3 * (size_t)ntris;
    w->n = nverts;
    w->T = ntris;
    w->tri = alloc_u32(C);
    w->dead = calloc(ntris ? ntris : 1, 1);
    w->head = alloc_u32(nverts);
    w->cnext = alloc_u32(C);
    w->cprev = alloc_u32(C);
    w->deg = alloc_u32(nverts);
    w->ntri = calloc(nverts ? nverts : 1, sizeof *w->ntri);
    w->mark = calloc(nverts ? nverts : 1, sizeof *w->mark);
    if (!w->tri || !w->dead || !w->head || !w->cnext || !w->cprev || !w->deg || !w->ntri ||
        !w->mark) {
        rpl_wmesh_free(w);
        return -1;
    }
    memcpy(w->tri, tris, C * sizeof *w->tri);
    memset(w->head, 0xFF, (size_t)nverts * sizeof *w->head);
    /* pushed in decreasing corner order, so each list starts in increasing corner order */
    for (size_t c = C; c-- > 0;) {
        list_push(w, w->tri[c], (uint32_t)c);
        w->ntri[w->tri[c]]++;
    }
    for (uint32_t v = 0; v < nverts; v++)
        w->deg[v] = count_neighbours(w, v);
    return 0;
}

void rpl_wmesh_collapse(rpl_wmesh *w, uint32_t v, uint32_t u)
{
    uint32_t c = w->head[v];
    while (c != NONE) {
        uint32_t next = w->cnext[c], t = c / 3, base = 3 * t;
        uint32_t a, b;
        rpl_wmesh_others(w, c, &a, &b);
        if (a == u || b == u) {
            /* the triangle (v, u, x) collapses to an edge: off every list; x loses the
             * neighbour v (its edges xv and xu become one) */
            w->dead[t] = 1;
            for (uint32_t i = 0; i < 3; i++) {
                uint32_t ci = base + i, x = w->tri[ci];
                if (x == v)
                    continue;
                list_remove(w, x, ci);
                w->ntri[x]--;
                if (x != u)
                    w->deg[x]--;
            }
        } else {
            w->tri[c] = u;
            list_push(w, u, c);
            w->ntri[u]++;
        }
        c = next;
    }
    w->head[v] = NONE;
    w->ntri[v] = 0;
    w->deg[v] = 0;
    w->deg[u] = count_neighbours(w, u);
}
