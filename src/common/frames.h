/* Internal: local frames of the vertices of a mesh (paper §3.1; ALGORITHMS.md §5): the normal
 * is the average normal of the vertex's 1-ring triangles (the normalised sum of their
 * unnormalised normals), the first tangent one Loop-subdivision tangent of its 1-ring taken
 * from the canonical first neighbour (rpl_topology ring order), made orthogonal to the normal;
 * the second tangent completes a right-handed orthonormal frame.
 *
 * A frame is 9 doubles: n[3], t[3], b[3] with b = n x t. A detail d in local coordinates
 * (d_n, d_t, d_b) is the global vector d_n n + d_t t + d_b b; the local coordinates of a global
 * vector g are (g.n, g.t, g.b).
 *
 * Fallbacks, with fixed thresholds relative to the ring's squared edge lengths, so both sides
 * take the same branch (ALGORITHMS.md §8): a degenerate normal (zero-area ring) -> the Loop
 * normal t1 x t2, then +z; a degenerate tangent -> the direction to the first ring neighbour
 * projected off n, then the global axis least aligned with n, projected.
 * Isolated vertices get the identity frame (n = +z, t = +x, b = +y).
 *
 * The stencil (ring order and Loop tangent coefficients) depends only on connectivity and is
 * built once per level; computing frames for a frame's geometry is then one pass without
 * trigonometry or allocation.
 */
#ifndef RPL_COMMON_FRAMES_H
#define RPL_COMMON_FRAMES_H

#include <stdint.h>

#include "common/topology.h"

typedef struct rpl_frame_stencil {
    uint32_t nverts;
    uint32_t *start; /**< nverts + 1: vertex v's ring is ring[start[v] .. start[v+1]) */
    uint32_t *ring;  /**< neighbours in canonical CCW order (as rpl_topology) */
    double *tw;      /**< Loop tangent coefficient of each ring entry (t = sum tw_j (p_j - v)) */
    uint32_t *tri_start; /**< nverts + 1: v's triangles as corner pairs in tri_ab */
    uint32_t *tri_ab;    /**< for each triangle (v, a, b) around v: a, b (wound as the mesh) */
    uint8_t *flags;      /**< nverts: boundary / non-manifold / isolated (internal use) */
} rpl_frame_stencil;

/** Builds the stencil of mesh t (zeroed first). RPL_OK or RPL_ERR_NOMEM. */
int rpl_frame_stencil_build(rpl_frame_stencil *s, const rpl_topology *t);

/** Frees s and zeroes it; NULL is ignored. */
void rpl_frame_stencil_free(rpl_frame_stencil *s);

/** Frames of every vertex for positions xyz (3*nverts doubles) into frames (9*nverts). No
 * allocation; deterministic. */
void rpl_frames_compute(const rpl_frame_stencil *s, const double *xyz, double *frames);

/** Frame of one vertex (the same computation). */
void rpl_frame_of(const rpl_frame_stencil *s, const double *xyz, uint32_t v, double frame[9]);

#endif
