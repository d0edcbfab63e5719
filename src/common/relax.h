/* Internal: the relaxation operator of one level (Guskov, Sweldens & Schröder 1999 second-order
 * divided differences; ALGORITHMS.md §1; paper §3.1). Weights are computed once from a given
 * geometry (the reference frame restricted to the level) and then applied to any frame: the
 * synthesis loops that apply them are the decoder's hot path, so they live in flat CSR arrays.
 *
 * Two rows per vertex, one per subdivision phase:
 * - interp: what the interpolation phase (Gauss-Seidel, evens fixed) uses for odd vertices.
 *   Interior vertices: the divided-difference rule. Manifold boundary vertices: the inverse
 *   edge-length weighted Laplacian restricted to the boundary (their two boundary neighbours,
 *   w_i proportional to 1/|x_i - x_v|), so interpolated vertices stay on the boundary.
 * - smooth: what the smoothing phase (Jacobi, editing mode) uses for every vertex: the
 *   divided-difference rule everywhere (boundary edges have no flap and are skipped).
 * Invariants: every non-empty row sums to 1 (affine: translation invariant; exact on linear
 * data wherever the divided-difference rule applied); a row never contains its own vertex;
 * rows list neighbours in increasing index. Flaps with a triangle of very bad aspect ratio
 * (quality below params.min_quality) are left out (paper §3.1); a vertex left with no usable
 * flap falls back to uniform weights over its 1-ring; a vertex with no neighbours (isolated)
 * has an empty row and never moves. Non-manifold vertices get uniform 1-ring rows.
 *
 * Determinism: weights are computed in double in a fixed order with fixed thresholds
 * (ALGORITHMS.md §8): the same geometry gives the same bits on every build.
 */
#ifndef RPL_COMMON_RELAX_H
#define RPL_COMMON_RELAX_H

#include <stdint.h>

#include "common/topology.h"

/** Weight rules. The codec issue adds an anisotropic rule; stream headers will name the rule. */
typedef enum rpl_relax_rule {
    RPL_RELAX_GSS99 = 0, /**< isotropic second-order divided differences */
} rpl_relax_rule;

typedef struct rpl_relax_params {
    rpl_relax_rule rule;
    double min_quality; /**< triangle quality 4*sqrt(3)*area / (sum of squared edge lengths),
                             1 for equilateral; flaps with a triangle below it are skipped */
} rpl_relax_params;

/** How a vertex's smooth row was made (counted in rpl_relax.stats). */
enum {
    RPL_RELAX_ROW_FLAP = 0,    /**< divided differences */
    RPL_RELAX_ROW_UNIFORM = 1, /**< fallback: no usable flap, or non-manifold vertex */
    RPL_RELAX_ROW_EMPTY = 2,   /**< isolated vertex */
};

/** One phase's rows: row v is nbr[start[v] .. start[v+1]) with weights w[...]. */
typedef struct rpl_relax_rows {
    uint32_t *start; /**< nverts + 1 */
    uint32_t *nbr;
    double *w;
} rpl_relax_rows;

typedef struct rpl_relax {
    uint32_t nverts;
    rpl_relax_rows interp;
    rpl_relax_rows smooth;
    uint8_t *kind;        /**< nverts: RPL_RELAX_ROW_* of the smooth row */
    uint32_t skipped_flaps; /**< flaps left out for bad aspect ratio */
    uint32_t uniform_rows;  /**< vertices that fell back to uniform weights */
} rpl_relax;

/** Default parameters (rule GSS99, min_quality documented in docs/pyramid.md). */
void rpl_relax_default_params(rpl_relax_params *p);

/** Computes the weights of the mesh t with vertex positions xyz (3*nverts doubles).
 * r is zeroed first; RPL_OK, RPL_ERR_INVALID_ARG or RPL_ERR_NOMEM (then r holds nothing). */
int rpl_relax_build(rpl_relax *r, const rpl_topology *t, const double *xyz,
                    const rpl_relax_params *p);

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
        out[0] = x[3 * v];
        out[1] = x[3 * v + 1];
        out[2] = x[3 * v + 2];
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
