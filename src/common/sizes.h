/* Internal: the stream's size announcement (format 1.2, docs/bitstream.md "Format 1.2"):
 * for each hierarchy level, the counts that size what a decoder builds on it, each the
 * largest over every pyramid the stream's decode builds (HIER's hierarchy, the blocks' own
 * hierarchies and transitions, the I-frame and P-frame relaxation rules).
 *
 * The counts are of the format's objects: a level's vertices, triangles and edges, its
 * longest 1-ring, the 1-rings, interp rows and start rows of its odd vertices (common/relax.h,
 * common/sweep.h), the triangles around its non-manifold odd vertices; and the size of the
 * Gauss-Seidel sweep's wave schedule of those rows (common/sweep.h: entry rows of
 * RPL_SWEEP_LANES lanes, groups), which the rows and the vertex order fix. The encoder
 * records them as its closed loop builds the same pyramids the decoder will
 * (rpl_sizes_of_pyramid(), rpl_sizes_fold()); the decoder checks every pyramid it builds
 * against them (rpl_sizes_check()), so a stream cannot make a decoder exceed what it
 * announced, and decode/memory.c bounds the decoder's heap from them before any of it is
 * built (rpl_decoder_memory_estimate()).
 *
 * Byte layout (RPL_SIZES_BYTES(L)): u32 L (the levels, 1 .. RPL_HIER_MAX_LEVELS), then for
 * each level 0 .. L-1 RPL_SIZES_FIELDS (11) u32 in rpl_level_sizes' order, little-endian. Pure
 * functions: thread-safe, no allocation. */
#ifndef RPL_COMMON_SIZES_H
#define RPL_COMMON_SIZES_H

#include <stddef.h>
#include <stdint.h>

#include "common/diag.h"
#include "common/payload_hier.h"

/** One level's counts; the fields from odd_ring on are 0 on the coarsest level (it has no
 * odd vertices). */
typedef struct rpl_level_sizes {
    uint32_t nverts;       /**< the level's vertices (every hierarchy of a stream: the same) */
    uint32_t ntris;        /**< its triangles */
    uint32_t edges;        /**< its edges */
    uint32_t ring_max;     /**< its longest 1-ring (neighbours of one vertex) */
    uint32_t odd_ring;     /**< 1-ring entries of its odd vertices */
    uint32_t rows;         /**< interp row entries of its odd vertices */
    uint32_t start;        /**< start row entries of its odd vertices */
    uint32_t nm_tris;      /**< triangles around its non-manifold odd vertices */
    uint32_t sweep_rows;   /**< entry rows of its sweep schedule */
    uint32_t sweep_groups; /**< groups of its sweep schedule */
    uint32_t sweep_fixed;  /**< the schedule's fixed entries (the interp rows' even entries,
                                summed once per σ: even_first) */
} rpl_level_sizes;

#define RPL_SIZES_FIELDS 11u

/** Bytes of an announcement of L levels. */
#define RPL_SIZES_BYTES(L) (4u + 4u * RPL_SIZES_FIELDS * (uint32_t)(L))

/** An announcement: nlevels 0 means none (a stream before format 1.2, or an encoder that
 * has recorded nothing yet). */
typedef struct rpl_sizes {
    uint32_t nlevels;
    rpl_level_sizes level[RPL_HIER_MAX_LEVELS];
} rpl_sizes;

/** into becomes the field-wise largest of into and s (into with 0 levels takes s's count;
 * the level counts must agree, else RPL_ERR_INVALID_ARG and into is unchanged). */
int rpl_sizes_fold(rpl_sizes *into, const rpl_sizes *s);

/** RPL_OK when every count of got is within announced (the same levels, each level's
 * vertices equal, every other count at most the announced one); else RPL_ERR_FORMAT, dg
 * naming the level, the count, both values and the header byte of the announced field
 * (field_at: the header byte where the announcement starts). */
int rpl_sizes_check(const rpl_sizes *announced, const rpl_sizes *got, uint32_t field_at,
                    rpl_diag *dg);

/** The announcement's bytes: RPL_SIZES_BYTES(s->nlevels) of them into out. */
void rpl_sizes_write(const rpl_sizes *s, uint8_t *out);

/** Parses an announcement of size bytes (the header's field) of a stream of the header's
 * vertices and triangles: RPL_OK, or RPL_ERR_FORMAT with the byte offset from the field's
 * start in *bad and s emptied: a level count outside 1 .. RPL_HIER_MAX_LEVELS or a size
 * that is not its levels' (0), a coarsest level with odd-vertex counts, level 0 without
 * the stream's vertices, a level with none or more than the level below, a level with
 * more triangles than the stream. */
int rpl_sizes_read(rpl_sizes *s, const uint8_t *p, size_t size, uint32_t vertices,
                   uint32_t triangles, uint32_t *bad);

/** The name of field f (0 .. RPL_SIZES_FIELDS - 1), for messages and docs. */
const char *rpl_sizes_field_name(uint32_t f);

#endif
