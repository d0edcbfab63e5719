/* The MESH and HIER chunk payloads (common/payload_mesh.h, common/payload_hier.h,
 * encode/payload_write.h): round trips on synthetic meshes and, when ../shared/data exists,
 * on the shared meshes (with the measured sizes printed); every prefix fails; every single
 * bit flip fails or decodes to a structure that holds; hand-made hostile payloads (index out
 * of range, counts over the limits, trailing bytes, bad levels) fail with the right code
 * and message. Every decode reads an exact-size malloc'd copy, so ASan sees over-reads. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <zstd.h>

#include <ripple/encoder.h>
#include <ripple/io.h>

#include "common/hierarchy.h"
#include "common/payload_hier.h"
#include "common/payload_mesh.h"
#include "encode/decimate.h"
#include "encode/payload_write.h"
#include "support.h"
#include "synth.h"

static uint8_t *dup_exact(const uint8_t *p, size_t n)
{
    uint8_t *q = malloc(n ? n : 1);
    assert_non_null(q);
    if (n)
        memcpy(q, p, n);
    return q;
}

/* The stream mesh's connectivity into *m (the caller frees it with rpl_mesh_free()). */
static int mesh_read_copy(rpl_mesh *m, const uint8_t *p, size_t n, const rpl_limits *lim,
                          rpl_diag *d)
{
    uint8_t *q = dup_exact(p, n);
    rpl_stream_mesh sm;
    int st = rpl_payload_mesh_read(&sm, NULL, q, n, lim, d);
    free(q);
    *m = sm.mesh;
    free(sm.vertex_ids);
    return st;
}

/* The connectivity alone, kept as it is. */
static int write_tris(const uint32_t *tris, uint32_t ntris, uint32_t nverts, uint8_t **out,
                      size_t *size)
{
    rpl_mesh m = {.nverts = nverts, .ntris = ntris, .npolys = ntris, .tris = (uint32_t *)tris};
    return rpl_payload_mesh_write(&m, RPL_MESH_ORDER_KEEP, out, size, NULL);
}

static int hier_read_copy(rpl_hierarchy *h, const uint8_t *p, size_t n, const rpl_mesh *m,
                          rpl_diag *d)
{
    uint8_t *q = dup_exact(p, n);
    int st = rpl_payload_hier_read(h, NULL, q, n, m->tris, m->ntris, m->nverts, d);
    free(q);
    return st;
}

/* An animation's connectivity, frame 0 and hierarchy. */
typedef struct fixture {
    rpl_anim a;
    rpl_hierarchy h;
    uint8_t *mp, *hp; /* payloads */
    size_t mn, hn;
} fixture;

/* Decimation defaults, except min_vertices when not 0. */
static void fixture_build(fixture *f, uint32_t min_vertices)
{
    rpl_decimate_params p;
    rpl_decimate_default_params(&p);
    if (min_vertices)
        p.min_vertices = min_vertices;
    rpl_diag d;
    assert_int_equal(rpl_decimate(&f->h, f->a.mesh.tris, f->a.mesh.ntris, f->a.mesh.nverts,
                                  f->a.frames, &p, NULL, &d),
                     RPL_OK);
    assert_int_equal(write_tris(f->a.mesh.tris, f->a.mesh.ntris, f->a.mesh.nverts, &f->mp, &f->mn),
                     RPL_OK);
    assert_int_equal(rpl_payload_hier_write(&f->h, &f->hp, &f->hn), RPL_OK);
}

static void fixture_free(fixture *f)
{
    rpl_anim_free(&f->a);
    rpl_hierarchy_free(&f->h);
    free(f->mp);
    free(f->hp);
    memset(f, 0, sizeof *f);
}

/* Decodes both payloads and compares; deterministic writers. */
static void check_round_trip(const fixture *f)
{
    rpl_diag d;
    rpl_mesh m;
    int st = mesh_read_copy(&m, f->mp, f->mn, NULL, &d);
    if (st)
        fail_msg("%s", d.message);
    assert_int_equal(m.nverts, f->a.mesh.nverts);
    assert_int_equal(m.ntris, f->a.mesh.ntris);
    assert_memory_equal(m.tris, f->a.mesh.tris, 12 * (size_t)m.ntris);
    assert_null(m.uvs);
    rpl_hierarchy h;
    st = hier_read_copy(&h, f->hp, f->hn, &m, &d);
    if (st)
        fail_msg("%s", d.message);
    assert_true(rpl_hierarchy_equal(&h, &f->h));
    assert_int_equal(rpl_hierarchy_validate(&h, &d), RPL_OK);
    rpl_hierarchy_free(&h);

    uint8_t *p2;
    size_t n2;
    assert_int_equal(write_tris(m.tris, m.ntris, m.nverts, &p2, &n2), RPL_OK);
    assert_int_equal(n2, f->mn);
    assert_memory_equal(p2, f->mp, n2);
    free(p2);
    assert_int_equal(rpl_payload_hier_write(&f->h, &p2, &n2), RPL_OK);
    assert_int_equal(n2, f->hn);
    assert_memory_equal(p2, f->hp, n2);
    free(p2);
    rpl_mesh_free(&m);
}

static void make_synth(fixture *f, int which)
{
    memset(f, 0, sizeof *f);
    int st = which == 0   ? synth_grid(&f->a, 12, 9, 1)
             : which == 1 ? synth_sphere(&f->a, 8, 12, 1)
                          : synth_two_components(&f->a, 6, 1);
    assert_int_equal(st, RPL_OK);
    fixture_build(f, 8);
}

static void test_round_trip_synth(void **state)
{
    (void)state;
    for (int w = 0; w < 3; w++) {
        fixture f;
        make_synth(&f, w);
        assert_true(f.h.nlevels >= 2);
        check_round_trip(&f);
        fixture_free(&f);
    }
}

static void test_prefixes(void **state)
{
    (void)state;
    for (int w = 0; w < 3; w++) {
        fixture f;
        make_synth(&f, w);
        rpl_mesh m;
        rpl_diag d;
        for (size_t n = 0; n < f.mn; n++) {
            int st = mesh_read_copy(&m, f.mp, n, NULL, &d);
            if (st >= 0)
                fail_msg("MESH prefix of %zu bytes (of %zu) decoded", n, f.mn);
            assert_int_equal(d.code, st);
            assert_null(m.tris);
        }
        assert_int_equal(mesh_read_copy(&m, f.mp, f.mn, NULL, &d), RPL_OK);
        rpl_hierarchy h;
        for (size_t n = 0; n < f.hn; n++) {
            int st = hier_read_copy(&h, f.hp, n, &m, &d);
            if (st >= 0)
                fail_msg("HIER prefix of %zu bytes (of %zu) decoded", n, f.hn);
            assert_int_equal(h.nlevels, 0);
        }
        rpl_mesh_free(&m);
        fixture_free(&f);
    }
}

static void test_bit_flips(void **state)
{
    (void)state;
    for (int w = 0; w < 3; w++) {
        fixture f;
        make_synth(&f, w);
        rpl_diag d;
        rpl_mesh m, good;
        unsigned ok = 0, bad = 0;
        for (size_t i = 0; i < 8 * f.mn; i++) {
            uint8_t *q = dup_exact(f.mp, f.mn);
            q[i / 8] ^= (uint8_t)(1u << (i % 8));
            int st = mesh_read_copy(&m, q, f.mn, NULL, &d);
            free(q);
            if (st) {
                assert_true(st < 0);
                bad++;
                continue;
            }
            ok++;
            for (size_t c = 0; c < 3 * (size_t)m.ntris; c++)
                assert_true(m.tris[c] < m.nverts);
            rpl_mesh_free(&m);
        }
        assert_true(bad > 0);
        assert_int_equal(mesh_read_copy(&good, f.mp, f.mn, NULL, &d), RPL_OK);
        for (size_t i = 0; i < 8 * f.hn; i++) {
            uint8_t *q = dup_exact(f.hp, f.hn);
            q[i / 8] ^= (uint8_t)(1u << (i % 8));
            rpl_hierarchy h;
            int st = rpl_payload_hier_read(&h, NULL, q, f.hn, good.tris, good.ntris, good.nverts, &d);
            free(q);
            if (st) {
                assert_true(st < 0);
                assert_int_equal(h.nlevels, 0);
                bad++;
                continue;
            }
            ok++;
            /* A clustering that push_level accepted; topology may differ, but checking it
             * must be safe. */
            (void)rpl_hierarchy_validate(&h, &d);
            for (uint32_t k = 1; k < h.nlevels; k++)
                for (uint32_t x = 0; x < h.levels[k - 1].nverts; x++)
                    assert_true(h.levels[k - 1].parent[x] < h.levels[k].nverts);
            rpl_hierarchy_free(&h);
        }
        print_message("# synth %d: %zu + %zu payload bytes, %u flips decoded, %u failed\n", w,
                      f.mn, f.hn, ok, bad);
        rpl_mesh_free(&good);
        fixture_free(&f);
    }
}

/* ---- hand-made payloads ---------------------------------------------------------------- */

static size_t put_varint_test(uint8_t *p, uint64_t v)
{
    return rpl_put_varint(p, v);
}

/* head (or none when head_n is 0) + a zstd frame of content; malloc'd, *n bytes. */
static uint8_t *make_payload(const uint8_t *head, size_t head_n, const uint8_t *content,
                             size_t cn, size_t *n)
{
    size_t bound = ZSTD_compressBound(cn);
    uint8_t *p = malloc(head_n + bound);
    assert_non_null(p);
    memcpy(p, head, head_n);
    size_t z = ZSTD_compress(p + head_n, bound, content, cn, 3);
    assert_false(ZSTD_isError(z));
    *n = head_n + z;
    return p;
}

static void mesh_head(uint8_t *h, uint32_t nv, uint32_t nt, uint8_t flags)
{
    for (int i = 0; i < 4; i++) {
        h[i] = (uint8_t)(nv >> (8 * i));
        h[4 + i] = (uint8_t)(nt >> (8 * i));
    }
    h[8] = flags;
}

static void expect_mesh_error(const uint8_t *p, size_t n, const rpl_limits *lim, int code,
                              const char *needle)
{
    rpl_mesh m;
    rpl_diag d;
    rpl_diag_clear(&d);
    int st = mesh_read_copy(&m, p, n, lim, &d);
    if (st != code || !test_diag_has(&d, needle))
        fail_msg("expected %d '%s', got %d '%s'", code, needle, st, d.message);
    assert_null(m.tris);
}

static void test_mesh_hostile(void **state)
{
    (void)state;
    /* Two triangles (0 1 2) (0 2 3), explicit: code 0, deltas 0 1 2; code 0, 0 2 3. */
    const uint8_t idx[] = {0, 0, 2, 4, 0, 0, 4, 6};
    uint8_t head[9];
    size_t n;
    mesh_head(head, 4, 2, 0);
    uint8_t *p = make_payload(head, 9, idx, sizeof idx, &n);
    rpl_mesh m;
    rpl_diag d;
    assert_int_equal(mesh_read_copy(&m, p, n, NULL, &d), RPL_OK);
    const uint32_t want[] = {0, 1, 2, 0, 2, 3};
    assert_memory_equal(m.tris, want, sizeof want);
    rpl_mesh_free(&m);

    /* Index out of range: the same indices, 3 vertices. */
    p[0] = 3;
    expect_mesh_error(p, n, NULL, RPL_ERR_FORMAT, "triangle 1 corner 2: vertex index 3 out of range");
    p[0] = 4;
    /* Negative index. */
    {
        const uint8_t neg[] = {0, 1, 2, 4, 0, 0, 4, 6}; /* corner 0 = -1 */
        size_t n2;
        uint8_t *q = make_payload(head, 9, neg, sizeof neg, &n2);
        expect_mesh_error(q, n2, NULL, RPL_ERR_FORMAT, "triangle 0 corner 0: vertex index -1");
        free(q);
    }
    /* Edge references: triangle 1 through the newest edge (2, 0) of triangle 0 (age 0,
     * rotation 0: t = (0, 2, 2 + 1)); out of range; to an edge that does not exist yet. */
    {
        const uint8_t ref[] = {0, 0, 2, 4, 1, 2};
        size_t n2;
        uint8_t *q = make_payload(head, 9, ref, sizeof ref, &n2);
        assert_int_equal(mesh_read_copy(&m, q, n2, NULL, &d), RPL_OK);
        assert_memory_equal(m.tris, want, sizeof want);
        rpl_mesh_free(&m);
        free(q);
        const uint8_t ref_out[] = {0, 0, 2, 4, 1, 4};
        q = make_payload(head, 9, ref_out, sizeof ref_out, &n2);
        expect_mesh_error(q, n2, NULL, RPL_ERR_FORMAT, "triangle 1 corner 2: vertex index 4");
        free(q);
        const uint8_t ref_bad[] = {0, 0, 2, 4, 10, 2};
        q = make_payload(head, 9, ref_bad, sizeof ref_bad, &n2);
        expect_mesh_error(q, n2, NULL, RPL_ERR_FORMAT, "triangle 1: bad edge reference");
        free(q);
    }
    /* Counts over the limits: rejected before allocating (2^32-1 triangles would need
     * 48 GiB, so anything but RPL_ERR_LIMIT would show an attempt). */
    uint8_t big[9];
    mesh_head(big, 4, UINT32_MAX, 0);
    memcpy(p, big, 9);
    expect_mesh_error(p, n, NULL, RPL_ERR_LIMIT, "4294967295 triangles, over the limit");
    mesh_head(big, UINT32_MAX, 2, 0);
    memcpy(p, big, 9);
    expect_mesh_error(p, n, NULL, RPL_ERR_LIMIT, "4294967295 vertices, over the limit");
    rpl_limits lim;
    rpl_limits_default(&lim);
    lim.max_triangles = 1;
    memcpy(p, head, 9);
    expect_mesh_error(p, n, &lim, RPL_ERR_LIMIT, "2 triangles, over the limit of 1");
    /* More triangles than the content can hold (within limits). */
    mesh_head(big, 4, 5, 0);
    memcpy(p, big, 9);
    expect_mesh_error(p, n, NULL, RPL_ERR_FORMAT, "cannot hold 5 triangles");
    memcpy(p, head, 9);
    /* Flags: texture coordinates belong to the coded form only; reserved bits. */
    p[8] = RPL_MESH_FLAG_UVS;
    expect_mesh_error(p, n, NULL, RPL_ERR_FORMAT, "flags 0x01 are not a valid combination");
    p[8] = 0x80;
    expect_mesh_error(p, n, NULL, RPL_ERR_FORMAT, "flags 0x80 are not a valid combination");
    p[8] = 0;
    /* Trailing bytes after the frame. */
    uint8_t *t = malloc(n + 1);
    memcpy(t, p, n);
    t[n] = 0;
    expect_mesh_error(t, n + 1, NULL, RPL_ERR_FORMAT, "1 trailing bytes after the zstd frame");
    free(t);
    free(p);
    /* Trailing bytes inside the content, a non-canonical and an overlong varint. */
    {
        /* 200 vertices: up to 2 bytes per corner, so the content may be longer. */
        mesh_head(head, 200, 2, 0);
        const uint8_t extra[] = {0, 0, 2, 4, 0, 0, 4, 6, 0};
        p = make_payload(head, 9, extra, sizeof extra, &n);
        expect_mesh_error(p, n, NULL, RPL_ERR_FORMAT, "1 trailing bytes in the zstd content");
        free(p);
        const uint8_t noncanon[] = {0, 0x80, 0x00, 2, 4, 0, 0, 4, 6};
        p = make_payload(head, 9, noncanon, sizeof noncanon, &n);
        expect_mesh_error(p, n, NULL, RPL_ERR_FORMAT, "triangle 0 corner 0: non-canonical");
        free(p);
        const uint8_t overlong[] = {0, 0x82, 0x80, 0x01, 2, 4, 0, 0, 4, 6};
        p = make_payload(head, 9, overlong, sizeof overlong, &n);
        expect_mesh_error(p, n, NULL, RPL_ERR_FORMAT, "triangle 0 corner 0: overlong");
        free(p);
        const uint8_t code_overlong[] = {0x80, 0x80, 0x01, 0, 2, 4, 0, 0, 4, 6};
        p = make_payload(head, 9, code_overlong, sizeof code_overlong, &n);
        expect_mesh_error(p, n, NULL, RPL_ERR_FORMAT, "triangle 0: overlong varint");
        free(p);
    }
    /* Not a zstd frame. */
    {
        uint8_t junk[9 + 8] = {0};
        memcpy(junk, head, 9);
        expect_mesh_error(junk, sizeof junk, NULL, RPL_ERR_FORMAT, "bad zstd frame");
    }
    /* Empty mesh round trip; writer errors. */
    uint8_t *e;
    size_t en;
    assert_int_equal(write_tris(NULL, 0, 0, &e, &en), RPL_OK);
    assert_int_equal(mesh_read_copy(&m, e, en, NULL, &d), RPL_OK);
    assert_int_equal(m.ntris, 0);
    rpl_mesh_free(&m);
    free(e);
    assert_int_equal(write_tris(want, 2, 3, &e, &en), RPL_ERR_RANGE);
    assert_int_equal(write_tris(want, 2, 4, NULL, &en), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_payload_mesh_read(NULL, NULL, e, 0, NULL, &d), RPL_ERR_INVALID_ARG);
}

static void expect_hier_error(const uint8_t *p, size_t n, const rpl_mesh *m, int code,
                              const char *needle)
{
    rpl_hierarchy h;
    rpl_diag d;
    rpl_diag_clear(&d);
    int st = hier_read_copy(&h, p, n, m, &d);
    if (st != code || !test_diag_has(&d, needle))
        fail_msg("expected %d '%s', got %d '%s'", code, needle, st, d.message);
    assert_int_equal(h.nlevels, 0);
}

static void test_hier_hostile(void **state)
{
    (void)state;
    /* Quad 0 1 2 3 as two triangles; one step to two clusters {0, 1} (rep 0), {2, 3} (rep 2):
     * parents 0 0 1 1; symbols x = 0: rep at r = 0 -> 0; x = 1: parent 0 = r - 1 -> 2 +
     * zigzag(-1) = 3; x = 2: rep at r = 1 -> 0; x = 3: 3 again. */
    uint32_t tris[] = {0, 1, 2, 0, 2, 3};
    rpl_mesh m = {.nverts = 4, .ntris = 2, .tris = tris};
    uint8_t head[4] = {2, 0, 0, 0};
    const uint8_t c[] = {2, 0, 3, 0, 3};
    size_t cn = sizeof c, n;
    uint8_t *p = make_payload(head, 4, c, cn, &n);
    rpl_hierarchy h;
    rpl_diag d;
    if (hier_read_copy(&h, p, n, &m, &d))
        fail_msg("%s", d.message);
    assert_int_equal(h.nlevels, 2);
    assert_int_equal(h.levels[1].nverts, 2);
    assert_int_equal(h.levels[1].rep[1], 2);
    uint8_t *w;
    size_t wn;
    assert_int_equal(rpl_payload_hier_write(&h, &w, &wn), RPL_OK);
    rpl_hierarchy h2;
    assert_int_equal(hier_read_copy(&h2, w, wn, &m, &d), RPL_OK);
    assert_true(rpl_hierarchy_equal(&h, &h2));
    rpl_hierarchy_free(&h2);
    rpl_hierarchy_free(&h);
    free(w);

    /* Trailing bytes after the frame. */
    uint8_t *t = malloc(n + 3);
    memcpy(t, p, n);
    memset(t + n, 0, 3);
    expect_hier_error(t, n + 3, &m, RPL_ERR_FORMAT, "3 trailing bytes after the zstd frame");
    free(t);
    free(p);
    /* Level counts. */
    uint8_t bad_head[4] = {0, 0, 0, 0};
    p = make_payload(bad_head, 4, c, cn, &n);
    expect_hier_error(p, n, &m, RPL_ERR_FORMAT, "level count 0");
    p[0] = RPL_HIER_MAX_LEVELS + 1;
    expect_hier_error(p, n, &m, RPL_ERR_FORMAT, "level count 65");
    p[0] = 3; /* a second step is missing */
    expect_hier_error(p, n, &m, RPL_ERR_TRUNCATED, "level 2 vertex 0: level size");
    free(p);
    /* Variants of the content: each is c with one change. */
    struct {
        uint8_t content[16];
        size_t n;
        const char *needle;
    } cases[] = {
        {{4, 0, 3, 0, 3}, 5, "level 1 has 4 vertices"},
        {{0, 0, 3, 0, 3}, 5, "level 1 has 0 vertices"},
        {{2, 0, 3, 2, 3}, 5, "level 0 vertex 2: parent 2 out of range"},
        {{2, 3, 3, 0, 3}, 5, "level 0 vertex 0: parent -1 out of range"},
        {{2, 0, 3, 1, 1}, 5, "level 1: 2 clusters but 1 representatives"},
        {{2, 0, 3, 0, 3, 0}, 6, "trailing bytes in the zstd content"},
        {{2, 0, 3, 0, 0x80, 0}, 6, "level 0 vertex 3: parent: bad varint"},
        {{2, 0, 3, 0, 0x80, 0x80, 0x80, 0x80, 0x80, 0}, 10, "longer than 5 bytes"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        p = make_payload(head, 4, cases[i].content, cases[i].n, &n);
        expect_hier_error(p, n, &m, RPL_ERR_FORMAT, cases[i].needle);
        free(p);
    }
    /* The symbols cannot give a cluster two representatives (a representative has parent
     * r, which then moves on), so only the count check above applies. */
    /* No frame at all. */
    expect_hier_error(head, 4, &m, RPL_ERR_TRUNCATED, "zstd frame ends early");
    /* One level: an empty frame. */
    uint8_t one[4] = {1, 0, 0, 0};
    p = make_payload(one, 4, NULL, 0, &n);
    assert_int_equal(hier_read_copy(&h, p, n, &m, &d), RPL_OK);
    assert_int_equal(h.nlevels, 1);
    rpl_hierarchy_free(&h);
    free(p);
    /* Writer argument errors. */
    assert_int_equal(rpl_payload_hier_write(NULL, &w, &wn), RPL_ERR_INVALID_ARG);
}

/* ---- the shared meshes ------------------------------------------------------------------ */

static const char *const SEQUENCES[] = {"chicken-crossing", "cloth-drape", "cloth-flag", "dance",
                                        "elastic-cow",      "horse-gallop", "walking-cat"};

static void test_shared_meshes(void **state)
{
    (void)state;
    const char *root = test_shared_data();
    if (!root)
        skip();
    int found = 0;
    for (size_t i = 0; i < sizeof SEQUENCES / sizeof *SEQUENCES; i++) {
        char path[4200];
        snprintf(path, sizeof path, "%s/%s/mesh.obj", root, SEQUENCES[i]);
        FILE *fp = fopen(path, "rb");
        if (!fp)
            continue;
        fclose(fp);
        found++;
        fixture f;
        memset(&f, 0, sizeof f);
        rpl_diag d;
        if (rpl_anim_load(&f.a, path, NULL, &d))
            fail_msg("%s", d.message);
        fixture_build(&f, 0);
        check_round_trip(&f);
        uint8_t *raw;
        size_t rawn;
        assert_int_equal(rpl_hierarchy_serialize(&f.h, &raw, &rawn), RPL_OK);
        double v = f.a.mesh.nverts;
        print_message("# %-16s V=%u T=%u L=%u MESH %zu B = %.2f bpv (raw 12 B/tri = %.1f "
                      "bpv) | HIER %zu B = %.3f bpv (compact form %zu B = %.1f bpv)\n",
                      SEQUENCES[i], f.a.mesh.nverts, f.a.mesh.ntris, f.h.nlevels, f.mn,
                      8.0 * (double)f.mn / v, 96.0 * f.a.mesh.ntris / v, f.hn,
                      8.0 * (double)f.hn / v, rawn, 8.0 * (double)rawn / v);
        free(raw);
        fixture_free(&f);
    }
    if (!found)
        skip();
}

int main(void)
{
    (void)put_varint_test;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip_synth), cmocka_unit_test(test_prefixes),
        cmocka_unit_test(test_bit_flips),        cmocka_unit_test(test_mesh_hostile),
        cmocka_unit_test(test_hier_hostile),     cmocka_unit_test(test_shared_meshes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
