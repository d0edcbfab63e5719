/* quant_delta_zstd: the simplest baseline (as ../shared/bench defines it). N-bit isotropic
 * grid over the whole sequence, delta of each vertex to the previous frame (frame 0 against
 * zero), zigzag, planar x / y / z, inside a plane byte planes (all low bytes, then the next;
 * as many planes as the largest zigzagged value of the sequence needs: 1, 2 or 4), values
 * ordered frame-major (f, v) or vertex-major (v, f) — chosen per setting by a trial
 * compression of the first quarter of the frames (at least 8, at most 30) at the same zstd
 * level, part of the timed encode — then zstd. Plus the common connectivity block.
 *
 * Stream: grid, u32 layout (0 frame-major, 1 vertex-major), u32 byte planes, connectivity
 * block, zstd block of the payload. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <zstd.h>

#include "common.h"

static uint32_t zigzag_delta(const bp_seq *s, const bp_grid *g, uint32_t f, size_t i, int c)
{
    int64_t q = bp_grid_q(g, c, s->pos[i]);
    int64_t p = f ? bp_grid_q(g, c, s->pos[i - 3 * (size_t)s->nv]) : 0;
    int64_t d = q - p;
    return (uint32_t)(d >= 0 ? 2 * d : -2 * d - 1);
}

/* Byte planes needed for the zigzagged deltas of frames [0, nf): 1, 2 or 4. */
static uint32_t nplanes(const bp_seq *s, const bp_grid *g, uint32_t nf)
{
    uint32_t m = 0;
    for (uint32_t f = 0; f < nf; f++)
        for (size_t i = 3 * (size_t)f * s->nv; i < 3 * (size_t)(f + 1) * s->nv; i++) {
            uint32_t z = zigzag_delta(s, g, f, i, (int)(i % 3));
            m = z > m ? z : m;
        }
    return m < 256 ? 1 : m < 65536 ? 2 : 4;
}

/* np byte planes of the zigzagged deltas of frames [0, nf) in layout lay into out (size
 * 3 * nf * nv * np). */
static void pack(const bp_seq *s, const bp_grid *g, uint32_t nf, int lay, uint32_t np,
                 uint8_t *out)
{
    const uint32_t nv = s->nv;
    const size_t n = (size_t)nf * nv; /* values per coordinate plane */
    for (int c = 0; c < 3; c++) {
        uint8_t *plane = out + (size_t)c * n * np;
        for (uint32_t f = 0; f < nf; f++)
            for (uint32_t v = 0; v < nv; v++) {
                size_t i = 3 * ((size_t)f * nv + v) + (size_t)c;
                uint32_t z = zigzag_delta(s, g, f, i, c);
                size_t k = lay ? (size_t)v * nf + f : (size_t)f * nv + v;
                for (uint32_t b = 0; b < np; b++)
                    plane[(size_t)b * n + k] = (uint8_t)(z >> (8 * b));
            }
    }
}

static int qdz_encode(bp_peer *p, const bp_seq *s, double v, uint8_t **out, size_t *size,
                      size_t *conn_bytes, char *msg, size_t len)
{
    bp_grid g;
    bp_grid_init(&g, s, (uint32_t)v);
    const uint32_t np = nplanes(s, &g, s->nf);
    size_t full = 3 * (size_t)s->nf * s->nv * np;
    uint8_t *raw = malloc(full ? full : 1);
    bp_buf b = {0};
    if (!raw)
        goto nomem;
    /* layout trial on the first quarter of the frames (8..30 of them) */
    uint32_t nq = s->nf / 4 < 8 ? 8 : s->nf / 4 > 30 ? 30 : s->nf / 4;
    nq = nq > s->nf ? s->nf : nq;
    uint32_t npq = nplanes(s, &g, nq);
    size_t part = 3 * (size_t)nq * s->nv * npq, best = SIZE_MAX;
    size_t cap = ZSTD_compressBound(part);
    uint8_t *tmp = malloc(cap);
    if (!tmp)
        goto nomem;
    uint32_t lay = 0;
    for (int l = 0; l < 2; l++) {
        pack(s, &g, nq, l, npq, raw);
        size_t z = ZSTD_compress(tmp, cap, raw, part, s->zstd_level);
        if (!ZSTD_isError(z) && z < best) {
            best = z;
            lay = (uint32_t)l;
        }
    }
    free(tmp);
    pack(s, &g, s->nf, (int)lay, np, raw);
    if (bp_grid_put(&b, &g) || bp_buf_u32(&b, lay) || bp_buf_u32(&b, np) || bp_conn_put(&b, s, s->zstd_level, conn_bytes) ||
        bp_zstd_put(&b, raw, full, s->zstd_level))
        goto nomem;
    free(raw);
    *out = b.data;
    *size = b.size;
    return 0;
nomem:
    free(raw);
    free(b.data);
    snprintf(msg, len, "out of memory or zstd error");
    return -1;
}

static int qdz_decode(bp_peer *p, const bp_seq *s, double v, const uint8_t *in, size_t size,
                      float *frames, char *msg, size_t len)
{
    bp_grid g;
    size_t off = 0, n = 0;
    uint32_t lay, np;
    uint8_t *raw = NULL;
    if (bp_grid_get(&g, in, size, &off) || bp_get_u32(in, size, &off, &lay) || lay > 1 ||
        bp_get_u32(in, size, &off, &np) || (np != 1 && np != 2 && np != 4)) {
        snprintf(msg, len, "bad header");
        return -1;
    }
    if (bp_conn_check(in, size, &off, s, msg, len))
        return -1;
    const uint32_t nv = s->nv, nf = s->nf;
    const size_t npl = (size_t)nf * nv;
    if (bp_zstd_get(in, size, &off, &raw, &n) || n != 3 * npl * np || off != size) {
        free(raw);
        snprintf(msg, len, "bad payload");
        return -1;
    }
    /* an exact integer accumulator per coordinate: the running quantised value */
    int64_t *acc = calloc(3 * (size_t)nv, sizeof *acc);
    if (!acc) {
        free(raw);
        snprintf(msg, len, "out of memory");
        return -1;
    }
    for (uint32_t f = 0; f < nf; f++)
        for (int c = 0; c < 3; c++) {
            const uint8_t *plane = raw + (size_t)c * npl * np;
            for (uint32_t x = 0; x < nv; x++) {
                size_t k = lay ? (size_t)x * nf + f : (size_t)f * nv + x;
                uint32_t z = 0;
                for (uint32_t b = 0; b < np; b++)
                    z |= (uint32_t)plane[(size_t)b * npl + k] << (8 * b);
                int64_t d = (z & 1) ? -(int64_t)(z >> 1) - 1 : (int64_t)(z >> 1);
                int64_t *a = &acc[3 * (size_t)x + (size_t)c];
                *a += d;
                frames[3 * ((size_t)f * nv + x) + (size_t)c] = bp_grid_dq(&g, c, (uint32_t)*a);
            }
        }
    free(acc);
    free(raw);
    return 0;
}

static int qdz_verify(bp_peer *p, const bp_seq *s, double v, const float *frames, char *msg,
                      size_t len)
{
    bp_grid g;
    bp_grid_init(&g, s, (uint32_t)v);
    /* sqrt(3)/2 step, plus float rounding of the dequantised value */
    double ext = fmax(fmax(fabs(s->lo[0]), fabs(s->hi[0])),
                      fmax(fmax(fabs(s->lo[1]), fabs(s->hi[1])), fmax(fabs(s->lo[2]), fabs(s->hi[2]))));
    return bp_check_bound(s, frames, 0.5 * sqrt(3.0) * g.step + 4e-7 * ext, msg, len);
}

int bp_peer_quant_delta_zstd(bp_peer *p, int quick)
{
    static const double full[] = {8, 9, 10, 11, 12, 14, 16}, q[] = {8, 10, 12};
    memset(p, 0, sizeof *p);
    p->name = "quant_delta_zstd";
    p->param = "bits";
    p->family = BP_FAMILY_PEER;
    p->nset = quick ? 3 : 7;
    memcpy(p->set, quick ? q : full, sizeof(double) * p->nset);
    p->encode = qdz_encode;
    p->decode = qdz_decode;
    p->verify = qdz_verify;
    return 0;
}
