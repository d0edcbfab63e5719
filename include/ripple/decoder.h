/* ripple: the streaming .rpl decoder (codec v2 and v1, docs/bitstream.md).
 *
 * Push-style: the caller owns the input and pushes it in pieces of any size (the result does
 * not depend on how the stream is split); the decoder writes each frame into a buffer the
 * caller provides. A complete loop:
 *
 * @code
 *   rpl_decoder_params p;
 *   rpl_decoder_default_params(&p);
 *   rpl_decoder *d = NULL;
 *   if (rpl_decoder_create(&d, &p) < 0) return -1;
 *   uint8_t buf[65536];
 *   rpl_in_buffer in = {buf, 0, 0};
 *   float *xyz = NULL;      // f: a FILE * open on the .rpl stream
 *   size_t cap = 0;
 *   int st;
 *   for (;;) {
 *       rpl_decoder_info info;                          // allocate once the sizes are known
 *       if (!xyz && rpl_decoder_get_info(d, &info) == RPL_OK) {
 *           cap = sizeof(float) * 3 * (size_t)info.vertices;
 *           xyz = malloc(cap);
 *           if (!xyz) break;
 *       }
 *       st = rpl_decoder_decode_frame(d, xyz, 3 * sizeof(float), cap);
 *       if (st == RPL_OK) { use(xyz); continue; }        // one frame delivered
 *       if (st != RPL_NEED_INPUT) break;                // RPL_END or an error
 *       if (in.pos == in.size) {                        // window used up: read more
 *           in.size = fread(buf, 1, sizeof buf, f);
 *           in.pos = 0;
 *           if (in.size == 0) { st = rpl_decoder_finish(d); if (st == RPL_OK) st = RPL_END; break; }
 *       }
 *       st = rpl_decoder_push(d, &in);
 *       if (st < 0) break;
 *   }
 *   // st == RPL_END: every frame was decoded; st < 0: rpl_strerror(st) at byte
 *   // rpl_decoder_error_offset(d)
 *   free(xyz);
 *   rpl_decoder_destroy(&d);
 * @endcode
 *
 * Memory: every byte the decoder allocates comes from the params' allocator (rpl_allocator,
 * common.h; default the C heap) and goes back to it by rpl_decoder_destroy(); the decoder
 * counts what it holds (rpl_decoder_get_memory()). rpl_decoder_create() allocates the
 * decoder's struct (about 19 KB) and nothing else. The header allocates the container's
 * two buffers, once: the header's own bytes, and the input buffer a chunk that arrives
 * split across pushes is assembled in, of the stream's largest chunk (a header of format
 * 1.1 or later announces it; 1.0 streams get max_chunk_size). The stream's structures
 * (connectivity, hierarchy, pyramids, coefficient state: linear in the vertex count,
 * independent of the number of frames) are allocated when the MESH, HIER and INDX chunks arrive, and the
 * block's weights when the stream's first I-frame has been decoded. After that nothing is
 * allocated but by blocks that change the hierarchy (a transition, or a block's own
 * hierarchy: it and its pyramid): no P-frame allocates, nor does a block start on the
 * stream's hierarchy in codec v3 (v1 / v2 streams rebuild the block's weights from each
 * block's I-frame: that frees the previous block's pyramid and allocates it again;
 * tests/test_decoder_alloc.c counts).
 *
 * max_memory (RPL_DEFAULT_MAX_MEMORY, 1 GiB, by default) caps what the decoder holds, two
 * ways. Exactly: an allocation that would take the count past it is refused
 * (RPL_ERR_LIMIT). And early: the decoder bounds the heap each of its phases needs from the
 * counts that size it and checks the bound before the phase allocates: at the header (the
 * whole decode of the sizes a format-1.2 header announces, or for older streams the least
 * any hierarchy of its counts needs: a stream of 2.5 KB announcing 16.7 M vertices is
 * refused there, before anything is allocated for it), as each level of a hierarchy is
 * read, once HIER's hierarchy is known, and at each block that brings its own hierarchy or
 * a transition. The bound takes worst cases where the decoder cannot know better (older
 * streams' pyramids), so a stream whose real peak is below max_memory may still be refused
 * by it; the error message gives the bound. rpl_decoder_memory_estimate() gives the bound for a stream from its
 * header, before any decoder exists.
 *
 * Seeking: the INDX chunk, near the start of the stream, lists the blocks; after
 * rpl_decoder_get_info() succeeds, rpl_decoder_seek() repositions the decoder on the block
 * holding a frame and says which byte of the stream to push next.
 *
 * Load time: the pushes that read a stream's first frame build all its structures and decode
 * the frame; in a stream coded in windows the frame after it also needs its window's
 * coefficients. rpl_decoder_prepare(), called once the stream's start has been pushed (off the
 * render thread if need be), does that work then, so that the first frames read cost what
 * the others do.
 *
 * Errors are sticky: after a negative return every later call returns the same code until
 * rpl_decoder_reset() or the decoder is destroyed. rpl_decoder_error_offset() gives the stream byte at fault.
 *
 * Threads: a decoder is used by one thread at a time; different decoders are independent.
 */
#ifndef RIPPLE_DECODER_H
#define RIPPLE_DECODER_H

#include <stddef.h>
#include <stdint.h>

#include "common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** The default max_memory: 1 GiB. Why: a default must let the meshes engines play decode
 * (a 470,000-vertex grid has a 242 MB peak and a bound of 647 MB, within it: about 800,000
 * vertices fit) and must not let a few KB of unchecked input make a process allocate GBs
 * (a 2.5 KB stream can announce 16.7 M vertices, 7.9 GB by the bound). Larger meshes need
 * max_memory raised (or 0) on purpose. */
#define RPL_DEFAULT_MAX_MEMORY ((uint64_t)1 << 30)

/** The layout of rpl_decoder_params this header describes: "RD" and its revision (the low 16
 * bits). rpl_decoder_default_params() stamps it into the struct; see the rule below. */
#define RPL_DECODER_PARAMS_LAYOUT 0x52440001u

/** Decoder settings: caps applied to untrusted input, and where memory comes from. Always
 * start from rpl_decoder_default_params(), then change what you need: the rule that lets the
 * struct grow without breaking the ABI (as dav1d's Dav1dSettings, whose reserved bytes take
 * new fields). New fields are added in `reserved`, each addition a new revision of
 * RPL_DECODER_PARAMS_LAYOUT, so the struct's size never changes; rpl_decoder_default_params()
 * (a macro) passes the layout of the header the caller was compiled with, and the library
 * fills every field it knows with its default, the new fields an older program does not know
 * included. rpl_decoder_create() then refuses (RPL_ERR_INVALID_ARG) a struct whose stamp is
 * not a layout stamp (not made by rpl_decoder_default_params(): zeroed, or on the stack
 * unset), of a newer revision than the library knows (a program built against newer
 * headers), or whose reserved space is not zero; rpl_decoder_params_check() says why. */
typedef struct rpl_decoder_params {
    uint32_t layout;         /**< set by rpl_decoder_default_params():
                                  RPL_DECODER_PARAMS_LAYOUT of the caller's header; never
                                  set by hand (copying a struct the defaults filled is fine) */
    uint32_t max_vertices;   /**< default RPL_DEFAULT_MAX_VERTICES */
    uint32_t max_triangles;  /**< default RPL_DEFAULT_MAX_TRIANGLES */
    uint32_t max_frames;     /**< default RPL_DEFAULT_MAX_FRAMES */
    uint32_t max_chunk_size; /**< largest chunk payload accepted (default 16 MiB), and the
                                  input buffer of a format-1.0 stream, which does not say
                                  its largest chunk (Memory above) */
    uint64_t max_memory;     /**< the most the decoder may hold from its allocator at once
                                  (its own struct included; every block counts the size
                                  asked of the allocator), default RPL_DEFAULT_MAX_MEMORY;
                                  0: no cap. A stream that would need more (see Memory
                                  above) is RPL_ERR_LIMIT; a value below the decoder's
                                  struct (rpl_decoder_memory_floor()) is
                                  RPL_ERR_INVALID_ARG at rpl_decoder_create() */
    uint32_t level;          /**< the pyramid level frames are decoded at (level of detail):
                                  0 (default) the input mesh; k > 0 level k's vertices and
                                  triangles (rpl_decoder_get_level()); a level beyond the
                                  stream's coarsest gives its coarsest.
                                  rpl_decoder_set_level() changes it on any frame */
    rpl_allocator allocator; /**< every allocation of the decoder (common.h); zeroed (the
                                  default): the C heap. Must stay valid until
                                  rpl_decoder_destroy() */
    uint64_t reserved[8];    /**< room for the fields later revisions add (the rule above):
                                  zero, as the defaults leave it */
} rpl_decoder_params;

/** An upper bound of what a decoder with params p (NULL: defaults) will hold at once to decode
 * the stream whose first `size` bytes are at `head`: the decoder's struct, the container's
 * buffers and the stream's structures, whatever the frames and the level of detail, blocks
 * with their own hierarchy or a transition included. head must hold the header (about 330
 * bytes for a 4-level hierarchy). A format-1.2 header announces the counts of every level
 * of every hierarchy and pyramid the decode builds (docs/bitstream.md "Format 1.2"), and
 * the decoder refuses a stream whose hierarchies or pyramids exceed them (RPL_ERR_FORMAT):
 * the bound is then that of the announced sizes, for any stream, hostile ones included
 * (within 1.2x of the measured peak on the shared sequences: docs/results.md). Older
 * streams get the bound of a hierarchy whose levels have at most half the vertices and
 * the triangles of the level below (ripple's encoder removes about three quarters), with
 * the worst cases of what such a hierarchy's pyramids can hold (2 to 4x the peak). The
 * chunks after the header, as far as head goes, tighten it: up to the MESH chunk's head its
 * form and texture coordinates are counted (without it, the worse form and none), up to the
 * HIER chunk's first bytes its form is known (without them, the worse of both forms, with
 * zstd's largest window: about 9 MB more). The chunks are not verified (the decoder does
 * that). With max_memory at least this, the stream is never refused for memory; and for a
 * format-1.2 stream the decoder never holds more than this (from MESH's head on it caps its
 * allocations there: a stream that lies is refused, RPL_ERR_FORMAT, or RPL_ERR_LIMIT when
 * max_memory is lower), so an engine can reserve it before it creates the decoder. tests/test_sizes.c and
 * tests/test_decoder_alloc.c check it bounds the measured peak.
 * @return the bound in bytes; 0 when head does not start with a complete header of a
 *         stream p's decoder would read (bad magic or checksum, an unsupported version,
 *         counts over p's limits), or when rpl_decoder_create() would refuse p
 *         (rpl_decoder_params_check()). Does not allocate. Thread-safe. */
RPL_API uint64_t rpl_decoder_memory_estimate(const rpl_decoder_params *p, const void *head,
                                             size_t size);

/** The least max_memory rpl_decoder_create() accepts with p's other settings (NULL:
 * defaults): what the decoder needs before any stream, its own struct (about 20 KB; the
 * container's buffers come with the stream's header, Memory above). A program that takes a
 * memory cap from its user can refuse a smaller one up front. Does not allocate.
 * Thread-safe. */
RPL_API uint64_t rpl_decoder_memory_floor(const rpl_decoder_params *p);

/** Fills p with the defaults for a caller whose header has layout `layout`
 * (RPL_DECODER_PARAMS_LAYOUT): call it through rpl_decoder_default_params(). A layout the
 * library cannot fill (another struct's stamp, a newer revision) gets only p->layout set, so
 * that rpl_decoder_create() refuses it. NULL is ignored. Thread-safe. */
RPL_API void rpl_decoder_params_init(rpl_decoder_params *p, uint32_t layout);

/** Fills p with the defaults: the way every rpl_decoder_params starts. */
#define rpl_decoder_default_params(p) rpl_decoder_params_init((p), RPL_DECODER_PARAMS_LAYOUT)

/** Checks p as rpl_decoder_create() does: the layout stamp and reserved space (the rule
 * above), the limits (none zero), max_chunk_size (at least 64), max_memory (0 or at least
 * rpl_decoder_memory_floor()), the allocator (both functions or neither).
 * @return RPL_OK or RPL_ERR_INVALID_ARG (p NULL too) with diag (may be NULL) saying which
 *         field and why. Does not allocate. Thread-safe. */
RPL_API int rpl_decoder_params_check(const rpl_decoder_params *p, rpl_diag *diag);

/** The caller's input window (as zstd's ZSTD_inBuffer): the decoder consumes
 * src[pos..size) and advances pos. The bytes are only read during rpl_decoder_push(). */
typedef struct rpl_in_buffer {
    const void *src;
    size_t size;
    size_t pos;
} rpl_in_buffer;

/** What the stream holds, once its MESH, HIER and INDX chunks have been read. */
typedef struct rpl_decoder_info {
    uint32_t vertices;     /**< per frame */
    uint32_t triangles;
    uint32_t frames;       /**< frames the stream announces (and holds, when complete) */
    uint32_t rate_num, rate_den; /**< frames per second as a fraction; 0/0 = unknown */
    double frame_rate;     /**< rate_num / rate_den, 0 when unknown */
    uint32_t levels;       /**< pyramid levels of the hierarchy (M_0 included) */
    double rel_step;       /**< the encoder's relative quantisation step */
    const uint32_t *tris;  /**< 3 * triangles vertex indices; owned by the decoder, valid
                                until rpl_decoder_destroy() */
    uint32_t blocks;       /**< blocks = random-access points (keyframes) */
    uint32_t keyframe_interval; /**< the encoder's block length; 0: one block */
    /* The arrays below are owned by the decoder, valid until rpl_decoder_destroy(). */
    uint32_t nuvs;         /**< texture coordinates (0: the stream has none) */
    const float *uvs;      /**< 2 * nuvs (u, v) pairs, exactly the input's, or NULL */
    uint8_t uv_decimals;   /**< > 0: they are decimals with this many digits after the
                                point (print them so to get the input's text back) */
    const uint32_t *tri_uvs; /**< 3 * triangles indices into uvs, parallel to tris, or NULL */
    uint8_t renumbered;    /**< 1: the vertex order (of frames and tris) is the encoder's */
    uint8_t triangles_reordered; /**< 1: the triangle order and corner rotation are the
                                      encoder's (the winding is the input's) */
    const uint32_t *vertex_ids; /**< renumbered streams that carry it: the input id of each
                                     output vertex (vertices entries); else NULL */
    uint32_t faces;        /**< the input's faces before triangulation (= triangles when
                                the stream does not say) */
    uint32_t fanned;       /**< of those, polygons fan-triangulated into several triangles */
    const uint8_t *poly_start; /**< triangles entries, 1 where an input face starts (its
                                    other triangles follow it as a fan), or NULL */
} rpl_decoder_info;

/** The fewest bytes a frame takes in a stream: each frame is a chunk of its own, and a
 * chunk's framing alone (tag, length, checksum) is 12 bytes (docs/bitstream.md). A stream of
 * n bytes therefore holds at most n / RPL_FRAME_MIN_BYTES frames: a reader that knows the
 * stream's size can refuse a frame count no such stream holds (rpl_decoder_info.frames)
 * before it sizes anything by that count. */
#define RPL_FRAME_MIN_BYTES 12

typedef struct rpl_decoder rpl_decoder;

/** Creates a decoder (params NULL: defaults) in *out (NULL on failure).
 * @return RPL_OK, RPL_ERR_INVALID_ARG (out NULL, params not made by
 *         rpl_decoder_default_params() or of a newer layout, a zero limit, max_chunk_size
 *         below 64, max_memory below the decoder's struct, an allocator with one function
 *         NULL: rpl_decoder_params_check() says which), RPL_ERR_NOMEM. Allocates its struct
 *         only (Memory above). Thread-safe. */
RPL_API int rpl_decoder_create(rpl_decoder **out, const rpl_decoder_params *params);

/** Frees the decoder and everything it owns and sets *d to NULL; NULL and *d == NULL are
 * ignored. */
RPL_API void rpl_decoder_destroy(rpl_decoder **d);

/** Consumes input from in (in->pos advances) until a frame has been decoded and is waiting
 * for rpl_decoder_decode_frame(), the stream's END has been read, or in is used up. While a
 * frame is waiting nothing is consumed, but in a stream coded in windows (codec v4: a
 * block's P-frames in chunks of up to `latency` frames, whose every coefficient must be
 * decoded before the window's first frame can be): while the frames of a window wait, the
 * push reads the block's next window chunk (at most one, copied: in may change after the
 * call), and each frame handed out then decodes a share of it, so that no frame pays for a
 * whole window. An engine that wants even frame times therefore pushes whatever input it
 * has before reading each frame, not only when the decoder asks (RPL_NEED_INPUT); a push
 * with nothing to do returns at once. When every chunk of a block has been read, the push
 * goes on into the next block if it is a random-access block on the stream's hierarchy
 * (the keyframe interval's): it reads and holds its BLCK and I-frame (copied) and reads its
 * first window, which the last frames of the block before it decode a share each, so that
 * a block start pays for its I-frame only. (A block's first window after a block with its
 * own hierarchy or before a seamless one, and one whose chunk arrives after the frames
 * before it are out, is decoded when its chunk is read; a format-1.0 stream, whose header
 * does not size its chunks, is never read ahead.) An error in what is
 * read ahead is reported once the frames before it have been handed out, as it would be
 * without the lookahead: the same code, byte and message whatever the input's pieces.
 * @return RPL_OK: a frame is waiting, or the stream is complete; RPL_NEED_INPUT: in is used
 *         up, push more; a negative code (sticky): RPL_ERR_FORMAT (malformed: bad CRC,
 *         chunk order, a payload, an invalid hierarchy, or bytes after END, whenever
 *         they are pushed), RPL_ERR_LIMIT (a count over the limits, or a stream that would
 *         need more than max_memory), RPL_ERR_UNSUPPORTED (a newer format or coder
 *         version), RPL_ERR_TRUNCATED (a frame's range-coder data is too short),
 *         RPL_ERR_NOMEM; RPL_ERR_INVALID_ARG (NULL arguments, pos > size: returned, not
 *         sticky). docs/bitstream.md ("What the decoder checks") lists every check, its
 *         code and the byte it names.
 * Allocates only as described in Memory above. */
RPL_API int rpl_decoder_push(rpl_decoder *d, rpl_in_buffer *in);

/** Fills info once the stream's MESH, HIER and INDX chunks have been read.
 * @return RPL_OK; RPL_NEED_INPUT (not yet: push more); the sticky error; RPL_ERR_INVALID_ARG.
 * Does not allocate. */
RPL_API int rpl_decoder_get_info(const rpl_decoder *d, rpl_decoder_info *info);

/** Hands out the waiting frame (at level 0, or at the decoder's level: see
 * rpl_decoder_read_frame()): vertex v's x, y, z as three floats at
 * (char *)dst + v * stride_bytes. The output is written sequentially and never read back.
 * @param stride_bytes at least 3 * sizeof(float), a multiple of sizeof(float)
 * @param capacity_bytes bytes available at dst: at least stride_bytes * (vertices - 1) +
 *                       3 * sizeof(float)
 * @return RPL_OK (a frame was written, in stream order); RPL_NEED_INPUT (no frame waiting:
 *         push more); RPL_END (every frame has been delivered and END was read); the sticky
 *         error; RPL_ERR_INVALID_ARG (dst NULL, a bad stride or a capacity too small: the
 *         frame stays waiting, not sticky).
 * Does not allocate. */
RPL_API int rpl_decoder_decode_frame(rpl_decoder *d, float *dst, size_t stride_bytes,
                                     size_t capacity_bytes);

/** Where a decoded frame goes (rpl_decoder_read_frame()). */
typedef struct rpl_frame_out {
    float *xyz;             /**< vertex v's x, y, z at (char *)xyz + v * xyz_stride */
    size_t xyz_stride;      /**< >= 3 * sizeof(float), a multiple of sizeof(float) */
    size_t xyz_capacity;    /**< bytes at xyz: >= xyz_stride * (vertices - 1) + 12 */
    float *normals;         /**< NULL: not wanted; else unit area-weighted vertex normals
                                 of the decoded positions ((0,0,0) where degenerate), laid
                                 out as xyz */
    size_t normal_stride;
    size_t normal_capacity;
    uint32_t frame;         /**< out: the index of the frame written */
    uint32_t level;         /**< out: the pyramid level it was decoded at */
    uint32_t vertices;      /**< out: the vertices written (the level's vertex count) */
} rpl_frame_out;

/** rpl_decoder_decode_frame() with optional vertex normals, the frame's index and level.
 * A frame decoded at level k > 0 (rpl_decoder_set_level()) holds level k's vertices in its
 * own order (rpl_level_info.vids gives their input ids), and its normals are those of
 * level k's triangles; the capacities are checked against that vertex count. Same returns;
 * RPL_ERR_INVALID_ARG also for a bad normals layout. The normals are computed in double from
 * the float positions, in a fixed order (identical on every build). Does not allocate. */
RPL_API int rpl_decoder_read_frame(rpl_decoder *d, rpl_frame_out *out);

/** Does now the work the next frame and the one after it would otherwise pay for as they
 * are read, so that both cost what a normal frame does: for an engine that wants no hitch
 * on the first frame, called at load time (or after rpl_decoder_seek()), off the render
 * thread if it likes. A stream's first frame needs its header, MESH, HIER, INDX, BLCK and
 * I-frame chunks: the pushes that read them build the stream's structures (connectivity,
 * hierarchy, pyramids), decode the I-frame and build the block's pyramid from it, all
 * before that frame waits; in a stream coded in windows the second frame then needs the
 * block's first window chunk, whose coefficients are decoded whole as the first frame is
 * handed out (there are no frames before it to share them). prepare uses only the bytes
 * pushed so far (it reads no input): once a frame waits and the chunk of the window after
 * it has been pushed, it decodes that window (and, when no frame waits, what a push does
 * first: a block start read ahead, the rest of a window decoded ahead), and the frames
 * read after it are normal frames. A push that has bytes to spare reads the window chunk
 * while the frame waits, so the load-time loop is: push, prepare, and push again while
 * prepare says RPL_NEED_INPUT. Decoded positions, state hashes and errors are the same as
 * without it; it allocates nothing. Threads: call it from any thread, but nothing else on
 * the same decoder may run meanwhile (as for every call); other decoders are independent.
 * @return RPL_OK: prepared (a frame waits and the next one's coefficients are decoded, or
 *         the stream's next frame needs nothing more: a stream not coded in windows, a
 *         block's last frame, a format-1.0 stream that reads no window ahead, or every
 *         frame read); RPL_NEED_INPUT: the bytes are not there yet, push more: no frame
 *         waits yet (the stream's chunks through its first I-frame, or after a seek the
 *         block's through the target frame, are not all pushed), or one waits and its
 *         block's next window chunk has not been pushed; the sticky error, or one raised as
 *         a push would raise it (the same code, byte and message): an error found in the
 *         window it decodes is, as without prepare, reported after the frames before it
 *         have been handed out; RPL_ERR_INVALID_ARG (d NULL). */
RPL_API int rpl_decoder_prepare(rpl_decoder *d);

/** A pyramid level's mesh: the vertices of level k are a subset of the input's (subset
 * placement), so a level-k frame is those vertices' positions, bit for bit the positions the
 * full decode gives them. */
typedef struct rpl_level_info {
    uint32_t level;
    uint32_t vertices;       /**< the level's vertex count */
    const uint32_t *vids;    /**< vertices entries: the stream's vertex id of each,
                                  increasing (the input's, unless the stream is renumbered:
                                  then rpl_decoder_info.vertex_ids maps them); NULL at level 0
                                  (the identity) */
    uint32_t triangles;
    const uint32_t *tris;    /**< 3 * triangles indices into the level's vertices (level 0:
                                  the input's triangles, rpl_decoder_info.tris) */
    uint32_t generation;     /**< changes whenever a block changes the hierarchy (streams
                                  with a time-varying hierarchy): the level's vertices and
                                  triangles are then new, and an engine rebuilds its buffers */
} rpl_level_info;

/** The mesh of level `level` for the frame waiting (or, before any frame, the stream's
 * first block): vids and tris point into the decoder, valid until the next
 * rpl_decoder_push(), rpl_decoder_seek(), rpl_decoder_reset() or destroy (a BLCK chunk may
 * change the hierarchy: compare generation).
 * @return RPL_OK; RPL_NEED_INPUT (the stream's HIER and INDX chunks not read yet);
 *         RPL_ERR_RANGE (level >= info.levels); the sticky error; RPL_ERR_INVALID_ARG.
 * Does not allocate. */
RPL_API int rpl_decoder_get_level(const rpl_decoder *d, uint32_t level, rpl_level_info *li);

/** Sets the level of detail of the frames decoded from now on (those a later push decodes;
 * a frame already waiting keeps its level): 0 the input mesh, k level k (a level beyond the
 * stream's coarsest gives its coarsest). Cheap and possible on any frame: the decoder keeps
 * its temporal state exact whatever the level (it decodes every coefficient) and skips the
 * synthesis below the level, except where the state needs the full frame (a block's
 * I-frame, the frame before a seamless block), so the cost falls with the level.
 * @return RPL_OK; the sticky error; RPL_ERR_INVALID_ARG (d NULL). */
RPL_API int rpl_decoder_set_level(rpl_decoder *d, uint32_t level);

/** Seeks to frame `frame`: the decoder drops any waiting frame and partial input and
 * expects the stream from byte *offset on (the start of the block that holds the frame);
 * the caller repositions its input there and pushes as before. The frames of the block
 * before `frame` are decoded but not handed out (nor synthesised: their coefficients carry
 * the state), so the next frame delivered is `frame`. A codec v3 stream's blocks take their
 * weights from the stream's first frame: until that frame has been decoded, a seek starts at
 * the first block; afterwards it starts at the frame's block.
 * Needs the INDX chunk (rpl_decoder_get_info() returns RPL_OK).
 * @return RPL_OK; RPL_NEED_INPUT (the index has not been read yet); RPL_ERR_RANGE (frame
 *         >= frames); the sticky error; RPL_ERR_INVALID_ARG (NULL). The non-sticky errors
 *         leave the decoder as it was. Does not allocate. */
RPL_API int rpl_decoder_seek(rpl_decoder *d, uint32_t frame, uint64_t *offset);

/** The state hash of the last frame decoded (the one waiting, or the last one handed out or
 * skipped after a seek), as opus's final range: *coef_hash over its quantised coefficients
 * and *frame_hash over its reconstructed positions (the bits of the floats
 * rpl_decoder_read_frame() hands out). The encoder reports the same two values for every
 * frame (rpl_encoder_params.state_hashes), so comparing them finds where a decoder drifts
 * from the encoder. Either pointer may be NULL.
 * @return RPL_OK; RPL_NEED_INPUT (no frame decoded yet); the sticky error;
 *         RPL_ERR_INVALID_ARG (d NULL). Does not allocate. */
RPL_API int rpl_decoder_state_hash(const rpl_decoder *d, uint64_t *coef_hash,
                                   uint64_t *frame_hash);

/** What a decoder holds from its allocator (Memory above). */
typedef struct rpl_decoder_memory {
    uint64_t live;        /**< bytes held now (every block at the size asked of the allocator) */
    uint64_t peak;        /**< the most held at once since rpl_decoder_create() or the last
                               rpl_decoder_reset() */
    uint64_t bound;       /**< the largest bound the decoder has checked against max_memory
                               for this stream so far (0 before the header): at least peak,
                               and once the stream has been decoded an upper bound of its
                               whole decode */
    uint64_t allocations; /**< allocations made since rpl_decoder_create() */
    uint64_t estimate;    /**< rpl_decoder_memory_estimate() of the stream from what the
                               decoder has read of it (0 before its header; MESH's texture
                               coordinates and HIER's form once they are read): for a
                               caller that does not keep the stream's first bytes */
} rpl_decoder_memory;

/** Fills m. RPL_OK; RPL_ERR_INVALID_ARG (NULL). Works after an error too. Does not
 * allocate. */
RPL_API int rpl_decoder_get_memory(const rpl_decoder *d, rpl_decoder_memory *m);

/** Returns the decoder to its state after rpl_decoder_create() (as dav1d_flush): it forgets
 * the stream, a waiting frame and the sticky error, and expects a new stream (or the same
 * one again) from its first byte. Keeps the params and the level of detail set last; frees
 * everything the stream made it allocate, the container's buffers included (the next
 * stream's header sizes them). Does not allocate.
 * @return RPL_OK; RPL_ERR_INVALID_ARG (d NULL). */
RPL_API int rpl_decoder_reset(rpl_decoder *d);

/** Says the input has ended: RPL_OK when the stream's END chunk was read, else
 * RPL_ERR_TRUNCATED (sticky; the error offset is the end of the input). */
RPL_API int rpl_decoder_finish(rpl_decoder *d);

/** Absolute stream offset of the byte the sticky error is about, or -1 without an error
 * (or for d NULL). */
RPL_API int64_t rpl_decoder_error_offset(const rpl_decoder *d);

/** A message describing the sticky error ("byte N: ..."), "" without one; never NULL; valid
 * until the next call on d. */
RPL_API const char *rpl_decoder_error_message(const rpl_decoder *d);

#ifdef __cplusplus
}
#endif

#endif /* RIPPLE_DECODER_H */
