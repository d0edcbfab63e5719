/* Fuzz target: the range coder (src/common/rangedec.h, src/common/rcmodel.h and, for the
 * round trip, src/encode/rangeenc.h). Byte 0 chooses the mode.
 *  - bit 7 clear, decode: the input after 3 bytes is a stream, decoded with a schedule of
 *    (byte 1 | (byte 2 & 7) << 8) symbols drawn from byte 0 (bits 0..1: bits with 4
 *    contexts, bypass of 0..32 bits, signed integers with 2 context sets, or a mix; bits
 *    2..5 seed the draw; bit 6 puts one bypass of 33 bits, a misuse, in the middle). Checks:
 *    no read outside the input, range >= 2^24 and at most RPL_RC_DEC_PAD padding bytes
 *    between symbols, the first error sticks, bypass values fit their width, signed values
 *    in [-(2^31-1), 2^31-1] (0 with a new escape error), rpl_rc_dec_end() reports the
 *    sticky error; and when it accepts the stream, re-encoding the decoded symbols gives a
 *    stream that decodes to them too (-DFUZZ_RANGE_CANONICAL: gives the input exactly).
 *  - bit 7 set, round trip: the rest is a list of symbols (per symbol a byte t: t & 3 = 0 a
 *    bit (context (t >> 2) & 3, value (t >> 4) & 1), 3 a run of 1 + next byte such bits, 1 a
 *    bypass (next byte % 33 bits of the next 4 bytes), 2 a signed integer (set (t >> 2) & 1;
 *    an int8 from the next byte when t & 8, else an int32 from the next 4)); they are
 *    encoded, then decoded from an exact-size copy: the same symbols and exact consumption;
 *    INT32_MIN must make the encoder fail with RPL_ERR_RANGE; one appended byte must be
 *    refused. Seed corpus (fuzz/corpus/range/): symbol lists for the round trip and encoder
 *    output with a matching decode schedule. */
#include "fuzz.h"

#include "common/rangedec.h"
#include "common/rcmodel.h"
#include "encode/rangeenc.h"

#define NCTX 4
#define NSINT 2
#define MAX_SYMS 16384

enum { SYM_BIT, SYM_BYPASS, SYM_SINT };

typedef struct {
    uint8_t kind, ctx, nbits;
    uint32_t value; /* the bin, the bypass bits or the int32's bits */
} sym;

typedef struct {
    rpl_rc_prob bit[NCTX];
    rpl_rc_sint_ctx sint[NSINT];
} contexts;

static void ctx_init(contexts *c)
{
    rpl_rc_prob_init_array(c->bit, NCTX);
    rpl_rc_sint_ctx_init_array(c->sint, NSINT);
}

/* Encodes s[0..n) into a malloc'd exact-size buffer; returns rpl_rc_enc_finish()'s status. */
static int encode(const sym *s, size_t n, uint8_t **out, size_t *size)
{
    contexts c;
    ctx_init(&c);
    rpl_rc_enc e;
    rpl_rc_enc_init(&e);
    for (size_t i = 0; i < n; i++) {
        if (s[i].kind == SYM_BIT)
            rpl_rc_enc_bit(&e, &c.bit[s[i].ctx], s[i].value);
        else if (s[i].kind == SYM_BYPASS)
            rpl_rc_enc_bypass(&e, s[i].value, s[i].nbits);
        else
            rpl_rc_enc_sint(&e, &c.sint[s[i].ctx], (int32_t)s[i].value);
    }
    const uint8_t *b;
    int st = rpl_rc_enc_finish(&e, &b, size);
    FUZZ_CHECK(st != RPL_OK || (*size == 0) == (b == NULL));
    FUZZ_CHECK(st == RPL_OK || (b == NULL && *size == 0));
    *out = fuzz_copy(b, *size);
    rpl_rc_enc_free(&e);
    return st;
}

/* Decodes one symbol of the kind, context and width of *s into *s->value, checking the
 * decoder's invariants. */
static void decode_one(rpl_rc_dec *d, contexts *c, sym *s)
{
    int err0 = rpl_rc_dec_error(d);
    if (s->kind == SYM_BIT) {
        s->value = rpl_rc_dec_bit(d, &c->bit[s->ctx]);
        FUZZ_CHECK(s->value <= 1);
    } else if (s->kind == SYM_BYPASS) {
        s->value = rpl_rc_dec_bypass(d, s->nbits);
        FUZZ_CHECK(s->nbits >= 32 || s->value < (1u << s->nbits));
        if (s->nbits > 32)
            FUZZ_CHECK(s->value == 0 && rpl_rc_dec_error(d) == (err0 ? err0 : RPL_ERR_INVALID_ARG));
    } else {
        int32_t v = rpl_rc_dec_sint(d, &c->sint[s->ctx]);
        FUZZ_CHECK(v != INT32_MIN);
        if (!err0 && rpl_rc_dec_error(d) == RPL_ERR_FORMAT)
            FUZZ_CHECK(v == 0);
        s->value = (uint32_t)v;
    }
    int err = rpl_rc_dec_error(d);
    FUZZ_CHECK(!err0 || err == err0); /* sticky */
    FUZZ_CHECK(err == RPL_OK || err == RPL_ERR_TRUNCATED || err == RPL_ERR_FORMAT ||
               err == RPL_ERR_INVALID_ARG);
    FUZZ_CHECK(d->start <= d->cur && d->cur <= d->end);
    FUZZ_CHECK(d->pad <= RPL_RC_DEC_PAD);
    FUZZ_CHECK(d->range >= (1u << 24));
}

static uint32_t next_rand(uint32_t *x)
{
    *x = *x * 1664525u + 1013904223u;
    return *x >> 16;
}

static void decode_mode(const uint8_t *data, size_t size)
{
    if (size < 3)
        return;
    unsigned mix = data[0] & 3, misuse = (data[0] >> 6) & 1;
    uint32_t seed = (data[0] >> 2) & 15;
    size_t n = data[1] | (size_t)(data[2] & 7) << 8;
    sym *s = calloc(n ? n : 1, sizeof *s);
    FUZZ_CHECK(s != NULL);
    for (size_t i = 0; i < n; i++) {
        uint32_t r = next_rand(&seed);
        unsigned kind = mix == 3 ? r % 3 : mix;
        s[i].kind = (uint8_t)kind;
        s[i].ctx = (uint8_t)((r >> 2) % (kind == SYM_SINT ? NSINT : NCTX));
        s[i].nbits = (uint8_t)(kind == SYM_BYPASS ? (r >> 5) % 33 : 0);
    }
    if (misuse && n) {
        s[n / 2].kind = SYM_BYPASS;
        s[n / 2].nbits = 33;
    }
    size -= 3;
    uint8_t *buf = fuzz_copy(data + 3, size);
    rpl_rc_dec d;
    rpl_rc_dec_init(&d, buf, size);
    contexts c;
    ctx_init(&c);
    size_t done = 0, after_err = 0;
    for (; done < n && after_err < 8; done++) {
        decode_one(&d, &c, &s[done]);
        after_err += rpl_rc_dec_error(&d) != 0;
    }
    int err = rpl_rc_dec_error(&d);
    int end = rpl_rc_dec_end(&d);
    FUZZ_CHECK(!err || end == err);
    FUZZ_CHECK(end == RPL_OK || end == RPL_ERR_TRUNCATED || end == RPL_ERR_FORMAT ||
               end == RPL_ERR_INVALID_ARG);
    if (end == RPL_OK) {
        FUZZ_CHECK(done == n && rpl_rc_dec_consumed(&d) == size);
        uint8_t *e;
        size_t en;
        FUZZ_CHECK(encode(s, n, &e, &en) == RPL_OK);
#ifdef FUZZ_RANGE_CANONICAL
        /* Stronger than rangedec.h promises: the only stream it accepts. The decoder now
         * refuses an impossible first window (13 bytes of 0xFF, corpus canonical_ff.bin), but
         * other non-canonical streams are still accepted (e.g. AQYA/////P//A///v/8JAAE=, found
         * by CI's 20 s run), hence off by default. */
        FUZZ_CHECK(en == size && !memcmp(e, buf, size));
#else
        /* The encoder's stream for those symbols is itself accepted, with the same symbols. */
        rpl_rc_dec d2;
        rpl_rc_dec_init(&d2, e, en);
        ctx_init(&c);
        for (size_t i = 0; i < n; i++) {
            sym r = s[i];
            decode_one(&d2, &c, &r);
            FUZZ_CHECK(r.value == s[i].value);
        }
        FUZZ_CHECK(rpl_rc_dec_end(&d2) == RPL_OK);
#endif
        free(e);
    }
    free(buf);
    free(s);
}

static void round_trip_mode(const uint8_t *data, size_t size)
{
    sym *s = calloc(MAX_SYMS, sizeof *s);
    FUZZ_CHECK(s != NULL);
    size_t n = 0, at = 1;
    int has_min = 0;
    while (at < size && n < MAX_SYMS) {
        unsigned t = data[at++];
        unsigned kind = t & 3;
        if (kind == 0 || kind == 3) {
            size_t run = 1;
            if (kind == 3) {
                if (at >= size)
                    break;
                run = 1 + (size_t)data[at++];
            }
            for (size_t i = 0; i < run && n < MAX_SYMS; i++)
                s[n++] = (sym){SYM_BIT, (uint8_t)((t >> 2) & 3), 0, (t >> 4) & 1};
        } else if (kind == 1) {
            if (size - at < 5)
                break;
            uint32_t v = (uint32_t)data[at + 1] | (uint32_t)data[at + 2] << 8 |
                         (uint32_t)data[at + 3] << 16 | (uint32_t)data[at + 4] << 24;
            unsigned nb = data[at] % 33;
            at += 5;
            s[n++] = (sym){SYM_BYPASS, 0, (uint8_t)nb, nb == 32 ? v : v & ((1u << nb) - 1)};
        } else {
            uint32_t v;
            if (t & 8) {
                if (at >= size)
                    break;
                v = (uint32_t)(int32_t)(int8_t)data[at++];
            } else {
                if (size - at < 4)
                    break;
                v = (uint32_t)data[at] | (uint32_t)data[at + 1] << 8 |
                    (uint32_t)data[at + 2] << 16 | (uint32_t)data[at + 3] << 24;
                at += 4;
            }
            has_min |= v == 0x80000000u;
            s[n++] = (sym){SYM_SINT, (uint8_t)((t >> 2) & 1), 0, v};
        }
    }
    uint8_t *buf;
    size_t bn;
    int st = encode(s, n, &buf, &bn);
    if (has_min) {
        FUZZ_CHECK(st == RPL_ERR_RANGE);
    } else {
        FUZZ_CHECK(st == RPL_OK);
        sym *r = malloc((n ? n : 1) * sizeof *r);
        FUZZ_CHECK(r != NULL);
        for (int extra = 0; extra < 2; extra++) {
            uint8_t *in = buf;
            if (extra) { /* one appended byte */
                in = malloc(bn + 1);
                FUZZ_CHECK(in != NULL);
                if (bn)
                    memcpy(in, buf, bn);
                in[bn] = (uint8_t)(data[0] * 7 + bn);
            }
            rpl_rc_dec d;
            rpl_rc_dec_init(&d, in, bn + (size_t)extra);
            contexts c;
            ctx_init(&c);
            int same = 1;
            for (size_t i = 0; i < n; i++) {
                r[i] = s[i];
                decode_one(&d, &c, &r[i]);
                same &= r[i].value == s[i].value;
            }
            if (!extra) {
                FUZZ_CHECK(same);
                FUZZ_CHECK(rpl_rc_dec_error(&d) == RPL_OK);
                FUZZ_CHECK(rpl_rc_dec_end(&d) == RPL_OK);
                FUZZ_CHECK(rpl_rc_dec_consumed(&d) == bn);
            } else {
                FUZZ_CHECK(!same || rpl_rc_dec_end(&d) != RPL_OK);
                free(in);
            }
        }
        free(r);
    }
    free(buf);
    free(s);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    if (data[0] & 0x80)
        round_trip_mode(data, size);
    else
        decode_mode(data, size);
    return 0;
}
