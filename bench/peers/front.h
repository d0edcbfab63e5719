/* Rate at an error target, on a codec's Pareto front, interpolated in log space. */
#ifndef BENCH_FRONT_H
#define BENCH_FRONT_H

#include <stddef.h>

typedef enum bp_at_kind {
    BP_AT_INTERP = 0,   /**< interpolated between two front points */
    BP_AT_CHEAPEST = 1, /**< even the cheapest setting meets the target: value is its bpvf
                             (an upper bound of the rate needed) */
    BP_AT_NONE = 2,     /**< no setting reaches the target */
} bp_at_kind;

/** bpvf needed to reach error <= target, from n (bpvf, err) points (any order; points
 * dominated by a cheaper, better one are ignored): between the two front points around the
 * target, log(bpvf) is linear in log(err). Returns the kind; *bpvf is set unless NONE. */
bp_at_kind bp_rate_at(const double *bpvf, const double *err, size_t n, double target,
                      double *out);

#endif
