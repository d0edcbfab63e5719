/* Internal: two triangle lists compared as the same surface: the same oriented triangles in
 * any order, each from any of its corners (what a stream that let the triangle order go,
 * RPL_MESH_ORDER_VERTICES / AUTO, decodes to). Used by `ripple eval` and the tests. */
#ifndef RPL_COMMON_TRISETS_H
#define RPL_COMMON_TRISETS_H

#include <stdint.h>

/** The corner (0, 1, 2) of triangle t (3 vertex ids) that holds its smallest id, the first
 * of equal ones: where rpl_tris_same_set() starts each triangle, the winding kept. */
static inline unsigned rpl_tri_first_corner(const uint32_t *t)
{
    return t[1] < t[0] ? (t[2] < t[1] ? 2 : 1) : (t[2] < t[0] ? 2 : 0);
}

/** Compares the n triangles of a and b (3 n vertex ids each) as multisets, a triangle taken
 * from its smallest id with the winding kept. Allocates 24 n bytes for the time of the call.
 * @param missing NULL, or when they differ receives the index of the first triangle of b
 *                that a lacks, or n when a has each of them (the counts differ).
 * @return 1 the same, 0 not, RPL_ERR_NOMEM. Thread-safe. */
int rpl_tris_same_set(const uint32_t *a, const uint32_t *b, uint32_t n, uint32_t *missing);

#endif
