/* Internal: STED, the spatio-temporal edge difference (Vasa & Skala 2011), in the form of the
 * peer harness (eval.py Reference.evaluate_py); docs/metrics.md has the definitions.
 *
 * Spatial part, per vertex v and frame: the edges around v are the distinct edges of the
 * triangles incident to v (its spokes and the edges opposite it). For each such edge with
 * original length l > floor, a = |l' - l| / l and the weight is l; the vertex's value is the
 * weighted standard deviation of a. Edges with l <= floor have weight 0 (they would divide by
 * ~0); a vertex with no weighted edge contributes 0. The mean over all vertex-frames is sted_s.
 *
 * Temporal part, per vertex and pair of consecutive frames: a virtual edge of length
 * t = sqrt(|p(f+1) - p(f)|^2 + dt^2), dt the mean original edge length; the value is
 * |t' - t| / t, averaged over V * (F - 1) terms.
 */
#ifndef RPL_METRICS_STED_H
#define RPL_METRICS_STED_H

#include <stdint.h>

#include "common/topology.h"
#include "metrics/ksum.h"

/** For each vertex, the edges of the triangles around it, in CSR form. */
typedef struct rpl_vertex_edges {
    uint32_t nverts;
    uint32_t *start; /**< nverts+1 */
    uint32_t *edges; /**< edge ids of vertex v: edges[start[v] .. start[v+1]), ascending,
                          each once */
} rpl_vertex_edges;

/** Builds ve (zeroed first) from t's vertex-triangle lists and triangle edges, in time
 * linear in the mesh (plus a sort of each vertex's ~12 edges). Returns RPL_OK or
 * RPL_ERR_NOMEM; on failure ve holds nothing to free. */
int rpl_vertex_edges_build(rpl_vertex_edges *ve, const rpl_topology *t);

/** Frees ve's arrays and zeroes it; NULL is ignored. */
void rpl_vertex_edges_free(rpl_vertex_edges *ve);

/** Adds the length of every edge (edge_v, 2*nedges vertex ids) at positions pos to sum. */
void rpl_edge_lengths_add(const uint32_t *edge_v, uint32_t nedges, const float *pos,
                          rpl_ksum *sum);

/** Adds the spatial STED values of one frame (one per vertex, 0 for a vertex without a
 * weighted edge) to sum. orig / dec: 3*nverts positions; floor: the edge-length floor
 * (1e-6 dt); scratch: 2*nedges doubles. Exact zero when dec equals orig, and when dec is orig
 * under a transform that keeps every edge length bit-identical (e.g. a 90-degree rotation). */
void rpl_sted_spatial_add(const rpl_vertex_edges *ve, const uint32_t *edge_v, uint32_t nedges,
                          const float *orig, const float *dec, double floor, double *scratch,
                          rpl_ksum *sum);

/** Adds the temporal STED values of the frame pair (orig_prev -> orig, dec_prev -> dec) of
 * nverts vertices to sum. A vertex whose original temporal edge has length 0 (only possible
 * when dt = 0) adds 0 if the decoded one is 0 too, else increments *infinite (an infinite
 * relative change). */
void rpl_sted_temporal_add(uint32_t nverts, const float *orig_prev, const float *orig,
                           const float *dec_prev, const float *dec, double dt, rpl_ksum *sum,
                           uint64_t *infinite);

#endif
