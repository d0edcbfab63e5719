/* Codec speed and decoder memory, in-process, single thread, on one animation.
 *
 * usage: bench_codec ANIM [STEP=0.001] [KEYINT=0] [REPEATS=5] [HIERARCHY=auto|static|adaptive]
 *                    [WINDOW_SEARCH=off|on]
 *
 * Encodes ANIM REPEATS times (rpl_encode_anim), then decodes the stream REPEATS times from
 * memory in one push per chunk-sized window (rpl_decoder_push / rpl_decoder_decode_frame
 * into one caller buffer): the medians as vertex-frames per second, of wall time and of the
 * thread's CPU time (one thread does all of it). Decoder memory is counted
 * by replacing malloc / calloc / realloc / free in this program (as tests/test_decoder_alloc.c
 * does): the peak of live heap bytes during a decode, and the part that scales with the mesh
 * (the peak minus the container reader's two buffers, which are max_chunk_size +
 * max_header_size whatever the mesh), per vertex; and the steady state: the most live bytes
 * between two frames after the first (the I-frame rebuild's transients excluded), minus the
 * same buffers, per vertex. One "key value" per line. */
#include <malloc.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <ripple/decoder.h>
#include <ripple/encoder.h>
#include <ripple/io.h>

#include "bench_time.h"

extern void *__libc_malloc(size_t);
extern void *__libc_calloc(size_t, size_t);
extern void *__libc_realloc(void *, size_t);
extern void __libc_free(void *);

static int counting;
static int64_t live, peak, steady;

static void account(int64_t d)
{
    live += d;
    if (live > peak)
        peak = live;
}

void *malloc(size_t n)
{
    void *p = __libc_malloc(n);
    if (p && counting)
        account((int64_t)malloc_usable_size(p));
    return p;
}

void *calloc(size_t a, size_t b)
{
    void *p = __libc_calloc(a, b);
    if (p && counting)
        account((int64_t)malloc_usable_size(p));
    return p;
}

void *realloc(void *q, size_t n)
{
    int64_t old = q && counting ? (int64_t)malloc_usable_size(q) : 0;
    void *p = __libc_realloc(q, n);
    if (p && counting)
        account((int64_t)malloc_usable_size(p) - old);
    return p;
}

void free(void *p)
{
    if (p && counting)
        account(-(int64_t)malloc_usable_size(p));
    __libc_free(p);
}

/* One full decode; returns the frames decoded (or -1). */
static long decode(const uint8_t *s, size_t n, float *xyz, uint32_t nv)
{
    rpl_decoder *d = NULL;
    if (rpl_decoder_create(&d, NULL) < 0)
        return -1;
    rpl_in_buffer in = {s, n, 0};
    long f = 0;
    for (;;) {
        int st = rpl_decoder_decode_frame(d, xyz, 12, 12 * (size_t)nv);
        if (st == RPL_OK) {
            f++;
            if (f >= 2 && live > steady)
                steady = live; /* between frames, after the first block's I-frame */
            continue;
        }
        if (st == RPL_END)
            break;
        if (st != RPL_NEED_INPUT || in.pos == in.size || rpl_decoder_push(d, &in) < 0) {
            fprintf(stderr, "decode: %s\n", rpl_decoder_error_message(d));
            f = -1;
            break;
        }
    }
    rpl_decoder_destroy(&d);
    return f;
}

int main(int argc, char **argv)
{
    if (argc < 2 || argc > 7) {
        fprintf(stderr, "usage: %s ANIM [STEP=0.001] [KEYINT=0] [REPEATS=5] "
                        "[HIERARCHY=auto|static|adaptive] [WINDOW_SEARCH=off|on]\n", argv[0]);
        return 2;
    }
    double step = argc > 2 ? atof(argv[2]) : 1e-3;
    long keyint = argc > 3 ? atol(argv[3]) : 0;
    int reps = argc > 4 ? atoi(argv[4]) : 5;
    if (!(step > 0 && step <= 1) || keyint < 0 || reps < 1 || reps > 100) {
        fprintf(stderr, "%s: STEP in (0, 1], KEYINT >= 0, REPEATS in 1..100\n", argv[0]);
        return 2;
    }
    rpl_anim a;
    rpl_diag dg;
    rpl_diag_clear(&dg);
    if (rpl_anim_load(&a, argv[1], NULL, &dg)) {
        fprintf(stderr, "%s: %s\n", argv[0], dg.message);
        return 1;
    }
    const uint32_t nv = a.mesh.nverts, nf = a.nframes;
    const double vf = (double)nv * nf;
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    p.rel_step = step;
    p.keyframe_interval = (uint32_t)keyint;
    if (argc > 5)
        p.hierarchy = !strcmp(argv[5], "adaptive") ? RPL_HIERARCHY_ADAPTIVE
                      : !strcmp(argv[5], "static") ? RPL_HIERARCHY_STATIC
                                                   : RPL_HIERARCHY_AUTO;
    p.window_search = argc > 6 && !strcmp(argv[6], "on");
    double te[100], td[100], tec[100], tdc[100];
    rpl_encode_stats es;
    uint8_t *s = NULL;
    size_t n = 0;
    for (int r = 0; r < reps; r++) {
        free(s);
        double t0 = now_s(), c0 = cpu_s();
        if (rpl_encode_anim(&a, &p, &s, &n, &es, &dg)) {
            fprintf(stderr, "%s: %s\n", argv[0], dg.message);
            return 1;
        }
        te[r] = now_s() - t0;
        tec[r] = cpu_s() - c0;
    }
    float *xyz = malloc(12 * (size_t)nv);
    for (int r = 0; r < reps; r++) {
        double t0 = now_s(), c0 = cpu_s();
        long f = decode(s, n, xyz, nv);
        td[r] = now_s() - t0;
        tdc[r] = cpu_s() - c0;
        if (f != (long)nf)
            return 1;
    }
    counting = 1;
    live = peak = steady = 0;
    decode(s, n, xyz, nv);
    counting = 0;
    rpl_decoder_params dp;
    rpl_decoder_default_params(&dp);
    const int64_t fixed = (int64_t)dp.max_chunk_size + 4096;
    printf("anim %s\nhierarchy %s\nvertices %u\nframes %u\nstep %g\nkeyframe_interval %ld\n"
           "bytes %zu\nbpvf %.4f\nblocks %u\nblock_trials %u\n", argv[1],
           p.hierarchy == RPL_HIERARCHY_AUTO       ? "auto"
           : p.hierarchy == RPL_HIERARCHY_ADAPTIVE ? "adaptive"
                                                   : "static",
           nv, nf, step, keyint, n, 8.0 * (double)n / vf, es.blocks, es.block_trials);
    printf("encode_Mvf_s %.3f\ndecode_Mvf_s %.3f\nencode_cpu_Mvf_s %.3f\ndecode_cpu_Mvf_s %.3f\n",
           vf / median(te, reps) * 1e-6, vf / median(td, reps) * 1e-6,
           vf / median(tec, reps) * 1e-6, vf / median(tdc, reps) * 1e-6);
    printf("decoder_peak_bytes %lld\ndecoder_container_buffers %lld\n"
           "decoder_bytes_per_vertex %.1f\ndecoder_steady_bytes_per_vertex %.1f\n"
           "decoder_estimate_bytes %llu\n",
           (long long)peak, (long long)fixed, (double)(peak - fixed) / nv,
           (double)(steady - fixed) / nv,
           (unsigned long long)rpl_decoder_memory_estimate(NULL, s, n));
    free(xyz);
    free(s);
    rpl_anim_free(&a);
    return 0;
}
