/* Internal: the payload of the MESH chunk (docs/bitstream.md, "MESH payload"), decoder side.
 * The encoder side is src/encode/payload_write.h.
 *
 * Head: u32 vertices, u32 triangles, u8 flags. Two forms follow it:
 *
 * - flags 0: the first form (v1). One zstd frame (its content size in the frame header) and
 *   nothing after it. The content is, per triangle t in order, a varint code:
 *     0      then three varints zigzag(t0 - p0), zigzag(t1 - t0), zigzag(t2 - t0), where p0
 *            is corner 0 of triangle t-1 (0 for t = 0);
 *     k > 0  (k <= 3 * RPL_MESH_EDGE_WINDOW) an edge reference: a = (k-1) / 3, r = (k-1) % 3;
 *            (x, y) is the a-th most recent directed edge of the triangles before t (each
 *            triangle pushes (t0,t1), (t1,t2), (t2,t0) in that order; a < their number);
 *            t[r] = y, t[(r+1)%3] = x, and one varint zigzag(t[(r+2)%3] - x) follows.
 *   Varints are unsigned LEB128, canonical (no redundant final 0x00), the code at most 2
 *   bytes, an index delta at most ceil(bits(2 * (vertices - 1)) / 7) bytes (1 when that is
 *   0). Every index < vertices. Nothing follows the last triangle. Triangle order, corner
 *   order and winding are the user's, kept exactly.
 * - flags with RPL_MESH_FLAG_CODED: the coded form (v2): u32 n, the bytes of the coded
 *   stream; u32 nuvs when UVS; u32 polygons and u32 fanned when POLYGONS; then the n bytes of
 *   one range-coder stream, the end of the payload, consumed exactly (common/meshcode.h has
 *   its sections). What the flags say about the order:
 *     ORDER | LABELS           vertex order, triangle order and corner rotation the input's;
 *     LABELS                   vertex order the input's, triangles (and rotations) the
 *                              encoder's, winding kept;
 *     RENUMBERED | LABELS      vertex and triangle order the encoder's, the input id of every
 *                              vertex carried;
 *     RENUMBERED               the same without the input ids.
 *   Other combinations, and the reserved bits 6 and 7, are invalid. */
#ifndef RPL_COMMON_PAYLOAD_MESH_H
#define RPL_COMMON_PAYLOAD_MESH_H

#include <stddef.h>
#include <stdint.h>

#include <ripple/common.h>
#include <ripple/mesh.h>

#include "common/mem.h"

/* MESH flags. */
#define RPL_MESH_FLAG_UVS 0x01u        /**< texture coordinates (coded form only) */
#define RPL_MESH_FLAG_CODED 0x02u      /**< the range-coded form; clear: v1, all flags 0 */
#define RPL_MESH_FLAG_ORDER 0x04u      /**< the input's triangle order and corner rotation */
#define RPL_MESH_FLAG_LABELS 0x08u     /**< the input id of every vertex */
#define RPL_MESH_FLAG_RENUMBERED 0x10u /**< the stream's vertex order is the encoder's */
#define RPL_MESH_FLAG_POLYGONS 0x20u   /**< polygon counts (and marks, with ORDER) */
#define RPL_MESH_FLAGS_KNOWN 0x3fu

/** The head of a MESH payload. */
typedef struct rpl_mesh_head {
    uint32_t nverts, ntris;
    uint8_t flags;
    uint32_t coded_size;      /**< coded form: bytes of the range-coder stream */
    uint32_t nuvs;            /**< UVS: texture coordinates */
    uint32_t npolys, nfanned; /**< POLYGONS: faces of the input, and how many were fanned */
    size_t size;              /**< bytes of the head (9, or 13 .. 25) */
} rpl_mesh_head;

/** 1 when flags (a coded form's) is a valid combination. */
static inline int rpl_mesh_flags_valid(uint8_t flags)
{
    if (!(flags & RPL_MESH_FLAG_CODED))
        return flags == 0;
    if (flags & ~RPL_MESH_FLAGS_KNOWN)
        return 0;
    if (flags & RPL_MESH_FLAG_ORDER)
        return (flags & RPL_MESH_FLAG_LABELS) && !(flags & RPL_MESH_FLAG_RENUMBERED);
    return (flags & (RPL_MESH_FLAG_LABELS | RPL_MESH_FLAG_RENUMBERED)) != 0;
}

/** Parses the head of a MESH payload: RPL_OK; RPL_ERR_TRUNCATED (too short); RPL_ERR_FORMAT
 * (an invalid flag combination, reserved bits; diag names the byte). Does not check the
 * counts against limits. Used by the decoder and by ripple info. */
int rpl_mesh_head_parse(rpl_mesh_head *hd, const uint8_t *buf, size_t size, rpl_diag *diag);

/** A decoded MESH payload: the connectivity in the stream's order. */
typedef struct rpl_stream_mesh {
    rpl_mesh mesh;          /**< tris (and uvs, tri_uvs, poly_start, npolys, nfanned) in the
                                 stream's order */
    uint32_t *vertex_ids;   /**< RENUMBERED with LABELS: the input id of every stream vertex
                                 (nverts entries); else NULL */
    uint8_t flags;          /**< the head's flags */
    rpl_mem *mem;           /**< the context the arrays came from (common/mem.h) */
} rpl_stream_mesh;

/** Releases everything m owns (to m->mem) and zeroes it; NULL is ignored. */
void rpl_stream_mesh_free(rpl_stream_mesh *m);

/** Releases the arrays of a mesh whose arrays came from mem (one taken out of an
 * rpl_stream_mesh) and zeroes it; NULL is ignored. With mem NULL, rpl_mesh_free(). */
void rpl_payload_mesh_free(rpl_mesh *m, rpl_mem *mem);

/** How many recent directed edges an edge reference can reach. */
#define RPL_MESH_EDGE_WINDOW 256u

/* Helpers shared by the MESH and HIER payload codecs. */

/** Zigzag: 0, -1, 1, -2, ... -> 0, 1, 2, 3, ...; d in (-2^32, 2^32). */
static inline uint64_t rpl_zigzag(int64_t d)
{
    return d >= 0 ? (uint64_t)d << 1 : (((uint64_t)(-(d + 1))) << 1) | 1u;
}

static inline int64_t rpl_unzigzag(uint64_t z)
{
    return (z & 1u) ? -(int64_t)(z >> 1) - 1 : (int64_t)(z >> 1);
}

/** Appends v as an unsigned LEB128 varint at p (room for 10 bytes); returns the bytes. */
static inline size_t rpl_put_varint(uint8_t *p, uint64_t v)
{
    size_t n = 0;
    while (v >= 0x80) {
        p[n++] = (uint8_t)(v | 0x80);
        v >>= 7;
    }
    p[n++] = (uint8_t)v;
    return n;
}

/** Decodes a MESH payload (either form) into m (zeroed first; its arrays, the scratch and
 * zstd's context from mem, NULL: the C heap: m->mem). Safe on hostile input: the
 * counts are checked against lim (NULL: the defaults; texture coordinates against 3 *
 * max_triangles, as the OBJ reader's) before anything is allocated; v1's zstd content size is capped by the most
 * the triangles can take and decompression writes into a buffer of exactly that size; the
 * coded form's work and memory are linear in the counts (common/meshcode.h). Does not check
 * topology (degenerate or duplicate triangles are the user's and kept).
 * @return RPL_OK; RPL_ERR_TRUNCATED (the head is incomplete, or the range-coder stream
 *         ends early); RPL_ERR_LIMIT (a count over lim); RPL_ERR_FORMAT (an invalid flag
 *         combination, a bad zstd frame, a content size that does not match the triangle
 *         count, a bad varint or symbol, an index out of range (diag names the triangle and
 *         corner), bytes after the frame or the range-coder stream); RPL_ERR_INVALID_ARG;
 *         RPL_ERR_NOMEM. On failure m holds nothing. diag->byte is the payload offset of the
 *         field that failed when known. */
int rpl_payload_mesh_read(rpl_stream_mesh *m, rpl_mem *mem, const uint8_t *buf, size_t size,
                          const rpl_limits *lim, rpl_diag *diag);

#endif
