/* Internal: the decoder's memory model, the one place that knows how many bytes each
 * structure the decoder allocates takes (include/ripple/decoder.h: max_memory,
 * rpl_decoder_memory_estimate()).
 *
 * Every structure's size is bounded from the counts that size it (vertices and triangles
 * of each hierarchy level, the odd vertices, the stream's lag and blocks), each allocation
 * at the size the allocator is asked for (RPL_MEM_ALLOC). The counts a pyramid's
 * structures are sized by (a level's edges, longest ring, odd ring entries, relaxation and
 * start row entries, non-manifold triangles, the sweep schedule's rows, groups and fixed
 * entries) are a format-1.2 stream's announced ones (common/sizes.h: rpl_mem_levels.sized;
 * the decoder checks every pyramid against them); for older streams, which do not announce
 * them, they take their worst case from the triangles: E <= 3 T, ring entries <= 2 E, row
 * entries <= 2 ring entries, a sweep row per row entry. The decoder's peak is then the
 * largest of its phases (reading MESH, reading a hierarchy, building a pyramid, starting a
 * block), each the structures alive then. So the bound holds for any stream, hostile ones
 * included; it is loose where the worst cases are (tests/test_decoder_alloc.c and
 * tests/test_sizes.c measure it against the real peak).
 *
 * The decoder checks max_memory against this model before each phase that allocates from
 * new counts: at the header (the announced hierarchy's whole decode; before format 1.2 a
 * lower bound: the smallest hierarchy the header allows), at MESH's head (its form and
 * texture coordinates), for each level of a hierarchy as it is read, once HIER's hierarchy
 * is known, and at each block that brings its own hierarchy or a transition. Pure functions of their arguments:
 * thread-safe, no allocation. */
#ifndef RPL_DECODE_MEMORY_H
#define RPL_DECODE_MEMORY_H

#include <stdint.h>

#include "common/hierarchy.h"
#include "common/mem.h"
#include "common/payload_hier.h"
#include "common/sizes.h"

/** What an n-byte block costs the decoder's allocation context: n and its header, exactly
 * what the allocator is asked for and max_memory counts (common/mem.h). */
#define RPL_MEM_ALLOC(n) rpl_mem_block(n)

/** What one hierarchy's size is to the model: its levels' vertex and triangle counts, and
 * a bound of the ring entries of each level's odd vertices (what the relaxation rows, start
 * rows, stencils and sweep plans are sized by). For a valid hierarchy, which the decoder's
 * checked pyramid build ensures level by level before it builds a level's operators, every
 * odd vertex is manifold and referenced, so its ring has at most one entry more than it has
 * triangles (rpl_mem_levels_of() sums that). */
typedef struct rpl_mem_levels {
    uint32_t nlevels; /**< 1 .. RPL_HIER_MAX_LEVELS */
    uint32_t nverts[RPL_HIER_MAX_LEVELS];
    uint32_t ntris[RPL_HIER_MAX_LEVELS]; /**< exact, or a bound */
    uint64_t rodd[RPL_HIER_MAX_LEVELS];  /**< ring entries of the odd vertices, a bound (0 in
                                              a lower bound) */
    /** 1: sz holds the stream's size announcement (common/sizes.h), which every pyramid
     * the decoder builds is checked against: the pyramids' counts are those; 0: they take
     * their worst cases from the counts above. */
    int sized;
    rpl_level_sizes sz[RPL_HIER_MAX_LEVELS];
} rpl_mem_levels;

/** l becomes the hierarchy a size announcement describes (s->nlevels >= 1; the counts as
 * rpl_sizes_read() accepts them): its counts, sized. */
void rpl_mem_levels_announced(rpl_mem_levels *l, const rpl_sizes *s);

/** l (a hierarchy's real sizes, rpl_mem_levels_of()) takes s's pyramid counts (a stream's
 * announcement of as many levels, which its pyramids are checked against); s NULL or
 * without levels: unchanged. */
void rpl_mem_levels_promise(rpl_mem_levels *l, const rpl_sizes *s);

/** l becomes h's sizes: its counts, and for each level the triangles' corners at odd
 * vertices plus the odd vertices (the ring entries of the odd vertices of a valid level,
 * at most). O(triangles), no allocation; h structurally valid (as every hierarchy built by
 * rpl_hierarchy_push_level() is). */
void rpl_mem_levels_of(rpl_mem_levels *l, const rpl_hierarchy *h);

/** What the stream and the decoder's settings fix. */
typedef struct rpl_mem_stream {
    uint32_t vertices, triangles; /**< the header's */
    uint32_t blocks;              /**< the coder block's */
    uint32_t lag;                 /**< the long-term lag (0 .. RPL_COEF_MAX_LAG) */
    uint32_t header_size;         /**< the container's header buffer */
    uint32_t chunk_buffer;        /**< the container's input buffer: the stream's largest
                                       chunk, at most max_chunk_size */
    uint32_t uvs;                 /**< MESH's texture coordinates (0 before it is read: a
                                       lower bound) */
    uint64_t hier_form;           /**< the form of the HIER payloads read: RPL_MEM_HIER_ANY
                                       (not known: the worse of both), RPL_MEM_HIER_CODED,
                                       or the bytes of the zstd stream context the zstd
                                       form's frame needs (rpl_mem_hier_form()) */
    uint32_t window;              /**< v4: the window W (0 .. RPL_WIN_MAX; 0: none) */
    int lookahead;                /**< windows read ahead (a format-1.1 header: the largest
                                       chunk known): a second window buffer and a copy of
                                       a chunk (decoder.c) */
    uint32_t mesh_form;           /**< MESH's payload form: RPL_MEM_MESH_* */
    uint32_t version;             /**< the coder version (v6 windows: band 0's virtual
                                       neighbour lists) */
    uint32_t shape_levels;        /**< v8: the levels whose steps are shaped (the coder
                                       block's shape_levels when shape_alpha4 > 0, else 0):
                                       a double per odd vertex of each (common/shape.h) */
} rpl_mem_stream;

/** rpl_mem_stream.mesh_form: not known (a zeroed struct: the worse of both forms), the
 * zstd form, the coded form, or not known in a lower bound (the smaller of both: the
 * decoder's checks before MESH). */
#define RPL_MEM_MESH_ANY 0u
#define RPL_MEM_MESH_ZSTD 1u
#define RPL_MEM_MESH_CODED 2u
#define RPL_MEM_MESH_LEAST 3u

/** rpl_mem_stream.hier_form: not known (a zeroed struct: the worse of both forms, with the
 * largest zstd window), the coded form (no zstd), or not known in a lower bound (the
 * smaller of both, without zstd's window: the decoder's checks before HIER); any other
 * value is a zstd stream context's bytes (more than these). */
#define RPL_MEM_HIER_ANY 0u
#define RPL_MEM_HIER_CODED 1u
#define RPL_MEM_HIER_LEAST 2u

/** The hier_form of a HIER payload (HIER's, or a block's own hierarchy) from its first
 * bytes: the coded form, or the zstd stream context its zstd frame's header asks for (its
 * window; libzstd's ZSTD_estimateDStreamSize_fromFrame()); RPL_MEM_HIER_ANY when the
 * bytes do not say (too few, or not a valid frame header: the reader will refuse it). */
uint64_t rpl_mem_hier_form(const uint8_t *payload, size_t size);

/** The decoder's struct (decoder.c checks it fits). */
#define RPL_MEM_DECODER_STRUCT 20480u

/** The decoder itself with its container reader's buffers for stream s (NULL: before any
 * stream, the decoder's struct alone). */
uint64_t rpl_mem_decoder(const rpl_mem_stream *s);

/** The peak of a decode whose HIER hierarchy has the sizes h, up to the end of the stream
 * for blocks on that hierarchy. With blk non-NULL, blocks with their own hierarchy or a
 * transition included, each such hierarchy having blk's sizes (the level sizes are h's;
 * the triangles exact, or a bound). h with one level and the header's counts gives a lower
 * bound of any stream's peak: what the header check uses. */
uint64_t rpl_mem_peak(const rpl_mem_stream *s, const rpl_mem_levels *h, const rpl_mem_levels *blk);

/** The peak while a seamless block's transition is decoded from hierarchy `from` (NULL:
 * HIER's, h) into one of sizes `to` (its triangles a bound: rpl_mem_levels_tris_bound()). */
uint64_t rpl_mem_transition(const rpl_mem_stream *s, const rpl_mem_levels *h,
                            const rpl_mem_levels *from, const rpl_mem_levels *to);

/** b becomes h with every level's triangle count T0 (a level's triangles are among level
 * 0's): the bound of a hierarchy with h's level sizes not read yet. */
void rpl_mem_levels_tris_bound(rpl_mem_levels *b, const rpl_mem_levels *h, uint32_t T0);

/** The peak while a hierarchy is read level by level: r holds the levels read so far and
 * the next one, whose triangle count is bounded by its predecessor's; the rest as
 * rpl_mem_peak() with h = whole, the announced hierarchy (format 1.2: the levels are
 * checked against it as they are read), or without one with h = r (a lower bound of what
 * follows). own: a block's own hierarchy being read (HIER's hierarchy h alive too); else
 * HIER's. */
uint64_t rpl_mem_reading(const rpl_mem_stream *s, const rpl_mem_levels *r, int own,
                         const rpl_mem_levels *h, const rpl_mem_levels *whole);

/** The sizes of the hierarchy rpl_decoder_memory_estimate() assumes for a stream of V
 * vertices and T triangles: each level at most half its predecessor's vertices and
 * triangles (ripple's encoder removes 3/4), down to one vertex or RPL_HIER_MAX_LEVELS; the
 * odd vertices' ring entries at most every corner of the level plus one per odd vertex. */
void rpl_mem_levels_halving(rpl_mem_levels *l, uint32_t vertices, uint32_t triangles);

#endif
