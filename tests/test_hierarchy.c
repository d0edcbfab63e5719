/* The multilevel hierarchy: building (src/encode/decimate.c) and the read side
 * (src/common/hierarchy.c). Every hierarchy built here goes through check_hierarchy(): the
 * invariants of hierarchy.h (rpl_hierarchy_validate and explicit per-level topology), level
 * sizes following the ratio, subset placement, the rules of decimate.h that can be seen
 * from outside (locks, valences, worst triangle quality), determinism and the compact form's
 * round trip. Then mesh-specific checks (no flipped triangles on the flat grid and the
 * sphere, grid corners kept, coarse levels close to the input), hostile compact forms,
 * rpl_hierarchy_from_parents and argument errors. The shared sequences are used when
 * ../shared/data exists (read in place, only frame 0). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/io.h>

#include "common/hierarchy.h"
#include "common/topology.h"
#include "encode/decimate.h"
#include "support.h"
#include "synth.h"

/* A mesh with its reference frame, owned. */
typedef struct tmesh {
    uint32_t nverts, ntris;
    uint32_t *tris;
    float *xyz;
} tmesh;

static void tmesh_free(tmesh *m)
{
    free(m->tris);
    free(m->xyz);
    memset(m, 0, sizeof *m);
}

/* Frame 0 of a synthetic animation (takes its arrays). */
static void tmesh_from_anim(tmesh *m, rpl_anim *a)
{
    m->nverts = a->mesh.nverts;
    m->ntris = a->mesh.ntris;
    m->tris = a->mesh.tris;
    a->mesh.tris = NULL;
    m->xyz = malloc(sizeof(float) * 3 * (m->nverts ? m->nverts : 1));
    assert_non_null(m->xyz);
    memcpy(m->xyz, a->frames, sizeof(float) * 3 * m->nverts);
    rpl_anim_free(a);
}

static void make_grid(tmesh *m, unsigned n)
{
    rpl_anim a;
    assert_int_equal(synth_grid(&a, n, n, 1), RPL_OK);
    tmesh_from_anim(m, &a);
}

static void make_sphere(tmesh *m, unsigned nlat, unsigned nlon)
{
    rpl_anim a;
    assert_int_equal(synth_sphere(&a, nlat, nlon, 1), RPL_OK);
    tmesh_from_anim(m, &a);
}

/* ---- helpers over hierarchies ---------------------------------------------------------- */

static double quality(const float *a, const float *b, const float *c)
{
    double e0[3], e1[3], e2[3];
    for (int i = 0; i < 3; i++) {
        e0[i] = (double)b[i] - a[i];
        e1[i] = (double)c[i] - a[i];
        e2[i] = (double)c[i] - b[i];
    }
    double n0 = e0[1] * e1[2] - e0[2] * e1[1], n1 = e0[2] * e1[0] - e0[0] * e1[2],
           n2 = e0[0] * e1[1] - e0[1] * e1[0];
    double s = 0;
    for (int i = 0; i < 3; i++)
        s += e0[i] * e0[i] + e1[i] * e1[i] + e2[i] * e2[i];
    return s > 0 ? 4.0 * sqrt(3.0) * 0.5 * sqrt(n0 * n0 + n1 * n1 + n2 * n2) / s : 0.0;
}

static double level_min_quality(const rpl_level *l, const float *xyz)
{
    double q = 2.0;
    for (uint32_t s = 0; s < l->ntris; s++) {
        const uint32_t *t = l->tris + 3 * (size_t)s;
        double x = quality(xyz + 3 * (size_t)l->vid[t[0]], xyz + 3 * (size_t)l->vid[t[1]],
                           xyz + 3 * (size_t)l->vid[t[2]]);
        if (x < q)
            q = x;
    }
    return q;
}

/* 1 when original vertex v is a vertex of level l. */
static int level_has(const rpl_level *l, uint32_t v)
{
    uint32_t lo = 0, hi = l->nverts;
    while (lo < hi) {
        uint32_t m = lo + (hi - lo) / 2;
        if (l->vid[m] == v)
            return 1;
        if (l->vid[m] < v)
            lo = m + 1;
        else
            hi = m;
    }
    return 0;
}

static uint32_t keep_of(double f, uint32_t n)
{
    return (uint32_t)ceil((1.0 - f) * (double)n);
}

/* Unit area-weighted input vertex normals (0 where undefined), as decimate.h defines them. */
static double *vertex_normals(const tmesh *m)
{
    double *vn = calloc(3 * (size_t)(m->nverts ? m->nverts : 1), sizeof *vn);
    assert_non_null(vn);
    for (uint32_t s = 0; s < m->ntris; s++) {
        const uint32_t *t = m->tris + 3 * (size_t)s;
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
            continue;
        const float *a = m->xyz + 3 * (size_t)t[0], *b = m->xyz + 3 * (size_t)t[1],
                    *c = m->xyz + 3 * (size_t)t[2];
        double e1[3], e2[3];
        for (int i = 0; i < 3; i++) {
            e1[i] = (double)b[i] - a[i];
            e2[i] = (double)c[i] - a[i];
        }
        double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                       e1[0] * e2[1] - e1[1] * e2[0]};
        for (int j = 0; j < 3; j++)
            for (int i = 0; i < 3; i++)
                vn[3 * (size_t)t[j] + i] += n[i];
    }
    for (uint32_t v = 0; v < m->nverts; v++) {
        double *x = vn + 3 * (size_t)v, l = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
        if (l > 0)
            for (int i = 0; i < 3; i++)
                x[i] /= l;
    }
    return vn;
}

/* The input triangles with each rotated to start at its smallest corner, sorted: a level
 * triangle that is an unchanged input triangle is found by binary search. */
typedef struct tkey {
    uint32_t a, b, c;
} tkey;

static tkey tri_key(uint32_t x, uint32_t y, uint32_t z)
{
    tkey k = {x, y, z};
    if (y < x && y < z)
        k = (tkey){y, z, x};
    else if (z < x && z < y)
        k = (tkey){z, x, y};
    return k;
}

static int tkey_cmp(const void *p, const void *q)
{
    const tkey *a = p, *b = q;
    if (a->a != b->a)
        return a->a < b->a ? -1 : 1;
    if (a->b != b->b)
        return a->b < b->b ? -1 : 1;
    return a->c < b->c ? -1 : a->c > b->c;
}

/* comp[v] = the component of each vertex of the mesh of topology t (n vertices), or
 * UINT32_MAX; all 0 without per_component. */
static void vertex_components(const rpl_topology *t, uint32_t n, int per_component,
                              uint32_t *comp)
{
    for (uint32_t v = 0; v < n; v++)
        comp[v] = UINT32_MAX;
    for (uint32_t s = 0; s < t->ntris; s++)
        if (t->tri_component[s] != UINT32_MAX)
            for (int j = 0; j < 3; j++)
                comp[t->tris[3 * (size_t)s + j]] = per_component ? t->tri_component[s] : 0;
}

/* The quota rule of level k (topology tk) against level k - 1: per component of level k - 1
 * (its vertices m: level k keeps exactly max(keep_of(m), 4) of them unless m <= 4 or the
 * component is stuck, i.e. fell short before (its size then stays); falling short now makes
 * it stuck. stuck[] is by original index, updated. */
static void check_quotas(const rpl_hierarchy *h, uint32_t k, const rpl_topology *tk,
                         const rpl_decimate_params *p, uint8_t *stuck)
{
    const rpl_level *f = &h->levels[k - 1], *l = &h->levels[k];
    rpl_topology tf;
    assert_int_equal(rpl_topology_build(&tf, NULL, f->tris, f->ntris, f->nverts, NULL), RPL_OK);
    const uint32_t nc = tf.ncomponents + 1;
    uint32_t *comp = malloc(sizeof *comp * (f->nverts + 1));
    uint32_t *before = calloc(nc, sizeof *before), *after = calloc(nc, sizeof *after);
    uint8_t *was_stuck = calloc(nc, 1);
    assert_true(comp && before && after && was_stuck);
    vertex_components(&tf, f->nverts, p->per_component != 0, comp);
    for (uint32_t x = 0; x < f->nverts; x++)
        if (comp[x] != UINT32_MAX) {
            before[comp[x]]++;
            was_stuck[comp[x]] |= stuck[f->vid[x]];
        }
    for (uint32_t u = 0; u < l->nverts; u++) {
        uint32_t c = comp[l->rep[u]];
        if (c != UINT32_MAX)
            after[c]++;
    }
    for (uint32_t c = 0; c < nc; c++) {
        if (!before[c])
            continue;
        uint32_t kept = keep_of(p->remove_fraction, before[c]);
        if (kept < 4)
            kept = 4;
        if (was_stuck[c] || before[c] <= 4) {
            assert_int_equal(after[c], before[c]);
            continue;
        }
        assert_true(after[c] >= kept);
        if (after[c] > kept) /* fell short: no further part */
            for (uint32_t x = 0; x < f->nverts; x++)
                if (comp[x] == c)
                    stuck[f->vid[x]] = 1;
    }
    (void)tk;
    free(comp);
    free(before);
    free(after);
    free(was_stuck);
    rpl_topology_free(&tf);
}

/* Every check that holds for any hierarchy built by rpl_decimate from (m, p). */
static void check_hierarchy(const rpl_hierarchy *h, const tmesh *m, const rpl_decimate_params *p)
{
    rpl_diag d;
    rpl_diag_clear(&d);
    int st = rpl_hierarchy_validate(h, &d);
    if (st)
        fail_msg("validate: %s", d.message);
    assert_true(h->nlevels >= 1 && h->nlevels <= p->max_levels);

    /* Level 0 is the input, degenerate triangles dropped. */
    const rpl_level *l0 = &h->levels[0];
    assert_int_equal(l0->nverts, m->nverts);
    uint32_t j = 0;
    for (uint32_t s = 0; s < m->ntris; s++) {
        const uint32_t *t = m->tris + 3 * (size_t)s;
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
            continue;
        assert_true(j < l0->ntris);
        assert_memory_equal(l0->tris + 3 * (size_t)j, t, 3 * sizeof *t);
        j++;
    }
    assert_int_equal(j, l0->ntris);

    /* Explicit topology per level, against level 0; input specials present everywhere. */
    rpl_topology t0;
    assert_int_equal(rpl_topology_build(&t0, NULL, l0->tris, l0->ntris, l0->nverts, NULL), RPL_OK);
    const rpl_level *last = &h->levels[h->nlevels - 1];
    for (uint32_t v = 0; v < m->nverts; v++)
        if (t0.vflags[v] & (RPL_VF_NONMANIFOLD | RPL_VF_UNREFERENCED))
            assert_true(level_has(last, v));
    double q0 = level_min_quality(l0, m->xyz);
    double *vn = vertex_normals(m);
    tkey *keys = malloc(sizeof *keys * (l0->ntris ? l0->ntris : 1));
    assert_non_null(keys);
    for (uint32_t s = 0; s < l0->ntris; s++)
        keys[s] = tri_key(l0->tris[3 * s], l0->tris[3 * s + 1], l0->tris[3 * s + 2]);
    qsort(keys, l0->ntris, sizeof *keys, tkey_cmp);
    uint32_t *val = malloc(sizeof *val * (m->nverts ? m->nverts : 1)); /* by original id */
    uint8_t *stuck = calloc(m->nverts ? m->nverts : 1, 1);                /* by original id */
    assert_non_null(val);
    assert_non_null(stuck);
    for (uint32_t v = 0; v < m->nverts; v++)
        val[v] = t0.ring_start[v + 1] - t0.ring_start[v];

    for (uint32_t k = 1; k < h->nlevels; k++) {
        const rpl_level *l = &h->levels[k], *f = &h->levels[k - 1];
        rpl_topology t;
        assert_int_equal(rpl_topology_build(&t, NULL, l->tris, l->ntris, l->nverts, NULL), RPL_OK);
        assert_int_equal(t.report.euler, t0.report.euler);
        assert_int_equal(t.report.boundary_loops, t0.report.boundary_loops);
        assert_int_equal(t.report.components, t0.report.components);
        assert_int_equal(t.report.nonmanifold_vertices, t0.report.nonmanifold_vertices);
        assert_int_equal(t.report.nonmanifold_edges, t0.report.nonmanifold_edges);
        assert_int_equal(t.report.duplicate_triangles, 0);

        /* Subset placement: vid is a subset of the level below's, through rep. */
        uint32_t neven = 0;
        for (uint32_t u = 0; u < l->nverts; u++) {
            assert_true(l->rep[u] < f->nverts);
            assert_int_equal(f->parent[l->rep[u]], u);
            assert_int_equal(f->vid[l->rep[u]], l->vid[u]);
            assert_true(level_has(f, l->vid[u]));
        }
        for (uint32_t x = 0; x < f->nverts; x++)
            neven += rpl_hierarchy_is_even(h, k, x) != 0;
        assert_int_equal(neven, l->nverts);

        /* Sizes, per connected component (per_component; else the whole level is one): a
         * component keeps exactly its quota, keep_of() of its vertices but at least 4, or
         * falls short (no valid collapse left) and then keeps its size on every later level;
         * one of 4 vertices or fewer keeps them. Never below min_vertices. */
        check_quotas(h, k, &t, p, stuck);
        assert_true(l->nverts >= p->min_vertices);

        /* Valences: at least 3 inside, 2 on a boundary (manifold vertices); above
         * max_valence only where the vertex had more before. */
        for (uint32_t u = 0; u < l->nverts; u++) {
            uint32_t n = t.ring_start[u + 1] - t.ring_start[u];
            uint32_t nt = t.vt_start[u + 1] - t.vt_start[u];
            if (!(t.vflags[u] & (RPL_VF_NONMANIFOLD | RPL_VF_UNREFERENCED)))
                assert_true(n >= (n == nt ? 3u : 2u));
            uint32_t before = val[l->vid[u]];
            assert_true(n <= (before > p->max_valence ? before : p->max_valence));
            val[l->vid[u]] = n;
        }

        /* The worst triangle never gets worse than min(min_aspect, input's worst). */
        double q = level_min_quality(l, m->xyz);
        assert_true(q >= (q0 < p->min_aspect ? q0 : p->min_aspect) - 1e-12);

        /* With the facing rule, no flipped triangles: every triangle that decimation made
         * (not an unchanged input triangle) faces the side the input faces at its
         * corners. */
        for (uint32_t s = 0; p->facing && s < l->ntris; s++) {
            uint32_t A = l->vid[l->tris[3 * s]], B = l->vid[l->tris[3 * s + 1]],
                     C = l->vid[l->tris[3 * s + 2]];
            tkey key = tri_key(A, B, C);
            if (bsearch(&key, keys, l0->ntris, sizeof *keys, tkey_cmp))
                continue;
            const float *a = m->xyz + 3 * (size_t)A, *b = m->xyz + 3 * (size_t)B,
                        *c = m->xyz + 3 * (size_t)C;
            double e1[3], e2[3], r[3];
            for (int i = 0; i < 3; i++) {
                e1[i] = (double)b[i] - a[i];
                e2[i] = (double)c[i] - a[i];
                r[i] = vn[3 * (size_t)A + i] + vn[3 * (size_t)B + i] + vn[3 * (size_t)C + i];
            }
            double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                           e1[0] * e2[1] - e1[1] * e2[0]};
            double dn = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            double dr = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
            if (!(n[0] * r[0] + n[1] * r[1] + n[2] * r[2] > -1e-9 * dn * dr))
                fail_msg("level %u triangle %u (input vertices %u %u %u) is flipped", k, s, A,
                         B, C);
        }
        rpl_topology_free(&t);
    }
    free(val);
    free(stuck);
    free(vn);
    free(keys);

    /* The last level: no more levels allowed, or the next would be too small, or this one
     * fell short of its quota, or a next level could remove nothing (not checked here). */
    rpl_topology_free(&t0);
}

/* Builds with p, checks everything generic, rebuilds (determinism), and round-trips the
 * compact form. The caller frees h. */
static void build_checked(rpl_hierarchy *h, const tmesh *m, const rpl_decimate_params *p,
                          rpl_decimate_stats *stats)
{
    rpl_diag d;
    rpl_diag_clear(&d);
    rpl_decimate_stats local;
    if (!stats)
        stats = &local;
    int st = rpl_decimate(h, m->tris, m->ntris, m->nverts, m->xyz, p, stats, &d);
    if (st)
        fail_msg("decimate: %s", d.message);
    assert_int_equal(stats->dropped_levels, 0);
    check_hierarchy(h, m, p);

    rpl_hierarchy h2;
    assert_int_equal(rpl_decimate(&h2, m->tris, m->ntris, m->nverts, m->xyz, p, NULL, &d),
                     RPL_OK);
    assert_true(rpl_hierarchy_equal(h, &h2));
    rpl_hierarchy_free(&h2);

    uint8_t *buf, *buf2;
    size_t size, size2;
    assert_int_equal(rpl_hierarchy_serialize(h, &buf, &size), RPL_OK);
    st = rpl_hierarchy_deserialize(&h2, NULL, buf, size, m->tris, m->ntris, m->nverts, &d);
    if (st)
        fail_msg("deserialize: %s", d.message);
    assert_true(rpl_hierarchy_equal(h, &h2));
    assert_int_equal(rpl_hierarchy_serialize(&h2, &buf2, &size2), RPL_OK);
    assert_int_equal(size, size2);
    assert_memory_equal(buf, buf2, size);
    free(buf);
    free(buf2);
    rpl_hierarchy_free(&h2);
}

static void params(rpl_decimate_params *p, double f)
{
    rpl_decimate_default_params(p);
    p->remove_fraction = f;
}

/* ---- synthetic meshes ------------------------------------------------------------------ */

/* Signed area of a level triangle projected on xy. */
static double xy_area(const rpl_level *l, const float *xyz, uint32_t s)
{
    const uint32_t *t = l->tris + 3 * (size_t)s;
    const float *a = xyz + 3 * (size_t)l->vid[t[0]], *b = xyz + 3 * (size_t)l->vid[t[1]],
                *c = xyz + 3 * (size_t)l->vid[t[2]];
    return 0.5 * (((double)b[0] - a[0]) * ((double)c[1] - a[1]) -
                  ((double)b[1] - a[1]) * ((double)c[0] - a[0]));
}

/* Largest distance from an input vertex to the nearest vertex of level l. */
static double max_dist_to_level(const tmesh *m, const rpl_level *l)
{
    double worst = 0;
    for (uint32_t v = 0; v < m->nverts; v++) {
        double best = 1e300;
        for (uint32_t u = 0; u < l->nverts; u++) {
            const float *a = m->xyz + 3 * (size_t)v, *b = m->xyz + 3 * (size_t)l->vid[u];
            double dx = (double)a[0] - b[0], dy = (double)a[1] - b[1], dz = (double)a[2] - b[2];
            double d2 = dx * dx + dy * dy + dz * dz;
            if (d2 < best)
                best = d2;
        }
        if (best > worst)
            worst = best;
    }
    return sqrt(worst);
}

/* bare: without the aspect-ratio rule and the shape penalty, so that the flip test alone
 * keeps the triangles counter-clockwise. */
static void check_grid(double f, int flat, int bare)
{
    tmesh m;
    make_grid(&m, 32);
    if (flat)
        for (uint32_t v = 0; v < m.nverts; v++)
            m.xyz[3 * v + 2] = 0.0f;
    rpl_decimate_params p;
    params(&p, f);
    p.corner_angle_deg = 60; /* the square's 90-degree corners are locked */
    if (bare) {
        p.min_aspect = 0;
        p.quality_weight = 0;
    }
    rpl_hierarchy h;
    rpl_decimate_stats s;
    build_checked(&h, &m, &p, &s);
    assert_true(h.nlevels >= 3);
    assert_int_equal(s.locked_vertices, 4);
    const rpl_level *last = &h.levels[h.nlevels - 1];
    /* the four corners (turning by 90 degrees) survive to the coarsest level */
    uint32_t corners[4] = {0, 32, 33 * 32, 33 * 33 - 1};
    for (int i = 0; i < 4; i++)
        assert_true(level_has(last, corners[i]));
    for (uint32_t k = 1; k < h.nlevels; k++) {
        const rpl_level *l = &h.levels[k];
        double area = 0;
        for (uint32_t t = 0; t < l->ntris; t++) {
            double a = xy_area(l, m.xyz, t);
            /* no flipped triangle: all counter-clockwise in xy (on the wavy grid too: its
             * slopes stay well below 90 degrees) */
            assert_true(a > 0);
            area += a;
        }
        /* boundary vertices stay on the square and corners are kept: the levels tile it */
        if (flat)
            assert_true(fabs(area - 1.0) < 1e-9);
    }
    /* a loose look-alike check: every input vertex near a coarse vertex */
    double spacing = sqrt(1.0 / last->nverts);
    assert_true(max_dist_to_level(&m, last) < 1.5 * spacing);
    rpl_hierarchy_free(&h);
    tmesh_free(&m);
}

static void test_grid_075(void **state)
{
    (void)state;
    check_grid(0.75, 0, 0);
    check_grid(0.75, 1, 0);
    check_grid(0.75, 1, 1);
}

static void test_grid_050(void **state)
{
    (void)state;
    check_grid(0.5, 0, 0);
    check_grid(0.5, 1, 0);
    check_grid(0.5, 1, 1);
}

static void check_sphere(double f, int bare)
{
    tmesh m;
    make_sphere(&m, 24, 48);
    rpl_decimate_params p;
    params(&p, f);
    if (bare) {
        p.min_aspect = 0;
        p.quality_weight = 0;
    }
    rpl_hierarchy h;
    build_checked(&h, &m, &p, NULL);
    assert_true(h.nlevels >= 3);
    /* every level triangle faces outward (the sphere is star-shaped around the origin) */
    for (uint32_t k = 1; k < h.nlevels; k++) {
        const rpl_level *l = &h.levels[k];
        for (uint32_t s = 0; s < l->ntris; s++) {
            const uint32_t *t = l->tris + 3 * (size_t)s;
            const float *a = m.xyz + 3 * (size_t)l->vid[t[0]],
                        *b = m.xyz + 3 * (size_t)l->vid[t[1]],
                        *c = m.xyz + 3 * (size_t)l->vid[t[2]];
            double e1[3], e2[3], cen[3];
            for (int i = 0; i < 3; i++) {
                e1[i] = (double)b[i] - a[i];
                e2[i] = (double)c[i] - a[i];
                cen[i] = ((double)a[i] + b[i] + c[i]) / 3;
            }
            double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                           e1[0] * e2[1] - e1[1] * e2[0]};
            assert_true(n[0] * cen[0] + n[1] * cen[1] + n[2] * cen[2] > 0);
        }
    }
    /* still a sphere: input vertices near coarse vertices (the spacing of n points on the
     * unit sphere is about sqrt(4 pi / n)), coarse area close to the input's */
    const rpl_level *last = &h.levels[h.nlevels - 1];
    double spacing = sqrt(4 * 3.14159265358979 / last->nverts);
    assert_true(max_dist_to_level(&m, last) < spacing);
    rpl_hierarchy_free(&h);
    tmesh_free(&m);
}

static void test_sphere(void **state)
{
    (void)state;
    check_sphere(0.75, 0);
    check_sphere(0.5, 0);
    check_sphere(0.75, 1);
}

/* The 42k-vertex UV sphere (valence-280 poles): the build scales, every check holds. */
static void test_large_sphere(void **state)
{
    (void)state;
    tmesh m;
    make_sphere(&m, 150, 280);
    rpl_decimate_params p;
    params(&p, 0.75);
    rpl_hierarchy h;
    build_checked(&h, &m, &p, NULL);
    assert_int_equal(h.levels[1].nverts, keep_of(0.75, 41722));
    assert_true(h.nlevels >= 5);
    rpl_hierarchy_free(&h);
    tmesh_free(&m);
}

static void test_two_components(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_two_components(&a, 16, 1), RPL_OK);
    tmesh m;
    tmesh_from_anim(&m, &a);
    rpl_decimate_params p;
    for (int i = 0; i < 2; i++) {
        params(&p, i ? 0.5 : 0.75);
        p.min_vertices = 8;
        rpl_hierarchy h;
        build_checked(&h, &m, &p, NULL);
        assert_true(h.nlevels >= 3);
        rpl_hierarchy_free(&h);
    }
    tmesh_free(&m);
}

/* A mesh of many pieces, as game characters have them (issue 12): a large sphere and twelve
 * small closed pieces around it, every third one flattened to a thin shell (both sides a
 * hundredth of its width apart, like chicken-crossing's feathers: slivers on the rim and
 * vertex normals that cancel there). Each piece is decimated on its own quota, so none is
 * left at the size where the level quota happened to be met: every small piece goes down
 * to a tetrahedron (its minimal topology-preserving size), the large one to its own
 * quota, and the build goes on while any piece can. */
static void test_many_pieces(void **state)
{
    (void)state;
    tmesh big, small;
    make_sphere(&big, 40, 64);
    make_sphere(&small, 5, 8); /* 34 vertices, 64 triangles */
    const uint32_t npieces = 12, sv = small.nverts, st = small.ntris;
    tmesh m = {big.nverts + npieces * sv, big.ntris + npieces * st, NULL, NULL};
    m.tris = malloc(sizeof(uint32_t) * 3 * m.ntris);
    m.xyz = malloc(sizeof(float) * 3 * m.nverts);
    assert_true(m.tris && m.xyz);
    memcpy(m.tris, big.tris, sizeof(uint32_t) * 3 * big.ntris);
    memcpy(m.xyz, big.xyz, sizeof(float) * 3 * big.nverts);
    for (uint32_t i = 0; i < npieces; i++) {
        const uint32_t v0 = big.nverts + i * sv;
        for (uint32_t j = 0; j < 3 * st; j++)
            m.tris[3 * (big.ntris + i * st) + j] = v0 + small.tris[j];
        const float scale = 0.05f + 0.02f * (float)(i % 4), flat = i % 3 == 0 ? 0.01f : 1.0f;
        const double ang = 2 * 3.14159265358979 * i / npieces;
        for (uint32_t v = 0; v < sv; v++) {
            const float *q = small.xyz + 3 * (size_t)v;
            float *x = m.xyz + 3 * (size_t)(v0 + v);
            x[0] = (float)(1.5 * cos(ang)) + scale * q[0];
            x[1] = (float)(1.5 * sin(ang)) + scale * q[1];
            x[2] = 0.3f * (float)(i % 2) + scale * flat * q[2];
        }
    }
    rpl_decimate_params p;
    params(&p, 0.75);
    rpl_hierarchy h;
    build_checked(&h, &m, &p, NULL); /* the quota rule per piece is checked there */
    print_message("# many pieces:");
    for (uint32_t k = 0; k < h.nlevels; k++)
        print_message(" %u", h.levels[k].nverts);
    print_message("\n");
    assert_true(h.nlevels >= 4);
    const rpl_level *last = &h.levels[h.nlevels - 1];
    uint32_t *per = calloc(npieces + 1, sizeof *per);
    assert_non_null(per);
    for (uint32_t u = 0; u < last->nverts; u++) {
        const uint32_t v = last->vid[u];
        per[v < big.nverts ? npieces : (v - big.nverts) / sv]++;
    }
    for (uint32_t i = 0; i < npieces; i++)
        if (per[i] != 4)
            fail_msg("piece %u (%s) keeps %u vertices on the coarsest level, not 4", i,
                     i % 3 == 0 ? "thin shell" : "sphere", per[i]);
    assert_true(per[npieces] <= 64); /* the large sphere went deep too */
    /* the rules before issue 12: one quota for the whole level (the first level that misses
     * it is the last) and the facing rule */
    p.per_component = 0;
    p.facing = 1;
    rpl_hierarchy g;
    build_checked(&g, &m, &p, NULL);
    print_message("# many pieces, one quota:");
    for (uint32_t k = 0; k < g.nlevels; k++)
        print_message(" %u", g.levels[k].nverts);
    print_message("\n");
    const rpl_level *glast = &g.levels[g.nlevels - 1];
    memset(per, 0, sizeof *per * (npieces + 1));
    for (uint32_t u = 0; u < glast->nverts; u++) {
        const uint32_t v = glast->vid[u];
        per[v < big.nverts ? npieces : (v - big.nverts) / sv]++;
    }
    /* the facing rule refuses the thin shells' collapses (their rim normals cancel); the
     * big sphere, the bulk of the level's quota, went down to 4 */
    for (uint32_t i = 0; i < npieces; i += 3)
        assert_true(per[i] > 4);
    free(per);
    rpl_hierarchy_free(&g);
    rpl_hierarchy_free(&h);
    tmesh_free(&m);
    tmesh_free(&big);
    tmesh_free(&small);
}

/* Two flat n x n grids, the second on [1, 2]^2, sharing the vertex (1, 1): a bowtie pinch. */
static void make_bowtie(tmesh *m, unsigned n, uint32_t *pinch)
{
    tmesh g;
    make_grid(&g, n);
    uint32_t gv = g.nverts;
    m->nverts = 2 * gv - 1;
    m->ntris = 2 * g.ntris;
    m->tris = malloc(sizeof(uint32_t) * 3 * m->ntris);
    m->xyz = malloc(sizeof(float) * 3 * m->nverts);
    assert_non_null(m->tris);
    assert_non_null(m->xyz);
    *pinch = gv - 1; /* the first grid's (1, 1) corner */
    for (uint32_t v = 0; v < gv; v++) {
        m->xyz[3 * v] = g.xyz[3 * v];
        m->xyz[3 * v + 1] = g.xyz[3 * v + 1];
        m->xyz[3 * v + 2] = 0.0f;
    }
    /* second grid: its vertex 0 is the pinch, the others follow */
    for (uint32_t v = 1; v < gv; v++) {
        m->xyz[3 * (gv - 1 + v)] = g.xyz[3 * v] + 1.0f;
        m->xyz[3 * (gv - 1 + v) + 1] = g.xyz[3 * v + 1] + 1.0f;
        m->xyz[3 * (gv - 1 + v) + 2] = 0.0f;
    }
    memcpy(m->tris, g.tris, sizeof(uint32_t) * 3 * g.ntris);
    for (uint32_t i = 0; i < 3 * g.ntris; i++) {
        uint32_t v = g.tris[i];
        m->tris[3 * g.ntris + i] = v == 0 ? *pinch : gv - 1 + v;
    }
    tmesh_free(&g);
}

static void test_nonmanifold_vertex(void **state)
{
    (void)state;
    tmesh m;
    uint32_t pinch;
    make_bowtie(&m, 16, &pinch);
    rpl_topology t;
    assert_int_equal(rpl_topology_build(&t, NULL, m.tris, m.ntris, m.nverts, NULL), RPL_OK);
    assert_int_equal(t.report.nonmanifold_vertices, 1);
    assert_true(t.vflags[pinch] & RPL_VF_NONMANIFOLD);
    assert_int_equal(t.report.boundary_loops, 2);
    rpl_topology_free(&t);
    for (int i = 0; i < 2; i++) {
        rpl_decimate_params p;
        params(&p, i ? 0.5 : 0.75);
        p.min_vertices = 16;
        p.corner_angle_deg = 60; /* the grids' 90-degree corners are locked */
        rpl_hierarchy h;
        rpl_decimate_stats s;
        build_checked(&h, &m, &p, &s);
        assert_true(h.nlevels >= 3);
        for (uint32_t k = 0; k < h.nlevels; k++)
            assert_true(level_has(&h.levels[k], pinch));
        /* 7 corners (the pinch is one of them) + the pinch */
        assert_int_equal(s.locked_vertices, 7);
        rpl_hierarchy_free(&h);
    }
    tmesh_free(&m);
}

static void test_unreferenced_vertex(void **state)
{
    (void)state;
    tmesh g, m;
    make_grid(&g, 16);
    /* insert an unreferenced vertex at index 100 and one at the end */
    uint32_t at = 100;
    m.nverts = g.nverts + 2;
    m.ntris = g.ntris;
    m.tris = malloc(sizeof(uint32_t) * 3 * m.ntris);
    m.xyz = malloc(sizeof(float) * 3 * m.nverts);
    assert_non_null(m.tris);
    assert_non_null(m.xyz);
    for (uint32_t i = 0; i < 3 * g.ntris; i++)
        m.tris[i] = g.tris[i] < at ? g.tris[i] : g.tris[i] + 1;
    for (uint32_t v = 0, o = 0; v < m.nverts; v++) {
        if (v == at || v == m.nverts - 1) {
            m.xyz[3 * v] = 0.5f;
            m.xyz[3 * v + 1] = 0.5f;
            m.xyz[3 * v + 2] = 1.0f;
            continue;
        }
        memcpy(m.xyz + 3 * v, g.xyz + 3 * o++, 3 * sizeof(float));
    }
    rpl_decimate_params p;
    params(&p, 0.75);
    p.corner_angle_deg = 60; /* the grid's 90-degree corners are locked */
    rpl_hierarchy h;
    rpl_decimate_stats s;
    build_checked(&h, &m, &p, &s);
    assert_true(h.nlevels >= 2);
    assert_int_equal(s.locked_vertices, 6);
    for (uint32_t k = 0; k < h.nlevels; k++) {
        assert_true(level_has(&h.levels[k], at));
        assert_true(level_has(&h.levels[k], m.nverts - 1));
    }
    rpl_hierarchy_free(&h);
    tmesh_free(&g);
    tmesh_free(&m);
}

static uint32_t lcg(uint64_t *s, uint32_t n)
{
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    return (uint32_t)((*s >> 33) % n);
}

/* Damaged grids: random triangles deleted (holes, pinches at vertices, several components),
 * either diagonal per quad, jittered and lifted positions, vertices renumbered at random.
 * Every hierarchy must pass every check. */
static void test_damaged_grids(void **state)
{
    (void)state;
    uint64_t seed = 987654321;
    uint32_t multi = 0;
    for (int trial = 0; trial < 300; trial++) {
        uint32_t n = 4 + trial % 14, nv = (n + 1) * (n + 1);
        tmesh m = {nv, 0, malloc(sizeof(uint32_t) * 6 * n * n), malloc(sizeof(float) * 3 * nv)};
        uint32_t *perm = malloc(sizeof *perm * nv);
        assert_true(m.tris && m.xyz && perm);
        for (uint32_t i = 0; i < nv; i++)
            perm[i] = i;
        for (uint32_t i = nv; i > 1; i--) {
            uint32_t j = lcg(&seed, i), t = perm[i - 1];
            perm[i - 1] = perm[j];
            perm[j] = t;
        }
        uint32_t drop = (uint32_t)(trial % 4);
        for (uint32_t j = 0; j < n; j++)
            for (uint32_t i = 0; i < n; i++) {
                uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, e = c + 1;
                uint32_t q1[6] = {a, b, e, a, e, c}, q2[6] = {a, b, c, b, e, c};
                const uint32_t *q = lcg(&seed, 2) ? q1 : q2;
                for (int k = 0; k < 2; k++) {
                    if (drop && lcg(&seed, 10) < drop)
                        continue;
                    for (int c3 = 0; c3 < 3; c3++)
                        m.tris[3 * m.ntris + c3] = perm[q[3 * k + c3]];
                    m.ntris++;
                }
            }
        float jit = 0.3f * (float)(trial % 3), lift = 0.2f * (float)(trial % 5);
        for (uint32_t j = 0; j <= n; j++)
            for (uint32_t i = 0; i <= n; i++) {
                uint32_t v = perm[j * (n + 1) + i];
                m.xyz[3 * v] = (float)i + jit * ((float)lcg(&seed, 1000) / 1000.0f - 0.5f);
                m.xyz[3 * v + 1] = (float)j + jit * ((float)lcg(&seed, 1000) / 1000.0f - 0.5f);
                m.xyz[3 * v + 2] = lift * ((float)lcg(&seed, 1000) / 1000.0f);
            }
        rpl_decimate_params p;
        params(&p, trial % 2 ? 0.5 : 0.75);
        p.min_vertices = 1 + (uint32_t)trial % 8;
        rpl_hierarchy h;
        build_checked(&h, &m, &p, NULL);
        multi += h.nlevels > 1;
        rpl_hierarchy_free(&h);
        free(perm);
        tmesh_free(&m);
    }
    assert_true(multi > 250);
}

/* Degenerate triangles (by index) are dropped from level 0 and do not disturb the build. */
static void test_degenerate_triangles(void **state)
{
    (void)state;
    tmesh g, m;
    make_grid(&g, 12);
    m.nverts = g.nverts;
    m.ntris = g.ntris + 2;
    m.tris = malloc(sizeof(uint32_t) * 3 * m.ntris);
    m.xyz = g.xyz;
    g.xyz = NULL;
    assert_non_null(m.tris);
    uint32_t deg[6] = {5, 5, 6, 7, 8, 7};
    memcpy(m.tris, deg, 3 * sizeof(uint32_t));
    memcpy(m.tris + 3, g.tris, sizeof(uint32_t) * 3 * g.ntris);
    memcpy(m.tris + 3 + 3 * g.ntris, deg + 3, 3 * sizeof(uint32_t));
    rpl_decimate_params p;
    params(&p, 0.75);
    p.min_vertices = 8;
    rpl_hierarchy h;
    build_checked(&h, &m, &p, NULL);
    assert_int_equal(h.levels[0].ntris, g.ntris);
    rpl_hierarchy_free(&h);
    tmesh_free(&g);
    tmesh_free(&m);
}

/* Stop rules: max_levels, min_vertices; tiny and empty meshes. */
static void test_stop_rules(void **state)
{
    (void)state;
    tmesh m;
    make_grid(&m, 32); /* 1089 vertices */
    rpl_decimate_params p;
    rpl_hierarchy h;
    params(&p, 0.75);
    p.max_levels = 2;
    build_checked(&h, &m, &p, NULL);
    assert_int_equal(h.nlevels, 2);
    assert_int_equal(h.levels[1].nverts, keep_of(0.75, 1089));
    rpl_hierarchy_free(&h);

    params(&p, 0.75);
    p.min_vertices = 300; /* 273 < 300: no level 1 */
    build_checked(&h, &m, &p, NULL);
    assert_int_equal(h.nlevels, 1);
    rpl_hierarchy_free(&h);

    params(&p, 0.75);
    p.min_vertices = 0;
    build_checked(&h, &m, &p, NULL);
    /* the last level still has its four locked corners at least */
    assert_true(h.levels[h.nlevels - 1].nverts >= 4);
    rpl_hierarchy_free(&h);
    tmesh_free(&m);

    /* a single triangle and a tetrahedron cannot be decimated */
    static const uint32_t tri[3] = {0, 1, 2};
    static const float tri_xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    static const uint32_t tet[12] = {0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2};
    static const float tet_xyz[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    params(&p, 0.5);
    p.min_vertices = 1;
    tmesh t1 = {3, 1, malloc(sizeof tri), malloc(sizeof tri_xyz)};
    tmesh t2 = {4, 4, malloc(sizeof tet), malloc(sizeof tet_xyz)};
    assert_true(t1.tris && t1.xyz && t2.tris && t2.xyz);
    memcpy(t1.tris, tri, sizeof tri);
    memcpy(t1.xyz, tri_xyz, sizeof tri_xyz);
    memcpy(t2.tris, tet, sizeof tet);
    memcpy(t2.xyz, tet_xyz, sizeof tet_xyz);
    build_checked(&h, &t1, &p, NULL);
    assert_int_equal(h.nlevels, 1);
    rpl_hierarchy_free(&h);
    build_checked(&h, &t2, &p, NULL);
    assert_int_equal(h.nlevels, 1);
    rpl_hierarchy_free(&h);
    tmesh_free(&t1);
    tmesh_free(&t2);

    /* no vertices at all; vertices but no triangles */
    tmesh e = {0, 0, NULL, NULL};
    build_checked(&h, &e, &p, NULL);
    assert_int_equal(h.nlevels, 1);
    rpl_hierarchy_free(&h);
    tmesh pts = {5, 0, NULL, malloc(sizeof(float) * 15)};
    assert_non_null(pts.xyz);
    memset(pts.xyz, 0, sizeof(float) * 15);
    build_checked(&h, &pts, &p, NULL);
    assert_int_equal(h.nlevels, 1);
    rpl_hierarchy_free(&h);
    tmesh_free(&pts);
}

static void test_decimate_errors(void **state)
{
    (void)state;
    tmesh m;
    make_grid(&m, 4);
    rpl_decimate_params p;
    rpl_decimate_default_params(&p);
    rpl_hierarchy h;
    rpl_diag d;
    assert_int_equal(rpl_decimate(NULL, m.tris, m.ntris, m.nverts, m.xyz, &p, NULL, &d),
                     RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_decimate(&h, m.tris, m.ntris, m.nverts, m.xyz, NULL, NULL, &d),
                     RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_decimate(&h, NULL, m.ntris, m.nverts, m.xyz, &p, NULL, &d),
                     RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_decimate(&h, m.tris, m.ntris, m.nverts, NULL, &p, NULL, &d),
                     RPL_ERR_INVALID_ARG);
    double bad_f[4] = {0.0, 1.0, -0.5, NAN};
    for (int i = 0; i < 4; i++) {
        rpl_decimate_params q = p;
        q.remove_fraction = bad_f[i];
        assert_int_equal(rpl_decimate(&h, m.tris, m.ntris, m.nverts, m.xyz, &q, NULL, &d),
                         RPL_ERR_INVALID_ARG);
        assert_int_equal(h.nlevels, 0);
    }
    rpl_decimate_params q = p;
    q.vertex_weight = -1;
    assert_int_equal(rpl_decimate(&h, m.tris, m.ntris, m.nverts, m.xyz, &q, NULL, &d),
                     RPL_ERR_INVALID_ARG);
    q = p;
    q.max_levels = 0;
    assert_int_equal(rpl_decimate(&h, m.tris, m.ntris, m.nverts, m.xyz, &q, NULL, &d),
                     RPL_ERR_INVALID_ARG);
    m.tris[7] = m.nverts;
    assert_int_equal(rpl_decimate(&h, m.tris, m.ntris, m.nverts, m.xyz, &p, NULL, &d),
                     RPL_ERR_RANGE);
    assert_true(test_diag_has(&d, "triangle 2"));
    m.tris[7] = 0;
    m.xyz[3 * 6 + 1] = NAN;
    assert_int_equal(rpl_decimate(&h, m.tris, m.ntris, m.nverts, m.xyz, &p, NULL, &d),
                     RPL_ERR_NONFINITE);
    assert_true(test_diag_has(&d, "vertex 6"));
    assert_int_equal(d.vertex, 6);
    tmesh_free(&m);
}

/* ---- the compact form on hostile input --------------------------------------------------- */

/* A small hierarchy with three levels (81 -> 21 -> 6) and its compact form. */
static void small_hierarchy(tmesh *m, rpl_hierarchy *h, uint8_t **buf, size_t *size)
{
    make_grid(m, 8);
    rpl_decimate_params p;
    params(&p, 0.75);
    p.min_vertices = 4;
    build_checked(h, m, &p, NULL);
    assert_int_equal(h->nlevels, 3);
    assert_int_equal(h->levels[1].nverts, 21);
    assert_int_equal(h->levels[2].nverts, 6);
    assert_int_equal(rpl_hierarchy_serialize(h, buf, size), RPL_OK);
    assert_int_equal(*size, 4 + (4 + 4 * 81) + (4 + 4 * 21));
}

static void put32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

static uint32_t get32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* Deserialises a copy of buf (exact-size allocation, so ASan sees any over-read) and expects
 * code plus every needle in the message. */
static void expect_deser(const tmesh *m, const uint8_t *buf, size_t size, int code,
                         const char *n1, const char *n2)
{
    uint8_t *copy = malloc(size ? size : 1);
    assert_non_null(copy);
    if (size)
        memcpy(copy, buf, size);
    rpl_hierarchy h;
    rpl_diag d;
    rpl_diag_clear(&d);
    int st = rpl_hierarchy_deserialize(&h, NULL, copy, size, m->tris, m->ntris, m->nverts, &d);
    free(copy);
    if (st != code)
        fail_msg("size %zu: expected %d, got %d (%s)", size, code, st, d.message);
    if (code == RPL_OK) {
        assert_int_equal(rpl_hierarchy_validate(&h, NULL), RPL_OK);
        rpl_hierarchy_free(&h);
        return;
    }
    assert_int_equal(h.nlevels, 0);
    assert_null(h.levels);
    {
        assert_int_equal(d.code, code);
        if (n1 && !test_diag_has(&d, n1))
            fail_msg("message \"%s\" lacks \"%s\"", d.message, n1);
        if (n2 && !test_diag_has(&d, n2))
            fail_msg("message \"%s\" lacks \"%s\"", d.message, n2);
    }
}

static void test_deserialize_truncated(void **state)
{
    (void)state;
    tmesh m;
    rpl_hierarchy h;
    uint8_t *buf;
    size_t size;
    small_hierarchy(&m, &h, &buf, &size);
    for (size_t n = 0; n < size; n++)
        expect_deser(&m, buf, n, RPL_ERR_TRUNCATED, "truncated", "byte ");
    /* and one byte too many */
    uint8_t *longer = malloc(size + 1);
    assert_non_null(longer);
    memcpy(longer, buf, size);
    longer[size] = 0;
    expect_deser(&m, longer, size + 1, RPL_ERR_FORMAT, "trailing", "byte 420");
    free(longer);
    free(buf);
    rpl_hierarchy_free(&h);
    tmesh_free(&m);
}

static void test_deserialize_bad(void **state)
{
    (void)state;
    tmesh m;
    rpl_hierarchy h;
    uint8_t *buf;
    size_t size;
    small_hierarchy(&m, &h, &buf, &size);
    uint8_t *b = malloc(size);
    assert_non_null(b);
    const size_t step1 = 8, step2 = 4 + 4 + 4 * 81 + 4; /* first parent word of each step */

    /* a parent out of range: level 0 vertex 3 points at cluster 21 of 21 */
    memcpy(b, buf, size);
    put32(b + step1 + 12, (get32(b + step1 + 12) & 0x80000000u) | 21);
    expect_deser(&m, b, size, RPL_ERR_FORMAT, "level 0 vertex 3", "byte 20");

    /* a second representative: the last level-1 vertex whose cluster's representative
     * comes before it, marked as one too */
    memcpy(b, buf, size);
    {
        uint32_t x = 21;
        while (x-- > 0 && h.levels[2].rep[h.levels[1].parent[x]] >= x)
            ;
        assert_true(x < 21);
        uint32_t L = h.levels[1].parent[x];
        put32(b + step2 + 4 * x, L | 0x80000000u);
        char want[64];
        snprintf(want, sizeof want, "level 1 vertex %u", x);
        expect_deser(&m, b, size, RPL_ERR_FORMAT, want, "second representative");
    }

    /* a cluster without representative: the last cluster's rep bit cleared */
    memcpy(b, buf, size);
    {
        uint32_t r = h.levels[2].rep[5];
        put32(b + step2 + 4 * r, 5);
        expect_deser(&m, b, size, RPL_ERR_FORMAT, "no representative", "level 1 vertex");
    }

    /* a representative out of canonical order: swap the labels of clusters 0 and 1 */
    memcpy(b, buf, size);
    for (uint32_t x = 0; x < 21; x++) {
        uint32_t w = get32(b + step2 + 4 * x), L = w & 0x7FFFFFFFu;
        if (L < 2)
            put32(b + step2 + 4 * x, (w & 0x80000000u) | (1 - L));
    }
    expect_deser(&m, b, size, RPL_ERR_FORMAT, "canonical", "level 1 vertex");

    /* level sizes that do not decrease; zero; nlevels 0 */
    memcpy(b, buf, size);
    put32(b + 4, 81);
    expect_deser(&m, b, size, RPL_ERR_FORMAT, "byte 4", "level 1 has 81 vertices");
    memcpy(b, buf, size);
    put32(b + 4, 0);
    expect_deser(&m, b, size, RPL_ERR_FORMAT, "byte 4", "level 1 has 0 vertices");
    memcpy(b, buf, size);
    put32(b, 0);
    expect_deser(&m, b, size, RPL_ERR_FORMAT, "byte 0", "level count 0");
    /* a level count the size cannot hold: truncated, before any allocation */
    memcpy(b, buf, size);
    put32(b, 0xFFFFFFFFu);
    expect_deser(&m, b, size, RPL_ERR_TRUNCATED, "levels announced", NULL);
    /* a declared size with clusters missing: 20 declared, labels < 20 but 21 reps */
    memcpy(b, buf, size);
    put32(b + 4, 20);
    expect_deser(&m, b, size, RPL_ERR_FORMAT, "level 0 vertex", "out of range");

    /* one level only is valid: the input alone */
    uint8_t one[4];
    put32(one, 1);
    expect_deser(&m, one, 4, RPL_OK, NULL, NULL);

    /* garbage: seeded pseudo-random buffers and bit flips of the valid one must fail
     * cleanly (or, for a flip, give a hierarchy that validates structurally) */
    uint64_t seed = 0x9E3779B97F4A7C15ull;
    for (int trial = 0; trial < 300; trial++) {
        size_t n = (size_t)(trial * 7 % (int)(size + 16));
        for (size_t i = 0; i < n; i++) {
            seed = seed * 6364136223846793005ull + 1442695040888963407ull;
            b[i % size] = (uint8_t)(seed >> 56);
        }
        if (n >= 4 && trial % 2)
            put32(b, 2 + trial % 3); /* plausible level counts reach the parent checks */
        rpl_hierarchy g;
        rpl_diag d;
        size_t len = n < size ? n : size;
        uint8_t *copy = malloc(len ? len : 1);
        assert_non_null(copy);
        memcpy(copy, b, len);
        int st = rpl_hierarchy_deserialize(&g, NULL, copy, len, m.tris, m.ntris, m.nverts, &d);
        free(copy);
        assert_true(st == RPL_ERR_FORMAT || st == RPL_ERR_TRUNCATED);
        assert_int_equal(g.nlevels, 0);
    }
    for (size_t bit = 0; bit < 8 * size; bit += 13) {
        memcpy(b, buf, size);
        b[bit / 8] ^= (uint8_t)(1u << (bit % 8));
        rpl_hierarchy g;
        rpl_diag d;
        int st = rpl_hierarchy_deserialize(&g, NULL, b, size, m.tris, m.ntris, m.nverts, &d);
        if (st == RPL_OK) {
            /* a flip that kept the form canonical gives another clustering: structurally
             * sound, perhaps not topologically */
            assert_true(g.nlevels == h.nlevels);
            rpl_hierarchy_free(&g);
        } else {
            assert_true(st == RPL_ERR_FORMAT || st == RPL_ERR_TRUNCATED);
        }
    }
    free(b);
    free(buf);
    rpl_hierarchy_free(&h);
    tmesh_free(&m);
}

/* ---- from_parents and validate ----------------------------------------------------------- */

static void test_from_parents(void **state)
{
    (void)state;
    tmesh m;
    rpl_hierarchy h;
    uint8_t *buf;
    size_t size;
    small_hierarchy(&m, &h, &buf, &size);
    free(buf);
    uint32_t nl = h.nlevels;
    uint32_t *lab[2];
    uint8_t *rep[2];
    for (uint32_t k = 1; k < nl; k++) {
        const rpl_level *f = &h.levels[k - 1];
        uint32_t nc = h.levels[k].nverts;
        lab[k - 1] = malloc(sizeof(uint32_t) * f->nverts);
        rep[k - 1] = malloc(f->nverts);
        assert_true(lab[k - 1] && rep[k - 1]);
        /* any labelling < nverts works: reversed and shifted */
        for (uint32_t x = 0; x < f->nverts; x++) {
            lab[k - 1][x] = (nc - 1 - f->parent[x]) + (f->nverts - nc);
            rep[k - 1][x] = (uint8_t)(rpl_hierarchy_is_even(&h, k, x) ? 1 : 0);
        }
    }
    rpl_hierarchy g;
    rpl_diag d;
    const uint32_t *const cl[2] = {lab[0], lab[1]};
    const uint8_t *const cr[2] = {rep[0], rep[1]};
    assert_int_equal(rpl_hierarchy_from_parents(&g, NULL, m.tris, m.ntris, m.nverts, nl, cl, cr, &d),
                     RPL_OK);
    assert_true(rpl_hierarchy_equal(&h, &g));
    rpl_hierarchy_free(&g);

    /* a label out of range */
    uint32_t save = lab[0][7];
    lab[0][7] = 81;
    assert_int_equal(rpl_hierarchy_from_parents(&g, NULL, m.tris, m.ntris, m.nverts, nl, cl, cr, &d),
                     RPL_ERR_FORMAT);
    assert_true(test_diag_has(&d, "level 0 vertex 7"));
    assert_int_equal(d.vertex, 7);
    assert_int_equal(g.nlevels, 0);
    lab[0][7] = save;
    /* two representatives, then none */
    uint32_t odd = 0;
    while (rep[0][odd])
        odd++;
    rep[0][odd] = 1;
    assert_int_equal(rpl_hierarchy_from_parents(&g, NULL, m.tris, m.ntris, m.nverts, nl, cl, cr, &d),
                     RPL_ERR_FORMAT);
    assert_true(test_diag_has(&d, "second representative"));
    rep[0][odd] = 0;
    uint32_t r = h.levels[1].rep[0];
    rep[0][r] = 0;
    assert_int_equal(rpl_hierarchy_from_parents(&g, NULL, m.tris, m.ntris, m.nverts, nl, cl, cr, &d),
                     RPL_ERR_FORMAT);
    assert_true(test_diag_has(&d, "no representative"));
    rep[0][r] = 1;
    for (int k = 0; k < 2; k++) {
        free(lab[k]);
        free(rep[k]);
    }
    rpl_hierarchy_free(&h);
    tmesh_free(&m);
}

/* A deep copy through the compact form. */
static void copy_hierarchy(const rpl_hierarchy *h, const tmesh *m, rpl_hierarchy *g)
{
    uint8_t *buf;
    size_t size;
    assert_int_equal(rpl_hierarchy_serialize(h, &buf, &size), RPL_OK);
    assert_int_equal(rpl_hierarchy_deserialize(g, NULL, buf, size, m->tris, m->ntris, m->nverts, NULL),
                     RPL_OK);
    free(buf);
}

static void expect_invalid(rpl_hierarchy *g, const char *needle)
{
    rpl_diag d;
    rpl_diag_clear(&d);
    assert_int_equal(rpl_hierarchy_validate(g, &d), RPL_ERR_FORMAT);
    if (!test_diag_has(&d, needle))
        fail_msg("message \"%s\" lacks \"%s\"", d.message, needle);
    rpl_hierarchy_free(g);
}

static void test_validate(void **state)
{
    (void)state;
    tmesh m;
    rpl_hierarchy h, g;
    uint8_t *buf;
    size_t size;
    small_hierarchy(&m, &h, &buf, &size);
    free(buf);

    copy_hierarchy(&h, &m, &g);
    uint32_t t = g.levels[1].vid[3];
    g.levels[1].vid[3] = g.levels[1].vid[4];
    g.levels[1].vid[4] = t;
    expect_invalid(&g, "level 1 vertex 4");

    copy_hierarchy(&h, &m, &g);
    uint32_t *tr = g.levels[1].tris;
    t = tr[0];
    tr[0] = tr[1];
    tr[1] = tr[2];
    tr[2] = t; /* same triangle, rotated: not the derived one */
    expect_invalid(&g, "level 1 triangle 0");

    copy_hierarchy(&h, &m, &g);
    g.levels[2].rep[1] = g.levels[2].rep[0];
    expect_invalid(&g, "level 2 vertex 1");

    copy_hierarchy(&h, &m, &g);
    g.levels[1].parent[0] = 6;
    expect_invalid(&g, "parent 6 out of range");

    /* a clustering that is consistent but pinches the surface: two far-apart interior
     * vertices of the grid merged, everything else kept */
    uint32_t n = m.nverts, *lab = malloc(sizeof *lab * n);
    uint8_t *rep = malloc(n);
    assert_true(lab && rep);
    uint32_t a = 10, b = 70; /* (1, 1) and (7, 7) */
    for (uint32_t x = 0, c = 0; x < n; x++) {
        rep[x] = x != b;
        lab[x] = x == b ? lab[a] : c++;
    }
    const uint32_t *const cl[1] = {lab};
    const uint8_t *const cr[1] = {rep};
    assert_int_equal(rpl_hierarchy_from_parents(&g, NULL, m.tris, m.ntris, n, 2, cl, cr, NULL), RPL_OK);
    expect_invalid(&g, "level 1");
    free(lab);
    free(rep);

    assert_int_equal(rpl_hierarchy_validate(&h, NULL), RPL_OK);
    rpl_hierarchy empty;
    memset(&empty, 0, sizeof empty);
    assert_int_equal(rpl_hierarchy_validate(&empty, NULL), RPL_ERR_FORMAT);
    assert_false(rpl_hierarchy_equal(&h, &empty));
    rpl_hierarchy_free(&h);
    tmesh_free(&m);
}

/* ---- the shared sequences ---------------------------------------------------------------- */

static const char *const SEQUENCES[] = {"chicken-crossing", "cloth-drape", "cloth-flag",
                                        "dance",            "elastic-cow", "horse-gallop",
                                        "walking-cat"};

/* The connectivity and frame 0 of a shared sequence; 0 when it is absent. */
static int load_sequence(const char *root, const char *name, tmesh *m)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/%s/anim.pc2", root, name);
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    fclose(f);
    rpl_reader *r;
    rpl_diag d;
    if (rpl_reader_open(&r, path, NULL, &d))
        fail_msg("%s", d.message);
    const rpl_mesh *mesh = rpl_reader_mesh(r);
    m->nverts = mesh->nverts;
    m->ntris = mesh->ntris;
    m->tris = malloc(sizeof(uint32_t) * 3 * (m->ntris ? m->ntris : 1));
    m->xyz = malloc(sizeof(float) * 3 * (m->nverts ? m->nverts : 1));
    assert_true(m->tris && m->xyz);
    memcpy(m->tris, mesh->tris, sizeof(uint32_t) * 3 * m->ntris);
    if (rpl_reader_read_frame(r, m->xyz, &d))
        fail_msg("%s", d.message);
    rpl_reader_close(&r);
    return 1;
}

static void test_shared_sequences(void **state)
{
    (void)state;
    const char *root = test_shared_data();
    if (!root)
        skip();
    int found = 0;
    for (size_t i = 0; i < sizeof SEQUENCES / sizeof *SEQUENCES; i++) {
        tmesh m;
        if (!load_sequence(root, SEQUENCES[i], &m))
            continue;
        found++;
        for (int j = 0; j < 2; j++) {
            rpl_decimate_params p;
            params(&p, j ? 0.5 : 0.75);
            rpl_hierarchy h;
            build_checked(&h, &m, &p, NULL);
            assert_true(h.nlevels >= 3);
            print_message("# %s f=%.2f:", SEQUENCES[i], p.remove_fraction);
            for (uint32_t k = 0; k < h.nlevels; k++)
                print_message(" %u", h.levels[k].nverts);
            print_message("\n");
            rpl_hierarchy_free(&h);
        }
        tmesh_free(&m);
    }
    if (!found)
        skip();
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_grid_075),
        cmocka_unit_test(test_grid_050),
        cmocka_unit_test(test_sphere),
        cmocka_unit_test(test_large_sphere),
        cmocka_unit_test(test_two_components),
        cmocka_unit_test(test_many_pieces),
        cmocka_unit_test(test_nonmanifold_vertex),
        cmocka_unit_test(test_unreferenced_vertex),
        cmocka_unit_test(test_damaged_grids),
        cmocka_unit_test(test_degenerate_triangles),
        cmocka_unit_test(test_stop_rules),
        cmocka_unit_test(test_decimate_errors),
        cmocka_unit_test(test_deserialize_truncated),
        cmocka_unit_test(test_deserialize_bad),
        cmocka_unit_test(test_from_parents),
        cmocka_unit_test(test_validate),
        cmocka_unit_test(test_shared_sequences),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
