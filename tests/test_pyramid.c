/* The mesh pyramid: σ, analysis and synthesis in both modes, on synthetic animations and
 * (when ../shared/data is present) every real sequence. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/pyramid.h"
#include "common/quant.h"
#include "encode/analysis.h"
#include "encode/decimate.h"
#include "support.h"
#include "synth.h"

typedef struct fixture {
    rpl_hierarchy h;
    rpl_pyramid p;
    rpl_pyramid_work w;
} fixture;

static void build(fixture *fx, const rpl_anim *a, uint32_t ref_frame, double ratio)
{
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    if (ratio > 0)
        dp.remove_fraction = ratio;
    dp.min_vertices = 8;
    rpl_diag d;
    rpl_diag_clear(&d);
    const float *ref = a->frames + 3 * (size_t)a->mesh.nverts * ref_frame;
    if (rpl_decimate(&fx->h, a->mesh.tris, a->mesh.ntris, a->mesh.nverts, ref, &dp, NULL, &d))
        fail_msg("decimate: %s", d.message);
    assert_true(fx->h.nlevels >= 2);
    assert_int_equal(rpl_pyramid_build(&fx->p, NULL, &fx->h, ref, NULL), RPL_OK);
    assert_int_equal(rpl_pyramid_work_init(&fx->w, NULL, &fx->p), RPL_OK);
}

static void release(fixture *fx)
{
    rpl_pyramid_work_free(&fx->w);
    rpl_pyramid_free(&fx->p);
    rpl_hierarchy_free(&fx->h);
}

static double bbox_diagonal(const rpl_anim *a)
{
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < 3 * (size_t)a->mesh.nverts * a->nframes; i++) {
        lo[i % 3] = fmin(lo[i % 3], a->frames[i]);
        hi[i % 3] = fmax(hi[i % 3], a->frames[i]);
    }
    return sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

/* Largest reconstruction error of analysis then synthesis over every frame, relative to the
 * bounding-box diagonal. */
static double round_trip_error(fixture *fx, const rpl_anim *a, rpl_pyramid_mode mode)
{
    size_t nc = rpl_pyramid_ncoef(&fx->p, mode);
    uint32_t nv = a->mesh.nverts;
    double *coef = malloc(sizeof(double) * 3 * nc), *out = malloc(sizeof(double) * 3 * nv);
    assert_non_null(coef);
    assert_non_null(out);
    double worst = 0;
    for (uint32_t f = 0; f < a->nframes; f++) {
        const float *x = a->frames + 3 * (size_t)nv * f;
        rpl_pyramid_analyze(&fx->p, &fx->w, mode, x, coef, NULL);
        rpl_pyramid_synthesize(&fx->p, &fx->w, mode, coef, out);
        for (uint32_t i = 0; i < 3 * nv; i++) {
            double e = fabs(out[i] - x[i]);
            if (!(e <= worst))
                worst = e;
        }
    }
    free(coef);
    free(out);
    return worst / bbox_diagonal(a);
}

static void test_coefficient_counts(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_sphere(&a, 16, 24, 2), RPL_OK);
    fixture fx;
    build(&fx, &a, 0, 0);
    /* Wavelet mode is critically sampled: one 3-vector per input vertex. */
    assert_int_equal(rpl_pyramid_ncoef(&fx.p, RPL_MODE_WAVELET), a.mesh.nverts);
    size_t all = 0;
    for (uint32_t k = 0; k < fx.h.nlevels; k++)
        all += fx.h.levels[k].nverts;
    assert_int_equal(rpl_pyramid_ncoef(&fx.p, RPL_MODE_EDITING), all);
    /* blocks: coarsest first, then level n-1 down to 0, back to back */
    uint32_t n = fx.h.nlevels - 1;
    assert_int_equal(rpl_pyramid_coef_offset(&fx.p, RPL_MODE_WAVELET, n), 0);
    assert_int_equal(rpl_pyramid_coef_offset(&fx.p, RPL_MODE_WAVELET, n - 1), fx.h.levels[n].nverts);
    for (uint32_t k = 0; k + 1 < n; k++)
        assert_int_equal(rpl_pyramid_coef_offset(&fx.p, RPL_MODE_WAVELET, k),
                         rpl_pyramid_coef_offset(&fx.p, RPL_MODE_WAVELET, k + 1) + fx.p.nodd[k + 1]);
    release(&fx);
    rpl_anim_free(&a);
}

/* A mesh too small to decimate gives a one-level pyramid: every vertex is a coarsest
 * position, and analysis / synthesis is the identity. */
static void test_one_level(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_sphere(&a, 3, 4, 2), RPL_OK);
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    dp.min_vertices = 1000;
    fixture fx;
    assert_int_equal(rpl_decimate(&fx.h, a.mesh.tris, a.mesh.ntris, a.mesh.nverts, a.frames, &dp,
                                  NULL, NULL), RPL_OK);
    assert_int_equal(fx.h.nlevels, 1);
    assert_int_equal(rpl_pyramid_build(&fx.p, NULL, &fx.h, a.frames, NULL), RPL_OK);
    assert_int_equal(rpl_pyramid_work_init(&fx.w, NULL, &fx.p), RPL_OK);
    assert_int_equal(rpl_pyramid_ncoef(&fx.p, RPL_MODE_WAVELET), a.mesh.nverts);
    assert_int_equal(rpl_pyramid_ncoef(&fx.p, RPL_MODE_EDITING), a.mesh.nverts);
    assert_true(round_trip_error(&fx, &a, RPL_MODE_WAVELET) == 0.0);
    release(&fx);
    rpl_anim_free(&a);
}

static void test_round_trip_synthetic(void **state)
{
    (void)state;
    for (int which = 0; which < 3; which++) {
        rpl_anim a;
        int st = which == 0 ? synth_grid(&a, 24, 20, 6)
                 : which == 1 ? synth_sphere(&a, 18, 26, 6)
                              : synth_two_components(&a, 12, 6);
        assert_int_equal(st, RPL_OK);
        for (int r = 0; r < 2; r++) {
            fixture fx;
            build(&fx, &a, 0, r ? 0.5 : 0.75);
            double ew = round_trip_error(&fx, &a, RPL_MODE_WAVELET);
            double ee = round_trip_error(&fx, &a, RPL_MODE_EDITING);
            print_message("mesh %d ratio %.2f: %u levels, round trip %.2e (wavelet) %.2e (editing)\n",
                          which, r ? 0.5 : 0.75, fx.h.nlevels, ew, ee);
            assert_true(ew < 1e-9);
            assert_true(ee < 1e-9);
            release(&fx);
        }
        rpl_anim_free(&a);
    }
}

/* On a planar mesh every prediction stays in the plane (the relaxation rows are affine), so
 * no detail has a normal component, on any level, in either mode. The tangential details are
 * what 15 Gauss-Seidel sweeps leave of the interpolation's convergence: the rows have linear
 * precision, so the converged interpolation reproduces a planar mesh exactly and every wavelet
 * detail vanishes (with enough sweeps). */
static void test_planar_details(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_grid(&a, 20, 16, 1), RPL_OK);
    for (uint32_t v = 0; v < a.mesh.nverts; v++)
        a.frames[3 * v + 2] = 0.0f;
    fixture fx;
    build(&fx, &a, 0, 0);
    for (int m = 0; m < 3; m++) {
        rpl_pyramid_mode mode = m == 1 ? RPL_MODE_EDITING : RPL_MODE_WAVELET;
        if (m == 2) {
            /* converged interpolation */
            rpl_pyramid_params pp;
            rpl_pyramid_default_params(&pp);
            pp.gs_sweeps = 400;
            rpl_pyramid_work_free(&fx.w);
            rpl_pyramid_free(&fx.p);
            assert_int_equal(rpl_pyramid_build(&fx.p, NULL, &fx.h, a.frames, &pp), RPL_OK);
            assert_int_equal(rpl_pyramid_work_init(&fx.w, NULL, &fx.p), RPL_OK);
        }
        size_t nc = rpl_pyramid_ncoef(&fx.p, mode), first = fx.h.levels[fx.h.nlevels - 1].nverts;
        double *coef = malloc(sizeof(double) * 3 * nc);
        assert_non_null(coef);
        rpl_pyramid_analyze(&fx.p, &fx.w, mode, a.frames, coef, NULL);
        double worst_n = 0, worst_t = 0;
        for (size_t i = first; i < nc; i++) {
            worst_n = fmax(worst_n, fabs(coef[3 * i]));
            worst_t = fmax(worst_t, hypot(coef[3 * i + 1], coef[3 * i + 2]));
        }
        print_message("planar grid, %s: max |normal detail| %.2e, max |tangential| %.2e\n",
                      m == 0 ? "wavelet, 15 sweeps" : m == 1 ? "editing" : "wavelet, 400 sweeps",
                      worst_n, worst_t);
        assert_true(worst_n < 1e-12);
        if (m == 2)
            assert_true(worst_t < 1e-9);
        free(coef);
    }
    release(&fx);
    rpl_anim_free(&a);
}

/* Wavelet-mode σ keeps every even vertex exactly where its cluster is; with all details zero,
 * synthesis puts the coarsest vertices exactly at the coarse positions. */
static void test_subdivide_keeps_evens(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_sphere(&a, 14, 20, 1), RPL_OK);
    fixture fx;
    build(&fx, &a, 0, 0);
    size_t nc = rpl_pyramid_ncoef(&fx.p, RPL_MODE_WAVELET);
    double *coef = malloc(sizeof(double) * 3 * nc);
    double *fine = malloc(sizeof(double) * 3 * a.mesh.nverts);
    double *tmp = malloc(sizeof(double) * 3 * a.mesh.nverts);
    assert_non_null(coef);
    assert_non_null(fine);
    assert_non_null(tmp);
    /* analysis leaves every level's true positions in w.x */
    rpl_pyramid_analyze(&fx.p, &fx.w, RPL_MODE_WAVELET, a.frames, coef, NULL);
    for (uint32_t k = 1; k < fx.h.nlevels; k++) {
        const rpl_level *F = &fx.h.levels[k - 1];
        rpl_pyramid_subdivide(&fx.p, k, RPL_MODE_WAVELET, fx.w.x[k], fine, tmp);
        for (uint32_t v = 0; v < F->nverts; v++) {
            if (rpl_hierarchy_is_even(&fx.h, k, v))
                assert_memory_equal(fine + 3 * v, fx.w.x[k] + 3 * F->parent[v], 3 * sizeof(double));
            else
                assert_true(isfinite(fine[3 * v]) && isfinite(fine[3 * v + 1]) &&
                            isfinite(fine[3 * v + 2]));
        }
    }
    /* no details: the coarsest vertices keep exactly their positions at level 0 */
    uint32_t n = fx.h.nlevels - 1, nn = fx.h.levels[n].nverts;
    for (size_t i = 3 * (size_t)nn; i < 3 * nc; i++)
        coef[i] = 0;
    rpl_pyramid_synthesize(&fx.p, &fx.w, RPL_MODE_WAVELET, coef, fine);
    for (uint32_t u = 0; u < nn; u++)
        assert_memory_equal(fine + 3 * (size_t)fx.h.levels[n].vid[u], coef + 3 * (size_t)u,
                            3 * sizeof(double));
    free(coef);
    free(fine);
    free(tmp);
    release(&fx);
    rpl_anim_free(&a);
}

/* σ's interpolation as the format defines it: every vertex at its cluster, the start rows,
 * then sequential Gauss-Seidel sweeps over the odd vertices in increasing index with
 * rpl_relax_apply_row (the pre-schedule code), or with even_first each row's even entries
 * summed first, then its odd entries, each in row order. */
static void even_first_row(const rpl_pyramid *p, uint32_t k, uint32_t v, const double *x,
                           double r[3])
{
    const rpl_relax_rows *rows = &p->relax[k - 1].interp;
    double e[3] = {0, 0, 0};
    for (int pass = 0; pass < 2; pass++) {
        double *acc = pass ? r : e;
        if (pass)
            memcpy(r, e, sizeof e);
        for (uint32_t j = rows->start[v]; j < rows->start[v + 1]; j++) {
            uint32_t u = rows->nbr[j];
            if (rpl_hierarchy_is_even(p->h, k, u) == !pass)
                for (int c = 0; c < 3; c++)
                    acc[c] += rows->w[j] * x[3 * (size_t)u + c];
        }
    }
}

static void reference_sigma(const rpl_pyramid *p, uint32_t k, const double *coarse, double *fine)
{
    const rpl_level *F = &p->h->levels[k - 1];
    for (uint32_t v = 0; v < F->nverts; v++)
        memcpy(fine + 3 * v, coarse + 3 * F->parent[v], 3 * sizeof(double));
    rpl_start_run(&p->startp[k - 1], fine);
    const double s = p->params.gs_step;
    for (uint32_t it = 0; it < p->params.gs_sweeps; it++)
        for (uint32_t i = 0; i < p->nodd[k - 1]; i++) {
            uint32_t v = p->odd[k - 1][i];
            double r[3], *x = fine + 3 * (size_t)v;
            if (p->params.even_first)
                even_first_row(p, k, v, fine, r);
            else
                rpl_relax_apply_row(&p->relax[k - 1].interp, v, fine, r);
            for (int c = 0; c < 3; c++)
                x[c] = s == 1.0 ? r[c] : (1.0 - s) * x[c] + s * r[c];
        }
}

static void build_with(fixture *fx, const rpl_anim *a, const rpl_pyramid_params *pp)
{
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    dp.min_vertices = 8;
    if (rpl_decimate(&fx->h, a->mesh.tris, a->mesh.ntris, a->mesh.nverts, a->frames, &dp, NULL,
                     NULL))
        fail_msg("decimate");
    assert_int_equal(rpl_pyramid_build(&fx->p, NULL, &fx->h, a->frames, pp), RPL_OK);
    assert_int_equal(rpl_pyramid_work_init(&fx->w, NULL, &fx->p), RPL_OK);
}

/* wavelet_only keeps only what wavelet mode reads: the same coefficients and positions as a
 * full pyramid (analysis, synthesis, the closed loop, banded), for every start mode and
 * summation order; and none of the editing-only data. */
static void test_wavelet_only_same_bits(void **state)
{
    (void)state;
    for (int which = 0; which < 2; which++) {
        rpl_anim a;
        int st = which == 0 ? synth_grid(&a, 19, 13, 3) : synth_two_components(&a, 10, 3);
        assert_int_equal(st, RPL_OK);
        for (int mode = 0; mode < RPL_START_COUNT; mode++)
            for (int ef = 0; ef < 2; ef++) {
                rpl_pyramid_params pp;
                rpl_pyramid_default_params(&pp);
                pp.start = (rpl_sweep_start)mode;
                pp.even_first = (uint8_t)ef;
                pp.relax.rule = RPL_RELAX_BILATERAL;
                fixture f1, f2;
                build_with(&f1, &a, &pp);
                pp.wavelet_only = 1;
                build_with(&f2, &a, &pp);
                assert_null(f2.p.topo);
                assert_null(f2.p.relax);
                assert_null(f2.p.stencil_all);
                assert_null(f2.w.frames);
                assert_null(f2.w.sigma);
                const uint32_t nv = a.mesh.nverts;
                const size_t nc = rpl_pyramid_ncoef(&f1.p, RPL_MODE_WAVELET);
                assert_int_equal(nc, rpl_pyramid_ncoef(&f2.p, RPL_MODE_WAVELET));
                double *c1 = malloc(sizeof(double) * 3 * nc), *c2 = malloc(sizeof(double) * 3 * nc);
                double *o1 = malloc(sizeof(double) * 3 * nv), *o2 = malloc(sizeof(double) * 3 * nv);
                int32_t *q1 = malloc(sizeof(int32_t) * 3 * nc), *q2 = malloc(sizeof(int32_t) * 3 * nc);
                double steps[64];
                assert_true(c1 && c2 && o1 && o2 && q1 && q2 && f1.h.nlevels <= 64);
                for (uint32_t k = 0; k + 1 < f1.h.nlevels; k++)
                    steps[k] = 1e-3 * (double)(k + 1);
                rpl_quantizer q = {.coarse_step = 1e-3, .step = steps, .tangent_ratio = 1.5};
                for (uint32_t f = 0; f < a.nframes; f++) {
                    const float *x = a.frames + 3 * (size_t)nv * f;
                    rpl_pyramid_analyze(&f1.p, &f1.w, RPL_MODE_WAVELET, x, c1, NULL);
                    rpl_pyramid_analyze(&f2.p, &f2.w, RPL_MODE_WAVELET, x, c2, NULL);
                    assert_memory_equal(c1, c2, sizeof(double) * 3 * nc);
                    rpl_pyramid_synthesize(&f1.p, &f1.w, RPL_MODE_WAVELET, c1, o1);
                    rpl_pyramid_synthesize(&f2.p, &f2.w, RPL_MODE_WAVELET, c2, o2);
                    assert_memory_equal(o1, o2, sizeof(double) * 3 * nv);
                    rpl_pyramid_analyze_quantized(&f1.p, &f1.w, &q, 0.2, x, q1, o1);
                    rpl_pyramid_analyze_quantized(&f2.p, &f2.w, &q, 0.2, x, q2, o2);
                    assert_memory_equal(q1, q2, sizeof(int32_t) * 3 * nc);
                    assert_memory_equal(o1, o2, sizeof(double) * 3 * nv);
                    rpl_pyramid_analyze_banded(&f1.p, &f1.w, &q, 0.2, x, NULL, NULL, q1, o1);
                    rpl_pyramid_analyze_banded(&f2.p, &f2.w, &q, 0.2, x, NULL, NULL, q2, o2);
                    assert_memory_equal(q1, q2, sizeof(int32_t) * 3 * nc);
                    assert_memory_equal(o1, o2, sizeof(double) * 3 * nv);
                    rpl_pyramid_synthesize_quantized(&f2.p, &f2.w, &q, q2, o2);
                    assert_memory_equal(o1, o2, sizeof(double) * 3 * nv);
                }
                free(c1);
                free(c2);
                free(o1);
                free(o2);
                free(q1);
                free(q2);
                release(&f1);
                release(&f2);
            }
        rpl_anim_free(&a);
    }
}

/* rpl_pyramid_analyze_banded()'s default quantiser as a band quantiser (quant.c's
 * deadzone_band()): passed as fn, it makes the analysis take the general path. */
static void deadzone_fn(void *user, uint32_t band, const double *u, size_t count, int32_t *q)
{
    const double z = band == 0 ? 0.0 : *(const double *)user;
    for (size_t i = 0; i < 3 * count; i++)
        q[i] = rpl_quantize(u[i], 1.0, z);
}

/* A shaped pyramid (codec v8's per-vertex steps, the tangential ones scaled or not, all
 * levels or the finest only) on a wavelet_only pyramid: the fused band path of
 * rpl_pyramid_analyze_banded() (no band quantiser, no frame array: the decoder's I-frame
 * re-analysis) gives the general path's bits (a band quantiser with the same rounding, and
 * with the frames kept), coefficients and reconstruction, with every kernel set; and the
 * shaping is real (scales other than 1, which change the coefficients). */
static void test_shaped_fused_same_bits(void **state)
{
    (void)state;
    for (int which = 0; which < 2; which++) {
        rpl_anim a;
        int st = which == 0 ? synth_grid(&a, 23, 17, 3) : synth_two_components(&a, 12, 3);
        assert_int_equal(st, RPL_OK);
        for (int variant = 0; variant < 4; variant++) {
            rpl_pyramid_params pp;
            rpl_pyramid_default_params(&pp);
            pp.wavelet_only = 1;
            pp.relax.rule = RPL_RELAX_BILATERAL;
            pp.shape.alpha4 = variant == 3 ? 0 : 4;
            pp.shape.clamp = 4;
            pp.shape.tangent = (uint8_t)(variant & 1);
            pp.shape.levels = variant == 2 ? 1 : 255;
            pp.kernels_off = which ? RPL_CPU_AVX2 : 0; /* the vector sets below AVX2 too */
            fixture f;
            build_with(&f, &a, &pp);
            assert_true(f.h.nlevels >= 3);
            if (variant != 3) {
                const double *sc = rpl_pyramid_step_scale(&f.p, 0);
                assert_non_null(sc);
                int other = 0;
                for (uint32_t i = 0; i < f.p.nodd[0]; i++)
                    other |= sc[i] != 1.0;
                assert_true(other);
            }
            const uint32_t nv = a.mesh.nverts;
            const size_t nc = rpl_pyramid_ncoef(&f.p, RPL_MODE_WAVELET);
            double *o1 = malloc(sizeof(double) * 3 * nv), *o2 = malloc(sizeof(double) * 3 * nv);
            double *o3 = malloc(sizeof(double) * 3 * nv);
            int32_t *q1 = malloc(sizeof(int32_t) * 3 * nc), *q2 = malloc(sizeof(int32_t) * 3 * nc);
            int32_t *q3 = malloc(sizeof(int32_t) * 3 * nc);
            double steps[64];
            assert_true(o1 && o2 && o3 && q1 && q2 && q3 && f.h.nlevels <= 64);
            for (uint32_t k = 0; k + 1 < f.h.nlevels; k++)
                steps[k] = 1e-3 * (double)(k + 1);
            rpl_quantizer q = {.coarse_step = 1e-3, .step = steps, .tangent_ratio = 1.5};
            double z = 0.2;
            rpl_pyramid_work wf; /* the same pyramid, its work with the frames kept */
            assert_int_equal(rpl_pyramid_work_init(&wf, NULL, &f.p), RPL_OK);
            assert_int_equal(rpl_pyramid_work_add_frames(&wf, &f.p), RPL_OK);
            for (uint32_t fr = 0; fr < a.nframes; fr++) {
                const float *x = a.frames + 3 * (size_t)nv * fr;
                assert_null(f.w.frames);
                const uint64_t c1 =
                    rpl_pyramid_analyze_banded(&f.p, &f.w, &q, z, x, NULL, NULL, q1, o1);
                const uint64_t c2 =
                    rpl_pyramid_analyze_banded(&f.p, &f.w, &q, z, x, deadzone_fn, &z, q2, o2);
                const uint64_t c3 =
                    rpl_pyramid_analyze_banded(&f.p, &wf, &q, z, x, NULL, NULL, q3, o3);
                assert_true(c1 == c2 && c1 == c3);
                assert_memory_equal(q1, q2, sizeof(int32_t) * 3 * nc);
                assert_memory_equal(q1, q3, sizeof(int32_t) * 3 * nc);
                assert_memory_equal(o1, o2, sizeof(double) * 3 * nv);
                assert_memory_equal(o1, o3, sizeof(double) * 3 * nv);
                rpl_pyramid_synthesize_quantized(&f.p, &f.w, &q, q1, o2);
                assert_memory_equal(o1, o2, sizeof(double) * 3 * nv);
            }
            rpl_pyramid_work_free(&wf);
            free(o1);
            free(o2);
            free(o3);
            free(q1);
            free(q2);
            free(q3);
            release(&f);
        }
        rpl_anim_free(&a);
    }
}

/* The codec's two pyramids on one hierarchy (codec_state.c): the I-frame's (geometry-free,
 * checked, keep_topology) keeps every level's topology, without its loops and components,
 * and the block's pyramid built on them (rpl_pyramid_build_from()) is the one
 * rpl_pyramid_build() makes: the same counts, odd lists, rows' plans and bits (the closed
 * loop and synthesis of a later frame), on a mesh with a boundary and on two components;
 * the taken topologies are the ones a build makes. A build_from that fails still frees
 * what it was given (the sanitizer's leak check). */
static void test_taken_topology_same_pyramid(void **state)
{
    (void)state;
    for (int which = 0; which < 2; which++) {
        rpl_anim a;
        int st = which == 0 ? synth_grid(&a, 19, 13, 3) : synth_two_components(&a, 10, 3);
        assert_int_equal(st, RPL_OK);
        rpl_decimate_params dp;
        rpl_decimate_default_params(&dp);
        dp.min_vertices = 8;
        rpl_hierarchy h;
        assert_int_equal(rpl_decimate(&h, a.mesh.tris, a.mesh.ntris, a.mesh.nverts, a.frames,
                                      &dp, NULL, NULL), RPL_OK);
        assert_true(h.nlevels >= 3);
        const uint32_t nv = a.mesh.nverts, n = h.nlevels;
        rpl_pyramid_params pu_par, pd_par;
        rpl_pyramid_default_params(&pd_par);
        pd_par.wavelet_only = 1;
        pd_par.relax.rule = RPL_RELAX_BILATERAL;
        pu_par = pd_par;
        pu_par.relax.rule = RPL_RELAX_UNIFORM;
        pu_par.keep_topology = 1;
        float *zeros = calloc(3 * (size_t)nv, sizeof(float));
        assert_non_null(zeros);
        rpl_diag d;
        rpl_diag_clear(&d);
        rpl_pyramid pu, pd, ref;
        assert_int_equal(rpl_pyramid_build_checked(&pu, NULL, &h, zeros, &pu_par, &d), RPL_OK);
        assert_non_null(pu.topo);
        for (uint32_t k = 0; k < n; k++) {
            rpl_topology t;
            assert_int_equal(rpl_topology_build(&t, NULL, h.levels[k].tris, h.levels[k].ntris,
                                                h.levels[k].nverts, NULL), RPL_OK);
            const rpl_topology *u = &pu.topo[k];
            assert_null(u->loop_start);
            assert_null(u->tri_component);
            assert_int_equal(u->nedges, t.nedges);
            assert_memory_equal(u->ring_start, t.ring_start, 4 * ((size_t)t.nverts + 1));
            assert_memory_equal(u->ring, t.ring, 8 * (size_t)t.nedges);
            assert_memory_equal(u->edge_v, t.edge_v, 8 * (size_t)t.nedges);
            assert_memory_equal(u->tri_edge, t.tri_edge, 12 * (size_t)t.ntris);
            assert_memory_equal(u->vflags, t.vflags, t.nverts);
            rpl_topology_free(&t);
        }
        rpl_topology *topo = rpl_pyramid_take_topology(&pu);
        assert_non_null(topo);
        assert_null(pu.topo);
        assert_null(rpl_pyramid_take_topology(&pu));
        rpl_pyramid_free(&pu);
        const float *x1 = a.frames + 3 * (size_t)nv; /* the block's weights: frame 1 */
        assert_int_equal(rpl_pyramid_build_from(&pd, NULL, &h, x1, &pd_par, topo), RPL_OK);
        assert_null(pd.topo);
        assert_int_equal(rpl_pyramid_build(&ref, NULL, &h, x1, &pd_par), RPL_OK);
        rpl_sizes z1, z2;
        memset(&z1, 0, sizeof z1);
        memset(&z2, 0, sizeof z2);
        rpl_pyramid_sizes(&pd, &z1);
        rpl_pyramid_sizes(&ref, &z2);
        assert_memory_equal(&z1, &z2, sizeof z1);
        for (uint32_t k = 0; k + 1 < n; k++) {
            assert_int_equal(pd.nodd[k], ref.nodd[k]);
            assert_memory_equal(pd.odd[k], ref.odd[k], 4 * (size_t)ref.nodd[k]);
        }
        rpl_pyramid_work w1, w2;
        assert_int_equal(rpl_pyramid_work_init(&w1, NULL, &pd), RPL_OK);
        assert_int_equal(rpl_pyramid_work_init(&w2, NULL, &ref), RPL_OK);
        const size_t nc = rpl_pyramid_ncoef(&ref, RPL_MODE_WAVELET);
        int32_t *q1 = malloc(sizeof(int32_t) * 3 * nc), *q2 = malloc(sizeof(int32_t) * 3 * nc);
        double *o1 = malloc(sizeof(double) * 3 * nv), *o2 = malloc(sizeof(double) * 3 * nv);
        assert_true(q1 && q2 && o1 && o2 && n <= 64);
        double steps[64];
        for (uint32_t k = 0; k + 1 < n; k++)
            steps[k] = 1e-3 * (double)(k + 1);
        rpl_quantizer q = {.coarse_step = 1e-3, .step = steps, .tangent_ratio = 1.5};
        const float *x2 = a.frames + 6 * (size_t)nv;
        rpl_pyramid_analyze_quantized(&pd, &w1, &q, 0.2, x2, q1, o1);
        rpl_pyramid_analyze_quantized(&ref, &w2, &q, 0.2, x2, q2, o2);
        assert_memory_equal(q1, q2, sizeof(int32_t) * 3 * nc);
        assert_memory_equal(o1, o2, sizeof(double) * 3 * nv);
        rpl_pyramid_synthesize_quantized(&pd, &w1, &q, q1, o1);
        assert_memory_equal(o1, o2, sizeof(double) * 3 * nv);
        free(q1);
        free(q2);
        free(o1);
        free(o2);
        rpl_pyramid_work_free(&w1);
        rpl_pyramid_work_free(&w2);
        rpl_pyramid_free(&pd);
        /* a refused build_from frees what it was given */
        assert_int_equal(rpl_pyramid_build_checked(&pu, NULL, &h, zeros, &pu_par, &d), RPL_OK);
        topo = rpl_pyramid_take_topology(&pu);
        rpl_pyramid_free(&pu);
        rpl_pyramid_params full;
        rpl_pyramid_default_params(&full);
        assert_int_equal(rpl_pyramid_build_from(&pd, NULL, &h, x1, &full, topo),
                         RPL_ERR_INVALID_ARG);
        free(zeros);
        rpl_pyramid_free(&ref);
        rpl_hierarchy_free(&h);
        rpl_anim_free(&a);
    }
}

/* The wave schedule of the sweeps (common/sweep.h) gives exactly the sequential sweeps' bits,
 * for every start mode, relaxation step, rule and summation order (even_first), on meshes with boundaries, closed meshes
 * and two components; a later frame (other geometry than the weights') too. */
static void test_sweep_schedule_exact(void **state)
{
    (void)state;
    for (int which = 0; which < 3; which++) {
        rpl_anim a;
        int st = which == 0 ? synth_grid(&a, 23, 17, 3)
                 : which == 1 ? synth_sphere(&a, 18, 26, 3)
                              : synth_two_components(&a, 12, 3);
        assert_int_equal(st, RPL_OK);
        for (int mode = 0; mode < RPL_START_COUNT; mode++)
            for (int variant = 0; variant < 5; variant++) {
                rpl_pyramid_params pp;
                rpl_pyramid_default_params(&pp);
                pp.start = (rpl_sweep_start)mode;
                pp.gs_sweeps = 7;
                pp.gs_step = variant == 1 ? 1.4 : 1.0;
                if (variant >= 2)
                    pp.relax.rule = RPL_RELAX_BILATERAL;
                pp.even_first = variant >= 3;
                if (variant == 4)
                    pp.gs_step = 0.8;
                fixture fx;
                build_with(&fx, &a, &pp);
                uint32_t nv = a.mesh.nverts;
                double *got = malloc(sizeof(double) * 3 * nv), *want = malloc(sizeof(double) * 3 * nv);
                double *coef = malloc(sizeof(double) * 3 * rpl_pyramid_ncoef(&fx.p, RPL_MODE_WAVELET));
                assert_true(got && want && coef);
                for (uint32_t f = 0; f < a.nframes; f++) {
                    rpl_pyramid_analyze(&fx.p, &fx.w, RPL_MODE_WAVELET,
                                        a.frames + 3 * (size_t)nv * f, coef, NULL);
                    for (uint32_t k = 1; k < fx.h.nlevels; k++) {
                        size_t n3 = 3 * (size_t)fx.h.levels[k - 1].nverts;
                        rpl_pyramid_subdivide(&fx.p, k, RPL_MODE_WAVELET, fx.w.x[k], got, fx.w.tmp);
                        reference_sigma(&fx.p, k, fx.w.x[k], want);
                        if (memcmp(got, want, sizeof(double) * n3))
                            fail_msg("mesh %d start %d variant %d frame %u level %u differs", which,
                                     mode, variant, f, k);
                    }
                }
                free(got);
                free(want);
                free(coef);
                release(&fx);
            }
        rpl_anim_free(&a);
    }
}

/* A sweep plan over rows that are empty for some odd vertices (a vertex with no neighbour on
 * its level: no row, it never moves), before and between the others: the counting pass and
 * the fill pass must agree on the scheduled vertices (an empty row before the others made
 * the fixed parts' count short: a heap overflow reachable from a corrupted HIER chunk, issue
 * 15). The plan gives the sequential sweep's bits, with and without fixed vertices. */
static void test_sweep_plan_empty_rows(void **state)
{
    (void)state;
    /* 9 vertices; evens 0, 3, 6; odd 1, 2, 4, 5, 7, 8; rows of 1, 5 and 8 empty */
    const uint32_t odd[] = {1, 2, 4, 5, 7, 8}, nodd = 6, nv = 9;
    uint32_t start[10] = {0, 0, 0, 3, 3, 7, 7, 7, 10, 10};
    const uint32_t nbr[] = {0, 3, 4, 2, 3, 5, 6, 0, 5, 6};
    const double w[] = {0.25, 0.5, 0.25, 0.125, 0.375, 0.25, 0.25, 0.5, 0.25, 0.25};
    rpl_relax_rows rows = {start, (uint32_t *)nbr, (double *)w};
    uint8_t fixed[9] = {1, 0, 0, 1, 0, 0, 1, 0, 0};
    for (int with_fixed = 0; with_fixed < 2; with_fixed++)
        for (int step = 0; step < 2; step++) {
            const double gs = step ? 1.3 : 1.0;
            rpl_sweep_plan s;
            assert_int_equal(rpl_sweep_plan_build(&s, NULL, &rows, nv, odd, nodd,
                                                  with_fixed ? fixed : NULL), RPL_OK);
            /* the three non-empty rows are scheduled, each once */
            uint32_t seen = 0;
            for (uint32_t i = 0; i < 4 * s.ngroups; i++)
                if (s.vert[i] != RPL_SWEEP_NONE)
                    seen |= 1u << s.vert[i];
            assert_int_equal(seen, (1u << 2) | (1u << 4) | (1u << 7));
            if (with_fixed) {
                assert_int_equal(s.nbase, 3);
                assert_int_equal(s.bstart[3], 6); /* the fixed entries: 0, 3 | 3, 6 | 0, 6 */
            }
            double x[27], y[27], base[27];
            for (int i = 0; i < 27; i++)
                x[i] = y[i] = base[i] = 0.1 * i - 0.7 * (i % 4);
            if (with_fixed)
                rpl_sweep_base(&s, x, base);
            for (int it = 0; it < 3; it++) {
                rpl_sweep_run(&s, gs, x, with_fixed ? base : NULL);
                for (uint32_t i = 0; i < nodd; i++) {
                    uint32_t v = odd[i];
                    if (start[v] == start[v + 1])
                        continue; /* never moves */
                    double r[3] = {0, 0, 0};
                    for (int pass = with_fixed ? 0 : 1; pass < 2; pass++)
                        for (uint32_t j = start[v]; j < start[v + 1]; j++)
                            if (!with_fixed || fixed[nbr[j]] == !pass)
                                for (int c = 0; c < 3; c++)
                                    r[c] += w[j] * y[3 * nbr[j] + c];
                    for (int c = 0; c < 3; c++)
                        y[3 * v + c] = gs == 1.0 ? r[c] : (1.0 - gs) * y[3 * v + c] + gs * r[c];
                }
            }
            assert_memory_equal(x, y, sizeof x);
            rpl_sweep_plan_free(&s);
        }
}

/* RPL_START_PROPAGATE on a hierarchy whose odd vertices form long chains (a 2 x N strip in
 * four clusters, each a run of one row with its representative at an end: layers up to
 * N / 2 deep): the plan lists the vertices in the order the format defines, layer by layer
 * (the unplaced odd vertices with a placed 1-ring neighbour, in increasing index) - computed
 * here by the rescans the plan's breadth-first search replaced, which took quadratic time on
 * such a hierarchy (issue 15: a hostile HIER chunk could stall the decoder). */
static void test_propagate_long_chains(void **state)
{
    (void)state;
    const uint32_t N = 301, V = 2 * N, h = N / 2; /* top row 0 .. N-1, bottom row N .. 2N-1 */
    uint32_t *tris = malloc(sizeof(uint32_t) * 6 * (N - 1)), *lab = malloc(sizeof(uint32_t) * V);
    uint8_t *rep = malloc(V);
    assert_true(tris && lab && rep);
    for (uint32_t i = 0; i + 1 < N; i++) {
        uint32_t *t = tris + 6 * (size_t)i;
        t[0] = i, t[1] = N + i, t[2] = i + 1;
        t[3] = i + 1, t[4] = N + i, t[5] = N + i + 1;
    }
    for (uint32_t v = 0; v < V; v++) {
        uint32_t i = v % N, row = v / N;
        lab[v] = 2 * row + (i > h);
        rep[v] = i == 0 || i == N - 1; /* each run's representative at its outer end */
    }
    const uint32_t *const cl[1] = {lab};
    const uint8_t *const cr[1] = {rep};
    rpl_hierarchy hi;
    assert_int_equal(rpl_hierarchy_from_parents(&hi, NULL, tris, 2 * (N - 1), V, 2, cl, cr, NULL),
                     RPL_OK);
    rpl_topology t;
    assert_int_equal(rpl_topology_build(&t, NULL, hi.levels[0].tris, hi.levels[0].ntris, V, NULL),
                     RPL_OK);
    rpl_relax r;
    rpl_relax_params rp;
    rpl_relax_default_params(&rp);
    rp.rule = RPL_RELAX_UNIFORM;
    rp.interp_only = 1;
    assert_int_equal(rpl_relax_build(&r, NULL, &t, NULL, &rp), RPL_OK);
    uint32_t *odd = malloc(sizeof(uint32_t) * V), nodd = 0;
    for (uint32_t v = 0; v < V; v++)
        if (!rpl_hierarchy_is_even(&hi, 1, v))
            odd[nodd++] = v;
    rpl_start_plan sp;
    assert_int_equal(rpl_start_plan_build(&sp, NULL, RPL_START_PROPAGATE, &hi, 1, &t, &r.interp, odd,
                                          nodd), RPL_OK);
    /* the reference order, by rescans */
    uint8_t *placed = malloc(V), *layer = malloc(V);
    assert_true(placed && layer);
    for (uint32_t v = 0; v < V; v++)
        placed[v] = (uint8_t)rpl_hierarchy_is_even(&hi, 1, v);
    uint32_t at = 0, nlayers = 0;
    for (;; nlayers++) {
        uint32_t nl = 0;
        for (uint32_t i = 0; i < nodd; i++) {
            uint32_t v = odd[i], m;
            const uint32_t *ring = rpl_topology_ring(&t, v, &m);
            layer[v] = 0;
            for (uint32_t j = 0; j < m && !placed[v] && !layer[v]; j++)
                layer[v] = placed[ring[j]];
            nl += layer[v];
        }
        if (!nl)
            break;
        for (uint32_t i = 0; i < nodd; i++)
            if (layer[odd[i]]) {
                assert_true(at < sp.n);
                assert_int_equal(sp.vert[at], odd[i]);
                at++;
            }
        for (uint32_t i = 0; i < nodd; i++)
            if (layer[odd[i]])
                placed[odd[i]] = 1;
    }
    assert_int_equal(at, sp.n);
    assert_int_equal(sp.n, nodd); /* every odd vertex is reached */
    assert_true(nlayers >= h - 1);
    free(placed);
    free(layer);
    rpl_start_plan_free(&sp);
    free(odd);
    rpl_relax_free(&r);
    rpl_topology_free(&t);
    rpl_hierarchy_free(&hi);
    free(tris);
    free(lab);
    free(rep);
}

/* The start modes: the default is the cluster start (an empty plan, and the same σ as before
 * the parameter existed: reference_sigma with no start rows); unknown modes are refused;
 * each mode is deterministic, leaves evens in place, has start rows summing to 1 over
 * vertices placed earlier, keeps a planar mesh planar, puts EVEN_MEAN's vertices at the mean
 * of their even neighbours; and many sweeps converge to the same σ from every start. */
static void test_start_modes(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_grid(&a, 21, 17, 1), RPL_OK);
    for (uint32_t v = 0; v < a.mesh.nverts; v++)
        a.frames[3 * v + 2] = 0.0f; /* planar */
    rpl_pyramid_params pp;
    rpl_pyramid_default_params(&pp);
    assert_int_equal(pp.start, RPL_START_CLUSTER);
    fixture fx;
    pp.start = RPL_START_COUNT;
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    dp.min_vertices = 8;
    assert_int_equal(rpl_decimate(&fx.h, a.mesh.tris, a.mesh.ntris, a.mesh.nverts, a.frames, &dp,
                                  NULL, NULL), RPL_OK);
    assert_int_equal(rpl_pyramid_build(&fx.p, NULL, &fx.h, a.frames, &pp), RPL_ERR_INVALID_ARG);
    assert_null(fx.p.topo);
    rpl_hierarchy_free(&fx.h);

    uint32_t nv = a.mesh.nverts;
    double *conv[RPL_START_COUNT];
    for (int mode = 0; mode < RPL_START_COUNT; mode++) {
        for (int sweeps = 0; sweeps < 2; sweeps++) {
            rpl_pyramid_default_params(&pp);
            pp.start = (rpl_sweep_start)mode;
            pp.gs_sweeps = sweeps ? 400 : 0;
            fixture f1, f2;
            build_with(&f1, &a, &pp);
            build_with(&f2, &a, &pp);
            double *coef = malloc(sizeof(double) * 3 * rpl_pyramid_ncoef(&f1.p, RPL_MODE_WAVELET));
            double *s1 = malloc(sizeof(double) * 3 * nv), *s2 = malloc(sizeof(double) * 3 * nv);
            assert_true(coef && s1 && s2);
            rpl_pyramid_analyze(&f1.p, &f1.w, RPL_MODE_WAVELET, a.frames, coef, NULL);
            const uint32_t k = 1;
            const rpl_level *F = &f1.h.levels[0];
            rpl_pyramid_subdivide(&f1.p, k, RPL_MODE_WAVELET, f1.w.x[k], s1, f1.w.tmp);
            rpl_pyramid_subdivide(&f2.p, k, RPL_MODE_WAVELET, f1.w.x[k], s2, f2.w.tmp);
            assert_memory_equal(s1, s2, sizeof(double) * 3 * F->nverts);
            const rpl_start_plan *sp = &f1.p.startp[0];
            if (mode == RPL_START_CLUSTER)
                assert_int_equal(sp->n, 0);
            else
                assert_true(sp->n > f1.p.nodd[0] / 2);
            uint8_t *placed = calloc(F->nverts, 1);
            assert_non_null(placed);
            for (uint32_t v = 0; v < F->nverts; v++) {
                placed[v] = (uint8_t)rpl_hierarchy_is_even(&f1.h, k, v);
                if (placed[v])
                    assert_memory_equal(s1 + 3 * v, f1.w.x[k] + 3 * F->parent[v],
                                        3 * sizeof(double));
                assert_true(fabs(s1[3 * v + 2]) < 1e-12);
            }
            for (uint32_t i = 0; i < sp->n; i++) {
                double sum = 0;
                assert_false(placed[sp->vert[i]]);
                for (uint32_t j = sp->start[i]; j < sp->start[i + 1]; j++) {
                    assert_true(placed[sp->nbr[j]]);
                    sum += sp->w[j];
                }
                assert_true(fabs(sum - 1.0) < 1e-12);
                if (mode == RPL_START_PROPAGATE)
                    placed[sp->vert[i]] = 1; /* later rows may read it */
            }
            if (mode == RPL_START_EVEN_MEAN && !sweeps) {
                const rpl_topology *t = &f1.p.topo[0];
                for (uint32_t i = 0; i < f1.p.nodd[0]; i++) {
                    uint32_t v = f1.p.odd[0][i], m, cnt = 0;
                    const uint32_t *ring = rpl_topology_ring(t, v, &m);
                    double mean[3] = {0, 0, 0};
                    for (uint32_t j = 0; j < m; j++)
                        if (rpl_hierarchy_is_even(&f1.h, k, ring[j])) {
                            cnt++;
                            for (int c = 0; c < 3; c++)
                                mean[c] += s1[3 * ring[j] + c];
                        }
                    for (int c = 0; c < 3; c++) {
                        double want = cnt ? mean[c] / cnt : f1.w.x[k][3 * F->parent[v] + c];
                        assert_true(fabs(s1[3 * v + c] - want) < 1e-12);
                    }
                }
            }
            if (sweeps) {
                conv[mode] = s1;
                s1 = NULL;
            }
            free(placed);
            free(coef);
            free(s1);
            free(s2);
            release(&f1);
            release(&f2);
        }
    }
    /* converged: the start only changes how fast */
    for (int mode = 1; mode < RPL_START_COUNT; mode++) {
        for (uint32_t i = 0; i < 3 * nv && i < 3 * 10000; i++)
            if (!(fabs(conv[mode][i] - conv[0][i]) < 1e-9))
                fail_msg("start %d: %.17g != %.17g at %u", mode, conv[mode][i], conv[0][i], i);
        free(conv[mode]);
    }
    free(conv[0]);
    rpl_anim_free(&a);
}

/* Analysis can hand out the frame of every detail (the canonical frames editing keeps): at
 * the finest level, true position - F d is exactly σ(M_1) up to rounding. */
static void test_canonical_frames(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_sphere(&a, 12, 18, 1), RPL_OK);
    fixture fx;
    build(&fx, &a, 0, 0);
    for (int m = 0; m < 2; m++) {
        rpl_pyramid_mode mode = m ? RPL_MODE_EDITING : RPL_MODE_WAVELET;
        size_t nc = rpl_pyramid_ncoef(&fx.p, mode);
        double *coef = malloc(sizeof(double) * 3 * nc), *fr = malloc(sizeof(double) * 9 * nc);
        double *sigma = malloc(sizeof(double) * 3 * a.mesh.nverts);
        double *tmp = malloc(sizeof(double) * 3 * a.mesh.nverts);
        assert_true(coef && fr && sigma && tmp);
        rpl_pyramid_analyze(&fx.p, &fx.w, mode, a.frames, coef, fr);
        rpl_pyramid_subdivide(&fx.p, 1, mode, fx.w.x[1], sigma, tmp);
        size_t off = rpl_pyramid_coef_offset(&fx.p, mode, 0);
        uint32_t cnt = m ? a.mesh.nverts : fx.p.nodd[0];
        for (uint32_t i = 0; i < cnt; i++) {
            uint32_t v = m ? i : fx.p.odd[0][i];
            const double *f = fr + 9 * (off + i), *d = coef + 3 * (off + i);
            for (int c = 0; c < 3; c++) {
                double g = d[0] * f[c] + d[1] * f[3 + c] + d[2] * f[6 + c];
                assert_true(fabs(a.frames[3 * v + c] - g - sigma[3 * v + c]) < 1e-12);
            }
            /* orthonormal */
            for (int r = 0; r < 3; r++)
                for (int q = 0; q < 3; q++) {
                    double dot = f[3 * r] * f[3 * q] + f[3 * r + 1] * f[3 * q + 1] +
                                 f[3 * r + 2] * f[3 * q + 2];
                    assert_true(fabs(dot - (r == q)) < 1e-12);
                }
        }
        free(coef);
        free(fr);
        free(sigma);
        free(tmp);
    }
    release(&fx);
    rpl_anim_free(&a);
}

/* The codec's closed loop: the encoder's reconstruction is the decoder's bit for bit, and
 * every vertex's error is only its own quantisation error (no accumulation over levels). */
static void test_quantized_closed_loop(void **state)
{
    (void)state;
    for (int which = 0; which < 2; which++) {
        rpl_anim a;
        assert_int_equal(which ? synth_grid(&a, 30, 22, 5) : synth_sphere(&a, 20, 28, 5), RPL_OK);
        fixture fx;
        build(&fx, &a, 0, 0);
        uint32_t n = fx.h.nlevels - 1, nv = a.mesh.nverts;
        double steps[64];
        for (uint32_t k = 0; k < n; k++)
            steps[k] = 4e-3 * pow(0.6, (double)(n - 1 - k)); /* coarse levels finer */
        rpl_quantizer q = {.coarse_step = 1e-3, .step = steps, .tangent_ratio = 2.0};
        assert_int_equal(rpl_quantizer_check(&fx.p, &q), RPL_OK);
        const double z = 0.2;
        size_t nc = rpl_pyramid_ncoef(&fx.p, RPL_MODE_WAVELET);
        int32_t *qc = malloc(sizeof(int32_t) * 3 * nc);
        double *enc = malloc(sizeof(double) * 3 * nv), *dec = malloc(sizeof(double) * 3 * nv);
        double *bound = malloc(sizeof(double) * nv);
        assert_true(qc && enc && dec && bound);
        for (uint32_t u = 0; u < fx.h.levels[n].nverts; u++)
            bound[fx.h.levels[n].vid[u]] = sqrt(3.0) / 2 * q.coarse_step;
        for (uint32_t k = 0; k < n; k++) {
            double sn = steps[k], st = q.tangent_ratio * steps[k];
            for (uint32_t i = 0; i < fx.p.nodd[k]; i++)
                bound[fx.h.levels[k].vid[fx.p.odd[k][i]]] = (0.5 + z) * sqrt(sn * sn + 2 * st * st);
        }
        rpl_pyramid_work dw; /* the decoder's own workspace */
        assert_int_equal(rpl_pyramid_work_init(&dw, NULL, &fx.p), RPL_OK);
        uint64_t zeros = 0;
        for (uint32_t f = 0; f < a.nframes; f++) {
            const float *x = a.frames + 3 * (size_t)nv * f;
            assert_int_equal(rpl_pyramid_analyze_quantized(&fx.p, &fx.w, &q, z, x, qc, enc), 0);
            rpl_pyramid_synthesize_quantized(&fx.p, &dw, &q, qc, dec);
            assert_memory_equal(enc, dec, sizeof(double) * 3 * nv);
            for (uint32_t v = 0; v < nv; v++) {
                double e = sqrt(pow(dec[3 * v] - x[3 * v], 2) + pow(dec[3 * v + 1] - x[3 * v + 1], 2) +
                                pow(dec[3 * v + 2] - x[3 * v + 2], 2));
                if (!(e <= bound[v] * (1 + 1e-9)))
                    fail_msg("frame %u vertex %u: error %g over its bound %g", f, v, e, bound[v]);
            }
            for (size_t i = 3 * (size_t)fx.h.levels[n].nverts; i < 3 * nc; i++)
                zeros += qc[i] == 0;
        }
        print_message("closed loop, mesh %d: %.1f%% of the detail values quantise to 0\n", which,
                      100.0 * (double)zeros / (double)((3 * nc - 3 * fx.h.levels[n].nverts) * a.nframes));
        rpl_pyramid_work_free(&dw);
        free(qc);
        free(enc);
        free(dec);
        free(bound);
        release(&fx);
        rpl_anim_free(&a);
    }
    /* bad quantisers */
    rpl_anim a;
    assert_int_equal(synth_sphere(&a, 10, 12, 1), RPL_OK);
    fixture fx;
    build(&fx, &a, 0, 0);
    double steps[64] = {1, 1, 1, 1, 1, 1, 1, 1};
    rpl_quantizer bad = {.coarse_step = 0, .step = steps, .tangent_ratio = 1};
    assert_int_equal(rpl_quantizer_check(&fx.p, &bad), RPL_ERR_INVALID_ARG);
    bad.coarse_step = NAN;
    assert_int_equal(rpl_quantizer_check(&fx.p, &bad), RPL_ERR_INVALID_ARG);
    bad.coarse_step = 1;
    steps[0] = -1;
    assert_int_equal(rpl_quantizer_check(&fx.p, &bad), RPL_ERR_INVALID_ARG);
    steps[0] = 1;
    bad.step = NULL;
    assert_int_equal(rpl_quantizer_check(&fx.p, &bad), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_quantizer_check(&fx.p, NULL), RPL_ERR_INVALID_ARG);
    release(&fx);
    rpl_anim_free(&a);
    /* the quantiser itself */
    assert_int_equal(rpl_quantize(0.49, 1, 0), 0);
    assert_int_equal(rpl_quantize(0.5, 1, 0), 1);
    assert_int_equal(rpl_quantize(-0.5, 1, 0), -1);
    assert_int_equal(rpl_quantize(0.69, 1, 0.2), 0);
    assert_int_equal(rpl_quantize(0.71, 1, 0.2), 1);
    assert_int_equal(rpl_quantize(-2.69, 1, 0.2), -2);
    assert_int_equal(rpl_quantize(-2.71, 1, 0.2), -3);
    assert_int_equal(rpl_quantize(1e300, 1, 0), RPL_QUANT_MAX);
    assert_int_equal(rpl_quantize(-1e300, 1, 0), -RPL_QUANT_MAX);
    assert_int_equal(rpl_quantize(NAN, 1, 0), RPL_QUANT_MAX);
}

/* Two builds of the same pyramid are identical bit for bit (weights included). */
static void test_determinism(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_two_components(&a, 10, 2), RPL_OK);
    fixture f1, f2;
    build(&f1, &a, 1, 0);
    build(&f2, &a, 1, 0);
    assert_true(rpl_hierarchy_equal(&f1.h, &f2.h));
    for (uint32_t k = 0; k + 1 < f1.h.nlevels; k++) {
        const rpl_relax *r1 = &f1.p.relax[k], *r2 = &f2.p.relax[k];
        uint32_t nv = f1.h.levels[k].nverts, nz = r1->interp.start[nv];
        assert_int_equal(nz, r2->interp.start[nv]);
        assert_memory_equal(r1->interp.nbr, r2->interp.nbr, sizeof(uint32_t) * nz);
        assert_memory_equal(r1->interp.w, r2->interp.w, sizeof(double) * nz);
    }
    size_t nc = rpl_pyramid_ncoef(&f1.p, RPL_MODE_EDITING);
    double *c1 = malloc(sizeof(double) * 3 * nc), *c2 = malloc(sizeof(double) * 3 * nc);
    rpl_pyramid_analyze(&f1.p, &f1.w, RPL_MODE_EDITING, a.frames, c1, NULL);
    rpl_pyramid_analyze(&f2.p, &f2.w, RPL_MODE_EDITING, a.frames, c2, NULL);
    assert_memory_equal(c1, c2, sizeof(double) * 3 * nc);
    free(c1);
    free(c2);
    release(&f1);
    release(&f2);
    rpl_anim_free(&a);
}

/* Every real sequence, hierarchy on frame 0: both modes reproduce every frame to 1e-6 of the
 * diagonal. */
static void test_round_trip_shared(void **state)
{
    (void)state;
    if (!test_shared_data())
        skip();
    int nseq;
    test_seq *seq = test_list_sequences(&nseq);
    int seen = 0;
    for (int i = 0; i < nseq; i++) {
        const char *name = seq[i].name;
        rpl_anim a;
        rpl_diag d;
        rpl_diag_clear(&d);
        if (rpl_anim_load(&a, seq[i].pc2, NULL, &d))
            continue;
        fixture fx;
        build(&fx, &a, 0, 0);
        double ew = round_trip_error(&fx, &a, RPL_MODE_WAVELET);
        double ee = round_trip_error(&fx, &a, RPL_MODE_EDITING);
        print_message("%s: %u levels, round trip %.2e (wavelet) %.2e (editing)\n", name,
                      fx.h.nlevels, ew, ee);
        if (!(ew < 1e-6 && ee < 1e-6))
            fail_msg("%s: round trip error %g / %g", name, ew, ee);
        release(&fx);
        rpl_anim_free(&a);
        seen++;
    }
    free(seq);
    assert_true(seen > 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_coefficient_counts),
        cmocka_unit_test(test_one_level),
        cmocka_unit_test(test_round_trip_synthetic),
        cmocka_unit_test(test_planar_details),
        cmocka_unit_test(test_subdivide_keeps_evens),
        cmocka_unit_test(test_sweep_schedule_exact),
        cmocka_unit_test(test_sweep_plan_empty_rows),
        cmocka_unit_test(test_propagate_long_chains),
        cmocka_unit_test(test_wavelet_only_same_bits),
        cmocka_unit_test(test_shaped_fused_same_bits),
        cmocka_unit_test(test_taken_topology_same_pyramid),
        cmocka_unit_test(test_start_modes),
        cmocka_unit_test(test_canonical_frames),
        cmocka_unit_test(test_quantized_closed_loop),
        cmocka_unit_test(test_determinism),
        cmocka_unit_test(test_round_trip_shared),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
