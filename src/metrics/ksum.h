/* Internal: compensated (Kahan-Babuska-Neumaier) summation for the long sums of the metrics.
 *
 * A sum over every vertex-frame of a long sequence has 10^7..10^9 terms; plain double
 * summation loses up to n * 2^-53 of the total in the worst case (0.1% at 10^10 terms), and
 * its result would depend on the length of the sequence more than on the data. Neumaier's
 * variant keeps the rounding error of every addition in c, so the error stays near one
 * rounding of the total whatever n is, for ~4 extra flops per term.
 *
 * Invariant: the exact sum of the terms added so far is s + c up to O(2^-53 * sum |terms|)
 * of second order. Adding only zeros leaves s = c = 0 exactly, which the metrics rely on
 * ("a sequence against itself gives exactly zero"). Terms must be finite.
 */
#ifndef RPL_METRICS_KSUM_H
#define RPL_METRICS_KSUM_H

#include <math.h>

typedef struct rpl_ksum {
    double s; /**< running sum */
    double c; /**< accumulated rounding errors of s */
} rpl_ksum;

static inline void rpl_ksum_add(rpl_ksum *k, double x)
{
    double t = k->s + x;
    /* the lost low part is that of the smaller operand */
    if (fabs(k->s) >= fabs(x))
        k->c += (k->s - t) + x;
    else
        k->c += (x - t) + k->s;
    k->s = t;
}

static inline double rpl_ksum_value(const rpl_ksum *k)
{
    return k->s + k->c;
}

#endif
