/* Internal: the context model of the quantised wavelet coefficients (codec v2,
 * docs/bitstream.md "FRAM payload"), shared by the encoder (src/encode/coefenc.c) and the
 * decoder (rpl_coef_decode_frame below).
 *
 * A frame's coefficients (rpl_pyramid.h layout, 3 int32 entries per coefficient) fall into
 * bands, coded in order: band 0 the coarsest level's positions, band b (1 <= b <= n) the
 * details of level n - b, so every band's parents are coded before it.
 *
 * Per band and P-frame a mode says how the band is predicted: intra (from 0), delta (from
 * the same entry of the previous frame, q1), linear (2 q1 - q2, q2 the frame before,
 * clamped to +-RPL_QUANT_MAX) or long (the same entry lag frames back, for looping motion;
 * only in streams with a long-term lag, from the block's lag-th frame after its I-frame on),
 * coded as a bin (mode != intra), then a bin (mode != delta), then, where long is
 * possible, a bin (mode == long), each with its per-band context. I-frames (the first frame of a block) are intra without
 * mode bins. Each coefficient starts with a bin "its three residuals are 0" (context:
 * band, the largest prev_class of its entries, parent_class, mode; rpl_coef_zctx); when it
 * is 0, each entry's residual r = q - prediction follows as a signed integer of rcmodel.h
 * with the context set
 *     ((((band * 3 + component) * NCLASS + prev_class) * NCLASS + parent_class) * NMODES
 *      + mode)
 * (RPL_COEF_NCLASS = 3 classes, RPL_COEF_NMODES = 4 modes: rpl_coef_ctx())
 * where prev_class is the class (0, +-1, other) of the entry's residual in the previous frame
 * of the block (0 in an I-frame), parent_class min(2, P + N) with P = min(2, |r_n| + |r_t| +
 * |r_b|) of the coefficient's parent in this frame (0 without one) and N the same of the
 * previous coefficient of the band (0 for the first). The parent of an odd vertex of level
 * k - 1 is its cluster's vertex in level k, or, when that one is even there, the first odd
 * (or coarsest) vertex up its chain of clusters.
 *
 * Contexts live for a block: rpl_coef_model_reset() starts every block from the initial
 * state, so a block decodes without any earlier one.
 *
 * Memory: about 9 bytes per coefficient entry plus 64 bytes per context set
 * (RPL_COEF_SETS_PER_BAND = 3 * 3 * 3 * 4 = 108 sets per band, and RPL_COEF_ZSETS_PER_BAND
 * = 36 "all zero" bins); allocated once by rpl_coef_model_init(), nothing per frame.
 */
#ifndef RPL_COMMON_COEFMODEL_H
#define RPL_COMMON_COEFMODEL_H

#include <stddef.h>
#include <stdint.h>

#include "common/pyramid.h"
#include "common/rangedec.h"
#include "common/rcmodel.h"

#define RPL_COEF_NO_PARENT UINT32_MAX
#define RPL_COEF_NCLASS 3
#define RPL_COEF_NMODES 4
/** Largest long-term lag (frames); the decoder keeps lag frames of coefficients. */
#define RPL_COEF_MAX_LAG 64
#define RPL_COEF_SETS_PER_BAND (3 * RPL_COEF_NCLASS * RPL_COEF_NCLASS * RPL_COEF_NMODES)
#define RPL_COEF_ZSETS_PER_BAND (RPL_COEF_NCLASS * RPL_COEF_NCLASS * RPL_COEF_NMODES)

enum { RPL_COEF_INTRA = 0, RPL_COEF_DELTA = 1, RPL_COEF_LINEAR = 2, RPL_COEF_LONG = 3 };

typedef struct rpl_coef_model {
    rpl_mem *mem;          /**< the arrays' allocation context (common/mem.h) */
    uint32_t nbands;       /**< n + 1 */
    size_t ncoef;          /**< coefficients (3-vectors) per frame */
    size_t *band_start;    /**< nbands + 1: first coefficient of each band */
    uint32_t *parent;      /**< ncoef: parent coefficient or RPL_COEF_NO_PARENT */
    int32_t *prev;         /**< 3 * ncoef: the previous frame's q (q1) */
    int32_t *prev2;        /**< 3 * ncoef: the frame before (q2) */
    uint8_t *pcls;         /**< 3 * ncoef: class of the previous frame's residual */
    uint8_t *mag;          /**< ncoef: this frame's parent class of each coded coefficient */
    rpl_rc_sint_ctx *ctx;  /**< nbands * RPL_COEF_SETS_PER_BAND */
    rpl_rc_prob *zctx;     /**< nbands * RPL_COEF_ZSETS_PER_BAND: "all three residuals of
                                the coefficient are 0" */
    rpl_rc_prob *mode_ctx; /**< 3 * nbands: per band, the mode's three bins */
    uint32_t lag;          /**< long-term lag in frames (0: none) */
    int32_t *ring;         /**< lag * 3 * ncoef: the q of the last lag frames of the block,
                                frame t in slot t % lag (t counted from the I-frame, 0) */
    uint32_t t;            /**< the next frame's index in the block */
    uint8_t *mode;         /**< nbands: the current frame's mode of each band */
} rpl_coef_model;

/** Allocates the model of pyramid p's wavelet-mode coefficients (the parent map comes from
 * p's hierarchy) with long-term lag `lag` (0 or 2 .. RPL_COEF_MAX_LAG; its history is
 * 12 * lag bytes per coefficient), its arrays from mem. m is zeroed first. RPL_OK,
 * RPL_ERR_INVALID_ARG (lag), RPL_ERR_NOMEM (then m holds nothing). */
int rpl_coef_model_init(rpl_coef_model *m, rpl_mem *mem, const rpl_pyramid *p, uint32_t lag);
void rpl_coef_model_free(rpl_coef_model *m);

/** A seamless block's new hierarchy (common/transition.h): the coefficient parents from
 * pyramid p, which must have the model's bands and band sizes (RPL_ERR_INVALID_ARG);
 * contexts and history untouched. RPL_OK or RPL_ERR_NOMEM (m unchanged: two scratch arrays
 * of max_level_verts entries are allocated and freed). */
int rpl_coef_model_rebind(rpl_coef_model *m, const rpl_pyramid *p);

/** dst takes src's whole coding state: contexts, history, parents, frame counter and modes.
 * Both were initialised (rpl_coef_model_init()) for the same band sizes and lag; every
 * field the coding reads or writes is copied, so dst then codes exactly as src would. For
 * an encoder that codes frames two ways from one state (trial encodes, common/codec_state.h
 * rpl_codec_fork()). RPL_OK, or RPL_ERR_INVALID_ARG (different sizes: dst unchanged).
 * Allocates nothing. */
int rpl_coef_model_copy(rpl_coef_model *dst, const rpl_coef_model *src);

/** Start of a random-access block: every context back to its initial state, prev, prev2
 * and pcls to 0. */
void rpl_coef_model_reset(rpl_coef_model *m);

/** After a block's I-frame, or at the start of a seamless block: q (3 * ncoef, the I-frame
 * or the last decoded frame re-analysed with the block's quantiser) becomes both q1 and q2,
 * every prev_class 0, and the long-term history restarts from it (frame 0). */
void rpl_coef_model_set_reference(rpl_coef_model *m, const int32_t *q);

/** 1 when the long mode can be coded in the next frame (its lag-th predecessor is in the
 * block). */
static inline int rpl_coef_long_ok(const rpl_coef_model *m)
{
    return m->lag && m->t >= m->lag;
}

/** The prediction of entry i in mode. */
static inline int64_t rpl_coef_pred(const rpl_coef_model *m, size_t i, unsigned mode)
{
    if (mode == 0)
        return 0;
    if (mode == 1)
        return m->prev[i];
    if (mode == 3) /* slot t % lag still holds frame t - lag */
        return m->ring[(size_t)(m->t % m->lag) * 3 * m->ncoef + i];
    int64_t p = 2 * (int64_t)m->prev[i] - m->prev2[i];
    return p > RPL_QUANT_MAX ? RPL_QUANT_MAX : p < -RPL_QUANT_MAX ? -RPL_QUANT_MAX : p;
}

static inline uint8_t rpl_coef_class(int32_t r)
{
    return r == 0 ? 0 : (r == 1 || r == -1) ? 1 : 2;
}

/** The parent class of coefficient j of band b (its parent's and the band's previous
 * coefficient's magnitude classes, summed, at most 2). */
static inline unsigned rpl_coef_parent_class(const rpl_coef_model *m, uint32_t b, size_t j)
{
    unsigned par = m->parent[j] == RPL_COEF_NO_PARENT ? 0 : m->mag[m->parent[j]];
    unsigned nb = j > m->band_start[b] ? m->mag[j - 1] : 0;
    return par + nb > 2 ? 2 : par + nb;
}

/** Context set of entry i (coefficient i / 3) of band b, whose coefficient has parent class
 * par (rpl_coef_parent_class(), the same for its three entries: computed once). */
static inline rpl_rc_sint_ctx *rpl_coef_ctx(const rpl_coef_model *m, uint32_t b, size_t i,
                                            unsigned par, unsigned mode)
{
    size_t s = ((((size_t)b * 3 + i % 3) * RPL_COEF_NCLASS + m->pcls[i]) * RPL_COEF_NCLASS + par) *
                   RPL_COEF_NMODES + mode;
    return &m->ctx[s];
}

/** The context of coefficient j's "all zero" bin: band, the largest previous-frame class of
 * its entries, its parent class par, the mode. */
static inline rpl_rc_prob *rpl_coef_zctx(const rpl_coef_model *m, uint32_t b, size_t j,
                                         unsigned par, unsigned mode)
{
    const uint8_t *pc = m->pcls + 3 * j;
    unsigned c = pc[0] > pc[1] ? pc[0] : pc[1];
    c = c > pc[2] ? c : pc[2];
    size_t s = (((size_t)b * RPL_COEF_NCLASS + c) * RPL_COEF_NCLASS + par) * RPL_COEF_NMODES +
               mode;
    return &m->zctx[s];
}

/** After coefficient j's three residuals r[0..2]: its class as a parent. */
static inline void rpl_coef_set_mag(rpl_coef_model *m, size_t j, const int32_t r[3])
{
    int64_t s = (int64_t)(r[0] < 0 ? -(int64_t)r[0] : r[0]) +
                (r[1] < 0 ? -(int64_t)r[1] : r[1]) + (r[2] < 0 ? -(int64_t)r[2] : r[2]);
    m->mag[j] = (uint8_t)(s > 2 ? 2 : s);
}

/** Coefficient j (entries 3 j .. 3 j + 2) of band b coded in mode with residuals r: its
 * values prediction + r, written into the model's frame array (rpl_coef_model_frame(),
 * where the decoder decodes them too) and into q[0..2], then the model's state after it
 * (each entry's residual class, the coefficient's parent class). The encoder's per-
 * coefficient update (src/encode/coefenc.c); the decoder's band loop (coefmodel.c) is the
 * same update specialised per mode. Returns 0, or 1 + c for the first entry c whose value
 * would leave [-RPL_QUANT_MAX, RPL_QUANT_MAX] (nothing is updated then). */
static inline int rpl_coef_apply(rpl_coef_model *m, size_t j, unsigned mode, const int32_t r[3],
                                 int32_t q[3])
{
    int64_t v[3];
    for (int c = 0; c < 3; c++) {
        v[c] = (int64_t)r[c] + rpl_coef_pred(m, 3 * j + (size_t)c, mode);
        if (v[c] > RPL_QUANT_MAX || v[c] < -RPL_QUANT_MAX)
            return 1 + c;
    }
    for (int c = 0; c < 3; c++) {
        const size_t i = 3 * j + (size_t)c;
        q[c] = (int32_t)v[c];
        m->prev2[i] = q[c]; /* q2 of this entry has been read: the frame goes over it */
        m->pcls[i] = rpl_coef_class(r[c]);
    }
    rpl_coef_set_mag(m, j, r);
    return 0;
}

/** The array that holds the frame being coded or decoded (over q2, entry by entry), until
 * rpl_coef_model_commit_frame(). */
static inline int32_t *rpl_coef_model_frame(rpl_coef_model *m)
{
    return m->prev2;
}

/** The frame in rpl_coef_model_frame() is final: it becomes q1 (and q1 becomes q2, by
 * swapping the arrays: no copy), and rpl_coef_model_end_frame() stores it. Called for the
 * encoder and the decoder alike by rpl_codec_end_frame() (common/codec_state.h). */
void rpl_coef_model_commit_frame(rpl_coef_model *m);

/** After a frame's coefficients q are final: stores them in the long-term history and
 * advances the frame index. Called by rpl_coef_decode_frame and, for the encoder, after
 * each frame; rpl_coef_model_set_reference() stores the I-frame's re-analysis as frame 0. */
void rpl_coef_model_end_frame(rpl_coef_model *m, const int32_t *q);

/** Decodes one frame's quantised coefficients from rd into the model's frame array
 * (rpl_coef_model_frame(): 3 * ncoef int32) and, when qc is not NULL, a copy into qc; the
 * residual classes follow, and rpl_coef_model_commit_frame() ends the frame. iframe: the
 * block's first frame (no mode bins, intra).
 * Returns RPL_OK, or RPL_ERR_FORMAT with *bad_entry set when a value leaves
 * [-RPL_QUANT_MAX, RPL_QUANT_MAX] (the range decoder's own error is checked by the caller
 * with rpl_rc_dec_end()). resid (3 * ncoef, may be NULL) receives the coded residuals, for
 * measurements (bench/bench_symbols.c). No allocation. */
int rpl_coef_decode_frame(rpl_coef_model *m, rpl_rc_dec *rd, int iframe, int32_t *qc,
                          size_t *bad_entry, int32_t *resid);

/** The contexts and classes of rpl_coef_model_reset() (not q1, q2, the long-term history or
 * the frame index): a random-access block's I-frame decoded ahead
 * (rpl_coef_decode_iframe_into()) while the frames before it, which read only q1, q2 and
 * the history, still play. */
void rpl_coef_model_reset_contexts(rpl_coef_model *m);

/** rpl_coef_decode_frame() of an I-frame into q (3 * ncoef int32), not the model's frame
 * array: an intra frame reads nothing of q1, q2 or the history, so they stay as they are.
 * The same returns; no allocation. */
int rpl_coef_decode_iframe_into(rpl_coef_model *m, rpl_rc_dec *rd, int32_t *q,
                                size_t *bad_entry, int32_t *resid);

/** rpl_coef_decode_iframe_into() in parts (an I-frame decoded ahead over several frames'
 * turns): the entries *at .. end - 1 (end clamped to ncoef), after the earlier ones were
 * decoded by the calls before it from the same rd (the first call at *at = 0, after
 * rpl_coef_model_reset_contexts()); *at advances to end. The calls up to ncoef give the
 * same values, rd state and residuals as rpl_coef_decode_iframe_into() in one. The same
 * returns; no allocation. */
int rpl_coef_decode_iframe_span(rpl_coef_model *m, rpl_rc_dec *rd, int32_t *q, size_t *at,
                                size_t end, size_t *bad_entry, int32_t *resid);

#endif
