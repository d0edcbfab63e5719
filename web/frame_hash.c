/* The native side of the web tests and benchmarks: decodes a .rpl stream with the native
 * decoder and prints, as JSON, a hash of every frame's positions and normals (web/test/
 * compares them with what ripple.wasm decodes in node and in Chromium), or with --time N the
 * median time of N decodes from memory (docs/results.md, "Web").
 *
 * The hash (web/test/hash.js computes the same): two 32-bit lanes over the bit patterns of
 * the floats x, y, z of every vertex in order, h1 FNV-1a (h1 = (h1 ^ w) * 16777619) and h2
 * (h2 = (h2 ^ w) * 0x5bd1e995, h2 ^= h2 >> 15), printed as 16 hex digits h1 h2.
 *
 * A bad stream prints {"error": {"code", "offset", "message"}} (the decoder's).
 *
 * usage: frame_hash STREAM.rpl [--time N]
 * Exit codes: 0 ok, 1 bad stream, 2 usage, 3 I/O. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <ripple/decoder.h>

typedef struct hash2 {
    uint32_t h1, h2;
} hash2;

static hash2 hash_xyz(const float *xyz, uint32_t vertices)
{
    hash2 h = {2166136261u, 0x9747b28cu};
    for (size_t i = 0; i < (size_t)3 * vertices; i++) {
        uint32_t w;
        memcpy(&w, &xyz[i], sizeof w);
        h.h1 = (h.h1 ^ w) * 16777619u;
        h.h2 = (h.h2 ^ w) * 0x5bd1e995u;
        h.h2 ^= h.h2 >> 15;
    }
    return h;
}

static unsigned char *read_file(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    unsigned char *buf = NULL;
    long n = fseek(f, 0, SEEK_END) == 0 ? ftell(f) : -1;
    if (n >= 0 && fseek(f, 0, SEEK_SET) == 0 && (buf = malloc(n ? (size_t)n : 1)) &&
        fread(buf, 1, (size_t)n, f) == (size_t)n) {
        *size = (size_t)n;
    } else {
        free(buf);
        buf = NULL;
    }
    fclose(f);
    return buf;
}

/* A bad stream: the error as JSON on stdout (the web tests compare it with the JavaScript
 * exception's code, offset and message) and as a line on stderr. */
static void print_error(const char *path, int st, const rpl_decoder *d)
{
    const char *msg = rpl_decoder_error_message(d);
    printf("{\"error\": {\"code\": %d, \"offset\": %lld, \"message\": \"", st,
           (long long)rpl_decoder_error_offset(d));
    for (const char *c = msg; *c; c++) {
        if (*c == '"' || *c == '\\')
            printf("\\%c", *c);
        else if ((unsigned char)*c < 0x20)
            printf("\\u%04x", *c);
        else
            putchar(*c);
    }
    printf("\"}}\n");
    fprintf(stderr, "frame_hash: %s: %s (%s)\n", path, msg, rpl_strerror(st));
}

/* Decodes buf (pushed in 64 KiB pieces, as a page's chunks arrive) and, with hashes, stores
 * each frame's hashes there. Returns the status (RPL_END when complete). */
static int decode(const unsigned char *buf, size_t size, hash2 *pos_hash, hash2 *nrm_hash,
                  uint32_t nframes, float **xyz_io, float **nrm_io, const char *path)
{
    rpl_decoder_params p;
    rpl_decoder_default_params(&p);
    rpl_decoder *d = NULL;
    int st = rpl_decoder_create(&d, &p);
    if (st < 0)
        return st;
    rpl_in_buffer in = {buf, 0, 0};
    rpl_decoder_info info;
    rpl_frame_out out;
    memset(&out, 0, sizeof out);
    int finished = 0;
    for (;;) {
        if (!*xyz_io && rpl_decoder_get_info(d, &info) == RPL_OK) {
            size_t bytes = sizeof(float) * 3 * (size_t)info.vertices;
            *xyz_io = malloc(bytes ? bytes : 1);
            *nrm_io = malloc(bytes ? bytes : 1);
            if (!*xyz_io || !*nrm_io) {
                st = RPL_ERR_NOMEM;
                break;
            }
        }
        if (*xyz_io) {
            rpl_decoder_get_info(d, &info);
            out.xyz = *xyz_io;
            out.xyz_stride = out.normal_stride = 3 * sizeof(float);
            out.xyz_capacity = out.normal_capacity = 3 * sizeof(float) * (size_t)info.vertices;
            out.normals = nrm_hash ? *nrm_io : NULL;
            st = rpl_decoder_read_frame(d, &out);
            if (st == RPL_OK) {
                if (pos_hash && out.frame < nframes) {
                    pos_hash[out.frame] = hash_xyz(out.xyz, info.vertices);
                    nrm_hash[out.frame] = hash_xyz(out.normals, info.vertices);
                }
                continue;
            }
            if (st != RPL_NEED_INPUT)
                break;
        }
        if (in.pos == size) {
            if (finished) {
                st = RPL_ERR_TRUNCATED; /* not reached: after END every frame was read */
                break;
            }
            finished = 1;
            st = rpl_decoder_finish(d);
            if (st < 0)
                break;
            continue; /* RPL_END from rpl_decoder_read_frame() */
        }
        if (in.pos == in.size)
            in.size = size - in.size > 65536 ? in.size + 65536 : size;
        st = rpl_decoder_push(d, &in);
        if (st < 0)
            break;
    }
    if (st < 0)
        print_error(path, st, d);
    rpl_decoder_destroy(&d);
    return st;
}

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
    long reps = 0;
    if (argc == 4 && !strcmp(argv[2], "--time"))
        reps = strtol(argv[3], NULL, 10);
    if ((argc != 2 && argc != 4) || (argc == 4 && (reps < 1 || reps > 1000))) {
        fprintf(stderr, "usage: frame_hash STREAM.rpl [--time N (1..1000)]\n");
        return 2;
    }
    size_t size = 0;
    unsigned char *buf = read_file(argv[1], &size);
    if (!buf) {
        fprintf(stderr, "frame_hash: %s: cannot read the file\n", argv[1]);
        return 3;
    }
    /* the header's counts first: a decode that stops once the index is read */
    rpl_decoder_params p;
    rpl_decoder_default_params(&p);
    rpl_decoder *d = NULL;
    rpl_decoder_info info;
    int st = rpl_decoder_create(&d, &p);
    rpl_in_buffer in = {buf, size, 0};
    if (st >= 0)
        st = rpl_decoder_push(d, &in);
    if (st >= 0)
        st = rpl_decoder_get_info(d, &info);
    if (st != RPL_OK) {
        if (st == RPL_NEED_INPUT) /* cut before the index: what finishing the input says */
            st = rpl_decoder_finish(d);
        if (st < 0)
            print_error(argv[1], st, d);
        else
            fprintf(stderr, "frame_hash: %s: no frames\n", argv[1]);
        rpl_decoder_destroy(&d);
        free(buf);
        return st == RPL_ERR_NOMEM ? 3 : 1;
    }
    rpl_decoder_destroy(&d);
    float *xyz = NULL, *nrm = NULL;
    int rc = 0;
    if (reps) {
        double *t = malloc(sizeof *t * (size_t)reps);
        for (long r = 0; t && r < reps && rc == 0; r++) {
            double t0 = now();
            st = decode(buf, size, NULL, NULL, 0, &xyz, &nrm, argv[1]);
            t[r] = now() - t0;
            rc = st == RPL_END ? 0 : 1;
        }
        if (!t)
            rc = 3;
        if (rc == 0) {
            qsort(t, (size_t)reps, sizeof *t, cmp_double);
            double med = t[reps / 2];
            printf("{\"stream\": \"%s\", \"bytes\": %zu, \"vertices\": %u, \"frames\": %u, "
                   "\"runs\": %ld, \"median_s\": %.6f, \"vertex_frames_per_s\": %.0f}\n",
                   argv[1], size, info.vertices, info.frames, reps, med,
                   (double)info.vertices * info.frames / med);
        }
        free(t);
    } else {
        hash2 *ph = calloc(info.frames ? info.frames : 1, sizeof *ph);
        hash2 *nh = calloc(info.frames ? info.frames : 1, sizeof *nh);
        st = ph && nh ? decode(buf, size, ph, nh, info.frames, &xyz, &nrm, argv[1])
                      : RPL_ERR_NOMEM;
        rc = st == RPL_END ? 0 : st == RPL_ERR_NOMEM ? 3 : 1;
        if (rc == 0) {
            printf("{\"vertices\": %u, \"triangles\": %u, \"frames\": %u, \"levels\": %u, "
                   "\"blocks\": %u, \"frame_rate\": %.17g,\n \"positions\": [",
                   info.vertices, info.triangles, info.frames, info.levels, info.blocks,
                   info.frame_rate);
            for (uint32_t f = 0; f < info.frames; f++)
                printf("%s\"%08x%08x\"", f ? ", " : "", ph[f].h1, ph[f].h2);
            printf("],\n \"normals\": [");
            for (uint32_t f = 0; f < info.frames; f++)
                printf("%s\"%08x%08x\"", f ? ", " : "", nh[f].h1, nh[f].h2);
            printf("]}\n");
        }
        free(ph);
        free(nh);
    }
    free(xyz);
    free(nrm);
    free(buf);
    return rc;
}
