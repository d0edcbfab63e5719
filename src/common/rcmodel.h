/* Internal: the adaptive binary probability model of the range coder (rangeenc.h /
 * rangedec.h), shared by the encoder and the decoder, and the contexts of the signed-integer
 * binarisation. Everything here is integer arithmetic in a fixed order, so both sides adapt
 * identically on every build.
 *
 * A context holds p0, the probability that the next bin is 0, in units of
 * 2^-RPL_RC_PROB_BITS, and a count of the bins it has coded (saturating). After each bin the
 * estimate moves towards the observed value by a fraction 2^-rate (an exponential moving
 * average, AV1 / CABAC style):
 *     bin 0: p0 += (2^15 - p0) >> rate        bin 1: p0 -= p0 >> rate
 * The rate starts small, so a fresh context learns quickly (the count roughly tracks a running
 * average: rate 3 for the first 4 bins, 4 up to 12, 5 up to 28, 6 up to 60), then stays at
 * RPL_RC_RATE_MAX = 7, a window of about 128 bins: precise enough that an i.i.d. source costs
 * within ~0.6% of its entropy at p = 0.1 and ~3% at p = 0.01 (tests/test_range.c measures
 * both), yet still following slow drifts of the statistics.
 *
 * Invariant: 0 < p0 < 2^15 always. A 1 can only lower p0 by p0 >> rate < p0 (p0 >= 1), a 0
 * can only raise it by (2^15 - p0) >> rate < 2^15 - p0. With the coder's range >= 2^24 this
 * keeps both sub-intervals non-empty: bound = (range >> 15) * p0 lies in [2^9, range).
 */
#ifndef RPL_COMMON_RCMODEL_H
#define RPL_COMMON_RCMODEL_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

#define RPL_RC_PROB_BITS 15
#define RPL_RC_PROB_ONE (1u << RPL_RC_PROB_BITS)
#define RPL_RC_RATE_MAX 7
/** The count saturates here; from then on the rate is RPL_RC_RATE_MAX. */
#define RPL_RC_COUNT_MAX 60

/** One adaptive binary context (4 bytes). Initialise with rpl_rc_prob_init(). */
typedef struct rpl_rc_prob {
    uint16_t p0;    /**< P(bin = 0) * 2^15, in [1, 2^15 - 1] */
    uint16_t count; /**< bins coded so far, saturating at RPL_RC_COUNT_MAX */
} rpl_rc_prob;

/** p0 = 1/2, count 0: the state every stream starts from. */
static inline void rpl_rc_prob_init(rpl_rc_prob *c)
{
    c->p0 = (uint16_t)(RPL_RC_PROB_ONE >> 1);
    c->count = 0;
}

static inline void rpl_rc_prob_init_array(rpl_rc_prob *c, size_t n)
{
    for (size_t i = 0; i < n; i++)
        rpl_rc_prob_init(&c[i]);
}

/** The adaptation rate after n bins: 3 + (n >= 4) + (n >= 12) + (n >= 28) + (n >= 60), as a
 * table (the decoder's hot loop). */
static inline unsigned rpl_rc_rate(unsigned n)
{
    static const uint8_t rate[RPL_RC_COUNT_MAX + 1] = {
        3, 3, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 6, 6, 6,
        6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 7};
    return rate[n];
}

/** Adapts c to a coded bin (0 or 1; any nonzero is 1). Identical on both sides. Both
 * outcomes are computed and one is selected (no branch on the bin: a data-dependent branch
 * mispredicts on every unlikely bin). */
static inline void rpl_rc_prob_update(rpl_rc_prob *c, unsigned bin)
{
    const unsigned n = c->count, rate = rpl_rc_rate(n), p = c->p0;
    const unsigned one = p - (p >> rate), zero = p + ((RPL_RC_PROB_ONE - p) >> rate);
    c->p0 = (uint16_t)(bin ? one : zero);
    c->count = (uint16_t)(n + (n < RPL_RC_COUNT_MAX));
}

/* ---------------------------------------------------------------------------------------
 * Signed integers (quantised wavelet coefficients, mostly 0 and +-1), binarised as
 *     zero flag      bin = (v != 0)                          context zero
 *     sign           bin = (v < 0), only when v != 0         context sign
 *     unary prefix   m = |v|; for i = 0 .. min(m - 1, 14) - 1 a 1 with context mag[i],
 *                    then a 0 with context mag[m - 1] when m - 1 < 14
 *     escape         when m - 1 >= 14: u = m - 14 >= 1 in Exp-Golomb order 0, bypass:
 *                    k = floor(log2 u) ones, a zero, then the k low bits of u (msb first)
 * The codable range is [-(2^31 - 1), 2^31 - 1]: INT32_MIN is refused by the encoder. u <
 * 2^31 so k <= 30; a decoder that sees 31 prefix ones, or a value above INT32_MAX, sets its
 * error flag and returns 0 (bounded work on hostile input: at most 61 bypass bins).
 */
#define RPL_RC_SINT_UNARY 14
/** Largest escape prefix a valid stream can hold (u < 2^31). */
#define RPL_RC_SINT_EG_MAX_K 30

/** The contexts of one signed-integer context set; the caller picks a set per symbol. */
typedef struct rpl_rc_sint_ctx {
    rpl_rc_prob zero;                   /**< v != 0 */
    rpl_rc_prob sign;                   /**< v < 0 (given v != 0) */
    rpl_rc_prob mag[RPL_RC_SINT_UNARY]; /**< mag[i]: |v| - 1 > i (given |v| - 1 >= i) */
} rpl_rc_sint_ctx;

static inline void rpl_rc_sint_ctx_init(rpl_rc_sint_ctx *s)
{
    rpl_rc_prob_init(&s->zero);
    rpl_rc_prob_init(&s->sign);
    rpl_rc_prob_init_array(s->mag, RPL_RC_SINT_UNARY);
}

static inline void rpl_rc_sint_ctx_init_array(rpl_rc_sint_ctx *s, size_t n)
{
    for (size_t i = 0; i < n; i++)
        rpl_rc_sint_ctx_init(&s[i]);
}

/* ---------------------------------------------------------------------------------------
 * Wide signed integers (window coding's coarsest positions, whose transform coefficients
 * reach thousands of steps), binarised by their exponent:
 *     zero flag      bin = (v != 0)                          context zero
 *     sign           bin = (v < 0), only when v != 0         context sign
 *     exponent       e = floor(log2 |v|) in 0 .. 30: e ones with contexts exp[0 .. e - 1],
 *                    then a 0 with context exp[e] when e < 30
 *     mantissa       when e >= 1: the bit below the leading one with context msb[e], then
 *                    the e - 1 lower bits in bypass, most significant first
 * A value costs about 2 log2 |v| context bins at most, against the signed integers' escape
 * of 14 unary bins and 2 log2 |v| bypass bins. Bounded: at most 63 bins.
 */
#define RPL_RC_WIDE_EXP 31

typedef struct rpl_rc_wide_ctx {
    rpl_rc_prob zero, sign;
    rpl_rc_prob exp[RPL_RC_WIDE_EXP]; /**< exp[i]: e > i (given e >= i) */
    rpl_rc_prob msb[RPL_RC_WIDE_EXP]; /**< msb[e]: the bit below the leading one */
} rpl_rc_wide_ctx;

static inline void rpl_rc_wide_ctx_init_array(rpl_rc_wide_ctx *s, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        rpl_rc_prob_init(&s[i].zero);
        rpl_rc_prob_init(&s[i].sign);
        rpl_rc_prob_init_array(s[i].exp, RPL_RC_WIDE_EXP);
        rpl_rc_prob_init_array(s[i].msb, RPL_RC_WIDE_EXP);
    }
}

/* ---------------------------------------------------------------------------------------
 * The window contexts' two-rate estimate (common/winmodel.h; docs/bitstream.md "Codec v9"):
 * two estimates of p0 from one count, a with its rate capped at `cap`, b with rcmodel.h's
 * rule above (capped at RPL_RC_RATE_MAX), and the coder reads their mean
 *     p0 = (a + b + 1) >> 1.
 * With cap = RPL_RC_RATE_MAX (every window context of codec v4 .. v8) a would take b's
 * steps from b's start, a == b always: so neither a nor b is updated or read there (p0
 * itself takes b's steps, rpl_rc_mix_update_k() with two = 0), and p0 is exactly
 * rpl_rc_prob's: one code path for every version. Codec v9 sets cap RPL_RC_MIX_FAST = 4: a follows the drift of the
 * statistics within a band (a window of ~16 bins), b stays precise (~128); their mean saved
 * 0.2-2.2 % of the stream on the seven sequences measured (docs/results.md "Context
 * modelling of the window coefficients"). Invariant: a and b each in [1, 2^15 - 1] (the
 * argument of rpl_rc_prob above), so p0 is too. 8 bytes (p0 kept beside them). */
#define RPL_RC_MIX_FAST 4

typedef struct rpl_rc_mix {
    uint16_t p0;   /**< what the coder reads (rpl_rc_mix_p0()), kept by every update: the
                        encoder's estimates read it far more often than bins are coded */
    uint16_t a, b; /**< the estimates of P(bin = 0) * 2^15: a the fast, b the slow */
    uint8_t n;     /**< bins coded so far, saturating at RPL_RC_COUNT_MAX */
    uint8_t cap;   /**< a's rate cap: RPL_RC_MIX_FAST (v9) or RPL_RC_RATE_MAX (one rate), no
                        other value (rpl_rc_mix_update_k() reads the fast cap's rates from
                        its step table) */
} rpl_rc_mix;

_Static_assert(sizeof(rpl_rc_mix) == 8, "rpl_rc_mix: 8 bytes, no padding (rpl_rc_mix_fill())");

/** The n contexts of 8 bytes each at p (rpl_rc_mix, or structs of them only) fresh: p0 = a
 * = b = 1/2, count 0, cap `cap`. One context written field by field, then copied over the
 * rest by memcpy in pieces of at most 2 KiB (doubling up to that), the same bytes as the
 * per-field stores at a few stores per 32 bytes: a window model's reset, at every
 * random-access block's first window, clears about 1 MiB of them (0.6 M instructions field
 * by field, docs/results.md "Block starts of shaped streams"). Pieces, not one copy: glibc
 * copies a large block with `rep movsb`, which callgrind counts a byte at a time. */
static inline void rpl_rc_mix_fill(void *p, size_t n, unsigned cap)
{
    if (n == 0)
        return;
    rpl_rc_mix t;
    t.p0 = t.a = t.b = (uint16_t)(RPL_RC_PROB_ONE >> 1);
    t.n = 0;
    t.cap = (uint8_t)cap;
    unsigned char *b = p;
    memcpy(b, &t, sizeof t);
    const size_t piece = 2048 / sizeof t;
    for (size_t k = 1; k < n;) {
        const size_t src = k < piece ? k : piece, m = src < n - k ? src : n - k;
        memcpy(b + k * sizeof t, b, m * sizeof t);
        k += m;
    }
}

static inline void rpl_rc_mix_init_array(rpl_rc_mix *c, size_t n, unsigned cap)
{
    rpl_rc_mix_fill(c, n, cap);
}

/** The probability the coder reads: the estimates' mean, rounded up (b alone with one
 * rate), as the last update left it. */
static inline unsigned rpl_rc_mix_p0(const rpl_rc_mix *c)
{
    return c->p0;
}

/** One row of rpl_rc_mix_update_k()'s steps per count n: rpl_rc_rate(n) (b's rate), a's
 * rate min(rpl_rc_rate(n), RPL_RC_MIX_FAST), the next count (saturating at
 * RPL_RC_COUNT_MAX). A row per count: an update reads the count once and takes the rest from
 * one row (no compare per field on the decoder's hot path). */
typedef struct rpl_rc_mix_step {
    uint8_t rb, ra, next, pad; /* (pad: 4-byte rows, an index scale) */
} rpl_rc_mix_step;

/** The step row of count n (n <= RPL_RC_COUNT_MAX). */
static inline const rpl_rc_mix_step *rpl_rc_mix_step_of(unsigned n)
{
    static const rpl_rc_mix_step step[RPL_RC_COUNT_MAX + 1] = {
        {3, 3, 1, 0}, {3, 3, 2, 0}, {3, 3, 3, 0}, {3, 3, 4, 0}, {4, 4, 5, 0}, {4, 4, 6, 0},
        {4, 4, 7, 0}, {4, 4, 8, 0}, {4, 4, 9, 0}, {4, 4, 10, 0}, {4, 4, 11, 0}, {4, 4, 12, 0},
        {5, 4, 13, 0}, {5, 4, 14, 0}, {5, 4, 15, 0}, {5, 4, 16, 0}, {5, 4, 17, 0}, {5, 4, 18, 0},
        {5, 4, 19, 0}, {5, 4, 20, 0}, {5, 4, 21, 0}, {5, 4, 22, 0}, {5, 4, 23, 0}, {5, 4, 24, 0},
        {5, 4, 25, 0}, {5, 4, 26, 0}, {5, 4, 27, 0}, {5, 4, 28, 0}, {6, 4, 29, 0}, {6, 4, 30, 0},
        {6, 4, 31, 0}, {6, 4, 32, 0}, {6, 4, 33, 0}, {6, 4, 34, 0}, {6, 4, 35, 0}, {6, 4, 36, 0},
        {6, 4, 37, 0}, {6, 4, 38, 0}, {6, 4, 39, 0}, {6, 4, 40, 0}, {6, 4, 41, 0}, {6, 4, 42, 0},
        {6, 4, 43, 0}, {6, 4, 44, 0}, {6, 4, 45, 0}, {6, 4, 46, 0}, {6, 4, 47, 0}, {6, 4, 48, 0},
        {6, 4, 49, 0}, {6, 4, 50, 0}, {6, 4, 51, 0}, {6, 4, 52, 0}, {6, 4, 53, 0}, {6, 4, 54, 0},
        {6, 4, 55, 0}, {6, 4, 56, 0}, {6, 4, 57, 0}, {6, 4, 58, 0}, {6, 4, 59, 0}, {6, 4, 60, 0},
        {7, 4, 60, 0}};
    return &step[n];
}

/** rpl_rc_mix_update_k(c, bin, two) for a bin the caller has branched on (bin a constant in
 * each path): st is c's step row (rpl_rc_mix_step_of(c->n)), c->n already advanced to
 * st->next. The same integers as the branchless update, only the bin's side computed. */
static inline __attribute__((always_inline)) void
rpl_rc_mix_update_known(rpl_rc_mix *c, const rpl_rc_mix_step *st, unsigned bin, int two)
{
    const unsigned rb = st->rb;
    if (!two) {
        const unsigned p = c->p0;
        c->p0 = (uint16_t)(bin ? p - (p >> rb) : p + ((RPL_RC_PROB_ONE - p) >> rb));
        return;
    }
    const unsigned a = c->a, b = c->b, ra = st->ra;
    const unsigned an = bin ? a - (a >> ra) : a + ((RPL_RC_PROB_ONE - a) >> ra);
    const unsigned bn = bin ? b - (b >> rb) : b + ((RPL_RC_PROB_ONE - b) >> rb);
    c->b = (uint16_t)bn;
    c->a = (uint16_t)an;
    c->p0 = (uint16_t)((an + bn + 1) >> 1);
}

/** Adapts c to a coded bin, with one rate (cap == RPL_RC_RATE_MAX: codec v4 .. v8) when
 * two is 0, with both when two is 1: rpl_rc_prob_update()'s step each, no branch on the bin.
 * Callers pass two as a constant chosen once per band (rpl_rc_mix_update() tests c->cap
 * instead), so each inlined copy is straight-line. With one rate only p0 and n move: p0 is
 * b's value itself there (a == b, see above), so b and a keep their initial value unread
 * (the context's bytes are still the same on both sides); with two, a's rate is capped at
 * c->cap, which is then RPL_RC_MIX_FAST (the only cap below RPL_RC_RATE_MAX a context is
 * initialised with: two = 1 only for those, rpl_rc_mix_update()), taken from the step row. */
static inline void rpl_rc_mix_update_k(rpl_rc_mix *c, unsigned bin, int two)
{
    const rpl_rc_mix_step *st = rpl_rc_mix_step_of(c->n);
    const unsigned rb = st->rb;
    c->n = st->next;
    if (!two) {
        const unsigned p = c->p0;
        const unsigned p1 = p - (p >> rb), p0 = p + ((RPL_RC_PROB_ONE - p) >> rb);
        c->p0 = (uint16_t)(bin ? p1 : p0);
        return;
    }
    const unsigned b = c->b;
    const unsigned b1 = b - (b >> rb), b0 = b + ((RPL_RC_PROB_ONE - b) >> rb);
    const unsigned bn = bin ? b1 : b0;
    const unsigned ra = st->ra, a = c->a; /* c->cap is RPL_RC_MIX_FAST here (two) */
    const unsigned a1 = a - (a >> ra), a0 = a + ((RPL_RC_PROB_ONE - a) >> ra);
    const unsigned an = bin ? a1 : a0;
    c->b = (uint16_t)bn;
    c->a = (uint16_t)an;
    c->p0 = (uint16_t)((an + bn + 1) >> 1);
}

/** Adapts c to a coded bin: rpl_rc_mix_update_k() with two = (c->cap < RPL_RC_RATE_MAX), a
 * branch on the context's constant cap (for callers that do not know the version). */
static inline void rpl_rc_mix_update(rpl_rc_mix *c, unsigned bin)
{
    if (c->cap < RPL_RC_RATE_MAX)
        rpl_rc_mix_update_k(c, bin, 1);
    else
        rpl_rc_mix_update_k(c, bin, 0);
}

/** A signed-integer context set (the binarisation above) of two-rate estimates. The sign's
 * context is the caller's (codec v9 picks it by the neighbours' signs; before, this set's
 * own sign). */
typedef struct rpl_rc_msint_ctx {
    rpl_rc_mix zero, sign, mag[RPL_RC_SINT_UNARY];
} rpl_rc_msint_ctx;

_Static_assert(sizeof(rpl_rc_msint_ctx) == (2 + RPL_RC_SINT_UNARY) * sizeof(rpl_rc_mix),
               "rpl_rc_msint_ctx: contexts only (rpl_rc_mix_fill())");

static inline void rpl_rc_msint_ctx_init_array(rpl_rc_msint_ctx *s, size_t n, unsigned cap)
{
    rpl_rc_mix_fill(s, n * (2 + RPL_RC_SINT_UNARY), cap);
}

/** A wide-integer context set (the binarisation above) of two-rate estimates. */
typedef struct rpl_rc_mwide_ctx {
    rpl_rc_mix zero, sign;
    rpl_rc_mix exp[RPL_RC_WIDE_EXP];
    rpl_rc_mix msb[RPL_RC_WIDE_EXP];
} rpl_rc_mwide_ctx;

_Static_assert(sizeof(rpl_rc_mwide_ctx) == (2 + 2 * RPL_RC_WIDE_EXP) * sizeof(rpl_rc_mix),
               "rpl_rc_mwide_ctx: contexts only (rpl_rc_mix_fill())");

static inline void rpl_rc_mwide_ctx_init_array(rpl_rc_mwide_ctx *s, size_t n, unsigned cap)
{
    rpl_rc_mix_fill(s, n * (2 + 2 * RPL_RC_WIDE_EXP), cap);
}

#endif
