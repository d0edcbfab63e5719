/* Rate-distortion plots with cairo; see plot.h.
 *
 * Layout (device units; pixels for PNG, points for SVG): a title band at the top, then two
 * columns of RPL_PLOT_WIDTH / 2, each holding one panel: its title above the plot area, the
 * y tick labels and axis title in the left margin, the x ones below. Every panel derives its
 * own axes from the data of all series, so curves stay comparable within a panel. */
#include "plot.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cairo-svg.h>
#include <cairo.h>

#include "io/atomic.h"

enum { COL_W = RPL_PLOT_WIDTH / 2, MARGIN_L = 100, MARGIN_R = 34, PLOT_TOP = 104,
       MARGIN_B = 78 };

typedef struct axis {
    int log;        /* logarithmic: lo, hi are log10 of the data */
    double lo, hi;  /* the axis range (log10 when log) */
} axis;

typedef struct panel {
    double x0, y0, w, h; /* plot area */
    axis ax, ay;
} panel;

/* The series' colours (a colour-blind-friendly palette) and marker shapes, by index. */
static const double palette[][3] = {
    {0.122, 0.467, 0.706}, {0.839, 0.153, 0.157}, {0.173, 0.627, 0.173},
    {1.000, 0.498, 0.055}, {0.580, 0.404, 0.741}, {0.549, 0.337, 0.294},
    {0.890, 0.467, 0.761}, {0.498, 0.498, 0.498}, {0.737, 0.741, 0.133},
    {0.090, 0.745, 0.812}};
#define NPALETTE (sizeof palette / sizeof *palette)

static void set_err(char *err, size_t errlen, const char *msg)
{
    if (err && errlen)
        snprintf(err, errlen, "%s", msg);
}

/* 1, 2 or 5 times a power of ten, near x > 0. */
static double nice_step(double x)
{
    double e = floor(log10(x)), f = x / pow(10, e);
    double n = f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10;
    return n * pow(10, e);
}

/* The axis end at or below v (up: at or above), v > 0: 1, 1.5, 2, 3, 5 or 7 times a power of
 * ten, so that an end wastes at most a factor 1.5 of the plot. */
static double round_end(double v, int up)
{
    static const double m[] = {1, 1.5, 2, 3, 5, 7, 10};
    double e = floor(log10(v)), f = v / pow(10, e);
    const int nm = (int)(sizeof m / sizeof *m);
    double r = up ? 10 : 1;
    if (up) {
        for (int i = nm - 1; i >= 0; i--)
            if (m[i] >= f * (1 - 1e-9))
                r = m[i];
    } else {
        for (int i = 0; i < nm; i++)
            if (m[i] <= f * (1 + 1e-9))
                r = m[i];
    }
    return r * pow(10, e);
}

static int usable(double v, int log_axis) { return isfinite(v) && (!log_axis || v > 0); }

/* The range of the values of one quantity over every series. which: 0 bpvf, 1 kg,
 * 2 normal. A panel's points need both coordinates, so this only looks at points whose x
 * and y are both finite. */
static axis make_axis(const rpl_plot_series *s, size_t ns, int which, int ywhich)
{
    double mn = INFINITY, mx = -INFINITY;
    for (size_t k = 0; k < ns; k++)
        for (size_t i = 0; i < s[k].n; i++) {
            double x = s[k].bpvf[i], y = ywhich == 1 ? s[k].kg[i] : s[k].normal_deg[i];
            if (!isfinite(x) || !isfinite(y))
                continue;
            double v = which == 0 ? x : y;
            mn = fmin(mn, v);
            mx = fmax(mx, v);
        }
    axis a = {0, 0, 1};
    if (!(mx >= mn)) /* no data */
        return a;
    if (mn > 0 && mx / mn > 10) {
        /* the ends on round values just outside the data (4% of air for the markers) */
        a.log = 1;
        a.lo = log10(round_end(mn / 1.04, 0));
        a.hi = log10(round_end(mx * 1.04, 1));
        return a;
    }
    if (mx == mn) {
        double d = mn != 0 ? 0.1 * fabs(mn) : 1;
        a.lo = mn - d;
        a.hi = mx + d;
    } else {
        double pad = 0.06 * (mx - mn);
        a.lo = mn - pad;
        a.hi = mx + pad;
        if (mn >= 0 && a.lo < 0) /* errors and rates are never negative */
            a.lo = 0;
    }
    return a;
}

/* Fraction 0..1 of v along the axis (NaN when v cannot be shown). */
static double axis_frac(const axis *a, double v)
{
    if (!usable(v, a->log))
        return NAN;
    double t = a->log ? log10(v) : v;
    return (t - a->lo) / (a->hi - a->lo);
}

static double px(const panel *p, double v) { return p->x0 + axis_frac(&p->ax, v) * p->w; }
static double py(const panel *p, double v) { return p->y0 + p->h - axis_frac(&p->ay, v) * p->h; }

/* The ticks of an axis: calls back with the value, whether it is a major (labelled) tick. */
typedef void (*tick_fn)(cairo_t *cr, const panel *p, int vertical, double v, int major);

static void for_ticks(cairo_t *cr, const panel *p, int vertical, tick_fn fn)
{
    const axis *a = vertical ? &p->ay : &p->ax;
    if (a->log) {
        int label125 = a->hi - a->lo < 3.01; /* few decades: label 2 and 5 too */
        for (int d = (int)floor(a->lo); d <= (int)ceil(a->hi); d++)
            for (int m = 1; m <= 9; m++) {
                double v = m * pow(10, d), l = log10(v);
                if (l < a->lo - 1e-12 || l > a->hi + 1e-12)
                    continue;
                fn(cr, p, vertical, v, m == 1 || (label125 && (m == 2 || m == 5)));
            }
        return;
    }
    double step = nice_step((a->hi - a->lo) / 6);
    for (double k = ceil(a->lo / step - 1e-9); k * step <= a->hi + 1e-9 * step; k++) {
        double v = k * step;
        if (fabs(v) < 1e-9 * step)
            v = 0;
        fn(cr, p, vertical, v, 1);
        /* a minor line halfway */
        double h = v + 0.5 * step;
        if (h <= a->hi)
            fn(cr, p, vertical, h, 0);
    }
}

/* Lines on 1-pixel boundaries look sharp: a 1-unit line centred on a half coordinate. */
static double crisp(double v) { return floor(v) + 0.5; }

static void grid_tick(cairo_t *cr, const panel *p, int vertical, double v, int major)
{
    double g = major ? 0.86 : 0.94;
    cairo_set_source_rgb(cr, g, g, g);
    cairo_set_line_width(cr, 1);
    if (vertical) {
        double y = crisp(py(p, v));
        cairo_move_to(cr, p->x0, y);
        cairo_line_to(cr, p->x0 + p->w, y);
    } else {
        double x = crisp(px(p, v));
        cairo_move_to(cr, x, p->y0);
        cairo_line_to(cr, x, p->y0 + p->h);
    }
    cairo_stroke(cr);
}

static void fmt_tick(char *buf, size_t n, double v)
{
    snprintf(buf, n, "%.6g", v);
}

static void label_tick(cairo_t *cr, const panel *p, int vertical, double v, int major)
{
    if (!major)
        return;
    char buf[32];
    fmt_tick(buf, sizeof buf, v);
    cairo_text_extents_t e;
    cairo_text_extents(cr, buf, &e);
    cairo_set_source_rgb(cr, 0.25, 0.25, 0.25);
    /* the tick mark */
    cairo_set_line_width(cr, 1);
    if (vertical) {
        double y = crisp(py(p, v));
        cairo_move_to(cr, p->x0 - 5, y);
        cairo_line_to(cr, p->x0, y);
        cairo_stroke(cr);
        cairo_move_to(cr, p->x0 - 9 - e.x_advance, py(p, v) - e.y_bearing - e.height / 2);
    } else {
        double x = crisp(px(p, v));
        cairo_move_to(cr, x, p->y0 + p->h);
        cairo_line_to(cr, x, p->y0 + p->h + 5);
        cairo_stroke(cr);
        cairo_move_to(cr, px(p, v) - e.x_advance / 2, p->y0 + p->h + 10 - e.y_bearing);
    }
    cairo_show_text(cr, buf);
}

static void marker(cairo_t *cr, int shape, double x, double y, double r)
{
    switch (shape % 5) {
    case 0: cairo_arc(cr, x, y, r, 0, 2 * M_PI); break;
    case 1: cairo_rectangle(cr, x - 0.85 * r, y - 0.85 * r, 1.7 * r, 1.7 * r); break;
    case 2:
        cairo_move_to(cr, x, y - 1.2 * r);
        cairo_line_to(cr, x + 1.1 * r, y + 0.75 * r);
        cairo_line_to(cr, x - 1.1 * r, y + 0.75 * r);
        cairo_close_path(cr);
        break;
    case 3:
        cairo_move_to(cr, x, y - 1.25 * r);
        cairo_line_to(cr, x + r, y);
        cairo_line_to(cr, x, y + 1.25 * r);
        cairo_line_to(cr, x - r, y);
        cairo_close_path(cr);
        break;
    default:
        cairo_move_to(cr, x, y + 1.2 * r);
        cairo_line_to(cr, x + 1.1 * r, y - 0.75 * r);
        cairo_line_to(cr, x - 1.1 * r, y - 0.75 * r);
        cairo_close_path(cr);
        break;
    }
}

/* Draws a filled marker with a white rim, so overlapping curves stay readable. */
static void draw_marker(cairo_t *cr, size_t k, double x, double y)
{
    const double *c = palette[k % NPALETTE];
    marker(cr, (int)k, x, y, 5.5);
    cairo_set_source_rgb(cr, c[0], c[1], c[2]);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_set_line_width(cr, 1.2);
    cairo_stroke(cr);
}

/* The y value of point i of series s on panel ywhich (1 kg, 2 normal). */
static double yval(const rpl_plot_series *s, int ywhich, size_t i)
{
    return ywhich == 1 ? s->kg[i] : s->normal_deg[i];
}

static void draw_series(cairo_t *cr, const panel *p, const rpl_plot_series *s, size_t k,
                        int ywhich)
{
    /* the points in order of increasing rate (insertion sort: a curve has few points) */
    size_t *order = malloc(sizeof(size_t) * (s->n ? s->n : 1)), n = 0;
    if (!order)
        return; /* no memory: the curve is missing, cairo would fail soon anyway */
    for (size_t i = 0; i < s->n; i++) {
        if (!usable(s->bpvf[i], p->ax.log) || !usable(yval(s, ywhich, i), p->ay.log))
            continue;
        size_t j = n++;
        while (j > 0 && s->bpvf[order[j - 1]] > s->bpvf[i]) {
            order[j] = order[j - 1];
            j--;
        }
        order[j] = i;
    }
    if (!n) {
        free(order);
        return;
    }
    const double *c = palette[k % NPALETTE];
    cairo_set_source_rgb(cr, c[0], c[1], c[2]);
    cairo_set_line_width(cr, 2.5);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    for (size_t j = 0; j < n; j++) {
        double x = px(p, s->bpvf[order[j]]), y = py(p, yval(s, ywhich, order[j]));
        if (j == 0)
            cairo_move_to(cr, x, y);
        else
            cairo_line_to(cr, x, y);
    }
    cairo_stroke(cr);
    for (size_t j = 0; j < n; j++)
        draw_marker(cr, k, px(p, s->bpvf[order[j]]), py(p, yval(s, ywhich, order[j])));
    free(order);
}

static void draw_legend(cairo_t *cr, const panel *p, const rpl_plot_series *s, size_t ns)
{
    cairo_set_font_size(cr, 15);
    double wmax = 0;
    size_t rows = 0;
    for (size_t k = 0; k < ns; k++) {
        if (!s[k].name || !s[k].name[0])
            continue;
        cairo_text_extents_t e;
        cairo_text_extents(cr, s[k].name, &e);
        wmax = fmax(wmax, e.x_advance);
        rows++;
    }
    if (!rows)
        return;
    const double row_h = 24, pad = 10, sample = 34;
    double bw = pad + sample + 8 + wmax + pad, bh = pad + rows * row_h + pad - 6;
    double bx = p->x0 + p->w - bw - 12, by = p->y0 + 12;
    cairo_rectangle(cr, crisp(bx), crisp(by), floor(bw), floor(bh));
    cairo_set_source_rgba(cr, 1, 1, 1, 0.92);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.75, 0.75, 0.75);
    cairo_set_line_width(cr, 1);
    cairo_stroke(cr);
    size_t r = 0;
    for (size_t k = 0; k < ns; k++) {
        if (!s[k].name || !s[k].name[0])
            continue;
        double cy = by + pad + row_h * (double)r + 7;
        const double *c = palette[k % NPALETTE];
        cairo_set_source_rgb(cr, c[0], c[1], c[2]);
        cairo_set_line_width(cr, 2.5);
        cairo_move_to(cr, bx + pad, cy);
        cairo_line_to(cr, bx + pad + sample, cy);
        cairo_stroke(cr);
        draw_marker(cr, k, bx + pad + sample / 2, cy);
        cairo_text_extents_t e;
        cairo_text_extents(cr, s[k].name, &e);
        cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
        cairo_move_to(cr, bx + pad + sample + 8, cy - e.y_bearing - e.height / 2);
        cairo_show_text(cr, s[k].name);
        r++;
    }
}

static void draw_panel(cairo_t *cr, double col_x, const rpl_plot_series *s, size_t ns,
                       int ywhich, const char *ptitle, const char *ytitle, int legend)
{
    panel p = {col_x + MARGIN_L, PLOT_TOP, COL_W - MARGIN_L - MARGIN_R,
               RPL_PLOT_HEIGHT - PLOT_TOP - MARGIN_B, make_axis(s, ns, 0, ywhich),
               make_axis(s, ns, 1, ywhich)};
    /* plot background and grid */
    cairo_rectangle(cr, p.x0, p.y0, p.w, p.h);
    cairo_set_source_rgb(cr, 0.985, 0.985, 0.99);
    cairo_fill(cr);
    for_ticks(cr, &p, 0, grid_tick);
    for_ticks(cr, &p, 1, grid_tick);
    cairo_rectangle(cr, crisp(p.x0), crisp(p.y0), floor(p.w), floor(p.h));
    cairo_set_source_rgb(cr, 0.35, 0.35, 0.35);
    cairo_set_line_width(cr, 1);
    cairo_stroke(cr);
    /* tick labels */
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, 14);
    for_ticks(cr, &p, 0, label_tick);
    for_ticks(cr, &p, 1, label_tick);
    /* axis titles */
    cairo_text_extents_t e;
    cairo_set_font_size(cr, 16);
    cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
    char xt[96];
    snprintf(xt, sizeof xt, "rate (bits per vertex per frame)%s", p.ax.log ? ", log scale" : "");
    cairo_text_extents(cr, xt, &e);
    cairo_move_to(cr, p.x0 + p.w / 2 - e.x_advance / 2, p.y0 + p.h + 58);
    cairo_show_text(cr, xt);
    char yt[96];
    snprintf(yt, sizeof yt, "%s%s", ytitle, p.ay.log ? ", log scale" : "");
    cairo_text_extents(cr, yt, &e);
    cairo_save(cr);
    cairo_move_to(cr, col_x + 30, p.y0 + p.h / 2 + e.x_advance / 2);
    cairo_rotate(cr, -M_PI / 2);
    cairo_show_text(cr, yt);
    cairo_restore(cr);
    /* panel title */
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
    cairo_set_font_size(cr, 18);
    cairo_move_to(cr, p.x0, p.y0 - 14);
    cairo_show_text(cr, ptitle);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    /* the curves, clipped to the plot area (markers may overhang it a little) */
    cairo_save(cr);
    cairo_rectangle(cr, p.x0 - 7, p.y0 - 7, p.w + 14, p.h + 14);
    cairo_clip(cr);
    for (size_t k = 0; k < ns; k++)
        draw_series(cr, &p, &s[k], k, ywhich);
    cairo_restore(cr);
    if (legend)
        draw_legend(cr, &p, s, ns);
}

static void draw(cairo_t *cr, const char *title, const rpl_plot_series *s, size_t ns)
{
    cairo_set_antialias(cr, CAIRO_ANTIALIAS_BEST);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    if (title && title[0]) {
        cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                               CAIRO_FONT_WEIGHT_BOLD);
        cairo_set_font_size(cr, 24);
        cairo_text_extents_t e;
        cairo_text_extents(cr, title, &e);
        cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
        cairo_move_to(cr, RPL_PLOT_WIDTH / 2.0 - e.x_advance / 2, 42);
        cairo_show_text(cr, title);
    }
    draw_panel(cr, 0, s, ns, 1, "Rate vs KG error", "KG error (%)", 1);
    draw_panel(cr, COL_W, s, ns, 2, "Rate vs mean vertex-normal error",
               "mean normal error (degrees)", 0);
}

static cairo_status_t write_fn(void *closure, const unsigned char *data, unsigned int len)
{
    return fwrite(data, 1, len, (FILE *)closure) == len ? CAIRO_STATUS_SUCCESS
                                                        : CAIRO_STATUS_WRITE_ERROR;
}

/* 1 PNG, 2 SVG, 0 neither, from the last four characters of path, ignoring case. */
static int format_of(const char *path)
{
    size_t n = strlen(path);
    if (n < 5)
        return 0;
    char ext[5];
    for (int i = 0; i < 4; i++)
        ext[i] = (char)tolower((unsigned char)path[n - 4 + i]);
    ext[4] = 0;
    return !strcmp(ext, ".png") ? 1 : !strcmp(ext, ".svg") ? 2 : 0;
}

int rpl_plot_rd(const char *path, const char *title, const rpl_plot_series *s, size_t ns,
                int force, char *err, size_t errlen)
{
    if (!path || (!s && ns)) {
        set_err(err, errlen, "plot: NULL argument");
        return -1;
    }
    int fmt = format_of(path);
    if (!fmt) {
        char m[600];
        snprintf(m, sizeof m, "%s: a plot must be .png or .svg", path);
        set_err(err, errlen, m);
        return -1;
    }
    for (size_t k = 0; k < ns; k++)
        if (s[k].n && (!s[k].bpvf || !s[k].kg || !s[k].normal_deg)) {
            set_err(err, errlen, "plot: a series without its arrays");
            return -1;
        }
    rpl_diag d;
    rpl_diag_clear(&d);
    rpl_tmpfile t;
    memset(&t, 0, sizeof t);
    if (rpl_tmp_check_target(path, force, &d) < 0 || rpl_tmp_open(&t, path, &d) < 0) {
        set_err(err, errlen, d.message);
        rpl_tmp_discard(&t);
        return -1;
    }
    cairo_surface_t *sf =
        fmt == 1 ? cairo_image_surface_create(CAIRO_FORMAT_RGB24, RPL_PLOT_WIDTH, RPL_PLOT_HEIGHT)
                 : cairo_svg_surface_create_for_stream(write_fn, t.f, RPL_PLOT_WIDTH,
                                                       RPL_PLOT_HEIGHT);
    cairo_t *cr = cairo_create(sf);
    draw(cr, title, s, ns);
    cairo_status_t cs = cairo_status(cr);
    cairo_destroy(cr);
    if (cs == CAIRO_STATUS_SUCCESS && fmt == 1)
        cs = cairo_surface_write_to_png_stream(sf, write_fn, t.f);
    cairo_surface_finish(sf);
    if (cs == CAIRO_STATUS_SUCCESS)
        cs = cairo_surface_status(sf);
    cairo_surface_destroy(sf);
    if (cs != CAIRO_STATUS_SUCCESS) {
        char m[600];
        snprintf(m, sizeof m, "%s: cannot draw the plot: %s", path, cairo_status_to_string(cs));
        set_err(err, errlen, m);
        rpl_tmp_discard(&t);
        return -1;
    }
    if (rpl_tmp_close(&t, &d) < 0 || rpl_tmp_commit(&t, force, &d) < 0) {
        set_err(err, errlen, d.message);
        rpl_tmp_discard(&t);
        return -1;
    }
    rpl_tmp_discard(&t);
    return 0;
}
