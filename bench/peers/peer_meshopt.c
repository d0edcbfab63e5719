/* meshopt_{abs,delta}[_zstd]: what engines do for vertex-animation data with meshoptimizer
 * 0.18 (as ../shared/bench defines it): N-bit positions on the isotropic grid in an 8-byte
 * vertex (u16 x, y, z + pad, as gltfpack), vertices and triangles reordered with
 * meshopt_optimizeVertexCache + meshopt_optimizeVertexFetchRemap, the index buffer once with
 * meshopt_encodeIndexBuffer (v1), every frame with meshopt_encodeVertexBuffer: absolute, or
 * frame 0 absolute and then the u16 wrap-around delta to the previous frame. _zstd: the whole
 * stream after the header through zstd.
 *
 * The reordering's remap table is side information (kept in the peer, not counted), used
 * only to put decoded vertices back in the original order. Unreferenced vertices, which
 * optimizeVertexFetchRemap drops, are appended after the referenced ones so every vertex is
 * coded.
 *
 * Stream: grid, u32 flags; then (inside one zstd block for _zstd) u32 index bytes + index
 * codec, and per frame u32 bytes + vertex codec. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"

#ifdef BP_HAVE_MESHOPT
#include <math.h>

#include <meshoptimizer.h>

typedef struct mo_cfg {
    int delta, zstd;
    uint32_t *remap; /* original vertex -> coded position (side information) */
    uint32_t *tris;  /* reordered triangles, to check the decoded index buffer */
} mo_cfg;

static const char *const names[2][2] = {{"meshopt_abs", "meshopt_abs_zstd"},
                                        {"meshopt_delta", "meshopt_delta_zstd"}};

static int mo_encode(bp_peer *p, const bp_seq *s, double v, uint8_t **out, size_t *size,
                     size_t *conn_bytes, char *msg, size_t len)
{
    mo_cfg *m = p->state;
    const uint32_t nv = s->nv;
    const size_t ni = 3 * (size_t)s->ntris;
    bp_grid g;
    bp_grid_init(&g, s, (uint32_t)v);
    bp_buf body = {0}, b = {0};
    uint16_t *cur = calloc(4 * (size_t)nv, sizeof *cur), *prev = calloc(4 * (size_t)nv, sizeof *prev);
    uint16_t *vb = calloc(4 * (size_t)nv, sizeof *vb);
    size_t vcap = meshopt_encodeVertexBufferBound(nv, 8), icap = meshopt_encodeIndexBufferBound(ni, nv);
    uint8_t *enc = malloc(vcap > icap ? vcap : icap);
    uint32_t *vc = malloc(sizeof *vc * ni);
    if (!cur || !prev || !vb || !enc || !vc || !m->remap || !m->tris)
        goto fail;
    /* the reordering (part of the encoder's work) */
    meshopt_optimizeVertexCache(vc, s->tris, ni, nv);
    size_t nref = meshopt_optimizeVertexFetchRemap(m->remap, vc, ni, nv);
    uint32_t next = (uint32_t)nref;
    for (uint32_t i = 0; i < nv; i++)
        if (m->remap[i] == ~0u)
            m->remap[i] = next++;
    meshopt_remapIndexBuffer(m->tris, vc, ni, m->remap);
    meshopt_encodeIndexVersion(1);
    size_t n = meshopt_encodeIndexBuffer(enc, icap, m->tris, ni);
    if (!n || bp_buf_u32(&body, (uint32_t)n) || bp_buf_put(&body, enc, n))
        goto fail;
    *conn_bytes = n;
    for (uint32_t f = 0; f < s->nf; f++) {
        const float *x = s->pos + 3 * (size_t)f * nv;
        for (uint32_t i = 0; i < nv; i++)
            for (int c = 0; c < 3; c++)
                cur[4 * (size_t)m->remap[i] + (size_t)c] = (uint16_t)bp_grid_q(&g, c, x[3 * (size_t)i + (size_t)c]);
        for (size_t i = 0; i < 4 * (size_t)nv; i++)
            vb[i] = m->delta && f ? (uint16_t)(cur[i] - prev[i]) : cur[i];
        n = meshopt_encodeVertexBuffer(enc, vcap, vb, nv, 8);
        if (!n || bp_buf_u32(&body, (uint32_t)n) || bp_buf_put(&body, enc, n))
            goto fail;
        uint16_t *t = prev;
        prev = cur;
        cur = t;
    }
    if (bp_grid_put(&b, &g) || bp_buf_u32(&b, (uint32_t)(m->delta | m->zstd << 1)))
        goto fail;
    if (m->zstd ? bp_zstd_put(&b, body.data, body.size, s->zstd_level)
                : bp_buf_put(&b, body.data, body.size))
        goto fail;
    free(body.data);
    free(cur);
    free(prev);
    free(vb);
    free(enc);
    free(vc);
    *out = b.data;
    *size = b.size;
    return 0;
fail:
    free(body.data);
    free(b.data);
    free(cur);
    free(prev);
    free(vb);
    free(enc);
    free(vc);
    snprintf(msg, len, "meshopt encode failed (out of memory or codec error)");
    return -1;
}

static int mo_decode(bp_peer *p, const bp_seq *s, double v, const uint8_t *in, size_t size,
                     float *frames, char *msg, size_t len)
{
    mo_cfg *m = p->state;
    const uint32_t nv = s->nv;
    const size_t ni = 3 * (size_t)s->ntris;
    bp_grid g;
    size_t off = 0, bsize = 0, boff = 0;
    uint32_t flags, n;
    uint8_t *zbody = NULL;
    const uint8_t *body;
    uint16_t *acc = calloc(4 * (size_t)nv, sizeof *acc), *vb = malloc(8 * (size_t)nv);
    uint32_t *tris = malloc(sizeof *tris * ni);
    int st = -1;
    if (!acc || !vb || !tris || bp_grid_get(&g, in, size, &off) ||
        bp_get_u32(in, size, &off, &flags)) {
        snprintf(msg, len, "bad header or out of memory");
        goto done;
    }
    if (flags & 2) {
        if (bp_zstd_get(in, size, &off, &zbody, &bsize) || off != size) {
            snprintf(msg, len, "bad zstd block");
            goto done;
        }
        body = zbody;
    } else {
        body = in + off;
        bsize = size - off;
    }
    if (bp_get_u32(body, bsize, &boff, &n) || bsize - boff < n ||
        meshopt_decodeIndexBuffer(tris, ni, 4, body + boff, n)) {
        snprintf(msg, len, "bad index buffer");
        goto done;
    }
    boff += n;
    for (size_t t = 0; t < s->ntris; t++)
        if (!bp_same_tri(tris + 3 * t, m->tris + 3 * t)) { /* the codec may rotate triangles */
            snprintf(msg, len, "decoded index buffer differs at triangle %zu", t);
            goto done;
        }
    for (uint32_t f = 0; f < s->nf; f++) {
        if (bp_get_u32(body, bsize, &boff, &n) || bsize - boff < n ||
            meshopt_decodeVertexBuffer(vb, nv, 8, body + boff, n)) {
            snprintf(msg, len, "frame %u: bad vertex buffer", f);
            goto done;
        }
        boff += n;
        for (size_t i = 0; i < 4 * (size_t)nv; i++)
            acc[i] = (flags & 1) && f ? (uint16_t)(acc[i] + vb[i]) : vb[i];
        float *x = frames + 3 * (size_t)f * nv;
        for (uint32_t i = 0; i < nv; i++)
            for (int c = 0; c < 3; c++)
                x[3 * (size_t)i + (size_t)c] = bp_grid_dq(&g, c, acc[4 * (size_t)m->remap[i] + (size_t)c]);
    }
    if (boff != bsize) {
        snprintf(msg, len, "bytes after the last frame");
        goto done;
    }
    st = 0;
done:
    free(zbody);
    free(acc);
    free(vb);
    free(tris);
    return st;
}

static int mo_verify(bp_peer *p, const bp_seq *s, double v, const float *frames, char *msg,
                     size_t len)
{
    bp_grid g;
    bp_grid_init(&g, s, (uint32_t)v);
    double ext = 0;
    for (int c = 0; c < 3; c++)
        ext = fmax(ext, fmax(fabs(s->lo[c]), fabs(s->hi[c])));
    return bp_check_bound(s, frames, 0.5 * sqrt(3.0) * g.step + 4e-7 * ext, msg, len);
}

static int mo_prepare(bp_peer *p, const bp_seq *s, char *msg, size_t len)
{
    mo_cfg *m = p->state;
    free(m->remap);
    free(m->tris);
    m->remap = malloc(sizeof *m->remap * (s->nv ? s->nv : 1));
    m->tris = malloc(sizeof *m->tris * 3 * (s->ntris ? s->ntris : 1));
    if (!m->remap || !m->tris) {
        snprintf(msg, len, "out of memory");
        return -1;
    }
    return 0;
}

static void mo_release(bp_peer *p)
{
    mo_cfg *m = p->state;
    if (m) {
        free(m->remap);
        free(m->tris);
        free(m);
    }
    p->state = NULL;
}

int bp_peer_meshopt(bp_peer *p, int quick, int delta, int zstd)
{
    static const double full[] = {8, 9, 10, 11, 12, 14, 16}, q[] = {8, 10, 12};
    memset(p, 0, sizeof *p);
    mo_cfg *m = calloc(1, sizeof *m);
    if (!m)
        return -1;
    m->delta = delta;
    m->zstd = zstd;
    p->state = m;
    p->name = names[delta != 0][zstd != 0];
    p->param = "bits";
    p->family = zstd ? BP_FAMILY_PEER : BP_FAMILY_OTHER;
    p->nset = quick ? 3 : 7;
    memcpy(p->set, quick ? q : full, sizeof(double) * p->nset);
    p->encode = mo_encode;
    p->decode = mo_decode;
    p->verify = mo_verify;
    p->prepare = mo_prepare;
    p->release = mo_release;
    return 0;
}
#else
int bp_peer_meshopt(bp_peer *p, int quick, int delta, int zstd)
{
    (void)p;
    (void)quick;
    (void)delta;
    (void)zstd;
    return -1;
}
#endif
