/* Internal: the mesh topology every later stage (hierarchy, relaxation, local frames,
 * metrics) walks. Built once from the triangle list in linear time (no comparison sort:
 * counting passes, marker arrays, one hash table for coincident positions), with uint32
 * arrays throughout.
 *
 * Invariants after a successful rpl_topology_build():
 * - Edges are the distinct undirected vertex pairs of the triangles, edge_v[2e] < edge_v[2e+1],
 *   sorted by (edge_v[2e], edge_v[2e+1]). The edges whose smaller vertex is v are
 *   edge_start[v] .. edge_start[v+1] (so rpl_topology_find_edge() is a search in one bucket).
 * - tri_edge[3t + c] is the edge between corners c and (c+1)%3 of triangle t.
 * - Vertex v's triangles are vt[vt_start[v] .. vt_start[v+1]), in increasing triangle id.
 * - Vertex v's neighbours are ring[ring_start[v] .. ring_start[v+1]), each once: the ring
 *   length is v's number of edges. For a manifold vertex (flag RPL_VF_NONMANIFOLD clear) they
 *   are in counter-clockwise order (the order in which a walk around v crosses its
 *   triangles, each triangle (v, a, b) as wound taking a before b): an interior vertex starts
 *   at its lowest-numbered neighbour (the canonical first neighbour), and consecutive
 *   neighbours a, b (cyclically) always have the triangle (v, a, b); a boundary vertex starts
 *   at the neighbour whose edge has v's fan on its counter-clockwise side (the triangle
 *   (v, ring[first], x) exists) and ends at the other boundary neighbour, so it has one more
 *   neighbour than triangles. A non-manifold vertex lists its neighbours sorted by index,
 *   with no geometric order. Rings depend only on the set of triangles and their winding,
 *   never on the order of the triangle list or the rotation of a triangle's corners.
 * - Triangles with a repeated corner (degenerate by index) are left out of edges, rings,
 *   vertex-triangle lists, boundary loops and components; they are counted in the report.
 *   Triangles of zero area (positions given) and duplicate triangles stay in the structure:
 *   they are topologically valid; duplicates make non-manifold edges, which is reported.
 *
 * Definitions (the report's counts follow these):
 * - A vertex is non-manifold (RPL_VF_NONMANIFOLD) when it lies on an edge with three or more
 *   triangles, or its triangles do not form a single consistently oriented fan: a pinch
 *   (bowtie, two cones), or an edge at v whose two triangles traverse it the same way (the
 *   oriented fan breaks there, so no CCW walk exists). Unreferenced vertices are never
 *   non-manifold. report.nonmanifold_vertices counts the flagged vertices.
 * - Boundary edges have one triangle. Boundary loops are chains of boundary half-edges, each
 *   half-edge taken in the direction its one triangle traverses it, so the surface is on the
 *   left (seen from the front side): an outer rim runs counter-clockwise, a hole clockwise.
 *   At a manifold boundary vertex v the loop arrives from ring's last neighbour and leaves to
 *   ring's first. At a vertex with several boundary fans (a pinch) the loop arriving along a
 *   fan's last edge leaves along the same fan's first edge ("follow the boundary within the
 *   same fan"), found by rotating through that fan's triangles: the loops are those of the
 *   surface with each pinch vertex split into one vertex per fan (this is what matches the
 *   shared data sets' reports; walking-cat has 2 loops this way, 3 crossing fans). Where no
 *   such rotation exists (non-manifold edges, inconsistent orientation) the remaining
 *   arrivals and departures at the vertex are paired in increasing neighbour index. So loops
 *   too depend only on the set of triangles. Every boundary half-edge is in exactly one loop.
 *   Only in inconsistently oriented or non-manifold meshes can a chain fail to close; such an
 *   open chain still counts as a loop. loop_verts holds the tail vertex of each half-edge of
 *   a loop in order (a closed loop's last vertex connects back to its first), so
 *   loop_start[nloops] == report.boundary_edges. Open chains come first, in order of their
 *   first edge id; then closed loops in order of their lowest edge id, each starting with the
 *   tail of that edge.
 * - Components are the classes of non-degenerate triangles connected through shared
 *   vertices (two fans touching at a pinch vertex are one component), numbered in order of
 *   their lowest triangle id.
 * - Euler characteristic V - E + F with V the referenced vertices (used by a non-degenerate
 *   triangle) and F the triangles that are not degenerate by index.
 * - Degenerate triangles: a repeated corner index, or (positions given) a cross product of
 *   the edge vectors, computed in double, that is exactly zero. A triangle that is both is
 *   counted once (the area test is only made on triangles with three distinct corners).
 * - Duplicate triangles: triangles with three distinct corners whose vertex set equals that
 *   of a lower-numbered triangle, in either orientation (three copies count two).
 * - Inconsistent edges: edges with exactly two triangles that traverse them in the same
 *   direction (edges with three or more triangles are counted as non-manifold instead).
 * - Unreferenced vertices (RPL_VF_UNREFERENCED): used by no triangle with distinct corners.
 * - Coincident vertices (RPL_VF_COINCIDENT, positions given): every vertex whose position has
 *   exactly the bit pattern of another vertex's (after -0.0 -> +0.0), so a pair counts two.
 *   This is the "vertices sharing a position" count of the shared data sets' reports.
 */
#ifndef RPL_COMMON_TOPOLOGY_H
#define RPL_COMMON_TOPOLOGY_H

#include <ripple/mesh.h>

#include "common/mem.h"

/** Per-vertex flags. */
enum {
    RPL_VF_BOUNDARY = 1,     /**< on a boundary edge */
    RPL_VF_NONMANIFOLD = 2,  /**< on a non-manifold edge, or its triangles do not form one
                                  consistently oriented fan (see above) */
    RPL_VF_UNREFERENCED = 4, /**< no (non-degenerate) triangle uses it */
    RPL_VF_COINCIDENT = 8,   /**< another vertex has exactly its position (positions given) */
};

/** Largest inputs rpl_topology_build() accepts (so that 6*ntris and nverts+1 fit uint32 and
 * UINT32_MAX stays free as the "none" marker). */
#define RPL_TOPOLOGY_MAX_TRIANGLES 715827882u /* floor((2^32 - 2) / 6) */
#define RPL_TOPOLOGY_MAX_VERTICES 0xFFFFFFFEu

typedef struct rpl_topology {
    rpl_mem *mem;          /**< the arrays' allocation context (common/mem.h) */
    uint32_t nverts, ntris;
    const uint32_t *tris;  /**< borrowed: 3*ntris, must outlive the topology */

    uint32_t nedges;
    uint32_t *edge_v;      /**< 2*nedges */
    uint32_t *edge_ntris;  /**< triangles per edge: 1 boundary, 2 interior, >2 non-manifold */
    uint32_t *edge_start;  /**< nverts+1: edges with smaller vertex v are [edge_start[v],
                                edge_start[v+1]) */
    uint32_t *tri_edge;    /**< 3*ntris; UINT32_MAX for the edges of degenerate triangles */

    uint32_t *vt_start;    /**< nverts+1 */
    uint32_t *vt;          /**< triangle ids */
    uint32_t *ring_start;  /**< nverts+1 */
    uint32_t *ring;        /**< neighbour vertex ids, 2*nedges in all */
    uint8_t *vflags;       /**< nverts, RPL_VF_* */

    uint32_t nloops;       /**< boundary loops */
    uint32_t *loop_start;  /**< nloops+1 */
    uint32_t *loop_verts;  /**< the vertices of each loop in order along the boundary */

    uint32_t ncomponents;
    uint32_t *tri_component; /**< ntris: component id, UINT32_MAX for degenerate triangles */

    rpl_mesh_report report;
} rpl_topology;

/** Builds t (zeroed first) from a triangle list, its arrays from mem (NULL: the C heap),
 * kept for rpl_topology_free(); positions (3*nverts) may be NULL and only
 * feed the geometric counts of the report (zero-area triangles, coincident vertices) and
 * RPL_VF_COINCIDENT. ntris == 0 is valid (every vertex unreferenced).
 * Returns RPL_OK, RPL_ERR_RANGE (an index >= nverts), RPL_ERR_INVALID_ARG (t NULL, or tris
 * NULL with ntris > 0), RPL_ERR_LIMIT (above RPL_TOPOLOGY_MAX_*) or RPL_ERR_NOMEM; on
 * failure t is zeroed and holds nothing to free. Linear time and memory; a few allocations.
 * Thread-safe (no shared state). */
int rpl_topology_build(rpl_topology *t, rpl_mem *mem, const uint32_t *tris, uint32_t ntris,
                       uint32_t nverts, const float *positions);

/** Frees everything t owns and zeroes it; NULL is ignored. */
void rpl_topology_free(rpl_topology *t);

/** Frees t's boundary loops and components (loop_start, loop_verts and tri_component become
 * NULL; nloops, ncomponents and the report keep their counts): what only reports and the
 * hierarchy's checks read, not the operators built on a topology (relaxation rows, start
 * plans, frame stencils). For a topology kept for later builds (memory). NULL is ignored. */
void rpl_topology_drop_loops(rpl_topology *t);

/** The edge id of the undirected edge {a, b}, or UINT32_MAX when there is none (binary
 * search in the bucket of min(a, b)). */
uint32_t rpl_topology_find_edge(const rpl_topology *t, uint32_t a, uint32_t b);

/** Vertex v's ring (see the invariants) and its length in *n. */
static inline const uint32_t *rpl_topology_ring(const rpl_topology *t, uint32_t v, uint32_t *n)
{
    *n = t->ring_start[v + 1] - t->ring_start[v];
    return t->ring + t->ring_start[v];
}

/** The neighbours of a manifold boundary vertex v along its boundary: the loop leaves v
 * towards *next (ring's first) and arrives from *prev (ring's last). Returns 0 and leaves
 * them unset when v is not a manifold boundary vertex. */
static inline int rpl_topology_boundary_neighbours(const rpl_topology *t, uint32_t v,
                                                   uint32_t *next, uint32_t *prev)
{
    if ((t->vflags[v] & (RPL_VF_BOUNDARY | RPL_VF_NONMANIFOLD)) != RPL_VF_BOUNDARY)
        return 0;
    *next = t->ring[t->ring_start[v]];
    *prev = t->ring[t->ring_start[v + 1] - 1];
    return 1;
}

#endif
