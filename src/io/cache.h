/* Internal: point caches (PC2, MDD): positions only, a fixed header and then one block of
 * 12 * npoints bytes per frame. The header parsers and the frame decoder work on memory, so
 * the fuzz targets need no file and no connectivity; the reader feeds them from a FILE.
 *
 * Validation order: size of the fixed header, magic / version, counts > 0, counts against
 * the limits, then the exact file size the counts imply (with overflow-safe arithmetic).
 * Nothing is allocated from a count before all of that passed. */
#ifndef RPL_IO_CACHE_H
#define RPL_IO_CACHE_H

#include <stddef.h>
#include <stdint.h>

#include "common/bytes.h" /* rpl_load_le32 / be32, rpl_store_le32 / be32 */

#include <ripple/io.h>

#define RPL_PC2_HEADER_BYTES 32
#define RPL_MDD_HEADER_BYTES 8
/** Enough leading bytes for the fixed header of either format. */
#define RPL_CACHE_HEAD_BYTES 32

/** The layout of a validated cache file. */
typedef struct rpl_cache {
    rpl_format format;     /**< RPL_FORMAT_PC2 or RPL_FORMAT_MDD */
    uint32_t npoints;
    uint32_t nframes;      /**< frames delivered (an MDD rest frame is not counted) */
    uint32_t rest_frame;   /**< MDD: 1 when a rest frame precedes the frames */
    uint64_t file_size;
    uint64_t data_offset;  /**< byte offset of the first delivered frame */
    uint64_t frame_bytes;  /**< 12 * npoints */
    uint64_t times_offset; /**< MDD: byte offset of the nframes big-endian float32 times */
    double start_time;     /**< PC2: start frame; MDD: first time (0 until times are read) */
    double frame_rate;     /**< PC2: 0 (unknown); MDD: from the times, 0 if they do not say */
    float pc2_sample_rate; /**< PC2: the header's sampleRate field (frames per sample) */
} rpl_cache;

/** Validates the header of a PC2 (head = the first min(32, file_size) bytes, n of them) of
 * a file of file_size bytes, and fills c. lim must be resolved (no zero fields).
 * Errors: RPL_ERR_EMPTY, RPL_ERR_TRUNCATED, RPL_ERR_FORMAT, RPL_ERR_LIMIT. */
int rpl_pc2_parse_head(rpl_cache *c, const uint8_t *head, size_t n, uint64_t file_size,
                       const char *name, const rpl_limits *lim, rpl_diag *diag);

/** The same for MDD (head = the first min(8, file_size) bytes or more). c->start_time and
 * c->frame_rate stay 0 until rpl_mdd_parse_times(). */
int rpl_mdd_parse_head(rpl_cache *c, const uint8_t *head, size_t n, uint64_t file_size,
                       const char *name, const rpl_limits *lim, rpl_diag *diag);

/** Sets c->start_time (first time) and c->frame_rate from the MDD time table (4 * nframes
 * bytes at c->times_offset): (nframes - 1) / (last - first) when nframes > 1 and the times
 * are finite and strictly increasing, else 0; a rate within 1e-4 (relative) of a multiple
 * of 0.001 is snapped to it, since float32 times in seconds cannot hold 1/25 exactly.
 * Never fails: times carry no geometry. */
void rpl_mdd_parse_times(rpl_cache *c, const uint8_t *times);

/** Dispatches to the PC2 or MDD header parser. */
int rpl_cache_parse_head(rpl_cache *c, rpl_format format, const uint8_t *head, size_t n,
                         uint64_t file_size, const char *name, const rpl_limits *lim,
                         rpl_diag *diag);

/** Decodes delivered frame `frame` from its c->frame_bytes raw bytes at src into xyz
 * (3 * npoints floats); src may be the same memory as xyz (decoding in place). Rejects
 * NaN / Inf with RPL_ERR_NONFINITE naming the byte offset, frame and vertex. */
int rpl_cache_decode_frame(const rpl_cache *c, const uint8_t *src, float *xyz, uint32_t frame,
                           const char *name, rpl_diag *diag);

/** Encodes 3 * npoints floats into the cache's byte order (dst may be xyz's memory). */
void rpl_cache_encode_frame(rpl_format format, const float *xyz, uint32_t npoints,
                            uint8_t *dst);

/** The header bytes of a cache about to be written: PC2 writes 32 bytes into out (start frame
 * = start_time, sample rate 1); MDD writes 8 bytes (the times follow, see
 * rpl_mdd_time()). Returns the bytes written. */
size_t rpl_cache_write_head(rpl_format format, uint32_t npoints, uint32_t nframes,
                            double start_time, uint8_t *out);

/** The time an MDD writer stores for frame f: start_time + f / frame_rate (frame_rate 0 means
 * one frame per unit). */
float rpl_mdd_time(double start_time, double frame_rate, uint32_t f);

#endif
