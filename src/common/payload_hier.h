/* Internal: the payload of the HIER chunk (docs/bitstream.md, "HIER payload"), decoder side:
 * the first block's multilevel hierarchy (common/hierarchy.h) in an entropy-coded form of
 * its canonical compact form. The encoder side is src/encode/payload_write.h.
 *
 *   u32 nlevels (1 .. RPL_HIER_MAX_LEVELS), then one zstd frame whose content is, for each
 *   step k = 1 .. nlevels-1 (nf = vertices of level k-1, known to the decoder):
 *     varint nc                      vertices of level k, 1 <= nc < nf
 *     nf varints s, one per level-(k-1) vertex x in order, with r = the number of
 *       representatives before x (in the canonical numbering the i-th representative in
 *       vertex order has parent i, so a representative always has parent r):
 *         s = 0   parent[x] = r and x is its cluster's representative
 *         s = 1   parent[x] = r, not the representative
 *         s >= 2  e = unzigzag(s - 2), parent[x] = r + (e < 0 ? e : e + 1) (!= r), not the
 *                 representative
 *       each parent < nc, and after the last vertex r == nc.
 *   Varints are unsigned LEB128 of at most 5 bytes, value < 2^32. Nothing follows the frame
 *   or the last step inside it. The frame's window is at most 2^23 bytes.
 *
 * The coded form: u32 nlevels | RPL_HIER_CODED << 8, u32 n, then n bytes of one range-coder
 * stream holding the steps (common/hiercode.h), the end of the payload. */
#ifndef RPL_COMMON_PAYLOAD_HIER_H
#define RPL_COMMON_PAYLOAD_HIER_H

#include <stddef.h>
#include <stdint.h>

#include <ripple/common.h>

#include "common/hierarchy.h"

/** The first u32 of the coded form: nlevels | RPL_HIER_CODED << 8. */
#define RPL_HIER_CODED 1u

/** Most levels (M_0 included) a HIER payload may carry: bounds the decoding work to
 * RPL_HIER_MAX_LEVELS passes over the vertices whatever the input. */
#define RPL_HIER_MAX_LEVELS 64u

/** zstd window log the HIER decoder accepts at most (memory bound of its stream decoder). */
#define RPL_HIER_WINDOW_LOG_MAX 23

/** The reader's own state (its decompression buffer included; payload_hier.c checks it):
 * for the decoder's memory model (src/decode/memory.c). */
#define RPL_HIER_READER_BYTES 17408u

/** Rebuilds a hierarchy (zeroed first; its arrays, the reader's scratch and zstd's context
 * from mem, NULL: the C heap) from a HIER payload and the input connectivity (from the MESH
 * chunk). Safe on hostile input: decompresses as a stream through a fixed buffer
 * (memory O(nverts0) plus the zstd window, at most 2^RPL_HIER_WINDOW_LOG_MAX bytes), and
 * builds each level with rpl_hierarchy_push_level(), whose checks apply. Accepts exactly
 * the canonical form (the one the writer produces). Topology is not checked
 * (rpl_hierarchy_validate() does that).
 * @return RPL_OK; RPL_ERR_TRUNCATED (the payload or the frame ends early); RPL_ERR_FORMAT
 *         (diag names the level and vertex: a bad level count or size, a parent out of
 *         range, a cluster without a representative, a bad zstd frame, a bad varint,
 *         trailing bytes); RPL_ERR_RANGE (a triangle index >= nverts0);
 *         RPL_ERR_INVALID_ARG; RPL_ERR_NOMEM. On failure h holds nothing. */
int rpl_payload_hier_read(rpl_hierarchy *h, rpl_mem *mem, const uint8_t *buf, size_t size,
                          const uint32_t *tris0, uint32_t ntris0, uint32_t nverts0,
                          rpl_diag *diag);

/** The caller's say on each level of a hierarchy being read, once its size is known and
 * before anything is allocated for it: level k (>= 1) has nverts vertices and will have at
 * most ntris_bound triangles (level k - 1's count). RPL_OK to go on; a negative code stops
 * the read and is its result, with diag filled by the callback (the reader sets diag->byte
 * to where it is in the payload when the callback left it -1). */
typedef int (*rpl_hier_level_check)(void *user, uint32_t k, uint32_t nverts,
                                    uint32_t ntris_bound, rpl_diag *diag);

/** rpl_payload_hier_read() with check (may be NULL) called for each level (the decoder's
 * level-size and memory checks). */
int rpl_payload_hier_read_checked(rpl_hierarchy *h, rpl_mem *mem, const uint8_t *buf,
                                  size_t size, const uint32_t *tris0, uint32_t ntris0,
                                  uint32_t nverts0, rpl_hier_level_check check, void *user,
                                  rpl_diag *diag);

#endif
