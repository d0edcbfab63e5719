/* Internal (encoder only): building a multilevel hierarchy by greedy edge contraction with
 * subset placement (paper §3.1; ALGORITHMS.md §3). The decoder never runs this: it rebuilds
 * hierarchies from their compact form (common/hierarchy.h).
 *
 * Each level removes a fixed fraction of the previous level's vertices by half-edge
 * collapses (a vertex v is contracted into a neighbouring cluster whose representative u
 * stays: subset placement) on the current level's mesh, cheapest first. Cost of a cluster C
 * with representative position p:
 *     E(C) = Q_planar(C)(p) + w_vertex * Q_vertex(C)(p) + w_boundary * Q_boundary(C)(p)
 * where Q_planar sums the area-weighted face quadrics of the members' original triangles,
 * Q_vertex sums |p - x_m|^2 over the members' original positions (Garland & Zhou 2005, k = 0),
 * Q_boundary the boundary constraint quadrics. A collapse costs E(A ∪ B) - E(A) - E(B).
 * Collapses that break the link condition, flip a triangle, or leave a triangle with a very
 * bad aspect ratio (when another choice exists) are refused. Deterministic: ties break by
 * vertex index.
 */
#ifndef RPL_ENCODE_DECIMATE_H
#define RPL_ENCODE_DECIMATE_H

#include "common/hierarchy.h"

typedef struct rpl_decimate_params {
    double remove_fraction;  /**< of each level's vertices removed per level (default 0.75) */
    uint32_t min_vertices;   /**< stop before a level would have fewer (default 32) */
    uint32_t max_levels;     /**< at most this many levels including M_0 (default 32) */
    double vertex_weight;    /**< w_vertex, relative to the planar quadric; defaults and their
                                  reasons in docs/pyramid.md */
    double boundary_weight;  /**< w_boundary */
    double min_aspect;       /**< triangle quality (see docs/pyramid.md) below which a collapse
                                  is refused when another exists */
    double corner_angle_deg; /**< boundary vertices whose boundary turns by more than this are
                                  corners, locked */
} rpl_decimate_params;

/** Fills p with the defaults. */
void rpl_decimate_default_params(rpl_decimate_params *p);

/** Statistics of a build, for `ripple pyramid` and benchmarks. */
typedef struct rpl_decimate_stats {
    uint32_t locked_vertices;  /**< non-manifold, unreferenced and corner vertices */
    uint64_t collapses;        /**< performed */
    uint64_t rejected_link, rejected_flip, rejected_aspect; /**< candidate rejections */
} rpl_decimate_stats;

/** Builds a hierarchy (zeroed first) on the geometry xyz (3*nverts floats: the reference
 * frame) of the connectivity tris. stats may be NULL. RPL_OK, RPL_ERR_INVALID_ARG, RPL_ERR_RANGE,
 * RPL_ERR_NOMEM. The result satisfies every invariant of common/hierarchy.h. */
int rpl_decimate(rpl_hierarchy *h, const uint32_t *tris, uint32_t ntris, uint32_t nverts,
                 const float *xyz, const rpl_decimate_params *p, rpl_decimate_stats *stats,
                 rpl_diag *diag);

#endif
