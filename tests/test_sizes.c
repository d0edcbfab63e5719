/* The size announcement (format 1.2, src/common/sizes.h) and the memory estimate it gives
 * (rpl_decoder_memory_estimate()):
 * - on synthetic streams (static and adaptive hierarchies, keyframe intervals, latency 0
 *   and 32, decoded at every level of detail) the peak the decoder's allocator held is
 *   within the estimate, and the estimate within 1.5x of the peak of a full decode; with
 *   max_memory at the estimate the stream decodes, with seeks too;
 * - an announcement made smaller than the stream's (any count of any level) is refused
 *   with RPL_ERR_FORMAT, a message naming the level, the count and its header byte, and
 *   never more held than the estimate (the decoder's cap); made larger, the stream decodes to the same frames
 *   within the (larger) estimate; inconsistent with the header's counts, refused at the
 *   header (and the estimate is 0).
 * A stream is decoded through a counting allocator (every byte the decoder holds). */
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
#include "common/sizes.h"
#include "synth.h"

/* ---- a counting allocator: the most held at once --------------------------------------- */

typedef struct counter {
    uint64_t live, peak;
} counter;

static void *count_alloc(void *user, size_t size, size_t align)
{
    counter *c = user;
    void *p = align <= 16 ? malloc(size) : aligned_alloc(align, (size + align - 1) / align * align);
    if (!p)
        return NULL;
    c->live += size;
    if (c->live > c->peak)
        c->peak = c->live;
    return p;
}

static void count_free(void *user, void *p, size_t size)
{
    counter *c = user;
    c->live -= size;
    free(p);
}

/* What a decode did. */
typedef struct decoded {
    int status;
    uint32_t frames;
    uint64_t peak;     /* rpl_decoder_get_memory()'s */
    uint64_t estimate; /* rpl_decoder_get_memory()'s */
    uint64_t bound;    /* rpl_decoder_get_memory()'s */
    uint64_t crc;      /* of the frames */
    int64_t offset;
    char msg[512];
} decoded;

/* Decodes s[0..n) whole with max_memory (0: the default) at level of detail `level`. */
static void decode(const uint8_t *s, size_t n, uint32_t nv, uint64_t max_memory,
                   uint32_t level, decoded *o)
{
    memset(o, 0, sizeof *o);
    counter c = {0, 0};
    rpl_decoder_params p;
    rpl_decoder_default_params(&p);
    p.allocator = (rpl_allocator){count_alloc, count_free, &c};
    if (max_memory)
        p.max_memory = max_memory;
    rpl_decoder *d = NULL;
    assert_int_equal(rpl_decoder_create(&d, &p), RPL_OK);
    assert_int_equal(rpl_decoder_set_level(d, level), RPL_OK);
    float *xyz = malloc(12 * (size_t)nv);
    assert_non_null(xyz);
    rpl_in_buffer in = {s, n, 0};
    int st;
    for (;;) {
        st = rpl_decoder_decode_frame(d, xyz, 12, 12 * (size_t)nv);
        if (st == RPL_OK) {
            o->frames++;
            o->crc = rpl_crc32c((uint32_t)o->crc, xyz, 12 * (size_t)nv);
            continue;
        }
        if (st != RPL_NEED_INPUT)
            break;
        if (in.pos == in.size) {
            st = rpl_decoder_finish(d);
            if (st == RPL_OK)
                continue;
            break;
        }
        if ((st = rpl_decoder_push(d, &in)) < 0)
            break;
    }
    o->status = st;
    rpl_decoder_memory m;
    assert_int_equal(rpl_decoder_get_memory(d, &m), RPL_OK);
    o->peak = m.peak;
    o->estimate = m.estimate;
    o->bound = m.bound;
    assert_int_equal(m.peak, c.peak); /* the decoder's count is what it held */
    o->offset = rpl_decoder_error_offset(d);
    snprintf(o->msg, sizeof o->msg, "%s", rpl_decoder_error_message(d));
    rpl_decoder_destroy(&d);
    assert_int_equal(c.live, 0);
    free(xyz);
}

/* Decodes s[0..n) with seeks, max_memory at est: frames 0 and 1, then from the middle to
 * the end, then back to frame 0 (the first block again) and its next frame. Returns the
 * peak. */
static uint64_t decode_seeking(const uint8_t *s, size_t n, uint32_t nv, uint32_t nf,
                               uint64_t est)
{
    counter c = {0, 0};
    rpl_decoder_params p;
    rpl_decoder_default_params(&p);
    p.allocator = (rpl_allocator){count_alloc, count_free, &c};
    p.max_memory = est;
    rpl_decoder *d = NULL;
    assert_int_equal(rpl_decoder_create(&d, &p), RPL_OK);
    float *xyz = malloc(12 * (size_t)nv);
    assert_non_null(xyz);
    rpl_in_buffer in = {s, n, 0};
    const uint32_t plan[3][2] = {{0, 2}, {nf / 2, nf - nf / 2}, {0, 2}};
    for (int step = 0; step < 3; step++) {
        if (step) {
            uint64_t off = 0;
            assert_int_equal(rpl_decoder_seek(d, plan[step][0], &off), RPL_OK);
            in.pos = (size_t)off;
        }
        for (uint32_t got = 0; got < plan[step][1];) {
            int st = rpl_decoder_decode_frame(d, xyz, 12, 12 * (size_t)nv);
            if (st == RPL_OK) {
                got++;
                continue;
            }
            if (st == RPL_NEED_INPUT && in.pos == in.size)
                st = rpl_decoder_finish(d);
            else if (st == RPL_NEED_INPUT)
                st = rpl_decoder_push(d, &in);
            if (st < 0)
                fail_msg("seeking decode, step %d: %s", step, rpl_decoder_error_message(d));
        }
    }
    rpl_decoder_memory m;
    assert_int_equal(rpl_decoder_get_memory(d, &m), RPL_OK);
    rpl_decoder_destroy(&d);
    free(xyz);
    assert_int_equal(c.live, 0);
    return m.peak;
}

/* ---- streams -------------------------------------------------------------------------- */

typedef struct stream {
    rpl_anim a;
    uint8_t *s;
    size_t n;
} stream;

enum { GRID, MORPH };

/* kind GRID: a 24 x 20 grid (static hierarchy), MORPH: a 12 x 16 morphing sphere with the
 * adaptive hierarchy (own hierarchies and transitions); 12 frames. trials: the adaptive
 * coder's block trials (pyramids the stream does not keep: the announcement is larger). */
static void make(stream *x, int kind, uint32_t keyint, uint32_t latency, int trials)
{
    memset(x, 0, sizeof *x);
    assert_int_equal(kind == GRID ? synth_grid(&x->a, 24, 20, 12) : synth_morph(&x->a, 12, 16, 12),
                     RPL_OK);
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    p.rel_step = 2e-3;
    p.keyframe_interval = keyint;
    p.latency = latency;
    if (kind == MORPH) {
        p.hierarchy = RPL_HIERARCHY_ADAPTIVE;
        p.block_threshold = 0.001;
        p.min_block = 2;
        p.adapt_first_level = 0;
        p.block_trial = (uint8_t)trials;
    }
    rpl_diag dg;
    rpl_diag_clear(&dg);
    if (rpl_encode_anim(&x->a, &p, &x->s, &x->n, NULL, &dg) != RPL_OK)
        fail_msg("encode: %s", dg.message);
    assert_int_equal(x->s[9], 2); /* format 1.2 */
}

static void unmake(stream *x)
{
    free(x->s);
    rpl_anim_free(&x->a);
}

/* Where the announcement is: its first byte, and the header's size. */
static uint32_t sizes_at(const uint8_t *s)
{
    return RPL_HEADER_SIZES_AT((uint32_t)(s[72] | s[73] << 8));
}

static uint32_t header_size(const uint8_t *s)
{
    return (uint32_t)(s[10] | s[11] << 8);
}

static void fix_crc(uint8_t *s)
{
    const uint32_t hs = header_size(s);
    rpl_store_le32(s + hs - 4, rpl_crc32c(0, s, hs - 4));
}

/* ---- the estimate against the peak ------------------------------------------------------ */

static void test_estimate_within_1_5(void **state)
{
    (void)state;
    static const struct {
        int kind;
        uint32_t keyint, latency;
        const char *what;
    } cases[] = {
        {GRID, 0, 0, "grid, one block, latency 0"},
        {GRID, 0, 32, "grid, one block, latency 32"},
        {GRID, 3, 0, "grid, keyframes every 3, latency 0"},
        {GRID, 4, 32, "grid, keyframes every 4, latency 32"},
        {MORPH, 0, 0, "morph, adaptive, latency 0"},
        {MORPH, 6, 32, "morph, adaptive, keyframes every 6, latency 32"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        stream x;
        make(&x, cases[i].kind, cases[i].keyint, cases[i].latency, 0);
        const uint32_t nv = x.a.mesh.nverts, L = rpl_load_le32(x.s + sizes_at(x.s));
        const uint64_t est = rpl_decoder_memory_estimate(NULL, x.s, x.n);
        /* from the header alone (HIER's form not known: the worse of both) it is larger */
        assert_true(rpl_decoder_memory_estimate(NULL, x.s, header_size(x.s)) >= est);
        uint64_t full = 0;
        for (uint32_t level = 0; level < L; level++) {
            decoded o;
            decode(x.s, x.n, nv, 0, level, &o);
            if (o.status != RPL_END || o.frames != x.a.nframes)
                fail_msg("%s, level %u: status %d after %u frames: %s", cases[i].what, level,
                         o.status, o.frames, o.msg);
            assert_int_equal(o.estimate, est);
            print_message("# %s, level %u: peak %llu, bound %llu, estimate %llu (%.3fx)\n",
                          cases[i].what, level, (unsigned long long)o.peak,
                          (unsigned long long)o.bound, (unsigned long long)est,
                          (double)est / (double)o.peak);
            if (o.peak > est)
                fail_msg("%s, level %u: peak %llu above the estimate %llu", cases[i].what,
                         level, (unsigned long long)o.peak, (unsigned long long)est);
            if (level == 0)
                full = o.peak;
        }
        if ((double)est > 1.5 * (double)full)
            fail_msg("%s: the estimate %llu is more than 1.5x the peak %llu", cases[i].what,
                     (unsigned long long)est, (unsigned long long)full);
        /* an engine's budget: max_memory at the estimate decodes, seeks included (a seek
         * back to the first block rebuilds its I-frame pyramid) */
        decoded o;
        decode(x.s, x.n, nv, est, 0, &o);
        assert_int_equal(o.status, RPL_END);
        assert_true(decode_seeking(x.s, x.n, nv, x.a.nframes, est) <= est);
        unmake(&x);
    }
}

/* ---- announcements that lie ------------------------------------------------------------- */

/* Announcement field f of level k of s (a copy, CRC fixed) set to v: decodes to ref's frames
 * within its own estimate, or is refused with RPL_ERR_FORMAT (want_error: must be). */
static void mutant(const stream *x, uint32_t k, uint32_t f, uint32_t v, int want_error,
                   const decoded *ref)
{
    uint8_t *t = malloc(x->n);
    assert_non_null(t);
    memcpy(t, x->s, x->n);
    const uint32_t at = sizes_at(t) + 4 + 4 * (RPL_SIZES_FIELDS * k + f);
    rpl_store_le32(t + at, v);
    fix_crc(t);
    const uint64_t est = rpl_decoder_memory_estimate(NULL, t, x->n);
    assert_true(est > 0);
    decoded o;
    /* an engine's budget: max_memory at the estimate (a stream that lies is refused
     * either when its pyramid is checked or when it would take more) */
    decode(t, x->n, x->a.mesh.nverts, est, 0, &o);
    assert_true(o.peak <= est);
    if (o.status == RPL_END) {
        if (want_error)
            fail_msg("level %u's %s at %u (byte %u): decoded", k, rpl_sizes_field_name(f), v,
                     at);
        assert_int_equal(o.frames, ref->frames);
        assert_int_equal(o.crc, ref->crc);
        assert_true(o.peak <= est);
        assert_int_equal(o.estimate, est);
    } else {
        if (o.status != RPL_ERR_FORMAT && o.status != RPL_ERR_LIMIT)
            fail_msg("level %u's %s at %u: status %d (%s)", k, rpl_sizes_field_name(f), v,
                     o.status, o.msg);
        if (o.status == RPL_ERR_FORMAT) {
            char want[96];
            snprintf(want, sizeof want, "level %u has ", k);
            if (!strstr(o.msg, want) || !strstr(o.msg, rpl_sizes_field_name(f)) ||
                !strstr(o.msg, "the header announces"))
                fail_msg("level %u's %s at %u: %s", k, rpl_sizes_field_name(f), v, o.msg);
            snprintf(want, sizeof want, "(byte %u)", at);
            if (!strstr(o.msg, want))
                fail_msg("level %u's %s: %s does not name byte %u", k, rpl_sizes_field_name(f),
                         o.msg, at);
            assert_true(o.offset >= header_size(t)); /* at the chunk that built it */
        }
    }
    free(t);
}

static void test_announcement_mutants(void **state)
{
    (void)state;
    for (int kind = GRID; kind <= MORPH; kind++) {
        stream x;
        make(&x, kind, kind == GRID ? 4 : 6, 32, 0);
        decoded ref;
        decode(x.s, x.n, x.a.mesh.nverts, 0, 0, &ref);
        assert_int_equal(ref.status, RPL_END);
        rpl_sizes z;
        uint32_t bad;
        const uint32_t za = sizes_at(x.s);
        assert_int_equal(rpl_sizes_read(&z, x.s + za, header_size(x.s) - 4 - za,
                                        rpl_load_le32(x.s + 20), rpl_load_le32(x.s + 24), &bad),
                         RPL_OK);
        int refused = 0, tried = 0;
        for (uint32_t k = 0; k < z.nlevels; k++)
            for (uint32_t f = 1; f < RPL_SIZES_FIELDS; f++) {
                const uint32_t v = rpl_load_le32(x.s + za + 4 + 4 * (RPL_SIZES_FIELDS * k + f));
                /* too small: every count is the largest some pyramid of the decode has
                 * (no block trials: the encoder built the decoder's pyramids only) */
                if (v) {
                    mutant(&x, k, f, v - 1, 1, &ref);
                    refused++;
                }
                /* too large: a larger (still correct) estimate (triangles: at most the
                 * stream's) */
                const uint32_t big = f == 1 ? x.a.mesh.ntris : 2 * v + 7;
                if (big != v && (k + 1 < z.nlevels || f < 4)) {
                    mutant(&x, k, f, big, 0, &ref);
                    tried++;
                }
            }
        assert_true(refused > 10 && tried > 10);
        /* inconsistent with the header's counts: refused at the header, no estimate */
        uint8_t *t = malloc(x.n);
        assert_non_null(t);
        const struct {
            uint32_t k, f, v;
            const char *what;
        } bad_ones[] = {
            {0, 0, x.a.mesh.nverts + 1, "level 0 without the stream's vertices"},
            {1, 0, x.a.mesh.nverts + 1, "a level with more vertices than the one below"},
            {1, 0, 0, "a level without vertices"},
            {1, 1, x.a.mesh.ntris + 1, "a level with more triangles than the stream"},
            {z.nlevels - 1, 4, 1, "odd vertices on the coarsest level"},
        };
        for (size_t i = 0; i < sizeof bad_ones / sizeof *bad_ones; i++) {
            memcpy(t, x.s, x.n);
            const uint32_t at = za + 4 + 4 * (RPL_SIZES_FIELDS * bad_ones[i].k + bad_ones[i].f);
            rpl_store_le32(t + at, bad_ones[i].v);
            fix_crc(t);
            assert_int_equal(rpl_decoder_memory_estimate(NULL, t, x.n), 0);
            decoded o;
            decode(t, x.n, x.a.mesh.nverts, 0, 0, &o);
            if (o.status != RPL_ERR_FORMAT || o.offset != at ||
                !strstr(o.msg, "the size announcement"))
                fail_msg("%s: status %d at byte %lld (want %u): %s", bad_ones[i].what, o.status,
                         (long long)o.offset, at, o.msg);
        }
        /* every count at its largest: refused for memory at the header, nothing crashes */
        memcpy(t, x.s, x.n);
        for (uint32_t k = 0; k < z.nlevels; k++)
            for (uint32_t f = 1; f < (k + 1 < z.nlevels ? RPL_SIZES_FIELDS : 4); f++)
                rpl_store_le32(t + za + 4 + 4 * (RPL_SIZES_FIELDS * k + f),
                               f == 1 ? x.a.mesh.ntris : UINT32_MAX);
        fix_crc(t);
        const uint64_t huge = rpl_decoder_memory_estimate(NULL, t, x.n);
        assert_true(huge > ((uint64_t)1 << 32));
        decoded o;
        decode(t, x.n, x.a.mesh.nverts, 0, 0, &o);
        assert_int_equal(o.status, RPL_ERR_LIMIT);
        assert_int_equal(o.offset, za);
        assert_non_null(strstr(o.msg, "the announced sizes of"));
        free(t);
        unmake(&x);
    }
}

/* A large lie (every level's edges, rings, rows and sweeps at 1) on an 80 x 80 grid at
 * latency 0: refused (the first pyramid's counts, or the cap the lie sets when an
 * allocation would pass it first), and nothing past the lying estimate is held. */
static void test_cap(void **state)
{
    (void)state;
    stream x;
    memset(&x, 0, sizeof x);
    assert_int_equal(synth_grid(&x.a, 80, 80, 4), RPL_OK);
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    p.rel_step = 2e-3;
    p.latency = 0;
    assert_int_equal(rpl_encode_anim(&x.a, &p, &x.s, &x.n, NULL, NULL), RPL_OK);
    uint8_t *t = malloc(x.n);
    assert_non_null(t);
    memcpy(t, x.s, x.n);
    const uint32_t za = sizes_at(t), L = rpl_load_le32(t + za);
    for (uint32_t k = 0; k < L; k++)
        for (uint32_t f = 2; f < (k + 1 < L ? RPL_SIZES_FIELDS : 4); f++)
            rpl_store_le32(t + za + 4 + 4 * (RPL_SIZES_FIELDS * k + f), 1);
    fix_crc(t);
    const uint64_t est = rpl_decoder_memory_estimate(NULL, t, x.n);
    decoded o;
    decode(t, x.n, x.a.mesh.nverts, 0, 0, &o);
    print_message("# a large lie: %s (estimate %llu, peak %llu)\n", o.msg,
                  (unsigned long long)est, (unsigned long long)o.peak);
    assert_int_equal(o.status, RPL_ERR_FORMAT);
    assert_true(o.peak <= est);
    assert_true(strstr(o.msg, "the stream's size announcement allows") ||
                strstr(o.msg, "the header announces at most 1"));
    free(t);
    unmake(&x);
}

/* Block trials build pyramids the stream does not keep: the announcement covers them too (a
 * larger, still correct estimate). */
static void test_trials(void **state)
{
    (void)state;
    stream x;
    make(&x, MORPH, 6, 0, 1);
    decoded o;
    decode(x.s, x.n, x.a.mesh.nverts, 0, 0, &o);
    assert_int_equal(o.status, RPL_END);
    assert_true(o.peak <= o.estimate);
    print_message("# morph with block trials: peak %llu, estimate %llu (%.3fx)\n",
                  (unsigned long long)o.peak, (unsigned long long)o.estimate,
                  (double)o.estimate / (double)o.peak);
    unmake(&x);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_estimate_within_1_5),
        cmocka_unit_test(test_announcement_mutants),
        cmocka_unit_test(test_cap),
        cmocka_unit_test(test_trials),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
