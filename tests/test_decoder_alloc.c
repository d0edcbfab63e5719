/* What the decoder's memory looks like to the C library, proved with a counting malloc:
 * this program replaces malloc, calloc, realloc, aligned_alloc and free (the executable's
 * definitions win over the C library's for every caller, zstd included) with wrappers that
 * count calls and live bytes and can make the N-th allocation fail.
 * - Nothing goes around the decoder's allocator (rpl_decoder_params.allocator): with a
 *   caller's allocator the C library sees exactly the allocations that allocator makes, and
 *   with the default one exactly as many as the decoder counts (tests/test_allocator.c tests
 *   the hook itself, under the sanitizers too).
 * - The memory bound: on the shared sequences, a hierarchy of many small levels and the
 *   issue's bomb, the peak (what the allocator was asked for) is within the decoder's own
 *   bound and within rpl_decoder_memory_estimate(); max_memory at the bound decodes, one
 *   byte below is refused.
 * - Failing each allocation of the encoder in turn gives RPL_ERR_NOMEM (or success, where an
 *   allocation has a fallback), never a crash or a leak.
 * Under AddressSanitizer the interposition is not possible (ASan owns malloc): the program
 * skips. */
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

#include "common/container.h"
#include "common/bytes.h"
#include "common/codec.h"
#include "common/crc32c.h"
#include "decode/decoder_internal.h"
#include "decode/memory.h"
#include "encode/blockplan.h"
#include "encode/decimate.h"
#include "encode/encoder_internal.h"
#include "support.h"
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
extern void *__libc_memalign(size_t, size_t);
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

void *aligned_alloc(size_t align, size_t n)
{
    if (should_fail())
        return NULL;
    void *p = __libc_memalign(align, n);
    if (p && counting)
        live += (int64_t)malloc_usable_size(p);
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

/* What decode_bytes() reports besides the status. */
typedef struct decoded {
    uint32_t frames;
    rpl_decoder_memory m; /* rpl_decoder_get_memory() at the end */
    int64_t offset;       /* rpl_decoder_error_offset() */
    char msg[600];
} decoded;

/* Decodes s[0..n) (nv vertices a frame) with params p (NULL: defaults). Returns the final
 * status. */
static int decode_bytes(const uint8_t *s, size_t n, uint32_t nv, const rpl_decoder_params *p,
                        float *xyz, decoded *out)
{
    rpl_decoder *d = NULL;
    memset(out, 0, sizeof *out);
    int st = rpl_decoder_create(&d, p);
    if (st < 0)
        return st;
    rpl_in_buffer in = {s, n, 0};
    for (;;) {
        st = rpl_decoder_decode_frame(d, xyz, 12, 12 * (size_t)nv);
        if (st == RPL_OK) {
            out->frames++;
            continue;
        }
        if (st != RPL_NEED_INPUT)
            break;
        if (in.pos == in.size) {
            st = rpl_decoder_finish(d);
            if (st == RPL_OK)
                st = rpl_decoder_decode_frame(d, xyz, 12, 12 * (size_t)nv);
            break;
        }
        st = rpl_decoder_push(d, &in);
        if (st < 0)
            break;
    }
    assert_int_equal(rpl_decoder_get_memory(d, &out->m), RPL_OK);
    out->offset = rpl_decoder_error_offset(d);
    snprintf(out->msg, sizeof out->msg, "%s", rpl_decoder_error_message(d));
    rpl_decoder_destroy(&d);
    return st;
}

/* The memory bound on stream s[0..n): the peak (what the allocator was asked for at most) is
 * within the decoder's own bound (rpl_decoder_get_memory()); with max_memory at that bound
 * it decodes, one byte below it is refused (RPL_ERR_LIMIT). Returns the peak, *need the
 * bound; *usable the peak the C library saw (malloc_usable_size: its rounding included). */
static uint64_t check_bound(const uint8_t *s, size_t n, uint32_t nv, uint32_t nframes,
                            float *xyz, uint64_t *need, int64_t *usable, const char *what)
{
    decoded o;
    count_start(0);
    int st = decode_bytes(s, n, nv, NULL, xyz, &o);
    *usable = peak;
    const int64_t left = live;
    count_stop();
    if (st != RPL_END || o.frames != nframes)
        fail_msg("%s: status %d after %u frames: %s", what, st, o.frames, o.msg);
    assert_int_equal(left, 0);
    if (o.m.peak > o.m.bound)
        fail_msg("%s: peak %llu above the bound %llu", what, (unsigned long long)o.m.peak,
                 (unsigned long long)o.m.bound);
    rpl_decoder_params dp;
    rpl_decoder_default_params(&dp);
    dp.max_memory = o.m.bound;
    decoded c;
    assert_int_equal(decode_bytes(s, n, nv, &dp, xyz, &c), RPL_END);
    dp.max_memory = o.m.bound - 1;
    st = decode_bytes(s, n, nv, &dp, xyz, &c);
    if (st != RPL_ERR_LIMIT)
        fail_msg("%s: max_memory one below the bound: status %d, not RPL_ERR_LIMIT", what, st);
    assert_true(c.m.peak <= dp.max_memory);
    assert_non_null(strstr(c.msg, "the limit (max_memory) is"));
    *need = o.m.bound;
    return o.m.peak;
}

/* A caller's allocator on the C library's malloc: what the decoder asks of it is all the C
 * library sees. */
typedef struct hook {
    uint64_t allocs;
} hook;

static void *hook_alloc(void *user, size_t size, size_t align)
{
    ((hook *)user)->allocs++;
    return align <= 16 ? malloc(size) : aligned_alloc(align, (size + align - 1) / align * align);
}

static void hook_free(void *user, void *p, size_t size)
{
    (void)user;
    (void)size;
    free(p);
}
#endif

#ifndef NO_INTERPOSE
/* s[0..n) decodes to its nframes frames with the C library seeing exactly the allocations
 * a caller's allocator is asked for, and with the default allocator exactly as many as the
 * decoder counts; every byte comes back; rpl_decoder_get_memory()'s estimate is
 * rpl_decoder_memory_estimate() of the bytes. */
static void bypass_check(const uint8_t *s, size_t n, uint32_t nv, uint32_t nframes,
                         const char *what)
{
    float *xyz = malloc(12 * (size_t)nv);
    assert_non_null(xyz);
    for (int own = 0; own < 2; own++) {
        hook h = {0};
        rpl_decoder_params p;
        rpl_decoder_default_params(&p);
        if (own)
            p.allocator = (rpl_allocator){hook_alloc, hook_free, &h};
        decoded o;
        count_start(0);
        int st = decode_bytes(s, n, nv, &p, xyz, &o);
        const uint64_t seen = n_alloc;
        const int64_t left = live;
        count_stop();
        if (st != RPL_END || o.frames != nframes)
            fail_msg("%s: status %d after %u frames: %s", what, st, o.frames, o.msg);
        assert_int_equal(left, 0);
        assert_int_equal(seen, o.m.allocations);
        /* the decoder's estimate of the stream is the one from the stream's bytes */
        assert_int_equal(o.m.estimate, rpl_decoder_memory_estimate(NULL, s, n));
        if (own)
            assert_int_equal(seen, h.allocs);
        if (!own)
            print_message("# %s: %llu allocations, peak %llu bytes\n", what,
                          (unsigned long long)seen, (unsigned long long)o.m.peak);
    }
    free(xyz);
}
#endif

/* Nothing goes around the decoder's allocator: on a static stream with keyframes and
 * adaptive ones (transitions, own hierarchies; the coded MESH and HIER), and on golden
 * streams with the other payload forms (sphere-v1: MESH and HIER through zstd; morph-v2:
 * zstd-form own hierarchies) and with texture coordinates, polygons and vertex ids
 * (grid-uv-renumbered). */
static void test_nothing_bypasses(void **state)
{
    (void)state;
#ifdef NO_INTERPOSE
    skip();
#else
    for (int variant = 0; variant <= 2; variant++) {
        fixture fx;
        make(&fx, variant ? 6 : 4, variant);
        char what[32];
        snprintf(what, sizeof what, "variant %d", variant);
        bypass_check(fx.s, fx.n, fx.a.mesh.nverts, fx.a.nframes, what);
        unmake(&fx);
    }
    static const char *const golden[] = {"sphere-v1.rpl", "morph-v2-adaptive.rpl",
                                         "grid-uv-renumbered-format-1.1.rpl"};
    for (size_t i = 0; i < sizeof golden / sizeof *golden; i++) {
        char *path = test_join(getenv("RPL_GOLDEN_DIR"), golden[i]);
        size_t n = 0;
        uint8_t *s = test_read_file(path, &n);
        if (!s)
            fail_msg("%s is missing", path);
        assert_true(n > 32);
        bypass_check(s, n, rpl_load_le32(s + 20), rpl_load_le32(s + 28), golden[i]);
        free(s);
        free(path);
    }
#endif
}

#ifndef NO_INTERPOSE
/* Encodes a (its first `frames` frames) with p, or with hierarchy h0 and plan when plan is
 * not NULL, and checks the memory bound on the stream. */
static void bound_of(const rpl_anim *a0, uint32_t frames, const rpl_encoder_params *p,
                     const rpl_hierarchy *h0, const rpl_block_plan *plan, const char *what)
{
    rpl_anim a = *a0;
    if (frames && frames < a.nframes)
        a.nframes = frames;
    uint8_t *s = NULL;
    size_t n = 0;
    rpl_diag dg;
    rpl_diag_clear(&dg);
    int st = plan ? rpl_encode_planned(&a, p, h0, plan, &s, &n, NULL, &dg)
                  : rpl_encode_anim(&a, p, &s, &n, NULL, &dg);
    if (st)
        fail_msg("%s: encode: %s", what, dg.message);
    float *xyz = malloc(12 * (size_t)a.mesh.nverts);
    assert_non_null(xyz);
    uint64_t need = 0;
    int64_t usable = 0;
    const uint64_t top = check_bound(s, n, a.mesh.nverts, a.nframes, xyz, &need, &usable, what);
    const uint64_t est = rpl_decoder_memory_estimate(NULL, s, n);
    print_message("# memory %s: %u vertices, peak %llu (malloc's %lld), bound %llu (%.2fx), "
                  "estimate %llu (%.2fx)\n", what, a.mesh.nverts, (unsigned long long)top,
                  (long long)usable, (unsigned long long)need, (double)need / (double)top,
                  (unsigned long long)est, (double)est / (double)top);
    /* the estimate is the announced sizes' (format 1.2): it bounds the decoder's own checks
     * on any hierarchy, the many-level one included */
    assert_true(need <= est);
    /* from the header alone (the HIER form not known: the worse of both) it is larger */
    const size_t hs = (size_t)s[10] | (size_t)s[11] << 8;
    assert_true(rpl_decoder_memory_estimate(NULL, s, hs) >= est);
    assert_int_equal(rpl_decoder_memory_estimate(NULL, s, hs - 1), 0);
    free(xyz);
    free(s);
}
#endif

#ifndef NO_INTERPOSE /* the fixture's */
/* The bomb, synthetic: fx's stream with its MESH chunk replaced by one of 2^24
 * vertices and 2^25 degenerate triangles (all (0, 0, 0): 4 zero bytes each), whose zstd frame
 * is 1024 RLE blocks of 128 KiB of zeros (4 KB for 128 MiB of content), the header's largest
 * chunk raised to it; header_too: the header announces those counts too. malloc'd, *n
 * bytes. */
static uint8_t *bomb_stream(const fixture *fx, int header_too, size_t *n)
{
    const uint32_t V = 1u << 24, T = 1u << 25, blocks = 1024;
    const uint32_t shs = (uint32_t)(fx->s[10] | fx->s[11] << 8);
    const uint32_t mlen = rpl_load_le32(fx->s + shs + 4); /* the MESH chunk is first */
    const size_t rest = fx->n - (shs + 12 + (size_t)mlen);
    const uint32_t plen = 9 + 4 + 1 + 8 + 4 * blocks;
    /* the header in format 1.1: without the size announcement (a bomb's would not fit its
     * counts; tests/test_sizes.c has those) */
    const uint32_t cs = (uint32_t)(fx->s[RPL_HEADER_FIXED_SIZE - 2] |
                                   fx->s[RPL_HEADER_FIXED_SIZE - 1] << 8);
    const uint32_t hs = RPL_HEADER_MIN_SIZE + cs + RPL_HEADER_EXT_1_1;
    *n = hs + 12 + (size_t)plen + rest;
    uint8_t *b = malloc(*n);
    assert_non_null(b);
    memcpy(b, fx->s, hs - 4);
    b[9] = 1;
    b[10] = (uint8_t)hs;
    b[11] = (uint8_t)(hs >> 8);
    if (header_too) {
        rpl_store_le32(b + 20, V);
        rpl_store_le32(b + 24, T);
    }
    if (rpl_load_le32(b + hs - 8) < plen)
        rpl_store_le32(b + hs - 8, plen);
    rpl_store_le32(b + hs - 4, rpl_crc32c(0, b, hs - 4));
    uint8_t *c = b + hs;
    memcpy(c, "MESH", 4);
    rpl_store_le32(c + 4, plen);
    uint8_t *p = c + 8;
    rpl_store_le32(p, V);
    rpl_store_le32(p + 4, T);
    p[8] = 0;
    p += 9;
    static const uint8_t magic[4] = {0x28, 0xb5, 0x2f, 0xfd};
    memcpy(p, magic, 4);
    p[4] = 0xe0; /* an 8-byte content size, single segment */
    rpl_store_le64(p + 5, 4 * (uint64_t)T);
    p += 13;
    for (uint32_t k = 0; k < blocks; k++, p += 4) {
        uint32_t h = (uint32_t)(k + 1 == blocks) | 1u << 1 | (128u << 10) << 3; /* RLE */
        p[0] = (uint8_t)h;
        p[1] = (uint8_t)(h >> 8);
        p[2] = (uint8_t)(h >> 16);
        p[3] = 0;
    }
    rpl_store_le32(p, rpl_crc32c(0, c, 8 + (size_t)plen));
    memcpy(p + 4, fx->s + shs + 12 + mlen, rest);
    return b;
}
#endif

/* The memory bound on real and unusual streams: each shared sequence (its first 16 frames,
 * with the static and the adaptive hierarchy: blocks of their own and transitions), and a
 * hierarchy of many small levels (each keeps 90 % of the vertices, down to 8) with blocks of
 * their own and seamless ones, that one and the grid also with steps shaped (codec v8): the measured peak is within the decoder's bound
 * (rpl_decoder_get_memory()), and within rpl_decoder_memory_estimate() (the announced
 * sizes'); max_memory at the bound decodes, one byte below it refuses. The bomb
 * (synthetic: a 4 KB MESH of 16.7 M vertices and 33.5 M degenerate triangles) is refused at
 * byte 20 with the default cap, and its MESH behind a small header at MESH's counts, with
 * nothing allocated for the stream. */
static void test_memory_bound(void **state)
{
    (void)state;
#ifdef NO_INTERPOSE
    skip();
#else
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    /* many levels */
    rpl_anim a;
    assert_int_equal(synth_sphere(&a, 14, 20, 8), RPL_OK);
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    dp.remove_fraction = 0.1;
    dp.min_vertices = 8;
    dp.max_levels = 64;
    rpl_hierarchy h0;
    assert_int_equal(rpl_decimate(&h0, a.mesh.tris, a.mesh.ntris, a.mesh.nverts, a.frames, &dp,
                                  NULL, NULL), RPL_OK);
    assert_true(h0.nlevels >= 20);
    rpl_block_plan plan = {.nblocks = 4, .b = calloc(4, sizeof(rpl_plan_block))};
    assert_non_null(plan.b);
    for (uint32_t b = 0; b < 4; b++) {
        rpl_plan_block *pb = &plan.b[b];
        pb->first_frame = 2 * b;
        pb->frames = 2;
        pb->kind = b == 0 ? RPL_BLCK_STREAM : b == 2 ? RPL_BLCK_OWN : RPL_BLCK_SEAMLESS;
        if (!b)
            continue;
        const float *f = a.frames + 3 * (size_t)a.mesh.nverts * pb->first_frame;
        assert_int_equal(rpl_decimate(&pb->h, a.mesh.tris, a.mesh.ntris, a.mesh.nverts, f, &dp,
                                      NULL, NULL), RPL_OK);
        int same = pb->h.nlevels == h0.nlevels;
        for (uint32_t k = 0; same && k < h0.nlevels; k++)
            same = pb->h.levels[k].nverts == h0.levels[k].nverts;
        if (!same) { /* a block hierarchy has HIER's level sizes */
            rpl_hierarchy_free(&pb->h);
            assert_int_equal(rpl_hierarchy_copy(&pb->h, NULL, &h0), RPL_OK);
        }
    }
    bound_of(&a, 0, &p, &h0, &plan, "64-level");
    rpl_encoder_params ps = p; /* codec v8: a scale per odd vertex of every level */
    ps.shape_alpha4 = 2;
    bound_of(&a, 0, &ps, &h0, &plan, "64-level, shaped steps");
    for (uint32_t b = 0; b < 4; b++)
        rpl_hierarchy_free(&plan.b[b].h);
    free(plan.b);
    rpl_hierarchy_free(&h0);
    rpl_anim_free(&a);

    /* the bomb: refused at its header; its MESH behind a small header, at MESH's counts;
     * in both, nothing is allocated for the stream but the container's buffers (the
     * header's bytes; from the first chunk on, the input buffer its header announces) */
    fixture fx;
    make(&fx, 0, 0);
    for (int header_too = 1; header_too >= 0; header_too--) {
        size_t n = 0;
        uint8_t *bomb = bomb_stream(&fx, header_too, &n);
        const uint32_t hs = (uint32_t)(bomb[10] | bomb[11] << 8);
        rpl_decoder *d = NULL;
        rpl_decoder_memory m0, m1;
        count_start(0);
        assert_int_equal(rpl_decoder_create(&d, NULL), RPL_OK);
        assert_int_equal(rpl_decoder_get_memory(d, &m0), RPL_OK);
        rpl_in_buffer in = {bomb, n, 0};
        assert_int_equal(rpl_decoder_push(d, &in), header_too ? RPL_ERR_LIMIT : RPL_ERR_FORMAT);
        assert_int_equal(rpl_decoder_get_memory(d, &m1), RPL_OK);
        assert_int_equal(m1.live - m0.live,
                         rpl_mem_block(hs) +
                             (header_too ? 0 : rpl_mem_block(rpl_load_le32(bomb + hs - 8))));
        assert_true(m1.peak < 32768);
        assert_int_equal(rpl_decoder_error_offset(d), header_too ? 20 : hs + 8);
        print_message("# bomb (%s): %s\n", header_too ? "its header" : "its MESH behind a small header",
                      rpl_decoder_error_message(d));
        rpl_decoder_destroy(&d);
        assert_int_equal(live, 0);
        count_stop();
        free(bomb);
    }
    unmake(&fx);

    /* a grid with keyframes and an adaptive stream */
    make(&fx, 4, 0);
    bound_of(&fx.a, 0, &p, NULL, NULL, "grid");
    bound_of(&fx.a, 0, &ps, NULL, NULL, "grid, shaped steps");
    unmake(&fx);

    /* the shared sequences */
    int ns = 0;
    test_seq *seqs = test_list_sequences(&ns);
    for (int i = 0; i < ns; i++) {
        rpl_diag dg;
        rpl_diag_clear(&dg);
        if (rpl_anim_load(&a, seqs[i].pc2, NULL, &dg))
            fail_msg("%s", dg.message);
        char what[300];
        snprintf(what, sizeof what, "%s static", seqs[i].name);
        bound_of(&a, 16, &p, NULL, NULL, what);
        rpl_encoder_params q = p;
        q.hierarchy = RPL_HIERARCHY_ADAPTIVE;
        q.keyframe_interval = 8;
        q.block_threshold = 0.001;
        q.min_block = 2;
        q.adapt_first_level = 0;
        snprintf(what, sizeof what, "%s adaptive", seqs[i].name);
        bound_of(&a, 16, &q, NULL, NULL, what);
        rpl_anim_free(&a);
    }
    free(seqs);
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
        cmocka_unit_test(test_nothing_bypasses),
        cmocka_unit_test(test_memory_bound),
        cmocka_unit_test(test_encoder_allocation_failures),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
