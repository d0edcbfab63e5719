/* Internal: the payload of the MESH chunk (docs/bitstream.md, "MESH payload"), decoder side.
 * The encoder side is src/encode/payload_write.h.
 *
 *   u32 vertices, u32 triangles, u8 flags (bit 0: texture coordinates follow; not supported
 *   yet, so a decoder rejects it; bits 1..7 reserved, must be 0), then one zstd frame (its
 *   content size in the frame header) and nothing after it. The content is, per triangle t
 *   in order, a varint code:
 *     0      then three varints zigzag(t0 - p0), zigzag(t1 - t0), zigzag(t2 - t0), where p0
 *            is corner 0 of triangle t-1 (0 for t = 0);
 *     k > 0  (k <= 3 * RPL_MESH_EDGE_WINDOW) an edge reference: a = (k-1) / 3, r = (k-1) % 3;
 *            (x, y) is the a-th most recent directed edge of the triangles before t (each
 *            triangle pushes (t0,t1), (t1,t2), (t2,t0) in that order; a < their number);
 *            t[r] = y, t[(r+1)%3] = x, and one varint zigzag(t[(r+2)%3] - x) follows.
 *   Varints are unsigned LEB128, canonical (no redundant final 0x00), the code at most 2
 *   bytes, an index delta at most ceil(bits(2 * (vertices - 1)) / 7) bytes (1 when that is
 *   0). Every index < vertices. Nothing follows the last triangle. Triangle order, corner
 *   order and winding are the user's, kept exactly. The encoder picks the most recent
 *   matching edge over the three rotations (explicit when none is in the window). */
#ifndef RPL_COMMON_PAYLOAD_MESH_H
#define RPL_COMMON_PAYLOAD_MESH_H

#include <stddef.h>
#include <stdint.h>

#include <ripple/common.h>
#include <ripple/mesh.h>

#include "common/mem.h"

/** MESH flag bit 0: texture coordinates follow (reserved for later; rejected today). */
#define RPL_MESH_FLAG_UVS 0x01u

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

/** Decodes a MESH payload into m (zeroed first): nverts, ntris and tris, allocated from mem
 * (NULL: the C heap, then rpl_mesh_free() releases it; else rpl_payload_mesh_free()) as is
 * the scratch, zstd's context included; no texture coordinates (uvs, tri_uvs NULL). Safe on
 * hostile input: the counts are checked against lim (NULL: the defaults) and against the zstd frame's content size, itself capped
 * by the most the triangles can take, before anything is allocated; decompression writes
 * into a buffer of exactly that size. Does not check topology (degenerate or duplicate
 * triangles are the user's and kept).
 * @return RPL_OK; RPL_ERR_TRUNCATED (the 9-byte head is incomplete); RPL_ERR_LIMIT (a count
 *         over lim); RPL_ERR_UNSUPPORTED (texture coordinates); RPL_ERR_FORMAT (a reserved
 *         flag, a bad zstd frame, a content size that does not match the triangle count,
 *         a bad varint, an index >= vertices (diag names the triangle and corner), bytes
 *         after the frame or after the last index); RPL_ERR_INVALID_ARG; RPL_ERR_NOMEM. On failure m holds
 *         nothing. diag->byte is the payload offset of the field that failed when known. */
int rpl_payload_mesh_read(rpl_mesh *m, rpl_mem *mem, const uint8_t *buf, size_t size,
                          const rpl_limits *lim, rpl_diag *diag);

/** Releases the arrays of a mesh rpl_payload_mesh_read() made with mem, and zeroes it. */
void rpl_payload_mesh_free(rpl_mesh *m, rpl_mem *mem);

#endif
