#include "common.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <zstd.h>

#ifdef BP_HAVE_MESHOPT
#include <meshoptimizer.h>
#endif

int bp_buf_put(bp_buf *b, const void *p, size_t n)
{
    if (b->size + n > b->cap) {
        size_t cap = b->cap ? b->cap : 4096;
        while (cap < b->size + n)
            cap *= 2;
        uint8_t *d = realloc(b->data, cap);
        if (!d)
            return -1;
        b->data = d;
        b->cap = cap;
    }
    if (n)
        memcpy(b->data + b->size, p, n);
    b->size += n;
    return 0;
}

int bp_buf_u32(bp_buf *b, uint32_t v)
{
    uint8_t x[4] = {(uint8_t)v, (uint8_t)(v >> 8), (uint8_t)(v >> 16), (uint8_t)(v >> 24)};
    return bp_buf_put(b, x, 4);
}

int bp_get_u32(const uint8_t *in, size_t size, size_t *off, uint32_t *v)
{
    if (*off > size || size - *off < 4)
        return -1;
    const uint8_t *p = in + *off;
    *v = (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
    *off += 4;
    return 0;
}

void bp_grid_init(bp_grid *g, const bp_seq *s, uint32_t bits)
{
    double ext = 0;
    for (int c = 0; c < 3; c++) {
        g->lo[c] = s->lo[c];
        ext = fmax(ext, s->hi[c] - s->lo[c]);
    }
    g->bits = bits;
    g->step = ext > 0 ? ext / (double)((1u << bits) - 1) : 1.0;
}

uint32_t bp_grid_q(const bp_grid *g, int c, float x)
{
    double v = floor(((double)x - g->lo[c]) / g->step + 0.5);
    double top = (double)((1u << g->bits) - 1);
    return (uint32_t)(v < 0 ? 0 : v > top ? top : v);
}

float bp_grid_dq(const bp_grid *g, int c, uint32_t q)
{
    return (float)(g->lo[c] + (double)q * g->step);
}

int bp_grid_put(bp_buf *b, const bp_grid *g)
{
    return bp_buf_u32(b, g->bits) || bp_buf_put(b, g->lo, sizeof g->lo) ||
           bp_buf_put(b, &g->step, sizeof g->step);
}

int bp_grid_get(bp_grid *g, const uint8_t *in, size_t size, size_t *off)
{
    if (bp_get_u32(in, size, off, &g->bits) || g->bits < 1 || g->bits > 24 ||
        size - *off < sizeof g->lo + sizeof g->step)
        return -1;
    memcpy(g->lo, in + *off, sizeof g->lo);
    memcpy(&g->step, in + *off + sizeof g->lo, sizeof g->step);
    *off += sizeof g->lo + sizeof g->step;
    return 0;
}

int bp_zstd_put(bp_buf *b, const void *src, size_t n, int level)
{
    size_t cap = ZSTD_compressBound(n);
    uint8_t *tmp = malloc(cap ? cap : 1);
    if (!tmp)
        return -1;
    size_t z = ZSTD_compress(tmp, cap, src, n, level);
    int st = ZSTD_isError(z) || z > UINT32_MAX || bp_buf_u32(b, (uint32_t)z) ||
             bp_buf_put(b, tmp, z);
    free(tmp);
    return st ? -1 : 0;
}

int bp_zstd_get(const uint8_t *in, size_t size, size_t *off, uint8_t **dst, size_t *n)
{
    uint32_t z;
    *dst = NULL;
    if (bp_get_u32(in, size, off, &z) || size - *off < z)
        return -1;
    unsigned long long full = ZSTD_getFrameContentSize(in + *off, z);
    if (full == ZSTD_CONTENTSIZE_ERROR || full == ZSTD_CONTENTSIZE_UNKNOWN || full > SIZE_MAX)
        return -1;
    *dst = malloc(full ? (size_t)full : 1);
    if (!*dst)
        return -1;
    size_t got = ZSTD_decompress(*dst, (size_t)full, in + *off, z);
    if (ZSTD_isError(got) || got != full) {
        free(*dst);
        *dst = NULL;
        return -1;
    }
    *n = got;
    *off += z;
    return 0;
}

int bp_conn_put(bp_buf *b, const bp_seq *s, int level, size_t *bytes)
{
    size_t ni = 3 * (size_t)s->ntris, before = b->size;
#ifdef BP_HAVE_MESHOPT
    unsigned *vc = malloc(sizeof *vc * ni);
    size_t cap = meshopt_encodeIndexBufferBound(ni, s->nv);
    uint8_t *enc = malloc(cap);
    int st = -1;
    if (vc && enc) {
        meshopt_encodeIndexVersion(1);
        meshopt_optimizeVertexCache(vc, s->tris, ni, s->nv);
        size_t n = meshopt_encodeIndexBuffer(enc, cap, vc, ni);
        st = n ? bp_zstd_put(b, enc, n, level) : -1;
    }
    free(vc);
    free(enc);
    if (st)
        return -1;
#else
    if (bp_zstd_put(b, s->tris, sizeof(uint32_t) * ni, level))
        return -1;
#endif
    *bytes = b->size - before;
    return 0;
}

int bp_same_tri(const uint32_t *a, const uint32_t *b)
{
    for (int r = 0; r < 3; r++)
        if (a[0] == b[r] && a[1] == b[(r + 1) % 3] && a[2] == b[(r + 2) % 3])
            return 1;
    return 0;
}

int bp_conn_check(const uint8_t *in, size_t size, size_t *off, const bp_seq *s, char *msg,
                  size_t len)
{
    uint8_t *raw = NULL;
    size_t n = 0, ni = 3 * (size_t)s->ntris;
    if (bp_zstd_get(in, size, off, &raw, &n)) {
        snprintf(msg, len, "connectivity block: bad zstd frame");
        return -1;
    }
    uint32_t *tris = malloc(sizeof *tris * (ni ? ni : 1));
    const uint32_t *ref = s->tris;
    int st = -1;
#ifdef BP_HAVE_MESHOPT
    uint32_t *vc = malloc(sizeof *vc * (ni ? ni : 1));
    if (tris && vc && meshopt_decodeIndexBuffer(tris, ni, 4, raw, n) == 0) {
        meshopt_optimizeVertexCache(vc, s->tris, ni, s->nv);
        ref = vc;
        st = 0;
    }
#else
    if (tris && n == sizeof(uint32_t) * ni) {
        memcpy(tris, raw, n);
        st = 0;
    }
#endif
    for (size_t t = 0; st == 0 && t < s->ntris; t++)
        if (!bp_same_tri(ref + 3 * t, tris + 3 * t)) {
            snprintf(msg, len, "connectivity block: triangle %zu differs", t);
            st = -1;
        }
    if (st && !msg[0])
        snprintf(msg, len, "connectivity block: cannot decode");
#ifdef BP_HAVE_MESHOPT
    free(vc);
#endif
    free(tris);
    free(raw);
    return st;
}

int bp_check_bound(const bp_seq *s, const float *frames, double bound, char *msg, size_t len)
{
    for (uint32_t f = 0; f < s->nf; f++)
        for (uint32_t v = 0; v < s->nv; v++) {
            const float *a = s->pos + 3 * ((size_t)f * s->nv + v);
            const float *b = frames + 3 * ((size_t)f * s->nv + v);
            double d = 0;
            for (int c = 0; c < 3; c++)
                d += ((double)a[c] - b[c]) * ((double)a[c] - b[c]);
            if (!(sqrt(d) <= bound)) {
                snprintf(msg, len, "frame %u vertex %u: error %.3g above the bound %.3g", f, v,
                         sqrt(d), bound);
                return -1;
            }
        }
    snprintf(msg, len, "bound_ok");
    return 0;
}

uint32_t bp_fill_missing(const bp_seq *s, float *frames)
{
    uint32_t missing = 0;
    for (uint32_t v = 0; v < s->nv; v++)
        if (isnan(frames[3 * (size_t)v])) {
            missing++;
            for (uint32_t f = 0; f < s->nf; f++)
                memcpy(frames + 3 * ((size_t)f * s->nv + v), s->pos + 3 * ((size_t)f * s->nv + v),
                       3 * sizeof(float));
        }
    return missing;
}
