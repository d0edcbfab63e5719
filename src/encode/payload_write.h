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

/** Writes the MESH payload of the connectivity tris (3*ntris indices < nverts, kept in
 * order and winding) into *out (malloc'd, caller frees), *size bytes. RPL_OK,
 * RPL_ERR_INVALID_ARG (NULL arguments), RPL_ERR_RANGE (an index >= nverts),
 * RPL_ERR_NOMEM, RPL_ERR_LIMIT (zstd failed: no other cause is known). */
int rpl_payload_mesh_write(const uint32_t *tris, uint32_t ntris, uint32_t nverts,
                           uint8_t **out, size_t *size);

/** Writes the HIER payload of h (a valid hierarchy: canonical numbering, as built by
 * rpl_decimate() or read back) into *out (malloc'd, caller frees). RPL_OK,
 * RPL_ERR_INVALID_ARG (NULL arguments, no level, a hierarchy whose numbering is not
 * canonical), RPL_ERR_LIMIT (more than RPL_HIER_MAX_LEVELS levels), RPL_ERR_NOMEM. */
int rpl_payload_hier_write(const rpl_hierarchy *h, uint8_t **out, size_t *size);

/** Codes the transition from hierarchy `from` to `to` (same levels and level sizes; the
 * formats' rules in common/transition.h) into *out (malloc'd, caller frees), *size bytes, a
 * range-coder stream. Verifies that decoding it gives `to` exactly. RPL_OK,
 * RPL_ERR_INVALID_ARG (NULL arguments, different level counts or sizes), RPL_ERR_NOMEM. */
int rpl_transition_write(const rpl_hierarchy *from, const rpl_hierarchy *to, uint8_t **out,
                         size_t *size);

#endif
