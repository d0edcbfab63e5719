/* Memory discipline of the codec, proved with a counting allocator: this program replaces
 * malloc, calloc, realloc and free (the executable's definitions win over the C library's for
 * every caller, zstd included) with wrappers that count calls and live bytes and can make the
 * N-th allocation fail.
 * - The decoder allocates nothing while it decodes a P-frame, nor at a block start on the
 *   stream's hierarchy (codec v3: the later blocks decode in the first I-frame's weights);
 *   only the stream's head and first I-frame allocate, and the live heap is the same after
 *   every frame from then on.
 * - Failing each allocation in turn, the decoder and the encoder return RPL_ERR_NOMEM (or
 *   succeed, where an allocation has a fallback: a shrinking realloc keeps its block), never
 *   crash, and leave no byte allocated behind.
 * Under AddressSanitizer the interposition is not possible (ASan owns malloc): the cases
 * skip. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <malloc.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/decoder.h>
#include <ripple/encoder.h>
#include <ripple/io.h>

#include "common/codec.h"
#include "synth.h"

#if defined(__SANITIZE_ADDRESS__)
#define NO_INTERPOSE 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer)
#define NO_INTERPOSE 1
#endif
#endif

#ifndef NO_INTERPOSE
static uint64_t n_alloc;     /* allocations since the counter was last cleared */
static int64_t live;         /* bytes allocated and not freed */
static int64_t peak;         /* the most live bytes since count_start() */
static uint64_t fail_at;     /* 0: never; else the fail_at-th allocation (from 1) fails */
static int counting;

extern void *__libc_malloc(size_t);
extern void *__libc_calloc(size_t, size_t);
extern void *__libc_realloc(void *, size_t);
extern void __libc_free(void *);

static int should_fail(void)
{
    if (!counting)
        return 0;
    n_alloc++;
    return fail_at && n_alloc == fail_at;
}

void *malloc(size_t n)
{
    if (should_fail())
        return NULL;
    void *p = __libc_malloc(n);
    if (p && counting)
        live += (int64_t)malloc_usable_size(p);
    if (live > peak)
        peak = live;
    return p;
}

void *calloc(size_t a, size_t b)
{
    if (should_fail())
        return NULL;
    void *p = __libc_calloc(a, b);
    if (p && counting)
        live += (int64_t)malloc_usable_size(p);
    if (live > peak)
        peak = live;
    return p;
}

void *realloc(void *q, size_t n)
{
    if (should_fail())
        return NULL;
    int64_t old = q && counting ? (int64_t)malloc_usable_size(q) : 0;
    void *p = __libc_realloc(q, n);
    if (p && counting)
        live += (int64_t)malloc_usable_size(p) - old;
    if (live > peak)
        peak = live;
    return p;
}

void free(void *p)
{
    if (p && counting)
        live -= (int64_t)malloc_usable_size(p);
    __libc_free(p);
}
#endif

#ifndef NO_INTERPOSE
/* Every allocation made while counting is freed while counting: the tests switch counting on
 * before the first and off after the last. */
static void count_start(uint64_t fail)
{
    n_alloc = 0;
    live = 0;
    peak = 0;
    fail_at = fail;
    counting = 1;
}

static void count_stop(void)
{
    counting = 0;
    fail_at = 0;
}

typedef struct {
    rpl_anim a;
    uint8_t *s;
    size_t n;
} fixture;

/* keyint: blocks of that many frames; adaptive: a morph coded with the adaptive hierarchy
 * (seamless blocks with transitions, random-access blocks with their own hierarchy) */
static void make(fixture *fx, uint32_t keyint, int adaptive)
{
    memset(fx, 0, sizeof *fx);
    assert_int_equal(adaptive ? synth_morph(&fx->a, 10, 14, 12) : synth_grid(&fx->a, 20, 16, 12),
                     RPL_OK);
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    p.keyframe_interval = keyint;
    if (adaptive) {
        p.hierarchy = RPL_HIERARCHY_ADAPTIVE;
        p.block_trial = 0; /* every proposed block: transitions to decode */
        p.block_threshold = 0.001;
        p.min_block = 2;
        p.adapt_first_level = 0; /* a small hierarchy: adapt every level */
        p.block_start = adaptive == 2 ? RPL_BLOCK_START_SEAMLESS_LAST : RPL_BLOCK_START_SEAMLESS;
    }
    assert_int_equal(rpl_encode_anim(&fx->a, &p, &fx->s, &fx->n, NULL, NULL), RPL_OK);
}

static void unmake(fixture *fx)
{
    free(fx->s);
    rpl_anim_free(&fx->a);
}

/* Decodes the whole stream; per frame: allocations made while decoding it (push until it is
 * ready + read) and the live bytes after it. Returns the final status. */
static int decode_all(const fixture *fx, float *xyz, uint64_t *allocs, int64_t *after,
                      uint32_t *nframes)
{
    rpl_decoder *d = NULL;
    int st = rpl_decoder_create(&d, NULL);
    if (st < 0)
        return st;
    rpl_in_buffer in = {fx->s, fx->n, 0};
    uint32_t f = 0;
    uint64_t mark = n_alloc;
    for (;;) {
        st = rpl_decoder_decode_frame(d, xyz, 12, 12 * (size_t)fx->a.mesh.nverts);
        if (st == RPL_OK) {
            if (allocs)
                allocs[f] = n_alloc - mark;
            if (after)
                after[f] = live;
            mark = n_alloc;
            f++;
            continue;
        }
        if (st != RPL_NEED_INPUT)
            break;
        if (in.pos == in.size) {
            st = rpl_decoder_finish(d);
            if (st == RPL_OK)
                st = rpl_decoder_decode_frame(d, xyz, 12, 12 * (size_t)fx->a.mesh.nverts);
            break;
        }
        st = rpl_decoder_push(d, &in);
        if (st < 0)
            break;
    }
    rpl_decoder_destroy(&d);
    *nframes = f;
    return st;
}

#endif

static void test_no_allocation_per_frame(void **state)
{
    (void)state;
#ifdef NO_INTERPOSE
    skip();
#else
    fixture fx;
    make(&fx, 4, 0); /* blocks of frames 0-3, 4-7, 8-11 */
    float *xyz = malloc(12 * (size_t)fx.a.mesh.nverts);
    uint64_t allocs[12];
    int64_t after[12];
    uint32_t nf = 0;
    count_start(0);
    int st = decode_all(&fx, xyz, allocs, after, &nf);
    int64_t left = live, top = peak;
    count_stop();
    assert_int_equal(st, RPL_END);
    assert_int_equal(nf, 12);
    for (uint32_t f = 0; f < 12; f++) {
        if (f)
            assert_int_equal(allocs[f], 0); /* a P-frame or a block start: nothing */
        else
            assert_true(allocs[f] > 0);    /* the first I-frame: the stream's structures */
    }
    /* the live heap does not move from block to block (codec v3: the later blocks decode in
     * the first I-frame's weights, so a block start builds nothing) */
    for (uint32_t f = 2; f < 12; f++)
        assert_true(after[f] == after[1]);
    /* the estimate a caller can check before decoding bounds the peak */
    assert_true((uint64_t)top <= rpl_decoder_memory_estimate(NULL, fx.a.mesh.nverts,
                                                             fx.a.mesh.ntris));
    /* and a cap below it refuses the stream at its header, before allocating for it */
    {
        rpl_decoder_params dp;
        rpl_decoder_default_params(&dp);
        /* the header check counts the stream's own long-term history (none here), the
         * public estimate the longest (64 frames, 12 bytes per vertex each) */
        dp.max_memory = rpl_decoder_memory_estimate(&dp, fx.a.mesh.nverts, fx.a.mesh.ntris) -
                        (uint64_t)12 * 64 * fx.a.mesh.nverts - 1;
        rpl_decoder *d = NULL;
        assert_int_equal(rpl_decoder_create(&d, &dp), RPL_OK);
        rpl_in_buffer in = {fx.s, fx.n, 0};
        assert_int_equal(rpl_decoder_push(d, &in), RPL_ERR_LIMIT);
        assert_int_equal(rpl_decoder_error_offset(d), 20);
        rpl_decoder_destroy(&d);
        dp.max_memory += 1;
        assert_int_equal(rpl_decoder_create(&d, &dp), RPL_OK);
        in.pos = 0;
        assert_int_equal(rpl_decoder_push(d, &in), RPL_OK);
        rpl_decoder_destroy(&d);
    }
    /* for docs/results.md: the decoder's heap per vertex (container buffers apart) */
    printf("# decoder heap after frame 1: %lld bytes, %u vertices\n", (long long)after[1],
           fx.a.mesh.nverts);
    assert_int_equal(left, 0); /* destroy freed everything */
    free(xyz);
    unmake(&fx);
#endif
}

static void test_decoder_allocation_failures(void **state)
{
    (void)state;
#ifdef NO_INTERPOSE
    skip();
#else
    fixture fx;
    make(&fx, 5, 0);
    float *xyz = malloc(12 * (size_t)fx.a.mesh.nverts);
    uint32_t nf = 0;
    count_start(0);
    assert_int_equal(decode_all(&fx, xyz, NULL, NULL, &nf), RPL_END);
    const uint64_t total = n_alloc;
    count_stop();
    assert_true(total > 10);
    for (uint64_t k = 1; k <= total; k++) {
        count_start(k);
        int st = decode_all(&fx, xyz, NULL, NULL, &nf);
        int64_t left = live;
        count_stop();
        /* RPL_END: that allocation had a fallback (a shrinking realloc keeps its block) */
        if (st != RPL_ERR_NOMEM && !(st == RPL_END && nf == 12))
            fail_msg("allocation %llu of %llu failed: status %d, not RPL_ERR_NOMEM",
                     (unsigned long long)k, (unsigned long long)total, st);
        if (left != 0)
            fail_msg("allocation %llu failed: %lld bytes left allocated", (unsigned long long)k,
                     (long long)left);
    }
    free(xyz);
    unmake(&fx);
#endif
}

#ifndef NO_INTERPOSE /* the fixture's; its one user is interposing too */
/* The first frames of the blocks of stream s (from its INDX chunk): flags[f] = 1. */
static void block_starts(const fixture *fx, uint8_t *flags)
{
    const uint8_t *p = fx->s;
    size_t i = 0;
    while (i + 12 < fx->n && memcmp(p + i, "INDX", 4))
        i++;
    assert_true(i + 12 < fx->n);
    const uint8_t *pl = p + i + 8;
    uint32_t nb = rpl_load_le32(pl);
    for (uint32_t b = 0; b < nb; b++) {
        uint32_t f0 = rpl_load_le32(pl + 4 + RPL_INDX_ENTRY_SIZE * (size_t)b);
        assert_true(f0 < fx->a.nframes);
        flags[f0] = 1;
    }
}
#endif

/* The adaptive hierarchy: allocations only where a block starts (its transition or own
 * hierarchy and its pyramid), none in the frames between; the peak within the estimate;
 * every single allocation failure gives RPL_ERR_NOMEM without a leak, for both weights
 * sources. */
static void test_adaptive_allocations(void **state)
{
    (void)state;
#ifdef NO_INTERPOSE
    skip();
#else
    for (int variant = 1; variant <= 2; variant++) {
        fixture fx;
        make(&fx, variant == 2 ? 6 : 0, variant);
        const uint32_t nf = fx.a.nframes;
        uint8_t starts[64] = {0};
        block_starts(&fx, starts);
        unsigned nblocks = 0;
        for (uint32_t f = 0; f < nf; f++)
            nblocks += starts[f];
        assert_true(nblocks >= 3);
        float *xyz = malloc(12 * (size_t)fx.a.mesh.nverts);
        uint64_t allocs[64];
        uint32_t got = 0;
        count_start(0);
        int st = decode_all(&fx, xyz, allocs, NULL, &got);
        int64_t top = peak;
        const uint64_t total = n_alloc;
        count_stop();
        assert_int_equal(st, RPL_END);
        assert_int_equal(got, nf);
        for (uint32_t f = 1; f < nf; f++)
            if (!starts[f])
                assert_int_equal(allocs[f], 0);
        assert_true((uint64_t)top <= rpl_decoder_memory_estimate(NULL, fx.a.mesh.nverts,
                                                                 fx.a.mesh.ntris));
        for (uint64_t k = 1; k <= total; k++) {
            count_start(k);
            st = decode_all(&fx, xyz, NULL, NULL, &got);
            int64_t left = live;
            count_stop();
            if (st != RPL_ERR_NOMEM && !(st == RPL_END && got == nf))
                fail_msg("adaptive: allocation %llu of %llu failed: status %d",
                         (unsigned long long)k, (unsigned long long)total, st);
            if (left != 0)
                fail_msg("adaptive: allocation %llu failed: %lld bytes left",
                         (unsigned long long)k, (long long)left);
        }
        print_message("# adaptive %d: %u blocks, %llu decoder allocations, peak %lld bytes\n",
                      variant, nblocks, (unsigned long long)total, (long long)top);
        free(xyz);
        unmake(&fx);
    }
#endif
}

static void test_encoder_allocation_failures(void **state)
{
    (void)state;
#ifdef NO_INTERPOSE
    skip();
#else
    for (int adaptive = 0; adaptive < 2; adaptive++) {
    rpl_anim a;
    assert_int_equal(adaptive ? synth_morph(&a, 6, 8, 5) : synth_sphere(&a, 6, 8, 4), RPL_OK);
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    p.keyframe_interval = adaptive ? 3 : 2;
    if (adaptive) { /* single-threaded: the counting allocator is not thread-safe */
        p.hierarchy = RPL_HIERARCHY_ADAPTIVE;
        p.block_trial = 0; /* every proposed block: transitions to decode */
        p.block_threshold = 0.001;
        p.min_block = 1;
        p.adapt_first_level = 0;
    }
    uint8_t *s = NULL;
    size_t n = 0;
    count_start(0);
    assert_int_equal(rpl_encode_anim(&a, &p, &s, &n, NULL, NULL), RPL_OK);
    free(s);
    const uint64_t total = n_alloc;
    count_stop();
    for (uint64_t k = 1; k <= total; k++) {
        rpl_diag dg;
        rpl_diag_clear(&dg);
        count_start(k);
        int st = rpl_encode_anim(&a, &p, &s, &n, NULL, &dg);
        free(s);
        s = NULL;
        int64_t left = live;
        count_stop();
        if (st != RPL_ERR_NOMEM && st != RPL_OK)
            fail_msg("encoder allocation %llu of %llu failed: status %d (%s)",
                     (unsigned long long)k, (unsigned long long)total, st, dg.message);
        if (left != 0)
            fail_msg("encoder allocation %llu failed: %lld bytes left allocated",
                     (unsigned long long)k, (long long)left);
    }
    rpl_anim_free(&a);
    }
#endif
}

int main(void)
{
#ifdef NO_INTERPOSE
    /* TAP: the whole program skips (a sanitizer owns malloc) */
    printf("1..0 # SKIP the counting allocator cannot replace a sanitizer's malloc\n");
    return 0;
#endif
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_no_allocation_per_frame),
        cmocka_unit_test(test_decoder_allocation_failures),
        cmocka_unit_test(test_adaptive_allocations),
        cmocka_unit_test(test_encoder_allocation_failures),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
