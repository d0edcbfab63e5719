/* OBJ sequences: patterns, directory scans, numeric ordering; see seq.h. */
#include "io/seq.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/diag.h"
#include "io/file.h"

static int is_digit(char c)
{
    return c >= '0' && c <= '9';
}

/* Copies s[0..n) into a new string, turning "%%" into "%". */
static char *unescape(const char *s, size_t n)
{
    char *o = malloc(n + 1);
    if (!o)
        return NULL;
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        o[k++] = s[i];
        if (s[i] == '%' && i + 1 < n && s[i + 1] == '%')
            i++;
    }
    o[k] = '\0';
    return o;
}

int rpl_pattern_parse(rpl_pattern *p, const char *path, rpl_diag *diag)
{
    const char *conv = NULL, *conv_end = NULL;
    int zero = 0, width = 0;
    for (const char *s = path; *s; s++) {
        if (*s != '%')
            continue;
        if (s[1] == '%') {
            s++;
            continue;
        }
        const char *q = s + 1;
        int z = 0, w = 0;
        while (*q == '0') {
            z = 1;
            q++;
        }
        while (is_digit(*q)) {
            if (w < 1000)
                w = 10 * w + (*q - '0');
            q++;
        }
        if (*q != 'd' && *q != 'i' && *q != 'u')
            return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                            "%s: unsupported conversion at '%.8s' in the frame pattern (use "
                            "one integer conversion such as %%d or %%04d; %%%% for a literal "
                            "%%)",
                            path, s);
        if (conv)
            return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                            "%s: the frame pattern has more than one conversion", path);
        if (w > 64)
            return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                            "%s: the width %d of the conversion is too large", path, w);
        conv = s;
        conv_end = q + 1;
        zero = z;
        width = w;
        s = q;
    }
    if (!conv)
        return 0;
    const char *slash = strrchr(path, '/');
    if (slash && slash > conv)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "%s: the conversion must be in the file name, not in the directory",
                        path);
    const char *base = slash ? slash + 1 : path;
    memset(p, 0, sizeof *p);
    if (slash) {
        size_t nd = slash == path ? 1 : (size_t)(slash - path);
        p->dir = unescape(path, nd);
    } else {
        p->dir = rpl_strdup(".");
    }
    p->prefix = unescape(base, (size_t)(conv - base));
    p->suffix = unescape(conv_end, strlen(conv_end));
    p->zero_pad = zero;
    p->width = width;
    if (!p->dir || !p->prefix || !p->suffix) {
        rpl_pattern_free(p);
        return rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE, "%s: out of memory", path);
    }
    return 1;
}

void rpl_pattern_free(rpl_pattern *p)
{
    if (!p)
        return;
    free(p->dir);
    free(p->prefix);
    free(p->suffix);
    memset(p, 0, sizeof *p);
}

char *rpl_pattern_format(const rpl_pattern *p, uint32_t n)
{
    char num[96];
    int nd = snprintf(num, sizeof num, p->zero_pad ? "%0*lu" : "%*lu", p->width,
                      (unsigned long)n);
    if (nd < 0)
        return NULL;
    size_t np = strlen(p->prefix), ns = strlen(p->suffix);
    char *name = malloc(np + (size_t)nd + ns + 1);
    if (!name)
        return NULL;
    memcpy(name, p->prefix, np);
    memcpy(name + np, num, (size_t)nd);
    memcpy(name + np + (size_t)nd, p->suffix, ns + 1);
    char *full = rpl_path_join(p->dir, name);
    free(name);
    return full;
}

/* A file and its frame number, as the digit string (leading zeros dropped) so numbers of
 * any length compare exactly. */
typedef struct numbered {
    char *name;
    const char *digits;
    size_t ndigits;
} numbered;

static int cmp_numbered(const void *a, const void *b)
{
    const numbered *x = a, *y = b;
    if (x->ndigits != y->ndigits)
        return x->ndigits < y->ndigits ? -1 : 1;
    int c = memcmp(x->digits, y->digits, x->ndigits);
    return c ? c : strcmp(x->name, y->name);
}

static void set_number(numbered *e, const char *d, size_t n)
{
    while (n > 1 && *d == '0') {
        d++;
        n--;
    }
    e->digits = d;
    e->ndigits = n;
}

/* Sorts the n entries, rejects repeated numbers, and turns them into dir/name paths. The
 * names are consumed (moved into the result or freed). */
static int finish(numbered *v, size_t n, const char *dir, const char *what,
                  const rpl_limits *lim, char ***paths, uint32_t *count, rpl_diag *diag)
{
    int st = RPL_OK;
    char **out = NULL;
    if (n == 0) {
        st = rpl_fail(diag, RPL_ERR_EMPTY, RPL_NOWHERE, "%s: no frames: %s", what,
                      dir);
        goto done;
    }
    if (n > lim->max_frames) {
        st = rpl_fail(diag, RPL_ERR_LIMIT, RPL_NOWHERE,
                      "%s: %zu frame files exceed the limit max_frames = %lu", what, n,
                      (unsigned long)lim->max_frames);
        goto done;
    }
    qsort(v, n, sizeof *v, cmp_numbered);
    for (size_t i = 1; i < n; i++)
        if (v[i].ndigits == v[i - 1].ndigits &&
            !memcmp(v[i].digits, v[i - 1].digits, v[i].ndigits) && v[i].ndigits) {
            st = rpl_fail(diag, RPL_ERR_FORMAT, RPL_NOWHERE,
                          "%s: %s and %s have the same frame number %.*s; the order of the "
                          "frames is ambiguous",
                          what, v[i - 1].name, v[i].name, (int)v[i].ndigits, v[i].digits);
            goto done;
        }
    out = calloc(n, sizeof *out);
    if (!out) {
        st = rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE, "%s: out of memory", what);
        goto done;
    }
    for (size_t i = 0; i < n; i++)
        if (!(out[i] = rpl_path_join(dir, v[i].name))) {
            rpl_free_names(out, n);
            out = NULL;
            st = rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE, "%s: out of memory", what);
            goto done;
        }
    *paths = out;
    *count = (uint32_t)n;
done:
    for (size_t i = 0; i < n; i++)
        free(v[i].name);
    free(v);
    return st;
}

/* The entries of dir that keep() accepts, with their numbers. */
static int collect(const char *dir, const char *what, int (*keep)(const char *, const void *,
                                                                  numbered *),
                   const void *arg, numbered **out, size_t *nout, rpl_diag *diag)
{
    char **names;
    size_t n;
    RPL_TRY(rpl_list_dir(dir, &names, &n, diag));
    numbered *v = calloc(n ? n : 1, sizeof *v);
    if (!v) {
        rpl_free_names(names, n);
        return rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE, "%s: out of memory", what);
    }
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        numbered e = {names[i], NULL, 0};
        char *full = rpl_path_join(dir, names[i]);
        int ok = full && keep(names[i], arg, &e) && rpl_path_kind(full) == RPL_PATH_FILE;
        free(full);
        if (ok) {
            v[k++] = e; /* takes the name */
        } else {
            free(names[i]);
        }
    }
    free(names);
    *out = v;
    *nout = k;
    return RPL_OK;
}

static int keep_pattern(const char *name, const void *arg, numbered *e)
{
    const rpl_pattern *p = arg;
    size_t n = strlen(name), np = strlen(p->prefix), ns = strlen(p->suffix);
    if (n <= np + ns || memcmp(name, p->prefix, np) || memcmp(name + n - ns, p->suffix, ns))
        return 0;
    const char *d = name + np, *end = name + n - ns;
    if (p->width && !p->zero_pad)
        while (d < end && *d == ' ')
            d++;
    if (d == end)
        return 0;
    for (const char *s = d; s < end; s++)
        if (!is_digit(*s))
            return 0;
    set_number(e, d, (size_t)(end - d));
    return 1;
}

int rpl_seq_scan_pattern(const rpl_pattern *p, const char *path, const rpl_limits *lim,
                         char ***paths, uint32_t *n, rpl_diag *diag)
{
    numbered *v = NULL;
    size_t k = 0;
    RPL_TRY(collect(p->dir, path, keep_pattern, p, &v, &k, diag));
    if (k == 0) {
        free(v);
        return rpl_fail(diag, RPL_ERR_EMPTY, RPL_NOWHERE,
                        "%s: no frames: no file in %s is named %s<number>%s", path, p->dir,
                        p->prefix, p->suffix);
    }
    return finish(v, k, p->dir, path, lim, paths, n, diag);
}

static int keep_obj(const char *name, const void *arg, numbered *e)
{
    (void)arg;
    if (name[0] == '.' || !rpl_path_has_ext(name, ".obj"))
        return 0;
    /* the last run of digits in the name */
    const char *end = NULL;
    for (const char *s = name; *s; s++)
        if (is_digit(*s) && !is_digit(s[1]))
            end = s + 1;
    if (end) {
        const char *d = end;
        while (d > name && is_digit(d[-1]))
            d--;
        set_number(e, d, (size_t)(end - d));
    }
    return 1;
}

int rpl_seq_scan_dir(const char *dir, const rpl_limits *lim, char ***paths, uint32_t *n,
                     rpl_diag *diag)
{
    numbered *v = NULL;
    size_t k = 0;
    RPL_TRY(collect(dir, dir, keep_obj, NULL, &v, &k, diag));
    if (k == 0) {
        free(v);
        return rpl_fail(diag, RPL_ERR_EMPTY, RPL_NOWHERE,
                        "%s: no frames: the directory holds no .obj files", dir);
    }
    if (k > 1)
        for (size_t i = 0; i < k; i++)
            if (!v[i].ndigits) {
                int st = rpl_fail(diag, RPL_ERR_FORMAT, RPL_NOWHERE,
                                  "%s: %s has no frame number in its name; a directory "
                                  "sequence needs numbered .obj files (or give a pattern "
                                  "such as %s/frame_%%04d.obj)",
                                  dir, v[i].name, dir);
                for (size_t j = 0; j < k; j++)
                    free(v[j].name);
                free(v);
                return st;
            }
    return finish(v, k, dir, dir, lim, paths, n, diag);
}
