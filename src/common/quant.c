/* Closed-loop quantised analysis, shared by the encoder and the decoder (the decoder
 * re-analyses its decoded I-frame to predict the next frame); see quant.h. */
#include "common/quant.h"

#include <math.h>
#include <string.h>

int32_t rpl_quantize(double v, double s, double z)
{
    double a = floor(fabs(v) / s + 0.5 - z);
    if (!(a < (double)RPL_QUANT_MAX)) /* also NaN: clamps; the caller counts it */
        a = (double)RPL_QUANT_MAX;
    if (a < 0)
        a = 0;
    int32_t m = (int32_t)a;
    return v < 0 ? -m : m;
}

uint64_t rpl_pyramid_analyze_quantized(const rpl_pyramid *p, rpl_pyramid_work *w,
                                       const rpl_quantizer *q, double deadzone,
                                       const float *xyz, int32_t *qc, double *recon)
{
    /* the default band quantiser is this function's dead-zone rounding: |v| / s and
     * |v / s| / 1 are the same double, so the bits are those of the original loop */
    return rpl_pyramid_analyze_banded(p, w, q, deadzone, xyz, NULL, NULL, qc, recon);
}

/* The default band quantiser: plain dead-zone rounding (none on the coarsest positions). */
static void deadzone_band(double z, uint32_t band, const double *u, size_t count, int32_t *q)
{
    const double zz = band == 0 ? 0.0 : z;
    for (size_t i = 0; i < 3 * count; i++)
        q[i] = rpl_quantize(u[i], 1.0, zz);
}

size_t rpl_analysis_band_values(const rpl_pyramid *p, rpl_pyramid_work *w,
                                const rpl_quantizer *q, const float *xyz, uint32_t b)
{
    const uint32_t n = p->nlevels - 1;
    const size_t stride = p->stride; /* of the work's level arrays (pyramid.h, Layout) */
    double *u = w->tmp;
    if (b == 0) {
        const rpl_level *C = &p->h->levels[n];
        for (uint32_t v = 0; v < C->nverts; v++)
            for (int c = 0; c < 3; c++)
                u[3 * (size_t)v + c] = xyz[3 * (size_t)C->vid[v] + c] / q->coarse_step;
        return C->nverts;
    }
    const uint32_t k = n - b + 1; /* band b: the details of level k - 1 */
    const rpl_level *F = &p->h->levels[k - 1];
    double *fine = w->x[k - 1];
    rpl_pyramid_subdivide(p, k, RPL_MODE_WAVELET, w->x[k], fine, w->tmp);
    const rpl_frame_stencil *S = &p->stencil[k - 1];
    const uint32_t *odd = p->odd[k - 1], nodd = p->nodd[k - 1];
    const double sn = q->step[k - 1], st = q->tangent_ratio * q->step[k - 1];
    const double *sc = rpl_pyramid_step_scale(p, k - 1);
    const int tangent = p->params.shape.tangent;
    /* a detail's local coordinates depend on its own σ position and frame only, so the
     * whole band is known before any of it is quantised; the frames are kept in w->frames
     * when there is one (else computed again by rpl_analysis_band_apply()) */
    double *fr = w->frames;
    if (fr)
        p->kern.frames_compute(S, fine, fr);
    for (uint32_t i = 0; i < nodd; i++) {
        const float *t = xyz + 3 * (size_t)F->vid[odd[i]];
        double truth[3] = {t[0], t[1], t[2]}, d[3], fl[9];
        double *f = fr ? fr + 9 * (size_t)i : fl;
        if (!fr)
            rpl_frame_of(S, fine, i, f);
        rpl_frame_to_local(truth, fine + stride * odd[i], f, d);
        double ei, et; /* entry i's steps */
        rpl_shape_steps_at(sn, st, sc, i, tangent, &ei, &et);
        u[3 * (size_t)i] = d[0] / ei;
        u[3 * (size_t)i + 1] = d[1] / et;
        u[3 * (size_t)i + 2] = d[2] / et;
    }
    return nodd;
}

/* Entry i's steps (*ei, *et: sn, st, or the shaped level's, scale sc) and how many of its
 * quantised values qi are clamped. */
static inline uint64_t entry_steps(const int32_t *qi, double sn, double st, const double *sc,
                                   uint32_t i, int tangent, double *ei, double *et)
{
    uint64_t clamped = 0;
    for (int c = 0; c < 3; c++)
        clamped += qi[c] == RPL_QUANT_MAX || qi[c] == -RPL_QUANT_MAX;
    rpl_shape_steps_at(sn, st, sc, i, tangent, ei, et);
    return clamped;
}

#if RPL_KERNELS_AVX2
#include <immintrin.h>

/* rpl_analysis_band_apply()'s loop with the frames kept (fr, 9 doubles an entry) and 4
 * doubles a vertex: each entry's global detail g = (d0 f0..2 + d1 f3..5) + d2 f6..8 as one
 * vector, lane by lane rpl_frame_local_to_global()'s sums in its order, the fourth lane 0.
 * Returns the values clamped. */
__attribute__((target("avx2"))) static uint64_t
apply_frames_avx2(const double *fr, const int32_t *qb, uint32_t nodd, double sn, double st,
                  const double *sc, int tangent, double *u)
{
    const __m256i m3 = _mm256_set_epi64x(0, -1, -1, -1);
    const __m256d zero = _mm256_setzero_pd();
    uint64_t clamped = 0;
    for (uint32_t i = 0; i < nodd; i++) {
        const int32_t *qi = qb + 3 * (size_t)i;
        double ei, et;
        clamped += entry_steps(qi, sn, st, sc, i, tangent, &ei, &et);
        const double *f = fr + 9 * (size_t)i;
        const __m256d f0 = _mm256_loadu_pd(f), f1 = _mm256_loadu_pd(f + 3),
                      f2 = _mm256_maskload_pd(f + 6, m3);
        const __m256d d0 = _mm256_set1_pd((double)qi[0] * ei),
                      d1 = _mm256_set1_pd((double)qi[1] * et),
                      d2 = _mm256_set1_pd((double)qi[2] * et);
        const __m256d g = _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(d0, f0), _mm256_mul_pd(d1, f1)), _mm256_mul_pd(d2, f2));
        _mm256_storeu_pd(u + 4 * (size_t)i, _mm256_blend_pd(g, zero, 0x8));
    }
    return clamped;
}
#endif

uint64_t rpl_analysis_band_apply(const rpl_pyramid *p, rpl_pyramid_work *w,
                                 const rpl_quantizer *q, uint32_t b, const int32_t *qb)
{
    const uint32_t n = p->nlevels - 1;
    const size_t stride = p->stride;
    uint64_t clamped = 0;
    if (b == 0) {
        const rpl_level *C = &p->h->levels[n];
        for (size_t i = 0; i < 3 * (size_t)C->nverts; i++) {
            clamped += qb[i] == RPL_QUANT_MAX || qb[i] == -RPL_QUANT_MAX;
            w->x[n][stride * (i / 3) + i % 3] = (double)qb[i] * q->coarse_step;
        }
        return clamped;
    }
    const uint32_t k = n - b + 1;
    double *fine = w->x[k - 1];
    const rpl_frame_stencil *S = &p->stencil[k - 1];
    const uint32_t *odd = p->odd[k - 1], nodd = p->nodd[k - 1];
    const double sn = q->step[k - 1], st = q->tangent_ratio * q->step[k - 1];
    const double *fr = w->frames;
    const double *sc = rpl_pyramid_step_scale(p, k - 1);
    const int tangent = p->params.shape.tangent;
    double *u = w->tmp;
    /* the band's values in tmp are used up: the global details go there (without w->frames
     * each frame again from σ, which no detail has touched yet: the same bits), then are
     * added */
#if RPL_KERNELS_AVX2
    if (fr && stride == 4 && (rpl_cpu_flags() & ~p->params.kernels_off & RPL_CPU_AVX2)) {
        clamped += apply_frames_avx2(fr, qb, nodd, sn, st, sc, tangent, u);
        p->kern.add_details(fine, odd, nodd, u);
        return clamped;
    }
#endif
    for (uint32_t i = 0; i < nodd; i++) {
        const int32_t *qi = qb + 3 * (size_t)i;
        double ei, et;
        clamped += entry_steps(qi, sn, st, sc, i, tangent, &ei, &et);
        double fl[9], dq[3] = {(double)qi[0] * ei, (double)qi[1] * et, (double)qi[2] * et};
        const double *f = fr ? fr + 9 * (size_t)i : fl;
        if (!fr)
            rpl_frame_of(S, fine, i, fl);
        double *g = u + stride * i; /* (u[3 j ..], j <= i, already read) */
        rpl_frame_local_to_global(f, dq, g);
        if (stride == 4)
            g[3] = 0.0;
    }
    p->kern.add_details(fine, odd, nodd, u);
    return clamped;
}

/* Entries a fused band decides at a time (their frames on the stack: 4.6 KiB). */
#define FUSED_CHUNK 64

/* Entry i of a fused band (below) with its frame f: its detail quantised into out, its
 * global form into u; returns its values clamped. */
static inline uint64_t entry_deadzone(uint32_t i, const double *f, const rpl_level *F,
                                      const uint32_t *odd, const double *fine, size_t stride,
                                      const float *xyz, double sn, double st, const double *sc,
                                      int tangent, double deadzone, int32_t *out, double *u)
{
    const float *t = xyz + 3 * (size_t)F->vid[odd[i]];
    double truth[3] = {t[0], t[1], t[2]}, d[3];
    rpl_frame_to_local(truth, fine + stride * odd[i], f, d);
    double ei, et; /* entry i's steps, as rpl_analysis_band_values() forms them */
    rpl_shape_steps_at(sn, st, sc, i, tangent, &ei, &et);
    int32_t *qi = out + 3 * (size_t)i;
    qi[0] = rpl_quantize(d[0] / ei, 1.0, deadzone);
    qi[1] = rpl_quantize(d[1] / et, 1.0, deadzone);
    qi[2] = rpl_quantize(d[2] / et, 1.0, deadzone);
    uint64_t clamped = 0;
    for (int c = 0; c < 3; c++)
        clamped += qi[c] == RPL_QUANT_MAX || qi[c] == -RPL_QUANT_MAX;
    double dq[3] = {(double)qi[0] * ei, (double)qi[1] * et, (double)qi[2] * et};
    double *g = u + stride * i;
    rpl_frame_local_to_global(f, dq, g);
    if (stride == 4)
        g[3] = 0.0;
    return clamped;
}

/* Band b >= 1 with the dead-zone rounding and no frame array (the decoder's re-analysis of
 * an I-frame, a seamless start): rpl_analysis_band_values(), deadzone_band() and
 * rpl_analysis_band_apply() in one pass, each local frame computed once instead of twice and
 * each detail's global form written as soon as it is decided (into tmp, from σ, which no
 * detail touches before add_details): the same bits. A shaped level (v8 and later) takes
 * each entry's steps by rpl_shape_steps() as those two do: d / ei quantised with step 1,
 * q ei back. Returns the values clamped; *count the band's entries. */
static uint64_t band_deadzone_fused(const rpl_pyramid *p, rpl_pyramid_work *w,
                                    const rpl_quantizer *q, double deadzone, const float *xyz,
                                    uint32_t b, int32_t *out, size_t *count)
{
    const uint32_t n = p->nlevels - 1;
    const size_t stride = p->stride;
    const uint32_t k = n - b + 1;
    const rpl_level *F = &p->h->levels[k - 1];
    double *fine = w->x[k - 1], *u = w->tmp;
    rpl_pyramid_subdivide(p, k, RPL_MODE_WAVELET, w->x[k], fine, w->tmp);
    const rpl_frame_stencil *S = &p->stencil[k - 1];
    const uint32_t *odd = p->odd[k - 1], nodd = p->nodd[k - 1];
    const double sn = q->step[k - 1], st = q->tangent_ratio * q->step[k - 1];
    const double *sc = rpl_pyramid_step_scale(p, k - 1);
    const int tangent = p->params.shape.tangent;
    uint64_t clamped = 0;
    /* the frames a chunk at a time by the vector kernels (in the batches' order; each
     * entry's values depend on its own frame only) */
    double fr[9 * FUSED_CHUNK];
    const uint32_t *off = S->boff, nb = 4 * S->nbatch;
    for (uint32_t j0 = 0, cnt = 0; j0 < nodd; j0 += cnt) {
        const uint32_t end = j0 < nb ? nb : nodd;
        cnt = end - j0 < FUSED_CHUNK ? end - j0 : FUSED_CHUNK;
        p->kern.frames_chunk(S, fine, j0, cnt, &off, fr);
        for (uint32_t j = 0; j < cnt; j++)
            clamped += entry_deadzone(S->order[j0 + j], fr + 9 * (size_t)j, F, odd, fine,
                                      stride, xyz, sn, st, sc, tangent, deadzone, out, u);
    }
    p->kern.add_details(fine, odd, nodd, u);
    *count = nodd;
    return clamped;
}

uint64_t rpl_pyramid_analyze_banded(const rpl_pyramid *p, rpl_pyramid_work *w,
                                    const rpl_quantizer *q, double deadzone, const float *xyz,
                                    rpl_band_quantizer fn, void *user, int32_t *qc,
                                    double *recon)
{
    const uint32_t n = p->nlevels - 1;
    const size_t stride = p->stride;
    uint64_t clamped = 0;
    int32_t *out = qc;
    for (uint32_t b = 0; b <= n; b++) {
        if (b > 0 && !fn && !w->frames) {
            size_t count = 0;
            clamped += band_deadzone_fused(p, w, q, deadzone, xyz, b, out, &count);
            out += 3 * count;
            continue;
        }
        const size_t count = rpl_analysis_band_values(p, w, q, xyz, b);
        if (fn)
            fn(user, b, w->tmp, count, out);
        else
            deadzone_band(deadzone, b, w->tmp, count, out);
        clamped += rpl_analysis_band_apply(p, w, q, b, out);
        out += 3 * count;
    }
    if (recon) {
        const double *x = w->x[0];
        for (size_t i = 0; i < 3 * (size_t)p->h->levels[0].nverts; i++)
            recon[i] = x[stride * (i / 3) + i % 3];
    }
    return clamped;
}
