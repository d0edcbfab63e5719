/* Internal (encoder only): building a multilevel hierarchy by greedy edge contraction with
 * subset placement (paper §3.1; ALGORITHMS.md §3). The decoder never runs this: it rebuilds
 * hierarchies from their compact form (common/hierarchy.h).
 *
 * Each level removes a fixed fraction of the previous level's vertices by half-edge
 * collapses (a vertex v is contracted into a neighbouring cluster whose representative u
 * stays: subset placement) on the current level's mesh, cheapest first; the fraction is
 * taken of every connected component on its own (per_component), so a mesh of many pieces
 * goes down piece by piece, each to a tetrahedron's 4 vertices at least. Cost of a cluster C
 * with representative position p:
 *     E(C) = Q_planar(C)(p) + w_vertex * abar * Q_vertex(C)(p) + w_boundary * Q_boundary(C)(p)
 * where Q_planar sums the area-weighted face quadrics of the members' original triangles,
 * Q_vertex sums |p - x_m|^2 over the members' original positions (Garland & Zhou 2005, k = 0),
 * Q_boundary the boundary constraint quadrics (each boundary edge's perpendicular plane,
 * weighted by its squared length), abar the mean triangle area of the input (so that
 * w_vertex is scale-free: every term is in length^4). Members are M_0 vertices: a level-k
 * cluster's quadric sums those of every input vertex below it. A collapse of v (cluster B)
 * into u (cluster A) costs
 *     E(A ∪ B)(x_u) - E(A)(x_u) - E(B)(x_v) = Q_B(x_u) - Q_B(x_v)
 * (the increase of the level's total error), plus a shape penalty when it creates a
 * triangle of quality below 0.5: quality_weight * abar * |x_u - x_v|^2 * (0.5 - q) / 0.5.
 *
 * Refused: collapses that break the link condition or the boundary rules, lower a valence
 * below 3 (2 on a boundary) or raise one above max_valence, turn a surviving triangle's
 * normal too far (min_normal_cos; with facing, also make it face against the input's normals
 * at its corners), or create a triangle of quality (4 sqrt(3) area / sum of squared edges, 1
 * for equilateral) below min_aspect unless it is no worse than the worst triangle it
 * replaces. Locked (never removed): the input's non-manifold and unreferenced vertices,
 * boundary corners, and the neighbours of non-manifold vertices (so a non-manifold vertex's
 * star never changes). A component that cannot reach its quota (no valid collapse left)
 * takes no part in later levels; levels stop at max_levels, when the next one would keep
 * fewer than min_vertices at the quotas, or when no component can go on (a level that
 * removes nothing is not added). Deterministic: ties break by (cost, v, u).
 * docs/pyramid.md ("Hierarchy") gives the reasons for every default.
 */
#ifndef RPL_ENCODE_DECIMATE_H
#define RPL_ENCODE_DECIMATE_H

#include "common/hierarchy.h"
#include "common/topology.h"
#include "encode/quadric.h"

typedef struct rpl_decimate_params {
    double remove_fraction;  /**< of each level's vertices removed per level (default 0.75):
                                  the next level keeps ceil((1 - f) * n) */
    uint32_t min_vertices;   /**< stop before a level would have fewer (default 32) */
    uint32_t max_levels;     /**< at most this many levels including M_0 (default 32) */
    double vertex_weight;    /**< w_vertex, relative to the planar quadric, in units of the
                                  mean input triangle area (default 1) */
    double boundary_weight;  /**< w_boundary (default 100) */
    double min_aspect;       /**< triangle quality below which a collapse is refused unless
                                  it improves on what it replaces (default 0.2) */
    double corner_angle_deg; /**< boundary vertices whose boundary turns by more than this
                                  (in the reference frame) are corners, locked (default 120:
                                  spikes; rectangles keep their corners by the boundary
                                  quadrics) */
    uint32_t max_valence;    /**< a collapse may not raise a vertex's valence above this
                                  (default 16) */
    double min_normal_cos;   /**< flip test: a surviving triangle's new normal must make an
                                  angle with its old one whose cosine is above this
                                  (default 0.2, about 78 degrees) */
    double quality_weight;   /**< weight of the shape penalty (default 1; 0 disables) */
    uint32_t facing;         /**< 1: the flip test's facing rule (a surviving triangle faces
                                  the side the input faces at its corners, the sum of their
                                  unit normals); 0 (default): only the per-step turn limit.
                                  The rule refused most collapses on thin shells (their
                                  rim normals cancel) and cost rate on every shared
                                  sequence (docs/pyramid.md) */
    uint32_t per_component;  /**< 1 (default): every connected component has its own quota
                                  per level (remove_fraction of its vertices, down to a
                                  tetrahedron's 4) and a component that misses it takes no
                                  further part, while the others go on; 0: one quota for the
                                  whole level (the components in the greedy order of their
                                  costs), and the first level that misses it is the last */
} rpl_decimate_params;

/** Fills p with the defaults. */
void rpl_decimate_default_params(rpl_decimate_params *p);

/** Statistics of a build, for `ripple pyramid` and benchmarks. Rejections count candidate
 * evaluations (a candidate can be evaluated several times). */
typedef struct rpl_decimate_stats {
    uint32_t locked_vertices;  /**< non-manifold, unreferenced and corner vertices of the
                                    input (neighbours of non-manifold ones not counted) */
    uint64_t collapses;        /**< performed */
    uint64_t rejected_link, rejected_flip, rejected_aspect; /**< candidate rejections: link
                                    condition and boundary rules; flip test (including new
                                    zero-area triangles); aspect ratio */
    uint64_t rejected_valence; /**< candidate rejections for valence */
    uint32_t dropped_levels;   /**< levels discarded because their topology report differed
                                    from the input's (the build then ends there): a safety
                                    net that only a bug can trigger, so always 0 */
} rpl_decimate_stats;

/** Builds a hierarchy (zeroed first) on the geometry xyz (3*nverts floats: the reference
 * frame) of the connectivity tris. stats may be NULL. Returns RPL_OK; RPL_ERR_INVALID_ARG
 * (NULL arguments, a parameter out of range), RPL_ERR_RANGE (a triangle index >= nverts),
 * RPL_ERR_NONFINITE (a coordinate; diag names the vertex), RPL_ERR_LIMIT (more triangles or
 * vertices than rpl_topology accepts), RPL_ERR_NOMEM; on failure h holds nothing. The result
 * satisfies every invariant of common/hierarchy.h. O(n log n) time; allocations per level,
 * none per collapse except heap growth. Thread-safe (no shared state). */
int rpl_decimate(rpl_hierarchy *h, const uint32_t *tris, uint32_t ntris, uint32_t nverts,
                 const float *xyz, const rpl_decimate_params *p, rpl_decimate_stats *stats,
                 rpl_diag *diag);

/* The building blocks rpl_decimate() uses on its reference frame, shared with the hierarchy
 * adapter (encode/adapt.h) so that it measures and locks exactly as the build did. All are
 * pure functions of their arguments (thread-safe); arrays are the caller's. */

/** Lock bits of rpl_decimate_locks(). */
enum {
    RPL_LOCK_KEEP = 2,     /**< never removed: stays even on every level */
    RPL_LOCK_NOTARGET = 4, /**< non-manifold: never takes part in a collapse at all */
};

/** P (3*nverts) = xyz minus its bounding-box midpoint, in double; returns the squared
 * bounding-box diagonal. */
double rpl_decimate_center(const float *xyz, uint32_t nverts, double *P);

/** rpl_decimate_center() by the version among flags & rpl_cpu_flags() (common/kernels.h; 0:
 * the C reference; every version the same doubles: tests/test_kernels.c). */
double rpl_decimate_center_with(unsigned flags, const float *xyz, uint32_t nverts, double *P);

/** lock[v] (t->nverts entries) = the RPL_LOCK_* bits of input vertex v: non-manifold
 * (KEEP | NOTARGET), unreferenced and boundary corners at the centred positions P (KEEP), 0
 * otherwise. Returns the number of locked vertices. */
uint32_t rpl_decimate_locks(const rpl_topology *t, const double *P, const rpl_decimate_params *p,
                            uint8_t *lock);

/** Q[v] (t->nverts entries, overwritten) = input vertex v's planar + boundary + vertex
 * quadric at the centred positions P (t built from tris); diag2 from rpl_decimate_center().
 * Returns the mean triangle area (the abar of the cost). */
double rpl_decimate_quadrics(const rpl_topology *t, const uint32_t *tris, uint32_t ntris,
                             const double *P, const rpl_decimate_params *p, double diag2,
                             rpl_quadric *Q);

/** rpl_decimate_quadrics() by the version among flags & rpl_cpu_flags() (common/kernels.h;
 * 0: the C reference; RPL_CPU_AVX2: the face quadrics in vectors, the same doubles bit for
 * bit: tests/test_kernels.c). */
double rpl_decimate_quadrics_with(unsigned flags, const rpl_topology *t, const uint32_t *tris,
                                  uint32_t ntris, const double *P, const rpl_decimate_params *p,
                                  double diag2, rpl_quadric *Q);

/** Triangle quality 4 sqrt(3) area / (sum of squared edge lengths): 1 for an equilateral
 * triangle, 0 for a degenerate one. */
double rpl_decimate_quality(const double *p0, const double *p1, const double *p2);

/** VN (3*nverts) = unit area-weighted vertex normals at P (0 where undefined). */
void rpl_decimate_normals(const uint32_t *tris, uint32_t ntris, uint32_t nverts,
                          const double *P, double *VN);

/** rpl_decimate_normals() by the version among flags & rpl_cpu_flags() (common/kernels.h;
 * 0: the C reference; RPL_CPU_AVX2: AVX2, the same doubles bit for bit: tests/test_kernels.c). */
void rpl_decimate_normals_with(unsigned flags, const uint32_t *tris, uint32_t ntris,
                               uint32_t nverts, const double *P, double *VN);

#endif
