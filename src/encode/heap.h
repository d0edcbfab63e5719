/* Internal (encoder only): the min-heap of candidate collapses of decimation.
 *
 * An entry proposes the half-edge collapse v -> u at a cost; stamp is v's version when the
 * entry was made, so a caller invalidates all of v's older entries at once by bumping v's
 * version (lazy deletion: stale entries are skipped when popped). Entries are ordered by
 * (cost, v, u): a strict total order on distinct proposals, so the pop order (and with it
 * the decimation) does not depend on the order of the pushes. Stamps do not take part: two
 * entries with the same (cost, v, u) are the same proposal.
 */
#ifndef RPL_ENCODE_HEAP_H
#define RPL_ENCODE_HEAP_H

#include <stddef.h>
#include <stdint.h>

typedef struct rpl_cand {
    double cost;
    uint32_t v, u, stamp;
} rpl_cand;

typedef struct rpl_cand_heap {
    rpl_cand *e;
    size_t n, cap;
} rpl_cand_heap;

/** a before b: (cost, v, u) lexicographically. Costs are never NaN (callers drop those). */
static inline int rpl_cand_before(const rpl_cand *a, const rpl_cand *b)
{
    if (a->cost != b->cost)
        return a->cost < b->cost;
    if (a->v != b->v)
        return a->v < b->v;
    return a->u < b->u;
}

/** Pushes c; 0, or -1 when growing the array failed (the heap is unchanged). */
int rpl_cand_heap_push(rpl_cand_heap *h, const rpl_cand *c);

/** Pops the first entry into *c; 0, or -1 when the heap is empty. */
int rpl_cand_heap_pop(rpl_cand_heap *h, rpl_cand *c);

/** Empties the heap, keeping its memory. */
static inline void rpl_cand_heap_clear(rpl_cand_heap *h)
{
    h->n = 0;
}

/** Frees the array and zeroes h. */
void rpl_cand_heap_free(rpl_cand_heap *h);

#endif
