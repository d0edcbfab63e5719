/* The MESH chunk payload, decoder side (common/payload_mesh.h). */
#include "common/payload_mesh.h"

#include <stdlib.h>
#include <string.h>

#include <zstd.h>
#include <zstd_errors.h>

#include "common/bytes.h"
#include "common/diag.h"

/* Payload offset of the zstd frame. */
#define MESH_HEAD 9u

/* Bytes of the longest canonical varint a corner can need when indices are < nverts:
 * |delta| <= nverts - 1, so zigzag <= 2 * (nverts - 1). At least 1. */
static unsigned corner_bytes(uint32_t nverts)
{
    uint64_t z = nverts ? 2 * ((uint64_t)nverts - 1) : 0;
    unsigned n = 1;
    while (z >= 0x80) {
        z >>= 7;
        n++;
    }
    return n;
}

/* Reads an unsigned LEB128 varint of at most maxbytes bytes from raw[*p..n): 0 and *v, or
 * 1 (truncated), 2 (overlong), 3 (non-canonical: a redundant last 0x00 byte). */
static int get_varint(const uint8_t *raw, size_t n, size_t *p, unsigned maxbytes, uint64_t *v)
{
    uint64_t z = 0;
    for (unsigned k = 0;; k++) {
        if (k >= maxbytes)
            return 2;
        if (*p >= n)
            return 1;
        uint8_t b = raw[(*p)++];
        z |= (uint64_t)(b & 0x7f) << (7 * k);
        if (!(b & 0x80)) {
            if (b == 0 && k > 0)
                return 3;
            *v = z;
            return 0;
        }
    }
}

static const char *varint_error(int e)
{
    return e == 1 ? "truncated varint" : e == 2 ? "overlong varint" : "non-canonical varint";
}

static rpl_place at_byte(size_t byte)
{
    rpl_place at = RPL_NOWHERE;
    at.byte = (int64_t)byte;
    return at;
}

int rpl_payload_mesh_read(rpl_mesh *m, const uint8_t *buf, size_t size, const rpl_limits *lim,
                          rpl_diag *diag)
{
    if (!m)
        return RPL_ERR_INVALID_ARG;
    memset(m, 0, sizeof *m);
    if (!buf && size)
        return RPL_ERR_INVALID_ARG;
    rpl_limits defl;
    if (!lim) {
        rpl_limits_default(&defl);
        lim = &defl;
    }
    if (size < MESH_HEAD)
        return rpl_fail(diag, RPL_ERR_TRUNCATED, at_byte(size),
                        "MESH: byte %zu: truncated: the head needs %u bytes, %zu present", size,
                        MESH_HEAD, size);
    uint32_t nverts = rpl_load_le32(buf), ntris = rpl_load_le32(buf + 4);
    uint8_t flags = buf[8];
    if (nverts > lim->max_vertices)
        return rpl_fail(diag, RPL_ERR_LIMIT, at_byte(0),
                        "MESH: byte 0: %u vertices, over the limit of %u", nverts,
                        lim->max_vertices);
    if (ntris > lim->max_triangles)
        return rpl_fail(diag, RPL_ERR_LIMIT, at_byte(4),
                        "MESH: byte 4: %u triangles, over the limit of %u", ntris,
                        lim->max_triangles);
    if (flags & RPL_MESH_FLAG_UVS)
        return rpl_fail(diag, RPL_ERR_UNSUPPORTED, at_byte(8),
                        "MESH: byte 8: texture coordinates are not supported yet");
    if (flags)
        return rpl_fail(diag, RPL_ERR_FORMAT, at_byte(8),
                        "MESH: byte 8: reserved flag bits 0x%02x set", (unsigned)flags);
    if (ntris && !nverts)
        return rpl_fail(diag, RPL_ERR_FORMAT, at_byte(0),
                        "MESH: byte 0: %u triangles but no vertex", ntris);

    /* The frame: exactly the rest of the payload, with its content size, which must lie
     * between 2 and 1 + 3 * corner_bytes() bytes per triangle. Checked before any
     * allocation. */
    const uint8_t *src = buf + MESH_HEAD;
    size_t srcsize = size - MESH_HEAD;
    size_t fsize = ZSTD_findFrameCompressedSize(src, srcsize);
    if (ZSTD_isError(fsize))
        return rpl_fail(diag,
                        ZSTD_getErrorCode(fsize) == ZSTD_error_srcSize_wrong
                            ? RPL_ERR_TRUNCATED
                            : RPL_ERR_FORMAT,
                        at_byte(MESH_HEAD), "MESH: byte %u: bad zstd frame: %s", MESH_HEAD,
                        ZSTD_getErrorName(fsize));
    if (fsize != srcsize)
        return rpl_fail(diag, RPL_ERR_FORMAT, at_byte(MESH_HEAD + fsize),
                        "MESH: byte %zu: %zu trailing bytes after the zstd frame",
                        MESH_HEAD + fsize, srcsize - fsize);
    unsigned cb = corner_bytes(nverts);
    uint64_t ncorners = 3 * (uint64_t)ntris;
    unsigned long long csize = ZSTD_getFrameContentSize(src, srcsize);
    if (csize == ZSTD_CONTENTSIZE_UNKNOWN || csize == ZSTD_CONTENTSIZE_ERROR)
        return rpl_fail(diag, RPL_ERR_FORMAT, at_byte(MESH_HEAD),
                        "MESH: byte %u: the zstd frame does not state its content size",
                        MESH_HEAD);
    uint64_t lo = 2 * (uint64_t)ntris, hi = (1 + 3 * (uint64_t)cb) * ntris;
    if (csize < lo || csize > hi || csize > SIZE_MAX / 2)
        return rpl_fail(diag, RPL_ERR_FORMAT, at_byte(MESH_HEAD),
                        "MESH: byte %u: zstd content of %llu bytes cannot hold %u triangles "
                        "(%llu to %llu bytes)", MESH_HEAD, csize, ntris, (unsigned long long)lo,
                        (unsigned long long)hi);

    if (ncorners > SIZE_MAX / sizeof(uint32_t)) /* a 32-bit size_t */
        return rpl_fail(diag, RPL_ERR_LIMIT, at_byte(4),
                        "MESH: byte 4: %u triangles do not fit this platform's memory", ntris);
    uint8_t *raw = malloc(csize ? (size_t)csize : 1);
    uint32_t *tris = malloc(ncorners ? (size_t)ncorners * sizeof *tris : 1);
    ZSTD_DCtx *dctx = ZSTD_createDCtx();
    int st = RPL_OK;
    if (!raw || !tris || !dctx) {
        st = RPL_ERR_NOMEM;
        goto done;
    }
    size_t got = ZSTD_decompressDCtx(dctx, raw, (size_t)csize, src, srcsize);
    if (ZSTD_isError(got) || got != csize) {
        st = rpl_fail(diag, RPL_ERR_FORMAT, at_byte(MESH_HEAD),
                      "MESH: byte %u: zstd frame does not decompress: %s", MESH_HEAD,
                      ZSTD_isError(got) ? ZSTD_getErrorName(got) : "short content");
        goto done;
    }

    /* The index stream. Offsets in messages are into the decompressed content. */
    size_t p = 0;
    uint32_t prev0 = 0;
    uint32_t ring[2 * RPL_MESH_EDGE_WINDOW]; /* recent directed edges, newest at (nedges-1) */
    uint64_t nedges = 0;
    for (uint32_t t = 0; t < ntris; t++) {
        uint32_t *tri = tris + 3 * (size_t)t;
        uint64_t code = 0;
        size_t start = p;
        int vs = get_varint(raw, (size_t)csize, &p, 2, &code);
        if (vs || code > 3 * (uint64_t)RPL_MESH_EDGE_WINDOW ||
            (code && (code - 1) / 3 >= nedges)) {
            st = rpl_fail(diag, RPL_ERR_FORMAT, at_byte(MESH_HEAD),
                          "MESH: triangle %u: %s at content byte %zu", t,
                          vs ? varint_error(vs) : "bad edge reference", start);
            goto done;
        }
        if (code == 0) {
            for (unsigned c = 0; c < 3; c++) {
                uint64_t z = 0;
                start = p;
                vs = get_varint(raw, (size_t)csize, &p, cb, &z);
                int64_t ref = c == 0 ? (int64_t)prev0 : (int64_t)tri[0];
                int64_t v = ref + rpl_unzigzag(z);
                if (vs || v < 0 || v >= (int64_t)nverts) {
                    if (vs)
                        st = rpl_fail(diag, RPL_ERR_FORMAT, at_byte(MESH_HEAD),
                                      "MESH: triangle %u corner %u: %s at content byte %zu", t,
                                      c, varint_error(vs), start);
                    else
                        st = rpl_fail(diag, RPL_ERR_FORMAT, at_byte(MESH_HEAD),
                                      "MESH: triangle %u corner %u: vertex index %lld out of "
                                      "range (%u vertices)", t, c, (long long)v, nverts);
                    goto done;
                }
                tri[c] = (uint32_t)v;
            }
        } else {
            uint64_t age = (code - 1) / 3;
            unsigned r = (unsigned)((code - 1) % 3);
            size_t slot = (size_t)((nedges - 1 - age) % RPL_MESH_EDGE_WINDOW);
            uint32_t x = ring[2 * slot], y = ring[2 * slot + 1];
            uint64_t z = 0;
            start = p;
            vs = get_varint(raw, (size_t)csize, &p, cb, &z);
            int64_t w = (int64_t)x + rpl_unzigzag(z);
            unsigned c = (r + 2) % 3;
            if (vs || w < 0 || w >= (int64_t)nverts) {
                if (vs)
                    st = rpl_fail(diag, RPL_ERR_FORMAT, at_byte(MESH_HEAD),
                                  "MESH: triangle %u corner %u: %s at content byte %zu", t, c,
                                  varint_error(vs), start);
                else
                    st = rpl_fail(diag, RPL_ERR_FORMAT, at_byte(MESH_HEAD),
                                  "MESH: triangle %u corner %u: vertex index %lld out of range "
                                  "(%u vertices)", t, c, (long long)w, nverts);
                goto done;
            }
            tri[r] = y;
            tri[(r + 1) % 3] = x;
            tri[c] = (uint32_t)w;
        }
        prev0 = tri[0];
        for (unsigned c = 0; c < 3; c++, nedges++) {
            size_t slot = (size_t)(nedges % RPL_MESH_EDGE_WINDOW);
            ring[2 * slot] = tri[c];
            ring[2 * slot + 1] = tri[(c + 1) % 3];
        }
    }
    if (p != csize) {
        st = rpl_fail(diag, RPL_ERR_FORMAT, at_byte(MESH_HEAD),
                      "MESH: %zu trailing bytes in the zstd content after triangle %u",
                      (size_t)csize - p, ntris);
        goto done;
    }
    m->nverts = nverts;
    m->ntris = ntris;
    m->tris = tris;
    tris = NULL;
done:
    ZSTD_freeDCtx(dctx);
    free(raw);
    free(tris);
    return st;
}
