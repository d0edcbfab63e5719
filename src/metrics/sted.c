/* STED; see sted.h. */
#include "metrics/sted.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int rpl_vertex_edges_build(rpl_vertex_edges *ve, const rpl_topology *t)
{
    memset(ve, 0, sizeof *ve);
    const uint32_t nv = t->nverts;
    uint32_t *start = malloc(sizeof(uint32_t) * ((size_t)nv + 1));
    /* mark[e] == v: edge e is already listed for vertex v (dedup in O(1) per edge) */
    uint32_t *mark = malloc(sizeof(uint32_t) * ((size_t)t->nedges + 1));
    if (!start || !mark) {
        free(start);
        free(mark);
        return RPL_ERR_NOMEM;
    }
    /* pass 1: count each vertex's distinct edges */
    memset(mark, 0xff, sizeof(uint32_t) * ((size_t)t->nedges + 1));
    uint64_t total = 0;
    start[0] = 0;
    for (uint32_t v = 0; v < nv; v++) {
        for (uint32_t i = t->vt_start[v]; i < t->vt_start[v + 1]; i++)
            for (int k = 0; k < 3; k++) {
                uint32_t e = t->tri_edge[3 * (size_t)t->vt[i] + k];
                if (e != UINT32_MAX && mark[e] != v) {
                    mark[e] = v;
                    total++;
                }
            }
        if (total > UINT32_MAX) { /* 9 * ntris bounds it: a mesh of ~5e8 triangles */
            free(start);
            free(mark);
            return RPL_ERR_NOMEM;
        }
        start[v + 1] = (uint32_t)total;
    }
    uint32_t *edges = malloc(sizeof(uint32_t) * (size_t)(total ? total : 1));
    if (!edges) {
        free(start);
        free(mark);
        return RPL_ERR_NOMEM;
    }
    /* pass 2: fill, then sort each short list (insertion sort: ~12 entries) so that a
     * vertex reads its edges in memory order */
    memset(mark, 0xff, sizeof(uint32_t) * ((size_t)t->nedges + 1));
    for (uint32_t v = 0; v < nv; v++) {
        uint32_t n = start[v];
        for (uint32_t i = t->vt_start[v]; i < t->vt_start[v + 1]; i++)
            for (int k = 0; k < 3; k++) {
                uint32_t e = t->tri_edge[3 * (size_t)t->vt[i] + k];
                if (e != UINT32_MAX && mark[e] != v) {
                    mark[e] = v;
                    edges[n++] = e;
                }
            }
        for (uint32_t i = start[v] + 1; i < n; i++) {
            uint32_t e = edges[i], j = i;
            for (; j > start[v] && edges[j - 1] > e; j--)
                edges[j] = edges[j - 1];
            edges[j] = e;
        }
    }
    free(mark);
    ve->nverts = nv;
    ve->start = start;
    ve->edges = edges;
    return RPL_OK;
}

void rpl_vertex_edges_free(rpl_vertex_edges *ve)
{
    if (!ve)
        return;
    free(ve->start);
    free(ve->edges);
    memset(ve, 0, sizeof *ve);
}

/* |p_a - p_b|^2 components in double (float differences are exact or nearly so) */
static inline void edge_vector(const float *pos, uint32_t a, uint32_t b, double d[3])
{
    for (int c = 0; c < 3; c++)
        d[c] = (double)pos[3 * (size_t)a + c] - (double)pos[3 * (size_t)b + c];
}

void rpl_edge_lengths_add(const uint32_t *edge_v, uint32_t nedges, const float *pos,
                          rpl_ksum *sum)
{
    for (uint32_t e = 0; e < nedges; e++) {
        double d[3];
        edge_vector(pos, edge_v[2 * (size_t)e], edge_v[2 * (size_t)e + 1], d);
        rpl_ksum_add(sum, sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]));
    }
}

void rpl_sted_spatial_add(const rpl_vertex_edges *ve, const uint32_t *edge_v, uint32_t nedges,
                          const float *orig, const float *dec, double floor, double *scratch,
                          rpl_ksum *sum)
{
    /* per edge: weight w = l (0 when l <= floor) and a = |l' - l| / l */
    for (uint32_t e = 0; e < nedges; e++) {
        const uint32_t va = edge_v[2 * (size_t)e], vb = edge_v[2 * (size_t)e + 1];
        double d0[3], d1[3];
        edge_vector(orig, va, vb, d0);
        edge_vector(dec, va, vb, d1);
        const double l0 = sqrt(d0[0] * d0[0] + d0[1] * d0[1] + d0[2] * d0[2]);
        double w = 0.0, a = 0.0;
        if (l0 > floor) {
            const double l1 = sqrt(d1[0] * d1[0] + d1[1] * d1[1] + d1[2] * d1[2]);
            /* l' - l = (l'^2 - l^2) / (l' + l) with l'^2 - l^2 = sum (d1 - d0)(d1 + d0):
             * no cancellation when l' ~ l, and exactly 0 when d1 == d0 */
            const double dd = (d1[0] - d0[0]) * (d1[0] + d0[0]) +
                              (d1[1] - d0[1]) * (d1[1] + d0[1]) +
                              (d1[2] - d0[2]) * (d1[2] + d0[2]);
            w = l0;
            a = fabs(dd / (l1 + l0)) / l0;
        }
        scratch[2 * (size_t)e] = w;
        scratch[2 * (size_t)e + 1] = a;
    }
    /* per vertex: weighted mean, then weighted variance about it (two passes over ~12
     * edges: no E[a^2] - E[a]^2 cancellation, so equal a's give exactly 0) */
    for (uint32_t v = 0; v < ve->nverts; v++) {
        const uint32_t *list = ve->edges + ve->start[v];
        const uint32_t n = ve->start[v + 1] - ve->start[v];
        double s0 = 0.0, s1 = 0.0;
        for (uint32_t i = 0; i < n; i++) {
            const double *wa = scratch + 2 * (size_t)list[i];
            s0 += wa[0];
            s1 += wa[0] * wa[1];
        }
        if (!(s0 > 0.0))
            continue; /* no weighted edge: the vertex adds 0 */
        const double mean = s1 / s0;
        double s2 = 0.0;
        for (uint32_t i = 0; i < n; i++) {
            const double *wa = scratch + 2 * (size_t)list[i];
            const double dev = wa[1] - mean;
            s2 += wa[0] * dev * dev;
        }
        rpl_ksum_add(sum, sqrt(s2 / s0));
    }
}

void rpl_sted_temporal_add(uint32_t nverts, const float *orig_prev, const float *orig,
                           const float *dec_prev, const float *dec, double dt, rpl_ksum *sum,
                           uint64_t *infinite)
{
    const double dt2 = dt * dt;
    for (uint32_t v = 0; v < nverts; v++) {
        double m0 = 0.0, m1 = 0.0, dd = 0.0;
        for (int c = 0; c < 3; c++) {
            const size_t i = 3 * (size_t)v + c;
            const double a = (double)orig[i] - (double)orig_prev[i];
            const double b = (double)dec[i] - (double)dec_prev[i];
            m0 += a * a;
            m1 += b * b;
            dd += (b - a) * (b + a); /* m1 - m0 without cancellation */
        }
        const double t0 = sqrt(m0 + dt2), t1 = sqrt(m1 + dt2);
        if (t0 > 0.0)
            rpl_ksum_add(sum, fabs(dd / (t1 + t0)) / t0); /* |t1 - t0| / t0 */
        else if (m1 > 0.0)
            (*infinite)++;
    }
}
