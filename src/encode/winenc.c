/* Rate-distortion optimised coding of window bands; see winenc.h. The decisions only change
 * which integers are coded: rpl_win_decode_part() reads them whatever was decided. */
#include "encode/winenc.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/common.h>

#include "common/kernels.h"
#include "encode/winklt.h"

int rpl_win_encoder_init(rpl_win_encoder *we, rpl_win_model *wm, rpl_coef_model *m,
                         double lambda, double max_dev)
{
    memset(we, 0, sizeof *we);
    we->wm = wm;
    we->m = m;
    we->lambda = lambda;
    we->max_dev = max_dev < 0.5 ? 0.5 : max_dev;
    rpl_bitcost_init(&we->bc);
    we->forward3 = rpl_win_forward3_get(RPL_CPU_ALL);
    if (!(we->saved = malloc(m->ncoef ? m->ncoef : 1)))
        return RPL_ERR_NOMEM;
    return RPL_OK;
}

void rpl_win_encoder_free(rpl_win_encoder *we)
{
    if (!we)
        return;
    free(we->saved);
    free(we->traj);
    free(we->dc);
    free(we->pc);
    we->dc = NULL;
    we->pc = NULL;
    we->ndc = we->dc_n = 0;
    we->saved = NULL;
    we->traj = NULL;
    we->ntraj = 0;
}

/* One coefficient's decision in a mode: its three entries' transform coefficients c, their
 * coded residuals r (c minus band 0's neighbour prediction; c itself in the other bands;
 * 0 from the top's group on) and its top. */
typedef struct coef_choice {
    int32_t c[3][RPL_WIN_MAX], r[3][RPL_WIN_MAX];
    unsigned top;
    double cost; /* distortion (squared steps) + lambda * bits */
    /* codec v9, a detail band: nbr_feats() of the coefficient as choose() found them (nbf
     * 0: every class 0), which the band's coding reads again: the earlier neighbours' stored
     * values are the same then (coded before it, not changed since) */
    int nbf;
    int16_t nsum[3 * RPL_WIN_MAX], ncls[3 * RPL_WIN_MAX];
} coef_choice;

/* choose()'s dcm: keep the coefficient's D in we->dc, or read it from there. */
#define DC_WRITE 1
#define DC_READ 2
/* The most coefficients of a band whose D we->dc keeps (1152 bytes each: 18 MB at most; a
 * larger band's first RPL_WIN_DC_MAX are kept, the rest computed again). */
#define RPL_WIN_DC_MAX 16384

/* rpl_win_group() of each frequency, by table (choose() asks for it per frequency). */
static const uint8_t group_of[RPL_WIN_MAX] = {0, 1, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4,
                                              5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5};

/* rpl_win_ctx() from the entry's first set base = rpl_win_ctx(wm, b, c, 0, 0, 0, mode) - 3 * 2
 * (the sets of group g and class cls follow it at (g RPL_WIN_CLS + cls) 2): the offset of
 * the same set from base, without the group's loop and the index's products per frequency. */
static inline size_t set_off(uint32_t k, unsigned g, int32_t prev, unsigned ptop)
{
    unsigned cls = k == 0 ? 3 : prev == 0 ? 0 : (prev == 1 || prev == -1) ? 1 : 2;
    cls += ptop > g ? 4 : 0;
    return ((size_t)g * RPL_WIN_CLS + cls) * 2;
}

/* Codec v9: the earlier neighbours' features of coefficient j's entries (c, k) for every c
 * and k < RPL_WIN_MAX at once, what rpl_win_sign_ctx() and rpl_win_lean_cell() read one at
 * a time: s[c RPL_WIN_MAX + k] the sum of their stored values (its sign is the sign
 * context's class), n[...] 4 x rpl_win_lean_cell_of()'s class of the sum of their |values|
 * (0, 1, 2, 3-4, 5+: the cell less its components' part). int16 sums: a stored value is at
 * most RPL_WIN_CV_MAX = 127 in magnitude, so up to NBR16_MAX neighbours cannot overflow; a
 * coefficient with more takes rpl_win_nbr_sums()'s int32 sums (the same classes). Returns
 * 0 without neighbours (s and n untouched: every class is the zero sum's, n 0). The
 * encoder's estimate asks for every frequency; these loops over the 3 RPL_WIN_MAX entries
 * vectorise, and start from the first neighbour's values instead of zeros. */
#define NBR16_MAX 256
static const int16_t nzero[3 * RPL_WIN_MAX]; /* the features without neighbours */
static inline int nbr_feats(const rpl_win_model *wm, size_t j, int16_t *restrict s,
                            int16_t *restrict n)
{
    const uint32_t q0 = wm->dstart[j], e = wm->dstart[j + 1];
    if (q0 == e)
        return 0;
    int16_t a[3 * RPL_WIN_MAX];
    if (e - q0 > NBR16_MAX) {
        int32_t s32[3 * RPL_WIN_MAX], a32[3 * RPL_WIN_MAX];
        rpl_win_nbr_sums(wm, j, s32, a32);
        for (unsigned i = 0; i < 3 * RPL_WIN_MAX; i++) {
            s[i] = (int16_t)(s32[i] > 0 ? 1 : s32[i] < 0 ? -1 : 0);
            a[i] = (int16_t)(a32[i] < 5 ? a32[i] : 5);
        }
    } else {
        const int8_t *v = wm->cv + (size_t)wm->dnbr[q0] * 3 * RPL_WIN_MAX;
        for (unsigned i = 0; i < 3 * RPL_WIN_MAX; i++) {
            s[i] = v[i];
            a[i] = (int16_t)(v[i] < 0 ? -v[i] : v[i]);
        }
        for (uint32_t q = q0 + 1; q < e; q++) {
            v = wm->cv + (size_t)wm->dnbr[q] * 3 * RPL_WIN_MAX;
            for (unsigned i = 0; i < 3 * RPL_WIN_MAX; i++) {
                s[i] = (int16_t)(s[i] + v[i]);
                a[i] = (int16_t)(a[i] + (v[i] < 0 ? -v[i] : v[i]));
            }
        }
    }
    /* rpl_win_lean_cell_of()'s nb (sum <= 2 ? sum : sum <= 4 ? 3 : 4), times 4 */
    for (unsigned i = 0; i < 3 * RPL_WIN_MAX; i++)
        n[i] = (int16_t)(4 * ((a[i] >= 1) + (a[i] >= 2) + (a[i] >= 3) + (a[i] >= 5)));
    return 1;
}

/* Coefficient j (band b, values u[t][3 jj + c], jj its index in the band) in mode with the
 * basis kind: the choice with the contexts as they are now. pred receives the three
 * entries' predictions. Band 0: its transform coefficients go to wm->c0 (its later
 * neighbours' prediction). two = wm->nbctx and det = (b >= 1) as constants: choose() below
 * instantiates the four copies, so codec v4 .. v8's (the defaults) have none of v9's lookups
 * and tests per frequency, and a detail band's none of band 0's (the transform-domain
 * prediction, the wide sets, the codable clamp). */
static inline __attribute__((always_inline)) void
choose_k(const rpl_win_encoder *we, uint32_t b, size_t j, size_t jj, const double *const *u,
         unsigned mode, unsigned kind, coef_choice *ch, int32_t pred[3][RPL_WIN_MAX], int dcm,
         const int two, const int det)
{
    const rpl_win_model *wm = we->wm;
    const rpl_coef_model *m = we->m;
    const uint32_t L = wm->len;
    const unsigned ng = rpl_win_group(L - 1) + 1;
    const unsigned ptop = rpl_win_parent_top(wm, m, j);
    const double lambda = we->lambda, maxd = we->max_dev;
    const double inv = 1.0 / (double)(1 << RPL_WIN_FRAC);
    double keep[RPL_WIN_GROUPS] = {0}, drop[RPL_WIN_GROUPS] = {0};
    int drop_ok[RPL_WIN_GROUPS], nz[RPL_WIN_GROUPS];
    int32_t tp[3][RPL_WIN_MAX];
    for (unsigned g = 0; g < RPL_WIN_GROUPS; g++)
        drop_ok[g] = 1, nz[g] = 0;
    rpl_win_traj3 d, Dl;
    const rpl_win_traj3 *Dp = &Dl;
    if (dcm == DC_READ) { /* the band's first estimate's, of the same mode and basis */
        Dp = &we->dc[jj];
        memcpy(pred, we->pc + jj * 3 * RPL_WIN_MAX, sizeof(int32_t) * 3 * RPL_WIN_MAX);
    } else {
        for (unsigned c = 0; c < 3; c++) {
            rpl_win_predict(wm, m, 3 * j + c, mode, pred[c]);
            for (uint32_t t = 0; t < L; t++)
                d.v[c][t] = (u[t][3 * jj + c] - (double)pred[c][t]) * inv;
        }
        we->forward3(&we->ft[kind], &d, &Dl);
        if (dcm == DC_WRITE) {
            we->dc[jj] = Dl;
            memcpy(we->pc + jj * 3 * RPL_WIN_MAX, pred, sizeof(int32_t) * 3 * RPL_WIN_MAX);
        }
    }
    const rpl_win_traj3 *const D = Dp;
    /* v9: the earlier neighbours' sums at every (c, k) once (the lean cells', the signs') */
    const int nbx = det && two;
    const int16_t *nsum = nzero, *ncls = nzero;
    ch->nbf = nbx && nbr_feats(wm, j, ch->nsum, ch->ncls);
    if (ch->nbf)
        nsum = ch->nsum, ncls = ch->ncls;
    /* v9: the lean cell's components' part at k (rpl_win_lean_cell_of()'s cp): 3 while
     * c = 0, then the largest |r| at k of the components chosen so far, at most 2 */
    uint32_t cpk[RPL_WIN_MAX];
    if (nbx)
        for (uint32_t k = 0; k < L; k++)
            cpk[k] = 3;
    for (unsigned c = 0; c < 3; c++) {
        int32_t prev = 0;
        const rpl_rc_msint_ctx *base = det ? rpl_win_ctx(wm, b, c, 0, 0, 0, mode) - 3 * 2 : NULL;
        const size_t bi = det ? (size_t)(base - wm->ctx) : 0; /* base's index in wm->ctx */
        /* v9: the lean pairs of base's sets (rpl_win_lean_at(wm, bi + so, cell) is
         * lbase + so RPL_WIN_LEAN_CELLS 2 + cell 2) and the sign contexts of (b, c, mode)
         * (rpl_win_sign_ctx_of()'s terms: this base, then the group's and the classes') */
        rpl_rc_mix *const lbase = nbx ? rpl_win_lean_at(wm, bi, 0) : NULL;
        const rpl_rc_mix *const sbase = nbx ? &wm->sgn_ctx[rpl_win_sign_base(b, c, mode)] : NULL;
        /* group by group (rpl_win_group(): k in [end(g - 1), end(g))): the group's sums in
         * locals, each added in k's order from the group's value so far (the same sums, bit
         * for bit, as one frequency at a time) */
        for (unsigned g = 0; g < ng; g++) {
            const uint32_t k0 = g ? rpl_win_group_end(g - 1) : 0;
            const uint32_t k1 = rpl_win_group_end(g) < L ? rpl_win_group_end(g) : L;
            double kg = keep[g], dg = drop[g];
            int okg = drop_ok[g], nzg = nz[g];
            for (uint32_t k = k0; k < k1; k++) {
                const int32_t tpk = det ? 0 : rpl_win_tpred(wm, j, c, k);
                tp[c][k] = tpk;
                const double x = D->v[c][k] - (double)tpk; /* what the residual codes */
                const size_t so = det ? set_off(k, g, prev, ptop) : 0;
                const rpl_rc_msint_ctx *s = det ? base + so : NULL;
                const rpl_rc_mwide_ctx *ws = det ? NULL : rpl_win_wctx(wm, c, k, prev, mode);
                /* round(|x|) clamped: floor of y >= 0 is its truncation (a libm call saved;
                 * the same value, and NaN clamps too) */
                const double y = fabs(x) + 0.5;
                const double a =
                    y < (double)RPL_QUANT_MAX ? (double)(int64_t)y : (double)RPL_QUANT_MAX;
                int32_t r = (int32_t)(x < 0 ? -a : a);
                double e = x - r;
                /* before v9 (nbx 0, a constant in choose()'s copy for v4 .. v8) the set's own
                 * contexts: s is const here, the estimate does not adapt it; v9: the sign's by
                 * the earlier neighbours' values this band's coding or estimate has reached
                 * and prev's sign (read only where a sign is coded), the zero flag's and first
                 * magnitude bin's by the earlier neighbours' values as the sign's and the
                 * earlier components' values of this choice */
                const rpl_rc_mix *sg = NULL;
                rpl_rc_mix *z = NULL, *m0 = NULL;
                if (nbx) {
                    /* rpl_win_sign_ctx_of()'s classes (read only where a sign is coded) */
                    if (r)
                        sg = sbase + rpl_win_sign_gterm(g) +
                             rpl_win_sign_term(nsum[c * RPL_WIN_MAX + k],
                                               k == 0 ? 0 : rpl_win_sign_prev(prev));
                    /* s's index: bi + so; the cell rpl_win_lean_cell_of()'s */
                    z = lbase +
                        (so * RPL_WIN_LEAN_CELLS + (size_t)ncls[c * RPL_WIN_MAX + k] + cpk[k]) * 2;
                    m0 = z + 1;
                }
#define COST(v)                                                                                    \
    (!det  ? rpl_bitcost_mwide(&we->bc, ws, (v))                                                   \
     : nbx ? rpl_bitcost_msint(&we->bc, s, z, sg, m0, (v))                                         \
           : rpl_bitcost_msint(&we->bc, s, &s->zero, &s->sign, &s->mag[0], (v)))
                double best = e * e + lambda * COST(r);
                if (r != 0 && lambda > 0) {
                    const int32_t r1 = r > 0 ? r - 1 : r + 1;
                    const double e1 = x - r1;
                    if (fabs(e1) <= maxd) {
                        const double j1 = e1 * e1 + lambda * COST(r1);
#undef COST
                        if (j1 < best) {
                            best = j1;
                            r = r1;
                        }
                    }
                }
                /* the value must stay codable (a detail band's value is r itself, |r| <=
                 * RPL_QUANT_MAX by a's clamp) */
                if (!det) {
                    const int64_t v = (int64_t)tpk + r;
                    if (v > RPL_QUANT_MAX)
                        r = RPL_QUANT_MAX - tpk;
                    else if (v < -RPL_QUANT_MAX)
                        r = -RPL_QUANT_MAX - tpk;
                }
                ch->r[c][k] = r;
                if (nbx) {
                    const uint32_t av = r == 0 ? 0 : r == 1 || r == -1 ? 1 : 2;
                    cpk[k] = c == 0 || av > cpk[k] ? av : cpk[k];
                }
                kg += best;
                /* dropped: the residual 0 at this frequency and, as a context, for the next;
                 * its zero-flag cost is not paid when the group is beyond top */
                dg += x * x;
                okg &= fabs(x) <= maxd;
                nzg |= r != 0;
                prev = r;
            }
            keep[g] = kg, drop[g] = dg, drop_ok[g] = okg, nz[g] = nzg;
        }
    }
    unsigned natural = 0;
    for (unsigned g = 0; g < ng; g++)
        if (nz[g])
            natural = g + 1;
    /* the top: every candidate from natural down to 0, groups from it on zeroed */
    const unsigned ntop = two ? rpl_win_nbr_top(wm, j) : 0;
    double best = INFINITY, tail = 0; /* tail: the dropped cost of the groups >= t */
    for (unsigned g = natural; g < ng; g++)
        tail += drop[g]; /* (all zero there: drop is their distortion) */
    int tail_ok = 1;
    unsigned top = natural;
    for (int t = (int)natural; t >= 0; t--) {
        if (t < (int)natural) {
            tail += drop[t];
            tail_ok &= drop_ok[t] || !nz[t];
        }
        if (!tail_ok)
            break;
        double head = 0;
        for (int g = 0; g < t; g++)
            head += keep[g];
        /* the top bins: (top > i) for i < t, then a 0 unless t == ng */
        double bits = 0;
        for (unsigned i = 0; i < (unsigned)t; i++)
            bits += rpl_bitcost_mbin(&we->bc, rpl_win_top_ctx_at(wm, m, b, j, i, ntop, two), 1);
        if ((unsigned)t < ng)
            bits += rpl_bitcost_mbin(&we->bc, rpl_win_top_ctx_at(wm, m, b, j, (unsigned)t, ntop, two),
                                     0);
        const double cost = head + tail + lambda * bits;
        if (cost < best) {
            best = cost;
            top = (unsigned)t;
        }
    }
    const uint32_t nk = rpl_win_top_nk(top, L);
    for (unsigned c = 0; c < 3; c++) {
        for (uint32_t k = nk; k < L; k++)
            ch->r[c][k] = 0;
        if (det) { /* no transform-domain prediction: the value is the residual */
            memcpy(ch->c[c], ch->r[c], sizeof ch->c[c][0] * L);
            continue;
        }
        for (uint32_t k = 0; k < L; k++) {
            ch->c[c][k] = tp[c][k] + ch->r[c][k];
            wm->c0[(3 * j + c) * RPL_WIN_MAX + k] = ch->c[c][k];
        }
    }
    /* v9: the values the later coefficients' sign contexts read (in an estimate those of
     * this pass where it reached them; exact in the band's coding) */
    if (det && two)
        for (unsigned c = 0; c < 3; c++)
            rpl_win_cv_store(wm, 3 * j + c, ch->c[c], nk);
    ch->top = top;
    ch->cost = best;
}

/* Coefficient j's choice (choose_k()); dcm: DC_WRITE keeps its D and predictions in
 * we->dc[jj], we->pc (the band's first estimate), DC_READ takes them from there (its coding
 * in the same mode and fixed basis: the same u, predictions and table, so the same D bit
 * for bit), 0 neither. */
static void choose(const rpl_win_encoder *we, uint32_t b, size_t j, size_t jj,
                   const double *const *u, unsigned mode, unsigned kind, coef_choice *ch,
                   int32_t pred[3][RPL_WIN_MAX], int dcm)
{
    if (b == 0) {
        if (we->wm->nbctx)
            choose_k(we, b, j, jj, u, mode, kind, ch, pred, dcm, 1, 0);
        else
            choose_k(we, b, j, jj, u, mode, kind, ch, pred, dcm, 0, 0);
    } else if (we->wm->nbctx) {
        choose_k(we, b, j, jj, u, mode, kind, ch, pred, dcm, 1, 1);
    } else {
        choose_k(we, b, j, jj, u, mode, kind, ch, pred, dcm, 0, 1);
    }
}

/* The estimated cost of band b in mode with the basis kind (contexts frozen; the tops of
 * this window as the estimate goes: a coefficient's parent and neighbour come before it), of
 * every stride-th coefficient from the band's first, plus `extra`; or, as soon as the sum so
 * far reaches `limit` (exceeds it, unless ties lose), that sum: the candidate cannot be
 * chosen (every coefficient's cost is >= 0, and a rounded sum of non-negative terms never
 * falls, so the whole is at least as far beyond; the same choice as the whole sum's, on
 * every build). wm->top is restored afterwards; band 0's wm->c0 entries are rewritten by
 * the next pass before they are read (with stride 1: band_basis()). */
static double band_cost_dc(rpl_win_encoder *we, uint32_t b, const double *const *u,
                           size_t count, unsigned mode, unsigned kind, size_t stride,
                           uint8_t *saved, double extra, double limit, int ties_lose, int keep)
{
    rpl_win_model *wm = we->wm;
    const size_t j0 = we->m->band_start[b];
    memcpy(saved, wm->top + j0, count);
    double total = 0;
    if (keep) {
        we->dc_mode = mode;
        we->dc_kind = kind;
        we->dc_n = 0;
    }
    for (size_t jj = 0; jj < count; jj += stride) {
        coef_choice ch;
        int32_t pred[3][RPL_WIN_MAX];
        const int w = keep && jj < we->ndc;
        choose(we, b, j0 + jj, jj, u, mode, kind, &ch, pred, w ? DC_WRITE : 0);
        if (w)
            we->dc_n = jj + 1;
        total += ch.cost;
        wm->top[j0 + jj] = (uint8_t)ch.top;
        const double sum = total + extra;
        if (sum > limit || (ties_lose && sum == limit))
            break;
    }
    memcpy(wm->top + j0, saved, count);
    return total + extra;
}

/* band_cost_dc() keeping nothing. */
static double band_cost(rpl_win_encoder *we, uint32_t b, const double *const *u, size_t count,
                        unsigned mode, unsigned kind, size_t stride, uint8_t *saved,
                        double extra, double limit, int ties_lose)
{
    return band_cost_dc(we, b, u, count, mode, kind, stride, saved, extra, limit, ties_lose, 0);
}

/* The band's candidates (a mode and a basis) and the search for the cheapest. Ties prefer
 * delta, then intra, linear, long (rank), each with its v4 basis before the other. */
static const unsigned mode_rank[RPL_COEF_NMODES] = {[RPL_COEF_DELTA] = 0, [RPL_COEF_INTRA] = 1,
                                                    [RPL_COEF_LINEAR] = 2, [RPL_COEF_LONG] = 3};
static const unsigned mode_order[RPL_COEF_NMODES] = {RPL_COEF_DELTA, RPL_COEF_INTRA,
                                                     RPL_COEF_LINEAR, RPL_COEF_LONG};

typedef struct band_search {
    rpl_win_encoder *we;
    uint32_t b;
    const double *const *u;
    size_t count;
    double mbits[RPL_COEF_NMODES]; /* the mode bins' cost */
    unsigned mode, kind;           /* the best so far */
    double best;                   /* its cost (INFINITY: none yet) */
    int sampled;                   /* 1: band_basis() chose kind from a sample, best is
                                      the other basis's */
    uint8_t tried[RPL_COEF_NMODES]; /* bit k: (mode, kind k) estimated */
} band_search;

static unsigned cand_rank(unsigned mode, unsigned kind)
{
    return 2 * mode_rank[mode] + (kind != rpl_win_mode_kind(mode));
}

/* The bits of the band's head with (mode, fixed basis kind), the learned-basis bin (where
 * coded) at `learned`: the mode bins, the basis bin, the learned bin. */
static double head_bits(const band_search *s, unsigned mode, unsigned kind, int learned)
{
    const rpl_win_encoder *we = s->we;
    rpl_win_model *wm = we->wm;
    double bits = s->mbits[mode];
    if (rpl_win_learn_ok(wm, s->b, s->count))
        bits += rpl_bitcost_bin(&we->bc, rpl_win_learn_bin(wm, s->b), learned);
    if (wm->basis_bin)
        bits += rpl_bitcost_bin(&we->bc, rpl_win_basis_ctx(wm, s->b, mode), kind);
    return bits;
}

/* Estimates (mode, kind) against the best so far, once. */
static void band_try(band_search *s, unsigned mode, unsigned kind)
{
    if (s->tried[mode] & (1u << kind))
        return;
    s->tried[mode] |= (uint8_t)(1u << kind);
    rpl_win_encoder *we = s->we;
    const double bits = head_bits(s, mode, kind, 0);
    const int first = s->best == INFINITY;
    const int ties_lose = !first && cand_rank(mode, kind) > cand_rank(s->mode, s->kind);
    /* the band's first estimate (most often its mode and basis: the last window's) keeps
     * its D for the coding (we->dc; a fixed basis only: the learned one changes) */
    const double cst = band_cost_dc(we, s->b, s->u, s->count, mode, kind, 1, we->saved,
                                    we->lambda * bits, s->best, ties_lose,
                                    first && kind != RPL_WIN_LEARNED && we->dc);
    if (first || cst < s->best || (cst == s->best && !ties_lose)) {
        s->best = cst;
        s->mode = mode;
        s->kind = kind;
    }
}

/* The most coefficients of a band whose other basis is estimated in full (band_basis()):
 * 256 cost 2.75 % more of cloth-flag's encode instructions than main, 64 1.24 % (and the
 * same bytes within 0.3 %, either sign). */
#define BASIS_SAMPLE 64

/* The best mode's other basis: estimated in full in band 0 (whose estimate predicts each
 * coefficient from its earlier neighbours': they must all be estimated) and in a band of at
 * most BASIS_SAMPLE coefficients; in a larger one both bases of the mode on every stride-th
 * coefficient (stride = ceil(count / BASIS_SAMPLE): at most BASIS_SAMPLE each), each sum
 * scaled by the stride and the basis bin's cost added, the chosen basis kept on a tie. In
 * full, the extra estimate costs the encoder a band pass (measured: docs/results.md "The
 * basis per band and window"); s->best is no longer the band's cost afterwards (nothing
 * reads it). */
static void band_basis(band_search *s)
{
    const unsigned mode = s->mode, kind = s->kind, other = RPL_WIN_KINDS - 1 - kind;
    if (s->b == 0 || s->count <= BASIS_SAMPLE) {
        band_try(s, mode, other);
        return;
    }
    if (s->tried[mode] & (1u << other))
        return;
    s->tried[mode] |= (uint8_t)(1u << other);
    rpl_win_encoder *we = s->we;
    const rpl_win_model *wm = we->wm;
    const size_t stride = (s->count + BASIS_SAMPLE - 1) / BASIS_SAMPLE;
    rpl_rc_prob *bctx = rpl_win_basis_ctx(wm, s->b, mode);
    const double ck = (double)stride * band_cost(we, s->b, s->u, s->count, mode, kind, stride,
                                                 we->saved, 0, INFINITY, 0) +
                      we->lambda * rpl_bitcost_bin(&we->bc, bctx, kind);
    const double co = (double)stride * band_cost(we, s->b, s->u, s->count, mode, other, stride,
                                                 we->saved, 0, INFINITY, 0) +
                      we->lambda * rpl_bitcost_bin(&we->bc, bctx, other);
    if (co < ck) {
        s->kind = other;
        s->sampled = 1;
    }
}

/* The bits of band b's learned basis of r vectors q (after its bin): r - 1 in 3 bypass bins,
 * then each vector's entries, the first as itself, the others as the change. */
static double learned_bits(const rpl_win_encoder *we, uint32_t b, const int32_t *q, uint32_t r)
{
    rpl_win_model *wm = we->wm;
    const uint32_t L = wm->len;
    double bits = 3;
    for (uint32_t k = 0; k < r; k++)
        for (uint32_t t = 0; t < L; t++)
            bits += rpl_bitcost_sint(&we->bc, rpl_win_learn_ctx(wm, b, k, t),
                                     q[k * L + t] - (t ? q[k * L + t - 1] : 0));
    return bits;
}

static void put_learned(rpl_win_encoder *we, uint32_t b, const int32_t *q, uint32_t r)
{
    rpl_win_model *wm = we->wm;
    const uint32_t L = wm->len;
    rpl_rc_enc_bypass(we->rc, r - 1, 3);
    for (uint32_t k = 0; k < r; k++)
        for (uint32_t t = 0; t < L; t++)
            rpl_rc_enc_sint(we->rc, rpl_win_learn_ctx(wm, b, k, t),
                            q[k * L + t] - (t ? q[k * L + t - 1] : 0));
}

/* The most coefficients of a detail band whose trajectories make its covariance: a larger
 * band's every stride-th (the KLT of 3 COV_SAMPLE trajectories of up to 32 frames is as
 * good, and the covariance's L^2 / 2 products per trajectory were 5 % of elastic-cow's
 * encode with every one). */
#define COV_SAMPLE 512

/* The L x L covariance of what band b codes in s's mode, upper triangle and mirrored, into
 * cov: band 0 its residual trajectories minus their predicting vertices' mean (earlier
 * neighbours, from v6 on virtual ones where there are none: the transform domain's
 * prediction rpl_win_tpred(), linear up to its rounding), a detail band its residual
 * trajectories themselves (their coefficients are coded as they are) of at most COV_SAMPLE
 * of its coefficients, each damped by its energy (rpl_win_cov_damped(),
 * RPL_WIN_KLT_DAMP). The trajectories are kept in
 * we->traj (band 0's for the neighbours, a detail band's for the damping's mean). 0 when
 * we->traj cannot grow (then no learned basis: the same stream as without one). */
static int band_cov(band_search *s, double cov[RPL_WIN_MAX][RPL_WIN_MAX])
{
    rpl_win_encoder *we = s->we;
    rpl_win_model *wm = we->wm;
    const rpl_coef_model *m = we->m;
    const uint32_t L = wm->len, j0 = m->band_start[s->b];
    const double inv = 1.0 / (double)(1 << RPL_WIN_FRAC);
    /* a detail band's covariance from every cstride-th coefficient, COV_SAMPLE at most */
    const size_t cstride = s->b == 0 ? 1 : (s->count + COV_SAMPLE - 1) / COV_SAMPLE;
    const size_t nt = (s->count + cstride - 1) / cstride; /* the trajectories kept */
    if (nt > we->ntraj) {
        double *g = realloc(we->traj, sizeof *g * 3 * RPL_WIN_MAX * nt);
        if (!g)
            return 0;
        we->traj = g;
        we->ntraj = nt;
    }
    double *d = we->traj;
    for (uint32_t t = 0; t < L; t++)
        for (uint32_t t2 = 0; t2 < L; t2++)
            cov[t][t2] = 0;
    for (size_t i = 0; i < nt; i++)
        for (unsigned c = 0; c < 3; c++) {
            const size_t jj = i * cstride;
            int32_t pred[RPL_WIN_MAX];
            double *x = d + (3 * i + c) * RPL_WIN_MAX;
            rpl_win_predict(wm, m, 3 * (j0 + jj) + c, s->mode, pred);
            for (uint32_t t = 0; t < L; t++)
                x[t] = (s->u[t][3 * jj + c] - (double)pred[t]) * inv;
        }
    if (s->b != 0)
        rpl_win_cov_damped(d, 3 * nt, L, RPL_WIN_KLT_DAMP, cov);
    /* band 0: each trajectory minus its predicting vertices' mean (earlier neighbours, v6's
     * virtual ones where it has none) */
    for (size_t jj = 0; s->b == 0 && jj < s->count; jj++)
        for (unsigned c = 0; c < 3; c++) {
            double e[RPL_WIN_MAX];
            const double *x = d + (3 * jj + c) * RPL_WIN_MAX;
            uint32_t z;
            const uint32_t *nb = rpl_win_pred_list(wm, j0 + jj, &z);
            for (uint32_t t = 0; t < L; t++) {
                double sum = 0;
                for (uint32_t n = 0; n < z; n++)
                    sum += d[(3 * (size_t)nb[n] + c) * RPL_WIN_MAX + t];
                e[t] = x[t] - (z ? sum / (double)z : 0.0);
            }
            for (uint32_t t = 0; t < L; t++)
                for (uint32_t t2 = t; t2 < L; t2++)
                    cov[t][t2] += e[t] * e[t2];
        }
    for (uint32_t t = 0; t < L; t++)
        for (uint32_t t2 = 0; t2 < t; t2++)
            cov[t][t2] = cov[t2][t];
    return 1;
}

/* The most coefficients of a detail band whose learned candidates are each estimated in
 * full; a larger band's are first estimated on every stride-th coefficient (stride =
 * ceil(count / LEARN_SAMPLE)), as band_basis() does. */
#define LEARN_SAMPLE 64

/* A large detail band's learned candidates on a sample: s's fixed basis and the learned
 * bases of r = 1 .. rmax of the vectors qq (after the basis bin: bits0), each on every
 * stride-th coefficient, the sums scaled by the stride and the bits of the head and basis
 * added (a learned estimate stops early once it cannot beat the best so far: band_cost()).
 * Returns the r of the cheapest learned basis when it is cheaper than the fixed one, else 0
 * (also where a table cannot be made: rpl_win_basis_learned()). Leaves
 * wm->basis[RPL_WIN_LEARNED] and we->ft[RPL_WIN_LEARNED] set to any candidate's. */
static uint32_t learned_sample(band_search *s, const int32_t *qq, uint32_t rmax, double bits0)
{
    rpl_win_encoder *we = s->we;
    rpl_win_model *wm = we->wm;
    const uint32_t L = wm->len;
    const size_t stride = (s->count + LEARN_SAMPLE - 1) / LEARN_SAMPLE;
    const double sd = (double)stride;
    double best = sd * band_cost(we, s->b, s->u, s->count, s->mode, s->kind, stride, we->saved,
                                 0, INFINITY, 0) +
                  we->lambda * head_bits(s, s->mode, s->kind, 0);
    uint32_t br = 0;
    for (uint32_t k = 0; k < rmax; k++) {
        if (rpl_win_basis_learned(&wm->basis[RPL_WIN_LEARNED], L, qq, k + 1, s->kind))
            break;
        rpl_win_ftable_init(&we->ft[RPL_WIN_LEARNED], &wm->basis[RPL_WIN_LEARNED]);
        const double extra = we->lambda * (bits0 + learned_bits(we, s->b, qq, k + 1));
        const double cst = sd * band_cost(we, s->b, s->u, s->count, s->mode, RPL_WIN_LEARNED,
                                          stride, we->saved, 0, (best - extra) / sd, 1) +
                           extra;
        if (cst < best) {
            best = cst;
            br = k + 1;
        }
    }
    return br;
}

/* Band b's learned basis against the best of the fixed ones (s: estimated in full in band
 * 0 and in a band of at most BASIS_SAMPLE coefficients, band_basis(); a larger band's best
 * is estimated in full first where its kind came from the sample): the eigenvectors of the
 * L x L covariance of what the band codes in s's mode (band_cov(): the KLT of the window),
 * the first r for r = 1 .. learn quantised to RPL_WIN_LEARN_BITS, each made the table
 * rpl_win_basis_learned() gives (the decoder's: the forward transform is its transpose)
 * and estimated as the band's candidates are, the basis's bits included, every r tried (an
 * estimate stops early once it cannot win: band_cost()); in a detail band of more than
 * LEARN_SAMPLE coefficients only the r a sample finds cheapest (learned_sample()), and none
 * where the sample finds the fixed basis cheaper. None is estimated where the KLT's
 * cue says no r can pay (winklt.h): the same as a trial that lost, nothing the coding
 * reads is changed. The cheapest wins (ties: the fixed basis); then
 * wm->basis[RPL_WIN_LEARNED] and we->ft[RPL_WIN_LEARNED] hold its table, and *r and q its
 * vectors. Returns whether it won. */
static int band_learned(band_search *s, uint32_t learn, uint32_t *r, int32_t *q)
{
    rpl_win_encoder *we = s->we;
    rpl_win_model *wm = we->wm;
    const uint32_t L = wm->len;
    uint32_t rmax = learn < RPL_WIN_LEARN_MAX ? learn : RPL_WIN_LEARN_MAX;
    if (rmax > L)
        rmax = L;
    if (L < 2 || !rmax)
        return 0;
    double cov[RPL_WIN_MAX][RPL_WIN_MAX];
    if (!band_cov(s, cov))
        return 0;
    double v[RPL_WIN_MAX][RPL_WIN_MAX];
    const double tail = s->b ? RPL_WIN_KLT_TAIL_DETAIL : RPL_WIN_KLT_TAIL;
    if (!rpl_win_klt(cov, L, &wm->basis[s->kind], rmax, tail, v))
        return 0; /* the cue: no r can pay (winklt.h) */
    const uint32_t mode = s->mode;
    int32_t qq[RPL_WIN_LEARN_MAX * RPL_WIN_MAX];
    const double scale = (double)(1 << RPL_WIN_LEARN_BITS);
    for (uint32_t k = 0; k < rmax; k++) /* the vectors; the first r make basis r */
        for (uint32_t t = 0; t < L; t++) {
            const double x = floor(v[k][t] * scale + 0.5);
            qq[k * L + t] = (int32_t)(x > scale ? scale : x < -scale ? -scale : x);
        }
    const double bits0 = head_bits(s, mode, s->kind, 1);
    /* a detail band larger than LEARN_SAMPLE: r from a sample (learned_sample()), then only
     * that r estimated in full */
    uint32_t r0 = 1, r1 = rmax;
    if (s->b && s->count > LEARN_SAMPLE) {
        if (!(r0 = r1 = learned_sample(s, qq, rmax, bits0)))
            return 0;
    }
    if (s->sampled) /* the best's own estimate, in full */
        s->best = band_cost(we, s->b, s->u, s->count, mode, s->kind, 1, we->saved,
                            we->lambda * head_bits(s, mode, s->kind, 0), INFINITY, 0);
    double best = s->best;
    uint32_t br = 0;
    for (uint32_t k = r0 - 1; k < r1; k++) {
        if (rpl_win_basis_learned(&wm->basis[RPL_WIN_LEARNED], L, qq, k + 1, s->kind))
            break;
        rpl_win_ftable_init(&we->ft[RPL_WIN_LEARNED], &wm->basis[RPL_WIN_LEARNED]);
        const double bits = bits0 + learned_bits(we, s->b, qq, k + 1);
        const double cst = band_cost(we, s->b, s->u, s->count, mode, RPL_WIN_LEARNED, 1,
                                     we->saved, we->lambda * bits, best, 1);
        if (cst < best) {
            best = cst;
            br = k + 1;
        }
    }
    if (!br)
        return 0;
    *r = br;
    memcpy(q, qq, sizeof *q * br * L);
    rpl_win_basis_learned(&wm->basis[RPL_WIN_LEARNED], L, q, br, s->kind); /* the winner's */
    rpl_win_ftable_init(&we->ft[RPL_WIN_LEARNED], &wm->basis[RPL_WIN_LEARNED]);
    return 1;
}

/* Codes coefficient j's top bins ((top > i) for i < ng, up to the first 0) for a constant
 * two = wm->nbctx (rpl_rc_enc_mbit(): no test per bin). */
static inline __attribute__((always_inline)) void code_top(rpl_win_encoder *we, uint32_t b,
                                                           size_t j, unsigned top, unsigned ng,
                                                           const int two)
{
    const rpl_win_model *wm = we->wm;
    const unsigned ntop = two ? rpl_win_nbr_top(wm, j) : 0;
    for (unsigned i = 0; i < ng; i++) {
        const unsigned bin = top > i;
        rpl_rc_enc_mbit(we->rc, rpl_win_top_ctx_at(wm, we->m, b, j, i, ntop, two), bin, two);
        if (!bin)
            break;
    }
}

#ifdef RPL_WIN_DUMP
#include <stdio.h>
/* A measurement build's hook (meson setup -Dc_args=-DRPL_WIN_DUMP; never a default build):
 * appends each coded band's residual trajectories, the values the transform takes, to the
 * file named by the environment's RPL_WIN_DUMP: per band a head of u32 band, count, L, mode,
 * kind, then count x 3 x L doubles (entry-major, in steps of the band's quantiser) of
 * u - pred. bench/winbasis_measure.py reads it. Not thread-safe (--threads 1), and every
 * coding of a window is written (use --window-search off, --hierarchy static, a fixed
 * --step). */
/* The dump file named by the environment's var, opened for appending on first use into *f;
 * NULL when var is unset or the file cannot be opened. */
static FILE *dump_file(const char *var, FILE **f)
{
    const char *path = getenv(var);
    if (path && !*f)
        *f = fopen(path, "ab");
    return path ? *f : NULL;
}

static void dump_band(const rpl_win_encoder *we, uint32_t b, const double *const *u,
                      size_t count, unsigned mode, unsigned kind)
{
    static FILE *file;
    FILE *f = dump_file("RPL_WIN_DUMP", &file);
    if (!f)
        return;
    const uint32_t L = we->wm->len, j0 = we->m->band_start[b];
    const uint32_t head[5] = {b, (uint32_t)count, L, mode, kind};
    fwrite(head, sizeof head, 1, f);
    const double inv = 1.0 / (double)(1 << RPL_WIN_FRAC);
    for (size_t jj = 0; jj < count; jj++)
        for (unsigned c = 0; c < 3; c++) {
            int32_t pred[RPL_WIN_MAX];
            double d[RPL_WIN_MAX];
            rpl_win_predict(we->wm, we->m, 3 * (j0 + jj) + c, mode, pred);
            for (uint32_t t = 0; t < L; t++)
                d[t] = (u[t][3 * jj + c] - (double)pred[t]) * inv;
            fwrite(d, sizeof *d, L, f);
        }
    fflush(f);
}

/* The second measurement hook (bench/subspace_measure.py): appends each coded band's values
 * as a whole, to the file named by RPL_WIN_DUMP_U: a head of u32 band, count, L, mode, kind,
 * the window's first frame in the block (m->t), for band 0 its neighbour lists (u32
 * nstart[0 .. count], then the nstart[count] nbr), then in steps of the band's quantiser the
 * count x 3 values q1 of the frame before the window, the count x 3 x L inputs u and the
 * count x 3 x L reconstructed values out (entry-major), all doubles. What a predictor from
 * the block's past decoded frames would see: the earlier windows' out. Same caveats. */
static void dump_values(const rpl_win_encoder *we, uint32_t b, const double *const *u,
                        size_t count, unsigned mode, unsigned kind, int32_t *const *out)
{
    static FILE *file;
    FILE *f = dump_file("RPL_WIN_DUMP_U", &file);
    if (!f)
        return;
    const uint32_t L = we->wm->len, j0 = we->m->band_start[b];
    const uint32_t head[6] = {b, (uint32_t)count, L, mode, kind, we->m->t};
    fwrite(head, sizeof head, 1, f);
    if (b == 0) { /* band 0's neighbour lists (rpl_win_tpred()): nstart[0 .. count], nbr */
        fwrite(we->wm->nstart, sizeof *we->wm->nstart, count + 1, f);
        fwrite(we->wm->nbr, sizeof *we->wm->nbr, we->wm->nstart[count], f);
    }
    const double inv = 1.0 / (double)(1 << RPL_WIN_FRAC);
    for (size_t i = 0; i < 3 * count; i++) {
        const double q1 = (double)we->m->prev[3 * j0 + i] * inv;
        fwrite(&q1, sizeof q1, 1, f);
    }
    for (int which = 0; which < 2; which++)
        for (size_t i = 0; i < 3 * count; i++) {
            double d[RPL_WIN_MAX];
            for (uint32_t t = 0; t < L; t++)
                d[t] = (which ? (double)out[t][i] : u[t][i]) * inv;
            fwrite(d, sizeof *d, L, f);
        }
    fflush(f);
}
#endif

double rpl_win_encode_band(rpl_win_encoder *we, uint32_t b, const double *const *u,
                           size_t count, int32_t *const *out)
{
    double dev = 0; /* the largest |reconstruction - value|, fixed-point */
    rpl_win_model *wm = we->wm;
    rpl_coef_model *m = we->m;
    const uint32_t L = wm->len;
    const unsigned ng = rpl_win_group(L - 1) + 1;
    const size_t j0 = m->band_start[b];
    rpl_rc_prob *mc = &wm->mode_ctx[3 * (size_t)b];
    const int lok = rpl_win_long_ok(m, L);
    const rpl_bitcost *bc = &we->bc;
    band_search s = {.we = we, .b = b, .u = u, .count = count, .best = INFINITY};
    /* we->dc for this band (none kept yet); grown to its count (at most RPL_WIN_DC_MAX): on
     * failure none is kept, the same choices */
    we->dc_n = 0;
    const size_t ndc = count < RPL_WIN_DC_MAX ? count : RPL_WIN_DC_MAX;
    if (ndc > we->ndc) {
        rpl_win_traj3 *dc = realloc(we->dc, sizeof *dc * ndc);
        if (dc)
            we->dc = dc;
        int32_t *pc = dc ? realloc(we->pc, sizeof *pc * 3 * RPL_WIN_MAX * ndc) : NULL;
        if (pc)
            we->pc = pc;
        we->ndc = dc && pc ? ndc : 0;
        if (!we->ndc) { /* keep none: free both, try again at the next band */
            free(we->dc);
            free(we->pc);
            we->dc = NULL;
            we->pc = NULL;
        }
    }
    s.mbits[RPL_COEF_INTRA] = rpl_bitcost_bin(bc, &mc[0], 0);
    s.mbits[RPL_COEF_DELTA] = rpl_bitcost_bin(bc, &mc[0], 1) + rpl_bitcost_bin(bc, &mc[1], 0);
    s.mbits[RPL_COEF_LINEAR] = rpl_bitcost_bin(bc, &mc[0], 1) + rpl_bitcost_bin(bc, &mc[1], 1) +
                               (lok ? rpl_bitcost_bin(bc, &mc[2], 0) : 0.0);
    s.mbits[RPL_COEF_LONG] = rpl_bitcost_bin(bc, &mc[0], 1) + rpl_bitcost_bin(bc, &mc[1], 1) +
                             rpl_bitcost_bin(bc, &mc[2], 1);
    const unsigned nmodes = lok ? 4u : 3u;
    if (we->ft[0].len != L)
        for (unsigned k = 0; k < RPL_WIN_KINDS; k++)
            rpl_win_ftable_init(&we->ft[k], &wm->basis[k]);
    /* the band's mode and basis in the last window first: most often the best, so that the
     * others' estimates stop early (band_cost()); the choice is the same in any order */
    const int last_ok = wm->mode[b] < RPL_COEF_NMODES && mode_rank[wm->mode[b]] < nmodes &&
                        wm->kind[b] < RPL_WIN_KINDS &&
                        (wm->basis_bin || wm->kind[b] == rpl_win_mode_kind(wm->mode[b]));
    if (last_ok)
        band_try(&s, wm->mode[b], wm->kind[b]);
    else
        band_try(&s, RPL_COEF_DELTA, rpl_win_mode_kind(RPL_COEF_DELTA));
    for (unsigned k = 0; k < nmodes; k++)
        band_try(&s, mode_order[k], rpl_win_mode_kind(mode_order[k]));
    /* the other basis of the best mode only: the basis and the mode's gains are nearly
     * independent (measured: docs/results.md "The basis per band and window") */
    if (wm->basis_bin)
        band_basis(&s);
    uint32_t lr = 0;
    int32_t lq[RPL_WIN_LEARN_MAX * RPL_WIN_MAX];
    const uint32_t learn = b ? we->learn_detail : we->learn;
    const int learn_ok = rpl_win_learn_ok(wm, b, count);
    const int learned = learn_ok && learn && band_learned(&s, learn, &lr, lq);
    const unsigned mode = s.mode, fixed = s.kind, kind = learned ? RPL_WIN_LEARNED : fixed;
    rpl_rc_enc_bit(we->rc, &mc[0], mode != RPL_COEF_INTRA);
    if (mode != RPL_COEF_INTRA)
        rpl_rc_enc_bit(we->rc, &mc[1], mode != RPL_COEF_DELTA);
    if ((mode == RPL_COEF_LINEAR || mode == RPL_COEF_LONG) && lok)
        rpl_rc_enc_bit(we->rc, &mc[2], mode == RPL_COEF_LONG);
    if (wm->basis_bin)
        rpl_rc_enc_bit(we->rc, rpl_win_basis_ctx(wm, b, mode), fixed);
    if (learn_ok)
        rpl_rc_enc_bit(we->rc, rpl_win_learn_bin(wm, b), learned);
    if (learned) {
        put_learned(we, b, lq, lr);
        if (b)
            we->learned_detail++;
        else
            we->learned++;
    }
    we->bands[mode]++;
    we->other_basis += fixed != rpl_win_mode_kind(mode);
    wm->mode[b] = (uint8_t)mode;
    wm->kind[b] = (uint8_t)kind;
    const rpl_win_basis *basis = &wm->basis[kind];
#ifdef RPL_WIN_DUMP
    dump_band(we, b, u, count, mode, kind);
#endif
    /* the first estimate's D where it was of this mode and basis */
    const size_t dc_n = kind == we->dc_kind && mode == we->dc_mode ? we->dc_n : 0;
    for (size_t jj = 0; jj < count; jj++) {
        const size_t j = j0 + jj;
        coef_choice ch;
        int32_t pred[3][RPL_WIN_MAX];
        choose(we, b, j, jj, u, mode, kind, &ch, pred, jj < dc_n ? DC_READ : 0);
        const unsigned ptop = rpl_win_parent_top(wm, m, j);
        const int two = wm->nbctx;
        if (two)
            code_top(we, b, j, ch.top, ng, 1);
        else
            code_top(we, b, j, ch.top, ng, 0);
        wm->top[j] = (uint8_t)ch.top;
        const uint32_t nk = rpl_win_top_nk(ch.top, L);
        const int16_t *ns = ch.nbf ? ch.nsum : nzero, *nc = ch.nbf ? ch.ncls : nzero;
        for (unsigned c = 0; c < 3; c++) {
            int32_t prev = 0;
            for (uint32_t k = 0; k < nk; k++) {
                const int32_t r = ch.r[c][k];
                if (b && r) {
                    we->nz++;
                    we->nz_top += group_of[k] + 1u == ng;
                }
                if (b) {
                    const size_t si = rpl_win_ctx_index(b, c, k, prev, ptop, mode);
                    rpl_rc_msint_ctx *set = &wm->ctx[si];
                    rpl_rc_mix *zero = &set->zero, *mag0 = &set->mag[0], *sign = &set->sign;
                    if (two) {
                        /* rpl_win_lean_cell() and rpl_win_sign_ctx() from choose()'s
                         * neighbour classes; the components' max from ch.r (what j's
                         * stored values at (d < c, k) hold, clamped: the same class) */
                        const unsigned i = c * RPL_WIN_MAX + k;
                        uint32_t cmax = 0;
                        for (unsigned d = 0; d < c; d++) {
                            const int32_t x = ch.r[d][k];
                            const uint32_t ax = (uint32_t)(x < 0 ? -(int64_t)x : x);
                            cmax = ax > cmax ? ax : cmax;
                        }
                        zero = rpl_win_lean_at(wm, si, (unsigned)nc[i] + rpl_win_lean_cp(c, cmax));
                        mag0 = zero + 1;
                        sign = rpl_win_sign_ctx_of(wm, b, c, k, ns[i], prev, mode);
                    }
                    rpl_rc_enc_msint(we->rc, set, zero, sign, mag0, r, two);
                } else {
                    rpl_rc_enc_mwide(we->rc, rpl_win_wctx(wm, c, k, prev, mode), r, two);
                }
                prev = r;
            }
            /* frame t's value of entry jj into out[t] + 3 jj + c: the inverse's stride is
             * the distance between the frames' arrays, which need not be regular, so it
             * runs once per frame row through a local */
            int32_t v[RPL_WIN_MAX];
            rpl_win_inverse(&wm->kern, basis, ch.c[c], b == 0 ? L : nk, pred[c], v, 1);
            for (uint32_t t = 0; t < L; t++) {
                out[t][3 * jj + c] = v[t];
                /* fmax() without the call: the larger (a NaN, had one come, kept out) */
                const double d = fabs((double)v[t] - u[t][3 * jj + c]);
                dev = d > dev ? d : dev;
            }
        }
    }
#ifdef RPL_WIN_DUMP
    dump_values(we, b, u, count, mode, kind, out);
#endif
    return dev / (double)(1 << RPL_WIN_FRAC);
}
