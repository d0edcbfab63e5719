/* Internal: quantisation of wavelet-mode coefficients (the quantiser itself is
 * rpl_quantizer in common/pyramid.h). Shared by the encoder (closed-loop analysis of every
 * frame) and the decoder, which re-analyses its decoded I-frame in the block's pyramid to
 * predict the next frame. Deterministic: the same operations in the same order on both
 * sides (-ffp-contract=off), so both get the same integers bit for bit. */
#ifndef RPL_COMMON_QUANT_H
#define RPL_COMMON_QUANT_H

#include <stdint.h>

#include "common/pyramid.h"

/** Dead-zone uniform quantisation of v with step s: sign(v) floor(|v| / s + 1/2 - z), clamped
 * to +-RPL_QUANT_MAX. z = 0 rounds to nearest; 0 <= z < 1/2 widens the zero bin. The error is
 * at most s (1/2 + z) unless clamped. */
int32_t rpl_quantize(double v, double s, double z);

/** Closed-loop quantised analysis of one frame in wavelet mode: each level's σ is computed
 * from the *reconstructed* coarser level, exactly as the decoder will, so the error of every
 * vertex is only its own quantisation error: |x - x^| <= sqrt(3)/2 coarse_step on the
 * coarsest level, and <= (1/2 + z) sqrt(step_k^2 + 2 (tangent_ratio step_k)^2) for a detail
 * of level k (no accumulation across levels). qc receives rpl_pyramid_ncoef(p, WAVELET) int32
 * triples; recon (3 * nverts doubles, may be NULL) the decoder's reconstruction, bit for bit.
 * Returns the number of clamped values (0 when the steps suit the data). No allocation. */
uint64_t rpl_pyramid_analyze_quantized(const rpl_pyramid *p, rpl_pyramid_work *w,
                                       const rpl_quantizer *q, double deadzone,
                                       const float *xyz, int32_t *qc, double *recon);

#endif
