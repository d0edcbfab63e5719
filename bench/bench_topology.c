/* Times rpl_topology_build() on an OBJ mesh: builds the topology N times and prints the
 * median (and min / max) wall time, then the report's counts.
 *
 * usage: bench_topology MESH.obj [N=50]
 *
 * The OBJ is read with a tiny local parser: "v x y z" and "f a b c ..." lines (corners
 * "i", "i/t", "i//n", "i/t/n", negative indices relative), polygons fan-triangulated around
 * their first corner; everything else is ignored. */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "common/topology.h"

typedef struct {
    float *pos;
    uint32_t nverts, capv;
    uint32_t *tris;
    uint32_t ntris, capt;
} obj_mesh;

static int grow(void **p, uint32_t *cap, uint32_t need, size_t elem)
{
    if (need <= *cap)
        return 0;
    uint32_t c = *cap ? *cap : 1024;
    while (c < need)
        c *= 2;
    void *q = realloc(*p, (size_t)c * elem);
    if (!q)
        return -1;
    *p = q;
    *cap = c;
    return 0;
}

/* Parses one face corner's vertex index at *s; returns 0 and the 0-based index, -1 on error. */
static int parse_corner(char **s, uint32_t nverts, uint32_t *out)
{
    char *end;
    errno = 0;
    long long i = strtoll(*s, &end, 10);
    if (end == *s || errno)
        return -1;
    while (*end && *end != ' ' && *end != '\t' && *end != '\r' && *end != '\n')
        end++; /* skip /t/n */
    *s = end;
    if (i < 0)
        i += (long long)nverts + 1;
    if (i < 1 || i > (long long)nverts)
        return -1;
    *out = (uint32_t)(i - 1);
    return 0;
}

static int read_obj(const char *path, obj_mesh *m)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return -1;
    char line[4096];
    uint32_t poly[64];
    int lineno = 0;
    while (fgets(line, sizeof line, f)) {
        lineno++;
        if (line[0] == 'v' && (line[1] == ' ' || line[1] == '\t')) {
            if (grow((void **)&m->pos, &m->capv, m->nverts + 1, 3 * sizeof(float)))
                goto fail;
            char *s = line + 2, *end;
            for (int c = 0; c < 3; c++) {
                m->pos[3 * (size_t)m->nverts + c] = strtof(s, &end);
                if (end == s)
                    goto bad;
                s = end;
            }
            m->nverts++;
        } else if (line[0] == 'f' && (line[1] == ' ' || line[1] == '\t')) {
            char *s = line + 2;
            int n = 0;
            for (;;) {
                while (*s == ' ' || *s == '\t')
                    s++;
                if (!*s || *s == '\r' || *s == '\n' || *s == '#')
                    break;
                if (n == 64 || parse_corner(&s, m->nverts, &poly[n]))
                    goto bad;
                n++;
            }
            if (n < 3)
                goto bad;
            if (grow((void **)&m->tris, &m->capt, m->ntris + (uint32_t)(n - 2),
                     3 * sizeof(uint32_t)))
                goto fail;
            for (int i = 1; i + 1 < n; i++) {
                uint32_t *t = m->tris + 3 * (size_t)m->ntris++;
                t[0] = poly[0];
                t[1] = poly[i];
                t[2] = poly[i + 1];
            }
        }
    }
    fclose(f);
    return 0;
bad:
    fprintf(stderr, "%s:%d: cannot parse this line\n", path, lineno);
fail:
    fclose(f);
    return -1;
}

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
    if (argc < 2 || argc > 3) {
        fprintf(stderr, "usage: %s MESH.obj [N=50]\n", argv[0]);
        return 2;
    }
    long n = argc > 2 ? strtol(argv[2], NULL, 10) : 50;
    if (n < 1 || n > 100000) {
        fprintf(stderr, "N must be in 1..100000\n");
        return 2;
    }
    obj_mesh m = {0};
    if (read_obj(argv[1], &m)) {
        fprintf(stderr, "%s: cannot read the mesh\n", argv[1]);
        free(m.pos);
        free(m.tris);
        return 1;
    }
    double *ms = malloc(sizeof *ms * (size_t)n);
    if (!ms)
        return 1;
    rpl_topology t;
    int st = RPL_OK;
    for (long i = 0; i < n && st == RPL_OK; i++) {
        double t0 = now_ms();
        st = rpl_topology_build(&t, m.tris, m.ntris, m.nverts, m.pos);
        ms[i] = now_ms() - t0;
        if (st == RPL_OK && i + 1 < n)
            rpl_topology_free(&t);
    }
    if (st != RPL_OK) {
        fprintf(stderr, "%s: %s\n", argv[1], rpl_strerror(st));
        return 1;
    }
    qsort(ms, (size_t)n, sizeof *ms, cmp_double);
    printf("%s: %u vertices, %u triangles: median %.3f ms (min %.3f, max %.3f) over %ld builds\n",
           argv[1], m.nverts, m.ntris, ms[n / 2], ms[0], ms[n - 1], n);
    const rpl_mesh_report *r = &t.report;
    printf("edges %u\nboundary_edges %u\nboundary_loops %u\nconnected_components %u\n"
           "euler_characteristic %lld\nnonmanifold_edges %u\nnonmanifold_vertices %u\n"
           "inconsistently_oriented_edge_pairs %u\ndegenerate_faces %u\nduplicate_faces %u\n"
           "unreferenced_vertices %u\nvertices_sharing_a_position_frame0 %u\n",
           r->edges, r->boundary_edges, r->boundary_loops, r->components, (long long)r->euler,
           r->nonmanifold_edges, r->nonmanifold_vertices, r->inconsistent_edges,
           r->degenerate_triangles, r->duplicate_triangles, r->unreferenced_vertices,
           r->coincident_vertices);
    rpl_topology_free(&t);
    free(ms);
    free(m.pos);
    free(m.tris);
    return 0;
}
