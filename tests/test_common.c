/* Status codes and diagnostics: the conventions every module relies on. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <string.h>

#include <ripple/ripple.h>

#include "common/diag.h"

/* The negative codes are pinned: a renumbering breaks every caller that stored them. */
static void test_codes_pinned(void **state)
{
    (void)state;
    assert_int_equal(RPL_OK, 0);
    assert_int_equal(RPL_END, 1);
    assert_int_equal(RPL_ERR_INVALID_ARG, -1);
    assert_int_equal(RPL_ERR_NOMEM, -2);
    assert_int_equal(RPL_ERR_IO, -3);
    assert_int_equal(RPL_ERR_FORMAT, -4);
    assert_int_equal(RPL_ERR_TRUNCATED, -5);
    assert_int_equal(RPL_ERR_LIMIT, -6);
    assert_int_equal(RPL_ERR_MISMATCH, -7);
    assert_int_equal(RPL_ERR_NONFINITE, -8);
    assert_int_equal(RPL_ERR_RANGE, -9);
    assert_int_equal(RPL_ERR_EXISTS, -10);
    assert_int_equal(RPL_ERR_UNSUPPORTED, -11);
    assert_int_equal(RPL_ERR_EMPTY, -12);
}

static void test_strerror(void **state)
{
    (void)state;
    const char *unknown = rpl_strerror(12345);
    assert_non_null(unknown);
    for (int c = RPL_ERR_LAST; c <= RPL_END; c++) {
        const char *s = rpl_strerror(c);
        assert_non_null(s);
        assert_true(strlen(s) > 0);
        assert_string_not_equal(s, unknown);
    }
    assert_string_equal(rpl_strerror(RPL_ERR_LAST - 1), unknown);
}

static void test_diag(void **state)
{
    (void)state;
    rpl_diag d;
    rpl_diag_clear(&d);
    assert_int_equal(d.code, 0);
    assert_int_equal(d.line, -1);
    assert_int_equal(d.vertex, -1);
    assert_string_equal(d.message, "");
    rpl_place at = RPL_NOWHERE;
    at.line = 7;
    assert_int_equal(rpl_fail(&d, RPL_ERR_FORMAT, at, "%s:%d: bad", "a.obj", 7), RPL_ERR_FORMAT);
    assert_int_equal(d.code, RPL_ERR_FORMAT);
    assert_int_equal(d.line, 7);
    assert_int_equal(d.frame, -1);
    assert_string_equal(d.message, "a.obj:7: bad");
    assert_int_equal(rpl_fail(NULL, RPL_ERR_IO, at, "x"), RPL_ERR_IO);
    rpl_diag_clear(NULL);
}

static void test_version_and_limits(void **state)
{
    (void)state;
    char expect[32];
    snprintf(expect, sizeof expect, "%d.%d.%d", RPL_VERSION_MAJOR, RPL_VERSION_MINOR,
             RPL_VERSION_PATCH);
    assert_string_equal(rpl_version_string(), expect);
    rpl_limits l;
    rpl_limits_default(&l);
    assert_int_equal(l.max_vertices, RPL_DEFAULT_MAX_VERTICES);
    assert_int_equal(l.max_triangles, RPL_DEFAULT_MAX_TRIANGLES);
    assert_int_equal(l.max_frames, RPL_DEFAULT_MAX_FRAMES);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_codes_pinned),
        cmocka_unit_test(test_strerror),
        cmocka_unit_test(test_diag),
        cmocka_unit_test(test_version_and_limits),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
