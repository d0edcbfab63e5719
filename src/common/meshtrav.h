/* Internal: the growing surface of the MESH payload's connectivity coder (common/meshcode.h),
 * shared by the encoder and the decoder: the triangles coded so far, their open half-edges
 * and the gate stack. Both sides make the same calls in the same order, so they hold the
 * same state at every symbol.
 *
 * Vertices are numbered in the order the traversal creates them (0, 1, ...). A triangle is
 * three distinct vertex ids; its half-edges are its three directed edges, half-edge c (a
 * corner id, 3 * triangle + k) running from corner k to corner k + 1 (mod 3). When a triangle
 * is added, each of its half-edges (x, y) either closes the most recent open half-edge
 * (y, x) — the two triangles are then neighbours — or becomes open itself. An open half-edge
 * is a border of the coded surface: the next triangle may be attached across it.
 *
 * Invariants:
 * - Every open half-edge is in three lists: its hash chain (keyed by (tail, head)), the
 *   out-list of its tail and the in-list of its head, each doubly linked with the most
 *   recently opened first. Closed half-edges are in none.
 * - The gate stack holds corners in the order they were opened (a corner is pushed once);
 *   closed ones are dropped lazily from the top, so the gate is always the most recently
 *   opened half-edge that is still open (depth first, as Edgebreaker).
 * - fan[v] counts the triangles added around v (saturating at 255).
 *
 * Hostile input costs bounded work: a twin lookup examines at most RPL_MT_PROBE chain
 * entries (a valid encoder's twin is always found within them: both sides apply the same
 * bound), a candidate lookup at most 2 list entries, a border walk at most RPL_MT_WALK steps.
 * Memory: at most 123 bytes per triangle of capacity (the triangles, 7 lists of a corner
 * each, the open flags, a hash table of at most 2 buckets a corner) and 9 per vertex,
 * allocated at init; adding a triangle never allocates. */
#ifndef RPL_COMMON_MESHTRAV_H
#define RPL_COMMON_MESHTRAV_H

#include <stddef.h>
#include <stdint.h>

#include "common/mem.h"

#define RPL_MT_NONE UINT32_MAX
/** Hash-chain entries a twin lookup examines. */
#define RPL_MT_PROBE 64u
/** Longest walk along a border (a split's third vertex). */
#define RPL_MT_WALK 128u

typedef struct rpl_mtrav {
    uint32_t nverts;   /**< vertex ids are < nverts */
    uint32_t cap;      /**< triangles that fit */
    uint32_t nv;       /**< vertices created so far */
    uint32_t nt;       /**< triangles added so far */
    uint32_t *tris;    /**< 3 * cap vertex ids */
    uint8_t *fan;      /**< nverts */
    uint8_t *open;     /**< 3 * cap: 1 while the half-edge is open */
    uint32_t *in_head, *out_head;  /**< nverts: the most recent open half-edge into / out of v */
    uint32_t *hnext, *hprev;       /**< 3 * cap: hash chains */
    uint32_t *inext, *iprev;       /**< 3 * cap: in-lists */
    uint32_t *onext, *oprev;       /**< 3 * cap: out-lists */
    uint32_t *bucket;  /**< hash heads, mask + 1 of them */
    uint32_t mask;
    uint32_t *stack;   /**< 3 * cap corners */
    uint32_t sp;
    rpl_mem *mem;      /**< the arrays' allocation context (common/mem.h) */
} rpl_mtrav;

/** Allocates t (zeroed first; its arrays from mem, NULL: the C heap) for nverts vertex ids
 * and cap triangles. RPL_OK or RPL_ERR_NOMEM (t then holds nothing). */
int rpl_mtrav_init(rpl_mtrav *t, rpl_mem *mem, uint32_t nverts, uint32_t cap);

void rpl_mtrav_free(rpl_mtrav *t);

/** The corner after c in its triangle. */
static inline uint32_t rpl_mt_next(uint32_t c)
{
    return c % 3 == 2 ? c - 2 : c + 1;
}

/** The most recently opened half-edge still open, or RPL_MT_NONE. */
uint32_t rpl_mtrav_gate(rpl_mtrav *t);

/** Closes open half-edge c without a neighbour (a border of the mesh). */
void rpl_mtrav_close(rpl_mtrav *t, uint32_t c);

/** Adds triangle (a, b, c) (distinct ids < nv; t->nt < t->cap), closing or opening its
 * half-edges and pushing the opened ones in corner order (so the one from c to a is the
 * next gate when it stays open). */
void rpl_mtrav_add(rpl_mtrav *t, uint32_t a, uint32_t b, uint32_t c);

/** The tail of the most recent open half-edge into p whose tail is not q, or RPL_MT_NONE:
 * the vertex that closes p's fan when a triangle is attached across the gate (p, q). */
uint32_t rpl_mtrav_left(const rpl_mtrav *t, uint32_t p, uint32_t q);

/** The head of the most recent open half-edge out of q whose head is not p, or
 * RPL_MT_NONE: the vertex that closes q's fan. */
uint32_t rpl_mtrav_right(const rpl_mtrav *t, uint32_t p, uint32_t q);

/** One step along the border: forward (dir 0) the head of the most recent open half-edge
 * out of u, backward (dir 1) the tail of the most recent one into u; RPL_MT_NONE when
 * there is none. */
uint32_t rpl_mtrav_step(const rpl_mtrav *t, uint32_t u, unsigned dir);

#endif
