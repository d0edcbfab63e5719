/* The MESH chunk payload, encoder side (encode/payload_write.h, common/payload_mesh.h). */
#include "encode/payload_write.h"

#include <stdlib.h>
#include <string.h>

#include <zstd.h>

#include "common/payload_mesh.h"

#define PAYLOAD_ZSTD_LEVEL 19

#define EDGE_HASH_SIZE 4096u

static size_t edge_hash(uint32_t x, uint32_t y)
{
    uint64_t k = ((uint64_t)x << 32 | y) * 0x9E3779B97F4A7C15ull;
    return (size_t)(k >> 52); /* 12 bits */
}

static void put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

int rpl_payload_mesh_write(const uint32_t *tris, uint32_t ntris, uint32_t nverts,
                           uint8_t **out, size_t *size)
{
    if (!out || !size || (!tris && ntris))
        return RPL_ERR_INVALID_ARG;
    *out = NULL;
    *size = 0;
    size_t ncorners = 3 * (size_t)ntris;
    for (size_t i = 0; i < ncorners; i++)
        if (tris[i] >= nverts)
            return RPL_ERR_RANGE;
    /* At most 1 + 3 * 5 bytes per triangle: zigzag of |delta| < 2^32 has at most 33 bits. */
    uint8_t *raw = malloc(ntris ? 16 * (size_t)ntris : 1);
    if (!raw)
        return RPL_ERR_NOMEM;
    /* Recent directed edges: a ring of the last RPL_MESH_EDGE_WINDOW (what the decoder
     * keeps) and a small hash from an edge to its latest serial (collisions only lose a
     * reference: the output stays valid and deterministic). */
    uint32_t ring[2 * RPL_MESH_EDGE_WINDOW];
    uint64_t table[EDGE_HASH_SIZE];
    for (size_t i = 0; i < EDGE_HASH_SIZE; i++)
        table[i] = UINT64_MAX;
    uint64_t nedges = 0;
    size_t n = 0;
    uint32_t prev0 = 0;
    for (uint32_t t = 0; t < ntris; t++) {
        const uint32_t *c = tris + 3 * (size_t)t;
        uint64_t best_age = UINT64_MAX;
        unsigned best_r = 0;
        for (unsigned r = 0; r < 3; r++) {
            uint32_t x = c[(r + 1) % 3], y = c[r]; /* the neighbour's edge (x, y) */
            uint64_t s = table[edge_hash(x, y)];
            if (s == UINT64_MAX || nedges - 1 - s >= RPL_MESH_EDGE_WINDOW)
                continue;
            size_t slot = (size_t)(s % RPL_MESH_EDGE_WINDOW);
            if (ring[2 * slot] != x || ring[2 * slot + 1] != y)
                continue;
            if (nedges - 1 - s < best_age) {
                best_age = nedges - 1 - s;
                best_r = r;
            }
        }
        if (best_age != UINT64_MAX) {
            unsigned r = best_r;
            n += rpl_put_varint(raw + n, 1 + 3 * best_age + r);
            n += rpl_put_varint(raw + n, rpl_zigzag((int64_t)c[(r + 2) % 3] - c[(r + 1) % 3]));
        } else {
            raw[n++] = 0;
            n += rpl_put_varint(raw + n, rpl_zigzag((int64_t)c[0] - prev0));
            n += rpl_put_varint(raw + n, rpl_zigzag((int64_t)c[1] - c[0]));
            n += rpl_put_varint(raw + n, rpl_zigzag((int64_t)c[2] - c[0]));
        }
        prev0 = c[0];
        for (unsigned k = 0; k < 3; k++, nedges++) {
            size_t slot = (size_t)(nedges % RPL_MESH_EDGE_WINDOW);
            ring[2 * slot] = c[k];
            ring[2 * slot + 1] = c[(k + 1) % 3];
            table[edge_hash(c[k], c[(k + 1) % 3])] = nedges;
        }
    }
    size_t bound = ZSTD_compressBound(n);
    uint8_t *buf = malloc(9 + bound);
    ZSTD_CCtx *cctx = ZSTD_createCCtx();
    int st = RPL_OK;
    if (!buf || !cctx) {
        st = RPL_ERR_NOMEM;
        goto done;
    }
    put_u32(buf, nverts);
    put_u32(buf + 4, ntris);
    buf[8] = 0;
    size_t z = ZSTD_compressCCtx(cctx, buf + 9, bound, raw, n, PAYLOAD_ZSTD_LEVEL);
    if (ZSTD_isError(z)) {
        st = RPL_ERR_LIMIT;
        goto done;
    }
    *out = buf;
    *size = 9 + z;
    buf = NULL;
done:
    ZSTD_freeCCtx(cctx);
    free(buf);
    free(raw);
    return st;
}
