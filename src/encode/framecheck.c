/* The encoder's checks of every coded frame; see framecheck.h. */
#include "encode/framecheck.h"

#include <float.h>
#include <math.h>

#include "common/diag.h"
#include "encode/steps.h"

int rpl_frame_check_clamped(const rpl_frame_check *chk, uint32_t f, uint64_t clamped,
                            rpl_diag *diag)
{
    if (!clamped)
        return RPL_OK;
    rpl_place at = RPL_NOWHERE;
    at.frame = f;
    return rpl_fail(diag, RPL_ERR_RANGE, at,
                    "encode: frame %u: %llu quantised values are beyond the coder's range "
                    "(2^30 steps): the step %g of the diagonal is too fine for this "
                    "animation; use a coarser step",
                    f, (unsigned long long)clamped, chk->rel);
}

int rpl_frame_check_end_failed(uint32_t f, int st, size_t bad, const rpl_diag *fd,
                               rpl_diag *diag)
{
    rpl_place at = RPL_NOWHERE;
    at.frame = f;
    if (st != RPL_ERR_FORMAT)
        return rpl_fail(diag, st, at, "encode: frame %u: %s", f, fd->message);
    /* the decoder would refuse the stream: so does the encoder */
    at.vertex = (int64_t)bad;
    return rpl_fail(diag, RPL_ERR_RANGE, at,
                    "encode: frame %u, vertex %zu: the decoded position is beyond the "
                    "float range (coordinates too close to FLT_MAX for this step)", f, bad);
}

/* The spacing of floats at magnitude m: their resolution there. */
static double float_spacing(double m)
{
    return m >= FLT_MIN ? ldexp(1.0, ilogb(m) - (FLT_MANT_DIG - 1))
                        : ldexp(1.0, FLT_MIN_EXP - FLT_MANT_DIG);
}

int rpl_frame_check_bound(const rpl_frame_check *chk, uint32_t f, int block_iframe,
                          const float *x, const float *recf, uint32_t nverts,
                          const rpl_quantizer *q, rpl_diag *diag)
{
    const double bound = block_iframe ? chk->bound_block : chk->bound;
    for (uint32_t v = 0; bound > 0 && v < nverts; v++) {
        /* each coordinate's error beyond the float spacing there (what any float output
         * may be off by), then Euclidean */
        double e2 = 0, d2 = 0;
        for (int k = 0; k < 3; k++) {
            const double a = x[3 * (size_t)v + k], b = recf[3 * (size_t)v + k];
            const double e = fmax(fabs(a - b) - float_spacing(fmax(fabs(a), fabs(b))), 0);
            e2 += e * e;
            d2 += (a - b) * (a - b);
        }
        if (sqrt(e2) > bound) {
            rpl_place at = RPL_NOWHERE;
            at.frame = f;
            at.vertex = v;
            return rpl_fail(diag, RPL_ERR_RANGE, at,
                            "encode: frame %u, vertex %u would decode %g away, more than the "
                            "%g the step %g allows: coordinates up to %g need a coarsest step "
                            "of %g (positions are coded in at most 2^%d steps from the "
                            "origin); use a coarser step, or move the animation near the origin",
                            f, v, sqrt(d2), bound, chk->rel, chk->max_abs, q->coarse_step,
                            RPL_ENCODE_COARSE_BITS);
        }
    }
    return RPL_OK;
}
