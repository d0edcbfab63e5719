/* Editing (src/edit/, docs/editing.md): identity, constraints, band gains, drags, basis
 * smoothing on synthetic animations, and edit scripts (when built with jansson). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "edit/engine.h"
#include "encode/blockplan.h"
#include "encode/decimate.h"
#include "support.h"
#include "synth.h"
#ifdef RPL_HAVE_EDIT_SCRIPT
#include <ripple/edit.h>
#include "edit/region.h"
#include "edit/script.h"
#endif

static const double PI = 3.14159265358979323846;

/* A grid on [0,1]^2 with deterministic bumps (amp) that bends over time about the line
 * x = 0.5: the half x > 0.5 turns about the y axis by up to max_angle on the last frame;
 * shift moves everything along x by shift per frame. */
static void bent_grid(rpl_anim *a, unsigned n, unsigned nframes, double amp, double max_angle,
                      double shift)
{
    assert_int_equal(synth_grid(a, n, n, nframes), RPL_OK);
    const uint32_t nv = a->mesh.nverts;
    for (unsigned f = 0; f < nframes; f++) {
        double th = nframes > 1 ? max_angle * f / (nframes - 1) : 0;
        float *p = a->frames + 3 * (size_t)nv * f;
        for (unsigned j = 0; j <= n; j++)
            for (unsigned i = 0; i <= n; i++) {
                uint32_t v = j * (n + 1) + i;
                double x = (double)i / n, y = (double)j / n;
                /* a hash-like, deterministic bump pattern */
                double z = amp * (sin(37.0 * x + 11.0 * y) * cos(23.0 * y - 7.0 * x));
                if (x > 0.5) {
                    double dx = x - 0.5;
                    double rx = 0.5 + dx * cos(th) - z * sin(th);
                    double rz = dx * sin(th) + z * cos(th);
                    x = rx;
                    z = rz;
                }
                p[3 * v] = (float)(x + shift * f);
                p[3 * v + 1] = (float)y;
                p[3 * v + 2] = (float)z;
            }
    }
}

typedef struct fx {
    rpl_anim a;
    rpl_hierarchy h[2];
    int nh;
    rpl_block_plan plan; /**< setup_adaptive: the time-varying hierarchy's blocks */
    rpl_edit_pyramids b;
    rpl_edit_engine ed;
    double *out;
} fx;

static void hier(rpl_hierarchy *h, const rpl_anim *a, uint32_t ref, double ratio)
{
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    dp.remove_fraction = ratio;
    dp.min_vertices = 8;
    rpl_diag d;
    rpl_diag_clear(&d);
    if (rpl_decimate(h, a->mesh.tris, a->mesh.ntris, a->mesh.nverts,
                     a->frames + 3 * (size_t)a->mesh.nverts * ref, &dp, NULL, &d))
        fail_msg("decimate: %s", d.message);
    assert_true(h->nlevels >= 3);
}

/* One hierarchy (from frame 0), a pyramid per frames_per_basis frames; or, with switch_at,
 * a second hierarchy (another decimation ratio) from that frame on. */
static void setup_fx(fx *x, uint32_t fpb, uint32_t switch_at)
{
    hier(&x->h[0], &x->a, 0, 0.75);
    x->nh = 1;
    rpl_edit_block blocks[2] = {{0, &x->h[0]}, {switch_at, &x->h[1]}};
    if (switch_at) {
        hier(&x->h[1], &x->a, switch_at, 0.6);
        x->nh = 2;
    }
    assert_int_equal(rpl_edit_pyramids_init(&x->b, blocks, (uint32_t)x->nh, fpb, x->a.frames,
                                          x->a.mesh.nverts, x->a.nframes, 8, NULL),
                     RPL_OK);
    assert_int_equal(rpl_edit_engine_init(&x->ed, &x->a.mesh, x->a.frames, x->a.nframes,
                                     rpl_edit_pyramids_provider(&x->b)),
                     RPL_OK);
    x->out = malloc(sizeof(double) * 3 * x->a.mesh.nverts * x->a.nframes);
    assert_non_null(x->out);
}

/* The time-varying hierarchy (paper §3.2, §3.4) as `ripple edit --hierarchy adaptive` builds
 * it: h[0] from frame 0 adapted over the frames, a block wherever the adapted hierarchy beats
 * the block's by threshold (blocks of at least min_block frames, no random-access blocks). */
static void setup_adaptive(fx *x, uint32_t fpb, double threshold, uint32_t min_block)
{
    hier(&x->h[0], &x->a, 0, 0.75);
    x->nh = 1;
    rpl_encoder_params ep;
    rpl_encoder_default_params(&ep);
    ep.hierarchy = RPL_HIERARCHY_ADAPTIVE;
    ep.block_threshold = threshold;
    ep.min_block = min_block;
    rpl_diag d;
    rpl_diag_clear(&d);
    if (rpl_block_plan_adaptive(&x->plan, &x->a, &x->h[0], x->a.nframes, &ep, NULL, NULL, &d))
        fail_msg("block plan: %s", d.message);
    rpl_edit_block *blocks = malloc(sizeof *blocks * x->plan.nblocks);
    assert_non_null(blocks);
    for (uint32_t i = 0; i < x->plan.nblocks; i++) {
        blocks[i].first = x->plan.b[i].first_frame;
        blocks[i].h = i ? &x->plan.b[i].h : &x->h[0]; /* block 0: the stream's (h[0]) */
    }
    assert_int_equal(rpl_edit_pyramids_init(&x->b, blocks, x->plan.nblocks, fpb, x->a.frames,
                                          x->a.mesh.nverts, x->a.nframes, 8, NULL),
                     RPL_OK);
    free(blocks);
    assert_int_equal(rpl_edit_engine_init(&x->ed, &x->a.mesh, x->a.frames, x->a.nframes,
                                     rpl_edit_pyramids_provider(&x->b)),
                     RPL_OK);
    x->out = malloc(sizeof(double) * 3 * x->a.mesh.nverts * x->a.nframes);
    assert_non_null(x->out);
}

static void free_fx(fx *x)
{
    rpl_block_plan_free(&x->plan);
    rpl_edit_engine_free(&x->ed);
    rpl_edit_pyramids_free(&x->b);
    for (int i = 0; i < x->nh; i++)
        rpl_hierarchy_free(&x->h[i]);
    rpl_anim_free(&x->a);
    free(x->out);
}

/* Runs s on every frame into x->out. */
/* Adds to s a band filter on levels 0..2 with the same normal and tangential gains. */
static void add_band3(rpl_edit_set *s, double gains[3])
{
    rpl_edit_band b;
    memset(&b, 0, sizeof b);
    b.nlevels = 3;
    b.gain_n = gains;
    b.gain_t = gains;
    assert_int_equal(rpl_edit_set_add_band(s, &b), RPL_OK);
}

static void run_all(fx *x, const rpl_edit_set *s, uint32_t window, double *mean_bases)
{
    rpl_diag d;
    rpl_diag_clear(&d);
    const size_t n3 = 3 * (size_t)x->a.mesh.nverts;
    double nb = 0;
    for (uint32_t f = 0; f < x->a.nframes; f++) {
        uint32_t used = 0;
        int st = rpl_edit_engine_frame(&x->ed, s, f, window, x->out + n3 * f, &used, &d);
        if (st)
            fail_msg("frame %u: %d %s", f, st, d.message);
        nb += used;
    }
    if (mean_bases)
        *mean_bases = nb / x->a.nframes;
}

static double bbox_diag(const rpl_anim *a)
{
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (size_t i = 0; i < 3 * (size_t)a->mesh.nverts * a->nframes; i++) {
        lo[i % 3] = fmin(lo[i % 3], a->frames[i]);
        hi[i % 3] = fmax(hi[i % 3], a->frames[i]);
    }
    return sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

static double max_err(const fx *x)
{
    double e = 0;
    for (size_t i = 0; i < 3 * (size_t)x->a.mesh.nverts * x->a.nframes; i++) {
        double d = fabs(x->out[i] - x->a.frames[i]);
        if (!(d <= e))
            e = d;
    }
    return e;
}

static void test_identity(void **state)
{
    (void)state;
    fx x;
    memset(&x, 0, sizeof x);
    bent_grid(&x.a, 16, 8, 0.02, 1.0, 0.0);
    setup_fx(&x, 1, 0);
    rpl_edit_set s;
    rpl_edit_set_init(&s);
    const double diag = bbox_diag(&x.a);
    run_all(&x, &s, 0, NULL);
    assert_true(max_err(&x) < 1e-6 * diag);
    double nb;
    run_all(&x, &s, 2, &nb);
    assert_true(max_err(&x) < 1e-6 * diag);
    assert_true(nb > 1.0); /* a pyramid per frame: several bases in each window */
    /* identity filters that are not empty: gains 1, a zero drag */
    double ones[3] = {1, 1, 1};
    add_band3(&s, ones);
    rpl_edit_group g;
    const double zero[3] = {0, 0, 0};
    assert_int_equal(rpl_edit_engine_drag(&x.ed, 0, 40, 2, zero, &g, NULL), RPL_OK);
    assert_int_equal(rpl_edit_set_add_group(&s, &g), RPL_OK);
    rpl_edit_group_free(&g);
    run_all(&x, &s, 1, NULL);
    assert_true(max_err(&x) < 1e-6 * diag);
    rpl_edit_set_free(&s);
    free_fx(&x);
}

static void test_hard_constraint(void **state)
{
    (void)state;
    fx x;
    memset(&x, 0, sizeof x);
    bent_grid(&x.a, 16, 10, 0.02, 1.0, 0.0);
    setup_fx(&x, 1, 0);
    rpl_edit_set s;
    rpl_edit_set_init(&s);
    const uint32_t v = 3; /* a bottom-edge vertex: pinned 0.2 above its rest place */
    double kf[4] = {0, 3, 6, 9}, kw[4] = {0, 1, 1, 0};
    rpl_edit_constraint c;
    memset(&c, 0, sizeof c);
    c.vertex = v;
    c.level = 2;
    c.weight = 1.0;
    c.target[0] = 3.0 / 16;
    c.target[1] = 0.0;
    c.target[2] = 0.2;
    c.keys.nkeys = 4;
    c.keys.frame = kf;
    c.keys.weight = kw;
    assert_int_equal(rpl_edit_set_add_constraint(&s, &c), RPL_OK);
    run_all(&x, &s, 0, NULL);
    const size_t n3 = 3 * (size_t)x.a.mesh.nverts;
    for (uint32_t f = 3; f <= 6; f++)
        for (int k = 0; k < 3; k++)
            assert_true(x.out[n3 * f + 3 * v + k] == c.target[k]);
    /* frame 0 (weight 0) is untouched; a neighbour moved with the pin (level 2) */
    assert_true(fabs(x.out[3 * v + 2] - x.a.frames[3 * v + 2]) < 1e-6);
    const double *o4 = x.out + n3 * 4;
    const float *a4 = x.a.frames + n3 * 4;
    assert_true(o4[3 * 5 + 2] - a4[3 * 5 + 2] > 0.02);
    /* with basis smoothing too (every pass is exact, so is the average) */
    run_all(&x, &s, 2, NULL);
    for (int k = 0; k < 3; k++)
        assert_true(fabs(x.out[n3 * 4 + 3 * v + k] - c.target[k]) < 1e-12);
    rpl_edit_set_free(&s);
    free_fx(&x);
}

/* Mean magnitude of the uniform discrete Laplacian over interior grid vertices. */
static double roughness(const double *p, unsigned n)
{
    double sum = 0;
    unsigned cnt = 0;
    for (unsigned j = 1; j < n; j++)
        for (unsigned i = 1; i < n; i++) {
            uint32_t v = j * (n + 1) + i, nb[4] = {v - 1, v + 1, v - n - 1, v + n + 1};
            double l[3] = {0, 0, 0};
            for (int q = 0; q < 4; q++)
                for (int c = 0; c < 3; c++)
                    l[c] += 0.25 * p[3 * nb[q] + c];
            for (int c = 0; c < 3; c++)
                l[c] -= p[3 * v + c];
            sum += sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
            cnt++;
        }
    return sum / cnt;
}

static void test_band_gains(void **state)
{
    (void)state;
    fx x;
    memset(&x, 0, sizeof x);
    const unsigned n = 24;
    bent_grid(&x.a, n, 3, 0.0, 0.0, 0.0);
    /* capture noise: a deterministic high-frequency z pattern */
    for (size_t i = 0; i < (size_t)x.a.mesh.nverts * x.a.nframes; i++)
        x.a.frames[3 * i + 2] += (float)(0.01 * (((i * 2654435761u) >> 13) % 1000 / 500.0 - 1));
    setup_fx(&x, 1, 0);
    double *orig = malloc(sizeof(double) * 3 * x.a.mesh.nverts);
    for (size_t i = 0; i < 3 * (size_t)x.a.mesh.nverts; i++)
        orig[i] = x.a.frames[3 * (size_t)x.a.mesh.nverts + i];
    const double r0 = roughness(orig, n);
    rpl_edit_set s;
    rpl_edit_set_init(&s);
    double g0[3] = {0, 0, 0}, g2[3] = {2, 2, 2};
    add_band3(&s, g0);
    run_all(&x, &s, 0, NULL);
    const double rs = roughness(x.out + 3 * (size_t)x.a.mesh.nverts, n);
    print_message("# roughness: input %.4g, zero fine gains %.4g\n", r0, rs);
    assert_true(rs < r0 / 5);
    rpl_edit_set_free(&s);
    add_band3(&s, g2);
    run_all(&x, &s, 0, NULL);
    const double re = roughness(x.out + 3 * (size_t)x.a.mesh.nverts, n);
    print_message("# roughness: gains 2 %.4g\n", re);
    assert_true(re > 1.5 * r0);
    rpl_edit_set_free(&s);
    free(orig);
    free_fx(&x);
}

/* Vertices of frame f moved by more than thr. */
static uint32_t moved(const fx *x, uint32_t f, double thr)
{
    const size_t n3 = 3 * (size_t)x->a.mesh.nverts;
    uint32_t c = 0;
    for (uint32_t v = 0; v < x->a.mesh.nverts; v++) {
        double d2 = 0;
        for (int k = 0; k < 3; k++) {
            double d = x->out[n3 * f + 3 * v + k] - x->a.frames[n3 * f + 3 * v + k];
            d2 += d * d;
        }
        c += d2 > thr * thr;
    }
    return c;
}

static void test_drag(void **state)
{
    (void)state;
    fx x;
    memset(&x, 0, sizeof x);
    const unsigned n = 20;
    const uint32_t nf = 6;
    bent_grid(&x.a, n, nf, 0.0, PI / 2, 0.0);
    setup_fx(&x, 1, 0);
    const uint32_t v = 10 * (n + 1) + 15; /* x = 0.75: on the half that bends */
    const double off[3] = {0, 0, 0.05};
    uint32_t count[2];
    double cosn[2];
    uint32_t top;
    assert_int_equal(rpl_edit_engine_top_level(&x.ed, 0, &top, NULL), RPL_OK);
    assert_true(top >= 2);
    for (int t = 0; t < 2; t++) {
        const uint32_t level = t ? top : 1;
        rpl_edit_set s;
        rpl_edit_set_init(&s);
        rpl_edit_group g;
        assert_int_equal(rpl_edit_engine_drag(&x.ed, 0, v, level, off, &g, NULL), RPL_OK);
        assert_int_equal(rpl_edit_set_add_group(&s, &g), RPL_OK);
        rpl_edit_group_free(&g);
        run_all(&x, &s, 0, NULL);
        count[t] = moved(&x, 0, 0.005);
        /* on the last frame the half has turned by 90 degrees: the surface normal there is
         * -x (z turned about y by +90 degrees gives (sin th, 0, cos th)·... ), so the moved
         * region's mean displacement must turn with it, away from the original +z */
        const size_t n3 = 3 * (size_t)x.a.mesh.nverts;
        double dsum[3] = {0, 0, 0};
        for (uint32_t q = 0; q < x.a.mesh.nverts; q++)
            for (int k = 0; k < 3; k++)
                dsum[k] += x.out[n3 * (nf - 1) + 3 * q + k] - x.a.frames[n3 * (nf - 1) + 3 * q + k];
        double len = sqrt(dsum[0] * dsum[0] + dsum[1] * dsum[1] + dsum[2] * dsum[2]);
        /* rotation of (0, 0, 1) by th about y, as bent_grid: (-sin th, 0, cos th) */
        cosn[t] = len > 0 ? -dsum[0] / len : 0;
        print_message("# drag level %u: %u vertices moved on frame 0; on the bent frame the "
                      "displacement's cosine with the turned normal is %.3f (with +z %.3f)\n",
                      level, count[t], cosn[t], len > 0 ? dsum[2] / len : 0);
        rpl_edit_set_free(&s);
    }
    assert_true(count[1] > 2 * count[0]);
    assert_true(count[0] >= 1);
    assert_true(cosn[0] > 0.8 && cosn[1] > 0.8);
    free_fx(&x);
}

/* Two equal drags of one vertex on one frame: under averaging semantics the effect of one,
 * under cumulative semantics the effect of one drag of twice the offset (exactly: e + e and
 * (e + e) / 2 are exact in floating point). */
static void test_semantics(void **state)
{
    (void)state;
    fx x;
    memset(&x, 0, sizeof x);
    bent_grid(&x.a, 16, 4, 0.0, 0.8, 0.0);
    setup_fx(&x, 1, 0);
    const size_t n = 3 * (size_t)x.a.mesh.nverts * x.a.nframes;
    double *ref = malloc(sizeof(double) * n);
    for (int cumulative = 0; cumulative < 2; cumulative++) {
        for (int pass = 0; pass < 2; pass++) { /* pass 0: the single drag, 1: the pair */
            const double off[3] = {0, 0, pass == 0 && cumulative ? 0.1 : 0.05};
            rpl_edit_set s;
            rpl_edit_set_init(&s);
            s.semantics = cumulative ? RPL_EDIT_CUMULATIVE : RPL_EDIT_AVERAGING;
            for (int i = 0; i < pass + 1; i++) {
                rpl_edit_group g;
                assert_int_equal(rpl_edit_engine_drag(&x.ed, 0, 100, 1, off, &g, NULL), RPL_OK);
                assert_int_equal(rpl_edit_set_add_group(&s, &g), RPL_OK);
                rpl_edit_group_free(&g);
            }
            run_all(&x, &s, 0, NULL);
            if (pass == 0)
                memcpy(ref, x.out, sizeof(double) * n);
            else
                assert_memory_equal(ref, x.out, sizeof(double) * n);
            rpl_edit_set_free(&s);
        }
    }
    free(ref);
    free_fx(&x);
}

/* max over frames of sum over vertices of |D(f+1) - 2 D(f) + D(f-1)|, D = out - input */
static double second_diff(const fx *x)
{
    const size_t n3 = 3 * (size_t)x->a.mesh.nverts;
    double worst = 0;
    for (uint32_t f = 1; f + 1 < x->a.nframes; f++) {
        double s = 0;
        for (size_t i = 0; i < n3; i++) {
            double d0 = x->out[n3 * (f - 1) + i] - x->a.frames[n3 * (f - 1) + i];
            double d1 = x->out[n3 * f + i] - x->a.frames[n3 * f + i];
            double d2 = x->out[n3 * (f + 1) + i] - x->a.frames[n3 * (f + 1) + i];
            s += fabs(d2 - 2 * d1 + d0);
        }
        if (s > worst)
            worst = s;
    }
    return worst;
}

/* A low-pass edit (levels 0..2 gains 0, 0.5, 2) of x without and with basis smoothing
 * (window 3): the latter's temporal second difference is under half the former's. Returns
 * the mean number of bases per frame with smoothing. */
static double check_smoothing(fx *x, rpl_edit_set *s)
{
    double g[3] = {0, 0.5, 2};
    add_band3(s, g);
    run_all(x, s, 0, NULL);
    const double j0 = second_diff(x);
    double nb;
    run_all(x, s, 3, &nb);
    const double j3 = second_diff(x);
    print_message("# temporal second difference of the edit: %.4g without, %.4g with basis "
                  "smoothing (window 3, %.3f bases per frame)\n", j0, j3, nb);
    assert_true(j3 < 0.5 * j0);
    return nb;
}

static void test_basis_smoothing(void **state)
{
    (void)state;
    fx x;
    memset(&x, 0, sizeof x);
    bent_grid(&x.a, 20, 16, 0.03, 0.3, 0.002);
    setup_fx(&x, 0, 8); /* hierarchy A on frames 0..7, B from 8 on: one basis per block */
    rpl_edit_set s;
    rpl_edit_set_init(&s);
    const double nb = check_smoothing(&x, &s);
    assert_true(nb > 1.0 && nb < 2.0); /* only frames near the switch use two bases */
    rpl_edit_set_free(&s);
    free_fx(&x);
}

/* The adapted hierarchy of a morph (a sphere stretching into a bumpy, elongated shape)
 * changes every few frames; with one basis per block, a low-pass edit jumps where the
 * hierarchy does, and basis smoothing over the blocks in the window spreads the jump. */
static void test_adaptive_basis_smoothing(void **state)
{
    (void)state;
    fx x;
    memset(&x, 0, sizeof x);
    assert_int_equal(synth_morph(&x.a, 12, 24, 24), RPL_OK);
    setup_adaptive(&x, 0, 0.001, 2);
    print_message("# adaptive hierarchy of the morph: %u blocks over %u frames\n",
                  x.plan.nblocks, x.a.nframes);
    assert_true(x.plan.nblocks > 2);
    rpl_edit_set s;
    rpl_edit_set_init(&s);
    const double nb = check_smoothing(&x, &s);
    assert_true(nb > 1.0);
    rpl_edit_set_free(&s);
    free_fx(&x);
}

/* Identity filters on the time-varying hierarchy reproduce the input, with one pyramid per
 * frame or per block, with and without basis smoothing (every pass is exact). */
static void test_adaptive_identity(void **state)
{
    (void)state;
    for (uint32_t fpb = 0; fpb < 2; fpb++) {
        fx x;
        memset(&x, 0, sizeof x);
        assert_int_equal(synth_morph(&x.a, 12, 24, 16), RPL_OK);
        setup_adaptive(&x, fpb, 0.001, 2);
        assert_true(x.plan.nblocks > 1);
        rpl_edit_set s;
        rpl_edit_set_init(&s);
        double ones[3] = {1, 1, 1};
        add_band3(&s, ones);
        const double diag = bbox_diag(&x.a);
        run_all(&x, &s, 0, NULL);
        assert_true(max_err(&x) < 1e-6 * diag);
        double nb;
        run_all(&x, &s, 3, &nb);
        assert_true(max_err(&x) < 1e-6 * diag);
        assert_true(nb > 1.0);
        rpl_edit_set_free(&s);
        free_fx(&x);
    }
}

/* Every real sequence (../shared/data; skipped without it), first 8 frames: identity with
 * and without basis smoothing reproduces them to 1e-6 of the diagonal; a hard constraint on
 * the middle vertex at the top level is exact. */
static void test_real_sequences(void **state)
{
    (void)state;
    if (!test_shared_data())
        skip();
    int nseq;
    test_seq *seq = test_list_sequences(&nseq);
    int seen = 0;
    for (int i = 0; i < nseq; i++) {
        const char *path = seq[i].pc2;
        fx x;
        memset(&x, 0, sizeof x);
        rpl_diag d;
        rpl_diag_clear(&d);
        if (rpl_anim_load(&x.a, path, NULL, &d))
            fail_msg("%s: %s", path, d.message);
        if (x.a.nframes > 8)
            x.a.nframes = 8; /* the first frames are enough (the arrays stay as loaded) */
        setup_fx(&x, 1, 0);
        const double diag = bbox_diag(&x.a);
        rpl_edit_set s;
        rpl_edit_set_init(&s);
        run_all(&x, &s, 0, NULL);
        const double e0 = max_err(&x) / diag;
        run_all(&x, &s, 2, NULL);
        const double e2 = max_err(&x) / diag;
        uint32_t top;
        assert_int_equal(rpl_edit_engine_top_level(&x.ed, 0, &top, NULL), RPL_OK);
        rpl_edit_constraint c;
        memset(&c, 0, sizeof c);
        c.vertex = x.a.mesh.nverts / 2;
        c.level = top;
        c.weight = 1;
        for (int k = 0; k < 3; k++)
            c.target[k] = x.a.frames[3 * (size_t)c.vertex + k] + 0.01 * diag;
        assert_int_equal(rpl_edit_set_add_constraint(&s, &c), RPL_OK);
        run_all(&x, &s, 0, NULL);
        const size_t n3 = 3 * (size_t)x.a.mesh.nverts;
        for (uint32_t f = 0; f < x.a.nframes; f++)
            for (int k = 0; k < 3; k++)
                assert_true(x.out[n3 * f + 3 * c.vertex + k] == c.target[k]);
        print_message("# %s: %u vertices, %u levels: identity error %.2e (basis smoothing "
                      "W=2: %.2e) of the diagonal; hard constraint exact\n",
                      seq[i].name, x.a.mesh.nverts, x.h[0].nlevels, e0, e2);
        assert_true(e0 < 1e-6 && e2 < 1e-6);
        rpl_edit_set_free(&s);
        free_fx(&x);
        seen++;
    }
    free(seq);
    assert_true(seen > 0);
}

#ifdef RPL_HAVE_EDIT_SCRIPT
#include <png.h>

/* A fixture for scripts: a 16 x 16 bent grid, a pyramid per frame, a scratch folder with a
 * 32 x 32 PNG (a bright square in the middle) and a trajectory file. */
static fx sx;
static char *sdir;

static int script_setup(void **state)
{
    (void)state;
    memset(&sx, 0, sizeof sx);
    bent_grid(&sx.a, 16, 6, 0.0, 0.6, 0.0);
    setup_fx(&sx, 1, 0);
    sdir = test_scratch_dir("edit_script");
    uint8_t pix[32 * 32];
    for (int y = 0; y < 32; y++)
        for (int x = 0; x < 32; x++)
            pix[32 * y + x] = (x >= 8 && x < 24 && y >= 8 && y < 24) ? 255 : 0;
    png_image pi;
    memset(&pi, 0, sizeof pi);
    pi.version = PNG_IMAGE_VERSION;
    pi.width = 32;
    pi.height = 32;
    pi.format = PNG_FORMAT_GRAY;
    char *png = test_join(sdir, "square.png");
    int ok = png_image_write_to_file(&pi, png, 0, pix, 0, NULL);
    free(png);
    char *traj = test_join(sdir, "path.txt");
    char text[4096] = "# x y z per frame\n";
    for (int f = 0; f < 6; f++)
        snprintf(text + strlen(text), sizeof text - strlen(text), "%g 0 %g\n", 0.1 * f, 0.05 * f);
    test_write_text(traj, text);
    free(traj);
    return ok ? 0 : -1;
}

static int script_teardown(void **state)
{
    (void)state;
    free_fx(&sx);
    test_remove_tree(sdir);
    free(sdir);
    return 0;
}

/* Parses text as the script sdir/name; returns the status, the message in d. */
static int parse(const char *text, rpl_edit_set *s, rpl_diag *d)
{
    char *name = test_join(sdir, "edits.json");
    rpl_diag_clear(d);
    rpl_edit_set_init(s);
    int st = rpl_edit_script_parse(text, strlen(text), name, &sx.ed, &sx.a.mesh, s, d);
    free(name);
    return st;
}

static void expect_error(const char *text, int code, const char *needle)
{
    rpl_edit_set s;
    rpl_diag d;
    int st = parse(text, &s, &d);
    rpl_edit_set_free(&s);
    print_message("# %s\n", d.message);
    assert_int_equal(st, code);
    if (!test_diag_has(&d, needle))
        fail_msg("message '%s' lacks '%s'", d.message, needle);
}

static void test_script_errors(void **state)
{
    (void)state;
    expect_error("{\"edits\": [\n  {\"type\": \"band\", \"gains\": [0, 1,]}\n]}", RPL_ERR_FORMAT,
                 "edits.json:2:");
    expect_error("{\"edits\": [{\"type\": \"band\", \"gains\": [1]}, {\"type\": \"twirl\"}]}",
                 RPL_ERR_FORMAT, "edits[1]: unknown type 'twirl'");
    expect_error("{\"edits\": [{\"type\": \"drag\", \"vertex\": 3, \"level\": 9, \"offset\": [0,0,1]}]}",
                 RPL_ERR_FORMAT, "edits[0] (drag): 'level' 9 out of range");
    expect_error("{\"edits\": [{\"type\": \"constraint\", \"vertex\": 100000, \"target\": [0,0,0]}]}",
                 RPL_ERR_FORMAT, "edits[0] (constraint): 'vertex' 100000 out of range 0..288");
    expect_error("{\"edits\": [{\"type\": \"emboss\", \"image\": \"nope.png\", \"depth\": 0.1, "
                 "\"vertex\": 5, \"radius\": 0.2}]}",
                 RPL_ERR_IO, "edits[0] (emboss): image '");
    expect_error("{\"edits\": [{\"type\": \"band\", \"gains\": [1, 1, 1, 1, 1, 1, 1, 1]}]}",
                 RPL_ERR_FORMAT, "edits[0] (band): 'gains' has 8 gains: level 7 out of range");
    expect_error("{\"edits\": [{\"type\": \"drag\", \"vertex\": 3, \"level\": 1, \"ofset\": [0,0,1]}]}",
                 RPL_ERR_FORMAT, "unknown member 'ofset'");
    expect_error("{\"edits\": [{\"type\": \"band\", \"gains\": [1], \"keys\": [[5, 1], [2, 0]]}]}",
                 RPL_ERR_FORMAT, "keys[1]: frames must be >= 0 and increasing");
    expect_error("[1, 2]", RPL_ERR_FORMAT, "must be an object");
    expect_error("{\"edits\": [{\"type\": \"constraint\", \"vertex\": 1, \"trajectory\": \".\"}]}",
                 RPL_ERR_IO, "edits[0] (constraint): trajectory '");
    expect_error("{\"edits\": [{\"type\": \"constraint\", \"vertex\": 1, \"trajectory\": \".\"}]}",
                 RPL_ERR_IO, "not a regular file");
}

static void test_script_edits(void **state)
{
    (void)state;
    const char *text =
        "{\"semantics\": \"average\", \"edits\": [\n"
        " {\"type\": \"band\", \"gains\": [1, 1.5], \"normal_gains\": [1], \"keys\": [[0, 1], [5, 0]]},\n"
        " {\"type\": \"drag\", \"vertex\": 140, \"level\": 1, \"frame\": 0, \"offset\": [0, 0, 0.05]},\n"
        " {\"type\": \"brush\", \"vertex\": 40, \"radius\": 0.2, \"level\": 1, \"amount\": 0.02},\n"
        " {\"type\": \"brush\", \"uv\": [0, 0, 0.3, 0.3], \"image\": \"square.png\", \"offset\": [0, 0, 0.01]},\n"
        " {\"type\": \"emboss\", \"image\": \"square.png\", \"depth\": 0.03, \"vertex\": 144, \"radius\": 0.25},\n"
        " {\"type\": \"constraint\", \"vertex\": 0, \"level\": 1, \"trajectory\": \"path.txt\"},\n"
        " {\"type\": \"constraint\", \"vertex\": 16, \"target\": [1, 0, 0.1], \"hard\": false, \"weight\": 0.5}\n"
        "]}";
    rpl_edit_set s;
    rpl_diag d;
    int st = parse(text, &s, &d);
    if (st)
        fail_msg("%d: %s", st, d.message);
    assert_int_equal(s.nbands, 1);
    assert_int_equal(s.ncons, 2);
    assert_true(s.ngroups >= 5); /* drag, 2 brushes, emboss: one group per fitted level */
    run_all(&sx, &s, 0, NULL);
    const size_t n3 = 3 * (size_t)sx.a.mesh.nverts;
    for (uint32_t f = 0; f < sx.a.nframes; f++) { /* the trajectory pin ("%g" points) */
        assert_true(fabs(sx.out[n3 * f + 0] - 0.1 * f) < 1e-12);
        assert_true(fabs(sx.out[n3 * f + 2] - 0.05 * f) < 1e-12);
    }
    /* the emboss raised the vertex at its centre by about depth */
    const double dz = sx.out[3 * 144 + 2] - sx.a.frames[3 * 144 + 2];
    print_message("# emboss centre raised by %.4f (depth 0.03)\n", dz);
    assert_true(dz > 0.02);
    rpl_edit_set_free(&s);
}

/* 8- and 16-bit grayscale PNGs read as value / 255 and value / 65535; a broken file is a
 * format error naming it. */
static void test_png(void **state)
{
    (void)state;
    char *p8 = test_join(sdir, "g8.png"), *p16 = test_join(sdir, "g16.png"),
         *bad = test_join(sdir, "bad.png");
    const uint8_t v8[3] = {0, 51, 255};
    const uint16_t v16[3] = {0, 4096, 65535};
    png_image pi;
    memset(&pi, 0, sizeof pi);
    pi.version = PNG_IMAGE_VERSION;
    pi.width = 3;
    pi.height = 1;
    pi.format = PNG_FORMAT_GRAY;
    assert_true(png_image_write_to_file(&pi, p8, 0, v8, 0, NULL));
    memset(&pi, 0, sizeof pi);
    pi.version = PNG_IMAGE_VERSION;
    pi.width = 3;
    pi.height = 1;
    pi.format = PNG_FORMAT_LINEAR_Y;
    assert_true(png_image_write_to_file(&pi, p16, 0, v16, 0, NULL));
    rpl_edit_image im;
    rpl_diag d;
    rpl_diag_clear(&d);
    assert_int_equal(rpl_edit_image_load_png(&im, p8, &d), RPL_OK);
    assert_int_equal(im.width, 3);
    assert_true(fabs(im.pix[1] - 0.2) < 1e-6 && im.pix[2] == 1.0f && im.pix[0] == 0.0f);
    rpl_edit_image_free(&im);
    assert_int_equal(rpl_edit_image_load_png(&im, p16, &d), RPL_OK);
    assert_true(fabs(im.pix[1] - 4096.0 / 65535.0) < 1e-6 && im.pix[2] == 1.0f);
    /* bilinear sampling: the middle of the row is the middle pixel */
    assert_true(fabs(rpl_edit_image_sample(&im, 0.0, 0.0) - 4096.0 / 65535.0) < 1e-6);
    rpl_edit_image_free(&im);
    test_write_text(bad, "not a png at all");
    assert_int_equal(rpl_edit_image_load_png(&im, bad, &d), RPL_ERR_FORMAT);
    assert_true(test_diag_has(&d, "bad.png"));
    free(p8);
    free(p16);
    free(bad);
}

#define SCRIPT_TESTS                                                                           \
    cmocka_unit_test_setup_teardown(test_script_errors, script_setup, script_teardown),       \
    cmocka_unit_test_setup_teardown(test_script_edits, script_setup, script_teardown),        \
    cmocka_unit_test_setup_teardown(test_png, script_setup, script_teardown),
#endif

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_identity),
        cmocka_unit_test(test_hard_constraint),
        cmocka_unit_test(test_band_gains),
        cmocka_unit_test(test_drag),
        cmocka_unit_test(test_basis_smoothing),
        cmocka_unit_test(test_adaptive_basis_smoothing),
        cmocka_unit_test(test_adaptive_identity),
        cmocka_unit_test(test_semantics),
        cmocka_unit_test(test_real_sequences),
#ifdef RPL_HAVE_EDIT_SCRIPT
        SCRIPT_TESTS
#endif
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
