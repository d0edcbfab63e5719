/* The research workflow end to end: `ripple rd` over several inputs into one tidy CSV (the
 * rate split by chunks, every metric), other codecs through command templates (ripple's own
 * CLI as the other codec must measure the same numbers; failing and lying codecs are
 * reported; a codec that hangs is killed at --codec-timeout with what it started, and a
 * signal to rd stops the running codec and removes the work folder), `ripple eval` with a
 * .rpl as the decoded side, and `eval --per-frame`. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <fcntl.h>
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "support.h"
#include "synth.h"

static char *dir;
static test_output io;

#define run(...) test_run_ripple(dir, &io, 0, __VA_ARGS__)
#define json_number(key) test_json_number(io.out, key)
#define exists(name) test_exists(dir, name)

static int setup(void **state)
{
    (void)state;
    dir = test_scratch_dir("cli_rd");
    if (!dir)
        return -1;
    char *sub = test_join(dir, "wave");
    mkdir(sub, 0755);
    free(sub);
    rpl_anim a;
    if (synth_sphere(&a, 12, 16, 12))
        return -1;
    assert_int_equal(test_save_anim(dir, &a, "ball.pc2", 1), 0);
    rpl_anim_free(&a);
    if (synth_grid(&a, 10, 8, 10))
        return -1;
    /* named by its folder: "wave" */
    assert_int_equal(test_save_anim(dir, &a, "wave/anim.pc2", 1), 0);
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

/* A parsed CSV: rows of fields (at most 64 rows of 40 fields), the header first. */
typedef struct csv {
    char *text;
    int rows, cols;
    char *f[64][40];
} csv;

static void csv_read(csv *c, const char *name)
{
    memset(c, 0, sizeof *c);
    char *p = test_join(dir, name);
    size_t len = 0;
    c->text = test_read_file(p, &len);
    free(p);
    assert_non_null(c->text);
    char *line = c->text;
    while (*line && c->rows < 64) {
        char *nl = strchr(line, '\n');
        assert_non_null(nl);
        *nl = 0;
        int k = 0;
        for (char *f = line; f && k < 40; k++) {
            c->f[c->rows][k] = f;
            f = strchr(f, ',');
            if (f)
                *f++ = 0;
        }
        if (c->rows == 0)
            c->cols = k;
        else
            assert_int_equal(k, c->cols); /* tidy: every row has every column */
        c->rows++;
        line = nl + 1;
    }
}

static int col(const csv *c, const char *name)
{
    for (int k = 0; k < c->cols; k++)
        if (!strcmp(c->f[0][k], name))
            return k;
    fail_msg("no column %s", name);
    return -1;
}

static double num(const csv *c, int row, const char *name)
{
    const char *v = c->f[row][col(c, name)];
    assert_true(v[0]);
    return strtod(v, NULL);
}

static const char *str(const csv *c, int row, const char *name)
{
    return c->f[row][col(c, name)];
}

/* Every metric of ripple eval --json is a column. */
static void test_rd_tidy(void **state)
{
    (void)state;
    assert_int_equal(run("rd ball.pc2 wave/anim.pc2 --steps 0.004,0.001 -o rd.csv -q"), 0);
    csv c;
    csv_read(&c, "rd.csv");
    assert_int_equal(c.rows, 1 + 4);
    const char *metrics[] = {"frames", "vertices", "diagonal", "rms", "max_error",
                             "max_error_abs", "kg", "normal_mean_deg", "normal_rms_deg",
                             "normal_p95_deg", "normal_count", "normal_degenerate", "sted",
                             "sted_s", "sted_t", "bytes", "bpvf", "encode_s", "decode_s"};
    for (size_t i = 0; i < sizeof metrics / sizeof *metrics; i++)
        (void)col(&c, metrics[i]);
    const char *seq[] = {"ball", "ball", "wave", "wave"};
    const char *set[] = {"step=0.004", "step=0.001", "step=0.004", "step=0.001"};
    for (int r = 1; r <= 4; r++) {
        assert_string_equal(str(&c, r, "sequence"), seq[r - 1]);
        assert_string_equal(str(&c, r, "codec"), "ripple");
        assert_string_equal(str(&c, r, "setting"), set[r - 1]);
        /* the split adds up to the whole file */
        double sum = num(&c, r, "bpvf_mesh") + num(&c, r, "bpvf_hier") +
                     num(&c, r, "bpvf_frames") + num(&c, r, "bpvf_other");
        assert_true(fabs(sum / num(&c, r, "bpvf") - 1) < 1e-6);
        assert_true(num(&c, r, "bpvf_mesh") > 0 && num(&c, r, "bpvf_frames") > 0);
        assert_true(num(&c, r, "bpvf") == 8 * num(&c, r, "bytes") /
                                               (num(&c, r, "vertices") * num(&c, r, "frames")) ||
                    fabs(num(&c, r, "bpvf") * num(&c, r, "vertices") * num(&c, r, "frames") /
                             (8 * num(&c, r, "bytes")) - 1) < 1e-8);
    }
    /* a finer step: more frame bytes, the same MESH */
    assert_true(num(&c, 2, "bpvf_frames") > num(&c, 1, "bpvf_frames"));
    assert_true(num(&c, 2, "bpvf_mesh") == num(&c, 1, "bpvf_mesh"));
    assert_true(num(&c, 2, "kg") < num(&c, 1, "kg"));
    free(c.text);

    /* the row of a step equals what encode + eval measure on the same stream */
    assert_int_equal(run("encode ball.pc2 -o b.rpl --step 0.001 -q"), 0);
    assert_int_equal(run("eval ball.pc2 b.rpl --json"), 0);
    csv_read(&c, "rd.csv");
    assert_true(fabs(json_number("kg") / num(&c, 2, "kg") - 1) < 1e-8);
    assert_true(json_number("bytes") == num(&c, 2, "bytes"));
    free(c.text);
}

/* ripple's CLI run as "another codec" through the templates measures exactly ripple's
 * numbers; failing and lying codecs are named, their points skipped. */
static void test_rd_codecs(void **state)
{
    (void)state;
    const char *rpl = getenv("RPL_RIPPLE");
    assert_non_null(rpl);
    assert_int_equal(test_run_ripple(dir, &io, 1, "rd ball.pc2 --rates 4,8 -o c.csv -q "
                         "--codec 'cli=%s encode {in} --mesh {mesh} -o {out} --bpvf {setting} -q' "
                         "--codec-decode 'cli=%s decode {in} -o {out} -q'",
                         rpl, rpl),
                     0);
    csv c;
    csv_read(&c, "c.csv");
    assert_int_equal(c.rows, 1 + 4);
    for (int r = 1; r <= 2; r++) {
        assert_string_equal(str(&c, r, "codec"), "ripple");
        assert_string_equal(str(&c, r + 2, "codec"), "cli");
        assert_string_equal(str(&c, r + 2, "setting"), r == 1 ? "4" : "8");
        assert_true(num(&c, r, "bytes") == num(&c, r + 2, "bytes"));
        assert_true(num(&c, r, "kg") == num(&c, r + 2, "kg"));
        assert_true(num(&c, r, "normal_p95_deg") == num(&c, r + 2, "normal_p95_deg"));
        /* what only ripple's own rows know */
        assert_string_equal(str(&c, r + 2, "bpvf_mesh"), "");
        assert_string_equal(str(&c, r + 2, "passes"), "");
    }
    free(c.text);

    /* a codec that fails, one whose decoder writes the wrong animation: both named, the
     * other points kept, exit 1 */
    assert_int_equal(run("rd ball.pc2 --no-ripple --codec-settings a,b -o f.csv -q "
                         "--codec 'cli=%s encode {in} --mesh {mesh} -o {out} --step 0.002 -q' "
                         "--codec-decode 'cli=%s decode {in} -o {out} -q' "
                         "--codec 'bad=exit 7 {in} {out}' --codec-decode 'bad=true' "
                         "--codec 'liar=cp {in} {out}' "
                         "--codec-decode 'liar=%s convert wave/anim.pc2 -o {out} -q'",
                         rpl, rpl, rpl),
                     1);
    assert_non_null(strstr(io.err, "codec bad at a: the encode command exited with status 7"));
    assert_non_null(strstr(io.err, "codec liar at b: its decoded output: "));
    csv_read(&c, "f.csv");
    assert_int_equal(c.rows, 1 + 2);
    assert_string_equal(str(&c, 1, "codec"), "cli");
    assert_string_equal(str(&c, 2, "setting"), "b");
    free(c.text);

    /* nothing made at all: exit 1, no CSV */
    assert_int_equal(run("rd ball.pc2 --no-ripple --codec-settings 1 -o none.csv -q "
                         "--codec 'bad=false {in}' --codec-decode 'bad=true'"),
                     1);
    assert_false(exists("none.csv"));

    static const struct {
        const char *args, *needle;
    } bad[] = {
        {"--codec 'x=enc {in} {out} {bogus}' --codec-decode 'x=dec' --codec-settings 1",
         "unknown placeholder '{bogus}'"},
        {"--codec 'x=enc {in} {out}' --codec-settings 1", "--codec-decode x="},
        {"--codec-decode 'x=dec {in}' --codec-settings 1", "no --codec x"},
        {"--codec '=enc' --codec-settings 1", "NAME=COMMAND"},
        {"--codec 'ripple=enc {in}' --codec-settings 1", "'ripple'"},
        {"--codec 'x=enc {in} {out}' --codec-decode 'x=d'", "--codec-settings"},
        {"--codec-settings 1,,2 --codec x=prog", "--codec-settings"},
        {"--codec x=prog --codec x=prog --codec-settings 1", "twice"},
        {"--no-ripple --codec-settings 1", "--no-ripple needs a --codec"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        int rc = run("rd ball.pc2 --steps 0.01 -o u.csv %s", bad[i].args);
        if (rc != 2 || !strstr(io.err, bad[i].needle))
            fail_msg("rd %s: exit %d, stderr '%s' (wanted 2 and '%s')", bad[i].args, rc,
                     io.err, bad[i].needle);
    }
    assert_false(exists("u.csv"));
}

/* eval: a .rpl as the decoded side gives the numbers of its decoded PC2, and its rate;
 * broken streams name the byte; --per-frame writes one row per frame. */
static void test_eval_stream_per_frame(void **state)
{
    (void)state;
    assert_int_equal(run("encode ball.pc2 -o e.rpl --step 0.003 -q"), 0);
    assert_int_equal(run("decode e.rpl -o e.pc2 -q"), 0);
    assert_int_equal(run("eval ball.pc2 e.pc2 --stream e.rpl --json"), 0);
    const char *keys[] = {"kg", "rms", "max_error", "normal_p95_deg", "sted", "bytes", "bpvf"};
    double want[7];
    for (int i = 0; i < 7; i++)
        want[i] = json_number(keys[i]);
    assert_int_equal(run("eval ball.pc2 e.rpl --json --per-frame pf.csv"), 0);
    for (int i = 0; i < 7; i++)
        assert_true(json_number(keys[i]) == want[i]);
    const double max_error = json_number("max_error"), frames = json_number("frames");
    csv c;
    csv_read(&c, "pf.csv");
    assert_int_equal(c.rows, 1 + (int)frames);
    double mx = 0;
    for (int r = 1; r < c.rows; r++) {
        assert_int_equal((int)num(&c, r, "frame"), r - 1);
        mx = fmax(mx, num(&c, r, "max_error"));
        assert_true(num(&c, r, "kg") >= 0 && num(&c, r, "normal_count") > 0);
    }
    assert_true(fabs(mx / max_error - 1) < 1e-8);
    assert_true(num(&c, 1, "sted_t") == 0);
    free(c.text);
    /* kept without --force; never over an input */
    assert_int_equal(run("eval ball.pc2 e.rpl --per-frame pf.csv -q"), 3);
    assert_int_equal(run("eval ball.pc2 e.rpl --per-frame e.rpl -f -q"), 2);

    /* a stream cut short, one with bytes after its END */
    char *p = test_join(dir, "e.rpl");
    size_t len = 0;
    unsigned char *t = test_read_file(p, &len);
    free(p);
    assert_non_null(t);
    char *q = test_join(dir, "cut.rpl");
    FILE *f = fopen(q, "wb");
    assert_non_null(f);
    fwrite(t, 1, len - 40, f);
    fclose(f);
    free(q);
    q = test_join(dir, "junk.rpl");
    f = fopen(q, "wb");
    assert_non_null(f);
    fwrite(t, 1, len, f);
    fputs("junk", f);
    fclose(f);
    free(q);
    free(t);
    assert_int_equal(run("eval ball.pc2 cut.rpl"), 1);
    assert_non_null(strstr(io.err, "cut.rpl: byte "));
    assert_int_equal(run("eval ball.pc2 junk.rpl"), 1);
    assert_non_null(strstr(io.err, "junk.rpl: byte "));
    /* another animation's stream */
    assert_int_equal(run("eval wave/anim.pc2 e.rpl"), 1);
    assert_non_null(strstr(io.err, "vertices"));
}

/* --plot: one picture per input, named after the sequence. */
static void nap_10ms(void)
{
    struct timespec ts = {0, 10 * 1000 * 1000};
    nanosleep(&ts, NULL);
}

/* The pid a codec command wrote into file name of dir (0 when not there yet). */
static long read_pid(const char *name)
{
    char *p = test_join(dir, name);
    size_t len = 0;
    char *t = test_read_file(p, &len);
    free(p);
    long pid = t && len ? strtol(t, NULL, 10) : 0;
    free(t);
    return pid;
}

/* Whether process pid has ended (gone, or a zombie waiting for its new parent to reap it),
 * waiting up to 10 s for it to. */
static int ended(long pid)
{
    for (int i = 0; i < 1000; i++) {
        char path[64], st[512];
        snprintf(path, sizeof path, "/proc/%ld/stat", pid);
        FILE *f = fopen(path, "r");
        if (!f)
            return 1;
        size_t n = fread(st, 1, sizeof st - 1, f);
        fclose(f);
        st[n] = 0;
        const char *close = strrchr(st, ')'); /* "pid (comm) S ..." */
        if (close && close[1] == ' ' && close[2] == 'Z')
            return 1;
        nap_10ms();
    }
    return 0;
}

/* A codec command that hangs is killed at --codec-timeout, with what it started (its
 * process group), and its point is a failure named by the message. */
static void test_rd_timeout(void **state)
{
    (void)state;
    assert_int_equal(run("rd ball.pc2 --no-ripple --codec-settings 1 -o slow.csv -q "
                         "--codec-timeout 0.2 "
                         "--codec 'slow=sleep 60 & echo $! > sleeper.pid; wait; cp {in} {out}' "
                         "--codec-decode 'slow=true'"),
                     1);
    assert_non_null(strstr(io.err, "codec slow at 1: the encode command ran longer than "
                                   "--codec-timeout 0.2 s and was killed"));
    assert_false(exists("slow.csv"));
    const long sleeper = read_pid("sleeper.pid");
    assert_true(sleeper > 0);
    assert_true(ended(sleeper));
    /* bad values are usage errors */
    assert_int_equal(run("rd ball.pc2 --no-ripple --codec-settings 1 -o x.csv "
                         "--codec-timeout -1 --codec 'x=true {in} {out}' --codec-decode x=true"),
                     2);
    assert_non_null(strstr(io.err, "--codec-timeout"));
}

/* Whether folder path holds anything. */
static int has_entries(const char *path)
{
    DIR *d = opendir(path);
    assert_non_null(d);
    int n = 0;
    for (struct dirent *e; (e = readdir(d));)
        n += strcmp(e->d_name, ".") && strcmp(e->d_name, "..");
    closedir(d);
    return n;
}

/* A fatal signal to rd while a codec command runs: the command's process group is killed,
 * the work folder removed, no output written, and rd ends by the signal. */
static void test_rd_signal(void **state)
{
    (void)state;
    static const int sigs[] = {SIGTERM, SIGINT, SIGHUP};
    char *tmp = test_join(dir, "tmp");
    mkdir(tmp, 0755);
    for (int i = 0; i < 3; i++) {
        char *pidfile = test_join(dir, "started.pid");
        unlink(pidfile);
        free(pidfile);
        pid_t pid = fork();
        assert_true(pid >= 0);
        if (pid == 0) {
            for (int k = 0; k < 3; k++) /* whatever the test runs under (nohup, a job) */
                signal(sigs[k], SIG_DFL);
            if (chdir(dir) != 0 || setenv("TMPDIR", tmp, 1) != 0)
                _exit(99);
            int null = open("/dev/null", O_WRONLY);
            dup2(null, 1);
            dup2(null, 2);
            execl(getenv("RPL_RIPPLE"), "ripple", "rd", "ball.pc2", "--no-ripple",
                  "--codec-settings", "1", "-o", "sig.csv", "-q", "--codec",
                  "slow=sleep 60 & echo $! > started.pid; wait; cp {in} {out}", "--codec-decode",
                  "slow=true", (char *)NULL);
            _exit(98);
        }
        long sleeper = 0;
        for (int k = 0; k < 1000 && !(sleeper = read_pid("started.pid")); k++)
            nap_10ms();
        assert_true(sleeper > 0);
        assert_int_equal(kill(pid, sigs[i]), 0);
        int status = 0;
        assert_int_equal(waitpid(pid, &status, 0), pid);
        assert_true(WIFSIGNALED(status));
        assert_int_equal(WTERMSIG(status), sigs[i]);
        assert_true(ended(sleeper));
        assert_false(has_entries(tmp));
        assert_false(exists("sig.csv"));
    }
    rmdir(tmp);
    free(tmp);
}

static void test_rd_plot(void **state)
{
    (void)state;
    const char *have = getenv("RPL_HAVE_PLOT");
    if (!have || strcmp(have, "1"))
        skip();
    assert_int_equal(run("rd ball.pc2 wave/anim.pc2 --steps 0.004,0.001 -o p.csv --plot p.png -q"),
                     0);
    assert_true(exists("p-ball.png") && exists("p-wave.png"));
    assert_false(exists("p.png"));
    /* two inputs of one name would share a picture */
    assert_int_equal(run("rd ball.pc2 ./ball.pc2 --steps 0.004 -o p3.csv --plot q.png -q"), 2);
    assert_non_null(strstr(io.err, "both sequence 'ball'"));
    /* an existing picture stops the run before any work without --force */
    assert_int_equal(run("rd ball.pc2 wave/anim.pc2 --steps 0.004 -o p2.csv --plot p.png -q"),
                     3);
    assert_false(exists("p2.csv"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rd_tidy),
        cmocka_unit_test(test_rd_codecs),
        cmocka_unit_test(test_rd_timeout),
        cmocka_unit_test(test_rd_signal),
        cmocka_unit_test(test_eval_stream_per_frame),
        cmocka_unit_test(test_rd_plot),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
