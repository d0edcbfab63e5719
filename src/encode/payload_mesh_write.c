/* The MESH chunk payload, encoder side (encode/payload_write.h, common/payload_mesh.h). */
#include "encode/payload_write.h"

#include <stdlib.h>
#include <string.h>

#include <zstd.h>

#include <ripple/encoder.h>

#include "common/diag.h"
#include "common/meshcode.h"
#include "common/payload_mesh.h"
#include "encode/rangeenc.h"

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

/* The first form (flags 0): edge references and deltas, zstd. */
static int write_v1(const uint32_t *tris, uint32_t ntris, uint32_t nverts, uint8_t **out,
                    size_t *size)
{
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

/* The head of the coded form with flags f for m. */
static void coded_head(const rpl_mesh *m, uint8_t f, rpl_mesh_head *hd)
{
    memset(hd, 0, sizeof *hd);
    hd->nverts = m->nverts;
    hd->ntris = m->ntris;
    hd->flags = f;
    hd->nuvs = m->nuvs;
    if (m->poly_start) { /* the counts the marks make (the first triangle always starts) */
        hd->npolys = m->ntris ? 1 : 0;
        for (uint32_t i = 1; i < m->ntris; i++)
            if (m->poly_start[i])
                hd->npolys++;
            else if (m->poly_start[i - 1] || i == 1)
                hd->nfanned++;
    } else {
        hd->npolys = m->npolys;
        hd->nfanned = m->nfanned;
    }
    hd->size = 13 + (f & RPL_MESH_FLAG_UVS ? 4 : 0) + (f & RPL_MESH_FLAG_POLYGONS ? 8 : 0);
}

/* The coded form with flags f: *out (malloc'd) and, in *sm, what the decoder will get (with
 * the input id of every vertex when they are renumbered). */
static int write_coded(const rpl_mesh *m, uint8_t f, uint8_t **out, size_t *size,
                       rpl_stream_mesh *sm)
{
    rpl_mesh_head hd;
    coded_head(m, f, &hd);
    rpl_rc_enc e;
    rpl_rc_enc_init(&e);
    rpl_rc_io io = rpl_rc_io_encoder(&e);
    int st = rpl_meshcode(&io, &hd, m, NULL, sm, NULL);
    if (st < 0 && e.err)
        st = e.err; /* the coder's own failure (out of memory) explains it */
    const uint8_t *rc = NULL;
    size_t n = 0;
    if (st >= 0)
        st = rpl_rc_enc_finish(&e, &rc, &n);
    if (st >= 0 && n > UINT32_MAX)
        st = RPL_ERR_LIMIT;
    uint8_t *buf = st >= 0 ? malloc(hd.size + n) : NULL;
    if (st >= 0 && !buf)
        st = RPL_ERR_NOMEM;
    if (st < 0) {
        rpl_rc_enc_free(&e);
        rpl_stream_mesh_free(sm);
        return st;
    }
    put_u32(buf, hd.nverts);
    put_u32(buf + 4, hd.ntris);
    buf[8] = f;
    put_u32(buf + 9, (uint32_t)n);
    size_t p = 13;
    if (f & RPL_MESH_FLAG_UVS) {
        put_u32(buf + p, hd.nuvs);
        p += 4;
    }
    if (f & RPL_MESH_FLAG_POLYGONS) {
        put_u32(buf + p, hd.npolys);
        put_u32(buf + p + 4, hd.nfanned);
    }
    if (n) /* an empty stream has no buffer */
        memcpy(buf + hd.size, rc, n);
    rpl_rc_enc_free(&e);
    *out = buf;
    *size = hd.size + n;
    return RPL_OK;
}

/* 1 when the two stream meshes are the same connectivity, texture coordinates and faces. */
static int same_stream(const rpl_stream_mesh *a, const rpl_stream_mesh *b)
{
    const rpl_mesh *x = &a->mesh, *y = &b->mesh;
    const size_t nc = 3 * (size_t)x->ntris;
    if (x->nverts != y->nverts || x->ntris != y->ntris || x->nuvs != y->nuvs ||
        x->npolys != y->npolys || x->nfanned != y->nfanned || !x->tri_uvs != !y->tri_uvs ||
        !x->poly_start != !y->poly_start || !a->vertex_ids != !b->vertex_ids)
        return 0;
    if (nc && memcmp(x->tris, y->tris, sizeof(uint32_t) * nc))
        return 0;
    if (x->tri_uvs && (memcmp(x->tri_uvs, y->tri_uvs, sizeof(uint32_t) * nc) ||
                       (x->nuvs && memcmp(x->uvs, y->uvs, sizeof(float) * 2 * x->nuvs))))
        return 0;
    if (x->poly_start && x->ntris && memcmp(x->poly_start, y->poly_start, x->ntris))
        return 0;
    return !a->vertex_ids || !memcmp(a->vertex_ids, b->vertex_ids, sizeof(uint32_t) * x->nverts);
}

/* Checks m; *extra receives the flags its texture coordinates and polygons add to a coded
 * form. */
static int mesh_extra(const rpl_mesh *m, uint8_t *extra)
{
    if (!m || (!m->tris && m->ntris))
        return RPL_ERR_INVALID_ARG;
    for (size_t i = 0; i < 3 * (size_t)m->ntris; i++)
        if (m->tris[i] >= m->nverts)
            return RPL_ERR_RANGE;
    *extra = 0;
    if (m->tri_uvs && m->ntris && (m->uvs || !m->nuvs)) {
        if (m->nuvs > 3 * (uint64_t)m->ntris)
            return RPL_ERR_LIMIT; /* a stream carries at most 3 a triangle (payload_mesh.h) */
        for (size_t i = 0; i < 3 * (size_t)m->ntris; i++)
            if (m->tri_uvs[i] >= m->nuvs)
                return RPL_ERR_RANGE;
        *extra |= RPL_MESH_FLAG_UVS;
    }
    rpl_mesh_head probe;
    coded_head(m, 0, &probe);
    if (probe.nfanned && probe.npolys <= m->ntris && probe.nfanned <= probe.npolys &&
        m->ntris - probe.npolys >= probe.nfanned)
        *extra |= RPL_MESH_FLAG_POLYGONS;
    return RPL_OK;
}

/* One form: 0 the first one, else the coded one with the order bits of form and extra. The
 * stream mesh when sm is not NULL. */
static int write_form(const rpl_mesh *m, uint8_t form, uint8_t extra, uint8_t **out,
                      size_t *size, rpl_stream_mesh *sm)
{
    if (!form) {
        if (sm) {
            memset(sm, 0, sizeof *sm);
            sm->mesh.nverts = m->nverts;
            sm->mesh.ntris = m->ntris;
            sm->mesh.npolys = m->ntris;
            sm->mesh.tris = malloc(sizeof(uint32_t) * (3 * (size_t)m->ntris + 1));
            if (!sm->mesh.tris)
                return RPL_ERR_NOMEM;
            if (m->ntris)
                memcpy(sm->mesh.tris, m->tris, sizeof(uint32_t) * 3 * (size_t)m->ntris);
        }
        int st = write_v1(m->tris, m->ntris, m->nverts, out, size);
        if (st < 0 && sm)
            rpl_stream_mesh_free(sm);
        return st;
    }
    uint8_t f = (uint8_t)(form | extra);
    if ((f & RPL_MESH_FLAG_ORDER) && !m->poly_start)
        f &= (uint8_t)~RPL_MESH_FLAG_POLYGONS; /* with the order kept, only marks say it */
    rpl_stream_mesh got;
    int st = write_coded(m, f, out, size, &got);
    if (st >= 0 && sm)
        *sm = got;
    else if (st >= 0)
        rpl_stream_mesh_free(&got);
    return st;
}

/* The decoder's view of payload p: the stream mesh the encoder coded (sm), or a walker has
 * a bug; and the input's order exactly where the form keeps it. */
static int verify(const rpl_mesh *m, const uint8_t *p, size_t n, const rpl_stream_mesh *sm)
{
    rpl_stream_mesh back;
    int st = rpl_payload_mesh_read(&back, NULL, p, n, NULL, NULL);
    if (st < 0)
        return st;
    rpl_stream_mesh cmp = *sm;
    if (!(p[8] & RPL_MESH_FLAG_RENUMBERED) || !(p[8] & RPL_MESH_FLAG_LABELS))
        cmp.vertex_ids = NULL; /* the decoder has none; the encoder keeps its own */
    if (!same_stream(&cmp, &back))
        st = RPL_ERR_INVALID_ARG;
    if (st >= 0 && (!p[8] || (p[8] & RPL_MESH_FLAG_ORDER)) && m->ntris &&
        memcmp(sm->mesh.tris, m->tris, sizeof(uint32_t) * 3 * (size_t)m->ntris))
        st = RPL_ERR_INVALID_ARG; /* the input's order was to be kept exactly */
    rpl_stream_mesh_free(&back);
    return st;
}

int rpl_payload_mesh_write_form(const rpl_mesh *m, uint8_t form, uint8_t **out, size_t *size,
                                rpl_stream_mesh *sm)
{
    if (!out || !size || (form && !rpl_mesh_flags_valid(form)) ||
        (form & (RPL_MESH_FLAG_UVS | RPL_MESH_FLAG_POLYGONS)))
        return RPL_ERR_INVALID_ARG;
    *out = NULL;
    *size = 0;
    uint8_t extra;
    RPL_TRY(mesh_extra(m, &extra));
    if (!form && extra)
        return RPL_ERR_INVALID_ARG; /* the first form has neither */
    rpl_stream_mesh got;
    int st = write_form(m, form, extra, out, size, &got);
    if (st < 0)
        return st;
    if ((st = verify(m, *out, *size, &got)) < 0) {
        free(*out);
        *out = NULL;
        *size = 0;
    }
    if (st >= 0 && sm)
        *sm = got;
    else
        rpl_stream_mesh_free(&got);
    return st;
}

int rpl_payload_mesh_write(const rpl_mesh *m, unsigned order, uint8_t **out, size_t *size,
                           rpl_stream_mesh *sm)
{
    if (!out || !size || order > RPL_MESH_ORDER_AUTO)
        return RPL_ERR_INVALID_ARG;
    *out = NULL;
    *size = 0;
    if (sm)
        memset(sm, 0, sizeof *sm);
    uint8_t extra;
    RPL_TRY(mesh_extra(m, &extra));
    if (order == RPL_MESH_ORDER_AUTO) /* the faces travel only with the triangle order */
        order = (extra & RPL_MESH_FLAG_POLYGONS) ? RPL_MESH_ORDER_KEEP : RPL_MESH_ORDER_VERTICES;
    /* the forms the order allows, keeping more of the input's order first (the first form
     * when it can carry everything): the smallest wins, on a tie the later one (the order
     * asked for) */
    const uint8_t C = RPL_MESH_FLAG_CODED, O = RPL_MESH_FLAG_ORDER, L = RPL_MESH_FLAG_LABELS,
                  N = RPL_MESH_FLAG_RENUMBERED;
    const uint8_t forms[5] = {0, C | O | L, C | L, C | N | L, C | N};
    uint8_t *best = NULL;
    size_t best_n = 0;
    rpl_stream_mesh best_sm;
    memset(&best_sm, 0, sizeof best_sm);
    int st = RPL_OK;
    for (unsigned k = extra ? 1 : 0; k <= order + 1; k++) {
        uint8_t *buf = NULL;
        size_t n = 0;
        rpl_stream_mesh got;
        if ((st = write_form(m, forms[k], extra, &buf, &n, &got)) < 0)
            break;
        if (!best || n <= best_n) {
            free(best);
            rpl_stream_mesh_free(&best_sm);
            best = buf;
            best_n = n;
            best_sm = got;
        } else {
            free(buf);
            rpl_stream_mesh_free(&got);
        }
    }
    if (st >= 0)
        st = verify(m, best, best_n, &best_sm);
    if (st < 0) {
        free(best);
        rpl_stream_mesh_free(&best_sm);
        return st;
    }
    *out = best;
    *size = best_n;
    if (sm)
        *sm = best_sm;
    else
        rpl_stream_mesh_free(&best_sm);
    return RPL_OK;
}
