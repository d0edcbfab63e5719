/* Mesh topology (src/common/topology.c): known answers on small and synthetic meshes, the
 * invariants of topology.h checked on every mesh built here, canonical rings (independent of
 * the order of the triangle list), and rpl_mesh_analyze(). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdlib.h>
#include <string.h>

#include <ripple/mesh.h>

#include "common/topology.h"
#include "support.h"
#include "synth.h"

#define NONE UINT32_MAX

/* Releases a synthetic animation. */
static void anim_release(rpl_anim *a)
{
    rpl_anim_free(a);
}

/* 1 when triangle (v, a, b), in this winding (any rotation), is among v's triangles. */
static int has_tri(const rpl_topology *t, uint32_t v, uint32_t a, uint32_t b)
{
    for (uint32_t j = t->vt_start[v]; j < t->vt_start[v + 1]; j++) {
        const uint32_t *tr = t->tris + 3 * (size_t)t->vt[j];
        for (int c = 0; c < 3; c++)
            if (tr[c] == v && tr[(c + 1) % 3] == a && tr[(c + 2) % 3] == b)
                return 1;
    }
    return 0;
}

/* 1 when some triangle traverses x -> y. */
static int traverses(const rpl_topology *t, uint32_t x, uint32_t y)
{
    for (uint32_t j = t->vt_start[x]; j < t->vt_start[x + 1]; j++) {
        const uint32_t *tr = t->tris + 3 * (size_t)t->vt[j];
        for (int c = 0; c < 3; c++)
            if (tr[c] == x && tr[(c + 1) % 3] == y)
                return 1;
    }
    return 0;
}

static int is_degenerate(const uint32_t *tr)
{
    return tr[0] == tr[1] || tr[1] == tr[2] || tr[0] == tr[2];
}

/* Every invariant of topology.h that can be checked from the outside. closed_loops: the
 * mesh is such that every boundary loop must close. */
static void check_invariants(const rpl_topology *t, int closed_loops)
{
    const rpl_mesh_report *r = &t->report;
    uint32_t V = t->nverts, E = t->nedges;
    assert_int_equal(r->vertices, V);
    assert_int_equal(r->triangles, t->ntris);
    assert_int_equal(r->edges, E);
    assert_int_equal(r->components, t->ncomponents);
    assert_int_equal(r->boundary_loops, t->nloops);

    /* Edges: lo < hi, strictly sorted, bucketed by lo. */
    for (uint32_t e = 0; e < E; e++) {
        assert_true(t->edge_v[2 * e] < t->edge_v[2 * e + 1]);
        if (e)
            assert_true(t->edge_v[2 * e - 2] < t->edge_v[2 * e] ||
                        (t->edge_v[2 * e - 2] == t->edge_v[2 * e] &&
                         t->edge_v[2 * e - 1] < t->edge_v[2 * e + 1]));
        uint32_t lo = t->edge_v[2 * e];
        assert_true(t->edge_start[lo] <= e && e < t->edge_start[lo + 1]);
        assert_int_equal(rpl_topology_find_edge(t, lo, t->edge_v[2 * e + 1]), e);
        assert_int_equal(rpl_topology_find_edge(t, t->edge_v[2 * e + 1], lo), e);
    }
    assert_int_equal(t->edge_start[V], E);

    /* tri_edge and edge_ntris. */
    uint32_t *cnt = calloc(E ? E : 1, sizeof *cnt);
    assert_non_null(cnt);
    uint32_t nondeg = 0;
    for (uint32_t s = 0; s < t->ntris; s++) {
        const uint32_t *tr = t->tris + 3 * (size_t)s;
        if (is_degenerate(tr)) {
            for (int c = 0; c < 3; c++)
                assert_int_equal(t->tri_edge[3 * s + c], NONE);
            assert_int_equal(t->tri_component[s], NONE);
            continue;
        }
        nondeg++;
        assert_true(t->tri_component[s] < t->ncomponents);
        for (int c = 0; c < 3; c++) {
            uint32_t e = t->tri_edge[3 * s + c], a = tr[c], b = tr[(c + 1) % 3];
            assert_true(e < E);
            assert_int_equal(t->edge_v[2 * e], a < b ? a : b);
            assert_int_equal(t->edge_v[2 * e + 1], a < b ? b : a);
            cnt[e]++;
        }
        /* a component is closed under sharing a vertex */
        for (int c = 1; c < 3; c++)
            for (uint32_t j = t->vt_start[tr[c]]; j < t->vt_start[tr[c] + 1]; j++)
                assert_int_equal(t->tri_component[t->vt[j]], t->tri_component[s]);
    }
    uint32_t nb = 0;
    for (uint32_t e = 0; e < E; e++) {
        assert_int_equal(cnt[e], t->edge_ntris[e]);
        assert_true(cnt[e] >= 1);
        nb += cnt[e] == 1;
    }
    assert_int_equal(r->boundary_edges, nb);
    free(cnt);

    /* vt: increasing ids, each containing v. */
    assert_int_equal(t->vt_start[V], 3 * nondeg);
    uint32_t nref = 0;
    for (uint32_t v = 0; v < V; v++) {
        uint32_t j0 = t->vt_start[v], j1 = t->vt_start[v + 1];
        nref += j1 > j0;
        assert_int_equal((t->vflags[v] & RPL_VF_UNREFERENCED) != 0, j1 == j0);
        for (uint32_t j = j0; j < j1; j++) {
            const uint32_t *tr = t->tris + 3 * (size_t)t->vt[j];
            assert_true(tr[0] == v || tr[1] == v || tr[2] == v);
            if (j > j0)
                assert_true(t->vt[j - 1] < t->vt[j]);
        }
    }
    assert_int_equal(r->unreferenced_vertices, V - nref);
    assert_int_equal(r->euler, (int64_t)nref - (int64_t)E + (int64_t)nondeg);

    /* Rings. */
    assert_int_equal(t->ring_start[V], 2 * E);
    uint32_t nmv = 0;
    for (uint32_t v = 0; v < V; v++) {
        uint32_t n;
        const uint32_t *ring = rpl_topology_ring(t, v, &n);
        uint32_t k = t->vt_start[v + 1] - t->vt_start[v];
        int boundary = 0;
        for (uint32_t i = 0; i < n; i++) {
            uint32_t e = rpl_topology_find_edge(t, v, ring[i]);
            assert_int_not_equal(e, NONE);
            boundary |= t->edge_ntris[e] == 1;
            for (uint32_t i2 = 0; i2 < i; i2++)
                assert_int_not_equal(ring[i2], ring[i]);
        }
        assert_int_equal((t->vflags[v] & RPL_VF_BOUNDARY) != 0, boundary);
        if (!k) {
            assert_int_equal(n, 0);
            continue;
        }
        if (t->vflags[v] & RPL_VF_NONMANIFOLD) {
            nmv++;
            for (uint32_t i = 1; i < n; i++)
                assert_true(ring[i - 1] < ring[i]);
            continue;
        }
        if (!boundary) {
            assert_int_equal(n, k);
            for (uint32_t i = 1; i < n; i++)
                assert_true(ring[0] < ring[i]); /* canonical first: the lowest */
            for (uint32_t i = 0; i < n; i++)
                assert_true(has_tri(t, v, ring[i], ring[(i + 1) % n]));
        } else {
            assert_int_equal(n, k + 1);
            assert_int_equal(t->edge_ntris[rpl_topology_find_edge(t, v, ring[0])], 1);
            assert_int_equal(t->edge_ntris[rpl_topology_find_edge(t, v, ring[n - 1])], 1);
            for (uint32_t i = 0; i + 1 < n; i++)
                assert_true(has_tri(t, v, ring[i], ring[i + 1]));
            uint32_t nx, pv;
            assert_true(rpl_topology_boundary_neighbours(t, v, &nx, &pv));
            assert_int_equal(nx, ring[0]);
            assert_int_equal(pv, ring[n - 1]);
        }
    }
    assert_int_equal(r->nonmanifold_vertices, nmv);

    /* Loops: one vertex per boundary half-edge; consecutive vertices are joined by a boundary
     * edge traversed in loop order by its triangle. */
    assert_int_equal(t->loop_start[0], 0);
    assert_int_equal(t->loop_start[t->nloops], nb);
    for (uint32_t l = 0; l < t->nloops; l++) {
        uint32_t a = t->loop_start[l], b = t->loop_start[l + 1];
        assert_true(b > a);
        for (uint32_t i = a; i < b; i++) {
            if (i + 1 == b && !closed_loops)
                break;
            uint32_t x = t->loop_verts[i], y = t->loop_verts[i + 1 < b ? i + 1 : a];
            uint32_t e = rpl_topology_find_edge(t, x, y);
            assert_int_not_equal(e, NONE);
            assert_int_equal(t->edge_ntris[e], 1);
            assert_true(traverses(t, x, y));
        }
    }
}

static void build_ok(rpl_topology *t, const uint32_t *tris, uint32_t ntris, uint32_t nverts,
                     const float *pos, int closed_loops)
{
    assert_int_equal(rpl_topology_build(t, NULL, tris, ntris, nverts, pos), RPL_OK);
    check_invariants(t, closed_loops);
}

static void expect_ring(const rpl_topology *t, uint32_t v, const uint32_t *want, uint32_t n)
{
    uint32_t have_n;
    const uint32_t *have = rpl_topology_ring(t, v, &have_n);
    assert_int_equal(have_n, n);
    for (uint32_t i = 0; i < n; i++)
        assert_int_equal(have[i], want[i]);
}

static void test_single_triangle(void **state)
{
    (void)state;
    const uint32_t tris[] = {0, 1, 2};
    rpl_topology t;
    build_ok(&t, tris, 1, 3, NULL, 1);
    assert_int_equal(t.nedges, 3);
    assert_int_equal(t.report.boundary_edges, 3);
    assert_int_equal(t.nloops, 1);
    assert_int_equal(t.ncomponents, 1);
    assert_int_equal(t.report.euler, 1);
    assert_int_equal(t.report.nonmanifold_vertices, 0);
    expect_ring(&t, 0, (const uint32_t[]){1, 2}, 2);
    expect_ring(&t, 1, (const uint32_t[]){2, 0}, 2);
    expect_ring(&t, 2, (const uint32_t[]){0, 1}, 2);
    /* the loop follows the triangle's winding, from the tail of edge 0 = (0, 1) */
    assert_int_equal(t.loop_verts[0], 0);
    assert_int_equal(t.loop_verts[1], 1);
    assert_int_equal(t.loop_verts[2], 2);
    rpl_topology_free(&t);
    assert_null(t.edge_v);
    rpl_topology_free(&t); /* twice is harmless */
    rpl_topology_free(NULL);
}

static void test_quad(void **state)
{
    (void)state;
    const uint32_t tris[] = {0, 1, 2, 0, 2, 3};
    rpl_topology t;
    build_ok(&t, tris, 2, 4, NULL, 1);
    assert_int_equal(t.nedges, 5);
    assert_int_equal(t.report.boundary_edges, 4);
    assert_int_equal(t.nloops, 1);
    assert_int_equal(t.report.euler, 1);
    expect_ring(&t, 0, (const uint32_t[]){1, 2, 3}, 3);
    expect_ring(&t, 2, (const uint32_t[]){3, 0, 1}, 3);
    expect_ring(&t, 1, (const uint32_t[]){2, 0}, 2);
    const uint32_t loop[] = {0, 1, 2, 3};
    assert_memory_equal(t.loop_verts, loop, sizeof loop);
    /* the diagonal is interior, the sides are boundary */
    assert_int_equal(t.edge_ntris[rpl_topology_find_edge(&t, 2, 0)], 2);
    assert_int_equal(rpl_topology_find_edge(&t, 1, 3), NONE);
    assert_int_equal(rpl_topology_find_edge(&t, 1, 1), NONE);
    assert_int_equal(rpl_topology_find_edge(&t, 1, 9), NONE);
    rpl_topology_free(&t);
}

static void test_grid(void **state)
{
    (void)state;
    const unsigned sizes[][2] = {{1, 1}, {2, 2}, {3, 5}, {7, 4}, {20, 13}};
    for (size_t i = 0; i < sizeof sizes / sizeof *sizes; i++) {
        unsigned n = sizes[i][0], m = sizes[i][1];
        rpl_anim a;
        assert_int_equal(synth_grid(&a, n, m, 1), RPL_OK);
        rpl_topology t;
        build_ok(&t, a.mesh.tris, a.mesh.ntris, a.mesh.nverts, a.frames, 1);
        assert_int_equal(t.nedges, 3 * n * m + n + m);
        assert_int_equal(t.report.boundary_edges, 2 * (n + m));
        assert_int_equal(t.nloops, 1);
        assert_int_equal(t.loop_start[1], 2 * (n + m));
        assert_int_equal(t.report.euler, 1);
        assert_int_equal(t.ncomponents, 1);
        assert_int_equal(t.report.nonmanifold_vertices, 0);
        assert_int_equal(t.report.nonmanifold_edges, 0);
        assert_int_equal(t.report.inconsistent_edges, 0);
        assert_int_equal(t.report.degenerate_triangles, 0);
        assert_int_equal(t.report.coincident_vertices, 0);
        /* the rim runs counter-clockwise seen from +z: along the bottom row first */
        assert_int_equal(t.loop_verts[0], 0);
        assert_int_equal(t.loop_verts[1], 1);
        assert_int_equal(t.loop_verts[2 * (n + m) - 1], n + 1);
        rpl_topology_free(&t);
        anim_release(&a);
    }
}

/* Canonical first neighbours on the 2x2 grid (vertices 0..8, row by row). */
static void test_canonical_first(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_grid(&a, 2, 2, 1), RPL_OK);
    rpl_topology t;
    build_ok(&t, a.mesh.tris, a.mesh.ntris, a.mesh.nverts, NULL, 1);
    /* interior: lowest neighbour first, then CCW */
    expect_ring(&t, 4, (const uint32_t[]){0, 1, 5, 8, 7, 3}, 6);
    assert_int_equal(t.vflags[4] & RPL_VF_BOUNDARY, 0);
    /* boundary: from the neighbour with the fan on its CCW side to the other boundary
     * neighbour; valence = triangles + 1 */
    expect_ring(&t, 1, (const uint32_t[]){2, 5, 4, 0}, 4);
    assert_int_equal(t.vt_start[2] - t.vt_start[1], 3);
    expect_ring(&t, 0, (const uint32_t[]){1, 4, 3}, 3);
    expect_ring(&t, 2, (const uint32_t[]){5, 1}, 2);
    uint32_t nx, pv;
    assert_true(rpl_topology_boundary_neighbours(&t, 1, &nx, &pv));
    assert_int_equal(nx, 2);
    assert_int_equal(pv, 0);
    assert_false(rpl_topology_boundary_neighbours(&t, 4, &nx, &pv));
    rpl_topology_free(&t);
    anim_release(&a);
}

static void test_sphere(void **state)
{
    (void)state;
    const unsigned sizes[][2] = {{2, 3}, {3, 4}, {8, 12}, {17, 31}};
    for (size_t i = 0; i < sizeof sizes / sizeof *sizes; i++) {
        rpl_anim a;
        assert_int_equal(synth_sphere(&a, sizes[i][0], sizes[i][1], 1), RPL_OK);
        rpl_topology t;
        build_ok(&t, a.mesh.tris, a.mesh.ntris, a.mesh.nverts, a.frames, 1);
        assert_int_equal(t.report.euler, 2);
        assert_int_equal(t.report.boundary_edges, 0);
        assert_int_equal(t.nloops, 0);
        assert_int_equal(t.ncomponents, 1);
        assert_int_equal(t.report.nonmanifold_vertices, 0);
        assert_int_equal(t.report.degenerate_triangles, 0);
        /* every ring closed, and CCW seen from outside: (a - v) x (b - v) points away from
         * the centre for consecutive neighbours a, b */
        const float *p = a.frames;
        for (uint32_t v = 0; v < t.nverts; v++) {
            uint32_t n;
            const uint32_t *ring = rpl_topology_ring(&t, v, &n);
            assert_int_equal(n, t.vt_start[v + 1] - t.vt_start[v]);
            assert_int_equal(t.vflags[v], 0);
            for (uint32_t j = 0; j < n; j++) {
                const float *pv = p + 3 * v, *pa = p + 3 * ring[j], *pb = p + 3 * ring[(j + 1) % n];
                double ux = pa[0] - pv[0], uy = pa[1] - pv[1], uz = pa[2] - pv[2];
                double wx = pb[0] - pv[0], wy = pb[1] - pv[1], wz = pb[2] - pv[2];
                double cx = uy * wz - uz * wy, cy = uz * wx - ux * wz, cz = ux * wy - uy * wx;
                assert_true(cx * pv[0] + cy * pv[1] + cz * pv[2] > 0);
            }
        }
        rpl_topology_free(&t);
        anim_release(&a);
    }
}

static void test_two_components(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_two_components(&a, 6, 1), RPL_OK);
    rpl_topology t;
    build_ok(&t, a.mesh.tris, a.mesh.ntris, a.mesh.nverts, a.frames, 1);
    assert_int_equal(t.ncomponents, 2);
    assert_int_equal(t.report.euler, 3);
    assert_int_equal(t.nloops, 1);
    assert_int_equal(t.report.boundary_edges, 24);
    /* grid triangles first: component 0; sphere: component 1 */
    assert_int_equal(t.tri_component[0], 0);
    assert_int_equal(t.tri_component[t.ntris - 1], 1);
    rpl_topology_free(&t);
    anim_release(&a);
}

static const uint32_t TET[] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};

static void test_tetrahedron(void **state)
{
    (void)state;
    rpl_topology t;
    build_ok(&t, TET, 4, 4, NULL, 1);
    assert_int_equal(t.nedges, 6);
    assert_int_equal(t.report.euler, 2);
    assert_int_equal(t.report.boundary_edges, 0);
    assert_int_equal(t.report.inconsistent_edges, 0);
    for (uint32_t v = 0; v < 4; v++)
        assert_int_equal(t.ring_start[v + 1] - t.ring_start[v], 3);
    expect_ring(&t, 0, (const uint32_t[]){1, 3, 2}, 3);
    expect_ring(&t, 3, (const uint32_t[]){0, 1, 2}, 3);
    rpl_topology_free(&t);
}

/* Two tetrahedra sharing vertex 0: a closed pinch (two cones). */
static void test_two_cones(void **state)
{
    (void)state;
    uint32_t tris[24];
    for (int i = 0; i < 12; i++) {
        tris[i] = TET[i];
        tris[12 + i] = TET[i] ? TET[i] + 3 : 0;
    }
    rpl_topology t;
    build_ok(&t, tris, 8, 7, NULL, 1);
    assert_int_equal(t.report.nonmanifold_vertices, 1);
    assert_true(t.vflags[0] & RPL_VF_NONMANIFOLD);
    assert_int_equal(t.report.nonmanifold_edges, 0);
    assert_int_equal(t.ncomponents, 1);
    assert_int_equal(t.report.euler, 3);
    expect_ring(&t, 0, (const uint32_t[]){1, 2, 3, 4, 5, 6}, 6);
    rpl_topology_free(&t);
}

static void test_bowtie(void **state)
{
    (void)state;
    const uint32_t tris[] = {0, 1, 2, 0, 3, 4};
    rpl_topology t;
    build_ok(&t, tris, 2, 5, NULL, 1);
    assert_int_equal(t.report.nonmanifold_vertices, 1);
    assert_int_equal(t.vflags[0], RPL_VF_BOUNDARY | RPL_VF_NONMANIFOLD);
    assert_int_equal(t.report.nonmanifold_edges, 0);
    assert_int_equal(t.ncomponents, 1);
    assert_int_equal(t.report.euler, 1);
    expect_ring(&t, 0, (const uint32_t[]){1, 2, 3, 4}, 4);
    /* each fan keeps its own loop */
    assert_int_equal(t.nloops, 2);
    const uint32_t loops[] = {0, 1, 2, 0, 3, 4};
    assert_memory_equal(t.loop_verts, loops, sizeof loops);
    rpl_topology_free(&t);
}

/* A 3x1 strip whose far bottom corner (3) is glued to the near one (0): one vertex with two
 * boundary fans, as in walking-cat. The loop arriving along a fan leaves along the same fan,
 * which is the strip's one rim (as if the pinch were split again): 0 1 2 (0) 7 6 5 4 (0).
 * Crossing over to the other fan would give two loops, 0 1 2 and 0 7 6 5 4. */
static void test_pinched_boundary(void **state)
{
    (void)state;
    /* bottom 0 1 2 (3 = 0), top 4 5 6 7 */
    const uint32_t tris[] = {0, 1, 5, 0, 5, 4, 1, 2, 6, 1, 6, 5, 2, 0, 7, 2, 7, 6};
    rpl_topology t;
    build_ok(&t, tris, 6, 8, NULL, 1);
    assert_int_equal(t.report.unreferenced_vertices, 1); /* 3 */
    assert_int_equal(t.report.nonmanifold_vertices, 1);
    assert_true(t.vflags[0] & RPL_VF_NONMANIFOLD);
    assert_int_equal(t.report.boundary_edges, 8);
    assert_int_equal(t.nloops, 1);
    assert_int_equal(t.report.euler, 0);
    const uint32_t loops[] = {0, 1, 2, 0, 7, 6, 5, 4};
    assert_int_equal(t.loop_start[1], 8);
    assert_memory_equal(t.loop_verts, loops, sizeof loops);
    rpl_topology_free(&t);
}

static void test_nonmanifold_edge(void **state)
{
    (void)state;
    const uint32_t tris[] = {0, 1, 2, 1, 0, 3, 0, 1, 4};
    rpl_topology t;
    build_ok(&t, tris, 3, 5, NULL, 0);
    assert_int_equal(t.report.nonmanifold_edges, 1);
    assert_int_equal(t.edge_ntris[rpl_topology_find_edge(&t, 0, 1)], 3);
    assert_int_equal(t.report.nonmanifold_vertices, 2);
    assert_int_equal(t.report.inconsistent_edges, 0);
    assert_int_equal(t.report.boundary_edges, 6);
    assert_int_equal(t.report.euler, 5 - 7 + 3);
    expect_ring(&t, 0, (const uint32_t[]){1, 2, 3, 4}, 4);
    expect_ring(&t, 1, (const uint32_t[]){0, 2, 3, 4}, 4);
    rpl_topology_free(&t);
}

static void test_flipped_triangle(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_grid(&a, 3, 3, 1), RPL_OK);
    uint32_t *tr = a.mesh.tris + 3 * 8; /* quad (1, 1): triangle (5, 6, 10) */
    assert_int_equal(tr[0], 5);
    assert_int_equal(tr[1], 6);
    assert_int_equal(tr[2], 10);
    tr[0] = 6;
    tr[1] = 5;
    rpl_topology t;
    build_ok(&t, a.mesh.tris, a.mesh.ntris, a.mesh.nverts, NULL, 1);
    assert_int_equal(t.report.inconsistent_edges, 3);
    assert_int_equal(t.report.nonmanifold_edges, 0);
    assert_int_equal(t.report.nonmanifold_vertices, 3);
    assert_true(t.vflags[5] & t.vflags[6] & t.vflags[10] & RPL_VF_NONMANIFOLD);
    assert_int_equal(t.report.boundary_edges, 12);
    assert_int_equal(t.nloops, 1);
    assert_int_equal(t.report.euler, 1);
    rpl_topology_free(&t);
    anim_release(&a);
}

static void test_degenerate_index(void **state)
{
    (void)state;
    const uint32_t tris[] = {0, 1, 2, 0, 0, 1, 3, 3, 3, 2, 1, 2};
    rpl_topology t;
    build_ok(&t, tris, 4, 4, NULL, 1);
    assert_int_equal(t.report.degenerate_triangles, 3);
    assert_int_equal(t.nedges, 3);
    assert_int_equal(t.report.unreferenced_vertices, 1); /* 3: only in (3, 3, 3) */
    assert_int_equal(t.report.euler, 3 - 3 + 1);
    assert_int_equal(t.ncomponents, 1);
    rpl_topology_free(&t);
}

static void test_zero_area(void **state)
{
    (void)state;
    const float pos[] = {0, 0, 0, 1, 0, 0, 2, 0, 0, 0, 1, 0};
    /* (0, 2, 1) is collinear; (1, 1, 3) is degenerate by index and also of zero area, but
     * counted once */
    const uint32_t tris[] = {0, 1, 3, 1, 2, 3, 0, 2, 1, 1, 1, 3};
    rpl_topology t;
    build_ok(&t, tris, 4, 4, pos, 1);
    assert_int_equal(t.report.degenerate_triangles, 2);
    assert_int_not_equal(t.tri_edge[6], NONE); /* the zero-area triangle stays */
    assert_int_equal(t.tri_edge[9], NONE);
    assert_int_equal(t.nedges, 6);
    assert_int_equal(t.report.boundary_edges, 3);
    rpl_topology_free(&t);
    build_ok(&t, tris, 4, 4, NULL, 1);
    assert_int_equal(t.report.degenerate_triangles, 1);
    rpl_topology_free(&t);
}

static void test_duplicates(void **state)
{
    (void)state;
    rpl_topology t;
    /* opposite winding: a closed two-triangle pillow, manifold */
    const uint32_t opp[] = {0, 1, 2, 2, 1, 0};
    build_ok(&t, opp, 2, 3, NULL, 1);
    assert_int_equal(t.report.duplicate_triangles, 1);
    assert_int_equal(t.report.inconsistent_edges, 0);
    assert_int_equal(t.report.boundary_edges, 0);
    assert_int_equal(t.report.euler, 2);
    rpl_topology_free(&t);
    /* same winding, rotated: every edge inconsistent */
    const uint32_t same[] = {0, 1, 2, 1, 2, 0};
    build_ok(&t, same, 2, 3, NULL, 1);
    assert_int_equal(t.report.duplicate_triangles, 1);
    assert_int_equal(t.report.inconsistent_edges, 3);
    assert_int_equal(t.report.nonmanifold_vertices, 3);
    rpl_topology_free(&t);
    /* three copies on a quad: two duplicates, three non-manifold edges */
    const uint32_t three[] = {0, 1, 2, 0, 2, 3, 2, 0, 1, 1, 2, 0};
    build_ok(&t, three, 4, 4, NULL, 0);
    assert_int_equal(t.report.duplicate_triangles, 2);
    assert_int_equal(t.report.nonmanifold_edges, 3);
    assert_int_equal(t.report.degenerate_triangles, 0);
    rpl_topology_free(&t);
}

static void test_unreferenced(void **state)
{
    (void)state;
    const uint32_t tris[] = {1, 3, 4};
    rpl_topology t;
    build_ok(&t, tris, 1, 6, NULL, 1);
    assert_int_equal(t.report.unreferenced_vertices, 3);
    assert_int_equal(t.vflags[0], RPL_VF_UNREFERENCED);
    assert_int_equal(t.vflags[2], RPL_VF_UNREFERENCED);
    assert_int_equal(t.vflags[5], RPL_VF_UNREFERENCED);
    assert_int_equal(t.report.euler, 1);
    rpl_topology_free(&t);
    /* no triangles at all */
    build_ok(&t, NULL, 0, 4, NULL, 1);
    assert_int_equal(t.report.unreferenced_vertices, 4);
    assert_int_equal(t.nedges, 0);
    assert_int_equal(t.ncomponents, 0);
    assert_int_equal(t.nloops, 0);
    assert_int_equal(t.report.euler, 0);
    rpl_topology_free(&t);
    build_ok(&t, NULL, 0, 0, NULL, 1);
    rpl_topology_free(&t);
}

static void test_coincident(void **state)
{
    (void)state;
    const float pos[] = {
        0, 0, 0,     /* 0 */
        1, 0, 0,     /* 1 */
        0, 1, 0,     /* 2 */
        0, 0, 0,     /* 3 = 0 */
        -0.0f, 1, 0, /* 4 = 2 (-0 is 0) */
        1, 0, 1e-7f, /* 5: close to 1, not equal */
        0, 0, 0,     /* 6 = 0 */
    };
    const uint32_t tris[] = {0, 1, 2, 3, 5, 4};
    rpl_topology t;
    build_ok(&t, tris, 2, 7, pos, 1);
    assert_int_equal(t.report.coincident_vertices, 5);
    const uint8_t want[] = {1, 0, 1, 1, 1, 0, 1};
    for (uint32_t v = 0; v < 7; v++)
        assert_int_equal((t.vflags[v] & RPL_VF_COINCIDENT) != 0, want[v]);
    /* coincident vertices stay distinct vertices */
    assert_int_equal(t.ncomponents, 2);
    rpl_topology_free(&t);
    build_ok(&t, tris, 2, 7, NULL, 1);
    assert_int_equal(t.report.coincident_vertices, 0);
    rpl_topology_free(&t);
}

static void test_bad_input(void **state)
{
    (void)state;
    const uint32_t tris[] = {0, 1, 2, 0, 2, 3};
    rpl_topology t;
    memset(&t, 0x5A, sizeof t);
    assert_int_equal(rpl_topology_build(&t, NULL, tris, 2, 3, NULL), RPL_ERR_RANGE);
    assert_null(t.edge_v);
    assert_null(t.vt);
    assert_null(t.ring);
    assert_int_equal(t.nedges, 0);
    rpl_topology_free(&t);
    assert_int_equal(rpl_topology_build(&t, NULL, tris, 2, 0, NULL), RPL_ERR_RANGE);
    assert_int_equal(rpl_topology_build(NULL, NULL, tris, 2, 4, NULL), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_topology_build(&t, NULL, NULL, 2, 4, NULL), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_topology_build(&t, NULL, tris, RPL_TOPOLOGY_MAX_TRIANGLES + 1u, 4, NULL),
                     RPL_ERR_LIMIT);
    rpl_mesh_report r;
    assert_int_equal(rpl_mesh_analyze(tris, 2, 3, NULL, &r), RPL_ERR_RANGE);
    assert_int_equal(rpl_mesh_analyze(tris, 2, 4, NULL, NULL), RPL_ERR_INVALID_ARG);
}

static void expect_same_report(const rpl_mesh_report *a, const rpl_mesh_report *b)
{
    assert_int_equal(a->vertices, b->vertices);
    assert_int_equal(a->triangles, b->triangles);
    assert_int_equal(a->edges, b->edges);
    assert_int_equal(a->boundary_edges, b->boundary_edges);
    assert_int_equal(a->boundary_loops, b->boundary_loops);
    assert_int_equal(a->components, b->components);
    assert_int_equal(a->euler, b->euler);
    assert_int_equal(a->nonmanifold_edges, b->nonmanifold_edges);
    assert_int_equal(a->nonmanifold_vertices, b->nonmanifold_vertices);
    assert_int_equal(a->inconsistent_edges, b->inconsistent_edges);
    assert_int_equal(a->degenerate_triangles, b->degenerate_triangles);
    assert_int_equal(a->duplicate_triangles, b->duplicate_triangles);
    assert_int_equal(a->unreferenced_vertices, b->unreferenced_vertices);
    assert_int_equal(a->coincident_vertices, b->coincident_vertices);
}

static void test_analyze(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_two_components(&a, 5, 1), RPL_OK);
    rpl_topology t;
    build_ok(&t, a.mesh.tris, a.mesh.ntris, a.mesh.nverts, a.frames, 1);
    rpl_mesh_report r;
    memset(&r, 0x77, sizeof r);
    assert_int_equal(rpl_mesh_analyze(a.mesh.tris, a.mesh.ntris, a.mesh.nverts, a.frames, &r),
                     RPL_OK);
    expect_same_report(&r, &t.report);
    assert_int_equal(r.components, 2);
    rpl_topology_free(&t);
    anim_release(&a);
}

/* xorshift: deterministic shuffles. */
static uint32_t rnd(uint32_t *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 17;
    *s ^= *s << 5;
    return *s;
}

/* Shuffling the triangle list and rotating corners (winding kept) changes nothing but
 * triangle ids: same edges, rings, loops, flags, report, even on non-manifold input. */
static void check_permutation_invariant(const uint32_t *tris, uint32_t ntris, uint32_t nverts,
                                        int closed_loops, uint32_t seed)
{
    rpl_topology t0, t1;
    build_ok(&t0, tris, ntris, nverts, NULL, closed_loops);
    uint32_t *perm = malloc(sizeof *perm * (ntris ? ntris : 1));
    uint32_t *tris2 = malloc(sizeof *tris2 * 3 * (ntris ? ntris : 1));
    assert_non_null(perm);
    assert_non_null(tris2);
    for (uint32_t i = 0; i < ntris; i++)
        perm[i] = i;
    for (uint32_t i = ntris; i > 1; i--) {
        uint32_t j = rnd(&seed) % i, x = perm[i - 1];
        perm[i - 1] = perm[j];
        perm[j] = x;
    }
    for (uint32_t i = 0; i < ntris; i++) {
        uint32_t r = rnd(&seed) % 3;
        for (uint32_t c = 0; c < 3; c++)
            tris2[3 * i + c] = tris[3 * perm[i] + (c + r) % 3];
    }
    build_ok(&t1, tris2, ntris, nverts, NULL, closed_loops);
    expect_same_report(&t0.report, &t1.report);
    assert_int_equal(t0.nedges, t1.nedges);
    if (t0.nedges) {
        assert_memory_equal(t0.edge_v, t1.edge_v, 2 * sizeof(uint32_t) * t0.nedges);
        assert_memory_equal(t0.ring, t1.ring, sizeof(uint32_t) * 2 * t0.nedges);
    }
    assert_memory_equal(t0.ring_start, t1.ring_start, sizeof(uint32_t) * (nverts + 1));
    assert_memory_equal(t0.vflags, t1.vflags, nverts);
    assert_int_equal(t0.nloops, t1.nloops);
    assert_memory_equal(t0.loop_start, t1.loop_start, sizeof(uint32_t) * (t0.nloops + 1));
    if (t0.report.boundary_edges)
        assert_memory_equal(t0.loop_verts, t1.loop_verts,
                            sizeof(uint32_t) * t0.report.boundary_edges);
    rpl_topology_free(&t0);
    rpl_topology_free(&t1);
    free(perm);
    free(tris2);
}

static void test_rings_canonical(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_grid(&a, 9, 7, 1), RPL_OK);
    for (uint32_t s = 1; s <= 5; s++)
        check_permutation_invariant(a.mesh.tris, a.mesh.ntris, a.mesh.nverts, 1, s * 7919u);
    anim_release(&a);
    assert_int_equal(synth_two_components(&a, 7, 1), RPL_OK);
    for (uint32_t s = 1; s <= 5; s++)
        check_permutation_invariant(a.mesh.tris, a.mesh.ntris, a.mesh.nverts, 1, s * 104729u);
    anim_release(&a);
    const uint32_t pinched[] = {0, 1, 5, 0, 5, 4, 1, 2, 6, 1, 6, 5, 2, 0, 7, 2, 7, 6};
    for (uint32_t s = 1; s <= 5; s++)
        check_permutation_invariant(pinched, 6, 8, 1, s * 31u);
    const uint32_t nm[] = {0, 1, 2, 1, 0, 3, 0, 1, 4};
    check_permutation_invariant(nm, 3, 5, 0, 99u);
}

/* Random triangle soups over few vertices: every kind of non-manifold configuration at once
 * (shared edges of any multiplicity, pinches, flips, duplicates, degenerate triangles). The
 * invariants hold, nothing is read or written out of bounds (run under ASan), and the result
 * (loops included) does not depend on the triangle order. Loops need not close here. */
static void test_random_soups(void **state)
{
    (void)state;
    uint32_t seed = 12345;
    for (int iter = 0; iter < 300; iter++) {
        uint32_t nv = 3 + rnd(&seed) % 12, nt = rnd(&seed) % 40;
        uint32_t *tris = malloc(sizeof *tris * 3 * (nt ? nt : 1));
        float *pos = malloc(sizeof *pos * 3 * nv);
        assert_non_null(tris);
        assert_non_null(pos);
        for (uint32_t i = 0; i < 3 * nt; i++)
            tris[i] = rnd(&seed) % nv;
        for (uint32_t i = 0; i < 3 * nv; i++)
            pos[i] = (float)(rnd(&seed) % 3);
        rpl_topology t;
        build_ok(&t, tris, nt, nv, pos, 0);
        rpl_topology_free(&t);
        check_permutation_invariant(tris, nt, nv, 0, seed | 1);
        free(tris);
        free(pos);
    }
}

/* Random subsets of a sphere's triangles: manifold or pinched surfaces with many boundary
 * loops, all of which close; rings and loops independent of the triangle order. */
static void test_random_sphere_subsets(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_sphere(&a, 9, 11, 1), RPL_OK);
    uint32_t seed = 777;
    uint32_t *tris = malloc(sizeof *tris * 3 * a.mesh.ntris);
    assert_non_null(tris);
    for (int iter = 0; iter < 40; iter++) {
        uint32_t nt = 0, keep = 1 + rnd(&seed) % 4;
        for (uint32_t s = 0; s < a.mesh.ntris; s++)
            if (rnd(&seed) % 5 < keep)
                memcpy(tris + 3 * nt++, a.mesh.tris + 3 * s, 3 * sizeof *tris);
        check_permutation_invariant(tris, nt, a.mesh.nverts, 1, seed | 1);
    }
    free(tris);
    anim_release(&a);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_single_triangle),
        cmocka_unit_test(test_quad),
        cmocka_unit_test(test_grid),
        cmocka_unit_test(test_canonical_first),
        cmocka_unit_test(test_sphere),
        cmocka_unit_test(test_two_components),
        cmocka_unit_test(test_tetrahedron),
        cmocka_unit_test(test_two_cones),
        cmocka_unit_test(test_bowtie),
        cmocka_unit_test(test_pinched_boundary),
        cmocka_unit_test(test_nonmanifold_edge),
        cmocka_unit_test(test_flipped_triangle),
        cmocka_unit_test(test_degenerate_index),
        cmocka_unit_test(test_zero_area),
        cmocka_unit_test(test_duplicates),
        cmocka_unit_test(test_unreferenced),
        cmocka_unit_test(test_coincident),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_analyze),
        cmocka_unit_test(test_rings_canonical),
        cmocka_unit_test(test_random_soups),
        cmocka_unit_test(test_random_sphere_subsets),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
