/* ripple: the .rpl encoder (stream format v0, docs/bitstream.md).
 *
 * Version 0 encodes a whole animation held in memory in one call: one static hierarchy built
 * by decimation, one block, an I-frame coded with geometry-free weights at a finer step, then
 * every other frame as the temporal delta of its closed-loop quantised wavelet coefficients,
 * range coded. A streaming (frame-by-frame) encoder comes later.
 */
#ifndef RIPPLE_ENCODER_H
#define RIPPLE_ENCODER_H

#include <stddef.h>
#include <stdint.h>

#include "common.h"

#ifdef __cplusplus
extern "C" {
#endif

struct rpl_anim; /* io.h */

/** Encoder settings. Fill with rpl_encoder_default_params(), then change what you need. */
typedef struct rpl_encoder_params {
    /** Quantisation step relative to the bounding-box diagonal of the whole animation (all
     * frames); finite, in (0, 1]. Default 1e-3. The finest level's normal step is
     * rel_step * diagonal, coarser levels 0.8x finer per level. */
    double rel_step;
    /** Caps on the input counts (RPL_ERR_LIMIT beyond them). Default rpl_limits_default(). */
    rpl_limits limits;
    /** Optional, caller-owned: receives nframes * 3 * nverts floats, the positions the
     * decoder will output, bit for bit (the encoder's closed-loop reconstruction). NULL: not
     * wanted. */
    float *reconstruction;
} rpl_encoder_params;

/** What rpl_encode_anim() produced. Byte counts include the chunks' framing
 * (RPL_CHUNK_OVERHEAD = 12 bytes per chunk); total = header + mesh + hierarchy + coefficients
 * + 12 (the END chunk). */
typedef struct rpl_encode_stats {
    uint64_t total_bytes;
    uint64_t header_bytes;      /**< the stream header */
    uint64_t mesh_bytes;        /**< MESH chunk */
    uint64_t hierarchy_bytes;   /**< HIER chunk */
    uint64_t coef_bytes;        /**< BLCK chunk and every FRAM chunk */
    uint64_t iframe_bytes;      /**< the first FRAM chunk (the I-frame) */
    uint32_t levels;            /**< pyramid levels (M_0 included) */
    uint64_t clamped;           /**< quantised values clamped to +-2^30 (0 for sane steps) */
    double diagonal;            /**< bounding-box diagonal the steps are relative to */
    double max_error_bound;     /**< per-vertex error bound of the closed loop (Euclidean,
                                     in input units), over all frames */
} rpl_encode_stats;

/** Fills p with the defaults above. NULL is ignored. Thread-safe. */
RPL_API void rpl_encoder_default_params(rpl_encoder_params *p);

/** Encodes animation a into a complete .rpl stream.
 * @param a      the animation (io.h); not modified. At least one frame, one vertex and one
 *               triangle; every coordinate finite (else RPL_ERR_NONFINITE).
 * @param params settings, or NULL for the defaults
 * @param out    receives the stream, malloc'd: the caller frees it with free(); NULL on
 *               failure
 * @param size   receives its size in bytes (0 on failure)
 * @param stats  filled on success when not NULL
 * @param diag   filled on failure when not NULL
 * @return RPL_OK, RPL_ERR_INVALID_ARG (NULL arguments, a bad rel_step, an empty
 *         animation), RPL_ERR_LIMIT, RPL_ERR_NONFINITE, RPL_ERR_RANGE (a triangle index >=
 *         nverts), RPL_ERR_NOMEM.
 * Deterministic: the same input and parameters give the same bytes on every build.
 * Allocates working memory linear in the mesh size plus the output; frees it before
 * returning. Thread-safe (no shared state; a and params are only read). */
RPL_API int rpl_encode_anim(const struct rpl_anim *a, const rpl_encoder_params *params,
                            uint8_t **out, size_t *size, rpl_encode_stats *stats,
                            rpl_diag *diag);

#ifdef __cplusplus
}
#endif

#endif /* RIPPLE_ENCODER_H */
