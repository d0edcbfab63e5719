/* Internal: the encoder's side of window coding (common/winmodel.h): for one band of a
 * window of L frames, the choice of the band's mode and rate-distortion optimised
 * quantisation of the transform coefficients, coded at once into the window's range coder.
 *
 * Per coefficient and mode, each entry's residual trajectory d_t = u_t - pred_t (in steps)
 * goes through the forward transform (common/wintransform.h) to D_k; each D_k is quantised
 * to the candidate among round(D_k) and its neighbour towards 0 (when |D_k - r| <= max_dev)
 * minimising (D_k - r)^2 + lambda bits(r), frequency by frequency (the context of a
 * frequency depends on the value chosen for the one before); then the coefficient's top is
 * the candidate 0 .. its natural top (groups above it zeroed, allowed when every zeroed
 * |D_k| <= max_dev) of least total cost, its top bins included. The band's mode is the one
 * of least estimated cost (contexts frozen); the coding pass then decides again with the
 * live contexts. The orthonormal transform makes the squared error in the transform domain
 * the squared error over the window's frames (up to the table's rounding). Band 0 of a v5
 * stream may also take a basis learned from the window (learn > 0: the KLT of its
 * neighbour-predicted residual trajectories, r = 1 .. learn vectors each estimated, the
 * basis's bits included, against the best fixed one, where the KLT's eigenvalues show
 * it can pay: encode/winklt.h; docs/bitstream.md "Codec v5"); from codec v7 on, so may each
 * detail band of enough coefficients (learn_detail > 0: the KLT of its residual
 * trajectories, each damped by its energy: rpl_win_cov_damped(); "Codec v7"). No
 * allocation per window (the trajectories grow a buffer when a band grows). */
#ifndef RPL_ENCODE_WINENC_H
#define RPL_ENCODE_WINENC_H

#include <stddef.h>
#include <stdint.h>

#include "common/coefmodel.h"
#include "common/winmodel.h"
#include "encode/bitcost.h"
#include "encode/rangeenc.h"
#include "encode/winforward.h"

typedef struct rpl_win_encoder {
    rpl_win_model *wm;   /**< the codec state's window model (borrowed) */
    rpl_coef_model *m;   /**< its coefficient model: the frames before the window (borrowed) */
    rpl_rc_enc *rc;      /**< the window's coder (borrowed) */
    double lambda;       /**< bits to squared steps */
    double max_dev;      /**< >= 0.5: the largest |D_k - c_k| allowed, in steps */
    uint64_t bands[RPL_COEF_NMODES]; /**< window bands coded per mode (statistics) */
    uint64_t other_basis;            /**< window bands coded in the basis their mode does
                                          not have in codec v4 (statistics) */
    uint64_t nz, nz_top; /**< nonzero residuals coded in bands >= 1, and those of them in the
                              window's highest frequency group (statistics: the window
                              search's cue, encode/blockcode.c) */
    uint32_t learn;      /**< the most vectors of band 0's learned basis (0: v5's fixed
                              bases only; at most RPL_WIN_LEARN_MAX) */
    uint64_t learned;    /**< windows whose band 0 was coded in a learned basis (statistics) */
    uint32_t learn_detail; /**< the most vectors of a detail band's learned basis (0: none;
                                used only where the stream is v7: rpl_win_learn_ok()) */
    uint64_t learned_detail; /**< window bands >= 1 coded in a learned basis (statistics) */
    double *traj;        /**< ntraj * 3 * RPL_WIN_MAX: a band's residual trajectories while
                              its basis is learned (band 0's all, a detail band's sample:
                              grown to the largest, rarely) */
    size_t ntraj;
    uint8_t *saved;      /**< ncoef: a band's tops while its modes are estimated */
    rpl_win_traj3 *dc;   /**< ndc: the band's first estimate's transform coefficients D (and
                              pc its predictions, 3 RPL_WIN_MAX each) by index in the band,
                              which its coding reads again when it codes the same mode and
                              fixed basis (winenc.c; grown to the largest band, at most
                              RPL_WIN_DC_MAX; NULL: none, the same choices) */
    int32_t *pc;
    size_t ndc;
    size_t dc_n;         /**< the entries of dc valid for this band (0: none) */
    unsigned dc_mode, dc_kind; /**< their mode and basis kind */
    rpl_bitcost bc;
    rpl_win_forward3_fn forward3;           /**< the CPU's fastest (winforward.h) */
    rpl_win_ftable ft[RPL_WIN_TABLES];      /**< wm->basis transposed: the fixed ones once per
                                                 length, the learned one per candidate */
} rpl_win_encoder;

/** Starts we (zeroed first) on the codec state's models. RPL_OK or RPL_ERR_NOMEM (one array
 * of a byte per coefficient). */
int rpl_win_encoder_init(rpl_win_encoder *we, rpl_win_model *wm, rpl_coef_model *m,
                         double lambda, double max_dev);
/** Frees what we owns; NULL and a zeroed encoder are ignored. */
void rpl_win_encoder_free(rpl_win_encoder *we);

/** Band b of the window (wm->len = L frames): u[t] holds frame t's 3 * count values in
 * units of the window quantiser's steps (fixed-point: 2^RPL_WIN_FRAC per step); decides,
 * codes into we->rc, and writes frame t's reconstructed values (fixed-point) into out[t].
 * Bands must come in order 0 .. n for each window. Returns the largest |out - u| over the
 * band's values, in steps (the frame quantiser's: what bounds the vertex error as
 * max_deviation does for frames coded on their own; the transform-domain deviation alone
 * does not bound it, since a frame's value sums up to L coefficients' deviations). */
double rpl_win_encode_band(rpl_win_encoder *we, uint32_t b, const double *const *u,
                           size_t count, int32_t *const *out);

#endif
