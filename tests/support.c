/* Test support; see support.h. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "support.h"
#include "common/trisets.h"

#include <ripple/decoder.h>
#include <ripple/io.h>

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

char *test_join(const char *dir, const char *name)
{
    size_t n = strlen(dir) + strlen(name) + 2;
    char *p = malloc(n);
    if (p)
        snprintf(p, n, "%s/%s", dir, name);
    return p;
}

static void mkdir_p(const char *path)
{
    char buf[4096];
    snprintf(buf, sizeof buf, "%s", path);
    for (char *s = buf + 1; *s; s++)
        if (*s == '/') {
            *s = '\0';
            mkdir(buf, 0777);
            *s = '/';
        }
    mkdir(buf, 0777);
}

void test_remove_tree(const char *path)
{
    DIR *d = opendir(path);
    if (d) {
        struct dirent *e;
        while ((e = readdir(d))) {
            if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
                continue;
            char *p = test_join(path, e->d_name);
            struct stat st;
            if (p && lstat(p, &st) == 0 && S_ISDIR(st.st_mode))
                test_remove_tree(p);
            else if (p)
                unlink(p);
            free(p);
        }
        closedir(d);
        rmdir(path);
    } else {
        unlink(path);
    }
}

char *test_scratch_dir(const char *name)
{
    const char *base = getenv("RPL_TEST_TMP");
    char fallback[64];
    if (!base || !*base) {
        snprintf(fallback, sizeof fallback, "/tmp/ripple-test-%ld", (long)getpid());
        base = fallback;
    }
    char *p = test_join(base, name);
    if (!p)
        return NULL;
    test_remove_tree(p);
    mkdir_p(p);
    return p;
}

int test_write_file(const char *path, const void *data, size_t len)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return -1;
    int ok = fwrite(data, 1, len, f) == len;
    ok &= fclose(f) == 0;
    return ok ? 0 : -1;
}

int test_write_text(const char *path, const char *text)
{
    return test_write_file(path, text, strlen(text));
}

void *test_read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap + 1);
    while (buf) {
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (n < cap)
            break;
        char *nb = realloc(buf, 2 * cap + 1);
        if (!nb) {
            free(buf);
            buf = NULL;
            break;
        }
        buf = nb;
        cap *= 2;
    }
    fclose(f);
    if (buf) {
        buf[n] = '\0';
        if (len)
            *len = n;
    }
    return buf;
}

const char *test_shared_data(void)
{
    const char *p = getenv("RPL_SHARED_DATA");
    struct stat st;
    if (p && stat(p, &st) == 0 && S_ISDIR(st.st_mode))
        return p;
    return NULL;
}

int test_diag_has(const rpl_diag *d, const char *needle)
{
    return d && strstr(d->message, needle) != NULL;
}

int test_exists(const char *dir, const char *name)
{
    char *p = test_join(dir, name);
    struct stat st;
    int r = p && stat(p, &st) == 0;
    free(p);
    return r;
}

void test_assert_same_files(const char *dir, const char *a, const char *b)
{
    char *pa = test_join(dir, a), *pb = test_join(dir, b);
    size_t na = 0, nb = 0;
    char *da = test_read_file(pa, &na), *db = test_read_file(pb, &nb);
    assert_non_null(da);
    assert_non_null(db);
    assert_int_equal(na, nb);
    assert_memory_equal(da, db, na);
    free(da);
    free(db);
    free(pa);
    free(pb);
}

double test_json_number(const char *json, const char *key)
{
    char quoted[64];
    snprintf(quoted, sizeof quoted, "\"%s\":", key);
    const char *m = strstr(json, quoted);
    assert_non_null(m);
    return strtod(m + strlen(quoted), NULL);
}

/* Reads dir/name into buf (empty when the file is missing), cut to fit. */
static void slurp(const char *dir, const char *name, char *buf, size_t size)
{
    char *p = test_join(dir, name);
    size_t n = 0;
    char *t = p ? test_read_file(p, &n) : NULL;
    snprintf(buf, size, "%s", t ? t : "");
    free(t);
    free(p);
}

int test_run_ripple(const char *dir, test_output *o, int log_failure, const char *fmt, ...)
{
    char args[4096], cmd[8192];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(args, sizeof args, fmt, ap);
    va_end(ap);
    const char *exe = getenv("RPL_RIPPLE");
    assert_non_null(exe);
    snprintf(cmd, sizeof cmd, "cd '%s' && '%s' %s >stdout.txt 2>stderr.txt </dev/null", dir,
             exe, args);
    int status = system(cmd);
    assert_true(WIFEXITED(status));
    slurp(dir, "stdout.txt", o->out, sizeof o->out);
    slurp(dir, "stderr.txt", o->err, sizeof o->err);
    if (log_failure && WEXITSTATUS(status)) { /* the messages in the log, one TAP comment a line */
        static char copy[sizeof o->err];
        memcpy(copy, o->err, sizeof copy);
        print_message("# ripple %s: exit %d\n", args, WEXITSTATUS(status));
        for (char *line = strtok(copy, "\n"); line; line = strtok(NULL, "\n"))
            print_message("#   %s\n", line);
    }
    return WEXITSTATUS(status);
}

test_seq *test_list_sequences(int *n)
{
    *n = 0;
    const char *root = test_shared_data();
    DIR *d = root ? opendir(root) : NULL;
    if (!d)
        return NULL;
    test_seq *out = NULL;
    int cap = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.')
            continue;
        test_seq s;
        snprintf(s.name, sizeof s.name, "%s", e->d_name);
        snprintf(s.dir, sizeof s.dir, "%s/%s", root, e->d_name);
        snprintf(s.pc2, sizeof s.pc2, "%s/anim.pc2", s.dir);
        struct stat st;
        if (stat(s.pc2, &st) != 0)
            continue;
        if (*n == cap) {
            cap = cap ? 2 * cap : 16;
            test_seq *grown = realloc(out, sizeof *out * (size_t)cap);
            if (!grown)
                break;
            out = grown;
        }
        out[(*n)++] = s;
    }
    closedir(d);
    for (int i = 1; i < *n; i++)
        for (int j = i; j > 0 && strcmp(out[j - 1].name, out[j].name) > 0; j--) {
            test_seq t = out[j];
            out[j] = out[j - 1];
            out[j - 1] = t;
        }
    if (!*n) {
        free(out);
        out = NULL;
    }
    return out;
}

int test_decode_all(const void *data, size_t size, const struct rpl_decoder_params *p,
                    uint32_t nverts, float *out, uint32_t max_frames, uint32_t *nframes,
                    char *msg, size_t msg_size)
{
    rpl_decoder *d = NULL;
    int st = rpl_decoder_create(&d, p);
    if (st < 0)
        return st;
    rpl_in_buffer in = {data, size, 0};
    float *scratch = NULL; /* out NULL: each frame here, once the size is known */
    size_t fs = 3 * (size_t)nverts;
    uint32_t f = 0;
    for (;;) {
        rpl_decoder_info info;
        if (!out && !scratch && rpl_decoder_get_info(d, &info) == RPL_OK) {
            fs = 3 * (size_t)info.vertices;
            scratch = malloc(sizeof(float) * (fs ? fs : 1));
            assert_non_null(scratch);
        }
        if (out || scratch) {
            float *dst = out ? out + fs * (f < max_frames ? f : 0) : scratch;
            st = rpl_decoder_decode_frame(d, dst, 3 * sizeof(float), sizeof(float) * fs);
            if (st == RPL_OK) {
                if (out && f >= max_frames)
                    fail_msg("test_decode_all: more than %u frames", max_frames);
                f++;
                continue;
            }
            if (st != RPL_NEED_INPUT)
                break; /* RPL_END or an error */
        }
        if (in.pos == in.size) {
            st = rpl_decoder_finish(d); /* TRUNCATED: it still wants input */
            break;
        }
        st = rpl_decoder_push(d, &in);
        if (st < 0)
            break;
    }
    /* END read: bytes after it are an error once pushed; then the input ends */
    if (st == RPL_END && in.pos < in.size)
        st = rpl_decoder_push(d, &in);
    if (st >= 0)
        st = rpl_decoder_finish(d);
    if (st < 0 && msg)
        snprintf(msg, msg_size, "%s", rpl_decoder_error_message(d));
    if (nframes)
        *nframes = f;
    free(scratch);
    rpl_decoder_destroy(&d);
    return st;
}

int test_save_anim(const char *dir, const rpl_anim *a, const char *name, int with_mesh)
{
    char *p = test_join(dir, name);
    char *mesh = with_mesh ? malloc(strlen(p) + 5) : NULL;
    rpl_write_opts wo;
    memset(&wo, 0, sizeof wo);
    int bad = !p || (with_mesh && !mesh) || rpl_anim_save(a, p, &wo, NULL) != RPL_OK;
    if (!bad && mesh) {
        strcpy(mesh, p);
        char *dot = strrchr(mesh, '.');
        strcpy(dot && !strchr(dot, '/') ? dot : mesh + strlen(mesh), ".obj");
        bad = rpl_obj_write_mesh(mesh, &a->mesh, a->frames, 1, NULL) != RPL_OK;
    }
    free(mesh);
    free(p);
    return bad ? -1 : 0;
}

int test_same_triangles(const uint32_t *a, const uint32_t *b, uint32_t n)
{
    return rpl_tris_same_set(a, b, n, NULL) == 1;
}
