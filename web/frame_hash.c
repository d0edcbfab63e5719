/* The native side of the web tests and benchmarks: decodes a .rpl stream with the native
 * decoder and prints, as JSON, a hash of every frame's positions and normals (web/test/
 * compares them with what ripple.wasm decodes in node and in Chromium), or with --time N the
 * median time of N decodes from memory (docs/results.md, "Web"). --level K decodes at level
 * of detail K (rpl_decoder_params.level; beyond the coarsest: the coarsest): the JSON then
 * also says the level decoded, its vertex count and, per frame, a hash of the level's mesh.
 *
 * The hash (web/test/hash.js computes the same): two 32-bit lanes over a sequence of 32-bit
 * words, h1 FNV-1a (h1 = (h1 ^ w) * 16777619) and h2 (h2 = (h2 ^ w) * 0x5bd1e995,
 * h2 ^= h2 >> 15), printed as 16 hex digits h1 h2. A frame's words are the bit patterns of
 * the floats x, y, z of every vertex in order; a level mesh's are its vertex ids (none at
 * level 0) then its triangles' indices.
 *
 * A bad stream prints {"error": {"code", "offset", "message"}} (the decoder's).
 *
 * usage: frame_hash STREAM.rpl [--level K] [--time N]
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

#define HASH_INIT {2166136261u, 0x9747b28cu}

/* Hashes n 32-bit words at p (floats by their bits) into h. */
static void hash_words(hash2 *h, const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < n; i++) {
        uint32_t w;
        memcpy(&w, b + 4 * i, sizeof w);
        h->h1 = (h->h1 ^ w) * 16777619u;
        h->h2 = (h->h2 ^ w) * 0x5bd1e995u;
        h->h2 ^= h->h2 >> 15;
    }
}

static hash2 hash_xyz(const float *xyz, uint32_t vertices)
{
    hash2 h = HASH_INIT;
    hash_words(&h, xyz, (size_t)3 * vertices);
    return h;
}

/* The mesh of the frame just read at `level` (valid before the next push). */
static hash2 hash_level_mesh(const rpl_decoder *d, uint32_t level)
{
    hash2 h = HASH_INIT;
    rpl_level_info li;
    if (rpl_decoder_get_level(d, level, &li) == RPL_OK) {
        if (li.vids)
            hash_words(&h, li.vids, li.vertices);
        hash_words(&h, li.tris, (size_t)3 * li.triangles);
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

/* The hashes of every frame: positions, normals, the level's mesh. */
typedef struct frame_hashes {
    hash2 *pos, *nrm, *mesh;
    uint32_t frames;
} frame_hashes;

/* Decodes buf at `level` (pushed in 64 KiB pieces, as a page's chunks arrive) and, with
 * hashes, stores each frame's hashes there. Returns the status (RPL_END when complete). */
static int decode(const unsigned char *buf, size_t size, uint32_t level, frame_hashes *hashes,
                  float **xyz_io, float **nrm_io, const char *path)
{
    rpl_decoder_params p;
    rpl_decoder_default_params(&p);
    p.level = level;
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
            out.normals = hashes ? *nrm_io : NULL;
            st = rpl_decoder_read_frame(d, &out);
            if (st == RPL_OK) {
                if (hashes && out.frame < hashes->frames) {
                    hashes->pos[out.frame] = hash_xyz(out.xyz, out.vertices);
                    hashes->nrm[out.frame] = hash_xyz(out.normals, out.vertices);
                    hashes->mesh[out.frame] = hash_level_mesh(d, out.level);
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

/* A decimal option value in [lo, hi], or -1. */
static long option_value(const char *s, long lo, long hi)
{
    char *end;
    long v = strtol(s, &end, 10);
    return *s && !*end && v >= lo && v <= hi ? v : -1;
}

/* "name": [hashes], after `sep` */
static void print_hashes(const char *sep, const char *name, const hash2 *h, uint32_t n)
{
    printf("%s\"%s\": [", sep, name);
    for (uint32_t f = 0; f < n; f++)
        printf("%s\"%08x%08x\"", f ? ", " : "", h[f].h1, h[f].h2);
    printf("]");
}

int main(int argc, char **argv)
{
    long reps = 0, level = 0;
    int bad = argc < 2;
    for (int i = 2; i < argc && !bad; i += 2) {
        long *v = !strcmp(argv[i], "--time") ? &reps : !strcmp(argv[i], "--level") ? &level : NULL;
        bad = !v || i + 1 == argc ||
              (*v = option_value(argv[i + 1], v == &reps ? 1 : 0, v == &reps ? 1000 : 1000000)) < 0;
    }
    if (bad) {
        fprintf(stderr, "usage: frame_hash STREAM.rpl [--level K (0..1000000)] [--time N (1..1000)]\n");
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
    /* the level decoded (beyond the coarsest: the coarsest) and its vertex count, the same
     * in every block */
    rpl_level_info li;
    st = rpl_decoder_get_level(d, (uint32_t)level < info.levels ? (uint32_t)level
                                                                 : info.levels - 1, &li);
    rpl_decoder_destroy(&d);
    if (st < 0) { /* not reached: the index was read */
        free(buf);
        return 1;
    }
    float *xyz = NULL, *nrm = NULL;
    int rc = 0;
    if (reps) {
        double *t = malloc(sizeof *t * (size_t)reps);
        for (long r = 0; t && r < reps && rc == 0; r++) {
            double t0 = now();
            st = decode(buf, size, (uint32_t)level, NULL, &xyz, &nrm, argv[1]);
            t[r] = now() - t0;
            rc = st == RPL_END ? 0 : 1;
        }
        if (!t)
            rc = 3;
        if (rc == 0) {
            qsort(t, (size_t)reps, sizeof *t, cmp_double);
            double med = t[reps / 2];
            printf("{\"stream\": \"%s\", \"bytes\": %zu, \"vertices\": %u, \"frames\": %u, "
                   "\"level\": %ld, \"runs\": %ld, \"median_s\": %.6f, "
                   "\"vertex_frames_per_s\": %.0f}\n",
                   argv[1], size, info.vertices, info.frames, level, reps, med,
                   (double)info.vertices * info.frames / med);
        }
        free(t);
    } else {
        const uint32_t n = info.frames ? info.frames : 1;
        frame_hashes h = {calloc(n, sizeof(hash2)), calloc(n, sizeof(hash2)),
                          calloc(n, sizeof(hash2)), info.frames};
        st = h.pos && h.nrm && h.mesh ? decode(buf, size, (uint32_t)level, &h, &xyz, &nrm, argv[1])
                                      : RPL_ERR_NOMEM;
        rc = st == RPL_END ? 0 : st == RPL_ERR_NOMEM ? 3 : 1;
        if (rc == 0) {
            printf("{\"vertices\": %u, \"triangles\": %u, \"frames\": %u, \"levels\": %u, "
                   "\"blocks\": %u, \"frame_rate\": %.17g, \"level\": %u, "
                   "\"level_vertices\": %u,\n ", info.vertices, info.triangles, info.frames,
                   info.levels, info.blocks, info.frame_rate, li.level, li.vertices);
            print_hashes("", "positions", h.pos, info.frames);
            print_hashes(",\n ", "normals", h.nrm, info.frames);
            print_hashes(",\n ", "meshes", h.mesh, info.frames);
            printf("}\n");
        }
        free(h.pos);
        free(h.nrm);
        free(h.mesh);
    }
    free(xyz);
    free(nrm);
    free(buf);
    return rc;
}
