/* Internal: the mesh topology every later stage (hierarchy, relaxation, local frames,
 * metrics) walks. Built once from the triangle list in linear time.
 *
 * Invariants after a successful rpl_topology_build():
 * - Edges are the distinct undirected vertex pairs of the triangles, edge_v[2e] < edge_v[2e+1],
 *   sorted by (edge_v[2e], edge_v[2e+1]).
 * - tri_edge[3t + c] is the edge between corners c and (c+1)%3 of triangle t.
 * - Vertex v's triangles are vt[vt_start[v] .. vt_start[v+1]).
 * - Vertex v's neighbours are ring[ring_start[v] .. ring_start[v+1]). For a manifold vertex
 *   (flag RPL_VF_NONMANIFOLD clear) they are in counter-clockwise order (the order in which a
 *   walk around v crosses its triangles, each triangle (v, a, b) as wound taking a before b):
 *   an interior vertex starts at its lowest-numbered neighbour (the canonical first
 *   neighbour); a boundary vertex starts at the neighbour whose edge has v's fan on its
 *   counter-clockwise side and ends at the other boundary neighbour, so it has one more
 *   neighbour than triangles. A non-manifold vertex lists its neighbours sorted by index,
 *   with no geometric order.
 * - Triangles with a repeated corner (degenerate by index) are left out of edges, rings,
 *   vertex-triangle lists and components; they are counted in the report.
 */
#ifndef RPL_COMMON_TOPOLOGY_H
#define RPL_COMMON_TOPOLOGY_H

#include <ripple/mesh.h>

/** Per-vertex flags. */
enum {
    RPL_VF_BOUNDARY = 1,     /**< on a boundary edge */
    RPL_VF_NONMANIFOLD = 2,  /**< on a non-manifold edge, or its triangles form several fans */
    RPL_VF_UNREFERENCED = 4, /**< no (non-degenerate) triangle uses it */
};

typedef struct rpl_topology {
    uint32_t nverts, ntris;
    const uint32_t *tris;  /**< borrowed: 3*ntris, must outlive the topology */

    uint32_t nedges;
    uint32_t *edge_v;      /**< 2*nedges */
    uint32_t *edge_ntris;  /**< triangles per edge: 1 boundary, 2 interior, >2 non-manifold */
    uint32_t *tri_edge;    /**< 3*ntris; UINT32_MAX for the edges of degenerate triangles */

    uint32_t *vt_start;    /**< nverts+1 */
    uint32_t *vt;          /**< triangle ids */
    uint32_t *ring_start;  /**< nverts+1 */
    uint32_t *ring;        /**< neighbour vertex ids */
    uint8_t *vflags;       /**< nverts, RPL_VF_* */

    uint32_t nloops;       /**< boundary loops */
    uint32_t *loop_start;  /**< nloops+1 */
    uint32_t *loop_verts;  /**< the vertices of each loop in order along the boundary */

    uint32_t ncomponents;
    uint32_t *tri_component; /**< ntris: component id, UINT32_MAX for degenerate triangles */

    rpl_mesh_report report;
} rpl_topology;

/** Builds t (zeroed first) from a triangle list; positions (3*nverts) may be NULL and only
 * feed the geometric counts of the report. Returns RPL_OK, RPL_ERR_RANGE (an index >= nverts),
 * RPL_ERR_INVALID_ARG or RPL_ERR_NOMEM; on failure t holds nothing to free. */
int rpl_topology_build(rpl_topology *t, const uint32_t *tris, uint32_t ntris, uint32_t nverts,
                       const float *positions);

/** Frees everything t owns and zeroes it; NULL is ignored. */
void rpl_topology_free(rpl_topology *t);

#endif
