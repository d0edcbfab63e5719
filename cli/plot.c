/* Rate-distortion plots with cairo; see plot.h.
 *
 * Layout (device units; pixels for PNG, points for SVG): a title band at the top, then rows
 * of two columns of RPL_PLOT_WIDTH / 2, each holding one panel: its title above the plot
 * area, the y tick labels and axis title in the left margin, the x ones below. Every panel
 * derives its own axes from the data of all series, so curves stay comparable within a
 * panel. */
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
    int log;        /* logarithmic: lo, hi are log10 of the data (always, now) */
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

/* The y values of series s on the panel of metric m (NULL: none). */
static const double *yarr(const rpl_plot_series *s, int m)
{
    switch (m) {
    case RPL_PLOT_KG: return s->kg;
    case RPL_PLOT_NORMAL_MEAN: return s->normal_deg;
    case RPL_PLOT_RMS: return s->rms;
    case RPL_PLOT_MAX_ERROR: return s->max_error;
    case RPL_PLOT_NORMAL_P95: return s->normal_p95_deg;
    default: return s->sted;
    }
}

/* The log10 range of the values of one quantity (x: 1 the rate, 0 the metric m) over
 * every series' points that the panel of m shows (both coordinates finite and positive),
 * rounded out to 1-2-5 values with 4% of air for the markers. *count gets the points. */
static axis make_axis(const rpl_plot_series *s, size_t ns, int x, int m, size_t *count)
{
    double mn = INFINITY, mx = -INFINITY;
    size_t c = 0;
    for (size_t k = 0; k < ns; k++) {
        const double *y = yarr(&s[k], m);
        for (size_t i = 0; y && i < s[k].n; i++) {
            if (!usable(s[k].bpvf[i], 1) || !usable(y[i], 1))
                continue;
            double v = x ? s[k].bpvf[i] : y[i];
            mn = fmin(mn, v);
            mx = fmax(mx, v);
            c++;
        }
    }
    if (count)
        *count = c;
    axis a = {1, 0, 1}; /* no data: one empty decade */
    if (!(mx >= mn))
        return a;
    a.lo = log10(round_end(mn / 1.04, 0));
    a.hi = log10(round_end(mx * 1.04, 1));
    return a;
}

size_t rpl_plot_layout(const rpl_plot_series *s, size_t ns, rpl_plot_panel *out)
{
    size_t np = 0;
    for (int m = 0; m < RPL_PLOT_METRICS; m++) {
        int given = m <= RPL_PLOT_NORMAL_MEAN;
        for (size_t k = 0; k < ns && !given; k++)
            given = s[k].n && yarr(&s[k], m);
        if (!given)
            continue;
        rpl_plot_panel *p = &out[np++];
        axis ax = make_axis(s, ns, 1, m, &p->points), ay = make_axis(s, ns, 0, m, NULL);
        p->metric = m;
        p->log_x = ax.log;
        p->log_y = ay.log;
        p->x_lo = ax.lo;
        p->x_hi = ax.hi;
        p->y_lo = ay.lo;
        p->y_hi = ay.hi;
    }
    return np;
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
    /* few decades: label 2 and 5 too; less than one: every tick */
    const int label125 = a->hi - a->lo < 3.01, label_all = a->hi - a->lo < 0.7;
    for (int d = (int)floor(a->lo); d <= (int)ceil(a->hi); d++)
        for (int m = 1; m <= 9; m++) {
            double v = m * pow(10, d), l = log10(v);
            if (l < a->lo - 1e-12 || l > a->hi + 1e-12)
                continue;
            fn(cr, p, vertical, v, label_all || m == 1 || (label125 && (m == 2 || m == 5)));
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

static void draw_series(cairo_t *cr, const panel *p, const rpl_plot_series *s, size_t k,
                        int metric)
{
    const double *y = yarr(s, metric);
    if (!y)
        return;
    /* the points in order of increasing rate (insertion sort: a curve has few points) */
    size_t *order = malloc(sizeof(size_t) * (s->n ? s->n : 1)), n = 0;
    if (!order)
        return; /* no memory: the curve is missing, cairo would fail soon anyway */
    for (size_t i = 0; i < s->n; i++) {
        if (!usable(s->bpvf[i], p->ax.log) || !usable(y[i], p->ay.log))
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
        double xx = px(p, s->bpvf[order[j]]), yy = py(p, y[order[j]]);
        if (j == 0)
            cairo_move_to(cr, xx, yy);
        else
            cairo_line_to(cr, xx, yy);
    }
    cairo_stroke(cr);
    for (size_t j = 0; j < n; j++)
        draw_marker(cr, k, px(p, s->bpvf[order[j]]), py(p, y[order[j]]));
    /* the operating points' names, above and right of their markers */
    cairo_set_font_size(cr, 12);
    for (size_t j = 0; s->labels && j < n; j++) {
        const char *t = s->labels[order[j]];
        if (!t || !t[0])
            continue;
        cairo_text_extents_t e;
        cairo_text_extents(cr, t, &e);
        double lx = px(p, s->bpvf[order[j]]) + 8, ly = py(p, y[order[j]]) - 8;
        if (ly - e.height < p->y0) /* at the top: below the marker */
            ly += 16 + e.height;
        if (lx + e.x_advance > p->x0 + p->w) /* at the right: left of it */
            lx -= 16 + e.x_advance;
        cairo_set_source_rgb(cr, 0.55 * c[0], 0.55 * c[1], 0.55 * c[2]);
        cairo_move_to(cr, lx, ly);
        cairo_show_text(cr, t);
    }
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

/* Titles of the panels, by enum rpl_plot_metric. */
static const char *const panel_title[RPL_PLOT_METRICS] = {
    "Rate vs KG error", "Rate vs mean vertex-normal error", "Rate vs RMS error",
    "Rate vs maximum error", "Rate vs 95th-percentile normal error", "Rate vs STED"};
static const char *const axis_title[RPL_PLOT_METRICS] = {
    "KG error (%)", "mean normal error (degrees)", "RMS error (of the diagonal)",
    "maximum error (of the diagonal)", "95th-percentile normal error (degrees)", "STED"};

static void draw_panel(cairo_t *cr, double col_x, double row_y, const rpl_plot_series *s,
                       size_t ns, const rpl_plot_panel *pl, int legend)
{
    const int metric = pl->metric;
    const char *ptitle = panel_title[metric], *ytitle = axis_title[metric];
    panel p = {col_x + MARGIN_L, row_y + PLOT_TOP, COL_W - MARGIN_L - MARGIN_R,
               RPL_PLOT_HEIGHT - PLOT_TOP - MARGIN_B, {pl->log_x, pl->x_lo, pl->x_hi},
               {pl->log_y, pl->y_lo, pl->y_hi}};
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
        draw_series(cr, &p, &s[k], k, metric);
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
    rpl_plot_panel pl[RPL_PLOT_METRICS];
    size_t np = rpl_plot_layout(s, ns, pl);
    for (size_t i = 0; i < np; i++)
        draw_panel(cr, (double)(i % 2) * COL_W, (double)(i / 2) * RPL_PLOT_ROW_HEIGHT, s, ns,
                   &pl[i], i == 0);
}

/* The picture's height for the series: RPL_PLOT_HEIGHT, plus a row per two more panels. */
static int picture_height(const rpl_plot_series *s, size_t ns)
{
    rpl_plot_panel pl[RPL_PLOT_METRICS];
    size_t rows = (rpl_plot_layout(s, ns, pl) + 1) / 2;
    return RPL_PLOT_HEIGHT + (int)(rows - 1) * RPL_PLOT_ROW_HEIGHT;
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
    const int height = picture_height(s, ns);
    cairo_surface_t *sf =
        fmt == 1 ? cairo_image_surface_create(CAIRO_FORMAT_RGB24, RPL_PLOT_WIDTH, height)
                 : cairo_svg_surface_create_for_stream(write_fn, t.f, RPL_PLOT_WIDTH, height);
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
