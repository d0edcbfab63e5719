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

/* A series of the two required panels only. */
#define SERIES(name_, n_, b_, k_, nd_)                                                         \
    (rpl_plot_series) { .name = name_, .n = n_, .bpvf = b_, .kg = k_, .normal_deg = nd_ }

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
    const rpl_plot_series s[] = {SERIES("ripple", 4, b1, k1, n1), SERIES("peer", 5, b2, k2, n2),
                                 SERIES(NULL, 0, NULL, NULL, NULL)};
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
    const rpl_plot_series lone = SERIES("one", 1, one_b, one_k, one_n);
    assert_int_equal(rpl_plot_rd(png, "one point", &lone, 1, 1, err, sizeof err), 0);
    assert_int_equal(rpl_plot_rd(png, "empty", NULL, 0, 1, err, sizeof err), 0);
    free(png);
    free(svg);
}

/* Every panel is log-log whatever the span (KG 0.5-0.9 used to get a linear axis), the
 * optional metrics add panels (and rows), the axes cover the points they show. */
static void layout_log_log(void **state)
{
    (void)state;
    const double b[] = {1, 2, 3}, k[] = {0.9, 0.7, 0.5}, nd[] = {30, 3, 0.3},
                 rms[] = {1e-3, 5e-4, 0}, st[] = {0.1, 0.05, 0.02};
    rpl_plot_series s = SERIES("r", 3, b, k, nd);
    rpl_plot_panel pl[RPL_PLOT_METRICS];
    assert_int_equal(rpl_plot_layout(&s, 1, pl), 2);
    for (int i = 0; i < 2; i++) {
        assert_int_equal(pl[i].metric, i);
        assert_true(pl[i].log_x && pl[i].log_y);
        assert_int_equal(pl[i].points, 3);
        assert_true(pl[i].x_lo <= 0 && pl[i].x_hi >= log10(3.0));
    }
    assert_true(pl[0].y_lo <= log10(0.5) && pl[0].y_hi >= log10(0.9) && pl[0].y_hi < 0.01);
    assert_true(pl[1].y_lo <= log10(0.3) && pl[1].y_hi >= log10(30.0));
    s.rms = rms;
    s.sted = st;
    assert_int_equal(rpl_plot_layout(&s, 1, pl), 4);
    assert_int_equal(pl[2].metric, RPL_PLOT_RMS);
    assert_int_equal(pl[2].points, 2); /* 0 cannot be shown on a log axis */
    assert_int_equal(pl[3].metric, RPL_PLOT_STED);
    /* two rows; labels drawn beside the points */
    const char *const labels[] = {"q1", "q2", "q3"};
    s.labels = labels;
    char err[512] = "";
    char *png = test_join(dir, "six.png");
    assert_int_equal(rpl_plot_rd(png, "labelled", &s, 1, 1, err, sizeof err), 0);
    size_t len = 0;
    unsigned char *t = read_back("six.png", &len);
    assert_non_null(t);
    assert_int_equal((t[20] << 24) | (t[21] << 16) | (t[22] << 8) | t[23],
                     RPL_PLOT_HEIGHT + RPL_PLOT_ROW_HEIGHT);
    free(t);
    free(png);
}

static void bad_arguments(void **state)
{
    (void)state;
    const rpl_plot_series s = SERIES("ripple", 4, b1, k1, n1);
    char err[512] = "";
    char *gif = test_join(dir, "rd.gif");
    assert_int_equal(rpl_plot_rd(gif, "t", &s, 1, 1, err, sizeof err), -1);
    assert_non_null(strstr(err, ".png or .svg"));
    struct stat st;
    assert_int_not_equal(stat(gif, &st), 0);
    free(gif);
    assert_int_equal(rpl_plot_rd("/nonexistent-dir/rd.png", "t", &s, 1, 1, err, sizeof err), -1);
    assert_non_null(strstr(err, "/nonexistent-dir"));
    const rpl_plot_series broken = SERIES("x", 2, b1, NULL, n1);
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
        cmocka_unit_test(layout_log_log),
        cmocka_unit_test(bad_arguments),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
