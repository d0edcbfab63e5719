/* Binary min-heap of candidate collapses; heap.h states the order. */
#include "encode/heap.h"

#include <stdlib.h>
#include <string.h>

int rpl_cand_heap_push(rpl_cand_heap *h, const rpl_cand *c)
{
    if (h->n == h->cap) {
        size_t cap = h->cap ? 2 * h->cap : 1024;
        if (cap > SIZE_MAX / sizeof *h->e)
            return -1;
        rpl_cand *e = realloc(h->e, cap * sizeof *e);
        if (!e)
            return -1;
        h->e = e;
        h->cap = cap;
    }
    size_t i = h->n++;
    while (i > 0) {
        size_t p = (i - 1) / 2;
        if (!rpl_cand_before(c, &h->e[p]))
            break;
        h->e[i] = h->e[p];
        i = p;
    }
    h->e[i] = *c;
    return 0;
}

int rpl_cand_heap_pop(rpl_cand_heap *h, rpl_cand *c)
{
    if (!h->n)
        return -1;
    *c = h->e[0];
    rpl_cand last = h->e[--h->n];
    size_t n = h->n, i = 0;
    for (;;) {
        size_t l = 2 * i + 1;
        if (l >= n)
            break;
        size_t m = l + 1 < n && rpl_cand_before(&h->e[l + 1], &h->e[l]) ? l + 1 : l;
        if (!rpl_cand_before(&h->e[m], &last))
            break;
        h->e[i] = h->e[m];
        i = m;
    }
    if (n)
        h->e[i] = last;
    return 0;
}

void rpl_cand_heap_free(rpl_cand_heap *h)
{
    free(h->e);
    memset(h, 0, sizeof *h);
}
