/* The MESH chunk payload, decoder side (common/payload_mesh.h). */
#include "common/payload_mesh.h"

#include <stdlib.h>
#include <string.h>

#define ZSTD_STATIC_LINKING_ONLY /* ZSTD_createDCtx_advanced: zstd's memory from mem */
#include <zstd.h>
#include <zstd_errors.h>

#include "common/bytes.h"
#include "common/diag.h"
#include "common/meshcode.h"
#include "common/rangedec.h"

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

void rpl_payload_mesh_free(rpl_mesh *m, rpl_mem *mem)
{
    if (!m)
        return;
    rpl_free(mem, m->tris);
    rpl_free(mem, m->uvs);
    rpl_free(mem, m->tri_uvs);
    rpl_free(mem, m->poly_start);
    memset(m, 0, sizeof *m);
}

void rpl_stream_mesh_free(rpl_stream_mesh *m)
{
    if (!m)
        return;
    rpl_payload_mesh_free(&m->mesh, m->mem);
    rpl_free(m->mem, m->vertex_ids);
    memset(m, 0, sizeof *m);
}

int rpl_mesh_head_parse(rpl_mesh_head *hd, const uint8_t *buf, size_t size, rpl_diag *diag)
{
    memset(hd, 0, sizeof *hd);
    if (size < MESH_HEAD)
        return rpl_fail(diag, RPL_ERR_TRUNCATED, at_byte(size),
                        "MESH: byte %zu: truncated: the head needs %u bytes, %zu present", size,
                        MESH_HEAD, size);
    hd->nverts = rpl_load_le32(buf);
    hd->ntris = rpl_load_le32(buf + 4);
    hd->flags = buf[8];
    hd->size = MESH_HEAD;
    if (!rpl_mesh_flags_valid(hd->flags))
        return rpl_fail(diag, RPL_ERR_FORMAT, at_byte(8),
                        "MESH: byte 8: flags 0x%02x are not a valid combination",
                        (unsigned)hd->flags);
    size_t need = MESH_HEAD;
    if (hd->flags) /* the coded form: its stream's length, the optional counts */
        need += 4 + (hd->flags & RPL_MESH_FLAG_UVS ? 4 : 0) +
                (hd->flags & RPL_MESH_FLAG_POLYGONS ? 8 : 0);
    if (size < need)
        return rpl_fail(diag, RPL_ERR_TRUNCATED, at_byte(size),
                        "MESH: byte %zu: truncated: the head needs %zu bytes, %zu present", size,
                        need, size);
    const uint8_t *p = buf + MESH_HEAD;
    if (hd->flags) {
        hd->coded_size = rpl_load_le32(p);
        p += 4;
    }
    if (hd->flags & RPL_MESH_FLAG_UVS) {
        hd->nuvs = rpl_load_le32(p);
        p += 4;
    }
    if (hd->flags & RPL_MESH_FLAG_POLYGONS) {
        hd->npolys = rpl_load_le32(p);
        hd->nfanned = rpl_load_le32(p + 4);
        if (hd->npolys > hd->ntris || hd->nfanned > hd->npolys ||
            (hd->ntris && !hd->npolys) || hd->ntris - hd->npolys < hd->nfanned)
            return rpl_fail(diag, RPL_ERR_FORMAT, at_byte((size_t)(p - buf)),
                            "MESH: byte %zu: %u faces, %u fanned cannot make %u triangles",
                            (size_t)(p - buf), hd->npolys, hd->nfanned, hd->ntris);
    }
    hd->size = need;
    return RPL_OK;
}

/* The coded form, after the head. */
static int read_coded(rpl_stream_mesh *m, rpl_mem *mem, const rpl_mesh_head *hd,
                      const uint8_t *buf, size_t size, rpl_diag *diag)
{
    if (size - hd->size != hd->coded_size)
        return rpl_fail(diag, size - hd->size < hd->coded_size ? RPL_ERR_TRUNCATED : RPL_ERR_FORMAT,
                        at_byte(size), "MESH: byte %zu: the coded connectivity has %zu bytes, "
                        "the head says %u", size, size - hd->size, hd->coded_size);
    /* Every triangle and every texture coordinate costs at least two adaptive bins, and a
     * bin at least 0.0056 bits (rcmodel.h: p <= 32641 / 32768), so a valid stream has more
     * than (ntris + nuvs) / 1500 bytes: checked before the counts are allocated. */
    if ((uint64_t)hd->coded_size + 4 < ((uint64_t)hd->ntris + hd->nuvs) / 4096)
        return rpl_fail(diag, RPL_ERR_FORMAT, at_byte(MESH_HEAD),
                        "MESH: byte %u: %u coded bytes cannot hold %u triangles and %u texture "
                        "coordinates", MESH_HEAD, hd->coded_size, hd->ntris, hd->nuvs);
    rpl_rc_dec rd;
    rpl_rc_dec_init(&rd, buf + hd->size, size - hd->size);
    rpl_rc_io io = rpl_rc_io_decoder(&rd);
    int st = rpl_meshcode(&io, hd, NULL, mem, m, diag);
    if (st == RPL_ERR_NOMEM)
        return st;
    /* a stream that ran out explains a bad symbol better than the symbol itself */
    int rst = rpl_rc_dec_error(&rd) ? rpl_rc_dec_error(&rd) : st < 0 ? st : rpl_rc_dec_end(&rd);
    if (rst < 0 && (st >= 0 || rpl_rc_dec_error(&rd))) {
        rpl_stream_mesh_free(m);
        size_t at = hd->size + rpl_rc_dec_consumed(&rd);
        return rpl_fail(diag, rst, at_byte(at), "MESH: byte %zu: the coded connectivity %s", at,
                        rst == RPL_ERR_TRUNCATED ? "ends early"
                                                 : "does not end where its payload does");
    }
    return st;
}

int rpl_payload_mesh_read(rpl_stream_mesh *sm, rpl_mem *mem, const uint8_t *buf, size_t size,
                          const rpl_limits *lim, rpl_diag *diag)
{
    if (!sm)
        return RPL_ERR_INVALID_ARG;
    memset(sm, 0, sizeof *sm);
    sm->mem = mem;
    if (!buf && size)
        return RPL_ERR_INVALID_ARG;
    rpl_limits defl;
    if (!lim) {
        rpl_limits_default(&defl);
        lim = &defl;
    }
    rpl_mesh_head hd;
    RPL_TRY(rpl_mesh_head_parse(&hd, buf, size, diag));
    const uint32_t nverts = hd.nverts, ntris = hd.ntris;
    if (nverts > lim->max_vertices)
        return rpl_fail(diag, RPL_ERR_LIMIT, at_byte(0),
                        "MESH: byte 0: %u vertices, over the limit of %u", nverts,
                        lim->max_vertices);
    if (ntris > lim->max_triangles)
        return rpl_fail(diag, RPL_ERR_LIMIT, at_byte(4),
                        "MESH: byte 4: %u triangles, over the limit of %u", ntris,
                        lim->max_triangles);
    if (hd.nuvs > 3 * (uint64_t)lim->max_triangles) /* as the OBJ reader's vt lines */
        return rpl_fail(diag, RPL_ERR_LIMIT, at_byte(MESH_HEAD + 4),
                        "MESH: byte %u: %u texture coordinates, over the limit of %llu (3 per "
                        "triangle)", MESH_HEAD + 4, hd.nuvs,
                        3 * (unsigned long long)lim->max_triangles);
    if (ntris && !nverts)
        return rpl_fail(diag, RPL_ERR_FORMAT, at_byte(0),
                        "MESH: byte 0: %u triangles but no vertex", ntris);
    if ((hd.flags & RPL_MESH_FLAG_UVS) && ntris && !hd.nuvs)
        return rpl_fail(diag, RPL_ERR_FORMAT, at_byte(MESH_HEAD + 4),
                        "MESH: byte %u: texture coordinates for %u triangles, but none given",
                        MESH_HEAD + 4, ntris);
    if (hd.flags)
        return read_coded(sm, mem, &hd, buf, size, diag);
    rpl_mesh *m = &sm->mesh;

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
    uint8_t *raw = rpl_alloc(mem, csize ? (size_t)csize : 1);
    uint32_t *tris = rpl_alloc(mem, ncorners ? (size_t)ncorners * sizeof *tris : 1);
    ZSTD_DCtx *dctx =
        ZSTD_createDCtx_advanced((ZSTD_customMem){rpl_mem_zstd_alloc, rpl_mem_zstd_free, mem});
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
    m->npolys = ntris;
    m->tris = tris;
    tris = NULL;
done:
    ZSTD_freeDCtx(dctx);
    rpl_free(mem, raw);
    rpl_free(mem, tris);
    return st;
}
