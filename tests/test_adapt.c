/* Hierarchy adaptation (src/encode/adapt.h): after any sequence of improve calls every
 * level of the adapted hierarchy passes rpl_hierarchy_validate (2-manifold, the input's
 * Euler characteristic, boundary loops, components, non-manifold and unreferenced vertices)
 * and keeps the locked vertices even; the safety net never fires; on a morph with strong
 * tangential stretch the adapted hierarchy's error falls far below the static one's, and
 * teleportation lowers it further (both by measured factors, asserted with margin); the
 * same inputs give the same hierarchies. The
 * sequences are synthetic (built here): an open grid sheared along itself, a closed sphere
 * morphing into an elongated bumpy shape, a torus, and a bowtie (two grids sharing a
 * vertex, a non-manifold vertex). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/hierarchy.h"
#include "common/topology.h"
#include "encode/adapt.h"
#include "encode/decimate.h"

#define PI 3.14159265358979323846
/* Last-frame error of the adapted over the static hierarchy on the morph: measured 0.545
 * with swaps and representative changes alone (a fresh decimation of the last frame
 * reaches 0.38), asserted with margin; teleportation then about halves it (measured
 * 0.293 / 0.545 = 0.54), asserted as below TELEPORT_RATIO times the swaps-only error. */
#define MORPH_RATIO 0.75
#define TELEPORT_RATIO 0.75

/* A connectivity with nframes frames, owned. */
typedef struct seq {
    uint32_t nverts, ntris, nframes;
    uint32_t *tris;
    float *xyz; /* nframes * 3 * nverts */
} seq;

static void seq_alloc(seq *s, uint32_t nv, uint32_t nt, uint32_t nf)
{
    s->nverts = nv;
    s->ntris = nt;
    s->nframes = nf;
    s->tris = malloc(sizeof(uint32_t) * 3 * nt);
    s->xyz = malloc(sizeof(float) * 3 * (size_t)nv * nf);
    assert_non_null(s->tris);
    assert_non_null(s->xyz);
}

static void seq_free(seq *s)
{
    free(s->tris);
    free(s->xyz);
    memset(s, 0, sizeof *s);
}

static float *frame(const seq *s, uint32_t f)
{
    return s->xyz + 3 * (size_t)s->nverts * f;
}

/* Quads of an (nu+1) x (nv+1) vertex grid split into triangles; with wrap_u / wrap_v the
 * grid closes in that direction (vertex count nu or nu+1 per row accordingly). */
static uint32_t grid_tris(uint32_t *t, uint32_t nu, uint32_t nv, int wrap_u, int wrap_v)
{
    uint32_t ru = wrap_u ? nu : nu + 1, n = 0;
    for (uint32_t j = 0; j < nv; j++)
        for (uint32_t i = 0; i < nu; i++) {
            uint32_t i1 = wrap_u ? (i + 1) % nu : i + 1;
            uint32_t j1 = wrap_v ? (j + 1) % nv : j + 1;
            uint32_t a = j * ru + i, b = j * ru + i1, c = j1 * ru + i1, d = j1 * ru + i;
            uint32_t *q = t + 6 * (size_t)n++;
            q[0] = a, q[1] = b, q[2] = c;
            q[3] = a, q[4] = c, q[5] = d;
        }
    return n * 2;
}

/* An open grid of n x n quads on [0,1]^2; over the frames its interior slides along
 * itself (a strong tangential shear and stretch) and a bump rises. */
static void make_grid_seq(seq *s, uint32_t n, uint32_t nf)
{
    uint32_t nv = (n + 1) * (n + 1);
    seq_alloc(s, nv, 2 * n * n, nf);
    grid_tris(s->tris, n, n, 0, 0);
    for (uint32_t f = 0; f < nf; f++) {
        double t = nf > 1 ? (double)f / (nf - 1) : 0.0;
        float *x = frame(s, f);
        for (uint32_t j = 0; j <= n; j++)
            for (uint32_t i = 0; i <= n; i++) {
                double u = (double)i / n, v = (double)j / n;
                double uu = u + 0.35 * t * sin(PI * u) * sin(PI * v);
                double vv = v + 0.2 * t * sin(2 * PI * u) * sin(PI * v);
                double r2 = (uu - 0.7) * (uu - 0.7) + (vv - 0.5) * (vv - 0.5);
                double z = 0.3 * t * exp(-20.0 * r2);
                float *p = x + 3 * (size_t)(j * (n + 1) + i);
                p[0] = (float)uu, p[1] = (float)vv, p[2] = (float)z;
            }
    }
}

/* A closed UV sphere (nlat bands, nlon segments, two poles) morphing into an elongated,
 * bumpy shape whose vertices crowd towards one end (strong tangential stretch). */
static void make_morph_seq(seq *s, uint32_t nlat, uint32_t nlon, uint32_t nf)
{
    uint32_t nv = 2 + (nlat - 1) * nlon, nt = 2 * nlon * (nlat - 1);
    seq_alloc(s, nv, nt, nf);
    uint32_t *t = s->tris, k = 0, top = nv - 2, bot = nv - 1;
    for (uint32_t i = 0; i < nlon; i++) {
        uint32_t i1 = (i + 1) % nlon;
        t[k++] = top, t[k++] = i, t[k++] = i1;
        uint32_t b = (nlat - 2) * nlon;
        t[k++] = bot, t[k++] = b + i1, t[k++] = b + i;
    }
    for (uint32_t j = 0; j + 2 < nlat; j++)
        for (uint32_t i = 0; i < nlon; i++) {
            uint32_t i1 = (i + 1) % nlon;
            uint32_t a = j * nlon + i, b = j * nlon + i1, c = (j + 1) * nlon + i1,
                     d = (j + 1) * nlon + i;
            t[k++] = a, t[k++] = d, t[k++] = c;
            t[k++] = a, t[k++] = c, t[k++] = b;
        }
    assert_int_equal(k, 3 * nt);
    for (uint32_t f = 0; f < nf; f++) {
        double tt = nf > 1 ? (double)f / (nf - 1) : 0.0;
        float *x = frame(s, f);
        for (uint32_t v = 0; v < nv; v++) {
            double th, ph;
            if (v == top)
                th = 0.0, ph = 0.0;
            else if (v == bot)
                th = PI, ph = 0.0;
            else
                th = PI * (double)(v / nlon + 1) / nlat, ph = 2 * PI * (double)(v % nlon) / nlon;
            /* crowd the parameter towards the top pole, elongate, add bumps */
            double th2 = PI * pow(th / PI, 1.0 + 1.5 * tt);
            double ph2 = ph + 0.6 * tt * sin(th2) * sin(2.0 * ph);
            double r = 1.0 + 0.25 * tt * sin(5.0 * th2) * cos(3.0 * ph2);
            float *p = x + 3 * (size_t)v;
            p[0] = (float)(r * sin(th2) * cos(ph2));
            p[1] = (float)(r * sin(th2) * sin(ph2));
            p[2] = (float)((1.0 + 1.5 * tt) * r * cos(th2));
        }
    }
}

/* A torus (genus 1) of nu x nv quads that twists and squeezes along its ring. */
static void make_torus_seq(seq *s, uint32_t nu, uint32_t nv, uint32_t nf)
{
    seq_alloc(s, nu * nv, 2 * nu * nv, nf);
    grid_tris(s->tris, nu, nv, 1, 1);
    for (uint32_t f = 0; f < nf; f++) {
        double t = nf > 1 ? (double)f / (nf - 1) : 0.0;
        float *x = frame(s, f);
        for (uint32_t j = 0; j < nv; j++)
            for (uint32_t i = 0; i < nu; i++) {
                double u = 2 * PI * i / nu, v = 2 * PI * j / nv;
                double u2 = u + 0.5 * t * sin(u), v2 = v + 0.8 * t * sin(u + v);
                double R = 2.0, r = 0.6 * (1.0 + 0.4 * t * cos(2 * u2));
                float *p = x + 3 * (size_t)(j * nu + i);
                p[0] = (float)((R + r * cos(v2)) * cos(u2));
                p[1] = (float)((R + r * cos(v2)) * sin(u2));
                p[2] = (float)(r * sin(v2));
            }
    }
}

/* Two grids of n x n quads sharing one corner vertex (a bowtie: one non-manifold vertex),
 * both shearing. */
static void make_bowtie_seq(seq *s, uint32_t n, uint32_t nf)
{
    seq g;
    make_grid_seq(&g, n, nf);
    uint32_t gv = g.nverts, pinch = gv - 1;
    seq_alloc(s, 2 * gv - 1, 2 * g.ntris, nf);
    memcpy(s->tris, g.tris, sizeof(uint32_t) * 3 * g.ntris);
    for (uint32_t i = 0; i < 3 * g.ntris; i++) {
        uint32_t v = g.tris[i];
        s->tris[3 * g.ntris + i] = v == 0 ? pinch : gv - 1 + v;
    }
    for (uint32_t f = 0; f < nf; f++) {
        float *x = frame(s, f), *y = frame(&g, f);
        memcpy(x, y, sizeof(float) * 3 * gv);
        for (uint32_t v = 1; v < gv; v++) {
            x[3 * (gv - 1 + v)] = y[3 * v] + 1.0f;
            x[3 * (gv - 1 + v) + 1] = y[3 * v + 1] + 1.0f;
            x[3 * (gv - 1 + v) + 2] = -y[3 * v + 2];
        }
    }
    seq_free(&g);
}

/* The sheared grid with one extra vertex that no triangle uses (it must stay on every
 * level). */
static void make_unref_seq(seq *s, uint32_t n, uint32_t nf)
{
    seq g;
    make_grid_seq(&g, n, nf);
    seq_alloc(s, g.nverts + 1, g.ntris, nf);
    memcpy(s->tris, g.tris, sizeof(uint32_t) * 3 * g.ntris);
    for (uint32_t f = 0; f < nf; f++) {
        memcpy(frame(s, f), frame(&g, f), sizeof(float) * 3 * g.nverts);
        float *x = frame(s, f) + 3 * (size_t)g.nverts;
        x[0] = 0.5f, x[1] = 0.5f, x[2] = 2.0f + 0.1f * (float)f;
    }
    seq_free(&g);
}

/* Decimates frame 0, runs the adapter over every frame and checks each result. Returns
 * the final hierarchy in *out (owned by the caller), errors of the static and the adapted
 * hierarchy on the last frame, and the stats. teleport, pinch, split_pinched: the
 * rpl_adapt_params switches teleport, neighbour_pinch, split_pinched. */
static void run_seq(const seq *s, int teleport, int pinch, int split_pinched,
                    rpl_hierarchy *out, double *err_static, double *err_adapted,
                    rpl_adapt_stats *st)
{
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    dp.min_vertices = 16;
    rpl_hierarchy h;
    rpl_diag d;
    assert_int_equal(rpl_decimate(&h, s->tris, s->ntris, s->nverts, frame(s, 0), &dp, NULL, &d),
                     RPL_OK);
    assert_true(h.nlevels >= 3);
    rpl_adapt_params ap;
    rpl_adapt_default_params(&ap);
    ap.teleport = teleport;
    ap.neighbour_pinch = pinch;
    ap.split_pinched = split_pinched;
    rpl_adapter *a = NULL;
    assert_int_equal(rpl_adapter_create(&a, &h, s->tris, s->ntris, s->nverts, frame(s, 0), &dp,
                                        &ap, &d),
                     RPL_OK);
    /* the locked vertices of the build: still even on every level at every frame */
    rpl_topology t0;
    assert_int_equal(rpl_topology_build(&t0, NULL, h.levels[0].tris, h.levels[0].ntris, s->nverts,
                                        NULL),
                     RPL_OK);
    double *P = malloc(sizeof(double) * 3 * s->nverts);
    uint8_t *lock = malloc(s->nverts);
    assert_non_null(P);
    assert_non_null(lock);
    rpl_decimate_center(frame(s, 0), s->nverts, P);
    rpl_decimate_locks(&t0, P, &dp, lock);
    memset(st, 0, sizeof *st);
    rpl_hierarchy g;
    memset(&g, 0, sizeof g);
    for (uint32_t f = 0; f < s->nframes; f++) {
        double eb = st->error_before, ea = st->error_after;
        assert_int_equal(rpl_adapter_improve(a, frame(s, f), st), RPL_OK);
        /* every operation lowers the error: so does every call */
        eb = st->error_before - eb;
        ea = st->error_after - ea;
        assert_true(ea <= eb * (1.0 + 1e-12));
        rpl_hierarchy_free(&g);
        assert_int_equal(rpl_adapter_get(a, &g, &d), RPL_OK);
        assert_int_equal(rpl_hierarchy_validate(&g, &d), RPL_OK);
        assert_int_equal(g.nlevels, h.nlevels);
        for (uint32_t k = 0; k < g.nlevels; k++) {
            assert_int_equal(g.levels[k].nverts, h.levels[k].nverts);
            rpl_topology t;
            assert_int_equal(rpl_topology_build(&t, NULL, g.levels[k].tris, g.levels[k].ntris,
                                                g.levels[k].nverts, NULL),
                             RPL_OK);
            assert_int_equal(t.report.euler, t0.report.euler);
            assert_int_equal(t.report.boundary_loops, t0.report.boundary_loops);
            assert_int_equal(t.report.components, t0.report.components);
            assert_int_equal(t.report.nonmanifold_vertices, t0.report.nonmanifold_vertices);
            rpl_topology_free(&t);
        }
        /* locked vertices stay on the coarsest level */
        const rpl_level *top = &g.levels[g.nlevels - 1];
        uint32_t nlocked = 0, found = 0;
        for (uint32_t v = 0; v < s->nverts; v++)
            nlocked += (lock[v] & RPL_LOCK_KEEP) != 0;
        for (uint32_t x = 0; x < top->nverts; x++)
            found += (lock[top->vid[x]] & RPL_LOCK_KEEP) != 0;
        assert_int_equal(found, nlocked);
    }
    assert_int_equal(st->reverted, 0);
    const float *last = frame(s, s->nframes - 1);
    assert_int_equal(rpl_adapter_error(a, &h, last, err_static), RPL_OK);
    assert_int_equal(rpl_adapter_error(a, &g, last, err_adapted), RPL_OK);
    {
        rpl_hierarchy fr;
        double ef;
        assert_int_equal(rpl_decimate(&fr, s->tris, s->ntris, s->nverts, last, &dp, NULL, &d),
                         RPL_OK);
        assert_int_equal(rpl_adapter_error(a, &fr, last, &ef), RPL_OK);
        printf("# fresh decimation of the last frame: %.6g (levels %u vs %u)\n", ef,
               fr.nlevels, h.nlevels);
        rpl_hierarchy_free(&fr);
    }
    *out = g;
    rpl_adapter_free(a);
    rpl_topology_free(&t0);
    rpl_hierarchy_free(&h);
    free(P);
    free(lock);
}

static void report(const char *name, const rpl_adapt_stats *st, double es, double ea)
{
    printf("# %s: swaps %llu, rep changes %llu, teleports %llu, rejected %llu, reverted "
           "%llu; last-frame error static %.6g adapted %.6g (ratio %.3f)\n",
           name, (unsigned long long)st->swaps, (unsigned long long)st->rep_changes,
           (unsigned long long)st->teleports, (unsigned long long)st->rejected,
           (unsigned long long)st->reverted, es, ea, es > 0 ? ea / es : 0.0);
}

static void check_valid(seq *s, const char *name)
{
    /* teleports off, on, on without the neighbour pinch rule, on splitting pinched
     * clusters only */
    for (int tp = 0; tp < 4; tp++) {
        rpl_hierarchy g;
        double es, ea;
        rpl_adapt_stats st;
        run_seq(s, tp > 0, tp != 2, tp == 3, &g, &es, &ea, &st);
        report(name, &st, es, ea);
        assert_true(st.swaps > 0);
        assert_true(ea <= es);
        rpl_hierarchy_free(&g);
    }
}

static void test_grid_valid(void **state)
{
    (void)state;
    seq s;
    make_grid_seq(&s, 24, 8);
    check_valid(&s, "grid");
    seq_free(&s);
}

static void test_sphere_valid(void **state)
{
    (void)state;
    seq s;
    make_morph_seq(&s, 20, 28, 8);
    check_valid(&s, "sphere");
    seq_free(&s);
}

static void test_torus_valid(void **state)
{
    (void)state;
    seq s;
    make_torus_seq(&s, 32, 16, 8);
    check_valid(&s, "torus");
    seq_free(&s);
}

static void test_bowtie_valid(void **state)
{
    (void)state;
    seq s;
    make_bowtie_seq(&s, 14, 6);
    check_valid(&s, "bowtie");
    seq_free(&s);
}

static void test_unreferenced_valid(void **state)
{
    (void)state;
    seq s;
    make_unref_seq(&s, 20, 6);
    check_valid(&s, "grid + unreferenced vertex");
    seq_free(&s);
}

/* The morph: the adapted hierarchy's last-frame error far below the static one's. */
static void test_morph_error(void **state)
{
    (void)state;
    seq s;
    make_morph_seq(&s, 24, 32, 12);
    rpl_hierarchy g0, g1;
    double es0, ea0, es1, ea1;
    rpl_adapt_stats st0, st1;
    run_seq(&s, 0, 1, 0, &g0, &es0, &ea0, &st0);
    report("morph, no teleport", &st0, es0, ea0);
    run_seq(&s, 1, 1, 0, &g1, &es1, &ea1, &st1);
    report("morph, teleport", &st1, es1, ea1);
    assert_true(es0 == es1);
    assert_true(ea0 < MORPH_RATIO * es0);
    assert_true(ea1 < TELEPORT_RATIO * ea0);
    rpl_hierarchy_free(&g0);
    rpl_hierarchy_free(&g1);
    seq_free(&s);
}

/* Same inputs, same hierarchies. */
static void test_determinism(void **state)
{
    (void)state;
    seq s;
    make_morph_seq(&s, 16, 20, 5);
    rpl_hierarchy g0, g1;
    double es, ea;
    rpl_adapt_stats st;
    run_seq(&s, 1, 1, 0, &g0, &es, &ea, &st);
    run_seq(&s, 1, 1, 0, &g1, &es, &ea, &st);
    assert_true(rpl_hierarchy_equal(&g0, &g1));
    rpl_hierarchy_free(&g0);
    rpl_hierarchy_free(&g1);
    seq_free(&s);
}

/* Argument errors. */
static void test_errors(void **state)
{
    (void)state;
    seq s;
    make_grid_seq(&s, 8, 2);
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    dp.min_vertices = 8;
    rpl_hierarchy h;
    rpl_diag d;
    assert_int_equal(rpl_decimate(&h, s.tris, s.ntris, s.nverts, s.xyz, &dp, NULL, &d), RPL_OK);
    rpl_adapter *a = (rpl_adapter *)&h;
    assert_int_equal(rpl_adapter_create(&a, &h, s.tris, s.ntris, s.nverts + 1, s.xyz, &dp, NULL,
                                        &d),
                     RPL_ERR_INVALID_ARG);
    assert_null(a);
    rpl_adapt_params ap;
    rpl_adapt_default_params(&ap);
    ap.max_passes = 0;
    assert_int_equal(rpl_adapter_create(&a, &h, s.tris, s.ntris, s.nverts, s.xyz, &dp, &ap, &d),
                     RPL_ERR_INVALID_ARG);
    /* a hierarchy that breaks an invariant (vid of a coarse level no longer increasing) */
    uint32_t keep = h.levels[1].vid[0];
    h.levels[1].vid[0] = h.levels[1].vid[1];
    assert_int_equal(rpl_adapter_create(&a, &h, s.tris, s.ntris, s.nverts, s.xyz, &dp, NULL, &d),
                     RPL_ERR_FORMAT);
    assert_null(a);
    h.levels[1].vid[0] = keep;
    assert_int_equal(rpl_adapter_create(&a, &h, s.tris, s.ntris, s.nverts, s.xyz, &dp, NULL, &d),
                     RPL_OK);
    float *bad = malloc(sizeof(float) * 3 * s.nverts);
    assert_non_null(bad);
    memcpy(bad, s.xyz, sizeof(float) * 3 * s.nverts);
    bad[7] = NAN;
    assert_int_equal(rpl_adapter_improve(a, bad, NULL), RPL_ERR_NONFINITE);
    assert_int_equal(rpl_adapter_improve(NULL, s.xyz, NULL), RPL_ERR_INVALID_ARG);
    double e;
    assert_int_equal(rpl_adapter_error(a, &h, NULL, &e), RPL_ERR_INVALID_ARG);
    {
        seq o;
        make_grid_seq(&o, 9, 1);
        rpl_hierarchy ho;
        assert_int_equal(rpl_decimate(&ho, o.tris, o.ntris, o.nverts, o.xyz, &dp, NULL, &d),
                         RPL_OK);
        assert_int_equal(rpl_adapter_error(a, &ho, s.xyz, &e), RPL_ERR_INVALID_ARG);
        rpl_hierarchy_free(&ho);
        seq_free(&o);
    }
    assert_int_equal(rpl_adapter_error(a, &h, s.xyz, &e), RPL_OK);
    assert_true(e > 0.0);
    /* the frame cache: the same error before and after improving on that frame, and on
     * another frame in between */
    double e2, e3;
    assert_int_equal(rpl_adapter_error(a, &h, s.xyz + 3 * (size_t)s.nverts, &e3), RPL_OK);
    assert_true(e3 != e);
    assert_int_equal(rpl_adapter_error(a, &h, s.xyz, &e2), RPL_OK);
    assert_true(e2 == e);
    rpl_hierarchy g;
    assert_int_equal(rpl_adapter_get(a, &g, &d), RPL_OK);
    assert_true(rpl_hierarchy_equal(&g, &h)); /* nothing improved yet */
    rpl_hierarchy_free(&g);
    assert_int_equal(rpl_adapter_improve(a, s.xyz, NULL), RPL_OK);
    assert_int_equal(rpl_adapter_error(a, &h, s.xyz, &e2), RPL_OK);
    assert_true(e2 == e);
    rpl_adapter_free(a);
    rpl_adapter_free(NULL);
    free(bad);
    rpl_hierarchy_free(&h);
    seq_free(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_grid_valid),    cmocka_unit_test(test_sphere_valid),
        cmocka_unit_test(test_torus_valid),   cmocka_unit_test(test_bowtie_valid),
        cmocka_unit_test(test_unreferenced_valid),
        cmocka_unit_test(test_morph_error),   cmocka_unit_test(test_determinism),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
