/* The coded surface of the MESH connectivity coder (common/meshtrav.h). */
#include "common/meshtrav.h"

#include <stdlib.h>
#include <string.h>

#include <ripple/common.h>

#define NONE RPL_MT_NONE

static uint32_t edge_hash(const rpl_mtrav *t, uint32_t x, uint32_t y)
{
    uint64_t k = ((uint64_t)x << 32 | y) * 0x9E3779B97F4A7C15ull;
    return (uint32_t)(k >> 32) & t->mask;
}

int rpl_mtrav_init(rpl_mtrav *t, rpl_mem *mem, uint32_t nverts, uint32_t cap)
{
    memset(t, 0, sizeof *t);
    t->mem = mem;
    t->nverts = nverts;
    t->cap = cap;
    size_t nc = 3 * (size_t)cap, nb = 1;
    while (nb < nc)
        nb <<= 1; /* at most one open half-edge per bucket on average */
    t->mask = (uint32_t)(nb - 1);
    size_t n1 = nc ? nc : 1, nv1 = nverts ? nverts : 1;
    t->tris = rpl_alloc(t->mem, sizeof(uint32_t) * n1);
    t->fan = rpl_calloc(t->mem, nv1, 1);
    t->open = rpl_calloc(t->mem, n1, 1);
    t->in_head = rpl_alloc(t->mem, sizeof(uint32_t) * nv1);
    t->out_head = rpl_alloc(t->mem, sizeof(uint32_t) * nv1);
    uint32_t **links[] = {&t->hnext, &t->hprev, &t->inext, &t->iprev, &t->onext, &t->oprev,
                          &t->stack};
    int ok = t->tris && t->fan && t->open && t->in_head && t->out_head;
    for (size_t i = 0; i < sizeof links / sizeof *links; i++) {
        *links[i] = rpl_alloc(t->mem, sizeof(uint32_t) * n1);
        ok = ok && *links[i];
    }
    t->bucket = rpl_alloc(t->mem, sizeof(uint32_t) * nb);
    if (!ok || !t->bucket) {
        rpl_mtrav_free(t);
        return RPL_ERR_NOMEM;
    }
    memset(t->bucket, 0xff, sizeof(uint32_t) * nb);
    memset(t->in_head, 0xff, sizeof(uint32_t) * nv1);
    memset(t->out_head, 0xff, sizeof(uint32_t) * nv1);
    return RPL_OK;
}

void rpl_mtrav_free(rpl_mtrav *t)
{
    if (!t)
        return;
    rpl_free(t->mem, t->tris);
    rpl_free(t->mem, t->fan);
    rpl_free(t->mem, t->open);
    rpl_free(t->mem, t->in_head);
    rpl_free(t->mem, t->out_head);
    rpl_free(t->mem, t->hnext);
    rpl_free(t->mem, t->hprev);
    rpl_free(t->mem, t->inext);
    rpl_free(t->mem, t->iprev);
    rpl_free(t->mem, t->onext);
    rpl_free(t->mem, t->oprev);
    rpl_free(t->mem, t->stack);
    rpl_free(t->mem, t->bucket);
    memset(t, 0, sizeof *t);
}

/* Doubly linked list helpers: head[key], next[], prev[] over corners. */
static inline void list_push(uint32_t *head, uint32_t *next, uint32_t *prev, uint32_t c)
{
    next[c] = *head;
    prev[c] = NONE;
    if (*head != NONE)
        prev[*head] = c;
    *head = c;
}

static inline void list_unlink(uint32_t *head, uint32_t *next, uint32_t *prev, uint32_t c)
{
    if (prev[c] != NONE)
        next[prev[c]] = next[c];
    else
        *head = next[c];
    if (next[c] != NONE)
        prev[next[c]] = prev[c];
}

static void open_edge(rpl_mtrav *t, uint32_t c)
{
    uint32_t x = t->tris[c], y = t->tris[rpl_mt_next(c)];
    t->open[c] = 1;
    list_push(&t->bucket[edge_hash(t, x, y)], t->hnext, t->hprev, c);
    list_push(&t->out_head[x], t->onext, t->oprev, c);
    list_push(&t->in_head[y], t->inext, t->iprev, c);
    t->stack[t->sp++] = c;
}

static void close_edge(rpl_mtrav *t, uint32_t c)
{
    uint32_t x = t->tris[c], y = t->tris[rpl_mt_next(c)];
    t->open[c] = 0;
    list_unlink(&t->bucket[edge_hash(t, x, y)], t->hnext, t->hprev, c);
    list_unlink(&t->out_head[x], t->onext, t->oprev, c);
    list_unlink(&t->in_head[y], t->inext, t->iprev, c);
}

/* The most recent open half-edge (x, y) within the probe bound, or NONE. */
static uint32_t find_open(const rpl_mtrav *t, uint32_t x, uint32_t y)
{
    uint32_t c = t->bucket[edge_hash(t, x, y)];
    for (uint32_t i = 0; c != NONE && i < RPL_MT_PROBE; i++, c = t->hnext[c])
        if (t->tris[c] == x && t->tris[rpl_mt_next(c)] == y)
            return c;
    return NONE;
}

uint32_t rpl_mtrav_gate(rpl_mtrav *t)
{
    while (t->sp && !t->open[t->stack[t->sp - 1]])
        t->sp--;
    return t->sp ? t->stack[t->sp - 1] : NONE;
}

void rpl_mtrav_close(rpl_mtrav *t, uint32_t c)
{
    if (t->open[c])
        close_edge(t, c);
}

void rpl_mtrav_add(rpl_mtrav *t, uint32_t a, uint32_t b, uint32_t c)
{
    uint32_t base = 3 * t->nt++;
    uint32_t *v = t->tris + base;
    v[0] = a;
    v[1] = b;
    v[2] = c;
    for (uint32_t k = 0; k < 3; k++) {
        uint32_t x = v[k], y = v[k == 2 ? 0 : k + 1];
        uint32_t twin = find_open(t, y, x);
        if (twin != NONE)
            close_edge(t, twin); /* a neighbour: both half-edges are interior now */
        else
            open_edge(t, base + k);
        if (t->fan[x] < 255)
            t->fan[x]++;
    }
}

uint32_t rpl_mtrav_left(const rpl_mtrav *t, uint32_t p, uint32_t q)
{
    uint32_t c = t->in_head[p];
    for (int i = 0; c != NONE && i < 2; i++, c = t->inext[c])
        if (t->tris[c] != q)
            return t->tris[c];
    return NONE;
}

uint32_t rpl_mtrav_right(const rpl_mtrav *t, uint32_t p, uint32_t q)
{
    uint32_t c = t->out_head[q];
    for (int i = 0; c != NONE && i < 2; i++, c = t->onext[c]) {
        uint32_t h = t->tris[rpl_mt_next(c)];
        if (h != p)
            return h;
    }
    return NONE;
}

uint32_t rpl_mtrav_step(const rpl_mtrav *t, uint32_t u, unsigned dir)
{
    uint32_t c = dir ? t->in_head[u] : t->out_head[u];
    if (c == NONE)
        return NONE;
    return dir ? t->tris[c] : t->tris[rpl_mt_next(c)];
}
