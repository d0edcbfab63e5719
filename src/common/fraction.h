/* Internal: frame rates as fractions (the stream header's rate_num / rate_den). */
#ifndef RPL_COMMON_FRACTION_H
#define RPL_COMMON_FRACTION_H

#include <math.h>
#include <stdint.h>

/** The fraction num / den with the smallest den <= max_den within rel_tol * x of x > 0
 * (continued fractions: the convergents and their intermediate fractions). With a tight
 * tolerance (the encoder uses 1e-9) that is x's own fraction: 30000 / 1001 for 30000.0 /
 * 1001, 25 / 1 for 25. Returns 1, or 0 when none is within the tolerance (or x is not a
 * positive finite number below 2^32). */
static inline int rpl_fraction(double x, double rel_tol, uint32_t max_den, uint32_t *num,
                               uint32_t *den)
{
    if (!(x > 0) || !(x < 4294967295.0))
        return 0;
    /* h/k convergents: h_{-1} = 1, h_{-2} = 0, k_{-1} = 0, k_{-2} = 1 */
    double h1 = 1, h2 = 0, k1 = 0, k2 = 1, r = x;
    for (int i = 0; i < 64; i++) {
        double a = floor(r);
        /* the intermediate fractions (a' < a) first: the smallest denominator that works */
        for (double b = a > 1 ? ceil(a / 2) : a; b <= a; b++) {
            double h = b * h1 + h2, k = b * k1 + k2;
            if (k > max_den || h > 4294967295.0)
                return 0;
            if (fabs(h / k - x) <= rel_tol * x) {
                *num = (uint32_t)h;
                *den = (uint32_t)k;
                return 1;
            }
        }
        double h = a * h1 + h2, k = a * k1 + k2;
        h2 = h1;
        h1 = h;
        k2 = k1;
        k1 = k;
        if (r - a <= 0)
            return 0;
        r = 1 / (r - a);
    }
    return 0;
}

#endif
