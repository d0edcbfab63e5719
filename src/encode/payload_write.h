/* Internal (encoder only): writing the MESH and HIER chunk payloads and hierarchy transitions
 * (docs/bitstream.md, "MESH payload", "HIER payload", "Transitions"; the formats are in
 * common/payload_mesh.h, common/payload_hier.h and common/transition.h). Deterministic: the same input gives the same bytes (zstd level
 * 19, single-threaded, no checksum: the container's chunk CRC covers the payload). */
#ifndef RPL_ENCODE_PAYLOAD_WRITE_H
#define RPL_ENCODE_PAYLOAD_WRITE_H

#include <stddef.h>
#include <stdint.h>

#include <ripple/common.h>

#include "common/hierarchy.h"
#include "common/payload_mesh.h"

/** Writes the MESH payload of m into *out (malloc'd, caller frees), *size bytes: the
 * connectivity, and the texture coordinates (m->tri_uvs set) and polygon marks
 * (m->poly_start, or the counts m->npolys / m->nfanned) when m has them. `order`
 * (RPL_MESH_ORDER_*, encoder.h) says what the payload may change: the writer tries every
 * form that keeps at least that much of the input's order (the first form too, when m has
 * neither texture coordinates nor polygons) and keeps the smallest, on a tie the one that
 * changes the most (the order asked for: a renumbered form with the input ids costs what the
 * form keeping the vertex order does); RPL_MESH_ORDER_AUTO is KEEP for a mesh with polygons
 * (faces fanned into several triangles), else VERTICES. It then decodes its own output and checks that it is
 * what it coded.
 * @param sm NULL, or receives what the decoder will get (free with rpl_stream_mesh_free()),
 *           with vertex_ids (the input id of every stream vertex) set whenever the stream's
 *           vertex order is not the input's, even when the payload does not carry them.
 * @return RPL_OK, RPL_ERR_INVALID_ARG (NULL arguments, a bad order; a self-check that
 *         failed), RPL_ERR_RANGE (an index >= nverts or >= nuvs), RPL_ERR_NOMEM,
 *         RPL_ERR_LIMIT (more than 3 texture coordinates a triangle; zstd failed). */
int rpl_payload_mesh_write(const rpl_mesh *m, unsigned order, uint8_t **out, size_t *size,
                           rpl_stream_mesh *sm);

/** rpl_payload_mesh_write() of one form: `form` is 0 (the first form: m must have neither
 * texture coordinates nor polygons) or RPL_MESH_FLAG_CODED with a valid combination of the
 * order flags (ORDER, LABELS, RENUMBERED; texture coordinates and polygons are added from
 * m). For measurements and tests; the same checks and errors. */
int rpl_payload_mesh_write_form(const rpl_mesh *m, uint8_t form, uint8_t **out, size_t *size,
                                rpl_stream_mesh *sm);

/** Writes the HIER payload of h (a valid hierarchy: canonical numbering, as built by
 * rpl_decimate() or read back) into *out (malloc'd, caller frees): the smaller of its two
 * forms (the coded one checked by decoding it; the first one on a tie). RPL_OK,
 * RPL_ERR_INVALID_ARG (NULL arguments, no level, a hierarchy whose numbering is not
 * canonical), RPL_ERR_LIMIT (more than RPL_HIER_MAX_LEVELS levels), RPL_ERR_NOMEM. */
int rpl_payload_hier_write(const rpl_hierarchy *h, uint8_t **out, size_t *size);

/** rpl_payload_hier_write() of one form: the first (zstd, coded 0) or the coded one (coded
 * 1; h needs 2 levels or more). For measurements and tests; the same errors. */
int rpl_payload_hier_write_form(const rpl_hierarchy *h, int coded, uint8_t **out, size_t *size);

/** Codes the transition from hierarchy `from` to `to` (same levels and level sizes; the
 * formats' rules in common/transition.h) into *out (malloc'd, caller frees), *size bytes, a
 * range-coder stream. Verifies that decoding it gives `to` exactly. RPL_OK,
 * RPL_ERR_INVALID_ARG (NULL arguments, different level counts or sizes), RPL_ERR_NOMEM. */
int rpl_transition_write(const rpl_hierarchy *from, const rpl_hierarchy *to, uint8_t **out,
                         size_t *size);

#endif
