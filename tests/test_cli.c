/* The ripple program end to end: exit codes, --help / --version, info, convert and eval on
 * generated animations, and the messages users see for bad input. Runs the built binary
 * ($RPL_RIPPLE) through the shell, capturing stdout and stderr in scratch files. */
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

static char *dir;           /* scratch folder of this suite */
static test_output io;

/* Runs `ripple ARGS` in the scratch folder (stdout and stderr land in io.out / io.err); a
 * number of the last --json report; whether a file of the scratch folder exists. */
#define run(...) test_run_ripple(dir, &io, 0, __VA_ARGS__)
#define json_number(key) test_json_number(io.out, key)
#define exists(name) test_exists(dir, name)

static int setup(void **state)
{
    (void)state;
    dir = test_scratch_dir("cli");
    rpl_anim a;
    if (synth_grid(&a, 8, 6, 10))
        return -1;
    assert_int_equal(test_save_anim(dir, &a, "grid.pc2", 1), 0);
    /* a lossy copy: every coordinate moved by a known amount */
    for (size_t i = 0; i < 3 * (size_t)a.mesh.nverts * a.nframes; i += 3)
        a.frames[i] += 0.001f;
    assert_int_equal(test_save_anim(dir, &a, "shifted.pc2", 0), 0);
    rpl_anim_free(&a);
    if (synth_sphere(&a, 5, 7, 4))
        return -1;
    assert_int_equal(test_save_anim(dir, &a, "sphere.pc2", 1), 0);
    rpl_anim_free(&a);
    /* large enough for rate control to have a range of rates (362 vertices, 24 frames) */
    if (synth_sphere(&a, 16, 24, 24))
        return -1;
    assert_int_equal(test_save_anim(dir, &a, "ball.pc2", 1), 0);
    rpl_anim_free(&a);
    /* the time-varying hierarchy's case: a sphere morphing into a stretched bumpy shape */
    if (synth_morph(&a, 12, 16, 12))
        return -1;
    assert_int_equal(test_save_anim(dir, &a, "morph.pc2", 1), 0);
    rpl_anim_free(&a);
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    test_remove_tree(dir);
    free(dir);
    return 0;
}

static void test_help_version_usage(void **state)
{
    (void)state;
    assert_int_equal(run("--help"), 0);
    assert_non_null(strstr(io.out, "exit codes"));
    assert_non_null(strstr(io.out, "3  I/O error"));
    assert_int_equal(run("--version"), 0);
    assert_non_null(strstr(io.out, rpl_version_string()));
    assert_int_equal(run("%s", ""), 2);
    assert_int_equal(run("frobnicate"), 2);
    assert_non_null(strstr(io.err, "unknown command 'frobnicate'"));
    const char *cmds[] = {"info", "convert", "eval", "pyramid", "encode", "decode", "rd"};
    for (int i = 0; i < 7; i++) {
        assert_int_equal(run("%s --help", cmds[i]), 0);
        assert_non_null(strstr(io.out, "usage: ripple"));
        assert_int_equal(run("%s --no-such-option", cmds[i]), 2);
    }
    assert_int_equal(run("info"), 2);
    assert_int_equal(run("info --max-vertices 0 grid.pc2"), 2);
    assert_int_equal(run("info --max-vertices x grid.pc2"), 2);
    assert_int_equal(run("convert grid.pc2"), 2);
    assert_non_null(strstr(io.err, "-o"));
    assert_int_equal(run("eval grid.pc2"), 2);
}

/* One help test per subcommand: its help lists the common options that apply to it and no
 * other, and those it does not list are refused (exit 2) rather than ignored. */
static const char opt_mesh[] = "  --mesh FILE", opt_out[] = "  -o, --output", opt_force[] =
                                                                           "  -f, --force";

static void check_help(const char *cmd, int mesh, int out, int force, const char *own)
{
    if (run("%s --help", cmd) != 0)
        fail_msg("ripple %s --help did not exit 0", cmd);
    char want[64];
    snprintf(want, sizeof want, "usage: ripple %s ", cmd);
    assert_non_null(strstr(io.out, want));
    const struct {
        const char *line;
        int listed;
        const char *use; /* the option in use, where the command then refuses it */
    } o[] = {{opt_mesh, mesh, "--mesh grid.obj"}, {opt_out, out, "-o x.out"},
             {opt_force, force, "-f"}, {"  -q, --quiet", 1, NULL}, {"  --json", 1, NULL},
             {"  --max-vertices N", 1, NULL}, {"  -h, --help", 1, NULL}};
    for (size_t i = 0; i < sizeof o / sizeof *o; i++)
        if (!strstr(io.out, o[i].line) != !o[i].listed)
            fail_msg("ripple %s --help %s '%s'", cmd, o[i].listed ? "lacks" : "lists",
                     o[i].line);
    if (own && !strstr(io.out, own))
        fail_msg("ripple %s --help lacks its own option '%s'", cmd, own);
    for (size_t i = 0; i < sizeof o / sizeof *o; i++) {
        if (o[i].listed || !o[i].use)
            continue;
        int rc = run("%s %s grid.pc2", cmd, o[i].use);
        if (rc != 2 || !strstr(io.err, "option") || !strstr(io.err, "--help"))
            fail_msg("ripple %s %s: exit %d (%s), not a usage error", cmd, o[i].use, rc,
                     io.err);
    }
}

static void test_help_info(void **state) { (void)state; check_help("info", 1, 0, 0, NULL); }
static void test_help_convert(void **state) { (void)state; check_help("convert", 1, 1, 1, NULL); }
static void test_help_eval(void **state) { (void)state; check_help("eval", 1, 0, 1, "--per-frame"); }
static void test_help_pyramid(void **state) { (void)state; check_help("pyramid", 1, 1, 1, "--export-level"); }
static void test_help_encode(void **state) { (void)state; check_help("encode", 1, 1, 1, "--bpvf"); }
static void test_help_decode(void **state) { (void)state; check_help("decode", 0, 1, 1, "--first"); }
static void test_help_rd(void **state) { (void)state; check_help("rd", 1, 1, 1, "--codec"); }

static void test_info(void **state)
{
    (void)state;
    assert_int_equal(run("info grid.pc2"), 0);
    assert_non_null(strstr(io.out, "vertices      63"));
    assert_non_null(strstr(io.out, "frames        10"));
    assert_int_equal(run("info --json grid.pc2"), 0);
    const char *keys[] = {"\"vertices\":63", "\"triangles\":96", "\"frames\":10",
                          "\"boundary_loops\":1", "\"components\":1", "\"euler\":1",
                          "\"nonmanifold_edges\":0"};
    for (size_t i = 0; i < sizeof keys / sizeof *keys; i++)
        assert_non_null(strstr(io.out, keys[i]));
    assert_int_equal(run("info --json sphere.pc2 grid.pc2"), 0);
    assert_non_null(strstr(io.out, "\"files\":["));
    assert_non_null(strstr(io.out, "\"euler\":2"));
    /* over a limit: bad input, and the message says which limit */
    assert_int_equal(run("info --max-vertices 10 grid.pc2"), 1);
    assert_non_null(strstr(io.err, "grid.pc2"));
    /* one bad file among good ones: the good ones are still described, the code is 3 */
    assert_int_equal(run("info grid.pc2 missing.pc2"), 3);
    assert_non_null(strstr(io.out, "grid.pc2"));
    assert_non_null(strstr(io.err, "missing.pc2"));
}

static void test_bad_input_messages(void **state)
{
    (void)state;
    char *p = test_join(dir, "bad.obj");
    test_write_text(p, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n");
    free(p);
    assert_int_equal(run("info bad.obj"), 1);
    assert_non_null(strstr(io.err, "bad.obj:4"));
    p = test_join(dir, "nan.obj");
    test_write_text(p, "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
    free(p);
    assert_int_equal(run("info nan.obj"), 1);
    assert_non_null(strstr(io.err, "nan.obj:2"));
    p = test_join(dir, "short.pc2");
    test_write_text(p, "POINTCACHE2");
    free(p);
    assert_int_equal(run("info short.pc2 --mesh grid.obj"), 1);
    assert_non_null(strstr(io.err, "short.pc2"));
}

static void test_convert_round_trip(void **state)
{
    (void)state;
    assert_int_equal(run("convert grid.pc2 -o grid.mdd"), 0);
    assert_int_equal(run("convert grid.mdd -o 'seq_%%03d.obj'"), 0);
    assert_int_equal(run("convert 'seq_%%03d.obj' -o back.pc2"), 0);
    /* back.pc2 equals grid.pc2 byte for byte: every format kept every float */
    test_assert_same_files(dir, "grid.pc2", "back.pc2");
    /* existing output kept without --force (exit 3), replaced with it */
    assert_int_equal(run("convert grid.pc2 -o back.pc2"), 3);
    assert_non_null(strstr(io.err, "back.pc2"));
    assert_non_null(strstr(io.err, "--force"));
    assert_int_equal(run("convert grid.pc2 -o back.pc2 --force"), 0);
    assert_int_equal(run("convert missing.pc2 -o x.pc2"), 3);
}

static void test_eval(void **state)
{
    (void)state;
    /* a sequence against itself: exactly zero for every metric */
    assert_int_equal(run("eval --json grid.pc2 grid.pc2 --bytes 1000"), 0);
    const char *zeros[] = {"\"rms\":0,", "\"max_error\":0,", "\"kg\":0,",
                           "\"normal_mean_deg\":0,", "\"normal_rms_deg\":0,",
                           "\"normal_p95_deg\":0,", "\"sted\":0,", "\"sted_s\":0,",
                           "\"sted_t\":0"};
    for (size_t i = 0; i < sizeof zeros / sizeof *zeros; i++)
        assert_non_null(strstr(io.out, zeros[i]));
    assert_non_null(strstr(io.out, "\"frames\":10"));
    assert_non_null(strstr(io.out, "\"vertices\":63"));
    /* bpvf = 8 * 1000 / (63 * 10) */
    char expect[64];
    snprintf(expect, sizeof expect, "\"bpvf\":%.17g", 8000.0 / 630.0);
    assert_non_null(strstr(io.out, expect));
    /* a known shift: max error = 0.001 (as float) / diagonal, not zero */
    assert_int_equal(run("eval grid.pc2 shifted.pc2 --mesh grid.obj"), 0);
    assert_non_null(strstr(io.out, "KG error"));
    assert_int_equal(run("eval --json grid.pc2 shifted.pc2 --mesh grid.obj"), 0);
    assert_null(strstr(io.out, "\"rms\":0,"));
    /* different meshes: bad input naming both files */
    assert_int_equal(run("eval grid.pc2 sphere.pc2"), 1);
    assert_non_null(strstr(io.err, "sphere.pc2"));
    assert_non_null(strstr(io.err, "vertices"));
    assert_int_equal(run("eval grid.pc2 grid.pc2 --bytes 5 --stream grid.pc2"), 2);
    assert_int_equal(run("eval grid.pc2 grid.pc2 --stream nope.rpl"), 3);
    /* the same triangles in another order, each from another corner (what a stream that let
     * the triangle order go decodes to): the same numbers; one triangle's winding flipped: a
     * different mesh, named by the triangle */
    rpl_anim a;
    assert_int_equal(synth_grid(&a, 8, 6, 10), RPL_OK);
    const uint32_t nt = a.mesh.ntris;
    uint32_t *t = a.mesh.tris, *r = malloc(12 * (size_t)nt);
    assert_non_null(r);
    for (uint32_t i = 0; i < nt; i++)
        for (int c = 0; c < 3; c++)
            r[3 * i + c] = t[3 * (nt - 1 - i) + (c + i) % 3];
    memcpy(t, r, 12 * (size_t)nt);
    free(r);
    assert_int_equal(test_save_anim(dir, &a, "grid_r.pc2", 1), 0);
    assert_int_equal(run("eval --json grid.pc2 grid_r.pc2"), 0);
    for (size_t i = 0; i < sizeof zeros / sizeof *zeros; i++)
        assert_non_null(strstr(io.out, zeros[i]));
    uint32_t x = t[3 * 5 + 1];
    t[3 * 5 + 1] = t[3 * 5 + 2];
    t[3 * 5 + 2] = x;
    assert_int_equal(test_save_anim(dir, &a, "grid_w.pc2", 1), 0);
    rpl_anim_free(&a);
    assert_int_equal(run("eval grid.pc2 grid_w.pc2"), 1);
    assert_non_null(strstr(io.err, "triangle 5 "));
    assert_non_null(strstr(io.err, "connectivity differs"));
}

static void test_pyramid(void **state)
{
    (void)state;
    assert_int_equal(run("pyramid sphere.pc2"), 0);
    assert_non_null(strstr(io.out, "reconstruction error"));
    assert_int_equal(run("pyramid --json --ratio 0.5 --min-vertices 8 sphere.pc2"), 0);
    assert_non_null(strstr(io.out, "\"levels\":[{\"vertices\":30,"));
    assert_non_null(strstr(io.out, "\"detail_rms_normal\":"));
    assert_non_null(strstr(io.out, "\"detail_rms_tangent\":"));
    assert_non_null(strstr(io.out, "\"euler\":2,"));
    const char *rec = strstr(io.out, "\"reconstruction_error\":{\"wavelet\":");
    assert_non_null(rec);
    double e = strtod(rec + strlen("\"reconstruction_error\":{\"wavelet\":"), NULL);
    assert_true(e >= 0 && e < 1e-9);
    /* a level as a mesh people can look at */
    assert_int_equal(run("pyramid sphere.pc2 --min-vertices 8 --export-level 1 -o level1.obj"), 0);
    assert_int_equal(run("info --json level1.obj"), 0);
    assert_non_null(strstr(io.out, "\"euler\":2"));
    assert_int_equal(run("pyramid sphere.pc2 --min-vertices 8 --export-level 1 -o level1.obj"), 3); /* exists */
    assert_int_equal(run("pyramid sphere.pc2 --export-level 99 -o l99.obj"), 2);
    assert_int_equal(run("pyramid sphere.pc2 --export-level 1"), 2);
    assert_int_equal(run("pyramid sphere.pc2 --ratio 1.5"), 2);
    assert_int_equal(run("pyramid sphere.pc2 --frame 4"), 2);
    assert_int_equal(run("pyramid"), 2);
}

/* ripple info on a .rpl stream: counts, blocks, size and rate split; damage is reported with
 * the byte. */
static void test_stream_info(void **state)
{
    (void)state;
    assert_int_equal(run("encode sphere.pc2 -o sphere.rpl --force"), 0);
    assert_int_equal(run("info --json sphere.rpl"), 0);
    const char *keys[] = {"\"format\":\"rpl\"", "\"vertices\":30", "\"triangles\":56",
                          "\"frames\":4", "\"bytes\":", "\"bpvf\":", "\"blocks\":1",
                          "\"keyframes\":1", "\"window\":32",
                          /* the I-frame, then the 3 P-frames in one window */
                          "\"FRAM\":{\"count\":2,"};
    for (size_t i = 0; i < sizeof keys / sizeof *keys; i++)
        if (!strstr(io.out, keys[i]))
            fail_msg("ripple info --json sphere.rpl lacks %s: %s", keys[i], io.out);
    assert_int_equal(run("info sphere.rpl"), 0);
    assert_non_null(strstr(io.out, "rate split"));
    /* a damaged copy: the checksum names the byte */
    char *p = test_join(dir, "sphere.rpl");
    size_t n = 0;
    unsigned char *b = test_read_file(p, &n);
    assert_non_null(b);
    b[n - 20] ^= 0x40;
    char *q = test_join(dir, "damaged.rpl");
    assert_int_equal(test_write_file(q, b, n), 0);
    assert_int_equal(run("info damaged.rpl"), 1);
    assert_non_null(strstr(io.err, "damaged.rpl: byte "));
    free(b);
    free(p);
    free(q);
}


/* The adaptive hierarchy from the command line: encode with it (stats line and JSON), the
 * block list in ripple info, decode back to the same frames the encoder reports, the same
 * bytes with two threads, ripple pyramid --hierarchy adaptive, and bad option values. */
static void test_adaptive_cli(void **state)
{
    (void)state;
    assert_int_equal(run("encode morph.pc2 -o am.rpl --hierarchy adaptive --block-threshold "
                         "0.001 --min-block 2 --adapt-first-level 0 --block-trial off --force"), 0);
    assert_non_null(strstr(io.out, "adaptive hierarchy:"));
    assert_int_equal(run("encode morph.pc2 -o am2.rpl --hierarchy adaptive --block-threshold "
                         "0.001 --min-block 2 --adapt-first-level 0 --block-trial off --threads 2 --json --force"), 0);
    assert_true(json_number("blocks") > 1);
    assert_true(json_number("swaps") > 0);
    assert_true(json_number("transition_bytes") > 0);
    assert_non_null(strstr(io.out, "\"block_list\":[{\"first_frame\":0,"));
    assert_non_null(strstr(io.out, "\"random_access\":false"));
    assert_int_equal(run("encode morph.pc2 -o am3.rpl --hierarchy adaptive --block-threshold "
                         "0.001 --min-block 2 --adapt-first-level 0 --block-trial off --blocks --force"), 0);
    assert_non_null(strstr(io.out, "teleports  hierarchy B"));
    assert_non_null(strstr(io.out, "seamless"));
    /* the thread count does not change the bytes */
    test_assert_same_files(dir, "am.rpl", "am2.rpl");
    assert_int_equal(run("info am.rpl"), 0);
    assert_non_null(strstr(io.out, "seamless"));
    assert_non_null(strstr(io.out, "block 1 "));
    assert_non_null(strstr(io.out, "transition"));
    assert_int_equal(run("info --json am.rpl"), 0);
    assert_non_null(strstr(io.out, "\"block_list\":[{\"first_frame\":0,"));
    assert_non_null(strstr(io.out, "\"kind\":\"seamless\""));
    assert_int_equal(run("decode am.rpl -o am_dec.pc2 --force"), 0);
    assert_int_equal(run("eval morph.pc2 am_dec.pc2 --json"), 0);
    assert_true(json_number("max_error") < 0.01);
    /* the same with I-frame blocks and keyframes */
    assert_int_equal(run("encode morph.pc2 -o ai.rpl --hierarchy adaptive --block-start iframe "
                         "--block-trial off --block-threshold 0.001 --min-block 2 --adapt-first-level 0 --keyframe-interval 5 "
                         "--teleport off --force"), 0);
    assert_int_equal(run("decode ai.rpl -o ai_dec.pc2 --first 6 --count 3 --force"), 0);
    /* the adapted hierarchy of a frame */
    assert_int_equal(run("pyramid morph.pc2 --hierarchy adaptive --frame 11"), 0);
    assert_non_null(strstr(io.out, "adapted to frames 1..11"));
    assert_non_null(strstr(io.out, "quadric error on frame 11"));
    assert_int_equal(run("pyramid morph.pc2 --hierarchy adaptive --frame 11 --json"), 0);
    assert_true(json_number("quadric_error_adapted") < json_number("quadric_error_static"));
    /* usage errors name the option */
    assert_int_equal(run("encode morph.pc2 -o x.rpl --hierarchy dynamic"), 2);
    assert_non_null(strstr(io.err, "--hierarchy"));
    assert_int_equal(run("encode morph.pc2 -o x.rpl --block-threshold 1.5"), 2);
    assert_non_null(strstr(io.err, "--block-threshold"));
    assert_int_equal(run("encode morph.pc2 -o x.rpl --teleport maybe"), 2);
    assert_int_equal(run("encode morph.pc2 -o x.rpl --min-block 0"), 2);
    assert_int_equal(run("encode morph.pc2 -o x.rpl --block-start later"), 2);
    assert_int_equal(run("pyramid morph.pc2 --hierarchy dynamic"), 2);
    assert_false(exists("x.rpl"));
}

/* The tuning options take the library's ranges (rpl_encoder_param_bounds(): one table): what
 * the encoder accepts is accepted (lambda 5e5, once above the CLI's own 1e5), what it refuses
 * is a usage error naming the range, each end as the table has it. */
static void test_option_bounds(void **state)
{
    (void)state;
    assert_int_equal(run("encode ball.pc2 -o lam.rpl --lambda 5e5 -q"), 0);
    assert_int_equal(run("encode ball.pc2 -o tr.rpl --tangent-ratio 0.005 -q"), 0);
    static const struct {
        const char *args, *message;
    } bad[] = {
        {"--lambda 1e6", "--lambda needs a number in [0, 1000000), not '1e6'"},
        {"--tangent-ratio 0", "--tangent-ratio needs a number in (0, 100], not '0'"},
        {"--sweeps 65", "--sweeps needs a whole number in [0, 64], not '65'"},
        {"--sweeps 2.5", "--sweeps needs a whole number in [0, 64]"},
        {"--long-term-lag 1", "--long-term-lag needs a whole number in [2, 64] or -1, 0 (or "
                              "auto, off), not '1'"},
        {"--step 0", "--step needs a number in (0, 1], not '0'"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_int_equal(test_run_ripple(dir, &io, 0, "encode ball.pc2 -o no.rpl %s",
                                         bad[i].args), 2);
        if (!strstr(io.err, bad[i].message))
            fail_msg("%s: no '%s' in: %s", bad[i].args, bad[i].message, io.err);
    }
    assert_false(exists("no.rpl"));
}

static void test_encode_rate_control(void **state)
{
    (void)state;
    assert_int_equal(run("encode ball.pc2 -o b.rpl --bpvf 3 --json"), 0);
    assert_true(fabs(json_number("bpvf") / 3 - 1) <= 0.05);
    assert_true(json_number("passes") >= 1);
    assert_int_equal(run("encode ball.pc2 -o b.rpl --bpvf 3"), 3); /* exists */
    assert_int_equal(run("encode ball.pc2 -o b.rpl -f --max-error 0.002 --json"), 0);
    double measured = json_number("max_error");
    assert_true(measured > 0 && measured <= 0.002);
    assert_int_equal(run("decode b.rpl -o b_dec.pc2 -f"), 0);
    assert_int_equal(run("eval ball.pc2 b_dec.pc2 --mesh ball.obj --json"), 0);
    assert_true(json_number("max_error") <= 0.002);
    assert_int_equal(run("encode ball.pc2 -o q.rpl --quality 60 -q"), 0);
    assert_int_equal(strlen(io.out), 0);

    /* an unreachable target: exit 1, a message, no output */
    assert_int_equal(run("encode ball.pc2 -o low.rpl --bpvf 0.01"), 1);
    assert_non_null(strstr(io.err, "unreachable"));
    assert_false(exists("low.rpl"));

    /* conflicts and bad values: usage errors naming the option */
    static const struct {
        const char *args, *needle;
    } bad[] = {
        {"--bpvf 2 --step 0.001", "--step"},    {"--step 0.001 --bpvf 2", "--bpvf"},
        {"--bpvf 2 --quality 50", "--quality"}, {"--max-error 0.01 --bpvf 2", "--bpvf"},
        {"--quality 0", "--quality"},           {"--quality 101", "--quality"},
        {"--max-error -1", "--max-error"},      {"--bpvf abc", "--bpvf"},
        {"--bpvf 0", "--bpvf"},                 {"--max-error nan", "--max-error"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        assert_int_equal(run("encode ball.pc2 -o c.rpl %s", bad[i].args), 2);
        assert_non_null(strstr(io.err, bad[i].needle));
    }
    assert_false(exists("c.rpl"));
}

static const char rd_header[] =
    "sequence,input,codec,setting,bytes,bpvf,bpvf_mesh,bpvf_hier,bpvf_frames,bpvf_other,"
    "passes,rel_step,frames,vertices,diagonal,rms,max_error,max_error_abs,kg,normal_mean_deg,"
    "normal_rms_deg,normal_p95_deg,normal_count,normal_degenerate,sted,sted_s,sted_t,encode_s,"
    "decode_s\n";

/* Checks rd's CSV: the header, n rows, bpvf increasing, each near its target (rates) */
static void check_csv(const char *name, int n, const double *rates)
{
    char *p = test_join(dir, name);
    size_t len = 0;
    char *t = test_read_file(p, &len);
    free(p);
    assert_non_null(t);
    assert_true(len > strlen(rd_header));
    assert_memory_equal(t, rd_header, strlen(rd_header));
    char *line = t + strlen(rd_header);
    double prev = 0;
    int rows = 0;
    while (*line) {
        char *nl = strchr(line, '\n');
        assert_non_null(nl);
        *nl = 0;
        /* the 6th field is bpvf */
        char *f = line;
        for (int k = 0; k < 5; k++) {
            f = strchr(f, ',');
            assert_non_null(f);
            f++;
        }
        double bpvf = strtod(f, NULL);
        assert_true(bpvf > prev);
        if (rates)
            assert_true(fabs(bpvf / rates[rows] - 1) <= 0.05);
        prev = bpvf;
        rows++;
        line = nl + 1;
    }
    assert_int_equal(rows, n);
    free(t);
}

static void test_rd(void **state)
{
    (void)state;
    assert_int_equal(run("rd --help"), 0);
    assert_non_null(strstr(io.out, "usage: ripple rd"));
    assert_int_equal(run("--help"), 0);
    assert_non_null(strstr(io.out, "  rd IN"));

    const double rates[] = {1.5, 3, 6};
    assert_int_equal(run("rd ball.pc2 --rates 0.01,1.5,3,6 -o rd.csv"), 0);
    assert_non_null(strstr(io.err, "skipping 0.01 bpvf"));
    check_csv("rd.csv", 3, rates);
    assert_int_equal(run("rd ball.pc2 --rates 1.5 -o rd.csv"), 3); /* exists */
    assert_int_equal(run("rd ball.pc2 --steps 0.02,0.001 -o rd2.csv --json"), 0);
    assert_non_null(strstr(io.out, "\"points\""));
    check_csv("rd2.csv", 2, NULL);
    /* the encoder's tuning options apply to every point: plain rounding (lambda 0) costs
     * more bytes at the same step than the default rate-distortion optimisation */
    assert_int_equal(run("rd ball.pc2 --steps 0.002 -o t0.csv --lambda 0 --relax isotropic"), 0);
    assert_int_equal(run("rd ball.pc2 --steps 0.002 -o t1.csv"), 0);
    {
        char *p0 = test_join(dir, "t0.csv"), *p1 = test_join(dir, "t1.csv");
        FILE *f0 = fopen(p0, "r"), *f1 = fopen(p1, "r");
        free(p0);
        free(p1);
        char l0[512], l1[512];
        unsigned long b0 = 0, b1 = 0;
        assert_non_null(f0);
        assert_non_null(f1);
        assert_non_null(fgets(l0, sizeof l0, f0)); /* headers */
        assert_non_null(fgets(l1, sizeof l1, f1));
        assert_int_equal(fscanf(f0, "ball,ball.pc2,ripple,step=0.002,%lu", &b0), 1);
        assert_int_equal(fscanf(f1, "ball,ball.pc2,ripple,step=0.002,%lu", &b1), 1);
        fclose(f0);
        fclose(f1);
        assert_true(b0 > b1);
    }
    /* nothing reachable: exit 1 and no CSV */
    assert_int_equal(run("rd ball.pc2 --rates 0.01,0.02 -o none.csv"), 1);
    assert_false(exists("none.csv"));

    static const struct {
        const char *args, *needle;
    } bad[] = {
        {"ball.pc2 -o u.csv", "--rates"},
        {"ball.pc2 --rates 1,x -o u.csv", "--rates"},
        {"ball.pc2 --rates 1,-2 -o u.csv", "--rates"},
        {"ball.pc2 --steps 2 -o u.csv", "--steps"},
        {"ball.pc2 --rates 1 --steps 0.1 -o u.csv", "--steps"},
        {"ball.pc2 --rates 1 -o ball.pc2 -f", "replace the input"},
        {"ball.pc2 --rates 1", "-o"},
        {"--rates 1 -o u.csv", "no input"},
        {"ball.pc2 --rates 1 -o u.csv --plot u.gif", "--plot"},
        {"ball.pc2 --rates 1 -o u.png --plot u.png", "--plot"},
        {"ball.pc2 --rates 1 -o u.csv --lambda x", "--lambda"},
        {"ball.pc2 --rates 1 -o u.csv --sweep-start middle", "--sweep-start"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        assert_int_equal(run("rd %s", bad[i].args), 2);
        assert_non_null(strstr(io.err, bad[i].needle));
    }
    assert_false(exists("u.csv"));

    const char *have = getenv("RPL_HAVE_PLOT");
    if (!have || strcmp(have, "1")) {
        assert_int_equal(run("rd ball.pc2 --rates 2 -o p.csv --plot p.png"), 2);
        assert_non_null(strstr(io.err, "built without cairo"));
        return;
    }
    assert_int_equal(run("rd ball.pc2 --rates 1.5,3 -o p.csv --plot p.png"), 0);
    char *p = test_join(dir, "p.png");
    size_t len = 0;
    unsigned char *png = test_read_file(p, &len);
    free(p);
    assert_non_null(png);
    assert_true(len > 1000);
    assert_memory_equal(png, "\x89PNG\r\n\x1a\n", 8);
    free(png);
    assert_int_equal(run("rd ball.pc2 --steps 0.01,0.002 -o s.csv --plot p.svg"), 0);
    p = test_join(dir, "p.svg");
    char *svg = test_read_file(p, &len);
    free(p);
    assert_non_null(svg);
    assert_non_null(strstr(svg, "<svg"));
    assert_non_null(strstr(svg, "</svg>"));
    free(svg);
    /* an existing plot is kept without --force, replaced with it */
    assert_int_equal(run("rd ball.pc2 --steps 0.01 -o s2.csv --plot p.svg"), 3);
    assert_false(exists("s2.csv"));
    assert_int_equal(run("rd ball.pc2 --steps 0.01 -o s2.csv --plot p.svg -f"), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_help_version_usage),
        cmocka_unit_test(test_help_info),
        cmocka_unit_test(test_help_convert),
        cmocka_unit_test(test_help_eval),
        cmocka_unit_test(test_help_pyramid),
        cmocka_unit_test(test_help_encode),
        cmocka_unit_test(test_help_decode),
        cmocka_unit_test(test_help_rd),
        cmocka_unit_test(test_info),
        cmocka_unit_test(test_bad_input_messages),
        cmocka_unit_test(test_convert_round_trip),
        cmocka_unit_test(test_eval),
        cmocka_unit_test(test_pyramid),
        cmocka_unit_test(test_stream_info),
        cmocka_unit_test(test_adaptive_cli),
        cmocka_unit_test(test_option_bounds),
        cmocka_unit_test(test_encode_rate_control),
        cmocka_unit_test(test_rd),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
