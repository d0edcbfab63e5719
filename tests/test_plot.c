/* Rate-distortion plots (cli/plot.h, built with cairo only): PNG and SVG by extension,
 * several series, points that cannot be shown, linear and logarithmic axes, outputs that
 * appear whole or not at all. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <sys/stat.h>

#include "plot.h"
#include "support.h"

static char *dir;

static int setup(void **state)
{
    (void)state;
    dir = test_scratch_dir("plot");
    return dir ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    test_remove_tree(dir);
    free(dir);
    return 0;
}

static const double b1[] = {0.5, 1, 2, 4}, k1[] = {3.8, 1.6, 0.52, 0.077},
                    n1[] = {25, 16, 5.3, 0.73};
/* unordered, with points a log axis cannot show */
static const double b2[] = {11.5, 4.9, 6.2, NAN, 12.7}, k2[] = {0.1, 1.0, 0.5, 1, 0},
                    n2[] = {0.76, 13.9, 6.3, 2, 0.5};

static unsigned char *read_back(const char *name, size_t *len)
{
    char *p = test_join(dir, name);
    unsigned char *t = test_read_file(p, len);
    free(p);
    return t;
}

static void png_and_svg(void **state)
{
    (void)state;
    const rpl_plot_series s[] = {{"ripple", 4, b1, k1, n1}, {"peer", 5, b2, k2, n2},
                                 {NULL, 0, NULL, NULL, NULL}};
    char err[512] = "";
    char *png = test_join(dir, "rd.PNG"), *svg = test_join(dir, "rd.svg");
    assert_int_equal(rpl_plot_rd(png, "two series", s, 3, 0, err, sizeof err), 0);
    assert_int_equal(rpl_plot_rd(svg, NULL, s, 2, 0, err, sizeof err), 0);
    size_t len = 0;
    unsigned char *t = read_back("rd.PNG", &len);
    assert_non_null(t);
    assert_true(len > 5000);
    assert_memory_equal(t, "\x89PNG\r\n\x1a\n", 8);
    /* IHDR: width and height, big-endian */
    assert_int_equal((t[16] << 24) | (t[17] << 16) | (t[18] << 8) | t[19], RPL_PLOT_WIDTH);
    assert_int_equal((t[20] << 24) | (t[21] << 16) | (t[22] << 8) | t[23], RPL_PLOT_HEIGHT);
    free(t);
    t = read_back("rd.svg", &len);
    assert_non_null(t);
    assert_non_null(strstr((char *)t, "<svg"));
    assert_non_null(strstr((char *)t, "</svg>"));
    free(t);

    /* kept without force, replaced with it */
    assert_int_equal(rpl_plot_rd(png, "x", s, 1, 0, err, sizeof err), -1);
    assert_non_null(strstr(err, "rd.PNG"));
    assert_int_equal(rpl_plot_rd(png, "x", s, 1, 1, err, sizeof err), 0);

    /* narrow ranges (linear axes), one point, no series at all */
    const double one_b[] = {2}, one_k[] = {0.5}, one_n[] = {4};
    const rpl_plot_series lone = {"one", 1, one_b, one_k, one_n};
    assert_int_equal(rpl_plot_rd(png, "one point", &lone, 1, 1, err, sizeof err), 0);
    assert_int_equal(rpl_plot_rd(png, "empty", NULL, 0, 1, err, sizeof err), 0);
    free(png);
    free(svg);
}

static void bad_arguments(void **state)
{
    (void)state;
    const rpl_plot_series s = {"ripple", 4, b1, k1, n1};
    char err[512] = "";
    char *gif = test_join(dir, "rd.gif");
    assert_int_equal(rpl_plot_rd(gif, "t", &s, 1, 1, err, sizeof err), -1);
    assert_non_null(strstr(err, ".png or .svg"));
    struct stat st;
    assert_int_not_equal(stat(gif, &st), 0);
    free(gif);
    assert_int_equal(rpl_plot_rd("/nonexistent-dir/rd.png", "t", &s, 1, 1, err, sizeof err), -1);
    assert_non_null(strstr(err, "/nonexistent-dir"));
    const rpl_plot_series broken = {"x", 2, b1, NULL, n1};
    char *p = test_join(dir, "broken.png");
    assert_int_equal(rpl_plot_rd(p, "t", &broken, 1, 1, err, sizeof err), -1);
    assert_int_not_equal(stat(p, &st), 0);
    free(p);
    assert_int_equal(rpl_plot_rd(NULL, "t", &s, 1, 1, NULL, 0), -1);
    /* no temporary file left behind by any of the calls of this suite */
    DIR *dd = opendir(dir);
    assert_non_null(dd);
    struct dirent *e;
    while ((e = readdir(dd)))
        assert_null(strstr(e->d_name, ".tmp"));
    closedir(dd);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(png_and_svg),
        cmocka_unit_test(bad_arguments),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
