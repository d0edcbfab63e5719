/* The decoder's allocator (rpl_decoder_params.allocator, common.h) and its allocation context
 * (src/common/mem.h), through a caller's allocator alone, so that these run under the
 * sanitizers too (tests/test_decoder_alloc.c interposes malloc to show that nothing goes
 * around the hook):
 * - the context: headers, alignment, the count, the cap, realloc and calloc;
 * - every block the decoder asks for is given back, with its size, by destroy and reset;
 * - no allocation for a P-frame, nor at a block start on the stream's hierarchy (codec v3),
 *   and with the adaptive hierarchy only at block starts; the live count then stays put;
 * - the container's buffers: the header's, and an input buffer of the stream's largest
 *   chunk (max_chunk_size for a format-1.0 stream) allocated once as the first chunk arrives;
 * - a failing allocator (each k-th allocation in turn) gives RPL_ERR_NOMEM cleanly, every
 *   block given back;
 * - max_memory is exact: the decoder never holds more, and refusing gives RPL_ERR_LIMIT. */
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
#include <ripple/io.h>

#include "common/bytes.h"
#include "common/codec.h"
#include "common/container.h"
#include "common/crc32c.h"
#include "common/mem.h"
#include "decode/memory.h"
#include "support.h"
#include "synth.h"

/* ---- a caller's allocator that checks its caller --------------------------------------- */

/* Each block carries its own record in front (so that the test sees what the decoder gives
 * back without trusting it): the size and alignment it was asked for, and a tag. */
#define REC 64
#define TAG 0x52504c42u

typedef struct counting {
    uint64_t allocs, frees;
    uint64_t live, peak;   /* bytes asked for and not given back */
    uint64_t fail_at;      /* 0: never; else the fail_at-th allocation fails */
    int bad;               /* a misuse seen: a wrong size or alignment, an unknown block */
} counting;

static void *c_alloc(void *user, size_t size, size_t align)
{
    counting *c = user;
    c->allocs++;
    if (c->fail_at && c->allocs == c->fail_at)
        return NULL;
    if (size == 0 || align < 16 || align > 64 || (align & (align - 1)))
        c->bad = 1;
    unsigned char *b = malloc(size + REC + 64);
    if (!b)
        return NULL;
    /* the block starts at the first multiple of align after the record */
    unsigned char *p = b + REC;
    p += (align - (uintptr_t)p % align) % align;
    uint64_t rec[4] = {TAG, size, align, (uint64_t)(p - b)};
    memcpy(p - sizeof rec, rec, sizeof rec);
    c->live += size;
    if (c->live > c->peak)
        c->peak = c->live;
    return p;
}

static void c_free(void *user, void *q, size_t size)
{
    counting *c = user;
    unsigned char *p = q;
    uint64_t rec[4];
    if (!p) {
        c->bad = 1;
        return;
    }
    memcpy(rec, p - sizeof rec, sizeof rec);
    if (rec[0] != TAG || rec[1] != size || (uintptr_t)p % rec[2]) {
        c->bad = 1;
        return;
    }
    rec[0] = 0; /* a second free of the block is caught */
    memcpy(p - sizeof rec, rec, sizeof rec);
    c->frees++;
    c->live -= size;
    free(p - rec[3]);
}

static rpl_decoder_params params_with(counting *c)
{
    rpl_decoder_params p;
    rpl_decoder_default_params(&p);
    p.allocator = (rpl_allocator){c_alloc, c_free, c};
    return p;
}

/* ---- streams ----------------------------------------------------------------------------- */

typedef struct fixture {
    rpl_anim a;
    uint8_t *s;
    size_t n;
} fixture;

/* keyint: blocks of that many frames (0: one); adaptive 1 / 2: a morph with the adaptive
 * hierarchy (seamless blocks with transitions, random-access blocks with their own
 * hierarchy), with the two seamless weight sources */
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
        p.block_threshold = 0.001;
        p.min_block = 2;
        p.adapt_first_level = 0;
        p.block_trial = 0; /* every proposed block: transitions and own hierarchies to decode */
        p.block_start = adaptive == 2 ? RPL_BLOCK_START_SEAMLESS_LAST : RPL_BLOCK_START_SEAMLESS;
    }
    assert_int_equal(rpl_encode_anim(&fx->a, &p, &fx->s, &fx->n, NULL, NULL), RPL_OK);
}

static void unmake(fixture *fx)
{
    free(fx->s);
    rpl_anim_free(&fx->a);
}

/* The first frame of each block (from the INDX chunk): flags[f] = 1. */
static void block_starts(const fixture *fx, uint8_t *flags)
{
    size_t i = 0;
    while (i + 12 < fx->n && memcmp(fx->s + i, "INDX", 4))
        i++;
    assert_true(i + 12 < fx->n);
    const uint8_t *pl = fx->s + i + 8;
    const uint32_t nb = rpl_load_le32(pl);
    for (uint32_t b = 0; b < nb; b++)
        flags[rpl_load_le32(pl + 4 + RPL_INDX_ENTRY_SIZE * (size_t)b)] = 1;
}

/* Decodes s[0..n) with p in pieces of `piece` bytes (0: whole), on decoder d when it is not
 * NULL (else a new one). Per frame f: allocs[f] the allocations made from handing out frame
 * f - 1 to handing out f, live[f] the bytes held after it (either may be NULL). Returns the
 * final status; *frames the frames delivered. */
static int decode(rpl_decoder *d0, const uint8_t *s, size_t n, size_t piece,
                  const rpl_decoder_params *p, counting *c, uint64_t *allocs, uint64_t *live,
                  uint32_t *frames)
{
    rpl_decoder *d = d0;
    int st = RPL_OK;
    *frames = 0;
    if (!d && (st = rpl_decoder_create(&d, p)) < 0)
        return st;
    const uint32_t nv = rpl_load_le32(s + 20);
    float *xyz = malloc(12 * (size_t)nv);
    assert_non_null(xyz);
    rpl_in_buffer in = {s, 0, 0};
    uint64_t mark = c->allocs;
    for (;;) {
        st = rpl_decoder_decode_frame(d, xyz, 12, 12 * (size_t)nv);
        if (st == RPL_OK) {
            if (allocs)
                allocs[*frames] = c->allocs - mark;
            if (live)
                live[*frames] = c->live;
            mark = c->allocs;
            (*frames)++;
            continue;
        }
        if (st != RPL_NEED_INPUT)
            break;
        if (in.pos == in.size) {
            if (in.size == n) {
                st = rpl_decoder_finish(d);
                if (st == RPL_OK)
                    st = rpl_decoder_decode_frame(d, xyz, 12, 12 * (size_t)nv);
                break;
            }
            in.size = piece && n - in.size > piece ? in.size + piece : n;
        }
        if ((st = rpl_decoder_push(d, &in)) < 0)
            break;
    }
    free(xyz);
    if (!d0)
        rpl_decoder_destroy(&d);
    return st;
}

/* ---- the context ------------------------------------------------------------------------- */

static void test_context(void **state)
{
    (void)state;
    counting c = {0};
    rpl_allocator a = {c_alloc, c_free, &c};
    rpl_mem m;
    assert_int_equal(rpl_mem_init(&m, &(rpl_allocator){c_alloc, NULL, &c}, 0), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_mem_init(&m, &a, 0), RPL_OK);
    /* the count is what the allocator was asked for: the block and its header */
    unsigned char *p = rpl_alloc(&m, 100);
    assert_non_null(p);
    assert_int_equal((uintptr_t)p % 16, 0);
    assert_int_equal(m.live, rpl_mem_block(100));
    assert_int_equal(c.live, m.live);
    unsigned char *z = rpl_alloc(&m, 0); /* an allocation too */
    assert_non_null(z);
    double *v = rpl_calloc_aligned(&m, 1000, RPL_MEM_VECTOR_ALIGN);
    assert_non_null(v);
    assert_int_equal((uintptr_t)v % RPL_MEM_VECTOR_ALIGN, 0);
    for (int i = 0; i < 125; i++)
        assert_true(v[i] == 0.0);
    uint32_t *q = rpl_calloc(&m, 10, sizeof *q);
    for (int i = 0; i < 10; i++)
        assert_int_equal(q[i], 0);
    assert_null(rpl_calloc(&m, SIZE_MAX / 2, 4)); /* the product overflows */
    /* realloc keeps the contents, both ways */
    memset(p, 7, 100);
    p = rpl_realloc(&m, p, 300);
    assert_non_null(p);
    assert_int_equal(p[99], 7);
    p = rpl_realloc(&m, p, 10);
    assert_int_equal(p[9], 7);
    assert_int_equal(m.live, c.live);
    rpl_free(&m, p);
    rpl_free(&m, z);
    rpl_free(&m, v);
    rpl_free(&m, q);
    rpl_free(&m, NULL);
    assert_int_equal(m.live, 0);
    assert_int_equal(c.live, 0);
    assert_int_equal(c.allocs, c.frees); /* the overflowing calloc never reached it */
    assert_false(c.bad);
    assert_true(m.peak >= rpl_mem_block(300) + rpl_mem_block(100));

    /* the cap: never passed, the refusal recorded */
    assert_int_equal(rpl_mem_init(&m, &a, 1000), RPL_OK);
    p = rpl_alloc(&m, 1000 - RPL_MEM_HEADER);
    assert_non_null(p);
    assert_null(rpl_alloc(&m, 0));
    assert_int_equal(m.refused, rpl_mem_block(0));
    assert_int_equal(m.live, 1000);
    assert_null(rpl_realloc(&m, p, 2000)); /* p kept */
    rpl_free(&m, p);
    assert_non_null(p = rpl_alloc(&m, 500));
    rpl_free(&m, p);
    assert_int_equal(c.live, 0);

    /* the C heap behind a context without an allocator, and no context at all */
    assert_int_equal(rpl_mem_init(&m, NULL, 0), RPL_OK);
    v = rpl_calloc_aligned(&m, 24, 64);
    assert_int_equal((uintptr_t)v % 64, 0);
    rpl_free(&m, v);
    assert_int_equal(m.live, 0);
    v = rpl_calloc_aligned(NULL, 24, 64);
    assert_non_null(v);
    assert_int_equal((uintptr_t)v % 64, 0);
    rpl_free(NULL, v);
    p = rpl_realloc(NULL, rpl_alloc(NULL, 5), 50);
    assert_non_null(p);
    rpl_free(NULL, p);
}

/* ---- the decoder through the hook ----------------------------------------------------- */

static void test_arguments(void **state)
{
    (void)state;
    counting c = {0};
    rpl_decoder_params p = params_with(&c);
    rpl_decoder *d = NULL;
    p.allocator.free = NULL;
    assert_int_equal(rpl_decoder_create(&d, &p), RPL_ERR_INVALID_ARG);
    assert_null(d);
    p = params_with(&c);
    c.fail_at = 1; /* the struct itself */
    assert_int_equal(rpl_decoder_create(&d, &p), RPL_ERR_NOMEM);
    assert_null(d);
    c.fail_at = 0;
    assert_int_equal(c.live, 0);
    /* the decoder's struct is its one allocation before a stream */
    assert_int_equal(rpl_decoder_create(&d, &p), RPL_OK);
    rpl_decoder_memory m;
    assert_int_equal(rpl_decoder_get_memory(d, &m), RPL_OK);
    assert_int_equal(m.allocations, 1);
    assert_int_equal(m.live, c.live);
    assert_int_equal(m.peak, m.live);
    assert_int_equal(m.bound, 0);
    assert_int_equal(rpl_decoder_get_memory(NULL, &m), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_decoder_get_memory(d, NULL), RPL_ERR_INVALID_ARG);
    rpl_decoder_destroy(&d);
    assert_int_equal(c.live, 0);
    assert_int_equal(c.allocs, c.frees + 1); /* the failed one */
    assert_false(c.bad);
}

/* Codec v3, a random-access block every 4 frames on the static hierarchy: after the first
 * frame, no frame allocates (P-frames and block starts alike) and the live count does not
 * move; everything is given back. Also in 100-byte pieces (the input buffer is then used). */
static void test_no_allocation_per_frame(void **state)
{
    (void)state;
    fixture fx;
    make(&fx, 4, 0);
    for (int split = 0; split < 2; split++) {
        counting c = {0};
        rpl_decoder_params p = params_with(&c);
        uint64_t allocs[12], live[12];
        uint32_t nf = 0;
        assert_int_equal(decode(NULL, fx.s, fx.n, split ? 100 : 0, &p, &c, allocs, live, &nf),
                         RPL_END);
        assert_int_equal(nf, 12);
        assert_true(allocs[0] > 0); /* the stream's structures and the first I-frame */
        for (uint32_t f = 1; f < 12; f++) {
            if (allocs[f])
                fail_msg("frame %u (split %d) made %llu allocations", f, split,
                         (unsigned long long)allocs[f]);
            assert_int_equal(live[f], live[1]);
        }
        assert_int_equal(c.live, 0);
        assert_int_equal(c.allocs, c.frees);
        assert_false(c.bad);
    }
    unmake(&fx);
}

/* The adaptive hierarchy: allocations only at block starts (a transition or a block's own
 * hierarchy, and its pyramid), none for the frames between. */
static void test_adaptive_allocations(void **state)
{
    (void)state;
    for (int variant = 1; variant <= 2; variant++) {
        fixture fx;
        make(&fx, variant == 2 ? 6 : 0, variant);
        uint8_t starts[64] = {0};
        block_starts(&fx, starts);
        counting c = {0};
        rpl_decoder_params p = params_with(&c);
        uint64_t allocs[64];
        uint32_t nf = 0;
        assert_int_equal(decode(NULL, fx.s, fx.n, 0, &p, &c, allocs, NULL, &nf), RPL_END);
        assert_int_equal(nf, fx.a.nframes);
        unsigned nblocks = 0;
        for (uint32_t f = 0; f < nf; f++) {
            nblocks += starts[f];
            if (!starts[f] && f && allocs[f])
                fail_msg("adaptive %d: frame %u, in a block, made %llu allocations", variant, f,
                         (unsigned long long)allocs[f]);
        }
        assert_true(nblocks >= 3);
        assert_int_equal(c.live, 0);
        assert_false(c.bad);
        unmake(&fx);
    }
}

/* The container's buffers: after create nothing but the struct; the header's own bytes at
 * the header; the input buffer, of the stream's largest chunk, as the first chunk arrives,
 * and nothing more for the chunks after it. A format-1.0 stream (the golden v3 stream) gets
 * max_chunk_size. */
static void test_input_buffer(void **state)
{
    (void)state;
    fixture fx;
    make(&fx, 0, 0);
    const uint32_t hs = (uint32_t)(fx.s[10] | fx.s[11] << 8);
    const uint32_t cs = (uint32_t)(fx.s[RPL_HEADER_FIXED_SIZE - 2] |
                                   fx.s[RPL_HEADER_FIXED_SIZE - 1] << 8);
    const uint32_t largest = rpl_load_le32(fx.s + RPL_HEADER_FIXED_SIZE + cs);
    assert_int_equal(fx.s[9], 2); /* format 1.2: largest_chunk after the coder block */
    /* the largest chunk is the largest chunk */
    uint32_t max = 0;
    for (size_t at = hs; at < fx.n;) {
        const uint32_t len = rpl_load_le32(fx.s + at + 4);
        max = len > max ? len : max;
        at += RPL_CHUNK_OVERHEAD + (size_t)len;
    }
    assert_int_equal(largest, max);
    assert_true(largest < 65536); /* not max_chunk_size's 16 MiB */
    counting c = {0};
    rpl_decoder_params p = params_with(&c);
    rpl_decoder *d = NULL;
    assert_int_equal(rpl_decoder_create(&d, &p), RPL_OK);
    const uint64_t created = c.live;
    rpl_in_buffer in = {fx.s, hs, 0};
    assert_int_equal(rpl_decoder_push(d, &in), RPL_NEED_INPUT);
    assert_int_equal(c.live - created, rpl_mem_block(hs));
    in.size = hs + 9; /* into the MESH chunk's payload */
    assert_int_equal(rpl_decoder_push(d, &in), RPL_NEED_INPUT);
    assert_int_equal(c.live - created, rpl_mem_block(hs) + rpl_mem_block(largest));
    /* reset: everything given back but the struct; the same decoder decodes the stream
     * again, in pieces */
    uint32_t nf = 0;
    assert_int_equal(rpl_decoder_reset(d), RPL_OK);
    assert_int_equal(c.live, created);
    assert_int_equal(decode(d, fx.s, fx.n, 37, &p, &c, NULL, NULL, &nf), RPL_END);
    assert_int_equal(nf, fx.a.nframes);
    rpl_decoder_memory m;
    assert_int_equal(rpl_decoder_get_memory(d, &m), RPL_OK);
    assert_int_equal(m.live, c.live);
    assert_true(m.peak <= c.peak && m.peak <= m.bound);
    rpl_decoder_destroy(&d);
    assert_int_equal(c.live, 0);
    unmake(&fx);

    /* format 1.0: max_chunk_size (lowered here), at the same moment */
    const char *dir = getenv("RPL_GOLDEN_DIR");
    assert_non_null(dir);
    char path[4096];
    snprintf(path, sizeof path, "%s/sphere-v3.rpl", dir);
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    uint8_t g[8192];
    const size_t gn = fread(g, 1, sizeof g, f);
    fclose(f);
    assert_int_equal(g[9], 0);
    const uint32_t ghs = (uint32_t)(g[10] | g[11] << 8);
    p.max_chunk_size = 4096;
    assert_int_equal(rpl_decoder_create(&d, &p), RPL_OK);
    const uint64_t base = c.live;
    in = (rpl_in_buffer){g, ghs + 9, 0};
    assert_int_equal(rpl_decoder_push(d, &in), RPL_NEED_INPUT);
    assert_int_equal(c.live - base, rpl_mem_block(ghs) + rpl_mem_block(4096));
    rpl_decoder_destroy(&d);
    assert_int_equal(decode(NULL, g, gn, 64, &p, &c, NULL, NULL, &nf), RPL_END);
    assert_int_equal(c.live, 0);
    assert_false(c.bad);
}

/* Each allocation of a decode of s[0..n) (nframes frames) fails in turn: the decode fails
 * with RPL_ERR_NOMEM (or succeeds, where an allocation has a fallback: a shrinking realloc
 * keeps its block) and gives every block back. */
static void fail_each(const uint8_t *s, size_t n, uint32_t nframes, const char *what)
{
    counting c = {0};
    rpl_decoder_params p = params_with(&c);
    uint32_t nf = 0;
    assert_int_equal(decode(NULL, s, n, 0, &p, &c, NULL, NULL, &nf), RPL_END);
    const uint64_t total = c.allocs;
    assert_true(total > 10);
    for (uint64_t k = 1; k <= total; k++) {
        counting f = {0};
        f.fail_at = k;
        rpl_decoder_params q = params_with(&f);
        int st = decode(NULL, s, n, k % 2 ? 0 : 256, &q, &f, NULL, NULL, &nf);
        if (st != RPL_ERR_NOMEM && !(st == RPL_END && nf == nframes))
            fail_msg("%s: allocation %llu of %llu failed: status %d", what,
                     (unsigned long long)k, (unsigned long long)total, st);
        if (f.live || f.bad)
            fail_msg("%s: allocation %llu failed: %llu bytes not given back%s", what,
                     (unsigned long long)k, (unsigned long long)f.live,
                     f.bad ? ", a block given back wrongly" : "");
    }
}

/* fail_each() on the static and adaptive fixtures (the coded MESH and HIER), and on golden
 * streams with the other payload forms (sphere-v1: MESH and HIER through zstd, zstd's
 * contexts from the allocator; a block's own zstd-form hierarchy goes through the same
 * reader) and with texture coordinates, polygons and vertex ids (grid-uv-renumbered). */
static void test_failing_allocator(void **state)
{
    (void)state;
    for (int variant = 0; variant <= 2; variant++) {
        fixture fx;
        make(&fx, variant ? 6 : 5, variant);
        char what[32];
        snprintf(what, sizeof what, "variant %d", variant);
        fail_each(fx.s, fx.n, fx.a.nframes, what);
        unmake(&fx);
    }
    static const char *const golden[] = {"sphere-v1.rpl", "grid-uv-renumbered-format-1.1.rpl"};
    for (size_t i = 0; i < sizeof golden / sizeof *golden; i++) {
        char *path = test_join(getenv("RPL_GOLDEN_DIR"), golden[i]);
        size_t n = 0;
        uint8_t *s = test_read_file(path, &n);
        if (!s)
            fail_msg("%s is missing", path);
        assert_true(n > 32);
        fail_each(s, n, rpl_load_le32(s + 28), golden[i]);
        free(s);
        free(path);
    }
}

/* max_memory is exact: with the decoder's own bound as the cap it decodes, holding at most
 * that; one byte less is refused (by the bound's check, RPL_ERR_LIMIT) without ever holding
 * more. A cap below the decoder's struct is refused at create. */
static void test_max_memory(void **state)
{
    (void)state;
    fixture fx;
    make(&fx, 4, 1);
    counting c = {0};
    rpl_decoder_params p = params_with(&c);
    rpl_decoder *d = NULL;
    assert_int_equal(rpl_decoder_create(&d, &p), RPL_OK);
    uint32_t nf = 0;
    assert_int_equal(decode(d, fx.s, fx.n, 0, &p, &c, NULL, NULL, &nf), RPL_END);
    rpl_decoder_memory m;
    assert_int_equal(rpl_decoder_get_memory(d, &m), RPL_OK);
    rpl_decoder_destroy(&d);
    assert_true(m.peak <= m.bound);
    assert_true(m.bound <= rpl_decoder_memory_estimate(NULL, fx.s, fx.n));
    for (int below = 0; below < 2; below++) {
        counting k = {0};
        rpl_decoder_params q = params_with(&k);
        q.max_memory = m.bound - (uint64_t)below;
        int st = decode(NULL, fx.s, fx.n, 0, &q, &k, NULL, NULL, &nf);
        assert_int_equal(st, below ? RPL_ERR_LIMIT : RPL_END);
        assert_true(k.peak <= q.max_memory);
        assert_int_equal(k.live, 0);
    }
    /* a cap below the decoder's struct is refused at create; one that leaves nothing for the
     * stream refuses it at its header (at the size announcement: format 1.2), holding only
     * the header's own bytes */
    /* the public floor is the model's decoder before any stream, and create's limit */
    assert_true(rpl_decoder_memory_floor(&p) == rpl_mem_decoder(NULL));
    assert_true(rpl_decoder_memory_floor(NULL) == rpl_mem_decoder(NULL));
    p.max_memory = rpl_decoder_memory_floor(&p) - 1;
    assert_int_equal(rpl_decoder_create(&d, &p), RPL_ERR_INVALID_ARG);
    p.max_memory += 1;
    assert_int_equal(rpl_decoder_create(&d, &p), RPL_OK);
    rpl_decoder_destroy(&d);
    p.max_memory += 1;
    assert_int_equal(rpl_decoder_create(&d, &p), RPL_OK);
    const uint64_t created = c.live;
    rpl_in_buffer in = {fx.s, fx.n, 0};
    assert_int_equal(rpl_decoder_push(d, &in), RPL_ERR_LIMIT);
    const uint32_t cs = (uint32_t)(fx.s[RPL_HEADER_FIXED_SIZE - 2] |
                                   fx.s[RPL_HEADER_FIXED_SIZE - 1] << 8);
    assert_int_equal(rpl_decoder_error_offset(d), RPL_HEADER_SIZES_AT(cs));
    const uint32_t hs = (uint32_t)(fx.s[10] | fx.s[11] << 8);
    assert_int_equal(c.live - created, rpl_mem_block(hs));
    rpl_decoder_destroy(&d);
    assert_int_equal(c.live, 0);
    unmake(&fx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_context),
        cmocka_unit_test(test_arguments),
        cmocka_unit_test(test_no_allocation_per_frame),
        cmocka_unit_test(test_adaptive_allocations),
        cmocka_unit_test(test_input_buffer),
        cmocka_unit_test(test_failing_allocator),
        cmocka_unit_test(test_max_memory),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
