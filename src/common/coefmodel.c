/* The coefficient context model of codec v2 and its frame decoder; see coefmodel.h. */
#include "common/coefmodel.h"

#include <stdlib.h>
#include <string.h>

#include <ripple/common.h>

void rpl_coef_model_free(rpl_coef_model *m)
{
    if (!m)
        return;
    rpl_free(m->mem, m->band_start);
    rpl_free(m->mem, m->parent);
    rpl_free(m->mem, m->prev);
    rpl_free(m->mem, m->prev2);
    rpl_free(m->mem, m->pcls);
    rpl_free(m->mem, m->mag);
    rpl_free(m->mem, m->ctx);
    rpl_free(m->mem, m->zctx);
    rpl_free(m->mem, m->mode_ctx);
    rpl_free(m->mem, m->mode);
    rpl_free(m->mem, m->ring);
    memset(m, 0, sizeof *m);
}

void rpl_coef_model_reset_contexts(rpl_coef_model *m)
{
    rpl_rc_sint_ctx_init_array(m->ctx, (size_t)m->nbands * RPL_COEF_SETS_PER_BAND);
    rpl_rc_prob_init_array(m->zctx, (size_t)m->nbands * RPL_COEF_ZSETS_PER_BAND);
    rpl_rc_prob_init_array(m->mode_ctx, 3 * (size_t)m->nbands);
    memset(m->pcls, 0, 3 * m->ncoef);
    memset(m->mag, 0, m->ncoef);
    memset(m->mode, 0, m->nbands);
}

void rpl_coef_model_reset(rpl_coef_model *m)
{
    rpl_coef_model_reset_contexts(m);
    memset(m->prev, 0, sizeof(int32_t) * 3 * m->ncoef);
    memset(m->prev2, 0, sizeof(int32_t) * 3 * m->ncoef);
    m->t = 0; /* the history's slots are written before they are read */
}

void rpl_coef_model_end_frame(rpl_coef_model *m, const int32_t *q)
{
    if (m->lag)
        memcpy(m->ring + (size_t)(m->t % m->lag) * 3 * m->ncoef, q,
               sizeof(int32_t) * 3 * m->ncoef);
    m->t++;
}

void rpl_coef_model_commit_frame(rpl_coef_model *m)
{
    int32_t *q = m->prev2;
    m->prev2 = m->prev;
    m->prev = q;
    rpl_coef_model_end_frame(m, q);
}

/* The coefficient parents of pyramid p's hierarchy (m->parent). */
static int coef_parents(rpl_coef_model *m, const rpl_pyramid *p)
{
    /* cidx[u]: the coefficient of level-k vertex u's nearest coded ancestor (itself when it
     * is odd at k or k is the coarsest level); two buffers, level k and k + 1 */
    const rpl_hierarchy *h = p->h;
    const uint32_t n = h->nlevels - 1;
    uint32_t *ca = rpl_alloc(m->mem, sizeof(uint32_t) * (p->max_level_verts ? p->max_level_verts : 1));
    uint32_t *cb = rpl_alloc(m->mem, sizeof(uint32_t) * (p->max_level_verts ? p->max_level_verts : 1));
    if (!ca || !cb) {
        rpl_free(m->mem, ca);
        rpl_free(m->mem, cb);
        return RPL_ERR_NOMEM;
    }
    for (uint32_t u = 0; u < h->levels[n].nverts; u++) {
        m->parent[u] = RPL_COEF_NO_PARENT;
        ca[u] = u;
    }
    /* ca holds level k's map; fill the parents of level k - 1's odd vertices, then build
     * level k - 1's map into cb */
    for (uint32_t k = n; k >= 1; k--) {
        const rpl_level *F = &h->levels[k - 1];
        size_t off = rpl_pyramid_coef_offset(p, RPL_MODE_WAVELET, k - 1);
        const uint32_t *odd = p->odd[k - 1];
        for (uint32_t i = 0; i < p->nodd[k - 1]; i++)
            m->parent[off + i] = ca[F->parent[odd[i]]];
        uint32_t r = 0;
        for (uint32_t v = 0; v < F->nverts; v++) {
            if (rpl_hierarchy_is_even(h, k, v))
                cb[v] = ca[F->parent[v]];
            else
                cb[v] = (uint32_t)(off + r++);
        }
        uint32_t *t = ca;
        ca = cb;
        cb = t;
    }
    rpl_free(m->mem, ca);
    rpl_free(m->mem, cb);
    return RPL_OK;
}

int rpl_coef_model_init(rpl_coef_model *m, rpl_mem *mem, const rpl_pyramid *p, uint32_t lag)
{
    memset(m, 0, sizeof *m);
    m->mem = mem;
    if (lag == 1 || lag > RPL_COEF_MAX_LAG)
        return RPL_ERR_INVALID_ARG;
    const rpl_hierarchy *h = p->h;
    const uint32_t n = h->nlevels - 1;
    m->nbands = n + 1;
    m->ncoef = rpl_pyramid_ncoef(p, RPL_MODE_WAVELET);
    const size_t nc = m->ncoef ? m->ncoef : 1;
    m->band_start = rpl_alloc(mem, sizeof(size_t) * (n + 2));
    m->parent = rpl_alloc(mem, sizeof(uint32_t) * nc);
    m->prev = rpl_alloc(mem, sizeof(int32_t) * 3 * nc);
    m->prev2 = rpl_alloc(mem, sizeof(int32_t) * 3 * nc);
    m->pcls = rpl_alloc(mem, 3 * nc);
    m->mag = rpl_alloc(mem, nc);
    m->ctx = rpl_alloc(mem, sizeof *m->ctx * (size_t)m->nbands * RPL_COEF_SETS_PER_BAND);
    m->mode_ctx = rpl_alloc(mem, sizeof *m->mode_ctx * 3 * (size_t)m->nbands);
    m->zctx = rpl_alloc(mem, sizeof *m->zctx * (size_t)m->nbands * RPL_COEF_ZSETS_PER_BAND);
    m->lag = lag;
    m->ring = lag ? rpl_alloc(mem, sizeof(int32_t) * 3 * nc * lag) : NULL;
    m->mode = rpl_alloc(mem, m->nbands);
    if (!m->band_start || !m->parent || !m->prev || !m->prev2 || !m->pcls || !m->mag || !m->ctx ||
        !m->mode_ctx || !m->zctx || !m->mode || (lag && !m->ring)) {
        rpl_coef_model_free(m);
        return RPL_ERR_NOMEM;
    }
    for (uint32_t b = 0; b <= n; b++)
        m->band_start[b] = rpl_pyramid_coef_offset(p, RPL_MODE_WAVELET, n - b);
    m->band_start[n + 1] = m->ncoef;
    if (coef_parents(m, p) < 0) {
        rpl_coef_model_free(m);
        return RPL_ERR_NOMEM;
    }
    rpl_coef_model_reset(m);
    return RPL_OK;
}

int rpl_coef_model_rebind(rpl_coef_model *m, const rpl_pyramid *p)
{
    if (!m || !p || p->h->nlevels != m->nbands ||
        rpl_pyramid_ncoef(p, RPL_MODE_WAVELET) != m->ncoef)
        return RPL_ERR_INVALID_ARG;
    for (uint32_t b = 0; b < m->nbands; b++)
        if (m->band_start[b] != rpl_pyramid_coef_offset(p, RPL_MODE_WAVELET, m->nbands - 1 - b))
            return RPL_ERR_INVALID_ARG;
    return coef_parents(m, p);
}

int rpl_coef_model_copy(rpl_coef_model *dst, const rpl_coef_model *src)
{
    if (!dst || !src || dst->nbands != src->nbands || dst->ncoef != src->ncoef ||
        dst->lag != src->lag)
        return RPL_ERR_INVALID_ARG;
    for (uint32_t b = 0; b <= src->nbands; b++)
        if (dst->band_start[b] != src->band_start[b])
            return RPL_ERR_INVALID_ARG;
    const size_t nc = src->ncoef, nb = src->nbands;
    memcpy(dst->parent, src->parent, sizeof(uint32_t) * nc);
    memcpy(dst->prev, src->prev, sizeof(int32_t) * 3 * nc);
    memcpy(dst->prev2, src->prev2, sizeof(int32_t) * 3 * nc);
    memcpy(dst->pcls, src->pcls, 3 * nc);
    memcpy(dst->mag, src->mag, nc);
    memcpy(dst->ctx, src->ctx, sizeof *dst->ctx * nb * RPL_COEF_SETS_PER_BAND);
    memcpy(dst->zctx, src->zctx, sizeof *dst->zctx * nb * RPL_COEF_ZSETS_PER_BAND);
    memcpy(dst->mode_ctx, src->mode_ctx, sizeof *dst->mode_ctx * 3 * nb);
    if (src->lag)
        memcpy(dst->ring, src->ring, sizeof(int32_t) * 3 * nc * src->lag);
    dst->t = src->t;
    memcpy(dst->mode, src->mode, nb);
    return RPL_OK;
}

void rpl_coef_model_set_reference(rpl_coef_model *m, const int32_t *q)
{
    memcpy(m->prev, q, sizeof(int32_t) * 3 * m->ncoef);
    memcpy(m->prev2, q, sizeof(int32_t) * 3 * m->ncoef);
    memset(m->pcls, 0, 3 * m->ncoef);
    m->t = 0;
    rpl_coef_model_end_frame(m, q); /* frame 0 of the block */
}

/* One band of a frame in prediction mode MODE (a constant in each instance: the prediction
 * is then branch-free). q receives the frame's values; it is the model's q2 array, which
 * entry i reads (LINEAR) before it writes q[i]. A coefficient whose "all zero" bin is set
 * takes its prediction, which is always in range (q1, q2 and the long-term history hold
 * decoded values; LINEAR clamps), so only coded residuals are range-checked. */
#if defined(__GNUC__)
#define ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define ALWAYS_INLINE inline
#endif

/* The prediction of entry i in MODE (rpl_coef_pred() with the mode a constant). */
static ALWAYS_INLINE int32_t predict(const int32_t *q1, const int32_t *q2, const int32_t *lt,
                                     size_t i, const unsigned MODE)
{
    if (MODE == RPL_COEF_INTRA)
        return 0;
    if (MODE == RPL_COEF_DELTA)
        return q1[i];
    if (MODE == RPL_COEF_LONG)
        return lt[i];
    int64_t p = 2 * (int64_t)q1[i] - q2[i];
    return (int32_t)(p > RPL_QUANT_MAX ? RPL_QUANT_MAX : p < -RPL_QUANT_MAX ? -RPL_QUANT_MAX : p);
}

static ALWAYS_INLINE int decode_band(rpl_coef_model *m, rpl_rc_dec *rd, uint32_t b, size_t j0,
                                     size_t j1, int32_t *q, const unsigned MODE,
                                     size_t *bad_entry, int32_t *resid, const int RESID)
{
    /* everything the loop reads in locals (the uint8_t stores below may alias any memory, so
     * fields read through m or rd would be reloaded after each) */
    rpl_rc_dec d = *rd; /* (written back before returning) */
    const int32_t *const q1 = m->prev, *const q2 = q;
    const int32_t *const lt =
        MODE == RPL_COEF_LONG ? m->ring + (size_t)(m->t % m->lag) * 3 * m->ncoef : NULL;
    const uint32_t *const parent = m->parent;
    uint8_t *const mag = m->mag, *const pcls = m->pcls;
    rpl_rc_prob *const zctx = m->zctx + (size_t)b * RPL_COEF_ZSETS_PER_BAND + MODE;
    /* entries [j0, j1) of band b (all of it but for an I-frame decoded in parts,
     * rpl_coef_decode_iframe_span()): the band's previous coefficient's magnitude class is
     * the one its decoding left in mag */
    unsigned left = j0 > m->band_start[b] ? m->mag[j0 - 1] : 0;
    for (size_t j = j0; j < j1; j++) {
        /* rpl_coef_parent_class(), rpl_coef_zctx(), rpl_coef_ctx() */
        const uint32_t pj = parent[j];
        const unsigned up = pj == RPL_COEF_NO_PARENT ? 0 : mag[pj];
        const unsigned par = up + left > 2 ? 2 : up + left;
        uint8_t *const pc = pcls + 3 * j;
        const unsigned c01 = pc[0] > pc[1] ? pc[0] : pc[1], zc = c01 > pc[2] ? c01 : pc[2];
        int32_t *const qj = q + 3 * j;
        if (rpl_rc_dec_bit(&d, &zctx[(zc * RPL_COEF_NCLASS + par) * RPL_COEF_NMODES])) {
            /* all three residuals 0: the prediction */
            qj[0] = predict(q1, q2, lt, 3 * j, MODE);
            qj[1] = predict(q1, q2, lt, 3 * j + 1, MODE);
            qj[2] = predict(q1, q2, lt, 3 * j + 2, MODE);
            pc[0] = pc[1] = pc[2] = 0;
            if (RESID)
                resid[3 * j] = resid[3 * j + 1] = resid[3 * j + 2] = 0;
            mag[j] = 0;
            left = 0;
            continue;
        }
        rpl_rc_sint_ctx *const ctx =
            m->ctx + (size_t)b * RPL_COEF_SETS_PER_BAND + par * RPL_COEF_NMODES + MODE;
        int64_t sum = 0;
        for (size_t c = 0; c < 3; c++) {
            const size_t i = 3 * j + c;
            const int32_t r = rpl_rc_dec_sint(
                &d, &ctx[(c * RPL_COEF_NCLASS + pc[c]) * RPL_COEF_NCLASS * RPL_COEF_NMODES]);
            if (RESID)
                resid[i] = r;
            const int64_t v = (int64_t)r + predict(q1, q2, lt, i, MODE);
            if (v > RPL_QUANT_MAX || v < -RPL_QUANT_MAX) {
                *bad_entry = i;
                *rd = d;
                return RPL_ERR_FORMAT;
            }
            qj[c] = (int32_t)v;
            pc[c] = rpl_coef_class(r);
            sum += r < 0 ? -(int64_t)r : r;
        }
        mag[j] = (uint8_t)(sum > 2 ? 2 : sum); /* rpl_coef_set_mag() */
        left = mag[j];
    }
    *rd = d;
    return RPL_OK;
}

/* One instance per mode, and per mode with the residuals for measurements. */
#define BAND(name, MODE)                                                                      \
    static int name(rpl_coef_model *m, rpl_rc_dec *rd, uint32_t b, int32_t *q, size_t *bad,   \
                    int32_t *resid)                                                           \
    {                                                                                         \
        const size_t j0 = m->band_start[b], j1 = m->band_start[b + 1];                        \
        return resid ? decode_band(m, rd, b, j0, j1, q, MODE, bad, resid, 1)                  \
                     : decode_band(m, rd, b, j0, j1, q, MODE, bad, NULL, 0);                  \
    }
BAND(band_intra, RPL_COEF_INTRA)
BAND(band_delta, RPL_COEF_DELTA)
BAND(band_linear, RPL_COEF_LINEAR)
BAND(band_long, RPL_COEF_LONG)
#undef BAND

/* The frame's values into q (the model's q2 array, or for an I-frame any array). */
static int decode_frame(rpl_coef_model *m, rpl_rc_dec *rd, int iframe, int32_t *q,
                        size_t *bad_entry, int32_t *resid)
{
    static int (*const band[RPL_COEF_NMODES])(rpl_coef_model *, rpl_rc_dec *, uint32_t,
                                              int32_t *, size_t *, int32_t *) = {
        band_intra, band_delta, band_linear, band_long};
    for (uint32_t b = 0; b < m->nbands; b++) {
        unsigned mode = RPL_COEF_INTRA;
        rpl_rc_prob *mc = &m->mode_ctx[3 * (size_t)b];
        if (!iframe && rpl_rc_dec_bit(rd, &mc[0])) {
            mode = RPL_COEF_DELTA;
            if (rpl_rc_dec_bit(rd, &mc[1]))
                mode = rpl_coef_long_ok(m) && rpl_rc_dec_bit(rd, &mc[2]) ? RPL_COEF_LONG
                                                                        : RPL_COEF_LINEAR;
        }
        m->mode[b] = (uint8_t)mode;
        int st = band[mode](m, rd, b, q, bad_entry, resid);
        if (st < 0)
            return st;
    }
    return RPL_OK;
}

int rpl_coef_decode_iframe_into(rpl_coef_model *m, rpl_rc_dec *rd, int32_t *q,
                                size_t *bad_entry, int32_t *resid)
{
    return decode_frame(m, rd, 1, q, bad_entry, resid);
}

int rpl_coef_decode_iframe_span(rpl_coef_model *m, rpl_rc_dec *rd, int32_t *q, size_t *at,
                                size_t end, size_t *bad_entry, int32_t *resid)
{
    if (end > m->ncoef)
        end = m->ncoef;
    /* an I-frame codes no mode bins: its entries are one run in band order, each band's
     * decoding a function of the entries before it (their classes in mag, pcls) */
    for (uint32_t b = 0; b < m->nbands && *at < end; b++) {
        const size_t j1 = m->band_start[b + 1];
        if (*at >= j1)
            continue;
        const size_t e = end < j1 ? end : j1;
        m->mode[b] = RPL_COEF_INTRA;
        const int st = resid ? decode_band(m, rd, b, *at, e, q, RPL_COEF_INTRA, bad_entry,
                                           resid, 1)
                             : decode_band(m, rd, b, *at, e, q, RPL_COEF_INTRA, bad_entry,
                                           NULL, 0);
        if (st < 0)
            return st;
        *at = e;
    }
    return RPL_OK;
}

int rpl_coef_decode_frame(rpl_coef_model *m, rpl_rc_dec *rd, int iframe, int32_t *qc,
                          size_t *bad_entry, int32_t *resid)
{
    /* the frame is decoded over q2 (rpl_coef_model_frame()), which then becomes q1 (and q1
     * becomes q2): no copies */
    int32_t *q = rpl_coef_model_frame(m);
    const int st = decode_frame(m, rd, iframe, q, bad_entry, resid);
    if (st < 0)
        return st;
    if (qc && qc != q)
        memcpy(qc, q, sizeof(int32_t) * 3 * m->ncoef);
    return RPL_OK; /* rpl_coef_model_commit_frame() makes it q1 */
}
