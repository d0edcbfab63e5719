/* ripple: the .rpl encoder (codec v2, docs/bitstream.md).
 *
 * Encodes a whole animation held in memory in one call: a hierarchy built by decimation on
 * the first frame, either kept for the whole sequence (static) or adapted to every frame by
 * swaps and vertex teleportation (adaptive, paper §3.2-§3.5; by default the encoder picks),
 * the frames cut into blocks: random-access blocks every keyframe_interval frames start
 * with an I-frame coded with geometry-free weights at a finer step, whose decoded geometry
 * gives the block's relaxation weights; adaptive blocks in between start where the adapted
 * hierarchy beats the block's and (block_trial) a trial encode of the frames both ways says
 * the new block takes fewer bytes, carry the transition (the coded hierarchy difference) and either continue seamlessly
 * (P-frames, the last decoded frame re-analysed in the new hierarchy as the prediction) or
 * start with an I-frame; the other frames code their
 * closed-loop quantised wavelet coefficients per band either intra or as the delta from the
 * previous frame, with rate-distortion optimised quantisation and a context-adaptive binary
 * range coder. A streaming (frame-by-frame) encoder comes later.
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

#define RPL_ENCODER_DEFAULT_LAMBDA 0.15
/** The default max_deviation: 1.25 steps (1 before codec v9 with 7 sweeps: 1.25 takes 0.5-0.7 %
 * fewer bits at equal mean normal error and at equal KG on the mean of the shared sequences,
 * none worse beyond noise, for a larger worst-vertex error at the same step; more than 1.25
 * gains nothing further: docs/results.md "The defaults on codec v9 and 7 sweeps"). */
#define RPL_ENCODER_DEFAULT_MAX_DEVIATION 1.25
#define RPL_ENCODER_DEFAULT_TANGENT_RATIO 1.5
/** The default iframe_ratio, 0: by the block structure, RPL_ENCODER_IFRAME_RATIO_ONE_BLOCK
 * when the animation is coded as one random-access block, RPL_ENCODER_IFRAME_RATIO_TWO_BLOCKS
 * when it makes two, RPL_ENCODER_IFRAME_RATIO_BLOCKS when it makes more (docs/results.md
 * "The I-frame ratio by the block count"). */
#define RPL_ENCODER_DEFAULT_IFRAME_RATIO 0.0
/** iframe_ratio 0's value in one random-access block (keyframe_interval 0, or at least the
 * frame count): the first I-frame gives only its own block's relaxation weights, and a
 * coarser one saves rate. */
#define RPL_ENCODER_IFRAME_RATIO_ONE_BLOCK 0.6
/** iframe_ratio 0's value with two random-access blocks (keyframe_interval at least half the
 * frame count): the first I-frame's geometry gives both blocks' weights, and its bits are
 * still a large share of a short stream. */
#define RPL_ENCODER_IFRAME_RATIO_TWO_BLOCKS 0.5
/** iframe_ratio 0's value with three random-access blocks or more: the first I-frame's
 * decoded geometry gives the relaxation weights of every block, so it is finer. */
#define RPL_ENCODER_IFRAME_RATIO_BLOCKS 0.25
#define RPL_ENCODER_DEFAULT_BLOCK_IFRAME_RATIO 1.0
#define RPL_ENCODER_DEFAULT_LEVEL_RATIO 0.8
#define RPL_ENCODER_MAX_METADATA 65536
#define RPL_ENCODER_DEFAULT_BLOCK_THRESHOLD 0.05
/** The block threshold the quadric rule alone was tuned to (block_trial 0; ripple edit's
 * adaptive blocks): docs/adapt.md. */
#define RPL_ENCODER_QUADRIC_BLOCK_THRESHOLD 0.2
/** The default latency: P-frames coded in windows of 32 frames. */
#define RPL_ENCODER_DEFAULT_LATENCY 32
/** The default window_basis: band 0's learned basis of up to 8 vectors, tried where the
 * window's KLT shows it can pay (docs/results.md "Band 0's learned basis by default"). */
#define RPL_ENCODER_DEFAULT_WINDOW_BASIS 8
/** The default window_basis_detail: each detail band's learned basis of up to 8 vectors,
 * tried where the band's KLT shows it can pay (a v7 stream; docs/results.md "The detail
 * bands' learned basis by default"). */
#define RPL_ENCODER_DEFAULT_WINDOW_BASIS_DETAIL 8
/** shape_alpha4: the encoder decides (rpl_encoder_params.shape_alpha4). */
#define RPL_ENCODER_SHAPE_AUTO 255u
/** The default shape_alpha4: the encoder decides by the mesh (docs/results.md "Per-vertex
 * steps by default"). */
#define RPL_ENCODER_DEFAULT_SHAPE_ALPHA4 RPL_ENCODER_SHAPE_AUTO
/** The default window_ctx: 1, codec v9's contexts, with RPL_ENCODER_DEFAULT_SWEEPS. Together
 * they take 1.4-5.1 % fewer bits than codec v7/v8 with 9 sweeps at equal error on every
 * shared sequence, and decode in fewer instructions (v9's contexts cost what the two sweeps
 * saved return); docs/results.md "Codec v9 and 7 sweeps by default". */
#define RPL_ENCODER_DEFAULT_WINDOW_CTX 1
/** The default gs_sweeps: 7 (9 before codec v9 became the default: each sweep is ~57
 * decoder instructions per vertex-frame; docs/results.md "Codec v9 and 7 sweeps by
 * default"). */
#define RPL_ENCODER_DEFAULT_SWEEPS 7
/** The largest latency (window) a stream can have. */
#define RPL_ENCODER_MAX_LATENCY 32

/** rpl_encoder_params.hierarchy */
enum {
    RPL_HIERARCHY_STATIC = 0,   /**< one hierarchy, built on the first frame */
    RPL_HIERARCHY_ADAPTIVE = 1, /**< adapted per frame, a new block when it pays */
    RPL_HIERARCHY_AUTO = 2,     /**< the encoder picks: adaptive where a block start can be
                                     proposed and pay (a motion that does not loop, with at
                                     least 2 x min_block frames per random-access block),
                                     else static */
};

/** rpl_encoder_params.block_start: how an adaptive block that is not a random-access point
 * starts */
enum {
    RPL_BLOCK_START_SEAMLESS = 0, /**< P-frames on: the last decoded frame, re-analysed in the
                                       new hierarchy, predicts the next; relaxation weights
                                       from the decoded I-frame of the last random-access
                                       block (clean, as the static hierarchy's) */
    RPL_BLOCK_START_SEAMLESS_LAST = 1, /**< the same with weights from the last decoded frame
                                       (fresh, but with its quantisation noise) */
    RPL_BLOCK_START_IFRAME = 2,   /**< an I-frame, as a random-access block (paper §5) */
};

/** rpl_encoder_params.mesh_order: how much of the input's order the stream may change. The
 * encoder writes the smallest MESH payload (docs/results.md, "Side information") among the
 * forms that keep at least this much, on a tie the one asked for (so RENUMBER renumbers
 * unless keeping the order is strictly smaller, as on regular grids). */
enum {
    RPL_MESH_ORDER_KEEP = 0,     /**< vertex order, triangle order and corner rotation are the
                                      input's (the file comes back as it was) */
    RPL_MESH_ORDER_VERTICES = 1, /**< the vertex order is the input's; triangle order and
                                      corner rotation may be the encoder's (winding kept) */
    RPL_MESH_ORDER_RENUMBER = 2, /**< the vertex order may be the encoder's too: the decoder
                                      hands out frames in the stream's order and the input
                                      id of every vertex (rpl_decoder_info.vertex_ids) */
    RPL_MESH_ORDER_RENUMBER_NOMAP = 3, /**< the same without the input ids (smallest: for
                                      engines that need nothing but the stream) */
    RPL_MESH_ORDER_AUTO = 4,     /**< (default) KEEP when the mesh has polygons (the faces of
                                      more than 3 sides travel only with the triangle order),
                                      else VERTICES: the vertex order is always the input's,
                                      the order of a triangle list is not information the
                                      animation needs (docs/results.md "The triangle order
                                      let go by default") */
};

/** One block of the stream, as rpl_encoder_params.block_report tells it. */
typedef struct rpl_block_report {
    uint32_t index, first_frame, frames;
    uint8_t random_access;     /**< starts with an I-frame: a seek point */
    uint8_t own_hierarchy;     /**< its hierarchy is not the stream's first (HIER) one */
    uint64_t swaps, rep_changes, teleports; /**< the adaptation's operations from the start
                                     of the previous block to this one's (0 when static) */
    uint64_t hierarchy_bytes;  /**< its own hierarchy or its transition (in its BLCK chunk) */
    uint64_t bytes;            /**< its BLCK and FRAM chunks, framing included */
} rpl_block_report;

/** The layout of rpl_encoder_params this header describes: "RE" and its revision (the low 16
 * bits). rpl_encoder_default_params() stamps it into the struct; see the rule below. */
#define RPL_ENCODER_PARAMS_LAYOUT 0x52450006u

/** Encoder settings. Always start from rpl_encoder_default_params(), then change what you
 * need: the rule that lets the struct grow without breaking the ABI (as dav1d's
 * Dav1dSettings, whose reserved bytes take new fields). New fields are added in `reserved`,
 * each addition a new revision of RPL_ENCODER_PARAMS_LAYOUT, so the struct's size never
 * changes; rpl_encoder_default_params() (a macro) passes the layout of the header the caller
 * was compiled with, and the library fills every field it knows with its default, the new
 * fields an older program does not know included. rpl_encode_anim() then refuses
 * (RPL_ERR_INVALID_ARG, its diag saying why) a struct whose stamp is not a layout stamp
 * (not made by rpl_encoder_default_params(): zeroed, or on the stack unset), of a newer
 * revision than the library knows (a program built against newer headers), or whose reserved
 * space is not zero. rpl_encoder_params_check() says the same without encoding. */
typedef struct rpl_encoder_params {
    /** Set by rpl_encoder_default_params(): RPL_ENCODER_PARAMS_LAYOUT of the caller's header.
     * Never set by hand (copying a struct the defaults filled is fine). */
    uint32_t layout;
    /** Quantisation step relative to the bounding-box diagonal of the whole animation (all
     * frames); finite, in (0, 1]. Default 1e-3. The finest level's normal step is
     * rel_step * diagonal, each coarser level's level_ratio times the finer one's, each at
     * most 2^99 (the format's steps are below 10^30: an extent of 10^27 and more gets finer
     * steps than asked). The coarsest positions, coded from the origin, get a step of at
     * least 2^-29 of the largest |coordinate| M (a fraction of the float spacing at M: it
     * matters only far from the origin), and the I-frame ratio is raised when M is near
     * FLT_MAX. An animation the format cannot code within the error the step asks for
     * (coordinates of very different magnitudes, a step too fine for its details) is
     * refused: RPL_ERR_RANGE, naming the frame. */
    double rel_step;
    /** Caps on the input counts (RPL_ERR_LIMIT beyond them). Default rpl_limits_default(). */
    rpl_limits limits;
    /** Frames per block: every keyframe_interval-th frame starts a block with an I-frame, a
     * random-access point (rpl_decoder_seek()). 0: one block. Default 0. */
    uint32_t keyframe_interval;
    /** Rate-distortion trade-off of the quantiser: a bit is worth rdo_lambda squared steps
     * (>= 0, finite; 0 = plain rounding). Default RPL_ENCODER_DEFAULT_LAMBDA. */
    double rdo_lambda;
    /** The largest deviation, in steps, the rate-distortion optimisation may give a
     * coefficient (>= 0.5, <= 4; 0.5 = rounding to nearest). It bounds every vertex's error:
     * see rpl_encode_stats.max_error_bound. Default RPL_ENCODER_DEFAULT_MAX_DEVIATION. */
    double max_deviation;
    /** Tangential steps as a multiple of the normal step of the same level (> 0, <= 100).
     * Default RPL_ENCODER_DEFAULT_TANGENT_RATIO. */
    double tangent_ratio;
    /** The stream's first I-frame's steps as a fraction of the block's (> 0, <= 1; or 0).
     * Its decoded geometry gives the relaxation weights of every random-access block, so with
     * blocks it pays finer. 0: by the block structure, RPL_ENCODER_IFRAME_RATIO_ONE_BLOCK
     * (0.6) when the animation is one random-access block (keyframe_interval 0 or >= the
     * frame count), RPL_ENCODER_IFRAME_RATIO_BLOCKS (0.25) with random-access blocks; the
     * stream holds the resolved ratio. Default RPL_ENCODER_DEFAULT_IFRAME_RATIO (0). */
    double iframe_ratio;
    /** The I-frames of the later random-access blocks (--keyframe-interval): their steps as a
     * multiple of the block's (> 0, <= 16). They are intra-coded in the first I-frame's
     * weights, so they need not be finer. Default RPL_ENCODER_DEFAULT_BLOCK_IFRAME_RATIO
     * (docs/results.md has the measurement). */
    double block_iframe_ratio;
    /** Each coarser level's step is level_ratio times the next finer one's (> 0, <= 4); the
     * coarsest positions use half the coarsest detail step. Below 1 coarse levels are finer
     * (fewer coefficients, each predicting many vertices). Default
     * RPL_ENCODER_DEFAULT_LEVEL_RATIO (docs/results.md has the measurement). */
    double level_ratio;
    /** Subdivision σ (docs/pyramid.md), stored in the stream header: the decoder runs
     * exactly this. relax_rule: 0 isotropic (Guskov-Sweldens-Schröder divided differences),
     * 2 anisotropic (feature-preserving: flaps across creases of the reference frame weigh
     * less, scale feature_sigma > 0); default 2. gs_sweeps (<= 64, default RPL_ENCODER_DEFAULT_SWEEPS) sweeps with
     * relaxation factor gs_step (in (0, 2), default 1.3), starting from sweep_start (0 the
     * cluster's position, 1 the even part of the row, 2 the mean of the even neighbours,
     * 3 propagated from the evens; default 2); even_first 1 (default) sums the fixed even
     * neighbours once per σ. docs/results.md measures the defaults. */
    uint8_t relax_rule;
    double feature_sigma;
    uint32_t gs_sweeps;
    double gs_step;
    uint8_t sweep_start;
    uint8_t even_first;
    /** Long-term prediction for looping motion: a band may be predicted from the same
     * frame of the previous cycle, long_term_lag frames back. -1 (default): the encoder
     * looks for a lag (2 .. 64) at which the shape (centroid removed) repeats far better than
     * from one frame to the next, and uses it if it finds one; 0: off; 2 .. 64: that lag.
     * The decoder keeps lag frames of coefficients (12 bytes per vertex each). */
    int32_t long_term_lag;
    /** Latency in frames: 0 codes every P-frame on its own as soon as it is given (the
     * decoder hands each frame out as soon as its chunk arrives); 2 .. 32 (default
     * RPL_ENCODER_DEFAULT_LATENCY) codes the P-frames in windows of that many frames, each
     * coefficient's trajectory over the window through a temporal transform (much fewer
     * bits for smooth motion; docs/results.md), so a frame is decodable once its window's
     * last frame has been coded: the decoder keeps one window of coefficients (12 bytes per
     * vertex and frame of the window). With a long-term lag below it, the window is the
     * lag (the long-term prediction needs a whole window of history). 1 is refused. */
    uint32_t latency;
    /** Optional: called after each encoded frame with the frames done so far and the total
     * (rate control: per pass, done restarting at 1), from the encoding thread. NULL: none. */
    void (*progress)(void *user, uint32_t done, uint32_t total);
    void *progress_user;
    /** Optional: called once per block after it is coded, in order, from the encoding thread
     * (under rate control for every pass: index 0 starts a pass). r is valid during the
     * call. NULL: none. */
    void (*block_report)(void *user, const rpl_block_report *r);
    void *block_report_user;
    /** The time-varying hierarchy (RPL_HIERARCHY_*). Default RPL_HIERARCHY_AUTO: with
     * block_trial, an adaptive block start is taken only where it codes in fewer bytes, so
     * the adaptive hierarchy costs encoding time only (docs/adapt.md measures it). */
    uint8_t hierarchy;
    /** Adaptive: vertex teleportation on (1, default) or off (0: faster to encode;
     * docs/results.md measures both). */
    uint8_t teleport;
    /** Adaptive: how blocks that are not random-access points start (RPL_BLOCK_START_*).
     * Default RPL_BLOCK_START_SEAMLESS. */
    uint8_t block_start;
    /** Adaptive: a new block is proposed on the first frame where the adapted hierarchy's
     * total quadric error is below (1 - block_threshold) times the current block's (in
     * [0, 1)); with block_trial a trial decides, else it starts. Default
     * RPL_ENCODER_DEFAULT_BLOCK_THRESHOLD (with trials; without them
     * RPL_ENCODER_QUADRIC_BLOCK_THRESHOLD costs less, docs/adapt.md). */
    double block_threshold;
    /** Adaptive: the shortest block (frames) an adaptation may start (>= 1; default 20);
     * random-access blocks are not affected. A looping motion (long-term prediction on) gets
     * no adaptive blocks: a block start discards the long-term history (docs/adapt.md,
     * "Adaptive hierarchy in the codec", measures this and the defaults). */
    uint32_t min_block;
    /** Adaptive: only the clusterings of level k -> k+1 for k >= adapt_first_level adapt
     * (<= 64; default 1: the finest clustering stays as built, since its changes cost most
     * of the transition bytes and gain the least; 0 adapts every level). */
    uint32_t adapt_first_level;
    /** Adaptive: 1 (default): each adaptive block start the adaptation proposes is decided by
     * rate: the frames up to the next proposal (at most trial_frames) are coded both as a new
     * seamless block on the adapted hierarchy and on in the current block, and the fewer
     * bytes (the transition included) win; the encoder codes those frames twice.
     * 0: every proposal starts a block (docs/adapt.md measures both). */
    uint8_t block_trial;
    /** Adaptive with block_trial: at most this many frames coded both ways per proposal
     * (default 20; 0: up to the next proposal), run on by up to twice as many while the new
     * block's frames are the cheaper but its transition not yet paid for. */
    uint32_t trial_frames;
    /** Worker threads (0: the machine's cores, default 1). With 2 or more, the adaptive
     * hierarchy is planned on a second thread while the calling thread codes (at most 2 are
     * used; the static hierarchy uses 1). The output is the same bytes for any count; the
     * callbacks are always called from the calling thread. */
    uint32_t threads;
    /** What of the input's order the stream keeps (RPL_MESH_ORDER_*). Default
     * RPL_MESH_ORDER_AUTO. With the vertices renumbered every per-vertex output of the
     * encoder (reconstruction) is still in the input's order. */
    uint8_t mesh_order;
    /** Optional NUL-terminated UTF-8 text stored in the stream's `meta` chunk (at most
     * RPL_ENCODER_MAX_METADATA bytes; decoders that do not want it skip it): e.g.
     * "source=anim.pc2\nauthor=...". NULL: no meta chunk. */
    const char *metadata;
    /** Optional, caller-owned: receives nframes * 3 * nverts floats, the positions the
     * decoder will output, bit for bit (the encoder's closed-loop reconstruction). NULL: not
     * wanted. Under rate control it holds the reconstruction of the returned stream. */
    float *reconstruction;
    /** Optional, caller-owned: receives 2 * nframes values, per frame the decoder's state
     * hash (rpl_decoder_state_hash(): its coefficients' hash, then its reconstruction's),
     * so that a caller can compare the two sides frame by frame. NULL: not wanted. Under
     * rate control it holds the hashes of the returned stream. */
    uint64_t *state_hashes;

    /* Rate control (src/encode/ratecontrol.c). At most one of the three targets may be
     * nonzero (else RPL_ERR_INVALID_ARG); when one is set it overrides rel_step, which is
     * then ignored. 0 = off, the default. The encoder is deterministic in the step, so rate
     * control searches log(rel_step) over whole encodes: at most 12 encodes plus one when the best stream was not the last one and the caller asked for
     * the reconstruction. Memory: up to two streams at a time, plus for max_error a
     * reconstruction buffer of nframes * 3 * nverts floats when the caller gives none.
     * A target the input cannot reach is RPL_ERR_RANGE; diag says what is reachable. */

    /** Target rate in bits per vertex per frame, 8 * bytes / (nverts * nframes), of the
     * whole stream (header, connectivity and hierarchy included). The returned stream is
     * within +-5% of it. Unreachable (RPL_ERR_RANGE): the coarsest step (1) still gives
     * more than 1.05 * target, or the finest searched step (1e-6) less than 0.95 * target. */
    double target_bpvf;
    /** Bound on every vertex's Euclidean error on every frame, relative to the bounding-box
     * diagonal of the whole animation (the metrics.h max_error of the decoded stream). The
     * search measures the closed-loop reconstruction (what the decoder outputs, bit for bit)
     * and returns the smallest stream it found whose measured maximum error is <= max_error:
     * guaranteed and verified. Every frame is coded on its own (latency is taken as 0,
     * whatever it says): that coding's error bound holds a priori, and it reaches a worst-
     * vertex error in fewer bytes than windows do. Unreachable (RPL_ERR_RANGE): even the
     * step 1e-6 exceeds it. */
    double max_error;
    /** Quality on a scale of 1 (coarsest) to 100 (finest), mapped log-linearly onto the step:
     * rel_step = 1e-3 * 10^((50 - quality) / 25), so 50 is the default step 1e-3, every 25
     * points are a factor 10 and 100 is 1e-5. One encode; outside [1, 100] is
     * RPL_ERR_INVALID_ARG. */
    double quality;

    /** Window coding (latency >= 2): 1 (default) chooses each window's length by rate,
     * between one window of up to latency frames and two of half as many, by coding both
     * where the one window's coding shows a cue that the halves may pay (its bytes per frame
     * differ from the last window's, or its residuals reach its highest temporal
     * frequencies), once elsewhere (docs/results.md, "The window search as the default",
     * measures it); 0: windows of latency frames, the last of a block shorter (faster). The
     * latency stays the most a window holds; the stream's format is the same. Revision 2 of
     * the layout (a revision 1 program gets the default). */
    uint32_t window_search;
    /** Windows of a codec v5 stream: the most vectors (1 .. 8) of a basis learned from each
     * window's coarsest positions (band 0: the eigenvectors of their residual
     * trajectories' temporal covariance), coded in the window where the encoder's estimate
     * says it pays, bits of the basis included (docs/bitstream.md "Codec v5"), tried only
     * where the window's KLT shows it can (encode/winklt.h); default
     * RPL_ENCODER_DEFAULT_WINDOW_BASIS (8); 0: v5's fixed bases only (docs/results.md "Band
     * 0's learned basis by default"). Revision 3 of the layout (an older program gets the
     * default). */
    uint32_t window_basis;
    /** Windows: the most vectors (1 .. 8) of a basis learned from each window's detail
     * band (levels 0 .. n-1's wavelet details: the eigenvectors of the band's residual
     * trajectories' temporal covariance), for a band of at least 4 L coefficients in a
     * window of L frames, coded where the encoder's estimate says it pays, bits of the basis
     * included, tried only where the band's KLT shows it can (encode/winklt.h); nonzero
     * makes the stream codec v7 (docs/bitstream.md "Codec v7"), which a decoder older than
     * v7 cannot read; 0: the fixed bases, a v6 stream. Default
     * RPL_ENCODER_DEFAULT_WINDOW_BASIS_DETAIL (8; docs/results.md "A learned basis for the
     * detail bands", "The detail bands' learned basis by default"). Revision 4 of the
     * layout (an older program gets the default). */
    uint32_t window_basis_detail;
    /** Noise shaped for the normal metric: the detail steps of each odd vertex of the
     * finest levels scaled by (l_v / mean l)^alpha, l_v the mean length of its incident
     * edges in the block's reference frame, alpha = shape_alpha4 / 4 (1 .. 8: 0.25 .. 2),
     * clamped (docs/bitstream.md "Codec v8": the stream is codec v8, which a decoder older
     * than v8 cannot read); 0: uniform steps per level. Trades KG error for normal error (docs/results.md "Noise shaped for the normal
     * metric"). RPL_ENCODER_SHAPE_AUTO (255): the encoder decides by the mesh: alpha4 1
     * with each shaped level's step divided by the mean of its scales on the first frame
     * where level 0's incident edge lengths vary (their coefficient of variation on the
     * first frame at least 0.25), else no shaping (the unshaped stream, byte for byte;
     * docs/results.md "Per-vertex steps by default"); the default
     * (RPL_ENCODER_DEFAULT_SHAPE_ALPHA4) since then. Revision 5 of the layout (it took
     * reserved32; an older program gets the default). */
    uint32_t shape_alpha4;
    /** Windows: 1 codes the window coefficients with codec v9's contexts (every window
     * context two adaptation rates mixed, the detail bands' signs by their earlier mesh
     * neighbours' signs and the previous frequency's: docs/bitstream.md "Codec v9"; a
     * decoder older than v9 cannot read the stream); 0: the contexts of codec v4 .. v8 (the
     * stream is v7, v6 or v8 as the fields above say). Default RPL_ENCODER_DEFAULT_WINDOW_CTX
     * (docs/results.md "Window contexts, built (codec v9)"). Revision 6 of the layout (an
     * older program gets the default). */
    uint32_t window_ctx;
    uint32_t reserved32; /**< zero (pads window_ctx to 8 bytes) */
    /** Room for the fields later revisions add (the rule above): zero, as the defaults
     * leave it. */
    uint64_t reserved[13];
} rpl_encoder_params;

/** What rpl_encode_anim() produced. Byte counts include the chunks' framing
 * (RPL_CHUNK_OVERHEAD = 12 bytes per chunk); total = header + mesh + hierarchy + meta +
 * coefficients + 12 (the END chunk). */
typedef struct rpl_encode_stats {
    uint64_t total_bytes;
    uint64_t header_bytes;      /**< the stream header */
    uint64_t mesh_bytes;        /**< MESH chunk */
    uint64_t hierarchy_bytes;   /**< HIER chunk */
    uint64_t coef_bytes;        /**< INDX, every BLCK and every FRAM chunk */
    uint64_t meta_bytes;        /**< the meta chunk (0 without metadata) */
    uint64_t iframe_bytes;      /**< the first FRAM chunk (the first I-frame) */
    uint32_t levels;            /**< pyramid levels (M_0 included) */
    uint64_t clamped;           /**< always 0: a value the quantiser would clamp to +-2^30
                                     makes the encode fail (RPL_ERR_RANGE) */
    double diagonal;            /**< bounding-box diagonal the steps are relative to */
    double max_error_bound;     /**< per-vertex error bound of the closed loop (Euclidean,
                                     in input units), over all frames */
    uint32_t blocks;            /**< blocks */
    uint32_t random_access_blocks; /**< of them, random-access points (I-frame, seekable) */
    uint64_t transition_bytes;  /**< the blocks' hierarchies and transitions (in coef_bytes) */
    uint64_t swaps;             /**< adaptive: swaps the adaptation applied (all frames) */
    uint64_t rep_changes;       /**< adaptive: representative changes */
    uint64_t teleports;         /**< adaptive: vertex teleports */
    uint64_t iframes_bytes;     /**< every block's first FRAM chunk */
    uint64_t intra_bands;       /**< P-frame bands coded intra */
    uint64_t delta_bands;       /**< P-frame bands coded as deltas from the previous frame */
    uint64_t linear_bands;      /**< P-frame bands coded from the linear extrapolation of the
                                     two previous frames */
    uint64_t long_bands;        /**< P-frame bands coded from long_term_lag frames back */
    uint32_t long_term_lag;     /**< the lag used (0: none) */
    uint32_t window;            /**< the window used, the latency in frames (0: none) */
    /* Rate control; all 0 for an encode without a target (whose step is params->rel_step
     * and which took one pass). */
    uint32_t passes;            /**< encodes rate control ran (the returned one included) */
    double chosen_rel_step;     /**< the relative step of the returned stream */
    double measured_max_error;  /**< measured max vertex error relative to the diagonal of
                                     the returned stream; -1 when not measured (target_bpvf
                                     or quality without a reconstruction buffer) */
    uint32_t block_trials;      /**< adaptive: proposed block starts decided by trial encodes
                                     (taken: blocks - random_access_blocks) */
    uint64_t block_trial_frames; /**< frames the trials coded twice */
    double coarse_bytes;        /**< of coef_bytes: the coarsest level's positions (band 0 of
                                     every frame), from the range coder's state before and
                                     after them (within a fraction of a byte per frame) */
    uint32_t window_searches;   /**< window_search: windows whose length was decided (trial
                                     encodes included) */
    uint32_t window_splits;     /**< of them, cut in two */
    uint64_t other_basis_bands; /**< window bands (of intra_bands ... long_bands) whose
                                     temporal basis is not their mode's usual one (DST-VII
                                     for intra and long, DCT-II for delta and linear;
                                     docs/bitstream.md "Codec v5") */
    uint64_t learned_basis_windows; /**< windows whose band 0 (the coarsest positions) is
                                         coded in a basis learned from the window
                                         (window_basis; docs/bitstream.md "Codec v5") */
    uint64_t learned_detail_bands; /**< window bands >= 1 (the wavelet details) coded in
                                        a basis learned from the window
                                        (window_basis_detail; "Codec v7") */
} rpl_encode_stats;

/** Fills p with the defaults above for a caller whose header has layout `layout`
 * (RPL_ENCODER_PARAMS_LAYOUT): call it through rpl_encoder_default_params(). A layout the
 * library cannot fill (another struct's stamp, a newer revision) gets only p->layout set,
 * so that the encode refuses it with the reason. NULL is ignored. Thread-safe. */
RPL_API void rpl_encoder_params_init(rpl_encoder_params *p, uint32_t layout);

/** Fills p with the defaults: the way every rpl_encoder_params starts. */
#define rpl_encoder_default_params(p) rpl_encoder_params_init((p), RPL_ENCODER_PARAMS_LAYOUT)

/** Checks p as rpl_encode_anim() does before it reads the animation: the layout stamp and
 * reserved space (the rule above), every bound of rpl_encoder_param_bounds(), the names
 * (hierarchy, block_start, relax_rule, sweep_start, mesh_order and the flags), at most one
 * rate-control target and the metadata's length.
 * @return RPL_OK or RPL_ERR_INVALID_ARG (p NULL too) with diag (may be NULL) saying which
 *         field and why. Does not allocate. Thread-safe. */
RPL_API int rpl_encoder_params_check(const rpl_encoder_params *p, rpl_diag *diag);

/** rpl_param_bound.type: how the field is stored. */
enum { RPL_PARAM_DOUBLE = 0, RPL_PARAM_UINT32 = 1, RPL_PARAM_INT32 = 2 };

/** A numeric field of rpl_encoder_params and the values the encoder accepts (as zstd's
 * ZSTD_cParam_getBounds()): one table that the library's checks, the ripple program's options
 * (ripple encode, rd, edit) and the documentation (docs/params.md, compared with it by the
 * test doc_defaults) share. */
typedef struct rpl_param_bound {
    const char *field;       /**< its name in rpl_encoder_params ("rdo_lambda") */
    size_t offset;           /**< offsetof(rpl_encoder_params, field) */
    uint8_t type;            /**< RPL_PARAM_* */
    uint8_t lo_open, hi_open; /**< 1: lo (hi) itself is outside the range */
    double lo, hi;           /**< the range (integer types: whole numbers in it) */
    uint8_t nextra;          /**< values accepted outside the range (0 to 2) ... */
    double extra[2];         /**< ... such as long_term_lag's -1 (look for a lag), 0 (off) */
    double def;              /**< the default (rpl_encoder_default_params()) */
} rpl_param_bound;

/** The table: *count entries (count may be NULL), static, in a fixed order. Thread-safe. */
RPL_API const rpl_param_bound *rpl_encoder_param_bounds(size_t *count);

/** The entry of field (its name in rpl_encoder_params), NULL when the table has none.
 * Thread-safe. */
RPL_API const rpl_param_bound *rpl_encoder_param_bound(const char *field);

/** Nonzero when v is a value b accepts (in its range, a whole number for integer types, or
 * one of its extra values). Thread-safe. */
RPL_API int rpl_param_bound_accepts(const rpl_param_bound *b, double v);

/** Writes b's accepted values as text into buf (size bytes, NUL-terminated, cut to fit):
 * "[0, 1000000)", "(0, 1]", whole numbers "[0, 64]", extra values after the range
 * "[2, 64] or -1, 0"; numbers as printf's %.10g. What ripple's option errors and
 * docs/params.md say.
 * @return the length of the full text (as snprintf). Thread-safe. */
RPL_API int rpl_param_bound_format(const rpl_param_bound *b, char *buf, size_t size);

/** Encodes animation a into a complete .rpl stream.
 * @param a      the animation (io.h); not modified. At least one frame, one vertex and one
 *               triangle; every coordinate finite (else RPL_ERR_NONFINITE).
 * @param params settings, or NULL for the defaults
 * @param out    receives the stream, malloc'd: the caller frees it with free(); NULL on
 *               failure
 * @param size   receives its size in bytes (0 on failure)
 * @param stats  filled on success when not NULL
 * @param diag   filled on failure when not NULL
 * @return RPL_OK, RPL_ERR_INVALID_ARG (NULL arguments, params not made by
 *         rpl_encoder_default_params() or of a newer layout, a field outside
 *         rpl_encoder_param_bounds() or a bad name: rpl_encoder_params_check(); a bad
 *         rate-control target, two targets, an empty animation),
 *         RPL_ERR_LIMIT, RPL_ERR_NONFINITE, RPL_ERR_RANGE (a triangle index >= nverts, a
 *         rate-control target this input cannot reach, or coordinates the format cannot
 *         code within the error the step asks for: see rel_step), RPL_ERR_NOMEM.
 *         A stream it returns always decodes (rpl_decoder accepts it) to the closed loop's
 *         reconstruction, within stats->max_error_bound of the input.
 *         Bad hierarchy options (hierarchy, teleport, block_start, block_threshold,
 *         min_block, threads) are RPL_ERR_INVALID_ARG.
 * Deterministic: the same input and parameters give the same bytes on every build and for
 * any thread count. Allocates working memory linear in the mesh size plus the output (the
 * adaptive hierarchy: plus one hierarchy per block until the call returns); frees it before
 * returning. Thread-safe (no shared state; a and params are only read); with threads >= 2
 * and the adaptive hierarchy it starts one thread and joins it before returning. */
RPL_API int rpl_encode_anim(const struct rpl_anim *a, const rpl_encoder_params *params,
                            uint8_t **out, size_t *size, rpl_encode_stats *stats,
                            rpl_diag *diag);

#ifdef __cplusplus
}
#endif

#endif /* RIPPLE_ENCODER_H */
