/* The normal error of a trial's frames; see measure.h. */
#include "encode/measure.h"

#include <math.h>
#include <string.h>

#include "common/avx2_inline.h"
#include "common/kernels.h"
#include "common/normals.h"

#define SQRT2 1.4142135623730951

/* rpl_vertex_normals() of pos into out with RPL_MEASURE_STRIDE doubles per vertex (the fourth
 * 0): computed 3 to a vertex, then spread from the last vertex down (vertex v's 4 doubles
 * only overwrite what vertices above v held, already spread). */
static void normals4_c(const uint32_t *tris, uint32_t ntris, uint32_t nverts, const float *pos,
                       double *out)
{
    rpl_vertex_normals(tris, ntris, nverts, pos, out);
    for (uint32_t v = nverts; v-- > 0;) {
        const double x = out[3 * (size_t)v], y = out[3 * (size_t)v + 1],
                     z = out[3 * (size_t)v + 2];
        double *o = out + RPL_MEASURE_STRIDE * (size_t)v;
        o[0] = x;
        o[1] = y;
        o[2] = z;
        o[3] = 0.0;
    }
}

static double sq_err_c(const float *rec, const float *x, size_t n)
{
    double se = 0;
    for (size_t i = 0; i < n; i++) {
        const double d = (double)rec[i] - x[i];
        se += d * d;
    }
    return se;
}

static void unit_c(const uint32_t *tris, uint32_t ntris, uint32_t nverts, const float *pos,
                   double thr, double *un)
{
    normals4_c(tris, ntris, nverts, pos, un);
    for (uint32_t v = 0; v < nverts; v++) {
        double *p = un + RPL_MEASURE_STRIDE * (size_t)v;
        const double lp = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        if (!(lp > thr)) {
            p[0] = p[1] = p[2] = p[3] = 0.0;
            continue;
        }
        p[0] /= lp;
        p[1] /= lp;
        p[2] /= lp;
        p[3] = 1.0;
    }
}

static double chords_c(const uint32_t *tris, uint32_t ntris, uint32_t nverts, const float *rec,
                       double thr, const double *un, double *scratch)
{
    normals4_c(tris, ntris, nverts, rec, scratch);
    double ang = 0;
    for (uint32_t v = 0; v < nverts; v++) {
        const double *p = un + RPL_MEASURE_STRIDE * (size_t)v,
                     *q = scratch + RPL_MEASURE_STRIDE * (size_t)v;
        if (p[3] == 0.0)
            continue;
        const double lq = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
        if (!(lq > thr)) {
            ang += SQRT2;
            continue;
        }
        const double d0 = p[0] - q[0] / lq, d1 = p[1] - q[1] / lq, d2 = p[2] - q[2] / lq;
        ang += sqrt(d0 * d0 + d1 * d1 + d2 * d2);
    }
    return ang;
}

#if RPL_KERNELS_AVX2
/* sq_err_c(): four differences and squares at a time, the squares added one at a time in
 * order. */
__attribute__((target("avx2"))) static double sq_err_avx2(const float *rec, const float *x,
                                                         size_t n)
{
    double se = 0;
    size_t i = 0;
    for (; i + 4 <= n; i += 4) {
        const __m256d d = _mm256_sub_pd(_mm256_cvtps_pd(_mm_loadu_ps(rec + i)),
                                        _mm256_cvtps_pd(_mm_loadu_ps(x + i)));
        double s[4];
        _mm256_storeu_pd(s, _mm256_mul_pd(d, d));
        se += s[0];
        se += s[1];
        se += s[2];
        se += s[3];
    }
    for (; i < n; i++) {
        const double d = (double)rec[i] - x[i];
        se += d * d;
    }
    return se;
}

__attribute__((target("avx2"))) static void unit_avx2(const uint32_t *tris, uint32_t ntris,
                                                      uint32_t nverts, const float *pos,
                                                      double thr, double *un)
{
    rpl_avx2_vertex_normals4(tris, ntris, nverts, pos, un);
    const __m256d flag = _mm256_set_pd(1.0, 0.0, 0.0, 0.0);
    const __m256d keep = _mm256_castsi256_pd(_mm256_set_epi64x(0, -1, -1, -1));
    for (uint32_t v = 0; v < nverts; v++) {
        double *p = un + 4 * (size_t)v;
        const __m256d n = _mm256_loadu_pd(p);
        const double lp = sqrt(rpl_avx2_dot3(n, n));
        __m256d o = _mm256_setzero_pd();
        if (lp > thr) /* each lane n / lp, the fourth 1 */
            o = _mm256_or_pd(_mm256_and_pd(_mm256_div_pd(n, _mm256_set1_pd(lp)), keep), flag);
        _mm256_storeu_pd(p, o);
    }
}

__attribute__((target("avx2"))) static double chords_avx2(const uint32_t *tris, uint32_t ntris,
                                                         uint32_t nverts, const float *rec,
                                                         double thr, const double *un,
                                                         double *scratch)
{
    rpl_avx2_vertex_normals4(tris, ntris, nverts, rec, scratch);
    double ang = 0;
    for (uint32_t v = 0; v < nverts; v++) {
        const double *p = un + 4 * (size_t)v;
        if (p[3] == 0.0)
            continue;
        const __m256d q = _mm256_loadu_pd(scratch + 4 * (size_t)v);
        const double lq = sqrt(rpl_avx2_dot3(q, q));
        if (!(lq > thr)) {
            ang += SQRT2;
            continue;
        }
        /* lanes 0-2: p / lp - q / lq (the fourth, 1 - 0, is not summed) */
        const __m256d d = _mm256_sub_pd(_mm256_loadu_pd(p), _mm256_div_pd(q, _mm256_set1_pd(lq)));
        ang += sqrt(rpl_avx2_dot3(d, d));
    }
    return ang;
}
#endif

rpl_measure_sq_err_fn rpl_measure_sq_err_get(unsigned flags)
{
    flags &= rpl_cpu_flags();
#if RPL_KERNELS_AVX2
    if (flags & RPL_CPU_AVX2)
        return sq_err_avx2;
#endif
    (void)flags;
    return sq_err_c;
}

rpl_measure_unit_fn rpl_measure_unit_get(unsigned flags)
{
    flags &= rpl_cpu_flags();
#if RPL_KERNELS_AVX2
    if (flags & RPL_CPU_AVX2)
        return unit_avx2;
#endif
    (void)flags;
    return unit_c;
}

rpl_measure_chords_fn rpl_measure_chords_get(unsigned flags)
{
    flags &= rpl_cpu_flags();
#if RPL_KERNELS_AVX2
    if (flags & RPL_CPU_AVX2)
        return chords_avx2;
#endif
    (void)flags;
    return chords_c;
}
