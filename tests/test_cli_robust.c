/* The ripple program on hostile and damaged input (issue 15): every command reading a .rpl
 * accepts only a stream the library finishes cleanly and leaves no output otherwise (cut,
 * trailing bytes, a bad END, a flipped bit, whole and partial decodes, the decode corpus, the
 * shared reproducers); --max-memory; readers that allocate nothing from a count a small file
 * announces; extreme coordinates through encode and decode; directories named as files;
 * outputs that are inputs; signals during a write; messages said once. Runs the built binary
 * ($RPL_RIPPLE). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <float.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <ripple/decoder.h>
#include <ripple/encoder.h>
#include <ripple/io.h>

#include "common/crc32c.h"
#include "support.h"
#include "synth.h"

/* Built with AddressSanitizer (gcc says __SANITIZE_ADDRESS__, clang __has_feature): the
 * ripple binary is too, and cannot run under an address-space cap. */
#if defined(__SANITIZE_ADDRESS__)
#define RPL_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define RPL_TEST_ASAN 1
#endif
#endif
#ifndef RPL_TEST_ASAN
#define RPL_TEST_ASAN 0
#endif

static char *dir;
static test_output io;
static int have_edit; /* ripple edit is built (jansson, libpng) */
static uint8_t *good;   /* grid.rpl: 4 random-access blocks of 3 frames */
static size_t good_size;

#define run(...) test_run_ripple(dir, &io, 0, __VA_ARGS__)
#define exists(name) test_exists(dir, name)

static void put(const char *name, const void *data, size_t n)
{
    char *p = test_join(dir, name);
    assert_int_equal(test_write_file(p, data, n), 0);
    free(p);
}

static int setup(void **state)
{
    (void)state;
    dir = test_scratch_dir("cli-robust");
    rpl_anim a;
    if (synth_grid(&a, 8, 6, 12))
        return -1;
    if (test_save_anim(dir, &a, "grid.pc2", 1))
        return -1;
    rpl_encoder_params ep;
    rpl_encoder_default_params(&ep);
    ep.keyframe_interval = 3;
    if (rpl_encode_anim(&a, &ep, &good, &good_size, NULL, NULL))
        return -1;
    char *p = test_join(dir, "grid.rpl");
    if (test_write_file(p, good, good_size))
        return -1;
    free(p);
    rpl_anim_free(&a);
    p = test_join(dir, "id.json");
    test_write_text(p, "{\"edits\": []}"); /* no edit: any stream */
    free(p);
    have_edit = test_run_ripple(dir, &io, 0, "edit --help") == 0;
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    test_remove_tree(dir);
    free(dir);
    free(good);
    return 0;
}

/* Fails when a file of the scratch folder starts with prefix, or is a temporary of one
 * (".prefix..."). */
static void assert_no_output(const char *sub, const char *prefix)
{
    char *path = sub ? test_join(dir, sub) : test_join(dir, ".");
    DIR *d = opendir(path);
    free(path);
    assert_non_null(d);
    struct dirent *e;
    char tmp[256];
    snprintf(tmp, sizeof tmp, ".%s", prefix);
    while ((e = readdir(d)))
        if ((*prefix && !strncmp(e->d_name, prefix, strlen(prefix))) ||
            (!strncmp(e->d_name, tmp, strlen(tmp)) && strcmp(e->d_name, ".") &&
             strcmp(e->d_name, "..")))
            fail_msg("%s%s%s is left behind", sub ? sub : "", sub ? "/" : "", e->d_name);
    closedir(d);
}

static uint32_t le32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* Offset of the first chunk with tag t of the good stream. */
static size_t find_chunk(const char *t)
{
    size_t pos = (size_t)good[10] | (size_t)good[11] << 8; /* header_size */
    while (pos + 12 <= good_size) {
        if (!memcmp(good + pos, t, 4))
            return pos;
        pos += 12 + le32(good + pos + 4);
    }
    fail_msg("no %s chunk", t);
    return 0;
}

/* Recomputes the CRC of the chunk starting at pos in s. */
static void fix_crc(uint8_t *s, size_t pos)
{
    const size_t len = le32(s + pos + 4);
    const uint32_t c = rpl_crc32c(0, s + pos, 8 + len);
    for (int k = 0; k < 4; k++)
        s[pos + 8 + len + k] = (uint8_t)(c >> 8 * k);
}

/* Every command that reads bad.rpl must fail with exit 1, name it and a byte, and leave no
 * output: a whole decode, partial decodes (a seek past the damage, and one frame at the
 * start), info, and edit. */
static void expect_refused(const char *what)
{
    static const char *const decodes[] = {"", "--first 6 --count 2", "--first 0 --count 1",
                                          "--first 4 --count 1"};
    for (size_t i = 0; i < sizeof decodes / sizeof *decodes; i++) {
        int rc = run("decode bad.rpl -o out.pc2 %s", decodes[i]);
        if (rc != 1 || !strstr(io.err, "bad.rpl: ") || !strstr(io.err, "byte "))
            fail_msg("%s: ripple decode %s: exit %d: %s", what, decodes[i], rc, io.err);
        assert_no_output(NULL, "out.");
    }
    int rc = run("info bad.rpl");
    if (rc != 1 || !strstr(io.err, "bad.rpl: "))
        fail_msg("%s: ripple info: exit %d: %s", what, rc, io.err);
    if (have_edit) {
        rc = run("edit bad.rpl -o out.pc2 --script id.json");
        if (rc != 1 || !strstr(io.err, "bad.rpl: "))
            fail_msg("%s: ripple edit: exit %d: %s", what, rc, io.err);
        assert_no_output(NULL, "out.");
    }
}

/* Streams damaged the ways the probe found (issue 15) and a few more, made here from the
 * good one: none is accepted, by any command, whole or in part. */
static void test_damaged_streams(void **state)
{
    (void)state;
    /* the good stream first: everything works */
    assert_int_equal(run("decode grid.rpl -o whole.pc2"), 0);
    assert_int_equal(run("decode grid.rpl -o part.pc2 --first 9 --count 2"), 0);
    assert_int_equal(run("info grid.rpl"), 0);
    assert_non_null(strstr(io.out, "every frame decoded and checked"));
    assert_int_equal(run("eval grid.pc2 grid.rpl -q"), 0);
    if (have_edit)
        assert_int_equal(run("edit grid.rpl -o edited.pc2 --script id.json"), 0);

    const size_t end = good_size - 12, fram = find_chunk("FRAM");
    uint8_t *s = malloc(good_size + 64);
    assert_non_null(s);
    for (int v = 0; v < 8; v++) {
        memcpy(s, good, good_size);
        size_t n = good_size;
        const char *what = "";
        switch (v) {
        case 0: what = "cut by one byte"; n--; break;
        case 1: what = "no END chunk"; n = end; break;
        case 2: what = "a bad END tag"; s[end] = 'X'; fix_crc(s, end); break;
        case 3: what = "a bad END tag, CRC not fixed"; s[end] = 'X'; break;
        case 4: what = "trailing garbage"; memcpy(s + n, "junk!", 5); n += 5; break;
        case 5: what = "a second END"; memcpy(s + n, good + end, 12); n += 12; break;
        case 6: what = "cut in half"; n /= 2; break;
        case 7: what = "a flipped bit in block 0"; s[fram + 20] ^= 0x10; break;
        }
        /* the library refuses it: the verdict the commands must follow */
        char msg[512] = "";
        if (test_decode_all(s, n, NULL, 0, NULL, 0, NULL, msg, sizeof msg) >= 0)
            fail_msg("%s: the library accepts it", what);
        put("bad.rpl", s, n);
        expect_refused(what);
        /* grid.rpl's damaged copies as eval's decoded side (against grid.pc2, its input) */
        int rc = run("eval grid.pc2 bad.rpl");
        if (rc != 1 || !strstr(io.err, "bad.rpl: ") || !strstr(io.err, "byte "))
            fail_msg("%s: ripple eval: exit %d: %s", what, rc, io.err);
    }
    free(s);
}

/* A valid-looking stream announcing 2^20 frames in a few KB (header, index and last block
 * agreeing, checksums fixed): refused once its sizes are known, before an OBJ-sequence output
 * names (and checks) a file per announced frame or edit sizes its frames by the count. */
static void test_frame_count_bound(void **state)
{
    (void)state;
    uint8_t *s = malloc(good_size);
    assert_non_null(s);
    memcpy(s, good, good_size);
    const uint32_t frames = 1u << 20, extra = frames - 12;
    const size_t hs = (size_t)s[10] | (size_t)s[11] << 8;
    memcpy(s + 28, &frames, 4); /* little-endian host assumed, as the writers' tests do */
    const uint32_t hcrc = rpl_crc32c(0, s, hs - 4);
    memcpy(s + hs - 4, &hcrc, 4);
    const size_t indx = find_chunk("INDX");
    const uint32_t nblocks = le32(s + indx + 8);
    uint8_t *last = s + indx + 12 + 16 * (size_t)(nblocks - 1) + 4;
    const uint32_t lf = le32(last) + extra;
    memcpy(last, &lf, 4);
    fix_crc(s, indx);
    size_t pos = hs, blck = 0;
    while (pos + 12 <= good_size) { /* the last BLCK */
        if (!memcmp(s + pos, "BLCK", 4))
            blck = pos;
        pos += 12 + le32(s + pos + 4);
    }
    const uint32_t bf = le32(s + blck + 16) + extra;
    memcpy(s + blck + 16, &bf, 4);
    fix_crc(s, blck);
    put("many.rpl", s, good_size);
    free(s);
    assert_int_equal(run("decode many.rpl -o 'mf_%%07d.obj'"), 1);
    assert_non_null(strstr(io.err, "announces 1048576 frames"));
    assert_no_output(NULL, "mf_");
    if (have_edit) {
        assert_int_equal(run("edit many.rpl -o mf.pc2 --script id.json"), 1);
        assert_non_null(strstr(io.err, "announces 1048576 frames"));
    }
}

/* Every stream of the decode fuzz corpus: ripple decode and info succeed exactly when the
 * library finishes the stream cleanly, and leave no output otherwise. One shell runs them all
 * (a script of the corpus's files), printing "decode-exit info-exit left-output" per file. */
static void test_decode_corpus(void **state)
{
    (void)state;
    const char *root = getenv("RPL_FUZZ_CORPUS");
    char path[4096];
    snprintf(path, sizeof path, "%s/decode", root ? root : "");
    DIR *d = root ? opendir(path) : NULL;
    if (!d) {
        skip();
        return;
    }
    char *script = test_join(dir, "corpus.sh");
    FILE *sh = fopen(script, "w");
    assert_non_null(sh);
    enum { MAX_FILES = 4096 };
    static char names[MAX_FILES][256];
    static int verdict[MAX_FILES];
    int files = 0, accepted = 0;
    struct dirent *e;
    while ((e = readdir(d)) && files < MAX_FILES) {
        if (e->d_name[0] == '.' || strchr(e->d_name, '\''))
            continue;
        char *p = test_join(path, e->d_name);
        size_t n = 0;
        uint8_t *b = test_read_file(p, &n);
        free(p);
        if (!b)
            continue;
        verdict[files] = test_decode_all(b, n, NULL, 0, NULL, 0, NULL, NULL, 0) >= 0;
        free(b);
        snprintf(names[files], sizeof names[files], "%s", e->d_name);
        fprintf(sh, "'%s' decode '%s/%s' -o out.pc2 -q 2>/dev/null; a=$?; "
                    "'%s' info '%s/%s' >/dev/null 2>&1; b=$?; "
                    "l=0; for f in out.pc2 out.obj .out.*; do test -e \"$f\" && l=1; done; "
                    "rm -f out.pc2 out.obj; echo $a $b $l\n",
                getenv("RPL_RIPPLE"), path, e->d_name, getenv("RPL_RIPPLE"), path, e->d_name);
        accepted += verdict[files++];
    }
    closedir(d);
    fclose(sh);
    assert_true(files > 0);
    char cmd[4200];
    snprintf(cmd, sizeof cmd, "cd '%s' && sh corpus.sh >corpus.txt", dir);
    assert_int_equal(system(cmd), 0);
    char *out = test_join(dir, "corpus.txt");
    size_t len = 0;
    char *text = test_read_file(out, &len);
    free(out);
    assert_non_null(text);
    const char *line = text;
    for (int i = 0; i < files; i++) {
        int a = -1, b = -1, left = -1, used = 0;
        if (sscanf(line, "%d %d %d\n%n", &a, &b, &left, &used) != 3)
            fail_msg("corpus.sh printed too little: %s", text);
        line += used;
        const int want = verdict[i] ? 0 : 1;
        if (a != want || b != want || left != verdict[i])
            fail_msg("%s: the library says %s; ripple decode exits %d, info %d, output %s",
                     names[i], verdict[i] ? "fine" : "bad", a, b, left ? "left" : "none");
    }
    print_message("# decode corpus: %d streams, %d accepted by the library and the CLI\n",
                  files, accepted);
    free(text);
    free(script);
}

static const char *repro(const char *name, char *buf, size_t size)
{
    const char *r = getenv("RPL_SHARED_REPRO");
    if (!r)
        return NULL;
    snprintf(buf, size, "%s/%s", r, name);
    struct stat st;
    return stat(buf, &st) == 0 ? buf : NULL;
}

/* The probe's reproducers in ../shared/repro (skipped without them): the four damaged
 * walking-cat streams are refused everywhere; the 2.5 KB bomb is refused under a memory cap;
 * the huge-coordinate animations encode to streams that decode within the asked error. */
static void test_shared_repro(void **state)
{
    (void)state;
    char p[4096];
    if (!repro("cli_exit0_no_end_chunk.rpl", p, sizeof p)) {
        skip();
        return;
    }
    static const char *const damaged[] = {"cli_exit0_no_end_chunk.rpl", "cli_exit0_cut_1_byte.rpl",
                                          "cli_exit0_bad_end_tag.rpl",
                                          "cli_exit0_trailing_garbage.rpl"};
    for (size_t i = 0; i < sizeof damaged / sizeof *damaged; i++) {
        if (!repro(damaged[i], p, sizeof p))
            continue;
        size_t n = 0;
        uint8_t *b = test_read_file(p, &n);
        assert_non_null(b);
        put("bad.rpl", b, n); /* a scratch copy: the shared file is never an output's neighbour */
        free(b);
        expect_refused(damaged[i]);
    }
    if (repro("bomb_2475B_16Mverts.rpl", p, sizeof p)) {
        assert_int_equal(run("decode '%s' -o out.pc2 --max-memory 256M", p), 1);
        assert_non_null(strstr(io.err, "bomb_2475B_16Mverts.rpl"));
        assert_no_output(NULL, "out.");
        assert_int_equal(run("info '%s' --max-memory 256M", p), 1);
    }
    static const char *const huge[] = {"huge_coords_1e34", "fltmax_coords"};
    for (size_t i = 0; i < 2; i++) {
        char name[64];
        snprintf(name, sizeof name, "%s.pc2", huge[i]);
        if (!repro(name, p, sizeof p))
            continue;
        char mesh[4096];
        snprintf(mesh, sizeof mesh, "%.*s.obj", (int)(strlen(p) - 4), p);
        assert_int_equal(run("encode '%s' --mesh '%s' -o huge.rpl -f -q", p, mesh), 0);
        assert_int_equal(run("decode huge.rpl -o huge.pc2 -f -q"), 0);
        assert_int_equal(run("eval '%s' huge.pc2 --mesh '%s' --json", p, mesh), 0);
        const double err = test_json_number(io.out, "max_error");
        if (!(err <= 2.35e-3))
            fail_msg("%s: max error %g of the diagonal, the step 1e-3 allows 2.35e-3", huge[i],
                     err);
    }
}

/* --max-memory: parsed with suffixes, at least what a decoder needs before any stream
 * (rpl_decoder_memory_floor()), passed to the decoder (decode, info, edit, eval's .rpl, rd's
 * points), shown by info, and bounding edit's decoded frames with the decoder. */
static void test_max_memory(void **state)
{
    (void)state;
    static const char *const bad[] = {"0", "x", "12Q", "-5", "1.5", "1e30T", "", "2GX"};
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        assert_int_equal(run("decode grid.rpl -o m.pc2 --max-memory '%s'", bad[i]), 2);
        assert_non_null(strstr(io.err, "--max-memory"));
    }
    assert_false(exists("m.pc2"));
    assert_int_equal(run("decode --help"), 0);
    assert_non_null(strstr(io.out, "--max-memory SIZE"));
    assert_non_null(strstr(io.out, "the default of --max-memory:"));
    assert_non_null(strstr(io.out, "the least it may be:"));
    /* a cap below what any decoder needs before a stream: a usage error, for every command */
    assert_int_equal(run("decode grid.rpl -o m.pc2 --max-memory 4K"), 2);
    assert_non_null(strstr(io.err, "--max-memory '4K' is below"));
    assert_int_equal(run("info grid.rpl --max-memory 4k"), 2);
    if (have_edit)
        assert_int_equal(run("edit grid.rpl -o m.pc2 --script id.json --max-memory 4K"), 2);
    assert_int_equal(run("rd grid.pc2 --steps 0.01 -o m.csv --max-memory 4K"), 2);
    assert_int_equal(run("eval grid.pc2 grid.rpl --max-memory 4K"), 2);
    /* the least cap a decoder accepts, below what this stream's decoder needs: the stream
     * is refused (at its header), nothing written */
    char floor_cap[32];
    snprintf(floor_cap, sizeof floor_cap, "%llu",
             (unsigned long long)rpl_decoder_memory_floor(NULL));
    assert_int_equal(run("decode grid.rpl -o m.pc2 --max-memory %s", floor_cap), 1);
    assert_non_null(strstr(io.err, "grid.rpl"));
    assert_non_null(strstr(io.err, "max_memory"));
    assert_no_output(NULL, "m.");
    assert_int_equal(run("info grid.rpl --max-memory %s", floor_cap), 1);
    assert_int_equal(run("eval grid.pc2 grid.rpl --max-memory %s", floor_cap), 1);
    assert_non_null(strstr(io.err, "grid.rpl"));
    assert_non_null(strstr(io.err, "max_memory"));
    assert_int_equal(run("decode grid.rpl -o m.pc2 --max-memory 1GiB"), 0);
    assert_int_equal(run("eval grid.pc2 grid.rpl --max-memory 1GiB -q"), 0);
    assert_int_equal(run("info --json grid.rpl --max-memory 2G"), 0);
    assert_true(test_json_number(io.out, "max_memory") == 2147483648.0);
    const double need = test_json_number(io.out, "decoder_memory");
    assert_true(need > 0);
    char cap[32];
    snprintf(cap, sizeof cap, "%.0f", need + 1024);
    assert_int_equal(run("decode grid.rpl -o m2.pc2 --max-memory %s", cap), 0);
    if (have_edit) {
        /* the decoder fits, the decoder and the 12 decoded frames do not */
        assert_int_equal(run("edit grid.rpl -o m3.pc2 --script id.json --max-memory %s", cap), 1);
        assert_non_null(strstr(io.err, "--max-memory"));
        assert_no_output(NULL, "m3.");
        snprintf(cap, sizeof cap, "%.0f", need + 63 * 12 * 12);
        assert_int_equal(run("edit grid.rpl -o m3.pc2 --script id.json --max-memory %s", cap), 0);
    }
    assert_int_equal(run("rd grid.pc2 --steps 0.01 -o m.csv --max-memory %s", floor_cap), 1);
    assert_false(exists("m.csv"));
}

/* The readers never allocate from a count a small file announces: each of these few-byte
 * files is refused (exit 1) quickly, even with the address space capped at 256 MiB. */
static void test_readers_bounded(void **state)
{
    (void)state;
    uint8_t h[32];
    memcpy(h, "POINTCACHE2", 12);
    const uint32_t v1 = 1, imax = 0x7fffffffu, big = 1u << 24, frames = 1u << 20;
    memcpy(h + 12, &v1, 4);
    memset(h + 20, 0, 8);
    struct {
        const char *name;
        uint32_t points, samples;
        size_t size;
        const char *needle;
    } pc2[] = {
        {"h12.pc2", 0, 0, 12, "header"},                   /* the magic alone */
        {"hmax.pc2", imax, imax, 32, "max_vertices"},      /* 2^31 - 1 x 2^31 - 1 */
        {"hneg.pc2", 0x80000000u, 0x80000000u, 32, "positive"}, /* 2^31 as int32 */
        {"hlim.pc2", big, frames, 32, "the file ends here"},    /* at the limits, no data */
    };
    for (size_t i = 0; i < sizeof pc2 / sizeof *pc2; i++) {
        memcpy(h + 16, &pc2[i].points, 4);
        memcpy(h + 28, &pc2[i].samples, 4);
        put(pc2[i].name, h, pc2[i].size);
    }
    uint8_t m[8] = {0x00, 0x10, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00}; /* 2^20 frames, 2^24 pts */
    put("hlim.mdd", m, sizeof m);
    char *p = test_join(dir, "huge_index.obj");
    test_write_text(p, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4000000000\n");
    free(p);
    p = test_join(dir, "forward.obj");
    test_write_text(p, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 16777216\n");
    free(p);
#if RPL_TEST_ASAN
    const char *cap = ""; /* the sanitizer's shadow memory needs a huge address space */
#else
    const char *cap = "ulimit -v 262144 && ";
#endif
    static const struct {
        const char *args, *needle;
    } files[] = {
        {"h12.pc2 --mesh grid.obj", "header"},
        {"hmax.pc2 --mesh grid.obj", "max_vertices"},
        {"hneg.pc2 --mesh grid.obj", "positive"},
        {"hlim.pc2 --mesh grid.obj", "the file ends here"},
        {"hlim.mdd --mesh grid.obj", "time table"},
        {"huge_index.obj", "huge_index.obj:4"},
        {"forward.obj", "out of range"},
    };
    for (size_t i = 0; i < sizeof files / sizeof *files; i++) {
        int rc = run("info %s", files[i].args);
        char cmd[256];
        snprintf(cmd, sizeof cmd, "cd '%s' && %s'%s' info %s >/dev/null 2>&1", dir, cap,
                 getenv("RPL_RIPPLE"), files[i].args);
        int status = system(cmd);
        if (rc != 1 || !strstr(io.err, files[i].needle) || !WIFEXITED(status) ||
            WEXITSTATUS(status) != 1)
            fail_msg("info %s: exit %d (%d capped): %s", files[i].args, rc,
                     WEXITSTATUS(status), io.err);
        assert_int_equal(run("encode %s -o never.rpl", files[i].args), 1);
    }
    assert_false(exists("never.rpl"));
}

/* Writes a's frames scaled by s (plus t) as name.pc2 and name.obj. */
static void save_scaled(const rpl_anim *a, const char *name, double s, double t, float nan_at)
{
    rpl_anim b = *a;
    const size_t n = 3 * (size_t)a->mesh.nverts * a->nframes;
    b.frames = malloc(sizeof(float) * n);
    assert_non_null(b.frames);
    for (size_t i = 0; i < n; i++)
        b.frames[i] = (float)(s * a->frames[i] + t);
    if (nan_at != 0)
        b.frames[3 * ((size_t)a->mesh.nverts * 2 + 5) + 1] = nan_at; /* frame 2, vertex 5 */
    char f[64];
    snprintf(f, sizeof f, "%s.pc2", name);
    char *p = test_join(dir, f);
    rpl_write_opts wo;
    memset(&wo, 0, sizeof wo);
    wo.force = 1;
    assert_int_equal(rpl_anim_save(&b, p, &wo, NULL), nan_at != 0 ? RPL_ERR_NONFINITE : RPL_OK);
    if (nan_at != 0) { /* the writer refuses NaN: write the PC2 by hand */
        FILE *o = fopen(p, "wb");
        assert_non_null(o);
        uint8_t h[32] = "POINTCACHE2";
        const int32_t ver = 1, np = (int32_t)a->mesh.nverts, ns = (int32_t)a->nframes;
        const float zero = 0, one = 1;
        memcpy(h + 12, &ver, 4);
        memcpy(h + 16, &np, 4);
        memcpy(h + 20, &zero, 4);
        memcpy(h + 24, &one, 4);
        memcpy(h + 28, &ns, 4);
        fwrite(h, 1, 32, o);
        fwrite(b.frames, sizeof(float), n, o);
        fclose(o);
    }
    free(p);
    snprintf(f, sizeof f, "%s.obj", name);
    p = test_join(dir, f);
    assert_int_equal(rpl_obj_write_mesh(p, &b.mesh, b.frames, 1, NULL), RPL_OK);
    free(p);
    free(b.frames);
}

/* Extreme coordinates through encode, decode and eval: coded within the asked error, or
 * refused with a message and no output. */
static void test_extreme_coordinates(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_grid(&a, 6, 5, 4), RPL_OK);
    const struct {
        const char *name;
        double scale;
        const char *step;
        double bound; /* of the diagonal: 2.35 steps */
    } ok[] = {
        {"e1e-30", 1e-30, "0.001", 2.35e-3}, {"e1e34", 1e34, "0.001", 2.35e-3},
        {"e1e32", 1e32, "0.1", 0.235},       {"emax", FLT_MAX, "0.1", 0.235},
        {"emax3", FLT_MAX, "0.001", 2.35e-3},
    };
    for (size_t i = 0; i < sizeof ok / sizeof *ok; i++) {
        save_scaled(&a, ok[i].name, ok[i].scale, 0, 0);
        assert_int_equal(run("encode %s.pc2 -o %s.rpl --step %s -q", ok[i].name, ok[i].name,
                             ok[i].step), 0);
        int rc = run("decode %s.rpl -o %s_d.pc2 -q", ok[i].name, ok[i].name);
        if (rc)
            fail_msg("%s: the decoder refuses the encoder's stream: %s", ok[i].name, io.err);
        assert_int_equal(run("eval %s.pc2 %s_d.pc2 --mesh %s.obj --json", ok[i].name, ok[i].name,
                             ok[i].name), 0);
        const double err = test_json_number(io.out, "max_error");
        if (!(err <= ok[i].bound))
            fail_msg("%s: max error %g of the diagonal, beyond %g", ok[i].name, err,
                     ok[i].bound);
    }
    /* one point where x is 1e30 and z 3e38: no single coarse step serves both */
    rpl_anim pt = a;
    pt.frames = calloc(3 * (size_t)a.mesh.nverts * a.nframes, sizeof(float));
    assert_non_null(pt.frames);
    for (size_t i = 0; i < 3 * (size_t)a.mesh.nverts * a.nframes; i++)
        pt.frames[i] = i % 3 == 2 ? 3e38f : 1e30f;
    save_scaled(&pt, "point", 1, 0, 0);
    free(pt.frames);
    assert_int_equal(run("encode point.pc2 -o point.rpl"), 1);
    assert_non_null(strstr(io.err, "near the origin"));
    assert_null(strstr(io.err, "encode: encode:")); /* said once */
    assert_no_output(NULL, "point.rpl");
    /* NaN and Inf are refused by the reader, naming frame and vertex */
    save_scaled(&a, "nan", 1, 0, NAN);
    assert_int_equal(run("encode nan.pc2 -o nan.rpl"), 1);
    assert_non_null(strstr(io.err, "frame 2, vertex 5"));
    save_scaled(&a, "inf", 1, 0, INFINITY);
    assert_int_equal(run("info inf.pc2"), 1);
    assert_non_null(strstr(io.err, "frame 2, vertex 5"));
    assert_false(exists("nan.rpl"));
    rpl_anim_free(&a);
}

/* A directory where a file is expected: the message names it and says so. */
static void test_directories(void **state)
{
    (void)state;
    char *p = test_join(dir, "adir.rpl");
    mkdir(p, 0777);
    free(p);
    assert_int_equal(run("decode adir.rpl -o out.pc2"), 3);
    assert_non_null(strstr(io.err, "adir.rpl: is a directory"));
    assert_int_equal(run("decode adir.rpl -o out.pc2 --first 2"), 3);
    assert_non_null(strstr(io.err, "adir.rpl: is a directory"));
    assert_int_equal(run("encode grid.pc2 -o adir.rpl"), 3);
    assert_non_null(strstr(io.err, "adir.rpl: is a directory"));
    assert_int_equal(run("eval grid.pc2 grid.pc2 --stream adir.rpl"), 3);
    assert_non_null(strstr(io.err, "adir.rpl"));
    assert_non_null(strstr(io.err, "directory"));
    if (have_edit) {
        assert_int_equal(run("edit grid.pc2 -o out.pc2 --script adir.rpl"), 3);
        assert_non_null(strstr(io.err, "adir.rpl: is a directory"));
    }
    assert_no_output(NULL, "out.");
}

/* No output may be one of the inputs (the same path, a hard link, a symbolic link), whatever
 * --force says: exit 2, and the input is intact. */
static void test_outputs_are_not_inputs(void **state)
{
    (void)state;
    char *pc2 = test_join(dir, "grid.pc2"), *obj = test_join(dir, "grid.obj");
    size_t n_pc2 = 0, n_obj = 0;
    uint8_t *b_pc2 = test_read_file(pc2, &n_pc2), *b_obj = test_read_file(obj, &n_obj);
    char *hard = test_join(dir, "hard.rpl"), *sym = test_join(dir, "sym.rpl");
    unlink(hard);
    unlink(sym);
    assert_int_equal(link(pc2, hard), 0);
    assert_int_equal(symlink("grid.obj", sym), 0);
    assert_int_equal(run("convert grid.pc2 -o 'seq_%%02d.obj'"), 0);
    static const struct {
        const char *args, *needle;
        int edit;
    } cases[] = {
        {"encode grid.pc2 -o grid.pc2 -f", "grid.pc2: is an input", 0},
        {"encode grid.pc2 -o hard.rpl -f", "the same file as the input grid.pc2", 0},
        {"encode grid.pc2 -o sym.rpl -f", "the same file as the input", 0}, /* the mesh */
        {"convert grid.pc2 -o grid.pc2 -f", "is an input", 0},
        {"convert 'seq_%02d.obj' -o 'seq_%02d.obj' -f", "seq_00.obj: is an input", 0},
        {"rd grid.pc2 --steps 0.01 -o grid.obj -f", "grid.obj: is an input", 0},
        {"pyramid grid.pc2 --export-level 0 -o grid.obj -f", "grid.obj: is an input", 0},
        {"edit grid.pc2 -o grid.pc2 --script id.json -f", "grid.pc2: is an input", 1},
        {"edit grid.pc2 -o hard.rpl --script id.json -f", "the same file as the input", 1},
        {"edit grid.rpl -o grid.rpl --script id.json -f", "grid.rpl: is an input", 1},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        if (cases[i].edit && !have_edit)
            continue;
        int rc = run("%s", cases[i].args);
        if (rc != 2 || !strstr(io.err, cases[i].needle))
            fail_msg("ripple %s: exit %d: %s", cases[i].args, rc, io.err);
    }
    /* the connectivity beside a cache that is the input: its decode refused; the input's
     * own connectivity beside the output is not rewritten (it is already the right one) */
    char *obj2 = test_join(dir, "dec.obj"), *rpl = test_join(dir, "grid.rpl");
    unlink(obj2);
    assert_int_equal(link(rpl, obj2), 0);
    free(rpl);
    assert_int_equal(run("decode grid.rpl -o dec.pc2 -f"), 2);
    assert_non_null(strstr(io.err, "dec.obj: is the same file as the input grid.rpl"));
    assert_false(exists("dec.pc2"));
    assert_int_equal(run("convert grid.pc2 -o grid.mdd -f"), 0);
    /* every input intact */
    test_assert_same_files(dir, "grid.pc2", "hard.rpl");
    size_t n = 0;
    uint8_t *now = test_read_file(pc2, &n);
    assert_int_equal(n, n_pc2);
    assert_memory_equal(now, b_pc2, n);
    free(now);
    now = test_read_file(obj, &n);
    assert_int_equal(n, n_obj);
    assert_memory_equal(now, b_obj, n);
    free(now);
    free(b_pc2);
    free(b_obj);
    free(pc2);
    free(obj);
    free(obj2);
    unlink(hard);
    unlink(sym);
    free(hard);
    free(sym);
}

/* Whether sub/ holds a temporary file (".*.tmp*"); its name into name (cap bytes) if so. */
static int find_temporary(const char *sub, char *name, size_t cap)
{
    char *p = test_join(dir, sub);
    DIR *d = opendir(p);
    free(p);
    if (!d)
        return 0;
    struct dirent *e;
    int found = 0;
    while (!found && (e = readdir(d)))
        if (e->d_name[0] == '.' && strstr(e->d_name, ".tmp") != NULL) {
            snprintf(name, cap, "%s", e->d_name);
            found = 1;
        }
    closedir(d);
    return found;
}

static int has_temporary(const char *sub)
{
    char name[256];
    return find_temporary(sub, name, sizeof name);
}

/* Starts `ripple CMD pipe.rpl -o OUT -q [ARG1 ARG2]` in the scratch folder on a new FIFO
 * pipe.rpl, as a shell starts a foreground command (SIGINT and SIGTERM at their defaults).
 * Returns the pid, with *w the pipe's write end once ripple has opened the other. */
static pid_t start_on_pipe(const char *cmd, const char *out, const char *arg1,
                           const char *arg2, int *w)
{
    char *fifo = test_join(dir, "pipe.rpl");
    unlink(fifo);
    assert_int_equal(mkfifo(fifo, 0600), 0);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        /* ripple leaves an ignored signal ignored (as nohup wants): the child gets the
         * defaults whatever the test runs under (a background job, nohup) */
        signal(SIGHUP, SIG_DFL);
        signal(SIGINT, SIG_DFL);
        signal(SIGQUIT, SIG_DFL);
        signal(SIGTERM, SIG_DFL);
        if (chdir(dir) != 0)
            _exit(99);
        int null = open("/dev/null", O_WRONLY);
        dup2(null, 2);
        execl(getenv("RPL_RIPPLE"), "ripple", cmd, "pipe.rpl", "-o", out, "-q", arg1, arg2,
              (char *)NULL);
        _exit(98);
    }
    /* non-blocking until ripple opens its end, so that a ripple that fails first cannot
     * hang the test */
    *w = -1;
    for (int i = 0; i < 1000 && *w < 0; i++) {
        *w = open(fifo, O_WRONLY | O_NONBLOCK);
        if (*w < 0) {
            assert_int_equal(errno, ENXIO);
            struct timespec ts = {0, 10 * 1000 * 1000};
            nanosleep(&ts, NULL);
        }
    }
    assert_true(*w >= 0);
    fcntl(*w, F_SETFL, fcntl(*w, F_GETFL) & ~O_NONBLOCK);
    free(fifo);
    return pid;
}

/* Sends sig to pid, closes the pipe w and removes it; pid must die of sig. */
static void stop_on_pipe(pid_t pid, int w, int sig)
{
    kill(pid, sig);
    int status = 0;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    close(w);
    char *fifo = test_join(dir, "pipe.rpl");
    unlink(fifo);
    free(fifo);
    assert_true(WIFSIGNALED(status));
    assert_int_equal(WTERMSIG(status), sig);
}

/* ripple decode from a pipe, stopped by sig while it writes: it dies of the signal and
 * leaves nothing in sub/ (its output folder). */
static void interrupted(int sig, const char *sub, const char *out)
{
    int w;
    pid_t pid = start_on_pipe("decode", out, NULL, NULL, &w);
    /* all but the last frames: ripple writes the others and waits for more */
    const size_t part = good_size - 300;
    assert_int_equal(write(w, good, part), (ssize_t)part);
    int seen = 0;
    for (int i = 0; i < 1000 && !(seen = has_temporary(sub)); i++) {
        struct timespec ts = {0, 10 * 1000 * 1000};
        nanosleep(&ts, NULL);
    }
    assert_true(seen);
    stop_on_pipe(pid, w, sig);
    char left[256];
    if (find_temporary(sub, left, sizeof left))
        fail_msg("%s/%s is left behind by signal %d", sub, left, sig);
}

static void test_signals(void **state)
{
    (void)state;
    interrupted(SIGTERM, ".", "sig.pc2");
    assert_no_output(NULL, "sig.");
    char *p = test_join(dir, "frames");
    mkdir(p, 0777);
    free(p);
    interrupted(SIGINT, "frames", "frames");
    assert_no_output("frames", "frame_");
}

/* The signals process pid catches (Linux: the SigCgt mask of /proc/PID/status, bit s - 1
 * for signal s); 0 when it cannot be read. */
static uint64_t caught_signals(pid_t pid)
{
    char path[64], line[256];
    snprintf(path, sizeof path, "/proc/%d/status", (int)pid);
    FILE *f = fopen(path, "r");
    unsigned long long mask = 0;
    while (f && fgets(line, sizeof line, f))
        if (sscanf(line, "SigCgt: %llx", &mask) == 1)
            break;
    if (f)
        fclose(f);
    return mask;
}

/* ripple edit runs the program ripple-edit, and an exec resets caught signals to their
 * defaults: ripple-edit installs its own handler (the library's, which removes its outputs'
 * temporaries) before it opens any input. Seen while it waits for the rest of its stream on
 * a pipe; SIGTERM then ends it as the signal would, leaving nothing. */
static void test_edit_signals(void **state)
{
    (void)state;
    if (!have_edit)
        skip();
    int w;
    pid_t pid = start_on_pipe("edit", "esig.pc2", "--script", "id.json", &w);
    const size_t part = good_size / 2;
    assert_int_equal(write(w, good, part), (ssize_t)part);
    const uint64_t caught = caught_signals(pid);
    stop_on_pipe(pid, w, SIGTERM);
    assert_true(caught >> (SIGTERM - 1) & 1);
    assert_true(caught >> (SIGINT - 1) & 1);
    assert_true(caught >> (SIGHUP - 1) & 1);
    assert_no_output(NULL, "esig.");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_damaged_streams),
        cmocka_unit_test(test_frame_count_bound),
        cmocka_unit_test(test_decode_corpus),
        cmocka_unit_test(test_shared_repro),
        cmocka_unit_test(test_max_memory),
        cmocka_unit_test(test_readers_bounded),
        cmocka_unit_test(test_extreme_coordinates),
        cmocka_unit_test(test_directories),
        cmocka_unit_test(test_outputs_are_not_inputs),
        cmocka_unit_test(test_signals),
        cmocka_unit_test(test_edit_signals),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
