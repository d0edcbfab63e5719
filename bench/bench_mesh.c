/* Side information: the MESH and HIER payloads on the shared meshes, against the peers'
 * connectivity codecs, in one run (docs/results.md, "Side information").
 *
 *   bench_mesh [--reps N] DATA_DIR     (every DATA_DIR/<name>/mesh.obj, sorted)
 *
 * Per mesh: ripple's MESH payload in its first form (v1: edge references + zstd, what
 * streams had before) and in every coded order (keep: vertex, triangle and corner order the
 * input's; vertices: the vertex order the input's; renumber: the input ids carried;
 * renumber-nomap: not carried), bytes, bits per triangle, median encode and decode times;
 * the HIER payload of the default decimation in both forms; meshoptimizer's index codec
 * (meshopt_encodeIndexBuffer, version 1) on the same index buffer and on the buffer its own
 * pipeline makes (optimizeVertexCache + optimizeVertexFetchRemap, which reorders triangles
 * and renumbers vertices: what the meshopt peer of bench_peers ships); Draco's edgebreaker
 * (connectivity: a frame whose positions are all equal) at speed 0 (its valence coder) and
 * at its default speed. Markdown tables on stdout. */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/encoder.h>
#include <ripple/io.h>

#include "bench_time.h"
#include "common/payload_hier.h"
#include "common/payload_mesh.h"
#include "encode/decimate.h"
#include "encode/payload_write.h"

#ifdef BP_HAVE_MESHOPT
#include <meshoptimizer.h>
#endif
#ifdef BP_HAVE_DRACO
#include "peers/draco_peer.h"
#endif

static int reps = 7;

typedef struct form_result {
    size_t bytes;
    double enc_ms, dec_ms;
    int ok;
} form_result;

/* One payload form: write it and read it back reps times; bytes and median times. */
typedef struct form_job {
    int (*write)(const struct form_job *j, uint8_t **p, size_t *n);
    int (*read)(const struct form_job *j, const uint8_t *p, size_t n);
    const rpl_mesh *m;
    const rpl_hierarchy *h;
    uint8_t form; /* MESH: the form's flags; HIER: 1 for the coded form */
} form_job;

static form_result time_form(const form_job *j)
{
    form_result r = {0, 0, 0, 0};
    double te[64], td[64];
    for (int k = 0; k < reps; k++) {
        uint8_t *p = NULL;
        size_t n = 0;
        double t0 = now_s();
        if (j->write(j, &p, &n) < 0)
            return r;
        double t1 = now_s();
        int st = j->read(j, p, n);
        double t2 = now_s();
        free(p);
        if (st < 0)
            return r;
        te[k] = 1e3 * (t1 - t0);
        td[k] = 1e3 * (t2 - t1);
        r.bytes = n;
    }
    r.enc_ms = median(te, reps);
    r.dec_ms = median(td, reps);
    r.ok = 1;
    return r;
}

/* MESH (the writer's self-check decode is in its encode time, as the encoder pays it) */
static int mesh_write(const form_job *j, uint8_t **p, size_t *n)
{
    return rpl_payload_mesh_write_form(j->m, j->form, p, n, NULL);
}

static int mesh_read(const form_job *j, const uint8_t *p, size_t n)
{
    (void)j;
    rpl_stream_mesh sm;
    int st = rpl_payload_mesh_read(&sm, NULL, p, n, NULL, NULL);
    rpl_stream_mesh_free(&sm);
    return st;
}

static int hier_write(const form_job *j, uint8_t **p, size_t *n)
{
    return rpl_payload_hier_write_form(j->h, j->form, p, n);
}

static int hier_read(const form_job *j, const uint8_t *p, size_t n)
{
    rpl_hierarchy back;
    int st = rpl_payload_hier_read(&back, NULL, p, n, j->m->tris, j->m->ntris, j->m->nverts, NULL);
    rpl_hierarchy_free(&back);
    return st;
}

static form_result mesh_form(const rpl_mesh *m, uint8_t form)
{
    form_job j = {mesh_write, mesh_read, m, NULL, form};
    return time_form(&j);
}

static form_result hier_form(const rpl_hierarchy *h, const rpl_mesh *m, int coded)
{
    form_job j = {hier_write, hier_read, m, h, (uint8_t)coded};
    return time_form(&j);
}

typedef struct row {
    char name[64];
    uint32_t nv, nt, levels;
    form_result mesh[5]; /* v1, keep, vertices, renumber, nomap */
    form_result hier[2]; /* zstd, coded */
    size_t mo_same, mo_own, draco0, draco_def;
    double mo_dec_ms;
} row;

#ifdef BP_HAVE_MESHOPT
static size_t meshopt_size(const unsigned *ib, size_t ni, size_t nv, double *dec_ms)
{
    size_t cap = meshopt_encodeIndexBufferBound(ni, nv);
    unsigned char *b = malloc(cap);
    unsigned *back = malloc(sizeof(unsigned) * (ni ? ni : 1));
    size_t n = b && back ? meshopt_encodeIndexBuffer(b, cap, ib, ni) : 0;
    double td[64];
    for (int k = 0; dec_ms && n && k < reps; k++) {
        double t0 = now_s();
        int st = meshopt_decodeIndexBuffer(back, ni, sizeof(unsigned), b, n);
        td[k] = 1e3 * (now_s() - t0);
        if (st)
            n = 0;
    }
    if (dec_ms)
        *dec_ms = n ? median(td, reps) : 0;
    free(b);
    free(back);
    return n;
}
#endif

static int measure(const char *dir, const char *name, row *r)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s/mesh.obj", dir, name);
    rpl_anim a;
    rpl_diag d;
    if (rpl_anim_load(&a, path, NULL, &d) < 0) {
        fprintf(stderr, "bench_mesh: %s\n", d.message);
        return -1;
    }
    const rpl_mesh *m = &a.mesh;
    memset(r, 0, sizeof *r);
    snprintf(r->name, sizeof r->name, "%s", name);
    r->nv = m->nverts;
    r->nt = m->ntris;
    const uint8_t C = RPL_MESH_FLAG_CODED, O = RPL_MESH_FLAG_ORDER, L = RPL_MESH_FLAG_LABELS,
                  N = RPL_MESH_FLAG_RENUMBERED;
    const uint8_t forms[5] = {0, C | O | L, C | L, C | N | L, C | N};
    for (int k = 0; k < 5; k++)
        r->mesh[k] = mesh_form(m, forms[k]);
    rpl_hierarchy h;
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    if (rpl_decimate(&h, m->tris, m->ntris, m->nverts, a.frames, &dp, NULL, &d) == RPL_OK) {
        r->levels = h.nlevels;
        r->hier[0] = hier_form(&h, m, 0);
        r->hier[1] = hier_form(&h, m, 1);
        rpl_hierarchy_free(&h);
    }
#ifdef BP_HAVE_MESHOPT
    {
        const size_t ni = 3 * (size_t)m->ntris;
        unsigned *vc = malloc(sizeof(unsigned) * (ni + 1)), *rb = malloc(sizeof(unsigned) * (ni + 1));
        unsigned *remap = malloc(sizeof(unsigned) * (m->nverts + 1));
        if (vc && rb && remap) {
            r->mo_same = meshopt_size(m->tris, ni, m->nverts, &r->mo_dec_ms);
            meshopt_optimizeVertexCache(vc, m->tris, ni, m->nverts);
            meshopt_optimizeVertexFetchRemap(remap, vc, ni, m->nverts);
            meshopt_remapIndexBuffer(rb, vc, ni, remap);
            r->mo_own = meshopt_size(rb, ni, m->nverts, NULL);
        }
        free(vc);
        free(rb);
        free(remap);
    }
#endif
#ifdef BP_HAVE_DRACO
    for (int s = 0; s < 2; s++) {
        bp_draco *dr = NULL;
        char msg[256];
        uint8_t *o = NULL;
        size_t n = 0, conn = 0;
        if (bp_draco_create(&dr, m->tris, m->ntris, m->nverts, s ? -1 : 0, msg, sizeof msg) == 0 &&
            bp_draco_encode(dr, a.frames, 1, 11, &o, &n, &conn, msg, sizeof msg) == 0)
            *(s ? &r->draco_def : &r->draco0) = conn;
        free(o);
        bp_draco_destroy(dr);
    }
#endif
    rpl_anim_free(&a);
    return 0;
}

static int cmp_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static double bpt(size_t bytes, uint32_t nt)
{
    return nt ? 8.0 * (double)bytes / nt : 0;
}

int main(int argc, char **argv)
{
    int i = 1;
    if (i + 1 < argc && !strcmp(argv[i], "--reps")) {
        reps = atoi(argv[i + 1]);
        if (reps < 1 || reps > 64)
            reps = 7;
        i += 2;
    }
    if (i + 1 != argc) {
        fprintf(stderr, "usage: bench_mesh [--reps N] DATA_DIR\n");
        return 2;
    }
    const char *dir = argv[i];
    DIR *dd = opendir(dir);
    if (!dd) {
        fprintf(stderr, "bench_mesh: cannot open %s\n", dir);
        return 3;
    }
    char *names[256];
    int n = 0;
    struct dirent *e;
    while ((e = readdir(dd)) && n < 256) {
        char p[4096];
        snprintf(p, sizeof p, "%s/%s/mesh.obj", dir, e->d_name);
        FILE *f = e->d_name[0] != '.' ? fopen(p, "r") : NULL;
        if (f) {
            fclose(f);
            names[n++] = strdup(e->d_name);
        }
    }
    closedir(dd);
    qsort(names, (size_t)n, sizeof *names, cmp_name);
    row *rows = calloc((size_t)(n ? n : 1), sizeof *rows);
    int m = 0;
    for (int k = 0; k < n; k++)
        if (measure(dir, names[k], &rows[m]) == 0)
            m++;
    printf("MESH payload bytes (bits per triangle), %d repetitions, median times:\n\n", reps);
    printf("| mesh | V | T | v1 (before) | keep | vertices | renumber | renumber-nomap | "
           "meshopt, same buffer | meshopt, own order | Draco speed 0 | Draco default |\n");
    printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (int k = 0; k < m; k++) {
        const row *r = &rows[k];
        printf("| %s | %u | %u |", r->name, r->nv, r->nt);
        for (int f = 0; f < 5; f++)
            printf(r->mesh[f].ok ? " %zu (%.2f) |" : " - |", r->mesh[f].bytes,
                   bpt(r->mesh[f].bytes, r->nt));
        const size_t peers[4] = {r->mo_same, r->mo_own, r->draco0, r->draco_def};
        for (int f = 0; f < 4; f++)
            printf(peers[f] ? " %zu (%.2f) |" : " - |", peers[f], bpt(peers[f], r->nt));
        printf("\n");
    }
    printf("\nMESH encode / decode time, ms (the encode includes the writer's check decode):\n\n");
    printf("| mesh | v1 | keep | vertices | renumber | renumber-nomap | meshopt decode |\n");
    printf("|---|---:|---:|---:|---:|---:|---:|\n");
    for (int k = 0; k < m; k++) {
        const row *r = &rows[k];
        printf("| %s |", r->name);
        for (int f = 0; f < 5; f++)
            printf(" %.2f / %.2f |", r->mesh[f].enc_ms, r->mesh[f].dec_ms);
        printf(" %.2f |\n", r->mo_dec_ms);
    }
    printf("\nHIER payload (default decimation): bytes (bits per vertex), encode / decode ms:\n\n");
    printf("| mesh | levels | zstd (before) | coded | ratio | zstd ms | coded ms |\n");
    printf("|---|---:|---:|---:|---:|---:|---:|\n");
    for (int k = 0; k < m; k++) {
        const row *r = &rows[k];
        printf("| %s | %u | %zu (%.2f) | %zu (%.2f) | %.2f | %.2f / %.2f | %.2f / %.2f |\n",
               r->name, r->levels, r->hier[0].bytes, bpt(r->hier[0].bytes, r->nv),
               r->hier[1].bytes, bpt(r->hier[1].bytes, r->nv),
               r->hier[0].bytes ? (double)r->hier[1].bytes / r->hier[0].bytes : 0,
               r->hier[0].enc_ms, r->hier[0].dec_ms, r->hier[1].enc_ms, r->hier[1].dec_ms);
    }
    for (int k = 0; k < n; k++)
        free(names[k]);
    free(rows);
    return 0;
}
