/* Internal: the range-coded MESH payload (docs/bitstream.md, "MESH payload", coded form):
 * one walker for both sides (common/rcio.h), so the encoder and the decoder cannot disagree
 * on a symbol. The payload head is in common/payload_mesh.h; this codes what follows it.
 *
 * Sections, in order, in one range-coder stream:
 *   1. Connectivity: a traversal of the triangles (common/meshtrav.h) that numbers the
 *      vertices in the order it meets them. Each step takes the gate (the most recently
 *      opened border half-edge (p, q)): a bin says whether a triangle lies across it; if
 *      not, the half-edge is a border of the mesh and is closed. Else the triangle is
 *      (q, p, w) and a symbol says what w is: a new vertex (C), the vertex closing p's fan
 *      (L), the one closing q's fan (R), or another vertex (S: its distance along the border
 *      from q or p, or its id). Contexts: the previous symbol and the number of triangles
 *      already around p and q (the valence, unknown to the decoder, makes a fan close: this
 *      is what the contexts learn). When no gate is left a triangle starts afresh (a new
 *      component): three corners, each new or an explicit id. Triangles with a repeated
 *      corner are coded last, in the same way.
 *   2. Labels (flag LABELS): the input id of every vertex. The ids of unreferenced vertices
 *      (gaps), then for each other input id in increasing order the vertex that has it: an
 *      index among the unlabelled neighbours of the vertices labelled just before (most
 *      input orders walk the surface), or an escape and its traversal id relative to the
 *      previous one's.
 *   3. Triangle order (flag ORDER): the input's triangles in order, each its first corner
 *      (an index among candidates: the previous triangle's corners, the smallest id with
 *      triangles left, the next ids, recent corners; or an escape and the id relative to the
 *      previous first corner) and which of that vertex's remaining triangles, rotated to
 *      start there, it is (the ones sharing an edge with the previous triangle first).
 *   4. Texture coordinates (flag UVS): their values in the input's order (exact: decimal
 *      integers when every value is one, else the float bits) as differences from the
 *      previous one, then each corner's index: its vertex's last index, another one of its
 *      vertex's indices, a fresh index (relative to the last fresh one) or any index.
 *   5. Polygons (flags POLYGONS and ORDER): for every triangle after the first, whether it
 *      starts a polygon of the input (the others continue a fan).
 *
 * Everything is bounded: the traversal makes at most 4 * triangles steps, every candidate
 * list and walk has a fixed cap, so decoding is linear in vertices + triangles + texture
 * coordinates whatever the bytes say; memory is allocated once from the head's counts. */
#ifndef RPL_COMMON_MESHCODE_H
#define RPL_COMMON_MESHCODE_H

#include <stddef.h>
#include <stdint.h>

#include <ripple/common.h>
#include <ripple/mesh.h>

#include "common/payload_mesh.h"
#include "common/rcio.h"

/** The walker's contexts, at most (meshcode.c checks it): for the decoder's memory model
 * (src/decode/memory.c). */
#define RPL_MESHCODE_CTX_BYTES 32768u

/** Codes (io->encoding: src is the input) or decodes (src NULL) the coded part of a MESH
 * payload whose head is hd (flags with RPL_MESH_FLAG_CODED and a valid combination, counts
 * within the caller's limits). Fills *out (zeroed first; its arrays, and the walker's, from
 * mem, NULL: the C heap; free with rpl_stream_mesh_free()):
 * the stream mesh the decoder gets — when encoding, the same, plus out->vertex_ids always
 * (the input id of every stream vertex) when the order is not the input's.
 * Encoding: src must match hd (counts, texture coordinates present when UVS, poly_start
 * when POLYGONS and ORDER); the rounds and orders are the encoder's choice per the flags.
 * @return RPL_OK; RPL_ERR_FORMAT (decoding: a symbol that leads outside the structure; diag
 *         names the section, triangle, vertex or corner); RPL_ERR_INVALID_ARG (encoding:
 *         src does not match hd); RPL_ERR_NOMEM. The caller checks the range decoder's own
 *         errors (a truncated stream) and its exact end afterwards. On failure out holds
 *         nothing. */
int rpl_meshcode(const rpl_rc_io *io, const rpl_mesh_head *hd, const rpl_mesh *src,
                 rpl_mem *mem, rpl_stream_mesh *out, rpl_diag *diag);

#endif
