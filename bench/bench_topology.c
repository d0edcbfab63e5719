/* Times rpl_topology_build() on the mesh of an animation: builds the topology N times and
 * prints the median (and min / max) wall time, then the report's counts (one per line, named
 * as in the shared data sets' report.json, so the two can be compared with a script).
 *
 * usage: bench_topology MESH.obj|ANIM.pc2|... [N=50]
 *
 * The mesh and its first frame (the positions for the geometric counts) are read with
 * rpl_reader_open(), so anything the library reads works. Exit status: 0, 1 on a read or
 * build error, 2 on bad usage. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include <ripple/io.h>

#include "bench_time.h"
#include "common/topology.h"

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

int main(int argc, char **argv)
{
    if (argc < 2 || argc > 3) {
        fprintf(stderr, "usage: %s MESH.obj|ANIM.pc2|... [N=50]\n", argv[0]);
        return 2;
    }
    long n = argc > 2 ? strtol(argv[2], NULL, 10) : 50;
    if (n < 1 || n > 100000) {
        fprintf(stderr, "%s: N must be in 1..100000\n", argv[0]);
        return 2;
    }
    rpl_reader *rd = NULL;
    rpl_diag d;
    rpl_diag_clear(&d);
    if (rpl_reader_open(&rd, argv[1], NULL, &d)) {
        fprintf(stderr, "%s\n", d.message);
        return 1;
    }
    const rpl_mesh *m = rpl_reader_mesh(rd);
    float *pos = malloc(sizeof *pos * 3 * ((size_t)m->nverts ? m->nverts : 1));
    double *ms = malloc(sizeof *ms * (size_t)n);
    int st = (!pos || !ms) ? RPL_ERR_NOMEM : rpl_reader_read_frame(rd, pos, &d);
    if (st) {
        fprintf(stderr, "%s\n", st == RPL_ERR_NOMEM ? rpl_strerror(st) : d.message);
        free(pos);
        free(ms);
        rpl_reader_close(&rd);
        return 1;
    }
    rpl_topology t;
    for (long i = 0; i < n && st == RPL_OK; i++) {
        double t0 = now_ms();
        st = rpl_topology_build(&t, NULL, m->tris, m->ntris, m->nverts, pos);
        ms[i] = now_ms() - t0;
        if (st == RPL_OK && i + 1 < n)
            rpl_topology_free(&t);
    }
    if (st != RPL_OK) {
        fprintf(stderr, "%s: %s\n", argv[1], rpl_strerror(st));
        free(pos);
        free(ms);
        rpl_reader_close(&rd);
        return 1;
    }
    qsort(ms, (size_t)n, sizeof *ms, cmp_double);
    printf("%s: %u vertices, %u triangles: median %.3f ms (min %.3f, max %.3f) over %ld builds\n",
           argv[1], m->nverts, m->ntris, ms[n / 2], ms[0], ms[n - 1], n);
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
    free(pos);
    free(ms);
    rpl_reader_close(&rd);
    return 0;
}
