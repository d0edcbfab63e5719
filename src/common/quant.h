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

/** A band quantiser (codec v2, common/coefmodel.h bands): turns the count coefficients of
 * band b, given as 3 * count values in units of their steps (u = value / step, the step of
 * their level and component), into 3 * count integers in [-RPL_QUANT_MAX, RPL_QUANT_MAX].
 * Called once per band, coarsest first; the encoder's coder decides and codes there. */
typedef void (*rpl_band_quantizer)(void *user, uint32_t band, const double *u, size_t count,
                                   int32_t *q);

/** rpl_pyramid_analyze_quantized() with the quantisation decisions left to fn: the same
 * closed loop (each level's σ from the reconstructed coarser level), the same arithmetic, so
 * the decoder's synthesis of qc reproduces recon bit for bit whatever fn decides. fn NULL:
 * rounding to nearest with dead zone `deadzone` on the details and none on the coarsest
 * positions (then identical to rpl_pyramid_analyze_quantized()). Uses w->tmp for the band's
 * values, then for its global details; the frames are kept in w->frames when the work has
 * them (rpl_pyramid_work_add_frames() for a wavelet_only pyramid), else each is computed
 * twice, before and after fn (memory against time; the same bits). Returns the number of values at +-RPL_QUANT_MAX. No allocation. */
uint64_t rpl_pyramid_analyze_banded(const rpl_pyramid *p, rpl_pyramid_work *w,
                                    const rpl_quantizer *q, double deadzone, const float *xyz,
                                    rpl_band_quantizer fn, void *user, int32_t *qc,
                                    double *recon);

/** The closed loop one band at a time (what rpl_pyramid_analyze_banded() runs, exposed so
 * that an encoder can interleave several frames, each with its own work: a window coder
 * quantises band b of every frame of its window before any frame's band b + 1 is
 * analysed). For b = 0 .. n in order: rpl_analysis_band_values() puts band b's values, in
 * units of their steps (3 per coefficient), into w->tmp and returns its coefficient count;
 * the caller quantises them; rpl_analysis_band_apply() adds the quantised band qb to the
 * work's reconstruction (band 0: the coarsest positions; band b: the details of level
 * n - b) and returns how many of its values are at +-RPL_QUANT_MAX. w->tmp must be left
 * alone between the two calls of a band (it holds the values, then the band's global
 * details). The same bits as rpl_pyramid_analyze_banded(); no allocation. */
size_t rpl_analysis_band_values(const rpl_pyramid *p, rpl_pyramid_work *w,
                                const rpl_quantizer *q, const float *xyz, uint32_t b);
uint64_t rpl_analysis_band_apply(const rpl_pyramid *p, rpl_pyramid_work *w,
                                 const rpl_quantizer *q, uint32_t b, const int32_t *qb);

#endif
