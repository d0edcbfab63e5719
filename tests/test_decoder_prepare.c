/* rpl_decoder_prepare() (issue 11: no first-frame hitch): on a complete and a partial stream
 * (RPL_NEED_INPUT until the chunk of the block's first window is pushed, then RPL_OK), the
 * frames and state hashes of a prepared decode bit for bit the encoder's (windowed and
 * frame-by-frame streams, one block and random-access blocks), the window it decodes whole,
 * no allocation after it in a stream of one block, errors found with it the same code, byte
 * and message as without, and prepare after a seek and after a reset. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/decoder.h>
#include <ripple/encoder.h>

#include "common/bytes.h"
#include "common/container.h"
#include "common/crc32c.h"
#include "decode/decoder_internal.h"
#include "synth.h"

/* A synthetic grid's stream (synth_grid: gw x gh vertices, nf frames) at step 1e-3, windows
 * of `latency` frames (0: every frame on its own), the keyframe interval keyint, with the
 * encoder's reconstruction and per-frame state hashes. */
typedef struct enc {
    rpl_anim a;
    uint32_t nv, nf;
    size_t n3;            /* 3 nv nf */
    float *recon, *out;   /* the encoder's frames; a decode's */
    uint64_t *want, *got; /* the encoder's state hashes, 2 per frame; a decode's */
    uint8_t *s;
    size_t n;
} enc;

static void enc_make(enc *e, uint32_t gw, uint32_t gh, uint32_t nf, uint32_t latency,
                     uint32_t keyint)
{
    memset(e, 0, sizeof *e);
    assert_int_equal(synth_grid(&e->a, gw, gh, nf), RPL_OK);
    e->nv = e->a.mesh.nverts;
    e->nf = e->a.nframes;
    e->n3 = 3 * (size_t)e->nv * e->nf;
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    p.rel_step = 1e-3;
    p.latency = latency;
    p.long_term_lag = 0; /* windows of the latency */
    p.keyframe_interval = keyint;
    e->recon = malloc(sizeof(float) * e->n3);
    e->out = malloc(sizeof(float) * e->n3);
    e->want = malloc(sizeof(uint64_t) * 2 * e->nf);
    e->got = malloc(sizeof(uint64_t) * 2 * e->nf);
    assert_true(e->recon && e->out && e->want && e->got);
    p.reconstruction = e->recon;
    p.state_hashes = e->want;
    rpl_diag dg;
    rpl_diag_clear(&dg);
    assert_int_equal(rpl_encode_anim(&e->a, &p, &e->s, &e->n, NULL, &dg), RPL_OK);
}

static void enc_free(enc *e)
{
    free(e->s);
    free(e->recon);
    free(e->out);
    free(e->want);
    free(e->got);
    rpl_anim_free(&e->a);
}

/* Where the chunks of a stream are: the first chunk's offset (the header's size) and the
 * first FRAM chunks' offsets and payload sizes. */
typedef struct chunks {
    uint64_t first;
    uint32_t nfram;
    uint64_t at[8];
    uint32_t size[8];
} chunks;

static int list_fram(void *ctx, const rpl_container_chunk *c)
{
    chunks *x = ctx;
    if (!x->first)
        x->first = c->offset;
    if (c->id == RPL_TAG_FRAM && x->nfram < 8) {
        x->at[x->nfram] = c->offset;
        x->size[x->nfram++] = c->size;
    }
    return 0;
}

static chunks list_chunks(const uint8_t *s, size_t n)
{
    chunks x;
    memset(&x, 0, sizeof x);
    rpl_stream_header h;
    assert_int_equal(rpl_container_parse(s, n, NULL, &h, list_fram, &x, NULL), 0);
    assert_true(x.nfram >= 3);
    return x;
}

/* The end (after its checksum) of FRAM chunk k. */
static uint64_t fram_end(const chunks *x, uint32_t k)
{
    return x->at[k] + 8 + x->size[k] + 4;
}

/* Pieces of `piece` bytes (0: the rest at once) pushed from in over s[0..n) for as long as
 * d takes them all. RPL_OK, RPL_NEED_INPUT or the error. */
static int push_pieces(rpl_decoder *d, rpl_in_buffer *in, size_t n, size_t piece)
{
    int st = RPL_OK;
    do {
        if (in->pos == in->size && in->size < n)
            in->size = piece && n - in->size > piece ? in->size + piece : n;
        if (in->pos < in->size)
            st = rpl_decoder_push(d, in);
    } while (st >= 0 && in->pos == in->size && in->size < n);
    return st;
}

/* What a decode ended with: the frames handed out, the code that stopped it (RPL_END or an
 * error), its byte and message. */
typedef struct outcome {
    uint32_t frames;
    int code;
    int64_t at;
    char msg[600];
} outcome;

/* Decodes s[0..n) into e->out / e->got as an engine does (before each read, pieces pushed
 * while the decoder takes them), with prepare: push and rpl_decoder_prepare() first until it
 * says RPL_OK (every prepare before that RPL_NEED_INPUT). *prepares: prepare's calls;
 * *late: allocations after prepare (or after the first frame without it). */
static void decode(enc *e, const uint8_t *s, size_t n, size_t piece, int prepare, outcome *r,
                   uint32_t *prepares, uint64_t *late)
{
    rpl_decoder *d = NULL;
    assert_int_equal(rpl_decoder_create(&d, NULL), RPL_OK);
    rpl_in_buffer in = {s, 0, 0};
    memset(r, 0, sizeof *r);
    memset(e->out, 0, sizeof(float) * e->n3);
    memset(e->got, 0, sizeof(uint64_t) * 2 * e->nf);
    rpl_decoder_memory m;
    uint64_t base = 0;
    int st = RPL_OK;
    *prepares = 0;
    if (prepare) {
        for (;;) {
            st = push_pieces(d, &in, n, piece);
            if (st < 0)
                break;
            st = rpl_decoder_prepare(d);
            ++*prepares;
            if (st != RPL_NEED_INPUT || in.size == n)
                break;
        }
        assert_int_equal(rpl_decoder_get_memory(d, &m), RPL_OK);
        base = m.allocations;
    }
    while (st >= 0) {
        st = push_pieces(d, &in, n, piece);
        if (st < 0)
            break;
        rpl_frame_out o = {.xyz = e->out + 3 * (size_t)e->nv * (r->frames < e->nf ? r->frames : 0),
                           .xyz_stride = 12, .xyz_capacity = sizeof(float) * 3 * e->nv};
        st = rpl_decoder_read_frame(d, &o);
        if (st == RPL_OK) {
            assert_true(r->frames < e->nf);
            assert_int_equal(o.frame, r->frames);
            assert_int_equal(rpl_decoder_state_hash(d, &e->got[2 * r->frames],
                                                    &e->got[2 * r->frames + 1]),
                             RPL_OK);
            if (r->frames++ == 0 && !prepare) {
                assert_int_equal(rpl_decoder_get_memory(d, &m), RPL_OK);
                base = m.allocations;
            }
            continue;
        }
        if (st == RPL_END)
            break;
        if (st == RPL_NEED_INPUT) {
            assert_int_equal(in.size, n);
            st = rpl_decoder_finish(d);
            if (st == RPL_OK)
                continue;
        }
    }
    r->code = st;
    r->at = rpl_decoder_error_offset(d);
    snprintf(r->msg, sizeof r->msg, "%s", rpl_decoder_error_message(d));
    assert_int_equal(rpl_decoder_get_memory(d, &m), RPL_OK);
    *late = m.allocations - base;
    rpl_decoder_destroy(&d);
}

/* Prepared decodes of complete streams (the whole stream at once, or 64-byte pieces pushed
 * while the decoder takes them: one prepare then suffices) give the encoder's frames and state hashes bit for
 * bit, as plain decodes do; in a windowed stream prepare decoded the first window whole;
 * nothing is allocated after it in a stream of one block, nor at the block starts of
 * random-access blocks. */
static void test_prepare_same_bits(void **state)
{
    (void)state;
    static const uint32_t cases[][2] = {{4, 0}, {4, 11}, {0, 0}, {0, 11}}; /* latency, keyint */
    for (size_t c = 0; c < sizeof cases / sizeof *cases; c++) {
        enc e;
        enc_make(&e, 12, 9, 30, cases[c][0], cases[c][1]);
        for (size_t piece = 0; piece <= 64; piece += 64) {
            for (int prepare = 0; prepare <= 1; prepare++) {
                outcome r;
                uint32_t prepares = 0;
                uint64_t late = 0;
                decode(&e, e.s, e.n, piece, prepare, &r, &prepares, &late);
                assert_int_equal(r.code, RPL_END);
                assert_int_equal(r.frames, e.nf);
                assert_memory_equal(e.out, e.recon, sizeof(float) * e.n3);
                assert_memory_equal(e.got, e.want, sizeof(uint64_t) * 2 * e.nf);
                assert_int_equal(late, 0);
                /* the pushes take every byte up to the first window's chunk */
                if (prepare)
                    assert_int_equal(prepares, 1);
            }
        }
        print_message("# prepare, latency %u, keyint %u: %zu bytes\n", cases[c][0], cases[c][1],
                      e.n);
        enc_free(&e);
    }
}

/* A stream pushed one byte at a time: prepare says RPL_NEED_INPUT until the chunk of the
 * first block's first window has been pushed (no frame waits before the I-frame's chunk
 * ends), RPL_OK from that byte on, having decoded that window (rpl_decoder_windows_prepared());
 * without windows RPL_OK from the end of the I-frame's chunk. Before any input, and with d
 * NULL, the documented codes. */
static void test_prepare_partial(void **state)
{
    (void)state;
    assert_int_equal(rpl_decoder_prepare(NULL), RPL_ERR_INVALID_ARG);
    for (uint32_t latency = 0; latency <= 4; latency += 4) {
        enc e;
        enc_make(&e, 10, 8, 20, latency, 0);
        const chunks x = list_chunks(e.s, e.n);
        const uint64_t iend = fram_end(&x, 0), wend = fram_end(&x, 1);
        const uint64_t ready = latency ? wend : iend;
        rpl_decoder *d = NULL;
        assert_int_equal(rpl_decoder_create(&d, NULL), RPL_OK);
        assert_int_equal(rpl_decoder_prepare(d), RPL_NEED_INPUT);
        rpl_in_buffer in = {e.s, 0, 0};
        while (in.size < ready) {
            in.size++;
            assert_true(rpl_decoder_push(d, &in) >= 0);
            assert_int_equal(in.pos, in.size); /* everything taken, up to there */
            assert_int_equal(rpl_decoder_prepare(d), in.size < ready ? RPL_NEED_INPUT : RPL_OK);
        }
        assert_int_equal(rpl_decoder_windows_prepared(d), latency ? 1 : 0);
        assert_int_equal(rpl_decoder_prepare(d), RPL_OK); /* again: nothing more to do */
        assert_int_equal(rpl_decoder_windows_prepared(d), latency ? 1 : 0);
        /* the rest of the stream: the encoder's frames */
        uint32_t f = 0;
        for (;;) {
            rpl_frame_out o = {.xyz = e.out + 3 * (size_t)e.nv * (f < e.nf ? f : 0),
                               .xyz_stride = 12, .xyz_capacity = sizeof(float) * 3 * e.nv};
            const int st = rpl_decoder_read_frame(d, &o);
            if (st == RPL_OK) {
                f++;
                continue;
            }
            if (st == RPL_END)
                break;
            assert_int_equal(st, RPL_NEED_INPUT);
            if (in.pos == e.n) {
                assert_int_equal(rpl_decoder_finish(d), RPL_OK);
                continue;
            }
            in.size = e.n;
            assert_true(rpl_decoder_push(d, &in) >= 0);
        }
        assert_int_equal(f, e.nf);
        assert_memory_equal(e.out, e.recon, sizeof(float) * e.n3);
        assert_int_equal(rpl_decoder_prepare(d), RPL_OK); /* the stream read */
        rpl_decoder_destroy(&d);
        enc_free(&e);
    }
}

/* Recomputes the checksum of the chunk holding byte `at` (s after its header of hs bytes). */
static void repair(uint8_t *s, size_t n, size_t hs, size_t at)
{
    for (size_t p = hs; p + 12 <= n;) {
        const uint32_t len = rpl_load_le32(s + p + 4);
        if (at < p + 8 + (size_t)len) {
            rpl_store_le32(s + p + 8 + len, rpl_crc32c(0, s + p, 8 + (size_t)len));
            return;
        }
        p += 12 + (size_t)len;
    }
    fail_msg("byte %zu is in no chunk", at);
}

/* Broken streams decoded with and without prepare end the same: the same frames handed out,
 * then the same code, byte and message: cut inside the I-frame, inside the first window
 * (prepare then says RPL_NEED_INPUT with every byte pushed), in the second; a byte of the
 * I-frame, of the first window and of the second flipped (checksums repaired, so that the
 * range decoder meets them). */
static void test_prepare_errors(void **state)
{
    (void)state;
    enc e;
    enc_make(&e, 10, 8, 20, 4, 0);
    const chunks x = list_chunks(e.s, e.n);
    uint8_t *b = malloc(e.n);
    assert_non_null(b);
    int cut_errors = 0, flip_errors = 0;
    for (uint32_t k = 0; k < 3; k++) {
        for (int flip = 0; flip <= 1; flip++) {
            memcpy(b, e.s, e.n);
            size_t n = e.n;
            if (flip) { /* a payload byte two thirds in (past a window's length byte) */
                const size_t at = (size_t)(x.at[k] + 8 + 2 * (uint64_t)x.size[k] / 3);
                b[at] ^= 0x5a;
                repair(b, n, (size_t)x.first, at);
            } else { /* cut in the middle of the chunk */
                n = (size_t)(x.at[k] + fram_end(&x, k)) / 2;
            }
            outcome plain, prep;
            uint32_t prepares = 0;
            uint64_t late = 0;
            decode(&e, b, n, 64, 0, &plain, &prepares, &late);
            decode(&e, b, n, 64, 1, &prep, &prepares, &late);
            assert_int_equal(prep.frames, plain.frames);
            assert_int_equal(prep.code, plain.code);
            assert_int_equal(prep.at, plain.at);
            assert_string_equal(prep.msg, plain.msg);
            if (plain.code < 0)
                *(flip ? &flip_errors : &cut_errors) += 1;
            print_message("# %s FRAM %u: %u frames, %d at byte %lld: %s\n",
                          flip ? "flip in" : "cut in", k, plain.frames, plain.code,
                          (long long)plain.at, plain.msg);
        }
    }
    assert_int_equal(cut_errors, 3);  /* a cut stream is always an error (truncated) */
    assert_true(flip_errors >= 1);    /* a flip may decode to other values without one */
    free(b);
    enc_free(&e);
}

/* Prepare after a seek (to the middle of a block and to a block's start) and after a reset:
 * the frames handed out from there on are the encoder's. */
static void test_prepare_seek_reset(void **state)
{
    (void)state;
    enc e;
    enc_make(&e, 10, 8, 30, 4, 10);
    rpl_decoder *d = NULL;
    assert_int_equal(rpl_decoder_create(&d, NULL), RPL_OK);
    static const uint32_t targets[] = {17, 20, 3};
    for (int round = 0; round < 2; round++) {
        rpl_in_buffer in = {e.s, e.n, 0};
        assert_int_equal(rpl_decoder_push(d, &in), RPL_OK); /* the first frame waits */
        assert_int_equal(rpl_decoder_prepare(d), RPL_OK);
        for (size_t t = 0; t < sizeof targets / sizeof *targets; t++) {
            uint64_t off = 0;
            assert_int_equal(rpl_decoder_seek(d, targets[t], &off), RPL_OK);
            assert_int_equal(rpl_decoder_prepare(d), RPL_NEED_INPUT); /* nothing pushed */
            rpl_in_buffer sin = {e.s, e.n, (size_t)off};
            assert_int_equal(rpl_decoder_push(d, &sin), RPL_OK);
            const uint32_t before = rpl_decoder_windows_prepared(d);
            assert_int_equal(rpl_decoder_prepare(d), RPL_OK);
            for (uint32_t f = targets[t]; f < targets[t] + 6; f++) {
                float *dst = e.out + 3 * (size_t)e.nv * f;
                rpl_frame_out o = {.xyz = dst, .xyz_stride = 12,
                                   .xyz_capacity = sizeof(float) * 3 * e.nv};
                int st;
                while ((st = rpl_decoder_read_frame(d, &o)) == RPL_NEED_INPUT)
                    assert_true(rpl_decoder_push(d, &sin) >= 0);
                assert_int_equal(st, RPL_OK);
                assert_int_equal(o.frame, f);
                assert_memory_equal(dst, e.recon + 3 * (size_t)e.nv * f,
                                    sizeof(float) * 3 * e.nv);
                if (f == targets[t])
                    assert_true(rpl_decoder_windows_prepared(d) <= before + 1);
            }
        }
        assert_int_equal(rpl_decoder_reset(d), RPL_OK);
        assert_int_equal(rpl_decoder_prepare(d), RPL_NEED_INPUT);
        assert_int_equal(rpl_decoder_windows_prepared(d), 0);
    }
    rpl_decoder_destroy(&d);
    enc_free(&e);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_prepare_same_bits),
        cmocka_unit_test(test_prepare_partial),
        cmocka_unit_test(test_prepare_errors),
        cmocka_unit_test(test_prepare_seek_reset),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
