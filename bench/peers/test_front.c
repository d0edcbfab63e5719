/* bp_rate_at(): the Pareto-front interpolation behind bench_peers' "bpvf at equal error". */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>

#include "front.h"

/* Two points around the target: log(bpvf) linear in log(err). */
static void test_interpolates_in_log_space(void **state)
{
    const double b[] = {2.0, 8.0}, e[] = {1.0, 0.25};
    double v = 0;
    assert_int_equal(bp_rate_at(b, e, 2, 0.5, &v), BP_AT_INTERP);
    assert_true(fabs(v - 4.0) < 1e-12); /* halfway in log err -> geometric mean of rates */
    assert_int_equal(bp_rate_at(b, e, 2, 0.25, &v), BP_AT_INTERP);
    assert_true(fabs(v - 8.0) < 1e-12);
}

/* Order does not matter; dominated points are ignored. */
static void test_front_ignores_dominated(void **state)
{
    const double b[] = {8.0, 3.0, 2.0}, e[] = {0.25, 2.0, 1.0};
    double v = 0;
    assert_int_equal(bp_rate_at(b, e, 3, 0.5, &v), BP_AT_INTERP);
    assert_true(fabs(v - 4.0) < 1e-12);
}

static void test_cheapest_and_unreached(void **state)
{
    const double b[] = {2.0, 8.0}, e[] = {1.0, 0.25};
    double v = 0;
    assert_int_equal(bp_rate_at(b, e, 2, 3.0, &v), BP_AT_CHEAPEST);
    assert_true(v == 2.0);
    assert_int_equal(bp_rate_at(b, e, 2, 0.1, &v), BP_AT_NONE);
    assert_int_equal(bp_rate_at(b, e, 0, 0.1, &v), BP_AT_NONE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_interpolates_in_log_space),
        cmocka_unit_test(test_front_ignores_dominated),
        cmocka_unit_test(test_cheapest_and_unreached),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
