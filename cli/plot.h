/* Rate-distortion plots (cairo): rate against KG error and against mean vertex-normal error,
 * and against the other metrics of `ripple eval` when the series give them (RMS, maximum
 * error, 95th-percentile normal error, STED), two panels a row, one curve per series, every
 * axis logarithmic, each operating point labelled when the series names them. Used by `ripple rd --plot` and meant for the
 * benchmarks too (ripple against its peers), so it depends on cairo and the library's atomic
 * writer (src/io/atomic.h) only, nothing of the CLI. Built only when cairo is found
 * (meson option `plot`); RPL_HAVE_PLOT is then defined for the CLI. */
#ifndef RPL_CLI_PLOT_H
#define RPL_CLI_PLOT_H

#include <stddef.h>

/** One curve. The arrays hold n values each and are only read. Points whose value on a
 * panel is not finite or not positive (the axes are logarithmic) are left out of that panel.
 * The line joins the remaining points in order of increasing bpvf. */
typedef struct rpl_plot_series {
    const char *name; /**< legend text; NULL or "" for none */
    size_t n;
    const double *bpvf;       /**< rate, bits per vertex per frame (x of every panel) */
    const double *kg;         /**< KG error, percent (first panel) */
    const double *normal_deg; /**< mean vertex-normal error, degrees (second panel) */
    /* Optional (NULL: this series has no point on that panel; a panel no series fills is
     * not drawn): */
    const double *rms;        /**< RMS error relative to the diagonal */
    const double *max_error;  /**< maximum error relative to the diagonal */
    const double *normal_p95_deg; /**< 95th-percentile normal error, degrees */
    const double *sted;       /**< STED */
    const char *const *labels; /**< n texts drawn beside the points (the settings), or NULL */
} rpl_plot_series;

/** The panels, in their order on the picture (two a row). */
enum rpl_plot_metric {
    RPL_PLOT_KG,
    RPL_PLOT_NORMAL_MEAN,
    RPL_PLOT_RMS,
    RPL_PLOT_MAX_ERROR,
    RPL_PLOT_NORMAL_P95,
    RPL_PLOT_STED,
    RPL_PLOT_METRICS
};

/** Width of the picture and height of its first row: pixels for PNG, points for SVG. Each
 * further row of two panels adds RPL_PLOT_ROW_HEIGHT. */
#define RPL_PLOT_WIDTH 1600
#define RPL_PLOT_HEIGHT 700
#define RPL_PLOT_ROW_HEIGHT 620

/** A panel as it will be drawn: its metric and its axes, log10 of the data's range rounded
 * out to 1-2-5 values. */
typedef struct rpl_plot_panel {
    int metric;             /**< enum rpl_plot_metric */
    int log_x, log_y;       /**< 1: logarithmic (always, when the panel has data) */
    double x_lo, x_hi, y_lo, y_hi; /**< the axis ends (log10 of the values when log) */
    size_t points;          /**< points shown on it, over every series */
} rpl_plot_panel;

/** The layout rpl_plot_rd() draws: the panels (at most RPL_PLOT_METRICS into out), in order:
 * KG and mean normal error always, the optional metrics that some series gives. Returns
 * their count. Pure; no allocation. */
size_t rpl_plot_layout(const rpl_plot_series *s, size_t ns, rpl_plot_panel *out);

/** Draws the ns series into path, PNG or SVG by its extension (.png / .svg, any case).
 * Every axis is logarithmic (rate and error alike, so that every panel reads the same way);
 * ticks fall on 1-2-5 values. The picture goes to a temporary file beside path that is renamed into
 * place when complete: path is either the whole picture or untouched. An existing path is
 * replaced only when force is nonzero.
 * @param title  drawn at the top (e.g. the input's name); NULL for none
 * @return 0, or -1 with a message in err (errlen bytes, may be 0): another extension, no
 *         series, cairo errors, I/O errors.
 * Not thread-safe with respect to cairo's font cache on some platforms; call from one
 * thread at a time. Allocates only through cairo, all freed before returning. */
int rpl_plot_rd(const char *path, const char *title, const rpl_plot_series *s, size_t ns,
                int force, char *err, size_t errlen);

#endif
