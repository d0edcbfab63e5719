/* Decoder throughput as an engine sees it: each .rpl stream is read into memory once, then
 * decoded REPS times with the streaming decoder, pushed in pieces of PUSH bytes (default
 * 4 KiB) and read into one caller buffer (positions, and normals with --normals), one thread.
 *
 * usage: bench_decode [--reps N] [--push BYTES] [--normals] [--json] STREAM.rpl...
 *
 * Per stream: vertex-frames per second from the median over the runs of the thread's CPU
 * time (robust to other jobs on the machine) and of the wall time, and the distribution of
 * the time to get each frame out (from the push that completes it to the read; frame 0
 * includes the stream's headers, the hierarchy and the first block's set-up) of the median
 * run: p50 / p99 / max, and frame 0. --json prints one object per stream per line.
 * bench/decode_instructions.py runs this under callgrind for instructions per vertex-frame. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <ripple/decoder.h>

#include "bench_time.h"

static double thread_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

typedef struct run {
    double cpu, wall;
    double *frame_s; /* per frame: the wall time from the previous frame's read */
    uint32_t vertices, frames;
} run;

/* One decode of the stream; 0 or -1 with a message. */
static int decode_once(const uint8_t *buf, size_t n, size_t push, int normals, run *r)
{
    rpl_decoder *d = NULL;
    int st = rpl_decoder_create(&d, NULL);
    if (st < 0)
        return -1;
    rpl_in_buffer in = {buf, 0, 0};
    float *xyz = NULL, *nrm = NULL;
    size_t cap = 0;
    rpl_decoder_info info;
    uint32_t f = 0;
    const double c0 = thread_s(), w0 = now_s();
    double last = w0;
    for (;;) {
        if (!xyz && rpl_decoder_get_info(d, &info) == RPL_OK) {
            cap = sizeof(float) * 3 * (size_t)info.vertices;
            xyz = malloc(cap);
            nrm = normals ? malloc(cap) : NULL;
            if (!r->frame_s)
                r->frame_s = calloc(info.frames ? info.frames : 1, sizeof(double));
            if (!xyz || (normals && !nrm) || !r->frame_s) {
                st = RPL_ERR_NOMEM;
                break;
            }
        }
        rpl_frame_out o = {.xyz = xyz, .xyz_stride = 3 * sizeof(float), .xyz_capacity = cap,
                           .normals = nrm, .normal_stride = 3 * sizeof(float),
                           .normal_capacity = cap};
        st = xyz ? rpl_decoder_read_frame(d, &o) : RPL_NEED_INPUT;
        if (st == RPL_OK) {
            double t = now_s();
            if (f < info.frames)
                r->frame_s[f] = t - last;
            last = t;
            f++;
            continue;
        }
        if (st != RPL_NEED_INPUT)
            break;
        if (in.size == n && in.pos == in.size) {
            st = rpl_decoder_finish(d);
            break;
        }
        in.size = in.size + push > n ? n : in.size + push;
        if ((st = rpl_decoder_push(d, &in)) < 0)
            break;
    }
    r->cpu = thread_s() - c0;
    r->wall = now_s() - w0;
    if (st == RPL_END || st == RPL_OK) {
        r->vertices = info.vertices;
        r->frames = f;
        st = f == info.frames ? RPL_OK : RPL_ERR_FORMAT;
    }
    if (st < 0)
        fprintf(stderr, "bench_decode: %s after %u frames: %s\n", rpl_strerror(st), f,
                rpl_decoder_error_message(d));
    free(xyz);
    free(nrm);
    rpl_decoder_destroy(&d);
    return st < 0 ? -1 : 0;
}

static double quantile(const double *sorted, uint32_t n, double q)
{
    size_t i = (size_t)(q * (double)(n - 1) + 0.5);
    return sorted[i < n ? i : n - 1];
}

static int bench_file(const char *path, int reps, size_t push, int normals, int json)
{
    FILE *fp = fopen(path, "rb");
    if (!fp) {
        fprintf(stderr, "bench_decode: cannot open %s\n", path);
        return -1;
    }
    fseek(fp, 0, SEEK_END);
    long n = ftell(fp);
    fseek(fp, 0, SEEK_SET);
    uint8_t *buf = n > 0 ? malloc((size_t)n) : NULL;
    if (!buf || fread(buf, 1, (size_t)n, fp) != (size_t)n) {
        fprintf(stderr, "bench_decode: cannot read %s\n", path);
        fclose(fp);
        free(buf);
        return -1;
    }
    fclose(fp);
    run *runs = calloc((size_t)reps, sizeof *runs);
    double *cpu = malloc(sizeof(double) * (size_t)reps), *wall = malloc(sizeof(double) * (size_t)reps);
    int bad = !runs || !cpu || !wall;
    for (int i = 0; !bad && i < reps; i++) {
        bad = decode_once(buf, (size_t)n, push, normals, &runs[i]) < 0;
        if (!bad) {
            cpu[i] = runs[i].cpu;
            wall[i] = runs[i].wall;
        }
    }
    if (!bad) {
        /* the frame distribution of the run whose CPU time is the median */
        int mid = 0;
        double *sorted = malloc(sizeof(double) * (size_t)reps);
        if (sorted) {
            memcpy(sorted, cpu, sizeof(double) * (size_t)reps);
            const double m = median(sorted, reps);
            for (int i = 0; i < reps; i++)
                if (fabs(cpu[i] - m) < fabs(cpu[mid] - m))
                    mid = i;
            free(sorted);
        }
        const run *r = &runs[mid];
        const uint32_t F = r->frames;
        double *ft = malloc(sizeof(double) * (F ? F : 1));
        if (ft && F) {
            memcpy(ft, r->frame_s, sizeof(double) * F);
            qsort(ft, F, sizeof *ft, cmp_double);
            const double vf = (double)r->vertices * F;
            const double mc = median(cpu, reps), mw = median(wall, reps);
            if (json)
                printf("{\"stream\": \"%s\", \"vertices\": %u, \"frames\": %u, \"bytes\": %ld, "
                       "\"reps\": %d, \"mvfs_cpu\": %.3f, \"mvfs_wall\": %.3f, \"frame_p50_ms\": %.3f, "
                       "\"frame_p99_ms\": %.3f, \"frame_max_ms\": %.3f, \"frame0_ms\": %.3f}\n",
                       path, r->vertices, F, n, reps, vf / mc * 1e-6, vf / mw * 1e-6,
                       quantile(ft, F, 0.5) * 1e3, quantile(ft, F, 0.99) * 1e3, ft[F - 1] * 1e3,
                       r->frame_s[0] * 1e3);
            else
                printf("%s: %u vertices, %u frames: %.2f M vertex-frames/s (CPU; %.2f wall), "
                       "frame p50 %.3f ms, p99 %.3f ms, max %.3f ms, frame 0 %.3f ms\n",
                       path, r->vertices, F, vf / mc * 1e-6, vf / mw * 1e-6,
                       quantile(ft, F, 0.5) * 1e3, quantile(ft, F, 0.99) * 1e3, ft[F - 1] * 1e3,
                       r->frame_s[0] * 1e3);
        }
        free(ft);
    }
    for (int i = 0; runs && i < reps; i++)
        free(runs[i].frame_s);
    free(runs);
    free(cpu);
    free(wall);
    free(buf);
    return bad ? -1 : 0;
}

int main(int argc, char **argv)
{
    int reps = 5, normals = 0, json = 0, nfiles = 0, bad = 0;
    size_t push = 4096;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--reps") && i + 1 < argc) {
            reps = atoi(argv[++i]);
        } else if (!strcmp(argv[i], "--push") && i + 1 < argc) {
            push = (size_t)strtoull(argv[++i], NULL, 10);
        } else if (!strcmp(argv[i], "--normals")) {
            normals = 1;
        } else if (!strcmp(argv[i], "--json")) {
            json = 1;
        } else if (argv[i][0] == '-') {
            fprintf(stderr, "usage: bench_decode [--reps N] [--push BYTES] [--normals] [--json] "
                            "STREAM.rpl...\n");
            return 2;
        } else {
            nfiles++;
        }
    }
    if (!nfiles || reps < 1 || push < 1) {
        fprintf(stderr, "usage: bench_decode [--reps N] [--push BYTES] [--normals] [--json] "
                        "STREAM.rpl...\n");
        return 2;
    }
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--reps") || !strcmp(argv[i], "--push")) {
            i++;
            continue;
        }
        if (argv[i][0] == '-')
            continue;
        bad |= bench_file(argv[i], reps, push, normals, json) < 0;
    }
    return bad ? 1 : 0;
}
