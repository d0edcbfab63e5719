/* Rate control (encoder.h target_bpvf, max_error, quality; src/encode/ratecontrol.c): targets
 * met on synthetic animations, checked on the real decoder's output; unreachable targets and
 * bad parameters fail cleanly. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/decoder.h>
#include <ripple/encoder.h>
#include <ripple/io.h>
#include <ripple/metrics.h>

#include "encode/ratecontrol.h"
#include "support.h"
#include "synth.h"

static rpl_anim anim; /* a 16 x 24 sphere, 24 frames: 362 vertices */

static int setup(void **state)
{
    (void)state;
    return synth_sphere(&anim, 16, 24, 24) == RPL_OK ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    rpl_anim_free(&anim);
    return 0;
}

/* Decodes a whole stream held in memory with the streaming decoder into out (nframes frames
 * of nverts vertices). */
static void decode_all(const uint8_t *data, size_t size, float *out)
{
    const uint32_t nv = anim.mesh.nverts;
    rpl_decoder *d = NULL;
    assert_int_equal(rpl_decoder_create(&d, NULL), RPL_OK);
    rpl_in_buffer in = {data, size, 0};
    uint32_t f = 0;
    int st;
    for (;;) {
        float *dst = out + 3 * (size_t)nv * (f < anim.nframes ? f : 0);
        st = rpl_decoder_decode_frame(d, dst, 3 * sizeof(float), sizeof(float) * 3 * nv);
        if (st == RPL_OK) {
            assert_true(f < anim.nframes);
            f++;
            continue;
        }
        if (st != RPL_NEED_INPUT)
            break;
        if (in.pos == in.size) {
            st = rpl_decoder_finish(d);
            break;
        }
        st = rpl_decoder_push(d, &in);
        if (st < 0)
            break;
    }
    assert_true(st == RPL_END || st == RPL_OK);
    assert_int_equal(f, anim.nframes);
    rpl_decoder_destroy(&d);
}

static int encode(const rpl_encoder_params *p, uint8_t **data, size_t *size,
                  rpl_encode_stats *s, rpl_diag *d)
{
    rpl_diag_clear(d);
    int st = rpl_encode_anim(&anim, p, data, size, s, d);
    if (st < 0)
        fprintf(stderr, "# %s\n", d->message);
    return st;
}

static void bpvf_targets(void **state)
{
    (void)state;
    const double targets[] = {1.5, 3, 6};
    for (size_t k = 0; k < sizeof targets / sizeof *targets; k++) {
        rpl_encoder_params p;
        rpl_encoder_default_params(&p);
        p.target_bpvf = targets[k];
        uint8_t *data = NULL;
        size_t size = 0;
        rpl_encode_stats s;
        rpl_diag d;
        assert_int_equal(encode(&p, &data, &size, &s, &d), RPL_OK);
        double r = rpl_bpvf(size, anim.mesh.nverts, anim.nframes);
        fprintf(stderr, "# target %g: %g bpvf, step %g, %u passes\n", targets[k], r,
                s.chosen_rel_step, s.passes);
        assert_true(fabs(r / targets[k] - 1) <= 0.05);
        assert_true(s.passes >= 1 && s.passes <= RPL_RATECTL_MAX_PASSES);
        assert_true(s.chosen_rel_step > 0 && s.chosen_rel_step <= 1);
        assert_true(s.measured_max_error < 0); /* no reconstruction asked for */
        assert_int_equal(s.total_bytes, size);
        /* the stream is the plain encode at the chosen step, byte for byte */
        rpl_encoder_params q;
        rpl_encoder_default_params(&q);
        q.rel_step = s.chosen_rel_step;
        uint8_t *again = NULL;
        size_t n = 0;
        rpl_encode_stats s2;
        assert_int_equal(encode(&q, &again, &n, &s2, &d), RPL_OK);
        assert_int_equal(n, size);
        assert_memory_equal(again, data, n);
        assert_int_equal(s2.passes, 0);
        free(again);
        free(data);
    }
}

/* The caller's reconstruction buffer describes the returned stream even when the search's
 * last encode was another one. */
static void bpvf_reconstruction(void **state)
{
    (void)state;
    const size_t n = 3 * (size_t)anim.mesh.nverts * anim.nframes;
    float *rec = malloc(sizeof(float) * n), *dec = malloc(sizeof(float) * n);
    assert_non_null(rec);
    assert_non_null(dec);
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    p.target_bpvf = 2.5;
    p.reconstruction = rec;
    uint8_t *data = NULL;
    size_t size = 0;
    rpl_encode_stats s;
    rpl_diag d;
    assert_int_equal(encode(&p, &data, &size, &s, &d), RPL_OK);
    decode_all(data, size, dec);
    assert_memory_equal(rec, dec, sizeof(float) * n);
    assert_true(s.measured_max_error > 0);
    free(data);
    free(rec);
    free(dec);
}

static void max_error_targets(void **state)
{
    (void)state;
    const size_t n = 3 * (size_t)anim.mesh.nverts * anim.nframes;
    float *dec = malloc(sizeof(float) * n);
    assert_non_null(dec);
    const double targets[] = {1e-2, 2e-3, 3e-4};
    size_t prev_size = 0;
    for (size_t k = 0; k < sizeof targets / sizeof *targets; k++) {
        rpl_encoder_params p;
        rpl_encoder_default_params(&p);
        p.max_error = targets[k];
        uint8_t *data = NULL;
        size_t size = 0;
        rpl_encode_stats s;
        rpl_diag d;
        assert_int_equal(encode(&p, &data, &size, &s, &d), RPL_OK);
        fprintf(stderr, "# max error %g: measured %g, step %g, %u passes, %zu bytes\n",
                targets[k], s.measured_max_error, s.chosen_rel_step, s.passes, size);
        assert_true(s.measured_max_error >= 0 && s.measured_max_error <= targets[k]);
        /* the bound is not wildly conservative: the error is within a factor 3 of it */
        assert_true(s.measured_max_error > targets[k] / 3);
        assert_true(size > prev_size);
        prev_size = size;
        decode_all(data, size, dec);
        /* every vertex of every frame, against the metrics' definition */
        rpl_metrics *m = NULL;
        assert_int_equal(rpl_metrics_create(&m, &anim.mesh, 0), RPL_OK);
        const size_t fs = 3 * (size_t)anim.mesh.nverts;
        for (uint32_t f = 0; f < anim.nframes; f++)
            assert_int_equal(rpl_metrics_add_reference(m, anim.frames + f * fs), RPL_OK);
        for (uint32_t f = 0; f < anim.nframes; f++)
            assert_int_equal(rpl_metrics_add_frame(m, anim.frames + f * fs, dec + f * fs),
                             RPL_OK);
        rpl_metrics_result r;
        assert_int_equal(rpl_metrics_finish(m, &r), RPL_OK);
        rpl_metrics_destroy(&m);
        assert_true(r.max_error <= targets[k]);
        assert_true(fabs(r.max_error - s.measured_max_error) <= 1e-12 * targets[k]);
        for (size_t i = 0; i < n; i += 3) {
            double dx = (double)anim.frames[i] - dec[i], dy = (double)anim.frames[i + 1] - dec[i + 1],
                   dz = (double)anim.frames[i + 2] - dec[i + 2];
            assert_true(sqrt(dx * dx + dy * dy + dz * dz) <= targets[k] * r.diagonal);
        }
        free(data);
    }
    free(dec);
}

static void quality_scale(void **state)
{
    (void)state;
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    p.quality = 50;
    uint8_t *a = NULL, *b = NULL;
    size_t na = 0, nb = 0;
    rpl_encode_stats s;
    rpl_diag d;
    assert_int_equal(encode(&p, &a, &na, &s, &d), RPL_OK);
    assert_int_equal(s.passes, 1);
    assert_true(fabs(s.chosen_rel_step - 1e-3) < 1e-15);
    rpl_encoder_default_params(&p); /* rel_step 1e-3 */
    assert_int_equal(encode(&p, &b, &nb, &s, &d), RPL_OK);
    assert_int_equal(na, nb);
    assert_memory_equal(a, b, na);
    free(a);
    free(b);
    rpl_encoder_default_params(&p);
    p.quality = 75;
    assert_int_equal(encode(&p, &a, &na, &s, &d), RPL_OK);
    assert_true(fabs(s.chosen_rel_step - 1e-4) < 1e-16);
    assert_true(na > nb);
    free(a);
}

static void unreachable(void **state)
{
    (void)state;
    rpl_encoder_params p;
    uint8_t *data = (uint8_t *)&p;
    size_t size = 1;
    rpl_diag d;
    rpl_encode_stats s;
    /* far below what the connectivity alone takes */
    rpl_encoder_default_params(&p);
    p.target_bpvf = 0.01;
    assert_int_equal(rpl_encode_anim(&anim, &p, &data, &size, &s, &d), RPL_ERR_RANGE);
    assert_null(data);
    assert_int_equal(size, 0);
    assert_true(test_diag_has(&d, "unreachable"));
    /* known after one encode (the fixed part is too big) or after the coarsest step */
    assert_true(test_diag_has(&d, "connectivity") || test_diag_has(&d, "coarsest"));
    /* below what the coarsest step gives, above what connectivity + hierarchy take */
    rpl_encoder_params p1;
    rpl_encoder_default_params(&p1);
    p1.rel_step = 1;
    assert_int_equal(rpl_encode_anim(&anim, &p1, &data, &size, &s, &d), RPL_OK);
    free(data);
    const double coarsest = rpl_bpvf(size, anim.mesh.nverts, anim.nframes),
                 fixed = rpl_bpvf(size - s.coef_bytes, anim.mesh.nverts, anim.nframes);
    fprintf(stderr, "# coarsest %g bpvf, fixed %g\n", coarsest, fixed);
    if (coarsest / 1.06 > fixed * 1.06) {
        p.target_bpvf = coarsest / 1.06;
        assert_int_equal(rpl_encode_anim(&anim, &p, &data, &size, &s, &d), RPL_ERR_RANGE);
        assert_true(test_diag_has(&d, "coarsest"));
    }
    /* far above what the finest step gives */
    p.target_bpvf = 1000;
    assert_int_equal(rpl_encode_anim(&anim, &p, &data, &size, &s, &d), RPL_ERR_RANGE);
    assert_true(test_diag_has(&d, "finest"));
    /* below float precision */
    rpl_encoder_default_params(&p);
    p.max_error = 1e-12;
    assert_int_equal(rpl_encode_anim(&anim, &p, &data, &size, &s, &d), RPL_ERR_RANGE);
    assert_true(test_diag_has(&d, "unreachable"));
    assert_null(data);
    /* a huge bound is met by the coarsest step */
    p.max_error = 10;
    assert_int_equal(rpl_encode_anim(&anim, &p, &data, &size, &s, &d), RPL_OK);
    assert_true(s.chosen_rel_step == 1);
    free(data);
}

static void bad_params(void **state)
{
    (void)state;
    rpl_encoder_params p;
    uint8_t *data = NULL;
    size_t size = 0;
    rpl_diag d;
    struct {
        double b, e, q;
    } cases[] = {{1, 1e-3, 0}, {1, 0, 50}, {0, 1e-3, 50}, {-1, 0, 0}, {0, -1, 0},
                 {NAN, 0, 0}, {INFINITY, 0, 0}, {0, NAN, 0}, {0, 0, 0.5}, {0, 0, 101},
                 {0, 0, NAN}};
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
        rpl_encoder_default_params(&p);
        p.target_bpvf = cases[k].b;
        p.max_error = cases[k].e;
        p.quality = cases[k].q;
        rpl_diag_clear(&d);
        assert_int_equal(rpl_encode_anim(&anim, &p, &data, &size, NULL, &d),
                         RPL_ERR_INVALID_ARG);
        assert_null(data);
        assert_true(strlen(d.message) > 0);
    }
    rpl_encoder_default_params(&p);
    p.target_bpvf = 2;
    assert_int_equal(rpl_encode_anim(NULL, &p, &data, &size, NULL, &d), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_encode_anim(&anim, &p, NULL, &size, NULL, &d), RPL_ERR_INVALID_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(bpvf_targets),      cmocka_unit_test(bpvf_reconstruction),
        cmocka_unit_test(max_error_targets), cmocka_unit_test(quality_scale),
        cmocka_unit_test(unreachable),       cmocka_unit_test(bad_params),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
