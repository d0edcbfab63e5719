/* Other codecs in ripple rd; see rd_codec.h. */
#include "rd_codec.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "io/atomic.h" /* rpl_tmp_signals_hold(): the fatal signals blocked */
#include "progress.h"

/* The placeholders of each template (rd_codec.h). */
static const char *const enc_names[] = {"in", "in_pc2", "mesh", "in_mesh", "out", "setting",
                                        "rate", "nverts", "nframes", "orig", NULL};
static const char *const dec_names[] = {"in", "out", "out_pc2", "mesh", "in_mesh", "setting",
                                        "rate", "nverts", "nframes", "orig", NULL};

static char *dup_str(const char *s)
{
    size_t n = strlen(s) + 1;
    char *p = malloc(n);
    if (p)
        memcpy(p, s, n);
    return p;
}

/* "NAME=REST": the name into name (1..63 characters of [A-Za-z0-9_.+-]), *rest after '='. */
static int split_name(const char *opt, const char *value, char *name, const char **rest)
{
    const char *eq = strchr(value, '=');
    size_t n = eq ? (size_t)(eq - value) : 0;
    int ok = eq && n > 0 && n < 64 && eq[1];
    for (size_t i = 0; ok && i < n; i++) {
        char ch = value[i];
        ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
             ch == '_' || ch == '-' || ch == '.' || ch == '+';
    }
    if (!ok) {
        cli_usage_error("rd", "%s needs NAME=COMMAND (a name of letters, digits, '_-.+', "
                              "then '=' and the command), not '%s'",
                        opt, value);
        return -1;
    }
    memcpy(name, value, n);
    name[n] = 0;
    *rest = eq + 1;
    return 0;
}

int rd_codec_parse(rd_codec *c, const char *value)
{
    memset(c, 0, sizeof *c);
    const char *cmd;
    if (split_name("--codec", value, c->name, &cmd))
        return -1;
    if (!strcmp(c->name, "ripple")) {
        cli_usage_error("rd", "--codec: the name 'ripple' is ripple's own series; call the "
                              "other codec something else");
        return -1;
    }
    if (strchr(cmd, '{')) {
        c->encode = dup_str(cmd);
    } else {
        size_t n = strlen(cmd) + 64;
        c->encode = malloc(n);
        c->decode = malloc(n);
        if (c->encode)
            snprintf(c->encode, n, "%s encode {in} {out} --bpvf {setting}", cmd);
        if (c->decode)
            snprintf(c->decode, n, "%s decode {in} {out}", cmd);
        if (!c->decode) {
            free(c->encode);
            c->encode = NULL;
        }
    }
    if (!c->encode) {
        fprintf(stderr, "ripple rd: out of memory\n");
        return -1;
    }
    return 0;
}

int rd_codec_parse_decode(rd_codec *c, int n, const char *value)
{
    char name[64];
    const char *cmd;
    if (split_name("--codec-decode", value, name, &cmd))
        return -1;
    for (int i = 0; i < n; i++)
        if (!strcmp(c[i].name, name)) {
            if (c[i].decode) {
                cli_usage_error("rd", "--codec-decode %s: that codec has its decode command "
                                      "already",
                                name);
                return -1;
            }
            if (!(c[i].decode = dup_str(cmd))) {
                fprintf(stderr, "ripple rd: out of memory\n");
                return -1;
            }
            return 0;
        }
    cli_usage_error("rd", "--codec-decode %s: no --codec %s=... before it", name, name);
    return -1;
}

/* The placeholder at t[0] == '{': its name's length, or 0 when it is not one of names. */
static size_t placeholder(const char *t, const char *const *names)
{
    const char *end = strchr(t, '}');
    if (!end)
        return 0;
    size_t n = (size_t)(end - t - 1);
    for (int i = 0; names[i]; i++)
        if (strlen(names[i]) == n && !strncmp(t + 1, names[i], n))
            return n;
    return 0;
}

static int check_template(const char *name, const char *what, const char *t,
                          const char *const *names)
{
    for (const char *p = strchr(t, '{'); p; p = strchr(p + 1, '{'))
        if (!placeholder(p, names)) {
            const char *end = strchr(p, '}');
            int len = end ? (int)(end - p + 1) : (int)strlen(p);
            cli_usage_error("rd", "codec %s: its %s command has an unknown placeholder '%.*s' "
                                  "(see ripple rd --help)",
                            name, what, len, p);
            return -1;
        }
    return 0;
}

int rd_codec_check(const rd_codec *c, int n)
{
    for (int i = 0; i < n; i++) {
        if (!c[i].decode) {
            cli_usage_error("rd", "codec %s: give its decode command: --codec-decode %s='...'",
                            c[i].name, c[i].name);
            return -1;
        }
        for (int j = 0; j < i; j++)
            if (!strcmp(c[i].name, c[j].name)) {
                cli_usage_error("rd", "--codec %s given twice", c[i].name);
                return -1;
            }
        if (check_template(c[i].name, "encode", c[i].encode, enc_names) ||
            check_template(c[i].name, "decode", c[i].decode, dec_names))
            return -1;
    }
    return 0;
}

void rd_codec_free(rd_codec *c, int n)
{
    for (int i = 0; i < n; i++) {
        free(c[i].encode);
        free(c[i].decode);
        c[i].encode = c[i].decode = NULL;
    }
}

/* What the signal handler undoes: the running command's process group (0: none) and the
 * open work folder (NULL: none). Set and cleared with the fatal signals blocked, so the
 * handler never sees a half-made or half-freed folder. */
static volatile sig_atomic_t sig_child;
static const rd_workdir *volatile sig_wd;

static const int rd_fatal_sigs[] = {SIGHUP, SIGINT, SIGQUIT, SIGTERM};
enum { RD_NFATAL = sizeof rd_fatal_sigs / sizeof *rd_fatal_sigs };
static struct sigaction rd_prev[RD_NFATAL]; /* what was installed before ours */

/* Async-signal-safe only: kill(), unlink(), rmdir(), sigaction(), raise(). */
static void on_fatal(int sig)
{
    const int saved = errno;
    const pid_t child = (pid_t)sig_child;
    if (child > 0)
        kill(-child, SIGKILL);
    const rd_workdir *w = sig_wd;
    if (w) {
        const char *files[] = {w->in_pc2, w->in_obj, w->out, w->out_pc2};
        for (int i = 0; i < 4; i++)
            if (files[i] && unlink(files[i]) != 0)
                rmdir(files[i]); /* an {out} the encoder made a folder of, when empty */
        rmdir(w->dir);
    }
    /* the handler before ours takes the signal next: it is blocked while this one runs,
     * so raised again it is delivered, to that handler, as this one returns */
    for (int i = 0; i < RD_NFATAL; i++)
        if (rd_fatal_sigs[i] == sig)
            sigaction(sig, &rd_prev[i], NULL);
    raise(sig);
    errno = saved;
}

void rd_signals_install(void)
{
    for (int i = 0; i < RD_NFATAL; i++) {
        struct sigaction sa;
        if (sigaction(rd_fatal_sigs[i], NULL, &rd_prev[i]) != 0 ||
            rd_prev[i].sa_handler == SIG_IGN)
            continue;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = on_fatal;
        sigemptyset(&sa.sa_mask);
        for (int k = 0; k < RD_NFATAL; k++)
            sigaddset(&sa.sa_mask, rd_fatal_sigs[k]); /* one handler at a time */
        sigaction(rd_fatal_sigs[i], &sa, NULL);
    }
}

static char *join(const char *dir, const char *name)
{
    size_t n = strlen(dir) + strlen(name) + 2;
    char *p = malloc(n);
    if (p)
        snprintf(p, n, "%s/%s", dir, name);
    return p;
}

int rd_workdir_open(rd_workdir *w, const rpl_anim *a, rpl_diag *d)
{
    memset(w, 0, sizeof *w);
    const char *tmp = getenv("TMPDIR");
    char *tmpl = join(tmp && tmp[0] ? tmp : "/tmp", "ripple-rd-XXXXXX");
    if (!tmpl || !mkdtemp(tmpl)) {
        rpl_diag_clear(d);
        d->code = tmpl ? RPL_ERR_IO : RPL_ERR_NOMEM;
        snprintf(d->message, sizeof d->message, "cannot make a temporary folder: %s",
                 tmpl ? strerror(errno) : "out of memory");
        free(tmpl);
        return d->code;
    }
    w->dir = tmpl;
    w->in_pc2 = join(tmpl, "in.pc2");
    w->in_obj = join(tmpl, "in.obj");
    w->out = join(tmpl, "stream");
    w->out_pc2 = join(tmpl, "decoded.pc2");
    if (!w->in_pc2 || !w->in_obj || !w->out || !w->out_pc2) {
        rpl_diag_clear(d);
        d->code = RPL_ERR_NOMEM;
        snprintf(d->message, sizeof d->message, "out of memory");
        return RPL_ERR_NOMEM;
    }
    rpl_write_opts wo;
    memset(&wo, 0, sizeof wo);
    wo.format = RPL_FORMAT_PC2;
    wo.force = 1;
    sigset_t held;
    rpl_tmp_signals_hold(&held);
    sig_wd = w; /* from here on a signal removes what is in it */
    rpl_tmp_signals_release(&held);
    int st = rpl_anim_save(a, w->in_pc2, &wo, d);
    if (st >= 0)
        st = rpl_obj_write_mesh(w->in_obj, &a->mesh, a->frames, 1, d);
    return st;
}

/* Removes path: a file, or a folder and what is in it (one level deeper at most: what an
 * encoder may have made of {out}). */
static void remove_path(const char *path, int depth)
{
    struct stat st;
    if (lstat(path, &st) != 0)
        return;
    if (S_ISDIR(st.st_mode) && depth < 3) {
        DIR *dd = opendir(path);
        struct dirent *e;
        while (dd && (e = readdir(dd))) {
            if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
                continue;
            char *p = join(path, e->d_name);
            if (p)
                remove_path(p, depth + 1);
            free(p);
        }
        if (dd)
            closedir(dd);
        rmdir(path);
    } else {
        unlink(path);
    }
}

/* Removes what the last point's commands made (everything but the input's two files), so
 * that nothing of it is taken for this point's output. */
static void clear_outputs(const rd_workdir *w)
{
    DIR *dd = opendir(w->dir);
    struct dirent *e;
    while (dd && (e = readdir(dd))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..") ||
            !strcmp(e->d_name, "in.pc2") || !strcmp(e->d_name, "in.obj"))
            continue;
        char *p = join(w->dir, e->d_name);
        if (p)
            remove_path(p, 1);
        free(p);
    }
    if (dd)
        closedir(dd);
}

void rd_workdir_close(rd_workdir *w)
{
    sigset_t held;
    rpl_tmp_signals_hold(&held);
    if (sig_wd == w)
        sig_wd = NULL;
    rpl_tmp_signals_release(&held);
    if (w->dir)
        remove_path(w->dir, 0);
    free(w->dir);
    free(w->in_pc2);
    free(w->in_obj);
    free(w->out);
    free(w->out_pc2);
    memset(w, 0, sizeof *w);
}

/* Appends s to the growing buffer *b (length *n, capacity *cap); -1 when out of memory. */
static int append(char **b, size_t *n, size_t *cap, const char *s, size_t len)
{
    if (*n + len + 1 > *cap) {
        size_t nc = (*n + len + 1) * 2;
        char *nb = realloc(*b, nc);
        if (!nb)
            return -1;
        *b = nb;
        *cap = nc;
    }
    memcpy(*b + *n, s, len);
    *n += len;
    (*b)[*n] = 0;
    return 0;
}

/* s in single quotes for /bin/sh (a quote inside becomes '\''). */
static int append_quoted(char **b, size_t *n, size_t *cap, const char *s)
{
    if (append(b, n, cap, "'", 1))
        return -1;
    for (const char *p = s; *p; p++)
        if (*p == '\'' ? append(b, n, cap, "'\\''", 4) : append(b, n, cap, p, 1))
            return -1;
    return append(b, n, cap, "'", 1);
}

typedef struct subst {
    const char *name, *value;
} subst;

/* The command of template t with the values of sub (names ending at NULL); NULL when out of
 * memory. The template was checked: every placeholder is known. */
static char *expand(const char *t, const subst *sub)
{
    char *b = NULL;
    size_t n = 0, cap = 0;
    if (append(&b, &n, &cap, "", 0))
        return NULL;
    for (const char *p = t; *p;) {
        const char *q = strchr(p, '{');
        if (!q) {
            if (append(&b, &n, &cap, p, strlen(p)))
                goto oom;
            break;
        }
        if (append(&b, &n, &cap, p, (size_t)(q - p)))
            goto oom;
        const char *end = strchr(q, '}');
        size_t len = (size_t)(end - q - 1);
        const char *v = "";
        for (const subst *s = sub; s->name; s++)
            if (strlen(s->name) == len && !strncmp(q + 1, s->name, len))
                v = s->value;
        if (append_quoted(&b, &n, &cap, v))
            goto oom;
        p = end + 1;
    }
    return b;
oom:
    free(b);
    return NULL;
}

/* run()'s status for a command killed at its timeout. */
#define RUN_TIMED_OUT (-2)

static void sleep_ms(long ms)
{
    struct timespec t = {ms / 1000, (ms % 1000) * 1000000L};
    while (nanosleep(&t, &t) != 0 && errno == EINTR)
        ;
}

/* Runs cmd with /bin/sh in a process group of its own, its standard output sent to our
 * standard error; *secs the wall time. timeout > 0: the group is killed once it has run that
 * long. Returns the exit status (0 ok), 128 + N for signal N, RUN_TIMED_OUT, or -1 when it
 * cannot start. */
static int run(const char *cmd, double timeout, double *secs)
{
    fflush(stdout);
    fflush(stderr);
    double t0 = cli_now();
    sigset_t held;
    rpl_tmp_signals_hold(&held); /* the handler must see the group once the child exists */
    pid_t pid = fork();
    if (pid < 0) {
        rpl_tmp_signals_release(&held);
        return -1;
    }
    if (pid == 0) {
        /* exec gives the command the default action of every signal ripple handles and
         * keeps the ignored ones ignored: the dispositions ripple was started with */
        setpgid(0, 0);
        rpl_tmp_signals_release(&held);
        dup2(STDERR_FILENO, STDOUT_FILENO);
        int nul = open("/dev/null", O_RDONLY);
        if (nul >= 0)
            dup2(nul, STDIN_FILENO);
        execl("/bin/sh", "sh", "-c", cmd, (char *)NULL);
        _exit(127);
    }
    setpgid(pid, pid); /* also here: whichever of the two runs first */
    sig_child = pid;
    rpl_tmp_signals_release(&held);
    int timed_out = 0, lost = 0;
    siginfo_t info;
    for (long nap = 1;;) {
        /* WNOWAIT: the shell stays a zombie, so its pid (the group's id) cannot be reused
         * before the group is killed below */
        memset(&info, 0, sizeof info);
        int r = waitid(P_PID, (id_t)pid, &info, WEXITED | WNOWAIT | (timeout > 0 ? WNOHANG : 0));
        if (r == 0 && info.si_pid == pid)
            break;
        if (r < 0 && errno != EINTR) {
            lost = 1;
            break;
        }
        if (r == 0 && !timed_out && cli_now() - t0 >= timeout) {
            timed_out = 1;
            kill(-pid, SIGKILL); /* the shell and whatever it started */
        }
        if (r == 0) {
            sleep_ms(nap); /* 1 ms growing to 50: short commands stay quick to reap */
            nap = nap < 50 ? nap * 2 : 50;
        }
    }
    kill(-pid, SIGKILL); /* what the command left running in its group */
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR)
        ;
    rpl_tmp_signals_hold(&held);
    sig_child = 0;
    rpl_tmp_signals_release(&held);
    *secs = cli_now() - t0;
    if (timed_out)
        return RUN_TIMED_OUT;
    if (lost)
        return -1;
    if (WIFEXITED(status))
        return WEXITSTATUS(status);
    return WIFSIGNALED(status) ? 128 + WTERMSIG(status) : -1;
}

/* The bytes at path: a file's size, or the sum of the files in a folder; -1 when missing. */
static int64_t size_of(const char *path)
{
    struct stat st;
    if (stat(path, &st) != 0)
        return -1;
    if (!S_ISDIR(st.st_mode))
        return (int64_t)st.st_size;
    int64_t sum = 0;
    DIR *dd = opendir(path);
    struct dirent *e;
    while (dd && (e = readdir(dd))) {
        char *p = join(path, e->d_name);
        struct stat fs;
        if (p && stat(p, &fs) == 0 && S_ISREG(fs.st_mode))
            sum += (int64_t)fs.st_size;
        free(p);
    }
    if (dd)
        closedir(dd);
    return sum;
}

static int cmd_failed(const rd_codec *c, const char *setting, const char *what, const char *cmd,
                      int status, rpl_diag *d)
{
    rpl_diag_clear(d);
    d->code = RPL_ERR_FORMAT;
    if (status == RUN_TIMED_OUT)
        snprintf(d->message, sizeof d->message,
                 "codec %s at %s: the %s command ran longer than --codec-timeout %g s and was "
                 "killed: %.300s",
                 c->name, setting, what, c->timeout, cmd);
    else if (status < 0)
        snprintf(d->message, sizeof d->message, "codec %s at %s: cannot run the %s command: %.300s",
                 c->name, setting, what, cmd);
    else if (status > 128)
        snprintf(d->message, sizeof d->message,
                 "codec %s at %s: the %s command was killed by signal %d: %.300s", c->name,
                 setting, what, status - 128, cmd);
    else
        snprintf(d->message, sizeof d->message,
                 "codec %s at %s: the %s command exited with status %d: %.300s", c->name,
                 setting, what, status, cmd);
    return RPL_ERR_FORMAT;
}

/* Measures the decoded cache at path (connectivity: the input's) against a. */
static int measure(const rd_codec *c, const char *setting, const rpl_anim *a, const char *path,
                   const char *mesh, const rpl_limits *limits, rpl_metrics_result *res,
                   rpl_diag *d)
{
    rpl_diag_clear(d);
    rpl_read_opts ro;
    memset(&ro, 0, sizeof ro);
    ro.mesh_path = mesh;
    ro.limits = *limits;
    rpl_reader *r = NULL;
    rpl_metrics *m = NULL;
    const uint32_t nv = a->mesh.nverts;
    const size_t fs = 3 * (size_t)nv;
    float *frame = malloc(sizeof(float) * (fs ? fs : 1));
    int st = frame ? rpl_reader_open(&r, path, &ro, d) : RPL_ERR_NOMEM;
    if (st >= 0) {
        rpl_anim_info info;
        rpl_reader_info(r, &info);
        if (rpl_reader_mesh(r)->nverts != nv || info.nframes != a->nframes) {
            rpl_diag_clear(d);
            st = d->code = RPL_ERR_MISMATCH;
            snprintf(d->message, sizeof d->message,
                     "codec %s at %s: its decoder wrote %u frames of %u vertices, the input "
                     "has %u of %u",
                     c->name, setting, info.nframes, rpl_reader_mesh(r)->nverts, a->nframes,
                     nv);
        }
    }
    if (st >= 0)
        st = rpl_metrics_create(&m, &a->mesh, 0);
    for (uint32_t f = 0; st >= 0 && f < a->nframes; f++)
        st = rpl_metrics_add_reference(m, a->frames + f * fs);
    for (uint32_t f = 0; st >= 0 && f < a->nframes; f++) {
        st = rpl_reader_read_frame(r, frame, d);
        if (st == RPL_OK)
            st = rpl_metrics_add_frame(m, a->frames + f * fs, frame);
    }
    if (st >= 0)
        st = rpl_metrics_finish(m, res);
    if (st < 0 && !d->message[0]) {
        d->code = st;
        snprintf(d->message, sizeof d->message, "codec %s at %s: measuring %s: %s", c->name,
                 setting, path, rpl_strerror(st));
    }
    rpl_metrics_destroy(&m);
    rpl_reader_close(&r);
    free(frame);
    return st < 0 ? st : RPL_OK;
}

int rd_codec_run(const rd_codec *c, const char *setting, const rpl_anim *a, const char *orig,
                 const rd_workdir *w, const rpl_limits *limits, rd_ext_point *p, rpl_diag *d)
{
    memset(p, 0, sizeof *p);
    clear_outputs(w);
    char nv[16], nf[16];
    snprintf(nv, sizeof nv, "%u", a->mesh.nverts);
    snprintf(nf, sizeof nf, "%u", a->nframes);
    const subst enc[] = {{"in", w->in_pc2},   {"in_pc2", w->in_pc2}, {"mesh", w->in_obj},
                         {"in_mesh", w->in_obj}, {"out", w->out},    {"setting", setting},
                         {"rate", setting},   {"nverts", nv},        {"nframes", nf},
                         {"orig", orig},      {NULL, NULL}};
    const subst dec[] = {{"in", w->out},      {"out", w->out_pc2},  {"out_pc2", w->out_pc2},
                         {"mesh", w->in_obj}, {"in_mesh", w->in_obj}, {"setting", setting},
                         {"rate", setting},   {"nverts", nv},        {"nframes", nf},
                         {"orig", orig},      {NULL, NULL}};
    char *ecmd = expand(c->encode, enc), *dcmd = expand(c->decode, dec);
    int st = RPL_OK;
    if (!ecmd || !dcmd) {
        rpl_diag_clear(d);
        st = d->code = RPL_ERR_NOMEM;
        snprintf(d->message, sizeof d->message, "out of memory");
    }
    int status = 0;
    if (st >= 0 && (status = run(ecmd, c->timeout, &p->enc_s)) != 0)
        st = cmd_failed(c, setting, "encode", ecmd, status, d);
    int64_t bytes = st >= 0 ? size_of(w->out) : 0;
    if (st >= 0 && bytes < 0) {
        rpl_diag_clear(d);
        st = d->code = RPL_ERR_FORMAT;
        snprintf(d->message, sizeof d->message,
                 "codec %s at %s: the encode command wrote nothing to {out}: %.300s", c->name,
                 setting, ecmd);
    }
    p->bytes = bytes > 0 ? (uint64_t)bytes : 0;
    if (st >= 0 && (status = run(dcmd, c->timeout, &p->dec_s)) != 0)
        st = cmd_failed(c, setting, "decode", dcmd, status, d);
    if (st >= 0 && size_of(w->out_pc2) < 0) {
        rpl_diag_clear(d);
        st = d->code = RPL_ERR_FORMAT;
        snprintf(d->message, sizeof d->message,
                 "codec %s at %s: the decode command wrote nothing to {out}: %.300s", c->name,
                 setting, dcmd);
    }
    if (st >= 0) {
        st = measure(c, setting, a, w->out_pc2, w->in_obj, limits, &p->m, d);
        if (st < 0 && strncmp(d->message, "codec ", 6)) {
            char m[sizeof d->message];
            snprintf(m, sizeof m, "%s", d->message);
            snprintf(d->message, sizeof d->message, "codec %s at %s: its decoded output: %.400s",
                     c->name, setting, m);
        }
    }
    free(ecmd);
    free(dcmd);
    return st;
}
