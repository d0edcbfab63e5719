/* The progress bar's line (cli/progress.c): the pass count when rate control starts over,
 * and time-left estimates from the pace after the first unit (an encode's first frame, with
 * the hierarchy build, once made a 3.6 s job announce 224 s). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "progress.h"

static cli_progress start(uint64_t total)
{
    cli_progress p;
    progress_begin(&p, "encode", total, 1);
    return p;
}

/* The seconds left the line states, or -1 when it states none. */
static double left_of(const char *line)
{
    const char *q = strstr(line, "s left");
    if (!q)
        return -1;
    while (q > line && q[-1] != ' ')
        q--;
    return strtod(q, NULL);
}

static void test_pace_after_the_first_unit(void **state)
{
    (void)state;
    cli_progress p = start(100);
    char line[256];
    /* the first frame took 5 s (the I-frame and the hierarchy) */
    progress_format(&p, 1, 5.0, line, sizeof line);
    assert_non_null(strstr(line, "1/100"));
    assert_true(left_of(line) < 0); /* no pace yet */
    assert_null(strstr(line, "pass"));
    progress_format(&p, 3, 5.2, line, sizeof line);
    assert_true(left_of(line) < 0); /* 0.2 s of pace is not enough */
    /* then 50 frames a second: 49 left is 1 s, not the 5.8 s that the mean since the start
     * says */
    progress_format(&p, 51, 6.0, line, sizeof line);
    assert_true(left_of(line) >= 0.5 && left_of(line) <= 1.5);
    assert_non_null(strstr(line, " 51% 51/100"));
}

static void test_passes(void **state)
{
    (void)state;
    cli_progress p = start(200);
    char line[256];
    progress_format(&p, 1, 1.0, line, sizeof line);
    progress_format(&p, 200, 3.0, line, sizeof line);
    assert_null(strstr(line, "pass"));
    assert_non_null(strstr(line, "100%"));
    /* rate control starts over: pass 2, a new pace */
    progress_format(&p, 1, 4.0, line, sizeof line);
    assert_non_null(strstr(line, "encode pass 2 ["));
    assert_true(left_of(line) < 0);
    progress_format(&p, 101, 5.0, line, sizeof line);
    assert_non_null(strstr(line, "s left in this pass"));
    assert_true(left_of(line) >= 0.5 && left_of(line) <= 1.5);
    progress_format(&p, 2, 6.0, line, sizeof line);
    assert_non_null(strstr(line, "pass 3"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pace_after_the_first_unit),
        cmocka_unit_test(test_passes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
