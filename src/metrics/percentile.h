/* Internal: exact percentiles of large float arrays without sorting them. */
#ifndef RPL_METRICS_PERCENTILE_H
#define RPL_METRICS_PERCENTILE_H

#include <stdint.h>

/** The value of 0-based rank k (0 <= k < n) among x[0..n), i.e. sorted(x)[k], for finite
 * floats (no NaN). Radix selection on the order-preserving integer image of the floats:
 * three histogram passes over x (11 + 11 + 10 bits), so O(n) time whatever the data
 * (duplicates, adversarial order), 16 KiB of stack, x is not modified. */
float rpl_select_rank(const float *x, uint64_t n, uint64_t k);

/** The q-quantile (0 <= q <= 1) of x[0..n) (n >= 1, finite floats) with numpy's default
 * 'linear' method: at the virtual index i = q (n - 1), lo = floor(i), g = i - lo, the value
 * sorted[lo] + g (sorted[lo+1] - sorted[lo]), evaluated as numpy's _lerp does (from the
 * upper end when g >= 0.5), in double. np.percentile(x, 95) is q = 0.95. */
double rpl_percentile_linear(const float *x, uint64_t n, double q);

#endif
