/* The binary range coder (src/encode/rangeenc.c, src/common/rangedec.c, rcmodel.h): round
 * trips of context bins, bypass bins of every width and signed integers (extremes included),
 * interleaved; compression against the entropy; determinism, buffer reuse and golden bytes;
 * the empty stream; every prefix of a stream in an exact-size buffer; trailing bytes; random garbage;
 * overflowing escapes; the probability model's invariant. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/common.h>

#include "common/coefmodel.h"
#include "common/rangedec.h"
#include "encode/rangeenc.h"

/* splitmix64: a seeded, portable generator (the tests must not depend on rand()). */
typedef struct rng {
    uint64_t s;
} rng;

static uint64_t rng_next(rng *r)
{
    uint64_t z = (r->s += UINT64_C(0x9E3779B97F4A7C15));
    z = (z ^ (z >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94D049BB133111EB);
    return z ^ (z >> 31);
}

/** Uniform in [0, 1). */
static double rng_unit(rng *r)
{
    return (double)(rng_next(r) >> 11) * (1.0 / 9007199254740992.0);
}

/** 1 with probability p1. */
static unsigned rng_bit(rng *r, double p1)
{
    return rng_unit(r) < p1;
}

/** Two-sided geometric (discrete Laplacian): P(|v| = m) proportional to theta^m. */
static int32_t rng_laplace(rng *r, double theta)
{
    double u = rng_unit(r);
    int32_t m = 0;
    if (u > 0.0 && theta > 0.0) {
        double g = floor(log(1.0 - u) / log(theta));
        m = g > 1e9 ? 1000000000 : (int32_t)g;
    }
    if (m && (rng_next(r) & 1))
        m = -m;
    return m;
}

static double bin_entropy(double p)
{
    if (p <= 0.0 || p >= 1.0)
        return 0.0;
    return -(p * log2(p) + (1.0 - p) * log2(1.0 - p));
}

/* ---------------------------------------------------------------------------------------
 * A scripted symbol sequence: each op is a context bin, a bypass field or a signed integer,
 * coded with the context (set) it names. Encoding and decoding walk the same script. */

enum { OP_BIT, OP_BYPASS, OP_SINT };

typedef struct op {
    uint8_t kind;
    uint8_t nbits; /* bypass width */
    uint16_t ctx;  /* context or context-set index */
    int32_t v;     /* bin, bypass value (as uint32) or integer */
} op;

#define NCTX 64
#define NSET 8

typedef struct script {
    op *ops;
    size_t n;
} script;

static void script_encode(const script *s, rpl_rc_enc *e)
{
    rpl_rc_prob ctx[NCTX];
    rpl_rc_sint_ctx set[NSET];
    rpl_rc_prob_init_array(ctx, NCTX);
    rpl_rc_sint_ctx_init_array(set, NSET);
    for (size_t i = 0; i < s->n; i++) {
        const op *o = &s->ops[i];
        if (o->kind == OP_BIT)
            rpl_rc_enc_bit(e, &ctx[o->ctx], (unsigned)o->v);
        else if (o->kind == OP_BYPASS)
            rpl_rc_enc_bypass(e, (uint32_t)o->v, o->nbits);
        else
            rpl_rc_enc_sint(e, &set[o->ctx], o->v);
    }
}

/** Decodes the script from [buf, buf + size); returns the index of the first mismatch, or
 * s->n when every symbol matched. *end_status gets rpl_rc_dec_end(). */
static size_t script_decode(const script *s, const uint8_t *buf, size_t size, int *err,
                            int *end_status)
{
    rpl_rc_prob ctx[NCTX];
    rpl_rc_sint_ctx set[NSET];
    rpl_rc_prob_init_array(ctx, NCTX);
    rpl_rc_sint_ctx_init_array(set, NSET);
    rpl_rc_dec d;
    rpl_rc_dec_init(&d, buf, size);
    size_t bad = s->n;
    for (size_t i = 0; i < s->n; i++) {
        const op *o = &s->ops[i];
        int32_t got;
        if (o->kind == OP_BIT)
            got = (int32_t)rpl_rc_dec_bit(&d, &ctx[o->ctx]);
        else if (o->kind == OP_BYPASS)
            got = (int32_t)rpl_rc_dec_bypass(&d, o->nbits);
        else
            got = rpl_rc_dec_sint(&d, &set[o->ctx]);
        if (got != o->v && bad == s->n)
            bad = i;
    }
    *err = rpl_rc_dec_error(&d);
    *end_status = rpl_rc_dec_end(&d);
    return bad;
}

/** Encodes the script into a fresh exact-size malloc'd copy (*size bytes). */
static uint8_t *script_to_bytes(const script *s, size_t *size)
{
    rpl_rc_enc e;
    rpl_rc_enc_init(&e);
    script_encode(s, &e);
    const uint8_t *b;
    assert_int_equal(rpl_rc_enc_finish(&e, &b, size), RPL_OK);
    uint8_t *copy = malloc(*size ? *size : 1);
    assert_non_null(copy);
    if (*size)
        memcpy(copy, b, *size);
    rpl_rc_enc_free(&e);
    return copy;
}

static void roundtrip(const script *s, size_t *out_size)
{
    size_t size;
    uint8_t *b = script_to_bytes(s, &size);
    int err, end;
    size_t bad = script_decode(s, b, size, &err, &end);
    if (bad != s->n)
        fail_msg("symbol %zu of %zu differs (stream %zu bytes)", bad, s->n, size);
    assert_int_equal(err, RPL_OK);
    assert_int_equal(end, RPL_OK);
    free(b);
    if (out_size)
        *out_size = size;
}

static script script_alloc(size_t n)
{
    script s = {calloc(n ? n : 1, sizeof(op)), n};
    assert_non_null(s.ops);
    return s;
}

/* Context bins: 64 contexts with probabilities from 0.0005 to 0.9995, in random order. */
static void fill_bits(script *s, size_t from, size_t to, rng *r)
{
    static const double p1[8] = {0.0005, 0.01, 0.1, 0.3, 0.5, 0.8, 0.97, 0.9995};
    for (size_t i = from; i < to; i++) {
        unsigned c = (unsigned)(rng_next(r) % NCTX);
        s->ops[i] = (op){OP_BIT, 0, (uint16_t)c, (int32_t)rng_bit(r, p1[c % 8])};
    }
}

static void test_bits(void **state)
{
    (void)state;
    rng r = {1};
    script s = script_alloc(4000000);
    fill_bits(&s, 0, s.n, &r);
    roundtrip(&s, NULL);
    free(s.ops);
}

/* Runs of one symbol: all zeros and all ones on a single context (the probability pinned at
 * its extremes), and an alternating pattern. */
static void test_bits_runs(void **state)
{
    (void)state;
    script s = script_alloc(300000);
    for (size_t i = 0; i < s.n; i++) {
        unsigned v = i < 100000 ? 0 : i < 200000 ? 1 : (unsigned)(i & 1);
        s.ops[i] = (op){OP_BIT, 0, 0, (int32_t)v};
    }
    roundtrip(&s, NULL);
    free(s.ops);
}

/* Bypass fields of every width 0..32 (with their extreme values), interleaved with bins. */
static void test_bypass(void **state)
{
    (void)state;
    rng r = {2};
    script s = script_alloc(400000);
    for (size_t i = 0; i < s.n; i++) {
        if (i % 3 == 2) {
            fill_bits(&s, i, i + 1, &r);
            continue;
        }
        unsigned w = (unsigned)(i / 3) % 33;
        uint32_t mask = w == 32 ? 0xFFFFFFFFu : (1u << w) - 1u;
        uint32_t v = (uint32_t)rng_next(&r);
        unsigned pick = (unsigned)(rng_next(&r) % 8);
        v = pick == 0 ? 0 : pick == 1 ? mask : v & mask;
        s.ops[i] = (op){OP_BYPASS, (uint8_t)w, 0, (int32_t)v};
    }
    roundtrip(&s, NULL);
    free(s.ops);
}

/* Signed integers: Laplacian at several scales, the unary / escape boundaries, powers of two
 * and the extremes of the documented range, interleaved with bins and bypass fields. */
static void test_sint(void **state)
{
    (void)state;
    rng r = {3};
    static const double theta[NSET] = {0.05, 0.3, 0.6, 0.8, 0.9, 0.97, 0.995, 0.9999};
    static const int32_t special[] = {0, 1, -1, 2, 13, 14, 15, 16, 17, -14, -15, -16, 29, 30,
                                      31, 1000, INT32_MAX, -INT32_MAX, INT32_MAX - 1,
                                      -INT32_MAX + 1, (1 << 30) + 13, (1 << 30) + 14,
                                      (1 << 30) + 15, -(1 << 30) - 14};
    const size_t nspecial = sizeof special / sizeof special[0];
    script s = script_alloc(1500000);
    for (size_t i = 0; i < s.n; i++) {
        unsigned k = (unsigned)(rng_next(&r) % 16);
        if (k == 0) {
            fill_bits(&s, i, i + 1, &r);
        } else if (k == 1) {
            s.ops[i] = (op){OP_BYPASS, 7, 0, (int32_t)(rng_next(&r) & 127)};
        } else if (k == 2) {
            int32_t v = special[rng_next(&r) % nspecial];
            if (rng_next(&r) & 1) { /* 2^j + d for j up to 30 */
                int j = (int)(rng_next(&r) % 31);
                int64_t x = ((int64_t)1 << j) + (int64_t)(rng_next(&r) % 3) - 1;
                v = (int32_t)((rng_next(&r) & 1) ? -x : x);
            }
            s.ops[i] = (op){OP_SINT, 0, (uint16_t)(rng_next(&r) % NSET), v};
        } else {
            unsigned c = (unsigned)(rng_next(&r) % NSET);
            s.ops[i] = (op){OP_SINT, 0, (uint16_t)c, rng_laplace(&r, theta[c])};
        }
    }
    roundtrip(&s, NULL);
    free(s.ops);
}

/* The window contexts' two-rate estimate (rcmodel.h rpl_rc_mix): with its fast cap at
 * RPL_RC_RATE_MAX it is rpl_rc_prob exactly (the same p0 after every bin of a drifting
 * source: v4 .. v8's window contexts through the one path); with RPL_RC_MIX_FAST it is not,
 * and p0 stays in (0, 2^15) even after 10^5 equal bins; signed and wide integers with the
 * two-rate sets and a separate sign context round-trip (values and the coder's final state:
 * the decoder ends cleanly). The step rows rpl_rc_mix_update_k() reads are the rate rule,
 * and the fast context's a, b and p0 follow the rule written out here bin by bin. */
static void test_mix(void **state)
{
    (void)state;
    rng r = {11};
    rpl_rc_prob one;
    rpl_rc_mix same, fast;
    rpl_rc_prob_init(&one);
    rpl_rc_mix_init_array(&same, 1, RPL_RC_RATE_MAX);
    rpl_rc_mix_init_array(&fast, 1, RPL_RC_MIX_FAST);
    /* the step rows (rpl_rc_mix_step_of()) are the rate rule and the saturating count */
    for (unsigned n = 0; n <= RPL_RC_COUNT_MAX; n++) {
        const rpl_rc_mix_step *st = rpl_rc_mix_step_of(n);
        const unsigned rate = 3 + (n >= 4) + (n >= 12) + (n >= 28) + (n >= 60);
        assert_int_equal(st->rb, rate);
        assert_int_equal(rpl_rc_rate(n), rate);
        assert_int_equal(st->ra, rate < RPL_RC_MIX_FAST ? rate : RPL_RC_MIX_FAST);
        assert_int_equal(st->next, n < RPL_RC_COUNT_MAX ? n + 1 : RPL_RC_COUNT_MAX);
    }
    /* the fast context against the rule written out: a with its rate capped, b without */
    unsigned ra_ = RPL_RC_PROB_ONE >> 1, rb_ = RPL_RC_PROB_ONE >> 1, rn = 0;
    int differ = 0;
    for (int i = 0; i < 200000; i++) {
        const double p1 = i < 100000 ? 0.5 + 0.45 * sin(i * 1e-3) : (i < 150000 ? 0.0 : 1.0);
        const unsigned bin = rng_bit(&r, p1);
        assert_int_equal(fast.a, ra_);
        assert_int_equal(fast.b, rb_);
        assert_int_equal(rpl_rc_mix_p0(&fast), (ra_ + rb_ + 1) >> 1);
        {
            const unsigned rt = rpl_rc_rate(rn), rf = rt < RPL_RC_MIX_FAST ? rt : RPL_RC_MIX_FAST;
            ra_ = bin ? ra_ - (ra_ >> rf) : ra_ + ((RPL_RC_PROB_ONE - ra_) >> rf);
            rb_ = bin ? rb_ - (rb_ >> rt) : rb_ + ((RPL_RC_PROB_ONE - rb_) >> rt);
            rn += rn < RPL_RC_COUNT_MAX;
        }
        assert_int_equal(rpl_rc_mix_p0(&same), one.p0);
        differ |= rpl_rc_mix_p0(&fast) != one.p0;
        const unsigned pf = rpl_rc_mix_p0(&fast);
        assert_true(pf > 0 && pf < RPL_RC_PROB_ONE);
        rpl_rc_prob_update(&one, bin);
        rpl_rc_mix_update(&same, bin);
        rpl_rc_mix_update(&fast, bin);
    }
    assert_true(differ);
    enum { N = 20000 };
    int32_t *v = malloc(sizeof *v * N);
    assert_non_null(v);
    for (int i = 0; i < N; i++)
        v[i] = i % 97 == 0 ? (int32_t)(rng_next(&r) % 2000000) - 1000000
                           : rng_laplace(&r, 0.6);
    /* integers through the two-rate sets, with both rates (two = 1, v9) and with one (two =
     * 0, cap RPL_RC_RATE_MAX: v4 .. v8) */
    for (int two = 1; two >= 0; two--) {
        const unsigned cap = two ? RPL_RC_MIX_FAST : RPL_RC_RATE_MAX;
        rpl_rc_msint_ctx se[2], sd[2];
        rpl_rc_mwide_ctx we, wd;
        rpl_rc_mix sge[3], sgd[3];
        rpl_rc_msint_ctx_init_array(se, 2, cap);
        rpl_rc_msint_ctx_init_array(sd, 2, cap);
        rpl_rc_mwide_ctx_init_array(&we, 1, cap);
        rpl_rc_mwide_ctx_init_array(&wd, 1, cap);
        rpl_rc_mix_init_array(sge, 3, cap);
        rpl_rc_mix_init_array(sgd, 3, cap);
        rpl_rc_enc e;
        rpl_rc_enc_init(&e);
        for (int i = 0; i < N; i++) {
            if (i % 3 == 2)
                rpl_rc_enc_mwide(&e, &we, v[i], two);
            else
                rpl_rc_enc_msint(&e, &se[i & 1], &se[i & 1].zero, &sge[i % 3], &se[i & 1].mag[0],
                                 v[i], two);
        }
        const uint8_t *buf;
        size_t size;
        assert_int_equal(rpl_rc_enc_finish(&e, &buf, &size), RPL_OK);
        rpl_rc_dec d;
        rpl_rc_dec_init(&d, buf, size);
        for (int i = 0; i < N; i++) {
            const int32_t got = i % 3 == 2 ? rpl_rc_dec_mwide(&d, &wd, two)
                                           : rpl_rc_dec_msint(&d, &sd[i & 1], &sd[i & 1].zero,
                                                              &sgd[i % 3], &sd[i & 1].mag[0], two);
            assert_int_equal(got, v[i]);
        }
        assert_int_equal(rpl_rc_dec_end(&d), RPL_OK);
        assert_memory_equal(se, sd, sizeof se);
        assert_memory_equal(sge, sgd, sizeof sge);
        rpl_rc_enc_free(&e);
    }
    free(v);
}

/* rpl_rc_dec_mbit_split() (two paths by the bin, rpl_rc_mix_update_known()) reads the same
 * bins as rpl_rc_dec_mbit() and leaves the same decoder and context state, bin by bin, with
 * both rates and with one, on skewed and drifting bins (the counts pass every step row). */
static void test_mix_split(void **state)
{
    (void)state;
    rng r = {23};
    enum { N = 60000 };
    for (int two = 1; two >= 0; two--) {
        const unsigned cap = two ? RPL_RC_MIX_FAST : RPL_RC_RATE_MAX;
        rpl_rc_mix ce[4], c1[4], c2[4];
        rpl_rc_mix_init_array(ce, 4, cap);
        rpl_rc_mix_init_array(c1, 4, cap);
        rpl_rc_mix_init_array(c2, 4, cap);
        unsigned *bins = malloc(sizeof *bins * N);
        assert_non_null(bins);
        rpl_rc_enc e;
        rpl_rc_enc_init(&e);
        for (int i = 0; i < N; i++) {
            const double p1 = i % 4 == 0 ? 0.03 : i % 4 == 1 ? 0.5 + 0.45 * sin(i * 1e-3)
                              : i % 4 == 2 ? (i < N / 2 ? 0.9 : 0.1) : 0.5;
            bins[i] = rng_bit(&r, p1);
            rpl_rc_enc_mbit(&e, &ce[i % 4], bins[i], two);
        }
        const uint8_t *buf;
        size_t size;
        assert_int_equal(rpl_rc_enc_finish(&e, &buf, &size), RPL_OK);
        rpl_rc_dec d1, d2;
        rpl_rc_dec_init(&d1, buf, size);
        rpl_rc_dec_init(&d2, buf, size);
        for (int i = 0; i < N; i++) {
            const unsigned b1 = rpl_rc_dec_mbit(&d1, &c1[i % 4], two);
            const unsigned b2 = rpl_rc_dec_mbit_split(&d2, &c2[i % 4], two);
            assert_int_equal(b1, bins[i]);
            assert_int_equal(b2, bins[i]);
            assert_int_equal(d1.range, d2.range);
            assert_int_equal(d1.code, d2.code);
            assert_memory_equal(&c1[i % 4], &c2[i % 4], sizeof c1[0]);
        }
        assert_int_equal(rpl_rc_dec_end(&d2), RPL_OK);
        assert_memory_equal(ce, c2, sizeof ce);
        rpl_rc_enc_free(&e);
        free(bins);
    }
}

/* Every symbol alone, and the empty stream: 0 bytes, decodes with no error. */
static void test_empty_and_single(void **state)
{
    (void)state;
    script s = script_alloc(0);
    size_t size = 99;
    roundtrip(&s, &size);
    assert_int_equal(size, 0);
    rpl_rc_dec d;
    rpl_rc_dec_init(&d, NULL, 0);
    assert_int_equal(rpl_rc_dec_end(&d), RPL_OK);
    free(s.ops);

    static const int32_t vals[] = {0, 1, -1, 14, 15, -15, 1000000, INT32_MAX, -INT32_MAX};
    for (size_t i = 0; i < sizeof vals / sizeof vals[0]; i++) {
        script one = script_alloc(1);
        one.ops[0] = (op){OP_SINT, 0, 0, vals[i]};
        roundtrip(&one, &size);
        /* at most 2 + 14 bins at p = 1/2, 61 bypass bins and one flush byte */
        assert_true(size <= 11);
        one.ops[0] = (op){OP_BIT, 0, 0, (int32_t)(i & 1)};
        roundtrip(&one, &size);
        assert_true(size <= 1);
        free(one.ops);
    }
}

/* i.i.d. bins on one context: the stream against n * H(p) of the empirical frequency. The
 * model's window of ~128 bins (rcmodel.h) costs about 0.0028 bit/bin of estimation noise,
 * relatively most at small p: measured +2.7% at p = 0.01, +0.6% at 0.1, +0.3% at 0.3 and
 * 0.5 (printed); asserted with some slack. */
static void test_efficiency_bits(void **state)
{
    (void)state;
    static const double p1[4] = {0.01, 0.1, 0.3, 0.5};
    static const double bound[4] = {1.04, 1.012, 1.006, 1.005};
    const size_t n = 2000000, warm = 1000;
    for (int t = 0; t < 4; t++) {
        rng r = {100u + (uint64_t)t};
        script s = script_alloc(n);
        size_t ones = 0;
        for (size_t i = 0; i < n; i++) {
            unsigned b = rng_bit(&r, p1[t]);
            ones += b;
            s.ops[i] = (op){OP_BIT, 0, 0, (int32_t)b};
        }
        size_t size;
        roundtrip(&s, &size);
        double h = (double)n * bin_entropy((double)ones / (double)n);
        double ratio = (8.0 * (double)size) / (h + (double)warm * bin_entropy(p1[t]));
        printf("# p = %.2f: %zu bytes, entropy %.0f bytes, ratio %.4f\n", p1[t], size,
               h / 8.0, 8.0 * (double)size / h);
        assert_true(ratio < bound[t]);
        free(s.ops);
    }
}

/* The signed-integer binarisation on a Laplacian source, one context set, against the
 * empirical entropy of the values. The adaptive unary bins model any distribution of |v| up
 * to 14 exactly, so the loss is the model noise (< 1%, asserted < 2%) while escapes are rare;
 * the escape's Exp-Golomb bins are bypass (equiprobable), which costs ~12% at theta = 0.95
 * (mean |v| ~ 19, 46% of the values escape; asserted < 15%). */
static void test_efficiency_sint(void **state)
{
    (void)state;
    static const double theta[4] = {0.2, 0.5, 0.8, 0.95};
    const size_t n = 1000000;
    for (int t = 0; t < 4; t++) {
        rng r = {200u + (uint64_t)t};
        script s = script_alloc(n);
        enum { HMAX = 4096 };
        size_t *hist = calloc(2 * HMAX + 1, sizeof(size_t));
        assert_non_null(hist);
        for (size_t i = 0; i < n; i++) {
            int32_t v = rng_laplace(&r, theta[t]);
            assert_true(v > -HMAX && v < HMAX);
            hist[v + HMAX]++;
            s.ops[i] = (op){OP_SINT, 0, 0, v};
        }
        double h = 0.0;
        for (size_t i = 0; i <= 2 * HMAX; i++)
            if (hist[i])
                h -= (double)hist[i] * log2((double)hist[i] / (double)n);
        size_t size;
        roundtrip(&s, &size);
        double ratio = 8.0 * (double)size / h;
        printf("# Laplacian theta %.2f: %.3f bit/symbol, entropy %.3f, ratio %.4f\n", theta[t],
               8.0 * (double)size / (double)n, h / (double)n, ratio);
        assert_true(ratio < (theta[t] < 0.9 ? 1.02 : 1.15));
        free(hist);
        free(s.ops);
    }
}

/* Same symbols, same bytes; a reset encoder reproduces them without reallocating. */
static void test_determinism(void **state)
{
    (void)state;
    rng r = {4};
    script s = script_alloc(200000);
    fill_bits(&s, 0, s.n / 2, &r);
    for (size_t i = s.n / 2; i < s.n; i++)
        s.ops[i] = (op){OP_SINT, 0, (uint16_t)(i % NSET), rng_laplace(&r, 0.7)};
    size_t n1, n2;
    uint8_t *a = script_to_bytes(&s, &n1);
    uint8_t *b = script_to_bytes(&s, &n2);
    assert_int_equal(n1, n2);
    assert_memory_equal(a, b, n1);

    rpl_rc_enc e;
    rpl_rc_enc_init(&e);
    for (int k = 0; k < 3; k++) {
        rpl_rc_enc_reset(&e);
        script_encode(&s, &e);
        const uint8_t *c;
        size_t n3;
        assert_int_equal(rpl_rc_enc_finish(&e, &c, &n3), RPL_OK);
        assert_int_equal(n3, n1);
        assert_memory_equal(c, a, n1);
    }
    rpl_rc_enc_free(&e);
    free(a);
    free(b);
    free(s.ops);
}

/* The format is frozen: a fixed script gives these exact bytes (size and FNV-1a 64). A
 * change here is a bitstream change (the probability model, the binarisation, the flush). */
static void test_golden(void **state)
{
    (void)state;
    rng r = {7};
    script s = script_alloc(20000);
    for (size_t i = 0; i < s.n; i++) {
        unsigned k = (unsigned)(rng_next(&r) % 4);
        if (k == 0) {
            unsigned c = (unsigned)(rng_next(&r) % NCTX);
            unsigned bin = (rng_next(&r) & 0xFFFF) < 1000u * (c % 8) + 300u;
            s.ops[i] = (op){OP_BIT, 0, (uint16_t)c, (int32_t)bin};
        } else if (k == 1) {
            unsigned w = (unsigned)(i % 33);
            uint32_t mask = w == 32 ? 0xFFFFFFFFu : (1u << w) - 1u;
            s.ops[i] = (op){OP_BYPASS, (uint8_t)w, 0, (int32_t)((uint32_t)rng_next(&r) & mask)};
        } else {
            /* geometric magnitude from integer coin flips (no libm: the golden bytes must
             * not depend on the platform's log()), random sign */
            int32_t m = 0;
            while (m < 100 && (rng_next(&r) & 0xFFFF) < 49152u)
                m++;
            s.ops[i] = (op){OP_SINT, 0, (uint16_t)(i % NSET), (rng_next(&r) & 1) ? -m : m};
        }
    }
    size_t size;
    uint8_t *b = script_to_bytes(&s, &size);
    uint64_t h = UINT64_C(0xcbf29ce484222325);
    for (size_t i = 0; i < size; i++)
        h = (h ^ b[i]) * UINT64_C(0x100000001b3);
    printf("# golden: %zu bytes, fnv %016llx\n", size, (unsigned long long)h);
    assert_int_equal(size, 15085);
    assert_true(h == UINT64_C(0x31b93732730072df));
    free(b);
    free(s.ops);
}

/* A mixed stream of a few thousand symbols, decoded from every prefix and with bytes
 * appended, each in an exact-size allocation (ASan catches any read outside it). Every
 * prefix except the one a byte short must fail (the error flag or rpl_rc_dec_end); prefixes
 * more than RPL_RC_DEC_PAD bytes short must set the flag. Any appended bytes (zero or not)
 * must fail rpl_rc_dec_end. */
static void test_prefixes_and_trailing(void **state)
{
    (void)state;
    for (uint64_t seed = 10; seed < 16; seed++) {
        rng r = {seed};
        script s = script_alloc(3000);
        for (size_t i = 0; i < s.n; i++) {
            unsigned k = (unsigned)(rng_next(&r) % 8);
            if (k == 0)
                fill_bits(&s, i, i + 1, &r);
            else if (k == 1)
                s.ops[i] = (op){OP_BYPASS, 13, 0, (int32_t)(rng_next(&r) & 8191)};
            else
                s.ops[i] = (op){OP_SINT, 0, (uint16_t)(k % NSET), rng_laplace(&r, 0.6)};
        }
        size_t size;
        uint8_t *full = script_to_bytes(&s, &size);
        assert_true(size > 100);
        for (size_t len = 0; len <= size; len++) {
            uint8_t *p = malloc(len ? len : 1);
            assert_non_null(p);
            memcpy(p, full, len);
            int err, end;
            size_t bad = script_decode(&s, len ? p : NULL, len, &err, &end);
            if (len == size) {
                assert_int_equal(bad, s.n);
                assert_int_equal(end, RPL_OK);
            } else {
                /* One byte short can pass (the flush trims >= 3 bytes, the decoder pads up to
                 * 4, and it follows whatever value the bytes give: rangedec.h). */
                if (len + 1 < size && end == RPL_OK)
                    fail_msg("seed %d: prefix %zu of %zu accepted", (int)seed, len, size);
                if (len + RPL_RC_DEC_PAD < size)
                    assert_int_equal(err, RPL_ERR_TRUNCATED);
            }
            free(p);
        }
        for (size_t extra = 1; extra <= 8; extra++) {
            for (unsigned fillv = 0; fillv < 256; fillv += 85) {
                uint8_t *p = malloc(size + extra);
                assert_non_null(p);
                memcpy(p, full, size);
                memset(p + size, (int)fillv, extra);
                int err, end;
                script_decode(&s, p, size + extra, &err, &end);
                if (end == RPL_OK)
                    fail_msg("seed %d: %zu trailing bytes 0x%02x accepted", (int)seed, extra,
                             fillv);
                free(p);
            }
        }
        free(full);
        free(s.ops);
    }
}

/* Random bytes of random lengths decoded as the mixed script (and as long runs of integers
 * from 0xFF / 0x00 fills, the escape's worst cases): no memory error, bounded work. */
static void test_garbage(void **state)
{
    (void)state;
    rng r = {5};
    script s = script_alloc(5000);
    for (size_t i = 0; i < s.n; i++)
        s.ops[i] = (op){(uint8_t)(i % 3 == 0 ? OP_BIT : i % 3 == 1 ? OP_SINT : OP_BYPASS),
                        (uint8_t)(i % 33), (uint16_t)(i % NSET), 0};
    for (int t = 0; t < 600; t++) {
        size_t len = (size_t)(rng_next(&r) % 2000);
        uint8_t *p = malloc(len ? len : 1);
        assert_non_null(p);
        int fillv = t % 3 == 0 ? 0xFF : t % 3 == 1 ? -1 : 0x00;
        for (size_t i = 0; i < len; i++)
            p[i] = fillv >= 0 ? (uint8_t)fillv : (uint8_t)rng_next(&r);
        int err, end;
        script_decode(&s, len ? p : NULL, len, &err, &end);
        if (len < 100)
            assert_int_not_equal(err, RPL_OK); /* 5000 symbols cannot fit */
        free(p);
    }
    free(s.ops);
}

/* Escapes that would overflow int32: 31 prefix ones, and 30 ones with a too-large suffix,
 * coded by hand with bypass bins after the unary bins; the decoder flags them and returns
 * 0. The last valid escape (INT32_MAX) decodes. */
static void test_escape_overflow(void **state)
{
    (void)state;
    for (int c = 0; c < 3; c++) {
        rpl_rc_enc e;
        rpl_rc_enc_init(&e);
        rpl_rc_sint_ctx set;
        rpl_rc_sint_ctx_init(&set);
        rpl_rc_enc_bit(&e, &set.zero, 1);
        rpl_rc_enc_bit(&e, &set.sign, 0);
        for (int i = 0; i < RPL_RC_SINT_UNARY; i++)
            rpl_rc_enc_bit(&e, &set.mag[i], 1);
        if (c == 0) { /* 31 ones */
            rpl_rc_enc_bypass(&e, 0x7FFFFFFFu, 31);
            rpl_rc_enc_bypass(&e, 0, 1);
        } else { /* k = 30, u = 2^30 + bits; |v| = u + 14 */
            rpl_rc_enc_bypass(&e, 0x3FFFFFFFu << 1, 31);
            rpl_rc_enc_bypass(&e, c == 1 ? 0x3FFFFFFFu : (uint32_t)INT32_MAX - 14u - (1u << 30),
                              30);
        }
        rpl_rc_enc_bypass(&e, 0x5A, 8);
        const uint8_t *b;
        size_t size;
        assert_int_equal(rpl_rc_enc_finish(&e, &b, &size), RPL_OK);
        uint8_t *p = malloc(size);
        assert_non_null(p);
        memcpy(p, b, size);
        rpl_rc_dec d;
        rpl_rc_dec_init(&d, p, size);
        rpl_rc_sint_ctx dset;
        rpl_rc_sint_ctx_init(&dset);
        int32_t v = rpl_rc_dec_sint(&d, &dset);
        if (c < 2) {
            assert_int_equal(v, 0);
            assert_int_equal(rpl_rc_dec_error(&d), RPL_ERR_FORMAT);
            assert_int_equal(rpl_rc_dec_end(&d), RPL_ERR_FORMAT);
        } else {
            assert_int_equal(v, INT32_MAX);
            assert_int_equal(rpl_rc_dec_bypass(&d, 8), 0x5A);
            assert_int_equal(rpl_rc_dec_end(&d), RPL_OK);
        }
        free(p);
        rpl_rc_enc_free(&e);
    }
}

/* Argument errors stick: INT32_MIN and bypass widths above 32. */
static void test_arg_errors(void **state)
{
    (void)state;
    rpl_rc_enc e;
    rpl_rc_enc_init(&e);
    rpl_rc_sint_ctx set;
    rpl_rc_sint_ctx_init(&set);
    rpl_rc_enc_sint(&e, &set, INT32_MIN);
    rpl_rc_enc_sint(&e, &set, 5);
    const uint8_t *b = (const uint8_t *)&e;
    size_t size = 1;
    assert_int_equal(rpl_rc_enc_finish(&e, &b, &size), RPL_ERR_RANGE);
    assert_null(b);
    assert_int_equal(size, 0);
    rpl_rc_enc_reset(&e);
    rpl_rc_enc_bypass(&e, 0, 33);
    assert_int_equal(rpl_rc_enc_finish(&e, &b, &size), RPL_ERR_INVALID_ARG);
    rpl_rc_enc_free(&e);

    static const uint8_t zeros[8] = {0};
    rpl_rc_dec d;
    rpl_rc_dec_init(&d, zeros, sizeof zeros);
    assert_int_equal(rpl_rc_dec_bypass(&d, 40), 0);
    assert_int_equal(rpl_rc_dec_error(&d), RPL_ERR_INVALID_ARG);
}

/* The model's invariant 0 < p0 < 2^15 under long runs at every rate. */
static void test_model_bounds(void **state)
{
    (void)state;
    rpl_rc_prob c;
    rpl_rc_prob_init(&c);
    for (int run = 0; run < 6; run++) {
        for (int i = 0; i < 100000; i++) {
            rpl_rc_prob_update(&c, (unsigned)(run & 1));
            assert_true(c.p0 >= 1 && c.p0 < RPL_RC_PROB_ONE);
        }
        if (run & 1)
            assert_true(c.p0 < 200);
        else
            assert_true(c.p0 > RPL_RC_PROB_ONE - 200);
    }
    assert_int_equal(c.count, RPL_RC_COUNT_MAX);
}

/* A first window no encoder writes (0xFFFFFFFF) is refused at once: it used to decode, with
 * the code outside its interval, to the same symbols as a different, valid stream (found by
 * fuzz_range: 13 bytes of 0xFF read as 1600 ones). */
static void test_impossible_window(void **state)
{
    (void)state;
    uint8_t ff[13];
    memset(ff, 0xFF, sizeof ff);
    uint8_t *exact = malloc(sizeof ff);
    assert_non_null(exact);
    memcpy(exact, ff, sizeof ff);
    rpl_rc_dec d;
    rpl_rc_dec_init(&d, exact, sizeof ff);
    assert_int_equal(rpl_rc_dec_error(&d), RPL_ERR_FORMAT);
    rpl_rc_prob c;
    rpl_rc_prob_init(&c);
    for (int i = 0; i < 100; i++)
        (void)rpl_rc_dec_bit(&d, &c);
    assert_int_equal(rpl_rc_dec_error(&d), RPL_ERR_FORMAT); /* sticky */
    assert_int_equal(rpl_rc_dec_end(&d), RPL_ERR_FORMAT);
    free(exact);
}

/* The context layout coefmodel.h documents: 108 signed-integer sets and 36 zero bins per
 * band, 64 bytes a set, and rpl_coef_ctx() indexing
 * ((((band * 3 + component) * NCLASS + prev_class) * NCLASS + parent_class) * NMODES + mode)
 * over exactly that many sets (the comment once said "* 3 + mode" and 54 sets). */
static void test_coef_context_layout(void **state)
{
    (void)state;
    assert_int_equal(RPL_COEF_SETS_PER_BAND, 108);
    assert_int_equal(RPL_COEF_ZSETS_PER_BAND, 36);
    assert_int_equal(sizeof(rpl_rc_sint_ctx), 64);
    uint8_t pcls[6] = {0, 1, 2, 2, 0, 1};
    rpl_coef_model m;
    memset(&m, 0, sizeof m);
    m.pcls = pcls;
    rpl_rc_sint_ctx *base = calloc(2 * RPL_COEF_SETS_PER_BAND, sizeof *base); /* two bands */
    assert_non_null(base);
    m.ctx = base;
    size_t seen = 0, last = 0;
    for (uint32_t b = 0; b < 2; b++)
        for (size_t i = 0; i < 6; i++)
            for (unsigned par = 0; par < RPL_COEF_NCLASS; par++)
                for (unsigned mode = 0; mode < RPL_COEF_NMODES; mode++) {
                    size_t s = (size_t)(rpl_coef_ctx(&m, b, i, par, mode) - base);
                    size_t want = (((b * 3 + i % 3) * RPL_COEF_NCLASS + pcls[i]) *
                                       RPL_COEF_NCLASS + par) * RPL_COEF_NMODES + mode;
                    assert_int_equal(s, want);
                    assert_true(s < (b + 1) * (size_t)RPL_COEF_SETS_PER_BAND);
                    assert_true(s >= b * (size_t)RPL_COEF_SETS_PER_BAND);
                    last = s > last ? s : last;
                    seen++;
                }
    assert_int_equal(last, 2 * RPL_COEF_SETS_PER_BAND - 1); /* the last set is used */
    assert_true(seen > 0);
    free(base);
}

/* A coefficient model of nb bands of the given sizes (band b's parents in band b - 1, some
 * without one), its arrays zeroed by calloc (freed by free_model()). */
static void make_model(rpl_coef_model *m, uint32_t nb, const size_t *sizes, rng *r)
{
    memset(m, 0, sizeof *m);
    m->nbands = nb;
    m->band_start = calloc(nb + 1, sizeof *m->band_start);
    assert_non_null(m->band_start);
    for (uint32_t b = 0; b < nb; b++)
        m->band_start[b + 1] = m->band_start[b] + sizes[b];
    const size_t nc = m->ncoef = m->band_start[nb];
    m->parent = calloc(nc, sizeof *m->parent);
    m->prev = calloc(3 * nc, sizeof *m->prev);
    m->prev2 = calloc(3 * nc, sizeof *m->prev2);
    m->pcls = calloc(3 * nc, 1);
    m->mag = calloc(nc, 1);
    m->ctx = calloc((size_t)nb * RPL_COEF_SETS_PER_BAND, sizeof *m->ctx);
    m->zctx = calloc((size_t)nb * RPL_COEF_ZSETS_PER_BAND, sizeof *m->zctx);
    m->mode_ctx = calloc(3 * (size_t)nb, sizeof *m->mode_ctx);
    m->mode = calloc(nb, 1);
    assert_true(m->parent && m->prev && m->prev2 && m->pcls && m->mag && m->ctx && m->zctx &&
                m->mode_ctx && m->mode);
    for (uint32_t b = 0; b < nb; b++)
        for (size_t j = m->band_start[b]; j < m->band_start[b + 1]; j++)
            m->parent[j] = b == 0 || rng_next(r) % 5 == 0
                               ? RPL_COEF_NO_PARENT
                               : (uint32_t)(m->band_start[b - 1] + rng_next(r) % sizes[b - 1]);
}

static void free_model(rpl_coef_model *m)
{
    free(m->band_start);
    free(m->parent);
    free(m->prev);
    free(m->prev2);
    free(m->pcls);
    free(m->mag);
    free(m->ctx);
    free(m->zctx);
    free(m->mode_ctx);
    free(m->mode);
}

/* An I-frame decoded in parts (rpl_coef_decode_iframe_span(): the decoder's lookahead
 * decodes the next block's over two frames' turns) is the one-call decode
 * (rpl_coef_decode_iframe_into()) bit for bit: on payloads of random bytes (whatever they
 * decode to: small values, escapes, values out of range) and parts of random lengths (0,
 * within a band, across bands, past the end), the same values, classes, contexts, modes,
 * bytes consumed and end status (or, should a value leave the range, the same error at
 * the same entry). */
static void test_iframe_spans(void **state)
{
    (void)state;
    rng r = {0x6a09e667f3bcc908u};
    int whole = 0, errors = 0;
    for (int trial = 0; trial < 300; trial++) {
        const uint32_t nb = 1 + (uint32_t)(rng_next(&r) % 5);
        size_t sizes[5];
        for (uint32_t b = 0; b < nb; b++)
            sizes[b] = 1 + rng_next(&r) % (b == 0 ? 6 : 40 * b);
        rpl_coef_model m1, m2;
        const rng rm = r;
        make_model(&m1, nb, sizes, &r);
        r = rm;
        make_model(&m2, nb, sizes, &r);
        const size_t nc = m1.ncoef;
        uint8_t buf[1024];
        const size_t n = 16 + rng_next(&r) % (sizeof buf - 16);
        for (size_t i = 0; i < n; i++) /* mostly small values: a long run of low bytes */
            buf[i] = (uint8_t)(trial % 3 == 0 ? rng_next(&r) : rng_next(&r) % 4 ? 0x40 : rng_next(&r));
        int32_t *q1 = calloc(3 * nc, sizeof *q1), *q2 = calloc(3 * nc, sizeof *q2);
        assert_true(q1 && q2);
        rpl_coef_model_reset_contexts(&m1);
        rpl_coef_model_reset_contexts(&m2);
        rpl_rc_dec d1, d2;
        rpl_rc_dec_init(&d1, buf, n);
        rpl_rc_dec_init(&d2, buf, n);
        size_t bad1 = 0, bad2 = 0, at = 0;
        const int st1 = rpl_coef_decode_iframe_into(&m1, &d1, q1, &bad1, NULL);
        int st2 = RPL_OK;
        while (st2 == RPL_OK && at < nc) {
            const size_t step = rng_next(&r) % 4 == 0 ? 0 : rng_next(&r) % (nc / 2 + 2);
            const size_t end = rng_next(&r) % 8 == 0 ? SIZE_MAX : at + step;
            st2 = rpl_coef_decode_iframe_span(&m2, &d2, q2, &at, end, &bad2, NULL);
            if (st2 == RPL_OK)
                assert_true(at == (end < nc ? end : nc));
        }
        assert_int_equal(st1, st2);
        if (st1 < 0) {
            assert_int_equal(bad1, bad2);
            errors++;
        } else {
            whole++;
            assert_memory_equal(q1, q2, sizeof *q1 * 3 * nc);
            assert_memory_equal(m1.mag, m2.mag, nc);
            assert_memory_equal(m1.pcls, m2.pcls, 3 * nc);
            assert_memory_equal(m1.ctx, m2.ctx, sizeof *m1.ctx * nb * RPL_COEF_SETS_PER_BAND);
            assert_memory_equal(m1.zctx, m2.zctx, sizeof *m1.zctx * nb * RPL_COEF_ZSETS_PER_BAND);
            assert_memory_equal(m1.mode, m2.mode, nb);
            assert_int_equal(rpl_rc_dec_consumed(&d1), rpl_rc_dec_consumed(&d2));
            assert_int_equal(rpl_rc_dec_end(&d1), rpl_rc_dec_end(&d2));
        }
        free(q1);
        free(q2);
        free_model(&m1);
        free_model(&m2);
    }
    print_message("# I-frames in parts: %d whole, %d with a bad value\n", whole, errors);
    assert_true(whole > 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bits),
        cmocka_unit_test(test_bits_runs),
        cmocka_unit_test(test_bypass),
        cmocka_unit_test(test_sint),
        cmocka_unit_test(test_mix),
        cmocka_unit_test(test_mix_split),
        cmocka_unit_test(test_empty_and_single),
        cmocka_unit_test(test_efficiency_bits),
        cmocka_unit_test(test_efficiency_sint),
        cmocka_unit_test(test_determinism),
        cmocka_unit_test(test_golden),
        cmocka_unit_test(test_prefixes_and_trailing),
        cmocka_unit_test(test_garbage),
        cmocka_unit_test(test_escape_overflow),
        cmocka_unit_test(test_arg_errors),
        cmocka_unit_test(test_model_bounds),
        cmocka_unit_test(test_impossible_window),
        cmocka_unit_test(test_coef_context_layout),
        cmocka_unit_test(test_iframe_spans),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
