/* The encoder's quantiser steps; see steps.h. */
#include "encode/steps.h"

#include <math.h>
#include <string.h>

#include <ripple/encoder.h>

double rpl_encode_iframe_ratio(double asked, uint32_t blocks)
{
    if (asked > 0)
        return asked;
    /* measured on the shared sequences (docs/results.md "The I-frame ratio by the block
     * count"): a coarser first I-frame saves in one block, and costs the more blocks take
     * their weights from its geometry (dance at KG 0.25 and 0.6: +0.6 % in two blocks,
     * +2.6 % in three, +7.6 % in seven) */
    return blocks <= 1   ? RPL_ENCODER_IFRAME_RATIO_ONE_BLOCK
           : blocks == 2 ? RPL_ENCODER_IFRAME_RATIO_TWO_BLOCKS
                         : RPL_ENCODER_IFRAME_RATIO_BLOCKS;
}

void rpl_encode_steps(uint32_t n, double rel, double diagonal, double level_ratio,
                      double iframe_ratio, double max_abs, rpl_step_plan *out)
{
    memset(out, 0, sizeof *out);
    const double smax = RPL_ENCODE_STEP_MAX;
    if (n > RPL_ENCODE_MAX_STEPS - 1)
        n = RPL_ENCODE_MAX_STEPS - 1;
    for (uint32_t k = 0; k < n; k++) {
        double s = rel * diagonal * pow(level_ratio, (double)k); /* finest: rel * diagonal */
        out->asked[k] = s;
        if (!(s <= smax)) {
            s = smax;
            out->capped = 1;
        }
        out->step[k] = s;
    }
    double top = n ? out->step[n - 1] : rel * diagonal;
    out->asked_coarse = 0.5 * (n ? out->asked[n - 1] : rel * diagonal);
    if (!(top <= smax)) {
        top = smax;
        out->capped = 1;
    }
    /* the coarsest positions: half the coarsest detail step (one level: half the step) */
    double cs = 0.5 * top, ir = iframe_ratio;
    /* the I-frame's coarse step ir * cs must be at least max_abs / 2^29 (exact: a power of
     * two times max_abs) */
    const double need = ldexp(max_abs, -RPL_ENCODE_COARSE_BITS);
    if (ir * cs < need) {
        out->floored = 1;
        cs = need / ir;
        if (!(cs <= smax)) {
            cs = smax;
            ir = need / smax; /* < 1: max_abs < 2^128 */
            if (ir > 1)
                ir = 1;
        }
    }
    out->coarse_step = cs;
    out->iframe_ratio = ir;
}
