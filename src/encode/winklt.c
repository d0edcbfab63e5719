/* The KLT of a window band and the cue whether a learned basis can pay; see winklt.h. */
#include "encode/winklt.h"

#include <math.h>

/* e[k]: the energy row k of the fixed basis w captures of the L x L covariance c (c's
 * diagonal in that basis), clamped at 0. */
static void fixed_energy(const rpl_win_basis *w, double c[RPL_WIN_MAX][RPL_WIN_MAX],
                         uint32_t L, double e[RPL_WIN_MAX])
{
    for (uint32_t k = 0; k < L; k++) {
        double sum = 0;
        for (uint32_t t = 0; t < L; t++) {
            double ct = 0;
            for (uint32_t t2 = 0; t2 < L; t2++)
                ct += c[t][t2] * w->f[k][t2];
            sum += w->f[k][t] * ct;
        }
        e[k] = sum > 0 ? sum : 0.0;
    }
}

/* order[k]: the index of a's k-th largest diagonal entry (ties: the lower index). */
static void diagonal_order(double a[RPL_WIN_MAX][RPL_WIN_MAX], uint32_t L,
                           uint32_t order[RPL_WIN_MAX])
{
    uint8_t done[RPL_WIN_MAX] = {0};
    for (uint32_t k = 0; k < L; k++) {
        uint32_t best = 0;
        for (uint32_t i = 0, first = 1; i < L; i++)
            if (!done[i] && (first || a[i][i] > a[best][best])) {
                best = i;
                first = 0;
            }
        done[best] = 1;
        order[k] = best;
    }
}

/* The cue's answer from the sorted eigenvalues lam (exact = 1), or from a's sorted diagonal
 * d and the off-diagonal squares' sum above the diagonal `off` (exact = 0): whether for
 * some r = 1 .. min(rmax, L - 1) the energy beyond r, sum_{k >= r} max(lam_k, 0), is at most
 * the share tail of the fixed basis's tf(r) = sum_{k >= r} fixed[k]. Not exact, it answers
 * 0 only where that sum's lower bound sum_{k >= r} d_k - sqrt(2 r off) (the sum of the top
 * r eigenvalues is within sqrt(r) * ||lam - d|| <= sqrt(r * 2 off) of the top r d's), less
 * the margin, exceeds the share for every r: the exact answer is 0 then too. */
static int may_pay(double a[RPL_WIN_MAX][RPL_WIN_MAX], uint32_t L,
                   const double fixed[RPL_WIN_MAX], uint32_t rmax, double tail, double off,
                   double margin, int exact)
{
    uint32_t order[RPL_WIN_MAX];
    diagonal_order(a, L, order);
    double te = 0, tf = 0;
    for (uint32_t k = L; k-- > 1;) {
        const double d = a[order[k]][order[k]];
        te += exact ? (d > 0 ? d : 0.0) : d;
        tf += fixed[k];
        if (k > rmax)
            continue;
        const double low = exact ? te : te - sqrt(2.0 * (double)k * off) - margin;
        if (low <= tail * tf)
            return 1;
    }
    return 0;
}

/* One sweep of rotations p < q, row by row, each zeroing a[p][q] (a and the rotations'
 * product e updated). */
static void sweep(double a[RPL_WIN_MAX][RPL_WIN_MAX], double e[RPL_WIN_MAX][RPL_WIN_MAX],
                  uint32_t L)
{
    for (uint32_t p = 0; p < L; p++)
        for (uint32_t q = p + 1; q < L; q++) {
            if (a[p][q] == 0)
                continue;
            /* the rotation that zeroes a[p][q]: cot 2 phi = theta, t = tan phi */
            const double theta = (a[q][q] - a[p][p]) / (2 * a[p][q]);
            const double t = (theta >= 0 ? 1.0 : -1.0) / (fabs(theta) + sqrt(theta * theta + 1));
            const double c = 1 / sqrt(t * t + 1), s = t * c;
            for (uint32_t k = 0; k < L; k++) {
                const double kp = a[k][p], kq = a[k][q];
                a[k][p] = c * kp - s * kq;
                a[k][q] = s * kp + c * kq;
            }
            for (uint32_t k = 0; k < L; k++) {
                const double pk = a[p][k], qk = a[q][k];
                a[p][k] = c * pk - s * qk;
                a[q][k] = s * pk + c * qk;
            }
            for (uint32_t k = 0; k < L; k++) {
                const double kp = e[k][p], kq = e[k][q];
                e[k][p] = c * kp - s * kq;
                e[k][q] = s * kp + c * kq;
            }
        }
}

int rpl_win_klt(double a[RPL_WIN_MAX][RPL_WIN_MAX], uint32_t L, const rpl_win_basis *w,
                uint32_t rmax, double tail, double v[RPL_WIN_MAX][RPL_WIN_MAX])
{
    double fixed[RPL_WIN_MAX];
    if (w)
        fixed_energy(w, a, L, fixed);
    double e[RPL_WIN_MAX][RPL_WIN_MAX]; /* columns: the eigenvectors */
    for (uint32_t i = 0; i < L; i++)
        for (uint32_t j = 0; j < L; j++)
            e[i][j] = i == j;
    double total = 0;
    for (uint32_t i = 0; i < L; i++)
        for (uint32_t j = 0; j < L; j++)
            total += a[i][j] * a[i][j];
    const double margin = 1e-9 * sqrt(total);
    for (int n = 0; n < 40; n++) {
        double off = 0;
        for (uint32_t i = 0; i < L; i++)
            for (uint32_t j = i + 1; j < L; j++)
                off += a[i][j] * a[i][j];
        if (!(off > 1e-24 * total))
            break;
        if (w && !may_pay(a, L, fixed, rmax, tail, off, margin, 0))
            return 0;
        sweep(a, e, L);
    }
    if (w && !may_pay(a, L, fixed, rmax, tail, 0, 0, 1))
        return 0;
    uint32_t order[RPL_WIN_MAX];
    diagonal_order(a, L, order);
    for (uint32_t k = 0; k < L; k++) {
        const uint32_t i = order[k];
        uint32_t big = 0;
        for (uint32_t t = 1; t < L; t++)
            if (fabs(e[t][i]) > fabs(e[big][i]))
                big = t;
        const double sg = e[big][i] < 0 ? -1.0 : 1.0;
        for (uint32_t t = 0; t < L; t++)
            v[k][t] = sg * e[t][i];
    }
    return 1;
}

/* cov[t][t2] += wx * xi[t2] for t2 = t .. L - 1: one product and one sum per entry (the
 * reference; a vector version does the same per lane) */
static void outer_row_c(double *row, double wx, const double *xi, uint32_t t, uint32_t L)
{
    for (uint32_t t2 = t; t2 < L; t2++)
        row[t2] += wx * xi[t2];
}

#if RPL_KERNELS_AVX2
#include <immintrin.h>

__attribute__((target("avx2"))) static void outer_row_avx2(double *row, double wx,
                                                           const double *xi, uint32_t t,
                                                           uint32_t L)
{
    const __m256d w = _mm256_set1_pd(wx);
    uint32_t t2 = t;
    for (; t2 + 4 <= L; t2 += 4)
        _mm256_storeu_pd(row + t2, _mm256_add_pd(_mm256_loadu_pd(row + t2),
                                                 _mm256_mul_pd(w, _mm256_loadu_pd(xi + t2))));
    for (; t2 < L; t2++)
        row[t2] += wx * xi[t2];
}
#endif

void rpl_win_cov_damped_with(unsigned flags, const double *x, size_t n, uint32_t L, double damp,
                             double cov[RPL_WIN_MAX][RPL_WIN_MAX])
{
    void (*outer_row)(double *, double, const double *, uint32_t, uint32_t) = outer_row_c;
#if RPL_KERNELS_AVX2
    if (flags & rpl_cpu_flags() & RPL_CPU_AVX2)
        outer_row = outer_row_avx2;
#endif
    (void)flags;
    double energy = 0;
    for (size_t i = 0; i < n; i++)
        for (uint32_t t = 0; t < L; t++)
            energy += x[i * RPL_WIN_MAX + t] * x[i * RPL_WIN_MAX + t];
    const double floor = n ? damp * energy / (double)n : 0.0;
    for (size_t i = 0; i < n; i++) {
        const double *xi = x + i * RPL_WIN_MAX;
        double e = 0;
        for (uint32_t t = 0; t < L; t++)
            e += xi[t] * xi[t];
        if (e == 0)
            continue; /* (floor may be 0 then too) */
        const double w = 1.0 / (e + floor);
        for (uint32_t t = 0; t < L; t++)
            outer_row(cov[t], w * xi[t], xi, t, L);
    }
}

void rpl_win_cov_damped(const double *x, size_t n, uint32_t L, double damp,
                        double cov[RPL_WIN_MAX][RPL_WIN_MAX])
{
    rpl_win_cov_damped_with(RPL_CPU_ALL, x, n, L, damp, cov);
}
