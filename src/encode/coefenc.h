/* Internal: the encoder's side of the coefficient coding of codec v2 (common/coefmodel.h):
 * rate-distortion optimised quantisation and the per-band choice of the prediction mode, made while the closed-loop analysis runs (quant.h, rpl_pyramid_analyze_banded
 * calls rpl_coef_encode_band once per band) and coded at once into the frame's range coder.
 *
 * For each entry with prediction p (common/coefmodel.h, rpl_coef_pred) and value u (in
 * step units), the residual r is the candidate among round(u - p) and the integer next to it
 * towards 0 minimising (u - p - r)^2 + lambda * bits(r), bits from the live adaptive contexts
 * (-log2 of the model probabilities), subject to |u - p - r| <= max_dev, which bounds the
 * error of every coefficient by max_dev steps. A band's mode (intra, delta, linear, long) is
 * the one whose estimated cost (the same sum, contexts frozen) is smallest. The codec state
 * ends each frame (rpl_codec_end_frame()). lambda = 0 and max_dev = 0.5 is plain
 * rounding. */
#ifndef RPL_ENCODE_COEFENC_H
#define RPL_ENCODE_COEFENC_H

#include <stdint.h>

#include "common/coefmodel.h"
#include "encode/bitcost.h"
#include "encode/rangeenc.h"

typedef struct rpl_coef_encoder {
    rpl_coef_model *m;   /**< the codec state's model (borrowed, common/codec_state.h) */
    rpl_rc_enc *rc;      /**< the frame's coder (borrowed) */
    int iframe;          /**< coding the block's first frame */
    double lambda;       /**< bits to squared steps */
    double max_dev;      /**< >= 0.5: the largest |u - q| allowed, in steps */
    uint64_t bands[RPL_COEF_NMODES]; /**< P-frame bands coded per mode (statistics) */
    rpl_bitcost bc;      /**< the bit-cost table */
} rpl_coef_encoder;

/** Starts ce (zeroed first) on model m (borrowed: the codec state's) and builds the cost
 * table. Allocates nothing. */
void rpl_coef_encoder_init(rpl_coef_encoder *ce, rpl_coef_model *m, double lambda,
                           double max_dev);

/** The rpl_band_quantizer of the encoder (user = the rpl_coef_encoder): decides band b's
 * quantised values q from u and codes them into ce->rc. Bands must come in order 0 .. n for
 * each frame; set ce->iframe and ce->rc before the frame. */
void rpl_coef_encode_band(void *user, uint32_t b, const double *u, size_t count, int32_t *q);

#endif
