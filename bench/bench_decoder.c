/* bench_decoder: the decoder as an engine component, on every sequence of a data folder.
 *
 * usage: bench_decoder DATA_DIR [--seq NAME]... [--bpvf R] [--reps N] [--keyint K]
 *                      [--seek F] [--no-peers] [-o OUT.md]
 *        bench_decoder --decode STREAM.rpl [--level K] [--normals] [--frames N] [--prepare]
 *        bench_decoder --memory STREAM.rpl...
 *
 * Per sequence (DATA_DIR/NAME/anim.pc2 + mesh.obj), ripple encodes at the default settings
 * with rate control at --bpvf R (default 2) — one stream with a single block (the default)
 * and one with a random-access block every --keyint K frames (default 30) — and a consumer
 * like an engine's decodes them from memory, pushing 4 KiB pieces (before each frame, as
 * many as the decoder takes: it reads a window ahead while frames wait) and reading each
 * frame into its own buffer:
 * - throughput: vertex-frames per second of a whole decode, positions only and positions +
 *   normals (median of --reps runs, default 5), beside meshoptimizer (vertex codec on
 *   12-bit frame deltas + zstd) and Draco (edgebreaker, 11 bits) decoding the same sequence
 *   in the same run;
 * - hitches: the time of every frame (from handing out one frame to handing out the next,
 *   input pushes included) of both streams: median, 99th percentile, maximum, and the
 *   first frame (header, MESH, HIER and the first I-frame), as ratios to the median; and the
 *   same ratios after rpl_decoder_prepare() (pushes and prepare before the first frame, as an
 *   engine's load time, not counted in it);
 * - seeking: create a decoder, read the stream's head, seek to frame --seek F (default 150,
 *   or the last frame when shorter) and decode it, on both streams (median of --reps);
 * - memory: the decoder's peak heap (what it held from its allocator at once,
 *   rpl_decoder_get_memory()) against rpl_decoder_memory_estimate();
 * - level of detail: milliseconds per frame of a whole decode at each pyramid level.
 * Every time is the calling thread's CPU time (CLOCK_THREAD_CPUTIME_ID): the decoder is
 * single-threaded, and a loaded machine preempts a process for whole scheduler slices that
 * a wall clock would count as hitches.
 * --decode runs one decode of a stream file, or of its first --frames N frames (for
 * callgrind: bench/decode_instructions.py divides its instruction count by the vertex-frames;
 * bench/first_frame_instructions.py counts decode_stream's instructions for one frame and for
 * all, the first frame's set-up against a later frame's cost); with --prepare the decode calls
 * rpl_decoder_prepare() before its first frame (bench/frame_instructions.py --prepare).
 * --memory decodes each stream file
 * whole (in 4 KiB pushes, as the other decodes) and prints a table of its peak heap — what the decoder held at once from
 * its allocator (rpl_decoder_get_memory(): every block at the size asked of the allocator,
 * zstd's included) — against the decoder's own bound and rpl_decoder_memory_estimate() of
 * the stream.
 *
 * Exit codes: 0 ok, 1 bad input or a failed decode, 2 usage. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/decoder.h>
#include <ripple/encoder.h>
#include <ripple/io.h>

#include "bench_time.h"
#include "peers/peers.h"

enum { MAX_SEQS = 64, MAX_REPS = 25, PIECE = 4096 };

typedef struct opts {
    const char *data, *out, *decode;
    int memory; /* --memory: the stream files are argv[first_file ..] */
    int first_file;
    const char *seqs[MAX_SEQS];
    int nseqs, reps, peers, normals;
    int prepare; /* --decode --prepare: rpl_decoder_prepare() before the first frame */
    double bpvf;
    uint32_t keyint, seek, level;
    long frames; /* --decode: stop after this many frames (0: all) */
} opts;

/* Pieces pushed into d from in over s (n bytes) for as long as d takes them all (a push
 * takes nothing when it needs nothing): RPL_OK, RPL_NEED_INPUT or the error. */
static int push_pieces(rpl_decoder *d, rpl_in_buffer *in, size_t n)
{
    int st = RPL_OK;
    do {
        if (in->pos == in->size && in->size < n)
            in->size = n - in->size < PIECE ? n : in->size + PIECE;
        if (in->pos < in->size)
            st = rpl_decoder_push(d, in);
    } while (st >= 0 && in->pos == in->size && in->size < n);
    return st;
}

/* As an engine's load time: pieces pushed until rpl_decoder_prepare() says the first frame
 * and those after it are normal frames (or all is pushed: the decode finds what is
 * missing). RPL_OK or the error (message printed). */
static int prepare_start(rpl_decoder *d, rpl_in_buffer *in, size_t n)
{
    for (;;) {
        int st = push_pieces(d, in, n);
        if (st >= 0)
            st = rpl_decoder_prepare(d);
        if (st == RPL_NEED_INPUT && in->size < n)
            continue;
        if (st < 0)
            fprintf(stderr, "bench_decoder: prepare: %s\n", rpl_decoder_error_message(d));
        return st < 0 ? st : RPL_OK;
    }
}

/* A decode from memory in PIECE-byte pushes into the caller's buffers, of the first max
 * frames (0: all); prepare: rpl_decoder_prepare() first (prepare_start(), not counted in
 * the first frame's time). frame_s (may be NULL) receives the time of every frame, mem (may
 * be NULL) what the decoder held from its allocator at the end. Returns the frames decoded,
 * or -1 (message printed). */
static long decode_stream(const uint8_t *s, size_t n, const rpl_decoder_params *dp, float *xyz,
                          float *nrm, size_t cap, double *frame_s, rpl_decoder_memory *mem,
                          long max, int prepare)
{
    rpl_decoder *d = NULL;
    if (rpl_decoder_create(&d, dp) < 0)
        return -1;
    rpl_in_buffer in = {s, 0, 0};
    long f = 0;
    if (prepare && prepare_start(d, &in, n) < 0) {
        rpl_decoder_destroy(&d);
        return -1;
    }
    double t = cpu_s();
    /* as an engine with the asset in memory: before each frame is read, pieces are pushed
     * for as long as the decoder takes them all, so that it can read a window ahead while
     * frames wait (a push takes nothing when it needs nothing) */
    for (;;) {
        int st = push_pieces(d, &in, n);
        if (st < 0) {
            fprintf(stderr, "bench_decoder: decode: %s\n", rpl_decoder_error_message(d));
            f = -1;
            break;
        }
        rpl_frame_out o = {.xyz = xyz, .xyz_stride = 12, .xyz_capacity = cap,
                           .normals = nrm, .normal_stride = 12, .normal_capacity = cap};
        st = rpl_decoder_read_frame(d, &o);
        if (st == RPL_OK) {
            if (frame_s) {
                double t1 = cpu_s();
                frame_s[f] = t1 - t;
                t = t1;
            }
            if (++f == max)
                break;
            continue;
        }
        if (st == RPL_END)
            break;
        if (st == RPL_NEED_INPUT && in.pos == in.size && in.size == n &&
            (st = rpl_decoder_finish(d)) == RPL_OK)
            continue;
        if (st < 0) {
            fprintf(stderr, "bench_decoder: decode: %s\n", rpl_decoder_error_message(d));
            f = -1;
            break;
        }
    }
    if (mem)
        rpl_decoder_get_memory(d, mem);
    rpl_decoder_destroy(&d);
    return f;
}

/* Seconds to reach frame `target` of stream s from a new decoder: the head, the seek, then
 * the pushes until that frame is handed out; -1 on failure. */
static double seek_time(const uint8_t *s, size_t n, uint32_t target, float *xyz, size_t cap)
{
    double t0 = cpu_s();
    rpl_decoder *d = NULL;
    if (rpl_decoder_create(&d, NULL) < 0)
        return -1;
    rpl_in_buffer in = {s, 0, 0};
    rpl_decoder_info info;
    int seeked = 0, st;
    double t = -1;
    for (;;) {
        if (!seeked && rpl_decoder_get_info(d, &info) == RPL_OK) {
            uint64_t off = 0;
            if (rpl_decoder_seek(d, target, &off) < 0)
                break;
            in.pos = in.size = (size_t)off;
            seeked = 1;
        }
        if (seeked) {
            rpl_frame_out o = {.xyz = xyz, .xyz_stride = 12, .xyz_capacity = cap};
            st = rpl_decoder_read_frame(d, &o);
            if (st == RPL_OK) {
                if (o.frame == target)
                    t = cpu_s() - t0;
                break;
            }
            if (st != RPL_NEED_INPUT)
                break;
        }
        if (in.pos == in.size) {
            if (in.size == n)
                break;
            in.size = n - in.size < PIECE ? n : in.size + PIECE;
        }
        if (rpl_decoder_push(d, &in) < 0)
            break;
    }
    rpl_decoder_destroy(&d);
    return t;
}

static double percentile(double *v, long n, double p)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    long i = (long)ceil(p * (double)n) - 1;
    return v[i < 0 ? 0 : i >= n ? n - 1 : i];
}

/* The frame times of stream s (nf frames; ft: room for them), the median of reps runs per
 * frame, after rpl_decoder_prepare() when prepare: d = the first frame, and the median,
 * 99th percentile and maximum of the others. 0, or -1 when a decode failed. */
static int frame_times(const uint8_t *s, size_t n, const rpl_decoder_params *dp, float *xyz,
                       float *nrm, size_t cap, double *ft, uint32_t nf, int reps, int prepare,
                       double d[4])
{
    double *acc = calloc((size_t)nf * reps, sizeof(double));
    if (!acc)
        return -1;
    for (int r = 0; r < reps; r++) {
        if (decode_stream(s, n, dp, xyz, nrm, cap, ft, NULL, 0, prepare) != (long)nf) {
            free(acc);
            return -1;
        }
        for (uint32_t f = 0; f < nf; f++)
            acc[(size_t)f * reps + r] = ft[f];
    }
    for (uint32_t f = 0; f < nf; f++)
        ft[f] = median(acc + (size_t)f * reps, reps);
    free(acc);
    d[0] = ft[0];
    double *rest = ft + 1;
    const long nr = (long)nf - 1;
    d[1] = nr > 0 ? percentile(rest, nr, 0.5) : d[0];
    d[2] = nr > 0 ? percentile(rest, nr, 0.99) : d[0];
    d[3] = nr > 0 ? rest[nr - 1] : d[0]; /* sorted by percentile() */
    return 0;
}

/* Median decode throughput of a peer at setting v on sequence q (Mvf/s), or 0. */
static double peer_speed(bp_peer *p, const bp_seq *q, double v, int reps, float *frames)
{
    char msg[512];
    uint8_t *buf = NULL;
    size_t size = 0, conn = 0;
    double r = 0, td[MAX_REPS];
    if ((p->prepare && p->prepare(p, q, msg, sizeof msg)) ||
        p->encode(p, q, v, &buf, &size, &conn, msg, sizeof msg))
        goto done;
    for (int i = 0; i < reps; i++) {
        double t0 = cpu_s();
        if (p->decode(p, q, v, buf, size, frames, msg, sizeof msg))
            goto done;
        td[i] = cpu_s() - t0;
    }
    if (p->verify(p, q, v, frames, msg, sizeof msg))
        goto done;
    r = (double)q->nv * q->nf / median(td, reps) * 1e-6;
done:
    if (r == 0)
        fprintf(stderr, "bench_decoder: %s: %s\n", p->name, msg);
    free(buf);
    if (p->release)
        p->release(p);
    return r;
}

static int encode_at(const rpl_anim *a, double bpvf, uint32_t keyint, uint8_t **s, size_t *n)
{
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    p.target_bpvf = bpvf;
    p.keyframe_interval = keyint;
    rpl_diag dg;
    rpl_diag_clear(&dg);
    int st = rpl_encode_anim(a, &p, s, n, NULL, &dg);
    if (st < 0)
        fprintf(stderr, "bench_decoder: encode: %s\n", dg.message);
    return st;
}

static int run_sequence(const opts *op, const char *name, FILE *out)
{
    char path[4096], mesh[4096];
    snprintf(path, sizeof path, "%s/%s/anim.pc2", op->data, name);
    snprintf(mesh, sizeof mesh, "%s/%s/mesh.obj", op->data, name);
    rpl_anim a;
    rpl_diag dg;
    rpl_diag_clear(&dg);
    rpl_read_opts ro;
    memset(&ro, 0, sizeof ro);
    ro.mesh_path = mesh;
    rpl_limits_default(&ro.limits);
    if (rpl_anim_load(&a, path, &ro, &dg)) {
        fprintf(stderr, "bench_decoder: %s\n", dg.message);
        return 1;
    }
    const uint32_t nv = a.mesh.nverts, nf = a.nframes;
    const double vf = (double)nv * nf;
    const size_t cap = 12 * (size_t)nv;
    uint8_t *s1 = NULL, *sk = NULL;
    size_t n1 = 0, nk = 0;
    int rc = 1;
    float *xyz = malloc(cap), *nrm = malloc(cap), *frames = malloc(cap * nf);
    double *ft = malloc(sizeof(double) * nf), td[MAX_REPS], tn[MAX_REPS];
    if (!xyz || !nrm || !frames || !ft || encode_at(&a, op->bpvf, 0, &s1, &n1) < 0 ||
        encode_at(&a, op->bpvf, op->keyint, &sk, &nk) < 0)
        goto done;
    rpl_decoder_params dp;
    rpl_decoder_default_params(&dp);
    /* throughput */
    for (int r = 0; r < op->reps; r++) {
        double t0 = cpu_s();
        if (decode_stream(s1, n1, &dp, xyz, NULL, cap, NULL, NULL, 0, 0) != (long)nf)
            goto done;
        td[r] = cpu_s() - t0;
        t0 = cpu_s();
        if (decode_stream(s1, n1, &dp, xyz, nrm, cap, NULL, NULL, 0, 0) != (long)nf)
            goto done;
        tn[r] = cpu_s() - t0;
    }
    const double mvf = vf / median(td, op->reps) * 1e-6, mvfn = vf / median(tn, op->reps) * 1e-6;
    /* the peers on the same sequence */
    double mo = 0, dr = 0;
    if (op->peers) {
        bp_seq q = {.name = name, .anim = &a, .nv = nv, .nf = nf, .ntris = a.mesh.ntris,
                    .tris = a.mesh.tris, .pos = a.frames, .zstd_level = 19};
        for (int c = 0; c < 3; c++) {
            q.lo[c] = INFINITY;
            q.hi[c] = -INFINITY;
        }
        for (size_t i = 0; i < 3 * (size_t)nv * nf; i++) {
            q.lo[i % 3] = fmin(q.lo[i % 3], a.frames[i]);
            q.hi[i % 3] = fmax(q.hi[i % 3], a.frames[i]);
        }
        bp_peer p;
        if (bp_peer_meshopt(&p, 1, 1, 1) == 0)
            mo = peer_speed(&p, &q, 12, op->reps, frames);
        if (bp_peer_draco(&p, 1, 5) == 0)
            dr = peer_speed(&p, &q, 11, op->reps, frames);
    }
    /* hitches: the frame times of both streams, median of reps per frame */
    double dist1[4], distk[4], prep1[4], prepk[4]; /* first, p50, p99, max */
    if (frame_times(s1, n1, &dp, xyz, nrm, cap, ft, nf, op->reps, 0, dist1) < 0 ||
        frame_times(sk, nk, &dp, xyz, nrm, cap, ft, nf, op->reps, 0, distk) < 0 ||
        frame_times(s1, n1, &dp, xyz, nrm, cap, ft, nf, op->reps, 1, prep1) < 0 ||
        frame_times(sk, nk, &dp, xyz, nrm, cap, ft, nf, op->reps, 1, prepk) < 0)
        goto done;
    const double first = distk[0], p50 = distk[1], p99 = distk[2], mx = distk[3];
    /* seeking */
    const uint32_t target = op->seek < nf ? op->seek : nf - 1;
    double ts1[MAX_REPS], tsk[MAX_REPS];
    for (int r = 0; r < op->reps; r++) {
        ts1[r] = seek_time(s1, n1, target, xyz, cap);
        tsk[r] = seek_time(sk, nk, target, xyz, cap);
        if (ts1[r] < 0 || tsk[r] < 0) {
            fprintf(stderr, "bench_decoder: %s: the seek to frame %u failed\n", name, target);
            goto done;
        }
    }
    /* memory: the most the decoder held from its allocator at once */
    rpl_decoder_memory mem;
    {
        long f = decode_stream(s1, n1, &dp, xyz, nrm, cap, NULL, &mem, 0, 0);
        if (f != (long)nf)
            goto done;
    }
    const uint64_t est = rpl_decoder_memory_estimate(NULL, s1, n1);
    /* level of detail */
    rpl_decoder_info info;
    {
        rpl_decoder *d = NULL;
        rpl_in_buffer in = {s1, n1, 0};
        if (rpl_decoder_create(&d, NULL) < 0)
            goto done;
        while (rpl_decoder_get_info(d, &info) == RPL_NEED_INPUT && rpl_decoder_push(d, &in) >= 0)
            ;
        rpl_decoder_destroy(&d);
    }
    char lod[512] = "";
    size_t at = 0;
    for (uint32_t k = 0; k < info.levels && at < sizeof lod - 32; k++) {
        rpl_decoder_params lp = dp;
        lp.level = k;
        double tl[MAX_REPS];
        for (int r = 0; r < op->reps; r++) {
            double t0 = cpu_s();
            if (decode_stream(s1, n1, &lp, xyz, nrm, cap, NULL, NULL, 0, 0) != (long)nf)
                goto done;
            tl[r] = cpu_s() - t0;
        }
        at += (size_t)snprintf(lod + at, sizeof lod - at, "%s%.3f", k ? " / " : "",
                               median(tl, op->reps) / nf * 1e3);
    }
    fprintf(out,
            "| %s | %.2f | %.2f | %.2f | %.1f | %.1f | %.3f / %.3f / %.3f (%.1fx / %.1fx) | "
            "%.3f / %.3f / %.3f (%.1fx / %.1fx) | "
            "%.2f (%.1fx) | %.1fx / %.1fx / %.1fx, %.1fx / %.1fx / %.1fx | "
            "%.1f / %.1f | %.1f / %.1f MiB (%.2fx) | %s |\n",
            name, 8.0 * (double)n1 / vf, mvf, mvfn, mo, dr, dist1[1] * 1e3, dist1[2] * 1e3,
            dist1[3] * 1e3, dist1[2] / dist1[1], dist1[3] / dist1[1], p50 * 1e3, p99 * 1e3,
            mx * 1e3, p99 / p50, mx / p50, first * 1e3, first / p50, prep1[0] / prep1[1],
            prep1[2] / prep1[1], prep1[3] / prep1[1], prepk[0] / prepk[1], prepk[2] / prepk[1],
            prepk[3] / prepk[1], median(ts1, op->reps) * 1e3,
            median(tsk, op->reps) * 1e3, mem.peak / 1048576.0, est / 1048576.0,
            mem.peak ? (double)est / (double)mem.peak : 0.0, lod);
    fflush(out);
    rc = 0;
done:
    free(s1);
    free(sk);
    free(xyz);
    free(nrm);
    free(frames);
    free(ft);
    rpl_anim_free(&a);
    return rc;
}

/* A whole stream file, malloc'd (NULL: message printed). */
static uint8_t *read_stream(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        perror(path);
        return NULL;
    }
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    uint8_t *s = malloc(n > 0 ? (size_t)n : 1);
    if (!s || n <= 0 || fread(s, 1, (size_t)n, f) != (size_t)n) {
        fclose(f);
        free(s);
        fprintf(stderr, "bench_decoder: cannot read %s\n", path);
        return NULL;
    }
    fclose(f);
    *size = (size_t)n;
    return s;
}

/* The stream's info (its head read by a throwaway decoder). RPL_OK or an error (message
 * printed). */
static int stream_info(const uint8_t *s, size_t n, const char *path, rpl_decoder_info *info)
{
    rpl_decoder *d = NULL;
    rpl_in_buffer in = {s, n, 0};
    int st = rpl_decoder_create(&d, NULL);
    while (st >= 0 && (st = rpl_decoder_get_info(d, info)) == RPL_NEED_INPUT)
        st = rpl_decoder_push(d, &in);
    rpl_decoder_destroy(&d);
    if (st < 0)
        fprintf(stderr, "bench_decoder: %s: not a stream\n", path);
    return st < 0 ? st : RPL_OK;
}

/* --memory: each stream decoded whole; its peaks against the bound and the estimate. */
static int memory_files(int argc, char **argv, const opts *op)
{
    printf("| stream | vertices | triangles | frames | peak | bound (/ peak) | estimate | "
           "estimate / peak |\n|---|---:|---:|---:|---:|---:|---:|---:|\n");
    int rc = 0;
    for (int i = op->first_file; i < argc; i++) {
        size_t n = 0;
        uint8_t *s = read_stream(argv[i], &n);
        rpl_decoder_info info;
        if (!s || stream_info(s, n, argv[i], &info) < 0) {
            free(s);
            rc = 1;
            continue;
        }
        const size_t cap = 12 * (size_t)info.vertices;
        float *xyz = malloc(cap);
        rpl_decoder_memory m = {0};
        long f = -1;
        if (xyz) {
            rpl_decoder_params dp;
            rpl_decoder_default_params(&dp);
            f = decode_stream(s, n, &dp, xyz, NULL, cap, NULL, &m, 0, 0);
            const uint64_t est = rpl_decoder_memory_estimate(NULL, s, n);
            if (f == (long)info.frames)
                printf("| %s | %u | %u | %u | %.3f MB | %.3f MB (%.2fx) | %.3f MB | **%.2fx** |\n",
                       argv[i], info.vertices, info.triangles, info.frames, m.peak * 1e-6,
                       m.bound * 1e-6, (double)m.bound / (double)m.peak, est * 1e-6,
                       (double)est / (double)m.peak);
        }
        if (f != (long)info.frames) {
            fprintf(stderr, "bench_decoder: %s: the decode failed\n", argv[i]);
            rc = 1;
        }
        free(xyz);
        free(s);
    }
    return rc;
}

/* --decode: one decode of a stream file (for callgrind). */
static int decode_file(const opts *op)
{
    size_t n = 0;
    uint8_t *s = read_stream(op->decode, &n);
    if (!s)
        return 1;
    rpl_decoder_params dp;
    rpl_decoder_default_params(&dp);
    dp.level = op->level;
    /* the vertex count first, for the buffers */
    rpl_decoder_info info;
    if (stream_info(s, n, op->decode, &info) < 0) {
        free(s);
        return 1;
    }
    const size_t cap = 12 * (size_t)info.vertices;
    float *xyz = malloc(cap), *nrm = malloc(cap);
    long fr = xyz && nrm ? decode_stream(s, n, &dp, xyz, op->normals ? nrm : NULL, cap, NULL,
                                         NULL, op->frames, op->prepare)
                         : -1;
    printf("frames %ld\nvertices %u\nvertex_frames %.0f\n", fr, info.vertices,
           (double)fr * info.vertices);
    free(xyz);
    free(nrm);
    free(s);
    return fr == (op->frames > 0 && op->frames < (long)info.frames ? op->frames
                                                                    : (long)info.frames)
               ? 0
               : 1;
}

static int usage(void)
{
    fprintf(stderr, "usage: bench_decoder DATA_DIR [--seq NAME]... [--bpvf R] [--reps N] "
                    "[--keyint K] [--seek F] [--no-peers] [-o OUT.md]\n"
                    "       bench_decoder --decode STREAM.rpl [--level K] [--normals] "
                    "[--frames N] [--prepare]\n"
                    "       bench_decoder --memory STREAM.rpl...\n");
    return 2;
}

int main(int argc, char **argv)
{
    opts op = {.reps = 5, .peers = 1, .bpvf = 2, .keyint = 30, .seek = 150};
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--seq") && v && op.nseqs < MAX_SEQS)
            op.seqs[op.nseqs++] = argv[++i];
        else if (!strcmp(a, "--bpvf") && v)
            op.bpvf = atof(argv[++i]);
        else if (!strcmp(a, "--reps") && v)
            op.reps = atoi(argv[++i]);
        else if (!strcmp(a, "--keyint") && v)
            op.keyint = (uint32_t)atoi(argv[++i]);
        else if (!strcmp(a, "--seek") && v)
            op.seek = (uint32_t)atoi(argv[++i]);
        else if (!strcmp(a, "--level") && v)
            op.level = (uint32_t)atoi(argv[++i]);
        else if (!strcmp(a, "--decode") && v)
            op.decode = argv[++i];
        else if (!strcmp(a, "--memory") && v) {
            op.memory = 1;
            op.first_file = i + 1;
            break;
        } else if (!strcmp(a, "--frames") && v)
            op.frames = atol(argv[++i]);
        else if (!strcmp(a, "--prepare"))
            op.prepare = 1;
        else if (!strcmp(a, "--normals"))
            op.normals = 1;
        else if (!strcmp(a, "--no-peers"))
            op.peers = 0;
        else if (!strcmp(a, "-o") && v)
            op.out = argv[++i];
        else if (a[0] != '-' && !op.data)
            op.data = a;
        else
            return usage();
    }
    if (op.memory)
        return memory_files(argc, argv, &op);
    if (op.decode)
        return decode_file(&op);
    if (!op.data || op.reps < 1 || op.reps > MAX_REPS || !(op.bpvf > 0))
        return usage();
    static const char *all[] = {"chicken-crossing", "cloth-drape", "cloth-flag", "dance",
                                "elastic-cow", "horse-gallop", "walking-cat"};
    if (!op.nseqs)
        for (size_t i = 0; i < sizeof all / sizeof *all; i++)
            op.seqs[op.nseqs++] = all[i];
    FILE *out = op.out ? fopen(op.out, "w") : stdout;
    if (!out) {
        perror(op.out);
        return 2;
    }
    fprintf(out,
            "| sequence | bpvf | ripple Mvf/s | + normals | meshopt Mvf/s | Draco Mvf/s | frame ms "
            "p50 / p99 / max, one block (p99, max / p50) | frame ms p50 / p99 / max, keyint %u "
            "(p99, max / p50) | first frame ms (/ p50), keyint %u | after rpl_decoder_prepare(): "
            "first / p50, p99 / p50, max / p50, one block, keyint %u | seek to %u ms: one block / "
            "keyint %u | heap peak / estimate | ms per frame at level 0 / 1 / "
            "... |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
            op.keyint, op.keyint, op.keyint, op.seek, op.keyint);
    int rc = 0;
    for (int i = 0; i < op.nseqs; i++)
        rc |= run_sequence(&op, op.seqs[i], out);
    if (op.out)
        fclose(out);
    return rc;
}
