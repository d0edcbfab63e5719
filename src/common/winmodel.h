/* Internal: the context model of window coding (codec v4, docs/bitstream.md "Codec v4"),
 * shared by the encoder (src/encode/winenc.c) and the decoder (rpl_win_decode_part() below).
 *
 * A window is L consecutive P-frames of a block (L <= the stream's window W). Its
 * coefficients are coded band by band (common/coefmodel.h's bands, coarsest first), each
 * band for all L frames at once, so that the encoder's closed loop can analyse band b + 1
 * of every frame from the reconstructed coarser levels (common/quant.h,
 * rpl_analysis_band_values()). Per band a mode gives each entry's prediction over the
 * window: intra 0; delta q1 (the entry in the frame before the window); linear q1 + (t + 1)
 * (q1 - q2); long the entry lag frames back (only when lag >= L and the block has lag
 * frames before the window). The residual trajectory is coded as L transform coefficients
 * (common/wintransform.h: DCT-II or DST-VII, the band's basis: in codec v4 fixed by the mode,
 * DCT-II for intra and long, DST-VII for delta and linear, whose residual starts from 0 at
 * the frame before the window; from codec v5 on coded per band and window, a bin after the
 * mode with the context (band, the mode's v4 basis)), each coefficient's three entries
 * together:
 *
 *   top    1 + the highest frequency group (RPL_WIN_GROUPS: {0}, {1}, {2,3}, {4..7},
 *          {8..15}, {16..31}) holding a nonzero value in any of its three entries, 0 when
 *          they are all zero: a unary code, bin i = (top > i) for i < the window's group
 *          count, context (band, i, a), a = how many of the coefficient's parent (this
 *          window), the band's previous coefficient (this window) and the coefficient
 *          itself in the previous window have top > i;
 *   values for each entry (n, t, b) the coefficients of the groups below top, frequency
 *          by frequency, as signed integers (rcmodel.h) with the context set (band,
 *          component, group, cls, predicted) where cls is 0..2, the class of the same
 *          entry's previous frequency (0, +-1, larger; 3 at frequency 0) plus 4 when the
 *          parent's top exceeds the group, and predicted 1 unless the mode is intra.
 *
 * The frame values are pred + the inverse transform, fixed-point with RPL_WIN_FRAC
 * fractional bits (common/wintransform.h); every decoded transform coefficient must be
 * within +-2^30 (RPL_ERR_FORMAT). Contexts and tops reset at every random-access block
 * (rpl_win_model_reset) and carry over seamless ones, as common/coefmodel.h's do.
 *
 * Codec v5 also codes band 0's basis as one learned from the window where a bin after its
 * basis bin says so (rpl_win_learn_ok(); docs/bitstream.md "Codec v5"): r <= 8 vectors,
 * made a table by rpl_win_basis_learned() and checked by the decoder (RPL_ERR_FORMAT,
 * *bad_entry RPL_WIN_BAD_BASIS).
 *
 * Codec v6 predicts a coarsest vertex without earlier neighbours (a piece's first) from its
 * virtual neighbour, the nearest earlier coarsest vertex in the stream's reference frame
 * (rpl_win_model_place(), rpl_win_pred_list(); docs/bitstream.md "Codec v6").
 *
 * Codec v7 adds band 0's learned-basis bin and basis to each detail band of enough
 * coefficients (rpl_win_learn_ok(); "Codec v7"), with its own bin context per band and the
 * detail bands' own vector contexts; the one learned table serves each band in turn (a
 * band's residuals are inverted before the next band's basis is read).
 *
 * Codec v9 (docs/bitstream.md "Codec v9") mixes two adaptation rates in every window
 * context (rcmodel.h rpl_rc_mix: the contexts of v4 .. v8 are the same type with one rate,
 * so both share this code) and codes a detail band's sign by the signs of its earlier mesh
 * neighbours' values at the same frequency and of its previous frequency's value
 * (rpl_win_sign_ctx(): the neighbour lists made by rpl_win_model_bind(), the values kept as
 * each coefficient is coded, rpl_win_cv_store()).
 *
 * Memory: 37 KB of contexts per band (92 KB more for band 0; 8-byte contexts), a byte per
 * coefficient (its top), two per band (its mode and basis) and a learned-basis bin context,
 * three basis tables (36 KB: the fixed two and the learned one), allocated once by
 * rpl_win_model_init(); the coarsest level's lists (v6: the virtual ones too, 5 bytes per
 * coarsest vertex) at each hierarchy change
 * (rpl_win_model_bind()); in v9 the sign contexts (3 KB per band), the lean pairs (92 KB per band), twice the
 * tops, 3 RPL_WIN_MAX bytes per
 * coefficient (its values) at init and the detail bands' lists at each bind; nothing per
 * window.
 * Threads: one model per codec state. */
#ifndef RPL_COMMON_WINMODEL_H
#define RPL_COMMON_WINMODEL_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "common/coefmodel.h"
#include "common/mem.h"
#include "common/rangedec.h"
#include "common/rcmodel.h"
#include "common/topology.h"
#include "common/wintransform.h"

#define RPL_WIN_GROUPS 6
#define RPL_WIN_CLS 8
#define RPL_WIN_TOP_CTX (RPL_WIN_GROUPS * 4)
#define RPL_WIN_SETS_PER_BAND (3 * RPL_WIN_GROUPS * RPL_WIN_CLS * 2)
/** Band 0's wide-integer context sets: component, group, 5 classes, predicted. */
#define RPL_WIN_WCLS 5
#define RPL_WIN_WSETS (3 * RPL_WIN_GROUPS * RPL_WIN_WCLS * 2)
/** A learned basis's vectors: the context sets of their entries (min(k, 3), t > 0), one
 * group for band 0's and, from codec v7 on, one shared by the detail bands'. */
#define RPL_WIN_LEARN_SETS 8
/** Codec v7: a detail band b >= 1 codes a learned-basis bin in a window of L frames only
 * when it has at least RPL_WIN_LEARN_PER_LEN * L coefficients: a basis of r vectors costs
 * some r L entries of ~4 bits, which a ~5 % saving of the band's bits (docs/results.md
 * "A basis learned from the window: measured before building") pays back only over a few
 * times L coefficients. */
#define RPL_WIN_LEARN_PER_LEN 4
/** Codec v9: the sign contexts of each (band, component, frequency group): the earlier
 * neighbours' sign sum (3 classes) x C_{k-1}'s sign (3) x predicted (2). */
#define RPL_WIN_SGN_CTX 18
/** Codec v9: the most a stored transform coefficient keeps (rpl_win_model.cv): the sum of
 * the neighbours' is read for its sign only, which larger values rarely change. */
#define RPL_WIN_CV_MAX 127
/** Codec v9: the cells of a value set's zero flag and first magnitude bin: the earlier
 * neighbours' sum of |C_k| in 5 classes x the earlier components' max |C_k| in 4. */
#define RPL_WIN_LEAN_CELLS 20
/** rpl_win_decode_part()'s *bad_entry when band 0's learned basis is out of range or
 * degenerate (no entry). */
#define RPL_WIN_BAD_BASIS SIZE_MAX

/** The frequency group of frequency k (0, 1, 2-3, 4-7, 8-15, 16-31). */
static inline unsigned rpl_win_group(uint32_t k)
{
    /* the bit length of k: a table for a window's frequencies (the decoder asks per symbol) */
    static const uint8_t bits[32] = {0, 1, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4,
                                     5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5};
    if (k < 32)
        return bits[k];
    unsigned g = 0;
    while (k) {
        g++;
        k >>= 1;
    }
    return g;
}

/** One past the last frequency of group g. */
static inline uint32_t rpl_win_group_end(unsigned g)
{
    return (uint32_t)1 << g;
}

/** The transform of each mode (RPL_COEF_*): the basis kind of codec v4, the basis bin's
 * context from v5 on. */
static inline unsigned rpl_win_mode_kind(unsigned mode)
{
    return mode == RPL_COEF_DELTA || mode == RPL_COEF_LINEAR ? RPL_WIN_DST : RPL_WIN_DCT;
}

typedef struct rpl_win_model {
    rpl_mem *mem;           /**< where its arrays come from (the codec state's) */
    uint32_t nbands;
    size_t ncoef;
    rpl_rc_prob *mode_ctx;  /**< 3 * nbands */
    rpl_rc_prob *basis_ctx; /**< RPL_WIN_KINDS * nbands: the basis bin's, (band, the mode's
                                 v4 kind) */
    int basis_bin;          /**< 1: each band's basis is coded (v5), 0: the mode's (v4) */
    rpl_rc_mix *top_ctx;    /**< nbands * RPL_WIN_TOP_CTX (v9: twice, rpl_win_top_count()) */
    rpl_rc_msint_ctx *ctx;  /**< nbands * RPL_WIN_SETS_PER_BAND */
    unsigned fast;          /**< the window contexts' fast rate cap (rcmodel.h rpl_rc_mix):
                                 RPL_RC_MIX_FAST from codec v9 on, else RPL_RC_RATE_MAX (one
                                 rate, v4 .. v8's contexts exactly) */
    /* codec v9: the signs' contexts by the earlier neighbours' signs (rpl_win_sign_ctx()) */
    int nbctx;              /**< 1 from codec v9 on (rpl_win_nbr_ctx()) */
    rpl_rc_mix *sgn_ctx;    /**< nbctx: nbands * 3 * RPL_WIN_GROUPS * RPL_WIN_SGN_CTX */
    rpl_rc_mix *lean;       /**< nbctx: nbands * RPL_WIN_SETS_PER_BAND * RPL_WIN_LEAN_CELLS * 2:
                                 each value set's zero flag and first magnitude bin split by
                                 the earlier neighbours' and components' magnitudes
                                 (rpl_win_lean_cell()) */
    int8_t *cv;             /**< nbctx: ncoef * 3 * RPL_WIN_MAX: each detail coefficient's
                                 transform coefficients of this window once coded, clamped
                                 to +-127, entry (3 j + c) at (3 j + c) * RPL_WIN_MAX, 0 from
                                 its nk on up to L */
    uint32_t *dstart, *dnbr; /**< nbctx: CSR, ncoef + 1 starts (0 in band 0): coefficient j's
                                 earlier neighbours in its band b >= 1, the odd vertices u < j
                                 of its level joined to it by a triangle's edge (global
                                 coefficient indices, ascending, unique) */
    uint8_t *top;           /**< ncoef: each coefficient's top, this window's once coded */
    uint8_t *mode;          /**< nbands: the window's mode of each band */
    uint8_t *kind;          /**< nbands: the window's basis of each band (RPL_WIN_DCT, _DST) */
    /* band 0, the coarsest positions: wide integers, predicted from the neighbours */
    rpl_rc_mwide_ctx *wctx; /**< RPL_WIN_WSETS */
    uint32_t nb0;           /**< band 0's coefficients (the coarsest level's vertices) */
    uint32_t *nstart, *nbr; /**< CSR: vertex j's neighbours u < j on the coarsest level */
    /* codec v6: band 0's virtual neighbours (rpl_win_model_place()) */
    int pieces;             /**< 1: a vertex without earlier neighbours is predicted from
                                 its virtual ones (v6, rpl_win_pieces()); set by
                                 rpl_win_model_init() from the version */
    uint8_t *vn;            /**< nb0 (pieces only): vertex j's virtual neighbours, 0 ..
                                 RPL_WIN_PIECE_K (0 where it has earlier neighbours) */
    uint32_t *vnbr;         /**< nb0 * RPL_WIN_PIECE_K: they, nearest first */
    int32_t *c0;            /**< nb0 * 3 * RPL_WIN_MAX: band 0's transform coefficients of
                                 this window, entry (3 j + c) at (3 j + c) * RPL_WIN_MAX */
    uint32_t len;           /**< the current window's L (the bases below) */
    rpl_win_basis *basis;   /**< RPL_WIN_TABLES: the fixed bases of length len, then band
                                 0's learned one of this window (when kind[0] is
                                 RPL_WIN_LEARNED) */
    /* band 0's learned basis (v5): its bin, then r - 1 and the vectors' entries */
    rpl_rc_prob learn_ctx;
    rpl_rc_sint_ctx learn_sctx[RPL_WIN_LEARN_SETS];
    /* the detail bands' learned bases (v7): each band's bin, the vectors' entries */
    int learn_detail;         /**< 1: detail bands may code a learned basis (v7) */
    rpl_rc_prob *dlearn_ctx;  /**< nbands (entry 0 unused: band 0's is learn_ctx) */
    rpl_rc_sint_ctx dlearn_sctx[RPL_WIN_LEARN_SETS];
    /** the integer kernels of the residuals and frame values (common/kernels.h), chosen
     * from the CPU once, at rpl_win_model_init() (all the sets the CPU has) */
    rpl_kernels kern;
} rpl_win_model;

/** Allocates the model for nbands bands and ncoef coefficients (wm zeroed first) from mem,
 * which it keeps for rpl_win_model_bind() and _free(), and fills its kernel table (wm->kern:
 * every set the CPU has), for coder version `version` (>= 4): from v5 on each band's basis
 * is coded (rpl_win_basis_bin()), else the mode's (v4); from v6 on band 0 has virtual
 * neighbours (rpl_win_pieces()); from v7 on the detail bands may code a learned one
 * (rpl_win_learn_detail()). RPL_OK or RPL_ERR_NOMEM (then wm holds
 * nothing). */
int rpl_win_model_init(rpl_win_model *wm, rpl_mem *mem, uint32_t nbands, size_t ncoef,
                       unsigned version);

/** The first coder version whose windows code each band's basis (docs/bitstream.md "Codec
 * v5"). */
#define RPL_WIN_BASIS_BIN_VERSION 5
/** The first coder version whose band 0 predicts a coarsest vertex without earlier
 * neighbours from its virtual neighbours (docs/bitstream.md "Codec v6"). */
#define RPL_WIN_PIECES_VERSION 6
/** Virtual neighbours per coarsest vertex (the K nearest earlier ones). 1: on
 * chicken-crossing the mean of the 2, 3 or 4 nearest coded within 0.3 % of the nearest's
 * bytes, none fewer at both steps measured (docs/results.md "Band 0 across pieces"). */
#define RPL_WIN_PIECE_K 1
/** The most distance evaluations the virtual neighbours may take. Within it (W = the sum of
 * j over the coarsest vertices j >= 1 without earlier neighbours, the brute force's exact
 * count, at most the budget) each searches every u < j; above it each searches only the
 * previous m coarsest vertices, m the largest window within the budget, so a mesh of many
 * pieces keeps them and a hostile stream (a one-level HIER of separate triangles) cannot
 * make a block start quadratic in the vertices. 2^21: ~61 M instructions, ~3 ms at the
 * budget on the reference machine (docs/bitstream.md "Codec v6", docs/results.md "Band 0
 * across pieces"). Part of the format: both sides count the same m. */
#define RPL_WIN_PIECE_BUDGET ((uint64_t)1 << 21)
/** Whether coder version `version` gives band 0 virtual neighbours. */
static inline int rpl_win_pieces(unsigned version)
{
    return version >= RPL_WIN_PIECES_VERSION;
}

/** Whether coder version `version` codes each window band's basis. */
static inline int rpl_win_basis_bin(unsigned version)
{
    return version >= RPL_WIN_BASIS_BIN_VERSION;
}

/** The first coder version whose detail bands may code a learned basis (docs/bitstream.md
 * "Codec v7"). */
#define RPL_WIN_LEARN_DETAIL_VERSION 7
/** Whether coder version `version` lets the detail bands code a learned basis. */
static inline int rpl_win_learn_detail(unsigned version)
{
    return version >= RPL_WIN_LEARN_DETAIL_VERSION;
}

/** The first coder version whose window contexts mix two rates and whose detail bands'
 * signs are coded by their earlier neighbours' signs (docs/bitstream.md "Codec v9"). */
#define RPL_WIN_NBR_VERSION 9
/** Whether coder version `version` has codec v9's window contexts. */
static inline int rpl_win_nbr_ctx(unsigned version)
{
    return version >= RPL_WIN_NBR_VERSION;
}

/** The context set of entry t of band b's learned vector k (its first entry coded as
 * itself, the others as the change from the entry before): band 0's sets or the detail
 * bands'. */
static inline rpl_rc_sint_ctx *rpl_win_learn_ctx(rpl_win_model *wm, uint32_t b, uint32_t k,
                                                 uint32_t t)
{
    return &(b ? wm->dlearn_sctx : wm->learn_sctx)[(k < 3 ? k : 3) * 2 + (t > 0)];
}

/** Whether band b (count coefficients) codes a learned-basis bin in a window of wm->len
 * frames: band 0 of a v5 stream; from v7 on also a detail band of at least
 * RPL_WIN_LEARN_PER_LEN * len coefficients. */
static inline int rpl_win_learn_ok(const rpl_win_model *wm, uint32_t b, size_t count)
{
    if (b == 0)
        return wm->basis_bin;
    return wm->learn_detail && count >= (size_t)RPL_WIN_LEARN_PER_LEN * wm->len;
}

/** The context of band b's learned-basis bin (rpl_win_learn_ok()). */
static inline rpl_rc_prob *rpl_win_learn_bin(rpl_win_model *wm, uint32_t b)
{
    return b ? &wm->dlearn_ctx[b] : &wm->learn_ctx;
}

/** The context of band b's basis bin in mode. */
static inline rpl_rc_prob *rpl_win_basis_ctx(const rpl_win_model *wm, uint32_t b, unsigned mode)
{
    return &wm->basis_ctx[(size_t)b * RPL_WIN_KINDS + rpl_win_mode_kind(mode)];
}
void rpl_win_model_free(rpl_win_model *wm);

/** The coarsest level of h (whose vertices are band 0's coefficients) gives band 0's
 * neighbours: its earlier neighbours on that level's triangles (with wm->pieces, room for
 * the virtual ones, none yet: rpl_win_model_place()). Called at init and whenever the
 * block's hierarchy changes. RPL_OK or RPL_ERR_NOMEM (the old lists are kept). */
int rpl_win_model_bind(rpl_win_model *wm, const rpl_hierarchy *h);

/** rpl_win_model_bind() with the level topologies topo (NULL: as rpl_win_model_bind(); else
 * h->nlevels of them, topo[k] rpl_topology_build() of level k's triangles, boundary loops
 * and components not needed) giving the detail bands' lists (v9) from each level's edge list
 * instead of its triangles' sides, which need a sort: the same lists when no triangle of h
 * has a repeated corner or an index out of range (a checked hierarchy:
 * rpl_hierarchy_check_level(); a repeated corner's triangle is in no topology edge). The
 * same allocations as rpl_win_model_bind() (src/decode/memory.c). */
int rpl_win_model_bind_topo(rpl_win_model *wm, const rpl_hierarchy *h, const rpl_topology *topo);

/** Codec v6: band 0's virtual neighbours from the positions pos (3 floats per vertex of
 * h's level 0: the stream's reference frame, the decoded first I-frame, which both sides
 * hold before any window and which no later block replaces), on h's coarsest level, the
 * one rpl_win_model_bind() was last given: every vertex j > 0 without earlier neighbours
 * gets the up to RPL_WIN_PIECE_K vertices u < j nearest to it there (squared distance in
 * double, ties to the lower index; docs/bitstream.md "Codec v6"); when that takes more
 * than RPL_WIN_PIECE_BUDGET distance evaluations, the nearest among u in [j - m, j) only,
 * m the largest window whose search takes at most the budget (0, none at all, when more
 * vertices than the budget lack earlier neighbours). pos NULL: none (before
 * the reference frame is known). Nothing without wm->pieces. No allocation; at most
 * O(nb0 + RPL_WIN_PIECE_BUDGET). */
void rpl_win_model_place(rpl_win_model *wm, const rpl_hierarchy *h, const float *pos);

/** The distance evaluations rpl_win_model_place()'s full search (every u < j) would take on
 * the lists rpl_win_model_bind() last made: W, the sum of j over the coarsest vertices
 * j >= 1 without earlier neighbours (above RPL_WIN_PIECE_BUDGET the search is windowed).
 * O(nb0); no allocation. */
uint64_t rpl_win_piece_work(const rpl_win_model *wm);

/** Makes dst's contexts and tops src's (the codec state's fork: rpl_codec_fork()); both
 * were started with the same band and coefficient counts. Band 0's neighbour lists are not
 * copied: the seamless block begun after a fork binds its own hierarchy's. No allocation. */
void rpl_win_model_copy(rpl_win_model *dst, const rpl_win_model *src);

/** Start of a random-access block: contexts to their initial state, tops 0. */
void rpl_win_model_reset(rpl_win_model *wm);

/** The next window has L frames: the bases of that length (computed only when L changes). */
void rpl_win_model_set_len(rpl_win_model *wm, uint32_t len);

/** 1 when band modes may be long in a window of L frames whose first frame is frame t0 of
 * the block (the coefficient model m holds lag >= L frames of the block before it). */
static inline int rpl_win_long_ok_at(const rpl_coef_model *m, uint32_t t0, uint32_t len)
{
    return m->lag >= len && t0 >= m->lag;
}

/** rpl_win_long_ok_at() for the window that starts at the model's next frame (m->t). */
static inline int rpl_win_long_ok(const rpl_coef_model *m, uint32_t len)
{
    return rpl_win_long_ok_at(m, m->t, len);
}

/** The prediction of entry i over the window (L = wm->len values into p) in mode, from the
 * coefficient model's q1, q2 and long-term history (the frames before the window). */
void rpl_win_predict(const rpl_win_model *wm, const rpl_coef_model *m, size_t i, unsigned mode,
                     int32_t *p);

/** The context a of top bin i for coefficient j of band b (parent's and previous
 * coefficient's tops of this window, its own of the previous window: wm->top[j] before it
 * is coded). two is wm->nbctx, passed by callers that hold it as a constant per band. */
static inline rpl_rc_mix *rpl_win_top_ctx_at(const rpl_win_model *wm, const rpl_coef_model *m,
                                              uint32_t b, size_t j, unsigned i, unsigned ntop,
                                              int two)
{
    const uint32_t pj = m->parent[j];
    const unsigned a = (pj != RPL_COEF_NO_PARENT && wm->top[pj] > i) +
                       (j > m->band_start[b] && wm->top[j - 1] > i) + (wm->top[j] > i);
    const size_t x = ((size_t)b * RPL_WIN_GROUPS + i) * 4 + a;
    /* v9: also whether an earlier neighbour in the band has top > i (this window's) */
    return two ? &wm->top_ctx[2 * x + (ntop > i)] : &wm->top_ctx[x];
}

/** Codec v9: the largest top (this window's) of coefficient j's earlier neighbours in its
 * band (0 without one, and before v9): rpl_win_top_ctx_at()'s ntop. */
static inline unsigned rpl_win_nbr_top(const rpl_win_model *wm, size_t j)
{
    unsigned t = 0;
    if (wm->nbctx)
        for (uint32_t q = wm->dstart[j], e = wm->dstart[j + 1]; q < e; q++)
            t = wm->top[wm->dnbr[q]] > t ? wm->top[wm->dnbr[q]] : t;
    return t;
}

/** rpl_win_top_ctx_at() with the neighbours' top of this window (rpl_win_nbr_top()). */
static inline rpl_rc_mix *rpl_win_top_ctx(const rpl_win_model *wm, const rpl_coef_model *m,
                                           uint32_t b, size_t j, unsigned i)
{
    return rpl_win_top_ctx_at(wm, m, b, j, i, rpl_win_nbr_top(wm, j), wm->nbctx);
}

/** The top contexts a model holds (twice RPL_WIN_TOP_CTX per band from v9 on). */
static inline size_t rpl_win_top_count(const rpl_win_model *wm)
{
    return (size_t)wm->nbands * RPL_WIN_TOP_CTX * (wm->nbctx ? 2 : 1);
}

/** The index in wm->ctx of the context set of frequency k of component c of a coefficient
 * of band b, whose parent's top is ptop, given its previous frequency's value prev (ignored
 * at k = 0). */
static inline size_t rpl_win_ctx_index(uint32_t b, unsigned c, uint32_t k, int32_t prev,
                                       unsigned ptop, unsigned mode);

/** rpl_win_ctx_index()'s terms, which it sums: the one of band b, component c and mode
 * (fixed for a coefficient's component) ... */
static inline size_t rpl_win_ctx_base(uint32_t b, unsigned c, unsigned mode)
{
    return ((size_t)b * 3 + c) * RPL_WIN_GROUPS * RPL_WIN_CLS * 2 + (mode != RPL_COEF_INTRA);
}

/** ... the one of frequency group g and the parent's top ptop (fixed for a coefficient's
 * group) ... */
static inline unsigned rpl_win_ctx_gterm(unsigned g, unsigned ptop)
{
    return (g * RPL_WIN_CLS + (ptop > g ? 4 : 0)) * 2;
}

/** ... and the one of the previous frequency's value prev at k >= 1 (k = 0 takes
 * RPL_WIN_CTX_K0). Twice the class: 0, +-1, other. */
static inline unsigned rpl_win_ctx_pterm(int32_t prev)
{
    return (prev == 0 ? 0 : (prev == 1 || prev == -1) ? 1 : 2) * 2;
}
/** rpl_win_ctx_index()'s term of the previous value at k = 0 (class 3: no previous). */
#define RPL_WIN_CTX_K0 (3 * 2)

static inline size_t rpl_win_ctx_index(uint32_t b, unsigned c, uint32_t k, int32_t prev,
                                       unsigned ptop, unsigned mode)
{
    return rpl_win_ctx_base(b, c, mode) + rpl_win_ctx_gterm(rpl_win_group(k), ptop) +
           (k == 0 ? RPL_WIN_CTX_K0 : rpl_win_ctx_pterm(prev));
}

/** The set of index rpl_win_ctx_index() (the same arguments). */
static inline rpl_rc_msint_ctx *rpl_win_ctx(const rpl_win_model *wm, uint32_t b, unsigned c,
                                           uint32_t k, int32_t prev, unsigned ptop,
                                           unsigned mode)
{
    return &wm->ctx[rpl_win_ctx_index(b, c, k, prev, ptop, mode)];
}

/** Codec v9: the sign's context (band b, component c, frequency k, mode) whose earlier
 * neighbours' sum is sum and whose previous frequency's value is prev (rpl_win_sign_ctx()). */
static inline rpl_rc_mix *rpl_win_sign_ctx_of(const rpl_win_model *wm, uint32_t b, unsigned c,
                                              uint32_t k, int64_t sum, int32_t prev,
                                              unsigned mode);

/** rpl_win_sign_ctx_of()'s index in wm->sgn_ctx as the sum of its terms: band b's,
 * component c's and the mode's (fixed for a coefficient's component) ... */
static inline size_t rpl_win_sign_base(uint32_t b, unsigned c, unsigned mode)
{
    return ((size_t)b * 3 + c) * RPL_WIN_GROUPS * RPL_WIN_SGN_CTX + (mode != RPL_COEF_INTRA);
}

/** ... frequency group g's ... */
static inline unsigned rpl_win_sign_gterm(unsigned g)
{
    return g * RPL_WIN_SGN_CTX;
}

/** ... and the one of the neighbours' sum and sq, the previous value's sign class
 * (rpl_win_sign_prev(); 0 at k = 0). */
static inline unsigned rpl_win_sign_term(int64_t sum, unsigned sq)
{
    const unsigned sn = sum > 0 ? 1 : sum < 0 ? 2 : 0;
    return (sn * 3 + sq) * 2;
}

/** The sign class of the previous frequency's value prev at k >= 1: 0, + 1, - 2. */
static inline unsigned rpl_win_sign_prev(int32_t prev)
{
    return prev > 0 ? 1 : prev < 0 ? 2 : 0;
}

static inline rpl_rc_mix *rpl_win_sign_ctx_of(const rpl_win_model *wm, uint32_t b, unsigned c,
                                              uint32_t k, int64_t sum, int32_t prev,
                                              unsigned mode)
{
    return &wm->sgn_ctx[rpl_win_sign_base(b, c, mode) + rpl_win_sign_gterm(rpl_win_group(k)) +
                        rpl_win_sign_term(sum, k == 0 ? 0 : rpl_win_sign_prev(prev))];
}

/** The sign's context of frequency k of component c of coefficient j of band b >= 1, whose
 * context set is set and whose previous frequency's value is prev (ignored at k = 0): before
 * codec v9 the set's own; from v9 on by the sign of the sum of the earlier neighbours'
 * (wm->dstart, dnbr) stored values at (c, k) of this window (+, -, 0: none or a zero sum),
 * the sign of prev (0 at k = 0) and whether the mode predicts (rpl_win_ctx()'s group and
 * mode, not its class). Reads only neighbours u < j, which the band's coding (and the
 * encoder's estimate, rpl_win_cv_store()) reached before j. */
static inline rpl_rc_mix *rpl_win_sign_ctx(const rpl_win_model *wm, const rpl_rc_msint_ctx *set,
                                           uint32_t b, unsigned c, uint32_t k, size_t j,
                                           int32_t prev, unsigned mode)
{
    if (!wm->nbctx) /* set is one of wm->ctx (the encoder's estimate holds it const) */
        return (rpl_rc_mix *)&set->sign;
    int64_t sum = 0;
    const int8_t *cv = wm->cv + (size_t)c * RPL_WIN_MAX + k;
    for (uint32_t q = wm->dstart[j], e = wm->dstart[j + 1]; q < e; q++)
        sum += cv[(size_t)wm->dnbr[q] * 3 * RPL_WIN_MAX];
    return rpl_win_sign_ctx_of(wm, b, c, k, sum, prev, mode);
}

/** Codec v9: the earlier neighbours' sums of coefficient j's entries (c, k), for every c and
 * k < RPL_WIN_MAX at once: s[c RPL_WIN_MAX + k] of their stored values, a[...] of their
 * |values| (what rpl_win_sign_ctx() and rpl_win_lean_cell() sum one at a time: the
 * encoder's estimate asks for every frequency, a loop the compiler vectorises). */
static inline void rpl_win_nbr_sums(const rpl_win_model *wm, size_t j, int32_t *s, int32_t *a)
{
    for (unsigned i = 0; i < 3 * RPL_WIN_MAX; i++)
        s[i] = a[i] = 0;
    for (uint32_t q = wm->dstart[j], e = wm->dstart[j + 1]; q < e; q++) {
        const int8_t *v = wm->cv + (size_t)wm->dnbr[q] * 3 * RPL_WIN_MAX;
        for (unsigned i = 0; i < 3 * RPL_WIN_MAX; i++) {
            s[i] += v[i];
            a[i] += v[i] < 0 ? -v[i] : v[i];
        }
    }
}

/** Codec v9: the components' part of a lean cell (rpl_win_lean_cell_of()): 3 for c = 0 (no
 * component before it), else the largest |value| cmax of the components before c, at most 2. */
static inline unsigned rpl_win_lean_cp(unsigned c, uint32_t cmax)
{
    return c == 0 ? 3 : cmax > 2 ? 2 : cmax;
}

/** Codec v9: the lean cell of an entry of component c whose earlier neighbours' |values|
 * sum to sum at its frequency and whose components before c have cmax there at most
 * (rpl_win_lean_cell()). */
static inline unsigned rpl_win_lean_cell_of(uint32_t sum, unsigned c, uint32_t cmax)
{
    const unsigned nb = sum <= 2 ? sum : sum <= 4 ? 3 : 4;
    return nb * 4 + rpl_win_lean_cp(c, cmax);
}

/** Codec v9: the lean cell of frequency k of component c of coefficient j (band b >= 1):
 * the earlier neighbours' sum of their stored |values| at (c, k) in 5 classes (0, 1, 2, 3-4,
 * 5+; the clamp to 127 changes no class) x the largest |value| cmax at k of the
 * coefficient's components before c (3 for c = 0: none; else 0, 1, 2+). */
static inline unsigned rpl_win_lean_cell(const rpl_win_model *wm, size_t j, unsigned c,
                                         uint32_t k, uint32_t cmax)
{
    uint32_t sum = 0; /* <= 127 per entry; stops counting at 5 */
    const int8_t *cv = wm->cv + (size_t)c * RPL_WIN_MAX + k;
    for (uint32_t q = wm->dstart[j], e = wm->dstart[j + 1]; q < e && sum < 5; q++) {
        const int v = cv[(size_t)wm->dnbr[q] * 3 * RPL_WIN_MAX];
        sum += (uint32_t)(v < 0 ? -v : v);
    }
    return rpl_win_lean_cell_of(sum, c, cmax);
}

/** Codec v9: the largest stored |value| at k of coefficient j's components before c (what
 * rpl_win_lean_cell() takes: the decoder's and the encoder's coding read it once those
 * components are stored). */
static inline uint32_t rpl_win_comp_max(const rpl_win_model *wm, size_t j, unsigned c,
                                        uint32_t k)
{
    uint32_t mx = 0;
    for (unsigned d = 0; d < c; d++) {
        const int v = wm->cv[(3 * j + d) * RPL_WIN_MAX + k];
        const uint32_t a = (uint32_t)(v < 0 ? -v : v);
        mx = a > mx ? a : mx;
    }
    return mx;
}

/** The zero flag's and first magnitude bin's contexts of value set `set` (one of wm->ctx) in
 * cell (rpl_win_lean_cell()): from v9 on the lean pair, before the set's own. */
static inline void rpl_win_lean(const rpl_win_model *wm, const rpl_rc_msint_ctx *set,
                                unsigned cell, rpl_rc_mix **zero, rpl_rc_mix **mag0)
{
    if (!wm->nbctx) { /* (the encoder's estimate holds set const) */
        *zero = (rpl_rc_mix *)&set->zero;
        *mag0 = (rpl_rc_mix *)&set->mag[0];
        return;
    }
    rpl_rc_mix *p = wm->lean + ((size_t)(set - wm->ctx) * RPL_WIN_LEAN_CELLS + cell) * 2;
    *zero = p;
    *mag0 = p + 1;
}

/** Codec v9: the lean pair of the value set of index si (rpl_win_ctx()'s wm->ctx + si) in
 * cell: rpl_win_lean() without the division a pointer difference takes (the encoder's
 * estimate knows si). */
static inline rpl_rc_mix *rpl_win_lean_at(const rpl_win_model *wm, size_t si, unsigned cell)
{
    return wm->lean + (si * RPL_WIN_LEAN_CELLS + cell) * 2;
}

/** The frequencies a coefficient of top `top` codes in a window of L frames: 0 for top 0,
 * else group top - 1's end, at most L. */
static inline uint32_t rpl_win_top_nk(unsigned top, uint32_t L)
{
    return top ? rpl_win_group_end(top - 1) < L ? rpl_win_group_end(top - 1) : L : 0;
}

/** Codec v9: a transform coefficient as kept in rpl_win_model.cv (clamped to
 * +-RPL_WIN_CV_MAX). */
static inline int8_t rpl_win_cv_clamp(int32_t v)
{
    return (int8_t)(v > RPL_WIN_CV_MAX ? RPL_WIN_CV_MAX : v < -RPL_WIN_CV_MAX ? -RPL_WIN_CV_MAX : v);
}

/** Codec v9: stores entry i's (3 j + c) transform coefficients v[0 .. nk) of this window,
 * clamped to +-RPL_WIN_CV_MAX, and 0 for its frequencies nk .. L - 1 (what
 * rpl_win_sign_ctx() reads of it). Nothing before v9. */
static inline void rpl_win_cv_store(const rpl_win_model *wm, size_t i, const int32_t *v,
                                    uint32_t nk)
{
    if (!wm->nbctx)
        return;
    int8_t *d = wm->cv + i * RPL_WIN_MAX;
    for (uint32_t k = 0; k < nk; k++)
        d[k] = rpl_win_cv_clamp(v[k]);
    if (nk < wm->len) /* most coefficients code nothing: one memset */
        memset(d + nk, 0, wm->len - nk);
}

/** The parent's top of coefficient j (0 without a parent). */
static inline unsigned rpl_win_parent_top(const rpl_win_model *wm, const rpl_coef_model *m,
                                          size_t j)
{
    const uint32_t pj = m->parent[j];
    return pj == RPL_COEF_NO_PARENT ? 0 : wm->top[pj];
}

/** The vertices band 0's coefficient j is predicted from: its earlier neighbours, or in
 * codec v6 where it has none its virtual ones (rpl_win_model_place()); *n of them (0:
 * none, the prediction 0). */
static inline const uint32_t *rpl_win_pred_list(const rpl_win_model *wm, size_t j, uint32_t *n)
{
    const uint32_t a = wm->nstart[j], e = wm->nstart[j + 1];
    if (a == e && wm->pieces) {
        *n = wm->vn[j];
        return wm->vnbr + j * RPL_WIN_PIECE_K;
    }
    *n = e - a;
    return wm->nbr + a;
}

/** Band 0's transform-domain prediction of frequency k of entry (3 j + c): the mean of the
 * same coefficient of the vertices of rpl_win_pred_list() (this window), rounded (0
 * without one). */
static inline int32_t rpl_win_tpred(const rpl_win_model *wm, size_t j, unsigned c, uint32_t k)
{
    uint32_t cnt;
    const uint32_t *nb = rpl_win_pred_list(wm, j, &cnt);
    if (!cnt)
        return 0;
    int64_t s = 0;
    for (uint32_t x = 0; x < cnt; x++)
        s += wm->c0[((size_t)nb[x] * 3 + c) * RPL_WIN_MAX + k];
    const int64_t n = cnt;
    /* round(s / n), halves up, with floor division */
    int64_t num = 2 * s + n, den = 2 * n;
    int64_t q = num / den;
    if ((num % den != 0) && ((num < 0) != (den < 0)))
        q--;
    return (int32_t)q;
}

/** Band 0's wide context set of frequency k of component c, given the previous frequency's
 * residual prev (ignored at k = 0). */
static inline rpl_rc_mwide_ctx *rpl_win_wctx(const rpl_win_model *wm, unsigned c, uint32_t k,
                                            int32_t prev, unsigned mode)
{
    const uint32_t a = prev < 0 ? (uint32_t)-(int64_t)prev : (uint32_t)prev;
    const unsigned cls = k == 0 ? 4 : a == 0 ? 0 : a <= 2 ? 1 : a <= 15 ? 2 : 3;
    const size_t s = (((size_t)c * RPL_WIN_GROUPS + rpl_win_group(k)) * RPL_WIN_WCLS + cls) * 2 +
                     (mode != RPL_COEF_INTRA);
    return &wm->wctx[s];
}

/** The bands a window can have (a hierarchy's levels). */
#define RPL_WIN_MAX_BANDS 64

/** One window of a store (rpl_win_store): its length, its bands' modes and its first row
 * in the store (the bases are spent once its residuals are: they are not kept). */
typedef struct rpl_win_coded {
    uint32_t len;
    uint32_t row;                     /**< its frame t is row row + t of res */
    uint8_t mode[RPL_WIN_MAX_BANDS];  /**< each band's mode (RPL_COEF_*) */
} rpl_win_coded;

/** Windows decoded but not predicted (the decoder's; docs/bitstream.md "Codec v4"):
 * several in a row, at most W frames in all, each as its bands' modes and its entries'
 * residual trajectories (rpl_win_residual(): the inverse transform without the
 * prediction), one row of 3 * ncoef per frame. A frame's values are its prediction plus
 * its row (rpl_win_frame()), computed when it plays: so a window is decoded before the
 * frames its prediction comes from have been played.
 * Memory: res 3 * ncoef * W int32, allocated by rpl_win_store_init(). Threads: one store
 * per codec state. */
typedef struct rpl_win_store {
    int32_t *res;
    size_t ncoef;
    uint32_t cap;                     /**< W: the frames it holds at most */
    uint32_t nwin, frames;            /**< its windows and their frames */
    rpl_win_coded win[RPL_WIN_MAX];
} rpl_win_store;

/** Allocates a store for ncoef coefficients and W = cap frames from mem (s zeroed first).
 * RPL_OK or RPL_ERR_NOMEM (then s holds nothing). */
int rpl_win_store_init(rpl_win_store *s, rpl_mem *mem, size_t ncoef, uint32_t cap);
void rpl_win_store_free(rpl_win_store *s, rpl_mem *mem);

/** Empties the store (no window). */
static inline void rpl_win_store_clear(rpl_win_store *s)
{
    s->nwin = s->frames = 0;
}

/** Begins a window of len frames at the store's end (s->frames + len <= s->cap: checked by
 * the caller); rpl_win_decode_part() fills it. */
void rpl_win_store_begin(rpl_win_store *s, uint32_t len);

/** Where a window's decoding stands (rpl_win_decode_part()): the band, its next
 * coefficient, whether the band's mode has been read. Zeroed: the window's start. */
typedef struct rpl_win_cursor {
    uint32_t band;
    size_t coef;
    int mode_read;
} rpl_win_cursor;

/** Decodes the next coefficients of one window of wm->len frames (set with
 * rpl_win_model_set_len()) from rd, from where cur stands, at most `budget` of them (a
 * band's mode counts as none), into the last window of s (rpl_win_store_begin(), of
 * wm->len frames): their transform coefficients, inverted to residual trajectories. lok: long modes may be coded (rpl_win_long_ok_at() of the window's first
 * frame). The caller keeps rd, cur and s between calls and changes nothing in wm meanwhile:
 * so a window can be decoded in slices, the same values as at once. Of m (read only) only
 * the hierarchy's shape is read (bands, parents): not its predictions, so a window can be
 * decoded while the frames before it are still to play. Returns 1 when the window is
 * complete, 0 when the budget ran out first, or RPL_ERR_FORMAT with *bad_entry set (the
 * entry index) when a transform coefficient leaves [-RPL_QUANT_MAX, RPL_QUANT_MAX] (the
 * range decoder's error is checked by the caller with rpl_rc_dec_end()). No allocation. */
int rpl_win_decode_part(rpl_win_model *wm, const rpl_coef_model *m, rpl_rc_dec *rd,
                        rpl_win_store *s, int lok, rpl_win_cursor *cur, size_t budget,
                        size_t *bad_entry);

/** Frame t of window w of s (fixed-point, 3 * ncoef values into row): each entry's
 * prediction plus its residual at t (rpl_win_value()), the same integers as
 * rpl_win_inverse() of the window gives at row t. m holds the frames before frame t of the window in
 * its long-term history (slot m->t % lag is frame t's lag-th predecessor: m->t is the frame's
 * index in the block) and, as q1 and q2, the two before the window (they are committed only
 * after its last frame: common/codec_state.h). k: the kernels (the window model's
 * wm->kern; the same values whatever set it holds: tests/test_kernels compares them). No
 * allocation. */
void rpl_win_frame(const rpl_kernels *k, const rpl_win_store *s, uint32_t w, uint32_t t,
                   const rpl_coef_model *m, int32_t *row);

#endif
