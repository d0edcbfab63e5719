/* The decoder's errors on hostile streams (issue 15): the exact code, byte and message of
 * targeted corruptions of the golden streams (each field the decoder checks, checksums
 * repaired, so that the corruption reaches the field's check), every hierarchy source
 * validated before use (HIER, a block's own, a transition), MESH flips that reach that
 * validation, and the reproducers of ../shared/repro when they are there. */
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
#include "common/crc32c.h"
#include "encode/blockplan.h"
#include "encode/decimate.h"
#include "encode/encoder_internal.h"
#include "support.h"
#include "synth.h"

/* A stream and its chunks. */
typedef struct stream {
    uint8_t *s;
    size_t n;
} stream;

static stream golden(const char *name)
{
    const char *dir = getenv("RPL_GOLDEN_DIR");
    assert_non_null(dir);
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    stream g;
    g.s = test_read_file(path, &g.n);
    assert_non_null(g.s);
    return g;
}

static stream copy(const stream *g)
{
    stream c = {malloc(g->n), g->n};
    assert_non_null(c.s);
    memcpy(c.s, g->s, g->n);
    return c;
}

static uint32_t header_size(const stream *g)
{
    return (uint32_t)(g->s[10] | g->s[11] << 8);
}

/* The offset of the index-th chunk with tag (its tag's first byte); fails without one. */
static size_t chunk_at(const stream *g, const char *tag, int index)
{
    for (size_t p = header_size(g); p + 12 <= g->n;) {
        uint32_t len = rpl_load_le32(g->s + p + 4);
        if (!memcmp(g->s + p, tag, 4) && index-- == 0)
            return p;
        p += 12 + (size_t)len;
    }
    fail_msg("no chunk %s", tag);
    return 0;
}

/* The payload's first byte of that chunk. */
static size_t payload(const stream *g, const char *tag, int index)
{
    return chunk_at(g, tag, index) + 8;
}

/* Recomputes the checksum of the unit holding byte `at`: the header, or its chunk. */
static void repair(stream *g, size_t at)
{
    const uint32_t hs = header_size(g);
    if (at < hs) {
        rpl_store_le32(g->s + hs - 4, rpl_crc32c(0, g->s, hs - 4));
        return;
    }
    for (size_t p = hs; p + 12 <= g->n;) {
        uint32_t len = rpl_load_le32(g->s + p + 4);
        if (at < p + 8 + (size_t)len) {
            rpl_store_le32(g->s + p + 8 + len, rpl_crc32c(0, g->s + p, 8 + (size_t)len));
            return;
        }
        p += 12 + (size_t)len;
    }
    fail_msg("byte %zu is in no unit", at);
}

/* Decodes the whole stream; the final status, the error's byte and message. */
static int decode(const stream *g, int64_t *at, char msg[600])
{
    rpl_decoder *d = NULL;
    assert_int_equal(rpl_decoder_create(&d, NULL), RPL_OK);
    rpl_in_buffer in = {g->s, g->n, 0};
    float *xyz = NULL;
    size_t cap = 0;
    int st;
    for (;;) {
        rpl_decoder_info info;
        if (!xyz && rpl_decoder_get_info(d, &info) == RPL_OK) {
            cap = 12 * (size_t)info.vertices;
            xyz = malloc(cap);
            assert_non_null(xyz);
        }
        st = rpl_decoder_decode_frame(d, xyz, 12, cap);
        if (st == RPL_OK)
            continue;
        if (st != RPL_NEED_INPUT)
            break;
        if (in.pos == in.size) {
            st = rpl_decoder_finish(d);
            if (st == RPL_OK)
                st = RPL_END;
            break;
        }
        st = rpl_decoder_push(d, &in);
        if (st < 0)
            break;
    }
    *at = rpl_decoder_error_offset(d);
    snprintf(msg, 600, "%s", rpl_decoder_error_message(d));
    rpl_decoder_destroy(&d);
    free(xyz);
    return st;
}

/* The message says "byte N: " once, first, with N the error's byte. */
static void says_byte_once(const char *msg, int64_t at)
{
    char want[40];
    snprintf(want, sizeof want, "byte %lld: ", (long long)at);
    if (strncmp(msg, want, strlen(want)))
        fail_msg("\"%s\" does not start with \"%s\"", msg, want);
    for (const char *p = strstr(msg + 1, "byte "); p; p = strstr(p + 1, "byte ")) {
        const char *q = p + 5;
        while (*q >= '0' && *q <= '9')
            q++;
        if (q > p + 5 && q[0] == ':')
            fail_msg("\"%s\" names a byte twice", msg);
    }
}

/* Decoding g gives code at byte `at` with a message holding needle. */
static void expect(const stream *g, int code, int64_t at, const char *needle, const char *what)
{
    int64_t got;
    char msg[600];
    int st = decode(g, &got, msg);
    if (st != code || got != at || !strstr(msg, needle))
        fail_msg("%s: status %d at byte %lld \"%s\"; expected %d at %lld with \"%s\"", what, st,
                 (long long)got, msg, code, (long long)at, needle);
    says_byte_once(msg, at);
}

/* A copy of g with bytes [at, at + len) set to v, the unit's checksum repaired; decoding it
 * gives code at byte err_at (at itself when err_at < 0). */
static void corrupt(const stream *g, size_t at, const void *v, size_t len, int code,
                    int64_t err_at, const char *needle)
{
    stream c = copy(g);
    memcpy(c.s + at, v, len);
    repair(&c, at);
    char what[64];
    snprintf(what, sizeof what, "byte %zu", at);
    expect(&c, code, err_at < 0 ? (int64_t)at : err_at, needle, what);
    free(c.s);
}

static void corrupt_f64(const stream *g, size_t at, double v, int code, const char *needle)
{
    uint8_t b[8];
    rpl_store_f64(b, v);
    corrupt(g, at, b, 8, code, -1, needle);
}

static void corrupt_u32(const stream *g, size_t at, uint32_t v, int code, int64_t err_at,
                        const char *needle)
{
    uint8_t b[4];
    rpl_store_le32(b, v);
    corrupt(g, at, b, 4, code, err_at, needle);
}

static void corrupt_u8(const stream *g, size_t at, uint8_t v, int code, const char *needle)
{
    corrupt(g, at, &v, 1, code, -1, needle);
}

/* Each field of the header's coder block and of the MESH, HIER, INDX and BLCK heads: the
 * error at the field's own byte (docs/bitstream.md "What the decoder checks"). */
static void test_field_offsets(void **state)
{
    (void)state;
    stream g = golden("sphere-v2.rpl");
    const int F = RPL_ERR_FORMAT, U = RPL_ERR_UNSUPPORTED;
    const size_t cb = 74; /* the coder block */
    corrupt_u32(&g, 20, 0, F, -1, "without vertices");
    corrupt_u32(&g, 24, 0, F, -1, "without triangles");
    corrupt_u8(&g, cb + 0, 10, U, "coder version 10");
    corrupt_f64(&g, cb + 1, 0.0, F, "rel_step");
    corrupt_f64(&g, cb + 9, 2.0, F, "iframe_ratio");
    corrupt_f64(&g, cb + 17, -1.0, F, "tangent_ratio");
    corrupt_f64(&g, cb + 25, 0.5, F, "deadzone");
    corrupt_u8(&g, cb + 33, 65, F, "65 sweeps");
    corrupt_u8(&g, cb + 34, 3, U, "relaxation rule 3");
    corrupt_u8(&g, cb + 35, 0, U, "I-frame relaxation rule 0");
    corrupt_u8(&g, cb + 36, 4, U, "subdivision start 4");
    corrupt_u8(&g, cb + 37, 2, F, "even_first 2");
    corrupt_f64(&g, cb + 38, 2.0, F, "gs_step");
    corrupt_f64(&g, cb + 46, 0.0, F, "feature_sigma");
    corrupt_u32(&g, cb + 58, 0, F, -1, "0 blocks for 6 frames");
    corrupt_u32(&g, cb + 58, 7, F, -1, "7 blocks for 6 frames");
    corrupt_u8(&g, cb + 62, 1, F, "long-term lag 1");
    /* MESH: its counts are compared with the header's before anything is read */
    const size_t mesh = payload(&g, "MESH", 0);
    corrupt_u32(&g, mesh, 223, F, -1, "MESH: 223 vertices, 440 triangles; the header says 222");
    corrupt_u32(&g, mesh + 4, 441, F, -1, "MESH: 222 vertices, 441 triangles");
    corrupt_u8(&g, mesh + 8, 2, F, "MESH: flags 0x02 are not a valid combination");
    corrupt_u8(&g, mesh + 8, 1, F, "MESH: flags 0x01 are not a valid combination");
    corrupt_u8(&g, mesh + 8, 0x40, F, "MESH: flags 0x40 are not a valid combination");
    /* HIER */
    const size_t hier = payload(&g, "HIER", 0);
    corrupt_u32(&g, hier, 0, F, -1, "HIER: level count 0");
    corrupt_u32(&g, hier, 65, F, -1, "HIER: level count 65");
    /* INDX: the count, an entry's first frame, frames, offset; its length */
    const size_t indx = payload(&g, "INDX", 0);
    corrupt_u32(&g, indx, 2, F, -1, "INDX: 2 blocks; the header says 1");
    corrupt_u32(&g, indx + 4, 1, F, -1, "INDX: block 0 starts at frame 1");
    corrupt_u32(&g, indx + 8, 7, F, -1, "INDX: block 0 holds 7 frames");
    corrupt_u32(&g, indx + 8, 0x80000006u, F, -1, "INDX: block 0 continues nothing");
    corrupt_u32(&g, indx + 8, 5, F, -1, "the blocks hold 5 frames, the header says 6");
    corrupt_u32(&g, indx + 12, 100, F, -1, "INDX: block 0 at byte 100");
    /* BLCK: index, first frame, frames, kind, weights, reserved, each step */
    const size_t blck = payload(&g, "BLCK", 0);
    corrupt_u32(&g, blck, 1, F, -1, "BLCK: block index 1; the index says 0");
    corrupt_u32(&g, blck + 4, 2, F, -1, "BLCK: first frame 2");
    corrupt_u32(&g, blck + 8, 5, F, -1, "BLCK: frame count 5");
    corrupt_u8(&g, blck + 12, 5, F, "BLCK: block kind 5");
    corrupt_u8(&g, blck + 12, 2, F, "of kind 2; the index says it does not continue");
    corrupt_u8(&g, blck + 13, 1, F, "BLCK: weights 1");
    corrupt_u8(&g, blck + 14, 1, F, "BLCK: reserved byte 14");
    corrupt_u8(&g, blck + 15, 3, F, "BLCK: reserved byte 15");
    corrupt_f64(&g, blck + 16, -1.0, F, "BLCK: coarse step -1");
    corrupt_f64(&g, blck + 24, 0.0, F, "BLCK: step 0 0 is not positive");
    corrupt_f64(&g, blck + 24, 1e30, F, "BLCK: step 0 1e+30");
    /* a chunk's length that does not fit the coder block or the levels: at the length */
    {
        stream c = copy(&g);
        size_t at = chunk_at(&g, "BLCK", 0) + 4;
        /* a BLCK of the HIER hierarchy must end after its steps */
        uint32_t len = rpl_load_le32(c.s + at);
        uint8_t *s2 = malloc(c.n + 1);
        assert_non_null(s2);
        memcpy(s2, c.s, at + 4 + len);
        s2[at + 4 + len] = 0;
        memcpy(s2 + at + 5 + len, c.s + at + 4 + len, c.n - at - 4 - len);
        rpl_store_le32(s2 + at, len + 1);
        stream e = {s2, c.n + 1};
        repair(&e, at + 4);
        expect(&e, F, (int64_t)(payload(&g, "BLCK", 0) + len), "bytes after the steps", "BLCK tail");
        free(s2);
        free(c.s);
    }
    /* a checksum mismatch: at the chunk, named once */
    {
        stream c = copy(&g);
        c.s[hier + 5] ^= 0x10;
        expect(&c, F, (int64_t)chunk_at(&g, "HIER", 0), "chunk 'HIER' checksum mismatch", "crc");
        free(c.s);
    }
    free(g.s);
}

/* The blocks of the adaptive golden stream (seamless blocks, a block with its own
 * hierarchy): their BLCK fields, and the index of several blocks. */
static void test_block_offsets(void **state)
{
    (void)state;
    stream g = golden("morph-v2-adaptive.rpl");
    const int F = RPL_ERR_FORMAT;
    const size_t indx = payload(&g, "INDX", 0);
    const uint32_t nb = rpl_load_le32(g.s + indx);
    assert_true(nb >= 3);
    /* block 1's first frame one off; block 1's offset before block 0's end */
    const uint32_t f1 = rpl_load_le32(g.s + indx + 4 + 16);
    corrupt_u32(&g, indx + 4 + 16, f1 + 1, F, -1, "INDX: block 1 starts at frame");
    corrupt_u32(&g, indx + 4 + 16 + 8, (uint32_t)chunk_at(&g, "BLCK", 0), F, -1,
                "INDX: block 1 at byte");
    /* every byte of the first seamless block's transition flipped: an error at a byte in
     * it (or a valid hierarchy), the byte said once */
    for (uint32_t b = 1; b < nb; b++) {
        const size_t blck = payload(&g, "BLCK", (int)b);
        if (g.s[blck + 12] != 2)
            continue;
        const uint32_t len = rpl_load_le32(g.s + blck - 4);
        const uint32_t L = rpl_load_le32(g.s + payload(&g, "HIER", 0));
        const size_t tail = blck + 16 + 8 * (size_t)L;
        unsigned refused = 0;
        for (size_t at = tail; at < blck + len; at++) {
            stream c = copy(&g);
            c.s[at] ^= 0x24;
            repair(&c, at);
            int64_t off;
            char msg[600];
            int st = decode(&c, &off, msg);
            if (st < 0 && off >= (int64_t)tail && off <= (int64_t)(blck + len)) {
                says_byte_once(msg, off);
                refused += strstr(msg, "transition") != NULL;
            }
            free(c.s);
        }
        assert_true(refused > 0);
        break;
    }
    /* a seamless block whose weights byte is out of range; a random-access one with weights */
    for (uint32_t b = 1; b < nb; b++) {
        const size_t blck = payload(&g, "BLCK", (int)b);
        const uint8_t kind = g.s[blck + 12];
        if (kind == 2)
            corrupt_u8(&g, blck + 13, 2, F, "BLCK: weights 2 for a block of kind 2");
        else
            corrupt_u8(&g, blck + 13, 1, F, "for a block of kind 1");
    }
    free(g.s);
}

/* A sphere's hierarchy with one more level, clusters as rpl_decimate makes them, and a
 * copy in which vertex `moved` of level 0 (not a representative) joins the cluster of a
 * far vertex: the same level sizes, a pinched level 1 (rpl_hierarchy_validate refuses it). */
static void pinched(const rpl_anim *a, rpl_hierarchy *h0, rpl_hierarchy *bad)
{
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    dp.max_levels = 2;
    dp.min_vertices = 8;
    assert_int_equal(rpl_decimate(h0, a->mesh.tris, a->mesh.ntris, a->mesh.nverts, a->frames, &dp,
                                  NULL, NULL), RPL_OK);
    assert_int_equal(h0->nlevels, 2);
    const rpl_level *L0 = &h0->levels[0], *L1 = &h0->levels[1];
    const uint32_t n = L0->nverts;
    uint32_t *lab = malloc(sizeof *lab * n);
    uint8_t *rep = malloc(n);
    assert_true(lab && rep);
    for (uint32_t x = 0; x < n; x++) {
        lab[x] = L0->parent[x];
        rep[x] = L1->rep[L0->parent[x]] == x;
    }
    /* the first odd vertex joins the cluster of the last vertex's */
    uint32_t x = 0;
    while (rep[x])
        x++;
    lab[x] = lab[n - 1];
    const uint32_t *const cl[1] = {lab};
    const uint8_t *const cr[1] = {rep};
    assert_int_equal(rpl_hierarchy_from_parents(bad, NULL, a->mesh.tris, a->mesh.ntris, n, 2, cl, cr,
                                                NULL), RPL_OK);
    assert_int_equal(bad->levels[1].nverts, L1->nverts);
    assert_int_equal(rpl_hierarchy_validate(bad, NULL), RPL_ERR_FORMAT);
    free(lab);
    free(rep);
}

/* Every hierarchy the decoder reads is validated before it is used: a stream whose block
 * brings an invalid hierarchy of its own, or a transition to one (the encoder writes what
 * it is given), is RPL_ERR_FORMAT at that block's hierarchy bytes, naming the level; so is
 * HIER's hierarchy (the golden_v1 flip of the issue, rebuilt here: bit 3 of byte 226, in
 * MESH, makes vertex 3 non-manifold, which HIER's hierarchy has odd). */
static void test_hierarchy_sources(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_sphere(&a, 8, 12, 4), RPL_OK);
    rpl_hierarchy h0, bad;
    pinched(&a, &h0, &bad);
    for (int kind = 1; kind <= 2; kind++) {
        rpl_block_plan plan = {.nblocks = 2, .b = calloc(2, sizeof(rpl_plan_block))};
        assert_non_null(plan.b);
        plan.b[0] = (rpl_plan_block){.first_frame = 0, .frames = 2, .kind = 0};
        plan.b[1] = (rpl_plan_block){.first_frame = 2, .frames = 2, .kind = (uint8_t)kind};
        assert_int_equal(rpl_hierarchy_copy(&plan.b[1].h, NULL, &bad), RPL_OK);
        rpl_encoder_params p;
        rpl_encoder_default_params(&p);
        stream s = {NULL, 0};
        assert_int_equal(rpl_encode_planned(&a, &p, &h0, &plan, &s.s, &s.n, NULL, NULL), RPL_OK);
        /* the block's tail: after its 16-byte head and 8 bytes a level's step */
        const int64_t tail = (int64_t)payload(&s, "BLCK", 1) + 16 + 8 * 2;
        expect(&s, RPL_ERR_FORMAT, tail,
               kind == 1 ? "BLCK 1: hierarchy: level 1" : "BLCK 1: transition: level 1",
               kind == 1 ? "own" : "transition");
        free(s.s);
        rpl_hierarchy_free(&plan.b[1].h);
        free(plan.b);
    }
    rpl_hierarchy_free(&bad);
    rpl_hierarchy_free(&h0);
    rpl_anim_free(&a);

    stream g = golden("sphere-v1.rpl");
    g.s[226] ^= 0x08;
    repair(&g, 226);
    expect(&g, RPL_ERR_FORMAT, (int64_t)payload(&g, "HIER", 0),
           "HIER: level 0 vertex 3 (input vertex 3) is odd, but it is non-manifold in the input",
           "golden_v1 flip");
    free(g.s);
}

/* Every bit of the MESH payload of the golden streams, checksum repaired: an error or a
 * decode, never a crash (the overflow was one of these, reached through HIER); and
 * some flips make a mesh the hierarchy no longer fits, which the validation refuses
 * (synthetic equivalents of the walking-cat MESH flip). */
static void test_mesh_flips(void **state)
{
    (void)state;
    static const char *const names[] = {"sphere-v1.rpl", "sphere-v2.rpl", "sphere-v3.rpl",
                                        "morph-v2-adaptive.rpl", "morph-v3-adaptive.rpl"};
    for (size_t i = 0; i < sizeof names / sizeof *names; i++) {
        stream g = golden(names[i]);
        const size_t mesh = payload(&g, "MESH", 0);
        const uint32_t len = rpl_load_le32(g.s + mesh - 4);
        unsigned refused = 0, invalid = 0, decoded = 0;
        for (size_t at = mesh; at < mesh + len; at++)
            for (int bit = 0; bit < 8; bit++) {
                stream c = copy(&g);
                c.s[at] ^= (uint8_t)(1u << bit);
                repair(&c, at);
                int64_t off;
                char msg[600];
                int st = decode(&c, &off, msg);
                if (st == RPL_END) {
                    decoded++;
                } else {
                    assert_true(st < 0 && off >= 0);
                    says_byte_once(msg, off);
                    refused++;
                    invalid += strstr(msg, "HIER: level") != NULL;
                }
                free(c.s);
            }
        print_message("# %s: %u MESH flips refused (%u by the hierarchy's validation), %u "
                      "decoded\n", names[i], refused, invalid, decoded);
        assert_true(invalid > 0);
        free(g.s);
    }
}

/* The reproducers (../shared/repro), when present: refused with the exact byte. */
static void test_reproducers(void **state)
{
    (void)state;
    const char *data = test_shared_data();
    if (!data)
        skip();
    char dir[4096];
    snprintf(dir, sizeof dir, "%s/../repro", data);
    static const struct {
        const char *file;
        int code;
        int64_t at;
        const char *needle;
    } cases[] = {
        {"sweep_overflow_small_golden_v1.rpl", RPL_ERR_FORMAT, 266,
         "HIER: level 0 vertex 3 (input vertex 3) is odd, but it is non-manifold in the input"},
        {"sweep_overflow_meshflip.rpl", RPL_ERR_FORMAT, 5067,
         "HIER: level 0 vertex 419 (input vertex 419) is odd"},
        {"bomb_2475B_16Mverts.rpl", RPL_ERR_LIMIT, 20,
         "16777216 vertices and 33554432 triangles: decoding needs up to"},
        {"cli_exit0_no_end_chunk.rpl", RPL_ERR_TRUNCATED, 14463, "before its END chunk"},
        {"cli_exit0_cut_1_byte.rpl", RPL_ERR_TRUNCATED, 14474, "before its END chunk"},
        {"cli_exit0_bad_end_tag.rpl", RPL_ERR_UNSUPPORTED, 14463, "unknown required chunk 'XND '"},
        {"cli_exit0_trailing_garbage.rpl", RPL_ERR_FORMAT, 14475, "trailing bytes after the END"},
    };
    unsigned found = 0;
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        char *path = test_join(dir, cases[i].file);
        stream s;
        s.s = test_read_file(path, &s.n);
        free(path);
        if (!s.s)
            continue;
        found++;
        expect(&s, cases[i].code, cases[i].at, cases[i].needle, cases[i].file);
        free(s.s);
    }
    if (!found)
        skip();
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_field_offsets),
        cmocka_unit_test(test_block_offsets),
        cmocka_unit_test(test_hierarchy_sources),
        cmocka_unit_test(test_mesh_flips),
        cmocka_unit_test(test_reproducers),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
