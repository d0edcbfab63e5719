/* The params structs' growth rule (include/ripple/encoder.h, decoder.h): a struct not made by
 * the defaults, of a newer layout revision, or with reserved bytes set is refused with the
 * reason, by rpl_encode_anim(), rpl_decoder_create() and the edit API alike; and the encoder's
 * table of bounds is the library's check: its defaults are rpl_encoder_default_params()'s, and
 * each field is refused just outside its range and accepted at its ends. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/decoder.h>
#include <ripple/edit.h>
#include <ripple/encoder.h>
#include <ripple/io.h>

#include "synth.h"

/* Encodes a with p: the status, the message in dg. */
static int encode_with(const rpl_anim *a, const rpl_encoder_params *p, rpl_diag *dg)
{
    uint8_t *out = NULL;
    size_t size = 0;
    rpl_diag_clear(dg);
    int st = rpl_encode_anim(a, p, &out, &size, NULL, dg);
    free(out);
    return st;
}

static void expect_refused(const rpl_anim *a, const rpl_encoder_params *p, const char *why)
{
    rpl_diag dg;
    assert_int_equal(encode_with(a, p, &dg), RPL_ERR_INVALID_ARG);
    if (!strstr(dg.message, why))
        fail_msg("'%s' not in '%s'", why, dg.message);
    assert_int_equal(rpl_encoder_params_check(p, &dg), RPL_ERR_INVALID_ARG);
    assert_non_null(strstr(dg.message, why));
}

static void test_encoder_layout(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_grid(&a, 6, 5, 2), RPL_OK);
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    assert_int_equal(p.layout, RPL_ENCODER_PARAMS_LAYOUT);
    rpl_diag dg;
    assert_int_equal(rpl_encoder_params_check(&p, &dg), RPL_OK);
    assert_int_equal(encode_with(&a, &p, &dg), RPL_OK);
    rpl_encoder_params copy = p; /* a copy of the defaults is fine */
    assert_int_equal(encode_with(&a, &copy, &dg), RPL_OK);
    /* zeroed: not made by the defaults */
    memset(&p, 0, sizeof p);
    expect_refused(&a, &p, "not made by rpl_encoder_default_params()");
    /* a program built against newer headers: the library fills nothing but the stamp */
    memset(&p, 0x5a, sizeof p);
    rpl_encoder_params_init(&p, RPL_ENCODER_PARAMS_LAYOUT + 1);
    assert_int_equal(p.layout, RPL_ENCODER_PARAMS_LAYOUT + 1);
    assert_int_equal(((const uint8_t *)&p)[sizeof p - 1], 0x5a);
    expect_refused(&a, &p, "layout revision 7, this library knows 1 to 6");
    /* a program built against revision 1 (before window_search): filled with every default,
     * the fields it does not know included (the search, on by default; the learned basis of
     * up to 8 vectors, the default too), and encodes */
    memset(&p, 0x5a, sizeof p);
    rpl_encoder_params_init(&p, (RPL_ENCODER_PARAMS_LAYOUT & ~0xffffu) | 1);
    assert_int_equal(p.window_search, 1);
    assert_int_equal(p.window_basis, RPL_ENCODER_DEFAULT_WINDOW_BASIS);
    assert_int_equal(p.window_basis, 8);
    assert_int_equal(p.window_basis_detail, RPL_ENCODER_DEFAULT_WINDOW_BASIS_DETAIL);
    assert_int_equal(p.window_ctx, RPL_ENCODER_DEFAULT_WINDOW_CTX);
    assert_int_equal(encode_with(&a, &p, &dg), RPL_OK);
    /* revision 2's flag: 0 or 1, and the rest of its word zero */
    rpl_encoder_default_params(&p);
    p.window_search = 0; /* off: fixed windows */
    assert_int_equal(encode_with(&a, &p, &dg), RPL_OK);
    p.window_search = 2;
    expect_refused(&a, &p, "window_search must be a whole number in [0, 1], not 2");
    /* revision 3's count of learned vectors: 0 .. 8 */
    rpl_encoder_default_params(&p);
    p.window_basis = 9;
    expect_refused(&a, &p, "window_basis must be a whole number in [0, 8], not 9");
    /* revision 4's count of the detail bands' learned vectors: 0 .. 8, and the rest of its
     * word zero */
    rpl_encoder_default_params(&p);
    p.window_basis_detail = 9;
    expect_refused(&a, &p, "window_basis_detail must be a whole number in [0, 8], not 9");
    /* revision 5's per-vertex steps' exponent in quarters (codec v8): 0 .. 8 */
    rpl_encoder_default_params(&p);
    p.shape_alpha4 = 9;
    expect_refused(&a, &p, "shape_alpha4 must be a whole number in [0, 8] or 255, not 9");
    /* revision 6's window contexts (codec v9): a flag, the rest of its word zero */
    rpl_encoder_default_params(&p);
    assert_int_equal(p.window_ctx, RPL_ENCODER_DEFAULT_WINDOW_CTX);
    p.window_ctx = 2;
    expect_refused(&a, &p, "window_ctx must be a whole number in [0, 1], not 2");
    rpl_encoder_default_params(&p);
    p.reserved32 = 1;
    expect_refused(&a, &p, "reserved32 is not zero");
    /* another struct's stamp */
    rpl_encoder_params_init(&p, RPL_DECODER_PARAMS_LAYOUT);
    expect_refused(&a, &p, "not made by");
    /* revision 0 does not exist */
    rpl_encoder_params_init(&p, RPL_ENCODER_PARAMS_LAYOUT & ~0xffffu);
    expect_refused(&a, &p, "layout revision 0");
    /* the reserved space stays zero */
    rpl_encoder_default_params(&p);
    p.reserved[3] = 1;
    expect_refused(&a, &p, "reserved[3] is not zero");
    /* also with a rate-control target (checked before the search) */
    rpl_encoder_default_params(&p);
    p.layout = 0;
    p.quality = 50;
    expect_refused(&a, &p, "not made by");
    /* the edit API's encoder params */
    rpl_edit_hierarchy_params hp;
    rpl_edit_hierarchy_default_params(&hp);
    rpl_edit_blocks *b = NULL;
    assert_int_equal(rpl_edit_blocks_build(&b, &a.mesh, a.frames, a.nframes, &hp, &dg), RPL_OK);
    rpl_edit_blocks_destroy(&b);
    memset(&hp.adapt, 0, sizeof hp.adapt);
    assert_int_equal(rpl_edit_blocks_build(&b, &a.mesh, a.frames, a.nframes, &hp, &dg),
                     RPL_ERR_INVALID_ARG);
    assert_non_null(strstr(dg.message, "rpl_edit_hierarchy_default_params"));
    rpl_anim_free(&a);
}

static void test_decoder_layout(void **state)
{
    (void)state;
    rpl_decoder_params p;
    rpl_decoder_default_params(&p);
    assert_int_equal(p.layout, RPL_DECODER_PARAMS_LAYOUT);
    rpl_decoder *d = NULL;
    assert_int_equal(rpl_decoder_create(&d, &p), RPL_OK);
    rpl_decoder_destroy(&d);
    rpl_diag dg;
    memset(&p, 0, sizeof p);
    assert_int_equal(rpl_decoder_create(&d, &p), RPL_ERR_INVALID_ARG);
    assert_null(d);
    assert_int_equal(rpl_decoder_params_check(&p, &dg), RPL_ERR_INVALID_ARG);
    assert_non_null(strstr(dg.message, "not made by rpl_decoder_default_params()"));
    rpl_decoder_params_init(&p, RPL_DECODER_PARAMS_LAYOUT + 1);
    assert_int_equal(rpl_decoder_create(&d, &p), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_decoder_params_check(&p, &dg), RPL_ERR_INVALID_ARG);
    assert_non_null(strstr(dg.message, "layout revision 2"));
    rpl_decoder_params_init(&p, RPL_ENCODER_PARAMS_LAYOUT);
    assert_int_equal(rpl_decoder_params_check(&p, &dg), RPL_ERR_INVALID_ARG);
    assert_non_null(strstr(dg.message, "not made by"));
    rpl_decoder_default_params(&p);
    p.reserved[7] = 2;
    assert_int_equal(rpl_decoder_create(&d, &p), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_decoder_params_check(&p, &dg), RPL_ERR_INVALID_ARG);
    assert_non_null(strstr(dg.message, "reserved[7]"));
    /* the other checks create makes, now with their reasons */
    rpl_decoder_default_params(&p);
    p.max_chunk_size = 63;
    assert_int_equal(rpl_decoder_create(&d, &p), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_decoder_params_check(&p, &dg), RPL_ERR_INVALID_ARG);
    assert_non_null(strstr(dg.message, "max_chunk_size 63"));
    rpl_decoder_default_params(&p);
    p.max_memory = rpl_decoder_memory_floor(&p) - 1;
    assert_int_equal(rpl_decoder_params_check(&p, &dg), RPL_ERR_INVALID_ARG);
    assert_non_null(strstr(dg.message, "max_memory"));
    p.max_memory += 1;
    assert_int_equal(rpl_decoder_params_check(&p, &dg), RPL_OK);
    /* the estimate refuses what create refuses */
    uint8_t head[256] = {0};
    memset(&p, 0, sizeof p);
    assert_int_equal(rpl_decoder_memory_estimate(&p, head, sizeof head), 0);
}

/* The value of field b in p as a double. */
static double value(const rpl_encoder_params *p, const rpl_param_bound *b)
{
    const char *at = (const char *)p + b->offset;
    if (b->type == RPL_PARAM_UINT32)
        return *(const uint32_t *)(const void *)at;
    if (b->type == RPL_PARAM_INT32)
        return *(const int32_t *)(const void *)at;
    return *(const double *)(const void *)at;
}

static void set(rpl_encoder_params *p, const rpl_param_bound *b, double v)
{
    char *at = (char *)p + b->offset;
    if (b->type == RPL_PARAM_UINT32)
        *(uint32_t *)(void *)at = (uint32_t)v;
    else if (b->type == RPL_PARAM_INT32)
        *(int32_t *)(void *)at = (int32_t)v;
    else
        *(double *)(void *)at = v;
}

static void test_bounds_table(void **state)
{
    (void)state;
    size_t n = 0;
    const rpl_param_bound *t = rpl_encoder_param_bounds(&n);
    assert_true(n >= 15);
    rpl_encoder_params def;
    rpl_encoder_default_params(&def);
    rpl_diag dg;
    for (size_t i = 0; i < n; i++) {
        const rpl_param_bound *b = &t[i];
        assert_ptr_equal(rpl_encoder_param_bound(b->field), b);
        /* the table's default is the defaults' */
        if (value(&def, b) != b->def)
            fail_msg("%s: default %g, the table says %g", b->field, value(&def, b), b->def);
        assert_true(rpl_param_bound_accepts(b, b->def));
        /* the check follows the table: just outside each end refused, the ends as stated */
        const double step = b->type == RPL_PARAM_DOUBLE ? 1e-9 * fmax(1, fabs(b->hi)) : 1;
        const double outside[2] = {b->lo_open ? b->lo : b->lo - step,
                                   b->hi_open ? b->hi : b->hi + step};
        for (int e = 0; e < 2; e++) {
            const double v = outside[e];
            int is_extra = 0;
            for (unsigned k = 0; k < b->nextra; k++)
                is_extra |= v == b->extra[k];
            /* not representable in the field's type (below 0 for uint32): nothing to try */
            if (is_extra || (b->type == RPL_PARAM_UINT32 && (v < 0 || v > 4294967295.0)))
                continue;
            rpl_encoder_params p = def;
            set(&p, b, v);
            assert_false(rpl_param_bound_accepts(b, v));
            assert_int_equal(rpl_encoder_params_check(&p, &dg), RPL_ERR_INVALID_ARG);
            if (!strstr(dg.message, b->field))
                fail_msg("%s = %g: %s", b->field, v, dg.message);
        }
        if (!b->lo_open) {
            rpl_encoder_params p = def;
            set(&p, b, b->lo);
            if (strcmp(b->field, "quality")) /* quality's lo is a target: checked too */
                assert_int_equal(rpl_encoder_params_check(&p, &dg), RPL_OK);
        }
        if (b->type != RPL_PARAM_DOUBLE)
            assert_false(rpl_param_bound_accepts(b, b->lo + 0.5));
    }
    char text[96];
    rpl_param_bound_format(rpl_encoder_param_bound("rdo_lambda"), text, sizeof text);
    assert_string_equal(text, "[0, 1000000)");
    rpl_param_bound_format(rpl_encoder_param_bound("long_term_lag"), text, sizeof text);
    assert_string_equal(text, "[2, 64] or -1, 0");
    rpl_param_bound_format(rpl_encoder_param_bound("rel_step"), text, sizeof text);
    assert_string_equal(text, "(0, 1]");
    assert_null(rpl_encoder_param_bound("no_such_field"));
    /* iframe_ratio 0 is "by the block structure" (the default): accepted, and the check
     * refuses below 0 and above 1 with the table's range */
    rpl_param_bound_format(rpl_encoder_param_bound("iframe_ratio"), text, sizeof text);
    assert_string_equal(text, "[0, 1]");
    assert_true(def.iframe_ratio == 0);
    static const double iratios[] = {0, 0.6, 1, -0.25, 1.5};
    static const char *const said[] = {
        NULL, NULL, NULL, "encode: iframe_ratio must be a number in [0, 1], not -0.25",
        "encode: iframe_ratio must be a number in [0, 1], not 1.5"};
    for (int i = 0; i < 5; i++) {
        rpl_encoder_params p = def;
        p.iframe_ratio = iratios[i];
        rpl_diag_clear(&dg);
        assert_int_equal(rpl_encoder_params_check(&p, &dg), said[i] ? RPL_ERR_INVALID_ARG : RPL_OK);
        if (said[i])
            assert_string_equal(dg.message, said[i]);
    }
    /* one table: the lambda the encoder accepts is the one ripple's options accept */
    assert_true(rpl_param_bound_accepts(rpl_encoder_param_bound("rdo_lambda"), 5e5));
    assert_false(rpl_param_bound_accepts(rpl_encoder_param_bound("rdo_lambda"), 1e6));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_encoder_layout),
        cmocka_unit_test(test_decoder_layout),
        cmocka_unit_test(test_bounds_table),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
