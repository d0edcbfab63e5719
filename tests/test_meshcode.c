/* The coded MESH payload (common/meshcode.h, common/meshtrav.h, encode/payload_write.h):
 * exact round trips of many meshes in every order the writer offers — the synthetic shapes,
 * the same with their vertex ids, triangle order and corner rotations shuffled, and hostile
 * structures (pinched vertices, edges with three or more triangles, inconsistent winding,
 * repeated corners, duplicate triangles, unreferenced vertices, a vertex in 300 triangles, a
 * random triangle soup) — with texture coordinates (decimal and arbitrary float values,
 * unreferenced ones, seams) and polygon marks; every prefix fails; bit flips fail or decode
 * to a structure that holds; the writer is deterministic. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/encoder.h>
#include <ripple/io.h>

#include "common/payload_mesh.h"
#include "common/trisets.h"
#include "encode/payload_write.h"
#include "support.h"
#include "synth.h"

static uint64_t rng_state;

static uint32_t rnd(uint32_t n)
{
    rng_state = rng_state * 6364136223846793005ull + 1442695040888963407ull;
    return n ? (uint32_t)((rng_state >> 33) % n) : 0;
}

static int read_copy(rpl_stream_mesh *m, const uint8_t *p, size_t n, rpl_diag *d)
{
    uint8_t *q = malloc(n ? n : 1);
    assert_non_null(q);
    memcpy(q, p, n);
    int st = rpl_payload_mesh_read(m, NULL, q, n, NULL, d);
    free(q);
    return st;
}

/* A mesh owned by the test (rpl_mesh_free() releases it). */
static void mesh_alloc(rpl_mesh *m, uint32_t nv, uint32_t nt)
{
    memset(m, 0, sizeof *m);
    m->nverts = nv;
    m->ntris = nt;
    m->npolys = nt;
    m->tris = malloc(sizeof(uint32_t) * (3 * (size_t)nt + 1));
    assert_non_null(m->tris);
}

static void mesh_copy(rpl_mesh *dst, const rpl_mesh *src)
{
    mesh_alloc(dst, src->nverts, src->ntris);
    memcpy(dst->tris, src->tris, sizeof(uint32_t) * 3 * (size_t)src->ntris);
}

/* Texture coordinates: nuvs values (decimal with 6 digits, or arbitrary float bits), every
 * corner one of them; vertices get 1 .. 3 of their own (seams), some uvs unreferenced. */
static void add_uvs(rpl_mesh *m, int decimal)
{
    const uint32_t nv = m->nverts, nt = m->ntris;
    uint32_t per = 3, nuvs = per * (nv ? nv : 1) + 5;
    if (nuvs > 3 * nt) /* a stream carries at most 3 a triangle */
        nuvs = 3 * nt;
    m->nuvs = nuvs;
    m->uvs = malloc(sizeof(float) * 2 * nuvs);
    m->tri_uvs = malloc(sizeof(uint32_t) * (3 * (size_t)nt + 1));
    assert_non_null(m->uvs);
    assert_non_null(m->tri_uvs);
    for (uint32_t i = 0; i < 2 * nuvs; i++) {
        if (decimal) {
            m->uvs[i] = (float)((double)(int32_t)(rnd(2000001) - 1000000) / 1e6);
        } else {
            uint32_t b;
            do
                b = rnd(0xffffffffu) ^ (rnd(2) << 31);
            while (((b >> 23) & 0xff) == 0xff); /* finite */
            memcpy(&m->uvs[i], &b, 4);
        }
    }
    for (size_t c = 0; c < 3 * (size_t)nt; c++) {
        uint32_t v = m->tris[c];
        uint32_t own = per * v + (rnd(4) == 0 ? rnd(per) : 0);
        m->tri_uvs[c] = rnd(8) == 0 || own >= nuvs ? rnd(nuvs) : own;
    }
}

static void add_polygons(rpl_mesh *m)
{
    m->poly_start = malloc(m->ntris ? m->ntris : 1);
    assert_non_null(m->poly_start);
    uint32_t faces = 0, fanned = 0;
    for (uint32_t t = 0; t < m->ntris; t++) {
        m->poly_start[t] = t == 0 || rnd(3) != 0;
        if (m->poly_start[t])
            faces++;
        else if (m->poly_start[t - 1])
            fanned++;
    }
    m->npolys = faces;
    m->nfanned = fanned;
}

static int cmp_tri(const void *a, const void *b)
{
    const uint32_t *x = a, *y = b;
    for (int i = 0; i < 3; i++)
        if (x[i] != y[i])
            return x[i] < y[i] ? -1 : 1;
    return 0;
}

/* Triangles (through ids when not NULL) with each corner's uv appended, rotation-invariant,
 * sorted: two meshes are the same up to triangle order and rotation iff these are equal. */
static uint32_t *signature(const rpl_mesh *m, const uint32_t *ids)
{
    const uint32_t nt = m->ntris;
    uint32_t *s = malloc(sizeof(uint32_t) * 6 * (nt + 1));
    assert_non_null(s);
    for (uint32_t t = 0; t < nt; t++) {
        uint32_t v[3];
        for (int c = 0; c < 3; c++)
            v[c] = ids ? ids[m->tris[3 * t + c]] : m->tris[3 * t + c];
        /* rotation-invariant: (v, uv) rotated together to start at the smallest id (the
         * winding kept) */
        const unsigned k = rpl_tri_first_corner(v);
        for (int c = 0; c < 3; c++) {
            s[6 * t + c] = v[(k + c) % 3];
            s[6 * t + 3 + c] = m->tri_uvs ? m->tri_uvs[3 * t + (k + c) % 3] : 0;
        }
    }
    qsort(s, nt, 6 * sizeof(uint32_t), cmp_tri);
    return s;
}

/* Round trip of m in `order`: exact for KEEP, the same triangles otherwise. */
static size_t check_order(const rpl_mesh *m, unsigned order)
{
    uint8_t *p = NULL, *p2 = NULL;
    size_t n = 0, n2 = 0;
    rpl_stream_mesh enc, dec;
    int st = rpl_payload_mesh_write(m, order, &p, &n, &enc);
    if (st)
        fail_msg("write (order %u): %s", order, rpl_strerror(st));
    assert_int_equal(rpl_payload_mesh_write(m, order, &p2, &n2, NULL), RPL_OK);
    assert_int_equal(n, n2); /* deterministic */
    assert_memory_equal(p, p2, n);
    free(p2);
    rpl_diag d;
    st = read_copy(&dec, p, n, &d);
    if (st)
        fail_msg("read (order %u, flags 0x%02x): %s", order, p[8], d.message);
    const rpl_mesh *o = &dec.mesh;
    assert_int_equal(o->nverts, m->nverts);
    assert_int_equal(o->ntris, m->ntris);
    const int has_uv = m->tri_uvs != NULL;
    assert_int_equal(o->tri_uvs != NULL, has_uv);
    if (has_uv) {
        assert_int_equal(o->nuvs, m->nuvs);
        assert_memory_equal(o->uvs, m->uvs, sizeof(float) * 2 * m->nuvs); /* bit exact */
    }
    const uint8_t f = p[8];
    if (!(f & RPL_MESH_FLAG_RENUMBERED)) {
        assert_null(dec.vertex_ids);
        assert_null(enc.vertex_ids);
    } else {
        /* the encoder's map always; the stream's when it carries it */
        assert_non_null(enc.vertex_ids);
        if (f & RPL_MESH_FLAG_LABELS)
            assert_memory_equal(dec.vertex_ids, enc.vertex_ids, 4 * (size_t)m->nverts);
        else
            assert_null(dec.vertex_ids);
        uint8_t *seen = calloc(m->nverts + 1, 1);
        for (uint32_t v = 0; v < m->nverts; v++) {
            assert_true(enc.vertex_ids[v] < m->nverts);
            assert_false(seen[enc.vertex_ids[v]]);
            seen[enc.vertex_ids[v]] = 1;
        }
        free(seen);
    }
    if (order == RPL_MESH_ORDER_KEEP || (f & RPL_MESH_FLAG_ORDER) || f == 0) {
        assert_memory_equal(o->tris, m->tris, 12 * (size_t)m->ntris);
        if (has_uv)
            assert_memory_equal(o->tri_uvs, m->tri_uvs, 12 * (size_t)m->ntris);
        if (m->poly_start && (f & RPL_MESH_FLAG_POLYGONS)) {
            assert_non_null(o->poly_start);
            assert_memory_equal(o->poly_start + 1, m->poly_start + 1, m->ntris - 1);
        }
    } else {
        uint32_t *a = signature(m, NULL);
        uint32_t *b = signature(o, enc.vertex_ids);
        assert_memory_equal(a, b, sizeof(uint32_t) * 6 * m->ntris);
        free(a);
        free(b);
    }
    if (m->nfanned && (f & RPL_MESH_FLAG_POLYGONS)) {
        assert_int_equal(o->npolys, m->npolys);
        assert_int_equal(o->nfanned, m->nfanned);
    }
    /* the writer's view is the decoder's */
    assert_memory_equal(enc.mesh.tris, o->tris, 12 * (size_t)m->ntris);
    rpl_stream_mesh_free(&enc);
    rpl_stream_mesh_free(&dec);
    free(p);
    return n;
}

static void check_all_orders(const rpl_mesh *m, const char *what)
{
    size_t n[4];
    for (unsigned o = 0; o < 4; o++)
        n[o] = check_order(m, o);
    /* allowing more never costs more */
    assert_true(n[1] <= n[0] && n[2] <= n[1] && n[3] <= n[2]);
    /* auto (the default) writes KEEP's bytes when a face was fanned (its polygons travel only
     * with the triangle order), else VERTICES' bytes */
    int fanned = 0;
    for (uint32_t t = 1; m->poly_start && t < m->ntris; t++)
        fanned |= !m->poly_start[t];
    uint8_t *pa, *pb;
    size_t na, nb;
    assert_int_equal(rpl_payload_mesh_write(m, RPL_MESH_ORDER_AUTO, &pa, &na, NULL), RPL_OK);
    assert_int_equal(rpl_payload_mesh_write(m, fanned ? RPL_MESH_ORDER_KEEP
                                                      : RPL_MESH_ORDER_VERTICES,
                                            &pb, &nb, NULL),
                     RPL_OK);
    assert_int_equal(na, nb);
    assert_memory_equal(pa, pb, na);
    free(pa);
    free(pb);
    if (what)
        print_message("# %-28s V %5u T %5u: %6zu %6zu %6zu %6zu bytes\n", what, m->nverts,
                      m->ntris, n[0], n[1], n[2], n[3]);
}

/* m, its vertex ids permuted, triangles shuffled and rotated. */
static void shuffled(const rpl_mesh *m, rpl_mesh *out)
{
    mesh_copy(out, m);
    uint32_t *perm = malloc(sizeof(uint32_t) * (m->nverts + 1));
    for (uint32_t v = 0; v < m->nverts; v++)
        perm[v] = v;
    for (uint32_t v = m->nverts; v > 1; v--) {
        uint32_t j = rnd(v), t = perm[v - 1];
        perm[v - 1] = perm[j];
        perm[j] = t;
    }
    for (uint32_t t = m->ntris; t > 1; t--) {
        uint32_t j = rnd(t), tmp[3];
        memcpy(tmp, out->tris + 3 * (t - 1), 12);
        memcpy(out->tris + 3 * (t - 1), out->tris + 3 * j, 12);
        memcpy(out->tris + 3 * j, tmp, 12);
    }
    for (uint32_t t = 0; t < m->ntris; t++) {
        uint32_t k = rnd(3), v[3];
        for (int c = 0; c < 3; c++)
            v[c] = perm[out->tris[3 * t + (k + c) % 3]];
        memcpy(out->tris + 3 * t, v, 12);
    }
    free(perm);
}

static void test_synthetic(void **state)
{
    (void)state;
    rng_state = 1;
    for (int w = 0; w < 4; w++) {
        rpl_anim a;
        int st = w == 0   ? synth_grid(&a, 12, 9, 1)
                 : w == 1 ? synth_sphere(&a, 8, 12, 1)
                 : w == 2 ? synth_two_components(&a, 6, 1)
                          : synth_morph(&a, 10, 14, 1);
        assert_int_equal(st, RPL_OK);
        const char *names[] = {"grid 12x9 (uvs)", "sphere 8x12", "grid + sphere", "morph"};
        check_all_orders(&a.mesh, names[w]);
        rpl_mesh s;
        shuffled(&a.mesh, &s);
        check_all_orders(&s, "  shuffled");
        add_uvs(&s, w & 1);
        add_polygons(&s);
        check_all_orders(&s, "  + uvs, polygons");
        rpl_mesh_free(&s);
        rpl_anim_free(&a);
    }
}

/* Hand-made structures, each with and without uvs / polygons, and shuffled. */
static void hostile_mesh(rpl_mesh *m, int which)
{
    static const uint32_t bowtie[] = {0, 1, 2, 0, 3, 4};
    static const uint32_t nonmanifold[] = {0, 1, 2, 1, 0, 3, 0, 1, 4, 1, 0, 5, 2, 1, 5};
    static const uint32_t inconsistent[] = {0, 1, 2, 0, 1, 3, 1, 2, 3, 0, 3, 2};
    static const uint32_t degenerate[] = {0, 1, 2, 4, 4, 5, 6, 6, 6, 7, 8, 7, 2, 1, 9, 1, 1, 2};
    static const uint32_t duplicate[] = {0, 1, 2, 0, 1, 2, 0, 2, 1, 2, 1, 3, 2, 1, 3};
    static const uint32_t unref[] = {3, 5, 9, 5, 3, 11};
    const uint32_t *t = NULL;
    uint32_t nv = 0, nt = 0;
    switch (which) {
    case 0: t = bowtie, nv = 5, nt = 2; break;
    case 1: t = nonmanifold, nv = 6, nt = 5; break;
    case 2: t = inconsistent, nv = 4, nt = 4; break;
    case 3: t = degenerate, nv = 10, nt = 6; break;
    case 4: t = duplicate, nv = 4, nt = 5; break;
    case 5: t = unref, nv = 14, nt = 2; break;
    default: break;
    }
    if (t) {
        mesh_alloc(m, nv, nt);
        memcpy(m->tris, t, 12 * (size_t)nt);
        return;
    }
    if (which == 6) { /* a vertex in 300 triangles: a closed fan, then an open one on top */
        mesh_alloc(m, 302, 300);
        for (uint32_t i = 0; i < 300; i++) {
            m->tris[3 * i] = 0;
            m->tris[3 * i + 1] = 1 + i;
            m->tris[3 * i + 2] = 1 + (i + 1) % 300;
        }
        return;
    }
    if (which == 7) { /* a soup: random triangles with distinct corners */
        mesh_alloc(m, 60, 400);
        for (uint32_t i = 0; i < 400; i++) {
            uint32_t a = rnd(60), b, c;
            do
                b = rnd(60);
            while (b == a);
            do
                c = rnd(60);
            while (c == a || c == b);
            m->tris[3 * i] = a;
            m->tris[3 * i + 1] = b;
            m->tris[3 * i + 2] = c;
        }
        return;
    }
    /* 8: no triangles at all, 9: vertices but no triangles */
    mesh_alloc(m, which == 8 ? 0 : 7, 0);
}

static void test_hostile_structures(void **state)
{
    (void)state;
    rng_state = 7;
    const char *names[] = {"pinched vertex", "edge with 4 triangles", "inconsistent winding",
                           "repeated corners", "duplicate triangles", "unreferenced vertices",
                           "300-triangle fan", "triangle soup", "empty", "no triangles"};
    for (int w = 0; w < 10; w++) {
        rpl_mesh m;
        hostile_mesh(&m, w);
        check_all_orders(&m, names[w]);
        rpl_mesh s;
        shuffled(&m, &s);
        check_all_orders(&s, NULL);
        if (m.ntris) {
            add_uvs(&s, w & 1);
            add_polygons(&s);
            check_all_orders(&s, NULL);
        }
        rpl_mesh_free(&s);
        rpl_mesh_free(&m);
    }
}

/* Every prefix fails, every bit flip fails or decodes to something that holds. */
static void test_damage(void **state)
{
    (void)state;
    rng_state = 3;
    rpl_anim a;
    assert_int_equal(synth_sphere(&a, 5, 7, 1), RPL_OK);
    rpl_mesh s;
    shuffled(&a.mesh, &s);
    add_uvs(&s, 1);
    add_polygons(&s);
    for (unsigned order = 0; order < 4; order++) {
        uint8_t *p;
        size_t n;
        assert_int_equal(rpl_payload_mesh_write(&s, order, &p, &n, NULL), RPL_OK);
        rpl_stream_mesh m;
        rpl_diag d;
        for (size_t k = 0; k < n; k++) {
            int st = read_copy(&m, p, k, &d);
            if (st >= 0)
                fail_msg("order %u: a prefix of %zu bytes (of %zu) decoded", order, k, n);
            assert_int_equal(d.code, st);
            assert_null(m.mesh.tris);
        }
        unsigned ok = 0, bad = 0;
        for (size_t i = 0; i < 8 * n; i++) {
            uint8_t *q = malloc(n);
            memcpy(q, p, n);
            q[i / 8] ^= (uint8_t)(1u << (i % 8));
            int st = rpl_payload_mesh_read(&m, NULL, q, n, NULL, &d);
            free(q);
            if (st) {
                assert_true(st == RPL_ERR_FORMAT || st == RPL_ERR_TRUNCATED ||
                            st == RPL_ERR_LIMIT);
                assert_true(strncmp(d.message, "MESH: ", 6) == 0);
                bad++;
                continue;
            }
            ok++;
            for (size_t c = 0; c < 3 * (size_t)m.mesh.ntris; c++) {
                assert_true(m.mesh.tris[c] < m.mesh.nverts);
                if (m.mesh.tri_uvs)
                    assert_true(m.mesh.tri_uvs[c] < m.mesh.nuvs);
            }
            if (m.vertex_ids)
                for (uint32_t v = 0; v < m.mesh.nverts; v++)
                    assert_true(m.vertex_ids[v] < m.mesh.nverts);
            rpl_stream_mesh_free(&m);
        }
        print_message("# order %u: %zu bytes, %u flips decoded, %u failed\n", order, n, ok, bad);
        assert_true(bad > ok);
        free(p);
    }
    rpl_mesh_free(&s);
    rpl_anim_free(&a);
}

/* Writer arguments and the heads a decoder refuses. */
static void test_heads(void **state)
{
    (void)state;
    uint32_t tri[3] = {0, 1, 2};
    rpl_mesh m = {.nverts = 3, .ntris = 1, .npolys = 1, .tris = tri};
    uint8_t *p;
    size_t n;
    assert_int_equal(rpl_payload_mesh_write(&m, RPL_MESH_ORDER_AUTO + 1, &p, &n, NULL),
                     RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_payload_mesh_write(NULL, 0, &p, &n, NULL), RPL_ERR_INVALID_ARG);
    m.nverts = 2;
    assert_int_equal(rpl_payload_mesh_write(&m, 0, &p, &n, NULL), RPL_ERR_RANGE);
    m.nverts = 3;
    uint32_t tuv[3] = {0, 1, 5};
    float uv[4] = {0, 0, 1, 1};
    m.tri_uvs = tuv;
    m.uvs = uv;
    m.nuvs = 2;
    assert_int_equal(rpl_payload_mesh_write(&m, 0, &p, &n, NULL), RPL_ERR_RANGE);
    tuv[2] = 1;
    assert_int_equal(rpl_payload_mesh_write(&m, 0, &p, &n, NULL), RPL_OK);
    assert_int_equal(p[8], RPL_MESH_FLAG_CODED | RPL_MESH_FLAG_ORDER | RPL_MESH_FLAG_LABELS |
                               RPL_MESH_FLAG_UVS);
    rpl_stream_mesh o;
    rpl_diag d;
    const uint8_t bad_flags[] = {0x01, 0x80, 0x02, 0x06, 0x16, 0x42};
    for (size_t i = 0; i < sizeof bad_flags; i++) {
        uint8_t save = p[8];
        p[8] = bad_flags[i];
        int st = read_copy(&o, p, n, &d);
        if (st != RPL_ERR_FORMAT || !test_diag_has(&d, "not a valid combination"))
            fail_msg("flags 0x%02x: %d %s", bad_flags[i], st, d.message);
        p[8] = save;
    }
    /* texture coordinates over the limit, before anything is allocated */
    uint8_t save[4];
    memcpy(save, p + 13, 4);
    memset(p + 13, 0xff, 4);
    assert_int_equal(read_copy(&o, p, n, &d), RPL_ERR_LIMIT);
    assert_true(test_diag_has(&d, "texture coordinates, over the limit"));
    memcpy(p + 13, save, 4);
    /* trailing bytes after the coded stream */
    uint8_t *t = malloc(n + 1);
    memcpy(t, p, n);
    t[n] = 0x5a;
    assert_int_equal(read_copy(&o, t, n + 1, &d), RPL_ERR_FORMAT);
    free(t);
    free(p);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_synthetic),
        cmocka_unit_test(test_hostile_structures),
        cmocka_unit_test(test_damage),
        cmocka_unit_test(test_heads),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
