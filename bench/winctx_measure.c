/* Offline evaluation of context maps for the window coefficients (issue 12 item 1,
 * docs/results.md "Context modelling of the window coefficients").
 *
 * Reads the decoder's dump of every window coefficient (src/common/winmodel.c, a
 * measurement build: meson setup B -Dc_args=-DRPL_WIN_DUMP, then RPL_WIN_DUMP_DEC=D.bin
 * B/cli/ripple decode S.rpl -o out.pc2 -q -f) and codes the same symbols again, with the
 * same binarisation, under several context maps and adaptation rules, summing each bin's
 * ideal code length -log2 p of the adaptive model (the range coder's cost within ~0.01 %).
 * Variant "base" is codec v6's map and rcmodel.h's rule exactly: its bits are the stream's
 * tops, values and band 0 (the window chunks' other bins, the modes and bases, are not
 * counted). It prints, per variant, the bits of tops, zero flags, signs, magnitudes, band 0,
 * the total and its saving against base, and the work a neighbour feature adds (bands >= 1:
 * value symbols and top bins, and their earlier neighbours each).
 *
 * The variants are V[] below, each a set of features (F_*: what splits a context, and how)
 * and a rule (rcmodel.h's schedule with a rate cap, or two caps mixed: p0 the mean of two
 * estimates updated from one count). Everything but the contexts' choice is base's: the
 * binarisation (rcmodel.h's signed and wide integers, the unary top), the tops' and
 * values' order, the encoder's decisions (those of the dumped stream).
 *
 * build: bench/meson.build (BUILD/bench/winctx_measure), or by hand: cc -O2 -std=c11 -I src
 *        -I include bench/winctx_measure.c -o winctx_measure -lm
 * usage: winctx_measure [-w] DUMP.bin...   (-w: contexts trained on the dump first)
 * A measurement tool: no test runs it. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/rcmodel.h"

#define MAXL 32
#define MAXB 64
#define GROUPS 6

/* ---- the adaptive model: rcmodel.h's rule with a cap on the rate, or two rates mixed ---- */
typedef struct prob {
    uint16_t a, b, n; /* a: the (first) estimate of p0; b: the second (mixes) */
} prob;

typedef struct rule {
    unsigned rmax_a, rmax_b; /* rate caps; rmax_b 0: one estimate */
} rule;

static double lg[RPL_RC_PROB_ONE + 1];

static unsigned rate_of(unsigned n, unsigned rmax)
{
    /* rcmodel's schedule, 3 + (n >= 4) + (n >= 12) + (n >= 28) + (n >= 60) + ...: a
     * running average until the cap */
    unsigned r = 3, t = 4;
    while (r < rmax && n >= t) {
        r++;
        t = 2 * t + 4;
    }
    return r;
}

static double code(const rule *ru, prob *p, unsigned bin)
{
    if (!p->a)
        p->a = p->b = RPL_RC_PROB_ONE / 2, p->n = 0; /* fresh (alloc_variants()) */
    unsigned p0 = ru->rmax_b ? (p->a + p->b + 1) >> 1 : p->a;
    if (p0 < 1)
        p0 = 1;
    if (p0 > RPL_RC_PROB_ONE - 1)
        p0 = RPL_RC_PROB_ONE - 1;
    const double c = bin ? lg[RPL_RC_PROB_ONE - p0] : lg[p0];
    const unsigned ra = rate_of(p->n, ru->rmax_a);
    p->a = (uint16_t)(bin ? (unsigned)p->a - (p->a >> ra) : p->a + ((RPL_RC_PROB_ONE - p->a) >> ra));
    if (ru->rmax_b) {
        const unsigned rb = rate_of(p->n, ru->rmax_b);
        p->b = (uint16_t)(bin ? (unsigned)p->b - (p->b >> rb) : p->b + ((RPL_RC_PROB_ONE - p->b) >> rb));
    }
    if (p->n < 1000)
        p->n++;
    return c;
}

/* a signed integer's context set, as rcmodel.h's */
typedef struct sset {
    prob zero, sign, mag[RPL_RC_SINT_UNARY];
} sset;

typedef struct wset {
    prob zero, sign, exp[RPL_RC_WIDE_EXP], msb[RPL_RC_WIDE_EXP];
} wset;

enum { C_TOP, C_ZERO, C_SIGN, C_MAG, C_B0, C_N };

/* s: the set of the zero flag and the first magnitude bin; sign: the sign's; rest: the set
 * of the other magnitude bins */
static void code_sint(const rule *ru, sset *s, prob *sign, sset *rest, int32_t v, double *bits)
{
    bits[C_ZERO] += code(ru, &s->zero, v != 0);
    if (!v)
        return;
    bits[C_SIGN] += code(ru, sign, v < 0);
    const uint32_t m = v < 0 ? (uint32_t)-(int64_t)v : (uint32_t)v;
    unsigned i = 0;
    for (; i < m - 1 && i < RPL_RC_SINT_UNARY; i++)
        bits[C_MAG] += code(ru, &(i ? rest : s)->mag[i], 1);
    if (m - 1 < RPL_RC_SINT_UNARY) {
        bits[C_MAG] += code(ru, &(m - 1 ? rest : s)->mag[m - 1], 0);
        return;
    }
    const uint32_t u = m - RPL_RC_SINT_UNARY;
    unsigned k = 0;
    while ((u >> k) > 1)
        k++;
    bits[C_MAG] += 2 * k + 1;
}

static void code_wide(const rule *ru, wset *s, int32_t v, double *bits)
{
    bits[C_B0] += code(ru, &s->zero, v != 0);
    if (!v)
        return;
    bits[C_B0] += code(ru, &s->sign, v < 0);
    const uint32_t m = v < 0 ? (uint32_t)-(int64_t)v : (uint32_t)v;
    unsigned e = 0;
    while ((m >> e) > 1)
        e++;
    for (unsigned i = 0; i < e; i++)
        bits[C_B0] += code(ru, &s->exp[i], 1);
    if (e < RPL_RC_WIDE_EXP - 1)
        bits[C_B0] += code(ru, &s->exp[e], 0);
    if (e >= 1) {
        bits[C_B0] += code(ru, &s->msb[e], (m >> (e - 1)) & 1);
        bits[C_B0] += e - 1;
    }
}

/* ---- the stream's state as the decoder has it ---- */
static uint32_t nbands;
static size_t bstart[MAXB + 1], ncoef;
static uint32_t *nst, *nbr;         /* CSR over global j: its mesh neighbours (any order) */
static uint8_t *top, *ltop;         /* top this window (as coded so far), last window's */
static uint8_t *done;               /* 1: coded in this window */
static int32_t *val, *lval;         /* ncoef * 3 * MAXL: this window's, the last window's */
static uint32_t L, lL, mode[MAXB];

static inline uint32_t cls3(uint32_t a)
{
    return a > 2 ? 2 : a;
}

/* band 0's classes of a magnitude (rpl_win_wctx()'s) */
static inline unsigned wcls(uint32_t a)
{
    return a == 0 ? 0 : a <= 2 ? 1 : a <= 15 ? 2 : 3;
}

static inline uint32_t absv(int32_t v)
{
    return v < 0 ? (uint32_t)-(int64_t)v : (uint32_t)v;
}

/* ---- variants ---- */
enum {
    F_NBR = 1,    /* values: the earlier mesh neighbours' |C_k| (same component), 3 classes */
    F_PAR = 2,    /* values: the parent's |C_k| (same component) instead of ptop > g */
    F_LWIN = 4,   /* values: the same entry's |C_k| in the last window, 3 classes */
    F_COMP = 8,   /* values: the earlier components' max |C_k| of the vertex, 4 classes */
    F_PREV2 = 16, /* values: |C_{k-1}| + |C_{k-2}| in 4 classes instead of C_{k-1}'s 3 */
    F_TNBR = 32,  /* tops: + the earlier mesh neighbours (this window) with top > i */
    F_TNBRL = 64, /* tops: + the later mesh neighbours' last-window top > i */
    F_NBR2 = 128, /* values: the neighbours' mean |C_k| class (all neighbours: earlier ones
                     this window, later ones last window) */
    F_SIGN0 = 256, /* the sign bin keeps the base map's set (features split only the zero
                      flag and the magnitude) */
    F_NBR5 = 512,  /* F_NBR with 5 classes of the sum: 0, 1, 2, 3-4, 5+ */
    F_TNBR3 = 1024, /* F_TNBR as a count: 0, 1, 2+ earlier neighbours with top > i */
    F_LEAN = 2048,  /* with F_SIGN0: only the zero flag and the first magnitude bin take the
                       split set; the sign and the other magnitude bins the base map's */
    F_B0COMP = 4096, /* band 0: the earlier components' max |r_k| (wide classes) */
    F_B0NBR = 8192,  /* band 0: the earlier neighbours' mean |r_k| (wide classes) */
    F_B0TNBR = 16384, /* band 0's tops: F_TNBR too */
    F_CAP3 = 32768,  /* the neighbours' |C_k| capped at 3 before the sum (a 2-bit store) */
    F_B0NOMIX = 65536, /* band 0 keeps base's rule (the mix for bands >= 1 only) */
    F_SNBR = 1 << 17,  /* the sign by the sign of the earlier neighbours' sum of C_k */
    F_SPAR = 1 << 18,  /* the sign by the parent's C_k's sign (0 when not coded) */
    F_SPREV = 1 << 19, /* the sign by C_{k-1}'s sign */
    F_SCOMP = 1 << 20, /* the sign by the earlier components' C_k's sign (the last nonzero) */
    F_SNBR5 = 1 << 21, /* F_SNBR in 5 classes: the sum 0, +1, -1, >= +2, <= -2 */
    F_SNBRL = 1 << 22, /* F_SNBR's sum also over the later neighbours' last-window C_k */
};

typedef struct variant {
    const char *name;
    unsigned f;
    rule ru;
    sset *sets;
    wset *wsets;
    prob *tops;
    prob *signs; /* F_S*: (band, component, group, nbr, par, prev, comp, predicted) */
    double bits[C_N];
} variant;

#define VAR(name, f, a, b) {name, f, {a, b}, NULL, NULL, NULL, NULL, {0}}
static variant V[] = {
    VAR("base", 0, 7, 0),
    VAR("rate6", 0, 6, 0),
    VAR("rate8", 0, 8, 0),
    VAR("mix4+7", 0, 4, 7),
    VAR("mix5+8", 0, 5, 8),
    VAR("mix4+8", 0, 4, 8),
    VAR("nbr", F_NBR, 7, 0),
    VAR("nbr2", F_NBR2, 7, 0),
    VAR("par", F_PAR, 7, 0),
    VAR("lwin", F_LWIN, 7, 0),
    VAR("comp", F_COMP, 7, 0),
    VAR("prev2", F_PREV2, 7, 0),
    VAR("tnbr", F_TNBR, 7, 0),
    VAR("tnbrl", F_TNBRL, 7, 0),
    VAR("tnbr+tnbrl", F_TNBR | F_TNBRL, 7, 0),
    VAR("nbr+comp", F_NBR | F_COMP, 7, 0),
    VAR("nbr+comp+par", F_NBR | F_COMP | F_PAR, 7, 0),
    VAR("nbr+comp+tnbr", F_NBR | F_COMP | F_TNBR, 7, 0),
    VAR("nbr+comp+tnbr mix4+7", F_NBR | F_COMP | F_TNBR, 4, 7),
    VAR("nbr+comp+tnbr s0", F_NBR | F_COMP | F_TNBR | F_SIGN0, 7, 0),
    VAR("nbr5+comp+tnbr s0", F_NBR5 | F_COMP | F_TNBR | F_SIGN0, 7, 0),
    VAR("nbr+comp+tnbr3 s0", F_NBR | F_COMP | F_TNBR3 | F_SIGN0, 7, 0),
    VAR("nbr+comp+prev2+tnbr s0", F_NBR | F_COMP | F_PREV2 | F_TNBR | F_SIGN0, 7, 0),
    VAR("nbr+comp+tnbr s0 mix4+7", F_NBR | F_COMP | F_TNBR | F_SIGN0, 4, 7),
    VAR("nbr5+comp+tnbr3 s0 mix4+7", F_NBR5 | F_COMP | F_TNBR3 | F_SIGN0, 4, 7),
    VAR("nbr+comp+tnbr s0 mix5+7", F_NBR | F_COMP | F_TNBR | F_SIGN0, 5, 7),
    VAR("nbr+comp+tnbr s0 mix4+6", F_NBR | F_COMP | F_TNBR | F_SIGN0, 4, 6),
    VAR("nbr+comp s0", F_NBR | F_COMP | F_SIGN0, 7, 0),
    VAR("comp s0 mix4+7", F_COMP | F_SIGN0, 4, 7),
    VAR("tnbr mix4+7", F_TNBR, 4, 7),
    VAR("nbr+comp+tnbr lean mix4+7", F_NBR | F_COMP | F_TNBR | F_SIGN0 | F_LEAN, 4, 7),
    VAR("nbr5+comp+tnbr lean mix4+7", F_NBR5 | F_COMP | F_TNBR | F_SIGN0 | F_LEAN, 4, 7),
    VAR("nbr+comp+tnbr lean", F_NBR | F_COMP | F_TNBR | F_SIGN0 | F_LEAN, 7, 0),
    VAR("b0comp", F_B0COMP, 7, 0),
    VAR("b0nbr", F_B0NBR, 7, 0),
    VAR("b0comp+b0nbr", F_B0COMP | F_B0NBR, 7, 0),
    VAR("b0tnbr", F_TNBR | F_B0TNBR, 7, 0),
    VAR("best mix4+7", F_NBR5 | F_COMP | F_TNBR | F_SIGN0 | F_LEAN, 4, 7),
    VAR("best+b0comp mix4+7", F_NBR5 | F_COMP | F_TNBR | F_SIGN0 | F_LEAN | F_B0COMP, 4, 7),
    VAR("best+b0 mix4+7", F_NBR5 | F_COMP | F_TNBR | F_SIGN0 | F_LEAN | F_B0COMP | F_B0NBR | F_B0TNBR, 4, 7),
    VAR("best cap3 mix4+7", F_NBR5 | F_COMP | F_TNBR | F_SIGN0 | F_LEAN | F_CAP3, 4, 7),
    VAR("best mix4+7, band 0 unmixed", F_NBR5 | F_COMP | F_TNBR | F_SIGN0 | F_LEAN | F_B0NOMIX, 4, 7),
    VAR("snbr", F_SNBR, 7, 0),
    VAR("spar", F_SPAR, 7, 0),
    VAR("sprev", F_SPREV, 7, 0),
    VAR("scomp", F_SCOMP, 7, 0),
    VAR("snbr+sprev", F_SNBR | F_SPREV, 7, 0),
    VAR("snbr+spar", F_SNBR | F_SPAR, 7, 0),
    VAR("snbr+spar+sprev", F_SNBR | F_SPAR | F_SPREV, 7, 0),
    VAR("snbr mix4+7", F_SNBR, 4, 7),
    VAR("snbr5", F_SNBR | F_SNBR5, 7, 0),
    VAR("snbrl", F_SNBR | F_SNBRL, 7, 0),
    VAR("snbr5+sprev mix4+7", F_SNBR | F_SNBR5 | F_SPREV, 4, 7),
    VAR("best+snbr5+sprev mix4+7", F_NBR5 | F_COMP | F_TNBR | F_SIGN0 | F_LEAN | F_SNBR | F_SNBR5 | F_SPREV, 4, 7),
    VAR("best+snbr", F_NBR5 | F_COMP | F_TNBR | F_SIGN0 | F_LEAN | F_SNBR, 7, 0),
    VAR("best+snbr mix4+7", F_NBR5 | F_COMP | F_TNBR | F_SIGN0 | F_LEAN | F_SNBR, 4, 7),
    VAR("best+snbr+sprev mix4+7", F_NBR5 | F_COMP | F_TNBR | F_SIGN0 | F_LEAN | F_SNBR | F_SPREV, 4, 7),
    VAR("all", F_NBR | F_COMP | F_PAR | F_LWIN | F_PREV2 | F_TNBR | F_TNBRL, 7, 0),
};
#define NV (sizeof V / sizeof V[0])

/* value set dims per (band, component, group): cls (4 or 5) x par (2 or 4) x nbr (3) x
 * lwin (3) x comp (4) x predicted (2) */
#define VDIM (5 * 4 * 5 * 3 * 4 * 2)
#define TDIM (4 * 3 * 2)
#define SDIM (5 * 3 * 3 * 3 * 2)

/* The variants' contexts, zeroed: a probability with a == 0 (never a valid state) is fresh
 * and starts at p0 = 1/2 when first used (prob_fresh()), so that the pages of the many
 * contexts a map never touches are never made resident. */
static void free_variants(void)
{
    for (size_t v = 0; v < NV; v++) {
        free(V[v].sets);
        free(V[v].wsets);
        free(V[v].tops);
        free(V[v].signs);
        V[v].signs = NULL;
        V[v].sets = NULL;
        V[v].wsets = NULL;
        V[v].tops = NULL;
    }
}

static void alloc_variants(void)
{
    for (size_t v = 0; v < NV; v++) {
        V[v].sets = calloc((size_t)nbands * 3 * GROUPS * VDIM, sizeof *V[v].sets);
        V[v].wsets = calloc(3 * GROUPS * 5 * 2 * 25, sizeof *V[v].wsets);
        V[v].tops = calloc(MAXB * GROUPS * TDIM, sizeof *V[v].tops);
        V[v].signs = calloc((size_t)nbands * 3 * GROUPS * SDIM, sizeof *V[v].signs);
        if (!V[v].sets || !V[v].wsets || !V[v].tops || !V[v].signs) {
            fprintf(stderr, "out of memory\n");
            exit(3);
        }
    }
}

/* A block's start: every context fresh, the tops 0. */
static void reset_variants(void)
{
    if (V[0].sets) {
        free_variants();
        alloc_variants();
    }
    if (top) {
        memset(top, 0, ncoef);
        memset(ltop, 0, ncoef);
    }
}

static unsigned group(uint32_t k)
{
    unsigned g = 0;
    while (k) {
        g++;
        k >>= 1;
    }
    return g;
}

/* The value of entry (j, c) at frequency k in this window (0 when not coded / beyond nk) */
static inline int32_t cur(size_t j, unsigned c, uint32_t k)
{
    return done[j] ? val[(j * 3 + c) * MAXL + k] : 0;
}

/* The max |value| at frequency k of the coefficient's components before c (vals: 3 x nk). */
static uint32_t comp_max(const int32_t *vals, uint32_t nk, unsigned c, uint32_t k)
{
    uint32_t mx = 0;
    for (unsigned d = 0; d < c; d++) {
        const uint32_t a = absv(vals[d * nk + k]);
        mx = a > mx ? a : mx;
    }
    return mx;
}

/* the decoder's work a neighbour feature adds: value symbols and top bins of bands >= 1,
 * and their earlier neighbours (each one a look-up more per symbol) */
static double n_vals, n_tops, n_vnb, n_tnb;

static void code_coef(uint32_t b, size_t j, int32_t parent, unsigned tp, uint32_t nk,
                      const int32_t *vals)
{
    if (b) {
        uint32_t e = 0;
        for (uint32_t q = nst[j]; q < nst[j + 1]; q++)
            e += nbr[q] < j;
        const unsigned ngr = group(L - 1) + 1, nt = tp < ngr ? tp + 1 : tp;
        n_vals += 3.0 * nk;
        n_tops += nt;
        n_vnb += 3.0 * nk * e;
        n_tnb += (double)nt * e;
    }
    const unsigned ng = group(L - 1) + 1;
    const unsigned ptop = parent >= 0 ? top[parent] : 0;
    const size_t jb = bstart[b];
    for (size_t v = 0; v < NV; v++) {
        variant *x = &V[v];
        /* tops: the unary code */
        for (unsigned i = 0; i < ng && i <= tp; i++) {
            const unsigned bin = tp > i;
            unsigned a = (parent >= 0 && top[parent] > i) + (j > jb && top[j - 1] > i) +
                         (ltop[j] > i);
            unsigned e1 = 0, e2 = 0;
            if ((x->f & (F_TNBR | F_TNBRL | F_TNBR3)) && (b > 0 || (x->f & F_B0TNBR)))
                for (uint32_t q = nst[j]; q < nst[j + 1]; q++) {
                    const uint32_t u = nbr[q];
                    if (u < j && (x->f & F_TNBR) && top[u] > i)
                        e1 = 1;
                    if (u < j && (x->f & F_TNBR3) && top[u] > i && e1 < 2)
                        e1++;
                    if (u > j && (x->f & F_TNBRL) && ltop[u] > i)
                        e2 = 1;
                }
            x->bits[C_TOP] +=
                code(&x->ru, &x->tops[((size_t)b * GROUPS + i) * TDIM + (a * 3 + e1) * 2 + e2], bin);
            if (!bin)
                break;
        }
        for (unsigned c = 0; c < 3; c++) {
            const int32_t *cv = vals + c * nk;
            for (uint32_t k = 0; k < nk; k++) {
                const unsigned g = group(k);
                if (b == 0) {
                    const uint32_t pa = k ? absv(cv[k - 1]) : 0;
                    const unsigned cl = k == 0 ? 4 : wcls(pa);
                    unsigned bc = 0, bn = 0;
                    if (x->f & F_B0COMP)
                        bc = c == 0 ? 4 : wcls(comp_max(vals, nk, c, k));
                    if (x->f & F_B0NBR) {
                        uint32_t sum = 0, n = 0;
                        for (uint32_t q = nst[j]; q < nst[j + 1]; q++) {
                            sum += absv(cur(nbr[q], c, k));
                            n++;
                        }
                        bn = n == 0 ? 4 : wcls(sum / n);
                    }
                    const size_t w0 = ((c * GROUPS + g) * 5 + cl) * 2 + (mode[0] != 0);
                    static const rule plain = {RPL_RC_RATE_MAX, 0};
                    code_wide(x->f & F_B0NOMIX ? &plain : &x->ru, &x->wsets[w0 * 25 + bc * 5 + bn],
                              cv[k], x->bits);
                    continue;
                }
                unsigned cls, par, nb = 0, lw = 0, cp = 0;
                if (x->f & F_PREV2) {
                    const uint32_t s = k ? absv(cv[k - 1]) + (k > 1 ? absv(cv[k - 2]) : 0) : 0;
                    cls = k == 0 ? 4 : s > 3 ? 3 : s;
                } else {
                    cls = k == 0 ? 3 : cls3(absv(cv[k - 1]));
                }
                if (x->f & F_PAR)
                    par = parent < 0 || ptop <= g ? 0 : 1 + cls3(absv(cur((size_t)parent, c, k)));
                else
                    par = ptop > g;
                if (x->f & (F_NBR | F_NBR2 | F_NBR5)) {
                    uint32_t s = 0, n = 0;
                    for (uint32_t q = nst[j]; q < nst[j + 1]; q++) {
                        const uint32_t u = nbr[q];
                        if (u < j) {
                            const uint32_t m = absv(cur(u, c, k));
                            s += (x->f & F_CAP3) && m > 3 ? 3 : m;
                            n++;
                        } else if ((x->f & F_NBR2) && lL == L) {
                            s += absv(lval[((size_t)u * 3 + c) * MAXL + k]);
                            n++;
                        }
                    }
                    if (x->f & F_NBR)
                        nb = cls3(s);
                    else if (x->f & F_NBR5)
                        nb = s > 4 ? 4 : s > 2 ? 3 : s;
                    else
                        nb = n == 0 ? 0 : 2 * s >= n ? 2 : s > 0 ? 1 : 0;
                }
                if (x->f & F_LWIN)
                    lw = lL == L ? cls3(absv(lval[(j * 3 + c) * MAXL + k])) : 0;
                if (x->f & F_COMP)
                    cp = c == 0 ? 3 : cls3(comp_max(vals, nk, c, k));
                const size_t s =
                    (((size_t)b * 3 + c) * GROUPS + g) * VDIM +
                    ((((cls * 4 + par) * 5 + nb) * 3 + lw) * 4 + cp) * 2 + (mode[b] != 0);
                const size_t s0 = (((size_t)b * 3 + c) * GROUPS + g) * VDIM +
                                  ((cls * 4 + par) * 5 * 3 * 4) * 2 + (mode[b] != 0);
                prob *sg = &x->sets[x->f & F_SIGN0 ? s0 : s].sign;
                if (x->f & (F_SNBR | F_SPAR | F_SPREV | F_SCOMP)) {
                    unsigned sn = 0, sp = 0, sq = 0, sc = 0;
                    if (x->f & F_SNBR) {
                        int64_t sum = 0;
                        for (uint32_t q = nst[j]; q < nst[j + 1]; q++)
                            if (nbr[q] < j)
                                sum += cur(nbr[q], c, k);
                            else if ((x->f & F_SNBRL) && lL == L)
                                sum += lval[((size_t)nbr[q] * 3 + c) * MAXL + k];
                        sn = sum > 0 ? 1 : sum < 0 ? 2 : 0;
                        if ((x->f & F_SNBR5) && (sum >= 2 || sum <= -2))
                            sn += 2; /* 3, 4: the strong ones */
                    }
                    if ((x->f & F_SPAR) && parent >= 0) {
                        const int32_t pv = cur((size_t)parent, c, k);
                        sp = pv > 0 ? 1 : pv < 0 ? 2 : 0;
                    }
                    if ((x->f & F_SPREV) && k)
                        sq = cv[k - 1] > 0 ? 1 : cv[k - 1] < 0 ? 2 : 0;
                    if (x->f & F_SCOMP)
                        for (unsigned d = 0; d < c; d++)
                            if (vals[d * nk + k])
                                sc = vals[d * nk + k] > 0 ? 1 : 2;
                    sg = &x->signs[(((size_t)b * 3 + c) * GROUPS + g) * SDIM +
                                   (((sn * 3 + sp) * 3 + sq) * 3 + sc) * 2 + (mode[b] != 0)];
                }
                code_sint(&x->ru, &x->sets[s], sg, &x->sets[x->f & F_LEAN ? s0 : s], cv[k],
                          x->bits);
            }
        }
    }
    top[j] = (uint8_t)tp;
    done[j] = 1;
    for (unsigned c = 0; c < 3; c++)
        for (uint32_t k = 0; k < MAXL; k++)
            val[(j * 3 + c) * MAXL + k] = k < nk ? vals[c * nk + k] : 0;
}

static int32_t rd(FILE *f, int *ok)
{
    int32_t w;
    if (fread(&w, sizeof w, 1, f) != 1) {
        *ok = 0;
        return 0;
    }
    return w;
}

static void read_hier(FILE *f, int *ok)
{
    nbands = (uint32_t)rd(f, ok);
    if (!*ok || nbands > MAXB) {
        *ok = 0;
        return;
    }
    bstart[0] = 0;
    for (uint32_t b = 0; b < nbands; b++)
        bstart[b + 1] = bstart[b] + (size_t)rd(f, ok);
    const size_t n = bstart[nbands];
    if (ncoef && n != ncoef) { /* one stream per dump, a fixed pyramid shape */
        fprintf(stderr, "coefficient count changed\n");
        exit(1);
    }
    if (!ncoef) {
        ncoef = n;
        top = calloc(n, 1);
        ltop = calloc(n, 1);
        done = calloc(n, 1);
        val = calloc(n * 3 * MAXL, sizeof *val);
        lval = calloc(n * 3 * MAXL, sizeof *lval);
        nst = calloc(n + 1, sizeof *nst);
    }
    free(nbr);
    size_t cap = 1024, used = 0;
    nbr = malloc(sizeof *nbr * cap);
    nst[0] = 0;
    for (size_t j = 0; j < bstart[1]; j++) {
        const int32_t d = rd(f, ok);
        for (int32_t q = 0; q < d; q++) {
            const uint32_t u = (uint32_t)rd(f, ok);
            if (used == cap)
                nbr = realloc(nbr, sizeof *nbr * (cap *= 2));
            nbr[used++] = u;
        }
        nst[j + 1] = (uint32_t)used;
    }
    for (uint32_t b = 1; b < nbands; b++)
        for (size_t jj = 0; jj < bstart[b + 1] - bstart[b]; jj++) {
            const int32_t d = rd(f, ok);
            for (int32_t q = 0; q < d; q++) {
                const uint32_t u = (uint32_t)(bstart[b] + (size_t)rd(f, ok));
                int dup = 0;
                for (size_t z = nst[bstart[b] + jj]; z < used; z++)
                    dup |= nbr[z] == u;
                if (dup)
                    continue;
                if (used == cap)
                    nbr = realloc(nbr, sizeof *nbr * (cap *= 2));
                nbr[used++] = u;
            }
            nst[bstart[b] + jj + 1] = (uint32_t)used;
        }
}

int main(int argc, char **argv)
{
    for (unsigned p = 1; p <= RPL_RC_PROB_ONE; p++)
        lg[p] = -log2((double)p / RPL_RC_PROB_ONE);
    int warm = 0, a0 = 1;
    if (argc > 1 && !strcmp(argv[1], "-w"))
        warm = 1, a0 = 2;
    for (int a = a0; a < argc; a++) {
        FILE *f = fopen(argv[a], "rb");
        if (!f) {
            fprintf(stderr, "%s: cannot open\n", argv[a]);
            return 3;
        }
        ncoef = 0;
        reset_variants();
        for (int pass = 0; pass <= warm; pass++) {
        /* -w: a first pass trains the contexts, the second codes from them (an oracle's
         * initial state: the most a better initialisation could save) */
        for (size_t v = 0; v < NV; v++)
            memset(V[v].bits, 0, sizeof V[v].bits);
        if (pass) {
            rewind(f);
            memset(top, 0, ncoef);
            memset(ltop, 0, ncoef);
            memset(done, 0, ncoef);
            memset(val, 0, sizeof *val * ncoef * 3 * MAXL);
            memset(lval, 0, sizeof *val * ncoef * 3 * MAXL);
            L = lL = 0;
        }
        int ok = 1;
        for (;;) {
            const int32_t t = rd(f, &ok);
            if (!ok)
                break;
            if (t == 'H') {
                const uint32_t nb = nbands;
                read_hier(f, &ok);
                if (!V[0].sets || nb != nbands) {
                    free_variants();
                    alloc_variants();
                }
            } else if (t == 'Z') {
                if (!pass)
                    reset_variants();
                else
                    memset(top, 0, ncoef);
            } else if (t == 'W') {
                memcpy(lval, val, sizeof *val * ncoef * 3 * MAXL);
                memcpy(ltop, top, ncoef);
                memset(done, 0, ncoef);
                lL = L;
                L = (uint32_t)rd(f, &ok);
            } else if (t == 'B') {
                const int32_t b = rd(f, &ok), m = rd(f, &ok);
                (void)rd(f, &ok);
                if (b >= 0 && b < MAXB)
                    mode[b] = (uint32_t)m;
            } else if (t == 'C') {
                int32_t h[5], vals[3 * MAXL];
                for (int i = 0; i < 5; i++)
                    h[i] = rd(f, &ok);
                if (h[4] < 0 || h[4] > MAXL) {
                    ok = 0;
                    break;
                }
                for (int i = 0; i < 3 * h[4]; i++)
                    vals[i] = rd(f, &ok);
                if (!ok)
                    break;
                code_coef((uint32_t)h[0], (size_t)h[1], h[2], (unsigned)h[3], (uint32_t)h[4], vals);
            } else {
                fprintf(stderr, "%s: bad record %d\n", argv[a], t);
                return 1;
            }
        }
        }
        fclose(f);
        printf("%s: bands >= 1: %.0f value symbols (%.2f earlier neighbours each), %.0f top "
               "bins (%.2f each)\n", argv[a], n_vals, n_vals ? n_vnb / n_vals : 0, n_tops,
               n_tops ? n_tnb / n_tops : 0);
        n_vals = n_tops = n_vnb = n_tnb = 0;
        const double base = V[0].bits[C_TOP] + V[0].bits[C_ZERO] + V[0].bits[C_SIGN] +
                            V[0].bits[C_MAG] + V[0].bits[C_B0];
        printf("%s\n%-24s %9s %9s %9s %9s %9s %10s %8s\n", argv[a], "variant", "tops", "zero",
               "sign", "mag", "band0", "bytes", "saving");
        for (size_t v = 0; v < NV; v++) {
            const double *x = V[v].bits;
            const double tot = x[C_TOP] + x[C_ZERO] + x[C_SIGN] + x[C_MAG] + x[C_B0];
            printf("%-24s %9.0f %9.0f %9.0f %9.0f %9.0f %10.0f %7.2f%%\n", V[v].name,
                   x[C_TOP] / 8, x[C_ZERO] / 8, x[C_SIGN] / 8, x[C_MAG] / 8, x[C_B0] / 8, tot / 8,
                   100 * (base - tot) / base);
        }
    }
    return 0;
}
