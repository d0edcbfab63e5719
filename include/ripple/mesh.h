/* ripple: the shared connectivity of an animation, and a report on its topology.
 *
 * An animation is one triangle mesh (this header) plus a sequence of frames, each a full set
 * of vertex positions, xyz interleaved as float: frame[3*v + c]. Vertex order is the user's
 * and is never changed by ripple.
 */
#ifndef RIPPLE_MESH_H
#define RIPPLE_MESH_H

#include "common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Triangle connectivity, with the texture coordinates of the source when it had any.
 * A mesh filled by a ripple function owns its arrays; release them with rpl_mesh_free(). */
typedef struct rpl_mesh {
    uint32_t nverts;   /**< vertices per frame */
    uint32_t ntris;    /**< triangles */
    uint32_t *tris;    /**< 3*ntris vertex indices, counter-clockwise = front */
    uint32_t nuvs;     /**< texture coordinates (0 when the source had none) */
    float *uvs;        /**< 2*nuvs (u, v) pairs, or NULL */
    uint32_t *tri_uvs; /**< 3*ntris indices into uvs, parallel to tris, or NULL when any
                            corner of the source lacked one */
    uint32_t npolys;   /**< faces in the source (before triangulation) */
    uint32_t nfanned;  /**< of those, polygons of more than 3 sides that were split into
                            a fan of triangles around their first corner */
    uint8_t uv_decimals; /**< > 0: every texture coordinate is a decimal with this many
                              digits after the point (its source wrote them so; writers print
                              them that way); 0: not known */
    uint8_t *poly_start; /**< ntris flags, 1 where a face of the source starts (its other
                              triangles follow it: the fan (c0, c1, c2), (c0, c2, c3), ...),
                              or NULL when unknown (then every triangle is a face) */
} rpl_mesh;

/** Releases the arrays of m and zeroes it. NULL and an already freed mesh are ignored. */
RPL_API void rpl_mesh_free(rpl_mesh *m);

/** What the topology of a triangle mesh looks like. Non-manifold input is reported, never
 * rejected: later stages lock such vertices. Counts are over the triangle list as given. */
typedef struct rpl_mesh_report {
    uint32_t vertices;              /**< nverts */
    uint32_t triangles;             /**< ntris */
    uint32_t edges;                 /**< distinct undirected edges */
    uint32_t boundary_edges;        /**< edges with exactly one triangle */
    uint32_t boundary_loops;        /**< closed chains of boundary half-edges */
    uint32_t components;            /**< connected components over the triangles */
    int64_t euler;                  /**< V - E + F, V counting referenced vertices only */
    uint32_t nonmanifold_edges;     /**< edges with three or more triangles */
    uint32_t nonmanifold_vertices;  /**< vertices whose triangles form more than one fan, or
                                         that lie on a non-manifold edge */
    uint32_t inconsistent_edges;    /**< edges whose two triangles traverse them the same way */
    uint32_t degenerate_triangles;  /**< a repeated vertex index, or zero area at the
                                         positions given (when positions were given) */
    uint32_t duplicate_triangles;   /**< triangles with the same vertex set as an earlier one */
    uint32_t unreferenced_vertices; /**< vertices no triangle uses */
    uint32_t coincident_vertices;   /**< vertices whose position another vertex has exactly
                                         (a coincident pair counts 2; when positions were
                                         given) */
} rpl_mesh_report;

/** Analyses the topology of a triangle list.
 *
 * @param tris      3*ntris vertex indices, each < nverts (else RPL_ERR_RANGE)
 * @param positions 3*nverts coordinates of one frame, or NULL to skip the geometric checks
 *                  (zero-area triangles, coincident vertices)
 * @param report    filled on success
 * @return RPL_OK, RPL_ERR_INVALID_ARG, RPL_ERR_RANGE, RPL_ERR_LIMIT (more than 715827882
 *         triangles, or nverts == UINT32_MAX) or RPL_ERR_NOMEM.
 * Allocates temporary memory (linear in the mesh size) and frees it before returning.
 * Thread-safe. Linear time (no comparison sort). */
RPL_API int rpl_mesh_analyze(const uint32_t *tris, uint32_t ntris, uint32_t nverts,
                             const float *positions, rpl_mesh_report *report);

#ifdef __cplusplus
}
#endif

#endif /* RIPPLE_MESH_H */
