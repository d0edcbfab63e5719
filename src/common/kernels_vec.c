/* The vector kernel sets of kernels.h: kernels_vec.inc instantiated for the build's baseline
 * instruction set and, on x86-64, for AVX2 (function target attributes: the rest of the
 * library keeps the baseline, and rpl_kernels_init() installs the AVX2 set only on a CPU
 * that has it). */
#include "common/avx2_inline.h"
#include "common/kernels.h"
#include "common/shape.h"

#if RPL_KERNELS_VEC

#include <math.h>
#include <string.h>

#if RPL_KERNELS_AVX2
#include <immintrin.h>
#endif

/* The 32-byte vectors of these static functions never cross this file, so the ABI notes
 * GCC and clang give for them without AVX do not apply. */
#pragma GCC diagnostic ignored "-Wpsabi"

/* the kernels' bodies, instantiated with constant arguments */
#define KINLINE inline __attribute__((always_inline))

typedef double v4d __attribute__((vector_size(32)));
typedef int64_t v4l __attribute__((vector_size(32)));
typedef float v4f __attribute__((vector_size(16)));
typedef int32_t v4s __attribute__((vector_size(16)));

/* Lane by lane: the generic instance's square root and transposes. */
static KINLINE v4d sqrt_lanes(v4d v)
{
    v4d r = {sqrt(v[0]), sqrt(v[1]), sqrt(v[2]), sqrt(v[3])};
    return r;
}

#define GATHER_LANES(p0, p1, p2, p3, X, Y, Z)                                                 \
    do {                                                                                      \
        const double *q0_ = (p0), *q1_ = (p1), *q2_ = (p2), *q3_ = (p3);                      \
        X = (v4d){q0_[0], q1_[0], q2_[0], q3_[0]};                                            \
        Y = (v4d){q0_[1], q1_[1], q2_[1], q3_[1]};                                            \
        Z = (v4d){q0_[2], q1_[2], q2_[2], q3_[2]};                                            \
    } while (0)

#define SCATTER_LANES(p0, p1, p2, p3, X, Y, Z)                                                \
    do {                                                                                      \
        double *q_[4] = {(p0), (p1), (p2), (p3)};                                             \
        for (int l_ = 0; l_ < 4; l_++) {                                                      \
            q_[l_][0] = (X)[l_];                                                              \
            q_[l_][1] = (Y)[l_];                                                              \
            q_[l_][2] = (Z)[l_];                                                              \
            q_[l_][3] = 0.0;                                                                  \
        }                                                                                     \
    } while (0)

/* The baseline instance: frames and the small kernels, not σ. At the baseline instruction
 * set a v4d is two halves (SSE2 on x86-64): the frames, four entries side by side, gain
 * (dance: 95 -> 62 ns per vertex-frame), v4d sweeps lose to the scalar C loop (14.4 -> 16.2 ns
 * per vertex-frame and sweep), so σ keeps the C reference there. */
static KINLINE unsigned mask_lanes(v4l ok)
{
    return (ok[0] ? 1u : 0u) | (ok[1] ? 2u : 0u) | (ok[2] ? 4u : 0u) | (ok[3] ? 8u : 0u);
}

#define KFN(f) f##_vec
#define KSIGMA 0
#define KMASK(ok) mask_lanes(ok)
#define KTARGET
#define KSQRT(v) sqrt_lanes(v)
#define KGATHER GATHER_LANES
#define KSCATTER SCATTER_LANES
#include "common/kernels_vec.inc"
#undef KFN
#undef KSIGMA
#undef KMASK
#undef KTARGET
#undef KSQRT
#undef KGATHER
#undef KSCATTER

void rpl_kernels_set_vec(rpl_kernels *k)
{
    set_vec(k);
}

#if RPL_KERNELS_AVX2
/* AVX2: 4x4 transposes of (x, y, z, 0) rows with in-lane unpacks and 128-bit permutes. */
#define GATHER_AVX2(p0, p1, p2, p3, X, Y, Z)                                                  \
    do {                                                                                      \
        __m256d r0_ = _mm256_loadu_pd(p0), r1_ = _mm256_loadu_pd(p1);                         \
        __m256d r2_ = _mm256_loadu_pd(p2), r3_ = _mm256_loadu_pd(p3);                         \
        __m256d t0_ = _mm256_unpacklo_pd(r0_, r1_), t1_ = _mm256_unpackhi_pd(r0_, r1_);       \
        __m256d t2_ = _mm256_unpacklo_pd(r2_, r3_), t3_ = _mm256_unpackhi_pd(r2_, r3_);       \
        X = (v4d)_mm256_permute2f128_pd(t0_, t2_, 0x20);                                      \
        Y = (v4d)_mm256_permute2f128_pd(t1_, t3_, 0x20);                                      \
        Z = (v4d)_mm256_permute2f128_pd(t0_, t2_, 0x31);                                      \
    } while (0)

#define SCATTER_AVX2(p0, p1, p2, p3, X, Y, Z)                                                 \
    do {                                                                                      \
        const __m256d x_ = (__m256d)(X), y_ = (__m256d)(Y), z_ = (__m256d)(Z);               \
        const __m256d o_ = _mm256_setzero_pd();                                               \
        __m256d t0_ = _mm256_unpacklo_pd(x_, y_), t1_ = _mm256_unpackhi_pd(x_, y_);           \
        __m256d t2_ = _mm256_unpacklo_pd(z_, o_), t3_ = _mm256_unpackhi_pd(z_, o_);           \
        _mm256_storeu_pd(p0, _mm256_permute2f128_pd(t0_, t2_, 0x20));                         \
        _mm256_storeu_pd(p1, _mm256_permute2f128_pd(t1_, t3_, 0x20));                         \
        _mm256_storeu_pd(p2, _mm256_permute2f128_pd(t0_, t2_, 0x31));                         \
        _mm256_storeu_pd(p3, _mm256_permute2f128_pd(t1_, t3_, 0x31));                         \
    } while (0)

#define KFN(f) f##_avx2
#define KSIGMA 1
#define KMASK(ok) ((unsigned)_mm256_movemask_pd((__m256d)(ok)))
#define KTARGET __attribute__((target("avx2")))
#define KSQRT(v) ((v4d)_mm256_sqrt_pd((__m256d)(v)))
#define KGATHER GATHER_AVX2
#define KSCATTER SCATTER_AVX2
#include "common/kernels_vec.inc"
#undef KFN
#undef KSIGMA
#undef KMASK
#undef KTARGET
#undef KSQRT
#undef KGATHER
#undef KSCATTER

void rpl_kernels_set_avx2(rpl_kernels *k)
{
    set_avx2(k);
}

/* normals.c: rpl_vertex_normals_unit_c(). Per triangle the reference's normal
 * (u1 v2 - u2 v1, u2 v0 - u0 v2, u0 v1 - u1 v0), u = p1 - p0, v = p2 - p0 in double, as one
 * vector from lane rotations (its fourth lane 0), added to its corners' sums in the same
 * order; then each sum's length sqrt((x x + y y) + z z) and the quotient, rounded to float. */
__attribute__((target("avx2"))) void rpl_vertex_normals_unit_avx2(
    const uint32_t *tris, uint32_t ntris, uint32_t nverts, const float *pos, double *scratch,
    float *out, size_t stride)
{
    double *vn = scratch; /* 4 per vertex */
    rpl_avx2_vertex_normals4(tris, ntris, nverts, pos, vn);
    for (uint32_t v = 0; v < nverts; v++) {
        const __m256d n = _mm256_loadu_pd(vn + 4 * (size_t)v);
        const __m256d sq = _mm256_mul_pd(n, n);
        const __m128d lo = _mm256_castpd256_pd128(sq), hi = _mm256_extractf128_pd(sq, 1);
        const __m128d s = _mm_add_sd(_mm_add_sd(lo, _mm_unpackhi_pd(lo, lo)), hi);
        const double l = _mm_cvtsd_f64(_mm_sqrt_sd(s, s));
        float *o = out + stride * v;
        if (l > 0) {
            const __m128 f = _mm256_cvtpd_ps(_mm256_div_pd(n, _mm256_set1_pd(l)));
            const double xy = _mm_cvtsd_f64(_mm_castps_pd(f));
            memcpy(o, &xy, sizeof xy);
            _mm_store_ss(o + 2, _mm_movehl_ps(f, f));
        } else {
            o[0] = o[1] = o[2] = 0.0f;
        }
    }
}
#endif

#endif

/* (a translation unit must declare something, with or without the kernels) */
typedef int rpl_kernels_vec_unit;
