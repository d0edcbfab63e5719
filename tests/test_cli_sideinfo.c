/* What travels with the connectivity, through the ripple program: texture coordinates and
 * polygons of an OBJ sequence come back line for line from ripple decode (and walking-cat's
 * original OBJ sequence when ../shared/data is there), ripple info states a stream's faces
 * and texture coordinates, the frame rate goes from MDD to the stream and back to MDD with
 * the same frame times (and from --fps), and renumbered streams (--renumber, --mesh-order)
 * decode to the input's vertex order, or the stream's with --stream-order. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/io.h>

#include "support.h"
#include "synth.h"

static char *dir;
static test_output io;

#define run(...) test_run_ripple(dir, &io, 1, __VA_ARGS__)
#define json_number(key) test_json_number(io.out, key)

/* A 4 x 3 grid of quads and one pentagon, with texture coordinates written with 6 decimals
 * (a seam on the right column), as an OBJ sequence of 3 frames in dir/seq/. */
static void write_sequence(void)
{
    char *seq = test_join(dir, "seq");
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s'", seq);
    assert_int_equal(system(cmd), 0);
    for (int f = 0; f < 3; f++) {
        char text[16384], *p = text;
        p += sprintf(p, "# frame %d\n", f);
        for (int j = 0; j <= 3; j++)
            for (int i = 0; i <= 4; i++)
                p += sprintf(p, "v %.6f %.6f %.6f\n", i * 0.5, j * 0.5,
                             0.1 * sin(i + j + 0.3 * f));
        p += sprintf(p, "v 2.500000 0.750000 0.000000\n"); /* 21: the pentagon's tip */
        for (int j = 0; j <= 3; j++)
            for (int i = 0; i <= 4; i++)
                p += sprintf(p, "vt %.6f %.6f\n", i * 0.123457, j * 0.271828);
        p += sprintf(p, "vt 0.999999 0.100000\nvt 0.999999 0.400000\nvt 0.987654 0.250000\n");
        for (int j = 0; j < 3; j++)
            for (int i = 0; i < 4; i++) {
                int a = j * 5 + i + 1, b = a + 1, c = a + 6, d = a + 5;
                p += sprintf(p, "f %d/%d %d/%d %d/%d %d/%d\n", a, a, b, b, c, c, d, d);
            }
        /* the pentagon beside the right column: its own texture coordinates (a seam) */
        p += sprintf(p, "f 20/21 15/22 10/22 5/21 21/23\n");
        char name[64];
        snprintf(name, sizeof name, "seq/frame_%02d.obj", f);
        char *path = test_join(dir, name);
        assert_int_equal(test_write_text(path, text), 0);
        free(path);
    }
    free(seq);
}

/* The lines of file dir/name that start with prefix, concatenated. */
static char *lines(const char *name, const char *prefix)
{
    char *path = test_join(dir, name);
    size_t n = 0;
    char *t = test_read_file(path, &n);
    free(path);
    if (!t)
        fail_msg("%s is missing", name);
    char *out = malloc(n + 1), *o = out;
    const size_t k = strlen(prefix);
    for (char *l = t; *l;) {
        char *e = strchr(l, '\n');
        size_t len = e ? (size_t)(e - l) + 1 : strlen(l);
        if (!strncmp(l, prefix, k)) {
            memcpy(o, l, len);
            o += len;
        }
        l += len;
    }
    *o = 0;
    free(t);
    return out;
}

static void same_lines(const char *a, const char *b, const char *prefix)
{
    char *x = lines(a, prefix), *y = lines(b, prefix);
    if (strcmp(x, y))
        fail_msg("the '%s' lines of %s and %s differ", prefix, a, b);
    free(x);
    free(y);
}

static void test_uv_polygons(void **state)
{
    (void)state;
    write_sequence();
    assert_int_equal(run("encode seq -o seq.rpl --force -q"), 0);
    assert_int_equal(run("info seq.rpl"), 0);
    assert_non_null(strstr(io.out, "triangles     27 (13 faces; 13 polygons of more than 3 "
                                   "sides fan-triangulated)"));
    assert_non_null(strstr(io.out, "uvs           23 texture coordinates"));
    assert_int_equal(run("info --json seq.rpl"), 0);
    assert_true(json_number("faces") == 13 && json_number("uvs") == 23);
    char *out = test_join(dir, "out");
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s'", out);
    assert_int_equal(system(cmd), 0);
    free(out);
    assert_int_equal(run("decode seq.rpl -o out --force -q"), 0);
    for (int f = 0; f < 3; f++) {
        char a[64], b[64];
        snprintf(a, sizeof a, "seq/frame_%02d.obj", f);
        snprintf(b, sizeof b, "out/frame_%04d.obj", f);
        same_lines(a, b, "vt ");
        same_lines(a, b, "f ");
    }
    /* the decoded sequence says the same */
    assert_int_equal(run("info --json out"), 0);
    assert_true(json_number("faces") == 13 && json_number("fan_triangulated") == 13 &&
                json_number("uvs") == 23);
    /* renumbered: the texture coordinates still travel; the faces as triangles */
    assert_int_equal(run("encode seq -o seqr.rpl --force -q --mesh-order renumber-nomap"), 0);
    assert_int_equal(run("info --json seqr.rpl"), 0);
    assert_true(json_number("uvs") == 23);
    assert_int_equal(run("decode seqr.rpl -o seqr.obj --count 1 --force"), 0);
    assert_non_null(strstr(io.err, "written in the stream's order"));
    char *v = lines("seqr.obj", "vt ");
    char *w = lines("seq/frame_00.obj", "vt ");
    assert_string_equal(v, w);
    free(v);
    free(w);
}

/* walking-cat's polygons and texture coordinates (2474, with seams) survive the codec. */
static void test_walking_cat(void **state)
{
    (void)state;
    const char *root = test_shared_data();
    if (!root) {
        skip();
        return;
    }
    char src[4096];
    snprintf(src, sizeof src, "%s/walking-cat/original_OBJ", root);
    char *probe = test_join(src, "mesh.01.obj");
    FILE *f = fopen(probe, "r");
    free(probe);
    if (!f) {
        skip();
        return;
    }
    fclose(f);
    char link[8192], *l = test_join(dir, "cat");
    snprintf(link, sizeof link, "rm -rf '%s' && mkdir -p '%s' && cp '%s'/mesh.*.obj '%s'", l, l,
             src, l);
    assert_int_equal(system(link), 0);
    free(l);
    assert_int_equal(run("encode cat -o cat.rpl --force -q --step 0.003"), 0);
    assert_int_equal(run("info cat.rpl"), 0);
    assert_non_null(strstr(io.out, "(1285 faces; 1226 polygons of more than 3 sides "
                                   "fan-triangulated)"));
    assert_non_null(strstr(io.out, "2474 texture coordinates"));
    char *out = test_join(dir, "catout");
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "rm -rf '%s' && mkdir -p '%s'", out, out);
    assert_int_equal(system(cmd), 0);
    free(out);
    assert_int_equal(run("decode cat.rpl -o catout --force -q"), 0);
    for (int k = 0; k < 35; k += 17) {
        char a[64], b[64];
        snprintf(a, sizeof a, "cat/mesh.%02d.obj", k + 1);
        snprintf(b, sizeof b, "catout/frame_%04d.obj", k);
        same_lines(a, b, "vt ");
        same_lines(a, b, "f ");
    }
}

/* dir/<base>.pc2 and its connectivity dir/<base>.obj. */
static void save_pc2(const rpl_anim *a, const char *base)
{
    char name[256];
    snprintf(name, sizeof name, "%s.pc2", base);
    char *pc2 = test_join(dir, name);
    snprintf(name, sizeof name, "%s.obj", base);
    char *obj = test_join(dir, name);
    rpl_write_opts wo;
    memset(&wo, 0, sizeof wo);
    wo.force = 1;
    assert_int_equal(rpl_anim_save(a, pc2, &wo, NULL), RPL_OK);
    assert_int_equal(rpl_obj_write_mesh(obj, &a->mesh, a->frames, 1, NULL), RPL_OK);
    free(pc2);
    free(obj);
}

/* Frame times of an MDD in -> stream -> MDD out, for the common rates; --fps. */
static void test_frame_rate(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_sphere(&a, 5, 7, 6), RPL_OK);
    save_pc2(&a, "ball");
    rpl_anim_free(&a);
    const char *rates[] = {"25", "29.97", "29.970029970029970", "23.976023976023978", "60"};
    for (size_t i = 0; i < sizeof rates / sizeof *rates; i++) {
        assert_int_equal(run("convert ball.pc2 -o ball.mdd --fps %s --force -q", rates[i]), 0);
        assert_int_equal(run("encode ball.mdd -o ball.rpl --force -q"), 0);
        assert_int_equal(run("info --json ball.rpl"), 0);
        double fps = json_number("frame_rate");
        if (fabs(fps - atof(rates[i])) > 1e-9 * fps)
            fail_msg("--fps %s: the stream says %.17g", rates[i], fps);
        assert_int_equal(run("decode ball.rpl -o back.mdd --force -q"), 0);
        char *x = test_join(dir, "ball.mdd"), *y = test_join(dir, "back.mdd");
        size_t nx, ny;
        unsigned char *bx = test_read_file(x, &nx), *by = test_read_file(y, &ny);
        assert_true(bx && by && nx == ny && nx > 8 + 4 * 6);
        if (memcmp(bx + 8, by + 8, 4 * 6)) /* the frame times: bit for bit */
            fail_msg("--fps %s: the decoded MDD's frame times differ", rates[i]);
        free(bx);
        free(by);
        free(x);
        free(y);
    }
    /* --fps overrides (and PC2 has no rate of its own) */
    assert_int_equal(run("encode ball.pc2 -o ball.rpl --force -q"), 0);
    assert_int_equal(run("info --json ball.rpl"), 0);
    assert_true(json_number("frame_rate") == 0);
    assert_int_equal(run("encode ball.pc2 -o ball.rpl --force -q --fps 24"), 0);
    assert_int_equal(run("info ball.rpl"), 0);
    assert_non_null(strstr(io.out, "frames        6 at 24 fps"));
    assert_int_equal(test_run_ripple(dir, &io, 0, "encode ball.pc2 -o x.rpl --fps 0"), 2);
    assert_int_equal(test_run_ripple(dir, &io, 0, "encode ball.pc2 -o x.rpl --fps abc"), 2);
}

/* dir/name into *a. */
static void load(rpl_anim *a, const char *name)
{
    char *path = test_join(dir, name);
    assert_int_equal(rpl_anim_load(a, path, NULL, NULL), RPL_OK);
    free(path);
}

/* Renumbered streams decode to the input's order: the same faces (as sets of corners, each
 * kept in its winding) and positions within the encoder's bound of the input's. */
static void test_renumber(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_sphere(&a, 9, 13, 5), RPL_OK);
    save_pc2(&a, "s");
    const char *modes[] = {"--renumber", "--mesh-order vertices", "--mesh-order renumber"};
    for (int m = 0; m < 3; m++) {
        assert_int_equal(run("encode s.pc2 -o r.rpl --force --json %s", modes[m]), 0);
        const double bound = json_number("max_error_bound");
        assert_int_equal(run("info r.rpl"), 0);
        assert_non_null(strstr(io.out, m == 1 ? "vertices as in the input; triangles and "
                                                "corners reordered"
                                              : "vertices renumbered (input ids carried)"));
        assert_int_equal(run("decode r.rpl -o r.pc2 --force -q"), 0);
        rpl_anim b;
        load(&b, "r.pc2");
        assert_int_equal(b.mesh.nverts, a.mesh.nverts);
        double worst = 0;
        for (size_t i = 0; i < 3 * (size_t)a.mesh.nverts * a.nframes; i += 3) {
            double e = 0;
            for (int c = 0; c < 3; c++)
                e += (b.frames[i + c] - a.frames[i + c]) * (double)(b.frames[i + c] - a.frames[i + c]);
            worst = fmax(worst, sqrt(e));
        }
        if (!(worst <= bound * 1.0001 + 1e-6))
            fail_msg("%s: error %g over the bound %g", modes[m], worst, bound);
        /* the faces: each input triangle, rotated to start at its smallest id, is there */
        for (uint32_t t = 0; t < a.mesh.ntris; t++) {
            const uint32_t *x = a.mesh.tris + 3 * t;
            int found = 0;
            for (uint32_t u = 0; u < b.mesh.ntris && !found; u++)
                for (int r = 0; r < 3 && !found; r++)
                    found = b.mesh.tris[3 * u + r] == x[0] &&
                            b.mesh.tris[3 * u + (r + 1) % 3] == x[1] &&
                            b.mesh.tris[3 * u + (r + 2) % 3] == x[2];
            if (!found)
                fail_msg("%s: input triangle %u is not in the decoded mesh", modes[m], t);
        }
        rpl_anim_free(&b);
    }
    /* --stream-order: the stream's vertex order, still the same mesh through its faces; the
     * stream carries the input ids, so no word of their absence */
    assert_int_equal(run("decode r.rpl -o q.pc2 --force --stream-order"), 0);
    assert_null(strstr(io.err, "does not say the input's"));
    rpl_anim c;
    load(&c, "q.pc2");
    assert_int_equal(c.mesh.ntris, a.mesh.ntris);
    int differs = 0;
    for (uint32_t k = 0; k < 3 * a.mesh.ntris; k++)
        differs |= c.mesh.tris[k] != a.mesh.tris[k];
    assert_true(differs);
    rpl_anim_free(&c);
    assert_int_equal(test_run_ripple(dir, &io, 0, "encode s.pc2 -o x.rpl --mesh-order all"), 2);
    assert_non_null(strstr(io.err, "--mesh-order is one of"));
    rpl_anim_free(&a);
}

static int setup(void **state)
{
    (void)state;
    dir = test_scratch_dir("cli_sideinfo");
    return dir ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    test_remove_tree(dir);
    free(dir);
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_uv_polygons),
        cmocka_unit_test(test_walking_cat),
        cmocka_unit_test(test_frame_rate),
        cmocka_unit_test(test_renumber),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
