/* Internal: the relaxation operator of one level (Guskov, Sweldens & Schröder 1999 second-order
 * divided differences; ALGORITHMS.md §1; paper §3.1). Weights are computed once from a given
 * geometry (the reference frame restricted to the level) and then applied to any frame: the
 * synthesis loops that apply them are the decoder's hot path, so they live in flat CSR arrays.
 *
 * The divided-difference (flap) rule. An interior edge e = (j, k) (exactly two triangles,
 * j < k) has the flap {j, k, l1, l2}, its triangles' opposite corners l1, l2. With
 * L = |x_k - x_j|, A1, A2 the two (unsigned) triangle areas and s1, s2 the projections of
 * x_l1 - x_j, x_l2 - x_j on the edge direction (the hinge map unfolds the flap into a plane),
 *     D_e g = c_j g_j + c_k g_k + c_l1 g_l1 + c_l2 g_l2,
 *     c_l1 = L / A1,  c_l2 = L / A2,
 *     c_j = -((L - s1) / A1 + (L - s2) / A2),  c_k = -(s1 / A1 + s2 / A2),
 * which annihilates constants and linear functions on the unfolded flap. E2(i) are the
 * usable flaps containing i (at a manifold vertex: the spokes and the link edges of its
 * ring), and for j != i
 *     w_ij = -(sum_{e in E2(i)} c_{e,i} c_{e,j}) / (sum_{e in E2(i)} c_{e,i}^2),
 * where c_{e,v} sums the coefficients of the flap slots holding v. A flap is unusable when
 * a triangle has quality below params.min_quality (paper §3.1: bad-aspect triangles are
 * ignored) or area not above RPL_RELAX_EPS_AREA * L^2; boundary and non-manifold edges have
 * no flap.
 *
 * Two rows per vertex, one per subdivision phase:
 * - interp: what the interpolation phase (Gauss-Seidel, evens fixed) uses for odd vertices.
 *   Interior and non-manifold vertices: the smooth row. Manifold boundary vertices: the
 *   inverse edge-length weighted Laplacian restricted to the boundary (their two boundary
 *   neighbours, w proportional to 1 / |x_n - x_v|, i.e. w_next = d_prev / (d_next + d_prev)),
 *   so interpolated vertices stay on the boundary, and on a straight boundary exactly
 *   reproduce linear data; when both lengths are 0 the weights are 0.5 / 0.5.
 * - smooth: what the smoothing phase (Jacobi, editing mode) uses for every vertex: the
 *   divided-difference rule everywhere (boundary edges have no flap and are skipped).
 * Invariants: every non-empty row sums to 1 up to rounding (affine: translation invariant;
 * exact on linear data wherever the divided-difference rule applied, since every D_e
 * annihilates linear functions); a row never contains its own vertex; rows list each
 * neighbour once, in increasing index (a weight may be 0); every weight is finite. A vertex
 * left with no usable flap falls back to uniform weights 1/n over its 1-ring; a vertex with
 * no neighbours (isolated) has an empty row and never moves. Non-manifold vertices get
 * uniform 1-ring rows in both phases.
 *
 * Determinism: weights are computed in double in a fixed order with fixed thresholds
 * (ALGORITHMS.md §8), with only +, -, *, / and sqrt (correctly rounded in IEEE 754, so no
 * dependence on the C library): the same geometry gives the same bits on every build.
 */
#ifndef RPL_COMMON_RELAX_H
#define RPL_COMMON_RELAX_H

#include <stdint.h>

#include "common/topology.h"

/** Weight rules; stream headers name the rule. */
typedef enum rpl_relax_rule {
    RPL_RELAX_GSS99 = 0,   /**< isotropic second-order divided differences */
    RPL_RELAX_UNIFORM = 1, /**< geometry-free: uniform 1-ring rows everywhere and 0.5 / 0.5
                                boundary rows (for an I-frame, whose own geometry the
                                decoder does not have yet); every row counts as uniform */
    RPL_RELAX_BILATERAL = 2, /**< feature-preserving (anisotropic) divided differences: the
                                  energy sum_e phi_e (D_e g)^2 with an edge-stopping weight per
                                  flap from its dihedral angle, phi_e = 1 / (1 + (u_e /
                                  feature_sigma)^2), u_e = 1 - cos(angle between the flap's two
                                  triangle normals) (0 flat, 1 at a right-angle crease, 2 folded
                                  flat). Rows w_ij = -(sum phi c_i c_j) / (sum phi c_i^2): they
                                  still sum to 1 and reproduce linear data (each D_e does), and
                                  equal the GSS99 rows on a planar mesh. Boundary rows as GSS99. */
    RPL_RELAX_RULE_COUNT = 3,
} rpl_relax_rule;

/** Default feature_sigma of RPL_RELAX_BILATERAL: phi = 0.5 at u = 0.25 (a dihedral of about
 * 41 degrees); docs/pyramid.md has the measurements behind it. */
#define RPL_RELAX_DEFAULT_FEATURE_SIGMA 0.25

/** Default min_quality: skips only slivers (a flat triangle with apex ~175 deg, base angles
 * ~2.5 deg, or a needle with a ~1.7 deg angle); docs/pyramid.md explains the choice. */
#define RPL_RELAX_DEFAULT_MIN_QUALITY 0.05

/** Degenerate-flap guard: a flap of edge length L whose triangle areas A1 or A2 are not above
 * RPL_RELAX_EPS_AREA * L^2 is skipped whatever min_quality is (its coefficients L / A would be
 * meaningless or infinite). Fixed, like every threshold that picks a branch: the weights, and
 * so decoded bits, depend on it (ALGORITHMS.md §8). */
#define RPL_RELAX_EPS_AREA 1e-12

typedef struct rpl_relax_params {
    rpl_relax_rule rule;
    double min_quality; /**< triangle quality q = 4*sqrt(3)*area / (sum of squared edge
                             lengths), 1 for equilateral, 0 for degenerate; flaps with a
                             triangle of q < min_quality are skipped. 0 keeps every flap
                             that passes the RPL_RELAX_EPS_AREA guard. */
    double feature_sigma; /**< RPL_RELAX_BILATERAL's edge-stopping scale (> 0, finite);
                               ignored by the other rules */
    uint8_t interp_only;  /**< 0 (default): both phases' rows; 1: the interp rows only (the
                               smooth rows stay empty, all NULL; kind and the counts are still
                               set): for wavelet mode, which never smooths. The interp rows are
                               the same bits either way. Not a stream parameter. */
} rpl_relax_params;

/** How a vertex's smooth row was made (rpl_relax.kind). */
enum {
    RPL_RELAX_ROW_FLAP = 0,    /**< divided differences */
    RPL_RELAX_ROW_UNIFORM = 1, /**< fallback: no usable flap (sum of c_{e,i}^2 not > 0, or a
                                    weight not finite), or a non-manifold vertex */
    RPL_RELAX_ROW_EMPTY = 2,   /**< isolated vertex (empty ring) */
};

/** One phase's rows: row v is nbr[start[v] .. start[v+1]) with weights w[...]. */
typedef struct rpl_relax_rows {
    uint32_t *start; /**< nverts + 1 */
    uint32_t *nbr;
    double *w;
} rpl_relax_rows;

typedef struct rpl_relax {
    rpl_mem *mem;           /**< the arrays' allocation context (common/mem.h) */
    uint32_t nverts;
    rpl_relax_rows interp;
    rpl_relax_rows smooth;
    uint8_t *kind;          /**< nverts: RPL_RELAX_ROW_* of the smooth row */
    uint32_t flaps;         /**< interior edges whose flap was used */
    uint32_t skipped_flaps; /**< interior edges (two triangles) left out: a triangle below
                                 min_quality, or the RPL_RELAX_EPS_AREA guard */
    uint32_t uniform_rows;  /**< vertices whose smooth row is RPL_RELAX_ROW_UNIFORM
                                 (non-manifold ones included) */
} rpl_relax;

/** Default parameters: rule GSS99, min_quality RPL_RELAX_DEFAULT_MIN_QUALITY, feature_sigma
 * RPL_RELAX_DEFAULT_FEATURE_SIGMA, both phases' rows. */
void rpl_relax_default_params(rpl_relax_params *p);

/** Computes the weights of the mesh t with vertex positions xyz (3*nverts doubles; may be
 * NULL for RPL_RELAX_UNIFORM, which ignores it); p NULL means the defaults. r is zeroed
 * first; RPL_OK, RPL_ERR_INVALID_ARG (r or t NULL, xyz NULL for a geometric rule, an unknown
 * rule, min_quality negative or NaN, feature_sigma not positive and finite for BILATERAL) or
 * RPL_ERR_NOMEM (also when the rows' entries, 2 per ring entry, do not fit the uint32
 * offsets; then r holds nothing).
 * The result depends only on the set of triangles (not their order, corner rotation or
 * winding) and the positions: flaps are visited in ring order, each flap's coefficients are
 * computed once from its edge's lower-index endpoint. Linear time: one pass over triangles,
 * one over edges, one over vertices (each O(valence log valence) for the edge look-ups);
 * a few allocations, none per row. Thread-safe. */
int rpl_relax_build(rpl_relax *r, rpl_mem *mem, const rpl_topology *t, const double *xyz,
                    const rpl_relax_params *p);

/** rpl_relax_build() with rows only for the vertices v with want[v] nonzero (want: nverts
 * flags, NULL for every vertex): the others get empty rows and kind RPL_RELAX_ROW_EMPTY and
 * count in no total but flaps / skipped_flaps. A wanted vertex's rows are the same bits as
 * rpl_relax_build()'s. Wavelet mode reads only the odd vertices' interp rows: the codec
 * builds only those (memory and time). */
int rpl_relax_build_some(rpl_relax *r, rpl_mem *mem, const rpl_topology *t, const double *xyz,
                         const rpl_relax_params *p, const uint8_t *want);

/** Frees r's arrays and zeroes it; NULL is ignored. */
void rpl_relax_free(rpl_relax *r);

/** sum_j w_vj x_j of row v of rows, for 3-vectors (x is 3*nverts doubles); out = x_v's current
 * value when the row is empty. The one place the weighted sum is written, so that encoder and
 * decoder sum in the same order. */
static inline void rpl_relax_apply_row(const rpl_relax_rows *rows, uint32_t v, const double *x,
                                       double out[3])
{
    uint32_t a = rows->start[v], b = rows->start[v + 1];
    if (a == b) {
        const double *p = x + 3 * (size_t)v;
        out[0] = p[0];
        out[1] = p[1];
        out[2] = p[2];
        return;
    }
    double s0 = 0, s1 = 0, s2 = 0;
    for (uint32_t i = a; i < b; i++) {
        const double *p = x + 3 * (size_t)rows->nbr[i];
        double w = rows->w[i];
        s0 += w * p[0];
        s1 += w * p[1];
        s2 += w * p[2];
    }
    out[0] = s0;
    out[1] = s1;
    out[2] = s2;
}

#endif
