/* Percentiles by radix selection; see percentile.h. */
#include "metrics/percentile.h"

#include <math.h>
#include <string.h>

/* Maps a float's bits to an unsigned key with the same order: positives get the sign bit
 * set, negatives are inverted (so -0.0 sorts just below +0.0, which compare equal as floats;
 * the value returned for either is the float itself, so that does not matter). */
static inline uint32_t float_key(float f)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
}

static inline float key_float(uint32_t k)
{
    uint32_t u = (k & 0x80000000u) ? (k & 0x7fffffffu) : ~k;
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

float rpl_select_rank(const float *x, uint64_t n, uint64_t k)
{
    /* Invariant before each digit: the element of rank k (counting only the elements whose
     * key matches prefix on mask) is the answer; k is its rank among them. */
    static const int shift[3] = {21, 10, 0};
    static const int width[3] = {11, 11, 10};
    uint64_t hist[1u << 11];
    uint32_t prefix = 0, mask = 0;
    for (int d = 0; d < 3; d++) {
        const uint32_t dmask = (1u << width[d]) - 1u;
        memset(hist, 0, sizeof(uint64_t) * ((size_t)dmask + 1));
        for (uint64_t i = 0; i < n; i++) {
            const uint32_t key = float_key(x[i]);
            if ((key & mask) == prefix)
                hist[(key >> shift[d]) & dmask]++;
        }
        uint32_t b = 0;
        while (k >= hist[b]) { /* terminates: the matching elements outnumber k */
            k -= hist[b];
            b++;
        }
        prefix |= b << shift[d];
        mask |= dmask << shift[d];
    }
    return key_float(prefix);
}

double rpl_percentile_linear(const float *x, uint64_t n, double q)
{
    const double vi = q * (double)(n - 1);
    double lo_d = floor(vi);
    if (lo_d < 0.0)
        lo_d = 0.0;
    if (lo_d > (double)(n - 1))
        lo_d = (double)(n - 1);
    const uint64_t lo = (uint64_t)lo_d;
    const double g = vi - lo_d;
    const float a = rpl_select_rank(x, n, lo);
    if (lo + 1 >= n || g == 0.0)
        return a;
    /* the next order statistic: a again if a is repeated at rank lo+1, else the smallest
     * element above a (one more pass, cheaper than a second selection) */
    uint64_t below_or_equal = 0;
    float b = INFINITY;
    for (uint64_t i = 0; i < n; i++) {
        if (x[i] <= a)
            below_or_equal++;
        else if (x[i] < b)
            b = x[i];
    }
    if (below_or_equal > lo + 1)
        b = a;
    const double da = a, diff = (double)b - da;
    return g >= 0.5 ? (double)b - diff * (1.0 - g) : da + diff * g;
}
