/* The temporal transforms of window coding; see wintransform.h. */
#include "common/wintransform.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "common/kernels.h" /* the kernels' declarations */
#include "common/pyramid.h" /* RPL_QUANT_MAX */

_Static_assert(RPL_QUANT_MAX == (1 << 30), "rpl_win_value() clamps to RPL_QUANT_MAX");

/* cos and sin of x in [0, pi/4] by their Taylor series to x^16 / x^17 (the next term is below
 * 3e-18), Horner's rule in a fixed order. */
static double cos_small(double x)
{
    const double x2 = x * x;
    double s = 1.0 / 20922789888000.0; /* 1/16! */
    static const double inv[] = {1.0 / 87178291200.0, 1.0 / 479001600.0, 1.0 / 3628800.0,
                                 1.0 / 40320.0,       1.0 / 720.0,       1.0 / 24.0,
                                 1.0 / 2.0,           1.0};
    /* cos x = 1 - x^2 (1/2! - x^2 (1/4! - ...)): from the x^16 term down */
    for (int j = 0; j < 8; j++)
        s = inv[j] - x2 * s;
    return s;
}

static double sin_small(double x)
{
    const double x2 = x * x;
    double s = 1.0 / 355687428096000.0; /* 1/17! */
    static const double inv[] = {1.0 / 1307674368000.0, 1.0 / 6227020800.0, 1.0 / 39916800.0,
                                 1.0 / 362880.0,        1.0 / 5040.0,       1.0 / 120.0,
                                 1.0 / 6.0,             1.0};
    for (int j = 0; j < 8; j++)
        s = inv[j] - x2 * s;
    return s * x;
}

double rpl_cos_pi(int64_t num, int64_t den)
{
    /* cos(pi r / den) with r = num mod 2 den in [0, 2 den) */
    int64_t r = num % (2 * den);
    if (r < 0)
        r += 2 * den;
    if (r > den)
        r = 2 * den - r; /* cos(2 pi - y) = cos y: r in [0, den] */
    double sign = 1.0;
    if (2 * r > den) {
        r = den - r; /* cos(pi - y) = -cos y: r in [0, den / 2] */
        sign = -1.0;
    }
    if (4 * r <= den)
        return sign * cos_small(M_PI * (double)r / (double)den);
    /* y in (pi/4, pi/2]: cos y = sin(pi/2 - y) = sin(pi (den - 2 r) / (2 den)) */
    return sign * sin_small(M_PI * (double)(den - 2 * r) / (double)(2 * den));
}

/* w's table from the orthonormal vectors phi[k][t] (k, t < L; 0 beyond): b rounded at
 * 2^RPL_WIN_BASIS_BITS, f = b / 2^14, absmax. */
static void set_table(rpl_win_basis *w, uint32_t L, double phi[RPL_WIN_MAX][RPL_WIN_MAX])
{
    const double scale = (double)(1 << RPL_WIN_BASIS_BITS);
    w->len = L;
    for (uint32_t k = 0; k < RPL_WIN_MAX; k++)
        for (uint32_t t = 0; t < RPL_WIN_MAX; t++) {
            const double v = k < L && t < L ? floor(phi[k][t] * scale + 0.5) : 0.0;
            w->b[k][t] = (int32_t)v;
            w->f[k][t] = v / scale;
        }
    w->absmax = 0;
    for (uint32_t t = 0; t < L; t++) {
        double s = 0;
        for (uint32_t k = 0; k < L; k++)
            s += fabs(w->f[k][t]);
        if (s > w->absmax)
            w->absmax = s;
    }
}

/* The fixed bases' vectors (definitions in wintransform.h). */
static void fixed_vectors(uint32_t len, unsigned kind, double phi[RPL_WIN_MAX][RPL_WIN_MAX])
{
    const int64_t L = len;
    for (int64_t k = 0; k < RPL_WIN_MAX; k++)
        for (int64_t t = 0; t < RPL_WIN_MAX; t++) {
            double v = 0;
            if (k < L && t < L) {
                if (kind == RPL_WIN_DST) /* sin(pi a / b) = cos(pi (b - 2 a) / (2 b)) */
                    v = 2.0 / sqrt((double)(2 * L + 1)) *
                        rpl_cos_pi((2 * L + 1) - 2 * (2 * k + 1) * (t + 1), 2 * (2 * L + 1));
                else
                    v = (k ? sqrt(2.0 / (double)L) : sqrt(1.0 / (double)L)) *
                        rpl_cos_pi((2 * t + 1) * k, 2 * L);
            }
            phi[k][t] = v;
        }
}

void rpl_win_basis_init(rpl_win_basis *w, uint32_t len, unsigned kind)
{
    const uint32_t L = len < 1 ? 1 : len > RPL_WIN_MAX ? RPL_WIN_MAX : len;
    double phi[RPL_WIN_MAX][RPL_WIN_MAX];
    fixed_vectors(L, kind, phi);
    w->kind = kind;
    set_table(w, L, phi);
}

static double dot(const double *a, const double *b, uint32_t L)
{
    double s = 0;
    for (uint32_t t = 0; t < L; t++)
        s += a[t] * b[t];
    return s;
}

/* x minus its projections on the n orthonormal rows o (twice: classical Gram-Schmidt with
 * re-orthogonalisation, as good as modified Gram-Schmidt and in a fixed order). */
static void remove_span(double *x, double o[RPL_WIN_MAX][RPL_WIN_MAX], uint32_t n, uint32_t L)
{
    for (int pass = 0; pass < 2; pass++)
        for (uint32_t i = 0; i < n; i++) {
            const double p = dot(x, o[i], L);
            for (uint32_t t = 0; t < L; t++)
                x[t] -= p * o[i][t];
        }
}

/* The completion's candidates four at a time (rpl_win_basis_learned_with() below): c's rows
 * transposed, ct[t][i] = c[i][t] (i < ni, L rounded up to 4; the lanes from L on 0), each
 * lane's sums exactly remove_span()'s and dot()'s for its candidate, term by term in t's
 * order (+0 first: the same double as the scalar loop's); only the operations' grouping
 * into vectors differs. A used candidate's lane is updated too and never read again. */
#if RPL_KERNELS_VEC
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi" /* (the vectors stay in this file's inlined code) */
typedef double wv4d __attribute__((vector_size(32)));

static inline __attribute__((always_inline)) wv4d wv_ld(const double *p)
{
    wv4d v;
    memcpy(&v, p, sizeof v);
    return v;
}

static inline __attribute__((always_inline)) void wv_st(double *p, wv4d v)
{
    memcpy(p, &v, sizeof v);
}

/* Lanes i0 .. i0 + 3 of ct minus their projections on the n rows o, twice (remove_span()). */
static inline __attribute__((always_inline)) void span_lanes(double ct[RPL_WIN_MAX][RPL_WIN_MAX],
                                                             uint32_t i0,
                                                             double o[RPL_WIN_MAX][RPL_WIN_MAX],
                                                             uint32_t n, uint32_t L)
{
    for (int pass = 0; pass < 2; pass++)
        for (uint32_t i = 0; i < n; i++) {
            wv4d p = {0, 0, 0, 0};
            for (uint32_t t = 0; t < L; t++)
                p += wv_ld(&ct[t][i0]) * o[i][t];
            for (uint32_t t = 0; t < L; t++)
                wv_st(&ct[t][i0], wv_ld(&ct[t][i0]) - p * o[i][t]);
        }
}

/* The completion (rows r .. L - 1 of o) from the fixed vectors c, as the scalar loop of
 * rpl_win_basis_learned_with() computes it. */
static inline __attribute__((always_inline)) void complete_lanes(
    uint32_t L, uint32_t r, double o[RPL_WIN_MAX][RPL_WIN_MAX],
    double c[RPL_WIN_MAX][RPL_WIN_MAX], double ct[RPL_WIN_MAX][RPL_WIN_MAX])
{
    const uint32_t ni = (L + 3) & ~3u;
    for (uint32_t t = 0; t < L; t++)
        for (uint32_t i = 0; i < ni; i++)
            ct[t][i] = i < L ? c[i][t] : 0.0;
    for (uint32_t i0 = 0; i0 < ni; i0 += 4)
        span_lanes(ct, i0, o, r, L);
    uint8_t used[RPL_WIN_MAX] = {0};
    for (uint32_t k = r; k < L; k++) {
        double nrm[RPL_WIN_MAX];
        for (uint32_t i0 = 0; i0 < ni; i0 += 4) {
            wv4d s = {0, 0, 0, 0};
            for (uint32_t t = 0; t < L; t++) {
                const wv4d x = wv_ld(&ct[t][i0]);
                s += x * x;
            }
            wv_st(nrm + i0, s);
        }
        uint32_t best = L;
        double bn = -1;
        for (uint32_t i = 0; i < L; i++)
            if (!used[i] && nrm[i] > bn) {
                bn = nrm[i];
                best = i;
            }
        used[best] = 1;
        double x[RPL_WIN_MAX];
        for (uint32_t t = 0; t < L; t++)
            x[t] = ct[t][best];
        remove_span(x, o, k, L);
        const double s = 1.0 / sqrt(dot(x, x, L));
        for (uint32_t t = 0; t < L; t++)
            o[k][t] = x[t] * s;
        if (k + 1 < L) /* the candidates' remainders, for the next pick */
            for (uint32_t i0 = 0; i0 < ni; i0 += 4) {
                unsigned left = 0;
                for (uint32_t i = i0; i < i0 + 4 && i < L; i++)
                    left |= !used[i];
                if (left)
                    span_lanes(ct, i0, o + k, 1, L);
            }
    }
}

static void complete_vec(uint32_t L, uint32_t r, double o[RPL_WIN_MAX][RPL_WIN_MAX],
                         double c[RPL_WIN_MAX][RPL_WIN_MAX], double ct[RPL_WIN_MAX][RPL_WIN_MAX])
{
    complete_lanes(L, r, o, c, ct);
}

#if RPL_KERNELS_AVX2
__attribute__((target("avx2"))) static void complete_avx2(uint32_t L, uint32_t r,
                                                         double o[RPL_WIN_MAX][RPL_WIN_MAX],
                                                         double c[RPL_WIN_MAX][RPL_WIN_MAX],
                                                         double ct[RPL_WIN_MAX][RPL_WIN_MAX])
{
    complete_lanes(L, r, o, c, ct);
}
#endif
#pragma GCC diagnostic pop
#endif

int rpl_win_basis_learned(rpl_win_basis *w, uint32_t len, const int32_t *q, uint32_t r,
                          unsigned kind)
{
    return rpl_win_basis_learned_with(w, len, q, r, kind, rpl_cpu_flags(), NULL);
}

int rpl_win_basis_learned_with(rpl_win_basis *w, uint32_t len, const int32_t *q, uint32_t r,
                               unsigned kind, unsigned cpu, double *rows)
{
    const uint32_t L = len < 1 ? 1 : len > RPL_WIN_MAX ? RPL_WIN_MAX : len;
    if (r > L)
        r = L;
    double o[RPL_WIN_MAX][RPL_WIN_MAX] = {{0}};
    w->kind = RPL_WIN_LEARNED;
    const double unit = 1.0 / (double)(1 << RPL_WIN_LEARN_BITS);
    for (uint32_t k = 0; k < r; k++) {
        double x[RPL_WIN_MAX];
        for (uint32_t t = 0; t < L; t++)
            x[t] = (double)q[(size_t)k * L + t] * unit;
        const double n0 = dot(x, x, L);
        remove_span(x, o, k, L);
        const double n1 = dot(x, x, L);
        /* at least half its norm left (and a norm at all: q = 0 is degenerate) */
        if (!(n1 > 0) || 4 * n1 < n0)
            return (int)k + 1;
        const double s = 1.0 / sqrt(n1);
        for (uint32_t t = 0; t < L; t++)
            o[k][t] = x[t] * s;
    }
    /* the completion: the fixed basis's vectors' remainders, the largest first */
    double c[RPL_WIN_MAX][RPL_WIN_MAX];
    uint8_t used[RPL_WIN_MAX] = {0};
    fixed_vectors(L, kind == RPL_WIN_DST ? RPL_WIN_DST : RPL_WIN_DCT, c);
#if RPL_KERNELS_VEC
    cpu &= rpl_cpu_flags(); /* (what the build and the CPU have) */
    if (cpu & RPL_CPU_VEC) { /* the same rows o, four candidates a vector */
        double ct[RPL_WIN_MAX][RPL_WIN_MAX];
#if RPL_KERNELS_AVX2
        if (cpu & RPL_CPU_AVX2)
            complete_avx2(L, r, o, c, ct);
        else
#endif
            complete_vec(L, r, o, c, ct);
        if (rows)
            memcpy(rows, o, sizeof o);
        set_table(w, L, o);
        return 0;
    }
#else
    (void)cpu;
#endif
    for (uint32_t i = 0; i < L; i++)
        remove_span(c[i], o, r, L);
    for (uint32_t k = r; k < L; k++) {
        uint32_t best = L;
        double bn = -1;
        for (uint32_t i = 0; i < L; i++) {
            if (used[i])
                continue;
            const double n = dot(c[i], c[i], L);
            if (n > bn) {
                bn = n;
                best = i;
            }
        }
        /* the remainders span the complement (L - k dimensions left, their squared norms sum
         * to at least L - k over L candidates): bn >= (L - k) / L > 0 up to rounding */
        used[best] = 1;
        double x[RPL_WIN_MAX];
        memcpy(x, c[best], sizeof x);
        remove_span(x, o, k, L);
        const double s = 1.0 / sqrt(dot(x, x, L));
        for (uint32_t t = 0; t < L; t++)
            o[k][t] = x[t] * s;
        for (uint32_t i = 0; i < L; i++) /* the candidates' remainders, for the next pick */
            if (!used[i])
                remove_span(c[i], o + k, 1, L);
    }
    if (rows)
        memcpy(rows, o, sizeof o);
    set_table(w, L, o);
    return 0;
}

void rpl_win_forward(const rpl_win_basis *w, const double *in, double *out)
{
    const uint32_t L = w->len;
    for (uint32_t k = 0; k < L; k++) {
        double s = 0;
        for (uint32_t t = 0; t < L; t++)
            s += w->f[k][t] * in[t];
        out[k] = s;
    }
}

/* rpl_win_residual()'s common case, 0 < nk <= L and sum_k |c[k]| < 2^16, exactly the same
 * sums in 32 bits: |b| <= 1.16 * 2^14 (a learned table's <= 2^14), so |s| < 2^16 * 1.16 * 2^14 < 2^31 - 2^(sh - 1).
 * Returns 0 (nothing written) when sum_k |c[k]| >= 2^16: the caller sums in 64 bits. The
 * sums go frequency by frequency over all RPL_WIN_MAX frames (the table is 0 beyond L), which
 * compilers vectorise; floor((s + half) / 2^sh) without shifting a negative value: s offset by
 * 2^31 (no wrap). The C reference. */
int rpl_win_residual_small_c(const rpl_win_basis *w, const int32_t *c, uint32_t nk, int32_t *r,
                             size_t stride)
{
    const uint32_t L = w->len;
    const unsigned sh = RPL_WIN_BASIS_BITS - RPL_WIN_FRAC;
    uint32_t mag = 0; /* sum of |c[k]|, saturated at 2^16 */
    for (uint32_t k = 0; k < nk && mag < 65536u; k++)
        mag += c[k] < 0 ? (uint32_t)-(int64_t)c[k] : (uint32_t)c[k];
    if (mag >= 65536u)
        return 0;
    int32_t s[RPL_WIN_MAX] = {0};
    for (uint32_t k = 0; k < nk; k++) {
        const int32_t ck = c[k];
        if (!ck) /* many within the coded groups */
            continue;
        const int32_t *bk = w->b[k];
        for (uint32_t t = 0; t < RPL_WIN_MAX; t++)
            s[t] += ck * bk[t];
    }
    const uint32_t off = (uint32_t)1 << 31, half = (uint32_t)1 << (sh - 1);
    const int32_t back = (int32_t)(off >> sh);
    for (uint32_t t = 0; t < L; t++)
        r[(size_t)t * stride] = (int32_t)((((uint32_t)s[t] + off + half) >> sh)) - back;
    return 1;
}

#if RPL_KERNELS_AVX2
/* The 32-byte vectors never cross this file's functions. */
#pragma GCC diagnostic ignored "-Wpsabi"

typedef uint32_t v8u __attribute__((vector_size(32)));

/* rpl_win_residual_small_c() on AVX2: the four vectors of 8 frames hold the same sums, in unsigned
 * (wrapping) lanes, whose low 32 bits are the reference's int32 products and sums whenever
 * those do not overflow, which the magnitude test guarantees before anything is written.
 * The magnitude is summed in the same pass over k, each |c[k]| capped at 2^16 (at most 32
 * terms: no wrap), so the test decides as the reference's saturated sum does. */
__attribute__((target("avx2"))) int rpl_win_residual_small_avx2(const rpl_win_basis *w,
                                                                const int32_t *c, uint32_t nk,
                                                                int32_t *r, size_t stride)
{
    const uint32_t L = w->len;
    const unsigned sh = RPL_WIN_BASIS_BITS - RPL_WIN_FRAC;
    v8u s0 = {0}, s1 = s0, s2 = s0, s3 = s0;
    uint32_t mag = 0;
    for (uint32_t k = 0; k < nk; k++) {
        const int32_t ck = c[k];
        const uint32_t a = ck < 0 ? 0u - (uint32_t)ck : (uint32_t)ck;
        mag += a < 65536u ? a : 65536u;
        if (!ck)
            continue;
        v8u b0, b1, b2, b3;
        memcpy(&b0, w->b[k], sizeof b0);
        memcpy(&b1, w->b[k] + 8, sizeof b1);
        memcpy(&b2, w->b[k] + 16, sizeof b2);
        memcpy(&b3, w->b[k] + 24, sizeof b3);
        const uint32_t u = (uint32_t)ck;
        s0 += u * b0;
        s1 += u * b1;
        s2 += u * b2;
        s3 += u * b3;
    }
    if (mag >= 65536u)
        return 0;
    const uint32_t off = (uint32_t)1 << 31, half = (uint32_t)1 << (sh - 1);
    const uint32_t back = off >> sh;
    /* (x + off + half) >> sh, minus back, in uint32: the reference's int32 bits */
    s0 = ((s0 + (off + half)) >> sh) - back;
    s1 = ((s1 + (off + half)) >> sh) - back;
    s2 = ((s2 + (off + half)) >> sh) - back;
    s3 = ((s3 + (off + half)) >> sh) - back;
    uint32_t v[RPL_WIN_MAX];
    memcpy(v, &s0, sizeof s0);
    memcpy(v + 8, &s1, sizeof s1);
    memcpy(v + 16, &s2, sizeof s2);
    memcpy(v + 24, &s3, sizeof s3);
    /* four frames per step (the stores are strided: a row per frame) */
    uint32_t t = 0;
    int32_t *o = r;
    for (; t + 4 <= L; t += 4, o += 4 * stride) {
        o[0] = (int32_t)v[t];
        o[stride] = (int32_t)v[t + 1];
        o[2 * stride] = (int32_t)v[t + 2];
        o[3 * stride] = (int32_t)v[t + 3];
    }
    for (; t < L; t++, o += stride)
        o[0] = (int32_t)v[t];
    return 1;
}
#endif

void rpl_win_residual_wide(const rpl_win_basis *w, const int32_t *c, uint32_t nk, int32_t *r,
                           size_t stride)
{
    const uint32_t L = w->len;
    const unsigned sh = RPL_WIN_BASIS_BITS - RPL_WIN_FRAC;
    /* floor((s + half) / 2^sh) without shifting a negative value: s is offset by 2^62
     * (|s| < 2^50: 32 terms of at most 2^30 * 2^14) */
    const uint64_t off = (uint64_t)1 << 62, half = (uint64_t)1 << (sh - 1);
    const int64_t back = (int64_t)(off >> sh);
    for (uint32_t t = 0; t < L; t++) {
        int64_t s = 0;
        for (uint32_t k = 0; k < nk; k++)
            s += (int64_t)c[k] * w->b[k][t];
        const int64_t x = (int64_t)(((uint64_t)s + off + half) >> sh) - back;
        r[(size_t)t * stride] =
            (int32_t)(x > RPL_WIN_RES_MAX ? RPL_WIN_RES_MAX : x < -RPL_WIN_RES_MAX ? -RPL_WIN_RES_MAX : x);
    }
}

void rpl_win_inverse(const rpl_kernels *k, const rpl_win_basis *w, const int32_t *c, uint32_t nk,
                     const int32_t *pred, int32_t *v, size_t stride)
{
    int32_t r[RPL_WIN_MAX];
    rpl_win_residual(k, w, c, nk, r, 1);
    for (uint32_t t = 0; t < w->len; t++)
        v[(size_t)t * stride] = rpl_win_value(pred[t], r[t]);
}
