/* Internal: the block and frame state machine of codec v2 (docs/bitstream.md "Codec v2"),
 * the one code path the encoder (src/encode/encoder.c) and the decoder (src/decode/decoder.c)
 * both run, so that they reconstruct the same frames by construction rather than by two
 * copies kept in step by tests.
 *
 * What it holds: the current block's hierarchy, its two pyramids (pu: geometry-free weights,
 * for I-frames; pd: the block's weights from decoded geometry, for every other frame), the
 * pyramid work, the coefficient model, the block's quantisers, the last reconstruction
 * (recf) and the last random-access block's decoded I-frame (reff). What it does:
 *
 *   rpl_codec_begin_block()   a BLCK: the quantisers from its steps; a random-access block
 *                             resets the coefficient model (and, on a new hierarchy,
 *                             rebuilds its pyramid and rebinds the model); a seamless block
 *                             takes its transition's hierarchy, builds pd from the last frame
 *                             (or reff) and re-analyses the last frame in it, which predicts
 *                             the next one;
 *   rpl_codec_frame()         the pyramid and quantiser of the next frame: for the stream's
 *                             first I-frame (and in v1 / v2 every random-access block's) pu at
 *                             the I-frame steps; in v3 the later random-access blocks' I-frames
 *                             intra-coded in pd (the first I-frame's weights: reff) at the
 *                             block I-frame steps; pd for every other frame;
 *   rpl_codec_end_frame()     the frame's coefficients (qc) are final and, when it was
 *                             synthesised, its reconstruction: recf, the long-term history,
 *                             the state hash; after an I-frame coded in pu, pd from its decoded
 *                             geometry and its re-analysis in pd as the reference of the next
 *                             frame (an I-frame coded in pd is its own reference).
 *
 * Why v3 takes every random-access block's weights from the stream's first I-frame: a block
 * start then builds nothing on the stream's hierarchy (no pyramid, no re-analysis: no hitch,
 * no allocation), and the block's I-frame needs no finer quantiser (its geometry gives no
 * weights): at --keyframe-interval 30, 6-30 % fewer bits at equal error on the shared
 * sequences (docs/results.md). The price: a block decodes only once the stream's first frame
 * has been (rpl_decoder_seek() takes care of it).
 *
 * Between rpl_codec_frame() and rpl_codec_end_frame() the caller puts the frame's quantised
 * coefficients in the model's frame array (rpl_coef_model_frame()) and computes the
 * reconstruction in c->w: the encoder by the closed-loop analysis of the true frame
 * (common/quant.h) with its coefficient coder (rpl_coef_apply()), the decoder by decoding the
 * coefficients (common/coefmodel.h) and synthesising them (common/pyramid.h). Both use the
 * same pyramid, quantiser and model, chosen here.
 *
 * The state hash (as opus's final range): of every frame, a 64-bit hash of the frame's
 * quantised coefficients and, when the frame was synthesised to level 0, of its
 * reconstructed float positions (rpl_codec_state_hash(), computed when asked); the encoder
 * and the decoder compute the same values, so a test (or a user) comparing them finds drift
 * at the frame where it starts.
 *
 * Window coding (codec v4, a stream window W > 0: common/winmodel.h): a block's P-frames come
 * in windows of up to W frames; rpl_codec_windowed() says the next chunk is one,
 * rpl_codec_window() begins it; the encoder fills c->wbuf with its frames' fixed-point values
 * (2^RPL_WIN_FRAC per step: the references set at an I-frame or a seamless block start are
 * scaled so), the decoder (rpl_codec_config.lookahead) decodes it into a store
 * (rpl_codec_window_store(), common/winmodel.h: the bands' modes and the entries' residual
 * trajectories, the inverse transform without the prediction), and rpl_codec_window_end()
 * queues it. Each frame then runs through rpl_codec_frame() / rpl_codec_end_frame() as any
 * other, synthesised with the window quantiser qw (q's steps / 2^RPL_WIN_FRAC):
 * rpl_codec_frame() takes its values from wbuf or computes them from the store (its
 * prediction plus its residuals: the same integers), and rpl_codec_end_frame() commits it to
 * the coefficient model, as both sides do: into the long-term history at once, as q1 and q2
 * only after the window's last frame (the window's predictions are of the frames before
 * it). So the decoder's next windows, of this block or of the next random-access one
 * (rpl_codec_cross()), are decoded while the frames before them play (their predictions are
 * not needed for that): they wait (queued) and play after them.
 *
 * Memory: both pyramids live for as long as the hierarchy does (a random-access block on the
 * same hierarchy rebuilds only pd); allocation happens in rpl_codec_init() (with windows the
 * window buffer, 12 bytes per coefficient and frame of W, or with lookahead two stores of
 * that size and two frames' rows; the window model), at block starts and after I-frames
 * (pd), never for a P-frame. pu keeps its level topologies (keep_topology) until the block's
 * pyramid built after its I-frame takes them (rpl_pyramid_build_from()): each level's
 * connectivity is built once per I-frame in pu, not twice, for the coarser levels'
 * topologies held across the I-frame and pd's build (src/decode/memory.c counts them).
 *
 * Threads: a state is used by one thread at a time.
 */
#ifndef RPL_COMMON_CODEC_STATE_H
#define RPL_COMMON_CODEC_STATE_H

#include <stddef.h>
#include <stdint.h>

#include "common/codec.h"
#include "common/coefmodel.h"
#include "common/hierarchy.h"
#include "common/payload_hier.h"
#include "common/pyramid.h"
#include "common/winmodel.h"

typedef struct rpl_codec {
    rpl_mem *mem;               /**< what everything below is allocated from (common/mem.h) */
    /* the stream's constants (the coder block) */
    rpl_pyramid_params pp, ppu; /**< pd's and pu's pyramid parameters */
    double deadzone;            /**< of the re-analyses (I-frame, seamless start) */
    double iframe_ratio, tangent_ratio;
    uint32_t nverts;            /**< level-0 vertices */
    uint32_t n;                 /**< levels - 1 */
    size_t nc;                  /**< 3-vector coefficients per frame */
    /* hierarchies */
    const rpl_hierarchy *hs;    /**< the stream's (HIER), borrowed */
    rpl_hierarchy own;          /**< the current block's when the state owns it, else empty */
    const rpl_hierarchy *cur;   /**< the current block's: hs, &own or a caller's */
    uint32_t generation;        /**< incremented whenever cur changes */
    uint8_t cur_checked;        /**< with check: cur passed a checked pyramid build, so
                                     later builds on it (the block's pyramid after the
                                     I-frame's, a later block's) skip the check; cleared
                                     whenever cur changes, but to hs once hs passed */
    uint8_t hs_checked;         /**< with check: hs passed a checked pyramid build */
    /* pyramids, work, model */
    rpl_pyramid pu, pd;
    rpl_sizes *record;          /**< rpl_codec_config's */
    const rpl_sizes *promise;
    uint32_t promise_at;
    rpl_pyramid_work w;
    rpl_coef_model m;
    /* the current block */
    double steps[RPL_HIER_MAX_LEVELS], isteps[RPL_HIER_MAX_LEVELS], bsteps[RPL_HIER_MAX_LEVELS];
    rpl_quantizer q, qi, qb;    /**< P-frames, I-frames in pu, v3 block I-frames in pd */
    /* window coding (v4 with a window W > 0, common/winmodel.h) */
    uint32_t window;            /**< W: 0 = every P-frame on its own */
    rpl_win_model wm;           /**< its contexts (when window > 0) */
    int32_t *wbuf;              /**< W * 3 * nc: the window being coded (fixed-point; the
                                     encoder's: without lookahead) */
    int32_t *wplay;             /**< the window being played: wbuf */
    /* with lookahead (the decoder's) windows are entropy-decoded into a store and each
     * frame's values computed from it as the frame begins (rpl_win_frame()) */
    rpl_win_store ws[2];        /**< the two stores: */
    rpl_win_store *sfill;       /**< the windows queued and the next begun, */
    rpl_win_store *splay;       /**< the windows playing (and the one begun, when the
                                     playing ones ran out while it was decoded after
                                     windows queued in its store: it plays after them) */
    rpl_win_store *sdec;        /**< the store of the window begun (rpl_codec_window()) */
    uint32_t pw, pt;            /**< the playing window of splay, its next frame */
    int32_t *rows[2];           /**< 3 * nc each: the frames' values, alternately */
    int row_sel;                /**< rows[row_sel] holds the frame begun */
    const int32_t *fq_prev;     /**< the frame before it, when of the same window */
    uint32_t fw_len;            /**< the window of the frame begun: its L, */
    int fw_last;                /**< and 1 when the frame is its last (then q1 and q2 of the
                                     model become the window's last two frames) */
    double wsteps[RPL_HIER_MAX_LEVELS];
    rpl_quantizer qw;           /**< the window frames': q's steps * 2^-RPL_WIN_FRAC */
    uint32_t win_len, win_pos;  /**< the frames in wplay to play (one window or, with
                                     lookahead, several in a row), the next one to begin */
    uint32_t wlen, wfill;       /**< the window being coded: its frames, its first row in
                                     wbuf (rpl_codec_window()) */
    uint32_t win_queued;        /**< lookahead: the frames of committed windows in wbuf's
                                     first rows, which play after wplay's (0: none) */
    int lookahead;              /**< two window buffers (rpl_codec_config) */
    int xheld;                  /**< the windows begun from now on are the next random-access
                                     block's (rpl_codec_cross()): they wait for its I-frame */
    uint32_t xq;                /**< their frames, decoded (not in win_len, win_queued) */
    rpl_win_store *xstore;      /**< the store they are in */
    /* with lookahead: that block's I-frame decoded ahead (rpl_codec_iframe_ahead()), its
     * coefficients in qc */
    float *xf;                  /**< 3 * nverts: its positions */
    int xi_ready;               /**< 4 its coefficients are being decoded (those before
                                     xi_at), 1 they are decoded, 3 its coarse levels
                                     synthesised too (level 1's positions in xf), 2 it is
                                     synthesised: the block's rpl_codec_held_iframe() */
    size_t xi_at;               /**< xi_ready 4: the coefficients decoded (in qc) */
    rpl_quantizer xqb;          /**< its quantiser (the block I-frame's of its BLCK) */
    double xbsteps[RPL_HIER_MAX_LEVELS];
    uint64_t xi_coef_hash, xi_frame_hash; /**< its state hash */
    const int32_t *fq;          /**< the frame begun: its coefficients (the model's frame
                                     array, or a row of wplay) */
    unsigned version;           /**< the coder version */
    int check;                  /**< hierarchies validated before use (rpl_codec_config) */
    double block_iframe_ratio;  /**< v3 */
    int first_block;            /**< the current block is the stream's first */
    unsigned kind;              /**< RPL_BLCK_* */
    uint32_t in_block;          /**< frames of the block done */
    int in_frame;               /**< rpl_codec_frame() was called, end_frame not yet */
    const rpl_pyramid *fp;      /**< that frame's pyramid */
    /* frames */
    int32_t *qc;                /**< 3 * nc: the re-analyses' coefficients (set_reference),
                                     the encoder's analysis output */
    float *recf;                /**< 3 * nverts: the last reconstruction */
    float *reff;                /**< 3 * nverts: the last random-access block's I-frame */
    int have_prev;              /**< recf holds the last frame (a seamless block may follow) */
    int have_ref;               /**< v3: reff holds the stream's first I-frame */
    int synth;                  /**< the last frame was synthesised to level 0 (recf) */
    int hashed;                 /**< the last frame's hashes are in the two below (an
                                     I-frame's, hashed before its re-analysis overwrote its
                                     coefficients; a fork's); else rpl_codec_state_hash()
                                     computes them from fq and recf */
    uint64_t coef_hash;         /**< the last frame's state hash: its coefficients */
    uint64_t frame_hash;        /**< its reconstruction (0 when it was not synthesised) */
} rpl_codec;

/** The stream's constants, from the coder block: pyramid parameters of pd (the block's
 * relaxation rule) and pu (the I-frame rule), the re-analysis dead zone, the I-frame and
 * tangent ratios, the long-term lag. */
typedef struct rpl_codec_config {
    rpl_pyramid_params pp, ppu;
    double deadzone, iframe_ratio, tangent_ratio, block_iframe_ratio;
    uint32_t long_lag;
    unsigned version;
    uint32_t window; /**< v4: the window W (0: every P-frame coded on its own) */
    int lookahead;   /**< windows, the decoder's: decoded into two window stores
                          (rpl_codec_window_store(), 12 bytes per coefficient and frame of W
                          each), so that the next window can be decoded while the last one's
                          frames play, and each frame's values computed as it begins */
    int keep_frames; /**< the encoder: local frames kept in the work (speed, 72 bytes per odd
                          vertex; rpl_pyramid_work_add_frames()) */
    int check;       /**< validate every hierarchy before a pyramid is built on it (a
                          stream's: set by rpl_codec_config_from_block()) */
    rpl_mem *mem;    /**< the allocation context (NULL, rpl_codec_config_from_block()'s: the
                          C heap) */
    /* The size announcement (common/sizes.h), both NULL by default. */
    rpl_sizes *record;        /**< the encoder's: every pyramid built folded in (the counts
                                   the header announces) */
    const rpl_sizes *promise; /**< the decoder's: the header's; every pyramid built is
                                   checked against it (RPL_ERR_FORMAT when over) */
    uint32_t promise_at;      /**< the header byte the announcement starts at (messages) */
} rpl_codec_config;

/** The config of coder block cb (wavelet-only pyramids). */
void rpl_codec_config_from_block(rpl_codec_config *cfg, const rpl_coder_block *cb);

/** Starts c (zeroed first) on the stream's hierarchy hs (borrowed: it must outlive c):
 * pu (hs validated first with the config's check), the work, the coefficient model, the
 * frame arrays, all from cfg->mem, as everything the state allocates later. RPL_OK, RPL_ERR_FORMAT (hs fails validation: dg says where),
 * RPL_ERR_INVALID_ARG, RPL_ERR_NOMEM (then c holds nothing; dg says what). */
int rpl_codec_init(rpl_codec *c, const rpl_codec_config *cfg, const rpl_hierarchy *hs,
                   rpl_diag *dg);

/** Frees everything c owns and zeroes it; NULL is ignored. */
void rpl_codec_free(rpl_codec *c);

/** Begins a block (first_block: the stream's first) of kind RPL_BLCK_* with the steps of its
 * BLCK chunk (coarse: the coarsest
 * positions' step; steps[k], k < n, level k's detail step), on the hierarchy given by one of
 * borrowed / taken (both NULL: HIER's, RPL_BLCK_STREAM): the block's own (RPL_BLCK_OWN) or
 * its transition's result (RPL_BLCK_SEAMLESS), with HIER's level sizes. borrowed must outlive
 * the block (the encoder's plan); c takes taken's arrays (*taken is left empty; the
 * decoder's; consumed even when the call fails). weights (seamless only): RPL_WEIGHTS_LAST_FRAME or RPL_WEIGHTS_REFERENCE.
 * With the config's check, the hierarchy is validated before a pyramid is built on it.
 * @return RPL_OK; RPL_ERR_FORMAT (a seamless block without a previous frame, or a hierarchy
 *         that fails validation: dg says which level and vertex); RPL_ERR_INVALID_ARG (a call
 *         inside a frame, bad kind, nh missing for a seamless block); RPL_ERR_NOMEM or a
 *         pyramid error (dg names the step). On failure the state must not be used again
 *         (free it). */
int rpl_codec_begin_block(rpl_codec *c, unsigned kind, unsigned weights,
                          const rpl_hierarchy *borrowed, rpl_hierarchy *taken, double coarse,
                          const double *steps, int first_block, rpl_diag *dg);

/** 1 when the block's next chunk (FRAM) is a window (common/winmodel.h): in a stream with a
 * window W > 0, every chunk but a random-access block's I-frame; else 0 (one frame coded on
 * its own). The window's length L (1 .. W, at most the frames left in the block) is the
 * encoder's choice, written in the chunk (docs/bitstream.md "Codec v4"). */
int rpl_codec_windowed(const rpl_codec *c);

/** Begins a window of len frames (rpl_codec_windowed(); 1 <= len <= c->window, checked by
 * the caller, and rpl_codec_window_fits(); without lookahead no window may be playing): its
 * pyramid and quantiser (pd, qw: every frame of the window's), and the window model set to
 * it. The coder then fills its rows of c->wbuf, from rpl_codec_window_rows() (frame t at
 * t * 3 * nc: the decoder with rpl_win_decode_part(), the encoder while it analyses the
 * window band by band) and calls rpl_codec_window_end(). */
void rpl_codec_window(rpl_codec *c, uint32_t len, const rpl_pyramid **p,
                      const rpl_quantizer **q);

/** The window begun by rpl_codec_window() is in c->wbuf (or, with lookahead, in
 * rpl_codec_window_store()): it plays now or, when a window is still playing (lookahead),
 * after it. Each of its frames then runs through rpl_codec_frame() / rpl_codec_end_frame()
 * as any other, its coefficients a row of the window, committed to the model frame by
 * frame. No allocation. */
void rpl_codec_window_end(rpl_codec *c);

/** With lookahead, when every window of the current block has been decoded (queued or
 * playing): the windows begun from now on are the next block's, a random-access block on
 * HIER's hierarchy (RPL_BLCK_STREAM) whose BLCK and I-frame the caller holds; the window
 * model starts that block now (rpl_win_model_reset()). They are stored after the current
 * block's and wait, not counted by rpl_codec_window_left(), until that block has begun
 * (rpl_codec_begin_block() keeps them) and its I-frame has been ended: its re-analysis is
 * what they are predicted from. No allocation. */
void rpl_codec_cross(rpl_codec *c);

/** With lookahead, after rpl_codec_cross(): the next block's I-frame decoded now, in two
 * steps (two frames' turns; three with rpl_codec_iframe_synth_coarse() between them):
 * rpl_codec_iframe_ahead() its coefficients (its BLCK's steps
 * coarse and steps[k], k < n, checked by the caller), from rd (its FRAM payload), the
 * coefficient model's contexts reset for it (rpl_coef_model_reset_contexts(): the frames
 * still to play read only q1, q2 and the history); rpl_codec_iframe_synth_ahead() its
 * synthesis, in the block's pyramid (pd: a random-access block on HIER's hierarchy takes the
 * stream's first I-frame's weights, which the current block's pd has), with the block
 * I-frame quantiser that rpl_codec_begin_block() will make of those steps (the work, c->w,
 * is free between frames). The block's start then only ends it (rpl_codec_held_iframe()):
 * the same values as decoding it then. resid: rpl_coef_decode_frame()'s (may be NULL).
 * RPL_OK; on an error (RPL_ERR_FORMAT: a bad value, range-coder data or position;
 * RPL_ERR_INVALID_ARG: not after rpl_codec_cross() or not in this order, or steps that
 * make no quantiser) nothing is held and the block decodes the I-frame when it starts. No
 * allocation. */
int rpl_codec_iframe_ahead(rpl_codec *c, rpl_rc_dec *rd, double coarse, const double *steps,
                           int32_t *resid);
int rpl_codec_iframe_synth_ahead(rpl_codec *c);

/** rpl_codec_iframe_ahead() over several frames' turns (its coefficients' decoding, most of
 * its work, in parts): rpl_codec_iframe_begin_ahead() checks and makes the quantiser
 * (RPL_ERR_INVALID_ARG as there; held state 4: begun), then each
 * rpl_codec_iframe_coefs_ahead() decodes the coefficients before `end` (up to the frame's
 * c->m.ncoef, then ends rd: held state 1) from the same rd, which the caller keeps between
 * the calls with the payload it reads (rpl_coef_decode_iframe_span()). The same values as
 * one rpl_codec_iframe_ahead(); an error (its returns) or RPL_ERR_INVALID_ARG (not begun)
 * holds nothing. No allocation. */
int rpl_codec_iframe_begin_ahead(rpl_codec *c, double coarse, const double *steps);
int rpl_codec_iframe_coefs_ahead(rpl_codec *c, rpl_rc_dec *rd, size_t end, int32_t *resid);

/** Optional, between rpl_codec_iframe_ahead() and rpl_codec_iframe_synth_ahead(), on a
 * frame's turn of its own: the synthesis' coarse levels (down to level 1, about a quarter of
 * it), so that rpl_codec_iframe_synth_ahead() computes only the finest. Level 1's positions
 * wait in c->xf (free until the synthesis ends; when they do not fit there, or there is one
 * level, this does nothing and rpl_codec_iframe_synth_ahead() does all). The same values as
 * the synthesis in one step. RPL_OK, or RPL_ERR_INVALID_ARG (not after
 * rpl_codec_iframe_ahead()). No allocation. */
int rpl_codec_iframe_synth_coarse(rpl_codec *c);

/** 4 while its coefficients are decoded in parts (rpl_codec_iframe_coefs_ahead()); 1
 * when the I-frame of the block begun is held, decoded (rpl_codec_iframe_ahead()); 3
 * when its coarse levels are synthesised too (rpl_codec_iframe_synth_coarse()); 2 when it
 * is synthesised (rpl_codec_iframe_synth_ahead()). */
static inline int rpl_codec_iframe_held(const rpl_codec *c)
{
    return c->xi_ready;
}

/** The held I-frame is the block's first frame (rpl_codec_begin_block() just began it, a
 * random-access block on HIER's hierarchy): what rpl_codec_frame() and rpl_codec_end_frame()
 * do for it, its reconstruction recf and its re-analysis the reference of the first window.
 * RPL_OK, or RPL_ERR_INVALID_ARG (none held, or not at the block's start). Drops it after. */
int rpl_codec_held_iframe(rpl_codec *c);

/** Forgets the held I-frame (the block decodes it: rpl_codec_frame()). */
static inline void rpl_codec_drop_iframe(rpl_codec *c)
{
    c->xi_ready = 0;
}

/** With lookahead: the store the window begun by rpl_codec_window() is decoded into
 * (rpl_win_decode_part()). */
static inline rpl_win_store *rpl_codec_window_store(const rpl_codec *c)
{
    return c->sdec;
}

/** 1 when a window of len frames fits in wbuf after the windows queued there (always when
 * none is queued). */
static inline int rpl_codec_window_fits(const rpl_codec *c, uint32_t len)
{
    return c->win_queued + len <= c->window;
}

/** The rows of the window begun by rpl_codec_window(). */
static inline int32_t *rpl_codec_window_rows(const rpl_codec *c)
{
    return c->wbuf + (size_t)c->wfill * 3 * c->nc;
}

/** Frames of the block's queued windows not begun yet (the playing ones' and the queued
 * ones'; not those of the next block's, rpl_codec_cross()). */
static inline uint32_t rpl_codec_window_left(const rpl_codec *c)
{
    return c->win_len - c->win_pos + c->win_queued;
}

/** 1 when long modes may be coded in the window begun by rpl_codec_window() (len frames):
 * its first frame is the block's m.t + rpl_codec_window_left() (the frames queued before
 * it are not committed yet). */
static inline int rpl_codec_window_long_ok(const rpl_codec *c, uint32_t len)
{
    return rpl_win_long_ok_at(&c->m, c->m.t + rpl_codec_window_left(c), len);
}

/** The next frame's pyramid and quantiser; returns 1 for the block's I-frame (the first
 * frame of a random-access block: intra coefficients, geometry-free weights), else 0. The
 * frame's coefficients are then rpl_codec_frame_values(): for a frame of a queued window
 * (rpl_codec_window_end()) its row of the window (computed now from the store with
 * lookahead), else the model's frame array, which the caller fills. */
int rpl_codec_frame(rpl_codec *c, const rpl_pyramid **p, const rpl_quantizer **q);

/** The coefficients of the frame begun by rpl_codec_frame() (3 * nc). */
static inline const int32_t *rpl_codec_frame_values(const rpl_codec *c)
{
    return c->fq;
}

/** Ends the frame begun by rpl_codec_frame(): rpl_codec_frame_values() holds its
 * coefficients (committed to the model now unless the frame is a window's); rec, when the frame was synthesised (always for an I-frame and for the last
 * frame before a seamless block: rpl_codec_needs_reconstruction()), its level-0
 * reconstruction in the frame pyramid's layout (p->stride doubles per vertex: c->w.x[0]). Updates the long-term history, recf, the hashes, and after an I-frame
 * pd and the next frame's reference.
 * @return RPL_OK; RPL_ERR_FORMAT when a reconstructed position is not finite as a float
 *         (*bad_vertex names it); RPL_ERR_INVALID_ARG (no frame begun, rec NULL for an
 *         I-frame); RPL_ERR_NOMEM or a pyramid error (dg names the step). */
int rpl_codec_end_frame(rpl_codec *c, const double *rec, size_t *bad_vertex, rpl_diag *dg);

/** Frees both pyramids (memory, before a block's hierarchy is read: a BLCK's transition
 * reads only the current hierarchy); drop_own: the current block's own hierarchy too (back
 * to HIER's). The next rpl_codec_begin_block() builds what the block needs. */
void rpl_codec_release(rpl_codec *c, int drop_own);

/** 1 when the frame begun now must be synthesised to level 0 for the state to continue: an
 * I-frame (its geometry gives the block's weights) or, when next_seamless, the block's last
 * frame (the seamless block after it starts from it). */
int rpl_codec_needs_reconstruction(const rpl_codec *c, int iframe, int last_of_block,
                                   int next_seamless);

/** 1 when the current block is a v3 random-access block after the stream's first, with the
 * first I-frame's geometry at hand: its I-frame is coded in pd (those weights). */
int rpl_codec_fixed_weights(const rpl_codec *c);

/** Makes dst continue from src's state, so that a seamless block begun on dst
 * (rpl_codec_begin_block(RPL_BLCK_SEAMLESS, ...), which must be the next call on dst) codes
 * exactly as it would on src: the coefficient model (rpl_coef_model_copy()), the last
 * reconstruction, the reference frame, the current block's quantisers and the flags. dst's
 * pyramids and hierarchy stay as they were (the block start replaces them). Both states were
 * started by rpl_codec_init() with the same config and stream hierarchy, and neither is
 * inside a frame. For the encoder's trial of a block cut: it codes the next frames on src as
 * they are and on dst from a new block, and keeps the cheaper. RPL_OK or
 * RPL_ERR_INVALID_ARG (states that do not match). Allocates nothing. */
int rpl_codec_fork(rpl_codec *dst, const rpl_codec *src);

/** After a seek: the last reconstruction no longer precedes the next frame (a seamless block
 * cannot start from it). */
void rpl_codec_forget_previous(rpl_codec *c);

/** 64-bit hashes of the state hash: of n int32 values and of n floats (their bits), chained
 * from h (start with RPL_STATE_HASH_SEED). Deterministic on every platform. */
#define RPL_STATE_HASH_SEED 0x9e3779b97f4a7c15ull

/** The state hash of the frame ended last (rpl_codec_end_frame()): its coefficients' and,
 * when it was synthesised to level 0, its reconstruction's (else 0). Computed when asked,
 * from the frame's coefficients and recf, which stay until the next frame begins (the
 * hashes cost ~4 % of a decode, and only tests and drift hunts ask). No allocation. */
void rpl_codec_state_hash(const rpl_codec *c, uint64_t *coef_hash, uint64_t *frame_hash);
uint64_t rpl_state_hash_i32(uint64_t h, const int32_t *v, size_t n);
uint64_t rpl_state_hash_f32(uint64_t h, const float *v, size_t n);

#endif
