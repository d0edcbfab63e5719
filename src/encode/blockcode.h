/* Internal (encoder only): coding the blocks of a plan (encode/blockplan.h) into BLCK and FRAM
 * chunks (docs/bitstream.md, "Codec v2"), and deciding the plan's candidate block cuts by
 * their rate.
 *
 * Blocks are coded one after the other; a block's frames are kept until the block ends,
 * since its BLCK chunk (which says how many frames it has) goes before them. Without trials
 * every plan block is a stream block. With trials (the time-varying hierarchy decided by
 * rate, docs/adapt.md), every seamless plan block after the first is only a candidate: its
 * first frames are coded both ways from the same state, on as a new block with the
 * candidate's hierarchy (a second codec state forked from the first: rpl_codec_fork()) and
 * on in the open block, and the cheaper at equal error is kept: the cut when its bytes,
 * transition and BLCK included, scaled by how its normal and position errors over those
 * frames differ (the rate-distortion slopes), are fewer. A refused candidate's frames join the open block, whose
 * hierarchy stays; a later candidate's transition is coded from the open block's hierarchy.
 * Every frame is coded once for good, and, within the trials, once more the other way.
 * Every frame coded, either way, is checked (encode/framecheck.h): one the stream keeps that
 * fails makes the encode fail (RPL_ERR_RANGE); a cut whose frame fails is not taken (its
 * frames are not the stream's), the open block runs on.
 *
 * What the decoder sees is an ordinary stream: the decisions only choose which blocks it
 * has. Deterministic: the decisions depend on byte counts and on errors summed in a fixed
 * order with exact (IEEE: +, *, /, sqrt) arithmetic.
 *
 * Window coding (the codec config's window W > 0, common/winmodel.h): a block's P-frames go
 * in windows of up to W frames, one FRAM chunk each, whose length the chunk says; a run of
 * frames (a plan block's, a trial's) is cut into windows of W from its first frame, the last
 * one shorter, so that a trial codes the same windows both ways and a refused cut's frames
 * join the open block as whole windows. Each window is analysed band by band over its frames
 * (a pyramid work per frame) and coded by encode/winenc.h. With the window search
 * (cfg.window_search), each window of L = min(W, the frames left) >= 4 frames is chosen by
 * rate between one window and two of L / 2 and L - L / 2: the one window is coded first from
 * the state before it (saved in the state's snapshot holder with rpl_codec_fork()), its
 * coding put aside (the state after it in a second holder, its chunk, its frames'
 * reconstructions and hashes), the state restored and the halves coded; the cheaper at equal
 * error is kept as the trials decide (the halves when their bytes, scaled by how their
 * normal and position errors differ, are 2 % fewer), the one window put back when it wins,
 * so that every searched window is coded twice, never three times. In a trial the open
 * block's search decides each window for both branches: the cut codes the same lengths
 * (each branch searching its own agreed on 91 % of the shared sequences' windows). The
 * decoder takes any window length (docs/bitstream.md "Codec v4"): the format is the same.
 *
 * Memory: the open block's FRAM payloads (and, in a trial, the other branch's with their
 * reconstructions when the caller wants them); with trials or the window search a second
 * codec state, the input's vertex normals of W frames (24 bytes per vertex and frame) and
 * one reconstruction's; with the search two snapshot holders per state (four more codec
 * states) and the one window's reconstructions (12 bytes per vertex and frame of W), state
 * hashes and chunk; with windows W pyramid works. Threads: a coder is used by one thread. */
#ifndef RPL_ENCODE_BLOCKCODE_H
#define RPL_ENCODE_BLOCKCODE_H

#include <stddef.h>
#include <stdint.h>

#include <ripple/encoder.h>
#include <ripple/io.h>

#include "common/codec.h"
#include "common/codec_state.h"
#include "encode/blockplan.h"
#include "encode/coefenc.h"
#include "encode/container_write.h"
#include "encode/framecheck.h"
#include "encode/measure.h"
#include "encode/rangeenc.h"
#include "encode/winenc.h"

/** The settings of a block coder; every pointer is borrowed and must outlive it. */
typedef struct rpl_block_coder_config {
    const rpl_anim *a;             /**< the frames */
    const rpl_hierarchy *h0;       /**< the stream's (HIER) hierarchy */
    const rpl_codec_config *codec; /**< the codec state's constants (the coder block) */
    const rpl_quantizer *q;        /**< every block's steps (n = h0's levels - 1 of them) */
    const rpl_frame_check *check;  /**< every coded frame's, trials' included
                                        (encode/framecheck.h) */
    double deadzone;               /**< of the closed-loop analysis */
    double lambda, max_dev;        /**< the coefficient encoder's (coefenc.h) */
    int trials;                    /**< decide seamless plan blocks by trial encodes */
    int window_search;             /**< windows: choose each window's length by rate */
    uint32_t trial_frames;         /**< frames coded both ways per trial (0: the candidate's
                                        whole plan block), before any extension */
    /** The first frame after f where a random-access block starts (the frame count if
     * none): a trial never runs into one. */
    uint32_t (*next_random_access)(void *user, uint32_t f);
    void *user;
    double diagonal;               /**< the animation's bounding-box diagonal (the normal
                                        error's degenerate-normal threshold) */
    rpl_container_writer *cw;      /**< the stream: chunks are appended */
    size_t indx_at;                /**< where the seek index will go: block offsets are
                                        taken relative to it */
    const rpl_encoder_params *params; /**< reconstruction, state_hashes, progress and
                                        block_report outputs (the rest is not read) */
} rpl_block_coder_config;

/** What the coder did (statistics). */
typedef struct rpl_block_coder_stats {
    uint64_t iframe_bytes;     /**< the first FRAM chunk */
    uint64_t iframes_bytes;    /**< every block's first FRAM chunk */
    uint64_t transition_bytes; /**< every BLCK's own hierarchy or transition */
    uint32_t random_access;    /**< blocks that start with an I-frame */
    double coarse_bits;        /**< band 0 of every kept frame (rpl_rc_enc_bits()) */
    double win_dev;            /**< the largest deviation of a window frame's value from its
                                    closed-loop input, in steps (rpl_win_encode_band()) */
    uint64_t bands[RPL_COEF_NMODES]; /**< P-frame bands per mode, kept frames */
    uint64_t other_basis;      /**< window bands of those in the other basis (winenc.h) */
    uint64_t learned;          /**< windows whose band 0 has a learned basis (winenc.h) */
    uint64_t learned_detail;   /**< window bands >= 1 in a learned basis (winenc.h) */
    uint32_t trials, cuts;     /**< candidates tried, and taken */
    uint32_t refused_cuts;     /**< candidates not taken because a frame of the cut failed
                                    the checks (encode/framecheck.h) */
    uint64_t trial_frames;     /**< frames coded in trials (each twice) */
    uint32_t searches, splits; /**< window search: windows decided, and cut in two */
} rpl_block_coder_stats;

typedef struct rpl_block_coder {
    rpl_block_coder_config cfg;
    rpl_codec cs[2];           /**< cs[cur] codes the stream; the other a trial's cut */
    rpl_coef_encoder ce[2];
    rpl_win_encoder we[2];     /**< window coding (the codec config's window > 0) */
    rpl_pyramid_work *ww;      /**< window: a work per frame of a window (W), either state's */
    uint32_t nww;
    int cur, have_alt;
    int searching;             /**< a window search's candidate is being coded: no progress */
    rpl_codec snap[2];         /**< window search: snap[i] holds cs[i]'s state before the
                                    frames it decides (rpl_codec_fork() both ways) */
    rpl_codec kept[2];         /**< and kept[i] its state after the one window while the
                                    halves are tried */
    int have_snap[2], have_kept[2];
    double last_bpf[2];        /**< window search: the bytes per frame of the last window
                                    chunk (or two halves) cs[i] coded (0: none yet) */
    /** The window search's one window while the halves are tried: what its coding left
     * (so that it need not be coded again when it wins) */
    struct rpl_window_aside {
        int on;                /**< its frames are being coded: end_frame() records them */
        uint32_t f, n;         /**< its first frame, and the frames recorded */
        float *rec;            /**< W * 3 * nverts: their reconstructions */
        uint64_t *hash;        /**< 2 W: their state hashes (params->state_hashes) */
        uint8_t *chunk;        /**< its chunk's payload */
        size_t size, cap;
        struct rpl_run_mark {
            uint32_t n, nchunks;
            size_t size;
            uint64_t iframes_bytes;
            double coarse_bits, sq_err, angle, win_dev;
            uint64_t bands[RPL_COEF_NMODES], other_basis, learned, learned_detail;
        } after;               /**< the run's counters after it */
    } aside;
    rpl_rc_enc e;
    /* the open block */
    int open;
    uint32_t index, first_frame, frames;
    uint8_t kind, weights;
    const rpl_hierarchy *h;    /**< its hierarchy (borrowed from the plan; h0 for STREAM) */
    const rpl_hierarchy *prev; /**< the hierarchy of the block before it */
    uint8_t *tail;             /**< its BLCK tail: own hierarchy or transition */
    size_t tail_size;
    uint64_t swaps, rep_changes, teleports;
    /* frames kept until their block ends: run[cur] the open block's, the other a trial's;
     * a chunk (FRAM) is one frame or a window of frames */
    struct rpl_frame_run {
        uint8_t *data;
        size_t size, cap;
        size_t *end;           /**< chunk i's payload ends at data[end[i]] */
        uint32_t nchunks, ccap;
        uint32_t n, ncap;      /**< frames, and room for their hashes */
        uint64_t *hash;        /**< 2 per frame, when params->state_hashes */
        float *rec;            /**< a trial's reconstructions (3 * nverts per frame) */
        uint32_t rec_cap;
        uint64_t iframes_bytes;
        double coarse_bits, win_dev;
        double sq_err, angle;  /**< a trial's frames: sums of the squared position errors and
                                    of the vertex normal angles (degrees), as the metrics */
        uint64_t bands[RPL_COEF_NMODES], other_basis, learned, learned_detail;
    } run[2];
    uint32_t next_frame;       /**< the first frame no block holds yet */
    double *vn0, *vn1;         /**< trials, window search: the input's unit normals per slot
                                    (rpl_measure_unit(), RPL_MEASURE_STRIDE * nverts; nvn0
                                    slots, frame f in f % nvn0) and a reconstruction's
                                    scratch (vn1, as many) */
    rpl_measure_sq_err_fn measure_sq_err; /**< encode/measure.h's versions for this CPU */
    rpl_measure_unit_fn measure_unit;
    rpl_measure_chords_fn measure_chords;
    uint32_t *vn0_frame;       /**< each slot's frame (UINT32_MAX: none yet) */
    uint32_t nvn0;             /**< slots: W (the animation's frames when fewer), else 1 */
    rpl_block_entry *blocks;   /**< one per stream block (room for one per frame); offsets
                                    from indx_at */
    uint32_t nblocks;
    rpl_block_coder_stats stats;
} rpl_block_coder;

/** Starts bc on cfg (copied; its pointers borrowed): the codec state on cfg->h0 (and, with
 * trials, a second one). RPL_OK, RPL_ERR_INVALID_ARG, RPL_ERR_NOMEM (bc then holds nothing
 * to free, but rpl_block_coder_free() is harmless). */
int rpl_block_coder_init(rpl_block_coder *bc, const rpl_block_coder_config *cfg,
                         rpl_diag *diag);

/** Codes plan block pb, the next one (plan order; checked by the caller: it starts where the
 * last one ended and has h0's level sizes): a new stream block, or with trials a seamless
 * candidate decided by trial (the chunks of a block are written once it ends). RPL_OK or an
 * error (diag says; the coder must then only be freed). */
int rpl_block_coder_add(rpl_block_coder *bc, const rpl_plan_block *pb, rpl_diag *diag);

/** Ends the last block (writes it). RPL_OK or an error. */
int rpl_block_coder_finish(rpl_block_coder *bc, rpl_diag *diag);

/** Frees everything bc holds; a zeroed coder is fine. */
void rpl_block_coder_free(rpl_block_coder *bc);

#endif
