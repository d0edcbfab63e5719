/* Internal: small AVX2 helpers shared by the kernels that work on a vertex as one vector of
 * (x, y, z, 0) doubles (common/kernels_vec.c's normals, encode/measure.c, encode/decimate.c).
 * Each is the scalar reference's arithmetic lane by lane, in its order (the project builds
 * with -ffp-contract=off and these without FMA), so the callers keep the same bits.
 *
 * Only with RPL_KERNELS_AVX2 (common/kernels.h); the functions carry the avx2 target
 * attribute and are called from functions that carry it too. */
#ifndef RPL_COMMON_AVX2_INLINE_H
#define RPL_COMMON_AVX2_INLINE_H

#include "common/kernels.h"

#if RPL_KERNELS_AVX2
#include <immintrin.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#define RPL_AVX2_INLINE static inline __attribute__((always_inline, target("avx2")))

/* The first three floats of p as (x, y, z, 0) in double: 8 + 4 bytes (never past p + 3). */
RPL_AVX2_INLINE __m256d rpl_avx2_load3f(const float *p)
{
    double xy; /* (memcpy: p is only float-aligned) */
    memcpy(&xy, p, sizeof xy);
    __m128 v = _mm_castpd_ps(_mm_set_sd(xy));
    v = _mm_insert_ps(v, _mm_load_ss(p + 2), 0x20);
    return _mm256_cvtps_pd(v);
}

/* The triangle normal (u1 v2 - u2 v1, u2 v0 - u0 v2, u0 v1 - u1 v0, 0 - 0) of u = p1 - p0,
 * v = p2 - p0, from lane rotations: the reference's cross product (common/vec3.h's cross3(),
 * normals.c) lane by lane. */
RPL_AVX2_INLINE __m256d rpl_avx2_tri_normal(__m256d p0, __m256d p1, __m256d p2)
{
    const __m256d u = _mm256_sub_pd(p1, p0), w = _mm256_sub_pd(p2, p0);
    /* (y, z, x, 0) and (z, x, y, 0) */
    const __m256d u_yzx = _mm256_permute4x64_pd(u, 0xC9), u_zxy = _mm256_permute4x64_pd(u, 0xD2);
    const __m256d w_yzx = _mm256_permute4x64_pd(w, 0xC9), w_zxy = _mm256_permute4x64_pd(w, 0xD2);
    return _mm256_sub_pd(_mm256_mul_pd(u_yzx, w_zxy), _mm256_mul_pd(u_zxy, w_yzx));
}

/* rpl_vertex_normals() (common/normals.h: each triangle's normal added to its corners' sums
 * in triangle order) with 4 doubles a vertex in vn (the fourth 0). */
RPL_AVX2_INLINE void rpl_avx2_vertex_normals4(const uint32_t *tris, uint32_t ntris,
                                              uint32_t nverts, const float *pos, double *vn)
{
    const __m256d zero = _mm256_setzero_pd();
    for (uint32_t v = 0; v < nverts; v++)
        _mm256_storeu_pd(vn + 4 * (size_t)v, zero);
    for (uint32_t t = 0; t < ntris; t++) {
        const uint32_t *tr = tris + 3 * (size_t)t;
        const __m256d n = rpl_avx2_tri_normal(rpl_avx2_load3f(pos + 3 * (size_t)tr[0]),
                                              rpl_avx2_load3f(pos + 3 * (size_t)tr[1]),
                                              rpl_avx2_load3f(pos + 3 * (size_t)tr[2]));
        for (int c = 0; c < 3; c++) {
            double *a = vn + 4 * (size_t)tr[c];
            _mm256_storeu_pd(a, _mm256_add_pd(_mm256_loadu_pd(a), n));
        }
    }
}

/* a0 b0 + a1 b1 + a2 b2 in the reference's order ((a0 b0 + a1 b1) + a2 b2; lane 3 unread). */
RPL_AVX2_INLINE double rpl_avx2_dot3(__m256d a, __m256d b)
{
    const __m256d sq = _mm256_mul_pd(a, b);
    const __m128d lo = _mm256_castpd256_pd128(sq), hi = _mm256_extractf128_pd(sq, 1);
    return _mm_cvtsd_f64(_mm_add_sd(_mm_add_sd(lo, _mm_unpackhi_pd(lo, lo)), hi));
}
#endif

#endif
