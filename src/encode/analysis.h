/* Internal (encoder side): analysis, the inverse of rpl_pyramid_synthesize(): a frame's
 * positions to the coarsest level's positions and the detail vectors (layout and modes in
 * common/pyramid.h). */
#ifndef RPL_ENCODE_ANALYSIS_H
#define RPL_ENCODE_ANALYSIS_H

#include "common/pyramid.h"
#include "common/quant.h" /* rpl_quantize, rpl_pyramid_analyze_quantized */

/** Analyses one frame: xyz is 3 * levels[0].nverts floats (input vertex order), coef receives
 * rpl_pyramid_ncoef(p, mode) 3-vectors. Each level's σ is computed from that level's true
 * positions, which synthesis reproduces, so synthesize(analyze(x)) == x up to rounding.
 * frames, when not NULL, receives the local frame of every detail (9 doubles per coefficient,
 * the coarsest block left untouched): on the unedited geometry these are the canonical frames
 * F^c that editing keeps (paper §3.1, §4.1). No allocation; uses w's buffers. */
void rpl_pyramid_analyze(const rpl_pyramid *p, rpl_pyramid_work *w, rpl_pyramid_mode mode,
                         const float *xyz, double *coef, double *frames);

#endif
