/* ripple edit end to end: scripts applied to generated animations, .rpl in and out, and the
 * messages and exit codes of bad scripts and options. Runs the built binary ($RPL_RIPPLE). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "support.h"
#include "synth.h"

static char *dir;
static test_output io;

/* Runs `ripple ARGS` in the scratch folder (stdout and stderr land in io.out / io.err); a
 * number of the last --json report; whether a file of the scratch folder exists. */
#define run(...) test_run_ripple(dir, &io, 1, __VA_ARGS__)
#define json_number(key) test_json_number(io.out, key)
#define exists(name) test_exists(dir, name)

/* Runs `ripple ARGS`, which must exit with code and say needle on stderr. */
static void run_fails(const char *args, int code, const char *needle)
{
    assert_int_equal(run("%s", args), code);
    assert_non_null(strstr(io.err, needle));
}

static void write_script(const char *name, const char *text)
{
    char *p = test_join(dir, name);
    assert_int_equal(test_write_text(p, text), 0);
    free(p);
}

static int setup(void **state)
{
    (void)state;
    dir = test_scratch_dir("cli_edit");
    rpl_anim a;
    if (synth_grid(&a, 16, 12, 8))
        return -1;
    char *p = test_join(dir, "grid.pc2"), *m = test_join(dir, "grid.obj");
    rpl_write_opts wo;
    memset(&wo, 0, sizeof wo);
    rpl_diag d;
    rpl_diag_clear(&d);
    int st = rpl_anim_save(&a, p, &wo, &d);
    if (st == RPL_OK)
        st = rpl_obj_write_mesh(m, &a.mesh, a.frames, 1, &d);
    free(p);
    free(m);
    rpl_anim_free(&a);
    write_script("identity.json", "{\"edits\": [{\"type\": \"band\", \"gains\": [1]}]}");
    write_script("smooth.json", "{\"edits\": [{\"type\": \"band\", \"gains\": [0],"
                                " \"keys\": [[0, 0], [7, 1]]}]}");
    write_script("pin.json", "{\"edits\": [{\"type\": \"constraint\", \"vertex\": 0, \"level\": 1,"
                             " \"target\": [0, 0, 0.25]}]}");
    write_script("bad_json.json", "{\"edits\": [\n  {\"type\": \"band\" \"gains\": [1]}\n]}");
    write_script("bad_type.json", "{\"edits\": [{\"type\": \"warp\"}]}");
    write_script("bad_level.json", "{\"edits\": [{\"type\": \"drag\", \"vertex\": 1, "
                                   "\"level\": 40, \"offset\": [0, 0, 1]}]}");
    write_script("bad_vertex.json", "{\"edits\": [{\"type\": \"drag\", \"vertex\": 5000, "
                                    "\"level\": 1, \"offset\": [0, 0, 1]}]}");
    write_script("no_image.json", "{\"edits\": [{\"type\": \"emboss\", \"image\": \"hi.png\", "
                                  "\"depth\": 0.01, \"vertex\": 3, \"radius\": 0.3}]}");
    return st == RPL_OK ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    test_remove_tree(dir);
    free(dir);
    return 0;
}

/* Writes frame f of a QN x QN vertex grid of quads with texture coordinates as OBJ. */
enum { QN = 12 };

static void write_quad_frame(const char *name, int f)
{
    static char text[32768];
    size_t n = 0;
    for (int y = 0; y < QN; y++)
        for (int x = 0; x < QN; x++)
            n += (size_t)snprintf(text + n, sizeof text - n, "v %d %d %.3f\n", x, y,
                                  0.1 * f * ((x * y) % 3));
    for (int y = 0; y < QN; y++)
        for (int x = 0; x < QN; x++)
            n += (size_t)snprintf(text + n, sizeof text - n, "vt %.2f %.2f\n", x / (QN - 1.0),
                                  y / (QN - 1.0));
    for (int y = 0; y + 1 < QN; y++)
        for (int x = 0; x + 1 < QN; x++) {
            const int a = 1 + y * QN + x, b = a + 1, c = a + QN + 1, d = a + QN;
            n += (size_t)snprintf(text + n, sizeof text - n, "f %d/%d %d/%d %d/%d %d/%d\n", a,
                                  a, b, b, c, c, d, d);
        }
    write_script(name, text);
}

/* How many lines of the scratch file name start with prefix. */
static int count_lines(const char *name, const char *prefix)
{
    char *p = test_join(dir, name);
    size_t len = 0;
    char *t = test_read_file(p, &len);
    free(p);
    assert_non_null(t);
    int n = 0;
    for (char *line = t; line && *line; line = strchr(line, '\n') ? strchr(line, '\n') + 1 : NULL)
        n += !strncmp(line, prefix, strlen(prefix));
    free(t);
    return n;
}

/* A stream's texture coordinates and faces go through edit as through decode; a renumbered
 * stream is edited in its own vertex order, and edit says so. */
static void test_edit_keeps_mesh(void **state)
{
    (void)state;
    char name[32];
    for (int f = 0; f < 6; f++) {
        snprintf(name, sizeof name, "quad_%02d.obj", f);
        write_quad_frame(name, f);
    }
    assert_int_equal(run("encode 'quad_%%02d.obj' -o quad.rpl -q"), 0);
    assert_int_equal(run("edit quad.rpl -o 'qe_%%02d.obj' --script identity.json -q"), 0);
    assert_int_equal(run("decode quad.rpl -o 'qd_%%02d.obj' -q"), 0);
    assert_int_equal(count_lines("qe_03.obj", "vt "), QN * QN);
    assert_int_equal(count_lines("qe_03.obj", "f "), count_lines("qd_03.obj", "f "));
    assert_int_equal(count_lines("qe_03.obj", "f "), (QN - 1) * (QN - 1)); /* quads */
    assert_int_equal(run("edit quad.rpl -o qe.rpl --script identity.json -q"), 0);
    assert_int_equal(run("info qe.rpl --json"), 0);
    assert_true(json_number("uvs") == QN * QN);
    /* renumbered: a note, in its order */
    assert_int_equal(run("encode 'quad_%%02d.obj' -o quadr.rpl -q --renumber"), 0);
    assert_int_equal(run("edit quadr.rpl -o qr.pc2 --script identity.json"), 0);
    assert_non_null(strstr(io.err, "renumbered stream"));
    assert_int_equal(run("edit quadr.rpl -o qr.pc2 -f --script identity.json -q"), 0);
    assert_null(strstr(io.err, "renumbered stream"));
}

static void test_edit_runs(void **state)
{
    (void)state;
    assert_int_equal(run("edit --help"), 0);
    assert_non_null(strstr(io.out, "--basis-smoothing"));
    /* edit's help (test_cli checks the other subcommands'): every common option applies,
     * the input may be a cache with its connectivity elsewhere */
    assert_non_null(strstr(io.out, "usage: ripple edit "));
    const char *common[] = {"  --mesh FILE", "  -o, --output", "  -f, --force", "  -q, --quiet",
                            "  --json", "  --max-vertices N", "  -h, --help"};
    for (size_t i = 0; i < sizeof common / sizeof *common; i++)
        if (!strstr(io.out, common[i]))
            fail_msg("ripple edit --help lacks '%s'", common[i]);
    assert_int_equal(run("edit grid.pc2 -o id.pc2 --script identity.json"), 0);
    assert_true(exists("id.pc2") && exists("id.obj"));
    assert_int_equal(run("eval grid.pc2 id.pc2 --json"), 0);
    /* identity: errors at float rounding */
    assert_true(json_number("max_error") < 1e-6);
    assert_int_equal(run("edit grid.pc2 -o sm.pc2 --script smooth.json --basis-smoothing 2 "
                         "--json"), 0);
    assert_non_null(strstr(io.out, "\"mean_bases_per_frame\":"));
    /* OBJ sequences: a printf pattern */
    assert_int_equal(run("edit grid.pc2 -o 'pin_%%02d.obj' --script pin.json"), 0);
    assert_true(exists("pin_07.obj"));
    /* .rpl out, .rpl in */
    assert_int_equal(run("edit grid.pc2 -o sm.rpl --script smooth.json --basis-frames 0"), 0);
    assert_int_equal(run("edit sm.rpl -o back.pc2 --script identity.json"), 0);
    assert_int_equal(run("info back.pc2"), 0);
    assert_non_null(strstr(io.out, "frames        8"));
}

static void test_edit_errors(void **state)
{
    (void)state;
    run_fails("edit grid.pc2 -o x.pc2", 2, "--script");
    assert_int_equal(run("edit grid.pc2 --script identity.json"), 2);
    assert_int_equal(run("edit grid.pc2 -o x.pc2 --script identity.json --basis-smoothing x"), 2);
    run_fails("edit grid.pc2 -o x.pc2 --script bad_json.json", 1, "bad_json.json:2:");
    run_fails("edit grid.pc2 -o x.pc2 --script bad_type.json", 1,
              "edits[0]: unknown type 'warp'");
    run_fails("edit grid.pc2 -o x.pc2 --script bad_level.json", 1,
              "edits[0] (drag): 'level' 40 out of range");
    run_fails("edit grid.pc2 -o x.pc2 --script bad_vertex.json", 1,
              "edits[0] (drag): 'vertex' 5000 out of range 0..220");
    run_fails("edit grid.pc2 -o x.pc2 --script no_image.json", 3,
              "edits[0] (emboss): image '");
    run_fails("edit grid.pc2 -o x.pc2 --script missing.json", 3, "missing.json");
    assert_false(exists("x.pc2"));
    assert_false(exists("x.obj"));
    /* an existing output is kept */
    assert_int_equal(run("edit grid.pc2 -o keep.pc2 --script identity.json"), 0);
    run_fails("edit grid.pc2 -o keep.pc2 --script smooth.json", 3, "--force");
    assert_int_equal(run("edit grid.pc2 -o keep.pc2 --script smooth.json -f"), 0);
}

/* The "blocks" number of the last --json report. */
static unsigned long json_blocks(void)
{
    return (unsigned long)json_number("blocks");
}

/* The time-varying hierarchy: an animation edited with --hierarchy adaptive, and a stream
 * encoded with it, whose every block hierarchy the edit of the .rpl uses. */
static void test_edit_adaptive(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_morph(&a, 12, 24, 16), RPL_OK);
    char *p = test_join(dir, "morph.pc2"), *m = test_join(dir, "morph.obj");
    rpl_write_opts wo;
    memset(&wo, 0, sizeof wo);
    rpl_diag d;
    rpl_diag_clear(&d);
    assert_int_equal(rpl_anim_save(&a, p, &wo, &d), RPL_OK);
    assert_int_equal(rpl_obj_write_mesh(m, &a.mesh, a.frames, 1, &d), RPL_OK);
    free(p);
    free(m);
    rpl_anim_free(&a);
    assert_int_equal(run("edit morph.pc2 -o ad.pc2 --script smooth.json --hierarchy adaptive "
                         "--block-threshold 0.001 --min-block 2 --adapt-first-level 0 --basis-smoothing 2 --json"),
                     0);
    assert_true(json_blocks() > 1);
    const unsigned long planned = json_blocks();
    assert_non_null(strstr(io.out, "\"hierarchy\":\"adaptive\""));
    assert_int_equal(run("edit morph.pc2 -o ad_id.pc2 --script identity.json --hierarchy "
                         "adaptive --teleport off --block-threshold 0.001 --min-block 2 --adapt-first-level 0"), 0);
    assert_int_equal(run("eval morph.pc2 ad_id.pc2 --json"), 0);
    assert_true(json_number("max_error") < 1e-6);
    assert_int_equal(run("encode morph.pc2 -o ad.rpl --hierarchy adaptive --block-threshold "
                         "0.001 --min-block 2 --adapt-first-level 0 --block-trial off"), 0);
    assert_int_equal(run("edit ad.rpl -o ad_rpl.pc2 --script smooth.json --json"), 0);
    /* the stream's blocks are the same plan's (same hierarchy from frame 0, same options) */
    assert_int_equal(json_blocks(), planned);
    /* random-access blocks with their own hierarchies, seamless ones between */
    assert_int_equal(run("encode morph.pc2 -o ad_k.rpl --hierarchy adaptive --block-threshold "
                         "0.001 --min-block 2 --adapt-first-level 0 --keyframe-interval 6 --block-trial off"), 0);
    assert_int_equal(run("edit ad_k.rpl -o ad_k.pc2 --script smooth.json --json"), 0);
    assert_true(json_blocks() > 1);
    /* a static stream: one hierarchy however many random-access blocks */
    assert_int_equal(run("encode morph.pc2 -o st.rpl --keyframe-interval 4"), 0);
    assert_int_equal(run("edit st.rpl -o st_rpl.pc2 --script smooth.json --json"), 0);
    assert_int_equal(json_blocks(), 1);
    /* usage errors */
    run_fails("edit ad.rpl -o x.pc2 --script smooth.json --hierarchy adaptive", 2,
              "--hierarchy adaptive");
    run_fails("edit morph.pc2 -o x.pc2 --script smooth.json --hierarchy adaptive --frame 3", 2,
              "--frame 3");
    run_fails("edit morph.pc2 -o x.pc2 --script smooth.json --hierarchy wobbly", 2, "wobbly");
    assert_int_equal(run("edit morph.pc2 -o x.pc2 --script smooth.json --block-threshold 1"),
                     2);
    run_fails("edit morph.pc2 -o x.pc2 --script smooth.json --teleport off", 2,
              "--teleport is for --hierarchy adaptive");
    assert_false(exists("x.pc2"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_edit_runs),
        cmocka_unit_test(test_edit_errors),
        cmocka_unit_test(test_edit_adaptive),
        cmocka_unit_test(test_edit_keeps_mesh),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
