/* The codec's entropy coder against zstd on the same symbols: the coded residuals of every
 * frame (common/coefmodel.h), as the decoder reads them back.
 *
 * usage: bench_symbols ANIM [STEP=0.001]
 *
 * Encodes ANIM with the default parameters at STEP, decodes the stream with a measurement
 * hook (src/decode/decoder_internal.h) that hands over each frame's residuals, and compares
 * the FRAM payloads (the context-adaptive range coder) with zstd -19 of the same residuals
 * as zigzag LEB128 varints: one zstd frame per coded frame (what a frame-by-frame decoder
 * could use) and one for the whole sequence (zstd sees every frame: an upper bound on what
 * it can do), and with the order-0 entropy of the residuals. One "key value" per line. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zstd.h>

#include <ripple/decoder.h>
#include <ripple/encoder.h>
#include <ripple/io.h>

#include "decode/decoder_internal.h"

typedef struct {
    uint8_t *all;          /* every frame's varints */
    size_t all_size, all_cap;
    uint8_t *tmp;          /* one frame's */
    size_t tmp_cap;
    uint64_t zstd_frames;  /* sum of per-frame zstd sizes */
    uint64_t rc_bytes;     /* sum of FRAM payloads */
    uint64_t symbols, zeros;
    uint64_t hist[64];     /* |r| histogram: 0..62, 63 = larger (entropy below) */
    uint64_t frames;
    int failed;
} acc;

static size_t put_varint(uint8_t *p, uint32_t v)
{
    size_t n = 0;
    while (v >= 0x80) {
        p[n++] = (uint8_t)(v | 0x80);
        v >>= 7;
    }
    p[n++] = (uint8_t)v;
    return n;
}

static void sink(void *user, uint32_t frame, int iframe, const int32_t *r, size_t n,
                 uint32_t payload)
{
    (void)frame;
    (void)iframe;
    acc *a = user;
    if (a->tmp_cap < 5 * n) {
        free(a->tmp);
        a->tmp_cap = 5 * n;
        a->tmp = malloc(a->tmp_cap);
    }
    if (a->all_cap - a->all_size < 5 * n) {
        a->all_cap = 2 * a->all_cap + 5 * n;
        uint8_t *x = realloc(a->all, a->all_cap);
        if (!x) {
            a->failed = 1;
            return;
        }
        a->all = x;
    }
    if (!a->tmp) {
        a->failed = 1;
        return;
    }
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        uint32_t z = r[i] >= 0 ? 2u * (uint32_t)r[i] : 2u * (uint32_t)(-(int64_t)r[i]) - 1u;
        k += put_varint(a->tmp + k, z);
        uint32_t m = r[i] < 0 ? (uint32_t)(-(int64_t)r[i]) : (uint32_t)r[i];
        a->hist[m > 63 ? 63 : m]++;
        a->zeros += r[i] == 0;
    }
    a->symbols += n;
    memcpy(a->all + a->all_size, a->tmp, k);
    a->all_size += k;
    size_t bound = ZSTD_compressBound(k);
    uint8_t *z = malloc(bound);
    if (!z) {
        a->failed = 1;
        return;
    }
    size_t zs = ZSTD_compress(z, bound, a->tmp, k, 19);
    free(z);
    if (ZSTD_isError(zs)) {
        a->failed = 1;
        return;
    }
    a->zstd_frames += zs;
    a->rc_bytes += payload;
    a->frames++;
}

int main(int argc, char **argv)
{
    if (argc < 2 || argc > 3) {
        fprintf(stderr, "usage: %s ANIM [STEP=0.001]\n", argv[0]);
        return 2;
    }
    double step = argc > 2 ? atof(argv[2]) : 1e-3;
    rpl_anim an;
    rpl_diag dg;
    rpl_diag_clear(&dg);
    if (!(step > 0 && step <= 1) || rpl_anim_load(&an, argv[1], NULL, &dg)) {
        fprintf(stderr, "%s: %s\n", argv[0], step > 0 ? dg.message : "bad STEP");
        return 1;
    }
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    p.rel_step = step;
    uint8_t *s = NULL;
    size_t n = 0;
    if (rpl_encode_anim(&an, &p, &s, &n, NULL, &dg)) {
        fprintf(stderr, "%s: %s\n", argv[0], dg.message);
        return 1;
    }
    const uint32_t nv = an.mesh.nverts;
    rpl_decoder *d = NULL;
    if (rpl_decoder_create(&d, NULL))
        return 1;
    acc a;
    memset(&a, 0, sizeof a);
    float *xyz = malloc(12 * (size_t)nv);
    rpl_in_buffer in = {s, 0, 0};
    rpl_decoder_info info;
    /* byte by byte until the index is read, so the hook sees frame 0 */
    while (rpl_decoder_get_info(d, &info) == RPL_NEED_INPUT && in.size < n) {
        in.size++;
        if (rpl_decoder_push(d, &in) < 0)
            return 1;
    }
    if (rpl_decoder_set_symbol_sink(d, sink, &a) < 0)
        return 1;
    in.size = n;
    int st;
    for (;;) {
        st = rpl_decoder_decode_frame(d, xyz, 12, 12 * (size_t)nv);
        if (st == RPL_OK)
            continue;
        if (st != RPL_NEED_INPUT || rpl_decoder_push(d, &in) < 0)
            break;
    }
    if (st != RPL_END || a.failed || a.frames != an.nframes) {
        fprintf(stderr, "%s: decode failed\n", argv[0]);
        return 1;
    }
    size_t bound = ZSTD_compressBound(a.all_size);
    uint8_t *z = malloc(bound);
    size_t zall = ZSTD_compress(z, bound, a.all, a.all_size, 19);
    if (ZSTD_isError(zall))
        return 1;
    double h = 0; /* order-0 entropy of |r| plus one sign bit per nonzero */
    for (int i = 0; i < 64; i++)
        if (a.hist[i]) {
            double q = (double)a.hist[i] / (double)a.symbols;
            h -= (double)a.hist[i] * log2(q);
        }
    h += (double)(a.symbols - a.zeros);
    printf("anim %s\nstep %g\nframes %llu\nsymbols %llu\nzero_fraction %.4f\n", argv[1], step,
           (unsigned long long)a.frames, (unsigned long long)a.symbols,
           (double)a.zeros / (double)a.symbols);
    printf("range_coder_bytes %llu\nrange_coder_bits_per_symbol %.4f\n",
           (unsigned long long)a.rc_bytes, 8.0 * (double)a.rc_bytes / (double)a.symbols);
    printf("zstd19_per_frame_bytes %llu\nzstd19_per_frame_bits_per_symbol %.4f\n",
           (unsigned long long)a.zstd_frames, 8.0 * (double)a.zstd_frames / (double)a.symbols);
    printf("zstd19_whole_bytes %zu\nzstd19_whole_bits_per_symbol %.4f\n", zall,
           8.0 * (double)zall / (double)a.symbols);
    printf("order0_entropy_bits_per_symbol %.4f\n", h / (double)a.symbols);
    free(z);
    free(a.all);
    free(a.tmp);
    free(xyz);
    free(s);
    rpl_decoder_destroy(&d);
    rpl_anim_free(&an);
    return 0;
}
