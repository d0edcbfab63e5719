/* Internal (editing): regions of the surface for brushes and embossing (paper §4.1, §4.2),
 * and the grayscale images that give their magnitudes.
 *
 * A region is a set of finest vertices, each with coordinates (s, t) in [-1, 1]^2:
 * - planar: the vertices within Euclidean distance radius of a centre vertex c on a frame,
 *   projected onto c's tangent plane: s = (x - x_c).t_c / radius, t = (x - x_c).b_c / radius
 *   with F0_c = (n_c, t_c, b_c) the finest frame of c (edit/engine.h). Euclidean, not
 *   geodesic: keep the radius below the distance to other folds of the surface;
 * - texture: the vertices whose texture coordinates (the first corner using the vertex)
 *   fall in the rectangle [u0, u1] x [v0, v1], mapped linearly onto [-1, 1]^2.
 * An image (rpl_edit_image, ripple/edit.h) covers [-1, 1]^2: s = -1 is its left column,
 * t = +1 its top row.
 *
 * Ownership: every function fills caller-owned output or a struct it documents; nothing is
 * kept. Thread-safe (given distinct outputs).
 */
#ifndef RPL_EDIT_REGION_H
#define RPL_EDIT_REGION_H

#include <stdint.h>

#include <ripple/edit.h>
#include <ripple/mesh.h>

#include "edit/engine.h"

/** Bilinear sample at (s, t) in [-1, 1]^2 (clamped). */
double rpl_edit_image_sample(const rpl_edit_image *im, double s, double t);

typedef struct rpl_edit_region {
    uint32_t n;
    uint32_t *vert;  /**< n, strictly increasing */
    double *st;      /**< 2 * n */
    double *normal;  /**< 3 * n: F0 normal of each vertex on the region's frame */
} rpl_edit_region;

void rpl_edit_region_free(rpl_edit_region *r);

/** Planar region of frame f (r zeroed first). RPL_OK, RPL_ERR_RANGE (centre or frame; diag
 * names it), RPL_ERR_INVALID_ARG (radius not positive and finite), RPL_ERR_NOMEM. */
int rpl_edit_region_planar(rpl_edit_region *r, rpl_edit_engine *ed, uint32_t f, uint32_t centre,
                           double radius, rpl_diag *diag);

/** Texture region (r zeroed first); normals from frame f. RPL_ERR_UNSUPPORTED when the mesh
 * has no texture coordinates, RPL_ERR_INVALID_ARG (an empty rectangle), RPL_ERR_NOMEM. */
int rpl_edit_region_uv(rpl_edit_region *r, rpl_edit_engine *ed, const rpl_mesh *mesh, uint32_t f,
                       const double rect[4], rpl_diag *diag);

/** The falloff's magnitude at (s, t) (rpl_edit_falloff, ripple/edit.h: rho = |(s, t)|, 0
 * outside the disc). */
double rpl_edit_falloff_eval(rpl_edit_falloff f, double s, double t);

#endif
