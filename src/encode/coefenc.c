/* Rate-distortion optimised quantisation and coding of codec v2's coefficients; see
 * coefenc.h. The decisions only change which integers are coded: the decoder reads them with
 * rpl_coef_decode_frame() whatever was decided. */
#include "encode/coefenc.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/common.h>

void rpl_coef_encoder_init(rpl_coef_encoder *ce, rpl_coef_model *m, double lambda,
                           double max_dev)
{
    memset(ce, 0, sizeof *ce);
    ce->m = m;
    ce->lambda = lambda;
    ce->max_dev = max_dev < 0.5 ? 0.5 : max_dev;
    rpl_bitcost_init(&ce->bc);
}

static inline double bin_cost(const rpl_coef_encoder *ce, const rpl_rc_prob *c, unsigned bin)
{
    return rpl_bitcost_bin(&ce->bc, c, bin);
}

static inline double sint_cost(const rpl_coef_encoder *ce, const rpl_rc_sint_ctx *s, int64_t v)
{
    return rpl_bitcost_sint(&ce->bc, s, v);
}

/* The residual of value d (= u - prediction, in steps) with context set s: RDO choice among
 * round(d) and its neighbour towards 0; *j receives its cost. lim bounds |p + r|. */
static int64_t choose(const rpl_coef_encoder *ce, const rpl_rc_sint_ctx *s, double d, int64_t p,
                      double *j)
{
    double a = floor(fabs(d) + 0.5);
    if (a > (double)RPL_QUANT_MAX * 2)
        a = (double)RPL_QUANT_MAX * 2;
    int64_t r0 = (int64_t)a;
    if (d < 0)
        r0 = -r0;
    /* keep p + r within the codable range */
    if (p + r0 > RPL_QUANT_MAX)
        r0 = RPL_QUANT_MAX - p;
    if (p + r0 < -RPL_QUANT_MAX)
        r0 = -RPL_QUANT_MAX - p;
    double e0 = d - (double)r0;
    double best = e0 * e0 + ce->lambda * sint_cost(ce, s, r0);
    int64_t r = r0;
    if (r0 != 0 && ce->lambda > 0) {
        int64_t r1 = r0 > 0 ? r0 - 1 : r0 + 1;
        double e1 = d - (double)r1;
        if (fabs(e1) <= ce->max_dev) {
            double j1 = e1 * e1 + ce->lambda * sint_cost(ce, s, r1);
            if (j1 < best) {
                best = j1;
                r = r1;
            }
        }
    }
    *j = best;
    return r;
}

/* Coefficient j (band b, values u[0..2]) in mode: the residuals r and their cost, with the
 * "all zero" bin: all zero if that is cheaper than the entries' choices (or what they chose
 * anyway), when every deviation is within max_dev. */
static double choose_coef(const rpl_coef_encoder *ce, uint32_t b, size_t j, const double *u,
                          unsigned mode, int32_t r[3])
{
    const rpl_coef_model *m = ce->m;
    const unsigned par = rpl_coef_parent_class(m, b, j);
    const rpl_rc_prob *z = rpl_coef_zctx(m, b, j, par, mode);
    double jnz = ce->lambda * bin_cost(ce, z, 0), jz = ce->lambda * bin_cost(ce, z, 1);
    int zero_ok = 1, all_zero = 1;
    for (size_t c = 0; c < 3; c++) {
        size_t i = 3 * j + c;
        int64_t p = rpl_coef_pred(m, i, mode);
        double d = u[c] - (double)p, cost;
        r[c] = (int32_t)choose(ce, rpl_coef_ctx(m, b, i, par, mode), d, p, &cost);
        jnz += cost;
        jz += d * d;
        zero_ok &= fabs(d) <= ce->max_dev;
        all_zero &= r[c] == 0;
    }
    if (all_zero || (zero_ok && jz <= jnz)) {
        r[0] = r[1] = r[2] = 0;
        return jz;
    }
    return jnz;
}

/* Estimated cost of band b in mode (contexts frozen). */
static double band_cost(const rpl_coef_encoder *ce, uint32_t b, const double *u, size_t count,
                        unsigned mode)
{
    const rpl_coef_model *m = ce->m;
    const size_t j0 = m->band_start[b];
    double total = 0;
    for (size_t j = 0; j < count; j++) {
        int32_t r[3];
        total += choose_coef(ce, b, j0 + j, u + 3 * j, mode, r);
    }
    return total;
}

void rpl_coef_encode_band(void *user, uint32_t b, const double *u, size_t count, int32_t *q)
{
    rpl_coef_encoder *ce = user;
    rpl_coef_model *m = ce->m;
    unsigned mode = RPL_COEF_INTRA;
    if (!ce->iframe) {
        rpl_rc_prob *mc = &m->mode_ctx[3 * (size_t)b];
        const int lok = rpl_coef_long_ok(m);
        double cost[RPL_COEF_NMODES];
        cost[RPL_COEF_INTRA] = bin_cost(ce, &mc[0], 0);
        cost[RPL_COEF_DELTA] = bin_cost(ce, &mc[0], 1) + bin_cost(ce, &mc[1], 0);
        cost[RPL_COEF_LINEAR] = bin_cost(ce, &mc[0], 1) + bin_cost(ce, &mc[1], 1) +
                                (lok ? bin_cost(ce, &mc[2], 0) : 0.0);
        cost[RPL_COEF_LONG] = bin_cost(ce, &mc[0], 1) + bin_cost(ce, &mc[1], 1) +
                              bin_cost(ce, &mc[2], 1);
        double best = 0;
        /* ties prefer delta, then intra, linear, long */
        static const unsigned order[RPL_COEF_NMODES] = {RPL_COEF_DELTA, RPL_COEF_INTRA,
                                                        RPL_COEF_LINEAR, RPL_COEF_LONG};
        for (unsigned k = 0; k < (lok ? 4u : 3u); k++) {
            unsigned md = order[k];
            double c = band_cost(ce, b, u, count, md) + ce->lambda * cost[md];
            if (k == 0 || c < best) {
                best = c;
                mode = md;
            }
        }
        rpl_rc_enc_bit(ce->rc, &mc[0], mode != RPL_COEF_INTRA);
        if (mode != RPL_COEF_INTRA)
            rpl_rc_enc_bit(ce->rc, &mc[1], mode != RPL_COEF_DELTA);
        if ((mode == RPL_COEF_LINEAR || mode == RPL_COEF_LONG) && lok)
            rpl_rc_enc_bit(ce->rc, &mc[2], mode == RPL_COEF_LONG);
        ce->bands[mode]++;
    }
    m->mode[b] = (uint8_t)mode;
    const size_t j0 = m->band_start[b];
    for (size_t j = 0; j < count; j++) {
        int32_t r[3];
        choose_coef(ce, b, j0 + j, u + 3 * j, mode, r);
        const int zero = !r[0] && !r[1] && !r[2];
        const unsigned par = rpl_coef_parent_class(m, b, j0 + j);
        rpl_rc_enc_bit(ce->rc, rpl_coef_zctx(m, b, j0 + j, par, mode), zero);
        if (!zero)
            for (size_t c = 0; c < 3; c++)
                rpl_rc_enc_sint(ce->rc, rpl_coef_ctx(m, b, 3 * (j0 + j) + c, par, mode), r[c]);
        /* choose() kept every value within range */
        (void)rpl_coef_apply(m, j0 + j, mode, r, q + 3 * j);
    }
}
