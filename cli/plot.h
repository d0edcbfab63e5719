/* Rate-distortion plots (cairo): rate against KG error and against mean vertex-normal error,
 * two panels side by side, one curve per series. Used by `ripple rd --plot` and meant for the
 * benchmarks too (ripple against its peers), so it depends on cairo and the library's atomic
 * writer (src/io/atomic.h) only, nothing of the CLI. Built only when cairo is found
 * (meson option `plot`); RPL_HAVE_PLOT is then defined for the CLI. */
#ifndef RPL_CLI_PLOT_H
#define RPL_CLI_PLOT_H

#include <stddef.h>

/** One curve. The three arrays hold n values each and are only read. Points whose value on a
 * panel is not finite (or not positive on a logarithmic axis) are left out of that panel.
 * The line joins the remaining points in order of increasing bpvf. */
typedef struct rpl_plot_series {
    const char *name; /**< legend text; NULL or "" for none */
    size_t n;
    const double *bpvf;       /**< rate, bits per vertex per frame (x of both panels) */
    const double *kg;         /**< KG error, percent (y of the left panel) */
    const double *normal_deg; /**< mean vertex-normal error, degrees (y of the right panel) */
} rpl_plot_series;

/** Width and height of the picture: pixels for PNG, points for SVG. */
#define RPL_PLOT_WIDTH 1600
#define RPL_PLOT_HEIGHT 700

/** Draws the ns series into path, PNG or SVG by its extension (.png / .svg, any case).
 * An axis is logarithmic when its data span more than a factor 10, else linear; ticks fall
 * on 1-2-5 values. The picture goes to a temporary file beside path that is renamed into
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
