/* Internal (encoder side): analysis, the inverse of rpl_pyramid_synthesize(): a frame's
 * positions to the coarsest level's positions and the detail vectors (layout and modes in
 * common/pyramid.h). */
#ifndef RPL_ENCODE_ANALYSIS_H
#define RPL_ENCODE_ANALYSIS_H

#include "common/pyramid.h"

/** Analyses one frame: xyz is 3 * levels[0].nverts floats (input vertex order), coef receives
 * rpl_pyramid_ncoef(p, mode) 3-vectors. Each level's σ is computed from that level's true
 * positions, which synthesis reproduces, so synthesize(analyze(x)) == x up to rounding.
 * frames, when not NULL, receives the local frame of every detail (9 doubles per coefficient,
 * the coarsest block left untouched): on the unedited geometry these are the canonical frames
 * F^c that editing keeps (paper §3.1, §4.1). No allocation; uses w's buffers. */
void rpl_pyramid_analyze(const rpl_pyramid *p, rpl_pyramid_work *w, rpl_pyramid_mode mode,
                         const float *xyz, double *coef, double *frames);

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
