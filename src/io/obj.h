/* Internal: the OBJ text parser. It works on a memory buffer (the fuzz target calls it on
 * raw bytes) and needs no terminator: every read is bounded by len.
 *
 * A connectivity file (rpl_obj_parse) gives the mesh and its positions; a later file of a
 * sequence (rpl_obj_parse_frame) gives positions only and must repeat the first file's faces
 * exactly (same corners, same order, same polygon boundaries). */
#ifndef RPL_IO_OBJ_H
#define RPL_IO_OBJ_H

#include <stddef.h>
#include <stdint.h>

#include <ripple/mesh.h>

/** One parsed OBJ file. */
typedef struct rpl_obj {
    rpl_mesh mesh;       /**< triangles (faces fanned), uvs when every corner had a vt, and
                              poly_start (1 where a triangle begins a new face), which with
                              tris pins down the exact face list for sequence checks */
    float *xyz;          /**< 3 * mesh.nverts positions, in file order */
} rpl_obj;

/** Parses text[0..len) into o (zeroed first). name is used in messages; frame >= 0 is added
 * to them (and to diag->frame) when the file is a frame of a sequence.
 * Limits: max_vertices (v lines), max_triangles (after fanning), and 3 * max_triangles for vt
 * lines; lim must be resolved (no zero fields).
 * Errors: RPL_ERR_FORMAT, RPL_ERR_RANGE, RPL_ERR_NONFINITE, RPL_ERR_LIMIT, RPL_ERR_EMPTY (no
 * statements, no vertices, or no faces), RPL_ERR_NOMEM. On failure o holds nothing. */
int rpl_obj_parse(rpl_obj *o, const char *text, size_t len, const char *name, int64_t frame,
                  const rpl_limits *lim, rpl_diag *diag);

/** Parses a later file of a sequence: its positions into xyz (3 * ref->mesh.nverts floats),
 * checking that it has ref's vertex count and exactly ref's faces (else RPL_ERR_MISMATCH,
 * naming ref_name). Texture coordinates are checked for syntax and range only. Does not
 * allocate. */
int rpl_obj_parse_frame(const rpl_obj *ref, const char *ref_name, const char *text, size_t len,
                        const char *name, int64_t frame, float *xyz, rpl_diag *diag);

/** Frees what o owns and zeroes it; NULL is ignored. */
void rpl_obj_free(rpl_obj *o);

#endif
