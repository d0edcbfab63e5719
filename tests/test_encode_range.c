/* The encoder on extreme coordinate ranges (src/encode/steps.c, framecheck.c): every input is
 * either coded so that the real decoder accepts it and every vertex lands within the error
 * the step asks for, or refused with RPL_ERR_RANGE and a message, never a stream the decoder
 * rejects. Extents swept by powers of ten from 1e-30 to FLT_MAX, animations far from the
 * origin, coincident vertices, flat meshes, non-finite coordinates, steps too fine. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/decoder.h>
#include <ripple/encoder.h>
#include <ripple/io.h>

#include "common/codec.h"
#include "encode/steps.h"
#include "support.h"
#include "synth.h"

/* The worst error per vertex the asked steps allow: the finest level's normal and two
 * tangential components at max_deviation steps (the coarser levels' and the coarsest
 * positions' bounds are smaller: level_ratio < 1, iframe_ratio < 1). */
static double asked_bound(const rpl_encoder_params *p, double diagonal)
{
    const double s = p->rel_step * diagonal, t = p->tangent_ratio * s;
    return p->max_deviation * sqrt(s * s + 2 * t * t);
}

static double float_spacing(double m)
{
    return m >= FLT_MIN ? ldexp(1.0, ilogb(m) - (FLT_MANT_DIG - 1))
                        : ldexp(1.0, FLT_MIN_EXP - FLT_MANT_DIG);
}

/* The largest error of a vertex of dec against a, each coordinate's error first reduced by
 * the float spacing there (what any float output may be off by). */
static double max_error_beyond_float(const rpl_anim *a, const float *dec)
{
    double worst = 0;
    for (size_t v = 0; v < (size_t)a->mesh.nverts * a->nframes; v++) {
        double e2 = 0;
        for (int k = 0; k < 3; k++) {
            const double x = a->frames[3 * v + k], y = dec[3 * v + k];
            const double e = fmax(fabs(x - y) - float_spacing(fmax(fabs(x), fabs(y))), 0);
            e2 += e * e;
        }
        worst = fmax(worst, sqrt(e2));
    }
    return worst;
}

/* The bounding-box diagonal of every frame (1 when it is 0), as the encoder measures it. */
static double diagonal(const rpl_anim *a)
{
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < 3 * (size_t)a->mesh.nverts * a->nframes; i++) {
        lo[i % 3] = fmin(lo[i % 3], a->frames[i]);
        hi[i % 3] = fmax(hi[i % 3], a->frames[i]);
    }
    double s = 0;
    for (int k = 0; k < 3; k++)
        s += (hi[k] - lo[k]) * (hi[k] - lo[k]);
    return s > 0 && isfinite(s) ? sqrt(s) : 1.0;
}

/* Encodes a at rel; on success the real decoder must accept the stream, give the encoder's
 * reconstruction bit for bit, and every vertex must be within the asked bound (beyond float
 * spacing). On failure the code must be RPL_ERR_RANGE with a message and no stream. Returns
 * 1 when coded, 0 when refused. */
static int code_or_refuse_with(const rpl_anim *a, rpl_encoder_params p, const char *what,
                               rpl_encode_stats *stats)
{
    const double rel = p.rel_step;
    const size_t n = 3 * (size_t)a->mesh.nverts * a->nframes;
    float *rec = malloc(sizeof(float) * n), *dec = malloc(sizeof(float) * n);
    assert_non_null(rec);
    assert_non_null(dec);
    p.reconstruction = rec;
    uint8_t *data = NULL;
    size_t size = 0;
    rpl_encode_stats s;
    rpl_diag d;
    rpl_diag_clear(&d);
    int st = rpl_encode_anim(a, &p, &data, &size, &s, &d);
    int coded = st == RPL_OK;
    if (!coded) {
        if (st != RPL_ERR_RANGE || !d.message[0] || data)
            fail_msg("%s, step %g: %s (%s), stream %p", what, rel, rpl_strerror(st), d.message,
                     (void *)data);
    } else {
        assert_int_equal(s.clamped, 0);
        uint32_t nf = 0;
        char msg[512] = "";
        st = test_decode_all(data, size, NULL, a->mesh.nverts, dec, a->nframes, &nf, msg,
                             sizeof msg);
        if (st != RPL_OK)
            fail_msg("%s, step %g: the decoder refuses the encoder's stream: %s", what, rel,
                     msg);
        assert_int_equal(nf, a->nframes);
        assert_memory_equal(dec, rec, sizeof(float) * n); /* the closed loop, exactly */
        const double bound = asked_bound(&p, diagonal(a)), err = max_error_beyond_float(a, dec);
        if (!(err <= bound * (1 + 1e-9)))
            fail_msg("%s, step %g: a vertex decodes %g off, beyond the %g asked", what, rel,
                     err, bound);
    }
    if (stats)
        *stats = s;
    free(data);
    free(rec);
    free(dec);
    return coded;
}

/* code_or_refuse_with() at rel with the default parameters. */
static int code_or_refuse(const rpl_anim *a, double rel, const char *what)
{
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    p.rel_step = rel;
    return code_or_refuse_with(a, p, what, NULL);
}

/* a's frames scaled by s and moved by t (in double, then rounded to float). */
static void transform(rpl_anim *a, const rpl_anim *src, double s, double t)
{
    for (size_t i = 0; i < 3 * (size_t)src->mesh.nverts * src->nframes; i++)
        a->frames[i] = (float)(s * src->frames[i] + t);
}

static int setup(void **state)
{
    rpl_anim *a = malloc(sizeof *a);
    if (!a || synth_grid(a, 6, 5, 3))
        return -1;
    *state = a;
    return 0;
}

static int teardown(void **state)
{
    rpl_anim_free(*state);
    free(*state);
    return 0;
}

/* A copy of the grid whose frames transform() rewrites. */
static rpl_anim copy_of(const rpl_anim *g)
{
    rpl_anim a = *g;
    const size_t n = sizeof(float) * 3 * (size_t)g->mesh.nverts * g->nframes;
    a.frames = malloc(n);
    assert_non_null(a.frames);
    memcpy(a.frames, g->frames, n);
    return a;
}

/* The grid on [0, s]^2 for every s = 10^-30 ... 10^38 and FLT_MAX: the format carries all of
 * them (steps capped at 2^99, the coarse step raised near FLT_MAX), so every one is coded. */
static void test_extent_sweep(void **state)
{
    const rpl_anim *g = *state;
    rpl_anim a = copy_of(g);
    const double rels[] = {1e-3, 0.1, 1e-5};
    int coded = 0, tried = 0;
    for (int e = -30; e <= 39; e++) {
        const double s = e == 39 ? FLT_MAX : pow(10.0, e);
        transform(&a, g, s, 0);
        for (size_t r = 0; r < sizeof rels / sizeof *rels; r++) {
            char what[64];
            snprintf(what, sizeof what, "extent %g", s);
            coded += code_or_refuse(&a, rels[r], what);
            tried++;
        }
    }
    assert_int_equal(coded, tried);
    free(a.frames);
}

/* The grid of extent 1 moved 10^k away from the origin (k = 0 ... 38): far away the floats
 * themselves are coarser than the step; each is coded within the asked error (beyond float
 * spacing) or refused. Near the origin everything is coded. */
static void test_far_from_origin(void **state)
{
    const rpl_anim *g = *state;
    rpl_anim a = copy_of(g);
    int coded_near = 0, coded = 0;
    char list[256] = "";
    for (int e = 0; e <= 38; e++) {
        transform(&a, g, 1.0, pow(10.0, e));
        char what[64];
        snprintf(what, sizeof what, "offset 1e%d", e);
        int c = code_or_refuse(&a, 1e-3, what);
        coded += c;
        if (e <= 5)
            coded_near += c;
        if (!c)
            snprintf(list + strlen(list), sizeof list - strlen(list), " 1e%d", e);
    }
    printf("# far from the origin: %d of 39 offsets coded; refused:%s\n", coded, list);
    assert_int_equal(coded_near, 6);
    free(a.frames);
}

/* Coincident vertices (a point: the diagonal is 0), at the origin's side and mixed with a
 * coordinate of 3e38 that no single coarse step serves; a flat mesh; NaN and Inf. */
static void test_degenerate(void **state)
{
    const rpl_anim *g = *state;
    rpl_anim a = copy_of(g);
    const size_t nv = a.mesh.nverts, n = 3 * nv * a.nframes;
    for (size_t i = 0; i < n; i++)
        a.frames[i] = 0.5f;
    assert_int_equal(code_or_refuse(&a, 1e-3, "one point"), 1);
    for (size_t i = 0; i < n; i++)
        a.frames[i] = i % 3 == 2 ? 3e38f : 1e30f;
    assert_int_equal(code_or_refuse(&a, 1e-3, "one point at (1e30, 1e30, 3e38)"), 0);
    /* the same with an extent: the step is relative to it, so 1e30 is within the error */
    memcpy(a.frames, g->frames, sizeof(float) * n);
    a.frames[2] = 3e38f;
    assert_int_equal(code_or_refuse(&a, 1e-3, "one vertex at z 3e38"), 1);
    transform(&a, g, 1.0, 0);
    for (size_t i = 2; i < n; i += 3)
        a.frames[i] = 0; /* flat: no extent in z */
    assert_int_equal(code_or_refuse(&a, 1e-3, "flat"), 1);
    for (size_t i = 0; i < n; i += 3)
        a.frames[i] = 7; /* and none in x */
    assert_int_equal(code_or_refuse(&a, 1e-3, "a line"), 1);

    uint8_t *data = NULL;
    size_t size = 0;
    rpl_diag d;
    const float bad[] = {NAN, INFINITY, -INFINITY};
    for (int i = 0; i < 3; i++) {
        transform(&a, g, 1.0, 0);
        a.frames[3 * (nv * 2 + 5) + 1] = bad[i]; /* frame 2, vertex 5, y */
        rpl_diag_clear(&d);
        assert_int_equal(rpl_encode_anim(&a, NULL, &data, &size, NULL, &d), RPL_ERR_NONFINITE);
        assert_null(data);
        assert_int_equal(d.frame, 2);
        assert_int_equal(d.vertex, 5);
        assert_non_null(strstr(d.message, "frame 2, vertex 5"));
    }
    free(a.frames);
}

/* A step so fine that the details leave the quantiser's range: refused, naming the frame
 * and the step; through rate control too (the API, not only the CLI). */
static void test_step_too_fine(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_sphere(&a, 16, 24, 3), RPL_OK); /* 362 vertices, 2 levels */
    assert_int_equal(code_or_refuse(&a, 1e-12, "sphere"), 0);
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    p.rel_step = 1e-12;
    uint8_t *data = NULL;
    size_t size = 0;
    rpl_diag d;
    rpl_diag_clear(&d);
    assert_int_equal(rpl_encode_anim(&a, &p, &data, &size, NULL, &d), RPL_ERR_RANGE);
    assert_non_null(strstr(d.message, "frame 0"));
    assert_non_null(strstr(d.message, "too fine"));
    assert_int_equal(d.frame, 0);
    /* the coincident far point through rate control: every pass is refused */
    rpl_anim_free(&a);
    assert_int_equal(synth_grid(&a, 3, 3, 2), RPL_OK);
    for (size_t i = 0; i < 3 * (size_t)a.mesh.nverts * a.nframes; i++)
        a.frames[i] = i % 3 == 2 ? 3e38f : 1e30f;
    rpl_encoder_default_params(&p);
    p.max_error = 0.01;
    rpl_diag_clear(&d);
    assert_int_equal(rpl_encode_anim(&a, &p, &data, &size, NULL, &d), RPL_ERR_RANGE);
    assert_null(data);
    assert_non_null(strstr(d.message, "near the origin"));
    rpl_anim_free(&a);
}

/* The diagnostics of an encode of a with p that must be refused (RPL_ERR_RANGE, no stream). */
static rpl_diag refused(const rpl_anim *a, const rpl_encoder_params *p)
{
    rpl_diag d;
    rpl_diag_clear(&d);
    uint8_t *data = NULL;
    size_t size = 0;
    assert_int_equal(rpl_encode_anim(a, p, &data, &size, NULL, &d), RPL_ERR_RANGE);
    assert_null(data);
    return d;
}

/* The same guarantees with block starts decided by trial encodes (encode/blockcode.h), where
 * every frame is coded twice, once as the cut and once in the open block: a cloth that folds
 * (the adaptive hierarchy proposes blocks) moved 10^k from the origin, k = 0 ... 38, and at a
 * step too fine for its details. Every frame either way is checked (encode/framecheck.h):
 * whatever the trials keep decodes within the asked error, or the encode is refused. */
static void test_trials_checked(void **state)
{
    (void)state;
    rpl_anim g, a;
    assert_int_equal(synth_grid(&g, 12, 12, 16), RPL_OK);
    const size_t fs = 3 * (size_t)g.mesh.nverts;
    for (uint32_t f = 0; f < g.nframes; f++)
        for (uint32_t v = 0; v < g.mesh.nverts; v++)
            g.frames[fs * f + 3 * v + 2] *= 3.0f * (float)f / (float)(g.nframes - 1);
    a = copy_of(&g);
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    p.rel_step = 5e-4;
    p.hierarchy = RPL_HIERARCHY_ADAPTIVE;
    p.block_threshold = 0;
    p.min_block = 4;
    p.block_trial = 1;
    /* the cloth's input triangle order: the trial counts below are those of its hierarchy */
    p.mesh_order = RPL_MESH_ORDER_KEEP;
    /* the steps below (1e-9 refused, 2e-9 coded) are where the coarse step floor meets the
     * asked bound at the I-frame ratio 0.25 (the one-block default, 0.6, floors the coarse
     * step less and codes 1e-9) and max_deviation 1 (the asked bound grows with it: the
     * default, 1.25, codes 1e-9 too): pinned */
    p.iframe_ratio = RPL_ENCODER_IFRAME_RATIO_BLOCKS;
    p.max_deviation = 1.0;
    int coded = 0, coded_near = 0;
    uint32_t trials = 0, trials_near = 0;
    char list[256] = "";
    for (int e = 0; e <= 38; e++) {
        transform(&a, &g, 1.0, e ? pow(10.0, e) : 0);
        char what[64];
        snprintf(what, sizeof what, "trials, offset 1e%d", e);
        rpl_encode_stats st;
        memset(&st, 0, sizeof st);
        const int c = code_or_refuse_with(&a, p, what, &st);
        coded += c;
        if (c)
            trials += st.block_trials;
        if (e <= 3) {
            coded_near += c;
            trials_near += c ? st.block_trials : 0;
        }
        if (!c)
            snprintf(list + strlen(list), sizeof list - strlen(list), " 1e%d", e);
    }
    printf("# trials far from the origin: %d of 39 offsets coded (%u trials); refused:%s\n",
           coded, trials, list);
    assert_int_equal(coded_near, 4);
    assert_true(trials_near >= 4); /* the trials ran: a cut was proposed in each */

    /* too fine a step for the details: refused with the frame named, trials or not */
    transform(&a, &g, 1.0, 0);
    /* the cloth still for 8 frames, then folding: at a step of 1e-9 the coarse step floor
     * (coordinates up to 1: at least 2^-29 of them) misses the asked bound at the first
     * moving frame, 9, where the planner proposes a block (0-3, 4-8, 9-15): frame 9 is coded
     * as a trial, first as the cut, which the checks refuse (the cut is not taken), then in
     * the open block, which they refuse too: the encode fails naming frame 9, as without
     * trials */
    for (uint32_t f = 0; f < g.nframes; f++)
        memcpy(a.frames + fs * f, g.frames + fs * (f < 8 ? 0 : f - 8), sizeof(float) * fs);
    p.rel_step = 1e-9;
    for (int t = 0; t < 2; t++) {
        p.block_trial = t;
        const rpl_diag d = refused(&a, &p);
        assert_int_equal(d.frame, 9);
        assert_non_null(strstr(d.message, "frame 9, vertex"));
    }
    /* a step a little coarser codes it, with the trials run */
    p.rel_step = 2e-9;
    rpl_encode_stats st;
    assert_int_equal(code_or_refuse_with(&a, p, "still, then folding", &st), 1);
    assert_int_equal(st.block_trials, 2);
    transform(&a, &g, 1.0, 0);
    p.rel_step = 1e-12;
    const rpl_diag d = refused(&a, &p);
    assert_non_null(strstr(d.message, "too fine"));
    assert_true(d.frame >= 0);
    free(a.frames);
    rpl_anim_free(&g);
}

/* The encoder's largest step is the largest power of two below the format's limit, the one
 * constant the decoder checks (common/codec.h): 2^99 for 10^30. Steps asked above it come out
 * exactly at it (the coarse step at half), and no step of a plan reaches the limit. */
static void test_step_limit(void **state)
{
    (void)state;
    const double smax = RPL_ENCODE_STEP_MAX;
    assert_true(smax == 0x1p99);
    assert_true(smax < RPL_STEP_LIMIT && 2 * smax >= RPL_STEP_LIMIT);
    const double diagonals[] = {1, 1e29, 1e30, 1e34, FLT_MAX};
    for (size_t i = 0; i < sizeof diagonals / sizeof *diagonals; i++) {
        rpl_step_plan sp;
        rpl_encode_steps(4, 0.01, diagonals[i], 2, 0.5, diagonals[i], &sp);
        for (int k = 0; k < 4; k++) {
            assert_true(sp.step[k] > 0 && sp.step[k] < RPL_STEP_LIMIT);
            assert_true(sp.step[k] == fmin(sp.asked[k], smax));
        }
        assert_true(sp.coarse_step > 0 && sp.coarse_step < RPL_STEP_LIMIT);
        assert_true(sp.iframe_ratio * sp.coarse_step < RPL_STEP_LIMIT);
        assert_int_equal(sp.capped, sp.asked[3] > smax);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_extent_sweep),
        cmocka_unit_test(test_far_from_origin),
        cmocka_unit_test(test_degenerate),
        cmocka_unit_test(test_step_too_fine),
        cmocka_unit_test(test_trials_checked),
        cmocka_unit_test(test_step_limit),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
