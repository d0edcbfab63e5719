/* ripple: rate and distortion of a decoded animation against its original.
 *
 * One implementation serves the CLI, the tests and the benchmarks. docs/metrics.md gives
 * every definition and constant. It streams over frames in two passes, so a long sequence is
 * never held in memory, let alone both sequences:
 *
 * @code
 * rpl_metrics *m;
 * rpl_metrics_create(&m, &mesh, 0);
 * for (f = 0; f < nframes; f++) rpl_metrics_add_reference(m, original[f]);  // pass 1
 * for (f = 0; f < nframes; f++) rpl_metrics_add_frame(m, original[f], decoded[f]); // pass 2
 * rpl_metrics_result r;
 * rpl_metrics_finish(m, &r);
 * rpl_metrics_destroy(&m);
 * @endcode
 *
 * Pass 1 measures the original alone (bounding box of the whole sequence, the KG
 * denominator, the mean edge length that scales STED's temporal edges). Pass 2 compares frame
 * by frame. Memory: O(vertices + edges) plus 4 bytes per vertex-frame for the exact
 * 95th percentile of the normal error.
 *
 * Thread safety: a rpl_metrics object is used from one thread; independent objects may run
 * in parallel.
 */
#ifndef RIPPLE_METRICS_H
#define RIPPLE_METRICS_H

#include "common.h"
#include "mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Bits per vertex per frame of a stream of `bytes` bytes: 8 * bytes / (nverts * nframes);
 * 0 when nverts or nframes is 0. */
RPL_API double rpl_bpvf(uint64_t bytes, uint32_t nverts, uint32_t nframes);

/** The results. Errors are relative (to the bounding-box diagonal of the whole original
 * sequence) unless the name says _abs; angles are in degrees. */
typedef struct rpl_metrics_result {
    uint32_t frames, vertices;
    double diagonal;        /**< bounding-box diagonal of the original sequence */
    double rms;             /**< sqrt(mean |p - p'|^2) / diagonal over all vertex-frames */
    double max_error;       /**< max |p - p'| / diagonal */
    double max_error_abs;   /**< max |p - p'| */
    double kg;              /**< Karni-Gotsman error, percent, per-frame centroid form */
    double normal_mean_deg; /**< area-weighted vertex normal angle: mean, */
    double normal_rms_deg;  /**< root mean square, */
    double normal_p95_deg;  /**< and 95th percentile (linear interpolation) */
    uint64_t normal_count;  /**< vertex-frames in the normal statistics */
    uint64_t normal_degenerate; /**< of those, decoded normal degenerate (counted as 90 deg) */
    double sted;            /**< sqrt(sted_s^2 + (0.5 sted_t)^2) */
    double sted_s;          /**< spatial part */
    double sted_t;          /**< temporal part (0 for one frame) */
} rpl_metrics_result;

/** The errors of one frame (rpl_metrics_frame_result()), on the scale of the whole
 * sequence: relative errors use the sequence's diagonal, so that frames compare. */
typedef struct rpl_metrics_frame {
    uint32_t frame;         /**< 0-based index of the frame in pass 2 */
    double rms;             /**< sqrt(mean over its vertices |p - p'|^2) / diagonal */
    double max_error;       /**< max |p - p'| / diagonal */
    double max_error_abs;   /**< max |p - p'| */
    double kg;              /**< 100 ||A_f - A'_f|| / ||A_f - centroid(A_f)||, percent: the
                                 KG error of this frame alone (0 / 0 = 0, x / 0 = inf) */
    double normal_mean_deg; /**< mean and root mean square of the normal angles of the */
    double normal_rms_deg;  /**< frame's vertices (0 when none counts) */
    uint64_t normal_count;  /**< vertices in them (the original's normal not degenerate) */
    double sted_s;          /**< the spatial STED part over the frame's vertices */
    double sted_t;          /**< the temporal part from the previous frame (0 for frame 0) */
} rpl_metrics_frame;

typedef struct rpl_metrics rpl_metrics;

/** Creates a metrics accumulator for animations with connectivity mesh (only nverts, ntris,
 * tris are used; they are copied, mesh need not outlive the call).
 * @param flags 0 (reserved)
 * @return RPL_OK, RPL_ERR_INVALID_ARG (NULL arguments, flags != 0, an index out of range),
 *         RPL_ERR_LIMIT (a mesh too large for 32-bit edge counts) or RPL_ERR_NOMEM.
 *         Allocates O(vertices + edges). */
RPL_API int rpl_metrics_create(rpl_metrics **out, const rpl_mesh *mesh, unsigned flags);

/** Pass 1: one frame of the original (3*nverts floats), in order. Every reference frame must
 * come before the first rpl_metrics_add_frame(). Returns RPL_ERR_INVALID_ARG when called
 * after pass 2 began, RPL_ERR_NONFINITE for a NaN / Inf coordinate, RPL_ERR_LIMIT after
 * 2^32 - 1 frames. A failed call leaves the object unchanged. No allocation. */
RPL_API int rpl_metrics_add_reference(rpl_metrics *m, const float *original);

/** Pass 2: frame f of the original and of the decoded animation, f = 0, 1, ... in order.
 * Returns RPL_ERR_MISMATCH when more frames come than pass 1 had, RPL_ERR_NONFINITE for a
 * NaN / Inf coordinate in either frame. May grow the array of normal angles (RPL_ERR_NOMEM).
 * A failed call leaves the object unchanged. */
RPL_API int rpl_metrics_add_frame(rpl_metrics *m, const float *original, const float *decoded);

/** The errors of the frame last accepted by rpl_metrics_add_frame() (computed then; this
 * call only copies them). Returns RPL_ERR_INVALID_ARG for NULL arguments or before the
 * first rpl_metrics_add_frame() succeeded. No allocation. */
RPL_API int rpl_metrics_frame_result(const rpl_metrics *m, rpl_metrics_frame *frame);

/** Computes the results. Returns RPL_ERR_MISMATCH unless pass 2 saw exactly the frames of
 * pass 1 (same count, and the same original positions: a checksum of each pass is kept).
 * The object may be destroyed afterwards. */
RPL_API int rpl_metrics_finish(rpl_metrics *m, rpl_metrics_result *result);

/** Frees m and sets *m to NULL; NULL and *m == NULL are ignored. */
RPL_API void rpl_metrics_destroy(rpl_metrics **m);

#ifdef __cplusplus
}
#endif

#endif /* RIPPLE_METRICS_H */
