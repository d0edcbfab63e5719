/* The io module: round trips of every format bit for bit, OBJ parsing features, the
 * mesh-finding rule, sequences, atomic writers, streaming, and bad input of every kind (each
 * case checks the status code and that the message names the file and the place). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <ripple/io.h>

#include "io/cache.h"
#include "io/number.h"
#include "io/obj.h"
#include "support.h"
#include "synth.h"

/* ---- helpers ---------------------------------------------------------------------------- */

static char *path_in(const char *dir, const char *name)
{
    char *p = test_join(dir, name);
    assert_non_null(p);
    return p;
}

static void write_text(const char *dir, const char *name, const char *text)
{
    char *p = path_in(dir, name);
    assert_int_equal(test_write_text(p, text), 0);
    free(p);
}

static void write_bytes(const char *dir, const char *name, const void *data, size_t n)
{
    char *p = path_in(dir, name);
    assert_int_equal(test_write_file(p, data, n), 0);
    free(p);
}

/* Names in dir, sorted, joined by ' ' (for "nothing else is left" checks). */
static void list_dir(const char *dir, char *out, size_t cap)
{
    char *names[256];
    int n = 0;
    DIR *d = opendir(dir);
    assert_non_null(d);
    struct dirent *e;
    while ((e = readdir(d)) && n < 256)
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, ".."))
            names[n++] = strdup(e->d_name);
    closedir(d);
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++)
            if (strcmp(names[j], names[i]) < 0) {
                char *t = names[i];
                names[i] = names[j];
                names[j] = t;
            }
    out[0] = '\0';
    for (int i = 0; i < n; i++) {
        size_t k = strlen(out);
        snprintf(out + k, cap - k, "%s%s", i ? " " : "", names[i]);
        free(names[i]);
    }
}

static void assert_mesh_equal(const rpl_mesh *a, const rpl_mesh *b, int uvs)
{
    assert_int_equal(a->nverts, b->nverts);
    assert_int_equal(a->ntris, b->ntris);
    assert_memory_equal(a->tris, b->tris, sizeof(uint32_t) * 3 * a->ntris);
    if (uvs) {
        assert_int_equal(a->nuvs, b->nuvs);
        assert_non_null(b->uvs);
        assert_non_null(b->tri_uvs);
        assert_memory_equal(a->uvs, b->uvs, sizeof(float) * 2 * a->nuvs);
        assert_memory_equal(a->tri_uvs, b->tri_uvs, sizeof(uint32_t) * 3 * a->ntris);
    }
}

static void assert_frames_equal(const rpl_anim *a, const rpl_anim *b)
{
    assert_int_equal(a->nframes, b->nframes);
    /* memcmp: bit for bit, so -0.0 and 0.0 differ */
    assert_memory_equal(a->frames, b->frames, sizeof(float) * 3 * a->mesh.nverts * a->nframes);
}

/* Expects rpl_anim_load(path) to fail with code and a message holding every needle. */
static void expect_load_fail(const char *path, const rpl_read_opts *o, int code,
                             const char *n1, const char *n2, const char *n3)
{
    rpl_anim a;
    rpl_diag d;
    rpl_diag_clear(&d);
    int st = rpl_anim_load(&a, path, o, &d);
    if (st != code || (n1 && !test_diag_has(&d, n1)) || (n2 && !test_diag_has(&d, n2)) ||
        (n3 && !test_diag_has(&d, n3)))
        print_error("load %s: status %d (want %d), message: %s\n", path, st, code, d.message);
    assert_int_equal(st, code);
    assert_int_equal(d.code, code);
    if (n1)
        assert_true(test_diag_has(&d, n1));
    if (n2)
        assert_true(test_diag_has(&d, n2));
    if (n3)
        assert_true(test_diag_has(&d, n3));
    assert_null(a.frames);
}

/* A PC2 file in memory: header + frames of (f * 1000 + 3v + c) values. */
static uint8_t *make_pc2(int32_t points, int32_t samples, uint32_t real_frames, size_t *len)
{
    size_t n = 32 + 12 * (size_t)points * real_frames;
    uint8_t *b = malloc(n);
    assert_non_null(b);
    rpl_cache_write_head(RPL_FORMAT_PC2, (uint32_t)points, (uint32_t)samples, 0.0, b);
    for (uint32_t f = 0; f < real_frames; f++)
        for (int32_t i = 0; i < 3 * points; i++) {
            float v = (float)(f * 1000 + (uint32_t)i);
            uint32_t u;
            memcpy(&u, &v, 4);
            rpl_store_le32(b + 32 + 4 * ((size_t)f * 3 * points + (size_t)i), u);
        }
    *len = n;
    return b;
}

/* An MDD in memory with times f / 25 and, when rest, a rest frame of -1s first. */
static uint8_t *make_mdd(int32_t frames, int32_t points, uint32_t real_frames, int rest,
                         size_t *len)
{
    size_t hdr = 8 + 4 * (size_t)frames;
    size_t n = hdr + 12 * (size_t)points * (real_frames + (rest ? 1 : 0));
    uint8_t *b = malloc(n);
    assert_non_null(b);
    rpl_store_be32(b, (uint32_t)frames);
    rpl_store_be32(b + 4, (uint32_t)points);
    for (int32_t f = 0; f < frames; f++) {
        float t = rpl_mdd_time(0.0, 25.0, (uint32_t)f);
        uint32_t u;
        memcpy(&u, &t, 4);
        rpl_store_be32(b + 8 + 4 * (size_t)f, u);
    }
    uint8_t *p = b + hdr;
    if (rest)
        for (int32_t i = 0; i < 3 * points; i++, p += 4) {
            float v = -1.0f;
            uint32_t u;
            memcpy(&u, &v, 4);
            rpl_store_be32(p, u);
        }
    for (uint32_t f = 0; f < real_frames; f++)
        for (int32_t i = 0; i < 3 * points; i++, p += 4) {
            float v = (float)(f * 1000 + (uint32_t)i);
            uint32_t u;
            memcpy(&u, &v, 4);
            rpl_store_be32(p, u);
        }
    *len = n;
    return b;
}

/* A connectivity OBJ of n vertices (a triangle fan) as text. */
static void write_fan_obj(const char *dir, const char *name, int n)
{
    char buf[8192] = "";
    for (int i = 0; i < n; i++) {
        size_t k = strlen(buf);
        snprintf(buf + k, sizeof buf - k, "v %d 0 0\n", i);
    }
    for (int i = 2; i < n; i++) {
        size_t k = strlen(buf);
        snprintf(buf + k, sizeof buf - k, "f 1 %d %d\n", i, i + 1);
    }
    write_text(dir, name, buf);
}

/* ---- round trips ------------------------------------------------------------------------ */

static void test_roundtrip_obj_single(void **state)
{
    (void)state;
    char *dir = test_scratch_dir("rt_obj_single");
    char *p = path_in(dir, "grid.obj");
    rpl_anim a, b;
    assert_int_equal(synth_grid(&a, 5, 4, 1), RPL_OK);
    rpl_diag d;
    assert_int_equal(rpl_anim_save(&a, p, NULL, &d), RPL_OK);
    assert_int_equal(rpl_anim_load(&b, p, NULL, &d), RPL_OK);
    assert_mesh_equal(&a.mesh, &b.mesh, 1);
    assert_int_equal(b.mesh.npolys, a.mesh.ntris);
    assert_int_equal(b.mesh.nfanned, 0);
    assert_frames_equal(&a, &b);
    rpl_anim_free(&a);
    rpl_anim_free(&b);
    free(p);
    free(dir);
}

static void test_roundtrip_obj_pattern(void **state)
{
    (void)state;
    char *dir = test_scratch_dir("rt_obj_pattern");
    char *p = path_in(dir, "f_%03d.obj");
    rpl_anim a, b;
    assert_int_equal(synth_sphere(&a, 5, 7, 12), RPL_OK);
    rpl_diag d;
    assert_int_equal(rpl_anim_save(&a, p, NULL, &d), RPL_OK);
    char names[4096];
    list_dir(dir, names, sizeof names);
    assert_string_equal(names, "f_000.obj f_001.obj f_002.obj f_003.obj f_004.obj f_005.obj "
                               "f_006.obj f_007.obj f_008.obj f_009.obj f_010.obj f_011.obj");
    assert_int_equal(rpl_anim_load(&b, p, NULL, &d), RPL_OK);
    assert_mesh_equal(&a.mesh, &b.mesh, 0);
    assert_null(b.mesh.tri_uvs);
    assert_frames_equal(&a, &b);
    rpl_anim_free(&b);
    /* the directory reads the same */
    assert_int_equal(rpl_anim_load(&b, dir, NULL, &d), RPL_OK);
    assert_frames_equal(&a, &b);
    rpl_anim_free(&a);
    rpl_anim_free(&b);
    free(p);
    free(dir);
}

static void test_roundtrip_obj_dir(void **state)
{
    (void)state;
    char *dir = test_scratch_dir("rt_obj_dir");
    rpl_anim a, b;
    assert_int_equal(synth_grid(&a, 3, 3, 4), RPL_OK);
    rpl_diag d;
    assert_int_equal(rpl_anim_save(&a, dir, NULL, &d), RPL_OK);
    char names[1024];
    list_dir(dir, names, sizeof names);
    assert_string_equal(names, "frame_0000.obj frame_0001.obj frame_0002.obj frame_0003.obj");
    assert_int_equal(rpl_anim_load(&b, dir, NULL, &d), RPL_OK);
    assert_mesh_equal(&a.mesh, &b.mesh, 1);
    assert_frames_equal(&a, &b);
    rpl_reader *r;
    assert_int_equal(rpl_reader_open(&r, dir, NULL, &d), RPL_OK);
    rpl_anim_info info;
    rpl_reader_info(r, &info);
    assert_int_equal(info.format, RPL_FORMAT_OBJ);
    assert_int_equal(info.nfiles, 4);
    assert_int_equal(info.nframes, 4);
    assert_non_null(strstr(info.mesh_path, "frame_0000.obj"));
    rpl_reader_close(&r);
    assert_null(r);
    rpl_anim_free(&a);
    rpl_anim_free(&b);
    free(dir);
}

static void roundtrip_cache(const char *name, const char *ext, rpl_format fmt)
{
    char *dir = test_scratch_dir(name);
    char file[64];
    snprintf(file, sizeof file, "anim%s", ext);
    char *p = path_in(dir, file), *m = path_in(dir, "anim.obj");
    rpl_anim a, b;
    assert_int_equal(synth_two_components(&a, 4, 9), RPL_OK);
    rpl_diag d;
    assert_int_equal(rpl_anim_save(&a, p, NULL, &d), RPL_OK);
    assert_int_equal(rpl_obj_write_mesh(m, &a.mesh, a.frames, 0, &d), RPL_OK);
    assert_int_equal(rpl_anim_load(&b, p, NULL, &d), RPL_OK);
    assert_mesh_equal(&a.mesh, &b.mesh, 0);
    assert_frames_equal(&a, &b);
    rpl_reader *r;
    assert_int_equal(rpl_reader_open(&r, p, NULL, &d), RPL_OK);
    rpl_anim_info info;
    rpl_reader_info(r, &info);
    assert_int_equal(info.format, fmt);
    assert_int_equal(info.nframes, 9);
    assert_int_equal(info.mdd_rest_frame, 0);
    assert_string_equal(info.mesh_path, m);
    if (fmt == RPL_FORMAT_MDD)
        assert_true(info.frame_rate == 25.0); /* synth animations are 25 fps */
    else
        assert_true(info.frame_rate == 0.0);
    rpl_reader_close(&r);
    size_t len;
    void *bytes = test_read_file(p, &len);
    size_t hdr = fmt == RPL_FORMAT_PC2 ? 32 : 8 + 4 * 9;
    assert_int_equal(len, hdr + 12 * (size_t)a.mesh.nverts * 9);
    free(bytes);
    rpl_anim_free(&a);
    rpl_anim_free(&b);
    free(p);
    free(m);
    free(dir);
}

static void test_roundtrip_pc2(void **state)
{
    (void)state;
    roundtrip_cache("rt_pc2", ".pc2", RPL_FORMAT_PC2);
}

static void test_roundtrip_mdd(void **state)
{
    (void)state;
    roundtrip_cache("rt_mdd", ".mdd", RPL_FORMAT_MDD);
}

static void test_pc2_start_time(void **state)
{
    (void)state;
    char *dir = test_scratch_dir("pc2_start");
    char *p = path_in(dir, "a.pc2"), *m = path_in(dir, "a.obj");
    rpl_anim a;
    assert_int_equal(synth_grid(&a, 2, 2, 3), RPL_OK);
    rpl_write_opts o = {0};
    o.start_time = 12.0;
    rpl_diag d;
    assert_int_equal(rpl_anim_save(&a, p, &o, &d), RPL_OK);
    assert_int_equal(rpl_obj_write_mesh(m, &a.mesh, a.frames, 0, &d), RPL_OK);
    rpl_reader *r;
    assert_int_equal(rpl_reader_open(&r, p, NULL, &d), RPL_OK);
    rpl_anim_info info;
    rpl_reader_info(r, &info);
    assert_true(info.start_time == 12.0);
    rpl_reader_close(&r);
    rpl_anim_free(&a);
    free(p);
    free(m);
    free(dir);
}

static void test_mdd_rest_frame(void **state)
{
    (void)state;
    char *dir = test_scratch_dir("mdd_rest");
    size_t n;
    uint8_t *b = make_mdd(3, 4, 3, 1, &n);
    write_bytes(dir, "a.mdd", b, n);
    write_fan_obj(dir, "a.obj", 4);
    char *p = path_in(dir, "a.mdd");
    rpl_reader *r;
    rpl_diag d;
    assert_int_equal(rpl_reader_open(&r, p, NULL, &d), RPL_OK);
    rpl_anim_info info;
    rpl_reader_info(r, &info);
    assert_int_equal(info.mdd_rest_frame, 1);
    assert_int_equal(info.nframes, 3);
    assert_true(info.frame_rate == 25.0);
    assert_true(info.start_time == 0.0);
    float xyz[12];
    for (uint32_t f = 0; f < 3; f++) {
        assert_int_equal(rpl_reader_read_frame(r, xyz, &d), RPL_OK);
        for (int i = 0; i < 12; i++)
            assert_true(xyz[i] == (float)(f * 1000 + (uint32_t)i)); /* not the rest frame */
    }
    assert_int_equal(rpl_reader_read_frame(r, xyz, &d), RPL_END);
    rpl_reader_close(&r);
    free(b);
    free(p);
    free(dir);
}

/* Every finite float survives the OBJ text, including the extremes. */
static void test_obj_float_extremes(void **state)
{
    (void)state;
    char *dir = test_scratch_dir("obj_extremes");
    char *p = path_in(dir, "x.obj");
    rpl_anim a, b;
    assert_int_equal(synth_grid(&a, 20, 20, 1), RPL_OK);
    const float special[] = {0.0f, -0.0f, FLT_MIN, -FLT_MIN, FLT_MAX, -FLT_MAX,
                             1e-45f, -1e-45f, FLT_MIN / 3, FLT_EPSILON, 16777217.0f,
                             0.1f, 1.0f / 3.0f, 123456789.0f, 1e38f, 3.4e-39f};
    size_t ns = sizeof special / sizeof special[0];
    uint32_t s = 12345;
    for (size_t i = 0; i < 3 * (size_t)a.mesh.nverts; i++) {
        float f;
        if (i < ns) {
            f = special[i];
        } else {
            do { /* random bit patterns: every exponent, subnormals included */
                s = s * 1664525u + 1013904223u;
                uint32_t u = s ^ (s >> 13) * 2654435761u;
                memcpy(&f, &u, 4);
            } while (!isfinite(f));
        }
        a.frames[i] = f;
    }
    rpl_diag d;
    assert_int_equal(rpl_anim_save(&a, p, NULL, &d), RPL_OK);
    assert_int_equal(rpl_anim_load(&b, p, NULL, &d), RPL_OK);
    assert_frames_equal(&a, &b);
    rpl_anim_free(&a);
    rpl_anim_free(&b);
    free(p);
    free(dir);
}

/* The parser agrees with strtof (correct rounding) on %.9g, %.17g and odd spellings. */
static void test_parse_float(void **state)
{
    (void)state;
    uint32_t s = 777;
    char buf[64];
    for (int i = 0; i < 200000; i++) {
        s = s * 1664525u + 1013904223u;
        uint32_t u = s ^ (s >> 15) * 2246822519u;
        float f;
        memcpy(&f, &u, 4);
        if (!isfinite(f))
            continue;
        double dv = (double)f * (1.0 + (double)(i % 7 - 3) * 1e-9); /* near, not on, floats */
        const char *fmt = i % 3 == 0 ? "%.9g" : i % 3 == 1 ? "%.17g" : "%.12e";
        int n = snprintf(buf, sizeof buf, fmt, i % 2 ? dv : (double)f);
        float got, want = strtof(buf, NULL);
        assert_int_equal(rpl_parse_float(buf, (size_t)n, &got), RPL_NUM_OK);
        if (memcmp(&got, &want, 4))
            print_error("%s: got %a want %a\n", buf, (double)got, (double)want);
        assert_memory_equal(&got, &want, 4);
    }
    const char *ok[] = {"1", "-2.", ".5", "+3.25", "1e3", "1E-3", "000123.4500",
                        "0.000000000000000000000000000000000000000000001401298464324817",
                        "340282356779733661637539395458142568447.9999",
                        "1.00000005960464477539062500000000000000000000000000000000000001"};
    for (size_t i = 0; i < sizeof ok / sizeof ok[0]; i++) {
        float got, want = strtof(ok[i], NULL);
        assert_int_equal(rpl_parse_float(ok[i], strlen(ok[i]), &got), RPL_NUM_OK);
        assert_memory_equal(&got, &want, 4);
    }
    const char *bad[] = {"", "-", ".", "e5", "1e", "1.2.3", "1x", "0x10", "--1", "1e+"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        float got;
        assert_int_equal(rpl_parse_float(bad[i], strlen(bad[i]), &got), RPL_NUM_SYNTAX);
    }
    const char *nonfinite[] = {"nan", "-NaN", "inf", "+Infinity", "1e39", "-4e38"};
    for (size_t i = 0; i < sizeof nonfinite / sizeof nonfinite[0]; i++) {
        float got;
        assert_int_equal(rpl_parse_float(nonfinite[i], strlen(nonfinite[i]), &got),
                         RPL_NUM_NONFINITE);
    }
}

/* ---- OBJ parsing features --------------------------------------------------------------- */

static void load_text(const char *name, const char *text, rpl_anim *a)
{
    char *dir = test_scratch_dir(name);
    char *p = path_in(dir, "m.obj");
    assert_int_equal(test_write_text(p, text), 0);
    rpl_diag d;
    int st = rpl_anim_load(a, p, NULL, &d);
    if (st)
        print_error("%s\n", d.message);
    assert_int_equal(st, RPL_OK);
    free(p);
    free(dir);
}

static void test_obj_polygons(void **state)
{
    (void)state;
    rpl_anim a;
    load_text("obj_polygons",
              "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 1.5 0\nv 2 0 0\n"
              "f 1 2 3 4\n"      /* quad: 2 triangles */
              "f 1 2 3 5 4\n"    /* pentagon: 3 */
              "f 2 6 3\n",       /* triangle */
              &a);
    assert_int_equal(a.mesh.nverts, 6);
    assert_int_equal(a.mesh.npolys, 3);
    assert_int_equal(a.mesh.nfanned, 2);
    assert_int_equal(a.mesh.ntris, 6);
    const uint32_t want[] = {0, 1, 2, 0, 2, 3, 0, 1, 2, 0, 2, 4, 0, 4, 3, 1, 5, 2};
    assert_memory_equal(a.mesh.tris, want, sizeof want);
    assert_null(a.mesh.tri_uvs);
    assert_int_equal(a.nframes, 1);
    assert_true(a.frames[3 * 4] == 0.5f && a.frames[3 * 4 + 1] == 1.5f);
    rpl_anim_free(&a);
}

static void test_obj_corner_forms(void **state)
{
    (void)state;
    rpl_anim a;
    /* v/vt/vn everywhere: texture coordinates kept, per corner */
    load_text("obj_forms1",
              "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
              "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5\n"
              "vn 0 0 1\n"
              "f 1/1/1 2/2/1 3/3/1\nf 1/4 3/3 4/5\n",
              &a);
    assert_int_equal(a.mesh.ntris, 2);
    assert_int_equal(a.mesh.nuvs, 5);
    assert_non_null(a.mesh.tri_uvs);
    const uint32_t tuv[] = {0, 1, 2, 3, 2, 4};
    assert_memory_equal(a.mesh.tri_uvs, tuv, sizeof tuv);
    assert_true(a.mesh.uvs[2 * 4] == 0.5f && a.mesh.uvs[2 * 4 + 1] == 0.0f); /* v defaults 0 */
    rpl_anim_free(&a);
    /* v//vn and a corner without vt: no texture coordinates */
    load_text("obj_forms2",
              "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"
              "f 1//1 2//1 3//1\nf 1/1 3/1 4\n",
              &a);
    assert_int_equal(a.mesh.ntris, 2);
    assert_int_equal(a.mesh.nuvs, 0);
    assert_null(a.mesh.uvs);
    assert_null(a.mesh.tri_uvs);
    const uint32_t tris[] = {0, 1, 2, 0, 2, 3};
    assert_memory_equal(a.mesh.tris, tris, sizeof tris);
    rpl_anim_free(&a);
}

static void test_obj_negative_indices(void **state)
{
    (void)state;
    rpl_anim a;
    load_text("obj_negative",
              "v 0 0 0\nv 1 0 0\nv 1 1 0\nf -3 -2 -1\nv 0 1 0\nvt 0 0\nvt 1 1\n"
              "f -4/-2 -2/-1 -1/-1\n",
              &a);
    const uint32_t want[] = {0, 1, 2, 0, 2, 3};
    assert_memory_equal(a.mesh.tris, want, sizeof want);
    assert_null(a.mesh.tri_uvs); /* the first face had no vt */
    rpl_anim_free(&a);
}

static void test_obj_syntax_tolerance(void **state)
{
    (void)state;
    rpl_anim a;
    load_text("obj_syntax",
              "# a comment\r\n"
              "mtllib x.mtl\r\n"
              "o thing\r\n"
              "\r\n"
              "   \t\r\n"
              "v\t0 0 0 # trailing comment\r\n"
              "v 1 0 0 1.0\r\n"                  /* w is ignored */
              "v 1 1 0 0.5 0.5 0.5\r\n"          /* vertex colours too */
              "g group\r\ns 1\r\nusemtl m\r\nvn 0 0 1\r\nvp 0.5\r\nl 1 2\r\n"
              "  f  1  2\t3  \r\n"
              "f 3 2 1", /* no final newline */
              &a);
    assert_int_equal(a.mesh.nverts, 3);
    assert_int_equal(a.mesh.ntris, 2);
    assert_true(a.frames[3] == 1.0f && a.frames[7] == 1.0f);
    rpl_anim_free(&a);
}

/* Faces may name vertices defined later in the file. */
static void test_obj_forward_reference(void **state)
{
    (void)state;
    rpl_anim a;
    load_text("obj_forward", "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 1 1 0\n", &a);
    assert_int_equal(a.mesh.ntris, 1);
    rpl_anim_free(&a);
}

/* ---- mesh finding, sequences, ordering -------------------------------------------------- */

static void test_mesh_finding(void **state)
{
    (void)state;
    char *dir = test_scratch_dir("mesh_find");
    size_t n;
    uint8_t *b = make_pc2(4, 2, 2, &n);
    write_bytes(dir, "walk.pc2", b, n);
    char *p = path_in(dir, "walk.pc2");
    rpl_reader *r;
    rpl_diag d;
    rpl_anim_info info;

    /* no OBJ at all */
    expect_load_fail(p, NULL, RPL_ERR_IO, "walk.pc2", "walk.obj", "--mesh");

    /* the only .obj in the directory */
    write_fan_obj(dir, "other.obj", 4);
    assert_int_equal(rpl_reader_open(&r, p, NULL, &d), RPL_OK);
    rpl_reader_info(r, &info);
    assert_non_null(strstr(info.mesh_path, "other.obj"));
    assert_int_equal(rpl_reader_mesh(r)->ntris, 2);
    rpl_reader_close(&r);

    /* two: ambiguous */
    write_fan_obj(dir, "third.obj", 4);
    expect_load_fail(p, NULL, RPL_ERR_INVALID_ARG, "walk.pc2", "other.obj", "--mesh");

    /* the same base name wins */
    write_fan_obj(dir, "walk.obj", 4);
    assert_int_equal(rpl_reader_open(&r, p, NULL, &d), RPL_OK);
    rpl_reader_info(r, &info);
    assert_non_null(strstr(info.mesh_path, "walk.obj"));
    rpl_reader_close(&r);

    /* an explicit mesh wins over everything */
    char *other = path_in(dir, "third.obj");
    rpl_read_opts o = {0};
    o.mesh_path = other;
    assert_int_equal(rpl_reader_open(&r, p, &o, &d), RPL_OK);
    rpl_reader_info(r, &info);
    assert_string_equal(info.mesh_path, other);
    rpl_reader_close(&r);

    /* an explicit mesh that does not exist */
    char *nope = path_in(dir, "nope.obj");
    o.mesh_path = nope;
    expect_load_fail(p, &o, RPL_ERR_IO, "nope.obj", NULL, NULL);
    free(nope);
    free(other);
    free(b);
    free(p);
    free(dir);
}

static void test_sequence_numeric_order(void **state)
{
    (void)state;
    char *dir = test_scratch_dir("seq_order");
    const int nums[] = {10, 2, 1, 33, 100, 0};
    for (int i = 0; i < 6; i++) {
        char name[32], text[128];
        snprintf(name, sizeof name, "frame_%d.obj", nums[i]);
        snprintf(text, sizeof text, "v %d 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\n", nums[i]);
        write_text(dir, name, text);
    }
    write_text(dir, "notes.txt", "not a frame");
    rpl_anim a;
    rpl_diag d;
    char *pat = path_in(dir, "frame_%d.obj");
    const float order[] = {0, 1, 2, 10, 33, 100};
    assert_int_equal(rpl_anim_load(&a, pat, NULL, &d), RPL_OK);
    assert_int_equal(a.nframes, 6);
    for (int f = 0; f < 6; f++)
        assert_true(a.frames[9 * f] == order[f]);
    rpl_anim_free(&a);
    /* the directory: ordered by the last integer in the name */
    assert_int_equal(rpl_anim_load(&a, dir, NULL, &d), RPL_OK);
    assert_int_equal(a.nframes, 6);
    for (int f = 0; f < 6; f++)
        assert_true(a.frames[9 * f] == order[f]);
    rpl_anim_free(&a);
    free(pat);

    /* "mesh.01.obj" style names and a %02d pattern */
    char *dir2 = test_scratch_dir("seq_order2");
    for (int i = 1; i <= 12; i++) {
        char name[32], text[128];
        snprintf(name, sizeof name, "mesh.v2.%02d.obj", i);
        snprintf(text, sizeof text, "v %d 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\n", i);
        write_text(dir2, name, text);
    }
    pat = path_in(dir2, "mesh.v2.%02d.obj");
    assert_int_equal(rpl_anim_load(&a, pat, NULL, &d), RPL_OK);
    assert_int_equal(a.nframes, 12);
    for (int f = 0; f < 12; f++)
        assert_true(a.frames[9 * f] == (float)(f + 1));
    rpl_anim_free(&a);
    assert_int_equal(rpl_anim_load(&a, dir2, NULL, &d), RPL_OK);
    for (int f = 0; f < 12; f++)
        assert_true(a.frames[9 * f] == (float)(f + 1));
    rpl_anim_free(&a);
    free(pat);
    free(dir2);
    free(dir);
}

/* ---- writers ---------------------------------------------------------------------------- */

static void test_writer_overwrite(void **state)
{
    (void)state;
    char *dir = test_scratch_dir("w_overwrite");
    char *p = path_in(dir, "a.pc2");
    assert_int_equal(test_write_text(p, "old"), 0);
    rpl_anim a;
    assert_int_equal(synth_grid(&a, 2, 2, 2), RPL_OK);
    rpl_diag d;
    rpl_diag_clear(&d);
    assert_int_equal(rpl_anim_save(&a, p, NULL, &d), RPL_ERR_EXISTS);
    assert_true(test_diag_has(&d, "a.pc2"));
    size_t len;
    char *old = test_read_file(p, &len);
    assert_string_equal(old, "old"); /* untouched */
    free(old);
    rpl_write_opts o = {0};
    o.force = 1;
    assert_int_equal(rpl_anim_save(&a, p, &o, &d), RPL_OK);
    void *now = test_read_file(p, &len);
    assert_int_equal(len, 32 + 12 * 9 * 2);
    free(now);
    char names[256];
    list_dir(dir, names, sizeof names);
    assert_string_equal(names, "a.pc2");

    /* a sequence: one existing frame blocks all of it */
    char *pat = path_in(dir, "s_%d.obj");
    char *f1 = path_in(dir, "s_1.obj");
    assert_int_equal(test_write_text(f1, "old"), 0);
    rpl_diag_clear(&d);
    assert_int_equal(rpl_anim_save(&a, pat, NULL, &d), RPL_ERR_EXISTS);
    assert_true(test_diag_has(&d, "s_1.obj"));
    list_dir(dir, names, sizeof names);
    assert_string_equal(names, "a.pc2 s_1.obj");
    assert_int_equal(rpl_anim_save(&a, pat, &o, &d), RPL_OK);
    list_dir(dir, names, sizeof names);
    assert_string_equal(names, "a.pc2 s_0.obj s_1.obj");
    rpl_anim_free(&a);
    free(pat);
    free(f1);
    free(p);
    free(dir);
}

static void test_writer_abort_and_commit(void **state)
{
    (void)state;
    char *dir = test_scratch_dir("w_abort");
    rpl_anim a;
    assert_int_equal(synth_grid(&a, 2, 2, 3), RPL_OK);
    const char *outs[] = {"a.pc2", "a.mdd", "seq_%02d.obj"};
    size_t per = 3 * (size_t)a.mesh.nverts;
    char names[512];
    rpl_diag d;
    for (int k = 0; k < 3; k++) {
        char *p = path_in(dir, outs[k]);
        rpl_write_opts o = {0};
        o.nframes = 3;
        rpl_writer *w;
        /* abort after two frames: nothing left, not even temporary files */
        assert_int_equal(rpl_writer_open(&w, p, &a.mesh, &o, &d), RPL_OK);
        assert_int_equal(rpl_writer_write_frame(w, a.frames, &d), RPL_OK);
        assert_int_equal(rpl_writer_write_frame(w, a.frames + per, &d), RPL_OK);
        list_dir(dir, names, sizeof names);
        assert_true(strlen(names) > 0); /* temporaries exist meanwhile, hidden */
        assert_true(names[0] == '.');
        assert_null(strstr(names, " a"));
        assert_null(strstr(names, " s"));
        rpl_writer_abort(&w);
        assert_null(w);
        rpl_writer_abort(&w); /* NULL is fine */
        list_dir(dir, names, sizeof names);
        assert_string_equal(names, "");
        /* commit with a frame missing fails and leaves nothing */
        assert_int_equal(rpl_writer_open(&w, p, &a.mesh, &o, &d), RPL_OK);
        assert_int_equal(rpl_writer_write_frame(w, a.frames, &d), RPL_OK);
        rpl_diag_clear(&d);
        assert_int_equal(rpl_writer_commit(&w, &d), RPL_ERR_INVALID_ARG);
        assert_true(test_diag_has(&d, "1 of the 3"));
        assert_null(w);
        list_dir(dir, names, sizeof names);
        assert_string_equal(names, "");
        /* a full commit leaves exactly the outputs */
        assert_int_equal(rpl_writer_open(&w, p, &a.mesh, &o, &d), RPL_OK);
        for (int f = 0; f < 3; f++)
            assert_int_equal(rpl_writer_write_frame(w, a.frames + per * f, &d), RPL_OK);
        assert_int_equal(rpl_writer_write_frame(w, a.frames, &d), RPL_ERR_INVALID_ARG);
        assert_int_equal(rpl_writer_commit(&w, &d), RPL_OK);
        list_dir(dir, names, sizeof names);
        assert_string_equal(names, k == 0 ? "a.pc2" : k == 1 ? "a.mdd"
                                                             : "seq_00.obj seq_01.obj seq_02.obj");
        test_remove_tree(dir);
        free(test_scratch_dir("w_abort"));
        free(p);
    }
    rpl_anim_free(&a);
    free(dir);
}

static void test_writer_bad_args(void **state)
{
    (void)state;
    char *dir = test_scratch_dir("w_args");
    rpl_anim a;
    assert_int_equal(synth_grid(&a, 2, 2, 2), RPL_OK);
    rpl_diag d;
    rpl_writer *w = (rpl_writer *)&d;
    char *p = path_in(dir, "many.obj");
    /* several frames to a plain .obj name */
    rpl_diag_clear(&d);
    assert_int_equal(rpl_anim_save(&a, p, NULL, &d), RPL_ERR_INVALID_ARG);
    assert_true(test_diag_has(&d, "many.obj"));
    assert_true(test_diag_has(&d, "pattern"));
    /* unknown extension */
    char *q = path_in(dir, "x.abc");
    rpl_write_opts o = {0};
    o.nframes = 2;
    assert_int_equal(rpl_writer_open(&w, q, &a.mesh, &o, &d), RPL_ERR_INVALID_ARG);
    assert_null(w);
    assert_true(test_diag_has(&d, "x.abc"));
    /* NaN in a frame names frame and vertex, and leaves nothing */
    char *c = path_in(dir, "n.pc2");
    assert_int_equal(rpl_writer_open(&w, c, &a.mesh, &o, &d), RPL_OK);
    assert_int_equal(rpl_writer_write_frame(w, a.frames, &d), RPL_OK);
    a.frames[9 + 3 * 4 + 1] = NAN;
    rpl_diag_clear(&d);
    assert_int_equal(rpl_writer_write_frame(w, a.frames + 27, &d), RPL_OK);
    assert_int_equal(rpl_writer_commit(&w, &d), RPL_OK);
    remove(c);
    assert_int_equal(rpl_writer_open(&w, c, &a.mesh, &o, &d), RPL_OK);
    rpl_diag_clear(&d);
    assert_int_equal(rpl_writer_write_frame(w, a.frames, &d), RPL_ERR_NONFINITE);
    assert_int_equal(d.frame, 0);
    assert_int_equal(d.vertex, 7);
    assert_true(test_diag_has(&d, "frame 0, vertex 7"));
    assert_int_equal(rpl_writer_commit(&w, &d), RPL_ERR_NONFINITE);
    char names[256];
    list_dir(dir, names, sizeof names);
    assert_string_equal(names, "");
    rpl_anim_free(&a);
    free(c);
    free(q);
    free(p);
    free(dir);
}

/* ---- streaming -------------------------------------------------------------------------- */

static void stream_check(const char *path, const rpl_anim *a)
{
    rpl_reader *r;
    rpl_diag d;
    assert_int_equal(rpl_reader_open(&r, path, NULL, &d), RPL_OK);
    size_t per = 3 * (size_t)a->mesh.nverts;
    float *xyz = malloc(sizeof(float) * per);
    assert_non_null(xyz);
    for (int pass = 0; pass < 2; pass++) {
        for (uint32_t f = 0; f < a->nframes; f++) {
            assert_int_equal(rpl_reader_read_frame(r, xyz, &d), RPL_OK);
            assert_memory_equal(xyz, a->frames + per * f, sizeof(float) * per);
        }
        assert_int_equal(rpl_reader_read_frame(r, xyz, &d), RPL_END);
        assert_int_equal(rpl_reader_read_frame(r, xyz, &d), RPL_END);
        assert_int_equal(rpl_reader_rewind(r, &d), RPL_OK);
    }
    /* rewind in the middle */
    assert_int_equal(rpl_reader_read_frame(r, xyz, &d), RPL_OK);
    assert_int_equal(rpl_reader_read_frame(r, xyz, &d), RPL_OK);
    assert_int_equal(rpl_reader_rewind(r, &d), RPL_OK);
    assert_int_equal(rpl_reader_read_frame(r, xyz, &d), RPL_OK);
    assert_memory_equal(xyz, a->frames, sizeof(float) * per);
    rpl_reader_close(&r);
    rpl_reader_close(&r);
    rpl_reader_close(NULL);
    free(xyz);
}

static void test_streaming(void **state)
{
    (void)state;
    char *dir = test_scratch_dir("stream");
    rpl_anim a;
    assert_int_equal(synth_sphere(&a, 4, 5, 6), RPL_OK);
    rpl_diag d;
    const char *outs[] = {"s.pc2", "s.mdd", "f%d.obj"};
    char *m = path_in(dir, "s.obj");
    assert_int_equal(rpl_obj_write_mesh(m, &a.mesh, a.frames, 0, &d), RPL_OK);
    for (int k = 0; k < 3; k++) {
        char *p = path_in(dir, outs[k]);
        assert_int_equal(rpl_anim_save(&a, p, NULL, &d), RPL_OK);
        stream_check(p, &a);
        free(p);
    }
    free(m);
    rpl_anim_free(&a);
    free(dir);
}

static void test_format_names(void **state)
{
    (void)state;
    assert_string_equal(rpl_format_name(RPL_FORMAT_AUTO), "auto");
    assert_string_equal(rpl_format_name(RPL_FORMAT_OBJ), "obj");
    assert_string_equal(rpl_format_name(RPL_FORMAT_PC2), "pc2");
    assert_string_equal(rpl_format_name(RPL_FORMAT_MDD), "mdd");
    assert_non_null(rpl_format_name((rpl_format)99));
    /* upper-case extensions are recognised */
    char *dir = test_scratch_dir("fmt_case");
    size_t n;
    uint8_t *b = make_pc2(3, 1, 1, &n);
    write_bytes(dir, "A.PC2", b, n);
    write_fan_obj(dir, "A.OBJ", 3);
    char *p = path_in(dir, "A.PC2");
    rpl_anim a;
    rpl_diag d;
    assert_int_equal(rpl_anim_load(&a, p, NULL, &d), RPL_OK);
    assert_int_equal(a.mesh.nverts, 3);
    rpl_anim_free(&a);
    rpl_anim_free(NULL);
    free(b);
    free(p);
    free(dir);
}

/* What rpl_reader_files() and rpl_writer_targets() list, joined by ' ' (the names' last path
 * component), stopping with -7 at the stop-th name when stop > 0. */
typedef struct name_list {
    char text[4096];
    int calls, stop;
} name_list;

static int add_name(void *user, const char *file)
{
    name_list *l = user;
    const char *slash = strrchr(file, '/');
    size_t k = strlen(l->text);
    snprintf(l->text + k, sizeof l->text - k, "%s%s", k ? " " : "", slash ? slash + 1 : file);
    return ++l->calls == l->stop ? -7 : RPL_OK;
}

/* The public helpers a program uses to keep its outputs off its inputs: the format a path
 * names, the files a reader reads and a writer would create (in order, nothing created), and
 * the rest of an open reader's animation. */
static void test_reader_writer_files(void **state)
{
    (void)state;
    char *dir = test_scratch_dir("io_files");
    rpl_diag d;
    rpl_format f = RPL_FORMAT_AUTO;
    char *pat = path_in(dir, "f_%03d.obj"), *pc2 = path_in(dir, "c.pc2"),
         *obj = path_in(dir, "c.obj"), *txt = path_in(dir, "c.txt");
    assert_int_equal(rpl_format_resolve(dir, 0, &f, &d), RPL_OK);
    assert_int_equal(f, RPL_FORMAT_OBJ);
    assert_int_equal(rpl_format_resolve(pat, 1, &f, &d), RPL_OK);
    assert_int_equal(f, RPL_FORMAT_OBJ);
    assert_int_equal(rpl_format_resolve(pc2, 1, &f, &d), RPL_OK);
    assert_int_equal(f, RPL_FORMAT_PC2);
    assert_int_equal(rpl_format_resolve(pc2, 0, &f, &d), RPL_ERR_IO); /* not there yet */
    assert_non_null(strstr(d.message, "c.pc2"));
    assert_int_equal(rpl_format_resolve(txt, 1, &f, &d), RPL_ERR_INVALID_ARG);
    assert_non_null(strstr(d.message, "c.txt"));
    assert_int_equal(rpl_format_resolve(NULL, 1, &f, &d), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_format_resolve(pc2, 1, NULL, &d), RPL_ERR_INVALID_ARG);

    /* a writer's files, before any exists */
    rpl_write_opts wo;
    memset(&wo, 0, sizeof wo);
    wo.nframes = 3;
    name_list l = {"", 0, 0};
    assert_int_equal(rpl_writer_targets(pat, &wo, add_name, &l, &d), RPL_OK);
    assert_string_equal(l.text, "f_000.obj f_001.obj f_002.obj");
    l = (name_list){"", 0, 0};
    assert_int_equal(rpl_writer_targets(dir, &wo, add_name, &l, &d), RPL_OK);
    assert_string_equal(l.text, "frame_0000.obj frame_0001.obj frame_0002.obj");
    wo.mesh_path = obj;
    l = (name_list){"", 0, 0};
    assert_int_equal(rpl_writer_targets(pc2, &wo, add_name, &l, &d), RPL_OK);
    assert_string_equal(l.text, "c.pc2 c.obj");
    l = (name_list){"", 0, 2}; /* the callback's error stops the walk */
    assert_int_equal(rpl_writer_targets(pat, &wo, add_name, &l, &d), -7);
    assert_int_equal(l.calls, 2);
    assert_int_equal(rpl_writer_targets(obj, &wo, add_name, &l, &d), RPL_ERR_INVALID_ARG);
    assert_non_null(strstr(d.message, "pattern"));
    wo.format = (rpl_format)9;
    assert_int_equal(rpl_writer_targets(pc2, &wo, add_name, &l, &d), RPL_ERR_INVALID_ARG);
    wo.format = RPL_FORMAT_AUTO;
    assert_int_equal(rpl_writer_targets(NULL, &wo, add_name, &l, &d), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_writer_targets(pc2, NULL, add_name, &l, &d), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_writer_targets(pc2, &wo, NULL, &l, &d), RPL_ERR_INVALID_ARG);
    char names[4096];
    list_dir(dir, names, sizeof names);
    assert_string_equal(names, ""); /* nothing created */

    /* a reader's files, and the rest of its frames */
    rpl_anim a, b;
    assert_int_equal(synth_sphere(&a, 5, 7, 3), RPL_OK);
    assert_int_equal(rpl_anim_save(&a, pat, NULL, &d), RPL_OK);
    assert_int_equal(rpl_anim_save(&a, pc2, &wo, &d), RPL_OK);
    rpl_reader *r = NULL;
    assert_int_equal(rpl_reader_open(&r, pat, NULL, &d), RPL_OK);
    l = (name_list){"", 0, 0};
    assert_int_equal(rpl_reader_files(r, add_name, &l), RPL_OK);
    assert_string_equal(l.text, "f_000.obj f_001.obj f_002.obj");
    assert_int_equal(rpl_reader_files(r, NULL, &l), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_reader_files(NULL, add_name, &l), RPL_ERR_INVALID_ARG);
    rpl_reader_close(&r);
    assert_int_equal(rpl_reader_open(&r, pc2, NULL, &d), RPL_OK);
    l = (name_list){"", 0, 0};
    assert_int_equal(rpl_reader_files(r, add_name, &l), RPL_OK);
    assert_string_equal(l.text, "c.pc2 c.obj");
    float *first = malloc(sizeof(float) * 3 * a.mesh.nverts);
    assert_non_null(first);
    assert_int_equal(rpl_reader_read_frame(r, first, &d), RPL_OK);
    assert_int_equal(rpl_anim_read(&b, r, &d), RPL_OK); /* the frames not read yet */
    assert_int_equal(b.nframes, 2);
    assert_int_equal(b.mesh.nverts, a.mesh.nverts);
    assert_memory_equal(b.frames, a.frames + 3 * (size_t)a.mesh.nverts,
                        sizeof(float) * 6 * a.mesh.nverts);
    assert_memory_equal(first, a.frames, sizeof(float) * 3 * a.mesh.nverts);
    assert_int_equal(rpl_anim_read(NULL, r, &d), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_anim_read(&b, NULL, &d), RPL_ERR_INVALID_ARG);
    rpl_anim_free(&b);
    rpl_reader_close(&r);
    free(first);
    rpl_anim_free(&a);
    free(pat);
    free(pc2);
    free(obj);
    free(txt);
    test_remove_tree(dir);
    free(dir);
}

/* ---- bad input: each case checks the code and the place in the message ------------------ */

static void bad_obj(const char *text, int code, const char *n1, const char *n2, const char *n3)
{
    char *dir = test_scratch_dir("bad_obj");
    char *p = path_in(dir, "bad.obj");
    assert_int_equal(test_write_text(p, text), 0);
    expect_load_fail(p, NULL, code, n1, n2, n3);
    free(p);
    free(dir);
}

#define TRI3 "v 0 0 0\nv 1 0 0\nv 0 1 0\n"

static void test_bad_index_out_of_range(void **state)
{
    (void)state;
    bad_obj(TRI3 "f 1 2 4\n", RPL_ERR_RANGE, "bad.obj:4:7:", "index 4", "1..3");
    bad_obj(TRI3 "f 1 2 -4\n", RPL_ERR_RANGE, "bad.obj:4:7:", "-4", "-3..-1");
    bad_obj(TRI3 "vt 0 0\nf 1/1 2/1 3/2\n", RPL_ERR_RANGE, "bad.obj:5:11:",
            "texture coordinate index 2", NULL);
    bad_obj(TRI3 "f 1 2 99999999999999\n", RPL_ERR_RANGE, "bad.obj:4:7:", NULL, NULL);
}

static void test_bad_index_zero(void **state)
{
    (void)state;
    bad_obj(TRI3 "f 0 1 2\n", RPL_ERR_RANGE, "bad.obj:4:3:", "index 0", NULL);
}

static void test_bad_face_two_vertices(void **state)
{
    (void)state;
    bad_obj(TRI3 "f 1 2 3\nf 1 2\n", RPL_ERR_FORMAT, "bad.obj:5:1:", "at least 3", "has 2");
}

static void test_bad_vertex_two_coords(void **state)
{
    (void)state;
    bad_obj("v 0 0 0\nv 1 2\nv 0 1 0\nf 1 2 3\n", RPL_ERR_FORMAT, "bad.obj:2:1:",
            "needs 3 coordinates", "found 2");
}

static void test_bad_garbage_number(void **state)
{
    (void)state;
    bad_obj("v 0 0 0\nv 1 0 0\nv 0 1.5x 0\nf 1 2 3\n", RPL_ERR_FORMAT, "bad.obj:3:5:",
            "'1.5x'", "coordinate y");
    bad_obj(TRI3 "f 1 2 3/x\n", RPL_ERR_FORMAT, "bad.obj:4:7:", "'3/x'", NULL);
    bad_obj(TRI3 "f 1 2 3/1/1/1\n", RPL_ERR_FORMAT, "bad.obj:4:7:", NULL, NULL);
}

static void test_bad_nan_in_obj(void **state)
{
    (void)state;
    rpl_anim a;
    rpl_diag d;
    char *dir = test_scratch_dir("bad_nan_obj");
    char *p = path_in(dir, "nan.obj");
    assert_int_equal(test_write_text(p, "v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n"), 0);
    assert_int_equal(rpl_anim_load(&a, p, NULL, &d), RPL_ERR_NONFINITE);
    assert_true(test_diag_has(&d, "nan.obj:2:5:"));
    assert_true(test_diag_has(&d, "vertex 1"));
    assert_int_equal(d.line, 2);
    assert_int_equal(d.vertex, 1);
    assert_int_equal(test_write_text(p, "v 0 0 0\nv 1 1 -inf\nv 0 1 1e39\nf 1 2 3\n"), 0);
    assert_int_equal(rpl_anim_load(&a, p, NULL, &d), RPL_ERR_NONFINITE);
    assert_true(test_diag_has(&d, "nan.obj:2:7:"));
    free(p);
    free(dir);
}

static void test_bad_inf_in_pc2(void **state)
{
    (void)state;
    char *dir = test_scratch_dir("bad_inf_pc2");
    size_t n;
    uint8_t *b = make_pc2(4, 3, 3, &n);
    /* frame 2, vertex 1, y: +Inf */
    rpl_store_le32(b + 32 + 4 * (2 * 12 + 1 * 3 + 1), 0x7f800000u);
    write_bytes(dir, "a.pc2", b, n);
    write_fan_obj(dir, "a.obj", 4);
    char *p = path_in(dir, "a.pc2");
    rpl_reader *r;
    rpl_diag d;
    float xyz[12];
    assert_int_equal(rpl_reader_open(&r, p, NULL, &d), RPL_OK);
    assert_int_equal(rpl_reader_read_frame(r, xyz, &d), RPL_OK);
    assert_int_equal(rpl_reader_read_frame(r, xyz, &d), RPL_OK);
    rpl_diag_clear(&d);
    assert_int_equal(rpl_reader_read_frame(r, xyz, &d), RPL_ERR_NONFINITE);
    assert_int_equal(d.frame, 2);
    assert_int_equal(d.vertex, 1);
    assert_int_equal(d.byte, 32 + 4 * (2 * 12 + 1 * 3 + 1));
    assert_true(test_diag_has(&d, "a.pc2: byte 144 (frame 2, vertex 1)"));
    assert_true(test_diag_has(&d, "+Inf"));
    /* the error sticks until rewind */
    rpl_diag_clear(&d);
    assert_int_equal(rpl_reader_read_frame(r, xyz, &d), RPL_ERR_NONFINITE);
    assert_true(test_diag_has(&d, "frame 2"));
    assert_int_equal(rpl_reader_rewind(r, &d), RPL_OK);
    assert_int_equal(rpl_reader_read_frame(r, xyz, &d), RPL_OK);
    rpl_reader_close(&r);
    expect_load_fail(p, NULL, RPL_ERR_NONFINITE, "a.pc2: byte 144", "vertex 1", NULL);
    free(b);
    free(p);
    free(dir);
}

/* Writes b[0..n) as name (beside a 4-vertex mesh) and expects loading it to fail. */
static void bad_cache(const char *name, const void *b, size_t n, const rpl_read_opts *o,
                      int code, const char *n1, const char *n2, const char *n3)
{
    char *dir = test_scratch_dir("bad_cache");
    write_bytes(dir, name, b, n);
    write_fan_obj(dir, "mesh.obj", 4);
    char *p = path_in(dir, name);
    expect_load_fail(p, o, code, n1, n2, n3);
    free(p);
    free(dir);
}

static void test_bad_pc2_truncated(void **state)
{
    (void)state;
    size_t n;
    uint8_t *b = make_pc2(4, 3, 3, &n);
    bad_cache("a.pc2", b, 20, NULL, RPL_ERR_TRUNCATED, "a.pc2: byte 20", "header", NULL);
    bad_cache("a.pc2", b, 32, NULL, RPL_ERR_TRUNCATED, "a.pc2: byte 32 (frame 0, vertex 0)",
              "3 frames of 4 points", NULL);
    /* mid-frame: frame 1, vertex 2 (and a few bytes) */
    bad_cache("a.pc2", b, 32 + 48 + 24 + 5, NULL, RPL_ERR_TRUNCATED,
              "a.pc2: byte 109 (frame 1, vertex 2)", NULL, NULL);
    bad_cache("a.pc2", b, 0, NULL, RPL_ERR_EMPTY, "a.pc2", "empty", NULL);
    free(b);
}

static void test_bad_pc2_header_fields(void **state)
{
    (void)state;
    size_t n;
    uint8_t *b = make_pc2(4, 3, 3, &n);
    b[0] = 'X';
    bad_cache("a.pc2", b, n, NULL, RPL_ERR_FORMAT, "a.pc2: byte 0", "POINTCACHE2", NULL);
    b[0] = 'P';
    rpl_store_le32(b + 12, 2);
    bad_cache("a.pc2", b, n, NULL, RPL_ERR_FORMAT, "a.pc2: byte 12", "version 2", NULL);
    rpl_store_le32(b + 12, 1);
    rpl_store_le32(b + 16, 0);
    bad_cache("a.pc2", b, n, NULL, RPL_ERR_FORMAT, "a.pc2: byte 16", "point count is 0", NULL);
    rpl_store_le32(b + 16, (uint32_t)-5);
    bad_cache("a.pc2", b, n, NULL, RPL_ERR_FORMAT, "a.pc2: byte 16", "-5", NULL);
    rpl_store_le32(b + 16, 4);
    rpl_store_le32(b + 28, 0);
    bad_cache("a.pc2", b, n, NULL, RPL_ERR_FORMAT, "a.pc2: byte 28", "count is 0", NULL);
    rpl_store_le32(b + 28, (uint32_t)-1);
    bad_cache("a.pc2", b, n, NULL, RPL_ERR_FORMAT, "a.pc2: byte 28", "-1", NULL);
    free(b);
}

static void test_bad_pc2_size_mismatch(void **state)
{
    (void)state;
    size_t n;
    uint8_t *b = make_pc2(4, 2, 3, &n); /* 3 frames present, 2 announced */
    bad_cache("a.pc2", b, n, NULL, RPL_ERR_FORMAT, "a.pc2: byte 128", "48 trailing bytes",
              NULL);
    rpl_store_le32(b + 28, 5); /* 5 announced, 3 present */
    bad_cache("a.pc2", b, n, NULL, RPL_ERR_TRUNCATED, "a.pc2: byte 176 (frame 3, vertex 0)",
              "5 frames", NULL);
    free(b);
}

/* Counts far beyond the file: an error from the header alone, no allocation from them. */
static void test_bad_pc2_huge_counts(void **state)
{
    (void)state;
    size_t n;
    uint8_t *b = make_pc2(4, 3, 3, &n);
    rpl_store_le32(b + 16, 0x7fffffffu);
    bad_cache("a.pc2", b, 40, NULL, RPL_ERR_LIMIT, "a.pc2: byte 16", "max_vertices", NULL);
    rpl_read_opts o = {0};
    o.limits.max_vertices = UINT32_MAX;
    o.limits.max_frames = UINT32_MAX;
    bad_cache("a.pc2", b, 40, &o, RPL_ERR_TRUNCATED, "a.pc2: byte 40 (frame 0, vertex 0)",
              NULL, NULL);
    rpl_store_le32(b + 28, 0x7fffffffu);
    bad_cache("a.pc2", b, 40, &o, RPL_ERR_TRUNCATED, "a.pc2: byte 40", NULL, NULL);
    rpl_store_le32(b + 16, 4);
    bad_cache("a.pc2", b, n, NULL, RPL_ERR_LIMIT, "a.pc2: byte 28", "max_frames", NULL);
    free(b);
}

static void test_bad_over_configured_limits(void **state)
{
    (void)state;
    size_t n;
    uint8_t *b = make_pc2(4, 3, 3, &n);
    rpl_read_opts o = {0};
    o.limits.max_vertices = 3;
    bad_cache("a.pc2", b, n, &o, RPL_ERR_LIMIT, "a.pc2: byte 16", "max_vertices = 3", NULL);
    o.limits.max_vertices = 0;
    o.limits.max_frames = 2;
    bad_cache("a.pc2", b, n, &o, RPL_ERR_LIMIT, "a.pc2: byte 28", "max_frames = 2", NULL);
    free(b);
    /* OBJ: vertices, triangles, sequence files */
    char *dir = test_scratch_dir("bad_limits");
    char *p = path_in(dir, "m.obj");
    assert_int_equal(test_write_text(p, TRI3 "v 1 1 0\nf 1 2 3\nf 2 4 3\n"), 0);
    o.limits.max_frames = 0;
    o.limits.max_vertices = 3;
    expect_load_fail(p, &o, RPL_ERR_LIMIT, "m.obj:4:1:", "max_vertices", NULL);
    o.limits.max_vertices = 0;
    o.limits.max_triangles = 1;
    expect_load_fail(p, &o, RPL_ERR_LIMIT, "m.obj:6:1:", "max_triangles", NULL);
    char *dir2 = test_scratch_dir("bad_limits_seq");
    write_text(dir2, "m_1.obj", TRI3 "f 1 2 3\n");
    write_text(dir2, "m_2.obj", TRI3 "f 1 2 3\n");
    o.limits.max_triangles = 0;
    o.limits.max_frames = 1;
    expect_load_fail(dir2, &o, RPL_ERR_LIMIT, dir2, "max_frames = 1", NULL);
    free(dir2);
    free(p);
    free(dir);
}

static void test_bad_mdd(void **state)
{
    (void)state;
    size_t n;
    uint8_t *b = make_mdd(3, 4, 3, 0, &n); /* 8 + 12 + 144 = 164 bytes */
    bad_cache("a.mdd", b, 6, NULL, RPL_ERR_TRUNCATED, "a.mdd: byte 6", "8-byte", NULL);
    bad_cache("a.mdd", b, 14, NULL, RPL_ERR_TRUNCATED, "a.mdd: byte 14", "time table", NULL);
    bad_cache("a.mdd", b, 20 + 48 + 13, NULL, RPL_ERR_TRUNCATED,
              "a.mdd: byte 81 (frame 1, vertex 1)", "3 frames of 4 points", NULL);
    /* 5 bytes too many: neither layout */
    uint8_t *big = calloc(1, n + 60);
    memcpy(big, b, n);
    bad_cache("a.mdd", big, n + 5, NULL, RPL_ERR_FORMAT, "a.mdd: byte 164", "5 trailing", NULL);
    /* a rest frame and then 12 more bytes */
    bad_cache("a.mdd", big, n + 48 + 12, NULL, RPL_ERR_FORMAT, "a.mdd: byte 212", "12 trailing",
              NULL);
    /* counts */
    rpl_store_be32(b, 0);
    bad_cache("a.mdd", b, n, NULL, RPL_ERR_FORMAT, "a.mdd: byte 0", "frame count is 0", NULL);
    rpl_store_be32(b, 3);
    rpl_store_be32(b + 4, (uint32_t)-7);
    bad_cache("a.mdd", b, n, NULL, RPL_ERR_FORMAT, "a.mdd: byte 4", "-7", NULL);
    rpl_store_be32(b + 4, 4);
    rpl_store_be32(b, 0x7fffffffu); /* huge frame count in a 164-byte file */
    bad_cache("a.mdd", b, n, NULL, RPL_ERR_LIMIT, "a.mdd: byte 0", "max_frames", NULL);
    rpl_read_opts o = {0};
    o.limits.max_frames = UINT32_MAX;
    bad_cache("a.mdd", b, n, &o, RPL_ERR_TRUNCATED, "a.mdd: byte 164", "time table", NULL);
    rpl_store_be32(b, 3);
    /* NaN: frame 2, vertex 3, z */
    rpl_store_be32(b + 20 + 4 * (2 * 12 + 3 * 3 + 2), 0x7fc00000u);
    bad_cache("a.mdd", b, n, NULL, RPL_ERR_NONFINITE, "a.mdd: byte 160 (frame 2, vertex 3)",
              "NaN", NULL);
    bad_cache("a.mdd", b, 0, NULL, RPL_ERR_EMPTY, "a.mdd", NULL, NULL);
    free(big);
    free(b);
}

/* Every proper prefix of a valid cache fails (meshoptimizer's decodeVertexMemorySafe). */
static void test_cache_every_prefix(void **state)
{
    (void)state;
    rpl_limits lim;
    rpl_limits_default(&lim);
    for (int fmt = 0; fmt < 2; fmt++) {
        size_t n;
        uint8_t *b = fmt ? make_mdd(3, 2, 3, 1, &n) : make_pc2(2, 3, 3, &n);
        for (size_t k = 0; k <= n; k++) {
            uint8_t *copy = malloc(k ? k : 1);
            memcpy(copy, b, k);
            rpl_cache c;
            int st = rpl_cache_parse_head(&c, fmt ? RPL_FORMAT_MDD : RPL_FORMAT_PC2, copy,
                                          k < 32 ? k : 32, k, "x", &lim, NULL);
            if (k == n)
                assert_int_equal(st, RPL_OK);
            else if (fmt && k == n - 24) /* without the rest frame: also valid */
                assert_int_equal(st, RPL_OK);
            else
                assert_true(st == RPL_ERR_TRUNCATED || st == RPL_ERR_EMPTY ||
                            st == RPL_ERR_FORMAT);
            free(copy);
        }
        free(b);
    }
}

static void test_bad_empty_obj(void **state)
{
    (void)state;
    bad_obj("", RPL_ERR_EMPTY, "bad.obj", "empty", NULL);
    bad_obj("# only a comment\n\n   \n", RPL_ERR_EMPTY, "bad.obj", "empty", NULL);
}

static void test_bad_obj_no_faces(void **state)
{
    (void)state;
    bad_obj(TRI3, RPL_ERR_EMPTY, "bad.obj", "no faces", NULL);
    bad_obj("o nothing\ng here\n", RPL_ERR_EMPTY, "bad.obj", "no vertices", NULL);
}

static void test_bad_obj_binary(void **state)
{
    (void)state;
    char *dir = test_scratch_dir("bad_binary");
    const char text[] = "v 0 0 0\nv 1\0 0 0\n";
    write_bytes(dir, "bin.obj", text, sizeof text - 1);
    char *p = path_in(dir, "bin.obj");
    expect_load_fail(p, NULL, RPL_ERR_FORMAT, "bin.obj:2:4:", "NUL", NULL);
    free(p);
    free(dir);
}

static void test_bad_forward_reference(void **state)
{
    (void)state;
    bad_obj("f 1 2 5\n" TRI3, RPL_ERR_RANGE, "bad.obj:1:7:", "index 5", "has 3 vertices");
}

static void test_bad_empty_dir_and_pattern(void **state)
{
    (void)state;
    char *dir = test_scratch_dir("bad_empty_dir");
    expect_load_fail(dir, NULL, RPL_ERR_EMPTY, dir, "no .obj", NULL);
    write_text(dir, "readme.txt", "hello");
    write_text(dir, "other_1.obj", TRI3 "f 1 2 3\n");
    char *pat = path_in(dir, "frame_%04d.obj");
    expect_load_fail(pat, NULL, RPL_ERR_EMPTY, "frame_%04d.obj", "frame_<number>.obj", NULL);
    free(pat);
    char *missing = path_in(dir, "nodir/frame_%d.obj");
    expect_load_fail(missing, NULL, RPL_ERR_IO, "nodir", NULL, NULL);
    free(missing);
    /* a malformed pattern */
    pat = path_in(dir, "f_%d_%d.obj");
    expect_load_fail(pat, NULL, RPL_ERR_INVALID_ARG, "f_%d_%d.obj", "more than one", NULL);
    free(pat);
    pat = path_in(dir, "f_%s.obj");
    expect_load_fail(pat, NULL, RPL_ERR_INVALID_ARG, "f_%s.obj", "unsupported", NULL);
    free(pat);
    /* the same number twice, and an unnumbered file in a directory sequence */
    write_text(dir, "other_01.obj", TRI3 "f 1 2 3\n");
    expect_load_fail(dir, NULL, RPL_ERR_FORMAT, "other_01.obj", "other_1.obj", "same frame");
    char *dup = path_in(dir, "other_01.obj");
    remove(dup);
    free(dup);
    write_text(dir, "rest.obj", TRI3 "f 1 2 3\n");
    expect_load_fail(dir, NULL, RPL_ERR_FORMAT, "rest.obj", "no frame number", NULL);
    free(dir);
}

static void test_bad_sequence_vertex_count(void **state)
{
    (void)state;
    char *dir = test_scratch_dir("bad_seq_count");
    write_text(dir, "f_1.obj", TRI3 "f 1 2 3\n");
    write_text(dir, "f_2.obj", TRI3 "f 1 2 3\n");
    write_text(dir, "f_3.obj", TRI3 "v 1 1 1\nf 1 2 3\n");
    expect_load_fail(dir, NULL, RPL_ERR_MISMATCH, "f_3.obj:4:1:", "frame 2", "f_1.obj");
    write_text(dir, "f_3.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\n");
    expect_load_fail(dir, NULL, RPL_ERR_MISMATCH, "f_3.obj:3:", "2 vertices", "has 3");
    free(dir);
}

static void test_bad_sequence_faces(void **state)
{
    (void)state;
    char *dir = test_scratch_dir("bad_seq_faces");
    write_text(dir, "f_1.obj", TRI3 "v 1 1 0\nf 1 2 3 4\n");
    write_text(dir, "f_2.obj", TRI3 "v 1 1 0\nf 1 2 3 4\n");
    write_text(dir, "f_3.obj", TRI3 "v 1 1 0\nf 1 2 4 3\n");
    expect_load_fail(dir, NULL, RPL_ERR_MISMATCH, "f_3.obj:5:1:", "face 1 differs", "f_1.obj");
    /* the same triangles split into different faces */
    write_text(dir, "f_3.obj", TRI3 "v 1 1 0\nf 1 2 3\nf 1 3 4\n");
    expect_load_fail(dir, NULL, RPL_ERR_MISMATCH, "f_3.obj:6:1:", "face 2", NULL);
    /* fewer faces */
    write_text(dir, "f_3.obj", TRI3 "v 1 1 0\n");
    expect_load_fail(dir, NULL, RPL_ERR_MISMATCH, "f_3.obj:", "0 faces", "f_1.obj");
    /* more faces */
    write_text(dir, "f_3.obj", TRI3 "v 1 1 0\nf 1 2 3 4\nf 1 2 3\n");
    expect_load_fail(dir, NULL, RPL_ERR_MISMATCH, "f_3.obj:6:1:", "more faces", NULL);
    /* a broken later frame is reported with its own line */
    write_text(dir, "f_3.obj", TRI3 "v 1 nan 0\nf 1 2 3 4\n");
    expect_load_fail(dir, NULL, RPL_ERR_NONFINITE, "f_3.obj:4:5:", "frame 2", NULL);
    write_text(dir, "f_3.obj", "");
    expect_load_fail(dir, NULL, RPL_ERR_EMPTY, "f_3.obj", NULL, NULL);
    free(dir);
}

static void test_bad_point_count(void **state)
{
    (void)state;
    char *dir = test_scratch_dir("bad_points");
    size_t n;
    uint8_t *b = make_pc2(5, 2, 2, &n);
    write_bytes(dir, "a.pc2", b, n);
    write_fan_obj(dir, "a.obj", 4);
    char *p = path_in(dir, "a.pc2");
    expect_load_fail(p, NULL, RPL_ERR_MISMATCH, "a.pc2: byte 16", "5 points", "4 vertices");
    free(b);
    b = make_mdd(2, 5, 2, 0, &n);
    write_bytes(dir, "a.mdd", b, n);
    free(p);
    p = path_in(dir, "a.mdd");
    expect_load_fail(p, NULL, RPL_ERR_MISMATCH, "a.mdd: byte 4", "a.obj", NULL);
    /* a broken mesh is reported as the mesh's error */
    write_text(dir, "a.obj", TRI3 "f 1 2 9\n");
    expect_load_fail(p, NULL, RPL_ERR_RANGE, "a.obj:4:7:", NULL, NULL);
    free(b);
    free(p);
    free(dir);
}

static void test_bad_nonexistent(void **state)
{
    (void)state;
    char *dir = test_scratch_dir("bad_missing");
    const char *names[] = {"nope.obj", "nope.pc2", "nope.mdd", "nope"};
    for (int i = 0; i < 4; i++) {
        char *p = path_in(dir, names[i]);
        expect_load_fail(p, NULL, RPL_ERR_IO, names[i], "No such file", NULL);
        free(p);
    }
    /* a name whose format cannot be told */
    write_text(dir, "x.txt", "hello");
    char *p = path_in(dir, "x.txt");
    expect_load_fail(p, NULL, RPL_ERR_INVALID_ARG, "x.txt", "format", NULL);
    free(p);
    /* an explicit format on a directory */
    rpl_read_opts o = {0};
    o.format = RPL_FORMAT_PC2;
    expect_load_fail(dir, &o, RPL_ERR_IO, "directory", NULL, NULL);
    free(dir);
}

static void test_bad_args(void **state)
{
    (void)state;
    rpl_reader *r;
    rpl_diag d;
    assert_int_equal(rpl_reader_open(NULL, "x", NULL, &d), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_reader_open(&r, NULL, NULL, &d), RPL_ERR_INVALID_ARG);
    assert_null(r);
    assert_int_equal(rpl_reader_read_frame(NULL, NULL, &d), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_anim_load(NULL, "x", NULL, &d), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_anim_save(NULL, "x", NULL, &d), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_writer_commit(NULL, &d), RPL_ERR_INVALID_ARG);
    rpl_writer *w = NULL;
    assert_int_equal(rpl_writer_commit(&w, NULL), RPL_ERR_INVALID_ARG);
}

/* The memory parser alone: a later frame of itself is always accepted (the fuzz invariant). */
static void test_obj_memory_parser(void **state)
{
    (void)state;
    const char text[] = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1 4/1\n";
    size_t n = sizeof text - 1;
    char *exact = malloc(n);
    memcpy(exact, text, n); /* no terminator: the parser must not need one */
    rpl_limits lim;
    rpl_limits_default(&lim);
    rpl_obj o;
    rpl_diag d;
    assert_int_equal(rpl_obj_parse(&o, exact, n, "mem", -1, &lim, &d), RPL_OK);
    assert_int_equal(o.mesh.ntris, 2);
    assert_int_equal(o.mesh.nuvs, 1);
    const uint8_t starts[] = {1, 0};
    assert_memory_equal(o.mesh.poly_start, starts, 2);
    float xyz[12];
    assert_int_equal(rpl_obj_parse_frame(&o, "mem", exact, n, "mem2", 1, xyz, &d), RPL_OK);
    assert_memory_equal(xyz, o.xyz, sizeof xyz);
    rpl_obj_free(&o);
    rpl_obj_free(&o);
    free(exact);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_roundtrip_obj_single),
        cmocka_unit_test(test_roundtrip_obj_pattern),
        cmocka_unit_test(test_roundtrip_obj_dir),
        cmocka_unit_test(test_reader_writer_files),
        cmocka_unit_test(test_roundtrip_pc2),
        cmocka_unit_test(test_roundtrip_mdd),
        cmocka_unit_test(test_pc2_start_time),
        cmocka_unit_test(test_mdd_rest_frame),
        cmocka_unit_test(test_obj_float_extremes),
        cmocka_unit_test(test_parse_float),
        cmocka_unit_test(test_obj_polygons),
        cmocka_unit_test(test_obj_corner_forms),
        cmocka_unit_test(test_obj_negative_indices),
        cmocka_unit_test(test_obj_syntax_tolerance),
        cmocka_unit_test(test_obj_forward_reference),
        cmocka_unit_test(test_obj_memory_parser),
        cmocka_unit_test(test_mesh_finding),
        cmocka_unit_test(test_sequence_numeric_order),
        cmocka_unit_test(test_writer_overwrite),
        cmocka_unit_test(test_writer_abort_and_commit),
        cmocka_unit_test(test_writer_bad_args),
        cmocka_unit_test(test_streaming),
        cmocka_unit_test(test_format_names),
        cmocka_unit_test(test_bad_index_out_of_range),
        cmocka_unit_test(test_bad_index_zero),
        cmocka_unit_test(test_bad_face_two_vertices),
        cmocka_unit_test(test_bad_vertex_two_coords),
        cmocka_unit_test(test_bad_garbage_number),
        cmocka_unit_test(test_bad_nan_in_obj),
        cmocka_unit_test(test_bad_inf_in_pc2),
        cmocka_unit_test(test_bad_pc2_truncated),
        cmocka_unit_test(test_bad_pc2_header_fields),
        cmocka_unit_test(test_bad_pc2_size_mismatch),
        cmocka_unit_test(test_bad_pc2_huge_counts),
        cmocka_unit_test(test_bad_over_configured_limits),
        cmocka_unit_test(test_bad_mdd),
        cmocka_unit_test(test_cache_every_prefix),
        cmocka_unit_test(test_bad_empty_obj),
        cmocka_unit_test(test_bad_obj_no_faces),
        cmocka_unit_test(test_bad_obj_binary),
        cmocka_unit_test(test_bad_forward_reference),
        cmocka_unit_test(test_bad_empty_dir_and_pattern),
        cmocka_unit_test(test_bad_sequence_vertex_count),
        cmocka_unit_test(test_bad_sequence_faces),
        cmocka_unit_test(test_bad_point_count),
        cmocka_unit_test(test_bad_nonexistent),
        cmocka_unit_test(test_bad_args),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
